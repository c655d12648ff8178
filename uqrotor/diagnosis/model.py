"""The project's model of a measurement, with the knobs the candidate effects turn.

:class:`MeasurementModel` rebuilds, for a ``measurement/1`` dataset
(:func:`uqrotor.diagnosis.data.load_measurement`), what uqrotor predicts at the measured
speeds, given a dict of *adjustments* (all optional, the baseline values in
:data:`BASELINE`):

========================  ===========  ===================================================
adjustment                unit         what changes
========================  ===========  ===================================================
``viscosity_factor``      1            every film viscosity x factor (oil temperature/grade)
``clearance_change``      m            every radial clearance + change
``force_x``, ``force_y``  N            extra static force on the journal (static locus:
                                       seal / lip-seal reaction, paper 000)
``offset_x``, ``offset_y`` m           constant probe offset added to the reading (static)
``support_stiffness``     N/m          a massless isotropic spring in series with each
                                       bearing film (pedestal); ``inf`` = rigid (response)
``unbalance_real``,       1            complex factor on every rig unbalance (residual
``unbalance_imag``                     unbalance: scale and angle) (response)
``runout_real``,          m            shaft-fixed synchronous runout / bow vector at the
``runout_imag``                        probe plane, ``B = runout_real + i runout_imag``;
                                       a probe at angle a reads ``B exp(-i a)`` (response)
========================  ===========  ===================================================

Static locus: ``JournalBearing.equilibrium(load + (force_x, force_y), speed)`` per speed
(the bearing file of the sidecar), output the journal centre (x, y) [m] plus the offsets.
Unbalance response: :func:`uqrotor.solvers.modal.unbalance_response` on the rig (its
probes ``probe_x``, ``probe_y``), output the two complex 1X phasors [m].
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from uqrotor.errors import InvalidInputError
from uqrotor.physics.bearing.config import bearing_from_config, read_toml
from uqrotor.physics.rotor.rig import parse_rig
from uqrotor.solvers.equilibrium import solve_equilibrium
from uqrotor.solvers.modal import unbalance_response

__all__ = ["BASELINE", "MeasurementModel"]

#: adjustment -> baseline value (the unmodified model)
BASELINE: dict[str, float] = {
    "viscosity_factor": 1.0, "clearance_change": 0.0, "force_x": 0.0, "force_y": 0.0,
    "offset_x": 0.0, "offset_y": 0.0, "support_stiffness": math.inf,
    "unbalance_real": 1.0, "unbalance_imag": 0.0, "runout_real": 0.0, "runout_imag": 0.0,
}
_STATIC_ONLY = ("force_x", "force_y", "offset_x", "offset_y")
_RESPONSE_ONLY = ("support_stiffness", "unbalance_real", "unbalance_imag", "runout_real",
                  "runout_imag")


class _SeriesSupport:
    """A rotor system whose bearings sit on massless isotropic springs ``k`` [N/m].

    The film impedance ``Z_b = K_b + i Omega C_b`` at the equilibrium and the support
    ``k I`` act in series: ``Z = (Z_b^-1 + I / k)^-1``, returned as ``K = Re Z``,
    ``C = Im Z / Omega`` (exact for the synchronous response at ``Omega``). Everything else
    is the wrapped system's own (the modal solvers use ``linearized_bearings`` when a system
    provides it).
    """

    def __init__(self, system, stiffness: float):
        self._system = system
        self._k = stiffness
        self._q0 = None

    def __getattr__(self, name: str):
        return getattr(self._system, name)

    def linearized_bearings(self, speed: float):
        eq = solve_equilibrium(self._system, speed, initial=self._q0)
        self._q0 = eq.displacement
        ks, cs = [], []
        for k_b, c_b in zip(eq.stiffness, eq.damping, strict=True):
            z = np.asarray(k_b) + 1j * speed * np.asarray(c_b)
            z = np.linalg.inv(np.linalg.inv(z) + np.eye(2) / self._k)
            ks.append(z.real)
            cs.append(z.imag / speed)
        return ks, cs


class MeasurementModel:
    """uqrotor's prediction of a measurement, as a function of the adjustments.

    Parameters
    ----------
    measurement : xarray.Dataset
        A ``measurement/1`` dataset (kind, config file, probes and speeds in its attrs and
        coordinates).

    Attributes
    ----------
    kind : str
    speeds : ndarray
        Measured speeds [rad/s].
    clearance : float
        Nominal radial clearance [m] (smallest over the rig's bearings).
    load : ndarray
        Static load on the journal (Wx, Wy) [N] (static locus; NaN otherwise).
    """

    def __init__(self, measurement: xr.Dataset):
        attrs = measurement.attrs
        self.kind = attrs.get("kind")
        if self.kind not in ("static_locus", "unbalance_response"):
            raise InvalidInputError(
                f"measurement kind must be 'static_locus' or 'unbalance_response', got "
                f"{self.kind!r}")
        self.speeds = np.asarray(measurement["speed"].values, dtype=float)
        self.config_file = str(attrs["config_file"])
        self.bearing_model = attrs.get("bearing_model", "") or None
        self.evaluations = 0
        if self.kind == "static_locus":
            data = read_toml(self.config_file)
            if "bearing" not in data:
                raise InvalidInputError(f"bearing file must have a [bearing] table, got "
                                        f"{sorted(data)} in {self.config_file}")
            self._table = dict(data["bearing"])
            load = attrs.get("load")
            if load:
                w = np.array(json.loads(load) if isinstance(load, str) else load, float)
            else:
                mag = data.get("operating", {}).get("load")
                if mag is None:
                    raise InvalidInputError(
                        f"load_N must be given in the sidecar when the bearing file has no "
                        f"[operating] load, got neither ({self.config_file})")
                w = np.array([0.0, -float(mag)])
            self.load = w
            self.clearance = float(self._table["radial_clearance"])
            self._probe_angles = np.zeros(2)
        else:
            text = Path(self.config_file).read_text(encoding="utf-8")
            self._rig = tomllib.loads(text)
            self._rig_text = text
            rig = parse_rig(self._rig, file=self.config_file, config_text=text)
            names = [p.name for p in rig.system.probes]
            self.probe_names = [attrs["probe_x"], attrs["probe_y"]]
            for key, name in zip(("probe_x", "probe_y"), self.probe_names, strict=True):
                if name not in names:
                    raise InvalidInputError(
                        f"{key} must be one of the rig's probes {names}, got {name!r}")
            self._probe_index = [names.index(n) for n in self.probe_names]
            self._probe_angles = np.array([rig.system.probes[i].angle
                                           for i in self._probe_index])
            self.clearance = min(float(b["radial_clearance"]) for b in self._rig["bearings"])
            self.load = np.full(2, np.nan)

    # ------------------------------------------------------------------------------------
    def _check(self, adjust: dict[str, float]) -> dict[str, float]:
        unknown = sorted(set(adjust) - set(BASELINE))
        if unknown:
            raise InvalidInputError(f"adjustment must be one of {sorted(BASELINE)}, got "
                                    f"{unknown[0]!r}")
        not_here = _RESPONSE_ONLY if self.kind == "static_locus" else _STATIC_ONLY
        for key in not_here:
            if key in adjust and adjust[key] != BASELINE[key]:
                raise InvalidInputError(f"adjustment {key} does not apply to kind "
                                        f"{self.kind!r}, got {key}={adjust[key]}")
        full = {**BASELINE, **adjust}
        if not (full["viscosity_factor"] > 0):
            raise InvalidInputError(f"viscosity_factor must be > 0, got "
                                    f"{full['viscosity_factor']}")
        if not (self.clearance + full["clearance_change"] > 0):
            raise InvalidInputError(f"clearance_change must be > {-self.clearance:g} m, got "
                                    f"{full['clearance_change']}")
        return full

    def _bearing_table(self, table: dict[str, Any], a: dict[str, float]) -> dict[str, Any]:
        t = dict(table)
        if a["viscosity_factor"] != 1.0:
            if "viscosity" not in t or "viscosity_beta" in t:
                raise InvalidInputError(
                    "viscosity_factor needs a constant 'viscosity' in the bearing table, got "
                    f"keys {sorted(t)}")
            t["viscosity"] = float(t["viscosity"]) * a["viscosity_factor"]
        t["radial_clearance"] = float(t["radial_clearance"]) + a["clearance_change"]
        if self.bearing_model:
            t["model"] = self.bearing_model
        return t

    def predict(self, adjust: dict[str, float] | None = None) -> np.ndarray:
        """Model output at the measured speeds.

        Parameters
        ----------
        adjust : dict, optional
            Adjustments (see the module docstring); missing keys take the baseline.

        Returns
        -------
        ndarray
            Static locus: (n, 2) journal centre (x, y) [m]. Response: (n, 2) complex 1X
            phasors of ``probe_x``, ``probe_y`` [m], zero-to-peak. Speeds where the model
            has no solution are NaN.
        """
        a = self._check(dict(adjust or {}))
        self.evaluations += 1
        if self.kind == "static_locus":
            return self._predict_static(a)
        return self._predict_response(a)

    def _predict_static(self, a: dict[str, float]) -> np.ndarray:
        bearing = bearing_from_config(self._bearing_table(self._table, a),
                                      file=self.config_file)
        load = self.load + np.array([a["force_x"], a["force_y"]])
        out = np.empty((self.speeds.size, 2))
        guess = None
        for i, w in enumerate(self.speeds):
            op = bearing.equilibrium(load, w, initial_position=guess)
            guess = op.position
            out[i] = op.position
        return out + np.array([a["offset_x"], a["offset_y"]])

    def rig_data(self, adjust: dict[str, float] | None = None) -> dict[str, Any]:
        """The rig TOML document with the adjustments applied (response kind)."""
        a = self._check(dict(adjust or {}))
        data = copy.deepcopy(self._rig)
        data["bearings"] = [self._bearing_table(b, a) for b in data["bearings"]]
        factor = complex(a["unbalance_real"], a["unbalance_imag"])
        for u in data.get("unbalances", []):
            u["mass_radius"] = float(u["mass_radius"]) * abs(factor)
            u["phase_deg"] = float(u.get("phase_deg", 0.0)) + math.degrees(np.angle(factor))
        return data

    def _predict_response(self, a: dict[str, float]) -> np.ndarray:
        rig = parse_rig(self.rig_data(a), file=self.config_file, config_text=self._rig_text)
        system = rig.system
        if math.isfinite(a["support_stiffness"]):
            system = _SeriesSupport(system, a["support_stiffness"])
        res = unbalance_response(system, self.speeds)
        out = res.probe_response[:, self._probe_index]
        runout = complex(a["runout_real"], a["runout_imag"])
        return out + runout * np.exp(-1j * self._probe_angles)[None, :]
