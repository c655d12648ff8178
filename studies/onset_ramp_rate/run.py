"""Ramp-rate study: does the nonlinear run-up onset converge to the linear threshold as the
ramp slows (issue 10 sec. 2)? Both bundled rigs, short-bearing film.

For each rig: linear ramps at decreasing angular acceleration with three protocols

* ``seeded``: deterministic unbalance force + the stated seeding perturbation (a broadband
  force at the journals, RMS 1e-3 of the rotor weight per bearing, held 1 ms;
  docs/design/onset.md), the default of every run;
* ``bare``: deterministic, no perturbation (seeded by the start transient and round-off
  only: the protocol of the runs before issue 10);
* ``k1``: the k-1 random load of paper 004 on top of the same seeding (one realisation);

and stepped profiles (paper 004's quasi-static procedure) with increasing dwell, seeded.
Every run starts from the static equilibrium at its first speed; the onset is detected on the
bearing-1 journal orbit (``uqrotor.analysis.onset``, default window).

    PYTHONPATH=. python studies/onset_ramp_rate/run.py [--workers 2] [--only NAME ...]
    PYTHONPATH=. python studies/onset_ramp_rate/run.py --plot       # figure + results.json

Each case is cached in ``results/cases/<name>.json`` (delete to recompute); the bearing-1
journal record in ``results/records/<name>.npz`` (float32, not committed) lets
``--reanalyse`` redo the detection.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
RPM = math.pi / 30
RIGS = {"jeffcott": "data/rigs/pietkiewicz2017_jeffcott.toml",
        "laval": "data/rigs/decastro2008_laval.toml"}
#: integrator settings per rig: the paper-002 rig's Rayleigh beta K term limits RK4 to
#: ~2e-6 s, so HHT at 5e-5 s (as its study and tests)
INTEGRATION = {"jeffcott": {}, "laval": {"integrator": "hht", "time_step": 5e-5}}


def cases() -> dict[str, dict]:
    """name -> case (rig, protocol, profile parameters)."""
    out = {}
    # (acceleration rad/s^2, start rpm, stop rpm, protocols)
    ramps = {"jeffcott": [(52.0, 4000, 6000, ("seeded", "bare", "k1")),
                          (25.0, 4000, 6000, ("seeded",)),
                          (12.0, 4000, 5500, ("seeded", "bare", "k1")),
                          (6.0, 4000, 5500, ("seeded",))],
             "laval": [(40.0, 2300, 3500, ("seeded",)),
                       (10.0, 2300, 3200, ("seeded", "bare", "k1")),
                       (2.5, 2300, 3000, ("seeded",)),
                       (0.625, 2300, 2800, ("seeded", "bare", "k1"))]}
    # (step rpm, [(dwell s, start rpm, stop rpm)])
    steps = {"jeffcott": (50.0, [(0.25, 4300, 5000), (0.5, 4300, 5000), (1.0, 4400, 4900),
                                 (2.0, 4400, 4900)]),
             "laval": (25.0, [(1.0, 2450, 2800), (2.0, 2450, 2800)])}
    for rig, items in ramps.items():
        for accel, lo, hi, protocols in items:
            for proto in protocols:
                out[f"{rig}_ramp_{proto}_{accel:g}"] = {
                    "rig": rig, "protocol": proto, "profile": "ramp", "acceleration": accel,
                    "speed_start_rpm": lo, "speed_stop_rpm": hi}
    for rig, (step, items) in steps.items():
        for dwell, lo, hi in items:
            out[f"{rig}_steps_seeded_{dwell:g}"] = {
                "rig": rig, "protocol": "seeded", "profile": "steps", "step_rpm": step,
                "dwell_s": dwell, "speed_start_rpm": lo, "speed_stop_rpm": hi}
    return out


def _record(ds) -> dict:
    """Bearing-1 journal orbit (float32) and speed of a run, for re-analysis."""
    jp = ds["journal_position"].sel(bearing="bearing1")
    return {"time": ds["time"].values, "speed": ds["speed"].values,
            "x": jp.sel(direction="x").values.astype(np.float32),
            "y": jp.sel(direction="y").values.astype(np.float32)}


def _summary_of(rec: dict, rig) -> dict:
    """Onset summary of a record (the detector of uqrotor.analysis.onset, default window)."""
    import xarray as xr

    from uqrotor.solvers.rig_runs import onset_summary, rigid_support_frequency

    jp = np.stack([rec["x"], rec["y"]], axis=-1).astype(float)[:, None, :]
    ds = xr.Dataset({"journal_position": (("time", "bearing", "direction"), jp),
                     "speed": ("time", rec["speed"])},
                    coords={"time": rec["time"], "bearing": ["bearing1"],
                            "direction": ["x", "y"]})
    summary, _ = onset_summary(ds, "bearing1", natural_frequency=rigid_support_frequency(rig))
    return summary


def run_case(name: str, case: dict, reanalyse: bool = False) -> dict:
    """Simulate one case and return its onset summary (cached in ``results/cases``; the
    journal record in ``results/records``, not committed, lets ``--reanalyse`` redo the
    detection without the simulation)."""
    from uqrotor.physics.rotor.rig import load_rig
    from uqrotor.solvers.rig_runs import simulate_rig

    path = HERE / "results" / "cases" / f"{name}.json"
    rec_path = HERE / "results" / "records" / f"{name}.npz"
    if path.exists():
        res = json.loads(path.read_text())
        if reanalyse and rec_path.exists():
            rec = dict(np.load(rec_path))
            res.update(_summary_of(rec, load_rig(ROOT / RIGS[case["rig"]])))
            path.write_text(json.dumps(res, indent=1))
        return res
    rig = load_rig(ROOT / RIGS[case["rig"]])
    w0, w1 = case["speed_start_rpm"] * RPM, case["speed_stop_rpm"] * RPM
    kw = dict(INTEGRATION[case["rig"]])
    kw["k1"] = case["protocol"] == "k1"
    kw["perturbation"] = 0.0 if case["protocol"] == "bare" else 1e-3
    if case["profile"] == "ramp":
        kw["duration"] = (w1 - w0) / case["acceleration"]
    else:
        kw.update(profile="steps", step=case["step_rpm"] * RPM, dwell=case["dwell_s"])
    t = time.perf_counter()
    out = simulate_rig(rig, speed_start=w0, speed_stop=w1, seed=1, **kw)
    rec = _record(out.dataset)
    rec_path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(rec_path, **rec)
    summary = _summary_of(rec, rig)
    res = {**case, **summary, "status": out.status, "n_steps": out.n_steps,
           "simulated_s": float(out.dataset["time"].values[-1]),
           "cpu_s": time.perf_counter() - t, **{k: v for k, v in out.protocol.items()
                                                  if k != "perturbation_where"}}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(res, indent=1))
    return res


def thresholds() -> dict[str, float]:
    """Linear threshold of each rig (short bearings), rpm."""
    from uqrotor.physics.rotor.rig import load_rig
    from uqrotor.solvers.rig_runs import linear_threshold

    out = {}
    for rig, (lo, hi) in {"jeffcott": (4000, 5000), "laval": (2300, 2800)}.items():
        st = linear_threshold(load_rig(ROOT / RIGS[rig]), np.linspace(lo, hi, 11) * RPM)
        out[rig] = float(st.threshold_speed_rpm)
    return out


def _fit(x: np.ndarray, y: np.ndarray, thr: float) -> dict:
    """Least squares ``onset = a + b x`` (x = sqrt(acceleration) or 1/dwell) and the
    intercept's distance from the linear threshold."""
    ok = np.isfinite(y)
    if ok.sum() < 3:
        return {}
    b, a = np.polyfit(x[ok], y[ok], 1)
    return {"intercept_rpm": float(a), "slope": float(b),
            "intercept_minus_threshold_rpm": float(a - thr), "n": int(ok.sum())}


def summarise(results: dict[str, dict], thr: dict[str, float]) -> dict:
    """Tables per rig and protocol, and the extrapolation to a vanishing ramp rate."""
    out = {"threshold_rpm": thr, "series": {}, "extrapolation": {}}
    for rig in RIGS:
        for proto in ("seeded", "bare", "k1"):
            rows = sorted((r for r in results.values() if r["rig"] == rig
                           and r["profile"] == "ramp" and r["protocol"] == proto),
                          key=lambda r: -r["acceleration"])
            key = f"{rig}_ramp_{proto}"
            out["series"][key] = [{"acceleration_rad_s2": r["acceleration"],
                                   "onset_rpm": r["onset_speed_rpm"],
                                   "classification": r["classification"],
                                   "growth_rate_1_s": r["onset_growth_rate_1_s"],
                                   "cpu_s": r["cpu_s"]} for r in rows]
            a = np.array([r["acceleration"] for r in rows])
            y = np.array([np.nan if r["onset_speed_rpm"] is None else r["onset_speed_rpm"]
                          for r in rows], dtype=float)
            out["extrapolation"][key] = _fit(np.sqrt(a), y, thr[rig])
        rows = sorted((r for r in results.values() if r["rig"] == rig
                       and r["profile"] == "steps"), key=lambda r: r["dwell_s"])
        key = f"{rig}_steps_seeded"
        out["series"][key] = [{"dwell_s": r["dwell_s"], "step_rpm": r["step_rpm"],
                               "onset_rpm": r["onset_speed_rpm"],
                               "classification": r["classification"],
                               "growth_rate_1_s": r["onset_growth_rate_1_s"],
                               "cpu_s": r["cpu_s"]} for r in rows]
        d = np.array([r["dwell_s"] for r in rows])
        y = np.array([np.nan if r["onset_speed_rpm"] is None else r["onset_speed_rpm"]
                      for r in rows], dtype=float)
        out["extrapolation"][key] = _fit(1.0 / d, y, thr[rig])
    out["cpu_s_total"] = float(sum(r["cpu_s"] for r in results.values()))
    return out


def plot(summary: dict) -> None:
    """figures/onset_vs_ramp_rate.png: onset minus threshold against the acceleration (ramps)
    and against the dwell (steps), both rigs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    style = {"seeded": ("o-", "seeded (1e-3 W, default)"), "bare": ("s--", "no perturbation"),
             "k1": ("^:", "k-1 load + seeding")}
    for col, rig in enumerate(RIGS):
        thr = summary["threshold_rpm"][rig]
        ax = axes[0, col]
        a = [1.0]
        for proto, (fmt, label) in style.items():
            rows = summary["series"][f"{rig}_ramp_{proto}"]
            if not rows:
                continue
            a = [r["acceleration_rad_s2"] for r in rows]
            y = [np.nan if r["onset_rpm"] is None else r["onset_rpm"] - thr for r in rows]
            ax.plot(a, y, fmt, label=label)
        fit = summary["extrapolation"].get(f"{rig}_ramp_seeded", {})
        if fit:
            aa = np.geomspace(min(a) / 4, max(a), 50)
            ax.plot(aa, fit["intercept_rpm"] + fit["slope"] * np.sqrt(aa) - thr, color="0.6",
                    lw=0.8, label="seeded fit a + b sqrt(accel)")
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("ramp acceleration, rad/s$^2$")
        ax.set_ylabel("onset - linear threshold, rpm")
        ax.set_title(f"{rig}: linear threshold {thr:.0f} rpm (short film)")
        ax.legend(fontsize=8)
        ax = axes[1, col]
        rows = summary["series"][f"{rig}_steps_seeded"]
        if not rows:
            continue
        d = [r["dwell_s"] for r in rows]
        y = [np.nan if r["onset_rpm"] is None else r["onset_rpm"] - thr for r in rows]
        ax.plot(d, y, "o-", label=f"steps of {rows[0]['step_rpm']:g} rpm, seeded")
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("dwell per speed step, s")
        ax.set_ylabel("onset - linear threshold, rpm")
        ax.legend(fontsize=8)
    fig.tight_layout()
    (HERE / "figures").mkdir(exist_ok=True)
    fig.savefig(HERE / "figures" / "onset_vs_ramp_rate.png", dpi=120)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--only", nargs="*", default=None, help="case names (default all)")
    ap.add_argument("--plot", action="store_true", help="only summarise cached cases")
    ap.add_argument("--reanalyse", action="store_true",
                    help="redo the onset detection of cached cases from their records")
    args = ap.parse_args()
    todo = cases()
    if args.only:
        todo = {k: v for k, v in todo.items() if k in args.only}
    if not args.plot:
        from joblib import Parallel, delayed

        # longest first, so two workers finish together
        def cost(k: str) -> float:  # simulated seconds, longest first
            c = todo[k]
            span = (c["speed_stop_rpm"] - c["speed_start_rpm"])
            if c["profile"] == "ramp":
                return span * RPM / c["acceleration"]
            return (span / c["step_rpm"] + 1) * c["dwell_s"]

        order = sorted(todo, key=lambda k: -cost(k))
        t = time.perf_counter()
        Parallel(n_jobs=args.workers, verbose=5)(delayed(run_case)(k, todo[k]) for k in order)
        print(f"{len(order)} cases in {time.perf_counter() - t:.0f} s wall")
    results = {k: run_case(k, v, args.reanalyse) for k, v in cases().items()
               if (HERE / "results" / "cases" / f"{k}.json").exists()}
    summary = summarise(results, thresholds())
    (HERE / "results.json").write_text(json.dumps(summary, indent=1))
    plot(summary)
    for key, fit in summary["extrapolation"].items():
        print(key, fit)


if __name__ == "__main__":
    main()
