"""MC vs quasi-MC vs PCE: model runs needed for 1 % on the mean and 0.02 on Sobol indices.

Two functions with exact answers:

* Ishigami (3 inputs, U(-pi, pi)), :mod:`uqrotor.uq.benchmark_functions`;
* the short-bearing Sommerfeld number ``S = mu N L D (R/c)^2 / W`` with ``mu ~ U(0.02, 0.04)``
  Pa s, ``W ~ U(1500, 2500)`` N (R = 50 mm, L = 30 mm, c = 100 um, 3000 rpm): exact mean
  ``k E[mu] ln(q/p)/(q-p)`` and Sobol indices (see tests/campaign/test_campaign.py);
* the Sobol' G function with a = (0, 0.5, 3, 9, 99, 99) (6 inputs, interactions).

Estimators, each repeated over ``--reps`` independent seeds (scrambles):
mean from plain MC, Latin hypercube, scrambled Sobol' and a sparse PCE (LARS on an LHS
design); Sobol indices from SALib's Saltelli/Jansen estimator (QMC base, N (d + 2) runs) and
from the sparse PCE coefficients. The criterion is the root-mean-square error over the
repetitions: relative error of the mean <= 1 %, max absolute error over all first and total
indices <= 0.02. Writes results.json and figures/convergence.png next to this file.

    PYTHONPATH=. python studies/uq_convergence/run.py [--reps 10]
"""

from __future__ import annotations

import os

# one BLAS thread: the study runs many small least-squares fits on a shared machine
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from uqrotor.uq.benchmark_functions import (  # noqa: E402
    ishigami,
    ishigami_indices,
    sobol_g,
    sobol_g_indices,
    uniform_ratio_indices,
)
from uqrotor.uq.designs import create_design  # noqa: E402
from uqrotor.uq.parameters import parse_parameter_space  # noqa: E402
from uqrotor.uq.polynomial_chaos import fit_pce  # noqa: E402
from uqrotor.uq.sensitivity import sobol_indices  # noqa: E402

HERE = Path(__file__).resolve().parent
PI = math.pi


def _sommerfeld_case():
    r, l, c, omega = 0.05, 0.03, 1e-4, 314.159
    k = omega / (2 * PI) * l * 2 * r * (r / c) ** 2
    a, b, p, q = 0.02, 0.04, 1500.0, 2500.0
    space = parse_parameter_space({"viscosity": {"distribution": "uniform", "low": a, "high": b},
                                   "load": {"distribution": "uniform", "low": p, "high": q}})
    exact = uniform_ratio_indices(k, a, b, p, q)
    return space, (lambda x: k * x[0] / x[1]), exact


def cases():
    ish = parse_parameter_space({f"x{i}": {"distribution": "uniform", "low": -PI, "high": PI}
                                 for i in (1, 2, 3)})
    g = parse_parameter_space({f"x{i}": {"distribution": "uniform", "low": 0.0, "high": 1.0}
                               for i in range(1, 7)})
    return {
        "ishigami": (ish, lambda x: ishigami(x[0], x[1], x[2]), ishigami_indices()),
        "sommerfeld": _sommerfeld_case(),
        "sobol_g6": (g, sobol_g, sobol_g_indices()),
    }


def _first_below(ns, errors, tol):
    for n, e in zip(ns, errors):
        if e <= tol:
            return int(n)
    return None


def study(reps: int) -> dict:
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, (space, f, exact) in cases().items():
            t0 = time.perf_counter()
            d = space.dimension
            res = {"dimension": d, "mean": {}, "sobol": {}}
            ns = [2**k for k in range(4, 17)]
            for method in ("mc", "lhs", "sobol"):
                rms = []
                for n in ns:
                    err = [create_design(space, method, n, seed=s).physical for s in range(reps)]
                    err = [(f(x).mean() / exact["mean"] - 1) for x in err]
                    rms.append(float(np.sqrt(np.mean(np.square(err)))))
                res["mean"][method] = {"n": ns, "rms_rel_error": rms,
                                       "runs_for_1pct": _first_below(ns, rms, 0.01)}
            base = [2**k for k in range(5, 15)]
            rms = []
            for nb in base:
                errs = []
                for s in range(reps):
                    des = create_design(space, "saltelli", nb, seed=s)
                    r = sobol_indices(space, des, f(des.physical), n_bootstrap=2, seed=s)
                    errs.append(max(np.abs(r.first - exact["first"]).max(),
                                    np.abs(r.total - exact["total"]).max()))
                rms.append(float(np.sqrt(np.mean(np.square(errs)))))
            runs = [nb * (d + 2) for nb in base]
            res["sobol"]["saltelli"] = {"n": runs, "rms_max_error": rms,
                                        "runs_for_0.02": _first_below(runs, rms, 0.02)}
            pce_ns = ([20, 30, 40, 60, 80, 100, 150, 200, 300] if d <= 3
                      else [50, 100, 200, 400, 800])
            rms_mean, rms_s = [], []
            for n in pce_ns:
                em, es = [], []
                for s in range(reps):
                    x = create_design(space, "lhs", n, seed=s).physical
                    p = fit_pce(space.to_germ(x), f(x), space.germ(), method="lars",
                                max_order=14 if d <= 3 else 6)
                    em.append(p.mean / exact["mean"] - 1)
                    es.append(max(np.abs(p.sobol_first() - exact["first"]).max(),
                                  np.abs(p.sobol_total() - exact["total"]).max()))
                rms_mean.append(float(np.sqrt(np.mean(np.square(em)))))
                rms_s.append(float(np.sqrt(np.mean(np.square(es)))))
            res["mean"]["pce_lars"] = {"n": pce_ns, "rms_rel_error": rms_mean,
                                       "runs_for_1pct": _first_below(pce_ns, rms_mean, 0.01)}
            res["sobol"]["pce_lars"] = {"n": pce_ns, "rms_max_error": rms_s,
                                        "runs_for_0.02": _first_below(pce_ns, rms_s, 0.02)}
            res["seconds"] = time.perf_counter() - t0
            out[name] = res
            print(name, flush=True)
            print(json.dumps({k: {m: v.get("runs_for_1pct", v.get("runs_for_0.02"))
                                        for m, v in res[k].items()}
                                    for k in ("mean", "sobol")}), f"{res['seconds']:.0f} s",
                  flush=True)
    return out


def plot(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(results), figsize=(5 * len(results), 7.5),
                             constrained_layout=True)
    for j, (name, res) in enumerate(results.items()):
        ax = axes[0, j]
        for m, v in res["mean"].items():
            ax.loglog(v["n"], v["rms_rel_error"], "o-", ms=3, label=m)
        ax.axhline(0.01, color="k", ls=":", lw=1)
        ax.set(title=f"{name}: mean", xlabel="model runs N", ylabel="RMS relative error")
        ax.legend(fontsize=8)
        ax = axes[1, j]
        for m, v in res["sobol"].items():
            ax.loglog(v["n"], v["rms_max_error"], "o-", ms=3, label=m)
        ax.axhline(0.02, color="k", ls=":", lw=1)
        ax.set(title=f"{name}: Sobol indices", xlabel="model runs N",
               ylabel="RMS of max |error| (first, total)")
        ax.legend(fontsize=8)
    path.parent.mkdir(exist_ok=True)
    fig.savefig(path, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=10)
    args = ap.parse_args()
    results = study(args.reps)
    (HERE / "results.json").write_text(json.dumps(results, indent=1))
    plot(results, HERE / "figures" / "convergence.png")


if __name__ == "__main__":
    main()
