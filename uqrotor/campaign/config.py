"""Campaign TOML config -> validated :class:`Campaign` (see :mod:`uqrotor.campaign`)."""

from __future__ import annotations

import copy
import math
import os
import tempfile
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uqrotor.campaign.models import MODELS, _load_plugins
from uqrotor.errors import ConfigError, InvalidInputError
from uqrotor.uq.config_paths import get_path, is_number, numeric_paths
from uqrotor.uq.designs import DESIGN_METHODS, Design, create_design
from uqrotor.uq.parameters import ParameterSpace, parse_parameter_space
from uqrotor.uq.polynomial_chaos import PCE_METHODS, basis_size
from uqrotor.validation import check_keys, read_text_file

#: every section of a campaign config and its keys with their meaning (units); ``None``: the
#: section's tables are checked by their own parser ([parameters.<name>])
_SECTIONS: dict[str, dict[str, str] | None] = {
    "campaign": {"name": "campaign name", "seed": "root SeedSequence entropy, integer >= 0",
                 "output": "netCDF file, relative to the config", "chunk_size":
                 "samples per checkpoint file", "workers": "local processes",
                 "scheduler": "Dask scheduler (only with --trust-config-scheduler)",
                 "description": "free text", "sample_timeout": "wall-clock budget per sample "
                 "[s]"},
    "model": {"name": "registered model", "config": "the model's config table"},
    "parameters": None,
    "correlation": {"parameters": "names of the uncertain parameters", "matrix":
                    "Gaussian-copula correlation matrix [-]"},
    "design": {"method": "mc, lhs, sobol, halton, saltelli, morris, quadrature, sparse_grid",
               "samples": "runs (saltelli: base size N)", "order": "quadrature order",
               "rule": "chaospy quadrature rule", "morris_levels": "Morris grid levels",
               "replicates": "independent scramblings of a saltelli design"},
    "statistics": {"quantiles": "probability levels in (0, 1)", "convergence_points":
                   "points of the convergence curves", "deterministic":
                   "also run the nominal inputs"},
    "pce": {"method": "least_squares, lars, omp, quadrature", "order": "total degree",
            "max_order": "largest degree tried", "q_norm": "hyperbolic truncation in (0, 1]",
            "qois": "QoIs to expand", "selection": "loo or cv", "convergence":
            "refit on the first N runs"},
    "sensitivity": {"n_bootstrap": "bootstrap resamples", "confidence":
                    "interval level in (0, 1)"},
}


class _PathModel:
    """Adapter: runner params by parameter name -> model overrides by config path."""

    def __init__(self, inner: Any, paths: Mapping[str, str]):
        self.inner = inner
        self.paths = dict(paths)
        self.outputs = getattr(inner, "outputs", None)

    def evaluate(self, params: Mapping[str, float], rng: np.random.Generator) -> dict:
        return self.inner.evaluate({self.paths[k]: v for k, v in params.items()
                                    if k in self.paths}, rng)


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
        return _PathModel(inner, {p.name: p.path for p in self.space.parameters
                                  if not p.inert})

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


def _memory_bytes() -> int:
    """Physical memory of this machine, bytes (16 GiB where the OS does not say)."""
    try:
        return int(os.sysconf("SC_PHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return 16 * 2**30


def _fmt_bytes(b: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if b < 1024 or unit == "PiB":
            return f"{b:.3g} {unit}"
        b /= 1024
    return f"{b:.3g} PiB"  # pragma: no cover


def _check_design_fits(method: str, n_samples: int, order: int | None, d: int, n_qoi: int,
                       file) -> None:
    """Refuse a design whose arrays cannot fit in memory, before allocating them.

    A run holds about ``8 (5 d + 2 n_qoi + 16)`` bytes (unit and physical design points, the
    input table, the QoIs and status of its dataset, the sorting and merging copies); the
    design must fit in half of the physical memory.
    """
    if method in ("quadrature", "sparse_grid"):
        if method == "sparse_grid":
            return  # Smolyak grids grow far slower than the tensor rule
        runs, key, given = float(order + 1) ** d, "design.order", order
    else:
        factor = {"saltelli": d + 2, "morris": d + 1}.get(method, 1)
        runs, key, given = float(n_samples) * factor, "design.samples", n_samples
    per_run = 8.0 * (5 * d + 2 * max(n_qoi, 1) + 16)
    budget = 0.5 * _memory_bytes()
    if runs * per_run > budget:
        if key == "design.order":
            limit, what = max(int((budget / per_run) ** (1.0 / d)) - 1, 0), "order"
        else:
            limit, what = int(budget / per_run / (runs / given)), "samples"
        raise _err(f"{what} must be small enough for the design to fit in memory (at most "
                   f"about {limit:,} for this {method} design in {d} parameters), got "
                   f"{given:,}: {runs:.3g} runs need about {_fmt_bytes(runs * per_run)}, "
                   f"this machine has {_fmt_bytes(2 * budget)}", file, key)


def _model_error(exc: InvalidInputError, config: Mapping) -> tuple[str, str]:
    """(message, key) of a model's validation error: a message that starts with a config key
    (``"bearing_model must be ..."``, ``"onset.overlap must ..."``) points at that key."""
    msg = str(exc)
    name = msg.split(" ", 1)[0]
    if " " in msg and get_path(config, name):
        return msg.split(" ", 1)[1], f"model.config.{name}"
    return msg, "model.config"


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
                  base_dir: str | os.PathLike | None = None,
                  trust_config_scheduler: bool = False,
                  scheduler_option: str = "--scheduler") -> Campaign:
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
        Dask scheduler address (``tcp://host:port``) or ``local:N`` (a local cluster of N
        worker processes): CLI ``--scheduler`` or ``UQROTOR_SCHEDULER``.
    base_dir : path-like, optional
        Folder relative paths resolve from (default: the config's folder, else the cwd).
    trust_config_scheduler : bool
        Use ``[campaign] scheduler`` of the file (CLI ``--trust-config-scheduler``). Without
        it such a key is an error: the runner sends code to that address and unpickles what
        comes back, so a config from someone else must not choose it.
    scheduler_option : str
        Name of the option that gave ``scheduler`` (for messages).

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
        text = read_text_file(path, "campaign config")
        try:
            cfg = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"invalid TOML: {exc}", file=file) from None
        base = Path(base_dir) if base_dir is not None else path.resolve().parent
    check_keys(cfg, {k: "" for k in _SECTIONS}, file=file,
               what="section of a campaign config (unknown section)")
    for section, table in cfg.items():
        if not isinstance(table, Mapping):
            raise _err("must be a table", file, section)
        allowed = _SECTIONS[section]
        if allowed is not None:
            check_keys(table, allowed, file=file, path=section, what=f"[{section}] key")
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
    sched = scheduler
    if sched is None and camp.get("scheduler"):
        if not trust_config_scheduler:
            raise _err(f"scheduler is not taken from a config file unless you pass "
                       f"--trust-config-scheduler, got {camp['scheduler']!r}: uqrotor sends "
                       "code to, and unpickles results from, that address, so a config from "
                       "someone else could run code on your machine; give --scheduler ADDRESS "
                       "(or UQROTOR_SCHEDULER) yourself, or delete the key", file,
                       "campaign.scheduler")
        sched = camp["scheduler"]
        if not isinstance(sched, str):
            raise _err(f"scheduler must be an address string, got {sched!r}", file,
                       "campaign.scheduler")
    if sched is not None:
        from uqrotor.uq.runner import parse_scheduler

        try:
            parse_scheduler(sched, scheduler_option if scheduler is not None
                            else "[campaign] scheduler")
        except InvalidInputError as exc:
            if scheduler is not None:
                raise
            raise _err(str(exc), file, "campaign.scheduler") from None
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
    # every value checked, and the model built once, before any sample (README's promise)
    model_config: dict = {}
    try:
        model_config = entry.config(model_name, user)
        probe = entry.factory(copy.deepcopy(model_config))
    except ConfigError as exc:
        raise exc.with_file(file) from None
    except InvalidInputError as exc:
        raise _err(*_model_error(exc, model_config), file) from None

    try:
        space = parse_parameter_space(cfg["parameters"], cfg.get("correlation"))
    except ConfigError as exc:
        raise exc.with_file(file) from None
    allowed_paths = numeric_paths(model_config)
    for p in space.parameters:
        if p.inert:
            continue
        found = get_path(model_config, p.path)
        if not found or not all(is_number(v) for v in found):
            shown = ", ".join(allowed_paths[:20]) + (", ..." if len(allowed_paths) > 20 else "")
            head, leaf = p.path.split(".")[0], p.path.split(".")[-1]
            hint = (f" ({leaf!r} is the former spelling: give {entry.renamed[leaf]})"
                    if leaf in entry.renamed else "")
            empty = [k for k, v in model_config.items() if v in ({}, [])]
            if "." in p.path and (head not in model_config or head in empty):
                have = [k for k in model_config if k not in empty]
                hint += f" (no {head!r} in this config; it has {', '.join(have)})"
            rig = f" of rig {model_config['rig']!r}" if "rig" in model_config else ""
            raise _err(f"path must reach numbers of the {model_name!r} model config{rig}, got "
                       f"{p.path!r}{hint}; allowed: {shown}", file, f"parameters.{p.name}.path")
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
    replicates = _get_int(des, "replicates", 1, 1, file, "design")
    if replicates > 1 and method != "saltelli":
        raise _err(f"replicates must be 1 for method {method!r} (independent scramblings "
                   f"give Sobol-index intervals of 'saltelli' designs), got {replicates}", file,
                   "design.replicates")
    _check_design_fits(method, n_samples * replicates, order, space.dimension,
                       len(getattr(probe, "outputs", None) or {}), file)
    try:
        design = create_design(space, method, n_samples, seed=seed, order=order,
                               rule=str(des.get("rule", "gaussian")),
                               morris_levels=des.get("morris_levels", 4),
                               replicates=replicates)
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
