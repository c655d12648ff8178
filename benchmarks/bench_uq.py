"""Runner timings: loky speed-up with 2 workers, Dask overhead per sample, campaign throughput.

Run on demand (not a test)::

    PYTHONPATH=. python benchmarks/bench_uq.py [--samples 200] [--cost-ms 20]

Prints, for a CPU-bound model of ``--cost-ms`` per sample: the serial time, the time with 2
loky workers and the ratio (target >= 1.8 on 2 free cores); the Dask overhead per sample
(a LocalCluster of 2 worker processes running a model that does nothing, minus the serial
time, divided by the samples); and the wall time of a 1000-sample Monte Carlo campaign of
the short-bearing closed-form model (eccentricity, Lund threshold and onset speed).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from uqrotor.uq.runner import run_samples


class BusyModel:
    """Burns about ``cost`` seconds of single-threaded CPU (a Python loop), returns a number.

    The budget is in CPU time of this process, so the speed-up measures real parallelism
    (not BLAS threads) but shrinks when other jobs share the cores.
    """

    def __init__(self, cost: float):
        self.cost = cost

    def evaluate(self, params, rng):
        t0 = time.process_time()
        acc = 0.0
        while time.process_time() - t0 < self.cost:
            for k in range(2000):
                acc += k * 1e-9
        return {"y": params["x"] + 1e-12 * acc}


class NullModel:
    """Does nothing: isolates the runner/backend overhead."""

    def evaluate(self, params, rng):
        return {"y": params["x"]}


def _time(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200)
    parser.add_argument("--cost-ms", type=float, default=20.0)
    parser.add_argument("--rotor", type=int, default=0, metavar="N",
                        help="also time N samples of the 'rotor' campaign model (paper-004 "
                             "rig, short and finite bearings) and extrapolate to 1000")
    args = parser.parse_args()
    n = args.samples
    inputs = {"x": np.linspace(0.0, 1.0, n)}
    busy = BusyModel(args.cost_ms / 1000)
    kw = dict(seed_entropy=1, chunk_size=max(1, n // 4), progress=False)
    run_samples(busy, {"x": [0.0, 1.0]}, workers=2, **kw)  # warm the loky pool
    t1 = _time(lambda: run_samples(busy, inputs, workers=1, **kw))
    t2 = _time(lambda: run_samples(busy, inputs, workers=2, **kw))
    print(f"busy model, {n} samples x {args.cost_ms:g} ms: 1 worker {t1:.2f} s, "
          f"2 loky workers {t2:.2f} s, speed-up {t1 / t2:.2f}x (target >= 1.8)")

    from distributed import Client, LocalCluster

    m = 2000
    null_inputs = {"x": np.linspace(0.0, 1.0, m)}
    t_serial = _time(lambda: run_samples(NullModel(), null_inputs, seed_entropy=1,
                                         chunk_size=500, progress=False))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        run_samples(NullModel(), {"x": [0.0, 1.0]}, seed_entropy=1, scheduler=client,
                    progress=False)
        t_dask = _time(lambda: run_samples(NullModel(), null_inputs, seed_entropy=1,
                                           chunk_size=500, scheduler=client, progress=False))
        t_dask_busy = _time(lambda: run_samples(busy, inputs, scheduler=client, **kw))
    print(f"Dask LocalCluster (2 processes): {m} null samples {t_dask:.2f} s vs serial "
          f"{t_serial:.2f} s -> overhead {1e3 * (t_dask - t_serial) / m:.3f} ms/sample "
          f"(samples are sent in batches); busy model {t_dask_busy:.2f} s "
          f"({t1 / t_dask_busy:.2f}x vs 1 worker)")

    from uqrotor.campaign import load_campaign, run_campaign

    camp = {
        "campaign": {"seed": 3, "output": "/tmp/uqrotor_bench_sb.nc", "chunk_size": 250},
        "model": {"name": "short_bearing"},
        "parameters": {
            "clearance": {"path": "radial_clearance", "distribution": "uniform",
                          "low": 9e-5, "high": 1.1e-4},
            "viscosity": {"distribution": "uniform", "low": 0.025, "high": 0.035}},
        "design": {"method": "mc", "samples": 1000},
    }
    for workers in (1, 2):
        c = load_campaign(camp, workers=workers)
        t = _time(lambda c=c: run_campaign(c, progress=False))
        print(f"short-bearing closed-form campaign, 1000 MC samples, {workers} worker(s): "
              f"{t:.2f} s (incl. statistics and the netCDF write)")
    if args.rotor:
        _bench_rotor(args.rotor)


def _bench_rotor(n: int) -> None:
    """Linear threshold of the paper-004 rig: N samples of clearance and viscosity."""
    from uqrotor.campaign import load_campaign, run_campaign

    for film in ("short", "finite"):
        camp = {
            "campaign": {"seed": 5, "output": f"/tmp/uqrotor_bench_rotor_{film}.nc",
                         "chunk_size": max(1, n // 4)},
            "model": {"name": "rotor", "config": {"bearing_model": film}},
            "parameters": {
                "clearance": {"path": "bearings.*.radial_clearance", "distribution": "uniform",
                              "low": 80e-6, "high": 100e-6},
                "viscosity": {"path": "bearings.*.viscosity", "distribution": "uniform",
                              "low": 0.018, "high": 0.022}},
            "design": {"method": "mc", "samples": n},
            "statistics": {"deterministic": False},
        }
        times = {}
        for workers in (1, 2):
            c = load_campaign(camp, workers=workers)
            times[workers] = _time(lambda c=c: run_campaign(c, progress=False))
        print(f"rotor model ({film} bearings), {n} samples: 1 worker {times[1]:.1f} s, "
              f"2 workers {times[2]:.1f} s ({times[1] / times[2]:.2f}x); 1000 samples "
              f"-> ~{1000 / n * times[2]:.0f} s with 2 workers")


if __name__ == "__main__":
    main()
