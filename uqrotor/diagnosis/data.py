"""Measured datasets: a CSV of readings plus a TOML/JSON sidecar, loaded into xarray.

A measurement is two files side by side (docs/design/diagnosis.md)::

    locus.csv    speed_rpm, x_m, y_m[, sigma_m]                       (kind static_locus)
    runup.csv    speed_rpm, amp_x_m, phase_x_deg, amp_y_m, phase_y_deg[, sigma_m]
                                                                     (kind unbalance_response)
    locus.toml   [measurement] kind, bearing / rig, probe(s), noise_m, ...

Every column name ends in its unit (``_m``, ``_mm``, ``_um``; ``_deg``, ``_rad``; ``_rpm``,
``_hz``, ``_rad_s``); values are converted to SI on reading. Static positions are the
journal centre relative to the bush centre in the global frame (x horizontal, y up,
docs/design/frames.md); 1X amplitudes are zero-to-peak unless the sidecar says
``amplitude = "peak-to-peak"``; phases are lags behind the once-per-turn reference. ``noise_m``
(or a ``sigma`` column) is the 1-sigma noise of each measured component: of x and of y for a
locus, of the in-phase and the quadrature part of each 1X phasor for a response.

Every problem raises :class:`MeasurementFileError` (a :class:`~uqrotor.errors.ConfigError`
and a :class:`~uqrotor.errors.DataFileError`) naming the file, the column or key, the value
and what is allowed.
"""

from __future__ import annotations

import csv
import io
import json
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from uqrotor.errors import MeasurementFileError
from uqrotor.validation import read_text_file

__all__ = [
    "KINDS",
    "COLUMNS",
    "SIDECAR_KEYS",
    "MeasurementFileError",
    "load_measurement",
    "write_measurement",
    "measurement_dataset",
]

#: measurement kinds and their required / optional column quantities
KINDS = ("static_locus", "unbalance_response")
COLUMNS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "static_locus": (("speed", "x", "y"), ("sigma",)),
    "unbalance_response": (("speed", "amp_x", "phase_x", "amp_y", "phase_y"), ("sigma",)),
}
#: quantity -> (unit family); unit family -> {unit suffix: factor to SI}
_FAMILY = {"speed": "speed", "x": "length", "y": "length", "sigma": "length",
           "amp_x": "length", "amp_y": "length", "phase_x": "angle", "phase_y": "angle"}
_UNITS = {
    "length": {"m": 1.0, "mm": 1e-3, "um": 1e-6},
    "angle": {"deg": math.pi / 180.0, "rad": 1.0},
    "speed": {"rpm": 2.0 * math.pi / 60.0, "hz": 2.0 * math.pi, "rad_s": 1.0},
}
_SI = {"length": "m", "angle": "rad", "speed": "rad/s"}

#: allowed keys of the sidecar [measurement] table -> meaning
SIDECAR_KEYS = {
    "kind": "'static_locus' or 'unbalance_response'",
    "bearing": "bearing TOML file ([bearing] table), relative to the sidecar (static_locus)",
    "rig": "rig TOML file, relative to the sidecar (unbalance_response)",
    "load_N": "[Wx, Wy] static load applied to the journal [N] (static_locus; default: "
              "the bearing file's [operating] load, downward)",
    "probe": "probe description (static_locus), e.g. 'eddy-current pair at bearing 1'",
    "probe_x": "rig probe name of the x column (unbalance_response)",
    "probe_y": "rig probe name of the y column (unbalance_response)",
    "noise_m": "1-sigma noise of each measured component [m] (unless a sigma column)",
    "amplitude": "'zero-to-peak' (default) or 'peak-to-peak' (unbalance_response)",
    "bearing_model": "'finite' or 'short': override the film model of the config",
    "description": "free text",
    "source": "where the data come from (free text)",
}


def _err(msg: str, file: Path | str, key: str | None = None) -> MeasurementFileError:
    return MeasurementFileError(msg, file=str(file), key=key)


def _sidecar_path(csv_path: Path) -> Path:
    for ext in (".toml", ".json"):
        p = csv_path.with_suffix(ext)
        if p.exists():
            return p
    raise _err("no sidecar found: expected a .toml or .json file with the same name "
               f"({csv_path.with_suffix('.toml').name})", csv_path)


def _read_sidecar(path: Path) -> tuple[dict[str, Any], str]:
    text = read_text_file(path, "sidecar", error=MeasurementFileError)
    try:
        data = json.loads(text) if path.suffix == ".json" else tomllib.loads(text)
    except (tomllib.TOMLDecodeError, json.JSONDecodeError) as exc:
        raise _err(f"is not valid {path.suffix[1:].upper()}: {exc}", path) from None
    if not isinstance(data, dict):
        raise _err(f"must be a JSON object with a \"measurement\" object (keys: "
                   f"{', '.join(SIDECAR_KEYS)}), got a JSON {type(data).__name__}", path)
    table = data.get("measurement")
    if not isinstance(table, dict):
        raise _err("must contain a [measurement] table (keys: " + ", ".join(SIDECAR_KEYS)
                   + ")", path, "measurement")
    return table, text


def _meta(table: dict[str, Any], path: Path) -> dict[str, Any]:
    """Validate the [measurement] table; config paths are resolved against the sidecar."""
    for key in table:
        if key not in SIDECAR_KEYS:
            raise _err(f"is not a measurement key (allowed: {', '.join(SIDECAR_KEYS)})", path,
                       f"measurement.{key}")
    kind = table.get("kind")
    if kind not in KINDS:
        raise _err(f"must be one of {', '.join(map(repr, KINDS))}, got {kind!r}", path,
                   "measurement.kind")
    meta: dict[str, Any] = {"kind": kind}
    cfg_key = "bearing" if kind == "static_locus" else "rig"
    other = "rig" if kind == "static_locus" else "bearing"
    if other in table:
        raise _err(f"is not used by kind {kind!r} (give '{cfg_key}')", path,
                   f"measurement.{other}")
    cfg = table.get(cfg_key)
    if not isinstance(cfg, str) or not cfg:
        raise _err(f"must name the {cfg_key} TOML file, got {cfg!r}", path,
                   f"measurement.{cfg_key}")
    cfg_path = (path.parent / cfg).resolve()
    if not cfg_path.is_file():
        raise _err(f"file does not exist: {cfg_path}", path, f"measurement.{cfg_key}")
    meta["config_file"] = str(cfg_path)
    meta["config_key"] = cfg_key
    if kind == "static_locus":
        for key in ("probe_x", "probe_y", "amplitude"):
            if key in table:
                raise _err("is only used by kind 'unbalance_response'", path,
                           f"measurement.{key}")
        load = table.get("load_N")
        if load is not None:
            ok = (isinstance(load, list) and len(load) == 2
                  and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                          and math.isfinite(v) for v in load) and math.hypot(*load) > 0)
            if not ok:
                raise _err(f"must be [Wx, Wy] in N, finite, not both zero, got {load!r}",
                           path, "measurement.load_N")
            meta["load"] = [float(load[0]), float(load[1])]
        meta["probe"] = str(table.get("probe", ""))
    else:
        if "load_N" in table:
            raise _err("is only used by kind 'static_locus' (the rig gives the loads)", path,
                       "measurement.load_N")
        for key in ("probe_x", "probe_y"):
            name = table.get(key)
            if not isinstance(name, str) or not name:
                raise _err(f"must name a probe of the rig, got {name!r}", path,
                           f"measurement.{key}")
            meta[key] = name
        amp = table.get("amplitude", "zero-to-peak")
        if amp not in ("zero-to-peak", "peak-to-peak"):
            raise _err(f"must be 'zero-to-peak' or 'peak-to-peak', got {amp!r}", path,
                       "measurement.amplitude")
        meta["amplitude"] = amp
    model = table.get("bearing_model")
    if model is not None and model not in ("finite", "short"):
        raise _err(f"must be 'finite' or 'short', got {model!r}", path,
                   "measurement.bearing_model")
    meta["bearing_model"] = model or ""
    noise = table.get("noise_m")
    if noise is not None:
        if (isinstance(noise, bool) or not isinstance(noise, (int, float))
                or not (math.isfinite(noise) and noise > 0)):
            raise _err(f"must be a finite number > 0 m, got {noise!r}", path,
                       "measurement.noise_m")
        meta["noise"] = float(noise)
    for key in ("description", "source"):
        meta[key] = str(table.get(key, ""))
    return meta


def _parse_header(names: list[str], kind: str, file: Path) -> dict[str, tuple[int, float]]:
    """Column index and SI factor of each quantity, from ``<quantity>_<unit>`` names."""
    required, optional = COLUMNS[kind]
    quantities = sorted(required + optional, key=len, reverse=True)
    found: dict[str, tuple[int, float]] = {}
    for i, raw in enumerate(names):
        name = raw.strip().lower()
        for q in quantities:
            if name.startswith(q + "_"):
                unit = name[len(q) + 1:]
                family = _UNITS[_FAMILY[q]]
                if unit not in family:
                    raise _err(f"unit {unit!r} is not allowed for {q}; allowed: "
                               + ", ".join(f"{q}_{u}" for u in family), file,
                               f"column {raw.strip()!r}")
                if q in found:
                    raise _err(f"quantity {q} is given twice", file, f"column {raw.strip()!r}")
                found[q] = (i, family[unit])
                break
        else:
            allowed = ", ".join(f"{q}_<{'|'.join(_UNITS[_FAMILY[q]])}>"
                                for q in required + optional)
            raise _err(f"is not a column of kind {kind!r} (allowed: {allowed})", file,
                       f"column {raw.strip()!r}")
    for q in required:
        if q not in found:
            units = "|".join(_UNITS[_FAMILY[q]])
            raise _err(f"required column {q}_<{units}> is missing (header: "
                       f"{', '.join(n.strip() for n in names)})", file, f"column {q}")
    return found


def _read_csv(path: Path, kind: str) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    text = read_text_file(path, "data file", error=MeasurementFileError)
    if "\x00" in text:
        raise _err("data file must be a CSV text file, got NUL bytes (a binary file)", path)
    rows = [r for r in csv.reader(io.StringIO(text, newline=""))
            if r and not r[0].lstrip().startswith("#")]
    if len(rows) < 2:
        raise _err("must have a header line and at least one data line", path)
    header = rows[0]
    cols = _parse_header(header, kind, path)
    values = {q: np.empty(len(rows) - 1) for q in cols}
    for r, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise _err(f"line {r} has {len(row)} fields, the header has {len(header)}", path)
        for q, (i, factor) in cols.items():
            text = row[i].strip()
            try:
                v = float(text)
            except ValueError:
                v = math.nan
            if not math.isfinite(v):
                raise _err(f"line {r} must be a finite number, got {text!r}", path,
                           f"column {header[i].strip()!r}")
            values[q][r - 2] = v * factor
    names = {q: header[i].strip() for q, (i, _) in cols.items()}
    return values, names


def _check_values(values: dict[str, np.ndarray], names: dict[str, str], path: Path) -> None:
    speed = values["speed"]
    if np.any(speed <= 0):
        i = int(np.argmax(speed <= 0))
        raise _err(f"speeds must be > 0, got {speed[i]:g} rad/s at data line {i + 1}", path,
                   f"column {names['speed']!r}")
    if speed.size > 1 and np.any(np.diff(speed) <= 0):
        i = int(np.argmax(np.diff(speed) <= 0))
        raise _err(f"speeds must be strictly increasing, got {speed[i]:g} then "
                   f"{speed[i + 1]:g} rad/s at data lines {i + 1}-{i + 2}", path,
                   f"column {names['speed']!r}")
    for q in ("amp_x", "amp_y"):
        if q in values and np.any(values[q] < 0):
            i = int(np.argmax(values[q] < 0))
            raise _err(f"amplitudes must be >= 0, got {values[q][i]:g} m at data line {i + 1}",
                       path, f"column {names[q]!r}")
    if "sigma" in values and np.any(values["sigma"] <= 0):
        i = int(np.argmax(values["sigma"] <= 0))
        raise _err(f"sigma must be > 0, got {values['sigma'][i]:g} m at data line {i + 1}",
                   path, f"column {names['sigma']!r}")


def measurement_dataset(kind: str, speeds, values: np.ndarray, sigma, meta: dict[str, Any],
                        config_text: str = "", file: str = "") -> xr.Dataset:
    """Build the measurement dataset (``measurement/1``) from SI arrays.

    Parameters
    ----------
    kind : {'static_locus', 'unbalance_response'}
    speeds : (n,) array_like
        Speeds [rad/s], strictly increasing.
    values : (n, 2) ndarray
        Static: journal position (x, y) [m]. Response: complex 1X phasors of the x and y
        probes [m], zero-to-peak, ``x(t) = Re(X exp(i Omega t))``.
    sigma : float or (n,) array_like
        1-sigma noise of each component [m].
    meta : dict
        Validated sidecar fields (``config_file``, ``probe_x``, ``noise``, ...).
    """
    s = np.asarray(speeds, dtype=float)
    v = np.asarray(values)
    sig = np.broadcast_to(np.asarray(sigma, dtype=float), s.shape).copy()
    coords = {"speed": ("speed", s, {"units": "rad/s", "long_name": "speed"}),
              "speed_rpm": ("speed", s * 30.0 / math.pi, {"units": "rpm",
                                                          "long_name": "speed"}),
              "direction": ["x", "y"]}
    data: dict[str, Any] = {"sigma": ("speed", sig, {"units": "m", "long_name":
                                                     "1-sigma noise of each component"})}
    if kind == "static_locus":
        data["position"] = (("speed", "direction"), v.real.astype(float),
                            {"units": "m", "long_name": "journal centre relative to the bush "
                                                        "centre (measured)"})
    else:
        data["amplitude"] = (("speed", "direction"), np.abs(v),
                             {"units": "m", "long_name": "1X amplitude, zero-to-peak"})
        data["phase_lag"] = (("speed", "direction"), np.mod(-np.angle(v), 2 * math.pi),
                             {"units": "rad", "long_name": "1X phase lag behind the "
                                                           "once-per-turn reference"})
    attrs = {"uqrotor_schema": "measurement/1", "kind": kind, "file": file,
             "config_text": config_text}
    for key, val in meta.items():
        if key == "kind":
            continue
        attrs[key] = json.dumps(val) if isinstance(val, list) else val
    return xr.Dataset(data, coords=coords, attrs=attrs)


def load_measurement(path: str | Path, sidecar: str | Path | None = None) -> xr.Dataset:
    """Read a measured CSV and its sidecar into a ``measurement/1`` dataset (SI units).

    Parameters
    ----------
    path : path-like
        The CSV file (header of ``<quantity>_<unit>`` names, see the module docstring).
    sidecar : path-like, optional
        The TOML/JSON sidecar; default: the CSV path with ``.toml`` (or ``.json``).

    Returns
    -------
    xarray.Dataset
        Over ``speed`` (rad/s; ``speed_rpm`` also) and ``direction`` (x, y): ``position``
        (m) for a static locus, or ``amplitude`` (m, zero-to-peak) and ``phase_lag`` (rad)
        for a response; ``sigma`` (m). ``attrs``: ``kind``, ``config_file``, probes,
        ``noise``, ``bearing_model``, ``config_text`` (the sidecar text).

    Raises
    ------
    MeasurementFileError
        Naming the file, the column or key, the value and what is allowed.
    """
    csv_path = Path(path)
    if not csv_path.is_file():
        raise _err("data file does not exist", csv_path)
    side = Path(sidecar) if sidecar is not None else _sidecar_path(csv_path)
    table, text = _read_sidecar(side)
    meta = _meta(table, side)
    values, names = _read_csv(csv_path, meta["kind"])
    _check_values(values, names, csv_path)
    if "sigma" in values:
        sigma = values["sigma"]
    elif "noise" in meta:
        sigma = np.full(values["speed"].shape, meta["noise"])
    else:
        raise _err("must be given (or a sigma_<unit> column in the CSV): the noise level "
                   "normalises the residuals", side, "measurement.noise_m")
    if meta["kind"] == "static_locus":
        vals = np.column_stack([values["x"], values["y"]])
    else:
        scale = 0.5 if meta["amplitude"] == "peak-to-peak" else 1.0
        vals = np.column_stack([
            scale * values["amp_x"] * np.exp(-1j * values["phase_x"]),
            scale * values["amp_y"] * np.exp(-1j * values["phase_y"])])
    return measurement_dataset(meta["kind"], values["speed"], vals, sigma, meta,
                               config_text=text, file=str(csv_path))


def _toml_value(v: Any) -> str:
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(float(v)) if isinstance(v, float) else str(v)


def write_measurement(ds: xr.Dataset, path: str | Path, *, config: str,
                      extra: dict[str, Any] | None = None) -> tuple[Path, Path]:
    """Write a ``measurement/1`` dataset as CSV (SI units in the header) plus TOML sidecar.

    Parameters
    ----------
    ds : xarray.Dataset
        As returned by :func:`load_measurement` or :mod:`uqrotor.diagnosis.synthetic`.
    path : path-like
        The CSV path; the sidecar is written next to it with ``.toml``.
    config : str
        The bearing/rig file as it should appear in the sidecar (relative to it).
    extra : dict, optional
        More sidecar keys (``description``, ``source``).

    Returns
    -------
    (Path, Path)
        The CSV and sidecar paths.
    """
    p = Path(path)
    kind = ds.attrs["kind"]
    rpm = ds["speed_rpm"].values
    sigma = ds["sigma"].values
    if kind == "static_locus":
        pos = ds["position"].values
        header = "speed_rpm,x_m,y_m,sigma_m"
        lines = [f"{r:.6g},{x:.6e},{y:.6e},{s:.4e}" for r, (x, y), s in zip(rpm, pos, sigma,
                                                                        strict=True)]
    else:
        amp, ph = ds["amplitude"].values, np.degrees(ds["phase_lag"].values)
        header = "speed_rpm,amp_x_m,phase_x_deg,amp_y_m,phase_y_deg,sigma_m"
        lines = [f"{r:.6g},{a[0]:.6e},{f[0]:.4f},{a[1]:.6e},{f[1]:.4f},{s:.4e}"
                 for r, a, f, s in zip(rpm, amp, ph, sigma, strict=True)]
    p.write_text(header + "\n" + "\n".join(lines) + "\n", encoding="utf-8")
    table: dict[str, Any] = {"kind": kind,
                             ("bearing" if kind == "static_locus" else "rig"): config}
    for key in ("probe", "probe_x", "probe_y", "bearing_model"):
        if ds.attrs.get(key):
            table[key] = ds.attrs[key]
    if kind == "static_locus" and ds.attrs.get("load"):
        table["load_N"] = json.loads(ds.attrs["load"])
    if "noise" in ds.attrs:
        table["noise_m"] = float(ds.attrs["noise"])
    table.update(extra or {})
    side = p.with_suffix(".toml")
    body = "\n".join(f"{k} = {_toml_value(v)}" for k, v in table.items())
    side.write_text("[measurement]\n" + body + "\n", encoding="utf-8")
    return p, side
