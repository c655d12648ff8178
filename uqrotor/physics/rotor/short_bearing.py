"""Short-bearing (Ocvirk) journal bearing following the bearing protocol.

A small adapter over the closed-form kernel :mod:`uqrotor.kernels.short_bearing` used by the
rig builder while (or where) the finite-length ``uqrotor.physics.bearing.JournalBearing`` is
not wanted (``model = "short"``), and by tests that must not depend on the finite solver.
The pi-film short bearing is isotropic (no grooves), so the equilibrium under a load of any
direction is the closed-form downward solution rotated with the load.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uqrotor.kernels.short_bearing import (
    short_bearing_coefficients,
    short_bearing_equilibrium,
    short_bearing_force,
)
from uqrotor.validation import check_array_finite, check_finite, check_positive

__all__ = ["ShortBearing", "ShortBearingEquilibrium"]



@dataclass(frozen=True)
class ShortBearingEquilibrium:
    """Static equilibrium of a :class:`ShortBearing` (positions m, matrices N/m, N s/m)."""

    x: float
    y: float
    eccentricity_ratio: float
    attitude_angle: float
    stiffness: np.ndarray
    damping: np.ndarray
    iterations: int
    residual: float
    converged: bool = True


@dataclass(frozen=True)
class ShortBearing:
    """Plain short journal bearing (Ocvirk pi-film) with squeeze terms.

    Parameters
    ----------
    diameter : float
        Journal diameter D, m.
    length : float
        Bearing length L, m.
    radial_clearance : float
        Radial clearance c, m.
    viscosity : float
        Dynamic viscosity mu, Pa s.

    Examples
    --------
    >>> b = ShortBearing(0.1, 0.05, 90e-6, 0.02)
    >>> eq = b.equilibrium((0.0, -1000.0), 314.16)
    >>> 0 < eq.eccentricity_ratio < 1
    True
    """

    diameter: float
    length: float
    radial_clearance: float
    viscosity: float

    def __post_init__(self) -> None:
        check_positive("diameter", self.diameter, "m")
        check_positive("length", self.length, "m")
        check_positive("radial_clearance", self.radial_clearance, "m")
        check_positive("viscosity", self.viscosity, "Pa s")

    @property
    def radius(self) -> float:
        """Journal radius R, m."""
        return 0.5 * self.diameter

    def force(self, x: float, y: float, vx: float, vy: float,
              speed: float) -> tuple[float, float]:
        """Film force (Fx, Fy) on the journal, N; NaN when ``x^2 + y^2 >= c^2``."""
        return short_bearing_force(float(x), float(y), float(vx), float(vy), float(speed),
                                   self.radius, self.length, self.radial_clearance,
                                   self.viscosity)

    def short_bearing_parameters(self) -> tuple[float, float, float, float]:
        """``(radius, length, radial_clearance, viscosity)`` for the numba transient kernels."""
        return self.radius, self.length, self.radial_clearance, self.viscosity

    def coefficients_at(self, x: float, y: float, speed: float, *, vx: float = 0.0,
                        vy: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """Stiffness K = -dF/dq (N/m) and damping C = -dF/dq' (N s/m) at the journal state
        (x, y, vx, vy) (m, m/s).

        Central differences with steps 1e-6 c and 1e-6 c max(|speed|, 1 rad/s).
        """
        return short_bearing_coefficients(float(x), float(y), float(vx), float(vy),
                                          float(speed), self.radius, self.length,
                                          self.radial_clearance, self.viscosity)

    def equilibrium(self, load, speed: float) -> ShortBearingEquilibrium:
        """Journal position where the film carries ``load`` = (Wx, Wy) N applied to the journal.

        ``speed`` in rad/s (> 0). Zero load gives the centred journal.
        """
        w = check_array_finite("load", load, (2,))
        speed = check_finite("speed", speed, "rad/s")
        mag = float(math.hypot(w[0], w[1]))
        if mag == 0.0:
            k, c = self.coefficients_at(0.0, 0.0, speed)
            return ShortBearingEquilibrium(0.0, 0.0, 0.0, 0.0, k, c, 0, 0.0)
        check_positive("speed", speed, "rad/s")
        eps, att, x0, y0, it, res = short_bearing_equilibrium(
            mag, speed, self.radius, self.length, self.radial_clearance, self.viscosity)
        # rotate the solution for a load along -y onto the actual load direction
        beta = math.atan2(w[1], w[0]) + 0.5 * math.pi
        cb, sb = math.cos(beta), math.sin(beta)
        x = cb * x0 - sb * y0
        y = sb * x0 + cb * y0
        k, c = self.coefficients_at(x, y, speed)
        return ShortBearingEquilibrium(x, y, eps, att, k, c, int(it), float(res),
                                       bool(res <= 1e-12))
