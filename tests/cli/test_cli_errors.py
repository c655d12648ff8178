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
