"""Parameter space: distributions, copula, germ maps and config errors."""

from __future__ import annotations

import chaospy
import numpy as np
import pytest

from uqrotor.errors import ConfigError
from uqrotor.uq.designs import create_design
from uqrotor.uq.parameters import parse_parameter_space


def test_marginals_match_their_closed_form_moments():
    sp = parse_parameter_space({
        "u": {"distribution": "uniform", "low": 1.0, "high": 3.0, "units": "m"},
        "n": {"distribution": "normal", "mean": 2.0, "sd": 0.5},
        "t": {"distribution": "truncnormal", "mean": 0.0, "sd": 1.0, "low": 0.0, "high": 9.0},
        "l": {"distribution": "lognormal", "mu_log": 0.1, "sigma_log": 0.2},
        "b": {"distribution": "beta", "alpha": 2.0, "beta": 3.0, "low": 0.0, "high": 10.0},
        "f": {"distribution": "fixed", "value": 4.0},
    })
    assert sp.uncertain == ("u", "n", "t", "l", "b")
    nominal = sp.nominal()
    # exact means: (1+3)/2; 2; half-normal sqrt(2/pi) (mass beyond 9 sd is < 1e-18);
    # exp(mu + s^2/2); 10 * alpha/(alpha+beta); the fixed value. 1e-9 covers round-off only.
    expected = [2.0, 2.0, np.sqrt(2 / np.pi), np.exp(0.1 + 0.02), 4.0, 4.0]
    assert np.allclose([nominal[k] for k in "untlbf"], expected, rtol=1e-9)
    assert sp["u"].units == "m"


def test_gaussian_copula_gives_the_normal_correlation_and_independent_germ():
    sp = parse_parameter_space(
        {"a": {"distribution": "normal", "mean": 1.0, "sd": 2.0},
         "b": {"distribution": "lognormal", "mu_log": 0.0, "sigma_log": 0.3},
         "c": {"distribution": "fixed", "value": 3.0}},
        correlation={"parameters": ["b", "a"], "matrix": [[1.0, 0.6], [0.6, 1.0]]})
    x = create_design(sp, "mc", 20000, seed=3).physical
    # a and log(b) are jointly normal with correlation 0.6; sampling sd of r at n=2e4 is
    # (1-r^2)/sqrt(n) = 0.0045, so 0.02 is > 4 sigma.
    assert abs(np.corrcoef(x[0], np.log(x[1]))[0, 1] - 0.6) < 0.02
    z = sp.to_germ(x)
    assert abs(np.corrcoef(z)[0, 1]) < 0.02
    assert np.allclose(z.std(axis=1), 1.0, atol=0.02)
    assert np.allclose(sp.from_germ(z), x, rtol=1e-10, atol=1e-12)
    assert isinstance(sp.germ(), chaospy.Distribution)
    table = sp.table(x[:, :4])
    assert np.all(table["c"] == 3.0) and np.all(table["a"] == x[0, :4])


@pytest.mark.parametrize("tables, match", [
    ({"k": {"distribution": "gamma", "low": 1}}, r"\[parameters.k.distribution\] distribution "
                                                 r"must be one of 'uniform'"),
    ({"k": {"distribution": "uniform", "low": 2, "high": 1}}, r"\[parameters.k\] low must be < "
                                                               r"high"),
    ({"k": {"distribution": "normal", "mean": 1, "sd": -1}}, r"\[parameters.k.sd\] sd must be "
                                                             r"> 0, got -1"),
    ({"k": {"distribution": "normal", "mean": 1}}, r"'sd' is missing"),
    ({"k": {"distribution": "beta", "alpha": 0, "beta": 1, "low": 0, "high": 1}},
     r"\[parameters.k.alpha\] alpha must be > 0"),
    ({"k": {"distribution": "uniform", "low": 0, "high": 1, "sigma": 1}},
     r"\[parameters.k.sigma\] unknown key 'sigma'"),
    ({"k": {"distribution": "uniform", "low": "x", "high": 1}},
     r"\[parameters.k.low\] low must be a finite number, got 'x'"),
    ({"k": {"distribution": "fixed", "value": 1}}, r"at least one parameter must have"),
    ({"k": {"distribution": "uniform", "low": 0, "high": 1, "path": "a.b"},
      "m": {"distribution": "uniform", "low": 0, "high": 1, "path": "a.b"}},
     r"\[parameters.m.path\] path 'a.b' is used by more than one"),
])
def test_bad_parameter_tables_name_the_key(tables, match):
    with pytest.raises(ConfigError, match=match):
        parse_parameter_space(tables)


def test_bad_correlation_is_rejected():
    tables = {"a": {"distribution": "normal", "mean": 0, "sd": 1},
              "b": {"distribution": "normal", "mean": 0, "sd": 1}}
    with pytest.raises(ConfigError, match=r"\[correlation.matrix\] matrix must be positive"):
        parse_parameter_space(tables, {"parameters": ["a", "b"], "matrix": [[1, 1], [1, 1]]})
    with pytest.raises(ConfigError, match=r"\[correlation.parameters\]"):
        parse_parameter_space(tables, {"parameters": ["a"], "matrix": [[1]]})
