"""Onset detection and whirl/whip classification: synthetic signals with known onset, and a
simulated run-up through Lund's threshold."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.analysis.onset import (
    classify_subsynchronous,
    detect_instability_onset,
    detect_onset_in_dataset,
)
from uqrotor.analysis.orbits import compute_orbit_size, track_orbit_size
from uqrotor.errors import InvalidInputError

FS = 2000.0           # Hz
RATE = 10.0           # run-up rate, Hz/s
WINDOW = 0.5          # s
# the onset is located to one window: the window centred on the step sees half the new
# component (Hann-weighted ~0.5-0.75 of it); tolerance = half a window plus one hop of speed
TOL_HZ = RATE * (0.5 * WINDOW + 0.5 * WINDOW)


def _run_up(f0=20.0, duration=9.0, seed=0):
    t = np.arange(0.0, duration, 1.0 / FS)
    f_run = f0 + RATE * t
    angle = 2 * np.pi * np.cumsum(f_run) / FS
    noise = 0.02 * np.random.default_rng(seed).standard_normal(t.size)
    return t, f_run, angle, np.cos(angle) + noise


def _sub_phase(freq):
    return 2 * np.pi * np.cumsum(freq) / FS


def test_whirl_onset_from_a_known_step():
    t, f_run, angle, x = _run_up()
    onset_hz = 60.0
    on = f_run >= onset_hz
    x = x + np.where(on, 1.2, 0.0) * np.cos(_sub_phase(0.47 * f_run))
    r = detect_instability_onset(t, x, 2 * np.pi * f_run, window_duration=WINDOW)
    assert r.detected and r.classification == "whirl"
    assert r.onset_speed / (2 * np.pi) == pytest.approx(onset_hz, abs=TOL_HZ)
    assert math.isnan(r.whip_onset_speed)
    ok = r.unstable & (r.speed / (2 * np.pi) > onset_hz + TOL_HZ)
    np.testing.assert_allclose(r.subsynchronous_ratio[ok], 0.47, atol=0.02)
    assert r.onset_speed_rpm == pytest.approx(r.onset_speed * 30 / np.pi)


def test_whirl_then_whip_locked_at_the_natural_frequency():
    t, f_run, angle, x = _run_up()
    fn = 30.0
    # whirl at 0.47 x from 45 Hz, frequency locks at fn once 0.47 f_run reaches it (63.8 Hz)
    f_sub = np.minimum(0.47 * f_run, fn)
    x = x + np.where(f_run >= 45.0, 1.5, 0.0) * np.cos(_sub_phase(f_sub))
    r = detect_instability_onset(t, x, 2 * np.pi * f_run, window_duration=WINDOW,
                                 natural_frequency=fn)
    assert r.classification == "whirl"
    assert r.whirl_onset_speed / (2 * np.pi) == pytest.approx(45.0, abs=TOL_HZ)
    # locking at fn / 0.47 = 63.8 Hz is seen once the slope window (+-2 windows) has left
    # the tracking part: within 3 hops of speed
    assert r.whip_onset_speed / (2 * np.pi) == pytest.approx(fn / 0.47, abs=3 * RATE * 0.25
                                                             + TOL_HZ)
    late = r.speed / (2 * np.pi) > 75.0
    assert np.all(r.label[late] == "whip")
    np.testing.assert_allclose(r.subsynchronous_frequency[late], fn, atol=0.5)


def test_pure_whip_is_classified_whip():
    t, f_run, angle, x = _run_up()
    fn = 28.0
    x = x + np.where(f_run >= 70.0, 1.0, 0.0) * np.cos(_sub_phase(np.full(t.size, fn)))
    r = detect_instability_onset(t, x, 2 * np.pi * f_run, window_duration=WINDOW,
                                 natural_frequency=fn)
    assert r.classification == "whip"
    assert r.onset_speed / (2 * np.pi) == pytest.approx(70.0, abs=TOL_HZ)
    assert math.isnan(r.whirl_onset_speed)


def test_no_instability_with_only_1x_and_noise_or_a_small_subharmonic():
    t, f_run, angle, x = _run_up(seed=4)
    r = detect_instability_onset(t, x, 2 * np.pi * f_run, window_duration=WINDOW)
    assert not r.detected and r.classification == "none" and math.isnan(r.onset_speed)
    assert np.all(r.label == "none")
    # a 0.45x component at 0.2 of the 1X amplitude stays below relative_threshold = 0.5
    x2 = x + 0.2 * np.cos(_sub_phase(0.45 * f_run))
    assert not detect_instability_onset(t, x2, 2 * np.pi * f_run,
                                        window_duration=WINDOW).detected
    # ...and is found with a lower threshold
    assert detect_instability_onset(t, x2, 2 * np.pi * f_run, window_duration=WINDOW,
                                    relative_threshold=0.1).detected


def test_short_bursts_are_not_sustained():
    t, f_run, angle, x = _run_up()
    burst = (t > 3.0) & (t < 3.6)  # ~2 windows only, sustain = 3 by default... and 4
    x = x + np.where(burst, 1.5, 0.0) * np.cos(_sub_phase(0.47 * f_run))
    assert not detect_instability_onset(t, x, 2 * np.pi * f_run, window_duration=WINDOW,
                                        sustain=4).detected
    assert detect_instability_onset(t, x, 2 * np.pi * f_run, window_duration=WINDOW,
                                    sustain=1).detected


def test_classify_at_constant_speed():
    fr = np.full(5, 100.0)
    labels = classify_subsynchronous(fr, [47.0, 47.0, np.nan, 30.0, 30.0],
                                     natural_frequency=30.0)
    assert list(labels) == ["whirl", "whirl", "none", "whip", "whip"]
    with pytest.raises(InvalidInputError, match="whirl_band must be"):
        classify_subsynchronous(fr, fr * 0.4, whirl_band=(0.6, 0.5))


def test_orbit_size_of_circle_line_and_growth():
    a = np.linspace(0.0, 2 * np.pi, 1000, endpoint=False)
    assert compute_orbit_size(3 + 2 * np.cos(a), 1 + 2 * np.sin(a)) == pytest.approx(2.0)
    assert compute_orbit_size(5 * np.cos(a), np.zeros(a.size)) == pytest.approx(5.0)
    t = np.arange(0.0, 4.0, 1e-3)
    r = 1e-6 * (1 + t)
    track = track_orbit_size(t, r * np.cos(200 * t), r * np.sin(200 * t), np.full(t.size, 400.0),
                             window_duration=0.5, overlap=0.0)
    # over a 0.5 s window the growing radius's largest distance from the window mean lies
    # between the radius at the window's start and end
    assert np.all(np.diff(track.size) > 0)
    r_end = 1e-6 * (1 + track.time + 0.25)
    assert np.all(track.size <= r_end * 1.01) and np.all(track.size >= r_end * 0.8)
    assert track.speed_rpm[0] == pytest.approx(400 * 30 / np.pi)


def test_simulated_run_up_through_lunds_threshold_is_whirl_near_the_threshold():
    """Rigid rotor on two short bearings, run-up 0.8 -> 1.3 x Lund's threshold in 2 s, with
    a small k-1 randomised rotating force as broadband excitation (paper 004's load).
    Lund's criterion for this rotor (tests/transient/test_integrator.py): 1126.9 rad/s at
    eps = 0.40. In a run-up the whirl must first grow out of the noise, so the detected
    onset lags the linear threshold: at 282 rad/s^2 the measured lag is ~6 %; accepted
    [1.0, 1.12] x threshold (a window's speed spread is 1.2 %)."""
    from uqrotor.physics.loads import K1RandomLoad, RotatingLoad, SpeedProfile
    from uqrotor.solvers.transient import ShortBearing, rigid_rotor, simulate_transient

    ws = 1126.9
    loads = [K1RandomLoad(RotatingLoad(0, 1, 0.0, 1e-5)),
             K1RandomLoad(RotatingLoad(2, 3, 0.0, 1e-5))]
    model = rigid_rotor(171.66, ShortBearing(0.025, 0.02, 50e-6, 0.02)).with_loads(
        rotating_loads=loads)
    profile = SpeedProfile.from_duration(0.8 * ws, 1.3 * ws, 2.0)
    res = simulate_transient(model, profile, 2.0, 2e-5, save_every=5,
                             rng=np.random.default_rng(1))
    assert res.success
    r = detect_instability_onset(res.time, res.displacement[:, 0], res.speed,
                                 res.displacement[:, 1], window_duration=0.1)
    assert r.classification == "whirl" and math.isnan(r.whip_onset_speed)
    assert 1.0 <= r.onset_speed / ws <= 1.12
    # whirl ratio: ~0.5 near the onset (Lund's linear value here is 0.52), 0.48-0.5 on the
    # grown limit cycle
    grown = r.speed > r.onset_speed + 0.05 * ws
    assert np.all((r.subsynchronous_ratio[grown] > 0.4) & (r.subsynchronous_ratio[grown] <= 0.5))
    assert not np.any(r.unstable[r.speed < ws])
    # the dataset route (CLI glue) with its default window gives the same answer
    r2 = detect_onset_in_dataset(res.to_dataset(), "bearing_1")
    assert r2.classification == "whirl"
    # default window 16 / (94 Hz) = 0.17 s vs 0.1 s: onset within one window of speed (3 %)
    assert r2.onset_speed == pytest.approx(r.onset_speed, rel=0.03)


def test_simulated_jeffcott_run_up_shows_whirl_then_whip_locked_at_the_natural_frequency():
    """Paper 004's Jeffcott rotor, simplified: 185 kg disk on a shaft of 1.8e7 N/m (48 E I /
    l^3 of the 1.4 m x 0.1 m steel shaft, f_n = 49.6 Hz on rigid supports), two journals of
    47.5 kg (the rest of the 280 kg), short bearings D 0.1 m, L 0.05 m, c 90 um, 0.02 Pa s;
    k-1 randomised rotating force of 0.0257 kg at 0.18 m; run-up 3000 -> 7500 rpm in 6 s.
    The paper reports whirl build-up near 4775 rpm and whip above 6000 rpm (MESWIR,
    finite-length bearings with two inlets); here whirl starts above 5000 rpm and locks
    near f_n above 6000 rpm. Whirl must come first, whip must lock just below f_n."""
    from uqrotor.physics.loads import K1RandomLoad, RotatingLoad, SpeedProfile
    from uqrotor.solvers.transient import ShortBearing, jeffcott_rotor, simulate_transient

    k, md = 1.8e7, 185.0
    fn = math.sqrt(k / md) / (2 * math.pi)
    model = jeffcott_rotor(md, k, ShortBearing(0.05, 0.05, 90e-6, 0.02), journal_mass=47.5)
    model = model.with_loads(rotating_loads=[K1RandomLoad(RotatingLoad.pietkiewicz2017(0, 1))])
    rpm = math.pi / 30
    profile = SpeedProfile.from_duration(3000 * rpm, 7500 * rpm, 6.0)
    res = simulate_transient(model, profile, 6.0, 5e-5, save_every=10,
                             rng=np.random.default_rng(2))
    assert res.success
    r = detect_instability_onset(res.time, res.displacement[:, 2], res.speed,
                                 res.displacement[:, 3], window_duration=0.2,
                                 natural_frequency=fn)
    assert r.classification == "whirl"
    assert 4500 < r.whirl_onset_speed_rpm < r.whip_onset_speed_rpm < 7000
    whirl = r.label == "whirl"
    assert np.all((r.subsynchronous_ratio[whirl] > 0.4) & (r.subsynchronous_ratio[whirl] < 0.55))
    whip = r.speed / rpm > r.whip_onset_speed_rpm
    assert np.all(r.label[whip] == "whip")
    # locked: below f_n (the film adds flexibility in series with the shaft, so the system
    # frequency sits a few percent under the rigid-support sqrt(k/m)) and nearly constant
    f_whip = r.subsynchronous_frequency[whip]
    assert np.all((f_whip > 0.95 * fn) & (f_whip < fn))
    assert np.ptp(f_whip) < 0.1 * np.ptp(r.speed[whip]) / (2 * math.pi)


# --------------------------------------------------------------------------------------------
# self-excitation: growth, decay, known growth rates (issue 10 sec. 1)
# --------------------------------------------------------------------------------------------
def test_a_decaying_component_at_a_whirl_or_whip_frequency_is_not_an_onset():
    """Free vibration of a mode near f_n after a critical: locked at f_n, ratio below 0.6
    (so its frequency alone would pass as whip), decaying at zeta = 0.01. Not an onset; the
    same component growing at the same rate is one, and its growth rate is recovered."""
    t, f_run, angle, x = _run_up(f0=60.0, duration=5.0)
    fn = 28.0
    sigma = 0.01 * 2 * np.pi * fn
    sub = 2.0 * np.cos(_sub_phase(np.full(t.size, fn)))
    decaying = detect_instability_onset(t, x + np.exp(-sigma * t) * sub, 2 * np.pi * f_run,
                                        window_duration=WINDOW, natural_frequency=fn)
    assert not decaying.detected and decaying.classification == "none"
    assert np.all(decaying.growth_rate[np.isfinite(decaying.growth_rate)] < 0)
    growing = detect_instability_onset(t, x + 0.1 * np.exp(sigma * t) * sub,
                                       2 * np.pi * f_run, window_duration=WINDOW,
                                       natural_frequency=fn)
    assert growing.detected and growing.classification == "whip"
    # an exponential at a fixed frequency: every window's Hann peak is A(t_c) times the same
    # factor, so ln A grows exactly sigma per second (1X leakage and noise: < 1 %)
    assert growing.onset_growth_rate == pytest.approx(sigma, rel=0.01)
    assert "least-squares slope" in growing.growth_rate_method


def test_a_frequency_that_is_neither_whirl_nor_whip_is_not_an_onset():
    """A growing 0.8X component (ratio outside the whirl band, not locked near f_n)."""
    t, f_run, angle, x = _run_up()
    x = x + np.where(f_run >= 50.0, 1.5, 0.0) * np.cos(_sub_phase(0.8 * f_run))
    r = detect_instability_onset(t, x, 2 * np.pi * f_run, window_duration=WINDOW,
                                 natural_frequency=28.0)
    assert not r.detected and np.all(r.label[r.speed / (2 * np.pi) > 55.0] == "none")


def test_linear_unstable_system_recovers_its_growth_rate():
    """Isotropic 2-DOF rotor with cross-coupled stiffness k_xy (the linearised oil film's
    destabilising term): m z'' + c z' + (k - i k_xy) z = 0 for z = x + i y, so the forward
    root lambda = sigma + i w_d is known in closed form. At constant speed (w_d = 0.47 x the
    running frequency) from a small offset, the detected growth rate must equal sigma: the
    windowed peak of an exponential at one frequency grows exactly by exp(sigma hop) per hop
    (measured 6e-6 relative at a 0.3 s window); 1e-4 allows for the decaying backward root
    (Re = -4.5 1/s, kept out by the forward spectrum) and the sampling."""
    from uqrotor.solvers.transient import TransientModel, simulate_transient

    m, wn, zeta = 1.0, 2 * np.pi * 20.0, 0.01
    k, c = m * wn * wn, 2 * zeta * wn * m
    kxy = 2 * m * wn * (2.0 + zeta * wn)           # sigma ~ +2 1/s
    roots = np.roots([m, c, k - 1j * kxy])
    lam = roots[np.argmax(roots.imag)]
    model = TransientModel.from_matrices(m * np.eye(2), [[k, kxy], [-kxy, k]], c * np.eye(2),
                                         nodes=[("n", 0, 1)])
    speed = lam.imag / 0.47
    res = simulate_transient(model, speed, 3.0, 1e-4, save_every=5,
                             initial_state=(np.array([1e-6, 0.0]), np.zeros(2)))
    assert res.success
    r = detect_instability_onset(res.time, res.displacement[:, 0], res.speed,
                                 res.displacement[:, 1], window_duration=0.3)
    assert r.detected and r.classification == "whirl"
    assert r.onset_growth_rate == pytest.approx(lam.real, rel=1e-4)
    ok = np.isfinite(r.growth_rate)
    np.testing.assert_allclose(r.growth_rate[ok], lam.real, rtol=1e-4)


def test_stepped_speed_windows_stay_inside_each_step():
    """Speed held 0.6 s at 40, 50, 60, 70 Hz; a 0.45X whirl appears at the 60 Hz step and
    grows at 3 1/s. No window straddles a step; the onset is the 60 Hz step and the growth
    rate at that constant speed is recovered."""
    from uqrotor.analysis.onset import speed_plateaus

    dwell, steps = 0.6, [40.0, 50.0, 60.0, 70.0]
    t = np.arange(0.0, dwell * len(steps), 1.0 / FS)
    f_run = np.array(steps)[np.minimum((t / dwell).astype(int), len(steps) - 1)]
    angle = 2 * np.pi * np.cumsum(f_run) / FS
    x = np.cos(angle) + 0.01 * np.random.default_rng(3).standard_normal(t.size)
    on = t >= 2 * dwell
    x = x + np.where(on, 0.4 * np.exp(3.0 * (t - 2 * dwell)), 0.0) * np.cos(
        _sub_phase(0.45 * f_run))
    assert [b - a for a, b in speed_plateaus(2 * np.pi * f_run)] == [int(dwell * FS)] * 4
    r = detect_instability_onset(t, x, 2 * np.pi * f_run, window_duration=0.2)
    assert set(np.round(r.speed / (2 * np.pi), 9)) <= set(steps)  # one speed per window
    assert r.detected and r.onset_speed / (2 * np.pi) == pytest.approx(60.0)
    assert r.onset_growth_rate == pytest.approx(3.0, rel=0.02)
    with pytest.raises(InvalidInputError, match="constant-speed pieces"):
        detect_instability_onset(t, x, 2 * np.pi * f_run, window_duration=0.7)


def test_a_slowly_decaying_start_transient_does_not_start_an_onset():
    """Constant 80 Hz with a 0.47X whirl-band component decaying at an equivalent damping
    ratio of 0.001 (the start transient of a mode just below its threshold): within the
    decay tolerance (0.002) every window is 'sustained', but nothing grows, so there is no
    onset; the same component once it grows (zeta -0.001) has one at the record start."""
    t = np.arange(0.0, 4.0, 1.0 / FS)
    f_run = np.full(t.size, 80.0)
    angle = 2 * np.pi * np.cumsum(f_run) / FS
    x = np.cos(angle) + 0.02 * np.random.default_rng(5).standard_normal(t.size)
    sigma = 0.001 * 2 * np.pi * 0.47 * 80.0
    sub = np.cos(0.47 * angle)
    r = detect_instability_onset(t, x + 2.0 * np.exp(-sigma * t) * sub, 2 * np.pi * f_run,
                                 window_duration=WINDOW)
    assert r.unstable.sum() >= 3 and not r.detected  # sustained windows, no growing run
    g = detect_instability_onset(t, x + 2.0 * np.exp(sigma * t) * sub, 2 * np.pi * f_run,
                                 window_duration=WINDOW)
    assert g.detected and g.onset_time == pytest.approx(g.time[0])
    assert g.onset_growth_rate == pytest.approx(sigma, rel=0.05)
