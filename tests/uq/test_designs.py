"""Experimental designs: sizes, determinism, stratification, quadrature exactness."""

from __future__ import annotations

import numpy as np
import pytest

from uqrotor.errors import InvalidInputError
from uqrotor.uq.designs import create_design
from uqrotor.uq.parameters import parse_parameter_space

SPACE = parse_parameter_space({
    "a": {"distribution": "uniform", "low": 0.0, "high": 2.0},
    "b": {"distribution": "normal", "mean": 1.0, "sd": 0.1},
})


@pytest.mark.parametrize("method, n, size", [("mc", 16, 16), ("lhs", 16, 16),
                                             ("sobol", 16, 16), ("halton", 10, 10),
                                             ("saltelli", 8, 8 * 4), ("morris", 5, 5 * 3)])
def test_sizes_and_determinism(method, n, size):
    d1 = create_design(SPACE, method, n, seed=7)
    d2 = create_design(SPACE, method, n, seed=7)
    d3 = create_design(SPACE, method, n, seed=8)
    assert d1.size == size and d1.physical.shape == (2, size)
    assert np.array_equal(d1.physical, d2.physical)
    assert not np.array_equal(d1.physical, d3.physical)
    assert np.all((d1.physical[0] > 0) & (d1.physical[0] < 2))


def test_lhs_is_stratified_in_every_dimension():
    u = create_design(SPACE, "lhs", 20, seed=1).unit
    for row in u:  # exactly one point in each of the 20 strata
        assert np.array_equal(np.sort(np.floor(row * 20)), np.arange(20))


def test_quadrature_integrates_polynomials_exactly():
    d = create_design(SPACE, "quadrature", order=2, seed=0)
    a, b = d.physical
    # Gauss rules of order 2 (3 points) are exact to degree 5: E[a^2 b^2] =
    # E[a^2] E[b^2] = (4/3) (1 + 0.01); tolerance is round-off.
    assert d.size == 9
    assert np.isclose(np.sum(d.weights * a**2 * b**2), 4 / 3 * 1.01, rtol=1e-12)
    s = create_design(SPACE, "sparse_grid", order=2, seed=0)
    assert np.isclose(np.sum(s.weights * a.mean() ** 0 * s.physical[0]), 1.0, rtol=1e-12)


def test_bad_arguments():
    with pytest.raises(InvalidInputError, match="design.method must be one of 'mc'"):
        create_design(SPACE, "grid", 4, seed=0)
    with pytest.raises(InvalidInputError, match="design.samples must be an integer >= 2"):
        create_design(SPACE, "mc", 1, seed=0)
    with pytest.raises(InvalidInputError, match="design.order must be an integer"):
        create_design(SPACE, "quadrature", seed=0)
