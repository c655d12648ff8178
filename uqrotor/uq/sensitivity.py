"""Sampling-based global sensitivity: Sobol' indices (SALib) and Morris screening.

==========================  ==================================================================
function                    what
==========================  ==================================================================
:func:`sobol_indices`       first (Saltelli 2010) and total (Jansen 1999) indices from a
                            ``saltelli`` design, with bootstrap confidence intervals
:func:`morris_screening`    elementary effects ``mu*``, ``sigma`` from a ``morris`` design
:func:`pce_sobol_indices`   the same table from a fitted PCE (coefficients, no sampling)
==========================  ==================================================================

These estimators are the independent check of the PCE indices near non-smooth responses: they
need ``N (d + 2)`` runs (thousands for 1 % accuracy on Ishigami) but assume no smoothness.
Designs come from :func:`uqrotor.uq.designs.create_design` (``"saltelli"``, ``"morris"``); the
QoI values must be in design order and finite.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.uq.designs import Design, salib_problem
from uqrotor.uq.parameters import ParameterSpace
from uqrotor.uq.polynomial_chaos import PolynomialChaosExpansion
from uqrotor.validation import check_int, check_range

__all__ = ["SobolIndices", "MorrisResult", "sobol_indices", "morris_screening",
           "pce_sobol_indices"]


@dataclass(frozen=True)
class SobolIndices:
    """First and total Sobol' indices of one QoI, per uncertain parameter.

    Attributes
    ----------
    names : tuple of str
        Parameter names (declaration order).
    first, total : numpy.ndarray
        ``(d,)`` indices (dimensionless).
    first_ci, total_ci : numpy.ndarray
        ``(d, 2)`` lower/upper bounds of the confidence interval (NaN where unavailable).
    method : str
        ``"saltelli-jansen"`` or ``"pce"``.
    n_runs : int
        Model runs used.
    confidence : float
        Confidence level of the intervals.
    interval : str
        How the intervals were made: ``"bootstrap"`` (SALib's normal bootstrap interval, iid
        resampling of the points: conservative on scrambled Sobol' designs),
        ``"replicates"`` (Student-t interval over independent scramblings) or ``"none"``.
    """

    names: tuple[str, ...]
    first: np.ndarray
    total: np.ndarray
    first_ci: np.ndarray
    total_ci: np.ndarray
    method: str
    n_runs: int
    confidence: float
    interval: str = "bootstrap"


@dataclass(frozen=True)
class MorrisResult:
    """Morris elementary-effect statistics (in QoI units per unit of the *unit-space* input).

    Attributes
    ----------
    names : tuple of str
    mu_star, sigma, mu_star_ci : numpy.ndarray
        ``(d,)`` mean absolute effect, effect standard deviation, half width of the
        bootstrap interval of ``mu_star``.
    n_runs : int
    """

    names: tuple[str, ...]
    mu_star: np.ndarray
    sigma: np.ndarray
    mu_star_ci: np.ndarray
    n_runs: int


def _values(design: Design, values, method: str) -> np.ndarray:
    if design.method != method:
        raise InvalidInputError(f"design.method must be {method!r} for this estimator, got "
                                f"{design.method!r}")
    y = np.asarray(values, dtype=float).reshape(-1)
    if y.shape[0] != design.size:
        raise InvalidInputError(f"values must have one entry per design point ({design.size}), "
                                f"got {y.shape[0]}")
    if not np.all(np.isfinite(y)):
        raise InvalidInputError(f"values must be finite, got {int(np.sum(~np.isfinite(y)))} "
                                "NaN/inf (Saltelli/Morris estimators need every run)")
    return y


def sobol_indices(space: ParameterSpace, design: Design, values, *, confidence: float = 0.95,
                  n_bootstrap: int = 200, seed: int = 0) -> SobolIndices:
    """Sobol' first (Saltelli 2010) and total (Jansen) indices with bootstrap intervals.

    Parameters
    ----------
    space : ParameterSpace
    design : Design
        A ``"saltelli"`` design of ``space`` (``N (d + 2)`` points).
    values : array_like
        ``(N (d + 2),)`` QoI values in design order.
    confidence : float
        Level of the bootstrap intervals, in (0, 1).
    n_bootstrap : int
        Bootstrap resamples.
    seed : int
        Seed of the bootstrap resampling.

    Returns
    -------
    SobolIndices
        With one scrambling (``design.replicates == 1``) the intervals are ``index -+ z *
        bootstrap standard error`` (SALib's normal interval). The bootstrap resamples the
        points as if they were iid, which a scrambled Sobol' sequence is not: its error is far
        smaller, and these intervals are 10-100x wider than the actual error (read them as
        conservative bounds). With ``R = design.replicates >= 2`` independent scramblings the
        index is the mean of the R estimates and the interval ``mean -+ t_{R-1} s / sqrt(R)``
        (Student-t over the R independent, unbiased replicate estimates: randomised QMC), which
        covers the actual error at about its nominal level (measured 95 % at 95 % on
        Ishigami, ``tests/uq/test_qmc_intervals.py``).
    """
    y = _values(design, values, "saltelli")
    check_range("confidence", confidence, 0.0, 1.0, low_inclusive=False, high_inclusive=False)
    if design.replicates > 1:
        return _replicate_indices(space, design, y, confidence)
    check_int("n_bootstrap", n_bootstrap, minimum=2)
    from SALib.analyze import sobol as salib_sobol

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        res = salib_sobol.analyze(salib_problem(space), y, calc_second_order=False,
                                  num_resamples=n_bootstrap, conf_level=confidence,
                                  seed=seed, print_to_console=False)
    s1, st = np.asarray(res["S1"]), np.asarray(res["ST"])
    h1, ht = np.asarray(res["S1_conf"]), np.asarray(res["ST_conf"])
    return SobolIndices(tuple(space.uncertain), s1, st, np.stack([s1 - h1, s1 + h1], axis=1),
                        np.stack([st - ht, st + ht], axis=1), "saltelli-jansen", design.size,
                        confidence)


def _replicate_indices(space: ParameterSpace, design: Design, y: np.ndarray,
                       confidence: float) -> SobolIndices:
    """Saltelli/Jansen estimates per scrambling, their mean and Student-t interval."""
    from SALib.analyze.sobol import first_order, separate_output_values, total_order
    from scipy.stats import t as student_t

    d, n, r = space.dimension, design.base_samples, design.replicates
    est = np.empty((r, 2, d))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for k, block in enumerate(np.split(y, r)):
            a, b, ab, _ = separate_output_values(block, d, n, False)
            est[k, 0] = [first_order(a, ab[:, j], b) for j in range(d)]
            est[k, 1] = [total_order(a, ab[:, j], b) for j in range(d)]
    mean = est.mean(axis=0)
    half = student_t.ppf(0.5 + confidence / 2, r - 1) * est.std(axis=0, ddof=1) / np.sqrt(r)
    ci = np.stack([mean - half, mean + half], axis=-1)  # (2, d, 2)
    return SobolIndices(tuple(space.uncertain), mean[0], mean[1], ci[0], ci[1],
                        "saltelli-jansen", design.size, confidence, "replicates")


def morris_screening(space: ParameterSpace, design: Design, values, *, confidence: float = 0.95,
                     n_bootstrap: int = 200, seed: int = 0) -> MorrisResult:
    """Morris elementary effects from a ``"morris"`` design (SALib).

    Parameters
    ----------
    space : ParameterSpace
    design : Design
        A ``"morris"`` design of ``space``.
    values : array_like
        QoI values in design order.
    confidence, n_bootstrap, seed
        As :func:`sobol_indices`.

    Returns
    -------
    MorrisResult
    """
    y = _values(design, values, "morris")
    from SALib.analyze import morris as salib_morris

    x = design.unit.T
    res = salib_morris.analyze(salib_problem(space), x, y, num_resamples=n_bootstrap,
                               conf_level=confidence, seed=seed, print_to_console=False)
    # the design is shrunk to [1e-3, 1 - 1e-3] (designs.py) while SALib divides by the
    # nominal step: undo the shrink so effects are per unit step of the unit-space input
    scale = 1.0 - 2e-3
    return MorrisResult(tuple(space.uncertain), np.asarray(res["mu_star"]) / scale,
                        np.asarray(res["sigma"]) / scale,
                        np.asarray(res["mu_star_conf"]) / scale, design.size)


def pce_sobol_indices(pce: PolynomialChaosExpansion, names: tuple[str, ...] | None = None,
                      ) -> SobolIndices:
    """First and total indices of a fitted PCE as a :class:`SobolIndices` (no intervals)."""
    d = pce.multi_indices.shape[1]
    nan = np.full((d, 2), np.nan)
    return SobolIndices(tuple(names) if names else pce.parameter_names, pce.sobol_first(),
                        pce.sobol_total(), nan, nan.copy(), "pce", pce.n_samples, float("nan"),
                        "none")
