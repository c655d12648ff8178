"""Spectra of vibration signals: FFT amplitude spectra, full spectra, waterfalls, order tracking.

Conventions (docs/design/frames.md, "Measured-data frame"):

- amplitudes are **zero-to-peak**: a sinusoid ``A cos(2 pi f t + p)`` gives a spectral peak of
  height ``A`` (amplitude-correct window scaling, ``2 |X_k| / sum(w)``);
- the full spectrum of an orbit uses ``z = x + i y`` in the global frame: positive frequencies
  are **forward** whirl (in the rotation sense, +x towards +y), negative ones **backward**;
  each component is the radius of a circular orbit, so a forward circle of radius ``r`` gives
  ``forward = r`` and a line motion ``x = A cos(w t)`` gives ``forward = backward = A / 2``;
- order-tracked phase is the **lag** behind the once-per-turn reference: a signal
  ``A cos(n theta(t) - lag)`` (``theta`` the shaft angle, rad) has phase ``lag`` in [0, 2 pi).

Speeds are rad/s, frequencies Hz, times s. Signals may be in any unit (m, m/s, ...); the
amplitudes come back in that unit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal as sps

from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_choice, check_int, check_positive, check_range

__all__ = [
    "WINDOWS",
    "DETREND_TYPES",
    "AmplitudeSpectrum",
    "FullSpectrum",
    "SpectralPeak",
    "Waterfall",
    "OrderTrack",
    "SubsynchronousPeak",
    "sampling_rate_from_time",
    "highpass_filter",
    "compute_amplitude_spectrum",
    "compute_full_spectrum",
    "find_spectral_peak",
    "compute_waterfall",
    "track_order",
    "detect_subsynchronous",
]

#: Window names accepted everywhere (passed to :func:`scipy.signal.get_window`, periodic form).
WINDOWS = ("hann", "flattop", "boxcar", "hamming", "blackman")
#: Detrending applied before windowing: remove the mean, a straight line, or nothing.
DETREND_TYPES = ("constant", "linear", "none")

_UNIFORM_TOLERANCE = 1e-3  # allowed |dt_i - dt_mean| / dt_mean for a "uniformly sampled" signal
_TWO_PI = 2.0 * np.pi


# --------------------------------------------------------------------------------------------
# result objects
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class AmplitudeSpectrum:
    """One-sided amplitude spectrum of a real signal.

    Attributes
    ----------
    frequency : ndarray
        Bin frequencies, Hz, from 0 to the Nyquist frequency.
    amplitude : ndarray
        Zero-to-peak amplitude per bin, in the signal's unit.
    phase : ndarray
        Phase per bin, rad, of ``A cos(2 pi f (t - t0) + phase)`` with ``t0`` the first sample.
    resolution : float
        Bin width ``sampling_rate / n_samples``, Hz.
    window : str
        Window used.
    """

    frequency: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    resolution: float
    window: str


@dataclass(frozen=True)
class FullSpectrum:
    """Full (two-sided) spectrum of an orbit ``z = x + i y``, split into whirl directions.

    Attributes
    ----------
    frequency : ndarray
        Non-negative bin frequencies, Hz.
    forward : ndarray
        Radius of the forward circular component (rotation sense) per bin, signal unit.
    backward : ndarray
        Radius of the backward circular component per bin, signal unit. The zero-frequency
        bin (static offset ``|mean(z)|`` if not detrended) and, for an even record, the
        Nyquist bin are reported in both arrays.
    resolution : float
        Bin width, Hz.
    window : str
        Window used.
    """

    frequency: np.ndarray
    forward: np.ndarray
    backward: np.ndarray
    resolution: float
    window: str


@dataclass(frozen=True)
class SpectralPeak:
    """A spectral peak refined between bins.

    Attributes
    ----------
    frequency : float
        Interpolated peak frequency, Hz.
    amplitude : float
        Peak amplitude corrected for the window's scalloping loss (Hann and boxcar: exact for
        an isolated sinusoid; flattop: the bin value, within 0.01 dB; others: the bin value).
    index : int
        Index of the highest bin.
    """

    frequency: float
    amplitude: float
    index: int


@dataclass(frozen=True)
class Waterfall:
    """Spectra of successive (possibly overlapping) windows of a run-up or run-down.

    Attributes
    ----------
    time : ndarray
        Window centre times, s, shape (n_windows,).
    speed : ndarray
        Mean rotor speed over each window, rad/s, shape (n_windows,).
    frequency : ndarray
        Bin frequencies, Hz, shape (n_frequency,).
    amplitude : ndarray
        Zero-to-peak amplitudes, shape (n_windows, n_frequency).
    resolution : float
        Bin width, Hz.
    window : str
        Window used.
    """

    time: np.ndarray
    speed: np.ndarray
    frequency: np.ndarray
    amplitude: np.ndarray
    resolution: float
    window: str

    @property
    def speed_rpm(self) -> np.ndarray:
        """Mean speed of each window, rev/min."""
        return self.speed * 60.0 / _TWO_PI


@dataclass(frozen=True)
class OrderTrack:
    """Amplitude and phase lag of one shaft order against speed (e.g. the 1X Bode data).

    Attributes
    ----------
    time : ndarray
        Window centre times, s.
    speed : ndarray
        Mean speed over each window, rad/s (from the shaft-angle history).
    amplitude : ndarray
        Zero-to-peak amplitude of the order (signal unit). For a complex orbit signal, the
        radius of the circular component whirling at ``order`` times the speed.
    phase_lag : ndarray
        Lag behind the once-per-turn reference, rad in [0, 2 pi).
    order : float
        Shaft order tracked (1 for 1X, 0.5 for 0.5X, -1 with a complex signal for backward 1X).
    """

    time: np.ndarray
    speed: np.ndarray
    amplitude: np.ndarray
    phase_lag: np.ndarray
    order: float

    @property
    def speed_rpm(self) -> np.ndarray:
        """Mean speed of each window, rev/min."""
        return self.speed * 60.0 / _TWO_PI

    @property
    def phase_lag_deg(self) -> np.ndarray:
        """Phase lag in degrees, [0, 360)."""
        return np.degrees(self.phase_lag)


@dataclass(frozen=True)
class SubsynchronousPeak:
    """Largest sub-synchronous spectral peak found by :func:`detect_subsynchronous`.

    Attributes
    ----------
    found : bool
        False if no local maximum above the amplitude floor lies in the search band; the
        other fields are then NaN (amplitude 0).
    frequency : float
        Peak frequency, Hz.
    ratio : float
        Peak frequency over the running-speed frequency.
    amplitude : float
        Peak amplitude (window-corrected, signal unit).
    running_frequency : float
        Running-speed frequency used, Hz.
    """

    found: bool
    frequency: float
    ratio: float
    amplitude: float
    running_frequency: float


# --------------------------------------------------------------------------------------------
# input checks shared with uqrotor.analysis.onset
# --------------------------------------------------------------------------------------------
def _check_signal(name: str, value, *, allow_complex: bool = False,
                  min_length: int = 4) -> np.ndarray:
    arr = np.asarray(value)
    if np.iscomplexobj(arr):
        if not allow_complex:
            raise InvalidInputError(f"{name} must be a real-valued 1-D array, got complex values")
        arr = arr.astype(complex)
    else:
        try:
            arr = arr.astype(float)
        except (TypeError, ValueError):
            raise InvalidInputError(f"{name} must be a 1-D array of numbers, got {value!r}") \
                from None
    if arr.ndim != 1:
        raise InvalidInputError(f"{name} must be a 1-D array, got shape {arr.shape}")
    if arr.size < min_length:
        raise InvalidInputError(
            f"{name} must have at least {min_length} samples, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise InvalidInputError(
            f"{name} must contain only finite numbers, got {arr[bad]} at index {bad}")
    return arr


def _check_same_length(name: str, arr: np.ndarray, reference_name: str, n: int) -> None:
    if arr.size != n:
        raise InvalidInputError(
            f"{name} must have the same length as {reference_name} ({n}), got {arr.size}")


def _check_window(window: str) -> str:
    return check_choice("window", window, WINDOWS)


def _window_values(window: str, n: int) -> np.ndarray:
    return sps.get_window(window, n, fftbins=True)


def sampling_rate_from_time(time) -> float:
    """Sampling rate of a uniformly sampled time vector.

    Parameters
    ----------
    time : array_like
        Sample times, s, strictly increasing with a constant step (relative spread of the
        steps at most 1e-3).

    Returns
    -------
    float
        Sampling rate, Hz.

    Raises
    ------
    InvalidInputError
        If ``time`` is not 1-D, not increasing or not uniformly sampled.

    Examples
    --------
    >>> round(sampling_rate_from_time([0.0, 0.001, 0.002, 0.003]), 6)
    1000.0
    """
    t = _check_signal("time", time, min_length=2)
    dt = np.diff(t)
    if np.any(dt <= 0.0):
        bad = int(np.flatnonzero(dt <= 0.0)[0])
        raise InvalidInputError(
            f"time must be strictly increasing, got time[{bad + 1}] = {t[bad + 1]} s after "
            f"time[{bad}] = {t[bad]} s")
    mean_dt = (t[-1] - t[0]) / (t.size - 1)
    spread = float(np.max(np.abs(dt - mean_dt)) / mean_dt)
    if spread > _UNIFORM_TOLERANCE:
        raise InvalidInputError(
            f"time must be uniformly sampled (relative step spread <= {_UNIFORM_TOLERANCE:g}), "
            f"got a spread of {spread:.3g}; resample first, e.g. with numpy.interp")
    return float(1.0 / mean_dt)


# --------------------------------------------------------------------------------------------
# pre-processing
# --------------------------------------------------------------------------------------------
def highpass_filter(signal, sampling_rate: float, cutoff_frequency: float, *,
                    order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth high-pass filter (``scipy.signal.sosfiltfilt``).

    Parameters
    ----------
    signal : array_like
        Real or complex 1-D signal, uniformly sampled.
    sampling_rate : float
        Sampling rate, Hz.
    cutoff_frequency : float
        -3 dB cut-off of the single pass, Hz, in (0, sampling_rate / 2). Forward-backward
        filtering squares the magnitude response (-6 dB at the cut-off) and has no phase shift.
    order : int, optional
        Butterworth order (of one pass), >= 1. Default 4.

    Returns
    -------
    ndarray
        Filtered signal, same shape and kind.

    Examples
    --------
    >>> t = np.arange(2000) / 1000.0
    >>> y = highpass_filter(1.0 + np.sin(2 * np.pi * 50 * t), 1000.0, 5.0)
    >>> bool(abs(y[500:1500].mean()) < 1e-3)
    True
    """
    x = _check_signal("signal", signal, allow_complex=True)
    fs = check_positive("sampling_rate", sampling_rate, "Hz")
    fc = check_range("cutoff_frequency", cutoff_frequency, 0.0, fs / 2.0, "Hz",
                     low_inclusive=False, high_inclusive=False)
    order = check_int("order", order, minimum=1)
    sos = sps.butter(order, fc, btype="highpass", fs=fs, output="sos")
    padlen = 3 * (2 * sos.shape[0] + 1)
    if x.size <= padlen:
        raise InvalidInputError(
            f"signal must have more than {padlen} samples for a high-pass of order {order}, "
            f"got {x.size}")
    if np.iscomplexobj(x):
        return sps.sosfiltfilt(sos, x.real) + 1j * sps.sosfiltfilt(sos, x.imag)
    return sps.sosfiltfilt(sos, x)


def _preprocess(x: np.ndarray, fs: float, detrend: str, highpass_frequency: float | None,
                highpass_order: int) -> np.ndarray:
    check_choice("detrend", detrend, DETREND_TYPES)
    if detrend != "none":
        if np.iscomplexobj(x):
            x = sps.detrend(x.real, type=detrend) + 1j * sps.detrend(x.imag, type=detrend)
        else:
            x = sps.detrend(x, type=detrend)
    if highpass_frequency is not None:
        x = highpass_filter(x, fs, highpass_frequency, order=highpass_order)
    return x


# --------------------------------------------------------------------------------------------
# spectra
# --------------------------------------------------------------------------------------------
def compute_amplitude_spectrum(signal, sampling_rate: float, *, window: str = "hann",
                               detrend: str = "constant",
                               highpass_frequency: float | None = None,
                               highpass_order: int = 4) -> AmplitudeSpectrum:
    """Windowed, amplitude-correct one-sided FFT spectrum of a real, uniformly sampled signal.

    Parameters
    ----------
    signal : array_like
        Real 1-D signal (any unit).
    sampling_rate : float
        Sampling rate, Hz.
    window : str, optional
        One of :data:`WINDOWS`; default ``"hann"``. Use ``"flattop"`` for amplitudes without
        scalloping loss, or :func:`find_spectral_peak` to correct Hann/boxcar peaks.
    detrend : str, optional
        ``"constant"`` (default, remove the mean), ``"linear"`` or ``"none"``.
    highpass_frequency : float, optional
        If given, apply :func:`highpass_filter` with this cut-off (Hz) after detrending.
    highpass_order : int, optional
        Order of the Butterworth high-pass. Default 4.

    Returns
    -------
    AmplitudeSpectrum
        Zero-to-peak amplitudes: a sinusoid of amplitude ``A`` on a bin gives a peak ``A``.

    Examples
    --------
    >>> t = np.arange(1000) / 1000.0
    >>> s = compute_amplitude_spectrum(2.0 * np.cos(2 * np.pi * 50.0 * t), 1000.0)
    >>> float(s.frequency[s.amplitude.argmax()]), round(float(s.amplitude.max()), 6)
    (50.0, 2.0)
    """
    x = _check_signal("signal", signal)
    fs = check_positive("sampling_rate", sampling_rate, "Hz")
    window = _check_window(window)
    x = _preprocess(x, fs, detrend, highpass_frequency, highpass_order)
    n = x.size
    w = _window_values(window, n)
    spectrum = np.fft.rfft(x * w)
    amplitude = 2.0 * np.abs(spectrum) / w.sum()
    amplitude[0] *= 0.5
    if n % 2 == 0:
        amplitude[-1] *= 0.5
    return AmplitudeSpectrum(frequency=np.fft.rfftfreq(n, 1.0 / fs), amplitude=amplitude,
                             phase=np.angle(spectrum), resolution=fs / n, window=window)


def compute_full_spectrum(displacement_x, displacement_y, sampling_rate: float, *,
                          window: str = "hann", detrend: str = "constant",
                          highpass_frequency: float | None = None,
                          highpass_order: int = 4) -> FullSpectrum:
    """Full spectrum of an orbit: forward and backward circular components per frequency.

    Parameters
    ----------
    displacement_x, displacement_y : array_like
        Orbit coordinates in the global frame (x horizontal, y up), same length and unit.
    sampling_rate : float
        Sampling rate, Hz.
    window, detrend, highpass_frequency, highpass_order
        As in :func:`compute_amplitude_spectrum`.

    Returns
    -------
    FullSpectrum
        ``forward[k]``/``backward[k]``: radius of the circle whirling at ``frequency[k]`` in /
        against the rotation sense. The ellipse of a single frequency has semi-axes
        ``forward + backward`` and ``|forward - backward|``.

    Examples
    --------
    >>> t = np.arange(1000) / 1000.0
    >>> fs = compute_full_spectrum(np.cos(2*np.pi*20*t), np.sin(2*np.pi*20*t), 1000.0)
    >>> round(float(fs.forward[20]), 6), round(float(fs.backward[20]), 6)
    (1.0, 0.0)
    """
    x = _check_signal("displacement_x", displacement_x)
    y = _check_signal("displacement_y", displacement_y)
    _check_same_length("displacement_y", y, "displacement_x", x.size)
    fs = check_positive("sampling_rate", sampling_rate, "Hz")
    window = _check_window(window)
    z = _preprocess(x + 1j * y, fs, detrend, highpass_frequency, highpass_order)
    return _full_spectrum_of(z, fs, window)


def _full_spectrum_of(z: np.ndarray, fs: float, window: str) -> FullSpectrum:
    n = z.size
    w = _window_values(window, n)
    magnitude = np.abs(np.fft.fft(z * w)) / w.sum()
    n_half = n // 2 + 1
    forward = magnitude[:n_half].copy()
    backward = np.empty(n_half)
    backward[0] = magnitude[0]
    backward[1:] = magnitude[::-1][: n_half - 1]
    if n % 2 == 0:
        forward[-1] = backward[-1] = magnitude[n // 2]
    frequency = np.arange(n_half) * fs / n
    return FullSpectrum(frequency=frequency, forward=forward, backward=backward,
                        resolution=fs / n, window=window)


def _refine_peak(amplitude: np.ndarray, k: int, window: str) -> tuple[float, float]:
    """Bin offset and corrected amplitude of the peak at bin ``k`` (see SpectralPeak)."""
    a_k = amplitude[k]
    if a_k <= 0.0 or k == 0 or k == amplitude.size - 1:
        return 0.0, float(a_k)
    left, right = amplitude[k - 1], amplitude[k + 1]
    side = 1.0 if right >= left else -1.0
    ratio = max(left, right) / a_k
    if window == "hann":
        # Hann main lobe |W(d)| = sinc(d) / (1 - d^2): ratio = (1 + d) / (2 - d)
        offset = (2.0 * ratio - 1.0) / (1.0 + ratio)
        offset = min(max(offset, 0.0), 0.5)
        gain = np.sinc(offset) / (1.0 - offset * offset)
        return side * offset, float(a_k / gain)
    if window == "boxcar":
        # rectangular window |W(d)| = sinc(d): ratio = d / (1 - d)
        offset = min(max(ratio / (1.0 + ratio), 0.0), 0.5)
        return side * offset, float(a_k / np.sinc(offset))
    # other windows: parabolic interpolation of the log-amplitude for the frequency only
    la, lb, lc = np.log(max(left, 1e-300)), np.log(a_k), np.log(max(right, 1e-300))
    denominator = la - 2.0 * lb + lc
    offset = 0.0 if denominator == 0.0 else 0.5 * (la - lc) / denominator
    return float(np.clip(offset, -0.5, 0.5)), float(a_k)


def find_spectral_peak(frequency, amplitude, *, window: str = "hann",
                       low_frequency: float = 0.0,
                       high_frequency: float | None = None) -> SpectralPeak:
    """Highest peak of a spectrum in a band, refined between bins.

    Parameters
    ----------
    frequency : array_like
        Uniformly spaced bin frequencies, Hz (e.g. ``AmplitudeSpectrum.frequency``).
    amplitude : array_like
        Amplitudes per bin (e.g. ``AmplitudeSpectrum.amplitude`` or ``FullSpectrum.forward``).
    window : str, optional
        Window the spectrum was computed with (decides the interpolation). Default ``"hann"``.
    low_frequency, high_frequency : float, optional
        Search band, Hz (inclusive). Default: the whole spectrum.

    Returns
    -------
    SpectralPeak
        For an isolated sinusoid (Hann or boxcar) frequency and amplitude are exact up to the
        leakage of other components.

    Examples
    --------
    >>> t = np.arange(1000) / 1000.0
    >>> s = compute_amplitude_spectrum(np.cos(2 * np.pi * 50.3 * t), 1000.0)
    >>> p = find_spectral_peak(s.frequency, s.amplitude)
    >>> round(p.frequency, 2), round(p.amplitude, 2)
    (50.3, 1.0)
    """
    f = _check_signal("frequency", frequency, min_length=3)
    a = _check_signal("amplitude", amplitude, min_length=3)
    _check_same_length("amplitude", a, "frequency", f.size)
    window = _check_window(window)
    high = float(f[-1]) if high_frequency is None else float(high_frequency)
    band = np.flatnonzero((f >= low_frequency) & (f <= high))
    if band.size == 0:
        raise InvalidInputError(
            f"the band [{low_frequency:g}, {high:g}] Hz must contain at least one bin of the "
            f"spectrum ({f[0]:g} to {f[-1]:g} Hz), got none")
    k = int(band[np.argmax(a[band])])
    offset, corrected = _refine_peak(a, k, window)
    return SpectralPeak(frequency=float(f[k] + offset * (f[1] - f[0])), amplitude=corrected,
                        index=k)


# --------------------------------------------------------------------------------------------
# windowed analyses of run-ups
# --------------------------------------------------------------------------------------------
def _window_starts(n_samples: int, fs: float, window_duration: float,
                   overlap: float) -> tuple[np.ndarray, int]:
    duration = check_positive("window_duration", window_duration, "s")
    check_range("overlap", overlap, 0.0, 1.0, high_inclusive=False)
    n_window = int(round(duration * fs))
    if n_window < 8:
        raise InvalidInputError(
            f"window_duration must span at least 8 samples ({8 / fs:.3g} s at {fs:g} Hz), "
            f"got {duration:g} s")
    if n_window > n_samples:
        raise InvalidInputError(
            f"window_duration must not exceed the record length {n_samples / fs:.6g} s, "
            f"got {duration:g} s")
    step = max(1, int(round(n_window * (1.0 - overlap))))
    starts = np.arange(0, n_samples - n_window + 1, step)
    return starts, n_window


def compute_waterfall(time, signal, speed, *, window_duration: float, overlap: float = 0.5,
                      window: str = "hann", detrend: str = "constant",
                      highpass_frequency: float | None = None,
                      highpass_order: int = 4) -> Waterfall:
    """Waterfall (cascade) of a run-up or run-down: one amplitude spectrum per window.

    Parameters
    ----------
    time : array_like
        Uniformly spaced sample times, s.
    signal : array_like
        Real signal, same length as ``time``.
    speed : array_like
        Instantaneous rotor speed, rad/s, same length as ``time``.
    window_duration : float
        Length of each window, s. The bin width is ``1 / window_duration``; the speed must not
        change much within a window (a common choice: change of under a few bin widths).
    overlap : float, optional
        Fraction of a window shared with the next one, in [0, 1). Default 0.5.
    window, detrend, highpass_frequency, highpass_order
        As in :func:`compute_amplitude_spectrum`; detrending and the high-pass are applied per
        window.

    Returns
    -------
    Waterfall
        Per-window centre times, mean speeds and zero-to-peak spectra.

    Examples
    --------
    >>> t = np.arange(4000) / 1000.0
    >>> wf = compute_waterfall(t, np.sin(2*np.pi*30*t), np.full(t.size, 60*np.pi),
    ...                        window_duration=1.0)
    >>> wf.amplitude.shape
    (7, 501)
    """
    t = _check_signal("time", time)
    fs = sampling_rate_from_time(t)
    x = _check_signal("signal", signal)
    _check_same_length("signal", x, "time", t.size)
    omega = _check_signal("speed", speed)
    _check_same_length("speed", omega, "time", t.size)
    window = _check_window(window)
    check_choice("detrend", detrend, DETREND_TYPES)
    starts, n_window = _window_starts(t.size, fs, window_duration, overlap)
    rows = []
    for s in starts:
        seg = x[s:s + n_window]
        spectrum = compute_amplitude_spectrum(seg, fs, window=window, detrend=detrend,
                                              highpass_frequency=highpass_frequency,
                                              highpass_order=highpass_order)
        rows.append(spectrum.amplitude)
    centres = t[starts] + 0.5 * (n_window - 1) / fs
    mean_speed = np.array([omega[s:s + n_window].mean() for s in starts])
    return Waterfall(time=centres, speed=mean_speed, frequency=np.fft.rfftfreq(n_window, 1 / fs),
                     amplitude=np.vstack(rows), resolution=fs / n_window, window=window)


def _demodulate(segment: np.ndarray, angle: np.ndarray, w: np.ndarray) -> complex:
    """Complex order coefficient ``A exp(-i lag)`` of a segment against ``angle`` (rad)."""
    c = np.sum(w * segment * np.exp(-1j * angle)) / w.sum()
    return complex(c) if np.iscomplexobj(segment) else complex(2.0 * c)


def track_order(time, signal, shaft_angle, *, window_duration: float, order: float = 1.0,
                overlap: float = 0.5, window: str = "hann",
                detrend: str = "constant") -> OrderTrack:
    """Track one shaft order (1X by default): amplitude and phase lag against speed.

    Each window is demodulated with the shaft angle, ``c = 2 sum(w x e^{-i n theta}) / sum(w)``,
    which follows the order exactly even while the speed changes within the window (no
    smearing over bins). The phase is the lag behind the once-per-turn reference at
    ``theta = 0 (mod 2 pi)``: ``x = A cos(n theta - lag)`` gives ``amplitude = A``, ``phase_lag
    = lag``.

    Parameters
    ----------
    time : array_like
        Uniformly spaced sample times, s.
    signal : array_like
        Real signal (e.g. a probe or one displacement direction), or a complex orbit
        ``x + i y``: then the result is the forward circular component at ``order`` (use a
        negative ``order`` for backward whirl), with radius as amplitude.
    shaft_angle : array_like
        Shaft angle history, rad (unwrapped, increasing for omega > 0), same length as ``time``.
    window_duration : float
        Window length, s; it should cover several revolutions at the lowest speed.
    order : float, optional
        Shaft order, non-zero. Default 1.0.
    overlap : float, optional
        Fraction of overlap of successive windows, [0, 1). Default 0.5.
    window : str, optional
        Weighting window, one of :data:`WINDOWS`. Default ``"hann"``.
    detrend : str, optional
        Per-window detrending before demodulation. Default ``"constant"``.

    Returns
    -------
    OrderTrack

    Examples
    --------
    >>> t = np.arange(2000) / 1000.0
    >>> angle = 2 * np.pi * 25.0 * t
    >>> tr = track_order(t, 3.0 * np.cos(angle - 0.5), angle, window_duration=0.4)
    >>> round(float(tr.amplitude[0]), 3), round(float(tr.phase_lag[0]), 3)
    (3.0, 0.5)
    """
    t = _check_signal("time", time)
    fs = sampling_rate_from_time(t)
    x = _check_signal("signal", signal, allow_complex=True)
    _check_same_length("signal", x, "time", t.size)
    angle = _check_signal("shaft_angle", shaft_angle)
    _check_same_length("shaft_angle", angle, "time", t.size)
    order_value = float(order)
    if not np.isfinite(order_value) or order_value == 0.0:
        raise InvalidInputError(f"order must be a finite non-zero number, got {order!r}")
    window = _check_window(window)
    check_choice("detrend", detrend, DETREND_TYPES)
    starts, n_window = _window_starts(t.size, fs, window_duration, overlap)
    w = _window_values(window, n_window)
    omega = np.gradient(angle, t)
    coefficients = np.empty(starts.size, dtype=complex)
    for i, s in enumerate(starts):
        seg = _preprocess(x[s:s + n_window], fs, detrend, None, 1)
        coefficients[i] = _demodulate(seg, order_value * angle[s:s + n_window], w)
    return OrderTrack(
        time=t[starts] + 0.5 * (n_window - 1) / fs,
        speed=np.array([omega[s:s + n_window].mean() for s in starts]),
        amplitude=np.abs(coefficients),
        phase_lag=np.mod(-np.angle(coefficients), _TWO_PI),
        order=order_value,
    )


def detect_subsynchronous(frequency, amplitude, running_frequency: float, *,
                          max_ratio: float = 0.9, min_ratio: float = 0.05,
                          amplitude_floor: float = 0.0,
                          window: str = "hann") -> SubsynchronousPeak:
    """Largest sub-synchronous peak of a spectrum.

    A peak is a local maximum of ``amplitude`` (``scipy.signal.find_peaks``) whose frequency
    lies in ``(min_ratio, max_ratio) * running_frequency`` and whose window-corrected amplitude
    exceeds ``amplitude_floor``; the largest such peak is returned.

    Parameters
    ----------
    frequency : array_like
        Uniformly spaced bin frequencies, Hz.
    amplitude : array_like
        Amplitudes per bin (one-sided spectrum, or the forward part of a full spectrum).
    running_frequency : float
        Running-speed frequency ``omega / (2 pi)``, Hz, > 0.
    max_ratio : float, optional
        Upper end of the band as a fraction of the running frequency, in (0, 1]. Default 0.9.
    min_ratio : float, optional
        Lower end (frequency floor) as a fraction of the running frequency, in [0, max_ratio).
        Default 0.05, which keeps the static offset and its leakage out.
    amplitude_floor : float, optional
        Peaks at or below this amplitude (signal unit) are ignored. Default 0.
    window : str, optional
        Window of the spectrum, for the between-bin refinement. Default ``"hann"``.

    Returns
    -------
    SubsynchronousPeak

    Examples
    --------
    >>> t = np.arange(2000) / 1000.0
    >>> x = np.cos(2*np.pi*50*t) + 0.3 * np.cos(2*np.pi*23.5*t)
    >>> s = compute_amplitude_spectrum(x, 1000.0)
    >>> p = detect_subsynchronous(s.frequency, s.amplitude, 50.0)
    >>> p.found, round(p.ratio, 2), round(p.amplitude, 2)
    (True, 0.47, 0.3)
    """
    f = _check_signal("frequency", frequency, min_length=3)
    a = _check_signal("amplitude", amplitude, min_length=3)
    _check_same_length("amplitude", a, "frequency", f.size)
    fr = check_positive("running_frequency", running_frequency, "Hz")
    upper = check_range("max_ratio", max_ratio, 0.0, 1.0, low_inclusive=False)
    lower = check_range("min_ratio", min_ratio, 0.0, upper, high_inclusive=False)
    floor = float(amplitude_floor)
    if not np.isfinite(floor) or floor < 0.0:
        raise InvalidInputError(f"amplitude_floor must be a finite number >= 0, got "
                                f"{amplitude_floor!r}")
    window = _check_window(window)
    peaks, _ = sps.find_peaks(a)
    in_band = peaks[(f[peaks] > lower * fr) & (f[peaks] < upper * fr)]
    best = None
    df = f[1] - f[0]
    for k in in_band:
        offset, corrected = _refine_peak(a, int(k), window)
        if corrected > floor and (best is None or corrected > best[1]):
            best = (float(f[k] + offset * df), corrected)
    if best is None:
        return SubsynchronousPeak(found=False, frequency=float("nan"), ratio=float("nan"),
                                  amplitude=0.0, running_frequency=fr)
    return SubsynchronousPeak(found=True, frequency=best[0], ratio=best[0] / fr,
                              amplitude=best[1], running_frequency=fr)
