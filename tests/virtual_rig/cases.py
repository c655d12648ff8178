"""Seeded case sets of the virtual rig: the hidden effect and its size drawn per case.

Each case is a :class:`Case`: the rig, the hidden cause (or ``none``), the truth spec (scatter
within the rig's tolerances plus the effect), the runs (a reference run and a run with a trial
weight), the measurement-layer draw (:mod:`measure`) and the **labels**: the true values of
the candidate parameters the acceptance tests compare with (``checks``).

Scatter of every case (inside the rig files' ``[tolerances]``, drawn within 70 % of each
half-width): viscosity factor, clearance per bearing, residual unbalance magnitude and angle,
bush offsets (three-bearing rig). Effects (sizes outside the tolerances by a clear margin):

==============  ===========================================================================
cause           truth (``truth_model``) and size
==============  ===========================================================================
viscosity       every film's viscosity x 0.62-0.8 or 1.25-1.6
thermal         Vogel oil heated by the virtual rig's heat balance, 5-12 K at the top speed
clearance       one bearing (half the cases) or all worn: radial clearance x 1.25-1.6
support         two-mass pedestals under every bearing, first horizontal mode at 0.35-0.8 of
                the top speed, vertical 1.6-2.4 times higher, zeta 0.03-0.08
seal            speed-dependent cross-coupled annular seal at the heaviest disk (swirl
                0.4-0.7), cross stiffness at the nominal threshold 4-12 % of k_ref
bow             half-sine bow, mid-span amplitude 0.6-1.5 unbalance eccentricities
probe_angle     one probe's sensing axis 3-7 deg off its stated angle (measurement layer)
misalignment    three-bearing rig: the middle bush 40-100 um up or down
unknown         stator-fixed radial force ~ speed^2 at the heaviest disk, 0.3-0.6 of the
                rotor weight at the top speed (no candidate has it)
none            scatter only
==============  ===========================================================================
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from truth_model import TruthSpec

HERE = Path(__file__).resolve().parent
RIG_DIR = HERE.parents[1] / "data" / "measurements" / "rigs"
TWO_PI = 2 * math.pi
RPM = TWO_PI / 60.0

#: rig setups: probe planes (x, y of each), probes (name, plane, stated angle, housing),
#: speed bins [rad/s] (the dwells of the stepped run), dwell settings, ambient force rms [N],
#: trial weight, measurement noise [m]
RIGS: dict[str, dict[str, Any]] = {
    "laval": {
        "file": RIG_DIR / "virtual_laval.toml",
        "planes": [{"position": 0.0, "housing": "bearing1"}, {"position": 0.29, "housing": ""}],
        "probes": [("bearing1_x", 0, 0.0, "bearing1"), ("bearing1_y", 0, 90.0, "bearing1"),
                   ("disk_x", 1, 0.0, ""), ("disk_y", 1, 90.0, "")],
        "bins": TWO_PI * np.r_[3.0, 4.0, 5.0, np.arange(7.0, 50.6, 1.5)],
        "run": {"settle_min": 1.0, "settle_max": 8.0, "ramp_time": 0.5, "record_revs": 16},
        "ambient": 0.01,
        "trial": {"mass_radius": 2.0e-5, "angle_deg": 120.0, "position": 0.29},
        "noise_1x": 0.3e-6, "noise_dc": 0.3e-6, "effect_position": 0.29,
    },
    "jeffcott": {
        "file": RIG_DIR / "virtual_jeffcott_inboard.toml",
        "planes": [{"position": 0.05, "housing": "bearing1"}, {"position": 0.7, "housing": ""}],
        "probes": [("bearing1_x", 0, 0.0, "bearing1"), ("bearing1_y", 0, 90.0, "bearing1"),
                   ("disc_x", 1, 0.0, ""), ("disc_y", 1, 90.0, "")],
        "bins": RPM * np.r_[300.0, 400.0, 500.0, np.arange(800.0, 7001.0, 250.0)],
        "run": {"settle_min": 0.5, "settle_max": 4.0, "ramp_time": 0.5, "record_revs": 16},
        "ambient": 1.0,
        "trial": {"mass_radius": 5.0e-3, "angle_deg": 120.0, "position": 0.7},
        "noise_1x": 0.3e-6, "noise_dc": 0.3e-6, "effect_position": 0.7,
    },
    "three_bearing": {
        "file": RIG_DIR / "virtual_three_bearing.toml",
        "planes": [{"position": 0.4, "housing": "bearing2"}, {"position": 0.2, "housing": ""}],
        "probes": [("bearing2_x", 0, 0.0, "bearing2"), ("bearing2_y", 0, 90.0, "bearing2"),
                   ("disc1_x", 1, 0.0, ""), ("disc1_y", 1, 90.0, "")],
        "bins": RPM * np.r_[900.0, 1100.0, 1300.0, np.arange(1700.0, 11701.0, 400.0)],
        "run": {"settle_min": 0.3, "settle_max": 3.0, "ramp_time": 0.3, "record_revs": 16},
        "ambient": 0.02,
        "trial": {"mass_radius": 2.0e-5, "angle_deg": 120.0, "position": 0.6},
        "noise_1x": 0.2e-6, "noise_dc": 0.2e-6, "effect_position": 0.2,
    },
}

EFFECTS = ("none", "viscosity", "thermal", "clearance", "support", "seal", "bow",
           "probe_angle", "misalignment", "unknown")
#: the designed confound (Laval rig): a viscosity factor of 0.72 raises the onset by about
#: 5 %, as a clearance 1.25 times larger or a negative seal cross-coupling would; with 1X
#: only below the critical (no information on the films) and no dc readings, only the onset
#: tells: the causes that move it are equally good. The dc readings (the static centreline)
#: separate them: a clearance change scales the journal's path, a viscosity change moves it
#: along the same curve, a seal does not move it.
CONFOUND = "confound"
CONFOUND_X1_MAX = TWO_PI * 11.5


@dataclass
class Case:
    """One virtual-rig case."""

    name: str
    rig: str
    cause: str
    seed: int
    spec: TruthSpec
    runs: list[dict]
    measurement: dict
    checks: dict[str, dict] = field(default_factory=dict)
    notes: str = ""
    truth_name: str = ""          # the truth file (a probe_angle case reuses a nominal one)

    def labels(self) -> dict:
        return {"name": self.name, "rig": self.rig, "cause": self.cause, "seed": self.seed,
                "checks": self.checks, "measurement": self.measurement, "notes": self.notes}


def rig_document(rig: str) -> dict:
    with open(RIGS[rig]["file"], "rb") as fh:
        return tomllib.load(fh)


def _tolerance_half_widths(doc: dict) -> dict[str, float]:
    tol = doc.get("tolerances", {})

    def rel(key, default):
        v = str(tol.get(key, default)).replace("+-", "")
        return float(v[:-1]) / 100.0 if v.endswith("%") else float(v)

    return {"clearance": rel("radial_clearance", "+-0%"), "viscosity": rel("viscosity", "0%"),
            "um": rel("unbalance_mass_radius", "0%"), "ua": rel("unbalance_phase_deg", "0"),
            "offset": rel("offset", "0"), "probe": float(tol.get("probe_angle_deg", 0.0))}


def _facts(doc: dict) -> dict:
    """Rotor mass, first pinned natural frequency (k_ref), nominal threshold (for sizes)."""
    from uqrotor.diagnosis.causes import RigFacts

    f = RigFacts.from_document(doc, file="<virtual rig>", bearing_model="short")
    return {"mass": f.rotor_mass, "k_ref": f.k_ref, "weight": f.weight,
            "journal_share": f.rotor_mass / max(1, len(f.journal))}


def _signed(rng, lo, hi):
    return float(rng.uniform(lo, hi) * rng.choice([-1.0, 1.0]))


def _seal_threshold(rig: str) -> float:
    """Nominal linear threshold of the virtual rig's truth [rad/s] (recorded once)."""
    return {"laval": TWO_PI * 43.56, "jeffcott": TWO_PI * 78.4,
            "three_bearing": TWO_PI * 156.9}[rig]


def make_case(rig: str, cause: str, seed: int) -> Case:
    """Draw one case (deterministic in ``(rig, cause, seed)``)."""
    if rig not in RIGS or cause not in (*EFFECTS, CONFOUND):
        raise ValueError(f"unknown rig {rig!r} or cause {cause!r}")
    if cause == "misalignment" and rig != "three_bearing":
        raise ValueError("misalignment needs the statically indeterminate three-bearing rig")
    setup = RIGS[rig]
    doc = rig_document(rig)
    tol = _tolerance_half_widths(doc)
    code = EFFECTS.index(cause) if cause in EFFECTS else len(EFFECTS)
    ss = np.random.SeedSequence([seed, code, list(RIGS).index(rig)])
    rng = np.random.default_rng(ss)
    bearings = [str(b["name"]) for b in doc["bearings"]]
    inside = 0.7
    spec = TruthSpec(seed=seed, ambient_rms=setup["ambient"])
    spec.viscosity_factor = 1.0 + rng.uniform(-inside, inside) * tol["viscosity"]
    spec.clearance_factor = {b: 1.0 + rng.uniform(-inside, inside) * tol["clearance"]
                             for b in bearings}
    unb = []
    for u in doc.get("unbalances", []):
        unb.append({"position": float(u["position"]),
                    "mass_radius": float(u["mass_radius"]) * (
                        1.0 + rng.uniform(-inside, inside) * tol["um"]),
                    "angle_deg": float(u.get("phase_deg", 0.0))
                    + rng.uniform(-inside, inside) * tol["ua"]})
    spec.unbalances = unb
    if tol["offset"] > 0:
        spec.offsets = {b: (float(rng.uniform(-inside, inside) * tol["offset"]),
                            float(rng.uniform(-inside, inside) * tol["offset"]))
                        for b in bearings}
    facts = _facts(doc)
    checks: dict[str, dict] = {}
    notes = ""
    trial_angle = float(setup["trial"]["angle_deg"] + rng.uniform(-30.0, 30.0))
    runs = [{"name": "reference", "added": []},
            {"name": "trial_weight", "added": [dict(setup["trial"], angle_deg=trial_angle)]}]
    if cause == "viscosity":
        f = math.exp(_signed(rng, math.log(1.25), math.log(1.6)))
        spec.viscosity_factor *= f
        checks["viscosity_factor"] = {"true": spec.viscosity_factor, "nominal": 1.0,
                                      "scale": "log"}
    elif cause == "thermal":
        spec.thermal = {"dT_top": float(rng.uniform(5.0, 12.0)), "supply_c": 40.0,
                        "feed": 0.3}
        notes = "no parameter check: the truth's Vogel law has no exact candidate value"
    elif cause == "clearance":
        worn = bearings if rng.uniform() < 0.5 else [bearings[int(rng.integers(len(bearings)))]]
        f = float(rng.uniform(1.25, 1.6))
        for b in worn:
            spec.clearance_factor[b] *= f
        for b in bearings:
            c0 = float(next(t for t in doc["bearings"] if t["name"] == b)["radial_clearance"])
            if b in worn:
                checks[f"radial_clearance[{b}]"] = {"true": c0 * spec.clearance_factor[b],
                                                    "nominal": c0, "scale": "linear"}
    elif cause == "support":
        top = float(setup["bins"][-1])
        fh = float(rng.uniform(0.35, 0.8)) * top
        ratio_v = float(rng.uniform(1.6, 2.4))
        m1 = float(rng.uniform(0.3, 1.0)) * facts["journal_share"]
        m2 = float(rng.uniform(1.0, 3.0)) * m1
        k2_over_k1 = float(rng.uniform(4.0, 10.0))
        zeta = float(rng.uniform(0.03, 0.08))
        peds = {}
        for b in bearings:
            s = float(rng.uniform(0.92, 1.08))
            # k1 such that the pedestal alone (housing + base, journal free) has its first
            # horizontal mode at fh: solve the 2-DOF eigenproblem for the k1 scale
            k1x = _k1_for_mode(m1, m2, k2_over_k1, s * fh)
            k1y = _k1_for_mode(m1, m2, k2_over_k1, s * fh * ratio_v)
            peds[b] = {"m1": m1, "m2": m2, "k1x": k1x, "k1y": k1y, "k2x": k2_over_k1 * k1x,
                       "k2y": k2_over_k1 * k1y, "zeta": zeta}
        spec.pedestals = peds
        checks["pedestal_frequency_x"] = {"true": fh / TWO_PI, "nominal": math.inf,
                                          "scale": "relative", "units": "Hz"}
    elif cause == "seal":
        w_th = _seal_threshold(rig)
        kc = float(rng.uniform(0.04, 0.12)) * facts["k_ref"]
        swirl = float(rng.uniform(0.4, 0.7))
        c_s = kc / (swirl * w_th)
        k_s = float(rng.uniform(0.0, 0.05)) * facts["k_ref"]
        spec.seal = {"position": setup["effect_position"], "K": k_s, "C": c_s, "swirl": swirl}
        checks["seal_cross_stiffness"] = {"true": kc, "nominal": 0.0, "scale": "linear",
                                          "note": "truth's k_c = swirl C w at the nominal "
                                                  "threshold; it grows with speed"}
    elif cause == "bow":
        e_u = float(doc["unbalances"][0]["mass_radius"]) / _disk_mass(doc)
        amp = float(rng.uniform(0.6, 1.5)) * e_u
        ang = float(rng.uniform(-180.0, 180.0))
        spec.bow = {"amplitude": amp, "angle_deg": ang}
        checks["bow_amplitude"] = {"true": amp, "nominal": 0.0, "scale": "linear",
                                   "note": "half-sine vs the candidate's arc: mid-span values"}
    elif cause == "misalignment":
        mid = bearings[1]
        dy = _signed(rng, 40e-6, 100e-6)
        ox, oy = spec.offsets.get(mid, (0.0, 0.0))
        spec.offsets[mid] = (ox, oy + dy)
        checks[f"offset_y[{mid}]"] = {"true": oy + dy, "nominal": 0.0, "scale": "linear"}
    elif cause == CONFOUND:
        spec.viscosity_factor *= 0.72
        checks["viscosity_factor"] = {"true": spec.viscosity_factor, "nominal": 1.0,
                                      "scale": "log"}
    elif cause == "unknown":
        frac = float(rng.uniform(0.3, 0.6))
        spec.radial_force = {"position": setup["effect_position"],
                             "force": frac * facts["weight"],
                             "angle_deg": float(rng.uniform(0.0, 360.0)),
                             "speed_ref": float(setup["bins"][-1])}
    meas = _measurement_draw(rng, setup, cause, tol)
    if cause == CONFOUND:
        meas.update(file_form={"format": "nc"}, missing_probe="", x1_max_speed=CONFOUND_X1_MAX,
                    dc=False)
    truth_name = f"{rig}-{cause}-{seed}"
    if cause == "probe_angle":
        # the rig itself is nominal: the truth of the nominal case of the same seed
        base = make_case(rig, "none", seed)
        spec, runs, truth_name = base.spec, base.runs, base.truth_name
        p = meas["angle_error_probe"]
        checks[f"angle_offset[{p}]"] = {"true": math.radians(meas["angle_error_deg"]),
                                        "nominal": 0.0, "scale": "linear"}
    return Case(name=f"{rig}-{cause}-{seed}", rig=rig, cause=cause, seed=seed, spec=spec,
                runs=runs, measurement=meas, checks=checks, notes=notes,
                truth_name=truth_name)


def _disk_mass(doc: dict) -> float:
    from uqrotor.diagnosis.causes import RigFacts

    f = RigFacts.from_document(doc, file="<virtual rig>", bearing_model="short")
    return max(d.mass for d in f.rig.system.rotor.disks)


def _k1_for_mode(m1: float, m2: float, r: float, f1: float) -> float:
    """Housing spring k1 (base spring r k1) giving the 2-DOF pedestal its first mode at f1
    [rad/s] (housing m1 on k1 to base m2 on r k1 to ground)."""
    m = np.diag([m1, m2])
    k = np.array([[1.0, -1.0], [-1.0, 1.0 + r]])
    lam = np.min(np.real(np.linalg.eigvals(np.linalg.solve(m, k))))
    return f1 ** 2 / lam


def _measurement_draw(rng, setup: dict, cause: str, tol: dict) -> dict:
    """Per-case measurement layer: runout, dc references, probe angle errors, file form."""
    probes = [p[0] for p in setup["probes"]]
    runout = {p: [float(rng.uniform(1e-6, 5e-6)), float(rng.uniform(0.0, 360.0))]
              for p in probes}
    dc_ref = {p: float(rng.uniform(-200e-6, 200e-6)) for p in probes}
    angle_err = {p: float(rng.uniform(-0.7, 0.7) * tol["probe"]) for p in probes}
    out = {"runout": runout, "dc_reference": dc_ref, "angle_error": angle_err,
           "noise_seed": int(rng.integers(2 ** 31))}
    if cause == "probe_angle":
        p = probes[int(rng.integers(len(probes)))]
        err = _signed(rng, 3.0, 7.0)
        angle_err[p] = err
        out["angle_error_probe"], out["angle_error_deg"] = p, err
    forms = [{"format": "nc"}, {"format": "csv"},
             {"format": "nc", "amplitude": "peak-to-peak"},
             {"format": "csv", "phase_reference": "probe", "notch_angle_deg": 35.0},
             {"format": "nc", "rotation": "cw", "keyphasor_angle_deg": 60.0},
             {"format": "csv", "dc_reading": "gap", "keyphasor_angle_deg": 300.0}]
    out["file_form"] = forms[int(rng.integers(len(forms)))]
    out["missing_probe"] = probes[int(rng.integers(len(probes)))] if rng.uniform() < 0.25 \
        else ""
    if out["missing_probe"] and cause == "probe_angle" and \
            out["missing_probe"] == out["angle_error_probe"]:
        out["missing_probe"] = ""
    return out


def case_set(rigs=tuple(RIGS), causes=EFFECTS, seeds=(0,)) -> list[Case]:
    """Every applicable (rig, cause, seed) case."""
    out = []
    for rig in rigs:
        for cause in causes:
            if cause == "misalignment" and rig != "three_bearing":
                continue
            for s in seeds:
                out.append(make_case(rig, cause, s))
    return out
