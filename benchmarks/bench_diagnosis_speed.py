"""Wall time of a run-level diagnosis, the whole default cause library (issue 9 sec. 8).

Run on demand (not a test)::

    python benchmarks/bench_diagnosis_speed.py [--rigs laval jeffcott three_bearing]
        [--speeds 50] [--workers 2] [--repeat 1]

For each rig: two runs (a reference run and one with a trial weight), four probes, ``--speeds``
speeds over the rig's speed range, made by the project's own forward model with the film
viscosity x 0.8, a 2 % / 3 deg residual-unbalance error, per-probe slow roll and noise (an
inverse crime: this measures time, not the statistics). ``diagnose_runs`` then fits every
applicable cause of the default library (tabulated bearing coefficients,
``linear_method="tabulated"``; candidates in parallel joblib processes). Prints the best
wall time of ``--repeat`` runs, the forward solves in the parent process (the candidates'
run in the workers), the verdict, and per candidate the fit's function evaluations.

Target (issue 9 sec. 8): <= 60 s on 2 cores for 2 runs x 4 probes x 50 speeds.
"""

from __future__ import annotations

import argparse
import math
import tomllib
from pathlib import Path
from time import perf_counter

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RIGS = {
    "laval": (ROOT / "data/rigs/decastro2008_laval.toml",
              ["bearing1_x", "bearing1_y", "disk_x", "disk_y"]),
    "jeffcott": (ROOT / "data/rigs/pietkiewicz2017_jeffcott.toml",
                 ["bearing1_x", "bearing1_y", "disc_x", "disc_y"]),
    "three_bearing": (ROOT / "data/rigs/three_journal_bearing.toml",
                      ["bearing2_x", "bearing2_y", "disc1_x", "disc1_y"]),
}


def make_runs(rig_file: Path, probe_names: list[str], n_speed: int, seed: int = 0):
    """Two measurement/2 runs of ``rig_file`` made by the forward model (see the module
    docstring)."""
    from uqrotor.diagnosis.evidence import RigEvidenceModel
    from uqrotor.diagnosis.measurement import run_dataset

    doc = tomllib.loads(rig_file.read_text())
    by = {p["name"]: p for p in doc["probes"]}
    probes = [{"name": n, "position": by[n]["position"], "angle_deg": by[n]["angle_deg"],
               "housing": ""} for n in probe_names]
    lo, hi = doc["speed"]["range_rpm"]
    w = np.linspace(lo, hi, n_speed) * math.pi / 30
    u0 = doc["unbalances"][0]
    trial = [{"mass_radius": 0.5 * u0["mass_radius"], "angle_deg": 90.0,
              "position": u0["position"]}]
    noise = 0.3e-6
    zero = np.zeros((w.size, len(probes)), complex)
    shells = [run_dataset(w, probes, zero, noise_1x=noise, run="ref"),
              run_dataset(w, probes, zero, noise_1x=noise, run="trial",
                          added_unbalances=trial)]
    model = RigEvidenceModel(doc, str(rig_file), shells)
    pred = model.predict({"viscosity_factor": 0.8})
    if not pred.success:
        raise RuntimeError(f"{rig_file.name}: {pred.message}")
    rng = np.random.default_rng(seed)
    u = u0["mass_radius"] * 1.02 * np.exp(1j * math.radians(u0.get("phase_deg", 0) + 3))
    slow = (1 + 1j) * 1e-6 * rng.standard_normal(len(probes))
    runs = []
    for r, name in enumerate(("ref", "trial")):
        tot = np.zeros(len(model.planes), complex)
        tot[0] = u
        if r:
            j = int(np.argmin(np.abs(np.asarray(model.planes) - trial[0]["position"])))
            tot[j] += 0.5 * u0["mass_radius"] * 1j
        x = pred.fixed_response[r] + pred.unbalance_response[r] @ tot + slow
        x = x + noise * (rng.standard_normal(x.shape) + 1j * rng.standard_normal(x.shape))
        dc = pred.dc[r] + 1e-4 * rng.standard_normal(len(probes)) + noise * \
            rng.standard_normal(x.shape)
        runs.append(run_dataset(w, probes, x, noise_1x=noise, dc_gap=dc, noise_dc_gap=noise,
                                run=name, added_unbalances=trial if r else []))
    return runs


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rigs", nargs="+", default=["laval", "jeffcott", "three_bearing"],
                    choices=sorted(RIGS))
    ap.add_argument("--speeds", type=int, default=50)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=1)
    args = ap.parse_args()
    from uqrotor.diagnosis.run_diagnosis import diagnose_runs

    for name in args.rigs:
        rig, probes = RIGS[name]
        runs = make_runs(rig, probes, args.speeds)
        best, res = math.inf, None
        for _ in range(args.repeat):
            t0 = perf_counter()
            res = diagnose_runs(rig, runs, workers=args.workers)
            best = min(best, perf_counter() - t0)
        fitted = [c for c in res.candidates if c.status == "fitted"]
        print(f"{name}: 2 runs x {len(probes)} probes x {args.speeds} speeds, "
              f"{args.workers} workers: {best:.1f} s (target <= 60 s); verdict "
              f"{res.verdict} {res.cause or ''}; {len(fitted)} candidates fitted, "
              f"{res.likelihood.evaluations} forward solves in the parent process")
        for c in res.candidates:
            print(f"    {c.name:28s} {c.status:8s} evaluations {c.nfev:4d}  "
                  f"dBIC {c.delta_bic:10.1f}")


if __name__ == "__main__":
    main()
