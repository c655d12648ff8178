"""Bearing descriptions from TOML tables (SI units), with errors naming the file and key.

A ``[bearing]`` table (also used inside rotor rig files)::

    diameter = 0.1            # m
    length = 0.05             # m
    radial_clearance = 90e-6  # m
    viscosity = 0.02          # Pa s
    layout = "two-axial-groove"   # or "full"
    groove_width_deg = 20.0   # deg
    groove_angles_deg = [0.0, 180.0]  # deg, optional
    supply_pressure = 0.0     # Pa gauge
    cavitation_pressure = 0.0 # Pa gauge
    supply_holes = [{diameter = 5e-3, angle_deg = 180.0, axial_position = 0.0}]
    model = "finite"          # or "short"
    grid = "72x17"            # optional, default layout-aware
    cavitation = "reynolds"   # or "none"
    tolerance = 1e-5
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from uqrotor.errors import ConfigError, InvalidInputError
from uqrotor.physics.bearing.geometry import BearingGeometry, SupplyHole
from uqrotor.physics.bearing.journal_bearing import JournalBearing

__all__ = ["BEARING_KEYS", "bearing_from_config", "read_toml"]

#: allowed keys of a [bearing] table and their meaning (units)
BEARING_KEYS = {
    "diameter": "journal diameter [m]",
    "length": "bearing length [m]",
    "radial_clearance": "radial clearance [m]",
    "viscosity": "dynamic viscosity [Pa s]",
    "layout": "'full' or 'two-axial-groove'",
    "groove_width_deg": "axial groove width [deg]",
    "groove_angles_deg": "groove centre angles [deg]",
    "supply_pressure": "supply pressure [Pa gauge]",
    "cavitation_pressure": "cavitation pressure [Pa gauge]",
    "supply_holes": "list of {diameter [m], angle_deg [deg], axial_position [m]}",
    "model": "'finite' or 'short'",
    "grid": "Reynolds grid 'N_THETAxN_AXIAL'",
    "cavitation": "'reynolds' or 'none'",
    "tolerance": "relative SOR tolerance",
    "max_iterations": "SOR sweep limit",
}
_REQUIRED = ("diameter", "length", "radial_clearance", "viscosity")
_GEOMETRY = ("diameter", "length", "radial_clearance", "layout", "groove_width_deg",
             "groove_angles_deg", "supply_pressure", "cavitation_pressure")


def read_toml(path) -> dict[str, Any]:
    """Parse a TOML file; ConfigError naming the file on any problem."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise ConfigError(f"cannot read config: {exc.strerror}", file=str(p)) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"malformed TOML: {exc}", file=str(p)) from None


def bearing_from_config(table: dict[str, Any], *, file: str | None = None,
                        prefix: str = "bearing", wrap_errors: bool = True,
                        **overrides) -> JournalBearing:
    """Build a :class:`JournalBearing` from a ``[bearing]`` table (``overrides`` win).

    Invalid values raise :class:`ConfigError` naming the file and key; with
    ``wrap_errors=False`` the underlying :class:`InvalidInputError` propagates unchanged (for
    callers that name their own options, like the CLI without a config file).
    """
    if not isinstance(table, dict):
        raise ConfigError(f"must be a table, got {type(table).__name__}", file=file, key=prefix)
    data = dict(table)
    data.update({k: v for k, v in overrides.items() if v is not None})
    for key in data:
        if key not in BEARING_KEYS:
            raise ConfigError(
                f"unknown key; allowed: {', '.join(BEARING_KEYS)}", file=file,
                key=f"{prefix}.{key}")
    for key in _REQUIRED:
        if key not in data:
            raise ConfigError(f"missing ({BEARING_KEYS[key]})", file=file,
                              key=f"{prefix}.{key}")
    key = prefix
    try:
        geo_args = {k: data[k] for k in _GEOMETRY if k in data}
        if "groove_angles_deg" in geo_args:
            geo_args["groove_angles_deg"] = tuple(geo_args["groove_angles_deg"])
        holes = []
        for k, h in enumerate(data.get("supply_holes", [])):
            key = f"{prefix}.supply_holes[{k}]"
            if not isinstance(h, dict) or set(h) - {"diameter", "angle_deg", "axial_position"}:
                raise ConfigError("must be a table with diameter, angle_deg, axial_position",
                                  file=file, key=key)
            holes.append(SupplyHole(**h))
        key = prefix
        geometry = BearingGeometry(supply_holes=tuple(holes), **geo_args)
        kwargs = {k: data[k] for k in ("model", "grid", "cavitation", "tolerance",
                                       "max_iterations") if k in data}
        return JournalBearing(geometry, data["viscosity"], **kwargs)
    except ConfigError:
        raise
    except (InvalidInputError, TypeError) as exc:
        if not wrap_errors and isinstance(exc, InvalidInputError):
            raise
        raise ConfigError(str(exc), file=file, key=key) from None
