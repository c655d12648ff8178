"""Public functions with a numpydoc Parameters section list exactly their arguments."""

from __future__ import annotations

import importlib
import inspect
import re

import pytest

MODULES = ["uqrotor.uq.parameters", "uqrotor.uq.designs", "uqrotor.uq.polynomial_chaos",
           "uqrotor.uq.sensitivity", "uqrotor.uq.runner", "uqrotor.uq.statistics",
           "uqrotor.uq.config_paths",
           "uqrotor.storage.netcdf", "uqrotor.storage.provenance", "uqrotor.storage.schema",
           "uqrotor.campaign", "uqrotor.campaign.models", "uqrotor.campaign.config",
           "uqrotor.campaign.statistics", "uqrotor.campaign.run", "uqrotor.plotting.uq"]


def _documented(doc: str) -> list[str] | None:
    m = re.search(r"\n\s*Parameters\n\s*-+\n(.*?)(\n\s*\n\s*[A-Z][a-z]+\n\s*-+\n|\Z)", doc,
                  re.S)
    if not m:
        return None
    names = []
    for line in m.group(1).splitlines():
        hit = re.match(r"^(\w[\w, ]*?)(\s*:.*)?$", line)
        if hit:
            names += [n.strip() for n in hit.group(1).split(",")]
    return names


def _functions():
    for mod in MODULES:
        m = importlib.import_module(mod)
        for name in getattr(m, "__all__", []):
            obj = getattr(m, name)
            if inspect.isfunction(obj) and _documented("\n" + (inspect.getdoc(obj) or "")):
                yield f"{mod}.{name}", obj


@pytest.mark.parametrize("qualname, fn", list(_functions()), ids=lambda v: str(v))
def test_parameters_section_matches_signature(qualname, fn):
    documented = _documented("\n" + inspect.getdoc(fn))
    signature = [p for p in inspect.signature(fn).parameters if p not in ("self", "cls")]
    assert documented == signature, qualname
