"""``uqrotor diagnose``: measured data vs the model, candidate effects, the gain of the fix."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from uqrotor.cli.options import nonnegative_float, positive_int
from uqrotor.errors import InvalidInputError

HELP = """\
Compare measured data with uqrotor's model of the rig, say what the model gets wrong and
which physical cause explains it, with its parameters +- 95 % intervals and the gain.

Run level (issue 9):  uqrotor diagnose RIG.toml RUN1.nc [RUN2.nc ...]
  RIG.toml is the nominal rig (docs/design/rotor_model.md), optionally with [tolerances];
  each RUN is a measurement/2 run (netCDF, or RUN.csv + RUN.toml import;
  docs/design/measurement.md): order-tracked 1X of every probe with the slow roll still
  in, optional dc gap, sub-synchronous frequency, onset speed, the run's trial weight.
  One likelihood over all evidence of all runs; slow roll (from the slow-roll speeds, its
  error a common covariance), residual unbalance (a trial weight is added to it) and dc
  references are nuisances, never causes; the rig's tolerances give a predictive band (a
  parameter inside its tolerance is not a finding). Every candidate cause (viscosity,
  thermal, clearance, support, seal, misalignment, bow, probe_angle) is fitted on the
  --fit-run and judged on the other runs (one run: on --holdout of its speeds).
  Verdict: cause (named, parameters +- intervals), none (the nominal rig within its
  tolerances explains the data), ambiguous (two causes fit equally: both named, with the
  measurement that would separate them), unknown (nothing in the library explains the
  data: the remaining residual is shown).
  --json prints one object with exactly: verdict, cause, parameters (name, value,
  interval, units), nuisances, gain, candidates (score and status; skipped ones with the
  reason), extended_rig. With --out DIR: DIR/diagnosis.txt, DIR/diagnosis.nc (diagnosis/2
  dataset with provenance), DIR/diagnosis.png (nominal vs extended: Bode and polar plot
  per probe, centreline, onset; --figure FILE to choose) and DIR/extended_rig.toml (the
  rig with the found cause as ordinary rig keys: uqrotor rotor DIR/extended_rig.toml ...).

measurement/1 (one CSV + sidecar):  uqrotor diagnose DATA.csv
  DATA.csv has one row per speed and column names that end in their unit, e.g.
    static journal locus:     speed_rpm, x_m, y_m[, sigma_m]
    1X unbalance response:    speed_rpm, amp_x_m, phase_x_deg, amp_y_m, phase_y_deg
  (units: m, mm, um; deg, rad; rpm, hz, rad_s). A sidecar DATA.toml (or .json) next to it
  has a [measurement] table: kind, bearing or rig, probe_x, probe_y, noise_m. Effects:
  viscosity, clearance (both kinds); seal_force, static_force, probe_offset (locus);
  support, unbalance, runout (response). Output as above, diagnosis/1 dataset.

examples:
  uqrotor diagnose data/rigs/decastro2008_laval.toml run_ref.nc run_trial.nc --out diag
  uqrotor diagnose RIG.toml RUN1.nc RUN2.nc --causes viscosity support --json --workers 2
  uqrotor diagnose data/measurements/bearing_locus_seal.csv --out diag_seal
"""


#: names of :data:`uqrotor.diagnosis.effects.EFFECTS` (listed here so that building the
#: parser imports nothing heavy; a test keeps the two equal)
EFFECT_NAMES = ("viscosity", "clearance", "seal_force", "static_force", "probe_offset",
                "support", "unbalance", "runout")
#: film models a rig may be switched to (uqrotor.physics.rotor.rig.BEARING_MODELS and the
#: tabulated film; a test keeps them equal)
BEARING_MODELS = ("finite", "short", "table")
#: allowed figure suffixes (uqrotor.diagnosis.report.FIGURE_SUFFIXES)
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def register(subparsers) -> None:
    """Add ``diagnose`` to the ``uqrotor`` command line."""
    p = subparsers.add_parser("diagnose", help="measured data vs the model: cause and gain",
                              description=HELP,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("inputs", nargs="+", metavar="FILE",
                   help="RIG.toml RUN1.nc [RUN2.nc ...] (run level), or DATA.csv "
                        "(measurement/1)")
    p.add_argument("--causes", nargs="+", metavar="CAUSE",
                   help="run level: candidate causes (names or kinds, e.g. viscosity "
                        "support seal probe_angle 'radial_clearance'...; default the whole "
                        "default library)")
    p.add_argument("--fit-run", metavar="RUN",
                   help="run level: the run fitted first (its name or index; default the "
                        "first); the others are predicted and give the gain")
    p.add_argument("--workers", type=positive_int, default=1, metavar="N",
                   help="run level: candidate fits in parallel processes (default 1; the "
                        "result does not depend on it)")
    p.add_argument("--bearing-model", choices=BEARING_MODELS,
                   help="run level: override the rig's film model")
    p.add_argument("--linear-method", choices=("tabulated", "full"), default="tabulated",
                   help="run level: bearing coefficients of the forward model (default "
                        "tabulated: fast)")
    p.add_argument("--slow-roll", choices=("estimate", "fit"), default="estimate",
                   help="run level: slow roll from each run's slow-roll speeds, its error a "
                        "common covariance (default), or fitted with the rest")
    p.add_argument("--model-speed-sd", type=nonnegative_float, default=0.5, metavar="PCT",
                   help="run level: relative standard deviation of the model's speed scale "
                        "(natural frequencies and onset), percent (default 0.5; 0: off): a "
                        "nuisance, so a model-form error of that size is not a finding")
    p.add_argument("--model-amplitude-sd", type=nonnegative_float, default=0.5,
                   metavar="PCT",
                   help="run level: relative accuracy of the model's 1X readings, percent "
                        "(default 0.5; 0: off), added to each reading's noise")
    p.add_argument("--figure", metavar="FILE",
                   help="run level: the figure file (.png, .pdf, .svg; default "
                        "DIR/diagnosis.png with --out)")
    p.add_argument("--sidecar", metavar="FILE",
                   help="measurement/1: sidecar TOML/JSON (default DATA.toml)")
    p.add_argument("--effects", nargs="+", choices=EFFECT_NAMES, metavar="EFFECT",
                   help="measurement/1: candidate effects to fit (default: all for the "
                        "measurement kind): " + ", ".join(EFFECT_NAMES))
    p.add_argument("--holdout", type=nonnegative_float, default=0.5, metavar="FRACTION",
                   help="fraction of the speeds held out of the gain check when there is "
                        "one run (or one CSV), in [0, 0.8] (default 0.5)")
    p.add_argument("--significance", type=nonnegative_float, default=10.0, metavar="DBIC",
                   help="delta BIC a cause needs over the nominal model (default 10)")
    p.add_argument("--out", metavar="DIR", help="write the report files there (a folder)")
    p.add_argument("--no-figure", action="store_true", help="with --out: skip the figure")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=run)


#: the name the task brief uses for the registration function
add_parser = register


def _summary(d) -> dict:
    def num(v):
        return None if v is None or not math.isfinite(v) else float(v)

    n_hold = int(d.holdout.sum())
    best = d.best
    return {
        "measurement": d.measurement.attrs.get("file", ""),
        "kind": d.measurement.attrs["kind"],
        "n_speeds": int(d.measurement.sizes["speed"]),
        "baseline": {"chi2": num(d.baseline_chi2), "rms_sigma": num(d.rms(d.baseline_chi2)),
                     "holdout_rms_sigma": num(d.rms(d.baseline_holdout_chi2, n_hold))
                     if n_hold else None},
        "indicators": {k: num(v) for k, v in d.indicators.items()},
        "hints": d.hints,
        "candidates": [
            {"effect": c.effect, "chi2": num(c.chi2), "bic": num(c.bic),
             "delta_bic": num(d.delta_bic(c)), "rms_sigma": num(d.rms(c.chi2)),
             "holdout_rms_sigma": num(d.rms(c.holdout_chi2, n_hold)) if n_hold else None,
             "parameters": {p.name: {"estimate": num(v), "std_error": num(e), "unit": p.unit}
                            for p, v, e in zip(c.parameters, c.estimate, c.std_error,
                                               strict=True)},
             "at_bound": c.at_bound, "fit_status": c.status}
            for c in d.candidates],
        "best_effect": best.effect if best is not None else None,
        "ambiguous_with": d.ambiguous,
        "adequate": d.adequate,
        "verdict": d.verdict,
    }


def run(args) -> int:
    """Run ``uqrotor diagnose``; returns the exit status (0)."""
    first = Path(args.inputs[0])
    if first.suffix.lower() in (".toml",):
        return _run_rig(args)
    if first.suffix.lower() in (".csv", ".json") or len(args.inputs) == 1:
        return _run_measurement1(args)
    raise InvalidInputError(f"the first FILE must be a rig TOML (run level) or a "
                            f"measurement/1 CSV, got {args.inputs[0]!r}")


def _check_out(args) -> tuple[Path | None, Path | None]:
    """--out must be a folder (created if missing, in an existing writable parent), --figure
    a .png/.pdf/.svg in a writable folder: checked before any work."""
    import os

    from uqrotor.validation import check_output_path

    out = Path(args.out) if args.out else None
    if out is not None:
        if out.exists() and not out.is_dir():
            raise InvalidInputError(f"--out must be a folder, got the existing file "
                                    f"{args.out!r}")
        parent = out if out.exists() else (out.parent if str(out.parent) else Path("."))
        if not parent.is_dir():
            raise InvalidInputError(f"--out must be in an existing folder, got {args.out!r} "
                                    f"({str(parent)!r} does not exist)")
        if not os.access(parent, os.W_OK):
            raise InvalidInputError(f"--out folder {str(parent)!r} is not writable")
    fig = None
    if args.figure:
        fig = check_output_path("--figure", args.figure, FIGURE_SUFFIXES)
    elif out is not None and not args.no_figure:
        fig = out / "diagnosis.png"
    return out, fig


def _run_rig(args) -> int:
    from uqrotor.validation import check_range

    if args.effects:
        raise InvalidInputError("--effects is for a measurement/1 CSV; with a rig use "
                                f"--causes, got --effects {' '.join(args.effects)}")
    if args.sidecar:
        raise InvalidInputError("--sidecar is for a measurement/1 CSV, got a rig "
                                f"{args.inputs[0]!r}")
    if len(args.inputs) < 2:
        raise InvalidInputError(f"a rig needs at least one run file after it: uqrotor "
                                f"diagnose RIG.toml RUN1.nc [RUN2.nc ...], got only "
                                f"{args.inputs[0]!r}")
    check_range("--holdout", args.holdout, 0.0, 0.8)
    out, fig = _check_out(args)
    for f in args.inputs:
        if not Path(f).is_file():
            raise InvalidInputError(f"FILE {f!r} does not exist")
    fit_run = args.fit_run
    if fit_run is not None and fit_run.isdigit():
        fit_run = int(fit_run)
    from uqrotor.diagnosis.run_diagnosis import diagnose_runs

    ext = out / "extended_rig.toml" if out is not None else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    result = diagnose_runs(args.inputs[0], args.inputs[1:], causes=args.causes,
                           fit_run=fit_run, holdout=args.holdout,
                           bearing_model=args.bearing_model,
                           linear_method=args.linear_method, slow_roll=args.slow_roll,
                           workers=args.workers, significance=args.significance,
                           extended_rig=ext, model_speed_sd=args.model_speed_sd / 100.0,
                           model_amplitude_sd=args.model_amplitude_sd / 100.0)
    from uqrotor.diagnosis.report import run_table

    text = run_table(result)
    written = []
    if out is not None:
        from uqrotor.diagnosis.report import runs_dataset
        from uqrotor.storage.netcdf import write_dataset

        (out / "diagnosis.txt").write_text(text + "\n", encoding="utf-8")
        write_dataset(runs_dataset(result), out / "diagnosis.nc")
        written += [str(out / "diagnosis.txt"), str(out / "diagnosis.nc")]
    if fig is not None:
        import matplotlib.pyplot as plt

        from uqrotor.diagnosis.report import plot_runs

        plt.close(plot_runs(result, fig))
        written.append(str(fig))
    if result.extended_rig:
        written.append(result.extended_rig)
    if args.json:
        print(json.dumps(result.to_json(), allow_nan=False))
    else:
        print(text)
        if written:
            print("wrote " + ", ".join(written))
    return 0


def _run_measurement1(args) -> int:
    """The measurement/1 path (one CSV + sidecar), as before issue 9."""
    from uqrotor.diagnosis.data import load_measurement
    from uqrotor.diagnosis.diagnose import diagnose
    from uqrotor.diagnosis.report import diagnosis_dataset, diagnosis_table, plot_diagnosis
    from uqrotor.storage.netcdf import write_dataset
    from uqrotor.validation import check_range

    if len(args.inputs) != 1:
        raise InvalidInputError(f"a measurement/1 CSV is diagnosed alone; several files need "
                                f"a rig first (RIG.toml RUN1.nc ...), got {args.inputs}")
    for opt in ("causes", "fit_run", "figure"):
        if getattr(args, opt):
            raise InvalidInputError(f"--{opt.replace('_', '-')} is for the run level (RIG.toml "
                                    f"RUN1.nc ...), got a CSV {args.inputs[0]!r}")
    check_range("--holdout", args.holdout, 0.0, 0.8)
    out, _ = _check_out(args)
    ds = load_measurement(args.inputs[0], args.sidecar)
    d = diagnose(ds, args.effects, holdout=args.holdout, significance=args.significance)
    text = diagnosis_table(d)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "diagnosis.txt").write_text(text + "\n", encoding="utf-8")
        write_dataset(diagnosis_dataset(d), out / "diagnosis.nc")
        if not args.no_figure:
            import matplotlib.pyplot as plt

            plt.close(plot_diagnosis(d, out / "diagnosis.png"))
    if args.json:
        print(json.dumps(_summary(d)))
    else:
        print(text)
        if out is not None:
            print(f"wrote {out / 'diagnosis.txt'}, diagnosis.nc"
                  + ("" if args.no_figure else ", diagnosis.png"))
    return 0
