"""Mass-conserving (JFO / Elrod-Adams) cavitation: p-theta finite volumes, switched Gauss-Seidel.

Pure numba kernels: float64 arrays and scalars in SI units, no Python objects, never raise.
Same grid, boundary arrays (``fixed``, ``pfix``), viscosity factors (``mfac``), trig table and
packed ``geo`` / ``state`` / ``opts`` layouts as :mod:`uqrotor.kernels.reynolds`; the Python
layer is :class:`uqrotor.physics.bearing.reynolds.ReynoldsProblem` with ``cavitation='jfo'``.
Design note: ``docs/design/jfo.md``.

Equation (Jakobsson-Floberg-Olsson conditions in the p-theta form of Elrod-Adams, the
incompressible limit; ``theta`` here is the *film fraction*, the angle is ``phi``)::

    1/R^2 d/dphi(G dp/dphi) + d/dz(G dp/dz) = omega/2 d(theta h)/dphi + theta dh/dt

    p >= p_cav,  0 <= theta <= 1,  (p - p_cav)(1 - theta) = 0,    G = h^3 / (12 mu)

Full film: ``theta = 1`` and the equation is Reynolds'. Cavitated zone: ``p = p_cav`` and the
equation transports the film content ``theta h`` by Couette flow. Rupture and reformation are
where the two meet; the finite-volume balance conserves mass across both.

Squeeze term, quasi-steady (:func:`jfo_film_force`): ``d(theta h)/dt ~ theta dh/dt``
(``h dtheta/dt`` dropped, so a solve needs no history). Exact in the full film; in the
cavitated zone it neglects the rate of change of the film content at a fixed point, i.e.
it treats the content as adjusting instantly to the journal motion: valid for motions at
frequency ``Omega`` with ``2 Omega Dphi / omega << 1``, ``Dphi`` the cavitated arc the
content crosses at ``omega R / 2`` (not at sub-synchronous whirl with a half-circumference
cavity; see jfo.md).

Squeeze term, transient (:func:`jfo_film_force_transient`, film-content memory): backward
Euler over ``tau`` from the film of the last accepted time step (``theta_old``, ``h_old``)::

    d(theta h)/dt ~ theta dh/dt + h_old (theta - theta_old) / tau

with ``dh/dt`` the journal-velocity rate of the state vector. The split is exact: with the
secant velocity ``(q - q_old) / tau`` (so ``tau dh/dt = h - h_old`` at every node, ``h`` being
linear in the journal state) the sum is ``(theta h - theta_old h_old) / tau``, the
conservative backward-Euler difference of the content (Ausas et al. 2009); with the true
velocity it keeps the full film (``theta = theta_old = 1``) exactly the quasi-steady,
velocity-driven squeeze. In the discrete balance it adds ``h_old / tau`` to ``a`` and the
source ``s = h_old theta_old / tau`` to the right-hand side; ``1 / tau = 0`` is the
quasi-steady kernel.

Discretisation, per control volume (node ``(i, j)``, area ``R dphi dz``) in the units of
:func:`uqrotor.kernels.reynolds.assemble` (flux per unit area, conductances over the squared
spacing)::

    ge[i] (p[i+1]-p[i]) - ge[i-1] (p[i]-p[i-1]) + gn[j] (p[j+1]-p[j]) - gn[j-1] (p[j]-p[j-1])
        = a[i] theta[i] - b[i] theta[up(i)] - s[i]

with ``k = |omega| / (2 dphi)``, ``a = k h_out + dh/dt``, ``b = k h_in``: the Couette flux of
a face carries the film fraction of its *upwind* node (first-order upwinding, the
Elrod-Adams/Vijayaraghavan-Keith choice) times the exact face film thickness; ``h_out`` and
``h_in`` are the downstream and upstream face films (east and west for ``omega >= 0``), ``up``
the upstream node. With ``theta = 1`` everywhere this is exactly the ``cavitation='none'``
discretisation of :mod:`uqrotor.kernels.reynolds`.

Iteration (Ausas et al. 2009, "A mass-conserving algorithm for dynamical lubrication
problems with cavitation", J. Tribol. 131): Gauss-Seidel in the rotation sense (so the film
content travels the whole cavitated zone in one sweep), starting at the minimum film; each
node solves for the unknown its state says it has::

    theta = 1:  p <- p + w (p_GS - p);  if p <= p_cav: p <- p_cav and solve theta below
    theta < 1:  theta <- (sum g (p_nb - p_cav) + b theta_up) / a, clamped to [0, 1]

(``w`` the SOR factor on the pressure, plain Gauss-Seidel on theta). A node whose content
reaches 1 solves for pressure from the next sweep on. A mid-plane-symmetric problem sweeps
half the rows and mirrors each update at once.

Stopping rule (``tol``): the estimated errors ``||dp|| / (1 - rho)`` relative to ``||p||``
and ``||dtheta|| / (1 - rho)`` relative to ``||theta||`` (rho measured from successive
updates), then the force change, then the mass residual (below) <= ``tol``; all in 2-norms
over the free nodes. Mass residual: ``||r|| / ||(a, b)||``, ``r`` the discrete net flux of
each control volume (the equation's imbalance), relative to its transport coefficients
(Couette in- and outflow, squeeze): a conservation statement, not an update size.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from uqrotor.kernels import reynolds as kr

__all__ = [
    "N_COEF",
    "N_PRE",
    "jfo_work_size",
    "jfo_assemble",
    "jfo_residual",
    "jfo_film_force",
    "jfo_film_force_transient",
    "jfo_add_transient",
    "jfo_flows",
    "jfo_transient_flows",
]

#: coefficient planes of the scratch: ge, gn, 1/D, a, b, dh/dt, and the transient
#: source s = h_old theta_old / tau and diagonal d = h_old / tau (zero when quasi-steady)
N_COEF = 8
#: per-node pre-divided stencil of the sweep: cE, cW, cN, cS, a/D, b/D, free flag, s/D
N_PRE = 8


@njit(cache=True)
def jfo_work_size(m, n):
    """Length of the flat float64 scratch of :func:`jfo_film_force` on an (m, n) grid:
    ``N_COEF`` coefficient planes plus the Reynolds kernel's scratch (cold start)."""
    return (N_COEF + N_PRE) * m * n + kr.work_size(m, n)


@njit(cache=True)
def jfo_assemble(geo, state, dh, mfac, trig, fixed, coef, fold=-1):
    """Fill ``coef`` (N_COEF, m, n): face conductances ``ge`` (east), ``gn`` (north) over the
    squared spacing [m/(Pa s)], the inverse diagonal ``1 / D`` (0 at fixed nodes and the end
    rows), the transport coefficients ``a = |omega|/(2 dphi) h_out + dh/dt`` and
    ``b = |omega|/(2 dphi) h_in`` [m/s] of the module docstring, ``dh/dt`` [m/s] and the
    transient source ``s`` [m/s] (zero: quasi-steady; :func:`jfo_add_transient` adds the
    film-content memory); return the minimum nodal film thickness [m].

    ``fold`` >= 0 names the last swept row of a mid-plane-symmetric problem with an even row
    count: its north neighbour is its own mirror image, so its north conductance drops out
    of the diagonal (a symmetry face carries no flow).
    """
    m, n = dh.shape
    c, length = geo[0], geo[2]
    x, y, tx, ty = state[0], state[1], state[2], state[3]
    vx, vy, vtx, vty, omega = state[4], state[5], state[6], state[7], state[8]
    dphi = 2.0 * math.pi / m
    dz = length / (n - 1)
    k = 0.5 * abs(omega) / dphi
    fwd = omega >= 0.0
    ge = coef[0]
    gn = coef[1]
    dinv = coef[2]
    a = coef[3]
    b = coef[4]
    sqr = coef[5]
    coef[6, :, :] = 0.0
    coef[7, :, :] = 0.0
    hmin = 1e300
    for i in range(m):
        ip = i + 1 if i < m - 1 else 0
        ct, st = trig[0, i], trig[1, i]
        for j in range(n):
            z = -0.5 * length + j * dz
            zn = z + 0.5 * dz
            xj = x + tx * z
            yj = y + ty * z
            hmin = min(hmin, c + dh[i, j] - xj * ct - yj * st)
            h_e = c + 0.5 * (dh[i, j] + dh[ip, j]) - xj * trig[2, i] - yj * trig[3, i]
            ge[i, j] = h_e * h_e * h_e * mfac[0, i, j]
            if j < n - 1:
                h_n = c + 0.5 * (dh[i, j] + dh[i, j + 1]) - (x + tx * zn) * ct - (
                    y + ty * zn) * st
                gn[i, j] = h_n * h_n * h_n * mfac[1, i, j]
            else:
                gn[i, j] = 0.0
    for i in range(m):
        im = i - 1 if i > 0 else m - 1
        ip = i + 1 if i < m - 1 else 0
        ct, st = trig[0, i], trig[1, i]
        for j in range(n):
            z = -0.5 * length + j * dz
            xj = x + tx * z
            yj = y + ty * z
            h_e = c + 0.5 * (dh[i, j] + dh[ip, j]) - xj * trig[2, i] - yj * trig[3, i]
            h_w = c + 0.5 * (dh[im, j] + dh[i, j]) - xj * trig[4, i] - yj * trig[5, i]
            sq = -(vx + vtx * z) * ct - (vy + vty * z) * st
            sqr[i, j] = sq
            if fwd:
                a[i, j] = k * h_e + sq
                b[i, j] = k * h_w
            else:
                a[i, j] = k * h_w + sq
                b[i, j] = k * h_e
            if fixed[i, j] or j == 0 or j == n - 1:
                dinv[i, j] = 0.0
            else:
                d = ge[i, j] + ge[im, j] + gn[i, j - 1]
                if j != fold:
                    d += gn[i, j]
                dinv[i, j] = 1.0 / d
    return hmin


@njit(cache=True)
def _predivide(coef, fold, pre):
    """Per-node stencil ``pre`` (m, n, N_PRE) for the sweep: conductances and transport
    coefficients divided by the diagonal, contiguous per node; ``pre[..., 6]`` is 1 at free
    nodes, ``pre[..., 7]`` the transient source over the diagonal."""
    m, n = coef.shape[1], coef.shape[2]
    ge = coef[0]
    gn = coef[1]
    dinv = coef[2]
    a = coef[3]
    b = coef[4]
    for i in range(m):
        im = i - 1 if i > 0 else m - 1
        for j in range(n):
            di = dinv[i, j]
            if di == 0.0:
                for q in range(N_PRE):
                    pre[i, j, q] = 0.0
                continue
            pre[i, j, 0] = ge[i, j] * di
            pre[i, j, 1] = ge[im, j] * di
            pre[i, j, 2] = 0.0 if j == fold else gn[i, j] * di
            pre[i, j, 3] = gn[i, j - 1] * di
            pre[i, j, 4] = (a[i, j] + coef[7, i, j]) * di
            pre[i, j, 5] = b[i, j] * di
            pre[i, j, 6] = 1.0
            pre[i, j, 7] = coef[6, i, j] * di


@njit(cache=True)
def _sweep(p, theta, pre, p_cav, w, i0, fwd, jh):
    """One switched Gauss-Seidel sweep in the rotation sense from column ``i0`` over rows
    ``1 <= j < jh``.

    ``jh < n - 1``: a mid-plane-symmetric problem; every update is copied to the mirror row
    at once, so the middle row of an odd count sees its current mirror neighbours, and the
    last row of an even count (``fold``) drops its north coupling (its own mirror image).
    Returns the squared norms ``(dp2, p2, dt2, t2)`` of the pressure and film-fraction
    updates and fields over the swept free nodes.
    """
    m, n = p.shape
    dp2 = 0.0
    p2 = 0.0
    dt2 = 0.0
    t2 = 0.0
    step = 1 if fwd else -1
    mirror = jh < n - 1
    for kk in range(m):
        i = (i0 + step * kk) % m
        im = i - 1 if i > 0 else m - 1
        ip = i + 1 if i < m - 1 else 0
        iu = im if fwd else ip
        for j in range(1, jh):
            c = pre[i, j]
            if c[6] == 0.0:
                continue
            sp = c[0] * p[ip, j] + c[1] * p[im, j] + c[2] * p[i, j + 1] + c[3] * p[i, j - 1]
            bt = c[5] * theta[iu, j] + c[7]
            th = theta[i, j]
            old = p[i, j]
            aa = c[4]
            if th >= 1.0:
                pg = sp - aa + bt
                new = old + w * (pg - old)
                if new > p_cav:
                    p[i, j] = new
                    if mirror:
                        p[i, n - 1 - j] = new
                    dp2 += (new - old) * (new - old)
                    p2 += new * new
                    t2 += 1.0
                    continue
                new = p_cav
                p[i, j] = new
                if mirror:
                    p[i, n - 1 - j] = new
                dp2 += (new - old) * (new - old)
            # cavitated: p = p_cav, solve the balance for the film fraction
            p2 += p_cav * p_cav
            if aa > 0.0:
                tn = (sp - p_cav + bt) / aa
                if tn < 0.0:
                    tn = 0.0
                elif tn > 1.0:
                    tn = 1.0
            else:
                tn = 1.0  # no outflow capacity: the film cannot stay partial
            theta[i, j] = tn
            if mirror:
                theta[i, n - 1 - j] = tn
            dt2 += (tn - th) * (tn - th)
            t2 += tn * tn
    return dp2, p2, dt2, t2


@njit(cache=True)
def jfo_residual(p, theta, coef, fixed, omega):
    """Net discrete flux of every control volume, ``r`` (m, n) (0 at fixed nodes), and the
    relative mass residual ``||r|| / ||b||`` over the free nodes [-].

    ``r = sum g (p_nb - p) - (a + d) theta + b theta_up + s`` in flux per unit area [m/s];
    multiplied by the cell area ``R dphi dz`` it is the net volumetric outflow [m^3/s] with the sign
    reversed (inflow positive). The scale is ``sqrt(sum a^2 + b^2)``, the transport
    coefficients (Couette in- and outflow plus squeeze, so a speed-free squeeze problem has
    a scale); the transient terms ``d``, ``s`` (coefficient planes 6, 7) enter ``r`` but not
    the scale, so the tolerance means the same for every time step.
    """
    m, n = p.shape
    ge = coef[0]
    gn = coef[1]
    dinv = coef[2]
    a = coef[3]
    b = coef[4]
    fwd = omega >= 0.0
    r = np.zeros((m, n))
    r2 = 0.0
    s2 = 0.0
    for i in range(m):
        im = i - 1 if i > 0 else m - 1
        ip = i + 1 if i < m - 1 else 0
        iu = im if fwd else ip
        for j in range(1, n - 1):
            if dinv[i, j] == 0.0:
                continue
            lp = (ge[i, j] * (p[ip, j] - p[i, j]) - ge[im, j] * (p[i, j] - p[im, j])
                  + gn[i, j] * (p[i, j + 1] - p[i, j]) - gn[i, j - 1] * (p[i, j] - p[i, j - 1]))
            v = (lp - (a[i, j] + coef[7, i, j]) * theta[i, j] + b[i, j] * theta[iu, j]
                 + coef[6, i, j])
            r[i, j] = v
            r2 += v * v
            s2 += b[i, j] * b[i, j] + a[i, j] * a[i, j]
    if s2 == 0.0:
        return r, math.sqrt(r2)
    return r, math.sqrt(r2 / s2)


@njit(cache=True)
def _start_column(geo, state, dh, trig):
    """Column of the minimum film at the mid-plane (where the sweeps start)."""
    m, n = dh.shape
    c = geo[0]
    x, y = state[0], state[1]
    j = n // 2
    best = 1e300
    i0 = 0
    for i in range(m):
        h = c + dh[i, j] - x * trig[0, i] - y * trig[1, i]
        if h < best:
            best = h
            i0 = i
    return i0


@njit(cache=True)
def _cold_start(p, theta, fixed, pfix, dh, mu, mfac, geo, state, opts, trig, rwork):
    """Start from the Swift-Stieber (projected Reynolds) solution at a loose tolerance, with
    the striated fill ``h_rupture / h`` as the film fraction of its cavitated nodes (the JFO
    content of a Couette-only cavitated zone). Returns the Reynolds kernel's status."""
    m, n = p.shape
    ropts = np.empty(kr.OPTS_SIZE)
    ropts[0] = 1.0
    ropts[1] = opts[1]
    ropts[2] = max(opts[2], 1e-3)
    ropts[3] = opts[3]
    ropts[4] = 1.0
    ropts[5] = opts[5]
    ropts[6] = 0.0
    out = kr.film_force(p, fixed, pfix, dh, mu, mfac, geo, state, ropts, trig, rwork)
    status = out[6]
    p_cav = geo[4]
    scale = 0.0
    for i in range(m):
        for j in range(n):
            scale = max(scale, abs(p[i, j]))
    cav = np.zeros((m, n), dtype=np.uint8)
    for i in range(m):
        for j in range(n):
            if not fixed[i, j] and p[i, j] <= p_cav + 1e-9 * scale:
                cav[i, j] = 1
                p[i, j] = p_cav
    if state[8] >= 0.0:
        h = kr.film_thickness(geo, state, dh, trig)
        fill = kr.striated_fill(cav, h)
        for i in range(m):
            for j in range(n):
                theta[i, j] = fill[i, j]
    else:
        for i in range(m):
            for j in range(n):
                theta[i, j] = 1.0
    for i in range(m):
        for j in range(n):
            if fixed[i, j]:
                theta[i, j] = 1.0
    return status


@njit(cache=True)
def jfo_film_force(p, theta, fixed, pfix, dh, mu, mfac, geo, state, opts, trig, work):
    """Solve the JFO problem for one journal state and integrate the film force.

    Parameters
    ----------
    p : (m, n) float64, pressure [Pa]; warm start in (ignored if ``opts[4]`` is 1), solution out.
    theta : (m, n) float64, film fraction [-]; warm start in, solution out (1 at fixed nodes:
        grooves and holes feed a full film).
    fixed, pfix, dh, mu, mfac, geo, state, trig : as :func:`uqrotor.kernels.reynolds.film_force`.
    opts : float64[7], the Reynolds layout ``[cav_mode, omega_sor, tol, max_iter, cold_start,
        symmetric, residual]``; ``cav_mode`` is ignored; ``symmetric`` = 1 only if fixed,
        pfix, dh, mu and the state are symmetric in z (half the rows are swept);
        ``residual`` is ignored (the stopping rule ends on the mass residual, so it is
        always computed).
    work : float64[jfo_work_size(m, n)], scratch.

    Returns
    -------
    (Fx, Fy, Mx, My, iterations, residual, status, h_min) : as the Reynolds kernel, with the
    relative mass residual (module docstring) as ``residual``; status 0 converged, 1
    max_iter reached, 2 contact (forces NaN).
    """
    return _solve(p, theta, fixed, pfix, dh, mu, mfac, geo, state, opts, trig, work,
                  theta, theta, 0.0)


@njit(cache=True)
def jfo_film_force_transient(p, theta, fixed, pfix, dh, mu, mfac, geo, state, opts, trig,
                             work, theta_old, h_old, inv_tau):
    """Solve the transient JFO problem (film-content memory) and integrate the film force.

    The time term is ``theta dh/dt + h_old (theta - theta_old) / tau`` (module docstring):
    backward Euler over ``tau`` [s] from the film of the last accepted time step. With the
    secant journal velocity ``(q - q_old) / tau`` in ``state`` it is exactly the conservative
    ``(theta h - theta_old h_old) / tau``.

    Parameters
    ----------
    p, theta, fixed, pfix, dh, mu, mfac, geo, state, opts, trig, work
        As :func:`jfo_film_force` (``theta`` is the warm start in, the new film fraction out).
    theta_old : (m, n) float64
        Film fraction of the last accepted step [-].
    h_old : (m, n) float64
        Nodal film thickness of the last accepted step [m] (``kernels.reynolds.film_thickness``
        of the old state).
    inv_tau : float
        ``1 / tau`` [1/s], ``tau`` the time since the accepted step (>= 0; 0 is the
        quasi-steady problem of :func:`jfo_film_force`).

    Returns
    -------
    As :func:`jfo_film_force`; the mass residual includes the time term.
    """
    return _solve(p, theta, fixed, pfix, dh, mu, mfac, geo, state, opts, trig, work,
                  theta_old, h_old, inv_tau)


@njit(cache=True)
def jfo_add_transient(coef, theta_old, h_old, inv_tau):
    """Add the backward-Euler content terms to assembled coefficients ``coef`` in place:
    diagonal ``d = h_old / tau`` and source ``s = h_old theta_old / tau`` [m/s] at the free
    nodes (``1 / D != 0``); grooves, holes and the end rows keep none."""
    m, n = coef.shape[1], coef.shape[2]
    for i in range(m):
        for j in range(n):
            if coef[2, i, j] != 0.0:
                d = h_old[i, j] * inv_tau
                coef[7, i, j] = d
                coef[6, i, j] = d * theta_old[i, j]


@njit(cache=True)
def _solve(p, theta, fixed, pfix, dh, mu, mfac, geo, state, opts, trig, work, theta_old,
           h_old, inv_tau):
    """The JFO solve of :func:`jfo_film_force` (``inv_tau = 0``) and
    :func:`jfo_film_force_transient` (``inv_tau > 0``)."""
    m, n = p.shape
    nc = N_COEF * m * n
    npre = N_PRE * m * n
    coef = work[:nc].reshape((N_COEF, m, n))
    pre = work[nc:nc + npre].reshape((m, n, N_PRE))
    rwork = work[nc + npre:]
    sym = opts[5] != 0.0
    jh = n - 1
    fold = -1
    if sym:
        jh = n // 2 + 1 if n % 2 == 1 else n // 2
        if n % 2 == 0:
            fold = jh - 1
    hmin = jfo_assemble(geo, state, dh, mfac, trig, fixed, coef, fold)
    if inv_tau > 0.0:
        jfo_add_transient(coef, theta_old, h_old, inv_tau)
    _predivide(coef, fold, pre)
    if not hmin > 0.0:
        nan = np.nan
        return nan, nan, nan, nan, 0, nan, kr.STATUS_CONTACT, hmin
    p_cav = geo[4]
    omega = state[8]
    if opts[4] != 0.0:
        _cold_start(p, theta, fixed, pfix, dh, mu, mfac, geo, state, opts, trig, rwork)
    for i in range(m):
        for j in range(n):
            if fixed[i, j]:
                p[i, j] = pfix[i, j]
                theta[i, j] = 1.0
    w = opts[1]
    tol = opts[2]
    max_iter = int(opts[3])
    fwd = omega >= 0.0
    i0 = _start_column(geo, state, dh, trig)
    d_old = np.inf
    t_old = np.inf
    fx_old = np.inf
    fy_old = np.inf
    it = 0
    status = kr.STATUS_MAX_ITER
    res = np.nan
    while it < max_iter:
        it += 1
        dp2, p2, dt2, t2 = _sweep(p, theta, pre, p_cav, w, i0, fwd, jh)
        dn = math.sqrt(dp2)
        tn = math.sqrt(dt2)
        rho = dn / d_old if d_old > 0.0 else 0.0
        rho = min(max(rho, 0.0), 0.99)
        rt = tn / t_old if t_old > 0.0 else 0.0
        rt = min(max(rt, 0.0), 0.99)
        d_old = dn
        t_old = tn
        if dn / (1.0 - rho) > tol * math.sqrt(p2) or tn / (1.0 - rt) > tol * math.sqrt(t2):
            continue
        fx, fy, _, _ = kr.integrate_force(p, geo, trig)
        dfm = math.sqrt((fx - fx_old) ** 2 + (fy - fy_old) ** 2)
        fx_old = fx
        fy_old = fy
        if dfm / (1.0 - rho) > tol * math.sqrt(fx * fx + fy * fy) and p2 > 0.0:
            continue
        _, res = jfo_residual(p, theta, coef, fixed, omega)
        if res <= tol:
            status = kr.STATUS_CONVERGED
            break
    if status != kr.STATUS_CONVERGED:
        _, res = jfo_residual(p, theta, coef, fixed, omega)
    fx, fy, mx, my = kr.integrate_force(p, geo, trig)
    return fx, fy, mx, my, it, res, status, hmin


@njit(cache=True)
def jfo_flows(p, theta, fixed, supply, dh, mfac, geo, state, trig):
    """Volumetric flows of a (p, theta) field [m^3/s].

    Returns ``(side_flow, supply_inflow, squeeze, imbalance)``: side leakage through the
    faces between the first/last interior rows and the bearing ends (both ends, all
    columns); net outflow of the supply nodes (grooves, holes: ``supply`` mask) through all
    their faces, Poiseuille and Couette (the flow the supply feeds into the film); the
    volume rate the film takes up through the squeeze term, ``sum theta dh/dt dA`` over the
    free nodes; and the sum of the control volumes' net inflows (their mass residuals,
    :func:`jfo_residual`). Telescoping the face fluxes gives
    ``supply_inflow = side_flow + squeeze + imbalance`` exactly; a converged field has
    ``imbalance`` at solver tolerance.
    """
    return _flows(p, theta, fixed, supply, dh, mfac, geo, state, trig, theta, theta, 0.0)


@njit(cache=True)
def jfo_transient_flows(p, theta, fixed, supply, dh, mfac, geo, state, trig, theta_old,
                        h_old, inv_tau):
    """Volumetric flows of a transient (p, theta) field [m^3/s] (see
    :func:`jfo_film_force_transient` for ``theta_old``, ``h_old``, ``inv_tau``).

    Returns ``(side_flow, supply_inflow, content_rate, imbalance)`` as :func:`jfo_flows`,
    with ``content_rate = sum (theta dh/dt + h_old (theta - theta_old) / tau) dA`` over the
    free nodes, the rate of change of the film content in the discrete time term:
    ``supply_inflow = side_flow + content_rate + imbalance`` exactly.
    """
    return _flows(p, theta, fixed, supply, dh, mfac, geo, state, trig, theta_old, h_old,
                  inv_tau)


@njit(cache=True)
def _flows(p, theta, fixed, supply, dh, mfac, geo, state, trig, theta_old, h_old, inv_tau):
    """Flows of :func:`jfo_flows` (``inv_tau = 0``) and :func:`jfo_transient_flows`."""
    m, n = p.shape
    radius, length = geo[1], geo[2]
    dphi = 2.0 * math.pi / m
    dz = length / (n - 1)
    area = radius * dphi * dz
    coef = np.empty((N_COEF, m, n))
    jfo_assemble(geo, state, dh, mfac, trig, fixed, coef)
    if inv_tau > 0.0:
        jfo_add_transient(coef, theta_old, h_old, inv_tau)
    ge = coef[0]
    gn = coef[1]
    a = coef[3]
    b = coef[4]
    sq = coef[5]
    fwd = state[8] >= 0.0
    side = 0.0
    for i in range(m):
        side += gn[i, 0] * (p[i, 1] - p[i, 0])
        side += gn[i, n - 2] * (p[i, n - 2] - p[i, n - 1])
    inflow = 0.0
    sqz = 0.0
    for i in range(m):
        im = i - 1 if i > 0 else m - 1
        ip = i + 1 if i < m - 1 else 0
        up = im if fwd else ip
        for j in range(1, n - 1):
            if supply[i, j]:
                lp = (ge[i, j] * (p[ip, j] - p[i, j]) - ge[im, j] * (p[i, j] - p[im, j])
                      + gn[i, j] * (p[i, j + 1] - p[i, j])
                      - gn[i, j - 1] * (p[i, j] - p[i, j - 1]))
                # Couette out (k h_out = a - dh/dt) minus Couette in minus Poiseuille in;
                # the supply's own squeeze volume is the supply's, not the film's
                inflow += -lp + (a[i, j] - sq[i, j]) * theta[i, j] - b[i, j] * theta[up, j]
            elif not fixed[i, j]:
                sqz += theta[i, j] * sq[i, j] + coef[7, i, j] * theta[i, j] - coef[6, i, j]
    r, _ = jfo_residual(p, theta, coef, fixed, state[8])
    imb = 0.0
    for i in range(m):
        for j in range(n):
            imb += r[i, j]
    return side * area, inflow * area, sqz * area, imb * area
