"""Misaligned journals: tilt from end offsets, film thickness, minimum film, load capacity.

The journal axis in the bearing is ``(x + tilt_x z, y + tilt_y z)`` (``z`` from the mid-plane,
frames.md); :meth:`JournalBearing.equilibrium(..., tilt=...)` finds the mid-plane centre for a
prescribed tilt and reports the film moment and the 4x4 coefficients over
``(x, y, tilt_x, tilt_y)`` (generalised forces ``(Fx, Fy, My, -Mx)``). Helpers here turn
pedestal offsets into a tilt and read the film of an operating point.

In a rotor, a moment-coupled bearing (rig keys ``tilt`` and ``film_moment``) sees the shaft
slope at its node minus the bush tilt, through :meth:`JournalBearing.force_moment` and
:meth:`JournalBearing.coefficients_tilt_at` (docs/design/rotor_model.md, "Journal tilt");
the bush tilt of two pedestals shifted by different amounts is
``tilt_from_end_offsets(shift_start, shift_end, length)[0]`` with ``length`` their distance.

Sign statement (tested in ``tests/physics/test_misalignment.py``): at a fixed *mid-plane*
eccentricity a tilt raises the load (the film thins at one end and the pressure grows like
``1/h^3``); at a fixed *minimum film* (fixed largest eccentricity, at the bearing edge) the
load capacity falls as the tilt grows, which is the design-relevant statement.
"""

from __future__ import annotations

import math

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_positive

__all__ = ["tilt_from_end_offsets", "film_thickness", "minimum_film", "load_at"]


def tilt_from_end_offsets(offset_start, offset_end, length):
    """Tilt and mid-plane offset of a journal from its centre offsets at the bearing ends.

    Parameters
    ----------
    offset_start, offset_end : (float, float)
        Journal centre (x, y) relative to the bush centre at ``z = -L/2`` (drive-end side)
        and ``z = +L/2`` [m].
    length : float
        Bearing length L [m].

    Returns
    -------
    tilt : ndarray (2,)
        ``(dx/dz, dy/dz)`` [rad].
    centre : ndarray (2,)
        Mid-plane centre [m].
    """
    a = np.asarray(offset_start, dtype=float)
    b = np.asarray(offset_end, dtype=float)
    if a.shape != (2,) or b.shape != (2,) or not (np.all(np.isfinite(a))
                                                   and np.all(np.isfinite(b))):
        raise InvalidInputError(
            f"offsets must be finite (x, y) pairs [m], got {offset_start!r}, {offset_end!r}")
    length = check_positive("length", length, "m")
    return (b - a) / length, 0.5 * (a + b)


def film_thickness(bearing, position, tilt=(0.0, 0.0)) -> np.ndarray:
    """Film thickness on the bearing's grid [m] for a journal at ``position`` with ``tilt``."""
    return bearing.problem.film_thickness(float(position[0]), float(position[1]),
                                          (float(tilt[0]), float(tilt[1])))


def minimum_film(bearing, position, tilt=(0.0, 0.0)):
    """``(h_min [m], theta [rad], z [m])`` of the smallest film thickness on the grid."""
    h = film_thickness(bearing, position, tilt)
    i, j = np.unravel_index(int(np.argmin(h)), h.shape)
    return float(h[i, j]), float(bearing.problem.theta[i]), float(bearing.problem.z[j])


def load_at(bearing, eccentricity_ratio, tilt, speed, *, reference: str = "mid-plane",
            direction_deg: float = 270.0):
    """Film force magnitude [N] with the journal displaced along ``direction_deg``.

    ``reference='mid-plane'``: the mid-plane centre sits at ``eccentricity_ratio``;
    ``'edge'``: the *largest* eccentricity along the bearing (the minimum film) does, the
    mid-plane centre is moved back by the tilt component along the displacement.
    """
    g = bearing.geometry
    c = g.radial_clearance
    d = math.radians(direction_deg)
    u = np.array([math.cos(d), math.sin(d)])
    t = np.asarray(tilt, dtype=float)
    if reference == "mid-plane":
        q = eccentricity_ratio * c * u
    elif reference == "edge":
        # solve |q + t L/2| = eps c (worst end) for q along u: q = s u
        half = 0.5 * g.length
        best = None
        for sgn in (1.0, -1.0):
            e = sgn * half * t
            bq = float(e @ u)
            disc = bq * bq - (float(e @ e) - (eccentricity_ratio * c) ** 2)
            if disc < 0:
                continue
            s = -bq + math.sqrt(disc)
            best = s if best is None else min(best, s)
        if best is None or best < 0:
            raise InvalidInputError(
                f"eccentricity_ratio must exceed the tilt's edge excursion, got "
                f"{eccentricity_ratio} with tilt {tuple(t)} rad")
        q = best * u
    else:
        raise InvalidInputError(f"reference must be one of 'mid-plane', 'edge', got "
                                f"{reference!r}")
    sol = bearing.problem.solve(q[0], q[1], 0.0, 0.0, speed, tilt=(float(t[0]), float(t[1])),
                                warm_start=False)
    return float(np.hypot(*sol.force)), sol
