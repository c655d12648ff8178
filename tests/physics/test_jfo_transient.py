"""Transient mass-conserving film (film-content memory): kernels.jfo transient solve,
ReynoldsProblem.solve_transient, JournalBearing(film_memory=True) and its RK4 path.

Checks: an independent NumPy flux balance with the backward-Euler time term; the dt -> inf
limit and a steady state that stays steady; global mass balance over a prescribed whirl
(supply = side leakage + change of film content, to solver tolerance); the slow-motion
limit (the quasi-steady force, error O(Omega / omega)); first-order time-step convergence
of the force on a 0.9X whirl orbit; the RK4 film path against the quasi-steady path in a
full film; input errors. See docs/design/jfo.md, "Transient film".
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.errors import InvalidInputError
from uqrotor.physics.bearing import BearingGeometry, JournalBearing, SupplyHole
from uqrotor.physics.bearing.grid import parse_grid
from uqrotor.physics.bearing.reynolds import ReynoldsProblem
from uqrotor.solvers.transient import rigid_rotor, simulate_transient

# paper 001 bearing (D 38 mm, L 20 mm, c 40.5 um, 28.3 mPa s, one 5 mm bore at 180 deg in
# uqrotor's frame, gauge supply 25 kPa, cavitation -2 kPa) at 140 Hz, coarse 60x11 grid
C = 40.5e-6
GEOM = BearingGeometry(diameter=0.038, length=0.020, radial_clearance=C,
                       supply_holes=(SupplyHole(diameter=5e-3, angle_deg=180.0),),
                       supply_pressure=25e3, cavitation_pressure=-2e3)
MU = 0.0283
OMEGA = 2 * math.pi * 140.0


def problem(tol=1e-8, grid="60x11"):
    return ReynoldsProblem(GEOM, parse_grid(grid), MU, cavitation="jfo", tolerance=tol)


def orbit(t, ratio, radius=0.3, centre=(0.0, -0.4)):
    """Circular forward whirl of ``radius c`` about ``centre c`` at ``ratio`` x the speed:
    journal ``(x, y, vx, vy)`` [m, m/s] at time ``t`` [s]."""
    nu = ratio * OMEGA
    x = C * (centre[0] + radius * math.cos(nu * t))
    y = C * (centre[1] + radius * math.sin(nu * t))
    return x, y, -C * radius * nu * math.sin(nu * t), C * radius * nu * math.cos(nu * t)


def run_orbit(prob, ratio, n_per_period, *, periods=1.0, secant=False):
    """Backward-Euler film along the prescribed orbit from the quasi-steady film at t = 0.

    Returns the forces after each step (n, 2) [N], the time-integrated supply inflow minus
    side leakage [m^3], the change of the film content [m^3] and the step [s]. ``secant``:
    the journal velocity in the time term is ``(q - q_old) / dt`` (the conservative form).
    """
    dt = 2 * math.pi / (ratio * OMEGA) / n_per_period
    x, y, vx, vy = orbit(0.0, ratio)
    s = prob.solve(x, y, vx, vy, OMEGA)
    th, h = s.film_fraction.copy(), prob.film_thickness(x, y)
    content0 = prob.film_content(th, x, y)
    forces, net_in = [], 0.0
    for k in range(1, int(round(n_per_period * periods)) + 1):
        xo, yo = x, y
        x, y, vx, vy = orbit(k * dt, ratio)
        if secant:
            vx, vy = (x - xo) / dt, (y - yo) / dt
        s = prob.solve_transient(x, y, vx, vy, OMEGA, film_fraction_old=th,
                                 film_thickness_old=h, tau=dt)
        fl = prob.transient_flows(s, x, y, vx, vy, OMEGA, film_fraction_old=th,
                                  film_thickness_old=h, tau=dt)
        net_in += dt * (fl["supply_inflow"] - fl["side_flow"])
        th, h = s.film_fraction.copy(), prob.film_thickness(x, y)
        forces.append(s.force.copy())
    return np.array(forces), net_in, prob.film_content(th, x, y) - content0, dt


def numpy_transient_imbalance(prob, p, theta, x, y, vx, vy, theta_old, h_old, tau):
    """Net inflow [m^3/s] of every free control volume, written independently of the kernel
    (docs/design/jfo.md): Couette ``U/2 h_face theta_upwind``, Poiseuille
    ``-h^3/(12 mu) dp/ds`` with the face viscosity the nodal mean, and the time term
    ``theta dh/dt + h_old (theta - theta_old) / tau`` per unit area."""
    g = prob.geometry
    m, n = p.shape
    r, dth, dz = g.radius, 2 * math.pi / m, g.length / (n - 1)
    th = prob.theta
    h_e = (g.radial_clearance - x * np.cos(th + dth / 2) - y * np.sin(th + dth / 2))[:, None]
    h_n = (g.radial_clearance - x * np.cos(th) - y * np.sin(th))[:, None] * np.ones((1, n - 1))
    mu = prob.viscosity
    mu_e = 0.5 * (mu + np.roll(mu, -1, 0))
    mu_n = 0.5 * (mu[:, 1:] + mu[:, :-1])
    qe = (OMEGA * r / 2 * h_e * theta
          - h_e**3 / (12 * mu_e) * (np.roll(p, -1, 0) - p) / (r * dth)) * dz
    qn = -h_n**3 / (12 * mu_n) * (p[:, 1:] - p[:, :-1]) / dz * r * dth
    dhdt = (-vx * np.cos(th) - vy * np.sin(th))[:, None]
    inflow = np.roll(qe, 1, 0) - qe
    inflow[:, :-1] -= qn
    inflow[:, 1:] += qn
    inflow -= (theta * dhdt + h_old * (theta - theta_old) / tau) * r * dth * dz
    free = ~prob.boundary.fixed.astype(bool)
    return inflow[free], np.max(np.abs(qe))


def test_transient_discretisation_against_numpy_flux_balance():
    prob = problem(tol=1e-10)
    x0, y0, *_ = orbit(0.0, 0.9)
    s0 = prob.solve(x0, y0, 0.0, 0.0, OMEGA)
    th0, h0 = s0.film_fraction.copy(), prob.film_thickness(x0, y0)
    dt = 2 * math.pi / (0.9 * OMEGA) / 40
    x, y, vx, vy = orbit(dt, 0.9)
    s = prob.solve_transient(x, y, vx, vy, OMEGA, film_fraction_old=th0, film_thickness_old=h0,
                             tau=dt)
    assert s.converged and s.film_fraction.min() < 0.5  # a cavitated zone that moves
    imb, q_scale = numpy_transient_imbalance(prob, s.pressure, s.film_fraction, x, y, vx, vy,
                                             th0, h0, dt)
    # solver tolerance 1e-10 on the mass residual: every cell balances to ~1e-9 of the
    # Couette flow through a cell (the quasi-steady test reaches 2-3e-9 at 1e-10)
    assert np.max(np.abs(imb)) < 2e-8 * q_scale
    # the memory matters: the quasi-steady film at the same state differs by > 5 % of F
    q = prob.solve(x, y, vx, vy, OMEGA)
    assert np.hypot(*(q.force - s.force)) > 0.05 * np.hypot(*s.force)


def test_infinite_step_and_steady_state_reproduce_the_steady_solution():
    prob = problem(tol=1e-9)
    x, y, *_ = orbit(0.0, 0.9)
    s = prob.solve(x, y, 0.0, 0.0, OMEGA)
    th, h = s.film_fraction.copy(), prob.film_thickness(x, y)
    # dt -> inf from an unrelated old film (full): the time term vanishes like 1/dt; at
    # dt = 1e3 s (h_old/dt 2.4e-7 of the Couette coefficient |omega| h/(2 dphi)) the force
    # moved by 5e-6 of itself (the starved film amplifies), so 1e5 s must be within 1e-6
    far = prob.solve_transient(x, y, 0.0, 0.0, OMEGA, film_fraction_old=np.ones_like(th),
                               film_thickness_old=h, tau=1e5)
    assert np.allclose(far.force, s.force, rtol=0, atol=1e-6 * np.hypot(*s.force))
    # a steady state stays steady: 20 backward-Euler steps of 1e-4 s at the same state
    for _ in range(20):
        st = prob.solve_transient(x, y, 0.0, 0.0, OMEGA, film_fraction_old=th,
                                  film_thickness_old=h, tau=1e-4)
        th = st.film_fraction.copy()
    # solver tolerance 1e-9: force and content within 1e-6
    assert np.allclose(st.force, s.force, rtol=0, atol=1e-6 * np.hypot(*s.force))
    assert np.max(np.abs(st.film_fraction - s.film_fraction)) < 1e-6


def test_global_mass_balance_over_a_whirl_transient():
    # 0.9X whirl, one period in 40 steps; the conservative (secant-velocity) form: the
    # time-integrated supply inflow minus side leakage equals the change of the film
    # content to solver tolerance (1e-8 per solve: observed 2e-10 of the supply volume)
    f, net_in, d_content, _ = run_orbit(problem(), 0.9, 40, secant=True)
    assert abs(net_in - d_content) < 1e-7 * abs(net_in)
    # with the journal velocity (the default split) the balance holds to O(dt): 4 % at
    # T/40, i.e. the backward-rectangle quadrature of dh/dt over a step
    _, net_v, d_v, _ = run_orbit(problem(), 0.9, 40, secant=False)
    assert 1e-3 < abs(net_v - d_v) / abs(net_v) < 0.1


def test_slow_motion_reproduces_the_quasi_steady_force():
    # the quasi-steady squeeze drops h dtheta/dt = O(Omega): the transient and quasi-steady
    # forces differ by O(Omega/omega) of the force (measured: 1.9 x ratio); at 0.9X by 65 %
    diffs = {}
    for ratio in (0.01, 0.02, 0.9):
        prob = problem()
        f, *_, dt = run_orbit(prob, ratio, 100)
        fq = np.array([prob.solve(*orbit(k * dt, ratio), OMEGA).force
                       for k in range(1, 101)])
        diffs[ratio] = np.max(np.hypot(*(f - fq).T)) / np.max(np.hypot(*fq.T))
    assert diffs[0.01] < 0.03
    assert 1.6 < diffs[0.02] / diffs[0.01] < 2.4  # linear in Omega
    assert diffs[0.9] > 0.3


def test_time_step_convergence_first_order_on_a_whirl_orbit():
    # backward Euler in the content: first order. RMS over the period of the force error
    # against dt = T/640, on T/40, T/80, T/160 (measured ratios 1.88, 2.01, 1.94, 60x11)
    ref, *_ = run_orbit(problem(), 0.9, 640)
    errors = []
    for n in (40, 80, 160):
        f, *_ = run_orbit(problem(), 0.9, n)
        fr = ref[640 // n - 1::640 // n]
        errors.append(np.sqrt(np.mean(np.sum((f - fr) ** 2, axis=1))))
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    # the reference carries its own O(T/640) error, which lowers the last ratio a little
    assert all(1.6 < r < 2.5 for r in ratios), ratios
    assert errors[1] < 0.08 * np.sqrt(np.mean(np.sum(ref ** 2, axis=1)))


def film_bearings(film_memory, **kw):
    g = BearingGeometry(**{**dict(diameter=0.038, length=0.020, radial_clearance=C,
                                  supply_holes=(SupplyHole(diameter=5e-3, angle_deg=180.0),),
                                  supply_pressure=25e3, cavitation_pressure=-2e3), **kw})
    return tuple(JournalBearing(g, MU, cavitation="jfo", grid="60x11", force_tolerance=1e-8,
                                tolerance=1e-9, film_memory=film_memory) for _ in range(2))


def test_rk4_film_path_equals_the_quasi_steady_path_in_a_full_film():
    # cavitation pressure -100 MPa: no node cavitates, theta = 1 everywhere (the full
    # Sommerfeld film), the transient film is
    # exactly the quasi-steady one; the film path (stage forces at tau, accepted force as
    # stage 1) must reproduce run_rotor_rk4 to solver tolerance (1e-8 of the force)
    res = {}
    for mem in (False, True):
        model = rigid_rotor(10.2, film_bearings(mem, cavitation_pressure=-1e8))
        q0 = model.static_equilibrium(OMEGA).displacement + np.array([1e-6, 0, 1e-6, 0])
        # the stiff full film of a light rotor needs ~400 steps per revolution (RK4 limit)
        res[mem] = simulate_transient(model, OMEGA, 40 / 140 / 400, 1 / 140 / 400,
                                      initial_state=(q0, np.zeros(4)))
        assert res[mem].success
    bearing = model.bearings[0].bearing
    assert bearing.film_state["theta"].min() == 1.0
    scale = np.max(np.abs(res[False].displacement - res[False].displacement[0]))
    assert np.max(np.abs(res[True].displacement - res[False].displacement)) < 1e-6 * scale
    assert np.allclose(res[True].bearing_force, res[False].bearing_force, rtol=0,
                       atol=1e-6 * np.max(np.abs(res[False].bearing_force)))


def test_rotor_at_equilibrium_stays_with_film_memory():
    # 50 N per journal at 140 Hz, bore at the bottom (270 deg): a stable (Lund threshold
    # ~230 Hz), starved, cavitated equilibrium at eps 0.63
    model = rigid_rotor(10.2, film_bearings(True, supply_holes=(
        SupplyHole(diameter=5e-3, angle_deg=270.0),)))
    q0 = model.static_equilibrium(OMEGA).displacement
    r = simulate_transient(model, OMEGA, 30 / 140 / 50, 1 / 140 / 50,
                           initial_state=(q0, np.zeros(4)))
    assert r.success and r.n_steps == 30
    assert model.bearings[0].bearing.film_state["theta"].min() < 0.5
    # the equilibrium is solved to 1e-10 of the load, the films to 1e-9: drift < 1e-4 c
    assert np.max(np.abs(r.displacement - q0)) < 1e-4 * C


def test_stage_at_zero_tau_and_a_speed_ramp():
    b = JournalBearing(GEOM, MU, cavitation="jfo", grid="60x11", film_memory=True,
                       force_tolerance=1e-8, tolerance=1e-9)
    f0 = b.film_start(0.0, -1e-5, 0.0, 0.0, OMEGA)
    n0 = b.film_state["solves"]
    # the accepted state: the stored force, no solve
    assert b.film_stage_force(0.0, -1e-5, 0.0, 0.0, OMEGA, 0.0) == f0
    assert b.film_state["solves"] == n0
    # another speed at the same instant: the frozen-content solve (content cannot move)
    f1 = b.film_stage_force(0.0, -1e-5, 0.0, 0.0, 1.01 * OMEGA, 0.0)
    assert b.film_state["solves"] == n0 + 1 and np.all(np.isfinite(f1)) and f1 != f0
    # a ramp whose end is inside a step: the step after it holds the final speed, its
    # first stage meets the accepted film at the ramp's extrapolated speed (the case above)
    from uqrotor.physics.loads import SpeedProfile

    model = rigid_rotor(10.2, film_bearings(True))
    prof = SpeedProfile.from_duration(2 * math.pi * 110, 2 * math.pi * 130, 0.0101)
    r = simulate_transient(model, prof, 0.02, 1 / 110 / 100)
    assert r.success and r.n_steps == 220
    assert r.speed[-1] == pytest.approx(2 * math.pi * 130)


def test_bad_input():
    g = GEOM
    with pytest.raises(InvalidInputError, match="film_memory=True needs cavitation 'jfo'"):
        JournalBearing(g, MU, cavitation="reynolds", film_memory=True)
    with pytest.raises(InvalidInputError, match="film_memory must be True or False"):
        JournalBearing(g, MU, cavitation="jfo", film_memory="yes")
    b = JournalBearing(g, MU, cavitation="jfo", grid="60x11", film_memory=True)
    with pytest.raises(InvalidInputError, match="film_start must be called"):
        b.film_accept(0.0, -1e-5, 0.0, 0.0, OMEGA, 1e-4)
    b.film_start(0.0, -1e-5, 0.0, 0.0, OMEGA)
    with pytest.raises(InvalidInputError, match="tau must be > 0 s"):
        b.film_accept(0.0, -1e-5, 0.0, 0.0, OMEGA, 0.0)
    prob = problem()
    with pytest.raises(InvalidInputError, match="tau must be > 0 s"):
        prob.solve_transient(0.0, -1e-5, 0, 0, OMEGA, film_fraction_old=np.ones((60, 11)),
                             film_thickness_old=np.full((60, 11), C), tau=0.0)
    with pytest.raises(InvalidInputError, match="film_fraction_old must be"):
        prob.solve_transient(0.0, -1e-5, 0, 0, OMEGA, film_fraction_old=np.ones((5, 5)),
                             film_thickness_old=np.full((60, 11), C), tau=1e-4)
    with pytest.raises(InvalidInputError, match="cavitation must be 'jfo'"):
        ReynoldsProblem(g, parse_grid("60x11"), MU).solve_transient(
            0.0, -1e-5, film_fraction_old=np.ones((60, 11)),
            film_thickness_old=np.full((60, 11), C), tau=1e-4)
    shared = JournalBearing(g, MU, cavitation="jfo", grid="60x11", film_memory=True)
    model = rigid_rotor(10.2, shared)
    with pytest.raises(InvalidInputError, match="must be distinct objects"):
        simulate_transient(model, OMEGA, 1e-3, 1e-4)
    model = rigid_rotor(10.2, film_bearings(True))
    with pytest.raises(InvalidInputError, match="integrator must be 'rk4'"):
        simulate_transient(model, OMEGA, 1e-3, 1e-4, integrator="hht")
