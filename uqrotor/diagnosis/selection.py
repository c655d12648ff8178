"""Fitting the candidates for a verdict: views, baseline, candidate fits, gain, status.

The steps of :mod:`uqrotor.diagnosis.verdict` for one candidate (fit on one run, predict the
others, fit on all, score, status) and for the baseline (the nominal rig with its
toleranced parameters fitted inside their tolerance: the model the candidates must beat).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from uqrotor.diagnosis.inference import (
    RunLikelihood,
    View,
    adequacy_p,
    fit_cause,
    from_unit,
    to_unit,
)
from uqrotor.diagnosis.nuisance import KIND_1X_IM, KIND_1X_RE, design, slow_roll_mask
from uqrotor.diagnosis.tolerance import Tolerance, ToleranceBand
from uqrotor.errors import ConfigError, InvalidInputError

__all__ = ["CandidateResult", "N_BOOTSTRAP", "N_SURROGATE", "predicted_readings",
           "slow_roll_vectors"]

#: bootstrap resamples of the gain interval (fixed seed: deterministic)
N_BOOTSTRAP = 2000
_BOOT_SEED = 20_090_506


@dataclass
class CandidateResult:
    """One candidate cause: its fits, scores and status.

    Attributes
    ----------
    name, kind, description : str
    status : str
        ``"fitted"``, ``"skipped"`` (not applicable: ``reason``) or ``"failed"``
        (``reason``).
    reason : str
        Why skipped / failed, or why a fitted candidate is not supported ("" if it is).
    supported : bool
    parameters : list of dict
        ``name, value, interval [lo, hi] (95 %), std_error, units, nominal, at_bound,
        within_tolerance``.
    chi2, dof, bic, delta_bic, adequacy_p, explained_fraction : float
        On all runs.
    gain : dict or None
        ``fitted_run, tested_run, chi2_before, chi2_after, fraction, interval``.
    notes : list of str
    residual_by_kind, residual_by_probe : dict
        RMS residual / sigma (fit on all runs).
    """

    name: str
    kind: str
    description: str
    status: str
    reason: str = ""
    supported: bool = False
    parameters: list[dict] = field(default_factory=list)
    chi2: float = math.nan
    n_data: int = 0
    n_parameters: int = 0
    dof: int = 0
    bic: float = math.nan
    delta_bic: float = math.nan
    adequacy_p: float = math.nan
    explained_fraction: float = math.nan
    gain: dict | None = None
    notes: list[str] = field(default_factory=list)
    residual_by_kind: dict = field(default_factory=dict)
    residual_by_probe: dict = field(default_factory=dict)
    params: dict[str, float] = field(default_factory=dict)
    linear: list[float] = field(default_factory=list)
    beta: list[float] = field(default_factory=list)
    nfev: int = 0
    fit_status: int = 0
    tolerance_parameters: list[dict] = field(default_factory=list)
    band_check: dict | None = None

    @property
    def model_params(self) -> dict[str, float]:
        """Every forward-model parameter of the fit (linear cause amplitude included)."""
        out = dict(self.params)
        if len(self.linear) == 2:
            b = complex(*self.linear)
            out["bow_amplitude"] = abs(b)
            out["bow_angle"] = math.atan2(b.imag, b.real)
        return out

    def to_json(self) -> dict:
        def num(v):
            return None if v is None or not math.isfinite(v) else float(v)

        return {"name": self.name, "kind": self.kind, "description": self.description,
                "status": self.status, "reason": self.reason, "supported": self.supported,
                "delta_bic": num(self.delta_bic), "chi2": num(self.chi2), "dof": self.dof,
                "bic": num(self.bic), "adequacy_p": num(self.adequacy_p),
                "explained_fraction": num(self.explained_fraction),
                "gain": _json_gain(self.gain),
                "parameters": [_json_param(p) for p in self.parameters],
                "notes": self.notes, "residual_by_kind": self.residual_by_kind}


def _json_param(p: dict) -> dict:
    def num(v):
        return None if v is None or not math.isfinite(float(v)) else float(v)

    return {"name": p["name"], "value": num(p["value"]),
            "interval": [num(p["interval"][0]), num(p["interval"][1])],
            "units": p["units"], "std_error": num(p.get("std_error", math.nan)),
            "nominal": num(p.get("nominal", math.nan)), "at_bound": p.get("at_bound", False),
            "within_tolerance": p.get("within_tolerance", False)}


def _json_gain(g: dict | None) -> dict | None:
    if g is None:
        return None

    def num(v):
        return None if v is None or not math.isfinite(float(v)) else float(v)

    return {"fitted_run": g["fitted_run"], "tested_run": g["tested_run"],
            "chi2_before": num(g["chi2_before"]), "chi2_after": num(g["chi2_after"]),
            "fraction": num(g["fraction"]),
            "interval": [num(g["interval"][0]), num(g["interval"][1])]}


# ------------------------------------------------------------------------------------------
def _views(lik: RunLikelihood, fit_run: int | None, holdout: float
           ) -> tuple[View, View | None, View, str, str]:
    rr = lik.obs.rows
    n_runs = len(lik.runs)
    names = lik.obs.run_names
    all_view = lik.view("all", np.ones(lik.obs.n_rows, dtype=bool))
    if n_runs >= 2:
        f = 0 if fit_run is None else fit_run
        train = lik.view("fit", rr["run"] == f)
        test = lik.view("test", rr["run"] != f, fixed_from=train)
        others = ", ".join(n for i, n in enumerate(names) if i != f)
        return train, test, all_view, names[f], others
    if holdout <= 0:
        return all_view, None, all_view, names[0], ""
    # one run: interleaved held-out speeds among those with readings, never the first or
    # the last (the fit interpolates, it does not extrapolate)
    sp = rr["speed_index"]
    speeds = np.unique(sp[sp >= 0])
    m = min(int(round(holdout * speeds.size)), max(speeds.size - 2, 0))
    held = np.zeros(rr["run"].size, dtype=bool)
    if m > 0:
        pick = np.unique(np.round(np.linspace(1, speeds.size - 2, m)).astype(int))
        held = np.isin(sp, speeds[pick])
    if not held.any():
        return all_view, None, all_view, names[0], ""
    train = lik.view("fit", ~held)
    test = lik.view("test", held, fixed_from=train)
    return (train, test, all_view, f"{names[0]} ({int((~np.isin(speeds, speeds[pick])).sum())}"
            " speeds)", f"{names[0]} ({int(pick.size)} held-out speeds)")


def _gain(test: View, before, after, fitted: str, tested: str) -> dict:
    """Gain on the tested data with a paired bootstrap interval over its speeds."""
    b2 = before.residual[:test.n_data] ** 2
    a2 = after.residual[:test.n_data] ** 2
    frac = 1.0 - after.chi2 / before.chi2 if before.chi2 > 0 else math.nan
    groups, inv = np.unique(test.groups, return_inverse=True)
    gb = np.bincount(inv, weights=b2, minlength=groups.size)
    ga = np.bincount(inv, weights=a2, minlength=groups.size)
    rng = np.random.default_rng(_BOOT_SEED)
    idx = rng.integers(0, groups.size, size=(N_BOOTSTRAP, groups.size))
    sb, sa = gb[idx].sum(axis=1), ga[idx].sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        boot = 1.0 - sa / sb
    boot = boot[np.isfinite(boot)]
    lo, hi = (np.quantile(boot, [0.025, 0.975]) if boot.size else (math.nan, math.nan))
    return {"fitted_run": fitted, "tested_run": tested, "chi2_before": float(before.chi2),
            "chi2_after": float(after.chi2), "fraction": float(frac),
            "interval": [float(lo), float(hi)]}


def _parameter_rows(cause, fit, tolerances: dict[str, Tolerance]) -> list[dict]:
    linear = tuple(getattr(cause, "linear", ()))
    nl = [p for p in cause.parameters if p.name not in linear]
    rows = []
    for i, p in enumerate(nl):
        x, se = float(fit.x[i]), float(fit.std_error_x[i])
        value = from_unit(p, x)
        lo, hi = from_unit(p, x - 1.96 * se), from_unit(p, x + 1.96 * se)
        # derivative of the map for the 1-sigma error in physical units
        dv = (math.log(p.upper / p.lower) * value if p.transform == "log"
              else p.upper - p.lower)
        at_lo, at_hi = x <= 1e-3, x >= 1 - 1e-3
        nom = float(p.nominal)
        degenerate = (at_lo and nom <= p.lower * (1 + 1e-9)) or (
            at_hi and nom >= p.upper * (1 - 1e-9))
        tol = tolerances.get(p.name)
        rows.append({"name": p.name, "value": value, "interval": [lo, hi],
                     "std_error": dv * se, "units": p.units, "nominal": nom,
                     "at_bound": bool((at_lo or at_hi) and not degenerate),
                     "within_tolerance": bool(tol is not None and tol.contains(value)),
                     "has_tolerance": tol is not None, "bounds": [p.lower, p.upper]})
    if len(linear) == 2 and fit.evaluation.linear.size == 2:
        b = complex(*fit.evaluation.linear)
        cov = fit.evaluation.covariance[-2:, -2:]
        amp = abs(b)
        ang = math.atan2(b.imag, b.real)
        if amp > 0:
            g_a = np.array([b.real, b.imag]) / amp
            g_t = np.array([-b.imag, b.real]) / amp ** 2
            se_a = math.sqrt(max(g_a @ cov @ g_a, 0.0))
            se_t = math.sqrt(max(g_t @ cov @ g_t, 0.0))
        else:
            se_a = se_t = math.nan
        pa = next(p for p in cause.parameters if p.name == linear[0])
        pt = next(p for p in cause.parameters if p.name == linear[1])
        rows.append({"name": pa.name, "value": amp,
                     "interval": [max(amp - 1.96 * se_a, 0.0), amp + 1.96 * se_a],
                     "std_error": se_a, "units": pa.units, "nominal": float(pa.nominal),
                     "at_bound": bool(amp > pa.upper), "within_tolerance": False,
                     "has_tolerance": False, "bounds": [pa.lower, pa.upper]})
        rows.append({"name": pt.name, "value": ang,
                     "interval": [ang - 1.96 * se_t, ang + 1.96 * se_t], "std_error": se_t,
                     "units": pt.units, "nominal": float(pt.nominal), "at_bound": False,
                     "within_tolerance": False, "has_tolerance": False,
                     "bounds": [pt.lower, pt.upper]})
    return rows


def _excess(chi2_0: float, chi2: float, dof0: int) -> float:
    excess = chi2_0 - dof0
    return float((chi2_0 - chi2) / excess) if excess > 0 else math.nan


@dataclass
class _Baseline:
    """The nominal model with its toleranced parameters fitted inside their tolerance."""

    train: object            # FitResult on the fitted view
    test: object             # Evaluation on the tested view (or None)
    all: object              # FitResult on all rows
    cause: object            # the pseudo-cause of the tolerance parameters (or None)


def _tolerance_cause(tolerances: list[Tolerance]):
    """The toleranced parameters as a pseudo-cause (bounds: the uniform range, or 3 sd)."""
    from uqrotor.diagnosis.causes import Cause, Parameter

    params = []
    for t in tolerances:
        w = t.half_width if t.kind == "uniform" else 3.0 * t.half_width
        params.append(Parameter(t.name, t.units or "-", t.nominal - w, t.nominal + w, "linear",
                                t.nominal, f"{t.name} within its tolerance"))
    return Cause("nominal", "nominal", "the nominal rig, toleranced parameters inside their "
                 "tolerance", tuple(params))


def _penalty(tolerances: dict[str, Tolerance]) -> dict[str, tuple[float, float]]:
    return {n: (t.nominal, t.std) for n, t in tolerances.items()}


#: surrogate screening points of the tolerance box (the baseline fit's start)
N_SURROGATE = 256


def _surrogate_start(lik: RunLikelihood, view: View, band: ToleranceBand,
                     tolerances: dict[str, Tolerance]) -> dict[str, float]:
    """The tolerance-parameter point of the smallest penalised chi2 on the band's PCE
    surrogate (Halton points in the tolerance box plus the nominal)."""
    from scipy.stats import qmc

    tol = list(band.tolerances)
    d = len(tol)
    u = np.vstack([np.full((1, d), 0.5), qmc.Halton(d, scramble=False).random(N_SURROGATE)[1:]])
    lo = np.array([t.nominal - (t.half_width if t.kind == "uniform" else 3 * t.half_width)
                   for t in tol])
    hi = 2 * np.array([t.nominal for t in tol]) - lo
    pts = (lo + u * (hi - lo)).T                                   # (d, k)
    pred = band.surrogate(pts)                                     # (k, n)
    best, best_cost = None, math.inf
    for j in range(pts.shape[1]):
        pen = float(np.sum(((pts[:, j] - [t.nominal for t in tol])
                            / [t.std for t in tol]) ** 2))
        cost = lik.surrogate_chi2(view, pred[j]) + pen
        if cost < best_cost:
            best, best_cost = pts[:, j], cost
    return {t.name: float(v) for t, v in zip(tol, best, strict=True)}


def _fit_baseline(lik: RunLikelihood, views, tolerances: dict[str, Tolerance],
                  band: ToleranceBand | None = None) -> _Baseline:
    train, test, allv, _, _ = views
    if not tolerances:
        ftr = fit_cause(lik, _empty_cause(), train)
        fall = ftr if allv is train else fit_cause(lik, _empty_cause(), allv)
        ev_test = (lik.evaluate(test, {}, fixed_beta=ftr.evaluation.beta)
                   if test is not None else None)
        return _Baseline(ftr, ev_test, fall, None)
    tc = _tolerance_cause(list(tolerances.values()))
    pen = _penalty(tolerances)
    nominal = {p.name: p.nominal for p in tc.parameters}
    ftr = fit_cause(lik, tc, train, start=nominal, penalty=pen)
    if band is not None and band.coefficients is not None and not train.fixed.size:
        guess = _surrogate_start(lik, train, band, tolerances)
        if any(abs(guess[k] - nominal[k]) > 0 for k in guess):
            alt = fit_cause(lik, tc, train, start=guess, penalty=pen)
            if alt.chi2 < ftr.chi2:
                ftr = alt
    ev_test = (lik.evaluate(test, ftr.params, fixed_beta=ftr.evaluation.beta)
               if test is not None else None)
    fall = ftr if allv is train else fit_cause(lik, tc, allv, start=ftr.params, penalty=pen)
    return _Baseline(ftr, ev_test, fall, tc)


def _empty_cause():
    from uqrotor.diagnosis.causes import Cause

    return Cause("nominal", "nominal", "the nominal rig", ())


def _score(res: CandidateResult, fit, allv: View, base: _Baseline, k: int) -> None:
    """chi2, BIC, delta BIC, adequacy, explained fraction of a fit on all rows."""
    n = allv.n_data
    res.chi2, res.n_data, res.n_parameters = fit.chi2, n, k
    res.dof = n - allv.free.size + allv.prior.shape[0] - k
    res.bic = fit.chi2 + k * math.log(n)
    res.delta_bic = base.all.chi2 - res.bic
    res.adequacy_p = adequacy_p(fit.chi2, res.dof)
    res.explained_fraction = _excess(base.all.chi2, fit.chi2, res.dof + k)


def _status(res: CandidateResult, significance: float) -> None:
    why = []
    if not res.delta_bic >= significance:
        why.append(f"delta BIC {res.delta_bic:.1f} < {significance:g}")
    bound = [p["name"] for p in res.parameters if p["at_bound"]]
    if bound:
        why.append(f"{', '.join(bound)} at the prior bound (outside physical plausibility)")
    tol = [p for p in res.parameters if p["has_tolerance"]]
    if res.parameters and len(tol) == len(res.parameters) and all(
            p["within_tolerance"] for p in tol):
        why.append("every parameter lies within its stated tolerance (not a finding)")
    if res.gain is not None:
        g = res.gain
        if g["interval"][1] < 0:
            why.append(f"contradicted by {g['tested_run']}: gain {100 * g['fraction']:.0f} % "
                       f"(interval {100 * g['interval'][0]:.0f} to "
                       f"{100 * g['interval'][1]:.0f} %)")
        elif not g["fraction"] > 0:
            why.append(f"not confirmed by {g['tested_run']}: gain {100 * g['fraction']:.0f} %")
    res.supported = not why
    res.reason = "; ".join(why)


def _undetermined(lik, cause, fit, view, rows: list[dict]) -> None:
    """A parameter at a bound that the data do not determine (moving it to its nominal
    changes chi2 by < 1) is not a plausibility failure: it is reset to its nominal value and
    reported as undetermined (interval = the prior range)."""
    linear = tuple(getattr(cause, "linear", ()))
    nl = [p for p in cause.parameters if p.name not in linear]
    for i, p in enumerate(nl):
        row = rows[i]
        if not row["at_bound"]:
            continue
        trial = dict(fit.params)
        trial[p.name] = p.start
        ev = lik.evaluate(view, trial, linear=linear)
        if ev.status == 0 and ev.chi2 - fit.evaluation.chi2 < 1.0:
            fit.params[p.name] = p.start
            fit.x[i] = to_unit(p, p.start)
            fit.evaluation = ev
            row.update(value=p.start, interval=[p.lower, p.upper], std_error=math.inf,
                       at_bound=False, undetermined=True)


def _fit_candidate(lik: RunLikelihood, cause, views, base: _Baseline,
                   tolerances: dict[str, Tolerance], significance: float) -> CandidateResult:
    """Steps 1-3 of the module docstring for one applicable cause."""
    train, test, allv, fitted, tested = views
    linear = tuple(getattr(cause, "linear", ()))
    res = CandidateResult(cause.name, cause.kind, cause.description, "fitted",
                          notes=list(getattr(cause, "notes", ())))
    k = len(cause.parameters)
    try:
        f_train = fit_cause(lik, cause, train, standard_errors=allv is train)
        nfev = f_train.nfev
        ev_test = None
        if test is not None and f_train.evaluation.status == 0:
            ev_test = lik.evaluate(test, f_train.params, fixed_beta=f_train.evaluation.beta,
                                   linear=linear,
                                   fixed_linear=f_train.evaluation.linear if linear else None)
        if allv is train:
            f_all = f_train
        else:
            start = f_train.params if f_train.evaluation.status == 0 else None
            f_all = fit_cause(lik, cause, allv, start=start)
            nfev += f_all.nfev
    except (InvalidInputError, ConfigError) as exc:
        res.status, res.reason = "failed", f"{type(exc).__name__}: {exc}"
        return res
    ev = f_all.evaluation
    res.nfev, res.fit_status = nfev, f_all.status
    if ev.status != 0 or not math.isfinite(ev.chi2):
        res.status = "failed"
        res.reason = f"the forward model failed at the fitted parameters: {ev.message}"
        return res
    res.parameters = _parameter_rows(cause, f_all, tolerances)
    _undetermined(lik, cause, f_all, allv, res.parameters)
    ev = f_all.evaluation
    _score(res, f_all, allv, base, k)
    res.params = dict(f_all.params)
    res.linear = [float(v) for v in ev.linear]
    res.beta = [float(v) for v in ev.beta]
    res.residual_by_kind = lik.kind_breakdown(allv, ev)
    res.residual_by_probe = lik.probe_breakdown(allv, ev)
    if ev_test is not None and test is not None and base.test is not None:
        res.gain = _gain(test, base.test, ev_test, fitted, tested)
    _status(res, significance)
    return res


def _refine(lik: RunLikelihood, cause, res: CandidateResult, views, base: _Baseline,
            tolerances: dict[str, Tolerance], significance: float) -> None:
    """Refit a supported candidate jointly with the toleranced parameters (penalised by
    their tolerance) on all rows: the scatter within tolerance is then not charged to the
    cause's chi2 (the band is linear, the scatter near a resonance is not)."""
    import dataclasses

    _, _, allv, _, _ = views
    own = {p.name for p in cause.parameters}
    extra = [p for p in _tolerance_cause(list(tolerances.values())).parameters
             if p.name not in own]
    if not extra:
        return
    joint = dataclasses.replace(cause, parameters=tuple(cause.parameters) + tuple(extra))
    start = {**{p.name: p.nominal for p in extra}, **res.params}
    linear = tuple(getattr(cause, "linear", ()))
    for name in linear:
        start.pop(name, None)
    pen = {n: v for n, v in _penalty(tolerances).items() if n not in own}
    fit = fit_cause(lik, joint, allv, start=start, penalty=pen)
    if fit.evaluation.status != 0 or not fit.chi2 < res.chi2 + 1e-9:
        res.notes.append("refit with the toleranced parameters did not improve the fit")
        return
    rows = _parameter_rows(joint, fit, tolerances)
    k = len(cause.parameters)
    cause_rows = [r for r in rows if r["name"] in own]
    _score(res, fit, allv, base, k)
    res.parameters = cause_rows
    res.params = {n: v for n, v in fit.params.items() if n in own}
    res.tolerance_parameters = [r for r in rows if r["name"] not in own]
    res.linear = [float(v) for v in fit.evaluation.linear]
    res.beta = [float(v) for v in fit.evaluation.beta]
    res.residual_by_kind = lik.kind_breakdown(allv, fit.evaluation)
    res.residual_by_probe = lik.probe_breakdown(allv, fit.evaluation)
    res.notes.append("refitted jointly with the toleranced parameters "
                     f"({', '.join(p.name for p in extra)}) inside their tolerance")
    res.nfev += fit.nfev
    _status(res, significance)


def _baseline_result(lik, views, base: _Baseline, tolerances) -> CandidateResult:
    train, test, allv, fitted, tested = views
    res = CandidateResult("nominal", "nominal", "the nominal rig model, toleranced parameters "
                          "fitted inside their tolerance (band included)", "baseline")
    n = allv.n_data
    res.chi2, res.n_data = base.all.chi2, n
    res.dof = n - allv.free.size + allv.prior.shape[0]
    res.bic, res.delta_bic = base.all.chi2, 0.0
    res.adequacy_p = adequacy_p(base.all.chi2, res.dof)
    res.beta = [float(v) for v in base.all.evaluation.beta]
    res.params = dict(base.all.params)
    if base.cause is not None:
        res.parameters = _parameter_rows(base.cause, base.all, tolerances)
    res.residual_by_kind = lik.kind_breakdown(allv, base.all.evaluation)
    res.residual_by_probe = lik.probe_breakdown(allv, base.all.evaluation)
    if test is not None and base.test is not None:
        res.gain = {"fitted_run": fitted, "tested_run": tested,
                    "chi2_before": base.test.chi2, "chi2_after": base.test.chi2,
                    "fraction": 0.0, "interval": [0.0, 0.0]}
    return res


def slow_roll_vectors(lik: RunLikelihood, params: dict[str, float], beta: np.ndarray
                      ) -> dict[tuple[int, int], tuple[complex, str]]:
    """Per (run, probe) the slow-roll vector [m] under a fit and how it was obtained: the mean
    over the run's slow-roll speeds of reading minus model (estimate mode), or the fitted
    nuisance."""
    lay, obs = lik.layout, lik.obs
    pred = lik.predict(params)
    f, a, _ = design(obs, lay, pred, onset_cap=lik.onset_cap)
    model = f + a @ np.nan_to_num(np.asarray(beta, dtype=float))
    fitted = set(obs.fitted_slow_roll)
    out = {}
    for r, pnames in enumerate(obs.probe_names):
        for p in range(len(pnames)):
            if (r, p) in fitted:
                cols = [c for c in lay.columns("slow_roll") if lay.run_of[c] == r
                        and lay.probe_of[c] == p]
                out[(r, p)] = (complex(beta[cols[0]], beta[cols[1]]), "fitted")
                continue
            sel = obs.slow_roll & (obs.run == r) & (obs.probe == p)
            re_, im_ = sel & (obs.kind == KIND_1X_RE), sel & (obs.kind == KIND_1X_IM)
            if re_.any():
                out[(r, p)] = (complex(np.mean(obs.y[re_] - model[re_]),
                                       np.mean(obs.y[im_] - model[im_])), "slow-roll speeds")
    return out


def predicted_readings(lik: RunLikelihood, cand: CandidateResult) -> list[dict]:
    """A fit's prediction of every reading of every run (for reports and datasets).

    Returns, per run, ``x1`` (n_speed, n_probe) complex 1X [m] with the slow roll,
    ``dc`` (n_speed, n_probe) [m] with the fitted dc reference (NaN where the probe has no
    gap readings), ``onset`` [rad/s] (inf: stable) and ``whirl`` [Hz].
    """
    lay = lik.layout
    pred = lik.predict(cand.params)
    if int(getattr(pred, "status", 0)) != 0:
        raise InvalidInputError(f"the forward model failed for {cand.name}: {pred.message}")
    beta = np.asarray(cand.beta, dtype=float)
    sr = slow_roll_vectors(lik, cand.params, beta)
    out = []
    for r in range(len(lik.runs)):
        u = lay.added[r].astype(complex).copy()
        for jj, j in enumerate(lay.residual_planes):
            cols = [k for k in lay.columns("unbalance") if lay.plane_of[k] == j]
            v = beta[cols]
            u[j] += complex(*v) if np.all(np.isfinite(v)) else lay.stated[jj]
        x = np.asarray(pred.fixed_response[r]) + np.asarray(pred.unbalance_response[r]) @ u
        if len(cand.linear) == 2 and getattr(pred, "bow_response", None) is not None:
            x = x + np.asarray(pred.bow_response[r]) * complex(*cand.linear)
        for p in range(x.shape[1]):
            x[:, p] += sr.get((r, p), (0j, ""))[0]
        dc = np.full(x.shape, np.nan)
        for c in lay.columns("dc_reference"):
            if lay.run_of[c] == r and np.isfinite(beta[c]):
                p = lay.probe_of[c]
                dc[:, p] = np.asarray(pred.dc[r])[:, p] + beta[c]
        out.append({"x1": x, "dc": dc, "onset": float(pred.onset_speed),
                    "whirl": float(pred.whirl_frequency)})
    return out


def _nuisances(lik: RunLikelihood, params: dict[str, float], beta: np.ndarray) -> dict:
    """Residual unbalance per plane, slow roll per run and probe, dc references."""
    lay, obs = lik.layout, lik.obs
    out = {"residual_unbalance": [], "slow_roll": [], "dc_reference": []}
    planes = np.asarray(lik.model.planes, dtype=float)
    for jj, j in enumerate(lay.residual_planes):
        cols = [c for c in lay.columns("unbalance") if lay.plane_of[c] == j]
        u = complex(beta[cols[0]], beta[cols[1]])
        s = lay.stated[jj]
        out["residual_unbalance"].append({
            "position": float(planes[j]), "mass_radius": abs(u),
            "angle_deg": math.degrees(math.atan2(u.imag, u.real)),
            "stated_mass_radius": abs(s), "stated_angle_deg": math.degrees(
                math.atan2(s.imag, s.real)), "units": "kg m"})
    for (r, p), (s, how) in slow_roll_vectors(lik, params, beta).items():
        speeds = np.asarray(lik.runs[r]["speed"].values)[slow_roll_mask(lik.runs[r])]
        out["slow_roll"].append({
            "run": obs.run_names[r], "probe": obs.probe_names[r][p], "amplitude": abs(s),
            "phase_lag_deg": math.degrees(-math.atan2(s.imag, s.real)), "units": "m",
            "from": how, "slow_roll_speeds_rpm": [] if how == "fitted" else
            [float(v) * 30 / math.pi for v in speeds]})
    for c in lay.columns("dc_reference"):
        out["dc_reference"].append({"run": obs.run_names[lay.run_of[c]],
                                    "probe": obs.probe_names[lay.run_of[c]][lay.probe_of[c]],
                                    "value": float(beta[c]), "units": "m"})
    return out
