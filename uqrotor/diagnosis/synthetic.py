"""Measured-like datasets from the model, with one hidden effect and seeded Gaussian noise.

The data are :class:`~uqrotor.diagnosis.model.MeasurementModel` outputs at the given
adjustments (the hidden effect) plus independent Gaussian noise of standard deviation
``noise`` [m] on each component (x and y of a locus; in-phase and quadrature parts of each
1X phasor), drawn from ``numpy.random.default_rng(SeedSequence(seed))``: the same seed gives
the same data, bit for bit.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from uqrotor.diagnosis.data import KINDS, measurement_dataset
from uqrotor.diagnosis.model import MeasurementModel
from uqrotor.validation import check_choice, check_int, check_positive

__all__ = ["synthesize"]


def synthesize(kind: str, config_file: str | Path, speeds_rpm, *, hidden=None,
               noise: float, seed: int, load=None, probe_x: str = "", probe_y: str = "",
               bearing_model: str | None = None, description: str = "") -> xr.Dataset:
    """A synthetic ``measurement/1`` dataset with a hidden effect.

    Parameters
    ----------
    kind : {'static_locus', 'unbalance_response'}
    config_file : path-like
        Bearing TOML (locus) or rig TOML (response).
    speeds_rpm : array_like
        Strictly increasing speeds [rev/min].
    hidden : dict, optional
        Adjustments of the hidden effect (:data:`uqrotor.diagnosis.model.BASELINE` names),
        e.g. ``{"force_x": 150.0}``; default none (a null dataset: noise only).
    noise : float
        1-sigma noise of each component [m], > 0.
    seed : int
        Entropy of the ``SeedSequence`` (>= 0).
    load : (2,) array_like, optional
        Static load on the journal (Wx, Wy) [N] (locus; default the bearing file's).
    probe_x, probe_y : str
        Rig probe names (response).
    bearing_model : {'finite', 'short'}, optional
        Override the film model of the config.
    description : str

    Returns
    -------
    xarray.Dataset
        As :func:`uqrotor.diagnosis.data.load_measurement` returns it (``file`` empty);
        ``attrs["seed_entropy"]`` records the seed. The hidden effect is *not* recorded.

    Examples
    --------
    >>> ds = synthesize("static_locus", "data/bearings/pietkiewicz2017_two_groove.toml",
    ...                 [1000, 2000, 4000], hidden={"force_x": 100.0}, noise=0.2e-6,
    ...                 seed=1, bearing_model="short")
    >>> ds["position"].shape
    (3, 2)
    """
    check_choice("kind", kind, KINDS)
    noise = check_positive("noise", noise, "m")
    seed = check_int("seed", seed, 0)
    rpm = np.asarray(speeds_rpm, dtype=float)
    if rpm.ndim != 1 or rpm.size < 1 or not np.all(np.isfinite(rpm)) or np.any(rpm <= 0) \
            or np.any(np.diff(rpm) <= 0):
        from uqrotor.errors import InvalidInputError
        raise InvalidInputError(f"speeds_rpm must be finite, > 0 and strictly increasing, "
                                f"got {speeds_rpm!r}")
    meta: dict[str, Any] = {"config_file": str(Path(config_file).resolve()),
                            "bearing_model": bearing_model or "", "noise": noise,
                            "description": description, "source": "synthetic"}
    if kind == "static_locus":
        if load is not None:
            meta["load"] = [float(load[0]), float(load[1])]
        meta["probe"] = "synthetic"
        meta["config_key"] = "bearing"
    else:
        meta.update(probe_x=probe_x, probe_y=probe_y, amplitude="zero-to-peak",
                    config_key="rig")
    speeds = rpm * np.pi / 30.0
    shape_values = np.zeros((rpm.size, 2), dtype=float if kind == "static_locus" else complex)
    template = measurement_dataset(kind, speeds, shape_values, noise, meta)
    truth = MeasurementModel(template).predict(dict(hidden or {}))
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    if kind == "static_locus":
        values = truth + rng.normal(0.0, noise, truth.shape)
    else:
        values = truth + rng.normal(0.0, noise, truth.shape) \
            + 1j * rng.normal(0.0, noise, truth.shape)
    ds = measurement_dataset(kind, speeds, values, noise, meta)
    ds.attrs["seed_entropy"] = str(seed)
    return ds
