"""Measured data vs the model: residuals, what they point at, candidate fits, the verdict.

:func:`diagnose` runs the baseline model (:class:`~uqrotor.diagnosis.model.MeasurementModel`)
for a ``measurement/1`` dataset, normalises the residuals by the measurement noise, computes
residual indicators (:func:`residual_indicators`: bias per direction, speed trend, resonance
shift, amplitude scale, low-speed 1X vector) and fits every candidate effect
(:mod:`uqrotor.diagnosis.effects`) with bounded ``scipy.optimize.least_squares``.

Statistics (Gaussian noise of known sigma, so ``-2 ln L = chi2 + const``):

* ``chi2 = sum(r^2)`` of the normalised residuals ``r = (measured - model) / sigma`` (x and y
  of a locus; in-phase and quadrature parts of each 1X phasor);
* standard errors from the Jacobian at the optimum, ``cov = (J^T J)^-1`` (sigma known, not
  rescaled by chi2/dof);
* ``AIC = chi2 + 2 k``, ``BIC = chi2 + k ln N`` (k fitted parameters, N residuals); the
  candidates are ranked by BIC, except that among those within ``delta BIC < 2`` of the
  top one (not distinguishable by these data, reported as such) the one with the fewest
  parameters goes first (parsimony). The best one *explains* the data only when it beats
  the baseline by ``delta BIC >= significance`` (default 10, "very strong" on Kass &
  Raftery's scale);
* adequacy: the best candidate's chi2 is tested against the chi2 distribution with
  ``N - k`` degrees of freedom; a p-value below :data:`ADEQUACY_P` says the effect explains
  part of the discrepancy only (another effect, or a model-form error, remains);
* held-out gain: each candidate is refitted on the training speeds (``1 - holdout`` of them,
  interleaved, both ends kept) and its chi2 on the held-out speeds is compared with the
  baseline's there.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.stats
import xarray as xr
from scipy.optimize import least_squares

from uqrotor.diagnosis.effects import EFFECTS, Effect, Parameter, effects_for, get_effect
from uqrotor.diagnosis.model import BASELINE, MeasurementModel
from uqrotor.errors import ContactError, ConvergenceError, InvalidInputError
from uqrotor.validation import check_finite, check_range

__all__ = [
    "ADEQUACY_P",
    "CandidateFit",
    "Diagnosis",
    "measured_values",
    "normalized_residuals",
    "residual_indicators",
    "holdout_mask",
    "fit_effect",
    "diagnose",
]

#: a model failure at a speed counts as a residual of this many sigma (recorded in status)
_FAILED_RESIDUAL = 1e3
#: goodness-of-fit p-value below which the best candidate does not reach the noise level
ADEQUACY_P = 1e-3


def measured_values(measurement: xr.Dataset) -> np.ndarray:
    """Measured values (n, 2): real positions [m] (locus) or complex 1X phasors [m]."""
    if measurement.attrs["kind"] == "static_locus":
        return np.asarray(measurement["position"].values, dtype=float)
    amp = measurement["amplitude"].values
    return amp * np.exp(-1j * measurement["phase_lag"].values)


def normalized_residuals(measured: np.ndarray, predicted: np.ndarray,
                         sigma: np.ndarray) -> np.ndarray:
    """``(measured - predicted) / sigma`` per speed: (n, 2) for a locus, (n, 4) for phasors
    (x in-phase, x quadrature, y in-phase, y quadrature). Model failures (NaN) count as
    :data:`_FAILED_RESIDUAL` sigma."""
    d = (measured - predicted) / np.asarray(sigma)[:, None]
    if np.iscomplexobj(d):
        d = np.stack([d[:, 0].real, d[:, 0].imag, d[:, 1].real, d[:, 1].imag], axis=1)
    return np.nan_to_num(d, nan=_FAILED_RESIDUAL)


def holdout_mask(n: int, fraction: float) -> np.ndarray:
    """Boolean mask of the held-out speeds: ``round(fraction n)`` of ``n``, interleaved,
    never the first or the last speed (so the fit never extrapolates)."""
    check_range("holdout", fraction, 0.0, 0.8)
    mask = np.zeros(n, dtype=bool)
    m = min(int(round(fraction * n)), n - 2)
    if m > 0:
        idx = np.unique(np.round(np.linspace(1, n - 2, m)).astype(int))
        mask[idx] = True
    return mask


def _peak(speeds: np.ndarray, amp: np.ndarray) -> tuple[float, float]:
    """Speed [rad/s] and amplitude of the largest sample, refined by a parabola in speed
    through its neighbours."""
    i = int(np.argmax(amp))
    if 0 < i < amp.size - 1:
        x, y = speeds[i - 1:i + 2], amp[i - 1:i + 2]
        a, b, c = np.polyfit(x, y, 2)
        if a < 0:
            xs = -b / (2 * a)
            if x[0] <= xs <= x[2]:
                return float(xs), float(np.polyval([a, b, c], xs))
    return float(speeds[i]), float(amp[i])


def residual_indicators(measurement: xr.Dataset, predicted: np.ndarray
                        ) -> tuple[dict[str, float], list[str]]:
    """Residual pattern of the baseline and what it points at.

    Returns
    -------
    indicators : dict
        Static locus: ``bias_z_x``, ``bias_z_y`` (mean normalised residual x sqrt(n): N(0,1)
        without bias), ``trend_z_x``, ``trend_z_y`` (z-score of the slope of the residual
        against standardised speed), ``chi2_x``, ``chi2_y``, ``along_locus_fraction`` (share
        of chi2 along the model locus' tangent). Response, per direction d:
        ``peak_speed_shift_d`` (measured / model peak speed - 1), ``peak_amplitude_ratio_d``,
        ``low_speed_residual_z_d`` (mean |measured - model| / sigma over the slowest 20 %
        of speeds), ``chi2_d``.
    hints : list of str
        Plain-language pointers to causes (the candidate fits decide).
    """
    meas = measured_values(measurement)
    sigma = measurement["sigma"].values
    speeds = measurement["speed"].values
    n = speeds.size
    out: dict[str, float] = {}
    hints: list[str] = []
    if measurement.attrs["kind"] == "static_locus":
        r = normalized_residuals(meas, predicted, sigma)
        t = (speeds - speeds.mean()) / (speeds.std() or 1.0)
        for d, name in enumerate("xy"):
            out[f"bias_z_{name}"] = float(r[:, d].mean() * math.sqrt(n))
            stt = float(t @ t)
            out[f"trend_z_{name}"] = float((t @ r[:, d]) / math.sqrt(stt)) if stt > 0 else 0.0
            out[f"chi2_{name}"] = float(r[:, d] @ r[:, d])
        # split the residual along / across the model's locus: a Sommerfeld-number change
        # (viscosity: the position depends on mu Omega only) slides the journal along the
        # curve; a force or an offset moves it off the curve
        tangent = np.gradient(np.nan_to_num(predicted), axis=0)
        norm = np.linalg.norm(tangent, axis=1, keepdims=True)
        tangent = np.divide(tangent, norm, out=np.zeros_like(tangent), where=norm > 0)
        along = float(np.sum(np.sum(r * tangent, axis=1) ** 2))
        total = float(np.sum(r ** 2))
        out["along_locus_fraction"] = along / total if total > 0 else 0.0
        big = {d: abs(out[f"bias_z_{d}"]) > 5 or abs(out[f"trend_z_{d}"]) > 5 for d in "xy"}
        trend = abs(out["trend_z_x"]) > 5 or abs(out["trend_z_y"]) > 5
        if big["x"] or big["y"]:
            if not trend:
                hints.append("a speed-independent residual: a probe offset (probe_offset)")
            elif out["along_locus_fraction"] > 0.8:
                hints.append(f"{100 * out['along_locus_fraction']:.0f} % of the residual runs "
                             "along the model's locus: the journal sits where the model puts "
                             "it at another Sommerfeld number (viscosity, clearance, or a "
                             "vertical load error: static_force)")
            elif out["chi2_x"] > 3 * out["chi2_y"]:
                hints.append("a speed-dependent residual, mostly horizontal: an extra "
                             "horizontal force on the journal (seal_force)")
            else:
                hints.append(f"a speed-dependent residual off the model's locus (only "
                             f"{100 * out['along_locus_fraction']:.0f} % along it): an extra "
                             "static force on the journal (seal_force, static_force; a "
                             "horizontal force also moves the journal vertically through the "
                             "film's cross-coupling)")
        return out, hints
    low = speeds <= speeds[0] + 0.2 * (speeds[-1] - speeds[0])
    for d, name in enumerate("xy"):
        wm, am = _peak(speeds, np.abs(meas[:, d]))
        wp, ap = _peak(speeds, np.abs(np.nan_to_num(predicted[:, d])))
        out[f"peak_speed_shift_{name}"] = wm / wp - 1.0
        out[f"peak_amplitude_ratio_{name}"] = am / ap if ap > 0 else math.inf
        out[f"low_speed_residual_z_{name}"] = float(
            np.mean(np.abs(meas[low, d] - predicted[low, d]) / sigma[low]))
        res = (meas[:, d] - predicted[:, d]) / sigma
        out[f"chi2_{name}"] = float(np.sum(np.abs(res) ** 2))
    shift = max(out["peak_speed_shift_x"], out["peak_speed_shift_y"], key=abs)
    ratio = 0.5 * (out["peak_amplitude_ratio_x"] + out["peak_amplitude_ratio_y"])
    if abs(shift) > 0.02:
        hints.append(f"resonance peak at {100 * shift:+.1f} % of the model's speed: the "
                     "bearing-support stiffness differs (viscosity, clearance, support)")
    if abs(ratio - 1.0) > 0.1:
        hints.append(f"peak amplitude x {ratio:.2f} of the model's: the excitation "
                     "(unbalance) or the damping (viscosity) differs")
    lowz = max(out["low_speed_residual_z_x"], out["low_speed_residual_z_y"])
    if lowz > 5:
        hints.append(f"a {lowz:.0f}-sigma 1X residual already at the slowest speeds, where "
                     "unbalance forces vanish: shaft bow or mechanical runout (runout)")
    return out, hints


@dataclass
class CandidateFit:
    """The fit of one effect.

    Attributes
    ----------
    effect : str
    parameters : list of Parameter
    estimate, std_error : ndarray
        Fitted values and 1-sigma standard errors in each parameter's unit (for a ``log``
        parameter the value, and the error propagated to it to first order).
    chi2, aic, bic : float
        On all speeds; ``n_residuals``, ``n_parameters`` give N and k.
    holdout_chi2 : float
        chi2 on the held-out speeds of the refit on the training speeds (NaN if no holdout).
    at_bound : bool
        An estimate sits on its prior bound (the effect may be mis-specified).
    prediction : ndarray
        Model output at the estimate, all speeds.
    status, message, nfev : int, str, int
        ``least_squares`` status (> 0 converged), message and model evaluations.
    """

    effect: str
    parameters: list[Parameter]
    estimate: np.ndarray
    std_error: np.ndarray
    chi2: float
    n_residuals: int
    holdout_chi2: float
    prediction: np.ndarray
    at_bound: bool
    status: int
    message: str
    nfev: int
    aic: float = field(init=False)
    bic: float = field(init=False)

    def __post_init__(self) -> None:
        k = len(self.parameters)
        self.aic = self.chi2 + 2 * k
        self.bic = self.chi2 + k * math.log(self.n_residuals)

    @property
    def n_parameters(self) -> int:
        """Number of fitted parameters k."""
        return len(self.parameters)

    @property
    def success(self) -> bool:
        """The optimiser converged."""
        return self.status > 0

    def adjustments(self) -> dict[str, float]:
        """The fitted adjustments (name -> value)."""
        return {p.name: float(v) for p, v in zip(self.parameters, self.estimate, strict=True)}

    def describe(self) -> str:
        """``name = value +- error unit`` for each parameter, with derived quantities."""
        parts = []
        for p, v, e in zip(self.parameters, self.estimate, self.std_error, strict=True):
            parts.append(f"{p.name} = {_fmt(v)} +- {_fmt(e)} {p.unit}")
        if self.effect in ("unbalance", "runout"):
            z = complex(self.estimate[0], self.estimate[1])
            unit = "" if self.effect == "unbalance" else " m"
            parts.append(f"(|.| = {_fmt(abs(z))}{unit} at {math.degrees(np.angle(z)):.0f} deg)")
        return ", ".join(parts)


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def _to_u(p: Parameter, value: float) -> float:
    if p.log:
        return (math.log10(value) - math.log10(p.start or p.upper)) / p.scale
    return (value - p.baseline) / p.scale


def _from_u(p: Parameter, u: float) -> float:
    if p.log:
        return 10.0 ** (math.log10(p.start or p.upper) + p.scale * u)
    return p.baseline + p.scale * u


def _central_jacobian(fun, u: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                      step: float) -> np.ndarray:
    """Jacobian of ``fun`` at ``u`` by central differences of ``step`` (scaled units),
    one-sided where a bound is closer than ``step``."""
    cols = []
    for j in range(u.size):
        up, dn = u.copy(), u.copy()
        up[j] = min(u[j] + step, hi[j])
        dn[j] = max(u[j] - step, lo[j])
        cols.append((fun(up) - fun(dn)) / (up[j] - dn[j]))
    return np.column_stack(cols)


def fit_effect(model: MeasurementModel, measurement: xr.Dataset, effect: Effect | str, *,
               mask: np.ndarray | None = None, diff_step: float = 1e-2,
               jacobian_step: float = 0.1) -> CandidateFit:
    """Fit one effect's parameters to the measurement (bounded least squares).

    Parameters
    ----------
    model : MeasurementModel
    measurement : xarray.Dataset
    effect : Effect or str, or a sequence of them
        One effect, or several fitted jointly (their parameters must differ); the fit is
        then called ``"a+b"``.
    mask : (n,) bool ndarray, optional
        Speeds to fit (default all); chi2 and the prediction are still reported on all.
    diff_step : float
        Finite-difference step of the optimiser's Jacobian in the scaled parameters (each
        parameter is fitted as ``baseline + scale u``; the step is ``diff_step scale`` near
        the baseline).
    jacobian_step : float
        Central-difference step (in ``scale`` units) of the Jacobian behind the standard
        errors. The model is an iterative solve: its outputs carry round-off of about 1e-4
        relative (equilibrium tolerance), so a tiny step would turn that noise into a large,
        wrong slope and an overconfident error; 0.1 scale (e.g. 1 % viscosity) is far above
        that noise and small enough for the model to be linear over it.

    Returns
    -------
    CandidateFit
        (``holdout_chi2`` NaN; :func:`diagnose` fills it.)
    """
    parts = [effect] if isinstance(effect, (str, Effect)) else list(effect)
    parts = [get_effect(e) if isinstance(e, str) else e for e in parts]
    allowed = [e.name for e in effects_for(model.kind)]
    for eff in parts:
        if model.kind not in eff.kinds:
            raise InvalidInputError(f"effect must be one of {allowed} for kind "
                                    f"{model.kind!r}, got {eff.name!r}")
    meas = measured_values(measurement)
    sigma = measurement["sigma"].values
    rows = np.ones(meas.shape[0], dtype=bool) if mask is None else np.asarray(mask, bool)
    amp_scale = float(np.max(np.abs(meas))) if model.kind != "static_locus" else 0.0
    params = [p for eff in parts for p in eff.parameters(model, amp_scale)]
    names = [p.name for p in params]
    if len(set(names)) != len(names):
        raise InvalidInputError(f"effects must not share parameters, got "
                                f"{[e.name for e in parts]} (parameters {names})")
    name = "+".join(e.name for e in parts)
    lo = np.array([_to_u(p, p.lower) for p in params])
    hi = np.array([_to_u(p, p.upper) for p in params])

    def adjust(u):
        return {p.name: _from_u(p, ui) for p, ui in zip(params, u, strict=True)}

    def fun(u):
        try:
            pred = model.predict(adjust(u))
        except (ConvergenceError, ContactError):  # no solution here: a large residual
            return np.full(int(rows.sum()) * (2 if model.kind == "static_locus" else 4),
                           _FAILED_RESIDUAL)
        return normalized_residuals(meas[rows], pred[rows], sigma[rows]).ravel()

    starts = [np.clip(np.array([_to_u(p, p.start if p.start is not None else p.baseline)
                                for p in params]), lo, hi)]
    if len(params) == 1:  # a few more starts along the one parameter: resonance fits can
        # have local minima when the model's and the measured peaks do not overlap
        starts += [lo + q * (hi - lo) for q in (0.15, 0.35, 0.65, 0.85)]
    costs = [float(np.sum(fun(u0) ** 2)) for u0 in starts]
    u0 = starts[int(np.argmin(costs))]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        sol = least_squares(fun, u0, bounds=(lo, hi), method="trf", diff_step=diff_step,
                            x_scale=1.0, max_nfev=200)
    jac = _central_jacobian(fun, sol.x, lo, hi, jacobian_step)
    cov_u = np.linalg.pinv(jac.T @ jac)
    se_u = np.sqrt(np.clip(np.diag(cov_u), 0.0, None))
    est = np.array([_from_u(p, ui) for p, ui in zip(params, sol.x, strict=True)])
    se = np.array([(math.log(10) * p.scale * e * v if p.log else p.scale * e)
                   for p, e, v in zip(params, se_u, est, strict=True)])
    at_bound = bool(np.any(np.isclose(sol.x, lo, rtol=0, atol=1e-6)
                           | np.isclose(sol.x, hi, rtol=0, atol=1e-6)))
    pred = model.predict(adjust(sol.x))
    chi2 = float(np.sum(normalized_residuals(meas, pred, sigma) ** 2))
    n_res = meas.shape[0] * (2 if model.kind == "static_locus" else 4)
    return CandidateFit(name, params, est, se, chi2, n_res, math.nan, pred, at_bound,
                        int(sol.status), str(sol.message),
                        int(sol.nfev + len(starts) + 2 * len(params) + 1))


@dataclass
class Diagnosis:
    """Result of :func:`diagnose`.

    Attributes
    ----------
    measurement : xarray.Dataset
    baseline : ndarray
        Baseline model output at the measured speeds.
    baseline_chi2, baseline_holdout_chi2 : float
    indicators : dict
    hints : list of str
    candidates : list of CandidateFit
        Ranked by BIC (best first).
    holdout : ndarray of bool
        Held-out speeds.
    significance : float
        delta-BIC threshold.
    skipped : dict
        Effects of the kind that do not apply to this model (name -> reason), e.g. a
        viscosity factor on a bearing whose oil is a catalogue lubricant.
    """

    measurement: xr.Dataset
    baseline: np.ndarray
    baseline_chi2: float
    baseline_holdout_chi2: float
    indicators: dict[str, float]
    hints: list[str]
    candidates: list[CandidateFit]
    holdout: np.ndarray
    significance: float
    skipped: dict[str, str] = field(default_factory=dict)

    @property
    def n_residuals(self) -> int:
        """Number of normalised residuals N."""
        return self.candidates[0].n_residuals if self.candidates else 0

    @property
    def baseline_bic(self) -> float:
        """BIC of the baseline (k = 0): its chi2."""
        return self.baseline_chi2

    def delta_bic(self, fit: CandidateFit) -> float:
        """Baseline BIC minus the candidate's (> 0: the candidate is better)."""
        return self.baseline_bic - fit.bic

    @property
    def best(self) -> CandidateFit | None:
        """The best-ranked candidate, or None when none is significantly better than the
        baseline."""
        if not self.candidates:
            return None
        top = self.candidates[0]
        return top if self.delta_bic(top) >= self.significance else None

    def goodness_of_fit(self, chi2: float, n_parameters: int) -> float:
        """p-value of ``chi2`` for ``N - k`` degrees of freedom (the probability of a chi2
        at least this large if the model were right and the noise as stated)."""
        dof = max(self.n_residuals - n_parameters, 1)
        return float(scipy.stats.chi2.sf(chi2, dof))

    @property
    def adequate(self) -> bool | None:
        """The best candidate brings the residuals down to the noise level (goodness-of-fit
        p-value >= :data:`ADEQUACY_P`); None when there is no best candidate. False means
        the effect explains much but not all: another effect, or an error in the model's
        form (e.g. the wrong film model), remains."""
        b = self.best
        if b is None:
            return None
        return self.goodness_of_fit(b.chi2, b.n_parameters) >= ADEQUACY_P

    @property
    def ambiguous(self) -> list[str]:
        """Other candidates within delta BIC < 2 of the best (not distinguishable)."""
        if self.best is None:
            return []
        return [c.effect for c in self.candidates[1:] if abs(c.bic - self.best.bic) < 2.0]

    def rms(self, chi2: float, n_speeds: int | None = None) -> float:
        """RMS normalised residual ``sqrt(chi2 / N)`` (N residuals over ``n_speeds``)."""
        per = 2 if self.measurement.attrs["kind"] == "static_locus" else 4
        n = (n_speeds if n_speeds is not None else self.baseline.shape[0]) * per
        return math.sqrt(chi2 / n) if n else math.nan

    @property
    def verdict(self) -> str:
        """One sentence: the effect, its magnitude +- error, the gain; or 'no effect'."""
        b = self.best
        if b is None:
            top = self.candidates[0] if self.candidates else None
            extra = (f" (best candidate {top.effect}: delta BIC {self.delta_bic(top):.1f} < "
                     f"{self.significance:g})") if top else ""
            return ("no candidate effect explains the residuals significantly better than "
                    f"the baseline model{extra}")
        n_hold = int(self.holdout.sum())
        gain = (f"; held-out RMS {self.rms(self.baseline_holdout_chi2, n_hold):.2f} -> "
                f"{self.rms(b.holdout_chi2, n_hold):.2f} sigma" if n_hold else "")
        amb = (f"; not distinguishable from {', '.join(self.ambiguous)}" if self.ambiguous
               else "")
        bound = "; an estimate is at its prior bound" if b.at_bound else ""
        if not self.adequate:
            dof = max(self.n_residuals - b.n_parameters, 1)
            bound += (f"; it leaves residuals above the noise (chi2/dof {b.chi2 / dof:.2f}, "
                      f"p {self.goodness_of_fit(b.chi2, b.n_parameters):.1e}): another "
                      "effect or a model-form error remains")
        what = " and ".join(EFFECTS[n].description for n in b.effect.split("+"))
        return (f"{b.effect} ({what}): {b.describe()}; RMS residual "
                f"{self.rms(self.baseline_chi2):.2f} -> {self.rms(b.chi2):.2f} sigma "
                f"(chi2 {self.baseline_chi2:.1f} -> {b.chi2:.1f}, delta BIC "
                f"{self.delta_bic(b):.1f}){gain}{amb}{bound}")


def _fit_with_holdout(model: MeasurementModel, measurement: xr.Dataset, effect,
                      hold: np.ndarray) -> CandidateFit:
    """Fit on all speeds; with held-out speeds, refit on the others and record the chi2 of
    that refit on the held-out ones."""
    fit = fit_effect(model, measurement, effect)
    if hold.any():
        train = fit_effect(model, measurement, effect, mask=~hold)
        fit.holdout_chi2 = float(np.sum(normalized_residuals(
            measured_values(measurement)[hold], train.prediction[hold],
            measurement["sigma"].values[hold]) ** 2))
    return fit


def diagnose(measurement: xr.Dataset, effects=None, *, holdout: float = 0.5,
             significance: float = 10.0, pairs: bool = True,
             model: MeasurementModel | None = None) -> Diagnosis:
    """Compare a measurement with the model, fit candidate effects, rank them.

    Parameters
    ----------
    measurement : xarray.Dataset
        A ``measurement/1`` dataset (:func:`uqrotor.diagnosis.data.load_measurement`).
    effects : sequence of str, optional
        Candidate effect names (default: every effect for the measurement kind).
    holdout : float
        Fraction of the speeds held out for the gain check (0 = none), in [0, 0.8].
    significance : float
        delta-BIC a candidate needs over the baseline to count as an explanation.
    pairs : bool
        When the best single effect is significant but leaves residuals above the noise
        (goodness-of-fit p < :data:`ADEQUACY_P`), also fit it jointly with each other
        effect of different parameters (candidates ``"best+other"``, ranked with the rest).
    model : MeasurementModel, optional
        Reuse a model (default: built from the measurement).

    Returns
    -------
    Diagnosis

    Examples
    --------
    >>> from uqrotor.diagnosis import load_measurement, diagnose
    >>> d = diagnose(load_measurement("data/measurements/bearing_locus_seal.csv"))
    ... # doctest: +SKIP
    >>> print(d.verdict)  # doctest: +SKIP
    """
    significance = check_finite("significance", significance)
    holdout = check_range("holdout", holdout, 0.0, 0.8)
    mdl = model if model is not None else MeasurementModel(measurement)
    kind = mdl.kind
    names = [e.name for e in effects_for(kind)] if effects is None else list(effects)
    if not names:
        raise InvalidInputError("effects must name at least one effect, got []")
    chosen = []
    for name in names:
        eff = get_effect(name)
        if kind not in eff.kinds:
            raise InvalidInputError(
                f"effect must be one of {[e.name for e in effects_for(kind)]} for kind "
                f"{kind!r}, got {name!r}")
        chosen.append(eff)
    meas = measured_values(measurement)
    sigma = measurement["sigma"].values
    base = mdl.predict(dict(BASELINE))
    r0 = normalized_residuals(meas, base, sigma)
    chi0 = float(np.sum(r0 ** 2))
    hold = holdout_mask(meas.shape[0], holdout)
    chi0_hold = float(np.sum(r0[hold] ** 2))
    indicators, hints = residual_indicators(measurement, base)
    fits, skipped = [], {}
    for eff in chosen:
        try:
            fits.append(_fit_with_holdout(mdl, measurement, eff, hold))
        except InvalidInputError as exc:
            if effects is not None:   # asked for by name: say why it cannot be fitted
                raise
            skipped[eff.name] = str(exc)   # e.g. a viscosity factor on a catalogue oil
    fits.sort(key=lambda f: f.bic)
    if pairs and fits and len(fits) > 1:
        top = fits[0]
        top_dof = max(top.n_residuals - top.n_parameters, 1)
        if (chi0 - top.bic >= significance
                and scipy.stats.chi2.sf(top.chi2, top_dof) < ADEQUACY_P):
            # the best single effect explains much but not all: try it together with each
            # other effect that has different parameters
            own = {p.name for p in top.parameters}
            for eff in chosen:
                if eff.name == top.effect or eff.name in skipped:
                    continue
                other = {p.name for p in next(f for f in fits if f.effect == eff.name)
                         .parameters}
                if own & other:
                    continue
                fits.append(_fit_with_holdout(mdl, measurement,
                                              [get_effect(top.effect), eff], hold))
            fits.sort(key=lambda f: f.bic)
    # parsimony: among the candidates within delta BIC < 2 of the top one (not
    # distinguishable), put the one with the fewest parameters first (e.g. a horizontal seal
    # force before the general two-component force that contains it)
    close = [f for f in fits if f.bic - fits[0].bic < 2.0] if fits else []
    if close:
        simplest = min(close, key=lambda f: (f.n_parameters, f.bic))
        fits.remove(simplest)
        fits.insert(0, simplest)
    return Diagnosis(measurement, base, chi0, chi0_hold, indicators, hints, fits, hold,
                     significance, skipped)
