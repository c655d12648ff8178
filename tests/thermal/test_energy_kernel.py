"""The numba energy kernel against a slow NumPy twin (fluxes and a direct linear solve)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.kernels import energy as ke
from uqrotor.physics.bearing import BearingGeometry, JournalBearing
from uqrotor.physics.bearing.lubricant import user_oil
from uqrotor.physics.bearing.thermal import THDModel, ThermalSolver


def twin_fluxes(prob, p, x, y, omega, group):
    """Readable NumPy version of energy_fluxes + film_fill (aligned journal)."""
    g = prob.geometry
    m, n = p.shape
    r, c, length = g.radius, g.radial_clearance, g.length
    dth, dz = 2 * math.pi / m, length / (n - 1)
    th = prob.theta
    the = th + 0.5 * dth
    h = c - x * np.cos(th)[:, None] - y * np.sin(th)[:, None] + 0 * p
    h_e = c - x * np.cos(the)[:, None] - y * np.sin(the)[:, None] + 0 * p
    mu = prob.viscosity
    mu_e = 0.5 * (mu + np.roll(mu, -1, axis=0))
    mu_n = 0.5 * (mu[:, :-1] + mu[:, 1:])
    w = np.full(n, dz)
    w[[0, -1]] = 0.5 * dz
    scale = max(np.abs(p).max(), 1.0)
    s = np.clip((p - g.cavitation_pressure) / (ke.CAV_BLEND * scale), 0, 1)
    s[prob.boundary.fixed.astype(bool)] = 1.0
    fill = np.ones_like(p)
    for j in range(1, n - 1):
        if (s[:, j] < 1).any() and (s[:, j] == 1).any():
            start = int(np.argmax(s[:, j] == 1))
            h_r = h[start, j]
            for k in range(1, m + 1):
                i = (start + k) % m
                if s[i, j] < 1:
                    fill[i, j] = min(h_r / h[i, j], 1.0)
                else:
                    h_r = h[i, j]
    for arr in (fill, s):
        arr[:, 0], arr[:, -1] = arr[:, 1], arr[:, -2]
    u = omega * r
    hs = np.minimum(fill * h, h_e)
    hc = np.where(s < 1, s * h_e + (1 - s) * hs, h_e)
    fth = w * (0.5 * u * hc - h_e**3 / (12 * mu_e) * (np.roll(p, -1, axis=0) - p) / (r * dth))
    h_n = 0.5 * (h[:, :-1] + h[:, 1:])  # aligned journal: exact face value
    fz = -r * dth * h_n**3 / (12 * mu_n) * (p[:, 1:] - p[:, :-1]) / dz
    dpt = (np.roll(p, -1, axis=0) - np.roll(p, 1, axis=0)) / (2 * r * dth)
    dpz = np.gradient(p, dz, axis=1)
    dpz[:, 0] = (p[:, 1] - p[:, 0]) / dz
    dpz[:, -1] = (p[:, -1] - p[:, -2]) / dz
    fd = s + (1 - s) * fill
    phi = r * dth * w * (fd * mu * u * u / h + h**3 / (12 * mu) * (dpt**2 + dpz**2))
    phi[group >= 0] = 0.0
    return fth, fz, phi, h


def twin_solve(prob, p, x, y, omega, group, ngroups, params):
    """Assemble the linear energy system (free nodes + groove mixing temperatures), solve it."""
    rho_cp, k, axial, hb, hj, tb, tj, ts, lam = params[:9]
    fth, fz, phi, h = twin_fluxes(prob, p, x, y, omega, group)
    m, n = p.shape
    g = prob.geometry
    dth, dz = 2 * math.pi / m, g.length / (n - 1)
    nun = m * n + ngroups
    a = np.zeros((nun, nun))
    b = np.zeros(nun)

    def idx(i, j):
        gg = group[i % m, j]
        return m * n + gg if gg >= 0 else (i % m) * n + j

    for i in range(m):
        for j in range(n):
            row = i * n + j
            if group[i, j] >= 0:
                a[row, row] = 1.0
                a[row, m * n + group[i, j]] = -1.0
                continue
            wj = 0.5 * dz if j in (0, n - 1) else dz
            area = g.radius * dth * wj
            # faces: (flux out of the cell, neighbour)
            faces = [(fth[i, j], (i + 1, j)), (-fth[i - 1, j], (i - 1, j))]
            if j < n - 1:
                faces.append((fz[i, j], (i, j + 1)))
            if j > 0:
                faces.append((-fz[i, j - 1], (i, j - 1)))
            out = sum(max(f, 0) for f, _ in faces)
            inn = sum(max(-f, 0) for f, _ in faces)
            for f, nb in faces:
                if f < 0:
                    a[row, row] += -rho_cp * f
                    a[row, idx(*nb)] -= -rho_cp * f
            if j in (0, n - 1):
                end = inn - out  # outflow through the bearing end
                if end < 0:
                    a[row, row] += -rho_cp * end
                    b[row] += -rho_cp * end * ts
            elif out - inn > 0:
                a[row, row] += rho_cp * (out - inn)
                b[row] += rho_cp * (out - inn) * ts
            a[row, row] += area * (hb + hj)
            b[row] += phi[i, j] + area * (hb * tb + hj * tj)
            if axial:
                for jj in (j - 1, j + 1):
                    if 0 <= jj < n:
                        gc = k * 0.5 * (h[i, j] + h[i, jj]) * g.radius * dth / dz
                        a[row, row] += gc
                        a[row, idx(i, jj)] -= gc
    branches = []
    # groove mixing: q_dep T_mix = lam sum(F_arr T_up) + (q_dep - lam q_arr) T_s
    for gg in range(ngroups):
        row = m * n + gg
        q_arr = q_dep = 0.0
        arr_terms = []
        for i in range(m):
            for j in range(n):
                ip = (i + 1) % m
                pairs = [((i, j), (ip, j), fth[i, j])]
                if j < n - 1:
                    pairs.append(((i, j), (i, j + 1), fz[i, j]))
                for (ia, ja), (ib, jb), f in pairs:
                    ga, gb = group[ia, ja], group[ib, jb]
                    if ga < 0 and gb == gg:
                        if f > 0:
                            q_arr += f
                            arr_terms.append((f, idx(ia, ja)))
                        else:
                            q_dep -= f
                    elif ga == gg and gb < 0:
                        if f > 0:
                            q_dep += f
                        else:
                            q_arr -= f
                            arr_terms.append((-f, idx(ib, jb)))
        if q_dep > lam * q_arr:  # fresh oil makes up the difference
            a[row, row] = q_dep
            for f, col in arr_terms:
                a[row, col] -= lam * f
            b[row] = (q_dep - lam * q_arr) * ts
        else:  # more hot oil arrives than leaves: the groove holds the arriving mix
            a[row, row] = q_arr
            for f, col in arr_terms:
                a[row, col] -= f
        branches.append(q_dep > lam * q_arr)
    sol = np.linalg.solve(a, b)
    return sol[: m * n].reshape(m, n), sol[m * n:], phi, branches


def test_energy_kernel_matches_the_numpy_twin():
    """Eccentric two-groove bearing with every term on (walls, axial conduction, carry-over
    0.7, cavitation): kernel temperatures equal the direct solve of the same discrete system
    to the Gauss-Seidel tolerance (1e-9 K asked; 1e-6 K allowed for round-off in sums)."""
    g = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6,
                        layout="two-axial-groove")
    oil = user_oil(0.02, beta=0.03)
    model = THDModel(bush_htc=800.0, journal_htc=300.0, bush_temperature=320.0,
                     carry_over=0.7, energy_tolerance=1e-9)
    b = JournalBearing(g, lubricant=oil, thermal=model, grid="36x9")
    x, y, omega = 20e-6, -45e-6, 300.0
    sol = b.problem.solve(x, y, 0.0, 0.0, omega)
    ts = b.thermal
    assert isinstance(ts, ThermalSolver)
    tsol = ts.temperature(sol.pressure, x, y, omega)
    t_twin, mix_twin, phi, branches = twin_solve(b.problem, sol.pressure, x, y, omega, ts.group,
                                       ts.n_groups, ts.params)
    assert (sol.pressure == 0).sum() > 20  # the cavitated zone is exercised
    assert ts.n_groups == 2
    assert sorted(branches) == [False, True]  # both mixing branches are exercised
    assert tsol.power_loss == pytest.approx(phi.sum(), rel=1e-12)
    assert np.max(np.abs(tsol.temperature - t_twin)) < 1e-6
    assert np.max(np.abs(tsol.mixing_temperatures - mix_twin)) < 1e-6
    # every term of the balance is active and it closes (round-off)
    hb = tsol.heat_balance
    assert hb["walls"] > 0.05 * hb["dissipation"]
    assert hb["relative_error"] < 1e-8
