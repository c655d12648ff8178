"""The extended rig TOML: written with the found cause as ordinary rig keys, parsed back,
run by the project's solvers and the CLI, it reproduces the forward model's prediction."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from uqrotor.cli.main import main
from uqrotor.diagnosis.evidence import RigEvidenceModel
from uqrotor.diagnosis.extend import extended_rig_document, write_extended_rig
from uqrotor.physics.rotor.rig import load_rig
from uqrotor.solvers.modal import stability_threshold, unbalance_response

from .test_evidence import LAVAL, make_run

PROBES = [("bearing1_x", 0.0, 0.0, "bearing1"), ("bearing1_y", 0.0, 90.0, "bearing1"),
          ("disk_x", 0.29, 0.0, ""), ("disk_y", 0.29, 90.0, "")]
FOUND = {"pedestal_mass": 0.8, "pedestal_stiffness_x": 9e4, "pedestal_stiffness_y": 1.5e5,
         "pedestal_damping_ratio": 0.04, "seal_cross_stiffness": 800.0,
         "seal_stiffness": 500.0, "seal_damping": 2.0, "seal_force_x": 2.0,
         "bow_amplitude": 2e-5, "bow_angle": -0.6, "radial_clearance[bearing1]": 1.05e-4,
         "viscosity_factor": 0.9, "angle_offset[disk_y]": math.radians(4.0)}


def test_written_rig_reproduces_the_model_prediction(tmp_path):
    doc = tomllib.loads(LAVAL.read_text())
    run = make_run(np.linspace(400.0, 3300.0, 12), PROBES)
    model = RigEvidenceModel(doc, str(LAVAL), [run])
    pred = model.predict(FOUND)
    assert pred.status == 0, pred.message
    path = write_extended_rig(tmp_path / "extended.toml", doc, FOUND, cause="support+seal",
                              file=str(LAVAL), facts=model.facts, note="test data")
    text = path.read_text()
    assert text.startswith("# Extended rig written by uqrotor diagnose")
    written = tomllib.loads(text)
    for key in ("pedestals", "seals", "bows"):
        assert key in written
    assert written["bearings"][0]["pedestal"] == "bearing1_housing"
    assert written["bows"][0]["angle_deg"] == pytest.approx(math.degrees(-0.6))
    assert written["bows"][0]["shape"] == "half-sine"  # the bow cause's shape
    rig = load_rig(path)
    assert rig.name == "decastro2008_laval_extended"
    assert any("extended by uqrotor diagnose" in a for a in rig.assumed)
    s = run["speed"].values
    ref = unbalance_response(rig.system, s).probe_response
    ours = pred.fixed_response[0] + pred.unbalance_response[0] @ model.stated_unbalance
    # the project's equilibrium stops at 1e-4 of the force (10 x the SOR default): 2e-4
    np.testing.assert_allclose(ours, ref, rtol=2e-4, atol=1e-6 * np.abs(ref).max())
    st = stability_threshold(rig.system, model.onset_scan)
    if math.isfinite(pred.onset_speed):
        assert pred.onset_speed == pytest.approx(st.threshold_speed, rel=2e-4)
    else:
        assert not math.isfinite(st.threshold_speed)
    # the CLI runs on it
    assert main(["rotor", str(path), "--analysis", "stability"]) == 0


def test_a_measurement_probe_the_rig_lacks_is_added_at_the_nearest_node():
    doc = tomllib.loads(LAVAL.read_text())
    run = make_run([600.0, 900.0], PROBES + [("mid_45", 0.2, 45.0, "")])
    model = RigEvidenceModel(doc, str(LAVAL), [run])
    out = extended_rig_document(doc, {"angle_offset[mid_45]": math.radians(-3.0)},
                                cause="probe_angle[mid_45]", facts=model.facts)
    p = [t for t in out["probes"] if t["name"] == "mid_45"][0]
    assert p["angle_deg"] == pytest.approx(42.0)
    assert p["position"] == pytest.approx(0.2175)  # nodes every 0.0725 m
    assert any("nearest node" in a for a in out["rig"]["assumed"])


def test_campaign_models_run_on_the_extended_rig(tmp_path):
    """The campaign "rotor" model copies the rig's tables: the seal and the bow of an
    extended rig are kept (its threshold is the loaded rig's, not the nominal one's)."""
    from uqrotor.campaign.models.rotor import RotorModel
    from uqrotor.solvers.rig_runs import linear_threshold

    doc = tomllib.loads(LAVAL.read_text())
    seal = {"seal_cross_stiffness": 800.0, "seal_stiffness": 500.0, "seal_damping": 2.0,
            "seal_force_x": 2.0, "bow_amplitude": 2e-5}
    path = write_extended_rig(tmp_path / "ext.toml", doc, seal, cause="seal")
    out = RotorModel({"rig": str(path), "bearing_model": ""}).evaluate(
        {}, np.random.default_rng(0))
    rig = load_rig(path)
    lo, hi = rig.speed_range
    st = linear_threshold(rig, np.linspace(lo, hi, rig.n_speeds), 6)
    assert out["threshold_speed"] == pytest.approx(st.threshold_speed, rel=1e-9)
    nominal = RotorModel({"rig": str(LAVAL), "bearing_model": ""}).evaluate(
        {}, np.random.default_rng(0))
    assert out["threshold_speed"] < 0.95 * nominal["threshold_speed"]
