"""``uqrotor rotor CONFIG.toml --analysis ...``: rotor analyses from a rig file.

Analyses (extensible: :data:`ANALYSES` maps a name to a runner ``f(rig, args) -> (dict,
Dataset or None)``; the lead adds ``transient`` and ``runup``):

- ``static``: kinetostatic equilibrium at ``--speed-rpm`` (default the rig's operating speed);
- ``modal``: damped modes at ``--speed-rpm``;
- ``stability``: Campbell data over the rig's speed range (or ``--speed-rpm LOW HIGH``),
  prints ``threshold_speed_rpm``, ``whirl_frequency_hz``, ``critical_speeds_rpm``;
- ``unbalance``: 1X response over the speed range, prints the peak amplitude per probe.

``--out F.nc`` writes the result dataset, ``--json`` prints the summary as JSON.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.physics.rotor.rig import Rig, load_rig
from uqrotor.solvers.equilibrium import solve_equilibrium
from uqrotor.solvers.modal import modal_analysis, stability_threshold, unbalance_response

__all__ = ["ANALYSES", "register", "run"]

_RPM = 2 * math.pi / 60


def _single_speed(rig: Rig, args) -> float:
    if args.speed_rpm:
        if len(args.speed_rpm) != 1:
            raise InvalidInputError(
                f"--speed-rpm must be one value for --analysis {args.analysis}, "
                f"got {args.speed_rpm}")
        v = args.speed_rpm[0]
        if not v > 0:
            raise InvalidInputError(f"--speed-rpm must be > 0, got {v}")
        return v * _RPM
    return rig.operating_speed


def _speed_grid(rig: Rig, args) -> np.ndarray:
    if args.speed_rpm:
        if len(args.speed_rpm) != 2 or not 0 < args.speed_rpm[0] < args.speed_rpm[1]:
            raise InvalidInputError(
                f"--speed-rpm must be LOW HIGH with 0 < LOW < HIGH for --analysis "
                f"{args.analysis}, got {args.speed_rpm}")
        lo, hi = args.speed_rpm[0] * _RPM, args.speed_rpm[1] * _RPM
    else:
        lo, hi = rig.speed_range
    n = args.n_speeds if args.n_speeds is not None else rig.n_speeds
    if n < 2:
        raise InvalidInputError(f"--n-speeds must be an integer >= 2, got {n}")
    return np.linspace(lo, hi, n)


def _static(rig: Rig, args):
    eq = solve_equilibrium(rig.system, _single_speed(rig, args), config_text=rig.config_text)
    summary = {
        "speed_rpm": eq.speed / _RPM,
        "bearings": {name: {"eccentricity_ratio": float(eq.eccentricity_ratio[i]),
                            "attitude_angle_deg": float(np.degrees(eq.attitude_angle[i])),
                            "journal_position_m": eq.journal_position[i].tolist(),
                            "force_N": eq.bearing_force[i].tolist()}
                     for i, name in enumerate(eq.bearing_names)},
        "max_deflection_m": float(np.max(np.hypot(*eq.node_displacement().T))),
        "iterations": eq.iterations, "residual": eq.residual,
    }
    return summary, eq.to_dataset()


def _modal(rig: Rig, args):
    speed = _single_speed(rig, args)
    res = modal_analysis(rig.system, speed, args.n_modes)
    summary = {"speed_rpm": speed / _RPM,
               "natural_frequency_hz": res.natural_frequency.tolist(),
               "damping_ratio": res.damping_ratio.tolist(),
               "log_decrement": res.log_decrement.tolist(), "whirl": list(res.whirl)}
    return summary, res.to_dataset(rig.system.rotor.node_positions, rig.config_text)


def _stability(rig: Rig, args):
    res = stability_threshold(rig.system, _speed_grid(rig, args), args.n_modes,
                              config_text=rig.config_text)
    return res.summary(), res.to_dataset()


def _unbalance(rig: Rig, args):
    res = unbalance_response(rig.system, _speed_grid(rig, args), config_text=rig.config_text)
    rpm = res.speeds / _RPM
    probes = {}
    for j, name in enumerate(res.probe_names):
        a = np.abs(res.probe_response[:, j])
        k = int(np.nanargmax(a))
        probes[name] = {"peak_amplitude_m": float(a[k]), "peak_speed_rpm": float(rpm[k])}
    return {"probes": probes, "status": res.status, "message": res.message}, res.to_dataset()


#: analysis name -> runner(rig, args) -> (summary dict, xr.Dataset or None)
ANALYSES: dict[str, Callable] = {
    "static": _static,
    "modal": _modal,
    "stability": _stability,
    "unbalance": _unbalance,
}


def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``rotor`` subcommand to an ``argparse`` subparsers object."""
    p = subparsers.add_parser("rotor", help="rotor-bearing analyses from a rig TOML file",
                              description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config", metavar="CONFIG.toml", help="rig file (docs/design/rotor_model.md)")
    p.add_argument("--analysis", required=True, choices=sorted(ANALYSES),
                   help="analysis to run")
    p.add_argument("--speed-rpm", type=float, nargs="+", default=None,
                   help="one speed (static, modal) or LOW HIGH (stability, unbalance), rpm")
    p.add_argument("--n-speeds", type=int, default=None, help="speed grid points")
    p.add_argument("--n-modes", type=int, default=6, help="modes to report")
    p.add_argument("--out", default=None, metavar="F.nc", help="write the dataset (netCDF)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)
    return p


def _print(summary: dict, indent: str = "") -> None:
    for k, v in summary.items():
        if isinstance(v, dict):
            print(f"{indent}{k}:")
            _print(v, indent + "  ")
        else:
            print(f"{indent}{k}: {v}")


def run(args) -> int:
    """Run ``args.analysis`` on ``args.config``; print the summary; 0 on success."""
    if args.analysis not in ANALYSES:
        raise InvalidInputError(
            f"--analysis must be one of {sorted(ANALYSES)}, got {args.analysis!r}")
    rig = load_rig(args.config)
    summary, ds = ANALYSES[args.analysis](rig, args)
    if args.out and ds is not None:
        from uqrotor.storage.netcdf import write_dataset

        write_dataset(ds, args.out)
        summary["out"] = str(args.out)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        _print(summary)
    return 0 if summary.get("status", 0) == 0 else 1
