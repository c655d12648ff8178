"""Kinetostatic equilibrium of a rotor-bearing system (Newton on all DOFs).

Solves ``R(q) = K q - f_static - f_bearings(q, 0, Omega) = 0`` where ``K`` holds the shaft,
spring supports and pedestals, ``f_static`` gravity, static loads and support preloads and
``f_bearings`` the nonlinear film forces (journal minus housing minus bush offset) and, for
moment-coupled bearings, the film moments on the journal rotations (the film sees the shaft
slope minus the bush tilt; docs/design/rotor_model.md "Journal tilt"). The Jacobian is
``K + K_b(q)`` with the bearings' linearised stiffness ``K_b`` (4x4 film blocks for coupled
bearings).

Start: every journal bearing is replaced by an isotropic spring, the linear problem gives
each bearing's share of the load, the bearing's own equilibrium under that share places the
journal (at its film tilt, for coupled bearings, with a tilt spring anchored at the bush
axis); then damped Newton (step halving keeps every eccentricity ratio, the largest along
each bearing, < 0.999 and lets the residual decrease).
"""

from __future__ import annotations

import numpy as np

from uqrotor.errors import ContactError, EquilibriumError, InvalidInputError
from uqrotor.physics.system import RotorSystem
from uqrotor.solvers.results import EquilibriumResult
from uqrotor.validation import check_finite, check_int, check_positive

__all__ = ["solve_equilibrium"]

_MAX_ECC = 0.999


def _eccentricities(system: RotorSystem, q: np.ndarray) -> np.ndarray:
    """Largest eccentricity ratio along each bearing (mid-plane for force-only bearings)."""
    return system.edge_eccentricities(q) if system.bearings else np.zeros(0)


def _initial_guess(system: RotorSystem, k: np.ndarray, f: np.ndarray,
                   speed: float) -> np.ndarray:
    nb = len(system.bearings)
    if nb == 0:
        return np.linalg.solve(k, f)
    scale = np.linalg.norm(f) + 1.0
    c = np.array([b.bearing.radial_clearance for b in system.bearings])
    coupled = system.bearing_moment_coupled()
    k0 = [scale / (0.3 * ci) * np.eye(2) for ci in c]
    off = system.bearing_offsets()
    if any(coupled):
        # moment-coupled films: add a tilt spring (the translational one spread over the
        # length, k0 L^2 / 12) anchored at the bush axis, so the guess's shaft slope roughly
        # follows a tilted bush
        tilts = system.bearing_tilts()
        blocks, pre = [], np.zeros(system.n_dof)
        for i, b in enumerate(system.bearings):
            if not coupled[i]:
                blocks.append(k0[i])
                pre += system.scatter_bearing_forces(_one(nb, i, k0[i] @ off[i]))
                continue
            length = b.bearing.geometry.length
            kt = np.diag([k0[i][0, 0]] * 2 + [k0[i][0, 0] * length ** 2 / 12.0] * 2)
            blocks.append(kt)
            dofs, bmat = system.bearing_film_map(i)
            pre[dofs] += bmat.T @ (kt @ np.concatenate((off[i], tilts[i])))
        kt_all = k + system.scatter_bearing_matrices(blocks)
    else:
        kt_all = k + system.scatter_bearing_matrices(k0)
        # springs anchored at the bush centres: preload k0 a on journal, -k0 a on housing
        pre = system.scatter_bearing_forces(np.array([k0[i] @ off[i] for i in range(nb)]))
    q = np.linalg.solve(kt_all, f + pre)
    r, _ = system.bearing_relative_state(q)
    t, _ = system.bearing_relative_tilt(q)
    for i, (b, jx, jy, _, _) in enumerate(system.bearing_attachments()):
        load = k0[i] @ r[i]  # force the rest of the system applies to the journal
        tilt = np.zeros(2)
        if coupled[i]:
            # keep the guess's film tilt below 80 % of the contact tilt c / (L/2)
            limit = 0.8 * c[i] / (0.5 * b.geometry.length)
            mag = float(np.hypot(*t[i]))
            if mag > limit:
                j = 4 * system.bearings[i].node
                new = t[i] * (limit / mag)
                # film tilt (tx, ty) = (rot_y, -rot_x) - bush tilt: move the node's rotations
                q[j + 3] += new[0] - t[i, 0]
                q[j + 2] -= new[1] - t[i, 1]
                t[i] = new
            tilt = t[i]
        if np.hypot(*load) <= 1e-12 * scale:
            pos = np.zeros(2)  # unloaded bearing (vertical rotor): centred journal
        elif np.any(tilt != 0.0):
            try:
                eq = b.equilibrium(tuple(load), speed, tilt=(float(tilt[0]), float(tilt[1])))
            except (EquilibriumError, ContactError) as exc:
                raise EquilibriumError(
                    f"start: bearing {system.bearings[i].name!r} has no equilibrium under its "
                    f"load share ({load[0]:.4g}, {load[1]:.4g}) N at the film tilt "
                    f"({tilt[0]:.4g}, {tilt[1]:.4g}) rad and {speed:.6g} rad/s (the tilted "
                    f"journal would touch the bush at an end): {exc}", iterations=0,
                    residual=float("nan")) from None
            pos = np.array([eq.x, eq.y])
        else:
            eq = b.equilibrium(tuple(load), speed)
            pos = np.array([eq.x, eq.y])
        q[[jx, jy]] += pos - r[i]
    return q


def _one(nb: int, i: int, force) -> np.ndarray:
    """(nb, 2) force table with ``force`` at bearing ``i``."""
    out = np.zeros((nb, 2))
    out[i] = force
    return out


def solve_equilibrium(system: RotorSystem, speed: float, *, tol: float = 1e-10,
                      max_iterations: int = 100, initial: np.ndarray | None = None,
                      config_text: str = "") -> EquilibriumResult:
    """Static equilibrium of ``system`` at spin ``speed`` (rad/s).

    Parameters
    ----------
    system : RotorSystem
    speed : float
        Spin speed, rad/s (> 0 when the system has journal bearings: a film at rest carries
        no load).
    tol : float
        Convergence when ``||R|| <= tol_eff (||f_static|| + 1e-6 max|K| c_min)`` after at
        least one Newton step; ``tol_eff = max(tol, 10 * bearing.tolerance)`` for bearings
        that solve their film iteratively (attribute ``tolerance``, relative force accuracy).
    max_iterations : int
    initial : ndarray, optional
        Starting DOF vector (e.g. the equilibrium at a neighbouring speed).

    Returns
    -------
    EquilibriumResult

    Examples
    --------
    >>> from uqrotor.physics.rotor import (BearingSupport, Material, Rotor, ShaftElement,
    ...                                    ShortBearing)
    >>> from uqrotor.physics.system import RotorSystem
    >>> steel = Material(2.1e11, 7850.0, poisson_ratio=0.3)
    >>> brg = ShortBearing(0.05, 0.02, 50e-6, 0.02)
    >>> s = RotorSystem(Rotor([ShaftElement(0.1, 0.05, steel)] * 4),
    ...                 bearings=[BearingSupport("a", 0, brg), BearingSupport("b", 4, brg)])
    >>> eq = solve_equilibrium(s, 300.0)
    >>> eq.success, round(float(eq.bearing_force[0, 1]), 2)
    (True, 30.23)

    Raises
    ------
    EquilibriumError
        Newton did not converge (with ``iterations`` and ``residual``) or the journal
        would touch the bush.
    InvalidInputError
        Bad ``speed``, ``tol`` or ``max_iterations``.
    """
    speed = check_finite("speed", speed, "rad/s")
    check_positive("tol", tol)
    check_int("max_iterations", max_iterations, 1)
    nb = len(system.bearings)
    if nb and speed <= 0:
        raise InvalidInputError(
            f"speed must be > 0 rad/s for a system with journal bearings, got {speed}")
    k = system.stiffness_matrix() + speed * system.speed_stiffness_matrix()
    f = system.static_force()
    if initial is not None:
        q = np.array(initial, dtype=float)
        if q.shape != (system.n_dof,):
            raise InvalidInputError(f"initial must have shape ({system.n_dof},), got {q.shape}")
    else:
        q = _initial_guess(system, k, f, speed)
    c_min = min([b.bearing.radial_clearance for b in system.bearings], default=1e-3)
    fscale = np.linalg.norm(f) + np.max(np.abs(np.diag(k))) * c_min * 1e-6

    tol_eff = max([tol] + [10.0 * float(getattr(b.bearing, "tolerance", 0.0))
                           for b in system.bearings])

    def residual(qv):
        return k @ qv - f - system.bearing_force_vector(qv, None, speed)

    if np.any(_eccentricities(system, q) >= _MAX_ECC):
        raise EquilibriumError("starting point puts a journal in contact with its bush",
                               iterations=0, residual=float("nan"))
    res = residual(q)
    rnorm = np.linalg.norm(res) / fscale
    it = 0
    while it < max_iterations:
        if it > 0 and rnorm <= tol_eff:
            break
        kb, _ = system.bearing_matrices(q, speed)
        try:
            dq = -np.linalg.solve(k + kb, res)
        except np.linalg.LinAlgError as exc:
            raise EquilibriumError(f"singular Jacobian at iteration {it}: {exc}",
                                   iterations=it, residual=rnorm) from None
        alpha = 1.0
        for _ in range(30):
            qn = q + alpha * dq
            if np.all(_eccentricities(system, qn) < _MAX_ECC):
                rn = residual(qn)
                rn_norm = np.linalg.norm(rn) / fscale
                if np.isfinite(rn_norm) and (rn_norm < rnorm or rn_norm <= tol_eff):
                    break
            alpha *= 0.5
        else:
            raise EquilibriumError(
                f"line search failed at Newton iteration {it} (residual {rnorm:.3g})",
                iterations=it, residual=rnorm)
        q, res, rnorm = qn, rn, rn_norm
        it += 1
    else:
        raise EquilibriumError(
            f"Newton did not converge in {max_iterations} iterations "
            f"(residual {rnorm:.3g} > tol {tol_eff:g})", iterations=it, residual=rnorm)
    r, _ = system.bearing_relative_state(q)
    loads = system.bearing_loads(q, None, speed) if nb else np.zeros((0, 4))
    ks, cs = system.bearing_coefficients(q, speed) if nb else ([], [])
    coupled = system.bearing_moment_coupled()
    k2 = np.array([kb[:2, :2] for kb in ks]).reshape(nb, 2, 2)
    c2 = np.array([cb[:2, :2] for cb in cs]).reshape(nb, 2, 2)
    k4 = c4 = None
    if any(coupled):
        k4 = np.zeros((nb, 4, 4))
        c4 = np.zeros((nb, 4, 4))
        for i, (kb, cb) in enumerate(zip(ks, cs)):
            n = kb.shape[0]
            k4[i, :n, :n] = kb
            c4[i, :n, :n] = cb
    tilt, _ = system.bearing_relative_tilt(q)
    return EquilibriumResult(
        speed=speed, displacement=q, journal_position=r,
        eccentricity_ratio=np.hypot(r[:, 0], r[:, 1]) / np.array(
            [b.bearing.radial_clearance for b in system.bearings]) if nb else np.zeros(0),
        bearing_force=loads[:, :2].copy(),
        stiffness=k2, damping=c2,
        bearing_names=system.bearing_names(), n_nodes=system.rotor.n_nodes,
        iterations=it, residual=float(rnorm), status=0,
        message=f"converged in {it} Newton iterations", config_text=config_text,
        journal_tilt=tilt, bearing_moment=loads[:, 2:].copy(),
        edge_eccentricity_ratio=_eccentricities(system, q), moment_coupled=list(coupled),
        stiffness_tilt=k4, damping_tilt=c4)
