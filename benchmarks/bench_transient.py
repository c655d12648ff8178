"""Benchmark: 2-s transient of a rigid rotor on two bearings at 100 Hz (issue 4, sec. 8).

Targets (one core): short-bearing forces (numba path) <= 0.1 s; finite-length 64x16
bearings (Python path, warm-started SOR at every RK stage) <= 8 s. Prints the times and
their ratios to the targets (< 1 is within target). Run on demand::

    PYTHONPATH=. python benchmarks/bench_transient.py [--skip-finite] [--t-end 2.0]

Model: paper-004 bearings (D 0.1 m, L 0.05 m, c 90 um, 0.02 Pa s), rigid rotor 280 kg,
unbalance 0.0257 kg at 0.18 m at mid-span shared by the two journals, RK4 with
dt = 2e-4 s (50 steps per revolution; film stiffness and damping eigenvalues |lambda| dt
< 0.2, far inside RK4's stability limit 2.8), every 10th step stored. The short-bearing run
is compared with a dt = 1e-5 s reference: the journal positions agree to ~1e-4 um on a
28 um orbit, so the step is not the accuracy limit.
The first (compiling) run of the numba path is excluded: numba caches to disk.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from uqrotor.physics.loads import Unbalance
from uqrotor.solvers.transient import ShortBearing, rigid_rotor, simulate_transient

SPEED = 2 * np.pi * 100.0   # rad/s
DT = 2e-4                   # s: 50 steps per revolution, see the docstring
TARGET_SHORT = 0.1          # s
TARGET_FINITE = 8.0         # s


def _model(bearing):
    half = 0.5 * 0.0257
    return rigid_rotor(280.0, bearing).with_loads(
        unbalances=[Unbalance(half, 0.18, 0.0, 0, 1), Unbalance(half, 0.18, 0.0, 2, 3)])


def _time(model, t_end, repeat):
    best = np.inf
    res = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = simulate_transient(model, SPEED, t_end, DT, save_every=10)
        best = min(best, time.perf_counter() - t0)
    return best, res


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skip-finite", action="store_true")
    parser.add_argument("--t-end", type=float, default=2.0)
    args = parser.parse_args(argv)
    short = _model(ShortBearing(0.05, 0.05, 90e-6, 0.02))
    simulate_transient(short, SPEED, 10 * DT, DT)  # compile / load the numba cache
    t_short, res = _time(short, args.t_end, 5)
    print(f"short bearings (numba): {t_short:.4f} s for {res.n_steps} steps, status "
          f"{res.status}, max eps {res.eccentricity_ratio.max():.3f}; "
          f"ratio to target {TARGET_SHORT} s: {t_short / TARGET_SHORT:.2f}")
    ref = simulate_transient(short, SPEED, args.t_end, DT / 20, save_every=200)
    err = np.max(np.abs(ref.journal_position - res.journal_position))
    print(f"  step-size check vs dt/20: max journal position difference {err * 1e6:.2e} um "
          f"(orbit peak-to-peak {np.ptp(ref.journal_position[:, 0, 0]) * 1e6:.1f} um)")
    if args.skip_finite:
        return
    try:
        from uqrotor.physics.bearing.journal_bearing import JournalBearing
    except ImportError:
        print("finite-length bearings: uqrotor.physics.bearing.JournalBearing not available")
        return
    finite = [JournalBearing.from_dimensions(diameter=0.1, length=0.05, radial_clearance=90e-6,
                                             viscosity=0.02, grid="64x16") for _ in range(2)]
    model = _model(tuple(finite))
    t_fin, res_f = _time(model, args.t_end, 1)
    print(f"finite 64x16 bearings (python loop): {t_fin:.2f} s for {res_f.n_steps} steps, "
          f"status {res_f.status}, max eps {res_f.eccentricity_ratio.max():.3f}; "
          f"ratio to target {TARGET_FINITE} s: {t_fin / TARGET_FINITE:.2f}")
    n = min(res.time.size, res_f.time.size)
    diff = np.max(np.abs(res.journal_position[:n] - res_f.journal_position[:n]))
    print(f"finite vs short journal positions: max difference {diff * 1e6:.2f} um "
          f"(short-bearing theory overestimates the film force at L/D 0.5)")


if __name__ == "__main__":
    main()
