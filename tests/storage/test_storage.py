"""Schema validation, compressed atomic netCDF writes, chunk merging, provenance."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from uqrotor.errors import DataFileError, SchemaError
from uqrotor.storage.netcdf import ChunkStore, merge_chunks, open_results, write_dataset
from uqrotor.storage.provenance import PROVENANCE_KEYS, git_commit, provenance_attrs
from uqrotor.storage.schema import validate_dataset


def _campaign(samples, with_qoi=True) -> xr.Dataset:
    n = len(samples)
    data = {"input_c": ("sample", np.linspace(1e-4, 2e-4, n), {"units": "m",
                                                                "long_name": "clearance"}),
            "status": ("sample", np.zeros(n, dtype=np.int32), {"units": "1", "long_name": "s"}),
            "message": ("sample", np.array(["ok"] * n, dtype=object),
                        {"units": "-", "long_name": "m"})}
    if with_qoi:
        data["eps"] = ("sample", np.full(n, 0.5), {"units": "1", "long_name": "ecc"})
    return xr.Dataset(data, coords={"sample": ("sample", np.asarray(samples))},
                      attrs={"uqrotor_schema": "campaign/1", **provenance_attrs("a = 1", 5)})


def test_provenance_has_every_key_of_the_schema():
    attrs = provenance_attrs("x = 1", 123)
    assert set(attrs) == set(PROVENANCE_KEYS)
    assert attrs["seed_entropy"] == "123" and attrs["config_text"] == "x = 1"
    assert attrs["git_commit"] == git_commit() and attrs["created_utc"].endswith("+00:00")
    assert all(isinstance(v, str) for v in attrs.values())
    assert provenance_attrs()["seed_entropy"] == "none"


def test_valid_campaign_round_trips_compressed(tmp_path):
    ds = _campaign(range(1000))
    assert validate_dataset(ds) == "campaign"
    path = write_dataset(ds, tmp_path / "c.nc")
    back = open_results(path)
    assert validate_dataset(back, "campaign") == "campaign"
    xr.testing.assert_identical(back.drop_vars("message"), ds.drop_vars("message"))
    assert list(back["message"].values) == ["ok"] * 1000
    with xr.open_dataset(path) as raw:
        assert raw["eps"].encoding["zlib"] is True
    assert not list(tmp_path.glob(".*.tmp"))  # temporary file renamed away


@pytest.mark.parametrize("mutate, match", [
    (lambda d: d.attrs.pop("uqrotor_schema"), r"uqrotor_schema.*must be '<kind>/<version>'"),
    (lambda d: d.attrs.pop("git_commit"), "provenance attributes missing: git_commit"),
    (lambda d: d["eps"].attrs.pop("units"), "variable 'eps' must have a 'units' attribute"),
    (lambda d: d["status"].values.__setitem__(0, 9), r"status must be one of \[0, 1, 2, 3, 4\], "
                                                      r"got \[9\]"),
    (lambda d: d["status"].attrs.__setitem__("units", "s"), "'status' must have units '1'"),
])
def test_schema_violations_are_named(mutate, match):
    ds = _campaign(range(4))
    mutate(ds)
    with pytest.raises(SchemaError, match=match):
        validate_dataset(ds)


def test_schema_kind_and_fixed_dims():
    ds = _campaign(range(3))
    with pytest.raises(SchemaError, match="must be of kind 'bearing'"):
        validate_dataset(ds, "bearing")
    bad = xr.Dataset({"eccentricity_ratio": ("time", [0.1], {"units": "1", "long_name": "e"})},
                     attrs={"uqrotor_schema": "bearing/1", **provenance_attrs()})
    with pytest.raises(SchemaError, match=r"'eccentricity_ratio' must have dimensions"):
        validate_dataset(bad)


def test_chunks_merge_in_sample_order_and_fill_missing_qois(tmp_path):
    store = ChunkStore(tmp_path / "ck")
    store.write_chunk(_campaign([4, 5, 6]))
    store.write_chunk(_campaign([0, 1, 2, 3], with_qoi=False))
    assert store.completed_chunks() == [0, 4]
    merged = open_results(store.directory)
    assert merged["sample"].values.tolist() == list(range(7))
    assert np.all(np.isnan(merged["eps"].values[:4])) and np.all(merged["eps"].values[4:] == 0.5)
    assert merged["eps"].attrs["units"] == "1"
    assert validate_dataset(merged) == "campaign"
    assert merge_chunks([_campaign([1])]).sizes["sample"] == 1
    store.clear()
    assert store.completed_chunks() == []


def test_open_results_errors(tmp_path):
    with pytest.raises(DataFileError, match="must be an existing .nc file or chunk folder"):
        open_results(tmp_path / "missing.nc")
    (tmp_path / "junk.nc").write_text("not netcdf")
    with pytest.raises(DataFileError, match="could not be read"):
        open_results(tmp_path / "junk.nc")
    with pytest.raises(DataFileError, match="holds no chunk"):
        open_results(tmp_path)
