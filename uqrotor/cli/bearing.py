"""``uqrotor bearing``: equilibrium, coefficients and Lund stability over a speed range."""

from __future__ import annotations

import argparse
import json
import math
import re
import sys

import numpy as np

from uqrotor.cli.options import nonnegative_float, positive_float
from uqrotor.errors import ConfigError, InvalidInputError
from uqrotor.physics.bearing.config import bearing_from_config, read_toml
from uqrotor.physics.bearing.geometry import LAYOUTS
from uqrotor.physics.bearing.journal_bearing import MODELS, threshold_crossing

HELP = """\
Static equilibrium of a journal bearing under a static load at one or more speeds, with the
8 stiffness/damping coefficients and Lund's rigid-rotor stability criterion.

Geometry and oil come from options or from a TOML config (--config, a [bearing] table and an
[operating] table with load and speeds_rpm); options override the config. SI units: m, Pa s,
N; speeds in rev/min. The load acts on the journal vertically downward (-y).

Output: a table (default) or, with --json, one JSON object per speed and line, with
eccentricity_ratio, attitude_angle_deg (from the load line in the rotation sense),
sommerfeld_number (mu N L D (R/c)^2 / W, N in rev/s), min_film_thickness_m, max_pressure_Pa,
friction_power_W, side_flow_m3_s, stiffness_N_per_m and damping_N_s_per_m (2x2, global frame:
x horizontal, y up, rotation from x to y; K = -dF/dq), dimensionless (Lund's frame: x along the
load; K c/W, B c Omega/W), whirl_frequency_ratio, threshold_speed_rpm (for a journal mass W/g;
null = stable at all speeds), converged, iterations, residual.

examples:
  uqrotor bearing --diameter 0.1 --length 0.05 --clearance 90e-6 --viscosity 0.02 \\
      --load 1373 --speed-rpm 1000 3000 7000 --layout two-axial-groove
  uqrotor bearing --config data/bearings/pietkiewicz2017_two_groove.toml --figure bearing.png
"""

# CLI option for each BearingGeometry / JournalBearing argument (for error messages)
OPTION_NAMES = {"diameter": "--diameter", "length": "--length",
                "radial_clearance": "--clearance", "viscosity": "--viscosity",
                "groove_width_deg": "--groove-width-deg", "layout": "--layout",
                "model": "--model", "grid": "--grid", "load": "--load", "speed": "--speed-rpm"}


def grid_text(text: str) -> str:
    if not re.fullmatch(r"\s*\d+\s*[xX]\s*\d+\s*", text):
        raise argparse.ArgumentTypeError(
            f"must be N_THETAxN_AXIAL with two integers, e.g. 64x16, got {text!r}")
    return text.strip().lower()


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "bearing", help="journal-bearing equilibrium, coefficients and stability",
        description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", metavar="FILE.toml",
                   help="TOML file with [bearing] and [operating] tables (options override it)")
    g = p.add_argument_group("geometry and oil (SI units)")
    g.add_argument("--diameter", type=positive_float, metavar="M", help="journal diameter [m]")
    g.add_argument("--length", type=positive_float, metavar="M", help="bearing length [m]")
    g.add_argument("--clearance", type=positive_float, metavar="M",
                   help="radial clearance [m], << radius")
    g.add_argument("--viscosity", type=positive_float, metavar="PA_S",
                   help="dynamic viscosity [Pa s]")
    g.add_argument("--layout", choices=LAYOUTS, help="bush layout (default full)")
    g.add_argument("--groove-width-deg", type=positive_float, metavar="DEG",
                   help="axial groove width [deg] (two-axial-groove; default 20)")
    g.add_argument("--supply-pressure", type=nonnegative_float, metavar="PA",
                   help="groove/hole supply pressure [Pa gauge] (default 0)")
    o = p.add_argument_group("operating point")
    o.add_argument("--load", type=positive_float, metavar="N",
                   help="static load on the journal [N], acting downward")
    o.add_argument("--speed-rpm", type=positive_float, nargs="+", metavar="RPM",
                   help="one or more spin speeds [rev/min]")
    n = p.add_argument_group("model and numerics")
    n.add_argument("--model", choices=MODELS,
                   help="finite: Reynolds by SOR (default); short: Ocvirk closed form")
    n.add_argument("--grid", type=grid_text, metavar="MxN",
                   help="Reynolds grid, angle x axial nodes (default: layout-aware, 64x17 / "
                        "72x17 with nodes on the groove edges)")
    out = p.add_argument_group("output")
    out.add_argument("--json", action="store_true", help="one JSON object per speed and line")
    out.add_argument("--figure", metavar="FILE.png",
                     help="write the journal locus and the coefficients against speed")
    p.set_defaults(func=run)


def _operating(args, config, file):
    op = config.get("operating", {})
    if not isinstance(op, dict):
        raise ConfigError("must be a table", file=file, key="operating")
    unknown = set(op) - {"load", "speeds_rpm"}
    if unknown:
        raise ConfigError("unknown key; allowed: load, speeds_rpm", file=file,
                          key=f"operating.{sorted(unknown)[0]}")
    load = args.load if args.load is not None else op.get("load")
    speeds = args.speed_rpm if args.speed_rpm is not None else op.get("speeds_rpm")
    if load is None:
        raise InvalidInputError("--load is required (static load [N]), got nothing")
    if speeds is None:
        raise InvalidInputError("--speed-rpm is required (one or more speeds [rev/min]), "
                                "got nothing")
    if isinstance(speeds, dict):
        try:
            speeds = np.linspace(float(speeds["start"]), float(speeds["stop"]),
                                 int(speeds["num"])).tolist()
        except (KeyError, TypeError, ValueError):
            raise ConfigError("must be a list of speeds or {start, stop, num} [rev/min]",
                              file=file, key="operating.speeds_rpm") from None
    try:
        speeds = [float(s) for s in speeds]
        load = float(load)
    except (TypeError, ValueError):
        raise ConfigError("load must be a number [N] and speeds_rpm numbers [rev/min]",
                          file=file, key="operating") from None
    for s in speeds:
        if not (math.isfinite(s) and s > 0):
            raise InvalidInputError(f"--speed-rpm must be > 0 rev/min, got {s}")
    if not (math.isfinite(load) and load > 0):
        raise InvalidInputError(f"--load must be > 0 N, got {load}")
    return load, speeds


def _cli_message(exc: Exception) -> str:
    """Name the option instead of the Python argument in a validation message."""
    msg = str(exc)
    for arg, opt in OPTION_NAMES.items():
        if msg.startswith(arg + " "):
            return f"{opt} ({arg}) {msg[len(arg) + 1:]}"
    return msg


def run(args) -> int:
    config, file = {}, None
    if args.config:
        file = args.config
        config = read_toml(file)
        unknown = set(config) - {"bearing", "operating"}
        if unknown:
            raise ConfigError("unknown table; allowed: bearing, operating", file=file,
                              key=sorted(unknown)[0])
    table = dict(config.get("bearing", {}))
    overrides = {"diameter": args.diameter, "length": args.length,
                 "radial_clearance": args.clearance, "viscosity": args.viscosity,
                 "layout": args.layout, "groove_width_deg": args.groove_width_deg,
                 "supply_pressure": args.supply_pressure, "model": args.model,
                 "grid": args.grid}
    missing = [OPTION_NAMES[k] for k in ("diameter", "length", "radial_clearance", "viscosity")
               if overrides[k] is None and k not in table]
    if missing:
        raise InvalidInputError(f"{', '.join(missing)} required (or --config with a [bearing] "
                                "table), got nothing")
    try:
        bearing = bearing_from_config(table, file=file, wrap_errors=file is not None,
                                      **overrides)
    except ConfigError:
        raise
    except InvalidInputError as exc:
        raise InvalidInputError(_cli_message(exc)) from None
    load, speeds_rpm = _operating(args, config, file)
    points = []
    progress = None
    if not args.json and len(speeds_rpm) > 5:
        from tqdm import tqdm
        progress = tqdm(total=len(speeds_rpm), desc="speeds", unit="pt", file=sys.stderr,
                        disable=None)
    for rpm in speeds_rpm:
        guess = points[-1].position if points else None
        op = bearing.equilibrium(load, rpm * 2 * math.pi / 60.0, initial_position=guess)
        points.append(op)
        if args.json:
            print(json.dumps(op.to_dict()), flush=True)
        if progress is not None:
            progress.update()
    if progress is not None:
        progress.close()
    if not args.json:
        print(format_table(bearing, load, points))
    if args.figure:
        from uqrotor.plotting.bearing import plot_bearing_sweep
        plot_bearing_sweep(points, bearing, args.figure)
        if not args.json:
            print(f"figure written to {args.figure}")
    return 0


def format_table(bearing, load, points) -> str:
    g = bearing.geometry
    lines = [f"{bearing}  load {load:g} N (downward)",
             "  speed      S      eps   phi    h_min   p_max   power  Kxx    Kxy    Kyx    "
             "Kyy    Bxx    Bxy    Byx    Byy   whirl  threshold",
             "  [rpm]     [-]     [-]  [deg]   [um]   [MPa]   [W]   (Lund frame: K c/W, B c "
             "Omega/W)                              ratio   [rpm]"]
    for op in points:
        d = op.dimensionless
        thr = op.threshold_speed_rpm
        thr_s = "stable" if not math.isfinite(thr) else f"{thr:8.0f}"
        gam = op.whirl_frequency_ratio
        gam_s = "  -  " if not math.isfinite(gam) else f"{gam:5.3f}"
        lines.append(
            f"{op.speed_rpm:7.0f} {op.sommerfeld_number:8.4f} {op.eccentricity_ratio:6.4f} "
            f"{op.attitude_angle_deg:5.1f} {op.min_film_thickness * 1e6:7.2f} "
            f"{op.max_pressure / 1e6:6.3f} {op.friction_power:7.1f} "
            + " ".join(f"{d[k]:6.2f}" for k in ("Kxx", "Kxy", "Kyx", "Kyy", "Bxx", "Bxy", "Byx",
                                                 "Byy"))
            + f"  {gam_s} {thr_s}" + ("" if op.converged else "  NOT CONVERGED"))
    onset = threshold_crossing(points)
    if math.isfinite(onset):
        lines.append(f"Lund threshold crossed at {onset * 60 / (2 * math.pi):.0f} rpm "
                     f"(rigid rotor, journal mass W/g = {load / 9.80665:.1f} kg, "
                     f"L/D = {g.length_to_diameter:g})")
    elif len(points) > 1:
        lines.append("Lund threshold (rigid rotor, journal mass W/g) not crossed in this speed "
                     "range")
    return "\n".join(lines)
