"""Paper 002 (de Castro, Cavalca & Nordmann 2008): Laval rotor on short bearings, whirl and
whip; horizontal vs vertical rotor; unbalance effect on the instability at 32 and 35 Hz.
Simulations only; ``analyse.py`` makes the figures and ``results.json``.

Rig: ``data/rigs/decastro2008_laval.toml`` (12 mm shaft, four 0.145 m spans in 8 Timoshenko
elements, centred 95 x 43 mm disk, beta 2.5e-5 s, short bearings D 31 mm, L 10 mm, c 90 um,
0.04 Pa s, me 2e-5 kg m; assumptions listed there). The vertical rotor is the same rig with
``orientation = "vertical"`` (no gravity in the bearing plane). Runs (``results/*.nc``, not
committed; ~1 min in all):

* ``linear_{horizontal,vertical}.nc``: Campbell data and the linear threshold, 5-60 Hz;
* ``rundown_{horizontal,vertical}.nc``: run-down 60 -> 5 Hz in 10 s (-34.6 rad/s^2, the
  paper analyses run-downs), me = 2e-5 kg m;
* ``unbalance_sweep.nc``: vertical rotor at constant 32 Hz and 35 Hz for 3 s from the
  centred equilibrium, me from 0.2e-4 to 7.5e-4 kg m; the spectrum of the last 1.5 s gives
  the sub-synchronous (0.2-0.9X) and 1X amplitudes.

Integrator: HHT-alpha (alpha = -0.1) at 5e-5 s: the stiffness-proportional damping
(beta omega_max^2 ~ 7e5 1/s) limits explicit RK4 to ~2e-6 s on this FE model, HHT damps those
modes and resolves the 60 Hz running speed with 330 steps per revolution.

    PYTHONPATH=. python studies/decastro2008_laval/run.py
"""

from __future__ import annotations

import math
import time
import tomllib
from pathlib import Path

import numpy as np
import xarray as xr

from uqrotor.analysis.spectra import (
    compute_full_spectrum,
    detect_subsynchronous,
    sampling_rate_from_time,
)
from uqrotor.physics.rotor.rig import Rig, load_rig, parse_rig
from uqrotor.solvers.rig_runs import linear_threshold, simulate_rig
from uqrotor.storage.netcdf import write_dataset

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
RIG = ROOT / "data" / "rigs" / "decastro2008_laval.toml"
RESULTS = HERE / "results"
HZ = 2.0 * math.pi
DT = 5e-5
ALPHA = -0.1
UNBALANCES = (0.2e-4, 0.5e-4, 0.75e-4, 1.0e-4, 1.25e-4, 1.5e-4, 2.0e-4, 3.0e-4, 5.0e-4, 7.5e-4)
CONTACT = 0.995  # whip orbits of the unloaded (vertical) journal reach eps ~ 0.98


def variant(orientation: str = "horizontal", mass_radius: float | None = None) -> Rig:
    """The rig with another orientation and/or unbalance (kg m)."""
    base = load_rig(RIG)
    data = tomllib.loads(base.config_text)
    data["rig"]["orientation"] = orientation
    if mass_radius is not None:
        data["unbalances"][0]["mass_radius"] = float(mass_radius)
    return parse_rig(data, file=f"{RIG} ({orientation})", config_text=base.config_text)


def _save(ds, name: str) -> None:
    RESULTS.mkdir(exist_ok=True)
    path = write_dataset(ds, RESULTS / name)  # atomic: replaces an older file
    print(f"  wrote {path.relative_to(ROOT)}")


def run_linear() -> None:
    for orientation in ("horizontal", "vertical"):
        st = linear_threshold(variant(orientation), np.linspace(5, 60, 56) * HZ, n_modes=6)
        print(f"linear {orientation}: {st.summary()}")
        ds = st.to_dataset()
        ds.attrs["orientation"] = orientation
        _save(ds, f"linear_{orientation}.nc")


def run_rundowns() -> None:
    for orientation in ("horizontal", "vertical"):
        t = time.perf_counter()
        out = simulate_rig(variant(orientation), speed_start=60 * HZ, speed_stop=5 * HZ,
                           duration=10.0, time_step=DT, integrator="hht", hht_alpha=ALPHA,
                           output_step=2e-4, contact_ratio=CONTACT)
        print(f"run-down {orientation}: status {out.status}, {out.n_steps} steps, "
              f"{time.perf_counter() - t:.0f} s")
        ds = out.dataset.drop_vars("dof_displacement")
        ds.attrs["orientation"] = orientation
        _save(ds, f"rundown_{orientation}.nc")


def _components(ds, bearing: str = "bearing1", last: float = 1.5) -> tuple[float, ...]:
    """(sub-synchronous amplitude, its frequency, 1X amplitude), m and Hz, of the journal
    orbit over the last ``last`` seconds."""
    sel = ds.sel(time=slice(float(ds["time"][-1]) - last, None))
    jp = sel["journal_position"].sel(bearing=bearing)
    t = sel["time"].values
    fs = sampling_rate_from_time(t)
    spec = compute_full_spectrum(jp.sel(direction="x").values, jp.sel(direction="y").values,
                                 fs)
    f_run = float(sel["speed"].mean()) / HZ
    sub = detect_subsynchronous(spec.frequency, spec.forward, f_run, min_ratio=0.2)
    one = float(np.interp(f_run, spec.frequency, spec.forward))
    k = int(np.argmin(np.abs(spec.frequency - f_run)))
    one = max(one, float(np.max(spec.forward[max(k - 2, 0):k + 3])))
    return sub.amplitude, sub.frequency, one


def run_unbalance_sweep() -> None:
    rows = []
    t0 = time.perf_counter()
    for f in (32.0, 35.0):
        for me in UNBALANCES:
            out = simulate_rig(variant("vertical", me), speed_start=f * HZ, duration=3.0,
                               time_step=DT, integrator="hht", hht_alpha=ALPHA,
                               output_step=2e-4, contact_ratio=CONTACT)
            a_sub, f_sub, a_1x = _components(out.dataset) if out.status == 0 else (
                np.nan, np.nan, np.nan)
            ecc = float(out.dataset["eccentricity_ratio"].isel(time=slice(-7500, None)).max())
            rows.append((f, me, a_sub, f_sub, a_1x, ecc, out.status))
            print(f"  {f:.0f} Hz, me {me:.2e}: sub {a_sub * 1e6:6.2f} um at {f_sub:5.2f} Hz, "
                  f"1X {a_1x * 1e6:6.2f} um, max ecc {ecc:.3f}, status {out.status}")
    print(f"unbalance sweep: {time.perf_counter() - t0:.0f} s")
    arr = np.array(rows, dtype=float)
    speeds = np.array([32.0, 35.0])
    shape = (2, len(UNBALANCES))
    ds = xr.Dataset(
        {"subsynchronous_amplitude": (("speed_hz", "mass_radius"), arr[:, 2].reshape(shape),
                                      {"units": "m", "long_name": "largest 0.2-0.9X peak"}),
         "subsynchronous_frequency": (("speed_hz", "mass_radius"), arr[:, 3].reshape(shape),
                                      {"units": "Hz"}),
         "synchronous_amplitude": (("speed_hz", "mass_radius"), arr[:, 4].reshape(shape),
                                   {"units": "m", "long_name": "1X forward amplitude"}),
         "max_eccentricity_ratio": (("speed_hz", "mass_radius"), arr[:, 5].reshape(shape),
                                    {"units": "1"}),
         "status": (("speed_hz", "mass_radius"), arr[:, 6].reshape(shape).astype(int))},
        coords={"speed_hz": speeds, "mass_radius": ("mass_radius", np.array(UNBALANCES),
                                                    {"units": "kg m"})},
        attrs={"orientation": "vertical", "time_step": DT, "integrator": f"hht({ALPHA})",
               "duration_s": 3.0, "analysis_window_s": 1.5})
    _save(ds, "unbalance_sweep.nc")


def main() -> None:
    run_linear()
    run_rundowns()
    run_unbalance_sweep()


if __name__ == "__main__":
    main()
