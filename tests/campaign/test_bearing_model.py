"""Campaign model "bearing" through the real runner: samples equal direct bearing solves."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.campaign import load_campaign, run_campaign
from uqrotor.errors import ConfigError
from uqrotor.physics.bearing import BearingGeometry, JournalBearing


def _config(tmp_path, **model):
    return {
        "campaign": {"seed": 3, "output": str(tmp_path / "b.nc"), "chunk_size": 4},
        "model": {"name": "bearing", "config": {"speed_rpm": 3000.0, **model}},
        "parameters": {
            "clearance": {"path": "bearing.radial_clearance", "distribution": "uniform",
                          "low": 80e-6, "high": 100e-6, "units": "m"},
            "load": {"path": "load", "distribution": "uniform", "low": 1000.0, "high": 2000.0,
                     "units": "N"}},
        "design": {"method": "lhs", "samples": 6},
        "statistics": {"deterministic": False},
    }


def test_samples_equal_direct_solves(tmp_path):
    ds = run_campaign(load_campaign(_config(tmp_path)), progress=False)
    assert np.all(ds["status"].values == 0)
    for i in (0, 5):
        c = float(ds["input_clearance"][i])
        w = float(ds["input_load"][i])
        geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=c,
                               layout="two-axial-groove", groove_width_deg=20.0)
        op = JournalBearing(geom, 0.02).equilibrium(w, 3000 * 2 * math.pi / 60)
        assert float(ds["eccentricity_ratio"][i]) == pytest.approx(op.eccentricity_ratio,
                                                                     rel=1e-9)
        assert float(ds["K_xy"][i]) == pytest.approx(op.stiffness[0, 1], rel=1e-9)
        assert math.isnan(float(ds["max_temperature"][i]))  # isothermal
    assert ds["K_xy"].attrs["units"] == "N/m"


def test_unknown_bearing_key_is_a_config_error(tmp_path):
    cfg = _config(tmp_path, bearing={"diameter": 0.1, "length": 0.05,
                                     "radial_clearance": 90e-6, "viscosity": 0.02,
                                     "colour": "red"})
    # the model is built once by load_campaign (issue 12): the error comes before any run
    with pytest.raises(ConfigError, match=r"model.config.bearing.colour\] is not a bearing "
                                          r"key; did you mean 'color'|model.config.bearing"
                                          r".colour\] is not a bearing key"):
        load_campaign(cfg)
    assert not (tmp_path / "b.nc").exists()
