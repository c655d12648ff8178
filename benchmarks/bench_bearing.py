"""Bearing-core timings, printed as one table (run: ``python benchmarks/bench_bearing.py``).

Measures, for the paper-004 bearing (D 0.1 m, L 0.05 m, c 90 um, 0.02 Pa s, 1373 N):
- microseconds per Reynolds solve on 64x16 and 121x21, cold (short-bearing initial field) and
  warm (from the converged field of a state 1 % away), kernel only and through the API;
- milliseconds per equilibrium + 8 coefficients per speed point (1000 ... 7000 rpm);
- ratios against the short-bearing closed form (one force evaluation) and against a reference
  implementation: SciPy's sparse direct solve of the same discrete system without
  cavitation (the fastest general-purpose route; it cannot project, so it solves an easier
  problem).
Targets (issue 2, this 2-core machine): 64x16 cold <= 50 us, warm <= 25 us; equilibrium +
coefficients <= 5 ms per point. ``tol`` is the SOR tolerance of cold solves, equilibrium and
coefficients (default 1e-5); ``ftol`` that of the warm-started force path used in time stepping
(``force_tolerance``, default 1e-4: a 1e-4 force error is 20-300x below the discretisation
error of these grids).

Timings are the best of 7 repeats of a loop (as ``timeit`` recommends: other load on the
machine, and this shared VM's slow phases, only ever add time, so the minimum is the
reproducible number); the median is printed beside the warm solves to show the spread.
"""

from __future__ import annotations

import math
import statistics
import time

import numpy as np
import scipy.sparse.linalg as spla

from uqrotor.kernels.short_bearing import short_bearing_force
from uqrotor.physics.bearing import BearingGeometry, Grid, JournalBearing
from uqrotor.physics.bearing.reynolds import sparse_operator

D, L, C, MU, W = 0.1, 0.05, 90e-6, 0.02, 1373.0
OMEGA = 3000 * 2 * math.pi / 60


def per_call(fn, n, repeat=7, spread=False):
    """Seconds per call: best of ``repeat`` loops of ``n`` calls (and the median if
    ``spread``)."""
    fn()
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(n):
            fn()
        times.append((time.perf_counter() - t) / n)
    if spread:
        return min(times), statistics.median(times)
    return min(times)


def reynolds_times(layout, grid, tol, ftol):
    geom = BearingGeometry(diameter=D, length=L, radial_clearance=C, layout=layout)
    b = JournalBearing(geom, MU, grid=grid, tolerance=tol, force_tolerance=ftol)
    prob = b.problem
    op = b.equilibrium(W, OMEGA)
    x, y = op.x, op.y
    state = prob.state_vector(x, y, 0, 0, OMEGA)
    state2 = prob.state_vector(1.01 * x, 1.01 * y, 0, 0, OMEGA)
    state3 = prob.state_vector(1.001 * x, 1.001 * y, 0, 0, OMEGA)
    converged = prob.solve(x, y, 0, 0, OMEGA, warm_start=False).pressure.copy()
    sweeps = {}

    def cold():
        p = prob.initial_pressure()
        out = prob._kernel(p, state, True)
        sweeps["cold"] = out[4]

    def warm():
        p = converged.copy()
        out = prob._kernel(p, state2, False, fast=True)
        sweeps["warm"] = out[4]

    def warm_small():
        p = converged.copy()
        out = prob._kernel(p, state3, False, fast=True)
        sweeps["warm_small"] = out[4]

    def api_cold():
        prob.solve(x, y, 0, 0, OMEGA, warm_start=False)

    def api_warm():
        b.problem._warm = converged.copy()
        b.force(1.01 * x, 1.01 * y, 0.0, 0.0, OMEGA)

    warm_best, warm_median = per_call(warm, 400, spread=True)
    return {"cold": per_call(cold, 400), "warm": warm_best, "warm_median": warm_median,
            "warm_small": per_call(warm_small, 400),
            "api_cold": per_call(api_cold, 400), "api_warm": per_call(api_warm, 400),
            "sweeps": sweeps, "b": b, "x": x, "y": y}


def direct_reference(b, x, y):
    """SciPy sparse LU of the same operator, no cavitation (assembly excluded)."""
    from uqrotor.kernels import reynolds as kr
    prob = b.problem
    m, n = prob.grid.shape
    state = prob.state_vector(x, y, 0, 0, OMEGA)
    work = np.empty((9, m, n))
    kr.assemble(prob.geo, state, prob.extra_thickness, prob._mfac, prob.trig, work[0],
                work[1], work[2], n)
    ge, gn, rhs = work[0], work[1], work[2]
    free = ~prob.boundary.fixed.astype(bool)
    a = sparse_operator(ge, gn, free)
    f = free.ravel()
    a = a[f][:, f].tocsc()
    b_vec = rhs.ravel()[f]
    return per_call(lambda: spla.spsolve(a, b_vec), 200)


def main():
    print(__doc__.split("\n")[0])
    short = per_call(lambda: short_bearing_force(1e-5, -4e-5, 0.0, 0.0, OMEGA, 0.05, 0.05,
                                                 C, MU), 20000)
    print(f"short-bearing closed form: {short * 1e6:.2f} us per force\n")
    print("warm: from the converged field of a state 1 % (0.1 %) away; API: through the "
          "validated Python calls\n")
    print(f"{'layout':18s} {'grid':7s} {'tol':>5s} {'ftol':>5s} {'cold us':>8s} {'warm us':>8s} "
          f"{'(median)':>8s} {'(0.1%)':>7s} "
          f"{'API cold':>9s} {'API warm':>9s} {'sweeps c/w':>11s} {'cold/short':>10s} "
          f"{'LU (no cav) us':>15s}")
    results = {}
    # (layout, grid, tolerance of cold/API solves, force_tolerance of the warm force path)
    cases = [("full", Grid(64, 16), 1e-5, 1e-4), ("full", Grid(64, 16), 1e-5, 1e-5),
             ("full", Grid(121, 21), 1e-5, 1e-4), ("full", Grid(121, 21), 1e-5, 1e-5),
             ("two-axial-groove", Grid(72, 17), 1e-5, 1e-4),
             ("two-axial-groove", Grid(144, 33), 1e-5, 1e-4)]
    for layout, grid, tol, ftol in cases:
        r = reynolds_times(layout, grid, tol, ftol)
        lu = direct_reference(r["b"], r["x"], r["y"])
        results[(layout, str(grid), tol)] = r
        print(f"{layout:18s} {str(grid):7s} {tol:5.0e} {ftol:5.0e} {r['cold'] * 1e6:8.1f} "
              f"{r['warm'] * 1e6:8.1f} {r['warm_median'] * 1e6:8.1f} {r['warm_small'] * 1e6:7.1f} "
              f"{r['api_cold'] * 1e6:9.1f} {r['api_warm'] * 1e6:9.1f} "
              f"{r['sweeps']['cold']:5d}/{r['sweeps']['warm']:<5d} "
              f"{r['cold'] / short:10.0f} {lu * 1e6:15.1f}")
    print("\nequilibrium + 8 coefficients per speed point (ms), 1000 ... 7000 rpm:")
    for layout, grid in (("full", Grid(64, 16)), ("two-axial-groove", Grid(72, 17)),
                         ("two-axial-groove", None)):
        geom = BearingGeometry(diameter=D, length=L, radial_clearance=C, layout=layout)
        b = JournalBearing(geom, MU, grid=grid)
        b.equilibrium(W, OMEGA)
        ts = []
        for rpm in range(1000, 7001, 1000):
            om = rpm * 2 * math.pi / 60
            ts.append(per_call(lambda om=om, b=b: b.equilibrium(W, om), 5, repeat=3))
        sb = JournalBearing(geom, MU, model="short")
        t_short = per_call(lambda sb=sb: sb.equilibrium(W, OMEGA), 50)
        print(f"  {layout:18s} {str(b.grid):7s} mean {np.mean(ts) * 1e3:6.2f}  max "
              f"{np.max(ts) * 1e3:6.2f}   (short model {t_short * 1e3:.2f} ms, ratio "
              f"{np.mean(ts) / t_short:.1f})")


if __name__ == "__main__":
    main()
