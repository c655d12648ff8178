"""The closed-form short film at one effective temperature (``model = "short"`` with
``thermal = "effective"``).

:class:`~uqrotor.physics.bearing.JournalBearing` runs its thermal models on the finite
Reynolds film only. The short (Ocvirk) film has a uniform-viscosity pressure that is
``mu`` times a function of the state, so the effective-temperature model of
:class:`~uqrotor.physics.bearing.thermal.EffectiveTemperatureModel` (one film temperature
from the adiabatic heat balance ``T_eff - T_s = a dT / (1 - a) + fraction dT``,
``dT = P / (rho cp Q_in)``, ``a = carry_over (Q_in - Q_side) / Q_in``) needs no field: at an
equilibrium the viscosity ratio ``f = mu_eff / mu_s`` solves the scalar fixed point
``f = mu(T_s + rise(f)) / mu_s``, with the short film's dissipation and flows integrated on
the bearing's grid (:func:`uqrotor.physics.bearing.journal_bearing.short_pressure_field` and
the energy kernel's fluxes, as the finite film's effective model). Since
``F(r, v, Omega; f mu_s) = f F(r, v, Omega; mu_s)``, the static state at ``(Omega, f)`` is
the supply-viscosity film at ``f Omega``.

As for the finite thermal films (``docs/design/thermal.md``), the viscosity is frozen at the
last equilibrium for ``force`` and ``coefficients_at`` (the thermal time scale is far longer
than the vibration's) and the dynamic coefficients are the frozen film's. Used by the
diagnosis's ``thermal`` cause on short-film rigs (``docs/design/diagnosis_runs.md``).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from uqrotor.errors import ConvergenceError, InvalidInputError
from uqrotor.physics.bearing.journal_bearing import JournalBearing, short_pressure_field
from uqrotor.physics.bearing.lubricant import Lubricant
from uqrotor.physics.bearing.thermal import EffectiveTemperatureModel, ThermalSolver

__all__ = ["EffectiveShortFilm"]


class EffectiveShortFilm:
    """Short film at the effective temperature of its heat balance (module docstring).

    Parameters
    ----------
    geometry : BearingGeometry
    lubricant : Lubricant
        Viscosity law and thermal properties.
    supply_temperature : float
        K.
    model : EffectiveTemperatureModel, optional
        ``carry_over``, ``fraction``, ``tolerance`` (K), ``max_iterations``.
    """

    model = "short"

    def __init__(self, geometry, lubricant: Lubricant, supply_temperature: float,
                 model: EffectiveTemperatureModel | None = None, **kwargs):
        if not isinstance(lubricant, Lubricant):
            raise InvalidInputError(f"lubricant must be a Lubricant, got {lubricant!r}")
        self.thermal_model = model if model is not None else EffectiveTemperatureModel()
        self.lubricant = lubricant
        self.supply_temperature = float(supply_temperature)
        self.supply_viscosity = float(lubricant.viscosity(self.supply_temperature))
        self._film = JournalBearing(geometry, self.supply_viscosity, model="short", **kwargs)
        self.geometry = self._film.geometry
        self.problem = self._film.problem
        self.tolerance = 0.0  # closed form
        self._heat = ThermalSolver(self.problem, lubricant, self.thermal_model,
                                   self.supply_temperature)
        self.ratio = 1.0  # mu_eff / mu_s, frozen at the last equilibrium

    @property
    def radial_clearance(self) -> float:
        """m."""
        return self.geometry.radial_clearance

    @property
    def viscosity(self) -> float:
        """Effective viscosity of the last equilibrium [Pa s]."""
        return self.ratio * self.supply_viscosity

    def short_bearing_parameters(self) -> tuple[float, float, float, float]:
        """``(radius, length, clearance, viscosity)`` of the frozen film (numba transients)."""
        g = self.geometry
        return g.radius, g.length, g.radial_clearance, self.viscosity

    def force(self, x, y, vx=0.0, vy=0.0, speed=0.0) -> tuple[float, float]:
        """Film force [N] with the viscosity frozen at the last equilibrium."""
        fx, fy = self._film.force(x, y, vx, vy, speed)
        return self.ratio * fx, self.ratio * fy

    def coefficients_at(self, x, y, speed, *, vx=0.0, vy=0.0):
        """K [N/m], C [N s/m] of the frozen film."""
        k, c = self._film.coefficients_at(x, y, speed, vx=vx, vy=vy)
        return self.ratio * np.asarray(k), self.ratio * np.asarray(c)

    def _rise(self, x, y, omega) -> tuple[float, float]:
        """Effective and outlet temperature rise [K] of the supply-viscosity film at
        ``(x, y, omega)``; the same at ``(x, y, Omega)`` with viscosity ``f mu_s`` when
        ``omega = f Omega`` (dissipation and flows scale alike)."""
        p = short_pressure_field(self.problem, x, y, omega)
        heat = self._heat
        dis, q_in, q_side = heat.flows(p, heat._state(x, y, omega, (0.0, 0.0)),
                                       1 if self.problem.cavitation == "reynolds" else 0)
        if not q_in > 0:
            raise ConvergenceError(f"effective thermal model: no flow enters the film (inlet "
                                   f"flow {q_in:g} m^3/s)")
        dt = dis / (heat.rho_cp * q_in)
        qs = min(max(q_side, 0.0), q_in)
        a = self.thermal_model.carry_over * (q_in - qs) / q_in
        if a >= 1.0 - 1e-12:
            raise ConvergenceError("effective thermal model: no fresh oil enters the film")
        t_in = a * dt / (1.0 - a)
        return t_in + self.thermal_model.fraction * dt, t_in + dt

    def equilibrium(self, load, speed, **kwargs):
        """Equilibrium at the effective temperature (secant on ``ln f``); the returned
        operating point has the effective viscosity, the outlet temperature, the thermal
        iterations, and the coefficients of the frozen film."""
        omega = float(speed)
        t_s = self.supply_temperature
        law = self.lubricant

        def target(lnf):
            op = self._film.equilibrium(load, math.exp(lnf) * omega)
            rise, out = self._rise(op.x, op.y, math.exp(lnf) * omega)
            mu = float(law.viscosity(t_s + rise)) if t_s + rise <= law.t_max else \
                float(law.viscosity_law._mu(law.t_max))
            return math.log(mu / self.supply_viscosity), op, rise, out

        t0, op, rise, out = target(0.0)
        x_prev, h_prev, x1 = 0.0, -t0, t0  # plain first step, then secant on ln f
        iterations = 0
        for iterations in range(1, self.thermal_model.max_iterations + 1):  # noqa: B007
            t1, op, rise, out = target(x1)
            h1 = x1 - t1
            if abs(h1) < 1e-9:  # ln f: the viscosity to 1e-9
                break
            x_new = x1 - h1 * (x1 - x_prev) / (h1 - h_prev) if h1 != h_prev else t1
            x_prev, h_prev, x1 = x1, h1, x_new
        else:
            raise ConvergenceError(f"effective short film: thermal fixed point did not "
                                   f"converge in {self.thermal_model.max_iterations} "
                                   f"iterations (last change {abs(h1):.3g} in ln mu)",
                                   iterations=self.thermal_model.max_iterations,
                                   residual=abs(h1))
        f = math.exp(x1)
        self.ratio = f
        law.check_temperature(t_s + out, "film outlet temperature")
        return replace(op, speed=omega, damping=f * np.asarray(op.damping),
                       effective_viscosity=f * self.supply_viscosity,
                       max_temperature=t_s + out, outlet_temperature=t_s + out,
                       thermal_iterations=iterations)
