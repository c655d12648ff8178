"""Paper 004 rotor: deterministic vs k-1 randomised instability onset as distributions, with a
matched protocol (issue 10): every run, deterministic or k-1, is seeded by the same stated
broadband perturbation (docs/design/onset.md) and follows the same ramp, so the difference
between the ensembles is a property of the load randomisation.

Four campaigns of run-ups 3500 -> 6800 rpm in 6.6 s (52 rad/s^2) of the paper-004 rig, model
``"onset"`` (:mod:`uqrotor.campaign.models.onset`):

* ``det_seeds.toml``: nominal rig, deterministic unbalance force, 24 seeding realisations;
* ``k1_seeds.toml``: the same 24 seeds (same perturbation realisations), k-1 load;
* ``det_inputs.toml``: clearance U(87, 93) um and viscosity lognormal (median 0.02 Pa s,
  5 %), 24 LHS samples, deterministic unbalance force;
* ``k1_inputs.toml``: the same 24 input samples and seeds, k-1 load.

Film: the closed-form short bearing of the TOMLs (``results/``), or ``--bearing-model M``
(e.g. ``table``, the finite-length film through the film table of issue 11) into
``results_<M>/``. The old unseeded ensembles are in ``v1_unseeded/``.

    PYTHONPATH=. python studies/onset_ensembles/run.py [--workers 2] [--resume]
        [--only det_seeds ...] [--bearing-model table]
"""

from __future__ import annotations

import argparse
import json
import os
import time
import tomllib
from pathlib import Path

import numpy as np

import uqrotor.campaign.models.onset  # noqa: F401  (registers the "onset" campaign model)
from uqrotor.campaign import load_campaign, run_campaign

HERE = Path(__file__).resolve().parent
CAMPAIGNS = ("det_seeds", "k1_seeds", "det_inputs", "k1_inputs")


def results_dir(bearing_model: str | None) -> Path:
    """``results/`` for the TOMLs' short film, ``results_<model>/`` otherwise."""
    return HERE / ("results" if bearing_model is None else f"results_{bearing_model}")


def cpu_seconds() -> float:
    """CPU seconds (user + system) of this process, of its reaped children and of its live
    descendants (the loky workers, read from ``/proc``; Linux), so that the difference over a
    campaign is the CPU it cost whatever the pool did meanwhile."""
    t = os.times()
    total = t.user + t.system + t.children_user + t.children_system
    tick = os.sysconf("SC_CLK_TCK")
    parent, times = {}, {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            f = (d / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        parent[int(d.name)] = int(f[1])
        times[int(d.name)] = (int(f[11]) + int(f[12])) / tick  # utime, stime
    me = os.getpid()
    for pid in times:
        p = parent.get(pid)
        while p is not None and p > 1 and p != me:
            p = parent.get(p)
        if p == me:
            total += times[pid]
    return total


def campaign(name: str, bearing_model: str | None):
    """The campaign of ``name.toml``, with ``bearing_model`` and its output folder."""
    if bearing_model is None:
        return load_campaign(HERE / f"{name}.toml")
    data = tomllib.loads((HERE / f"{name}.toml").read_text())
    data["model"]["config"]["bearing_model"] = bearing_model
    data["campaign"]["output"] = str(results_dir(bearing_model) / f"{name}.nc")
    return load_campaign(data)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--only", nargs="*", default=list(CAMPAIGNS))
    ap.add_argument("--bearing-model", default=None,
                    help="film model for every bearing (default: the TOMLs' short film)")
    args = ap.parse_args()
    out = results_dir(args.bearing_model)
    out.mkdir(exist_ok=True)
    tpath = out / "timings.json"
    timings = json.loads(tpath.read_text()) if tpath.exists() else {}
    for name in args.only:
        load0, cpu0, t = os.getloadavg()[0], cpu_seconds(), time.perf_counter()
        ds = run_campaign(campaign(name, args.bearing_model), workers=args.workers,
                          resume=args.resume, progress=False)
        wall, cpu = time.perf_counter() - t, cpu_seconds() - cpu0
        n = int(ds.sizes["sample"])
        timings[name] = {"wall_s": wall, "cpu_s": cpu, "samples": n,
                         "cpu_s_per_runup": cpu / n, "workers": args.workers,
                         "loadavg_1min_start": load0, "loadavg_1min_end": os.getloadavg()[0],
                         "resumed": args.resume}
        on = ds["onset_speed_rpm"].values
        print(f"{name}: {int(np.sum(ds['status'].values == 0))}/{n} ok, "
              f"onset {np.nanmean(on):.0f} +- {np.nanstd(on):.0f} rpm "
              f"({wall:.0f} s wall, {cpu / n:.0f} CPU s per run-up, {args.workers} workers)",
              flush=True)
        tpath.write_text(json.dumps(timings, indent=1))


if __name__ == "__main__":
    main()
