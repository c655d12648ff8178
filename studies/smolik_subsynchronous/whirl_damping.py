"""Why the transient film whirls: equivalent damping of a small forward whirl, by whirl ratio.

The journal is driven on a small circular forward orbit (radius 0.02 c) about its static
equilibrium (50 N, the study's bearing, bore at 270 deg, 60x11) at whirl frequency
``nu = ratio x running frequency``; the film force is computed along the orbit with the
transient JFO film (backward Euler, 200 steps per whirl period, 4 periods, the last one
used) and with the quasi-steady JFO film. The work of the film on the journal over one
period, ``W = integral F . v dt``, gives the equivalent damping of that whirl,
``c_eq = -W / (pi r^2 nu)`` [N s/m]: positive takes energy out of the whirl, negative feeds
it (a self-excited whirl at that frequency needs the rotor's other damping to be smaller
than ``-c_eq``). Writes ``whirl_damping.json`` and ``figures/whirl_damping.png``.

    PYTHONPATH=. python studies/smolik_subsynchronous/whirl_damping.py
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from uqrotor.physics.bearing import JournalBearing  # noqa: E402
from uqrotor.physics.bearing.grid import parse_grid  # noqa: E402
from uqrotor.physics.bearing.reynolds import ReynoldsProblem  # noqa: E402

HERE = Path(__file__).resolve().parent
CLEARANCE = 40.5e-6
RATIOS = (0.3, 0.4, 0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0, 1.1)
SPEEDS_HZ = (110.0, 130.0, 160.0)
AMP_RATIOS = (0.7, 0.8, 0.85, 0.9, 0.95, 1.0)
AMP_RADII = (0.02, 0.05, 0.1, 0.15)


def geometry(angle_deg=270.0):
    from run import bearing_geometry  # the study's bearing

    return bearing_geometry(angle_deg)


def whirl_work(prob, xe, ye, omega, ratio, transient, radius=0.02 * CLEARANCE, n_per=200,
               periods=4):
    nu = ratio * omega
    dt = 2 * math.pi / nu / n_per

    def state(t):
        return (xe + radius * math.cos(nu * t), ye + radius * math.sin(nu * t),
                -radius * nu * math.sin(nu * t), radius * nu * math.cos(nu * t))

    x, y, vx, vy = state(0.0)
    s = prob.solve(x, y, vx, vy, omega)
    th, h = s.film_fraction.copy(), prob.film_thickness(x, y)
    work = 0.0
    for k in range(1, n_per * periods + 1):
        x, y, vx, vy = state(k * dt)
        if transient:
            s = prob.solve_transient(x, y, vx, vy, omega, film_fraction_old=th,
                                     film_thickness_old=h, tau=dt)
            th, h = s.film_fraction.copy(), prob.film_thickness(x, y)
        else:
            s = prob.solve(x, y, vx, vy, omega)
        if k > n_per * (periods - 1):
            work += dt * (s.force[0] * vx + s.force[1] * vy)  # rectangle rule, periodic
    return -work / (math.pi * radius**2 * nu)


def main():
    import sys

    sys.path.insert(0, str(HERE))
    g = geometry()
    out = {"radius_over_c": 0.02, "ratios": list(RATIOS), "speeds_hz": list(SPEEDS_HZ),
           "c_eq": {}}
    t0 = time.perf_counter()
    for f in SPEEDS_HZ:
        omega = 2 * math.pi * f
        op = JournalBearing(g, 0.0283, cavitation="jfo", grid="60x11").equilibrium(50.0, omega)
        for transient in (True, False):
            prob = ReynoldsProblem(g, parse_grid("60x11"), 0.0283, cavitation="jfo",
                                   tolerance=1e-7)
            key = f"{f:g}Hz_{'transient' if transient else 'quasi_steady'}"
            out["c_eq"][key] = [whirl_work(prob, op.x, op.y, omega, r, transient)
                                for r in RATIOS]
            print(key, " ".join(f"{v:9.0f}" for v in out["c_eq"][key]), flush=True)
    # amplitude dependence at 110 Hz (transient film)
    omega = 2 * math.pi * 110.0
    op = JournalBearing(g, 0.0283, cavitation="jfo", grid="60x11").equilibrium(50.0, omega)
    out["amplitude_110Hz"] = {"ratios": list(AMP_RATIOS), "c_eq": {}}
    for rad in AMP_RADII:
        prob = ReynoldsProblem(g, parse_grid("60x11"), 0.0283, cavitation="jfo",
                               tolerance=1e-7)
        vals = [whirl_work(prob, op.x, op.y, omega, r, True, radius=rad * CLEARANCE)
                for r in AMP_RATIOS]
        out["amplitude_110Hz"]["c_eq"][f"{rad:g}c"] = vals
        print(f"110 Hz transient, radius {rad:g} c:", " ".join(f"{v:9.0f}" for v in vals),
              flush=True)
    out["wall_time_s"] = round(time.perf_counter() - t0, 1)
    (HERE / "whirl_damping.json").write_text(json.dumps(out, indent=1))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for f, colour in zip(SPEEDS_HZ, ("C0", "C1", "C2")):
        for transient, ls in ((True, "-"), (False, "--")):
            key = f"{f:g}Hz_{'transient' if transient else 'quasi_steady'}"
            ax.plot(RATIOS, np.array(out["c_eq"][key]) / 1e3, ls, color=colour, marker="o",
                    ms=3, label=f"{f:g} Hz, {'transient' if transient else 'quasi-steady'}")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("whirl frequency / running frequency [-]")
    ax.set_ylabel("equivalent damping of a forward whirl [kN s/m]")
    ax.set_title("JFO film, bore 270 deg, 50 N, orbit 0.02 c about the equilibrium",
                 fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(HERE / "figures" / "whirl_damping.png", dpi=110)
    print(f"{out['wall_time_s']} s")


if __name__ == "__main__":
    main()
