"""Ramp-rate check of the seeding explanation: deterministic and k-1 run-ups 3500 -> 6800 rpm
at 52, 26 and 13 rad/s^2 (nominal rig, short bearings, k-1 seeds 0-2 per rate). If the
deterministic onset lags because the unstable mode must grow from almost nothing while the
speed rises, a slower ramp pulls it towards the linear threshold (4490 rpm). Writes
``results/ramp_rates.json`` (~3 min on one core).

    PYTHONPATH=. python studies/onset_ensembles/ramp_rates.py
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from joblib import Parallel, delayed

from uqrotor.campaign.models.onset import OnsetModel

HERE = Path(__file__).resolve().parent
SPAN = (6800.0 - 3500.0) * math.pi / 30.0  # rad/s


def _run(rate: float, k1: bool, seed: int) -> dict:
    model = OnsetModel({"onset": {"k1": k1, "duration": SPAN / rate}})
    out = model.evaluate({}, np.random.default_rng(np.random.SeedSequence([2026, seed])))
    return {"rate": rate, "k1": k1, "seed": seed if k1 else None,
            "onset_speed_rpm": out["onset_speed_rpm"],
            "whip_onset_speed_rpm": out["whip_onset_speed_rpm"]}


def main() -> None:
    jobs = [(rate, False, 0) for rate in (52.4, 26.2, 13.1)]
    jobs += [(rate, True, s) for rate in (52.4, 26.2, 13.1) for s in range(3)]
    rows = Parallel(n_jobs=2)(delayed(_run)(*j) for j in jobs)
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / "ramp_rates.json").write_text(json.dumps(rows, indent=1))
    for r in rows:
        print(r)


if __name__ == "__main__":
    main()
