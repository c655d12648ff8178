"""Campaign model ``"onset"``: one sample -> a run-up of the rig -> nonlinear onset QoIs.

The ``"rotor"`` model (:mod:`uqrotor.campaign.models.rotor`) gives the *linear* threshold; this
model integrates a run-up (deterministic unbalance force, or the k-1 randomised force of paper 004
drawn from the sample's own generator, so every sample is one independent random-load
realisation and the campaign is reproducible whatever the number of workers) and returns the
nonlinear onset and the amplitudes around it:

==================================  ======  ========================================================
QoI                                 units   meaning
==================================  ======  ========================================================
``onset_speed_rpm``                 rpm     first sustained sub-synchronous window (whirl or whip)
``whirl_onset_speed_rpm``           rpm     first sustained whirl (NaN: none)
``whip_onset_speed_rpm``            rpm     first sustained whip (NaN: none)
``onset_class``                     1       0 none, 1 whirl, 2 whip at the onset
``onset_growth_rate``               1/s     growth rate of the sub-synchronous amplitude at the
                                            onset (:mod:`uqrotor.analysis.onset`)
``subsync_ratio_at_onset``          1       sub-synchronous / running frequency at the onset
``h2_amplitude_near_onset``         m       sub-synchronous (h/2) amplitude of the journal orbit,
                                            ``near_onset_rpm`` above the onset
``orbit_amplitude_near_onset``      m       largest journal excursion from the bush centre over
                                            [onset, onset + ``near_onset_rpm``]
``h2_amplitude_<N>rpm``             m       sub-synchronous amplitude at each of ``h2_speeds_rpm``
``orbit_amplitude_<N>rpm``          m       largest journal excursion in the window around N rpm
``max_runup_eccentricity_ratio``    1       largest eccentricity ratio of the run
==================================  ======  ========================================================

Config (``[model.config]``): everything of the ``"rotor"`` model (rig tables and parameter
paths such as ``"bearings.*.radial_clearance"``, ``bearing_model``, default ``"short"``: the
closed-form film; ``"table"``: the finite-length film from its cached force table, about
1.5x the short film's cost per run-up, docs/design/film_table.md) plus an ``onset``
table: ``speed_start_rpm``, ``speed_stop_rpm``, ``profile`` (``"ramp"`` over ``duration`` s,
or ``"steps"`` of ``step_rpm`` held ``dwell_s`` each, paper 004's procedure), ``time_step``
(s, 0 = automatic), ``k1`` (bool), ``k1_percent``, ``perturbation`` (the seeding broadband
force: RMS per direction over the rotor weight per bearing, 0 = none) and
``perturbation_interval`` (s) (docs/design/onset.md), ``location`` (bearing name),
``window_duration`` (s), ``overlap``, ``near_onset_rpm``, ``h2_speeds_rpm``. The same seeding
level and profile for a deterministic and a k-1 campaign make their difference a property of
the load randomisation; the perturbation of sample ``i`` is the same in both (its own child
stream of the sample's SeedSequence).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from uqrotor.campaign.models.registry import ConfigKey
from uqrotor.campaign.models.rotor import _BASE_DEFAULTS, ROTOR_DEFAULTS, ROTOR_KEYS, RotorModel
from uqrotor.physics.loads import PERTURBATION_INTERVAL, PERTURBATION_LEVEL, SPEED_PROFILES
from uqrotor.solvers.rig_runs import onset_summary, rigid_support_frequency, simulate_rig
from uqrotor.solvers.transient.run import campaign_status
from uqrotor.validation import check_choice, check_nonnegative, check_positive, check_range

__all__ = ["OnsetModel", "ONSET_DEFAULTS", "onset_qois"]

_RPM = 2.0 * math.pi / 60.0
_CLASSES = {"none": 0.0, "whirl": 1.0, "whip": 2.0}

#: default ``onset`` table of the ``"onset"`` model
_ONSET_TABLE = {"speed_start_rpm": 3500.0, "speed_stop_rpm": 6800.0, "profile": "ramp",
                "duration": 6.6, "step_rpm": 100.0, "dwell_s": 1.0, "time_step": 0.0,
                "k1": True, "k1_percent": 20.0, "perturbation": PERTURBATION_LEVEL,
                "perturbation_interval": PERTURBATION_INTERVAL, "location": "bearing1",
                "window_duration": 0.2, "overlap": 0.75, "near_onset_rpm": 250.0,
                "h2_speeds_rpm": [5000.0, 5500.0, 6000.0]}

#: default ``[model.config]`` of the ``"onset"`` campaign model
ONSET_DEFAULTS = {**copy.deepcopy(ROTOR_DEFAULTS), "bearing_model": "short",
                  "onset": copy.deepcopy(_ONSET_TABLE)}

#: meaning, units and check of the ``onset`` table (the rest: :data:`ROTOR_KEYS`)
ONSET_KEYS = {
    **ROTOR_KEYS,
    "onset": ConfigKey("run-up and detection table: " + ", ".join(_ONSET_TABLE), "table"),
    "onset.speed_start_rpm": ConfigKey("run-up start speed [rev/min]"),
    "onset.speed_stop_rpm": ConfigKey("run-up stop speed [rev/min]"),
    "onset.profile": ConfigKey("speed profile: 'ramp' over duration, or 'steps' of step_rpm "
                               "held dwell_s", "choice", tuple(SPEED_PROFILES)),
    "onset.duration": ConfigKey("run-up duration [s] (ramp profile)"),
    "onset.step_rpm": ConfigKey("speed step [rev/min] (steps profile)"),
    "onset.dwell_s": ConfigKey("time held at each step [s] (steps profile)"),
    "onset.perturbation": ConfigKey("seeding broadband force, RMS over the rotor weight per "
                                    "bearing [-], 0 = none", "nonnegative"),
    "onset.perturbation_interval": ConfigKey("seeding force update interval [s]"),
    "onset.time_step": ConfigKey("time step [s], 0: automatic", "nonnegative"),
    "onset.k1": ConfigKey("k-1 random load", "boolean"),
    "onset.k1_percent": ConfigKey("k-1 range [%]"),
    "onset.location": ConfigKey("bearing whose journal orbit is analysed", "string"),
    "onset.window_duration": ConfigKey("detection window [s]"),
    "onset.overlap": ConfigKey("window overlap, in [0, 1) [-]", "nonnegative"),
    "onset.near_onset_rpm": ConfigKey("speed span above the onset [rev/min]"),
    "onset.h2_speeds_rpm": ConfigKey("speeds of the window amplitudes [rev/min]", "list"),
}


def onset_qois(ds, o, near_onset_rpm: float, h2_speeds_rpm, location: str) -> dict:
    """Onset QoIs (see the module table) from a run-up dataset ``ds`` and its
    :class:`~uqrotor.analysis.onset.InstabilityOnset` ``o``.

    Parameters
    ----------
    ds : xr.Dataset
        ``transient/1`` run-up with ``journal_position`` (m) and ``speed`` (rad/s).
    o : InstabilityOnset
        Onset detected on ``ds`` at ``location``.
    near_onset_rpm : float
        Speed span above the onset for the "near onset" amplitudes, rpm.
    h2_speeds_rpm : sequence of float
        Speeds, rpm, where the window amplitudes are reported.
    location : str
        Bearing whose journal orbit is used.
    """
    jp = ds["journal_position"].sel(bearing=location)
    radius = np.hypot(jp.sel(direction="x").values, jp.sel(direction="y").values)
    speed_t = ds["speed"].values
    w_rpm = np.asarray(o.speed, dtype=float) / _RPM  # window mean speeds
    # half the largest window-to-window speed change: half a hop of a ramp, half a step of
    # a stepped profile (whose windows share their step's speed)
    half = 0.5 * float(np.max(np.abs(np.diff(w_rpm)))) if w_rpm.size > 1 else 0.0
    half = max(half, 1e-9 * float(np.max(np.abs(w_rpm)))) if w_rpm.size else half

    def orbit(lo_rpm: float, hi_rpm: float) -> float:
        sel = (speed_t >= lo_rpm * _RPM) & (speed_t <= hi_rpm * _RPM)
        return float(np.max(radius[sel])) if np.any(sel) else float("nan")

    def window_at(rpm: float) -> int | None:
        if w_rpm.size == 0 or rpm < w_rpm[0] - half or rpm > w_rpm[-1] + half:
            return None
        return int(np.argmin(np.abs(w_rpm - rpm)))

    out: dict[str, float] = {}
    nan = float("nan")
    if o.detected:
        on = float(o.onset_speed) / _RPM
        j = window_at(on + near_onset_rpm)
        out["h2_amplitude_near_onset"] = nan if j is None else float(
            o.subsynchronous_amplitude[j])
        out["orbit_amplitude_near_onset"] = orbit(on, on + near_onset_rpm)
    else:
        out["h2_amplitude_near_onset"] = nan
        out["orbit_amplitude_near_onset"] = nan
    for rpm in h2_speeds_rpm:
        j = window_at(float(rpm))
        key = f"{int(round(float(rpm)))}rpm"
        out[f"h2_amplitude_{key}"] = nan if j is None else float(o.subsynchronous_amplitude[j])
        out[f"orbit_amplitude_{key}"] = orbit(float(rpm) - half, float(rpm) + half) \
            if j is not None else nan
    return out


class OnsetModel(RotorModel):
    """Campaign model ``"onset"``: parameters by path into the rig -> run-up onset QoIs.

    See the module docstring for the QoIs and the ``onset`` config table. Deterministic
    (``k1 = false``) samples ignore their generator; k-1 samples draw the random force from
    it. A run-up that fails (contact, non-finite state) returns its status and NaN QoIs.
    """

    NAME, KEYS = "onset", ONSET_KEYS
    BASE_DEFAULTS = {**_BASE_DEFAULTS, "bearing_model": "short",
                     "onset": copy.deepcopy(_ONSET_TABLE)}

    def __init__(self, config: dict):
        super().__init__(config)
        r = self.config["onset"]
        self._w0 = check_positive("onset.speed_start_rpm", r["speed_start_rpm"], "rpm") * _RPM
        self._w1 = check_positive("onset.speed_stop_rpm", r["speed_stop_rpm"], "rpm") * _RPM
        check_choice("onset.profile", r["profile"], SPEED_PROFILES)
        check_positive("onset.duration", r["duration"], "s")
        check_positive("onset.step_rpm", r["step_rpm"], "rpm")
        check_positive("onset.dwell_s", r["dwell_s"], "s")
        check_nonnegative("onset.perturbation", r["perturbation"])
        check_positive("onset.perturbation_interval", r["perturbation_interval"], "s")
        check_range("onset.overlap", r["overlap"], 0.0, 1.0, high_inclusive=False)
        from uqrotor.uq.runner import OutputSpec

        specs = {
            "onset_speed_rpm": ("rpm", "run-up onset speed of the sub-synchronous instability"),
            "whirl_onset_speed_rpm": ("rpm", "first sustained oil whirl"),
            "whip_onset_speed_rpm": ("rpm", "first sustained oil whip"),
            "onset_class": ("1", "classification at the onset: 0 none, 1 whirl, 2 whip"),
            "onset_growth_rate": ("1/s", "growth rate of the sub-synchronous amplitude at "
                                         "the onset"),
            "subsync_ratio_at_onset": ("1", "sub-synchronous / running frequency at onset"),
            "h2_amplitude_near_onset": ("m", "sub-synchronous (h/2) journal amplitude "
                                             f"{r['near_onset_rpm']:g} rpm above the onset"),
            "orbit_amplitude_near_onset": ("m", "largest journal excursion within "
                                                f"{r['near_onset_rpm']:g} rpm above the onset"),
            "max_runup_eccentricity_ratio": ("1", "largest eccentricity ratio of the run"),
        }
        for rpm in r["h2_speeds_rpm"]:
            key = f"{int(round(float(rpm)))}rpm"
            specs[f"h2_amplitude_{key}"] = ("m", f"sub-synchronous journal amplitude at {key}")
            specs[f"orbit_amplitude_{key}"] = ("m", f"largest journal excursion at {key}")
        self.outputs = {k: OutputSpec(u, n) for k, (u, n) in specs.items()}

    def evaluate(self, overrides: Mapping[str, float], rng: np.random.Generator) -> dict:
        """Onset QoIs of one sample (see the module docstring)."""
        rig, c = self.build(overrides)
        r: Mapping[str, Any] = self.config["onset"]
        dt = float(r.get("time_step", 0.0)) or None
        k1 = bool(r.get("k1", True))
        if r["profile"] == "steps":
            profile = {"profile": "steps", "step": float(r["step_rpm"]) * _RPM,
                       "dwell": float(r["dwell_s"])}
        else:
            profile = {"duration": float(r["duration"]), "segments": 1}
        sim = simulate_rig(rig, speed_start=self._w0, speed_stop=self._w1, time_step=dt, k1=k1,
                           k1_percent=float(r.get("k1_percent", 20.0)), rng=rng,
                           output_step=2e-4, perturbation=float(r["perturbation"]),
                           perturbation_interval=float(r["perturbation_interval"]), **profile)
        out: dict[str, Any] = {k: float("nan") for k in self.outputs}
        out["max_runup_eccentricity_ratio"] = float(sim.dataset["eccentricity_ratio"].max())
        if sim.status != 0:
            out.update(status=campaign_status(sim.status), message=sim.message)
            return out
        loc = str(r.get("location", "bearing1"))
        summary, o = onset_summary(sim.dataset, loc,
                                   natural_frequency=rigid_support_frequency(rig),
                                   window_duration=float(r["window_duration"]),
                                   overlap=float(r["overlap"]))
        out.update({
            "onset_speed_rpm": summary["onset_speed_rpm"],
            "whirl_onset_speed_rpm": summary["whirl_onset_speed_rpm"],
            "whip_onset_speed_rpm": summary["whip_onset_speed_rpm"],
            "onset_class": _CLASSES[summary["classification"]],
            "onset_growth_rate": summary["onset_growth_rate_1_s"],
            "subsync_ratio_at_onset": summary["subsynchronous_ratio_at_onset"],
        })
        out.update(onset_qois(sim.dataset, o, float(r["near_onset_rpm"]), r["h2_speeds_rpm"],
                              loc))
        return out


def _register() -> None:
    from uqrotor.campaign import register_model

    register_model("onset", OnsetModel, defaults=ONSET_DEFAULTS, replace=True,
                   keys=ONSET_KEYS, resolve=OnsetModel.resolve,
                   positive={"radial_clearance", "viscosity", "diameter", "length",
                             "outer_diameter", "youngs_modulus", "density"},
                   description="rig file -> seeded run-up, ramp or steps (deterministic or "
                               "k-1 load, per-sample seed) -> onset speed, class, growth "
                               "rate, h/2 and orbit amplitudes")


_register()
