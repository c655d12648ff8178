"""Reports of a diagnosis: text table, figures, netCDF.

Run level (:class:`~uqrotor.diagnosis.verdict.RunDiagnosis`, docs/design/diagnosis_runs.md):
:func:`run_table` (the verdict, every candidate with score, gain and status, skipped ones
with the reason, the nuisances), :func:`plot_runs` (nominal vs extended predictions: Bode
and polar plot per probe, centreline per probe, onset per run) and :func:`runs_dataset`
(``diagnosis/2``: readings and both models' predictions over ``(run, speed_index, probe)``,
the onsets over ``run``, the candidates' scores over ``candidate`` and estimates over
``(candidate, parameter)``; the verdict, the nuisances, tolerances, notes and the JSON
result in attributes; provenance with the rig file's text as ``config_text``).

The ``measurement/1`` path (:class:`~uqrotor.diagnosis.diagnose.Diagnosis`) keeps
:func:`diagnosis_table`, :func:`plot_diagnosis` and :func:`diagnosis_dataset`
(``diagnosis/1``):

The dataset (``diagnosis/1``, docs/design/diagnosis.md) holds over ``speed``:
``measured``, ``baseline``, ``extended`` (the best candidate's model, or the baseline when
none explains the data) per ``component`` (x, y for a locus; x_real, x_imag, y_real, y_imag
of the 1X phasors), the normalised residuals ``residual_baseline``, ``residual_extended``,
``sigma`` and ``holdout``; over ``effect``: ``chi2``, ``aic``, ``bic``, ``delta_bic``,
``holdout_chi2``, ``fit_status``; over ``(effect, parameter)``: ``estimate`` and
``std_error`` (NaN where an effect has no such parameter). Attributes: the verdict, the
best effect, the hints, the indicators (JSON), the measurement's sidecar text as
``config_text`` and the provenance of :func:`uqrotor.storage.provenance_attrs`.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

from uqrotor.diagnosis.diagnose import Diagnosis, measured_values, normalized_residuals
from uqrotor.diagnosis.model import BASELINE
from uqrotor.storage.provenance import provenance_attrs
from uqrotor.storage.schema import validate_dataset

__all__ = ["diagnosis_table", "diagnosis_dataset", "plot_diagnosis", "SCHEMA_DIAGNOSIS",
           "SCHEMA_DIAGNOSIS_RUNS", "run_table", "runs_dataset", "plot_runs",
           "FIGURE_SUFFIXES"]

SCHEMA_DIAGNOSIS = "diagnosis/1"
SCHEMA_DIAGNOSIS_RUNS = "diagnosis/2"
#: figure file types matplotlib writes here
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")


def _components(kind: str) -> list[str]:
    return ["x", "y"] if kind == "static_locus" else ["x_real", "x_imag", "y_real", "y_imag"]


def _split(values: np.ndarray) -> np.ndarray:
    if np.iscomplexobj(values):
        return np.stack([values[:, 0].real, values[:, 0].imag, values[:, 1].real,
                         values[:, 1].imag], axis=1)
    return np.asarray(values, dtype=float)


def diagnosis_table(d: Diagnosis) -> str:
    """Plain-text report: measurement, baseline, residual pattern, ranked candidates,
    verdict."""
    ds = d.measurement
    kind = ds.attrs["kind"]
    n = ds.sizes["speed"]
    n_hold = int(d.holdout.sum())
    rpm = ds["speed_rpm"].values
    lines = [
        f"measurement: {ds.attrs.get('file') or '(in memory)'}",
        f"  kind {kind}, {n} speeds {rpm[0]:.0f}-{rpm[-1]:.0f} rpm, noise "
        f"{float(np.median(ds['sigma'].values)) * 1e6:.3g} um (1 sigma per component), "
        f"model file {Path(ds.attrs['config_file']).name}"
        + (f" ({ds.attrs['bearing_model']} film)" if ds.attrs.get("bearing_model") else ""),
        f"baseline: chi2 {d.baseline_chi2:.1f} for N = {d.n_residuals} residuals, RMS "
        f"{d.rms(d.baseline_chi2):.2f} sigma"
        + (f"; held-out ({n_hold} speeds) RMS {d.rms(d.baseline_holdout_chi2, n_hold):.2f}"
           f" sigma" if n_hold else ""),
        "residual indicators: " + ", ".join(f"{k} {v:+.3g}" for k, v in d.indicators.items()),
    ]
    for h in d.hints:
        lines.append(f"  hint: {h}")
    w = max([13] + [len(c.effect) + 1 for c in d.candidates] + [len(k) + 1 for k in d.skipped])
    head = (f"{'rank':>4}  {'effect':<{w}}{'chi2':>9}{'dBIC':>9}{'RMS':>7}"
            f"{'held-out RMS':>14}  estimate +- 1 sigma")
    lines += ["", head, "-" * len(head)]
    lines.append(f"{'-':>4}  {'baseline':<{w}}{d.baseline_chi2:9.1f}{0.0:9.1f}"
                 f"{d.rms(d.baseline_chi2):7.2f}"
                 f"{(d.rms(d.baseline_holdout_chi2, n_hold) if n_hold else math.nan):14.2f}")
    for i, c in enumerate(d.candidates, start=1):
        hold = d.rms(c.holdout_chi2, n_hold) if n_hold else math.nan
        flag = " [at bound]" if c.at_bound else ""
        flag += "" if c.success else " [fit not converged]"
        lines.append(f"{i:>4}  {c.effect:<{w}}{c.chi2:9.1f}{d.delta_bic(c):9.1f}"
                     f"{d.rms(c.chi2):7.2f}{hold:14.2f}  {c.describe()}{flag}")
    for name, why in d.skipped.items():
        lines.append(f"   -  {name:<{w}}not fitted: {why}")
    lines += ["", "verdict: " + d.verdict]
    return "\n".join(lines)


def diagnosis_dataset(d: Diagnosis) -> xr.Dataset:
    """The diagnosis as a ``diagnosis/1`` dataset with provenance (see the module
    docstring)."""
    ds = d.measurement
    kind = ds.attrs["kind"]
    comps = _components(kind)
    meas = measured_values(ds)
    sigma = ds["sigma"].values
    best = d.best
    ext = best.prediction if best is not None else d.baseline
    params = list(BASELINE)
    effects = [c.effect for c in d.candidates]
    est = np.full((len(effects), len(params)), np.nan)
    err = np.full_like(est, np.nan)
    for i, c in enumerate(d.candidates):
        for p, v, e in zip(c.parameters, c.estimate, c.std_error, strict=True):
            est[i, params.index(p.name)] = v
            err[i, params.index(p.name)] = e

    def var(dims, values, units, long_name):
        return dims, values, {"units": units, "long_name": long_name}

    sp = ("speed", "component")
    data = {
        "measured": var(sp, _split(meas), "m", "measured value"),
        "baseline": var(sp, _split(d.baseline), "m", "baseline model"),
        "extended": var(sp, _split(ext), "m", "model extended by the best effect"),
        "residual_baseline": var(sp, normalized_residuals(meas, d.baseline, sigma), "1",
                                 "baseline residual / sigma"),
        "residual_extended": var(sp, normalized_residuals(meas, ext, sigma), "1",
                                 "extended-model residual / sigma"),
        "sigma": var(("speed",), sigma, "m", "1-sigma noise of each component"),
        "holdout": var(("speed",), d.holdout.astype(np.int8), "1",
                       "1 = held out of the training fit"),
        "chi2": var(("effect",), np.array([c.chi2 for c in d.candidates]), "1",
                    "chi-square of the fit on all speeds"),
        "aic": var(("effect",), np.array([c.aic for c in d.candidates]), "1", "AIC"),
        "bic": var(("effect",), np.array([c.bic for c in d.candidates]), "1", "BIC"),
        "delta_bic": var(("effect",), np.array([d.delta_bic(c) for c in d.candidates]), "1",
                         "baseline BIC - candidate BIC"),
        "holdout_chi2": var(("effect",), np.array([c.holdout_chi2 for c in d.candidates]),
                            "1", "chi-square on held-out speeds, fit on the others"),
        "fit_status": var(("effect",), np.array([c.status for c in d.candidates]), "1",
                          "least_squares status (> 0 converged)"),
        "estimate": var(("effect", "parameter"), est, "parameter unit",
                        "fitted adjustment"),
        "std_error": var(("effect", "parameter"), err, "parameter unit",
                         "1-sigma standard error"),
    }
    coords = {"speed": ("speed", ds["speed"].values, {"units": "rad/s", "long_name": "speed"}),
              "speed_rpm": ("speed", ds["speed_rpm"].values, {"units": "rpm",
                                                              "long_name": "speed"}),
              "component": comps, "effect": effects, "parameter": params}
    attrs = {**provenance_attrs(ds.attrs.get("config_text", "")),
             "uqrotor_schema": SCHEMA_DIAGNOSIS, "kind": kind,
             "measurement_file": ds.attrs.get("file", ""),
             "model_file": ds.attrs.get("config_file", ""),
             "baseline_chi2": d.baseline_chi2, "baseline_holdout_chi2": d.baseline_holdout_chi2,
             "significance_delta_bic": d.significance,
             "best_effect": best.effect if best is not None else "none",
             "best_adequate": {None: "n/a", True: "yes", False: "no"}[d.adequate],
             "verdict": d.verdict, "hints": json.dumps(d.hints),
             "indicators": json.dumps(d.indicators),
             "parameter_units": json.dumps({p.name: p.unit for c in d.candidates
                                            for p in c.parameters})}
    if "seed_entropy" in ds.attrs:
        attrs["seed_entropy"] = ds.attrs["seed_entropy"]
    out = xr.Dataset(data, coords=coords, attrs=attrs)
    validate_dataset(out, "diagnosis")
    return out


def plot_diagnosis(d: Diagnosis, path=None):
    """Measured vs baseline vs extended model, and the normalised residuals, vs speed.

    Locus: x and y [um] against speed, and the locus in the (x, y) plane. Response: 1X
    amplitude [um] and phase lag [deg] of the two probes. Bottom row: residual / sigma of the
    baseline and the extended model; held-out speeds drawn hollow.

    Parameters
    ----------
    d : Diagnosis
    path : str or Path, optional
        Write the figure (PNG/PDF by extension); the Figure is returned either way.
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    ds = d.measurement
    kind = ds.attrs["kind"]
    rpm = ds["speed_rpm"].values
    meas = measured_values(ds)
    best = d.best
    ext = best.prediction if best is not None else None
    label_ext = f"extended ({best.effect})" if best is not None else None
    hold = d.holdout
    fig, axes = plt.subplots(2, 3, figsize=(15, 8), constrained_layout=True)
    um = 1e6

    def series(ax, y_meas, y_base, y_ext, ylabel):
        ax.plot(rpm[~hold], y_meas[~hold], "ko", ms=4, label="measured (fit)")
        if hold.any():
            ax.plot(rpm[hold], y_meas[hold], "ko", ms=4, mfc="none", label="measured (held out)")
        ax.plot(rpm, y_base, "C0-", label="baseline model")
        if y_ext is not None:
            ax.plot(rpm, y_ext, "C3--", label=label_ext)
        ax.set_xlabel("speed [rpm]")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)

    if kind == "static_locus":
        for j, name in enumerate("xy"):
            series(axes[0, j], meas[:, j] * um, d.baseline[:, j] * um,
                   None if ext is None else ext[:, j] * um, f"journal {name} [um]")
        ax = axes[0, 2]
        ax.plot(meas[:, 0] * um, meas[:, 1] * um, "ko", ms=4, label="measured")
        ax.plot(d.baseline[:, 0] * um, d.baseline[:, 1] * um, "C0-", label="baseline")
        if ext is not None:
            ax.plot(ext[:, 0] * um, ext[:, 1] * um, "C3--", label=label_ext)
        ax.set_xlabel("x [um]")
        ax.set_ylabel("y [um]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        ax.set_title("journal locus")
    else:
        for j, name in enumerate("xy"):
            series(axes[0, j], np.abs(meas[:, j]) * um, np.abs(d.baseline[:, j]) * um,
                   None if ext is None else np.abs(ext[:, j]) * um,
                   f"1X amplitude, probe {name} [um 0-pk]")
        ax = axes[0, 2]
        for j, (name, style) in enumerate(zip("xy", ("o", "s"), strict=True)):
            # phase lags unwrapped along the baseline; the others drawn within +-180 deg of it
            ref = np.degrees(np.unwrap(np.mod(-np.angle(d.baseline[:, j]), 2 * np.pi)))

            def near(z, ref=ref):
                lag = np.degrees(-np.angle(z))
                return ref + np.mod(lag - ref + 180.0, 360.0) - 180.0

            ax.plot(rpm, near(meas[:, j]), "k" + style, ms=3, mfc="none",
                    label=f"measured {name}")
            ax.plot(rpm, ref, "C0-", lw=1)
            if ext is not None:
                ax.plot(rpm, near(ext[:, j]), "C3--", lw=1)
        ax.legend(fontsize=8)
        ax.set_xlabel("speed [rpm]")
        ax.set_ylabel("1X phase lag [deg]")
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    sigma = ds["sigma"].values
    r0 = normalized_residuals(meas, d.baseline, sigma)
    r1 = normalized_residuals(meas, ext, sigma) if ext is not None else None
    comps = _components(kind)
    for j, (ax, title) in enumerate(zip(axes[1, :2], ("baseline", "extended"), strict=True)):
        r = r0 if j == 0 else r1
        if r is None:
            ax.text(0.5, 0.5, "no significant effect", ha="center", transform=ax.transAxes)
        else:
            for k, cname in enumerate(comps):
                ax.plot(rpm, r[:, k], "o-", ms=3, lw=0.8, label=cname)
            ax.axhspan(-2, 2, color="0.9", zorder=0)
            ax.legend(fontsize=8, ncol=2)
        ax.set_title(f"residual / sigma, {title}")
        ax.set_xlabel("speed [rpm]")
        ax.grid(alpha=0.3)
    ax = axes[1, 2]
    names = ["baseline"] + [c.effect for c in d.candidates]
    rms = [d.rms(d.baseline_chi2)] + [d.rms(c.chi2) for c in d.candidates]
    ax.barh(names[::-1], rms[::-1], color=["C3" if best is not None and n == best.effect
                                           else "C0" for n in names[::-1]])
    ax.axvline(1.0, color="k", lw=0.8, ls=":")
    ax.set_xlabel("RMS residual [sigma] (1 = noise level)")
    ax.set_title("candidates")
    fig.suptitle(d.verdict if len(d.verdict) < 160 else d.verdict[:157] + "...", fontsize=9)
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


# ------------------------------------------------------------------------------------------
# run level
# ------------------------------------------------------------------------------------------
def _g(v, fmt=".4g") -> str:
    return "-" if v is None or not math.isfinite(float(v)) else format(float(v), fmt)


def fmt_interval(value: float, lo: float, hi: float) -> str:
    """``value [lo, hi]`` with enough significant digits to tell the three apart."""
    vals = [v for v in (value, lo, hi) if v is not None and math.isfinite(v)]
    if not vals:
        return "-"
    width = abs(hi - lo) if math.isfinite(hi - lo) else 0.0
    scale = max(abs(v) for v in vals) or 1.0
    digits = 4 if width <= 0 else min(12, max(3, int(math.ceil(math.log10(scale / width))) + 2))
    f = f".{digits}g"
    return f"{_g(value, f)} [{_g(lo, f)}, {_g(hi, f)}]"


def _gain_text(g) -> str:
    if not g:
        return "-"
    return (f"{100 * g['fraction']:.0f}% [{100 * g['interval'][0]:.0f}, "
            f"{100 * g['interval'][1]:.0f}]")


def run_table(result) -> str:
    """Plain-text report of a :class:`~uqrotor.diagnosis.verdict.RunDiagnosis`."""
    lik = result.likelihood
    lines = [f"rig: {result.rig_file or '(in memory)'}",
             "runs: " + ", ".join(f"{n}" + (f" ({f})" if f else "") for n, f in
                                  zip(result.run_names, result.run_files or
                                      [""] * len(result.run_names), strict=False))]
    if lik is not None:
        kinds = {}
        for k in lik.obs.rows["kind"]:
            kinds[k] = kinds.get(k, 0) + 1
        from uqrotor.diagnosis.nuisance import KIND_NAMES

        lines.append("evidence rows: " + ", ".join(f"{KIND_NAMES[k]} {n}"
                                                   for k, n in sorted(kinds.items())))
    if result.band is not None:
        b = result.band
        lines.append("tolerances: " + ", ".join(
            f"{t.name} +-{t.half_width:.3g}" + (" (sd)" if t.kind == "normal" else "")
            for t in b.tolerances) + f"; band PCE degree {b.order}, {b.n_evaluations} runs, "
            f"LOO {_g(b.loo_error, '.2g')}")
    base = result.baseline
    band = ""
    if base.band_check:
        bc = base.band_check
        band = (f"; nominal with the tolerance band: chi2/dof {bc['chi2'] / max(bc['dof'], 1):.3f}"
                f" (p {_g(bc['adequacy_p'], '.2g')})")
    lines.append(f"nominal model: chi2 {base.chi2:.1f} for {base.dof} dof (chi2/dof "
                 f"{base.chi2 / max(base.dof, 1):.3f}, p {_g(base.adequacy_p, '.2g')}){band}")
    if base.parameters:
        lines.append("  toleranced parameters fitted inside their tolerance: " + ", ".join(
            f"{p['name']} = {p['value']:.4g}" for p in base.parameters))
    lines.append("  RMS residual / sigma: " + ", ".join(
        f"{k} {v['rms_sigma']:.2f} ({v['n']})" for k, v in base.residual_by_kind.items()))
    w = max([10] + [len(c.name) + 1 for c in result.candidates])
    head = (f"{'candidate':<{w}}{'status':<11}{'dBIC':>10}{'chi2/dof':>10}"
            f"{'gain on data not fitted':>26}  parameters [95 %]")
    lines += ["", head, "-" * len(head)]
    for c in sorted(result.candidates, key=lambda c: (c.status != "fitted",
                                                      -(c.delta_bic if math.isfinite(
                                                          c.delta_bic) else -1e300))):
        status = ("supported" if c.supported else c.status)
        if c.status == "fitted":
            par = "; ".join(
                f"{p['name']} = {fmt_interval(p['value'], *p['interval'])}"
                + (" (undetermined)" if p.get("undetermined") else "") for p in c.parameters)
            lines.append(f"{c.name:<{w}}{status:<11}{c.delta_bic:>10.1f}"
                         f"{c.chi2 / max(c.dof, 1):>10.3f}{_gain_text(c.gain):>26}  {par}")
            if c.reason:
                lines.append(f"{'':<{w}}  not the cause: {c.reason}")
        else:
            lines.append(f"{c.name:<{w}}{status:<11}  {c.reason}")
    n = result.nuisances
    lines += ["", "nuisances:"]
    for u in n.get("residual_unbalance", []):
        lines.append(f"  residual unbalance at z = {u['position']:.4g} m: "
                     f"{u['mass_radius']:.4g} kg m at {u['angle_deg']:.1f} deg (stated "
                     f"{u['stated_mass_radius']:.4g} kg m at {u['stated_angle_deg']:.1f} deg)")
    for s_ in n.get("slow_roll", []):
        lines.append(f"  slow roll {s_['run']}/{s_['probe']}: {1e6 * s_['amplitude']:.3g} um "
                     f"at {s_['phase_lag_deg']:.0f} deg lag ({s_['from']})")
    for note in result.notes:
        lines.append(f"note: {note}")
    lines += ["", f"verdict: {result.verdict}: {result.summary}"]
    if result.extended_rig:
        lines.append(f"extended rig: {result.extended_rig}")
    return "\n".join(lines)


def _readings(result, which: str):
    from uqrotor.diagnosis.selection import predicted_readings

    cand = result.baseline if which == "nominal" else result.best
    if cand is None:
        return None
    return predicted_readings(result.likelihood, cand)


def runs_dataset(result) -> xr.Dataset:
    """The run-level diagnosis as a ``diagnosis/2`` dataset (module docstring)."""
    lik = result.likelihood
    runs = lik.runs
    probes = []
    for r in range(len(runs)):
        for p in lik.obs.probe_names[r]:
            if p not in probes:
                probes.append(p)
    n_s = max(run.sizes["speed"] for run in runs)
    shape = (len(runs), n_s, len(probes))
    nom = _readings(result, "nominal")
    ext = _readings(result, "extended")
    arr = {k: np.full(shape, np.nan) for k in (
        "measured_real", "measured_imag", "nominal_real", "nominal_imag", "extended_real",
        "extended_imag", "measured_dc", "nominal_dc", "extended_dc")}
    speed = np.full((len(runs), n_s), np.nan)
    onset = {k: np.full(len(runs), np.nan) for k in ("measured", "nominal", "extended")}
    for r, run in enumerate(runs):
        ns = run.sizes["speed"]
        speed[r, :ns] = run["speed"].values
        cols = [probes.index(p) for p in lik.obs.probe_names[r]]
        x = np.asarray(run["amp_1x"].values) * np.exp(-1j * np.asarray(run["phase_1x"].values))
        arr["measured_real"][r, :ns, cols] = x.real.T
        arr["measured_imag"][r, :ns, cols] = x.imag.T
        if "dc_gap" in run.variables:
            arr["measured_dc"][r, :ns, cols] = np.asarray(run["dc_gap"].values).T
        for name, pr in (("nominal", nom), ("extended", ext)):
            if pr is None:
                continue
            arr[f"{name}_real"][r, :ns, cols] = pr[r]["x1"].real.T
            arr[f"{name}_imag"][r, :ns, cols] = pr[r]["x1"].imag.T
            arr[f"{name}_dc"][r, :ns, cols] = pr[r]["dc"].T
            onset[name][r] = pr[r]["onset"]
        if "onset_speed" in run.variables:
            onset["measured"][r] = float(run["onset_speed"].values)
    cands = result.candidates
    pnames = []
    for c in cands:
        for p in c.parameters:
            if p["name"] not in pnames:
                pnames.append(p["name"])
    est = np.full((len(cands), len(pnames)), np.nan)
    lo, hi, se = est.copy(), est.copy(), est.copy()
    units = {}
    for i, c in enumerate(cands):
        for p in c.parameters:
            j = pnames.index(p["name"])
            est[i, j], se[i, j] = p["value"], p.get("std_error", np.nan)
            lo[i, j], hi[i, j] = p["interval"]
            units[p["name"]] = p["units"]

    def var(dims, values, name, units_=None):
        from uqrotor.storage.schema import VERSIONED_VARIABLES

        fixed = VERSIONED_VARIABLES[SCHEMA_DIAGNOSIS_RUNS].get(name)
        u = fixed[1] if fixed else units_
        ln = fixed[2] if fixed else name.replace("_", " ")
        return dims, values, {"units": u, "long_name": ln}

    rsp = ("run", "speed_index", "probe")
    data = {k: var(rsp, v, k) for k, v in arr.items()}
    data["speed"] = var(("run", "speed_index"), speed, "speed")
    for k, v in onset.items():
        data[f"onset_{k}"] = var(("run",), v, f"onset_{k}")

    def per(attr):
        return np.array([float(getattr(c, attr)) for c in cands], dtype=float)

    data["delta_bic"] = var(("candidate",), per("delta_bic"), "delta_bic")
    data["chi2"] = var(("candidate",), per("chi2"), "chi2")
    data["dof"] = var(("candidate",), np.array([c.dof for c in cands]), "dof", "1")
    data["adequacy_p"] = var(("candidate",), per("adequacy_p"), "adequacy_p", "1")
    data["gain_fraction"] = var(("candidate",), np.array(
        [c.gain["fraction"] if c.gain else np.nan for c in cands]), "gain_fraction")
    data["gain_low"] = var(("candidate",), np.array(
        [c.gain["interval"][0] if c.gain else np.nan for c in cands]), "gain_low", "1")
    data["gain_high"] = var(("candidate",), np.array(
        [c.gain["interval"][1] if c.gain else np.nan for c in cands]), "gain_high", "1")
    data["status"] = var(("candidate",), np.array([c.status for c in cands], dtype=object),
                         "status", "-")
    data["supported"] = var(("candidate",), np.array([int(c.supported) for c in cands],
                                                      dtype=np.int8), "supported", "1")
    data["reason"] = var(("candidate",), np.array([c.reason for c in cands], dtype=object),
                         "reason", "-")
    data["estimate"] = var(("candidate", "parameter"), est, "estimate")
    data["std_error"] = var(("candidate", "parameter"), se, "std_error", "parameter unit")
    data["interval_low"] = var(("candidate", "parameter"), lo, "interval_low")
    data["interval_high"] = var(("candidate", "parameter"), hi, "interval_high")
    coords = {"run": list(result.run_names), "probe": probes,
              "speed_index": np.arange(n_s), "candidate": [c.name for c in cands],
              "parameter": pnames}
    from uqrotor.diagnosis.verdict import json_safe

    rig_text = ""
    if result.rig_file:
        try:
            rig_text = Path(result.rig_file).read_text(encoding="utf-8")
        except OSError:
            rig_text = ""
    attrs = {**provenance_attrs(rig_text), "uqrotor_schema": SCHEMA_DIAGNOSIS_RUNS,
             "verdict": result.verdict, "cause": result.cause or "",
             "summary": result.summary,
             "ambiguous_with": json.dumps(result.ambiguous_with),
             "separating_measurement": result.separating_measurement or "",
             "extended_rig": result.extended_rig or "", "rig_file": result.rig_file,
             "run_files": json.dumps(result.run_files), "fit_run": result.fit_run,
             "significance_delta_bic": result.significance,
             "nuisances": json.dumps(json_safe(result.nuisances)),
             "notes": json.dumps(result.notes),
             "parameter_units": json.dumps(units),
             "tolerances": json.dumps(json_safe(result.band.summary()) if result.band
                                      else None),
             "result_json": json.dumps(json_safe(result.to_json()))}
    out = xr.Dataset(data, coords=coords, attrs=attrs)
    validate_dataset(out, "diagnosis")
    return out


def _lag_deg(z: np.ndarray, ref: np.ndarray | None = None) -> np.ndarray:
    lag = np.degrees(np.unwrap(np.mod(-np.angle(z), 2 * np.pi)))
    if ref is None:
        return lag
    return ref + np.mod(lag - ref + 180.0, 360.0) - 180.0


def plot_runs(result, path=None):
    """Nominal vs extended predictions against the readings.

    One row per probe (all runs overlaid, a marker per run): 1X amplitude [um 0-pk] and
    phase lag [deg] against speed (Bode), the 1X polar plot (slow roll in, as read), and
    the centreline (dc gap minus its value at the slowest speed, um). A last panel shows
    the onset speeds of each run (measured, nominal, extended).

    Parameters
    ----------
    result : RunDiagnosis
    path : path-like, optional
        Write the figure (``.png``, ``.pdf``, ``.svg``); the Figure is returned either way.
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    lik = result.likelihood
    runs = lik.runs
    nom = _readings(result, "nominal")
    ext = _readings(result, "extended") if result.verdict in ("cause", "ambiguous") else None
    probes = []
    for r in range(len(runs)):
        for p in lik.obs.probe_names[r]:
            if p not in probes:
                probes.append(p)
    n = len(probes)
    fig, axes = plt.subplots(n + 1, 4, figsize=(17, 3.1 * (n + 1)), constrained_layout=True,
                             squeeze=False)
    axes[n, 0].remove()
    axes[n, 2].remove()
    axes[n, 3].remove()
    for i in range(4):
        axes[n - 1, i].set_xlabel("speed [rpm]" if i != 2 else "Re X [um]")
    um = 1e6
    markers = "osd^v<>"
    label_ext = f"extended ({result.best.name})" if ext is not None and result.best else None
    for r, run in enumerate(runs):
        rpm = np.asarray(run["speed"].values) * 30 / math.pi
        x = np.asarray(run["amp_1x"].values) * np.exp(-1j * np.asarray(run["phase_1x"].values))
        mk = markers[r % len(markers)]
        for p, pname in enumerate(lik.obs.probe_names[r]):
            row = probes.index(pname)
            a_amp, a_ph, a_pol, a_dc = axes[row]
            ref = _lag_deg(nom[r]["x1"][:, p])
            a_amp.plot(rpm, np.abs(x[:, p]) * um, "k" + mk, ms=3, mfc="none",
                       label=f"{lik.obs.run_names[r]} measured")
            a_amp.plot(rpm, np.abs(nom[r]["x1"][:, p]) * um, "C0-", lw=1,
                       label="nominal" if r == 0 else None)
            a_ph.plot(rpm, _lag_deg(x[:, p], ref), "k" + mk, ms=3, mfc="none")
            a_ph.plot(rpm, ref, "C0-", lw=1)
            a_pol.plot(x[:, p].real * um, x[:, p].imag * um, "k" + mk, ms=3, mfc="none")
            a_pol.plot(nom[r]["x1"][:, p].real * um, nom[r]["x1"][:, p].imag * um, "C0-",
                       lw=1)
            if ext is not None:
                a_amp.plot(rpm, np.abs(ext[r]["x1"][:, p]) * um, "C3--", lw=1,
                           label=label_ext if r == 0 else None)
                a_ph.plot(rpm, _lag_deg(ext[r]["x1"][:, p], ref), "C3--", lw=1)
                a_pol.plot(ext[r]["x1"][:, p].real * um, ext[r]["x1"][:, p].imag * um,
                           "C3--", lw=1)
            if "dc_gap" in run.variables and np.isfinite(run["dc_gap"].values[:, p]).any():
                dc = np.asarray(run["dc_gap"].values[:, p])
                k0 = int(np.flatnonzero(np.isfinite(dc))[0])
                a_dc.plot(rpm, (dc - dc[k0]) * um, "k" + mk, ms=3, mfc="none")
                for pr, style in ((nom, "C0-"), (ext, "C3--")):
                    if pr is not None and np.isfinite(pr[r]["dc"][:, p]).any():
                        d = pr[r]["dc"][:, p]
                        a_dc.plot(rpm, (d - d[k0]) * um, style, lw=1)
            a_amp.set_ylabel(f"{pname}\n1X [um 0-pk]")
            a_ph.set_ylabel("phase lag [deg]")
            a_pol.set_ylabel("Im X [um]")
            a_pol.set_aspect("equal", adjustable="datalim")
            a_dc.set_ylabel("centreline [um]")
    for ax in axes[:n].ravel():
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    axes[0, 0].set_title("Bode: amplitude")
    axes[0, 1].set_title("Bode: phase")
    axes[0, 2].set_title("polar X = amp exp(-i lag) (slow roll in)")
    axes[0, 3].set_title("centreline (dc gap - slowest speed)")
    ax = axes[n, 1]
    names = lik.obs.run_names
    xs = np.arange(len(runs))
    meas = [lik.obs.onset_measured[r] for r in range(len(runs))]
    for dx, vals, lab, col in (
            (-0.2, [m if m is not None else np.nan for m in meas], "measured", "k"),
            (0.0, [nom[r]["onset"] for r in range(len(runs))], "nominal", "C0"),
            (0.2, [ext[r]["onset"] for r in range(len(runs))] if ext else [], "extended",
             "C3")):
        v = np.array(vals, dtype=float) * 30 / math.pi
        if v.size:
            ok = np.isfinite(v)
            ax.bar(xs[ok] + dx, v[ok], width=0.2, color=col, label=lab)
    ax.set_xticks(xs, names)
    ax.set_ylabel("onset speed [rpm]")
    ax.set_title("onset (absent: stable / none measured)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, axis="y")
    title = f"verdict: {result.verdict}: {result.summary}"
    fig.suptitle(title if len(title) < 200 else title[:197] + "...", fontsize=9)
    if path is not None:
        fig.savefig(path, dpi=100)
    return fig
