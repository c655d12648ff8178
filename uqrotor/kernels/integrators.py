"""Fixed-step time integrators: the classical RK4 table, a generic step, and numba loops.

Kernels here import only numpy and numba, take arrays and scalars in SI units and never raise;
the Python layer (:mod:`uqrotor.solvers.transient`) validates and packs the inputs.

Equation of motion integrated (``n`` DOFs, state ``(q, v)``)::

    M q'' + (C + omega(t) G) q' + K q = f_static + f_unbalance(t) + f_rotating(t)
                                        + sum_b f_bearing_b(q, q', omega(t))

with ``Minv = M^-1`` passed in. Unbalance forces follow de Castro et al. (2008), eq. 9 (with
the angular-acceleration term); rotating forces have magnitude ``(P0 + me omega^2) * factor``
where ``factor`` is a piecewise-constant k-1 sequence (one entry per update interval, measured
from the start of the simulation, held constant within an integrator step). Bearing forces are
the closed-form short-bearing forces of :mod:`uqrotor.kernels.short_bearing` or, for a bearing
with ``brg_table[b] >= 0``, the finite-length film of a force table
(:mod:`uqrotor.kernels.film_table`, tables ``tab_i[k], tab_p[k]`` over the flat ``tab_f``),
evaluated at every RK stage with the journal state relative to the bush (ground or a
pedestal's DOFs). A stage beyond a table's range (``eps >= eps_max``, which the Python layer
keeps at or above the contact ratio) ends the run as contact: the tables never extrapolate.

Status codes returned by the loops (the campaign convention of docs/design/schema.md):
``0`` finished, ``1`` Newton not converged (implicit HHT only), ``2`` contact (eccentricity
ratio >= ``contact_ratio`` in some bearing), ``4`` non-finite state (step too large, or the
journal left the clearance within a step).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from uqrotor.kernels.film_table import (
    STATUS_OUT_OF_RANGE,
    table_force,
    table_force_jacobian,
)
from uqrotor.kernels.short_bearing import short_bearing_force

__all__ = [
    "RK4_A",
    "RK4_B",
    "RK4_C",
    "rk4_step",
    "speed_profile_at",
    "speed_profile_branch",
    "rk4_short_bearing_run",
    "hht_short_bearing_run",
]

#: Butcher table of the classical 4th-order Runge-Kutta method.
RK4_A = np.array([[0.0, 0.0, 0.0, 0.0],
                  [0.5, 0.0, 0.0, 0.0],
                  [0.0, 0.5, 0.0, 0.0],
                  [0.0, 0.0, 1.0, 0.0]])
RK4_B = np.array([1.0, 2.0, 2.0, 1.0]) / 6.0
RK4_C = np.array([0.0, 0.5, 0.5, 1.0])

STATUS_FINISHED = 0
STATUS_CONTACT = 2
STATUS_NONFINITE = 4
#: a journal state left a film table's velocity range (a JFO table's squeeze ratio, or a
#: negative spin): the run stops at the last accepted state rather than extrapolate
STATUS_TABLE_RANGE = 5


def rk4_step(fun, t, y, dt):
    """One classical RK4 step of ``y' = fun(t, y)`` (any callable; Python level).

    Parameters
    ----------
    fun : callable
        ``fun(t, y) -> dy/dt`` (ndarray of the shape of ``y``).
    t : float
        Current time, s.
    y : ndarray
        Current state.
    dt : float
        Step, s.

    Returns
    -------
    ndarray
        State at ``t + dt``.
    """
    k1 = fun(t, y)
    k2 = fun(t + 0.5 * dt, y + 0.5 * dt * k1)
    k3 = fun(t + 0.5 * dt, y + 0.5 * dt * k2)
    k4 = fun(t + dt, y + dt * k3)
    return y + dt * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0


@njit(cache=True)
def speed_profile_at(t, profile):
    """Speed (rad/s), angular acceleration (rad/s^2) and shaft angle (rad) at time ``t``.

    ``profile = [initial_speed, acceleration, ramp_end, initial_angle]``: linear ramp until
    ``ramp_end`` (s), then constant speed (see :class:`uqrotor.physics.loads.SpeedProfile`).
    """
    return speed_profile_branch(t, t, profile)


@njit(cache=True)
def speed_profile_branch(t, t_branch, profile):
    """As :func:`speed_profile_at`, with the ramp/hold branch chosen at ``t_branch``.

    The integrators pass the step midpoint as ``t_branch``: all stages of a step then see the
    same (smooth) piece of the profile, so a kink at a step boundary costs no accuracy
    (evaluating the angular-acceleration jump at a stage on the boundary would make the
    global error first order).
    """
    w0 = profile[0]
    a = profile[1]
    te = profile[2]
    phi0 = profile[3]
    if t_branch < te:
        return w0 + a * t, a, phi0 + w0 * t + 0.5 * a * t * t
    w1 = w0 + a * te
    return w1, 0.0, phi0 + w0 * te + 0.5 * a * te * te + w1 * (t - te)


@njit(cache=True)
def _store(row, t, q, v, fb, rot_factor, k_fac, t_out, q_out, v_out, fb_out, fac_out):
    """Write one output row: time, state, bearing forces and the applied k-1 factors."""
    t_out[row] = t
    q_out[row] = q
    v_out[row] = v
    fb_out[row] = fb
    for r in range(fac_out.shape[1]):
        fac_out[row, r] = rot_factor[r, k_fac[r]]


@njit(cache=True)
def _relative_state(q, v, brg_dof, brg_centre, b):
    """Journal position and velocity of bearing ``b`` relative to its bush (housing DOFs
    ``brg_dof[b, 2:]`` when >= 0, ground otherwise; bush centre ``brg_centre[b]``)."""
    rx = q[brg_dof[b, 0]] - brg_centre[b, 0]
    ry = q[brg_dof[b, 1]] - brg_centre[b, 1]
    vx = v[brg_dof[b, 0]]
    vy = v[brg_dof[b, 1]]
    if brg_dof[b, 2] >= 0:
        rx -= q[brg_dof[b, 2]]
        ry -= q[brg_dof[b, 3]]
        vx -= v[brg_dof[b, 2]]
        vy -= v[brg_dof[b, 3]]
    return rx, ry, vx, vy


@njit(cache=True)
def _net_force(t, t_branch, q, v, k_fac, f, out_fb, K, C, G, f_static,
               unb_dof, unb_moment, unb_phase,
               rot_dof, rot_magnitude, rot_per_speed, rot_moment, rot_phase, rot_factor,
               brg_dof, brg_param, brg_centre, brg_table, tab_i, tab_p, tab_f, profile):
    """``f = f_static + f_unbalance + f_rotating + f_bearing - (K_0 + omega K_1) q - (C +
    omega G) v`` (``K`` is ``(1, n, n)``, or ``(2, n, n)`` with the stiffness per rad/s);
    returns 0, :data:`STATUS_CONTACT` when a table bearing is beyond its table's eccentricity
    range, :data:`STATUS_TABLE_RANGE` beyond its velocity range (the larger code wins)."""
    n = q.size
    w, alpha, phi = speed_profile_branch(t, t_branch, profile)
    for i in range(n):
        f[i] = f_static[i]
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += K[0, i, j] * q[j] + (C[i, j] + w * G[i, j]) * v[j]
        f[i] -= s
    if K.shape[0] > 1:  # stiffness growing with the speed (a seal's swirl)
        for i in range(n):
            s = 0.0
            for j in range(n):
                s += K[1, i, j] * q[j]
            f[i] -= w * s
    for u in range(unb_moment.size):
        psi = phi + unb_phase[u]
        c = math.cos(psi)
        sn = math.sin(psi)
        f[unb_dof[u, 0]] += unb_moment[u] * (w * w * c + alpha * sn)
        f[unb_dof[u, 1]] += unb_moment[u] * (w * w * sn - alpha * c)
    n_fac = rot_factor.shape[1]
    for r in range(rot_magnitude.size):
        k = k_fac[r]
        if k > n_fac - 1:
            k = n_fac - 1
        p = (rot_magnitude[r] + (rot_per_speed[r] + rot_moment[r] * w) * w) * \
            rot_factor[r, k]
        psi = phi + rot_phase[r]
        f[rot_dof[r, 0]] += p * math.cos(psi)
        f[rot_dof[r, 1]] += p * math.sin(psi)
    status = STATUS_FINISHED
    for b in range(brg_dof.shape[0]):
        ix = brg_dof[b, 0]
        iy = brg_dof[b, 1]
        hx = brg_dof[b, 2]
        hy = brg_dof[b, 3]
        rx, ry, vx, vy = _relative_state(q, v, brg_dof, brg_centre, b)
        k = brg_table[b]
        if k < 0:
            fx, fy = short_bearing_force(rx, ry, vx, vy, w, brg_param[b, 0], brg_param[b, 1],
                                         brg_param[b, 2], brg_param[b, 3])
        else:
            fx, fy, st = table_force(tab_i[k], tab_p[k], tab_f, rx, ry, vx, vy, w,
                                     brg_param[b, 3], brg_param[b, 0], brg_param[b, 1],
                                     brg_param[b, 2])
            if st == STATUS_OUT_OF_RANGE:
                status = max(status, STATUS_CONTACT)
            elif st != 0:
                status = STATUS_TABLE_RANGE
        out_fb[b, 0] = fx
        out_fb[b, 1] = fy
        f[ix] += fx
        f[iy] += fy
        if hx >= 0:
            f[hx] -= fx
            f[hy] -= fy
    return status


@njit(cache=True)
def _acceleration(t, t_branch, q, v, k_fac, out_a, out_fb, minv, K, C, G, f_static,
                  unb_dof, unb_moment, unb_phase,
                  rot_dof, rot_magnitude, rot_per_speed, rot_moment, rot_phase, rot_factor,
                  brg_dof, brg_param, brg_centre, brg_table, tab_i, tab_p, tab_f, profile):
    n = q.size
    f = np.empty(n)
    status = _net_force(t, t_branch, q, v, k_fac, f, out_fb, K, C, G, f_static, unb_dof,
                        unb_moment, unb_phase, rot_dof, rot_magnitude, rot_per_speed, rot_moment,
                        rot_phase,
                        rot_factor, brg_dof, brg_param, brg_centre, brg_table, tab_i, tab_p,
                        tab_f, profile)
    for i in range(n):
        s = 0.0
        for j in range(n):
            s += minv[i, j] * f[j]
        out_a[i] = s
    return status


@njit(cache=True)
def _set_factors(i_step, dt, rot_interval, n_fac, k_fac):
    for r in range(rot_interval.size):
        k = int(math.floor(i_step * dt / rot_interval[r] + 1e-9))
        k_fac[r] = k if k < n_fac else n_fac - 1


@njit(cache=True)
def _in_contact(q, brg_dof, brg_param, brg_centre, contact_ratio):
    """True if any journal (relative to its housing) reaches ``contact_ratio`` of the clearance."""
    for b in range(brg_dof.shape[0]):
        ex, ey, _, _ = _relative_state(q, q, brg_dof, brg_centre, b)
        ex /= brg_param[b, 2]
        ey /= brg_param[b, 2]
        if ex * ex + ey * ey >= contact_ratio * contact_ratio:
            return True
    return False


@njit(cache=True)
def rk4_short_bearing_run(q0, v0, t0, dt, n_steps, save_every, contact_ratio,
                          minv, K, C, G, f_static,
                          unb_dof, unb_moment, unb_phase,
                          rot_dof, rot_magnitude, rot_per_speed, rot_moment, rot_phase, rot_factor,
                          rot_interval, brg_dof, brg_param, brg_centre, brg_table, tab_i,
                          tab_p, tab_f, profile):
    """Integrate the rotor-bearing equations with fixed-step RK4 and short-bearing or
    film-table forces.

    Parameters
    ----------
    q0, v0 : ndarray (n,)
        Initial displacements (m, rad) and velocities.
    t0, dt : float
        Start time and step, s.
    n_steps, save_every : int
        Number of steps; the state is stored every ``save_every`` steps (and at the event).
    contact_ratio : float
        Eccentricity ratio that ends the run with status 2 (e.g. 0.98).
    minv, C, G : ndarray (n, n)
        Inverse mass matrix, damping (N s/m), gyroscopic matrix (multiplied by the current
        speed, N s/m per rad/s).
    K : ndarray (1, n, n) or (2, n, n)
        Stiffness (N/m) and, as a second layer, the stiffness per rad/s of speed (a seal's
        speed-proportional cross-coupling): ``K[0] + omega K[1]``.
    f_static : ndarray (n,)
        Static forces, N.
    unb_dof : int64 (n_u, 2); unb_moment, unb_phase : (n_u,)
        Unbalance DOF pairs, moments m e (kg m), phases (rad).
    rot_dof : int64 (n_r, 2); rot_magnitude, rot_per_speed, rot_moment, rot_phase : (n_r,)
        Rotating loads: constant part (N), coefficient of omega (N s/rad), coefficient of
        omega^2 (kg m), phase (rad).
    rot_factor : (n_r, n_fac); rot_interval : (n_r,)
        k-1 factors per update interval (s); the last factor is held beyond the sequence.
    brg_dof : int64 (n_b, 4); brg_param : (n_b, 4); brg_centre : (n_b, 2)
        Bearing ``[journal x, journal y, housing x, housing y]`` DOFs (housing -1: bush fixed
        to ground; the film force acts + on the journal, - on the housing, at the relative
        state ``q_j - q_h - centre``); ``[radius, length, clearance, viscosity]`` (m, m, m,
        Pa s); bush centre offsets (m).
    brg_table : int64 (n_b,); tab_i : int64 (n_t, TI_SIZE); tab_p : (n_t, TP_SIZE); tab_f
        Film table of each bearing (-1: closed-form short bearing) and the packed tables of
        :mod:`uqrotor.kernels.film_table` (``tab_f`` shared, absolute offsets).
    profile : ndarray (4,)
        Speed profile, see :func:`speed_profile_at`.

    Returns
    -------
    (t, q, v, fb, factor, n_saved, status, steps_done, event_time)
        Stored times (s), states, bearing forces (N, (n_saved, n_b, 2)), applied k-1 factors
        ((n_saved, n_r)), the number of stored rows, status code, steps taken, time of the
        event (NaN if none).
    """
    n = q0.size
    n_b = brg_dof.shape[0]
    n_r = rot_magnitude.size
    n_save = n_steps // save_every + 2
    t_out = np.empty(n_save)
    q_out = np.empty((n_save, n))
    v_out = np.empty((n_save, n))
    fb_out = np.zeros((n_save, n_b, 2))
    fac_out = np.ones((n_save, n_r))
    k_fac = np.zeros(n_r, dtype=np.int64)
    q = q0.copy()
    v = v0.copy()
    a1 = np.empty(n)
    a2 = np.empty(n)
    a3 = np.empty(n)
    a4 = np.empty(n)
    fb = np.zeros((n_b, 2))
    fb_tmp = np.zeros((n_b, 2))
    qs = np.empty(n)
    vs = np.empty(n)
    status = STATUS_FINISHED
    event_time = math.nan
    n_fac = rot_factor.shape[1]

    _set_factors(0, dt, rot_interval, n_fac, k_fac)
    _acceleration(t0, t0, q, v, k_fac, a1, fb, minv, K, C, G, f_static, unb_dof, unb_moment,
                  unb_phase, rot_dof, rot_magnitude, rot_per_speed, rot_moment, rot_phase,
                  rot_factor,
                  brg_dof, brg_param, brg_centre, brg_table, tab_i, tab_p, tab_f, profile)
    _store(0, t0, q, v, fb, rot_factor, k_fac, t_out, q_out, v_out, fb_out, fac_out)
    n_saved = 1
    step = 0
    while step < n_steps:
        t = t0 + step * dt
        _set_factors(step, dt, rot_interval, n_fac, k_fac)
        # stage 1 (a1 from the previous step's end state is not reused: k_fac may change)
        st = _acceleration(t, t + 0.5 * dt, q, v, k_fac, a1, fb, minv, K, C, G, f_static,
                           unb_dof, unb_moment, unb_phase, rot_dof, rot_magnitude, rot_per_speed,
                           rot_moment,
                           rot_phase, rot_factor, brg_dof, brg_param, brg_centre, brg_table,
                           tab_i, tab_p, tab_f, profile)
        for i in range(n):
            qs[i] = q[i] + 0.5 * dt * v[i]
            vs[i] = v[i] + 0.5 * dt * a1[i]
        v2 = vs.copy()
        s2 = _acceleration(t + 0.5 * dt, t + 0.5 * dt, qs, vs, k_fac, a2, fb_tmp, minv, K, C,
                            G, f_static, unb_dof, unb_moment, unb_phase, rot_dof,
                            rot_magnitude, rot_per_speed, rot_moment, rot_phase, rot_factor,
                            brg_dof, brg_param, brg_centre, brg_table, tab_i, tab_p, tab_f,
                            profile)
        st = max(st, s2)
        for i in range(n):
            qs[i] = q[i] + 0.5 * dt * v2[i]
            vs[i] = v[i] + 0.5 * dt * a2[i]
        v3 = vs.copy()
        s2 = _acceleration(t + 0.5 * dt, t + 0.5 * dt, qs, vs, k_fac, a3, fb_tmp, minv, K, C,
                            G, f_static, unb_dof, unb_moment, unb_phase, rot_dof,
                            rot_magnitude, rot_per_speed, rot_moment, rot_phase, rot_factor,
                            brg_dof, brg_param, brg_centre, brg_table, tab_i, tab_p, tab_f,
                            profile)
        st = max(st, s2)
        for i in range(n):
            qs[i] = q[i] + dt * v3[i]
            vs[i] = v[i] + dt * a3[i]
        v4 = vs.copy()
        s2 = _acceleration(t + dt, t + 0.5 * dt, qs, vs, k_fac, a4, fb_tmp, minv, K, C, G,
                            f_static, unb_dof, unb_moment, unb_phase, rot_dof, rot_magnitude,
                            rot_per_speed,
                            rot_moment, rot_phase, rot_factor, brg_dof, brg_param, brg_centre,
                            brg_table, tab_i, tab_p, tab_f, profile)
        st = max(st, s2)
        if st != 0:
            # a stage left a film table: beyond eps_max (>= the contact ratio) it is contact,
            # beyond the velocity range STATUS_TABLE_RANGE; reported at the last accepted
            # state (the step is not taken)
            status = st
            event_time = t
            _store(n_saved, t, q, v, fb, rot_factor, k_fac, t_out, q_out, v_out, fb_out,
                   fac_out)
            n_saved += 1
            break
        finite = True
        for i in range(n):
            q[i] += dt * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]) / 6.0
            v[i] += dt * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]) / 6.0
            if not (math.isfinite(q[i]) and math.isfinite(v[i])):
                finite = False
        step += 1
        t_new = t0 + step * dt
        if not finite:
            status = STATUS_NONFINITE
            event_time = t_new
            break
        contact = _in_contact(q, brg_dof, brg_param, brg_centre, contact_ratio)
        if contact:
            status = STATUS_CONTACT
            event_time = t_new
        if step % save_every == 0 or contact or step == n_steps:
            _set_factors(step, dt, rot_interval, n_fac, k_fac)
            _acceleration(t_new, t_new, q, v, k_fac, a1, fb, minv, K, C, G, f_static, unb_dof,
                          unb_moment, unb_phase, rot_dof, rot_magnitude, rot_per_speed,
                          rot_moment, rot_phase,
                          rot_factor, brg_dof, brg_param, brg_centre, brg_table, tab_i, tab_p,
                          tab_f, profile)
            _store(n_saved, t_new, q, v, fb, rot_factor, k_fac, t_out, q_out, v_out, fb_out,
                   fac_out)
            n_saved += 1
        if contact:
            break
    return (t_out[:n_saved], q_out[:n_saved], v_out[:n_saved], fb_out[:n_saved],
            fac_out[:n_saved], n_saved, status, step, event_time)


@njit(cache=True)
def _bearing_jacobian(q, v, w, brg_dof, brg_param, brg_centre, brg_table, tab_i, tab_p, tab_f,
                      Kb_out, Cb_out):
    """``K_b = -dF/dr``, ``C_b = -dF/dr'`` per bearing: short bearings by central differences
    (steps 1e-7 c and 1e-7 c max(|omega|, 1); truncation ~1e-14 relative), table bearings
    from the analytic derivative of the interpolant."""
    jac = np.zeros((2, 4))
    for b in range(brg_dof.shape[0]):
        rx, ry, vx, vy = _relative_state(q, v, brg_dof, brg_centre, b)
        R = brg_param[b, 0]
        L = brg_param[b, 1]
        c = brg_param[b, 2]
        mu = brg_param[b, 3]
        k = brg_table[b]
        if k >= 0:
            table_force_jacobian(tab_i[k], tab_p[k], tab_f, rx, ry, vx, vy, w, mu, R, L, c,
                                 jac)
            for i in range(2):
                for j in range(2):
                    Kb_out[b, i, j] = -jac[i, j]
                    Cb_out[b, i, j] = -jac[i, 2 + j]
            continue
        hq = 1e-7 * c
        hv = hq * max(abs(w), 1.0)
        for j in range(2):
            dx = hq if j == 0 else 0.0
            dy = hq if j == 1 else 0.0
            fpx, fpy = short_bearing_force(rx + dx, ry + dy, vx, vy, w, R, L, c, mu)
            fmx, fmy = short_bearing_force(rx - dx, ry - dy, vx, vy, w, R, L, c, mu)
            Kb_out[b, 0, j] = -(fpx - fmx) / (2.0 * hq)
            Kb_out[b, 1, j] = -(fpy - fmy) / (2.0 * hq)
            ex = hv if j == 0 else 0.0
            ey = hv if j == 1 else 0.0
            fpx, fpy = short_bearing_force(rx, ry, vx + ex, vy + ey, w, R, L, c, mu)
            fmx, fmy = short_bearing_force(rx, ry, vx - ex, vy - ey, w, R, L, c, mu)
            Cb_out[b, 0, j] = -(fpx - fmx) / (2.0 * hv)
            Cb_out[b, 1, j] = -(fpy - fmy) / (2.0 * hv)


@njit(cache=True)
def hht_short_bearing_run(q0, v0, t0, dt, n_steps, save_every, contact_ratio, alpha,
                          newton_tolerance, max_newton, M, K, C, G, f_static,
                          unb_dof, unb_moment, unb_phase,
                          rot_dof, rot_magnitude, rot_per_speed, rot_moment, rot_phase, rot_factor,
                          rot_interval, brg_dof, brg_param, brg_centre, brg_table, tab_i,
                          tab_p, tab_f, profile):
    """Implicit HHT-alpha (Newmark for ``alpha = 0``) with short-bearing or film-table
    forces, Newton.

    ``beta = (1 - alpha)^2 / 4``, ``gamma = (1 - 2 alpha) / 2``, ``alpha`` in [-1/3, 0]
    (0: average acceleration, second order, no numerical damping; < 0 damps the highest
    frequencies, e.g. of a fine FE mesh). Per step, Newton on ``q_{n+1}`` for ::

        M a_{n+1} - (1 + alpha) f(t_{n+1}, q_{n+1}, v_{n+1}) + alpha f(t_n, q_n, v_n) = 0,

    ``f`` the net force of the module docstring, with the exact structural Jacobian and the
    bearings' ``K_b``, ``C_b`` (:func:`_bearing_jacobian`) at every iteration; converged when
    ``max |dq| <= newton_tolerance`` (m). Arguments as :func:`rk4_short_bearing_run`, with
    the mass matrix ``M`` instead of its inverse. A Newton iterate beyond a film table's
    range ends the run as contact (status 2) at the step start.

    Returns
    -------
    (t, q, v, fb, factor, n_saved, status, steps_done, event_time, newton_max, newton_total)
        As :func:`rk4_short_bearing_run`; status ``1`` when Newton did not converge in
        ``max_newton`` iterations; the largest and total Newton iteration counts.
    """
    n = q0.size
    n_b = brg_dof.shape[0]
    n_r = rot_magnitude.size
    beta = 0.25 * (1.0 - alpha) ** 2
    gamma = 0.5 - alpha
    n_save = n_steps // save_every + 2
    t_out = np.empty(n_save)
    q_out = np.empty((n_save, n))
    v_out = np.empty((n_save, n))
    fb_out = np.zeros((n_save, n_b, 2))
    fac_out = np.ones((n_save, n_r))
    k_fac = np.zeros(n_r, dtype=np.int64)
    n_fac = rot_factor.shape[1]
    q = q0.copy()
    v = v0.copy()
    f0 = np.empty(n)
    f1 = np.empty(n)
    fb = np.zeros((n_b, 2))
    Kb = np.zeros((n_b, 2, 2))
    Cb = np.zeros((n_b, 2, 2))
    J = np.empty((n, n))
    R = np.empty(n)
    a1 = np.empty(n)
    v1 = np.empty(n)
    status = STATUS_FINISHED
    event_time = math.nan
    newton_max = 0
    newton_total = 0
    _set_factors(0, dt, rot_interval, n_fac, k_fac)
    _net_force(t0, t0, q, v, k_fac, f0, fb, K, C, G, f_static, unb_dof, unb_moment, unb_phase,
               rot_dof, rot_magnitude, rot_per_speed, rot_moment, rot_phase, rot_factor, brg_dof,
               brg_param, brg_centre, brg_table, tab_i, tab_p, tab_f, profile)
    a = np.linalg.solve(M, f0)
    _store(0, t0, q, v, fb, rot_factor, k_fac, t_out, q_out, v_out, fb_out, fac_out)
    n_saved = 1
    step = 0
    c_q = 1.0 / (beta * dt * dt)
    c_v = gamma / (beta * dt)
    while step < n_steps:
        t = t0 + step * dt
        t1 = t + dt
        tb = t + 0.5 * dt
        # f at the step start with this step's k-1 factor and profile piece
        _set_factors(step, dt, rot_interval, n_fac, k_fac)
        _net_force(t, tb, q, v, k_fac, f0, fb, K, C, G, f_static, unb_dof, unb_moment,
                   unb_phase, rot_dof, rot_magnitude, rot_per_speed, rot_moment, rot_phase,
                   rot_factor,
                   brg_dof, brg_param, brg_centre, brg_table, tab_i, tab_p, tab_f, profile)
        w1 = speed_profile_branch(t1, tb, profile)[0]
        q1 = q + dt * v + 0.5 * dt * dt * a  # constant-acceleration predictor
        converged = False
        it = 0
        finite = True
        out_of_table = 0
        while it < max_newton:
            it += 1
            for i in range(n):
                a1[i] = c_q * (q1[i] - q[i] - dt * v[i]) - (0.5 - beta) / beta * a[i]
                v1[i] = v[i] + dt * ((1.0 - gamma) * a[i] + gamma * a1[i])
            out_of_table = _net_force(t1, tb, q1, v1, k_fac, f1, fb, K, C, G, f_static,
                                      unb_dof, unb_moment, unb_phase, rot_dof, rot_magnitude,
                                      rot_per_speed, rot_moment, rot_phase, rot_factor,
                                      brg_dof, brg_param, brg_centre, brg_table, tab_i, tab_p,
                                      tab_f, profile)
            if out_of_table != 0:
                break
            for i in range(n):
                s = 0.0
                for j in range(n):
                    s += M[i, j] * a1[j]
                R[i] = s - (1.0 + alpha) * f1[i] + alpha * f0[i]
                if not math.isfinite(R[i]):
                    finite = False
            if not finite:
                break
            for i in range(n):
                for j in range(n):
                    J[i, j] = c_q * M[i, j] + (1.0 + alpha) * (
                        K[0, i, j] + c_v * (C[i, j] + w1 * G[i, j]))
            if K.shape[0] > 1:
                for i in range(n):
                    for j in range(n):
                        J[i, j] += (1.0 + alpha) * w1 * K[1, i, j]
            _bearing_jacobian(q1, v1, w1, brg_dof, brg_param, brg_centre, brg_table, tab_i,
                              tab_p, tab_f, Kb, Cb)
            for b in range(n_b):
                for ii in range(2):
                    for jj in range(2):
                        val = (1.0 + alpha) * (Kb[b, ii, jj] + c_v * Cb[b, ii, jj])
                        ji = brg_dof[b, ii]
                        jj_ = brg_dof[b, jj]
                        J[ji, jj_] += val
                        if brg_dof[b, 2] >= 0:
                            hi = brg_dof[b, 2 + ii]
                            hj = brg_dof[b, 2 + jj]
                            J[hi, hj] += val
                            J[ji, hj] -= val
                            J[hi, jj_] -= val
            dq = np.linalg.solve(J, -R)
            big = 0.0
            for i in range(n):
                q1[i] += dq[i]
                if abs(dq[i]) > big:
                    big = abs(dq[i])
            if not math.isfinite(big):
                finite = False
                break
            if big <= newton_tolerance:
                converged = True
                break
        newton_total += it
        if it > newton_max:
            newton_max = it
        if out_of_table != 0:
            status = out_of_table
            event_time = t
            _store(n_saved, t, q, v, fb, rot_factor, k_fac, t_out, q_out, v_out, fb_out,
                   fac_out)
            n_saved += 1
            break
        step += 1
        t_new = t0 + step * dt
        if not finite:
            status = STATUS_NONFINITE
            event_time = t_new
            break
        if not converged:
            status = 1
            event_time = t_new
            break
        for i in range(n):
            a1[i] = c_q * (q1[i] - q[i] - dt * v[i]) - (0.5 - beta) / beta * a[i]
            v1[i] = v[i] + dt * ((1.0 - gamma) * a[i] + gamma * a1[i])
            q[i] = q1[i]
            v[i] = v1[i]
            a[i] = a1[i]
        contact = _in_contact(q, brg_dof, brg_param, brg_centre, contact_ratio)
        if contact:
            status = STATUS_CONTACT
            event_time = t_new
        if step % save_every == 0 or contact or step == n_steps:
            _set_factors(step, dt, rot_interval, n_fac, k_fac)
            _net_force(t_new, t_new, q, v, k_fac, f1, fb, K, C, G, f_static, unb_dof,
                       unb_moment, unb_phase, rot_dof, rot_magnitude, rot_per_speed, rot_moment,
                       rot_phase,
                       rot_factor, brg_dof, brg_param, brg_centre, brg_table, tab_i, tab_p,
                       tab_f, profile)
            _store(n_saved, t_new, q, v, fb, rot_factor, k_fac, t_out, q_out, v_out, fb_out,
                   fac_out)
            n_saved += 1
        if contact:
            break
    return (t_out[:n_saved], q_out[:n_saved], v_out[:n_saved], fb_out[:n_saved],
            fac_out[:n_saved], n_saved, status, step, event_time, newton_max, newton_total)
