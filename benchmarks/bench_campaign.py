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
4. finite-length isothermal bearings: (a) the ``"rotor"`` model with ``bearing_model =
   "finite"`` on ``--finite-samples`` samples, extrapolated to 1000; (b) coefficients on a
   speed grid: the finite bearing's dimensionless coefficients ``K c / W`` and
   ``C c omega / W`` tabulated once against the Sommerfeld number (exact scaling for a rigid,
   aligned, isothermal film with ambient supply pressure under a fixed load direction), the
   bearing loads from statics (the two-bearing rotor is statically determinate), then per
   sample only interpolation and eigenvalues; its threshold against the full finite model,
   and 1000 samples with 1 and 2 workers (target <= 2 min); the same tabulation of the
   short-bearing film (target <= 30 s);
5. the Dask overhead per sample (LocalCluster of 2 processes, null model).

Measured 2026-12-15 on the 2-core machine (other engineers' jobs running; 1-min load
average at the start of the 1-worker / 2-worker run in brackets), 1000 samples:

* ``stability_threshold`` per sample, modal.py of 9e6272e -> now: 138 -> 89 ms (1.54x),
  largest relative difference of every result 0 (bitwise equal), whirl labels equal;
* ``"rotor"`` model MC, short bearings: 91.4 s / 47.3 s, 1.93x (load 1.3 / 1.1); target
  <= 30 s NOT met (eigenvalues ~45 %, Newton equilibria ~50 % of a sample);
* ``"rotor"`` model, finite bearings: 0.21 s/sample (load 1.5), i.e. ~210 s / ~110 s by
  extrapolation (not run at 1000);
* Sommerfeld-tabulated short film: 38.0 s / 20.7 s, 1.83x (load 2.3 / 1.7), target met;
  threshold equal to the full short model within 0.01 rpm;
* Sommerfeld-tabulated finite film: 36.5 s / 20.3 s, 1.80x (load 1.5 / 1.3), target met
  (+0.1 s for the 40-point table); within 0.06-1.7 rpm of the full finite model (~4250 rpm);
* Dask LocalCluster (2 processes): 0.08 ms/sample overhead (0.17 ms at load 2.7).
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
    from uqrotor.rotor_model import RotorModel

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
    from uqrotor.rotor_model import RotorModel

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


def _rotor_campaign(n: int, film: str, out: str) -> dict:
    return {
        "campaign": {"seed": 5, "output": out, "chunk_size": max(1, n // 8)},
        "model": {"name": "rotor", "config": {"bearing_model": film}},
        "parameters": {
            "clearance": {"path": "bearings.*.radial_clearance", "distribution": "uniform",
                          "low": 80e-6, "high": 100e-6, "units": "m"},
            "viscosity": {"path": "bearings.*.viscosity", "distribution": "lognormal",
                          "mu_log": math.log(0.02), "sigma_log": 0.1, "units": "Pa s"}},
        "design": {"method": "mc", "samples": n},
        "statistics": {"deterministic": False},
    }


def bench_mc_short(n: int) -> None:
    import uqrotor.rotor_model  # noqa: F401
    from uqrotor.campaign import load_campaign, run_campaign

    times = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            c = load_campaign(_rotor_campaign(n, "short", f"{tmp}/mc.nc"), workers=workers)
            before = load()
            t = time.perf_counter()
            with threadpool_limits(1):  # 1 BLAS thread per process (loky workers: 1 each)
                ds = run_campaign(c, progress=False)
            times[workers] = time.perf_counter() - t
            ok = int(np.sum(ds["status"].values == 0))
        print(f"[3] 'rotor' model MC, {n} samples, short bearings, {workers} worker(s): "
              f"{times[workers]:.1f} s ({1e3 * times[workers] / n:.0f} ms/sample wall, "
              f"{ok} ok; {before} before, {load()} after)", flush=True)
    print(f"    speed-up 2 workers / 1: {times[1] / times[2]:.2f}x (target >= 1.8); "
          f"target <= 30 s for 1000 samples", flush=True)


# --------------------------------------------------------------------------------------------
# finite bearings, coefficients tabulated against the Sommerfeld number
# --------------------------------------------------------------------------------------------
def _sommerfeld(mu, omega, length, diameter, clearance, load):
    return mu * omega / (2 * math.pi) * length * diameter / load * (0.5 * diameter
                                                                   / clearance) ** 2


class TabulatedThreshold:
    """Linear threshold of the paper-004 rig with finite-bearing coefficients interpolated
    (cubic in ln S) from one table; parameters ``clearance`` (m) and ``viscosity`` (Pa s)
    of both bearings. Picklable (loky/Dask workers)."""

    def __init__(self, rig, n_table: int = 40):
        from scipy.interpolate import CubicSpline

        from uqrotor.solvers.equilibrium import solve_equilibrium

        system = rig.system
        self.system = system
        self.speeds = np.linspace(*rig.speed_range, rig.n_speeds)
        self.m = system.mass_matrix()
        self.k = system.stiffness_matrix()
        self.c = system.damping_matrix()
        self.g = system.gyroscopic_matrix()
        eq = solve_equilibrium(system, 3000 * RPM)
        self.loads = np.hypot(eq.bearing_force[:, 0], eq.bearing_force[:, 1])  # N, statics
        b = system.bearings[0].bearing
        geo = b.geometry
        self.length, self.diameter = geo.length, geo.diameter
        self.c0, self.mu0 = geo.radial_clearance, float(np.mean(b.problem.viscosity))
        w0 = float(self.loads[0])
        s_of = lambda w: _sommerfeld(self.mu0, w, self.length, self.diameter,  # noqa: E731
                                     self.c0, w0)
        # speeds giving S from 0.5 S(500 rpm) to 2 S(7000 rpm) at the nominal bearing
        omegas = np.geomspace(250 * RPM, 14000 * RPM, n_table)
        s, kk, cc = [], [], []
        t = time.perf_counter()
        for w in omegas:
            op = b.equilibrium((0.0, -w0), w)
            s.append(s_of(w))
            kk.append(np.asarray(op.stiffness) * self.c0 / w0)
            cc.append(np.asarray(op.damping) * self.c0 * w / w0)
        self.table_time = time.perf_counter() - t
        ls = np.log(s)
        self.kbar = CubicSpline(ls, np.array(kk).reshape(len(s), 4), axis=0)
        self.cbar = CubicSpline(ls, np.array(cc).reshape(len(s), 4), axis=0)
        self.s_range = (s[0], s[-1])

    def max_real(self, w: float, clearance: float, viscosity: float) -> float:
        import scipy.linalg

        ks, cs = [], []
        for load in self.loads:
            ls = math.log(_sommerfeld(viscosity, w, self.length, self.diameter, clearance,
                                      load))
            ks.append(self.kbar(ls).reshape(2, 2) * load / clearance)
            cs.append(self.cbar(ls).reshape(2, 2) * load / (clearance * w))
        kt = self.k + self.system.scatter_bearing_matrices(ks)
        ct = self.c + w * self.g + self.system.scatter_bearing_matrices(cs)
        n = self.m.shape[0]
        a = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-np.linalg.solve(self.m, kt), -np.linalg.solve(self.m, ct)]])
        return float(np.max(scipy.linalg.eigvals(a, check_finite=False).real))

    def threshold(self, clearance: float, viscosity: float) -> float:
        from scipy.optimize import brentq

        prev = None
        for w in self.speeds:
            mr = self.max_real(w, clearance, viscosity)
            if mr > 0:
                if prev is None:
                    return float("nan")
                return brentq(self.max_real, prev, w, args=(clearance, viscosity),
                              xtol=1e-6 * w, rtol=1e-6)
            prev = w
        return float("nan")

    def evaluate(self, params, rng):
        thr = self.threshold(params["clearance"], params["viscosity"])
        return {"threshold_speed_rpm": thr / RPM}


def bench_finite(n_full: int, n: int) -> None:
    import uqrotor.rotor_model  # noqa: F401
    from uqrotor.rotor_model import RotorModel

    model = RotorModel({"bearing_model": "finite"})
    c, mu = _samples(max(n_full, 1), 7)
    full = []
    t = time.perf_counter()
    for ci, mi in zip(c, mu, strict=True):
        full.append(model.evaluate({"bearings.*.radial_clearance": ci,
                                    "bearings.*.viscosity": mi},
                                   np.random.default_rng(0))["threshold_speed_rpm"])
    per = (time.perf_counter() - t) / len(full)
    print(f"[4a] 'rotor' model, finite bearings: {per:.2f} s/sample ({load()}) -> 1000 "
          f"samples ~{1000 * per / 60:.0f} min on 1 core, ~{1000 * per / 120:.0f} min on 2",
          flush=True)
    bench_tabulated("finite", n, c, mu, full)


def bench_tabulated(film: str, n: int, c=None, mu=None, reference=None) -> None:
    """Sommerfeld-tabulated threshold MC (``film`` bearings), checked against the full model
    on the samples ``c``, ``mu`` (thresholds ``reference`` rpm, computed here if None)."""
    from uqrotor.physics.rotor.rig import load_rig
    from uqrotor.rotor_model import RotorModel, with_bearing_model
    from uqrotor.uq.runner import run_samples

    if c is None:
        c, mu = _samples(3, 7)
    if reference is None:
        model = RotorModel({"bearing_model": film})
        reference = [model.evaluate({"bearings.*.radial_clearance": ci,
                                     "bearings.*.viscosity": mi},
                                    np.random.default_rng(0))["threshold_speed_rpm"]
                     for ci, mi in zip(c, mu, strict=True)]
    rig = with_bearing_model(load_rig(ROOT / "data/rigs/pietkiewicz2017_jeffcott.toml"), film)
    tab = TabulatedThreshold(rig)
    diffs = [tab.threshold(ci, mi) / RPM - f for ci, mi, f in zip(c, mu, reference,
                                                                   strict=True)]
    print(f"[4b] {film}: table of {len(tab.kbar.x)} bearing equilibria (S "
          f"{tab.s_range[0]:.3g}-{tab.s_range[1]:.3g}) in {tab.table_time:.1f} s; tabulated "
          f"threshold minus the full '{film}' rotor model on {len(reference)} samples: "
          f"{', '.join(f'{d:+.2f}' for d in diffs)} rpm (of ~{np.mean(reference):.0f})",
          flush=True)
    cs, mus = _samples(n, 13)
    inputs = {"clearance": cs, "viscosity": mus}
    times = {}
    for workers in (1, 2):
        before = load()
        t = time.perf_counter()
        with threadpool_limits(1):
            ds = run_samples(tab, inputs, seed_entropy=1, workers=workers,
                             chunk_size=max(1, n // 8), progress=False)
        times[workers] = time.perf_counter() - t
        thr = ds["threshold_speed_rpm"].values
        print(f"[4b] {film}: tabulated threshold MC, {n} samples, {workers} worker(s): "
              f"{times[workers]:.1f} s (mean {np.nanmean(thr):.0f} rpm, sd "
              f"{np.nanstd(thr):.0f}; {before} before, {load()} after)", flush=True)
    target = 120 if film == "finite" else 30
    print(f"    speed-up {times[1] / times[2]:.2f}x; target <= {target} s for 1000 samples "
          f"(+ {tab.table_time:.1f} s table, once)", flush=True)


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
        bench_mc_short(args.samples)
    if args.samples:
        bench_tabulated("short", args.samples)
    if not args.skip_finite:
        bench_finite(args.finite_samples, args.samples)
    if not args.skip_dask:
        bench_dask()


if __name__ == "__main__":
    main()
