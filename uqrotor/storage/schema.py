"""The dataset schema, written down once (docs/design/schema.md).

Every dataset uqrotor writes is an :class:`xarray.Dataset` with CF-style ``units`` and
``long_name`` on each variable, ``attrs["uqrotor_schema"] = "<kind>/<version>"`` and the
provenance attributes of :mod:`uqrotor.storage.provenance`. :data:`DIMENSIONS` and
:data:`VARIABLES` name every dimension and every fixed variable with its dimensions and units;
:func:`validate_dataset` checks a dataset against them and raises
:class:`uqrotor.errors.SchemaError` naming the first problem. Plotting and reports read only
names listed here.

Campaign datasets (``campaign/1``) hold, over ``sample``: ``input_<name>`` per parameter,
one variable per quantity of interest (its own units; extra dimensions allowed), ``status``
(:data:`STATUS_CODES`) and ``message``; optionally ``sensitivity_first``/``sensitivity_total``
over ``(qoi, parameter)`` with ``_ci_low``/``_ci_high`` twins, and ``convergence_<stat>`` over
``(qoi, n_runs)``; the statistics of :func:`uqrotor.campaign.campaign_statistics` (``mean``,
``std``, ``quantile_value`` over ``(qoi, quantile)``, ``deterministic``, ``pce_*``).

A kind whose variables changed with a version has its table in :data:`VERSIONED_VARIABLES`
under the full tag (``diagnosis/2``: the run-level diagnosis, docs/design/diagnosis_runs.md;
``diagnosis/1`` keeps :data:`VARIABLES` ``["diagnosis"]``).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from uqrotor.errors import SchemaError
from uqrotor.storage.provenance import PROVENANCE_KEYS

__all__ = ["DIMENSIONS", "VARIABLES", "VERSIONED_VARIABLES", "KINDS", "STATUS_CODES",
           "SCHEMA_CAMPAIGN", "SCHEMA_DIAGNOSIS_RUNS", "validate_dataset", "variable_attrs"]

#: dimension -> (meaning, coordinate units)
DIMENSIONS: dict[str, tuple[str, str]] = {
    "sample": ("index of a campaign sample", "1"),
    "parameter": ("name of an uncertain input", "-"),
    "speed": ("rotor speed", "rad/s"),
    "time": ("simulation time", "s"),
    "node": ("rotor FE node index (labels such as 'disk' for lumped builders)", "1"),
    "probe": ("name of a displacement probe of the rig", "-"),
    "dof": ("name of a generalised degree of freedom of a transient model", "-"),
    "rotating_load": ("index of a load rotating with the shaft", "1"),
    "k1_load": ("index of a k-1 randomised load (among the rotating loads)", "1"),
    "k1_update": ("index of a k-1 random-load update", "1"),
    "perturbation_load": ("index of a seeding-perturbation force (among the rotating loads)",
                          "1"),
    "perturbation_update": ("index of a seeding-perturbation draw", "1"),
    "bearing": ("bearing name", "-"),
    "direction": ("global direction x or y", "-"),
    "direction2": ("second index of 2x2 matrices", "-"),
    "mode": ("mode index, ascending natural frequency", "1"),
    "frequency": ("spectrum frequency", "Hz"),
    "qoi": ("name of a scalar quantity of interest", "-"),
    "n_runs": ("number of model runs used by a convergence estimate", "1"),
    "quantile": ("probability level of a quantile (campaign statistics)", "1"),
    "theta": ("bearing angle", "rad"),
    "axial": ("bearing axial position", "m"),
    "run": ("name of a measured run of a rig (run-level diagnosis)", "-"),
    "speed_index": ("index of a speed within a run (runs have their own speed grids)", "1"),
    "candidate": ("name of a candidate cause of a diagnosis", "-"),
}

#: per-sample status codes of a campaign
STATUS_CODES: dict[int, str] = {0: "ok", 1: "not converged", 2: "contact", 3: "timeout",
                                4: "other error"}

SCHEMA_CAMPAIGN = "campaign/1"
SCHEMA_DIAGNOSIS_RUNS = "diagnosis/2"

_DIR = ("direction",)
_MAT = ("direction", "direction2")
#: kind -> {variable: (dims (leading dims, prefix match), units, long_name)}
VARIABLES: dict[str, dict[str, tuple[tuple[str, ...], str, str]]] = {
    "bearing": {
        "eccentricity_ratio": (("speed",), "1", "eccentricity ratio"),
        "attitude_angle": (("speed",), "rad", "attitude angle"),
        "journal_position": (("speed", *_DIR), "m", "journal centre position"),
        "sommerfeld_number": (("speed",), "1", "Sommerfeld number"),
        "min_film_thickness": (("speed",), "m", "minimum film thickness"),
        "max_pressure": (("speed",), "Pa", "maximum film pressure"),
        "friction_power": (("speed",), "W", "friction power loss"),
        "side_flow": (("speed",), "m3/s", "side leakage flow"),
        "stiffness": (("speed", *_MAT), "N/m", "film stiffness"),
        "damping": (("speed", *_MAT), "N s/m", "film damping"),
        "stiffness_dimensionless": (("speed", *_MAT), "1", "stiffness K c / W (Lund frame)"),
        "damping_dimensionless": (("speed", *_MAT), "1",
                                  "damping C c omega / W (Lund frame)"),
        "converged": (("speed",), "1", "solve converged"),
        "iterations": (("speed",), "1", "iterations"),
        "residual": (("speed",), "1", "final relative residual"),
    },
    "transient": {
        "speed": (("time",), "rad/s", "rotor speed"),
        "speed_rpm": (("time",), "rpm", "rotor speed"),
        "shaft_angle": (("time",), "rad", "shaft angle"),
        "dof_displacement": (("time", "dof"), "m or rad", "generalised displacement"),
        "dof_velocity": (("time", "dof"), "m/s or rad/s", "generalised velocity"),
        "rotating_load_factor": (("time", "rotating_load"), "1", "P_rand / P applied"),
        "k1_sign": (("k1_load", "k1_update"), "1", "k-1 drawn sign"),
        "k1_delta_percent": (("k1_load", "k1_update"), "percent", "k-1 drawn dP1"),
        "k1_update_interval": (("k1_load",), "s", "k-1 update interval"),
        "perturbation_draw": (("perturbation_load", "perturbation_update"), "1",
                              "seeding perturbation draw g_k ~ N(0, 1) (force = RMS x g_k)"),
        "perturbation_update_interval": (("perturbation_load",), "s",
                                         "seeding perturbation hold time"),
        "displacement": (("time", "node", *_DIR), "m", "nodal displacement"),
        "velocity": (("time", "node", *_DIR), "m/s", "nodal velocity"),
        "journal_position": (("time", "bearing", *_DIR), "m", "journal centre position"),
        "eccentricity_ratio": (("time", "bearing"), "1", "eccentricity ratio"),
        "bearing_force": (("time", "bearing", *_DIR), "N", "film force on the journal"),
        "random_load_factor": (("time",), "1", "k-1 random load factor P_rand/P"),
    },
    "modal": {
        "natural_frequency": (("speed", "mode"), "Hz", "damped natural frequency"),
        "damping_ratio": (("speed", "mode"), "1", "damping ratio"),
        "log_decrement": (("speed", "mode"), "1", "logarithmic decrement"),
        "eigenvalue_real": (("speed", "mode"), "rad/s", "eigenvalue real part"),
        "eigenvalue_imag": (("speed", "mode"), "rad/s", "eigenvalue imaginary part"),
        "whirl": (("speed", "mode"), "-", "whirl direction"),
        "max_real_part": (("speed",), "rad/s", "largest eigenvalue real part"),
        "mode_shape_real": (("speed", "mode", "node", *_DIR), "1", "mode shape, real part"),
        "mode_shape_imag": (("speed", "mode", "node", *_DIR), "1",
                            "mode shape, imaginary part"),
    },
    "static": {
        "displacement": (("node", *_DIR), "m", "static rotor deflection"),
        "journal_position": (("bearing", *_DIR), "m",
                             "journal centre relative to the bush centre"),
        "eccentricity_ratio": (("bearing",), "1", "eccentricity ratio"),
        "bearing_force": (("bearing", *_DIR), "N", "film force on the journal"),
        "stiffness": (("bearing", *_MAT), "N/m", "bearing stiffness K = -dF/dq"),
        "damping": (("bearing", *_MAT), "N s/m", "bearing damping C = -dF/dq'"),
    },
    "unbalance": {
        "amplitude": (("speed", "node", *_DIR), "m", "1X amplitude, zero-to-peak"),
        "phase_lag": (("speed", "node", *_DIR), "rad",
                      "1X phase lag behind the once-per-turn reference"),
        "response_real": (("speed", "node", *_DIR), "m", "complex 1X response, real part"),
        "response_imag": (("speed", "node", *_DIR), "m",
                          "complex 1X response, imaginary part"),
        "probe_amplitude": (("speed", "probe"), "m", "1X amplitude along the probe axis"),
        "probe_phase_lag": (("speed", "probe"), "rad", "1X phase lag along the probe axis"),
    },
    "diagnosis": {
        "measured": (("speed", "component"), "m", "measured value"),
        "baseline": (("speed", "component"), "m", "baseline model"),
        "extended": (("speed", "component"), "m", "model extended by the best effect"),
        "residual_baseline": (("speed", "component"), "1", "baseline residual / sigma"),
        "residual_extended": (("speed", "component"), "1",
                              "extended-model residual / sigma"),
        "sigma": (("speed",), "m", "1-sigma noise of each component"),
        "delta_bic": (("effect",), "1", "baseline BIC - candidate BIC"),
        "estimate": (("effect", "parameter"), "parameter unit", "fitted adjustment"),
        "std_error": (("effect", "parameter"), "parameter unit", "1-sigma standard error"),
    },
    "campaign": {
        "status": (("sample",), "1", "sample status (0 ok, 1 not converged, 2 contact, "
                                     "3 timeout, 4 other error)"),
        "message": (("sample",), "-", "sample status message"),
        "sensitivity_first": (("qoi", "parameter"), "1", "first-order Sobol index"),
        "sensitivity_total": (("qoi", "parameter"), "1", "total Sobol index"),
    },
}
KINDS = tuple(VARIABLES)

_RSP = ("run", "speed_index", "probe")
#: fixed variables of a kind at one schema version, where they differ from the kind's table
#: (``diagnosis/2``: the run-level diagnosis of docs/design/diagnosis_runs.md)
VERSIONED_VARIABLES: dict[str, dict[str, tuple[tuple[str, ...], str, str]]] = {
    "diagnosis/2": {
        "speed": (("run", "speed_index"), "rad/s", "rotor speed"),
        "measured_real": (_RSP, "m", "measured 1X reading, in-phase part (slow roll in)"),
        "measured_imag": (_RSP, "m", "measured 1X reading, quadrature part (slow roll in)"),
        "nominal_real": (_RSP, "m", "nominal model 1X, in-phase part (with its nuisances)"),
        "nominal_imag": (_RSP, "m", "nominal model 1X, quadrature part"),
        "extended_real": (_RSP, "m", "extended model 1X, in-phase part"),
        "extended_imag": (_RSP, "m", "extended model 1X, quadrature part"),
        "measured_dc": (_RSP, "m", "measured dc gap reading"),
        "nominal_dc": (_RSP, "m", "nominal model dc gap (its fitted reference added)"),
        "extended_dc": (_RSP, "m", "extended model dc gap (its fitted reference added)"),
        "onset_measured": (("run",), "rad/s", "measured onset speed (NaN: none)"),
        "onset_nominal": (("run",), "rad/s", "nominal model onset speed (inf: stable)"),
        "onset_extended": (("run",), "rad/s", "extended model onset speed (inf: stable)"),
        "delta_bic": (("candidate",), "1", "nominal BIC - candidate BIC (all runs)"),
        "chi2": (("candidate",), "1", "chi-square of the fit on all runs"),
        "gain_fraction": (("candidate",), "1", "1 - chi2_after / chi2_before on the data "
                                                "not fitted"),
        "estimate": (("candidate", "parameter"), "parameter unit", "fitted parameter"),
        "interval_low": (("candidate", "parameter"), "parameter unit",
                         "95 % interval, lower end"),
        "interval_high": (("candidate", "parameter"), "parameter unit",
                          "95 % interval, upper end"),
    },
}


def variable_attrs(kind: str, name: str) -> dict[str, str]:
    """``{"units", "long_name"}`` of a fixed variable of ``kind`` (``"diagnosis"`` or a
    versioned tag such as ``"diagnosis/2"``; KeyError if unknown)."""
    table = VERSIONED_VARIABLES[kind] if kind in VERSIONED_VARIABLES else VARIABLES[kind]
    _, units, long_name = table[name]
    return {"units": units, "long_name": long_name}


def _fail(msg: str) -> None:
    raise SchemaError(msg)


def validate_dataset(ds: xr.Dataset, kind: str | None = None) -> str:
    """Check a dataset against the schema; return its kind (e.g. ``"campaign"``).

    Parameters
    ----------
    ds : xarray.Dataset
    kind : str, optional
        Expected kind; by default read from ``attrs["uqrotor_schema"]``. Kinds not in
        :data:`KINDS` (e.g. ``static/1`` written by solvers) get the generic checks only.

    Raises
    ------
    SchemaError
        Missing ``uqrotor_schema`` or provenance attribute, a variable without ``units`` or
        ``long_name``, a fixed variable with the wrong dimensions or units, a campaign without
        ``sample``/``status``/``message``, or status codes outside :data:`STATUS_CODES`.
    """
    tag = ds.attrs.get("uqrotor_schema")
    if not isinstance(tag, str) or "/" not in tag:
        _fail(f"attrs['uqrotor_schema'] must be '<kind>/<version>', got {tag!r}")
    found = tag.split("/")[0]
    if kind is not None and found != kind:
        _fail(f"uqrotor_schema must be of kind {kind!r}, got {tag!r}")
    missing = [k for k in PROVENANCE_KEYS if k not in ds.attrs]
    if missing:
        _fail(f"provenance attributes missing: {', '.join(missing)}")
    for name, var in ds.variables.items():
        if name in ds.dims and name not in ds.data_vars:
            continue  # dimension coordinates: units are optional for string labels
        for attr in ("units", "long_name"):
            if attr not in var.attrs:
                _fail(f"variable {name!r} must have a {attr!r} attribute")
    table = VERSIONED_VARIABLES.get(tag, VARIABLES.get(found, {}))
    for name, (dims, units, _) in table.items():
        if name not in ds.variables:
            continue
        var = ds[name]
        if tuple(var.dims[:len(dims)]) != dims:
            _fail(f"variable {name!r} must have dimensions {dims}, got {var.dims}")
        if var.attrs["units"] != units:
            _fail(f"variable {name!r} must have units {units!r}, got {var.attrs['units']!r}")
    if found == "campaign":
        _validate_campaign(ds)
    return found


def _validate_campaign(ds: xr.Dataset) -> None:
    if "sample" not in ds.dims:
        _fail("a campaign dataset must have the dimension 'sample'")
    for name in ("status", "message"):
        if name not in ds.variables:
            _fail(f"a campaign dataset must have the variable {name!r}")
    status = np.asarray(ds["status"].values)
    if not np.issubdtype(status.dtype, np.integer):
        _fail(f"variable 'status' must be integer, got dtype {status.dtype}")
    bad = sorted(set(np.unique(status).tolist()) - set(STATUS_CODES))
    if bad:
        _fail(f"status must be one of {sorted(STATUS_CODES)}, got {bad}")
    samples = np.asarray(ds["sample"].values)
    if len(np.unique(samples)) != samples.size:
        _fail("coordinate 'sample' must not repeat an index")
    if not any(str(n).startswith("input_") for n in ds.data_vars):
        _fail("a campaign dataset must have at least one 'input_<name>' variable")
    for name in ds.data_vars:
        if str(name).startswith("sensitivity_") and tuple(ds[name].dims) != ("qoi", "parameter"):
            _fail(f"variable {name!r} must have dimensions ('qoi', 'parameter'), got "
                  f"{ds[name].dims}")
        if str(name).startswith("convergence_") and "n_runs" not in ds[name].dims:
            _fail(f"variable {name!r} must have the dimension 'n_runs', got {ds[name].dims}")
