"""Dynamic coefficients: frame changes, Lund's dimensionless form and his stability criterion.

Global frame (``docs/design/frames.md``): ``K = -dF/dq``, ``C = -dF/dq'`` with ``F`` the film
force on the journal and ``q = (x, y)``; ``K[i, j]`` is the force along ``i`` per unit
displacement along ``j``. Lund's frame: ``x_L`` along the static load, ``y_L`` perpendicular,
rotated by +90 deg from ``x_L`` in the rotation sense; dimensionless ``K c / W`` and
``B c Omega / W``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_positive

__all__ = [
    "GRAVITY",
    "load_frame",
    "to_load_frame",
    "dimensionless_coefficients",
    "LundStability",
    "lund_stability",
]

#: standard gravity [m/s^2]
GRAVITY = 9.80665


def load_frame(load) -> np.ndarray:
    """Rows are Lund's unit vectors ``e_xL`` (along the load) and ``e_yL`` in global axes.

    Parameters
    ----------
    load : (2,) array_like
        Static load vector applied to the journal [N], global frame.
    """
    w = np.asarray(load, dtype=float)
    mag = float(np.hypot(w[0], w[1]))
    if not mag > 0.0 or not np.isfinite(mag):
        raise InvalidInputError(f"load must be a finite non-zero 2-vector, got {tuple(w)}")
    u = w / mag
    return np.array([[u[0], u[1]], [-u[1], u[0]]])


def to_load_frame(matrix, load) -> np.ndarray:
    """Rotate a 2x2 coefficient matrix from the global frame to Lund's load frame."""
    t = load_frame(load)
    return t @ np.asarray(matrix, dtype=float) @ t.T


def dimensionless_coefficients(stiffness, damping, load, speed, clearance) -> dict[str, float]:
    """Lund's ``Kxx .. Byy``: ``K c / W`` and ``B c Omega / W`` in the load frame.

    Parameters
    ----------
    stiffness, damping : (2, 2) array_like
        Global-frame coefficients [N/m], [N s/m].
    load : (2,) array_like
        Static load on the journal [N].
    speed : float
        Spin speed Omega [rad/s].
    clearance : float
        Radial clearance c [m].
    """
    w = float(np.hypot(*np.asarray(load, dtype=float)))
    kl = to_load_frame(stiffness, load) * clearance / w
    bl = to_load_frame(damping, load) * clearance * speed / w
    names = ("xx", "xy", "yx", "yy")
    out = {f"K{n}": float(kl.flat[k]) for k, n in enumerate(names)}
    out.update({f"B{n}": float(bl.flat[k]) for k, n in enumerate(names)})
    return out


@dataclass(frozen=True)
class LundStability:
    """Lund's rigid-rotor stability criterion at one operating point.

    Attributes
    ----------
    equivalent_stiffness : float
        ``K_eq`` (dimensionless, on W/c).
    whirl_ratio_squared : float
        ``gamma^2``; negative means stable at every speed for this operating point.
    whirl_frequency_ratio : float
        ``gamma`` (NaN if ``gamma^2 <= 0``).
    threshold_parameter : float
        ``m omega_s^2 c / W = K_eq / gamma^2`` (inf if stable at all speeds).
    threshold_speed : float
        ``omega_s`` [rad/s] for a journal mass ``W/g`` (inf if stable at all speeds).
    """

    equivalent_stiffness: float
    whirl_ratio_squared: float
    whirl_frequency_ratio: float
    threshold_parameter: float
    threshold_speed: float

    @property
    def stable_at_all_speeds(self) -> bool:
        """True when no speed makes this operating point unstable."""
        return not math.isfinite(self.threshold_speed)


def lund_stability(coefficients: dict[str, float], clearance: float, *,
                   gravity: float = GRAVITY) -> LundStability:
    """Whirl frequency ratio and threshold speed from dimensionless coefficients.

    ``K_eq = (Kxx Byy + Kyy Bxx - Kxy Byx - Kyx Bxy) / (Bxx + Byy)``,
    ``gamma^2 = ((K_eq - Kxx)(K_eq - Kyy) - Kxy Kyx) / (Bxx Byy - Bxy Byx)`` and
    ``omega_s sqrt(c/g) = sqrt(K_eq / gamma^2)`` (``data/reference/closed_forms.md``). Both
    invariants do not depend on the frame the coefficients are given in.

    The threshold speed belongs to this operating point (this Sommerfeld number): a rotor
    running at this point is stable below it. Over a speed range the onset is where the
    running speed meets it (:func:`uqrotor.physics.bearing.journal_bearing.threshold_crossing`).
    """
    c = check_positive("clearance", clearance, "m")
    kxx, kxy, kyx, kyy = (coefficients[k] for k in ("Kxx", "Kxy", "Kyx", "Kyy"))
    bxx, bxy, byx, byy = (coefficients[k] for k in ("Bxx", "Bxy", "Byx", "Byy"))
    keq = (kxx * byy + kyy * bxx - kxy * byx - kyx * bxy) / (bxx + byy)
    g2 = ((keq - kxx) * (keq - kyy) - kxy * kyx) / (bxx * byy - bxy * byx)
    if g2 > 0.0 and keq > 0.0:
        gamma = math.sqrt(g2)
        param = keq / g2
        speed = math.sqrt(param * gravity / c)
    else:
        gamma = math.nan
        param = math.inf
        speed = math.inf
    return LundStability(float(keq), float(g2), gamma, param, speed)
