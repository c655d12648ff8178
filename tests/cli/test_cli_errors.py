"""Issue 12, the CLI: no option silently ignored, non-convergence exits non-zero, output paths
and config files checked (and named) before any work. In-process ``main`` (exit status and
stderr); the short-bearing film keeps each case in milliseconds."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from uqrotor.cli.main import main

SHORT = ["bearing", "--diameter", "0.1", "--length", "0.05", "--clearance", "90e-6",
         "--load", "1373", "--model", "short"]
RIG = Path(__file__).resolve().parents[2] / "data" / "rigs" / "decastro2008_laval.toml"


def run(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_repeated_speed_option_keeps_every_value(capsys):
    code, out, err = run(capsys, SHORT + ["--viscosity", "0.02", "--speed-rpm", "1000",
                                          "--speed-rpm", "4000", "7000", "--json"])
    assert code == 0, err
    speeds = [json.loads(line)["speed_rpm"] for line in out.splitlines()]
    assert speeds == pytest.approx([1000, 4000, 7000], rel=1e-12)


@pytest.mark.parametrize("argv, match", [
    (SHORT + ["--viscosity", "0.02", "--viscosity", "0.04", "--speed-rpm", "1000"],
     "argument --viscosity: given twice with different values (--viscosity 0.02 and "
     "--viscosity 0.04): give it once"),
    (SHORT + ["--viscosity", "0.02", "--speed-rpm", "1000", "--model", "finite"],
     "argument --model: given twice with different values (--model short and --model "
     "finite)"),
    (["rotor", str(RIG), "--analysis", "static", "--analysis", "modal"],
     "argument --analysis: given twice with different values"),
])
def test_a_repeated_single_value_option_is_refused_not_dropped(capsys, argv, match):
    with pytest.raises(SystemExit) as info:  # argparse's exit, before any work
        main(argv)
    out, err = capsys.readouterr()
    assert info.value.code == 2 and out == ""
    assert match in err


def test_a_repeated_option_with_the_same_value_drops_nothing(capsys):
    code, out, err = run(capsys, SHORT + ["--viscosity", "0.02", "--viscosity", "0.02",
                                          "--speed-rpm", "1000", "--model", "short", "--json"])
    assert code == 0, err
    assert json.loads(out)["sommerfeld_number"] == pytest.approx(0.3747, rel=1e-3)


def test_non_convergence_exits_non_zero_with_the_residual(capsys):
    code, out, err = run(capsys, SHORT + ["--viscosity", "0.02", "--speed-rpm", "1e300"])
    assert code == 1
    assert "NOT CONVERGED" in out  # the table still shows the row
    assert "failed: equilibrium did not converge at 1 of 1 speeds, first at 1e+300 rpm" in err
    assert "residual" in err and "Traceback" not in err


def test_tiny_viscosity_is_a_clear_failure_not_an_internal_error(capsys):
    code, _, err = run(capsys, SHORT + ["--viscosity", "1e-300", "--speed-rpm", "3000"])
    assert code == 1
    assert "internal error" not in err
    assert "broke down numerically" in err and "Sommerfeld number S = 5.62e-299" in err
    assert "--viscosity" in err


@pytest.mark.parametrize("figure, match", [
    ("missing_dir/f.png", "--figure must be in an existing folder, got 'missing_dir/f.png'"),
    ("f.xyz", r"--figure must end in .png, .pdf"),
])
def test_figure_path_checked_before_computing(capsys, tmp_path, monkeypatch, figure, match):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, SHORT + ["--viscosity", "0.02", "--speed-rpm", "1000",
                                          "--figure", figure])
    assert code == 2 and out == ""  # nothing computed
    assert match in err


def test_figure_suffixes_are_formats_matplotlib_writes():
    from matplotlib.backend_bases import FigureCanvasBase

    from uqrotor.cli.options import FIGURE_SUFFIXES

    supported = FigureCanvasBase.get_supported_filetypes()
    assert all(s[1:] in supported for s in FIGURE_SUFFIXES)


@pytest.mark.parametrize("operating, match", [
    ("speeds_rpm = []", r"\[operating.speeds_rpm\] must hold at least one speed"),
    ("speeds_rpm = {start = 500, stop = 7000, num = 0}",
     r"\[operating.speeds_rpm.num\] must be an integer >= 1 \(number of speeds\), got 0"),
    ("speeds_rpm = {start = 500, stop = 7000, nun = 3}",
     r"\[operating.speeds_rpm.nun\] is not a speed-range key; did you mean 'num'"),
    ("speed_rpm = [1000.0]", r"\[operating.speed_rpm\] is not a \[operating\] key; did you "
                             r"mean 'speeds_rpm'"),
])
def test_bearing_config_operating_table(capsys, tmp_path, operating, match):
    p = tmp_path / "b.toml"
    p.write_text("[bearing]\ndiameter = 0.1\nlength = 0.05\nradial_clearance = 9e-5\n"
                 f"viscosity = 0.02\nmodel = \"short\"\n[operating]\nload = 1000.0\n{operating}\n")
    code, out, err = run(capsys, ["bearing", "--config", str(p)])
    assert code == 2 and out == ""
    assert f"{p}: " in err
    assert re.search(match, err), err


def test_misspelled_bearing_key_is_named_before_missing_options(capsys, tmp_path):
    p = tmp_path / "b.toml"
    p.write_text("[bearing]\ndiameter = 0.1\nlength = 0.05\nradial_clearence = 9e-5\n"
                 "viscosity = 0.02\n[operating]\nload = 1000.0\nspeeds_rpm = [1000.0]\n")
    code, _, err = run(capsys, ["bearing", "--config", str(p)])
    assert code == 2
    assert "[bearing.radial_clearence] is not a bearing key; did you mean " \
           "'radial_clearance'?" in err
    assert "--clearance" not in err


def test_binary_config_names_the_file(capsys, tmp_path):
    p = tmp_path / "b.toml"
    p.write_bytes(b"\xff\xfe\x00binary")
    code, _, err = run(capsys, ["bearing", "--config", str(p)])
    assert code == 2 and "internal error" not in err
    assert f"{p}: config file must be a UTF-8 text file, got byte 0xff at offset 0" in err


def test_rotor_out_path_checked_before_computing(capsys, tmp_path):
    out = tmp_path / "missing_dir" / "x.nc"
    code, stdout, err = run(capsys, ["rotor", str(RIG), "--analysis", "static", "--out",
                                     str(out)])
    assert code == 2 and stdout == ""
    assert f"--out must be in an existing folder, got '{out}'" in err
    assert ".tmp" not in err
    code, _, err = run(capsys, ["rotor", str(RIG), "--analysis", "static", "--out",
                                str(tmp_path / "x.txt")])
    assert code == 2 and "--out must end in .nc" in err


# --------------------------------------------------------------------------------------------
# options the chosen analysis or film model does not use are refused, not silently ignored
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("extra, match", [
    (["--analysis", "stability", "--k1"], "--k1 must not be given for --analysis stability "
                                          "(it is used by --analysis transient and runup only)"),
    (["--analysis", "static", "--n-speeds", "7"],
     "--n-speeds must not be given for --analysis static (it is used by --analysis stability "
     "and unbalance only), got 7"),
    (["--analysis", "unbalance", "--n-modes", "4"], "--n-modes must not be given for "
                                                    "--analysis unbalance"),
    (["--analysis", "modal", "--duration", "2"], "--duration must not be given for --analysis "
                                                 "modal"),
    (["--analysis", "transient", "--speed-start-rpm", "3000"],
     "--speed-start-rpm must not be given for --analysis transient (it is used by --analysis "
     "runup only)"),
    (["--analysis", "runup", "--k1-percent", "10"],
     "--k1-percent must not be given without --k1 (it sets the k-1 random load), got 10.0"),
])
def test_rotor_options_the_analysis_does_not_use_are_refused(capsys, extra, match):
    code, out, err = run(capsys, ["rotor", str(RIG), *extra])
    assert code == 2 and out == ""  # before any work
    assert match in err and len(err.strip().splitlines()) == 1


def test_rotor_options_the_analysis_uses_are_accepted(capsys):
    code, out, err = run(capsys, ["rotor", str(RIG), "--analysis", "stability", "--n-modes",
                                  "4", "--n-speeds", "8", "--json", "--no-progress"])
    assert code == 0, err
    assert json.loads(out)["status"] == 0


@pytest.mark.parametrize("extra, match", [
    (["--cavitation", "none"], "--cavitation (cavitation) must be 'reynolds' for model 'short'"),
    (["--layout", "two-axial-groove", "--cavitation", "jfo"],
     "--cavitation (cavitation) must be 'reynolds' for model 'short'"),
    (["--supply-pressure", "1e5"], "and cavitation_pressure must be 0 for model 'short'"),
    (["--viscosity-beta", "0.03"], "--viscosity-beta (viscosity_beta) must be given only with "
                                   "thermal 'effective' or 'thd'"),
    (["--supply-temperature", "50"], "--supply-temperature must be given only with an oil law"),
])
def test_bearing_options_the_film_model_does_not_use_are_refused(capsys, extra, match):
    code, out, err = run(capsys, SHORT + ["--viscosity", "0.02", "--speed-rpm", "3000", *extra])
    assert code == 2 and out == ""
    assert match in err and "internal error" not in err


def test_an_oil_law_makes_the_supply_temperature_count(capsys):
    """With a catalogue oil the supply temperature sets the viscosity (hotter: thinner oil,
    larger eccentricity); with --viscosity and --viscosity-beta (an exponential law through
    the given viscosity at the supply) it sets the temperatures the thermal film reports."""
    base = SHORT[:SHORT.index("--model")]
    rows = []
    for t in ("40", "60"):
        code, out, err = run(capsys, base + ["--lubricant", "ISO-VG-32", "--speed-rpm", "3000",
                                             "--supply-temperature", t, "--json"])
        assert code == 0, err
        rows.append(json.loads(out))
    assert rows[1]["eccentricity_ratio"] > rows[0]["eccentricity_ratio"] + 0.05
    rows = []
    for t in ("40", "60"):
        code, out, err = run(capsys, SHORT + ["--viscosity", "0.02", "--speed-rpm", "3000",
                                              "--viscosity-beta", "0.03", "--thermal",
                                              "effective", "--supply-temperature", t, "--json"])
        assert code == 0, err
        rows.append(json.loads(out))
    assert rows[1]["max_temperature_C"] - rows[0]["max_temperature_C"] == pytest.approx(
        20.0, rel=1e-9)
