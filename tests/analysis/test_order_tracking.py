"""Order tracking: signals of known content, the ramp error formula, keyphasor, onset."""

from __future__ import annotations

import math

import numpy as np
import pytest
import xarray as xr

from uqrotor.analysis.order_tracking import (
    RAMP_BIAS_COEFFICIENT,
    onset_from_bins,
    shaft_angle_from_keyphasor,
    track_bins,
    track_transient,
    tracked_run,
)
from uqrotor.diagnosis.measurement import complex_1x
from uqrotor.errors import InvalidInputError

FS = 4000.0


def _ramp(w0, w1, duration, fs=FS):
    t = np.arange(int(duration * fs)) / fs
    alpha = (w1 - w0) / duration
    w = w0 + alpha * t
    th = w0 * t + 0.5 * alpha * t ** 2
    return t, w, th, alpha


def test_stationary_signal_is_separated_exactly():
    w = 2 * math.pi * 25.0
    t = np.arange(int(4.0 * FS)) / FS
    th = w * t + 0.3
    x1 = 3e-5 * np.exp(-1j * 0.7)
    x2 = 1e-5 * np.exp(-1j * 2.0)
    sub_f = 11.3                                           # Hz, 0.452 X
    s = (4e-5 + np.real(x1 * np.exp(1j * th)) + np.real(x2 * np.exp(2j * th))
         + 6e-6 * np.cos(2 * math.pi * sub_f * t + 0.4))
    sig = np.column_stack([s, -s])
    b = track_bins(t, sig, th, np.full(t.size, w), [w], revolutions=16,
                   subsync_revolutions=64)
    # 1X and dc: 2X and dc exactly out (Hann over whole revolutions), the 0.45X sidelobe
    # leak of a 16-revolution Hann window at 8.8 bins is ~1/(pi 8.8 (8.8^2 - 1)) ~ 5e-4
    np.testing.assert_allclose(b.response_1x[0, 0], x1, atol=6e-6 * 1e-3)
    np.testing.assert_allclose(b.response_1x[0, 1], -x1, atol=6e-6 * 1e-3)
    assert b.dc[0, 0] == pytest.approx(4e-5, abs=6e-6 * 1e-3)
    # sub-synchronous: frequency within a tenth of the 0.39 Hz bin, Hann amplitude 2 %
    assert b.subsync_freq[0] == pytest.approx(sub_f, abs=0.04)
    np.testing.assert_allclose(b.subsync_amp[0], [6e-6, 6e-6], rtol=0.02)
    assert b.speed_change[0] == pytest.approx(0.0, abs=1e-9)


def _resonance(w, w0=2 * math.pi * 20.0, half_width=2 * math.pi * 1.0):
    """X(Omega) of a lightly damped mode: X0 / (1 + 2 i (Omega - Omega_0) / b)."""
    return 2e-5 * np.exp(-1j * 0.4) / (1 + 2j * (w - w0) / half_width)


def test_ramp_error_follows_the_second_order_formula():
    """A quasi-steady resonance swept by a ramp: the tracker returns the Hann-weighted
    mean of X(Omega) over the window, X(Omega_c) + 0.01634 dOmega^2 X''(Omega_c)."""
    t, w, th, alpha = _ramp(2 * math.pi * 10, 2 * math.pi * 30, 20.0)   # 1 Hz/s
    x = np.real(_resonance(w) * np.exp(1j * th))
    bins = 2 * math.pi * np.linspace(17.0, 23.0, 25)
    b = track_bins(t, x, th, w, bins, revolutions=16)
    h = 1e-3
    second = (_resonance(bins + h) - 2 * _resonance(bins) + _resonance(bins - h)) / h ** 2
    # dOmega = alpha * 2 pi N / Omega = 0.8 Hz x 2 pi at 20 Hz, 0.8 of the half-power width
    predicted = _resonance(bins) + RAMP_BIAS_COEFFICIENT * b.speed_change ** 2 * second
    err_raw = np.abs(b.response_1x[:, 0] - _resonance(bins))
    err_model = np.abs(b.response_1x[:, 0] - predicted)
    peak = int(np.argmin(np.abs(bins - 2 * math.pi * 20)))
    # at the peak the error is ~0.131 (dOmega/b)^2 = 8 % of the amplitude ...
    assert err_raw[peak] / abs(_resonance(bins[peak])) == pytest.approx(
        0.131 * (b.speed_change[peak] / (2 * math.pi)) ** 2, rel=0.25)
    # ... and the formula removes most of it (the rest is the fourth-order term)
    assert np.max(err_model / err_raw.max()) < 0.2
    assert b.speed_change[peak] == pytest.approx(alpha * 2 * math.pi * 16 / bins[peak],
                                                 rel=0.01)


def test_keyphasor_angle_gives_model_frame_phases():
    t, w, th_model, alpha = _ramp(2 * math.pi * 15, 2 * math.pi * 25, 6.0)
    w0 = w[0]
    key, notch = math.radians(70.0), math.radians(25.0)
    # pulse when the notch (rotor angle notch) passes the keyphasor: th + notch = key + 2 pi k
    k = np.arange(np.ceil((th_model[0] + notch - key) / (2 * math.pi)),
                  np.floor((th_model[-1] + notch - key) / (2 * math.pi)) + 1)
    target = key - notch + 2 * math.pi * k
    pulses = (-w0 + np.sqrt(w0 ** 2 + 2 * alpha * target)) / alpha   # th(t) = target
    th = shaft_angle_from_keyphasor(t, pulses, keyphasor_angle=key, notch_angle=notch)
    # the spline through the pulses is exact for a linear ramp (round-off only)
    inner = (t > pulses[0]) & (t < pulses[-1])
    assert np.max(np.abs(th[inner] - th_model[inner])) < 1e-9
    x1 = 1e-5 * np.exp(-1j * 1.1)
    sig = np.real(x1 * np.exp(1j * th_model))
    b = track_bins(t, sig, th, w, [2 * math.pi * 20.0], revolutions=8)
    assert abs(b.response_1x[0, 0] - x1) < 2e-3 * 1e-5


def test_onset_and_tracked_run():
    t, w, th, _ = _ramp(2 * math.pi * 10, 2 * math.pi * 40, 15.0)
    onset = 2 * math.pi * 30.0
    grow = np.clip((w - onset) / (2 * math.pi * 2.0), 0.0, 1.0)
    whirl = 2e-5 * grow * np.cos(2 * math.pi * 14.0 * t)
    x1 = 1e-5 * np.exp(-1j * 0.3)
    sig = np.column_stack([np.real(x1 * np.exp(1j * th)) + whirl,
                           np.real(1j * x1 * np.exp(1j * th)) + 0.5 * whirl])
    bins = 2 * math.pi * np.arange(12.0, 38.5, 1.0)
    b = track_bins(t, sig, th, w, bins, revolutions=8, subsync_floor=1e-7)
    assert np.isnan(b.subsync_freq[bins < onset - 2 * math.pi]).all()
    assert np.nanmax(np.abs(b.subsync_freq[bins > onset + 4 * math.pi] - 14.0)) < 0.5
    speed = onset_from_bins(b, threshold=2e-6)
    # 2e-6 of a 2e-5 ramp over 2 Hz is reached 0.2 Hz above the onset; the window
    # (8 revolutions, ~0.27 s at 30 Hz) smears it by under a bin of 1 Hz
    assert abs(speed / (2 * math.pi) - 30.2) < 1.0
    probes = [{"name": "a", "position": 0.0, "angle_deg": 0.0},
              {"name": "b", "position": 0.0, "angle_deg": 90.0}]
    run = tracked_run(b, probes, noise_1x=1e-7, noise_dc_gap=1e-7, noise_subsync_freq=0.2,
                      onset_speed=speed, noise_onset_speed=3.0, run="r")
    np.testing.assert_allclose(complex_1x(run)[:, 0], x1, atol=3e-8)
    assert float(run["onset_speed"]) == pytest.approx(speed)
    assert run["subsync_freq"].notnull().any()


def test_track_transient_reads_bearings_and_nodes():
    t, w, th, _ = _ramp(2 * math.pi * 10, 2 * math.pi * 20, 4.0)
    jx = np.real(1e-5 * np.exp(1j * th))
    jy = np.real(-1j * 1e-5 * np.exp(1j * th))            # forward circle
    ds = xr.Dataset(
        {"speed": ("time", w), "shaft_angle": ("time", th),
         "journal_position": (("time", "bearing", "direction"),
                              np.stack([jx, jy], axis=1)[:, None, :]),
         "displacement": (("time", "node", "direction"),
                          2 * np.stack([jx, jy], axis=1)[:, None, :])},
        coords={"time": t, "bearing": ["b1"], "node": ["disk"], "direction": ["x", "y"]},
        attrs={"uqrotor_schema": "transient/1"})
    probes = [{"location": "b1", "angle_deg": 90.0}, {"location": "disk", "angle_deg": 45.0}]
    b = track_transient(ds, probes, [2 * math.pi * 15.0])
    # a forward circle of radius r read at angle a: X = r exp(-i a)
    np.testing.assert_allclose(b.response_1x[0], [1e-5 * np.exp(-1j * math.pi / 2),
                                                  2e-5 * np.exp(-1j * math.pi / 4)],
                               atol=1e-11)


def test_errors():
    t, w, th, _ = _ramp(2 * math.pi * 10, 2 * math.pi * 20, 2.0)
    x = np.cos(th)
    with pytest.raises(InvalidInputError, match=r"speed_bins\[0\].*never reached"):
        track_bins(t, x, th, w, [2 * math.pi * 30.0])
    with pytest.raises(InvalidInputError, match=r"does not hold 8 whole revolutions"):
        track_bins(t, x, th, w, [2 * math.pi * 10.05])
    with pytest.raises(InvalidInputError, match=r"shaft_angle must be strictly increasing"):
        track_bins(t, x, -th, w, [2 * math.pi * 15.0])
    with pytest.raises(InvalidInputError, match=r"pulse_times must hold at least two"):
        shaft_angle_from_keyphasor(t, [0.1])
