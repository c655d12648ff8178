"""Cost of one forward-model evaluation of the run-level diagnosis (issue 9; not a test).

    PYTHONPATH=. python benchmarks/bench_evidence.py [--repeat 5] [--speeds 50]
        [--bearing-model MODEL] [--skip-thermal]

``RigEvidenceModel.predict`` for a 2-run, 4-probe data set (reference run + trial-weight
run, ``--speeds`` speeds each, the same speeds) on the paper-004 rig (finite film, 1000-7000
rpm) and the paper-002 Laval rig (short film, 300-3000 rpm), one BLAS thread, best of
``--repeat``, with the 1-min load average (the machine has 2 cores shared with other jobs):
the nominal rig, a viscosity factor, a soft pedestal (adds 4 DOFs), a seal, the thermal
cause; and the time split between equilibria (the films), responses and onset (cProfile of
one nominal evaluation). Target (issue 9 sec. 8): <= 50 ms for the paper-004 case.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import math
import os
import pstats
import time
import tomllib
from pathlib import Path

import numpy as np
import xarray as xr
from threadpoolctl import threadpool_limits

from uqrotor.diagnosis.evidence import RigEvidenceModel

ROOT = Path(__file__).resolve().parents[1]
RIGS = {
    "paper004": (ROOT / "data/rigs/pietkiewicz2017_jeffcott.toml", (1000.0, 7000.0), 0.7,
                 [("bearing1_x", 0.0, 0.0, "bearing1"), ("bearing1_y", 0.0, 90.0, "bearing1"),
                  ("disc_x", 0.7, 0.0, ""), ("disc_y", 0.7, 90.0, "")], 1e-3),
    "laval": (ROOT / "data/rigs/decastro2008_laval.toml", (300.0, 3000.0), 0.29,
              [("bearing1_x", 0.0, 0.0, "bearing1"), ("bearing1_y", 0.0, 90.0, "bearing1"),
               ("disk_x", 0.29, 0.0, ""), ("disk_y", 0.29, 90.0, "")], 1e-5),
}
CASES = {
    "nominal": {},
    "viscosity": {"viscosity_factor": 0.8},
    "support": {"pedestal_mass": 20.0, "pedestal_stiffness_x": 5e7,
                "pedestal_stiffness_y": 8e7, "pedestal_damping_ratio": 0.05},
    "seal": {"seal_cross_stiffness": 1e4, "seal_stiffness": 1e4, "seal_damping": 50.0,
             "seal_force_x": 5.0},
    "thermal": {"viscosity_beta": 0.03},
}


def _run(speeds_rpm, probes, added, name):
    s = np.asarray(speeds_rpm) * 2 * math.pi / 60
    ds = xr.Dataset(coords={
        "speed": s, "probe": [p[0] for p in probes],
        "probe_position": ("probe", [p[1] for p in probes]),
        "probe_angle": ("probe", [math.radians(p[2]) for p in probes]),
        "probe_housing": ("probe", [p[3] for p in probes])})
    ds.attrs.update(added_unbalances=json.dumps(added), run=name)
    return ds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--speeds", type=int, default=50)
    ap.add_argument("--bearing-model", default=None)
    ap.add_argument("--skip-thermal", action="store_true")
    args = ap.parse_args()
    with threadpool_limits(1):
        for rig, (path, (lo, hi), z, probes, trial) in RIGS.items():
            doc = tomllib.loads(path.read_text())
            sp = np.linspace(lo, hi, args.speeds)
            runs = [_run(sp, probes, [], "reference"),
                    _run(sp, probes, [{"mass_radius": trial, "angle_deg": 90.0,
                                       "position": z}], "trial")]
            t0 = time.perf_counter()
            model = RigEvidenceModel(doc, str(path), runs, bearing_model=args.bearing_model)
            model.predict({})
            print(f"{rig}: model build + first predict {time.perf_counter() - t0:.2f} s "
                  f"(fast-path films {model.film_models})")
            for name, params in CASES.items():
                if name == "thermal" and (args.skip_thermal or not any(
                        c.name == "thermal" and c.applicable for c in model.causes)):
                    continue
                cold, step = math.inf, math.inf
                for k in range(args.repeat):
                    model.predict({})  # a different parameter set before: a "cold" start
                    t = time.perf_counter()
                    pred = model.predict(params)
                    cold = min(cold, time.perf_counter() - t)
                    # a fit step: every parameter moved by 1e-3 (relative) from the last
                    moved = {p: v * (1 + 1e-3 * (k + 1)) for p, v in params.items()}
                    t = time.perf_counter()
                    pred = model.predict(moved)
                    step = min(step, time.perf_counter() - t)
                print(f"  {name:10s} cold {1e3 * cold:7.1f} ms  fit step {1e3 * step:7.1f} ms  "
                      f"status {pred.status} onset {pred.onset_speed * 30 / math.pi:8.1f} rpm"
                      f"  Newton its {pred.iterations:4d}  load {os.getloadavg()[0]:.2f}")
            prof = cProfile.Profile()
            prof.enable()
            model.predict({"viscosity_factor": 0.9})
            prof.disable()
            st = pstats.Stats(prof)
            total = st.total_tt
            parts = {"equilibria": "equilibrium", "onset (eigenvalues + its equilibria)":
                     "onset", "films": "state"}
            for label, fn in parts.items():
                cum = sum(v[3] for k, v in st.stats.items() if k[2] == fn)
                print(f"    {label}: {cum / total:5.1%} of {1e3 * total:.1f} ms (profiled)")


if __name__ == "__main__":
    main()
