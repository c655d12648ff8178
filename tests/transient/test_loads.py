"""Loads and speed profiles: unbalance with angular acceleration, k-1 random load statistics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from uqrotor.errors import InvalidInputError
from uqrotor.physics.loads import (
    K1RandomLoad,
    RotatingLoad,
    SpeedProfile,
    Unbalance,
    static_force_vector,
)


# ---------------------------------------------------------------------------- speed profiles
def test_speed_profile_angle_is_integral_of_speed():
    p = SpeedProfile.run_up(10.0, 200.0, 80.0, initial_angle=0.3)
    t = np.linspace(0.0, 4.0, 400001)
    w = p.speed(t)
    # trapezoid rule on a piecewise-linear integrand with 1e-5 s steps: error only from the
    # kink at ramp_end, <= dt^2 * |jump in slope| / 8 = 1e-10 * 80 / 8 = 1e-9 rad
    integral = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(t))])
    assert np.max(np.abs(p.angle(t) - 0.3 - integral)) < 1e-8
    assert p.ramp_end == pytest.approx(190.0 / 80.0, rel=1e-15)
    assert float(p.speed(3.0)) == 200.0 and float(p.angular_acceleration(3.0)) == 0.0
    assert float(p.angular_acceleration(1.0)) == 80.0


def test_run_down_and_constant_profiles():
    p = SpeedProfile.run_down(300.0, 100.0, 50.0)
    assert p.acceleration == -50.0 and p.ramp_end == pytest.approx(4.0)
    assert float(p.speed(2.0)) == pytest.approx(200.0)
    c = SpeedProfile.constant(42.0)
    assert float(c.angle(2.0)) == pytest.approx(84.0)
    assert SpeedProfile.from_duration(0.0, 100.0, 2.0).acceleration == 50.0


@pytest.mark.parametrize("kwargs, match", [
    (dict(initial_speed=-1.0), "initial_speed must be"),
    (dict(initial_speed=1.0, acceleration=2.0), "final_speed must be given"),
    (dict(initial_speed=10.0, acceleration=2.0, final_speed=5.0),
     "final_speed must lie in the direction"),
    (dict(initial_speed=10.0, final_speed=5.0), "final_speed must equal initial_speed"),
])
def test_speed_profile_bad_input(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        SpeedProfile(**kwargs)


# ---------------------------------------------------------------------------- unbalance
def test_unbalance_force_is_minus_mass_times_acceleration_of_the_mass_point():
    """F = -m d2/dt2 [e cos(psi), e sin(psi)] on a run-up (de Castro 2008, eq. 9)."""
    u = Unbalance(2e-3, 0.05, 0.7, 0, 1)
    p = SpeedProfile.run_up(20.0, 400.0, 150.0)
    t = np.linspace(0.5, 1.5, 11)
    h = 2e-5

    def position(tt):
        psi = p.angle(tt) + u.phase
        return u.radius * np.cos(psi), u.radius * np.sin(psi)

    # central second difference: truncation m e omega^4 h^2 / 12 <= 2e-3*0.05*230^4*4e-10/12
    # = 9e-6 N, rounding ~ m e 1e-16 / h^2 = 2.5e-11 N; tolerance 1e-5 * m e omega_max^2 = 6e-5 N
    fx_num = -u.mass * (position(t + h)[0] - 2 * position(t)[0] + position(t - h)[0]) / h ** 2
    fy_num = -u.mass * (position(t + h)[1] - 2 * position(t)[1] + position(t - h)[1]) / h ** 2
    fx, fy = u.force(p.angle(t), p.speed(t), p.angular_acceleration(t))
    scale = u.moment * float(p.speed(t).max()) ** 2
    assert np.max(np.abs(fx - fx_num)) < 1e-5 * scale
    assert np.max(np.abs(fy - fy_num)) < 1e-5 * scale
    # the acceleration term is really there: without it the error would be m e alpha
    fx0, _ = u.force(p.angle(t), p.speed(t), 0.0)
    assert np.max(np.abs(fx0 - fx_num)) > 0.5 * u.moment * 150.0


def test_unbalance_bad_input():
    with pytest.raises(InvalidInputError, match="mass must be"):
        Unbalance(-1.0, 0.1, 0.0, 0, 1)
    with pytest.raises(InvalidInputError, match="dof_y must differ"):
        Unbalance(1.0, 0.1, 0.0, 1, 1)


def test_rotating_load_pietkiewicz_base_force():
    # paper 004, sec. 4: centrifugal force of 0.0257 kg at 0.18 m; at 7000 rpm
    # P = 0.0257 * 0.18 * (7000 * 2 pi / 60)^2 = 2485.7 N
    load = RotatingLoad.pietkiewicz2017(0, 1)
    w = 7000.0 * 2 * math.pi / 60
    assert float(load.base_magnitude(w)) == pytest.approx(0.0257 * 0.18 * w * w, rel=1e-14)
    assert float(load.base_magnitude(w)) == pytest.approx(2485.7, abs=0.1)
    fx, fy = load.force(math.pi / 2, w, 1.2)
    assert abs(fx) < 1e-9 and fy == pytest.approx(1.2 * 2485.66, rel=1e-4)


def test_static_force_vector():
    f = static_force_vector(3, [(0, 1.0), (0, 2.0), (2, -5.0)])
    np.testing.assert_array_equal(f, [3.0, 0.0, -5.0])
    with pytest.raises(InvalidInputError, match="dof must be < n_dof"):
        static_force_vector(3, {3: 1.0})


# ---------------------------------------------------------------------------- k-1 random load
def _k1(**kw):
    return K1RandomLoad(RotatingLoad.pietkiewicz2017(0, 1), **kw)


def test_k1_reproducible_with_seed_and_different_across_seeds():
    a = _k1().draw(5000, np.random.default_rng(np.random.SeedSequence(1234)),
                   update_interval=1e-4)
    b = _k1().draw(5000, np.random.default_rng(np.random.SeedSequence(1234)),
                   update_interval=1e-4)
    c = _k1().draw(5000, np.random.default_rng(np.random.SeedSequence(1235)),
                   update_interval=1e-4)
    np.testing.assert_array_equal(a.factor, b.factor)
    np.testing.assert_array_equal(a.sign, b.sign)
    assert np.mean(a.factor == c.factor) < 0.01


def test_k1_distribution_matches_the_algorithm():
    """sign = +-1 with p = 1/2, dP1 ~ U[0, 20] %, factor = 1 + sign dP1/100 in [0.8, 1.2]."""
    n = 200_000
    seq = _k1().draw(n, np.random.default_rng(7), update_interval=1e-5)
    assert set(np.unique(seq.sign)) == {-1, 1}
    # binomial: |mean(sign)| < 5 sigma = 5/sqrt(n) = 0.011 (fails with prob ~6e-7 if correct)
    assert abs(seq.sign.mean()) < 5.0 / math.sqrt(n)
    assert seq.delta_percent.min() >= 0.0 and seq.delta_percent.max() <= 20.0
    # Kolmogorov-Smirnov against U[0, 20]; fixed seed, threshold p > 1e-3
    assert stats.kstest(seq.delta_percent, "uniform", args=(0.0, 20.0)).pvalue > 1e-3
    np.testing.assert_allclose(seq.factor, 1.0 + seq.sign * seq.delta_percent / 100.0)
    assert seq.factor.min() >= 0.8 and seq.factor.max() <= 1.2
    # factor is symmetric around 1 with variance (0.2)^2/3 (a uniform |dP| on [0, 0.2])
    assert seq.factor.mean() == pytest.approx(1.0, abs=5 * 0.2 / math.sqrt(3 * n))
    assert seq.factor.var() == pytest.approx(0.04 / 3, rel=0.02)  # 5 sigma of the variance


def test_k1_range_and_update_interval_configurable():
    k1 = _k1(max_percent=5.0, update_interval=1e-3)
    n, interval = k1.n_updates(0.1, 1e-5)
    assert (n, interval) == (101, 1e-3)
    seq = k1.draw(n, np.random.default_rng(0), update_interval=interval)
    assert np.all(np.abs(seq.factor - 1.0) <= 0.05)
    t = np.array([0.0, 0.99e-3, 1.0e-3, 5.5e-3, 1.0])
    np.testing.assert_array_equal(seq.factor_at(t), seq.factor[[0, 0, 1, 5, 100]])
    assert _k1().n_updates(0.1, 1e-5) == (10001, 1e-5)


def test_k1_bad_input():
    with pytest.raises(InvalidInputError, match="max_percent must be in"):
        _k1(max_percent=150.0)
    with pytest.raises(InvalidInputError, match="update_interval must be"):
        _k1(update_interval=0.0)
    with pytest.raises(InvalidInputError, match="rng must be a numpy.random.Generator"):
        _k1().draw(3, 42, update_interval=1e-3)
    with pytest.raises(InvalidInputError, match="load must be a RotatingLoad"):
        K1RandomLoad(Unbalance(1.0, 0.1, 0.0, 0, 1))
