"""Rotor plots from datasets: Campbell diagram, mode shapes, unbalance response.

Each function reads only an ``xr.Dataset`` of docs/design/schema.md (``modal/1`` or
``unbalance/1``), draws on ``ax`` (new figure if None) and returns the axes.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from uqrotor.errors import InvalidInputError

__all__ = ["plot_campbell", "plot_mode_shapes", "plot_unbalance_response"]


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(6.4, 4.2))
    return ax


def _require(ds: xr.Dataset, kind: str, names) -> None:
    tag = str(ds.attrs.get("uqrotor_schema", ""))
    if not tag.startswith(kind + "/"):
        raise InvalidInputError(f"ds must be a {kind!r} dataset, got uqrotor_schema {tag!r}")
    for n in names:
        if n not in ds.variables:
            raise InvalidInputError(f"ds must have the variable {n!r}, got {list(ds.variables)}")


def plot_campbell(ds: xr.Dataset, ax=None, *, orders=(1.0,), show_stability: bool = True):
    """Damped natural frequencies (Hz) against speed (rpm), forward solid, backward dashed.

    ``orders`` adds the excitation lines (1X, 0.5X, ...). With ``show_stability``, modes with
    a positive real part are marked with red crosses and the attribute
    ``threshold_speed_rpm`` (if finite) is drawn as a vertical line.
    """
    _require(ds, "modal", ["natural_frequency", "whirl", "eigenvalue_real"])
    ax = _axes(ax)
    rpm = ds["speed_rpm"].values
    f = ds["natural_frequency"].values
    whirl = ds["whirl"].values.astype(str)
    for j in range(f.shape[1]):
        for kind, style in (("forward", "-"), ("backward", "--")):
            y = np.where(whirl[:, j] == kind, f[:, j], np.nan)
            ax.plot(rpm, y, style, color=f"C{j % 10}",
                    label=f"mode {j}" if kind == "forward" else None)
    if show_stability:
        bad = ds["eigenvalue_real"].values > 0
        if np.any(bad):
            ax.plot(np.broadcast_to(rpm[:, None], f.shape)[bad], f[bad], "rx",
                    label="unstable")
        thr = ds.attrs.get("threshold_speed_rpm")
        if thr is not None and np.isfinite(thr):
            ax.axvline(thr, color="r", lw=0.8, ls=":", label="threshold")
    for o in orders:
        ax.plot(rpm, o * rpm / 60.0, "k:", lw=0.8, label=f"{o:g}X")
    ax.set_xlabel("speed [rpm]")
    ax.set_ylabel("damped natural frequency [Hz]")
    ax.set_title("Campbell diagram")
    ax.legend(fontsize="small")
    return ax


def plot_mode_shapes(ds: xr.Dataset, ax=None, *, modes=None, speed_index: int = 0,
                     direction: str = "x"):
    """Real part of the translational mode shapes along the shaft (one ``direction``)."""
    _require(ds, "modal", ["mode_shape_real", "natural_frequency"])
    ax = _axes(ax)
    z = ds["z"].values if "z" in ds.coords else ds["node"].values
    shapes = ds["mode_shape_real"].isel(speed=speed_index).sel(direction=direction).values
    freq = ds["natural_frequency"].isel(speed=speed_index).values
    whirl = ds["whirl"].isel(speed=speed_index).values.astype(str)
    for j in (range(shapes.shape[0]) if modes is None else modes):
        ax.plot(z, shapes[j], "o-", ms=3, label=f"{freq[j]:.3g} Hz ({whirl[j]})")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("axial position [m]" if "z" in ds.coords else "node")
    ax.set_ylabel(f"mode shape, {direction} (real part)")
    ax.set_title(f"mode shapes at {float(ds['speed_rpm'].values[speed_index]):.0f} rpm")
    ax.legend(fontsize="small")
    return ax


def plot_unbalance_response(ds: xr.Dataset, ax=None, *, probes=None, nodes=None,
                            phase_ax=None):
    """1X amplitude (zero-to-peak, um) against speed (rpm) for probes (default) or nodes.

    ``phase_ax`` (optional second axes) gets the phase lag in degrees.
    """
    _require(ds, "unbalance", ["amplitude", "phase_lag"])
    ax = _axes(ax)
    rpm = ds["speed_rpm"].values
    curves = []
    if nodes is None and "probe" in ds.coords:
        for p in (ds["probe"].values if probes is None else probes):
            curves.append((str(p), ds["probe_amplitude"].sel(probe=p).values,
                           ds["probe_phase_lag"].sel(probe=p).values))
    else:
        for n in (ds["node"].values if nodes is None else nodes):
            for d in ("x", "y"):
                curves.append((f"node {n} {d}", ds["amplitude"].sel(node=n, direction=d).values,
                               ds["phase_lag"].sel(node=n, direction=d).values))
    for name, amp, lag in curves:
        ax.plot(rpm, amp * 1e6, label=name)
        if phase_ax is not None:
            phase_ax.plot(rpm, np.degrees(lag), label=name)
    ax.set_xlabel("speed [rpm]")
    ax.set_ylabel("1X amplitude, 0-pk [um]")
    ax.set_title("unbalance response")
    ax.legend(fontsize="small")
    if phase_ax is not None:
        phase_ax.set_xlabel("speed [rpm]")
        phase_ax.set_ylabel("phase lag [deg]")
    return ax
