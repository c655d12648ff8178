"""Run-level diagnosis of rig data uqrotor's model did not make (issue 9 sec. 9).

The bundled runs of ``data/measurements/`` (virtual rig: a truth richer than the diagnosing
model, nonlinear stepped run-ups order-tracked like a rig's data reduction, a measurement
layer; hidden effects in ``data/measurements/README.md``), each a reference run and a
trial-weight run, diagnosed with ``uqrotor.diagnosis.run_diagnosis.diagnose_runs``. The
paper stories:

* paper 000 (``data/rigs/paper000_three_bearing.toml``): the oil hotter than assumed
  (``paper000_oil``; the paper blamed its 32 Hz measured vs 37 Hz computed critical on the
  viscosity estimate) and the lip seals' horizontal force on the journal
  (``paper000_lip_seal``; the paper's horizontal locus discrepancy);
* paper 002 (``data/measurements/rigs/virtual_laval.toml``): the 45 Hz bearing-housing mode
  of the experiments (``laval_housing``);

and the two other bundled cases (``jeffcott_oil``, ``three_bearing_misaligned``).

    PYTHONPATH=. python studies/measured_data_diagnosis/run_runs.py [--workers 2] [names]

Writes ``results_runs.json`` and ``figures/runs_<name>.png`` here (committed) and the
extended rigs under ``results/`` (not committed).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
DATA = ROOT / "data" / "measurements"
#: name -> (rig file, film model override): the paper-000 rig names the finite film; its
#: table (model "table") is the same film at near closed-form cost
CASES = {
    "paper000_oil": (ROOT / "data" / "rigs" / "paper000_three_bearing.toml", "table"),
    "paper000_lip_seal": (ROOT / "data" / "rigs" / "paper000_three_bearing.toml", "table"),
    "laval_housing": (DATA / "rigs" / "virtual_laval.toml", None),
    "jeffcott_oil": (DATA / "rigs" / "virtual_jeffcott_inboard.toml", None),
    "three_bearing_misaligned": (DATA / "rigs" / "virtual_three_bearing.toml", None),
}


def main(argv=None) -> int:
    from uqrotor.diagnosis.report import plot_runs
    from uqrotor.diagnosis.run_diagnosis import diagnose_runs
    from uqrotor.diagnosis.verdict import json_safe

    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("names", nargs="*", default=list(CASES))
    a = p.parse_args(argv)
    (HERE / "figures").mkdir(exist_ok=True)
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    path = HERE / "results_runs.json"
    results = json.loads(path.read_text()) if path.is_file() else {}
    for name in a.names:
        rig, model = CASES[name]
        files = [DATA / f"{name}_reference.nc", DATA / f"{name}_trial_weight.csv"]
        t = time.time()
        res = diagnose_runs(str(rig), [str(f) for f in files], workers=a.workers,
                            bearing_model=model, extended_rig=out / f"{name}_extended.toml")
        sec = time.time() - t
        plot_runs(res, HERE / "figures" / f"runs_{name}.png")
        results[name] = {
            "verdict": res.verdict, "cause": res.cause, "ambiguous_with": res.ambiguous_with,
            "summary": res.summary, "parameters": res.parameters, "gain": res.gain,
            "separating_measurement": res.separating_measurement, "notes": res.notes,
            "candidates": [{k: c.to_json().get(k) for k in ("name", "status", "delta_bic",
                                                            "reason")}
                           for c in res.candidates],
            "seconds": sec}
        print(f"{name}: {res.verdict} {res.cause} ({sec:.0f} s)\n  {res.summary}", flush=True)
        path.write_text(json.dumps(json_safe(results), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
