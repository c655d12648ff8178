"""The ``"rotor"`` campaign model (uqrotor.campaign.models.rotor.RotorModel) through the real
runner, on the paper 004 Jeffcott rig with short (Ocvirk) bearings."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

from uqrotor.campaign import MODELS, load_campaign, run_campaign
from uqrotor.campaign.models.rotor import ROTOR_DEFAULTS, RotorModel
from uqrotor.errors import ConfigError, InvalidInputError
from uqrotor.kernels.short_bearing import short_bearing_equilibrium

G = 9.80665  # m/s^2, the rig parser's standard gravity

CAMPAIGN = """
[campaign]
seed = 5
output = "rotor.nc"
[model]
name = "rotor"
[model.config]
rig = "data/rigs/pietkiewicz2017_jeffcott.toml"
eccentricity_speed_rpm = 3000.0
[parameters.clearance]
path = "bearings.*.radial_clearance"
distribution = "uniform"
low = 80e-6
high = 100e-6
units = "m"
[parameters.viscosity]
path = "bearings.*.viscosity"
distribution = "uniform"
low = 0.018
high = 0.022
units = "Pa s"
[design]
method = "mc"
samples = 6
"""


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "c.toml"
    p.write_text(textwrap.dedent(text))
    return p


def test_registered_under_rotor_with_rig_tables_as_paths():
    assert "rotor" in MODELS
    d = MODELS["rotor"].defaults
    assert d["rig"] == "data/rigs/pietkiewicz2017_jeffcott.toml"
    assert [b["radial_clearance"] for b in d["bearings"]] == [90e-6, 90e-6]
    assert d["bearings"][0]["offset_y"] == 0.0  # misalignment reachable as a path


def test_mc_campaign_through_the_runner_matches_closed_forms(tmp_path):
    ds = run_campaign(_write(tmp_path, CAMPAIGN), progress=False)
    assert np.all(ds["status"].values == 0)
    c = ds["input_clearance"].values
    mu = ds["input_viscosity"].values
    eps = ds["eccentricity_ratio"].values
    # the two-bearing rotor is statically determinate and symmetric: each short bearing
    # carries half the weight (280.02 kg: the steel shaft is 86.32 kg), so the FE
    # equilibrium must equal the closed-form Ocvirk equilibrium (bisection to 1e-12) to the
    # Newton tolerance of the FE solve
    rig, _ = RotorModel({}).build({})
    weight = -float(rig.system.gravity_force() @ rig.system.translation_vector("y"))
    assert weight == pytest.approx(280.0 * G, rel=1e-3)
    w = 3000 * math.pi / 30
    for ci, mi, ei in zip(c, mu, eps, strict=True):
        ref = short_bearing_equilibrium(0.5 * weight, w, 0.05, 0.05, ci, mi)[0]
        assert ei == pytest.approx(ref, rel=1e-6)
    # Sommerfeld scaling of the short bearing: eps depends on mu / c^2 only, decreasing
    order = np.argsort(mu / c ** 2)
    assert np.all(np.diff(eps[order]) < 0)
    # a threshold inside the rig's 500-7000 rpm grid for every sample, whirl ratio ~0.5
    thr = ds["threshold_speed_rpm"].values
    assert np.all((thr > 500) & (thr < 7000))
    assert np.all((ds["whirl_frequency_ratio"].values > 0.4)
                  & (ds["whirl_frequency_ratio"].values < 0.6))
    # the sample values are what a direct evaluation of the same point gives
    direct = RotorModel({}).evaluate({"bearings.*.radial_clearance": float(c[0]),
                                      "bearings.*.viscosity": float(mu[0])}, None)
    assert float(ds["threshold_speed"][0]) == pytest.approx(direct["threshold_speed"],
                                                            rel=1e-12)
    assert ds["threshold_speed"].attrs["units"] == "rad/s"


def test_unknown_path_is_a_config_error_naming_the_key(tmp_path):
    bad = CAMPAIGN.replace('path = "bearings.*.radial_clearance"',
                           'path = "bearings.*.clearance"')
    with pytest.raises(ConfigError, match=r"\[parameters\.clearance\.path\].*"
                                          r"'bearings\.\*\.clearance'"):
        load_campaign(_write(tmp_path, bad))


def test_direct_evaluate_errors_name_the_path_and_the_rig_key():
    model = RotorModel({})
    with pytest.raises(InvalidInputError, match=r"'bearings\.\*\.nope'"):
        model.evaluate({"bearings.*.nope": 1.0}, None)
    # another rig: its own tables; a path only the default rig has fails naming it
    laval = RotorModel({"rig": "data/rigs/decastro2008_laval.toml"})
    with pytest.raises(InvalidInputError, match=r"'point_masses\.0\.mass'"):
        laval.evaluate({"point_masses.0.mass": 1.0}, None)
    out = laval.evaluate({"bearings.*.viscosity": 0.04}, None)
    # paper 002: first critical near 22 Hz (1320 rpm)
    assert out["critical_speed_1"] * 30 / math.pi == pytest.approx(1320, rel=0.1)
    # a rig value out of range is the rig parser's ConfigError naming the rig key
    with pytest.raises(ConfigError,
                       match=r"\[bearings\[0\]\.viscosity\] must be a finite number > 0 Pa s"):
        model.evaluate({"bearings.0.viscosity": -1.0}, None)


def test_runup_qois_use_the_sample_generator():
    # start 490 rpm below the 4490 rpm threshold (ramp ~120 rad/s^2): from 4300 rpm the
    # whirl mode's start transient (damping ratio ~0.002 there) is still present when the
    # threshold is crossed, and the onset detector rightly reports that one whirl from the
    # first window
    cfg = {"runup": {**ROTOR_DEFAULTS["runup"], "enabled": True, "duration": 1.7,
                     "speed_start_rpm": 4000.0, "speed_stop_rpm": 6000.0}}
    model = RotorModel(cfg)
    assert "onset_speed" in model.outputs
    a = model.evaluate({}, np.random.default_rng(1))
    b = model.evaluate({}, np.random.default_rng(1))
    assert a == b  # same generator state -> same k-1 draws -> same run
    assert a["onset_class"] == 1.0  # whirl first (paper 004: whirl before whip)
    assert a["threshold_speed"] < a["onset_speed"] < 6000 * math.pi / 30
