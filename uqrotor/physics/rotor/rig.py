"""Rig description files (TOML, SI units) -> :class:`~uqrotor.physics.system.RotorSystem`.

The schema is documented in docs/design/rotor_model.md; every error names the file and the
key (:class:`uqrotor.errors.ConfigError`). Entry points: :func:`load_rig` (path),
:func:`parse_rig` (already parsed dict) and :func:`build_bearing` (one ``[[bearings]]``
table -> a bearing object following the bearing protocol).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uqrotor.errors import ConfigError, InvalidInputError
from uqrotor.physics.bearing.config import BEARING_KEYS, SUPPLY_HOLE_KEYS
from uqrotor.physics.rotor.bow import BOW_SHAPES, Bow
from uqrotor.physics.rotor.elements import Disk, PointMass, ShaftElement
from uqrotor.physics.rotor.material import Material
from uqrotor.physics.rotor.rotor import Rotor
from uqrotor.physics.rotor.supports import (
    BearingSupport,
    Pedestal,
    Probe,
    Seal,
    SpringSupport,
    StaticLoad,
    Unbalance,
)
from uqrotor.physics.rotor.tolerances import ToleranceSpec, parse_tolerances
from uqrotor.physics.system import STANDARD_GRAVITY, RotorSystem
from uqrotor.validation import check_schema, read_text_file

__all__ = ["Rig", "load_rig", "parse_rig", "build_bearing", "BEARING_MODELS", "LAYOUTS",
           "set_bearing_model",
           "RIG_KEYS"]

BEARING_MODELS = ("finite", "short", "table")


def set_bearing_model(document: dict, model: str | None) -> dict:
    """Give every ``[[bearings]]`` table of a rig ``document`` the film ``model`` (in place;
    ``None`` leaves it as it is). ``"short"`` drops the grid (the closed form has none);
    ``"table"`` keeps it (the table reproduces that grid's film). Returns ``document``."""
    if model is not None:
        for b in document.get("bearings", []):
            b["model"] = model
            if model == "short":
                b.pop("grid", None)
    return document
LAYOUTS = ("full", "two-axial-groove")
ORIENTATIONS = ("horizontal", "vertical")

_MATERIAL_KEYS = {"youngs_modulus": "Pa", "density": "kg/m3", "poisson_ratio": "1",
                  "shear_modulus": "Pa", "name": "material name"}
_AT_NODE = {"node": "node index", "position": "axial position z [m], at a node"}

#: Every key of every rig table: ``{table path: {key: meaning (units)}}``; ``""`` is the file
#: itself, ``"shaft.sections"`` the ``[[shaft.sections]]`` tables. :func:`parse_rig` refuses any
#: other key (naming the closest valid one) before it reads a value. Adding a key (or a table)
#: to the rig format is one line here, plus the code that reads it (docs/design/rotor_model.md).
RIG_KEYS: dict[str, dict[str, str]] = {
    "": {"rig": "table", "material": "table", "materials": "array of tables",
         "shaft": "table", "damping": "table", "disks": "array of tables",
         "point_masses": "array of tables", "bearings": "array of tables",
         "supports": "array of tables", "pedestals": "array of tables",
         "unbalances": "array of tables", "static_loads": "array of tables",
         "probes": "array of tables", "speed": "table", "seals": "array of tables",
         "bows": "array of tables", "tolerances": "table"},
    "rig": {"name": "rig name", "source": "publication", "orientation": "'horizontal' or "
            "'vertical'", "gravity": "m/s2", "assumed": "list of strings"},
    "material": _MATERIAL_KEYS,
    "materials": _MATERIAL_KEYS,
    "shaft": {"shear": "true/false", "rotary_inertia": "true/false",
              "gyroscopic": "true/false", "sections": "array of tables"},
    "shaft.sections": {"length": "m", "outer_diameter": "m", "inner_diameter": "m",
                       "n_elements": "integer >= 1", "material": "a [[materials]] name"},
    "damping": {"rayleigh_alpha": "1/s", "rayleigh_beta": "s"},
    "disks": {**_AT_NODE, "name": "disk name", "mass": "kg", "polar_inertia": "kg m2",
              "diametral_inertia": "kg m2", "diameter": "m", "thickness": "m", "bore": "m",
              "material": "a material name"},
    "point_masses": {**_AT_NODE, "name": "mass name", "mass": "kg"},
    "pedestals": {"name": "pedestal name", "mass": "kg", "stiffness": "N/m",
                  "damping": "N s/m"},
    "bearings": {**_AT_NODE, "name": "bearing name", "pedestal": "a [[pedestals]] name",
                 "offset": "[a_x, a_y] bush offset [m]",
                 "tilt": "[dx/dz, dy/dz] bush-axis tilt [rad]",
                 "film_moment": "true, false or 'auto': couple the film moment",
                 **BEARING_KEYS},
    "bearings.supply_holes": SUPPLY_HOLE_KEYS,
    "supports": {**_AT_NODE, "name": "support name", "stiffness": "N/m",
                 "damping": "N s/m", "rigid": "true/false", "offset": "[a_x, a_y] [m]"},
    "unbalances": {**_AT_NODE, "mass_radius": "kg m", "phase_deg": "deg"},
    "static_loads": {**_AT_NODE, "force": "[F_x, F_y] [N]"},
    "probes": {**_AT_NODE, "name": "probe name", "angle_deg": "deg from +x",
               "relative_to_housing": "true/false"},
    "speed": {"range_rpm": "[low, high] [rpm]", "n_points": "integer >= 2",
              "operating_rpm": "rpm"},
    "seals": {**_AT_NODE, "name": "seal name", "stiffness": "N/m (direct, pair or 2x2)",
              "damping": "N s/m (direct, pair or 2x2)",
              "cross_coupled_stiffness": "N/m, K = [[k, kc], [-kc, k]]",
              "cross_coupled_damping": "N s/m", "force": "[F_x, F_y] static force [N]",
              "cross_coupled_stiffness_per_speed": "N s/m: kc grows by this per rad/s of "
              "spin speed (swirl ratio x seal damping)"},
    "bows": {"shape": "'arc', 'half-sine' or 'kink'", "amplitude": "m",
             "angle_deg": "deg, rotor frame",
             "position": "m (arc, half-sine: where amplitude is; kink: the bend)"},
}


@dataclass
class Rig:
    """A parsed rig: the system plus metadata and the analysis speed settings.

    Attributes
    ----------
    system : RotorSystem
    name, source : str
        Rig name and the publication it follows.
    assumed : list of str
        Values the source does not give (and what was assumed).
    orientation : str
        "horizontal" (gravity along -y) or "vertical" (no gravity in the lateral plane).
    speed_range : (float, float)
        Default analysis speed range, rad/s.
    n_speeds : int
        Default number of grid speeds.
    operating_speed : float
        Default single speed (static, modal), rad/s.
    config_text : str
        The file text (provenance).
    file : str
    tolerances : list of ToleranceSpec
        The ``[tolerances]`` table, validated (:mod:`uqrotor.physics.rotor.tolerances`).
    """

    system: RotorSystem
    name: str
    source: str
    assumed: list[str]
    orientation: str
    speed_range: tuple[float, float]
    n_speeds: int
    operating_speed: float
    config_text: str = ""
    file: str = "<dict>"
    bearing_sections: list[dict] = field(default_factory=list)
    tolerances: list[ToleranceSpec] = field(default_factory=list)


class _Reader:
    """Typed access to TOML tables that raises ConfigError(file, key)."""

    def __init__(self, file: str):
        self.file = file

    def error(self, key: str, msg: str) -> ConfigError:
        return ConfigError(msg, file=self.file, key=key)

    def table(self, data: dict, key: str, path: str, required: bool = False) -> dict:
        v = data.get(key)
        if v is None:
            if required:
                raise self.error(f"{path}{key}", "table is missing")
            return {}
        if not isinstance(v, dict):
            raise self.error(f"{path}{key}", f"must be a table, got {v!r}")
        return v

    def array_of_tables(self, data: dict, key: str) -> list[dict]:
        v = data.get(key, [])
        if not isinstance(v, list) or not all(isinstance(t, dict) for t in v):
            raise self.error(key, f"must be an array of tables ([[{key}]]), got {v!r}")
        return v

    def number(self, t: dict, key: str, path: str, *, default: Any = None, positive=False,
               nonnegative=False) -> float:
        full = f"{path}.{key}" if path else key
        if key not in t:
            if default is None:
                raise self.error(full, "is required (a number in SI units)")
            return default
        v = t[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self.error(full, f"must be a finite number, got {v!r}")
        if positive and not v > 0:
            raise self.error(full, f"must be > 0, got {v!r}")
        if nonnegative and v < 0:
            raise self.error(full, f"must be >= 0, got {v!r}")
        return float(v)

    def numbers(self, t: dict, key: str, path: str, default: Any = None) -> Any:
        """A number, a list of numbers or a nested 2x2 list."""
        full = f"{path}.{key}"
        if key not in t:
            if default is None:
                raise self.error(full, "is required")
            return default
        v = t[key]
        try:
            arr = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            raise self.error(full, f"must be a number or an array of numbers, got {v!r}") \
                from None
        if not np.all(np.isfinite(arr)):
            raise self.error(full, f"must contain finite numbers, got {v!r}")
        return arr.tolist() if arr.ndim else float(arr)

    def string(self, t: dict, key: str, path: str, *, default: str | None = None,
               choices: tuple[str, ...] | None = None) -> str:
        full = f"{path}.{key}" if path else key
        if key not in t:
            if default is None:
                raise self.error(full, "is required (a string)")
            return default
        v = t[key]
        if not isinstance(v, str):
            raise self.error(full, f"must be a string, got {v!r}")
        if choices is not None and v not in choices:
            allowed = ", ".join(repr(c) for c in choices)
            raise self.error(full, f"must be one of {allowed}, got {v!r}")
        return v

    def boolean(self, t: dict, key: str, path: str, default: bool) -> bool:
        v = t.get(key, default)
        if not isinstance(v, bool):
            raise self.error(f"{path}.{key}", f"must be true or false, got {v!r}")
        return v


def _material(rd: _Reader, t: dict, path: str) -> Material:
    try:
        return Material(
            youngs_modulus=rd.number(t, "youngs_modulus", path, positive=True),
            density=rd.number(t, "density", path, positive=True),
            poisson_ratio=(rd.number(t, "poisson_ratio", path) if "poisson_ratio" in t
                           else None),
            shear_modulus=(rd.number(t, "shear_modulus", path, positive=True)
                           if "shear_modulus" in t else None),
            name=rd.string(t, "name", path, default="material"))
    except InvalidInputError as exc:
        if isinstance(exc, ConfigError):
            raise
        raise rd.error(path, str(exc)) from None


def build_bearing(section: dict, *, file: str = "<dict>", key: str = "bearings"):
    """Build a bearing (bearing protocol) from one rig ``[[bearings]]`` table.

    The film keys are those of a ``[bearing]`` table (:data:`uqrotor.physics.bearing.config.
    BEARING_KEYS`: ``diameter``, ``length``, ``radial_clearance``, ``viscosity`` or
    ``lubricant``, ``layout``, ``groove_width_deg``, ``model`` ("finite" | "short" | "table",
    default "finite"), ``grid``, ``thermal``, supply holes, ...), read by the same parser as
    ``uqrotor bearing --config``; the rig's own keys (``name``, ``node``/``position``,
    ``pedestal``, ``offset``) are ignored here. Returns
    :class:`uqrotor.physics.bearing.JournalBearing`.
    """
    from uqrotor.physics.bearing.config import bearing_from_config

    film = {k: v for k, v in section.items() if k in BEARING_KEYS}
    return bearing_from_config(film, file=file, prefix=key)


#: ``film_moment = "auto"`` couples the film moment of finite films from this L/D on
LONG_JOURNAL_LD = 1.0


def _tilt_and_moment(rd: _Reader, t: dict, path: str, bearing) -> tuple[tuple, bool]:
    """``tilt`` (bush-axis slopes dx/dz, dy/dz, rad) and the ``film_moment`` choice of one
    ``[[bearings]]`` table (docs/design/rotor_model.md, "Journal tilt").

    ``film_moment``: true, false or "auto" (default): coupled when the bush is tilted, or
    for a finite film with L/D >= :data:`LONG_JOURNAL_LD` (without ``film_memory``, whose
    transient film state carries no tilt); the short (closed-form) film carries no moment,
    so a tilt or ``film_moment = true`` on it is an error.
    """
    tilt = rd.numbers(t, "tilt", path, default=[0.0, 0.0])
    if not (isinstance(tilt, list) and len(tilt) == 2 and all(
            isinstance(v, float) for v in tilt)):
        raise rd.error(f"{path}.tilt", f"must be a pair [dx/dz, dy/dz] of bush-axis slopes "
                       f"(rad), got {t.get('tilt')!r}")
    choice = t.get("film_moment", "auto")
    if choice not in (True, False, "auto"):
        raise rd.error(f"{path}.film_moment", f"must be true, false or \"auto\", got "
                       f"{choice!r}")
    tilted = tilt != [0.0, 0.0]
    finite = getattr(bearing, "model", "finite") == "finite"
    if not finite and (tilted or choice is True):
        what = "tilt" if tilted else "film_moment"
        raise rd.error(f"{path}.{what}", f"needs model = \"finite\": the closed-form short "
                       f"bearing (as the aligned-journal film table) carries no moment and "
                       f"cannot see a tilt, got model {bearing.model!r} with tilt {tilt} rad "
                       f"and film_moment {choice!r}")
    if tilted and choice is False:
        raise rd.error(f"{path}.film_moment", f"must be true or \"auto\" for a tilted bush "
                       f"(tilt {tilt} rad acts through the film's tilt and moment), got false")
    if choice == "auto":
        g = bearing.geometry
        # a transient film state (film_memory) carries no tilt: auto keeps those force-only
        moment = tilted or (finite and g.length / g.diameter >= LONG_JOURNAL_LD
                            and not getattr(bearing, "film_memory", False))
    else:
        moment = bool(choice)
    return (tilt[0], tilt[1]), moment


def _node(rd: _Reader, t: dict, path: str, rotor: Rotor) -> int:
    if "node" in t and "position" in t:
        raise rd.error(path, "give either node or position, not both")
    if "node" in t:
        v = t["node"]
        if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v < rotor.n_nodes:
            raise rd.error(f"{path}.node",
                           f"must be an integer in [0, {rotor.n_nodes - 1}], got {v!r}")
        return v
    z = rd.number(t, "position", path)
    try:
        return rotor.node_at(z, tol=1e-6)
    except InvalidInputError as exc:
        raise rd.error(f"{path}.position", str(exc)) from None


def _build(rd: _Reader, what: str, fn, *args, **kwargs):
    try:
        return fn(*args, **kwargs)
    except ConfigError:
        raise
    except InvalidInputError as exc:
        raise rd.error(what, str(exc)) from None


def parse_rig(data: dict, *, file: str = "<dict>", config_text: str = "") -> Rig:
    """Build a :class:`Rig` from a parsed TOML document (see docs/design/rotor_model.md)."""
    rd = _Reader(file)
    check_schema(data, RIG_KEYS, file=file, top="rig table")
    meta = rd.table(data, "rig", "")
    orientation = rd.string(meta, "orientation", "rig", default="horizontal",
                            choices=ORIENTATIONS)
    g = rd.number(meta, "gravity", "rig", default=STANDARD_GRAVITY, nonnegative=True)
    assumed = meta.get("assumed", [])
    if not isinstance(assumed, list) or not all(isinstance(a, str) for a in assumed):
        raise rd.error("rig.assumed", f"must be an array of strings, got {assumed!r}")

    materials = {}
    if "material" in data:
        materials["default"] = _material(rd, rd.table(data, "material", ""), "material")
    for i, t in enumerate(rd.array_of_tables(data, "materials")):
        mname = rd.string(t, "name", f"materials[{i}]")
        materials[mname] = _material(rd, t, f"materials[{i}]")
    if not materials:
        raise rd.error("material", "table is missing (youngs_modulus, density, poisson_ratio)")

    shaft = rd.table(data, "shaft", "", required=True)
    sections = shaft.get("sections")
    if not isinstance(sections, list) or not sections:
        raise rd.error("shaft.sections", "must be a non-empty array of tables "
                       "([[shaft.sections]] with length, outer_diameter)")
    shear = rd.boolean(shaft, "shear", "shaft", True)
    rotary = rd.boolean(shaft, "rotary_inertia", "shaft", True)
    gyro = rd.boolean(shaft, "gyroscopic", "shaft", True)
    elements = []
    for i, t in enumerate(sections):
        path = f"shaft.sections[{i}]"
        mname = rd.string(t, "material", path, default=next(iter(materials)))
        if mname not in materials:
            raise rd.error(f"{path}.material", f"must be one of {sorted(materials)}, "
                           f"got {mname!r}")
        n_el = t.get("n_elements", 1)
        if isinstance(n_el, bool) or not isinstance(n_el, int) or n_el < 1:
            raise rd.error(f"{path}.n_elements", f"must be an integer >= 1, got {n_el!r}")
        length = rd.number(t, "length", path, positive=True)
        el = _build(rd, path, ShaftElement, length / n_el,
                    rd.number(t, "outer_diameter", path, positive=True), materials[mname],
                    inner_diameter=rd.number(t, "inner_diameter", path, default=0.0,
                                             nonnegative=True),
                    shear=shear, rotary_inertia=rotary, gyroscopic=gyro)
        elements.extend([el] * n_el)
    bare = Rotor(elements)

    disks = []
    for i, t in enumerate(rd.array_of_tables(data, "disks")):
        path = f"disks[{i}]"
        node = _node(rd, t, path, bare)
        name = rd.string(t, "name", path, default=f"disk{i}")
        if "mass" in t:
            disks.append(_build(rd, path, Disk, node, rd.number(t, "mass", path, positive=True),
                                rd.number(t, "polar_inertia", path, default=0.0,
                                          nonnegative=True),
                                rd.number(t, "diametral_inertia", path, default=0.0,
                                          nonnegative=True), name))
        else:
            mname = rd.string(t, "material", path, default=next(iter(materials)))
            if mname not in materials:
                raise rd.error(f"{path}.material", f"must be one of {sorted(materials)}, "
                               f"got {mname!r}")
            disks.append(_build(rd, path, Disk.from_geometry, node,
                                rd.number(t, "diameter", path, positive=True),
                                rd.number(t, "thickness", path, positive=True),
                                materials[mname].density,
                                bore=rd.number(t, "bore", path, default=0.0, nonnegative=True),
                                name=name))
    pms = [_build(rd, f"point_masses[{i}]", PointMass,
                  _node(rd, t, f"point_masses[{i}]", bare),
                  rd.number(t, "mass", f"point_masses[{i}]", positive=True),
                  rd.string(t, "name", f"point_masses[{i}]", default=f"mass{i}"))
           for i, t in enumerate(rd.array_of_tables(data, "point_masses"))]
    damp = rd.table(data, "damping", "")
    rotor = _build(rd, "damping", Rotor, elements, disks, pms,
                   rd.number(damp, "rayleigh_alpha", "damping", default=0.0, nonnegative=True),
                   rd.number(damp, "rayleigh_beta", "damping", default=0.0, nonnegative=True))

    pedestals = []
    for i, t in enumerate(rd.array_of_tables(data, "pedestals")):
        path = f"pedestals[{i}]"
        pedestals.append(_build(rd, path, Pedestal, rd.string(t, "name", path),
                                rd.numbers(t, "mass", path), rd.numbers(t, "stiffness", path),
                                rd.numbers(t, "damping", path, default=0.0)))
    ped_names = [p.name for p in pedestals]

    bearings, sections_out = [], []
    for i, t in enumerate(rd.array_of_tables(data, "bearings")):
        path = f"bearings[{i}]"
        node = _node(rd, t, path, rotor)
        ped = t.get("pedestal")
        if ped is not None and ped not in ped_names:
            raise rd.error(f"{path}.pedestal", f"must be one of {ped_names}, got {ped!r}")
        brg = build_bearing(t, file=file, key=path)
        tilt, moment = _tilt_and_moment(rd, t, path, brg)
        bearings.append(_build(rd, path, BearingSupport,
                               rd.string(t, "name", path, default=f"bearing{i}"), node, brg,
                               ped, tuple(rd.numbers(t, "offset", path, default=[0.0, 0.0])),
                               tilt, moment))
        sections_out.append(dict(t))

    supports = []
    for i, t in enumerate(rd.array_of_tables(data, "supports")):
        path = f"supports[{i}]"
        rigid = rd.boolean(t, "rigid", path, False)
        supports.append(_build(rd, path, SpringSupport,
                               rd.string(t, "name", path, default=f"support{i}"),
                               _node(rd, t, path, rotor),
                               rd.numbers(t, "stiffness", path, default=0.0 if rigid else None),
                               rd.numbers(t, "damping", path, default=0.0), rigid,
                               tuple(rd.numbers(t, "offset", path, default=[0.0, 0.0]))))
    unbalances = [_build(rd, f"unbalances[{i}]", Unbalance,
                         _node(rd, t, f"unbalances[{i}]", rotor),
                         rd.number(t, "mass_radius", f"unbalances[{i}]", nonnegative=True),
                         math.radians(rd.number(t, "phase_deg", f"unbalances[{i}]",
                                                default=0.0)))
                  for i, t in enumerate(rd.array_of_tables(data, "unbalances"))]
    loads = [_build(rd, f"static_loads[{i}]", StaticLoad,
                    _node(rd, t, f"static_loads[{i}]", rotor),
                    tuple(rd.numbers(t, "force", f"static_loads[{i}]")))
             for i, t in enumerate(rd.array_of_tables(data, "static_loads"))]
    probes = [_build(rd, f"probes[{i}]", Probe, rd.string(t, "name", f"probes[{i}]"),
                     _node(rd, t, f"probes[{i}]", rotor),
                     math.radians(rd.number(t, "angle_deg", f"probes[{i}]")),
                     rd.boolean(t, "relative_to_housing", f"probes[{i}]", True))
              for i, t in enumerate(rd.array_of_tables(data, "probes"))]
    if not bearings and not supports:
        raise rd.error("bearings", "the rig needs at least one [[bearings]] or [[supports]]")
    seals = []
    for i, t in enumerate(rd.array_of_tables(data, "seals")):
        path = f"seals[{i}]"
        seals.append(_build(rd, path, Seal, rd.string(t, "name", path, default=f"seal{i}"),
                            _node(rd, t, path, rotor),
                            rd.numbers(t, "stiffness", path, default=0.0),
                            rd.numbers(t, "damping", path, default=0.0),
                            rd.number(t, "cross_coupled_stiffness", path, default=0.0),
                            rd.number(t, "cross_coupled_damping", path, default=0.0),
                            tuple(rd.numbers(t, "force", path, default=[0.0, 0.0])),
                            rd.number(t, "cross_coupled_stiffness_per_speed", path,
                                      default=0.0)))
    bows = []
    for i, t in enumerate(rd.array_of_tables(data, "bows")):
        path = f"bows[{i}]"
        bows.append(_build(rd, path, Bow, rd.string(t, "shape", path, default="arc",
                                                     choices=BOW_SHAPES),
                           rd.number(t, "amplitude", path, nonnegative=True),
                           math.radians(rd.number(t, "angle_deg", path, default=0.0)),
                           rd.number(t, "position", path) if "position" in t else None))

    gravity = (0.0, -g) if orientation == "horizontal" else (0.0, 0.0)
    system = _build(rd, "rig", RotorSystem, rotor, bearings, supports, pedestals, unbalances,
                    loads, probes, gravity, rd.string(meta, "name", "rig", default="rig"),
                    seals, bows)
    if bows:
        _build(rd, "bows", system.bow_displacement_shape)  # shape checks (supports, position)
    tol = rd.table(data, "tolerances", "")
    tolerances = parse_tolerances(
        tol, bearings=[b.name for b in bearings], probes=[p.name for p in probes],
        error=lambda key, msg: rd.error(f"tolerances.{key}" if key else "tolerances", msg))
    sp = rd.table(data, "speed", "")
    rpm = 2 * math.pi / 60
    rng = rd.numbers(sp, "range_rpm", "speed", default=[100.0, 10000.0])
    if not (isinstance(rng, list) and len(rng) == 2 and 0 < rng[0] < rng[1]):
        raise rd.error("speed.range_rpm", f"must be [low, high] with 0 < low < high, got {rng!r}")
    n = sp.get("n_points", 40)
    if isinstance(n, bool) or not isinstance(n, int) or n < 2:
        raise rd.error("speed.n_points", f"must be an integer >= 2, got {n!r}")
    op = rd.number(sp, "operating_rpm", "speed", default=rng[1], positive=True)
    return Rig(system=system, name=system.name, source=rd.string(meta, "source", "rig",
                                                                  default=""),
               assumed=list(assumed), orientation=orientation,
               speed_range=(rng[0] * rpm, rng[1] * rpm), n_speeds=n,
               operating_speed=op * rpm, config_text=config_text, file=file,
               bearing_sections=sections_out, tolerances=tolerances)


def load_rig(path: str | Path) -> Rig:
    """Read a rig TOML file; errors are :class:`ConfigError` naming the file and the key."""
    p = Path(path)
    text = read_text_file(p, "rig file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"is not valid TOML: {exc}", file=str(p)) from None
    return parse_rig(data, file=str(p), config_text=text)
