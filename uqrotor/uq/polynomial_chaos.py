"""Polynomial chaos expansions (PCE) on an orthonormal basis of the germ distribution.

A PCE writes a scalar quantity of interest as ``y(z) = sum_a c_a Psi_a(z)`` where
``Psi_a(z) = prod_i psi_{a_i}^{(i)}(z_i)`` are products of univariate polynomials orthonormal
with respect to the (independent) marginals of the germ (chaospy, three-term recurrence).
Because the basis is orthonormal, the statistics follow from the coefficients:

* mean ``c_0``; variance ``D = sum_{a != 0} c_a^2``;
* first-order Sobol index ``S_i = sum_{a in A_i} c_a^2 / D`` with ``A_i`` the multi-indices
  whose only non-zero entry is ``a_i``; total index ``ST_i = sum_{a_i > 0} c_a^2 / D``
  (Sudret 2008). These take microseconds, unlike ``chaospy.Sens_m``.

Fitting methods (:func:`fit_pce`):

=================  ===========================================================================
``least_squares``  ordinary least squares on a total-degree (or hyperbolic) basis of ``order``
``lars``           least-angle regression path (scikit-learn ``lars_path``), each active set
                   refitted by OLS (hybrid LAR, Blatman & Sudret 2011); the active set and the
                   degree (1..``max_order``) with the smallest corrected leave-one-out error win
``omp``            orthogonal matching pursuit path (scikit-learn), same selection
                   (both fit the standardised QoI ``(y - mean) / std`` and scale back: the
                   expansion does not depend on the QoI's units)
``quadrature``     spectral projection ``c_a = sum_k w_k y_k Psi_a(z_k)`` on quadrature nodes
=================  ===========================================================================

The leave-one-out (LOO) error is the PRESS statistic of the final OLS fit divided by the sample
variance, computed exactly from the hat matrix; the corrected LOO multiplies it by
``N/(N-P) (1 + tr(C^-1)/N)``, ``C = A^T A / N`` (Chapelle et al. 2002). Projection has no LOO
error (reported as NaN).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import chaospy
import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_choice, check_int, check_range

__all__ = ["PCE_METHODS", "PolynomialChaosExpansion", "create_multi_indices", "evaluate_basis",
           "fit_pce", "basis_size"]

PCE_METHODS = ("least_squares", "lars", "omp", "quadrature")
#: default model selection of the sparse methods (chosen on Ishigami, 100 runs, 12 designs:
#: LARS+LOO max Sobol error 0.003, OMP+CV 0.006; OMP+LOO 0.02, LARS+CV 0.02).
SELECTION_DEFAULT = {"lars": "loo", "omp": "cv"}


def create_multi_indices(dimension: int, order: int, q_norm: float = 1.0) -> np.ndarray:
    """Multi-indices ``(P, d)`` of the total-degree (``q_norm=1``) or hyperbolic basis.

    The hyperbolic set keeps ``a`` with ``(sum a_i^q)^(1/q) <= order``; the first row is the
    constant term.
    """
    check_int("dimension", dimension, minimum=1)
    check_int("order", order, minimum=0)
    check_range("q_norm", q_norm, 0.0, 1.0, low_inclusive=False)
    idx = np.asarray(chaospy.glexindex(0, order + 1, dimension, cross_truncation=q_norm),
                     dtype=np.int64).reshape(-1, dimension)
    key = np.lexsort(tuple(idx[:, ::-1].T) + (idx.sum(axis=1),))
    return idx[key]


def basis_size(dimension: int, order: int, q_norm: float = 1.0) -> int:
    """Number of basis polynomials of :func:`create_multi_indices`."""
    return int(create_multi_indices(dimension, order, q_norm).shape[0])


def _marginals(germ: chaospy.Distribution) -> list[chaospy.Distribution]:
    return [germ[i] for i in range(len(germ))]


def _univariate_values(germ: chaospy.Distribution, z: np.ndarray, max_degree: int,
                       cache: dict | None = None) -> list[np.ndarray]:
    """Values ``(max_degree + 1, n)`` of each marginal's orthonormal polynomials at ``z[i]``.

    The expansions are cached per marginal at the highest degree asked so far (chaospy's
    discretised Stieltjes procedure costs ~0.1 s per non-classical marginal).
    """
    vals = []
    for i, marginal in enumerate(_marginals(germ)):
        entry = cache.get(("poly", i)) if cache is not None else None
        if entry is None or entry[0] < max_degree:
            entry = (max_degree, chaospy.generate_expansion(max_degree, marginal, normed=True))
            if cache is not None:
                cache[("poly", i)] = entry
        poly = entry[1][:max_degree + 1]
        vals.append(np.asarray(poly(z[i]), dtype=float).reshape(max_degree + 1, -1))
    return vals


def _basis_from_values(vals: list[np.ndarray], multi_indices: np.ndarray) -> np.ndarray:
    mi = np.asarray(multi_indices, dtype=np.int64)
    out = np.ones((vals[0].shape[1], mi.shape[0]))
    for i in range(mi.shape[1]):
        out *= vals[i][mi[:, i]].T
    return out


def evaluate_basis(germ: chaospy.Distribution, multi_indices: np.ndarray, germ_samples: np.ndarray,
                   cache: dict | None = None) -> np.ndarray:
    """Basis matrix ``A[k, a] = Psi_a(z_k)``, shape ``(n, P)``.

    Parameters
    ----------
    germ : chaospy.Distribution
        Independent joint distribution of dimension d.
    multi_indices : numpy.ndarray
        ``(P, d)`` integer multi-indices.
    germ_samples : numpy.ndarray
        ``(d, n)`` points in germ space.
    cache : dict, optional
        Reused between calls to keep chaospy's univariate expansions (see
        ``_univariate_values``).
    """
    d = len(germ)
    z = np.asarray(germ_samples, dtype=float).reshape(d, -1)
    mi = np.asarray(multi_indices, dtype=np.int64)
    return _basis_from_values(_univariate_values(germ, z, int(mi.max(initial=0)), cache), mi)


def _ols(a: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, float, float]:
    """OLS coefficients, relative LOO error and corrected LOO error."""
    n, p = a.shape
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    var = float(np.var(y))
    if n <= p or var == 0.0:
        return coef, float("inf") if var > 0 else 0.0, float("inf") if var > 0 else 0.0
    q, r = np.linalg.qr(a)
    h = np.sum(q * q, axis=1)
    resid = y - a @ coef
    with np.errstate(divide="ignore", invalid="ignore"):
        loo = float(np.mean((resid / (1.0 - h)) ** 2) / var)
    if not np.isfinite(loo):
        return coef, float("inf"), float("inf")
    try:
        rinv = np.linalg.inv(r)
        trace = float(n * np.sum(rinv * rinv))  # tr((A^T A / n)^-1)
    except np.linalg.LinAlgError:
        return coef, loo, float("inf")
    corrected = loo * n / (n - p) * (1.0 + trace / n)
    return coef, loo, corrected


@dataclass(frozen=True, eq=False)
class PolynomialChaosExpansion:
    """A fitted PCE of one scalar quantity of interest.

    Attributes
    ----------
    germ : chaospy.Distribution
        Independent distribution of the germ variables.
    multi_indices : numpy.ndarray
        ``(P, d)`` multi-indices of the retained terms (row 0 the constant).
    coefficients : numpy.ndarray
        ``(P,)`` coefficients in the orthonormal basis (units of the QoI).
    method : str
        Fitting method.
    order : int
        Maximum total degree of the candidate basis finally chosen.
    n_samples : int
        Model runs used.
    loo_error : float
        Relative leave-one-out error (NaN for projection).
    corrected_loo_error : float
        Corrected relative LOO error (NaN for projection); for sparse fits with
        ``selection="cv"`` the 5-fold cross-validation error that selected the model.
    parameter_names : tuple of str
        Names of the germ dimensions.
    """

    germ: chaospy.Distribution
    multi_indices: np.ndarray
    coefficients: np.ndarray
    method: str
    order: int
    n_samples: int
    loo_error: float
    corrected_loo_error: float
    parameter_names: tuple[str, ...]
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def mean(self) -> float:
        """Mean of the QoI (the constant coefficient)."""
        const = np.all(self.multi_indices == 0, axis=1)
        return float(self.coefficients[const].sum())

    @property
    def variance(self) -> float:
        """Variance of the QoI (sum of squared non-constant coefficients)."""
        const = np.all(self.multi_indices == 0, axis=1)
        return float(np.sum(self.coefficients[~const] ** 2))

    @property
    def std(self) -> float:
        """Standard deviation of the QoI."""
        return float(np.sqrt(self.variance))

    def sobol_first(self) -> np.ndarray:
        """First-order Sobol indices ``(d,)`` from the coefficients."""
        var = self.variance
        nz = self.multi_indices > 0
        only = nz & (nz.sum(axis=1) == 1)[:, None]
        c2 = self.coefficients[:, None] ** 2
        return np.sum(c2 * only, axis=0) / var if var > 0 else np.zeros(nz.shape[1])

    def sobol_total(self) -> np.ndarray:
        """Total Sobol indices ``(d,)`` from the coefficients."""
        var = self.variance
        nz = self.multi_indices > 0
        c2 = self.coefficients[:, None] ** 2
        return np.sum(c2 * nz, axis=0) / var if var > 0 else np.zeros(nz.shape[1])

    def evaluate(self, germ_samples: np.ndarray) -> np.ndarray:
        """Surrogate values ``(n,)`` at germ points ``(d, n)``."""
        return evaluate_basis(self.germ, self.multi_indices, germ_samples,
                              self._cache) @ self.coefficients

    def sample(self, n_samples: int, rng: np.random.Generator) -> np.ndarray:
        """``n_samples`` surrogate values at random germ points drawn with ``rng``."""
        check_int("n_samples", n_samples, minimum=1)
        u = rng.random((len(self.germ), n_samples))
        z = np.asarray(self.germ.inv(np.clip(u, 1e-12, 1 - 1e-12)), dtype=float)
        return self.evaluate(z)

    def quantiles(self, probabilities, rng: np.random.Generator,
                  n_samples: int = 100_000) -> np.ndarray:
        """Quantiles of the QoI estimated on ``n_samples`` surrogate samples."""
        p = np.asarray(probabilities, dtype=float)
        if np.any((p < 0) | (p > 1)):
            raise InvalidInputError(f"probabilities must lie in [0, 1], got {p}")
        return np.quantile(self.sample(n_samples, rng), p)

    def pdf(self, grid, rng: np.random.Generator, n_samples: int = 20_000) -> np.ndarray:
        """Probability density (Gaussian KDE of surrogate samples) at the points ``grid``."""
        from scipy.stats import gaussian_kde

        values = self.sample(n_samples, rng)
        if np.ptp(values) == 0:
            raise InvalidInputError("the surrogate is constant: its PDF is a Dirac delta")
        return gaussian_kde(values)(np.asarray(grid, dtype=float))


def _path_supports(cand: np.ndarray, yc: np.ndarray, method: str,
                   max_terms: int) -> list[list[int]]:
    """Nested active sets (indices into ``cand``) along a LARS or OMP path, empty set first."""
    if max_terms < 1:
        return [[]]
    if method == "lars":
        from sklearn.linear_model import lars_path

        _, active, _ = lars_path(cand, yc, method="lar", max_iter=max_terms)
        active = [int(i) for i in active]
        return [active[:k] for k in range(0, len(active) + 1)]
    from sklearn.linear_model import orthogonal_mp

    norms = np.linalg.norm(cand, axis=0)
    norms[norms == 0] = 1.0
    path = orthogonal_mp(cand / norms, yc, n_nonzero_coefs=max_terms, return_path=True)
    path = np.asarray(path).reshape(cand.shape[1], -1)
    return [[]] + [[int(i) for i in np.flatnonzero(path[:, k])] for k in range(path.shape[1])]


def _thinned(length: int, dense: int = 30, growth: float = 1.1) -> list[int]:
    """Path positions where the LOO error is evaluated: every one up to ``dense`` terms, then
    sizes growing by ``growth`` (an OLS refit per step costs O(n P^2); a full path of 800
    steps would take minutes).
    """
    idx = list(range(min(length, dense + 1)))
    k = float(dense)
    while True:
        k = max(k * growth, k + 1)
        if int(k) >= length:
            break
        idx.append(int(k))
    if length - 1 not in idx:
        idx.append(length - 1)
    return idx


def _select_path(a: np.ndarray, y: np.ndarray, method: str, selection: str = "loo",
                 folds: int = 5) -> tuple[list[int], float, float, np.ndarray]:
    """Best active set along a LARS/OMP path; columns 1.. are candidates, 0 the constant.

    ``selection="loo"``: the set with the smallest corrected LOO error of its OLS refit
    (Blatman & Sudret 2011). ``selection="cv"``: the path is recomputed on each of ``folds``
    training folds and the *size* with the smallest pooled validation error wins; this
    avoids the optimism of an error measured on the data that chose the set. Returns
    ``(columns, loo, score, coefficients)`` with ``score`` the selection criterion.
    """
    n = a.shape[0]
    cand = a[:, 1:]
    # An active set chosen on the same data has an optimistic LOO error, badly so for OMP
    # when it nearly interpolates (57 terms on 60 Ishigami runs, LOO 3e-8, Sobol errors of
    # 0.25): with ``cv`` the set is capped at n/2 terms; hybrid LAR with the corrected LOO
    # (Blatman & Sudret 2011) runs the path up to n - 2 terms.
    max_terms = min(cand.shape[1], n // 2 - 1 if selection == "cv" else n - 2)
    supports = _path_supports(cand, y - y.mean(), method, max_terms)
    if selection == "cv" and n >= 2 * folds:
        order = np.random.default_rng(0).permutation(n)  # fixed split: a deterministic fit
        sse = np.zeros(len(supports))
        for k in range(folds):
            test = order[k::folds]
            train = np.setdiff1d(order, test)
            sub = _path_supports(cand[train], y[train] - y[train].mean(), method,
                                 min(max_terms, len(train) // 2 - 1))
            for j in range(len(supports)):
                cols = [0] + [s + 1 for s in sub[min(j, len(sub) - 1)]]
                coef, *_ = np.linalg.lstsq(a[np.ix_(train, cols)], y[train], rcond=None)
                sse[j] += float(np.sum((y[test] - a[np.ix_(test, cols)] @ coef) ** 2))
        var = float(np.var(y))
        scores = sse / n / var if var > 0 else sse
        j = int(np.argmin(scores))
        cols = [0] + [s + 1 for s in supports[j]]
        coef, loo, _ = _ols(a[:, cols], y)
        return cols, loo, float(scores[j]), coef
    best = (None, np.inf, np.inf, None)
    for j in _thinned(len(supports)):
        cols = [0] + [s + 1 for s in supports[j]]
        coef, loo, cloo = _ols(a[:, cols], y)
        if cloo < best[2]:
            best = (cols, loo, cloo, coef)
    if best[0] is None:  # every fit degenerate: keep the constant
        coef, loo, cloo = _ols(a[:, [0]], y)
        best = ([0], loo, cloo, coef)
    return best


def fit_pce(germ_samples: np.ndarray, values: np.ndarray, germ: chaospy.Distribution, *,
            method: str = "lars", order: int | None = None, max_order: int = 10,
            q_norm: float = 1.0, weights: np.ndarray | None = None,
            parameter_names: tuple[str, ...] | None = None,
            selection: str | None = None) -> PolynomialChaosExpansion:
    """Fit a PCE of one scalar QoI.

    Parameters
    ----------
    germ_samples : numpy.ndarray
        ``(d, n)`` germ coordinates of the runs (:meth:`ParameterSpace.to_germ`).
    values : numpy.ndarray
        ``(n,)`` QoI values (must be finite: drop failed runs first).
    germ : chaospy.Distribution
        Independent germ distribution.
    method : str
        One of :data:`PCE_METHODS`.
    order : int, optional
        Total degree for ``least_squares``/``quadrature`` (required there); for ``lars``/``omp``
        a fixed degree instead of the adaptive search.
    max_order : int
        Largest degree tried by the adaptive ``lars``/``omp`` search (degrees 1..max_order;
        the search stops after two degrees without improvement).
    q_norm : float
        Hyperbolic truncation, in (0, 1]; 1 is the total-degree basis.
    weights : numpy.ndarray, optional
        Quadrature weights ``(n,)`` (``quadrature`` only).
    parameter_names : tuple of str, optional
        Names of the germ dimensions, for reports.
    selection : {"loo", "cv"}, optional
        How ``lars``/``omp`` choose the active set and degree: smallest corrected
        leave-one-out error of the OLS refit, or 5-fold cross-validation of the whole
        path (selection included). Default :data:`SELECTION_DEFAULT`.

    Returns
    -------
    PolynomialChaosExpansion

    Raises
    ------
    InvalidInputError
        Unknown method, non-finite values, too few samples for the basis.
    """
    check_choice("pce.method", method, PCE_METHODS)
    d = len(germ)
    z = np.asarray(germ_samples, dtype=float).reshape(d, -1)
    y = np.asarray(values, dtype=float).reshape(-1)
    n = z.shape[1]
    if y.shape[0] != n:
        raise InvalidInputError(f"values must have one entry per sample ({n}), got {y.shape[0]}")
    if not np.all(np.isfinite(y)):
        raise InvalidInputError(f"values must be finite, got {int(np.sum(~np.isfinite(y)))} "
                                "NaN/inf (remove failed samples before fitting)")
    names = tuple(parameter_names) if parameter_names else tuple(f"z{i}" for i in range(d))
    cache: dict = {}
    if method in ("least_squares", "quadrature"):
        if order is None:
            raise InvalidInputError(f"pce.order must be an integer >= 0 for method {method!r}, "
                                    "got None")
        mi = create_multi_indices(d, order, q_norm)
        a = evaluate_basis(germ, mi, z, cache)
        if method == "quadrature":
            if weights is None or np.asarray(weights).shape != (n,):
                raise InvalidInputError(f"weights must be an array of shape ({n},) for "
                                        "quadrature projection")
            coef = a.T @ (np.asarray(weights, dtype=float) * y)
            return PolynomialChaosExpansion(germ, mi, coef, method, order, n, float("nan"),
                                            float("nan"), names, cache)
        if n < mi.shape[0]:
            raise InvalidInputError(
                f"samples must be >= {mi.shape[0]} (the basis size of a degree-{order} PCE in "
                f"{d} parameters, q_norm={q_norm:g}), got {n}")
        coef, loo, cloo = _ols(a, y)
        return PolynomialChaosExpansion(germ, mi, coef, method, order, n, loo, cloo, names,
                                        cache)
    check_int("pce.max_order", max_order, minimum=1)
    if selection is None:
        selection = SELECTION_DEFAULT[method]
    check_choice("pce.selection", selection, ("loo", "cv"))
    orders = [order] if order is not None else list(range(1, max_order + 1))
    best = None
    worse = 0
    vals = _univariate_values(germ, z, max(orders), cache)
    # LARS and OMP stop on absolute thresholds (lars_path's alpha_min and its tiny-correlation
    # guard, OMP's tolerance): a QoI of order 1e-5 (a film thickness in m, a flow in m3/s)
    # would get a truncated expansion. Fit the standardised QoI and scale back, so the fit
    # does not depend on the QoI's units (tests/uq/test_pce_scale.py).
    shift, scale = _standardisation(y)
    ys = (y - shift) / scale
    for o in orders:
        mi = create_multi_indices(d, o, q_norm)
        a = _basis_from_values(vals, mi)
        cols, loo, cloo, coef = _select_path(a, ys, method, selection)
        if best is None or cloo < best[3]:
            best = (o, mi[cols], coef, cloo, loo)
            worse = 0
        else:
            worse += 1
            if worse >= 2:
                break
    o, mi, coef, cloo, loo = best
    coef = coef * scale
    coef[np.all(mi == 0, axis=1)] += shift
    return PolynomialChaosExpansion(germ, mi, coef, method, o, n, loo, cloo, names, cache)


def _standardisation(y: np.ndarray) -> tuple[float, float]:
    """``(mean, standard deviation)`` of the QoI values (scale 1 for a constant QoI)."""
    shift = float(np.mean(y))
    scale = float(np.std(y))
    if not (np.isfinite(scale) and scale > 0.0):
        scale = 1.0
    return shift, scale
