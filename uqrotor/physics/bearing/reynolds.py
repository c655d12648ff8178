"""Python layer of the finite-length Reynolds solver: validated calls of the numba kernels.

:class:`ReynoldsProblem` holds everything that does not change between solves of one bearing
(grid, Dirichlet mask, viscosity field, packed geometry) so a solve costs one kernel call.
:func:`optimal_relaxation` computes the SOR factor from the grid. ``cavitation='jfo'`` solves
the mass-conserving (Jakobsson-Floberg-Olsson / Elrod-Adams) problem with
:mod:`uqrotor.kernels.jfo` instead (``docs/design/jfo.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uqrotor.errors import ContactError, ConvergenceError, InvalidInputError
from uqrotor.kernels import jfo as kj
from uqrotor.kernels import reynolds as kr
from uqrotor.physics.bearing.geometry import BearingGeometry
from uqrotor.physics.bearing.grid import BoundaryConditions, Grid, build_boundary
from uqrotor.validation import check_choice, check_finite, check_positive

__all__ = [
    "CAVITATION_MODELS",
    "sparse_operator",
    "ReynoldsSolution",
    "ReynoldsProblem",
    "optimal_relaxation",
]

#: cavitation models: 'reynolds' = Swift-Stieber by projection, 'none' = full Sommerfeld,
#: 'jfo' = mass-conserving Jakobsson-Floberg-Olsson (p-theta, kernels/jfo.py)
CAVITATION_MODELS = {"none": 0, "reynolds": 1, "jfo": 2}

#: central-difference step of the JFO coefficients, relative to the clearance (positions)
#: and to clearance x speed (velocities); step study in docs/design/jfo.md
JFO_DIFFERENCE_STEP = 1e-3
#: tolerance of the perturbed JFO solves behind the difference coefficients
JFO_DIFFERENCE_TOLERANCE = 1e-8


def sparse_operator(ge, gn, free=None):
    """The discrete Reynolds operator as a SciPy CSR matrix (a readable reference).

    ``ge`` (m, n) and ``gn`` (m, n-1 or n) are the east/north face conductances divided by the
    squared spacing, as in :func:`uqrotor.kernels.reynolds.assemble`. Row ``k = i n + j`` of an
    interior node reads ``sum_nb g (p_nb - p_k)``; rows of the end rows ``j = 0, n-1`` and of
    nodes with ``free == False`` are left empty (Dirichlet). Used by the tests (against an
    independent NumPy assembly) and by ``benchmarks/`` (SciPy's sparse LU as a reference).
    """
    import scipy.sparse as sp

    m, n = ge.shape
    free = np.ones((m, n), dtype=bool) if free is None else np.asarray(free, dtype=bool)
    idx = np.arange(m * n).reshape(m, n)
    rows, cols, vals = [], [], []
    for i in range(m):
        for j in range(1, n - 1):
            if not free[i, j]:
                continue
            k = idx[i, j]
            nb = [(idx[(i + 1) % m, j], ge[i, j]), (idx[(i - 1) % m, j], ge[(i - 1) % m, j]),
                  (idx[i, j + 1], gn[i, j]), (idx[i, j - 1], gn[i, j - 1])]
            rows.append(k)
            cols.append(k)
            vals.append(-sum(v for _, v in nb))
            for kk, v in nb:
                rows.append(k)
                cols.append(kk)
                vals.append(v)
    return sp.csr_matrix((vals, (rows, cols)), shape=(m * n, m * n))


def optimal_relaxation(geometry: BearingGeometry, grid: Grid) -> float:
    """SOR over-relaxation factor from the grid (Young's formula for the model problem).

    The Jacobi spectral radius of the 5-point operator on a rectangle of ``N_theta x N_z``
    intervals is ``rho = (a cos(pi/N_theta) + b cos(pi/N_z)) / (a + b)`` with
    ``a = 1/(R dtheta)^2``, ``b = 1/dz^2``; the optimum is ``2 / (1 + sqrt(1 - rho^2))``.
    The circumferential extent is the pressurised zone: one pad between grooves, or half the
    circumference for a full bearing whose film ruptures (about 180 deg of positive pressure).
    """
    m, n = grid.shape
    dtheta = 2.0 * math.pi / m
    dz = geometry.length / (n - 1)
    a = 1.0 / (geometry.radius * dtheta) ** 2
    b = 1.0 / dz**2
    if geometry.layout == "two-axial-groove":
        n_grooves = len(geometry.groove_centres_rad)
        extent = 2.0 * math.pi / n_grooves - geometry.groove_width_rad
    else:
        extent = math.pi
    n_t = max(extent / dtheta, 2.0)
    rho = (a * math.cos(math.pi / n_t) + b * math.cos(math.pi / (n - 1))) / (a + b)
    return 2.0 / (1.0 + math.sqrt(max(1.0 - rho * rho, 0.0)))


@dataclass
class ReynoldsSolution:
    """Result of one Reynolds solve.

    Attributes
    ----------
    pressure : ndarray (n_theta, n_axial)
        Gauge pressure [Pa].
    force : ndarray (2,)
        Film force on the journal (Fx, Fy) [N], global frame.
    moment : ndarray (2,)
        Film moment on the journal (Mx, My) about the mid-plane centre [N m].
    iterations : int
        SOR sweeps.
    residual : float
        Final relative (projected) residual.
    converged : bool
        True if the residual and the force change met the tolerance.
    min_film_thickness : float
        [m].
    max_pressure : float
        [Pa].
    film_fraction : ndarray (n_theta, n_axial) or None
        Film fraction theta [-] of the mass-conserving model (``cavitation='jfo'``): 1 in the
        full film, the fraction of the gap filled with oil in the cavitated zone; None for
        the other models. ``residual`` is then the relative mass residual (jfo.md).
    """

    pressure: np.ndarray
    force: np.ndarray
    moment: np.ndarray
    iterations: int
    residual: float
    converged: bool
    min_film_thickness: float
    max_pressure: float
    film_fraction: np.ndarray | None = None

    @property
    def status(self) -> str:
        """'converged' or 'not converged'."""
        return "converged" if self.converged else "not converged"


class ReynoldsProblem:
    """A bearing's Reynolds problem on a fixed grid, ready for repeated warm-started solves.

    Parameters
    ----------
    geometry : BearingGeometry
    grid : Grid
    viscosity : float or ndarray (n_theta, n_axial)
        Dynamic viscosity [Pa s], constant or a nodal field.
    cavitation : {'reynolds', 'none', 'jfo'}
        ``reynolds``: Swift-Stieber condition by projection; ``none``: full Sommerfeld;
        ``jfo``: mass-conserving cavitation (rupture and reformation conserve mass, the
        cavitated film content is carried by Couette flow; needs a supply: grooves or holes).
        With ``jfo`` the coefficients come from central differences of the nonlinear force
        (:meth:`perturbations`).
    tolerance : float
        Relative tolerance of the stopping rule on the estimated error of the field and of
        the force (default 1e-5: solver error ~1e-5 of the force, far below the
        discretisation error of any practical grid; see bearing_numerics.md). Used by
        :meth:`solve` (equilibrium, coefficients).
    force_tolerance : float, optional
        Tolerance of the fast kernel path used for time stepping (``_kernel(...,
        fast=True)``, :meth:`JournalBearing.force`); default ``tolerance``. For explicit
        (RK4) time stepping 1e-4 is a good choice: the force error is then 20-300x below the
        discretisation error of the 64x16 ... 72x17 grids and a warm-started solve needs a
        third fewer sweeps; implicit (HHT) Newton iterations and finite-difference
        derivatives of ``force`` want the default.
    max_iterations : int
        Maximum SOR sweeps per solve (default 20000).
    extra_thickness : ndarray (n_theta, n_axial), optional
        Film thickness added to the rigid-journal film [m] (profile, deformation).
    """

    def __init__(self, geometry: BearingGeometry, grid: Grid, viscosity, *,
                 cavitation: str = "reynolds", tolerance: float = 1e-5,
                 max_iterations: int = 20000, extra_thickness=None,
                 force_tolerance: float | None = None):
        self.geometry = geometry
        self.grid = grid
        self.cavitation = check_choice("cavitation", cavitation, tuple(CAVITATION_MODELS))
        self.tolerance = check_positive("tolerance", tolerance)
        if not self.tolerance < 1e-2:
            raise InvalidInputError(f"tolerance must be < 0.01, got {tolerance}")
        self.max_iterations = int(check_positive("max_iterations", max_iterations))
        if force_tolerance is None:
            force_tolerance = self.tolerance
        self.force_tolerance = check_positive("force_tolerance", force_tolerance)
        if not self.force_tolerance < 1e-2:
            raise InvalidInputError(f"force_tolerance must be < 0.01, got {force_tolerance}")
        self.boundary: BoundaryConditions = build_boundary(geometry, grid)
        shape = grid.shape
        self.extra_thickness = np.zeros(shape)
        self.set_viscosity(viscosity)
        if extra_thickness is not None:
            dh = np.ascontiguousarray(extra_thickness, dtype=float)
            if dh.shape != shape or not np.all(np.isfinite(dh)):
                raise InvalidInputError(
                    f"extra_thickness must be a finite array of shape {shape}, got shape "
                    f"{dh.shape}")
            self.extra_thickness = dh
        self.omega_sor = optimal_relaxation(geometry, grid)
        self.geo = np.array([geometry.radial_clearance, geometry.radius, geometry.length,
                             self.boundary.theta0, geometry.cavitation_pressure])
        self._opts = np.array([float(CAVITATION_MODELS[self.cavitation]), self.omega_sor,
                               self.tolerance, float(self.max_iterations), 0.0, 0.0, 1.0])
        self._opts_fast = self._opts.copy()
        self._opts_fast[2] = self.force_tolerance
        self._opts_fast[6] = 0.0  # the fast path reports the stopping rule's status only
        self.trig = kr.trig_tables(grid.n_theta, self.boundary.theta0)
        self._mfac = kr.viscosity_factors(self.viscosity, self.geo)
        self._work = np.empty(kr.work_size(*shape))
        self._warm = None
        self._warm_theta = None
        self._jfo = self.cavitation == "jfo"
        if self._jfo:
            if not self.boundary.supply.any():
                raise InvalidInputError(
                    f"cavitation 'jfo' needs an oil supply (a groove or a supply hole): a "
                    f"bearing without one runs dry under mass conservation, got layout "
                    f"{geometry.layout!r} with {len(geometry.supply_holes)} supply holes")
            self._jwork = np.empty(kj.jfo_work_size(*shape))
        self._update_symmetry()

    # -- set-up --------------------------------------------------------------------------
    def set_viscosity(self, viscosity) -> None:
        """Replace the viscosity (constant [Pa s] or nodal field) used by later solves."""
        shape = self.grid.shape
        if np.ndim(viscosity) == 0:
            mu = check_positive("viscosity", viscosity, "Pa s")
            self.viscosity = np.full(shape, mu)
        else:
            arr = np.ascontiguousarray(viscosity, dtype=float)
            if arr.shape != shape or not np.all(np.isfinite(arr)) or not np.all(arr > 0):
                raise InvalidInputError(
                    f"viscosity field must be finite, > 0 Pa s and of shape {shape}, got shape "
                    f"{arr.shape}, min {np.min(arr) if arr.size else 'n/a'}")
            self.viscosity = arr
        if hasattr(self, "geo"):
            self._mfac = kr.viscosity_factors(self.viscosity, self.geo)
        if hasattr(self, "boundary"):
            self._update_symmetry()

    def _update_symmetry(self) -> None:
        """Is the problem symmetric about the mid-plane for an aligned journal?"""
        b = self.boundary
        self.fields_symmetric = bool(
            np.array_equal(b.fixed, b.fixed[:, ::-1])
            and np.array_equal(b.pressure, b.pressure[:, ::-1])
            and np.array_equal(self.viscosity, self.viscosity[:, ::-1])
            and np.array_equal(self.extra_thickness, self.extra_thickness[:, ::-1]))

    def initial_pressure(self) -> np.ndarray:
        """A cold-start field: Dirichlet values at fixed nodes, zero elsewhere [Pa]."""
        return self.boundary.pressure.copy()

    @property
    def theta(self) -> np.ndarray:
        """Node angles [rad]."""
        return self.boundary.theta

    @property
    def z(self) -> np.ndarray:
        """Node axial positions from the mid-plane [m]."""
        n = self.grid.n_axial
        return -0.5 * self.geometry.length + np.arange(n) * (self.geometry.length / (n - 1))

    def state_vector(self, x, y, vx=0.0, vy=0.0, speed=0.0, tilt=(0.0, 0.0),
                     tilt_rate=(0.0, 0.0)) -> np.ndarray:
        """Validated packed kernel state ``[x, y, tx, ty, vx, vy, vtx, vty, omega]``."""
        vals = [check_finite("x", x, "m"), check_finite("y", y, "m"),
                check_finite("tilt_x", tilt[0], "rad"), check_finite("tilt_y", tilt[1], "rad"),
                check_finite("vx", vx, "m/s"), check_finite("vy", vy, "m/s"),
                check_finite("tilt_rate_x", tilt_rate[0], "rad/s"),
                check_finite("tilt_rate_y", tilt_rate[1], "rad/s"),
                check_finite("speed", speed, "rad/s")]
        c = self.geometry.radial_clearance
        eps = math.hypot(vals[0], vals[1]) / c
        if eps >= 1.0:
            raise ContactError(
                f"eccentricity ratio must be < 1, got {eps:.6g} (journal at x = {vals[0]:g} m, "
                f"y = {vals[1]:g} m, clearance {c:g} m)")
        return np.array(vals)

    # -- solves --------------------------------------------------------------------------
    def solve(self, x, y, vx=0.0, vy=0.0, speed=0.0, *, tilt=(0.0, 0.0),
              tilt_rate=(0.0, 0.0), pressure=None, warm_start=True,
              raise_on_failure=True, film_fraction=None) -> ReynoldsSolution:
        """Solve for the pressure field at one journal state.

        Parameters
        ----------
        x, y : float
            Journal centre relative to the bush centre at the mid-plane [m].
        vx, vy : float
            Journal centre velocity [m/s] (squeeze terms).
        speed : float
            Journal spin speed [rad/s].
        tilt, tilt_rate : (float, float)
            Journal axis slopes dx/dz, dy/dz [rad] and their rates [rad/s].
        pressure : ndarray, optional
            Warm-start field [Pa]; default: the last solution of this problem.
        warm_start : bool
            If False and no ``pressure`` is given, start cold (Dirichlet values, zeros).
        raise_on_failure : bool
            Raise ConvergenceError if the SOR does not converge (else flag it).
        film_fraction : ndarray, optional
            Warm-start film fraction [-] (``cavitation='jfo'``, with ``pressure``); default:
            the last solution's, or 1 (full film) when ``pressure`` is given.

        Returns
        -------
        ReynoldsSolution
        """
        state = self.state_vector(x, y, vx, vy, speed, tilt, tilt_rate)
        p, cold = self._start_pressure(pressure, warm_start)
        theta = None
        if self._jfo:
            theta = self._start_fraction(film_fraction, pressure is not None, cold)
        elif film_fraction is not None:
            raise InvalidInputError(
                f"film_fraction must be None for cavitation {self.cavitation!r} (only 'jfo' "
                "has a film fraction), got an array")
        out = self._kernel(p, state, cold, theta=theta)
        what = ("JFO (mass-conserving) Gauss-Seidel" if self._jfo else "Reynolds SOR")
        return self._solution(out, p, theta, raise_on_failure, what,
                              f"x = {x:g} m, y = {y:g} m, tilt = {tuple(tilt)} rad",
                              f"x = {x:g} m, y = {y:g} m, speed = {speed:g} rad/s")

    def _solution(self, out, p, theta, raise_on_failure, solver, contact_state, state_text):
        """ReynoldsSolution of a kernel result ``out``; raise on contact (always) and on
        non-convergence (``raise_on_failure``); keep a converged field as the warm start."""
        fx, fy, mx, my, it, res, status, hmin = out
        if status == kr.STATUS_CONTACT:
            raise ContactError(
                f"film thickness <= 0 somewhere (minimum {hmin:.3g} m) for journal state "
                f"{contact_state}: the journal touches the bush")
        converged = status == kr.STATUS_CONVERGED
        if not converged and raise_on_failure:
            kind = "mass residual" if self._jfo else "residual"
            raise ConvergenceError(
                f"{solver} did not converge in {it} sweeps (relative {kind} {res:.3g}, "
                f"tolerance {self.tolerance:g}) at {state_text}; refine the grid or raise "
                "max_iterations", iterations=int(it), residual=float(res))
        if converged:
            self._warm = p
            self._warm_theta = theta
        return ReynoldsSolution(
            pressure=p, force=np.array([fx, fy]), moment=np.array([mx, my]),
            iterations=int(it), residual=float(res), converged=converged,
            min_film_thickness=float(hmin), max_pressure=float(p.max()),
            film_fraction=None if theta is None else theta.copy())

    def _start_pressure(self, pressure, warm_start) -> tuple[np.ndarray, bool]:
        """Validated start field of a solve (a fresh array) and whether it is a cold start:
        ``pressure`` if given, else the last converged field (``warm_start``), else cold."""
        if pressure is not None:
            p = np.array(pressure, dtype=float, order="C")
            if p.shape != self.grid.shape or not np.all(np.isfinite(p)):
                raise InvalidInputError(
                    f"pressure must be a finite array of shape {self.grid.shape}, got shape "
                    f"{p.shape}")
            return p, False
        if warm_start and self._warm is not None:
            return self._warm.copy(), False
        return self.initial_pressure(), True

    def _start_fraction(self, film_fraction, pressure_given, cold) -> np.ndarray:
        """Validated warm-start film fraction of a JFO solve (a fresh array)."""
        shape = self.grid.shape
        if film_fraction is not None:
            th = np.array(film_fraction, dtype=float, order="C")
            if th.shape != shape or not np.all(np.isfinite(th)) or np.any(th < 0.0) or np.any(
                    th > 1.0):
                raise InvalidInputError(
                    f"film_fraction must be a finite array of shape {shape} with values in "
                    f"[0, 1], got shape {th.shape}")
            return th
        if not cold and not pressure_given and self._warm_theta is not None:
            return self._warm_theta.copy()
        return np.ones(shape)

    def _kernel(self, p, state, cold, fast=False, theta=None):
        """One kernel call (no validation); ``fast`` uses ``force_tolerance`` (time stepping).

        ``cavitation='jfo'``: ``theta`` is the film-fraction field (warm start in, solution
        out); None uses the warm field in place (or a fresh one, stored as the warm field),
        the fast path of :meth:`JournalBearing.force`.
        """
        opts = self._opts_fast if fast else self._opts
        opts[4] = 1.0 if cold else 0.0
        if self._jfo:
            opts[5] = 1.0 if (self.fields_symmetric and state[2] == 0.0 and state[3] == 0.0
                              and state[6] == 0.0 and state[7] == 0.0) else 0.0
            if theta is None:
                if cold or self._warm_theta is None:
                    self._warm_theta = np.ones(self.grid.shape)
                theta = self._warm_theta
            b = self.boundary
            return kj.jfo_film_force(p, theta, b.fixed, b.pressure, self.extra_thickness,
                                     self.viscosity, self._mfac, self.geo, state, opts,
                                     self.trig, self._jwork)
        opts[5] = 1.0 if (self.fields_symmetric and state[2] == 0.0 and state[3] == 0.0
                          and state[6] == 0.0 and state[7] == 0.0) else 0.0
        b = self.boundary
        return kr.film_force(p, b.fixed, b.pressure, self.extra_thickness, self.viscosity,
                             self._mfac, self.geo, state, opts, self.trig, self._work)

    # -- transient mass-conserving film (film-content memory), cavitation 'jfo' ------------
    def _check_transient(self, film_fraction_old, film_thickness_old, tau):
        """Validated ``(theta_old, h_old, 1 / tau)`` of a transient JFO solve."""
        if not self._jfo:
            raise InvalidInputError(
                f"cavitation must be 'jfo' for a transient (film-content) solve, got "
                f"{self.cavitation!r}")
        shape = self.grid.shape
        th = np.ascontiguousarray(film_fraction_old, dtype=float)
        if th.shape != shape or not np.all(np.isfinite(th)) or np.any(th < 0.0) or np.any(
                th > 1.0):
            raise InvalidInputError(
                f"film_fraction_old must be a finite array of shape {shape} with values in "
                f"[0, 1], got shape {th.shape}")
        h = np.ascontiguousarray(film_thickness_old, dtype=float)
        if h.shape != shape or not np.all(np.isfinite(h)) or not np.all(h > 0.0):
            raise InvalidInputError(
                f"film_thickness_old must be a finite array of shape {shape} with values > 0 "
                f"m, got shape {h.shape}")
        tau = float(tau)
        if not tau > 0.0:
            raise InvalidInputError(f"tau must be > 0 s (or inf: quasi-steady), got {tau}")
        return th, h, (0.0 if math.isinf(tau) else 1.0 / tau)

    def solve_transient(self, x, y, vx=0.0, vy=0.0, speed=0.0, *, film_fraction_old,
                        film_thickness_old, tau, pressure=None, film_fraction=None,
                        raise_on_failure=True) -> ReynoldsSolution:
        """Transient mass-conserving solve: the film content remembers the last time step.

        ``cavitation='jfo'`` only. The time term of the JFO equation is
        ``theta dh/dt + h_old (theta - theta_old) / tau`` (backward Euler over ``tau`` from the
        accepted film ``theta_old``, ``h_old``; with the secant velocity ``(q - q_old) / tau``
        it is exactly ``(theta h - theta_old h_old) / tau``), see
        :func:`uqrotor.kernels.jfo.jfo_film_force_transient` and docs/design/jfo.md.

        Parameters
        ----------
        x, y, vx, vy, speed
            Journal state (aligned journal), as :meth:`solve` [m, m/s, rad/s].
        film_fraction_old : ndarray (n_theta, n_axial)
            Film fraction of the last accepted step [-].
        film_thickness_old : ndarray (n_theta, n_axial)
            Film thickness of the last accepted step [m] (:meth:`film_thickness`).
        tau : float
            Time since the accepted step [s], > 0; ``inf`` gives the quasi-steady solve.
        pressure, film_fraction : ndarray, optional
            Warm start [Pa], [-]; default the last solution of this problem.
        raise_on_failure : bool
            Raise ConvergenceError if the iteration does not converge (else flag it).

        Returns
        -------
        ReynoldsSolution
            ``residual`` is the relative mass residual with the time term.
        """
        th_old, h_old, inv_tau = self._check_transient(film_fraction_old, film_thickness_old,
                                                       tau)
        state = self.state_vector(x, y, vx, vy, speed)
        p, cold = self._start_pressure(pressure, True)
        theta = self._start_fraction(film_fraction, pressure is not None, cold)
        out = self._kernel_transient(p, theta, state, th_old, h_old, inv_tau, cold=cold)
        return self._solution(out, p, theta, raise_on_failure, "transient JFO Gauss-Seidel",
                              f"x = {x:g} m, y = {y:g} m",
                              f"x = {x:g} m, y = {y:g} m, speed = {speed:g} rad/s, "
                              f"tau = {tau:g} s")

    def _kernel_transient(self, p, theta, state, theta_old, h_old, inv_tau, *, cold=False,
                          fast=False):
        """One transient JFO kernel call (no validation; ``p``, ``theta`` in place)."""
        opts = self._opts_fast if fast else self._opts
        opts[4] = 1.0 if cold else 0.0
        opts[5] = 1.0 if (self.fields_symmetric and state[2] == 0.0 and state[3] == 0.0
                          and state[6] == 0.0 and state[7] == 0.0) else 0.0
        b = self.boundary
        return kj.jfo_film_force_transient(
            p, theta, b.fixed, b.pressure, self.extra_thickness, self.viscosity, self._mfac,
            self.geo, state, opts, self.trig, self._jwork, theta_old, h_old, inv_tau)

    def transient_flows(self, solution: ReynoldsSolution, x, y, vx=0.0, vy=0.0, speed=0.0,
                        *, film_fraction_old, film_thickness_old, tau) -> dict[str, float]:
        """Discrete flows of a transient solution [m^3/s] (:meth:`solve_transient`).

        Returns ``side_flow``, ``supply_inflow``, ``content_rate`` (the film's uptake through
        the discrete time term, ``sum (theta dh/dt + h_old (theta - theta_old)/tau) dA``)
        and ``imbalance``; ``supply_inflow = side_flow + content_rate + imbalance`` by
        construction.
        """
        th_old, h_old, inv_tau = self._check_transient(film_fraction_old, film_thickness_old,
                                                       tau)
        state = self.state_vector(x, y, vx, vy, speed)
        b = self.boundary
        side, inflow, rate, imb = kj.jfo_transient_flows(
            np.ascontiguousarray(solution.pressure, dtype=float),
            np.ascontiguousarray(solution.film_fraction, dtype=float), b.fixed, b.supply,
            self.extra_thickness, self._mfac, self.geo, state, self.trig, th_old, h_old,
            inv_tau)
        return {"side_flow": float(side), "supply_inflow": float(inflow),
                "content_rate": float(rate), "imbalance": float(imb)}

    def film_content(self, film_fraction, x, y) -> float:
        """Oil volume in the film [m^3]: ``sum theta h dA`` over the free nodes (interior
        rows, grooves and holes excluded), the quantity the transient JFO time term
        conserves; ``film_fraction`` [-], journal centre ``(x, y)`` [m]."""
        th = np.asarray(film_fraction, dtype=float)
        h = self.film_thickness(x, y)
        m, n = self.grid.shape
        free = ~self.boundary.fixed.astype(bool)
        free[:, 0] = False
        free[:, -1] = False
        area = self.geometry.radius * (2.0 * math.pi / m) * (self.geometry.length / (n - 1))
        return float(np.sum(th[free] * h[free]) * area)

    def film_thickness(self, x, y, tilt=(0.0, 0.0)) -> np.ndarray:
        """Film thickness on the grid [m] for a journal centre (x, y) [m] at the mid-plane
        and axis slopes ``tilt`` = (dx/dz, dy/dz) [rad] (the kernel's formula)."""
        state = np.array([x, y, tilt[0], tilt[1], 0.0, 0.0, 0.0, 0.0, 0.0], dtype=float)
        return kr.film_thickness(self.geo, state, self.extra_thickness, self.trig)

    def reset_warm_start(self) -> None:
        """Forget the last solution: the next solve starts cold."""
        self._warm = None
        self._warm_theta = None

    def perturbations(self, solution: ReynoldsSolution, x, y, vx=0.0, vy=0.0, speed=0.0, *,
                      tilt=(0.0, 0.0), tilt_rate=(0.0, 0.0), n_pert: int = 4):
        """Derivatives of force and moment from the linearised Reynolds equation.

        With ``cavitation='jfo'`` (no linearised route: the film content is transported, the
        active set is not a free boundary with ``p = dp/dn = 0``) the derivatives are
        central differences of the nonlinear force, see :meth:`difference_derivatives`.

        Returns
        -------
        derivs : ndarray (n_pert, 4)
            ``d(Fx, Fy, Mx, My)/dq_k`` for ``q = [x, y, vx, vy, tilt_x, tilt_y, vtilt_x,
            vtilt_y][:n_pert]`` [N/m, N s/m, N/rad, ...].
        iterations : ndarray of int, residuals : ndarray
        """
        state = self.state_vector(x, y, vx, vy, speed, tilt, tilt_rate)
        m, n = self.grid.shape
        n_pert = int(n_pert)
        if n_pert not in (4, 8):
            raise InvalidInputError(f"n_pert must be 4 or 8, got {n_pert}")
        if self._jfo:
            return self.difference_derivatives(solution, x, y, vx, vy, speed, tilt=tilt,
                                               tilt_rate=tilt_rate, variables=range(n_pert))
        dp = np.zeros((n_pert, m, n))
        opts = self._opts.copy()
        opts[5] = 1.0 if (self.fields_symmetric and not np.any(state[[2, 3, 6, 7]])) else 0.0
        derivs, its, res, status = kr.film_perturbations(
            solution.pressure, self.boundary.fixed, self.extra_thickness, self._mfac,
            self.geo, state, opts, self.trig, n_pert, dp)
        if np.any(status != kr.STATUS_CONVERGED):
            k = int(np.argmax(status != kr.STATUS_CONVERGED))
            raise ConvergenceError(
                f"linearised Reynolds solve {k} did not converge in {its[k]} sweeps (relative "
                f"residual {res[k]:.3g}, tolerance {self.tolerance:g})",
                iterations=int(its[k]), residual=float(res[k]))
        return derivs, its, res

    def difference_derivatives(self, solution: ReynoldsSolution, x, y, vx=0.0, vy=0.0,
                               speed=0.0, *, tilt=(0.0, 0.0), tilt_rate=(0.0, 0.0),
                               variables=(0, 1, 2, 3), step: float = JFO_DIFFERENCE_STEP,
                               tolerance: float = JFO_DIFFERENCE_TOLERANCE):
        """Force and moment derivatives by central differences of the nonlinear solve.

        Parameters
        ----------
        solution : ReynoldsSolution
            Converged solution at the state (the perturbed solves warm-start from it).
        x, y, vx, vy, speed, tilt, tilt_rate
            The state, as :meth:`solve`.
        variables : iterable of int
            Indices into ``q = [x, y, vx, vy, tilt_x, tilt_y, vtilt_x, vtilt_y]``.
        step : float
            Relative step: ``step c`` [m] for positions, ``step c / (L/2)`` [rad] for tilts,
            and those times ``max(|speed|, 1 rad/s)`` for the rates (default
            ``JFO_DIFFERENCE_STEP``, from the step study in docs/design/jfo.md).
        tolerance : float
            Tolerance of the perturbed solves (default ``JFO_DIFFERENCE_TOLERANCE``): the
            difference quotient amplifies the solver error by ``1 / step``.

        Returns
        -------
        derivs : ndarray (len(variables), 4)
            ``d(Fx, Fy, Mx, My)/dq_k`` (same layout as :meth:`perturbations`).
        iterations : ndarray of int, residuals : ndarray
            Sweeps and mass residuals of the two solves of each variable (their sum / max).
        """
        step = check_positive("step", step)
        tolerance = check_positive("tolerance", tolerance)
        base = self.state_vector(x, y, vx, vy, speed, tilt, tilt_rate)
        variables = [int(k) for k in variables]
        for k in variables:
            if not 0 <= k < 8:
                raise InvalidInputError(f"variables must be indices in 0..7, got {k}")
        c = self.geometry.radial_clearance
        spin = max(abs(base[8]), 1.0)
        half = 0.5 * self.geometry.length
        # q index -> (state index, step)
        where = {0: (0, step * c), 1: (1, step * c), 2: (4, step * c * spin),
                 3: (5, step * c * spin), 4: (2, step * c / half), 5: (3, step * c / half),
                 6: (6, step * c / half * spin), 7: (7, step * c / half * spin)}
        opts = self._opts.copy()
        opts[2] = tolerance
        opts[4] = 0.0
        b = self.boundary
        p0 = solution.pressure
        th0 = (solution.film_fraction if solution.film_fraction is not None
               else np.ones(self.grid.shape))
        derivs = np.zeros((len(variables), 4))
        iters = np.zeros(len(variables), dtype=np.int64)
        resid = np.zeros(len(variables))
        for row, k in enumerate(variables):
            idx, d = where[k]
            out = []
            for sign in (1.0, -1.0):
                st = base.copy()
                st[idx] += sign * d
                opts[5] = 1.0 if (self.fields_symmetric and not np.any(st[[2, 3, 6, 7]])) \
                    else 0.0
                p = p0.copy()
                th = th0.copy()
                r = kj.jfo_film_force(p, th, b.fixed, b.pressure, self.extra_thickness,
                                      self.viscosity, self._mfac, self.geo, st, opts,
                                      self.trig, self._jwork)
                if r[6] == kr.STATUS_CONTACT:
                    raise ContactError(
                        f"the difference step {d:.3g} of variable {k} reaches contact at "
                        f"x = {x:g} m, y = {y:g} m; lower the step")
                if r[6] != kr.STATUS_CONVERGED:
                    raise ConvergenceError(
                        f"JFO difference solve {k} did not converge in {r[4]} sweeps (mass "
                        f"residual {r[5]:.3g}, tolerance {tolerance:g})",
                        iterations=int(r[4]), residual=float(r[5]))
                out.append(np.array(r[:4]))
                iters[row] += r[4]
                resid[row] = max(resid[row], r[5])
            derivs[row] = (out[0] - out[1]) / (2.0 * d)
        return derivs, iters, resid

    def flows(self, solution: ReynoldsSolution, x, y, vx=0.0, vy=0.0, speed=0.0, *,
              tilt=(0.0, 0.0), tilt_rate=(0.0, 0.0)) -> dict[str, float]:
        """Discrete volumetric flows of a solution [m^3/s] (face fluxes of the kernel).

        Returns ``side_flow`` (leakage through both ends), ``supply_inflow`` (net outflow
        of the groove and hole nodes into the film), ``squeeze`` (``sum theta dh/dt dA``)
        and ``imbalance`` (sum of the control volumes' net inflows); by construction
        ``supply_inflow = side_flow + squeeze + imbalance``, and a mass-conserving solution
        has ``imbalance`` at solver tolerance. The film fraction is the solution's (JFO) or
        1 (the other models, which do not conserve mass in the cavitated zone).
        """
        state = self.state_vector(x, y, vx, vy, speed, tilt, tilt_rate)
        th = (solution.film_fraction if solution.film_fraction is not None
              else np.ones(self.grid.shape))
        b = self.boundary
        side, inflow, sqz, imb = kj.jfo_flows(
            np.ascontiguousarray(solution.pressure, dtype=float), np.ascontiguousarray(th),
            b.fixed, b.supply, self.extra_thickness, self._mfac, self.geo, state, self.trig)
        return {"side_flow": float(side), "supply_inflow": float(inflow),
                "squeeze": float(sqz), "imbalance": float(imb)}
