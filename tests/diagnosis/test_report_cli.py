"""Report outputs (table, figure, netCDF with provenance) and the ``diagnose`` CLI module."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from uqrotor.cli import diagnose as cli_diagnose
from uqrotor.cli.main import OneLineParser
from uqrotor.diagnosis import diagnose, synthesize, write_measurement
from uqrotor.diagnosis.report import diagnosis_dataset, diagnosis_table, plot_diagnosis
from uqrotor.storage import open_results, write_dataset
from uqrotor.storage.provenance import PROVENANCE_KEYS

ROOT = Path(__file__).resolve().parents[2]
BEARING = ROOT / "data" / "bearings" / "pietkiewicz2017_two_groove.toml"
RPM = np.linspace(1000.0, 7000.0, 11)


@pytest.fixture(scope="module")
def seal_diagnosis():
    ds = synthesize("static_locus", BEARING, RPM, hidden={"force_x": 120.0}, noise=0.4e-6,
                    seed=31, bearing_model="short")
    return ds, diagnose(ds, ["seal_force", "probe_offset", "viscosity"], holdout=0.5)


def test_dataset_round_trips_with_provenance(seal_diagnosis, tmp_path):
    ds, d = seal_diagnosis
    out = diagnosis_dataset(d)
    back = open_results(write_dataset(out, tmp_path / "d.nc"))
    assert back.attrs["uqrotor_schema"] == "diagnosis/1"
    assert set(PROVENANCE_KEYS) <= set(back.attrs)
    assert back.attrs["best_effect"] == d.best.effect
    assert back.attrs["seed_entropy"] == "31"
    i = list(back["effect"].values).index(d.best.effect)
    assert back["estimate"].sel(parameter="force_x").values[i] == pytest.approx(
        d.best.estimate[0])
    # the extended model's residuals are the measured minus the extended model over sigma
    r = (back["measured"] - back["extended"]) / back["sigma"]
    np.testing.assert_allclose(r.values, back["residual_extended"].values, rtol=1e-12)
    assert float((back["residual_baseline"] ** 2).sum()) == pytest.approx(d.baseline_chi2)


def test_table_and_figure(seal_diagnosis, tmp_path):
    _, d = seal_diagnosis
    text = diagnosis_table(d)
    assert "verdict: seal_force" in text and "baseline" in text and "held-out RMS" in text
    import matplotlib.pyplot as plt

    fig = plot_diagnosis(d, tmp_path / "d.png")
    assert (tmp_path / "d.png").stat().st_size > 10_000
    plt.close(fig)


def _run(argv):
    parser = OneLineParser(prog="uqrotor")
    cli_diagnose.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["diagnose", *argv])
    return args.func(args)


def test_cli_json_and_outputs(seal_diagnosis, tmp_path, capsys):
    ds, d = seal_diagnosis
    csv, _ = write_measurement(ds, tmp_path / "locus.csv", config=str(BEARING))
    rc = _run([str(csv), "--effects", "seal_force", "probe_offset", "viscosity",
               "--json", "--out", str(tmp_path / "out"), "--no-figure"])
    assert rc == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["best_effect"] == d.best.effect
    # the CSV keeps 7 significant digits: the refit agrees with the in-memory one to ~1e-5
    est = summary["candidates"][0]["parameters"]["force_x"]["estimate"]
    assert est == pytest.approx(d.best.estimate[0], rel=1e-3)
    assert (tmp_path / "out" / "diagnosis.nc").is_file()
    assert "verdict" in (tmp_path / "out" / "diagnosis.txt").read_text()


def test_cli_rejects_bad_options(tmp_path):
    with pytest.raises(SystemExit) as info:
        _run([str(tmp_path / "x.csv"), "--effects", "oil"])
    assert info.value.code == 2


def test_cli_effect_names_are_the_effects():
    from uqrotor.diagnosis.effects import EFFECTS

    assert tuple(EFFECTS) == cli_diagnose.EFFECT_NAMES
