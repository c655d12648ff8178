"""Analysis of the onset ensembles (run ``run.py`` first): distributions, effect sizes with
bootstrap intervals and rank tests, figures, ``results.json`` and the ``campaign compare``
reports (``compare_*.md``).

    PYTHONPATH=. python studies/onset_ensembles/analyse.py
"""

from __future__ import annotations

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
RES = HERE / "results"
FIG = HERE / "figures"
QOIS = {"onset_speed_rpm": ("rpm", 1.0), "whip_onset_speed_rpm": ("rpm", 1.0),
        "subsync_ratio_at_onset": ("1", 1.0), "h2_amplitude_near_onset": ("um", 1e6),
        "orbit_amplitude_near_onset": ("um", 1e6), "h2_amplitude_5000rpm": ("um", 1e6),
        "h2_amplitude_5500rpm": ("um", 1e6), "orbit_amplitude_5000rpm": ("um", 1e6)}
LABELS = {"k1_seeds": "k-1, nominal inputs (seeds)",
          "det_inputs": "deterministic, uncertain inputs",
          "k1_inputs": "k-1, uncertain inputs"}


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
        return {"n": 0}
    return {"n": int(f.size), "n_nan": int(x.size - f.size), "mean": float(f.mean()),
            "std": float(f.std(ddof=1)) if f.size > 1 else 0.0, "min": float(f.min()),
            "median": float(np.median(f)), "max": float(f.max()),
            "mean_ci95": list(_boot_mean(x)) if f.size > 1 else None}


def _cmp(a: np.ndarray, b: np.ndarray) -> dict | None:
    if np.sum(np.isfinite(a)) < 2 or np.sum(np.isfinite(b)) < 2:
        return None
    r = compare_ensembles(a, b, n_bootstrap=4000, seed=1)
    return {"mean_difference": r.mean_difference, "mean_difference_ci95": r.mean_difference_ci,
            "median_difference": r.median_difference,
            "median_difference_ci95": r.median_difference_ci,
            "hodges_lehmann": r.hodges_lehmann, "cliffs_delta": r.cliffs_delta,
            "cliffs_delta_ci95": r.cliffs_delta_ci, "magnitude": r.magnitude,
            "mann_whitney_p": r.mann_whitney_p, "ks_p": r.ks_p, "n_a": r.n_a, "n_b": r.n_b}


def main() -> None:
    ds = {k: open_results(RES / f"{k}.nc") for k in LABELS}
    det = json.loads((RES / "det_nominal.json").read_text())
    FIG.mkdir(exist_ok=True)
    # linear threshold of every input sample of det_inputs/k1_inputs (same inputs) and nominal
    lin = RotorModel({"bearing_model": "short"})
    rng = np.random.default_rng(0)
    thr_nom = lin.evaluate({}, rng)["threshold_speed_rpm"]
    c = ds["det_inputs"]["input_clearance"].values
    mu = ds["det_inputs"]["input_viscosity"].values
    assert np.array_equal(c, ds["k1_inputs"]["input_clearance"].values)
    thr = np.array([lin.evaluate({"bearings.*.radial_clearance": ci,
                                  "bearings.*.viscosity": mi}, rng)["threshold_speed_rpm"]
                    for ci, mi in zip(c, mu, strict=True)])
    out: dict = {"linear_threshold_nominal_rpm": thr_nom,
                 "linear_threshold_inputs_rpm": _describe(thr),
                 "deterministic_nominal": det, "ensembles": {}, "comparisons": {}}
    for k, d in ds.items():
        out["ensembles"][k] = {"label": LABELS[k], "samples": int(d.sizes["sample"]),
                               "failed": int(np.sum(d["status"].values != 0)),
                               **{q: _describe(_values(d, q, s)) for q, (_, s) in QOIS.items()}}
        cls = d["onset_class"].values
        out["ensembles"][k]["onset_class_counts"] = {
            n: int(np.sum(cls == v)) for n, v in (("none", 0), ("whirl", 1), ("whip", 2))}
    pairs = {"k1_inputs_vs_det_inputs": ("det_inputs", "k1_inputs"),
             "k1_inputs_vs_k1_seeds": ("k1_seeds", "k1_inputs")}
    for name, (a, b) in pairs.items():
        out["comparisons"][name] = {q: _cmp(_values(ds[a], q, s), _values(ds[b], q, s))
                                    for q, (_, s) in QOIS.items()}
    # paired (same inputs): per-sample k-1 minus deterministic, and the onset lag over the
    # linear threshold of that sample
    on_d = _values(ds["det_inputs"], "onset_speed_rpm", 1.0)
    on_k = _values(ds["k1_inputs"], "onset_speed_rpm", 1.0)
    out["paired_onset_difference_rpm"] = _describe(on_k - on_d)
    out["onset_lag_over_linear_threshold_rpm"] = {"deterministic": _describe(on_d - thr),
                                                  "k1": _describe(on_k - thr)}
    # k-1 seeds against the single deterministic nominal run
    on_s = _values(ds["k1_seeds"], "onset_speed_rpm", 1.0)
    d0 = det["onset_speed_rpm"]
    out["k1_seeds_vs_det_nominal"] = {
        "det_nominal_onset_rpm": d0, "mean_difference_rpm": float(np.nanmean(on_s) - d0),
        "mean_difference_ci95_rpm": [v - d0 for v in _boot_mean(on_s)],
        "fraction_of_seeds_below_det": float(np.mean(on_s[np.isfinite(on_s)] < d0))}
    (HERE / "results.json").write_text(json.dumps(out, indent=1, default=float))

    # campaign compare reports (markdown + figures), the CLI users would run
    q = ["onset_speed_rpm", "whip_onset_speed_rpm", "h2_amplitude_near_onset",
         "h2_amplitude_5000rpm", "h2_amplitude_5500rpm"]
    cli(["campaign", "compare", _rel(RES / "det_inputs.nc"), _rel(RES / "k1_inputs.nc"),
         "--labels", "deterministic", "k-1", "--qoi", *q,
         "--out", _rel(HERE / "compare_det_vs_k1.md")])
    cli(["campaign", "compare", _rel(RES / "k1_seeds.nc"), _rel(RES / "k1_inputs.nc"),
         "--labels", "k1-seeds", "k1-inputs", "--qoi", *q,
         "--out", _rel(HERE / "compare_k1_seeds_vs_k1_inputs.md")])

    # figures: onset distributions, h/2 amplitude distributions
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    bins = np.arange(4400, 6200, 50)
    for k, col in zip(LABELS, ("C0", "C3", "C1"), strict=True):
        ax[0].hist(_values(ds[k], "onset_speed_rpm", 1.0), bins=bins, alpha=0.5, color=col,
                   label=LABELS[k])
    ax[0].axvline(d0, color="k", ls="--", label=f"deterministic nominal {d0:.0f}")
    ax[0].axvline(thr_nom, color="g", ls=":", label=f"linear threshold {thr_nom:.0f}")
    ax[0].set_xlabel("onset speed, rpm (first sustained sub-synchronous window)")
    ax[0].set_ylabel("samples")
    ax[0].legend(fontsize=7)
    ax[0].set_title("onset speed distributions (24 run-ups each)")
    for j, (k, col) in enumerate(zip(LABELS, ("C0", "C3", "C1"), strict=True)):
        for i, qq in enumerate(("h2_amplitude_5000rpm", "h2_amplitude_5500rpm")):
            v = _values(ds[k], qq, 1e6)
            ax[1].scatter(np.full(v.size, 3 * i + j) + np.linspace(-0.2, 0.2, v.size), v,
                          s=10, color=col, label=LABELS[k] if i == 0 else None)
    ax[1].set_xticks([1, 4], ["h/2 at 5000 rpm", "h/2 at 5500 rpm"])
    ax[1].set_ylabel("sub-synchronous journal amplitude, um")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(FIG / "onset_distributions.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.scatter(c * 1e6, on_d, color="C3", label="deterministic")
    ax.scatter(c * 1e6, on_k, color="C1", label="k-1")
    order = np.argsort(c)
    ax.plot(c[order] * 1e6, thr[order], "g.-", label="linear threshold (that sample)")
    ax.set_xlabel("radial clearance, um")
    ax.set_ylabel("speed, rpm")
    ax.legend(fontsize=8)
    ax.set_title("onset vs clearance (viscosity also varies)")
    fig.tight_layout()
    fig.savefig(FIG / "onset_vs_clearance.png", dpi=120)
    plt.close(fig)
    print(json.dumps({k: out[k] for k in ("paired_onset_difference_rpm",
                                          "k1_seeds_vs_det_nominal")}, indent=1))
    for name, r in out["comparisons"].items():
        print(name, {q: (round(v["mean_difference"], 3), v["cliffs_delta"], v["mann_whitney_p"])
                     for q, v in r.items() if v})



if __name__ == "__main__":
    main()
