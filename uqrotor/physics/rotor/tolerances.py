"""The ``[tolerances]`` table of a rig: what the drawing (or the data sheet) allows.

A rig built within its tolerances is not faulty: the diagnosis propagates these ranges into
a predictive band and calls the rig ``none`` when the nominal model with parameters inside
them explains the data (issue 9 sec. 3). Syntax (SI units, like every rig key)::

    [tolerances]
    radial_clearance = "+-5e-6"        # m, every journal bearing (uniform, +- half width)
    viscosity = "+-10%"                # of the stated viscosity (parameter viscosity_factor)
    probe_angle_deg = 1.0              # deg, every probe (a bare number is +- that, uniform)
    offset = "+-20e-6"                 # m, x and y bush offset of every journal bearing
    unbalance_mass_radius = "+-20%"    # residual unbalance magnitude (nuisance range)
    unbalance_phase_deg = "+-30"       # residual unbalance angle (nuisance range)
    "radial_clearance[bearing2]" = { distribution = "normal", std = 3e-6 }   # one bearing

A value is a number ``x`` (uniform ``+-x``), a string ``"+-x"`` (also ``"±x"``; ``"+-x%"``
relative to the nominal value), or a table ``{distribution = "uniform", half_width = x}`` /
``{distribution = "normal", std = x}`` (``x`` a number or a ``"x%"`` string). A key with
``[entity]`` (a bearing or probe name of the rig) overrides the all-entities key for that one.

Each entry becomes, for the forward model, one or more :class:`Tolerance` s on the
parameters of :mod:`uqrotor.diagnosis.causes` (``radial_clearance[b]``, ``viscosity_factor``,
``angle_offset[p]``, ``offset_x[b]``, ``offset_y[b]``), or a nuisance range
(``unbalance_mass_radius``, ``unbalance_phase``) of the inference.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from uqrotor.errors import InvalidInputError

__all__ = ["TOLERANCE_QUANTITIES", "ToleranceSpec", "Tolerance", "parse_tolerances",
           "expand_tolerances"]

#: key -> (entity kind, units of the value, parameter quantity, relative allowed, meaning)
TOLERANCE_QUANTITIES = {
    "radial_clearance": ("bearing", "m", "radial_clearance", True,
                         "radial clearance of every journal bearing"),
    "viscosity": ("", "Pa s", "viscosity_factor", True,
                  "film viscosity (all bearings alike: one factor)"),
    "probe_angle_deg": ("probe", "deg", "angle_offset", False,
                        "sensing angle of every probe"),
    "offset": ("bearing", "m", "offset", False, "bush offset (x and y) of every bearing"),
    "unbalance_mass_radius": ("", "kg m", "unbalance_mass_radius", True,
                              "residual unbalance magnitude (every rig unbalance plane)"),
    "unbalance_phase_deg": ("", "deg", "unbalance_phase", False,
                            "residual unbalance angle (every rig unbalance plane)"),
}
DISTRIBUTIONS = ("uniform", "normal")
_KEY = re.compile(r"^([a-z_]+)(?:\[([^\[\]]+)\])?$")
_PM = re.compile(r"^\s*(?:\+-|±|\+/-)\s*([0-9.eE+-]+)\s*(%?)\s*$")


@dataclass(frozen=True)
class ToleranceSpec:
    """One ``[tolerances]`` entry as written (validated, not yet expanded).

    Attributes
    ----------
    key : str
        The TOML key, e.g. ``"radial_clearance"`` or ``"radial_clearance[bearing2]"``.
    quantity : str
        Key without the entity.
    entity : str or None
    distribution : str
        ``"uniform"`` or ``"normal"``.
    width : float
        Half width (uniform) or standard deviation (normal): in the key's units, or a
        fraction of the nominal value when ``relative``.
    relative : bool
    """

    key: str
    quantity: str
    entity: str | None
    distribution: str
    width: float
    relative: bool


@dataclass(frozen=True)
class Tolerance:
    """A tolerance on one forward-model parameter.

    Attributes
    ----------
    parameter : str
        Parameter name (:mod:`uqrotor.diagnosis.causes`), or a nuisance
        (``unbalance_mass_radius``, ``unbalance_phase``).
    nominal : float
        Nominal value (SI; the factor 1 for ``viscosity_factor``).
    distribution : str
        ``"uniform"`` or ``"normal"``.
    width : float
        Half width (uniform) or standard deviation (normal), SI units of the parameter.
    units : str
    key : str
        The ``[tolerances]`` key it came from.
    """

    parameter: str
    nominal: float
    distribution: str
    width: float
    units: str
    key: str

    @property
    def bounds(self) -> tuple[float, float]:
        """``nominal +- width`` (uniform) or ``+- 3 std`` (normal)."""
        h = self.width if self.distribution == "uniform" else 3.0 * self.width
        return self.nominal - h, self.nominal + h

    @property
    def std(self) -> float:
        """Standard deviation (uniform: ``half width / sqrt 3``)."""
        return self.width / math.sqrt(3.0) if self.distribution == "uniform" else self.width

    def to_dict(self) -> dict:
        """JSON-ready description."""
        return {"parameter": self.parameter, "nominal": self.nominal,
                "distribution": self.distribution, "width": self.width, "units": self.units,
                "key": self.key}


def _width(value, key: str, relative_ok: bool, err) -> tuple[float, bool]:
    rel = False
    if isinstance(value, str):
        v = value.strip()
        m = _PM.match(v)
        if m is None:
            if v.endswith("%"):
                m = re.match(r"^([0-9.eE+-]+)\s*(%)$", v)
            if m is None:
                raise err(key, f"must be a number, '+-x', '+-x%' or a table with distribution, "
                               f"got {value!r}")
        try:
            w = float(m.group(1))
        except ValueError:
            raise err(key, f"must be a number, '+-x' or '+-x%', got {value!r}") from None
        rel = m.group(2) == "%"
        if rel:
            w /= 100.0
    elif isinstance(value, bool) or not isinstance(value, (int, float)):
        raise err(key, f"must be a number, '+-x', '+-x%' or a table, got {value!r}")
    else:
        w = float(value)
    if not (math.isfinite(w) and w > 0):
        raise err(key, f"width must be a finite number > 0, got {value!r}")
    if rel and not relative_ok:
        raise err(key, f"a relative (%) tolerance is not allowed for {key} (its nominal value "
                       f"may be 0: give it in the key's units), got {value!r}")
    return w, rel


def parse_tolerances(table: Mapping, *, bearings: Sequence[str], probes: Sequence[str],
                     error) -> list[ToleranceSpec]:
    """Validate a ``[tolerances]`` table.

    Parameters
    ----------
    table : dict
    bearings, probes : list of str
        Journal-bearing and probe names of the rig (for ``key[entity]``).
    error : callable
        ``error(key, message) -> Exception`` (the rig reader's ConfigError factory; ``key``
        relative to ``tolerances``).
    """
    if not isinstance(table, Mapping):
        raise error("", f"must be a table, got {table!r}")
    out = []
    for key, value in table.items():
        m = _KEY.match(str(key))
        q, ent = (m.group(1), m.group(2)) if m else (str(key), None)
        if m is None or q not in TOLERANCE_QUANTITIES:
            raise error(str(key), f"is not a tolerance (allowed: {sorted(TOLERANCE_QUANTITIES)}"
                                  ", optionally with [bearing] or [probe])")
        kind, _, _, rel_ok, _ = TOLERANCE_QUANTITIES[q]
        if ent is not None:
            names = {"bearing": bearings, "probe": probes}.get(kind)
            if names is None:
                raise error(str(key), f"{q} applies to the whole rig: no [entity], got {ent!r}")
            if ent not in names:
                raise error(str(key), f"{ent!r} must be one of the rig's {kind}s "
                                      f"{sorted(names)}")
        dist = "uniform"
        if isinstance(value, Mapping):
            extra = sorted(set(value) - {"distribution", "half_width", "std"})
            if extra:
                raise error(f"{key}.{extra[0]}", "is not a tolerance key (allowed: "
                                                 "distribution, half_width, std)")
            dist = value.get("distribution", "uniform")
            if dist not in DISTRIBUTIONS:
                raise error(f"{key}.distribution", f"must be one of {list(DISTRIBUTIONS)}, got "
                                                   f"{dist!r}")
            wkey = "half_width" if dist == "uniform" else "std"
            if wkey not in value:
                raise error(f"{key}.{wkey}", f"is required for a {dist} distribution")
            other = "std" if wkey == "half_width" else "half_width"
            if other in value:
                raise error(f"{key}.{other}", f"does not belong to a {dist} distribution")
            w, rel = _width(value[wkey], f"{key}.{wkey}", rel_ok, error)
        else:
            w, rel = _width(value, str(key), rel_ok, error)
        out.append(ToleranceSpec(str(key), q, ent, dist, w, rel))
    return out


def expand_tolerances(specs: Sequence[ToleranceSpec], *, clearances: Mapping[str, float],
                      viscosity: float, offsets: Mapping[str, tuple[float, float]],
                      probes: Sequence[str], unbalance_mass_radius: float = math.nan
                      ) -> list[Tolerance]:
    """Tolerances on the forward model's parameters (entity keys override the all-entities
    key). ``viscosity`` [Pa s] converts an absolute viscosity tolerance into one on the
    factor; ``unbalance_mass_radius`` [kg m] (the largest stated one) a relative one."""
    by = {}
    for s in sorted(specs, key=lambda s: s.entity is not None):  # entity entries last: win
        kind, units, quantity, _, _ = TOLERANCE_QUANTITIES[s.quantity]
        ents = [s.entity] if s.entity is not None else (
            list(clearances) if kind == "bearing" else list(probes) if kind == "probe"
            else [None])
        if kind == "probe":  # a rig probe no run measured has no parameter
            ents = [e for e in ents if e in probes]
        for e in ents:
            if quantity == "radial_clearance":
                nom = clearances[e]
                items = [(f"radial_clearance[{e}]", nom, s.width * nom if s.relative
                          else s.width, "m")]
            elif quantity == "viscosity_factor":
                items = [("viscosity_factor", 1.0, s.width if s.relative
                          else s.width / viscosity, "1")]
            elif quantity == "angle_offset":
                items = [(f"angle_offset[{e}]", 0.0, math.radians(s.width), "rad")]
            elif quantity == "offset":
                a = offsets.get(e, (0.0, 0.0))
                items = [(f"offset_x[{e}]", a[0], s.width, "m"),
                         (f"offset_y[{e}]", a[1], s.width, "m")]
            elif quantity == "unbalance_mass_radius":
                items = [("unbalance_mass_radius", unbalance_mass_radius,
                          s.width * unbalance_mass_radius if s.relative else s.width,
                          "kg m")]
            else:
                items = [("unbalance_phase", 0.0, math.radians(s.width), "rad")]
            for name, nom, w, u in items:
                by[name] = Tolerance(name, float(nom), s.distribution, float(w), u, s.key)
    if "unbalance_mass_radius" in by and not math.isfinite(by["unbalance_mass_radius"].width):
        raise InvalidInputError("unbalance_mass_radius tolerance in % needs a rig unbalance "
                                "(got none): give it in kg m")
    return list(by.values())
