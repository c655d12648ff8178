"""Campaign model registry: :func:`register_model`, :data:`MODELS` and the plugin modules that
register the rig-based models on first use (see :mod:`uqrotor.campaign`)."""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from uqrotor.errors import InvalidInputError

GRAVITY = 9.80665  # m/s^2, standard gravity (same constant as physics.bearing.coefficients)


@dataclass(frozen=True)
class ModelEntry:
    """A registered campaign model.

    Attributes
    ----------
    factory : callable
        ``factory(config: dict) -> Model`` (called once per campaign, in the main process;
        the returned model is pickled to the workers).
    defaults : mapping
        The full default model config; the user's ``[model.config]`` may only change these
        keys, and parameter paths must reach numbers in it.
    positive : frozenset of str
        Paths whose values must stay > 0 (a parameter there needs a support in (0, inf)).
    description : str
        One line for ``uqrotor campaign`` help and reports.
    """

    factory: Callable[[dict], Any]
    defaults: Mapping[str, Any]
    positive: frozenset[str] = frozenset()
    description: str = ""


#: name -> ModelEntry of every campaign model
MODELS: dict[str, ModelEntry] = {}
#: modules that register more models when imported (loaded on the first unknown name)
PLUGIN_MODULES = ("uqrotor.campaign.models.rotor", "uqrotor.campaign.models.onset",
                  "uqrotor.campaign.models.bearing")
_plugins_loaded = False


def _load_plugins() -> None:
    """Import :data:`PLUGIN_MODULES` once (they call :func:`register_model`)."""
    global _plugins_loaded
    if _plugins_loaded:
        return
    _plugins_loaded = True
    import importlib
    import importlib.util

    for name in PLUGIN_MODULES:
        if importlib.util.find_spec(name) is not None:
            importlib.import_module(name)


def register_model(name: str, factory: Callable[[dict], Any], *, defaults: Mapping[str, Any],
                   positive=(), description: str = "", replace: bool = False) -> None:
    """Make a model available to campaign configs as ``[model] name = "<name>"``.

    Parameters
    ----------
    name : str
        Registry key.
    factory : callable
        ``factory(config) -> Model`` (see the module docstring for the protocol).
    defaults : mapping
        Default model config (nested tables and lists allowed).
    positive : iterable of str
        Paths that must stay > 0.
    description : str
        One-line description.
    replace : bool
        Allow replacing an existing entry.

    Examples
    --------
    >>> class Doubler:
    ...     def __init__(self, config):
    ...         self.config = config
    ...     def evaluate(self, overrides, rng):
    ...         return {"y": 2 * apply_overrides(self.config, overrides)["x"]}
    >>> register_model("doubler", Doubler, defaults={"x": 1.0}, replace=True)

    Modules listed in :data:`PLUGIN_MODULES` (``uqrotor.campaign.models.rotor``, which registers
    ``"rotor"``) are imported the first time a config names a model not registered yet.
    """
    if not isinstance(name, str) or not name.isidentifier():
        raise InvalidInputError(f"name must be an identifier, got {name!r}")
    if name in MODELS and not replace:
        raise InvalidInputError(f"name must not be registered already (pass replace=True), "
                                f"got {name!r}")
    MODELS[name] = ModelEntry(factory, copy.deepcopy(dict(defaults)), frozenset(positive),
                              description)
