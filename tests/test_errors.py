"""Issue 12: bad inputs are clear errors naming the file or option, the value and what is
allowed, before any work (config files and their keys; the CLI cases are in
tests/cli/test_cli_errors.py, the campaign cases in tests/campaign/test_campaign_errors.py)."""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path

import pytest

from uqrotor.errors import ConfigError, InvalidInputError
from uqrotor.physics.bearing.config import bearing_from_config, read_toml
from uqrotor.physics.rotor.rig import RIG_KEYS, load_rig, parse_rig
from uqrotor.validation import check_output_path, check_schema, read_text_file

RIGS = Path(__file__).resolve().parents[1] / "data" / "rigs"
JEFFCOTT = tomllib.loads((RIGS / "pietkiewicz2017_jeffcott.toml").read_text())


def _rename(table: dict, old: str, new: str) -> None:
    table[new] = table.pop(old)


@pytest.mark.parametrize("edit, key, suggestion", [
    (lambda d: _rename(d["disks"][0], "mass", "mas"), "disks[0].mas", "mass"),
    (lambda d: _rename(d["rig"], "orientation", "orientatoin"), "rig.orientatoin",
     "orientation"),
    (lambda d: _rename(d["speed"], "n_points", "n_pionts"), "speed.n_pionts", "n_points"),
    (lambda d: _rename(d["material"], "youngs_modulus", "young_modulus"),
     "material.young_modulus", "youngs_modulus"),
    (lambda d: _rename(d["shaft"], "shear", "sheer"), "shaft.sheer", "shear"),
    (lambda d: _rename(d["probes"][2], "angle_deg", "angel_deg"), "probes[2].angel_deg",
     "angle_deg"),
    (lambda d: _rename(d["shaft"]["sections"][1], "outer_diameter", "outer_diameterr"),
     "shaft.sections[1].outer_diameterr", "outer_diameter"),
    (lambda d: d["bearings"][1].update(radial_clearence=1e-4), "bearings[1].radial_clearence",
     "radial_clearance"),
    (lambda d: d.update(disk=[{}]), "disk", "disks"),
])
def test_misspelled_rig_keys_at_every_level_name_the_closest_valid_key(edit, key, suggestion):
    doc = copy.deepcopy(JEFFCOTT)
    edit(doc)
    with pytest.raises(ConfigError, match=f"did you mean '{suggestion}'") as info:
        parse_rig(doc, file="rig.toml")
    assert info.value.key == key and info.value.file == "rig.toml"


def test_a_disk_with_a_misspelled_mass_names_mas_not_a_missing_diameter():
    doc = copy.deepcopy(JEFFCOTT)
    _rename(doc["disks"][0], "mass", "mas")
    with pytest.raises(ConfigError) as info:
        parse_rig(doc, file="rig.toml")
    msg = str(info.value)
    assert "[disks[0].mas] is not a [[disks]] key" in msg and "mass (kg)" in msg
    assert "diameter is required" not in msg


def test_schema_units_are_listed_and_every_parsed_table_is_declared():
    doc = copy.deepcopy(JEFFCOTT)
    doc["damping"] = {"rayleigh_betta": 1e-5}
    with pytest.raises(ConfigError, match=r"rayleigh_alpha \(1/s\), rayleigh_beta \(s\)"):
        parse_rig(doc, file="rig.toml")
    # the shipped rigs use only declared keys
    for f in RIGS.glob("*.toml"):
        check_schema(tomllib.loads(f.read_text()), RIG_KEYS, file=str(f), top="rig table")


def test_bearing_table_key_suggestion_and_supply_holes():
    table = {"diameter": 0.1, "length": 0.05, "radial_clearence": 9e-5, "viscosity": 0.02}
    with pytest.raises(ConfigError, match=r"\[bearing.radial_clearence\] is not a bearing "
                                          r"key; did you mean 'radial_clearance'\?"):
        bearing_from_config(table, file="b.toml")
    table = {"diameter": 0.1, "length": 0.05, "radial_clearance": 9e-5, "viscosity": 0.02,
             "supply_holes": [{"diameter": 5e-3, "angle": 180.0}]}
    with pytest.raises(ConfigError, match=r"\[bearing.supply_holes\[0\].angle\] is not a "
                                          r"supply-hole key; did you mean 'angle_deg'"):
        bearing_from_config(table, file="b.toml")


@pytest.mark.parametrize("content", [b"\x89PNG\r\n\x1a\n\x00\x00binary", "é = 1".encode("latin-1")])
def test_binary_or_non_utf8_config_files_name_the_file(tmp_path, content):
    p = tmp_path / "x.toml"
    p.write_bytes(content)
    from uqrotor.campaign import load_campaign

    for read in (read_toml, load_rig, load_campaign):
        with pytest.raises(ConfigError, match=r"x.toml: .*must be a UTF-8 text file, got byte "
                                              r"0x[0-9a-f]{2} at offset \d+") as info:
            read(p)
        assert info.value.file == str(p)
    with pytest.raises(ConfigError, match="cannot read the rig file"):
        read_text_file(tmp_path / "missing.toml", "rig file")


def test_output_paths_are_checked_before_any_work(tmp_path):
    with pytest.raises(InvalidInputError, match=r"--figure must end in \.png, .*got 'f\.xyz'"):
        check_output_path("--figure", "f.xyz", (".png", ".pdf"))
    with pytest.raises(InvalidInputError, match=r"--out must be in an existing folder, got "
                                                r"'.*missing_dir/x\.nc' \('.*missing_dir' "
                                                "does not exist"):
        check_output_path("--out", tmp_path / "missing_dir" / "x.nc", (".nc",))
    with pytest.raises(InvalidInputError, match="must be a file path, got the folder"):
        check_output_path("--out", tmp_path)
    assert check_output_path("--out", tmp_path / "ok.nc", (".nc",)) == tmp_path / "ok.nc"


# --------------------------------------------------------------------------------------------
# the measurement/1 loader (uqrotor diagnose DATA.csv): binary files, a JSON list sidecar
# --------------------------------------------------------------------------------------------
def _measurement(tmp_path, csv: bytes, sidecar: bytes, ext: str = ".toml"):
    from uqrotor.diagnosis.data import load_measurement

    p = tmp_path / "m.csv"
    p.write_bytes(csv)
    side = tmp_path / f"m{ext}"
    side.write_bytes(sidecar)
    return lambda: load_measurement(p, side), p, side


_SIDECAR = (f'[measurement]\nkind = "static_locus"\nbearing = '
            f'"{(RIGS.parent / "bearings" / "pietkiewicz2017_two_groove.toml").as_posix()}"\n'
            'noise_m = 1e-6\n').encode()


@pytest.mark.parametrize("csv, sidecar, ext, which, match", [
    (b"\x89PNG\r\n\x1a\n\xff\xfe", _SIDECAR, ".toml", "csv",
     r"data file must be a UTF-8 text file, got byte 0x89 at offset 0"),
    (b"speed_rpm,x_m,y_m\n1000,1e-5,\x00\x00\n", _SIDECAR, ".toml", "csv",
     r"data file must be a CSV text file, got NUL bytes"),
    (b"speed_rpm,x_m,y_m\n1000,1e-5,-2e-5\n", "kind = 'é'".encode("latin-1"),
     ".toml", "side", r"sidecar must be a UTF-8 text file, got byte 0xe9"),
    (b"speed_rpm,x_m,y_m\n1000,1e-5,-2e-5\n", b'[{"kind": "static_locus"}]', ".json",
     "side", r"must be a JSON object with a \"measurement\" object \(keys: .*kind.*\), got a "
             r"JSON list"),
])
def test_measurement_files_name_the_file(tmp_path, csv, sidecar, ext, which, match):
    from uqrotor.errors import MeasurementFileError

    load, p, side = _measurement(tmp_path, csv, sidecar, ext)
    with pytest.raises(MeasurementFileError, match=match) as info:
        load()
    assert info.value.file == str(p if which == "csv" else side)
    assert str(info.value).startswith(f"{p if which == 'csv' else side}: ")


class _RaisesInside:
    def evaluate(self, params, rng):
        from uqrotor.validation import check_positive

        check_positive("viscosity", params["x"], "Pa s")


def test_per_sample_failure_messages_name_sources_relative_to_the_package():
    from uqrotor.uq.runner import run_samples

    ds = run_samples(_RaisesInside(), {"x": [-1.0]}, seed_entropy=0, progress=False)
    msg = str(ds["message"].values[0])
    assert msg.startswith("InvalidInputError: viscosity must be a finite number > 0 Pa s")
    assert " (at uqrotor/validation.py:" in msg
    assert str(Path(__file__).resolve().parents[1]) not in msg
