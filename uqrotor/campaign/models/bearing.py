"""Campaign model ``"bearing"``: one journal bearing at one operating point.

Glue between the UQ layer and :class:`uqrotor.physics.bearing.JournalBearing` (the UQ code
never imports physics). ``[model.config]`` holds a ``bearing`` table (the keys of a
``[bearing]`` table, :data:`uqrotor.physics.bearing.config.BEARING_KEYS`: geometry, viscosity
or lubricant with ``thermal`` and ``supply_temperature_C``, layout, model, grid) and the
operating point ``load`` (N, downward), ``speed_rpm`` and the journal tilt ``tilt_x_rad``,
``tilt_y_rad`` (misalignment, rad). Parameter paths reach into them, e.g.
``"bearing.radial_clearance"``, ``"bearing.viscosity"``, ``"load"``, ``"tilt_y_rad"``.

QoIs (SI): eccentricity ratio, attitude angle, minimum film thickness, maximum pressure,
friction power, side flow, maximum and outlet film temperature (NaN when isothermal), the 8
stiffness and damping coefficients (global frame, ``K_xx`` ... ``C_yy``), Lund's whirl
frequency ratio and threshold speed of the operating point. A failed equilibrium raises
(status 1 in the campaign), contact status 2.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping

import numpy as np

from uqrotor.campaign.models.registry import ConfigKey
from uqrotor.physics.bearing.config import bearing_from_config

__all__ = ["BearingModel", "BEARING_MODEL_DEFAULTS"]

_RPM = 2.0 * math.pi / 60.0

#: the paper-004 bearing (data/bearings/pietkiewicz2017_two_groove.toml) at 3000 rpm
BEARING_MODEL_DEFAULTS = {
    "bearing": {"diameter": 0.1, "length": 0.05, "radial_clearance": 90e-6,
                "viscosity": 0.02, "layout": "two-axial-groove", "groove_width_deg": 20.0},
    "load": 1373.0,
    "speed_rpm": 3000.0,
    "tilt_x_rad": 0.0,
    "tilt_y_rad": 0.0,
}

_COEFFS = ("xx", "xy", "yx", "yy")


class BearingModel:
    """Campaign model: bearing equilibrium, film outputs and coefficients (module docstring)."""

    def __init__(self, config: dict):
        from uqrotor.uq.runner import OutputSpec

        merged = copy.deepcopy(BEARING_MODEL_DEFAULTS)
        for k, v in dict(config).items():
            merged[k] = copy.deepcopy(v)
        self.config = merged
        specs = {
            "eccentricity_ratio": ("1", "eccentricity ratio"),
            "attitude_angle": ("rad", "attitude angle from the load line"),
            "min_film_thickness": ("m", "minimum film thickness"),
            "max_pressure": ("Pa", "maximum film pressure"),
            "friction_power": ("W", "friction power loss"),
            "side_flow": ("m3/s", "side leakage flow"),
            "max_temperature": ("K", "maximum film temperature (NaN isothermal)"),
            "outlet_temperature": ("K", "film outlet temperature (NaN isothermal)"),
            "whirl_frequency_ratio": ("1", "Lund whirl frequency ratio"),
            "threshold_speed": ("rad/s", "Lund threshold speed of the operating point"),
        }
        specs.update({f"K_{c}": ("N/m", f"stiffness K_{c}") for c in _COEFFS})
        specs.update({f"C_{c}": ("N s/m", f"damping C_{c}") for c in _COEFFS})
        self.outputs = {k: OutputSpec(u, n) for k, (u, n) in specs.items()}
        self._bearing(self.config)  # config errors now, not per sample

    @staticmethod
    def _bearing(c: Mapping):
        return bearing_from_config(dict(c["bearing"]), prefix="model.config.bearing")

    def evaluate(self, overrides: Mapping[str, float], rng: np.random.Generator) -> dict:
        """QoIs of one sample (see the module docstring)."""
        from uqrotor.campaign import apply_overrides

        c = apply_overrides(self.config, overrides)
        bearing = self._bearing(c)
        tilt = (float(c["tilt_x_rad"]), float(c["tilt_y_rad"]))
        kwargs = {"tilt": tilt} if tilt != (0.0, 0.0) else {}
        op = bearing.equilibrium(float(c["load"]), float(c["speed_rpm"]) * _RPM, **kwargs)
        out = {
            "eccentricity_ratio": op.eccentricity_ratio,
            "attitude_angle": op.attitude_angle,
            "min_film_thickness": op.min_film_thickness,
            "max_pressure": op.max_pressure,
            "friction_power": op.friction_power,
            "side_flow": op.side_flow,
            "max_temperature": op.max_temperature,
            "outlet_temperature": op.outlet_temperature,
            "whirl_frequency_ratio": op.whirl_frequency_ratio,
            "threshold_speed": op.stability.threshold_speed,
        }
        for k, comp in enumerate(_COEFFS):
            out[f"K_{comp}"] = float(op.stiffness.flat[k])
            out[f"C_{comp}"] = float(op.damping.flat[k])
        return {k: float(v) for k, v in out.items()}


#: meaning, units and check of the ``"bearing"`` model's keys
BEARING_MODEL_KEYS = {
    "bearing": ConfigKey("a [bearing] table (uqrotor.physics.bearing.config.BEARING_KEYS), "
                         "replacing the default one whole", "table", merge=False),
    "load": ConfigKey("static load on the journal, downward [N]"),
    "speed_rpm": ConfigKey("running speed [rev/min]"),
    "tilt_x_rad": ConfigKey("journal tilt dx/dz [rad]", "finite"),
    "tilt_y_rad": ConfigKey("journal tilt dy/dz [rad]", "finite"),
}


def _register() -> None:
    from uqrotor.campaign import register_model

    register_model("bearing", BearingModel, defaults=BEARING_MODEL_DEFAULTS, replace=True,
                   keys=BEARING_MODEL_KEYS,
                   positive={"bearing.diameter", "bearing.length", "bearing.radial_clearance",
                             "bearing.viscosity", "load", "speed_rpm"},
                   description="one journal bearing (finite/short, isothermal or THD): "
                               "eccentricity, film outputs, temperature, 8 coefficients")


_register()
