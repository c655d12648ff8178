"""``uqrotor rotor --analysis transient|runup`` on the shipped Jeffcott rig (paper 004),
short-bearing model (``--bearing-model short``: numba path), short runs."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from uqrotor.cli.main import main
from uqrotor.physics.rotor.rig import load_rig
from uqrotor.solvers.rig_runs import rigid_support_frequency, simulate_rig, with_bearing_model

ROOT = Path(__file__).resolve().parents[2]
JEFFCOTT = ROOT / "data" / "rigs" / "pietkiewicz2017_jeffcott.toml"
SHORT = ["--bearing-model", "short", "--no-progress"]
RPM = math.pi / 30


def _json(capsys, argv):
    rc = main(["rotor", str(JEFFCOTT), *argv, "--json"])
    out = capsys.readouterr().out
    return rc, json.loads(out)


def test_transient_writes_the_dataset_and_the_k1_draws_are_seeded(capsys, tmp_path):
    a, b, c = (tmp_path / f"{n}.nc" for n in "abc")
    common = ["--analysis", "transient", "--speed-rpm", "3000", "--duration", "0.2", "--k1",
              *SHORT]
    rc, data = _json(capsys, [*common, "--seed", "7", "--out", str(a)])
    assert rc == 0 and data["status"] == 0
    assert data["bearing_models"] == ["short"] and data["method"] == "numba"
    # 3000 rpm is below the linear threshold (~4490 rpm): no sustained sub-synchronous motion
    assert data["classification"] == "none"
    assert 0.0 < data["max_eccentricity_ratio"]["bearing1"] < 0.5
    _json(capsys, [*common, "--seed", "7", "--out", str(b)])
    _json(capsys, [*common, "--seed", "8", "--out", str(c)])
    with xr.open_dataset(a) as da, xr.open_dataset(b) as db, xr.open_dataset(c) as dc:
        assert da.attrs["uqrotor_schema"] == "transient/1"
        assert float(da["time"][-1]) == pytest.approx(0.2, abs=2e-4)
        np.testing.assert_allclose(da["speed_rpm"], 3000.0)
        # the k-1 draws: signs +-1, dP1 in [0, 20] %, same seed -> same sequence
        sign = da["k1_sign"].values
        assert set(np.unique(sign)) == {-1, 1}
        assert 0.0 <= float(da["k1_delta_percent"].min()) <= float(
            da["k1_delta_percent"].max()) <= 20.0
        np.testing.assert_array_equal(sign, db["k1_sign"].values)
        np.testing.assert_array_equal(da["displacement"].values, db["displacement"].values)
        assert not np.array_equal(sign, dc["k1_sign"].values)


def test_runup_through_the_threshold_detects_whirl_above_the_linear_threshold(capsys,
                                                                             tmp_path):
    out = tmp_path / "runup.nc"
    rc, data = _json(capsys, ["--analysis", "runup", "--speed-start-rpm", "4000",
                              "--speed-stop-rpm", "6000", "--duration", "2", "--k1",
                              *SHORT, "--out", str(out)])
    assert rc == 0 and data["status"] == 0
    thr = data["linear_threshold_speed_rpm"]
    assert 4000 < thr < 5000  # the short-bearing FE rig: ~4490 rpm (modal tests pin it)
    # a run-up onset lags the linear threshold (the whirl grows out of the k-1 noise;
    # docs/design/transient.md: +6 % at a similar ramp) and must come before the end
    assert data["classification"] == "whirl"
    assert 0.98 * thr < data["onset_speed_rpm"] < 6000
    # whirl: sub-synchronous at 0.40-0.5 x the running speed (paper 004, Muszynska)
    assert 0.4 < data["subsynchronous_ratio_at_onset"] < 0.55
    assert data["natural_frequency_hz"] == pytest.approx(44.6, rel=0.02)
    # the disc (node 5) sees the same instability, detected later: the unbalance sits at
    # the disc, whose larger 1X orbit raises the detection level (sub > 0.5 x 1X)
    rc, disc = _json(capsys, ["--analysis", "runup", "--speed-start-rpm", "4000",
                              "--speed-stop-rpm", "6000", "--duration", "2", "--k1",
                              "--location", "5", *SHORT])
    assert disc["classification"] == "whirl"
    assert data["onset_speed_rpm"] <= disc["onset_speed_rpm"] < 6000
    with xr.open_dataset(out) as ds:
        assert ds.attrs["classification"] == "whirl"
        assert float(ds["speed_rpm"][0]) == pytest.approx(4000.0)
        assert float(ds["speed_rpm"][-1]) == pytest.approx(6000.0, rel=1e-3)


def test_rundown_with_acceleration_sets_the_duration(capsys):
    rc, data = _json(capsys, ["--analysis", "runup", "--speed-start-rpm", "3000",
                              "--speed-stop-rpm", "2500", "--acceleration", "200", *SHORT])
    assert rc == 0
    # 500 rpm = 52.36 rad/s at 200 rad/s^2
    assert data["duration_s"] == pytest.approx(500 * RPM / 200, rel=1e-12)
    assert data["acceleration_rad_s2"] == pytest.approx(-200.0, rel=1e-12)
    assert data["classification"] == "none"


def test_rundown_from_whip_reports_where_the_instability_ends(capsys):
    """Paper 002 Laval rig (short bearings, horizontal), HHT at 5e-5 s (the Rayleigh beta K
    term limits RK4 to ~2e-6 s here), a stepped run-down 3600 -> 1800 rpm, 600 rpm steps held
    1.5 s: at 3600 rpm (linear threshold 42.7 Hz = 2563 rpm) the whip grows at ~1.5 1/s,
    locked near the 22.3 Hz natural frequency, to a ~60 um limit cycle by 3000 rpm; it
    survives at 2400 rpm, below the threshold (hysteresis, as in studies/decastro2008_laval),
    and dies at 1800 rpm (0.71X, decaying). (A 2-s ramp down from an equilibrium start at
    3000 rpm, the former version of this test, only holds the start transient: the whip has
    no time to grow.)"""
    rig = ROOT / "data" / "rigs" / "decastro2008_laval.toml"
    rc = main(["rotor", str(rig), "--analysis", "runup", "--speed-start-rpm", "3600",
               "--speed-stop-rpm", "1800", "--profile", "steps", "--step-rpm", "600",
               "--dwell-s", "1.5", "--integrator", "hht", "--time-step", "5e-5",
               "--no-progress", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert rc == 0 and data["status"] == 0
    assert data["classification"] == "whip"
    assert data["natural_frequency_hz"] == pytest.approx(22.3, rel=0.01)
    assert data["onset_speed_rpm"] == pytest.approx(3600.0)
    assert 1.0 < data["onset_growth_rate_1_s"] < 2.5
    thr = data["linear_threshold_speed_rpm"]
    assert 2400 < thr < 2700
    assert 1800 < data["instability_end_speed_rpm"] < thr
    assert data["max_eccentricity_ratio"]["bearing1"] > 0.5  # a grown limit cycle


def test_segmented_run_equals_one_run():
    """Segments continue from the exact state, speed and shaft angle: same arithmetic up to
    rounding of the restarted speed profile (1e-9 of the motion). Without the seeding
    perturbation, whose draws restart with every segment (as the k-1 draws do)."""
    rig = with_bearing_model(load_rig(JEFFCOTT), "short")
    kw = {"speed_start": 3000 * RPM, "speed_stop": 3600 * RPM, "duration": 0.06,
          "perturbation": 0.0}
    one = simulate_rig(rig, segments=1, **kw).dataset
    done = []
    three = simulate_rig(rig, segments=3, progress=done.append, **kw).dataset
    assert three.attrs["segments"] == 3
    assert len(done) == 3 and done[-1] == 1.0 and np.all(np.diff(done) > 0)
    np.testing.assert_allclose(three["time"], one["time"], rtol=0, atol=1e-12)
    q1, q3 = one["displacement"].values, three["displacement"].values
    scale = np.max(np.abs(q1 - q1[0]))
    np.testing.assert_allclose(q3, q1, rtol=0, atol=1e-9 * np.max(np.abs(q1)) + 1e-6 * scale)


def test_rigid_support_frequency_of_the_laval_rig_is_its_first_critical():
    # paper 002: first critical near 22 Hz (their Fig. 8); the rig's shaft with pinned
    # journals gives 22.3 Hz, within 3 %
    rig = load_rig(ROOT / "data" / "rigs" / "decastro2008_laval.toml")
    assert rigid_support_frequency(rig) == pytest.approx(22.0, rel=0.03)


@pytest.mark.parametrize("argv, message", [
    (["--analysis", "runup", "--speed-start-rpm", "0"], "--speed-start-rpm must be > 0"),
    (["--analysis", "runup", "--acceleration", "10", "--duration", "1"],
     "--acceleration and --duration must not both be given"),
    (["--analysis", "runup", "--speed-rpm", "3000"], "--speed-rpm must not be given"),
    (["--analysis", "transient", "--speed-rpm", "3000", "4000"], "--speed-rpm must be one"),
    (["--analysis", "runup", "--speed-start-rpm", "3000", "--speed-stop-rpm", "3000"],
     "--speed-stop-rpm must differ"),
    (["--analysis", "runup", "--profile", "steps", "--step-rpm", "100"],
     "--dwell-s must be given with --profile steps"),
    (["--analysis", "runup", "--step-rpm", "100"], "--step-rpm must not be given with --profile"),
    (["--analysis", "runup", "--profile", "steps", "--step-rpm", "100", "--dwell-s", "1",
      "--duration", "2"], "--duration must not be given with --profile steps"),
    (["--analysis", "transient", "--profile", "steps"],
     "--profile must not be given for --analysis transient"),
])
def test_bad_options_are_one_line_errors(argv, message, capsys):
    rc = main(["rotor", str(JEFFCOTT), *argv, *SHORT])
    err = capsys.readouterr().err
    assert rc == 2 and message in err and len(err.strip().splitlines()) == 1


def test_unknown_location_names_the_allowed_ones(capsys):
    rc = main(["rotor", str(JEFFCOTT), "--analysis", "transient", "--duration", "0.05",
               "--location", "bearing9", *SHORT])
    err = capsys.readouterr().err
    assert rc == 2 and "location must be one of" in err and "bearing1" in err


def test_bad_config_names_file_and_key(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(JEFFCOTT.read_text().replace("viscosity = 0.02", "viscosity = -0.02", 1))
    rc = main(["rotor", str(bad), "--analysis", "transient", "--duration", "0.01", *SHORT])
    err = capsys.readouterr().err
    assert rc == 2
    assert str(bad) in err and "[bearings[0].viscosity]" in err
    assert "must be a finite number > 0 Pa s" in err


def test_k1_without_unbalance_names_the_missing_key(tmp_path, capsys):
    text = JEFFCOTT.read_text()
    start = text.index("[[unbalances]]")
    end = text.index("[[probes]]")
    rig = tmp_path / "no_unbalance.toml"
    rig.write_text(text[:start] + text[end:])
    rc = main(["rotor", str(rig), "--analysis", "transient", "--duration", "0.01", "--k1",
               *SHORT])
    err = capsys.readouterr().err
    assert rc == 2 and "[unbalances]" in err and "k-1" in err


def test_stepped_runup_holds_each_speed_and_reports_the_protocol(capsys, tmp_path):
    """Paper 004's procedure: 4000 -> 5000 rpm in 250 rpm steps held 0.3 s. Every sample of
    the record is at one of the five speeds; the whirl is found at the first step above the
    4490 rpm linear threshold whose dwell lets it grow past half the 1X amplitude (4750 rpm,
    growth 3.6 1/s there; at 4500 rpm it is 0.15 1/s); the protocol (profile, dwell, the
    seeding perturbation) is in the summary and the dataset attributes."""
    out = tmp_path / "steps.nc"
    rc, data = _json(capsys, ["--analysis", "runup", "--speed-start-rpm", "4000",
                              "--speed-stop-rpm", "5000", "--profile", "steps", "--step-rpm",
                              "250", "--dwell-s", "0.3", *SHORT, "--out", str(out)])
    assert rc == 0 and data["status"] == 0
    assert data["profile"] == "steps" and data["step_rpm"] == 250.0
    assert data["n_speeds"] == 5
    assert data["dwell_s"] == pytest.approx(0.3, abs=2e-4)  # whole output samples
    assert data["duration_s"] == pytest.approx(5 * data["dwell_s"], rel=1e-3)
    assert data["perturbation"]["level"] == 1e-3
    assert data["perturbation"]["rms_force_N"] == pytest.approx(1e-3 * 280 * 9.80665 / 2,
                                                                rel=1e-2)
    thr = data["linear_threshold_speed_rpm"]
    assert data["classification"] == "whirl"
    assert thr <= data["onset_speed_rpm"] <= 5000.0
    assert data["onset_speed_rpm"] == pytest.approx(4750.0, abs=251.0)
    assert data["onset_growth_rate_1_s"] > 0
    with xr.open_dataset(out) as ds:
        np.testing.assert_allclose(np.unique(np.round(ds["speed_rpm"].values, 6)),
                                   [4000, 4250, 4500, 4750, 5000])
        assert ds.attrs["profile"] == "steps" and ds.attrs["step_rpm"] == 250.0
        assert ds.attrs["perturbation_level"] == 1e-3
        assert ds["perturbation_draw"].dims == ("perturbation_load", "perturbation_update")
        assert ds.attrs["onset_growth_rate_1_s"] == data["onset_growth_rate_1_s"]


@pytest.mark.parametrize("analysis, argv, answer", [
    ("static", ["--speed-rpm", "3000"], lambda d: d["bearings"]["bearing1"]["eccentricity_ratio"]),
    ("modal", ["--speed-rpm", "3000", "--n-modes", "3"], lambda d: d["natural_frequency_hz"][2]),
    ("stability", ["--speed-rpm", "4000", "5000", "--n-speeds", "3"],
     lambda d: d["threshold_speed_rpm"]),
    ("unbalance", ["--speed-rpm", "2000", "3000", "--n-speeds", "3"],
     lambda d: d["probes"]["disc_x"]["peak_amplitude_m"]),
    ("transient", ["--speed-rpm", "3000", "--duration", "0.004"],
     lambda d: d["max_eccentricity_ratio"]["bearing1"]),
    ("runup", ["--speed-start-rpm", "3000", "--speed-stop-rpm", "3050", "--duration", "0.004"],
     lambda d: d["max_eccentricity_ratio"]["bearing1"]),
])
def test_bearing_model_applies_to_every_analysis(analysis, argv, answer, capsys):
    """--bearing-model short vs finite changes the answer of every analysis (the short film
    of this L/D 0.5 two-groove bearing is stiffer: e.g. threshold 4490 vs 4325 rpm)."""
    results = {}
    for model in ("short", "finite"):
        rc, data = _json(capsys, ["--analysis", analysis, *argv, "--bearing-model", model,
                                  "--no-progress"])
        assert rc == 0
        if "bearing_models" in data:
            assert data["bearing_models"] == [model]
        results[model] = answer(data)
    assert results["short"] != pytest.approx(results["finite"], rel=1e-3), results


def test_bearing_model_is_refused_for_a_rig_without_journal_bearings(tmp_path, capsys):
    text = JEFFCOTT.read_text()
    start, end = text.index("[[bearings]]"), text.index("[[unbalances]]")
    supports = "".join(f"[[supports]]\nname = \"s{i}\"\nposition = {z}\nstiffness = 1e8\n\n"
                       for i, z in enumerate((0.0, 1.4)))
    rig = tmp_path / "ball_bearings.toml"
    rig.write_text(text[:start] + supports + text[end:])
    rc = main(["rotor", str(rig), "--analysis", "modal", "--bearing-model", "short"])
    err = capsys.readouterr().err
    assert rc == 2 and "--bearing-model must not be given for a rig without journal" in err
    assert main(["rotor", str(rig), "--analysis", "modal", "--json"]) == 0


def test_profile_and_bearing_model_choices_match_their_homes():
    from uqrotor.cli.rotor import _BEARING_MODELS, _PROFILES
    from uqrotor.physics.loads import SPEED_PROFILES
    from uqrotor.physics.rotor.rig import BEARING_MODELS

    assert _PROFILES == SPEED_PROFILES
    assert _BEARING_MODELS == tuple(BEARING_MODELS)


def test_table_is_a_third_bearing_model_choice():
    """--bearing-model table re-parses every bearing as the film-table model (the table is
    built or loaded on first use, not here)."""
    from uqrotor.cli.main import build_parser

    args = build_parser().parse_args(["rotor", str(JEFFCOTT), "--analysis", "static",
                                      "--bearing-model", "table"])
    assert args.bearing_model == "table"
    rig = with_bearing_model(load_rig(JEFFCOTT), "table")
    assert {b.bearing.model for b in rig.system.bearings} == {"table"}


def test_static_summary_of_a_tilted_bush_shows_the_film_tilt_moment_and_edge(capsys,
                                                                             tmp_path):
    """A rig with a tilted bush (issue 10 sec. 3): the static summary reports what the tilt
    changes at that bearing (film tilt = shaft slope - bush tilt, film moment, the largest
    eccentricity along the bearing); an aligned bearing's entry stays as before."""
    rig = tmp_path / "tilted.toml"
    rig.write_text(JEFFCOTT.read_text().replace(
        'name = "bearing1"\nposition = 0.0', 'name = "bearing1"\nposition = 0.0\n'
        'tilt = [0.0, 1.5e-3]', 1))
    rc = main(["rotor", str(rig), "--analysis", "static", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert rc == 0
    b1, b2 = data["bearings"]["bearing1"], data["bearings"]["bearing2"]
    # the shaft's own sag slope at the journal is -0.28 mrad (rotor_model.md)
    assert b1["film_tilt_rad"][1] == pytest.approx(-0.28e-3 - 1.5e-3, rel=0.02)
    assert b1["edge_eccentricity_ratio"] > b1["eccentricity_ratio"] + 0.2
    assert abs(b1["moment_N_m"][0]) > 1.0  # N m: restoring the tilt (test_rotor_tilt.py)
    assert "moment_N_m" not in b2
