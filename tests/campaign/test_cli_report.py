"""``uqrotor campaign run/report`` through the real command line, and the report's content."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from uqrotor.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "data" / "campaigns" / "short_bearing_mc.toml"


def test_run_and_report_the_shipped_example(tmp_path, capsys):
    out = tmp_path / "sb.nc"
    rc = main(["campaign", "run", str(EXAMPLE), "--out", str(out), "--no-progress",
               "--report", str(tmp_path / "sb.md")])
    text = capsys.readouterr().out
    assert rc == 0, text
    assert re.search(r"\d+ samples, \d+ ok", text) and out.exists()
    assert main(["campaign", "report", str(out), "--out", str(tmp_path / "r.html")]) == 0
    md = (tmp_path / "sb.md").read_text()
    for needle in ("## Uncertain inputs", "## Run status", "## Quantities of interest",
                   "eccentricity_ratio", "first S_i", "```toml"):
        assert needle in md, needle
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert len(images) >= 6 and all((tmp_path / p).stat().st_size > 5000 for p in images)
    assert "<table>" in (tmp_path / "r.html").read_text()


@pytest.mark.parametrize("args, code, message", [
    (["campaign", "run", "missing.toml"], 2, "config file could not be read"),
    (["campaign", "run", str(EXAMPLE), "--workers", "0"], 2, "must be an integer >= 1"),
    (["campaign", "report", "missing.nc"], 2, "must be an existing .nc file"),
])
def test_errors_exit_2_with_one_line(args, code, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    try:
        rc = main(args)
    except SystemExit as exc:  # argparse rejects bad option values itself
        rc = exc.code
    assert rc == code
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def _short(tmp_path, name, low, high):
    text = f"""
[campaign]
seed = 1
output = "{name}.nc"
[model]
name = "short_bearing"
[parameters.viscosity]
distribution = "uniform"
low = {low}
high = {high}
[design]
method = "lhs"
samples = 40
[statistics]
deterministic = false
"""
    p = tmp_path / f"{name}.toml"
    p.write_text(text)
    assert main(["campaign", "run", str(p), "--no-progress"]) == 0
    return tmp_path / f"{name}.nc"


def test_compare_two_campaigns(tmp_path, capsys):
    thin = _short(tmp_path, "thin", 0.02, 0.03)
    thick = _short(tmp_path, "thick", 0.04, 0.05)
    capsys.readouterr()
    rc = main(["campaign", "compare", str(thin), str(thick), "--qoi", "eccentricity_ratio",
               "--labels", "thin", "thick", "--out", str(tmp_path / "cmp.md")])
    out = capsys.readouterr().out
    assert rc == 0
    # the viscosity ranges do not overlap and eccentricity falls monotonically with
    # viscosity (Sommerfeld number up): every thick-oil run is below every thin-oil run
    assert "Cliff's delta -1.000" in out and "(large)" in out
    md = (tmp_path / "cmp.md").read_text()
    assert "## eccentricity_ratio" in md
    assert (tmp_path / "cmp_figures" / "eccentricity_ratio_comparison.png").stat().st_size > 5000
    assert main(["campaign", "compare", str(thin), str(thick), "--qoi", "nope"]) == 2
    assert "--qoi must name scalar QoIs of both files" in capsys.readouterr().err


def test_report_refuses_an_unfinished_chunk_folder(tmp_path, capsys):
    (tmp_path / "x.nc.chunks").mkdir()
    assert main(["campaign", "report", str(tmp_path / "x.nc.chunks")]) == 2
    assert "unfinished run" in capsys.readouterr().err
