"""Nuisance parameters of a run-level diagnosis, profiled out in closed form.

Three nuisances are in every model of a rig's runs (``measurement/2`` datasets,
docs/design/measurement.md) and are never a cause (docs/design/diagnosis_runs.md sec. 2):

=====================  ====================================================================
nuisance               model
=====================  ====================================================================
slow roll ``s``        per run and probe a constant complex 1X vector (mechanical and
                       electrical runout, the slow-roll part of a bow), in the 1X reading
                       at every speed. ``slow_roll="estimate"`` (default): the vector is the
                       mean reading over the run's slow-roll speeds (``slow_roll_max_rpm``,
                       default the lowest three), subtracted from the other speeds; the
                       subtraction error is common to all speeds, so the transformed
                       readings carry the covariance ``sigma^2 I + sigma^2 / n_sr 1 1^T``
                       (not independent sigmas). ``slow_roll="fit"``: a free (flat-prior)
                       linear nuisance fitted with everything else, all speeds kept.
residual unbalance     per unbalance plane of the rig (its ``[[unbalances]]``) a complex
``u``                  ``mass_radius exp(i angle)`` [kg m], with a Gaussian prior about the
                       stated value whose radial / tangential standard deviations come from
                       the stated magnitude / angle range (a uniform range of half-width
                       ``a`` -> ``sigma = a / sqrt(3)``, the variance of the uniform). A
                       run's known trial weight is *added* to it (``u + u_added[r]``).
dc reference ``d``     per run and probe an unknown constant of the gap reading (gap
                       voltages are relative): a flat-prior linear nuisance.
sensing angle          per probe with a stated angle tolerance: ``angle_offset[p]``, linear
                       (column: the readings with the axis turned by 90 deg), Gaussian prior
model speed scale      ``model_speed_scale``: the model's natural frequencies and onset known
                       to a relative sd (column ``-w df/dw`` from a speed-shifted
                       prediction, :func:`speed_scale_column`), Gaussian prior
=====================  ====================================================================

The model's own 1X accuracy is a variance floor (:meth:`Observations.set_accuracy_floor`),
whitened exactly with the slow-roll covariance by :class:`BlockWhitener`.

Everything is linear in the nuisances: the prediction of the observation vector is
``f(theta) + A(theta) beta`` with ``beta = (u, s, d)``, so for given cause parameters
``theta`` the nuisances are the generalised-least-squares solution with their Gaussian
priors (variable projection, Golub & Pereyra 1973): :func:`profile_nuisances`. The profiled
chi2 of a linear Gaussian model with ``q`` flat nuisances follows ``chi2(N - q)``.

Observation rows (:class:`Observations`): the in-phase and quadrature part of every 1X
reading (``X = amp exp(-i phase)``, m), every dc gap reading (m), per run the onset speed
(rad/s) and the whirl frequency at the onset (Hz); NaN readings are simply absent.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import xarray as xr

from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_choice, check_nonnegative

__all__ = [
    "KIND_1X_RE", "KIND_1X_IM", "KIND_DC", "KIND_ONSET", "KIND_WHIRL", "KIND_NAMES",
    "SLOW_ROLL_MODES", "UnbalanceRange", "Observations", "NuisanceLayout",
    "ProfileResult", "slow_roll_mask", "added_unbalance", "collect_observations",
    "nuisance_layout", "design", "speed_scale_column", "profile_nuisances", "whiten",
    "BlockWhitener",
    "DenseWhitener",
]

KIND_1X_RE, KIND_1X_IM, KIND_DC, KIND_ONSET, KIND_WHIRL = range(5)
#: row kind -> name (reports, datasets)
KIND_NAMES = ("1x_real", "1x_imag", "dc_gap", "onset_speed", "whirl_frequency")
SLOW_ROLL_MODES = ("estimate", "fit")
#: speeds taken as slow roll when a run does not say (``slow_roll_max_rpm``)
DEFAULT_SLOW_ROLL_SPEEDS = 3
#: whirl-frequency datum: the median sub-synchronous frequency over the speeds up to this
#: film linearity (:meth:`Observations.set_linearity_floor`): a film force expanded about the
#: static state in the orbit size ``a`` over the gap ``h`` has its cubic term (the 1X error of
#: the linearised coefficients) of relative size ~ ``(a/h)^2`` and its quadratic term (a dc
#: shift the static equilibrium misses) of size ~ ``a^2 / h``; for a film law ``h^-n`` the
#: factors are ``(n+1)(n+2)/8`` and ``(n+1)/4``. A journal bearing's stiffness grows like
#: ``h^-1`` to ``h^-2`` between moderate and high eccentricity (n = 1-2: 0.75-1.5 and
#: 0.5-0.75); the round values below sit in those ranges. Their sign depends on the orbit's
#: shape and the film, so they enter as zero-mean model errors of these standard deviations
LINEARITY_1X = 1.0
LINEARITY_DC = 0.5
#: factor above the measured onset (the linear threshold's frequency is that of the onset)
WHIRL_WINDOW = 1.1
#: a speed below the measured onset where some probe reads a sub-synchronous amplitude
#: larger than this times its 1X already whirls (the onset reading is late, or a whirl
#: precursor has grown): its 1X and dc readings are a limit cycle's, not the linear forced
#: response, and are not used (a dc 10 sigma off at such a speed on the virtual Jeffcott rig)
WHIRL_DOMINANT = 1.0


@dataclass(frozen=True)
class UnbalanceRange:
    """Stated range of the actual residual unbalance about the rig's ``[[unbalances]]``.

    Attributes
    ----------
    magnitude : float
        Relative half-width of the magnitude range (0.1 = +-10 %), or its relative standard
        deviation when ``magnitude_distribution`` is ``"normal"``.
    angle : float
        Half-width of the angle range [rad] (or its standard deviation).
    magnitude_distribution, angle_distribution : str
        ``"uniform"`` (default) or ``"normal"``.

    Each half-width ``a`` of a uniform range becomes a Gaussian prior of the same variance,
    ``sigma = a / sqrt(3)``, radial (magnitude) and tangential (angle x magnitude). The
    default, when the rig's ``[tolerances]`` do not state it (``unbalance_mass_radius``,
    ``unbalance_phase_deg``), is +-50 % and +-30 deg: a residual unbalance is rarely known
    better.
    """

    magnitude: float = 0.5
    angle: float = math.radians(30.0)
    magnitude_distribution: str = "uniform"
    angle_distribution: str = "uniform"

    def __post_init__(self) -> None:
        check_nonnegative("unbalance magnitude range", self.magnitude)
        check_nonnegative("unbalance angle range", self.angle, "rad")
        check_choice("unbalance magnitude distribution", self.magnitude_distribution,
                     ("uniform", "normal"))
        check_choice("unbalance angle distribution", self.angle_distribution,
                     ("uniform", "normal"))

    @property
    def sd(self) -> tuple[float, float]:
        """Relative radial and angular standard deviations of the prior."""
        r = self.magnitude / (math.sqrt(3) if self.magnitude_distribution == "uniform" else 1)
        t = self.angle / (math.sqrt(3) if self.angle_distribution == "uniform" else 1)
        return r, t


def slow_roll_mask(run: xr.Dataset) -> np.ndarray:
    """Boolean mask over the run's speeds: the slow-roll speeds.

    ``attrs["slow_roll_max_rpm"]`` when given (speeds at or below it), otherwise the lowest
    :data:`DEFAULT_SLOW_ROLL_SPEEDS` speeds.
    """
    rpm = np.asarray(run["speed"].values, dtype=float) * 60.0 / (2.0 * math.pi)
    limit = run.attrs.get("slow_roll_max_rpm")
    if limit is not None and not (isinstance(limit, float) and math.isnan(limit)):
        return rpm <= float(limit) * (1.0 + 1e-9)
    mask = np.zeros(rpm.size, dtype=bool)
    mask[:min(DEFAULT_SLOW_ROLL_SPEEDS, rpm.size)] = True
    return mask


def added_unbalance(run: xr.Dataset) -> list[tuple[float, complex]]:
    """The run's known added unbalances as ``(axial position [m], complex [kg m])``."""
    text = run.attrs.get("added_unbalances", "[]")
    items = json.loads(text) if isinstance(text, str) else list(text)
    out = []
    for i, it in enumerate(items):
        try:
            mr = float(it["mass_radius"])
            ang = math.radians(float(it.get("angle_deg", 0.0)))
            z = float(it["position"])
        except (KeyError, TypeError, ValueError):
            raise InvalidInputError(
                f"run {run.attrs.get('run', '?')!r}: added_unbalances[{i}] must have "
                f"mass_radius [kg m], angle_deg and position [m], got {it!r}") from None
        out.append((z, mr * complex(math.cos(ang), math.sin(ang))))
    return out


def _noise_1x(run: xr.Dataset) -> np.ndarray:
    n_probe = run.sizes["probe"]
    if "noise_1x" in run.variables:
        v = np.asarray(run["noise_1x"].values, dtype=float).reshape(-1)
        v = np.broadcast_to(v, (n_probe,)).copy()
    elif "noise_1x" in run.attrs:
        v = np.full(n_probe, float(run.attrs["noise_1x"]))
    else:
        raise InvalidInputError(f"run {run.attrs.get('run', '?')!r}: noise_1x must be given "
                                "(attribute or variable over probe, m 0-pk), got none")
    if not np.all(np.isfinite(v) & (v > 0)):
        raise InvalidInputError(f"run {run.attrs.get('run', '?')!r}: noise_1x must be > 0 m, "
                                f"got {v.tolist()}")
    return v


def _scalar_noise(run: xr.Dataset, key: str, unit: str) -> float:
    v = run.attrs.get(key)
    try:
        v = float(v)
    except (TypeError, ValueError):
        v = math.nan
    if not (math.isfinite(v) and v > 0):
        raise InvalidInputError(f"run {run.attrs.get('run', '?')!r}: {key} must be a number "
                                f"> 0 {unit} when the reading is present, got "
                                f"{run.attrs.get(key)!r}")
    return v


@dataclass
class Observations:
    """Every reading of every run as one vector of raw observation rows, plus the linear
    slow-roll transform into the rows the likelihood uses.

    Attributes
    ----------
    y, sigma : (n_raw,) ndarray
        Reading and its 1-sigma noise (m for 1X parts and dc, rad/s onset, Hz whirl).
    run, speed_index, probe, kind : (n_raw,) int ndarray
        Where each row comes from (``probe``/``speed_index`` -1 for per-run scalars).
    slow_roll : (n_raw,) bool ndarray
        1X rows at a slow-roll speed.
    transform : scipy.sparse.csr_matrix
        ``(n_rows, n_raw)``: the likelihood's rows are ``transform @ raw`` (estimate mode:
        the slow-roll mean subtracted per run, probe and part, slow-roll rows dropped).
    rows : dict of (n_rows,) ndarray
        ``run``, ``speed_index``, ``probe``, ``kind`` of each transformed row, its reading's
        noise ``sigma`` and its slow-roll ``group`` (-1 for none).
    group_c : (n_groups,) ndarray
        ``1 / n_sr`` of each slow-roll group (run, probe, part): the transformed rows of a
        group have the covariance ``sigma^2 (I + group_c 1 1^T)``.
    fitted_slow_roll : list of (run, probe)
        Probes whose slow roll is a fitted nuisance (``slow_roll="fit"``, or a probe
        without a reading at the slow-roll speeds).
    onset_measured : list of float
        Per run the measured onset [rad/s] (NaN: none in the speed range, None: no reading).
    top_speed : list of float
        Per run the highest speed [rad/s].
    used_speeds : list of (n_speed,) bool ndarray
        Per run the speeds whose 1X / dc readings are used (not above a measured onset).
    run_names, probe_names : list
        Per run its name and its probe names.
    notes : list of str
        What the assembly decided (readings above the onset dropped, probes whose slow
        roll had to be fitted).
    """

    y: np.ndarray
    sigma: np.ndarray
    run: np.ndarray
    speed_index: np.ndarray
    probe: np.ndarray
    kind: np.ndarray
    slow_roll: np.ndarray
    transform: sp.csr_matrix
    rows: dict[str, np.ndarray]
    group_c: np.ndarray
    slow_roll_mode: str
    fitted_slow_roll: list[tuple[int, int]]
    slow_roll_masks: list[np.ndarray]
    onset_measured: list[float | None]
    top_speed: list[float]
    used_speeds: list[np.ndarray]
    run_names: list[str]
    probe_names: list[list[str]]
    notes: list[str] = field(default_factory=list)
    extra_variance: np.ndarray = None

    def __post_init__(self) -> None:
        if self.extra_variance is None:
            self.extra_variance = np.zeros(self.n_rows)

    @property
    def n_raw(self) -> int:
        return int(self.y.size)

    @property
    def n_rows(self) -> int:
        return int(self.transform.shape[0])

    @property
    def y_rows(self) -> np.ndarray:
        """The transformed observation vector."""
        return self.transform @ self.y

    @property
    def covariance(self) -> np.ndarray:
        """Dense covariance of the transformed rows, ``T diag(sigma^2) T^T`` plus the
        accuracy floor on the diagonal."""
        return (self.transform @ sp.diags(self.sigma ** 2) @ self.transform.T).toarray() \
            + np.diag(self.extra_variance)

    @property
    def row_variance(self) -> np.ndarray:
        """Variance of each transformed row: noise, slow-roll subtraction, accuracy floor."""
        g = self.rows["group"]
        c = np.where(g >= 0, self.group_c[np.maximum(g, 0)], 0.0)
        return self.rows["sigma"] ** 2 * (1.0 + c) + self.extra_variance

    def set_accuracy_floor(self, raw_prediction: np.ndarray, relative_sd: float) -> None:
        """Add ``(relative_sd |X|)^2 / 2`` to the variance of each part of every 1X row,
        ``X`` the complex reading of ``raw_prediction`` (raw rows) at that speed and probe:
        the model's own accuracy, isotropic in the complex plane."""
        pred = np.asarray(raw_prediction, dtype=float)
        mag2 = np.zeros(self.n_raw)
        key = self.run * 10_000_000 + self.speed_index * 1000 + self.probe
        is1x = np.isin(self.kind, (KIND_1X_RE, KIND_1X_IM))
        labels, inv = np.unique(key[is1x], return_inverse=True)
        sums = np.bincount(inv, weights=pred[is1x] ** 2, minlength=labels.size)
        mag2[is1x] = sums[inv]
        raw_var = 0.5 * relative_sd ** 2 * mag2
        self.extra_variance = raw_var[self.rows["raw_index"]]

    def set_linearity_floor(self, raw_prediction: np.ndarray, orbit_ratio: list,
                            dc_shift: list, kappa_1x: float = LINEARITY_1X,
                            kappa_dc: float = LINEARITY_DC) -> None:
        """Add the linearised film's own error to the variance (on top of
        :meth:`set_accuracy_floor`): per run and speed, with ``q = a / h`` the largest
        journal orbit over its film gap and ``a^2 / h`` (m) the largest quadratic dc
        term over the bearings, a 1X reading ``X`` gets the isotropic complex sd
        ``kappa_1x q^2 |X|`` and a dc reading the sd ``kappa_dc a^2 / h`` (docs/design/
        diagnosis_runs.md, "film linearity").

        Parameters
        ----------
        raw_prediction : (n_raw,) ndarray
            The nominal model's raw rows (1X parts, m).
        orbit_ratio, dc_shift : list of (n_speed,) ndarray
            Per run ``max_b a_b / h_b`` (-) and ``max_b a_b^2 / h_b`` (m).
        """
        pred = np.asarray(raw_prediction, dtype=float)
        var = np.zeros(self.n_raw)
        has = self.speed_index >= 0
        q = np.zeros(self.n_raw)
        dcs = np.zeros(self.n_raw)
        for r in range(len(orbit_ratio)):
            sel = has & (self.run == r)
            q[sel] = np.nan_to_num(np.asarray(orbit_ratio[r])[self.speed_index[sel]])
            dcs[sel] = np.nan_to_num(np.asarray(dc_shift[r])[self.speed_index[sel]])
        is1x = np.isin(self.kind, (KIND_1X_RE, KIND_1X_IM))
        key = self.run * 10_000_000 + self.speed_index * 1000 + self.probe
        labels, inv = np.unique(key[is1x], return_inverse=True)
        mag2 = np.zeros(self.n_raw)
        mag2[is1x] = np.bincount(inv, weights=pred[is1x] ** 2, minlength=labels.size)[inv]
        var[is1x] = 0.5 * (kappa_1x * q[is1x] ** 2) ** 2 * mag2[is1x]
        isdc = self.kind == KIND_DC
        var[isdc] = (kappa_dc * dcs[isdc]) ** 2
        self.extra_variance = self.extra_variance + var[self.rows["raw_index"]]

    def whitener(self, rows=None) -> BlockWhitener:
        """Whitening operator of the transformed rows ``rows`` (default all)."""
        idx = np.arange(self.n_rows) if rows is None else np.asarray(rows, dtype=int)
        return BlockWhitener(self.rows["sigma"][idx], self.rows["group"][idx], self.group_c,
                             self.extra_variance[idx])


def collect_observations(runs: list[xr.Dataset], *, slow_roll: str = "estimate",
                         use_above_onset: bool = False) -> Observations:
    """Observation rows of ``runs`` (measurement/2 datasets, in the model's run order).

    Parameters
    ----------
    runs : list of xarray.Dataset
    slow_roll : {"estimate", "fit"}
        See the module docstring.
    use_above_onset : bool
        Keep 1X and dc readings at speeds above a run's measured onset (default False: the
        rotor whirls there in a limit cycle that the linear forced response does not
        describe).
    """
    check_choice("slow_roll", slow_roll, SLOW_ROLL_MODES)
    y, sig, run_i, spd, prb, knd, sr = [], [], [], [], [], [], []
    masks, onsets, tops, used, notes = [], [], [], [], []

    def add(value, sigma, r, k, p, kind, slow=False):
        y.append(value)
        sig.append(sigma)
        run_i.append(r)
        spd.append(k)
        prb.append(p)
        knd.append(kind)
        sr.append(slow)

    for r, run in enumerate(runs):
        name = run.attrs.get("run", f"run{r}")
        speeds = np.asarray(run["speed"].values, dtype=float)
        tops.append(float(speeds.max()))
        mask_sr = slow_roll_mask(run)
        masks.append(mask_sr)
        onset = None
        if "onset_speed" in run.variables:
            onset = float(run["onset_speed"].values)
        onsets.append(onset)
        keep = np.ones(speeds.size, dtype=bool)
        if onset is not None and math.isfinite(onset) and not use_above_onset:
            keep = speeds <= onset * (1.0 + 1e-9)
            if (~keep).any():
                notes.append(f"{name}: 1X and dc readings above the measured onset "
                             f"{onset * 30 / math.pi:.0f} rpm not used ({int((~keep).sum())} "
                             "speeds)")
        if "subsync_amp" in run.variables and not use_above_onset:
            a_sub = np.asarray(run["subsync_amp"].values, dtype=float)
            a_1x = np.asarray(run["amp_1x"].values, dtype=float)
            with np.errstate(invalid="ignore"):
                whirl = np.any(a_sub > WHIRL_DOMINANT * a_1x, axis=1)
            drop = keep & whirl
            if drop.any():
                keep = keep & ~whirl
                notes.append(f"{name}: 1X and dc readings not used at "
                             f"{', '.join(f'{w * 30 / math.pi:.0f}' for w in speeds[drop])} "
                             f"rpm, where a sub-synchronous whirl larger than {WHIRL_DOMINANT:g}"
                             " x the 1X is measured (the rotor whirls there: a forced linear "
                             "response does not describe it)")
        used.append(keep)
        x = np.asarray(run["amp_1x"].values, dtype=float) * np.exp(
            -1j * np.asarray(run["phase_1x"].values, dtype=float))
        noise = _noise_1x(run)
        for k in range(speeds.size):
            if not keep[k]:
                continue
            for p in range(x.shape[1]):
                if np.isfinite(x[k, p]):
                    add(x[k, p].real, noise[p], r, k, p, KIND_1X_RE, bool(mask_sr[k]))
                    add(x[k, p].imag, noise[p], r, k, p, KIND_1X_IM, bool(mask_sr[k]))
        if "dc_gap" in run.variables:
            dc = np.asarray(run["dc_gap"].values, dtype=float)
            if np.isfinite(dc).any():
                s_dc = _scalar_noise(run, "noise_dc_gap", "m")
                for k in range(speeds.size):
                    for p in range(dc.shape[1]):
                        if keep[k] and np.isfinite(dc[k, p]):
                            add(dc[k, p], s_dc, r, k, p, KIND_DC)
        if onset is not None:
            s_on = _scalar_noise(run, "noise_onset_speed", "rad/s")
            # a NaN onset is a censored reading: no instability up to the top speed
            add(onset if math.isfinite(onset) else tops[-1], s_on, r, -1, -1, KIND_ONSET)
            if math.isfinite(onset) and "subsync_freq" in run.variables:
                f = np.asarray(run["subsync_freq"].values, dtype=float)
                window = (speeds >= onset * (1 - 1e-9)) & (speeds <= WHIRL_WINDOW * onset)
                sel = np.flatnonzero(window & np.isfinite(f))
                if sel.size == 0:   # the first readings after the onset
                    sel = np.flatnonzero((speeds >= onset * (1 - 1e-9)) & np.isfinite(f))[:3]
                if sel.size:
                    # the model's whirl frequency is the one at its own onset; an oil whirl's
                    # frequency tracks the speed (df/dOmega = f/Omega), a whip's is locked
                    # (0): the readings' own slope, clipped to that range (tracking with one
                    # reading), carries the readings' speeds above the measured onset and
                    # the onset's own error into the reading's error
                    f_med = float(np.median(f[sel]))
                    track = f_med / onset
                    slope = track
                    if sel.size >= 2 and np.ptp(speeds[sel]) > 0:
                        slope = float(np.clip(np.polyfit(speeds[sel], f[sel], 1)[0], 0.0,
                                              track))
                    drift = slope * (float(np.median(speeds[sel])) - onset)
                    s_f = _scalar_noise(run, "noise_subsync_freq", "Hz") / math.sqrt(sel.size)
                    add(f_med, math.sqrt(s_f ** 2 + drift ** 2 + (slope * s_on) ** 2),
                        r, -1, -1, KIND_WHIRL)
    obs_y = np.array(y, dtype=float)
    obs = dict(run=np.array(run_i, int), speed_index=np.array(spd, int),
               probe=np.array(prb, int), kind=np.array(knd, int))
    sig_a = np.array(sig, dtype=float)
    slow = np.array(sr, dtype=bool)
    n_raw = obs_y.size
    # --- the slow-roll transform -----------------------------------------------------------
    t_rows, t_cols, t_vals, keep_rows = [], [], [], []
    fitted = []
    is1x = np.isin(obs["kind"], (KIND_1X_RE, KIND_1X_IM))
    drop = np.zeros(n_raw, dtype=bool)
    groups: dict[tuple[int, int, int], np.ndarray] = {}
    if slow_roll == "estimate":
        for r in range(len(runs)):
            for p in np.unique(obs["probe"][(obs["run"] == r) & is1x]):
                sel = (obs["run"] == r) & (obs["probe"] == p)
                if not (sel & slow & is1x).any():
                    fitted.append((r, int(p)))
                    notes.append(f"{runs[r].attrs.get('run', f'run{r}')}: probe "
                                 f"{runs[r]['probe'].values[p]} has no reading at the "
                                 "slow-roll speeds; its slow roll is fitted")
                    continue
                for kind in (KIND_1X_RE, KIND_1X_IM):
                    groups[(r, int(p), kind)] = np.flatnonzero(sel & slow
                                                               & (obs["kind"] == kind))
                drop |= sel & slow & is1x
    else:
        for r in range(len(runs)):
            for p in np.unique(obs["probe"][(obs["run"] == r) & is1x]):
                fitted.append((r, int(p)))
    out = 0
    group_of: dict[tuple[int, int, int], int] = {}
    row_group = []
    for i in range(n_raw):
        if drop[i]:
            continue
        t_rows.append(out)
        t_cols.append(i)
        t_vals.append(1.0)
        key = (int(obs["run"][i]), int(obs["probe"][i]), int(obs["kind"][i]))
        if key in groups:
            g = groups[key]
            t_rows.extend([out] * g.size)
            t_cols.extend(g.tolist())
            t_vals.extend([-1.0 / g.size] * g.size)
            if np.any(sig_a[g] != sig_a[i]):   # pragma: no cover - noise is per probe
                raise InvalidInputError("noise_1x must be the same at every speed of a probe")
            row_group.append(group_of.setdefault(key, len(group_of)))
        else:
            row_group.append(-1)
        keep_rows.append(i)
        out += 1
    transform = sp.csr_matrix((t_vals, (t_rows, t_cols)), shape=(out, n_raw))
    keep_rows = np.array(keep_rows, dtype=int)
    rows = {k: v[keep_rows] for k, v in obs.items()}
    rows["sigma"] = sig_a[keep_rows]
    rows["group"] = np.array(row_group, dtype=int)
    rows["raw_index"] = keep_rows
    group_c = np.zeros(len(group_of))
    for key, g in group_of.items():
        group_c[g] = 1.0 / groups[key].size
    return Observations(obs_y, sig_a, obs["run"], obs["speed_index"], obs["probe"],
                        obs["kind"], slow, transform, rows, group_c, slow_roll, fitted, masks,
                        onsets, tops, used,
                        [str(run.attrs.get("run", f"run{r}")) for r, run in enumerate(runs)],
                        [[str(v) for v in run["probe"].values] for run in runs], notes)


@dataclass
class NuisanceLayout:
    """Columns of the nuisance vector ``beta`` and their Gaussian priors.

    Attributes
    ----------
    names : list of str
        e.g. ``u[0.7]_real``, ``u[0.7]_imag`` (residual unbalance at the plane z = 0.7 m,
        kg m), ``s[run1,probe_a]_real`` (slow roll, m), ``d[run1,probe_a]`` (dc reference,
        m).
    kind : list of str
        ``"unbalance"``, ``"slow_roll"``, ``"dc_reference"``, ``"probe_angle"``.
    run_of, probe_of, plane_of : (m,) int ndarray
        Run, probe and model plane of each column (-1 where it does not apply).
    part : (m,) int ndarray
        0 real part, 1 imaginary part (unbalance, slow roll), -1 (dc reference).
    prior_mean : (m,) ndarray
        The stated residual unbalance for ``u`` columns, 0 otherwise.
    prior_sqrt_precision : (q, m) ndarray
        Rows ``R`` with ``R (beta - prior_mean)`` standard normal; flat nuisances have none.
    flat : (m,) bool ndarray
        No prior (free).
    residual_planes : list of int
        Model planes carrying a residual-unbalance nuisance (index into ``model.planes``).
    stated : (n_res,) complex ndarray
        The rig's stated unbalance at those planes [kg m].
    added : list of (n_plane,) complex ndarray
        Per run the known added unbalance at every model plane [kg m].
    angle_probes : list of str
        Probes whose sensing-angle tolerance is a linear nuisance (kind ``"probe_angle"``).
    """

    names: list[str]
    kind: list[str]
    run_of: np.ndarray
    probe_of: np.ndarray
    plane_of: np.ndarray
    part: np.ndarray
    prior_mean: np.ndarray
    prior_sqrt_precision: np.ndarray
    flat: np.ndarray
    residual_planes: list[int]
    stated: np.ndarray
    added: list[np.ndarray]
    angle_probes: list[str] = field(default_factory=list)

    @property
    def size(self) -> int:
        return len(self.names)

    @property
    def n_flat(self) -> int:
        return int(self.flat.sum())

    def columns(self, kind: str) -> np.ndarray:
        """Indices of the columns of one kind."""
        return np.array([j for j, k in enumerate(self.kind) if k == kind], dtype=int)


def _plane_index(planes: np.ndarray, z: float, what: str) -> int:
    d = np.abs(np.asarray(planes, dtype=float) - z)
    if d.size == 0 or d.min() > 1e-6:
        raise InvalidInputError(f"{what} position must be one of the model's unbalance planes "
                                f"{np.asarray(planes).tolist()} m, got {z} m")
    return int(np.argmin(d))


def nuisance_layout(rig_document: dict, planes, runs: list[xr.Dataset], obs: Observations,
                    unbalance_range: UnbalanceRange | None = None,
                    angle_tolerances: dict[str, float] | None = None,
                    model_speed_sd: float | None = None) -> NuisanceLayout:
    """The nuisance columns and priors for a rig, its model planes and its runs.

    Parameters
    ----------
    rig_document : dict
        The rig TOML document (its ``[[unbalances]]`` are the stated residual unbalance).
    planes : sequence of float
        Axial positions [m] of the model's unbalance planes (``RigEvidenceModel.planes``).
    runs : list of xarray.Dataset
    obs : Observations
    unbalance_range : UnbalanceRange, optional
        Stated range of the residual unbalance (default :class:`UnbalanceRange()`); a plane
        whose stated unbalance is zero, or a zero range, gives a flat prior.
    angle_tolerances : dict, optional
        ``{probe name: sd [rad]}``: the probe's sensing angle is a linear nuisance
        ``angle_offset[p]`` with this Gaussian prior (a reading turns with its axis as
        ``cos d r + sin d r_perp ~ r + d r_perp``, the ``r_perp`` of :func:`design`).
    model_speed_sd : float, optional
        Relative standard deviation of the model's speed scale (its natural frequencies and
        onset known only to this accuracy): a linear nuisance ``model_speed_scale`` with
        this Gaussian prior, column :func:`design`'s ``scale``.
    """
    rng = unbalance_range or UnbalanceRange()
    planes = np.asarray(planes, dtype=float)
    stated: dict[int, complex] = {}
    for i, t in enumerate(rig_document.get("unbalances", [])):
        j = _plane_index(planes, float(t["position"]), f"unbalances[{i}]")
        ang = math.radians(float(t.get("phase_deg", 0.0)))
        stated[j] = stated.get(j, 0j) + float(t["mass_radius"]) * complex(math.cos(ang),
                                                                          math.sin(ang))
    added = []
    for r, run in enumerate(runs):
        a = np.zeros(planes.size, dtype=complex)
        for z, val in added_unbalance(run):
            a[_plane_index(planes, z, f"run {run.attrs.get('run', r)} added unbalance")] += val
        added.append(a)
    names, kinds, mean, flat, run_of, probe_of, plane_of, part = ([] for _ in range(8))
    prec_blocks = []
    res_planes = sorted(stated)

    def add(name, kind, mu, is_flat, r=-1, p=-1, j=-1, q=-1):
        names.append(name)
        kinds.append(kind)
        mean.append(mu)
        flat.append(is_flat)
        run_of.append(r)
        probe_of.append(p)
        plane_of.append(j)
        part.append(q)

    for j in res_planes:
        u0 = stated[j]
        mag = abs(u0)
        sr, st = rng.sd[0] * mag, rng.sd[1] * mag
        free = mag == 0 or sr <= 0 or st <= 0
        if not free:
            c, s = u0.real / mag, u0.imag / mag
            rot = np.array([[c, -s], [s, c]])   # columns: radial, tangential directions
            # R (beta - mean) ~ N(0, I) with R = diag(1/sr, 1/st) rot^T
            prec_blocks.append((len(names), np.diag([1 / sr, 1 / st]) @ rot.T))
        add(f"u[{planes[j]:g}]_real", "unbalance", u0.real, free, j=j, q=0)
        add(f"u[{planes[j]:g}]_imag", "unbalance", u0.imag, free, j=j, q=1)
    for r, p in obs.fitted_slow_roll:
        label = f"{obs.run_names[r]},{obs.probe_names[r][p]}"
        add(f"s[{label}]_real", "slow_roll", 0.0, True, r, p, q=0)
        add(f"s[{label}]_imag", "slow_roll", 0.0, True, r, p, q=1)
    dc = obs.rows["kind"] == KIND_DC
    for r in range(len(runs)):
        for p in np.unique(obs.rows["probe"][dc & (obs.rows["run"] == r)]):
            add(f"d[{obs.run_names[r]},{obs.probe_names[r][p]}]", "dc_reference", 0.0, True,
                r, int(p))
    if model_speed_sd:
        prec_blocks.append((len(names), np.array([[1.0 / model_speed_sd]])))
        add("model_speed_scale", "model_scale", 0.0, False)
    angle_probes = []
    for name, sd in (angle_tolerances or {}).items():
        if not any(name in pn for pn in obs.probe_names):
            continue
        prec_blocks.append((len(names), np.array([[1.0 / sd]])))
        add(f"angle_offset[{name}]", "probe_angle", 0.0, False)
        angle_probes.append(name)
    m = len(names)
    rows = []
    for start, block in prec_blocks:
        full = np.zeros((block.shape[0], m))
        full[:, start:start + block.shape[1]] = block
        rows.append(full)
    prec = np.vstack(rows) if rows else np.zeros((0, m))
    return NuisanceLayout(names, kinds, np.array(run_of, int), np.array(probe_of, int),
                          np.array(plane_of, int), np.array(part, int),
                          np.array(mean, float), prec, np.array(flat, bool), res_planes,
                          np.array([stated[j] for j in res_planes], complex), added,
                          angle_probes)


def _parts(z: np.ndarray, kind: np.ndarray) -> np.ndarray:
    return np.where(kind == KIND_1X_RE, np.real(z), np.imag(z))


def design(obs: Observations, layout: NuisanceLayout, pred, *, onset_cap: float,
           linear_responses: list | None = None, perp=None, scale=None
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Raw prediction ``f`` and nuisance design ``A`` (raw rows) of one model prediction.

    The prediction of the raw observations is ``f + A beta (+ L b)``.

    Parameters
    ----------
    obs : Observations
    layout : NuisanceLayout
    pred : object
        A forward-model prediction (docs/design/diagnosis_runs.md sec. 1): per run
        ``fixed_response``, ``unbalance_response``, ``dc``; ``onset_speed`` [rad/s],
        ``whirl_frequency`` [Hz].
    onset_cap : float
        Speed [rad/s] standing for "stable over the model's range" (``onset_speed`` inf).
    linear_responses : list, optional
        Per linear cause amplitude a list over runs of (n_speed, n_probe) complex responses
        per unit complex amplitude (``bow_response``): two columns of ``L`` each (real,
        imaginary part of the amplitude).
    perp : object, optional
        The prediction with every sensing axis turned by +90 deg (at the nominal rig): the
        derivative of the readings with respect to a probe's angle, the columns of the
        ``probe_angle`` nuisances (at the stated unbalance).
    scale : (n_raw,) ndarray, optional
        Column of the ``model_speed_scale`` nuisance (:func:`speed_scale_column` at the
        stated unbalance).

    Returns
    -------
    f : (n_raw,) ndarray
        Prediction with the run's added unbalance only (no residual unbalance, zero slow
        roll and dc reference).
    A : (n_raw, m) ndarray
        Derivative with respect to the nuisances.
    L : (n_raw, 2 n_linear) ndarray
    """
    n = obs.n_raw
    f = np.zeros(n)
    a = np.zeros((n, layout.size))
    n_lin = len(linear_responses) if linear_responses else 0
    lin = np.zeros((n, 2 * n_lin))
    kind = obs.kind
    is1x = np.isin(kind, (KIND_1X_RE, KIND_1X_IM))
    u_cols = layout.columns("unbalance")
    for r in range(len(layout.added)):
        rows = np.flatnonzero(is1x & (obs.run == r))
        if rows.size:
            k, p, kd = obs.speed_index[rows], obs.probe[rows], kind[rows]
            h = np.asarray(pred.unbalance_response[r])[k, p, :]          # (rows, n_plane)
            z = np.asarray(pred.fixed_response[r])[k, p] + h @ layout.added[r]
            f[rows] = _parts(z, kd)
            for j in u_cols:   # d reading / d Re(u) = h, / d Im(u) = i h
                hj = h[:, layout.plane_of[j]]
                a[rows, j] = _parts(hj if layout.part[j] == 0 else 1j * hj, kd)
            for li in range(n_lin):
                b = np.asarray(linear_responses[li][r])[k, p]
                lin[rows, 2 * li] = _parts(b, kd)
                lin[rows, 2 * li + 1] = _parts(1j * b, kd)
        rows = np.flatnonzero((kind == KIND_DC) & (obs.run == r))
        if rows.size:
            f[rows] = np.asarray(pred.dc[r])[obs.speed_index[rows], obs.probe[rows]]
    for j in layout.columns("slow_roll"):
        part = KIND_1X_RE if layout.part[j] == 0 else KIND_1X_IM
        a[(kind == part) & (obs.run == layout.run_of[j]) & (obs.probe == layout.probe_of[j]),
          j] = 1.0
    for j in layout.columns("dc_reference"):
        a[(kind == KIND_DC) & (obs.run == layout.run_of[j])
          & (obs.probe == layout.probe_of[j]), j] = 1.0
    if scale is not None:
        for j in layout.columns("model_scale"):
            a[:, j] = scale
    if perp is not None:
        for j in layout.columns("probe_angle"):
            pname = layout.names[j][len("angle_offset["):-1]
            for r, names in enumerate(obs.probe_names):
                if pname not in names:
                    continue
                p = names.index(pname)
                total = layout.added[r].astype(complex).copy()
                total[layout.residual_planes] += layout.stated
                z = (np.asarray(perp.fixed_response[r])[:, p]
                     + np.asarray(perp.unbalance_response[r])[:, p, :] @ total)
                rows = np.flatnonzero(is1x & (obs.run == r) & (obs.probe == p))
                a[rows, j] = _parts(z[obs.speed_index[rows]], kind[rows])
                rows = np.flatnonzero((kind == KIND_DC) & (obs.run == r) & (obs.probe == p))
                a[rows, j] = np.asarray(perp.dc[r])[obs.speed_index[rows], p]
    onset = float(pred.onset_speed)
    whirl = float(pred.whirl_frequency)
    for i in np.flatnonzero(kind == KIND_ONSET):
        r = obs.run[i]
        meas = obs.onset_measured[r]
        model = onset if math.isfinite(onset) else max(onset_cap, obs.y[i])
        if meas is not None and not math.isfinite(meas):
            # censored: no onset up to the run's top speed (the row's reading); the model
            # is penalised only when it predicts one below it
            model = min(model, obs.top_speed[r])
        f[i] = model
    for i in np.flatnonzero(kind == KIND_WHIRL):
        f[i] = whirl if math.isfinite(whirl) else obs.y[i]
    return f, a, lin


class BlockWhitener:
    """``Sigma^-1/2`` of rows whose covariance is ``s_i^2`` on the diagonal (noise plus the
    model's accuracy floor) plus, within each slow-roll group, ``b^2 1 1^T`` (the
    subtraction's common error, ``b^2 = sigma^2 / n_sr``).

    With ``g = b / s`` per row: ``Sigma = S (I + g g^T) S`` and ``(I + g g^T)^-1/2 = I - (1 -
    1 / sqrt(1 + |g|^2)) g g^T / |g|^2``: O(n), exact.
    """

    def __init__(self, sigma: np.ndarray, group: np.ndarray, group_c: np.ndarray,
                 extra_variance: np.ndarray | None = None):
        sig = np.asarray(sigma, dtype=float)
        ev = np.zeros_like(sig) if extra_variance is None else np.asarray(extra_variance, float)
        self.sigma = np.sqrt(sig ** 2 + ev)
        g = np.asarray(group, dtype=int)
        sel = np.flatnonzero(g >= 0)
        self.n = self.sigma.size
        if sel.size:
            labels, inv = np.unique(g[sel], return_inverse=True)
            gvec = np.zeros(self.n)
            gvec[sel] = sig[sel] * np.sqrt(group_c[labels][inv]) / self.sigma[sel]
            norm2 = np.bincount(inv, weights=gvec[sel] ** 2)
            beta = 1.0 - 1.0 / np.sqrt(1.0 + norm2)
            # x -> x - ghat beta ghat^T x per group: M (rows x groups) holds ghat
            ghat = gvec[sel] / np.sqrt(norm2[inv])
            self._m = sp.csr_matrix((ghat, (sel, inv)), shape=(self.n, labels.size))
            self._w = beta
        else:
            self._m = None

    def apply(self, x: np.ndarray) -> np.ndarray:
        """Whitened ``x`` ((n,) or (n, k))."""
        x = np.asarray(x, dtype=float)
        z = x / (self.sigma if x.ndim == 1 else self.sigma[:, None])
        if self._m is not None:
            proj = self._m.T @ z
            z = z - self._m @ (proj * (self._w if z.ndim == 1 else self._w[:, None]))
        return z


class DenseWhitener:
    """``Sigma^-1/2`` by the lower Cholesky factor of a dense covariance."""

    def __init__(self, covariance: np.ndarray):
        c = np.asarray(covariance, dtype=float)
        jitter = 0.0
        for _ in range(6):
            try:
                self.chol = scipy.linalg.cholesky(c + jitter * np.eye(c.shape[0]), lower=True)
                break
            except np.linalg.LinAlgError:
                jitter = max(jitter * 100, 1e-12 * float(np.max(np.diag(c))))
        else:
            raise InvalidInputError("the observation covariance is not positive definite")
        self.n = c.shape[0]

    def apply(self, x: np.ndarray) -> np.ndarray:
        return scipy.linalg.solve_triangular(self.chol, x, lower=True, check_finite=False)


def speed_scale_column(obs: Observations, layout: NuisanceLayout, nominal, shifted,
                       delta: float, *, onset_cap: float) -> tuple[np.ndarray, np.ndarray]:
    """Derivative of the raw rows with respect to a relative speed-scale error ``e`` of the
    model (the truth's natural frequencies ``(1 + e)`` times the model's).

    The truth's reading at speed ``w`` is then about the model's at ``w / (1 + e)``:
    ``d/de = -w df/dw``, taken as ``-(f(w (1 + delta)) - f(w)) / delta`` from ``shifted``, the
    model's prediction at the runs' speeds times ``1 + delta``; the onset and the whirl
    frequency scale with ``1 + e`` (their value; 0 for a stable model). The 1X part is
    linear in the residual unbalance, so the column is returned as ``(c0, cu)``: the column
    at unbalance ``beta_u`` is ``c0 + cu @ beta_u`` (``cu``: one column per unbalance
    nuisance).
    """
    f0, a0, _ = design(obs, layout, nominal, onset_cap=onset_cap)
    f1, a1, _ = design(obs, layout, shifted, onset_cap=onset_cap)
    ucols = layout.columns("unbalance")
    c0 = -(f1 - f0) / delta
    cu = -(a1[:, ucols] - a0[:, ucols]) / delta
    onset = float(nominal.onset_speed)
    whirl = float(nominal.whirl_frequency)
    c0[obs.kind == KIND_ONSET] = onset if math.isfinite(onset) else 0.0
    c0[obs.kind == KIND_WHIRL] = whirl if math.isfinite(whirl) else 0.0
    return c0, cu


def whiten(covariance: np.ndarray) -> DenseWhitener:
    """A whitening operator for a dense covariance (:class:`DenseWhitener`)."""
    return DenseWhitener(covariance)


@dataclass
class ProfileResult:
    """Nuisances profiled out for one prediction.

    Attributes
    ----------
    beta : (m_free,) ndarray
        GLS estimate of the free nuisances (and linear cause amplitudes).
    covariance : (m_free, m_free) ndarray
    residual : (n + q,) ndarray
        Whitened data residuals followed by the prior residuals; its squared norm is the
        profiled chi2.
    n_data : int
        Number of data rows (the first entries of ``residual``).
    """

    beta: np.ndarray
    covariance: np.ndarray
    residual: np.ndarray
    n_data: int

    @property
    def chi2(self) -> float:
        return float(self.residual @ self.residual)

    @property
    def data_residual(self) -> np.ndarray:
        return self.residual[:self.n_data]


def profile_nuisances(y: np.ndarray, f: np.ndarray, a: np.ndarray, whitener,
                      prior_mean: np.ndarray | None = None,
                      prior_sqrt_precision: np.ndarray | None = None) -> ProfileResult:
    """Generalised least squares for the linear nuisances ``beta`` with Gaussian priors.

    Minimises ``|W (y - f - A beta)|^2 + |R (beta - beta0)|^2`` in closed form (the
    augmented system solved by ``lstsq``), where ``W = Sigma^-1/2`` whitens the noise and
    ``R`` is the prior's square-root precision (rows; flat nuisances have none).

    Parameters
    ----------
    y, f : (n,) ndarray
        Observations and the prediction without the nuisances.
    a : (n, m) ndarray
        Design of the nuisances.
    whitener : BlockWhitener or DenseWhitener
        ``Sigma^-1/2`` of the covariance of ``y`` (:meth:`Observations.whitener`,
        :func:`whiten`).
    prior_mean : (m,) ndarray, optional
    prior_sqrt_precision : (q, m) ndarray, optional

    Returns
    -------
    ProfileResult
    """
    n, m = a.shape
    r0 = whitener.apply(y - f)
    if m == 0:
        return ProfileResult(np.zeros(0), np.zeros((0, 0)), r0, n)
    aw = whitener.apply(a)
    if prior_sqrt_precision is not None and prior_sqrt_precision.shape[0]:
        rp = prior_sqrt_precision
        b0 = rp @ (prior_mean if prior_mean is not None else np.zeros(m))
        mat = np.vstack([aw, rp])
        rhs = np.concatenate([r0, b0])
    else:
        mat, rhs = aw, r0
    # column scaling: unbalance [kg m] and displacements [m] differ by decades
    scale = np.linalg.norm(mat, axis=0)
    scale[scale == 0] = 1.0
    coef, *_ = np.linalg.lstsq(mat / scale, rhs, rcond=None)
    beta = coef / scale
    res = rhs - mat @ beta
    cov_s = np.linalg.pinv((mat / scale).T @ (mat / scale))
    cov = cov_s / np.outer(scale, scale)
    return ProfileResult(beta, cov, res, n)
