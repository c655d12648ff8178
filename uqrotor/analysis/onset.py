"""Onset speed of fluid-film instability from a run-up, and oil whirl / oil whip classification.

A sub-synchronous component counts as an instability only when it is **self-excited**: at a
frequency consistent with oil whirl or oil whip, large enough to be seen, and growing or
sustained over consecutive windows. A decaying one (the free vibration left by a critical
passage, a start transient) is not an onset. Method (:func:`detect_instability_onset`;
design note ``docs/design/onset.md``):

1. windows of the record (never across a speed step of a stepped profile); per window the
   **forward** part of the full spectrum of the orbit ``x + i y`` (whirl and whip are
   forward), or the amplitude spectrum of one signal (:mod:`uqrotor.analysis.spectra`, Hann);
2. the largest sub-synchronous peak in ``(min_ratio, max_ratio) x`` running frequency, the 1X
   amplitude and a noise floor (median amplitude of the sub-synchronous band outside the
   peak's main lobe);
3. **frequency** (:func:`classify_subsynchronous`): *whirl* when the ratio lies in
   ``whirl_band`` (0.35-0.55: it tracks ~0.4-0.5X); *whip* when the frequency is locked
   (``|d f_sub / d f_run| < lock_slope``, or a constant speed) within ``whip_tolerance`` of the
   ``natural_frequency`` and the running speed is above about twice it (ratio
   ``<= max_whip_ratio``); anything else is ``"none"`` (e.g. 0.8X free vibration just above a
   critical);
4. **level**: the peak exceeds ``max(relative_threshold x A_1X, noise_factor x noise,
   min_amplitude)``;
5. **self-excitation**: the growth rate ``g = d ln A_sub / dt`` (least-squares slope of the log
   peak amplitude against the window centre time over ``2 sustain - 1`` windows centred on the
   window, within its run of windows that pass 3 and 4) is not a decay:
   ``g >= -decay_tolerance x 2 pi f_sub`` (an equivalent damping ratio of at most
   ``decay_tolerance``);
6. the onset is the first window of the first run of ``sustain`` consecutive windows that
   pass 3-5 and over which the amplitude grows (least-squares slope of ``ln A_sub`` >= 0:
   a component that only sustains within the decay tolerance, such as the slowly decaying
   start transient of a mode just below its threshold, does not start an onset); that slope
   is the growth rate at the onset.

``classification`` is the majority label of the onset run; ``whirl_onset_speed`` and
``whip_onset_speed`` give the first sustained run of each kind (paper 004: whirl near 4775 rpm,
whip above 6000 rpm in one run-up). Speeds rad/s, frequencies Hz, times s, growth rates 1/s.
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
           "detect_onset_in_dataset", "classify_subsynchronous", "speed_plateaus",
           "default_window_duration"]

#: Labels used for windows and for the overall classification.
CLASSIFICATIONS = ("none", "whirl", "whip")
_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class InstabilityOnset:
    """Result of :func:`detect_instability_onset`.

    Attributes
    ----------
    detected : bool
        True if a sustained self-excited run was found.
    onset_speed, onset_time : float
        Mean speed (rad/s) and centre time (s) of the first window of the first sustained
        self-excited run; NaN if none.
    classification : str
        ``"whirl"``, ``"whip"`` or ``"none"``: the kind at the onset.
    whirl_onset_speed, whip_onset_speed : float
        First sustained run of each kind, rad/s (NaN if absent).
    onset_growth_rate : float
        ``d ln A_sub / dt`` at the onset, 1/s (least-squares slope over the ``sustain``
        windows of the onset run); NaN if none.
    growth_rate_method : str
        How ``onset_growth_rate`` was estimated (window, hop, number of windows).
    time, speed : ndarray
        Window centre times (s) and mean speeds (rad/s).
    subsynchronous_frequency, subsynchronous_ratio, subsynchronous_amplitude : ndarray
        Largest sub-synchronous peak per window (NaN / 0 when none).
    synchronous_amplitude, noise_floor, threshold : ndarray
        1X amplitude, noise floor and the detection level per window (signal unit).
    growth_rate : ndarray
        Local growth rate of the sub-synchronous amplitude per window, 1/s (NaN outside runs
        of windows that pass the frequency and level tests).
    unstable : ndarray of bool
        Window passes the frequency, level and self-excitation tests.
    label : ndarray of str
        ``"none"``, ``"whirl"`` or ``"whip"`` per window (frequency test of windows above
        the level).
    """

    detected: bool
    onset_speed: float
    onset_time: float
    classification: str
    whirl_onset_speed: float
    whip_onset_speed: float
    onset_growth_rate: float
    growth_rate_method: str
    time: np.ndarray
    speed: np.ndarray
    subsynchronous_frequency: np.ndarray
    subsynchronous_ratio: np.ndarray
    subsynchronous_amplitude: np.ndarray
    synchronous_amplitude: np.ndarray
    noise_floor: np.ndarray
    threshold: np.ndarray
    growth_rate: np.ndarray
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
                            max_whip_ratio: float = 0.6, neighbours: int = 2) -> np.ndarray:
    """Label sub-synchronous windows ``"whirl"``, ``"whip"`` or ``"none"`` by frequency.

    Whip: locked (local ``|d f_sub / d f_run| < lock_slope`` in a run-up; any window at
    constant speed) within ``whip_tolerance`` of ``natural_frequency`` (without one, locking
    alone), with the running speed above about twice it (``f_sub / f_run <=
    max_whip_ratio``). Whirl: otherwise, a ratio inside ``whirl_band``. Anything else, and NaN
    frequencies, ``"none"``.

    Parameters
    ----------
    running_frequency, subsynchronous_frequency : array_like
        Per window, Hz (same length; NaN where no sub-synchronous peak).
    natural_frequency : float, optional
        First natural frequency of the rotor-bearing system, Hz (the frequency whip locks
        near). Without it, locking alone (a frequency that stops following the speed) means
        whip; at constant speed there is then no whip.
    whirl_band : (float, float), optional
        Frequency-ratio band of whirl. Default (0.35, 0.55).
    whip_tolerance : float, optional
        Relative distance to ``natural_frequency`` that counts as locked near it. Default 0.1.
    lock_slope : float, optional
        Local ``|d f_sub / d f_run|`` below which the frequency is locked. Default 0.15
        (whirl tracks with a slope near its ratio, ~0.45).
    max_whip_ratio : float, optional
        Largest ``f_sub / f_run`` of whip, in (0, 1): whip needs the speed above about twice
        the natural frequency. Default 0.6.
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
    wmax = check_range("max_whip_ratio", max_whip_ratio, 0.0, 1.0, low_inclusive=False,
                       high_inclusive=False)
    k = check_int("neighbours", neighbours, minimum=1)
    labels = np.full(fr.size, "none", dtype=object)
    valid = np.isfinite(fs) & (fr > 0)
    for i in np.flatnonzero(valid):
        near = fn is None or abs(fs[i] / fn - 1.0) <= tol
        ratio = fs[i] / fr[i]
        idx = [j for j in range(max(0, i - k), min(fr.size, i + k + 1)) if valid[j]]
        span = fr[idx].max() - fr[idx].min() if len(idx) > 1 else 0.0
        if span > 1e-3 * fr[i]:
            locked = abs(np.polyfit(fr[idx], fs[idx], 1)[0]) < lock
        else:  # constant speed: no tracking information; whip needs a natural frequency
            locked = fn is not None
        if locked and near and ratio <= wmax:
            labels[i] = "whip"
        elif low <= ratio <= high:
            labels[i] = "whirl"
    return labels.astype(str)


def _first_growing_run(mask: np.ndarray, length: int, time: np.ndarray,
                       amp: np.ndarray) -> int | None:
    """First ``i`` with ``mask[i:i + n]`` all True (``n = max(length, 2)``) over which the
    least-squares slope of ``ln amp`` is >= 0: an onset starts where the component grows
    (a run that only sustains within the decay tolerance, e.g. the slowly decaying start
    transient of a mode near its threshold, is not one)."""
    n = max(length, 2)
    log_a = np.log(np.where(amp > 0, amp, np.nan))
    for i in range(mask.size - n + 1):
        if np.all(mask[i:i + n]) and _slope(time[i:i + n], log_a[i:i + n]) >= 0.0:
            return i
    return None


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """``[(start, stop), ...]`` of the runs of True in ``mask`` (stop exclusive)."""
    out, start = [], None
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        elif not m and start is not None:
            out.append((start, i))
            start = None
    if start is not None:
        out.append((start, mask.size))
    return out


def _slope(t: np.ndarray, log_a: np.ndarray) -> float:
    """Least-squares slope of ``log_a`` against ``t`` (>= 2 points)."""
    tc = t - t.mean()
    return float(np.dot(tc, log_a - log_a.mean()) / np.dot(tc, tc))


def _local_growth(time: np.ndarray, amp: np.ndarray, mask: np.ndarray,
                  half: int) -> np.ndarray:
    """Per window, the least-squares slope of ``ln amp`` over ``[i - half, i + half]``
    clipped to the run of ``mask`` that holds ``i`` (NaN outside runs or for 1-window runs)."""
    g = np.full(amp.size, np.nan)
    log_a = np.log(np.where(amp > 0, amp, np.nan))
    for start, stop in _runs(mask):
        if stop - start < 2:
            continue
        for i in range(start, stop):  # half >= 1 and a run of >= 2: always >= 2 points
            lo, hi = max(start, i - half), min(stop, i + half + 1)
            g[i] = _slope(time[lo:hi], log_a[lo:hi])
    return g


def speed_plateaus(speed) -> list[tuple[int, int]]:
    """Sample ranges ``[(start, stop), ...]`` between speed jumps (steps of a stepped profile).

    A jump is a sample-to-sample speed change larger than ``1e-6 max|speed| + 5 x`` the median
    change: none in a linear ramp or at constant speed (one range, the whole record).
    """
    w = np.asarray(speed, dtype=float)
    d = np.abs(np.diff(w))
    if d.size == 0:
        return [(0, w.size)]
    cut = 1e-6 * float(np.max(np.abs(w))) + 5.0 * float(np.median(d))
    jumps = np.flatnonzero(d > cut) + 1
    edges = [0, *jumps.tolist(), w.size]
    return [(a, b) for a, b in zip(edges[:-1], edges[1:]) if b > a]


def default_window_duration(time, speed) -> float:
    """Default onset window, s: 12 periods of the mean running frequency (the Hann main lobe,
    +-2 bins, then separates 0.55X from 1X, and the band 0.2-0.9X keeps bins outside the
    peak's lobe for the noise floor), at most half the typical constant-speed piece (a
    stepped profile: three windows per dwell at 50 % overlap) and a quarter of the record."""
    t = np.asarray(time, dtype=float)
    w = np.asarray(speed, dtype=float)
    f = float(np.mean(np.abs(w))) / _TWO_PI
    if not f > 0.0:
        raise InvalidInputError("speed must be non-zero on average to choose a window, got a "
                                "record at rest; give window_duration")
    pieces = speed_plateaus(w)
    dt = (t[-1] - t[0]) / max(t.size - 1, 1)
    n_piece = int(np.median([b - a for a, b in pieces]))
    m = (n_piece - 1) // 2
    cap = 0.25 * (t[-1] - t[0]) if len(pieces) == 1 else (m - m % 2) * dt
    return float(min(12.0 / f, cap))


def detect_instability_onset(time, displacement_x, speed, displacement_y=None, *,
                             window_duration: float, overlap: float = 0.5,
                             natural_frequency: float | None = None,
                             relative_threshold: float = 0.5, noise_factor: float = 5.0,
                             min_amplitude: float = 0.0, sustain: int = 3,
                             min_ratio: float = 0.2, max_ratio: float = 0.9,
                             whirl_band: tuple[float, float] = (0.35, 0.55),
                             whip_tolerance: float = 0.1, lock_slope: float = 0.15,
                             max_whip_ratio: float = 0.6, decay_tolerance: float = 0.002,
                             window: str = "hann") -> InstabilityOnset:
    """Onset speed of a self-excited sub-synchronous instability in a run-up, and its kind.

    Parameters
    ----------
    time : array_like
        Uniform sample times, s.
    displacement_x : array_like
        Signal (e.g. journal x displacement), same length as ``time``.
    speed : array_like
        Rotor speed, rad/s, same length. Speed jumps (a stepped profile) split the record:
        no window straddles one (:func:`speed_plateaus`).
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
        Sub-synchronous amplitude over 1X amplitude above which a window is seen. Default 0.5.
    noise_factor : float, optional
        Multiple of the noise floor the peak must exceed. Default 5.
    min_amplitude : float, optional
        Absolute floor for the peak (signal unit). Default 0.
    sustain : int, optional
        Consecutive self-excited windows required. Default 3.
    min_ratio, max_ratio : float, optional
        Sub-synchronous search band as fractions of the running frequency. Default 0.2, 0.9.
    whirl_band, whip_tolerance, lock_slope, max_whip_ratio
        See :func:`classify_subsynchronous`.
    decay_tolerance : float, optional
        Largest equivalent damping ratio ``-g / (2 pi f_sub)`` of a component that still
        counts as sustained (a limit cycle, or growth seen through the estimator's noise);
        a faster decay is a free vibration. Default 0.002 (1.3 % amplitude loss per cycle of
        the component; the free vibration of a mode with damping ratio zeta decays by
        ``exp(-2 pi zeta)`` per cycle).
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
    zeta_tol = check_nonnegative("decay_tolerance", decay_tolerance)
    pieces = speed_plateaus(omega)
    starts_list, n_window = [], None
    for a, b in pieces:
        if len(pieces) > 1 and b - a < int(round(window_duration * fs)):
            continue  # a speed step shorter than the window (checked below if none fits)
        s, n_window = _window_starts(b - a, fs, window_duration, overlap)
        starts_list.append(s + a)
    if not starts_list:
        shortest = min(b - a for a, b in pieces) / fs
        raise InvalidInputError(f"window_duration must not exceed the constant-speed pieces "
                                f"of the record ({shortest:.6g} s), got {window_duration:g} s")
    starts = np.concatenate(starts_list)
    hop = max(1, int(round(n_window * (1.0 - overlap)))) / fs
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
        if band.sum() < 3:
            continue
        peak = detect_subsynchronous(freq, amp, fr, max_ratio=upper, min_ratio=lower,
                                     window=window)
        # noise floor: median of the band outside the peak's main lobe (+-3 bins), so a
        # short window whose band is a few lobes wide does not take the peak for noise
        rest = band & (np.abs(freq - peak.frequency) > 3.0 * df) if peak.found else band
        noise[i] = float(np.median(amp[rest if rest.sum() >= 3 else band]))
        if peak.found:
            f_sub[i], a_sub[i] = peak.frequency, peak.amplitude
    threshold = np.maximum(np.maximum(rel * a_1x, nf * noise), amin)
    seen = np.isfinite(f_sub) & (a_sub > threshold) & (a_sub > 0.0)
    f_run = w_mean / _TWO_PI
    labels = np.full(m, "none", dtype=object)
    if seen.any():
        labels = classify_subsynchronous(
            f_run, np.where(seen, f_sub, np.nan), natural_frequency=natural_frequency,
            whirl_band=whirl_band, whip_tolerance=whip_tolerance, lock_slope=lock_slope,
            max_whip_ratio=max_whip_ratio).astype(object)
    labels = labels.astype(str)
    candidate = seen & (labels != "none")
    growth = _local_growth(centre, a_sub, candidate, max(1, n_sustain - 1))
    with np.errstate(invalid="ignore"):
        sustained = growth >= -zeta_tol * _TWO_PI * np.where(np.isfinite(f_sub), f_sub, 0.0)
    # a lone candidate window (no neighbour to compare with) has no growth rate: not unstable
    unstable = candidate & sustained
    start = _first_growing_run(unstable, n_sustain, centre, a_sub)
    method = (f"least-squares slope of ln(sub-synchronous peak amplitude) against window "
              f"centre time over the {max(n_sustain, 2)} windows from the onset "
              f"(window {n_window / fs:.4g} s, hop {hop:.4g} s)")
    if start is None:
        onset_speed = onset_time = rate = float("nan")
        kind = "none"
    else:
        onset_speed, onset_time = float(w_mean[start]), float(centre[start])
        run = labels[start:start + n_sustain]
        kind = "whip" if np.sum(run == "whip") > np.sum(run == "whirl") else "whirl"
        # the onset run: `sustain` unstable windows (at least 2 for a slope)
        stop = min(start + max(n_sustain, 2), m)
        rate = (_slope(centre[start:stop], np.log(a_sub[start:stop])) if stop - start >= 2
                else float("nan"))
    onsets = {}
    for name in ("whirl", "whip"):
        i = _first_growing_run(unstable & (labels == name), n_sustain, centre, a_sub)
        onsets[name] = float("nan") if i is None else float(w_mean[i])
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(f_run > 0, f_sub / f_run, np.nan)
    return InstabilityOnset(
        detected=start is not None, onset_speed=onset_speed, onset_time=onset_time,
        classification=kind, whirl_onset_speed=onsets["whirl"],
        whip_onset_speed=onsets["whip"], onset_growth_rate=rate, growth_rate_method=method,
        time=centre, speed=w_mean, subsynchronous_frequency=f_sub,
        subsynchronous_ratio=ratio, subsynchronous_amplitude=a_sub,
        synchronous_amplitude=a_1x, noise_floor=noise, threshold=threshold,
        growth_rate=growth, unstable=unstable, label=labels)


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
        Window length, s. Default :func:`default_window_duration`.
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
        window_duration = default_window_duration(t, speed)
    return detect_instability_onset(t, da.sel(direction="x").values, speed,
                                    da.sel(direction="y").values,
                                    window_duration=window_duration,
                                    natural_frequency=natural_frequency, **options)
