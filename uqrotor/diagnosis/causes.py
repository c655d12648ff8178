"""The cause library of the run-level diagnosis: physics switched on, 1-4 parameters each.

Every candidate cause of a discrepancy between a rig's measurements and its nominal model is
a :class:`Cause`: a name, a few **physical** parameters (name, units, prior bounds that are
physically plausible, a linear or log transform for the fit), whether it applies to the rig
(and the reason when not), and how its parameters change the rig document
(:func:`apply_parameters`: the found cause written as ordinary rig keys, see
``docs/design/rotor_model.md``). :data:`CAUSES` lists the library; :func:`causes_for` makes
the rig-specific instances (bounds scale with the rig; per-bearing and per-probe names).

Parameter names are global (the forward model :class:`uqrotor.diagnosis.evidence.
RigEvidenceModel` takes one ``{name: value}`` dict for cause and tolerance parameters alike):
``quantity`` for a parameter shared by the whole rig, ``quantity[entity]`` for one bearing
or probe (entity = the rig's bearing name or the measurement's probe name).

===================  =====================================  =======  ========================
cause                parameters                             units    prior (transform)
===================  =====================================  =======  ========================
``viscosity``        ``viscosity_factor``                   1        [0.25, 4] (log)
``thermal``          ``viscosity_factor``,                  1        [0.25, 4] (log)
                     ``viscosity_beta`` (effective)         1/K      [0, 0.3] (linear)
``clearance``        ``radial_clearance[b]`` per journal    m        [0.5 c, 2 c] (linear),
                     bearing ``b``                                   clipped to c/R <= 0.02
``support``          ``pedestal_mass``,                     kg       [0.02, 5] x rotor mass
                                                                     per bearing (log)
                     ``pedestal_stiffness_x``, ``_y``       N/m      [k_lo, 1e10] (log),
                                                                     k_lo = min(1e4, 0.01
                                                                     k_ref)
                     ``pedestal_damping_ratio``             1        [0.005, 0.5] (log)
``support[b]``       the same four, ``...[b]``, one         (same)   (same); not in the
                     bearing's housing only                          default library
``seal``             ``seal_stiffness``,                    N/m      [-0.3, 0.5] k_ref
                     ``seal_cross_stiffness`` (at the       N/m      [-0.3, 0.3] k_ref
                     nominal onset speed, ~ speed),
                     ``seal_damping``,                      N s/m    [0, 0.6 sqrt(k_ref M)]
                     ``seal_force_x``                       N        [-0.5, 0.5] W
``misalignment``     ``offset_x[b]``, ``offset_y[b]`` of    m        [-10 c, 10 c] (linear)
                     the interior journal bearing ``b``
``bow``              ``bow_amplitude``, ``bow_angle``       m, rad   [0, 5 c_min], [-pi, pi]
                     of a half-sine bow (:data:`BOW_SHAPE`)
                     (linear in the complex bow: the
                     forward model gives the response per
                     unit bow, :attr:`Cause.linear`)
``probe_angle[p]``   ``angle_offset[p]``                    rad      [-10, 10] deg (linear)
===================  =====================================  =======  ========================

(``c``: the bearing's radial clearance, ``c_min`` the smallest; ``M`` rotor mass, ``W`` its
weight; ``k_ref = M omega_1^2`` with ``omega_1`` the first natural frequency of the rotor on
pinned journals, the stiffness scale of the first mode.)

Physics of each cause (the forward model implements it, the rig keys store it):

* ``viscosity``: every film's viscosity times a constant factor (oil grade, supply
  temperature). Rig key: the bearings' ``viscosity``.
* ``thermal``: viscosity falling with speed. The effective-temperature heat balance of
  :class:`uqrotor.physics.bearing.thermal.EffectiveTemperatureModel` (adiabatic film, all
  hot oil recirculated: ``carry_over = 1``, mean of inlet and outlet: ``fraction = 0.5``)
  with the exponential law ``mu = mu_s exp(-beta (T - T_s))`` through the supply viscosity
  ``mu_s = viscosity_factor x`` the rig's viscosity. ``rho cp`` is that of
  :func:`uqrotor.physics.bearing.lubricant.user_oil` (860 kg/m^3 x 2000 J/(kg K)); only
  ``beta / (rho cp)`` enters, so ``beta`` carries both. At ``beta = 0`` the cause is
  ``viscosity``; the film's temperature rise grows with speed, so on a wide speed range a
  constant factor and this law differ. Rig keys: ``thermal = "effective"``,
  ``viscosity_beta`` (the finite film's effective model, or, for ``model = "short"``,
  :class:`uqrotor.physics.bearing.effective_short.EffectiveShortFilm`).
* ``clearance``: one radial clearance per journal bearing. A prior bound that breaks the
  bearing's thin-film check (``c/R <= 0.02``, :mod:`uqrotor.physics.bearing.geometry`) is
  clipped to it and the clipping is recorded in :attr:`Parameter.clipped` and
  :attr:`Cause.notes` (never a silent skip).
* ``support``: a housing mode. Every journal bearing sits on a pedestal (mass, horizontal
  and vertical stiffness to ground, damping ``c = 2 zeta sqrt(k m)`` per direction); all
  bearings alike (the default: 4 parameters whatever the number of bearings), or one
  bearing (``support[b]``). A rig that has pedestals has them modified (their values are the
  nominal), a rig without gets ``[[pedestals]]`` blocks. Probes mounted on a housing read
  relative to its pedestal.
* ``seal``: a linear seal element at one node (the heaviest disk, else mid-span; the
  ``node`` of :attr:`Cause.options`): force ``-K q - C q' + F`` with
  ``K = [[k, kc], [-kc, k]]``, ``C = c I``, ``F = (f_x, 0)`` (paper 000's lip seals: a
  horizontal static force). The cross-coupling of an annular or labyrinth seal comes from
  the swirl of its fluid, a fraction of the surface speed, so it grows in proportion to the
  speed (``kc = f_swirl c Omega``, the whirl-frequency-ratio model; Childs 1993): the
  parameter ``seal_cross_stiffness`` is ``kc`` at the **reference speed**
  :attr:`RigFacts.seal_reference_speed`, the nominal rig's linear onset speed (where a
  seal's cross-coupling is what matters; the top measured speed when the nominal rig is
  stable over the onset scan), and ``kc(Omega) = seal_cross_stiffness Omega / Omega_ref``.
  A constant ``kc`` was the first version of this cause: it could not fit a seal whose
  cross-coupling rises with speed (4 of 6 virtual-rig seal cases ``unknown``).
  ``kc > 0`` drives forward whirl: it lowers the onset speed and moves the whirl frequency;
  ``k`` moves the critical speeds; ``f_x`` shifts the centreline horizontally. Rig key:
  ``[[seals]]`` with ``cross_coupled_stiffness_per_speed = kc / Omega_ref``.
* ``misalignment``: bush offsets of one journal bearing of a statically indeterminate rig (at
  least three supports): the load share, the static centreline and the coefficients
  change. Only the offset relative to the line through the other supports matters (a rigid
  motion of all bushes is absorbed by the probes' unknown dc references), so one bearing's
  offset is the whole cause: the interior journal bearing (``misalignment``), or, with
  several, one cause per interior journal bearing (``misalignment[b]``). A statically
  determinate rig: does not apply (an offset moves the journal with its bush and changes
  nothing else). The bush tilt (issue 10) is not a parameter yet. Rig key: the bearing's
  ``offset``.
* ``bow``: a residual bow of the half-sine shape (``[[bows]] shape = "half-sine"``,
  :data:`BOW_SHAPE`: ``sin(pi (z - z1) / (z2 - z1))`` between the two outermost supports,
  ``bow_amplitude`` at mid-span between them, the overhangs straight tangent lines; high
  spot at rotor angle ``bow_angle`` in the frame of the unbalance phases). The bowed
  shaft's elastic force and the shaft's stiffness-proportional damping on the bow's
  rotation, ``(1 + i Omega beta) K_shaft q_bow exp(i Omega t)``
  (:mod:`uqrotor.physics.rotor.bow`), excite a 1X response that turns phase through the
  critical unlike an unbalance, and the probes read the bowed shaft: at slow roll the bow
  itself. Why the half-sine rather than the constant-curvature arc: the residual bows a
  machine acquires in service, the gravity sag of a rotor left standing (creep) and the
  thermal bow of a rotor stopped hot or heated unevenly (a rub, casing stratification),
  are curved where the bending moment or the temperature difference across the shaft is,
  largest mid-span and nil at the bearings and over the overhangs (little moment, outside
  the heated casing): a uniform shaft's sag under its weight is within 0.7 % of the bow
  amplitude of the half-sine (the arc is up to 5.6 % off it), and the
  half-sine is the first bending mode of a shaft on pinned supports, the component of any
  bow that the first critical amplifies. An arc needs a uniform gradient along the whole
  shaft, overhangs included (a rig may still state one: ``[[bows]] shape = "arc"``). Both
  shapes have the same two parameters; a fit of both with a choice by BIC was not made (it
  would widen the look-elsewhere of the nominal cases for a shape difference that, on a
  two-support rig, shows mainly in the overhangs' slow roll).
* ``probe_angle[p]``: probe ``p``'s sensing axis is ``angle_offset[p]`` off its stated angle
  (both the 1X and the dc reading of that probe change). Rig key: the probe's ``angle_deg``
  (a measurement probe the rig lacks is added to ``[[probes]]``).

Residual unbalance, slow roll and dc references are *nuisances* of the inference, not
causes (``docs/design/diagnosis_runs.md``).
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.physics.bearing.geometry import MAX_CLEARANCE_RATIO
from uqrotor.validation import check_choice

__all__ = [
    "Parameter",
    "Cause",
    "CauseSpec",
    "CAUSES",
    "DEFAULT_CAUSES",
    "RigFacts",
    "causes_for",
    "get_cause",
    "apply_parameters",
    "split_name",
    "probe_spec",
    "start_points",
    "implausibility",
    "SEAL_MAX_SWIRL",
    "support_stiffness_lower",
    "SUPPORT_STIFFNESS_FLOOR",
    "SUPPORT_START_FREQUENCIES",
    "SUPPORT_START_RATIOS",
    "BOW_SHAPE",
]

#: m/s^2
_G = 9.80665
#: ``[[bows]] shape`` of the ``bow`` cause (module docstring: why the half-sine)
BOW_SHAPE = "half-sine"
_DEG = math.pi / 180.0


# ------------------------------------------------------------------------------------------
# parameters and causes
# ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Parameter:
    """One physical parameter of a cause.

    Attributes
    ----------
    name : str
        Global name, ``quantity`` or ``quantity[entity]`` (the key of ``predict(params)``).
    units : str
        SI units of ``value``, ``lower``, ``upper``, ``nominal``.
    lower, upper : float
        Prior bounds (physically plausible range).
    transform : str
        ``"linear"`` or ``"log"``: the scale the fit works on.
    nominal : float
        Value of the nominal rig (``inf`` for a stiffness the nominal rig does not have,
        i.e. rigid).
    description : str
    clipped : str
        Empty, or why a bound was clipped (e.g. the ``c/R`` check of the bearing).
    """

    name: str
    units: str
    lower: float
    upper: float
    transform: str
    nominal: float
    description: str
    clipped: str = ""

    def __post_init__(self) -> None:
        check_choice("transform", self.transform, ("linear", "log"))
        if not (math.isfinite(self.lower) and math.isfinite(self.upper)
                and self.lower < self.upper):
            raise InvalidInputError(f"bounds of {self.name} must be finite with lower < upper,"
                                    f" got [{self.lower}, {self.upper}]")
        if self.transform == "log" and not self.lower > 0:
            raise InvalidInputError(f"a log parameter needs lower > 0, got {self.name} "
                                    f"lower {self.lower}")

    @property
    def start(self) -> float:
        """A starting value inside the bounds: the nominal when it lies inside, else the
        (geometric, for log) middle of the prior."""
        if self.lower <= self.nominal <= self.upper:
            return float(self.nominal)
        if self.transform == "log":
            return math.sqrt(self.lower * self.upper)
        return 0.5 * (self.lower + self.upper)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description."""
        return {"name": self.name, "units": self.units, "lower": self.lower,
                "upper": self.upper, "transform": self.transform,
                "nominal": self.nominal if math.isfinite(self.nominal) else None,
                "description": self.description, "clipped": self.clipped}


@dataclass(frozen=True)
class Cause:
    """A candidate cause, instantiated for one rig.

    Attributes
    ----------
    name : str
        ``viscosity``, ``thermal``, ``clearance``, ``support``, ``support[b]``, ``seal``,
        ``misalignment`` (or ``misalignment[b]``), ``bow``, ``probe_angle[p]``.
    kind : str
        Library entry (:data:`CAUSES` key): the name without the ``[entity]``.
    description : str
    parameters : tuple of Parameter
        Empty when the cause does not apply.
    applicable : bool
    reason : str
        Why not, when not applicable ("" otherwise).
    notes : tuple of str
        Clipped bounds and other facts the report must show.
    linear : tuple of str
        Parameters the forward model provides a response *per unit* of (the inference
        profiles them in closed form): ``("bow_amplitude", "bow_angle")`` for ``bow`` (a
        complex amplitude ``b = bow_amplitude exp(i bow_angle)``, ``bow_response``).
    options : dict
        Rig facts of the cause (``node`` of a seal, ``bearing`` of a misalignment, ...).
    default : bool
        In the default library (:func:`causes_for` ``only_default=True``).
    nests : tuple of (str, dict)
        Causes this one contains as a special case: ``(name, {parameter: value})``, it
        reduces to cause ``name`` at these values of its extra parameters (``thermal`` at
        ``viscosity_beta = 0`` is ``viscosity``). The verdict names the richer cause over
        the one it nests only when the extra parameters earn their BIC
        (:mod:`uqrotor.diagnosis.verdict`).
    """

    name: str
    kind: str
    description: str
    parameters: tuple[Parameter, ...]
    applicable: bool = True
    reason: str = ""
    notes: tuple[str, ...] = ()
    linear: tuple[str, ...] = ()
    options: dict = field(default_factory=dict)
    default: bool = True
    nests: tuple = ()

    @property
    def parameter_names(self) -> list[str]:
        """Names of the parameters."""
        return [p.name for p in self.parameters]

    def nominal(self) -> dict[str, float]:
        """``{name: nominal}`` of the parameters."""
        return {p.name: p.nominal for p in self.parameters}

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (the ``candidates`` entries of the result)."""
        return {"name": self.name, "kind": self.kind, "description": self.description,
                "applicable": self.applicable, "reason": self.reason,
                "notes": list(self.notes), "linear": list(self.linear),
                "parameters": [p.to_dict() for p in self.parameters]}


@dataclass(frozen=True)
class CauseSpec:
    """Library entry: the generic description of a cause (rig-independent)."""

    kind: str
    description: str
    parameters: tuple[tuple[str, str, str], ...]  # (name template, units, meaning)
    per: str = ""  # "" (one per rig), "bearing", "probe"
    default: bool = True


#: the cause library, by kind
CAUSES: dict[str, CauseSpec] = {s.kind: s for s in (
    CauseSpec("viscosity", "film viscosity differs by a constant factor (oil grade, supply "
              "temperature)", (("viscosity_factor", "1", "factor on every film viscosity"),)),
    CauseSpec("thermal", "film viscosity falls with speed (effective-temperature heat "
              "balance of the film, exponential viscosity law)",
              (("viscosity_factor", "1", "factor on the supply viscosity"),
               ("viscosity_beta", "1/K", "viscosity-temperature coefficient"))),
    CauseSpec("clearance", "radial clearance of the journal bearings differs (wear, "
              "manufacturing)", (("radial_clearance[b]", "m", "radial clearance of b"),)),
    CauseSpec("support", "flexible bearing housings: pedestal mass, horizontal and vertical "
              "stiffness, damping (a housing mode), all bearings alike",
              (("pedestal_mass", "kg", "pedestal modal mass"),
               ("pedestal_stiffness_x", "N/m", "horizontal pedestal stiffness"),
               ("pedestal_stiffness_y", "N/m", "vertical pedestal stiffness"),
               ("pedestal_damping_ratio", "1", "damping ratio of the housing mode"))),
    CauseSpec("support_one", "flexible housing of one bearing", (
        ("pedestal_mass[b]", "kg", ""), ("pedestal_stiffness_x[b]", "N/m", ""),
        ("pedestal_stiffness_y[b]", "N/m", ""), ("pedestal_damping_ratio[b]", "1", "")),
        per="bearing", default=False),
    CauseSpec("seal", "seal forces at a node: direct and cross-coupled stiffness, damping, a "
              "horizontal static force (lip seal)",
              (("seal_stiffness", "N/m", "direct stiffness"),
               ("seal_cross_stiffness", "N/m", "cross-coupled stiffness (>0 drives forward "
                "whirl)"),
               ("seal_damping", "N s/m", "direct damping"),
               ("seal_force_x", "N", "horizontal static force on the rotor"))),
    CauseSpec("misalignment", "bush offset of an interior journal bearing of a statically "
              "indeterminate rig", (("offset_x[b]", "m", "horizontal bush offset"),
                                    ("offset_y[b]", "m", "vertical bush offset")),
              per="bearing"),
    CauseSpec("bow", "residual shaft bow (half-sine, first-mode-like): dynamic 1X response "
              "and slow-roll runout", (("bow_amplitude", "m", "bow at mid-span"),
                                   ("bow_angle", "rad", "rotor angle of the high spot"))),
    CauseSpec("probe_angle", "a probe's sensing angle is off its stated value",
              (("angle_offset[p]", "rad", "sensing-angle error of probe p"),), per="probe"),
)}

#: kinds in the default library
DEFAULT_CAUSES = tuple(k for k, s in CAUSES.items() if s.default)

_NAME = re.compile(r"^([a-z_]+)(?:\[([^\[\]]+)\])?$")


def split_name(name: str) -> tuple[str, str | None]:
    """``"radial_clearance[bearing1]"`` -> ``("radial_clearance", "bearing1")``."""
    m = _NAME.match(name) if isinstance(name, str) else None
    if m is None:
        raise InvalidInputError(f"parameter name must be 'quantity' or 'quantity[entity]', "
                                f"got {name!r}")
    return m.group(1), m.group(2)


def get_cause(kind: str) -> CauseSpec:
    """The library entry ``kind`` (InvalidInputError listing the kinds otherwise)."""
    check_choice("cause", kind, CAUSES)
    return CAUSES[kind]


# ------------------------------------------------------------------------------------------
# rig facts
# ------------------------------------------------------------------------------------------
def probe_spec(name: str, position: float, angle: float, housing: str = "") -> dict:
    """A probe as the forward model sees it: name, axial position [m], sensing angle [rad],
    housing (bearing name, ``""`` for ground)."""
    return {"name": str(name), "position": float(position), "angle": float(angle),
            "housing": str(housing)}


@dataclass
class RigFacts:
    """What the cause library needs to know about a rig (parsed once).

    Built by :meth:`from_document`; ``probes`` are the forward model's probes
    (:func:`probe_spec` dicts: the measurement's, else the rig's ``[[probes]]``).
    """

    document: dict
    file: str
    rig: Any
    probes: list[dict]
    journal: list[str]          # journal-bearing names
    clearances: dict[str, float]
    radii: dict[str, float]
    models: dict[str, str]
    oil: dict[str, str]         # bearing -> "" (constant viscosity) or why not
    rotor_mass: float
    first_frequency: float      # rad/s
    support_positions: list[float]
    interior: list[str]         # interior journal bearings (statically indeterminate rig)
    seal_node: int
    pedestals: dict[str, dict]  # bearing -> its pedestal table (existing)
    #: rad/s: where the seal cause states its cross-coupling (the nominal onset speed; set by
    #: the forward model, :class:`uqrotor.diagnosis.evidence.RigEvidenceModel`)
    seal_reference_speed: float = math.nan

    @classmethod
    def from_document(cls, document: Mapping, *, file: str = "<dict>",
                      probes: Sequence[Mapping] | None = None,
                      bearing_model: str | None = None) -> RigFacts:
        """Parse ``document`` (a rig TOML dict) and collect the facts.

        ``bearing_model`` overrides every bearing's film model (as the forward model does).
        """
        from uqrotor.physics.rotor.rig import parse_rig, set_bearing_model
        from uqrotor.solvers.rig_runs import rigid_support_frequency

        doc = set_bearing_model(copy.deepcopy(dict(document)), bearing_model)
        rig = parse_rig(doc, file=file)
        system = rig.system
        z = system.rotor.node_positions
        journal = [b.name for b in system.bearings]
        clear = {b.name: float(b.bearing.radial_clearance) for b in system.bearings}
        radii = {b.name: 0.5 * float(b.bearing.geometry.diameter) for b in system.bearings}
        models = {b.name: str(getattr(b.bearing, "model", "")) for b in system.bearings}
        oil = {}
        for t, b in zip(doc.get("bearings", []), system.bearings, strict=True):
            if "lubricant" in t:
                oil[b.name] = (f"bearing {b.name!r} names the lubricant {t['lubricant']!r} "
                               "(no constant 'viscosity' key to scale)")
            elif str(t.get("thermal", "isothermal")) == "thd":
                oil[b.name] = f"bearing {b.name!r} already has the THD film"
            else:
                oil[b.name] = ""
        mass = float(system.rotor.total_mass)
        try:
            w1 = 2 * math.pi * rigid_support_frequency(rig)
        except Exception:  # noqa: BLE001 - a rig without journal bearings, say
            w1 = float("nan")
        if not (w1 > 0 and math.isfinite(w1)):
            lo, hi = rig.speed_range
            w1 = hi
        supports = sorted([float(z[b.node]) for b in system.bearings]
                          + [float(z[s.node]) for s in system.supports])
        interior = []
        if len(supports) >= 3:
            lo, hi = supports[0], supports[-1]
            interior = [b.name for b in system.bearings if lo < z[b.node] < hi]
        disks = sorted(system.rotor.disks, key=lambda d: -d.mass)
        if disks:
            seal_node = int(disks[0].node)
        else:
            mid = 0.5 * (supports[0] + supports[-1]) if supports else 0.5 * z[-1]
            seal_node = int(np.argmin(np.abs(z - mid)))
        peds = {}
        tables = {p.get("name"): p for p in doc.get("pedestals", [])}
        for t in doc.get("bearings", []):
            if t.get("pedestal") is not None:
                peds[str(t.get("name"))] = dict(tables[t["pedestal"]])
        if probes is None:
            probes = [probe_spec(p.name, float(z[p.node]), p.angle,
                                 _housing_of(system, p)) for p in system.probes]
        return cls(document=doc, file=file, rig=rig, probes=[dict(p) for p in probes],
                   journal=journal, clearances=clear, radii=radii, models=models, oil=oil,
                   rotor_mass=mass, first_frequency=w1, support_positions=supports,
                   interior=interior, seal_node=seal_node, pedestals=peds)

    def reference_speed(self) -> float:
        """:attr:`seal_reference_speed`, or when it is not set (facts built without a forward
        model) the nominal rig's linear stability threshold over its ``[speed]`` range up
        to 1.25 x its top (the forward model's onset scan), else that top speed (rad/s)."""
        if self.seal_reference_speed > 0:
            return float(self.seal_reference_speed)
        from uqrotor.solvers.rig_runs import linear_threshold

        lo, hi = self.rig.speed_range
        st = linear_threshold(self.rig, np.linspace(lo, 1.25 * hi, 24))
        thr = float(getattr(st, "threshold_speed", math.nan)) if st is not None else math.nan
        self.seal_reference_speed = thr if math.isfinite(thr) and thr > 0 else float(hi)
        return self.seal_reference_speed

    @property
    def weight(self) -> float:
        """Rotor weight, N."""
        return self.rotor_mass * _G

    @property
    def k_ref(self) -> float:
        """Stiffness scale of the first mode ``M omega_1^2``, N/m."""
        return self.rotor_mass * self.first_frequency ** 2

    @property
    def c_min(self) -> float:
        """Smallest radial clearance, m."""
        return min(self.clearances.values()) if self.clearances else 1e-4


def _housing_of(system, probe) -> str:
    if not probe.relative_to_housing:
        return ""
    for b in system.bearings:
        if b.node == probe.node:
            return b.name
    return ""


# ------------------------------------------------------------------------------------------
# the rig-specific causes
# ------------------------------------------------------------------------------------------
def _viscosity(f: RigFacts) -> Cause:
    spec = CAUSES["viscosity"]
    bad = [r for r in f.oil.values() if r]
    if not f.journal:
        return Cause("viscosity", "viscosity", spec.description, (), False,
                     "the rig has no journal bearings")
    if bad:
        return Cause("viscosity", "viscosity", spec.description, (), False, "; ".join(bad))
    return Cause("viscosity", "viscosity", spec.description, (
        Parameter("viscosity_factor", "1", 0.25, 4.0, "log", 1.0,
                  "factor on every film viscosity"),))


def _thermal(f: RigFacts) -> Cause:
    spec = CAUSES["thermal"]
    base = _viscosity(f)
    if not base.applicable:
        return Cause("thermal", "thermal", spec.description, (), False, base.reason)
    beta0 = 0.0
    for t in f.document.get("bearings", []):
        if "viscosity_beta" in t and str(t.get("thermal", "isothermal")) == "effective":
            beta0 = float(t["viscosity_beta"])
    return Cause("thermal", "thermal", spec.description, (
        Parameter("viscosity_factor", "1", 0.25, 4.0, "log", 1.0,
                  "factor on the supply viscosity"),
        Parameter("viscosity_beta", "1/K", 0.0, THERMAL_BETA_MAX, "linear", beta0,
                  "viscosity-temperature coefficient of mu = mu_s exp(-beta (T - T_s)), "
                  "effective: it carries the heat balance's uncertainty too")),
        nests=(("viscosity", {"viscosity_beta": beta0}),))


def _clearance(f: RigFacts) -> Cause:
    spec = CAUSES["clearance"]
    if not f.journal:
        return Cause("clearance", "clearance", spec.description, (), False,
                     "the rig has no journal bearings")
    params, notes = [], []
    for b in f.journal:
        c = f.clearances[b]
        hi, clipped = 2.0 * c, ""
        cmax = MAX_CLEARANCE_RATIO * f.radii[b]
        if hi > cmax:
            clipped = (f"upper bound clipped from {hi:.4g} m to {cmax:.4g} m: the bearing's "
                       f"thin-film check needs c/R <= {MAX_CLEARANCE_RATIO} (R = "
                       f"{f.radii[b]:.4g} m)")
            hi = cmax
            notes.append(f"radial_clearance[{b}]: {clipped}")
        lo = 0.5 * c
        if hi <= c:  # the nominal is at the check limit already
            hi = min(cmax, c * (1 + 1e-6)) if cmax > c else c * (1 + 1e-9)
        params.append(Parameter(f"radial_clearance[{b}]", "m", lo, hi, "linear", c,
                                f"radial clearance of bearing {b}", clipped))
    return Cause("clearance", "clearance", spec.description, tuple(params), notes=tuple(notes))


#: lower bound of a pedestal stiffness: 1e4 N/m (issue 9), or for a light rig the stiffness
#: that puts the whole rotor on its pedestals at 0.1 x its first (pinned) frequency,
#: ``0.01 k_ref``, if that is lower (a softer housing has its mode below any slow roll)
SUPPORT_STIFFNESS_FLOOR = 1e4


def support_stiffness_lower(f: RigFacts) -> float:
    """Lower prior bound of the pedestal stiffnesses [N/m]:
    ``min(SUPPORT_STIFFNESS_FLOOR, 0.01 k_ref)``.

    1e4 N/m reaches the soft pedestals of machines (issue 9 sec. 4) but not those of a
    laboratory rotor of a few kg: the virtual Laval rig (2.9 kg, ``k_ref`` 5.7e4 N/m) draws
    housing modes at 0.35-0.8 of its top speed, i.e. series stiffnesses down to about
    6e3 N/m, which a 1e4 bound calls implausible. ``0.01 k_ref`` (``k_ref = M omega_1^2``)
    is the stiffness at which the whole rotor mass on its pedestals has its mode at 0.1 x
    the rotor's first pinned frequency: softer still, the housing mode lies below any
    slow-roll speed and the data cannot see it. Rigs with ``k_ref >= 1e6`` N/m keep 1e4.
    """
    return float(min(SUPPORT_STIFFNESS_FLOOR, 0.01 * f.k_ref))


def _support_params(f: RigFacts, suffix: str, bearing: str | None) -> list[Parameter]:
    share = f.rotor_mass / max(1, len(f.journal))
    ped = f.pedestals.get(bearing) if bearing else (
        next(iter(f.pedestals.values())) if f.pedestals else None)
    m0, kx0, ky0, z0 = math.inf, math.inf, math.inf, math.inf
    if ped is not None:
        m0 = float(np.mean(np.atleast_1d(np.asarray(ped["mass"], dtype=float))))
        k = np.asarray(ped["stiffness"], dtype=float)
        kk = k * np.eye(2) if k.ndim == 0 else (np.diag(k) if k.ndim == 1 else k)
        kx0, ky0 = float(kk[0, 0]), float(kk[1, 1])
        c = np.asarray(ped.get("damping", 0.0), dtype=float)
        cc = c * np.eye(2) if c.ndim == 0 else (np.diag(c) if c.ndim == 1 else c)
        z0 = float(cc[0, 0] / (2 * math.sqrt(kx0 * m0))) if kx0 > 0 else 0.0
    where = f"of bearing {bearing}" if bearing else "of every bearing"
    k_lo = support_stiffness_lower(f)
    return [
        Parameter(f"pedestal_mass{suffix}", "kg", 0.02 * share, 5.0 * share, "log", m0,
                  f"pedestal (housing) modal mass {where}"),
        Parameter(f"pedestal_stiffness_x{suffix}", "N/m", k_lo, 1e10, "log", kx0,
                  f"horizontal pedestal stiffness {where}"),
        Parameter(f"pedestal_stiffness_y{suffix}", "N/m", k_lo, 1e10, "log", ky0,
                  f"vertical pedestal stiffness {where}"),
        Parameter(f"pedestal_damping_ratio{suffix}", "1", 0.005, 0.5, "log", z0,
                  f"damping ratio of the housing mode {where} (c = 2 zeta sqrt(k m))"),
    ]


def _support(f: RigFacts) -> list[Cause]:
    spec = CAUSES["support"]
    if not f.journal:
        return [Cause("support", "support", spec.description, (), False,
                      "the rig has no journal bearings")]
    share = f.rotor_mass / max(1, len(f.journal))
    out = [Cause("support", "support", spec.description, tuple(_support_params(f, "", None)),
                 options={"journal_share": share})]
    one = CAUSES["support_one"]
    for b in f.journal:
        out.append(Cause(f"support[{b}]", "support_one", f"{one.description} {b}",
                         tuple(_support_params(f, f"[{b}]", b)),
                         options={"bearing": b, "journal_share": share}, default=False))
    return out


#: housing-mode frequencies of the support start design, x the top measured speed, and the
#: vertical / horizontal frequency ratios (a pedestal is usually stiffer vertically)
SUPPORT_START_FREQUENCIES = (0.25, 0.4, 0.55, 0.7, 0.85, 1.0, 1.3)
SUPPORT_START_RATIOS = (1.0, 2.0)


#: seal starts: cross-coupled stiffness at the reference speed, fractions of ``k_ref``
SEAL_START_CROSS = (0.02, 0.05, 0.1, 0.2)
#: seal starts: the swirl ratio that ties the damping to the cross-coupling
#: (``kc = f C Omega``; an annular seal's inlet swirl is about half the surface speed)
SEAL_START_SWIRL = 0.5


def start_points(cause: Cause, speed_max: float,
                 reference_speed: float = math.nan) -> list[dict[str, float]]:
    """Physically placed start points of a cause's fit, besides the generic design.

    A pedestal's signature is its housing mode: wherever that mode sits relative to the
    running range decides the shape of every Bode plot, and the chi2 over stiffnesses of
    1e4-1e10 N/m has one basin per ordering of the housing and rotor modes. A generic
    design in the prior box (log stiffness) lands in the wrong basin (issue 9: the Laval rig's
    33 Hz two-mass pedestals were fitted as a 0.1 kg, 0.65 MN/m housing, chi2 518 000 instead
    of 876 from a start near the truth). The support causes therefore start from housing
    modes placed in the measured range: mass the journal's share of the rotor, horizontal
    frequency :data:`SUPPORT_START_FREQUENCIES` x ``speed_max``, vertical
    :data:`SUPPORT_START_RATIOS` x that, damping ratio 0.05.

    A seal's cross-coupling destabilises and its damping stabilises: with the damping at
    its nominal 0 a cross-coupled stiffness large enough to move the 1X pulls the onset far
    below the measured one, and the fit stalls there (issue 9: a Laval seal fitted with
    ``C = 0`` and the onset 20 % low, chi2 4841 against 494 at the truth). The seal starts
    therefore pair each cross-coupling :data:`SEAL_START_CROSS` x ``k_ref`` (at
    ``reference_speed``) with the damping of an annular seal of swirl ratio
    :data:`SEAL_START_SWIRL`, ``C = kc / (f Omega_ref)``. The thermal cause starts from the
    coefficients :data:`THERMAL_START_BETA` at the nominal viscosity. Other causes: none
    (their generic design covers their prior).

    Parameters
    ----------
    cause : Cause
    speed_max : float
        Top measured speed [rad/s].
    reference_speed : float
        The seal cause's reference speed [rad/s] (NaN: no seal starts).

    Returns
    -------
    list of dict
        ``{parameter name: value}`` inside the cause's bounds.
    """
    if cause.kind == "seal" and cause.applicable:
        return _seal_starts(cause, reference_speed)
    if cause.kind == "thermal" and cause.applicable:
        par = {p.name: p for p in cause.parameters}
        if "viscosity_beta" in par and "viscosity_factor" in par:
            b = par["viscosity_beta"]
            return [{"viscosity_factor": 1.0, "viscosity_beta": min(v, b.upper)}
                    for v in THERMAL_START_BETA]
        return []
    if cause.kind not in ("support", "support_one") or not cause.applicable:
        return []
    if not (math.isfinite(speed_max) and speed_max > 0):
        raise InvalidInputError(f"speed_max must be a positive speed [rad/s], got {speed_max}")
    share = float(cause.options.get("journal_share", math.nan))
    by_kind = {}
    for p in cause.parameters:
        base = p.name.split("[")[0]
        by_kind[base] = p
    need = ("pedestal_mass", "pedestal_stiffness_x", "pedestal_stiffness_y",
            "pedestal_damping_ratio")
    if not math.isfinite(share) or any(n not in by_kind for n in need):
        return []

    def clip(p, v):
        return float(min(max(v, p.lower), p.upper))

    out = []
    m = clip(by_kind["pedestal_mass"], share)
    for fr in SUPPORT_START_FREQUENCIES:
        for ratio in SUPPORT_START_RATIOS:
            w = fr * speed_max
            out.append({by_kind["pedestal_mass"].name: m,
                        by_kind["pedestal_stiffness_x"].name: clip(
                            by_kind["pedestal_stiffness_x"], m * w ** 2),
                        by_kind["pedestal_stiffness_y"].name: clip(
                            by_kind["pedestal_stiffness_y"], m * (ratio * w) ** 2),
                        by_kind["pedestal_damping_ratio"].name: clip(
                            by_kind["pedestal_damping_ratio"], 0.05)})
    return out


#: largest plausible swirl ratio of a seal's fluid, its circumferential speed over the shaft
#: surface speed (``kc = f C Omega``): a fluid does not swirl faster than the shaft drags it
#: (inlet swirl brakes and anti-swirl injection give f < 0.5 or negative, Childs 1993)
SEAL_MAX_SWIRL = 1.0


def implausibility(cause: Cause, params: Mapping[str, float],
                   reference_speed: float = math.nan,
                   intervals: Mapping[str, Sequence[float]] | None = None) -> list[str]:
    """Why a cause's fitted parameters *together* are physically implausible (empty list:
    plausible); bounds of single parameters are the priors' job.

    ``seal``: the cross-coupling of a fluid seal is ``kc = f C Omega`` with the swirl ratio
    ``|f| <= SEAL_MAX_SWIRL`` (:data:`SEAL_MAX_SWIRL`), so ``|seal_cross_stiffness| <=
    SEAL_MAX_SWIRL seal_damping Omega_ref``: a fit that needs a cross-coupled stiffness
    without the damping that comes with it has found a destabilising force, not a seal (the
    virtual rig's stator-fixed radial force was fitted as a seal with C = 0, delta BIC 19).
    Only a cross-coupling the data establish counts: with ``intervals`` (``{name: (lo,
    hi)}``, the fit's 95 % intervals) the whole interval of ``seal_cross_stiffness`` must lie
    beyond the limit (a cross-coupling whose interval reaches the limit, or 0, is not a
    finding that needs a swirl; paper 000's lip seal: kc = 240 N/m, undetermined, C = 0).
    """
    if cause.kind != "seal" or not (math.isfinite(reference_speed) and reference_speed > 0):
        return []
    kc = float(params.get("seal_cross_stiffness", 0.0))
    c = float(params.get("seal_damping", 0.0))
    limit = SEAL_MAX_SWIRL * c * reference_speed
    low = abs(kc)
    if intervals is not None and "seal_cross_stiffness" in intervals:
        lo, hi = (float(v) for v in intervals["seal_cross_stiffness"])
        low = 0.0 if lo <= 0.0 <= hi or not (math.isfinite(lo) and math.isfinite(hi)) \
            else min(abs(lo), abs(hi))
    if kc == 0.0 or low <= limit:
        return []
    f = abs(kc) / (c * reference_speed) if c > 0 else math.inf
    return [f"seal_cross_stiffness {kc:.3g} N/m with seal_damping {c:.3g} N s/m needs a "
            f"swirl ratio |kc| / (C Omega_ref) = {f:.3g} > {SEAL_MAX_SWIRL:g} at the "
            f"reference speed {reference_speed:.4g} rad/s (a fluid swirling faster than the "
            "shaft: outside physical plausibility)"]


#: 1/K: upper bound of the thermal cause's ``viscosity_beta``. A mineral oil's own
#: coefficient is 0.02-0.06 1/K near 40 C; the candidate's heat balance (adiabatic film, all
#: hot oil carried over, mean of inlet and outlet) sets the temperature rise only to a factor
#: of a few (a bearing's feed flow, conduction to the housing and the effective-temperature
#: fraction all move it; the virtual rig's heated films rose 5-12 K at the top speed where
#: this balance gives ~2 K), and only ``beta x rise`` enters, so the bound allows the oil's
#: largest coefficient times a rise 5 x the balance's
THERMAL_BETA_MAX = 0.3
#: 1/K: the thermal cause's placed starts (the temperature rise at the top speed sets the
#: viscosity ratio there, exp(-beta dT): these span ratios from a few % to ~70 % on a
#: rise of a few K; a generic design over [0, 0.3] starts only at 0.06 and 0.24, and
#: from beta = 0 the fit stays on the viscosity factor)
THERMAL_START_BETA = (0.01, 0.02, 0.04, 0.08, 0.16)


def _seal_starts(cause: Cause, reference_speed: float) -> list[dict[str, float]]:
    k_ref = float(cause.options.get("k_ref", math.nan))
    if not (math.isfinite(reference_speed) and reference_speed > 0 and math.isfinite(k_ref)):
        return []
    par = {p.name: p for p in cause.parameters}
    need = ("seal_stiffness", "seal_cross_stiffness", "seal_damping", "seal_force_x")
    if any(n not in par for n in need):
        return []

    def clip(name, v):
        return float(min(max(v, par[name].lower), par[name].upper))

    out = []
    for frac in SEAL_START_CROSS:
        kc = clip("seal_cross_stiffness", frac * k_ref)
        out.append({"seal_stiffness": 0.0, "seal_cross_stiffness": kc,
                    "seal_damping": clip("seal_damping",
                                         kc / (SEAL_START_SWIRL * reference_speed)),
                    "seal_force_x": 0.0})
    return out


def _seal(f: RigFacts) -> Cause:
    spec = CAUSES["seal"]
    k, m, w = f.k_ref, f.rotor_mass, f.weight
    z = float(f.rig.system.rotor.node_positions[f.seal_node])
    return Cause("seal", "seal", spec.description, (
        Parameter("seal_stiffness", "N/m", -0.3 * k, 0.5 * k, "linear", 0.0,
                  "direct seal stiffness"),
        Parameter("seal_cross_stiffness", "N/m", -0.3 * k, 0.3 * k, "linear", 0.0,
                  "cross-coupled seal stiffness K = [[k, kc], [-kc, k]] at the nominal "
                  "onset speed, growing in proportion to the speed"),
        Parameter("seal_damping", "N s/m", 0.0, 0.6 * math.sqrt(k * m), "linear", 0.0,
                  "direct seal damping"),
        Parameter("seal_force_x", "N", -0.5 * w, 0.5 * w, "linear", 0.0,
                  "horizontal static force of the seal on the rotor")),
        options={"node": f.seal_node, "position": z, "k_ref": k},
        notes=(f"seal element at node {f.seal_node} (z = {z:.4g} m)",))


def _misalignment(f: RigFacts) -> list[Cause]:
    spec = CAUSES["misalignment"]
    if not f.interior:
        n = len(f.support_positions)
        why = (f"the rig is statically determinate ({n} supports): a bush offset moves the "
               "journal with its bush and changes no load, coefficient or reading relative to "
               "the housing" if n < 3 else
               "no journal bearing lies between the outermost supports")
        return [Cause("misalignment", "misalignment", spec.description, (), False, why)]
    out = []
    for b in f.interior:
        c = f.clearances[b]
        name = "misalignment" if len(f.interior) == 1 else f"misalignment[{b}]"
        a0 = [0.0, 0.0]
        for t in f.document.get("bearings", []):
            if t.get("name") == b and "offset" in t:
                a0 = [float(v) for v in t["offset"]]
        out.append(Cause(name, "misalignment", f"{spec.description}: {b}", (
            Parameter(f"offset_x[{b}]", "m", -10 * c, 10 * c, "linear", a0[0],
                      f"horizontal bush offset of {b}"),
            Parameter(f"offset_y[{b}]", "m", -10 * c, 10 * c, "linear", a0[1],
                      f"vertical bush offset of {b}")),
            options={"bearing": b},
            notes=("misalignment is fitted as bush offsets (load share, centreline, "
                   "coefficients); a bush tilt (rig key 'tilt', the rotor's film moments) is "
                   "not a parameter of the diagnosis' fast forward model",)))
    return out


def _bow(f: RigFacts) -> Cause:
    spec = CAUSES["bow"]
    if len(f.support_positions) < 2:
        return Cause("bow", "bow", spec.description, (), False,
                     "the bow needs two supports to vanish at")
    return Cause("bow", "bow", spec.description, (
        Parameter("bow_amplitude", "m", 0.0, 5.0 * f.c_min, "linear", 0.0,
                  "bow at mid-span between the outermost supports"),
        Parameter("bow_angle", "rad", -math.pi, math.pi, "linear", 0.0,
                  "rotor angle of the bow's high spot (frame of the unbalance phases)")),
        linear=("bow_amplitude", "bow_angle"),
        options={"shape": BOW_SHAPE, "supports": (f.support_positions[0],
                                              f.support_positions[-1])})


def _probe_angle(f: RigFacts) -> list[Cause]:
    spec = CAUSES["probe_angle"]
    return [Cause(f"probe_angle[{p['name']}]", "probe_angle",
                  f"{spec.description}: {p['name']}",
                  (Parameter(f"angle_offset[{p['name']}]", "rad", -10 * _DEG, 10 * _DEG,
                             "linear", 0.0, f"sensing-angle error of probe {p['name']}"),),
                  options={"probe": p["name"]}) for p in f.probes]


def causes_for(rig_document: Mapping | RigFacts, *, file: str = "<dict>",
               probes: Sequence[Mapping] | None = None, bearing_model: str | None = None,
               only_default: bool = False) -> list[Cause]:
    """Every cause of the library instantiated for a rig (applicable or not).

    Parameters
    ----------
    rig_document : dict or RigFacts
        The rig TOML document (or facts already collected).
    file : str
        Rig file name (error messages).
    probes : list of dict, optional
        :func:`probe_spec` dicts of the measurement's probes (default: the rig's).
    bearing_model : str, optional
        Film-model override (as the forward model's).
    only_default : bool
        Leave out the causes not in the default library (``support[b]``).

    Returns
    -------
    list of Cause
        Inapplicable causes are included with ``applicable=False`` and the reason (the
        inference lists them as skipped, never silently).
    """
    f = rig_document if isinstance(rig_document, RigFacts) else RigFacts.from_document(
        rig_document, file=file, probes=probes, bearing_model=bearing_model)
    out = [_viscosity(f), _thermal(f), _clearance(f), *_support(f), _seal(f),
           *_misalignment(f), _bow(f), *_probe_angle(f)]
    return [c for c in out if c.default] if only_default else out


# ------------------------------------------------------------------------------------------
# the rig document with parameters applied (the extended rig)
# ------------------------------------------------------------------------------------------
_GLOBAL = {"viscosity_factor", "viscosity_beta", "pedestal_mass", "pedestal_stiffness_x",
           "pedestal_stiffness_y", "pedestal_damping_ratio", "seal_stiffness",
           "seal_cross_stiffness", "seal_damping", "seal_force_x", "bow_amplitude",
           "bow_angle"}
_PER_BEARING = {"radial_clearance", "offset_x", "offset_y", "pedestal_mass",
                "pedestal_stiffness_x", "pedestal_stiffness_y", "pedestal_damping_ratio"}
_PER_PROBE = {"angle_offset"}
#: every parameter quantity and its units
QUANTITY_UNITS = {
    "viscosity_factor": "1", "viscosity_beta": "1/K", "radial_clearance": "m",
    "pedestal_mass": "kg", "pedestal_stiffness_x": "N/m", "pedestal_stiffness_y": "N/m",
    "pedestal_damping_ratio": "1", "seal_stiffness": "N/m", "seal_cross_stiffness": "N/m",
    "seal_damping": "N s/m", "seal_force_x": "N", "offset_x": "m", "offset_y": "m",
    "bow_amplitude": "m", "bow_angle": "rad", "angle_offset": "rad",
}
__all__.append("QUANTITY_UNITS")


def check_parameters(params: Mapping[str, float], facts: RigFacts) -> dict[str, float]:
    """Validate parameter names and values against a rig; returns a float dict."""
    out = {}
    bearings = set(facts.journal)
    probes = {p["name"] for p in facts.probes}
    for name, value in params.items():
        q, ent = split_name(name)
        ok = (ent is None and q in _GLOBAL) or (ent is not None and (
            (q in _PER_BEARING and ent in bearings) or (q in _PER_PROBE and ent in probes)))
        if not ok:
            raise InvalidInputError(
                f"parameter must be one of {sorted(_GLOBAL)} or quantity[entity] with "
                f"{sorted(_PER_BEARING)} of a bearing {sorted(bearings)} or "
                f"{sorted(_PER_PROBE)} of a probe {sorted(probes)}, got {name!r}")
        try:
            v = float(value)
        except (TypeError, ValueError):
            v = float("nan")
        if math.isnan(v) or (math.isinf(v) and not q.startswith("pedestal_stiffness")):
            raise InvalidInputError(f"{name} must be a finite number ({QUANTITY_UNITS[q]}), "
                                    f"got {value!r}")
        positive = ("viscosity_factor", "radial_clearance", "pedestal_mass",
                    "pedestal_stiffness_x", "pedestal_stiffness_y")
        if q in positive and not v > 0:
            raise InvalidInputError(f"{name} must be > 0 {QUANTITY_UNITS[q]}, got {v}")
        if q in ("viscosity_beta", "seal_damping", "bow_amplitude",
                 "pedestal_damping_ratio") and v < 0:
            raise InvalidInputError(f"{name} must be >= 0 {QUANTITY_UNITS[q]}, got {v}")
        out[name] = v
    return out


__all__.append("check_parameters")


def _pedestal_values(params, suffix, existing, name) -> dict | None:
    keys = [f"{k}{suffix}" for k in ("pedestal_mass", "pedestal_stiffness_x",
                                     "pedestal_stiffness_y", "pedestal_damping_ratio")]
    given = {k: params[k] for k in keys if k in params}
    if not given:
        return None
    if existing is None:
        if math.isinf(given.get(keys[1], math.inf)) and math.isinf(
                given.get(keys[2], math.inf)):
            return None  # rigid: no pedestal
        missing = [k for k in keys if k not in given]
        if missing:
            raise InvalidInputError(
                f"a new pedestal needs all of {keys}; missing {missing} (got {sorted(given)})")
    m0 = existing
    m = given.get(keys[0], float(np.mean(np.atleast_1d(m0["mass"]))) if m0 else math.nan)
    k0 = np.asarray(m0["stiffness"], float) if m0 else None
    kk0 = None if k0 is None else (k0 * np.eye(2) if k0.ndim == 0 else (
        np.diag(k0) if k0.ndim == 1 else k0))
    kx = given.get(keys[1], kk0[0, 0] if kk0 is not None else math.nan)
    ky = given.get(keys[2], kk0[1, 1] if kk0 is not None else math.nan)
    if math.isinf(kx) or math.isinf(ky):
        raise InvalidInputError(f"pedestal stiffness must be finite when the other direction is"
                                f" finite, got kx={kx}, ky={ky} ({name})")
    if keys[3] in given:
        z = given[keys[3]]
        damping = [2 * z * math.sqrt(kx * m), 2 * z * math.sqrt(ky * m)]
    else:
        damping = m0.get("damping", 0.0) if m0 else 0.0
    return {"name": name, "mass": float(m), "stiffness": [float(kx), float(ky)],
            "damping": damping}


def apply_parameters(rig_document: Mapping, params: Mapping[str, float], *,
                     facts: RigFacts | None = None, file: str = "<dict>",
                     probes: Sequence[Mapping] | None = None) -> dict:
    """The rig document with the parameters written as ordinary rig keys.

    Parameters
    ----------
    rig_document : dict
        Nominal rig TOML document (not modified).
    params : dict
        ``{name: value}`` (names of :data:`QUANTITY_UNITS`, per-entity ones as
        ``quantity[entity]``); missing names keep the nominal rig.
    facts : RigFacts, optional
        Facts of the nominal rig (parsed here when not given).
    probes : list of dict, optional
        The measurement's probes (:func:`probe_spec`); a probe with an ``angle_offset`` that
        the rig lacks is added to ``[[probes]]``.

    Returns
    -------
    dict
        A new rig document: viscosity factor -> bearing ``viscosity``; ``viscosity_beta`` > 0
        -> ``thermal = "effective"`` and ``viscosity_beta``; clearances; pedestals
        (``[[pedestals]]`` blocks, bearings' ``pedestal``); ``[[seals]]``; bush
        ``offset``; ``[[bows]]``; probe ``angle_deg``.
    """
    f = facts if facts is not None else RigFacts.from_document(rig_document, file=file,
                                                               probes=probes)
    p = check_parameters(params, f)
    doc = copy.deepcopy(dict(rig_document))
    bearings = doc.get("bearings", [])
    names = [str(t.get("name", f"bearing{i}")) for i, t in enumerate(bearings)]
    fac = p.get("viscosity_factor", 1.0)
    beta = p.get("viscosity_beta")
    for t, b in zip(bearings, names, strict=True):
        if fac != 1.0:
            if "viscosity" not in t:
                raise InvalidInputError(f"viscosity_factor needs a constant 'viscosity' in "
                                        f"bearing {b!r}, got keys {sorted(t)}")
            t["viscosity"] = float(t["viscosity"]) * fac
        if beta is not None and beta > 0:
            t["thermal"] = "effective"
            t["viscosity_beta"] = float(beta)
        elif beta is not None and beta == 0 and "viscosity_beta" in t:
            t.pop("viscosity_beta")
            t.pop("thermal", None)
        if f"radial_clearance[{b}]" in p:
            t["radial_clearance"] = p[f"radial_clearance[{b}]"]
        off = [float(v) for v in t.get("offset", [0.0, 0.0])]
        if f"offset_x[{b}]" in p:
            off[0] = p[f"offset_x[{b}]"]
        if f"offset_y[{b}]" in p:
            off[1] = p[f"offset_y[{b}]"]
        if f"offset_x[{b}]" in p or f"offset_y[{b}]" in p:
            t["offset"] = off
    # pedestals: all alike, then per bearing
    peds = doc.setdefault("pedestals", [])
    by_name = {q.get("name"): q for q in peds}
    for t, b in zip(bearings, names, strict=True):
        for suffix in ("", f"[{b}]"):
            existing = by_name.get(t.get("pedestal")) if t.get("pedestal") else None
            pname = t.get("pedestal") or f"{b}_housing"
            new = _pedestal_values(p, suffix, existing, pname)
            if new is None:
                continue
            if existing is not None:
                existing.update(new)
            else:
                peds.append(new)
                by_name[pname] = new
                t["pedestal"] = pname
    if not peds:
        doc.pop("pedestals")
    # seal
    seal_keys = ("seal_stiffness", "seal_cross_stiffness", "seal_damping", "seal_force_x")
    if any(p.get(k, 0.0) != 0.0 for k in seal_keys):
        kc = p.get("seal_cross_stiffness", 0.0)
        doc.setdefault("seals", []).append({
            "name": "seal_found", "node": int(f.seal_node),
            "stiffness": p.get("seal_stiffness", 0.0),
            "cross_coupled_stiffness_per_speed": kc / f.reference_speed() if kc else 0.0,
            "damping": p.get("seal_damping", 0.0),
            "force": [p.get("seal_force_x", 0.0), 0.0]})
    # bow
    if p.get("bow_amplitude", 0.0) != 0.0:
        doc.setdefault("bows", []).append({
            "shape": BOW_SHAPE, "amplitude": p["bow_amplitude"],
            "angle_deg": math.degrees(p.get("bow_angle", 0.0))})
    # probe angles
    rig_probes = doc.setdefault("probes", [])
    by_probe = {q.get("name"): q for q in rig_probes}
    for pr in f.probes:
        key = f"angle_offset[{pr['name']}]"
        if key not in p or p[key] == 0.0:
            continue
        t = by_probe.get(pr["name"])
        if t is None:
            t = {"name": pr["name"], "position": pr["position"],
                 "angle_deg": math.degrees(pr["angle"]),
                 "relative_to_housing": bool(pr.get("housing"))}
            rig_probes.append(t)
        t["angle_deg"] = float(t["angle_deg"]) + math.degrees(p[key])
    if not rig_probes:
        doc.pop("probes")
    return doc
