"""Order tracking of a run-up: what a rig engineer's data reduction does to the time series.

From probe signals, the shaft angle (a keyphasor) and the speed, per **speed bin**: the 1X
vector of every probe (against the shaft angle), the dc (gap) reading, the dominant
sub-synchronous frequency and its amplitude per probe; over the run the onset speed; as a
``measurement/2`` run (:mod:`uqrotor.diagnosis.measurement`).

==================================  ========================================================
name                                job
==================================  ========================================================
:func:`shaft_angle_from_keyphasor`  shaft angle history from once-per-turn pulse times
:func:`track_bins`                  1X, dc, sub-synchronous per probe and speed bin
:func:`onset_from_bins`             onset speed: sub-synchronous amplitude above a level
:func:`tracked_run`                 :class:`TrackedBins` -> ``measurement/2`` run
:func:`track_transient`             a ``transient/1`` dataset (uqrotor's run-ups) -> run
==================================  ========================================================

**The window.** Bin ``k`` is centred at the instant the speed passes ``speed_bins[k]``; it
spans ``revolutions`` whole shaft revolutions, centred on that instant in shaft angle, and
is weighted by a Hann window *in the shaft angle*:
``X = 2 int w(theta) x e^{-i theta} dtheta / int w dtheta`` and
``dc = int w x dtheta / int w dtheta`` (trapezoid rule on the samples' own angles, so no
resampling). Over whole revolutions with a Hann window the 1X, 2X ... and the dc of a
stationary signal are separated exactly (the window's transform vanishes at every
non-zero whole order), and the 1X follows the angle exactly even while the speed changes.
The phase is the lag behind ``theta = 0 (mod 2 pi)``: with the model-frame shaft angle
(``transient/1``'s ``shaft_angle``, or :func:`shaft_angle_from_keyphasor` with the
keyphasor's and notch's angles) the vectors are in the model reference.

**Ramp error.** During a ramp the steady-state 1X vector ``X(Omega)`` changes across the
window; the estimate is its Hann-weighted mean,
``X(Omega_c) + 0.01634 dOmega^2 X''(Omega_c)`` to second order, ``dOmega`` the speed change
across the window (``(1/12 - 1/(2 pi^2)) / 2 = 0.01634``; the first-order term cancels by
symmetry). ``TrackedBins.speed_change`` reports ``dOmega`` per bin. At the peak of a resonance of
half-power width ``b`` [rad/s] (``X = X_0 / (1 + 2 i (Omega - Omega_0) / b)``, so
``X'' = -8 X_0 / b^2``) the amplitude comes out low by ``0.131 (dOmega / b)^2``: 13 % for
``dOmega = b``, 1.2 % for ``dOmega = 0.3 b``. Choose
``revolutions`` and the ramp rate so that ``dOmega`` is well below the narrowest resonance
width. (The rig's own transient lag behind the steady state through a resonance is
physics, not a tracking error; it is in the signal.)

**Sub-synchronous.** In the same time span (``subsync_revolutions`` revolutions, default
``revolutions``) the tracked dc and 1X are removed from each probe signal, the Hann
amplitude spectra are taken, the largest peak of their root-sum-square in
``(min_ratio, max_ratio) x`` the running frequency is the bin's sub-synchronous frequency
(Hann-interpolated, :func:`uqrotor.analysis.spectra.detect_subsynchronous`); each probe's
complex amplitude at it comes from a Hann-weighted demodulation in time, and the 1X and dc
are then tracked again with that component subtracted (a large whirl would otherwise leak
into the 1X through the window's sidelobes: ``1 / (pi d (d^2 - 1))`` at ``d`` bins, 0.4 %
for a 0.45X whirl in 8 revolutions; after the subtraction 1e-5 for a steady whirl, 0.2 %
while it grows). A peak below ``subsync_floor`` [m] is no component (NaN).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from uqrotor.analysis.spectra import compute_amplitude_spectrum, detect_subsynchronous
from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_int, check_positive, check_range

__all__ = ["TrackedBins", "shaft_angle_from_keyphasor", "track_bins", "onset_from_bins",
           "tracked_run", "track_transient", "RAMP_BIAS_COEFFICIENT"]

_TWO_PI = 2.0 * math.pi
#: X_est - X(Omega_c) = RAMP_BIAS_COEFFICIENT * dOmega^2 * X''(Omega_c) (Hann in angle)
RAMP_BIAS_COEFFICIENT = 0.5 * (1.0 / 12.0 - 1.0 / (2.0 * math.pi ** 2))


@dataclass(frozen=True)
class TrackedBins:
    """Order-tracked readings per speed bin.

    Attributes
    ----------
    speed : ndarray (n_bin,)
        Bin speeds [rad/s] (the speed at each window's centre).
    time : ndarray (n_bin,)
        Window centre times [s].
    response_1x : ndarray (n_bin, n_probe) complex
        1X vectors ``A exp(-i lag)`` [signal unit, zero-to-peak].
    dc : ndarray (n_bin, n_probe)
        Window-weighted mean of each signal [signal unit].
    subsync_freq : ndarray (n_bin,)
        Dominant sub-synchronous frequency [Hz], NaN where none.
    subsync_amp : ndarray (n_bin, n_probe)
        Its zero-to-peak amplitude per probe, NaN where none.
    subsync_phasor : ndarray (n_bin, n_probe) complex
        Its complex amplitude ``A exp(i p)`` per probe (``A cos(2 pi f (t - t_c) + p)``,
        ``t_c`` the span's mid time), NaN where none: linear in the signal, so readings
        along other sensing angles follow by projection.
    speed_change : ndarray (n_bin,)
        Speed change across each 1X window [rad/s] (the ramp-error scale).
    revolutions : int
        Revolutions per 1X window.
    """

    speed: np.ndarray
    time: np.ndarray
    response_1x: np.ndarray
    dc: np.ndarray
    subsync_freq: np.ndarray
    subsync_amp: np.ndarray
    subsync_phasor: np.ndarray
    speed_change: np.ndarray
    revolutions: int


def shaft_angle_from_keyphasor(time, pulse_times, *, keyphasor_angle: float = 0.0,
                               notch_angle: float = 0.0) -> np.ndarray:
    """Shaft angle [rad] at ``time`` from the once-per-turn pulse times.

    At pulse ``k`` the notch (rotor angle ``notch_angle``) passes the keyphasor (stator
    angle ``keyphasor_angle``), so the rotor reference mark is at
    ``keyphasor_angle - notch_angle + 2 pi k``; between pulses the angle is the not-a-knot
    cubic spline through the pulses (exact for a constant speed and for a linear ramp; a
    linear interpolation would bias the angle by ``alpha T_rev^2 / 12`` on average during a
    ramp ``alpha``), extrapolated by the end pieces for at most one revolution beyond the
    first / last pulse. Angles in the model frame (rad, rotation counter-clockwise from +x
    seen from the drive end).

    Parameters
    ----------
    time : array_like
        Sample times [s], increasing.
    pulse_times : array_like
        Pulse times [s], strictly increasing, at least two.
    keyphasor_angle, notch_angle : float
        [rad].

    Returns
    -------
    ndarray
        Unwrapped shaft angle at each ``time`` [rad].
    """
    t = np.asarray(time, dtype=float)
    p = np.asarray(pulse_times, dtype=float)
    if p.ndim != 1 or p.size < 2 or not np.all(np.isfinite(p)) or np.any(np.diff(p) <= 0):
        raise InvalidInputError(f"pulse_times must hold at least two strictly increasing "
                                f"finite times [s], got {p!r}")
    if t.ndim != 1 or not np.all(np.isfinite(t)):
        raise InvalidInputError("time must be a 1-D array of finite times [s]")
    from scipy.interpolate import CubicSpline

    a0 = float(keyphasor_angle) - float(notch_angle)
    angles = a0 + _TWO_PI * np.arange(p.size)
    if t.size and (t[0] < 2 * p[0] - p[1] or t[-1] > 2 * p[-1] - p[-2]):
        raise InvalidInputError(
            f"time must lie within one revolution of the pulses ({2 * p[0] - p[1]:.6g} to "
            f"{2 * p[-1] - p[-2]:.6g} s), got {t[0]:.6g} to {t[-1]:.6g} s")
    if p.size < 4:          # too few for a spline: the mean speed
        return angles[0] + (t - p[0]) * (angles[-1] - angles[0]) / (p[-1] - p[0])
    out = CubicSpline(p, angles, bc_type="not-a-knot", extrapolate=True)(t)
    if np.any(np.diff(out) <= 0):
        raise InvalidInputError("pulse_times give a shaft angle that is not increasing (a "
                                "missing or spurious pulse?)")
    return out


def _check_inputs(time, signals, shaft_angle, speed):
    t = np.asarray(time, dtype=float)
    x = np.asarray(signals, dtype=float)
    if x.ndim == 1:
        x = x[:, None]
    th = np.asarray(shaft_angle, dtype=float)
    w = np.asarray(speed, dtype=float)
    n = t.size
    if t.ndim != 1 or n < 16:
        raise InvalidInputError(f"time must be 1-D with at least 16 samples, got shape "
                                f"{t.shape}")
    if np.any(np.diff(t) <= 0):
        raise InvalidInputError("time must be strictly increasing")
    for name, arr, shape in (("signals", x, (n, x.shape[1] if x.ndim == 2 else 0)),
                             ("shaft_angle", th, (n,)), ("speed", w, (n,))):
        if arr.shape != shape or not np.all(np.isfinite(arr)):
            raise InvalidInputError(f"{name} must be finite with shape {shape} (time has "
                                    f"{n} samples), got shape {arr.shape}")
    if np.any(np.diff(th) <= 0):
        raise InvalidInputError("shaft_angle must be strictly increasing (unwrapped, "
                                "rotation in the model sense)")
    if np.any(w <= 0):
        raise InvalidInputError("speed must be > 0 rad/s at every sample")
    return t, x, th, w


def _crossing(speed: np.ndarray, target: float) -> float | None:
    """Fractional sample index where ``speed`` first reaches ``target`` (None if never); on
    a constant-speed stretch at ``target``, its middle."""
    s = speed - target
    tol = 1e-12 * abs(target)
    zero = np.abs(s) <= tol
    idx = np.nonzero(((s[:-1] < 0) & (s[1:] > 0)) | ((s[:-1] > 0) & (s[1:] < 0)))[0]
    first_zero = int(np.argmax(zero)) if np.any(zero) else None
    if first_zero is not None and (idx.size == 0 or first_zero <= idx[0]):
        end = first_zero
        while end + 1 < s.size and zero[end + 1]:
            end += 1
        return 0.5 * (first_zero + end)
    if idx.size == 0:
        return None
    i = int(idx[0])
    return i + float(s[i] / (s[i] - s[i + 1]))


def _angle_weights(theta: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Trapezoid-in-angle Hann weights of the samples (zero outside [lo, hi])."""
    w = np.where((theta >= lo) & (theta <= hi),
                 np.sin(math.pi * (theta - lo) / (hi - lo)) ** 2, 0.0)
    d = np.zeros_like(theta)
    d[1:-1] = 0.5 * (theta[2:] - theta[:-2])
    d[0], d[-1] = 0.5 * (theta[1] - theta[0]), 0.5 * (theta[-1] - theta[-2])
    return w * d


def track_bins(time, signals, shaft_angle, speed, speed_bins, *, revolutions: int = 8,
               subsync_revolutions: int | None = None, min_ratio: float = 0.1,
               max_ratio: float = 0.9, subsync_floor: float = 0.0) -> TrackedBins:
    """Order-track probe signals in speed bins (see the module docstring for the method).

    Parameters
    ----------
    time : (n_t,) array_like
        Sample times [s], increasing (uniform in time or, e.g., in shaft angle: the
        sub-synchronous spectrum interpolates onto a uniform time grid of its span).
    signals : (n_t, n_probe) array_like
        Probe signals [m or any unit].
    shaft_angle : (n_t,) array_like
        Unwrapped shaft angle [rad] (model reference: see the module docstring).
    speed : (n_t,) array_like
        Speed [rad/s], > 0.
    speed_bins : array_like
        Bin speeds [rad/s]; each must be crossed by the run with a whole window
        (``revolutions`` revolutions, and the sub-synchronous span) inside the record.
    revolutions : int
        Revolutions per 1X window (>= 2).
    subsync_revolutions : int, optional
        Revolutions of the sub-synchronous span (default ``revolutions``).
    min_ratio, max_ratio : float
        Sub-synchronous band as fractions of the running frequency.
    subsync_floor : float
        Smallest sub-synchronous peak counted as a component [signal unit].

    Returns
    -------
    TrackedBins

    Raises
    ------
    InvalidInputError
        Bad arrays, or a bin the record does not cover with a whole window.
    """
    t, x, th, w = _check_inputs(time, signals, shaft_angle, speed)
    n_rev = check_int("revolutions", revolutions, minimum=2)
    n_sub = n_rev if subsync_revolutions is None else check_int(
        "subsync_revolutions", subsync_revolutions, minimum=2)
    lo_r = check_range("min_ratio", min_ratio, 0.0, 1.0, low_inclusive=False)
    hi_r = check_range("max_ratio", max_ratio, lo_r, 1.0, low_inclusive=False)
    floor = float(subsync_floor)
    if not (math.isfinite(floor) and floor >= 0):
        raise InvalidInputError(f"subsync_floor must be >= 0, got {subsync_floor!r}")
    bins = np.atleast_1d(np.asarray(speed_bins, dtype=float))
    if bins.ndim != 1 or not np.all(np.isfinite(bins)) or np.any(bins <= 0):
        raise InvalidInputError(f"speed_bins must be finite speeds > 0 rad/s, got {bins!r}")
    n_b, n_p = bins.size, x.shape[1]
    out = {k: np.full((n_b, n_p), np.nan) for k in ("dc", "amp")}
    x1 = np.full((n_b, n_p), np.nan + 0j)
    zsub = np.full((n_b, n_p), np.nan + 0j)
    freq = np.full(n_b, np.nan)
    t_c, dw = np.empty(n_b), np.empty(n_b)
    for k, target in enumerate(bins):
        c = _crossing(w, target)
        if c is None:
            raise InvalidInputError(f"speed_bins[{k}] = {target:.6g} rad/s is never reached "
                                    f"(record {w.min():.6g}-{w.max():.6g} rad/s)")
        i = int(c)
        f = c - i
        theta_c = th[i] + f * (th[min(i + 1, th.size - 1)] - th[i])
        t_c[k] = t[i] + f * (t[min(i + 1, t.size - 1)] - t[i])
        half = math.pi * n_rev
        lo, hi = theta_c - half, theta_c + half
        half_s = math.pi * n_sub
        if lo < th[0] or hi > th[-1] or theta_c - half_s < th[0] or theta_c + half_s > th[-1]:
            raise InvalidInputError(
                f"speed_bins[{k}] = {target:.6g} rad/s: the record does not hold "
                f"{max(n_rev, n_sub)} whole revolutions around it; move the bin inward")
        sel = np.nonzero((th >= lo - 1e-12) & (th <= hi + 1e-12))[0]
        sl = slice(max(sel[0] - 1, 0), min(sel[-1] + 2, th.size))
        qw = _angle_weights(th[sl], lo, hi)
        norm = qw.sum()
        e = np.exp(-1j * th[sl])
        seg = x[sl]
        x1[k] = 2.0 * (qw[:, None] * seg * e[:, None]).sum(axis=0) / norm
        out["dc"][k] = (qw[:, None] * seg).sum(axis=0) / norm
        ws = w[sl][qw > 0]
        dw[k] = float(ws.max() - ws.min())
        # sub-synchronous: residual after the tracked dc and 1X, Hann in time
        ss = np.nonzero((th >= theta_c - half_s) & (th <= theta_c + half_s))[0]
        if ss.size < 16:
            continue
        # on a uniform time grid of the span (samples may be uniform in angle instead)
        tu = np.linspace(t[ss[0]], t[ss[-1]], ss.size)
        fs = (ss.size - 1) / (t[ss[-1]] - t[ss[0]])
        thu = np.interp(tu, t[ss], th[ss])
        xu = np.column_stack([np.interp(tu, t[ss], x[ss, j]) for j in range(n_p)])
        resid = (xu - out["dc"][k][None, :]
                 - np.real(x1[k][None, :] * np.exp(1j * thu)[:, None]))
        spectra = [compute_amplitude_spectrum(resid[:, j], fs, window="hann",
                                              detrend="linear") for j in range(n_p)]
        rss = np.sqrt(sum(s.amplitude ** 2 for s in spectra))
        peak = detect_subsynchronous(spectra[0].frequency, rss, target / _TWO_PI,
                                     max_ratio=hi_r, min_ratio=lo_r, amplitude_floor=floor)
        if not peak.found:
            continue
        freq[k] = peak.frequency
        # its complex amplitude per probe (Hann-weighted demodulation in time over the span),
        # then the 1X and dc again without it: removes the window's sidelobe leak of a
        # large whirl into the 1X (1/(pi d (d^2 - 1)) at d bins, 0.4 % at 8 revolutions)
        tt = tu - tu.mean()
        hw = np.sin(math.pi * np.arange(ss.size) / (ss.size - 1)) ** 2
        ez = np.exp(-2j * math.pi * peak.frequency * tt)
        z = 2.0 * (hw[:, None] * resid * ez[:, None]).sum(axis=0) / hw.sum()
        out["amp"][k] = np.abs(z)
        zsub[k] = z
        tw = t[sl] - tu.mean()
        clean = seg - np.real(z[None, :] * np.exp(2j * math.pi * peak.frequency * tw)[:, None])
        x1[k] = 2.0 * (qw[:, None] * clean * e[:, None]).sum(axis=0) / norm
        out["dc"][k] = (qw[:, None] * clean).sum(axis=0) / norm
    return TrackedBins(speed=bins.copy(), time=t_c, response_1x=x1, dc=out["dc"],
                       subsync_freq=freq, subsync_amp=out["amp"], subsync_phasor=zsub,
                       speed_change=dw,
                       revolutions=n_rev)


def onset_from_bins(bins: TrackedBins, threshold: float, *, persist: int = 2) -> float:
    """Instability onset speed [rad/s] from the tracked sub-synchronous amplitudes.

    The onset is the speed of the first bin from which the largest sub-synchronous
    amplitude over the probes exceeds ``threshold`` in ``persist`` consecutive bins (or in
    every remaining bin when fewer are left), interpolated linearly in amplitude between that
    bin and the one before it (the speed where the amplitude crosses ``threshold``). NaN
    when there is none.

    A level crossing comes after the linear stability threshold: above it the whirl grows
    from the ambient level at a rate that is zero at the threshold, so it takes a speed
    margin to become visible (6-9 % on the virtual Laval rig of ``tests/virtual_rig`` at
    0.5 %/s; its data reduction estimates the onset from the growth rates measured in speed
    dwells instead, ``tests/virtual_rig/runs.py``).

    Parameters
    ----------
    bins : TrackedBins
    threshold : float
        [signal unit], > 0; e.g. a few percent of the radial clearance.
    persist : int
        Consecutive bins needed (>= 1).
    """
    thr = check_positive("threshold", threshold)
    persist = check_int("persist", persist, minimum=1)
    amp = np.nanmax(np.where(np.isfinite(bins.subsync_amp), bins.subsync_amp, 0.0), axis=1)
    above = amp > thr
    n = amp.size
    for k in range(n):
        run = above[k:k + persist]
        if run.size and np.all(run):
            if k == 0:
                return float(bins.speed[0])
            a0, a1 = amp[k - 1], amp[k]
            f = (thr - a0) / (a1 - a0) if a1 > a0 else 1.0
            return float(bins.speed[k - 1] + f * (bins.speed[k] - bins.speed[k - 1]))
    return float("nan")


def tracked_run(bins: TrackedBins, probes: Sequence[Mapping[str, Any]], *, noise_1x,
                noise_dc_gap: float | None = None, noise_subsync_freq: float | None = None,
                onset_speed: float | None = None, noise_onset_speed: float | None = None,
                include: Sequence[str] = ("dc", "subsync"), **run_kwargs):
    """A ``measurement/2`` run from tracked bins (signals in m, angles in the model frame).

    Parameters
    ----------
    bins : TrackedBins
    probes : sequence of dict
        ``{name, position [m], angle_deg, housing}`` per signal column.
    noise_1x, noise_dc_gap, noise_subsync_freq, noise_onset_speed
        Stated 1-sigma noise (m, m, Hz, rad/s) for :func:`~uqrotor.diagnosis.measurement.
        run_dataset`.
    onset_speed : float, optional
        [rad/s] (e.g. :func:`onset_from_bins`); NaN = none in the range.
    include : sequence of {"dc", "subsync"}
        Optional readings to keep.
    **run_kwargs
        Passed on (``run``, ``added_unbalances``, ``slow_roll_max_rpm``, ...).
    """
    from uqrotor.diagnosis.measurement import run_dataset

    for item in include:
        if item not in ("dc", "subsync"):
            raise InvalidInputError(f"include must hold 'dc' and/or 'subsync', got {item!r}")
    kw: dict[str, Any] = dict(run_kwargs)
    if "dc" in include:
        kw.update(dc_gap=bins.dc, noise_dc_gap=noise_dc_gap)
    if "subsync" in include and np.any(np.isfinite(bins.subsync_freq)):
        kw.update(subsync_freq=bins.subsync_freq, subsync_amp=bins.subsync_amp,
                  noise_subsync_freq=noise_subsync_freq)
    if onset_speed is not None:
        kw.update(onset_speed=onset_speed,
                  noise_onset_speed=noise_onset_speed if math.isfinite(onset_speed)
                  else noise_onset_speed)
    return run_dataset(bins.speed, probes, bins.response_1x, noise_1x=noise_1x, **kw)


def track_transient(ds, probes: Sequence[Mapping[str, Any]], speed_bins, *,
                    revolutions: int = 8, **kwargs) -> TrackedBins:
    """Order-track a uqrotor ``transient/1`` run-up at given probes.

    Parameters
    ----------
    ds : xarray.Dataset
        ``transient/1`` (``time``, ``speed``, ``shaft_angle``, ``displacement`` over
        ``node``, ``journal_position`` over ``bearing``).
    probes : sequence of dict
        ``{name, location, angle_deg}``: ``location`` a bearing name (the journal relative
        to its bush, i.e. a probe on that housing) or a node name (absolute); the probe
        reads ``x cos(a) + y sin(a)``.
    speed_bins : array_like
        [rad/s].
    revolutions : int
    **kwargs
        Passed to :func:`track_bins`.

    Returns
    -------
    TrackedBins
    """
    from uqrotor.analysis.orbits import location_signal

    if ds.attrs.get("uqrotor_schema") != "transient/1":
        raise InvalidInputError(f"ds must be a transient/1 dataset, got schema "
                                f"{ds.attrs.get('uqrotor_schema')!r}")
    cols = []
    for i, p in enumerate(probes):
        if "location" not in p or "angle_deg" not in p:
            raise InvalidInputError(f"probes[{i}] must have location and angle_deg, got {p!r}")
        disp, _ = location_signal(ds, p["location"])
        a = math.radians(float(p["angle_deg"]))
        xy = disp.transpose("time", "direction").values
        cols.append(xy[:, 0] * math.cos(a) + xy[:, 1] * math.sin(a))
    return track_bins(ds["time"].values, np.column_stack(cols), ds["shaft_angle"].values,
                      ds["speed"].values, speed_bins, revolutions=revolutions, **kwargs)
