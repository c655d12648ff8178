"""``uqrotor diagnose RIG.toml RUN1.nc [RUN2.nc ...]``: outputs, JSON, and the errors that
must come before any work.

The runs are made by the project's own forward model (an inverse crime: these tests check
the plumbing, not the statistics; diagdata's virtual rig does that).
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest

from uqrotor.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
RIG = ROOT / "data" / "rigs" / "decastro2008_laval.toml"
RPM = np.linspace(300.0, 3600.0, 14)
TRIAL = [{"mass_radius": 1e-5, "angle_deg": 90.0, "position": 0.29}]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The Laval rig and two runs (reference, trial weight) with the film viscosity x 0.8,
    a 2 % / 3 deg residual-unbalance error, per-probe slow roll and noise."""
    from uqrotor.diagnosis.evidence import RigEvidenceModel
    from uqrotor.diagnosis.measurement import run_dataset, write_run

    tmp = tmp_path_factory.mktemp("diag")
    rig = tmp / "laval.toml"
    shutil.copy(RIG, rig)
    doc = tomllib.loads(rig.read_text())
    probes = [{"name": p["name"], "position": p["position"], "angle_deg": p["angle_deg"],
               "housing": ""} for p in doc["probes"]]
    w = RPM * math.pi / 30
    zero = np.zeros((w.size, 4), complex)
    shells = [run_dataset(w, probes, zero, noise_1x=0.3e-6, run="ref"),
              run_dataset(w, probes, zero, noise_1x=0.3e-6, run="trial",
                          added_unbalances=TRIAL)]
    model = RigEvidenceModel(doc, str(rig), shells)
    pred = model.predict({"viscosity_factor": 0.8})
    assert pred.status == 0, pred.message
    rng = np.random.default_rng(7)
    u = 2e-5 * 1.02 * np.exp(1j * math.radians(3.0))
    slow = np.array([2e-6 + 1e-6j, -1e-6j, 1.5e-6, 0.5e-6 + 2e-6j])
    paths = []
    for r, name in enumerate(("ref", "trial")):
        tot = np.zeros(len(model.planes), complex)
        tot[0] = u + (1e-5j if r == 1 else 0)
        x = pred.fixed_response[r] + pred.unbalance_response[r] @ tot + slow
        x = x + 0.3e-6 * (rng.standard_normal(x.shape) + 1j * rng.standard_normal(x.shape))
        dc = pred.dc[r] + np.array([1e-4, 2e-4, 0.0, -1e-4]) + 0.3e-6 * rng.standard_normal(
            x.shape)
        ds = run_dataset(w, probes, x, noise_1x=0.3e-6, dc_gap=dc, noise_dc_gap=0.3e-6,
                         run=name, added_unbalances=TRIAL if r else [])
        paths.append(write_run(ds, tmp / f"{name}.nc")[0])
    return rig, paths


def _run(argv, capsys):
    code = main(["diagnose", *map(str, argv)])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_run_level_outputs_and_json(files, tmp_path, capsys):
    from uqrotor.physics.rotor.rig import load_rig
    from uqrotor.storage import open_results

    rig, runs = files
    out = tmp_path / "diag"
    code, stdout, err = _run([rig, *runs, "--causes", "viscosity", "probe_angle[disk_x]", "--json",
                              "--out", out], capsys)
    assert code == 0, err
    j = json.loads(stdout)
    assert list(j) == ["verdict", "cause", "parameters", "nuisances", "gain", "candidates",
                       "extended_rig"]
    assert j["verdict"] == "cause" and j["cause"] == "viscosity"
    p = j["parameters"][0]
    assert p["name"] == "viscosity_factor" and p["units"] == "1"
    assert p["interval"][0] <= 0.8 <= p["interval"][1]
    assert j["gain"]["fitted_run"] == "ref" and j["gain"]["tested_run"] == "trial"
    assert j["gain"]["fraction"] > 0.5
    names = {c["name"]: c for c in j["candidates"]}
    assert {"nominal", "viscosity", "probe_angle[disk_x]"} <= set(names)
    # the extended rig is an ordinary rig the project runs
    ext = Path(j["extended_rig"])
    assert ext == out / "extended_rig.toml" and ext.is_file()
    bearings = load_rig(ext).bearing_sections
    assert bearings[0]["viscosity"] == pytest.approx(0.04 * p["value"], rel=1e-6)
    ds = open_results(out / "diagnosis.nc")
    assert ds.attrs["uqrotor_schema"] == "diagnosis/2" and ds.attrs["verdict"] == "cause"
    assert "viscosity" in list(ds["candidate"].values)
    assert ds["measured_real"].dims == ("run", "speed_index", "probe")
    assert json.loads(ds.attrs["result_json"])["cause"] == "viscosity"
    assert ds.attrs["config_text"] == rig.read_text()
    assert (out / "diagnosis.png").stat().st_size > 20_000
    assert "verdict: cause" in (out / "diagnosis.txt").read_text()


@pytest.mark.parametrize("extra, message", [
    (["--figure", "fig.jpg"], "--figure must end in .png, .pdf, .svg"),
    (["--out", "{file}"], "--out must be a folder, got the existing file"),
    (["--out", "{missing}/sub"], "--out must be in an existing folder"),
    (["--effects", "viscosity"], "--effects is for a measurement/1 CSV"),
    (["--causes", "gremlins"], "cause must be one of"),
    (["--fit-run", "nope"], "fit_run must be one of the runs ['ref', 'trial']"),
    (["--holdout", "0.95"], "--holdout"),
])
def test_errors_before_any_work(files, tmp_path, capsys, extra, message):
    rig, runs = files
    f = tmp_path / "a_file"
    f.write_text("x")
    extra = [e.format(file=f, missing=tmp_path / "missing") for e in extra]
    code, _, err = _run([rig, *runs, *extra], capsys)
    assert code == 2 and message in err, err
    assert not (tmp_path / "missing").exists()


def test_missing_or_bad_files_are_named(files, tmp_path, capsys):
    rig, runs = files
    code, _, err = _run([rig, tmp_path / "none.nc"], capsys)
    assert code == 2 and "none.nc" in err
    code, _, err = _run([rig], capsys)
    assert code == 2 and "at least one run file" in err
    bad = tmp_path / "bad.toml"
    bad.write_text("[rig\nname = 1\n")
    code, _, err = _run([bad, *runs], capsys)
    assert code == 2 and "bad.toml" in err and "TOML" in err
    code, _, err = _run([tmp_path / "nothing.toml", *runs], capsys)
    assert code == 2 and "nothing.toml" in err


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="needs a user without write access (root writes anywhere)")
def test_unwritable_out_folder(files, tmp_path, capsys):
    rig, runs = files
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        code, _, err = _run([rig, *runs, "--out", ro / "d"], capsys)
    finally:
        ro.chmod(0o700)
    assert code == 2 and "not writable" in err


def test_help_describes_both_paths(capsys):
    with pytest.raises(SystemExit):
        main(["diagnose", "--help"])
    text = capsys.readouterr().out
    assert "RIG.toml RUN1.nc" in text and "DATA.csv" in text and "--fit-run" in text
