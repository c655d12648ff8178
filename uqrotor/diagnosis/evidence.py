"""Forward model of every kind of run-level evidence (issue 9; contract in
``docs/design/diagnosis_runs.md`` section 1).

:class:`RigEvidenceModel` takes the rig TOML document and the runs (``measurement/2``
datasets, :doc:`docs/design/measurement.md`) and predicts, for a dict of physical
parameters (:mod:`uqrotor.diagnosis.causes` and the rig's ``[tolerances]``; missing keys =
nominal), per run over its speeds and probes:

* ``unbalance_response``: the 1X probe reading per unit complex unbalance
  ``mass_radius exp(i angle)`` at each unbalance plane (the rig's ``[[unbalances]]``
  positions, then the runs' ``added_unbalances`` positions: :attr:`RigEvidenceModel.planes`);
* ``fixed_response``: the 1X reading not linear in those (the rig's own ``[[bows]]``, and the
  bow cause when ``bow_amplitude`` is given as a parameter);
* ``bow_response``: the reading per unit complex bow of the cause's shape
  (:data:`uqrotor.diagnosis.causes.BOW_SHAPE`, ``[[bows]] shape = "half-sine"``; the
  dynamic response plus the bowed shaft read by the probe);
* ``dc``: the static shaft position along each probe axis (absolute, m);
* ``onset_speed`` (rad/s, ``inf`` when stable up to 1.25x the top measured speed) and
  ``whirl_frequency`` (Hz) of the linear stability of the modified rig.

Probes are the runs' (name, axial position, sensing angle, housing); a probe on a housing
reads the shaft relative to that bearing's pedestal (one the ``support`` cause adds, too).
``linear_method="tabulated"`` (default) runs :class:`uqrotor.diagnosis.rig_linear.
RigLinearModel` (films by scaling of the nominal bearings, condensed equilibrium, one LU per
speed, reduced eigenproblem); ``"full"`` writes the parameters into the rig document
(:func:`uqrotor.diagnosis.causes.apply_parameters`), parses it and runs the project's own
solvers (``solve_equilibrium``, ``linearized_matrices``, the full eigenproblem, the thermal
``JournalBearing``): slow, the reference the fast path is tested against.
"""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from uqrotor.diagnosis.causes import (
    BOW_SHAPE,
    Cause,
    RigFacts,
    apply_parameters,
    causes_for,
    check_parameters,
    probe_spec,
)
from uqrotor.diagnosis.rig_linear import RigLinearModel, point_load_shape, probe_rows
from uqrotor.errors import ContactError, ConvergenceError, EquilibriumError, InvalidInputError
from uqrotor.physics.rotor.rig import parse_rig, set_bearing_model
from uqrotor.physics.rotor.tolerances import Tolerance, expand_tolerances
from uqrotor.validation import check_choice

__all__ = ["Prediction", "RigEvidenceModel", "LINEAR_METHODS"]

LINEAR_METHODS = ("tabulated", "full")
#: the onset is sought up to this factor times the top measured speed
ONSET_RANGE_FACTOR = 1.25
#: speeds of the onset scan
ONSET_SCAN_POINTS = 24
_FAILURES = (EquilibriumError, ConvergenceError, ContactError, np.linalg.LinAlgError)


@dataclass
class Prediction:
    """The forward model's output for one parameter set (contract: diagnosis_runs.md).

    Per run ``r`` (lists in the order of the model's runs):

    Attributes
    ----------
    unbalance_response : list of ndarray (n_speed, n_probe, n_plane) complex
        m per kg m.
    fixed_response : list of ndarray (n_speed, n_probe) complex
        m.
    bow_response : list of ndarray (n_speed, n_probe) complex, or None
        m per m of complex bow of the cause's shape (``causes.BOW_SHAPE``; None when the
        rig has fewer than two supports).
    dc : list of ndarray (n_speed, n_probe)
        m, absolute static position along each probe axis.
    onset_speed : float
        rad/s (``inf``: stable over the scan).
    whirl_frequency : float
        Hz (NaN without an onset).
    status : int
        0 ok, 1 equilibrium / thermal failure, 2 bad parameters.
    message : str
    iterations : int
        Newton iterations of the equilibria, summed over speeds (convergence record).
    journal_orbit : list of ndarray (n_speed, n_bearing), or None
        m: per run the 1X orbit's semi-major axis ``sqrt((|X|^2 + |Y|^2 + |X^2 + Y^2|) / 2)``
        of each journal relative to its housing under the run's stated plus added unbalance;
        None when the forward model does not provide it.
    film_gap : list of ndarray (n_speed, n_bearing), or None
        m: per run the static minimum film gap ``c - |e|`` of each bearing.
    """

    unbalance_response: list = field(default_factory=list)
    fixed_response: list = field(default_factory=list)
    bow_response: list | None = field(default_factory=list)
    dc: list = field(default_factory=list)
    onset_speed: float = math.nan
    whirl_frequency: float = math.nan
    status: int = 0
    message: str = "ok"
    iterations: int = 0
    journal_orbit: list | None = None
    film_gap: list | None = None

    @property
    def success(self) -> bool:
        """True when ``status == 0``."""
        return self.status == 0


def _isothermal(doc: dict, file: str) -> tuple[dict, dict]:
    """The rig document with effective-temperature films made isothermal (at their supply
    viscosity), and the parameter defaults that restore them (``viscosity_beta``)."""
    betas = {float(t["viscosity_beta"]) for t in doc.get("bearings", [])
             if str(t.get("thermal", "isothermal")) == "effective" and "viscosity_beta" in t}
    if not betas:
        return doc, {}
    if len(betas) > 1 or any(str(t.get("thermal", "isothermal")) != "effective"
                             for t in doc.get("bearings", [])):
        raise InvalidInputError(f"{file}: the diagnosis needs every bearing with the same "
                                f"effective thermal film (one viscosity_beta), got "
                                f"{sorted(betas)}")
    iso = copy.deepcopy(doc)
    for t in iso["bearings"]:
        t.pop("thermal")
        t.pop("viscosity_beta")
    return iso, {"viscosity_beta": betas.pop()}


def _tabulated(doc: dict, system, file: str):
    """The fast path's films: a finite Reynolds film becomes the film table
    (``model = "table"``) when uqrotor has it, its finite twin kept for the heat balance;
    other films (short, table) are kept. Returns ``(system, heat twins or None)``."""
    from uqrotor.physics.rotor.rig import BEARING_MODELS

    finite = [i for i, b in enumerate(system.bearings)
              if getattr(b.bearing, "model", "") == "finite"]
    if "table" not in BEARING_MODELS or not finite:
        return system, None
    tab = copy.deepcopy(doc)
    for i in finite:
        tab["bearings"][i]["model"] = "table"
    tsys = parse_rig(tab, file=file).system
    heat = [system.bearings[i].bearing if i in finite else None
            for i in range(len(system.bearings))]
    return tsys, heat


def _run_probes(ds, rig_probes: dict, i: int) -> list[dict]:
    names = [str(p) for p in np.atleast_1d(ds["probe"].values)]
    out = []
    for k, n in enumerate(names):
        rig = rig_probes.get(n)
        pos = float(ds["probe_position"].values[k]) if "probe_position" in ds else (
            rig["position"] if rig else math.nan)
        ang = float(ds["probe_angle"].values[k]) if "probe_angle" in ds else (
            rig["angle"] if rig else math.nan)
        hous = str(ds["probe_housing"].values[k]) if "probe_housing" in ds else (
            rig["housing"] if rig else "")
        if not (math.isfinite(pos) and math.isfinite(ang)):
            raise InvalidInputError(f"runs[{i}] probe {n!r} must have probe_position and "
                                    "probe_angle (or be a probe of the rig), got neither")
        if rig is not None:
            da = (ang - rig["angle"] + math.pi) % (2 * math.pi) - math.pi
            if abs(pos - rig["position"]) > 1e-3 or abs(da) > math.radians(1.0):
                raise InvalidInputError(
                    f"runs[{i}] probe {n!r} must agree with the rig's probe within 1 mm / 1 deg"
                    f", got position {pos:g} m vs {rig['position']:g} m, angle "
                    f"{math.degrees(ang):.3f} deg vs {math.degrees(rig['angle']):.3f} deg")
        out.append(probe_spec(n, pos, ang, hous))
    return out


def _added(ds, i: int) -> list[tuple[float, complex]]:
    raw = ds.attrs.get("added_unbalances", "[]")
    items = json.loads(raw) if isinstance(raw, str) else list(raw)
    out = []
    for u in items:
        try:
            out.append((float(u["position"]), float(u["mass_radius"]) * np.exp(
                1j * math.radians(float(u.get("angle_deg", 0.0))))))
        except (KeyError, TypeError, ValueError):
            raise InvalidInputError(f"runs[{i}] added_unbalances entries must have "
                                    f"mass_radius, angle_deg, position, got {u!r}") from None
    return out


class RigEvidenceModel:
    """Forward model of a rig's run-level evidence (module docstring).

    Parameters
    ----------
    rig_document : dict
        The rig TOML document (nominal rig; not modified).
    rig_file : str
        Its path (messages, relative paths).
    runs : list of xarray.Dataset
        ``measurement/2`` runs (speeds, probes with position / angle / housing,
        ``added_unbalances``).
    bearing_model : str, optional
        Override every bearing's film model (``"short"``, ``"finite"``; ``"table"`` once
        the film table is available).
    linear_method : str
        ``"tabulated"`` (fast, default) or ``"full"`` (the project's solvers on the
        extended rig; reference).

    Attributes
    ----------
    facts : RigFacts
    causes : list of Cause
        The cause library for this rig (applicable or not, with reasons).
    tolerances : list of Tolerance
        The rig's ``[tolerances]`` on the forward-model parameters and nuisances.
    planes : list of float
        Axial positions of the unbalance planes (m).
    stated_unbalance : ndarray (n_plane,) complex
        The rig's stated residual unbalance per plane (kg m; 0 for added-only planes).
    added_unbalance : list of ndarray (n_plane,) complex
        Each run's known added unbalance per plane (kg m).
    probes : list of list of dict
        Each run's probes.
    speeds : list of ndarray
        Each run's speeds (rad/s).
    evaluations : int
        ``predict`` calls so far.
    """

    def __init__(self, rig_document: Mapping, rig_file: str, runs: Sequence, *,
                 bearing_model: str | None = None, linear_method: str = "tabulated",
                 seal_reference_speed: float | None = None):
        self.linear_method = check_choice("linear_method", linear_method, LINEAR_METHODS)
        if not runs:
            raise InvalidInputError("runs must hold at least one measurement/2 dataset, got "
                                    "none")
        self.rig_file = str(rig_file)
        self.bearing_model = bearing_model
        doc = set_bearing_model(copy.deepcopy(dict(rig_document)), bearing_model)
        self.document = doc
        # the fast path evaluates isothermal films by scaling: a rig that states a thermal
        # (effective) film enters as its isothermal film plus the default viscosity_beta
        iso, self.defaults = _isothermal(doc, self.rig_file)
        nominal = RigFacts.from_document(doc, file=self.rig_file)
        rig_probes = {p["name"]: p for p in nominal.probes}
        self.probes, self.speeds, added = [], [], []
        union: dict[str, dict] = {}
        for i, ds in enumerate(runs):
            pr = _run_probes(ds, rig_probes, i)
            for p in pr:
                q = union.setdefault(p["name"], p)
                if abs(q["position"] - p["position"]) > 1e-9 or abs(q["angle"] - p["angle"]) \
                        > 1e-9 or q["housing"] != p["housing"]:
                    raise InvalidInputError(f"probe {p['name']!r} must be the same in every "
                                            f"run, got {q} and {p} (runs[{i}])")
            self.probes.append(pr)
            s = np.asarray(ds["speed"].values, dtype=float)
            if s.ndim != 1 or s.size < 1 or np.any(np.diff(s) <= 0) or s[0] <= 0:
                raise InvalidInputError(f"runs[{i}] speed must be increasing and > 0 (rad/s),"
                                        f" got {s}")
            self.speeds.append(s)
            added.append(_added(ds, i))
        self.run_names = [str(ds.attrs.get("run", f"run{i}")) for i, ds in enumerate(runs)]
        self.probe_union = list(union.values())
        self._probe_index = [[list(union).index(p["name"]) for p in pr] for pr in self.probes]
        self.facts = RigFacts.from_document(doc, file=self.rig_file,
                                            probes=self.probe_union)
        for p in self.probe_union:
            if p["housing"] and p["housing"] not in self.facts.journal:
                raise InvalidInputError(f"probe {p['name']!r} housing must be one of the rig's "
                                        f"bearings {self.facts.journal} or '', got "
                                        f"{p['housing']!r}")
        self.causes: list[Cause] = causes_for(self.facts)
        system = self.facts.rig.system
        z = system.rotor.node_positions
        planes = [float(z[u.node]) for u in system.unbalances]
        stated = [u.mass_radius * np.exp(1j * u.phase) for u in system.unbalances]
        merged_p, merged_u = [], []
        for zp, u in zip(planes, stated, strict=True):
            k = next((j for j, q in enumerate(merged_p) if abs(q - zp) < 1e-6), None)
            if k is None:
                merged_p.append(zp)
                merged_u.append(u)
            else:
                merged_u[k] += u
        for run in added:
            for zp, _ in run:
                if not any(abs(q - zp) < 1e-6 for q in merged_p):
                    merged_p.append(zp)
                    merged_u.append(0.0)
        self.planes = merged_p
        self.stated_unbalance = np.array(merged_u, dtype=complex)
        self.added_unbalance = []
        for run in added:
            a = np.zeros(len(merged_p), dtype=complex)
            for zp, u in run:
                a[next(j for j, q in enumerate(merged_p) if abs(q - zp) < 1e-6)] += u
            self.added_unbalance.append(a)
        f = self.facts
        visc = [float(t["viscosity"]) for t in doc.get("bearings", []) if "viscosity" in t]
        offsets = {b.name: tuple(b.offset) for b in system.bearings}
        self.tolerances: list[Tolerance] = expand_tolerances(
            f.rig.tolerances, clearances=f.clearances, viscosity=visc[0] if visc else math.nan,
            offsets=offsets, probes=[p["name"] for p in self.probe_union],
            unbalance_mass_radius=float(np.max(np.abs(self.stated_unbalance)))
            if len(self.stated_unbalance) else math.nan)
        all_s = np.unique(np.concatenate(self.speeds))
        self._all_speeds = all_s
        self._run_index = [np.searchsorted(all_s, s) for s in self.speeds]
        # the onset scan: measured speeds (their equilibria are solved anyway), thinned,
        # then up to ONSET_RANGE_FACTOR x the top speed
        top = float(all_s[-1])
        step = max(1, int(math.ceil(all_s.size / (ONSET_SCAN_POINTS - 6))))
        inside = all_s[::step]
        above = np.linspace(top, ONSET_RANGE_FACTOR * top, 7)[1:]
        self.onset_scan = np.unique(np.concatenate([inside, [top], above]))
        iso_system = parse_rig(iso, file=self.rig_file).system if iso is not doc else system
        heat = None
        if self.linear_method == "tabulated" and bearing_model is None:
            iso_system, heat = _tabulated(iso, iso_system, self.rig_file)
        self.film_models = [str(getattr(b.bearing, "model", "")) for b in iso_system.bearings]
        self._linear = RigLinearModel(iso_system, f.seal_node, heat)
        self._last_states = None  # (journal states, clearances, viscosity ratios) per speed
        self.evaluations = 0
        ref = (self._reference_speed() if seal_reference_speed is None
               else float(seal_reference_speed))
        if not (math.isfinite(ref) and ref > 0):
            raise InvalidInputError(f"seal_reference_speed must be a finite speed > 0 rad/s, "
                                    f"got {ref}")
        self.seal_reference_speed = ref
        self._linear.seal_reference_speed = ref
        self.facts.seal_reference_speed = ref

    def _reference_speed(self) -> float:
        """The speed at which the ``seal`` cause states its cross-coupled stiffness (rad/s):
        the nominal rig's linear onset speed (the speed where a seal's cross-coupling
        matters), or the top measured speed when the nominal rig is stable over the onset
        scan or cannot be solved there."""
        top = float(self._all_speeds[-1])
        lin = self._linear
        try:
            st = lin.structure(check_parameters(dict(self.defaults), self.facts))
            onset, _, _ = lin.onset(st, lin.prepare(st), self.onset_scan, {})
        except _FAILURES:
            return top
        return float(onset) if math.isfinite(onset) and onset > 0 else top

    # ------------------------------------------------------------------------------------
    def parameter_names(self) -> list[str]:
        """Every parameter name of the applicable causes and of the tolerances."""
        names = [p.name for c in self.causes if c.applicable for p in c.parameters]
        names += [t.parameter for t in self.tolerances]
        return list(dict.fromkeys(n for n in names if not n.startswith("unbalance_")))

    def _angle_offsets(self, p: dict) -> np.ndarray:
        return np.array([p.get(f"angle_offset[{q['name']}]", 0.0) for q in self.probe_union])

    def predict(self, params: Mapping[str, float] | None = None) -> Prediction:
        """Predictions of every run for the physical parameters ``params`` (missing =
        nominal; see the module docstring). A parameter set the model cannot solve (no
        equilibrium, contact, thermal runaway) returns ``status`` 1 with the message,
        NaN arrays and no exception; a name or value that is not allowed raises
        InvalidInputError."""
        p = check_parameters({**self.defaults, **dict(params or {})}, self.facts)
        self.evaluations += 1
        try:
            if self.linear_method == "full":
                out = self._predict_full(p)
            else:
                out = self._predict_fast(p)
        except _FAILURES as exc:
            return self._failed(1, f"{type(exc).__name__}: {exc}")
        return out

    def _failed(self, status: int, msg: str) -> Prediction:
        pred = Prediction(status=status, message=msg)
        nplane = len(self.planes)
        for r, s in enumerate(self.speeds):
            shape = (s.size, len(self.probes[r]))
            pred.unbalance_response.append(np.full(shape + (nplane,), np.nan + 0j))
            pred.fixed_response.append(np.full(shape, np.nan + 0j))
            pred.bow_response.append(np.full(shape, np.nan + 0j))
            pred.dc.append(np.full(shape, np.nan))
        return pred

    def _split(self, unb, fixed, bow, dc, p, onset, whirl, msg, its) -> Prediction:
        pred = Prediction(onset_speed=onset, whirl_frequency=whirl, message=msg,
                          iterations=its)
        b = complex(p.get("bow_amplitude", 0.0) * np.exp(1j * p.get("bow_angle", 0.0)))
        for r, idx in enumerate(self._run_index):
            pi = self._probe_index[r]
            pred.unbalance_response.append(unb[np.ix_(idx, pi)])
            bw = None if bow is None else bow[np.ix_(idx, pi)]
            fx = fixed[np.ix_(idx, pi)].copy()
            if bw is not None and b != 0:
                fx += b * bw
            pred.fixed_response.append(fx)
            pred.bow_response.append(bw)
            pred.dc.append(dc[np.ix_(idx, pi)])
        if all(x is None for x in pred.bow_response):
            pred.bow_response = None
        return pred

    # ------------------------------------------------------------------------------------
    def _forcing(self, n: int, z) -> np.ndarray:
        return np.column_stack([point_load_shape(z, zp, n) for zp in self.planes]) \
            if self.planes else np.zeros((n, 0), dtype=complex)

    def _predict_fast(self, p: dict) -> Prediction:
        lin = self._linear
        st = lin.structure(p)
        pre = lin.prepare(st)
        n = st.n
        s_all = self._all_speeds
        states, last, its = {}, (None, None), 0
        nb = len(lin.films)
        r = np.zeros((s_all.size, nb, 2))
        fs = np.zeros((s_all.size, nb, 2))
        kb = np.zeros((s_all.size, nb, 2, 2))
        cb = np.zeros((s_all.size, nb, 2, 2))
        prev = self._last_states if self._last_states is not None and \
            self._last_states[0].shape == r.shape else None
        for i, w in enumerate(s_all):
            start = last
            if prev is not None:  # the last prediction's states (a fit moves in small steps)
                # same eccentricity vector under a changed clearance
                start = (prev[0][i] * (st.clearance / prev[1])[:, None], prev[2][i])
                if not np.all(np.hypot(start[0][:, 0], start[0][:, 1])
                              < 0.9 * st.clearance):
                    start = last
            elif i >= 2 and nb:  # linear extrapolation of the journal states along the speeds
                t = (w - s_all[i - 1]) / (s_all[i - 1] - s_all[i - 2])
                guess = r[i - 1] + t * (r[i - 1] - r[i - 2])
                if np.all(np.hypot(guess[:, 0], guess[:, 1]) < 0.9 * st.clearance):
                    start = (guess, last[1])
            try:
                e = lin.equilibrium(st, pre, float(w), *start)
            except _FAILURES:
                if start is last:
                    raise
                e = lin.equilibrium(st, pre, float(w), *last)
            states[float(w)] = e
            last = (e[0], e[4])
            its += e[5]
            r[i], fs[i] = e[0], e[1]
            if nb:
                kb[i], cb[i] = np.array(e[2]), np.array(e[3])
        mus = np.array([states[float(w)][4] for w in s_all]).reshape(s_all.size, nb)
        self._last_states = (r.copy(), st.clearance.copy(), mus)
        # static readings of every speed at once
        rows = probe_rows(lin.z, self.probe_union, st.housings, n, self._angle_offsets(p))
        if st.k1 is None:
            q = pre["hf"][None, :] + (fs.reshape(s_all.size, -1) + pre["k0"][None, :] * (
                r.reshape(s_all.size, -1) + st.offsets.ravel()[None, :])) @ pre["HB"].T
        else:  # a speed-dependent stiffness: one static factorisation per speed
            q = np.array([lin.static_state(st, pre, r[i], fs[i], float(w))
                          for i, w in enumerate(s_all)])
        dc = q @ rows.T
        # responses: one stacked complex solve for all speeds and right-hand sides
        w = s_all[:, None, None]
        d = (st.k[None] - w * w * st.m[None] + 1j * w * (st.c[None] + w * st.g[None]))
        if st.k1 is not None:
            d = d + w * st.k1[None]
        zb = kb + 1j * s_all[:, None, None, None] * cb
        for i, (j, h) in enumerate(zip(st.journal[:, 0], st.housing[:, 0], strict=True)):
            d[:, j:j + 2, j:j + 2] += zb[:, i]
            if h >= 0:
                d[:, h:h + 2, h:h + 2] += zb[:, i]
                d[:, j:j + 2, h:h + 2] -= zb[:, i]
                d[:, h:h + 2, j:j + 2] -= zb[:, i]
        fu = self._forcing(n, lin.z)
        fb = lin.bow_force(st, unit=True)
        fr = lin.bow_force(st, unit=False)
        npl = len(self.planes)
        rhs = [w * w * fu[None]]
        # the bow forcing at each speed: elastic + shaft damping on the bow's rotation
        bow_factor = 1.0 + 1j * lin.shaft_beta * s_all
        for extra in (fb, fr):
            if extra is not None:
                rhs.append(bow_factor[:, None, None] * extra[None, :, None])
        sol = np.linalg.solve(d, np.concatenate(rhs, axis=2))
        y = rows[None] @ sol
        unb = y[:, :, :npl]
        orbit = self._journal_orbits(st, sol[:, :, :npl])
        gap = st.clearance[None, :] - np.hypot(r[:, :, 0], r[:, :, 1]) if nb else \
            np.zeros((s_all.size, 0))
        k = npl
        bow = None
        if fb is not None:
            bow = y[:, :, k]
            k += 1
        fixed = y[:, :, k] if fr is not None else np.zeros(y.shape[:2], dtype=complex)
        onset, whirl, msg = lin.onset(st, pre, self.onset_scan, states)
        pred = self._split(unb, fixed, bow, dc, p, onset, whirl, msg, its)
        pred.journal_orbit = [orbit[r][idx] for r, idx in enumerate(self._run_index)]
        pred.film_gap = [gap[idx] for idx in self._run_index]
        return pred

    def _journal_orbits(self, st, sol_unb: np.ndarray) -> list[np.ndarray]:
        """Per run the 1X journal orbit size relative to the housing (m) under the stated
        plus the run's added unbalance, from the unbalance columns of the solve
        (``sol_unb``: (n_speed, n_dof, n_plane) per unit complex unbalance)."""
        out = []
        jx, jy = st.journal[:, 0], st.journal[:, 1]
        rel = np.stack([sol_unb[:, jx, :], sol_unb[:, jy, :]], axis=2)  # (s, b, 2, pl)
        for i, (hx, hy) in enumerate(st.housing):
            if hx >= 0:
                rel[:, i, 0] -= sol_unb[:, hx, :]
                rel[:, i, 1] -= sol_unb[:, hy, :]
        for added in self.added_unbalance:
            xy = rel @ (self.stated_unbalance + added)              # (s, b, 2)
            # semi-major axis of the ellipse x = Re(X e^{iwt}), y = Re(Y e^{iwt})
            p2 = np.sum(np.abs(xy) ** 2, axis=2)
            q2 = np.abs(np.sum(xy ** 2, axis=2))
            out.append(np.sqrt(0.5 * (p2 + q2)))
        return out

    # ------------------------------------------------------------------------------------
    def extended_document(self, params: Mapping[str, float]) -> dict:
        """The rig document with the parameters as ordinary rig keys (probe angles of probes
        the rig has; see :func:`uqrotor.diagnosis.causes.apply_parameters`)."""
        return apply_parameters(self.document, params, facts=self.facts)

    def _predict_full(self, p: dict) -> Prediction:
        from uqrotor.solvers.modal import linearized_matrices

        no_probe = {k: v for k, v in p.items() if not k.startswith("angle_offset[")}
        doc = apply_parameters(self.document, no_probe, facts=self.facts)
        doc.pop("bows", None)  # the bows enter as right-hand sides below
        sysm = parse_rig(doc, file=self.rig_file).system
        thermal = any(getattr(b.bearing, "thermal_model", None) is not None
                      and b.bearing.thermal_model.active for b in sysm.bearings)
        n = sysm.n_dof
        z = sysm.rotor.node_positions
        housings = {b.name: (sysm.pedestal_dofs(b.pedestal) if b.pedestal else None)
                    for b in sysm.bearings}
        rows = probe_rows(z, self.probe_union, housings, n, self._angle_offsets(p))
        fu = self._forcing(n, z)
        ks = np.zeros((n, n))
        ks[: sysm.rotor.n_dof, : sysm.rotor.n_dof] = sysm.rotor.stiffness_matrix()
        fb = ks @ sysm.bow_shape_vector(BOW_SHAPE) if len(self.facts.support_positions) >= 2 \
            else None
        beta = float(sysm.rotor.rayleigh_beta)  # shaft damping on the bows' rotation
        rig_bows = self.facts.rig.system.bows
        fr = None
        if rig_bows:
            qb = self.facts.rig.system.bow_displacement_shape()
            full = np.zeros(n, dtype=complex)
            full[: sysm.rotor.n_dof] = qb[: sysm.rotor.n_dof]
            fr = ks @ full
        s_all = self._all_speeds
        npr, npl = len(self.probe_union), len(self.planes)
        unb = np.zeros((s_all.size, npr, npl), dtype=complex)
        bow = None if fb is None else np.zeros((s_all.size, npr), dtype=complex)
        fixed = np.zeros((s_all.size, npr), dtype=complex)
        dc = np.zeros((s_all.size, npr))
        q0, its = None, 0
        for i, w in enumerate(s_all):
            eq = _polished_equilibrium(sysm, float(w), None if thermal else q0)
            q0, its = eq.displacement, its + eq.iterations
            dc[i] = rows @ eq.displacement
            m, c, k = linearized_matrices(sysm, float(w), eq)
            bf = 1.0 + 1j * w * beta
            rhs = [w * w * fu] + ([bf * fb[:, None]] if fb is not None else []) + (
                [bf * fr[:, None]] if fr is not None else [])
            y = rows @ np.linalg.solve(k - w * w * m + 1j * w * c, np.hstack(rhs))
            unb[i] = y[:, :npl]
            j = npl
            if fb is not None:
                bow[i] = y[:, j]
                j += 1
            if fr is not None:
                fixed[i] = y[:, j]
        onset, whirl, msg = _full_onset(sysm, self.onset_scan, thermal)
        return self._split(unb, fixed, bow, dc, p, onset, whirl, msg, its)


def _polished_equilibrium(system, speed: float, initial):
    """:func:`solve_equilibrium`, then one more Newton step from its solution: its stopping
    rule allows ``10 x bearing.tolerance`` (1e-4 for the films' default SOR tolerance, even
    for the closed-form short film), the extra step brings a closed-form film to round-off."""
    from uqrotor.solvers.equilibrium import solve_equilibrium

    eq = solve_equilibrium(system, speed, initial=initial)
    return solve_equilibrium(system, speed, initial=eq.displacement)


def _full_onset(system, scan, thermal: bool):
    """Onset with the project's equilibrium and the full eigenproblem (reference path)."""
    from uqrotor.solvers.modal import linearized_matrices

    memo = {}

    def max_real(w, q0=None):
        if w not in memo:
            eq = _polished_equilibrium(system, float(w), None if thermal else q0)
            m, c, k = linearized_matrices(system, float(w), eq)
            nn = m.shape[0]
            a = np.zeros((2 * nn, 2 * nn))
            a[:nn, nn:] = np.eye(nn)
            a[nn:, :] = -np.linalg.solve(m, np.hstack((k, c)))
            lam = scipy.linalg.eigvals(a, check_finite=False)
            j = int(np.argmax(lam.real))
            memo[w] = (float(lam.real[j]), complex(lam[j]), eq.displacement)
        return memo[w]

    prev, q0 = None, None
    for w in scan:
        re, _, q0 = max_real(float(w), q0)
        if re > 0:
            if prev is None:
                return float(scan[0]), math.nan, "unstable at the lowest scan speed"
            thr = brentq(lambda x, q=q0: max_real(float(x), q)[0], prev, float(w),
                         xtol=1e-5 * float(w), rtol=1e-5)
            lam = max_real(float(thr), q0)[1]
            return float(thr), abs(lam.imag) / (2 * math.pi), "onset found (brentq)"
        prev = float(w)
    return math.inf, math.nan, f"stable up to {scan[-1]:.6g} rad/s"
