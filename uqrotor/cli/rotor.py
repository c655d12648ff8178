"""``uqrotor rotor CONFIG.toml --analysis ...``: rotor analyses from a rig file.

Analyses (extensible: :data:`ANALYSES` maps a name to a runner ``f(rig, args) -> (dict,
Dataset or None)``; the lead adds ``transient`` and ``runup``):

- ``static``: kinetostatic equilibrium at ``--speed-rpm`` (default the rig's operating speed);
- ``modal``: damped modes at ``--speed-rpm``;
- ``stability``: Campbell data over the rig's speed range (or ``--speed-rpm LOW HIGH``),
  prints ``threshold_speed_rpm``, ``whirl_frequency_hz``, ``critical_speeds_rpm``;
- ``unbalance``: 1X response over the speed range, prints the peak amplitude per probe;
- ``transient``: nonlinear time history at constant ``--speed-rpm`` for ``--duration`` s
  (bearing forces at every step), optionally with the k-1 random load (``--k1``, paper 004
  sec. 4: the rig's unbalances become randomised rotating forces), ``--seed``;
- ``runup``: run-up or run-down from ``--speed-start-rpm`` to ``--speed-stop-rpm`` at
  ``--acceleration`` rad/s^2 or over ``--duration`` s, or in steps (``--profile steps``);
  prints the detected ``onset_speed_rpm``, ``classification`` (whirl / whip / none) and the
  growth rate at the onset with the linear threshold.

``--out F.nc`` writes the result dataset, ``--json`` prints the summary as JSON.
``--bearing-model short`` replaces every bearing's film model by the closed-form short
bearing in every analysis (numba path for transients: seconds per simulated second instead
of minutes); ``--bearing-model table`` by the finite-length film from its cached
dimensionless force table (numba path too; the first use builds the table, about a minute on
2 cores, ``docs/design/film_table.md``). ``--profile steps --step-rpm R --dwell-s T`` runs
up in speed steps held T s each. Transients and run-ups are seeded by a small broadband force
at the journals (``--perturbation``, reported in the summary and the dataset attributes;
docs/design/onset.md).
Long transient runs are integrated in segments behind a progress bar (stderr;
``--no-progress`` hides it).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING

from uqrotor.cli.options import nonnegative_float, positive_float
from uqrotor.errors import InvalidInputError

if TYPE_CHECKING:  # building the parser imports nothing heavy (numpy, numba, scipy, xarray):
    # each analysis imports what it needs when it runs (issue 12 sec. 5)
    from uqrotor.physics.rotor.rig import Rig

__all__ = ["ANALYSES", "register", "run"]

_RPM = 2 * math.pi / 60
#: --profile and --bearing-model choices (uqrotor.physics.loads.SPEED_PROFILES and
#: uqrotor.physics.rotor.rig.BEARING_MODELS, not imported to keep the parser light;
#: tests/cli/test_rotor_cli.py checks they agree)
_PROFILES = ("ramp", "steps")
_BEARING_MODELS = ("finite", "short", "table")


#: options that only some analyses use (argparse dest -> those analyses); --speed-rpm,
#: --bearing-model, --out, --json and --no-progress apply to every analysis
_ONLY_FOR = {
    "n_speeds": ("stability", "unbalance"),
    "n_modes": ("modal", "stability"),
    **{dest: ("transient", "runup") for dest in (
        "duration", "time_step", "output_step", "integrator", "k1", "k1_percent",
        "k1_interval", "seed", "perturbation", "perturbation_interval",
        "natural_frequency_hz", "location", "window")},
    **{dest: ("runup",) for dest in (
        "speed_start_rpm", "speed_stop_rpm", "acceleration", "profile", "step_rpm",
        "dwell_s")},
}
#: options that only act together with another one (dest -> (needed dest, its option))
_NEEDS = {"k1_percent": ("k1", "--k1"), "k1_interval": ("k1", "--k1")}


def _refuse_unused_options(args) -> None:
    """An option the chosen analysis does not use is an error, not silently ignored (issue
    12). Needs ``args.options_given`` (set by :func:`uqrotor.cli.main.main`); a namespace
    built by hand skips the check."""
    given = getattr(args, "options_given", None)
    if not given:
        return
    for dest, option in given.items():
        used_by = _ONLY_FOR.get(dest)
        if used_by is not None and args.analysis not in used_by:
            raise InvalidInputError(
                f"{option} must not be given for --analysis {args.analysis} (it is used by "
                f"--analysis {' and '.join(used_by)} only), got {getattr(args, dest)}")
        needed = _NEEDS.get(dest)
        if needed is not None and needed[0] not in given:
            raise InvalidInputError(
                f"{option} must not be given without {needed[1]} (it sets the k-1 random "
                f"load), got {getattr(args, dest)}")


def _check_protocol_options(args) -> None:
    """Fill the seeding defaults (uqrotor.physics.loads) once an analysis runs."""
    from uqrotor.physics.loads import PERTURBATION_INTERVAL, PERTURBATION_LEVEL

    if getattr(args, "perturbation", None) is None:
        args.perturbation = PERTURBATION_LEVEL
    if getattr(args, "perturbation_interval", None) is None:
        args.perturbation_interval = PERTURBATION_INTERVAL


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


def _speed_grid(rig: Rig, args):
    """The speed grid [rad/s] (numpy array) of --speed-rpm LOW HIGH or the rig's range."""
    import numpy as np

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
    import numpy as np

    from uqrotor.solvers.equilibrium import solve_equilibrium

    eq = solve_equilibrium(rig.system, _single_speed(rig, args), config_text=rig.config_text)
    bearings = {name: {"eccentricity_ratio": float(eq.eccentricity_ratio[i]),
                       "attitude_angle_deg": float(np.degrees(eq.attitude_angle[i])),
                       "journal_position_m": eq.journal_position[i].tolist(),
                       "force_N": eq.bearing_force[i].tolist()}
                for i, name in enumerate(eq.bearing_names)}
    for i, name in enumerate(eq.bearing_names):
        if eq.moment_coupled[i]:  # a tilted / moment-coupled film: what the tilt changes
            bearings[name].update({
                "film_tilt_rad": eq.journal_tilt[i].tolist(),
                "moment_N_m": eq.bearing_moment[i].tolist(),
                "edge_eccentricity_ratio": float(eq.edge_eccentricity_ratio[i])})
    summary = {
        "speed_rpm": eq.speed / _RPM,
        "bearings": bearings,
        "max_deflection_m": float(np.max(np.hypot(*eq.node_displacement().T))),
        "iterations": eq.iterations, "residual": eq.residual,
    }
    return summary, eq.to_dataset()


def _modal(rig: Rig, args):
    from uqrotor.solvers.modal import modal_analysis

    speed = _single_speed(rig, args)
    res = modal_analysis(rig.system, speed, args.n_modes)
    summary = {"speed_rpm": speed / _RPM,
               "natural_frequency_hz": res.natural_frequency.tolist(),
               "damping_ratio": res.damping_ratio.tolist(),
               "log_decrement": res.log_decrement.tolist(), "whirl": list(res.whirl)}
    return summary, res.to_dataset(rig.system.rotor.node_positions, rig.config_text)


def _stability(rig: Rig, args):
    from uqrotor.solvers.modal import stability_threshold

    res = stability_threshold(rig.system, _speed_grid(rig, args), args.n_modes,
                              config_text=rig.config_text)
    return res.summary(), res.to_dataset()


def _unbalance(rig: Rig, args):
    import numpy as np

    from uqrotor.solvers.modal import unbalance_response

    res = unbalance_response(rig.system, _speed_grid(rig, args), config_text=rig.config_text)
    rpm = res.speeds / _RPM
    probes = {}
    for j, name in enumerate(res.probe_names):
        a = np.abs(res.probe_response[:, j])
        k = int(np.nanargmax(a))
        probes[name] = {"peak_amplitude_m": float(a[k]), "peak_speed_rpm": float(rpm[k])}
    return {"probes": probes, "status": res.status, "message": res.message}, res.to_dataset()


# --------------------------------------------------------------------------------------------
# nonlinear transient and run-up (uqrotor.solvers.rig_runs does the work)
# --------------------------------------------------------------------------------------------
def _apply_bearing_model(rig: Rig, args) -> Rig:
    """``--bearing-model`` for every analysis; refused for a rig without journal bearings."""
    if args.bearing_model is None:
        return rig
    from uqrotor.physics.rotor.rig import BEARING_MODELS

    if args.bearing_model not in BEARING_MODELS:
        raise InvalidInputError(f"--bearing-model must be one of {list(BEARING_MODELS)}, got "
                                f"{args.bearing_model!r}")
    if not rig.system.bearings:
        raise InvalidInputError(f"--bearing-model must not be given for a rig without journal "
                                f"bearings ([[bearings]]), got {args.bearing_model!r}")
    from uqrotor.solvers.rig_runs import with_bearing_model

    return with_bearing_model(rig, args.bearing_model)


def _progress(args, label: str):
    """A tqdm bar on stderr (None with --no-progress or --json); returns (callback, close)."""
    if args.no_progress or args.json:
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=100, desc=label, unit="%", file=sys.stderr, disable=None,
               bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f}% [{elapsed}<{remaining}]")

    def update(fraction: float) -> None:
        bar.update(100.0 * fraction - bar.n)

    return update, bar.close


def _simulate(rig: Rig, args, w0: float, w1: float, duration: float | None, label: str):
    from uqrotor.solvers.rig_runs import simulate_rig

    steps = {} if args.profile == "ramp" else {
        "profile": "steps", "step": args.step_rpm * _RPM, "dwell": args.dwell_s}
    update, close = _progress(args, label)
    try:
        out = simulate_rig(rig, speed_start=w0, speed_stop=w1, duration=duration,
                           time_step=args.time_step, k1=args.k1, k1_percent=args.k1_percent,
                           k1_interval=args.k1_interval, seed=args.seed,
                           integrator=args.integrator, output_step=args.output_step,
                           progress=update, perturbation=args.perturbation,
                           perturbation_interval=args.perturbation_interval, **steps)
    finally:
        close()
    return out


def _run_summary(rig: Rig, out, args) -> dict:
    ds = out.dataset
    ecc = ds["eccentricity_ratio"]
    return {
        "status": out.status, "message": out.message, "n_steps": out.n_steps,
        "time_step_s": out.time_step, "integrator": out.integrator, "method": out.method,
        "bearing_models": sorted({str(getattr(b.bearing, "model", "?"))
                                  for b in rig.system.bearings}),
        "k1_random_load": bool(args.k1), "seed": args.seed,
        "perturbation": {k.removeprefix("perturbation_"): v for k, v in out.protocol.items()
                         if k.startswith("perturbation_")},
        "max_eccentricity_ratio": {str(b): float(ecc.sel(bearing=b).max())
                                   for b in ds["bearing"].values},
    }


def _whip_frequency(rig: Rig, args, lo: float, hi: float):
    """(frequency whip locks near, Hz; linear StabilityResult over the run or None)."""
    import numpy as np

    from uqrotor.solvers.rig_runs import linear_threshold, rigid_support_frequency

    f_n = (args.natural_frequency_hz if args.natural_frequency_hz is not None
           else rigid_support_frequency(rig))
    if lo == hi:
        return f_n, None
    return f_n, linear_threshold(rig, np.linspace(min(lo, hi), max(lo, hi), 24))


def _onset(ds, args, f_n: float) -> dict:
    from uqrotor.solvers.rig_runs import onset_summary

    loc = args.location
    if loc is not None and loc.isdigit():
        loc = int(loc)  # rotor nodes are named by their index
    try:
        summary, _ = onset_summary(ds, loc, natural_frequency=f_n,
                                   window_duration=args.window)
    except InvalidInputError as exc:
        if args.location is not None and "location" in str(exc):
            raise
        return {"onset_speed_rpm": float("nan"), "classification": "none",
                "onset_message": f"record too short for onset detection: {exc}"}
    return summary


def _transient(rig: Rig, args):
    w = _single_speed(rig, args)
    for name, v in (("--profile", None if args.profile == "ramp" else args.profile),
                    ("--step-rpm", args.step_rpm), ("--dwell-s", args.dwell_s)):
        if v is not None:
            raise InvalidInputError(f"{name} must not be given for --analysis transient "
                                    f"(constant speed; use --analysis runup), got {v}")
    duration = 1.0 if args.duration is None else args.duration
    out = _simulate(rig, args, w, w, duration, "transient")
    summary = {"speed_rpm": w / _RPM, "duration_s": duration, **_run_summary(rig, out, args)}
    if out.status == 0:
        f_n, _ = _whip_frequency(rig, args, w, w)
        summary.update(_onset(out.dataset, args, f_n))
        summary["natural_frequency_hz"] = f_n
    return _json_ready(summary), out.dataset


def _runup(rig: Rig, args):
    if args.speed_rpm:
        raise InvalidInputError(f"--speed-rpm must not be given for --analysis runup (use "
                                f"--speed-start-rpm/--speed-stop-rpm), got {args.speed_rpm}")
    lo, hi = rig.speed_range
    start = args.speed_start_rpm * _RPM if args.speed_start_rpm is not None else lo
    stop = args.speed_stop_rpm * _RPM if args.speed_stop_rpm is not None else hi
    for name, v in (("--speed-start-rpm", start), ("--speed-stop-rpm", stop)):
        if not v > 0:
            raise InvalidInputError(f"{name} must be > 0 (the run starts from the static "
                                    f"equilibrium, which needs a turning journal), got 0")
    if start == stop:
        raise InvalidInputError(f"--speed-stop-rpm must differ from --speed-start-rpm "
                                f"({start / _RPM:g}), got {stop / _RPM:g}")
    if args.profile == "steps":
        for name, v in (("--acceleration", args.acceleration), ("--duration", args.duration)):
            if v is not None:
                raise InvalidInputError(f"{name} must not be given with --profile steps (the "
                                        f"run lasts --dwell-s per speed), got {v}")
        for name, v in (("--step-rpm", args.step_rpm), ("--dwell-s", args.dwell_s)):
            if v is None:
                raise InvalidInputError(f"{name} must be given with --profile steps, got none")
        duration = None
    else:
        for name, v in (("--step-rpm", args.step_rpm), ("--dwell-s", args.dwell_s)):
            if v is not None:
                raise InvalidInputError(f"{name} must not be given with --profile ramp (use "
                                        f"--profile steps), got {v}")
        if args.acceleration is not None and args.duration is not None:
            raise InvalidInputError(f"--acceleration and --duration must not both be given, "
                                    f"got {args.acceleration} rad/s^2 and {args.duration} s")
        if args.acceleration is not None:
            duration = abs(stop - start) / args.acceleration
        else:
            duration = 5.0 if args.duration is None else args.duration
    out = _simulate(rig, args, start, stop, duration, "run-up" if stop > start else "run-down")
    f_n, st = _whip_frequency(rig, args, start, stop)
    summary = {"speed_start_rpm": start / _RPM, "speed_stop_rpm": stop / _RPM,
               "profile": args.profile}
    if args.profile == "steps":
        summary.update({"step_rpm": args.step_rpm, "dwell_s": out.protocol["dwell_s"],
                        "n_speeds": out.protocol["n_speeds"],
                        "duration_s": float(out.dataset["time"].values[-1])})
    else:
        summary.update({"duration_s": duration,
                        "acceleration_rad_s2": (stop - start) / duration})
    summary.update(_run_summary(rig, out, args))
    summary.update(_onset(out.dataset, args, f_n))
    summary["natural_frequency_hz"] = f_n
    if st is not None:
        summary["linear_threshold_speed_rpm"] = float(st.threshold_speed_rpm)
        summary["linear_whirl_frequency_hz"] = float(st.whirl_frequency)
        summary["linear_message"] = st.message
    ds = out.dataset
    for k in ("onset_speed_rpm", "classification", "natural_frequency_hz",
              "onset_growth_rate_1_s", "growth_rate_method"):
        if k in summary:
            ds.attrs[k] = summary[k]
    return _json_ready(summary), ds


def _json_ready(summary: dict) -> dict:
    """NaN -> None (valid JSON, as the stability summary does)."""
    out = {}
    for k, v in summary.items():
        if isinstance(v, dict):
            out[k] = _json_ready(v)
        elif isinstance(v, float) and not math.isfinite(v):
            out[k] = None
        else:
            out[k] = v
    return out


#: analysis name -> runner(rig, args) -> (summary dict, xr.Dataset or None)
ANALYSES: dict[str, Callable] = {
    "static": _static,
    "modal": _modal,
    "stability": _stability,
    "unbalance": _unbalance,
    "transient": _transient,
    "runup": _runup,
}


def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``rotor`` subcommand to an ``argparse`` subparsers object."""
    p = subparsers.add_parser("rotor", help="rotor-bearing analyses from a rig TOML file",
                              description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config", metavar="CONFIG.toml", help="rig file (docs/design/rotor_model.md)")
    p.add_argument("--analysis", required=True, choices=sorted(ANALYSES),
                   help="analysis to run")
    p.add_argument("--speed-rpm", type=positive_float, nargs="+", action="extend",
                   default=None, metavar="RPM",
                   help="one speed (static, modal, transient) or LOW HIGH (stability, "
                        "unbalance), rev/min; repeating the option adds values")
    p.add_argument("--n-speeds", type=int, default=None, help="speed grid points")
    p.add_argument("--n-modes", type=int, default=6, help="modes to report")
    g = p.add_argument_group("transient and runup")
    g.add_argument("--duration", type=positive_float, default=None, metavar="S",
                   help="simulated time, s (transient default 1, runup default 5 unless "
                        "--acceleration)")
    g.add_argument("--time-step", type=positive_float, default=None, metavar="S",
                   help="fixed step, s (default: min(T_rev/100, 1.5/omega_max) for rk4)")
    g.add_argument("--output-step", type=positive_float, default=1e-4, metavar="S",
                   help="stored sample interval, s (default 1e-4)")
    g.add_argument("--integrator", choices=("rk4", "hht"), default="rk4",
                   help="rk4 (default) or implicit hht (short bearings only)")
    g.add_argument("--bearing-model", choices=_BEARING_MODELS, default=None,
                   help="override every bearing's film model, for every analysis: finite "
                        "(Reynolds), short (closed form, numba path for transients) or table "
                        "(the finite film from a cached force table, numba path, "
                        "docs/design/film_table.md); refused for a rig without journal "
                        "bearings")
    g.add_argument("--k1", action="store_true",
                   help="k-1 random load: randomise the unbalance forces (paper 004 sec. 4)")
    g.add_argument("--k1-percent", type=positive_float, default=20.0, metavar="P",
                   help="k-1 range: dP1 ~ U[0, P] percent (default 20)")
    g.add_argument("--k1-interval", type=positive_float, default=None, metavar="S",
                   help="k-1 update interval, s (default every time step)")
    g.add_argument("--seed", type=int, default=0, help="root SeedSequence entropy (default 0)")
    g.add_argument("--speed-start-rpm", type=nonnegative_float, default=None,
                   help="runup start speed, rpm (default: the rig's speed range low end)")
    g.add_argument("--speed-stop-rpm", type=nonnegative_float, default=None,
                   help="runup stop speed, rpm (default: the high end; below the start for "
                        "a run-down)")
    g.add_argument("--acceleration", type=positive_float, default=None, metavar="RAD_S2",
                   help="runup |angular acceleration|, rad/s^2 (instead of --duration)")
    g.add_argument("--profile", choices=_PROFILES, default="ramp",
                   help="runup speed profile: a linear ramp (default) or steps held "
                        "--dwell-s each, --step-rpm apart (paper 004's quasi-static procedure)")
    g.add_argument("--step-rpm", type=positive_float, default=None, metavar="R",
                   help="speed step of --profile steps, rpm")
    g.add_argument("--dwell-s", type=positive_float, default=None, metavar="T",
                   help="hold time per speed of --profile steps, s")
    g.add_argument("--perturbation", type=nonnegative_float, default=None, metavar="LEVEL",
                   help="seeding broadband force at every journal: RMS per direction over the "
                        "rotor weight per bearing (default 1e-3; 0: none, round-off seeding "
                        "only; docs/design/onset.md)")
    g.add_argument("--perturbation-interval", type=positive_float, default=None,
                   metavar="S", help="hold time of each perturbation draw, s (default 1e-3)")
    g.add_argument("--natural-frequency-hz", type=positive_float, default=None,
                   help="frequency whip locks near (default: first natural frequency with "
                        "the journals pinned)")
    g.add_argument("--location", default=None,
                   help="bearing name (journal orbit) or node index for the onset detection "
                        "(default: the first bearing)")
    g.add_argument("--window", type=positive_float, default=None, metavar="S",
                   help="onset detection window, s (default 16 periods of half the speed)")
    g.add_argument("--no-progress", action="store_true", help="hide the progress bar")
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
    from uqrotor.physics.rotor.rig import load_rig

    if args.out:  # before any work (the dataset is written at the end)
        from uqrotor.validation import check_output_path

        check_output_path("--out", args.out, (".nc",))
    _refuse_unused_options(args)
    _check_protocol_options(args)
    rig = _apply_bearing_model(load_rig(args.config), args)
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
