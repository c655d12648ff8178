"""The virtual rig's measurement layer (applied at test time: cheap and seeded).

From a noise-free truth (:mod:`runs`) and a case's measurement draw (:mod:`cases`) it makes
the ``measurement/2`` runs a rig engineer would hand over, and writes them in the case's file
form (netCDF or CSV + TOML; zero-to-peak or peak-to-peak; keyphasor or per-probe phase
reference; counter-clockwise or clockwise; position or gap dc readings), so that the
diagnosis reads them through :func:`uqrotor.diagnosis.measurement.load_run` like any user's
file. What it adds:

* each probe reads its plane's x and y along its **actual** sensing angle (the stated angle
  plus the case's angle error: within the tolerance, or 3-7 deg off for a ``probe_angle``
  case); the file states the nominal angle;
* a constant slow-roll (runout) vector per probe, the same in every run (1-5 um);
* a constant dc reference per probe (the gap voltage's arbitrary zero, +-200 um);
* Gaussian noise of the stated 1-sigma (in-phase and quadrature parts of the 1X, dc,
  sub-synchronous frequency, onset speed);
* a missing probe (a quarter of the cases): its columns are NaN in every run;
* optionally (the designed confound) 1X readings only up to ``x1_max_speed`` and no dc;
* the onset speed: the truth's own linear stability threshold (its reduced model and
  film table, seal and pedestals included: where a slow run-up with ambient excitation
  starts to whirl) plus Gaussian noise of ``NOISE_ONSET`` of the speed, which is also the
  stated 1-sigma, when the run reached it and whirled, or tripped (the orbit reached the
  trip eccentricity: an instability no data reduction misses) above the threshold, or dwelt
  above it with a growing sub-synchronous component (positive growth rate, amplitude 3 x
  the ambient floor) (else NaN: no onset in the range).
  The run-ups' own onset estimates are kept in the truth for the record: a level crossing
  was 6-9 % late on the Laval rig and the dwell growth-rate estimate
  (:func:`runs.growth_onset`) scattered by +-1.5 bins between two runs of one rig, so a data
  reduction of that quality would need a stated noise of 3-5 %;
* the readings end where the truth run tripped;
* sub-synchronous frequency where its amplitude exceeds ``SUBSYNC_FLOOR`` x the 1X noise.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import xarray as xr
from cases import RIGS, Case

from uqrotor.diagnosis.measurement import run_dataset, write_run

SUBSYNC_FLOOR = 5.0
NOISE_SUBSYNC_FREQ = 0.3           # Hz
NOISE_ONSET = 0.015                # of the onset speed


def _probe_reading(truth: xr.Dataset, run: int, plane: int, angle: float, key: str):
    re = truth[f"{key}_re"].values[run, :, plane] if key != "dc" else None
    if key == "dc":
        xy = truth["dc"].values[run, :, plane]
        return xy[:, 0] * math.cos(angle) + xy[:, 1] * math.sin(angle)
    im = truth[f"{key}_im"].values[run, :, plane]
    z = re + 1j * im
    return z[:, 0] * math.cos(angle) + z[:, 1] * math.sin(angle)


def measured_runs(truth: xr.Dataset, case: Case) -> list[xr.Dataset]:
    """The case's runs as canonical ``measurement/2`` datasets (noise etc. applied)."""
    setup = RIGS[case.rig]
    meas = case.measurement
    rng = np.random.default_rng(np.random.SeedSequence([meas["noise_seed"], 7]))
    probes = setup["probes"]
    out = []
    run_meta = json.loads(truth.attrs["runs"])
    for r, info in enumerate(run_meta):
        speed_all = truth["speed"].values
        ok = np.isfinite(truth["x1_re"].values[r, :, 0, 0])
        speed = speed_all[ok]
        n = speed.size
        x1 = np.empty((n, len(probes)), dtype=complex)
        dc = np.empty((n, len(probes)))
        sub = np.empty((n, len(probes)), dtype=complex)
        specs = []
        for j, (name, plane, stated, housing) in enumerate(probes):
            actual = math.radians(stated + meas["angle_error"][name])
            x1[:, j] = _probe_reading(truth, r, plane, actual, "x1")[ok]
            dc[:, j] = _probe_reading(truth, r, plane, actual, "dc")[ok]
            sub[:, j] = _probe_reading(truth, r, plane, actual, "sub")[ok]
            ro, ro_deg = meas["runout"][name]
            x1[:, j] += ro * np.exp(1j * math.radians(ro_deg))
            dc[:, j] += meas["dc_reference"][name]
            specs.append({"name": name, "position": setup["planes"][plane]["position"],
                          "angle_deg": stated, "housing": housing})
        s1, sdc = setup["noise_1x"], setup["noise_dc"]
        x1 = x1 + s1 * (rng.standard_normal(x1.shape) + 1j * rng.standard_normal(x1.shape))
        dc = dc + sdc * rng.standard_normal(dc.shape)
        amp_sub = np.abs(sub)
        freq = truth["sub_freq"].values[r][ok].copy()
        found = np.isfinite(freq) & (np.nanmax(np.where(np.isfinite(amp_sub), amp_sub, 0.0),
                                               axis=1) > SUBSYNC_FLOOR * s1)
        freq = np.where(found, freq + NOISE_SUBSYNC_FREQ * rng.standard_normal(n), np.nan)
        amp_meas = np.where(found[:, None], amp_sub, np.nan)
        thr = float(truth.attrs["threshold"])
        tripped = int(info.get("status", 0)) == 2 and math.isfinite(thr) and \
            float(info.get("top_speed", 0.0)) >= thr
        # a dwell above the threshold whose sub-synchronous motion grew out of the ambient
        # level (positive growth rate, 3 x the floor): the run whirled, even if the dwell was
        # too short for the truth's 10 x criterion
        growth = truth["growth_rate"].values[r][ok]
        floor = float(truth["subsync_floor"].values[r])
        amp_s = np.sqrt(np.nansum(np.abs(truth["sub_re"].values[r][ok] + 1j * truth[
            "sub_im"].values[r][ok]) ** 2, axis=(1, 2)))
        grew = bool(math.isfinite(thr) and math.isfinite(floor) and np.any(
            (speed > thr) & np.isfinite(growth) & (growth > 0) & (amp_s >= 3.0 * floor)))
        if int(truth["onset_seen"].values[r]) or tripped or grew:
            noise_onset = NOISE_ONSET * thr
            onset = thr + noise_onset * rng.standard_normal()
        else:
            onset, noise_onset = math.nan, NOISE_ONSET * float(speed[-1])
        if meas.get("x1_max_speed") is not None:
            x1[speed > meas["x1_max_speed"] * (1 + 1e-9)] = np.nan
        missing = meas.get("missing_probe", "")
        if missing:
            j = [p[0] for p in probes].index(missing)
            x1[:, j] = np.nan
            dc[:, j] = np.nan
            amp_meas[:, j] = np.nan
        with_dc = meas.get("dc", True)
        ds = run_dataset(
            speed, specs, x1, noise_1x=s1, dc_gap=dc if with_dc else None,
            noise_dc_gap=sdc if with_dc else None,
            subsync_freq=freq if np.any(np.isfinite(freq)) else None,
            subsync_amp=amp_meas if np.any(np.isfinite(freq)) else None,
            noise_subsync_freq=NOISE_SUBSYNC_FREQ if np.any(np.isfinite(freq)) else None,
            onset_speed=onset, noise_onset_speed=noise_onset,
            added_unbalances=info["added"], run=info["name"],
            description=f"virtual rig {case.rig}, case {case.name}",
            source="tests/virtual_rig (truth_model + runs + measure)",
            seed_entropy=int(meas["noise_seed"]))
        out.append(ds)
    return out


def write_case_runs(runs: list[xr.Dataset], case: Case, directory: Path) -> list[Path]:
    """Write the runs in the case's file form; return the files to hand to the diagnosis."""
    form = dict(case.measurement["file_form"])
    fmt = form.pop("format")
    directory.mkdir(parents=True, exist_ok=True)
    files = []
    for ds in runs:
        path = directory / f"{case.name}_{ds.attrs['run']}.{fmt}"
        files.append(write_run(ds, path, **form)[0])
    return files
