"""The half-sine residual bow and the shaft damping on a bow's rotation.

* the half-sine shape: zero at the outermost supports, 1 at mid-span, the overhangs the
  straight tangent lines (slope continuous, curvature nil there), slopes consistent with
  the values;
* its slow-roll reading is the shape at each probe, overhang probes included;
* a Jeffcott disk on a massless shaft with mass- and stiffness-proportional damping: the
  shaft damping acts on the deformation rate ``q' - q_bow'``, so
  ``X = k (1 + i Omega beta) b / (k - m Omega^2 + i Omega (c + beta k))`` (and not
  ``k b / (...)``, checked to differ);
* the transients carry the same damping term (the orbit settles on that response);
* ``[[bows]] shape = "half-sine"`` is a rig key.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from uqrotor.errors import ConfigError, InvalidInputError
from uqrotor.physics.loads import RotatingLoad
from uqrotor.physics.rotor.bow import BOW_SHAPES, Bow, bow_shape
from uqrotor.physics.rotor.elements import Disk, ShaftElement
from uqrotor.physics.rotor.material import Material
from uqrotor.physics.rotor.rig import parse_rig
from uqrotor.physics.rotor.rotor import Rotor
from uqrotor.physics.rotor.supports import Probe, SpringSupport
from uqrotor.physics.system import RotorSystem
from uqrotor.solvers.modal import unbalance_response
from uqrotor.solvers.transient import TransientModel

ROOT = Path(__file__).resolve().parents[2]
JEFFCOTT = ROOT / "data/rigs/pietkiewicz2017_jeffcott.toml"


def test_half_sine_shape_values_slopes_and_tangent_overhangs():
    assert "half-sine" in BOW_SHAPES
    z1, z2 = 0.1, 0.9
    z = np.array([0.0, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0, 1.2])
    s, ds = bow_shape("half-sine", z, (z1, z2))
    k = math.pi / 0.8
    inside = (z >= z1) & (z <= z2)
    np.testing.assert_allclose(s[inside], np.sin(k * (z[inside] - z1)), atol=1e-15)
    np.testing.assert_allclose(ds[inside], k * np.cos(k * (z[inside] - z1)), atol=1e-14)
    assert s[2] == pytest.approx(0.0, abs=1e-15) and s[4] == pytest.approx(1.0)
    # overhangs: the tangent lines at the supports (slope +-pi/span, straight)
    np.testing.assert_allclose(s[:2], k * (z[:2] - z1), rtol=1e-14)
    np.testing.assert_allclose(s[-2:], -k * (z[-2:] - z2), rtol=1e-14)
    np.testing.assert_allclose(ds[:2], k) and np.testing.assert_allclose(ds[-2:], -k)
    # slopes are the derivative of the values (central differences, overhangs and span)
    h = 1e-6
    for zz in (0.03, 0.1 + 1e-3, 0.37, 0.62, 0.9 - 1e-3, 1.1):
        sp, _ = bow_shape("half-sine", np.array([zz + h, zz - h]), (z1, z2))
        _, d0 = bow_shape("half-sine", np.array([zz]), (z1, z2))
        assert (sp[0] - sp[1]) / (2 * h) == pytest.approx(d0[0], rel=1e-6)
    # position: the same shape, normalised to 1 there
    s3, ds3 = bow_shape("half-sine", z, (z1, z2), position=0.3)
    np.testing.assert_allclose(s3, s / math.sin(k * 0.2), rtol=1e-14)
    np.testing.assert_allclose(ds3, ds / math.sin(k * 0.2), rtol=1e-14)
    # the half-sine is not the arc: the arc keeps curving over the overhangs
    sa, _ = bow_shape("arc", z, (z1, z2))
    assert sa[0] < s[0] - 0.05
    with pytest.raises(InvalidInputError, match="shape"):
        bow_shape("sine", z, (z1, z2))


def _overhung_rotor(alpha=0.0, beta=0.0):
    steel = Material(youngs_modulus=2.1e11, density=7850.0, poisson_ratio=0.3)
    rotor = Rotor([ShaftElement(0.1, 0.03, steel)] * 8, disks=[Disk(4, 8.0, 0.02, 0.01),
                                                                Disk(8, 3.0, 0.01, 0.005)],
                  rayleigh_alpha=alpha, rayleigh_beta=beta)
    return rotor


def test_half_sine_slow_roll_reads_the_shape_overhang_included():
    """Supports at z = 0.1 and 0.6 (nodes 1, 6): a probe on the span and two on the
    overhangs (node 0 and the overhung disk at node 8) read the half-sine and its tangent
    lines at slow roll, with or without shaft damping."""
    b = 25e-6 * np.exp(0.9j)
    for beta in (0.0, 3e-4):
        system = RotorSystem(
            _overhung_rotor(alpha=2.0, beta=beta),
            supports=[SpringSupport("a", 1, rigid=True), SpringSupport("b", 6, rigid=True)],
            probes=[Probe(f"p{n}", n, 0.0) for n in (0, 2, 3, 4, 8)], gravity=(0.0, 0.0),
            bows=[Bow("half-sine", abs(b), float(np.angle(b)))])
        res = unbalance_response(system, [1e-3])
        z = system.rotor.node_positions[[0, 2, 3, 4, 8]]
        k = math.pi / 0.5
        expect = np.where(z < 0.1, k * (z - 0.1), np.where(z > 0.6, -k * (z - 0.6),
                                                           np.sin(k * (z - 0.1))))
        np.testing.assert_allclose(res.probe_response[0], expect * b, rtol=1e-4, atol=1e-10)


def _jeffcott(beta):
    light = Material(youngs_modulus=2.1e11, density=1.0, poisson_ratio=0.3)
    el = ShaftElement(0.25, 0.02, light, shear=False, rotary_inertia=False, gyroscopic=False)
    rotor = Rotor([el] * 4, disks=[Disk(2, 5.0, 0.0, 0.0)], rayleigh_alpha=4.0,
                  rayleigh_beta=beta)
    return rotor, 48 * light.youngs_modulus * el.second_moment / 1.0 ** 3


@pytest.mark.parametrize("shape", ["half-sine", "arc"])
def test_bow_response_with_shaft_damping_is_the_jeffcott_closed_form(shape):
    """Massless shaft, disk m at mid-span on pinned supports, ``C = alpha M + beta K``: the
    shaft's massless DOFs condense exactly (``K`` and ``beta K`` alike), so the disk obeys
    ``m x'' + alpha m x' + k (x - b) + beta k (x' - b') = 0`` with ``b`` the bow at the
    disk, whatever the shape: ``X = k (1 + i Omega beta) b / (k - m Omega^2 + i Omega
    (alpha m + beta k))``."""
    beta = 1e-3  # s: shaft damping ratio ~ beta omega_n / 2 = 6 %
    rotor, k = _jeffcott(beta)
    m, c = 5.0, 4.0 * 5.0
    wn = math.sqrt(k / m)
    b = 30e-6 * np.exp(-0.4j)
    system = RotorSystem(rotor, supports=[SpringSupport("a", 0, rigid=True),
                                          SpringSupport("b", 4, rigid=True)],
                         probes=[Probe("x", 2, 0.0)], gravity=(0.0, 0.0),
                         bows=[Bow(shape, abs(b), float(np.angle(b)))])
    speeds = np.array([1e-3, 0.5, 0.9, 1.0, 1.1, 2.0, 4.0, 8.0]) * wn
    x = unbalance_response(system, speeds).probe_response[:, 0]
    den = k - m * speeds ** 2 + 1j * speeds * (c + beta * k)
    expected = k * (1 + 1j * speeds * beta) * b / den
    # the rigid supports are penalty springs (1e-4 of the shaft's stiffness; more at the
    # critical, as in test_rig_cause_keys)
    np.testing.assert_allclose(x, expected, rtol=3e-3)
    # the elastic force alone would be far off above the critical (|i Omega beta| ~ 1)
    elastic_only = k * b / den
    assert np.all(np.abs(x[-2:] - elastic_only[-2:]) > 0.3 * np.abs(expected[-2:]))
    # and the forcing splits so: f = (1 + i Omega beta) K_shaft Q_bow
    f0 = system.bow_force_shape()
    np.testing.assert_allclose(system.bow_damping_force_shape(), beta * f0)
    np.testing.assert_allclose(system.bow_force_shape(speed=7.0), (1 + 7j * beta) * f0)


def test_bow_damping_in_the_transients_settles_on_the_steady_response():
    """A half-sine bow on a damped steel rotor (``beta`` 2e-4 s): the transient's rotating
    loads (elastic + per-speed damping) settle on :func:`unbalance_response`, in the numba
    RK4 and HHT and the Python RK4 alike; without the damping loads they would not."""
    from uqrotor.physics.loads import SpeedProfile
    from uqrotor.solvers.rig_runs import default_time_step
    from uqrotor.solvers.transient import simulate_transient
    from uqrotor.solvers.transient.model import bow_rotating_loads

    steel = Material(youngs_modulus=2.1e11, density=7850.0, poisson_ratio=0.3)
    rotor = Rotor([ShaftElement(0.25, 0.02, steel)] * 4, disks=[Disk(2, 5.0, 0.01, 0.005)],
                  rayleigh_alpha=40.0, rayleigh_beta=2e-4)
    system = RotorSystem(rotor, supports=[SpringSupport("a", 0, 5e6, 0.0),
                                          SpringSupport("b", 4, 5e6, 0.0)],
                         gravity=(0.0, 0.0), bows=[Bow("half-sine", 20e-6, 0.4)])
    speed = 110.0  # rad/s, near the first critical (~120 rad/s): the damping term matters
    steady = unbalance_response(system, [speed]).response[0, 2, 0]
    loads = bow_rotating_loads(system)
    assert any(r.magnitude_per_speed > 0 for r in loads)
    model = TransientModel.from_system(system)
    undamped = model.with_loads(rotating_loads=[r for r in loads if r.magnitude_per_speed == 0])
    t_end = 0.7  # 14 time constants 2 / alpha of the free motion
    for integrator, method in (("rk4", "numba"), ("hht", "numba"), ("rk4", "python")):
        dt = default_time_step(model, speed, integrator)
        fits = []
        for mod in (model, undamped) if method == "numba" and integrator == "rk4" else (model,):
            res = simulate_transient(mod, SpeedProfile.constant(speed), t_end, dt,
                                     save_every=4, integrator=integrator, method=method)
            assert res.status == 0, res.message
            ds = res.to_dataset()
            x = ds["displacement"].sel(node=2, direction="x").values
            t = ds["time"].values
            last = t > t_end - 2 * math.pi / speed * 3
            theta = speed * t[last]
            fit = np.linalg.lstsq(np.column_stack([np.cos(theta), -np.sin(theta)]), x[last],
                                  rcond=None)[0]
            fits.append(complex(fit[0], fit[1]))
        assert fits[0] == pytest.approx(steady, rel=2e-3), (integrator, method)
        if len(fits) > 1:
            assert abs(fits[1] - steady) > 2e-2 * abs(steady)


def test_rotating_load_per_speed_magnitude():
    r = RotatingLoad(0, 1, 2.0, 0.5, 0.3, magnitude_per_speed=0.25)
    assert r.base_magnitude(10.0) == pytest.approx(2.0 + 2.5 + 50.0)
    with pytest.raises(InvalidInputError, match="magnitude_per_speed"):
        RotatingLoad(0, 1, magnitude_per_speed=-1.0)


def test_half_sine_rig_key():
    doc = tomllib.loads(JEFFCOTT.read_text())
    doc["bows"] = [{"shape": "half-sine", "amplitude": 2e-5, "angle_deg": 30.0}]
    s = parse_rig(doc).system
    q = s.bow_displacement_shape()
    z = s.rotor.node_positions
    z1, z2 = s.support_positions()
    e = 2e-5 * np.exp(1j * math.radians(30.0))
    for i in range(len(z)):
        if z1 <= z[i] <= z2:
            assert q[4 * i] == pytest.approx(e * math.sin(math.pi * (z[i] - z1) / (z2 - z1)),
                                             abs=1e-15)
    i = int(np.argmin(abs(z - 0.5 * (z1 + z2))))
    assert abs(q[4 * i]) == pytest.approx(2e-5, rel=1e-3)
    doc["bows"] = [{"shape": "halfsine", "amplitude": 1e-5}]
    with pytest.raises(ConfigError, match="half-sine"):
        parse_rig(doc)
