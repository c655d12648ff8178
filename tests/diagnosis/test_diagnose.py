"""Hidden effects in synthetic data are found, sized within 2 sigma; noise alone is not
"explained"; the statistics match closed forms where the model is linear.

All datasets use the short-bearing film (Ocvirk, closed form) so the whole file runs in
about 20 s; the diagnosis does not know which effect was hidden.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from uqrotor.diagnosis import MeasurementModel, diagnose, fit_effect, synthesize
from uqrotor.diagnosis.diagnose import holdout_mask, measured_values, residual_indicators
from uqrotor.errors import InvalidInputError

ROOT = Path(__file__).resolve().parents[2]
BEARING = ROOT / "data" / "bearings" / "pietkiewicz2017_two_groove.toml"
RIG = ROOT / "data" / "rigs" / "pietkiewicz2017_jeffcott.toml"
LOCUS_RPM = np.linspace(800.0, 7000.0, 16)
RUNUP_RPM = np.linspace(1000.0, 5000.0, 17)


def _locus(hidden, seed, noise=0.4e-6):
    return synthesize("static_locus", BEARING, LOCUS_RPM, hidden=hidden, noise=noise,
                      seed=seed, bearing_model="short")


def _runup(hidden, seed, noise=2e-6):
    return synthesize("unbalance_response", RIG, RUNUP_RPM, hidden=hidden, noise=noise,
                      seed=seed, probe_x="disc_x", probe_y="disc_y", bearing_model="short")


def _estimate(fit, name):
    i = [p.name for p in fit.parameters].index(name)
    return fit.estimate[i], fit.std_error[i]


# hidden effect, its true adjustments, the dataset builder, the seed. Sizes: a few percent
# of the load / clearance / viscosity, i.e. a few to ~10 sigma of the measurement noise.
HIDDEN = [
    ("seal_force", {"force_x": -90.0}, _locus, 11),
    ("probe_offset", {"offset_x": 2.0e-6, "offset_y": -1.5e-6}, _locus, 12),
    ("viscosity", {"viscosity_factor": 0.75}, _runup, 13),
    ("runout", {"runout_real": 6e-6, "runout_imag": -4e-6}, _runup, 14),
]


@pytest.mark.parametrize("effect, truth, make, seed", HIDDEN, ids=[h[0] for h in HIDDEN])
def test_hidden_effect_is_ranked_first_and_sized_within_two_sigma(effect, truth, make, seed):
    d = diagnose(make(truth, seed), holdout=0.5)
    assert d.best is not None, d.verdict
    assert d.best.effect == effect, d.verdict
    for name, value in truth.items():
        est, se = _estimate(d.best, name)
        # the reported 1-sigma error must cover the truth at 2 sigma (95 % for a correct
        # error; the seed is fixed, so this is deterministic)
        assert abs(est - value) <= 2 * se, (name, est, se, value)
        assert se < 0.25 * abs(value)   # and the effect is actually resolved
    assert d.adequate   # the right effect brings the residuals to the noise level
    # gain: the extended model leaves noise-sized residuals, on fitted and held-out speeds
    assert d.rms(d.best.chi2) < 1.3 < d.rms(d.baseline_chi2)
    n_hold = int(d.holdout.sum())
    assert d.rms(d.best.holdout_chi2, n_hold) < 1.5 < d.rms(d.baseline_holdout_chi2, n_hold)


@pytest.mark.parametrize("make, seed", [(_locus, 21), (_runup, 22)], ids=["locus", "runup"])
def test_noise_alone_is_not_explained(make, seed):
    d = diagnose(make({}, seed), holdout=0.0)
    assert d.best is None, d.verdict
    assert "no candidate effect" in d.verdict
    # with the correct model, chi2 / N is 1 within a few sigma of its sampling spread
    # (chi2_N has std sqrt(2 N))
    n = d.n_residuals
    assert abs(d.baseline_chi2 - n) < 4 * math.sqrt(2 * n)


def test_same_seed_same_data_other_seed_other_data():
    a = _locus({"force_x": 50.0}, seed=5)
    b = _locus({"force_x": 50.0}, seed=5)
    c = _locus({"force_x": 50.0}, seed=6)
    np.testing.assert_array_equal(a["position"].values, b["position"].values)
    assert not np.allclose(a["position"].values, c["position"].values)
    assert a.attrs["seed_entropy"] == "5"
    # and the noise has the requested size: the sample std of 32 draws of N(0, s) lies
    # within 35 % of s with probability > 0.99
    truth = MeasurementModel(a).predict({"force_x": 50.0})
    assert 0.65 < np.std(a["position"].values - truth) / 0.4e-6 < 1.35


def test_linear_effect_standard_error_is_the_closed_form():
    """A probe offset is linear in the data: the estimate is the mean residual and its
    standard error sigma / sqrt(n) exactly."""
    ds = _locus({"offset_x": 1e-6}, seed=3)
    model = MeasurementModel(ds)
    fit = fit_effect(model, ds, "probe_offset")
    base = model.predict()
    mean_res = np.mean(measured_values(ds) - base, axis=0)
    sigma, n = 0.4e-6, LOCUS_RPM.size
    # least squares of a constant = the mean; 1e-9 m is far below sigma / sqrt(n) = 1e-7 m
    np.testing.assert_allclose(fit.estimate, mean_res, atol=1e-9)
    np.testing.assert_allclose(fit.std_error, sigma / math.sqrt(n), rtol=1e-3)


def test_runout_standard_error_is_the_closed_form():
    """A runout vector enters both probes (x at 0 deg, y at 90 deg): each component is seen
    by 2 n residuals of weight 1 / sigma, so its standard error is sigma / sqrt(2 n)."""
    ds = _runup({"runout_real": 3e-6}, seed=8)
    fit = fit_effect(MeasurementModel(ds), ds, "runout")
    np.testing.assert_allclose(fit.std_error, 2e-6 / math.sqrt(2 * RUNUP_RPM.size),
                               rtol=1e-3)


def test_indicators_point_at_the_cause():
    _, hints = residual_indicators(*_with_baseline(_runup({"runout_real": 1.2e-5}, seed=9)))
    assert any("runout" in h for h in hints)
    ind, _ = residual_indicators(*_with_baseline(_locus({"offset_x": 3e-6}, seed=10)))
    # a constant horizontal offset: a large horizontal bias, no vertical one, no trend
    # (each indicator is N(0, 1) without the effect; the bias is 3 um / 0.4 um x sqrt(16))
    assert ind["bias_z_x"] > 20 and abs(ind["bias_z_y"]) < 4 and abs(ind["trend_z_x"]) < 4
    # a viscosity change slides the journal along the model's locus (the position depends on
    # the Sommerfeld number only, mu Omega); a horizontal force pushes it off the locus
    ind, hints = residual_indicators(*_with_baseline(_locus({"viscosity_factor": 0.85}, 10)))
    assert ind["along_locus_fraction"] > 0.9 and "Sommerfeld" in hints[0]
    ind, hints = residual_indicators(*_with_baseline(_locus({"force_x": -150.0}, 10)))
    assert ind["along_locus_fraction"] < 0.5 and "static force" in hints[0]


def _with_baseline(ds):
    return ds, MeasurementModel(ds).predict()


def test_holdout_mask_interleaves_and_keeps_the_ends():
    m = holdout_mask(17, 0.5)
    assert m.sum() == 8 and not m[0] and not m[-1]
    assert not np.any(m[1:] & m[:-1])   # no two neighbours held out together
    assert not holdout_mask(10, 0.0).any()
    with pytest.raises(InvalidInputError, match=r"holdout must lie in \[0, 0.8\], got 0.9"):
        holdout_mask(10, 0.9)


def test_bad_effect_names_are_rejected():
    ds = _locus({}, seed=1)
    with pytest.raises(InvalidInputError, match=r"effect must be one of .*got 'oil'"):
        diagnose(ds, ["oil"])
    with pytest.raises(InvalidInputError, match=r"for kind 'static_locus', got 'runout'"):
        diagnose(ds, ["runout"])


def test_a_model_form_error_is_not_passed_off_as_an_adequate_fix():
    """Data from the finite-length grooved bearing, diagnosed with the short-bearing film:
    a force soaks up part of the discrepancy, but the fit is flagged as not reaching the
    noise (the short film misses the grooves and the finite length: several-sigma
    structured residuals, far beyond chi2 sampling spread)."""
    ds = synthesize("static_locus", BEARING, LOCUS_RPM, hidden={"force_x": -90.0},
                    noise=0.4e-6, seed=41)
    ds.attrs["bearing_model"] = "short"
    d = diagnose(ds, ["seal_force", "probe_offset"], holdout=0.0)
    assert d.best is not None and d.adequate is False, d.verdict
    assert "model-form error" in d.verdict


def test_effects_that_do_not_apply_are_skipped_with_the_reason(tmp_path):
    cfg = tmp_path / "oil.toml"
    cfg.write_text('[bearing]\ndiameter = 0.1\nlength = 0.05\nradial_clearance = 90e-6\n'
                   'lubricant = "ISO-VG-32"\nmodel = "short"\n[operating]\nload = 1373.0\n')
    ds = synthesize("static_locus", cfg, LOCUS_RPM, hidden={"offset_x": 2e-6}, noise=0.4e-6,
                    seed=2)
    d = diagnose(ds, holdout=0.0)
    assert set(d.skipped) == {"viscosity"} and "constant 'viscosity'" in d.skipped["viscosity"]
    assert d.best is not None and d.best.effect == "probe_offset"
    with pytest.raises(InvalidInputError, match="viscosity_factor needs a constant"):
        diagnose(ds, ["viscosity"], holdout=0.0)


def test_two_hidden_effects_are_found_together():
    """A seal force and a vertical probe offset: no single effect reaches the noise, so the
    best one is refitted jointly with each other effect; the right pair wins and both sizes
    are within 2 sigma."""
    truth = {"force_x": -90.0, "offset_y": 2e-6}
    d = diagnose(_locus(truth, seed=51), holdout=0.0)
    assert d.best is not None and set(d.best.effect.split("+")) == {"seal_force",
                                                                   "probe_offset"}, d.verdict
    assert d.adequate
    for name, value in truth.items():
        est, se = _estimate(d.best, name)
        assert abs(est - value) <= 2 * se, (name, est, se, value)
    est, se = _estimate(d.best, "offset_x")   # not hidden: zero within 2 sigma
    assert abs(est) <= 2 * se
