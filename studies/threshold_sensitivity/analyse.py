"""Sobol indices of the threshold study side by side: sparse PCE (128 runs) against Saltelli
(768 runs, bootstrap intervals), and the PCE of the nonlinear onset; writes ``results.json``
and ``figures/sobol_pce_vs_saltelli.png``. Run ``run.py`` first.

    PYTHONPATH=. python studies/threshold_sensitivity/analyse.py
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from uqrotor.storage.netcdf import open_results  # noqa: E402

HERE = Path(__file__).resolve().parent
RES = HERE / "results"
LINEAR = ["threshold_speed", "whirl_frequency", "critical_speed_1", "eccentricity_ratio"]


def _indices(ds, qoi: str) -> dict:
    out = {}
    for p in [str(v) for v in ds["parameter"].values]:
        row = {}
        for kind in ("first", "total"):
            v = float(ds[f"sensitivity_{kind}"].sel(qoi=qoi, parameter=p))
            row[kind] = v
            lo = ds.get(f"sensitivity_{kind}_ci_low")
            if lo is not None:
                lo_v = float(lo.sel(qoi=qoi, parameter=p))
                hi_v = float(ds[f"sensitivity_{kind}_ci_high"].sel(qoi=qoi, parameter=p))
                if np.isfinite(lo_v):
                    row[f"{kind}_ci95"] = [lo_v, hi_v]
        out[p] = row
    return out


def _stats(ds, qoi: str) -> dict:
    s = {k: float(ds[k].sel(qoi=qoi)) for k in ("mean", "std", "deterministic")
         if k in ds}
    for k in ("pce_loo_error", "pce_order", "pce_terms"):
        if k in ds:
            s[k] = float(ds[k].sel(qoi=qoi))
    s["n_ok"] = int(ds["n_ok"].sel(qoi=qoi))
    return s


def main() -> None:
    pce = open_results(RES / "pce_threshold.nc")
    sal = open_results(RES / "saltelli_threshold.nc")
    out: dict = {"pce_threshold": {}, "saltelli_threshold": {}, "max_abs_difference": {}}
    for q in LINEAR:
        out["pce_threshold"][q] = {**_stats(pce, q), "indices": _indices(pce, q)}
        out["saltelli_threshold"][q] = {**_stats(sal, q), "indices": _indices(sal, q)}
        d = [abs(out["pce_threshold"][q]["indices"][p][k]
                 - out["saltelli_threshold"][q]["indices"][p][k])
             for p in out["pce_threshold"][q]["indices"] for k in ("first", "total")]
        out["max_abs_difference"][q] = max(d)
    onset_file = RES / "pce_onset.nc"
    if onset_file.exists():
        on = open_results(onset_file)
        out["pce_onset"] = {}
        for q in [str(v) for v in on["qoi"].values]:
            if "sensitivity_first" in on and np.any(np.isfinite(
                    on["sensitivity_first"].sel(qoi=q).values)):
                out["pce_onset"][q] = {**_stats(on, q), "indices": _indices(on, q)}
        ok = on["status"].values == 0
        x = {p: on[f"input_{p}"].values[ok] for p in [str(v) for v in on["parameter"].values]}
        y = on["onset_speed_rpm"].values[ok]
        from scipy.stats import spearmanr

        out["pce_onset"]["spearman_onset_speed_rpm"] = {
            p: float(spearmanr(v, y, nan_policy="omit").statistic) for p, v in x.items()}
    (HERE / "results.json").write_text(json.dumps(out, indent=1))

    params = [str(v) for v in pce["parameter"].values]
    fig, axes = plt.subplots(1, len(LINEAR), figsize=(14, 3.6), sharey=True)
    xs = np.arange(len(params))
    for ax, q in zip(axes, LINEAR, strict=True):
        ip, isal = out["pce_threshold"][q]["indices"], out["saltelli_threshold"][q]["indices"]
        ax.bar(xs - 0.2, [ip[p]["total"] for p in params], 0.4, label="PCE total (128 runs)")
        st = np.array([isal[p]["total"] for p in params])
        ci = np.array([isal[p].get("total_ci95", [np.nan, np.nan]) for p in params])
        ax.bar(xs + 0.2, st, 0.4, label="Saltelli total (768 runs)", color="C1")
        ax.errorbar(xs + 0.2, st, yerr=[st - ci[:, 0], ci[:, 1] - st], fmt="none", color="k",
                    capsize=3)
        ax.set_xticks(xs, params, rotation=30)
        ax.set_title(q, fontsize=9)
    axes[0].set_ylabel("total Sobol index")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    (HERE / "figures").mkdir(exist_ok=True)
    fig.savefig(HERE / "figures" / "sobol_pce_vs_saltelli.png", dpi=120)
    plt.close(fig)
    print(json.dumps(out["max_abs_difference"], indent=1))
    if "pce_onset" in out:
        print(json.dumps(out["pce_onset"], indent=1)[:3000])


if __name__ == "__main__":
    main()
