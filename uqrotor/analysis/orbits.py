"""Orbit size of a journal or node: one number per record, or per window of a run-up.

The orbit size is the largest distance of the orbit from its mean position (m): a circle of
radius ``r`` has size ``r``; a line motion ``x = A cos(w t)`` has size ``A``. It is the
"amplitude" of a limit cycle and the natural quantity to plot against speed for run-ups.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uqrotor.analysis.spectra import (
    _check_same_length,
    _check_signal,
    _window_starts,
    sampling_rate_from_time,
)
from uqrotor.errors import InvalidInputError

__all__ = ["OrbitSizeTrack", "compute_orbit_size", "track_orbit_size", "location_signal"]


def location_signal(ds, location=None):
    """``(displacement, label)`` of a journal or node of a ``transient/1`` dataset.

    ``location``: a bearing name (``journal_position``, relative to its bush) or a node
    (``displacement``); default the first bearing, else the first node. ``displacement`` is
    a DataArray over ``(time, direction)`` [m]; ``label`` e.g. ``"journal bearing1"``.
    """
    if "time" not in ds.dims:
        raise InvalidInputError("ds must be a transient/1 dataset with a time dimension, got "
                                f"dims {tuple(ds.dims)}")
    bearings = list(ds["bearing"].values) if "bearing" in ds.coords else []
    nodes = list(ds["node"].values) if "node" in ds.coords else []
    if location is None:
        location = bearings[0] if bearings else (nodes[0] if nodes else None)
    if location in bearings:
        return ds["journal_position"].sel(bearing=location), f"journal {location}"
    if location in nodes:
        return ds["displacement"].sel(node=location), f"node {location}"
    raise InvalidInputError(f"location must be one of {bearings + nodes}, got {location!r}")

_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class OrbitSizeTrack:
    """Orbit size per window of a run-up or run-down.

    Attributes
    ----------
    time : ndarray
        Window centre times, s.
    speed : ndarray
        Mean speed per window, rad/s.
    size : ndarray
        Largest distance from the window's mean position, m (or the signal unit).
    """

    time: np.ndarray
    speed: np.ndarray
    size: np.ndarray

    @property
    def speed_rpm(self) -> np.ndarray:
        """Mean speed per window, rev/min."""
        return self.speed * 60.0 / _TWO_PI


def compute_orbit_size(displacement_x, displacement_y) -> float:
    """Largest distance of an orbit from its mean position.

    Parameters
    ----------
    displacement_x, displacement_y : array_like
        Orbit coordinates in the global frame, m (same length).

    Returns
    -------
    float
        ``max_t |(x, y)(t) - mean((x, y))|``, m.

    Examples
    --------
    >>> a = np.linspace(0.0, 2 * np.pi, 400, endpoint=False)
    >>> round(compute_orbit_size(1e-5 + 2e-5 * np.cos(a), 2e-5 * np.sin(a)), 12)
    2e-05
    """
    x = _check_signal("displacement_x", displacement_x, min_length=2)
    y = _check_signal("displacement_y", displacement_y, min_length=2)
    _check_same_length("displacement_y", y, "displacement_x", x.size)
    return float(np.max(np.hypot(x - x.mean(), y - y.mean())))


def track_orbit_size(time, displacement_x, displacement_y, speed, *, window_duration: float,
                     overlap: float = 0.5) -> OrbitSizeTrack:
    """Orbit size in successive windows of a run-up or run-down.

    Parameters
    ----------
    time : array_like
        Uniformly spaced sample times, s.
    displacement_x, displacement_y : array_like
        Orbit coordinates in the global frame, m, same length as ``time``.
    speed : array_like
        Instantaneous rotor speed, rad/s, same length as ``time``.
    window_duration : float
        Window length, s (cover a few revolutions at the lowest speed).
    overlap : float, optional
        Fraction of overlap of successive windows, [0, 1). Default 0.5.

    Returns
    -------
    OrbitSizeTrack
    """
    t = _check_signal("time", time)
    fs = sampling_rate_from_time(t)
    x = _check_signal("displacement_x", displacement_x)
    y = _check_signal("displacement_y", displacement_y)
    omega = _check_signal("speed", speed)
    for name, arr in (("displacement_x", x), ("displacement_y", y), ("speed", omega)):
        _check_same_length(name, arr, "time", t.size)
    starts, n_window = _window_starts(t.size, fs, window_duration, overlap)
    size = np.empty(starts.size)
    for i, s in enumerate(starts):
        xs, ys = x[s:s + n_window], y[s:s + n_window]
        size[i] = np.max(np.hypot(xs - xs.mean(), ys - ys.mean()))
    return OrbitSizeTrack(time=t[starts] + 0.5 * (n_window - 1) / fs,
                          speed=np.array([omega[s:s + n_window].mean() for s in starts]),
                          size=size)
