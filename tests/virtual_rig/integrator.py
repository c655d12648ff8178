"""Numba kernels of the virtual rig: Newmark (average acceleration) steps with Newton on the
nonlinear films, the static equilibrium, and the run-up driver.

State: reduced rotor coordinates (Craig-Bampton) plus pedestal DOFs, ``n`` in all. Bearings
are described by integer and float arrays (kernels take arrays and scalars only):

``bi[k] = (journal_x, journal_y, housing_x or -1, housing_y or -1)``,
``bf[k] = (radius, length, clearance, offset_x, offset_y)``; the viscosity of bearing ``k``
at speed ``w`` is ``interp(w, mu_speed, mu_table[k])``.
"""

from __future__ import annotations

import math

import numpy as np
from film_table import film_force
from numba import njit


@njit(cache=True)
def _mu(k, w, mu_speed, mu_table):
    return np.interp(w, mu_speed, mu_table[k])


@njit(cache=True)
def films(z, v, w, bi, bf, mu_speed, mu_table, table, eps_max, delta0, n_phi, phi_period,
          jac, force, want_jac):
    """Film forces into ``force`` (added), Jacobians d(force)/dz into ``jac[0]`` and
    d(force)/dv into ``jac[1]`` (added, when want_jac); returns the largest eccentricity."""
    emax = 0.0
    for k in range(bi.shape[0]):
        jx, jy, hx, hy = bi[k, 0], bi[k, 1], bi[k, 2], bi[k, 3]
        r, ln, c, ax, ay = bf[k, 0], bf[k, 1], bf[k, 2], bf[k, 3], bf[k, 4]
        mu = _mu(k, w, mu_speed, mu_table)
        x = z[jx] - ax
        y = z[jy] - ay
        vx = v[jx]
        vy = v[jy]
        if hx >= 0:
            x -= z[hx]
            y -= z[hy]
            vx -= v[hx]
            vy -= v[hy]
        e = math.hypot(x, y) / c
        if e > emax:
            emax = e
        fx, fy = film_force(table, eps_max, delta0, n_phi, phi_period, mu, r, ln, c,
                            x, y, vx, vy, w)
        force[jx] += fx
        force[jy] += fy
        if hx >= 0:
            force[hx] -= fx
            force[hy] -= fy
        if not want_jac:
            continue
        hp = 1e-4 * c
        hv = 1e-4 * c * max(w, 1.0)
        d = np.zeros((2, 4))
        for m in range(4):
            s = (x, y, vx, vy)
            step = hp if m < 2 else hv
            a = [s[0], s[1], s[2], s[3]]
            b = [s[0], s[1], s[2], s[3]]
            a[m] += step
            b[m] -= step
            f1 = film_force(table, eps_max, delta0, n_phi, phi_period, mu, r, ln, c,
                            a[0], a[1], a[2], a[3], w)
            f2 = film_force(table, eps_max, delta0, n_phi, phi_period, mu, r, ln, c,
                            b[0], b[1], b[2], b[3], w)
            d[0, m] = (f1[0] - f2[0]) / (2 * step)
            d[1, m] = (f1[1] - f2[1]) / (2 * step)
        rows = (jx, jy)
        for i in range(2):
            for m in range(2):
                jac[0, rows[i], rows[m]] += d[i, m]
                jac[1, rows[i], rows[m]] += d[i, m + 2]
                if hx >= 0:
                    hrow = (hx, hy)
                    jac[0, rows[i], hrow[m]] -= d[i, m]
                    jac[1, rows[i], hrow[m]] -= d[i, m + 2]
                    jac[0, hrow[i], rows[m]] -= d[i, m]
                    jac[1, hrow[i], rows[m]] -= d[i, m + 2]
                    jac[0, hrow[i], hrow[m]] += d[i, m]
                    jac[1, hrow[i], hrow[m]] += d[i, m + 2]
    return emax


@njit(cache=True)
def static_equilibrium(z0, w, k_static, f_static, bi, bf, mu_speed, mu_table, table,
                       eps_max, delta0, n_phi, phi_period, tol, max_iter):
    """Newton on ``K z = f + F_film(z, 0, w)`` with step halving (eccentricity < 0.95).

    Returns (z, iterations, relative residual, status 0 ok / 1 not converged)."""
    n = z0.size
    z = z0.copy()
    zero = np.zeros(n)
    fref = np.sqrt(np.sum(f_static ** 2)) + 1e-12
    res = 1.0
    for it in range(max_iter):
        jac = np.zeros((2, n, n))
        force = np.zeros(n)
        films(z, zero, w, bi, bf, mu_speed, mu_table, table, eps_max, delta0, n_phi,
              phi_period, jac, force, True)
        r = k_static @ z - f_static - force
        res = np.sqrt(np.sum(r ** 2)) / fref
        if res < tol:
            return z, it, res, 0
        dz = np.linalg.solve(k_static - jac[0], -r)
        lam = 1.0
        for _ in range(30):
            trial = z + lam * dz
            f2 = np.zeros(n)
            e = films(trial, zero, w, bi, bf, mu_speed, mu_table, table, eps_max, delta0,
                      n_phi, phi_period, jac, f2, False)
            r2 = k_static @ trial - f_static - f2
            if e < 0.95 and np.sqrt(np.sum(r2 ** 2)) / fref < (1.0 - 1e-4 * lam) * res:
                break
            lam *= 0.5
        z = z + lam * dz
    return z, max_iter, res, 1


@njit(cache=True)
def _forcing(tt, thh, ww, wd, f_static, f_rad2, f_unb, f_bow, f_bowd, f_amb_dir, amb,
             amb_dt):
    j = int(tt / amb_dt)
    if j >= amb.shape[0]:
        j = amb.shape[0] - 1
    e = complex(math.cos(thh), math.sin(thh))
    f = f_static + ww * ww * f_rad2 + amb[j, 0] * f_amb_dir[0] + amb[j, 1] * f_amb_dir[1]
    return (f + np.real(f_unb * (e * complex(ww * ww, -wd)))
            + np.real((f_bow + 1j * ww * f_bowd) * e))


@njit(cache=True)
def stepped_run(z0, m, c0, g, k0, k_seal0, k_seal1, c_seal, f_static, f_unb, f_bow, f_bowd,
                f_rad2, f_amb_dir, amb, amb_dt, seg_w0, seg_alpha, seg_dt, seg_n,
                save_every, probe_rows, bi, bf, mu_speed, mu_table, table, eps_max, delta0,
                n_phi, phi_period, trip_eps, newton_tol):
    """Speed profile in segments (constant acceleration ``seg_alpha`` from ``seg_w0``,
    ``seg_n`` steps of ``seg_dt``: dwells have alpha 0), Newmark average acceleration +
    Newton on the films.

    Forcing at time t (shaft angle theta, speed w, acceleration wd):
    ``f_static + w^2 f_rad2 + Re[f_unb e^{i theta} (w^2 - i wd)] + Re[(f_bow + i w f_bowd)
    e^{i theta}] + amb[j, 0] f_amb_dir[0] + amb[j, 1] f_amb_dir[1]`` (``amb`` piecewise
    constant over ``amb_dt``: an ambient random force in x and y).

    Returns (time, speed, angle, segment, outputs, status, steps done, max Newton
    iterations): status 0 finished, 1 Newton failed, 2 tripped (eccentricity > trip_eps)."""
    n = z0.size
    n_out = probe_rows.shape[0]
    n_total = 0
    for k in range(seg_n.size):
        n_total += seg_n[k]
    n_save = n_total // save_every + 2
    out = np.zeros((n_save, n_out))
    ts = np.zeros(n_save)
    ws = np.zeros(n_save)
    ths = np.zeros(n_save)
    segs = np.zeros(n_save, dtype=np.int64)
    z = z0.copy()
    v = np.zeros(n)
    t = 0.0
    th = 0.0
    w = seg_w0[0]
    wd = seg_alpha[0]
    jac = np.zeros((2, n, n))
    fb = np.zeros(n)
    films(z, v, w, bi, bf, mu_speed, mu_table, table, eps_max, delta0, n_phi, phi_period,
          jac, fb, False)
    k_t = k0 + k_seal0 + w * k_seal1
    c_t = c0 + w * g + c_seal
    a = np.linalg.solve(m, _forcing(t, th, w, wd, f_static, f_rad2, f_unb, f_bow, f_bowd,
                                    f_amb_dir, amb, amb_dt) + fb - c_t @ v - k_t @ z)
    out[0] = probe_rows @ z
    ts[0], ws[0], ths[0] = t, w, th
    k_save = 1
    newton_max = 0
    step = 0
    size = 0.0
    for i in range(bi.shape[0]):
        size = max(size, bf[i, 2])
    for sg in range(seg_n.size):
        t_seg = t
        th_seg = th
        for i_s in range(1, seg_n[sg] + 1):
            step += 1
            tau = i_s * seg_dt[sg]
            t_new = t_seg + tau
            w_new = seg_w0[sg] + seg_alpha[sg] * tau
            wd_new = seg_alpha[sg]
            th_new = th_seg + seg_w0[sg] * tau + 0.5 * seg_alpha[sg] * tau * tau
            dt = t_new - t
            k_t = k0 + k_seal0 + w_new * k_seal1
            c_t = c0 + w_new * g + c_seal
            f_ext = _forcing(t_new, th_new, w_new, wd_new, f_static, f_rad2, f_unb, f_bow,
                             f_bowd, f_amb_dir, amb, amb_dt)
            zn = z.copy()
            converged = False
            emax = 0.0
            for it in range(12):
                vn = 2.0 / dt * (zn - z) - v
                an = 4.0 / (dt * dt) * (zn - z) - 4.0 / dt * v - a
                jac[:] = 0.0
                fb[:] = 0.0
                emax = films(zn, vn, w_new, bi, bf, mu_speed, mu_table, table, eps_max,
                             delta0, n_phi, phi_period, jac, fb, True)
                r = m @ an + c_t @ vn + k_t @ zn - f_ext - fb
                jm = 4.0 / (dt * dt) * m + 2.0 / dt * c_t + k_t - jac[0] - 2.0 / dt * jac[1]
                dz = np.linalg.solve(jm, -r)
                zn = zn + dz
                if np.max(np.abs(dz)) < newton_tol * size:
                    converged = True
                    newton_max = max(newton_max, it + 1)
                    break
            if not converged:
                return (ts[:k_save], ws[:k_save], ths[:k_save], segs[:k_save],
                        out[:k_save], 1, step, newton_max)
            v_new = 2.0 / dt * (zn - z) - v
            a = 4.0 / (dt * dt) * (zn - z) - 4.0 / dt * v - a
            z, v = zn, v_new
            t, th, w = t_new, th_new, w_new
            if step % save_every == 0 and k_save < n_save:
                out[k_save] = probe_rows @ z
                ts[k_save], ws[k_save], ths[k_save] = t, w, th
                segs[k_save] = sg
                k_save += 1
            if emax > trip_eps:
                return (ts[:k_save], ws[:k_save], ths[:k_save], segs[:k_save],
                        out[:k_save], 2, step, newton_max)
    return ts[:k_save], ws[:k_save], ths[:k_save], segs[:k_save], out[:k_save], 0, step, \
        newton_max
