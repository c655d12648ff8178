"""Runner: determinism across backends and worker counts, failures, checkpoints, resume."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from tests.uq.toy_models import Failing, NoisyLinear
from uqrotor.errors import InvalidInputError
from uqrotor.storage.netcdf import ChunkStore
from uqrotor.uq.runner import run_samples, sample_rng

ROOT = Path(__file__).resolve().parents[2]
INPUTS = {"a": np.linspace(0.0, 1.0, 23), "b": np.linspace(1.0, 2.0, 23)}


def _assert_same(d1: xr.Dataset, d2: xr.Dataset) -> None:
    assert set(d1.data_vars) == set(d2.data_vars)
    for name in d1.data_vars:
        np.testing.assert_array_equal(d1[name].values, d2[name].values, err_msg=name)
    np.testing.assert_array_equal(d1["sample"].values, d2["sample"].values)


def test_serial_run_uses_the_per_sample_streams():
    ds = run_samples(NoisyLinear(), INPUTS, seed_entropy=42, chunk_size=5, progress=False)
    assert ds.sizes["sample"] == 23 and ds["curve"].dims == ("sample", "point")
    noise = [sample_rng(42, i).normal() for i in range(23)]
    # exact: the model adds the first normal draw of SeedSequence(42, spawn_key=(i,))
    np.testing.assert_array_equal(ds["y"].values, 2 * INPUTS["a"] + INPUTS["b"] + noise)
    assert ds["y"].attrs["units"] == "m" and np.all(ds["status"].values == 0)


@pytest.mark.slow
def test_two_loky_workers_and_dask_give_the_serial_result():
    from distributed import LocalCluster

    serial = run_samples(NoisyLinear(), INPUTS, seed_entropy=7, chunk_size=4, progress=False)
    loky = run_samples(NoisyLinear(), INPUTS, seed_entropy=7, chunk_size=4, workers=2,
                       progress=False)
    _assert_same(serial, loky)
    with LocalCluster(n_workers=2, processes=False, threads_per_worker=1,
                      dashboard_address=None) as cluster:
        dask = run_samples(NoisyLinear(), INPUTS, seed_entropy=7, chunk_size=4,
                           scheduler=cluster.scheduler_address, progress=False)
    _assert_same(serial, dask)


def test_failures_are_recorded_and_the_campaign_goes_on():
    inputs = {"k": np.arange(6.0), "x": np.full(6, 0.5)}
    ds = run_samples(Failing(), inputs, seed_entropy=0, chunk_size=4, progress=False)
    assert ds["status"].values.tolist() == [0, 1, 2, 3, 4, 1]
    msg = ds["message"].values
    assert msg[1].startswith("ConvergenceError: Newton did not converge")
    assert msg[2].startswith("ContactError") and msg[3].startswith("TimeoutError")
    assert msg[4].startswith("ZeroDivisionError") and msg[5] == "SOR stopped at 2000 iterations"
    assert ds["y"].values[0] == 0.5 and np.all(np.isnan(ds["y"].values[1:]))


def test_store_refuses_foreign_or_unrequested_chunks(tmp_path):
    store = ChunkStore(tmp_path / "chunks")
    run_samples(NoisyLinear(), INPUTS, seed_entropy=1, store=store, chunk_size=5,
                progress=False)
    assert store.completed_chunks() == [0, 5, 10, 15, 20]
    with pytest.raises(InvalidInputError, match="must be empty unless resuming, got 5 chunk"):
        run_samples(NoisyLinear(), INPUTS, seed_entropy=1, store=store, chunk_size=5,
                    progress=False)
    with pytest.raises(InvalidInputError, match="must hold chunks of this campaign"):
        run_samples(NoisyLinear(), INPUTS, seed_entropy=2, store=store, chunk_size=5,
                    resume=True, progress=False)


_CHILD = """
import sys
import numpy as np
from tests.uq.toy_models import NoisyLinear
from uqrotor.storage.netcdf import ChunkStore
from uqrotor.uq.runner import run_samples
inputs = {"a": np.linspace(0.0, 1.0, 40), "b": np.linspace(1.0, 2.0, 40)}
run_samples(NoisyLinear(delay=0.05), inputs, seed_entropy=3, store=ChunkStore(sys.argv[1]),
            chunk_size=5, progress=False, resume=True)
"""


@pytest.mark.slow
def test_resume_after_sigkill_equals_an_uninterrupted_run(tmp_path):
    store = ChunkStore(tmp_path / "killed")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-c", _CHILD, str(store.directory)], cwd=ROOT,
                            env=env)
    try:
        deadline = time.monotonic() + 60
        while len(store.completed_chunks()) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
    done = store.completed_chunks()
    assert 2 <= len(done) < 8, "the child must be killed mid-way"
    inputs = {"a": np.linspace(0.0, 1.0, 40), "b": np.linspace(1.0, 2.0, 40)}
    calls = []

    class Counting(NoisyLinear):
        def evaluate(self, params, rng):
            calls.append(params["a"])
            return super().evaluate(params, rng)

    resumed = run_samples(Counting(), inputs, seed_entropy=3, store=store, chunk_size=5,
                          resume=True, progress=False, model_description="")
    assert len(calls) == 40 - 5 * len(done)  # only the missing chunks were computed
    fresh = run_samples(NoisyLinear(), inputs, seed_entropy=3, chunk_size=5, progress=False)
    _assert_same(resumed, fresh)


class _Sleeper:
    def evaluate(self, params, rng):
        time.sleep(params["t"])
        return {"y": params["t"]}


def test_sample_timeout_is_status_3_and_the_next_sample_runs():
    ds = run_samples(_Sleeper(), {"t": [5.0, 0.0]}, seed_entropy=0, sample_timeout=0.2,
                     progress=False)
    assert ds["status"].values.tolist() == [3, 0]
    assert "wall-clock budget of 0.2 s" in ds["message"].values[0]
    assert np.isnan(ds["y"].values[0]) and ds["y"].values[1] == 0.0
