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
    scheduler = ""                  # Dask scheduler: used only with --trust-config-scheduler

    [model]
    name = "short_bearing"          # a registered model (see MODELS / register_model)
    [model.config]                  # the model's deterministic config (defaults filled in;
    speed_rpm = 3000.0              # the rig schema's names: diameter, radial_clearance, ...)

    [parameters.clearance]          # one table per input; see uqrotor.uq.parameters
    path = "radial_clearance"       # dotted path into [model.config]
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

Every check runs in :func:`load_campaign` before any sample: unknown sections or keys at any
level (the closest valid key is named), model-config values of the wrong type or range (each
model declares its keys with :class:`ConfigKey`), parameter paths (against the rig the config
selects), distribution parameters out of range (including supports that reach a quantity the
model needs positive), fewer samples than the PCE needs, a design too large for memory, an
unwritable output path, a scheduler address. Each error is a
:class:`uqrotor.errors.ConfigError` naming the file and the key (docs/design/campaign.md).

Models are looked up by name in a registry. ``"ishigami"``, ``"sobol_g"`` (analytic,
:mod:`uqrotor.uq.benchmark_functions`) and ``"short_bearing"`` (Ocvirk closed forms and Lund's
rigid-rotor criterion) are built in; rotor/bearing models are added with::

    register_model("rotor_stability", factory, defaults={...}, positive={"bearing.clearance"},
                   keys={"speed_rpm": ConfigKey("running speed [rev/min]")})

where ``factory(config: dict) -> Model`` receives the merged model config once and returns an
object whose ``evaluate(overrides, rng)`` gets ``{path: value}`` for every parameter (apply them
with :func:`apply_overrides`) and returns ``{qoi: float or array}``; an ``outputs`` attribute
(``{qoi: OutputSpec}``) gives units and long names. Raise ``ConvergenceError``,
``ContactError`` or ``TimeoutError`` for a failed sample; the campaign records it and goes on.
"""


from uqrotor.campaign.config import Campaign, load_campaign
from uqrotor.campaign.models import (
           MODELS,
           PLUGIN_MODULES,
           ModelEntry,
           ShortBearingModel,
           register_model,
)
from uqrotor.campaign.models.registry import ConfigKey
from uqrotor.campaign.run import run_campaign
from uqrotor.campaign.statistics import campaign_statistics
from uqrotor.uq.benchmark_functions import IshigamiModel, SobolGModel
from uqrotor.uq.config_paths import apply_overrides, get_path

__all__ = ["MODELS", "PLUGIN_MODULES", "ModelEntry", "ConfigKey", "Campaign", "register_model",
           "load_campaign",
           "run_campaign", "campaign_statistics", "apply_overrides", "get_path",
           "ShortBearingModel", "IshigamiModel", "SobolGModel"]
