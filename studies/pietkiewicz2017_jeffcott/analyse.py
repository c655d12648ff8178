"""Figures and numbers of the paper 004 study from ``results/*.nc`` (run ``run.py`` first).

Writes ``figures/*.png`` and ``results.json`` next to this file:

* ``campbell.png``: Campbell diagrams (short and finite-length film) with the threshold;
* ``amplitude_vs_speed.png``: disc orbit size vs speed for every run-up, linear thresholds
  and the paper's landmarks (whirl build-up 4775 rpm, 50 Hz self-excited motion from
  ~5400 rpm, chaotic whip above 6000 rpm);
* ``subsynchronous.png``: frequency of the largest sub-synchronous peak vs speed, with 0.5X
  and the natural frequency, coloured by the whirl / whip label of the onset detector;
* ``waterfall_{det,k1}.png``: journal waterfalls of the short-bearing run-ups;
* ``orbits_spectra.png``: journal orbits and full spectra below the onset, in whirl and in
  whip, deterministic vs k-1.

    PYTHONPATH=. python studies/pietkiewicz2017_jeffcott/analyse.py
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from uqrotor.analysis.orbits import track_orbit_size  # noqa: E402
from uqrotor.physics.rotor.rig import load_rig  # noqa: E402
from uqrotor.plotting.response import plot_orbit, plot_spectrum, plot_waterfall  # noqa: E402
from uqrotor.plotting.rotor import plot_campbell  # noqa: E402
from uqrotor.solvers.rig_runs import onset_summary, rigid_support_frequency  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
RESULTS = HERE / "results"
FIGURES = HERE / "figures"
RIG = ROOT / "data" / "rigs" / "pietkiewicz2017_jeffcott.toml"
DISC_NODE = 5  # z = 0.7 m
PAPER = {"whirl_build_up_rpm": 4775.0, "self_excited_50hz_from_rpm": 5400.0,
         "chaotic_whip_above_rpm": 6000.0, "whip_frequency_hz": 50.0}
RUNS = {"short_det": "short, deterministic", "short_k1": "short, k-1",
        "finite_k1": "finite-length, k-1"}
WINDOW = 0.2  # s, onset / orbit-size window (>= 8 periods of 0.5X at 1000 rpm)


def _open(name: str):
    path = RESULTS / f"{name}.nc"
    return xr.load_dataset(path) if path.exists() else None


def _time_at(ds, rpm: float) -> float:
    return float(np.interp(rpm, ds["speed_rpm"].values, ds["time"].values))


def main() -> None:
    FIGURES.mkdir(exist_ok=True)
    f_n = rigid_support_frequency(load_rig(RIG))
    out = {"paper": PAPER, "natural_frequency_pinned_hz": f_n, "linear": {}, "runup": {}}

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, label in zip(axes, ("short", "finite"), strict=True):
        ds = _open(f"linear_{label}")
        if ds is None:
            continue
        plot_campbell(ds, ax=ax, orders=(1.0, 0.5))
        ax.set_title(f"Campbell, {label} bearing model")
        out["linear"][label] = {"threshold_speed_rpm": float(ds.attrs["threshold_speed_rpm"]),
                                "whirl_frequency_hz": float(ds.attrs["whirl_frequency_hz"]),
                                "critical_speeds_rpm": [float(v) for v in np.atleast_1d(
                                    ds.attrs["critical_speeds_rpm"])]}
    fig.tight_layout()
    fig.savefig(FIGURES / "campbell.png", dpi=120)
    plt.close(fig)

    runs = {k: _open(f"runup_{k}") for k in RUNS}
    runs = {k: v for k, v in runs.items() if v is not None}
    onsets = {}
    for k, ds in runs.items():
        summary, o = onset_summary(ds, "bearing1", natural_frequency=f_n,
                                   window_duration=WINDOW)
        onsets[k] = o
        track = track_orbit_size(ds["time"].values,
                                 ds["displacement"].sel(node=DISC_NODE, direction="x").values,
                                 ds["displacement"].sel(node=DISC_NODE, direction="y").values,
                                 ds["speed"].values, window_duration=WINDOW)
        grown = o.unstable & (o.label == "whip")
        f_whip = o.subsynchronous_frequency[grown]
        out["runup"][k] = {
            **summary,
            "speed_range_rpm": [float(ds["speed_rpm"][0]), float(ds["speed_rpm"][-1])],
            "duration_s": float(ds["time"][-1]),
            "whip_frequency_hz_range": ([float(f_whip.min()), float(f_whip.max())]
                                        if f_whip.size else None),
            "max_disc_orbit_um": float(track.size.max() * 1e6),
            "max_eccentricity_ratio": float(ds["eccentricity_ratio"].max()),
            "status": int(ds.attrs["status"]),
        }
        out["runup"][k]["_track"] = (track.speed_rpm, track.size)

    # amplitude vs speed
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for k in runs:
        rpm, size = out["runup"][k].pop("_track")
        ax.plot(rpm, size * 1e6, label=RUNS[k], lw=1.2)
    styles = {"short": ("k", ":"), "finite": ("g", ":")}
    for label, v in out["linear"].items():
        c, ls = styles[label]
        ax.axvline(v["threshold_speed_rpm"], color=c, ls=ls,
                   label=f"linear threshold, {label} ({v['threshold_speed_rpm']:.0f} rpm)")
    for rpm, txt in ((PAPER["whirl_build_up_rpm"], "paper: whirl build-up"),
                     (PAPER["self_excited_50hz_from_rpm"], "paper: 50 Hz self-excited"),
                     (PAPER["chaotic_whip_above_rpm"], "paper: chaotic")):
        ax.axvline(rpm, color="r", ls="--", lw=0.8)
        ax.text(rpm, ax.get_ylim()[1] * 0.97, txt, rotation=90, va="top", ha="right",
                fontsize=7, color="r")
    ax.set_xlabel("speed (rpm)")
    ax.set_ylabel("disc orbit size (um)")
    ax.set_title("Paper 004 Jeffcott rotor: run-up, disc orbit size (window 0.2 s)")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(FIGURES / "amplitude_vs_speed.png", dpi=120)
    plt.close(fig)

    # sub-synchronous frequency vs speed
    fig, ax = plt.subplots(figsize=(9, 4.5))
    marks = {"none": "x", "whirl": "o", "whip": "s"}
    for i, (k, o) in enumerate(onsets.items()):
        rpm = o.speed * 30 / math.pi
        for lab, m in marks.items():
            sel = o.unstable & (o.label == lab) if lab != "none" else ~o.unstable
            ax.plot(rpm[sel], o.subsynchronous_frequency[sel], m, ms=3, color=f"C{i}",
                    alpha=0.35 if lab == "none" else 0.9,
                    label=f"{RUNS[k]}: {lab}" if lab != "none" else None)
    r = np.linspace(1000, 7000, 10)
    ax.plot(r, 0.5 * r / 60, "k--", lw=0.8, label="0.5X")
    ax.axhline(f_n, color="m", ls=":", label=f"f_n, journals pinned ({f_n:.1f} Hz)")
    ax.axhline(PAPER["whip_frequency_hz"], color="r", ls=":", lw=0.8, label="paper: 50 Hz")
    ax.set_ylim(0, 70)
    ax.set_xlabel("speed (rpm)")
    ax.set_ylabel("largest sub-synchronous peak (Hz)")
    ax.set_title("whirl (tracks ~0.45X) vs whip (locked near f_n); faint x: stable windows")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(FIGURES / "subsynchronous.png", dpi=120)
    plt.close(fig)

    for k in ("short_det", "short_k1"):
        if k not in runs:
            continue
        fig, ax = plt.subplots(figsize=(8, 5))
        plot_waterfall(runs[k], "bearing1", window_duration=WINDOW, ax=ax,
                       max_frequency=150.0, onset=onsets[k])
        ax.set_title(f"journal 1 waterfall (x), {RUNS[k]}")
        fig.tight_layout()
        fig.savefig(FIGURES / f"waterfall_{k.split('_')[1]}.png", dpi=120)
        plt.close(fig)

    # orbits and spectra around the onset
    picks = [k for k in ("short_det", "short_k1") if k in runs]
    speeds = (4300.0, 5000.0, 6500.0)
    fig, axes = plt.subplots(2 * len(picks), len(speeds), figsize=(12, 6.5 * len(picks)))
    c = 90e-6
    for row, k in enumerate(picks):
        ds = runs[k]
        for col, rpm in enumerate(speeds):
            t = _time_at(ds, rpm)
            tr = (t - 0.25, t + 0.25)  # 0.5 s: 2 Hz bins, 240 rpm of ramp
            plot_orbit(ds, "bearing1", time_range=tr, ax=axes[2 * row, col], clearance=c,
                       lw=0.6)
            axes[2 * row, col].set_title(f"{RUNS[k]}, {rpm:.0f} rpm", fontsize=9)
            plot_spectrum(ds, "bearing1", time_range=tr, ax=axes[2 * row + 1, col],
                          max_frequency=150.0)
            axes[2 * row + 1, col].set_title(f"full spectrum, {rpm:.0f} rpm", fontsize=9)
    fig.tight_layout()
    fig.savefig(FIGURES / "orbits_spectra.png", dpi=110)
    plt.close(fig)

    seeds = RESULTS / "onset_seeds.json"
    if seeds.exists():
        rows = json.loads(seeds.read_text())
        on = np.array([r["onset_speed_rpm"] for r in rows], dtype=float)
        wh = np.array([r["whip_onset_speed_rpm"] for r in rows], dtype=float)
        out["k1_seed_spread"] = {"runs": rows, "onset_rpm_min_mean_max": [
            float(np.nanmin(on)), float(np.nanmean(on)), float(np.nanmax(on))],
            "whip_onset_rpm_min_mean_max": [float(np.nanmin(wh)), float(np.nanmean(wh)),
                                            float(np.nanmax(wh))]}

    (HERE / "results.json").write_text(json.dumps(out, indent=2, default=float) + "\n")
    print(json.dumps(out, indent=2, default=float))


if __name__ == "__main__":
    main()
