"""Paper 004 rotor: deterministic vs k-1 randomised instability onset as distributions.

Three campaigns of run-ups 3500 -> 6800 rpm in 6.6 s (52 rad/s^2) of the paper-004 rig with
closed-form short bearings (the finite-length film costs ~80 s per second of run-up on one
core, far too slow for ensembles of run-ups on 2 cores), model ``"onset"``
(:mod:`uqrotor.campaign.models.onset`), plus the single deterministic nominal run:

* ``k1_seeds.toml``: nominal rig, k-1 load, 24 independent random-load realisations;
* ``det_inputs.toml``: clearance U(87, 93) um and viscosity lognormal (median 0.02 Pa s,
  5 %), 24 LHS samples, deterministic unbalance force;
* ``k1_inputs.toml``: the same 24 input samples, k-1 load (one realisation per sample).

Results in ``results/*.nc`` (committed, 100 kB each); ``analyse.py`` makes the comparison.

    PYTHONPATH=. python studies/onset_ensembles/run.py [--workers 2] [--resume]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import uqrotor.campaign.models.onset  # noqa: F401  (registers the "onset" campaign model)
from uqrotor.campaign import run_campaign
from uqrotor.campaign.models.onset import OnsetModel

HERE = Path(__file__).resolve().parent
CAMPAIGNS = ("k1_seeds", "det_inputs", "k1_inputs")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--only", nargs="*", default=list(CAMPAIGNS))
    args = ap.parse_args()
    (HERE / "results").mkdir(exist_ok=True)
    t = time.perf_counter()
    det = OnsetModel({"onset": {"k1": False}}).evaluate({}, np.random.default_rng(0))
    (HERE / "results" / "det_nominal.json").write_text(json.dumps(det, indent=1))
    print(f"deterministic nominal: onset {det['onset_speed_rpm']:.0f} rpm "
          f"({time.perf_counter() - t:.0f} s)")
    timings = {}
    for name in args.only:
        t = time.perf_counter()
        ds = run_campaign(HERE / f"{name}.toml", workers=args.workers, resume=args.resume,
                          progress=False)
        timings[name] = time.perf_counter() - t
        on = ds["onset_speed_rpm"].values
        print(f"{name}: {int(np.sum(ds['status'].values == 0))}/{ds.sizes['sample']} ok, "
              f"onset {np.nanmean(on):.0f} +- {np.nanstd(on):.0f} rpm "
              f"({timings[name]:.0f} s, {args.workers} workers)")
    (HERE / "results" / "timings.json").write_text(json.dumps(timings, indent=1))


if __name__ == "__main__":
    main()
