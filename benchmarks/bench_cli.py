"""CLI start-up timings (issue 12 sec. 5), one table (run: ``python benchmarks/bench_cli.py``).

Each command runs in a fresh process, ``--repeat`` times; the table gives the best wall time
and the CPU time (user + sys of the child) of that run. Other load on the machine only adds
wall time, so the minimum is the reproducible number; on a busy shared machine compare CPU
times and the ``python -c pass`` baseline. Targets: ``uqrotor --help`` and ``uqrotor SUB
--help`` < 0.3 s, ``import uqrotor`` < 0.5 s (and silent), a one-speed ``uqrotor bearing
--model short`` < 1 s in total.

Building the parser imports no numpy, numba, scipy or xarray (each subcommand imports what it
runs when it runs; ``tests/cli/test_cli_startup.py`` checks the import graph). The one-speed
bearing run pays for numpy, numba (which imports scipy.linalg for its BLAS check), the cached
Reynolds kernels the short model's post-processing uses (friction power, side flow) and the
solve itself.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import time

BEARING = ["bearing", "--diameter", "0.1", "--length", "0.05", "--clearance", "90e-6",
           "--viscosity", "0.02", "--load", "1373", "--speed-rpm", "3000", "--model", "short"]


def _cli() -> list[str]:
    exe = shutil.which("uqrotor", path=os.path.dirname(sys.executable)) or shutil.which("uqrotor")
    return [exe] if exe else [sys.executable, "-m", "uqrotor.cli.main"]


def run_once(cmd: list[str]) -> tuple[float, float]:
    """(wall s, CPU s) of one run of ``cmd`` in a fresh process (output discarded)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def best(cmd: list[str], repeat: int) -> tuple[float, float]:
    """The run with the smallest wall time: (wall, CPU)."""
    return min((run_once(cmd) for _ in range(repeat)), key=lambda r: r[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=5, help="runs per command (default 5)")
    args = ap.parse_args()
    cli = _cli()
    py = [sys.executable]
    cases = [
        ("python -c pass (baseline)", py + ["-c", "pass"], None),
        ("python -c 'import uqrotor'", py + ["-c", "import uqrotor"], 0.5),
        ("uqrotor --help", cli + ["--help"], 0.3),
        ("uqrotor bearing --help", cli + ["bearing", "--help"], 0.3),
        ("uqrotor rotor --help", cli + ["rotor", "--help"], 0.3),
        ("uqrotor campaign run --help", cli + ["campaign", "run", "--help"], 0.3),
        ("uqrotor diagnose --help", cli + ["diagnose", "--help"], 0.3),
        ("uqrotor bearing --model short, 1 speed", cli + BEARING, 1.0),
    ]
    silent = subprocess.run(py + ["-c", "import uqrotor"], capture_output=True, text=True)
    best(cli + BEARING, 1)  # numba cache warm (a first run may compile)
    print(f"{'command':42s} {'wall [s]':>9s} {'CPU [s]':>8s} {'target [s]':>10s}")
    for label, cmd, target in cases:
        wall, cpu = best(cmd, args.repeat)
        mark = "" if target is None else ("  ok" if wall < target else "  OVER")
        print(f"{label:42s} {wall:9.3f} {cpu:8.3f} {'' if target is None else target:>10}{mark}")
    print(f"import uqrotor prints nothing: {silent.stdout == '' and silent.stderr == ''}")
    print(f"load average: {', '.join(f'{x:.1f}' for x in os.getloadavg())} "
          f"({os.cpu_count()} CPUs)")


if __name__ == "__main__":
    main()
