"""RotorSystem bookkeeping: DOFs, loads, attachments, probes; the short-bearing adapter."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.errors import InvalidInputError
from uqrotor.physics.rotor.elements import Disk, PointMass, ShaftElement
from uqrotor.physics.rotor.material import Material
from uqrotor.physics.rotor.rotor import Rotor, dof_index
from uqrotor.physics.rotor.short_bearing import ShortBearing
from uqrotor.physics.rotor.supports import (
    BearingSupport,
    Pedestal,
    Probe,
    SpringSupport,
    StaticLoad,
    Unbalance,
)
from uqrotor.physics.system import STANDARD_GRAVITY, RotorSystem

STEEL = Material(youngs_modulus=2.1e11, density=7850.0, poisson_ratio=0.3)
BRG = ShortBearing(0.05, 0.02, 50e-6, 0.02)


def _system():
    rotor = Rotor([ShaftElement(0.2, 0.05, STEEL)] * 3, disks=[Disk(1, 5.0, 0.02, 0.01)],
                  point_masses=[PointMass(2, 1.5)])
    return RotorSystem(
        rotor,
        bearings=[BearingSupport("a", 0, BRG, "pa", (1e-6, 2e-6)), BearingSupport("b", 3, BRG)],
        supports=[SpringSupport("s", 2, [1e6, 2e6], 10.0)],
        pedestals=[Pedestal("pa", 3.0, 1e8, 1e3)],
        unbalances=[Unbalance(1, 1e-4, math.pi / 2)],
        static_loads=[StaticLoad(2, (10.0, -20.0))],
        probes=[Probe("pa_x", 0, 0.0), Probe("abs", 0, math.pi / 2, relative_to_housing=False)])


def test_dofs_and_attachments():
    s = _system()
    assert s.n_dof == 4 * 4 + 2
    assert s.pedestal_dofs("pa") == (16, 17)
    att = s.bearing_attachments()
    assert att[0][1:] == (0, 1, 16, 17)
    assert att[1][1:] == (12, 13, -1, -1)
    np.testing.assert_allclose(s.bearing_offsets(), [[1e-6, 2e-6], [0.0, 0.0]])
    m = s.mass_matrix()
    assert m[16, 16] == 3.0 and m[17, 17] == 3.0
    k = s.stiffness_matrix()
    kr = s.rotor.stiffness_matrix()
    assert k[8, 8] - kr[8, 8] == pytest.approx(1e6) and k[9, 9] - kr[9, 9] == pytest.approx(2e6)
    assert k[16, 16] == 1e8


def test_gravity_and_static_force_totals():
    s = _system()
    f = s.gravity_force()
    total = (s.rotor.total_mass + 3.0) * STANDARD_GRAVITY
    assert f[1::4][:4].sum() + f[17] == pytest.approx(-total, rel=1e-12)
    assert np.abs(f[0::4]).max() == 0.0
    fs = s.static_force()
    assert fs[dof_index(2, "x")] == pytest.approx(10.0)
    assert fs[dof_index(2, "y")] - f[dof_index(2, "y")] == pytest.approx(-20.0)


def test_unbalance_shape_rotates_with_the_shaft():
    s = _system()
    f0 = s.unbalance_force_shape()
    w, theta = 100.0, 0.7
    fx, fy = (f0[[4, 5]] * np.exp(1j * theta) * w**2).real
    # m e w^2 along the shaft angle theta + phase (phase pi/2)
    assert fx == pytest.approx(1e-4 * w**2 * math.cos(theta + math.pi / 2), abs=1e-12)
    assert fy == pytest.approx(1e-4 * w**2 * math.sin(theta + math.pi / 2), abs=1e-12)


def test_bearing_forces_act_between_journal_and_housing():
    s = _system()
    q = np.zeros(s.n_dof)
    q[0], q[1] = 5e-6, -10e-6
    q[16], q[17] = 1e-6, -2e-6
    r, _ = s.bearing_relative_state(q)
    np.testing.assert_allclose(r[0], [5e-6 - 1e-6 - 1e-6, -10e-6 + 2e-6 - 2e-6])
    fb = s.bearing_force_vector(q, None, 300.0)
    ff = BRG.force(*r[0], 0.0, 0.0, 300.0)
    np.testing.assert_allclose(fb[[0, 1]], ff)
    np.testing.assert_allclose(fb[[16, 17]], -np.array(ff))
    kb, _ = s.bearing_matrices(q, 300.0)
    k2, _ = BRG.coefficients_at(*r[0], 300.0)
    np.testing.assert_allclose(kb[np.ix_([0, 1], [16, 17])], -k2)


def test_probe_vectors():
    s = _system()
    p = s.probe_vector(s.probes[0])
    assert p[0] == 1.0 and p[16] == -1.0 and p[1] == 0.0
    p2 = s.probe_vector(s.probes[1])
    assert p2[1] == pytest.approx(1.0) and p2[17] == 0.0


def test_system_validation():
    rotor = Rotor([ShaftElement(0.2, 0.05, STEEL)])
    with pytest.raises(InvalidInputError, match="node must be in"):
        RotorSystem(rotor, supports=[SpringSupport("s", 5, 1e6)])
    with pytest.raises(InvalidInputError, match="pedestal must be one of"):
        RotorSystem(rotor, bearings=[BearingSupport("a", 0, BRG, "nope")])
    with pytest.raises(InvalidInputError, match="bearing must follow the bearing protocol"):
        BearingSupport("a", 0, object())


@pytest.mark.parametrize("angle_deg", [-90.0, 0.0, 135.0])
def test_short_bearing_equilibrium_any_load_direction(angle_deg):
    # the film force at the returned position balances the load (closed form, bisection 1e-15)
    w = 800.0 * np.array([math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))])
    eq = BRG.equilibrium(w, 400.0)
    f = BRG.force(eq.x, eq.y, 0.0, 0.0, 400.0)
    np.testing.assert_allclose(np.array(f) + w, 0.0, atol=1e-9 * 800.0)
    assert 0 < eq.eccentricity_ratio < 1
