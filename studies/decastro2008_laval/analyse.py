"""Figures and numbers of the paper 002 study from ``results/*.nc`` (run ``run.py`` first).

Writes ``figures/*.png`` and ``results.json`` next to this file:

* ``campbell_horizontal.png``: Campbell diagram with the linear threshold (horizontal rotor);
* ``waterfall_{horizontal,vertical}.png``: run-down waterfalls of journal 1 (x), as the
  paper's Fig. 4;
* ``rundown_amplitude.png``: journal orbit size vs speed in both run-downs (paper Fig. 3/5);
* ``subsynchronous_rundown.png``: sub-synchronous frequency vs speed (whirl tracks 0.5X,
  whip locks near the first natural frequency);
* ``unbalance_effect.png``: sub-synchronous and 1X amplitude vs unbalance at 32 and 35 Hz
  (vertical rotor), the paper's unbalance thresholds marked.

    PYTHONPATH=. python studies/decastro2008_laval/analyse.py
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from uqrotor.analysis.orbits import track_orbit_size  # noqa: E402
from uqrotor.physics.rotor.rig import load_rig  # noqa: E402
from uqrotor.plotting.response import plot_waterfall  # noqa: E402
from uqrotor.plotting.rotor import plot_campbell  # noqa: E402
from uqrotor.solvers.rig_runs import onset_summary, rigid_support_frequency  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
RESULTS = HERE / "results"
FIGURES = HERE / "figures"
RIG = ROOT / "data" / "rigs" / "decastro2008_laval.toml"
PAPER = {"first_critical_hz": 22.0, "whip_above_hz": 45.0,
         "horizontal_whirl_region_hz": [25.0, 45.0], "vertical_whirl_region_hz": [30.0, 45.0],
         "unbalance_threshold_kgm": {"32": 1.5e-4, "35": 3.0e-4}}
WINDOW = 0.5  # s: 2 Hz bins, 8 periods of 0.5X at 32 Hz; ~17 rad/s of the run-down


def _sub_runs(o) -> list[tuple[float, float]]:
    """Speed intervals (Hz) of consecutive unstable windows of an onset detection."""
    hz = o.speed / (2 * math.pi)
    out, start = [], None
    for i, u in enumerate(o.unstable):
        if u and start is None:
            start = i
        if (not u or i == len(o.unstable) - 1) and start is not None:
            end = i if u else i - 1
            if end - start >= 2:
                out.append((float(min(hz[start], hz[end])), float(max(hz[start], hz[end]))))
            start = None
    return out


def main() -> None:
    FIGURES.mkdir(exist_ok=True)
    rig = load_rig(RIG)
    f_n = rigid_support_frequency(rig)
    out = {"paper": PAPER, "first_natural_frequency_pinned_hz": f_n, "linear": {},
           "rundown": {}, "unbalance": {}}

    for orientation in ("horizontal", "vertical"):
        path = RESULTS / f"linear_{orientation}.nc"
        if not path.exists():
            continue
        ds = xr.load_dataset(path)
        thr = float(ds.attrs.get("threshold_speed_rpm", np.nan))
        out["linear"][orientation] = {
            "threshold_speed_hz": thr / 60.0,
            "whirl_frequency_hz": float(ds.attrs.get("whirl_frequency_hz", np.nan)),
            "critical_speeds_hz": [float(v) / 60 for v in np.atleast_1d(
                ds.attrs.get("critical_speeds_rpm", []))],
            "message": str(ds.attrs.get("message", ""))}
        if orientation == "horizontal":
            fig, ax = plt.subplots(figsize=(7, 4.5))
            plot_campbell(ds, ax=ax, orders=(1.0, 0.5))
            ax.set_title("Laval rotor (horizontal), Campbell and linear threshold")
            fig.tight_layout()
            fig.savefig(FIGURES / "campbell_horizontal.png", dpi=120)
            plt.close(fig)

    fig_a, ax_a = plt.subplots(figsize=(8, 4.5))
    fig_s, ax_s = plt.subplots(figsize=(8, 4.5))
    for i, orientation in enumerate(("horizontal", "vertical")):
        path = RESULTS / f"rundown_{orientation}.nc"
        if not path.exists():
            continue
        ds = xr.load_dataset(path)
        summary, o = onset_summary(ds, "bearing1", natural_frequency=f_n,
                                   window_duration=WINDOW)
        runs = _sub_runs(o)
        whip = o.unstable & (o.label == "whip")
        out["rundown"][orientation] = {
            "status": int(ds.attrs["status"]), "message": str(ds.attrs["message"]),
            "subsynchronous_speed_ranges_hz": runs,
            "lowest_unstable_speed_hz": min((r[0] for r in runs), default=float("nan")),
            "whip_speed_range_hz": ([float(o.speed[whip].min() / (2 * math.pi)),
                                     float(o.speed[whip].max() / (2 * math.pi))]
                                    if whip.any() else None),
            "whip_frequency_hz": (float(np.median(o.subsynchronous_frequency[whip]))
                                  if whip.any() else None),
            "classification_at_start": summary["classification"],
            "max_eccentricity_ratio": float(ds["eccentricity_ratio"].max())}
        fig, ax = plt.subplots(figsize=(8, 5))
        plot_waterfall(ds, "bearing1", window_duration=WINDOW, ax=ax, max_frequency=80.0)
        ax.set_title(f"run-down 60 -> 5 Hz, journal 1 (x), {orientation} rotor")
        fig.tight_layout()
        fig.savefig(FIGURES / f"waterfall_{orientation}.png", dpi=120)
        plt.close(fig)
        jp = ds["journal_position"].sel(bearing="bearing1")
        tr = track_orbit_size(ds["time"].values, jp.sel(direction="x").values,
                              jp.sel(direction="y").values, ds["speed"].values,
                              window_duration=0.25)
        ax_a.plot(tr.speed / (2 * math.pi), tr.size * 1e6, label=orientation)
        hz = o.speed / (2 * math.pi)
        ax_s.plot(hz[o.unstable], o.subsynchronous_frequency[o.unstable], "o", ms=3,
                  color=f"C{i}", label=f"{orientation}: unstable windows")
        ax_s.plot(hz[whip], o.subsynchronous_frequency[whip], "s", ms=5, mfc="none",
                  color=f"C{i}", label=f"{orientation}: whip")
    for ax in (ax_a, ax_s):
        ax.axvline(PAPER["whip_above_hz"], color="r", ls="--", lw=0.8, label="paper: whip > 45 Hz")
        ax.axvline(PAPER["first_critical_hz"], color="m", ls=":", lw=0.8,
                   label="paper: first critical 22 Hz")
        thr = out["linear"].get("horizontal", {}).get("threshold_speed_hz")
        if thr:
            ax.axvline(thr, color="k", ls=":", lw=0.8,
                       label=f"linear threshold, horizontal ({thr:.1f} Hz)")
        ax.set_xlabel("speed (Hz)")
    ax_a.set_ylabel("journal orbit size (um)")
    ax_a.set_title("run-down 60 -> 5 Hz in 10 s, journal 1 orbit size (c = 90 um)")
    ax_a.legend(fontsize=7)
    fig_a.tight_layout()
    fig_a.savefig(FIGURES / "rundown_amplitude.png", dpi=120)
    r = np.linspace(5, 60, 5)
    ax_s.plot(r, 0.5 * r, "k--", lw=0.8, label="0.5X")
    ax_s.axhline(f_n, color="g", ls=":", label=f"f_n, journals pinned ({f_n:.1f} Hz)")
    ax_s.set_ylabel("sub-synchronous peak (Hz)")
    ax_s.set_ylim(0, 40)
    ax_s.set_title("whirl tracks 0.5X, whip locks near f_n")
    ax_s.legend(fontsize=7)
    fig_s.tight_layout()
    fig_s.savefig(FIGURES / "subsynchronous_rundown.png", dpi=120)
    plt.close(fig_a)
    plt.close(fig_s)

    path = RESULTS / "unbalance_sweep.nc"
    if path.exists():
        ds = xr.load_dataset(path)
        me = ds["mass_radius"].values
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
        for ax, f in zip(axes, ds["speed_hz"].values, strict=True):
            sub = ds["subsynchronous_amplitude"].sel(speed_hz=f).values
            one = ds["synchronous_amplitude"].sel(speed_hz=f).values
            ax.semilogx(me, sub * 1e6, "o-", label="sub-synchronous (0.2-0.9X)")
            ax.semilogx(me, one * 1e6, "s-", label="1X")
            paper = PAPER["unbalance_threshold_kgm"][f"{f:.0f}"]
            ax.axvline(paper, color="r", ls="--", label=f"paper: threshold {paper:.1e} kg m")
            # ours: smallest unbalance above which the motion is synchronous (sub < 1X / 2)
            sync = sub < 0.5 * one
            ours = next((me[j] for j in range(me.size) if np.all(sync[j:])), np.nan)
            below = me[me < ours].max() if np.any(me < ours) else np.nan
            out["unbalance"][f"{f:.0f}"] = {
                "mass_radius_kgm": me.tolist(),
                "subsynchronous_amplitude_um": (sub * 1e6).tolist(),
                "synchronous_amplitude_um": (one * 1e6).tolist(),
                "threshold_bracket_kgm": [float(below), float(ours)],
                "paper_threshold_kgm": paper}
            ax.axvspan(below, ours, color="g", alpha=0.2, label="ours: threshold bracket")
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            ax.set_xlabel("unbalance m e (kg m)")
            ax.set_title(f"vertical rotor at {f:.0f} Hz (last 1.5 s of 3 s)")
            ax.legend(fontsize=7)
        axes[0].set_ylabel("journal 1 amplitude (um)")
        fig.tight_layout()
        fig.savefig(FIGURES / "unbalance_effect.png", dpi=120)
        plt.close(fig)

    (HERE / "results.json").write_text(json.dumps(out, indent=2, default=float) + "\n")
    print(json.dumps(out, indent=2, default=float))


if __name__ == "__main__":
    main()
