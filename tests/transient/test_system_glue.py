"""TransientModel.from_system: FE rotor, pedestal housing DOFs, bush offsets, unbalances."""

from __future__ import annotations

import numpy as np
import pytest

from uqrotor.solvers.transient import ShortBearing, TransientModel, simulate_transient

system_mod = pytest.importorskip("uqrotor.physics.system")
supports = pytest.importorskip("uqrotor.physics.rotor.supports")
rotor_mod = pytest.importorskip("uqrotor.physics.rotor.rotor")
elements = pytest.importorskip("uqrotor.physics.rotor.elements")
material = pytest.importorskip("uqrotor.physics.rotor.material")


@pytest.fixture(scope="module")
def system():
    steel = material.Material(2.1e11, 7850.0, poisson_ratio=0.3)
    rotor = rotor_mod.Rotor([elements.ShaftElement(0.25, 0.05, steel)] * 4)
    brg = ShortBearing(0.025, 0.02, 50e-6, 0.02)
    return system_mod.RotorSystem(
        rotor,
        bearings=[supports.BearingSupport("de", 0, brg),
                  supports.BearingSupport("nde", 4, brg, pedestal="p", offset=(0.0, 5e-6))],
        pedestals=[supports.Pedestal("p", 20.0, 5e7, 2e3)],
        unbalances=[supports.Unbalance(2, 1e-4, 0.5)])


def test_from_system_matches_the_systems_own_bearing_forces(system):
    model = TransientModel.from_system(system)
    assert model.n_dof == system.n_dof
    assert model.bearings[1].housing_dof_x == system.pedestal_dofs("p")[0]
    speed = 600.0
    state = model.static_equilibrium(speed)
    q = state.displacement
    # the film forces of both descriptions agree at any state (relative state convention,
    # offsets, housing DOFs)
    qd = np.linspace(-1e-4, 1e-4, model.n_dof)
    np.testing.assert_allclose(model.bearing_forces(q, qd, speed),
                               system.bearing_forces(q, qd, speed), rtol=1e-12)
    # static balance of the whole system: the film forces carry the weight
    fb = model.bearing_forces(q, np.zeros(model.n_dof), speed)
    # the pedestal is held by its spring, so the films carry the rotor weight only
    rotor_w = -sum(system.gravity_force()[4 * i + 1] for i in range(5))
    assert fb[:, 1].sum() == pytest.approx(rotor_w, rel=1e-6)


def test_from_system_transient_runs_both_paths(system):
    model = TransientModel.from_system(system)
    lam = np.sqrt(np.max(np.abs(np.linalg.eigvals(model.mass_inverse @ model.stiffness))))
    dt = 1.0 / lam  # omega_max dt = 1 < 2.8 (RK4 stability on the imaginary axis)
    a = simulate_transient(model, 600.0, 200 * dt, dt, save_every=20)
    b = simulate_transient(model, 600.0, 200 * dt, dt, save_every=20, method="python")
    assert a.success and b.success and a.method == "numba"
    np.testing.assert_allclose(a.displacement, b.displacement, rtol=0,
                               atol=1e-10 * np.max(np.abs(a.displacement)))
    ds = a.to_dataset()
    assert list(ds["node"].values) == [0, 1, 2, 3, 4]
    assert list(ds["bearing"].values) == ["de", "nde"]


def test_from_system_hht_takes_large_steps():
    """A 16-element mesh's highest mode limits RK4 to w_max dt < 2.8; HHT (alpha = -0.05)
    at dt = 4e-5 s (w_max dt = 12, but >= 20 steps per period of the film and first
    bending modes) follows the fine RK4 journal response within 2 % of its motion."""
    steel = material.Material(2.1e11, 7850.0, poisson_ratio=0.3)
    rotor = rotor_mod.Rotor([elements.ShaftElement(1.0 / 16, 0.05, steel)] * 16)
    brg = ShortBearing(0.025, 0.02, 50e-6, 0.02)
    fine_system = system_mod.RotorSystem(
        rotor, bearings=[supports.BearingSupport("de", 0, brg),
                         supports.BearingSupport("nde", 16, brg)],
        unbalances=[supports.Unbalance(8, 1e-4, 0.5)])
    model = TransientModel.from_system(fine_system)
    lam = np.sqrt(np.max(np.abs(np.linalg.eigvals(model.mass_inverse @ model.stiffness))))
    t_end = 5e-3
    fine = simulate_transient(model, 600.0, t_end, 1.0 / lam, save_every=10 ** 6)
    big = simulate_transient(model, 600.0, t_end, 4e-5, save_every=10 ** 6,
                             integrator="hht", hht_alpha=-0.05)
    assert lam * 4e-5 > 10.0  # RK4 (stable for w dt < 2.8) would blow up at this step
    assert big.success and big.n_steps * 10 < fine.n_steps
    jx = [0, 1, 64, 65]  # journal DOFs of nodes 0 and 16
    scale = np.max(np.abs(fine.displacement[-1, jx] - fine.displacement[0, jx]))
    np.testing.assert_allclose(big.displacement[-1, jx], fine.displacement[-1, jx],
                               atol=0.02 * scale)
