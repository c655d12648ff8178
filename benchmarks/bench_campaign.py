"""Campaign performance targets of issue 5 sec. 10 on the paper-004 rotor (not a test).

    PYTHONPATH=. python benchmarks/bench_campaign.py [--samples 1000] [--skip-finite]
        [--identity 6] [--profile 10] [--finite-samples 3]

All timings run with one BLAS thread per process (``threadpoolctl``; OpenBLAS would
otherwise use both cores in the serial run and hide the worker speed-up). Prints, with the
load average beside every timing (the machine has 2 cores shared with other
jobs; speed-ups are only meaningful when it is quiet):

1. ``solvers.modal`` before/after the performance work: time of ``stability_threshold`` on
   ``--identity`` samples with the modal.py of commit 9e6272e and with the current one, and the
   largest relative difference of threshold, whirl frequency, critical speeds and Campbell
   eigenvalues (target: 0, i.e. < 1e-9);
2. a cProfile of ``--profile`` samples of the ``"rotor"`` campaign model (short bearings);
3. the ``--samples`` Monte Carlo of the linear stability threshold (``"rotor"`` model,
   clearance U(80, 100) um and viscosity lognormal 10 %, short-bearing forces) through
   ``run_campaign`` with 1 and 2 loky workers (target <= 30 s; 2 workers >= 1.8x);
4. the same Monte Carlo with ``linear_method = "tabulated"`` (bearing coefficients from
   Sommerfeld-number tables, :class:`uqrotor.campaign.models.rotor.BearingTables`; exact scaling for
   this statically determinate, isothermal two-bearing rig) and the 14-point speed grid of
   ``data/campaigns/threshold_mc.toml``, with short films (target <= 30 s) and finite-length
   Reynolds films (target <= 2 min), after checking tabulated against full thresholds on
   ``--finite-samples`` samples;
5. the Dask overhead per sample (LocalCluster of 2 processes, null model).

Measured 2026-12-15 on the 2-core machine (quiet: 1-min load average 0.3-1.5), 1000 samples:

* ``stability_threshold`` per sample, modal.py of 9e6272e -> now: 139 -> 90 ms (1.55x),
  largest relative difference of every result 0 (bitwise equal), whirl labels equal;
* ``"rotor"`` model MC, full linearisation, short bearings: 89.6 s / 45.0 s, 1.99x;
* tabulated, short films: 39.6 s / 20.3 s, 1.95x (target 30 s met); thresholds within
  0.001 rpm of the full analysis, critical speeds within 1.3 rpm (14- vs 27-point grid);
* tabulated, finite films: 47.4 s / 26.5 s, 1.79x (each worker builds its own table; target
  2 min met); within 0.4 rpm of the full finite analysis (~4300 rpm), whose own cost is
  0.2 s/sample (~98 s on 2 workers);
* Dask LocalCluster (2 processes): 0.08-0.12 ms/sample overhead.
"""

from __future__ import annotations

import argparse
import cProfile
import importlib.util
import io
import math
import os
import pstats
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

ROOT = Path(__file__).resolve().parents[1]
RPM = math.pi / 30.0
BEFORE = "9e6272e"  # last commit before the modal.py performance work


def load() -> str:
    a, b, c = os.getloadavg()
    return f"load {a:.2f}/{b:.2f}/{c:.2f}"


def _old_modal():
    src = subprocess.run(["git", "-C", str(ROOT), "show", f"{BEFORE}:uqrotor/solvers/modal.py"],
                         capture_output=True, text=True, check=True).stdout
    path = Path(tempfile.mkdtemp()) / "modal_before.py"
    path.write_text(src)
    spec = importlib.util.spec_from_file_location("modal_before", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _rel(a, b) -> float:
    a, b = np.asarray(a), np.asarray(b)
    if a.size == 0:
        return 0.0
    both = np.isfinite(a) & np.isfinite(b)
    if not np.array_equal(np.isfinite(a), np.isfinite(b)):
        return float("inf")
    if not np.any(both):
        return 0.0
    return float(np.max(np.abs(a[both] - b[both]) / np.maximum(np.abs(a[both]), 1e-300)))


def _samples(n: int, seed: int = 11) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    return rng.uniform(80e-6, 100e-6, n), np.exp(rng.normal(math.log(0.02), 0.1, n))


def bench_identity(n: int) -> None:
    import uqrotor.solvers.modal as new
    from uqrotor.campaign.models.rotor import RotorModel

    old = _old_modal()
    model = RotorModel({"bearing_model": "short"})
    c, mu = _samples(n)
    t_old = t_new = 0.0
    worst = 0.0
    for ci, mi in zip(c, mu, strict=True):
        rig, _ = model.build({"bearings.*.radial_clearance": ci, "bearings.*.viscosity": mi})
        sp = np.linspace(*rig.speed_range, rig.n_speeds)
        t = time.perf_counter()
        a = old.stability_threshold(rig.system, sp, 4)
        t_old += time.perf_counter() - t
        t = time.perf_counter()
        b = new.stability_threshold(rig.system, sp, 4)
        t_new += time.perf_counter() - t
        worst = max(worst, _rel(a.threshold_speed, b.threshold_speed),
                    _rel(a.whirl_frequency, b.whirl_frequency),
                    _rel(a.critical_speeds, b.critical_speeds),
                    _rel(a.campbell.eigenvalues, b.campbell.eigenvalues))
        assert np.array_equal(a.campbell.whirl, b.campbell.whirl)
    print(f"[1] stability_threshold, {n} samples (27 speeds, short bearings): modal.py of "
          f"{BEFORE} {1e3 * t_old / n:.0f} ms/sample, now {1e3 * t_new / n:.0f} ms/sample "
          f"({t_old / t_new:.2f}x); max relative difference {worst:.1e}, whirl labels equal "
          f"({load()})", flush=True)


def bench_profile(n: int) -> None:
    from uqrotor.campaign.models.rotor import RotorModel

    model = RotorModel({"bearing_model": "short"})
    c, mu = _samples(n, 3)
    rng = np.random.default_rng(0)
    model.evaluate({}, rng)
    prof = cProfile.Profile()
    t = time.perf_counter()
    prof.enable()
    for ci, mi in zip(c, mu, strict=True):
        model.evaluate({"bearings.*.radial_clearance": ci, "bearings.*.viscosity": mi}, rng)
    prof.disable()
    dt = (time.perf_counter() - t) / n
    s = io.StringIO()
    pstats.Stats(prof, stream=s).sort_stats("tottime").print_stats(10)
    lines = [ln for ln in s.getvalue().splitlines() if ln.strip()][-11:]
    print(f"[2] 'rotor' model sample (short bearings): {1e3 * dt:.0f} ms under cProfile "
          f"({load()}); top functions by own time:")
    print("\n".join("    " + ln for ln in lines), flush=True)


def _rotor_campaign(n: int, film: str, out: str, tabulated: bool = False) -> dict:
    config = {"bearing_model": film}
    if tabulated:  # as data/campaigns/threshold_mc.toml
        config.update(linear_method="tabulated",
                      speed={"range_rpm": [500.0, 7000.0], "n_points": 14,
                             "operating_rpm": 3000.0})
    return {
        "campaign": {"seed": 5, "output": out, "chunk_size": max(1, n // 8)},
        "model": {"name": "rotor", "config": config},
        "parameters": {
            "clearance": {"path": "bearings.*.radial_clearance", "distribution": "uniform",
                          "low": 80e-6, "high": 100e-6, "units": "m"},
            "viscosity": {"path": "bearings.*.viscosity", "distribution": "lognormal",
                          "mu_log": math.log(0.02), "sigma_log": 0.1, "units": "Pa s"}},
        "design": {"method": "mc", "samples": n},
        "statistics": {"deterministic": False},
    }


def bench_mc(n: int, film: str = "short", tabulated: bool = False) -> None:
    import uqrotor.campaign.models.rotor  # noqa: F401
    from uqrotor.campaign import load_campaign, run_campaign

    tag = "[4]" if tabulated else "[3]"
    what = f"{film} bearings" + (", tabulated (linear_method)" if tabulated else "")
    times = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            c = load_campaign(_rotor_campaign(n, film, f"{tmp}/mc.nc", tabulated),
                              workers=workers)
            before = load()
            t = time.perf_counter()
            with threadpool_limits(1):  # 1 BLAS thread per process (loky workers: 1 each)
                ds = run_campaign(c, progress=False)
            times[workers] = time.perf_counter() - t
            ok = int(np.sum(ds["status"].values == 0))
        print(f"{tag} 'rotor' model MC, {n} samples, {what}, {workers} worker(s): "
              f"{times[workers]:.1f} s ({1e3 * times[workers] / n:.0f} ms/sample wall, "
              f"{ok} ok; {before} before, {load()} after)", flush=True)
    target = 120 if film == "finite" else 30
    print(f"    speed-up 2 workers / 1: {times[1] / times[2]:.2f}x (target >= 1.8); "
          f"target <= {target} s for 1000 samples", flush=True)


# --------------------------------------------------------------------------------------------
# tabulated bearings (Sommerfeld-number tables, uqrotor.campaign.models.rotor.BearingTables)
# --------------------------------------------------------------------------------------------
def bench_tabulated_accuracy(film: str, n: int) -> None:
    """Tabulated minus full threshold on ``n`` samples, and the full model's cost."""
    from uqrotor.campaign.models.rotor import RotorModel

    full = RotorModel({"bearing_model": film})
    tab = RotorModel({"bearing_model": film, "linear_method": "tabulated"})
    c, mu = _samples(max(n, 1), 7)
    diffs, t_full = [], 0.0
    for ci, mi in zip(c, mu, strict=True):
        o = {"bearings.*.radial_clearance": ci, "bearings.*.viscosity": mi}
        t = time.perf_counter()
        a = full.evaluate(o, np.random.default_rng(0))["threshold_speed_rpm"]
        t_full += time.perf_counter() - t
        diffs.append(tab.evaluate(o, np.random.default_rng(0))["threshold_speed_rpm"] - a)
    per = t_full / len(diffs)
    print(f"[4] {film}: tabulated minus full threshold on {len(diffs)} samples: "
          f"{', '.join(f'{d:+.3f}' for d in diffs)} rpm; full '{film}' model {per:.2f} "
          f"s/sample ({load()}) -> 1000 samples ~{1000 * per / 2:.0f} s on 2 workers",
          flush=True)


class _Null:
    def evaluate(self, params, rng):
        return {"y": params["x"]}


def bench_dask(m: int = 2000) -> None:
    from distributed import Client, LocalCluster

    from uqrotor.uq.runner import run_samples

    inputs = {"x": np.linspace(0.0, 1.0, m)}
    t = time.perf_counter()
    run_samples(_Null(), inputs, seed_entropy=1, chunk_size=500, progress=False)
    t_serial = time.perf_counter() - t
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        run_samples(_Null(), {"x": [0.0, 1.0]}, seed_entropy=1, scheduler=client,
                    progress=False)
        t = time.perf_counter()
        run_samples(_Null(), inputs, seed_entropy=1, chunk_size=500, scheduler=client,
                    progress=False)
        t_dask = time.perf_counter() - t
    print(f"[5] Dask LocalCluster (2 processes), {m} null samples: {t_dask:.2f} s vs serial "
          f"{t_serial:.2f} s -> overhead {1e3 * (t_dask - t_serial) / m:.3f} ms/sample "
          f"({load()})", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=1000)
    ap.add_argument("--identity", type=int, default=6)
    ap.add_argument("--profile", type=int, default=10)
    ap.add_argument("--finite-samples", type=int, default=3)
    ap.add_argument("--skip-finite", action="store_true")
    ap.add_argument("--skip-dask", action="store_true")
    args = ap.parse_args()
    print(f"uqrotor campaign benchmark, {os.cpu_count()} cpus, python {sys.version.split()[0]}, "
          f"{load()}", flush=True)
    if args.identity:
        bench_identity(args.identity)
    if args.profile:
        bench_profile(args.profile)
    if args.samples:
        bench_mc(args.samples, "short")
        bench_tabulated_accuracy("short", args.finite_samples)
        bench_mc(args.samples, "short", tabulated=True)
    if not args.skip_finite:
        bench_tabulated_accuracy("finite", args.finite_samples)
        if args.samples:
            bench_mc(args.samples, "finite", tabulated=True)
    if not args.skip_dask:
        bench_dask()


if __name__ == "__main__":
    main()
