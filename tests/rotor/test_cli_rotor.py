"""``uqrotor rotor`` subcommand on the shipped rigs (through its own argparse parser)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest
import xarray as xr

from uqrotor.cli import rotor as cli
from uqrotor.errors import ConfigError, InvalidInputError

RIG = Path(__file__).resolve().parents[2] / "data" / "rigs" / "decastro2008_laval.toml"


def _run(argv):
    parser = argparse.ArgumentParser(prog="uqrotor")
    cli.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    return args.func(args)


def test_stability_json_has_the_required_keys(capsys, tmp_path):
    out = tmp_path / "s.nc"
    rc = _run(["rotor", str(RIG), "--analysis", "stability", "--n-speeds", "8", "--json",
               "--out", str(out)])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("threshold_speed_rpm", "whirl_frequency_hz", "critical_speeds_rpm"):
        assert key in data
    assert 1800 < data["threshold_speed_rpm"] < 3300  # 30-55 Hz, paper 002: whip ~45 Hz
    ds = xr.open_dataset(out)
    assert ds.attrs["uqrotor_schema"] == "modal/1"
    ds.close()


@pytest.mark.parametrize("analysis", ["static", "modal", "unbalance"])
def test_other_analyses_run(analysis, capsys):
    assert _run(["rotor", str(RIG), "--analysis", analysis, "--n-speeds", "4", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)


def test_bad_inputs():
    with pytest.raises(InvalidInputError, match="--speed-rpm must be LOW HIGH"):
        _run(["rotor", str(RIG), "--analysis", "stability", "--speed-rpm", "1000"])
    with pytest.raises(ConfigError, match="cannot read"):
        _run(["rotor", "missing.toml", "--analysis", "static"])
    with pytest.raises(SystemExit):
        _run(["rotor", str(RIG), "--analysis", "bogus"])
