"""Film-force table: tensor-product cubic B-spline evaluation and the dimensional force.

Pure numba kernels (float64 / int64 arrays and scalars, SI units, never raise). The Python
layer (:mod:`uqrotor.physics.bearing.film_table`) builds the table from Reynolds solves,
validates inputs and packs one table into three arrays:

``ti`` (int64, :data:`TI_SIZE`)
    ``[nc0, nc1, nc2, n_ch, off_t0, off_t1, off_t2, off_c, snc0, snc1, sn_ch, soff_t0,
    soff_t1, soff_c, mode, nc3, off_t3]``: coefficient counts, channel count and offsets into
    ``tf`` of the force spline (axes ``u, phi, beta``; mode :data:`MODE_JFO`: ``u, phi, beta,
    gamma``) and of the steady spline (axes ``u, phi``); every knot vector has ``nc + 4``
    entries.
``tp`` (float64, :data:`TP_SIZE`)
    ``[eps_max, weight_power, phi0, phi_period, kappa, gamma_max]``; ``kappa = sin(dtheta/2)
    / (dtheta/2)`` of the Reynolds grid (its face-difference Couette term carries it);
    ``gamma_max`` the top of a JFO table's ``gamma`` axis (``atan(squeeze_ratio_max)``).
``tf`` (float64)
    Knot vectors and coefficients (C order ``[i0, i1, i2, channel]``), at the offsets above.
    Several tables can share one ``tf`` (offsets are absolute): the transient kernels take
    ``ti``, ``tp`` as (n_tables, size) arrays and one flat ``tf``.

Variables (``docs/design/film_table.md``): eccentricity ratio ``eps`` through
``u = -ln(1 - eps)``; the eccentricity angle ``phi`` (periodic with ``phi_period``, the
discrete rotation symmetry of the bush features on the grid, from ``phi0``); the direction
``beta = atan2(2 eps', eps (kappa omega - 2 phi'))`` of the squeeze vector, periodic with
2 pi (``kappa`` -> 1 on fine grids). The
spline holds ``g = (1 - eps^2)^p f`` with ``f = (F_r, F_t) / (mu s L R^3 / c^2)`` the force in the
eccentric frame per unit squeeze-vector magnitude ``s`` [rad/s]. Periodic axes use
uniform extended knots (scipy's ``bc_type='periodic'``), the ``u`` axis not-a-knot knots
(its first nodes are mirror images at eps < 0, so the spline is not cut at eps = 0);
evaluation is the Cox-de Boor recursion on the 4 non-zero cubic basis functions, with their
derivatives (the interpolant is C2, so forces and their analytic Jacobian are continuous).

Mode :data:`MODE_JFO` (the quasi-steady mass-conserving film, whose cavitated content is
carried by the spin while the squeeze acts on the film fraction: the force is homogeneous of
degree one in ``(omega, v_r, v_t)`` jointly, not in the squeeze vector alone): a fourth axis
``gamma = atan2(s, omega)`` in ``[0, gamma_max]`` (0: spin without squeeze, pi / 2 would be
squeeze without spin; non-periodic, not-a-knot), the force still per unit ``s``. The squeeze vector
stays the polar pair ``(s, beta)`` because the force has a cone at ``s = 0`` (it vanishes
there, and the mass-conserving film's topology changes along rays of ``beta``, not along
lines of the Cartesian velocities). States with ``gamma > gamma_max`` (a squeeze-dominated
film, or ``omega < 0``) return :data:`STATUS_VELOCITY_RANGE` (no extrapolation).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "TI_SIZE",
    "TP_SIZE",
    "STATUS_OK",
    "STATUS_OUT_OF_RANGE",
    "STATUS_VELOCITY_RANGE",
    "MODE_REYNOLDS",
    "MODE_JFO",
    "spline4",
    "table_dimensionless4",
    "spline3",
    "spline2",
    "table_dimensionless",
    "table_force",
    "table_force_jacobian",
    "table_steady",
]

TI_SIZE = 17
TP_SIZE = 6
STATUS_OK = 0
#: the eccentricity ratio is at or above the table's top (no extrapolation)
STATUS_OUT_OF_RANGE = 3
#: a JFO table's state is beyond its gamma axis (squeeze ratio, or a negative spin)
STATUS_VELOCITY_RANGE = 4
#: ``ti[14]``: a squeeze-vector table (Swift-Stieber or no cavitation) or a JFO table
MODE_REYNOLDS = 0
MODE_JFO = 1
#: below this eccentricity ratio the Jacobian comes from central differences of the force
#: (the polar chain rule has 1/eps factors that cancel only analytically)
SMALL_ECCENTRICITY = 1e-3


@njit(cache=True)
def _span(t, nc, x, periodic):
    """Knot span ``i`` (``t[i] <= x < t[i+1]``, ``3 <= i < nc``) and the (wrapped) ``x``.

    Periodic axes have uniform knots (the span is an index computation); the others are
    searched by bisection. Outside a non-periodic axis the end span is used (the callers
    never evaluate there: they check the range first).
    """
    lo = t[3]
    hi = t[nc]
    if periodic:
        x = lo + (x - lo) % (hi - lo)
        i = 3 + int((x - lo) / (t[4] - t[3]))
        if i > nc - 1:
            i = nc - 1
        return i, x
    if x < lo:
        x = lo
    if x >= hi:
        return nc - 1, x
    a = 3
    b = nc - 1
    while a < b:
        mid = (a + b + 1) // 2
        if t[mid] <= x:
            a = mid
        else:
            b = mid - 1
    return a, x


@njit(cache=True)
def _basis(t, i, x):
    """Cubic B-spline basis ``B_{i-3..i}(x)`` and their derivatives (Cox-de Boor, unrolled:
    no allocation): ``(b0, b1, b2, b3, d0, d1, d2, d3)``."""
    left1 = x - t[i]
    right1 = t[i + 1] - x
    left2 = x - t[i - 1]
    right2 = t[i + 2] - x
    left3 = x - t[i - 2]
    right3 = t[i + 3] - x
    # degree 1
    temp = 1.0 / (right1 + left1)
    n0 = right1 * temp
    n1 = left1 * temp
    # degree 2
    temp = n0 / (right1 + left2)
    m0 = right1 * temp
    saved = left2 * temp
    temp = n1 / (right2 + left1)
    m1 = saved + right2 * temp
    m2 = left1 * temp
    # degree 3
    temp = m0 / (right1 + left3)
    b0 = right1 * temp
    saved = left3 * temp
    temp = m1 / (right2 + left2)
    b1 = saved + right2 * temp
    saved = left2 * temp
    temp = m2 / (right3 + left1)
    b2 = saved + right3 * temp
    b3 = left1 * temp
    # d/dx B_{j,3} = 3 B_{j,2} / (t[j+3] - t[j]) - 3 B_{j+1,2} / (t[j+4] - t[j+1])
    e0 = 3.0 * m0 / (t[i + 1] - t[i - 2])
    e1 = 3.0 * m1 / (t[i + 2] - t[i - 1])
    e2 = 3.0 * m2 / (t[i + 3] - t[i])
    return b0, b1, b2, b3, -e0, e0 - e1, e1 - e2, e2


@njit(cache=True)
def _basis_uniform(t, i, x):
    """:func:`_basis` for uniform knots (the periodic axes), closed form without divisions:
    with ``tau = (x - t[i]) / h``, ``B = ((1-tau)^3, 3 tau^3 - 6 tau^2 + 4, -3 tau^3 + 3 tau^2
    + 3 tau + 1, tau^3) / 6``."""
    inv_h = 1.0 / (t[i + 1] - t[i])
    tau = (x - t[i]) * inv_h
    om = 1.0 - tau
    t2 = tau * tau
    t3 = t2 * tau
    b0 = om * om * om / 6.0
    b1 = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0
    b2 = (-3.0 * t3 + 3.0 * t2 + 3.0 * tau + 1.0) / 6.0
    b3 = t3 / 6.0
    d0 = -0.5 * om * om * inv_h
    d1 = (1.5 * t2 - 2.0 * tau) * inv_h
    d2 = (-1.5 * t2 + tau + 0.5) * inv_h
    d3 = 0.5 * t2 * inv_h
    return b0, b1, b2, b3, d0, d1, d2, d3


@njit(cache=True)
def spline3(tf, nc0, nc1, nc2, ot0, ot1, ot2, oc, x0, x1, x2):
    """Two-channel tensor cubic spline on axes (non-periodic, periodic, periodic): the values
    and gradients ``(v0, v1, g0_0, g0_1, g0_2, g1_0, g1_1, g1_2)`` (channel, axis)."""
    t0 = tf[ot0:ot0 + nc0 + 4]
    t1 = tf[ot1:ot1 + nc1 + 4]
    t2 = tf[ot2:ot2 + nc2 + 4]
    i0, x0 = _span(t0, nc0, x0, False)
    i1, x1 = _span(t1, nc1, x1, True)
    i2, x2 = _span(t2, nc2, x2, True)
    a0, a1, a2, a3, da0, da1, da2, da3 = _basis(t0, i0, x0)
    p0, p1, p2, p3, dp0, dp1, dp2, dp3 = _basis_uniform(t1, i1, x1)
    q0, q1, q2, q3, dq0, dq1, dq2, dq3 = _basis_uniform(t2, i2, x2)
    ba = (a0, a1, a2, a3)
    dba = (da0, da1, da2, da3)
    bp = (p0, p1, p2, p3)
    dbp = (dp0, dp1, dp2, dp3)
    v0 = v1 = 0.0
    gu0 = gp0 = gb0 = gu1 = gp1 = gb1 = 0.0
    for a in range(4):
        ja = i0 - 3 + a
        for b in range(4):
            jb = i1 - 3 + b
            w_ab = ba[a] * bp[b]
            w_dab = dba[a] * bp[b]
            w_adb = ba[a] * dbp[b]
            k = oc + ((ja * nc1 + jb) * nc2 + i2 - 3) * 2
            c00 = tf[k]
            c01 = tf[k + 1]
            c10 = tf[k + 2]
            c11 = tf[k + 3]
            c20 = tf[k + 4]
            c21 = tf[k + 5]
            c30 = tf[k + 6]
            c31 = tf[k + 7]
            s0 = q0 * c00 + q1 * c10 + q2 * c20 + q3 * c30
            s1 = q0 * c01 + q1 * c11 + q2 * c21 + q3 * c31
            d0 = dq0 * c00 + dq1 * c10 + dq2 * c20 + dq3 * c30
            d1 = dq0 * c01 + dq1 * c11 + dq2 * c21 + dq3 * c31
            v0 += w_ab * s0
            v1 += w_ab * s1
            gu0 += w_dab * s0
            gu1 += w_dab * s1
            gp0 += w_adb * s0
            gp1 += w_adb * s1
            gb0 += w_ab * d0
            gb1 += w_ab * d1
    return v0, v1, gu0, gp0, gb0, gu1, gp1, gb1


@njit(cache=True)
def spline2(tf, nc0, nc1, nch, ot0, ot1, oc, x0, x1, val):
    """Tensor cubic spline on axes (non-periodic, periodic): values ``val[ch]``."""
    t0 = tf[ot0:ot0 + nc0 + 4]
    t1 = tf[ot1:ot1 + nc1 + 4]
    i0, x0 = _span(t0, nc0, x0, False)
    i1, x1 = _span(t1, nc1, x1, True)
    a0, a1, a2, a3, _, _, _, _ = _basis(t0, i0, x0)
    p0, p1, p2, p3, _, _, _, _ = _basis_uniform(t1, i1, x1)
    ba = (a0, a1, a2, a3)
    bp = (p0, p1, p2, p3)
    for ch in range(nch):
        val[ch] = 0.0
    for a in range(4):
        ja = i0 - 3 + a
        for b in range(4):
            jb = i1 - 3 + b
            w = ba[a] * bp[b]
            k = oc + (ja * nc1 + jb) * nch
            for ch in range(nch):
                val[ch] += w * tf[k + ch]


@njit(cache=True)
def spline4(tf, nc0, nc1, nc2, nc3, ot0, ot1, ot2, ot3, oc, x0, x1, x2, x3, out):
    """Two-channel tensor cubic spline on axes (non-periodic, periodic, periodic,
    non-periodic): ``out[ch, 0]`` the value, ``out[ch, 1 + axis]`` the gradient."""
    t0 = tf[ot0:ot0 + nc0 + 4]
    t1 = tf[ot1:ot1 + nc1 + 4]
    t2 = tf[ot2:ot2 + nc2 + 4]
    t3 = tf[ot3:ot3 + nc3 + 4]
    i0, x0 = _span(t0, nc0, x0, False)
    i1, x1 = _span(t1, nc1, x1, True)
    i2, x2 = _span(t2, nc2, x2, True)
    i3, x3 = _span(t3, nc3, x3, False)
    a0, a1, a2, a3, da0, da1, da2, da3 = _basis(t0, i0, x0)
    p0, p1, p2, p3, dp0, dp1, dp2, dp3 = _basis_uniform(t1, i1, x1)
    q0, q1, q2, q3, dq0, dq1, dq2, dq3 = _basis_uniform(t2, i2, x2)
    r0, r1, r2, r3, dr0, dr1, dr2, dr3 = _basis(t3, i3, x3)
    ba = (a0, a1, a2, a3)
    dba = (da0, da1, da2, da3)
    bp = (p0, p1, p2, p3)
    dbp = (dp0, dp1, dp2, dp3)
    bq = (q0, q1, q2, q3)
    dbq = (dq0, dq1, dq2, dq3)
    for ch in range(2):
        for k in range(5):
            out[ch, k] = 0.0
    for a in range(4):
        ja = i0 - 3 + a
        for b in range(4):
            jb = i1 - 3 + b
            for e in range(4):
                je = i2 - 3 + e
                w = ba[a] * bp[b] * bq[e]
                wu = dba[a] * bp[b] * bq[e]
                wp = ba[a] * dbp[b] * bq[e]
                wq = ba[a] * bp[b] * dbq[e]
                k = oc + (((ja * nc1 + jb) * nc2 + je) * nc3 + i3 - 3) * 2
                for ch in range(2):
                    c0 = tf[k + ch]
                    c1 = tf[k + 2 + ch]
                    c2 = tf[k + 4 + ch]
                    c3 = tf[k + 6 + ch]
                    sv = r0 * c0 + r1 * c1 + r2 * c2 + r3 * c3
                    sd = dr0 * c0 + dr1 * c1 + dr2 * c2 + dr3 * c3
                    out[ch, 0] += w * sv
                    out[ch, 1] += wu * sv
                    out[ch, 2] += wp * sv
                    out[ch, 3] += wq * sv
                    out[ch, 4] += w * sd


@njit(cache=True)
def _polar(x, y, vx, vy, omega, c, kappa):
    """``eps, cos phi, sin phi, phi, v_r, v_t, a, b, s, cos beta, sin beta``."""
    r = math.hypot(x, y)
    eps = r / c
    if r > 0.0:
        cp = x / r
        sp = y / r
    else:
        cp = 1.0
        sp = 0.0
    phi = math.atan2(sp, cp)
    vr = vx * cp + vy * sp
    vt = -vx * sp + vy * cp
    a = eps * kappa * omega - 2.0 * vt / c
    b = 2.0 * vr / c
    s = math.hypot(a, b)
    if s > 0.0:
        cb = a / s
        sb = b / s
    else:
        cb = 1.0
        sb = 0.0
    return eps, cp, sp, phi, vr, vt, a, b, s, cb, sb


@njit(cache=True)
def _eval_f(ti, tp, tf, eps, phi, beta):
    """Force per unit ``s`` in the eccentric frame and its derivatives in (eps, phi, beta):
    ``(f_r, f_t, fr_eps, fr_phi, fr_beta, ft_eps, ft_phi, ft_beta)``."""
    u = -math.log1p(-eps)
    g0, g1, gu0, gp0, gb0, gu1, gp1, gb1 = spline3(tf, ti[0], ti[1], ti[2], ti[4], ti[5],
                                                   ti[6], ti[7], u, phi - tp[2], beta)
    p = tp[1]
    one_m = 1.0 - eps * eps
    inv_w = 1.0 / (one_m * one_m) if p == 2.0 else one_m ** (-p)  # 1 / (1 - eps^2)^p
    du_de = 1.0 / (1.0 - eps)
    dlogw = -2.0 * p * eps / one_m  # d ln(w) / d eps
    return (g0 * inv_w, g1 * inv_w, (gu0 * du_de - g0 * dlogw) * inv_w, gp0 * inv_w,
            gb0 * inv_w, (gu1 * du_de - g1 * dlogw) * inv_w, gp1 * inv_w, gb1 * inv_w)


@njit(cache=True)
def table_dimensionless(ti, tp, tf, eps, phi, beta, f, df):
    """:func:`_eval_f` into arrays: ``f[0:2] = (f_r, f_t)``, ``df[ch, (eps, phi, beta)]``."""
    fr, ft, a, b, c, d, e, g = _eval_f(ti, tp, tf, eps, phi, beta)
    f[0] = fr
    f[1] = ft
    df[0, 0] = a
    df[0, 1] = b
    df[0, 2] = c
    df[1, 0] = d
    df[1, 1] = e
    df[1, 2] = g


@njit(cache=True)
def _eval_f4(ti, tp, tf, eps, phi, beta, gamma, out):
    """JFO mode: ``out[ch, 0] = f_ch`` (eccentric frame, per ``mu s L R^3 / c^2``) and
    ``out[ch, 1:5]`` its derivatives in ``(eps, phi, beta, gamma)``."""
    u = -math.log1p(-eps)
    spline4(tf, ti[0], ti[1], ti[2], ti[15], ti[4], ti[5], ti[6], ti[16], ti[7], u,
            phi - tp[2], beta, gamma, out)
    p = tp[1]
    one_m = 1.0 - eps * eps
    inv_w = 1.0 / (one_m * one_m) if p == 2.0 else one_m ** (-p)
    du_de = 1.0 / (1.0 - eps)
    dlogw = -2.0 * p * eps / one_m
    for ch in range(2):
        g = out[ch, 0]
        out[ch, 0] = g * inv_w
        out[ch, 1] = (out[ch, 1] * du_de - g * dlogw) * inv_w
        for k in range(2, 5):
            out[ch, k] *= inv_w


@njit(cache=True)
def table_dimensionless4(ti, tp, tf, eps, phi, beta, gamma, out):
    """:func:`_eval_f4` (JFO mode) into ``out`` (2, 5)."""
    _eval_f4(ti, tp, tf, eps, phi, beta, gamma, out)


@njit(cache=True)
def table_force(ti, tp, tf, x, y, vx, vy, omega, mu, radius, length, c):
    """Film force on the journal ``(Fx, Fy, status)`` [N] from the table.

    Journal centre ``(x, y)`` [m] and velocity ``(vx, vy)`` [m/s] relative to the bush, spin
    ``omega`` [rad/s], viscosity ``mu`` [Pa s], journal radius, bearing length and radial
    clearance [m]. ``status`` is :data:`STATUS_OUT_OF_RANGE` (forces 0) when
    ``eps >= eps_max``, :data:`STATUS_VELOCITY_RANGE` (forces 0) for a JFO table's state
    beyond its ``gamma`` axis.
    """
    eps, cp, sp, phi, vr, vt, a, b, s, cb, sb = _polar(x, y, vx, vy, omega, c, tp[4])
    if not eps < tp[0]:
        return 0.0, 0.0, STATUS_OUT_OF_RANGE
    jfo = ti[14] == MODE_JFO
    gamma = math.atan2(s, omega)
    if jfo and not gamma <= tp[5]:
        return 0.0, 0.0, STATUS_VELOCITY_RANGE
    if s == 0.0:
        return 0.0, 0.0, STATUS_OK
    if jfo:
        out = np.empty((2, 5))
        _eval_f4(ti, tp, tf, eps, phi, math.atan2(sb, cb), gamma, out)
        f0 = out[0, 0]
        f1 = out[1, 0]
    else:
        f0, f1, _, _, _, _, _, _ = _eval_f(ti, tp, tf, eps, phi, math.atan2(sb, cb))
    k0 = mu * length * radius * radius * radius / (c * c) * s
    fr = k0 * f0
    ft = k0 * f1
    return fr * cp - ft * sp, fr * sp + ft * cp, STATUS_OK


@njit(cache=True)
def table_force_jacobian(ti, tp, tf, x, y, vx, vy, omega, mu, radius, length, c, jac):
    """Force ``(Fx, Fy, status)`` [N] and ``jac[i, k] = dF_i/dq_k`` for
    ``q = (x, y, vx, vy)`` [N/m, N s/m], the analytic derivative of the interpolant.

    Below :data:`SMALL_ECCENTRICITY` the Jacobian is a central difference of
    :func:`table_force` (step ``1e-4 c``, and ``1e-4 c max(|omega|, 1)`` for velocities).
    At ``s = 0`` (the force is positively homogeneous in the squeeze vector, a cone) the
    derivative is the one along ``beta = 0``.
    """
    eps, cp, sp, phi, vr, vt, a, b, s, cb, sb = _polar(x, y, vx, vy, omega, c, tp[4])
    for i in range(2):
        for k in range(4):
            jac[i, k] = 0.0
    if not eps < tp[0]:
        return 0.0, 0.0, STATUS_OUT_OF_RANGE
    jfo = ti[14] == MODE_JFO
    gamma = math.atan2(s, omega)
    if jfo and not gamma <= tp[5]:
        return 0.0, 0.0, STATUS_VELOCITY_RANGE
    if eps < SMALL_ECCENTRICITY:
        h = 1e-4 * c
        hv = h * max(abs(omega), 1.0)
        for k in range(4):
            st = np.zeros(4)
            st[k] = h if k < 2 else hv
            fpx, fpy, s1 = table_force(ti, tp, tf, x + st[0], y + st[1], vx + st[2],
                                       vy + st[3], omega, mu, radius, length, c)
            fmx, fmy, s2 = table_force(ti, tp, tf, x - st[0], y - st[1], vx - st[2],
                                       vy - st[3], omega, mu, radius, length, c)
            jac[0, k] = (fpx - fmx) / (2.0 * st[k])
            jac[1, k] = (fpy - fmy) / (2.0 * st[k])
        fx, fy, status = table_force(ti, tp, tf, x, y, vx, vy, omega, mu, radius, length, c)
        return fx, fy, status
    k0 = mu * length * radius * radius * radius / (c * c)
    r = eps * c
    # derivatives of the polar quantities w.r.t. q = (x, y, vx, vy)
    d_eps = np.array([cp / c, sp / c, 0.0, 0.0])
    d_phi = np.array([-sp / r, cp / r, 0.0, 0.0])
    d_vr = np.array([vt * d_phi[0], vt * d_phi[1], cp, sp])
    d_vt = np.array([-vr * d_phi[0], -vr * d_phi[1], -sp, cp])
    f = np.empty(2)
    df = np.empty((2, 4))  # d/d(eps, phi, beta, gamma); gamma only in JFO mode
    if jfo:
        out = np.empty((2, 5))
        _eval_f4(ti, tp, tf, eps, phi, math.atan2(sb, cb), gamma, out)
        for ch in range(2):
            f[ch] = out[ch, 0]
            for j in range(4):
                df[ch, j] = out[ch, 1 + j]
        # d(gamma) = omega ds / (s^2 + omega^2) (the spin is not a state variable)
        g_ds = omega / (s * s + omega * omega) if s > 0.0 or omega != 0.0 else 0.0
    else:
        df3 = np.empty((2, 3))
        table_dimensionless(ti, tp, tf, eps, phi, math.atan2(sb, cb), f, df3)
        for ch in range(2):
            for j in range(3):
                df[ch, j] = df3[ch, j]
            df[ch, 3] = 0.0
        g_ds = 0.0
    fr = k0 * s * f[0]
    ft = k0 * s * f[1]
    for k in range(4):
        da = tp[4] * omega * d_eps[k] - 2.0 * d_vt[k] / c
        db = 2.0 * d_vr[k] / c
        ds = cb * da + sb * db
        s_dbeta = cb * db - sb * da  # s * d(beta)
        s_dgamma = s * g_ds * ds
        dfr = k0 * (ds * f[0] + s * (df[0, 0] * d_eps[k] + df[0, 1] * d_phi[k])
                    + df[0, 2] * s_dbeta + df[0, 3] * s_dgamma)
        dft = k0 * (ds * f[1] + s * (df[1, 0] * d_eps[k] + df[1, 1] * d_phi[k])
                    + df[1, 2] * s_dbeta + df[1, 3] * s_dgamma)
        jac[0, k] = dfr * cp - dft * sp + (-fr * sp - ft * cp) * d_phi[k]
        jac[1, k] = dfr * sp + dft * cp + (fr * cp - ft * sp) * d_phi[k]
    return fr * cp - ft * sp, fr * sp + ft * cp, STATUS_OK


@njit(cache=True)
def table_steady(ti, tp, tf, eps, phi, out):
    """Steady-film channels at ``(eps, phi)`` (no squeeze, per unit spin), unweighted:
    ``out[ch]``; returns the status (out of range: ``eps >= eps_max``)."""
    if not eps < tp[0] or eps < 0.0:
        for ch in range(ti[10]):
            out[ch] = 0.0
        return STATUS_OUT_OF_RANGE
    u = -math.log1p(-eps)
    spline2(tf, ti[8], ti[9], ti[10], ti[11], ti[12], ti[13], u, phi - tp[2], out)
    inv_w = (1.0 - eps * eps) ** (-tp[1])
    for ch in range(ti[10]):
        out[ch] *= inv_w
    return STATUS_OK
