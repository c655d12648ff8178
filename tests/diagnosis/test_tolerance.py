"""Tolerances and their PCE predictive band (uqrotor.diagnosis.tolerance)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.diagnosis.tolerance import (
    Tolerance,
    tolerance_band,
    tolerances_from_table,
)
from uqrotor.errors import InvalidInputError

X = np.linspace(0.0, 1.0, 25)


def _model(t: dict) -> np.ndarray:
    """A vector model quadratic in two tolerances: exactly a degree-2 PCE."""
    a, b = t.get("a", 1.0), t.get("b", 0.0)
    return a * X + 0.5 * a ** 2 * X ** 2 + b * np.cos(3 * X) + a * b


def _evaluate(plist):
    return [_model(p) for p in plist]


def test_band_is_the_exact_second_moment_about_the_nominal():
    """For a model quadratic in uniform tolerances the degree-2 PCE is exact: F F^T equals
    the second moment E[(f - f_nom)(f - f_nom)^T], computed here by Gauss-Legendre
    quadrature (5 x 5 points integrate degree 8 exactly); the mean and the surrogate too."""
    tol = [Tolerance("a", 1.0, 0.1), Tolerance("b", 0.0, 0.2)]
    nom = _model({})
    band = tolerance_band(_evaluate, tol, nom)
    assert band.order == 2 and band.n_failed == 0
    g, w = np.polynomial.legendre.leggauss(5)
    m2 = np.zeros((X.size, X.size))
    mean = np.zeros(X.size)
    for ga, wa in zip(g, w, strict=True):
        for gb, wb in zip(g, w, strict=True):
            f = _model({"a": 1.0 + 0.1 * ga, "b": 0.2 * gb})
            m2 += 0.25 * wa * wb * np.outer(f - nom, f - nom)
            mean += 0.25 * wa * wb * f
    np.testing.assert_allclose(band.covariance, m2, rtol=1e-8, atol=1e-14)
    np.testing.assert_allclose(band.mean, mean, rtol=1e-10, atol=1e-14)
    pts = np.array([[0.93, 1.05], [0.1, -0.17]])
    np.testing.assert_allclose(band.surrogate(pts), [_model({"a": 0.93, "b": 0.1}),
                                                     _model({"a": 1.05, "b": -0.17})],
                               rtol=1e-9)
    assert band.loo_error < 1e-12
    assert sum(band.sobol_first.values()) <= 1.0 + 1e-12


def test_band_covers_the_scatter_within_tolerance():
    """Data from parameters drawn inside their tolerance plus noise: against the noise alone
    the chi2 of (data - nominal) is far above its dof; with the band added it has the mean
    of a chi2 with n dof (the band's covariance is the scatter's second moment, exact
    here), over 400 draws."""
    tol = [Tolerance("a", 1.0, 0.05), Tolerance("b", 0.0, 0.1, kind="normal")]
    nom = _model({})
    band = tolerance_band(_evaluate, tol, nom)
    sigma = 0.01
    cov = sigma ** 2 * np.eye(X.size) + band.covariance
    rng = np.random.default_rng(3)
    with_band, noise_only = [], []
    for _ in range(400):
        t = {"a": rng.uniform(0.95, 1.05), "b": rng.normal(0.0, 0.1)}
        r = _model(t) + sigma * rng.standard_normal(X.size) - nom
        with_band.append(r @ np.linalg.solve(cov, r))
        noise_only.append(r @ r / sigma ** 2)
    n = X.size
    assert np.mean(with_band) == pytest.approx(n, abs=4 * math.sqrt(2 * n / 400) + 0.5)
    assert np.mean(noise_only) > 5 * n


def test_failed_runs_are_dropped_and_too_many_are_an_error():
    tol = [Tolerance("a", 1.0, 0.1)]
    calls = []

    def flaky(plist):
        calls.append(len(plist))
        return [None if p["a"] > 1.04 else _model(p) for p in plist]

    band = tolerance_band(flaky, tol, _model({}))
    assert 0 < band.n_failed < band.n_evaluations
    with pytest.raises(InvalidInputError, match="succeeded"):
        tolerance_band(lambda plist: [None] * len(plist), tol, _model({}))
    empty = tolerance_band(_evaluate, [], _model({}))
    assert empty.factor.shape == (X.size, 0) and np.all(empty.std == 0)


def test_tolerance_contains_and_table():
    u = Tolerance("viscosity_factor", 1.0, 0.1)
    assert u.contains(1.1) and not u.contains(1.11)
    assert u.std == pytest.approx(0.1 / math.sqrt(3))
    n = Tolerance("radial_clearance[b1]", 9e-5, 2e-6, kind="normal", units="m")
    assert n.contains(9e-5 + 3.9e-6) and not n.contains(9e-5 + 4.1e-6)
    back = tolerances_from_table({t.name: t.to_dict() for t in (u, n)})
    assert back == [u, n]
    with pytest.raises(InvalidInputError, match="half_width"):
        Tolerance("x", 1.0, 0.0)
    with pytest.raises(InvalidInputError, match="kind"):
        Tolerance("x", 1.0, 0.1, kind="triangular")
    with pytest.raises(InvalidInputError, match="'std'"):
        tolerances_from_table({"x": {"nominal": 1.0, "half_width": 0.1, "std": 1}})
    with pytest.raises(InvalidInputError, match="once"):
        tolerance_band(_evaluate, [u, u], _model({}))
