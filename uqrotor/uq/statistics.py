"""Comparing two ensembles: effect sizes with confidence intervals, rank tests.

The question this answers (issue 5, sec. 4): does randomising the load (k-1 random loads,
paper 004) change the instability onset? Compare the *distributions* of a quantity from two
ensembles (e.g. onset speed over random-load seeds against a deterministic-load ensemble over
the same uncertain inputs), not one run against one run.

:func:`compare_ensembles` returns, for samples ``a`` (reference) and ``b``:

* ``mean_difference`` ``mean(b) - mean(a)`` with a percentile-bootstrap interval;
* ``median_difference`` ``median(b) - median(a)`` with a bootstrap interval;
* ``hodges_lehmann`` shift: median of all differences ``b_j - a_i`` (robust, in QoI units);
* ``cliffs_delta`` ``P(b > a) - P(b < a)`` in [-1, 1] (0: no effect; |d| < 0.147 negligible,
  < 0.33 small, < 0.474 medium, else large; Romano et al. 2006) with a bootstrap interval;
* Mann-Whitney U (two-sided) and Kolmogorov-Smirnov p-values (scipy.stats).

Non-finite values (failed samples) are dropped and counted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_int, check_range

__all__ = ["EnsembleComparison", "compare_ensembles", "cliffs_delta", "hodges_lehmann"]


def cliffs_delta(a, b) -> float:
    """Cliff's delta ``P(b > a) - P(b < a)`` of two samples (exact, O(n log n))."""
    a = np.sort(np.asarray(a, dtype=float))
    b = np.asarray(b, dtype=float)
    below = np.searchsorted(a, b, side="left")          # a_i < b_j
    above = a.size - np.searchsorted(a, b, side="right")  # a_i > b_j
    return float((below.sum() - above.sum()) / (a.size * b.size))


def hodges_lehmann(a, b) -> float:
    """Hodges-Lehmann shift estimate: the median of all pairwise differences ``b_j - a_i``."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return float(np.median(b[None, :] - a[:, None]))


def _magnitude(d: float) -> str:
    d = abs(d)
    if d < 0.147:
        return "negligible"
    if d < 0.33:
        return "small"
    if d < 0.474:
        return "medium"
    return "large"


@dataclass(frozen=True)
class EnsembleComparison:
    """Effect of going from ensemble ``a`` (reference) to ``b``; see the module docstring.

    Intervals are ``(low, high)`` tuples at ``confidence``.
    """

    n_a: int
    n_b: int
    dropped_a: int
    dropped_b: int
    mean_a: float
    mean_b: float
    mean_difference: float
    mean_difference_ci: tuple[float, float]
    median_difference: float
    median_difference_ci: tuple[float, float]
    hodges_lehmann: float
    cliffs_delta: float
    cliffs_delta_ci: tuple[float, float]
    magnitude: str
    mann_whitney_p: float
    ks_p: float
    confidence: float

    def summary(self, name: str = "quantity", units: str = "") -> str:
        """One paragraph for a report."""
        u = f" {units}" if units and units != "1" else ""
        lo, hi = self.mean_difference_ci
        dlo, dhi = self.cliffs_delta_ci
        return (f"{name}: mean {self.mean_a:.4g}{u} (n={self.n_a}) -> {self.mean_b:.4g}{u} "
                f"(n={self.n_b}); difference {self.mean_difference:+.4g}{u} "
                f"[{lo:+.4g}, {hi:+.4g}] at {100 * self.confidence:g} %; Hodges-Lehmann "
                f"shift {self.hodges_lehmann:+.4g}{u}; Cliff's delta {self.cliffs_delta:+.3f} "
                f"[{dlo:+.3f}, {dhi:+.3f}] ({self.magnitude}); Mann-Whitney p = "
                f"{self.mann_whitney_p:.3g}, KS p = {self.ks_p:.3g}.")


def compare_ensembles(a, b, *, confidence: float = 0.95, n_bootstrap: int = 2000,
                      seed: int = 0) -> EnsembleComparison:
    """Compare two ensembles of one scalar QoI (``b`` against the reference ``a``).

    Parameters
    ----------
    a, b : array_like
        Samples of the QoI (non-finite values are dropped).
    confidence : float
        Level of the bootstrap intervals, in (0, 1).
    n_bootstrap : int
        Bootstrap resamples (each ensemble resampled independently).
    seed : int
        Seed of the bootstrap stream.

    Returns
    -------
    EnsembleComparison

    Examples
    --------
    >>> r = compare_ensembles([1.0, 2.0, 3.0], [11.0, 12.0, 13.0], n_bootstrap=50)
    >>> r.cliffs_delta, r.hodges_lehmann
    (1.0, 10.0)
    """
    from scipy import stats

    check_range("confidence", confidence, 0.0, 1.0, low_inclusive=False, high_inclusive=False)
    check_int("n_bootstrap", n_bootstrap, minimum=10)
    a0, b0 = np.asarray(a, dtype=float).ravel(), np.asarray(b, dtype=float).ravel()
    a1, b1 = a0[np.isfinite(a0)], b0[np.isfinite(b0)]
    if a1.size < 2 or b1.size < 2:
        raise InvalidInputError(f"each ensemble must have >= 2 finite values, got {a1.size} "
                                f"and {b1.size}")
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    ia = rng.integers(0, a1.size, (n_bootstrap, a1.size))
    ib = rng.integers(0, b1.size, (n_bootstrap, b1.size))
    ra, rb = a1[ia], b1[ib]
    alpha = (1 - confidence) / 2
    q = [100 * alpha, 100 * (1 - alpha)]

    def ci(values) -> tuple[float, float]:
        lo, hi = np.percentile(values, q)
        return float(lo), float(hi)

    md = rb.mean(axis=1) - ra.mean(axis=1)
    medd = np.median(rb, axis=1) - np.median(ra, axis=1)
    n_delta = min(n_bootstrap, 500)  # O(n log n) each; 500 resamples give 2-digit bounds
    deltas = [cliffs_delta(ra[k], rb[k]) for k in range(n_delta)]
    delta = cliffs_delta(a1, b1)
    mw = stats.mannwhitneyu(b1, a1, alternative="two-sided")
    ks = stats.ks_2samp(a1, b1)
    return EnsembleComparison(
        n_a=int(a1.size), n_b=int(b1.size), dropped_a=int(a0.size - a1.size),
        dropped_b=int(b0.size - b1.size), mean_a=float(a1.mean()), mean_b=float(b1.mean()),
        mean_difference=float(b1.mean() - a1.mean()), mean_difference_ci=ci(md),
        median_difference=float(np.median(b1) - np.median(a1)), median_difference_ci=ci(medd),
        hodges_lehmann=hodges_lehmann(a1, b1), cliffs_delta=delta, cliffs_delta_ci=ci(deltas),
        magnitude=_magnitude(delta), mann_whitney_p=float(mw.pvalue), ks_p=float(ks.pvalue),
        confidence=float(confidence))
