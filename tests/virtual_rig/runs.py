"""Virtual-rig run-ups order-tracked into noise-free truth datasets (``virtual_truth/1``).

A truth dataset holds, per run and speed bin (a dwell of the stepped run) and probe
**plane** (an axial position with a housing, where a rig has its probe pairs), the 1X vectors
of the x and the y displacement (complex, m, model frame), their dc (m), the
sub-synchronous frequency (Hz) and complex amplitudes of x and y and its growth rate over the
dwell (1/s): everything the measurement layer (:mod:`measure`) needs to read any probe at any
sensing angle of that plane (readings are linear in x and y); per run the onset speed
estimated from the growth rates (:func:`growth_onset`). Plus the case labels (hidden cause,
its true parameters, the scatter) as JSON attributes.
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


def _growth_rate(t: np.ndarray, th: np.ndarray, x: np.ndarray, freq: float,
                 chunk_revs: int = 8) -> tuple[float, float]:
    """Growth rate [1/s] of the component at ``freq`` [Hz] over a dwell (log-linear fit of
    its Hann-demodulated amplitude in chunks of ``chunk_revs`` revolutions) and the
    amplitude of the last chunk."""
    edges = np.arange(th[0], th[-1], 2 * math.pi * chunk_revs)
    tc, amp = [], []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        sel = (th >= lo) & (th < hi)
        if sel.sum() < 16:
            continue
        tt = t[sel]
        w = np.sin(math.pi * np.linspace(0.0, 1.0, tt.size)) ** 2
        seg = x[sel] - np.average(x[sel], axis=0, weights=w)
        z = 2 * (w[:, None] * seg * np.exp(-2j * math.pi * freq * tt)[:, None]).sum(0) / w.sum()
        tc.append(tt.mean())
        amp.append(float(np.sqrt(np.sum(np.abs(z) ** 2))))
    if len(amp) < 3 or min(amp) <= 0:
        return math.nan, (amp[-1] if amp else math.nan)
    slope = np.polyfit(np.array(tc), np.log(np.array(amp)), 1)[0]
    return float(slope), amp[-1]


def track_run(res: dict, speed_bins: np.ndarray) -> dict:
    """Order-track the dwells of one stepped run (the recorded revolutions at the end of
    each dwell); bins the run did not complete (it tripped) are NaN."""
    n_b, n_s = speed_bins.size, res["signals"].shape[1]
    x1 = np.full((n_b, n_s), np.nan + 0j)
    dc = np.full((n_b, n_s), np.nan)
    sub = np.full((n_b, n_s), np.nan + 0j)
    freq = np.full(n_b, np.nan)
    growth = np.full(n_b, np.nan)
    revs = int(res["record_revs"])
    for k, w in enumerate(speed_bins):
        sel = np.nonzero(res["segment"] == res["dwells"][k])[0]
        if sel.size < 32:
            break
        th = res["angle"][sel]
        dwell_revs = (th[-1] - th[0]) / (2 * math.pi)
        if dwell_revs < revs - 0.5 or (k + 1 < n_b and res["status"] == 2
                                       and sel[-1] == res["segment"].size - 1):
            break                                   # the run tripped in this dwell
        rec = sel[th >= th[-1] - 2 * math.pi * revs]
        tb = track_bins(res["time"][rec], res["signals"][rec], res["angle"][rec],
                        np.full(rec.size, w), [w], revolutions=revs - 2,
                        subsync_revolutions=revs - 2, min_ratio=0.2, max_ratio=0.9,
                        subsync_floor=1e-9)
        x1[k], dc[k], sub[k] = tb.response_1x[0], tb.dc[0], tb.subsync_phasor[0]
        freq[k] = tb.subsync_freq[0]
        if np.isfinite(freq[k]):
            growth[k], _ = _growth_rate(res["time"][sel], th, res["signals"][sel], freq[k])
    return {"speed": speed_bins, "x1": x1, "dc": dc, "sub_freq": freq, "sub": sub,
            "growth": growth}


def growth_onset(speed: np.ndarray, amp: np.ndarray, growth: np.ndarray,
                 saturation: float) -> tuple[float, float]:
    """Onset speed of a stepped run from the sub-synchronous growth rates of its dwells.

    Below the threshold the ambient-driven whirl mode is a stationary response: its fitted
    growth rate is noise about zero. Only dwells with a sub-synchronous component of at least
    0.1 um count (below it the rate is numerical noise). A dwell counts as growing when its
    rate exceeds ``max(2 g_n, 0.25 g_max)`` (``g_n`` 1.5 x their median absolute rate,
    ``g_max`` the largest) and its amplitude 3 times the ambient one (the median over the
    dwells that do not grow); the run has an onset only if its largest sub-synchronous
    amplitude is at least 10 times the ambient one. The first unstable dwell ``u`` is the
    first of two consecutive growing dwells; the growth rate is fitted as linear in the speed
    over the dwells ``u`` to ``u + 2`` that have not saturated (amplitude below
    ``saturation``) and extrapolated to zero, the result kept between dwell ``u - 2`` and
    ``u`` (with one usable dwell: the middle). NaN when there is no onset. Returns
    (onset [rad/s], ambient amplitude [m])."""
    ok = np.isfinite(growth) & np.isfinite(amp)
    if ok.sum() < 4:
        return math.nan, math.nan
    big = ok & (amp >= 1e-7)
    if not big.any():
        return math.nan, math.nan
    g_n = 1.5 * float(np.median(np.abs(growth[big])))
    thr = max(2.0 * g_n, 0.25 * float(np.nanmax(growth[big])), 1e-6)
    ambient = float(np.median(amp[big & (growth <= thr)])) if np.any(
        big & (growth <= thr)) else float(np.median(amp[big]))
    grows = big & (growth > thr) & (amp > 3.0 * ambient)
    if not (np.nanmax(amp[ok]) >= 10.0 * ambient):
        return math.nan, ambient
    hits = [k for k in range(growth.size - 1) if grows[k] and (grows[k + 1] or not ok[k + 1])]
    if not hits:
        return math.nan, ambient
    u = hits[0]
    use = [k for k in range(u, min(u + 3, growth.size))
           if ok[k] and growth[k] > 0 and (k == u or amp[k] < saturation)]
    lo, hi = float(speed[max(u - 2, 0)]), float(speed[u])
    if len(use) >= 2:
        p = np.polyfit(speed[use], growth[use], 1)
        est = -p[1] / p[0] if p[0] > 0 else 0.5 * (lo + hi)
        return float(np.clip(est, lo, hi)), ambient
    return 0.5 * (lo + hi), ambient


def run_case(doc: dict, spec: TruthSpec, *, planes: list[dict], speed_bins: np.ndarray,
             runs: list[dict], labels: dict, run_options: dict) -> xr.Dataset:
    """Simulate and track every run of a case into one truth dataset.

    ``runs``: ``[{"name", "added": [...]}]`` (added unbalances of each run)."""
    t0 = time.time()
    truth = TruthRig(doc, spec, speed_max=float(np.max(speed_bins)))
    if spec.thermal:
        truth.set_thermal(np.linspace(float(speed_bins[0]), float(speed_bins[-1]), 24))
    c_min = float(truth.bf[:, 2].min())
    opts = dict(run_options)
    # dwell: 8 time constants of the slowest decaying mode at that speed, within limits
    lo, hi = opts.pop("settle_min"), opts.pop("settle_max")
    rate = truth.decay_rates(speed_bins)
    settle = np.clip(np.where(rate > 0, 8.0 / np.maximum(rate, 1e-9), lo), lo, hi)
    top = float(np.max(speed_bins))
    threshold = truth.threshold(np.linspace(0.25 * top, 1.1 * top, 69))
    parts = []
    meta = []
    for k, r in enumerate(runs):
        res = truth.run(speed_bins, planes=planes, added=r["added"], seed=k, settle=settle,
                        **opts)
        tr = track_run(res, speed_bins)
        amp = np.sqrt(np.nansum(np.abs(tr["sub"]) ** 2, axis=1))
        amp[~np.isfinite(tr["x1"][:, 0])] = np.nan
        onset, floor = growth_onset(speed_bins, amp, tr["growth"], 0.3 * c_min)
        done = np.isfinite(tr["x1"][:, 0])
        top_run = float(speed_bins[done][-1]) if done.any() else 0.0
        whirl = bool(np.nanmax(np.where(done, amp, 0.0)) >= 10.0 * floor) if math.isfinite(
            floor) else False
        # the onset the run reports: the truth's threshold if the run reached it and whirled
        seen = bool(math.isfinite(threshold) and (top_run >= threshold or res["status"] == 2)
                    and whirl)
        n_p = len(planes)
        ds = xr.Dataset(
            {"x1_re": (("speed", "plane", "axis"), tr["x1"].real.reshape(-1, n_p, 2)),
             "x1_im": (("speed", "plane", "axis"), tr["x1"].imag.reshape(-1, n_p, 2)),
             "dc": (("speed", "plane", "axis"), tr["dc"].reshape(-1, n_p, 2)),
             "sub_re": (("speed", "plane", "axis"), tr["sub"].real.reshape(-1, n_p, 2)),
             "sub_im": (("speed", "plane", "axis"), tr["sub"].imag.reshape(-1, n_p, 2)),
             "sub_freq": (("speed",), tr["sub_freq"]),
             "growth_rate": (("speed",), tr["growth"]),
             "onset_growth": ((), onset), "subsync_floor": ((), floor),
             "onset_seen": ((), int(seen))},
            coords={"speed": speed_bins}).expand_dims(run=[r["name"]])
        parts.append(ds)
        meta.append({"name": r["name"], "added": r["added"], "status": int(res["status"]),
                     "steps": int(res["steps"]), "newton_max": int(res["newton_max"]),
                     "top_speed": float(res["speed"].max()), "clearance_min": c_min,
                     "settle_s": settle.tolist()})
    out = xr.concat(parts, dim="run")
    out = out.assign_coords(plane=np.arange(len(planes)), axis=["x", "y"])
    out.attrs.update({
        "uqrotor_schema": SCHEMA, "planes": json.dumps(planes), "runs": json.dumps(meta),
        "labels": json.dumps(labels), "spec": json.dumps(spec.to_dict()),
        "run_options": json.dumps(run_options),
        "threshold": threshold,
        "mode_frequencies_hz": json.dumps(truth.mode_frequencies_hz.tolist()),
        "thermal_rise_top_K": json.dumps(getattr(truth, "thermal_rise", np.zeros((1, 1)))
                                         [:, -1].tolist()),
        "cpu_seconds": time.time() - t0})
    return out
