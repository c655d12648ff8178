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
    model = "finite"          # or "short", "table" (docs/design/film_table.md)
    grid = "72x17"            # optional, default layout-aware
    cavitation = "reynolds"   # or "none", "jfo" (mass-conserving)
    film_memory = false       # true (with "jfo"): transient film in time stepping
    tolerance = 1e-5
    thermal = "thd"           # or "isothermal" (default), "effective"
    lubricant = "ISO-VG-32"   # catalogue oil (then no viscosity key), optional
    supply_temperature_C = 40.0   # deg C (the unit is in the key), default 40
    viscosity_beta = 0.03     # 1/K: exponential law through the supply viscosity, optional

With ``viscosity`` and ``viscosity_beta`` (no ``lubricant``) the oil is
``user_oil(viscosity, beta)`` (rho 860 kg/m^3, cp 2000 J/(kg K), k 0.13 W/(m K): the
paper-004 oil) referenced at the supply temperature.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from uqrotor.errors import ConfigError, InvalidInputError
from uqrotor.physics.bearing.geometry import BearingGeometry, SupplyHole
from uqrotor.physics.bearing.journal_bearing import JournalBearing
from uqrotor.physics.bearing.lubricant import KELVIN, get_lubricant, user_oil
from uqrotor.validation import check_keys, read_text_file

__all__ = ["BEARING_KEYS", "SUPPLY_HOLE_KEYS", "bearing_from_config", "read_toml"]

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
    "model": "'finite', 'short' or 'table' (finite film from a cached force table)",
    "grid": "Reynolds grid 'N_THETAxN_AXIAL'",
    "cavitation": "'reynolds', 'none' or 'jfo' (mass-conserving)",
    "film_memory": "true: transient JFO film (film-content memory) in time stepping",
    "tolerance": "relative SOR tolerance",
    "max_iterations": "SOR sweep limit",
    "thermal": "'isothermal', 'effective' or 'thd'",
    "lubricant": "catalogue oil name, e.g. 'ISO-VG-32'",
    "supply_temperature_C": "oil supply temperature [deg C]",
    "viscosity_beta": "viscosity-temperature coefficient [1/K]",
}
#: keys of one ``supply_holes`` entry
SUPPLY_HOLE_KEYS = {"diameter": "hole diameter [m]", "angle_deg": "hole centre angle [deg]",
                    "axial_position": "from the bearing centre [m]"}
_REQUIRED = ("diameter", "length", "radial_clearance")
_GEOMETRY = ("diameter", "length", "radial_clearance", "layout", "groove_width_deg",
             "groove_angles_deg", "supply_pressure", "cavitation_pressure")


def read_toml(path) -> dict[str, Any]:
    """Parse a TOML file; ConfigError naming the file on any problem."""
    p = Path(path)
    text = read_text_file(p, "config file")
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
    check_keys(data, BEARING_KEYS, file=file, path=prefix, what="bearing key")
    for key in _REQUIRED:
        if key not in data:
            raise ConfigError(f"missing ({BEARING_KEYS[key]})", file=file,
                              key=f"{prefix}.{key}")
    if "viscosity" not in data and "lubricant" not in data:
        raise ConfigError(f"missing ({BEARING_KEYS['viscosity']}, or a lubricant)", file=file,
                          key=f"{prefix}.viscosity")
    if "viscosity" in data and "lubricant" in data:
        raise ConfigError("give viscosity or lubricant, not both", file=file,
                          key=f"{prefix}.viscosity")
    key = prefix
    try:
        _check_oil_keys(data)
        geo_args = {k: data[k] for k in _GEOMETRY if k in data}
        if "groove_angles_deg" in geo_args:
            geo_args["groove_angles_deg"] = tuple(geo_args["groove_angles_deg"])
        holes = []
        for k, h in enumerate(data.get("supply_holes", [])):
            key = f"{prefix}.supply_holes[{k}]"
            if not isinstance(h, dict):
                raise ConfigError("must be a table with diameter, angle_deg, axial_position",
                                  file=file, key=key)
            check_keys(h, SUPPLY_HOLE_KEYS, file=file, path=key, what="supply-hole key")
            holes.append(SupplyHole(**h))
        key = prefix
        geometry = BearingGeometry(supply_holes=tuple(holes), **geo_args)
        kwargs = {k: data[k] for k in ("model", "grid", "cavitation", "tolerance",
                                       "max_iterations", "thermal", "film_memory")
                  if k in data}
        key = prefix
        viscosity, lubricant = _oil(data)
        if kwargs.get("model") == "short" and kwargs.get("thermal") == "effective":
            # the closed-form film at its effective temperature (effective_short.py)
            from uqrotor.physics.bearing.effective_short import EffectiveShortFilm

            if lubricant is None:
                raise InvalidInputError("thermal 'effective' needs a viscosity law: give "
                                        "viscosity_beta or a lubricant")
            extra = {k: kwargs[k] for k in ("grid", "cavitation", "tolerance",
                                            "max_iterations") if k in kwargs}
            return EffectiveShortFilm(geometry, lubricant, _supply_temperature(data),
                                      **extra)
        if lubricant is not None:
            kwargs["lubricant"] = lubricant
            kwargs["supply_temperature"] = _supply_temperature(data)
        return JournalBearing(geometry, viscosity, **kwargs)
    except ConfigError:
        raise
    except (InvalidInputError, TypeError) as exc:
        if not wrap_errors and isinstance(exc, InvalidInputError):
            raise
        msg = str(exc)
        # validation messages start with the argument name: point at that key of the table
        name = msg.split(" ", 1)[0]
        if key == prefix and name in BEARING_KEYS and " " in msg:
            key, msg = f"{prefix}.{name}", msg.split(" ", 1)[1]
        raise ConfigError(msg, file=file, key=key) from None


def _check_oil_keys(data) -> None:
    """``viscosity_beta`` acts only through a thermal model (an isothermal film runs at the
    supply viscosity): without one it is refused, not silently ignored. (A
    ``supply_temperature_C`` beside a constant viscosity is kept harmless here, because
    callers derive isothermal tables from thermal ones; ``uqrotor bearing`` refuses it.)"""
    thermal = data.get("thermal", "isothermal")
    if "viscosity_beta" in data and thermal in (None, "isothermal"):
        raise InvalidInputError(
            f"viscosity_beta must be given only with thermal 'effective' or 'thd' (an "
            f"isothermal film runs at the supply viscosity), got {data['viscosity_beta']!r} "
            f"with thermal {thermal!r}")


def _supply_temperature(data) -> float:
    t_c = data.get("supply_temperature_C", 40.0)
    try:
        t = float(t_c)
    except (TypeError, ValueError):
        t = float("nan")
    if not (t == t and t > -KELVIN and abs(t) < 1e4):
        raise InvalidInputError(
            f"supply_temperature_C must be a finite temperature > -273.15 C, got {t_c!r}")
    return t + KELVIN


def _oil(data):
    """``(viscosity, lubricant)`` from the oil keys (exactly one of them is not None)."""
    beta = data.get("viscosity_beta")
    if "lubricant" in data:
        oil = get_lubricant(data["lubricant"])
        if beta is not None:
            oil = oil.with_beta(beta, _supply_temperature(data))
        return None, oil
    if beta is not None:
        return None, user_oil(data["viscosity"], beta=beta,
                              reference_temperature=_supply_temperature(data))
    return data["viscosity"], None
