"""Benchmark: film tables (issue 11, sec. 4): build time, force cost, a 5-s run-up.

Prints, in one run (timings best-of-N on this machine; ratios within the run are what
carries over to another machine):

1. build time of the bundled two-groove bearing's table (72x17 grid, default settings) into
   a fresh tmp cache on ``--jobs`` workers, with its solves and measured accuracy; and of the
   full-bush table (64x17);
2. cost of one film force: the table (numba loop), the closed-form short bearing (numba
   loop), the direct warm-started Reynolds solve (``JournalBearing.direct_force`` along a
   slowly moving state, the way a transient calls it);
3. the 5-s run-up 3000 -> 7000 rpm of the paper-004 rotor (k-1 load, seed 1, RK4 at the
   default step, one core: the numba loop is serial) with the table (target <= 15 s), the
   short film, and the direct finite film over ``--finite-seconds`` of the run-up (default
   0.1 s) scaled to 5 s (its cost per simulated second is flat along a run-up: one warm SOR
   solve per bearing and stage), with the onsets the table and short runs detect.

With ``--cavitation jfo`` the same for the quasi-steady mass-conserving film: the JFO table
of the two-groove bearing (a four-variable table; the full bush has no supply to feed a JFO
film), the direct JFO solve, and the run-up with JFO bearings.

Run on demand (not a test)::

    PYTHONPATH=. python benchmarks/bench_film_table.py [--jobs 2] [--finite-seconds 0.05]
        [--cavitation jfo]
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
import tomllib

from numba import njit

from uqrotor.kernels.film_table import table_force
from uqrotor.kernels.short_bearing import short_bearing_force
from uqrotor.physics.bearing.film_table import FilmTable, film_table_for
from uqrotor.physics.rotor.rig import load_rig, parse_rig
from uqrotor.solvers.rig_runs import (
    onset_summary,
    rigid_support_frequency,
    simulate_rig,
    with_bearing_model,
)

RIG = "data/rigs/pietkiewicz2017_jeffcott.toml"
RPM = math.pi / 30.0
TARGET_RUNUP = 15.0  # s, one core


@njit(cache=False)
def _loop_table(ti, tp, tf, n, c):
    s = 0.0
    for i in range(n):
        x = 0.3 * c * math.cos(1e-3 * i) + 0.1 * c
        y = -0.5 * c + 0.1 * c * math.sin(1.3e-3 * i)
        fx, fy, _ = table_force(ti, tp, tf, x, y, 1e-4, -2e-4, 450.0, 0.02, 0.05, 0.05, c)
        s += fx + fy
    return s


@njit(cache=False)
def _loop_short(n, c):
    s = 0.0
    for i in range(n):
        x = 0.3 * c * math.cos(1e-3 * i) + 0.1 * c
        y = -0.5 * c + 0.1 * c * math.sin(1.3e-3 * i)
        fx, fy = short_bearing_force(x, y, 1e-4, -2e-4, 450.0, 0.05, 0.05, c, 0.02)
        s += fx + fy
    return s


def _rig(model: str, cavitation: str):
    """The bundled rig with every bearing's film ``model`` and ``cavitation``."""
    if cavitation == "reynolds":
        return with_bearing_model(load_rig(RIG), model)
    text = open(RIG, encoding="utf-8").read()
    doc = tomllib.loads(text)
    for b in doc["bearings"]:
        b["model"] = model
        if model != "short":  # the closed form is the Swift-Stieber pi film only
            b["cavitation"] = cavitation
    return parse_rig(doc, file=RIG, config_text=text)


def _best(fun, repeat):
    best = math.inf
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fun()
        best = min(best, time.perf_counter() - t0)
    return best, out


def bench_build(jobs: int, cavitation: str, cache: str) -> FilmTable:
    rig = with_bearing_model(load_rig(RIG), "finite")
    b = rig.system.bearings[0].bearing
    from uqrotor import BearingGeometry
    from uqrotor.physics.bearing.grid import default_grid

    full = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6)
    cases = [("two-groove 72x17", b.geometry, b.grid)]
    if cavitation != "jfo":
        cases.append(("full 64x17", full, default_grid(full)))
    out = None
    for name, g, grid in cases:
        t0 = time.perf_counter()
        table = film_table_for(g, grid, cavitation, cache=cache, n_jobs=jobs, progress=False)
        dt = time.perf_counter() - t0
        i = table.info
        print(f"build {name} ({cavitation}): {dt:.1f} s on {jobs} workers, {i['n_solves']} "
              f"solves, nodes {'x'.join(map(str, table.shape))}; check error "
              f"{i['check_error_max_eps95']:.2e} (eps <= 0.95; 99th percentile "
              f"{i['check_error_p99']:.2e}, median over |F| {i['check_local_error_p50']:.1e}), "
              f"{i['check_error_max_top']:.2e} (above), steady states "
              f"{i['check_error_max_steady']:.2e}; states above the tolerance "
              f"{i.get('check_fail_fraction', 0.0):.1%}; accepted {i['accepted']}")
        out = table if out is None else out
    return out


def bench_force(table: FilmTable, cavitation: str) -> None:
    c = 90e-6
    ti, tp, tf = table.packed
    n = 1_000_000
    _loop_table(ti, tp, tf, 10, c)
    _loop_short(10, c)
    t_tab, _ = _best(lambda: _loop_table(ti, tp, tf, n, c), 5)
    t_short, _ = _best(lambda: _loop_short(n, c), 5)
    jb = _rig("finite", cavitation).system.bearings[0].bearing
    m = 2000

    def direct():
        for i in range(m):
            x = 0.3 * c * math.cos(1e-3 * i) + 0.1 * c
            y = -0.5 * c + 0.1 * c * math.sin(1.3e-3 * i)
            jb.direct_force(x, y, 1e-4, -2e-4, 450.0)

    direct()
    t_dir, _ = _best(direct, 3)
    us = 1e6
    print(f"force ({cavitation}): table {t_tab / n * us:.2f} us, short "
          f"{t_short / n * us:.2f} us, direct warm SOR {t_dir / m * us:.1f} us (table/short "
          f"{t_tab / t_short:.1f}x, "
          f"direct/table {t_dir / m / (t_tab / n):.0f}x)")


def bench_runup(finite_seconds: float, cavitation: str) -> None:
    kw = dict(speed_start=3000 * RPM, speed_stop=7000 * RPM, duration=5.0, k1=True, seed=1)
    out = {}
    for model in ("table", "short"):
        r = _rig(model, cavitation)
        simulate_rig(r, speed_start=3000 * RPM, duration=0.002)  # compile / load
        t, sim = _best(lambda r=r: simulate_rig(r, **kw), 2)
        summary, _ = onset_summary(sim.dataset, natural_frequency=rigid_support_frequency(r))
        out[model] = t
        print(f"run-up 5 s, {model} ({cavitation if model == 'table' else 'reynolds'}): "
              f"{t:.1f} s ({sim.n_steps} steps, {sim.method}), status "
              f"{sim.status}, onset {summary['onset_speed_rpm']:.0f} rpm "
              f"({summary['classification']})"
              + (f"; ratio to the {TARGET_RUNUP:g} s target {t / TARGET_RUNUP:.2f}"
                 if model == "table" else ""))
    r = _rig("finite", cavitation)
    t0 = time.perf_counter()
    sim = simulate_rig(r, speed_start=3000 * RPM, speed_stop=3000 * RPM + 800 * RPM
                       * finite_seconds, duration=finite_seconds)
    t_fin = (time.perf_counter() - t0) * 5.0 / finite_seconds
    print(f"run-up 5 s, direct finite {cavitation} film (first {finite_seconds:g} s, scaled x"
          f"{5.0 / finite_seconds:g}): {t_fin:.0f} s ({sim.method}); finite/table "
          f"{t_fin / out['table']:.0f}x, table/short {out['table'] / out['short']:.2f}x")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2, help="build workers (default 2)")
    parser.add_argument("--finite-seconds", type=float, default=0.1,
                        help="simulated seconds of the direct finite run-up (scaled to 5 s)")
    parser.add_argument("--skip-build", action="store_true",
                        help="use the cached table instead of timing a fresh build")
    parser.add_argument("--cavitation", choices=("reynolds", "jfo"), default="reynolds",
                        help="film of the table and of the direct solve: 'reynolds' "
                             "(Swift-Stieber, default) or 'jfo' (quasi-steady mass-conserving)")
    args = parser.parse_args(argv)
    if args.skip_build:
        table = _rig("table", args.cavitation).system.bearings[0].bearing.table_film.table
        run(table, args)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            run(bench_build(args.jobs, args.cavitation, tmp), args)


def run(table: FilmTable, args) -> None:
    bench_force(table, args.cavitation)
    # the run-up rig finds the table by its key (in-process memo after the build)
    bench_runup(args.finite_seconds, args.cavitation)


if __name__ == "__main__":
    main()
