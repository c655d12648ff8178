"""Selection across runs, the verdict, and :func:`diagnose_runs` (issue 9 sec. 6).

For every candidate cause (:func:`uqrotor.diagnosis.causes.causes_for`) the procedure is

1. **fit on one run** (``fit_run``, default the first) - or, with one run, on the speeds not
   held out - and **predict the others**: the residual unbalance, the cause parameters (and
   a linear cause's amplitude) are carried over, the tested run's own dc references (and
   fitted slow rolls) are profiled again. The *gain* is ``1 - chi2_after / chi2_before`` of
   the tested data, before = the nominal model with its nuisances fitted the same way; its
   95 % interval comes from a paired bootstrap over the tested speeds (Smart, Friswell &
   Lees 2000: a model update is judged on data it was not fitted to);
2. **fit on all runs** (started from step 1): the parameters with 95 % intervals, chi2,
   ``BIC = chi2 + k ln N`` and ``delta BIC = BIC_nominal - BIC`` (k cause parameters, N data
   rows; nuisances are common to all candidates and cancel);
3. **status**: ``supported`` when ``delta BIC >= significance`` (10, "very strong" on Kass &
   Raftery's scale), no parameter at a prior bound away from its nominal (a fit that needs
   parameters outside physical plausibility), no implausible combination of parameters
   (:func:`uqrotor.diagnosis.causes.implausibility`: a seal whose established cross-coupling
   needs a fluid swirling faster than the shaft), not every parameter within its tolerance
   (no finding), and the tested data confirm it (gain > 0; an interval wholly below 0 is
   "contradicted").

Verdict:

* ``none``: no candidate supported and the nominal model (with the tolerance band) is
  adequate (goodness-of-fit p >= :data:`ADEQUACY_P`);
* ``unknown``: no candidate supported and the nominal model inadequate, or an effect the
  data establish (delta BIC >= significance) only with implausible parameters (even when the
  nominal model is adequate: a force the library lacks), or the best supported
  candidate inadequate and explaining less than :data:`EXPLAINED_FRACTION` of the nominal
  model's excess chi2 ``chi2_0 - dof``: nothing in the library explains the data; the
  remaining residual is shown per evidence kind and probe;
* ``ambiguous``: a second supported candidate within :data:`AMBIGUITY` of the best BIC: both
  are named, with the measurement whose predictions differ most between them
  (:func:`separating_measurement`);
* **nested candidates** (``Cause.nests``: ``thermal`` is ``viscosity`` at ``viscosity_beta =
  0``): the richer one is named over the one it contains only when its extra parameters
  earn what any cause must earn over the nominal model: a BIC advantage of at least
  ``significance`` over the nested cause, *after removing the one speed (or the one onset
  / whirl reading) that contributes most to it* (a jackknife, :func:`nested_evidence`). A
  speed-dependent viscosity changes every speed of a wide range; an advantage carried by a
  single speed - in the virtual rig's laval-viscosity-0 case one bin at the lightly damped
  (Q about 25) rotor mode, where the linear model's form error is largest - is a model
  error, not a finding. Jackknifed advantage below :data:`AMBIGUITY`: the richer cause is
  not supported (its extra parameter is not needed; with it at its nested value the BIC
  is simply worse by ``k ln N``); between :data:`AMBIGUITY` and ``significance`` with the
  nested cause supported: ``ambiguous``, both named;
* ``cause``: the best supported candidate, its parameters +- intervals.

The candidate fits run in parallel (joblib, ``workers``); each fit is deterministic, so the
result does not depend on the worker count.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from uqrotor.diagnosis.inference import RunLikelihood, adequacy_p
from uqrotor.diagnosis.selection import (
    CandidateResult,
    _baseline_result,
    _fit_baseline,
    _fit_candidate,
    _json_gain,
    _json_param,
    _nuisances,
    _refine,
    _views,
)
from uqrotor.diagnosis.tolerance import ToleranceBand, tolerance_band
from uqrotor.validation import check_int, check_range

__all__ = ["SIGNIFICANCE", "AMBIGUITY", "ADEQUACY_P", "EXPLAINED_FRACTION", "VERDICTS",
           "CandidateResult", "RunDiagnosis", "diagnose_likelihood", "separating_measurement",
           "json_safe", "nested_evidence"]

SIGNIFICANCE = 10.0
AMBIGUITY = 2.0
ADEQUACY_P = 1e-3
#: share of the nominal model's excess chi2 an inadequate best cause must explain to be
#: named (a richer truth than the candidate leaves some residual: a 2-DOF housing vs the
#: 1-DOF candidate); below it the verdict is ``unknown``
EXPLAINED_FRACTION = 0.9
VERDICTS = ("cause", "none", "ambiguous", "unknown")
#: supported candidates refitted jointly with the toleranced parameters
N_REFINE = 3
#: noise assumed for a kind of evidence the runs do not have when naming the measurement
#: that would separate two causes: 1X 1 um, dc 2 um, onset 1 % of the speed, whirl 0.5 Hz
_DEFAULT_NOISE = {"1x": 1e-6, "dc": 2e-6, "onset": 0.01, "whirl": 0.5}


@dataclass
class RunDiagnosis:
    """Result of :func:`diagnose_runs` (docs/design/diagnosis_runs.md sec. 3)."""

    verdict: str
    cause: str | None
    parameters: list[dict]
    nuisances: dict
    gain: dict | None
    candidates: list[CandidateResult]
    baseline: CandidateResult
    summary: str
    ambiguous_with: list[str] = field(default_factory=list)
    separating_measurement: str | None = None
    extended_rig: str | None = None
    notes: list[str] = field(default_factory=list)
    band: ToleranceBand | None = None
    rig_file: str = ""
    run_names: list[str] = field(default_factory=list)
    run_files: list[str] = field(default_factory=list)
    fit_run: str = ""
    significance: float = SIGNIFICANCE
    likelihood: RunLikelihood | None = field(default=None, repr=False)

    @property
    def best(self) -> CandidateResult | None:
        """The candidate named by the verdict (the first of an ambiguous pair)."""
        names = [self.cause] if self.cause else self.ambiguous_with[:1]
        for c in self.candidates:
            if names and c.name == names[0]:
                return c
        return None

    def to_json(self) -> dict:
        """The ``--json`` object: exactly ``verdict``, ``cause``, ``parameters``,
        ``nuisances``, ``gain``, ``candidates``, ``extended_rig``.

        ``cause`` is the cause name (``cause``), the two names (``ambiguous``) or null;
        ``candidates`` starts with the nominal model (``status "baseline"``) and lists every
        candidate with its score and status (skipped ones with the reason); for
        ``ambiguous`` the two candidates carry ``separating_measurement``, for ``unknown``
        the nominal entry carries ``summary``.
        """
        cands = [dict(self.baseline.to_json(), summary=self.summary)]
        for c in self.candidates:
            d = c.to_json()
            if c.name in self.ambiguous_with:
                d["separating_measurement"] = self.separating_measurement
            cands.append(d)
        cause = self.cause if self.verdict == "cause" else (
            list(self.ambiguous_with) if self.verdict == "ambiguous" else None)
        return json_safe({"verdict": self.verdict, "cause": cause,
                          "parameters": [_json_param(p) for p in self.parameters],
                          "nuisances": self.nuisances, "gain": _json_gain(self.gain),
                          "candidates": cands, "extended_rig": self.extended_rig})


def json_safe(obj):
    """``obj`` with NaN / inf floats as None and numpy scalars as Python numbers (strict
    JSON)."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


# ------------------------------------------------------------------------------------------
def _predicted_1x(lik: RunLikelihood, c: CandidateResult, r: int, u_extra=None):
    """(n_speed, n_probe) complex 1X of run ``r`` (no slow roll) for a candidate's fit."""
    lay = lik.layout
    pred = lik.predict({**c.tolerance_params, **c.params})
    u = lay.added[r].astype(complex).copy()
    beta = np.asarray(c.beta, dtype=float)
    for jj, j in enumerate(lay.residual_planes):
        cols = [k for k in lay.columns("unbalance") if lay.plane_of[k] == j]
        u[j] += complex(beta[cols[0]], beta[cols[1]]) if np.all(np.isfinite(
            beta[cols])) else lay.stated[jj]
    if u_extra is not None:
        u = u_extra
    z = np.asarray(pred.fixed_response[r]) + np.asarray(pred.unbalance_response[r]) @ u
    if len(c.linear) == 2 and getattr(pred, "bow_response", None) is not None:
        z = z + np.asarray(pred.bow_response[r]) * complex(*c.linear)
    return z, pred


def _nested(a: CandidateResult, b: CandidateResult) -> bool:
    """The same physics: one candidate is the other with parameters added (thermal:
    viscosity + beta), or both are of one kind (``support`` and ``support[b]``: all
    pedestals alike or one; ``probe_angle[p]`` of two probes)."""
    pa, pb = set(a.model_params), set(b.model_params)
    return a.kind == b.kind or pa <= pb or pb <= pa


def _equally_good(other: CandidateResult, best: CandidateResult) -> bool:
    """``other`` explains the data as well as ``best``: BIC within :data:`AMBIGUITY`, or,
    for two different physics (not nested), a fit at least as good (chi2 within
    :data:`AMBIGUITY`) that BIC put behind only for its parameter count. Parsimony decides
    between a model and the same model with more parameters; it is no evidence for one
    physics over another (a lip seal's static force and a bush offset give a journal the same
    static reaction)."""
    if other.bic - best.bic < AMBIGUITY:
        return True
    return (not _nested(other, best)) and other.chi2 - best.chi2 < AMBIGUITY


def separating_measurement(lik: RunLikelihood, a: CandidateResult, b: CandidateResult
                           ) -> tuple[str, list[dict]]:
    """The measurement whose predictions differ most between two fitted candidates.

    Each kind is scored by the largest difference of the two fits' predictions in units of
    its noise (the runs' stated noise, else :data:`_DEFAULT_NOISE`); constants that a
    nuisance absorbs (slow roll, dc reference) are removed first. Kinds the runs do not
    have (a probe without readings, dc gaps, the onset, the whirl frequency, a run with a
    trial weight) come first when they separate by at least 3 sigma.

    Returns
    -------
    text : str
    table : list of dict
        ``{measurement, separation_sigma, measured, a, b}`` per kind, best first.
    """
    rows = []
    obs = lik.obs
    for r, run in enumerate(lik.runs):
        za, pa = _predicted_1x(lik, a, r)
        zb, pb = _predicted_1x(lik, b, r)
        noise = np.asarray(run["noise_1x"].values if "noise_1x" in run.variables
                           else np.full(run.sizes["probe"], run.attrs.get(
                               "noise_1x", _DEFAULT_NOISE["1x"])), dtype=float).reshape(-1)
        noise = np.broadcast_to(noise, (za.shape[1],))
        have = np.isfinite(np.asarray(run["amp_1x"].values))
        rpm = np.asarray(run["speed"].values, dtype=float) * 30 / math.pi
        for p, pname in enumerate(obs.probe_names[r]):
            d = za[:, p] - zb[:, p]
            d = d - d.mean()
            sep = np.abs(d) / noise[p]
            at = have[:, p]
            if at.any():
                rows.append({"measurement": f"1X of probe {pname} in {obs.run_names[r]}",
                             "separation_sigma": float(np.max(sep[at])), "measured": True})
            if (~at).any():   # speeds the probe did not read (a missing probe, a range)
                lo, hi = float(rpm[~at].min()), float(rpm[~at].max())
                where = "" if at.sum() == 0 else f" at {lo:.0f}-{hi:.0f} rpm"
                rows.append({"measurement": f"1X of probe {pname} in {obs.run_names[r]}"
                                            f"{where}",
                             "separation_sigma": float(np.max(sep[~at])), "measured": False})
        has_dc = "dc_gap" in run.variables and np.isfinite(run["dc_gap"].values).any()
        s_dc = float(run.attrs.get("noise_dc_gap", _DEFAULT_NOISE["dc"]))
        dd = np.asarray(pa.dc[r]) - np.asarray(pb.dc[r])
        dd = dd - dd.mean(axis=0, keepdims=True)
        rows.append({"measurement": f"dc gap readings (static centreline) in "
                                    f"{obs.run_names[r]}",
                     "separation_sigma": float(np.max(np.abs(dd)) / s_dc), "measured": has_dc})
    pa = lik.predict({**a.tolerance_params, **a.params})
    pb = lik.predict({**b.tolerance_params, **b.params})
    oa, ob = float(pa.onset_speed), float(pb.onset_speed)
    has_on = any(o is not None for o in obs.onset_measured)
    if math.isfinite(oa) or math.isfinite(ob):
        s_on = next((float(run.attrs["noise_onset_speed"]) for run in lik.runs
                     if "noise_onset_speed" in run.attrs), None)
        ref = oa if math.isfinite(oa) else ob
        s_on = s_on or _DEFAULT_NOISE["onset"] * ref
        sep = abs(oa - ob) / s_on if math.isfinite(oa) and math.isfinite(ob) else math.inf
        rows.append({"measurement": "the instability onset speed (a run-up through it)",
                     "separation_sigma": float(sep), "measured": has_on,
                     "a": oa * 30 / math.pi, "b": ob * 30 / math.pi, "units": "rpm"})
        wa, wb = float(pa.whirl_frequency), float(pb.whirl_frequency)
        if math.isfinite(wa) and math.isfinite(wb):
            s_w = next((float(run.attrs["noise_subsync_freq"]) for run in lik.runs
                        if "noise_subsync_freq" in run.attrs), _DEFAULT_NOISE["whirl"])
            rows.append({"measurement": "the whirl frequency at the onset",
                         "separation_sigma": abs(wa - wb) / s_w,
                         "measured": any(k == 4 for k in obs.kind), "a": wa, "b": wb,
                         "units": "Hz"})
    lay = lik.layout
    if lay.residual_planes:
        j = lay.residual_planes[0]
        u0 = lay.stated[0] if abs(lay.stated[0]) > 0 else 1e-4
        trial = np.zeros(len(lik.model.planes), dtype=complex)
        trial[j] = u0 * 1j
        za = np.asarray(pa.unbalance_response[0]) @ trial
        zb = np.asarray(pb.unbalance_response[0]) @ trial
        n1 = float(np.asarray(lik.runs[0].attrs.get("noise_1x", _DEFAULT_NOISE["1x"])))
        has_trial = any(np.any(np.abs(x) > 0) for x in lay.added)
        rows.append({"measurement": f"a run with a trial weight of {abs(u0):.3g} kg m at "
                                    f"z = {float(lik.model.planes[j]):.3g} m",
                     "separation_sigma": float(np.max(np.abs(za - zb)) / n1),
                     "measured": has_trial})
    rows.sort(key=lambda t: -t["separation_sigma"])
    new = [t for t in rows if not t["measured"] and t["separation_sigma"] >= 3.0]
    pick = new[0] if new else (rows[0] if rows else None)
    if pick is None:
        return "no measurement the model predicts separates them", rows
    extra = ""
    if "a" in pick:
        extra = (f" ({a.name}: {pick['a']:.4g} {pick['units']}, {b.name}: {pick['b']:.4g} "
                 f"{pick['units']})")
    what = "add " if not pick["measured"] else "more precise "
    return (f"{what}{pick['measurement']}: the two fits differ by "
            f"{pick['separation_sigma']:.3g} sigma there{extra}"), rows


def nested_evidence(lik: RunLikelihood, view, rich: CandidateResult, simple: CandidateResult,
                    linear_rich=(), linear_simple=()) -> dict:
    """BIC advantage of a cause over one it nests, with and without its most influential
    speed.

    Both fits are evaluated on ``view`` (all rows, the scoring view); each row's chi2
    difference ``r_simple^2 - r_rich^2`` is summed per speed (the same speed of every run
    together: a model-form error at a speed is common to the runs) and per onset / whirl
    reading kind. ``advantage = sum - (k_rich - k_simple) ln N``; ``jackknifed`` subtracts
    the largest positive group sum (no refit: the richer fit, pulled towards that group,
    keeps its advantage elsewhere at most).

    Returns
    -------
    dict
        ``advantage``, ``jackknifed``, ``group`` (the removed speed [rad/s] or reading
        kind, None when no group adds to the advantage), ``group_share`` (its part of the
        chi2 difference).
    """
    from uqrotor.diagnosis.nuisance import KIND_NAMES

    n = view.n_data
    ev_r = lik.evaluate(view, {**rich.tolerance_params, **rich.params},
                        linear=tuple(linear_rich))
    ev_s = lik.evaluate(view, {**simple.tolerance_params, **simple.params},
                        linear=tuple(linear_simple))
    if ev_r.status != 0 or ev_s.status != 0:
        return {"advantage": simple.bic - rich.bic, "jackknifed": math.nan, "group": None,
                "group_share": math.nan}
    diff = ev_s.residual[:n] ** 2 - ev_r.residual[:n] ** 2
    rr = lik.obs.rows
    run, si, kind = rr["run"][view.rows], rr["speed_index"][view.rows], rr["kind"][view.rows]
    keys = []
    for r, k, q in zip(run, si, kind, strict=True):
        if k >= 0:
            keys.append(("speed", round(float(lik.runs[int(r)]["speed"].values[int(k)]), 6)))
        else:
            keys.append(("kind", KIND_NAMES[int(q)]))
    groups = {}
    for key, d in zip(keys, diff, strict=True):
        groups[key] = groups.get(key, 0.0) + float(d)
    total = float(diff.sum())
    advantage = total - (rich.n_parameters - simple.n_parameters) * math.log(n)
    key, top = max(groups.items(), key=lambda kv: kv[1])
    if top <= 0:
        return {"advantage": advantage, "jackknifed": advantage, "group": None,
                "group_share": 0.0}
    return {"advantage": advantage, "jackknifed": advantage - top,
            "group": key[1], "group_share": top / total if total > 0 else math.inf}


def _nested_rule(lik: RunLikelihood, view, results: list[CandidateResult], causes,
                 significance: float) -> dict[str, str]:
    """Apply the nested-candidate rule (module docstring) in place; returns the ambiguous
    pairs ``{name: partner}`` (both directions)."""
    by_name = {r.name: r for r in results}
    cause_of = {c.name: c for c in causes}
    pairs = {}
    for rich in results:
        c = cause_of.get(rich.name)
        if c is None or not rich.supported:
            continue
        for simple_name, at in getattr(c, "nests", ()):
            simple = by_name.get(simple_name)
            if simple is None or simple.status != "fitted":
                continue
            ev = nested_evidence(lik, view, rich, simple, getattr(c, "linear", ()),
                                 getattr(cause_of.get(simple_name), "linear", ()))
            dj = ev["jackknifed"]
            where = ""
            if ev["group"] is not None:
                g = ev["group"]
                where = (f" without the {g * 30 / math.pi:.0f} rpm readings"
                         if isinstance(g, float) else f" without the {g} reading")
                where += f" ({100 * ev['group_share']:.0f} % of the chi2 difference)"
            extra = ", ".join(f"{k} = {v:g}" for k, v in at.items())
            text = (f"BIC advantage over {simple_name} (this cause at {extra}) "
                    f"{ev['advantage']:.1f}, {dj:.1f}{where}")
            rich.notes.append(text)
            if not math.isfinite(dj) or dj >= significance:
                continue
            if dj < AMBIGUITY:
                rich.supported = False
                why = (f"not needed beyond {simple_name}: {text} < {AMBIGUITY:g}")
                rich.reason = f"{rich.reason}; {why}" if rich.reason else why
            elif simple.supported:
                pairs[rich.name], pairs[simple_name] = simple_name, rich.name
    return pairs


def _parallel(fn, items, workers: int):
    if workers <= 1 or len(items) <= 1:
        return [fn(it) for it in items]
    from joblib import Parallel, delayed

    return Parallel(n_jobs=min(workers, len(items)), backend="loky")(
        delayed(fn)(it) for it in items)


def _band_rows(lik: RunLikelihood, params_list):
    return [lik.nominal_rows(p) for p in params_list]


class _RefineJob:
    """Picklable callable: :func:`_refine` of one candidate result (returns it)."""

    def __init__(self, lik, views, base, tolerances, significance, causes):
        self.args = (lik, views, base, tolerances, significance)
        self.causes = causes

    def __call__(self, res):
        lik, views, base, tol, sig = self.args
        _refine(lik, self.causes[res.name], res, views, base, tol, sig)
        return res


class _CandidateJob:
    """Picklable callable: one candidate's fits (the joblib worker's unit of work)."""

    def __init__(self, lik, views, base, tolerances, significance):
        self.args = (lik, views, base, tolerances, significance)

    def __call__(self, cause):
        lik, views, base, tol, sig = self.args
        return _fit_candidate(lik, cause, views, base, tol, sig)


def _fmt_param(p: dict) -> str:
    from uqrotor.diagnosis.report import fmt_interval

    u = "" if p["units"] in ("1", "") else f" {p['units']}"
    return f"{p['name']} = {fmt_interval(p['value'], *p['interval'])}{u}"


def _kind_text(c: CandidateResult) -> str:
    return ", ".join(f"{k} {v['rms_sigma']:.2f}" for k, v in c.residual_by_kind.items())


def diagnose_likelihood(lik: RunLikelihood, causes, *, tolerances=(), fit_run: int | None = None,
                        holdout: float = 0.5, workers: int = 1,
                        significance: float = SIGNIFICANCE, pce_order: int | None = None,
                        angle_tolerances=()) -> RunDiagnosis:
    """Fit every candidate, select across runs and give the verdict (module docstring).

    Parameters
    ----------
    lik : RunLikelihood
    causes : list of Cause
        Candidates; inapplicable ones are listed as skipped with their reason.
    tolerances : sequence of Tolerance
        Stated tolerances of nonlinear parameters (clearance, viscosity, offsets): their PCE
        band, the tolerance-fitted baseline, the joint refinement of the best candidates.
    angle_tolerances : sequence of Tolerance
        Sensing-angle tolerances, already linear nuisances of ``lik``: used here only to
        say that a probe-angle cause inside its tolerance is not a finding.
    fit_run : int, optional
        Index of the run fitted first (two or more runs; default 0).
    holdout : float
        One run: fraction of its speeds held out for the gain, in [0, 0.8].
    workers : int
        Parallel candidate fits (joblib processes).
    significance : float
        delta BIC a candidate needs.
    pce_order : int, optional
        Degree of the tolerance band's PCE (default 2 up to 3 tolerances, else 1).
    """
    holdout = check_range("holdout", holdout, 0.0, 0.8)
    workers = check_int("workers", workers, minimum=1)
    notes = list(lik.obs.notes)
    tol = list(tolerances)
    band, band_check = None, None
    if tol:
        nominal = lik.nominal_rows({})

        def evaluate(plist):
            if workers <= 1:
                return _band_rows(lik, plist)
            from joblib import Parallel, delayed

            parts = np.array_split(np.arange(len(plist)), workers)
            out = Parallel(n_jobs=workers, backend="loky")(
                delayed(_band_rows)(lik, [plist[i] for i in idx]) for idx in parts)
            return [v for part in out for v in part]

        band = tolerance_band(evaluate, tol, nominal, order=pce_order)
        lik.set_band(band.factor)
        band_view = lik.view("band", np.ones(lik.obs.n_rows, dtype=bool), band=True)
        ev_band = lik.evaluate(band_view, {})
        dof_band = band_view.n_data - band_view.free.size + band_view.prior.shape[0]
        band_check = {"chi2": ev_band.chi2, "dof": dof_band,
                      "adequacy_p": adequacy_p(ev_band.chi2, dof_band)}
        if band.n_failed:
            notes.append(f"tolerance band: {band.n_failed} of {band.n_evaluations} model runs "
                         "inside the tolerances failed and were left out")
    views = _views(lik, fit_run, holdout)
    train, test, allv, fitted_name, tested_name = views
    tol_map = {t.name: t for t in tol}
    all_tol = {**tol_map, **{t.name: t for t in angle_tolerances}}
    base = _fit_baseline(lik, views, tol_map, band)
    baseline = _baseline_result(lik, views, base, tol_map)
    applicable = [c for c in causes if c.applicable]
    job = _CandidateJob(lik, views, base, all_tol, significance)
    fitted = _parallel(job, applicable, workers)
    by_name = {r.name: r for r in fitted}
    if tol_map:   # the best screened candidates, refitted with the toleranced parameters
        top = sorted([r for r in fitted if r.status == "fitted"
                      and r.delta_bic >= significance], key=lambda r: r.bic)[:N_REFINE]
        causes_by_name = {c.name: c for c in applicable}
        refined = _parallel(_RefineJob(lik, views, base, all_tol, significance,
                                       causes_by_name), top, workers)
        for r in refined:
            by_name[r.name] = r
    results = []
    for c in causes:
        if c.applicable:
            results.append(by_name[c.name])
        else:
            results.append(CandidateResult(c.name, c.kind, c.description, "skipped",
                                           reason=c.reason or "not applicable to this rig"))
    nested_pairs = _nested_rule(lik, views.all_s, results, applicable, significance)
    supported = sorted([r for r in results if r.supported], key=lambda r: r.bic)
    base_ok = baseline.adequacy_p >= ADEQUACY_P or (
        band_check is not None and band_check["adequacy_p"] >= ADEQUACY_P)
    baseline.band_check = band_check
    ranked = sorted([r for r in results if r.status == "fitted"],
                    key=lambda r: -r.delta_bic)
    top = ranked[0] if ranked else None
    dof0 = baseline.dof
    chi_txt = f"chi2/dof {baseline.chi2 / max(dof0, 1):.3g} (p {baseline.adequacy_p:.2g})"
    verdict, cause, amb, sep, params, gain = "none", None, [], None, [], None
    # an effect the data establish (delta BIC above the significance) whose best physical
    # fit is implausible (a seal's cross-coupling without its damping) is not "no effect":
    # it is a force the library does not have
    evident = [r for r in ranked if r.implausible and r.delta_bic >= significance]
    if not supported and base_ok and evident:
        verdict = "unknown"
        e = evident[0]
        summary = (f"an effect the library does not explain: {e.name} improves the fit "
                   f"(delta BIC {e.delta_bic:.1f}) only with implausible parameters "
                   f"({'; '.join(e.implausible)}); the nominal rig leaves {chi_txt}; "
                   f"remaining residual (RMS / sigma) {_kind_text(baseline)}")
    elif not supported:
        if base_ok:
            verdict = "none"
            summary = (f"the nominal rig with its parameters inside their tolerances explains "
                       f"the data ({chi_txt})")
            if top is not None:
                summary += f"; best candidate {top.name}: {top.reason or 'not supported'}"
        else:
            verdict = "unknown"
            summary = (f"nothing in the library explains the data: the nominal model leaves "
                       f"{chi_txt}; remaining residual (RMS / sigma) {_kind_text(baseline)}")
            if top is not None:
                summary += (f"; best candidate {top.name} (delta BIC {top.delta_bic:.1f}): "
                            f"{top.reason}")
    else:
        best = supported[0]
        adequate = (best.adequacy_p >= ADEQUACY_P
                    or best.explained_fraction >= EXPLAINED_FRACTION)
        if not adequate:
            verdict = "unknown"
            summary = (f"nothing in the library explains the data: the best candidate "
                       f"{best.name} explains {100 * best.explained_fraction:.0f} % of the "
                       f"nominal model's excess chi2 (< {100 * EXPLAINED_FRACTION:.0f} %) and "
                       f"leaves chi2/dof {best.chi2 / max(best.dof, 1):.3g}; remaining "
                       f"residual (RMS / sigma) {_kind_text(best)}")
        else:
            close = [r for r in supported[1:] if _equally_good(r, best)
                     or nested_pairs.get(best.name) == r.name]
            params, gain = best.parameters, best.gain
            if close:
                verdict = "ambiguous"
                amb = [best.name, close[0].name]
                sep, _ = separating_measurement(lik, best, close[0])
                how = ("equally well" if nested_pairs.get(best.name) != close[0].name else
                       "alike: the richer one's extra parameter is not established (BIC "
                       "advantage below the significance once its most influential speed "
                       "is removed)")
                summary = (f"{best.name} and {close[0].name} explain the data {how} "
                           f"(delta BIC {best.delta_bic:.1f} and {close[0].delta_bic:.1f}); to "
                           f"separate them: {sep}")
            else:
                verdict, cause = "cause", best.name
                g = ""
                if best.gain is not None:
                    gg = best.gain
                    g = (f"; gain on {gg['tested_run']} {100 * gg['fraction']:.0f} % "
                         f"[{100 * gg['interval'][0]:.0f}, {100 * gg['interval'][1]:.0f}]")
                fit_txt = ("" if best.adequacy_p >= ADEQUACY_P else
                           f"; it leaves residuals above the noise (chi2/dof "
                           f"{best.chi2 / max(best.dof, 1):.3g}: a richer truth than the "
                           "candidate, or a second effect)")
                summary = (f"{best.name} ({best.description}): "
                           + "; ".join(_fmt_param(p) for p in best.parameters)
                           + f"; delta BIC {best.delta_bic:.1f}{g}{fit_txt}")
    chosen = next((r for r in results if r.name == (cause or (amb[0] if amb else None))), None)
    nuis = _nuisances(lik, {**chosen.tolerance_params, **chosen.params} if chosen
                      else baseline.params,
                      np.asarray(chosen.beta if chosen else baseline.beta, dtype=float))
    return RunDiagnosis(verdict, cause, params, nuis, gain, results, baseline, summary, amb,
                        sep, None, notes, band, run_names=list(lik.obs.run_names),
                        fit_run=fitted_name, significance=significance, likelihood=lik)
