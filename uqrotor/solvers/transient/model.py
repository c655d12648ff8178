"""Transient model: matrices, bearing attachments, loads; the closed-form short bearing
with the radius-first constructor; the rigid-rotor and Jeffcott builders."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from uqrotor.errors import ContactError, ConvergenceError, InvalidInputError
from uqrotor.physics.loads import (
    STANDARD_GRAVITY,
    K1RandomLoad,
    RandomForce,
    RotatingLoad,
    Unbalance,
)
from uqrotor.physics.rotor.short_bearing import ShortBearing as _DiameterShortBearing
from uqrotor.physics.system import FILM_FROM_ROTOR, film_tilt
from uqrotor.validation import (
    check_array_finite,
    check_int,
    check_positive,
    check_range,
)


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

    Moment-coupled film (``rot_dof_x, rot_dof_y`` >= 0, the journal's rotations about +x and
    +y): the film also sees the tilt ``(tilt_x, tilt_y) = (q[rot_dof_y], -q[rot_dof_x]) -
    tilt`` (journal slope minus the bush-axis tilt ``tilt``, rad;
    :data:`uqrotor.physics.system.FILM_FROM_ROTOR`) and its moment ``(Mx, My)`` acts on the
    rotation DOFs; the bearing needs ``force_moment`` and ``coefficients_tilt_at``
    (finite-length ``JournalBearing``). The closed-form short bearing (numba path) carries
    no moment and stays force-only.
    """

    bearing: object
    dof_x: int
    dof_y: int
    name: str
    centre: tuple[float, float] = (0.0, 0.0)
    housing_dof_x: int = -1
    housing_dof_y: int = -1
    rot_dof_x: int = -1
    rot_dof_y: int = -1
    tilt: tuple[float, float] = (0.0, 0.0)

    @property
    def moment(self) -> bool:
        """Is the film moment coupled (rotation DOFs given)?"""
        return self.rot_dof_x >= 0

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

    def relative_tilt(self, q, v) -> tuple[float, float, float, float]:
        """Film ``(tilt_x, tilt_y, tilt_rate_x, tilt_rate_y)`` (rad, rad/s); zeros when the
        moment is not coupled."""
        if not self.moment:
            return 0.0, 0.0, 0.0, 0.0
        tx, ty = film_tilt(q[self.rot_dof_x], q[self.rot_dof_y])
        wx, wy = film_tilt(v[self.rot_dof_x], v[self.rot_dof_y])
        return tx - self.tilt[0], ty - self.tilt[1], wx, wy

    def loads(self, q, v, speed) -> tuple[float, float, float, float]:
        """Film force and moment ``(Fx, Fy, Mx, My)`` (N, N m) on the journal; the moment is
        zero for a force-only film."""
        x, y, vx, vy = self.relative_state(q, v)
        if not self.moment:
            fx, fy = self.bearing.force(x, y, vx, vy, speed)
            return fx, fy, 0.0, 0.0
        tx, ty, wx, wy = self.relative_tilt(q, v)
        return self.bearing.force_moment(x, y, vx, vy, speed, tilt=(tx, ty),
                                         tilt_rate=(wx, wy))

    def eccentricity(self, q) -> float:
        """Largest eccentricity ratio along the bearing (mid-plane for a force-only film)."""
        x, y, _, _ = self.relative_state(q, q)
        c = self.bearing.radial_clearance
        if not self.moment:
            return math.hypot(x, y) / c
        tx, ty, _, _ = self.relative_tilt(q, q)
        half = 0.5 * self.bearing.geometry.length
        return max(math.hypot(x + half * tx, y + half * ty),
                   math.hypot(x - half * tx, y - half * ty)) / c

    def scatter(self, f: np.ndarray, fx: float, fy: float, mx: float = 0.0,
                my: float = 0.0) -> None:
        """Add the film force ``(fx, fy)`` (N), and the moment ``(mx, my)`` (N m) of a
        moment-coupled film, to the force vector ``f`` in place."""
        f[self.dof_x] += fx
        f[self.dof_y] += fy
        if self.housing_dof_x >= 0:
            f[self.housing_dof_x] -= fx
            f[self.housing_dof_y] -= fy
        if self.moment:
            f[self.rot_dof_x] += mx
            f[self.rot_dof_y] += my

    def coefficients(self, q, v, speed) -> tuple[np.ndarray, np.ndarray]:
        """Film (K, C) at the state: 2x2, or 4x4 over (x, y, tilt_x, tilt_y) for a
        moment-coupled film."""
        x, y, vx, vy = self.relative_state(q, v)
        if self.moment:
            tx, ty, wx, wy = self.relative_tilt(q, v)
            return self.bearing.coefficients_tilt_at(x, y, speed, tilt=(tx, ty), vx=vx, vy=vy,
                                                     tilt_rate=(wx, wy))
        try:
            return self.bearing.coefficients_at(x, y, speed, vx=vx, vy=vy)
        except TypeError:  # coefficients_at(x, y, speed) without velocities
            return self.bearing.coefficients_at(x, y, speed)

    def scatter_matrix(self, jac: np.ndarray, block: np.ndarray) -> None:
        """Add a bearing block (stiffness-like, ``d(-F)/dr``) to ``jac`` in place: a 2x2
        block ``+`` on the journal and housing diagonals, ``-`` on their couplings; a 4x4
        film block (x, y, tilt_x, tilt_y) of a moment-coupled film as ``B^T K B`` over the
        journal's (x, y, rot_x, rot_y) and the housing's (x, y)."""
        block = np.asarray(block)
        if block.shape == (4, 4):
            dofs = [self.dof_x, self.dof_y, self.rot_dof_x, self.rot_dof_y]
            bmat = FILM_FROM_ROTOR.copy()
            if self.housing_dof_x >= 0:
                dofs += [self.housing_dof_x, self.housing_dof_y]
                house = np.zeros((4, 2))
                house[0, 0] = house[1, 1] = -1.0
                bmat = np.hstack((bmat, house))
            jac[np.ix_(dofs, dofs)] += bmat.T @ block @ bmat
            return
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
    rotating_loads : tuple of RotatingLoad, K1RandomLoad or RandomForce
    dof_names : tuple of str
    nodes : tuple of (name, dof_x, dof_y)
        Translation DOF pairs reported as ``displacement(time, node, direction)``.
    speed_stiffness : ndarray (n, n) or None
        Stiffness per rad/s of spin speed (N/m / (rad/s): a seal's
        ``cross_coupled_stiffness_per_speed``): the stiffness at ``omega(t)`` is
        ``K + omega(t) K1``; None when nothing depends on the speed.
    """

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    gyroscopic: np.ndarray
    bearings: tuple[BearingAttachment, ...]
    static_force: np.ndarray
    unbalances: tuple[Unbalance, ...] = ()
    rotating_loads: tuple[RotatingLoad | K1RandomLoad | RandomForce, ...] = ()
    dof_names: tuple[str, ...] = ()
    nodes: tuple[tuple[str, int, int], ...] = ()
    mass_inverse: np.ndarray = field(default=None, repr=False)
    speed_stiffness: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.mass_inverse is None:  # constructed directly rather than by from_matrices
            object.__setattr__(self, "mass_inverse", np.linalg.inv(self.mass))

    @classmethod
    def from_matrices(cls, M, K, C=None, G=None, *, bearings=(), static_force=None,
                      unbalances=(), rotating_loads=(), dof_names=None,
                      nodes=None, K1=None) -> TransientModel:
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
        rotating_loads : sequence of RotatingLoad, K1RandomLoad or RandomForce
        dof_names : sequence of str, optional
            Default ``q0, q1, ...``.
        nodes : sequence of (name, dof_x, dof_y), optional
            Default: the bearing DOF pairs.
        K1 : array_like (n, n), optional
            Stiffness per rad/s of spin speed (``K + omega K1`` at speed ``omega``; None or
            zero: none).
        """
        M = _as_square("M", M, None)
        n = M.shape[0]
        K = _as_square("K", K, n)
        C = np.zeros((n, n)) if C is None else _as_square("C", C, n)
        G = np.zeros((n, n)) if G is None else _as_square("G", G, n)
        K1 = None if K1 is None else _as_square("K1", K1, n)
        if K1 is not None and not np.any(K1):
            K1 = None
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
            rx, ry = int(item.rot_dof_x), int(item.rot_dof_y)
            if (rx < 0) != (ry < 0):
                raise InvalidInputError(f"bearings[{i}] rotation DOFs must both be >= 0 or "
                                        f"both -1, got ({rx}, {ry})")
            if rx >= 0:
                rx, ry = dof(f"bearings[{i}] rot_dof_x", rx), dof(f"bearings[{i}] rot_dof_y",
                                                                  ry)
                if not all(callable(getattr(item.bearing, a, None))
                           for a in ("force_moment", "coefficients_tilt_at")) or getattr(
                        item.bearing, "model", "finite") != "finite":
                    raise InvalidInputError(
                        f"bearings[{i}] with rotation DOFs (film moment) needs a finite-length "
                        f"film with force_moment and coefficients_tilt_at, got "
                        f"{item.bearing!r}")
                if getattr(item.bearing, "film_memory", False):
                    raise InvalidInputError(
                        f"bearings[{i}] with rotation DOFs (film moment) must not have "
                        "film_memory: the transient film state carries no tilt; use "
                        "film_moment = false or film_memory = false")
            elif tuple(item.tilt) != (0.0, 0.0):
                raise InvalidInputError(f"bearings[{i}] tilt must be (0, 0) without rotation "
                                        f"DOFs (force-only film), got {item.tilt}")
            item = dataclasses.replace(item, dof_x=dof(f"bearings[{i}] dof_x", item.dof_x),
                                       dof_y=dof(f"bearings[{i}] dof_y", item.dof_y),
                                       housing_dof_x=hx, housing_dof_y=hy,
                                       rot_dof_x=rx, rot_dof_y=ry,
                                       centre=tuple(check_array_finite(
                                           f"bearings[{i}] centre", item.centre, shape=(2,))),
                                       tilt=tuple(float(v) for v in check_array_finite(
                                           f"bearings[{i}] tilt", item.tilt, shape=(2,))))
            attached.append(item)
        for u in unbalances:
            if not isinstance(u, Unbalance):
                raise InvalidInputError(f"unbalances must hold Unbalance objects, got {u!r}")
            dof("unbalance dof_x", u.dof_x)
            dof("unbalance dof_y", u.dof_y)
        for r in rotating_loads:
            if not isinstance(r, RotatingLoad | K1RandomLoad | RandomForce):
                raise InvalidInputError(
                    f"rotating_loads must hold RotatingLoad, K1RandomLoad or RandomForce "
                    f"objects, got {r!r}")
            base = r if isinstance(r, RotatingLoad) else r.load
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
                   names, node_list, minv, K1)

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
        coupled = getattr(system, "bearing_moment_coupled", lambda: [False] * len(names))()
        tilts = (np.asarray(system.bearing_tilts(), dtype=float).reshape(-1, 2)
                 if any(coupled) else np.zeros((len(names), 2)))
        attached = []
        for i, (b, jx, jy, hx, hy) in enumerate(system.bearing_attachments()):
            # moment-coupled film: the journal node's rotations (rot_x, rot_y) follow (x, y)
            rot = (jx + 2, jx + 3) if coupled[i] else (-1, -1)
            attached.append(BearingAttachment(b, jx, jy, str(names[i]), tuple(offsets[i]), hx,
                                              hy, *rot, tuple(tilts[i])))
        unbalances = [Unbalance(u.mass_radius, 1.0, u.phase, 4 * u.node, 4 * u.node + 1)
                      for u in system.unbalances] + list(extra_unbalances)
        return cls.from_matrices(
            system.mass_matrix(), system.stiffness_matrix(), system.damping_matrix(),
            system.gyroscopic_matrix(), bearings=attached, static_force=system.static_force(),
            unbalances=unbalances,
            rotating_loads=list(rotating_loads) + bow_rotating_loads(system),
            nodes=[(i, 4 * i, 4 * i + 1) for i in range(n_nodes)],
            K1=getattr(system, "speed_stiffness_matrix", lambda: None)())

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
            dof_names=self.dof_names, nodes=self.nodes, K1=self.speed_stiffness)

    def stiffness_at(self, speed: float) -> np.ndarray:
        """Structural stiffness ``K + speed K1`` (N/m) at spin speed ``speed`` (rad/s)."""
        if self.speed_stiffness is None:
            return self.stiffness
        return self.stiffness + float(speed) * self.speed_stiffness

    def kernel_stiffness(self) -> np.ndarray:
        """``(1, n, n)`` = ``[K]`` or ``(2, n, n)`` = ``[K, K1]``: the integrators' form (the
        numba kernels add ``omega(t) K1 q`` when the second layer is there)."""
        if self.speed_stiffness is None:
            return self.stiffness[None]
        return np.stack([self.stiffness, self.speed_stiffness])

    def bearing_forces(self, q, v, speed) -> np.ndarray:
        """Bearing film forces ``(n_bearings, 2)`` (N) at state ``(q, v)`` and speed (rad/s)."""
        out = np.empty((len(self.bearings), 2))
        for b, a in enumerate(self.bearings):
            if a.moment:
                out[b] = a.loads(q, v, speed)[:2]
            else:
                out[b] = a.bearing.force(*a.relative_state(q, v), speed)
        return out

    def bearing_loads(self, q, v, speed) -> np.ndarray:
        """Film forces and moments ``(Fx, Fy, Mx, My)`` per bearing, ``(n_bearings, 4)``
        (N, N m; moments zero for force-only films)."""
        out = np.zeros((len(self.bearings), 4))
        for b, a in enumerate(self.bearings):
            out[b] = a.loads(q, v, speed)
        return out

    @property
    def moment_coupled(self) -> bool:
        """Does any bearing couple the film moment?"""
        return any(a.moment for a in self.bearings)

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
        k_w = self.stiffness_at(omega)

        def residual(z):
            q = z * scale
            r = self.static_force - k_w @ q
            try:
                fb = self.bearing_loads(q, zero, omega)
            except ContactError:
                return np.full(n, 1e3)
            if not np.all(np.isfinite(fb)):
                return np.full(n, 1e3)
            for b, a in enumerate(self.bearings):
                a.scatter(r, *fb[b])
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
            J = self.stiffness_at(omega).copy()
            q = z * scale
            try:
                for a in self.bearings:
                    if a.moment:
                        kb, _ = a.coefficients(q, np.zeros_like(q), omega)
                    else:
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


def bow_rotating_loads(system) -> list[RotatingLoad]:
    """The forces of a system's residual bows as rotating loads (N, N m).

    The elastic force ``K_shaft Q_bow`` (:meth:`uqrotor.physics.system.RotorSystem.
    bow_force_shape`) turns with the shaft: per node the force pair ``(x, y)`` is
    ``|F| (cos, sin)(theta + arg F_x)`` and the moment pair ``(rot_x, rot_y)`` is
    ``|M| (cos, sin)(theta + arg M_roty + pi/2)`` (``rot_x = -dy/dz``). The shaft's
    stiffness-proportional damping on the bow's rotation, ``Re[i theta' beta K_shaft Q_bow
    exp(i theta)]`` (:meth:`~uqrotor.physics.system.RotorSystem.bow_damping_force_shape`,
    module :mod:`uqrotor.physics.rotor.bow`), is a load of the same kind growing with the
    speed (``magnitude_per_speed``), a quarter turn ahead. Empty for a system without
    ``bows``.
    """
    if not getattr(system, "bows", ()):
        return []
    f = system.bow_force_shape()
    fd = system.bow_damping_force_shape()
    scale = float(np.max(np.abs(f))) if f.size else 0.0
    out = []
    for n in range(int(system.rotor.n_nodes)):
        j = 4 * n
        fx, fy, mx, my = f[j], f[j + 1], f[j + 2], f[j + 3]
        if abs(fy + 1j * fx) > 1e-9 * scale or abs(mx - 1j * my) > 1e-9 * scale:
            raise InvalidInputError("the bow forcing is not a rotating load (anisotropic shaft "
                                    f"stiffness at node {n})")
        if abs(fx) > 1e-14 * scale:
            out.append(RotatingLoad(j, j + 1, float(abs(fx)), 0.0, float(np.angle(fx))))
            if fd[j] != 0:
                out.append(RotatingLoad(j, j + 1, 0.0, 0.0, float(np.angle(fd[j]) + np.pi / 2),
                                        magnitude_per_speed=float(abs(fd[j]))))
        if abs(my) > 1e-14 * scale:
            out.append(RotatingLoad(j + 2, j + 3, float(abs(my)), 0.0,
                                    float(np.angle(my) + np.pi / 2)))
            if fd[j + 3] != 0:
                out.append(RotatingLoad(j + 2, j + 3, 0.0, 0.0,
                                        float(np.angle(fd[j + 3]) + np.pi),
                                        magnitude_per_speed=float(abs(fd[j + 3]))))
    return out
