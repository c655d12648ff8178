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
    (["campaign", "run", "missing.toml"], 2, "cannot read the campaign config"),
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


_SLOW_CHILD = """
import sys, time
from uqrotor.campaign import IshigamiModel, MODELS, register_model
from uqrotor.cli.main import main

class Slow(IshigamiModel):
    def evaluate(self, overrides, rng):
        time.sleep(0.03)
        return super().evaluate(overrides, rng)

register_model("slow_ishigami", Slow, defaults=MODELS["ishigami"].defaults)
sys.exit(main(["campaign", "run", sys.argv[1], "--no-progress"] + sys.argv[2:]))
"""

_SLOW_CONFIG = """
[campaign]
seed = 9
output = "slow.nc"
chunk_size = 8
[model]
name = "slow_ishigami"
[parameters.x1]
distribution = "uniform"
low = -3.0
high = 3.0
[parameters.x2]
distribution = "uniform"
low = -3.0
high = 3.0
[design]
method = "sobol"
samples = 64
[statistics]
deterministic = false
"""


@pytest.mark.slow
def test_cli_resume_after_sigkill_equals_an_uninterrupted_run(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    import numpy as np

    from uqrotor.storage.netcdf import ChunkStore, open_results

    cfg = tmp_path / "slow.toml"
    cfg.write_text(_SLOW_CONFIG)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    store = ChunkStore(tmp_path / "slow.nc.chunks")
    proc = subprocess.Popen([sys.executable, "-c", _SLOW_CHILD, str(cfg)], cwd=tmp_path,
                            env=env)
    try:
        deadline = time.monotonic() + 60
        while len(store.completed_chunks()) < 3 and time.monotonic() < deadline:
            time.sleep(0.02)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
    done = len(store.completed_chunks())
    assert 3 <= done < 8 and not (tmp_path / "slow.nc").exists()
    rc = subprocess.run([sys.executable, "-c", _SLOW_CHILD, str(cfg), "--resume"],
                        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert rc.returncode == 0, rc.stderr
    resumed = open_results(tmp_path / "slow.nc")
    rc = subprocess.run([sys.executable, "-c", _SLOW_CHILD, str(cfg), "--out",
                         str(tmp_path / "fresh.nc")], cwd=tmp_path, env=env,
                        capture_output=True, text=True, timeout=120)
    assert rc.returncode == 0, rc.stderr
    fresh = open_results(tmp_path / "fresh.nc")
    for name in fresh.data_vars:
        np.testing.assert_array_equal(resumed[name].values, fresh[name].values, err_msg=name)
    assert not store.directory.exists()  # checkpoint removed after the final write
