"""Campaign model registry: :func:`register_model`, :data:`MODELS` and the plugin modules that
register the rig-based models on first use (see :mod:`uqrotor.campaign`).

A model declares its config keys (:class:`ConfigKey`: meaning with units, and the check of its
value); :func:`resolve_config` merges the user's ``[model.config]`` into the defaults (nested
tables key by key, an unknown key at any level an error naming the closest valid key) and
checks every declared value (type, range, choice), so :func:`uqrotor.campaign.load_campaign`
reports a bad config before any sample runs. A model whose defaults depend on the config
itself (the rotor models: the tables of the rig file the config selects) passes its own
``resolve``.
"""

from __future__ import annotations

import copy
import difflib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from uqrotor.errors import ConfigError, InvalidInputError

GRAVITY = 9.80665  # m/s^2, standard gravity (same constant as physics.bearing.coefficients)

#: value checks of :class:`ConfigKey`
KINDS = ("positive", "nonnegative", "finite", "integer", "boolean", "choice", "string", "table",
         "list", "any")


@dataclass(frozen=True)
class ConfigKey:
    """One key of a model config.

    Attributes
    ----------
    meaning : str
        What it is, with its units (``"journal diameter [m]"``); shown in "allowed:" lists.
    kind : str
        The check of its value, one of :data:`KINDS`: ``positive`` / ``nonnegative`` /
        ``finite`` numbers, ``integer`` (>= ``minimum``), ``boolean``, ``choice`` (one of
        ``choices``), ``string``, ``table``, ``list``, ``any``.
    choices : tuple
        Allowed values of a ``choice``.
    minimum : int or None
        Smallest ``integer``.
    merge : bool
        For a ``table`` with a table default: merge the user's table into it key by key
        (True, an option table such as ``runup``) or replace it whole (False, a component
        described completely by the user, such as the ``bearing`` model's ``bearing``).
    """

    meaning: str
    kind: str = "positive"
    choices: tuple = ()
    minimum: int | None = None
    merge: bool = True

    def check(self, key: str, value: Any) -> None:
        """Raise :class:`ConfigError` (``key``) unless ``value`` passes this check."""
        def fail(allowed: str):
            raise ConfigError(f"must be {allowed} ({self.meaning}), got {value!r}", key=key)

        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if self.kind in ("positive", "nonnegative", "finite"):
            if not (number and math.isfinite(value)):
                fail("a finite number")
            if self.kind == "positive" and not value > 0:
                fail("a number > 0")
            if self.kind == "nonnegative" and not value >= 0:
                fail("a number >= 0")
        elif self.kind == "integer":
            low = self.minimum
            if isinstance(value, bool) or not isinstance(value, int) or (
                    low is not None and value < low):
                fail("an integer" + (f" >= {low}" if low is not None else ""))
        elif self.kind == "boolean" and not isinstance(value, bool):
            fail("true or false")
        elif self.kind == "choice" and value not in self.choices:
            fail("one of " + ", ".join(repr(c) for c in self.choices))
        elif self.kind == "string" and not isinstance(value, str):
            fail("a string")
        elif self.kind == "table" and not isinstance(value, Mapping):
            fail("a table")
        elif self.kind == "list" and not isinstance(value, list):
            fail("a list")


def _allowed(base: Mapping, keys: Mapping[str, ConfigKey], path: str) -> str:
    out = []
    for k in sorted(base):
        spec = keys.get(f"{path}.{k}" if path else str(k))
        out.append(f"{k} ({spec.meaning})" if spec is not None else str(k))
    return ", ".join(out)


def merge_config(base: Mapping, user: Mapping, *, keys: Mapping[str, ConfigKey] | None = None,
                 renamed: Mapping[str, str] | None = None, model: str = "",
                 prefix: str = "model.config", path: str = "") -> dict:
    """``base`` with ``user`` merged in: tables key by key, other values replaced.

    Every key of ``user`` must exist in ``base`` at its level: otherwise a
    :class:`ConfigError` naming it (``prefix.path.key``), the closest valid key and the
    allowed ones with their meaning (``keys``); a key of ``renamed`` gets its replacement.
    """
    keys, renamed = dict(keys or {}), dict(renamed or {})
    out = copy.deepcopy(dict(base))
    for k, v in user.items():
        full = f"{path}.{k}" if path else str(k)
        key = f"{prefix}.{full}"
        if k not in out:
            if full in renamed:
                raise ConfigError(f"is not a key of model {model!r}: the campaign models use "
                                  f"the rig schema's vocabulary; give {renamed[full]}", key=key)
            close = difflib.get_close_matches(str(k), [str(b) for b in out], n=1, cutoff=0.6)
            hint = f"; did you mean {close[0]!r}?" if close else ";"
            raise ConfigError(f"is not a key of model {model!r}{hint} allowed: "
                              f"{_allowed(out, keys, path)}", key=key)
        spec = keys.get(full)
        if isinstance(out[k], Mapping) and out[k] and isinstance(v, Mapping) and (
                spec is None or spec.merge):  # an empty default table takes the user's whole
            out[k] = merge_config(out[k], v, keys=keys, renamed=renamed, model=model,
                                  prefix=prefix, path=full)
        else:
            out[k] = copy.deepcopy(v)
    return out


def check_config(config: Mapping, keys: Mapping[str, ConfigKey],
                 prefix: str = "model.config") -> None:
    """Check every declared key (dotted paths into nested tables) present in ``config``."""
    for path, spec in keys.items():
        node: Any = config
        for part in path.split("."):
            if not isinstance(node, Mapping) or part not in node:
                node = _MISSING
                break
            node = node[part]
        if node is not _MISSING:
            spec.check(f"{prefix}.{path}", node)


_MISSING = object()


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
    keys : mapping of str to ConfigKey
        Declared config keys (dotted paths), checked before any sample.
    resolve : callable or None
        ``resolve(user_config) -> full config`` when the defaults depend on the config
        (default: :func:`merge_config` into ``defaults``).
    renamed : mapping of str to str
        Keys of another vocabulary and what to give instead (for the error message).
    """

    factory: Callable[[dict], Any]
    defaults: Mapping[str, Any]
    positive: frozenset[str] = frozenset()
    description: str = ""
    keys: Mapping[str, ConfigKey] = field(default_factory=dict)
    resolve: Callable[[Mapping], dict] | None = None
    renamed: Mapping[str, str] = field(default_factory=dict)

    def config(self, name: str, user: Mapping) -> dict:
        """The full, checked config of model ``name`` for the user's ``[model.config]``.

        Raises
        ------
        ConfigError
            Naming ``model.config.<key>`` (no file: the caller adds it).
        """
        if self.resolve is not None:
            merged = self.resolve(user)
        else:
            merged = merge_config(self.defaults, user, keys=self.keys, renamed=self.renamed,
                                  model=name)
        check_config(merged, self.keys)
        return merged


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
                   positive=(), description: str = "", replace: bool = False,
                   keys: Mapping[str, ConfigKey] | None = None,
                   resolve: Callable[[Mapping], dict] | None = None,
                   renamed: Mapping[str, str] | None = None) -> None:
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
    keys : mapping of str to ConfigKey, optional
        Meaning, units and check of the config keys (dotted paths for nested tables); every
        ``positive`` key is also a path that must stay > 0.
    resolve : callable, optional
        ``resolve(user_config) -> full config`` (see :class:`ModelEntry`).
    renamed : mapping of str to str, optional
        Keys of another vocabulary -> what to give instead.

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
    keys = dict(keys or {})
    for k, spec in keys.items():
        if not isinstance(spec, ConfigKey) or spec.kind not in KINDS:
            raise InvalidInputError(f"keys[{k!r}] must be a ConfigKey with kind in {KINDS}, "
                                    f"got {spec!r}")
    positive = frozenset(positive) | {k for k, s in keys.items() if s.kind == "positive"}
    MODELS[name] = ModelEntry(factory, copy.deepcopy(dict(defaults)), positive, description,
                              keys, resolve, dict(renamed or {}))
