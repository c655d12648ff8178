"""Spectra, sub-synchronous peaks and figures of the runs of run.py.

Per run: the forward full spectrum (``uqrotor.analysis.spectra.compute_full_spectrum``, Hann)
of the journal-1 orbit over the second half of the record (the first half lets the kick and
the start of the film decay), the 1X component, the largest sub-synchronous peak in
(0.05, 0.98)X (``detect_subsynchronous``) and the peak-to-peak orbit. Writes
``results.json`` (committed) and ``figures/`` (spectra per speed and film for each bore
angle, orbits at one speed).

    PYTHONPATH=. python studies/smolik_subsynchronous/analyse.py
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from uqrotor.analysis.spectra import compute_full_spectrum, detect_subsynchronous  # noqa: E402

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
FIGURES = HERE / "figures"
CLEARANCE = 40.5e-6
MASS_LABEL = "10.2 kg, unbalance 1.1e-5 kg m"
FILMS = ("transient", "quasi_steady", "reynolds")
LABELS = {"transient": "JFO, transient (film memory)", "quasi_steady": "JFO, quasi-steady",
          "reynolds": "Reynolds (Swift-Stieber)"}


def analyse_run(summary):
    d = np.load(RESULTS / f"{summary['case']}.npz")
    t, j = d["time"], d["journal"]
    keep = t >= 0.5 * t[-1]
    fs = 1.0 / (t[1] - t[0])
    sp = compute_full_spectrum(j[keep, 0], j[keep, 1], fs)
    f_run = summary["frequency_hz"]
    pos = sp.frequency > 0
    k1 = int(np.argmin(np.abs(sp.frequency - f_run)))
    one_x = float(sp.forward[max(k1 - 2, 0):k1 + 3].max())
    peak = detect_subsynchronous(sp.frequency[pos], sp.forward[pos], f_run, max_ratio=0.98,
                                 min_ratio=0.05)
    # sustained or decaying? the forward amplitude near the peak frequency in the third and
    # the last quarter of the record
    quarters = []
    if peak.found:
        for lo, hi in ((0.5, 0.75), (0.75, 1.0001)):
            sel = (t >= lo * t[-1]) & (t < hi * t[-1])
            sq = compute_full_spectrum(j[sel, 0], j[sel, 1], fs)
            df = sq.frequency[1] - sq.frequency[0]
            near = np.abs(sq.frequency - peak.frequency) <= 2.0 * df
            quarters.append(float(sq.forward[near].max()) / CLEARANCE)
    name = f"a{summary['angle_deg']:g}_f{summary['frequency_hz']:g}_{summary['film']}"
    out = {"tag": summary["case"][len(name) + 1:]}
    out.update({k: summary.get(k) for k in ("case", "angle_deg", "frequency_hz", "film", "grid",
                                   "steps_per_rev", "status", "wall_time_s", "n_steps",
                                   "equilibrium_eccentricity", "mass", "unbalance")})
    out.update(
        one_x_over_c=one_x / CLEARANCE,
        sub_found=bool(peak.found),
        sub_ratio=float(peak.ratio) if peak.found else None,
        sub_over_c=float(peak.amplitude) / CLEARANCE if peak.found else 0.0,
        sub_over_c_quarters=quarters,
        orbit_pp_x_over_c=float(np.ptp(j[keep, 0])) / CLEARANCE,
        orbit_pp_y_over_c=float(np.ptp(j[keep, 1])) / CLEARANCE,
        mean_eccentricity=float(np.mean(np.hypot(j[keep, 0], j[keep, 1]))) / CLEARANCE,
        window_s=float(t[keep][-1] - t[keep][0]))
    return out, sp


def main():
    runs = json.loads((RESULTS / "runs.json").read_text())
    FIGURES.mkdir(exist_ok=True)
    table, spectra = [], {}
    for case, summary in sorted(runs.items()):
        row, sp = analyse_run(summary)
        table.append(row)
        spectra[case] = sp
    (HERE / "results.json").write_text(json.dumps(table, indent=1))
    base = [r for r in table if r["tag"] == ""]  # the main sweep
    # angles with all three films (250 and 290 deg are transient-only side runs)
    for angle in sorted(a for a in {r["angle_deg"] for r in base}
                        if {r["film"] for r in base if r["angle_deg"] == a} == set(FILMS)):
        fig, axes = plt.subplots(1, 4, figsize=(17, 5),
                                 gridspec_kw={"width_ratios": [1, 1, 1, 1.1]})
        orders = np.linspace(0.0, 1.6, 321)
        for ax, film in zip(axes, FILMS):
            rows = sorted((r for r in base if r["angle_deg"] == angle and r["film"] == film),
                          key=lambda r: r["frequency_hz"])
            image = []
            for r in rows:
                sp = spectra[r["case"]]
                pos = sp.frequency > 0
                amp = np.interp(orders, sp.frequency[pos] / r["frequency_hz"],
                                sp.forward[pos] / CLEARANCE)
                image.append(np.log10(np.maximum(amp, 1e-5)))
            mesh = ax.imshow(np.array(image), aspect="auto", origin="lower", cmap="viridis",
                             vmin=-5, vmax=0, extent=(0, 1.6, -0.5, len(rows) - 0.5),
                             interpolation="nearest")
            ax.set_yticks(range(len(rows)), [f"{r['frequency_hz']:g}" for r in rows])
            for o in (0.5, 0.9):
                ax.axvline(o, color="w", ls=":", lw=0.8)
            ax.set_title(LABELS[film], fontsize=10)
            ax.set_xlabel("frequency / running frequency [-]")
        axes[0].set_ylabel("running frequency [Hz]")
        fig.colorbar(mesh, ax=axes[2], label="log10(forward amplitude / c)")
        ax = axes[3]
        for film, mk in zip(FILMS, ("o", "s", "^")):
            rows = [r for r in base if r["angle_deg"] == angle and r["film"] == film
                    and r["sub_found"] and r["sub_over_c"] > 1e-3]
            ax.scatter([r["frequency_hz"] for r in rows],
                       [r["sub_ratio"] for r in rows],
                       s=[20 + 400 * r["sub_over_c"] for r in rows], marker=mk,
                       label=LABELS[film], alpha=0.7)
        ax.axhline(0.9, color="0.6", ls=":")
        ax.axhline(0.5, color="0.6", ls=":")
        ax.set_ylim(0.3, 1.0)
        ax.set_xlabel("running frequency [Hz]")
        ax.set_ylabel("sub-synchronous peak / running frequency")
        ax.set_title("peaks > 1e-3 c (size ~ amplitude)", fontsize=10)
        ax.legend(fontsize=8, loc="lower left")
        fig.suptitle(f"Journal-1 forward full spectra (2nd half of 1.5 s records), bore at "
                     f"{angle:g} deg (uqrotor frame), rotor {MASS_LABEL}")
        fig.tight_layout()
        fig.savefig(FIGURES / f"waterfall_bore{angle:g}.png", dpi=110)
        plt.close(fig)
        freqs = sorted({r["frequency_hz"] for r in base if r["angle_deg"] == angle})
        for f_show in [f for f in freqs if f in (110.0, 130.0, 160.0, 190.0)]:
            fig, axes = plt.subplots(1, 3, figsize=(13, 4.5))
            for ax, film in zip(axes, FILMS):
                case = f"a{angle:g}_f{f_show:g}_{film}"
                if case not in runs:
                    continue
                d = np.load(RESULTS / f"{case}.npz")
                keep = d["time"] >= 0.75 * d["time"][-1]
                jx, jy = d["journal"][keep, 0] / CLEARANCE, d["journal"][keep, 1] / CLEARANCE
                ax.plot(jx, jy, lw=0.6)
                ax.set_aspect("equal")
                ax.set_title(LABELS[film], fontsize=10)
                ax.set_xlabel("x / c")
            axes[0].set_ylabel("y / c")
            fig.suptitle(f"Journal-1 orbit, last quarter of the record, {f_show:g} Hz, bore "
                         f"{angle:g} deg")
            fig.tight_layout()
            fig.savefig(FIGURES / f"orbit_bore{angle:g}_{f_show:g}Hz.png", dpi=100)
            plt.close(fig)
    lines = ["| bore | f [Hz] | film | status | eps eq | 1X /c | sub ratio | sub /c | "
             "sub /c, 3rd / 4th quarter | pp x /c | wall [s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(table, key=lambda r: (r["angle_deg"], r["frequency_hz"], r["case"])):
        ratio = f"{r['sub_ratio']:.3f}" if r["sub_found"] else "-"
        qs = " / ".join(f"{v:.2e}" for v in r["sub_over_c_quarters"]) or "-"
        lines.append(
            f"| {r['angle_deg']:g} | {r['frequency_hz']:g} | {r['film']} {r['tag']} | "
            f"{r['status']} | {r['equilibrium_eccentricity']:.3f} | {r['one_x_over_c']:.2e} | "
            f"{ratio} | {r['sub_over_c']:.2e} | {qs} | {r['orbit_pp_x_over_c']:.3f} | "
            f"{r['wall_time_s']:.1f} |")
    (HERE / "results_table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
