"""Dimensionless film-force tables: the finite-length Reynolds film at closed-form cost.

For a rigid, aligned, isothermal journal with a constant viscosity, Swift-Stieber (or no)
cavitation and ambient supply and cavitation pressures, the Reynolds right-hand side is
``(c/2) s sin(theta - phi - beta)`` with the squeeze vector ``(a, b) = (eps (omega - 2 phi'),
2 eps') = s (cos beta, sin beta)``: the pressure is ``s`` times a field that depends on the
state only through ``(eps, phi, beta)``. :class:`FilmTable` tabulates the dimensionless force
``f = F / (mu s L R^3 / c^2)`` in the eccentric frame over those three variables from
:class:`~uqrotor.physics.bearing.reynolds.ReynoldsProblem` solves, on a grid refined until an
independent check against direct solves meets the tolerance, and interpolates it with a C2
tensor cubic spline (:mod:`uqrotor.kernels.film_table`). Steady-film outputs (friction
torque, side and inlet flow, dissipation, peak pressure) are tabulated over ``(eps, phi)``.

The quasi-steady mass-conserving film (``cavitation="jfo"``) carries its cavitated content
with the spin alone, so its force depends on the spin and the squeeze separately: a fourth
variable ``gamma = atan2(s, omega)`` (up to ``atan(squeeze_ratio_max)``), the same spline in
four dimensions, and its own default settings (:data:`JFO_SETTINGS`).

Tables are keyed by a hash of everything that defines them (the clearance-, size- and
viscosity-free geometry, the Reynolds grid, the cavitation model, the solver tolerance and
the table settings) and cached on disk (:func:`cache_directory`). Design, the scaling
identity, the limits and the measured accuracy: ``docs/design/film_table.md``.

:func:`film_table_for` is the entry point (memoised, cached, built on demand);
``JournalBearing(..., model="table")`` uses it through
:class:`~uqrotor.physics.bearing.table_film.TableFilm`.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
import time
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from uqrotor.errors import ConvergenceError, InvalidInputError, UqrotorWarning
from uqrotor.kernels import film_table as kt
from uqrotor.physics.bearing.geometry import BearingGeometry
from uqrotor.physics.bearing.grid import Grid
from uqrotor.physics.bearing.reynolds import ReynoldsProblem
from uqrotor.validation import check_int, check_range

__all__ = [
    "TABLE_VERSION",
    "JFO_SETTINGS",
    "default_settings",
    "kappa_of",
    "jfo_reference_state",
    "TableSettings",
    "FilmTable",
    "FilmTableFallbackWarning",
    "cache_directory",
    "check_tabulable",
    "film_table_for",
    "phi_period",
    "reference_state",
    "table_key",
]

#: bumped whenever the tabulated quantity, the variables or the build rule change
TABLE_VERSION = 2
#: the table's ``tolerance`` holds up to this eccentricity ratio, ``top_tolerance`` above
ACCURACY_ECCENTRICITY = 0.95
#: steady channels: friction torque, side flow (end-row Poiseuille flow, as the operating
#: point's), inlet flow, dissipation, peak pressure, leakage (the energy equation's end-face
#: outflow, as the thermal heat balance's)
STEADY_CHANNELS = ("friction_torque", "side_flow", "inlet_flow", "dissipation",
                   "max_pressure", "leakage")
_REF_VISCOSITY = 1.0  # Pa s of the reference solves (scales out)
#: the steady outputs use this many times the force table's eps intervals
STEADY_REFINEMENT = 4
_memo: dict[str, FilmTable] = {}
#: what a table can be built for ('jfo': the quasi-steady film, not its film memory)
CAVITATION_MODELS = ("reynolds", "none", "jfo")
#: settings that only JFO tables use (left out of the other tables' keys)
_JFO_SETTINGS = ("n_gamma", "squeeze_ratio_max", "max_fail_fraction")
#: the gamma = 0 nodes (spin without squeeze: the force per unit s is a limit there) are
#: solved at this gamma; the force is smooth in gamma, so the node is off by O(1e-4)
GAMMA_ZERO = 1e-4


class FilmTableFallbackWarning(UqrotorWarning):
    """A table bearing met a state outside its table and used the direct Reynolds solve."""


@dataclass(frozen=True)
class TableSettings:
    """What a table is built to (part of its key).

    Parameters
    ----------
    eps_max : float
        Top of the eccentricity range, (0, 0.995]; states at or above it are not tabulated.
    tolerance : float
        Required largest force error at the check states with eps <= 0.95 (uniform in
        ``u = -ln(1 - eps)``, ``phi``, ``beta``), relative to the local force magnitude but
        never less than the steady force at the same position (:meth:`FilmTable._check`).
    top_tolerance : float
        The same for 0.95 < eps < ``eps_max``, where the Reynolds grid itself resolves the
        narrow pressure peak poorly and its solution ripples with the journal angle.
    n_eps, n_phi, n_beta : int
        Initial node counts (``n_eps`` odd >= 7; ``n_phi`` even >= 8, or 0: one node per
        grid cell of the symmetry period, at least 8; ``n_beta`` even >= 8).
    max_nodes : int
        Node budget; the build stops refining there (the measured error is recorded and a
        warning names it).
    n_check : int
        Independent random check states of the acceptance test.
    weight_power : float
        The spline holds ``(1 - eps^2)^p f`` (the force grows like ``(1 - eps)^-(2..2.5)``).
    seed : int
        Seed of the check states.
    n_gamma : int
        JFO tables only: initial node count (>= 5) of ``gamma = atan2(s, omega)`` on
        ``[0, atan(squeeze_ratio_max)]`` (0: spin without squeeze).
    max_fail_fraction : float
        Fraction of the check states allowed above their tolerance, [0, 0.2] (0: the
        largest error meets it). The JFO default allows a few: its force has kinks where
        the film's topology changes, which no smooth interpolant resolves to 0.5 %.
    squeeze_ratio_max : float
        JFO tables only: the largest squeeze-vector magnitude per unit spin ``s / omega``
        tabulated, (0, 100]. Beyond it (a squeeze-dominated film, where the cavitated
        content is barely transported and the force varies sharply) and at negative spins
        the direct solve serves the state (transients: status 5).
    """

    eps_max: float = 0.98
    tolerance: float = 4e-3
    top_tolerance: float = 3e-2
    n_eps: int = 13
    n_phi: int = 0
    n_beta: int = 16
    max_nodes: int = 1_500_000
    n_check: int = 400
    weight_power: float = 2.0
    seed: int = 20240611
    n_gamma: int = 9
    squeeze_ratio_max: float = 3.0
    max_fail_fraction: float = 0.0

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "eps_max", check_range("eps_max", self.eps_max, 0.0, 0.995,
                                          low_inclusive=False))
        set_(self, "tolerance", check_range("tolerance", self.tolerance, 0.0, 0.1,
                                            low_inclusive=False))
        set_(self, "top_tolerance", check_range("top_tolerance", self.top_tolerance, 0.0,
                                                0.5, low_inclusive=False))
        n_eps = check_int("n_eps", self.n_eps, minimum=7)
        if n_eps % 2 == 0:
            raise InvalidInputError(f"n_eps must be odd (nodes halve for the error estimate), "
                                    f"got {n_eps}")
        set_(self, "n_eps", n_eps)
        n_phi = check_int("n_phi", self.n_phi, minimum=0)
        if n_phi and (n_phi < 8 or n_phi % 2):
            raise InvalidInputError(f"n_phi must be 0 (automatic) or even >= 8, got {n_phi}")
        set_(self, "n_phi", n_phi)
        n_beta = check_int("n_beta", self.n_beta, minimum=8)
        if n_beta % 2:
            raise InvalidInputError(f"n_beta must be even, got {n_beta}")
        set_(self, "n_beta", n_beta)
        set_(self, "max_nodes", check_int("max_nodes", self.max_nodes, minimum=100))
        set_(self, "n_check", check_int("n_check", self.n_check, minimum=10))
        set_(self, "weight_power", check_range("weight_power", self.weight_power, 0.0, 4.0))
        set_(self, "seed", check_int("seed", self.seed, minimum=0))
        set_(self, "n_gamma", check_int("n_gamma", self.n_gamma, minimum=5))
        set_(self, "max_fail_fraction", check_range("max_fail_fraction",
                                                    self.max_fail_fraction, 0.0, 0.2))
        set_(self, "squeeze_ratio_max", check_range("squeeze_ratio_max",
                                                    self.squeeze_ratio_max, 0.0, 100.0,
                                                    low_inclusive=False))


#: the defaults of a JFO table: 0.5 % (the squeeze-vector tables' criterion) at all but 2 %
#: of 1000 check states, 5 % above eps 0.95, up to 3 M nodes. The mass-conserving force has
#: kinks where the film's topology changes (cavitated zones appear, re-formation moves with
#: the squeeze), so the worst of the random check states stays at a few % while the median
#: error is 0.01-0.03 % (docs/design/film_table.md, "JFO tables")
JFO_SETTINGS = TableSettings(tolerance=5e-3, top_tolerance=5e-2, max_fail_fraction=0.02,
                             n_check=1000, max_nodes=3_000_000)


def default_settings(cavitation: str) -> TableSettings:
    """The settings a table is built to when none are given: :class:`TableSettings` (the
    squeeze-vector films), :data:`JFO_SETTINGS` for 'jfo'."""
    return JFO_SETTINGS if cavitation == "jfo" else TableSettings()


# -- what can be tabulated ------------------------------------------------------------------
def check_tabulable(geometry: BearingGeometry, cavitation: str, viscosity=None) -> None:
    """Raise InvalidInputError unless the film scales as the table assumes.

    Needs ``cavitation`` 'reynolds', 'none' or 'jfo' (the quasi-steady mass-conserving
    film: a four-variable table), zero gauge supply and cavitation pressures (a fixed
    pressure does not scale with ``mu omega``) and, if given, a constant viscosity.
    """
    if cavitation not in CAVITATION_MODELS:
        raise InvalidInputError(
            f"cavitation must be one of {', '.join(map(repr, CAVITATION_MODELS))} for model "
            f"'table', got {cavitation!r}")
    if geometry.supply_pressure != 0.0 or geometry.cavitation_pressure != 0.0:
        raise InvalidInputError(
            f"supply_pressure and cavitation_pressure must be 0 Pa for model 'table' (a fixed "
            f"boundary pressure does not scale with mu s (R/c)^2), got supply_pressure "
            f"{geometry.supply_pressure:g} Pa, cavitation_pressure "
            f"{geometry.cavitation_pressure:g} Pa; use model 'finite'")
    if viscosity is not None and np.ndim(viscosity) != 0:
        raise InvalidInputError("viscosity must be a constant for model 'table', got a field")


def phi_period(problem: ReynoldsProblem) -> float:
    """Smallest rotation [rad] that maps the discrete bush onto itself: ``2 pi k / m`` for
    the smallest ``k`` with the Dirichlet mask and pressures invariant under a shift of
    ``k`` nodes (``k = 1`` for a full bush, ``m / 2`` for two equal grooves 180 deg apart)."""
    b = problem.boundary
    m = b.fixed.shape[0]
    for k in range(1, m + 1):
        if m % k == 0 and np.array_equal(np.roll(b.fixed, k, axis=0), b.fixed) and \
                np.array_equal(np.roll(b.pressure, k, axis=0), b.pressure):
            return 2.0 * math.pi * k / m
    return 2.0 * math.pi  # pragma: no cover - k = m always matches


def table_key(geometry: BearingGeometry, grid: Grid, cavitation: str, solver_tolerance: float,
              settings: TableSettings) -> dict:
    """Everything that defines a table, free of clearance, size and viscosity (they scale
    out): L/D, the layout and groove angles [deg], holes relative to D and L, the grid, the
    cavitation model, the SOR tolerance, the settings and :data:`TABLE_VERSION`."""
    g = geometry
    return {
        "version": TABLE_VERSION,
        "length_to_diameter": round(g.length / g.diameter, 12),
        "layout": g.layout,
        "groove_width_deg": round(g.groove_width_deg, 12) if g.layout != "full" else None,
        "groove_centres_deg": [round(math.degrees(a), 9) for a in g.groove_centres_rad],
        "supply_holes": [[round(h.diameter / g.diameter, 12), round(h.angle_deg, 9),
                          round(h.axial_position / g.length, 12)] for h in g.supply_holes],
        "grid": [grid.n_theta, grid.n_axial],
        "cavitation": cavitation,
        "solver_tolerance": float(solver_tolerance),
        "settings": {k: v for k, v in asdict(settings).items()
                     if cavitation == "jfo" or k not in _JFO_SETTINGS},
    }


def _hash(key: dict) -> str:
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:20]


def cache_directory(path=None) -> Path:
    """Table cache folder: ``path``, else ``$UQROTOR_CACHE``, else
    ``~/.cache/uqrotor/film_tables``."""
    if path is not None:
        return Path(path)
    env = os.environ.get("UQROTOR_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "uqrotor" / "film_tables"


# -- reference solves -------------------------------------------------------------------------
def reference_state(eps, phi, beta, clearance):
    """Journal state ``(x, y, vx, vy, omega)`` [m, m/s, rad/s] with squeeze vector
    ``s (cos beta, sin beta)``, ``s`` = 1 rad/s, at no spin (``omega = 0``: the tangential
    part comes from ``phi' = -cos(beta) / (2 eps)``, which stays finite as eps -> 0 as the
    velocity ``v_t = -c cos(beta) / 2``)."""
    c = clearance
    cp, sp = math.cos(phi), math.sin(phi)
    vr = 0.5 * c * math.sin(beta)
    vt = -0.5 * c * math.cos(beta)
    return (eps * c * cp, eps * c * sp, vr * cp - vt * sp, vr * sp + vt * cp, 0.0)


def _eccentric(force, phi):
    cp, sp = math.cos(phi), math.sin(phi)
    return force[0] * cp + force[1] * sp, -force[0] * sp + force[1] * cp


_worker_problems: dict = {}


def _problem(setup) -> ReynoldsProblem:
    key = repr(setup)
    prob = _worker_problems.get(key)
    if prob is None:
        geometry, grid, cavitation, tolerance, max_iterations = setup
        prob = ReynoldsProblem(geometry, grid, _REF_VISCOSITY, cavitation=cavitation,
                               tolerance=tolerance, max_iterations=max_iterations)
        _worker_problems.clear()
        _worker_problems[key] = prob
    return prob


def kappa_of(grid: Grid) -> float:
    """``sin(dtheta / 2) / (dtheta / 2)`` of a grid: the factor its face-difference Couette
    term puts on the spin (the squeeze vector is ``(eps kappa omega - 2 v_t / c, 2 v_r /
    c)`` on that grid)."""
    half = math.pi / grid.n_theta
    return math.sin(half) / half


def jfo_reference_state(eps, phi, beta, gamma, clearance, kappa):
    """Journal state ``(x, y, vx, vy, omega)`` [m, m/s, rad/s] of a JFO table node: squeeze
    vector ``s (cos beta, sin beta)`` with ``s = sin(gamma)`` and spin ``omega = cos(gamma)``
    [rad/s] (``gamma = 0`` is solved at :data:`GAMMA_ZERO`)."""
    g = max(gamma, GAMMA_ZERO)
    s, w = math.sin(g), math.cos(g)
    c = clearance
    cp, sp = math.cos(phi), math.sin(phi)
    vr = 0.5 * c * s * math.sin(beta)
    vt = 0.5 * c * (eps * kappa * w - s * math.cos(beta))
    return (eps * c * cp, eps * c * sp, vr * cp - vt * sp, vr * sp + vt * cp, w), s


def _solve_lines(setup, lines):
    """Dimensionless forces along lines of the last table axis: ``lines`` = [(eps, phi,
    head, values)] (``head`` = () and ``values`` the betas of a squeeze-vector table;
    ``head`` = (beta,) and ``values`` the gammas of a JFO table); returns a list of
    (n_values, 2) arrays, total SOR sweeps and the largest residual.

    Calls the kernel directly (the states are valid by construction), warm-started along
    each line; a solve that does not converge raises ConvergenceError.
    """
    from uqrotor.kernels.reynolds import STATUS_CONVERGED

    prob = _problem(setup)
    jfo = prob.cavitation == "jfo"
    c = prob.geometry.radial_clearance
    r, L = prob.geometry.radius, prob.geometry.length
    scale = _REF_VISCOSITY * L * r**3 / c**2
    kappa = kappa_of(prob.grid)
    out, sweeps, worst = [], 0, 0.0
    state = np.zeros(9)
    for eps, phi, head, values in lines:
        p = prob.initial_pressure()
        cold = True
        vals = np.empty((len(values), 2))
        for k, v in enumerate(values):
            s_k = 1.0
            if jfo:
                (x, y, vx, vy, w), s_k = jfo_reference_state(eps, phi, head[0], v, c, kappa)
            else:
                x, y, vx, vy, w = reference_state(eps, phi, v, c)
            state[0], state[1], state[4], state[5], state[8] = x, y, vx, vy, w
            fx, fy, _, _, it, res, status, _ = prob._kernel(p, state, cold)
            if status != STATUS_CONVERGED:
                where = (f"beta {head[0]:.6g} rad, gamma {v:.6g} rad" if jfo
                         else f"beta {v:.6g} rad")
                raise ConvergenceError(
                    f"film table: {prob.cavitation} solve at eps {eps:.6g}, phi {phi:.6g} rad, "
                    f"{where} did not converge in {it} sweeps (residual {res:.3g}, status "
                    f"{status}); refine the grid or raise max_iterations",
                    iterations=int(it), residual=float(res))
            cold = False
            vals[k] = np.array(_eccentric((fx, fy), phi)) / s_k
            sweeps += int(it)
            worst = max(worst, float(res))
        out.append(vals / scale)
    return out, sweeps, worst


def _steady_point(setup, eps, phi):
    """Steady channels at (eps, phi), spin 1 rad/s, normalised (see :data:`STEADY_CHANNELS`)."""
    from uqrotor.physics.bearing.journal_bearing import film_outputs
    from uqrotor.physics.bearing.lubricant import get_lubricant
    from uqrotor.physics.bearing.thermal import ThermalSolver

    prob = _problem(setup)
    g = prob.geometry
    c, r, L = g.radial_clearance, g.radius, g.length
    x, y = eps * c * math.cos(phi), eps * c * math.sin(phi)
    sol = None
    if eps > 0.0:
        sol = prob.solve(x, y, 0.0, 0.0, 1.0)
        p, sweeps = sol.pressure, sol.iterations
    else:
        p, sweeps = np.zeros(prob.grid.shape), 0  # concentric, no squeeze: no pressure
    mu = _REF_VISCOSITY
    if prob.cavitation == "jfo":
        # the mass-conserving film: shear on its film fraction, the supply inflow of the
        # discrete balance; no energy equation runs on it (model 'table' refuses thermal
        # models with 'jfo'), so dissipation is the friction power and leakage the side flow
        fill = sol.film_fraction if sol is not None else None
        post = film_outputs(prob, p, (x, y), 1.0, fill=fill)
        q_in = (prob.flows(sol, x, y, 0.0, 0.0, 1.0)["supply_inflow"] if sol is not None
                else 0.0)
        torque = post["friction_torque"] * c / (mu * L * r**3)
        side = post["side_flow"] / (c * r * r)
        return np.array([torque, side, q_in / (c * r * r), torque,
                         float(p.max()) * c * c / (mu * r * r), side]), sweeps
    ts = getattr(prob, "_table_flows", None)
    if ts is None:
        # the flows of the energy equation (dissipation, inlet flow); the lubricant is unused
        # by them (the viscosity comes from the problem)
        ts = prob._table_flows = ThermalSolver(prob, get_lubricant("ISO-VG-32"),
                                               "isothermal", 313.15)
    post = film_outputs(prob, p, (x, y), 1.0)
    cav = 1 if prob.cavitation == "reynolds" else 0
    dis, q_in, q_side = ts.flows(p, np.array([x, y, 0, 0, 0, 0, 0, 0, 1.0]), cav)
    return np.array([post["friction_torque"] * c / (mu * L * r**3),
                     post["side_flow"] / (c * r * r), q_in / (c * r * r),
                     dis * c / (mu * L * r**3), float(p.max()) * c * c / (mu * r * r),
                     q_side / (c * r * r)]), sweeps


def _solve_steady(setup, points):
    out, sweeps = [], 0
    for eps, phi in points:
        v, n = _steady_point(setup, eps, phi)
        out.append(v)
        sweeps += n
    return out, sweeps


def _run_parallel(fun, setup, chunks, n_jobs, bar, sizes):
    """``fun(setup, chunk)`` over chunks with joblib (in this process for one job); the
    tqdm ``bar`` advances by ``sizes[i]`` solves per chunk."""
    bar.total = (bar.total or 0) + int(sum(sizes))
    bar.refresh()
    results = []
    if n_jobs == 1 or len(chunks) == 1:
        for ch, n in zip(chunks, sizes):
            results.append(fun(setup, ch))
            bar.update(n)
    else:
        from joblib import Parallel, delayed

        par = Parallel(n_jobs=n_jobs, return_as="generator")
        for res, n in zip(par(delayed(fun)(setup, ch) for ch in chunks), sizes):
            results.append(res)
            bar.update(n)
    return results


def _chunks(items, n_jobs, limit=64):
    """Split a work list into chunks (a few per job, at most ``limit`` items each)."""
    size = max(1, min(limit, len(items) // (4 * n_jobs) or 1))
    return [items[i:i + size] for i in range(0, len(items), size)]


# -- splines -----------------------------------------------------------------------------------
def _periodic_spline(x, values, period, axis):
    """Uniform periodic cubic interpolation along ``axis``: ``(knots, coefficients)`` in
    scipy's layout (``n + 7`` knots, ``n + 3`` coefficients, the last 3 repeating the first).

    The collocation matrix is circulant, ``y_i = (d_{i-1} + 4 d_i + d_{i+1}) / 6`` with
    ``d_i = c_{i+1}``, so the solve is one FFT along the axis (scipy's periodic
    ``make_interp_spline`` loops over the other axes in Python).
    """
    n = x.size
    h = period / n
    lam = (4.0 + 2.0 * np.cos(2.0 * math.pi * np.arange(n) / n)) / 6.0
    shape = [1] * values.ndim
    shape[axis] = n
    d = np.fft.ifft(np.fft.fft(values, axis=axis) / lam.reshape(shape), axis=axis).real
    c = np.take(d, np.arange(-1, n + 2) % n, axis=axis)
    knots = x[0] + h * np.arange(-3, n + 4)
    return knots, c


def _spline_coefficients(axes, values, periodic_lengths):
    """Tensor cubic interpolation coefficients: axes with period 0 not-a-knot, the others
    periodic with the given periods (uniform nodes). Returns ``(knots, coefficients)``."""
    from scipy.interpolate import make_interp_spline

    knots = []
    c = values
    for ax, x in enumerate(axes):
        if not periodic_lengths[ax]:
            sp = make_interp_spline(x, c, k=3, axis=ax)
            # scipy keeps the interpolation axis first in the coefficients
            t, c = np.asarray(sp.t, dtype=float), np.moveaxis(np.asarray(sp.c), 0, ax)
        else:
            t, c = _periodic_spline(x, c, periodic_lengths[ax], ax)
        knots.append(t)
    return knots, np.ascontiguousarray(c)


def _force_scale(g):
    """Error scale of each node: ``max(|g(u, phi, beta)|, |g(u, phi, 0)|)``, the local force
    magnitude but never less than the steady force at the same position and ``s`` (JFO
    tables: ``max(|g(u, phi, beta, gamma)|, |g(u, phi, 0, gamma)|)``)."""
    mag = np.linalg.norm(g, axis=-1)
    if mag.ndim == 3:  # (u, phi, beta): beta = 0 is node 0
        return np.maximum(mag, mag[:, :, :1])
    return np.maximum(mag, mag[:, :, :1, :])  # (u, phi, beta, gamma): beta = 0, same gamma


class FilmTable:
    """A dimensionless film-force table of one bearing geometry, grid and cavitation model.

    Build with :meth:`build` (or :func:`film_table_for`: memoised and cached); evaluate with
    :meth:`force`, :meth:`force_jacobian`, :meth:`steady`; :attr:`packed` gives the arrays
    of the numba kernels.

    Attributes
    ----------
    key : dict
        :func:`table_key` of the table; :attr:`digest` its hash.
    u, phi, beta : ndarray
        Nodes: ``u = -ln(1 - eps)`` (from 0 to ``-ln(1 - eps_max)``), ``phi`` relative to
        ``phi0`` over one period [rad], ``beta`` over [0, 2 pi) [rad].
    gamma : ndarray or None
        JFO tables: nodes of ``gamma = atan2(s, omega)`` on ``[0, atan(squeeze_ratio_max)]``
        [rad]; else None.
    values : ndarray (n_u, n_phi, n_beta, 2), JFO (n_u, n_phi, n_beta, n_gamma, 2)
        ``f = (F_r, F_t) / (mu s L R^3 / c^2)`` at the nodes.
    steady_u : ndarray
        ``u`` nodes of the steady outputs (:data:`STEADY_REFINEMENT` x denser).
    steady_values : ndarray (n_steady_u, n_phi, 6)
        :data:`STEADY_CHANNELS` at ``beta = 0`` per unit spin: torque ``T c / (mu omega L
        R^3)``, flows ``Q / (omega c R^2)``, dissipation ``P c / (mu omega^2 L R^3)``, peak
        pressure ``p c^2 / (mu omega R^2)``.
    info : dict
        Build record: ``build_seconds``, ``n_solves``, ``sweeps``, ``max_residual``,
        ``estimates`` (per-axis error estimates), ``check_error_max``,
        ``check_error_p99``, ``check_error_max_eps95`` (relative to ``|F|``),
        ``n_check``, ``phi0``, ``phi_period``, ``accepted`` (the check met the tolerance).
    """

    def __init__(self, key, u, phi, beta, values, steady_values, info, *, steady_u=None,
                 gamma=None):
        self.key = key
        self.digest = _hash(key)
        self.u = np.asarray(u, dtype=float)
        self.steady_u = self.u if steady_u is None else np.asarray(steady_u, dtype=float)
        self.phi = np.asarray(phi, dtype=float)
        self.beta = np.asarray(beta, dtype=float)
        self.jfo = key["cavitation"] == "jfo"
        if self.jfo and gamma is None:
            raise InvalidInputError("a JFO film table needs its gamma nodes, got None")
        self.gamma = np.asarray(gamma, dtype=float) if self.jfo else None
        self.values = np.asarray(values, dtype=float)
        self.steady_values = np.asarray(steady_values, dtype=float)
        self.info = dict(info)
        self.settings = TableSettings(**key["settings"])
        self._pack()

    # -- properties ----------------------------------------------------------------------------
    @property
    def eps_max(self) -> float:
        """Top of the tabulated eccentricity range."""
        return self.settings.eps_max

    @property
    def shape(self) -> tuple[int, ...]:
        """Node counts (n_eps, n_phi, n_beta), JFO: (n_eps, n_phi, n_beta, n_gamma)."""
        return self.values.shape[:-1]

    @property
    def axes(self) -> tuple[np.ndarray, ...]:
        """The node vectors: ``(u, phi, beta)``, JFO ``(u, phi, beta, gamma)``."""
        if self.jfo:
            return self.u, self.phi, self.beta, self.gamma
        return self.u, self.phi, self.beta

    @property
    def periods(self) -> tuple[float, ...]:
        """Period of each axis, 0 for the not-a-knot (non-periodic) ones."""
        period = float(self.info["phi_period"])
        return (0.0, period, 2.0 * math.pi, 0.0) if self.jfo else (0.0, period, 2.0 * math.pi)

    def __repr__(self) -> str:
        n = self.shape
        return (f"FilmTable({self.key['layout']}, L/D {self.key['length_to_diameter']:g}, grid "
                f"{self.key['grid'][0]}x{self.key['grid'][1]}, {self.key['cavitation']}, nodes "
                f"{'x'.join(map(str, n))}, eps < {self.eps_max:g}, check error "
                f"{self.info.get('check_error_max', math.nan):.2e})")

    def _pack(self):
        p = self.settings.weight_power
        w = _weight(self.u, p)
        g = self.values * w.reshape((-1,) + (1,) * (self.values.ndim - 1))
        gs = self.steady_values * _weight(self.steady_u, p)[:, None, None]
        period = float(self.info["phi_period"])
        # three mirror nodes at eps < 0, so the spline runs smoothly through eps = 0: the
        # state (-eps, phi, beta) is (eps, phi + pi, beta + pi) seen from the opposite frame,
        # f(-eps, phi, beta) = -f(eps, phi + pi, beta + pi) (JFO: gamma unchanged). (Not for
        # the steady outputs: side flow and peak pressure grow like |eps|, a cone at the
        # centre.)
        n_phi = self.phi.size
        k_phi = int(round((math.pi % period) / period * n_phi)) % n_phi
        ghost = -np.roll(np.roll(g[1:4], -k_phi, axis=1), -(self.beta.size // 2),
                         axis=2)[::-1]
        u_ghost = -np.log1p(-np.expm1(-self.u[1:4]))[::-1]  # -ln(1 + eps_k)
        u_all = np.concatenate([u_ghost, self.u])
        kn, cf = _spline_coefficients([u_all, *self.axes[1:]], np.concatenate([ghost, g]),
                                      list(self.periods))
        skn, scf = _spline_coefficients([self.steady_u, self.phi], gs, [0.0, period])
        parts, offs = [], []
        pos = 0
        for arr in (*kn, cf.ravel(), *skn, scf.ravel()):
            offs.append(pos)
            parts.append(arr.ravel())
            pos += arr.size
        tf = np.concatenate(parts)
        nk = len(kn)  # force-spline knot vectors: offs[:nk], coefficients offs[nk]
        ti = np.array([cf.shape[0], cf.shape[1], cf.shape[2], 2, offs[0], offs[1], offs[2],
                       offs[nk], scf.shape[0], scf.shape[1], scf.shape[2], offs[nk + 1],
                       offs[nk + 2], offs[nk + 3],
                       kt.MODE_JFO if self.jfo else kt.MODE_REYNOLDS,
                       cf.shape[3] if self.jfo else 0, offs[3] if self.jfo else 0],
                      dtype=np.int64)
        kappa = kappa_of(Grid(*self.key["grid"]))
        tp = np.array([self.eps_max, p, float(self.info["phi0"]), period, kappa,
                       float(self.gamma[-1]) if self.jfo else 0.0])
        self._ti, self._tp, self._tf = ti, tp, tf

    @property
    def packed(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(ti, tp, tf)`` of :mod:`uqrotor.kernels.film_table`."""
        return self._ti, self._tp, self._tf

    # -- evaluation ------------------------------------------------------------------------------
    def force(self, x, y, vx, vy, omega, viscosity, radius, length, clearance):
        """``(Fx, Fy, status)`` [N] at a journal state (SI units; status 3: out of range)."""
        return kt.table_force(self._ti, self._tp, self._tf, float(x), float(y), float(vx),
                              float(vy), float(omega), float(viscosity), float(radius),
                              float(length), float(clearance))

    def force_jacobian(self, x, y, vx, vy, omega, viscosity, radius, length, clearance):
        """``(Fx, Fy, jac, status)``: ``jac[i, k] = dF_i/dq_k``, ``q = (x, y, vx, vy)``."""
        jac = np.zeros((2, 4))
        fx, fy, st = kt.table_force_jacobian(
            self._ti, self._tp, self._tf, float(x), float(y), float(vx), float(vy),
            float(omega), float(viscosity), float(radius), float(length), float(clearance),
            jac)
        return fx, fy, jac, st

    def dimensionless(self, eps, phi, *velocity) -> np.ndarray:
        """Interpolated ``f = (f_r, f_t)`` at one ``(eps, phi [rad], beta [rad])``, JFO
        tables at one ``(eps, phi, beta, gamma [rad])``."""
        if self.jfo:
            beta, gamma = velocity
            out = np.empty((2, 5))
            kt.table_dimensionless4(self._ti, self._tp, self._tf, float(eps), float(phi),
                                    float(beta), float(gamma), out)
            return out[:, 0].copy()
        (beta,) = velocity
        f = np.empty(2)
        df = np.empty((2, 3))
        kt.table_dimensionless(self._ti, self._tp, self._tf, float(eps), float(phi),
                               float(beta), f, df)
        return f

    def steady(self, eps, phi, omega, viscosity, radius, length, clearance) -> dict:
        """Steady-film outputs at ``(eps, phi)`` [-, rad] and spin ``omega`` [rad/s]:
        ``friction_torque`` [N m], ``friction_power`` [W], ``side_flow``, ``inlet_flow``,
        ``leakage`` [m^3/s], ``dissipation`` [W], ``max_pressure`` [Pa] (see
        :data:`STEADY_CHANNELS`)."""
        out = np.empty(len(STEADY_CHANNELS))
        st = kt.table_steady(self._ti, self._tp, self._tf, float(eps), float(phi), out)
        if st != kt.STATUS_OK:
            raise InvalidInputError(
                f"eps must be in [0, {self.eps_max:g}) for the table's steady outputs, got "
                f"{eps:g}")
        mu, r, L, c, w = viscosity, radius, length, clearance, omega
        torque = out[0] * mu * w * L * r**3 / c
        return {"friction_torque": torque, "friction_power": torque * w,
                "side_flow": out[1] * w * c * r * r, "inlet_flow": out[2] * w * c * r * r,
                "dissipation": out[3] * mu * w * w * L * r**3 / c,
                "max_pressure": out[4] * mu * w * r * r / (c * c),
                "leakage": out[5] * w * c * r * r}

    # -- persistence ---------------------------------------------------------------------------
    def save(self, path) -> Path:
        """Write the table (nodes, values, key, info) as ``.npz``; returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + f".{os.getpid()}.tmp.npz")
        extra = {"gamma": self.gamma} if self.jfo else {}
        np.savez_compressed(tmp, u=self.u, phi=self.phi, beta=self.beta, values=self.values,
                            steady_values=self.steady_values, steady_u=self.steady_u,
                            key=json.dumps(self.key, sort_keys=True),
                            info=json.dumps(self.info, sort_keys=True), **extra)
        os.replace(tmp, path)
        return path

    @classmethod
    def load(cls, path) -> FilmTable:
        """Read a table written by :meth:`save`."""
        with np.load(Path(path), allow_pickle=False) as d:
            key = json.loads(str(d["key"]))
            info = json.loads(str(d["info"]))
            return cls(key, d["u"], d["phi"], d["beta"], d["values"], d["steady_values"], info,
                       steady_u=d["steady_u"], gamma=d["gamma"] if "gamma" in d else None)

    # -- build -----------------------------------------------------------------------------------
    @classmethod
    def build(cls, geometry: BearingGeometry, grid: Grid, cavitation: str = "reynolds", *,
              solver_tolerance: float = 1e-5, max_iterations: int = 20000,
              settings: TableSettings | None = None, n_jobs: int | None = None,
              progress: bool = True) -> FilmTable:
        """Build a table from Reynolds solves (no cache; see :func:`film_table_for`).

        Grid rule: start from ``settings``' node counts; check the spline against direct
        solves at random states (:meth:`_check`); while more than ``max_fail_fraction`` of
        them (default none) exceed their tolerance (``tolerance`` up to eps 0.95,
        ``top_tolerance`` above), halve the node spacing of the axis whose
        leave-every-other-node error estimate is largest near the failing states (until the
        node budget: then a warning). Parallel over ``n_jobs`` joblib workers
        (default: all cores; 1: in this process).
        """
        settings = default_settings(cavitation) if settings is None else settings
        check_tabulable(geometry, cavitation)
        t_start = time.perf_counter()
        n_jobs = (os.cpu_count() or 1) if n_jobs is None else check_int("n_jobs", n_jobs,
                                                                         minimum=1)
        setup = (geometry, grid, cavitation, float(solver_tolerance), int(max_iterations))
        prob = _problem(setup)
        period = phi_period(prob)
        phi0 = float(prob.boundary.theta0)
        cells = int(round(period / (2.0 * math.pi / grid.n_theta)))
        n_phi = settings.n_phi or max(8, cells + cells % 2)
        u_max = -math.log1p(-settings.eps_max)
        jfo = cavitation == "jfo"
        u = np.linspace(0.0, u_max, settings.n_eps)
        if jfo:
            # the mass-conserving force is not smooth at the centre (it grows like eps |eps|
            # where the cavitated zone shifts with eps): four extra nodes below the first one
            u = np.union1d(u, u[1] * np.array([0.125, 0.25, 0.45, 0.7]))
        axes = [u, np.arange(n_phi) * (period / n_phi),
                np.arange(settings.n_beta) * (2.0 * math.pi / settings.n_beta)]
        periods = (0.0, period, 2.0 * math.pi)
        if jfo:
            axes.append(np.linspace(0.0, math.atan(settings.squeeze_ratio_max),
                                    settings.n_gamma))
            periods += (0.0,)
        stats = {"n_solves": 0, "sweeps": 0, "max_residual": 0.0}
        key = table_key(geometry, grid, cavitation, solver_tolerance, settings)
        base_info = {"phi0": phi0, "phi_period": period}

        from tqdm.auto import tqdm

        bar = tqdm(total=0, desc=f"film table ({cavitation} solves)", unit="solve",
                   disable=None if progress else True, leave=False)

        def solve(sel):
            """Forces on the tensor grid of the node vectors ``sel`` (lines along the last)."""
            eps = -np.expm1(-sel[0])
            heads = [()] if len(sel) == 3 else [(float(r),) for r in sel[2]]
            lines = [(float(e), float(phi0 + p), h, sel[-1]) for e in eps for p in sel[1]
                     for h in heads]
            chunks = _chunks(lines, n_jobs)
            res = _run_parallel(_solve_lines, setup, chunks, n_jobs, bar,
                                [len(ch) * sel[-1].size for ch in chunks])
            vals = [v for r in res for v in r[0]]
            stats["n_solves"] += len(lines) * sel[-1].size
            stats["sweeps"] += sum(r[1] for r in res)
            stats["max_residual"] = max([stats["max_residual"]] + [r[2] for r in res])
            return np.array(vals).reshape(*(a.size for a in sel), 2)

        values = solve(axes)
        while True:
            zeros = np.zeros((4, axes[1].size, len(STEADY_CHANNELS)))
            table = cls(key, axes[0], axes[1], axes[2], values, zeros, base_info,
                        steady_u=np.linspace(0.0, u_max, 4),
                        gamma=axes[3] if jfo else None)
            check, points = cls._check(setup, table, settings, n_jobs, bar)
            stats["n_solves"] += check["n_check"]
            fail = points["error"] > points["tolerance"]
            if fail.mean() <= settings.max_fail_fraction:
                break
            g = values * _weight(axes[0], settings.weight_power).reshape(
                (-1,) + (1,) * (values.ndim - 1))
            local = {ax: _local_estimate(ax, axes, g, periods, points, fail)
                     for ax in range(len(axes))}
            worst = max(local, key=local.get)
            # every refinement (about) doubles the nodes
            if values[..., 0].size * 2 > settings.max_nodes:
                break
            values, axes = _refine(values, axes, periods, [worst], solve)
        # steady outputs (2-D: cheap) on 4x the eps nodes: side flow and peak pressure grow
        # like eps from the centre, a cone the force normalisation does not have
        u, phi = axes[0], axes[1]
        u_s = np.linspace(0.0, u_max, STEADY_REFINEMENT * (u.size - 1) + 1)
        pts = [(float(e), float(phi0 + p)) for e in -np.expm1(-u_s) for p in phi]
        chunks = _chunks(pts, n_jobs, limit=256)
        res = _run_parallel(_solve_steady, setup, chunks, n_jobs, bar,
                            [len(ch) for ch in chunks])
        bar.close()
        steady = np.array([v for r in res for v in r[0]]).reshape(u_s.size, phi.size,
                                                                  len(STEADY_CHANNELS))
        stats["sweeps"] += sum(r[1] for r in res)
        stats["n_solves"] += len(pts)
        info = {**stats, **check, **base_info, "n_jobs": n_jobs,
                "shape": [a.size for a in axes],
                "accepted": bool(fail.mean() <= settings.max_fail_fraction),
                "check_fail_fraction": float(fail.mean()),
                "build_seconds": time.perf_counter() - t_start}
        table = cls(key, u, phi, axes[2], values, steady, info, steady_u=u_s,
                    gamma=axes[3] if jfo else None)
        if not info["accepted"]:
            warnings.warn(
                f"film table reached its node budget ({settings.max_nodes}) with check errors "
                f"{info['check_error_max_eps95']:.3g} (eps <= 0.95, tolerance "
                f"{settings.tolerance:g}) and {info['check_error_max_top']:.3g} (above, "
                f"tolerance {settings.top_tolerance:g}), {info['check_fail_fraction']:.1%} of the "
                f"check states above their tolerance (allowed "
                f"{settings.max_fail_fraction:.1%}); raise max_nodes or the tolerances",
                FilmTableFallbackWarning, stacklevel=2)
        return table

    @staticmethod
    def _check(setup, table, settings, n_jobs, bar):
        """Force errors of the table at random states against direct solves.

        ``n_check`` states uniform in ``(u, phi, beta)`` (JFO: ``(u, phi, beta, gamma)``) and
        ``n_check / 4`` steady states (``beta = 0``, JFO also ``gamma = atan(eps kappa)``: the
        equilibria): error ``|f_table - f_direct|`` over
        ``max(|f_direct|, |f(eps, phi, 0)|)`` (the local force magnitude, but never less than
        the steady force at the same position and squeeze magnitude). Returns the summary
        (``check_error_max``, ``_p99``, ``_max_eps95`` over eps <= 0.95, ``_max_top`` above,
        ``_max_steady`` over the steady states, ``check_local_error_p50``: the median error
        over the local ``|f|``) and the per-state arrays.
        """
        rng = np.random.default_rng(settings.seed)
        n = settings.n_check
        n_steady = max(n // 4, 1)
        u_max = table.u[-1]
        uu = rng.uniform(0.0, u_max, n + n_steady)
        eps = -np.expm1(-uu)
        phi0 = table.info["phi0"]
        ph = rng.uniform(0.0, table.info["phi_period"], n + n_steady)
        vel = [np.concatenate([rng.uniform(0.0, 2.0 * math.pi, n), np.zeros(n_steady)])]
        names = ("beta",)
        if table.jfo:
            # the steady states: no velocity, s = eps kappa omega
            kappa = float(table.packed[1][4])
            vel.append(np.concatenate([rng.uniform(0.0, float(table.gamma[-1]), n),
                                       np.arctan(eps[n:] * kappa)]))
            names = ("beta", "gamma")
        heads = list(zip(*vel[:-1])) if table.jfo else [()] * (n + n_steady)
        lines = [(float(e), float(phi0 + p), h, np.array([v]))
                 for e, p, h, v in zip(eps, ph, heads, vel[-1])]
        chunks = _chunks(lines, n_jobs, limit=256)
        res = _run_parallel(_solve_lines, setup, chunks, n_jobs, bar, [len(c) for c in chunks])
        direct = np.array([v[0] for r in res for v in r[0]])
        tab = np.array([table.dimensionless(e, phi0 + p, *v)
                        for e, p, *v in zip(eps, ph, *vel)])
        if table.jfo:
            rest = [(0.0, math.atan(e * kappa)) for e in eps]
        else:
            rest = [(0.0,)] * eps.size
        steady = np.array([np.linalg.norm(table.dimensionless(e, phi0 + p, *r))
                           for e, p, r in zip(eps, ph, rest)])
        mag = np.linalg.norm(direct, axis=1)
        diff = np.linalg.norm(tab - direct, axis=1)
        err = diff / np.maximum(mag, steady)
        low = eps <= ACCURACY_ECCENTRICITY
        tol = np.where(low, settings.tolerance, settings.top_tolerance)
        summary = {
            "check_error_max": float(err.max()),
            "check_error_p99": float(np.percentile(err, 99)),
            "check_error_max_eps95": float(err[low].max()) if low.any() else 0.0,
            "check_error_max_top": float(err[~low].max()) if (~low).any() else 0.0,
            "check_error_max_steady": float(err[n:].max()),
            "check_local_error_p50": float(np.median(diff / mag)),
            "n_check": int(n + n_steady)}
        return summary, {"u": uu, "phi": ph, **dict(zip(names, vel)), "error": err,
                         "tolerance": tol}


def _weight(u, p):
    """Spline weight ``(1 - eps^2)^p`` at ``u = -ln(1 - eps)``."""
    eps = -np.expm1(-np.asarray(u, dtype=float))
    return (1.0 - eps * eps) ** p


def _refine(values, axes, periods, which, solve):
    """Halve the node spacing of the axes ``which`` (solves at the new nodes only): a
    periodic axis gains the nodes shifted by half a spacing, the others the midpoints.
    Returns the merged ``(values, axes)``."""
    axes = list(axes)
    for ax in which:
        x = axes[ax]
        if periods[ax]:
            new = x + 0.5 * (periods[ax] / x.size)
            merged_x = np.arange(2 * x.size) * (periods[ax] / (2 * x.size))
        else:
            new = 0.5 * (x[:-1] + x[1:])
            merged_x = np.empty(2 * x.size - 1)
            merged_x[0::2], merged_x[1::2] = x, new
        sel = list(axes)
        sel[ax] = new
        v_new = solve(sel)
        shape = list(values.shape)
        shape[ax] = merged_x.size
        merged = np.empty(shape)
        idx_old = [slice(None)] * values.ndim
        idx_new = [slice(None)] * values.ndim
        idx_old[ax], idx_new[ax] = slice(0, None, 2), slice(1, None, 2)
        merged[tuple(idx_old)], merged[tuple(idx_new)] = values, v_new
        values = merged
        axes[ax] = merged_x
    return values, axes


def _local_estimate(axis, axes, g, periods, points, fail) -> float:
    """Leave-every-other-node error estimate of ``axis`` near the failing check states: the
    largest estimate (over the force scale, see :func:`_force_scale`) at the omitted nodes
    nearest to each failing state (nearest nodes on the other axes), over all of them."""
    from scipy.interpolate import BSpline, make_interp_spline

    x = axes[axis]
    if x.size < (8 if periods[axis] else 7):
        return 0.0
    keep = np.take(g, np.arange(0, x.size, 2), axis=axis)
    left = np.take(g, np.arange(1, x.size, 2), axis=axis)
    if not periods[axis]:
        est = make_interp_spline(x[0::2], keep, k=3, axis=axis)(x[1::2])
    else:
        t, c = _periodic_spline(x[0::2], keep, periods[axis], axis)
        est = np.moveaxis(BSpline(t, np.moveaxis(c, axis, 0), 3,
                                  extrapolate="periodic")(x[1::2]), 0, axis)
    scale = np.take(_force_scale(g), np.arange(1, x.size, 2), axis=axis)
    err = np.linalg.norm(est - left, axis=-1) / np.maximum(scale, 1e-300)
    idx = []
    names = ("u", "phi", "beta", "gamma")[:len(axes)]
    for ax, name in enumerate(names):
        xs = axes[ax] if ax != axis else axes[ax][1::2]
        q = points[name][fail]
        if not periods[ax]:
            k = np.abs(q[:, None] - xs[None, :]).argmin(axis=1)
        else:
            d = (q[:, None] - xs[None, :] + 0.5 * periods[ax]) % periods[ax] - 0.5 * periods[ax]
            k = np.abs(d).argmin(axis=1)
        idx.append(k)
    return float(np.max(err[tuple(idx)]))


def film_table_for(geometry: BearingGeometry, grid: Grid, cavitation: str = "reynolds", *,
                   solver_tolerance: float = 1e-5, max_iterations: int = 20000,
                   settings: TableSettings | None = None, cache=None, n_jobs=None,
                   progress: bool = True) -> FilmTable:
    """The table of a bearing: from memory, else the disk cache, else built and cached.

    ``cache``: folder (default :func:`cache_directory`), or False for no disk cache. A build
    shows a tqdm bar and then its time, solves, nodes and check error on stderr (when stderr
    is a terminal and ``progress``); the same numbers are in ``table.info``.
    """
    settings = default_settings(cavitation) if settings is None else settings
    if not isinstance(settings, TableSettings):
        raise InvalidInputError(f"settings must be a TableSettings, got {settings!r}")
    if cache is not None and cache is not False and not isinstance(cache, (str, os.PathLike)):
        raise InvalidInputError(f"cache must be a folder path, None or False, got {cache!r}")
    check_tabulable(geometry, cavitation)
    key = table_key(geometry, grid, cavitation, solver_tolerance, settings)
    digest = _hash(key)
    if digest in _memo:
        return _memo[digest]
    path = None
    if cache is not False:
        path = cache_directory(cache) / f"film_table_{digest}.npz"
        if path.exists():
            try:
                table = FilmTable.load(path)
            except (OSError, ValueError, KeyError):
                table = None  # unreadable (partial, old format): rebuild below
            if table is not None and table.key == key:
                _memo[digest] = table
                return table
    table = FilmTable.build(geometry, grid, cavitation, solver_tolerance=solver_tolerance,
                            max_iterations=max_iterations, settings=settings, n_jobs=n_jobs,
                            progress=progress)
    if path is not None:
        try:
            table.save(path)
        except OSError:
            path = None  # a read-only cache costs a rebuild next time, not a failure
    _memo[digest] = table
    if progress and sys.stderr.isatty():
        i = table.info
        print(f"film table built in {i['build_seconds']:.1f} s ({i['n_solves']} Reynolds solves "
              f"on {i['n_jobs']} workers, nodes {'x'.join(map(str, table.shape))}, check error "
              f"{i['check_error_max_eps95']:.2g} up to eps 0.95)"
              + (f", cached as {path}" if path is not None else ", not cached"),
              file=sys.stderr)
    return table
