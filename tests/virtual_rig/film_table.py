"""The virtual rig's own finite-length film: a force table of the Reynolds equation.

Isoviscous, incompressible Reynolds film with Swift-Stieber cavitation at ambient pressure and
no supply pressure: the right-hand side ``6 mu R^2 (omega dh/dtheta + 2 dh/dt)`` with
``h = c - x cos(theta) - y sin(theta)`` is ``6 mu R^2 (u_x sin(theta) - u_y cos(theta))`` with

    u = (omega x - 2 v_y,  omega y + 2 v_x)                              [m/s]

so the pressure, a linear complementarity problem homogeneous of degree one in the
right-hand side, depends on the journal state only through the position and ``u``:

    F = mu |u| R^3 L / c^3  g(eps, phi, delta)

with ``eps = |r| / c``, ``phi`` the angle of the journal position from +x, ``delta`` the angle
of ``u`` relative to ``phi``, and ``g = (g_r, g_t)`` the force along and across ``r``. ``g``
depends on the bearing only through L/D and the bush layout (grooves), so one table serves a
bearing whatever its clearance, diameter or viscosity (a clearance scatter or wear, a
viscosity change or a THD viscosity only rescale it). Plain bushes: ``g`` does not depend on
``phi``; two axial grooves at 0 and 180 deg: period pi in ``phi``.

The table is filled once by uqrotor's finite-length Reynolds solver on a finer grid than
the diagnosing models use (``GRID``, tolerance 1e-7) and interpolated by tensor-product
Catmull-Rom cubics (periodic in ``phi`` and ``delta``), on ``g (1 - eps^2)^1.5`` (smooth up
to the largest tabulated ``eps``). The reduction itself is checked in
``tests/diagnosis/test_virtual_rig.py`` (same ``u`` -> same force) and the table against
direct solves (force and stiffness).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numba import njit

TABLE_DIR = Path(__file__).resolve().parent / "tables"
GRID = "120x30"
EPS_MAX = 0.95
N_XI, N_DELTA, N_PHI = 48, 64, 36
_SCALE_POWER = 1.5


def eps_nodes(n: int = N_XI) -> np.ndarray:
    """Eccentricity nodes ``EPS_MAX (1 - (1 - xi)^1.6)``, xi uniform: dense toward EPS_MAX."""
    xi = np.linspace(0.0, 1.0, n)
    return EPS_MAX * (1.0 - (1.0 - xi) ** 1.6)


def table_name(layout: str, l_over_d: float, groove_width_deg: float) -> str:
    tag = "full" if layout == "full" else f"groove{groove_width_deg:g}"
    return f"{tag}_LD{l_over_d:.4f}"


def build_table(layout: str, l_over_d: float, groove_width_deg: float = 20.0,
                grid: str = GRID, progress=None) -> dict:
    """Fill the table with uqrotor's finite Reynolds solver (slow: minutes for grooves)."""
    from uqrotor import JournalBearing

    diameter, c, mu, w_ref = 0.1, 1e-4, 1.0, 100.0
    length = l_over_d * diameter
    r = 0.5 * diameter
    bearing = JournalBearing.from_dimensions(
        diameter=diameter, length=length, radial_clearance=c, viscosity=mu, layout=layout,
        groove_width_deg=groove_width_deg, grid=grid, tolerance=1e-7)
    eps = eps_nodes()
    eps_eval = eps.copy()
    eps_eval[0] = 1e-4
    deltas = np.linspace(-math.pi, math.pi, N_DELTA, endpoint=False)
    n_phi = 1 if layout == "full" else N_PHI
    phis = np.linspace(0.0, math.pi, n_phi, endpoint=False) if n_phi > 1 else np.zeros(1)
    g = np.zeros((n_phi, eps.size, N_DELTA, 2))
    scale = mu * w_ref * c * r ** 3 * length / c ** 3          # |u| = w_ref c
    done = 0
    for k, phi in enumerate(phis):
        for i, e in enumerate(eps_eval):
            x, y = e * c * math.cos(phi), e * c * math.sin(phi)
            for j, d in enumerate(deltas):
                gam = phi + d
                ux, uy = w_ref * c * math.cos(gam), w_ref * c * math.sin(gam)
                vx, vy = 0.5 * (uy - w_ref * y), 0.5 * (w_ref * x - ux)
                fx, fy = bearing.force(x, y, vx, vy, w_ref)
                fr = fx * math.cos(phi) + fy * math.sin(phi)
                ft = -fx * math.sin(phi) + fy * math.cos(phi)
                g[k, i, j] = (fr / scale, ft / scale)
            done += 1
            if progress is not None:
                progress(done / (n_phi * eps.size))
    smooth = g * ((1.0 - eps ** 2) ** _SCALE_POWER)[None, :, None, None]
    return {"eps": eps, "delta0": deltas[0], "n_phi": n_phi, "phi_period": math.pi,
            "table": smooth, "layout": layout, "l_over_d": l_over_d,
            "groove_width_deg": groove_width_deg, "grid": grid}


def load_table(layout: str, l_over_d: float, groove_width_deg: float = 20.0,
               build: bool = False) -> dict:
    """The cached table (``tables/<name>.npz``); ``build=True`` fills a missing one."""
    path = TABLE_DIR / (table_name(layout, l_over_d, groove_width_deg) + ".npz")
    if not path.is_file():
        if not build:
            raise FileNotFoundError(f"film table {path.name} missing: run "
                                    "python tests/virtual_rig/make_truths.py --tables")
        data = build_table(layout, l_over_d, groove_width_deg)
        TABLE_DIR.mkdir(exist_ok=True)
        np.savez_compressed(path, eps=data["eps"], table=data["table"].astype(np.float32),
                            meta=np.array([data["delta0"], data["n_phi"], data["phi_period"],
                                           l_over_d, groove_width_deg]),
                            layout=np.array(layout), grid=np.array(data["grid"]))
    with np.load(path) as z:
        meta = z["meta"]
        return {"eps": z["eps"].copy(), "table": z["table"].astype(np.float64),
                "delta0": float(meta[0]), "n_phi": int(meta[1]), "phi_period": float(meta[2]),
                "layout": str(z["layout"]),
                "l_over_d": float(meta[3]), "groove_width_deg": float(meta[4]),
                "grid": str(z["grid"])}


# ------------------------------------------------------------------------- numba evaluation

@njit(cache=True)
def _cr_weights(t):
    """Catmull-Rom weights of the four nodes around a cell, local coordinate t in [0, 1]."""
    t2 = t * t
    t3 = t2 * t
    return (-0.5 * t3 + t2 - 0.5 * t, 1.5 * t3 - 2.5 * t2 + 1.0,
            -1.5 * t3 + 2.0 * t2 + 0.5 * t, 0.5 * t3 - 0.5 * t2)


@njit(cache=True)
def _xi_of_eps(e, eps_max, n):
    """Fractional node index of eps (inverse of eps_nodes)."""
    r = 1.0 - e / eps_max
    if r < 0.0:
        r = 0.0
    xi = 1.0 - r ** (1.0 / 1.6)
    return xi * (n - 1)


@njit(cache=True)
def table_g(table, eps_max, delta0, n_phi, phi_period, e, phi, delta):
    """Interpolated ``g (1 - eps^2)^1.5`` -> ``g`` at (eps, phi, delta); (g_r, g_t)."""
    n_e = table.shape[1]
    n_d = table.shape[2]
    s = _xi_of_eps(min(e, eps_max), eps_max, n_e)
    i0 = int(math.floor(s))
    if i0 > n_e - 2:
        i0 = n_e - 2
    te = s - i0
    we = _cr_weights(te)
    dd = 2.0 * math.pi / n_d
    sd = (delta - delta0) / dd
    sd = sd - n_d * math.floor(sd / n_d)
    j0 = int(math.floor(sd))
    wd = _cr_weights(sd - j0)
    if n_phi > 1:
        dp = phi_period / n_phi
        sp = phi / dp
        sp = sp - n_phi * math.floor(sp / n_phi)
        k0 = int(math.floor(sp))
        wp = _cr_weights(sp - k0)
        nk = 4
    else:
        k0 = 0
        wp = (0.0, 1.0, 0.0, 0.0)
        nk = 1
    gr = 0.0
    gt = 0.0
    for a in range(nk):
        if n_phi > 1:
            k = (k0 - 1 + a) % n_phi
            wa = wp[a]
        else:
            k = 0
            wa = 1.0
        for b in range(4):
            i = i0 - 1 + b
            sign = 1.0
            shift = 0
            if i < 0:
                # -eps at phi is +eps at phi + pi (= phi: period pi or no phi dependence),
                # with delta - pi and the radial/tangential directions reversed
                i = -i
                sign = -1.0
                shift = n_d // 2
            if i > n_e - 1:
                i = n_e - 1
            for cidx in range(4):
                j = (j0 - 1 + cidx + shift) % n_d
                w = sign * wa * we[b] * wd[cidx]
                gr += w * table[k, i, j, 0]
                gt += w * table[k, i, j, 1]
    f = (1.0 - min(e, 0.999) ** 2) ** 1.5
    return gr / f, gt / f


@njit(cache=True)
def film_force(table, eps_max, delta0, n_phi, phi_period, mu, radius, length, c,
               x, y, vx, vy, omega):
    """Film force (Fx, Fy) [N] on the journal at (x, y) [m], (vx, vy) [m/s], omega [rad/s]."""
    ux = omega * x - 2.0 * vy
    uy = omega * y + 2.0 * vx
    umag = math.hypot(ux, uy)
    if umag == 0.0:
        return 0.0, 0.0
    r = math.hypot(x, y)
    e = r / c
    if r > 0.0:
        phi = math.atan2(y, x)
    else:
        phi = math.atan2(uy, ux)
    gam = math.atan2(uy, ux)
    delta = gam - phi
    gr, gt = table_g(table, eps_max, delta0, n_phi, phi_period, e, phi, delta)
    s = mu * umag * radius ** 3 * length / c ** 3
    cp, sp = math.cos(phi), math.sin(phi)
    return s * (gr * cp - gt * sp), s * (gr * sp + gt * cp)
