"""Measurement files: units, conversions, round trip, and every malformed-file error."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from uqrotor.diagnosis.data import MeasurementFileError, load_measurement, write_measurement
from uqrotor.diagnosis.synthetic import synthesize
from uqrotor.errors import ConfigError, DataFileError

ROOT = Path(__file__).resolve().parents[2]
BEARING = ROOT / "data" / "bearings" / "pietkiewicz2017_two_groove.toml"
RIG = ROOT / "data" / "rigs" / "pietkiewicz2017_jeffcott.toml"
BUNDLED = ROOT / "data" / "measurements"

LOCUS_SIDECAR = f"""[measurement]
kind = "static_locus"
bearing = "{BEARING.as_posix()}"
noise_m = 1e-6
"""
RESPONSE_SIDECAR = f"""[measurement]
kind = "unbalance_response"
rig = "{RIG.as_posix()}"
probe_x = "disc_x"
probe_y = "disc_y"
noise_m = 2e-6
"""


def _write(tmp_path, csv_text, sidecar=LOCUS_SIDECAR, name="m"):
    p = tmp_path / f"{name}.csv"
    p.write_text(csv_text)
    (tmp_path / f"{name}.toml").write_text(sidecar)
    return p


def test_units_in_the_header_are_converted_to_si(tmp_path):
    p = _write(tmp_path, "speed_hz,x_um,y_mm\n10,12.5,-0.03\n20,10.0,-0.02\n")
    ds = load_measurement(p)
    # 1 Hz = 2 pi rad/s; 1 um = 1e-6 m; 1 mm = 1e-3 m (exact definitions)
    np.testing.assert_allclose(ds["speed"].values, [20 * math.pi, 40 * math.pi])
    np.testing.assert_allclose(ds["position"].values, [[12.5e-6, -3e-5], [10e-6, -2e-5]])
    np.testing.assert_allclose(ds["sigma"].values, 1e-6)
    assert ds["position"].attrs["units"] == "m" and ds["speed"].attrs["units"] == "rad/s"
    assert ds.attrs["kind"] == "static_locus"
    assert Path(ds.attrs["config_file"]) == BEARING.resolve()


def test_peak_to_peak_amplitudes_are_halved_and_phase_is_a_lag(tmp_path):
    side = RESPONSE_SIDECAR + 'amplitude = "peak-to-peak"\n'
    p = _write(tmp_path, "speed_rpm,amp_x_um,phase_x_deg,amp_y_um,phase_y_rad,sigma_um\n"
                         "1000,20,90,10,0.5,1.5\n", side)
    ds = load_measurement(p)
    np.testing.assert_allclose(ds["amplitude"].values, [[10e-6, 5e-6]])
    np.testing.assert_allclose(ds["phase_lag"].values, [[math.pi / 2, 0.5]])
    np.testing.assert_allclose(ds["sigma"].values, [1.5e-6])   # the column wins
    np.testing.assert_allclose(ds["speed"].values, [1000 * math.pi / 30])


def test_write_then_load_round_trips(tmp_path):
    ds = synthesize("unbalance_response", RIG, [1000, 2000, 3000], noise=1e-6, seed=4,
                    probe_x="disc_x", probe_y="disc_y", bearing_model="short")
    csv, side = write_measurement(ds, tmp_path / "r.csv", config=str(RIG))
    back = load_measurement(csv)
    # the CSV keeps 7 significant digits of amplitudes and 1e-4 deg of phase
    np.testing.assert_allclose(back["amplitude"].values, ds["amplitude"].values, rtol=1e-6)
    np.testing.assert_allclose(back["phase_lag"].values, ds["phase_lag"].values, atol=1e-5)
    assert back.attrs["probe_x"] == "disc_x" and back.attrs["bearing_model"] == "short"


def test_bundled_measurements_load():
    for name in ("bearing_locus_seal", "jeffcott_runup_oil", "jeffcott_runup_bow"):
        ds = load_measurement(BUNDLED / f"{name}.csv")
        assert ds.sizes["speed"] >= 20
        assert np.all(np.diff(ds["speed"].values) > 0)


@pytest.mark.parametrize("csv_text, sidecar, match", [
    ("speed_rpm,x_m\n1000,1e-6\n", LOCUS_SIDECAR, r"column y\].*required column y_<m\|mm\|um>"),
    ("speed_rpm,x_m,y_m\n1000,nan,1e-6\n", LOCUS_SIDECAR,
     r"\[column 'x_m'\] line 2 must be a finite number, got 'nan'"),
    ("speed_rpm,x_m,y_m\n2000,0,0\n1000,0,0\n", LOCUS_SIDECAR,
     r"\[column 'speed_rpm'\] speeds must be strictly increasing"),
    ("speed_rpm,x_in,y_m\n1000,0,0\n", LOCUS_SIDECAR,
     r"\[column 'x_in'\] unit 'in' is not allowed for x; allowed: x_m, x_mm, x_um"),
    ("speed_rpm,x_m,y_m,temp_c\n1000,0,0,40\n", LOCUS_SIDECAR,
     r"\[column 'temp_c'\] is not a column of kind 'static_locus'"),
    ("speed_rpm,x_m,y_m\n1000,0\n", LOCUS_SIDECAR, r"line 2 has 2 fields, the header has 3"),
    ("speed_rpm,x_m,y_m\n-5,0,0\n", LOCUS_SIDECAR, r"speeds must be > 0"),
    ("speed_rpm,amp_x_m,phase_x_deg,amp_y_m,phase_y_deg\n1000,-1e-6,0,1e-6,0\n",
     RESPONSE_SIDECAR, r"\[column 'amp_x_m'\] amplitudes must be >= 0"),
    ("speed_rpm,x_m,y_m\n1000,0,0\n", LOCUS_SIDECAR.replace("static_locus", "locus"),
     r"\[measurement.kind\] must be one of 'static_locus', 'unbalance_response', got 'locus'"),
    ("speed_rpm,x_m,y_m\n1000,0,0\n", LOCUS_SIDECAR + "temperature = 40\n",
     r"\[measurement.temperature\] is not a measurement key"),
    ("speed_rpm,x_m,y_m\n1000,0,0\n", LOCUS_SIDECAR.replace("noise_m = 1e-6", "noise_m = -1"),
     r"\[measurement.noise_m\] must be a finite number > 0 m, got -1"),
    ("speed_rpm,x_m,y_m\n1000,0,0\n", LOCUS_SIDECAR.replace("noise_m = 1e-6\n", ""),
     r"\[measurement.noise_m\] must be given"),
    ("speed_rpm,x_m,y_m\n1000,0,0\n", LOCUS_SIDECAR.replace(BEARING.as_posix(), "nope.toml"),
     r"\[measurement.bearing\] file does not exist"),
    ("speed_rpm,x_m,y_m\n1000,0,0\n", LOCUS_SIDECAR + "load_N = [0, 'a']\n",
     r"\[measurement.load_N\] must be \[Wx, Wy\] in N"),
    ("speed_rpm,amp_x_m,phase_x_deg,amp_y_m,phase_y_deg\n1000,0,0,0,0\n",
     RESPONSE_SIDECAR.replace('probe_y = "disc_y"\n', ""),
     r"\[measurement.probe_y\] must name a probe of the rig, got None"),
    ("speed_rpm,x_m,y_m\n1000,0,0\n", "[measurement\nkind=", r"is not valid TOML"),
])
def test_malformed_files_name_file_key_and_value(tmp_path, csv_text, sidecar, match):
    p = _write(tmp_path, csv_text, sidecar)
    with pytest.raises(MeasurementFileError, match=match) as info:
        load_measurement(p)
    # one class for both: a config error (file and key) and a data-file error
    assert isinstance(info.value, ConfigError) and isinstance(info.value, DataFileError)
    assert str(tmp_path) in str(info.value)


def test_missing_sidecar_is_named(tmp_path):
    p = tmp_path / "alone.csv"
    p.write_text("speed_rpm,x_m,y_m\n1000,0,0\n")
    with pytest.raises(MeasurementFileError, match=r"alone.csv: no sidecar found.*alone.toml"):
        load_measurement(p)


def test_json_sidecar_and_relative_config_path(tmp_path):
    import json
    import shutil

    shutil.copy(BEARING, tmp_path / "brg.toml")
    (tmp_path / "m.csv").write_text("# a comment line\nspeed_rpm,x_m,y_m\n1000,1e-5,-2e-5\n")
    (tmp_path / "m.json").write_text(json.dumps({"measurement": {
        "kind": "static_locus", "bearing": "brg.toml", "noise_m": 5e-7,
        "load_N": [0.0, -1000.0]}}))
    ds = load_measurement(tmp_path / "m.csv")
    assert Path(ds.attrs["config_file"]) == (tmp_path / "brg.toml").resolve()
    assert json.loads(ds.attrs["load"]) == [0.0, -1000.0]
    np.testing.assert_allclose(ds["sigma"].values, [5e-7])
