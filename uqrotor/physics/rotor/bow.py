"""Residual shaft bow: the unstressed shape of a bent rotor, turning with it.

A bowed rotor's shaft is stress-free in a bent shape ``q_bow`` fixed in the rotor frame. In
the stationary frame that shape turns with the shaft angle ``theta``: with the complex bow
amplitude ``b = amplitude exp(i angle)`` (``angle`` the rotor-frame angle of the high spot,
measured like the unbalance phases), node ``n`` at ``z`` sits at
``x + i y = b s(z) exp(i theta)`` with the shape function ``s`` (1 at its reference point).

Forces. The shaft's elastic force acts on its deformation, ``-K_shaft (q - q_bow(t))``, and
so does its stiffness-proportional (Rayleigh ``beta``) damping:
``-beta K_shaft (q' - q_bow'(t))`` with ``q_bow' = i theta' q_bow`` (the bow turns rigidly
with the shaft). The bow therefore drives the rotor with

    f_bow(t) = Re[(K_shaft + i theta' beta K_shaft) Q_bow exp(i theta)]

(:meth:`uqrotor.physics.system.RotorSystem.bow_force_shape` and
:meth:`~uqrotor.physics.system.RotorSystem.bow_damping_force_shape`); the mass-proportional
part ``alpha M`` and every external damper (supports, pedestals, seals, films) act on the
absolute motion ``q'`` and take no bow term. Why the damping term: uqrotor's shaft damping
is a stationary-frame Kelvin-Voigt model, ``beta K_shaft`` being the viscous part of the
same element whose elastic part is ``K_shaft``; it has no force on a rigid motion (``K_shaft``
annihilates it), i.e. it damps the *deformation*, and the deformation of a bowed shaft is
``q - q_bow``. Without the term a stress-free bowed shaft rolling in its own shape
(``q = q_bow(t)``, zero strain at every instant) would feel the damping force
``-i Omega beta K_shaft Q_bow`` and need power to keep turning, which a strain-free body
cannot dissipate; with it the deflection ``e = q - q_bow`` obeys the bow-free equation
``(K - Omega^2 M + i Omega C) e = (Omega^2 M - K_ext - i Omega C_ext) Q_bow`` (``K_ext``,
``C_ext`` the parts of ``K`` and ``C`` other than the shaft's ``K_shaft`` and ``beta
K_shaft``: supports, seals, ``alpha M``, the films): the bow acts as the unbalance of the
bowed mass plus the external elements' pull on the bowed line, and the shaft damps only
its deflection (a Jeffcott disk on rigid supports: ``X = k (1 + i Omega beta) b /
(k - m Omega^2 + i Omega (c + beta k))``). (A rotating-frame internal damping would instead act on
``q' - Omega J q`` and give no force in synchronous whirl, bowed or not; uqrotor does not
model that and neither term is then changed by the bow.)

The response to ``f_bow`` turns phase through the critical from the slow-roll value (the
bow itself, in phase with the high spot) to the opposite side, unlike an unbalance (whose
forcing grows as ``Omega^2`` and whose response starts at zero). The probes read the bowed
shaft itself (the DOFs are the shaft's actual position): at slow roll, with the bow
vanishing at the supports of a statically determinate rotor, the reading is exactly the bow
at the probe.

Complex DOF convention (as :meth:`uqrotor.physics.system.RotorSystem.unbalance_force_shape`):
a real signal is ``Re[Q exp(i theta)]`` per DOF, so for a rotating vector of amplitude
``b s`` the x DOF holds ``b s``, the y DOF ``-i b s``, ``rot_y = dx/dz`` holds ``b s'`` and
``rot_x = -dy/dz`` holds ``i b s'``.

Shapes (``shape`` key of ``[[bows]]``), zero at the two outermost supports ``z1 < z2``
(journal bearings and spring supports) and 1 at ``position`` (default mid-way):

* ``"arc"``: constant curvature (a uniform thermal gradient along the whole shaft, a
  permanent bend): the parabola through zero at the supports, continued over the overhangs;
* ``"half-sine"``: ``sin(pi (z - z1) / (z2 - z1))`` between the supports (divided by its
  value at ``position``), the overhangs continued as the straight tangent lines: curvature
  largest mid-span and vanishing at the supports and in the overhangs, the first-bending-
  mode-like bow of a rotor sagged by gravity or bent thermally at standstill (the bending
  moment or the temperature difference is largest mid-span and nil at the bearings);
* ``"kink"``: a bend at ``position`` (a damaged or badly straightened shaft): straight lines
  from zero at the outermost supports to 1 at ``position``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_choice, check_finite, check_nonnegative

__all__ = ["BOW_SHAPES", "Bow", "bow_shape"]

BOW_SHAPES = ("arc", "half-sine", "kink")


@dataclass(frozen=True)
class Bow:
    """A residual bow.

    Parameters
    ----------
    shape : str
        ``"arc"``, ``"half-sine"`` or ``"kink"`` (module docstring).
    amplitude : float
        Bow at ``position`` [m], >= 0.
    angle : float
        Rotor-frame angle of the high spot [rad] (frame of the unbalance phases).
    position : float or None
        Axial reference position [m] (the kink; where ``amplitude`` is measured); None: mid-way
        between the outermost supports.
    """

    shape: str = "arc"
    amplitude: float = 0.0
    angle: float = 0.0
    position: float | None = None

    def __post_init__(self) -> None:
        check_choice("shape", self.shape, BOW_SHAPES)
        object.__setattr__(self, "amplitude", check_nonnegative("amplitude", self.amplitude,
                                                                "m"))
        object.__setattr__(self, "angle", check_finite("angle", self.angle, "rad"))
        if self.position is not None:
            object.__setattr__(self, "position", check_finite("position", self.position, "m"))

    @property
    def complex_amplitude(self) -> complex:
        """``amplitude exp(i angle)`` [m]."""
        return self.amplitude * complex(math.cos(self.angle), math.sin(self.angle))


def bow_shape(shape: str, z: np.ndarray, supports: tuple[float, float],
              position: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Shape function ``s(z)`` and its slope ``s'(z)`` [1/m] at the axial positions ``z``.

    ``supports`` are the outermost support positions ``(z1, z2)`` [m] (``s`` = 0 there);
    ``s(position) = 1`` (``position`` default mid-way, strictly between the supports).
    """
    check_choice("shape", shape, BOW_SHAPES)
    z = np.asarray(z, dtype=float)
    z1, z2 = float(supports[0]), float(supports[1])
    if not z2 > z1:
        raise InvalidInputError(f"supports must be (z1, z2) with z1 < z2, got {supports}")
    zr = 0.5 * (z1 + z2) if position is None else float(position)
    if not z1 < zr < z2:
        raise InvalidInputError(f"bow position must lie strictly between the outermost "
                                f"supports ({z1:g}, {z2:g}) m, got {zr:g}")
    if shape == "arc":
        norm = (zr - z1) * (z2 - zr)
        return (z - z1) * (z2 - z) / norm, (z1 + z2 - 2 * z) / norm
    if shape == "half-sine":
        k = math.pi / (z2 - z1)
        norm = math.sin(k * (zr - z1))
        zc = np.clip(z, z1, z2)  # the tangent lines beyond the supports
        s = (np.sin(k * (zc - z1)) + k * np.cos(k * (zc - z1)) * (z - zc)) / norm
        return s, k * np.cos(k * (zc - z1)) / norm
    left = z <= zr
    s = np.where(left, (z - z1) / (zr - z1), (z2 - z) / (z2 - zr))
    ds = np.where(left, 1.0 / (zr - z1), -1.0 / (z2 - zr))
    at_kink = np.abs(z - zr) <= 1e-9 * max(1.0, abs(z2 - z1))
    ds = np.where(at_kink, 0.5 * (1.0 / (zr - z1) - 1.0 / (z2 - zr)), ds)  # nodal mean slope
    return s, ds
