"""``uqrotor diagnose``: measured data vs the model, candidate effects, the gain of the fix."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from uqrotor.cli.options import nonnegative_float

HELP = """\
Compare a measured dataset with uqrotor's model of it, say what the model gets wrong and
which candidate extension ("effect") explains it, with its magnitude +- 1 sigma and the gain.

DATA.csv has one row per speed and column names that end in their unit, e.g.
  static journal locus:     speed_rpm, x_m, y_m[, sigma_m]
  1X unbalance response:    speed_rpm, amp_x_m, phase_x_deg, amp_y_m, phase_y_deg[, sigma_m]
(units: m, mm, um; deg, rad; rpm, hz, rad_s). A sidecar DATA.toml (or .json) next to it has a
[measurement] table: kind ("static_locus" or "unbalance_response"), bearing = "FILE.toml"
(locus; load_N = [Wx, Wy] on the journal, default the file's [operating] load) or
rig = "FILE.toml" with probe_x, probe_y (response), noise_m (1-sigma noise of each
component, m), optional bearing_model ("short"/"finite"), amplitude ("peak-to-peak").

Each effect is fitted by bounded least squares on the noise-normalised residuals and ranked
by BIC; it explains the data only when it beats the baseline by delta BIC >= --significance.
The gain is the RMS residual before/after, on all speeds and on the held-out speeds
(--holdout of them, fitted on the others).

Effects: viscosity, clearance (both kinds); seal_force, static_force, probe_offset (locus);
support, unbalance, runout (response).

Output: a text table (or --json, one JSON object); with --out DIR also DIR/diagnosis.txt,
DIR/diagnosis.nc (diagnosis/1 dataset with provenance) and DIR/diagnosis.png.

examples:
  uqrotor diagnose data/measurements/bearing_locus_seal.csv --out diag_seal
  uqrotor diagnose data/measurements/jeffcott_runup_oil.csv --effects viscosity support --json
"""


#: names of :data:`uqrotor.diagnosis.effects.EFFECTS` (listed here so that building the
#: parser imports nothing heavy; a test keeps the two equal)
EFFECT_NAMES = ("viscosity", "clearance", "seal_force", "static_force", "probe_offset",
                "support", "unbalance", "runout")


def register(subparsers) -> None:
    """Add ``diagnose`` to the ``uqrotor`` command line."""
    p = subparsers.add_parser("diagnose", help="measured data vs the model: cause and gain",
                              description=HELP,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("data", metavar="DATA.csv", help="measured data (CSV, units in the header)")
    p.add_argument("--sidecar", metavar="FILE", help="sidecar TOML/JSON (default DATA.toml)")
    p.add_argument("--effects", nargs="+", choices=EFFECT_NAMES, metavar="EFFECT",
                   help="candidate effects to fit (default: all for the measurement kind): "
                        + ", ".join(EFFECT_NAMES))
    p.add_argument("--holdout", type=nonnegative_float, default=0.5, metavar="FRACTION",
                   help="fraction of the speeds held out of the gain check, in [0, 0.8] "
                        "(default 0.5)")
    p.add_argument("--significance", type=nonnegative_float, default=10.0, metavar="DBIC",
                   help="delta BIC an effect needs over the baseline (default 10)")
    p.add_argument("--out", metavar="DIR", help="write diagnosis.txt, .nc and .png there")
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
    from uqrotor.diagnosis.data import load_measurement
    from uqrotor.diagnosis.diagnose import diagnose
    from uqrotor.diagnosis.report import diagnosis_dataset, diagnosis_table, plot_diagnosis
    from uqrotor.storage.netcdf import write_dataset
    from uqrotor.validation import check_range

    check_range("--holdout", args.holdout, 0.0, 0.8)
    ds = load_measurement(args.data, args.sidecar)
    d = diagnose(ds, args.effects, holdout=args.holdout, significance=args.significance)
    text = diagnosis_table(d)
    if args.out:
        out = Path(args.out)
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
        if args.out:
            print(f"wrote {Path(args.out) / 'diagnosis.txt'}, diagnosis.nc"
                  + ("" if args.no_figure else ", diagnosis.png"))
    return 0
