"""Supports, pedestals, loads and probes of a rotor system (frozen descriptions, SI units).

* :class:`BearingSupport` - a journal bearing (any object following the bearing protocol
  of docs/design/rotor_model.md) acting between a journal node and ground or a pedestal.
* :class:`SpringSupport` - linear spring-damper (ball bearing) from a node to ground;
  ``rigid=True`` makes it a penalty spring (see :data:`RIGID_STIFFNESS_FACTOR`).
* :class:`Pedestal` - bearing housing with its own mass, stiffness and damping to ground
  (two extra DOFs x, y).
* :class:`Unbalance`, :class:`StaticLoad` - loads at nodes.
* :class:`Seal` - a linear seal element at a node: stiffness and damping 2x2 (direct and
  cross-coupled) to ground and a static force (lip-seal reaction).
* :class:`Probe` - a displacement sensor (node, sensing-axis angle from +x counter-clockwise
  viewed from the drive end), optionally relative to the bearing housing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_array_finite, check_finite, check_int, check_nonnegative

__all__ = [
    "RIGID_STIFFNESS_FACTOR",
    "BearingSupport",
    "SpringSupport",
    "Pedestal",
    "Seal",
    "Unbalance",
    "StaticLoad",
    "Probe",
]

#: a rigid support is a spring of this factor times the largest diagonal shaft stiffness
RIGID_STIFFNESS_FACTOR = 1.0e4


def _pair(name: str, value: Any, nonnegative: bool = False) -> tuple[float, float]:
    arr = check_array_finite(name, value)
    if arr.shape == ():
        arr = np.array([float(arr), float(arr)])
    if arr.shape != (2,):
        raise InvalidInputError(f"{name} must be a number or a pair [x, y], got {value!r}")
    if nonnegative and np.any(arr < 0):
        raise InvalidInputError(f"{name} must be >= 0, got {value!r}")
    return float(arr[0]), float(arr[1])


def _matrix(name: str, value: Any) -> np.ndarray:
    """A 2x2 matrix from a scalar (isotropic), a pair (diagonal) or a 2x2 nested list."""
    arr = check_array_finite(name, value)
    if arr.shape == ():
        return float(arr) * np.eye(2)
    if arr.shape == (2,):
        return np.diag(arr)
    if arr.shape == (2, 2):
        return arr.copy()
    raise InvalidInputError(
        f"{name} must be a number, a pair [xx, yy] or a 2x2 matrix, got {value!r}")


@dataclass(frozen=True)
class BearingSupport:
    """A journal bearing at a rotor node.

    Parameters
    ----------
    name : str
        Bearing name (dataset coordinate ``bearing``).
    node : int
        Journal node.
    bearing : object
        Follows the bearing protocol: ``force(x, y, vx, vy, speed)``,
        ``coefficients_at(x, y, speed)``, ``equilibrium(load, speed)``, ``radial_clearance``.
    pedestal : str or None
        Name of the :class:`Pedestal` carrying the bush (None: bush fixed to ground).
    offset : (float, float)
        Misalignment of the bush centre (a_x, a_y), m, global frame: the journal position
        relative to the bush is ``q_journal - q_pedestal - offset``.
    tilt : (float, float)
        Angular misalignment of the bush axis (dx/dz, dy/dz), rad, global frame: the film
        sees the journal slope minus this (needs ``moment``).
    moment : bool
        Couple the film moment: the film sees the shaft slope at the node and acts on the
        rotation DOFs too (4x4 coefficients over (x, y, tilt_x, tilt_y),
        docs/design/rotor_model.md "Journal tilt"). Needs a bearing with
        ``force_moment`` and ``coefficients_tilt_at`` (finite-length ``JournalBearing``).
        False: force-only bearing, the film ignores the shaft slope.
    """

    name: str
    node: int
    bearing: Any
    pedestal: str | None = None
    offset: tuple[float, float] = (0.0, 0.0)
    tilt: tuple[float, float] = (0.0, 0.0)
    moment: bool = False

    def __post_init__(self) -> None:
        check_int("node", self.node, 0)
        object.__setattr__(self, "offset", _pair("offset", self.offset))
        object.__setattr__(self, "tilt", _pair("tilt", self.tilt))
        for attr in ("force", "coefficients_at", "equilibrium"):
            if not callable(getattr(self.bearing, attr, None)):
                raise InvalidInputError(
                    f"bearing must follow the bearing protocol (method {attr!r}), "
                    f"got {self.bearing!r}")
        if self.moment not in (True, False):
            raise InvalidInputError(f"moment must be True or False, got {self.moment!r}")
        object.__setattr__(self, "moment", bool(self.moment))
        if self.tilt != (0.0, 0.0) and not self.moment:
            raise InvalidInputError(
                f"tilt must be (0, 0) for a force-only bearing (moment=False): a tilted bush "
                f"acts through the film's tilt and moment, got tilt {self.tilt} rad")
        if self.moment:
            ok = getattr(self.bearing, "model", "finite") == "finite" and all(
                callable(getattr(self.bearing, attr, None))
                for attr in ("force_moment", "coefficients_tilt_at"))
            if not ok:
                raise InvalidInputError(
                    f"moment=True needs a finite-length film with force_moment and "
                    f"coefficients_tilt_at (the closed-form short bearing carries no moment), "
                    f"got {self.bearing!r}")


@dataclass(frozen=True)
class SpringSupport:
    """Linear spring-damper from a node to ground (ball bearing, flexible support).

    Parameters
    ----------
    name : str
    node : int
    stiffness : float, pair or 2x2
        N/m (isotropic, diagonal [kxx, kyy] or full [[kxx, kxy], [kyx, kyy]]).
    damping : float, pair or 2x2
        N s/m.
    rigid : bool
        Replace ``stiffness`` by a penalty spring ``RIGID_STIFFNESS_FACTOR`` times the
        largest diagonal term of the shaft stiffness matrix (isotropic).
    offset : (float, float)
        Support (ground point) offset (a_x, a_y), m: the force is ``-K (q - offset)``.
    """

    name: str
    node: int
    stiffness: Any = 0.0
    damping: Any = 0.0
    rigid: bool = False
    offset: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        check_int("node", self.node, 0)
        object.__setattr__(self, "stiffness", _matrix("stiffness", self.stiffness))
        object.__setattr__(self, "damping", _matrix("damping", self.damping))
        object.__setattr__(self, "offset", _pair("offset", self.offset))


@dataclass(frozen=True)
class Pedestal:
    """Bearing housing with its own mass, stiffness and damping to ground (2 DOFs: x, y).

    Parameters
    ----------
    name : str
    mass : float or pair
        kg (a pair gives different modal masses in x and y).
    stiffness : float, pair or 2x2
        N/m, to ground.
    damping : float, pair or 2x2
        N s/m, to ground.
    """

    name: str
    mass: Any
    stiffness: Any
    damping: Any = 0.0

    def __post_init__(self) -> None:
        m = _pair("mass", self.mass, nonnegative=True)
        if min(m) <= 0:
            raise InvalidInputError(f"mass must be > 0 kg, got {self.mass!r}")
        object.__setattr__(self, "mass", m)
        object.__setattr__(self, "stiffness", _matrix("stiffness", self.stiffness))
        object.__setattr__(self, "damping", _matrix("damping", self.damping))


@dataclass(frozen=True)
class Seal:
    """Linear seal element at a rotor node (annular, labyrinth or lip seal).

    The force on the rotor is ``F = f - K q - C q'`` with ``q`` the node's (x, y)
    displacement. A scalar stiffness ``k`` with a cross-coupled ``kc`` gives
    ``K = [[k, kc], [-kc, k]]``: for ``kc > 0`` the force on a journal displaced along +x
    points to +y, i.e. along a forward whirl (the destabilising sense of a seal whose fluid
    swirls with the rotation); damping likewise ``C = [[c, cc], [-cc, c]]``.

    Parameters
    ----------
    name : str
    node : int
    stiffness : float, pair or 2x2
        N/m (scalar: the direct stiffness ``k``; pair: diagonal; 2x2: the full matrix; the
        cross-coupled term below is added to it).
    damping : float, pair or 2x2
        N s/m (as ``stiffness``).
    cross_coupled_stiffness : float
        ``kc`` [N/m], added as ``[[0, kc], [-kc, 0]]``.
    cross_coupled_damping : float
        ``cc`` [N s/m], added as ``[[0, cc], [-cc, 0]]``.
    force : (float, float)
        Static force (Fx, Fy) on the rotor at the seal [N], global frame.
    cross_coupled_stiffness_per_speed : float
        ``kc1`` [N/m per rad/s = N s/m]: the part of the cross-coupled stiffness that grows
        with the spin speed, ``kc(Omega) = kc + kc1 Omega`` (an annular or labyrinth seal
        whose fluid swirl is a fraction of the surface speed: ``kc1 = f_swirl C`` with the
        seal's direct damping ``C``, the whirl-frequency-ratio model; Childs 1993, ch. 4).
        Added as ``Omega [[0, kc1], [-kc1, 0]]`` (:attr:`speed_stiffness`).
    """

    name: str
    node: int
    stiffness: Any = 0.0
    damping: Any = 0.0
    cross_coupled_stiffness: float = 0.0
    cross_coupled_damping: float = 0.0
    force: tuple[float, float] = (0.0, 0.0)
    cross_coupled_stiffness_per_speed: float = 0.0

    def __post_init__(self) -> None:
        check_int("node", self.node, 0)
        skew = np.array([[0.0, 1.0], [-1.0, 0.0]])
        kc1 = check_finite("cross_coupled_stiffness_per_speed",
                           self.cross_coupled_stiffness_per_speed, "N s/m")
        object.__setattr__(self, "cross_coupled_stiffness_per_speed", kc1)
        kc = check_finite("cross_coupled_stiffness", self.cross_coupled_stiffness, "N/m")
        cc = check_finite("cross_coupled_damping", self.cross_coupled_damping, "N s/m")
        object.__setattr__(self, "cross_coupled_stiffness", kc)
        object.__setattr__(self, "cross_coupled_damping", cc)
        object.__setattr__(self, "stiffness", _matrix("stiffness", self.stiffness) + kc * skew)
        object.__setattr__(self, "damping", _matrix("damping", self.damping) + cc * skew)
        object.__setattr__(self, "force", _pair("force", self.force))

    @property
    def speed_stiffness(self) -> np.ndarray:
        """The speed-proportional stiffness per rad/s, N/m / (rad/s): the seal's stiffness
        at spin speed ``Omega`` is ``stiffness + Omega speed_stiffness``."""
        kc1 = self.cross_coupled_stiffness_per_speed
        return np.array([[0.0, kc1], [-kc1, 0.0]])


@dataclass(frozen=True)
class Unbalance:
    """Unbalance ``mass_radius`` (kg m) at ``node`` with angular ``phase`` (rad from +x)."""

    node: int
    mass_radius: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        check_int("node", self.node, 0)
        check_nonnegative("mass_radius", self.mass_radius, "kg m")
        check_finite("phase", self.phase, "rad")


@dataclass(frozen=True)
class StaticLoad:
    """Constant force (Fx, Fy) in N applied to the rotor at ``node`` (global frame)."""

    node: int
    force: tuple[float, float]

    def __post_init__(self) -> None:
        check_int("node", self.node, 0)
        object.__setattr__(self, "force", _pair("force", self.force))


@dataclass(frozen=True)
class Probe:
    """Displacement probe.

    Parameters
    ----------
    name : str
    node : int
        Node the probe looks at.
    angle : float
        Sensing-axis angle, rad, from +x counter-clockwise viewed from the drive end (the
        rotation sense). A probe reads ``x cos(angle) + y sin(angle)``.
    relative_to_housing : bool
        Read relative to the pedestal of the bearing at the same node (if it has one).
    """

    name: str
    node: int
    angle: float
    relative_to_housing: bool = True

    def __post_init__(self) -> None:
        check_int("node", self.node, 0)
        check_finite("angle", self.angle, "rad")

    @property
    def angle_deg(self) -> float:
        """Sensing angle in degrees."""
        return math.degrees(self.angle)
