"""``uqrotor bearing``: JSON contract, table, figure, and one-line errors with exit codes."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from uqrotor.cli.main import main
from uqrotor.physics.bearing import BearingGeometry, JournalBearing

BASE = ["bearing", "--diameter", "0.1", "--length", "0.05", "--clearance", "90e-6",
        "--viscosity", "0.02", "--load", "1373"]
EXAMPLE = Path(__file__).resolve().parents[2] / "data" / "bearings" / \
    "pietkiewicz2017_two_groove.toml"
REQUIRED = ("eccentricity_ratio", "attitude_angle_deg", "sommerfeld_number",
            "min_film_thickness_m", "max_pressure_Pa", "stiffness_N_per_m",
            "damping_N_s_per_m", "dimensionless", "whirl_frequency_ratio",
            "threshold_speed_rpm", "converged", "iterations", "residual")


def run_cli(capsys, args):
    code = main(args)
    out, err = capsys.readouterr()
    return code, out, err


def test_json_one_object_per_speed_matches_the_api(capsys):
    code, out, err = run_cli(capsys, BASE + ["--speed-rpm", "1000", "3000",
                                             "--layout", "two-axial-groove", "--json"])
    assert code == 0, err
    rows = [json.loads(line) for line in out.strip().splitlines()]
    assert len(rows) == 2
    for row in rows:
        for key in REQUIRED:
            assert key in row
        assert set(row["dimensionless"]) == {"Kxx", "Kxy", "Kyx", "Kyy", "Bxx", "Bxy", "Byx",
                                             "Byy"}
        assert len(row["stiffness_N_per_m"]) == 2 and len(row["damping_N_s_per_m"][0]) == 2
        assert row["converged"] is True
    geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6,
                           layout="two-axial-groove")
    op = JournalBearing(geom, 0.02).equilibrium(1373.0, 3000 * 2 * math.pi / 60)
    assert rows[1]["eccentricity_ratio"] == pytest.approx(op.eccentricity_ratio, rel=1e-4)
    assert rows[1]["stiffness_N_per_m"][0][1] == pytest.approx(op.stiffness[0, 1], rel=1e-3)


def test_config_table_and_figure(capsys, tmp_path):
    fig = tmp_path / "b.png"
    code, out, err = run_cli(capsys, ["bearing", "--config", str(EXAMPLE), "--speed-rpm",
                                      "1000", "2000", "--figure", str(fig)])
    assert code == 0, err
    assert "two-axial-groove" in out and "1000" in out and "threshold" in out
    assert fig.stat().st_size > 10_000


def test_short_model_option(capsys):
    code, out, _ = run_cli(capsys, BASE + ["--speed-rpm", "3000", "--model", "short",
                                           "--json"])
    assert code == 0
    assert json.loads(out)["converged"] is True


@pytest.mark.parametrize("extra, words", [
    (["--speed-rpm", "3000", "--layout", "bogus"], ["--layout", "bogus", "full"]),
    (["--speed-rpm", "3000", "--model", "long"], ["--model", "long", "short"]),
    (["--speed-rpm", "-5"], ["--speed-rpm", "-5", "> 0"]),
    (["--speed-rpm", "nan"], ["--speed-rpm", "nan", "finite"]),
    (["--speed-rpm", "3000", "--grid", "64by16"], ["--grid", "64by16", "N_THETAxN_AXIAL"]),
])
def test_bad_options_exit_2_with_one_line(capsys, extra, words):
    with pytest.raises(SystemExit) as info:
        main(BASE + extra)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err


@pytest.mark.parametrize("args, words", [
    (["bearing", "--diameter", "0.1", "--length", "0.05", "--clearance", "0.01",
      "--viscosity", "0.02", "--load", "100", "--speed-rpm", "1000"],
     ["--clearance", "c/R <= 0.02", "0.01"]),
    (BASE + ["--speed-rpm", "1000", "--layout", "two-axial-groove", "--grid", "16x8"],
     ["grid", "16", "too coarse", "20 deg groove"]),
    (["bearing", "--length", "0.05", "--load", "1", "--speed-rpm", "1"],
     ["--diameter", "required"]),
])
def test_bad_values_exit_2_with_one_line(capsys, args, words):
    code, _, err = run_cli(capsys, args)
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err


def test_malformed_config_names_file_and_key(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(EXAMPLE.read_text().replace("viscosity = 0.02", "viscosity = 0.02\ncolour = 1"))
    code, _, err = run_cli(capsys, ["bearing", "--config", str(bad)])
    assert code == 2
    assert str(bad) in err and "bearing.colour" in err and "allowed" in err
    broken = tmp_path / "broken.toml"
    broken.write_text("[bearing\n")
    code, _, err = run_cli(capsys, ["bearing", "--config", str(broken)])
    assert code == 2 and "malformed TOML" in err


def test_runtime_failure_exit_1_without_traceback(capsys):
    # S ~ 1e-7: a load no film of this bearing can carry (eps -> 1)
    code, _, err = run_cli(capsys, BASE[:-1] + ["5e8", "--speed-rpm", "10"])
    assert code == 1
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "S = " in err


def test_installed_entry_point_help():
    res = subprocess.run([sys.executable, "-m", "uqrotor.cli.main", "bearing", "--help"],
                         capture_output=True, text=True, check=True)
    assert "eccentricity_ratio" in res.stdout and "SI units" in res.stdout


THERMAL_KEYS = ("max_temperature_C", "outlet_temperature_C", "power_loss_W", "side_flow_m3_s",
                "effective_viscosity_Pa_s", "thermal_iterations")


def test_thermal_json_matches_the_api(capsys):
    """--thermal thd with the paper-004 oil (--viscosity-beta): the JSON thermal fields are
    the API's operating point (same solver, same defaults: equal to round-off)."""
    from uqrotor.physics.bearing.lubricant import user_oil

    code, out, err = run_cli(capsys, BASE + ["--speed-rpm", "4000", "--layout",
                                             "two-axial-groove", "--thermal", "thd",
                                             "--viscosity-beta", "0.03",
                                             "--supply-temperature", "40", "--json"])
    assert code == 0, err
    row = json.loads(out)
    for key in THERMAL_KEYS:
        assert row[key] is not None, key
    geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6,
                           layout="two-axial-groove")
    op = JournalBearing(geom, lubricant=user_oil(0.02, beta=0.03), thermal="thd",
                        supply_temperature=313.15).equilibrium(1373.0, 4000 * math.pi / 30)
    assert row["max_temperature_C"] == pytest.approx(op.max_temperature - 273.15, abs=1e-9)
    assert row["eccentricity_ratio"] == pytest.approx(op.eccentricity_ratio, rel=1e-12)
    assert row["thermal_iterations"] == op.thermal_iterations
    assert 40.0 < row["outlet_temperature_C"] < row["max_temperature_C"]
    assert "moment_N_m" not in row


def test_lubricant_tilt_and_table(capsys):
    code, out, err = run_cli(capsys, ["bearing", "--diameter", "0.1", "--length", "0.05",
                                      "--clearance", "90e-6", "--lubricant", "ISO-VG-46",
                                      "--thermal", "effective", "--load", "1373",
                                      "--speed-rpm", "3000", "--tilt-rad", "0", "-1e-3",
                                      "--json"])
    assert code == 0, err
    row = json.loads(out)
    assert row["tilt_rad"] == [0.0, -0.001] and len(row["moment_N_m"]) == 2
    assert row["moment_N_m"][0] < 0  # Mx < 0 opposes a negative dy/dz (restoring)
    code, out, err = run_cli(capsys, BASE + ["--speed-rpm", "2000", "--thermal", "thd",
                                             "--viscosity-beta", "0.03"])
    assert code == 0, err
    assert "thermal model thd" in out and "T_max" in out


@pytest.mark.parametrize("extra, words", [
    (["--thermal", "bogus"], ["--thermal", "bogus", "thd"]),
    (["--viscosity-beta", "-1"], ["--viscosity-beta", "-1", ">= 0"]),
    (["--tilt-rad", "0"], ["--tilt-rad", "2 arguments"]),
])
def test_bad_thermal_options_exit_2_with_one_line(capsys, extra, words):
    with pytest.raises(SystemExit) as info:
        main(BASE + ["--speed-rpm", "3000"] + extra)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err


NO_OIL = ["bearing", "--diameter", "0.1", "--length", "0.05", "--clearance", "90e-6",
          "--load", "1373", "--speed-rpm", "3000"]


@pytest.mark.parametrize("args, words", [
    (BASE + ["--speed-rpm", "3000", "--thermal", "thd"],
     ["--thermal thd", "--lubricant", "--viscosity-beta"]),
    (NO_OIL + ["--lubricant", "VG5"], ["--lubricant", "VG5", "ISO-VG-32, ISO-VG-46"]),
    (NO_OIL + ["--lubricant", "ISO-VG-32", "--supply-temperature", "-50"],
     ["--supply-temperature", "-50 C", "pour point", "-30 C"]),
    (BASE + ["--speed-rpm", "3000", "--lubricant", "ISO-VG-32"],
     ["--viscosity", "--lubricant", "exclude"]),
    (BASE + ["--speed-rpm", "3000", "--tilt-rad", "0", "0.01"],
     ["--tilt-rad", "0.01", "< c / (L/2) = 0.0036 rad"]),
])
def test_bad_thermal_values_exit_2_with_one_line(capsys, args, words):
    code, _, err = run_cli(capsys, args)
    assert code == 2
    assert len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err


def test_thermal_config_table(capsys, tmp_path):
    """A [bearing] table with lubricant, thermal model and supply temperature in C; a table
    with both viscosity and lubricant names the file and key."""
    cfg = tmp_path / "thd.toml"
    cfg.write_text('[bearing]\ndiameter = 0.1\nlength = 0.05\nradial_clearance = 90e-6\n'
                   'layout = "two-axial-groove"\nlubricant = "ISO-VG-32"\nthermal = "thd"\n'
                   'supply_temperature_C = 45.0\n[operating]\nload = 1373\n'
                   'speeds_rpm = [3000]\n')
    code, out, err = run_cli(capsys, ["bearing", "--config", str(cfg), "--json"])
    assert code == 0, err
    row = json.loads(out)
    assert row["thermal_iterations"] >= 2 and row["max_temperature_C"] > 45.0
    # supply viscosity of ISO VG 32 at 45 C: the Sommerfeld number uses it
    from uqrotor.physics.bearing import get_lubricant
    mu45 = get_lubricant("ISO-VG-32").viscosity(318.15)
    s = mu45 * 50.0 * 0.05 * 0.1 * (0.05 / 90e-6) ** 2 / 1373.0
    assert row["sommerfeld_number"] == pytest.approx(s, rel=1e-12)
    bad = tmp_path / "both.toml"
    bad.write_text(cfg.read_text().replace('lubricant = "ISO-VG-32"',
                                           'lubricant = "ISO-VG-32"\nviscosity = 0.02'))
    code, _, err = run_cli(capsys, ["bearing", "--config", str(bad)])
    assert code == 2 and str(bad) in err and "bearing.viscosity" in err and "not both" in err


def test_cavitation_option_reaches_the_bearing(capsys):
    """--cavitation jfo gives the API's JFO equilibrium; an unfed full bush is refused (exit 2,
    one line naming the option), and an unknown model name is refused by argparse."""
    args = BASE + ["--speed-rpm", "3000", "--layout", "two-axial-groove", "--json"]
    code, out, err = run_cli(capsys, args + ["--cavitation", "jfo"])
    assert code == 0, err
    row = json.loads(out)
    geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6,
                           layout="two-axial-groove")
    op = JournalBearing(geom, 0.02, cavitation="jfo").equilibrium(1373.0, 3000 * math.pi / 30)
    assert row["eccentricity_ratio"] == pytest.approx(op.eccentricity_ratio, rel=1e-6)
    code, out, err = run_cli(capsys, BASE + ["--speed-rpm", "3000", "--cavitation", "jfo"])
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "--cavitation" in err and "supply" in err
    with pytest.raises(SystemExit) as exc:
        main(BASE + ["--speed-rpm", "3000", "--cavitation", "elrod"])
    assert exc.value.code == 2
    assert "elrod" in capsys.readouterr().err


def test_table_model_takes_the_cavitation_option(capsys, jfo_film_table):
    """--model table --cavitation jfo builds (here: takes from the session memo) the JFO table
    and answers with it: the JSON row is the JFO table bearing's equilibrium to round-off
    (the option reaches the table model), within 0.1 % of the direct JFO film."""
    args = BASE + ["--speed-rpm", "4000", "--layout", "two-axial-groove",
                   "--groove-width-deg", "20", "--grid", "36x9", "--model", "table", "--json"]
    code, out, err = run_cli(capsys, args + ["--cavitation", "jfo"])
    assert code == 0, err
    row = json.loads(out)
    geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6,
                           layout="two-axial-groove", groove_width_deg=20.0)
    w = 4000 * math.pi / 30
    tab = JournalBearing(geom, 0.02, model="table", cavitation="jfo", grid="36x9",
                         film_table=jfo_film_table).equilibrium(1373.0, w)
    fin = JournalBearing(geom, 0.02, cavitation="jfo", grid="36x9").equilibrium(1373.0, w)
    assert row["eccentricity_ratio"] == pytest.approx(tab.eccentricity_ratio, rel=1e-9)
    assert row["eccentricity_ratio"] == pytest.approx(fin.eccentricity_ratio, rel=1e-3)


def test_paper001_bundled_config_is_starved_under_jfo(capsys):
    """data/bearings/smolik_poorly_lubricated.toml (paper 001: one 5 mm bore in the load
    zone) runs with its JFO film; the mass-conserving film is starved upstream of the load
    zone, so the journal sits much lower (eps well above the Reynolds film's) and the
    attitude angle is smaller - the direction of paper 001's 'poorly lubricated' argument."""
    cfg = str(EXAMPLE.with_name("smolik_poorly_lubricated.toml"))
    rows = {}
    for cav in ("jfo", "reynolds"):
        code, out, err = run_cli(capsys, ["bearing", "--config", cfg, "--speed-rpm", "6000",
                                          "--cavitation", cav, "--json"])
        assert code == 0, err
        rows[cav] = json.loads(out)
    assert rows["jfo"]["converged"] and rows["reynolds"]["converged"]
    assert rows["jfo"]["eccentricity_ratio"] > 1.5 * rows["reynolds"]["eccentricity_ratio"]
    assert rows["jfo"]["attitude_angle_deg"] < rows["reynolds"]["attitude_angle_deg"] - 20.0
    assert 0.0 < rows["jfo"]["min_film_fraction"] < 1.0


def test_film_memory_config_key(tmp_path):
    """[bearing] film_memory = true builds the transient-film JFO bearing (the time stepper's
    film-state path); a non-boolean value is a config error naming the key."""
    from uqrotor.errors import ConfigError
    from uqrotor.physics.bearing.config import bearing_from_config, read_toml

    table = read_toml(EXAMPLE.with_name("smolik_poorly_lubricated.toml"))["bearing"]
    b = bearing_from_config({**table, "grid": "60x11", "film_memory": True})
    assert b.film_memory is True and b.problem.cavitation == "jfo"
    assert bearing_from_config({**table, "grid": "60x11"}).film_memory is False
    with pytest.raises(ConfigError, match=r"\[bearing.film_memory\].*True or False"):
        bearing_from_config({**table, "film_memory": "yes"}, file="b.toml")
