"""Measured data -> what the model gets wrong, why, and the gain of the fix.

1. The bundled measurements (data/measurements/, hidden effects listed in its README) are
   diagnosed with the film model their bearing / rig files name (finite-length Reynolds):
   tables, datasets and figures in results/ and figures/.
2. Calibration over seeds (short-bearing film, as in tests/diagnosis): for each hidden
   effect, how often it is ranked first and how often its 2-sigma interval covers the
   truth; for noise-only data, how often a spurious effect is "found".
3. Model-form check: the bundled seal-force locus (finite film) diagnosed with the short
   film.

Run from the repository root (about 5 min on one core)::

    PYTHONPATH=. python studies/measured_data_diagnosis/run.py [--seeds 10]

Writes results.json and figures/*.png here (committed) and results/ (not committed).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from uqrotor.diagnosis import diagnose, load_measurement, synthesize  # noqa: E402
from uqrotor.diagnosis.report import (  # noqa: E402
    diagnosis_dataset,
    diagnosis_table,
    plot_diagnosis,
)
from uqrotor.storage.netcdf import write_dataset  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
DATA = ROOT / "data" / "measurements"
BEARING = ROOT / "data" / "bearings" / "pietkiewicz2017_two_groove.toml"
RIG = ROOT / "data" / "rigs" / "pietkiewicz2017_jeffcott.toml"
BUNDLED = ("bearing_locus_seal", "jeffcott_runup_oil", "jeffcott_runup_bow")
LOCUS_RPM = np.linspace(800.0, 7000.0, 16)
RUNUP_RPM = np.linspace(1000.0, 5000.0, 17)


def _locus(hidden, seed):
    return synthesize("static_locus", BEARING, LOCUS_RPM, hidden=hidden, noise=0.4e-6,
                      seed=seed, bearing_model="short")


def _runup(hidden, seed):
    return synthesize("unbalance_response", RIG, RUNUP_RPM, hidden=hidden, noise=2e-6,
                      seed=seed, probe_x="disc_x", probe_y="disc_y", bearing_model="short")


CALIBRATION = [
    ("seal_force", {"force_x": -90.0}, _locus),
    ("probe_offset", {"offset_x": 2.0e-6, "offset_y": -1.5e-6}, _locus),
    ("clearance", {"clearance_change": 6e-6}, _locus),
    ("viscosity", {"viscosity_factor": 0.75}, _runup),
    ("runout", {"runout_real": 6e-6, "runout_imag": -4e-6}, _runup),
    ("support", {"support_stiffness": 5e8}, _runup),
    ("unbalance", {"unbalance_real": 1.2, "unbalance_imag": 0.3}, _runup),
    ("seal_force+probe_offset", {"force_x": -90.0, "offset_y": 2e-6}, _locus),
]


def _summary(d) -> dict:
    n_hold = int(d.holdout.sum())
    best = d.best
    out = {"baseline_rms_sigma": d.rms(d.baseline_chi2),
           "baseline_holdout_rms_sigma": d.rms(d.baseline_holdout_chi2, n_hold),
           "hints": d.hints, "verdict": d.verdict,
           "best_effect": best.effect if best is not None else None,
           "adequate": d.adequate, "ambiguous_with": d.ambiguous, "candidates": []}
    for c in d.candidates:
        out["candidates"].append({
            "effect": c.effect, "delta_bic": d.delta_bic(c), "rms_sigma": d.rms(c.chi2),
            "holdout_rms_sigma": d.rms(c.holdout_chi2, n_hold),
            "parameters": {p.name: [float(v), float(e), p.unit]
                           for p, v, e in zip(c.parameters, c.estimate, c.std_error,
                                              strict=True)}})
    return out


def bundled(results: Path, figures: Path) -> dict:
    out = {}
    for name in BUNDLED:
        t0 = time.perf_counter()
        d = diagnose(load_measurement(DATA / f"{name}.csv"), holdout=0.5)
        folder = results / name
        folder.mkdir(parents=True, exist_ok=True)
        text = diagnosis_table(d)
        (folder / "diagnosis.txt").write_text(text + "\n")
        write_dataset(diagnosis_dataset(d), folder / "diagnosis.nc")
        plt.close(plot_diagnosis(d, figures / f"{name}.png"))
        out[name] = {**_summary(d), "seconds": time.perf_counter() - t0}
        print(text, "\n", flush=True)
    return out


def calibration(n_seeds: int) -> dict:
    out = {}
    for effect, truth, make in CALIBRATION:
        first = cover = total = 0
        wrong = []
        for seed in range(1000, 1000 + n_seeds):
            d = diagnose(make(truth, seed), holdout=0.0)
            if d.best is not None and set(d.best.effect.split("+")) == set(effect.split("+")):
                first += 1
                names = [p.name for p in d.best.parameters]
                for key, value in truth.items():
                    i = names.index(key)
                    total += 1
                    cover += abs(d.best.estimate[i] - value) <= 2 * d.best.std_error[i]
            else:
                wrong.append(d.best.effect if d.best is not None else None)
        out[effect] = {"truth": truth, "ranked_first": first, "n": n_seeds,
                       "two_sigma_coverage": [cover, total], "instead": wrong}
        print(effect, out[effect], flush=True)
    for kind, make in (("static_locus", _locus), ("unbalance_response", _runup)):
        found, p_values = [], []
        for seed in range(2000, 2000 + n_seeds):
            d = diagnose(make({}, seed), holdout=0.0)
            found.append(d.best.effect if d.best is not None else None)
            p_values.append(d.goodness_of_fit(d.baseline_chi2, 0))
        out[f"null_{kind}"] = {"spurious": sum(f is not None for f in found), "n": n_seeds,
                               "found": found, "baseline_p_values": p_values}
        print(kind, out[f"null_{kind}"], flush=True)
    return out


def model_form() -> dict:
    ds = load_measurement(DATA / "bearing_locus_seal.csv")
    ds.attrs["bearing_model"] = "short"
    d = diagnose(ds, holdout=0.5)
    print(diagnosis_table(d), flush=True)
    return _summary(d)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=10, help="seeds per calibration case")
    args = ap.parse_args()
    results, figures = HERE / "results", HERE / "figures"
    results.mkdir(exist_ok=True)
    figures.mkdir(exist_ok=True)
    t0 = time.perf_counter()
    summary = {"bundled": bundled(results, figures),
               "calibration": calibration(args.seeds),
               "model_form_short_film_on_finite_data": model_form()}
    summary["seconds"] = time.perf_counter() - t0

    def clean(v):
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, list | tuple):
            return [clean(x) for x in v]
        if isinstance(v, np.generic):
            return v.item()
        return v

    (HERE / "results.json").write_text(json.dumps(clean(summary), indent=1) + "\n")
    print(f"done in {summary['seconds']:.0f} s")


if __name__ == "__main__":
    main()
