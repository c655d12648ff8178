"""The ``"onset"`` campaign model (uqrotor.campaign.models.onset): QoIs on a synthetic orbit with
known components, and run-ups of the paper-004 rig (short bearings) through the model."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest
import xarray as xr

from uqrotor.analysis.onset import detect_onset_in_dataset
from uqrotor.campaign import MODELS, load_campaign
from uqrotor.campaign.models.onset import ONSET_DEFAULTS, OnsetModel, onset_qois
from uqrotor.campaign.models.rotor import RotorModel
from uqrotor.errors import ConfigError, InvalidInputError

RPM = math.pi / 30.0


def _synthetic_runup(a_sync=10e-6, a_sub=30e-6, f_sub=40.0, t_on=2.0):
    """Run-up 60 -> 100 Hz in 4 s: a 1X forward circle of radius ``a_sync`` plus, from
    ``t_on``, a forward circle of radius ``a_sub`` at the fixed ``f_sub`` Hz (whip-like)."""
    fs = 5000.0
    t = np.arange(0.0, 4.0, 1.0 / fs)
    f_run = 60.0 + 10.0 * t
    theta = 2 * np.pi * (60.0 * t + 5.0 * t**2)
    z = a_sync * np.exp(1j * theta) + np.where(t >= t_on, a_sub, 0.0) * np.exp(
        2j * np.pi * f_sub * t)
    jp = np.stack([z.real, z.imag], axis=-1)[:, None, :]
    return xr.Dataset({"journal_position": (("time", "bearing", "direction"), jp),
                       "speed": ("time", 2 * np.pi * f_run)},
                      coords={"time": t, "bearing": ["b1"], "direction": ["x", "y"]})


def test_onset_qois_recover_known_components():
    ds = _synthetic_runup()
    o = detect_onset_in_dataset(ds, "b1", window_duration=0.2, overlap=0.75)
    assert o.detected
    # onset: the first window holding the step at t = 2 s (80 Hz = 4800 rpm); windows are
    # 0.2 s (+-1 Hz of ramp = 60 rpm) and hop 0.05 s, so within 120 rpm of 4800
    assert abs(o.onset_speed_rpm - 4800.0) < 120.0
    q = onset_qois(ds, o, 250.0, [4000.0, 5500.0], "b1")
    # 40 Hz is on a 5 Hz bin of the 0.2 s window: the Hann amplitude is exact to ~1 %
    assert q["h2_amplitude_5500rpm"] == pytest.approx(30e-6, rel=0.02)
    assert q["h2_amplitude_near_onset"] == pytest.approx(30e-6, rel=0.02)
    # before the step there is no 40 Hz content (Hann leakage of the 1X, >= 26 Hz away)
    assert q["h2_amplitude_4000rpm"] < 0.01 * 30e-6
    # the two circles line up many times per window: max radius = sum of radii (phase step
    # per sample 2 pi 52/5000 rad -> cos error < 1e-3)
    assert q["orbit_amplitude_5500rpm"] == pytest.approx(40e-6, rel=2e-3)
    assert q["orbit_amplitude_4000rpm"] == pytest.approx(10e-6, rel=1e-6)
    # a speed outside the record has no window
    assert math.isnan(onset_qois(ds, o, 250.0, [9000.0], "b1")["h2_amplitude_9000rpm"])


def test_registered_and_config_errors(tmp_path):
    assert "onset" in MODELS
    assert ONSET_DEFAULTS["onset"]["k1"] is True
    with pytest.raises(InvalidInputError, match="onset.overlap"):
        OnsetModel({"onset": {"overlap": 1.0}})
    with pytest.raises(InvalidInputError, match="onset.speed_start_rpm"):
        OnsetModel({"onset": {"speed_start_rpm": -1.0}})
    cfg = tmp_path / "c.toml"
    cfg.write_text(textwrap.dedent("""
        [campaign]
        output = "o.nc"
        [model]
        name = "onset"
        [model.config.onset]
        duration = 1.0
        [parameters.clearance]
        path = "bearings.*.radial_clearance"
        distribution = "uniform"
        low = 85e-6
        high = 95e-6
        [design]
        method = "mc"
        samples = 2
        """))
    camp = load_campaign(cfg)
    model = camp.build_model()
    assert "onset_speed_rpm" in model.outputs and "h2_amplitude_5500rpm" in model.outputs
    table = model.inner.config["onset"]
    assert table["duration"] == 1.0 and table["speed_stop_rpm"] == 6800.0  # merged defaults
    assert table["profile"] == "ramp" and table["perturbation"] == 1e-3
    assert "onset_growth_rate" in model.outputs
    assert model.outputs["onset_growth_rate"].units == "1/s"
    cfg.write_text(cfg.read_text().replace("duration = 1.0", "bogus = 1.0"))
    with pytest.raises(ConfigError,
                       match=r"model.config.onset.bogus\] is not a key of model 'onset'"):
        load_campaign(cfg).build_model()
    with pytest.raises(InvalidInputError, match="onset.profile"):
        OnsetModel({"onset": {"profile": "sine"}})
    with pytest.raises(InvalidInputError, match="onset.dwell_s"):
        OnsetModel({"onset": {"profile": "steps", "dwell_s": 0.0}})
    with pytest.raises(InvalidInputError, match="onset.perturbation"):
        OnsetModel({"onset": {"perturbation": -1e-3}})


@pytest.mark.slow
def test_runup_onset_above_linear_threshold_and_seeded():
    """k-1 run-up 3500 -> 5300 rpm (52 rad/s^2; starting 1000 rpm below the threshold lets
    the start transient from the static equilibrium die out first): the detected whirl starts
    above the linear threshold (a mode must first become unstable, then grow to a detectable
    size) and within 10 % of it (the paper-004 study measures 6-11 % at this ramp rate);
    the same generator seed gives the same run."""
    onset = {"speed_start_rpm": 3500.0, "speed_stop_rpm": 5300.0, "duration": 3.6,
             "h2_speeds_rpm": [5200.0]}
    k1 = OnsetModel({"onset": onset})
    a = k1.evaluate({}, np.random.default_rng(np.random.SeedSequence(7)))
    b = k1.evaluate({}, np.random.default_rng(np.random.SeedSequence(7)))
    thr = RotorModel({"bearing_model": "short"}).evaluate({}, np.random.default_rng(0))
    assert a == b or all((x == y) or (np.isnan(x) and np.isnan(y)) for x, y in
                         zip(a.values(), b.values(), strict=True))
    th = thr["threshold_speed_rpm"]
    assert th < a["onset_speed_rpm"] < 1.10 * th
    assert a["onset_class"] == 1.0  # whirl first
    assert 0.4 < a["subsync_ratio_at_onset"] < 0.55  # half-frequency whirl
    assert a["h2_amplitude_5200rpm"] > 1e-6  # grown well above round-off by 5200 rpm


def test_fast_campbell_points_equal_modal_analysis():
    """solvers.modal performance path (eigenvalues only, whirl by inverse iteration on the
    quadratic pencil, degenerate pairs through the full eig) against modal_analysis point by
    point: same eigenvalues to round-off (1e-9 relative is the stated tolerance) and the same
    whirl labels; the isotropic spring-supported rotor at rest has exactly degenerate pairs
    (fallback path), the paper-004 rig on short bearings none."""
    from uqrotor.physics.rotor import Material, Rotor, ShaftElement, SpringSupport
    from uqrotor.physics.system import RotorSystem
    from uqrotor.solvers.modal import campbell_diagram, modal_analysis

    steel = Material(2.1e11, 7850.0, poisson_ratio=0.3)
    spring = RotorSystem(Rotor([ShaftElement(0.25, 0.05, steel)] * 4),
                         supports=[SpringSupport("a", 0, 1e7), SpringSupport("b", 4, 1e7)])
    rig, _ = RotorModel({"bearing_model": "short"}).build({})
    for system, speeds in ((spring, [0.0, 100.0, 300.0]), (rig.system, [200.0, 470.0, 600.0])):
        for w in speeds:  # one speed per call: both start the equilibrium cold
            camp = campbell_diagram(system, [w], 4)
            ref = modal_analysis(system, w, 4)
            np.testing.assert_allclose(camp.eigenvalues[0], ref.eigenvalues, rtol=1e-9)
            assert list(camp.whirl[0]) == list(ref.whirl)
            scale = float(np.abs(ref.eigenvalues).max())
            assert camp.max_real_part[0] == pytest.approx(ref.max_real_part, rel=1e-9,
                                                          abs=1e-9 * scale)


def test_stepped_profile_and_matched_seeding_in_the_onset_model():
    """``profile = "steps"`` in the model config runs the stepped run-up (0.3 s at 4000 and
    4300 rpm: 0.6 s, below the threshold, no onset), and a deterministic and a k-1 sample
    of one seed get the same seeding-perturbation realisation (their difference is the
    k-1 load only)."""
    from uqrotor.solvers.rig_runs import simulate_rig

    cfg = {"onset": {"profile": "steps", "speed_start_rpm": 4000.0, "speed_stop_rpm": 4300.0,
                     "step_rpm": 300.0, "dwell_s": 0.3, "k1": False, "window_duration": 0.15,
                     "h2_speeds_rpm": [4300.0]}}
    q = OnsetModel(cfg).evaluate({}, np.random.default_rng(np.random.SeedSequence(3)))
    assert q["onset_class"] == 0.0 and math.isnan(q["onset_growth_rate"])
    assert q["h2_amplitude_4300rpm"] >= 0.0
    rig, _ = RotorModel({"bearing_model": "short"}).build({})
    kw = {"speed_start": 4000 * RPM, "duration": 0.02}
    det, k1 = (simulate_rig(rig, k1=k, rng=np.random.default_rng(np.random.SeedSequence(3)),
                            **kw).dataset for k in (False, True))
    np.testing.assert_array_equal(det["perturbation_draw"].values,
                                  k1["perturbation_draw"].values)
    assert "k1_sign" in k1 and "k1_sign" not in det
    other = simulate_rig(rig, rng=np.random.default_rng(np.random.SeedSequence(4)), **kw)
    assert not np.array_equal(other.dataset["perturbation_draw"].values,
                              det["perturbation_draw"].values)


def test_bundled_stepped_onset_campaign_loads():
    """data/campaigns/onset_steps.toml: the stepped profile and the seeding in a campaign
    TOML, validated before any sample runs."""
    from pathlib import Path

    camp = load_campaign(Path(__file__).resolve().parents[2] / "data/campaigns/onset_steps.toml")
    model = camp.build_model()
    table = model.inner.config["onset"]
    assert table["profile"] == "steps" and table["step_rpm"] == 100.0
    assert table["dwell_s"] == 0.5 and table["perturbation"] == 1e-3
    assert "onset_growth_rate" in model.outputs
