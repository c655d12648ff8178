"""``uqrotor bearing``: equilibrium, coefficients and Lund stability over a speed range."""

from __future__ import annotations

import argparse
import json
import math
import re
import sys

from uqrotor.cli.options import FIGURE_SUFFIXES, finite_float, nonnegative_float, positive_float
from uqrotor.errors import ConfigError, ConvergenceError, InvalidInputError

# The choices of the options, listed here so that building the parser imports nothing heavy
# (numpy, numba, scipy: issue 12 sec. 5); tests/cli/test_cli_startup.py keeps each equal to
# its home: geometry.LAYOUTS, journal_bearing.MODELS, reynolds.CAVITATION_MODELS,
# thermal.THERMAL_MODELS, lubricant.CATALOGUE.
LAYOUTS = ("full", "two-axial-groove")
MODELS = ("finite", "short", "table")
CAVITATION_MODELS = ("none", "reynolds", "jfo")
THERMAL_MODELS = ("isothermal", "effective", "thd")
LUBRICANTS = ("ISO-VG-32", "ISO-VG-46", "ISO-VG-68")
KELVIN = 273.15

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
null = stable at all speeds), converged, iterations, residual; max_temperature_C,
outlet_temperature_C, power_loss_W, effective_viscosity_Pa_s, thermal_iterations (null when
isothermal) and, with --tilt-rad, tilt_rad and moment_N_m (film moment Mx, My on the journal).

Cavitation (--cavitation, finite and table models): reynolds (default; Swift-Stieber
condition, p >= p_cav by projection), none (full Sommerfeld, negative pressures kept), jfo
(mass-conserving Jakobsson-Floberg-Olsson / Elrod-Adams: film rupture and reformation conserve
mass; needed for starved bearings fed through small holes, papers 001/003; isothermal only;
with --model table the quasi-steady film from a four-variable table).

Thermal models (--thermal): isothermal (default), effective (one film temperature from the
global heat balance), thd (2-D energy equation, adiabatic walls). The oil: --lubricant NAME
(catalogue, Walther law through the data sheet) or --viscosity with --viscosity-beta (an
exponential law through the viscosity at the supply temperature; rho 860, cp 2000, k 0.13).

examples:
  uqrotor bearing --diameter 0.1 --length 0.05 --clearance 90e-6 --viscosity 0.02 \\
      --load 1373 --speed-rpm 1000 3000 7000 --layout two-axial-groove
  uqrotor bearing --config data/bearings/pietkiewicz2017_two_groove.toml --figure bearing.png
  uqrotor bearing --diameter 0.1 --length 0.05 --clearance 90e-6 --viscosity 0.02 \
      --viscosity-beta 0.03 --thermal thd --supply-temperature 40 --load 1373 \
      --speed-rpm 1000 4000 --layout two-axial-groove
"""

# CLI option for each BearingGeometry / JournalBearing argument (for error messages)
OPTION_NAMES = {"diameter": "--diameter", "length": "--length",
                "radial_clearance": "--clearance", "viscosity": "--viscosity",
                "groove_width_deg": "--groove-width-deg", "layout": "--layout",
                "model": "--model", "grid": "--grid", "cavitation": "--cavitation",
                "load": "--load", "speed": "--speed-rpm",
                "thermal": "--thermal", "lubricant": "--lubricant", "beta": "--viscosity-beta",
                "supply_temperature": "--supply-temperature", "tilt": "--tilt-rad",
                "viscosity_beta": "--viscosity-beta",
                "supply_temperature_C": "--supply-temperature",
                "supply_pressure": "--supply-pressure"}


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
    t = p.add_argument_group("oil and thermal model")
    t.add_argument("--thermal", choices=THERMAL_MODELS,
                   help="thermal model (default isothermal)")
    t.add_argument("--lubricant", metavar="NAME",
                   help=f"catalogue oil instead of --viscosity: {', '.join(LUBRICANTS)}")
    t.add_argument("--supply-temperature", type=finite_float, metavar="C",
                   help="oil supply temperature [deg C] (default 40)")
    t.add_argument("--viscosity-beta", type=nonnegative_float, metavar="PER_K",
                   help="viscosity-temperature coefficient beta [1/K]: mu = mu_s exp(-beta "
                        "(T - T_s)) through --viscosity (or the lubricant) at the supply "
                        "temperature")
    o = p.add_argument_group("operating point")
    o.add_argument("--load", type=positive_float, metavar="N",
                   help="static load on the journal [N], acting downward")
    o.add_argument("--speed-rpm", type=positive_float, nargs="+", action="extend",
                   metavar="RPM", help="one or more spin speeds [rev/min] (repeating the "
                                       "option adds speeds)")
    o.add_argument("--tilt-rad", type=finite_float, nargs=2, metavar=("AX", "AY"),
                   help="prescribed journal tilt dx/dz, dy/dz [rad] (misalignment); "
                        "|tilt| < c / (L/2)")
    n = p.add_argument_group("model and numerics")
    n.add_argument("--model", choices=MODELS,
                   help="finite: Reynolds by SOR (default); short: Ocvirk closed form; table: "
                        "the finite film from a cached force table (built on first use)")
    n.add_argument("--cavitation", choices=CAVITATION_MODELS,
                   help="film cavitation model (finite and table models; default reynolds)")
    n.add_argument("--grid", type=grid_text, metavar="MxN",
                   help="Reynolds grid, angle x axial nodes (default: layout-aware, 64x17 / "
                        "72x17 with nodes on the groove edges)")
    out = p.add_argument_group("output")
    out.add_argument("--json", action="store_true", help="one JSON object per speed and line")
    out.add_argument("--figure", metavar="FILE.png",
                     help="write the journal locus and the coefficients against speed ("
                          + ", ".join(FIGURE_SUFFIXES) + ")")
    # argparse takes '-1e-3' for an option (its negative-number pattern has no exponent):
    # widen the pattern of this subparser so --tilt-rad 0 -1e-3 works as written
    p._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")
    p.set_defaults(func=run)


def _operating(args, config, file):
    from uqrotor.validation import check_keys

    op = config.get("operating", {})
    if not isinstance(op, dict):
        raise ConfigError("must be a table", file=file, key="operating")
    check_keys(op, OPERATING_KEYS, file=file, path="operating", what="[operating] key")
    load = args.load if args.load is not None else op.get("load")
    speeds = args.speed_rpm if args.speed_rpm is not None else op.get("speeds_rpm")
    if load is None:
        raise InvalidInputError("--load is required (static load [N]), got nothing")
    if speeds is None:
        raise InvalidInputError("--speed-rpm is required (one or more speeds [rev/min]), "
                                "got nothing")
    key = "operating.speeds_rpm"
    if isinstance(speeds, dict):
        import numpy as np

        check_keys(speeds, SPEED_RANGE_KEYS, file=file, path=key, what="speed-range key")
        num = speeds.get("num")
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise ConfigError(f"must be an integer >= 1 (number of speeds), got {num!r}",
                              file=file, key=f"{key}.num")
        try:
            speeds = np.linspace(float(speeds["start"]), float(speeds["stop"]), num).tolist()
        except (KeyError, TypeError, ValueError):
            raise ConfigError("must be a list of speeds or {start, stop, num} [rev/min]",
                              file=file, key=key) from None
    try:
        speeds = [float(s) for s in speeds]
        load = float(load)
    except (TypeError, ValueError):
        raise ConfigError("load must be a number [N] and speeds_rpm numbers [rev/min]",
                          file=file, key="operating") from None
    if not speeds:
        raise ConfigError("must hold at least one speed [rev/min] (a list, or {start, stop, "
                          "num} with num >= 1), got []", file=file, key=key)
    for s in speeds:
        if not (math.isfinite(s) and s > 0):
            raise InvalidInputError(f"--speed-rpm must be > 0 rev/min, got {s}")
    if not (math.isfinite(load) and load > 0):
        raise InvalidInputError(f"--load must be > 0 N, got {load}")
    return load, speeds


#: keys of the [operating] table and of its speeds_rpm = {start, stop, num} form
OPERATING_KEYS = {"load": "static load [N], downward", "speeds_rpm": "list of speeds [rev/min] "
                  "or {start, stop, num}"}
SPEED_RANGE_KEYS = {"start": "rev/min", "stop": "rev/min", "num": "number of speeds"}


def _cli_message(exc: Exception) -> str:
    """Name the option instead of the Python argument in a validation message."""
    msg = str(exc)
    for arg, opt in OPTION_NAMES.items():
        if msg.startswith(arg + " "):
            return f"{opt} ({arg}) {msg[len(arg) + 1:]}"
    return msg


def run(args) -> int:
    from uqrotor.physics.bearing.config import BEARING_KEYS, bearing_from_config, read_toml
    from uqrotor.validation import check_keys, check_output_path

    if args.figure:  # before any work
        check_output_path("--figure", args.figure, FIGURE_SUFFIXES)
    config, file = {}, None
    if args.config:
        file = args.config
        config = read_toml(file)
        check_keys(config, {"bearing": "table", "operating": "table"}, file=file,
                   what="table of a bearing config")
        if not isinstance(config.get("bearing", {}), dict):
            raise ConfigError("must be a table", file=file, key="bearing")
        check_keys(config.get("bearing", {}), BEARING_KEYS, file=file, path="bearing",
                   what="bearing key")
    table = dict(config.get("bearing", {}))
    if args.supply_temperature is not None and not args.supply_temperature > -KELVIN:
        raise InvalidInputError(f"--supply-temperature must be > -273.15 C, got "
                                f"{args.supply_temperature}")
    if args.lubricant is not None and args.viscosity is not None:
        raise InvalidInputError(f"--viscosity and --lubricant exclude each other (the "
                                f"lubricant sets the viscosity), got --viscosity "
                                f"{args.viscosity} and --lubricant {args.lubricant}")
    thermal = args.thermal if args.thermal is not None else table.get("thermal")
    if (thermal in ("effective", "thd") and args.lubricant is None
            and "lubricant" not in table and args.viscosity_beta is None
            and "viscosity_beta" not in table):
        raise InvalidInputError(f"--thermal {thermal} needs an oil law: --lubricant NAME, or "
                                "--viscosity with --viscosity-beta PER_K, got neither")
    if args.lubricant is not None:
        table.pop("viscosity", None)
    if args.viscosity is not None:
        table.pop("lubricant", None)
    overrides = {"diameter": args.diameter, "length": args.length,
                 "radial_clearance": args.clearance, "viscosity": args.viscosity,
                 "layout": args.layout, "groove_width_deg": args.groove_width_deg,
                 "supply_pressure": args.supply_pressure, "model": args.model,
                 "grid": args.grid, "cavitation": args.cavitation, "thermal": args.thermal,
                 "lubricant": args.lubricant,
                 "supply_temperature_C": args.supply_temperature,
                 "viscosity_beta": args.viscosity_beta}
    has_law = any(k in table or overrides[k] is not None
                  for k in ("lubricant", "viscosity_beta"))
    if not has_law and (args.supply_temperature is not None or "supply_temperature_C" in table):
        value = (args.supply_temperature if args.supply_temperature is not None
                 else table["supply_temperature_C"])
        where = "--supply-temperature" if args.supply_temperature is not None else \
            f"{file}: [bearing.supply_temperature_C]"
        raise InvalidInputError(
            f"{where} must be given only with an oil law (--lubricant, or --viscosity-beta "
            f"with a thermal model): at a constant viscosity it changes nothing, got {value}")
    needed = ["diameter", "length", "radial_clearance"]
    if "lubricant" not in table and overrides["lubricant"] is None:
        needed.append("viscosity")
    missing = [OPTION_NAMES[k] for k in needed if overrides[k] is None and k not in table]
    if missing:
        raise InvalidInputError(f"{', '.join(missing)} required (or --config with a [bearing] "
                                "table; --lubricant replaces --viscosity), got nothing")
    try:
        bearing = bearing_from_config(table, file=file, wrap_errors=file is not None,
                                      **overrides)
    except ConfigError:
        raise
    except InvalidInputError as exc:
        raise InvalidInputError(_cli_message(exc)) from None
    load, speeds_rpm = _operating(args, config, file)
    tilt = (0.0, 0.0)
    if args.tilt_rad is not None:
        g = bearing.geometry
        limit = g.radial_clearance / (0.5 * g.length)
        mag = math.hypot(*args.tilt_rad)
        if not mag < limit:
            raise InvalidInputError(
                f"--tilt-rad must have magnitude < c / (L/2) = {limit:.6g} rad (the journal "
                f"ends would touch the bush), got {args.tilt_rad[0]:g} {args.tilt_rad[1]:g} "
                f"(magnitude {mag:.6g})")
        tilt = tuple(args.tilt_rad)
    points = []
    progress = None
    if not args.json and len(speeds_rpm) > 5:
        from tqdm import tqdm
        progress = tqdm(total=len(speeds_rpm), desc="speeds", unit="pt", file=sys.stderr,
                        disable=None)
    for rpm in speeds_rpm:
        guess = points[-1].position if points else None
        try:
            op = bearing.equilibrium(load, rpm * 2 * math.pi / 60.0, initial_position=guess,
                                     tilt=tilt)
        except ArithmeticError as exc:  # a film model pushed past what floats represent
            raise ConvergenceError(
                f"equilibrium at {rpm:g} rpm broke down numerically ({type(exc).__name__}: "
                f"{exc}) at the Sommerfeld number S = {_sommerfeld(bearing, load, rpm):.3g}: "
                "--viscosity, --load and --speed-rpm are outside what the film model "
                "represents") from None
        points.append(op)
        if args.json:
            print(json.dumps(op.to_dict()), flush=True)
        if progress is not None:
            progress.update()
    if progress is not None:
        progress.close()
    if not args.json:
        print(format_table(bearing, load, points))
    failed = [op for op in points if not op.converged]
    if failed:  # the table shows the rows; non-convergence is an error (errors.py)
        op = failed[0]
        raise ConvergenceError(
            f"equilibrium did not converge at {len(failed)} of {len(points)} speeds, first at "
            f"{op.speed_rpm:g} rpm (Newton iterations {op.iterations}, residual "
            f"{op.residual:.3g}, Sommerfeld number S = {op.sommerfeld_number:.3g}); no figure "
            "written", iterations=op.iterations, residual=op.residual)
    if args.figure:
        from uqrotor.plotting.bearing import plot_bearing_sweep
        plot_bearing_sweep(points, bearing, args.figure)
        if not args.json:
            print(f"figure written to {args.figure}")
    return 0


def _sommerfeld(bearing, load: float, rpm: float) -> float:
    """S = mu N L D (R/c)^2 / W at the supply viscosity (N in rev/s)."""
    from uqrotor.physics.bearing.journal_bearing import sommerfeld_number

    g = bearing.geometry
    try:
        return float(sommerfeld_number(bearing.viscosity, rpm * 2 * math.pi / 60.0, g.length,
                                       g.diameter, g.radial_clearance, load))
    except Exception:  # noqa: BLE001 - only for the message
        return float("nan")


def format_table(bearing, load, points) -> str:
    import numpy as np

    from uqrotor.physics.bearing.journal_bearing import threshold_crossing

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
    if bearing.thermal_model.active or any(np.any(op.tilt != 0.0) for op in points):
        lines.append(f"thermal model {bearing.thermal_model.name}"
                     + (f", {bearing.lubricant.name}, supply "
                        f"{bearing.supply_temperature - KELVIN:g} C"
                        if bearing.lubricant is not None else ""))
        lines.append("  speed   T_max   T_out   power    mu_eff    iter   moment Mx, My")
        lines.append("  [rpm]    [C]     [C]     [W]    [mPa s]          [N m]")
        for op in points:
            act = op.thermal_iterations is not None
            tmax = f"{op.max_temperature - KELVIN:7.1f}" if act else "      -"
            tout = f"{op.outlet_temperature - KELVIN:7.1f}" if act else "      -"
            mu = f"{op.effective_viscosity * 1e3:8.2f}" if act else "       -"
            power = op.power_loss if act else op.friction_power
            it = f"{op.thermal_iterations:5d}" if act else "    -"
            lines.append(f"{op.speed_rpm:7.0f} {tmax} {tout} {power:7.1f} {mu}  {it}   "
                         f"{op.moment[0]:8.3f} {op.moment[1]:8.3f}")
    return "\n".join(lines)
