"""STAND-IN forward model for the inference tests (not the project's physics).

An analytic Jeffcott-like rig that follows the forward-model contract of
``docs/design/diagnosis_runs.md`` sec. 1 (``predict(params)`` -> per run
``unbalance_response``, ``fixed_response``, ``bow_response``, ``dc``; ``onset_speed``,
``whirl_frequency``; ``planes``) at microsecond cost, so that the inference
(`uqrotor.diagnosis.inference`) can be tested in closed form and quickly. The real forward
model is ``uqrotor.diagnosis.evidence.RigEvidenceModel`` (diagphys); the statistical tests on
data our model did not make are in diagdata's tests.

Model: one mode of shape ``g(z) = sin(pi z / span)``, modal mass ``m``, horizontal and
vertical stiffness ``k (1 -+ a)`` times ``stiffness_factor``, damping ``c`` times
``damping_factor``. Unbalance ``u`` at plane ``z_j``: ``X = g(z_j) w^2 u / D_x``,
``Y = -i g(z_j) w^2 u / D_y`` with ``D = k - m w^2 + i w c``; a probe at ``z``, angle ``a``
(+ ``angle_offset[p]``) reads ``g(z) (X cos a + Y sin a)``. dc: the static sag under gravity
plus ``static_force_x``. Onset of a cross-coupling ``q0 w + seal_cross_stiffness``:
``(c w_n - q_s) / q0``, whirl at ``w_n / 2 pi``. Bow ``b``: ``X = k_x b / D_x`` (and the probe
reads the bowed shaft: ``b`` at slow roll).

Two parameters exist for tests of the verdict logic: ``dynamic_stiffness_factor`` scales
the stiffness of the 1X response but not the static sag (a designed confound of
``stiffness_factor`` that the dc readings separate), and ``extra_force`` adds a rotating
force of constant magnitude [N] at the disc (no cause models it: ``unknown``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from uqrotor.diagnosis.causes import Cause, Parameter

G = 9.80665


@dataclass
class Prediction:
    unbalance_response: list
    fixed_response: list
    bow_response: list
    dc: list
    onset_speed: float
    whirl_frequency: float
    status: int = 0
    message: str = "ok"


class StandinEvidenceModel:
    """STAND-IN of RigEvidenceModel (see the module docstring)."""

    def __init__(self, runs, *, mass=20.0, stiffness=2.0e6, damping=400.0, anisotropy=0.15,
                 span=0.6, planes=(0.3,), q0=4.0, fail_above=None):
        self.runs = list(runs)
        self.m, self.k, self.c, self.a, self.span = mass, stiffness, damping, anisotropy, span
        self.q0 = q0
        zs = list(planes)
        for run in self.runs:
            for it in json.loads(run.attrs.get("added_unbalances", "[]")):
                if all(abs(z - it["position"]) > 1e-9 for z in zs):
                    zs.append(float(it["position"]))
        self.planes = np.array(zs)
        self.speed_range = (10.0, 2000.0)
        self.fail_above = fail_above
        self.calls = 0

    def g(self, z):
        return np.sin(np.pi * np.asarray(z, dtype=float) / self.span)

    def predict(self, params=None):
        p = dict(params or {})
        self.calls += 1
        sf = p.get("stiffness_factor", 1.0)
        df = p.get("damping_factor", 1.0)
        dyn = p.get("dynamic_stiffness_factor", 1.0)
        extra = p.get("extra_force", 0.0)
        if self.fail_above is not None and sf > self.fail_above:
            return Prediction([], [], [], [], math.nan, math.nan, 1, "stand-in failure")
        kx = self.k * (1 - self.a) * sf
        ky = self.k * (1 + self.a) * sf
        kx_d, ky_d = kx * dyn, ky * dyn
        c = self.c * df
        ub, fx, bw, dc = [], [], [], []
        for run in self.runs:
            w = np.asarray(run["speed"].values, dtype=float)[:, None]
            names = [str(v) for v in run["probe"].values]
            ang = np.asarray(run["probe_angle"].values, dtype=float) + np.array(
                [p.get(f"angle_offset[{n}]", 0.0) for n in names])
            gz = self.g(run["probe_position"].values)[None, :]
            dx = kx_d - self.m * w ** 2 + 1j * w * c
            dy = ky_d - self.m * w ** 2 + 1j * w * c
            proj_x, proj_y = np.cos(ang)[None, :], np.sin(ang)[None, :]
            unit = gz * (w ** 2 / dx * proj_x - 1j * w ** 2 / dy * proj_y)   # (n_s, n_p)
            ub.append(unit[:, :, None] * self.g(self.planes)[None, None, :])
            fx.append(extra * self.g(0.3) * gz * (1 / dx * proj_x - 1j / dy * proj_y)
                      + np.zeros(unit.shape, dtype=complex))
            bw.append(gz * (kx_d / dx * proj_x - 1j * ky_d / dy * proj_y))
            y_static = -self.m * G / ky
            x_static = p.get("static_force_x", 0.0) / kx
            # the journal rises in the film with speed: a speed-dependent centreline
            y_static = y_static * (1.0 / (1.0 + (w / 300.0) ** 2))
            dc.append(gz * (x_static * proj_x + y_static * proj_y))
        wn = math.sqrt(0.5 * (kx_d + ky_d) / self.m)
        onset = (c * wn - p.get("seal_cross_stiffness", 0.0)) / self.q0
        if onset <= 0:
            onset = 0.0
        return Prediction(ub, fx, bw, dc, onset, wn / (2 * math.pi))


def standin_causes(confound=False):
    """Stand-in causes in the cause library's classes (uqrotor.diagnosis.causes);
    ``confound`` adds ``dynamic_stiffness`` (and a cause the rig cannot have, skipped)."""
    deg = math.pi / 180
    extra = [
        Cause("dynamic_stiffness", "dynamic_stiffness", "dynamic stiffness factor", (
            Parameter("dynamic_stiffness_factor", "1", 0.25, 4.0, "log", 1.0, ""),)),
        Cause("misalignment", "misalignment", "bush offset", (), False,
              "the rig is statically determinate"),
    ] if confound else []
    return extra + [
        Cause("stiffness", "stiffness", "support stiffness factor", (
            Parameter("stiffness_factor", "1", 0.25, 4.0, "log", 1.0, "stiffness factor"),)),
        Cause("damping", "damping", "damping factor", (
            Parameter("damping_factor", "1", 0.2, 5.0, "log", 1.0, "damping factor"),)),
        Cause("probe_angle[p0]", "probe_angle", "probe p0 angle off", (
            Parameter("angle_offset[p0]", "rad", -10 * deg, 10 * deg, "linear", 0.0,
                      "angle error of p0"),)),
        Cause("seal", "seal", "cross-coupled seal stiffness and a static force", (
            Parameter("seal_cross_stiffness", "N/m", -2000.0, 4000.0, "linear", 0.0, ""),
            Parameter("static_force_x", "N", -200.0, 200.0, "linear", 0.0, ""))),
        Cause("bow", "bow", "residual bow", (
            Parameter("bow_amplitude", "m", 0.0, 200e-6, "linear", 0.0, ""),
            Parameter("bow_angle", "rad", -math.pi, math.pi, "linear", 0.0, "")),
            linear=("bow_amplitude", "bow_angle")),
    ]


RIG_DOCUMENT = {"unbalances": [{"position": 0.3, "mass_radius": 2e-4, "phase_deg": 30.0}]}
PROBES = (("p0", 0.3, 0.0), ("p1", 0.3, math.pi / 2), ("p2", 0.15, math.pi / 4),
          ("p3", 0.15, 3 * math.pi / 4))


def empty_run(name="run1", speeds_rpm=None, added=(), probes=PROBES, dc=True, onset=None,
              slow_roll_max_rpm=None, noise=0.5e-6):
    """A measurement/2-shaped dataset with zero readings (filled by :func:`synthesize`)."""
    rpm = np.linspace(100.0, 5000.0, 30) if speeds_rpm is None else np.asarray(speeds_rpm)
    w = rpm * 2 * math.pi / 60
    n_p = len(probes)
    ds = xr.Dataset(
        {"amp_1x": (("speed", "probe"), np.zeros((rpm.size, n_p))),
         "phase_1x": (("speed", "probe"), np.zeros((rpm.size, n_p)))},
        coords={"speed": w, "speed_rpm": ("speed", rpm),
                "probe": [p[0] for p in probes],
                "probe_position": ("probe", [p[1] for p in probes]),
                "probe_angle": ("probe", [p[2] for p in probes]),
                "probe_housing": ("probe", ["" for _ in probes])},
        attrs={"uqrotor_schema": "measurement/2", "run": name, "noise_1x": noise,
               "added_unbalances": json.dumps([{"mass_radius": m, "angle_deg": a,
                                                "position": z} for m, a, z in added]),
               "amplitude": "zero-to-peak", "rotation": "ccw"})
    if dc:
        ds["dc_gap"] = (("speed", "probe"), np.zeros((rpm.size, n_p)))
        ds.attrs["noise_dc_gap"] = 0.5e-6
    if onset is not None:
        ds["onset_speed"] = ((), float(onset))
        ds["subsync_freq"] = (("speed",), np.full(rpm.size, np.nan))
        ds.attrs["noise_onset_speed"] = 5.0
        ds.attrs["noise_subsync_freq"] = 0.3
    if slow_roll_max_rpm is not None:
        ds.attrs["slow_roll_max_rpm"] = float(slow_roll_max_rpm)
    return ds


def synthesize(model, runs, params, *, unbalance, slow_roll, dc_reference=None, seed=0,
               noise=0.5e-6, bow=0j):
    """Fill ``runs`` with the stand-in's readings for ``params``, the actual residual
    unbalance (complex, kg m, at plane 0), per-probe slow roll (complex, m) and noise."""
    rng = np.random.default_rng(seed)
    pred = model.predict(params)
    out = []
    for r, run in enumerate(runs):
        added = np.zeros(model.planes.size, dtype=complex)
        for it in json.loads(run.attrs["added_unbalances"]):
            j = int(np.argmin(np.abs(model.planes - it["position"])))
            added[j] += it["mass_radius"] * np.exp(1j * math.radians(it["angle_deg"]))
        u = added.copy()
        u[0] += unbalance
        x = pred.fixed_response[r] + pred.unbalance_response[r] @ u \
            + np.asarray(slow_roll)[None, :] + pred.bow_response[r] * bow
        x = x + noise * (rng.standard_normal(x.shape) + 1j * rng.standard_normal(x.shape))
        ds = run.copy(deep=True)
        ds["amp_1x"].values[:] = np.abs(x)
        ds["phase_1x"].values[:] = -np.angle(x)
        if "dc_gap" in ds:
            ref = np.zeros(x.shape[1]) if dc_reference is None else np.asarray(dc_reference)
            ds["dc_gap"].values[:] = pred.dc[r] + ref[None, :] + 0.5e-6 * rng.standard_normal(
                x.shape)
        if "onset_speed" in ds.variables and math.isfinite(float(ds["onset_speed"])):
            onset = pred.onset_speed + 5.0 * rng.standard_normal()
            ds["onset_speed"] = ((), onset)
            f = np.where(ds["speed"].values >= onset,
                         pred.whirl_frequency + 0.3 * rng.standard_normal(ds.sizes["speed"]),
                         np.nan)
            ds["subsync_freq"] = (("speed",), f)
        out.append(ds)
    return out
