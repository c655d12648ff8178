"""CSV + TOML import and export of ``measurement/2`` runs (docs/design/measurement.md).

``RUN.toml`` holds the metadata (``[run]`` name, conventions, noise and scalar readings with
the unit in the key name, ``[[probes]]``, ``[[added_unbalances]]``), ``RUN.csv`` one row per
speed with ``<quantity>_<unit>`` columns. :func:`load_import` reads the pair into the file
form and hands it to :func:`uqrotor.diagnosis.measurement.to_canonical`;
:func:`write_import` writes a run in a given convention. Use
:func:`uqrotor.diagnosis.measurement.load_run` / ``write_run``, which call these.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from uqrotor.diagnosis.measurement import (
    CONVENTIONS,
    SCHEMA,
    UNITS,
    _check_readings,
    _err,
    _finite_number,
    _is_number,
    _probe_table,
    _read_text,
    _unbalance_list,
    to_canonical,
)
from uqrotor.storage.provenance import provenance_attrs

__all__ = ["RUN_KEYS", "load_import", "write_import"]

#: [run] keys of the TOML import -> unit family (None: no unit suffix)
RUN_KEYS: dict[str, str | None] = {
    "name": None, "data": None, "description": None, "source": None,
    "rotation": None, "phase_reference": None, "keyphasor_angle_deg": None,
    "notch_angle_deg": None, "amplitude": None, "dc_reading": None,
    "noise_1x": "length", "noise_dc_gap": "length", "noise_subsync_freq": "frequency",
    "noise_onset_speed": "speed", "onset_speed": "speed", "slow_roll_max": "speed",
    "oil_supply_temperature": "temperature",
}
_SUFFIXES = {"length": ("m", "mm", "um", "mil"), "speed": ("rpm", "hz", "rad_s"),
             "frequency": ("hz",), "temperature": ("c",), "angle": ("deg", "rad")}
_PROBE_QUANTITIES = {"subsync_amp": "length", "amp": "length", "phase": "angle",
                     "dc": "length"}
_TABLES = ("run", "probes", "added_unbalances")


def _unit_key(key: str, file, where: str) -> tuple[str, float | None]:
    """``noise_1x_um`` -> ('noise_1x', factor); keys without units -> (key, None)."""
    if key in RUN_KEYS and RUN_KEYS[key] is None:
        return key, None
    for base, family in RUN_KEYS.items():
        if family and key.startswith(base + "_"):
            unit = key[len(base) + 1:]
            if unit not in _SUFFIXES[family]:
                raise _err(f"unit {unit!r} is not allowed; allowed: "
                           + ", ".join(f"{base}_{u}" for u in _SUFFIXES[family]), file,
                           f"{where}.{key}")
            return base, (0.0 if family == "temperature" else
                          UNITS[family]["rad_s" if unit == "rad_s" else unit])
    allowed = [k if f is None else f"{k}_<{'|'.join(_SUFFIXES[f])}>"
               for k, f in RUN_KEYS.items()]
    raise _err(f"is not a [run] key (allowed: {', '.join(allowed)})", file, f"{where}.{key}")


def _read_sidecar(path: Path) -> tuple[dict[str, Any], str]:
    if path.suffix.lower() != ".toml":
        raise _err(f"the run sidecar must be a .toml file, got {path.suffix!r}", path)
    text = _read_text(path, "TOML run sidecar")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _err(f"is not valid TOML: {exc}", path) from None
    if "run" not in doc:
        if "measurement" in doc:
            raise _err("is a measurement/1 sidecar ([measurement] table), not a run: load it "
                       "with uqrotor.diagnosis.data.load_measurement", path, "measurement")
        if "rig" in doc or "bearings" in doc or "shaft" in doc:
            raise _err("is a rig file, not a run sidecar (a run has [run] and [[probes]])",
                       path, "rig")
        if "bearing" in doc:
            raise _err("is a bearing file, not a run sidecar (a run has [run] and "
                       "[[probes]])", path, "bearing")
        raise _err("must contain a [run] table (and [[probes]])", path, "run")
    for key in doc:
        if key not in _TABLES:
            raise _err(f"is not a table of a run sidecar (allowed: {', '.join(_TABLES)})",
                       path, key)
    if not isinstance(doc["run"], dict):
        raise _err("must be a table", path, "run")
    return doc, text


def _parse_csv_header(header: list[str], probes: list[str], file
                      ) -> tuple[dict[tuple[str, str], tuple[int, float]], tuple[int, float]]:
    """Column index and SI factor of each (probe, quantity) and of the speed column."""
    cols: dict[tuple[str, str], tuple[int, float]] = {}
    speed = None
    by_len = sorted(probes, key=len, reverse=True)
    globals_ = {"subsync_freq_hz": ("", "subsync_freq", 1.0),
                "oil_supply_temperature_c": ("", "oil_supply_temperature", 0.0)}
    for i, raw in enumerate(header):
        name = raw.strip()
        low = name.lower()
        key = f"column {name!r}"
        if low.startswith("speed_"):
            unit = low[len("speed_"):]
            if unit not in _SUFFIXES["speed"]:
                raise _err(f"unit {unit!r} is not allowed for speed; allowed: speed_rpm, "
                           "speed_hz, speed_rad_s", file, key)
            if speed is not None:
                raise _err("speed is given twice", file, key)
            speed = (i, UNITS["speed"][unit])
            continue
        if low in globals_:
            _, q, f = globals_[low]
            if ("", q) in cols:
                raise _err(f"{q} is given twice", file, key)
            cols[("", q)] = (i, f)
            continue
        probe = next((p for p in by_len if name.startswith(p + "_")), None)
        if probe is None:
            raise _err("is neither speed_<unit>, subsync_freq_hz, oil_supply_temperature_c "
                       "nor <probe>_<amp|phase|dc|subsync_amp>_<unit> of a probe of the "
                       f"sidecar (probes: {', '.join(probes)})", file, key)
        rest = name[len(probe) + 1:].lower()
        for q, family in _PROBE_QUANTITIES.items():
            if rest.startswith(q + "_"):
                unit = rest[len(q) + 1:]
                if unit not in _SUFFIXES[family]:
                    raise _err(f"unit {unit!r} is not allowed for {q}; allowed: "
                               + ", ".join(f"{probe}_{q}_{u}" for u in _SUFFIXES[family]),
                               file, key)
                if (probe, q) in cols:
                    raise _err(f"{q} of probe {probe!r} is given twice", file, key)
                cols[(probe, q)] = (i, UNITS[family][unit])
                break
        else:
            raise _err(f"quantity {rest!r} of probe {probe!r} is not one of amp_<unit>, "
                       "phase_<unit>, dc_<unit>, subsync_amp_<unit>", file, key)
    if speed is None:
        raise _err("required column speed_<rpm|hz|rad_s> is missing", file, "column speed")
    for p in probes:
        for q in ("amp", "phase"):
            if (p, q) not in cols:
                raise _err(f"probe {p!r} of the sidecar has no {p}_{q}_<unit> column (a "
                           "missing probe is a column of empty cells)", file,
                           f"column {p}_{q}")
    return cols, speed


def _cell(text: str, r: int, column: str, path: Path) -> float:
    """One CSV cell: a finite number, or NaN for an empty / 'nan' / 'na' cell (missing)."""
    cell = text.strip()
    if cell == "" or cell.lower() in ("nan", "na"):
        return math.nan
    try:
        v = float(cell)
    except ValueError:
        raise _err(f"data line {r + 1} must be a number or empty (missing), got {cell!r}",
                   path, f"column {column.strip()!r}") from None
    if not math.isfinite(v):
        raise _err(f"data line {r + 1} must be finite or empty, got {cell!r}", path,
                   f"column {column.strip()!r}")
    return v


def _read_csv(path: Path, probes: list[str]) -> tuple[dict[tuple[str, str], np.ndarray],
                                                     np.ndarray, str]:
    text = _read_text(path, "CSV data file")
    rows = [r for r in csv.reader(io.StringIO(text))
            if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")]
    if len(rows) < 2:
        raise _err("must have a header line and at least one data line", path)
    header = rows[0]
    cols, (si, sf) = _parse_csv_header(header, probes, path)
    n = len(rows) - 1
    out = {k: np.empty(n) for k in cols}
    speed = np.empty(n)
    for r, row in enumerate(rows[1:]):
        if len(row) != len(header):
            raise _err(f"data line {r + 1} has {len(row)} fields, the header has "
                       f"{len(header)}", path)
        v = _cell(row[si], r, header[si], path)
        if math.isnan(v):
            raise _err(f"data line {r + 1} has no speed", path, f"column {header[si].strip()!r}")
        speed[r] = v * sf
        for k, (i, f) in cols.items():
            v = _cell(row[i], r, header[i], path)
            out[k][r] = v if k[1] == "oil_supply_temperature" else v * f
    return out, speed, hashlib.sha256(text.encode("utf-8")).hexdigest()


def load_import(path: Path) -> xr.Dataset:
    """CSV + TOML import (``path`` is either file) -> canonical run."""
    if path.suffix.lower() == ".csv":
        _read_text(path, "CSV data file")               # binary / non-UTF-8: say so first
        side = path.with_suffix(".toml")
        if not side.is_file():
            raise _err(f"no run sidecar found: expected {side.name} beside the CSV", path)
        csv_path = path
    else:
        side, csv_path = path, None
    doc, text = _read_sidecar(side)
    run: dict[str, Any] = {}
    for key, val in doc["run"].items():
        base, factor = _unit_key(key, side, "run")
        if base in run:
            raise _err(f"{base} is given twice (with two units)", side, f"run.{key}")
        if factor is None:
            run[base] = val
        else:
            v = _finite_number(val, side, f"run.{key}") if base != "onset_speed" or not (
                _is_number(val) and math.isnan(float(val))) else math.nan
            run[base] = v if base == "oil_supply_temperature" else v * factor
    data_name = run.pop("data", None)
    if csv_path is None:
        if data_name is not None and not isinstance(data_name, str):
            raise _err(f"must be the CSV file name, got {data_name!r}", side, "run.data")
        csv_path = (side.parent / data_name) if data_name else side.with_suffix(".csv")
        if not csv_path.is_file():
            raise _err(f"data file does not exist: {csv_path}", side, "run.data")
    elif data_name is not None and (side.parent / str(data_name)).resolve() != csv_path.resolve():
        raise _err(f"names {data_name!r}, not the CSV given ({csv_path.name})", side, "run.data")
    raw_probes = doc.get("probes")
    if not isinstance(raw_probes, list):
        raise _err("must be an array of tables [[probes]] (name, position, angle_deg, "
                   "housing)", side, "probes")
    probe_noise: dict[str, float] = {}
    plain = []
    for i, p in enumerate(raw_probes):
        if not isinstance(p, dict):
            raise _err(f"must be a table, got {p!r}", side, f"probes[{i}]")
        q = {}
        for k, v in p.items():
            if k.startswith("noise_1x_"):
                unit = k[len("noise_1x_"):]
                if unit not in _SUFFIXES["length"]:
                    raise _err(f"unit {unit!r} is not allowed; allowed: noise_1x_"
                               + ", noise_1x_".join(_SUFFIXES["length"]), side,
                               f"probes[{i}].{k}")
                probe_noise[str(p.get("name"))] = _finite_number(
                    v, side, f"probes[{i}].{k}", positive=True) * UNITS["length"][unit]
            elif k in ("angle", "noise_1x"):
                raise _err("is not a probe key of the TOML import (allowed: name, position "
                           "[m], angle_deg, housing, noise_1x_<m|mm|um|mil>)", side,
                           f"probes[{i}].{k}")
            else:
                q[k] = v
        plain.append(q)
    names, pos, ang, housing = _probe_table(plain, side)
    for p in probe_noise:
        if p not in names:
            raise _err(f"noise given for unknown probe {p!r}", side, "probes")
    conv = {}
    for k in CONVENTIONS:
        if k in run:
            conv[k] = run.pop(k)
    scalars = {k: run.pop(k) for k in list(run) if k in ("noise_1x", "noise_dc_gap",
                                                        "noise_subsync_freq",
                                                        "noise_onset_speed", "onset_speed",
                                                        "slow_roll_max",
                                                        "oil_supply_temperature")}
    for k in ("name", "description", "source"):
        if k in run and not isinstance(run[k], str):
            raise _err(f"must be a string, got {run[k]!r}", side, f"run.{k}")
    unbalances = _unbalance_list(doc.get("added_unbalances", []), side, "added_unbalances")
    values, speed, digest = _read_csv(csv_path, names)
    n, m = speed.size, len(names)
    amp = np.column_stack([values[(p, "amp")] for p in names])
    phase = np.column_stack([values[(p, "phase")] for p in names])
    _check_readings(amp, phase, names, speed * 30 / math.pi, csv_path,
                    lambda p, key: f"column {p}_{'amp' if key == 'amp_1x' else 'phase'}")
    data: dict[str, Any] = {"amp_1x": (("speed", "probe"), amp),
                            "phase_1x": (("speed", "probe"), phase)}
    for q, var in (("dc", "dc_gap"), ("subsync_amp", "subsync_amp")):
        if any((p, q) in values for p in names):
            data[var] = (("speed", "probe"), np.column_stack(
                [values.get((p, q), np.full(n, np.nan)) for p in names]))
    if ("", "subsync_freq") in values:
        data["subsync_freq"] = (("speed",), values[("", "subsync_freq")])
    if ("", "oil_supply_temperature") in values:
        if "oil_supply_temperature" in scalars:
            raise _err("is also a CSV column: give the oil supply temperature once", side,
                       "run.oil_supply_temperature_c")
        data["oil_supply_temperature"] = (("speed",), values[("", "oil_supply_temperature")])
    elif "oil_supply_temperature" in scalars:
        data["oil_supply_temperature"] = ((), scalars.pop("oil_supply_temperature"))
    if "onset_speed" in scalars:
        data["onset_speed"] = ((), scalars.pop("onset_speed"))
    if probe_noise:
        if "noise_1x" not in scalars and len(probe_noise) < m:
            lack = [p for p in names if p not in probe_noise]
            raise _err(f"no 1X noise for probes {lack} (give run.noise_1x_<unit> or a "
                       "noise_1x_<unit> per probe)", side, "run.noise_1x")
        default = scalars.pop("noise_1x", math.nan)
        data["noise_1x"] = (("probe",), np.array([probe_noise.get(p, default) for p in names]))
    attrs: dict[str, Any] = dict(conv)
    attrs.update({"uqrotor_schema": SCHEMA, "run": run.get("name", side.stem),
                  "description": run.get("description", ""), "source": run.get("source", ""),
                  "added_unbalances": json.dumps(unbalances), "data_sha256": digest})
    if "noise_1x" in scalars:
        attrs["noise_1x"] = scalars.pop("noise_1x")
    if "slow_roll_max" in scalars:
        attrs["slow_roll_max_rpm"] = scalars.pop("slow_roll_max") * 30.0 / math.pi
    for k in ("noise_dc_gap", "noise_subsync_freq", "noise_onset_speed"):
        if k in scalars:
            attrs[k] = scalars.pop(k)
    attrs.update(provenance_attrs(text))
    attrs["file"] = str(side)
    coords = {"speed": ("speed", speed), "probe": ("probe", np.array(names, dtype=object)),
              "probe_position": ("probe", pos), "probe_angle": ("probe", ang),
              "probe_housing": ("probe", np.array(housing, dtype=object))}
    try:
        raw = xr.Dataset(data, coords=coords, attrs=attrs)
    except ValueError as exc:
        raise _err(f"inconsistent fields: {exc}", side) from None
    return to_canonical(raw, side)



def _toml(v: Any) -> str:
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else repr(v)
    return str(v)


def write_import(file_run: xr.Dataset, path: Path, conv: Mapping[str, Any]) -> list[Path]:
    csv_path, side = path.with_suffix(".csv"), path.with_suffix(".toml")
    names = [str(p) for p in file_run["probe"].values]
    cols: list[tuple[str, np.ndarray, str]] = [("speed_rpm", file_run["speed_rpm"].values,
                                                 ".12g")]
    for j, p in enumerate(names):
        cols.append((f"{p}_amp_um", file_run["amp_1x"].values[:, j] * 1e6, ".12g"))
        cols.append((f"{p}_phase_deg", np.degrees(file_run["phase_1x"].values[:, j]), ".12g"))
        if "dc_gap" in file_run:
            cols.append((f"{p}_dc_um", file_run["dc_gap"].values[:, j] * 1e6, ".12g"))
        if "subsync_amp" in file_run:
            cols.append((f"{p}_subsync_amp_um", file_run["subsync_amp"].values[:, j] * 1e6,
                         ".12g"))
    if "subsync_freq" in file_run:
        cols.append(("subsync_freq_hz", file_run["subsync_freq"].values, ".12g"))
    t = file_run.get("oil_supply_temperature")
    if t is not None and t.ndim == 1:
        cols.append(("oil_supply_temperature_c", t.values, ".12g"))
    lines = [",".join(c[0] for c in cols)]
    for i in range(file_run.sizes["speed"]):
        lines.append(",".join("" if not np.isfinite(c[1][i]) else format(c[1][i], c[2])
                              for c in cols))
    csv_path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    a = file_run.attrs
    run_keys: dict[str, Any] = {"name": str(a.get("run", "run")), "data": csv_path.name}
    for k in ("description", "source"):
        if a.get(k):
            run_keys[k] = str(a[k])
    run_keys.update({k: conv[k] for k in CONVENTIONS})
    noise = file_run["noise_1x"].values
    uniform = bool(np.all(noise == noise[0]))
    if uniform:
        run_keys["noise_1x_um"] = float(noise[0]) * 1e6
    for key, unit, factor in (("noise_dc_gap", "um", 1e6), ("noise_subsync_freq", "hz", 1.0),
                              ("noise_onset_speed", "rpm", 30.0 / math.pi)):
        if key in a:
            run_keys[f"{key}_{unit}"] = float(a[key]) * factor
    if "onset_speed" in file_run:
        run_keys["onset_speed_rpm"] = float(file_run["onset_speed"].values) * 30 / math.pi
    if t is not None and t.ndim == 0:
        run_keys["oil_supply_temperature_c"] = float(t.values)
    run_keys["slow_roll_max_rpm"] = float(a["slow_roll_max_rpm"])
    body = ["# measurement/2 run: CSV + TOML import (docs/design/measurement.md)", "[run]"]
    body += [f"{k} = {_toml(v)}" for k, v in run_keys.items()]
    for j, p in enumerate(names):
        body += ["", "[[probes]]", f"name = {_toml(p)}",
                 f"position = {_toml(float(file_run['probe_position'].values[j]))}",
                 f"angle_deg = {_toml(math.degrees(float(file_run['probe_angle'].values[j])))}",
                 f"housing = {_toml(str(file_run['probe_housing'].values[j]))}"]
        if not uniform:
            body.append(f"noise_1x_um = {_toml(float(noise[j]) * 1e6)}")
    for u in json.loads(a.get("added_unbalances", "[]")):
        body += ["", "[[added_unbalances]]"] + [f"{k} = {_toml(float(v))}"
                                                for k, v in u.items()]
    side.write_text("\n".join(body) + "\n", encoding="utf-8")
    return [csv_path, side]
