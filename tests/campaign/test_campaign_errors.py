"""Issue 12, campaigns: every [model.config] mistake before any sample (at every level of its
tables, values checked, paths against the rig the config selects), one vocabulary, a campaign
in which every sample fails exits non-zero, resume checks every chunk and the content of the
files the config reads, a trusted scheduler only. Closed-form models keep it fast."""

from __future__ import annotations

import math
import os
import re
import shutil
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from uqrotor.campaign import MODELS, load_campaign, register_model, run_campaign
from uqrotor.campaign.run import model_description
from uqrotor.cli.main import main
from uqrotor.errors import ConfigError, DataFileError, InvalidInputError
from uqrotor.uq.runner import check_scheduler, parse_scheduler

ROOT = Path(__file__).resolve().parents[2]

SHORT = """
[campaign]
seed = 5
output = "sb.nc"
chunk_size = 16
[model]
name = "short_bearing"
[model.config]
speed_rpm = 3000.0
[parameters.viscosity]
path = "viscosity"
distribution = "uniform"
low = 0.02
high = 0.04
units = "Pa s"
[design]
method = "sobol"
samples = 48
[statistics]
deterministic = false
"""

ROTOR = """
[campaign]
output = "r.nc"
[model]
name = "rotor"
[model.config]
{config}
[parameters.clearance]
path = "{path}"
distribution = "uniform"
low = 80e-6
high = 100e-6
[design]
method = "mc"
samples = 4
"""


def _write(tmp_path: Path, text: str, name: str = "c.toml") -> Path:
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def _raises(path: Path, key: str, match: str):
    with pytest.raises(ConfigError, match=match) as info:
        load_campaign(path)
    assert info.value.key == key and info.value.file == str(path)
    return info.value


# --------------------------------------------------------------------------------------------
# [model.config] before any sample
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("config, key, match", [
    ("[model.config.runup]\nenabeld = false", "model.config.runup.enabeld",
     r"is not a key of model 'rotor'; did you mean 'enabled'\? allowed: duration \(run-up "
     r"duration \[s\]\), enabled"),
    ('eccentricity_speed_rpm = "fast"', "model.config.eccentricity_speed_rpm",
     r"must be a finite number \(speed of the eccentricity QoIs \[rev/min\]\), got 'fast'"),
    ('bearing_model = "long"', "model.config.bearing_model",
     r"must be one of 'short', 'finite', 'table', ''"),
    ("n_modes = 0", "model.config.n_modes", r"must be an integer >= 1"),
    ("[model.config.speed]\nn_pionts = 14", "model.config.speed.n_pionts",
     r"did you mean 'n_points'"),
])
def test_rotor_model_config_is_checked_at_every_level(tmp_path, config, key, match):
    _raises(_write(tmp_path, ROTOR.format(config=config, path="bearings.*.radial_clearance")),
            key, match)


def test_a_partial_option_table_is_merged_into_its_defaults(tmp_path):
    camp = load_campaign(_write(tmp_path, ROTOR.format(
        config="[model.config.runup]\nenabled = true\n[model.config.speed]\nn_points = 9",
        path="bearings.*.radial_clearance")))
    runup, speed = camp.model_config["runup"], camp.model_config["speed"]
    assert runup["enabled"] is True and runup["speed_stop_rpm"] == 7000.0
    assert speed["n_points"] == 9 and speed["range_rpm"] == [500.0, 7000.0]  # the rig's
    assert "onset_speed" in camp.build_model().outputs


def test_parameter_paths_are_checked_against_the_selected_rig(tmp_path):
    rig = ROOT / "data" / "rigs" / "decastro2008_laval.toml"
    err = _raises(_write(tmp_path, ROTOR.format(config=f'rig = "{rig}"',
                                                path="point_masses.0.mass")),
                  "parameters.clearance.path",
                  r"path must reach numbers of the 'rotor' model config of rig '.*decastro"
                  r"2008_laval.toml', got 'point_masses.0.mass'")
    assert "(no 'point_masses' in this config; it has rig, " in str(err)  # decastro: none
    # its own tables and the config's table edits apply to the selected rig
    camp = load_campaign(_write(tmp_path, ROTOR.format(
        config=f'rig = "{rig}"\n[model.config.speed]\nn_points = 5',
        path="bearings.*.radial_clearance")))
    assert camp.model_config["bearings"][0]["length"] == 0.010
    rig_obj, _ = camp.build_model().inner.build({})
    assert rig_obj.n_speeds == 5 and rig_obj.name == "decastro2008_laval"


@pytest.mark.parametrize("config, key, match", [
    ('load = "heavy"', "model.config.load",
     r"must be a finite number \(static load on the journal, downward \[N\]\), got 'heavy'"),
    ("load = -2000.0", "model.config.load", r"must be a number > 0 .*got -2000.0"),
    ("speed_rpm = 0.0", "model.config.speed_rpm", r"must be a number > 0 \(running speed "
                                                  r"\[rev/min\]\), got 0.0"),
    ("radius = 0.05", "model.config.radius",
     r"is not a key of model 'short_bearing': the campaign models use the rig schema's "
     r"vocabulary; give diameter = 2 x radius \[m\]"),
    ("speed = 314.0", "model.config.speed", r"give speed_rpm \[rev/min\] = speed \[rad/s\]"),
])
def test_short_bearing_values_are_checked_before_any_sample(tmp_path, config, key, match):
    _raises(_write(tmp_path, SHORT.replace("speed_rpm = 3000.0", config)), key, match)


def test_former_short_bearing_path_names_the_replacement(tmp_path):
    text = SHORT.replace('path = "viscosity"', 'path = "clearance"')
    _raises(_write(tmp_path, text), "parameters.viscosity.path",
            r"got 'clearance' \('clearance' is the former spelling: give radial_clearance "
            r"\[m\]\); allowed: diameter, length, radial_clearance, viscosity, load, speed_rpm")


def test_sample_counts_that_cannot_fit_are_refused_before_allocating(tmp_path):
    text = SHORT.replace("samples = 48", "samples = 1000000000000")
    t0 = time.perf_counter()
    _raises(_write(tmp_path, text), "design.samples",
            r"samples must be small enough for the design to fit in memory \(at most about "
            r"[\d,]+ for this sobol design in 1 parameters\), got 1,000,000,000,000: 1e\+12 "
            r"runs need about .* TiB")
    assert time.perf_counter() - t0 < 5


def test_every_sample_failing_exits_non_zero(tmp_path, capsys):
    class Broken:
        def __init__(self, config):
            pass

        def evaluate(self, params, rng):
            raise ZeroDivisionError("float division by zero")

    register_model("always_fails", Broken, defaults={"x": 1.0}, replace=True)
    try:
        p = _write(tmp_path, SHORT.replace('name = "short_bearing"', 'name = "always_fails"')
                   .replace("speed_rpm = 3000.0", "").replace('path = "viscosity"',
                                                               'path = "x"'))
        rc = main(["campaign", "run", str(p), "--no-progress"])
    finally:
        MODELS.pop("always_fails", None)
    out, err = capsys.readouterr()
    assert rc == 1 and "48 samples, 0 ok, 48 failed" in out
    assert "failed: every sample failed (48 of 48" in err and "ZeroDivisionError" in err
    assert (tmp_path / "sb.nc").exists()  # written for inspection


# --------------------------------------------------------------------------------------------
# parameters: lognormal by median and cov, an inert input
# --------------------------------------------------------------------------------------------
def test_lognormal_by_median_and_cov_and_an_inert_input(tmp_path):
    text = SHORT.replace('distribution = "uniform"\nlow = 0.02\nhigh = 0.04',
                         'distribution = "lognormal"\nmedian = 0.03\ncov = 0.2')
    text += textwrap.dedent("""
        [parameters.dummy]
        distribution = "uniform"
        low = 0.0
        high = 1.0
        inert = true
        [pce]
        method = "lars"
        max_order = 4
        qois = ["eccentricity_ratio"]
        """)
    camp = load_campaign(_write(tmp_path, text))
    visc = camp.space["viscosity"].value
    assert visc["mu_log"] == pytest.approx(math.log(0.03), rel=1e-15)
    assert visc["sigma_log"] == pytest.approx(math.sqrt(math.log(1.04)), rel=1e-15)
    assert camp.space["dummy"].inert and camp.space["dummy"].path == ""
    ds = run_campaign(camp, progress=False)
    sel = {"qoi": "eccentricity_ratio", "parameter": "dummy"}
    # the model never sees the dummy: its indices are exactly 0 up to the sparse fit (a
    # spurious dummy term of a LARS fit is ~1e-6 of the variance here)
    assert float(ds["sensitivity_total"].sel(sel)) < 1e-3
    assert float(ds["sensitivity_total"].sel(qoi="eccentricity_ratio",
                                             parameter="viscosity")) > 0.99
    # sample mean of ln(mu) and of mu: median 0.03, mean median exp(sigma^2 / 2)
    mu = ds["input_viscosity"].values
    assert np.exp(np.mean(np.log(mu))) == pytest.approx(0.03, rel=0.02)
    with pytest.raises(ConfigError, match=r"give sigma_log or cov, not both"):
        load_campaign(_write(tmp_path, text.replace("cov = 0.2", "cov = 0.2\nsigma_log = 0.2")))
    with pytest.raises(ConfigError, match=r"an inert parameter reaches no model value"):
        load_campaign(_write(tmp_path, text.replace("inert = true", 'inert = true\npath = "x"')))


@pytest.mark.parametrize("spelled, key, suggestion", [
    ("medain = 0.03\ncov = 0.2", "medain", "median"),
    ("median = 0.03\ncv = 0.2", "cv", "cov"),
    ("mu_log = -3.5\nsigma_lg = 0.2", "sigma_lg", "sigma_log"),
])
def test_a_misspelled_lognormal_key_is_named_not_reported_missing(tmp_path, spelled, key,
                                                                   suggestion):
    text = SHORT.replace('distribution = "uniform"\nlow = 0.02\nhigh = 0.04',
                         f'distribution = "lognormal"\n{spelled}')
    err = _raises(_write(tmp_path, text), f"parameters.viscosity.{key}",
                  rf"unknown key '{key}' for a lognormal distribution; did you mean "
                  rf"'{suggestion}'\?")
    assert "neither is given" not in str(err)


# --------------------------------------------------------------------------------------------
# resume: every chunk and every file the config reads, orphans of a killed final write
# --------------------------------------------------------------------------------------------
def test_resume_checks_every_chunk_before_computing(tmp_path):
    path = _write(tmp_path, SHORT)
    run_campaign(path, progress=False, keep_chunks=True)
    chunks = tmp_path / "sb.nc.chunks"
    (chunks / "chunk_00000016.nc").unlink()
    (chunks / "chunk_00000032.nc").write_bytes(b"CDF\x01 truncated by a crash")
    inner = MODELS["short_bearing"]
    calls = []

    def counting(config):
        model = inner.factory(config)
        orig = model.evaluate

        def evaluate(overrides, rng):
            calls.append(1)
            return orig(overrides, rng)

        model.evaluate = evaluate
        return model

    register_model("short_bearing", counting, defaults=inner.defaults, keys=inner.keys,
                   renamed=inner.renamed, replace=True)
    try:
        with pytest.raises(DataFileError, match=r"checkpoint chunk '.*chunk_00000032.nc' must "
                                                r"be a readable netCDF file.*delete it and "
                                                r"resume again"):
            run_campaign(path, progress=False, resume=True)
    finally:
        MODELS["short_bearing"] = inner
    assert calls == []  # found before any sample was computed


def test_resume_fingerprint_covers_the_rig_file_content(tmp_path):
    rig = tmp_path / "rig.toml"
    shutil.copy(ROOT / "data" / "rigs" / "decastro2008_laval.toml", rig)
    path = _write(tmp_path, ROTOR.format(config=f'rig = "{rig}"',
                                         path="bearings.*.radial_clearance"))
    first = load_campaign(path)
    before = model_description(first, first.build_model().inner)
    # an edit outside the tables a parameter can reach (the [rig] orientation)
    rig.write_text(rig.read_text().replace('orientation = "horizontal"',
                                           'orientation = "vertical"'))
    second = load_campaign(path)
    assert first.model_config == second.model_config  # the config alone cannot tell
    assert model_description(second, second.build_model().inner) != before


def test_an_orphan_of_a_killed_final_write_is_removed(tmp_path):
    orphan = tmp_path / ".sb.nc.k3j2x.tmp"
    orphan.write_bytes(b"partial netCDF")
    other = tmp_path / ".other.nc.k3j2x.tmp"
    other.write_bytes(b"not ours")
    run_campaign(_write(tmp_path, SHORT), progress=False)
    assert not orphan.exists() and other.exists() and (tmp_path / "sb.nc").exists()


# --------------------------------------------------------------------------------------------
# scheduler trust
# --------------------------------------------------------------------------------------------
def test_a_config_scheduler_needs_explicit_trust(tmp_path):
    text = SHORT.replace("chunk_size = 16", 'chunk_size = 16\nscheduler = "tcp://10.0.0.5:8786"')
    path = _write(tmp_path, text)
    _raises(path, "campaign.scheduler", r"scheduler is not taken from a config file unless "
                                        r"you pass --trust-config-scheduler.*run code on your "
                                        r"machine")
    camp = load_campaign(path, trust_config_scheduler=True)
    assert camp.scheduler == "tcp://10.0.0.5:8786"
    assert load_campaign(path, scheduler="local:2").scheduler == "local:2"  # the user's wins


@pytest.mark.parametrize("address, match", [
    ("bogus!!", r"--scheduler must be local:N .*tcp://HOST:PORT or HOST:PORT .*got 'bogus!!'"),
    ("tcp://host", r"--scheduler must be local:N"),
    ("local:0", r"--scheduler local:N must have an integer N >= 1"),
    ("tcp://127.0.0.1:99999", r"--scheduler must be local:N"),
])
def test_malformed_scheduler_addresses(address, match):
    with pytest.raises(InvalidInputError, match=match):
        parse_scheduler(address)


def test_unreachable_scheduler_is_a_fast_error_naming_the_option(tmp_path, capsys,
                                                                 monkeypatch):
    assert parse_scheduler("localhost:8786") == ("remote", "tcp://localhost:8786")
    assert parse_scheduler("local:3") == ("local", 3)
    t0 = time.perf_counter()
    with pytest.raises(InvalidInputError, match=r"--scheduler must be the address of a "
                                                r"running Dask scheduler, got "
                                                r"'tcp://127.0.0.1:9': connecting to "
                                                r"127.0.0.1:9 failed"):
        check_scheduler("tcp://127.0.0.1:9")
    assert time.perf_counter() - t0 < 5
    path = _write(tmp_path, SHORT)
    monkeypatch.chdir(tmp_path)
    rc = main(["campaign", "run", str(path), "--scheduler", "tcp://127.0.0.1:9",
               "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "uqrotor campaign: error: --scheduler must be the address" in err
    assert not (tmp_path / "sb.nc.chunks").exists()
    monkeypatch.setenv("UQROTOR_SCHEDULER", "bogus!!")
    rc = main(["campaign", "run", str(path), "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "--scheduler (from UQROTOR_SCHEDULER) must be local:N" in err


def test_local_cluster_shortcut_gives_the_serial_result(tmp_path, monkeypatch):
    import distributed

    made = []

    class Recording(distributed.LocalCluster):
        def __init__(self, **kwargs):
            made.append(dict(kwargs))
            # threads in this process: the same code path without 2 x ~5 s of worker start-up
            super().__init__(**{**kwargs, "processes": False})

    monkeypatch.setattr(distributed, "LocalCluster", Recording)
    serial = run_campaign(_write(tmp_path, SHORT.replace('"sb.nc"', '"a.nc"')), progress=False)
    dask = run_campaign(_write(tmp_path, SHORT.replace('"sb.nc"', '"b.nc"'), "d.toml"),
                        scheduler="local:2", progress=False)
    assert made == [{"n_workers": 2, "threads_per_worker": 1, "processes": True,
                     "dashboard_address": None}]
    for name in ("eccentricity_ratio", "onset_speed", "status", "input_viscosity"):
        np.testing.assert_array_equal(dask[name].values, serial[name].values, err_msg=name)


# --------------------------------------------------------------------------------------------
# report and compare: the file that is not a campaign, the output folder
# --------------------------------------------------------------------------------------------
def test_report_names_a_netcdf_that_is_not_a_uqrotor_dataset(tmp_path, capsys):
    import xarray as xr

    other = tmp_path / "other.nc"
    xr.Dataset({"t": ("x", np.arange(3.0))}).to_netcdf(other)
    good = run_campaign(_write(tmp_path, SHORT), progress=False)
    assert good.sizes["sample"] == 48
    rc = main(["campaign", "report", str(other), "--out", str(tmp_path / "r.md")])
    err = capsys.readouterr().err
    assert rc == 2 and f"'{other}' must be a uqrotor campaign dataset, got not a uqrotor " \
                       "dataset (no uqrotor_schema attribute)" in err
    rc = main(["campaign", "compare", str(tmp_path / "sb.nc"), str(other)])
    err = capsys.readouterr().err
    assert rc == 2 and f"'{other}' must be a uqrotor campaign dataset" in err
    assert str(tmp_path / "sb.nc") not in err


def test_report_outputs_are_checked_before_reading_or_running(tmp_path, capsys):
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("")
    rc = main(["campaign", "report", str(tmp_path / "missing.nc"), "--out",
               str(blocker / "r.md")])
    err = capsys.readouterr().err
    assert rc == 2 and re.search(r"--out must be in an existing folder, got '.*not_a_folder/"
                                 r"r.md'", err)
    rc = main(["campaign", "run", str(_write(tmp_path, SHORT)), "--report", "r.txt",
               "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 2 and "--report must end in .md, .html, got 'r.txt'" in err
    assert not (tmp_path / "sb.nc.chunks").exists()
    if os.geteuid() != 0:  # root writes into read-only folders
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        try:
            rc = main(["campaign", "report", str(tmp_path / "x.nc"), "--out",
                       str(ro / "r.md")])
            assert rc == 2 and "is not writable" in capsys.readouterr().err
        finally:
            ro.chmod(0o700)
