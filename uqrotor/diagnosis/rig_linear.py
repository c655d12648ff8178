"""Fast linear analyses of a rig under cause parameters (the engine of the forward model).

:class:`RigLinearModel` holds a parsed nominal rig and evaluates, for a parameter dict of
:mod:`uqrotor.diagnosis.causes`, the kinetostatic equilibrium, the 1X response per unit
unbalance per plane and per unit bow, the static probe readings and the linear stability
onset, without re-parsing the rig or rebuilding a bearing:

* **films by scaling.** Every isothermal film of the rigid, aligned journal (finite
  Reynolds with Swift-Stieber cavitation, the short film, the film table) obeys
  ``F(r, Omega; mu, c) = a^2 F_0(a r, f Omega)``, ``K = a^3 K_0(a r, f Omega)``,
  ``C = f a^3 C_0(a r)`` with ``a = c_0 / c`` and ``f = mu / mu_0`` (the pressure is
  ``mu Omega (R/c)^2`` times a function of the eccentricity vector; ``docs/design/
  film_table.md``), so a viscosity factor, the thermal cause's effective viscosity and a
  clearance change evaluate the *nominal* bearing object at a scaled state (exact; ambient
  supply and cavitation pressures).
* **thermal.** The effective-temperature heat balance of ``EffectiveTemperatureModel``
  (``carry_over = 1``, ``fraction = 0.5``): ``T_eff - T_s = P / (rho cp) (1 / Q_side -
  0.5 / Q_in)``, which scales as ``a^2`` times its value for the nominal bearing at
  ``(a r, f Omega)``; per bearing and speed a scalar fixed point on ``ln mu`` (secant).
* **equilibrium condensed on the journals.** With ``H = (K + B k0 B^T)^-1`` (springs ``k0``
  anchored at the bush centres), the journal states ``r`` (relative to the bush) solve the
  ``2 n_bearings`` equations ``r = B^T H (f + B k0 a) - a + B^T H B (F(r) + k0 r)``: a damped
  Newton with the film Jacobian ``-K_b``, warm-started from speed to speed. Same solution as
  :func:`uqrotor.solvers.equilibrium.solve_equilibrium` (tested).
* **responses.** One complex LU per speed for all right-hand sides (unbalance planes, the
  unit bow ``(1 + i Omega beta) K_shaft Q_bow``: elastic force and the shaft's Rayleigh
  damping on the bow's rotation, :mod:`uqrotor.physics.rotor.bow`; the rig's own bows).
* **stability.** Eigenvalues of a Rayleigh-Ritz reduction of the linearised system on the
  undamped modes of the rotor on ``k0`` springs (up to 6x the top speed, at least 8) plus
  the static attachment shapes ``H B`` of the journals: the onset is the lowest speed where
  the largest real part crosses zero (scan, then ``brentq``); checked against the full
  eigenproblem (``tests/diagnosis/test_evidence.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from uqrotor.diagnosis.causes import BOW_SHAPE
from uqrotor.errors import ConvergenceError, EquilibriumError, InvalidInputError
from uqrotor.kernels.short_bearing import short_bearing_coefficients, short_bearing_force
from uqrotor.physics.rotor.rotor import DOF_PER_NODE
from uqrotor.physics.rotor.supports import Pedestal, Seal

__all__ = ["Film", "RigLinearModel", "Structure", "point_load_shape", "probe_rows"]

#: journal states beyond this eccentricity ratio are not attempted by the Newton
_MAX_ECC = 0.995
_TWO_PI = 2.0 * math.pi


# ------------------------------------------------------------------------------------------
# positions between nodes: Hermite interpolation of the beam
# ------------------------------------------------------------------------------------------
def _hermite(z_nodes: np.ndarray, z: float) -> list[tuple[int, float, float]]:
    """``[(node, w, s)]``: the transverse displacement at ``z`` is ``sum w u_node + s theta``
    (cubic Hermite on the element holding ``z``; ``theta = du/dz``)."""
    j = int(np.argmin(np.abs(z_nodes - z)))
    if abs(z_nodes[j] - z) <= 1e-9 * max(1.0, float(z_nodes[-1])):
        return [(j, 1.0, 0.0)]
    if not z_nodes[0] < z < z_nodes[-1]:
        raise InvalidInputError(f"position must lie on the rotor [{z_nodes[0]:g}, "
                                f"{z_nodes[-1]:g}] m, got {z:g}")
    e = int(np.searchsorted(z_nodes, z) - 1)
    length = z_nodes[e + 1] - z_nodes[e]
    t = (z - z_nodes[e]) / length
    n1 = 1 - 3 * t * t + 2 * t ** 3
    n2 = (t - 2 * t * t + t ** 3) * length
    n3 = 3 * t * t - 2 * t ** 3
    n4 = (-t * t + t ** 3) * length
    return [(e, n1, n2), (e + 1, n3, n4)]


def point_load_shape(z_nodes: np.ndarray, z: float, n_dof: int) -> np.ndarray:
    """Complex consistent nodal load of a unit rotating force at axial position ``z`` (the
    unbalance convention: x component 1, y component ``-i``), moments included when ``z``
    lies between nodes."""
    f = np.zeros(n_dof, dtype=complex)
    for node, w, s in _hermite(z_nodes, z):
        j = DOF_PER_NODE * node
        f[j] += w
        f[j + 1] += -1j * w
        f[j + 3] += s            # x-z plane: theta = rot_y
        f[j + 2] += 1j * s       # y-z plane: dy/dz = -rot_x, F_y = -i
    return f


def probe_rows(z_nodes, probes, housings, n_dof: int, angle_offsets=None) -> np.ndarray:
    """Real observation matrix ``P`` (n_probe x n_dof): reading = ``P q``.

    ``probes``: dicts with ``position`` [m], ``angle`` [rad], ``housing`` (bearing name or
    ``""``); ``housings``: bearing name -> (pedestal dof x, dof y) or None; the reading is the
    shaft relative to the pedestal of the housing it is mounted on (ground when that bearing
    has none). ``angle_offsets`` [rad] per probe are added to the sensing angles.
    """
    p = np.zeros((len(probes), n_dof))
    for i, pr in enumerate(probes):
        a = pr["angle"] + (0.0 if angle_offsets is None else angle_offsets[i])
        c, s = math.cos(a), math.sin(a)
        for node, w, sl in _hermite(z_nodes, pr["position"]):
            j = DOF_PER_NODE * node
            p[i, j] += c * w
            p[i, j + 3] += c * sl
            p[i, j + 1] += s * w
            p[i, j + 2] += -s * sl
        h = housings.get(pr.get("housing", ""))
        if h is not None:
            p[i, h[0]] -= c
            p[i, h[1]] -= s
    return p


# ------------------------------------------------------------------------------------------
# films
# ------------------------------------------------------------------------------------------
class Film:
    """A nominal bearing (bearing protocol) evaluated at scaled states.

    Parameters
    ----------
    bearing : object
        ``force``, ``coefficients_at``, ``equilibrium``, ``radial_clearance``; a
        :class:`~uqrotor.physics.bearing.JournalBearing` for the thermal heat balance.
    """

    def __init__(self, bearing, heat_bearing=None):
        self.bearing = bearing
        # the film whose pressure gives the heat balance (a table film's finite twin)
        self.heat_bearing = bearing if heat_bearing is None else heat_bearing
        self.c0 = float(bearing.radial_clearance)
        self.mu0 = float(getattr(bearing, "viscosity", math.nan))
        # relative accuracy of the film force: the SOR tolerance of an iterative film; the
        # closed-form short film (which carries the SOR default too) is exact
        self.tolerance = 0.0 if getattr(bearing, "model", "") == "short" else float(
            getattr(bearing, "tolerance", 0.0))
        self._heat = None
        self._g_cache: dict = {}
        self._short = None
        g = getattr(bearing, "geometry", None)
        if getattr(bearing, "model", "") == "short" and g is not None and hasattr(
                bearing, "problem") and not getattr(getattr(bearing, "thermal_model", None),
                                                    "active", False):
            self._short = (float(g.radius), float(g.length), float(g.radial_clearance),
                           float(bearing.viscosity))

    def state(self, r, speed: float, f: float, c: float):
        """Film force on the journal (N), stiffness K and damping C (2x2) at journal
        position ``r`` (m, relative to the bush), speed (rad/s), viscosity ratio ``f`` and
        clearance ``c`` (m)."""
        a = self.c0 / c
        x, y = a * float(r[0]), a * float(r[1])
        w = f * speed
        if self._short is not None:  # the closed-form kernels, without the wrapper's checks
            fx, fy = short_bearing_force(x, y, 0.0, 0.0, w, *self._short)
            k, cc = short_bearing_coefficients(x, y, 0.0, 0.0, w, *self._short)
            return (a * a * np.array([fx, fy]), a ** 3 * k, f * a ** 3 * cc)
        fx, fy = self.bearing.force(x, y, 0.0, 0.0, w)
        k, cc = self.bearing.coefficients_at(x, y, w)
        return (a * a * np.array([fx, fy]), a ** 3 * np.asarray(k, dtype=float),
                f * a ** 3 * np.asarray(cc, dtype=float))

    def equilibrium(self, load, speed: float, f: float, c: float) -> np.ndarray:
        """Journal position (m) carrying ``load`` (N, applied to the journal)."""
        a = self.c0 / c
        op = self.bearing.equilibrium(np.asarray(load, dtype=float) / (a * a), f * speed)
        return np.array([op.x, op.y]) / a

    #: polar grid of the cached heat function: eccentricity step, angle step (rad)
    HEAT_GRID = (0.01, math.radians(1.0))

    def temperature_rise(self, r, speed: float, f: float, c: float) -> float:
        """``(T_eff - T_s) rho cp`` [J/m^3] of the effective-temperature heat balance at the
        state (module docstring).

        For the nominal film at ``(x, y, w)`` the dissipation is ``mu_0 w^2`` and the flows
        ``w`` times functions of the eccentricity vector, so ``rise = a^2 mu_0 f Omega
        g(a r / c_0)``; ``g`` is computed by film solves of the nominal bearing on a polar
        grid (``HEAT_GRID``) as the states need it, cached, and interpolated bilinearly
        (measured against the thermal ``JournalBearing``: static positions within 2e-4 on
        the paper-004 rig with beta = 0.03; a 2x coarser grid gave 3e-4).
        """
        a = self.c0 / c
        ex, ey = a * float(r[0]) / self.c0, a * float(r[1]) / self.c0
        return a * a * self.mu0 * f * speed * self._heat_function(ex, ey)

    def _g_at(self, eps: float, theta: float) -> float:
        from uqrotor.physics.bearing.journal_bearing import short_pressure_field
        from uqrotor.physics.bearing.lubricant import user_oil
        from uqrotor.physics.bearing.thermal import ThermalSolver

        b = self.heat_bearing
        if self._heat is None:
            if not hasattr(b, "problem"):
                raise InvalidInputError(f"the thermal cause needs a JournalBearing, got {b!r}")
            self._heat = ThermalSolver(b.problem, user_oil(self.mu0), "effective", 313.15)
            self._g_cache = {}
        x, y = eps * self.c0 * math.cos(theta), eps * self.c0 * math.sin(theta)
        w = 100.0  # rad/s: g does not depend on it
        if getattr(b, "model", "finite") == "short":
            pressure = short_pressure_field(b.problem, x, y, w)
        else:
            pressure = b.solve(x, y, 0.0, 0.0, w).pressure
        cav = 1 if b.problem.cavitation == "reynolds" else 0
        dis, q_in, q_side = self._heat.flows(pressure, self._heat._state(x, y, w, (0, 0)),
                                             cav)
        if not q_in > 0:
            raise ConvergenceError(f"effective thermal model: no flow enters the film at eps "
                                   f"{eps:.3g} (inlet flow {q_in:g} m^3/s)")
        q_side = min(max(q_side, 1e-300), q_in)
        return dis * (1.0 / q_side - 0.5 / q_in) / (self.mu0 * w)

    def _heat_function(self, ex: float, ey: float) -> float:
        de, dt = self.HEAT_GRID
        eps = math.hypot(ex, ey)
        th = math.atan2(ey, ex) % (2 * math.pi)
        i, j = int(eps // de), int(th // dt)
        u, v = eps / de - i, th / dt - j
        if self._heat is None:
            self._g_at(0.5, 0.0)  # builds the solver and the cache
        cache = self._g_cache
        n_theta = int(round(2 * math.pi / dt))
        vals = []
        for di, dj in ((0, 0), (1, 0), (0, 1), (1, 1)):
            key = (i + di, (j + dj) % n_theta)
            if key not in cache:
                cache[key] = self._g_at(max(key[0] * de, 1e-3), key[1] * dt)
            vals.append(cache[key])
        return ((1 - u) * (1 - v) * vals[0] + u * (1 - v) * vals[1] + (1 - u) * v * vals[2]
                + u * v * vals[3])


# ------------------------------------------------------------------------------------------
# the structure of one parameter set
# ------------------------------------------------------------------------------------------
@dataclass
class Structure:
    """Matrices and bookkeeping of the rig under one parameter set.

    Attributes
    ----------
    m, k, c, g : ndarray (n, n)
        Mass, stiffness (no films), damping (no films), gyroscopic (per rad/s).
    k_shaft : ndarray (n, n)
        The shaft's own stiffness (bow forcing).
    f : ndarray (n,)
        Static force (gravity, static loads, seal forces, support preloads), N.
    journal, housing : ndarray (n_b, 2) of int
        Journal DOFs and pedestal DOFs (-1: ground) per bearing.
    offsets : ndarray (n_b, 2)
        Bush offsets, m.
    viscosity_factor, clearance : ndarray (n_b,)
        Film viscosity ratio to the nominal bearing, clearance (m).
    beta : float
        Viscosity-temperature coefficient of the thermal cause (1/K; 0: isothermal).
    housings : dict
        Bearing name -> pedestal (dof x, dof y) or None.
    k1 : ndarray (n, n) or None
        Stiffness per rad/s of spin speed (a seal's speed-proportional cross-coupling): the
        stiffness at ``Omega`` is ``k + Omega k1``; None when nothing depends on speed.
    """

    m: np.ndarray
    k: np.ndarray
    c: np.ndarray
    g: np.ndarray
    k_shaft: np.ndarray
    f: np.ndarray
    journal: np.ndarray
    housing: np.ndarray
    offsets: np.ndarray
    viscosity_factor: np.ndarray
    clearance: np.ndarray
    beta: float
    housings: dict
    k1: np.ndarray | None = None

    @property
    def n(self) -> int:
        return self.m.shape[0]

    def stiffness_at(self, speed: float) -> np.ndarray:
        """Structural stiffness (no films) at spin speed ``speed`` (rad/s), N/m."""
        return self.k if self.k1 is None else self.k + speed * self.k1

    def scatter(self, blocks, out: np.ndarray | None = None) -> np.ndarray:
        """Global matrix of per-bearing 2x2 blocks (journal - housing coupling), added to
        ``out`` (a new zero matrix when None)."""
        if out is None:
            out = np.zeros((self.n, self.n))
        for kb, j, h in zip(blocks, self.journal[:, 0], self.housing[:, 0], strict=True):
            out[j:j + 2, j:j + 2] += kb
            if h >= 0:
                out[h:h + 2, h:h + 2] += kb
                out[j:j + 2, h:h + 2] -= kb
                out[h:h + 2, j:j + 2] -= kb
        return out

    def incidence(self) -> np.ndarray:
        """``B`` (n x 2 n_b): journal +1, housing -1 (``r = B^T q - offsets``)."""
        nb = len(self.journal)
        b = np.zeros((self.n, 2 * nb))
        for i, (j, h) in enumerate(zip(self.journal, self.housing, strict=True)):
            b[j, [2 * i, 2 * i + 1]] = 1.0
            if h[0] >= 0:
                b[h, [2 * i, 2 * i + 1]] = -1.0
        return b


# ------------------------------------------------------------------------------------------
# the model
# ------------------------------------------------------------------------------------------
class RigLinearModel:
    """Fast linear analyses of a parsed rig under cause parameters (module docstring).

    Parameters
    ----------
    system : RotorSystem
        The nominal rig (its bearings are evaluated by scaling).
    seal_node : int
        Node of the ``seal`` cause's element.
    seal_reference_speed : float
        rad/s: the speed at which the ``seal`` cause's ``seal_cross_stiffness`` is stated;
        the cross-coupling grows in proportion to the speed (``kc(Omega) = seal_cross_stiffness
        Omega / seal_reference_speed``, the annular seal's swirl model). NaN: a
        cross-coupled seal parameter is refused.
    rig_viscosity : float
        Viscosity of the rig's films at the supply temperature [Pa s] (``viscosity_factor``
        multiplies it).
    """

    def __init__(self, system, seal_node: int = 0, heat_bearings=None,
                 seal_reference_speed: float = math.nan):
        coupled = [b.name for b in system.bearings if getattr(b, "moment", False)]
        if coupled:
            raise InvalidInputError(
                f"linear_method 'tabulated' carries film forces only; bearings {coupled} are "
                "moment-coupled (a tilted bush or film_moment): use linear_method='full'")
        pressurised = [b.name for b in system.bearings
                       if getattr(getattr(b.bearing, "geometry", None), "supply_pressure", 0.0)
                       or getattr(getattr(b.bearing, "geometry", None), "cavitation_pressure",
                                  0.0)]
        if pressurised:
            raise InvalidInputError(
                f"linear_method 'tabulated' scales the films by viscosity and clearance, which "
                f"a supply or cavitation pressure breaks; bearings {pressurised} have one: use "
                "linear_method='full'")
        self.system = system
        self.seal_node = int(seal_node)
        self.seal_reference_speed = float(seal_reference_speed)
        heat = list(heat_bearings) if heat_bearings is not None else [None] * len(
            system.bearings)
        self.films = [Film(b.bearing, h) for b, h in zip(system.bearings, heat, strict=True)]
        self.names = [b.name for b in system.bearings]
        bare = replace(system, pedestals=(), bearings=tuple(replace(b, pedestal=None)
                                                            for b in system.bearings))
        self._m0 = bare.mass_matrix()
        self._k0 = bare.stiffness_matrix()
        self._c0 = bare.damping_matrix()
        self._g0 = bare.gyroscopic_matrix()
        self._f0 = bare.static_force()
        self._k10 = bare.speed_stiffness_matrix() if bare.has_speed_stiffness else None
        self._ks0 = system.rotor.stiffness_matrix()
        #: the shaft's stiffness-proportional damping factor (s): a bow's forcing is
        #: ``(1 + i Omega beta) K_shaft Q_bow`` (:mod:`uqrotor.physics.rotor.bow`)
        self.shaft_beta = float(system.rotor.rayleigh_beta)
        self.z = system.rotor.node_positions
        self.n_rotor = system.rotor.n_dof
        g = np.asarray(system.gravity, dtype=float)
        self._gravity = g
        self._nominal_pedestals = {p.name: p for p in system.pedestals}
        self._bow_unit = None
        try:
            self._bow_unit = system.bow_shape_vector(BOW_SHAPE)[: self.n_rotor]
        except InvalidInputError:
            self._bow_unit = None
        self._rig_bow = system.bow_displacement_shape()[: self.n_rotor] if system.bows \
            else None

    # -------------------------------------------------------------------- structure
    def structure(self, p: dict) -> Structure:
        """Matrices of the rig under the (validated) parameters ``p``."""
        sysm = self.system
        peds: list[Pedestal] = []
        ped_of = []
        for b in sysm.bearings:
            ped = self._nominal_pedestals.get(b.pedestal) if b.pedestal else None
            new = _pedestal_from(p, b.name, ped)
            if new is not None:
                peds.append(new)
                ped_of.append(len(peds) - 1)
            else:
                ped_of.append(-1)
        n = self.n_rotor + 2 * len(peds)
        m = np.zeros((n, n))
        k = np.zeros((n, n))
        c = np.zeros((n, n))
        g = np.zeros((n, n))
        ks = np.zeros((n, n))
        f = np.zeros(n)
        k1 = np.zeros((n, n))
        nr = self.n_rotor
        if self._k10 is not None:
            k1[:nr, :nr] = self._k10
        m[:nr, :nr], k[:nr, :nr], c[:nr, :nr] = self._m0, self._k0, self._c0
        g[:nr, :nr], ks[:nr, :nr], f[:nr] = self._g0, self._ks0, self._f0
        for i, ped in enumerate(peds):
            j = nr + 2 * i
            m[j, j], m[j + 1, j + 1] = ped.mass
            k[j:j + 2, j:j + 2] += ped.stiffness
            c[j:j + 2, j:j + 2] += ped.damping
            f[j:j + 2] += np.array(ped.mass) * self._gravity
        seal = (p.get("seal_stiffness", 0.0), p.get("seal_cross_stiffness", 0.0),
                p.get("seal_damping", 0.0), p.get("seal_force_x", 0.0))
        if any(v != 0.0 for v in seal):
            kc1 = 0.0
            if seal[1] != 0.0:
                if not self.seal_reference_speed > 0:
                    raise InvalidInputError(
                        "seal_cross_stiffness needs the model's seal_reference_speed (rad/s, "
                        f"> 0), got {self.seal_reference_speed}")
                kc1 = seal[1] / self.seal_reference_speed
            s = Seal("seal_found", self.seal_node, seal[0], seal[2], force=(seal[3], 0.0),
                     cross_coupled_stiffness_per_speed=kc1)
            j = DOF_PER_NODE * self.seal_node
            k[j:j + 2, j:j + 2] += s.stiffness
            k1[j:j + 2, j:j + 2] += s.speed_stiffness
            c[j:j + 2, j:j + 2] += s.damping
            f[j:j + 2] += s.force
        nb = len(sysm.bearings)
        journal = np.array([[DOF_PER_NODE * b.node, DOF_PER_NODE * b.node + 1]
                            for b in sysm.bearings], dtype=int).reshape(nb, 2)
        housing = np.array([[nr + 2 * i, nr + 2 * i + 1] if i >= 0 else [-1, -1]
                            for i in ped_of], dtype=int).reshape(nb, 2)
        offsets = np.array([[p.get(f"offset_x[{b.name}]", b.offset[0]),
                             p.get(f"offset_y[{b.name}]", b.offset[1])]
                            for b in sysm.bearings], dtype=float).reshape(nb, 2)
        fac = p.get("viscosity_factor", 1.0)
        visc = np.full(nb, fac)
        clear = np.array([p.get(f"radial_clearance[{b.name}]", fl.c0)
                          for b, fl in zip(sysm.bearings, self.films, strict=True)])
        housings = {b.name: (tuple(housing[i]) if housing[i, 0] >= 0 else None)
                    for i, b in enumerate(sysm.bearings)}
        return Structure(m, k, c, g, ks, f, journal, housing, offsets, visc, clear,
                         float(p.get("viscosity_beta", 0.0)), housings,
                         k1 if np.any(k1) else None)

    # -------------------------------------------------------------------- equilibrium
    def _films(self, st: Structure, r: np.ndarray, speed: float, mu: np.ndarray):
        nb = len(self.films)
        fs = np.zeros((nb, 2))
        ks, cs = [], []
        for i, film in enumerate(self.films):
            fi, ki, ci = film.state(r[i], speed, mu[i], st.clearance[i])
            fs[i] = fi
            ks.append(ki)
            cs.append(ci)
        return fs, ks, cs

    def prepare(self, st: Structure, speed: float = 0.0) -> dict:
        """Factorisations of the static problem: ``H = (K + B k0 B^T)^-1`` and the condensed
        terms of the equilibrium (speed-independent unless the structure has a
        speed-dependent stiffness ``k1``: then at ``speed``, and :meth:`at_speed` gives the
        factorisation of another speed)."""
        b = st.incidence()
        nb = len(self.films)
        scale = float(np.linalg.norm(st.f)) + 1.0
        k0 = np.repeat(scale / (0.3 * st.clearance), 2)
        a = st.stiffness_at(speed) + b @ (k0[:, None] * b.T)
        lu = scipy.linalg.lu_factor(a)
        hb = scipy.linalg.lu_solve(lu, b)
        hf = scipy.linalg.lu_solve(lu, st.f)
        return {"B": b, "k0": k0, "lu": lu, "HB": hb, "G": b.T @ hb, "rf": b.T @ hf,
                "hf": hf, "nb": nb, "speed": float(speed), "by_speed": {}}

    def at_speed(self, st: Structure, pre: dict, speed: float) -> dict:
        """``pre`` itself for a speed-independent structure, else the factorisation at
        ``speed`` (memoised in ``pre``)."""
        if st.k1 is None or float(speed) == pre["speed"]:
            return pre
        memo = pre["by_speed"]
        key = float(speed)
        if key not in memo:
            memo[key] = self.prepare(st, key)
        return memo[key]

    def equilibrium(self, st: Structure, pre: dict, speed: float, r0=None, mu0=None,
                    max_iterations: int = 60):
        """Journal states ``r`` (n_b, 2), film forces, K_b, C_b lists, the film viscosity
        ratios (thermal) and the Newton iterations at ``speed``.

        Raises EquilibriumError (no convergence, contact) and ConvergenceError (thermal).
        """
        pre = self.at_speed(st, pre, speed)
        nb = pre["nb"]
        # mu0 only seeds the thermal fixed point; isothermal films have the structure's
        mu = st.viscosity_factor.copy() if mu0 is None or st.beta <= 0 else np.array(
            mu0, dtype=float)
        if nb == 0:
            return np.zeros((0, 2)), np.zeros((0, 2)), [], [], mu, 0
        if st.beta > 0:
            return self._thermal_equilibrium(st, pre, speed, r0, mu, max_iterations)
        r, fs, ks, cs, it = self._newton(st, pre, speed, r0, mu, max_iterations)
        return r, fs, ks, cs, mu, it

    def _start(self, st, pre, speed, mu):
        k0 = pre["k0"]
        off = st.offsets.ravel()
        lin = pre["rf"] + pre["G"] @ (k0 * off) - off
        loads = (k0 * lin).reshape(-1, 2)
        r = np.zeros((pre["nb"], 2))
        for i, film in enumerate(self.films):
            if np.hypot(*loads[i]) > 1e-12 * (np.linalg.norm(st.f) + 1.0):
                r[i] = film.equilibrium(loads[i], speed, mu[i], st.clearance[i])
        return r

    def _newton(self, st, pre, speed, r0, mu, max_iterations):
        nb = pre["nb"]
        g, k0 = pre["G"], pre["k0"]
        off = st.offsets.ravel()
        cvec = np.repeat(st.clearance, 2)
        tol = max([1e-10] + [fl.tolerance for fl in self.films])  # in units of c
        base = pre["rf"] + g @ (k0 * off) - off

        def resid(rv):
            fs, ks, cs = self._films(st, rv.reshape(nb, 2), speed, mu)
            return rv - base - g @ (fs.ravel() + k0 * rv), fs, ks, cs

        r = (self._start(st, pre, speed, mu) if r0 is None else np.array(r0, float)).ravel()
        if np.any(np.hypot(r[0::2], r[1::2]) / st.clearance >= _MAX_ECC):
            raise EquilibriumError("starting point puts a journal in contact", iterations=0,
                                   residual=math.nan)
        res, fs, ks, cs = resid(r)
        norm = float(np.max(np.abs(res) / cvec))
        if norm <= tol * 1e-2:  # the start is the solution (a repeated prediction)
            return r.reshape(nb, 2), fs, ks, cs, 0
        for it in range(1, max_iterations + 1):
            kb = np.diag(k0)
            for i, ki in enumerate(ks):
                kb[2 * i:2 * i + 2, 2 * i:2 * i + 2] -= ki
            jac = np.eye(2 * nb) - g @ kb
            try:
                dr = -np.linalg.solve(jac, res)
            except np.linalg.LinAlgError:
                raise EquilibriumError("singular Jacobian", iterations=it,
                                       residual=norm) from None
            alpha = 1.0
            for _ in range(30):
                rn = r + alpha * dr
                if np.all(np.hypot(rn[0::2], rn[1::2]) / st.clearance < _MAX_ECC):
                    out = resid(rn)
                    nn = float(np.max(np.abs(out[0]) / cvec))
                    if np.isfinite(nn) and (nn < norm or nn <= tol):
                        break
                alpha *= 0.5
            else:
                raise EquilibriumError(f"line search failed at Newton iteration {it} "
                                       f"(residual {norm:.3g} c)", iterations=it, residual=norm)
            r, (res, fs, ks, cs), norm = rn, out, nn
            if norm <= tol:
                return r.reshape(nb, 2), fs, ks, cs, it
        raise EquilibriumError(f"Newton did not converge in {max_iterations} iterations "
                               f"(residual {norm:.3g} c)", iterations=max_iterations,
                               residual=norm)

    def _thermal_equilibrium(self, st, pre, speed, r0, mu, max_iterations):
        """Fixed point of the effective viscosity per bearing (secant on ``ln mu``)."""
        rho_cp = 860.0 * 2000.0  # user_oil: the paper-004 oil (only beta / rho cp enters)
        mu_s = st.viscosity_factor
        x = np.log(mu)
        r = r0

        def target(xv, r_start):
            rr, fs, ks, cs, it = self._newton(st, pre, speed, r_start, np.exp(xv),
                                              max_iterations)
            rise = np.array([fl.temperature_rise(rr[i], speed, float(np.exp(xv[i])),
                                                 st.clearance[i]) / rho_cp
                             for i, fl in enumerate(self.films)])
            return np.log(mu_s) - st.beta * rise, (rr, fs, ks, cs, it)

        t, sol = target(x, r)
        h = x - t
        x_prev, h_prev = x, h
        x = t  # plain iteration first, then secant per bearing
        for _ in range(40):
            t, sol = target(x, sol[0])
            h = x - t
            # 1e-6 in ln mu (a viscosity accurate to 1e-6): the heat function is a bilinear
            # interpolant of film solves (SOR tolerance 1e-5), finer is noise
            if np.max(np.abs(h)) < 1e-6:
                rr, fs, ks, cs, it = sol
                return rr, fs, ks, cs, np.exp(x), it
            d = h - h_prev
            step = np.where(np.abs(d) > 1e-14, h * (x - x_prev) / np.where(d == 0, 1, d), h)
            x_prev, h_prev = x, h
            x = x - step
        raise ConvergenceError(f"thermal fixed point did not converge at {speed:.6g} rad/s "
                               f"(last change {np.max(np.abs(h)):.3g} in ln mu)",
                               iterations=40, residual=float(np.max(np.abs(h))))

    def static_state(self, st: Structure, pre: dict, r: np.ndarray, fs: np.ndarray,
                     speed: float = 0.0):
        """Global static displacement ``q`` (m) for journal states ``r`` and film forces at
        ``speed`` (rad/s; matters for a speed-dependent stiffness only)."""
        pre = self.at_speed(st, pre, speed)
        return pre["hf"] + pre["HB"] @ (fs.ravel() + pre["k0"] * (r.ravel()
                                                                  + st.offsets.ravel()))

    # -------------------------------------------------------------------- responses
    def bow_force(self, st: Structure, unit: bool = True) -> np.ndarray | None:
        """``K_shaft Q_bow`` (n,) of the unit bow of the cause's shape
        (:data:`uqrotor.diagnosis.causes.BOW_SHAPE`, ``unit``) or of the rig's own bows: the
        elastic part; the forcing at speed ``Omega`` is ``(1 + i Omega shaft_beta)`` times
        it (the shaft damping on the bow's rotation)."""
        q = self._bow_unit if unit else self._rig_bow
        if q is None:
            return None
        full = np.zeros(st.n, dtype=complex)
        full[: self.n_rotor] = q
        return st.k_shaft.astype(complex) @ full

    def dynamic_matrix(self, st: Structure, speed: float, ks, cs) -> np.ndarray:
        """``K_t - Omega^2 M + i Omega C_t`` at ``speed``."""
        kt = st.scatter(ks, st.stiffness_at(speed) - speed * speed * st.m)
        ct = st.scatter(cs, st.c + speed * st.g)
        return kt + 1j * speed * ct

    # -------------------------------------------------------------------- stability
    def basis(self, st: Structure, pre: dict, top_speed: float) -> np.ndarray:
        """Ritz basis (n x m): undamped modes of the rotor on the ``k0`` springs up to
        6x ``top_speed`` (at least 8) and the journals' static attachment shapes."""
        a = st.k + pre["B"] @ (pre["k0"][:, None] * pre["B"].T)
        w2, v = scipy.linalg.eigh(a, st.m)
        keep = max(8, int(np.sum(w2 < (6.0 * top_speed) ** 2)))
        t = np.hstack([v[:, :min(keep, st.n)], pre["HB"]])
        q, rr = np.linalg.qr(t)
        d = np.abs(np.diag(rr))
        return q[:, d > 1e-10 * d.max()]

    def _reduced(self, st: Structure, t: np.ndarray) -> dict:
        key = id(t)
        red = getattr(self, "_red", None)
        if red is None or red["key"] != key:
            b = st.incidence()
            red = {"key": key, "K": t.T @ st.k @ t, "C": t.T @ st.c @ t,
                   "K1": None if st.k1 is None else t.T @ st.k1 @ t,
                   "G": t.T @ st.g @ t, "Minv": np.linalg.inv(t.T @ st.m @ t),
                   "BT": b.T @ t, "t": t}
            self._red = red
        return red

    def max_real(self, st: Structure, t: np.ndarray, speed: float, ks, cs):
        """Largest real part and its eigenvalue of the reduced linearised system."""
        red = self._reduced(st, t)
        bt = red["BT"]
        kb = np.zeros((bt.shape[0], bt.shape[0]))
        cb = np.zeros_like(kb)
        for i, (ki, ci) in enumerate(zip(ks, cs, strict=True)):
            kb[2 * i:2 * i + 2, 2 * i:2 * i + 2] = ki
            cb[2 * i:2 * i + 2, 2 * i:2 * i + 2] = ci
        kt = red["K"] + bt.T @ kb @ bt
        if red["K1"] is not None:
            kt = kt + speed * red["K1"]
        ct = red["C"] + speed * red["G"] + bt.T @ cb @ bt
        n = kt.shape[0]
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :] = -red["Minv"] @ np.hstack((kt, ct))
        lam = scipy.linalg.eigvals(a, check_finite=False)
        i = int(np.argmax(lam.real))
        return float(lam.real[i]), complex(lam[i])

    def onset(self, st: Structure, pre: dict, scan: np.ndarray, states: dict,
              xtol: float = 1e-5):
        """Linear stability onset over the increasing ``scan`` speeds (rad/s).

        ``states``: speed -> equilibrium tuple (``equilibrium`` output), filled as needed.
        Returns ``(onset_speed, whirl_frequency_hz, message)``: ``inf``/NaN when stable
        over the scan, ``scan[0]`` when unstable already there.
        """
        t = self.basis(st, pre, float(scan[-1]))
        prev = None

        def state_at(w, r0=None, mu0=None):
            if w not in states:
                states[w] = self.equilibrium(st, pre, w, r0, mu0)
            return states[w]

        last = None
        for w in scan:
            s = state_at(float(w), *(last or (None, None)))
            last = (s[0], s[4])
            re, _ = self.max_real(st, t, float(w), s[2], s[3])
            if re > 0:
                if prev is None:
                    return float(scan[0]), math.nan, "unstable at the lowest scan speed"
                w0, start = prev

                def fn(x, start=start):
                    e = state_at(float(x), *start)
                    return self.max_real(st, t, float(x), e[2], e[3])[0]

                thr = brentq(fn, w0, float(w), xtol=xtol * float(w), rtol=xtol)
                e = state_at(float(thr), *start)
                lam = self.max_real(st, t, float(thr), e[2], e[3])[1]
                return float(thr), abs(lam.imag) / _TWO_PI, "onset found (brentq)"
            prev = (float(w), last)
        return math.inf, math.nan, f"stable up to {scan[-1]:.6g} rad/s"


def _pedestal_from(p: dict, bearing: str, existing: Pedestal | None) -> Pedestal | None:
    """The pedestal of ``bearing`` under the parameters (None: rigid)."""
    vals = {}
    for q in ("pedestal_mass", "pedestal_stiffness_x", "pedestal_stiffness_y",
              "pedestal_damping_ratio"):
        if f"{q}[{bearing}]" in p:
            vals[q] = p[f"{q}[{bearing}]"]
        elif q in p:
            vals[q] = p[q]
    if not vals:
        return existing
    if existing is None:
        kx, ky = vals.get("pedestal_stiffness_x", math.inf), vals.get("pedestal_stiffness_y",
                                                                      math.inf)
        if math.isinf(kx) and math.isinf(ky):
            return None
        missing = [q for q in ("pedestal_mass", "pedestal_stiffness_x", "pedestal_stiffness_y",
                               "pedestal_damping_ratio") if q not in vals]
        if missing:
            raise InvalidInputError(f"a new pedestal at {bearing} needs {missing}")
        m = vals["pedestal_mass"]
    else:
        m = vals.get("pedestal_mass", float(np.mean(existing.mass)))
        kx = vals.get("pedestal_stiffness_x", float(existing.stiffness[0, 0]))
        ky = vals.get("pedestal_stiffness_y", float(existing.stiffness[1, 1]))
    if "pedestal_damping_ratio" in vals:
        z = vals["pedestal_damping_ratio"]
        damp = [2 * z * math.sqrt(kx * m), 2 * z * math.sqrt(ky * m)]
    else:
        damp = existing.damping if existing is not None else 0.0
    return Pedestal(existing.name if existing is not None else f"{bearing}_housing", m,
                    [kx, ky], damp)
