"""TimeStepper state machine, model builders and dataset edge cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.errors import InvalidInputError
from uqrotor.solvers.stepper import RK4Stepper
from uqrotor.solvers.transient import (
    ShortBearing,
    TransientModel,
    jeffcott_rotor,
    rigid_rotor,
    simulate_transient,
)

BEARING = ShortBearing(0.025, 0.02, 50e-6, 0.02)


def test_stepper_state_machine_and_counts():
    # y' = -y, exact exp(-t); RK4 with h = 0.1: error per step ~ h^5/120
    s = RK4Stepper(lambda t, y: -y, 0.0, [1.0], 1.05, 0.1)
    while s.step() is None:
        pass
    assert s.status == "finished" and s.n_steps == 11 and s.nfev == 44
    assert s.t == pytest.approx(1.05)  # last step shortened to land on t_bound
    assert s.y[0] == pytest.approx(math.exp(-1.05), rel=1e-6)
    with pytest.raises(RuntimeError, match="not running"):
        s.step()


def test_stepper_event_and_nonfinite_state():
    s = RK4Stepper(lambda t, y: np.ones(1), 0.0, [0.0], 10.0, 0.1,
                   events=(lambda t, y: (2, "hit") if y[0] >= 0.5 else None,))
    while s.step() is None:
        pass
    assert s.status == "failed" and s.event_code == 2 and s.message == "hit"
    assert s.event_time == pytest.approx(0.5)
    s = RK4Stepper(lambda t, y: y * np.inf, 0.0, [1.0], 1.0, 0.1)
    s.step()
    assert s.status == "failed" and s.event_code == 4
    with pytest.raises(InvalidInputError, match="t_bound must be > t0"):
        RK4Stepper(lambda t, y: y, 1.0, [1.0], 0.5, 0.1)


def test_rigid_rotor_matrices():
    m, span, ip = 40.0, 0.8, 0.3
    model = rigid_rotor(m, BEARING, span=span, polar_inertia=ip)
    np.testing.assert_allclose(model.mass, np.diag([m / 2] * 4), atol=1e-12)
    G = model.gyroscopic
    np.testing.assert_allclose(G, -G.T)
    # free spinning rotor: the tilt axis nutates FORWARD (rotation sense, x -> y) at
    # I_p omega / I_t (Euler's equations with the spin angular momentum I_p omega e_axis)
    free = TransientModel.from_matrices(model.mass, np.zeros((4, 4)), None, G)
    omega = 200.0
    it = m * span ** 2 / 4
    nutation = ip * omega / it
    tilt_rate = np.array([-1e-3, 0.0, 1e-3, 0.0])  # journals move apart in x: tilt_x' > 0
    res = simulate_transient(free, omega, 2 * 2 * np.pi / nutation, 2e-4,
                             initial_state=(np.zeros(4), tilt_rate))
    v = res.velocity
    tx_dot = (v[:, 2] - v[:, 0]) / span
    ty_dot = (v[:, 3] - v[:, 1]) / span
    angle = np.unwrap(np.arctan2(ty_dot, tx_dot))
    rate = np.polyfit(res.time, angle, 1)[0]
    # RK4 at nutation * dt = 0.001: frequency error ~1e-13; fit over two periods exact
    assert rate == pytest.approx(nutation, rel=1e-6)
    np.testing.assert_allclose(model.static_force, [0, -m * 9.80665 / 2] * 2)
    # a non-default transverse inertia couples the two journals
    m2 = rigid_rotor(m, BEARING, span=span, transverse_inertia=1.0).mass
    assert m2[0, 2] == pytest.approx(m / 4 - 1.0 / span ** 2)


def test_jeffcott_static_deflection_on_pinned_journals():
    md, k = 185.0, 1.8e7
    model = jeffcott_rotor(md, k, BEARING, journal_mass=10.0)
    # journals held at 0: disk deflection = m_d g / k (the disk row of K is k)
    K = model.stiffness
    free = [0, 1]
    q = np.linalg.solve(K[np.ix_(free, free)], model.static_force[free])
    assert q[1] == pytest.approx(-md * 9.80665 / k, rel=1e-12)
    # and the journals carry half the disk weight each, plus their own
    reaction = -(K[np.ix_([3, 5], free)] @ q) + model.static_force[[3, 5]]
    np.testing.assert_allclose(reaction, -(md / 2 + 10.0) * 9.80665)


def test_dataset_of_a_model_without_bearings_or_random_loads():
    model = TransientModel.from_matrices(np.eye(2), np.eye(2) * 100.0,
                                         nodes=[("mass", 0, 1)])
    res = simulate_transient(model, 0.0, 0.1, 1e-3,
                             initial_state=(np.array([1e-3, 0.0]), np.zeros(2)))
    ds = res.to_dataset()
    assert ds.sizes["bearing"] == 0 and "random_load_factor" not in ds
    # x(t) = 1e-3 cos(10 t): RK4 with w h = 0.01, error ~1e-11
    np.testing.assert_allclose(ds["displacement"].sel(node="mass", direction="x"),
                               1e-3 * np.cos(10.0 * res.time), atol=1e-11)
