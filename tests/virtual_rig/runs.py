"""Virtual-rig run-ups order-tracked into noise-free truth datasets (``virtual_truth/1``).

A truth dataset holds, per run and speed bin and probe **plane** (an axial position with a
housing, where a rig has its probe pairs), the 1X vectors of the x and the y displacement
(complex, m, model frame), their dc (m), the sub-synchronous frequency (Hz) and complex
amplitudes of x and y: everything the measurement layer (:mod:`measure`) needs to read any
probe at any sensing angle of that plane (readings are linear in x and y). Plus the case
labels (hidden cause, its true parameters, the scatter) as JSON attributes.
"""

from __future__ import annotations

import json
import math
import time

import numpy as np
import xarray as xr
from truth_model import TruthRig, TruthSpec

from uqrotor.analysis.order_tracking import track_bins

SCHEMA = "virtual_truth/1"


def track_run(res: dict, speed_bins: np.ndarray, revolutions: int = 8,
              subsync_revolutions: int = 16) -> dict:
    """Order-track one run; bins beyond the recorded speed range are dropped."""
    half = math.pi * max(revolutions, subsync_revolutions)
    keep = []
    for b in speed_bins:
        idx = np.nonzero(res["speed"] >= b)[0]
        if idx.size == 0:
            break
        th = res["angle"][idx[0]]
        if th - half < res["angle"][0] or th + half > res["angle"][-1]:
            if th - half < res["angle"][0]:
                continue          # too close to the start of the record
            break                 # the run ended (tripped) before this bin's window
        keep.append(b)
    bins = np.array(keep)
    tb = track_bins(res["time"], res["signals"], res["angle"], res["speed"], bins,
                    revolutions=revolutions, subsync_revolutions=subsync_revolutions,
                    subsync_floor=1e-9)
    return {"speed": bins, "x1": tb.response_1x, "dc": tb.dc, "sub_freq": tb.subsync_freq,
            "sub": tb.subsync_phasor, "speed_change": tb.speed_change}


def run_case(doc: dict, spec: TruthSpec, *, planes: list[dict], speed_bins: np.ndarray,
             runs: list[dict], w0: float, w1: float, kappa: float,
             labels: dict) -> xr.Dataset:
    """Simulate and track every run of a case into one truth dataset.

    ``runs``: ``[{"name", "added": [...]}]`` (added unbalances of each run)."""
    t0 = time.time()
    truth = TruthRig(doc, spec, speed_max=w1)
    if spec.thermal:
        truth.set_thermal(np.linspace(w0, w1, 24))
    parts = []
    meta = []
    for k, r in enumerate(runs):
        res = truth.run(w0=w0, w1=w1, kappa=kappa, planes=planes, added=r["added"], seed=k)
        tr = track_run(res, speed_bins)
        n_p = len(planes)
        x1 = tr["x1"].reshape(-1, n_p, 2)
        dc = tr["dc"].reshape(-1, n_p, 2)
        sub = tr["sub"].reshape(-1, n_p, 2)
        ds = xr.Dataset(
            {"x1_re": (("speed", "plane", "axis"), x1.real),
             "x1_im": (("speed", "plane", "axis"), x1.imag),
             "dc": (("speed", "plane", "axis"), dc),
             "sub_re": (("speed", "plane", "axis"), sub.real),
             "sub_im": (("speed", "plane", "axis"), sub.imag),
             "sub_freq": (("speed",), tr["sub_freq"]),
             "speed_change": (("speed",), tr["speed_change"])},
            coords={"speed": tr["speed"]})
        ds = ds.reindex(speed=speed_bins).expand_dims(run=[r["name"]])
        parts.append(ds)
        meta.append({"name": r["name"], "added": r["added"], "status": int(res["status"]),
                     "steps": int(res["steps"]), "newton_max": int(res["newton_max"]),
                     "top_speed": float(res["speed"].max())})
    out = xr.concat(parts, dim="run")
    out = out.assign_coords(plane=np.arange(len(planes)), axis=["x", "y"])
    out.attrs.update({
        "uqrotor_schema": SCHEMA, "planes": json.dumps(planes), "runs": json.dumps(meta),
        "labels": json.dumps(labels), "spec": json.dumps(spec.to_dict()),
        "ramp": json.dumps({"w0": w0, "w1": w1, "kappa": kappa}),
        "mode_frequencies_hz": json.dumps(truth.mode_frequencies_hz.tolist()),
        "thermal_rise_top_K": json.dumps(getattr(truth, "thermal_rise", np.zeros((1, 1)))
                                         [:, -1].tolist()),
        "cpu_seconds": time.time() - t0})
    return out
