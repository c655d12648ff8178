"""Ensemble comparison: effect sizes and intervals against exact or known values."""

from __future__ import annotations

import numpy as np
import pytest

from uqrotor.errors import InvalidInputError
from uqrotor.uq.statistics import cliffs_delta, compare_ensembles, hodges_lehmann


def test_exact_effect_sizes():
    a = np.array([1.0, 2.0, 3.0, 4.0])
    assert cliffs_delta(a, a + 10) == 1.0 and cliffs_delta(a + 10, a) == -1.0
    assert cliffs_delta(a, a) == 0.0  # ties count neither way
    # brute force P(b > a) - P(b < a) on a small case with ties
    b = np.array([2.0, 2.0, 5.0])
    brute = np.mean(np.sign(b[None, :] - a[:, None]))
    assert cliffs_delta(a, b) == pytest.approx(brute, abs=1e-15)
    assert hodges_lehmann(a, a + 2.5) == 2.5


def test_shift_of_normal_ensembles_is_bracketed():
    rng = np.random.default_rng(1)
    a, b = rng.normal(0.0, 1.0, 200), rng.normal(1.0, 1.0, 200)
    r = compare_ensembles(a, np.append(b, np.nan), seed=2)
    assert r.dropped_b == 1 and r.n_b == 200
    # the 95 % bootstrap interval of the mean difference has half-width ~1.96 sqrt(2/200) =
    # 0.196 and must contain the true shift 1; Cliff's delta of a 1-sd shift of normals is
    # 2 Phi(1/sqrt 2) - 1 = 0.52 ("large")
    lo, hi = r.mean_difference_ci
    assert lo < 1.0 < hi and 0.3 < hi - lo < 0.5
    assert abs(r.cliffs_delta - 0.52) < 0.1 and r.magnitude == "large"
    assert r.mann_whitney_p < 1e-10 and r.ks_p < 1e-6
    assert "Cliff's delta" in r.summary("onset speed", "rad/s")


def test_same_distribution_gives_no_effect():
    rng = np.random.default_rng(5)
    r = compare_ensembles(rng.normal(size=300), rng.normal(size=300), seed=0)
    lo, hi = r.cliffs_delta_ci
    assert lo < 0.0 < hi and r.magnitude == "negligible" and r.mann_whitney_p > 0.01
    with pytest.raises(InvalidInputError, match="each ensemble must have >= 2 finite"):
        compare_ensembles([1.0], [1.0, 2.0])
