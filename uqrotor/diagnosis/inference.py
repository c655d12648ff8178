"""One likelihood over all the evidence of a rig's runs, and the fit of a cause to it.

:class:`RunLikelihood` joins a forward model (``predict(params)``, docs/design/
diagnosis_runs.md sec. 1), the runs (``measurement/2``) and the nuisances
(:mod:`uqrotor.diagnosis.nuisance`) into one Gaussian likelihood over

* the in-phase and quadrature part of the 1X reading of every probe at every speed of every
  run (slow roll subtracted with its common error, or fitted),
* every dc gap reading (an unknown reference per run and probe),
* per run the onset speed (linear stability of the model; a run without an onset is a
  censored reading: only a model onset below its top speed is penalised) and the whirl
  frequency at the onset (the median sub-synchronous frequency just above it),

each with its own stated noise, plus the tolerance band (:mod:`uqrotor.diagnosis.tolerance`)
as a covariance added to the noise. Missing readings are simply absent.

For given cause parameters ``theta`` every nuisance is profiled out in closed form
(:func:`~uqrotor.diagnosis.nuisance.profile_nuisances`), so a fit searches the cause's 1-4
parameters only (:func:`fit_cause`: bounded ``least_squares`` on the parameters mapped to
[0, 1] - linearly, or in log for a ``log`` parameter - with multi-start, because a resonance
or a housing mode gives local minima). A cause whose parameters enter linearly (``bow``:
:attr:`Cause.linear`) has them profiled with the nuisances (flat prior).

A :class:`View` selects rows: the fitted run's, the tested run's (the residual unbalance
fixed at the fitted run's estimate, the tested run's own dc references and fitted slow
rolls profiled again), or all. Standard errors come from a central-difference Jacobian of
the profiled residuals at a step of :data:`SE_STEP` of each parameter's range: the model is
an iterative solve with ~1e-4 relative round-off and a tiny step turns that into a wrong,
overconfident slope (docs/design/diagnosis.md).
"""

from __future__ import annotations

import math
import warnings
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np
import scipy.stats
from scipy.optimize import least_squares
from scipy.stats import qmc

from uqrotor.diagnosis.nuisance import (
    KIND_1X_IM,
    KIND_1X_RE,
    KIND_NAMES,
    ProfileResult,
    UnbalanceRange,
    collect_observations,
    design,
    nuisance_layout,
    profile_nuisances,
    speed_scale_column,
)
from uqrotor.errors import ContactError, ConvergenceError, InvalidInputError

__all__ = ["FAILED_RESIDUAL", "SE_STEP", "SPEED_SHIFT", "MODEL_SPEED_SD", "MODEL_AMPLITUDE_SD",
           "View", "Evaluation",
           "RunLikelihood", "FitResult", "fit_cause", "to_unit", "from_unit",
           "check_standard_errors"]

#: a failed prediction counts as a residual of this many sigma in every row
FAILED_RESIDUAL = 1e3
#: central-difference step of the standard-error Jacobian, in units of the parameter range
#: (log range for log parameters): 0.005 is 1.4 % of a viscosity factor on [0.25, 4], 3 %
#: of a pedestal stiffness on [1e4, 1e10], 0.75 % of c for a clearance on [0.5 c, 2 c]
SE_STEP = 0.005
#: finite-difference step of the optimiser's Jacobian, same units (its last Jacobian gives
#: the standard errors)
FIT_STEP = SE_STEP
#: iterations of a refit from a nearby optimum (all runs after the fitted run): the cost
#: changes by < 1 % after two in the tests
REFIT_ITERATIONS = 2
#: a model onset "inf" (stable over its scan) counts as this factor x the top measured speed
ONSET_CAP_FACTOR = 1.25
#: relative speed shift of the second forward model that gives the speed-scale column
SPEED_SHIFT = 2e-3
#: default relative standard deviation of the model's speed scale: the issue quotes 0.1-0.7 %
#: between uqrotor's nominal model and an independent simulator of the same rig
MODEL_SPEED_SD = 5e-3
#: default relative accuracy of the model's 1X readings (the issue: 0.1-0.7 % in 1X peaks)
MODEL_AMPLITUDE_SD = 5e-3
#: predictions kept in the cache of a likelihood
CACHE_SIZE = 256


def to_unit(p, value: float) -> float:
    """A parameter value mapped to [0, 1] over its prior bounds (log for ``log``)."""
    if p.transform == "log":
        return (math.log(value) - math.log(p.lower)) / (math.log(p.upper) - math.log(p.lower))
    return (value - p.lower) / (p.upper - p.lower)


def from_unit(p, x: float) -> float:
    """Inverse of :func:`to_unit`."""
    x = min(max(float(x), 0.0), 1.0)
    if p.transform == "log":
        return float(math.exp(math.log(p.lower) + x * (math.log(p.upper) - math.log(p.lower))))
    return float(p.lower + x * (p.upper - p.lower))


@dataclass
class View:
    """Rows of the likelihood that one fit or test uses.

    Attributes
    ----------
    name : str
    rows : ndarray of int
        Indices into the transformed observation rows.
    free, fixed : ndarray of int
        Nuisance columns profiled here, and those held at values given to
        :meth:`RunLikelihood.evaluate` (estimated on another view).
    whitener : BlockWhitener
        ``Sigma^-1/2`` of the noise of these rows (the tolerance band enters as nuisance
        columns with a unit Gaussian prior: the same likelihood as its covariance added).
    prior : ndarray
        Prior square-root-precision rows restricted to the free columns.
    """

    name: str
    rows: np.ndarray
    free: np.ndarray
    fixed: np.ndarray
    whitener: object
    prior: np.ndarray
    prior_mean: np.ndarray
    groups: np.ndarray

    @property
    def n_data(self) -> int:
        return int(self.rows.size)

    band_columns: int = 0

    @property
    def n_residuals(self) -> int:
        return int(self.rows.size + self.prior.shape[0] + self.band_columns)


@dataclass
class Evaluation:
    """The profiled likelihood at one parameter set.

    Attributes
    ----------
    chi2 : float
        Profiled chi2 (data rows + prior rows).
    residual : (n_residuals,) ndarray
        Whitened data residuals, then prior residuals.
    beta : (m,) ndarray
        Every nuisance: profiled (free), given (fixed), NaN where the view has no data.
    covariance : ndarray
        GLS covariance of the free nuisances, the tolerance-band amplitudes and the linear
        cause amplitudes (in this order).
    linear : (2 n_linear,) ndarray
        Linear cause amplitudes (real, imaginary part of each).
    status : int
        0 ok; 1 the prediction failed (``message``).
    prediction : object
        The forward model's prediction.
    raw_residual : (n_data,) ndarray
        ``y - model`` of the view's rows, unwhitened (units of each row).
    """

    chi2: float
    residual: np.ndarray
    beta: np.ndarray
    covariance: np.ndarray
    linear: np.ndarray
    status: int
    message: str
    prediction: object = None
    raw_residual: np.ndarray | None = None
    n_data: int = 0


class RunLikelihood:
    """The likelihood of a rig's runs under a forward model (see the module docstring).

    Parameters
    ----------
    model : object
        Forward model: ``planes`` (axial positions of its unbalance planes [m]) and
        ``predict(params)`` returning the prediction of the contract.
    runs : list of xarray.Dataset
        ``measurement/2`` runs in the model's run order.
    rig_document : dict
        The nominal rig document (its ``[[unbalances]]`` are the stated residual unbalance).
    slow_roll : {"estimate", "fit"}
    unbalance_range : UnbalanceRange, optional
    use_above_onset : bool
    angle_tolerances : dict, optional
        ``{probe: sd [rad]}``: sensing-angle tolerances as linear nuisances (exact to second
        order in the angle: a projection), their derivative from one forward solve with
        every axis turned by 90 deg.
    model_speed_sd : float, optional
        Relative standard deviation of the model's speed scale, a linear nuisance
        (:func:`~uqrotor.diagnosis.nuisance.speed_scale_column`; needs ``shifted_model``).
    shifted_model : object, optional
        The forward model of the same runs at speeds times ``1 + speed_shift``.
    model_amplitude_sd : float, optional
        Relative accuracy of the model's 1X readings (an isotropic complex error of this
        relative size added to each reading's noise, from the nominal prediction).
    film_linearity : bool
        Add the linearised film's error at large orbits (1X sd ``1.0 (a/h)^2 |X|``, dc sd
        ``0.5 a^2/h``: :meth:`~uqrotor.diagnosis.nuisance.Observations.
        set_linearity_floor`) from the nominal prediction's journal orbits (a forward
        model without ``journal_orbit`` skips it). Default True.
    """

    def __init__(self, model, runs, rig_document: dict, *, slow_roll: str = "estimate",
                 unbalance_range: UnbalanceRange | None = None,
                 use_above_onset: bool = False,
                 angle_tolerances: dict[str, float] | None = None,
                 model_speed_sd: float | None = None, shifted_model=None,
                 speed_shift: float = SPEED_SHIFT,
                 model_amplitude_sd: float | None = None, film_linearity: bool = True):
        self.model = model
        self.runs = list(runs)
        self.obs = collect_observations(self.runs, slow_roll=slow_roll,
                                        use_above_onset=use_above_onset)
        if self.obs.n_rows == 0:
            raise InvalidInputError("runs must hold at least one reading, got none")
        if model_speed_sd and shifted_model is None:
            raise InvalidInputError("model_speed_sd needs shifted_model (the forward model "
                                    "at the runs' speeds times 1 + speed_shift)")
        self.layout = nuisance_layout(rig_document, model.planes, self.runs, self.obs,
                                      unbalance_range, angle_tolerances, model_speed_sd)
        self.y = self.obs.y_rows
        self.band = np.zeros((self.obs.n_rows, 0))
        rng = getattr(model, "speed_range", None)
        top = max(self.obs.top_speed)
        # "stable" (onset inf) stands for "stable up to the model's scan": 1.25 x the top
        # measured speed for RigEvidenceModel (evidence.ONSET_RANGE_FACTOR)
        self.onset_cap = (max(float(rng[1]), top) if rng is not None
                          else ONSET_CAP_FACTOR * top)
        self._cache: OrderedDict = OrderedDict()
        self.evaluations = 0
        self._perp = None
        if self.layout.angle_probes:
            self._perp = self.predict_direct({f"angle_offset[{n}]": math.pi / 2
                                              for n in self.probe_union})
            if int(getattr(self._perp, "status", 0)) != 0:
                raise ConvergenceError(f"the nominal model with turned probes failed: "
                                       f"{self._perp.message}")
        self._scale = None
        self._scale_rows = None
        self._shifted = None
        nominal = self.predict({})
        if int(getattr(nominal, "status", 0)) != 0:
            raise ConvergenceError(f"the nominal model failed: {nominal.message}")
        if model_speed_sd:
            shifted = shifted_model.predict({})
            if int(getattr(shifted, "status", 0)) != 0:
                raise ConvergenceError(f"the speed-shifted nominal model failed: "
                                       f"{shifted.message}")
            c0, cu = speed_scale_column(self.obs, self.layout, nominal, shifted,
                                        speed_shift, onset_cap=self.onset_cap)
            ucols = self.layout.columns("unbalance")
            self._scale = c0 + cu @ self.layout.prior_mean[ucols]
            t = self.obs.transform
            self._scale_rows = (np.asarray(t @ c0), np.asarray(t @ cu), ucols,
                                int(self.layout.columns("model_scale")[0]))
            self._shifted = (nominal, shifted, speed_shift)
        linearity = film_linearity and getattr(nominal, "journal_orbit", None) is not None
        if model_amplitude_sd or linearity:
            # the nominal model's raw rows at the stated nuisances: the floors' |X|
            f_raw, a_raw, _ = design(self.obs, self.layout, nominal, onset_cap=self.onset_cap)
            raw = f_raw + a_raw @ np.nan_to_num(self.layout.prior_mean)
        if model_amplitude_sd:
            self.obs.set_accuracy_floor(raw, float(model_amplitude_sd))
        if linearity:
            q, dc = [], []
            for orbit, gap in zip(nominal.journal_orbit, nominal.film_gap, strict=True):
                h = np.maximum(np.asarray(gap, dtype=float), 1e-12)
                a = np.asarray(orbit, dtype=float)
                q.append(np.max(a / h, axis=1, initial=0.0))
                dc.append(np.max(a * a / h, axis=1, initial=0.0))
            self.obs.set_linearity_floor(raw, q, dc)
        f, a, _ = self._rows(nominal, 0)
        self._support = np.abs(a) > 0          # (n_rows, m): which rows a nuisance touches
        self._nominal_design = a

    # ------------------------------------------------------------------------------------
    def __getstate__(self):
        state = dict(self.__dict__)
        state["_cache"] = OrderedDict()        # predictions are not shipped to workers
        return state

    def predict(self, params: dict[str, float]):
        """The forward model's prediction (cached; a raised solver error becomes a failed
        prediction with its message).

        Sensing-angle offsets (``angle_offset[p]``) on top of an already computed parameter
        set are applied exactly by projection, ``r(a + d) = cos d r(a) + sin d r(a + pi/2)``
        (:func:`_rotated`): a probe-angle fit costs two forward solves, not one per step.
        """
        key = tuple(sorted((k, float(v)) for k, v in params.items()))
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        angles = {k: float(v) for k, v in params.items() if k.startswith("angle_offset[")}
        if angles:
            others = {k: v for k, v in params.items() if k not in angles}
            okey = tuple(sorted((k, float(v)) for k, v in others.items()))
            if okey in self._cache:
                base = self._cache[okey]
                quarter = {**others, **{f"angle_offset[{n}]": math.pi / 2
                                        for n in self.probe_union}}
                perp = self.predict_direct(quarter)
                pred = (_rotated(base, perp, angles, self.obs.probe_names)
                        if int(getattr(base, "status", 0)) == 0
                        and int(getattr(perp, "status", 0)) == 0 else base)
                self._store(key, pred)
                return pred
        return self.predict_direct(params, key)

    @property
    def has_scale(self) -> bool:
        """The likelihood has the model's speed-scale nuisance."""
        return self._scale_rows is not None

    @property
    def probe_union(self) -> list[str]:
        """Every probe name of the runs, in order of appearance."""
        out = []
        for names in self.obs.probe_names:
            out += [n for n in names if n not in out]
        return out

    def _store(self, key, pred) -> None:
        self._cache[key] = pred
        if len(self._cache) > CACHE_SIZE:
            self._cache.popitem(last=False)

    def predict_direct(self, params: dict[str, float], key=None):
        """One forward solve (cached), no projection shortcut."""
        key = key or tuple(sorted((k, float(v)) for k, v in params.items()))
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        self.evaluations += 1
        try:
            pred = self.model.predict(dict(params))
        except (ConvergenceError, ContactError) as exc:
            pred = _Failed(f"{type(exc).__name__}: {exc}")
        self._store(key, pred)
        return pred

    def _rows(self, pred, n_linear: int, linear=None):
        f, a, lin = design(self.obs, self.layout, pred, onset_cap=self.onset_cap,
                           linear_responses=linear if n_linear else None, perp=self._perp,
                           scale=self._scale)
        t = self.obs.transform
        return t @ f, np.asarray(t @ a), np.asarray(t @ lin)

    def _pred_rows(self, pred, n_linear: int, linear=None):
        """:meth:`_rows`, cached on the prediction object (a fit evaluates each prediction
        on several views)."""
        key = ("_rows_cache", n_linear)
        store = getattr(pred, "__dict__", None)
        if store is not None and key in store:
            return store[key]
        out = self._rows(pred, n_linear, linear)
        if store is not None:
            store[key] = out
        return out

    def nominal_rows(self, params: dict[str, float]) -> np.ndarray | None:
        """Transformed prediction at the stated nuisances (tolerance band samples); None if
        the prediction failed."""
        pred = self.predict(params)
        if int(getattr(pred, "status", 0)) != 0:
            return None
        f, a, _ = self._rows(pred, 0)
        return f + a @ self.layout.prior_mean

    def set_band(self, factor: np.ndarray) -> None:
        """Add a tolerance band ``B = F F^T`` (``factor`` F: (n_rows, r)) to the noise; set
        it before making views."""
        f = np.asarray(factor, dtype=float)
        if f.ndim != 2 or f.shape[0] != self.obs.n_rows:
            raise InvalidInputError(f"band factor must have {self.obs.n_rows} rows, got shape "
                                    f"{f.shape}")
        self.band = f

    @property
    def row_sd(self) -> np.ndarray:
        """Noise standard deviation of each transformed row."""
        return np.sqrt(self.obs.row_variance)

    def surrogate_chi2(self, view: View, rows_prediction: np.ndarray) -> float:
        """Profiled chi2 of a given transformed prediction at the stated nuisances (a
        surrogate's), with the nuisances' nominal design (a cheap screen, not a fit)."""
        a = self._nominal_design
        rows = view.rows
        y = self.y[rows]
        f = rows_prediction[rows] - a[np.ix_(rows, view.free)] @ view.prior_mean
        if view.fixed.size:
            raise InvalidInputError("surrogate_chi2 needs a view without fixed nuisances")
        prof = profile_nuisances(y, f, a[np.ix_(rows, view.free)], view.whitener,
                                 view.prior_mean, view.prior)
        return prof.chi2

    # ------------------------------------------------------------------------------------
    def view(self, name: str, rows: np.ndarray, fixed_from: View | None = None, *,
             band: bool = False, scale: bool = True) -> View:
        """A view over ``rows`` (bool mask or indices of transformed rows).

        Nuisances touching these rows are free, except those with data in ``fixed_from``
        (a view fitted before), which are held at that fit's values. ``band``: include the
        tolerance band (:meth:`set_band`) as unit-prior columns. ``scale=False``: without the
        model's speed-scale nuisance (its column is a derivative at the nominal parameters:
        fits run without it, their scores with it).
        """
        idx = np.flatnonzero(rows) if np.asarray(rows).dtype == bool else np.asarray(rows)
        idx = np.asarray(idx, dtype=int)
        touched = np.flatnonzero(self._support[idx].any(axis=0))
        if not scale:
            drop = set(self.layout.columns("model_scale").tolist())
            touched = np.array([j for j in touched if j not in drop], dtype=int)
        fixed = np.array([], dtype=int)
        if fixed_from is not None:
            before = set(fixed_from.free.tolist()) | set(fixed_from.fixed.tolist())
            fixed = np.array([j for j in touched if j in before], dtype=int)
        free = np.array([j for j in touched if j not in set(fixed.tolist())], dtype=int)
        r = self.layout.prior_sqrt_precision
        keep = [i for i in range(r.shape[0])
                if np.all(np.isin(np.flatnonzero(r[i]), free))]
        prior = r[np.ix_(keep, free)] if keep and free.size else np.zeros((0, free.size))
        rr = self.obs.rows
        groups = rr["run"][idx] * 100_000 + np.where(rr["speed_index"][idx] >= 0,
                                                     rr["speed_index"][idx],
                                                     90_000 + rr["kind"][idx])
        return View(name, idx, free, fixed, self.obs.whitener(idx), prior,
                    self.layout.prior_mean[free], groups,
                    self.band.shape[1] if band else 0)

    def evaluate(self, view: View, params: dict[str, float], *,
                 linear: tuple[str, ...] = (), fixed_beta: np.ndarray | None = None,
                 fixed_linear: np.ndarray | None = None) -> Evaluation:
        """Profile the nuisances (and linear cause amplitudes) for ``params`` on ``view``.

        Parameters
        ----------
        view : View
        params : dict
            Forward-model parameters (missing = nominal).
        linear : tuple of str
            Names of the linear cause amplitudes to profile (``bow``: the forward model's
            ``bow_response``); empty for none.
        fixed_beta : (m,) ndarray, optional
            Values of the view's fixed nuisances.
        fixed_linear : (2,) ndarray, optional
            Hold the linear cause amplitudes at these values (a test view: the amplitude
            is a cause parameter fitted on another view) instead of profiling them.
        """
        pred = self.predict(params)
        n_lin = 1 if linear else 0
        m = self.layout.size
        n_res = view.n_residuals
        if int(getattr(pred, "status", 0)) != 0:
            return Evaluation(math.inf, np.full(n_res, FAILED_RESIDUAL), np.full(m, np.nan),
                              np.zeros((0, 0)), np.full(2 * n_lin, np.nan), 1,
                              str(getattr(pred, "message", "prediction failed")), pred)
        lin_resp = None
        if n_lin:
            lin_resp = [getattr(pred, "bow_response", None)]
            if lin_resp[0] is None or any(b is None for b in lin_resp[0]):
                return Evaluation(math.inf, np.full(n_res, FAILED_RESIDUAL),
                                  np.full(m, np.nan), np.zeros((0, 0)), np.full(2, np.nan), 1,
                                  "the forward model gave no bow_response for a linear "
                                  "cause", pred)
        f, a, lin = self._pred_rows(pred, n_lin, lin_resp)
        rows = view.rows
        y = self.y[rows]
        fv = f[rows].copy()
        if view.fixed.size:
            if fixed_beta is None:
                raise InvalidInputError(f"view {view.name!r} needs the values of its fixed "
                                        "nuisances (fixed_beta)")
            fv += a[np.ix_(rows, view.fixed)] @ fixed_beta[view.fixed]
        des = a[np.ix_(rows, view.free)]
        if n_lin and fixed_linear is not None:
            fv += lin[rows] @ np.asarray(fixed_linear, dtype=float)
            n_lin = 0
        prior = view.prior
        mean = view.prior_mean
        nb = view.band_columns
        if nb:   # the tolerance band: columns F with a standard normal prior
            des = np.hstack([des, self.band[rows][:, :nb]])
            prior = np.block([[prior, np.zeros((prior.shape[0], nb))],
                              [np.zeros((nb, prior.shape[1])), np.eye(nb)]])
            mean = np.concatenate([mean, np.zeros(nb)])
        if n_lin:
            des = np.hstack([des, lin[rows]])
            prior = np.hstack([prior, np.zeros((prior.shape[0], 2))])
            mean = np.concatenate([mean, np.zeros(2)])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            prof: ProfileResult = profile_nuisances(y, fv, des, view.whitener, mean, prior)
            if self._scale_rows is not None:
                prof, fv = self._rescale(view, rows, des, fv, prof, mean, prior, fixed_beta)
        beta = np.full(m, np.nan)
        beta[view.free] = prof.beta[:view.free.size]
        if view.fixed.size:
            beta[view.fixed] = fixed_beta[view.fixed]
        lin_amp = prof.beta[view.free.size + nb:] if n_lin else (
            np.asarray(fixed_linear, dtype=float) if fixed_linear is not None else np.zeros(0))
        model_rows = fv + des @ prof.beta
        res = prof.residual
        if not np.all(np.isfinite(res)):
            return Evaluation(math.inf, np.full(n_res, FAILED_RESIDUAL), beta,
                              prof.covariance, lin_amp, 1, "non-finite prediction", pred)
        return Evaluation(prof.chi2, res, beta, prof.covariance, lin_amp, 0, "ok", pred,
                          y - model_rows, view.n_data)

    def _rescale(self, view, rows, des, fv, prof, mean, prior, fixed_beta):
        """Second closed-form pass: the speed-scale column is bilinear in the residual
        unbalance (``c0 + cu beta_u``), first taken at the stated unbalance; here at the
        profiled (or fixed) one."""
        c0, cu, ucols, jscale = self._scale_rows
        u = np.array(self.layout.prior_mean[ucols], dtype=float)
        for i, j in enumerate(ucols):
            where = np.flatnonzero(view.free == j)
            if where.size:
                u[i] = prof.beta[where[0]]
            elif fixed_beta is not None and j in set(view.fixed.tolist()):
                u[i] = fixed_beta[j]
        col = c0[rows] + cu[rows] @ u
        free_pos = np.flatnonzero(view.free == jscale)
        if free_pos.size:
            des = des.copy()
            des[:, free_pos[0]] = col
        elif view.fixed.size and jscale in set(view.fixed.tolist()):
            old = c0[rows] + cu[rows] @ self.layout.prior_mean[ucols]
            fv = fv + (col - old) * fixed_beta[jscale]
        else:
            return prof, fv
        return profile_nuisances(self.y[rows], fv, des, view.whitener, mean, prior), fv

    def kind_breakdown(self, view: View, ev: Evaluation) -> dict[str, dict[str, float]]:
        """Per evidence kind: number of rows and RMS of ``residual / sigma`` (each row's own
        noise + band, not whitened: readable, not additive to the chi2)."""
        out = {}
        if ev.raw_residual is None:
            return out
        z = ev.raw_residual / self.row_sd[view.rows]
        kinds = self.obs.rows["kind"][view.rows]
        for k, name in enumerate(KIND_NAMES):
            sel = kinds == k
            if sel.any():
                out[name] = {"n": int(sel.sum()), "rms_sigma": float(np.sqrt(np.mean(
                    z[sel] ** 2)))}
        return out

    def probe_breakdown(self, view: View, ev: Evaluation) -> dict[str, float]:
        """RMS ``residual / sigma`` of the 1X rows per ``run/probe``."""
        if ev.raw_residual is None:
            return {}
        z = ev.raw_residual / self.row_sd[view.rows]
        rr = self.obs.rows
        out = {}
        is1x = np.isin(rr["kind"][view.rows], (KIND_1X_RE, KIND_1X_IM))
        for r, pnames in enumerate(self.obs.probe_names):
            for p, pname in enumerate(pnames):
                sel = is1x & (rr["run"][view.rows] == r) & (rr["probe"][view.rows] == p)
                if sel.any():
                    out[f"{self.obs.run_names[r]}/{pname}"] = float(np.sqrt(np.mean(
                        z[sel] ** 2)))
        return out


def _rotated(base, perp, angles: dict[str, float], probe_names: list[list[str]]):
    """``base`` with each probe's sensing axis turned by ``angles[angle_offset[p]]``: every
    per-probe array ``r`` becomes ``cos d r + sin d r_perp`` (``perp``: the same prediction
    with every axis turned by +90 deg). Exact: a probe reads the projection of the shaft
    (or shaft-minus-housing) motion on its axis, for the 1X and the dc reading alike."""
    import copy

    out = copy.copy(base)
    out.__dict__.pop(("_rows_cache", 0), None)
    out.__dict__.pop(("_rows_cache", 1), None)
    for attr in ("unbalance_response", "fixed_response", "bow_response", "dc"):
        b, q = getattr(base, attr, None), getattr(perp, attr, None)
        if b is None or q is None:
            continue
        new = []
        for r, (br, qr) in enumerate(zip(b, q, strict=True)):
            if br is None or qr is None:
                new.append(br)
                continue
            br, qr = np.asarray(br), np.asarray(qr)
            d = np.array([angles.get(f"angle_offset[{n}]", 0.0) for n in probe_names[r]])
            shape = (1, d.size) + (1,) * (br.ndim - 2)
            c, s = np.cos(d).reshape(shape), np.sin(d).reshape(shape)
            new.append(c * br + s * qr)
        setattr(out, attr, new)
    return out


class _Failed:
    """A prediction that raised: status 1 and the message."""

    def __init__(self, message: str):
        self.status = 1
        self.message = message


# ------------------------------------------------------------------------------------------
# fitting one cause
# ------------------------------------------------------------------------------------------
@dataclass
class FitResult:
    """A cause fitted on one view.

    Attributes
    ----------
    params : dict
        Fitted nonlinear parameters (physical units).
    x : ndarray
        The same mapped to [0, 1].
    std_error_x : ndarray
        1-sigma errors in the mapped coordinates.
    evaluation : Evaluation
        At the optimum.
    nfev : int
        Model evaluations (cache hits included).
    status : int
        ``least_squares`` status (> 0 converged; 0 no nonlinear parameter; < 0 failed).
    message : str
    penalty_chi2 : float
        Prior penalty of the penalised parameters (tolerances) at the optimum.
    """

    params: dict[str, float]
    x: np.ndarray
    std_error_x: np.ndarray
    covariance_x: np.ndarray
    evaluation: Evaluation
    nfev: int
    status: int
    message: str
    starts: list = field(default_factory=list)
    penalty_chi2: float = 0.0

    @property
    def chi2(self) -> float:
        """Profiled chi2 plus the prior penalty."""
        return self.evaluation.chi2 + self.penalty_chi2


def _starts(params, x0: np.ndarray) -> list[np.ndarray]:
    """Multi-start design in [0, 1]^k: the nominal (or the prior's middle), points along
    each axis, for k >= 2 four Halton points (unscrambled, deterministic), and, when a
    parameter's nominal lies outside its prior (a rigid pedestal: stiffness inf), the
    nominal's limit at the nearest bound: so that a fit can always get back to (nearly) the
    nominal model it contains and is never scored worse than it for a bad basin."""
    k = len(params)
    pts = [x0]
    if k == 1:
        pts += [np.array([q]) for q in (0.1, 0.3, 0.5, 0.7, 0.9)]
    else:
        for i in range(k):
            for q in (0.2, 0.8):
                p = x0.copy()
                p[i] = q
                pts.append(p)
        pts += list(qmc.Halton(k, scramble=False).random(5)[1:])
    limit = np.array(x0, dtype=float)
    for i, p in enumerate(params):
        nom = float(getattr(p, "nominal", math.nan))
        if nom > p.upper:
            limit[i] = 1.0
        elif nom < p.lower:
            limit[i] = 0.0
    pts.append(limit)
    out = []
    for p in pts:
        if all(np.max(np.abs(p - o)) > 1e-9 for o in out):
            out.append(np.clip(p, 0.0, 1.0))
    return out


def fit_cause(lik: RunLikelihood, cause, view: View, *, fixed_beta=None,
              fixed_linear=None, start: dict[str, float] | None = None,
              multistart: bool = True, max_nfev: int | None = None,
              penalty: dict[str, tuple[float, float]] | None = None,
              standard_errors: bool = True) -> FitResult:
    """Fit one cause's parameters on ``view`` (bounded least squares, nuisances profiled).

    Parameters
    ----------
    lik : RunLikelihood
    cause : uqrotor.diagnosis.causes.Cause
        Applicable cause (parameters with bounds, transform, nominal; ``linear`` names).
    view : View
    fixed_beta : ndarray, optional
        Values of the view's fixed nuisances.
    start : dict, optional
        Start from these parameter values (no multi-start), e.g. a fit on another view.
    multistart : bool
        Evaluate the start design of :func:`_starts` and run the optimiser from the best
        point.
    max_nfev : int, optional
        Optimiser iterations (each costs k + 1 predictions; default 4 + 2 k, or
        :data:`REFIT_ITERATIONS` from a given ``start``).
    penalty : dict, optional
        ``{name: (mean, sd)}``: a Gaussian prior on these parameters (the stated
        tolerances), added to the residuals as ``(value - mean) / sd``.
    standard_errors : bool
        Compute them (from the optimiser's last Jacobian; its forward-difference step is
        :data:`SE_STEP`). A fit whose errors are not reported (the fitted-run fit, whose
        estimate only predicts the tested run) skips it.

    Returns
    -------
    FitResult
    """
    linear = tuple(getattr(cause, "linear", ()))
    nl = [p for p in cause.parameters if p.name not in linear]
    k = len(nl)
    calls = [0]

    pen = [(i, *penalty[p.name]) for i, p in enumerate(nl) if penalty and p.name in penalty]

    def params_of(x):
        return {p.name: from_unit(p, xi) for p, xi in zip(nl, x, strict=True)}

    def prior_rows(theta: dict[str, float]) -> np.ndarray:
        return np.array([(theta[nl[i].name] - mu) / sd for i, mu, sd in pen])

    def fun(x):
        calls[0] += 1
        theta = params_of(x)
        res = lik.evaluate(view, theta, linear=linear, fixed_beta=fixed_beta,
                           fixed_linear=fixed_linear).residual
        return np.concatenate([res, prior_rows(theta)]) if pen else res

    if k == 0:
        ev = lik.evaluate(view, {}, linear=linear, fixed_beta=fixed_beta,
                          fixed_linear=fixed_linear)
        return FitResult({}, np.zeros(0), np.zeros(0), np.zeros((0, 0)), ev, 1, 0,
                         "linear cause: closed form")
    if start is not None:
        x_start = [np.array([to_unit(p, start[p.name]) for p in nl])]
        multistart = False
    else:
        x0 = np.array([to_unit(p, p.start) for p in nl])
        x_start = _starts(nl, x0) if multistart else [np.clip(x0, 0, 1)]
    costs = [float(np.sum(fun(x) ** 2)) for x in x_start]
    order = np.argsort(costs, kind="stable")
    # one local fit from the best start (a second start from the next-best basin converged
    # to the same point in the tests that tried it, at twice the cost)
    chosen = [x_start[int(order[0])]]
    budget = max_nfev or (REFIT_ITERATIONS if start is not None else 4 + 2 * k)
    best = None
    for x in chosen:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            sol = least_squares(fun, x, bounds=(np.zeros(k), np.ones(k)), method="trf",
                                diff_step=FIT_STEP, x_scale=1.0, max_nfev=budget)
        if best is None or sol.cost < best.cost:
            best = sol
    x_hat = np.clip(best.x, 0.0, 1.0)
    if standard_errors:
        jac = np.asarray(best.jac)
        if jac.shape != (best.fun.size, k) or not np.all(np.isfinite(jac)):
            jac = _central_jacobian(fun, x_hat, SE_STEP)
        cov, se = _covariance(jac)
    else:
        cov, se = np.full((k, k), np.nan), np.full(k, np.nan)
    theta = params_of(x_hat)
    ev = lik.evaluate(view, theta, linear=linear, fixed_beta=fixed_beta,
                      fixed_linear=fixed_linear)
    pchi = float(np.sum(prior_rows(theta) ** 2)) if pen else 0.0
    return FitResult(theta, x_hat, se, cov, ev, calls[0], int(best.status),
                     str(best.message), [list(map(float, x)) for x in chosen], pchi)


#: a direction along which the whole prior range changes chi2 by less than this is not
#: determined by the data (its standard error is reported as infinite, never as 0)
UNDETERMINED_CHI2 = 1e-2


def _covariance(jac: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(J^T J)^-1`` by SVD, with infinite variance along undetermined directions."""
    _, sv, vt = np.linalg.svd(jac, full_matrices=False)
    small = sv ** 2 < UNDETERMINED_CHI2
    inv = np.where(small, 0.0, 1.0 / np.where(small, 1.0, sv) ** 2)
    cov = (vt.T * inv) @ vt
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    if small.any():
        weight = np.abs(vt[small]).max(axis=0)
        se = np.where(weight > 0.1, np.inf, se)
        cov[weight > 0.1, :] = np.nan
        cov[:, weight > 0.1] = np.nan
    return cov, se


#: a standard error is widened until moving the parameter by it (others held) raises chi2
#: by at least this much (the profile rises faster than the conditional never: a widening
#: only corrects an overconfident slope, e.g. across a kink of an iterative solve)
SE_CHECK_CHI2 = 0.5


def check_standard_errors(lik: RunLikelihood, cause, view: View, fit: FitResult,
                          max_doublings: int = 6) -> list[str]:
    """Widen overconfident standard errors of ``fit`` in place; returns notes.

    For each nonlinear parameter, chi2 is evaluated at ``x +- se`` (mapped coordinates,
    the other parameters held): a rise below :data:`SE_CHECK_CHI2` means the Jacobian's
    slope was too steep (a kink or round-off of the iterative forward model), so ``se`` is
    doubled until the rise reaches 1 (at most ``max_doublings`` times, then infinite).
    """
    linear = tuple(getattr(cause, "linear", ()))
    nl = [p for p in cause.parameters if p.name not in linear]
    base = fit.evaluation.chi2
    notes = []
    for i, p in enumerate(nl):
        se = float(fit.std_error_x[i])
        if not (math.isfinite(se) and se > 0):
            continue

        def rise(h, i=i):
            out = []
            for sgn in (-1.0, 1.0):
                x = fit.x.copy()
                x[i] = min(max(x[i] + sgn * h, 0.0), 1.0)
                if x[i] == fit.x[i]:
                    continue
                theta = {q.name: from_unit(q, xi) for q, xi in zip(nl, x, strict=True)}
                ev = lik.evaluate(view, theta, linear=linear)
                out.append(ev.chi2 - base if ev.status == 0 else math.inf)
            return min(out) if out else math.inf

        if rise(se) >= SE_CHECK_CHI2:
            continue
        h = se
        for _ in range(max_doublings):
            h *= 2.0
            if rise(h) >= 1.0:
                break
        else:
            h = math.inf
        notes.append(f"{p.name}: the Jacobian's error {se:.3g} (range units) was "
                     f"overconfident; widened to {h:.3g} by the chi2 profile")
        fit.std_error_x[i] = h
    return notes


def _central_jacobian(fun, x: np.ndarray, step: float) -> np.ndarray:
    """Central differences of ``step`` in [0, 1] coordinates, one-sided at a bound."""
    cols = []
    for j in range(x.size):
        up, dn = x.copy(), x.copy()
        up[j] = min(x[j] + step, 1.0)
        dn[j] = max(x[j] - step, 0.0)
        cols.append((fun(up) - fun(dn)) / (up[j] - dn[j]))
    return np.column_stack(cols)


def adequacy_p(chi2: float, dof: int) -> float:
    """Goodness-of-fit p-value: probability of a chi2 at least this large for ``dof``."""
    return float(scipy.stats.chi2.sf(chi2, max(int(dof), 1)))


__all__.append("adequacy_p")
