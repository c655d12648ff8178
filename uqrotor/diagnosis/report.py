"""Report of a :class:`~uqrotor.diagnosis.diagnose.Diagnosis`: text table, figure, netCDF.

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

__all__ = ["diagnosis_table", "diagnosis_dataset", "plot_diagnosis", "SCHEMA_DIAGNOSIS"]

SCHEMA_DIAGNOSIS = "diagnosis/1"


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
