"""Onset speed of fluid-film instability from a run-up, and oil whirl / oil whip classification.

Method (per window of the record, :func:`detect_instability_onset`):

1. spectrum of the window: the **forward** part of the full spectrum of the orbit
   ``x + i y`` when both directions are given (whirl and whip are forward), else the
   amplitude spectrum of one signal (:mod:`uqrotor.analysis.spectra`, Hann window);
2. the largest sub-synchronous peak in ``(min_ratio, max_ratio) x`` running frequency
   (:func:`uqrotor.analysis.spectra.detect_subsynchronous`), the 1X amplitude (largest bin
   within 1.5 bins of the running frequency) and a noise floor (median amplitude of the
   sub-synchronous band);
3. a window is **unstable** when the sub-synchronous peak exceeds
   ``max(relative_threshold * A_1X, noise_factor * noise, min_amplitude)``; the onset is
   the first window of the first run of ``sustain`` consecutive unstable windows;
4. every unstable window is labelled: **whip** when the sub-synchronous frequency stays
   locked (local slope ``d f_sub / d f_run`` below ``lock_slope``) and, if a
   ``natural_frequency`` is given, lies within ``whip_tolerance`` of it, or, at constant
   speed, when it is near the natural frequency but below the whirl band; otherwise
   **whirl** (frequency tracking the speed, ratio typically 0.4-0.5).

``classification`` is the label of the first sustained unstable run (the kind of instability
at the onset); ``whirl_onset_speed`` and ``whip_onset_speed`` give the first sustained run of
each kind (paper 004: whirl near 4775 rpm, whip above 6000 rpm in one run-up).
Speeds rad/s, frequencies Hz, times s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uqrotor.analysis.orbits import location_signal
from uqrotor.analysis.spectra import (
    _check_same_length,
    _check_signal,
    _window_starts,
    compute_amplitude_spectrum,
    compute_full_spectrum,
    detect_subsynchronous,
    sampling_rate_from_time,
)
from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_int, check_nonnegative, check_positive, check_range

__all__ = ["CLASSIFICATIONS", "InstabilityOnset", "detect_instability_onset",
           "detect_onset_in_dataset", "classify_subsynchronous"]

#: Labels used for windows and for the overall classification.
CLASSIFICATIONS = ("none", "whirl", "whip")
_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class InstabilityOnset:
    """Result of :func:`detect_instability_onset`.

    Attributes
    ----------
    detected : bool
        True if a sustained unstable run was found.
    onset_speed, onset_time : float
        Mean speed (rad/s) and centre time (s) of the first window of the first sustained
        unstable run; NaN if none.
    classification : str
        ``"whirl"``, ``"whip"`` or ``"none"``: the kind at the onset.
    whirl_onset_speed, whip_onset_speed : float
        First sustained run of each kind, rad/s (NaN if absent).
    time, speed : ndarray
        Window centre times (s) and mean speeds (rad/s).
    subsynchronous_frequency, subsynchronous_ratio, subsynchronous_amplitude : ndarray
        Largest sub-synchronous peak per window (NaN / 0 when none).
    synchronous_amplitude, noise_floor, threshold : ndarray
        1X amplitude, noise floor and the detection threshold per window (signal unit).
    unstable : ndarray of bool
    label : ndarray of str
        ``"none"``, ``"whirl"`` or ``"whip"`` per window.
    """

    detected: bool
    onset_speed: float
    onset_time: float
    classification: str
    whirl_onset_speed: float
    whip_onset_speed: float
    time: np.ndarray
    speed: np.ndarray
    subsynchronous_frequency: np.ndarray
    subsynchronous_ratio: np.ndarray
    subsynchronous_amplitude: np.ndarray
    synchronous_amplitude: np.ndarray
    noise_floor: np.ndarray
    threshold: np.ndarray
    unstable: np.ndarray
    label: np.ndarray

    @property
    def onset_speed_rpm(self) -> float:
        """Onset speed, rev/min (NaN if none)."""
        return self.onset_speed * 60.0 / _TWO_PI

    @property
    def whirl_onset_speed_rpm(self) -> float:
        """First sustained whirl, rev/min."""
        return self.whirl_onset_speed * 60.0 / _TWO_PI

    @property
    def whip_onset_speed_rpm(self) -> float:
        """First sustained whip, rev/min."""
        return self.whip_onset_speed * 60.0 / _TWO_PI


def classify_subsynchronous(running_frequency, subsynchronous_frequency, *,
                            natural_frequency: float | None = None,
                            whirl_band: tuple[float, float] = (0.35, 0.55),
                            whip_tolerance: float = 0.1, lock_slope: float = 0.15,
                            neighbours: int = 2) -> np.ndarray:
    """Label sub-synchronous windows ``"whirl"`` or ``"whip"`` (NaN frequency -> ``"none"``).

    Parameters
    ----------
    running_frequency, subsynchronous_frequency : array_like
        Per window, Hz (same length; NaN where no sub-synchronous peak).
    natural_frequency : float, optional
        First natural frequency of the rotor-bearing system, Hz. Without it, locking alone
        (a frequency that stops following the speed) means whip.
    whirl_band : (float, float), optional
        Frequency-ratio band of whirl. Default (0.35, 0.55).
    whip_tolerance : float, optional
        Relative distance to ``natural_frequency`` that counts as locked near it. Default 0.1.
    lock_slope : float, optional
        Local ``|d f_sub / d f_run|`` below which the frequency is locked. Default 0.15
        (whirl tracks with a slope near its ratio, ~0.45).
    neighbours : int, optional
        Windows on each side used for the local slope (least squares). Default 2.

    Returns
    -------
    ndarray of str
    """
    fr = np.asarray(running_frequency, dtype=float)
    fs = np.asarray(subsynchronous_frequency, dtype=float)
    if fr.shape != fs.shape or fr.ndim != 1:
        raise InvalidInputError(f"subsynchronous_frequency must have the shape of "
                                f"running_frequency {fr.shape}, got {fs.shape}")
    low, high = (float(v) for v in whirl_band)
    if not 0.0 < low < high < 1.0:
        raise InvalidInputError(f"whirl_band must be (low, high) with 0 < low < high < 1, got "
                                f"{whirl_band!r}")
    fn = None if natural_frequency is None else check_positive(
        "natural_frequency", natural_frequency, "Hz")
    tol = check_positive("whip_tolerance", whip_tolerance)
    lock = check_positive("lock_slope", lock_slope)
    k = check_int("neighbours", neighbours, minimum=1)
    labels = np.full(fr.size, "none", dtype=object)
    valid = np.isfinite(fs)
    for i in np.flatnonzero(valid):
        near = fn is not None and abs(fs[i] / fn - 1.0) <= tol
        ratio = fs[i] / fr[i]
        idx = [j for j in range(max(0, i - k), min(fr.size, i + k + 1)) if valid[j]]
        span = fr[idx].max() - fr[idx].min() if len(idx) > 1 else 0.0
        if span > 1e-3 * fr[i]:
            slope = np.polyfit(fr[idx], fs[idx], 1)[0]
            locked = abs(slope) < lock
            whip = locked and (fn is None or near)
        else:  # constant speed: no tracking information
            whip = near and ratio < low
        labels[i] = "whip" if whip else "whirl"
    return labels.astype(str)


def _first_run(mask: np.ndarray, length: int) -> int | None:
    count = 0
    for i, m in enumerate(mask):
        count = count + 1 if m else 0
        if count >= length:
            return i - length + 1
    return None


def detect_instability_onset(time, displacement_x, speed, displacement_y=None, *,
                             window_duration: float, overlap: float = 0.5,
                             natural_frequency: float | None = None,
                             relative_threshold: float = 0.5, noise_factor: float = 5.0,
                             min_amplitude: float = 0.0, sustain: int = 3,
                             min_ratio: float = 0.2, max_ratio: float = 0.9,
                             whirl_band: tuple[float, float] = (0.35, 0.55),
                             whip_tolerance: float = 0.1, lock_slope: float = 0.15,
                             window: str = "hann") -> InstabilityOnset:
    """Onset speed of a sub-synchronous instability in a run-up, and its kind.

    Parameters
    ----------
    time : array_like
        Uniform sample times, s.
    displacement_x : array_like
        Signal (e.g. journal x displacement), same length as ``time``.
    speed : array_like
        Rotor speed, rad/s, same length.
    displacement_y : array_like, optional
        Second direction: the forward full spectrum of ``x + i y`` is then used.
    window_duration : float
        Window length, s (several periods of the lowest sub-synchronous frequency; the speed
        should change little within one window).
    overlap : float, optional
        Window overlap fraction in [0, 1). Default 0.5.
    natural_frequency : float, optional
        First natural frequency (Hz) for whip detection.
    relative_threshold : float, optional
        Sub-synchronous amplitude over 1X amplitude above which a window is unstable.
        Default 0.5.
    noise_factor : float, optional
        Multiple of the noise floor the peak must exceed. Default 5.
    min_amplitude : float, optional
        Absolute floor for the peak (signal unit). Default 0.
    sustain : int, optional
        Consecutive unstable windows required. Default 3.
    min_ratio, max_ratio : float, optional
        Sub-synchronous search band as fractions of the running frequency. Default 0.2, 0.9.
    whirl_band, whip_tolerance, lock_slope
        See :func:`classify_subsynchronous`.
    window : str, optional
        Spectral window. Default ``"hann"``.

    Returns
    -------
    InstabilityOnset

    Examples
    --------
    >>> t = np.arange(0, 8, 1e-3)
    >>> w = 2 * np.pi * (20 + 10 * t)                      # 20 -> 100 Hz
    >>> ang = np.cumsum(w) * 1e-3
    >>> x = np.cos(ang) + np.where(t > 4, 1.5, 0) * np.cos(0.45 * ang)
    >>> r = detect_instability_onset(t, x, w, window_duration=0.5)
    >>> r.classification, round(r.onset_speed / (2 * np.pi))
    ('whirl', 60)
    """
    t = _check_signal("time", time)
    fs = sampling_rate_from_time(t)
    x = _check_signal("displacement_x", displacement_x)
    _check_same_length("displacement_x", x, "time", t.size)
    omega = _check_signal("speed", speed)
    _check_same_length("speed", omega, "time", t.size)
    y = None
    if displacement_y is not None:
        y = _check_signal("displacement_y", displacement_y)
        _check_same_length("displacement_y", y, "time", t.size)
    rel = check_nonnegative("relative_threshold", relative_threshold)
    nf = check_nonnegative("noise_factor", noise_factor)
    amin = check_nonnegative("min_amplitude", min_amplitude)
    n_sustain = check_int("sustain", sustain, minimum=1)
    upper = check_range("max_ratio", max_ratio, 0.0, 1.0, low_inclusive=False)
    lower = check_range("min_ratio", min_ratio, 0.0, upper, high_inclusive=False)
    starts, n_window = _window_starts(t.size, fs, window_duration, overlap)
    m = starts.size
    centre = t[starts] + 0.5 * (n_window - 1) / fs
    w_mean = np.array([omega[s:s + n_window].mean() for s in starts])
    f_sub = np.full(m, np.nan)
    a_sub = np.zeros(m)
    a_1x = np.zeros(m)
    noise = np.zeros(m)
    for i, s in enumerate(starts):
        seg = slice(s, s + n_window)
        if y is None:
            sp = compute_amplitude_spectrum(x[seg], fs, window=window)
            freq, amp = sp.frequency, sp.amplitude
        else:
            sp = compute_full_spectrum(x[seg], y[seg], fs, window=window)
            freq, amp = sp.frequency, sp.forward
        fr = w_mean[i] / _TWO_PI
        if fr <= 0.0:
            continue
        df = freq[1] - freq[0]
        near_1x = np.abs(freq - fr) <= 1.5 * df
        a_1x[i] = float(amp[near_1x].max()) if near_1x.any() else 0.0
        band = (freq > lower * fr) & (freq < upper * fr)
        noise[i] = float(np.median(amp[band])) if band.sum() >= 3 else 0.0
        if band.sum() < 3:
            continue
        peak = detect_subsynchronous(freq, amp, fr, max_ratio=upper, min_ratio=lower,
                                     window=window)
        if peak.found:
            f_sub[i], a_sub[i] = peak.frequency, peak.amplitude
    threshold = np.maximum(np.maximum(rel * a_1x, nf * noise), amin)
    unstable = np.isfinite(f_sub) & (a_sub > threshold) & (a_sub > 0.0)
    f_run = w_mean / _TWO_PI
    labels = np.full(m, "none", dtype=object)
    if unstable.any():
        sub = np.where(unstable, f_sub, np.nan)
        labels = classify_subsynchronous(
            f_run, sub, natural_frequency=natural_frequency, whirl_band=whirl_band,
            whip_tolerance=whip_tolerance, lock_slope=lock_slope).astype(object)
    labels = labels.astype(str)
    start = _first_run(unstable, n_sustain)
    if start is None:
        onset_speed = onset_time = float("nan")
        kind = "none"
    else:
        onset_speed, onset_time = float(w_mean[start]), float(centre[start])
        run = labels[start:start + n_sustain]
        kind = "whip" if np.sum(run == "whip") > np.sum(run == "whirl") else "whirl"
    onsets = {}
    for name in ("whirl", "whip"):
        i = _first_run(labels == name, n_sustain)
        onsets[name] = float("nan") if i is None else float(w_mean[i])
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(f_run > 0, f_sub / f_run, np.nan)
    return InstabilityOnset(
        detected=start is not None, onset_speed=onset_speed, onset_time=onset_time,
        classification=kind, whirl_onset_speed=onsets["whirl"],
        whip_onset_speed=onsets["whip"], time=centre, speed=w_mean,
        subsynchronous_frequency=f_sub, subsynchronous_ratio=ratio,
        subsynchronous_amplitude=a_sub, synchronous_amplitude=a_1x, noise_floor=noise,
        threshold=threshold, unstable=unstable, label=labels)


def detect_onset_in_dataset(ds, location=None, *, window_duration: float | None = None,
                            natural_frequency: float | None = None,
                            **options) -> InstabilityOnset:
    """:func:`detect_instability_onset` on a ``transient/1`` dataset (e.g. a run-up).

    Parameters
    ----------
    ds : xr.Dataset
        ``transient/1`` dataset (``speed``, and ``journal_position`` or ``displacement``).
    location : str or int, optional
        Bearing name (journal orbit relative to the bush; default: the first bearing) or node.
    window_duration : float, optional
        Window length, s. Default: 16 periods of half the mean running frequency (enough
        bins to separate 0.5X from 1X and 0.4X), capped at a quarter of the record.
    natural_frequency : float, optional
        First natural frequency, Hz, for whip detection.
    **options
        Further keyword arguments of :func:`detect_instability_onset`.
    """
    if "speed" not in ds or "time" not in ds.dims:
        raise InvalidInputError("ds must be a transient/1 dataset with time and speed, got "
                                f"variables {list(ds.data_vars)}")
    da, _ = location_signal(ds, location)
    t = ds["time"].values
    speed = ds["speed"].values
    if window_duration is None:
        f_half = 0.5 * float(np.mean(np.abs(speed))) / _TWO_PI
        if not f_half > 0.0:
            raise InvalidInputError("speed must be non-zero on average to choose a window, "
                                    "got a record at rest; give window_duration")
        window_duration = min(16.0 / f_half, 0.25 * (t[-1] - t[0]))
    return detect_instability_onset(t, da.sel(direction="x").values, speed,
                                    da.sel(direction="y").values,
                                    window_duration=window_duration,
                                    natural_frequency=natural_frequency, **options)
