"""Kinetostatic equilibrium: load sharing, statically indeterminate beam, misalignment."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.errors import EquilibriumError, InvalidInputError
from uqrotor.physics.rotor.elements import Disk, ShaftElement
from uqrotor.physics.rotor.material import Material
from uqrotor.physics.rotor.rotor import Rotor, dof_index
from uqrotor.physics.rotor.short_bearing import ShortBearing
from uqrotor.physics.rotor.supports import BearingSupport, Pedestal, SpringSupport
from uqrotor.physics.system import STANDARD_GRAVITY, RotorSystem
from uqrotor.solvers.equilibrium import solve_equilibrium

STEEL = Material(youngs_modulus=2.1e11, density=7850.0, poisson_ratio=0.3)


def _jeffcott(pedestals=False, offset=(0.0, 0.0)):
    el = ShaftElement(0.35, 0.1, STEEL)
    rotor = Rotor([el] * 4, disks=[Disk.from_geometry(2, 0.5, 0.1, 7850.0)])
    brg = ShortBearing(0.1, 0.05, 90e-6, 0.02)
    peds = [Pedestal("p0", 20.0, 5e8, 1e4), Pedestal("p4", 20.0, 5e8, 1e4)] if pedestals else []
    bearings = [BearingSupport("b0", 0, brg, "p0" if pedestals else None, offset),
                BearingSupport("b4", 4, brg, "p4" if pedestals else None)]
    return RotorSystem(rotor, bearings=bearings, pedestals=peds)


def test_symmetric_rotor_shares_weight_equally():
    system = _jeffcott()
    eq = solve_equilibrium(system, 2 * math.pi * 50)
    weight = system.rotor.total_mass * STANDARD_GRAVITY
    # each film carries half of the weight; Newton tolerance 1e-10 -> 1e-8 relative
    np.testing.assert_allclose(eq.bearing_force[:, 1], weight / 2, rtol=1e-8)
    np.testing.assert_allclose(eq.bearing_force[:, 0], 0.0, atol=1e-7 * weight)
    np.testing.assert_allclose(eq.journal_position[0], eq.journal_position[1], rtol=1e-8)
    # the journal sits where the bearing's own closed-form equilibrium puts it
    ref = system.bearings[0].bearing.equilibrium((0.0, -weight / 2), 2 * math.pi * 50)
    assert eq.eccentricity_ratio[0] == pytest.approx(ref.eccentricity_ratio, rel=1e-8)
    assert eq.attitude_angle[0] == pytest.approx(ref.attitude_angle, rel=1e-6)
    assert eq.success and eq.iterations < 20
    ds = eq.to_dataset()
    assert ds["bearing_force"].attrs["units"] == "N"
    assert ds.attrs["uqrotor_schema"] == "static/1"
    from uqrotor.storage.schema import validate_dataset
    assert validate_dataset(ds) == "static"


def test_pedestals_carry_the_weight_and_sag():
    system = _jeffcott(pedestals=True)
    eq = solve_equilibrium(system, 2 * math.pi * 50)
    weight = (system.rotor.total_mass + 40.0) * STANDARD_GRAVITY
    jx, jy = system.pedestal_dofs("p0")
    # pedestal spring force balances half the total weight (rotor + pedestals)
    assert 5e8 * eq.displacement[jy] == pytest.approx(-weight / 2, rel=1e-8)


def _three_support_beam(n_el, offset_mid=(0.0, 0.0)):
    el = ShaftElement(1.0 / n_el, 0.05, STEEL, shear=False)
    rotor = Rotor([el] * (2 * n_el))
    sup = [SpringSupport("a", 0, rigid=True), SpringSupport("b", n_el, rigid=True,
                                                             offset=offset_mid),
           SpringSupport("c", 2 * n_el, rigid=True)]
    return RotorSystem(rotor, supports=sup)


def test_three_rigid_supports_against_beam_closed_form():
    # Continuous beam on three equally spaced supports under its own weight w per length,
    # spans L: end reactions 3/8 w L, middle 10/8 w L. The penalty supports (1e4 x shaft
    # diagonal stiffness) give a relative error ~1e-4: tolerance 1e-3.
    n_el = 8
    system = _three_support_beam(n_el)
    eq = solve_equilibrium(system, 100.0)
    ks = system.rigid_support_stiffness()
    q = eq.displacement
    w = STEEL.density * system.rotor.elements[0].area * STANDARD_GRAVITY
    react = [-ks * q[dof_index(i, "y")] for i in (0, n_el, 2 * n_el)]
    np.testing.assert_allclose(react, [3 / 8 * w, 10 / 8 * w, 3 / 8 * w], rtol=1e-3)


def test_three_support_beam_with_lifted_middle_support():
    # Middle support raised by a: extra middle reaction 6 E I a / L^3 (two-span beam,
    # 48 E I / (2L)^3 of a simply supported beam of length 2L), shared half by each end.
    n_el = 8
    a = 1e-4
    base = solve_equilibrium(_three_support_beam(n_el), 10.0)
    system = _three_support_beam(n_el, (0.0, a))
    eq = solve_equilibrium(system, 10.0)
    ks = system.rigid_support_stiffness()
    dq = eq.displacement - base.displacement
    ei = STEEL.youngs_modulus * system.rotor.elements[0].second_moment
    mid = ks * (a - dq[dof_index(n_el, "y")])
    assert mid == pytest.approx(6 * ei * a / 1.0**3, rel=2e-3)


def test_misaligned_bush_moves_journal():
    # With one bush raised by 20 um the statically determinate rotor just follows it:
    # journal positions relative to the bushes (and the film forces) stay the same.
    speed = 2 * math.pi * 50
    eq0 = solve_equilibrium(_jeffcott(), speed)
    eq1 = solve_equilibrium(_jeffcott(offset=(0.0, 20e-6)), speed)
    np.testing.assert_allclose(eq1.bearing_force, eq0.bearing_force, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(eq1.journal_position, eq0.journal_position, rtol=1e-5,
                               atol=1e-12)
    assert eq1.displacement[1] - eq0.displacement[1] == pytest.approx(20e-6, rel=1e-6)


def test_errors():
    system = _jeffcott()
    with pytest.raises(InvalidInputError, match="speed must be > 0"):
        solve_equilibrium(system, 0.0)
    with pytest.raises(EquilibriumError):
        solve_equilibrium(system, 2 * math.pi * 50, max_iterations=1, tol=1e-14)


def test_three_bearing_rotor_force_balance_and_pedestal_shift():
    # Paper 000 layout: rotor on two ball bearings (springs) and a journal bearing between
    # them (statically indeterminate). Force and moment balance of the whole rotor hold to
    # the Newton tolerance; raising the journal bearing's bush loads it more.
    el = ShaftElement(0.2, 0.03, STEEL)
    rotor = Rotor([el] * 10)
    brg = ShortBearing(0.05, 0.04, 0.3e-3, 0.04)
    speed = 2 * math.pi * 30

    def system(a_y):
        return RotorSystem(rotor, supports=[SpringSupport("ball_l", 0, 1e8),
                                            SpringSupport("ball_r", 10, 1e8)],
                           bearings=[BearingSupport("active", 3, brg, offset=(0.0, a_y))])

    loads = []
    for a_y in (0.0, 0.2e-3):
        s = system(a_y)
        eq = solve_equilibrium(s, speed)
        q = eq.displacement
        springs = [-1e8 * q[dof_index(n, "y")] for n in (0, 10)]
        weight = rotor.total_mass * STANDARD_GRAVITY
        assert sum(springs) + eq.bearing_force[0, 1] == pytest.approx(weight, rel=1e-8)
        z = rotor.node_positions
        moment = springs[1] * z[10] + eq.bearing_force[0, 1] * z[3]
        assert moment == pytest.approx(weight * z[10] / 2, rel=1e-8)
        assert abs(eq.bearing_force[0, 0] + sum(-1e8 * q[dof_index(n, "x")] for n in (0, 10))) \
            < 1e-8 * weight
        loads.append(eq.bearing_force[0, 1])
    assert loads[1] > loads[0]
