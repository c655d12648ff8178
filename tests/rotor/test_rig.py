"""Rig TOML files: the shipped rigs parse and match their papers; errors name file and key."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from uqrotor.errors import ConfigError
from uqrotor.physics.bearing import JournalBearing
from uqrotor.physics.rotor.rig import build_bearing, load_rig, parse_rig
from uqrotor.solvers.modal import stability_threshold

RIGS = Path(__file__).resolve().parents[2] / "data" / "rigs"


def _minimal():
    return {
        "rig": {"name": "t", "orientation": "horizontal"},
        "material": {"youngs_modulus": 2.1e11, "density": 7850.0, "poisson_ratio": 0.3},
        "shaft": {"sections": [{"length": 0.5, "outer_diameter": 0.05, "n_elements": 2}]},
        "bearings": [{"name": "a", "node": 0, "diameter": 0.05, "length": 0.02,
                      "radial_clearance": 5e-5, "viscosity": 0.02, "model": "short"},
                     {"name": "b", "position": 0.5, "diameter": 0.05, "length": 0.02,
                      "radial_clearance": 5e-5, "viscosity": 0.02, "model": "short"}],
    }


def test_pietkiewicz_rig_matches_paper_masses():
    rig = load_rig(RIGS / "pietkiewicz2017_jeffcott.toml")
    s = rig.system
    # paper 004 sec. 3: whole rotor 280 kg, disc 185 kg; 0.1 % covers the rounded inertias
    assert s.rotor.total_mass == pytest.approx(280.0, rel=1e-3)
    assert s.rotor.disks[0].mass == 185.0
    assert [b.node for b in s.bearings] == [0, 10]
    brg = s.bearings[0].bearing
    assert isinstance(brg, JournalBearing)
    assert brg.geometry.layout == "two-axial-groove"
    assert brg.geometry.length / brg.geometry.diameter == pytest.approx(0.5)
    assert s.gravity[1] < 0 and rig.speed_range[1] == pytest.approx(7000 * math.pi / 30)
    assert rig.assumed and "Pietkiewicz" in rig.source


def test_decastro_rig_first_critical_near_22_hz():
    # paper 002 sec. 3.2: resonance close to 22 Hz, whip near 45 Hz (about twice it) in the
    # run-downs. The linear model must put the first forward critical within 10 % of 22 Hz
    # (the paper reads it off a run-down plot) and the threshold between 1.5x and 2.5x of it.
    rig = load_rig(RIGS / "decastro2008_laval.toml")
    s = rig.system
    assert s.rotor.disks[0].mass == pytest.approx(7800 * math.pi / 4 * 0.095**2 * 0.043)
    assert s.rotor.rayleigh_beta == 2.5e-5
    assert s.unbalances[0].mass_radius == 2e-5
    speeds = np.linspace(*rig.speed_range, 12)
    res = stability_threshold(s, speeds, n_modes=4)
    crit_hz = res.critical_speeds / (2 * math.pi)
    assert crit_hz[0] == pytest.approx(22.0, rel=0.1)
    thr_hz = res.threshold_speed / (2 * math.pi)
    assert 1.5 * crit_hz[0] < thr_hz < 2.5 * crit_hz[0]
    # whip locks onto the first natural frequency: whirl frequency within 10 % of it
    assert res.whirl_frequency == pytest.approx(crit_hz[0], rel=0.1)


def test_vertical_orientation_has_no_gravity():
    d = _minimal()
    d["rig"]["orientation"] = "vertical"
    rig = parse_rig(d)
    assert rig.system.gravity == (0.0, 0.0)
    assert rig.system.bearings[1].node == 2


@pytest.mark.parametrize("mutate, key, text", [
    (lambda d: d["bearings"][0].update(radial_clearance=-1.0), "bearings[0].radial_clearance",
     "must be a finite number > 0 m"),
    (lambda d: d["bearings"][0].update(layout="three-lobe"), "bearings[0].layout",
     "must be one of 'full', 'two-axial-groove'"),
    (lambda d: d["bearings"][1].update(position=0.3), "bearings[1].position",
     "must be a node position"),
    (lambda d: d["shaft"].pop("sections"), "shaft.sections", "non-empty array"),
    (lambda d: d["rig"].update(orientation="sideways"), "rig.orientation", "must be one of"),
    (lambda d: d.update(bogus={}), "bogus", "is not a rig table"),
    (lambda d: d["bearings"][0].update(pedestal="p9"), "bearings[0].pedestal",
     "must be one of"),
    (lambda d: d["bearings"][0].update(colour="red"), "bearings[0].colour",
     r"is not a \[\[bearings\]\] key; allowed: cavitation"),
])
def test_config_errors_name_file_and_key(mutate, key, text):
    d = _minimal()
    mutate(d)
    with pytest.raises(ConfigError, match=text) as info:
        parse_rig(d, file="rig.toml")
    assert info.value.key == key
    assert info.value.file == "rig.toml"
    assert str(info.value).startswith(f"rig.toml: [{key}]")


def test_load_rig_reports_bad_toml(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[rig\nname = 1\n")
    with pytest.raises(ConfigError, match="is not valid TOML") as info:
        load_rig(p)
    assert info.value.file == str(p)


def test_build_bearing_short_model():
    b = build_bearing({"diameter": 0.031, "length": 0.01, "radial_clearance": 9e-5,
                       "viscosity": 0.04, "model": "short"})
    assert b.radial_clearance == 9e-5 and b.model == "short"
    fx, fy = b.force(1e-5, -3e-5, 0.0, 0.0, 200.0)
    assert np.isfinite(fx) and fy > 0  # film pushes the low journal up
