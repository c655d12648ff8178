"""The virtual rig's truth: a rotor-bearing system richer than the diagnosing candidates.

How it departs from the diagnosing model (``uqrotor`` on the rig TOML):

* **rotor**: uqrotor's Timoshenko elements on a mesh ``mesh_factor`` (3) times finer, then
  a Craig-Bampton reduction (journal translations kept, fixed-interface modes up to
  ``mode_cut`` (4) times the top running frequency): the diagnosing model uses the full FE
  model on the rig's coarser mesh;
* **film**: the virtual rig's own finite-length Reynolds force table (``film_table``, built
  on a 120x30 grid, interpolated), nonlinear, in a **transient run-up** (Newmark average
  acceleration with Newton, 80 steps per revolution; a stepped speed profile: ramps of
  0.5 s between dwells at the speed bins, each dwell long enough for the transients of the
  speed change to decay before 16 revolutions are recorded) order-tracked like a rig's data
  reduction: the diagnosing model linearises uqrotor's film on its own grid;
* **thermal** (hidden effect): per-bearing effective temperature from the virtual rig's own
  heat balance (Petroff friction power ``2 pi mu w^2 R^3 L / (c sqrt(1 - eps^2))`` over the
  supply plus Ocvirk side flow ``eps w R c L``), a Vogel viscosity law (VG-type, ``b = 799
  K``, ``c = -95 degC``) scaled to the stated viscosity at the supply temperature; the
  candidate is an exponential law with an adiabatic effective temperature;
* **pedestals** (hidden effect): two masses in series per direction (housing on a
  spring-damper to a base mass, the base on a spring-damper to ground, horizontal and
  vertical different): the candidate is one mass per bearing;
* **seal** (hidden effect): an annular seal at a node whose cross-coupled stiffness grows
  with speed, ``k_c = swirl C w`` (Childs' swirl model), direct stiffness ``K``, damping
  ``C``: the candidate has constant coefficients;
* **bow** (hidden effect): a half-sine bow between the outermost supports (straight
  overhangs), its elastic and stiffness-proportional damping forces rotating with the
  shaft; the probes read the bowed centreline: the candidate is a constant-curvature arc;
* **misalignment** (hidden effect): bush offsets;
* **radial force** (the "unknown" effect, outside the library): a stator-fixed radial force
  at a node growing with the square of the speed (a volute's radial thrust);
* always: a small ambient random force at the heaviest disk (turbulence, foundation),
  residual unbalance, clearance and viscosity scatter within the rig's tolerances.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from film_table import EPS_MAX, load_table
from integrator import films, static_equilibrium, stepped_run
from scipy.linalg import eigh

VOGEL_B, VOGEL_C = 799.0, -95.0      # K, degC: ISO VG 32-like Vogel law
RHO_CP = 1.75e6                      # J/(m^3 K)


@dataclass
class TruthSpec:
    """The truth of one virtual-rig case (everything the measurements come from)."""

    viscosity_factor: float = 1.0
    clearance_factor: dict[str, float] = field(default_factory=dict)
    unbalances: list[dict] | None = None          # actual residual: position, mass_radius,
    thermal: dict | None = None                   # {"dT_top": K, "feed": ...}
    pedestals: dict[str, dict] | None = None      # bearing -> m1, k1x, k1y, m2, k2x, k2y, zeta
    seal: dict | None = None                      # position, K, C, swirl[, force_x]
    bow: dict | None = None                       # amplitude, angle_deg
    offsets: dict[str, tuple[float, float]] = field(default_factory=dict)
    radial_force: dict | None = None              # position, force, angle_deg, speed_ref
    ambient_rms: float = 0.0                      # N, per direction
    seed: int = 0

    def to_dict(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def _refined(doc: dict, factor: int) -> dict:
    out = copy.deepcopy(doc)
    for s in out["shaft"]["sections"]:
        s["n_elements"] = int(s.get("n_elements", 1)) * factor
    out.pop("tolerances", None)
    out.pop("seals", None)
    out.pop("bows", None)
    for b in out.get("bearings", []):     # the FE system only: the truth has its own films
        b["model"] = "short"
        b.pop("grid", None)
        b["layout"] = "full"
    return out


def _node(positions: np.ndarray, z: float) -> int:
    i = int(np.argmin(np.abs(positions - z)))
    if abs(positions[i] - z) > 1e-9:
        raise ValueError(f"position {z} m is not a node of the refined mesh")
    return i


def vogel(mu_ref: float, t_ref: float, t: np.ndarray) -> np.ndarray:
    """Viscosity [Pa s] at ``t`` [degC] of the Vogel law through ``mu_ref`` at ``t_ref``."""
    return mu_ref * np.exp(VOGEL_B / (np.asarray(t) - VOGEL_C) - VOGEL_B / (t_ref - VOGEL_C))


class TruthRig:
    """Build the truth system of a case from the diagnosing rig document.

    Parameters
    ----------
    doc : dict
        The nominal rig TOML (parsed).
    spec : TruthSpec
    speed_max : float
        Top speed of the runs [rad/s] (sets the retained modes).
    """

    def __init__(self, doc: dict, spec: TruthSpec, speed_max: float, *, mesh_factor: int = 3,
                 mode_cut: float = 4.0):
        from uqrotor.physics.rotor.rig import parse_rig

        self.doc, self.spec, self.speed_max = doc, spec, float(speed_max)
        rig = parse_rig(_refined(doc, mesh_factor), file="<virtual rig>")
        system = rig.system
        self.system = system
        rotor = system.rotor
        pos = rotor.node_positions
        self.positions = pos
        m_f = system.mass_matrix()
        k_f = system.stiffness_matrix()
        c_f = system.damping_matrix()
        g_f = system.gyroscopic_matrix()
        n_f = m_f.shape[0]
        bearings = doc["bearings"]
        bnodes = [_node(pos, float(b["position"])) for b in bearings]
        bdofs = [d for nd in bnodes for d in (4 * nd, 4 * nd + 1)]
        idofs = [d for d in range(n_f) if d not in bdofs]
        kii, mii = k_f[np.ix_(idofs, idofs)], m_f[np.ix_(idofs, idofs)]
        kib = k_f[np.ix_(idofs, bdofs)]
        lam, phi = eigh(kii, mii)
        cut = (mode_cut * self.speed_max) ** 2
        keep = max(4, int(np.sum(lam < cut)))
        phi = phi[:, :keep]
        self.mode_frequencies_hz = np.sqrt(np.maximum(lam[:keep], 0.0)) / (2 * math.pi)
        psi = -np.linalg.solve(kii, kib)
        nb = len(bdofs)
        t = np.zeros((n_f, nb + keep))
        t[bdofs, np.arange(nb)] = 1.0
        t[np.ix_(idofs, np.arange(nb))] = psi
        t[np.ix_(idofs, np.arange(nb, nb + keep))] = phi
        self.T = t
        n_r = nb + keep
        # pedestal DOFs appended: per pedestal bearing (housing x, y, base x, y)
        peds = spec.pedestals or {}
        names = [str(b["name"]) for b in bearings]
        for p in peds:
            if p not in names:
                raise ValueError(f"pedestal for unknown bearing {p!r}")
        self.n = n = n_r + 4 * len(peds)
        red = lambda a: t.T @ a @ t          # noqa: E731
        self.M = np.zeros((n, n))
        self.K = np.zeros((n, n))
        self.C = np.zeros((n, n))
        self.G = np.zeros((n, n))
        self.M[:n_r, :n_r], self.K[:n_r, :n_r] = red(m_f), red(k_f)
        self.C[:n_r, :n_r], self.G[:n_r, :n_r] = red(c_f), red(g_f)
        hdofs: dict[str, tuple[int, int]] = {}
        for j, (bname, p) in enumerate(peds.items()):
            h = n_r + 4 * j
            hdofs[bname] = (h, h + 1)
            for d, (k1, k2) in enumerate(((p["k1x"], p["k2x"]), (p["k1y"], p["k2y"]))):
                ih, ib = h + d, h + 2 + d
                m1, m2, z = p["m1"], p["m2"], p["zeta"]
                c1, c2 = 2 * z * math.sqrt(k1 * m1), 2 * z * math.sqrt(k2 * m2)
                self.M[ih, ih] += m1
                self.M[ib, ib] += m2
                for (a, b_), kk, cc in (((ih, ib), k1, c1),):
                    self.K[a, a] += kk
                    self.K[b_, b_] += kk
                    self.K[a, b_] -= kk
                    self.K[b_, a] -= kk
                    self.C[a, a] += cc
                    self.C[b_, b_] += cc
                    self.C[a, b_] -= cc
                    self.C[b_, a] -= cc
                self.K[ib, ib] += k2
                self.C[ib, ib] += c2
        self.hdofs = hdofs
        pad = lambda v: np.concatenate([t.T @ v, np.zeros(n - n_r, dtype=v.dtype)])  # noqa
        self._pad = pad
        # gravity (housing masses: their weight is carried by their springs, static only)
        self.f_static = pad(system.static_force())
        # bearings
        self.bearing_names = names
        self.bnodes = bnodes
        bi, bf = [], []
        for k, b in enumerate(bearings):
            hx, hy = hdofs.get(names[k], (-1, -1))
            c = float(b["radial_clearance"]) * spec.clearance_factor.get(names[k], 1.0)
            off = list(b.get("offset", [0.0, 0.0]))
            extra = spec.offsets.get(names[k], (0.0, 0.0))
            bi.append((2 * k, 2 * k + 1, hx, hy))
            bf.append((0.5 * float(b["diameter"]), float(b["length"]), c,
                       float(off[0]) + extra[0], float(off[1]) + extra[1]))
        self.bi = np.array(bi, dtype=np.int64)
        self.bf = np.array(bf, dtype=float)
        b0 = bearings[0]
        layout = b0.get("layout", "full")
        ld = float(b0["length"]) / float(b0["diameter"])
        for b in bearings:
            if b.get("layout", "full") != layout or abs(float(b["length"]) / float(
                    b["diameter"]) - ld) > 1e-9:
                raise ValueError("the virtual rig needs one bearing type per rig")
        tab = load_table(layout, ld, float(b0.get("groove_width_deg", 20.0)))
        self.tab = tab
        self.table_args = (tab["table"], EPS_MAX, tab["delta0"], tab["n_phi"],
                           tab["phi_period"])
        self.mu0 = np.array([float(b["viscosity"]) * spec.viscosity_factor
                             for b in bearings])
        self.mu_speed = np.array([1.0, 1e6])
        self.mu_table = np.column_stack([self.mu0, self.mu0])
        # unbalance: actual residual (default the rig's)
        self.node_of = lambda z: _node(pos, z)
        self.unbalances = spec.unbalances if spec.unbalances is not None else [
            {"position": float(u["position"]), "mass_radius": float(u["mass_radius"]),
             "angle_deg": float(u.get("phase_deg", 0.0))} for u in doc.get("unbalances", [])]
        # seal
        self.k_seal0 = np.zeros((n, n))
        self.k_seal1 = np.zeros((n, n))
        self.c_seal = np.zeros((n, n))
        if spec.seal:
            rows = self._rows(spec.seal["position"])
            kd, cd, sw = spec.seal["K"], spec.seal["C"], spec.seal["swirl"]
            self.k_seal0 = rows.T @ (kd * np.eye(2)) @ rows
            self.k_seal1 = rows.T @ (sw * cd * np.array([[0.0, 1.0], [-1.0, 0.0]])) @ rows
            self.c_seal = rows.T @ (cd * np.eye(2)) @ rows
            # a lip seal's reaction (paper 000): a static horizontal force on the rotor
            self.f_static = self.f_static + rows.T @ np.array(
                [float(spec.seal.get("force_x", 0.0)), 0.0])
        # bow
        self.f_bow = np.zeros(n, dtype=complex)
        self.f_bowd = np.zeros(n, dtype=complex)
        self.bow_shape = np.zeros(n_f, dtype=complex)
        if spec.bow:
            qb = self._bow_vector(spec.bow["amplitude"], math.radians(spec.bow["angle_deg"]))
            self.bow_shape = qb
            ks = np.zeros((n_f, n_f))
            ks[:rotor.n_dof, :rotor.n_dof] = rotor.stiffness_matrix()
            beta = float(doc.get("damping", {}).get("rayleigh_beta", 0.0))
            self.f_bow = pad(ks @ qb)
            self.f_bowd = pad(beta * (ks @ qb))
        # radial force growing with speed^2 (stator fixed)
        self.f_rad2 = np.zeros(n)
        if spec.radial_force:
            rf = spec.radial_force
            v = np.zeros(n_f)
            nd = _node(pos, rf["position"])
            a = math.radians(rf["angle_deg"])
            v[4 * nd], v[4 * nd + 1] = rf["force"] * math.cos(a), rf["force"] * math.sin(a)
            self.f_rad2 = pad(v) / rf["speed_ref"] ** 2
        # ambient random force at the heaviest disk (else mid-span)
        disks = doc.get("disks", [])
        if disks:
            heavy = max(disks, key=lambda d: float(d.get("mass", 0.0)) or float(
                d.get("diameter", 0.0)) ** 2 * float(d.get("thickness", 0.0)))
            self.amb_node = _node(pos, float(heavy["position"]))
        else:
            self.amb_node = int(np.argmin(np.abs(pos - 0.5 * pos[-1])))
        ea = np.zeros((2, n_f))
        ea[0, 4 * self.amb_node], ea[1, 4 * self.amb_node + 1] = 1.0, 1.0
        self.f_amb_dir = np.array([pad(ea[0]), pad(ea[1])])

    # ----------------------------------------------------------------- helpers
    def _rows(self, z: float) -> np.ndarray:
        """(2, n) map from the state to the (x, y) displacement of the node at z."""
        nd = _node(self.positions, z)
        out = np.zeros((2, self.n))
        out[:, :self.T.shape[1]] = self.T[[4 * nd, 4 * nd + 1]]
        return out

    def _bow_vector(self, amplitude: float, angle: float) -> np.ndarray:
        """Complex nodal bow (x = b e^{i a}, y = -i b e^{i a}, rotations from the slope)."""
        zs = [float(b["position"]) for b in self.doc["bearings"]] + [
            float(s["position"]) for s in self.doc.get("supports", [])]
        z1, z2 = min(zs), max(zs)
        span = z2 - z1
        q = np.zeros(self.system.n_dof, dtype=complex)
        e = amplitude * np.exp(1j * angle)
        for i, z in enumerate(self.positions):
            if z < z1:
                b, db = (z - z1) * math.pi / span, math.pi / span
            elif z > z2:
                b, db = -(z - z2) * math.pi / span, -math.pi / span
            else:
                b, db = math.sin(math.pi * (z - z1) / span), math.pi / span * math.cos(
                    math.pi * (z - z1) / span)
            q[4 * i] = b * e
            q[4 * i + 1] = -1j * b * e
            q[4 * i + 2] = 1j * db * e          # rot_x = -dy/dz
            q[4 * i + 3] = db * e               # rot_y = dx/dz
        return q

    def unbalance_vector(self, added=()) -> np.ndarray:
        """Complex unbalance shape f0 (reduced) of the residual plus ``added`` weights."""
        f = np.zeros(self.system.n_dof, dtype=complex)
        for u in list(self.unbalances) + list(added):
            nd = _node(self.positions, float(u["position"]))
            a = float(u["mass_radius"]) * np.exp(1j * math.radians(float(u["angle_deg"])))
            f[4 * nd] += a
            f[4 * nd + 1] += -1j * a
        return self._pad(f)

    def probe_rows(self, planes: list[dict]) -> np.ndarray:
        """(2 n_plane, n): x and y per probe plane, relative to the housing when the plane's
        housing has a pedestal. ``planes``: {position, housing}."""
        rows = []
        for p in planes:
            r = self._rows(float(p["position"]))
            h = p.get("housing", "")
            if h and h in self.hdofs:
                hx, hy = self.hdofs[h]
                r[0, hx] -= 1.0
                r[1, hy] -= 1.0
            rows.extend([r[0], r[1]])
        return np.array(rows)

    def film_args(self):
        return (self.bi, self.bf, self.mu_speed, self.mu_table, *self.table_args)

    def equilibrium(self, w: float, z0=None) -> np.ndarray:
        """Static equilibrium at speed w [rad/s] (static loads incl. the radial force)."""
        k = self.K + self.k_seal0 + w * self.k_seal1
        f = self.f_static + w * w * self.f_rad2
        if z0 is None:
            kb = np.zeros_like(k)
            stiff = 1e-2 * np.max(np.abs(np.diag(self.K)))
            for jx, jy, hx, hy in self.bi:
                for a, h in ((jx, hx), (jy, hy)):
                    kb[a, a] += stiff
                    if h >= 0:
                        kb[h, h] += stiff
                        kb[a, h] -= stiff
                        kb[h, a] -= stiff
            z0 = np.linalg.solve(k + kb, f)
            # start each journal near the bottom of its bush
            for (jx, jy, hx, hy), (_, _, c, ax, ay) in zip(self.bi, self.bf, strict=True):
                hoff = (z0[hx], z0[hy]) if hx >= 0 else (0.0, 0.0)
                z0[jx], z0[jy] = hoff[0] + ax, hoff[1] + ay - 0.5 * c
        z, it, res, status = static_equilibrium(np.asarray(z0, dtype=float), w, k, f,
                                                *self.film_args(), 1e-9, 200)
        if status != 0:
            raise RuntimeError(f"virtual rig equilibrium at {w:.4g} rad/s did not converge "
                               f"(residual {res:.3g} after {it} iterations)")
        return z

    def eccentricities(self, z: np.ndarray) -> np.ndarray:
        out = []
        for (jx, jy, hx, hy), (_, _, c, ax, ay) in zip(self.bi, self.bf, strict=True):
            x, y = z[jx] - ax, z[jy] - ay
            if hx >= 0:
                x, y = x - z[hx], y - z[hy]
            out.append(math.hypot(x, y) / c)
        return np.array(out)

    def set_thermal(self, speeds: np.ndarray) -> None:
        """Viscosity schedule per bearing from the virtual rig's heat balance."""
        th = self.spec.thermal
        if not th:
            return
        t_s = float(th.get("supply_c", 40.0))
        speeds = np.asarray(speeds, dtype=float)
        mu = np.tile(self.mu0[:, None], (1, speeds.size))
        ratio = np.zeros((len(self.bi), speeds.size))
        z = None
        for _ in range(6):
            for j, w in enumerate(speeds):
                self.mu_speed = speeds
                self.mu_table = mu
                z = self.equilibrium(w, z)
                eps = np.minimum(self.eccentricities(z), 0.95)
                for k, (r, ln, c, _, _) in enumerate(self.bf):
                    p = 2 * math.pi * mu[k, j] * w ** 2 * r ** 3 * ln / (c * math.sqrt(
                        1 - eps[k] ** 2))
                    q = (th.get("feed", 0.3) + eps[k]) * w * r * c * ln
                    ratio[k, j] = p / (RHO_CP * q)
            top = ratio[:, -1].max()
            dt = th["dT_top"] * ratio / top
            mu = np.array([vogel(self.mu0[k], t_s, t_s + dt[k]) for k in range(len(self.bi))])
        self.mu_speed, self.mu_table = speeds, mu
        self.thermal_rise = dt

    # ----------------------------------------------------------------- runs
    def run(self, bins: np.ndarray, *, planes: list[dict], added=(), settle=2.0,
            record_revs: int = 16, ramp_time: float = 0.5, n_per_rev: int = 80,
            save_every: int = 2, trip_eps: float = 0.94, seed: int = 0):
        """One stepped run-up: from the equilibrium at ``bins[0]`` (the unbalance switched
        on at t = 0), a dwell at every bin speed (``settle`` s, a number or one per bin, for
        the transients of the speed change to decay, then ``record_revs`` revolutions
        recorded), constant
        acceleration over ``ramp_time`` s between dwells. The time step is ``1/n_per_rev``
        of a revolution at the segment's top speed.

        Returns a dict of time, speed, angle, segment index, signals (x, y per plane), the
        dwell segments (``dwells[k]`` is the segment of bin k) and the run status (0 done,
        2 tripped: eccentricity above ``trip_eps``, just inside the table)."""
        bins = np.asarray(bins, dtype=float)
        if np.ndim(settle) == 0:
            settle = np.full(bins.size, float(settle))
        w0s, alphas, dts, ns, dwells = [], [], [], [], []
        for k, w in enumerate(bins):
            if k:
                wp = bins[k - 1]
                n = int(math.ceil(ramp_time * w / (2 * math.pi) * n_per_rev))
                w0s.append(wp)
                alphas.append((w - wp) / ramp_time)
                dts.append(ramp_time / n)
                ns.append(n)
            dur = settle[k] + record_revs * 2 * math.pi / w
            n = int(math.ceil(dur * w / (2 * math.pi) * n_per_rev))
            dwells.append(len(ns))
            w0s.append(w)
            alphas.append(0.0)
            dts.append(dur / n)
            ns.append(n)
        seg = [np.array(a, dtype=t) for a, t in ((w0s, float), (alphas, float), (dts, float),
                                                  (ns, np.int64))]
        total = float(np.sum(seg[2] * seg[3]))
        z0 = self.equilibrium(float(bins[0]))
        rng = np.random.default_rng(np.random.SeedSequence([self.spec.seed, seed]))
        amb_dt = 2e-3
        amb = self.spec.ambient_rms * rng.standard_normal((int(total / amb_dt) + 10, 2))
        f_unb = self.unbalance_vector(added)
        rows = self.probe_rows(planes)
        ts, ws, ths, segs, out, status, steps, newton = stepped_run(
            z0, self.M, self.C, self.G, self.K, self.k_seal0, self.k_seal1, self.c_seal,
            self.f_static, f_unb, self.f_bow, self.f_bowd, self.f_rad2, self.f_amb_dir,
            amb, amb_dt, *seg, save_every, rows, *self.film_args(), trip_eps, 1e-7)
        if status == 1:
            raise RuntimeError(f"virtual rig run: Newton failed at step {steps} "
                               f"({ws[-1]:.4g} rad/s)")
        return {"time": ts, "speed": ws, "angle": ths, "segment": segs, "signals": out,
                "dwells": np.array(dwells), "status": status, "steps": steps,
                "newton_max": newton, "record_revs": record_revs}

    def max_real_parts(self, speeds) -> np.ndarray:
        """Largest real part [1/s] of the linearised truth's eigenvalues at each speed."""
        return -self.decay_rates(speeds, signed=True)

    def threshold(self, speeds) -> float:
        """Linear stability threshold [rad/s] of the truth on the grid ``speeds`` (linear
        interpolation of the largest real part between grid speeds; NaN if stable)."""
        w = np.asarray(speeds, dtype=float)
        re = self.max_real_parts(w)
        for k in range(1, w.size):
            if re[k - 1] < 0 <= re[k]:
                return float(w[k - 1] + (w[k] - w[k - 1]) * (-re[k - 1]) / (re[k] - re[k - 1]))
        return float("nan")

    def decay_rates(self, speeds, signed: bool = False) -> np.ndarray:
        """Slowest decay rate [1/s] of the linearised truth at each speed (the smallest
        ``-Re lambda`` over the decaying modes; 0 when a mode is unstable, or the negative
        largest real part with ``signed``)."""
        out = []
        z = None
        n = self.n
        for w in np.asarray(speeds, dtype=float):
            z = self.equilibrium(w, z)
            jac = np.zeros((2, n, n))
            f = np.zeros(n)
            films(z, np.zeros(n), w, *self.film_args(), jac, f, True)
            k = self.K + self.k_seal0 + w * self.k_seal1 - jac[0]
            c = self.C + w * self.G + self.c_seal - jac[1]
            mi = np.linalg.inv(self.M)
            a = np.block([[np.zeros((n, n)), np.eye(n)], [-mi @ k, -mi @ c]])
            re = np.linalg.eigvals(a).real
            out.append(float(-re.max()) if signed or re.max() < 0 else 0.0)
        return np.array(out)

    def linear_check(self, w: float) -> np.ndarray:
        """Film force at the equilibrium (for tests)."""
        z = self.equilibrium(w)
        f = np.zeros(self.n)
        jac = np.zeros((2, self.n, self.n))
        films(z, np.zeros(self.n), w, *self.film_args(), jac, f, False)
        return f
