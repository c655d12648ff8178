"""CLI start-up: ``uqrotor --help``, a one-speed short-bearing run and a finite reference.

Run: ``python benchmarks/bench_cli_startup.py [--repeat 5]``. Each command runs in a fresh
process ``--repeat`` times; the table gives, for the run with the smallest wall time, its wall
time and its CPU time (user + sys of the child, ``getrusage``). Other load on the machine only
adds wall time, so best-of-N is the reproducible number; on a shared machine read the CPU
column and the ``python -c pass`` / ``import numpy`` baselines, and the load average printed at
the end. Targets (issue 12): ``--help`` < 0.3 s, the one-speed short run < 1 s wall.

The short run (``--model short``) runs on the closed forms of
``uqrotor.physics.bearing.ocvirk`` and imports numpy only (no numba, scipy or xarray:
``tests/cli/test_cli_startup.py``). The finite run is for reference: it pays for numba, the
cached Reynolds kernels (a first run after a source change compiles them: run once to warm)
and the SOR solves. Numbers: ``docs/design/cli.md``.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_cli import _cli, best, run_once  # noqa: E402  (one subprocess timer for both)

GEOMETRY = ["--diameter", "0.1", "--length", "0.05", "--clearance", "1e-4",
            "--viscosity", "0.02", "--load", "2000", "--speed-rpm", "3000"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=5, help="runs per command (default 5)")
    args = ap.parse_args()
    cli, py = _cli(), [sys.executable]
    cases = [
        ("python -c pass (baseline)", py + ["-c", "pass"], None),
        ("python -c 'import numpy' (baseline)", py + ["-c", "import numpy"], None),
        ("uqrotor --help", cli + ["--help"], 0.3),
        ("uqrotor bearing --model short, 1 speed", cli + ["bearing", "--model", "short"]
         + GEOMETRY, 1.0),
        ("uqrotor bearing (finite), 1 speed", cli + ["bearing"] + GEOMETRY, None),
    ]
    run_once(cases[-1][1])  # numba cache warm (a first run after a source change compiles)
    load0 = os.getloadavg()
    print(f"best of {args.repeat} runs each")
    print(f"{'command':42s} {'wall [s]':>9s} {'CPU [s]':>8s} {'target [s]':>10s}")
    for label, cmd, target in cases:
        wall, cpu = best(cmd, args.repeat)
        mark = "" if target is None else ("  ok" if wall < target else "  OVER")
        print(f"{label:42s} {wall:9.3f} {cpu:8.3f} {'' if target is None else target:>10}{mark}")
    load1 = os.getloadavg()
    print(f"load average (1 min) before / after: {load0[0]:.2f} / {load1[0]:.2f} "
          f"({os.cpu_count()} CPUs)")


if __name__ == "__main__":
    main()
