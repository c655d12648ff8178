"""Sampling-based Sobol' indices and Morris screening against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from tests.uq.ishigami import FIRST, TABLES, TOTAL, ishigami
from uqrotor.errors import InvalidInputError
from uqrotor.uq.designs import create_design
from uqrotor.uq.parameters import parse_parameter_space
from uqrotor.uq.sensitivity import morris_screening, sobol_indices

ISHIGAMI = parse_parameter_space(TABLES)


def test_saltelli_jansen_on_ishigami_within_bootstrap_intervals():
    d = create_design(ISHIGAMI, "saltelli", 4096, seed=0)
    res = sobol_indices(ISHIGAMI, d, ishigami(d.physical), seed=1)
    assert res.n_runs == 4096 * 5
    # with N = 4096 the estimators' standard errors are ~0.01-0.02 (bootstrap); 0.05 is
    # > 2.5 sigma, and the 95 % intervals must be narrow (< 0.1 wide) yet contain the truth
    # for most indices (we allow one miss of six at 95 %).
    assert np.abs(res.first - FIRST).max() < 0.05
    assert np.abs(res.total - TOTAL).max() < 0.05
    inside = [(lo <= t <= hi) for (lo, hi), t in zip(res.first_ci, FIRST)]
    inside += [(lo <= t <= hi) for (lo, hi), t in zip(res.total_ci, TOTAL)]
    assert sum(inside) >= 5
    assert np.all(np.diff(res.total_ci, axis=1) < 0.1)


def test_morris_ranks_a_linear_model_exactly():
    sp = parse_parameter_space({f"x{i}": {"distribution": "uniform", "low": 0.0, "high": 1.0}
                                for i in range(3)})
    d = create_design(sp, "morris", 20, seed=0)
    x = d.physical
    y = 5.0 * x[0] + 1.0 * x[1] + 0.0 * x[2]
    res = morris_screening(sp, d, y)
    # linear model: every elementary effect equals the slope; sigma = 0 (round-off only)
    assert np.allclose(res.mu_star, [5.0, 1.0, 0.0], atol=1e-9)
    assert np.allclose(res.sigma, 0.0, atol=1e-9)


def test_wrong_design_or_values():
    d = create_design(ISHIGAMI, "lhs", 10, seed=0)
    with pytest.raises(InvalidInputError, match="design.method must be 'saltelli'"):
        sobol_indices(ISHIGAMI, d, np.zeros(10))
    d = create_design(ISHIGAMI, "saltelli", 8, seed=0)
    with pytest.raises(InvalidInputError, match="values must have one entry per design point"):
        sobol_indices(ISHIGAMI, d, np.zeros(3))
