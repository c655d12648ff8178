"""Analytic benchmark functions of global sensitivity analysis, with their exact indices.

====================  ======================================================================
function              inputs, closed forms
====================  ======================================================================
:func:`ishigami`      ``x1..x3 ~ U(-pi, pi)``; mean ``a/2``, variance and Sobol indices
                      (Ishigami & Homma 1990; Sudret 2008) in :func:`ishigami_indices`
:func:`sobol_g`       ``x_i ~ U(0, 1)``, ``prod (|4 x_i - 2| + a_i) / (1 + a_i)``; mean 1,
                      ``V_i = 1 / (3 (1 + a_i)^2)`` (Saltelli & Sobol' 1995)
ratio                 ``k mu / W``, ``mu ~ U(a, b)``, ``W ~ U(p, q)`` independent (a
                      Sommerfeld number): :func:`uniform_ratio_indices`
====================  ======================================================================

They are plain NumPy (vectorised over the last axis); :class:`IshigamiModel` and
:class:`SobolGModel` wrap them as the ``"ishigami"`` and ``"sobol_g"`` campaign models.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from uqrotor.uq.config_paths import apply_overrides
from uqrotor.uq.runner import OutputSpec

__all__ = ["ishigami", "ishigami_indices", "sobol_g", "sobol_g_indices",
           "uniform_ratio_indices", "SOBOL_G_A", "IshigamiModel", "SobolGModel"]

#: coefficients of the 6-input Sobol' G function used in the studies (interactions included)
SOBOL_G_A = (0.0, 0.5, 3.0, 9.0, 99.0, 99.0)


def ishigami(x1, x2, x3, a: float = 7.0, b: float = 0.1):
    """Ishigami function ``sin x1 + a sin^2 x2 + b x3^4 sin x1``."""
    x1, x2, x3 = (np.asarray(v, dtype=float) for v in (x1, x2, x3))
    return np.sin(x1) + a * np.sin(x2) ** 2 + b * x3**4 * np.sin(x1)


def ishigami_indices(a: float = 7.0, b: float = 0.1) -> dict[str, np.ndarray | float]:
    """Exact mean, variance, first and total Sobol indices of :func:`ishigami`."""
    v = a**2 / 8 + b * np.pi**4 / 5 + b**2 * np.pi**8 / 18 + 0.5
    v1 = 0.5 * (1 + b * np.pi**4 / 5) ** 2
    v2 = a**2 / 8
    v13 = 8 * b**2 * np.pi**8 / 225
    return {"mean": a / 2, "variance": v, "first": np.array([v1, v2, 0.0]) / v,
            "total": np.array([v1 + v13, v2, v13]) / v}


def sobol_g(x, a=SOBOL_G_A):
    """Sobol' G function of ``x`` with shape ``(d, ...)`` in [0, 1]."""
    x = np.asarray(x, dtype=float)
    a = np.asarray(a, dtype=float).reshape((-1,) + (1,) * (x.ndim - 1))
    return np.prod((np.abs(4 * x - 2) + a) / (1 + a), axis=0)


def sobol_g_indices(a=SOBOL_G_A) -> dict[str, np.ndarray | float]:
    """Exact mean (1), variance, first and total indices of :func:`sobol_g`."""
    a = np.asarray(a, dtype=float)
    vi = 1.0 / (3.0 * (1.0 + a) ** 2)
    v = float(np.prod(1 + vi) - 1)
    total = np.array([vi[i] * np.prod(np.delete(1 + vi, i)) for i in range(a.size)]) / v
    return {"mean": 1.0, "variance": v, "first": vi / v, "total": total}


def uniform_ratio_indices(k: float, a: float, b: float, p: float, q: float
                          ) -> dict[str, np.ndarray | float]:
    """Exact mean, variance, first and total Sobol indices of ``k mu / W`` with independent
    ``mu ~ U(a, b)`` and ``W ~ U(p, q)``, ``0 < p < q`` (inputs ordered ``mu, W``).

    ``E[1/W] = ln(q/p) / (q - p)``, ``E[1/W^2] = 1 / (p q)``; the product of independent
    factors has ``V = E[mu^2] E[W^-2] - E[mu]^2 E[W^-1]^2`` and no additive decomposition
    beyond ``V_mu = Var(mu) E[1/W]^2``, ``V_W = E[mu]^2 Var(1/W)``.
    """
    e_mu, e_mu2 = (a + b) / 2, (a * a + a * b + b * b) / 3
    e_iw, e_iw2 = np.log(q / p) / (q - p), 1 / (p * q)
    var = e_mu2 * e_iw2 - e_mu**2 * e_iw**2
    s_mu = (e_mu2 - e_mu**2) * e_iw**2 / var
    s_w = e_mu**2 * (e_iw2 - e_iw**2) / var
    return {"mean": k * e_mu * e_iw, "variance": k * k * var, "first": np.array([s_mu, s_w]),
            "total": np.array([1 - s_w, 1 - s_mu])}


class IshigamiModel:
    """Ishigami function; config ``a``, ``b`` and the inputs ``x1``, ``x2``, ``x3``."""

    outputs = {"y": OutputSpec("1", "Ishigami function")}

    def __init__(self, config: dict):
        self.config = config

    def evaluate(self, overrides: Mapping[str, float], rng: np.random.Generator) -> dict:
        """Return ``{"y": f(x1, x2, x3)}``."""
        c = apply_overrides(self.config, overrides)
        return {"y": float(ishigami(c["x1"], c["x2"], c["x3"], c["a"], c["b"]))}


class SobolGModel:
    """Sobol' G function; config ``a`` (list) and inputs ``x1..x<d>`` (d = len(a) <= 8)."""

    outputs = {"y": OutputSpec("1", "Sobol' G function")}

    def __init__(self, config: dict):
        self.config = config

    def evaluate(self, overrides: Mapping[str, float], rng: np.random.Generator) -> dict:
        """Return ``{"y": g(x)}``."""
        c = apply_overrides(self.config, overrides)
        a = list(c["a"])
        return {"y": float(sobol_g(np.array([c[f"x{i + 1}"] for i in range(len(a))]), a))}
