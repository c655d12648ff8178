"""Closed-form campaign models: ``"ishigami"``, ``"sobol_g"`` (analytic Sobol indices) and
``"short_bearing"`` (rigid rotor on a short Ocvirk bearing, Lund's criterion)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from uqrotor.campaign.models.registry import ConfigKey, register_model
from uqrotor.errors import ContactError, ConvergenceError, InvalidInputError
from uqrotor.uq.benchmark_functions import SOBOL_G_A, IshigamiModel, SobolGModel
from uqrotor.uq.config_paths import apply_overrides
from uqrotor.uq.runner import OutputSpec

GRAVITY = 9.80665  # m/s^2, standard gravity (same constant as physics.bearing.coefficients)


def _short_bearing_dimensionless(eps: float) -> tuple[np.ndarray, np.ndarray]:
    """Ocvirk K c/W and B c Omega/W in Lund's frame (x_L along the load) (closed_forms.md)."""
    e2 = eps * eps
    pi2 = math.pi**2
    h0 = (pi2 * (1 - e2) + 16 * e2) ** -1.5
    s = math.sqrt(1 - e2)
    a_uu = 4 * h0 * (pi2 * (2 - e2) + 16 * e2)
    a_uv = h0 * math.pi * (pi2 * (1 - e2) ** 2 - 16 * e2**2) / (eps * s)
    a_vu = -h0 * math.pi * (pi2 * (1 - e2) * (1 + 2 * e2) + 32 * e2 * (1 + e2)) / (eps * s)
    a_vv = 4 * h0 * (pi2 * (1 + 2 * e2) + 32 * e2 * (1 + e2) / (1 - e2))
    b_uu = 2 * math.pi * h0 * s * (pi2 * (1 + 2 * e2) - 16 * e2) / eps
    b_uv = -8 * h0 * (pi2 * (1 + 2 * e2) - 16 * e2)
    b_vv = 2 * math.pi * h0 * (pi2 * (1 - e2) ** 2 + 48 * e2) / (eps * s)
    # Lund x_L = v (load direction), y_L = u: K_L = [[a_vv, a_vu], [a_uv, a_uu]]
    return (np.array([[a_vv, a_vu], [a_uv, a_uu]]), np.array([[b_vv, b_uv], [b_uv, b_uu]]))


class ShortBearingModel:
    """Rigid rotor of weight ``load`` on one short (Ocvirk, pi-film) bearing, closed forms.

    Config (the rig schema's vocabulary, :data:`SHORT_BEARING_KEYS`): ``diameter``,
    ``length``, ``radial_clearance`` (m), ``viscosity`` (Pa s), ``load`` (N, downward),
    ``speed_rpm`` (rev/min). QoIs at that speed: eccentricity ratio, attitude angle,
    minimum film thickness, Sommerfeld number ``S = mu N L D (R/c)^2 / W``; Lund's threshold
    ``omega_s`` of that operating point (journal mass ``W/g``), the whirl frequency ratio, and the
    onset speed where the running speed meets the threshold (``omega = omega_s(eps(omega))``,
    Brent's method), with ``stability_margin = onset / speed`` (> 1: stable).
    A speed range without a crossing is a recorded failure (status 1).
    """

    outputs = {
        "eccentricity_ratio": OutputSpec("1", "eccentricity ratio"),
        "attitude_angle": OutputSpec("rad", "attitude angle"),
        "min_film_thickness": OutputSpec("m", "minimum film thickness"),
        "sommerfeld_number": OutputSpec("1", "Sommerfeld number"),
        "threshold_speed": OutputSpec("rad/s", "Lund threshold speed at the operating point"),
        "whirl_frequency_ratio": OutputSpec("1", "whirl frequency ratio"),
        "onset_speed": OutputSpec("rad/s", "linear stability onset speed"),
        "stability_margin": OutputSpec("1", "onset speed / running speed"),
    }

    def __init__(self, config: dict):
        self.config = config

    @staticmethod
    def _point(c: dict, speed: float):
        from uqrotor.kernels.short_bearing import short_bearing_equilibrium
        from uqrotor.physics.bearing.coefficients import lund_stability

        eps, att, _, _, it, res = short_bearing_equilibrium(
            c["load"], speed, 0.5 * c["diameter"], c["length"], c["radial_clearance"],
            c["viscosity"])
        if not res <= 1e-12:
            raise ConvergenceError(f"short-bearing equilibrium bisection did not converge "
                                   f"(bracket {res:g} after {it} iterations)", iterations=it,
                                   residual=res)
        if not 0.0 < eps < 1.0:
            raise ContactError(f"eccentricity ratio {eps:g} is outside (0, 1)")
        k, b = _short_bearing_dimensionless(eps)
        coef = {f"K{n}": float(k.flat[i]) for i, n in enumerate(("xx", "xy", "yx", "yy"))}
        coef.update({f"B{n}": float(b.flat[i]) for i, n in enumerate(("xx", "xy", "yx", "yy"))})
        return eps, att, lund_stability(coef, c["radial_clearance"], gravity=GRAVITY)

    def evaluate(self, overrides: Mapping[str, float], rng: np.random.Generator) -> dict:
        """QoIs of one sample (see the class docstring)."""
        from scipy.optimize import brentq

        c = apply_overrides(self.config, overrides)
        for key, spec in SHORT_BEARING_KEYS.items():
            if not c[key] > 0:
                raise InvalidInputError(f"{key} must be > 0 ({spec.meaning}), got {c[key]}")
        speed = c["speed_rpm"] * 2 * math.pi / 60
        eps, att, lund = self._point(c, speed)

        lo, hi = speed * 1e-3, speed * 1e3

        def gap(w: float) -> float:
            # stable at every speed (gamma^2 <= 0) is "far below the threshold"
            return w - min(self._point(c, w)[2].threshold_speed, 10.0 * hi)

        if not gap(lo) < 0 < gap(hi):
            raise ConvergenceError(f"no stability onset between {lo:.3g} and {hi:.3g} rad/s")
        onset, info = brentq(gap, lo, hi, xtol=1e-10 * speed, rtol=1e-12, full_output=True)
        if not info.converged:
            raise ConvergenceError("onset-speed root search did not converge",
                                   iterations=info.iterations)
        d = c["diameter"]
        sommerfeld = (c["viscosity"] * speed / (2 * math.pi) * c["length"] * d
                      * (0.5 * d / c["radial_clearance"]) ** 2 / c["load"])
        return {"eccentricity_ratio": eps, "attitude_angle": att,
                "min_film_thickness": c["radial_clearance"] * (1 - eps),
                "sommerfeld_number": sommerfeld, "threshold_speed": lund.threshold_speed,
                "whirl_frequency_ratio": lund.whirl_frequency_ratio, "onset_speed": onset,
                "stability_margin": onset / speed}


#: config keys of the ``"short_bearing"`` model (the rig schema's names and units)
SHORT_BEARING_KEYS = {
    "diameter": ConfigKey("journal diameter [m]"),
    "length": ConfigKey("bearing length [m]"),
    "radial_clearance": ConfigKey("radial clearance [m]"),
    "viscosity": ConfigKey("dynamic viscosity [Pa s]"),
    "load": ConfigKey("static load on the journal, downward [N]"),
    "speed_rpm": ConfigKey("running speed [rev/min]"),
}
#: the short_bearing model's former spelling -> the rig schema's
SHORT_BEARING_RENAMED = {
    "radius": "diameter = 2 x radius [m]",
    "clearance": "radial_clearance [m]",
    "speed": "speed_rpm [rev/min] = speed [rad/s] x 60 / (2 pi)",
}

register_model("ishigami", IshigamiModel, defaults={"a": 7.0, "b": 0.1, "x1": 0.0, "x2": 0.0,
                                                     "x3": 0.0},
               keys={k: ConfigKey(f"{k} [-]", "finite") for k in ("a", "b", "x1", "x2", "x3")},
               description="Ishigami function (analytic Sobol indices)")
register_model("sobol_g", SobolGModel,
               defaults={"a": list(SOBOL_G_A), **{f"x{i + 1}": 0.5 for i in range(8)}},
               keys={"a": ConfigKey("coefficients a_i >= 0 [-]", "list"),
                     **{f"x{i + 1}": ConfigKey(f"input {i + 1} in [0, 1] [-]", "finite")
                        for i in range(8)}},
               description="Sobol' G function (analytic Sobol indices)")
register_model("short_bearing", ShortBearingModel,
               defaults={"diameter": 0.1, "length": 0.03, "radial_clearance": 1.0e-4,
                         "viscosity": 0.03, "load": 2000.0, "speed_rpm": 3000.0},
               keys=SHORT_BEARING_KEYS, renamed=SHORT_BEARING_RENAMED,
               description="rigid rotor on a short (Ocvirk) bearing: eccentricity, Lund "
                           "threshold and onset speed in closed form")
