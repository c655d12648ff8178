"""``uqrotor campaign``: run an uncertainty campaign from a TOML config, and report on it."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

HELP = """\
Uncertainty campaigns: sample the uncertain inputs of a model (Monte Carlo, Latin hypercube,
Sobol/Halton quasi-MC, Saltelli, Morris, quadrature), run it on every sample (in parallel
locally or on a Dask cluster), checkpoint completed samples, and compute statistics,
convergence against the number of runs, a polynomial chaos surrogate and Sobol indices.

The config is TOML with [campaign], [model], [parameters.<name>], [design] and optional
[correlation], [statistics], [pce], [sensitivity] tables (see uqrotor.campaign and the
example data/campaigns/short_bearing_mc.toml). Every config error is reported, naming the
key, before any sample runs. A sample that fails (no convergence, contact, timeout) is
recorded with its status and message; the campaign goes on.

examples:
  uqrotor campaign run data/campaigns/short_bearing_mc.toml --workers 2 --out sb.nc
  uqrotor campaign run big.toml --scheduler tcp://10.0.0.5:8786 --resume
  uqrotor campaign report sb.nc --out sb_report.md
  uqrotor campaign compare deterministic.nc k1_random.nc --qoi onset_speed --out onset.md
"""

COMPARE_HELP = """\
Compare the distributions of QoIs between two campaign files (A the reference, B e.g. the
same rig with k-1 random loads): mean and median shift of B against A with bootstrap
confidence intervals, the Hodges-Lehmann shift, Cliff's delta (effect size in [-1, 1]) with
its interval, and Mann-Whitney / Kolmogorov-Smirnov p-values. Failed samples are dropped.
With --out, a markdown report with overlaid histograms and CDFs is written.
"""

RUN_HELP = """\
Run a campaign. Results go to --out (default: [campaign] output, relative to the config);
completed chunks are checkpointed in <out>.chunks/ while it runs. After a crash or kill,
the same command with --resume computes only the missing samples; the final dataset equals
an uninterrupted run (every chunk, the config and the content of every file it reads, e.g.
the rig, are checked first). Exit status 2 for a bad config, 1 for a run-time failure or a
campaign in which every sample failed.

Dask: --scheduler tcp://HOST:PORT (or the UQROTOR_SCHEDULER environment variable) sends the
samples to a running scheduler, --scheduler local:N starts a local cluster of N processes.
The model is sent as cloudpickled code and results are unpickled: use only a scheduler you
trust. A [campaign] scheduler key in a config file is refused unless you pass
--trust-config-scheduler (a config from someone else must not choose where your code runs).
"""

REPORT_HELP = """\
Write a markdown (.md) or HTML (.html) report of a campaign file: inputs, run status,
QoI statistics with the deterministic value, histograms, convergence against N and Sobol
bar charts (figures as PNG in <report>_figures/).
"""


def register(subparsers) -> None:
    """Add ``campaign run`` and ``campaign report`` to the ``uqrotor`` command line."""
    p = subparsers.add_parser("campaign", help="uncertainty campaigns (run, report)",
                              description=HELP,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="campaign_command", metavar="ACTION",
                           parser_class=type(p))
    p.set_defaults(func=_missing_action, _parser=p)
    r = sub.add_parser("run", help="run a campaign config", description=RUN_HELP,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    r.add_argument("config", metavar="CONFIG.toml", help="campaign config (TOML)")
    r.add_argument("--workers", type=_positive_int, default=None, metavar="N",
                   help="local worker processes (default: [campaign] workers, else 1)")
    r.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run the samples on Dask: tcp://HOST:PORT (or HOST:PORT) of a running "
                        "scheduler you trust, or local:N for a local cluster of N worker "
                        "processes (overrides --workers; default: $UQROTOR_SCHEDULER)")
    r.add_argument("--trust-config-scheduler", action="store_true",
                   help="use the config file's [campaign] scheduler (off by default: samples "
                        "are cloudpickled code sent to that address and results are unpickled "
                        "from it, so a config from someone else could run code here)")
    r.add_argument("--resume", action="store_true",
                   help="continue an interrupted run from its checkpoint chunks")
    r.add_argument("--out", default=None, metavar="F.nc",
                   help="output netCDF file (default: [campaign] output)")
    r.add_argument("--report", default=None, metavar="R.md",
                   help="also write a report (.md or .html)")
    r.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    r.set_defaults(func=run)
    rep = sub.add_parser("report", help="report on a campaign file", description=REPORT_HELP,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    rep.add_argument("results", metavar="F.nc", help="campaign results file or chunk folder")
    rep.add_argument("--out", default=None, metavar="report.md|.html",
                     help="report file (default: <F>_report.md next to F.nc)")
    rep.set_defaults(func=report)
    cmp_ = sub.add_parser("compare", help="compare QoI distributions of two campaign files",
                          description=COMPARE_HELP,
                          formatter_class=argparse.RawDescriptionHelpFormatter)
    cmp_.add_argument("reference", metavar="A.nc", help="reference campaign file")
    cmp_.add_argument("other", metavar="B.nc", help="campaign file compared against A")
    cmp_.add_argument("--qoi", nargs="+", default=None, metavar="NAME",
                      help="QoIs to compare (default: every scalar QoI both files have)")
    cmp_.add_argument("--confidence", type=_probability, default=0.95, metavar="LEVEL",
                      help="interval level in (0, 1) (default 0.95)")
    cmp_.add_argument("--labels", nargs=2, default=("A", "B"), metavar=("LA", "LB"),
                      help="names of the two ensembles in the output")
    cmp_.add_argument("--out", default=None, metavar="compare.md",
                      help="also write a markdown report with figures")
    cmp_.set_defaults(func=compare)


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        v = 0
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return v


def _probability(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        v = float("nan")
    if not 0.0 < v < 1.0:
        raise argparse.ArgumentTypeError(f"must be a number in (0, 1), got {text!r}")
    return v


def _missing_action(args) -> int:
    args._parser.print_help()
    return 2


def _scheduler(args) -> tuple[str | None, str]:
    """The scheduler address and the name of where it came from (for messages)."""
    import os

    if args.scheduler is not None:
        return args.scheduler, "--scheduler"
    env = os.environ.get("UQROTOR_SCHEDULER", "").strip()
    return (env, "--scheduler (from UQROTOR_SCHEDULER)") if env else (None, "--scheduler")


def run(args) -> int:
    """``campaign run``: validate the config, run, write the dataset (and report)."""
    from uqrotor.campaign import load_campaign, run_campaign
    from uqrotor.errors import UqrotorError
    from uqrotor.uq.runner import check_scheduler
    from uqrotor.validation import check_output_path

    if args.report is not None:  # before any work
        check_output_path("--report", args.report, (".md", ".html"))
    sched, option = _scheduler(args)
    camp = load_campaign(args.config, output=args.out, workers=args.workers,
                         scheduler=sched, scheduler_option=option,
                         trust_config_scheduler=args.trust_config_scheduler)
    if camp.scheduler is not None:
        check_scheduler(camp.scheduler, option if sched is not None else "[campaign] scheduler")
    ds = run_campaign(camp, resume=args.resume, progress=not args.no_progress)
    status = ds["status"].values
    n, failed = status.size, int((status != 0).sum())
    print(f"{camp.name}: {n} samples, {n - failed} ok, {failed} failed -> {camp.output}")
    if failed == n:
        first = str(ds["message"].values[0])
        raise UqrotorError(f"every sample failed ({n} of {n}; the dataset is written to "
                           f"{camp.output} for inspection); the first: {first}")
    for q in [str(q) for q in ds["qoi"].values] if "qoi" in ds.coords else []:
        m, s = float(ds["mean"].sel(qoi=q)), float(ds["std"].sel(qoi=q))
        print(f"  {q:28s} mean {m:.5g}  std {s:.3g} {ds[q].attrs.get('units', '')}")
    if args.report is not None:
        from uqrotor.plotting.uq import write_campaign_report

        print(f"report: {write_campaign_report(ds, args.report)}")
    return 0


def report(args) -> int:
    """``campaign report``: write the markdown/HTML report of a results file."""
    from uqrotor.plotting.uq import write_campaign_report
    from uqrotor.storage.netcdf import open_results
    from uqrotor.validation import check_output_path

    if Path(args.results).is_dir():
        from uqrotor.errors import InvalidInputError

        raise InvalidInputError(f"results must be a finished campaign file, got the chunk "
                                f"folder {args.results!r} of an unfinished run (finish it with "
                                "'uqrotor campaign run CONFIG --resume')")
    out = args.out or str(Path(args.results).with_suffix("")) + "_report.md"
    check_output_path("--out" if args.out else "report (default <F>_report.md)", out,
                      (".md", ".html"))
    ds = open_results(args.results, kind="campaign")
    path = write_campaign_report(ds, out)
    print(f"report: {path}", file=sys.stdout)
    return 0


def compare(args) -> int:
    """``campaign compare``: effect sizes of B against A for each QoI."""
    import numpy as np

    from uqrotor.errors import InvalidInputError
    from uqrotor.storage.netcdf import open_results
    from uqrotor.uq.statistics import compare_ensembles
    from uqrotor.validation import check_output_path

    if args.out is not None:
        check_output_path("--out", args.out, (".md",))
    a = open_results(args.reference, kind="campaign")
    b = open_results(args.other, kind="campaign")

    def scalars(ds):
        return [str(n) for n, v in ds.data_vars.items() if v.dims == ("sample",)
                and not str(n).startswith("input_") and n not in ("status", "message")
                and np.issubdtype(v.dtype, np.floating)]

    common = [q for q in scalars(a) if q in scalars(b)]
    qois = args.qoi or common
    for q in qois:
        if q not in common:
            raise InvalidInputError(f"--qoi must name scalar QoIs of both files "
                                    f"({', '.join(common)}), got {q!r}")
    la, lb = args.labels
    lines = [f"# {lb} against {la}", "",
             f"{la}: `{args.reference}` ({a.sizes['sample']} samples); {lb}: `{args.other}` "
             f"({b.sizes['sample']} samples). Effects are {lb} minus {la}; intervals at "
             f"{100 * args.confidence:g} % (bootstrap). Cliff's delta is P({lb} > {la}) - "
             f"P({lb} < {la}): |d| < 0.147 negligible, < 0.33 small, < 0.474 medium, else "
             "large.", ""]
    figs = []
    for q in qois:
        ya = np.where(a["status"].values == 0, a[q].values, np.nan)
        yb = np.where(b["status"].values == 0, b[q].values, np.nan)
        r = compare_ensembles(ya, yb, confidence=args.confidence)
        units = str(a[q].attrs.get("units", ""))
        text = r.summary(q, units)
        print(text)
        lines += [f"## {q}", "", text, ""]
        figs.append((q, ya, yb, units))
    if args.out is not None:
        from pathlib import Path

        from uqrotor.plotting.uq import plot_ensemble_comparison

        out = Path(args.out)
        figdir = out.with_name(out.stem + "_figures")
        figdir.mkdir(parents=True, exist_ok=True)
        for q, ya, yb, units in figs:
            f = figdir / f"{q}_comparison.png"
            plot_ensemble_comparison(ya, yb, f, labels=(la, lb), xlabel=f"{q} [{units}]",
                                     title=f"{q}: {lb} against {la}")
            k = lines.index(f"## {q}") + 4
            lines.insert(k, f"![{q}]({f.relative_to(out.parent)})\n")
        out.write_text("\n".join(lines), encoding="utf-8")
        print(f"report: {out}")
    return 0
