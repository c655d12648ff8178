"""Dotted paths into a model config: how a campaign parameter reaches the value it replaces.

A path is a dot-separated list of keys into nested tables and lists: ``"clearance"``,
``"bearings.0.radial_clearance"`` (digits index a list), ``"bearings.*.viscosity"`` (``*``
matches every element of a list or every value of a table). :func:`get_path` lists the
values a path reaches; :func:`apply_overrides` returns a copy of the config with each path
set; :func:`numeric_paths` lists every path to a number (for error messages).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

import numpy as np

from uqrotor.errors import InvalidInputError

__all__ = ["get_path", "apply_overrides", "is_number", "numeric_paths"]


def _split(path: str) -> list[str]:
    return [p for p in str(path).split(".") if p != ""]


def _children(node: Any) -> list[tuple[Any, Any]]:
    if isinstance(node, Mapping):
        return list(node.items())
    if isinstance(node, list):
        return list(enumerate(node))
    return []


def _resolve(node: Any, parts: list[str]) -> list[Any]:
    """Every value a path reaches (``*`` matches every child); [] if it reaches nothing."""
    if not parts:
        return [node]
    head, rest = parts[0], parts[1:]
    if head == "*":
        return [v for _, c in _children(node) for v in _resolve(c, rest)]
    if isinstance(node, Mapping) and head in node:
        return _resolve(node[head], rest)
    if isinstance(node, list) and head.isdigit() and int(head) < len(node):
        return _resolve(node[int(head)], rest)
    return []


def get_path(config: Mapping[str, Any], path: str) -> list[Any]:
    """Values a dotted path (``"bearings.*.radial_clearance"``, ``"disks.0.mass"``) reaches."""
    return _resolve(config, _split(path))


def _assign(node: Any, parts: list[str], value: float) -> None:
    head, rest = parts[0], parts[1:]
    if head == "*":
        keys = [k for k, _ in _children(node)]
    elif isinstance(node, list):
        keys = [int(head)]
    else:
        keys = [head]
    for k in keys:
        if rest:
            _assign(node[k], rest, value)
        else:
            node[k] = value


def apply_overrides(config: Mapping[str, Any], overrides: Mapping[str, float]) -> dict:
    """A deep copy of ``config`` with each dotted ``path`` set to its value.

    Raises
    ------
    InvalidInputError
        A path that reaches no numeric value of ``config``.
    """
    out = copy.deepcopy(dict(config))
    for path, value in overrides.items():
        found = get_path(out, path)
        if not found or not all(is_number(v) for v in found):
            raise InvalidInputError(f"parameter path must reach numbers of the model config, "
                                    f"got {path!r}")
        _assign(out, _split(path), float(value))
    return out


def is_number(v: Any) -> bool:
    return isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool)


def numeric_paths(node: Any, prefix: str = "") -> list[str]:
    out = []
    for k, child in _children(node):
        p = f"{prefix}.{k}" if prefix else str(k)
        if is_number(child):
            out.append(p)
        else:
            out += numeric_paths(child, p)
    return out
