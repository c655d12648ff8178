"""Thermal models of the lubricant film, behind one interface.

=====================  ==========================================================================
model                  what it does
=====================  ==========================================================================
``isothermal``         viscosity at the supply temperature everywhere (the default; unchanged
                       behaviour of the isothermal bearing)
``effective``          one effective film temperature from a global heat balance: friction power
                       = heat carried away by the flow, with a hot-oil carry-over coefficient at
                       the inlet (:class:`EffectiveTemperatureModel`)
``thd``                the 2-D cross-film-averaged energy equation on the Reynolds grid
                       (:mod:`uqrotor.kernels.energy`), coupled with Reynolds by fixed-point
                       iteration on the viscosity field (:class:`THDModel`)
=====================  ==========================================================================

:class:`ThermalSolver` binds a model to a
:class:`~uqrotor.physics.bearing.reynolds.ReynoldsProblem`, a
:class:`~uqrotor.physics.bearing.lubricant.Lubricant` and a supply temperature; it computes the
temperature for a given pressure solution (:meth:`ThermalSolver.temperature`) and solves the
coupled problem at a fixed journal position (:meth:`ThermalSolver.solve_at`). The coupled
equilibrium lives in :meth:`JournalBearing.equilibrium`. Temperatures in K (see
:mod:`~uqrotor.physics.bearing.lubricant`), everything else SI. Design and measured behaviour:
``docs/design/thermal.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from uqrotor.errors import ConvergenceError, InvalidInputError
from uqrotor.physics.bearing.lubricant import Lubricant
from uqrotor.validation import check_choice, check_nonnegative, check_positive

__all__ = [
    "THERMAL_MODELS",
    "ThermalModel",
    "IsothermalModel",
    "EffectiveTemperatureModel",
    "THDModel",
    "ThermalSolution",
    "ThermalSolver",
    "make_thermal_model",
]

THERMAL_MODELS = ("isothermal", "effective", "thd")


def _check_unit_interval(name, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = float("nan")
    if not (math.isfinite(v) and 0.0 <= v <= 1.0):
        raise InvalidInputError(f"{name} must lie in [0, 1], got {value}")
    return v


def _check_relaxation(value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = float("nan")
    if not (math.isfinite(v) and 0.0 < v <= 1.0):
        raise InvalidInputError(f"relaxation must lie in (0, 1], got {value}")
    return v


@dataclass(frozen=True)
class ThermalModel:
    """Base of the thermal models; ``name`` is one of :data:`THERMAL_MODELS`.

    Common parameters of the coupled iteration
    ------------------------------------------
    relaxation : float
        Under-relaxation of the viscosity, ``ln mu <- (1 - r) ln mu + r ln mu(T)`` (0 < r <= 1).
    tolerance : float
        Convergence of the fixed point: largest temperature change between iterations [K].
    max_iterations : int
        Fixed-point iterations before :class:`~uqrotor.errors.ConvergenceError`.
    carry_over : float
        Fraction of the hot oil arriving at a groove (or, for ``effective``, of the
        recirculating flow) that mixes into the inlet; the rest is discharged. 1: all of it
        (the inlet temperature then follows from the flow balance alone).
    """

    name = "base"
    relaxation: float = 0.6
    tolerance: float = 1e-2
    max_iterations: int = 200
    carry_over: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "relaxation", _check_relaxation(self.relaxation))
        object.__setattr__(self, "tolerance", check_positive("tolerance", self.tolerance, "K"))
        if isinstance(self.max_iterations, bool) or int(self.max_iterations) < 1:
            raise InvalidInputError(
                f"max_iterations must be an integer >= 1, got {self.max_iterations}")
        object.__setattr__(self, "max_iterations", int(self.max_iterations))
        object.__setattr__(self, "carry_over", _check_unit_interval("carry_over",
                                                                     self.carry_over))

    @property
    def active(self) -> bool:
        """False for the isothermal model (nothing to iterate)."""
        return self.name != "isothermal"


@dataclass(frozen=True)
class IsothermalModel(ThermalModel):
    """Viscosity at the supply temperature everywhere (no iteration)."""

    name = "isothermal"


@dataclass(frozen=True)
class EffectiveTemperatureModel(ThermalModel):
    """One film temperature from a global heat balance (adiabatic).

    With ``P`` the viscous dissipation, ``Q_in`` the flow entering the film (leaving the grooves
    / at the inlet), ``Q_side`` the side leakage and ``Q_rec = Q_in - Q_side`` the recirculated
    flow: the film heats the inlet flow by ``dT = P / (rho cp Q_in)``; the inlet is the mix of
    ``carry_over * Q_rec`` at the outlet temperature and fresh oil at the supply temperature,
    ``T_in - T_s = a dT / (1 - a)``, ``a = carry_over Q_rec / Q_in``; the effective temperature
    is ``T_in + fraction * dT`` (``fraction`` 0.5: the mean of inlet and outlet).
    """

    name = "effective"
    fraction: float = 0.5

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "fraction", _check_unit_interval("fraction", self.fraction))


@dataclass(frozen=True)
class THDModel(ThermalModel):
    """2-D cross-film-averaged energy equation (see :mod:`uqrotor.kernels.energy`).

    Parameters
    ----------
    bush_htc, journal_htc : float
        Heat transfer coefficients film -> bush and film -> journal [W/(m^2 K)], 0 = adiabatic
        wall (default: both adiabatic).
    bush_temperature, journal_temperature : float, optional
        Wall temperatures [K]; default the supply temperature.
    axial_conduction : bool
        Include conduction along the axis in the film (default True).
    energy_tolerance : float
        Gauss-Seidel tolerance of each energy solve [K] (default 1e-6).
    max_sweeps : int
        Gauss-Seidel sweep limit of each energy solve.
    """

    name = "thd"
    bush_htc: float = 0.0
    journal_htc: float = 0.0
    bush_temperature: float | None = None
    journal_temperature: float | None = None
    axial_conduction: bool = True
    energy_tolerance: float = 1e-6
    max_sweeps: int = 5000

    def __post_init__(self):
        super().__post_init__()
        set_ = object.__setattr__
        set_(self, "bush_htc", check_nonnegative("bush_htc", self.bush_htc, "W/(m^2 K)"))
        set_(self, "journal_htc", check_nonnegative("journal_htc", self.journal_htc,
                                                    "W/(m^2 K)"))
        for name in ("bush_temperature", "journal_temperature"):
            v = getattr(self, name)
            if v is not None:
                set_(self, name, check_positive(name, v, "K"))
        set_(self, "energy_tolerance",
             check_positive("energy_tolerance", self.energy_tolerance, "K"))
        set_(self, "max_sweeps", int(check_positive("max_sweeps", self.max_sweeps)))
        set_(self, "axial_conduction", bool(self.axial_conduction))


def make_thermal_model(spec) -> ThermalModel:
    """A thermal model from a name in :data:`THERMAL_MODELS` (default parameters) or a model."""
    if isinstance(spec, ThermalModel):
        return spec
    if spec is None:
        return IsothermalModel()
    name = check_choice("thermal", spec, THERMAL_MODELS)
    return {"isothermal": IsothermalModel, "effective": EffectiveTemperatureModel,
            "thd": THDModel}[name]()


@dataclass
class ThermalSolution:
    """Temperature state of the film.

    Attributes
    ----------
    temperature : ndarray (n_theta, n_axial)
        Film temperature [K] (uniform for ``effective``).
    max_temperature : float
        [K].
    outlet_temperature : float
        Flux-weighted mean temperature of the oil leaving the film (to the grooves and through
        the bearing ends) [K]; for ``effective`` the outlet temperature of the heat balance.
    power_loss : float
        Viscous dissipation in the film [W].
    inlet_flow : float
        Flow entering the film from grooves / holes (or created at film reformation) [m^3/s].
    side_flow : float
        Net leakage through both bearing ends [m^3/s].
    effective_viscosity : float
        Viscosity at the area-mean film temperature (``effective``: at the effective
        temperature) [Pa s].
    iterations : int
        Fixed-point iterations (0: evaluated, not iterated).
    residual : float
        Largest temperature change of the last iteration [K].
    converged : bool
    heat_balance : dict
        ``dissipation``, ``convected`` (heat carried by all flows, relative to the supply
        temperature), ``walls`` [W] and ``relative_error`` = |dissipation - convected -
        walls| / dissipation.
    mixing_temperatures : ndarray
        Temperature of each groove / hole [K].
    flipped_nodes : int
        Nodes whose film state flipped between the last two iterations (see
        :meth:`ThermalSolver.change`).
    """

    temperature: np.ndarray
    max_temperature: float
    outlet_temperature: float
    power_loss: float
    inlet_flow: float
    side_flow: float
    effective_viscosity: float
    iterations: int = 0
    residual: float = 0.0
    converged: bool = True
    heat_balance: dict = field(default_factory=dict)
    mixing_temperatures: np.ndarray = field(default_factory=lambda: np.zeros(0))
    flipped_nodes: int = 0


def _groups(boundary, n_axial):
    """Label grooves / holes (connected supply nodes, periodic in angle); groove columns
    include the two end rows."""
    sup = np.asarray(boundary.supply, dtype=bool).copy()
    m, n = sup.shape
    groove_cols = sup[:, 1:-1].all(axis=1)
    sup[groove_cols, 0] = True
    sup[groove_cols, -1] = True
    group = -np.ones((m, n), dtype=np.int64)
    count = 0
    for i0 in range(m):
        for j0 in range(n):
            if sup[i0, j0] and group[i0, j0] < 0:
                stack = [(i0, j0)]
                group[i0, j0] = count
                while stack:
                    i, j = stack.pop()
                    for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                        ii, jj = (i + di) % m, j + dj
                        if 0 <= jj < n and sup[ii, jj] and group[ii, jj] < 0:
                            group[ii, jj] = count
                            stack.append((ii, jj))
                count += 1
    return group, count


class ThermalSolver:
    """A thermal model bound to a Reynolds problem, a lubricant and a supply temperature.

    Parameters
    ----------
    problem : ReynoldsProblem
    lubricant : Lubricant
    model : ThermalModel or str
    supply_temperature : float
        Oil supply temperature [K] (also the ambient at the bearing ends).
    """

    def __init__(self, problem, lubricant: Lubricant, model, supply_temperature: float):
        if not isinstance(lubricant, Lubricant):
            raise InvalidInputError(
                f"lubricant must be a Lubricant, got {type(lubricant).__name__}")
        self.problem = problem
        self.lubricant = lubricant
        self.model = make_thermal_model(model)
        self.supply_temperature = check_positive("supply_temperature", supply_temperature, "K")
        lubricant.check_temperature(self.supply_temperature, "supply_temperature")
        t_s = self.supply_temperature
        self.rho_cp = lubricant.density_at(t_s) * lubricant.specific_heat_at(t_s)
        self.conductivity = lubricant.conductivity_at(t_s)
        self.supply_viscosity = lubricant.viscosity(t_s)
        self.group, self.n_groups = _groups(problem.boundary, problem.grid.n_axial)
        m, n = problem.grid.shape
        self._work = np.empty((9, m, n))
        self._temp = np.full((m, n), t_s)
        self._tmix = np.full(max(self.n_groups, 1), t_s)
        mdl = self.model
        if isinstance(mdl, THDModel):
            tb = mdl.bush_temperature if mdl.bush_temperature is not None else t_s
            tj = mdl.journal_temperature if mdl.journal_temperature is not None else t_s
            self.params = np.array([self.rho_cp, self.conductivity,
                                    1.0 if mdl.axial_conduction else 0.0, mdl.bush_htc,
                                    mdl.journal_htc, tb, tj, t_s, mdl.carry_over,
                                    mdl.energy_tolerance, float(mdl.max_sweeps)])
        else:
            self.params = np.array([self.rho_cp, self.conductivity, 0.0, 0.0, 0.0, t_s, t_s,
                                    t_s, mdl.carry_over, 1e-6, 5000.0])
        self.free = self.group < 0

    def reset(self) -> None:
        """Forget the last temperature field (next solve starts from the supply temperature)."""
        self._temp[:] = self.supply_temperature
        self._tmix[:] = self.supply_temperature

    # -- viscosity from temperature ----------------------------------------------------------
    def viscosity_of(self, temperature, clamp: bool = False):
        """Viscosity [Pa s] of the lubricant at ``temperature`` [K], with a clear error if the
        film leaves the lubricant's valid range.

        ``clamp=True`` (intermediate fixed-point iterates only) evaluates the law at the
        temperature clipped to its range instead: the first iterate, computed with the supply
        viscosity everywhere, can be hundreds of kelvin too hot; only the converged field is
        checked (:meth:`check_converged`).
        """
        if clamp:
            t = np.clip(np.asarray(temperature, dtype=float), self.lubricant.t_min,
                        self.lubricant.t_max)
            out = self.lubricant.viscosity_law._mu(t)
            return float(out) if np.ndim(out) == 0 else out
        try:
            return self.lubricant.viscosity(temperature)
        except InvalidInputError as exc:
            raise InvalidInputError(
                f"{exc} (film temperature of the {self.model.name} model, supply "
                f"{self.supply_temperature:g} K)") from None

    def film_state(self, pressure) -> np.ndarray:
        """Boolean field: True where the film is cavitated (same rule as ``film_outputs``)."""
        from uqrotor.kernels import energy as ke  # numba: only when a film is heated

        prob = self.problem
        if prob.cavitation != "reynolds":
            return np.zeros(pressure.shape, dtype=bool)
        p_cav = prob.geometry.cavitation_pressure
        scale = max(float(np.max(np.abs(pressure))), 1.0)
        cav = pressure <= p_cav + ke.CAV_BLEND * scale
        cav &= ~prob.boundary.fixed.astype(bool)
        return cav

    def change(self, temperature, previous, cavitated, previous_cavitated):
        """Largest temperature change [K] between two iterations (all nodes), and the number
        of nodes whose film state (full / cavitated) changed between them (information: the
        free boundary still moving).

        The energy kernel blends full and striated film over a thin pressure band
        (:func:`uqrotor.kernels.energy.film_fill`), so the temperature is continuous in the
        pressure; with the sharp switch the film reformation node jumped by ~10 K when the
        free boundary moved by one cell and the iteration cycled.
        """
        if previous is None:
            return math.inf, 0
        n_flip = int(np.count_nonzero(cavitated != previous_cavitated))
        return float(np.max(np.abs(temperature - previous))), n_flip

    def relax(self, mu_old, mu_target, r=None):
        """Under-relaxed viscosity ``exp((1 - r) ln mu_old + r ln mu_target)``."""
        r = self.model.relaxation if r is None else r
        if r == 1.0:
            return np.array(mu_target, dtype=float)
        return np.exp((1.0 - r) * np.log(mu_old) + r * np.log(mu_target))

    # -- the fixed point -----------------------------------------------------------------------
    def start_iteration(self) -> None:
        """Reset the adaptive relaxation of a new fixed-point iteration."""
        self._damp = 1.0
        self._last_change = math.inf
        self.relaxation_history = []

    def relaxation_factor(self, tsol: ThermalSolution, change: float) -> float:
        """Relaxation of this iteration: ``min(relaxation, 1 / (1 + s)) * damp``.

        ``s = ln(mu(T_s) / mu(T_mean))`` is the slope of the map ``ln mu -> ln mu(T(mu))``
        for a film whose temperature rise is proportional to its viscosity (dissipation
        ``mu U^2 / h``): the map contracts by ``1 - r (1 + s)``, so ``r = 1 / (1 + s)`` is the
        optimum (0.57 for the paper-004 bearing at 4000 rpm, 0.2 for a hot VG 68 film).
        ``damp`` halves whenever the temperature change grows (down to 1/64).
        """
        t = tsol.temperature
        free = self.free
        t_mean = float(np.mean(t[free])) if free.any() else float(np.mean(t))
        if isinstance(self.model, EffectiveTemperatureModel):
            t_mean = tsol.heat_balance["effective_temperature"]
        mu_mean = self.viscosity_of(t_mean, clamp=True)
        slope = max(math.log(self.supply_viscosity / mu_mean), 0.0)
        if change > self._last_change and len(self.relaxation_history) >= 2:
            self._damp = max(self._damp * 0.5, 1.0 / 64.0)
        self._last_change = change
        r = min(self.model.relaxation, 1.0 / (1.0 + slope)) * self._damp
        self.relaxation_history.append(r)
        return r

    def update_viscosity(self, tsol: ThermalSolution, change: float) -> None:
        """Set the problem's viscosity one relaxed step towards the one of ``tsol``."""
        prob = self.problem
        r = self.relaxation_factor(tsol, change)
        prob.set_viscosity(self.relax(prob.viscosity, self.target_viscosity(tsol), r))

    def check_converged(self, tsol: ThermalSolution) -> None:
        """Raise InvalidInputError if the converged film leaves the lubricant's range."""
        self.viscosity_of(tsol.temperature)
        if isinstance(self.model, EffectiveTemperatureModel):
            self.viscosity_of(tsol.max_temperature)

    # -- temperature for a given pressure field ---------------------------------------------
    def _state(self, x, y, speed, tilt):
        return np.array([x, y, tilt[0], tilt[1], 0.0, 0.0, 0.0, 0.0, speed])

    def temperature(self, pressure, x, y, speed, tilt=(0.0, 0.0)) -> ThermalSolution:
        """Temperature of the film for a converged pressure field at a journal state.

        ``thd``: one energy solve on the current viscosity field of the problem (warm-started
        from the last temperature field). ``effective``: the heat-balance temperature.
        Raises ConvergenceError if the energy solve does not converge.
        """
        from uqrotor.kernels import energy as ke  # numba: only when a film is heated

        prob = self.problem
        state = self._state(x, y, speed, tilt)
        cav_mode = 1 if prob.cavitation == "reynolds" else 0
        if isinstance(self.model, THDModel):
            stats = np.zeros(ke.STATS_SIZE)
            status = ke.energy_solve(pressure, prob.boundary.fixed, prob.viscosity, prob._mfac,
                                     prob.extra_thickness, prob.geo, state, prob.trig,
                                     cav_mode, self.group, self.n_groups, self.params,
                                     self._temp, self._tmix, stats, self._work)
            if status != 0:
                raise ConvergenceError(
                    f"film energy equation did not converge in {int(stats[9])} sweeps (last "
                    f"change {stats[10]:.3g} K, tolerance {self.model.energy_tolerance:g} K)",
                    iterations=int(stats[9]), residual=float(stats[10]))
            return self._thd_solution(stats)
        return self._effective(pressure, state, cav_mode)

    def _thd_solution(self, stats) -> ThermalSolution:
        temp = self._temp.copy()
        dis = float(stats[0])
        convected = float(stats[1] - stats[2] + stats[3] + stats[4])
        walls = float(stats[5])
        err = abs(dis - convected - walls) / dis if dis > 0 else 0.0
        free = self.free
        t_mean = float(np.mean(temp[free])) if free.any() else self.supply_temperature
        return ThermalSolution(
            temperature=temp, max_temperature=float(temp.max()),
            outlet_temperature=float(stats[8]), power_loss=dis, inlet_flow=float(stats[6]),
            side_flow=float(stats[7]),
            effective_viscosity=float(self.viscosity_of(t_mean, clamp=True)),
            heat_balance={"dissipation": dis, "convected": convected, "walls": walls,
                          "relative_error": err, "to_grooves": float(stats[1]),
                          "from_grooves": float(stats[2]), "side": float(stats[3]),
                          "sinks": float(stats[4]), "created_flow": float(stats[11]),
                          "recirculated_flow": float(stats[12]),
                          "groove_arrival_flow": float(stats[13])},
            mixing_temperatures=self._tmix[: self.n_groups].copy())

    def flows(self, pressure, state, cav_mode):
        """Dissipation [W], inlet flow and side flow [m^3/s] of a pressure field."""
        from uqrotor.kernels import energy as ke  # numba: only when a film is heated

        prob = self.problem
        m, n = prob.grid.shape
        w = self._work
        fend = np.zeros((m, 2))
        dis = ke.energy_fluxes(pressure, prob.boundary.fixed, self.group, prob.viscosity,
                               prob._mfac, prob.extra_thickness, prob.geo, state, prob.trig,
                               cav_mode, w[0], w[1], fend, w[2], w[3], w[8], w[4])
        fth = w[0]
        group = self.group
        if self.n_groups > 0:
            # flow leaving the grooves / holes into the film (theta faces)
            g_here = group >= 0
            g_next = np.roll(g_here, -1, axis=0)
            leave = g_here & ~g_next & (fth > 0)
            back = ~g_here & g_next & (fth < 0)
            q_in = float(fth[leave].sum() - fth[back].sum())
        else:
            q_in = float(np.max(fth.sum(axis=1)))
        q_side = float(np.sum(np.maximum(fend, 0.0)))
        return float(dis), q_in, q_side

    def _effective(self, pressure, state, cav_mode) -> ThermalSolution:
        dis, q_in, q_side = self.flows(pressure, state, cav_mode)
        return self.effective_solution(dis, q_in, q_side)

    def effective_solution(self, dis, q_in, q_side) -> ThermalSolution:
        """The ``effective`` model's heat balance for a dissipation [W], inlet and side flow
        [m^3/s] (from a pressure field, or from a film table: ``docs/design/film_table.md``).
        """
        mdl = self.model
        t_s = self.supply_temperature
        if not q_in > 0:
            raise ConvergenceError("effective thermal model: no flow enters the film "
                                   f"(inlet flow {q_in:g} m^3/s)")
        dt = dis / (self.rho_cp * q_in)
        q_side_c = min(max(q_side, 0.0), q_in)
        a = mdl.carry_over * (q_in - q_side_c) / q_in
        if a >= 1.0 - 1e-12:
            raise ConvergenceError(
                "effective thermal model: no fresh oil enters the film (side flow "
                f"{q_side:g} m^3/s, carry-over {mdl.carry_over:g}): the temperature has no "
                "steady state")
        t_in = t_s + a * dt / (1.0 - a)
        t_out = t_in + dt
        fraction = getattr(mdl, "fraction", 0.5)
        t_eff = t_in + fraction * dt
        m, n = self.problem.grid.shape
        temp = np.full((m, n), t_eff)
        self._temp[:] = t_eff
        heat = self.rho_cp * (q_side_c * (t_out - t_s) + (1 - mdl.carry_over)
                              * (q_in - q_side_c) * (t_out - t_s))
        return ThermalSolution(
            temperature=temp, max_temperature=float(t_out), outlet_temperature=float(t_out),
            power_loss=dis, inlet_flow=q_in, side_flow=q_side,
            effective_viscosity=float(self.viscosity_of(t_eff, clamp=True)),
            heat_balance={"dissipation": dis, "convected": float(heat), "walls": 0.0,
                          "relative_error": abs(dis - heat) / dis if dis > 0 else 0.0,
                          "effective_temperature": float(t_eff), "inlet_temperature":
                          float(t_in)},
            mixing_temperatures=np.full(self.n_groups, t_in))

    def target_viscosity(self, tsol: ThermalSolution):
        """Viscosity field [Pa s] implied by a temperature solution."""
        if isinstance(self.model, THDModel):
            return self.viscosity_of(tsol.temperature, clamp=True)
        return np.full(self.problem.grid.shape,
                       self.viscosity_of(tsol.heat_balance["effective_temperature"],
                                         clamp=True))

    # -- coupled solve at a fixed journal position -------------------------------------------
    def solve_at(self, x, y, speed, *, tilt=(0.0, 0.0), reset: bool = True):
        """Reynolds + thermal fixed point at a fixed journal position.

        Returns ``(ReynoldsSolution, ThermalSolution)``; the problem keeps the converged
        viscosity field. Raises ConvergenceError after ``max_iterations``.
        """
        prob = self.problem
        if reset:
            self.reset()
            prob.set_viscosity(self.supply_viscosity)
        if not self.model.active:
            sol = prob.solve(x, y, 0.0, 0.0, speed, tilt=tilt)
            return sol, self.isothermal_solution(sol.pressure, x, y, speed, tilt)
        return self.fixed_point(lambda: (prob.solve(x, y, 0.0, 0.0, speed, tilt=tilt), x, y),
                                speed, tilt)

    def fixed_point(self, solve, speed, tilt=(0.0, 0.0), where: str = ""):
        """Thermal fixed point around a Reynolds solve.

        ``solve()`` returns ``(ReynoldsSolution, x, y)`` at the current viscosity field (a
        solve at a fixed position, or a Newton equilibrium); then the temperature, the film
        state and a relaxed viscosity update, until the temperature change is <= the model's
        tolerance. Returns ``(ReynoldsSolution, ThermalSolution)``; raises ConvergenceError
        after ``max_iterations`` (``where`` is added to its message).
        """
        t_prev = cav_prev = None
        change = math.inf
        mdl = self.model
        self.start_iteration()
        for it in range(1, mdl.max_iterations + 1):
            sol, x, y = solve()
            tsol = self.temperature(sol.pressure, x, y, speed, tilt)
            cav = self.film_state(sol.pressure)
            change, n_flip = self.change(tsol.temperature, t_prev, cav, cav_prev)
            t_prev, cav_prev = tsol.temperature, cav
            tsol.iterations = it
            tsol.residual = change
            tsol.flipped_nodes = n_flip
            if change <= mdl.tolerance:
                self.check_converged(tsol)
                return sol, tsol
            self.update_viscosity(tsol, change)
        raise ConvergenceError(
            f"{mdl.name} thermal iteration did not converge in {mdl.max_iterations} iterations "
            f"(last temperature change {change:.3g} K, tolerance {mdl.tolerance:g} K){where}; "
            "lower the relaxation or raise max_iterations", iterations=mdl.max_iterations,
            residual=change)

    def isothermal_solution(self, pressure, x, y, speed, tilt=(0.0, 0.0)) -> ThermalSolution:
        """Flows and power of a pressure field with the film at the supply temperature."""
        cav_mode = 1 if self.problem.cavitation == "reynolds" else 0
        dis, q_in, q_side = self.flows(pressure, self._state(x, y, speed, tilt), cav_mode)
        m, n = self.problem.grid.shape
        t_s = self.supply_temperature
        return ThermalSolution(
            temperature=np.full((m, n), t_s), max_temperature=t_s, outlet_temperature=t_s,
            power_loss=dis, inlet_flow=q_in, side_flow=q_side,
            effective_viscosity=float(np.mean(self.problem.viscosity)))
