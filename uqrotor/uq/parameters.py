"""Uncertain input parameters of a campaign and their joint distribution.

A :class:`ParameterSpace` is built from the ``[parameters.<name>]`` tables of a campaign
config (see :mod:`uqrotor.campaign`). Each :class:`Parameter` carries a ``path``,
a dotted string into the *model* config (e.g. ``"bearings.*.radial_clearance"``); this module
stores the path but never interprets it: the model glue does.

Correlated inputs use a Gaussian copula (``chaospy.Nataf``): the correlation matrix is the one
of the underlying standard normal variables, not the Pearson correlation of the marginals.

Three spaces are used throughout :mod:`uqrotor.uq`:

* *unit space*: ``u`` in ``[0, 1]^d`` (designs are drawn here);
* *physical space*: ``x = joint.inv(u)`` (the inverse Rosenblatt transform; with a copula it
  introduces the correlation);
* *germ space*: the independent variables polynomial chaos works on. Without correlation the
  germ is the product of the marginals (``x`` itself); with correlation it is
  ``z = Phi^-1(joint.fwd(x))``, independent standard normals in Rosenblatt order, and Sobol
  indices computed on the germ then refer to these decorrelated variables.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import chaospy
import numpy as np

from uqrotor.errors import ConfigError, InvalidInputError

__all__ = ["DISTRIBUTIONS", "Parameter", "ParameterSpace", "parse_parameter_space"]

#: Allowed distribution kinds and the keys each one needs (all in the parameter's units,
#: except ``beta``'s shape parameters ``alpha``/``beta`` and lognormal's ``sigma_log``).
DISTRIBUTIONS: dict[str, tuple[str, ...]] = {
    "uniform": ("low", "high"),
    "normal": ("mean", "sd"),
    "truncated_normal": ("mean", "sd", "low", "high"),
    "lognormal": ("mu_log", "sigma_log"),
    "beta": ("alpha", "beta", "low", "high"),
    "fixed": ("value",),
}
#: accepted spellings of the distribution kinds
ALIASES = {"truncnormal": "truncated_normal", "truncnorm": "truncated_normal",
           "log_normal": "lognormal", "constant": "fixed"}
_OPTIONAL_KEYS = {"units", "path", "nominal", "long_name", "name", "distribution", "inert"}
#: other ways to give a lognormal: ``median`` (units of the parameter) instead of ``mu_log``,
#: ``cov`` (coefficient of variation sd/mean, dimensionless) instead of ``sigma_log``
LOGNORMAL_ALTERNATIVES = {"median": "mu_log", "cov": "sigma_log"}


def _finite(key: str, field_name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = float("nan")
    if isinstance(value, bool) or not math.isfinite(v):
        raise ConfigError(f"{field_name} must be a finite number, got {value!r}", key=key)
    return v


@dataclass(frozen=True)
class Parameter:
    """One input of a campaign.

    Parameters
    ----------
    name : str
        Identifier (letters, digits, ``_``); the dataset variable is ``input_<name>``.
    path : str
        Dotted path into the model config that this parameter replaces (not interpreted here).
    distribution : str
        One of :data:`DISTRIBUTIONS`.
    settings : tuple of (str, float)
        The distribution's parameters, in ``units`` (e.g. ``(("low", 1.0), ("high", 2.0))``).
    units : str
        Units of the parameter (SI, CF style, e.g. ``"m"``, ``"N m-1"``, ``"1"``).
    nominal : float or None
        Deterministic (nominal) value used for reports; defaults to the distribution mean.
    inert : bool
        Sampled and stored but never passed to the model (``path`` empty): a dummy input whose
        Sobol indices must come out ~0, the sanity check of a sensitivity analysis.
    """

    name: str
    path: str
    distribution: str
    settings: tuple[tuple[str, float], ...]
    units: str = "1"
    nominal: float | None = None
    inert: bool = False

    def __post_init__(self) -> None:
        key = f"parameters.{self.name}"
        if not self.name.isidentifier():
            raise ConfigError(f"name must be an identifier (letters, digits, _), "
                              f"got {self.name!r}", key=key)
        if self.distribution not in DISTRIBUTIONS:
            allowed = ", ".join(repr(d) for d in DISTRIBUTIONS)
            raise ConfigError(f"distribution must be one of {allowed}, got "
                              f"{self.distribution!r}", key=f"{key}.distribution")
        given = dict(self.settings)
        for needed in DISTRIBUTIONS[self.distribution]:
            if needed not in given:
                raise ConfigError(
                    f"a {self.distribution} distribution needs the keys "
                    f"{', '.join(DISTRIBUTIONS[self.distribution])}; '{needed}' is missing",
                    key=key)
        _check_settings(key, self.distribution, given)
        object.__setattr__(self, "settings", tuple(given.items()))

    @property
    def value(self) -> dict[str, float]:
        """The distribution parameters as a dict."""
        return dict(self.settings)

    @property
    def is_fixed(self) -> bool:
        """True for a ``fixed`` (deterministic) parameter."""
        return self.distribution == "fixed"

    def to_chaospy(self) -> chaospy.Distribution:
        """Return the marginal as a chaospy distribution (not for ``fixed``)."""
        s = self.value
        kind = self.distribution
        if kind == "uniform":
            return chaospy.Uniform(s["low"], s["high"])
        if kind == "normal":
            return chaospy.Normal(s["mean"], s["sd"])
        if kind == "truncated_normal":
            return chaospy.TruncNormal(s["low"], s["high"], s["mean"], s["sd"])
        if kind == "lognormal":
            return chaospy.LogNormal(s["mu_log"], s["sigma_log"])
        if kind == "beta":
            return chaospy.Beta(s["alpha"], s["beta"], lower=s["low"], upper=s["high"])
        raise InvalidInputError(f"parameter {self.name!r} is fixed and has no distribution")

    def nominal_value(self) -> float:
        """Nominal value: ``nominal`` if given, the fixed value, else the distribution mean."""
        if self.nominal is not None:
            return float(self.nominal)
        if self.is_fixed:
            return float(self.value["value"])
        return float(chaospy.E(self.to_chaospy()))


def _check_settings(key: str, kind: str, s: dict[str, Any]) -> None:
    for k, v in s.items():
        s[k] = _finite(f"{key}.{k}", k, v)
    if kind in ("uniform", "truncated_normal", "beta") and not s["low"] < s["high"]:
        raise ConfigError(f"low must be < high, got low={s['low']:g}, high={s['high']:g}",
                          key=key)
    if kind in ("normal", "truncated_normal") and not s["sd"] > 0:
        raise ConfigError(f"sd must be > 0, got {s['sd']:g}", key=f"{key}.sd")
    if kind == "truncated_normal" and not (s["low"] < s["mean"] + 8 * s["sd"]
                                           and s["high"] > s["mean"] - 8 * s["sd"]):
        raise ConfigError("the truncation interval [low, high] must overlap mean +- 8 sd "
                          "(else it has no probability mass)", key=key)
    if kind == "lognormal" and not s["sigma_log"] > 0:
        raise ConfigError(f"sigma_log must be > 0, got {s['sigma_log']:g}",
                          key=f"{key}.sigma_log")
    if kind == "beta":
        for shape in ("alpha", "beta"):
            if not s[shape] > 0:
                raise ConfigError(f"{shape} must be > 0, got {s[shape]:g}",
                                  key=f"{key}.{shape}")


@dataclass(frozen=True)
class ParameterSpace:
    """All inputs of a campaign with an optional Gaussian-copula correlation.

    Parameters
    ----------
    parameters : tuple of Parameter
        Every input, fixed ones included, in declaration order.
    correlation : tuple of tuple of float or None
        Correlation matrix of the Gaussian copula over the *uncertain* parameters in
        declaration order (``None``: independent).
    """

    parameters: tuple[Parameter, ...]
    correlation: tuple[tuple[float, ...], ...] | None = None
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        names = [p.name for p in self.parameters]
        if not names:
            raise ConfigError("at least one parameter must be declared", key="parameters")
        for attr in ("name", "path"):
            seen: set[str] = set()
            for p in self.parameters:
                if attr == "path" and p.inert:
                    continue
                v = getattr(p, attr)
                if v in seen:
                    raise ConfigError(f"{attr} {v!r} is used by more than one parameter",
                                      key=f"parameters.{p.name}.{attr}")
                seen.add(v)
        if not self.uncertain:
            raise ConfigError("at least one parameter must have a non-fixed distribution",
                              key="parameters")
        if self.correlation is not None:
            r = np.asarray(self.correlation, dtype=float)
            d = len(self.uncertain)
            if r.shape != (d, d):
                raise ConfigError(f"matrix must be {d}x{d} (one row per uncertain parameter "
                                  f"{list(self.uncertain)}), got shape {r.shape}",
                                  key="correlation.matrix")
            if not (np.all(np.isfinite(r)) and np.allclose(r, r.T)
                    and np.allclose(np.diag(r), 1.0) and np.all(np.abs(r) <= 1.0)):
                raise ConfigError("matrix must be symmetric with unit diagonal and entries "
                                  "in [-1, 1]", key="correlation.matrix")
            if np.linalg.eigvalsh(r).min() <= 1e-10:
                raise ConfigError("matrix must be positive definite", key="correlation.matrix")

    @property
    def names(self) -> tuple[str, ...]:
        """Names of all parameters."""
        return tuple(p.name for p in self.parameters)

    @property
    def uncertain(self) -> tuple[str, ...]:
        """Names of the non-fixed parameters (the dimensions of every design)."""
        return tuple(p.name for p in self.parameters if not p.is_fixed)

    @property
    def dimension(self) -> int:
        """Number of uncertain parameters."""
        return len(self.uncertain)

    def __getitem__(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise InvalidInputError(f"parameter must be one of {list(self.names)}, got {name!r}")

    def joint(self) -> chaospy.Distribution:
        """Joint chaospy distribution of the uncertain inputs (with the copula if any)."""
        if "joint" not in self._cache:
            marg = chaospy.J(*[self[n].to_chaospy() for n in self.uncertain])
            if self.correlation is not None:
                marg = chaospy.Nataf(marg, np.asarray(self.correlation, dtype=float))
            self._cache["joint"] = marg
        return self._cache["joint"]

    def germ(self) -> chaospy.Distribution:
        """Independent distribution polynomial chaos works on (see module docstring)."""
        if "germ" not in self._cache:
            if self.correlation is None:
                self._cache["germ"] = chaospy.J(*[self[n].to_chaospy() for n in self.uncertain])
            else:
                self._cache["germ"] = chaospy.Iid(chaospy.Normal(0.0, 1.0), self.dimension)
        return self._cache["germ"]

    def from_unit(self, unit_samples: np.ndarray) -> np.ndarray:
        """Map unit-hypercube points ``(d, n)`` to physical values ``(d, n)``."""
        u = np.asarray(unit_samples, dtype=float).reshape(self.dimension, -1)
        u = np.clip(u, 1e-12, 1 - 1e-12)
        return np.asarray(self.joint().inv(u), dtype=float).reshape(self.dimension, -1)

    def to_germ(self, samples: np.ndarray) -> np.ndarray:
        """Map physical values ``(d, n)`` to germ coordinates ``(d, n)``."""
        x = np.asarray(samples, dtype=float).reshape(self.dimension, -1)
        if self.correlation is None:
            return x
        from scipy.special import ndtri

        u = np.clip(np.asarray(self.joint().fwd(x), dtype=float), 1e-15, 1 - 1e-15)
        return ndtri(u).reshape(self.dimension, -1)

    def from_germ(self, germ_samples: np.ndarray) -> np.ndarray:
        """Map germ coordinates ``(d, n)`` back to physical values ``(d, n)``."""
        z = np.asarray(germ_samples, dtype=float).reshape(self.dimension, -1)
        if self.correlation is None:
            return z
        from scipy.special import ndtr

        return self.from_unit(ndtr(z))

    def nominal(self) -> dict[str, float]:
        """Nominal value of every parameter, by name."""
        return {p.name: p.nominal_value() for p in self.parameters}

    def table(self, physical: np.ndarray) -> dict[str, np.ndarray]:
        """Inputs table ``{name: (n,) array}`` for physical samples ``(d, n)``, fixed included."""
        x = np.asarray(physical, dtype=float).reshape(self.dimension, -1)
        n = x.shape[1]
        out: dict[str, np.ndarray] = {}
        k = 0
        for p in self.parameters:
            if p.is_fixed:
                out[p.name] = np.full(n, p.value["value"])
            else:
                out[p.name] = x[k].copy()
                k += 1
        return out


def _lognormal_settings(key: str, table: dict) -> dict:
    """``median`` -> ``mu_log = ln(median)``, ``cov`` -> ``sigma_log = sqrt(ln(1 + cov^2))``
    (exactly one of each pair)."""
    for alt, native in LOGNORMAL_ALTERNATIVES.items():
        if alt in table and native in table:
            raise ConfigError(f"give {native} or {alt}, not both (got {native} = "
                              f"{table[native]!r}, {alt} = {table[alt]!r})", key=f"{key}.{alt}")
        if alt not in table:
            continue
        v = _finite(f"{key}.{alt}", alt, table.pop(alt))
        if not v > 0:
            raise ConfigError(f"{alt} must be > 0, got {v:g}", key=f"{key}.{alt}")
        table[native] = math.log(v) if alt == "median" else math.sqrt(math.log1p(v * v))
    for native, alt in (("mu_log", "median"), ("sigma_log", "cov")):
        if native not in table:
            raise ConfigError(f"a lognormal distribution needs {native} or {alt}; neither is "
                              "given", key=key)
    return table


def parse_parameter_space(parameters: Mapping[str, Any] | Sequence[Mapping[str, Any]],
                          correlation: Mapping[str, Any] | None = None) -> ParameterSpace:
    """Build a :class:`ParameterSpace` from the config tables.

    Parameters
    ----------
    parameters : mapping or sequence of mappings
        ``{name: {path, distribution, units, <distribution keys>, nominal, inert}}`` (the
        ``[parameters.<name>]`` tables) or a list of such tables each with a ``name`` key.
        A lognormal takes ``mu_log`` or ``median`` and ``sigma_log`` or ``cov``; ``inert =
        true`` declares an input the model never sees (no ``path``).
    correlation : mapping, optional
        ``{"parameters": [names...], "matrix": [[...], ...]}``; the names must be all the
        uncertain parameters (any order, the matrix is reordered to declaration order).

    Returns
    -------
    ParameterSpace

    Raises
    ------
    ConfigError
        With the key (``parameters.<name>.<field>``) and what is allowed.
    """
    if isinstance(parameters, Mapping):
        items = []
        for name, table in parameters.items():
            if not isinstance(table, Mapping):
                raise ConfigError("each parameter must be a table with path, distribution, "
                                  "units and the distribution's keys", key=f"parameters.{name}")
            items.append({"name": name, **table})
    elif isinstance(parameters, Sequence) and not isinstance(parameters, str):
        items = [dict(t) for t in parameters]
    else:
        raise ConfigError("must be a table of parameter tables", key="parameters")
    params = []
    for table in items:
        name = str(table.get("name", ""))
        key = f"parameters.{name}"
        if "distribution" not in table:
            allowed = ", ".join(DISTRIBUTIONS)
            raise ConfigError(f"distribution is missing (allowed: {allowed})", key=key)
        kind = ALIASES.get(table["distribution"], table["distribution"])
        if kind not in DISTRIBUTIONS:
            allowed = ", ".join(repr(d) for d in DISTRIBUTIONS)
            raise ConfigError(f"distribution must be one of {allowed}, got {kind!r}",
                              key=f"{key}.distribution")
        allowed_keys = set(DISTRIBUTIONS[kind]) | _OPTIONAL_KEYS
        if kind == "lognormal":
            allowed_keys |= set(LOGNORMAL_ALTERNATIVES)
        # unknown keys first: a misspelled 'medain' is named, not reported as a missing median
        for k in table:
            if k not in allowed_keys:
                close = difflib.get_close_matches(str(k), sorted(allowed_keys), n=1)
                hint = f"; did you mean {close[0]!r}?" if close else ";"
                raise ConfigError(f"unknown key {k!r} for a {kind} distribution{hint} allowed: "
                                  f"{', '.join(sorted(allowed_keys))}", key=f"{key}.{k}")
        if kind == "lognormal":
            table = _lognormal_settings(key, dict(table))
        settings = tuple((k, table[k]) for k in DISTRIBUTIONS[kind] if k in table)
        nominal = table.get("nominal")
        if nominal is not None:
            nominal = _finite(f"{key}.nominal", "nominal", nominal)
        inert = table.get("inert", False)
        if not isinstance(inert, bool):
            raise ConfigError(f"inert must be true or false, got {inert!r}", key=f"{key}.inert")
        if inert and "path" in table:
            raise ConfigError(f"an inert parameter reaches no model value: remove path "
                              f"(got {table['path']!r}) or inert", key=f"{key}.inert")
        params.append(Parameter(name=name, path="" if inert else str(table.get("path", name)),
                                distribution=kind, settings=settings,
                                units=str(table.get("units", "1")), nominal=nominal,
                                inert=inert))
    matrix = None
    if correlation:
        names = list(correlation.get("parameters", []))
        uncertain = [p.name for p in params if not p.is_fixed]
        if sorted(names) != sorted(uncertain):
            raise ConfigError(f"parameters must list every uncertain parameter {uncertain}, "
                              f"got {names}", key="correlation.parameters")
        try:
            r = np.asarray(correlation.get("matrix"), dtype=float)
        except (TypeError, ValueError):
            raise ConfigError("matrix must be a square array of numbers",
                              key="correlation.matrix") from None
        if r.shape != (len(names), len(names)):
            raise ConfigError(f"matrix must be {len(names)}x{len(names)}, got shape {r.shape}",
                              key="correlation.matrix")
        order = [names.index(n) for n in uncertain]
        r = r[np.ix_(order, order)]
        matrix = tuple(tuple(float(v) for v in row) for row in r)
    return ParameterSpace(parameters=tuple(params), correlation=matrix)
