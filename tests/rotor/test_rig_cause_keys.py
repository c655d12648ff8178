"""Rig keys of the diagnosis causes: [[seals]], [[bows]], pedestals, [tolerances].

Each physical claim is checked against a closed form:

* a seal's cross-coupled stiffness lowers the stability threshold as the Jeffcott rotor
  with cross-coupled stiffness says;
* a residual bow's slow-roll reading is the bow at the probe, and its response turns phase
  through the critical as ``X = k b / (k - m Omega^2 + i c Omega)``;
* a pedestal adds the housing mode of the two-mass system (rotor share on the bearing, the
  pedestal on its spring), ``sqrt(k/m)`` when decoupled.
"""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from uqrotor.errors import ConfigError
from uqrotor.physics.rotor.elements import Disk, ShaftElement
from uqrotor.physics.rotor.material import Material
from uqrotor.physics.rotor.rig import parse_rig
from uqrotor.physics.rotor.rotor import Rotor
from uqrotor.physics.rotor.supports import (
    BearingSupport,
    Pedestal,
    Probe,
    Seal,
    SpringSupport,
    Unbalance,
)
from uqrotor.physics.rotor.tolerances import expand_tolerances
from uqrotor.physics.system import RotorSystem
from uqrotor.solvers.modal import modal_analysis, stability_threshold, unbalance_response
from uqrotor.solvers.transient import TransientModel

ROOT = Path(__file__).resolve().parents[2]
JEFFCOTT = ROOT / "data/rigs/pietkiewicz2017_jeffcott.toml"


class LinearBearing:
    """Test stand-in with the bearing protocol: a linear film whose cross-coupled stiffness
    grows with speed, ``K = [[k, lam c Omega], [-lam c Omega, k]]``, ``C = c I`` (the
    Bently-Muszynska fluid model: the fluid's mean circumferential velocity ratio ``lam``)."""

    radial_clearance = 1.0

    def __init__(self, k, c, lam):
        self.k, self.c, self.lam = k, c, lam

    def _kc(self, speed):
        q = self.lam * self.c * speed
        return np.array([[self.k, q], [-q, self.k]]), self.c * np.eye(2)

    def force(self, x, y, vx, vy, speed):
        k, c = self._kc(speed)
        f = -k @ [x, y] - c @ [vx, vy]
        return float(f[0]), float(f[1])

    def coefficients_at(self, x, y, speed):
        return self._kc(speed)

    def equilibrium(self, load, speed):
        k, _ = self._kc(speed)
        pos = np.linalg.solve(k, np.asarray(load, float))

        class _Eq:
            x, y = float(pos[0]), float(pos[1])
        return _Eq()


def _rigid_rotor(mass, material, length=0.5):
    """A rigid rotor: very stiff, nearly massless shaft, a disk of ``mass`` at mid-span."""
    rotor = Rotor([ShaftElement(length / 2, 0.2, material)] * 2,
                  disks=[Disk(1, mass, 0.01, 0.01)])
    return rotor


#: a 0.2 m steel-stiff shaft of density 1 kg/m3: 6e9 N/m against a 1e6 N/m film
STIFF = Material(youngs_modulus=2.1e11, density=1.0, poisson_ratio=0.3)


def test_seal_cross_coupling_lowers_the_threshold_as_the_jeffcott_closed_form():
    """Jeffcott/rigid rotor, bounce mode: ``m z'' + c z' + k z - i q z = 0`` (``z = x + i
    y``, ``q`` the total cross-coupled stiffness) has ``s = i omega`` when ``omega^2 = k/m``
    and ``q = c omega``: unstable once ``lam c Omega + kc > c omega_n``, i.e. ``Omega_th =
    (c omega_n - kc) / (lam c)``, whirl at ``omega_n``."""
    k, c, lam = 1e6, 200.0, 0.5
    brg = LinearBearing(k / 2, c / 2, lam)
    rotor = _rigid_rotor(10.0, STIFF)
    wn = math.sqrt(k / rotor.total_mass)  # rigid rotor: the bounce mode carries all the mass
    speeds = np.linspace(50.0, 2.5 * wn / lam, 60)
    thresholds = {}
    for kc in (0.0, 0.2 * c * wn, 0.5 * c * wn):
        seals = [Seal("seal", 1, 0.0, 0.0, cross_coupled_stiffness=kc)] if kc else []
        system = RotorSystem(rotor, bearings=[BearingSupport("a", 0, brg),
                                              BearingSupport("b", 2, brg)],
                             gravity=(0.0, 0.0), seals=seals)
        st = stability_threshold(system, speeds, n_modes=2)
        thresholds[kc] = st.threshold_speed
        # 3e-4: the 6e9 N/m shaft is not rigid against the 1e6 N/m film (the bounce
        # frequency is 1e-4 low, the threshold follows it by 1/lam)
        assert st.threshold_speed == pytest.approx((c * wn - kc) / (lam * c), rel=1e-3), kc
        assert st.whirl_frequency * 2 * math.pi == pytest.approx(wn, rel=3e-4)
    for kc, thr in thresholds.items():
        # the shift itself, -kc / (lam c), without the small common error of omega_n
        assert thr - thresholds[0.0] == pytest.approx(-kc / (lam * c), rel=1e-3, abs=1e-6)


def test_speed_proportional_seal_cross_coupling_follows_the_jeffcott_closed_form():
    """An annular seal's cross-coupling grows with speed, ``kc = kc1 Omega`` (swirl ratio x
    seal damping): the bounce mode of the rotor above goes unstable once ``(lam c + kc1)
    Omega = c omega_n``, ``Omega_th = c omega_n / (lam c + kc1)``, whirl at ``omega_n``; the
    equilibrium, the coefficients and the unbalance response take the stiffness at their
    own speed (``stiffness_matrix() + Omega speed_stiffness_matrix()``)."""
    from uqrotor.solvers.modal import linearized_matrices

    k, c, lam = 1e6, 200.0, 0.5
    brg = LinearBearing(k / 2, c / 2, lam)
    rotor = _rigid_rotor(10.0, STIFF)
    wn = math.sqrt(k / rotor.total_mass)
    speeds = np.linspace(50.0, 2.5 * wn / lam, 60)
    for kc1 in (0.1 * c, 0.4 * c):
        seal = Seal("seal", 1, 0.0, 0.0, cross_coupled_stiffness_per_speed=kc1)
        system = RotorSystem(rotor, bearings=[BearingSupport("a", 0, brg),
                                              BearingSupport("b", 2, brg)],
                             gravity=(0.0, 0.0), seals=[seal])
        assert system.has_speed_stiffness
        st = stability_threshold(system, speeds, n_modes=2)
        # 1e-3 as above (the shaft is not quite rigid)
        assert st.threshold_speed == pytest.approx(c * wn / (lam * c + kc1), rel=1e-3), kc1
        assert st.whirl_frequency * 2 * math.pi == pytest.approx(wn, rel=3e-4)
        _, _, kt = linearized_matrices(system, 300.0)
        j = 4
        dk = kt - linearized_matrices(replace(system, seals=()), 300.0)[2]
        np.testing.assert_allclose(dk[j:j + 2, j:j + 2], [[0.0, 300.0 * kc1],
                                                          [-300.0 * kc1, 0.0]], atol=1e-6)
    np.testing.assert_allclose(TransientModel.from_system(system).stiffness_at(300.0),
                               system.stiffness_matrix() + 300.0
                               * system.speed_stiffness_matrix())


def test_seal_rig_keys_build_the_matrices_and_the_static_force():
    doc = tomllib.loads(JEFFCOTT.read_text())
    base = parse_rig(copy.deepcopy(doc)).system
    doc["seals"] = [{"name": "lip", "position": 0.7, "stiffness": 2e5,
                     "cross_coupled_stiffness": 3e4, "damping": 50.0, "force": [120.0, 0.0]}]
    s = parse_rig(doc).system
    j = 4 * 5
    dk = s.stiffness_matrix() - base.stiffness_matrix()
    np.testing.assert_allclose(dk[j:j + 2, j:j + 2], [[2e5, 3e4], [-3e4, 2e5]])
    assert np.count_nonzero(dk) == 4
    dc = s.damping_matrix() - base.damping_matrix()
    np.testing.assert_allclose(dc[j:j + 2, j:j + 2], 50.0 * np.eye(2))
    df = s.static_force() - base.static_force()
    assert df[j] == 120.0 and np.count_nonzero(df) == 1
    assert not s.has_speed_stiffness and not np.any(s.speed_stiffness_matrix())
    doc["seals"][0]["cross_coupled_stiffness_per_speed"] = 40.0
    s1 = parse_rig(copy.deepcopy(doc)).system
    np.testing.assert_allclose(s1.speed_stiffness_matrix()[j:j + 2, j:j + 2],
                               [[0.0, 40.0], [-40.0, 0.0]])
    assert np.count_nonzero(s1.speed_stiffness_matrix()) == 2
    np.testing.assert_allclose(s1.stiffness_matrix(), s.stiffness_matrix())
    doc["seals"][0]["cross_coupled_stiffness_per_speed"] = float("nan")
    with pytest.raises(ConfigError, match="cross_coupled_stiffness_per_speed"):
        parse_rig(copy.deepcopy(doc))
    del doc["seals"][0]["cross_coupled_stiffness_per_speed"]
    doc["seals"][0]["swirl"] = 0.5
    with pytest.raises(ConfigError, match=r"seals\[0\].swirl\] is not a \[\[seals\]\] key"):
        parse_rig(doc)


def _bow_rotor():
    """Jeffcott rotor on pinned (rigid) supports: nearly massless Euler-Bernoulli shaft,
    disk at mid-span, mass-proportional damping (``c = alpha m`` at the disk)."""
    light = Material(youngs_modulus=2.1e11, density=1.0, poisson_ratio=0.3)
    el = ShaftElement(0.25, 0.02, light, shear=False, rotary_inertia=False, gyroscopic=False)
    rotor = Rotor([el] * 4, disks=[Disk(2, 5.0, 0.0, 0.0)], rayleigh_alpha=4.0)
    return rotor, 48 * light.youngs_modulus * el.second_moment / 1.0 ** 3


def test_bow_slow_roll_reads_the_bow_and_the_response_turns_phase_like_the_closed_form():
    """A constant-curvature bow is held by end moments only: on pinned supports it acts on
    the disk like ``k b`` (``k = 48 E I / L^3``), so the disk turns as
    ``X = k b / (k - m Omega^2 + i c Omega)``: the bow itself at slow roll (phase = the high
    spot), 90 deg lag at the critical, towards 180 deg above it (an unbalance response
    instead starts at zero amplitude)."""
    rotor, k = _bow_rotor()
    m, c = 5.0, 4.0 * 5.0
    wn = math.sqrt(k / m)
    from uqrotor.physics.rotor.bow import Bow

    b = 30e-6 * np.exp(1j * 0.7)
    system = RotorSystem(rotor, supports=[SpringSupport("a", 0, rigid=True),
                                          SpringSupport("b", 4, rigid=True)],
                         probes=[Probe("x", 2, 0.0), Probe("y", 2, math.pi / 2),
                                 Probe("q", 1, 0.3)],
                         gravity=(0.0, 0.0), bows=[Bow("arc", abs(b), float(np.angle(b)))])
    speeds = np.array([1e-3, 0.5, 0.9, 1.0, 1.1, 2.0, 4.0]) * wn
    res = unbalance_response(system, speeds)
    x = res.probe_response[:, 0]
    expected = k * b / (k - m * speeds ** 2 + 1j * c * speeds)
    # the rigid supports are penalty springs (1e-4 of the shaft's stiffness): 1e-4 off the
    # resonance, 2 Q (~40) times more at the critical
    np.testing.assert_allclose(x, expected, rtol=3e-3)
    np.testing.assert_allclose(x[[0, 1, 5, 6]], expected[[0, 1, 5, 6]], rtol=1e-4)
    # slow roll: probe x reads Re(b), probe y (at 90 deg) reads the same vector turned
    assert res.probe_response[0, 1] == pytest.approx(b * np.exp(-1j * math.pi / 2), rel=1e-3)
    # an off-centre probe (node 1, z = 0.25, sensing angle 0.3 rad) reads the arc there:
    # s = (z - 0)(1 - z) / 0.25 = 0.75
    assert res.probe_response[0, 2] == pytest.approx(0.75 * b * np.exp(-0.3j), rel=1e-3)
    lag = -np.angle(x / b, deg=True)
    assert lag[0] == pytest.approx(0.0, abs=0.05)
    assert lag[3] == pytest.approx(90.0, abs=0.5)
    assert lag[-1] > 170.0


def test_bow_transient_settles_on_the_steady_bow_response():
    """The bow enters the transients as rotating loads (``bow_rotating_loads``): at
    constant speed the orbit settles on the 1X response of :func:`unbalance_response`."""
    from uqrotor.physics.loads import SpeedProfile
    from uqrotor.physics.rotor.bow import Bow
    from uqrotor.solvers.rig_runs import default_time_step
    from uqrotor.solvers.transient import TransientModel, simulate_transient

    steel = Material(youngs_modulus=2.1e11, density=7850.0, poisson_ratio=0.3)
    rotor = Rotor([ShaftElement(0.25, 0.02, steel)] * 4, disks=[Disk(2, 5.0, 0.01, 0.005)],
                  rayleigh_alpha=40.0)
    system = RotorSystem(rotor, supports=[SpringSupport("a", 0, 5e6, 0.0),
                                          SpringSupport("b", 4, 5e6, 0.0)],
                         gravity=(0.0, 0.0), bows=[Bow("arc", 20e-6, 0.4)],
                         unbalances=[Unbalance(2, 2e-6, 1.0)])
    speed = 80.0  # rad/s, below the first critical (~120 rad/s)
    steady = unbalance_response(system, [speed]).response[0, 2, 0]
    model = TransientModel.from_system(system)
    assert len(model.rotating_loads) == 2  # constant curvature: end moments only
    t_end = 0.7  # 14 time constants 2 / alpha of the decay of the free motion
    dt = default_time_step(model, speed)
    res = simulate_transient(model, SpeedProfile.constant(speed), t_end, dt, save_every=4)
    assert res.status == 0, res.message
    ds = res.to_dataset()
    x = ds["displacement"].sel(node=2, direction="x").values
    t = ds["time"].values
    last = t > t_end - 2 * math.pi / speed * 3
    theta = speed * t[last]
    fit = np.linalg.lstsq(np.column_stack([np.cos(theta), -np.sin(theta)]), x[last],
                          rcond=None)[0]
    # 2e-3: the free motion has decayed to exp(-14) ~ 1e-6; RK4 phase error is far below
    assert complex(fit[0], fit[1]) == pytest.approx(steady, rel=2e-3)


def test_speed_proportional_seal_in_the_transients_is_the_constant_seal_at_that_speed():
    """At constant speed a seal with ``kc = kc1 Omega`` is the constant seal ``kc1 Omega``:
    the same history in every integrator (numba RK4 and HHT, the Python stepper), and the
    orbit settles on the unbalance response that takes the seal at its speed."""
    from uqrotor.physics.loads import SpeedProfile
    from uqrotor.solvers.rig_runs import default_time_step
    from uqrotor.solvers.transient import simulate_transient

    steel = Material(youngs_modulus=2.1e11, density=7850.0, poisson_ratio=0.3)
    rotor = Rotor([ShaftElement(0.25, 0.02, steel)] * 4, disks=[Disk(2, 5.0, 0.01, 0.005)],
                  rayleigh_alpha=40.0)
    # rad/s, N s/m: kc = 1.2e4 N/m, below the 2.9e4 N/m that would destabilise the first
    # forward mode (~120 rad/s) against its Rayleigh damping 40 x ~6 kg
    speed, kc1 = 80.0, 150.0

    def system(seal):
        return RotorSystem(rotor, supports=[SpringSupport("a", 0, 5e6, 0.0),
                                            SpringSupport("b", 4, 5e6, 0.0)],
                           gravity=(0.0, 0.0), unbalances=[Unbalance(2, 2e-6, 1.0)],
                           seals=[seal])

    per_speed = system(Seal("s", 2, 1e4, 5.0, cross_coupled_stiffness_per_speed=kc1))
    constant = system(Seal("s", 2, 1e4, 5.0, cross_coupled_stiffness=kc1 * speed))
    steady = unbalance_response(per_speed, [speed]).response[0, 2, 0]
    assert steady == pytest.approx(unbalance_response(constant, [speed]).response[0, 2, 0],
                                   rel=1e-12)
    m_s, m_c = TransientModel.from_system(per_speed), TransientModel.from_system(constant)
    assert m_s.kernel_stiffness().shape[0] == 2 and m_c.kernel_stiffness().shape[0] == 1
    dt = default_time_step(m_s, speed)
    for integrator, method in (("rk4", "numba"), ("hht", "numba"), ("rk4", "python")):
        runs = [simulate_transient(m, SpeedProfile.constant(speed), 0.05, dt, save_every=4,
                                   integrator=integrator, method=method)
                for m in (m_s, m_c)]
        a, b = (r.to_dataset()["displacement"].values for r in runs)
        assert runs[0].status == 0 and runs[1].status == 0
        # the same equations; the two differ only in the order of floating-point sums
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9 * np.abs(b).max())
    res = simulate_transient(m_s, SpeedProfile.constant(speed), 0.7, dt, save_every=4)
    ds = res.to_dataset()
    x = ds["displacement"].sel(node=2, direction="x").values
    t = ds["time"].values
    last = t > 0.7 - 2 * math.pi / speed * 3
    theta = speed * t[last]
    fit = np.linalg.lstsq(np.column_stack([np.cos(theta), -np.sin(theta)]), x[last],
                          rcond=None)[0]
    # 2e-3 as the bow test above: the free motion has decayed
    assert complex(fit[0], fit[1]) == pytest.approx(steady, rel=2e-3)


def _two_mass_frequencies(m_r, k_b, m_p, k_p):
    """Undamped frequencies (rad/s) of a rotor share ``m_r`` on a bearing ``k_b`` carried
    by a pedestal ``m_p`` on ``k_p``."""
    mm = np.diag([m_r, m_p])
    kk = np.array([[k_b, -k_b], [-k_b, k_b + k_p]])
    return np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(mm, kk)).real))


def test_pedestal_adds_the_housing_mode_of_the_two_mass_closed_form():
    k_b, m_p, k_p = 4e6, 2.0, 5e5
    brg = LinearBearing(k_b, 0.0, 0.0)
    peds = [Pedestal("pa", m_p, k_p), Pedestal("pb", m_p, k_p)]
    rotor = _rigid_rotor(10.0, STIFF)
    m = rotor.total_mass
    system = RotorSystem(rotor,
                         bearings=[BearingSupport("a", 0, brg, "pa"),
                                   BearingSupport("b", 2, brg, "pb")],
                         pedestals=peds, gravity=(0.0, 0.0))
    res = modal_analysis(system, 1.0, n_modes=10)
    w = res.eigenvalues.imag
    expected = _two_mass_frequencies(m / 2, k_b, m_p, k_p)
    # the bounce modes (x and y alike) among the modes (the conical ones lie elsewhere);
    # 1.5e-3: the shaft (6e9 N/m) is in series with the film (4e6 N/m, 7e-4 of it), and
    # its own mass is on the journal nodes
    for e in expected:
        near = w[np.argsort(np.abs(w - e))[:2]]
        np.testing.assert_allclose(near, e, rtol=1.5e-3)
    # decoupled limit (soft pedestal under a stiff film): the housing mode sits where
    # sqrt(k_p / (m_p + m/2)) says, the film mode where sqrt(k_b (1/m_r + 1/m_p)) says
    assert expected[0] == pytest.approx(math.sqrt(k_p / (m_p + m / 2)), rel=0.1)


def test_tolerances_parse_validate_and_expand():
    doc = tomllib.loads(JEFFCOTT.read_text())
    doc["tolerances"] = {"radial_clearance": "+-5e-6", "viscosity": "+-10%",
                         "probe_angle_deg": 1.0,
                         "radial_clearance[bearing2]": {"distribution": "normal",
                                                        "std": "4%"},
                         "unbalance_mass_radius": "+-20%", "unbalance_phase_deg": "±30"}
    rig = parse_rig(doc)
    tol = {t.parameter: t for t in expand_tolerances(
        rig.tolerances, clearances={"bearing1": 9e-5, "bearing2": 9e-5}, viscosity=0.02,
        offsets={}, probes=["disc_x", "p2"], unbalance_mass_radius=4.626e-3)}
    assert tol["radial_clearance[bearing1]"].bounds == pytest.approx((8.5e-5, 9.5e-5))
    t2 = tol["radial_clearance[bearing2]"]
    assert t2.distribution == "normal" and t2.width == pytest.approx(3.6e-6)
    assert tol["viscosity_factor"].bounds == pytest.approx((0.9, 1.1))
    assert tol["angle_offset[p2]"].width == pytest.approx(math.radians(1.0))
    assert tol["unbalance_mass_radius"].width == pytest.approx(0.2 * 4.626e-3)
    assert tol["unbalance_phase"].width == pytest.approx(math.radians(30.0))
    for bad, match in (({"clearance": 1e-6}, "not a tolerance"),
                       ({"radial_clearance[nope]": 1e-6}, "one of the rig's bearings"),
                       ({"probe_angle_deg": "+-2%"}, "relative"),
                       ({"viscosity": -1.0}, "> 0"),
                       ({"viscosity": {"distribution": "normal", "half_width": 0.1}},
                        "std.*required"),
                       ({"viscosity": {"distribution": "beta", "std": 0.1}}, "uniform")):
        doc["tolerances"] = bad
        with pytest.raises(ConfigError, match=match):
            parse_rig(doc)


def test_bow_rig_keys_and_errors():
    doc = tomllib.loads(JEFFCOTT.read_text())
    doc["bows"] = [{"shape": "kink", "amplitude": 2e-5, "angle_deg": 30.0, "position": 0.42}]
    s = parse_rig(doc).system
    q = s.bow_displacement_shape()
    z = s.rotor.node_positions
    i = int(np.argmin(abs(z - 0.42)))
    assert q[4 * i] == pytest.approx(2e-5 * np.exp(1j * math.radians(30.0)))
    assert q[0] == 0 and q[4 * 10] == 0
    doc["bows"] = [{"shape": "arc", "amplitude": 1e-5, "position": 1.6}]
    with pytest.raises(ConfigError, match="bows.*strictly between"):
        parse_rig(doc)
    doc["bows"] = [{"shape": "s", "amplitude": 1e-5}]
    with pytest.raises(ConfigError, match="shape"):
        parse_rig(doc)
