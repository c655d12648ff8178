"""Ishigami function and its analytic Sobol indices (Ishigami & Homma 1990; Sudret 2008)."""

from __future__ import annotations

import numpy as np

A, B = 7.0, 0.1
_V = A**2 / 8 + B * np.pi**4 / 5 + B**2 * np.pi**8 / 18 + 0.5
_V1 = 0.5 * (1 + B * np.pi**4 / 5) ** 2
_V2 = A**2 / 8
_V13 = 8 * B**2 * np.pi**8 / 225
MEAN = A / 2
VARIANCE = _V
FIRST = np.array([_V1 / _V, _V2 / _V, 0.0])
TOTAL = np.array([(_V1 + _V13) / _V, _V2 / _V, _V13 / _V])
TABLES = {f"x{i}": {"distribution": "uniform", "low": -np.pi, "high": np.pi} for i in (1, 2, 3)}


def ishigami(x: np.ndarray) -> np.ndarray:
    """Ishigami function of ``(3, n)`` inputs in [-pi, pi]^3."""
    return np.sin(x[0]) + A * np.sin(x[1]) ** 2 + B * x[2] ** 4 * np.sin(x[0])
