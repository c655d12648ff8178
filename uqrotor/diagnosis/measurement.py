"""Run-level measurements (``measurement/2``): load, validate, convert, write.

One dataset per run (a run-up or run-down of one rig, every probe at once), as a rig
engineer's data reduction gives it; the names, dims, units and conventions are those of
``docs/design/measurement.md``. Every entry point returns the **canonical form**: SI units,
speeds increasing, zero-to-peak amplitudes, phases as lags behind the model reference
(rotor reference mark along +x, rotation counter-clockwise seen from the drive end),
``noise_1x`` as a variable over ``probe``; the conventions the file was written in are kept
in ``attrs["converted_from"]`` (JSON).

==================================  ==========================================================
function                            job
==================================  ==========================================================
:func:`run_dataset`                 in-memory run from SI arrays (complex 1X in the model frame)
:func:`load_run`                    a ``.nc`` file, or a CSV + TOML import (``.csv`` / ``.toml``)
:func:`load_runs`                   several runs of one rig; checks they are compatible
:func:`to_canonical`                any ``measurement/2`` dataset (file conventions) -> canonical
:func:`write_run`                   canonical run -> ``.nc`` or CSV + TOML, in any convention
:func:`check_compatible`            probe geometry and rotation agree across runs of one rig
:func:`check_against_rig`           measurement probes vs the rig's ``[[probes]]``
:func:`align_probes`                runs reindexed onto the union of their probes (NaN = missing)
:func:`complex_1x`, :func:`slow_roll_mask`, :func:`added_unbalances`   accessors
==================================  ==========================================================

Every inconsistency raises :class:`~uqrotor.errors.MeasurementFileError` naming the file, the
field (variable, attribute, column or key) and the value.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from uqrotor.errors import MeasurementFileError
from uqrotor.storage.provenance import PROVENANCE_KEYS, provenance_attrs

__all__ = [
    "SCHEMA",
    "CONVENTIONS",
    "UNITS",
    "run_dataset",
    "load_run",
    "load_runs",
    "to_canonical",
    "write_run",
    "check_compatible",
    "check_against_rig",
    "align_probes",
    "complex_1x",
    "slow_roll_mask",
    "added_unbalances",
    "MeasurementFileError",
]

SCHEMA = "measurement/2"
TWO_PI = 2.0 * math.pi

#: convention attribute -> (allowed values or None for a number, default)
CONVENTIONS: dict[str, tuple[tuple[str, ...] | None, Any]] = {
    "rotation": (("ccw", "cw"), "ccw"),
    "phase_reference": (("keyphasor", "probe"), "keyphasor"),
    "keyphasor_angle_deg": (None, 0.0),
    "notch_angle_deg": (None, 0.0),
    "amplitude": (("zero-to-peak", "peak-to-peak"), "zero-to-peak"),
    "dc_reading": (("position", "gap"), "position"),
}
_CANONICAL = {k: v[1] for k, v in CONVENTIONS.items()}

#: unit family -> {unit name (CSV/TOML suffix or netCDF ``units``): factor to SI}
UNITS: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "mm": 1e-3, "um": 1e-6, "µm": 1e-6, "mil": 25.4e-6},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0, "degree": math.pi / 180.0,
              "degrees": math.pi / 180.0},
    "speed": {"rad/s": 1.0, "rad s-1": 1.0, "rad_s": 1.0, "rpm": TWO_PI / 60.0,
              "hz": TWO_PI, "Hz": TWO_PI},
    "frequency": {"Hz": 1.0, "hz": 1.0},
    "temperature": {"degC": 0.0, "c": 0.0, "C": 0.0, "degree_Celsius": 0.0},
}
_SI_NAME = {"length": "m", "angle": "rad", "speed": "rad/s", "frequency": "Hz",
            "temperature": "degC"}
#: variable -> (dims, unit family, long name, required)
_VARIABLES: dict[str, tuple[tuple[str, ...], str, str, bool]] = {
    "amp_1x": (("speed", "probe"), "length", "1X amplitude, zero-to-peak, slow roll in", True),
    "phase_1x": (("speed", "probe"), "angle", "1X phase lag behind the model reference",
                 True),
    "noise_1x": (("probe",), "length", "1-sigma noise of each part of a 1X reading", False),
    "dc_gap": (("speed", "probe"), "length",
               "static shaft position along the sensing axis (constant reference per probe)",
               False),
    "subsync_freq": (("speed",), "frequency", "dominant sub-synchronous frequency", False),
    "subsync_amp": (("speed", "probe"), "length",
                    "sub-synchronous amplitude, zero-to-peak", False),
    "oil_supply_temperature": ((), "temperature", "oil supply temperature", False),
    "onset_speed": ((), "speed", "instability onset speed (NaN: none in the range)", False),
}
_COORDS = {"speed": "speed", "speed_rpm": None, "probe": None, "probe_position": "length",
           "probe_angle": "angle", "probe_housing": None}
#: noise attribute -> (the reading it belongs to, unit family)
_NOISES = {"noise_dc_gap": ("dc_gap", "length"),
           "noise_subsync_freq": ("subsync_freq", "frequency"),
           "noise_onset_speed": ("onset_speed", "speed")}
#: largest plausible zero-to-peak vibration / static displacement [m] (a unit check)
_MAX_AMPLITUDE = 0.01
_MAX_DC = 0.1
_TEXT_ATTRS = ("run", "description", "source")


def _err(msg: str, file: str | Path, field: str | None = None) -> MeasurementFileError:
    return MeasurementFileError(msg, file=str(file) or "<dataset>", key=field)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)


def _finite_number(v: Any, file, field: str, *, positive: bool = False,
                   nonnegative: bool = False) -> float:
    if not _is_number(v) or not math.isfinite(float(v)):
        raise _err(f"must be a finite number, got {v!r}", file, field)
    v = float(v)
    if positive and not v > 0:
        raise _err(f"must be > 0, got {v!r}", file, field)
    if nonnegative and v < 0:
        raise _err(f"must be >= 0, got {v!r}", file, field)
    return v


# --------------------------------------------------------------------------- probes, unbalances

def _probe_table(probes: Sequence[Mapping[str, Any]], file, field: str = "probes"
                 ) -> tuple[list[str], np.ndarray, np.ndarray, list[str]]:
    """Names, positions [m], angles [rad] and housings of probe dicts (validated)."""
    if isinstance(probes, (str, bytes)) or not isinstance(probes, Sequence) or not probes:
        raise _err(f"must be a non-empty list of probes, got {probes!r}", file, field)
    names, pos, ang, housing = [], [], [], []
    for i, p in enumerate(probes):
        key = f"{field}[{i}]"
        if not isinstance(p, Mapping):
            raise _err(f"must be a table (name, position, angle_deg, housing), got {p!r}",
                       file, key)
        allowed = {"name", "position", "angle_deg", "angle", "housing"}
        for k in p:
            if k not in allowed:
                raise _err(f"is not a probe key (allowed: {', '.join(sorted(allowed))})",
                           file, f"{key}.{k}")
        name = p.get("name")
        if not isinstance(name, str) or not name.strip() or name != name.strip():
            raise _err(f"must be a non-empty name without surrounding blanks, got {name!r}",
                       file, f"{key}.name")
        if name in names:
            raise _err(f"probe name {name!r} is given twice", file, f"{key}.name")
        if ("angle" in p) == ("angle_deg" in p):
            raise _err("give exactly one of angle_deg (deg) and angle (rad)", file, key)
        a = (math.radians(_finite_number(p["angle_deg"], file, f"{key}.angle_deg"))
             if "angle_deg" in p else _finite_number(p["angle"], file, f"{key}.angle"))
        h = p.get("housing", "")
        if not isinstance(h, str):
            raise _err(f"must be a bearing name or '' (probe on ground), got {h!r}", file,
                       f"{key}.housing")
        names.append(name)
        pos.append(_finite_number(p.get("position"), file, f"{key}.position"))
        ang.append(a % TWO_PI)
        housing.append(h)
    return names, np.array(pos), np.array(ang), housing


def _unbalance_list(value: Any, file, field: str = "added_unbalances") -> list[dict]:
    """Validated ``[{mass_radius [kg m], angle_deg, position [m]}, ...]``."""
    if isinstance(value, str):
        try:
            value = json.loads(value) if value.strip() else []
        except json.JSONDecodeError as exc:
            raise _err(f"must be a JSON list of {{mass_radius, angle_deg, position}}, "
                       f"got {value!r} ({exc.msg})", file, field) from None
    if value is None:
        value = []
    if not isinstance(value, (list, tuple)):
        raise _err(f"must be a list of {{mass_radius, angle_deg, position}}, got {value!r}",
                   file, field)
    out = []
    for i, u in enumerate(value):
        key = f"{field}[{i}]"
        if not isinstance(u, Mapping):
            raise _err(f"must be a table {{mass_radius, angle_deg, position}}, got {u!r}",
                       file, key)
        for k in u:
            if k not in ("mass_radius", "angle_deg", "position"):
                raise _err("is not a key of an added unbalance (allowed: mass_radius [kg m], "
                           "angle_deg, position [m])", file, f"{key}.{k}")
        for k in ("mass_radius", "angle_deg", "position"):
            if k not in u:
                raise _err("is required", file, f"{key}.{k}")
        out.append({"mass_radius": _finite_number(u["mass_radius"], file,
                                                  f"{key}.mass_radius", positive=True),
                    "angle_deg": _finite_number(u["angle_deg"], file, f"{key}.angle_deg"),
                    "position": _finite_number(u["position"], file, f"{key}.position")})
    return out


# --------------------------------------------------------------------------- the constructor

def _speed_order(speed: np.ndarray, file, field: str) -> tuple[np.ndarray, str]:
    """Index order making ``speed`` increasing, and the sweep ('up' / 'down')."""
    if speed.ndim != 1 or speed.size < 1:
        raise _err(f"must be a 1-D array of at least one speed, got shape {speed.shape}",
                   file, field)
    if not np.all(np.isfinite(speed)) or np.any(speed <= 0):
        i = int(np.argmax(~np.isfinite(speed) | (speed <= 0)))
        raise _err(f"speeds must be finite and > 0, got {speed[i]!r} rad/s at index {i}",
                   file, field)
    d = np.diff(speed)
    if speed.size == 1 or np.all(d > 0):
        return np.arange(speed.size), "up"
    if np.all(d < 0):
        return np.arange(speed.size)[::-1], "down"
    bad = int(np.argmax(d <= 0)) if np.any(d > 0) and d[0] > 0 else int(np.argmax(d >= 0))
    raise _err(f"speeds must be strictly monotonic (a run-up or a run-down), got "
               f"{speed[bad]:.6g} then {speed[bad + 1]:.6g} rad/s at indices {bad}-{bad + 1}",
               file, field)


def _check_readings(amp: np.ndarray, phase: np.ndarray, probes: list[str], speed_rpm,
                    file, field=lambda probe, key: key) -> None:
    """1X readings: phase and amplitude together, amplitudes >= 0 and plausible in m.

    ``field(probe, "amp_1x" | "phase_1x")`` names the field in errors."""
    for j, p in enumerate(probes):
        a, f = amp[:, j], phase[:, j]
        only_phase = np.isnan(a) & np.isfinite(f)
        only_amp = np.isfinite(a) & ~np.isfinite(f)
        for mask, what in ((only_phase, "a phase without an amplitude"),
                           (only_amp, "an amplitude without a (finite) phase")):
            if np.any(mask):
                i = int(np.argmax(mask))
                raise _err(f"probe {p!r} has {what} at {speed_rpm[i]:.6g} rpm", file,
                           field(p, "phase_1x"))
        if np.any(np.isinf(a)):
            i = int(np.argmax(np.isinf(a)))
            raise _err(f"probe {p!r}: amplitude must be finite or NaN (missing), got "
                       f"{a[i]!r} at {speed_rpm[i]:.6g} rpm", file, field(p, "amp_1x"))
        if np.any(a < 0):
            i = int(np.nanargmin(a))
            raise _err(f"probe {p!r}: amplitudes must be >= 0, got {a[i]:.6g} m at "
                       f"{speed_rpm[i]:.6g} rpm", file, field(p, "amp_1x"))
        if np.any(a > _MAX_AMPLITUDE):
            i = int(np.nanargmax(a))
            raise _err(f"probe {p!r}: amplitude {a[i]:.6g} m at {speed_rpm[i]:.6g} rpm is "
                       f"not a plausible vibration in m (> {_MAX_AMPLITUDE} m): check the unit",
                       file, field(p, "amp_1x"))


def run_dataset(speed, probes: Sequence[Mapping[str, Any]], response_1x, *,
                noise_1x, dc_gap=None, noise_dc_gap: float | None = None,
                subsync_freq=None, subsync_amp=None, noise_subsync_freq: float | None = None,
                onset_speed: float | None = None, noise_onset_speed: float | None = None,
                oil_supply_temperature=None, added_unbalances=(), run: str = "run",
                slow_roll_max_rpm: float | None = None, description: str = "",
                source: str = "", config_text: str = "", file: str = "",
                seed_entropy: int | None = None, extra_attrs: Mapping[str, Any] | None = None
                ) -> xr.Dataset:
    """Build a canonical ``measurement/2`` run from SI arrays in the model frame.

    Parameters
    ----------
    speed : (n_speed,) array_like
        Rotor speeds [rad/s], strictly monotonic (a decreasing sweep is sorted and
        ``attrs["sweep"] = "down"``).
    probes : sequence of dict
        ``{name, position [m], angle_deg [deg] (or angle [rad]), housing}`` per probe; the
        sensing angle from +x counter-clockwise seen from the drive end (model frame);
        ``housing`` the rig bearing whose housing carries the probe ("" on ground).
    response_1x : (n_speed, n_probe) array_like of complex
        1X readings ``X = amp exp(-i phase)`` [m, zero-to-peak], slow roll in, phase
        behind the model reference; NaN = not measured (a missing probe is a NaN column).
    noise_1x : float or (n_probe,) array_like
        1-sigma noise of the in-phase and of the quadrature part of each reading [m, 0-pk].
    dc_gap : (n_speed, n_probe) array_like, optional
        Static position along each sensing axis [m], any constant reference per probe.
    noise_dc_gap, noise_subsync_freq, noise_onset_speed : float, optional
        1-sigma noise [m, Hz, rad/s]; required when the reading is given.
    subsync_freq : (n_speed,) array_like, optional
        Dominant sub-synchronous frequency [Hz], NaN where there is none.
    subsync_amp : (n_speed, n_probe) array_like, optional
        Its zero-to-peak amplitude [m].
    onset_speed : float, optional
        Instability onset speed [rad/s]; NaN = none in the speed range.
    oil_supply_temperature : float or (n_speed,) array_like, optional
        [degC].
    added_unbalances : list of dict
        ``{mass_radius [kg m], angle_deg, position [m]}`` added for this run (trial weight),
        on top of the rig's residual unbalance; empty for a reference run.
    run : str
        Run name (unique within one diagnosis).
    slow_roll_max_rpm : float, optional
        Speeds at or below this are slow roll [rpm]; default the third-lowest speed.
    description, source, config_text, file : str
        Free text, import file text and file name (provenance).
    seed_entropy : int, optional
        Entropy of the seed that made a synthetic run (provenance).
    extra_attrs : dict, optional
        More attributes (strings or numbers), e.g. a virtual rig's hidden label.

    Returns
    -------
    xarray.Dataset
        The canonical run (``docs/design/measurement.md``).

    Raises
    ------
    MeasurementFileError
        Naming ``file`` (``"<dataset>"`` if empty), the field and the value.
    """
    speed = np.asarray(speed, dtype=float)
    order, sweep = _speed_order(speed, file, "speed")
    speed = speed[order]
    names, pos, ang, housing = _probe_table(probes, file)
    n, m = speed.size, len(names)
    x = np.asarray(response_1x, dtype=complex)
    if x.shape != (n, m):
        raise _err(f"must have shape (n_speed, n_probe) = ({n}, {m}), got {x.shape}", file,
                   "response_1x")
    x = x[order]
    amp = np.abs(x)
    bad = ~np.isfinite(x)
    amp[bad] = np.nan
    phase = np.where(bad, np.nan, np.mod(-np.angle(x), TWO_PI))
    data: dict[str, Any] = {"amp_1x": amp, "phase_1x": phase}
    noise = np.broadcast_to(np.asarray(noise_1x, dtype=float), (m,)).copy() \
        if np.ndim(noise_1x) <= 1 and np.size(noise_1x) in (1, m) else None
    if noise is None:
        raise _err(f"must be a number or one per probe ({m}), got {noise_1x!r}", file,
                   "noise_1x")
    data["noise_1x"] = noise
    for key, arr, shape in (("dc_gap", dc_gap, (n, m)), ("subsync_amp", subsync_amp, (n, m)),
                            ("subsync_freq", subsync_freq, (n,))):
        if arr is None:
            continue
        a = np.asarray(arr, dtype=float)
        if a.shape != shape:
            raise _err(f"must have shape {shape}, got {a.shape}", file, key)
        data[key] = a[order]
    if oil_supply_temperature is not None:
        t = np.asarray(oil_supply_temperature, dtype=float)
        if t.ndim == 0:
            data["oil_supply_temperature"] = float(t)
        elif t.shape == (n,):
            data["oil_supply_temperature"] = t[order]
        else:
            raise _err(f"must be a number or one per speed ({n}), got shape {t.shape}", file,
                       "oil_supply_temperature")
    if onset_speed is not None:
        data["onset_speed"] = float(onset_speed)
    attrs: dict[str, Any] = dict(_CANONICAL)
    attrs.update({"uqrotor_schema": SCHEMA, "sweep": sweep, "run": str(run),
                  "description": str(description), "source": str(source),
                  "added_unbalances": json.dumps(_unbalance_list(list(added_unbalances), file)),
                  "converted_from": json.dumps(_CANONICAL)})
    for key, val in (("noise_dc_gap", noise_dc_gap), ("noise_subsync_freq", noise_subsync_freq),
                     ("noise_onset_speed", noise_onset_speed)):
        if val is not None:
            attrs[key] = float(val)
    if slow_roll_max_rpm is not None:
        attrs["slow_roll_max_rpm"] = float(slow_roll_max_rpm)
    attrs.update(provenance_attrs(config_text, seed_entropy))
    attrs["file"] = str(file)
    for k, v in (extra_attrs or {}).items():
        attrs[k] = v if isinstance(v, (str, int, float)) else json.dumps(v)
    ds = _assemble(speed, names, pos, ang, housing, data, attrs)
    return _validate(ds, file)


def _assemble(speed, names, pos, ang, housing, data: dict[str, Any], attrs: dict) -> xr.Dataset:
    coords = {
        "speed": ("speed", speed, {"units": "rad/s", "long_name": "rotor speed"}),
        "speed_rpm": ("speed", speed * 30.0 / math.pi, {"units": "rpm",
                                                         "long_name": "rotor speed"}),
        "probe": ("probe", np.array(names, dtype=object), {"long_name": "probe name"}),
        "probe_position": ("probe", np.asarray(pos, dtype=float),
                           {"units": "m", "long_name": "axial position of the probe plane"}),
        "probe_angle": ("probe", np.asarray(ang, dtype=float),
                        {"units": "rad", "long_name": "sensing-axis angle from +x, "
                                                      "counter-clockwise from the drive end"}),
        "probe_housing": ("probe", np.array(housing, dtype=object),
                          {"long_name": "bearing whose housing carries the probe"}),
    }
    variables = {}
    for key, val in data.items():
        dims, family, long_name, _ = _VARIABLES[key]
        variables[key] = (dims if np.ndim(val) else (), np.asarray(val, dtype=float),
                          {"units": _SI_NAME[family], "long_name": long_name})
    if "oil_supply_temperature" in data and np.ndim(data["oil_supply_temperature"]) == 1:
        variables["oil_supply_temperature"] = (("speed",),) + variables[
            "oil_supply_temperature"][1:]
    return xr.Dataset(variables, coords=coords, attrs=attrs)


# --------------------------------------------------------------------------- validation

def _validate(ds: xr.Dataset, file) -> xr.Dataset:
    """Check a canonical run; fill ``slow_roll_max_rpm``; return it."""
    rpm = ds["speed_rpm"].values
    probes = [str(p) for p in ds["probe"].values]
    amp, phase = ds["amp_1x"].values, ds["phase_1x"].values
    _check_readings(amp, phase, probes, rpm, file)
    noise = ds["noise_1x"].values
    for j, p in enumerate(probes):
        if not (np.isfinite(noise[j]) and noise[j] > 0):
            raise _err(f"must be > 0 m for every probe, got {noise[j]!r} for {p!r}", file,
                       "noise_1x")
        if noise[j] > _MAX_AMPLITUDE:
            raise _err(f"{noise[j]!r} m for {p!r} is not a plausible noise in m: check the "
                       "unit", file, "noise_1x")
    if "dc_gap" in ds:
        dc = ds["dc_gap"].values
        if np.any(np.isinf(dc)) or np.any(np.abs(dc) > _MAX_DC):
            i, j = np.unravel_index(int(np.nanargmax(np.abs(dc))), dc.shape)
            raise _err(f"probe {probes[j]!r}: {dc[i, j]!r} m at {rpm[i]:.6g} rpm is not a "
                       f"plausible static position in m (|dc| <= {_MAX_DC} m, NaN = missing)",
                       file, "dc_gap")
    if "subsync_freq" in ds:
        f = ds["subsync_freq"].values
        if np.any(np.isinf(f)) or np.any(f <= 0):
            i = int(np.argmax(np.isinf(f) | (f <= 0)))
            raise _err(f"must be > 0 Hz or NaN (none), got {f[i]!r} at {rpm[i]:.6g} rpm",
                       file, "subsync_freq")
    if "subsync_amp" in ds:
        a = ds["subsync_amp"].values
        if np.any(np.isinf(a)) or np.any(a < 0) or np.any(a > _MAX_AMPLITUDE):
            i, j = np.unravel_index(int(np.argmax(np.isinf(a) | (a < 0)
                                                  | (a > _MAX_AMPLITUDE))), a.shape)
            raise _err(f"probe {probes[j]!r}: must be in [0, {_MAX_AMPLITUDE}] m or NaN, got "
                       f"{a[i, j]!r} at {rpm[i]:.6g} rpm", file, "subsync_amp")
        f = ds["subsync_freq"].values if "subsync_freq" in ds else np.full(rpm.shape, np.nan)
        orphan = np.isfinite(a) & ~np.isfinite(f)[:, None]
        if np.any(orphan):
            i, j = np.unravel_index(int(np.argmax(orphan)), a.shape)
            raise _err(f"probe {probes[j]!r} has a sub-synchronous amplitude at {rpm[i]:.6g} "
                       "rpm where subsync_freq is missing (NaN)", file, "subsync_amp")
    if "onset_speed" in ds:
        v = float(ds["onset_speed"].values)
        if not (math.isnan(v) or v > 0):
            raise _err(f"must be > 0 rad/s or NaN (no onset in the range), got {v!r}", file,
                       "onset_speed")
    if "oil_supply_temperature" in ds:
        t = ds["oil_supply_temperature"].values
        if np.any(~np.isfinite(t)) or np.any(t <= -273.15):
            raise _err(f"must be finite temperatures > -273.15 degC, got {t!r}", file,
                       "oil_supply_temperature")
    for key, (reading, _) in _NOISES.items():
        present = reading in ds and np.any(np.isfinite(ds[reading].values))
        val = ds.attrs.get(key)
        if val is None:
            if present:
                raise _err(f"is required when {reading} is given (1-sigma noise of that "
                           "reading)", file, key)
            continue
        _finite_number(val, file, key, positive=True)
    if not np.any(np.isfinite(amp)):
        raise _err("no probe has a 1X reading (all NaN)", file, "amp_1x")
    sr = ds.attrs.get("slow_roll_max_rpm")
    if sr is None:
        ds.attrs["slow_roll_max_rpm"] = float(rpm[min(2, rpm.size - 1)])
    else:
        sr = _finite_number(sr, file, "slow_roll_max_rpm", positive=True)
        if sr < rpm[0]:
            raise _err(f"must be >= the lowest speed ({rpm[0]:.6g} rpm) so that some speeds "
                       f"are slow roll, got {sr!r}", file, "slow_roll_max_rpm")
        ds.attrs["slow_roll_max_rpm"] = sr
    if not str(ds.attrs.get("run", "")).strip():
        raise _err("must be a non-empty run name", file, "run")
    ds.attrs["added_unbalances"] = json.dumps(_unbalance_list(ds.attrs.get(
        "added_unbalances", "[]"), file))
    return ds


def _convert_units(var: xr.DataArray, family: str, file, field: str) -> np.ndarray:
    unit = var.attrs.get("units")
    values = np.asarray(var.values, dtype=float)
    if unit is None:
        return values
    table = UNITS[family]
    if unit not in table:
        raise _err(f"units {unit!r} are not allowed for a {family}; allowed: "
                   + ", ".join(table), file, f"{field}.units")
    if family == "temperature":
        return values
    return values * table[unit]


def _convention(attrs: Mapping[str, Any], key: str, file) -> Any:
    allowed, default = CONVENTIONS[key]
    val = attrs.get(key, default)
    if allowed is None:
        return _finite_number(val, file, key)
    if val not in allowed:
        raise _err(f"must be one of {', '.join(map(repr, allowed))}, got {val!r}", file, key)
    return val


def to_canonical(ds: xr.Dataset, file: str | Path = "") -> xr.Dataset:
    """Convert a ``measurement/2`` dataset written in any allowed convention to canonical form.

    Applies, in this order: units (each variable's ``units`` attribute; missing = SI),
    ``amplitude = "peak-to-peak"`` (halves ``amp_1x``, ``subsync_amp`` and the 1X noise),
    ``rotation = "cw"`` (mirror ``x -> -x``, i.e. the machine seen from the non-drive end:
    probe and keyphasor angles ``a -> pi - a``; gravity stays along -y), the phase reference
    (``phase_model = phase_file + a_k - n``, ``a_k`` the keyphasor's or, for
    ``phase_reference = "probe"``, each probe's own mirrored angle), ``dc_reading = "gap"``
    (sign flip), the speed order.

    Parameters
    ----------
    ds : xarray.Dataset
        As read from a netCDF file (or built by hand).
    file : path-like
        Named in every error.

    Returns
    -------
    xarray.Dataset
        Canonical run; ``attrs["converted_from"]`` holds the file's conventions (JSON).
    """
    file = str(file) or str(ds.attrs.get("file", "")) or "<dataset>"
    schema = ds.attrs.get("uqrotor_schema")
    if schema != SCHEMA:
        hint = (" (a measurement/1 dataset: load it with uqrotor.diagnosis.data)"
                if schema == "measurement/1" else "")
        raise _err(f"must be {SCHEMA!r}, got {schema!r}{hint}", file, "uqrotor_schema")
    for coord in ("speed", "probe", "probe_position", "probe_angle"):
        if coord not in ds.variables:
            raise _err("coordinate is missing (see docs/design/measurement.md)", file, coord)
    for key, (dims, _, _, required) in _VARIABLES.items():
        if key not in ds:
            if required:
                raise _err("variable is missing (see docs/design/measurement.md)", file, key)
            continue
        got = ds[key].dims
        ok = got == dims or (key == "oil_supply_temperature" and got in ((), ("speed",))) \
            or (key == "noise_1x" and got == ())
        if not ok:
            raise _err(f"must have dims {dims}, got {got}", file, key)
    extra = [v for v in ds.data_vars if v not in _VARIABLES]
    if extra:
        raise _err(f"is not a measurement/2 variable (allowed: {', '.join(_VARIABLES)})",
                   file, extra[0])
    conv = {k: _convention(ds.attrs, k, file) for k in CONVENTIONS}
    speed = _convert_units(ds["speed"], "speed", file, "speed")
    if "speed_rpm" in ds.variables:
        rpm = np.asarray(ds["speed_rpm"].values, dtype=float)
        if rpm.shape != speed.shape or not np.allclose(rpm * math.pi / 30.0, speed,
                                                        rtol=1e-6, atol=0.0):
            raise _err("does not agree with speed (rad/s) x 30 / pi", file, "speed_rpm")
    order, sweep = _speed_order(speed, file, "speed")
    if ds.attrs.get("sweep", sweep) not in ("up", "down"):
        raise _err(f"must be 'up' or 'down', got {ds.attrs.get('sweep')!r}", file, "sweep")
    names = [str(p) for p in ds["probe"].values]
    if len(set(names)) != len(names) or any(not n.strip() for n in names):
        raise _err(f"probe names must be unique and non-empty, got {names!r}", file, "probe")
    pos = _convert_units(ds["probe_position"], "length", file, "probe_position")
    ang = _convert_units(ds["probe_angle"], "angle", file, "probe_angle")
    for arr, key in ((pos, "probe_position"), (ang, "probe_angle")):
        if not np.all(np.isfinite(arr)):
            raise _err(f"must be finite for every probe, got {arr!r}", file, key)
    housing = ([str(h) for h in ds["probe_housing"].values] if "probe_housing" in ds.variables
               else [""] * len(names))
    scale = 0.5 if conv["amplitude"] == "peak-to-peak" else 1.0
    mirror = conv["rotation"] == "cw"
    ang_model = np.mod(math.pi - ang, TWO_PI) if mirror else np.mod(ang, TWO_PI)
    key_angle = math.radians(conv["keyphasor_angle_deg"])
    key_model = (math.pi - key_angle) if mirror else key_angle
    ref = ang_model if conv["phase_reference"] == "probe" else np.full(len(names), key_model)
    shift = ref - math.radians(conv["notch_angle_deg"])
    data: dict[str, Any] = {}
    for key, (_, family, _, _) in _VARIABLES.items():
        if key not in ds:
            continue
        v = _convert_units(ds[key], family, file, key)
        if key in ("amp_1x", "subsync_amp", "noise_1x"):
            v = v * scale
        if key == "phase_1x":
            v = np.mod(v + shift[None, :], TWO_PI)
        if key == "dc_gap" and conv["dc_reading"] == "gap":
            v = -v
        if ds[key].dims and ds[key].dims[0] == "speed":
            v = v[order]
        data[key] = v
    attrs = dict(ds.attrs)
    if "noise_1x" not in data:
        if "noise_1x" not in attrs:
            raise _err("is required: the 1-sigma noise of each 1X part [m] (an attribute, or "
                       "a variable over probe)", file, "noise_1x")
        data["noise_1x"] = np.full(len(names), _finite_number(attrs["noise_1x"], file,
                                                              "noise_1x") * scale)
    elif "noise_1x" in attrs:
        raise _err("is given both as an attribute and as a variable: keep one", file,
                   "noise_1x")
    else:
        data["noise_1x"] = np.broadcast_to(data["noise_1x"], (len(names),)).copy()
    attrs.pop("noise_1x", None)
    attrs.update(_CANONICAL)
    for k, (allowed, _) in CONVENTIONS.items():
        if allowed is None:
            attrs[k] = float(attrs[k])
    prior = attrs.get("converted_from")
    attrs["converted_from"] = prior if prior and conv == _CANONICAL else json.dumps(conv)
    attrs["sweep"] = "down" if sweep == "down" else attrs.get("sweep", "up")
    attrs["uqrotor_schema"] = SCHEMA
    for k in _TEXT_ATTRS:
        attrs[k] = str(attrs.get(k, "run" if k == "run" else ""))
    for k, v in provenance_attrs("").items():
        attrs.setdefault(k, v)
    attrs.setdefault("file", file)
    out = _assemble(speed[order], names, pos, ang_model, housing, data, attrs)
    return _validate(out, file)


# --------------------------------------------------------------------------- netCDF

def _read_text(path: Path, what: str) -> str:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise _err(f"cannot read the {what}: {exc.strerror}", path) from None
    if b"\x00" in raw[:4096] or raw.startswith((b"CDF", b"\x89HDF")):
        hint = " (a netCDF file? name it .nc)" if raw.startswith((b"CDF", b"\x89HDF")) else ""
        raise _err(f"is a binary file, not a {what} (UTF-8 text expected){hint}", path)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _err(f"is not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start}); "
                   f"a {what} must be UTF-8", path) from None


def _load_netcdf(path: Path) -> xr.Dataset:
    with path.open("rb") as fh:
        magic = fh.read(8)
    if not (magic.startswith(b"CDF") or magic.startswith(b"\x89HDF")):
        raise _err(f"is not a netCDF file (starts with {magic[:4]!r}); a run is a .nc file or "
                   "a CSV + TOML import", path)
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            ds = ds.load()
    except (OSError, ValueError) as exc:
        raise _err(f"could not be read as netCDF: {exc}", path) from None
    return to_canonical(ds, path)


# --------------------------------------------------------------------------- public loaders

def load_run(path: str | Path) -> xr.Dataset:
    """Load one run: a ``measurement/2`` netCDF file or a CSV + TOML import.

    Parameters
    ----------
    path : path-like
        ``RUN.nc``; or ``RUN.csv`` (sidecar ``RUN.toml`` beside it) or ``RUN.toml`` (its
        ``[run] data`` names the CSV, default ``RUN.csv``).

    Returns
    -------
    xarray.Dataset
        The canonical run (SI, model frame, zero-to-peak, speeds increasing).

    Raises
    ------
    MeasurementFileError
        Naming the file, the field and the value (also for binary or non-UTF-8 text, a
        sidecar of another kind, a missing file).
    """
    p = Path(path)
    if not p.is_file():
        raise _err("run file does not exist", p)
    suffix = p.suffix.lower()
    if suffix in (".nc", ".nc4", ".cdf"):
        return _load_netcdf(p)
    if suffix in (".csv", ".toml"):
        from uqrotor.diagnosis.measurement_import import load_import

        return load_import(p)
    raise _err(f"suffix {p.suffix!r} is not a run file: give RUN.nc (measurement/2) or a "
               "RUN.csv + RUN.toml import", p)


def load_runs(paths_or_datasets: Iterable[str | Path | xr.Dataset]) -> list[xr.Dataset]:
    """Load several runs of one rig and check that they are compatible.

    Parameters
    ----------
    paths_or_datasets : iterable of path-like or xarray.Dataset
        Files for :func:`load_run`, or datasets (converted with :func:`to_canonical`).

    Returns
    -------
    list of xarray.Dataset
        Canonical runs, in the given order.

    Raises
    ------
    MeasurementFileError
        A run fails to load, or :func:`check_compatible` fails.
    """
    runs = []
    for item in paths_or_datasets:
        if isinstance(item, xr.Dataset):
            runs.append(to_canonical(item, item.attrs.get("file", "")))
        else:
            runs.append(load_run(item))
    if not runs:
        raise _err("no run given", "<runs>")
    check_compatible(runs)
    return runs


def _label(ds: xr.Dataset) -> str:
    return str(ds.attrs.get("file") or ds.attrs.get("run") or "<dataset>")


def check_compatible(runs: Sequence[xr.Dataset], *, position_tol: float = 1e-3,
                     angle_tol_deg: float = 1.0) -> None:
    """Check that canonical runs can be diagnosed together (runs of one rig).

    Run names must be unique; the files' rotation directions must agree (a rig turns one
    way); a probe name used in several runs must have the same position (within
    ``position_tol`` m), sensing angle (``angle_tol_deg``) and housing. Probe *sets* may
    differ (see :func:`align_probes`).

    Raises
    ------
    MeasurementFileError
        Naming the second run's file, the field and both values.
    """
    seen_names: dict[str, str] = {}
    probes: dict[str, tuple[float, float, str, str]] = {}
    rotation = None
    for ds in runs:
        label = _label(ds)
        if ds.attrs.get("uqrotor_schema") != SCHEMA:
            raise _err(f"is not a canonical {SCHEMA} run", label, "uqrotor_schema")
        name = str(ds.attrs.get("run", ""))
        if name in seen_names:
            raise _err(f"run name {name!r} is also the name of {seen_names[name]}: names must "
                       "be unique within one diagnosis", label, "run")
        seen_names[name] = label
        rot = json.loads(ds.attrs.get("converted_from", "{}")).get("rotation", "ccw")
        if rotation is None:
            rotation = (rot, label)
        elif rot != rotation[0]:
            raise _err(f"rotation {rot!r} disagrees with {rotation[0]!r} of {rotation[1]}: "
                       "runs of one rig turn the same way", label, "rotation")
        for p, z, a, h in zip(ds["probe"].values, ds["probe_position"].values,
                              ds["probe_angle"].values, ds["probe_housing"].values,
                              strict=True):
            p, h = str(p), str(h)
            if p not in probes:
                probes[p] = (float(z), float(a), h, label)
                continue
            z0, a0, h0, first = probes[p]
            da = math.degrees(abs((a - a0 + math.pi) % TWO_PI - math.pi))
            if abs(z - z0) > position_tol:
                raise _err(f"probe {p!r} at {z:.6g} m, but at {z0:.6g} m in {first}", label,
                           "probe_position")
            if da > angle_tol_deg:
                raise _err(f"probe {p!r} at {math.degrees(a):.4g} deg, but at "
                           f"{math.degrees(a0):.4g} deg in {first}", label, "probe_angle")
            if h != h0:
                raise _err(f"probe {p!r} on housing {h!r}, but on {h0!r} in {first}", label,
                           "probe_housing")


def check_against_rig(runs: Sequence[xr.Dataset], rig_document: Mapping[str, Any],
                      rig_file: str = "<rig>", *, position_tol: float = 1e-3,
                      angle_tol_deg: float = 1.0) -> list[dict[str, Any]]:
    """Match the runs' probes with the rig's ``[[probes]]`` (by name).

    Parameters
    ----------
    runs : sequence of xarray.Dataset
        Canonical runs.
    rig_document : dict
        The parsed rig TOML.
    rig_file : str
        Named in errors.

    Returns
    -------
    list of dict
        Rig ``[[probes]]`` tables (``name``, ``position``, ``angle_deg``) of the measurement
        probes the rig lacks, to be added to the rig document.

    Raises
    ------
    MeasurementFileError
        A probe's position or angle disagrees with the rig's beyond the tolerances
        (1 mm / 1 deg), a ``probe_housing`` is not a bearing of the rig, or an added
        unbalance lies outside the rotor.
    """
    rig_probes = {str(p.get("name")): p for p in rig_document.get("probes", [])
                  if isinstance(p, Mapping)}
    bearings = {str(b.get("name")) for b in rig_document.get("bearings", [])
                if isinstance(b, Mapping)}
    length = sum(float(s.get("length", 0.0)) for s in
                 rig_document.get("shaft", {}).get("sections", []) if isinstance(s, Mapping))
    add: dict[str, dict[str, Any]] = {}
    for ds in runs:
        label = _label(ds)
        for p, z, a, h in zip(ds["probe"].values, ds["probe_position"].values,
                              ds["probe_angle"].values, ds["probe_housing"].values,
                              strict=True):
            p, h, z, a = str(p), str(h), float(z), float(a)
            if h and h not in bearings:
                raise _err(f"probe {p!r} is on housing {h!r}, which is not a bearing of the "
                           f"rig {rig_file} (bearings: {', '.join(sorted(bearings))})", label,
                           "probe_housing")
            if p in rig_probes:
                rp = rig_probes[p]
                rz = float(rp.get("position", math.nan))
                ra = math.radians(float(rp.get("angle_deg", math.nan)))
                da = math.degrees(abs((a - ra + math.pi) % TWO_PI - math.pi))
                if not abs(z - rz) <= position_tol:
                    raise _err(f"probe {p!r} at {z:.6g} m, but the rig {rig_file} has it at "
                               f"{rz:.6g} m (tolerance {position_tol:g} m)", label,
                               "probe_position")
                if not da <= angle_tol_deg:
                    raise _err(f"probe {p!r} at {math.degrees(a):.4g} deg (model frame), but "
                               f"the rig {rig_file} has {math.degrees(ra):.4g} deg (tolerance "
                               f"{angle_tol_deg:g} deg)", label, "probe_angle")
            elif p not in add:
                add[p] = {"name": p, "position": z, "angle_deg": math.degrees(a)}
        for i, u in enumerate(added_unbalances(ds)):
            if length > 0 and not (-1e-9 <= u["position"] <= length + 1e-9):
                raise _err(f"position {u['position']:g} m lies outside the rotor (0 to "
                           f"{length:g} m of {rig_file})", label,
                           f"added_unbalances[{i}].position")
    return list(add.values())


def align_probes(runs: Sequence[xr.Dataset]) -> list[xr.Dataset]:
    """Reindex canonical runs onto the union of their probes (first-seen order).

    A probe a run lacks becomes a NaN column of ``amp_1x`` / ``phase_1x`` (and of the
    other per-probe readings), with the geometry of the run that has it and the noise of
    that run (unused: the reading is missing).
    """
    check_compatible(runs)
    order: list[str] = []
    geom: dict[str, tuple] = {}
    for ds in runs:
        for i, p in enumerate(ds["probe"].values):
            p = str(p)
            if p not in geom:
                order.append(p)
                geom[p] = (float(ds["probe_position"].values[i]),
                           float(ds["probe_angle"].values[i]),
                           str(ds["probe_housing"].values[i]),
                           float(ds["noise_1x"].values[i]))
    out = []
    for ds in runs:
        have = [str(p) for p in ds["probe"].values]
        if have == order:
            out.append(ds)
            continue
        new = ds.reindex(probe=np.array(order, dtype=object))
        new = new.assign_coords(
            probe_position=("probe", [geom[p][0] for p in order],
                            ds["probe_position"].attrs),
            probe_angle=("probe", [geom[p][1] for p in order], ds["probe_angle"].attrs),
            probe_housing=("probe", np.array([geom[p][2] for p in order], dtype=object),
                           ds["probe_housing"].attrs))
        noise = new["noise_1x"].values.copy()
        for j, p in enumerate(order):
            if p not in have:
                noise[j] = geom[p][3]
        new["noise_1x"] = ("probe", noise, ds["noise_1x"].attrs)
        out.append(new)
    return out


# --------------------------------------------------------------------------- accessors

def complex_1x(run: xr.Dataset) -> np.ndarray:
    """The 1X readings ``amp_1x exp(-i phase_1x)`` [m], (n_speed, n_probe), NaN = missing."""
    return run["amp_1x"].values * np.exp(-1j * run["phase_1x"].values)


def slow_roll_mask(run: xr.Dataset) -> np.ndarray:
    """True at the slow-roll speeds (``speed_rpm <= attrs['slow_roll_max_rpm']``)."""
    return run["speed_rpm"].values <= float(run.attrs["slow_roll_max_rpm"]) * (1 + 1e-12)


def added_unbalances(run: xr.Dataset) -> list[dict[str, float]]:
    """The run's added unbalances ``[{mass_radius [kg m], angle_deg, position [m]}]``."""
    return json.loads(run.attrs.get("added_unbalances", "[]"))


# --------------------------------------------------------------------------- writer

def _file_form(run: xr.Dataset, conv: Mapping[str, Any]) -> xr.Dataset:
    """Canonical run -> the same run in the file conventions ``conv`` (inverse of
    :func:`to_canonical`; SI units)."""
    mirror = conv["rotation"] == "cw"
    ang_model = run["probe_angle"].values
    ang_file = np.mod(math.pi - ang_model, TWO_PI) if mirror else ang_model
    key_angle = math.radians(conv["keyphasor_angle_deg"])
    key_model = (math.pi - key_angle) if mirror else key_angle
    ref = ang_model if conv["phase_reference"] == "probe" else np.full(ang_model.size,
                                                                       key_model)
    shift = ref - math.radians(conv["notch_angle_deg"])
    scale = 2.0 if conv["amplitude"] == "peak-to-peak" else 1.0
    out = run.copy(deep=True)
    out = out.assign_coords(probe_angle=("probe", ang_file, run["probe_angle"].attrs))
    out["phase_1x"] = (("speed", "probe"), np.mod(run["phase_1x"].values - shift[None, :],
                                                  TWO_PI), run["phase_1x"].attrs)
    for key in ("amp_1x", "subsync_amp", "noise_1x"):
        if key in out:
            out[key] = out[key] * scale
            out[key].attrs = dict(run[key].attrs)
    if "dc_gap" in out and conv["dc_reading"] == "gap":
        out["dc_gap"] = -out["dc_gap"]
        out["dc_gap"].attrs = dict(run["dc_gap"].attrs)
    if run.attrs.get("sweep") == "down":
        out = out.isel(speed=slice(None, None, -1))
    out.attrs.update({k: conv[k] for k in CONVENTIONS})
    out.attrs.pop("converted_from", None)
    return out


def write_run(run: xr.Dataset, path: str | Path, *, rotation: str = "ccw",
              phase_reference: str = "keyphasor", keyphasor_angle_deg: float = 0.0,
              notch_angle_deg: float = 0.0, amplitude: str = "zero-to-peak",
              dc_reading: str = "position") -> list[Path]:
    """Write a canonical run as ``measurement/2`` netCDF or as a CSV + TOML import.

    The conventions (see :data:`CONVENTIONS` and ``docs/design/measurement.md``) say how
    the *file* states its readings; :func:`load_run` of the written file returns ``run``
    again (to round-off: the CSV holds 1e-6 um / 1e-6 deg). ``keyphasor_angle_deg`` is in
    the file's own frame (for ``rotation = "cw"``: the machine as it is, seen from the
    drive end).

    Parameters
    ----------
    run : xarray.Dataset
        A canonical run (:func:`run_dataset`, :func:`load_run`).
    path : path-like
        ``RUN.nc``, or ``RUN.csv`` / ``RUN.toml`` (both are written).

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    from uqrotor.storage.netcdf import write_dataset

    conv = {"rotation": rotation, "phase_reference": phase_reference,
            "keyphasor_angle_deg": keyphasor_angle_deg, "notch_angle_deg": notch_angle_deg,
            "amplitude": amplitude, "dc_reading": dc_reading}
    conv = {k: _convention(conv, k, "write_run") for k in CONVENTIONS}
    canon = to_canonical(run, run.attrs.get("file", ""))
    file_run = _file_form(canon, conv)
    p = Path(path)
    if p.suffix.lower() in (".csv", ".toml"):
        from uqrotor.diagnosis.measurement_import import write_import

        return write_import(file_run, p, conv)
    if p.suffix.lower() != ".nc":
        raise _err(f"suffix {p.suffix!r}: write RUN.nc or RUN.csv (+ RUN.toml)", p)
    file_run.attrs["file"] = p.name
    for k in PROVENANCE_KEYS:
        file_run.attrs[k] = str(file_run.attrs.get(k, ""))
    return [write_dataset(file_run, p)]
