"""Mass-conserving (JFO) cavitation timings against 'reynolds' (``python benchmarks/bench_jfo.py``).

Measures microseconds per solve on 64x16 and 121x21 (kernel only, as ``bench_bearing.py``):
cold (JFO: a loose Swift-Stieber solve plus the striated fill as the start) and warm (from
the converged (p, theta) of a state 1 % away, at ``ftol`` 1e-4 and 1e-5), for
- the paper-004 bearing (D 0.1 m, L 0.05 m, c 90 um, 0.02 Pa s) as a 360 deg bush fed by
  one 20 deg axial groove at 150 deg (well fed: JFO and Reynolds give the same film) and
  with two axial grooves at 0 and 180 deg, eps 0.3 at 3000 rpm;
- the paper-001 starved bearing (D 38 mm, L 20 mm, c 40.5 um, 28.3 mPa s, one 5 mm hole at
  180 deg, gauge supply 25 kPa, cavitation -2 kPa) at 140 Hz, 800 N equilibrium position;
and milliseconds per equilibrium + 8 coefficients (JFO: central differences, 8 extra
solves; Newton uses 4 per iteration). Best of 7 repeats of a loop (see bench_bearing.py).
"""

from __future__ import annotations

import math

import numpy as np
from bench_bearing import per_call  # best-of-7 timing loop (run from the repository root)

from uqrotor.physics.bearing import BearingGeometry, Grid, JournalBearing, SupplyHole


def cases():
    d4 = dict(diameter=0.1, length=0.05, radial_clearance=90e-6)
    om4 = 3000 * 2 * math.pi / 60
    one = BearingGeometry(**d4, layout="two-axial-groove", groove_angles_deg=(150.0,))
    two = BearingGeometry(**d4, layout="two-axial-groove")
    starved = BearingGeometry(diameter=0.038, length=0.020, radial_clearance=40.5e-6,
                              supply_holes=(SupplyHole(diameter=5e-3, angle_deg=180.0),),
                              supply_pressure=25e3, cavitation_pressure=-2e3)
    eps = 0.3
    pos4 = (0.5 * eps * 90e-6, -math.sqrt(0.75) * eps * 90e-6)
    return [("004 one groove 150", one, 0.02, om4, pos4, 1373.0),
            ("004 two grooves", two, 0.02, om4, pos4, 1373.0),
            ("001 starved hole", starved, 0.0283, 2 * math.pi * 140.0, None, 800.0)]


def solve_times(geom, mu, omega, pos, load, grid, cavitation, ftol):
    b = JournalBearing(geom, mu, grid=grid, cavitation=cavitation, force_tolerance=ftol)
    prob = b.problem
    if pos is None:
        op = JournalBearing(geom, mu, grid=grid, cavitation="jfo").equilibrium(load, omega)
        pos = (op.x, op.y)
    x, y = pos
    state = prob.state_vector(x, y, 0, 0, omega)
    state2 = prob.state_vector(1.01 * x, 1.01 * y, 0, 0, omega)
    sol = prob.solve(x, y, 0, 0, omega, warm_start=False)
    p0 = sol.pressure.copy()
    th0 = None if sol.film_fraction is None else sol.film_fraction.copy()
    sweeps = {}

    def cold():
        p = prob.initial_pressure()
        th = None if th0 is None else np.ones_like(th0)
        sweeps["cold"] = prob._kernel(p, state, True, theta=th)[4]

    def warm():
        p = p0.copy()
        th = None if th0 is None else th0.copy()
        sweeps["warm"] = prob._kernel(p, state2, False, fast=True, theta=th)[4]

    return per_call(cold, 100), per_call(warm, 100), sweeps, b


def main():
    print(__doc__.split("\n")[0])
    print(f"\n{'case':20s} {'grid':7s} {'ftol':>5s} {'cavitation':10s} {'cold us':>8s} "
          f"{'warm us':>8s} {'sweeps c/w':>11s} {'warm JFO/Reynolds':>18s}")
    for name, geom, mu, omega, pos, load in cases():
        for grid in (Grid(64, 16), Grid(121, 21)):
            for ftol in (1e-4, 1e-5):
                warm_r = None
                for cav in ("reynolds", "jfo"):
                    try:
                        cold, warm, sw, _ = solve_times(geom, mu, omega, pos, load, grid, cav,
                                                        ftol)
                    except Exception as exc:  # noqa: BLE001 - report and go on
                        print(f"{name:20s} {str(grid):7s} {ftol:5.0e} {cav:10s} failed: "
                              f"{type(exc).__name__}: {str(exc)[:60]}")
                        continue
                    ratio = "" if warm_r is None else f"{warm / warm_r:18.1f}"
                    if cav == "reynolds":
                        warm_r = warm
                    print(f"{name:20s} {str(grid):7s} {ftol:5.0e} {cav:10s} {cold * 1e6:8.1f} "
                          f"{warm * 1e6:8.1f} {sw['cold']:5d}/{sw['warm']:<5d} {ratio}")
    print("\nequilibrium + 8 coefficients (ms), default grid:")
    for name, geom, mu, omega, _, load in cases():
        row = []
        for cav in ("reynolds", "jfo"):
            b = JournalBearing(geom, mu, cavitation=cav)
            t = per_call(lambda b=b, w=load, om=omega: b.equilibrium(w, om), 3, repeat=3)
            row.append(f"{cav} {t * 1e3:7.2f}")
        print(f"  {name:20s} {str(b.grid):7s} " + "   ".join(row))


if __name__ == "__main__":
    main()
