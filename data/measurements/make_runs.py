"""Write the bundled ``measurement/2`` example runs (virtual rig; see README.md).

    python data/measurements/make_runs.py        # a few minutes on one core

Three rigs, each with a reference run and a trial-weight run, made by the virtual rig of
``tests/virtual_rig`` (nonlinear stepped run-ups of a truth richer than the diagnosing model,
order-tracked, then the measurement layer: noise, runout, dc references, file conventions).
The hidden effects are fixed here and listed in README.md only.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "tests" / "virtual_rig"))

import cases  # noqa: E402
from measure import measured_runs  # noqa: E402
from runs import run_case  # noqa: E402

from uqrotor.diagnosis.measurement import write_run  # noqa: E402

TWO_PI = 2 * math.pi


def _laval_housing():
    c = cases.make_case("laval", "support", 101)
    peds = {}
    for b in ("bearing1", "bearing2"):
        m1, m2, r = 1.0, 2.0, 6.0      # kg, kg, base spring / housing spring
        peds[b] = {"m1": m1, "m2": m2, "zeta": 0.05,
                   "k1x": cases._k1_for_mode(m1, m2, r, TWO_PI * 45.0),
                   "k1y": cases._k1_for_mode(m1, m2, r, TWO_PI * 90.0)}
        peds[b]["k2x"], peds[b]["k2y"] = r * peds[b]["k1x"], r * peds[b]["k1y"]
    c.spec.pedestals = peds
    return c, "laval_housing", {"reference": {"rotation": "ccw"},
                                "trial_weight": {"amplitude": "peak-to-peak"}}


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


def main() -> int:
    for make in (_laval_housing, _jeffcott_oil, _three_bearing_misaligned):
        case, stem, forms = make()
        setup = cases.RIGS[case.rig]
        truth = run_case(cases.rig_document(case.rig), case.spec, planes=setup["planes"],
                         speed_bins=setup["bins"], runs=case.runs, labels=case.labels(),
                         run_options=setup["run"])
        case.measurement["missing_probe"] = ""
        for ds in measured_runs(truth, case):
            run = ds.attrs["run"]
            ds.attrs["description"] = (f"virtual rig {case.rig} ({setup['file'].name}), "
                                       f"{run} run; see data/measurements/README.md")
            suffix = "nc" if run == "reference" else "csv"
            files = write_run(ds, HERE / f"{stem}_{run}.{suffix}", **forms[run])
            print(", ".join(str(f.relative_to(ROOT)) for f in files))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
