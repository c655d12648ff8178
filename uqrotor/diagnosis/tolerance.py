"""Stated tolerances of a rig and the predictive band they give (issue 9 sec. 3).

A rig is built to drawing tolerances and its oil is known only so well: the clearance, the
viscosity, a probe's angle are each ``nominal +- a`` (or a distribution). A diagnosis must
not call a rig faulty for a parameter inside its tolerance. Two things follow:

* the **predictive band** (:func:`tolerance_band`): the predicted measurements of the
  nominal model with every toleranced parameter drawn from its tolerance, summarised by a
  small polynomial-chaos expansion of all predicted readings at once (chaospy, through
  :mod:`uqrotor.uq.polynomial_chaos`; one least-squares fit with the same basis for every
  output). Its second moment about the nominal prediction,
  ``B = E[(f(t) - f_nom)(f(t) - f_nom)^T] = sum_{a != 0} c_a c_a^T + (c_0 - f_nom)(c_0 -
  f_nom)^T``, is added to the noise covariance of the likelihood: the nominal model "with
  parameters inside tolerance" is then tested against the data, and the rig is ``none``
  when it is adequate;
* a cause whose parameters all lie **within their tolerance** (:meth:`Tolerance.contains`)
  is not a finding, whatever its delta BIC.

A ``+- a`` tolerance is a uniform distribution on ``[nominal - a, nominal + a]`` (the worst
case a drawing states); a ``normal`` one has standard deviation ``sd`` and counts as
containing values within 2 sd. The band is linear-Gaussian in spirit (a covariance): near a
sharp resonance the spread of the predictions is not Gaussian; the second moment still
bounds it in the mean-square sense, which is what the chi2 uses.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_choice, check_finite, check_int, check_positive

__all__ = ["Tolerance", "ToleranceBand", "tolerance_band", "tolerances_from_table",
           "TOLERANCE_KINDS"]

TOLERANCE_KINDS = ("uniform", "normal")


@dataclass(frozen=True)
class Tolerance:
    """One toleranced model parameter.

    Attributes
    ----------
    name : str
        Forward-model parameter name (``viscosity_factor``, ``radial_clearance[b]``,
        ``angle_offset[p]``, ...).
    nominal : float
        Nominal value (units of the parameter).
    half_width : float
        ``uniform``: the half-width ``a`` of ``nominal +- a``; ``normal``: the standard
        deviation.
    kind : str
        ``"uniform"`` or ``"normal"``.
    units : str
    """

    name: str
    nominal: float
    half_width: float
    kind: str = "uniform"
    units: str = ""

    def __post_init__(self) -> None:
        check_choice(f"tolerance {self.name} kind", self.kind, TOLERANCE_KINDS)
        check_finite(f"tolerance {self.name} nominal", self.nominal, self.units)
        check_positive(f"tolerance {self.name} half_width", self.half_width, self.units)

    @property
    def std(self) -> float:
        """Standard deviation of the distribution."""
        return self.half_width / math.sqrt(3.0) if self.kind == "uniform" else self.half_width

    def distribution(self):
        """The chaospy distribution."""
        import chaospy

        if self.kind == "uniform":
            return chaospy.Uniform(self.nominal - self.half_width, self.nominal + self.half_width)
        return chaospy.Normal(self.nominal, self.half_width)

    def contains(self, value: float) -> bool:
        """``value`` lies within the tolerance (uniform: the range; normal: 2 sd)."""
        width = self.half_width if self.kind == "uniform" else 2.0 * self.half_width
        return abs(float(value) - self.nominal) <= width * (1.0 + 1e-9)

    def to_dict(self) -> dict:
        return {"name": self.name, "nominal": self.nominal, "half_width": self.half_width,
                "kind": self.kind, "units": self.units}


def tolerances_from_table(entries: Mapping[str, Mapping] | Sequence[Mapping]) -> list[Tolerance]:
    """Tolerances from plain dicts ``{name: {nominal, half_width, kind, units}}`` (or a list
    of dicts with a ``name``): the shape of :meth:`Tolerance.to_dict`."""
    items = entries.items() if isinstance(entries, Mapping) else [
        (e.get("name"), e) for e in entries]
    out = []
    for name, e in items:
        if not isinstance(e, Mapping):
            raise InvalidInputError(f"tolerance {name!r} must be a table, got {e!r}")
        unknown = sorted(set(e) - {"name", "nominal", "half_width", "kind", "units"})
        if unknown:
            raise InvalidInputError(f"tolerance {name!r}: key {unknown[0]!r} is not allowed "
                                    "(nominal, half_width, kind, units)")
        out.append(Tolerance(str(name), float(e["nominal"]), float(e["half_width"]),
                             str(e.get("kind", "uniform")), str(e.get("units", ""))))
    return out


@dataclass
class ToleranceBand:
    """Predictive band of the measured quantities from the stated tolerances.

    Attributes
    ----------
    tolerances : tuple of Tolerance
    nominal : (n,) ndarray
        Prediction at the nominal parameters.
    mean : (n,) ndarray
        PCE mean of the prediction over the tolerances.
    factor : (n, r) ndarray
        ``F`` with ``F F^T`` the second moment of ``prediction - nominal`` (the band added
        to the noise): the PCE's non-constant coefficients and the mean's offset.
    order : int
        Total degree of the PCE.
    n_evaluations, n_failed : int
        Model runs of the design, and those that failed (dropped).
    loo_error : float
        Median relative leave-one-out error of the PCE over the outputs that vary (NaN
        without tolerances).
    sobol_first : dict
        First-order Sobol index of each tolerance on the band's trace (its total variance).
    """

    tolerances: tuple[Tolerance, ...]
    nominal: np.ndarray
    mean: np.ndarray
    factor: np.ndarray
    order: int = 0
    n_evaluations: int = 0
    n_failed: int = 0
    loo_error: float = math.nan
    sobol_first: dict[str, float] = field(default_factory=dict)
    coefficients: np.ndarray | None = None
    multi_indices: np.ndarray | None = None
    germ: object = None

    def surrogate(self, values: np.ndarray) -> np.ndarray:
        """PCE surrogate of the outputs at tolerance-parameter points ``values`` ``(d, k)``
        (physical units, the order of :attr:`tolerances`): ``(k, n)``."""
        from uqrotor.uq.polynomial_chaos import evaluate_basis

        if self.coefficients is None:
            return np.broadcast_to(self.nominal, (np.asarray(values).shape[-1],
                                                  self.nominal.size)).copy()
        z = np.asarray(values, dtype=float).reshape(len(self.tolerances), -1)
        return evaluate_basis(self.germ, self.multi_indices, z) @ self.coefficients

    @property
    def covariance(self) -> np.ndarray:
        """``F F^T`` (dense)."""
        return self.factor @ self.factor.T

    @property
    def std(self) -> np.ndarray:
        """Root-mean-square deviation from the nominal prediction per output."""
        return np.sqrt(np.sum(self.factor ** 2, axis=1))

    def summary(self) -> dict:
        return {"tolerances": [t.to_dict() for t in self.tolerances], "order": self.order,
                "n_evaluations": self.n_evaluations, "n_failed": self.n_failed,
                "loo_error": None if not math.isfinite(self.loo_error) else self.loo_error,
                "sobol_first": self.sobol_first}


def _design(tolerances: Sequence[Tolerance], n: int) -> np.ndarray:
    """``(d, n)`` deterministic space-filling points of the tolerance distributions (Halton
    sequence, first point skipped, mapped through the inverse CDFs)."""
    from scipy.stats import qmc

    d = len(tolerances)
    u = qmc.Halton(d, scramble=False).random(n + 1)[1:]
    u = np.clip(u, 1e-6, 1 - 1e-6)
    z = np.empty((d, n))
    for i, t in enumerate(tolerances):
        z[i] = np.asarray(t.distribution().inv(u[:, i]), dtype=float)
    return z


def tolerance_band(evaluate: Callable[[list[dict[str, float]]], list[np.ndarray | None]],
                   tolerances: Sequence[Tolerance], nominal: np.ndarray, *,
                   order: int | None = None, oversampling: float = 2.0) -> ToleranceBand:
    """Predictive band of a model's outputs over the stated tolerances (PCE).

    Parameters
    ----------
    evaluate : callable
        ``evaluate([params, ...]) -> [vector or None, ...]``: the model's output vector
        (length n) for each parameter dict (toleranced parameters only; the caller adds the
        rest), None for a failed run. The caller decides how to parallelise.
    tolerances : sequence of Tolerance
    nominal : (n,) ndarray
        Output at the nominal parameters.
    order : int, optional
        Total degree of the PCE (default 2 for up to 3 tolerances, else 1; lowered when too
        few runs succeed).
    oversampling : float
        Design size over the basis size (least squares needs > 1; 2 is the usual choice).

    Returns
    -------
    ToleranceBand
        A zero band without tolerances.

    Raises
    ------
    InvalidInputError
        Fewer successful runs than a degree-1 basis needs.
    """
    from uqrotor.uq.polynomial_chaos import create_multi_indices, evaluate_basis

    nominal = np.asarray(nominal, dtype=float)
    n_out = nominal.size
    tol = tuple(tolerances)
    if not tol:
        return ToleranceBand(tol, nominal, nominal.copy(), np.zeros((n_out, 0)))
    if order is None:
        order = 2 if len(tol) <= 3 else 1
    check_int("order", order, minimum=1)
    names = [t.name for t in tol]
    if len(set(names)) != len(names):
        raise InvalidInputError(f"tolerances must name each parameter once, got {names}")
    import chaospy

    germ = chaospy.J(*[t.distribution() for t in tol])
    d = len(tol)
    mi = create_multi_indices(d, order)
    n = max(int(math.ceil(oversampling * mi.shape[0])), mi.shape[0] + 2)
    z = _design(tol, n)
    outs = evaluate([{nm: float(z[i, k]) for i, nm in enumerate(names)} for k in range(n)])
    ok = [k for k, v in enumerate(outs) if v is not None and np.all(np.isfinite(v))]
    failed = n - len(ok)
    while order > 1 and len(ok) < create_multi_indices(d, order).shape[0] + 2:
        order -= 1
    mi = create_multi_indices(d, order)
    if len(ok) < mi.shape[0] + 1:
        raise InvalidInputError(
            f"tolerance band: only {len(ok)} of {n} model runs inside the tolerances "
            f"succeeded, a degree-1 expansion in {d} parameters needs {mi.shape[0] + 1}")
    y = np.array([outs[k] for k in ok], dtype=float)             # (n_ok, n_out)
    a = evaluate_basis(germ, mi, z[:, ok])                         # (n_ok, P)
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)                   # (P, n_out)
    const = np.all(mi == 0, axis=1)
    c0 = coef[const].sum(axis=0)
    rest = coef[~const]
    bias = c0 - nominal
    factor = np.column_stack([rest.T, bias])
    # leave-one-out error of the shared-basis least squares (hat matrix)
    q, _ = np.linalg.qr(a)
    h = np.sum(q * q, axis=1)
    resid = y - a @ coef
    var = np.var(y, axis=0)
    vary = var > 1e-12 * max(float(var.max()), 1e-300)
    with np.errstate(divide="ignore", invalid="ignore"):
        loo = np.mean((resid / (1.0 - h)[:, None]) ** 2, axis=0)
    loo_rel = float(np.median(loo[vary] / var[vary])) if vary.any() else 0.0
    total = float(np.sum(rest ** 2))
    nz = mi[~const] > 0
    only = nz & (nz.sum(axis=1) == 1)[:, None]
    per_term = np.sum(rest ** 2, axis=1)
    sobol = {nm: (float(np.sum(per_term[only[:, i]]) / total) if total > 0 else 0.0)
             for i, nm in enumerate(names)}
    return ToleranceBand(tol, nominal, c0, factor, order, n, failed, loo_rel, sobol, coef, mi,
                         germ)
