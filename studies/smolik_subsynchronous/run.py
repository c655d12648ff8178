"""Paper 001 (Smolik, Polach, Rendl): is there a ~0.9X sub-synchronous component with a
transient mass-conserving film?

A rigid symmetric rotor on two of the paper's poorly lubricated bearings (D 38 mm, L 20 mm,
c 40.5 um, 28.3 mPa s, one 5 mm bore, supply 25 kPa gauge, cavitation -2 kPa gauge), run at
constant speeds in the paper's 100-250 Hz range with three films: the transient JFO film
(film-content memory, ``JournalBearing(cavitation='jfo', film_memory=True)``), the
quasi-steady JFO film and the Reynolds (Swift-Stieber) film; bore at 270 deg (bottom, the
bundled data/bearings/smolik_poorly_lubricated.toml) and at 180 deg (uqrotor's frame).
Each run writes ``results/<case>.npz`` (journal-1 orbit) and a line of ``results/runs.json``.

    PYTHONPATH=. python studies/smolik_subsynchronous/run.py            # all cases
    PYTHONPATH=. python studies/smolik_subsynchronous/run.py --angles 180 --speeds 150 \
        --films transient --steps-per-rev 200 --tag dt200                # one case
    PYTHONPATH=. python studies/smolik_subsynchronous/analyse.py         # spectra, figures

Assumptions (not in the paper's text): rotor mass 10.2 kg (50 N per bearing; with it the
quasi-steady JFO film's Lund threshold for the 180 deg bore is 237-242 Hz, near the paper's
fluid-induced instability at 245 Hz), rigid (the paper: first bending mode far above),
unbalance 1.1e-5 kg m in phase at both journals (ISO balance grade G1 at 150 Hz, the paper's
"well balanced" limit), an initial kick of 2 um (x) to excite free motion.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from uqrotor.physics.bearing import BearingGeometry, JournalBearing, SupplyHole
from uqrotor.physics.loads import Unbalance
from uqrotor.solvers.transient import rigid_rotor, simulate_transient

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"

CLEARANCE = 40.5e-6  # m
VISCOSITY = 0.0283  # Pa s
MASS = 10.2  # kg, assumed (50 N per bearing)
UNBALANCE = 1.1e-5  # kg m in all (G1 at 150 Hz: e = 1 mm/s / omega = 1.06 um)
KICK = 2e-6  # m, initial x offset of both journals from the static equilibrium
FILMS = {"transient": ("jfo", True), "quasi_steady": ("jfo", False),
         "reynolds": ("reynolds", False)}


def bearing_geometry(angle_deg: float, supply_pressure: float = 25e3) -> BearingGeometry:
    return BearingGeometry(diameter=0.038, length=0.020, radial_clearance=CLEARANCE,
                           supply_holes=(SupplyHole(diameter=5e-3, angle_deg=angle_deg),),
                           supply_pressure=supply_pressure, cavitation_pressure=-2e3)


def run_case(angle_deg, freq, film, *, duration, steps_per_rev, grid, save_per_rev=20,
             mass=MASS, unbalance=UNBALANCE, supply_pressure=25e3):
    """One constant-speed transient; returns (summary dict, arrays dict)."""
    cav, memory = FILMS[film]
    g = bearing_geometry(angle_deg, supply_pressure)
    bearings = tuple(JournalBearing(g, VISCOSITY, cavitation=cav, grid=grid,
                                    film_memory=memory, force_tolerance=1e-4)
                     for _ in range(2))
    model = rigid_rotor(mass, bearings)
    model = model.with_loads(unbalances=[Unbalance(0.5 * unbalance, 1.0, 0.0, 0, 1),
                                         Unbalance(0.5 * unbalance, 1.0, 0.0, 2, 3)])
    omega = 2 * math.pi * freq
    t0 = time.perf_counter()
    eq = model.static_equilibrium(omega)
    q0 = eq.displacement + np.array([KICK, 0.0, KICK, 0.0])
    dt = 1.0 / freq / steps_per_rev
    save_every = max(1, steps_per_rev // save_per_rev)
    res = simulate_transient(model, omega, duration, dt, initial_state=(q0, np.zeros(4)),
                             save_every=save_every)
    wall = time.perf_counter() - t0
    summary = {
        "case": f"a{angle_deg:g}_f{freq:g}_{film}", "angle_deg": angle_deg,
        "frequency_hz": freq, "film": film, "grid": grid, "dt": dt,
        "steps_per_rev": steps_per_rev, "duration": duration, "mass": mass,
        "unbalance": unbalance, "supply_pressure": supply_pressure, "status": res.status,
        "message": res.message, "n_steps": res.n_steps, "wall_time_s": round(wall, 2),
        "equilibrium_x": float(eq.displacement[0]), "equilibrium_y": float(eq.displacement[1]),
        "equilibrium_eccentricity": float(math.hypot(*eq.displacement[:2]) / CLEARANCE),
    }
    if memory:
        st = bearings[0].film_state
        summary.update(film_solves=st["solves"], film_sweeps=st["sweeps"],
                       film_max_residual=st["max_residual"])
    arrays = {"time": res.time, "journal": res.journal_position[:, 0, :],
              "force": res.bearing_force[:, 0, :], "speed": res.speed}
    return summary, arrays


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--angles", type=float, nargs="+", default=[270.0, 180.0])
    ap.add_argument("--speeds", type=float, nargs="+",
                    default=[110.0, 130.0, 145.0, 160.0, 190.0, 220.0, 250.0])
    ap.add_argument("--films", nargs="+", default=list(FILMS), choices=list(FILMS))
    ap.add_argument("--duration", type=float, default=1.5, help="record length, s")
    ap.add_argument("--steps-per-rev", type=int, default=100)
    ap.add_argument("--grid", default="60x11")
    ap.add_argument("--mass", type=float, default=MASS, help="rotor mass, kg")
    ap.add_argument("--unbalance", type=float, default=UNBALANCE, help="kg m, in all")
    ap.add_argument("--supply-pressure", type=float, default=25e3, help="Pa gauge")
    ap.add_argument("--tag", default="", help="suffix of the case names (variants)")
    args = ap.parse_args(argv)
    RESULTS.mkdir(exist_ok=True)
    log = RESULTS / "runs.json"
    for angle in args.angles:
        for freq in args.speeds:
            for film in args.films:
                summary, arrays = run_case(angle, freq, film, duration=args.duration,
                                           steps_per_rev=args.steps_per_rev, grid=args.grid,
                                           mass=args.mass, unbalance=args.unbalance,
                                           supply_pressure=args.supply_pressure)
                if args.tag:
                    summary["case"] += f"_{args.tag}"
                np.savez_compressed(RESULTS / f"{summary['case']}.npz", **arrays)
                # read-merge-write: several run.py processes may share the log
                done = json.loads(log.read_text()) if log.exists() else {}
                done[summary["case"]] = summary
                log.write_text(json.dumps(done, indent=1))
                print(f"{summary['case']}: status {summary['status']}, "
                      f"{summary['n_steps']} steps, {summary['wall_time_s']} s", flush=True)


if __name__ == "__main__":
    main()
