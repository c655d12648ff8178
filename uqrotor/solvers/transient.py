"""Nonlinear transient of a rotor on fluid-film bearings, bearing forces at every step/stage.

=============================  ===============================================================
name                           job
=============================  ===============================================================
``TransientModel``             matrices ``M, K, C, G`` + bearings (journal and housing DOFs)
                               + loads; ``from_matrices``, ``from_system`` (RotorSystem)
``ShortBearing``               closed-form short (Ocvirk) bearing with the bearing protocol;
                               selects the numba path
``rigid_rotor``                4-DOF rigid rotor on two bearings (tests, Lund's criterion)
``jeffcott_rotor``             6-DOF Jeffcott rotor: disk on a massless shaft, two journals
``simulate_transient``         fixed-step RK4 (default) or implicit HHT-alpha, from an
                               equilibrium or a given state
``TransientResult``            histories, status/message/success, events -> ``xr.Dataset``
=============================  ===============================================================

Equation of motion (``n`` DOFs, SI units)::

    M q'' + (C + omega(t) G) q' + K q = f_static + f_unbalance + f_rotating + sum f_bearing

Two paths compute the same thing: numba loops
(:mod:`uqrotor.kernels.integrators`) when every bearing is closed-form short
(``short_bearing_parameters()`` as :class:`ShortBearing`, or ``JournalBearing(model='short')``),
and Python loops (:mod:`uqrotor.solvers.stepper`) for any object with
``force(x, y, vx, vy, speed) -> (Fx, Fy)`` and ``radial_clearance`` (the finite-length
``JournalBearing``; HHT also needs ``coefficients_at``). Status codes: 0 finished, 1 not
converged (bearing solve or HHT Newton), 2 contact (eccentricity ratio >= ``contact_ratio``,
default 0.98), 4 non-finite state. See docs/design/transient.md.

Film-state protocol (optional): a bearing with ``film_memory = True`` and the methods
``film_start(x, y, vx, vy, speed)``, ``film_stage_force(x, y, vx, vy, speed, tau)`` and
``film_accept(x, y, vx, vy, speed, tau)`` (``JournalBearing(cavitation='jfo',
film_memory=True)``: the transient mass-conserving film, docs/design/jfo.md) is stepped by
RK4 with its film content frozen at the step start during the stages (``tau`` the stage's
time from the step start) and advanced on acceptance; bearings without it are untouched.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from uqrotor.errors import ContactError, ConvergenceError, InvalidInputError
from uqrotor.kernels.integrators import (
    hht_short_bearing_run,
    rk4_short_bearing_run,
    rk4_step,
    speed_profile_at,
    speed_profile_branch,
)
from uqrotor.physics.loads import (
    STANDARD_GRAVITY,
    K1RandomLoad,
    RotatingLoad,
    SpeedProfile,
    Unbalance,
)
from uqrotor.physics.rotor.short_bearing import ShortBearing as _DiameterShortBearing
from uqrotor.solvers.stepper import _PythonRHS, run_rotor_hht, run_rotor_rk4
from uqrotor.storage.provenance import provenance_attrs
from uqrotor.storage.schema import VARIABLES, variable_attrs
from uqrotor.validation import (
    check_array_finite,
    check_choice,
    check_int,
    check_positive,
    check_range,
)

__all__ = [
    "ShortBearing",
    "BearingAttachment",
    "TransientModel",
    "StaticState",
    "TransientResult",
    "rigid_rotor",
    "jeffcott_rotor",
    "simulate_transient",
    "METHODS",
    "INTEGRATORS",
    "STATUS_MESSAGES",
]

#: Integration paths accepted by :func:`simulate_transient`.
METHODS = ("auto", "numba", "python")
#: Time integrators accepted by :func:`simulate_transient`.
INTEGRATORS = ("rk4", "hht")
#: Status codes (docs/design/schema.md campaign convention) and their meaning.
STATUS_MESSAGES = {
    0: "The end of the integration interval was reached.",
    1: "A bearing force solve or the implicit (HHT) Newton iteration did not converge.",
    2: "Journal contact: eccentricity ratio reached the contact limit.",
    4: "Non-finite state: reduce the time step (or the journal left the clearance).",
}


# --------------------------------------------------------------------------------------------
# short bearing with the bearing protocol
# --------------------------------------------------------------------------------------------
class ShortBearing(_DiameterShortBearing):
    """Short (Ocvirk, pi-film) journal bearing with squeeze terms, built from the *radius*.

    The bearing protocol (``force``, ``coefficients_at``, ``equilibrium``,
    ``radial_clearance``, ``short_bearing_parameters()`` for the numba path) is
    :class:`uqrotor.physics.rotor.short_bearing.ShortBearing`; this subclass only keeps the
    transient tests' radius-first constructor. New code: ``JournalBearing(model='short')``.

    Parameters
    ----------
    radius, length, radial_clearance : float
        Journal radius, bearing length, radial clearance, m (> 0).
    viscosity : float
        Dynamic viscosity, Pa s (> 0).

    Examples
    --------
    >>> b = ShortBearing(0.05, 0.05, 90e-6, 0.02)
    >>> eq = b.equilibrium((0.0, -1000.0), 300.0)
    >>> fx, fy = b.force(eq.x, eq.y, 0.0, 0.0, 300.0)
    >>> round(fx, 6), round(fy, 3)
    (0.0, 1000.0)
    """

    def __init__(self, radius, length, radial_clearance, viscosity):
        super().__init__(2.0 * check_positive("radius", radius, "m"), length, radial_clearance,
                         viscosity)


# --------------------------------------------------------------------------------------------
# model
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BearingAttachment:
    """A bearing between journal DOFs ``(dof_x, dof_y)`` and ground or a housing.

    The film force acts ``+`` on the journal DOFs and ``-`` on the housing DOFs
    ``(housing_dof_x, housing_dof_y)`` (``-1``: bush fixed to ground), evaluated at the
    relative state ``r = q_journal - q_housing - centre`` (``centre``: bush-centre offset,
    m, e.g. a pedestal misalignment).
    """

    bearing: object
    dof_x: int
    dof_y: int
    name: str
    centre: tuple[float, float] = (0.0, 0.0)
    housing_dof_x: int = -1
    housing_dof_y: int = -1

    def relative_state(self, q, v) -> tuple[float, float, float, float]:
        """``(x, y, vx, vy)`` of the journal relative to the bush (m, m/s)."""
        x = q[self.dof_x] - self.centre[0]
        y = q[self.dof_y] - self.centre[1]
        vx, vy = v[self.dof_x], v[self.dof_y]
        if self.housing_dof_x >= 0:
            x -= q[self.housing_dof_x]
            y -= q[self.housing_dof_y]
            vx -= v[self.housing_dof_x]
            vy -= v[self.housing_dof_y]
        return x, y, vx, vy

    def scatter(self, f: np.ndarray, fx: float, fy: float) -> None:
        """Add the film force ``(fx, fy)`` (N) to the force vector ``f`` in place."""
        f[self.dof_x] += fx
        f[self.dof_y] += fy
        if self.housing_dof_x >= 0:
            f[self.housing_dof_x] -= fx
            f[self.housing_dof_y] -= fy

    def scatter_matrix(self, jac: np.ndarray, block: np.ndarray) -> None:
        """Add a 2x2 bearing block (stiffness-like, ``d(-F)/dr``) to ``jac`` in place: ``+``
        on the journal and housing diagonals, ``-`` on their couplings."""
        jd = [self.dof_x, self.dof_y]
        jac[np.ix_(jd, jd)] += block
        if self.housing_dof_x >= 0:
            hd = [self.housing_dof_x, self.housing_dof_y]
            jac[np.ix_(hd, hd)] += block
            jac[np.ix_(jd, hd)] -= block
            jac[np.ix_(hd, jd)] -= block


@dataclass(frozen=True)
class StaticState:
    """Static equilibrium of a :class:`TransientModel` (Newton-type solve, scipy ``hybr``).

    Attributes
    ----------
    displacement : ndarray
        DOF values, m (rad for rotations).
    success : bool
    iterations : int
        Residual evaluations.
    residual : float
        Max |force residual| / max(|static force|, 1 N); accepted below 1e-8, or 10 x the
        bearings' own relative ``tolerance`` (iterative Reynolds solvers).
    message : str
    """

    displacement: np.ndarray
    success: bool
    iterations: int
    residual: float
    message: str


def _as_square(name: str, value, n: int | None) -> np.ndarray:
    arr = check_array_finite(name, value)
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or (n is not None and arr.shape[0] != n):
        want = "a square 2-D array" if n is None else f"an array of shape ({n}, {n})"
        raise InvalidInputError(f"{name} must be {want}, got shape {arr.shape}")
    return arr


@dataclass(frozen=True)
class TransientModel:
    """A linear rotor (matrices) carrying nonlinear bearings and loads.

    Build it with :meth:`from_matrices`, :func:`rigid_rotor` or :func:`jeffcott_rotor`.

    Attributes
    ----------
    mass, stiffness, damping, gyroscopic : ndarray (n, n)
        ``M`` (kg, kg m^2), ``K`` (N/m), ``C`` (N s/m) and ``G`` (multiplied by the speed
        in rad/s); ``M`` must be invertible.
    bearings : tuple of BearingAttachment
    static_force : ndarray (n,)
        N (e.g. gravity along -y).
    unbalances : tuple of Unbalance
    rotating_loads : tuple of RotatingLoad or K1RandomLoad
    dof_names : tuple of str
    nodes : tuple of (name, dof_x, dof_y)
        Translation DOF pairs reported as ``displacement(time, node, direction)``.
    """

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    gyroscopic: np.ndarray
    bearings: tuple[BearingAttachment, ...]
    static_force: np.ndarray
    unbalances: tuple[Unbalance, ...] = ()
    rotating_loads: tuple[RotatingLoad | K1RandomLoad, ...] = ()
    dof_names: tuple[str, ...] = ()
    nodes: tuple[tuple[str, int, int], ...] = ()
    mass_inverse: np.ndarray = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.mass_inverse is None:  # constructed directly rather than by from_matrices
            object.__setattr__(self, "mass_inverse", np.linalg.inv(self.mass))

    @classmethod
    def from_matrices(cls, M, K, C=None, G=None, *, bearings=(), static_force=None,
                      unbalances=(), rotating_loads=(), dof_names=None,
                      nodes=None) -> TransientModel:
        """Validate and assemble a model.

        Parameters
        ----------
        M, K : array_like (n, n)
            Mass and stiffness matrices.
        C, G : array_like (n, n), optional
            Damping and gyroscopic matrices (zero if omitted).
        bearings : sequence
            ``(bearing, dof_x, dof_y)`` or ``(bearing, dof_x, dof_y, name)`` or
            :class:`BearingAttachment`.
        static_force : array_like (n,), optional
            N. Zero if omitted.
        unbalances : sequence of Unbalance
        rotating_loads : sequence of RotatingLoad or K1RandomLoad
        dof_names : sequence of str, optional
            Default ``q0, q1, ...``.
        nodes : sequence of (name, dof_x, dof_y), optional
            Default: the bearing DOF pairs.
        """
        M = _as_square("M", M, None)
        n = M.shape[0]
        K = _as_square("K", K, n)
        C = np.zeros((n, n)) if C is None else _as_square("C", C, n)
        G = np.zeros((n, n)) if G is None else _as_square("G", G, n)
        try:
            minv = np.linalg.inv(M)
        except np.linalg.LinAlgError:
            raise InvalidInputError("M must be invertible, got a singular matrix") from None
        if not np.all(np.isfinite(minv)) or np.linalg.cond(M) > 1e14:
            raise InvalidInputError(f"M must be invertible, got condition number "
                                    f"{np.linalg.cond(M):.3g}")
        f = np.zeros(n) if static_force is None else check_array_finite(
            "static_force", static_force, shape=(n,))

        def dof(name, value):
            d = check_int(name, value, minimum=0)
            if d >= n:
                raise InvalidInputError(f"{name} must be < {n} (number of DOFs), got {d}")
            return d

        attached = []
        for i, b in enumerate(bearings):
            if isinstance(b, BearingAttachment):
                item = b
            else:
                b = tuple(b)
                if len(b) not in (3, 4, 5, 6):
                    raise InvalidInputError(
                        f"bearings[{i}] must be (bearing, dof_x, dof_y[, name]) or (bearing, "
                        f"dof_x, dof_y, housing_dof_x, housing_dof_y[, name]), got {b!r}")
                name = b[-1] if len(b) in (4, 6) else f"bearing_{i + 1}"
                housing = (b[3], b[4]) if len(b) >= 5 else (-1, -1)
                item = BearingAttachment(b[0], b[1], b[2], str(name), (0.0, 0.0), *housing)
            if not callable(getattr(item.bearing, "force", None)) or not hasattr(
                    item.bearing, "radial_clearance"):
                raise InvalidInputError(f"bearings[{i}] must have force(x, y, vx, vy, speed) and "
                                        f"radial_clearance, got {item.bearing!r}")
            hx, hy = int(item.housing_dof_x), int(item.housing_dof_y)
            if (hx < 0) != (hy < 0):
                raise InvalidInputError(f"bearings[{i}] housing DOFs must both be >= 0 or both "
                                        f"-1, got ({hx}, {hy})")
            if hx >= 0:
                hx, hy = dof(f"bearings[{i}] housing_dof_x", hx), dof(
                    f"bearings[{i}] housing_dof_y", hy)
            item = dataclasses.replace(item, dof_x=dof(f"bearings[{i}] dof_x", item.dof_x),
                                       dof_y=dof(f"bearings[{i}] dof_y", item.dof_y),
                                       housing_dof_x=hx, housing_dof_y=hy,
                                       centre=tuple(check_array_finite(
                                           f"bearings[{i}] centre", item.centre, shape=(2,))))
            attached.append(item)
        for u in unbalances:
            if not isinstance(u, Unbalance):
                raise InvalidInputError(f"unbalances must hold Unbalance objects, got {u!r}")
            dof("unbalance dof_x", u.dof_x)
            dof("unbalance dof_y", u.dof_y)
        for r in rotating_loads:
            if not isinstance(r, RotatingLoad | K1RandomLoad):
                raise InvalidInputError(
                    f"rotating_loads must hold RotatingLoad or K1RandomLoad objects, got {r!r}")
            base = r.load if isinstance(r, K1RandomLoad) else r
            dof("rotating load dof_x", base.dof_x)
            dof("rotating load dof_y", base.dof_y)
        names = tuple(f"q{i}" for i in range(n)) if dof_names is None else tuple(
            str(s) for s in dof_names)
        if len(names) != n:
            raise InvalidInputError(f"dof_names must have {n} entries, got {len(names)}")
        if nodes is None:
            node_list = tuple((a.name, a.dof_x, a.dof_y) for a in attached)
        else:
            node_list = tuple((int(nm) if isinstance(nm, int | np.integer) else str(nm),
                               dof("node dof_x", dx), dof("node dof_y", dy))
                              for nm, dx, dy in nodes)
        return cls(M, K, C, G, tuple(attached), f, tuple(unbalances), tuple(rotating_loads),
                   names, node_list, minv)

    @classmethod
    def from_system(cls, system, *, rotating_loads=(), extra_unbalances=()) -> TransientModel:
        """Model of a :class:`uqrotor.physics.system.RotorSystem` (or any object with its
        matrix methods).

        Uses ``mass_matrix()``, ``stiffness_matrix()``, ``damping_matrix()``,
        ``gyroscopic_matrix()``, ``static_force()`` (gravity + static loads),
        ``bearing_attachments()`` (journal and housing DOFs), ``bearing_offsets()``,
        ``bearing_names()`` and ``unbalances`` (node, ``mass_radius``, phase). Nodes are the
        rotor nodes, named by their integer index; DOF ``4 node + (0, 1)`` are x, y.

        Note: the FE model's highest natural frequencies bound the explicit RK4 step
        (``omega_max dt < 2.8``); a fine mesh may need a small step.
        """
        n_nodes = int(system.rotor.n_nodes)
        offsets = np.asarray(system.bearing_offsets(), dtype=float).reshape(-1, 2)
        names = list(system.bearing_names())
        attached = [BearingAttachment(b, jx, jy, str(names[i]), tuple(offsets[i]), hx, hy)
                    for i, (b, jx, jy, hx, hy) in enumerate(system.bearing_attachments())]
        unbalances = [Unbalance(u.mass_radius, 1.0, u.phase, 4 * u.node, 4 * u.node + 1)
                      for u in system.unbalances] + list(extra_unbalances)
        return cls.from_matrices(
            system.mass_matrix(), system.stiffness_matrix(), system.damping_matrix(),
            system.gyroscopic_matrix(), bearings=attached, static_force=system.static_force(),
            unbalances=unbalances, rotating_loads=rotating_loads,
            nodes=[(i, 4 * i, 4 * i + 1) for i in range(n_nodes)])

    @property
    def n_dof(self) -> int:
        """Number of DOFs."""
        return self.mass.shape[0]

    def with_loads(self, *, unbalances=None, rotating_loads=None,
                   static_force=None) -> TransientModel:
        """A copy with other loads (validated again)."""
        return TransientModel.from_matrices(
            self.mass, self.stiffness, self.damping, self.gyroscopic, bearings=self.bearings,
            static_force=self.static_force if static_force is None else static_force,
            unbalances=self.unbalances if unbalances is None else unbalances,
            rotating_loads=self.rotating_loads if rotating_loads is None else rotating_loads,
            dof_names=self.dof_names, nodes=self.nodes)

    def bearing_forces(self, q, v, speed) -> np.ndarray:
        """Bearing film forces ``(n_bearings, 2)`` (N) at state ``(q, v)`` and speed (rad/s)."""
        out = np.empty((len(self.bearings), 2))
        for b, a in enumerate(self.bearings):
            out[b] = a.bearing.force(*a.relative_state(q, v), speed)
        return out

    def _equilibrium_guess(self, omega: float) -> np.ndarray:
        """Journals at their own equilibrium under an equal share of the total static load
        (summed over the node DOF pairs), other nodes at the mean journal position; journals
        at 0.5 c below the bush centre if a bearing has no ``equilibrium``."""
        n = self.n_dof
        q0 = np.zeros(n)
        if not self.bearings:
            return q0
        pairs = {(dx, dy) for _, dx, dy in self.nodes} | {
            (a.dof_x, a.dof_y) for a in self.bearings}
        total = np.array([sum(self.static_force[dx] for dx, _ in pairs),
                          sum(self.static_force[dy] for _, dy in pairs)])
        share = total / len(self.bearings)
        mean = np.zeros(2)
        for a in self.bearings:
            pos = np.array([0.0, -0.5 * a.bearing.radial_clearance])
            if np.hypot(*share) > 0.0 and callable(getattr(a.bearing, "equilibrium", None)):
                try:
                    eq = a.bearing.equilibrium(tuple(share), omega)
                    pos = np.array([eq.x, eq.y])
                except (ConvergenceError, ContactError, InvalidInputError):
                    pass
            q0[a.dof_x] = a.centre[0] + pos[0]
            q0[a.dof_y] = a.centre[1] + pos[1]
            mean += q0[[a.dof_x, a.dof_y]] / len(self.bearings)
        journal = {a.dof_x for a in self.bearings} | {a.dof_y for a in self.bearings}
        for _, dx, dy in self.nodes:
            if dx not in journal and dy not in journal:
                q0[dx], q0[dy] = mean
        return q0

    def static_equilibrium(self, speed: float, q_guess=None, *, tol: float = 1e-10,
                           raise_on_failure: bool = True) -> StaticState:
        """Static equilibrium ``K q = f_static + f_bearing(q, 0, speed)`` (loads other than
        the static force excluded).

        The unknowns are scaled by the bearing clearance; the default guess puts every
        journal at its bearing's equilibrium under an equal share of the static load (see
        ``_equilibrium_guess``). Raises
        :class:`uqrotor.errors.ConvergenceError` on failure unless ``raise_on_failure`` is
        False.
        """
        omega = check_positive("speed", speed, "rad/s")
        n = self.n_dof
        scale = min((a.bearing.radial_clearance for a in self.bearings), default=1e-4)
        if q_guess is None:
            q0 = self._equilibrium_guess(omega)
        else:
            q0 = check_array_finite("q_guess", q_guess, shape=(n,))
        fref = max(float(np.max(np.abs(self.static_force))), 1.0)
        zero = np.zeros(n)

        def residual(z):
            q = z * scale
            r = self.static_force - self.stiffness @ q
            try:
                fb = self.bearing_forces(q, zero, omega)
            except ContactError:
                return np.full(n, 1e3)
            if not np.all(np.isfinite(fb)):
                return np.full(n, 1e3)
            for b, a in enumerate(self.bearings):
                a.scatter(r, fb[b, 0], fb[b, 1])
            return r / fref

        # iterative bearings (SOR to a relative tolerance) limit the attainable residual
        floor = max([1e-8] + [10.0 * float(getattr(a.bearing, "tolerance", 0.0))
                              for a in self.bearings])
        if all(callable(getattr(a.bearing, "coefficients_at", None)) for a in self.bearings):
            z, res, it, message = self._newton(residual, q0 / scale, scale, fref, omega, floor)
        else:
            z, res, it, message = q0 / scale, float(np.max(np.abs(residual(q0 / scale)))), 1, ""
        if not res < floor:
            sol = optimize.root(residual, z, method="hybr", tol=tol)
            res_h = float(np.max(np.abs(residual(sol.x))))
            if res_h < res:
                z, res, message = sol.x, res_h, str(sol.message)
            it += int(sol.nfev)
        ok = bool(res < floor)
        state = StaticState(z * scale, ok, it, res, message or "converged")
        if not ok and raise_on_failure:
            raise ConvergenceError(f"static equilibrium did not converge: {message} "
                                   f"(residual {res:.3g})", iterations=it, residual=res)
        return state

    def _newton(self, residual, z, scale, fref, omega, floor, max_iterations=50):
        """Damped Newton with the bearings' stiffness (``K + K_b``), in units of ``scale``."""
        r = residual(z)
        res = float(np.max(np.abs(r)))
        for it in range(1, max_iterations + 1):
            if res < floor:
                return z, res, it, "Newton converged"
            J = self.stiffness.copy()
            q = z * scale
            try:
                for a in self.bearings:
                    x, y, _, _ = a.relative_state(q, np.zeros_like(q))
                    kb, _ = a.bearing.coefficients_at(x, y, omega)
                    a.scatter_matrix(J, np.asarray(kb))
                dz = np.linalg.solve(J * scale / fref, r)
            except (np.linalg.LinAlgError, ContactError, ConvergenceError):
                return z, res, it, "Newton failed: singular or invalid Jacobian"
            step = 1.0
            while step > 1e-4:
                trial = z + step * dz
                r_trial = residual(trial)
                res_trial = float(np.max(np.abs(r_trial)))
                if res_trial < res:
                    break
                step *= 0.5
            else:
                return z, res, it, "Newton stalled"
            z, r, res = trial, r_trial, res_trial
        return z, res, max_iterations, "Newton reached the iteration limit"


def rigid_rotor(mass: float, bearings, *, span: float = 1.0,
                transverse_inertia: float | None = None, polar_inertia: float = 0.0,
                gravity: float = STANDARD_GRAVITY) -> TransientModel:
    """Rigid rotor on two bearings, DOFs ``(x1, y1, x2, y2)`` of the two journal centres.

    The centre of mass is mid-span. With ``q_c = (q1 + q2)/2`` and tilt
    ``(q2 - q1)/span``, ``M = m/4 [[1, 1], [1, 1]] + I_t/span^2 [[1, -1], [-1, 1]]`` per
    direction; ``I_t = m span^2 / 4`` (the default) makes ``M = diag(m/2)`` so each journal is
    Lund's single-mass rotor carrying ``W/2``. Gyroscopic coupling of the tilts with
    ``polar_inertia`` ``I_p``: ``G`` acts on ``(theta_x, theta_y) = (-tilt_y, tilt_x)``
    with ``I_p omega [[0, 1], [-1, 0]]`` (spin about +z). Gravity along -y.

    Parameters
    ----------
    mass : float
        Rotor mass, kg.
    bearings : bearing or (bearing, bearing)
        Bearing objects at the two ends (one object is used at both ends; give two
        finite-length bearings so that each keeps its own SOR warm start).
    span : float, optional
        Bearing span, m. Default 1.
    transverse_inertia, polar_inertia : float, optional
        About the centre of mass, kg m^2.
    gravity : float, optional
        m/s^2; 0 for a vertical rotor. Default 9.80665.
    """
    m = check_positive("mass", mass, "kg")
    s = check_positive("span", span, "m")
    it = 0.25 * m * s * s if transverse_inertia is None else check_positive(
        "transverse_inertia", transverse_inertia, "kg m^2")
    ip = check_range("polar_inertia", polar_inertia, 0.0, math.inf, "kg m^2")
    g = check_range("gravity", gravity, 0.0, math.inf, "m/s^2")
    pair = tuple(bearings) if isinstance(bearings, list | tuple) else (bearings, bearings)
    if len(pair) != 2:
        raise InvalidInputError(f"bearings must be one bearing or a pair, got {len(pair)}")
    m2 = 0.25 * m * np.array([[1.0, 1.0], [1.0, 1.0]]) + it / s ** 2 * np.array(
        [[1.0, -1.0], [-1.0, 1.0]])
    M = np.zeros((4, 4))
    for d in range(2):
        idx = [d, d + 2]
        M[np.ix_(idx, idx)] = m2
    # tilts: tx = (x2 - x1)/s, ty = (y2 - y1)/s; generalised moments from I_p omega:
    # I_t tx'' + I_p omega ty' = ..., I_t ty'' - I_p omega tx' = ...  (spin +z, x -> y)
    T = np.array([[-1.0, 0.0, 1.0, 0.0], [0.0, -1.0, 0.0, 1.0]]) / s
    G = T.T @ (ip * np.array([[0.0, 1.0], [-1.0, 0.0]])) @ T
    f = M @ np.array([0.0, -g, 0.0, -g])
    return TransientModel.from_matrices(
        M, np.zeros((4, 4)), None, G, static_force=f,
        bearings=[(pair[0], 0, 1, "bearing_1"), (pair[1], 2, 3, "bearing_2")],
        dof_names=("x1", "y1", "x2", "y2"),
        nodes=(("journal_1", 0, 1), ("journal_2", 2, 3)))


def jeffcott_rotor(disk_mass: float, shaft_stiffness: float, bearings, *,
                   journal_mass: float, shaft_damping: float = 0.0,
                   gravity: float = STANDARD_GRAVITY) -> TransientModel:
    """Jeffcott rotor: a disk on a massless shaft between two journals, 6 DOFs.

    DOFs ``(xd, yd, x1, y1, x2, y2)``. The disk is mid-span, so the shaft's elastic energy is
    ``k/2 |q_d - (q_1 + q_2)/2|^2`` per direction: the disk deflection relative to the chord
    through the journals. On rigid bearings the first natural frequency is
    ``sqrt(k / disk_mass)``.

    Parameters
    ----------
    disk_mass : float
        kg.
    shaft_stiffness : float
        Lateral stiffness at the disk with the journals fixed, N/m.
    bearings : bearing or (bearing, bearing)
    journal_mass : float
        Mass of each journal, kg (> 0: ``M`` must be invertible).
    shaft_damping : float, optional
        Viscous damping parallel to the shaft stiffness, N s/m. Default 0.
    gravity : float, optional
        m/s^2. Default 9.80665.
    """
    md = check_positive("disk_mass", disk_mass, "kg")
    k = check_positive("shaft_stiffness", shaft_stiffness, "N/m")
    mj = check_positive("journal_mass", journal_mass, "kg")
    cs = check_range("shaft_damping", shaft_damping, 0.0, math.inf, "N s/m")
    g = check_range("gravity", gravity, 0.0, math.inf, "m/s^2")
    pair = tuple(bearings) if isinstance(bearings, list | tuple) else (bearings, bearings)
    if len(pair) != 2:
        raise InvalidInputError(f"bearings must be one bearing or a pair, got {len(pair)}")
    M = np.diag([md, md, mj, mj, mj, mj])
    link = np.array([[1.0, -0.5, -0.5], [-0.5, 0.25, 0.25], [-0.5, 0.25, 0.25]])
    # disk deflection relative to the journals' mean: k (xd - (x1 + x2)/2)
    K = np.zeros((6, 6))
    C = np.zeros((6, 6))
    for d in range(2):
        idx = [d, 2 + d, 4 + d]
        K[np.ix_(idx, idx)] = k * link
        C[np.ix_(idx, idx)] = cs * link
    f = M @ np.array([0.0, -g, 0.0, -g, 0.0, -g])
    return TransientModel.from_matrices(
        M, K, C, None, static_force=f,
        bearings=[(pair[0], 2, 3, "bearing_1"), (pair[1], 4, 5, "bearing_2")],
        dof_names=("xd", "yd", "x1", "y1", "x2", "y2"),
        nodes=(("disk", 0, 1), ("journal_1", 2, 3), ("journal_2", 4, 5)))


# --------------------------------------------------------------------------------------------
# result
# --------------------------------------------------------------------------------------------
@dataclass
class TransientResult:
    """Histories of a transient (scipy ``OdeResult``-style status fields).

    Attributes
    ----------
    time : ndarray (n_t,)
        s.
    displacement, velocity : ndarray (n_t, n_dof)
        m (rad), m/s (rad/s).
    speed, angle : ndarray (n_t,)
        Speed (rad/s) and shaft angle (rad).
    bearing_force : ndarray (n_t, n_b, 2)
        Film force on each journal, N.
    journal_position : ndarray (n_t, n_b, 2)
        Journal centre relative to the bush centre, m.
    eccentricity_ratio : ndarray (n_t, n_b)
    random_load_factor : ndarray (n_t, n_r)
        Factor applied to each rotating load (1 for deterministic ones).
    random_load_sequences : list of RandomLoadSequence or None
        The drawn k-1 sequences (None for deterministic rotating loads).
    status : int
        0 finished, 2 contact, 4 non-finite state.
    message : str
    n_steps : int
        Steps taken.
    events : dict
        Event name -> time (s), e.g. ``{"contact": 0.73}``.
    dt : float
        Step, s.
    method : str
        ``"numba"`` or ``"python"``.
    integrator : str
        ``"rk4"`` or ``"hht(alpha=...)"``.
    newton_iterations : dict
        HHT only: ``{"max": per-step maximum, "total": all steps}``.
    """

    time: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    speed: np.ndarray
    angle: np.ndarray
    bearing_force: np.ndarray
    journal_position: np.ndarray
    eccentricity_ratio: np.ndarray
    random_load_factor: np.ndarray
    random_load_sequences: list
    status: int
    message: str
    n_steps: int
    events: dict
    dt: float
    method: str
    integrator: str = "rk4"
    newton_iterations: dict = field(default_factory=dict)
    dof_names: tuple = ()
    nodes: tuple = ()
    bearing_names: tuple = ()
    seed_entropy: int | None = None

    @property
    def success(self) -> bool:
        """True if the end time was reached (status 0)."""
        return self.status == 0

    def node_displacement(self, node: str) -> np.ndarray:
        """``(n_t, 2)`` x/y displacement of a named node, m."""
        for name, dx, dy in self.nodes:
            if name == node:
                return self.displacement[:, [dx, dy]]
        raise InvalidInputError(f"node must be one of {[n for n, _, _ in self.nodes]}, "
                                f"got {node!r}")

    def to_dataset(self, config_text: str = ""):
        """``xr.Dataset`` of kind ``transient/1`` (docs/design/schema.md)."""
        import xarray as xr

        node_names = [n for n, _, _ in self.nodes]
        ndx = [[dx, dy] for _, dx, dy in self.nodes]
        coords = {"time": ("time", self.time, {"units": "s", "long_name": "time"}),
                  "direction": ("direction", ["x", "y"]),
                  "dof": ("dof", list(self.dof_names)),
                  "bearing": ("bearing", list(self.bearing_names))}
        data = {
            "speed": (("time",), self.speed, {"units": "rad/s", "long_name": "rotor speed"}),
            "shaft_angle": (("time",), self.angle, {"units": "rad", "long_name": "shaft angle"}),
            "dof_displacement": (("time", "dof"), self.displacement,
                                 {"units": "m or rad", "long_name": "generalised displacement"}),
            "dof_velocity": (("time", "dof"), self.velocity,
                             {"units": "m/s or rad/s", "long_name": "generalised velocity"}),
            "journal_position": (("time", "bearing", "direction"), self.journal_position,
                                 {"units": "m", "long_name": "journal centre rel. bush centre"}),
            "eccentricity_ratio": (("time", "bearing"), self.eccentricity_ratio,
                                   {"units": "1", "long_name": "journal eccentricity ratio"}),
            "bearing_force": (("time", "bearing", "direction"), self.bearing_force,
                              {"units": "N", "long_name": "film force on the journal"}),
        }
        if node_names:
            coords["node"] = ("node", node_names)
            data["displacement"] = (("time", "node", "direction"), self.displacement[:, ndx],
                                    {"units": "m", "long_name": "node displacement"})
            data["velocity"] = (("time", "node", "direction"), self.velocity[:, ndx],
                                {"units": "m/s", "long_name": "node velocity"})
        n_r = self.random_load_factor.shape[1]
        if n_r:
            coords["rotating_load"] = ("rotating_load", np.arange(n_r))
            data["rotating_load_factor"] = (("time", "rotating_load"), self.random_load_factor,
                                            {"units": "1", "long_name": "P_rand / P applied"})
        k1 = [(i, s) for i, s in enumerate(self.random_load_sequences) if s is not None]
        if k1:
            # schema's random_load_factor(time): the first k-1 load
            data["random_load_factor"] = (("time",), self.random_load_factor[:, k1[0][0]],
                                          {"units": "1", "long_name": "k-1 factor P_rand/P"})
            n_up = max(s.factor.size for _, s in k1)
            sign = np.zeros((len(k1), n_up), dtype=np.int8)
            delta = np.full((len(k1), n_up), np.nan)
            for j, (_, s) in enumerate(k1):
                sign[j, :s.factor.size] = s.sign
                delta[j, :s.factor.size] = s.delta_percent
            coords["k1_load"] = ("k1_load", [i for i, _ in k1])
            coords["k1_update"] = ("k1_update", np.arange(n_up))
            data["k1_sign"] = (("k1_load", "k1_update"), sign,
                               {"units": "1", "long_name": "k-1 drawn sign"})
            data["k1_delta_percent"] = (("k1_load", "k1_update"), delta,
                                        {"units": "percent", "long_name": "k-1 drawn dP1"})
            data["k1_update_interval"] = (("k1_load",), [s.update_interval for _, s in k1],
                                          {"units": "s", "long_name": "k-1 update interval"})
        ds = xr.Dataset({k: xr.Variable(*v) for k, v in data.items()},
                        coords={k: xr.Variable(*v) for k, v in coords.items()})
        ds["speed_rpm"] = ("time", self.speed * 30.0 / math.pi,
                           {"units": "rpm", "long_name": "rotor speed"})
        for name in ds.variables:
            if name in VARIABLES["transient"]:
                ds[name].attrs.update(variable_attrs("transient", str(name)))
        ds.attrs.update(provenance_attrs(config_text, self.seed_entropy))
        ds.attrs.update({"uqrotor_schema": "transient/1", "status": int(self.status),
                         "message": self.message, "success": int(self.success),
                         "n_steps": int(self.n_steps), "time_step": float(self.dt),
                         "method": self.method, "integrator": self.integrator,
                         "newton_iterations_max": int(self.newton_iterations.get("max", 0)),
                         "newton_iterations_total": int(self.newton_iterations.get(
                             "total", 0)),
                         "event_contact_time": float(self.events.get("contact", np.nan)),
                         "event_nonfinite_time": float(self.events.get("nonfinite", np.nan))})
        return ds

    def to_netcdf(self, path, config_text: str = "") -> None:
        """Write :meth:`to_dataset` to a netCDF file."""
        self.to_dataset(config_text).to_netcdf(path)


# --------------------------------------------------------------------------------------------
# simulation
# --------------------------------------------------------------------------------------------
def _draw_sequences(model: TransientModel, rng, duration: float, dt: float):
    sequences = []
    for r in model.rotating_loads:
        if isinstance(r, K1RandomLoad):
            if not isinstance(rng, np.random.Generator):
                raise InvalidInputError(
                    "rng must be a numpy.random.Generator when the model has a K1RandomLoad, "
                    f"got {rng!r}")
            n_up, interval = r.n_updates(duration, dt)
            sequences.append(r.draw(n_up, rng, update_interval=interval))
        else:
            sequences.append(None)
    return sequences


def _pack_loads(model: TransientModel, sequences):
    unb_dof = np.array([[u.dof_x, u.dof_y] for u in model.unbalances], dtype=np.int64
                       ).reshape(-1, 2)
    unb_moment = np.array([u.moment for u in model.unbalances], dtype=float)
    unb_phase = np.array([u.phase for u in model.unbalances], dtype=float)
    bases = [r.load if isinstance(r, K1RandomLoad) else r for r in model.rotating_loads]
    rot_dof = np.array([[b.dof_x, b.dof_y] for b in bases], dtype=np.int64).reshape(-1, 2)
    rot_mag = np.array([b.magnitude for b in bases], dtype=float)
    rot_moment = np.array([b.unbalance_moment for b in bases], dtype=float)
    rot_phase = np.array([b.phase for b in bases], dtype=float)
    n_fac = max([1] + [s.factor.size for s in sequences if s is not None])
    rot_factor = np.ones((len(bases), n_fac))
    rot_interval = np.full(len(bases), 1e300)
    for i, s in enumerate(sequences):
        if s is not None:
            rot_factor[i, :s.factor.size] = s.factor
            rot_factor[i, s.factor.size:] = s.factor[-1]
            rot_interval[i] = s.update_interval
    return (unb_dof, unb_moment, unb_phase, rot_dof, rot_mag, rot_moment, rot_phase,
            rot_factor, rot_interval)


def simulate_transient(model: TransientModel, speed, t_end: float, dt: float, *,
                       initial_state="equilibrium", rng: np.random.Generator | None = None,
                       save_every: int = 1, method: str = "auto", contact_ratio: float = 0.98,
                       seed_entropy: int | None = None, integrator: str = "rk4",
                       hht_alpha: float = 0.0, newton_tolerance: float | None = None,
                       max_newton: int = 20) -> TransientResult:
    """Integrate the nonlinear rotor-bearing equations with a fixed step.

    ``integrator="rk4"`` (default): explicit classical RK4, bearing forces at every stage.
    ``integrator="hht"``: implicit HHT-alpha (Newmark average acceleration for
    ``hht_alpha = 0``) with Newton iterations on the bearing forces at every step, for stiff
    models (fine FE meshes) whose highest modes would force a tiny explicit step (numba path
    for short bearings; Python path with modified Newton for bearings with
    ``coefficients_at``). The run stops with status 2 when any
    bearing reaches ``contact_ratio`` (reported in ``events["contact"]``), status 4 on a
    non-finite state. Step size: resolve the fastest relevant period (bearing-film modes,
    the running speed) with >= ~50 steps; see docs/design/transient.md.

    Parameters
    ----------
    model : TransientModel
    speed : float or SpeedProfile
        Constant speed (rad/s) or a profile (times from 0).
    t_end : float
        End time, s (the run starts at t = 0).
    dt : float
        Step, s.
    initial_state : "equilibrium" or (q0, v0), optional
        ``"equilibrium"``: static equilibrium at the initial speed, zero velocity.
    rng : numpy.random.Generator, optional
        Required if the model has a :class:`K1RandomLoad`; sequences are drawn in the order
        of ``model.rotating_loads``.
    save_every : int, optional
        Store every ``save_every``-th step (>= 1). Default 1.
    method : {"auto", "numba", "python"}, optional
        ``"auto"``: numba when every bearing has ``short_bearing_parameters()``.
    contact_ratio : float, optional
        Eccentricity ratio that counts as contact, (0, 1]. Default 0.98.
    seed_entropy : int, optional
        Entropy of the root ``SeedSequence`` the ``rng`` came from, stored in the dataset
        attributes (docs/design/rng.md).
    integrator : {"rk4", "hht"}, optional
        Time integrator, see above. Default ``"rk4"``.
    hht_alpha : float, optional
        HHT parameter in [-1/3, 0]; negative values damp the highest frequencies. Default 0.
    newton_tolerance : float, optional
        HHT Newton convergence on ``max |dq|``, m. Default 1e-9 x the smallest clearance.
    max_newton : int, optional
        HHT Newton iteration limit per step; exceeding it ends the run with status 1.

    Returns
    -------
    TransientResult

    Examples
    --------
    >>> model = rigid_rotor(50.0, ShortBearing(0.025, 0.02, 50e-6, 0.02))
    >>> res = simulate_transient(model, 300.0, 0.05, 2e-5, save_every=50)
    >>> res.success, res.n_steps
    (True, 2500)
    """
    if not isinstance(model, TransientModel):
        raise InvalidInputError(f"model must be a TransientModel, got {model!r}")
    profile = speed if isinstance(speed, SpeedProfile) else SpeedProfile.constant(
        check_range("speed", speed, 0.0, math.inf, "rad/s"))
    t_end = check_positive("t_end", t_end, "s")
    dt = check_positive("dt", dt, "s")
    n_steps = int(math.ceil(t_end / dt - 1e-9))
    save_every = check_int("save_every", save_every, minimum=1)
    check_choice("method", method, METHODS)
    check_choice("integrator", integrator, INTEGRATORS)
    alpha = check_range("hht_alpha", hht_alpha, -1.0 / 3.0, 0.0)
    max_newton = check_int("max_newton", max_newton, minimum=1)
    if newton_tolerance is None:
        newton_tolerance = 1e-9 * min((a.bearing.radial_clearance for a in model.bearings),
                                      default=1e-3)
    newton_tolerance = check_positive("newton_tolerance", newton_tolerance, "m")
    contact_ratio = check_range("contact_ratio", contact_ratio, 0.0, 1.0, low_inclusive=False)
    n = model.n_dof
    if isinstance(initial_state, str):
        check_choice("initial_state", initial_state, ("equilibrium",))
        w0 = float(profile.speed(0.0))
        if w0 <= 0.0 and model.bearings:
            raise InvalidInputError(
                "initial_state must be (q0, v0) when the initial speed is 0 (a film carries "
                "no static load at rest), got 'equilibrium'")
        q0 = model.static_equilibrium(w0).displacement
        v0 = np.zeros(n)
    else:
        try:
            q0, v0 = initial_state
        except (TypeError, ValueError):
            raise InvalidInputError(f"initial_state must be 'equilibrium' or (q0, v0), got "
                                    f"{initial_state!r}") from None
        q0 = check_array_finite("initial_state q0", q0, shape=(n,))
        v0 = check_array_finite("initial_state v0", v0, shape=(n,))
    short = all(_short_parameters(a.bearing) is not None for a in model.bearings)
    if method == "numba" and not short:
        raise InvalidInputError("method must be 'python' or 'auto' when a bearing has no "
                                "short_bearing_parameters(), got 'numba'")
    use_numba = method == "numba" or (method == "auto" and short)
    if integrator == "hht" and not use_numba and not all(
            callable(getattr(a.bearing, "coefficients_at", None)) for a in model.bearings):
        raise InvalidInputError("integrator must be 'rk4' when a bearing has no "
                                "coefficients_at(x, y, speed), got 'hht'")
    film = [_has_film_memory(a.bearing) for a in model.bearings]
    if any(film):
        if integrator != "rk4":
            raise InvalidInputError(
                f"integrator must be 'rk4' when a bearing has film_memory (the transient "
                f"film steps with RK4 stages), got {integrator!r}")
        ids = [id(a.bearing) for a, f in zip(model.bearings, film) if f]
        if len(set(ids)) != len(ids):
            raise InvalidInputError(
                "bearings with film_memory must be distinct objects (each carries its own "
                "film content), got one object at several attachments")
    sequences = _draw_sequences(model, rng, n_steps * dt, dt)
    packed = _pack_loads(model, sequences)
    newton = {}
    if any(film):
        out = _run_rotor_rk4_film(model, profile, q0, v0, dt, n_steps, save_every,
                                  contact_ratio, packed)
    elif use_numba and integrator == "hht":
        out, newton = _run_numba_hht(model, profile, q0, v0, dt, n_steps, save_every,
                                     contact_ratio, packed, alpha, newton_tolerance,
                                     max_newton)
    elif use_numba:
        out = _run_numba(model, profile, q0, v0, dt, n_steps, save_every, contact_ratio, packed)
    elif integrator == "hht":
        out, newton = run_rotor_hht(model, profile, q0, v0, dt, n_steps, save_every,
                                    contact_ratio, packed, alpha, newton_tolerance, max_newton)
    else:
        out = run_rotor_rk4(model, profile, q0, v0, dt, n_steps, save_every, contact_ratio,
                            packed)
    t, q, v, fb, fac, status, steps, event_time = out
    prof = profile.as_array()
    w = np.array([speed_profile_at(ti, prof)[0] for ti in t])
    ang = np.array([speed_profile_at(ti, prof)[2] for ti in t])
    jp = np.array([[a.relative_state(qi, qi)[:2] for a in model.bearings] for qi in q]
                  ).reshape(t.size, len(model.bearings), 2)
    clear = np.array([a.bearing.radial_clearance for a in model.bearings])
    ecc = np.hypot(jp[..., 0], jp[..., 1]) / clear if model.bearings else np.zeros((t.size, 0))
    events = {}
    if status == 1:
        events["newton_failure"] = float(event_time)
    elif status == 2:
        events["contact"] = float(event_time)
    elif status == 4:
        events["nonfinite"] = float(event_time)
    message = STATUS_MESSAGES[int(status)]
    if status:
        message += f" (t = {event_time:.6g} s)"
    return TransientResult(
        time=t, displacement=q, velocity=v, speed=w, angle=ang, bearing_force=fb,
        journal_position=jp, eccentricity_ratio=ecc, random_load_factor=fac,
        random_load_sequences=sequences, status=int(status), message=message,
        n_steps=int(steps), events=events, dt=dt, method="numba" if use_numba else "python",
        integrator=integrator if integrator == "rk4" else f"hht(alpha={alpha:g})",
        newton_iterations=newton,
        dof_names=model.dof_names, nodes=model.nodes,
        bearing_names=tuple(a.name for a in model.bearings),
        seed_entropy=None if seed_entropy is None else check_int("seed_entropy", seed_entropy))


#: methods of the film-state protocol (with ``film_memory = True``)
FILM_HOOKS = ("film_start", "film_stage_force", "film_accept")


def _has_film_memory(bearing) -> bool:
    """Does the bearing carry a film state between time steps (film-state protocol)?"""
    return bool(getattr(bearing, "film_memory", False)) and all(
        callable(getattr(bearing, name, None)) for name in FILM_HOOKS)


class _FilmModelView:
    """The model as the RK4 right-hand side sees it, with the stage forces of film-state
    bearings taken against the content of the step start (``tau`` from the step start)."""

    def __init__(self, model):
        self._model = model
        self._film = [_has_film_memory(a.bearing) for a in model.bearings]
        self.tau = 0.0

    def __getattr__(self, name):
        return getattr(self._model, name)

    def bearing_forces(self, q, v, speed) -> np.ndarray:
        out = np.empty((len(self._model.bearings), 2))
        for b, a in enumerate(self._model.bearings):
            x, y, vx, vy = a.relative_state(q, v)
            if self._film[b]:
                out[b] = a.bearing.film_stage_force(x, y, vx, vy, speed, self.tau)
            else:
                out[b] = a.bearing.force(x, y, vx, vy, speed)
        return out

    def film_forces(self, q, v, speed, tau=None) -> np.ndarray:
        """Start (``tau`` None) or accept (``tau`` > 0) the film-state bearings at ``(q, v)``;
        plain forces for the others."""
        out = np.empty((len(self._model.bearings), 2))
        for b, a in enumerate(self._model.bearings):
            x, y, vx, vy = a.relative_state(q, v)
            if not self._film[b]:
                out[b] = a.bearing.force(x, y, vx, vy, speed)
            elif tau is None:
                out[b] = a.bearing.film_start(x, y, vx, vy, speed)
            else:
                out[b] = a.bearing.film_accept(x, y, vx, vy, speed, tau)
        return out


class _FilmRHS(_PythonRHS):
    """RK4 right-hand side whose film-state bearings see ``tau = t - t_step``."""

    def __init__(self, model, profile, packed, dt):
        super().__init__(_FilmModelView(model), profile, packed, dt)
        self.t_step = 0.0

    def __call__(self, t, y):
        self.model.tau = t - self.t_step
        return super().__call__(t, y)


def _run_rotor_rk4_film(model, profile, q0, v0, dt, n_steps, save_every, contact_ratio,
                        packed):
    """RK4 with film-state bearings (film-content memory); same outputs as ``run_rotor_rk4``.

    Per step: stage 1 takes the accepted film force of the step start (no solve), stages
    2-4 solve the backward-Euler film over ``tau = dt/2, dt/2, dt`` from the content of the
    step start (the content is frozen during the stages), and the accepted end state solves
    it over ``dt`` and stores the new content (``film_accept``): 4 film solves per step, as
    the quasi-steady path. Stored bearing forces are the accepted ones. Failures end the
    run with a status (1 a film solve did not converge, 2 contact, 4 non-finite state).
    """
    n = model.n_dof
    rhs = _FilmRHS(model, profile, packed, dt)
    view = rhs.model
    prof = rhs.profile
    clear = np.array([a.bearing.radial_clearance for a in model.bearings])
    t_bound = n_steps * dt
    y = np.concatenate([q0, v0]).astype(float)
    rhs.set_step(0)
    status, event_time, steps = 0, np.nan, 0
    try:
        fb = view.film_forces(q0, v0, float(speed_profile_at(0.0, prof)[0]))
    except ContactError:
        fb, status, event_time = np.full((len(model.bearings), 2), np.nan), 2, 0.0
    except ConvergenceError:
        fb, status, event_time = np.full((len(model.bearings), 2), np.nan), 1, 0.0
    times, states, forces, factors = [0.0], [y.copy()], [fb], [rhs.factors()]
    t = 0.0
    k = 0
    while status == 0 and k < n_steps:
        rhs.set_step(k)
        rhs.t_step = t
        t_next = min((k + 1) * dt, t_bound)
        h = t_next - t
        try:
            with np.errstate(all="ignore"):
                y_new = rk4_step(rhs, t, y, h)
            if not np.all(np.isfinite(y_new)):
                status, event_time = 4, t_next
                break
            w1 = float(speed_profile_branch(t_next, rhs.t_branch, prof)[0])
            fb = view.film_forces(y_new[:n], y_new[n:], w1, tau=h)
        except ContactError:
            status, event_time = 2, t_next
            break
        except ConvergenceError:
            status, event_time = 1, t_next
            break
        t, y, k = t_next, y_new, k + 1
        steps = k
        if model.bearings:
            r = np.array([a.relative_state(y[:n], y[:n])[:2] for a in model.bearings])
            if np.max(np.hypot(r[:, 0], r[:, 1]) / clear) >= contact_ratio:
                status, event_time = 2, t
        if k % save_every == 0 or k == n_steps or status:
            rhs.set_step(k)
            times.append(t)
            states.append(y.copy())
            forces.append(fb)
            factors.append(rhs.factors())
    ys = np.array(states)
    nb = len(model.bearings)
    fb_arr = np.array(forces).reshape(-1, nb, 2) if nb else np.zeros((len(times), 0, 2))
    return (np.array(times), ys[:, :n], ys[:, n:], fb_arr,
            np.array(factors).reshape(len(times), -1), status, steps, event_time)


def _short_parameters(bearing) -> tuple[float, float, float, float] | None:
    """``(radius, length, clearance, viscosity)`` if the bearing is a closed-form short one.

    :class:`ShortBearing` (``short_bearing_parameters()``) or a
    ``uqrotor.physics.bearing.JournalBearing`` with ``model='short'``.
    """
    method = getattr(bearing, "short_bearing_parameters", None)
    if callable(method):
        return tuple(float(v) for v in method())
    geometry = getattr(bearing, "geometry", None)
    if getattr(bearing, "model", None) == "short" and geometry is not None:
        return (float(geometry.radius), float(geometry.length),
                float(geometry.radial_clearance), float(bearing.viscosity))
    return None


def _bearing_arrays(model):
    brg_dof = np.array([[a.dof_x, a.dof_y, a.housing_dof_x, a.housing_dof_y]
                        for a in model.bearings], dtype=np.int64).reshape(-1, 4)
    brg_param = np.array([_short_parameters(a.bearing) for a in model.bearings],
                         dtype=float).reshape(-1, 4)
    brg_centre = np.array([a.centre for a in model.bearings], dtype=float).reshape(-1, 2)
    return brg_dof, brg_param, brg_centre


def _run_numba_hht(model, profile, q0, v0, dt, n_steps, save_every, contact_ratio, packed,
                   alpha, newton_tolerance, max_newton):
    (unb_dof, unb_moment, unb_phase, rot_dof, rot_mag, rot_moment, rot_phase, rot_factor,
     rot_interval) = packed
    brg_dof, brg_param, brg_centre = _bearing_arrays(model)
    (t, q, v, fb, fac, _, status, steps, event_time, newton_max,
     newton_total) = hht_short_bearing_run(
        q0.copy(), v0.copy(), 0.0, dt, n_steps, save_every, contact_ratio, alpha,
        newton_tolerance, max_newton, model.mass, model.stiffness, model.damping,
        model.gyroscopic, model.static_force, unb_dof, unb_moment, unb_phase, rot_dof,
        rot_mag, rot_moment, rot_phase, rot_factor, rot_interval, brg_dof, brg_param,
        brg_centre, profile.as_array())
    return ((t, q, v, fb, fac, status, steps, event_time),
            {"max": int(newton_max), "total": int(newton_total)})


def _run_numba(model, profile, q0, v0, dt, n_steps, save_every, contact_ratio, packed):
    (unb_dof, unb_moment, unb_phase, rot_dof, rot_mag, rot_moment, rot_phase, rot_factor,
     rot_interval) = packed
    brg_dof, brg_param, brg_centre = _bearing_arrays(model)
    t, q, v, fb, fac, _, status, steps, event_time = rk4_short_bearing_run(
        q0.copy(), v0.copy(), 0.0, dt, n_steps, save_every, contact_ratio,
        model.mass_inverse, model.stiffness, model.damping, model.gyroscopic,
        model.static_force, unb_dof, unb_moment, unb_phase, rot_dof, rot_mag, rot_moment,
        rot_phase, rot_factor, rot_interval, brg_dof, brg_param, brg_centre,
        profile.as_array())
    return t, q, v, fb, fac, status, steps, event_time
