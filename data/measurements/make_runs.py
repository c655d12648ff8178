"""Write the bundled ``measurement/2`` example runs (virtual rig; see README.md).

    python data/measurements/make_runs.py        # a few minutes on one core

Five cases, each a reference run and a trial-weight run, made by the virtual rig of
``tests/virtual_rig`` (nonlinear stepped run-ups of a truth richer than the diagnosing model,
order-tracked, then the measurement layer: noise, runout, dc references, file conventions).
The hidden effects are fixed here and listed in README.md only.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "tests" / "virtual_rig"))

import cases  # noqa: E402
from film_table import load_table  # noqa: E402
from measure import measured_runs  # noqa: E402
from runs import run_case  # noqa: E402
from truth_model import TruthSpec  # noqa: E402

from uqrotor.diagnosis.measurement import write_run  # noqa: E402

TWO_PI = 2 * math.pi
RPM = TWO_PI / 60
#: the paper-000 rig as it is bundled (data/rigs/paper000_three_bearing.toml)
PAPER000 = {
    "file": ROOT / "data" / "rigs" / "paper000_three_bearing.toml",
    "planes": [{"position": 0.963, "housing": "active"}, {"position": 1.4815, "housing": ""}],
    "probes": [("active_x", 0, 0.0, "active"), ("active_y", 0, 90.0, "active"),
               ("disc_x", 1, 0.0, ""), ("disc_y", 1, 90.0, "")],
    "bins": RPM * np.r_[300.0, 360.0, 420.0, np.arange(600.0, 3301.0, 150.0)],
    "run": {"settle_min": 0.5, "settle_max": 6.0, "ramp_time": 0.5, "record_revs": 16},
    "ambient": 0.05,
    "trial": {"mass_radius": 1.35e-4, "angle_deg": 120.0, "position": 1.4815},
    "noise_1x": 0.5e-6, "noise_dc": 0.5e-6, "effect_position": 0.963,
}


def _paper000(seed: int, spec: TruthSpec) -> cases.Case:
    cases.RIGS["paper000"] = PAPER000
    doc = cases.rig_document("paper000")
    spec.unbalances = [{"position": float(u["position"]), "mass_radius": float(
        u["mass_radius"]), "angle_deg": float(u.get("phase_deg", 0.0))}
        for u in doc["unbalances"]]
    spec.ambient_rms, spec.seed = PAPER000["ambient"], seed
    rng = np.random.default_rng(np.random.SeedSequence([2026, seed]))
    meas = cases._measurement_draw(rng, PAPER000, "none", {"probe": 0.5})
    runs = [{"name": "reference", "added": []},
            {"name": "trial_weight", "added": [dict(PAPER000["trial"])]}]
    return cases.Case(name=f"paper000-{seed}", rig="paper000", cause="", seed=seed,
                      spec=spec, runs=runs, measurement=meas, truth_name="")


def _laval_housing():
    c = cases.make_case("laval", "support", 101)
    peds = {}
    for b in ("bearing1", "bearing2"):
        m1, m2, r = 1.0, 2.0, 6.0      # kg, kg, base spring / housing spring
        k1x = cases._k1_for_mode(m1, m2, r, TWO_PI * 45.0)
        k1y = cases._k1_for_mode(m1, m2, r, TWO_PI * 90.0)
        peds[b] = {"m1": m1, "m2": m2, "zeta": 0.05, "k1x": k1x, "k1y": k1y,
                   "k2x": r * k1x, "k2y": r * k1y}
    c.spec.pedestals = peds
    return c, "laval_housing", {"reference": {}, "trial_weight": {"amplitude": "peak-to-peak"}}


def _jeffcott_oil():
    c = cases.make_case("jeffcott", "viscosity", 102)
    c.spec.viscosity_factor = 0.65
    return c, "jeffcott_oil", {"reference": {"phase_reference": "probe"},
                               "trial_weight": {"keyphasor_angle_deg": 45.0}}


def _three_bearing_misaligned():
    c = cases.make_case("three_bearing", "misalignment", 103)
    ox, _ = c.spec.offsets.get("bearing2", (0.0, 0.0))
    c.spec.offsets["bearing2"] = (ox, -70e-6)
    return c, "three_bearing_misaligned", {"reference": {"dc_reading": "gap"},
                                           "trial_weight": {}}


def _paper000_oil():
    return (_paper000(1, TruthSpec(viscosity_factor=0.5)), "paper000_oil",
            {"reference": {}, "trial_weight": {}})


def _paper000_lip_seal():
    spec = TruthSpec(seal={"position": 0.963, "K": 0.0, "C": 0.0, "swirl": 0.0,
                           "force_x": -15.0})
    return _paper000(2, spec), "paper000_lip_seal", {"reference": {}, "trial_weight": {}}


MAKERS = (_laval_housing, _jeffcott_oil, _three_bearing_misaligned, _paper000_oil,
          _paper000_lip_seal)


def main(argv=None) -> int:
    names = list(argv if argv is not None else sys.argv[1:])
    load_table("full", 0.04 / 0.05, build=True)            # the paper-000 journal's table
    for make in MAKERS:
        case, stem, forms = make()
        if names and stem not in names:
            continue
        setup = cases.RIGS[case.rig]
        truth = run_case(cases.rig_document(case.rig), case.spec, planes=setup["planes"],
                         speed_bins=setup["bins"], runs=case.runs, labels=case.labels(),
                         run_options=setup["run"])
        case.measurement["missing_probe"] = ""
        for ds in measured_runs(truth, case):
            run = ds.attrs["run"]
            ds.attrs["description"] = (f"virtual rig on {setup['file'].name}, {run} run; "
                                       "see data/measurements/README.md")
            suffix = "nc" if run == "reference" else "csv"
            files = write_run(ds, HERE / f"{stem}_{run}.{suffix}", **forms[run])
            print(", ".join(str(f.relative_to(ROOT)) for f in files), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
