"""The film table behind ``JournalBearing(model="table")``: forces, coefficients, equilibrium.

:class:`TableFilm` binds a :class:`~uqrotor.physics.bearing.film_table.FilmTable` (built or
loaded on first use) to a bearing and counts the calls the table could not serve. The
functions here are what :class:`~uqrotor.physics.bearing.journal_bearing.JournalBearing`
runs for ``model="table"``:

- :func:`table_force`: the film force; at or above the table's ``eps_max`` the direct
  (warm-started) Reynolds solve, counted in ``TableFilm.fallbacks["eccentricity"]``;
- :func:`table_coefficients`: ``K = -dF/dq``, ``C = -dF/dq'`` from the analytic derivative
  of the interpolant (same fallback);
- :func:`table_equilibrium`: Newton with the analytic Jacobian, the operating point's film
  outputs from the table's steady channels; with the ``effective`` thermal model, the fixed
  point on the effective viscosity (the table's dissipation and flows feed the heat balance).

A tilted journal (``equilibrium(..., tilt=...)``) and an equilibrium at or beyond ``eps_max``
are served by the ``finite`` code path (counted under ``'tilt'`` and ``'eccentricity'``).
Design and accuracy: ``docs/design/film_table.md``.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from uqrotor.errors import ConvergenceError, EquilibriumError, InvalidInputError
from uqrotor.kernels.film_table import STATUS_OK, STATUS_VELOCITY_RANGE
from uqrotor.physics.bearing.film_table import (
    FilmTable,
    FilmTableFallbackWarning,
    TableSettings,
    check_tabulable,
    film_table_for,
    table_key,
)

__all__ = ["TableFilm", "table_force", "table_coefficients", "table_equilibrium"]

#: relative force imbalance of the table equilibrium (the interpolant is smooth: Newton
#: converges quadratically far below the table's own error)
NEWTON_TOLERANCE = 1e-10


class TableFilm:
    """The table of a bearing, evaluated in SI units, with a count of its fallbacks.

    Parameters
    ----------
    geometry, grid, cavitation, solver_tolerance, max_iterations
        The bearing's Reynolds problem (what the table is built from).
    table : FilmTable, optional
        A ready table (checked against the bearing's key); default: :func:`film_table_for`
        on first use (memory, then the disk cache, else a build).
    settings, cache, n_jobs, progress
        Passed to :func:`film_table_for`.

    Attributes
    ----------
    fallbacks : dict
        Calls served by the direct Reynolds solve instead of the table, by reason:
        ``'eccentricity'`` (at or above the table's ``eps_max``), ``'tilt'`` (a tilted
        journal), ``'velocity'`` (a JFO table's state beyond its squeeze ratio, or at a
        negative spin). The first of each reason warns (:class:`FilmTableFallbackWarning`).
    calls : int
        Table evaluations.
    """

    def __init__(self, geometry, grid, cavitation, solver_tolerance, max_iterations, *,
                 table: FilmTable | None = None, settings: TableSettings | None = None,
                 cache=None, n_jobs=None, progress: bool = True):
        check_tabulable(geometry, cavitation)
        if settings is not None and not isinstance(settings, TableSettings):
            raise InvalidInputError(f"table_settings must be a TableSettings, got {settings!r}")
        if table is not None and not isinstance(table, FilmTable):
            raise InvalidInputError(f"film_table must be a FilmTable, got {table!r}")
        if table is not None:
            expect = table_key(geometry, grid, cavitation, solver_tolerance, table.settings)
            if table.key != expect:
                raise InvalidInputError(
                    "film_table must be built for this bearing's dimensionless geometry, grid, "
                    f"cavitation and tolerance ({expect}), got a table keyed {table.key}")
        self.geometry = geometry
        self.grid = grid
        self.cavitation = cavitation
        self._args = dict(solver_tolerance=solver_tolerance, max_iterations=max_iterations,
                          settings=settings, cache=cache, n_jobs=n_jobs, progress=progress)
        self._table = table
        self.fallbacks = {"eccentricity": 0, "tilt": 0, "velocity": 0}
        self.calls = 0
        self._warned: set = set()

    @property
    def table(self) -> FilmTable:
        """The table (built or loaded on first use)."""
        if self._table is None:
            self._table = film_table_for(self.geometry, self.grid, self.cavitation,
                                         **self._args)
        return self._table

    def fallback(self, reason: str, detail: str) -> None:
        """Count (and the first time, warn about) one direct-solve fallback."""
        self.fallbacks[reason] = self.fallbacks.get(reason, 0) + 1
        if reason not in self._warned:
            self._warned.add(reason)
            warnings.warn(f"film table: {detail}; the direct Reynolds solve serves it (counted "
                          "in bearing.table_film.fallbacks)", FilmTableFallbackWarning,
                          stacklevel=4)

    def parameters(self, viscosity) -> tuple[float, float, float, float]:
        """``(viscosity, radius, length, clearance)`` of the kernels [Pa s, m, m, m]."""
        g = self.geometry
        return float(viscosity), g.radius, g.length, g.radial_clearance

    def force(self, x, y, vx, vy, speed, viscosity):
        """``(Fx, Fy, status)`` [N] (status 3: out of the table's range)."""
        self.calls += 1
        return self.table.force(x, y, vx, vy, speed, *self.parameters(viscosity))

    def force_jacobian(self, x, y, vx, vy, speed, viscosity):
        """``(Fx, Fy, jac (2, 4), status)``, ``jac = dF/d(x, y, vx, vy)``."""
        self.calls += 1
        return self.table.force_jacobian(x, y, vx, vy, speed, *self.parameters(viscosity))


def _viscosity(bearing) -> float:
    return float(bearing.problem.viscosity.flat[0])


def _count_fallback(bearing, status, x, y, speed) -> None:
    """Count one state the table cannot serve, by its reason."""
    tf = bearing.table_film
    c = bearing.radial_clearance
    if status == STATUS_VELOCITY_RANGE:
        tf.fallback("velocity",
                    f"squeeze-vector magnitude above {tf.table.settings.squeeze_ratio_max:g} "
                    f"times the spin {speed:.4g} rad/s (or a negative spin): beyond the JFO "
                    f"table")
        return
    tf.fallback("eccentricity",
                f"eccentricity ratio {math.hypot(x, y) / c:.4g} >= the table's eps_max "
                f"{tf.table.eps_max:g}")


def table_force(bearing, x, y, vx, vy, speed) -> tuple[float, float]:
    """Film force (Fx, Fy) [N] of a table bearing (state validated by the caller)."""
    tf = bearing.table_film
    fx, fy, status = tf.force(x, y, vx, vy, speed, _viscosity(bearing))
    if status == STATUS_OK:
        return fx, fy
    _count_fallback(bearing, status, x, y, speed)
    return bearing.direct_force(x, y, vx, vy, speed)


def table_coefficients(bearing, x, y, speed, vx=0.0, vy=0.0):
    """``(K, C)`` [N/m, N s/m] of a table bearing at a state: minus the analytic Jacobian."""
    tf = bearing.table_film
    _, _, jac, status = tf.force_jacobian(x, y, vx, vy, speed, _viscosity(bearing))
    if status != STATUS_OK:
        _count_fallback(bearing, status, x, y, speed)
        sol = bearing.problem.solve(x, y, vx, vy, speed)
        return bearing._finite_coefficients(sol, x, y, vx, vy, speed)
    return -jac[:, :2].copy(), -jac[:, 2:].copy()


def _newton(bearing, w_vec, omega, q, s_num, max_iterations):
    """Newton on ``F(q) + W = 0`` with the table; ``(q, jac, it, rnorm)`` or None when the
    search needs the journal at or above ``eps_max``."""
    tf = bearing.table_film
    c = bearing.radial_clearance
    top = tf.table.eps_max
    mu = _viscosity(bearing)
    wmag = float(np.hypot(*w_vec))

    def imbalance(qq):
        fx, fy, jac, status = tf.force_jacobian(qq[0], qq[1], 0.0, 0.0, omega, mu)
        return status, np.array([fx, fy]) + w_vec, jac

    status, r, jac = imbalance(q)
    if status != STATUS_OK:
        return None
    rnorm = float(np.hypot(*r)) / wmag
    it = 0
    while rnorm > NEWTON_TOLERANCE:
        if it >= max_iterations:
            raise EquilibriumError(
                f"table equilibrium not found in {max_iterations} Newton iterations (force "
                f"imbalance {rnorm:.3g} of the load, eps {np.hypot(*q) / c:.4f}) at "
                f"S = {s_num:.4g}")
        it += 1
        (j00, j01), (j10, j11) = jac[0, :2], jac[1, :2]
        det = j00 * j11 - j01 * j10
        if not det != 0.0:
            raise EquilibriumError(
                f"table equilibrium: singular film stiffness at eps {np.hypot(*q) / c:.4f} "
                f"(S = {s_num:.4g})")
        step = np.array([-(j11 * r[0] - j01 * r[1]) / det, -(-j10 * r[0] + j00 * r[1]) / det])
        alpha = 1.0
        for _ in range(40):
            trial = q + alpha * step
            if float(np.hypot(*trial)) / c < top:
                st_t, r_t, jac_t = imbalance(trial)
                rn_t = float(np.hypot(*r_t)) / wmag
                if rn_t < rnorm or alpha < 1e-6:
                    break
            alpha *= 0.5
        else:
            return None  # every trial step leaves the table: the equilibrium lies above it
        if rn_t >= rnorm:
            if float(np.hypot(*q)) / c > 0.9 * top:
                return None
            raise EquilibriumError(
                f"table equilibrium search stalled at eps {np.hypot(*q) / c:.4f} (force "
                f"imbalance {rnorm:.3g} of the load) at S = {s_num:.4g}")
        q, r, jac, rnorm = trial, r_t, jac_t, rn_t
    return q, jac, it, rnorm


def table_equilibrium(bearing, w_vec, omega, s_num, q0, max_iterations):
    """Operating point of a table bearing, or None when the equilibrium lies at or above the
    table's ``eps_max`` (the caller then solves it directly, counted as a fallback).

    Thermal model ``effective``: fixed point on the (uniform) viscosity, the heat balance
    fed by the table's dissipation, inlet and side flow at the current equilibrium
    (:meth:`ThermalSolver.effective_solution`), relaxed as the direct model does.
    """
    c = bearing.radial_clearance
    q = np.asarray(q0, dtype=float).copy()
    top = bearing.table_film.table.eps_max
    if np.hypot(*q) / c > 0.95 * top:
        q *= 0.95 * top * c / np.hypot(*q)
    th = bearing.thermal
    thermal = th is not None and bearing.thermal_model.active
    tsol = None
    if not thermal:
        out = _newton(bearing, w_vec, omega, q, s_num, max_iterations)
        if out is None:
            return None
        q, jac, it, rnorm = out
    else:
        th.reset()
        bearing.problem.set_viscosity(th.supply_viscosity)
        th.start_iteration()
        t_prev = None
        it_total = 0
        mdl = th.model
        no_cav = np.zeros(bearing.grid.shape, dtype=bool)
        for k in range(1, mdl.max_iterations + 1):
            out = _newton(bearing, w_vec, omega, q, s_num, max_iterations)
            if out is None:
                return None
            q, jac, it, rnorm = out
            it_total += it
            st = _steady(bearing, q, omega)
            tsol = th.effective_solution(st["dissipation"], st["inlet_flow"], st["leakage"])
            change, _ = th.change(tsol.temperature, t_prev, no_cav, no_cav)
            t_prev = tsol.temperature
            tsol.iterations, tsol.residual = k, change
            if change <= mdl.tolerance:
                th.check_converged(tsol)
                break
            th.update_viscosity(tsol, change)
        else:
            raise ConvergenceError(
                f"effective thermal iteration (film table) did not converge in "
                f"{mdl.max_iterations} iterations (last temperature change {change:.3g} K, "
                f"tolerance {mdl.tolerance:g} K) at speed {omega:g} rad/s",
                iterations=mdl.max_iterations, residual=change)
        it = it_total
    st = _steady(bearing, q, omega)
    kmat, cmat = -jac[:, :2].copy(), -jac[:, 2:].copy()
    post = {"friction_power": st["friction_power"], "side_flow": st["side_flow"]}
    eps = float(np.hypot(*q)) / c
    op = bearing._operating_point(w_vec, omega, s_num, q, kmat, cmat, post, True, it, 0, rnorm,
                                  None, st["max_pressure"], c * (1.0 - eps))
    op.grid = f"{bearing.grid} (table)"
    op.inlet_flow = st["inlet_flow"]
    if tsol is not None:
        op.thermal = tsol
        op.max_temperature = tsol.max_temperature
        op.outlet_temperature = tsol.outlet_temperature
        op.effective_viscosity = tsol.effective_viscosity
        op.thermal_iterations = tsol.iterations
        op.power_loss = tsol.power_loss
    return op


def _steady(bearing, q, omega) -> dict:
    g = bearing.geometry
    eps = float(np.hypot(*q)) / g.radial_clearance
    phi = math.atan2(q[1], q[0])
    return bearing.table_film.table.steady(eps, phi, omega, _viscosity(bearing), g.radius,
                                           g.length, g.radial_clearance)
