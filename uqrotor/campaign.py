"""Campaigns: TOML config -> parameters -> design -> runner -> checkpointed store -> statistics.

This module is the only glue between the generic UQ layer (:mod:`uqrotor.uq`, which sees a model
only through ``evaluate(params, rng)``) and the physics. A campaign config looks like::

    [campaign]
    name = "short_bearing_mc"
    seed = 20261215                 # entropy of the root SeedSequence
    output = "short_bearing_mc.nc"  # relative to the config file
    chunk_size = 64                 # samples per checkpoint file
    sample_timeout = 600.0          # s per sample, overrun = status 3 (optional)
    workers = 1                     # local processes (CLI --workers overrides)
    scheduler = ""                  # Dask scheduler address (CLI --scheduler overrides)

    [model]
    name = "short_bearing"          # a registered model (see MODELS / register_model)
    [model.config]                  # the model's deterministic config (defaults filled in)
    speed = 314.16

    [parameters.clearance]          # one table per input; see uqrotor.uq.parameters
    path = "clearance"              # dotted path into [model.config]
    distribution = "uniform"
    low = 8.0e-5
    high = 1.2e-4
    units = "m"

    [correlation]                   # optional Gaussian copula
    parameters = ["clearance", "viscosity"]
    matrix = [[1.0, 0.3], [0.3, 1.0]]

    [design]
    method = "sobol"                # mc, lhs, sobol, halton, saltelli, morris, quadrature, ...
    samples = 256                   # or order = 4 for quadrature / sparse_grid

    [statistics]
    quantiles = [0.05, 0.5, 0.95]
    deterministic = true            # also run the model once at the nominal values

    [pce]                           # optional polynomial chaos + Sobol from its coefficients
    method = "lars"                 # least_squares, lars, omp, quadrature
    max_order = 8                   # (order = p for least_squares / quadrature)
    qois = ["eccentricity_ratio"]   # default: every scalar QoI
    convergence = false             # true: also refit on the first N runs (indices vs N)

Every check runs in :func:`load_campaign` before any sample: unknown sections, keys or
parameter paths, distribution parameters out of range (including supports that reach a
quantity the model needs positive), fewer samples than the PCE needs, an unwritable output path.
Each error is a :class:`uqrotor.errors.ConfigError` naming the file and the key.

Models are looked up by name in a registry. ``"ishigami"``, ``"sobol_g"`` (analytic,
:mod:`uqrotor.uq.benchmark_functions`) and ``"short_bearing"`` (Ocvirk closed forms and Lund's
rigid-rotor criterion) are built in; rotor/bearing models are added with::

    register_model("rotor_stability", factory, defaults={...}, positive={"bearing.clearance"})

where ``factory(config: dict) -> Model`` receives the merged model config once and returns an
object whose ``evaluate(overrides, rng)`` gets ``{path: value}`` for every parameter (apply them
with :func:`apply_overrides`) and returns ``{qoi: float or array}``; an ``outputs`` attribute
(``{qoi: OutputSpec}``) gives units and long names. Raise ``ConvergenceError``,
``ContactError`` or ``TimeoutError`` for a failed sample; the campaign records it and goes on.
"""

from __future__ import annotations

import copy
import math
import os
import tempfile
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from uqrotor.errors import ConfigError, ContactError, ConvergenceError, InvalidInputError
from uqrotor.storage.netcdf import ChunkStore, write_dataset
from uqrotor.storage.provenance import provenance_attrs
from uqrotor.storage.schema import validate_dataset
from uqrotor.uq.benchmark_functions import SOBOL_G_A, IshigamiModel, SobolGModel
from uqrotor.uq.config_paths import apply_overrides, get_path, is_number, numeric_paths
from uqrotor.uq.designs import DESIGN_METHODS, Design, create_design
from uqrotor.uq.parameters import ParameterSpace, parse_parameter_space
from uqrotor.uq.polynomial_chaos import PCE_METHODS, basis_size, fit_pce
from uqrotor.uq.runner import OutputSpec, run_samples, sample_rng
from uqrotor.uq.sensitivity import morris_screening, sobol_indices

__all__ = ["MODELS", "ModelEntry", "Campaign", "register_model", "load_campaign",
           "run_campaign", "campaign_statistics", "apply_overrides", "get_path",
           "ShortBearingModel", "IshigamiModel", "SobolGModel"]

GRAVITY = 9.80665  # m/s^2, standard gravity (same constant as physics.bearing.coefficients)


# ---------------------------------------------------------------------------------------------
# model registry
# ---------------------------------------------------------------------------------------------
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
PLUGIN_MODULES = ("uqrotor.rotor_model", "uqrotor.onset_model", "uqrotor.bearing_model")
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

    Modules listed in :data:`PLUGIN_MODULES` (``uqrotor.rotor_model``, which registers
    ``"rotor"``) are imported the first time a config names a model not registered yet.
    """
    if not isinstance(name, str) or not name.isidentifier():
        raise InvalidInputError(f"name must be an identifier, got {name!r}")
    if name in MODELS and not replace:
        raise InvalidInputError(f"name must not be registered already (pass replace=True), "
                                f"got {name!r}")
    MODELS[name] = ModelEntry(factory, copy.deepcopy(dict(defaults)), frozenset(positive),
                              description)


def _short_bearing_dimensionless(eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Ocvirk K c/W and B c Omega/W in Lund's frame (x_L along the load) (closed_forms.md)."""
    e2 = eps * eps
    pi2 = math.pi**2
    h0 = (pi2 * (1 - e2) + 16 * e2) ** -1.5
    s = math.sqrt(1 - e2)
    a_uu = 4 * h0 * (pi2 * (2 - e2) + 16 * e2)
    a_uv = h0 * math.pi * (pi2 * (1 - e2) ** 2 - 16 * e2**2) / (eps * s)
    a_vu = -h0 * math.pi * (pi2 * (1 - e2) * (1 + 2 * e2) + 32 * e2 * (1 + e2)) / (eps * s)
    a_vv = 4 * h0 * (pi2 * (1 + 2 * e2) + 32 * e2 * (1 + e2) / (1 - e2))
    b_uu = 2 * math.pi * h0 * s * (pi2 * (1 + 2 * e2) - 16 * e2) / eps
    b_uv = -8 * h0 * (pi2 * (1 + 2 * e2) - 16 * e2)
    b_vv = 2 * math.pi * h0 * (pi2 * (1 - e2) ** 2 + 48 * e2) / (eps * s)
    # Lund x_L = v (load direction), y_L = u: K_L = [[a_vv, a_vu], [a_uv, a_uu]]
    return (np.array([[a_vv, a_vu], [a_uv, a_uu]]), np.array([[b_vv, b_uv], [b_uv, b_uu]]))


class ShortBearingModel:
    """Rigid rotor of weight ``load`` on one short (Ocvirk, pi-film) bearing, closed forms.

    Config (SI): ``radius``, ``length``, ``clearance`` (m), ``viscosity`` (Pa s), ``load``
    (N, downward), ``speed`` (rad/s). QoIs at ``speed``: eccentricity ratio, attitude angle,
    minimum film thickness, Sommerfeld number ``S = mu N L D (R/c)^2 / W``; Lund's threshold
    ``omega_s`` of that operating point (journal mass ``W/g``), the whirl frequency ratio, and the
    onset speed where the running speed meets the threshold (``omega = omega_s(eps(omega))``,
    Brent's method), with ``stability_margin = onset / speed`` (> 1: stable).
    A speed range without a crossing is a recorded failure (status 1).
    """

    outputs = {
        "eccentricity_ratio": OutputSpec("1", "eccentricity ratio"),
        "attitude_angle": OutputSpec("rad", "attitude angle"),
        "min_film_thickness": OutputSpec("m", "minimum film thickness"),
        "sommerfeld_number": OutputSpec("1", "Sommerfeld number"),
        "threshold_speed": OutputSpec("rad/s", "Lund threshold speed at the operating point"),
        "whirl_frequency_ratio": OutputSpec("1", "whirl frequency ratio"),
        "onset_speed": OutputSpec("rad/s", "linear stability onset speed"),
        "stability_margin": OutputSpec("1", "onset speed / running speed"),
    }

    def __init__(self, config: dict):
        self.config = config

    @staticmethod
    def _point(c: dict, speed: float):
        from uqrotor.kernels.short_bearing import short_bearing_equilibrium
        from uqrotor.physics.bearing.coefficients import lund_stability

        eps, att, _, _, it, res = short_bearing_equilibrium(
            c["load"], speed, c["radius"], c["length"], c["clearance"], c["viscosity"])
        if not res <= 1e-12:
            raise ConvergenceError(f"short-bearing equilibrium bisection did not converge "
                                   f"(bracket {res:g} after {it} iterations)", iterations=it,
                                   residual=res)
        if not 0.0 < eps < 1.0:
            raise ContactError(f"eccentricity ratio {eps:g} is outside (0, 1)")
        k, b = _short_bearing_dimensionless(eps)
        coef = {f"K{n}": float(k.flat[i]) for i, n in enumerate(("xx", "xy", "yx", "yy"))}
        coef.update({f"B{n}": float(b.flat[i]) for i, n in enumerate(("xx", "xy", "yx", "yy"))})
        return eps, att, lund_stability(coef, c["clearance"], gravity=GRAVITY)

    def evaluate(self, overrides: Mapping[str, float], rng: np.random.Generator) -> dict:
        """QoIs of one sample (see the class docstring)."""
        from scipy.optimize import brentq

        c = apply_overrides(self.config, overrides)
        for key in ("radius", "length", "clearance", "viscosity", "load", "speed"):
            if not c[key] > 0:
                raise InvalidInputError(f"{key} must be > 0, got {c[key]}")
        speed = c["speed"]
        eps, att, lund = self._point(c, speed)

        lo, hi = speed * 1e-3, speed * 1e3

        def gap(w: float) -> float:
            # stable at every speed (gamma^2 <= 0) is "far below the threshold"
            return w - min(self._point(c, w)[2].threshold_speed, 10.0 * hi)

        if not gap(lo) < 0 < gap(hi):
            raise ConvergenceError(f"no stability onset between {lo:.3g} and {hi:.3g} rad/s")
        onset, info = brentq(gap, lo, hi, xtol=1e-10 * speed, rtol=1e-12, full_output=True)
        if not info.converged:
            raise ConvergenceError("onset-speed root search did not converge",
                                   iterations=info.iterations)
        d = 2 * c["radius"]
        sommerfeld = (c["viscosity"] * speed / (2 * math.pi) * c["length"] * d
                      * (c["radius"] / c["clearance"]) ** 2 / c["load"])
        return {"eccentricity_ratio": eps, "attitude_angle": att,
                "min_film_thickness": c["clearance"] * (1 - eps),
                "sommerfeld_number": sommerfeld, "threshold_speed": lund.threshold_speed,
                "whirl_frequency_ratio": lund.whirl_frequency_ratio, "onset_speed": onset,
                "stability_margin": onset / speed}


register_model("ishigami", IshigamiModel, defaults={"a": 7.0, "b": 0.1, "x1": 0.0, "x2": 0.0,
                                                     "x3": 0.0},
               description="Ishigami function (analytic Sobol indices)")
register_model("sobol_g", SobolGModel,
               defaults={"a": list(SOBOL_G_A), **{f"x{i + 1}": 0.5 for i in range(8)}},
               description="Sobol' G function (analytic Sobol indices)")
register_model("short_bearing", ShortBearingModel,
               defaults={"radius": 0.05, "length": 0.03, "clearance": 1.0e-4,
                         "viscosity": 0.03, "load": 2000.0, "speed": 314.159},
               positive={"radius", "length", "clearance", "viscosity", "load", "speed"},
               description="rigid rotor on a short (Ocvirk) bearing: eccentricity, Lund "
                           "threshold and onset speed in closed form")


# ---------------------------------------------------------------------------------------------
# config -> Campaign
# ---------------------------------------------------------------------------------------------
_SECTIONS = {
    "campaign": {"name", "seed", "output", "chunk_size", "workers", "scheduler",
                 "description", "sample_timeout"},
    "model": {"name", "config"},
    "parameters": None,
    "correlation": {"parameters", "matrix"},
    "design": {"method", "samples", "order", "rule", "morris_levels"},
    "statistics": {"quantiles", "convergence_points", "deterministic"},
    "pce": {"method", "order", "max_order", "q_norm", "qois", "selection", "convergence"},
    "sensitivity": {"n_bootstrap", "confidence"},
}


class _PathModel:
    """Adapter: runner params by parameter name -> model overrides by config path."""

    def __init__(self, inner: Any, paths: Mapping[str, str]):
        self.inner = inner
        self.paths = dict(paths)
        self.outputs = getattr(inner, "outputs", None)

    def evaluate(self, params: Mapping[str, float], rng: np.random.Generator) -> dict:
        return self.inner.evaluate({self.paths[k]: v for k, v in params.items()}, rng)


@dataclass
class Campaign:
    """A validated campaign, ready to run (from :func:`load_campaign`).

    Attributes
    ----------
    name : str
    config_text : str
        The config exactly as read (stored in the dataset's provenance).
    file : str or None
        Config path (for error messages); relative paths of the config resolve from its folder.
    seed : int
        Root ``SeedSequence`` entropy.
    space : ParameterSpace
    design : Design
    model_name : str
    model_config : dict
        Merged model config (defaults + ``[model.config]``).
    output : pathlib.Path
        Final netCDF file; checkpoint chunks go to ``<output>.chunks/``.
    chunk_size, workers : int
    scheduler : str or None
    quantiles : tuple of float
    pce : dict or None
        Validated ``[pce]`` table.
    sensitivity : dict
        ``[sensitivity]`` options (bootstrap of the Saltelli estimator).
    """

    name: str
    config_text: str
    file: str | None
    seed: int
    space: ParameterSpace
    design: Design
    model_name: str
    model_config: dict
    output: Path
    chunk_size: int = 64
    sample_timeout: float | None = None
    workers: int = 1
    scheduler: str | None = None
    quantiles: tuple[float, ...] = (0.05, 0.5, 0.95)
    convergence_points: int = 12
    deterministic: bool = True
    pce: dict | None = None
    sensitivity: dict = field(default_factory=dict)

    @property
    def chunk_dir(self) -> Path:
        """Checkpoint folder of the campaign."""
        return self.output.with_name(self.output.name + ".chunks")

    def build_model(self) -> _PathModel:
        """The registered model wrapped to receive parameters by name."""
        inner = MODELS[self.model_name].factory(copy.deepcopy(self.model_config))
        return _PathModel(inner, {p.name: p.path for p in self.space.parameters})

    def inputs(self) -> dict[str, np.ndarray]:
        """``{name: (n,) values}`` of every parameter at the design points."""
        return self.space.table(self.design.physical)


def _err(msg: str, file, key) -> ConfigError:
    return ConfigError(msg, file=file, key=key)


def _get_int(table: Mapping, key: str, default: int | None, minimum: int, file, prefix: str):
    v = table.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
        raise _err(f"{key} must be an integer >= {minimum}, got {v!r}", file, f"{prefix}.{key}")
    return v


def _check_writable(output: Path, file) -> None:
    parent = output.parent
    probe = parent
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    writable = probe.is_dir()
    if writable:  # a real write: os.access says yes to root on read-only mounts
        try:
            with tempfile.TemporaryFile(dir=probe):
                pass
        except OSError:
            writable = False
    if not writable:
        raise _err(f"output must be a path in a writable folder, got {str(output)!r} "
                   f"({str(probe)!r} is not a writable folder)", file, "campaign.output")
    if output.exists() and (output.is_dir() or not os.access(output, os.W_OK)):
        raise _err(f"output must be a writable file path, got {str(output)!r}", file,
                   "campaign.output")


def _support_low(p) -> float:
    """Lower end of a parameter's support (lognormal: 0 excluded, so reported as tiny)."""
    v = p.value
    if p.distribution == "fixed":
        return v["value"]
    if p.distribution == "normal":
        return -math.inf
    if p.distribution == "lognormal":
        return math.ulp(0.0)
    return v["low"]


def _min_pce_samples(pce: dict, d: int) -> tuple[int, str]:
    """Smallest number of successful runs a PCE fit needs, with the reason."""
    if pce["method"] == "least_squares":
        p = basis_size(d, pce["order"], pce["q_norm"])
        return p, f"the basis size of a degree-{pce['order']} PCE in {d} parameters"
    return 2 * (d + 1), f"2 (d + 1) for a sparse {pce['method']} PCE in {d} parameters"


def load_campaign(source: str | os.PathLike | Mapping[str, Any], *, output: str | None = None,
                  workers: int | None = None, scheduler: str | None = None,
                  base_dir: str | os.PathLike | None = None) -> Campaign:
    """Read and validate a campaign config; nothing runs.

    Parameters
    ----------
    source : path-like or mapping
        A TOML file, or the already parsed tables (then ``config_text`` is their repr).
    output : str, optional
        Overrides ``[campaign] output`` (CLI ``--out``).
    workers : int, optional
        Overrides ``[campaign] workers`` (CLI ``--workers``).
    scheduler : str, optional
        Overrides ``[campaign] scheduler`` (CLI ``--scheduler``).
    base_dir : path-like, optional
        Folder relative paths resolve from (default: the config's folder, else the cwd).

    Returns
    -------
    Campaign

    Raises
    ------
    ConfigError
        Naming the file and key of the first problem found.
    """
    file = None
    if isinstance(source, Mapping):
        cfg = copy.deepcopy(dict(source))
        text = repr(cfg)
        base = Path(base_dir) if base_dir is not None else Path.cwd()
    else:
        path = Path(source)
        file = str(path)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise ConfigError(f"config file could not be read: {exc.strerror}", file=file
                              ) from None
        try:
            cfg = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"invalid TOML: {exc}", file=file) from None
        base = Path(base_dir) if base_dir is not None else path.resolve().parent
    for section, table in cfg.items():
        if section not in _SECTIONS:
            raise _err(f"unknown section; allowed: {', '.join(_SECTIONS)}", file, section)
        if not isinstance(table, Mapping):
            raise _err("must be a table", file, section)
        allowed = _SECTIONS[section]
        if allowed is not None:
            for k in table:
                if k not in allowed:
                    raise _err(f"unknown key; allowed: {', '.join(sorted(allowed))}", file,
                               f"{section}.{k}")
    for section in ("model", "parameters", "design"):
        if section not in cfg:
            raise _err("section is required", file, section)
    camp = cfg.get("campaign", {})
    name = str(camp.get("name", Path(file).stem if file else "campaign"))
    seed = _get_int(camp, "seed", 0, 0, file, "campaign")
    chunk_size = _get_int(camp, "chunk_size", 64, 1, file, "campaign")
    timeout = camp.get("sample_timeout")
    if timeout is not None and not (is_number(timeout) and timeout > 0):
        raise _err(f"sample_timeout must be a number > 0 s, got {timeout!r}", file,
                   "campaign.sample_timeout")
    n_workers = workers if workers is not None else camp.get("workers", 1)
    if isinstance(n_workers, bool) or not isinstance(n_workers, int) or n_workers < 1:
        raise _err(f"workers must be an integer >= 1, got {n_workers!r}", file,
                   "campaign.workers")
    sched = scheduler if scheduler is not None else (camp.get("scheduler") or None)
    if sched is not None and not isinstance(sched, str):
        raise _err(f"scheduler must be an address string, got {sched!r}", file,
                   "campaign.scheduler")
    out = Path(output if output is not None else camp.get("output", f"{name}.nc"))
    if not out.is_absolute():
        out = (Path.cwd() if output is not None else base) / out
    if out.suffix != ".nc":
        raise _err(f"output must end in .nc, got {str(out)!r}", file, "campaign.output")
    _check_writable(out, file)

    model = cfg["model"]
    model_name = model.get("name")
    if model_name not in MODELS:
        _load_plugins()
    if model_name not in MODELS:
        raise _err(f"name must be one of {', '.join(repr(m) for m in MODELS)}, got "
                   f"{model_name!r}", file, "model.name")
    entry = MODELS[model_name]
    user = model.get("config", {})
    if not isinstance(user, Mapping):
        raise _err("must be a table", file, "model.config")
    model_config = copy.deepcopy(dict(entry.defaults))
    for k, v in user.items():
        if k not in model_config:
            raise _err(f"unknown key for model {model_name!r}; allowed: "
                       f"{', '.join(sorted(model_config))}", file, f"model.config.{k}")
        model_config[k] = v

    try:
        space = parse_parameter_space(cfg["parameters"], cfg.get("correlation"))
    except ConfigError as exc:
        raise ConfigError(str(exc), file=file) from None
    allowed_paths = numeric_paths(model_config)
    for p in space.parameters:
        found = get_path(model_config, p.path)
        if not found or not all(is_number(v) for v in found):
            shown = ", ".join(allowed_paths[:20]) + (", ..." if len(allowed_paths) > 20 else "")
            raise _err(f"path must reach numbers of the {model_name!r} model config, got "
                       f"{p.path!r}; allowed: {shown}", file, f"parameters.{p.name}.path")
        if any(p.path == q or p.path.split(".")[-1] == q.split(".")[-1]
               for q in entry.positive):
            low = _support_low(p)
            if not low > 0:
                raise _err(f"{p.distribution} distribution must keep {p.path!r} > 0 (its "
                           f"support starts at {low:g}); use truncated_normal, lognormal, "
                           "uniform or beta with low > 0", file, f"parameters.{p.name}")

    des = cfg["design"]
    method = des.get("method", "mc")
    if method not in DESIGN_METHODS:
        raise _err(f"method must be one of {', '.join(repr(m) for m in DESIGN_METHODS)}, got "
                   f"{method!r}", file, "design.method")
    quad = method in ("quadrature", "sparse_grid")
    if quad:
        order = _get_int(des, "order", None, 0, file, "design")
        n_samples = 0
    else:
        n_samples = _get_int(des, "samples", None, 2 if method != "morris" else 1, file,
                             "design")
        order = None
    try:
        design = create_design(space, method, n_samples, seed=seed, order=order,
                               rule=str(des.get("rule", "gaussian")),
                               morris_levels=des.get("morris_levels", 4))
    except InvalidInputError as exc:
        raise _err(str(exc), file, "design") from None

    stats = cfg.get("statistics", {})
    qs = stats.get("quantiles", [0.05, 0.5, 0.95])
    if (not isinstance(qs, list) or not qs
            or not all(is_number(q) and 0.0 < q < 1.0 for q in qs)):
        raise _err(f"quantiles must be a list of numbers in (0, 1), got {qs!r}", file,
                   "statistics.quantiles")
    conv = _get_int(stats, "convergence_points", 12, 2, file, "statistics")
    deterministic = stats.get("deterministic", True)
    if not isinstance(deterministic, bool):
        raise _err(f"deterministic must be true or false, got {deterministic!r}", file,
                   "statistics.deterministic")

    pce = None
    if "pce" in cfg:
        t = cfg["pce"]
        pm = t.get("method", "quadrature" if quad else "lars")
        if pm not in PCE_METHODS:
            raise _err(f"method must be one of {', '.join(repr(m) for m in PCE_METHODS)}, "
                       f"got {pm!r}", file, "pce.method")
        if (pm == "quadrature") != quad:
            raise _err(f"method 'quadrature' needs design.method 'quadrature' or "
                       f"'sparse_grid' (and those need it), got pce.method {pm!r} with design "
                       f"{method!r}", file, "pce.method")
        pce = {"method": pm, "q_norm": t.get("q_norm", 1.0), "selection": t.get("selection"),
               "max_order": _get_int(t, "max_order", 8, 1, file, "pce"),
               "order": t.get("order", design.order if quad else None),
               "qois": t.get("qois"), "convergence": t.get("convergence", False)}
        if not isinstance(pce["convergence"], bool):
            raise _err(f"convergence must be true or false, got {pce['convergence']!r}", file,
                       "pce.convergence")
        if pm in ("least_squares", "quadrature"):
            pce["order"] = _get_int({"order": pce["order"]}, "order", None, 0, file, "pce")
        elif pce["order"] is not None:
            pce["order"] = _get_int(t, "order", None, 1, file, "pce")
        if not (is_number(pce["q_norm"]) and 0 < pce["q_norm"] <= 1):
            raise _err(f"q_norm must be a number in (0, 1], got {pce['q_norm']!r}", file,
                       "pce.q_norm")
        if pce["selection"] not in (None, "loo", "cv"):
            raise _err(f"selection must be one of 'loo', 'cv', got {pce['selection']!r}",
                       file, "pce.selection")
        if not quad:
            need, why = _min_pce_samples(pce, space.dimension)
            if design.size < need:
                raise _err(f"samples must be >= {need} ({why}), got {design.size}", file,
                           "design.samples")
        probe = MODELS[model_name].factory(copy.deepcopy(model_config))
        known = list(getattr(probe, "outputs", None) or {})
        if pce["qois"] is not None:
            if not isinstance(pce["qois"], list) or not all(isinstance(q, str)
                                                            for q in pce["qois"]):
                raise _err(f"qois must be a list of QoI names, got {pce['qois']!r}", file,
                           "pce.qois")
            for q in pce["qois"]:
                if known and q not in known:
                    raise _err(f"qois must name outputs of model {model_name!r} "
                               f"({', '.join(known)}), got {q!r}", file, "pce.qois")
    sens = dict(cfg.get("sensitivity", {}))
    if sens:
        nb = _get_int(sens, "n_bootstrap", 200, 2, file, "sensitivity")
        cl = sens.get("confidence", 0.95)
        if not (is_number(cl) and 0 < cl < 1):
            raise _err(f"confidence must be a number in (0, 1), got {cl!r}", file,
                       "sensitivity.confidence")
        sens = {"n_bootstrap": nb, "confidence": float(cl)}
    return Campaign(name=name, config_text=text, file=file, seed=seed, space=space,
                    design=design, model_name=model_name, model_config=model_config,
                    output=out, chunk_size=chunk_size, sample_timeout=timeout,
                    workers=n_workers, scheduler=sched,
                    quantiles=tuple(float(q) for q in qs), convergence_points=conv,
                    deterministic=deterministic, pce=pce,
                    sensitivity=sens)


# ---------------------------------------------------------------------------------------------
# statistics
# ---------------------------------------------------------------------------------------------
def _scalar_qois(ds: xr.Dataset) -> list[str]:
    return [str(n) for n, v in ds.data_vars.items()
            if v.dims == ("sample",) and not str(n).startswith("input_")
            and n not in ("status", "message") and np.issubdtype(v.dtype, np.floating)]


def _convergence_grid(n: int, points: int) -> np.ndarray:
    lo = min(8, n)
    grid = np.unique(np.round(np.geomspace(lo, n, points)).astype(np.int64))
    return grid


def campaign_statistics(ds: xr.Dataset, campaign: Campaign) -> xr.Dataset:
    """Add statistics, convergence against N, PCE and Sobol indices to a campaign dataset.

    Added variables (over ``qoi``; failed samples are excluded, ``n_ok`` says how many
    remain): ``mean``, ``std``, ``quantile_value`` (``qoi, quantile``), ``deterministic`` (the
    model at the nominal parameters), ``convergence_mean``, ``convergence_std``,
    ``convergence_mean_halfwidth`` (``qoi, n_runs``; the first N successful samples in
    design order, 95 % normal half-width ``1.96 std / sqrt(N)``); with ``[pce]``: ``pce_mean``,
    ``pce_std``, ``pce_loo_error``, ``pce_quantile_value``, ``pce_order``, ``pce_terms`` and
    ``sensitivity_first``, ``sensitivity_total`` (``qoi, parameter``) from the coefficients;
    with a ``saltelli`` design the sensitivity variables come from SALib with
    ``_ci_low``/``_ci_high``; with ``[pce] convergence = true`` also
    ``convergence_sensitivity_first``/``_total`` (``qoi, n_runs, parameter``, PCE refitted on
    the first N runs, NaN below the PCE's minimum); with a ``morris`` design
    ``morris_mu_star``, ``morris_sigma``, ``morris_mu_star_ci``.
    Quadrature designs use the quadrature weights for ``mean``/``std``.
    """
    qois = _scalar_qois(ds)
    ok = ds["status"].values == 0
    names = list(campaign.space.uncertain)
    qarr = np.array(qois, dtype=object)
    probs = np.array(campaign.quantiles)
    mean, std, n_ok = np.full(len(qois), np.nan), np.full(len(qois), np.nan), np.zeros(
        len(qois), dtype=np.int64)
    qv = np.full((len(qois), probs.size), np.nan)
    grid = _convergence_grid(max(int(ok.sum()), 1), campaign.convergence_points)
    cmean = np.full((len(qois), grid.size), np.nan)
    cstd = np.full_like(cmean, np.nan)
    weights = campaign.design.weights
    for k, q in enumerate(qois):
        y = ds[q].values
        good = ok & np.isfinite(y)
        n_ok[k] = int(good.sum())
        if not n_ok[k]:
            continue
        yg = y[good]
        if weights is not None:
            w = weights[good] / weights[good].sum()
            mean[k] = float(np.sum(w * yg))
            std[k] = float(np.sqrt(max(np.sum(w * yg**2) - mean[k] ** 2, 0.0)))
        else:
            mean[k] = float(yg.mean())
            std[k] = float(yg.std(ddof=1)) if yg.size > 1 else 0.0
        qv[k] = np.quantile(yg, probs)
        for j, m in enumerate(grid):
            if m <= yg.size:
                cmean[k, j] = yg[:m].mean()
                cstd[k, j] = yg[:m].std(ddof=1) if m > 1 else 0.0
    # deterministic value at the nominal parameters (own stream, outside the sample keys)
    det = np.full(len(qois), np.nan)
    if campaign.deterministic:
        try:
            nominal = campaign.build_model().evaluate(campaign.space.nominal(),
                                                      sample_rng(campaign.seed, 2**32 - 2))
            for k, q in enumerate(qois):
                if q in nominal and np.ndim(nominal[q]) == 0:
                    det[k] = float(nominal[q])
        except Exception:  # noqa: BLE001 - a failed nominal run leaves NaN (report: n/a)
            pass
    unit = {q: ds[q].attrs.get("units", "1") for q in qois}
    out = ds.assign_coords(qoi=("qoi", qarr), quantile=("quantile", probs, {
        "units": "1", "long_name": "probability level"}), n_runs=("n_runs", grid, {
            "units": "1", "long_name": "number of model runs"}))
    if names:
        out = out.assign_coords(parameter=("parameter", np.array(names, dtype=object)))

    def var(dims, data, long_name, units="mixed: see the QoI"):
        return (dims, data, {"units": units, "long_name": long_name})

    out["n_ok"] = var(("qoi",), n_ok, "successful samples used", "1")
    out["mean"] = var(("qoi",), mean, "sample mean")
    out["std"] = var(("qoi",), std, "sample standard deviation")
    out["quantile_value"] = var(("qoi", "quantile"), qv, "empirical quantile")
    out["deterministic"] = var(("qoi",), det, "model at the nominal parameters")
    out["convergence_mean"] = var(("qoi", "n_runs"), cmean, "mean of the first N runs")
    out["convergence_std"] = var(("qoi", "n_runs"), cstd, "std of the first N runs")
    out["convergence_mean_halfwidth"] = var(("qoi", "n_runs"),
                                            1.96 * cstd / np.sqrt(grid)[None, :],
                                            "95 % half-width of the mean of the first N runs")
    out["qoi_units"] = var(("qoi",), np.array([unit[q] for q in qois], dtype=object),
                           "units of each QoI", "-")
    out.attrs["design_method"] = campaign.design.method
    out.attrs["model_name"] = campaign.model_name
    out.attrs["campaign_name"] = campaign.name
    out.attrs["sensitivity_method"] = "none"
    d = len(names)
    s1 = np.full((len(qois), d), np.nan)
    st = np.full_like(s1, np.nan)
    lo1, hi1, lot, hit = (np.full_like(s1, np.nan) for _ in range(4))
    if campaign.pce is not None and d:
        pce_qois = campaign.pce["qois"] or qois
        pm, ps, ploo = (np.full(len(qois), np.nan) for _ in range(3))
        pq = np.full((len(qois), probs.size), np.nan)
        # surrogate sampling stream: a key of length 2, never a sample's (i,)
        prng = np.random.default_rng(np.random.SeedSequence(campaign.seed,
                                                            spawn_key=(2**32 - 1, 1)))
        porder, pterms = np.full(len(qois), -1), np.zeros(len(qois), dtype=np.int64)
        cs1 = np.full((len(qois), grid.size, d), np.nan)
        cst = np.full_like(cs1, np.nan)
        x = np.stack([ds[f"input_{n}"].values for n in names])
        for k, q in enumerate(qois):
            if q not in pce_qois:
                continue
            y = ds[q].values
            good = ok & np.isfinite(y)
            if good.sum() < 2 or (campaign.design.weights is not None and not good.all()):
                continue  # quadrature needs every node
            try:
                fit = fit_pce(campaign.space.to_germ(x[:, good]), y[good],
                              campaign.space.germ(), method=campaign.pce["method"],
                              order=campaign.pce["order"], max_order=campaign.pce["max_order"],
                              q_norm=campaign.pce["q_norm"], weights=campaign.design.weights,
                              parameter_names=tuple(names), selection=campaign.pce["selection"])
            except InvalidInputError:
                continue
            pm[k], ps[k], ploo[k] = fit.mean, fit.std, fit.loo_error
            porder[k], pterms[k] = fit.order, fit.coefficients.size
            pq[k] = fit.quantiles(probs, prng, n_samples=100_000)
            s1[k], st[k] = fit.sobol_first(), fit.sobol_total()
            if campaign.pce["convergence"] and campaign.design.weights is None:
                need = _min_pce_samples(campaign.pce, d)[0]
                zg, yg = campaign.space.to_germ(x[:, good]), y[good]
                for j, m in enumerate(grid):
                    if m < need or m > yg.size:
                        continue
                    try:
                        sub = fit_pce(zg[:, :m], yg[:m], campaign.space.germ(),
                                      method=campaign.pce["method"],
                                      order=campaign.pce["order"],
                                      max_order=campaign.pce["max_order"],
                                      q_norm=campaign.pce["q_norm"],
                                      selection=campaign.pce["selection"])
                    except InvalidInputError:
                        continue
                    cs1[k, j], cst[k, j] = sub.sobol_first(), sub.sobol_total()
        out["pce_mean"] = var(("qoi",), pm, "PCE mean")
        out["pce_std"] = var(("qoi",), ps, "PCE standard deviation")
        out["pce_loo_error"] = var(("qoi",), ploo, "PCE relative leave-one-out error", "1")
        out["pce_quantile_value"] = var(("qoi", "quantile"), pq,
                                        "quantile of 1e5 PCE surrogate samples")
        out["pce_order"] = var(("qoi",), porder, "PCE degree (-1: no fit)", "1")
        out["pce_terms"] = var(("qoi",), pterms, "PCE retained terms", "1")
        if campaign.pce["convergence"]:
            dims3 = ("qoi", "n_runs", "parameter")
            out["convergence_sensitivity_first"] = var(
                dims3, cs1, "PCE first-order Sobol index from the first N runs", "1")
            out["convergence_sensitivity_total"] = var(
                dims3, cst, "PCE total Sobol index from the first N runs", "1")
        out.attrs["pce_method"] = campaign.pce["method"]
        out.attrs["sensitivity_method"] = "pce"
    if campaign.design.method == "saltelli" and d:
        for k, q in enumerate(qois):
            y = ds[q].values
            if not np.all(ok & np.isfinite(y)):
                continue  # the estimator needs every run of the design
            r = sobol_indices(campaign.space, campaign.design, y,
                              n_bootstrap=campaign.sensitivity.get("n_bootstrap", 200),
                              confidence=campaign.sensitivity.get("confidence", 0.95),
                              seed=campaign.seed)
            s1[k], st[k] = r.first, r.total
            lo1[k], hi1[k] = r.first_ci.T
            lot[k], hit[k] = r.total_ci.T
        out.attrs["sensitivity_method"] = "saltelli-jansen"
    if campaign.design.method == "morris" and d:
        mu = np.full((len(qois), d), np.nan)
        sg, ci = np.full_like(mu, np.nan), np.full_like(mu, np.nan)
        for k, q in enumerate(qois):
            y = ds[q].values
            if not np.all(ok & np.isfinite(y)):
                continue  # elementary effects need every run of a trajectory
            r = morris_screening(campaign.space, campaign.design, y,
                                 n_bootstrap=campaign.sensitivity.get("n_bootstrap", 200),
                                 confidence=campaign.sensitivity.get("confidence", 0.95),
                                 seed=campaign.seed)
            mu[k], sg[k], ci[k] = r.mu_star, r.sigma, r.mu_star_ci
        dims = ("qoi", "parameter")
        note = "QoI units per unit step of the input's probability (unit space)"
        out["morris_mu_star"] = var(dims, mu, "Morris mean absolute elementary effect", note)
        out["morris_sigma"] = var(dims, sg, "Morris elementary effect std", note)
        out["morris_mu_star_ci"] = var(dims, ci, "half-width of the mu* bootstrap interval",
                                       note)
    if out.attrs["sensitivity_method"] != "none":
        dims = ("qoi", "parameter")
        out["sensitivity_first"] = var(dims, s1, "first-order Sobol index", "1")
        out["sensitivity_total"] = var(dims, st, "total Sobol index", "1")
        for nm, arr in (("first_ci_low", lo1), ("first_ci_high", hi1), ("total_ci_low", lot),
                        ("total_ci_high", hit)):
            out[f"sensitivity_{nm}"] = var(dims, arr, f"Sobol index {nm.replace('_', ' ')}",
                                           "1")
    return out


# ---------------------------------------------------------------------------------------------
# run
# ---------------------------------------------------------------------------------------------
def run_campaign(campaign: Campaign | str | os.PathLike, *, resume: bool = False,
                 progress: bool = True, workers: int | None = None,
                 scheduler: Any = None, output: str | None = None,
                 keep_chunks: bool = False) -> xr.Dataset:
    """Run a campaign end to end and write its dataset.

    Parameters
    ----------
    campaign : Campaign or path-like
        A loaded campaign or a TOML file (validated first, before any sample runs).
    resume : bool
        Reuse the checkpoint chunks of an interrupted run (``<output>.chunks/``).
    progress : bool
        Show the progress bar.
    workers, scheduler, output
        Override the config (``scheduler`` may also be a ``distributed.Client``).
    keep_chunks : bool
        Keep the checkpoint folder after the final file is written.

    Returns
    -------
    xarray.Dataset
        The ``campaign/1`` dataset, also written to ``campaign.output`` (netCDF4, zlib).
    """
    if not isinstance(campaign, Campaign):
        campaign = load_campaign(campaign, output=output, workers=workers,
                                 scheduler=scheduler if isinstance(scheduler, str) else None)
    elif output is not None:
        campaign.output = Path(output)
    n_workers = workers if workers is not None else campaign.workers
    sched = scheduler if scheduler is not None else campaign.scheduler
    store = ChunkStore(campaign.chunk_dir)
    if not resume and store.completed_chunks():
        raise ConfigError(f"checkpoint folder {str(store.directory)!r} holds chunks of an "
                          "earlier run: resume it (--resume) or delete the folder",
                          file=campaign.file, key="campaign.output")
    attrs = {p.name: {"units": p.units, "long_name": f"{p.name} ({p.path})"}
             for p in campaign.space.parameters}
    model = campaign.build_model()
    ds = run_samples(model, campaign.inputs(), seed_entropy=campaign.seed, workers=n_workers,
                     scheduler=sched, store=store, chunk_size=campaign.chunk_size,
                     resume=resume, progress=progress, input_attrs=attrs,
                     sample_timeout=campaign.sample_timeout,
                     model_description=f"{campaign.model_name}:{sorted(campaign.model_config.items())}")
    ds = campaign_statistics(ds, campaign)
    ds.attrs.update(provenance_attrs(campaign.config_text, campaign.seed))
    validate_dataset(ds, "campaign")
    campaign.output.parent.mkdir(parents=True, exist_ok=True)
    write_dataset(ds, campaign.output)
    if not keep_chunks:
        store.clear()
        try:
            store.directory.rmdir()
        except OSError:
            pass
    return ds
