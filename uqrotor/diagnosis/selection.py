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
    check_standard_errors,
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
    implausible : list of str
        Why the fitted parameters together are physically implausible
        (:func:`uqrotor.diagnosis.causes.implausibility`; empty: plausible).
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
    implausible: list[str] = field(default_factory=list)
    residual_by_kind: dict = field(default_factory=dict)
    residual_by_probe: dict = field(default_factory=dict)
    params: dict[str, float] = field(default_factory=dict)
    linear: list[float] = field(default_factory=list)
    beta: list[float] = field(default_factory=list)
    nfev: int = 0
    fit_status: int = 0
    tolerance_parameters: list[dict] = field(default_factory=list)
    tolerance_params: dict[str, float] = field(default_factory=dict)
    band_check: dict | None = None
    refined: bool = False

    @property
    def model_params(self) -> dict[str, float]:
        """The cause's forward-model parameters (linear cause amplitude included): what the
        extended rig gets."""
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
@dataclass
class Views:
    """The views of a diagnosis: ``train`` (fitted run, or speeds not held out), ``test``
    (the data not fitted, or None), ``all``; fits run on these, their scores on the twins
    ``train_s``, ``test_s``, ``all_s`` that add the model's speed-scale nuisance (the same
    objects without it). Unpacks as ``train, test, all, fitted, tested``."""

    train: View
    test: View | None
    all: View
    fitted: str
    tested: str
    train_s: View
    test_s: View | None
    all_s: View

    def __iter__(self):
        return iter((self.train, self.test, self.all, self.fitted, self.tested))


def _views(lik: RunLikelihood, fit_run: int | None, holdout: float) -> Views:
    rr = lik.obs.rows
    n_runs = len(lik.runs)
    names = lik.obs.run_names
    scaled = lik.has_scale

    def make(train_rows, test_rows, fitted, tested):
        out = {}
        for tag, sc in (("", False), ("_s", True)):
            if tag and not scaled:
                out.update(train_s=out["train"], test_s=out["test"], all_s=out["all"])
                break
            all_v = lik.view("all" + tag, np.ones(lik.obs.n_rows, dtype=bool), scale=sc)
            if train_rows is None:
                out.update({"train" + tag: all_v, "test" + tag: None, "all" + tag: all_v})
                continue
            tr = lik.view("fit" + tag, train_rows, scale=sc)
            te = lik.view("test" + tag, test_rows, fixed_from=tr, scale=sc)
            out.update({"train" + tag: tr, "test" + tag: te, "all" + tag: all_v})
        return Views(out["train"], out["test"], out["all"], fitted, tested, out["train_s"],
                     out["test_s"], out["all_s"])

    if n_runs >= 2:
        f = 0 if fit_run is None else fit_run
        others = ", ".join(n for i, n in enumerate(names) if i != f)
        return make(rr["run"] == f, rr["run"] != f, names[f], others)
    if holdout <= 0:
        return make(None, None, names[0], "")
    # one run: interleaved held-out speeds among those with readings, never the first or
    # the last (the fit interpolates, it does not extrapolate)
    sp = rr["speed_index"]
    speeds = np.unique(sp[sp >= 0])
    m = min(int(round(holdout * speeds.size)), max(speeds.size - 2, 0))
    held = np.zeros(rr["run"].size, dtype=bool)
    pick = np.zeros(0, dtype=int)
    if m > 0:
        pick = np.unique(np.round(np.linspace(1, speeds.size - 2, m)).astype(int))
        held = np.isin(sp, speeds[pick])
    if not held.any():
        return make(None, None, names[0], "")
    return make(~held, held,
                f"{names[0]} ({int((~np.isin(speeds, speeds[pick])).sum())} speeds)",
                f"{names[0]} ({int(pick.size)} held-out speeds)")


def _scored(lik: RunLikelihood, views: Views, f_train, f_all, linear=()):
    """Scores of a fit pair on the scoring views: ``(all, test)``: the fit on all rows with
    its evaluation on ``all_s`` (penalty kept), and the tested-data evaluation of the fit on
    the fitted view (nuisances carried from its ``train_s`` evaluation)."""
    import dataclasses

    lin = tuple(linear)
    if views.all_s is views.all:
        s_all = f_all
    else:
        s_all = dataclasses.replace(f_all, evaluation=lik.evaluate(
            views.all_s, f_all.params, linear=lin))
    ev_test = None
    if views.test_s is not None and f_train.evaluation.status == 0:
        tr = (f_train.evaluation if views.train_s is views.train else
              lik.evaluate(views.train_s, f_train.params, linear=lin))
        ev_test = lik.evaluate(views.test_s, f_train.params, fixed_beta=tr.beta, linear=lin,
                               fixed_linear=tr.linear if lin else None)
    return s_all, ev_test


def _gain(test: View, before, after, fitted: str, tested: str) -> dict:
    """Gain on the tested data with a paired bootstrap interval over its speeds.

    The gain is the fraction of the nominal model's *excess* misfit on the tested data that
    the fit removes, ``(chi2_before - chi2_after) / (chi2_before - e)``, where ``e`` is the
    misfit a correct model leaves, ``min(chi2_after, dof)`` (``dof`` = tested rows minus the
    nuisances profiled on them): the same measure as the explained fraction on all data.
    A fit that brings the unfitted run down to its noise level has a gain of 1; the noise
    part of the misfit, which no model can remove, does not count against it. Without an
    excess (``chi2_before <= e``) it is the plain ratio ``1 - chi2_after / chi2_before``.
    """
    n = test.n_data
    b2 = before.residual[:n] ** 2
    a2 = after.residual[:n] ** 2
    dof = max(1, n - int(test.free.size))

    def frac_of(sb, sa, e):
        # a nominal misfit already at the noise level (no excess): the plain chi2 ratio,
        # which keeps the sign (a fit that makes the tested run worse is a contradiction)
        floor = np.minimum(sa, e)
        with np.errstate(divide="ignore", invalid="ignore"):
            return (sb - sa) / np.where(sb > floor, sb - floor, sb)

    frac = float(frac_of(np.float64(before.chi2), np.float64(after.chi2), float(dof))) \
        if before.chi2 > 0 else math.nan
    groups, inv = np.unique(test.groups[:n], return_inverse=True)
    gb = np.bincount(inv, weights=b2, minlength=groups.size)
    ga = np.bincount(inv, weights=a2, minlength=groups.size)
    cnt = np.bincount(inv, minlength=groups.size).astype(float)
    rng = np.random.default_rng(_BOOT_SEED)
    idx = rng.integers(0, groups.size, size=(N_BOOTSTRAP, groups.size))
    sb, sa = gb[idx].sum(axis=1), ga[idx].sum(axis=1)
    boot = frac_of(sb, sa, dof / n * cnt[idx].sum(axis=1))
    boot = boot[np.isfinite(boot)]
    lo, hi = (np.quantile(boot, [0.025, 0.975]) if boot.size else (math.nan, math.nan))
    return {"fitted_run": fitted, "tested_run": tested, "chi2_before": float(before.chi2),
            "chi2_after": float(after.chi2), "dof": int(dof), "fraction": float(frac),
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
class _Fits:
    """A model fitted on the fitted view, evaluated on the tested view, fitted on all."""

    train: object            # FitResult
    test: object             # Evaluation (or None)
    all: object              # FitResult


@dataclass
class _Baseline:
    """The nominal model twice: ``screen`` with the (nonlinear) toleranced parameters at
    their nominal values, the reference of the candidates' screening fits; ``tol`` with them
    fitted inside their tolerance, the model the refined candidates must beat (the same as
    ``screen`` without such tolerances)."""

    screen: _Fits
    tol: _Fits
    cause: object            # the pseudo-cause of the toleranced parameters (or None)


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
    ftr = fit_cause(lik, _empty_cause(), train)
    fall = ftr if allv is train else fit_cause(lik, _empty_cause(), allv)
    s_all, ev_test = _scored(lik, views, ftr, fall)
    screen = _Fits(ftr, ev_test, s_all)
    if not tolerances:
        return _Baseline(screen, screen, None)
    tc = _tolerance_cause(list(tolerances.values()))
    pen = _penalty(tolerances)
    nominal = {p.name: p.nominal for p in tc.parameters}
    ftr = fit_cause(lik, tc, train, start=nominal, penalty=pen,
                    max_nfev=4 + 2 * len(tc.parameters))
    if band is not None and band.coefficients is not None and not train.fixed.size:
        guess = _surrogate_start(lik, train, band, tolerances)
        if any(abs(guess[k] - nominal[k]) > 0 for k in guess):
            alt = fit_cause(lik, tc, train, start=guess, penalty=pen,
                            max_nfev=4 + 2 * len(tc.parameters))
            if alt.chi2 < ftr.chi2:
                ftr = alt
    fall = ftr if allv is train else fit_cause(lik, tc, allv, start=ftr.params, penalty=pen)
    s_all, ev_test = _scored(lik, views, ftr, fall)
    return _Baseline(screen, _Fits(ftr, ev_test, s_all), tc)


def _empty_cause():
    from uqrotor.diagnosis.causes import Cause

    return Cause("nominal", "nominal", "the nominal rig", ())


def _score(res: CandidateResult, fit, allv: View, base_all, k: int) -> None:
    """chi2, BIC, delta BIC, adequacy, explained fraction of a fit on all rows, against the
    baseline fit ``base_all`` on all rows."""
    n = allv.n_data
    res.chi2, res.n_data, res.n_parameters = fit.chi2, n, k
    res.dof = n - allv.free.size + allv.prior.shape[0] - k
    res.bic = fit.chi2 + k * math.log(n)
    res.delta_bic = base_all.chi2 - res.bic
    res.adequacy_p = adequacy_p(fit.chi2, res.dof)
    res.explained_fraction = _excess(base_all.chi2, fit.chi2, res.dof + k)


def _seal_reference(lik: RunLikelihood) -> float:
    """The forward model's seal reference speed, rad/s (NaN for a model without one)."""
    return float(getattr(getattr(lik, "model", None), "seal_reference_speed", math.nan))


def _implausible(lik: RunLikelihood, cause, params: dict[str, float],
                 rows: list[dict]) -> list[str]:
    from uqrotor.diagnosis.causes import implausibility

    return implausibility(cause, params, _seal_reference(lik),
                          {r["name"]: r["interval"] for r in rows})


def _status(res: CandidateResult, significance: float, screened_only: bool = False) -> None:
    why = []
    if not res.delta_bic >= significance:
        why.append(f"delta BIC {res.delta_bic:.1f} < {significance:g}")
    elif screened_only:
        why.append("screened with the toleranced parameters at nominal only (not among the "
                   "best, not refitted with them)")
    bound = [p["name"] for p in res.parameters if p["at_bound"]]
    if bound:
        why.append(f"{', '.join(bound)} at the prior bound (outside physical plausibility)")
    why.extend(res.implausible)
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


def _fill(res: CandidateResult, lik, cause_names, fit, allv, base_all, k, tolerances,
          rows) -> None:
    ev = fit.evaluation
    _score(res, fit, allv, base_all, k)
    res.parameters = [r for r in rows if r["name"] in cause_names]
    res.tolerance_parameters = [r for r in rows if r["name"] not in cause_names]
    res.params = {n: v for n, v in fit.params.items() if n in cause_names}
    res.tolerance_params = {n: v for n, v in fit.params.items() if n not in cause_names}
    res.linear = [float(v) for v in ev.linear]
    res.beta = [float(v) for v in ev.beta]
    res.residual_by_kind = lik.kind_breakdown(allv, ev)
    res.residual_by_probe = lik.probe_breakdown(allv, ev)


def _first_fit(lik: RunLikelihood, cause, view: View, *, standard_errors: bool):
    """A cause's first fit: :func:`fit_cause` with its generic multi-start design, plus the
    cause's physically placed starts (:func:`uqrotor.diagnosis.causes.start_points`, e.g.
    housing modes across the measured speed range) when it has them: every start is scored
    on ``view`` and the local fit runs from the best one with the generic budget."""
    from uqrotor.diagnosis.causes import start_points
    from uqrotor.diagnosis.inference import _starts

    top = max(float(np.max(np.asarray(r["speed"].values, dtype=float))) for r in lik.runs)
    extra = start_points(cause, top, _seal_reference(lik))
    if not extra:
        return fit_cause(lik, cause, view, standard_errors=standard_errors)
    linear = tuple(getattr(cause, "linear", ()))
    nl = [p for p in cause.parameters if p.name not in linear]
    x0 = np.array([to_unit(p, p.start) for p in nl])
    design = [{p.name: from_unit(p, xi) for p, xi in zip(nl, x, strict=True)}
              for x in _starts(nl, x0)] + extra
    best = min(design, key=lambda st: _penalised_cost(lik, view, st, {}, linear))
    return fit_cause(lik, cause, view, start=best, max_nfev=4 + 2 * len(nl),
                     standard_errors=standard_errors)


def _fit_candidate(lik: RunLikelihood, cause, views, base: _Baseline,
                   tolerances: dict[str, Tolerance], significance: float) -> CandidateResult:
    """Screening fit of one applicable cause (the toleranced parameters at nominal): fit on
    the fitted view, predict the tested view, refit on all; scores against the screening
    baseline."""
    train, test, allv, fitted, tested = views
    linear = tuple(getattr(cause, "linear", ()))
    res = CandidateResult(cause.name, cause.kind, cause.description, "fitted",
                          notes=list(getattr(cause, "notes", ())))
    k = len(cause.parameters)
    try:
        f_train = _first_fit(lik, cause, train, standard_errors=allv is train)
        nfev = f_train.nfev
        if allv is train:
            f_all = f_train
        else:
            start = f_train.params if f_train.evaluation.status == 0 else None
            f_all = fit_cause(lik, cause, allv, start=start)
            nfev += f_all.nfev
    except (InvalidInputError, ConfigError) as exc:
        res.status, res.reason = "failed", f"{type(exc).__name__}: {exc}"
        return res
    res.nfev, res.fit_status = nfev, f_all.status
    if f_all.evaluation.status != 0 or not math.isfinite(f_all.evaluation.chi2):
        res.status = "failed"
        res.reason = (f"the forward model failed at the fitted parameters: "
                      f"{f_all.evaluation.message}")
        return res
    if (base.screen.all.chi2 - f_all.evaluation.chi2 - k * math.log(allv.n_data)
            >= significance):           # a candidate that may be named: its errors checked
        res.notes += check_standard_errors(lik, cause, allv, f_all)
    rows = _parameter_rows(cause, f_all, tolerances)
    _undetermined(lik, cause, f_all, allv, rows)
    s_all, ev_test = _scored(lik, views, f_train, f_all, linear)
    _fill(res, lik, set(cause.parameter_names), s_all, views.all_s, base.screen.all, k,
          tolerances, rows)
    if ev_test is not None and base.screen.test is not None:
        res.gain = _gain(views.test_s, base.screen.test, ev_test, fitted, tested)
    res.implausible = _implausible(lik, cause, f_all.params, rows)
    _status(res, significance, screened_only=base.cause is not None)
    return res


#: iterations of the joint refit with the toleranced parameters, ``a + b n`` on the fitted
#: view and ``c + d n`` on all rows (n its nonlinear parameters): ``(a, b, c, d)``. More
#: buys nothing (laval-viscosity-0: (4, 2, 4, 2) scored chi2 1063.5 / 1024.2 for viscosity /
#: thermal at 1.7x the model runs, (4, 1, 2, 0) 1051.0 / 1016.3: the fits optimise the views
#: without the speed-scale nuisance, the scores include it); the start is what matters
REFINE_ITERATIONS = (4, 1, 2, 0)


def _penalised_cost(lik: RunLikelihood, view: View, params: dict[str, float],
                    penalty: dict[str, tuple[float, float]], linear=()) -> float:
    """chi2 of ``params`` on ``view`` plus the tolerance penalty (inf when the model fails):
    the score of a start point."""
    ev = lik.evaluate(view, params, linear=tuple(linear))
    if ev.status != 0 or not math.isfinite(ev.chi2):
        return math.inf
    return float(ev.chi2 + sum(((params[n] - mu) / sd) ** 2
                               for n, (mu, sd) in penalty.items() if n in params))


def _refine(lik: RunLikelihood, cause, res: CandidateResult, views, base: _Baseline,
            tolerances: dict[str, Tolerance], significance: float) -> None:
    """Refit a screened candidate jointly with the toleranced parameters (penalised by their
    tolerance): on the fitted view (then the tested view predicted with both), and on all
    rows; scores and gain against the tolerance-fitted baseline, so that the scatter within
    tolerance is charged to neither (the band is linear, the scatter near a resonance is
    not)."""
    import dataclasses

    train, test, allv, fitted, tested = views
    own = set(cause.parameter_names)
    extra = [p for p in base.cause.parameters if p.name not in own]
    joint = dataclasses.replace(cause, parameters=tuple(cause.parameters) + tuple(extra))
    linear = tuple(getattr(cause, "linear", ()))
    pen = {n: v for n, v in _penalty(tolerances).items() if n not in own}
    tol_train = {n: v for n, v in base.tol.train.params.items() if n not in own}
    tol_all = {n: v for n, v in base.tol.all.params.items() if n not in own}
    # two starts: the toleranced parameters where the baseline put them (often at the edge
    # of their box: the baseline pushes them to mimic the cause) and at their nominal (where
    # the cause was screened); the cheaper one (penalised chi2 on the fitted view) is used
    nominal = {p.name: p.nominal for p in extra}
    starts = [{**tol_train, **res.params}, {**nominal, **res.params}]
    for st in starts:
        for name in linear:
            st.pop(name, None)
    start = min(starts, key=lambda st: _penalised_cost(lik, train, st, pen, linear))
    k = len(cause.parameters)
    nj = len(joint.parameters) - len(linear)
    budget = REFINE_ITERATIONS[0] + REFINE_ITERATIONS[1] * nj
    f_train = fit_cause(lik, joint, train, start=start, penalty=pen, max_nfev=budget,
                        standard_errors=allv is train)
    if allv is train:
        f_all = f_train
    else:
        # from the fitted-run optimum, with the toleranced parameters both where the
        # baseline's all-runs fit put them and where the fitted-run fit did
        own_train = {n: v for n, v in f_train.params.items() if n in own}
        starts = [{**tol_all, **own_train}, dict(f_train.params)]
        start_all = min(starts, key=lambda st: _penalised_cost(lik, allv, st, pen, linear))
        f_all = fit_cause(lik, joint, allv, start=start_all, penalty=pen,
                          max_nfev=REFINE_ITERATIONS[2] + REFINE_ITERATIONS[3] * nj)
    res.nfev += f_train.nfev + (0 if allv is train else f_all.nfev)
    if f_all.evaluation.status != 0 or not math.isfinite(f_all.chi2):
        res.notes.append("the refit with the toleranced parameters failed: "
                         f"{f_all.evaluation.message}")
        res.supported = False
        res.reason = "the refit with the toleranced parameters failed"
        return
    res.notes += check_standard_errors(lik, joint, allv, f_all)
    rows = _parameter_rows(joint, f_all, tolerances)
    _undetermined(lik, joint, f_all, allv, rows)
    s_all, ev_test = _scored(lik, views, f_train, f_all, linear)
    _fill(res, lik, own, s_all, views.all_s, base.tol.all, k, tolerances, rows)
    res.gain = (_gain(views.test_s, base.tol.test, ev_test, fitted, tested)
                if ev_test is not None and base.tol.test is not None else None)
    res.refined = True
    res.notes.append("refitted jointly with the toleranced parameters "
                     f"({', '.join(p.name for p in extra)}) inside their tolerance")
    res.implausible = _implausible(lik, cause, f_all.params, rows)
    _status(res, significance)


def _baseline_result(lik, views, base: _Baseline, tolerances) -> CandidateResult:
    train, test, _, fitted, tested = views
    res = CandidateResult("nominal", "nominal", "the nominal rig model"
                          + (", toleranced parameters fitted inside their tolerance"
                             if base.cause is not None else ""), "baseline")
    fit = base.tol.all
    allv = views.all_s
    n = allv.n_data
    res.chi2, res.n_data = fit.chi2, n
    res.dof = n - allv.free.size + allv.prior.shape[0]
    res.bic, res.delta_bic = fit.chi2, 0.0
    res.adequacy_p = adequacy_p(fit.chi2, res.dof)
    res.beta = [float(v) for v in fit.evaluation.beta]
    res.params = dict(fit.params)
    if base.cause is not None:
        res.parameters = _parameter_rows(base.cause, fit, tolerances)
        res.notes.append(f"with the toleranced parameters at nominal: chi2 "
                         f"{base.screen.all.chi2:.1f}")
    res.residual_by_kind = lik.kind_breakdown(allv, fit.evaluation)
    res.residual_by_probe = lik.probe_breakdown(allv, fit.evaluation)
    if test is not None and base.tol.test is not None:
        res.gain = {"fitted_run": fitted, "tested_run": tested,
                    "chi2_before": base.tol.test.chi2, "chi2_after": base.tol.test.chi2,
                    "fraction": 0.0, "interval": [0.0, 0.0]}
    return res


def slow_roll_vectors(lik: RunLikelihood, params: dict[str, float], beta: np.ndarray
                      ) -> dict[tuple[int, int], tuple[complex, str]]:
    """Per (run, probe) the slow-roll vector [m] under a fit and how it was obtained: the mean
    over the run's slow-roll speeds of reading minus model (estimate mode), or the fitted
    nuisance."""
    lay, obs = lik.layout, lik.obs
    pred = lik.predict(params)
    f, a, _ = design(obs, lay, pred, onset_cap=lik.onset_cap, perp=lik._perp,
                     scale=lik._scale)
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
    params = {**cand.tolerance_params, **cand.params}
    pred = lik.predict(params)
    if int(getattr(pred, "status", 0)) != 0:
        raise InvalidInputError(f"the forward model failed for {cand.name}: {pred.message}")
    beta = np.asarray(cand.beta, dtype=float)
    sr = slow_roll_vectors(lik, params, beta)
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
        for c in lay.columns("model_scale"):       # the model's speed-scale nuisance
            if lik._shifted is not None and np.isfinite(beta[c]):
                n0, n1, dlt = lik._shifted
                h0 = np.asarray(n0.unbalance_response[r]) @ u + np.asarray(n0.fixed_response[r])
                h1 = np.asarray(n1.unbalance_response[r]) @ u + np.asarray(n1.fixed_response[r])
                x += -beta[c] * (h1 - h0) / dlt
                dc += -beta[c] * (np.asarray(n1.dc[r]) - np.asarray(n0.dc[r])) / dlt
        for c in lay.columns("probe_angle"):       # the sensing-angle nuisances
            name = lay.names[c][len("angle_offset["):-1]
            if name in lik.obs.probe_names[r] and np.isfinite(beta[c]):
                p = lik.obs.probe_names[r].index(name)
                perp = lik._perp
                x[:, p] += beta[c] * (np.asarray(perp.fixed_response[r])[:, p]
                                      + np.asarray(perp.unbalance_response[r])[:, p, :] @ u)
                dc[:, p] += beta[c] * np.asarray(perp.dc[r])[:, p]
        out.append({"x1": x, "dc": dc, "onset": float(pred.onset_speed),
                    "whirl": float(pred.whirl_frequency)})
    return out


def _nuisances(lik: RunLikelihood, params: dict[str, float], beta: np.ndarray) -> dict:
    """Residual unbalance per plane, slow roll per run and probe, dc references, probe
    angles within their tolerance."""
    lay, obs = lik.layout, lik.obs
    out = {"residual_unbalance": [], "slow_roll": [], "dc_reference": [], "probe_angle": [],
           "model_speed_scale": None}
    for c in lay.columns("model_scale"):
        out["model_speed_scale"] = float(beta[c])
    for c in lay.columns("probe_angle"):
        out["probe_angle"].append({"probe": lay.names[c][len("angle_offset["):-1],
                                   "angle_offset": float(beta[c]), "units": "rad"})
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
