"""Rotor-bearing system: rotor + journal bearings + spring supports + pedestals + seals +
loads + residual bows.

DOF layout (docs/design/rotor_model.md): the rotor DOFs ``4 * node + (0: x, 1: y, 2: rot_x,
3: rot_y)`` first, then two DOFs (x, y) per pedestal in the order given. Equation of motion::

    M q'' + (C + Omega G) q' + K q = f_gravity + f_static + f_unbalance(t) + f_bow(t) + f_bearings

``K`` and ``C`` hold the shaft, the spring supports, the seals and the pedestal-to-ground
springs and dampers (``f_static`` the seals' static forces, ``f_bow = K_shaft q_bow(t) +
beta K_shaft q_bow'(t)`` the elastic and the shaft-damping force of a residual bow: the
shaft's stiffness-proportional damping acts on its deformation rate ``q' - q_bow'``,
:mod:`uqrotor.physics.rotor.bow`); the journal bearings
are *not* in them (nonlinear forces, see :meth:`RotorSystem.bearing_force_vector` and
:meth:`RotorSystem.bearing_matrices`). Moment-coupled bearings (``BearingSupport.moment``)
also see the journal's rotations as a film tilt and apply their film moment to them:
:data:`FILM_FROM_ROTOR` is the one mapping.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.physics.rotor.bow import Bow, bow_shape
from uqrotor.physics.rotor.rotor import DOF_PER_NODE, Rotor
from uqrotor.physics.rotor.supports import (
    RIGID_STIFFNESS_FACTOR,
    BearingSupport,
    Pedestal,
    Probe,
    Seal,
    SpringSupport,
    StaticLoad,
    Unbalance,
)
from uqrotor.validation import check_array_finite

__all__ = ["RotorSystem", "STANDARD_GRAVITY", "FILM_FROM_ROTOR", "film_tilt"]

#: m/s^2
STANDARD_GRAVITY = 9.80665

#: The one place the rotor's node DOFs ``(x, y, rot_x, rot_y)`` (rotor_model.md: rot_x =
#: -dy/dz, rot_y = +dx/dz) become a film's coordinates ``(x, y, tilt_x, tilt_y)``
#: (frames.md: tilt_x = dx/dz, tilt_y = dy/dz): ``q_film = FILM_FROM_ROTOR @ q_node``. The
#: generalised film forces ``Q = (Fx, Fy, My, -Mx)`` (conjugate to the film coordinates)
#: act on the node as ``FILM_FROM_ROTOR.T @ Q = (Fx, Fy, Mx, My)``, and a film block ``K4``
#: as ``FILM_FROM_ROTOR.T @ K4 @ FILM_FROM_ROTOR``.
FILM_FROM_ROTOR = np.array([[1.0, 0.0, 0.0, 0.0],
                            [0.0, 1.0, 0.0, 0.0],
                            [0.0, 0.0, 0.0, 1.0],
                            [0.0, 0.0, -1.0, 0.0]])


def film_tilt(rot_x: float, rot_y: float) -> tuple[float, float]:
    """Film tilt ``(tilt_x, tilt_y) = (dx/dz, dy/dz)`` [rad] of a shaft node with rotations
    ``(rot_x, rot_y)`` [rad] (:data:`FILM_FROM_ROTOR`)."""
    tx, ty = FILM_FROM_ROTOR[2:, 2:] @ np.array([rot_x, rot_y], dtype=float)
    return float(tx), float(ty)


def _bearing_length(bearing) -> float:
    """Film length L [m] of a bearing object (geometry.length or length)."""
    g = getattr(bearing, "geometry", None)
    return float(g.length if g is not None else bearing.length)


@dataclass(frozen=True)
class RotorSystem:
    """A rotor on its supports, with loads and probes.

    Parameters
    ----------
    rotor : Rotor
    bearings : sequence of BearingSupport
    supports : sequence of SpringSupport
    pedestals : sequence of Pedestal
    unbalances : sequence of Unbalance
    static_loads : sequence of StaticLoad
    probes : sequence of Probe
    gravity : (float, float)
        Gravitational acceleration (g_x, g_y), m/s^2, global frame: ``(0, -9.80665)`` for a
        horizontal rotor, ``(0, 0)`` for a vertical one.
    name : str
    seals : sequence of Seal
        Linear seal elements (stiffness and damping to ground, static force).
    bows : sequence of Bow
        Residual bows (their shapes vanish at the outermost supports).

    Examples
    --------
    >>> from uqrotor.physics.rotor.material import Material
    >>> from uqrotor.physics.rotor.elements import ShaftElement
    >>> steel = Material(2.1e11, 7850.0, poisson_ratio=0.3)
    >>> rotor = Rotor([ShaftElement(0.25, 0.05, steel)] * 4)
    >>> s = RotorSystem(rotor, supports=[SpringSupport("a", 0, 1e7), SpringSupport("b", 4, 1e7)])
    >>> s.n_dof, s.mass_matrix().shape
    (20, (20, 20))
    """

    rotor: Rotor
    bearings: Sequence[BearingSupport] = field(default_factory=tuple)
    supports: Sequence[SpringSupport] = field(default_factory=tuple)
    pedestals: Sequence[Pedestal] = field(default_factory=tuple)
    unbalances: Sequence[Unbalance] = field(default_factory=tuple)
    static_loads: Sequence[StaticLoad] = field(default_factory=tuple)
    probes: Sequence[Probe] = field(default_factory=tuple)
    gravity: tuple[float, float] = (0.0, -STANDARD_GRAVITY)
    name: str = "rotor system"
    seals: Sequence[Seal] = field(default_factory=tuple)
    bows: Sequence[Bow] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        for attr in ("bearings", "supports", "pedestals", "unbalances", "static_loads",
                     "probes", "seals", "bows"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        g = check_array_finite("gravity", self.gravity, (2,))
        object.__setattr__(self, "gravity", (float(g[0]), float(g[1])))
        n = self.rotor.n_nodes
        for item in (*self.bearings, *self.supports, *self.unbalances, *self.static_loads,
                     *self.probes, *self.seals):
            if item.node >= n:
                raise InvalidInputError(
                    f"node must be in [0, {n - 1}] (rotor nodes), got {item.node}")
        names = [p.name for p in self.pedestals]
        if len(set(names)) != len(names):
            raise InvalidInputError(f"pedestal names must be unique, got {names}")
        bnames = [b.name for b in self.bearings]
        if len(set(bnames)) != len(bnames):
            raise InvalidInputError(f"bearing names must be unique, got {bnames}")
        used = [b.pedestal for b in self.bearings if b.pedestal is not None]
        for p in used:
            if p not in names:
                raise InvalidInputError(f"pedestal must be one of {names}, got {p!r}")
        if len(set(used)) != len(used):
            raise InvalidInputError(f"each pedestal must carry one bearing, got {used}")

    # ------------------------------------------------------------------ DOFs
    @property
    def n_dof(self) -> int:
        """Total DOFs: rotor (4 per node) + 2 per pedestal."""
        return self.rotor.n_dof + 2 * len(self.pedestals)

    def pedestal_dofs(self, name: str) -> tuple[int, int]:
        """Global (x, y) DOF indices of pedestal ``name``."""
        for i, p in enumerate(self.pedestals):
            if p.name == name:
                j = self.rotor.n_dof + 2 * i
                return j, j + 1
        raise InvalidInputError(
            f"pedestal must be one of {[p.name for p in self.pedestals]}, got {name!r}")

    def bearing_attachments(self) -> list[tuple[object, int, int, int, int]]:
        """``(bearing, dof_x, dof_y, housing_dof_x or -1, housing_dof_y or -1)`` per bearing.

        The film force (Fx, Fy) from ``bearing.force(rx, ry, vrx, vry, speed)`` acts on the
        journal DOFs with ``+`` and on the housing DOFs with ``-``, where
        ``r = q[dof] - q[housing_dof] - offset`` (housing term 0 when -1; offsets from
        :meth:`bearing_offsets`).
        """
        out = []
        for b in self.bearings:
            hx, hy = self.pedestal_dofs(b.pedestal) if b.pedestal is not None else (-1, -1)
            j = DOF_PER_NODE * b.node
            out.append((b.bearing, j, j + 1, hx, hy))
        return out

    def bearing_offsets(self) -> np.ndarray:
        """Bush-centre offsets (a_x, a_y) per bearing, shape (n_bearings, 2), m."""
        return np.array([b.offset for b in self.bearings], dtype=float).reshape(-1, 2)

    def bearing_names(self) -> list[str]:
        """Bearing names in order."""
        return [b.name for b in self.bearings]

    # ------------------------------------------------------------- matrices
    def _pad(self, a: np.ndarray) -> np.ndarray:
        out = np.zeros((self.n_dof, self.n_dof), dtype=a.dtype)
        out[: a.shape[0], : a.shape[1]] = a
        return out

    def rigid_support_stiffness(self) -> float:
        """Penalty stiffness of ``rigid`` supports, N/m."""
        return RIGID_STIFFNESS_FACTOR * float(np.max(np.diag(self.rotor.stiffness_matrix())))

    def mass_matrix(self) -> np.ndarray:
        """Global mass matrix, rotor + pedestal masses (kg, kg m^2)."""
        m = self._pad(self.rotor.mass_matrix())
        for p in self.pedestals:
            jx, jy = self.pedestal_dofs(p.name)
            m[jx, jx] += p.mass[0]
            m[jy, jy] += p.mass[1]
        return m

    def stiffness_matrix(self) -> np.ndarray:
        """Shaft + spring supports + pedestal-to-ground stiffness (no journal bearings), N/m."""
        k = self._pad(self.rotor.stiffness_matrix())
        for s in self.supports:
            j = DOF_PER_NODE * s.node
            ks = self.rigid_support_stiffness() * np.eye(2) if s.rigid else s.stiffness
            k[j:j + 2, j:j + 2] += ks
        for p in self.pedestals:
            jx, _ = self.pedestal_dofs(p.name)
            k[jx:jx + 2, jx:jx + 2] += p.stiffness
        for sl in self.seals:
            j = DOF_PER_NODE * sl.node
            k[j:j + 2, j:j + 2] += sl.stiffness
        return k

    def damping_matrix(self) -> np.ndarray:
        """Rayleigh shaft damping + support and pedestal dampers (no bearings), N s/m."""
        c = self._pad(self.rotor.damping_matrix())
        for s in self.supports:
            j = DOF_PER_NODE * s.node
            c[j:j + 2, j:j + 2] += s.damping
        for p in self.pedestals:
            jx, _ = self.pedestal_dofs(p.name)
            c[jx:jx + 2, jx:jx + 2] += p.damping
        for sl in self.seals:
            j = DOF_PER_NODE * sl.node
            c[j:j + 2, j:j + 2] += sl.damping
        return c

    def gyroscopic_matrix(self) -> np.ndarray:
        """Gyroscopic matrix G (skew), to be multiplied by the spin speed (rad/s)."""
        return self._pad(self.rotor.gyroscopic_matrix())

    def speed_stiffness_matrix(self) -> np.ndarray:
        """Stiffness growing with the spin speed (seals' ``cross_coupled_stiffness_per_speed``),
        N/m per rad/s: the stiffness at speed ``Omega`` is ``stiffness_matrix() + Omega
        speed_stiffness_matrix()``."""
        k = np.zeros((self.n_dof, self.n_dof))
        for sl in self.seals:
            j = DOF_PER_NODE * sl.node
            k[j:j + 2, j:j + 2] += sl.speed_stiffness
        return k

    @property
    def has_speed_stiffness(self) -> bool:
        """Whether any stiffness depends on the spin speed (a seal with
        ``cross_coupled_stiffness_per_speed``)."""
        return any(sl.cross_coupled_stiffness_per_speed != 0.0 for sl in self.seals)

    # ---------------------------------------------------------------- loads
    def translation_vector(self, direction: str) -> np.ndarray:
        """Unit rigid translation along ``direction`` ("x" or "y") of every node and pedestal."""
        k = {"x": 0, "y": 1}[direction]
        v = np.zeros(self.n_dof)
        v[k: self.rotor.n_dof: DOF_PER_NODE] = 1.0
        v[self.rotor.n_dof + k:: 2] = 1.0
        return v

    def gravity_force(self) -> np.ndarray:
        """Consistent nodal weight vector ``M (g_x t_x + g_y t_y)``, N (and N m)."""
        a = self.gravity[0] * self.translation_vector("x") + self.gravity[1] \
            * self.translation_vector("y")
        return self.mass_matrix() @ a

    def static_force(self) -> np.ndarray:
        """Gravity + static loads + seal forces + the preload of offset spring supports
        ``K_s a``, N."""
        f = self.gravity_force()
        for sl in self.seals:
            j = DOF_PER_NODE * sl.node
            f[j] += sl.force[0]
            f[j + 1] += sl.force[1]
        for ld in self.static_loads:
            j = DOF_PER_NODE * ld.node
            f[j] += ld.force[0]
            f[j + 1] += ld.force[1]
        for s in self.supports:
            if s.offset != (0.0, 0.0):
                j = DOF_PER_NODE * s.node
                ks = self.rigid_support_stiffness() * np.eye(2) if s.rigid else s.stiffness
                f[j:j + 2] += ks @ np.asarray(s.offset)
        return f

    def unbalance_force_shape(self) -> np.ndarray:
        """Complex unbalance shape ``f0`` (kg m) of all unbalances.

        The unbalance force at shaft angle ``theta(t)`` (rad, from +x in the rotation sense),
        speed ``theta'`` and angular acceleration ``theta''`` is
        ``f(t) = Re[f0 exp(i theta) (theta'^2 - i theta'')]``; per unbalance ``m e`` at phase
        ``phi``: ``f0_x = m e exp(i phi)``, ``f0_y = -i m e exp(i phi)``, i.e.
        ``Fx = m e (theta'^2 cos(theta + phi) + theta'' sin(theta + phi))``,
        ``Fy = m e (theta'^2 sin(theta + phi) - theta'' cos(theta + phi))`` (paper 002 eq. 9).
        """
        f = np.zeros(self.n_dof, dtype=complex)
        for u in self.unbalances:
            j = DOF_PER_NODE * u.node
            a = u.mass_radius * np.exp(1j * u.phase)
            f[j] += a
            f[j + 1] += -1j * a
        return f

    def support_positions(self) -> tuple[float, float]:
        """Axial positions of the outermost supports (journal bearings and spring supports),
        m: where a residual bow's shape vanishes."""
        z = self.rotor.node_positions
        nodes = [b.node for b in self.bearings] + [s.node for s in self.supports]
        if len(set(nodes)) < 2:
            raise InvalidInputError(f"a residual bow needs two supports at different nodes to "
                                    f"vanish at, got support nodes {nodes}")
        return float(z[min(nodes)]), float(z[max(nodes)])

    def bow_shape_vector(self, shape: str = "arc", position: float | None = None
                         ) -> np.ndarray:
        """Complex DOF shape of a unit bow ``b = 1`` (module :mod:`uqrotor.physics.rotor.bow`
        convention: x ``s``, y ``-i s``, rot_x ``i s'``, rot_y ``s'``), pedestal DOFs 0."""
        s, ds = bow_shape(shape, self.rotor.node_positions, self.support_positions(),
                          position)
        q = np.zeros(self.n_dof, dtype=complex)
        q[0: self.rotor.n_dof: DOF_PER_NODE] = s
        q[1: self.rotor.n_dof: DOF_PER_NODE] = -1j * s
        q[2: self.rotor.n_dof: DOF_PER_NODE] = 1j * ds
        q[3: self.rotor.n_dof: DOF_PER_NODE] = ds
        return q

    def bow_displacement_shape(self) -> np.ndarray:
        """Complex unstressed-shape vector ``Q_bow`` of all bows (m): the bowed shaft's
        position at shaft angle ``theta`` is ``Re[Q_bow exp(i theta)]``."""
        q = np.zeros(self.n_dof, dtype=complex)
        for b in self.bows:
            q += b.complex_amplitude * self.bow_shape_vector(b.shape, b.position)
        return q

    def bow_force_shape(self, speed: float | None = None) -> np.ndarray:
        """Complex bow forcing (N): the load ``Re[f exp(i theta)]`` that a residual bow puts
        on the rotor, turning with it.

        ``speed=None``: the elastic part ``K_shaft Q_bow`` alone (speed-independent). At a
        spin speed ``speed`` (rad/s): the whole synchronous forcing ``(K_shaft + i speed beta
        K_shaft) Q_bow``, the elastic force plus the shaft's stiffness-proportional damping
        on the bow's rotation (:meth:`bow_damping_force_shape`; module
        :mod:`uqrotor.physics.rotor.bow`)."""
        if not self.bows:
            return np.zeros(self.n_dof, dtype=complex)
        f = self._pad(self.rotor.stiffness_matrix()).astype(complex) @ \
            self.bow_displacement_shape()
        if speed is None:
            return f
        return f * (1.0 + 1j * float(speed) * self.rotor.rayleigh_beta)

    def bow_damping_force_shape(self) -> np.ndarray:
        """Complex ``beta K_shaft Q_bow`` (N s): the shaft's stiffness-proportional damping
        acts on the deformation rate ``q' - q_bow'`` and ``q_bow' = Re[i theta' Q_bow
        exp(i theta)]``, so the bow adds the load ``Re[i theta' beta K_shaft Q_bow
        exp(i theta)]`` (zero without bows or without ``rayleigh_beta``)."""
        return self.rotor.rayleigh_beta * self.bow_force_shape()

    # ------------------------------------------------------------- bearings
    def bearing_moment_coupled(self) -> list[bool]:
        """Per bearing: is the film moment coupled (``BearingSupport.moment``)?"""
        return [b.moment for b in self.bearings]

    def bearing_tilts(self) -> np.ndarray:
        """Bush-axis tilts (dx/dz, dy/dz) per bearing, shape (n_bearings, 2), rad."""
        return np.array([b.tilt for b in self.bearings], dtype=float).reshape(-1, 2)

    def bearing_film_map(self, i: int) -> tuple[list[int], np.ndarray]:
        """Global DOFs of bearing ``i`` and the matrix ``B`` mapping them onto the film.

        Moment-coupled bearing: ``B`` (4 x n) gives the film coordinates ``(x, y, tilt_x,
        tilt_y)`` of the journal relative to the housing, :data:`FILM_FROM_ROTOR` on the
        journal's ``(x, y, rot_x, rot_y)`` and ``-1`` on the housing's (x, y); the bush
        offset and tilt are subtracted by the caller. Force-only: ``B`` (2 x n) on (x, y).
        The generalised film forces ``Q`` (``(Fx, Fy, My, -Mx)`` or ``(Fx, Fy)``) act on
        the DOFs as ``B^T Q`` and a film block ``K`` as ``B^T K B``.
        """
        b = self.bearings[i]
        j = DOF_PER_NODE * b.node
        dofs = [j, j + 1, j + 2, j + 3] if b.moment else [j, j + 1]
        rows = 4 if b.moment else 2
        mat = FILM_FROM_ROTOR.copy() if b.moment else np.eye(2)
        if b.pedestal is not None:
            hx, hy = self.pedestal_dofs(b.pedestal)
            dofs += [hx, hy]
            house = np.zeros((rows, 2))
            house[0, 0] = house[1, 1] = -1.0
            mat = np.hstack((mat, house))
        return dofs, mat

    def bearing_relative_tilt(self, q: np.ndarray,
                              qd: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Film tilts (journal slope minus bush tilt) and their rates per bearing, each
        (n_bearings, 2), rad and rad/s; zeros for force-only bearings (the film ignores the
        shaft slope)."""
        nb = len(self.bearings)
        t = np.zeros((nb, 2))
        w = np.zeros((nb, 2))
        for i, b in enumerate(self.bearings):
            if not b.moment:
                continue
            j = DOF_PER_NODE * b.node
            t[i] = FILM_FROM_ROTOR[2:, 2:] @ q[j + 2:j + 4] - np.asarray(b.tilt)
            if qd is not None:
                w[i] = FILM_FROM_ROTOR[2:, 2:] @ qd[j + 2:j + 4]
        return t, w

    def bearing_relative_state(self, q: np.ndarray,
                               qd: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Journal positions and velocities relative to the bush, each (n_bearings, 2), m, m/s."""
        nb = len(self.bearings)
        r = np.zeros((nb, 2))
        v = np.zeros((nb, 2))
        off = self.bearing_offsets()
        for i, (_, jx, jy, hx, hy) in enumerate(self.bearing_attachments()):
            r[i] = q[[jx, jy]] - off[i]
            if qd is not None:
                v[i] = qd[[jx, jy]]
            if hx >= 0:
                r[i] -= q[[hx, hy]]
                if qd is not None:
                    v[i] -= qd[[hx, hy]]
        return r, v

    def bearing_loads(self, q: np.ndarray, qd: np.ndarray | None,
                      speed: float) -> np.ndarray:
        """Film forces and moments on the journals ``(Fx, Fy, Mx, My)``, (n_bearings, 4),
        N and N m (moments about the bearing mid-plane centre, about +x and +y; zero for
        force-only bearings)."""
        r, v = self.bearing_relative_state(q, qd)
        t, tr = self.bearing_relative_tilt(q, qd)
        out = np.zeros((len(self.bearings), 4))
        for i, b in enumerate(self.bearings):
            if b.moment:
                out[i] = b.bearing.force_moment(r[i, 0], r[i, 1], v[i, 0], v[i, 1], speed,
                                                tilt=(t[i, 0], t[i, 1]),
                                                tilt_rate=(tr[i, 0], tr[i, 1]))
            else:
                out[i, :2] = b.bearing.force(r[i, 0], r[i, 1], v[i, 0], v[i, 1], speed)
        return out

    def bearing_forces(self, q: np.ndarray, qd: np.ndarray | None,
                       speed: float) -> np.ndarray:
        """Film forces on the journals, (n_bearings, 2), N (:meth:`bearing_loads` without
        the moments)."""
        return self.bearing_loads(q, qd, speed)[:, :2].copy()

    def scatter_bearing_forces(self, forces: np.ndarray) -> np.ndarray:
        """Global force vector from per-bearing film forces (+ on journal, - on housing).

        ``forces``: (n_bearings, 2) ``(Fx, Fy)`` or (n_bearings, 4) ``(Fx, Fy, Mx, My)``; the
        moments act on the rotation DOFs ``(rot_x, rot_y)`` of moment-coupled journals.
        """
        forces = np.asarray(forces, dtype=float)
        f = np.zeros(self.n_dof)
        for i, (_, jx, jy, hx, hy) in enumerate(self.bearing_attachments()):
            f[jx] += forces[i, 0]
            f[jy] += forces[i, 1]
            if hx >= 0:
                f[hx] -= forces[i, 0]
                f[hy] -= forces[i, 1]
            if forces.shape[1] == 4 and self.bearings[i].moment:
                j = DOF_PER_NODE * self.bearings[i].node
                f[j + 2] += forces[i, 2]
                f[j + 3] += forces[i, 3]
        return f

    def bearing_force_vector(self, q: np.ndarray, qd: np.ndarray | None,
                             speed: float) -> np.ndarray:
        """Global vector of the film forces (and moments) at state (q, qd), speed in rad/s,
        N (N m)."""
        return self.scatter_bearing_forces(self.bearing_loads(q, qd, speed))

    def scatter_bearing_matrices(self, coefficients: Sequence[np.ndarray]) -> np.ndarray:
        """Global matrix from per-bearing film blocks (journal-housing coupling).

        One block per bearing: 2x2 over (x, y) for a force-only bearing; 4x4 over the film
        coordinates (x, y, tilt_x, tilt_y) (generalised forces ``(Fx, Fy, My, -Mx)``) for a
        moment-coupled one, mapped as ``B^T K B`` (:meth:`bearing_film_map`); a 2x2 block
        for a moment-coupled bearing couples its forces only.
        """
        out = np.zeros((self.n_dof, self.n_dof))
        for i, (kb, (_, jx, jy, hx, hy)) in enumerate(zip(coefficients,
                                                          self.bearing_attachments())):
            kb = np.asarray(kb, dtype=float)
            if kb.shape == (4, 4):
                if not self.bearings[i].moment:
                    raise InvalidInputError(
                        f"coefficients[{i}] must be 2x2 for the force-only bearing "
                        f"{self.bearings[i].name!r}, got 4x4")
                dofs, bmat = self.bearing_film_map(i)
                out[np.ix_(dofs, dofs)] += bmat.T @ kb @ bmat
                continue
            j = [jx, jy]
            out[np.ix_(j, j)] += kb
            if hx >= 0:
                h = [hx, hy]
                out[np.ix_(h, h)] += kb
                out[np.ix_(j, h)] -= kb
                out[np.ix_(h, j)] -= kb
        return out

    def bearing_coefficients(self, q: np.ndarray,
                             speed: float) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Per-bearing (K, C) at the journal states of ``q``: 2x2 for force-only bearings,
        4x4 over (x, y, tilt_x, tilt_y) for moment-coupled ones."""
        r, _ = self.bearing_relative_state(q)
        t, _ = self.bearing_relative_tilt(q)
        ks, cs = [], []
        for i, b in enumerate(self.bearings):
            if b.moment:
                k, c = b.bearing.coefficients_tilt_at(r[i, 0], r[i, 1], speed,
                                                      tilt=(t[i, 0], t[i, 1]))
            else:
                k, c = b.bearing.coefficients_at(r[i, 0], r[i, 1], speed)
            ks.append(np.asarray(k, dtype=float))
            cs.append(np.asarray(c, dtype=float))
        return ks, cs

    def bearing_matrices(self, q: np.ndarray, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """Global linearised bearing stiffness and damping at ``q`` (n_dof x n_dof)."""
        ks, cs = self.bearing_coefficients(q, speed)
        return self.scatter_bearing_matrices(ks), self.scatter_bearing_matrices(cs)

    def edge_eccentricities(self, q: np.ndarray) -> np.ndarray:
        """Largest eccentricity ratio along each bearing (at an end for a tilted film; the
        mid-plane value for force-only bearings), (n_bearings,)."""
        r, _ = self.bearing_relative_state(q)
        t, _ = self.bearing_relative_tilt(q)
        out = np.zeros(len(self.bearings))
        for i, b in enumerate(self.bearings):
            c = b.bearing.radial_clearance
            if b.moment:
                half = 0.5 * _bearing_length(b.bearing)
                out[i] = max(np.hypot(*(r[i] + half * t[i])),
                             np.hypot(*(r[i] - half * t[i]))) / c
            else:
                out[i] = np.hypot(*r[i]) / c
        return out

    # --------------------------------------------------------------- probes
    def probe_vector(self, probe: Probe) -> np.ndarray:
        """Real vector ``p`` with ``reading = p @ q`` for ``probe`` (m per m)."""
        p = np.zeros(self.n_dof)
        j = DOF_PER_NODE * probe.node
        c, s = np.cos(probe.angle), np.sin(probe.angle)
        p[j] = c
        p[j + 1] = s
        if probe.relative_to_housing:
            for _, jx, _, hx, hy in self.bearing_attachments():
                if jx == j and hx >= 0:
                    p[hx] -= c
                    p[hy] -= s
        return p
