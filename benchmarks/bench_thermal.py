"""Thermal-bearing timings, printed as one table (run: ``python benchmarks/bench_thermal.py``).

The paper-004 bearing (D 0.1 m, L 0.05 m, c 90 um, two axial grooves, 1373 N; oil 0.02 Pa s
at a 40 C supply, beta 0.03 1/K, rho 860, cp 2000, k 0.13), on the 64x16 grid of the issue and
on the default 72x17: milliseconds per speed point for equilibrium + 8 coefficients with the
isothermal, effective and THD (adiabatic) models, with eps, T_max and the fixed-point
iterations. Target (issue 3, this 2-core machine): THD <= 50 ms per point. ROSS 3.1.0's THD
engine takes 0.5-2.5 s ('full') and 1.3-4.3 s ('adiabatic') per point for this bearing.
Every equilibrium starts from the supply temperature (no continuation between speeds).
Timings are medians of 5 repeats after a warm-up (JIT compilation excluded); other load on
the machine shows.
"""

from __future__ import annotations

import math
import statistics
import sys
import time

from uqrotor.physics.bearing import BearingGeometry, JournalBearing, user_oil

W = 1373.0
SPEEDS_RPM = (1000, 2000, 4000, 7000)
OIL = user_oil(0.02, beta=0.03, density=860.0, specific_heat=2000.0, conductivity=0.13)


def point_time(bearing, rpm, repeat=5):
    omega = rpm * 2 * math.pi / 60
    op = bearing.equilibrium(W, omega)
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        op = bearing.equilibrium(W, omega)
        times.append(time.perf_counter() - t)
    return statistics.median(times), op


def main(grids=("64x16", "72x17")) -> None:
    geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6,
                           layout="two-axial-groove")
    print("equilibrium + 8 coefficients per speed point, paper-004 bearing, medians of 5")
    print(f"{'grid':7s} {'model':10s} {'rpm':>5s} {'ms':>7s} {'eps':>6s} {'T_max C':>8s} "
          f"{'iter':>5s} {'Newton':>6s}")
    for grid in grids:
        for thermal in ("isothermal", "effective", "thd"):
            b = JournalBearing(geom, lubricant=OIL, thermal=thermal, grid=grid,
                               supply_temperature=313.15)
            for rpm in SPEEDS_RPM:
                dt, op = point_time(b, rpm)
                tmax = (f"{op.max_temperature - 273.15:8.1f}" if op.thermal_iterations
                        else "       -")
                it = f"{op.thermal_iterations:5d}" if op.thermal_iterations else "    -"
                print(f"{grid:7s} {thermal:10s} {rpm:5d} {dt * 1e3:7.1f} "
                      f"{op.eccentricity_ratio:6.3f} {tmax} {it} {op.iterations:6d}")


if __name__ == "__main__":
    main(tuple(sys.argv[1:]) or ("64x16", "72x17"))
