"""Response plots of ``transient/1`` datasets: orbits, spectra, waterfalls, 1X Bode plots.

Every function reads an ``xr.Dataset`` that follows docs/design/schema.md (as written by
:meth:`uqrotor.solvers.transient.TransientResult.to_dataset`), draws on a given
``matplotlib`` axes (or a new figure) and returns the axes. Matplotlib is imported when a
function is called; importing this module has no side effects. Displacements are drawn in
micrometres, frequencies in Hz, speeds in rev/min.

==========================  ====================================================
function                    draws
==========================  ====================================================
``plot_orbit``              orbit of a node or journal (optionally a time range)
``plot_time_history``       x and y displacement against time
``plot_spectrum``           forward/backward full spectrum (or one direction)
``plot_waterfall``          cascade of spectra over speed, with 1X and 0.5X lines
``plot_order_track``        1X (or any order) amplitude and phase lag vs speed
``plot_orbit_size``         orbit size (largest distance from the mean) vs speed
==========================  ====================================================
"""

from __future__ import annotations

import numpy as np

from uqrotor.analysis.orbits import location_signal, track_orbit_size
from uqrotor.analysis.spectra import (
    compute_amplitude_spectrum,
    compute_full_spectrum,
    compute_waterfall,
    sampling_rate_from_time,
    track_order,
)
from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_choice

__all__ = ["plot_orbit", "plot_time_history", "plot_spectrum", "plot_waterfall",
           "plot_order_track", "plot_orbit_size"]

_UM = 1e6
_RPM = 30.0 / np.pi


def _axes(ax, projection=None):
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(subplot_kw={} if projection is None else {"projection": projection})
    return ax


def _signals(ds, location: str | None, time_range=None):
    """``(time, x, y, label)`` of a node (``displacement``) or bearing (``journal_position``)."""
    da, label = location_signal(ds, location)
    if time_range is not None:
        t0, t1 = time_range
        da = da.sel(time=slice(t0, t1))
    t = da["time"].values
    return t, da.sel(direction="x").values, da.sel(direction="y").values, label


def plot_orbit(ds, location: str | None = None, *, time_range=None, ax=None,
               clearance: float | None = None, **line_kw):
    """Orbit (y against x, equal aspect) of a journal or node, micrometres.

    Parameters
    ----------
    ds : xr.Dataset
        ``transient/1`` dataset.
    location : str, optional
        A bearing name (journal position relative to its bush) or node name. Default: the
        first bearing.
    time_range : (float, float), optional
        Times (s) to draw, e.g. the last revolutions.
    ax : matplotlib axes, optional
    clearance : float, optional
        Radial clearance (m): draws the clearance circle.
    """
    t, x, y, label = _signals(ds, location, time_range)
    ax = _axes(ax)
    ax.plot(x * _UM, y * _UM, lw=line_kw.pop("lw", 0.8), **line_kw)
    if clearance is not None:
        a = np.linspace(0.0, 2 * np.pi, 361)
        ax.plot(clearance * _UM * np.cos(a), clearance * _UM * np.sin(a), "k--", lw=0.6)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (um)")
    ax.set_ylabel("y (um)")
    ax.set_title(f"orbit, {label}")
    return ax


def plot_time_history(ds, location: str | None = None, *, time_range=None, ax=None):
    """x and y displacement (micrometres) of a journal or node against time (s)."""
    t, x, y, label = _signals(ds, location, time_range)
    ax = _axes(ax)
    ax.plot(t, x * _UM, lw=0.7, label="x")
    ax.plot(t, y * _UM, lw=0.7, label="y")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("displacement (um)")
    ax.set_title(label)
    ax.legend()
    return ax


def plot_spectrum(ds, location: str | None = None, *, time_range=None, direction: str = "full",
                  ax=None, max_frequency: float | None = None):
    """Spectrum of a journal or node: ``"full"`` (forward up, backward down) or ``"x"``/``"y"``.

    The speed at the middle of the record is marked (1X and 0.5X).
    """
    check_choice("direction", direction, ("full", "x", "y"))
    t, x, y, label = _signals(ds, location, time_range)
    fs = sampling_rate_from_time(t)
    ax = _axes(ax)
    if direction == "full":
        sp = compute_full_spectrum(x, y, fs)
        ax.plot(sp.frequency, sp.forward * _UM, label="forward")
        ax.plot(sp.frequency, -sp.backward * _UM, label="backward (down)")
        ax.axhline(0.0, color="k", lw=0.5)
    else:
        sp = compute_amplitude_spectrum(x if direction == "x" else y, fs)
        ax.plot(sp.frequency, sp.amplitude * _UM, label=direction)
    speed = ds["speed"].sel(time=slice(t[0], t[-1])).values
    f_run = float(np.mean(speed)) / (2 * np.pi)
    for k, style in ((1.0, "r:"), (0.5, "g:")):
        ax.axvline(k * f_run, color=style[0], ls=":", lw=0.8, label=f"{k:g}X")
    if max_frequency is not None:
        ax.set_xlim(0.0, max_frequency)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("amplitude (um, 0-pk)")
    ax.set_title(f"spectrum, {label}")
    ax.legend()
    return ax


def plot_waterfall(ds, location: str | None = None, *, direction: str = "x",
                   window_duration: float, overlap: float = 0.5, ax=None,
                   max_frequency: float | None = None, kind: str = "map", onset=None):
    """Waterfall (cascade) over speed of one direction of a journal or node.

    ``kind="map"``: colour map of amplitude over (frequency, speed) with 1X and 0.5X lines;
    ``kind="cascade"``: offset spectra lines. ``onset`` (an
    :class:`uqrotor.analysis.onset.InstabilityOnset`) marks the detected onset speed.
    """
    check_choice("direction", direction, ("x", "y"))
    check_choice("kind", kind, ("map", "cascade"))
    t, x, y, label = _signals(ds, location)
    wf = compute_waterfall(t, x if direction == "x" else y, ds["speed"].values,
                           window_duration=window_duration, overlap=overlap)
    fmax = max_frequency if max_frequency is not None else float(wf.frequency[-1])
    keep = wf.frequency <= fmax
    ax = _axes(ax)
    rpm = wf.speed * _RPM
    amp = wf.amplitude[:, keep] * _UM
    if kind == "map":
        mesh = ax.pcolormesh(wf.frequency[keep], rpm, amp, shading="nearest", cmap="viridis")
        ax.figure.colorbar(mesh, ax=ax, label="amplitude (um, 0-pk)")
        for k in (1.0, 0.5):
            ax.plot(k * wf.speed / (2 * np.pi), rpm, "w--", lw=0.7)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("speed (rpm)")
        if onset is not None and onset.detected:
            ax.axhline(onset.onset_speed * _RPM, color="r", lw=1.0,
                       label=f"onset ({onset.classification})")
            ax.legend()
    else:
        span = float(rpm.max() - rpm.min()) or 1.0
        scale = 0.08 * span / max(float(amp.max()), 1e-30)  # tallest peak: 8 % of the span
        for i in range(len(rpm)):
            ax.plot(wf.frequency[keep], rpm[i] + scale * amp[i], "k", lw=0.5)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("speed (rpm), spectra offset")
    ax.set_title(f"waterfall, {label} {direction}")
    return ax


def plot_order_track(ds, location: str | None = None, *, direction: str = "x",
                     order: float = 1.0, window_duration: float, overlap: float = 0.5,
                     axes=None):
    """Amplitude and phase lag of one shaft order (1X Bode plot) against speed.

    Returns the two axes ``(amplitude_axes, phase_axes)``.
    """
    check_choice("direction", direction, ("x", "y"))
    t, x, y, label = _signals(ds, location)
    if "shaft_angle" not in ds:
        raise InvalidInputError("ds must contain shaft_angle for order tracking, got "
                                f"variables {list(ds.data_vars)}")
    tr = track_order(t, x if direction == "x" else y, ds["shaft_angle"].values,
                     window_duration=window_duration, order=order, overlap=overlap)
    if axes is None:
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(2, 1, sharex=True)
    a_amp, a_ph = axes
    a_amp.plot(tr.speed_rpm, tr.amplitude * _UM)
    a_amp.set_ylabel(f"{order:g}X amplitude (um, 0-pk)")
    a_amp.set_title(f"{order:g}X, {label} {direction}")
    a_ph.plot(tr.speed_rpm, tr.phase_lag_deg)
    a_ph.set_ylabel("phase lag (deg)")
    a_ph.set_xlabel("speed (rpm)")
    return a_amp, a_ph


def plot_orbit_size(ds, location: str | None = None, *, window_duration: float,
                    overlap: float = 0.5, ax=None, onset=None, **line_kw):
    """Orbit size (micrometres) against speed (rpm) of a run-up: the "amplitude vs speed"
    curve of paper 004 (Fig. 9). ``onset`` marks a detected instability onset."""
    t, x, y, label = _signals(ds, location)
    track = track_orbit_size(t, x, y, ds["speed"].values, window_duration=window_duration,
                             overlap=overlap)
    ax = _axes(ax)
    ax.plot(track.speed_rpm, track.size * _UM, **line_kw)
    if onset is not None and onset.detected:
        ax.axvline(onset.onset_speed * _RPM, color="r", ls="--", lw=0.8,
                   label=f"onset ({onset.classification})")
        ax.legend()
    ax.set_xlabel("speed (rpm)")
    ax.set_ylabel("orbit size (um)")
    ax.set_title(f"orbit size, {label}")
    return ax
