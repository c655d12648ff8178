"""Regenerate the bundled synthetic measurements (see README.md here for what is hidden).

Run from the repository root: ``python data/measurements/make_examples.py``. Deterministic
(seeded); the files in git were written by this script.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from uqrotor.diagnosis.data import write_measurement
from uqrotor.diagnosis.synthetic import synthesize

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
BEARING = ROOT / "data" / "bearings" / "pietkiewicz2017_two_groove.toml"
RIG = ROOT / "data" / "rigs" / "pietkiewicz2017_jeffcott.toml"


def main() -> None:
    rpm = np.linspace(500.0, 7000.0, 27)
    ds = synthesize("static_locus", BEARING, rpm, hidden={"force_x": -120.0},
                    noise=0.5e-6, seed=20260401)
    write_measurement(ds, HERE / "bearing_locus_seal.csv",
                      config="../bearings/pietkiewicz2017_two_groove.toml",
                      extra={"probe": "eddy-current pair (x, y) at the bearing, relative "
                                      "to the bush centre",
                             "description": "journal centre locus, paper-004 bearing, "
                                            "1373 N downward load",
                             "source": "synthetic (data/measurements/make_examples.py)"})
    rpm = np.linspace(1000.0, 5500.0, 31)
    ds = synthesize("unbalance_response", RIG, rpm, hidden={"viscosity_factor": 0.6},
                    noise=2.0e-6, seed=20260402, probe_x="disc_x", probe_y="disc_y")
    write_measurement(ds, HERE / "jeffcott_runup_oil.csv",
                      config="../rigs/pietkiewicz2017_jeffcott.toml",
                      extra={"description": "1X run-up at the disc, paper-004 Jeffcott rig",
                             "source": "synthetic (data/measurements/make_examples.py)"})
    ds = synthesize("unbalance_response", RIG, rpm,
                    hidden={"runout_real": 8e-6, "runout_imag": 6e-6},
                    noise=2.0e-6, seed=20260403, probe_x="disc_x", probe_y="disc_y")
    write_measurement(ds, HERE / "jeffcott_runup_bow.csv",
                      config="../rigs/pietkiewicz2017_jeffcott.toml",
                      extra={"description": "1X run-up at the disc, paper-004 Jeffcott rig",
                             "source": "synthetic (data/measurements/make_examples.py)"})


if __name__ == "__main__":
    main()
