"""Implicit HHT-alpha / Newmark integrator (numba path) against closed forms and RK4."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.errors import InvalidInputError
from uqrotor.physics.loads import SpeedProfile, Unbalance
from uqrotor.solvers.transient import (
    ShortBearing,
    TransientModel,
    rigid_rotor,
    simulate_transient,
)

BEARING = ShortBearing(0.025, 0.02, 50e-6, 0.02)


def test_newmark_conserves_energy_of_an_undamped_gyroscopic_system():
    """Average acceleration = trapezoidal rule on a linear system: it conserves quadratic
    invariants, so E = (v'Mv + q'Kq)/2 is kept to round-off even at 10 steps per period."""
    M = np.array([[2.0, 0.3], [0.3, 1.0]])
    K = np.array([[4.0e4, -1.0e4], [-1.0e4, 2.5e4]])
    G = 2.0 * np.array([[0.0, 1.0], [-1.0, 0.0]])
    model = TransientModel.from_matrices(M, K, None, G)
    q0, v0 = np.array([1e-3, -5e-4]), np.array([0.0, 0.02])
    res = simulate_transient(model, 50.0, 2.0, 2e-3, initial_state=(q0, v0),
                             integrator="hht", newton_tolerance=1e-15)
    assert res.success and res.integrator == "hht(alpha=0)"
    q, v = res.displacement, res.velocity
    e = 0.5 * (np.einsum("ti,ij,tj->t", v, M, v) + np.einsum("ti,ij,tj->t", q, K, q))
    assert np.max(np.abs(e / e[0] - 1.0)) < 1e-10
    # linear problem: Newton converges in one update (the second iteration checks it)
    assert res.newton_iterations["max"] == 2


def test_hht_is_second_order_on_the_nonlinear_rotor():
    model = rigid_rotor(171.66, BEARING, polar_inertia=0.3).with_loads(
        unbalances=[Unbalance(1e-3, 0.02, 0.3, 0, 1)])
    eq = model.static_equilibrium(1000.0).displacement
    state = (eq + np.array([2e-6, -1e-6, 1e-6, 2e-6]), np.zeros(4))
    profile = SpeedProfile.run_up(1000.0, 1100.0, 1000.0)
    ref = simulate_transient(model, profile, 0.04, 2.5e-6, initial_state=state,
                             save_every=10 ** 6)  # RK4 reference, error ~1e-16 m
    err = []
    for dt in (4e-5, 2e-5, 1e-5):
        r = simulate_transient(model, profile, 0.04, dt, initial_state=state,
                               save_every=10 ** 6, integrator="hht")
        assert r.success and r.newton_iterations["max"] <= 3
        err.append(np.max(np.abs(r.displacement[-1] - ref.displacement[-1])))
    orders = np.log2(np.array(err[:-1]) / np.array(err[1:]))
    assert np.all((orders > 1.8) & (orders < 2.2)), orders


def test_hht_damps_a_stiff_mode_at_steps_where_rk4_is_unstable():
    """A journal (lightly coupled to a stiff 'FE' mode) at w_stiff dt = 20: RK4 blows up
    (status 4), HHT with alpha = -0.1 stays bounded, damps the stiff mode and follows the
    slow (film) motion of a fine-step RK4 run."""
    k_stiff = 1e11
    m = 85.83
    M = np.diag([m, m, 1.0, 1.0])
    K = np.zeros((4, 4))
    for d in range(2):  # journal DOF d tied to a 1 kg DOF 2 + d with a stiff spring
        idx = [d, 2 + d]
        K[np.ix_(idx, idx)] = k_stiff * np.array([[1.0, -1.0], [-1.0, 1.0]])
    f = np.array([0.0, -(m + 1.0) * 9.80665, 0.0, 0.0])
    model = TransientModel.from_matrices(M, K, static_force=f, bearings=[(BEARING, 0, 1)])
    w_stiff = math.sqrt(k_stiff * (1 + 1 / m))
    dt = 20.0 / w_stiff
    speed = 900.0
    eq = model.static_equilibrium(speed).displacement
    # slow film motion (both DOFs by 2 um) plus a 1 nm stretch that excites the stiff mode
    state = (eq + np.array([2e-6, 0.0, 2e-6 + 1e-9, 0.0]), np.zeros(4))
    t_end = 400 * dt
    rk4 = simulate_transient(model, speed, t_end, dt, initial_state=state)
    assert rk4.status == 4
    hht = simulate_transient(model, speed, t_end, dt, initial_state=state, integrator="hht",
                             hht_alpha=-0.1)
    fine = simulate_transient(model, speed, t_end, 0.2 / w_stiff, initial_state=state,
                              save_every=100)
    assert hht.success
    # the slow journal motion: HHT's O(dt^2) error on the film dynamics (w_film dt ~ 1e-2)
    # is far below 1 % of the perturbation; the stiff mode (amplitude ~ 2e-6 * 1/m) is gone
    scale = 2e-6
    np.testing.assert_allclose(hht.displacement[-1, :2], fine.displacement[-1, :2],
                               atol=0.01 * scale)
    # HHT's spectral radius at w dt -> inf is (1 + alpha) / (1 - alpha) = 0.82: the stiff
    # oscillation (second differences of the stretch) falls by > 1e-10 in 400 steps
    stretch = hht.displacement[:, 2] - hht.displacement[:, 0]
    wiggle = np.abs(np.diff(stretch, 2))
    assert wiggle[:5].max() > 1e-10
    assert wiggle[-50:].max() < 1e-6 * wiggle[:5].max()


def test_newton_failure_is_a_status_not_a_crash():
    model = rigid_rotor(171.66, BEARING)
    eq = model.static_equilibrium(900.0).displacement
    state = (eq + np.array([1e-5, 0.0, 1e-5, 0.0]), np.zeros(4))
    res = simulate_transient(model, 900.0, 0.01, 1e-4, integrator="hht", max_newton=1,
                             initial_state=state)
    assert res.status == 1 and not res.success and "newton_failure" in res.events
    assert "did not converge" in res.message
    with pytest.raises(InvalidInputError, match=r"hht_alpha must lie in \[-0.333333, 0\]"):
        simulate_transient(model, 900.0, 0.01, 1e-4, integrator="hht", hht_alpha=0.5)


def test_python_hht_matches_numba_hht():
    """Python path (modified Newton, Jacobian from coefficients_at) vs numba (full Newton):
    both converge to max |dq| <= 1e-9 c per step, so states agree far below that."""
    model = rigid_rotor(171.66, BEARING, polar_inertia=0.3).with_loads(
        unbalances=[Unbalance(1e-3, 0.02, 0.3, 0, 1)])
    eq = model.static_equilibrium(1000.0).displacement
    state = (eq + np.array([2e-6, -1e-6, 1e-6, 2e-6]), np.zeros(4))
    a = simulate_transient(model, 1000.0, 0.02, 2e-5, initial_state=state, integrator="hht",
                           hht_alpha=-0.05)
    b = simulate_transient(model, 1000.0, 0.02, 2e-5, initial_state=state, integrator="hht",
                           hht_alpha=-0.05, method="python")
    assert a.method == "numba" and b.method == "python" and b.success
    assert np.max(np.abs(a.displacement - b.displacement)) < 5e-14  # = 1e-9 c, in m
    # stored film forces: python keeps the last Newton evaluation (state within 5e-14 m)
    np.testing.assert_allclose(a.bearing_force, b.bearing_force, rtol=1e-6)
