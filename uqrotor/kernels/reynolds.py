"""Finite-length Reynolds equation: assembly, projected red-black SOR, force integration.

Pure numba kernels: float64 arrays and scalars in SI units, no Python objects, never raise.
The Python layer (:mod:`uqrotor.physics.bearing.reynolds`) validates inputs, builds the grid,
the Dirichlet mask and the trigonometric tables, and interprets the returned status.

Equation (bush at rest, journal surface speed ``omega R``, global frame of
``docs/design/frames.md``; ``theta`` from +x in the rotation sense, ``z`` from the mid-plane)::

    1/R^2 d/dtheta(G dp/dtheta) + d/dz(G dp/dz) = omega/2 dh/dtheta + dh/dt,   G = h^3/(12 mu)

    h(theta, z) = c + dh(theta, z) - (x + tx z) cos(theta) - (y + ty z) sin(theta)

Discretisation: conservative second-order finite volumes on the uniform node grid
``theta_i = theta0 + i dtheta`` (periodic, ``i = 0..m-1``) and ``z_j = -L/2 + j dz``
(``j = 0..n-1``; rows 0 and n-1 are the bearing ends, always Dirichlet). Face film thickness
is evaluated exactly at the face from the journal position (plus the mean of ``dh``); face
viscosity is the mean of the two nodes. The Couette term uses face thicknesses,
``(h_e - h_w)/dtheta``, so the discrete flow balance is exact.

Cavitation (``cav_mode``): 0 = none (full Sommerfeld, negative gauge pressures allowed),
1 = Swift-Stieber / Reynolds condition by projection ``p = max(p, p_cav)`` inside the SOR sweep
(Christopherson's method: the free boundary then satisfies p = dp/dn = 0 to grid accuracy).

Speed: every node's update is ``p_GS = cE p_E + cW p_W + cN p_N + cS p_S - b`` with the five
coefficients pre-divided by the diagonal; Dirichlet nodes carry ``c* = 0, b = -p_fixed`` so the
sweep has no branch on the mask. A cold start begins from the short-bearing (Ocvirk) pressure
profile of the same film, scaled for the finite length, which halves the sweep count.

Stopping rule (``tol``): the estimated error of the field, largest SOR update / (1 - rho) with
rho the contraction measured from successive updates, relative to the largest pressure, AND the
force change between sweeps / (1 - rho) relative to the force, both below ``tol``; the error
estimate keeps fine grids (rho near 1) from stopping early. The
relative residual ``||D (P(p_GS) - p)|| / ||D b||`` over free nodes is computed once at the end
and returned with the sweep count, so a caller can judge (and tests check) what it got.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "GEO_SIZE",
    "STATE_SIZE",
    "OPTS_SIZE",
    "STATUS_CONVERGED",
    "STATUS_MAX_ITER",
    "STATUS_CONTACT",
    "trig_tables",
    "viscosity_factors",
    "film_thickness",
    "assemble",
    "sor_solve",
    "integrate_force",
    "axial_weights",
    "residual_norm",
    "film_force",
    "film_perturbations",
    "striated_fill",
]

# Packed argument layouts (kept stable: the transient kernels call film_force directly).
#   geo   = [clearance, radius, length, theta0, p_cav]
#   state = [x, y, tilt_x, tilt_y, vx, vy, vtilt_x, vtilt_y, omega]
#   opts  = [cav_mode, omega_sor, tol, max_iter, cold_start, symmetric, residual]
GEO_SIZE = 5
STATE_SIZE = 9
OPTS_SIZE = 7

STATUS_CONVERGED = 0
STATUS_MAX_ITER = 1
STATUS_CONTACT = 2


@njit(cache=True)
def trig_tables(m, theta0):
    """``(6, m)`` table: cos, sin at nodes, at east faces and at west faces."""
    dtheta = 2.0 * math.pi / m
    t = np.empty((6, m))
    for i in range(m):
        th = theta0 + i * dtheta
        t[0, i] = math.cos(th)
        t[1, i] = math.sin(th)
        t[2, i] = math.cos(th + 0.5 * dtheta)
        t[3, i] = math.sin(th + 0.5 * dtheta)
        t[4, i] = math.cos(th - 0.5 * dtheta)
        t[5, i] = math.sin(th - 0.5 * dtheta)
    return t


@njit(cache=True)
def film_thickness(geo, state, dh, trig):
    """Film thickness at the nodes, shape (m, n) [m]."""
    m, n = dh.shape
    c, length = geo[0], geo[2]
    x, y, tx, ty = state[0], state[1], state[2], state[3]
    dz = length / (n - 1)
    h = np.empty((m, n))
    for i in range(m):
        ct = trig[0, i]
        st = trig[1, i]
        for j in range(n):
            z = -0.5 * length + j * dz
            h[i, j] = c + dh[i, j] - (x + tx * z) * ct - (y + ty * z) * st
    return h


@njit(cache=True)
def viscosity_factors(mu, geo):
    """Face factors ``(2, m, n)``: ``1 / (12 mu_face)`` over the squared spacing (east, north).

    Computed once per viscosity field, so assembly has no divisions.
    """
    m, n = mu.shape
    radius, length = geo[1], geo[2]
    dtheta = 2.0 * math.pi / m
    dz = length / (n - 1)
    inv_t2 = 1.0 / (radius * radius * dtheta * dtheta)
    inv_z2 = 1.0 / (dz * dz)
    f = np.zeros((2, m, n))
    for i in range(m):
        ip = i + 1 if i < m - 1 else 0
        for j in range(n):
            f[0, i, j] = inv_t2 / (6.0 * (mu[i, j] + mu[ip, j]))
            if j < n - 1:
                f[1, i, j] = inv_z2 / (6.0 * (mu[i, j] + mu[i, j + 1]))
    return f


@njit(cache=True)
def assemble(geo, state, dh, mfac, trig, ge, gn, rhs, jh):
    """Fill face conductances and the right-hand side of rows ``j < jh``; return min film.

    ``ge[i, j]`` couples node (i, j) with (i+1, j) (east face, periodic); ``gn[i, j]`` couples
    (i, j) with (i, j+1) (north face, j < n-1). Both already divided by the squared spacing
    (``mfac`` from :func:`viscosity_factors`), so the discrete equation at a free node is::

        ge[i] (p[i+1]-p[i]) - ge[i-1] (p[i]-p[i-1]) + gn[j] (p[j+1]-p[j]) - gn[j-1] (p[j]-p[j-1])
            = rhs

    ``jh < n`` assembles only the half of a mid-plane-symmetric problem (the minimum film of
    the other half is the same).
    """
    m, n = dh.shape
    c, length = geo[0], geo[2]
    x, y, tx, ty = state[0], state[1], state[2], state[3]
    vx, vy, vtx, vty, omega = state[4], state[5], state[6], state[7], state[8]
    dtheta = 2.0 * math.pi / m
    dz = length / (n - 1)
    half_omega_dt = 0.5 * omega / dtheta
    hmin = 1e300
    for i in range(m):
        ip = i + 1 if i < m - 1 else 0
        im = i - 1 if i > 0 else m - 1
        ct, st = trig[0, i], trig[1, i]
        cte, ste = trig[2, i], trig[3, i]
        ctw, stw = trig[4, i], trig[5, i]
        for j in range(jh):
            z = -0.5 * length + j * dz
            xj = x + tx * z
            yj = y + ty * z
            h_node = c + dh[i, j] - xj * ct - yj * st
            hmin = min(hmin, h_node)
            h_e = c + 0.5 * (dh[i, j] + dh[ip, j]) - xj * cte - yj * ste
            h_w = c + 0.5 * (dh[i, j] + dh[im, j]) - xj * ctw - yj * stw
            ge[i, j] = h_e * h_e * h_e * mfac[0, i, j]
            if j < n - 1:
                zn = z + 0.5 * dz
                h_n = (c + 0.5 * (dh[i, j] + dh[i, j + 1]) - (x + tx * zn) * ct
                       - (y + ty * zn) * st)
                gn[i, j] = h_n * h_n * h_n * mfac[1, i, j]
            else:
                gn[i, j] = 0.0
            dhdt = -(vx + vtx * z) * ct - (vy + vty * z) * st
            rhs[i, j] = half_omega_dt * (h_e - h_w) + dhdt
    return hmin


@njit(cache=True)
def _coefficients(ge, gn, rhs, fixed, pfix, coef, jh):
    """Pre-divided stencil ``coef[0:4] = cE, cW, cN, cS``, ``coef[4] = b``, ``coef[5] = D``
    on rows ``j < jh``.

    Fixed nodes get ``c* = 0`` and ``b = -pfix`` so the sweep leaves them at ``pfix``.
    """
    m, n = ge.shape
    for i in range(m):
        im = i - 1 if i > 0 else m - 1
        for j in range(jh):
            if not fixed[i, j] and 0 < j < n - 1:
                ce = ge[i, j]
                cw = ge[im, j]
                cn = gn[i, j]
                cs = gn[i, j - 1]
                d = ce + cw + cn + cs
                inv = 1.0 / d
                coef[0, i, j] = ce * inv
                coef[1, i, j] = cw * inv
                coef[2, i, j] = cn * inv
                coef[3, i, j] = cs * inv
                coef[4, i, j] = rhs[i, j] * inv
                coef[5, i, j] = d
            else:
                coef[0, i, j] = 0.0
                coef[1, i, j] = 0.0
                coef[2, i, j] = 0.0
                coef[3, i, j] = 0.0
                coef[4, i, j] = -pfix[i, j]
                coef[5, i, j] = 0.0


@njit(cache=True)
def _fold_symmetric(coef):
    """Turn the stencil into the half-length problem with a symmetry (Neumann) mid-plane.

    The last swept row couples to its own mirror image: with ``n`` even the north neighbour of
    ``j = n/2 - 1`` is its mirror (``p_N = p``), so ``cN`` moves to the diagonal; with ``n`` odd
    the middle row's north neighbour mirrors its south one (``cS += cN``). Without this fold
    the lagged mirror value under-relaxes the mid-plane row and doubles the sweep count.
    """
    m = coef.shape[1]
    n = coef.shape[2]
    for i in range(m):
        if n % 2 == 0:
            j = n // 2 - 1
            if coef[5, i, j] != 0.0:
                f = 1.0 / (1.0 - coef[2, i, j])
                coef[0, i, j] *= f
                coef[1, i, j] *= f
                coef[3, i, j] *= f
                coef[4, i, j] *= f
                coef[2, i, j] = 0.0
                coef[5, i, j] *= 1.0 / f
        else:
            j = (n - 1) // 2
            if coef[5, i, j] != 0.0:
                coef[3, i, j] += coef[2, i, j]
                coef[2, i, j] = 0.0


@njit(cache=True)
def axial_weights(n, dz):
    """Composite Simpson weights on ``n`` equally spaced axial nodes (3/8 rule on the last
    three intervals when ``n - 1`` is odd): exact for the parabolic axial pressure profile,
    so the force carries only the discretisation error of the pressure itself."""
    w = np.zeros(n)
    k = n - 1
    if k % 2 == 1:
        last = k - 3
        for j in (0, 1, 2, 3):
            w[last + j] += (3.0 / 8.0) * dz * (1.0 if j in (0, 3) else 3.0)
    else:
        last = k
    for j in range(0, last, 2):
        w[j] += dz / 3.0
        w[j + 1] += 4.0 * dz / 3.0
        w[j + 2] += dz / 3.0
    return w


@njit(cache=True)
def integrate_force(p, geo, trig):
    """Film force and moment on the journal from a pressure field.

    Returns ``(Fx, Fy, Mx, My)`` [N, N m]: ``F = -int p (cos, sin) R dtheta dz`` (periodic
    trapezoid in theta, spectrally accurate; composite Simpson in z) and ``M = int r x dF``
    about the mid-plane bush centre.
    """
    m, n = p.shape
    radius, length = geo[1], geo[2]
    dtheta = 2.0 * math.pi / m
    dz = length / (n - 1)
    wz = axial_weights(n, dz)
    fx = 0.0
    fy = 0.0
    mx = 0.0
    my = 0.0
    for j in range(n):
        w = wz[j]
        z = -0.5 * length + j * dz
        sx = 0.0
        sy = 0.0
        for i in range(m):
            sx += p[i, j] * trig[0, i]
            sy += p[i, j] * trig[1, i]
        fx -= w * sx
        fy -= w * sy
        mx += w * z * sy
        my -= w * z * sx
    a = radius * dtheta
    return fx * a, fy * a, mx * a, my * a


@njit(cache=True)
def _half_height(n, sym):
    """Rows swept: all ``n``, or the half ``j < jh`` of a mid-plane-symmetric problem."""
    if not sym:
        return n
    return n // 2 if n % 2 == 0 else (n + 1) // 2


@njit(cache=True)
def _split(p, coef, pc, cc, jh):
    """Checkerboard split along the circumference: node (i, j) of colour ``(i + j) % 2`` goes
    to ``[colour, j, i // 2]``, so each colour of an axial row is one contiguous run of about
    ``m / 2`` nodes. Coefficients are copied for the swept rows ``j < jh`` only.
    """
    m, n = p.shape
    for j in range(n):
        for i in range(m):
            c = (i + j) % 2
            pc[c, j, i // 2] = p[i, j]
            if j < jh:
                for q in range(5):
                    cc[c, q, j, i // 2] = coef[q, i, j]


@njit(cache=True)
def _unsplit(pc, p, jh):
    m, n = p.shape
    for i in range(m):
        for j in range(jh):
            p[i, j] = pc[(i + j) % 2, j, i // 2]
        for j in range(jh, n):  # mirror image (only when jh < n, i.e. symmetric)
            jm = n - 1 - j
            p[i, j] = pc[(i + jm) % 2, jm, i // 2]


@njit(cache=True, fastmath=True)
def _update(pc, cc, c, j, l, pe, pw, project, p_cav, omega_sor):
    """SOR update of node ``[c, j, l]`` given its east and west neighbour values."""
    o = 1 - c
    pg = (cc[c, 0, j, l] * pe + cc[c, 1, j, l] * pw + cc[c, 2, j, l] * pc[o, j + 1, l]
          + cc[c, 3, j, l] * pc[o, j - 1, l] - cc[c, 4, j, l])
    old = pc[c, j, l]
    new = old + omega_sor * (pg - old)
    if project:
        new = max(new, p_cav)
    pc[c, j, l] = new
    return abs(new - old), abs(new)


@njit(cache=True, fastmath=True)
def _seam_update(pc, cc, c, j, l, s, m, project, p_cav, omega_sor):
    """Update of a row's first or last node: neighbours looked up across the periodic seam."""
    i = 2 * l + s
    ie = i + 1 if i < m - 1 else 0
    iw = i - 1 if i > 0 else m - 1
    return _update(pc, cc, c, j, l, pc[(ie + j) % 2, j, ie // 2],
                   pc[(iw + j) % 2, j, iw // 2], project, p_cav, omega_sor)


@njit(cache=True, fastmath=True)
def _sweep(pc, cc, c, project, p_cav, omega_sor, jh, m):
    """Update every node of colour ``c`` in the free rows ``1 <= j < min(jh, n-1)``.

    Row j of colour c holds the nodes ``i = 2 l + s``, ``s = (c + j) % 2``: north/south
    neighbours (i, j+-1) are the other colour at the same l, east/west (i+-1, j) the other
    colour at ``l + s`` and ``l - 1 + s`` -- a contiguous inner loop. The first and last node
    of a row look their neighbours up across the periodic seam (where, with odd ``m``, they
    have the same colour). Returns ``(max |update|, max |p|)``.
    """
    n = pc.shape[1]
    o = 1 - c
    dmax = 0.0
    pmax = 0.0
    for j in range(1, min(jh, n - 1)):
        s = (c + j) % 2
        nl = (m - s + 1) // 2
        x = pc[c, j]
        y = pc[o, j]
        yn = pc[o, j + 1]
        ys = pc[o, j - 1]
        ce = cc[c, 0, j]
        cw = cc[c, 1, j]
        cn = cc[c, 2, j]
        cs = cc[c, 3, j]
        b = cc[c, 4, j]
        for l in range(1, nl - 1):
            pg = ce[l] * y[l + s] + cw[l] * y[l - 1 + s] + cn[l] * yn[l] + cs[l] * ys[l] - b[l]
            old = x[l]
            new = old + omega_sor * (pg - old)
            if project:
                new = max(new, p_cav)
            x[l] = new
            dmax = max(dmax, abs(new - old))
            pmax = max(pmax, abs(new))
        d, a = _seam_update(pc, cc, c, j, 0, s, m, project, p_cav, omega_sor)
        dmax = max(dmax, d)
        pmax = max(pmax, a)
        if nl > 1:
            d, a = _seam_update(pc, cc, c, j, nl - 1, s, m, project, p_cav, omega_sor)
            dmax = max(dmax, d)
            pmax = max(pmax, a)
    return dmax, pmax


@njit(cache=True)
def _force_sums(pc, trig, jh):
    """Unscaled force sums of the swept rows of the split field, and ``sum |p|`` (for the
    stopping rule only)."""
    n = pc.shape[1]
    m = trig.shape[1]
    sx = 0.0
    sy = 0.0
    sabs = 0.0
    for j in range(1, min(jh, n - 1)):
        for i in range(m):
            v = pc[(i + j) % 2, j, i // 2]
            sx += v * trig[0, i]
            sy += v * trig[1, i]
            sabs += abs(v)
    return sx, sy, sabs


@njit(cache=True)
def sor_solve(p, coef, project, p_cav, omega_sor, tol, max_iter, trig, sym):
    """Red-black (projected) SOR on the pre-divided stencil; ``p`` is updated in place.

    The field and stencil are split by colour (checkerboard, along the circumference) so each
    half sweep runs over contiguous rows of about m/2 nodes. ``sym`` (0/1): sweep half the
    length (coefficients already folded by :func:`_fold_symmetric`) and mirror at the end.
    Returns ``(iterations, status)``: status 0 if the stopping rule was met (estimated error
    ``update / (1 - rho) <= tol * max|p|`` and force change ``/ (1 - rho) <= tol * |F|``, rho
    the measured contraction per sweep), 1 if ``max_iter`` was reached.
    """
    m, n = p.shape
    mh = (m + 1) // 2
    pc = np.empty((2, n, mh))
    cc = np.empty((2, 5, n, mh))
    jh = _half_height(n, sym)
    _split(p, coef, pc, cc, jh)
    fx_old = np.inf
    fy_old = np.inf
    d_old = np.inf
    it = 0
    status = STATUS_MAX_ITER
    while it < max_iter:
        it += 1
        d1, p1 = _sweep(pc, cc, 0, project, p_cav, omega_sor, jh, m)
        d2, p2 = _sweep(pc, cc, 1, project, p_cav, omega_sor, jh, m)
        dmax = max(d1, d2)
        pmax = max(p1, p2)
        # error estimate of a linearly converging iteration: |e| <= |update| / (1 - rho), with
        # the contraction rho measured from successive updates (clamped: early sweeps and
        # changes of the cavitated set make it noisy)
        rho = dmax / d_old if d_old > 0.0 else 0.0
        rho = min(max(rho, 0.0), 0.99)
        d_old = dmax
        amplify = 1.0 / (1.0 - rho)
        if dmax * amplify <= tol * pmax:
            fx, fy, sabs = _force_sums(pc, trig, jh)
            # the force scale must not vanish for fields with no net force (tilt perturbations
            # are antisymmetric in z): floor it at a tenth of sum |p| (a hydrodynamic film
            # carries 0.3-0.6 of it as net force, so the floor is inactive there)
            fscale = max(math.sqrt(fx * fx + fy * fy), 0.1 * sabs)
            dfm = math.sqrt((fx - fx_old) ** 2 + (fy - fy_old) ** 2)
            fx_old = fx
            fy_old = fy
            if dfm * amplify <= tol * fscale or pmax == 0.0:
                status = STATUS_CONVERGED
                break
    _unsplit(pc, p, jh)
    return it, status


@njit(cache=True)
def residual_norm(p, coef, project, p_cav, jh):
    """Relative projected residual ``||D (P(p_GS) - p)|| / ||D b||`` over free nodes, rows
    ``j < jh`` (all rows, or the swept half of a symmetric problem).

    ``P`` is the projection onto ``p >= p_cav`` (identity when ``project`` is 0). Returns 0
    when the right-hand side vanishes and the field is already the solution.
    """
    m, n = p.shape
    r2 = 0.0
    f2 = 0.0
    for i in range(m):
        ip = i + 1 if i < m - 1 else 0
        im = i - 1 if i > 0 else m - 1
        for j in range(1, min(jh, n - 1)):
            d = coef[5, i, j]
            if d == 0.0:
                continue
            pg = (coef[0, i, j] * p[ip, j] + coef[1, i, j] * p[im, j]
                  + coef[2, i, j] * p[i, j + 1] + coef[3, i, j] * p[i, j - 1] - coef[4, i, j])
            if project and pg < p_cav:
                pg = p_cav
            r = d * (pg - p[i, j])
            r2 += r * r
            b = d * coef[4, i, j]
            f2 += b * b
    if f2 == 0.0:
        return math.sqrt(r2)
    return math.sqrt(r2 / f2)


@njit(cache=True)
def _cold_start(p, fixed, pfix, geo, state, dh, mu, trig, rhs, cav_mode, jh):
    """Short-bearing pressure of the same film, scaled by ``1 / (1 + 2 (L/D)^2)``."""
    m, n = p.shape
    c, radius, length, p_cav = geo[0], geo[1], geo[2], geo[4]
    x, y, tx, ty = state[0], state[1], state[2], state[3]
    dz = length / (n - 1)
    ld = length / (2.0 * radius)
    scale = 1.0 / (1.0 + 2.0 * ld * ld)
    for i in range(m):
        ct, st = trig[0, i], trig[1, i]
        for j in range(n):
            if fixed[i, j] or j >= jh:  # rows >= jh: mirror half, set at the end of the solve
                p[i, j] = pfix[i, j]
            else:
                z = -0.5 * length + j * dz
                hh = c + dh[i, j] - (x + tx * z) * ct - (y + ty * z) * st
                v = scale * 6.0 * mu[i, j] * rhs[i, j] * (z * z - 0.25 * length * length) / (
                    hh * hh * hh)
                if cav_mode == 1 and v < p_cav:
                    v = p_cav
                p[i, j] = v


@njit(cache=True)
def film_force(p, fixed, pfix, dh, mu, mfac, geo, state, opts, trig, work):
    """Solve the Reynolds equation for one journal state and integrate the film force.

    Parameters
    ----------
    p : (m, n) float64, pressure [Pa]; warm start in (ignored if ``opts[4]`` is 1), solution out.
    fixed : (m, n) uint8, 1 at Dirichlet nodes (rows 0 and n-1 must be fixed).
    pfix : (m, n) float64, Dirichlet pressures [Pa] (ambient at the ends, supply in grooves).
    dh : (m, n) float64, additional film thickness [m] (profile, deformation); zeros if none.
    mu : (m, n) float64, viscosity field [Pa s].
    mfac : (2, m, n) float64, :func:`viscosity_factors` of ``mu``.
    geo : float64[5], ``[clearance, radius, length, theta0, p_cav]`` [m, m, m, rad, Pa].
    state : float64[9], ``[x, y, tilt_x, tilt_y, vx, vy, vtilt_x, vtilt_y, omega]``
        [m, m, rad, rad, m/s, m/s, rad/s, rad/s, rad/s].
    opts : float64[7], ``[cav_mode, omega_sor, tol, max_iter, cold_start, symmetric,
        residual]``; ``symmetric`` = 1 only if fixed, pfix, dh, mu and the state are symmetric
        in z; ``residual`` = 0 skips the final residual (returned as NaN; the fast force path
        of time stepping, which judges convergence by the stopping rule's status alone).
    trig : (6, m) float64 from :func:`trig_tables`.
    work : (9, m, n) float64 scratch (conductances, rhs and stencil).

    Returns
    -------
    (Fx, Fy, Mx, My, iterations, residual, status, h_min) : film force [N] and moment [N m] on
    the journal, SOR sweeps, final relative residual, status (0 converged, 1 max_iter reached,
    2 contact: the film thickness is <= 0 somewhere, forces NaN) and minimum film [m].
    """
    ge = work[0]
    gn = work[1]
    rhs = work[2]
    coef = work[3:9]
    m, n = p.shape
    sym = int(opts[5])
    jh = _half_height(n, sym)
    hmin = assemble(geo, state, dh, mfac, trig, ge, gn, rhs, jh)
    if not hmin > 0.0:
        nan = np.nan
        return nan, nan, nan, nan, 0, nan, STATUS_CONTACT, hmin
    cav_mode = int(opts[0])
    project = 1 if cav_mode == 1 else 0
    _coefficients(ge, gn, rhs, fixed, pfix, coef, jh)
    if sym:
        _fold_symmetric(coef)
    if opts[4] != 0.0:
        _cold_start(p, fixed, pfix, geo, state, dh, mu, trig, rhs, cav_mode, jh)
    it, status = sor_solve(p, coef, project, geo[4], opts[1], opts[2], int(opts[3]), trig,
                           sym)
    res = residual_norm(p, coef, project, geo[4], jh) if opts[6] != 0.0 else np.nan
    fx, fy, mx, my = integrate_force(p, geo, trig)
    return fx, fy, mx, my, it, res, status, hmin


@njit(cache=True)
def striated_fill(cav, h):
    """Fill fraction of the gap, ``h_rupture / h`` in cavitated nodes (1 elsewhere).

    Along each axial row, walking around the circumference in the rotation sense from a
    full-film node, the Couette flow ``U h_r / 2`` that leaves the last full-film node
    (thickness ``h_r``) is carried on as a striated film: fill ``min(h_r / h, 1)``. Rows that
    are all full or all cavitated get 1.
    """
    m, n = h.shape
    fill = np.ones((m, n))
    for j in range(n):
        start = -1
        n_cav = 0
        for i in range(m):
            if cav[i, j]:
                n_cav += 1
            elif start < 0:
                start = i
        if n_cav == 0 or start < 0:
            continue
        h_r = h[start, j]
        for k in range(1, m + 1):
            i = (start + k) % m
            if cav[i, j]:
                fill[i, j] = min(h_r / h[i, j], 1.0)
            else:
                h_r = h[i, j]
    return fill


@njit(cache=True)
def film_perturbations(p, fixed, dh, mfac, geo, state, opts, trig, n_pert, out_dp):
    """Linearised Reynolds equation: pressure perturbations for the dynamic coefficients.

    With the active (uncavitated) set of the converged field ``p`` frozen, solves
    ``A dp_k = d(rhs)/dq_k - (dA/dq_k) p`` for the perturbation variables
    ``q = [x, y, vx, vy, tilt_x, tilt_y, vtilt_x, vtilt_y][:n_pert]`` with ``dp = 0`` at fixed
    and cavitated nodes. Under the Reynolds condition the free boundary carries p = dp/dn = 0,
    so freezing it is exact to first order: the result is the derivative of the discrete solution.

    Returns ``derivs`` (n_pert, 4): ``dF/dq_k = (dFx, dFy, dMx, dMy)``, and the per-solve
    iterations, residuals and statuses (arrays of length n_pert). ``out_dp`` (n_pert, m, n)
    receives the perturbation fields.
    """
    m, n = p.shape
    c, length, p_cav = geo[0], geo[2], geo[4]
    x, y, tx, ty = state[0], state[1], state[2], state[3]
    omega = state[8]
    cav_mode = int(opts[0])
    dtheta = 2.0 * math.pi / m
    dz = length / (n - 1)
    ge = np.empty((m, n))
    gn = np.zeros((m, n))
    rhs0 = np.empty((m, n))
    assemble(geo, state, dh, mfac, trig, ge, gn, rhs0, n)
    frozen = np.empty((m, n), dtype=np.uint8)
    scale = 0.0
    for i in range(m):
        for j in range(n):
            a = abs(p[i, j])
            if a > scale:
                scale = a
    thresh = p_cav + 1e-12 * scale
    for i in range(m):
        for j in range(n):
            active = (cav_mode != 1) or (p[i, j] > thresh)
            frozen[i, j] = 0 if (not fixed[i, j] and active) else 1
    zero = np.zeros((m, n))
    derivs = np.zeros((n_pert, 4))
    iters = np.zeros(n_pert, dtype=np.int64)
    resid = np.zeros(n_pert)
    status = np.zeros(n_pert, dtype=np.int64)
    dge = np.empty((m, n))
    dgn = np.zeros((m, n))
    drhs = np.empty((m, n))
    coef = np.empty((6, m, n))
    for k in range(n_pert):
        # k: 0 x, 1 y, 2 vx, 3 vy, 4 tilt_x, 5 tilt_y, 6 vtilt_x, 7 vtilt_y
        for i in range(m):
            ct, st = trig[0, i], trig[1, i]
            cte, ste = trig[2, i], trig[3, i]
            ctw, stw = trig[4, i], trig[5, i]
            ip = i + 1 if i < m - 1 else 0
            for j in range(n):
                z = -0.5 * length + j * dz
                zn = z + 0.5 * dz
                if k == 0 or k == 4:
                    zz = 1.0 if k == 0 else z
                    zzn = 1.0 if k == 0 else zn
                    dhe, dhw, dhn = -zz * cte, -zz * ctw, -zzn * ct
                elif k == 1 or k == 5:
                    zz = 1.0 if k == 1 else z
                    zzn = 1.0 if k == 1 else zn
                    dhe, dhw, dhn = -zz * ste, -zz * stw, -zzn * st
                else:
                    dhe, dhw, dhn = 0.0, 0.0, 0.0
                xj = x + tx * z
                yj = y + ty * z
                h_e = c + 0.5 * (dh[i, j] + dh[ip, j]) - xj * cte - yj * ste
                dge[i, j] = 3.0 * h_e * h_e * dhe * mfac[0, i, j]
                if j < n - 1:
                    h_n = (c + 0.5 * (dh[i, j] + dh[i, j + 1]) - (x + tx * zn) * ct
                           - (y + ty * zn) * st)
                    dgn[i, j] = 3.0 * h_n * h_n * dhn * mfac[1, i, j]
                if k == 2:
                    dsq = -ct
                elif k == 3:
                    dsq = -st
                elif k == 6:
                    dsq = -z * ct
                elif k == 7:
                    dsq = -z * st
                else:
                    dsq = 0.0
                drhs[i, j] = 0.5 * omega * (dhe - dhw) / dtheta + dsq
        # rhs_k = d(rhs)/dq - (dA/dq) p   on free nodes
        for i in range(m):
            ip = i + 1 if i < m - 1 else 0
            im = i - 1 if i > 0 else m - 1
            for j in range(n):
                if frozen[i, j]:
                    continue
                ap = dge[i, j] * (p[ip, j] - p[i, j]) - dge[im, j] * (p[i, j] - p[im, j])
                if j < n - 1:
                    ap += dgn[i, j] * (p[i, j + 1] - p[i, j])
                if j > 0:
                    ap -= dgn[i, j - 1] * (p[i, j] - p[i, j - 1])
                drhs[i, j] = drhs[i, j] - ap
        _coefficients(ge, gn, drhs, frozen, zero, coef, n)
        sym = int(opts[5]) if k < 4 else 0  # tilt perturbations are antisymmetric
        if sym:
            _fold_symmetric(coef)
        dp = out_dp[k]
        for i in range(m):
            for j in range(n):
                dp[i, j] = 0.0
        it, st_k = sor_solve(dp, coef, 0, 0.0, opts[1], opts[2], int(opts[3]), trig, sym)
        iters[k] = it
        status[k] = st_k
        resid[k] = residual_norm(dp, coef, 0, 0.0, n)
        fx, fy, mx, my = integrate_force(dp, geo, trig)
        derivs[k, 0] = fx
        derivs[k, 1] = fy
        derivs[k, 2] = mx
        derivs[k, 3] = my
    return derivs, iters, resid, status
