"""Paper 004 (Pietkiewicz, Banaszek & Zywica 2017): Jeffcott rotor run-up, deterministic and
with the k-1 randomised transverse force. Simulations only; ``analyse.py`` makes the figures.

Rig: ``data/rigs/pietkiewicz2017_jeffcott.toml`` (FE rotor, 10 Timoshenko elements, 185 kg disc,
two-axial-groove bearings D 0.1 m, L 0.05 m, c 90 um, 0.02 Pa s; assumptions listed there).
Runs (``results/*.nc``, not committed: regenerate with this script):

* ``linear_{short,finite}.nc``: Campbell data and the linear stability threshold, both film
  models (``modal.stability_threshold``);
* ``runup_short_det.nc`` / ``runup_short_k1.nc``: run-up 1000 -> 7000 rpm in 12 s (50 rad/s^2)
  with the closed-form short bearing (numba RK4, ~15 s each), deterministic unbalance force
  vs the k-1 randomised one (+-U[0, 20] % every step, seed 2017);
* ``onset_seeds.json``: onset of the same k-1 run-up for seeds 2017...2022 (``--seeds``);
* ``runup_finite_k1.nc`` (``--finite``): the same k-1 run-up with the finite-length
  Reynolds bearings (Python RK4, warm-started SOR every stage) over 4000 -> 6500 rpm in 5 s
  (~4 min).

    PYTHONPATH=. python studies/pietkiewicz2017_jeffcott/run.py [--finite] [--quick]
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from uqrotor.physics.rotor.rig import load_rig
from uqrotor.solvers.rig_runs import linear_threshold, simulate_rig, with_bearing_model
from uqrotor.storage.netcdf import write_dataset

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
RIG = ROOT / "data" / "rigs" / "pietkiewicz2017_jeffcott.toml"
RESULTS = HERE / "results"
RPM = math.pi / 30.0
SEED = 2017


def _save(ds, name: str) -> None:
    RESULTS.mkdir(exist_ok=True)
    path = write_dataset(ds, RESULTS / name)  # atomic: replaces an older file
    print(f"  wrote {path.relative_to(ROOT)}")


def run_linear() -> None:
    finite = load_rig(RIG)
    for label, rig in (("short", with_bearing_model(finite, "short")), ("finite", finite)):
        t = time.perf_counter()
        st = linear_threshold(rig, np.linspace(500 * RPM, 7000 * RPM, 53), n_modes=6)
        print(f"linear {label}: threshold {st.threshold_speed_rpm:.0f} rpm, whirl "
              f"{st.whirl_frequency:.2f} Hz, critical {np.round(st.critical_speeds_rpm)} rpm "
              f"({time.perf_counter() - t:.1f} s)")
        ds = st.to_dataset()
        ds.attrs["bearing_model"] = label
        _save(ds, f"linear_{label}.nc")


def run_runup(label: str, rig, *, k1: bool, start: float, stop: float, duration: float,
              output_step: float = 2e-4) -> None:
    t = time.perf_counter()
    out = simulate_rig(rig, speed_start=start * RPM, speed_stop=stop * RPM, duration=duration,
                       k1=k1, seed=SEED, output_step=output_step)
    print(f"run-up {label}: status {out.status} ({out.message}), {out.n_steps} steps of "
          f"{out.time_step:.3g} s, {out.method}, {time.perf_counter() - t:.0f} s")
    ds = out.dataset.drop_vars("dof_displacement")  # node displacements suffice, 3x smaller
    ds.attrs.update({"k1": int(k1), "seed": SEED, "run": label})
    _save(ds, f"runup_{label}.nc")


def run_seed_spread(rig, n: int, duration: float) -> None:
    """Onset of the k-1 run-up over ``n`` seeds (one realisation is one draw): how much of
    the deterministic/random difference is the particular sequence."""
    from uqrotor.solvers.rig_runs import onset_summary, rigid_support_frequency

    f_n = rigid_support_frequency(rig)
    rows = []
    for seed in range(SEED, SEED + n):
        out = simulate_rig(rig, speed_start=1000 * RPM, speed_stop=7000 * RPM,
                           duration=duration, k1=True, seed=seed, output_step=2e-4)
        s, _ = onset_summary(out.dataset, "bearing1", natural_frequency=f_n,
                             window_duration=0.2)
        rows.append({"seed": seed, **{k: s[k] for k in ("onset_speed_rpm", "classification",
                                                         "whirl_onset_speed_rpm",
                                                         "whip_onset_speed_rpm")}})
        print(f"  seed {seed}: {rows[-1]}")
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "onset_seeds.json").write_text(json.dumps(rows, indent=1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--finite", action="store_true", help="also the finite-length run-up")
    ap.add_argument("--quick", action="store_true", help="4 s short-bearing ramps (smoke test)")
    ap.add_argument("--seeds", type=int, default=6, help="k-1 realisations for the onset "
                    "spread (short bearings, ~15 s each; 0 skips)")
    args = ap.parse_args()
    run_linear()
    short = with_bearing_model(load_rig(RIG), "short")
    duration = 4.0 if args.quick else 12.0
    run_runup("short_det", short, k1=False, start=1000, stop=7000, duration=duration)
    run_runup("short_k1", short, k1=True, start=1000, stop=7000, duration=duration)
    if args.seeds:
        run_seed_spread(short, args.seeds, duration)
    if args.finite:
        run_runup("finite_k1", load_rig(RIG), k1=True, start=4000, stop=6500, duration=5.0)


if __name__ == "__main__":
    main()
