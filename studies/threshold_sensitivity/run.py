"""Sensitivity of the stability threshold and of the onset speed of the paper-004 rig to
clearance, viscosity, unbalance and misalignment (issue 5 sec. 8).

* ``pce_threshold.toml``: ``"rotor"`` model (linear threshold, whirl frequency, first critical
  speed, eccentricity), sparse PCE (LARS) on 128 Sobol' points, indices from the coefficients;
* ``saltelli_threshold.toml``: the same by Saltelli sampling (768 runs), the independent check;
* ``pce_onset.toml``: ``"onset"`` model (:mod:`uqrotor.campaign.models.onset`), k-1 run-ups
  3800 -> 6000 rpm, sparse PCE on 32 Sobol' points (``--no-onset`` skips it, ~3 min).

Short-bearing film throughout (the finite film is ~2x slower for the
linear analysis, ~70x for run-ups). Datasets in
``results/`` (committed, small), markdown reports from ``uqrotor campaign report`` in
``reports/``; ``analyse.py`` writes ``results.json`` and the comparison figure.

    PYTHONPATH=. python studies/threshold_sensitivity/run.py [--workers 2] [--no-onset]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import uqrotor.campaign.models.onset  # noqa: F401  (registers the "onset" campaign model)
from uqrotor.campaign import run_campaign
from uqrotor.cli.main import main as cli

HERE = Path(__file__).resolve().parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--no-onset", action="store_true")
    ap.add_argument("--resume", action="store_true")
    args = ap.parse_args()
    names = ["pce_threshold", "saltelli_threshold"] + ([] if args.no_onset else ["pce_onset"])
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "reports").mkdir(exist_ok=True)
    timings = {}
    for name in names:
        t = time.perf_counter()
        run_campaign(HERE / f"{name}.toml", workers=args.workers, resume=args.resume,
                     progress=False)
        timings[name] = round(time.perf_counter() - t, 1)
        print(f"{name}: {timings[name]} s ({args.workers} workers)", flush=True)
        cli(["campaign", "report", str(HERE / "results" / f"{name}.nc"), "--out",
             str(HERE / "reports" / f"{name}.md")])
    (HERE / "results" / "timings.json").write_text(json.dumps(timings, indent=1))


if __name__ == "__main__":
    main()
