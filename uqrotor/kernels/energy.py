"""Cross-film-averaged energy equation of the lubricant film on the Reynolds grid (numba).

Pure kernels: float64/int64 arrays and scalars (SI units, temperatures in K), no Python
objects, never raise. The Python layer (:mod:`uqrotor.physics.bearing.thermal`) validates,
couples with Reynolds and interprets the returned statistics.

Equation, steady, per node cell ``P`` of the Reynolds grid (finite volumes around the nodes:
``R dtheta x dz``, half height at the two bearing-end rows)::

    rho cp [ sum_in F (T_P - T_nb) + m+ (T_P - T_s) ] + sum_cond G (T_P - T_nb)
        + A (h_b (T_P - T_b) + h_j (T_P - T_j)) = Phi_P

- ``F`` [m^3/s]: volume flux through a face, Couette + Poiseuille, from the converged pressure
  field (the same face thicknesses and face viscosities as the Reynolds kernel, so in the full
  film the fluxes balance to the SOR tolerance). In a cavitated zone the striated film carries
  ``U h_r / 2`` (``h_r``: film at rupture, fill ``h_r / h``, as in ``film_outputs``) and no
  axial flow. Upwind: only inflowing faces enter (advective form). The end rows of a
  cavitated zone take the fill of their neighbour row.
- ``m+`` [m^3/s]: mass the Reynolds condition creates in a cell (outflow - inflow > 0, at
  film reformation); it enters at the supply temperature ``T_s``. Mass it destroys leaves at
  ``T_P``. Both are counted in the heat balance, so the balance is exact.
- Bearing-end half cells close their mass balance through the end face: outflow (side
  leakage) leaves at ``T_P``, inflow comes from the ambient at ``T_s``.
- ``Phi_P`` [W]: viscous dissipation ``(fill mu U^2 / h + h^3/(12 mu) |grad p|^2) A``.
- ``G = k h_face R dtheta / dz``: optional axial conduction between rows.
- ``h_b, h_j`` [W/(m^2 K)]: heat transfer to bush and journal at ``T_b, T_j`` (0: adiabatic).
- Dirichlet nodes (``group >= 0``: grooves, supply holes) hold the mixing temperature of their
  group: recirculated hot oil (the fraction ``carry_over`` of what arrives from the film) mixed
  with fresh supply oil making up the flow that leaves the group into the film.

Solution: Gauss-Seidel sweeps in the flow direction (exact in one sweep for pure forward
convection), the mixing temperatures updated after each sweep, until the largest change is
below ``tol`` [K].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["PARAM_SIZE", "STATS_SIZE", "STATS", "film_fill", "energy_fluxes", "energy_solve"]

# params = [rho_cp, conductivity, axial_conduction, h_bush, h_journal, T_bush, T_journal,
#           T_supply, carry_over, tol, max_sweeps]
PARAM_SIZE = 11
#: names of the entries of the statistics array returned by energy_solve
STATS = ("dissipation", "heat_to_grooves", "heat_from_grooves", "heat_side", "heat_sinks",
         "heat_walls", "inlet_flow", "side_flow", "outlet_temperature", "sweeps", "change",
         "created_flow", "recirculated_flow", "groove_arrival_flow")
STATS_SIZE = len(STATS)
#: width of the full-film / striated-film blend, relative to max|p| (see film_fill)
CAV_BLEND = 1e-3


@njit(cache=True)
def _nodes_h(geo, state, dh, trig, h):
    m, n = h.shape
    c, length = geo[0], geo[2]
    x, y, tx, ty = state[0], state[1], state[2], state[3]
    dz = length / (n - 1)
    for i in range(m):
        for j in range(n):
            z = -0.5 * length + j * dz
            h[i, j] = c + dh[i, j] - (x + tx * z) * trig[0, i] - (y + ty * z) * trig[1, i]


@njit(cache=True)
def film_fill(p, fixed, h, p_cav, cav_mode, fill, blend):
    """Striated-film fill ``h_r / h`` and full-film weight ``s`` of every node.

    ``s = clip((p - p_cav) / (CAV_BLEND max|p|), 0, 1)``: 1 in the full film, 0 where the
    film is cavitated, linear in between. ``fill`` is the fill fraction of the striated film:
    walking each row in the rotation sense, ``h_r`` is the film at the last node with
    ``s = 1`` and ``fill = min(h_r / h, 1)`` at nodes with ``s < 1`` (the rule of
    ``film_outputs``). The film carries ``s`` times the full-film flow plus ``1 - s`` times the
    striated flow; the blend makes the energy equation continuous in the pressure, so the
    fixed-point iteration does not cycle when the free boundary moves by a cell. Fixed
    (Dirichlet) nodes are full; end rows take the values of their neighbour row. Returns the
    number of nodes with ``s < 1``.
    """
    m, n = p.shape
    scale = 1.0
    for i in range(m):
        for j in range(n):
            a = abs(p[i, j])
            if a > scale:
                scale = a
    width = CAV_BLEND * scale
    ncav = 0
    for i in range(m):
        for j in range(n):
            fill[i, j] = 1.0
            blend[i, j] = 1.0
    if cav_mode != 1:
        return 0
    for j in range(1, n - 1):
        start = -1
        anycav = False
        for i in range(m):
            sv = 1.0 if fixed[i, j] else min(max((p[i, j] - p_cav) / width, 0.0), 1.0)
            blend[i, j] = sv
            if sv < 1.0:
                anycav = True
            elif start < 0:
                start = i
        if not anycav or start < 0:
            continue
        h_r = h[start, j]
        for k in range(1, m + 1):
            i = (start + k) % m
            if blend[i, j] < 1.0:
                f = h_r / h[i, j]
                fill[i, j] = f if f < 1.0 else 1.0
                ncav += 1
            else:
                h_r = h[i, j]
    for i in range(m):
        fill[i, 0] = fill[i, 1]
        fill[i, n - 1] = fill[i, n - 2]
        blend[i, 0] = blend[i, 1]
        blend[i, n - 1] = blend[i, n - 2]
    return ncav


@njit(cache=True)
def energy_fluxes(p, fixed, group, mu, mfac, dh, geo, state, trig, cav_mode, fth, fz, fend, phi,
                  fill, blend, h):
    """Face fluxes [m^3/s], end-face outflows, nodal dissipation [W], fill and film [m].

    ``fth[i, j]``: flux through the east face of node (i, j) (towards i+1, periodic);
    ``fz[i, j]``: through the north face (towards j+1), ``j < n-1``; ``fend[i, 0/1]``: outflow
    through the bearing end at ``j = 0`` / ``n-1`` (negative: inflow from the ambient).
    Dissipation is zero at the Dirichlet nodes of ``group`` (>= 0: deep grooves and holes,
    where the shear is negligible). ``fill``, ``blend``: see :func:`film_fill`. Returns the
    total dissipation [W].
    """
    m, n = p.shape
    c, radius, length, p_cav = geo[0], geo[1], geo[2], geo[4]
    x, y, tx, ty, omega = state[0], state[1], state[2], state[3], state[8]
    dtheta = 2.0 * math.pi / m
    dz = length / (n - 1)
    u = omega * radius
    _nodes_h(geo, state, dh, trig, h)
    film_fill(p, fixed, h, p_cav, cav_mode, fill, blend)
    r2dt2 = (radius * dtheta) ** 2
    dz2 = dz * dz
    for i in range(m):
        ip = i + 1 if i < m - 1 else 0
        cte, ste = trig[2, i], trig[3, i]
        for j in range(n):
            z = -0.5 * length + j * dz
            wj = 0.5 * dz if (j == 0 or j == n - 1) else dz
            h_e = c + 0.5 * (dh[i, j] + dh[ip, j]) - (x + tx * z) * cte - (y + ty * z) * ste
            iu = i if u >= 0.0 else ip
            sv = blend[iu, j]
            if sv < 1.0:
                hs = fill[iu, j] * h[iu, j]  # striated flow thickness
                if hs > h_e:
                    hs = h_e
                hc = sv * h_e + (1.0 - sv) * hs
            else:
                hc = h_e
            g = h_e * h_e * h_e * mfac[0, i, j] * r2dt2  # h^3 / (12 mu) at the face
            fth[i, j] = wj * (0.5 * u * hc - g * (p[ip, j] - p[i, j]) / (radius * dtheta))
            if j < n - 1:
                zn = z + 0.5 * dz
                h_n = (c + 0.5 * (dh[i, j] + dh[i, j + 1]) - (x + tx * zn) * trig[0, i]
                       - (y + ty * zn) * trig[1, i])
                gz = h_n * h_n * h_n * mfac[1, i, j] * dz2
                fz[i, j] = -radius * dtheta * gz * (p[i, j + 1] - p[i, j]) / dz
            else:
                fz[i, j] = 0.0
    total = 0.0
    for i in range(m):
        ip = i + 1 if i < m - 1 else 0
        im = i - 1 if i > 0 else m - 1
        for j in range(n):
            wj = 0.5 * dz if (j == 0 or j == n - 1) else dz
            area = radius * dtheta * wj
            dpt = (p[ip, j] - p[im, j]) / (2.0 * radius * dtheta)
            if j == 0:
                dpz = (p[i, 1] - p[i, 0]) / dz
            elif j == n - 1:
                dpz = (p[i, n - 1] - p[i, n - 2]) / dz
            else:
                dpz = (p[i, j + 1] - p[i, j - 1]) / (2.0 * dz)
            hh = h[i, j]
            mu_ = mu[i, j]
            if group[i, j] >= 0:
                phi[i, j] = 0.0
                continue
            fd = blend[i, j] + (1.0 - blend[i, j]) * fill[i, j]
            phi[i, j] = area * (fd * mu_ * u * u / hh
                                + hh * hh * hh / (12.0 * mu_) * (dpt * dpt + dpz * dpz))
            total += phi[i, j]
        # end faces: the half cells' mass balance
        imm = i - 1 if i > 0 else m - 1
        fend[i, 0] = fth[imm, 0] - fth[i, 0] - fz[i, 0]
        fend[i, 1] = fth[imm, n - 1] - fth[i, n - 1] + fz[i, n - 2]
    return total


@njit(cache=True)
def energy_solve(p, fixed, mu, mfac, dh, geo, state, trig, cav_mode, group, n_groups, params,
                 temp, tmix, stats, work):
    """Solve the film energy equation for the temperature field ``temp`` [K] (in/out).

    Parameters
    ----------
    p, fixed, mu, mfac, dh, geo, state, trig, cav_mode
        As for ``reynolds.film_force`` (converged pressure ``p`` [Pa], Dirichlet mask
        ``fixed`` of the pressure problem, viscosity field [Pa s] and its face factors).
    group : (m, n) int64
        -1 at free temperature nodes, else the index of the groove/hole the node belongs to.
    n_groups : int
    params : float64[11]
        ``[rho cp [J/(m^3 K)], k [W/(m K)], axial_conduction (0/1), h_bush, h_journal
        [W/(m^2 K)], T_bush, T_journal, T_supply [K], carry_over [-], tol [K], max_sweeps]``.
    temp : (m, n) float64
        Initial guess in, solution out [K].
    tmix : (max(n_groups, 1),) float64
        Mixing temperature of each group [K] (out).
    stats : float64[STATS_SIZE]
        Heat balance and flows (out), names in :data:`STATS`: powers [W] relative to the
        supply temperature, flows [m^3/s], outlet temperature [K], sweeps, last change [K].
    work : (9, m, n) float64 scratch.

    Returns
    -------
    status : int
        0 converged, 1 sweep limit reached.
    """
    m, n = p.shape
    radius, length = geo[1], geo[2]
    dtheta = 2.0 * math.pi / m
    dz = length / (n - 1)
    rho_cp, kcond, axial = params[0], params[1], params[2] != 0.0
    hb, hj, tb, tj, ts = params[3], params[4], params[5], params[6], params[7]
    lam, tol, max_sweeps = params[8], params[9], int(params[10])
    fth = work[0]
    fz = work[1]
    phi = work[2]
    fill = work[3]
    h = work[4]
    diag = work[5]
    src = work[6]
    fend = np.zeros((m, 2))
    blend = work[8]
    dis = energy_fluxes(p, fixed, group, mu, mfac, dh, geo, state, trig, cav_mode, fth, fz, fend,
                        phi, fill, blend, h)
    u = state[8] * radius
    # conduction conductances between rows j and j+1 (north faces) [W/K]
    gc = work[7]
    for i in range(m):
        for j in range(n):
            if axial and j < n - 1:
                gc[i, j] = kcond * 0.5 * (h[i, j] + h[i, j + 1]) * radius * dtheta / dz
            else:
                gc[i, j] = 0.0
    # diagonal and source of each free node (everything but the neighbour temperatures)
    created = 0.0
    fscale = 0.0
    for i in range(m):
        for j in range(n):
            a = abs(fth[i, j])
            if a > fscale:
                fscale = a
    floor = 1e-9 * rho_cp * max(fscale, 1e-300)
    for i in range(m):
        im = i - 1 if i > 0 else m - 1
        for j in range(n):
            if group[i, j] >= 0:
                diag[i, j] = 1.0
                src[i, j] = 0.0
                continue
            wj = 0.5 * dz if (j == 0 or j == n - 1) else dz
            area = radius * dtheta * wj
            fin = 0.0
            fout = 0.0
            fw = fth[im, j]
            fe = fth[i, j]
            if fw > 0.0:
                fin += fw
            else:
                fout -= fw
            if fe < 0.0:
                fin -= fe
            else:
                fout += fe
            if j > 0:
                fs = fz[i, j - 1]
                if fs > 0.0:
                    fin += fs
                else:
                    fout -= fs
            if j < n - 1:
                fn = fz[i, j]
                if fn < 0.0:
                    fin -= fn
                else:
                    fout += fn
            d = 0.0
            s = phi[i, j] + area * (hb * tb + hj * tj)
            if j == 0 or j == n - 1:
                fe_end = fend[i, 0] if j == 0 else fend[i, 1]
                if fe_end < 0.0:  # inflow from the ambient at the supply temperature
                    d += -rho_cp * fe_end
                    s += -rho_cp * fe_end * ts
            else:
                mp = fout - fin  # mass created in the cell (> 0) or destroyed (< 0)
                if mp > 0.0:
                    d += rho_cp * mp
                    s += rho_cp * mp * ts
                    created += mp
            d += rho_cp * fin + area * (hb + hj)
            if j > 0:
                d += gc[i, j - 1]
            if j < n - 1:
                d += gc[i, j]
            if d < floor:
                d = floor
            diag[i, j] = d
            src[i, j] = s
    # sweep order: start just downstream of the first Dirichlet column, or at 0
    start = 0
    for i in range(m):
        if group[i, n // 2] >= 0:
            ii = i
            while group[ii, n // 2] >= 0:
                ii = (ii + 1) % m
                if ii == i:
                    break
            start = ii
            break
    ng = n_groups if n_groups > 0 else 1
    q_arr = np.zeros(ng)
    h_arr = np.zeros(ng)
    q_dep = np.zeros(ng)
    for g in range(ng):
        if tmix[g] != tmix[g]:
            tmix[g] = ts
    status = 1
    sweeps = 0
    change = 0.0
    forward = u >= 0.0
    while sweeps < max_sweeps:
        sweeps += 1
        change = 0.0
        for k in range(m):
            i = (start + k) % m if forward else (start - 1 - k) % m
            ip = i + 1 if i < m - 1 else 0
            im = i - 1 if i > 0 else m - 1
            for j in range(n):
                g0 = group[i, j]
                if g0 >= 0:
                    told = temp[i, j]
                    temp[i, j] = tmix[g0]
                    dd = abs(temp[i, j] - told)
                    if dd > change:
                        change = dd
                    continue
                s = src[i, j]
                fw = fth[im, j]
                fe = fth[i, j]
                if fw > 0.0:
                    s += rho_cp * fw * temp[im, j]
                if fe < 0.0:
                    s -= rho_cp * fe * temp[ip, j]
                if j > 0:
                    fs = fz[i, j - 1]
                    if fs > 0.0:
                        s += rho_cp * fs * temp[i, j - 1]
                    s += gc[i, j - 1] * temp[i, j - 1]
                if j < n - 1:
                    fn = fz[i, j]
                    if fn < 0.0:
                        s -= rho_cp * fn * temp[i, j + 1]
                    s += gc[i, j] * temp[i, j + 1]
                t_new = s / diag[i, j]
                dd = abs(t_new - temp[i, j])
                if dd > change:
                    change = dd
                temp[i, j] = t_new
        # mixing temperatures of the grooves / holes from the fluxes across their boundary
        for g in range(ng):
            q_arr[g] = 0.0
            h_arr[g] = 0.0
            q_dep[g] = 0.0
        _group_exchange(fth, fz, group, temp, q_arr, h_arr, q_dep)
        for g in range(n_groups):
            qr = lam * q_arr[g]
            t_rec = h_arr[g] / q_arr[g] if q_arr[g] > 0.0 else ts
            if q_dep[g] > qr:
                tnew = (lam * h_arr[g] + (q_dep[g] - qr) * ts) / q_dep[g]
            else:
                tnew = t_rec if q_arr[g] > 0.0 else ts
            dd = abs(tnew - tmix[g])
            if dd > change:
                change = dd
            tmix[g] = tnew
        if change <= tol:
            status = 0
            break
    # heat balance relative to the supply temperature [W] and flows
    heat_to_g = 0.0
    heat_from_g = 0.0
    q_in = 0.0
    q_rec = 0.0
    q_arrive = 0.0
    for g in range(n_groups):
        heat_to_g += rho_cp * (h_arr[g] - q_arr[g] * ts)
        heat_from_g += rho_cp * q_dep[g] * (tmix[g] - ts)
        q_in += q_dep[g]
        q_rec += min(lam * q_arr[g], q_dep[g])
        q_arrive += q_arr[g]
    heat_side = 0.0
    heat_sink = 0.0
    heat_wall = 0.0
    q_side = 0.0
    out_q = q_arrive
    out_h = 0.0
    for g in range(n_groups):
        out_h += h_arr[g]
    for i in range(m):
        im = i - 1 if i > 0 else m - 1
        for j in range(n):
            if group[i, j] >= 0:
                continue
            wj = 0.5 * dz if (j == 0 or j == n - 1) else dz
            area = radius * dtheta * wj
            heat_wall += area * (hb * (temp[i, j] - tb) + hj * (temp[i, j] - tj))
            if j == 0 or j == n - 1:
                fe_end = fend[i, 0] if j == 0 else fend[i, 1]
                if fe_end > 0.0:
                    heat_side += rho_cp * fe_end * (temp[i, j] - ts)
                    q_side += fe_end
                    out_q += fe_end
                    out_h += fe_end * temp[i, j]
                else:
                    q_side += fe_end
            else:
                fin = 0.0
                fout = 0.0
                fw = fth[im, j]
                fe = fth[i, j]
                fin += fw if fw > 0.0 else 0.0
                fout += -fw if fw < 0.0 else 0.0
                fin += -fe if fe < 0.0 else 0.0
                fout += fe if fe > 0.0 else 0.0
                if j > 0:
                    fs = fz[i, j - 1]
                    fin += fs if fs > 0.0 else 0.0
                    fout += -fs if fs < 0.0 else 0.0
                if j < n - 1:
                    fn = fz[i, j]
                    fin += -fn if fn < 0.0 else 0.0
                    fout += fn if fn > 0.0 else 0.0
                mp = fout - fin
                if mp < 0.0:
                    heat_sink += rho_cp * (-mp) * (temp[i, j] - ts)
    stats[0] = dis
    stats[1] = heat_to_g
    stats[2] = heat_from_g
    stats[3] = heat_side
    stats[4] = heat_sink
    stats[5] = heat_wall
    stats[6] = q_in if n_groups > 0 else created
    stats[7] = q_side
    stats[8] = out_h / out_q if out_q > 0.0 else ts
    stats[9] = sweeps
    stats[10] = change
    stats[11] = created
    stats[12] = q_rec
    stats[13] = q_arrive
    return status


@njit(cache=True)
def _exchange(ga, gb, f, ta, tb, q_arr, h_arr, q_dep):
    """Book the flow ``f`` from a node of group ``ga`` to one of ``gb`` (< 0: the film) when it
    crosses into or out of a groove group: arriving flow and enthalpy, departing flow."""
    if ga < 0 and gb >= 0:
        if f > 0.0:
            q_arr[gb] += f
            h_arr[gb] += f * ta
        else:
            q_dep[gb] -= f
    elif ga >= 0 and gb < 0:
        if f > 0.0:
            q_dep[ga] += f
        else:
            q_arr[ga] -= f
            h_arr[ga] -= f * tb


@njit(cache=True)
def _group_exchange(fth, fz, group, temp, q_arr, h_arr, q_dep):
    """Flows arriving at each group from the film (with their enthalpy ``F T``) and leaving
    each group into the film [m^3/s]."""
    m, n = fth.shape
    for i in range(m):
        ip = i + 1 if i < m - 1 else 0
        for j in range(n):
            # face (i, j) -> (ip, j), then (i, j) -> (i, j + 1)
            _exchange(group[i, j], group[ip, j], fth[i, j], temp[i, j], temp[ip, j], q_arr,
                      h_arr, q_dep)
            if j < n - 1:
                _exchange(group[i, j], group[i, j + 1], fz[i, j], temp[i, j], temp[i, j + 1],
                          q_arr, h_arr, q_dep)
