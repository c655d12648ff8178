"""Campaign statistics: moments, quantiles, convergence against N, PCE and Sobol indices."""

from __future__ import annotations

import numpy as np
import xarray as xr

from uqrotor.campaign.config import Campaign, _min_pce_samples
from uqrotor.errors import InvalidInputError
from uqrotor.uq.polynomial_chaos import fit_pce
from uqrotor.uq.runner import sample_rng
from uqrotor.uq.sensitivity import morris_screening, sobol_indices


def _scalar_qois(ds: xr.Dataset) -> list[str]:
    return [str(n) for n, v in ds.data_vars.items()
            if v.dims == ("sample",) and not str(n).startswith("input_")
            and n not in ("status", "message") and np.issubdtype(v.dtype, np.floating)]


def _convergence_grid(n: int, points: int) -> np.ndarray:
    lo = min(8, n)
    grid = np.unique(np.round(np.geomspace(lo, n, points)).astype(np.int64))
    return grid


def campaign_statistics(ds: xr.Dataset, campaign: Campaign) -> xr.Dataset:
    """Add statistics, convergence against N, PCE and Sobol indices to a campaign dataset.

    Added variables (over ``qoi``; failed samples are excluded, ``n_ok`` says how many
    remain): ``mean``, ``std``, ``quantile_value`` (``qoi, quantile``), ``deterministic`` (the
    model at the nominal parameters), ``convergence_mean``, ``convergence_std``,
    ``convergence_mean_halfwidth`` (``qoi, n_runs``; the first N successful samples in
    design order, 95 % normal half-width ``1.96 std / sqrt(N)``); with ``[pce]``: ``pce_mean``,
    ``pce_std``, ``pce_loo_error``, ``pce_quantile_value``, ``pce_order``, ``pce_terms`` and
    ``sensitivity_first``, ``sensitivity_total`` (``qoi, parameter``) from the coefficients;
    with a ``saltelli`` design the sensitivity variables come from SALib with
    ``_ci_low``/``_ci_high``; with ``[pce] convergence = true`` also
    ``convergence_sensitivity_first``/``_total`` (``qoi, n_runs, parameter``, PCE refitted on
    the first N runs, NaN below the PCE's minimum); with a ``morris`` design
    ``morris_mu_star``, ``morris_sigma``, ``morris_mu_star_ci``.
    Quadrature designs use the quadrature weights for ``mean``/``std``.
    """
    qois = _scalar_qois(ds)
    ok = ds["status"].values == 0
    names = list(campaign.space.uncertain)
    qarr = np.array(qois, dtype=object)
    probs = np.array(campaign.quantiles)
    mean, std, n_ok = np.full(len(qois), np.nan), np.full(len(qois), np.nan), np.zeros(
        len(qois), dtype=np.int64)
    qv = np.full((len(qois), probs.size), np.nan)
    grid = _convergence_grid(max(int(ok.sum()), 1), campaign.convergence_points)
    cmean = np.full((len(qois), grid.size), np.nan)
    cstd = np.full_like(cmean, np.nan)
    weights = campaign.design.weights
    for k, q in enumerate(qois):
        y = ds[q].values
        good = ok & np.isfinite(y)
        n_ok[k] = int(good.sum())
        if not n_ok[k]:
            continue
        yg = y[good]
        if weights is not None:
            w = weights[good] / weights[good].sum()
            mean[k] = float(np.sum(w * yg))
            std[k] = float(np.sqrt(max(np.sum(w * yg**2) - mean[k] ** 2, 0.0)))
        else:
            mean[k] = float(yg.mean())
            std[k] = float(yg.std(ddof=1)) if yg.size > 1 else 0.0
        qv[k] = np.quantile(yg, probs)
        for j, m in enumerate(grid):
            if m <= yg.size:
                cmean[k, j] = yg[:m].mean()
                cstd[k, j] = yg[:m].std(ddof=1) if m > 1 else 0.0
    # deterministic value at the nominal parameters (own stream, outside the sample keys)
    det = np.full(len(qois), np.nan)
    if campaign.deterministic:
        try:
            nominal = campaign.build_model().evaluate(campaign.space.nominal(),
                                                      sample_rng(campaign.seed, 2**32 - 2))
            for k, q in enumerate(qois):
                if q in nominal and np.ndim(nominal[q]) == 0:
                    det[k] = float(nominal[q])
        except Exception:  # noqa: BLE001 - a failed nominal run leaves NaN (report: n/a)
            pass
    unit = {q: ds[q].attrs.get("units", "1") for q in qois}
    out = ds.assign_coords(qoi=("qoi", qarr), quantile=("quantile", probs, {
        "units": "1", "long_name": "probability level"}), n_runs=("n_runs", grid, {
            "units": "1", "long_name": "number of model runs"}))
    if names:
        out = out.assign_coords(parameter=("parameter", np.array(names, dtype=object)))

    def var(dims, data, long_name, units="mixed: see the QoI"):
        return (dims, data, {"units": units, "long_name": long_name})

    out["n_ok"] = var(("qoi",), n_ok, "successful samples used", "1")
    out["mean"] = var(("qoi",), mean, "sample mean")
    out["std"] = var(("qoi",), std, "sample standard deviation")
    out["quantile_value"] = var(("qoi", "quantile"), qv, "empirical quantile")
    out["deterministic"] = var(("qoi",), det, "model at the nominal parameters")
    out["convergence_mean"] = var(("qoi", "n_runs"), cmean, "mean of the first N runs")
    out["convergence_std"] = var(("qoi", "n_runs"), cstd, "std of the first N runs")
    out["convergence_mean_halfwidth"] = var(("qoi", "n_runs"),
                                            1.96 * cstd / np.sqrt(grid)[None, :],
                                            "95 % half-width of the mean of the first N runs")
    out["qoi_units"] = var(("qoi",), np.array([unit[q] for q in qois], dtype=object),
                           "units of each QoI", "-")
    out.attrs["design_method"] = campaign.design.method
    out.attrs["model_name"] = campaign.model_name
    out.attrs["campaign_name"] = campaign.name
    out.attrs["sensitivity_method"] = "none"
    d = len(names)
    s1 = np.full((len(qois), d), np.nan)
    st = np.full_like(s1, np.nan)
    lo1, hi1, lot, hit = (np.full_like(s1, np.nan) for _ in range(4))
    if campaign.pce is not None and d:
        pce_qois = campaign.pce["qois"] or qois
        pm, ps, ploo = (np.full(len(qois), np.nan) for _ in range(3))
        pq = np.full((len(qois), probs.size), np.nan)
        # surrogate sampling stream: a key of length 2, never a sample's (i,)
        prng = np.random.default_rng(np.random.SeedSequence(campaign.seed,
                                                            spawn_key=(2**32 - 1, 1)))
        porder, pterms = np.full(len(qois), -1), np.zeros(len(qois), dtype=np.int64)
        cs1 = np.full((len(qois), grid.size, d), np.nan)
        cst = np.full_like(cs1, np.nan)
        x = np.stack([ds[f"input_{n}"].values for n in names])
        for k, q in enumerate(qois):
            if q not in pce_qois:
                continue
            y = ds[q].values
            good = ok & np.isfinite(y)
            if good.sum() < 2 or (campaign.design.weights is not None and not good.all()):
                continue  # quadrature needs every node
            try:
                fit = fit_pce(campaign.space.to_germ(x[:, good]), y[good],
                              campaign.space.germ(), method=campaign.pce["method"],
                              order=campaign.pce["order"], max_order=campaign.pce["max_order"],
                              q_norm=campaign.pce["q_norm"], weights=campaign.design.weights,
                              parameter_names=tuple(names), selection=campaign.pce["selection"])
            except InvalidInputError:
                continue
            pm[k], ps[k], ploo[k] = fit.mean, fit.std, fit.loo_error
            porder[k], pterms[k] = fit.order, fit.coefficients.size
            pq[k] = fit.quantiles(probs, prng, n_samples=100_000)
            s1[k], st[k] = fit.sobol_first(), fit.sobol_total()
            if campaign.pce["convergence"] and campaign.design.weights is None:
                need = _min_pce_samples(campaign.pce, d)[0]
                zg, yg = campaign.space.to_germ(x[:, good]), y[good]
                for j, m in enumerate(grid):
                    if m < need or m > yg.size:
                        continue
                    try:
                        sub = fit_pce(zg[:, :m], yg[:m], campaign.space.germ(),
                                      method=campaign.pce["method"],
                                      order=campaign.pce["order"],
                                      max_order=campaign.pce["max_order"],
                                      q_norm=campaign.pce["q_norm"],
                                      selection=campaign.pce["selection"])
                    except InvalidInputError:
                        continue
                    cs1[k, j], cst[k, j] = sub.sobol_first(), sub.sobol_total()
        out["pce_mean"] = var(("qoi",), pm, "PCE mean")
        out["pce_std"] = var(("qoi",), ps, "PCE standard deviation")
        out["pce_loo_error"] = var(("qoi",), ploo, "PCE relative leave-one-out error", "1")
        out["pce_quantile_value"] = var(("qoi", "quantile"), pq,
                                        "quantile of 1e5 PCE surrogate samples")
        out["pce_order"] = var(("qoi",), porder, "PCE degree (-1: no fit)", "1")
        out["pce_terms"] = var(("qoi",), pterms, "PCE retained terms", "1")
        if campaign.pce["convergence"]:
            dims3 = ("qoi", "n_runs", "parameter")
            out["convergence_sensitivity_first"] = var(
                dims3, cs1, "PCE first-order Sobol index from the first N runs", "1")
            out["convergence_sensitivity_total"] = var(
                dims3, cst, "PCE total Sobol index from the first N runs", "1")
        out.attrs["pce_method"] = campaign.pce["method"]
        out.attrs["sensitivity_method"] = "pce"
    # bootstrap settings of the sampling-based estimators (Saltelli-Jansen, Morris)
    boot = {"n_bootstrap": campaign.sensitivity.get("n_bootstrap", 200),
            "confidence": campaign.sensitivity.get("confidence", 0.95), "seed": campaign.seed}
    if campaign.design.method == "saltelli" and d:
        out.attrs["sensitivity_interval"] = ("replicates" if campaign.design.replicates > 1
                                             else "bootstrap")
        out.attrs["design_replicates"] = int(campaign.design.replicates)
        for k, q in enumerate(qois):
            y = ds[q].values
            if not np.all(ok & np.isfinite(y)):
                continue  # the estimator needs every run of the design
            r = sobol_indices(campaign.space, campaign.design, y, **boot)
            s1[k], st[k] = r.first, r.total
            lo1[k], hi1[k] = r.first_ci.T
            lot[k], hit[k] = r.total_ci.T
        out.attrs["sensitivity_method"] = "saltelli-jansen"
    if campaign.design.method == "morris" and d:
        mu = np.full((len(qois), d), np.nan)
        sg, ci = np.full_like(mu, np.nan), np.full_like(mu, np.nan)
        for k, q in enumerate(qois):
            y = ds[q].values
            if not np.all(ok & np.isfinite(y)):
                continue  # elementary effects need every run of a trajectory
            r = morris_screening(campaign.space, campaign.design, y, **boot)
            mu[k], sg[k], ci[k] = r.mu_star, r.sigma, r.mu_star_ci
        dims = ("qoi", "parameter")
        note = "QoI units per unit step of the input's probability (unit space)"
        out["morris_mu_star"] = var(dims, mu, "Morris mean absolute elementary effect", note)
        out["morris_sigma"] = var(dims, sg, "Morris elementary effect std", note)
        out["morris_mu_star_ci"] = var(dims, ci, "half-width of the mu* bootstrap interval",
                                       note)
    if out.attrs["sensitivity_method"] != "none":
        dims = ("qoi", "parameter")
        out["sensitivity_first"] = var(dims, s1, "first-order Sobol index", "1")
        out["sensitivity_total"] = var(dims, st, "total Sobol index", "1")
        for nm, arr in (("first_ci_low", lo1), ("first_ci_high", hi1), ("total_ci_low", lot),
                        ("total_ci_high", hit)):
            out[f"sensitivity_{nm}"] = var(dims, arr, f"Sobol index {nm.replace('_', ' ')}",
                                           "1")
    return out
