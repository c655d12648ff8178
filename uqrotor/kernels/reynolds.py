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
sweep has no branch on the mask. Field and stencil live in a colour-split layout with ghost
slots (see "colour-split layout" below): each half sweep is a set of contiguous, branch-free
inner loops. The stencil is assembled row by row straight into that layout. A cold start
begins from the short-bearing (Ocvirk) pressure profile of the same film, scaled for the finite
length, which halves the sweep count.

Stopping rule (``tol``), in 2-norms over the swept nodes: the estimated error of the field,
``||update|| / (1 - rho)`` with rho the contraction per sweep measured from successive updates,
relative to ``||p||``, AND the force change between sweeps ``/ (1 - rho)`` relative to the
force, both below ``tol``; the error estimate keeps fine grids (rho near 1) from stopping
early. (2-norms rather than maxima: sum reductions vectorise, max chains serialise the sweep.)
The relative residual ``||D (P(p_GS) - p)|| / ||D b||`` over free nodes is computed once at the
end (unless the caller skips it) and returned with the sweep count, so a caller can judge (and
tests check) what it got.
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
    "integrate_force",
    "axial_weights",
    "film_force",
    "work_size",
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
def _assemble_row(geo, state, dh, mfac, trig, j, ge, gn, rhs):
    """Face conductances and right-hand side of axial row ``j`` (1-D buffers of length m);
    returns the row's minimum film thickness.

    ``ge[i]`` couples node (i, j) with (i+1, j) (east face, periodic), ``gn[i]`` couples
    (i, j) with (i, j+1) (north face; 0 on the last row); both already divided by the squared
    spacing (``mfac`` from :func:`viscosity_factors`). The west face of node i is the east face
    of node i-1, so ``rhs[i] = omega/(2 dtheta) (h_e[i] - h_e[i-1]) + dh/dt``: the discrete
    Couette flow balance is exact.
    """
    m, n = dh.shape
    c, length = geo[0], geo[2]
    x, y, tx, ty = state[0], state[1], state[2], state[3]
    vx, vy, vtx, vty, omega = state[4], state[5], state[6], state[7], state[8]
    dtheta = 2.0 * math.pi / m
    dz = length / (n - 1)
    z = -0.5 * length + j * dz
    zn = z + 0.5 * dz
    xj = x + tx * z
    yj = y + ty * z
    xn = x + tx * zn
    yn = y + ty * zn
    vxj = vx + vtx * z
    vyj = vy + vty * z
    half_omega_dt = 0.5 * omega / dtheta
    hmin = 1e300
    # east-face film of node m-1 first: it is the west face of node 0
    h_prev = c + 0.5 * (dh[m - 1, j] + dh[0, j]) - xj * trig[2, m - 1] - yj * trig[3, m - 1]
    for i in range(m):
        ip = i + 1 if i < m - 1 else 0
        ct, st = trig[0, i], trig[1, i]
        hmin = min(hmin, c + dh[i, j] - xj * ct - yj * st)
        h_e = c + 0.5 * (dh[i, j] + dh[ip, j]) - xj * trig[2, i] - yj * trig[3, i]
        ge[i] = h_e * h_e * h_e * mfac[0, i, j]
        if j < n - 1:
            h_n = c + 0.5 * (dh[i, j] + dh[i, j + 1]) - xn * ct - yn * st
            gn[i] = h_n * h_n * h_n * mfac[1, i, j]
        else:
            gn[i] = 0.0
        rhs[i] = half_omega_dt * (h_e - h_prev) - vxj * ct - vyj * st
        h_prev = h_e
    return hmin


@njit(cache=True)
def assemble(geo, state, dh, mfac, trig, ge, gn, rhs, jh):
    """Fill face conductances ``ge, gn`` and the right-hand side ``rhs`` (all (m, n)) of rows
    ``j < jh``; return the minimum film thickness.

    The discrete equation at a free node (see :func:`_assemble_row`) is::

        ge[i] (p[i+1]-p[i]) - ge[i-1] (p[i]-p[i-1]) + gn[j] (p[j+1]-p[j]) - gn[j-1] (p[j]-p[j-1])
            = rhs

    ``jh < n`` assembles only the half of a mid-plane-symmetric problem (the minimum film of
    the other half is the same).
    """
    m = dh.shape[0]
    rows = np.empty((3, m))
    hmin = 1e300
    for j in range(jh):
        hmin = min(hmin, _assemble_row(geo, state, dh, mfac, trig, j, rows[0], rows[1],
                                       rows[2]))
        for i in range(m):
            ge[i, j] = rows[0, i]
            gn[i, j] = rows[1, i]
            rhs[i, j] = rows[2, i]
    return hmin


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


# -- colour-split layout ------------------------------------------------------------------
# Node (i, j) of colour (i + j) % 2 lives at [colour, j, i // 2 + 1]: each colour of an axial
# row is one contiguous run of about m/2 nodes, and slots 0 and nl + 1 of a run are ghost
# copies of its periodic neighbours across the seam (slot k holds node i = 2 (k - 1) + s of
# the run's shift s = (colour + j) % 2, indices taken modulo m), so the sweep's inner loop has
# no seam branch. The stencil ``cc[colour, q, j, slot]`` holds q = 0..3: cE, cW, cN, cS
# pre-divided by the diagonal, q = 4: b = rhs / D, q = 5: D.


@njit(cache=True)
def _half_height(n, sym):
    """Rows swept: all ``n``, or the half ``j < jh`` of a mid-plane-symmetric problem."""
    if not sym:
        return n
    return n // 2 if n % 2 == 0 else (n + 1) // 2


@njit(cache=True)
def work_size(m, n):
    """Length of the flat float64 scratch array of :func:`film_force` on an (m, n) grid."""
    w = (m + 1) // 2 + 2
    return 14 * n * w + 4 * w + 4 * m


@njit(cache=True)
def _split_views(work, m, n):
    """Views of the flat scratch ``work``: split field ``(2, n, w)``, stencil ``(2, 6, n, w)``,
    split trig ``(2, 2, w)`` and row buffers ``(4, m)``, ``w = (m + 1) // 2 + 2``.

    Nothing needs zeroing: every slot the sweeps read is written first (unused end slots of
    the shorter runs of odd ``m`` are never read).
    """
    w = (m + 1) // 2 + 2
    a = 2 * n * w
    b = a + 12 * n * w
    c = b + 4 * w
    return (work[:a].reshape((2, n, w)), work[a:b].reshape((2, 6, n, w)),
            work[b:c].reshape((2, 2, w)), work[c:c + 4 * m].reshape((4, m)))


@njit(cache=True)
def _fold_of(j, n, jh):
    """Fold mode of row ``j`` of a problem swept on rows ``j < jh`` (see :func:`_store_row`)."""
    if jh == n or j != jh - 1:
        return 0
    return 1 if n % 2 == 0 else 2


@njit(cache=True)
def _store_row(cc, j, n, ge, gn, gs, rhs, fixed, pfix, fold):
    """Pre-divided split stencil of row ``j`` from its face conductances (1-D, length m):
    east faces ``ge``, north faces ``gn``, south faces ``gs`` (the previous row's north faces)
    and the right-hand side; ``fixed``, ``pfix`` the row's Dirichlet mask and values.

    Fixed nodes (and the end rows) get ``c* = 0``, ``b = -pfix`` so a sweep leaves them at
    ``pfix``. ``fold`` turns the last row of a half-length (mid-plane-symmetric) problem into
    a symmetry (Neumann) row: 1 (n even) its north neighbour is its own mirror image, so
    ``cN`` drops out of the equation; 2 (n odd, middle row) the north neighbour mirrors the
    south one (``cS += cN``). Without the fold the lagged mirror value under-relaxes the
    mid-plane row and doubles the sweep count.
    """
    m = ge.shape[0]
    end_row = j == 0 or j == n - 1
    for c in range(2):
        s = (c + j) % 2
        nl = (m - s + 1) // 2
        for k in range(1, nl + 1):
            i = 2 * (k - 1) + s
            if end_row or fixed[i]:
                cc[c, 0, j, k] = 0.0
                cc[c, 1, j, k] = 0.0
                cc[c, 2, j, k] = 0.0
                cc[c, 3, j, k] = 0.0
                cc[c, 4, j, k] = -pfix[i]
                cc[c, 5, j, k] = 0.0
                continue
            ce = ge[i]
            cw = ge[i - 1] if i > 0 else ge[m - 1]
            cn = gn[i]
            cs = gs[i]
            if fold == 1:
                cn = 0.0
            elif fold == 2:
                cs = cs + cn
                cn = 0.0
            d = ce + cw + cn + cs
            inv = 1.0 / d
            cc[c, 0, j, k] = ce * inv
            cc[c, 1, j, k] = cw * inv
            cc[c, 2, j, k] = cn * inv
            cc[c, 3, j, k] = cs * inv
            cc[c, 4, j, k] = rhs[i] * inv
            cc[c, 5, j, k] = d


@njit(cache=True)
def _stencil_from_faces(ge, gn, rhs, fixed, pfix, cc, jh):
    """Split stencil of rows ``j < jh`` from full-layout conductances (``assemble``)."""
    n = ge.shape[1]
    for j in range(jh):
        gs = gn[:, j - 1] if j > 0 else gn[:, j]  # row 0 is fixed: gs unused
        _store_row(cc, j, n, ge[:, j], gn[:, j], gs, rhs[:, j], fixed[:, j], pfix[:, j],
                   _fold_of(j, n, jh))


@njit(cache=True)
def _stencil_from_state(geo, state, dh, mfac, trig, fixed, pfix, cc, jh, rows):
    """Assemble rows ``j < jh`` straight into the split stencil; return the minimum film.

    Row by row (:func:`_assemble_row`) into the scratch ``rows`` (4, m), keeping the previous
    row's north faces as the south faces: no full-size conductance arrays are written or read
    back.
    """
    n = dh.shape[1]
    hmin = 1e300
    for j in range(jh):
        if j % 2 == 0:
            gn, gs = rows[1], rows[2]
        else:
            gn, gs = rows[2], rows[1]
        hmin = min(hmin, _assemble_row(geo, state, dh, mfac, trig, j, rows[0], gn, rows[3]))
        _store_row(cc, j, n, rows[0], gn, gs, rows[3], fixed[:, j], pfix[:, j],
                   _fold_of(j, n, jh))
    return hmin


@njit(cache=True)
def _refresh_ghosts(pc, m):
    """Set every run's ghost slots from the nodes they mirror (general ``m``)."""
    n = pc.shape[1]
    for c in range(2):
        for j in range(n):
            s = (c + j) % 2
            nl = (m - s + 1) // 2
            i0 = (s - 2) % m
            i1 = (2 * nl + s) % m
            pc[c, j, 0] = pc[(i0 + j) % 2, j, i0 // 2 + 1]
            pc[c, j, nl + 1] = pc[(i1 + j) % 2, j, i1 // 2 + 1]


@njit(cache=True)
def _split_field(p, pc):
    """Copy a full field into the split layout (all rows) and fill the ghosts."""
    m, n = p.shape
    for j in range(n):
        for i in range(m):
            pc[(i + j) % 2, j, i // 2 + 1] = p[i, j]
    _refresh_ghosts(pc, m)


@njit(cache=True)
def _unsplit(pc, p, jh):
    """Split field back to ``p``; rows ``j >= jh`` (symmetric problems) are mirror images."""
    m, n = p.shape
    for i in range(m):
        k = i // 2 + 1
        for j in range(jh):
            p[i, j] = pc[(i + j) % 2, j, k]
        for j in range(jh, n):
            jm = n - 1 - j
            p[i, j] = pc[(i + jm) % 2, jm, k]


@njit(cache=True, fastmath=True)
def _sweep(pc, cc, c, p_floor, omega_sor, jh, m):
    """Update every node of colour ``c`` in the free rows ``1 <= j < min(jh, n-1)``.

    A run of colour c with shift s reads its east and west neighbours at slots ``k + s`` and
    ``k - 1 + s`` of the other colour's run of the same row, and its north/south neighbours at
    slot k of the other colour's runs of rows j +- 1 (same shift): contiguous inner loops.
    The projection is ``max(p, p_floor)`` (``p_floor = -inf`` without cavitation), so the loop
    has no branch. With even ``m`` the ghosts of a run are copies of its own end nodes,
    refreshed as the run is finished; odd ``m``: :func:`_sweep_odd`. Returns
    ``(sum update^2, sum p^2)``: sums, not maxima, because sum reductions vectorise and max
    chains do not (a 2x faster sweep).
    """
    if m % 2 == 1:
        return _sweep_odd(pc, cc, c, p_floor, omega_sor, jh, m)
    n = pc.shape[1]
    o = 1 - c
    d2 = 0.0
    p2 = 0.0
    nl = m // 2
    for j in range(1, min(jh, n - 1)):
        s = (c + j) % 2
        x = pc[c, j]
        y = pc[o, j]
        yn = pc[o, j + 1]
        ys = pc[o, j - 1]
        ce = cc[c, 0, j]
        cw = cc[c, 1, j]
        cn = cc[c, 2, j]
        cs = cc[c, 3, j]
        b = cc[c, 4, j]
        for k in range(1, nl + 1):
            pg = ce[k] * y[k + s] + cw[k] * y[k - 1 + s] + cn[k] * yn[k] + cs[k] * ys[k] - b[k]
            old = x[k]
            new = max(old + omega_sor * (pg - old), p_floor)
            x[k] = new
            d2 += (new - old) * (new - old)
            p2 += new * new
        x[0] = x[nl]
        x[nl + 1] = x[1]
    return d2, p2


@njit(cache=True, fastmath=True)
def _sweep_odd(pc, cc, c, p_floor, omega_sor, jh, m):
    """:func:`_sweep` for odd ``m``: the seam joins two nodes of one colour.

    The run of shift 0 holds both seam nodes 0 and m-1, and the east neighbour of node m-1 is
    node 0 of the same run, read through the other run's east ghost: node 0 is updated first
    and its new value written to that ghost before the rest of the run, so the seam keeps
    Gauss-Seidel order (a stale value there couples the pair like Jacobi, which the over-relaxation
    destabilised: the paper-001 starved bearing stalled on 121x21). All ghosts are refreshed
    after the half sweep. Kept apart from the even-m loop; code after the inner loop (an
    end-of-run seam update) made both loops 2-4x slower, code before it does not.
    """
    n = pc.shape[1]
    o = 1 - c
    d2 = 0.0
    p2 = 0.0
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
        k0 = 1
        if s == 0:
            # node 0 first, then its new value into the other run's east ghost (slot nl),
            # which is where node m-1 (slot nl of this run) reads its east neighbour
            pg = ce[1] * y[1] + cw[1] * y[0] + cn[1] * yn[1] + cs[1] * ys[1] - b[1]
            old = x[1]
            new = max(old + omega_sor * (pg - old), p_floor)
            x[1] = new
            d2 += (new - old) * (new - old)
            p2 += new * new
            y[nl] = new
            k0 = 2
        for k in range(k0, nl + 1):
            pg = ce[k] * y[k + s] + cw[k] * y[k - 1 + s] + cn[k] * yn[k] + cs[k] * ys[k] - b[k]
            old = x[k]
            new = max(old + omega_sor * (pg - old), p_floor)
            x[k] = new
            d2 += (new - old) * (new - old)
            p2 += new * new
    _refresh_ghosts(pc, m)
    return d2, p2


@njit(cache=True)
def _split_trig(trig, ts):
    """Fill ``ts`` (2, 2, w): cos and sin of the nodes of runs with shift 0 and 1."""
    m = trig.shape[1]
    for i in range(m):
        ts[i % 2, 0, i // 2 + 1] = trig[0, i]
        ts[i % 2, 1, i // 2 + 1] = trig[1, i]


@njit(cache=True, fastmath=True)
def _force_sums(pc, ts, jh, m):
    """Unscaled force sums of the swept rows of the split field, and ``sum |p|`` (for the
    stopping rule only)."""
    n = pc.shape[1]
    sx = 0.0
    sy = 0.0
    sabs = 0.0
    for j in range(1, min(jh, n - 1)):
        for c in range(2):
            s = (c + j) % 2
            nl = (m - s + 1) // 2
            x = pc[c, j]
            tc = ts[s, 0]
            tsn = ts[s, 1]
            for k in range(1, nl + 1):
                v = x[k]
                sx += v * tc[k]
                sy += v * tsn[k]
                sabs += abs(v)
    return sx, sy, sabs


@njit(cache=True)
def _sor_iterate(pc, cc, project, p_cav, omega_sor, tol, max_iter, ts, jh, m):
    """Red-black (projected) SOR sweeps on the split field until the stopping rule holds.

    Stopping rule, in 2-norms over the swept nodes: the estimated error of the field,
    ``||update|| / (1 - rho) <= tol ||p||``, and the force change between sweeps,
    ``|dF| / (1 - rho) <= tol |F|``, with rho the contraction per sweep measured from
    successive updates. Returns ``(iterations, status)``: status 0 if the rule was met, 1 if
    ``max_iter`` was reached.
    """
    p_floor = p_cav if project else -np.inf
    fx_old = np.inf
    fy_old = np.inf
    d_old = np.inf
    it = 0
    status = STATUS_MAX_ITER
    while it < max_iter:
        it += 1
        d2a, p2a = _sweep(pc, cc, 0, p_floor, omega_sor, jh, m)
        d2b, p2b = _sweep(pc, cc, 1, p_floor, omega_sor, jh, m)
        dn = math.sqrt(d2a + d2b)
        pn = math.sqrt(p2a + p2b)
        # error estimate of a linearly converging iteration: |e| <= |update| / (1 - rho), with
        # the contraction rho measured from successive updates (clamped: early sweeps and
        # changes of the cavitated set make it noisy)
        rho = dn / d_old if d_old > 0.0 else 0.0
        rho = min(max(rho, 0.0), 0.99)
        d_old = dn
        amplify = 1.0 / (1.0 - rho)
        if dn * amplify <= tol * pn:
            fx, fy, sabs = _force_sums(pc, ts, jh, m)
            # the force scale must not vanish for fields with no net force (tilt perturbations
            # are antisymmetric in z): floor it at a tenth of sum |p| (a hydrodynamic film
            # carries 0.3-0.6 of it as net force, so the floor is inactive there)
            fscale = max(math.sqrt(fx * fx + fy * fy), 0.1 * sabs)
            dfm = math.sqrt((fx - fx_old) ** 2 + (fy - fy_old) ** 2)
            fx_old = fx
            fy_old = fy
            if dfm * amplify <= tol * fscale or pn == 0.0:
                status = STATUS_CONVERGED
                break
    return it, status


@njit(cache=True, fastmath=True)
def _residual_split(pc, cc, project, p_cav, jh, m):
    """Relative projected residual ``||D (P(p_GS) - p)|| / ||D b||`` over the free nodes of
    rows ``j < jh`` of the split field (ghosts current).

    ``P`` is the projection onto ``p >= p_cav`` (identity when ``project`` is 0). Returns the
    absolute norm when the right-hand side vanishes (0 if the field is the solution).
    """
    n = pc.shape[1]
    r2 = 0.0
    f2 = 0.0
    for j in range(1, min(jh, n - 1)):
        for c in range(2):
            o = 1 - c
            s = (c + j) % 2
            nl = (m - s + 1) // 2
            for k in range(1, nl + 1):
                d = cc[c, 5, j, k]
                if d == 0.0:
                    continue
                pg = (cc[c, 0, j, k] * pc[o, j, k + s] + cc[c, 1, j, k] * pc[o, j, k - 1 + s]
                      + cc[c, 2, j, k] * pc[o, j + 1, k] + cc[c, 3, j, k] * pc[o, j - 1, k]
                      - cc[c, 4, j, k])
                if project and pg < p_cav:
                    pg = p_cav
                r = d * (pg - pc[c, j, k])
                r2 += r * r
                b = d * cc[c, 4, j, k]
                f2 += b * b
    if f2 == 0.0:
        return math.sqrt(r2)
    return math.sqrt(r2 / f2)


@njit(cache=True)
def _solve_split(p, pc, cc, ts, project, p_cav, omega_sor, tol, max_iter, trig, jh,
                 residual):
    """Solve the split-stencil problem from the field ``p`` (updated in place); ``ts`` is
    scratch for the split trig table.

    Returns ``(iterations, status, residual)`` (residual NaN unless ``residual``).
    """
    m = p.shape[0]
    _split_field(p, pc)
    _split_trig(trig, ts)
    it, status = _sor_iterate(pc, cc, project, p_cav, omega_sor, tol, max_iter, ts, jh, m)
    res = _residual_split(pc, cc, project, p_cav, jh, m) if residual else np.nan
    _unsplit(pc, p, jh)
    return it, status, res


@njit(cache=True)
def _cold_start(p, fixed, pfix, geo, state, dh, mu, trig, cc, cav_mode, jh):
    """Short-bearing pressure of the same film, scaled by ``1 / (1 + 2 (L/D)^2)``.

    The local right-hand side ``omega/2 dh/dtheta + dh/dt`` is read back from the split
    stencil (``b D``) of free nodes.
    """
    m, n = p.shape
    c, radius, length, p_cav = geo[0], geo[1], geo[2], geo[4]
    x, y, tx, ty = state[0], state[1], state[2], state[3]
    dz = length / (n - 1)
    ld = length / (2.0 * radius)
    scale = 1.0 / (1.0 + 2.0 * ld * ld)
    for i in range(m):
        ct, st = trig[0, i], trig[1, i]
        k = i // 2 + 1
        for j in range(n):
            if fixed[i, j] or j >= jh or j == 0 or j == n - 1:
                # fixed, or a mirror row (set at the end of the solve)
                p[i, j] = pfix[i, j]
            else:
                col = (i + j) % 2
                rhs = cc[col, 4, j, k] * cc[col, 5, j, k]
                z = -0.5 * length + j * dz
                hh = c + dh[i, j] - (x + tx * z) * ct - (y + ty * z) * st
                v = scale * 6.0 * mu[i, j] * rhs * (z * z - 0.25 * length * length) / (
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
    work : float64[work_size(m, n)], scratch (split field, stencil, row buffers).

    Returns
    -------
    (Fx, Fy, Mx, My, iterations, residual, status, h_min) : film force [N] and moment [N m] on
    the journal, SOR sweeps, final relative residual, status (0 converged, 1 max_iter reached,
    2 contact: the film thickness is <= 0 somewhere, forces NaN) and minimum film [m].
    """
    m, n = p.shape
    sym = int(opts[5])
    jh = _half_height(n, sym)
    pc, cc, ts, rows = _split_views(work, m, n)
    hmin = _stencil_from_state(geo, state, dh, mfac, trig, fixed, pfix, cc, jh, rows)
    if not hmin > 0.0:
        nan = np.nan
        return nan, nan, nan, nan, 0, nan, STATUS_CONTACT, hmin
    cav_mode = int(opts[0])
    project = 1 if cav_mode == 1 else 0
    if opts[4] != 0.0:
        _cold_start(p, fixed, pfix, geo, state, dh, mu, trig, cc, cav_mode, jh)
    it, status, res = _solve_split(p, pc, cc, ts, project, geo[4], opts[1], opts[2],
                                   int(opts[3]), trig, jh, opts[6] != 0.0)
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
    pc, cc, ts, _ = _split_views(np.empty(work_size(m, n)), m, n)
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
        sym = int(opts[5]) if k < 4 else 0  # tilt perturbations are antisymmetric
        jh = _half_height(n, sym)
        _stencil_from_faces(ge, gn, drhs, frozen, zero, cc, jh)
        dp = out_dp[k]
        for i in range(m):
            for j in range(n):
                dp[i, j] = 0.0
        it, st_k, res_k = _solve_split(dp, pc, cc, ts, 0, 0.0, opts[1], opts[2], int(opts[3]),
                                       trig, jh, True)
        iters[k] = it
        status[k] = st_k
        resid[k] = res_k
        fx, fy, mx, my = integrate_force(dp, geo, trig)
        derivs[k, 0] = fx
        derivs[k, 1] = fy
        derivs[k, 2] = mx
        derivs[k, 3] = my
    return derivs, iters, resid, status
