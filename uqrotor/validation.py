"""Argument checks shared by every Python-layer constructor and function.

Each check raises :class:`uqrotor.errors.InvalidInputError` with a message of the form
``<name> must be <what is allowed>, got <value>`` so users see at once what to change.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np

from uqrotor.errors import InvalidInputError

__all__ = [
    "check_finite",
    "check_positive",
    "check_nonnegative",
    "check_range",
    "check_choice",
    "check_int",
    "check_array_finite",
]


def _fmt(value: Any) -> str:
    return repr(value) if isinstance(value, str) else f"{value}"


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


def check_finite(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as float, or raise if it is not a finite real number."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"{name} must be a finite number{_unit(unit)}, got {_fmt(value)}") from None
    if not math.isfinite(v):
        raise InvalidInputError(f"{name} must be a finite number{_unit(unit)}, got {_fmt(value)}")
    return v


def check_positive(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as float, or raise unless it is finite and > 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = float("nan")
    if not (math.isfinite(v) and v > 0.0):
        raise InvalidInputError(
            f"{name} must be a finite number > 0{_unit(unit)}, got {_fmt(value)}")
    return v


def check_nonnegative(name: str, value: Any, unit: str = "") -> float:
    """Return ``value`` as float, or raise unless it is finite and >= 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = float("nan")
    if not (math.isfinite(v) and v >= 0.0):
        raise InvalidInputError(
            f"{name} must be a finite number >= 0{_unit(unit)}, got {_fmt(value)}")
    return v


def check_range(name: str, value: Any, low: float, high: float, unit: str = "", *,
                low_inclusive: bool = True, high_inclusive: bool = True) -> float:
    """Return ``value`` as float, or raise unless it lies in the given interval."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = float("nan")
    ok_low = v >= low if low_inclusive else v > low
    ok_high = v <= high if high_inclusive else v < high
    if not (math.isfinite(v) and ok_low and ok_high):
        lb = "[" if low_inclusive else "("
        rb = "]" if high_inclusive else ")"
        raise InvalidInputError(
            f"{name} must lie in {lb}{low:g}, {high:g}{rb}{_unit(unit)}, got {_fmt(value)}")
    return v


def check_choice(name: str, value: Any, allowed: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``allowed``, else raise listing the choices."""
    allowed = tuple(allowed)
    if value not in allowed:
        choices = ", ".join(repr(a) for a in allowed)
        raise InvalidInputError(f"{name} must be one of {choices}, got {_fmt(value)}")
    return value


def check_int(name: str, value: Any, minimum: int | None = None) -> int:
    """Return ``value`` as int, or raise unless it is an integer (>= minimum)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InvalidInputError(f"{name} must be an integer, got {_fmt(value)}")
    v = int(value)
    if minimum is not None and v < minimum:
        raise InvalidInputError(f"{name} must be an integer >= {minimum}, got {v}")
    return v


def check_array_finite(name: str, value: Any, shape: tuple[int, ...] | None = None) -> np.ndarray:
    """Return ``value`` as a float64 array, or raise if it has NaN/inf or the wrong shape."""
    arr = np.asarray(value, dtype=float)
    if shape is not None and arr.shape != shape:
        raise InvalidInputError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} must contain only finite numbers, got {arr!r}")
    return arr
