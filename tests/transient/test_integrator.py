"""RK4 transient: energy, convergence order, adaptive cross-check, Lund's threshold, events."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr
from scipy import integrate, linalg
from scipy.optimize import brentq

from uqrotor.analysis.spectra import compute_full_spectrum, find_spectral_peak
from uqrotor.errors import ConvergenceError, InvalidInputError
from uqrotor.kernels.short_bearing import short_bearing_equilibrium
from uqrotor.physics.loads import K1RandomLoad, RotatingLoad, SpeedProfile, Unbalance
from uqrotor.solvers.transient import (
    ShortBearing,
    TransientModel,
    jeffcott_rotor,
    rigid_rotor,
    simulate_transient,
)
from uqrotor.storage.schema import validate_dataset

G0 = 9.80665
BEARING = ShortBearing(0.025, 0.02, 50e-6, 0.02)   # R, L, c (m), mu (Pa s)
MASS = 171.66  # kg: puts Lund's threshold at eps ~ 0.4 for BEARING (see _lund_threshold)


# ---------------------------------------------------------------------------- closed forms
def _short_coefficients(eps):
    """Dimensionless K c/W, B c omega/W in the (u, v) = (perpendicular, load) frame
    (data/reference/closed_forms.md, Friswell et al. 2010 sec. 5.5)."""
    pi2 = math.pi ** 2
    e2 = eps * eps
    h0 = (pi2 * (1 - e2) + 16 * e2) ** -1.5
    s = math.sqrt(1 - e2)
    a = np.array([
        [4 * h0 * (pi2 * (2 - e2) + 16 * e2),
         h0 * math.pi * (pi2 * (1 - e2) ** 2 - 16 * e2 ** 2) / (eps * s)],
        [-h0 * math.pi * (pi2 * (1 - e2) * (1 + 2 * e2) + 32 * e2 * (1 + e2)) / (eps * s),
         4 * h0 * (pi2 * (1 + 2 * e2) + 32 * e2 * (1 + e2) / (1 - e2))]])
    buv = -8 * h0 * (pi2 * (1 + 2 * e2) - 16 * e2)
    b = np.array([[2 * math.pi * h0 * s * (pi2 * (1 + 2 * e2) - 16 * e2) / eps, buv],
                  [buv, 2 * math.pi * h0 * (pi2 * (1 - e2) ** 2 + 48 * e2) / (eps * s)]])
    return a, b


def _lund(eps):
    """Lund's K_eq and gamma^2 (frame-invariant expressions, closed_forms.md)."""
    K, B = _short_coefficients(eps)
    keq = (K[0, 0] * B[1, 1] + K[1, 1] * B[0, 0] - K[0, 1] * B[1, 0] - K[1, 0] * B[0, 1]) \
        / (B[0, 0] + B[1, 1])
    g2 = ((keq - K[0, 0]) * (keq - K[1, 1]) - K[0, 1] * K[1, 0]) \
        / (B[0, 0] * B[1, 1] - B[0, 1] * B[1, 0])
    return keq, g2


def _lund_threshold(bearing, load):
    """Threshold speed (rad/s) and whirl ratio of a journal of mass load/g on ``bearing``."""
    R, L, c, mu = bearing.short_bearing_parameters()

    def f(w):
        eps = short_bearing_equilibrium(load, w, R, L, c, mu)[0]
        keq, g2 = _lund(eps)
        return w * w * c / G0 - keq / g2

    ws = brentq(f, 300.0, 3000.0, xtol=1e-10)  # one crossing in this bracket
    eps = short_bearing_equilibrium(load, ws, R, L, c, mu)[0]
    return ws, math.sqrt(_lund(eps)[1]), eps


# ---------------------------------------------------------------------------- short bearing
@pytest.mark.parametrize("load", [(0.0, -800.0), (300.0, -500.0)])
def test_short_bearing_equilibrium_balances_the_load(load):
    eq = BEARING.equilibrium(load, 900.0)
    fx, fy = BEARING.force(eq.x, eq.y, 0.0, 0.0, 900.0)
    # bisection to 1e-15 in eps^2: force balance to ~1e-9 relative
    assert fx + load[0] == pytest.approx(0.0, abs=1e-8 * 800)
    assert fy + load[1] == pytest.approx(0.0, abs=1e-8 * 800)


def test_short_bearing_coefficients_match_closed_forms():
    w, W = 900.0, 800.0
    eq = BEARING.equilibrium((0.0, -W), w)
    # the closed forms' (u, v) are Friswell's horizontal and vertical axes, i.e. the global
    # (x, y) for a downward load (the kernel reproduces Friswell Ex. 5.5.1 in this frame)
    a, b = _short_coefficients(eq.eccentricity_ratio)
    c = BEARING.radial_clearance
    # central differences with steps 1e-6 c: relative error ~1e-9; tolerance 1e-6
    np.testing.assert_allclose(eq.stiffness * c / W, a, rtol=1e-6)
    np.testing.assert_allclose(eq.damping * c * w / W, b, rtol=1e-6)


# ---------------------------------------------------------------------------- linear checks
def _linear_model(g_scale=0.0):
    M = np.array([[2.0, 0.3], [0.3, 1.0]])
    K = np.array([[4.0e4, -1.0e4], [-1.0e4, 2.5e4]])
    G = g_scale * np.array([[0.0, 1.0], [-1.0, 0.0]])
    return TransientModel.from_matrices(M, K, None, G)


def test_energy_conserved_without_damping_with_gyroscopic_coupling():
    """Undamped M, K with skew G (no work): RK4 keeps E = (v'Mv + q'Kq)/2 within its known
    dissipation N (w h)^6 / 72 and follows the exact (matrix exponential) solution."""
    speed = 50.0
    model = _linear_model(g_scale=2.0)
    n = 2
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-model.mass_inverse @ model.stiffness,
                   -model.mass_inverse @ (speed * model.gyroscopic)]])
    w_max = float(np.max(np.abs(linalg.eigvals(A).imag)))
    dt = 2 * math.pi / w_max / 100  # 100 steps per period of the fastest mode
    t_end = 200 * 2 * math.pi / w_max
    q0, v0 = np.array([1e-3, -5e-4]), np.array([0.0, 0.02])
    res = simulate_transient(model, speed, t_end, dt, initial_state=(q0, v0), save_every=10)
    assert res.success and res.method == "numba"
    q, v = res.displacement, res.velocity
    energy = 0.5 * (np.einsum("ti,ij,tj->t", v, model.mass, v)
                    + np.einsum("ti,ij,tj->t", q, model.stiffness, q))
    drift = np.max(np.abs(energy / energy[0] - 1.0))
    # |R(i w h)|^2 = 1 - (w h)^6 / 72 + O(h^8) for RK4, per step and mode
    bound = res.n_steps * (w_max * dt) ** 6 / 72
    assert drift <= 1.1 * bound
    assert bound < 1e-4
    exact = linalg.expm(A * res.time[-1]) @ np.concatenate([q0, v0])
    # RK4 phase error per step (w h)^5 / 120 per mode (arg R(i x) = x - x^5/120 + ...)
    amplitude = float(np.max(np.abs(q)))
    phase_bound = res.n_steps * (w_max * dt) ** 5 / 120
    assert np.max(np.abs(q[-1] - exact[:2])) <= 2.0 * phase_bound * amplitude


def _perturbed_rigid(speed, fraction=1.0, **kw):
    model = rigid_rotor(MASS * fraction, BEARING, **kw)
    eq = model.static_equilibrium(speed).displacement
    return model, eq, (eq + np.array([2e-6, -1e-6, 1e-6, 2e-6]), np.zeros(4))


def test_rk4_convergence_order_is_four_on_the_nonlinear_rotor():
    speed = 800.0
    model, _, state = _perturbed_rigid(speed, polar_inertia=0.5)
    model = model.with_loads(unbalances=[Unbalance(1e-3, 0.02, 0.3, 0, 1)])
    profile = SpeedProfile.run_up(speed, 900.0, 2000.0)
    ends = {}
    for dt in (4e-5, 2e-5, 1e-5, 2.5e-6):
        r = simulate_transient(model, profile, 0.04, dt, initial_state=state,
                               save_every=10 ** 6)
        ends[dt] = r.displacement[-1]
    e = [np.max(np.abs(ends[dt] - ends[2.5e-6])) for dt in (4e-5, 2e-5, 1e-5)]
    orders = np.log2(np.array(e[:-1]) / np.array(e[1:]))
    # reference error (dt/4 of the finest) pollutes the last ratio by <= (1/4)^4 ~ 0.4 %
    assert np.all((orders > 3.7) & (orders < 4.3)), orders


def _rhs_reference(model, profile, unbalance):
    """Independent right-hand side for scipy's solve_ivp (bearing forces via the protocol)."""
    n = model.n_dof

    def rhs(t, y):
        q, v = y[:n], y[n:]
        w = float(profile.speed(t))
        f = model.static_force - model.stiffness @ q - (model.damping
                                                        + w * model.gyroscopic) @ v
        fx, fy = unbalance.force(profile.angle(t), w, profile.angular_acceleration(t))
        f[unbalance.dof_x] += fx
        f[unbalance.dof_y] += fy
        for a in model.bearings:
            bx, by = a.bearing.force(q[a.dof_x], q[a.dof_y], v[a.dof_x], v[a.dof_y], w)
            f[a.dof_x] += bx
            f[a.dof_y] += by
        return np.concatenate([v, np.linalg.solve(model.mass, f)])

    return rhs


def test_rk4_agrees_with_adaptive_dop853_above_threshold():
    speed = 1300.0
    model, _, state = _perturbed_rigid(speed, polar_inertia=0.3)
    unb = Unbalance(2e-3, 0.01, 1.0, 2, 3)
    model = model.with_loads(unbalances=[unb])
    profile = SpeedProfile.run_up(speed, 1400.0, 1000.0)
    res = simulate_transient(model, profile, 0.05, 5e-6, initial_state=state, save_every=100)
    sol = integrate.solve_ivp(_rhs_reference(model, profile, unb), (0.0, 0.05),
                              np.concatenate(state), method="DOP853", rtol=1e-11,
                              atol=1e-15, t_eval=res.time)
    assert sol.success
    # RK4 error at dt = 5e-6 s: ~ (w_film dt)^4 ~ (1e3 * 5e-6)^4 relative, far below 1e-6
    scale = np.max(np.abs(res.displacement - res.displacement[0])) + 1e-12
    assert np.max(np.abs(sol.y[:4].T - res.displacement)) < 1e-6 * scale + 1e-13


def test_python_path_matches_numba_path():
    speed = 1000.0
    model, _, state = _perturbed_rigid(speed, polar_inertia=0.4)
    model = model.with_loads(
        unbalances=[Unbalance(1e-3, 0.02, 0.0, 0, 1)],
        rotating_loads=[K1RandomLoad(RotatingLoad(2, 3, 50.0, 1e-4), update_interval=1e-4)])
    profile = SpeedProfile.run_up(speed, 1100.0, 500.0)
    kw = dict(initial_state=state, save_every=7)
    a = simulate_transient(model, profile, 0.02, 1e-5, rng=np.random.default_rng(3), **kw)
    b = simulate_transient(model, profile, 0.02, 1e-5, rng=np.random.default_rng(3),
                           method="python", **kw)
    assert a.method == "numba" and b.method == "python"
    np.testing.assert_array_equal(a.time, b.time)
    scale = np.max(np.abs(a.displacement))
    # same operations in a different order: rounding only (~1e-16 relative, amplified
    # little in 2000 stable steps)
    assert np.max(np.abs(a.displacement - b.displacement)) < 1e-10 * scale
    np.testing.assert_allclose(a.bearing_force, b.bearing_force, rtol=1e-8, atol=1e-8)
    np.testing.assert_array_equal(a.random_load_factor, b.random_load_factor)


def test_free_body_unbalance_closed_form_with_angular_acceleration():
    """A free mass M with an unbalance on a run-up: M x'' = -m d2/dt2 (e cos psi) gives
    x = -(m e / M)(cos psi(t) - cos psi(0)) for v(0) = (m e / M) omega0 sin psi(0)."""
    M = 3.0
    u = Unbalance(0.01, 0.05, 0.4, 0, 1)
    model = TransientModel.from_matrices(np.eye(2) * M, np.zeros((2, 2)), unbalances=[u])
    p = SpeedProfile.run_up(50.0, 250.0, 400.0)
    r0 = u.moment / M
    v0 = np.array([r0 * 50.0 * math.sin(0.4), -r0 * 50.0 * math.cos(0.4)])
    for method in ("numba", "python"):
        res = simulate_transient(model, p, 0.6, 4e-5, initial_state=(np.zeros(2), v0),
                                 save_every=100, method=method)
        psi = p.angle(res.time) + u.phase
        exact_x = -r0 * (np.cos(psi) - math.cos(0.4))
        exact_y = -r0 * (np.sin(psi) - math.sin(0.4))
        # RK4 with omega dt <= 1e-2 over 1.5e4 steps: phase error N (w h)^5/120 ~ 1e-9; the
        # ramp end (t = 0.5 s) falls on a step boundary and costs nothing (speed_profile_branch)
        assert np.max(np.abs(res.displacement[:, 0] - exact_x)) < 1e-7 * r0
        assert np.max(np.abs(res.displacement[:, 1] - exact_y)) < 1e-7 * r0


# ---------------------------------------------------------------------------- Lund threshold
def test_rigid_rotor_decays_below_and_whirls_above_lunds_threshold():
    ws, gamma, eps = _lund_threshold(BEARING, MASS * G0 / 2)
    assert 0.3 < eps < 0.5 and 0.5 < gamma < 0.55  # operating point chosen by MASS
    # below: 0.8 ws decays
    model, eq, state = _perturbed_rigid(0.8 * ws)
    res = simulate_transient(model, 0.8 * ws, 1.0, 2e-5, initial_state=state, save_every=5)
    d = np.hypot(res.displacement[:, 0] - eq[0], res.displacement[:, 1] - eq[1])
    n = d.size
    assert res.success and d[-n // 10:].max() < 1e-3 * d[:n // 10].max()
    # above: 1.2 ws grows to a limit cycle whirling at 0.4-0.5 x speed
    model, eq, state = _perturbed_rigid(1.2 * ws)
    res = simulate_transient(model, 1.2 * ws, 1.0, 2e-5, initial_state=state, save_every=5)
    assert res.success  # bounded: no contact
    d = np.hypot(res.displacement[:, 0] - eq[0], res.displacement[:, 1] - eq[1])
    late = slice(n // 2, None)
    assert d[late].max() > 10 * d[0]
    # limit cycle: orbit size constant over the second half within 2 %
    assert abs(d[n // 2: 3 * n // 4].max() / d[3 * n // 4:].max() - 1) < 0.02
    fs = 1.0 / (res.time[1] - res.time[0])
    sp = compute_full_spectrum(res.displacement[late, 0], res.displacement[late, 1], fs)
    peak = find_spectral_peak(sp.frequency, sp.forward)
    ratio = peak.frequency / (1.2 * ws / (2 * math.pi))
    assert 0.4 <= ratio <= 0.5


# ---------------------------------------------------------------------------- events, output
def test_contact_event_stops_with_status_2():
    """Dropped from the bush centre under 30 g the journal overshoots to eps ~ 0.91 (the
    squeeze film stops it short of the wall); with contact_ratio 0.9 that is an event."""
    model = rigid_rotor(MASS, BEARING, gravity=300.0)
    start = (np.zeros(4), np.zeros(4))
    for method in ("numba", "python"):
        free = simulate_transient(model, 600.0, 0.1, 2e-5, initial_state=start,
                                  save_every=50, method=method)
        assert free.success and 0.905 < free.eccentricity_ratio.max() < 0.98
        res = simulate_transient(model, 600.0, 0.1, 2e-5, initial_state=start, save_every=50,
                                 method=method, contact_ratio=0.9)
        assert res.status == 2 and not res.success
        assert 0.0 < res.events["contact"] < 0.1
        assert res.time[-1] == pytest.approx(res.events["contact"])
        assert res.eccentricity_ratio[-1].max() >= 0.9
        assert res.eccentricity_ratio[:-1].max() < 0.9
        assert "contact" in res.message.lower()
        assert res.to_dataset().attrs["event_contact_time"] == res.events["contact"]


def test_k1_load_applied_and_saved_in_the_dataset(tmp_path):
    model = jeffcott_rotor(185.0, 2e7, BEARING, journal_mass=10.0, shaft_damping=200.0)
    load = RotatingLoad.pietkiewicz2017(0, 1)
    det = model.with_loads(rotating_loads=[load])
    k1 = model.with_loads(rotating_loads=[K1RandomLoad(load)])
    zero = model.with_loads(rotating_loads=[K1RandomLoad(load, max_percent=0.0)])
    w = 400.0
    kw = dict(save_every=1)
    r_det = simulate_transient(det, w, 0.02, 2e-5, **kw)
    r_k1 = simulate_transient(k1, w, 0.02, 2e-5, rng=np.random.default_rng(11), **kw)
    r_zero = simulate_transient(zero, w, 0.02, 2e-5, rng=np.random.default_rng(11), **kw)
    np.testing.assert_array_equal(r_zero.displacement, r_det.displacement)
    assert np.max(np.abs(r_k1.displacement - r_det.displacement)) > 1e-9
    seq = r_k1.random_load_sequences[0]
    assert seq.factor.size == 1001  # one draw per step (update_interval None)
    np.testing.assert_array_equal(r_k1.random_load_factor[:, 0], seq.factor[:r_k1.time.size])
    path = tmp_path / "k1.nc"
    assert validate_dataset(r_k1.to_dataset()) == "transient"
    r_k1.to_netcdf(path)
    with xr.open_dataset(path) as ds:
        assert ds.attrs["uqrotor_schema"] == "transient/1" and ds.attrs["status"] == 0
        assert ds["displacement"].dims == ("time", "node", "direction")
        assert list(ds["node"].values) == ["disk", "journal_1", "journal_2"]
        np.testing.assert_array_equal(ds["random_load_factor"].values, seq.factor[:-0 or None][
            :ds.sizes["time"]])
        np.testing.assert_array_equal(ds["k1_delta_percent"].values[0], seq.delta_percent)
        assert ds["speed"].attrs["units"] == "rad/s"
        assert ds["eccentricity_ratio"].dims == ("time", "bearing")


def test_bad_input_messages():
    model = rigid_rotor(MASS, BEARING)
    with pytest.raises(InvalidInputError, match="dt must be"):
        simulate_transient(model, 500.0, 0.1, -1.0)
    with pytest.raises(InvalidInputError, match="method must be one of"):
        simulate_transient(model, 500.0, 0.1, 1e-5, method="rk45")
    with pytest.raises(InvalidInputError, match="rng must be a numpy.random.Generator"):
        simulate_transient(model.with_loads(rotating_loads=[K1RandomLoad(
            RotatingLoad(0, 1, 10.0))]), 500.0, 0.01, 1e-5)
    with pytest.raises(InvalidInputError, match="M must be invertible"):
        TransientModel.from_matrices(np.zeros((2, 2)), np.eye(2))
    with pytest.raises(InvalidInputError, match=r"K must be an array of shape \(2, 2\)"):
        TransientModel.from_matrices(np.eye(2), np.eye(3))
    # a free mass under a static force has no equilibrium
    with pytest.raises(ConvergenceError, match="static equilibrium did not converge"):
        TransientModel.from_matrices(np.eye(2), np.zeros((2, 2)),
                                     static_force=[0.0, -1.0]).static_equilibrium(1.0)
