"""Analysis of the matched onset ensembles (run ``run.py`` first): distributions, paired and
unpaired effects with bootstrap intervals and rank tests, figures, ``results.json`` and the
``campaign compare`` reports (``compare_*.md``); with ``--bearing-model M`` the ensembles of
``results_M/`` (``results_M.json``, ``figures_M/``) and the film difference against the
short-film ensembles of ``results/``.

    PYTHONPATH=. python studies/onset_ensembles/analyse.py [--bearing-model table]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from uqrotor.campaign.models.rotor import RotorModel  # noqa: E402
from uqrotor.cli.main import main as cli  # noqa: E402
from uqrotor.storage.netcdf import open_results  # noqa: E402
from uqrotor.uq.statistics import compare_ensembles  # noqa: E402

HERE = Path(__file__).resolve().parent
QOIS = {"onset_speed_rpm": ("rpm", 1.0), "whip_onset_speed_rpm": ("rpm", 1.0),
        "onset_growth_rate": ("1/s", 1.0), "subsync_ratio_at_onset": ("1", 1.0),
        "h2_amplitude_near_onset": ("um", 1e6), "orbit_amplitude_near_onset": ("um", 1e6),
        "h2_amplitude_5000rpm": ("um", 1e6), "h2_amplitude_5500rpm": ("um", 1e6),
        "orbit_amplitude_5000rpm": ("um", 1e6)}
LABELS = {"det_seeds": "deterministic, nominal inputs (seeds)",
          "k1_seeds": "k-1, nominal inputs (same seeds)",
          "det_inputs": "deterministic, uncertain inputs",
          "k1_inputs": "k-1, uncertain inputs (same samples)"}
#: (a, b, paired): effects are b minus a
PAIRS = {"k1_seeds_vs_det_seeds": ("det_seeds", "k1_seeds", True),
         "k1_inputs_vs_det_inputs": ("det_inputs", "k1_inputs", True),
         "k1_inputs_vs_k1_seeds": ("k1_seeds", "k1_inputs", False),
         "det_inputs_vs_det_seeds": ("det_seeds", "det_inputs", False)}


def _rel(p: Path) -> str:
    """``p`` relative to the working directory when below it (paths in the reports)."""
    try:
        return str(p.relative_to(Path.cwd()))
    except ValueError:
        return str(p)


def _values(ds, q: str, scale: float) -> np.ndarray:
    return np.where(ds["status"].values == 0, ds[q].values, np.nan) * scale


def _boot_mean(x: np.ndarray, seed: int = 0, n: int = 4000) -> tuple[float, float]:
    x = x[np.isfinite(x)]
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    m = x[rng.integers(0, x.size, (n, x.size))].mean(axis=1)
    lo, hi = np.percentile(m, [2.5, 97.5])
    return float(lo), float(hi)


def _describe(x: np.ndarray) -> dict:
    f = x[np.isfinite(x)]
    if f.size == 0:
        return {"n": 0, "n_nan": int(x.size)}
    return {"n": int(f.size), "n_nan": int(x.size - f.size), "mean": float(f.mean()),
            "std": float(f.std(ddof=1)) if f.size > 1 else 0.0, "min": float(f.min()),
            "median": float(np.median(f)), "max": float(f.max()),
            "mean_ci95": list(_boot_mean(x)) if f.size > 1 else None}


def _cmp(a: np.ndarray, b: np.ndarray, paired: bool) -> dict | None:
    if np.sum(np.isfinite(a)) < 2 or np.sum(np.isfinite(b)) < 2:
        return None
    r = compare_ensembles(a, b, n_bootstrap=4000, seed=1)
    out = {"mean_difference": r.mean_difference, "mean_difference_ci95": r.mean_difference_ci,
           "median_difference": r.median_difference,
           "median_difference_ci95": r.median_difference_ci,
           "hodges_lehmann": r.hodges_lehmann, "cliffs_delta": r.cliffs_delta,
           "cliffs_delta_ci95": r.cliffs_delta_ci, "magnitude": r.magnitude,
           "mann_whitney_p": r.mann_whitney_p, "ks_p": r.ks_p, "n_a": r.n_a, "n_b": r.n_b}
    if paired:
        d = b - a
        out["paired_difference"] = _describe(d)
        f = d[np.isfinite(d)]
        out["paired_fraction_negative"] = float(np.mean(f < 0)) if f.size else None
    return out


def thresholds(ds_inputs, bearing_model: str) -> tuple[float, np.ndarray]:
    """Linear threshold of the nominal rig and of every input sample, rpm."""
    lin = RotorModel({"bearing_model": bearing_model})
    rng = np.random.default_rng(0)
    nominal = lin.evaluate({}, rng)["threshold_speed_rpm"]
    c = ds_inputs["input_clearance"].values
    mu = ds_inputs["input_viscosity"].values
    per = np.array([lin.evaluate({"bearings.*.radial_clearance": ci,
                                  "bearings.*.viscosity": mi}, rng)["threshold_speed_rpm"]
                    for ci, mi in zip(c, mu, strict=True)])
    return float(nominal), per


def analyse(res: Path, fig: Path, bearing_model: str) -> dict:
    """Statistics of the four ensembles in ``res``; figures into ``fig``."""
    ds = {k: open_results(res / f"{k}.nc") for k in LABELS if (res / f"{k}.nc").exists()}
    fig.mkdir(exist_ok=True)
    thr_nom, thr = thresholds(ds["det_inputs"], bearing_model)
    for a, b in (("det_inputs", "k1_inputs"), ("det_seeds", "k1_seeds")):
        if a in ds and b in ds:
            for v in [n for n in ds[a].data_vars if str(n).startswith("input_")]:
                assert np.array_equal(ds[a][v].values, ds[b][v].values), (a, b, v)
    out: dict = {"bearing_model": bearing_model, "linear_threshold_nominal_rpm": thr_nom,
                 "linear_threshold_inputs_rpm": _describe(thr), "ensembles": {},
                 "comparisons": {}}
    for k, d in ds.items():
        out["ensembles"][k] = {"label": LABELS[k], "samples": int(d.sizes["sample"]),
                               "failed": int(np.sum(d["status"].values != 0)),
                               **{q: _describe(_values(d, q, s)) for q, (_, s) in QOIS.items()
                                  if q in d}}
        cls = d["onset_class"].values
        out["ensembles"][k]["onset_class_counts"] = {
            n: int(np.sum(cls == v)) for n, v in (("none", 0), ("whirl", 1), ("whip", 2))}
        on = _values(d, "onset_speed_rpm", 1.0)
        lag = on - (thr if k.endswith("_inputs") else thr_nom)
        out["ensembles"][k]["onset_minus_linear_threshold_rpm"] = _describe(lag)
    for name, (a, b, paired) in PAIRS.items():
        if a in ds and b in ds:
            out["comparisons"][name] = {q: _cmp(_values(ds[a], q, s), _values(ds[b], q, s),
                                                paired) for q, (_, s) in QOIS.items()
                                        if q in ds[a] and q in ds[b]}
    # campaign compare reports (markdown + figures), the CLI users would run
    q = ["onset_speed_rpm", "whip_onset_speed_rpm", "onset_growth_rate",
         "h2_amplitude_near_onset", "h2_amplitude_5000rpm", "h2_amplitude_5500rpm"]
    tag = "" if bearing_model == "short" else f"_{bearing_model}"
    for a, b, la, lb in (("det_seeds", "k1_seeds", "deterministic", "k-1"),
                         ("det_inputs", "k1_inputs", "deterministic", "k-1")):
        if a in ds and b in ds:
            cli(["campaign", "compare", _rel(res / f"{a}.nc"), _rel(res / f"{b}.nc"),
                 "--labels", la, lb, "--qoi", *q,
                 "--out", _rel(HERE / f"compare_{a}_vs_{b}{tag}.md")])
    _figures(ds, fig, thr_nom, thr, bearing_model)
    return out


def _figures(ds: dict, fig: Path, thr_nom: float, thr: np.ndarray, film: str) -> None:
    """Onset histograms, h/2 amplitudes, onset vs clearance; the v1 (unseeded, short-film)
    means are marked beside the short-film ensembles only."""
    colours = dict(zip(LABELS, ("C3", "C0", "C2", "C1"), strict=True))
    v1 = json.loads((HERE / "v1_unseeded" / "results.json").read_text())
    f, ax = plt.subplots(1, 2, figsize=(12, 4.2))
    allv = np.concatenate([_values(d, "onset_speed_rpm", 1.0) for d in ds.values()])
    lo = np.nanmin(np.append(allv, thr_nom)) - 100
    hi = np.nanmax(allv) + 100
    bins = np.arange(50 * np.floor(lo / 50), 50 * np.ceil(hi / 50) + 1, 25)
    for k, d in ds.items():
        ax[0].hist(_values(d, "onset_speed_rpm", 1.0), bins=bins, alpha=0.45,
                   color=colours[k], label=LABELS[k])
    ax[0].axvline(thr_nom, color="g", ls=":", label=f"linear threshold {thr_nom:.0f}")
    for k, ls in (("det_inputs", "--"), ("k1_inputs", "-.")) if film == "short" else ():
        m = v1["ensembles"][k]["onset_speed_rpm"]["mean"]
        ax[0].axvline(m, color="0.4", ls=ls, lw=0.9,
                      label=f"v1 (unseeded) {k} mean {m:.0f}")
    ax[0].set_xlabel("onset speed, rpm")
    ax[0].set_ylabel("samples")
    ax[0].legend(fontsize=7)
    ax[0].set_title(f"onset speed, 24 run-ups each, matched seeding ({film} film)")
    for j, k in enumerate(ds):
        for i, qq in enumerate(("h2_amplitude_5000rpm", "h2_amplitude_5500rpm")):
            v = _values(ds[k], qq, 1e6)
            ax[1].scatter(np.full(v.size, 5 * i + j) + np.linspace(-0.2, 0.2, v.size), v,
                          s=10, color=colours[k], label=LABELS[k] if i == 0 else None)
    ax[1].set_xticks([1.5, 6.5], ["h/2 at 5000 rpm", "h/2 at 5500 rpm"])
    ax[1].set_ylabel("sub-synchronous journal amplitude, um")
    ax[1].legend(fontsize=7)
    f.tight_layout()
    f.savefig(fig / "onset_distributions.png", dpi=120)
    plt.close(f)
    if "det_inputs" in ds and "k1_inputs" in ds:
        c = ds["det_inputs"]["input_clearance"].values
        f, ax = plt.subplots(figsize=(6, 4))
        ax.scatter(c * 1e6, _values(ds["det_inputs"], "onset_speed_rpm", 1.0), color="C2",
                   label="deterministic")
        ax.scatter(c * 1e6, _values(ds["k1_inputs"], "onset_speed_rpm", 1.0), color="C1",
                   label="k-1")
        order = np.argsort(c)
        ax.plot(c[order] * 1e6, thr[order], "g.-", label="linear threshold (that sample)")
        ax.set_xlabel("radial clearance, um")
        ax.set_ylabel("speed, rpm")
        ax.legend(fontsize=8)
        ax.set_title("onset vs clearance (viscosity also varies)")
        f.tight_layout()
        f.savefig(fig / "onset_vs_clearance.png", dpi=120)
        plt.close(f)


def film_difference(short: dict, other: dict, res_short: Path, res_other: Path) -> dict:
    """Per ensemble: the other film minus the short film (onset, whip onset, growth rate,
    h/2 amplitudes), unpaired statistics and the per-sample difference (sample ``i`` has the
    same inputs, perturbation and k-1 seeds in both films; the film changes the trajectory)."""
    out = {"linear_threshold_nominal_rpm": other["linear_threshold_nominal_rpm"]
           - short["linear_threshold_nominal_rpm"]}
    for k in LABELS:
        if k in short["ensembles"] and k in other["ensembles"]:
            a, b = open_results(res_short / f"{k}.nc"), open_results(res_other / f"{k}.nc")
            out[k] = {q: _cmp(_values(a, q, QOIS[q][1]), _values(b, q, QOIS[q][1]), True)
                      for q in ("onset_speed_rpm", "whip_onset_speed_rpm", "onset_growth_rate",
                                "h2_amplitude_5000rpm", "h2_amplitude_5500rpm")}
    return out


def film_figure(res_short: Path, res_other: Path, fig: Path, thr_short: float,
                thr_other: float, film: str) -> None:
    """Per sample: onset with ``film`` against onset with the short film, the four ensembles
    (sample ``i`` has the same inputs and seeds in both), with the shift of the nominal linear
    threshold."""
    colours = dict(zip(LABELS, ("C3", "C0", "C2", "C1"), strict=True))
    f, ax = plt.subplots(figsize=(5.5, 5))
    for k in LABELS:
        if (res_short / f"{k}.nc").exists() and (res_other / f"{k}.nc").exists():
            a = _values(open_results(res_short / f"{k}.nc"), "onset_speed_rpm", 1.0)
            b = _values(open_results(res_other / f"{k}.nc"), "onset_speed_rpm", 1.0)
            ax.scatter(a, b, s=12, color=colours[k], label=LABELS[k])
    lim = np.array([4300.0, 5300.0])
    ax.plot(lim, lim, "k-", lw=0.8, label="same onset")
    ax.plot(lim, lim + thr_other - thr_short, "g:",
            label=f"shifted by the threshold change {thr_other - thr_short:+.0f} rpm")
    ax.set_xlabel("onset, short film, rpm")
    ax.set_ylabel(f"onset, {film} film, rpm")
    ax.legend(fontsize=7)
    ax.set_title("the film's effect on the onset, per run-up")
    f.tight_layout()
    f.savefig(fig / "film_difference_onset.png", dpi=120)
    plt.close(f)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bearing-model", default=None)
    args = ap.parse_args()
    if args.bearing_model is None:
        out = analyse(HERE / "results", HERE / "figures", "short")
        (HERE / "results.json").write_text(json.dumps(out, indent=1, default=float))
    else:
        m = args.bearing_model
        out = analyse(HERE / f"results_{m}", HERE / f"figures_{m}", m)
        short = json.loads((HERE / "results.json").read_text())
        out["film_difference_vs_short"] = film_difference(short, out, HERE / "results",
                                                          HERE / f"results_{m}")
        film_figure(HERE / "results", HERE / f"results_{m}", HERE / f"figures_{m}",
                    short["linear_threshold_nominal_rpm"], out["linear_threshold_nominal_rpm"], m)
        (HERE / f"results_{m}.json").write_text(json.dumps(out, indent=1, default=float))
    for name, r in out["comparisons"].items():
        v = r.get("onset_speed_rpm")
        if v:
            print(name, round(v["mean_difference"], 1), [round(x) for x in
                                                        v["mean_difference_ci95"]],
                  round(v["cliffs_delta"], 2), f"{v['mann_whitney_p']:.2g}")
    for k, e in out["ensembles"].items():
        o = e["onset_speed_rpm"]
        print(k, round(o.get("mean", float("nan"))), round(o.get("std", float("nan"))),
              e["onset_class_counts"])


if __name__ == "__main__":
    main()
