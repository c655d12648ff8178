"""Campaign model ``"rotor"``: parameters by path into a rig config -> linear stability
threshold, whirl frequency, critical speeds, eccentricity, optional run-up onset; and
:class:`BearingTables` (Sommerfeld-number bearing tables, ``linear_method = "tabulated"``).

Speeds are rad/s inside; names ending in ``_rpm`` are rpm.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from uqrotor.campaign.models.registry import ConfigKey, check_config, merge_config
from uqrotor.errors import ConfigError, ConvergenceError, InvalidInputError
from uqrotor.physics.rotor.rig import (
    BEARING_MODELS,
    RIG_KEYS,
    Rig,
    parse_rig,
    set_bearing_model,
)
from uqrotor.solvers.rig_runs import (
    linear_threshold,
    onset_summary,
    rigid_support_frequency,
    simulate_rig,
)
from uqrotor.solvers.transient.run import campaign_status
from uqrotor.validation import check_choice, check_positive, read_text_file

__all__ = ["RotorModel", "BearingTables", "ROTOR_DEFAULTS", "RIG_TABLES"]

_RPM = 2.0 * math.pi / 60.0
_REPO = Path(__file__).resolve().parents[3]
_DEFAULT_RIG = "data/rigs/pietkiewicz2017_jeffcott.toml"


# --------------------------------------------------------------------------------------------
# UQ campaign model
# --------------------------------------------------------------------------------------------
#: rig tables a RotorModel config carries (parameter paths reach into them)
RIG_TABLES = ("material", "materials", "shaft", "damping", "disks", "point_masses", "bearings",
              "supports", "pedestals", "unbalances", "static_loads", "probes", "speed",
              "seals", "bows", "tolerances")


def _rig_path(path: str) -> Path:
    p = Path(path)
    if p.is_absolute() or p.exists():
        return p
    return _REPO / p


def _rig_document(path: str) -> tuple[dict, str]:
    p = _rig_path(path)
    try:
        text = read_text_file(p, "rig file")
    except ConfigError as exc:
        raise ConfigError(exc.detail, file=str(p), key="model.config.rig") from None
    try:
        return tomllib.loads(text), text
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"is not valid TOML: {exc}", file=str(p)) from None


def _split_offsets(bearings) -> None:
    """``offset = [a_x, a_y]`` (m) and ``tilt = [dx/dz, dy/dz]`` (rad) of each bearing table ->
    ``offset_x``, ``offset_y``, ``tilt_x``, ``tilt_y``, so a parameter can reach one of them."""
    for b in bearings if isinstance(bearings, list) else []:
        if not isinstance(b, dict):
            continue
        for key in ("offset", "tilt"):
            if key in b:
                vx, vy = b.pop(key)
                b[f"{key}_x"], b[f"{key}_y"] = float(vx), float(vy)
            else:
                b.setdefault(f"{key}_x", 0.0)
                b.setdefault(f"{key}_y", 0.0)


def _is_array(table: str) -> bool:
    """Is the rig table ``table`` an array of tables (``[[disks]]``)?"""
    return RIG_KEYS[""][table].startswith("array")


def _model_tables(doc: dict) -> dict:
    """Rig tables of a rig document (every one of :data:`RIG_TABLES`: the absent arrays of
    tables empty, the absent tables ``{}``), each bearing with ``offset_x``/``offset_y`` (m) and
    ``tilt_x``/``tilt_y`` (rad) keys (:func:`_split_offsets`)."""
    out = {k: copy.deepcopy(doc[k]) for k in RIG_TABLES if k in doc}
    for k in RIG_TABLES:
        if k not in out and _is_array(k):
            out[k] = []
        elif k not in out:
            out[k] = {}
    _split_offsets(out.get("bearings"))
    return out


#: the rotor model's own keys (the rig tables come from the rig file the config selects)
_BASE_DEFAULTS = {
    "rig": _DEFAULT_RIG, "bearing_model": "short", "eccentricity_speed_rpm": 3000.0,
    "linear_method": "full", "film_moment": "", "n_modes": 4,
    "runup": {"enabled": False, "speed_start_rpm": 3000.0, "speed_stop_rpm": 7000.0,
              "duration": 3.0, "time_step": 0.0, "k1": True, "k1_percent": 20.0}}

#: meaning, units and check of the ``"rotor"`` model's keys (rig tables: docs/design/
#: rotor_model.md; a bearing's ``offset`` is split into ``offset_x``, ``offset_y`` [m])
ROTOR_KEYS = {
    "rig": ConfigKey("rig file, relative to the working directory or the repository",
                     "string"),
    "bearing_model": ConfigKey("film model of every bearing, '' keeps the rig's", "choice",
                               ("short", "finite", "table", "")),
    "linear_method": ConfigKey("'full' or 'tabulated' (Sommerfeld or film tables)", "choice",
                               ("full", "tabulated")),
    "eccentricity_speed_rpm": ConfigKey("speed of the eccentricity QoIs [rev/min]"),
    "film_moment": ConfigKey("couple the film moment and the shaft slope at every journal "
                             "(finite films): true, false, or \"\" to keep each bearing's",
                             "any"),
    "n_modes": ConfigKey("modes of the linear analyses", "integer", minimum=1),
    "runup": ConfigKey("run-up table: enabled, speed_start_rpm, speed_stop_rpm, duration, "
                       "time_step, k1, k1_percent", "table"),
    "runup.enabled": ConfigKey("also integrate a run-up for the onset QoIs", "boolean"),
    "runup.speed_start_rpm": ConfigKey("run-up start speed [rev/min]"),
    "runup.speed_stop_rpm": ConfigKey("run-up stop speed [rev/min]"),
    "runup.duration": ConfigKey("run-up duration [s]"),
    "runup.time_step": ConfigKey("time step [s], 0: automatic", "nonnegative"),
    "runup.k1": ConfigKey("k-1 random load", "boolean"),
    "runup.k1_percent": ConfigKey("k-1 range [%]"),
    **{k: ConfigKey(f"rig {'[[' + k + ']]' if _is_array(k) else '[' + k + ']'} "
                    "(docs/design/rotor_model.md)", "list" if _is_array(k) else "table")
       for k in RIG_TABLES},
}


def resolve_rotor_config(config: Mapping, defaults: Mapping = _BASE_DEFAULTS,
                         keys: Mapping = ROTOR_KEYS, model: str = "rotor") -> dict:
    """The full config of a rig-based model: ``defaults``, the tables of the rig file the
    config selects (``rig``), then the config's own keys (tables merged key by key).

    Idempotent (a full config resolves to itself), so the factory may be handed either.
    Unknown keys are :class:`ConfigError` naming ``model.config.<key>``.
    """
    user = copy.deepcopy(dict(config))
    rig = user.get("rig", defaults["rig"])
    keys["rig"].check("model.config.rig", rig)
    doc, _ = _rig_document(rig)
    base = {**copy.deepcopy(dict(defaults)), **_model_tables(doc)}
    _split_offsets(user.get("bearings"))
    return merge_config(base, user, keys=keys, model=model)


#: default ``[model.config]`` of the ``"rotor"`` campaign model (default rig's tables)
try:
    ROTOR_DEFAULTS = resolve_rotor_config({})
except ConfigError:  # pragma: no cover - package installed without its data folder
    ROTOR_DEFAULTS = copy.deepcopy(_BASE_DEFAULTS)

_QOI_SPECS = {
    "threshold_speed": ("rad/s", "linear stability threshold speed"),
    "threshold_speed_rpm": ("rpm", "linear stability threshold speed"),
    "whirl_frequency": ("Hz", "whirl frequency at the threshold"),
    "whirl_frequency_ratio": ("1", "whirl frequency / running frequency at the threshold"),
    "critical_speed_1": ("rad/s", "first critical speed (damped natural frequency = 1X)"),
    "critical_speed_2": ("rad/s", "second critical speed"),
    "eccentricity_ratio": ("1", "eccentricity ratio of the first bearing"),
    "max_eccentricity_ratio": ("1", "largest eccentricity ratio over the bearings (at a "
                                    "bearing end for a tilted film)"),
    "min_film_thickness": ("m", "smallest minimum film thickness over the bearings (at a "
                                "bearing end for a tilted film)"),
    "response_amplitude": ("m", "largest 1X unbalance response amplitude (zero-to-peak) "
                                "over the probes"),
}
_RUNUP_SPECS = {
    "onset_speed": ("rad/s", "run-up onset speed of the sub-synchronous instability"),
    "onset_class": ("1", "classification at the onset: 0 none, 1 whirl, 2 whip"),
    "max_runup_eccentricity_ratio": ("1", "largest eccentricity ratio during the run-up"),
}
_CLASSES = {"none": 0.0, "whirl": 1.0, "whip": 2.0}

class BearingTables:
    """A rotor system whose bearings are linearised from Sommerfeld-number tables.

    For a rigid, aligned, isothermal film with a constant viscosity and a load of fixed
    direction, the dimensionless coefficients ``K c / W`` and ``B c Omega / W`` depend on the
    Sommerfeld number ``S = mu N L D (R/c)^2 / W`` alone (and on L/D and the layout). With the
    bearing loads fixed by statics (a two-bearing rotor without pedestals or other supports is
    statically determinate: the reactions do not depend on the films), the coefficients at
    any speed, clearance and viscosity are an interpolation in ``ln S`` (cubic spline) of one
    table of bearing equilibria per bearing, built once per bearing geometry and cached.
    :mod:`uqrotor.solvers.modal` uses :meth:`linearized_bearings` instead of solving the
    kinetostatic equilibrium at every speed (the ``linear_method = "tabulated"`` option of
    :class:`RotorModel`; measured within 0.01 rpm (short film) and 2 rpm (finite film) of the
    full analysis on the paper-004 rig, ``benchmarks/bench_campaign.py``).

    Parameters
    ----------
    system : RotorSystem
        Two :class:`~uqrotor.physics.rotor.BearingSupport` s with isothermal
        :class:`~uqrotor.physics.bearing.JournalBearing` s, no pedestals, no spring supports.
    reactions : (2, 2) array_like
        Static film force on each journal (N), from one kinetostatic equilibrium.
    cache : dict, optional
        Shared table cache (key: bearing geometry, model and load direction).
    """

    #: table points per decade of S
    POINTS_PER_DECADE = 16

    def __init__(self, system, reactions, cache: dict | None = None):
        from uqrotor.physics.bearing import JournalBearing

        bad = None
        if len(system.bearings) != 2 or system.pedestals or system.supports:
            bad = "two bearings, no pedestals and no spring supports (statically determinate)"
        if any(getattr(b, "moment", False) for b in system.bearings):
            bad = ("force-only films (film_moment = false): a moment-coupled film depends on "
                   "its tilt too, not on S alone")
        for b in system.bearings:
            jb = b.bearing
            if not isinstance(jb, JournalBearing) or (
                    jb.thermal is not None and jb.thermal_model.active) or np.ptp(
                    jb.problem.viscosity) != 0.0 or jb.geometry.supply_pressure != 0.0 or \
                    jb.geometry.cavitation_pressure != 0.0:
                bad = ("isothermal JournalBearing films with a constant viscosity and ambient "
                       "supply and cavitation pressures (else S is not the only parameter)")
        if bad is not None:
            raise InvalidInputError(f"linear_method 'tabulated' needs {bad}; use 'full'")
        self._system = system
        self.reactions = np.asarray(reactions, dtype=float).reshape(2, 2)
        self._cache = {} if cache is None else cache

    def __getattr__(self, name):
        return getattr(self._system, name)

    def _table(self, k: int, s_needed: float):
        from scipy.interpolate import CubicSpline

        jb = self._system.bearings[k].bearing
        g = jb.geometry
        w = -self.reactions[k]  # load applied to the journal
        wmag = float(np.hypot(*w))
        u = w / wmag
        # the dimensionless coefficients depend on S and on the clearance-free geometry only
        holes = tuple((h.diameter / g.diameter, h.angle_deg, h.axial_position / g.length)
                      for h in g.supply_holes)
        key = (round(g.length / g.diameter, 12), g.layout, g.groove_width_deg,
               g.groove_angles_deg, holes, jb.model, str(jb.grid), jb.problem.cavitation,
               round(float(u[0]), 6) + 0.0, round(float(u[1]), 6) + 0.0)
        entry = self._cache.get(key)
        ls_needed = math.log(s_needed)
        if entry is None or not entry[0] <= ls_needed <= entry[1]:
            lo, hi = (ls_needed - 1.0, ls_needed + 1.0) if entry is None else (
                min(entry[0], ls_needed - 0.5), max(entry[1], ls_needed + 0.5))
            n = max(8, int(math.ceil((hi - lo) / math.log(10) * self.POINTS_PER_DECADE)))
            ls = np.linspace(lo, hi, n)
            mu = float(jb.problem.viscosity.flat[0])
            c = g.radial_clearance
            # S = mu N L D (R/c)^2 / W: choose the speed that gives each S at this load
            speeds = np.exp(ls) * wmag / (mu * g.length * g.diameter * (0.5 * g.diameter / c)
                                          ** 2) * 2 * math.pi
            kk, cc = [], []
            guess = None
            for om in speeds:
                op = jb.equilibrium(w, float(om), initial_position=guess) if \
                    jb.model == "finite" else jb.equilibrium(w, float(om))
                guess = op.position
                kk.append(np.asarray(op.stiffness).ravel() * c / wmag)
                cc.append(np.asarray(op.damping).ravel() * c * om / wmag)
            entry = (lo, hi, CubicSpline(ls, np.array(kk), axis=0),
                     CubicSpline(ls, np.array(cc), axis=0))
            self._cache[key] = entry
        return entry

    def linearized_bearings(self, speed: float):
        """Stiffness and damping (2x2 each, global frame) of both bearings at ``speed``."""
        ks, cs = [], []
        for k, b in enumerate(self._system.bearings):
            jb = b.bearing
            g = jb.geometry
            wmag = float(np.hypot(*self.reactions[k]))
            mu = float(jb.problem.viscosity.flat[0])
            c = g.radial_clearance
            s_num = mu * speed / (2 * math.pi) * g.length * g.diameter * (
                0.5 * g.diameter / c) ** 2 / wmag
            _, _, kbar, cbar = self._table(k, s_num)
            ls = math.log(s_num)
            ks.append(kbar(ls).reshape(2, 2) * wmag / c)
            cs.append(cbar(ls).reshape(2, 2) * wmag / (c * speed))
        return ks, cs



class RotorModel:
    """Campaign model ``"rotor"``: one parameter sample -> rig -> linear analyses (+ run-up).

    The config (``[model.config]``, defaults :data:`ROTOR_DEFAULTS`) holds ``rig`` (rig file,
    relative to the working directory or the repository), ``bearing_model`` (``"short"``
    default for speed, ``"finite"``, ``"table"`` (the finite film from its cached
    dimensionless force table, docs/design/film_table.md; built once in the main process
    before the samples run), or ``""`` to keep the rig's), ``film_moment`` (``""``
    keeps each bearing's own choice, ``true``/``false`` sets it for every bearing: couple the
    film moment and the shaft slope at the journals, finite films only; docs/design/
    rotor_model.md "Journal tilt"), ``linear_method``
    (``"full"``: kinetostatic equilibrium with the nonlinear bearings at every speed;
    ``"tabulated"``: table bearings serve every rig as they are; otherwise bearing
    coefficients from Sommerfeld-number tables, :class:`BearingTables`, for statically
    determinate two-bearing rigs (2-3x faster), and for other rigs with finite bearings the
    film table of each bearing (equilibrium and coefficients at closed-form cost, any number
    of bearings, pedestals and supports)),
    ``eccentricity_speed_rpm``,
    ``n_modes``, a ``runup`` table (``enabled``, ``speed_start_rpm``, ``speed_stop_rpm``,
    ``duration`` s, ``time_step`` s (0: automatic), ``k1``, ``k1_percent``) and the rig tables
    of the ``rig`` file (``bearings``, ``disks``, ``unbalances``, ``speed``, ...; the config's
    own tables are merged over them, key by key, :data:`ROTOR_KEYS`). Parameter
    paths reach into those tables, e.g. ``"bearings.*.radial_clearance"``,
    ``"bearings.*.viscosity"``, ``"unbalances.0.mass_radius"`` (kg m),
    ``"bearings.0.offset_y"`` (misalignment a_y of the first bush, m),
    ``"bearings.0.tilt_y"`` (angular misalignment dy/dz of the first bush, rad; needs a
    finite film), ``"disks.0.mass"``; :func:`uqrotor.campaign.load_campaign` refuses a path
    the selected rig lacks.

    QoIs: ``threshold_speed`` (rad/s) and ``threshold_speed_rpm``, ``whirl_frequency`` (Hz),
    ``whirl_frequency_ratio``, ``critical_speed_1``/``_2`` (rad/s), ``eccentricity_ratio``
    (first bearing, mid-plane), ``max_eccentricity_ratio`` and ``min_film_thickness`` (m;
    the largest eccentricity along each bearing, at an end for a tilted film) and
    ``response_amplitude`` (m, the largest 1X unbalance response over the rig's probes) at
    ``eccentricity_speed_rpm``; NaN where absent (stable over the ``speed.range_rpm`` grid, one
    critical speed only). With ``runup.enabled``: ``onset_speed`` (rad/s), ``onset_class``
    (0 none, 1 whirl, 2 whip) and ``max_runup_eccentricity_ratio`` from a run-up with the k-1
    load drawn from the sample's generator. A failed equilibrium raises ConvergenceError (the
    campaign records status 1); contact or a failed run-up returns its status.
    """

    #: name, own defaults and keys (the ``"onset"`` model extends them)
    NAME, BASE_DEFAULTS, KEYS = "rotor", _BASE_DEFAULTS, ROTOR_KEYS

    @classmethod
    def resolve(cls, config: Mapping) -> dict:
        """Full config for a user's ``[model.config]`` (:func:`resolve_rotor_config`)."""
        return resolve_rotor_config(config, cls.BASE_DEFAULTS, cls.KEYS, cls.NAME)

    def __init__(self, config: dict):
        merged = self.resolve(config)
        check_config(merged, self.KEYS)
        self.config = merged
        self.rig_file = str(merged["rig"])
        self._doc, self._text = _rig_document(self.rig_file)
        #: every file the config reads -> its text (part of the resume fingerprint)
        self.input_files = {str(_rig_path(self.rig_file).resolve()): self._text}
        bm = merged.get("bearing_model") or None
        if bm is not None:
            check_choice("bearing_model", bm, BEARING_MODELS)
        self.bearing_model = bm
        fm = merged.get("film_moment", "")
        if fm not in ("", True, False):
            raise ConfigError(f"must be true, false or \"\" (keep each bearing's), got {fm!r}",
                              key="model.config.film_moment")
        self.film_moment = None if fm == "" else bool(fm)
        self.linear_method = check_choice("linear_method", merged.get("linear_method", "full"),
                                          ("full", "tabulated"))
        self._tables: dict = {}
        self.runup = bool(merged.get("runup", {}).get("enabled", False))
        specs = dict(_QOI_SPECS, **(_RUNUP_SPECS if self.runup else {}))
        from uqrotor.uq.runner import OutputSpec

        self.outputs = {k: OutputSpec(u, n) for k, (u, n) in specs.items()}
        rig, _ = self.build({})  # fail now (ConfigError naming file and key), not per sample
        # build / load each film table once here (disk cache), before the samples run in
        # workers; keep only the keys (the model is pickled to the workers)
        self.film_table_digests = [b.bearing.table_film.table.digest
                                   for b in rig.system.bearings
                                   if getattr(b.bearing, "model", None) == "table"]

    def build(self, overrides: Mapping[str, float], bearing_model: str | None = None
              ) -> tuple[Rig, dict]:
        """The rig of one sample (``overrides``: ``{path: value}``) and the merged config;
        ``bearing_model`` replaces the config's for this rig."""
        from uqrotor.campaign import apply_overrides

        c = apply_overrides(self.config, overrides)
        doc = {"rig": copy.deepcopy(self._doc.get("rig", {}))}
        for k in RIG_TABLES:
            if k in c and c[k] not in ({}, []):
                doc[k] = copy.deepcopy(c[k])
        model = bearing_model or self.bearing_model
        for b in doc.get("bearings", []):
            b["offset"] = [b.pop("offset_x", 0.0), b.pop("offset_y", 0.0)]
            tilt = [b.pop("tilt_x", 0.0), b.pop("tilt_y", 0.0)]
            if tilt != [0.0, 0.0]:
                b["tilt"] = tilt
            if self.film_moment is not None:
                b["film_moment"] = self.film_moment
        set_bearing_model(doc, model)
        rig = parse_rig(doc, file=str(_rig_path(self.rig_file)), config_text=self._text)
        return rig, c

    def evaluate(self, overrides: Mapping[str, float], rng: np.random.Generator) -> dict:
        """QoIs of one sample (see the class docstring)."""
        from uqrotor.solvers.equilibrium import solve_equilibrium
        from uqrotor.solvers.modal import linearized_matrices

        rig, c = self.build(overrides)
        lo, hi = rig.speed_range
        w_e = check_positive("eccentricity_speed_rpm", c["eccentricity_speed_rpm"], "rpm") * _RPM
        eq = solve_equilibrium(rig.system, w_e)
        analysed = rig
        if self.linear_method == "tabulated":
            analysed = self._tabulated(rig, eq, overrides)
        st = linear_threshold(analysed, np.linspace(lo, hi, rig.n_speeds), int(c["n_modes"]))
        if st is None:
            raise ConvergenceError("linear stability analysis failed (no equilibrium or no "
                                   f"threshold refinement over {lo:.4g}-{hi:.4g} rad/s)")
        crit = np.asarray(st.critical_speeds, dtype=float)
        ecc = np.asarray(eq.eccentricity_ratio, dtype=float)
        edge = np.asarray(eq.edge_eccentricity_ratio if eq.edge_eccentricity_ratio is not None
                          else ecc, dtype=float)
        clear = np.array([b.bearing.radial_clearance for b in rig.system.bearings])
        amp = float("nan")
        if rig.system.unbalances and rig.system.probes:
            # 1X response at the same speed, about the equilibrium just solved
            m, cm, km = linearized_matrices(rig.system, w_e, eq)
            pv = np.array([rig.system.probe_vector(p) for p in rig.system.probes])
            resp = np.linalg.solve(km - w_e * w_e * m + 1j * w_e * cm,
                                   w_e * w_e * rig.system.unbalance_force_shape())
            amp = float(np.max(np.abs(pv @ resp)))
        out = {
            "threshold_speed": float(st.threshold_speed),
            "threshold_speed_rpm": float(st.threshold_speed_rpm),
            "whirl_frequency": float(st.whirl_frequency),
            "whirl_frequency_ratio": float(st.whirl_frequency_ratio)
            if np.isfinite(st.threshold_speed) else float("nan"),
            "critical_speed_1": float(crit[0]) if crit.size > 0 else float("nan"),
            "critical_speed_2": float(crit[1]) if crit.size > 1 else float("nan"),
            "eccentricity_ratio": float(ecc[0]),
            "max_eccentricity_ratio": float(np.max(edge)),
            "min_film_thickness": float(np.min(clear * (1.0 - edge))),
            "response_amplitude": amp,
            "status": int(st.status), "message": st.message,
        }
        if self.runup:
            out.update(self._runup(rig, c["runup"], rng))
        return out

    def _tabulated(self, rig: Rig, eq, overrides) -> Rig:
        """The rig the ``"tabulated"`` linear analysis runs on: table bearings as they are;
        else Sommerfeld-number tables (statically determinate two-bearing rigs); else, for
        finite bearings, the same sample with film-table bearings."""
        models = {getattr(b.bearing, "model", None) for b in rig.system.bearings}
        if models == {"table"}:
            return rig
        try:
            tables = BearingTables(rig.system, eq.bearing_force, self._tables)
        except InvalidInputError:
            if models != {"finite"}:
                raise
            table_rig, _ = self.build(overrides, bearing_model="table")
            return table_rig
        return dataclasses.replace(rig, system=tables)

    def _runup(self, rig: Rig, r: Mapping[str, Any], rng: np.random.Generator) -> dict:
        w0 = check_positive("runup.speed_start_rpm", r["speed_start_rpm"], "rpm") * _RPM
        w1 = check_positive("runup.speed_stop_rpm", r["speed_stop_rpm"], "rpm") * _RPM
        dt = float(r.get("time_step", 0.0)) or None
        sim = simulate_rig(rig, speed_start=w0, speed_stop=w1,
                           duration=float(r["duration"]), time_step=dt,
                           k1=bool(r.get("k1", True)), k1_percent=float(r.get("k1_percent", 20)),
                           rng=rng, segments=1)
        res = {"max_runup_eccentricity_ratio":
               float(sim.dataset["eccentricity_ratio"].max())}
        if sim.status != 0:
            return {**res, "onset_speed": float("nan"), "onset_class": float("nan"),
                    "status": campaign_status(sim.status), "message": sim.message}
        summary, o = onset_summary(sim.dataset, natural_frequency=rigid_support_frequency(rig))
        return {**res, "onset_speed": float(o.onset_speed) if o.detected else float("nan"),
                "onset_class": _CLASSES[summary["classification"]]}


def _register() -> None:
    from uqrotor.campaign import register_model

    register_model("rotor", RotorModel, defaults=ROTOR_DEFAULTS, replace=True,
                   keys=ROTOR_KEYS, resolve=RotorModel.resolve,
                   positive={"radial_clearance", "viscosity", "diameter", "length",
                             "outer_diameter", "youngs_modulus", "density",
                             "eccentricity_speed_rpm"},
                   description="rig file -> linear stability threshold, whirl frequency, "
                               "critical speeds, eccentricity (+ optional run-up onset)")


_register()
