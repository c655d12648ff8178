"""Nuisances profiled in closed form (uqrotor.diagnosis.nuisance): GLS with priors, the
slow-roll subtraction's common error, residual unbalance with a trial weight added."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from uqrotor.diagnosis import nuisance as N
from uqrotor.errors import InvalidInputError


def _standin():
    path = Path(__file__).with_name("standin_evidence.py")
    if "standin_evidence" not in sys.modules:
        spec = importlib.util.spec_from_file_location("standin_evidence", path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules["standin_evidence"] = mod
        spec.loader.exec_module(mod)
    return sys.modules["standin_evidence"]


S = _standin()
U_TRUE = 2.1e-4 * np.exp(1j * math.radians(33.0))
SLOW = np.array([3e-6 + 1e-6j, -2e-6j, 1e-6, 4e-6 + 2e-6j])


def test_profile_is_the_closed_form_gls():
    """beta = (A^T S^-1 A + P)^-1 (A^T S^-1 (y - f) + P beta0), cov = (A^T S^-1 A + P)^-1,
    chi2 = |L^-1 r|^2 + |R (beta - beta0)|^2, for a correlated covariance and a mixed
    flat / Gaussian prior."""
    rng = np.random.default_rng(4)
    n, m = 40, 4
    a = rng.standard_normal((n, m)) * np.array([1e3, 1.0, 1.0, 1e-3])   # badly scaled
    g = rng.standard_normal((n, n))
    cov = 0.1 * g @ g.T / n + np.eye(n)
    y, f = rng.standard_normal(n), 0.1 * rng.standard_normal(n)
    beta0 = np.array([0.0, 0.5, 0.0, 0.0])
    r = np.zeros((2, m))
    r[0, 1], r[1, 2] = 1 / 0.3, 1 / 2.0                      # columns 0 and 3 flat
    res = N.profile_nuisances(y, f, a, N.whiten(cov), beta0, r)
    si = np.linalg.inv(cov)
    p = r.T @ r
    h = a.T @ si @ a + p
    beta = np.linalg.solve(h, a.T @ si @ (y - f) + p @ beta0)
    np.testing.assert_allclose(res.beta, beta, rtol=1e-8)
    np.testing.assert_allclose(res.covariance, np.linalg.inv(h), rtol=1e-7)
    e = y - f - a @ beta
    chi2 = e @ si @ e + (beta - beta0) @ p @ (beta - beta0)
    assert res.chi2 == pytest.approx(chi2, rel=1e-9)
    assert res.n_data == n and res.residual.size == n + 2


def test_known_nuisances_are_recovered_with_the_stated_covariance():
    """A linear model with known nuisances: over 400 noise draws the estimates scatter with
    the returned covariance (z-scores of unit variance) and the profiled chi2 has the mean
    N - q_flat of a chi2 with q_flat flat nuisances removed (the prior rows add as many
    pseudo-data as prior nuisances)."""
    rng = np.random.default_rng(11)
    n, m = 60, 3
    a = rng.standard_normal((n, m))
    cov = np.eye(n) + 0.5 * np.ones((n, n)) / n * 10       # a common error, like slow roll
    chol = N.whiten(cov)
    beta_true = np.array([1.0, -2.0, 0.5])
    r = np.zeros((1, m))
    r[0, 2] = 1 / 0.4                                       # column 2: prior N(0.5, 0.4)
    beta0 = np.array([0.0, 0.0, 0.5])
    z, chi2 = [], []
    for _ in range(400):
        prior_draw = beta_true.copy()
        prior_draw[2] = 0.5 + 0.4 * rng.standard_normal()   # the truth drawn from its prior
        y = a @ prior_draw + chol.chol @ rng.standard_normal(n)
        res = N.profile_nuisances(y, np.zeros(n), a, chol, beta0, r)
        z.append((res.beta - prior_draw) / np.sqrt(np.diag(res.covariance)))
        chi2.append(res.chi2)
    z = np.array(z)
    # sd of a sample sd of 400 unit normals ~ 0.035
    np.testing.assert_allclose(z.std(axis=0), 1.0, atol=0.12)
    np.testing.assert_allclose(z.mean(axis=0), 0.0, atol=0.17)
    dof = n - 2
    # mean of 400 chi2(dof): sd sqrt(2 dof / 400) ~ 0.54
    assert np.mean(chi2) == pytest.approx(dof, abs=2.0)


def _runs(trial=True, **kw):
    runs = [S.empty_run("ref", **kw)]
    if trial:
        runs.append(S.empty_run("trial", added=[(1.0e-4, 90.0, 0.3)], **kw))
    return runs


def test_slow_roll_subtraction_carries_a_common_error():
    """Estimate mode: each transformed 1X part is reading - mean(slow-roll readings), so
    its covariance is sigma^2 (I + 1 1^T / n_sr) within a probe and part; over 300 noise
    draws the chi2 at the true nuisances has mean n_rows with this covariance, and
    n_rows (1 + 1 / n_sr) with the readings' own independent sigmas (what a user who
    subtracts the slow roll and forgets its error gets)."""
    model = S.StandinEvidenceModel(_runs(trial=False, dc=False))
    runs = _runs(trial=False, dc=False, slow_roll_max_rpm=500.0)
    obs = N.collect_observations(S.synthesize(model, runs, {}, unbalance=U_TRUE,
                                              slow_roll=SLOW, seed=0))
    n_sr = int(N.slow_roll_mask(runs[0]).sum())
    assert n_sr == 3                                   # 100, 269, 438 rpm <= 500 rpm
    sel = (obs.rows["probe"] == 1) & (obs.rows["kind"] == N.KIND_1X_IM)
    block = obs.covariance[np.ix_(sel, sel)]
    s2 = 0.5e-6 ** 2
    np.testing.assert_allclose(block, s2 * (np.eye(sel.sum()) + 1.0 / n_sr), rtol=1e-12)
    other = (obs.rows["probe"] == 2) & (obs.rows["kind"] == N.KIND_1X_IM)
    assert np.all(obs.covariance[np.ix_(sel, other)] == 0)
    layout = N.nuisance_layout(S.RIG_DOCUMENT, model.planes, runs, obs)
    f, a, _ = N.design(obs, layout, model.predict({}), onset_cap=1e4)
    chol = obs.whitener()
    # the block whitener is Sigma^-1/2 of the dense covariance: |W x|^2 = x^T Sigma^-1 x
    x = np.random.default_rng(2).standard_normal(obs.n_rows) * 1e-6
    assert np.sum(chol.apply(x) ** 2) == pytest.approx(
        x @ np.linalg.solve(obs.covariance, x), rel=1e-9)
    sub = np.flatnonzero(obs.rows["speed_index"] % 2 == 0)      # a view's subset of rows
    xs = x[sub]
    assert np.sum(obs.whitener(sub).apply(xs) ** 2) == pytest.approx(
        xs @ np.linalg.solve(obs.covariance[np.ix_(sub, sub)], xs), rel=1e-9)
    chol_diag = N.whiten(np.diag(np.full(obs.n_rows, 0.5e-6 ** 2)))
    # with a model accuracy floor (a different variance per row) it still is exact
    floored = N.collect_observations(S.synthesize(model, runs, {}, unbalance=U_TRUE,
                                                  slow_roll=SLOW, seed=0))
    f_raw, a_raw, _ = N.design(floored, layout, model.predict({}), onset_cap=1e4)
    floored.set_accuracy_floor(f_raw + a_raw @ layout.prior_mean, 0.01)
    assert floored.extra_variance.max() > 0.5e-6 ** 2
    assert np.sum(floored.whitener(sub).apply(xs) ** 2) == pytest.approx(
        xs @ np.linalg.solve(floored.covariance[np.ix_(sub, sub)], xs), rel=1e-9)
    beta = np.array([U_TRUE.real, U_TRUE.imag])
    full, diag = [], []
    for seed in range(300):
        o = N.collect_observations(S.synthesize(model, runs, {}, unbalance=U_TRUE,
                                                slow_roll=SLOW, seed=seed))
        r = o.y_rows - o.transform @ (f + a @ beta)
        full.append(N.profile_nuisances(r, 0 * r, np.zeros((r.size, 0)), chol).chi2)
        diag.append(N.profile_nuisances(r, 0 * r, np.zeros((r.size, 0)), chol_diag).chi2)
    n = obs.n_rows
    assert np.mean(full) == pytest.approx(n, abs=4 * math.sqrt(2 * n / 300))
    # the naive chi2's excess is the subtraction error; its sd over 300 draws is < 1.7
    assert np.mean(diag) == pytest.approx(n * (1 + 1 / n_sr), abs=8.0)


def test_trial_weight_is_added_to_the_residual_unbalance_not_scaled():
    """The trial run's prediction is f = h u_added (+ fixed) with the residual unbalance a
    nuisance of the same columns h in both runs: the fit recovers the actual residual
    unbalance (not residual + trial, not a scaled copy) within 3 sigma, at chi2 ~ dof."""
    runs0 = _runs()
    model = S.StandinEvidenceModel(runs0)
    runs = S.synthesize(model, runs0, {}, unbalance=U_TRUE, slow_roll=SLOW,
                        dc_reference=[1e-4, 2e-4, 0.0, -1e-4], seed=3)
    obs = N.collect_observations(runs)
    layout = N.nuisance_layout(S.RIG_DOCUMENT, model.planes, runs, obs)
    pred = model.predict({})
    f, a, _ = N.design(obs, layout, pred, onset_cap=1e4)
    ucols = layout.columns("unbalance")
    trial = (obs.run == 1) & (obs.kind == N.KIND_1X_RE)
    h = pred.unbalance_response[1][obs.speed_index[trial], obs.probe[trial], 0]
    np.testing.assert_allclose(f[trial], (h * 1e-4 * 1j).real, rtol=1e-12)   # 1e-4 at 90 deg
    np.testing.assert_allclose(a[trial, ucols[0]], h.real, rtol=1e-12)
    ref = (obs.run == 0) & (obs.kind == N.KIND_1X_RE)
    assert np.all(f[ref] == 0)                          # the reference run adds nothing
    res = N.profile_nuisances(obs.y_rows, obs.transform @ f, obs.transform @ a,
                              obs.whitener(), layout.prior_mean,
                              layout.prior_sqrt_precision)
    u = complex(res.beta[ucols[0]], res.beta[ucols[1]])
    se = math.sqrt(res.covariance[ucols[0], ucols[0]])
    assert abs(u - U_TRUE) < 3 * math.sqrt(2) * se
    dof = obs.n_rows - layout.n_flat
    assert res.chi2 == pytest.approx(dof, abs=5 * math.sqrt(2 * dof))
    dcols = layout.columns("dc_reference")
    np.testing.assert_allclose(res.beta[dcols[:4]], [1e-4, 2e-4, 0.0, -1e-4], atol=1e-6)


def test_unbalance_prior_is_radial_and_tangential():
    """Without data on u the profile returns the stated value with the prior covariance
    rot diag((a |u0|)^2 / 3, (b |u0|)^2 / 3) rot^T (a uniform range's variance)."""
    runs = _runs(trial=False, dc=False)
    model = S.StandinEvidenceModel(runs)
    obs = N.collect_observations(S.synthesize(model, runs, {}, unbalance=U_TRUE,
                                              slow_roll=SLOW))
    rng = N.UnbalanceRange(magnitude=0.1, angle=math.radians(5.0))
    layout = N.nuisance_layout(S.RIG_DOCUMENT, model.planes, runs, obs, rng)
    u0 = 2e-4 * np.exp(1j * math.radians(30.0))
    np.testing.assert_allclose(layout.prior_mean, [u0.real, u0.imag])
    res = N.profile_nuisances(np.zeros(3), np.zeros(3), np.zeros((3, 2)), N.whiten(np.eye(3)),
                              layout.prior_mean, layout.prior_sqrt_precision)
    np.testing.assert_allclose(res.beta, [u0.real, u0.imag], rtol=1e-10)
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    rot = np.array([[c, -s], [s, c]])
    want = rot @ np.diag([(0.1 * 2e-4) ** 2 / 3, (math.radians(5) * 2e-4) ** 2 / 3]) @ rot.T
    np.testing.assert_allclose(res.covariance, want, rtol=1e-8)
    flat = N.nuisance_layout({"unbalances": []}, model.planes, runs, obs)
    assert flat.size == 0                                # no stated unbalance: no column


def test_missing_readings_are_absent_and_probes_without_slow_roll_are_fitted():
    runs = _runs(trial=False)
    model = S.StandinEvidenceModel(runs)
    ds = S.synthesize(model, runs, {}, unbalance=U_TRUE, slow_roll=SLOW)[0]
    full = N.collect_observations([ds])
    ds["amp_1x"].values[:, 3] = np.nan                 # probe p3 missing
    ds["phase_1x"].values[:, 3] = np.nan
    ds["amp_1x"].values[:3, 2] = np.nan                # p2 lacks its slow-roll speeds
    ds["phase_1x"].values[:3, 2] = np.nan
    obs = N.collect_observations([ds])
    assert not np.any((obs.probe == 3) & np.isin(obs.kind, (N.KIND_1X_RE, N.KIND_1X_IM)))
    assert obs.fitted_slow_roll == [(0, 2)]
    assert any("p2" in note and "fitted" in note for note in obs.notes)
    assert full.n_raw - obs.n_raw == 2 * (30 + 3)
    layout = N.nuisance_layout(S.RIG_DOCUMENT, model.planes, [ds], obs)
    assert "s[ref,p2]_real" in layout.names
    fit = N.collect_observations([ds], slow_roll="fit")
    assert len(fit.fitted_slow_roll) == 3 and fit.n_rows == fit.n_raw


def test_readings_above_the_measured_onset_are_dropped():
    runs = [S.empty_run("r", onset=300.0)]
    model = S.StandinEvidenceModel(runs)
    ds = S.synthesize(model, runs, {}, unbalance=U_TRUE, slow_roll=SLOW)[0]
    ds["onset_speed"] = ((), 300.0)
    ds["subsync_freq"].values[:] = np.where(ds["speed"].values >= 300.0, 48.0, np.nan)
    obs = N.collect_observations([ds])
    kept = ds["speed"].values[obs.speed_index[obs.kind == N.KIND_1X_RE]]
    assert kept.max() <= 300.0
    assert np.sum(obs.kind == N.KIND_ONSET) == 1
    whirl = obs.y[obs.kind == N.KIND_WHIRL]
    assert whirl.tolist() == [48.0]
    assert any("above the measured onset" in n for n in obs.notes)


def test_readings_where_a_whirl_dominates_below_the_onset_are_dropped():
    """A late onset reading: just below it the rotor already whirls with a sub-synchronous
    orbit larger than its 1X; those speeds' 1X and dc readings are a limit cycle's and are
    not used (a whirl smaller than the 1X, a precursor, keeps them)."""
    runs = [S.empty_run("r", onset=300.0)]
    model = S.StandinEvidenceModel(runs)
    ds = S.synthesize(model, runs, {}, unbalance=U_TRUE, slow_roll=SLOW)[0]
    ds["onset_speed"] = ((), 300.0)
    s = ds["speed"].values
    a1 = ds["amp_1x"].values
    sub = np.full(a1.shape, np.nan)
    below = np.flatnonzero(s <= 300.0)
    whirling, precursor = below[-1], below[-2]
    sub[whirling, 1] = 3.0 * a1[whirling, 1]
    sub[precursor, :] = 0.5 * a1[precursor, :]
    ds["subsync_amp"] = (("speed", "probe"), sub)
    obs = N.collect_observations([ds])
    kept = set(obs.speed_index[obs.kind == N.KIND_1X_RE].tolist())
    assert whirling not in kept and precursor in kept
    assert set(below.tolist()) - kept == {whirling}
    assert any("sub-synchronous whirl larger than" in n for n in obs.notes)
    assert N.collect_observations([ds], use_above_onset=True).n_raw > obs.n_raw


def test_bad_inputs_name_the_field():
    runs = _runs(trial=False)
    ds = runs[0].copy()
    del ds.attrs["noise_1x"]
    with pytest.raises(InvalidInputError, match="noise_1x"):
        N.collect_observations([ds])
    ds = runs[0].copy()
    ds.attrs["noise_dc_gap"] = -1.0
    with pytest.raises(InvalidInputError, match="noise_dc_gap"):
        N.collect_observations([ds])
    ds = runs[0].copy()
    ds.attrs["added_unbalances"] = json.dumps([{"angle_deg": 0.0}])
    with pytest.raises(InvalidInputError, match=r"added_unbalances\[0\]"):
        N.added_unbalance(ds)
    model = S.StandinEvidenceModel(runs)
    obs = N.collect_observations(runs)
    with pytest.raises(InvalidInputError, match="unbalance planes"):
        N.nuisance_layout({"unbalances": [{"position": 0.5, "mass_radius": 1e-4}]},
                          model.planes, runs, obs)
    with pytest.raises(InvalidInputError, match="slow_roll"):
        N.collect_observations(runs, slow_roll="subtract")


def test_linearity_floor_is_the_expansion_error_of_the_orbit():
    """1X rows get the isotropic variance (q^2 |X|)^2 / 2 per part (kappa_1x = 1), dc rows
    (0.5 a^2/h)^2; no orbit, no floor; it adds to what is there."""
    runs = [S.empty_run("r")]
    model = S.StandinEvidenceModel(runs)
    ds = S.synthesize(model, runs, {}, unbalance=U_TRUE, slow_roll=SLOW)[0]
    obs = N.collect_observations([ds])
    n_s = ds.sizes["speed"]
    x = np.zeros(obs.n_raw)
    is1x = np.isin(obs.kind, (N.KIND_1X_RE, N.KIND_1X_IM))
    x[is1x] = 3e-6                                         # |X| = 3 um sqrt(2) per reading
    before = obs.extra_variance.copy()
    obs.set_linearity_floor(x, [np.zeros(n_s)], [np.zeros(n_s)])
    np.testing.assert_array_equal(obs.extra_variance, before)
    obs.set_linearity_floor(x, [np.full(n_s, 0.3)], [np.full(n_s, 2e-6)])
    rows = obs.rows
    k = rows["kind"]
    one_x = np.isin(k, (N.KIND_1X_RE, N.KIND_1X_IM))
    expect_1x = 0.5 * (0.3 ** 2) ** 2 * (2 * 3e-6 ** 2)
    np.testing.assert_allclose(obs.extra_variance[one_x], expect_1x, rtol=1e-12)
    np.testing.assert_allclose(obs.extra_variance[k == N.KIND_DC], (0.5 * 2e-6) ** 2,
                               rtol=1e-12)
    assert np.all(obs.extra_variance[k == N.KIND_ONSET] == 0.0)


def _whirl_sigma(freq_of_rpm):
    run = S.empty_run("r", speeds_rpm=np.linspace(1000.0, 5000.0, 41), onset=300.0)
    rpm = run["speed_rpm"].values
    run["subsync_freq"].values[:] = np.where(run["speed"].values >= 300.0,
                                             freq_of_rpm(rpm), np.nan)
    obs = N.collect_observations([run])
    return float(obs.sigma[obs.kind == N.KIND_WHIRL][0])


def test_whirl_reading_error_follows_the_readings_slope():
    """A tracking whirl (f = 0.47 x speed) carries its drift over the window and the onset's
    error; a locked whip (constant f) only its stated noise over sqrt(n)."""
    tracking = _whirl_sigma(lambda rpm: 0.47 * rpm / 60)
    locked = _whirl_sigma(lambda rpm: 0 * rpm + 20.0)
    n = 3                                   # readings within 1.1 x the onset (300 rad/s)
    assert locked == pytest.approx(0.3 / math.sqrt(n), rel=1e-9)
    assert tracking > 3 * locked
