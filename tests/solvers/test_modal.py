"""Linear analyses: gyroscopic split, Jeffcott unbalance response, Lund's stability criterion."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from uqrotor.kernels.short_bearing import short_bearing_equilibrium
from uqrotor.physics.rotor.elements import Disk, ShaftElement
from uqrotor.physics.rotor.material import Material
from uqrotor.physics.rotor.rotor import Rotor
from uqrotor.physics.rotor.short_bearing import ShortBearing
from uqrotor.physics.rotor.supports import BearingSupport, Probe, SpringSupport, Unbalance
from uqrotor.physics.system import STANDARD_GRAVITY, RotorSystem
from uqrotor.solvers.modal import (
    campbell_diagram,
    critical_speeds,
    modal_analysis,
    stability_threshold,
    unbalance_response,
)


def test_gyroscopic_forward_backward_split():
    # Rigid steel-density shaft (E 1e5 x steel), disk (m, Ip, Id) at mid-span, isotropic
    # springs k at both ends (span L). With the rigid-body inertia of the whole rotor
    # (shaft mass ms: Id_s = ms (L^2/12 + d^2/16), Ip_s = ms d^2/8) the conical mode obeys
    # Id th'' +- Ip W th' + k_t th = 0, k_t = 2 k (L/2)^2, so w_f,b = sqrt(a^2 + k_t/Id) +- a,
    # a = Ip W / (2 Id); translation sqrt(2 k / m). Shaft compliance ~1e-6 of the springs'.
    length, k, d = 0.6, 1.0e6, 0.05
    stiff = Material(youngs_modulus=2.1e16, density=7850.0, poisson_ratio=0.3)
    disk = Disk(2, mass=10.0, polar_inertia=0.4, diametral_inertia=0.25)
    el = ShaftElement(length / 4, d, stiff)
    rotor = Rotor([el] * 4, disks=[disk])
    system = RotorSystem(rotor, supports=[SpringSupport("a", 0, k), SpringSupport("b", 4, k)],
                         gravity=(0.0, 0.0))
    speed = 300.0
    res = modal_analysis(system, speed, n_modes=4)
    ms = sum(e.mass for e in rotor.elements)
    m = disk.mass + ms
    ip = disk.polar_inertia + ms * d**2 / 8
    idd = disk.diametral_inertia + ms * (length**2 / 12 + d**2 / 16)
    kt = 2 * k * (length / 2) ** 2
    a = ip * speed / (2 * idd)
    wt = math.sqrt(2 * k / m)
    wb = math.sqrt(a * a + kt / idd) - a
    wf = math.sqrt(a * a + kt / idd) + a
    expected = sorted([(wt, None), (wt, None), (wb, "backward"), (wf, "forward")])
    got = res.eigenvalues.imag
    np.testing.assert_allclose(got, [e[0] for e in expected], rtol=1e-5)
    for w, kind in expected:
        if kind is not None:
            j = int(np.argmin(np.abs(got - w)))
            assert res.whirl[j] == kind
    np.testing.assert_allclose(res.eigenvalues.real, 0.0, atol=1e-6 * wt)  # undamped


def _jeffcott_on_rigid_supports(c_disk=50.0):
    length, d, m = 0.6, 0.012, 2.4
    light = Material(youngs_modulus=2.1e11, density=1e-3, poisson_ratio=0.3)
    el = ShaftElement(length / 4, d, light, shear=False)
    rotor = Rotor([el] * 4, disks=[Disk(2, m)])
    sup = [SpringSupport("a", 0, rigid=True), SpringSupport("b", 4, rigid=True),
           SpringSupport("dash", 2, 0.0, c_disk)]
    system = RotorSystem(rotor, supports=sup, unbalances=[Unbalance(2, 2e-5, 0.3)],
                         probes=[Probe("p45", 2, math.radians(45.0))], gravity=(0.0, 0.0))
    k = 48 * light.youngs_modulus * el.second_moment / length**3
    return system, k, m


def test_jeffcott_unbalance_response_closed_form():
    # X = m e W^2 exp(i phi) / (k - M W^2 + i c W), Y = -i X (circular forward orbit);
    # penalty supports (1e4 x shaft stiffness) and the light shaft give ~1e-4: tol 1e-3.
    c = 50.0
    system, k, m = _jeffcott_on_rigid_supports(c)
    speeds = np.linspace(20.0, 300.0, 15)
    res = unbalance_response(system, speeds)
    ref = 2e-5 * speeds**2 * np.exp(0.3j) / (k - m * speeds**2 + 1j * c * speeds)
    np.testing.assert_allclose(res.response[:, 2, 0], ref, rtol=1e-3)
    np.testing.assert_allclose(res.response[:, 2, 1], -1j * ref, rtol=1e-3)
    lag = np.mod(np.arctan2(c * speeds, k - m * speeds**2) - 0.3, 2 * np.pi)
    np.testing.assert_allclose(res.phase_lag[:, 2, 0], lag, atol=1e-3)
    probe = (ref - 1j * ref) * math.cos(math.radians(45.0))
    np.testing.assert_allclose(res.probe_response[:, 0], probe, rtol=1e-3)
    ds = res.to_dataset()
    assert ds["amplitude"].dims == ("speed", "node", "direction")
    assert ds["probe_amplitude"].attrs["units"] == "m"


def test_jeffcott_critical_speed_from_campbell():
    # Light damping: damped frequency sqrt(k/m - (c/2m)^2) ~ sqrt(k/m) constant with speed, so
    # the 1X crossing is found exactly by the interpolation; tolerance 1e-3 (penalty supports).
    system, k, m = _jeffcott_on_rigid_supports(1.0)
    camp = campbell_diagram(system, np.linspace(10.0, 400.0, 21), n_modes=2)
    crit = critical_speeds(camp)
    assert crit[0] == pytest.approx(math.sqrt(k / m), rel=1e-3)
    ds = camp.to_dataset()
    assert ds.attrs["uqrotor_schema"] == "modal/1"
    assert set(ds["whirl"].values.ravel()) == {"forward", "backward"}


def _short_coefficients(eps):
    """Dimensionless short-bearing K, B (closed_forms.md, Friswell et al. 2010 sec. 5.5)."""
    e2 = eps * eps
    pi2 = math.pi**2
    h0 = (pi2 * (1 - e2) + 16 * e2) ** -1.5
    s = math.sqrt(1 - e2)
    a = np.array([[4 * h0 * (pi2 * (2 - e2) + 16 * e2),
                   h0 * math.pi * (pi2 * (1 - e2) ** 2 - 16 * e2 * e2) / (eps * s)],
                  [-h0 * math.pi * (pi2 * (1 - e2) * (1 + 2 * e2) + 32 * e2 * (1 + e2))
                   / (eps * s),
                   4 * h0 * (pi2 * (1 + 2 * e2) + 32 * e2 * (1 + e2) / (1 - e2))]])
    b = np.array([[2 * math.pi * h0 * s * (pi2 * (1 + 2 * e2) - 16 * e2) / eps,
                   -8 * h0 * (pi2 * (1 + 2 * e2) - 16 * e2)],
                  [-8 * h0 * (pi2 * (1 + 2 * e2) - 16 * e2),
                   2 * math.pi * h0 * (pi2 * (1 - e2) ** 2 + 48 * e2) / (eps * s)]])
    return a, b


def _lund_threshold(load, radius, length, clearance, viscosity):
    """Speed where m w^2 c / W = K_eq / gamma^2 with eps(w) from the short-bearing quartic."""
    def g(w):
        eps = short_bearing_equilibrium(load, w, radius, length, clearance, viscosity)[0]
        k, b = _short_coefficients(eps)
        keq = (k[0, 0] * b[1, 1] + k[1, 1] * b[0, 0] - k[0, 1] * b[1, 0]
               - k[1, 0] * b[0, 1]) / (b[0, 0] + b[1, 1])
        gam2 = ((keq - k[0, 0]) * (keq - k[1, 1]) - k[0, 1] * k[1, 0]) \
            / (b[0, 0] * b[1, 1] - b[0, 1] * b[1, 0])
        return w * math.sqrt(clearance / STANDARD_GRAVITY) - math.sqrt(keq / gam2), \
            math.sqrt(gam2)
    w = brentq(lambda v: g(v)[0], 50.0, 5000.0, xtol=1e-10)
    return w, g(w)[1]


def test_rigid_rotor_threshold_equals_lund_criterion():
    # Rigid symmetric rotor (shaft 1000x stiffer than steel) on two identical short bearings.
    # The cylindrical mode is the single-mass problem of Lund's criterion (m = W/g per
    # bearing); the conical mode has a smaller effective mass and goes unstable later.
    # Coefficients in the model come from central differences of the closed-form force
    # (error ~1e-10), the reference from the closed-form coefficients: 2 % is the issue's
    # acceptance, the agreement is expected to ~1e-4 (brentq xtol and the shaft compliance).
    stiff = Material(youngs_modulus=2.1e14, density=7850.0, poisson_ratio=0.3)
    el = ShaftElement(0.1, 0.08, stiff)
    rotor = Rotor([el] * 4)
    brg = ShortBearing(0.05, 0.02, 50e-6, 0.02)
    system = RotorSystem(rotor, bearings=[BearingSupport("b0", 0, brg),
                                          BearingSupport("b4", 4, brg)])
    load = rotor.total_mass * STANDARD_GRAVITY / 2
    w_ref, gamma = _lund_threshold(load, 0.025, 0.02, 50e-6, 0.02)
    res = stability_threshold(system, np.linspace(0.3 * w_ref, 2.0 * w_ref, 12), n_modes=4)
    assert res.threshold_speed == pytest.approx(w_ref, rel=0.02)
    assert res.threshold_speed == pytest.approx(w_ref, rel=1e-3)
    assert res.whirl_frequency_ratio == pytest.approx(gamma, rel=1e-3)
    summary = res.summary()
    assert summary["threshold_speed_rpm"] == pytest.approx(w_ref * 30 / math.pi, rel=1e-3)


def test_stable_system_reports_no_threshold():
    system, _, _ = _jeffcott_on_rigid_supports(5.0)
    res = stability_threshold(system, np.linspace(10.0, 400.0, 5), n_modes=2)
    assert math.isnan(res.threshold_speed)
    assert res.message.startswith("stable over")


def test_datasets_follow_the_schema(tmp_path):
    from uqrotor.storage.netcdf import write_dataset
    from uqrotor.storage.schema import validate_dataset

    system, _, _ = _jeffcott_on_rigid_supports(5.0)
    speeds = np.linspace(10.0, 400.0, 5)
    camp = stability_threshold(system, speeds, n_modes=2).to_dataset()
    assert validate_dataset(camp) == "modal"
    unb = unbalance_response(system, speeds).to_dataset()
    assert validate_dataset(unb) == "unbalance"
    write_dataset(unb, tmp_path / "u.nc")
    write_dataset(camp, tmp_path / "c.nc")


class _LinearBearing:
    """Isotropic linear spring-damper following the bearing protocol (test double)."""

    radial_clearance = 1e-3

    def __init__(self, k, c=0.0):
        self.k, self.c = k, c

    def force(self, x, y, vx, vy, speed):
        return -self.k * x - self.c * vx, -self.k * y - self.c * vy

    def coefficients_at(self, x, y, speed):
        return self.k * np.eye(2), self.c * np.eye(2)

    def equilibrium(self, load, speed):
        from types import SimpleNamespace

        return SimpleNamespace(x=load[0] / self.k, y=load[1] / self.k)


def test_pedestal_modes_two_mass_chain():
    # Rigid rotor (mass M) on two identical linear bearings kb to pedestals (m_p, k_p each):
    # translational modes are those of the chain M -- 2 kb -- 2 m_p -- 2 k_p -- ground,
    # det([[2kb - M w^2, -2kb], [-2kb, 2kb + 2kp - 2 m_p w^2]]) = 0. Tolerance 1e-5 (shaft
    # compliance ~1e-7 of kb, conical modes excluded by comparing to the x-plane pair).
    from uqrotor.physics.rotor.supports import Pedestal

    stiff = Material(youngs_modulus=2.1e16, density=7850.0, poisson_ratio=0.3)
    rotor = Rotor([ShaftElement(0.1, 0.05, stiff)] * 4)
    kb, kp, mp = 2e6, 5e6, 3.0
    system = RotorSystem(rotor, bearings=[BearingSupport("a", 0, _LinearBearing(kb), "pa"),
                                          BearingSupport("b", 4, _LinearBearing(kb), "pb")],
                         pedestals=[Pedestal("pa", mp, kp), Pedestal("pb", mp, kp)])
    big_m = rotor.total_mass
    kmat = np.array([[2 * kb, -2 * kb], [-2 * kb, 2 * kb + 2 * kp]])
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(np.diag([big_m, 2 * mp]), kmat)).real)
    res = modal_analysis(system, 100.0, n_modes=12)
    got = res.eigenvalues.imag
    for w in np.sqrt(w2):
        assert np.min(np.abs(got - w)) < 1e-5 * w
