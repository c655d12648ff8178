"""Figures of campaign datasets (``campaign/1``, :mod:`uqrotor.storage.schema` names only).

=================================  ==========================================================
function                           figure
=================================  ==========================================================
:func:`plot_distribution`          histogram of a QoI over the successful samples, with a
                                   kernel density estimate, the deterministic (nominal)
                                   value, the mean and the stored quantiles marked
:func:`plot_sobol`                 first and total Sobol indices per parameter as bars, with
                                   the confidence intervals when the dataset has them
:func:`plot_convergence`           running mean +- 95 % half-width and running std against N
:func:`plot_sobol_convergence`     PCE Sobol indices refitted on the first N runs, against N
:func:`plot_ensemble_comparison`   two ensembles of one QoI: histograms and empirical CDFs
:func:`write_campaign_report`      markdown / HTML report with all of the above
=================================  ==========================================================

The plot functions return the ``matplotlib.figure.Figure`` and write it to ``path``
(PNG/PDF/SVG by extension) when given (then the Agg backend is used).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

__all__ = ["plot_distribution", "plot_sobol", "plot_convergence", "plot_sobol_convergence",
           "plot_ensemble_comparison",
           "write_campaign_report"]


def _plt(path):
    import matplotlib

    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _label(ds: xr.Dataset, qoi: str) -> str:
    attrs = ds[qoi].attrs
    return f"{attrs.get('long_name', qoi)} [{attrs.get('units', '1')}]"


def _finish(fig, path):
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def _qoi_value(ds: xr.Dataset, name: str, qoi: str) -> float:
    if name in ds and "qoi" in ds[name].dims and qoi in ds["qoi"].values:
        return float(ds[name].sel(qoi=qoi))
    return float("nan")


def plot_distribution(ds: xr.Dataset, qoi: str, path=None, *, bins: int | str = "auto"):
    """Histogram and KDE of ``qoi`` with the deterministic value, mean and quantiles marked."""
    plt = _plt(path)
    y = ds[qoi].values
    ok = (ds["status"].values == 0) & np.isfinite(y)
    y = y[ok]
    fig, ax = plt.subplots(figsize=(6.4, 4.2), constrained_layout=True)
    if y.size:
        ax.hist(y, bins=bins, density=True, alpha=0.45, color="C0",
                label=f"histogram ({y.size} runs)")
        if y.size > 2 and np.ptp(y) > 0:
            from scipy.stats import gaussian_kde

            grid = np.linspace(y.min(), y.max(), 200)
            ax.plot(grid, gaussian_kde(y)(grid), "C0-", lw=1.5, label="kernel density")
    det = _qoi_value(ds, "deterministic", qoi)
    if np.isfinite(det):
        ax.axvline(det, color="k", lw=2, ls="-", label=f"deterministic {det:.4g}")
    mean = _qoi_value(ds, "mean", qoi)
    if np.isfinite(mean):
        ax.axvline(mean, color="C3", lw=1.5, ls="--", label=f"mean {mean:.4g}")
    if "quantile_value" in ds and qoi in ds["qoi"].values:
        for p, v in zip(ds["quantile"].values, ds["quantile_value"].sel(qoi=qoi).values):
            ax.axvline(v, color="C2", lw=1, ls=":")
            ax.annotate(f"{100 * p:g} %", (v, 0), xytext=(2, 4), textcoords="offset points",
                        fontsize=8, color="C2")
    ax.set_xlabel(_label(ds, qoi))
    ax.set_ylabel("probability density")
    ax.set_title(f"Distribution of {qoi}")
    ax.legend(fontsize=8)
    return _finish(fig, path)


def plot_sobol(ds: xr.Dataset, qoi: str, path=None):
    """Bars of first and total Sobol indices of ``qoi`` per parameter, with intervals."""
    plt = _plt(path)
    names = [str(p) for p in ds["parameter"].values]
    s1 = ds["sensitivity_first"].sel(qoi=qoi).values
    st = ds["sensitivity_total"].sel(qoi=qoi).values
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(max(4.8, 1.1 * len(names) + 2), 4.0),
                           constrained_layout=True)
    for k, (vals, stem, label) in enumerate(((s1, "first", "first order S_i"),
                                             (st, "total", "total S_Ti"))):
        err = None
        lo, hi = f"sensitivity_{stem}_ci_low", f"sensitivity_{stem}_ci_high"
        if lo in ds and hi in ds:
            low, high = ds[lo].sel(qoi=qoi).values, ds[hi].sel(qoi=qoi).values
            if np.all(np.isfinite(low)) and np.all(np.isfinite(high)):
                err = np.vstack([np.clip(vals - low, 0, None), np.clip(high - vals, 0, None)])
        ax.bar(x + (k - 0.5) * 0.38, vals, width=0.38, yerr=err, capsize=3, label=label,
               color=f"C{k}")
    ax.set_xticks(x, names, rotation=30 if len(names) > 5 else 0)
    ax.set_ylim(0, max(1.0, float(np.nanmax(st)) * 1.1 if np.any(np.isfinite(st)) else 1.0))
    ax.set_ylabel("Sobol index")
    method = ds.attrs.get("sensitivity_method", "")
    ax.set_title(f"Sensitivity of {qoi} ({method})")
    ax.legend(fontsize=8)
    return _finish(fig, path)


def plot_convergence(ds: xr.Dataset, qoi: str, path=None):
    """Running mean (+- 95 % half-width) and running std of ``qoi`` against the number of runs."""
    plt = _plt(path)
    n = ds["n_runs"].values
    m = ds["convergence_mean"].sel(qoi=qoi).values
    h = ds["convergence_mean_halfwidth"].sel(qoi=qoi).values
    s = ds["convergence_std"].sel(qoi=qoi).values
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    axes[0].fill_between(n, m - h, m + h, alpha=0.3, color="C0", label="95 % interval")
    axes[0].plot(n, m, "C0o-", ms=3, label="mean of first N runs")
    axes[1].plot(n, s, "C1o-", ms=3, label="std of first N runs")
    for ax, what in zip(axes, ("mean", "standard deviation")):
        ax.set_xscale("log")
        ax.set_xlabel("number of model runs N")
        ax.set_ylabel(f"{what} of {_label(ds, qoi)}")
        ax.legend(fontsize=8)
    fig.suptitle(f"Convergence of the estimates of {qoi}")
    return _finish(fig, path)


def plot_sobol_convergence(ds: xr.Dataset, qoi: str, path=None):
    """PCE total (solid) and first (dashed) Sobol indices of ``qoi`` against the runs used."""
    plt = _plt(path)
    n = ds["n_runs"].values
    fig, ax = plt.subplots(figsize=(6.4, 4.0), constrained_layout=True)
    for k, p in enumerate(ds["parameter"].values):
        st = ds["convergence_sensitivity_total"].sel(qoi=qoi, parameter=p).values
        s1 = ds["convergence_sensitivity_first"].sel(qoi=qoi, parameter=p).values
        ax.plot(n, st, f"C{k}o-", ms=3, label=f"{p} total")
        ax.plot(n, s1, f"C{k}--", lw=1)
    ax.set_xscale("log")
    ax.set(xlabel="number of model runs N", ylabel="Sobol index (dashed: first order)",
           title=f"Sobol indices of {qoi} against N (PCE refits)")
    ax.legend(fontsize=8)
    return _finish(fig, path)


# ---------------------------------------------------------------------------------------------
# report
# ---------------------------------------------------------------------------------------------
_STATUS = {0: "ok", 1: "not converged", 2: "contact", 3: "timeout", 4: "other error"}


def _fmt(v) -> str:
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    if not np.isfinite(f):
        return "n/a" if np.isnan(f) else str(f)
    return f"{f:.4g}"


def _parameter_rows(ds: xr.Dataset) -> list[list[str]]:
    import tomllib

    try:
        tables = tomllib.loads(ds.attrs.get("config_text", "")).get("parameters", {})
    except (tomllib.TOMLDecodeError, AttributeError):
        tables = {}
    rows = []
    for name in ds.data_vars:
        if not str(name).startswith("input_"):
            continue
        p = str(name)[len("input_"):]
        t = dict(tables.get(p, {}))
        dist = t.pop("distribution", "?")
        t.pop("units", None)
        path = "inert: not passed to the model" if t.pop("inert", False) else t.pop("path", p)
        settings = ", ".join(f"{k} = {_fmt(v)}" for k, v in t.items())
        v = ds[name].values
        rows.append([p, path, f"{dist} ({settings})", ds[name].attrs.get("units", "1"),
                     f"{_fmt(v.min())} .. {_fmt(v.max())}"])
    return rows


def _interval_note(a) -> str:
    """What the Sobol-index intervals of the report are, and how far to trust them."""
    kind = a.get("sensitivity_interval", "")
    if kind == "bootstrap":
        return ("The intervals are SALib's bootstrap intervals, which resample the design "
                "points as if they were independent: on a scrambled Sobol' (quasi-MC) design "
                "the actual error is far smaller, and these intervals are 10-100x too wide "
                "(issue 12: largest |error| / half-width 0.064 over 12 Sobol' G indices). Read "
                "them as conservative bounds; for intervals that reflect the quasi-MC error "
                "set `[design] replicates = 8` (independent scramblings).")
    if kind == "replicates":
        return (f"The index is the mean over {a.get('design_replicates', '?')} independent "
                "scramblings of the Sobol' design and the interval the Student-t interval of "
                "that mean (randomised quasi-MC): it covers the actual error at about its "
                "nominal level (measured 95 % at 95 % on Ishigami, N = 128, R = 8).")
    return ("Intervals are n/a for indices computed from PCE coefficients; the PCE's "
            "leave-one-out error above measures their quality (below 1e-2 is good).")


def _campaign_description(ds: xr.Dataset) -> list[str]:
    """Paragraphs of the config's ``[campaign].description`` (blank-line separated)."""
    import tomllib

    try:
        text = tomllib.loads(ds.attrs.get("config_text", "")).get("campaign", {}).get(
            "description", "")
    except (tomllib.TOMLDecodeError, AttributeError):
        return []
    if not isinstance(text, str):
        return []
    return [p.strip() for p in text.strip().split("\n\n") if p.strip()]


#: total Sobol index from which an input "matters" for a QoI, and below which it does not
_MATTERS, _NEGLIGIBLE = 0.05, 0.005


def _what_matters(ds: xr.Dataset) -> list[tuple]:
    """"Which inputs matter" blocks: total Sobol indices per input and QoI, and one sentence
    per input (matters: S_T >= 0.05; a little: 0.005-0.05; not: < 0.005)."""
    if "sensitivity_total" not in ds or "qoi" not in ds.coords:
        return []
    st = ds["sensitivity_total"]
    qois = [str(q) for q in ds["qoi"].values
            if np.any(np.isfinite(st.sel(qoi=q).values))]
    if not qois:
        return []
    names = [str(p) for p in ds["parameter"].values]
    rows, sentences = [], []
    for k, p in enumerate(names):
        vals = {q: float(st.sel(qoi=q).values[k]) for q in qois}
        rows.append([p] + [_fmt(vals[q]) for q in qois])
        big = [f"{q} ({_fmt(v)})" for q, v in vals.items() if v >= _MATTERS]
        small = [f"{q} ({_fmt(v)})" for q, v in vals.items() if _NEGLIGIBLE <= v < _MATTERS]
        none = [q for q, v in vals.items() if np.isfinite(v) and v < _NEGLIGIBLE]
        parts = []
        if big:
            parts.append("matters for " + ", ".join(big))
        if small:
            parts.append("changes " + ", ".join(small) + " a little")
        if none:
            parts.append(f"does not matter for {', '.join(none)} (total index < "
                         f"{_NEGLIGIBLE:g})")
        sentences.append(f"`{p}` " + "; ".join(parts) + ".")
    out = [("h2", "Which inputs matter"),
           ("p", "Total Sobol indices (share of each QoI's variance an input causes, "
                 "interactions included). An input matters for a QoI from "
                 f"{_MATTERS:g}; below {_NEGLIGIBLE:g} it can be fixed at its nominal value "
                 "for that QoI. Why, in physical terms: see \"About this campaign\" above "
                 "when the config describes it."),
           ("table", (["parameter"] + qois, rows))]
    out += [("p", t) for t in sentences]
    return out


def _blocks(ds: xr.Dataset, figdir, figprefix: str) -> list[tuple]:
    """The report as (kind, content) blocks: h1/h2/p/table/img/code."""
    figdir = Path(figdir)
    figdir.mkdir(parents=True, exist_ok=True)
    a = ds.attrs
    n = ds.sizes["sample"]
    status = ds["status"].values
    qois = [str(q) for q in ds["qoi"].values] if "qoi" in ds.coords else []
    b: list[tuple] = [("h1", f"Uncertainty report: {a.get('campaign_name', 'campaign')}")]
    b.append(("p", f"Model `{a.get('model_name', '?')}`, {n} model runs from a "
                   f"`{a.get('design_method', '?')}` design, seed entropy "
                   f"{a.get('seed_entropy', '?')}. Created {a.get('created_utc', '?')} with "
                   f"uqrotor {a.get('uqrotor_version', '?')} (git {a.get('git_commit', '?')})."))
    b.append(("p", "How to read this report: each uncertain input was drawn from the "
                   "distribution listed below and the model was run once per sample. For each "
                   "quantity of interest (QoI) the table gives the value at the nominal inputs "
                   "(deterministic), the mean, standard deviation and quantiles over the "
                   "successful runs. The figures show the spread (histogram; the black line is "
                   "the deterministic value), whether the estimates have settled (convergence "
                   "against the number of runs N: a flat curve inside a narrow band means "
                   "enough runs), and which inputs drive the spread (Sobol indices: the first-"
                   "order index is the share of the variance an input causes alone, the total "
                   "index includes its interactions; indices near 0 mean the input can be "
                   "fixed)."))
    about = _campaign_description(ds)
    if about:
        b.append(("h2", "About this campaign"))
        b += [("p", par) for par in about]
    b.append(("h2", "Uncertain inputs"))
    b.append(("table", (["parameter", "config path", "distribution", "units",
                         "sampled range"], _parameter_rows(ds))))
    b.append(("h2", "Run status"))
    rows = []
    for code, label in _STATUS.items():
        k = int(np.sum(status == code))
        if k:
            msgs = [str(m) for m in ds["message"].values[status == code]][:2]
            rows.append([str(code), label, str(k), f"{100 * k / n:.1f} %",
                         " / ".join(msgs) if code else ""])
    b.append(("table", (["status", "meaning", "runs", "share", "example messages"], rows)))
    if np.any(status != 0):
        b.append(("p", "Failed runs are excluded from every statistic below; if failures "
                       "cluster in one region of the inputs, the statistics are biased."))
    if qois:
        b.append(("h2", "Quantities of interest"))
        cols = ["QoI", "units", "deterministic", "mean", "std", "CoV"]
        cols += [f"q{100 * p:g} %" for p in ds["quantile"].values]
        has_pce = "pce_mean" in ds
        if has_pce:
            cols += ["PCE mean", "PCE std", "PCE LOO error"]
        rows = []
        for q in qois:
            m, s = _qoi_value(ds, "mean", q), _qoi_value(ds, "std", q)
            row = [q, str(ds[q].attrs.get("units", "1")), _fmt(_qoi_value(ds, "deterministic",
                                                                          q)),
                   _fmt(m), _fmt(s), _fmt(s / abs(m)) if m else "n/a"]
            row += [_fmt(v) for v in ds["quantile_value"].sel(qoi=q).values]
            if has_pce:
                row += [_fmt(_qoi_value(ds, k, q)) for k in ("pce_mean", "pce_std",
                                                             "pce_loo_error")]
            rows.append(row)
        b.append(("table", (cols, rows)))
    b += _what_matters(ds)
    for q in qois:
        if not np.any(np.isfinite(ds[q].values)):
            continue
        b.append(("h2", f"{q}: {ds[q].attrs.get('long_name', q)}"))
        f1 = figdir / f"{figprefix}{q}_distribution.png"
        plot_distribution(ds, q, f1)
        b.append(("img", (f"distribution of {q}", f1)))
        f2 = figdir / f"{figprefix}{q}_convergence.png"
        plot_convergence(ds, q, f2)
        b.append(("img", (f"convergence of {q}", f2)))
        if "sensitivity_first" in ds and np.any(np.isfinite(
                ds["sensitivity_first"].sel(qoi=q).values)):
            names = [str(p) for p in ds["parameter"].values]
            s1 = ds["sensitivity_first"].sel(qoi=q).values
            st = ds["sensitivity_total"].sel(qoi=q).values
            rows = []
            has_ci = "sensitivity_first_ci_low" in ds and np.any(np.isfinite(
                ds["sensitivity_first_ci_low"].sel(qoi=q).values))
            for k, p in enumerate(names):
                row = [p, _fmt(s1[k]), _fmt(st[k])]
                if has_ci:
                    lo1 = ds["sensitivity_first_ci_low"].sel(qoi=q).values[k]
                    hi1 = ds["sensitivity_first_ci_high"].sel(qoi=q).values[k]
                    lot = ds["sensitivity_total_ci_low"].sel(qoi=q).values[k]
                    hit = ds["sensitivity_total_ci_high"].sel(qoi=q).values[k]
                    row += [f"{_fmt(lo1)} .. {_fmt(hi1)}", f"{_fmt(lot)} .. {_fmt(hit)}"]
                rows.append(row)
            head = ["parameter", "first S_i", "total S_Ti"]
            if has_ci:
                head += ["S_i interval", "S_Ti interval"]
            top = names[int(np.nanargmax(st))]
            b.append(("p", f"Sensitivity ({a.get('sensitivity_method', '?')}): `{top}` "
                           f"drives most of the variance of {q} (total index "
                           f"{_fmt(np.nanmax(st))}). " + _interval_note(a)))
            b.append(("table", (head, rows)))
            if "[correlation]" in a.get("config_text", ""):
                b.append(("p", "The inputs are correlated (Gaussian copula): these indices "
                               "refer to the decorrelated (Rosenblatt-transformed) inputs in "
                               "declaration order, so the first parameter also carries the "
                               "share it has in common with the later ones."))
            f3 = figdir / f"{figprefix}{q}_sobol.png"
            plot_sobol(ds, q, f3)
            b.append(("img", (f"Sobol indices of {q}", f3)))
            if "convergence_sensitivity_total" in ds and np.any(np.isfinite(
                    ds["convergence_sensitivity_total"].sel(qoi=q).values)):
                f4 = figdir / f"{figprefix}{q}_sobol_convergence.png"
                plot_sobol_convergence(ds, q, f4)
                b.append(("img", (f"Sobol indices of {q} against N", f4)))
        import matplotlib.pyplot as plt

        plt.close("all")
    b.append(("h2", "Configuration as run"))
    b.append(("code", a.get("config_text", "")))
    return b


def _markdown(blocks, base) -> str:
    import os

    out = []
    for kind, c in blocks:
        if kind == "h1":
            out.append(f"# {c}\n")
        elif kind == "h2":
            out.append(f"## {c}\n")
        elif kind == "p":
            out.append(f"{c}\n")
        elif kind == "table":
            head, rows = c
            out.append("| " + " | ".join(head) + " |")
            out.append("|" + "---|" * len(head))
            out += ["| " + " | ".join(r) + " |" for r in rows]
            out.append("")
        elif kind == "img":
            alt, path = c
            out.append(f"![{alt}]({os.path.relpath(path, base)})\n")
        elif kind == "code":
            out.append("```toml\n" + c.rstrip() + "\n```\n")
    return "\n".join(out)


def _html(blocks, base) -> str:
    import html
    import os

    out = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>uqrotor report</title>",
           "<style>body{font-family:sans-serif;max-width:60em;margin:auto}"
           "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:2px 6px}"
           "img{max-width:100%}</style></head><body>"]
    for kind, c in blocks:
        if kind in ("h1", "h2"):
            out.append(f"<{kind}>{html.escape(c)}</{kind}>")
        elif kind == "p":
            out.append(f"<p>{html.escape(c).replace('`', '')}</p>")
        elif kind == "table":
            head, rows = c
            out.append("<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head)
                       + "</tr>")
            out += ["<tr>" + "".join(f"<td>{html.escape(v)}</td>" for v in r) + "</tr>"
                    for r in rows]
            out.append("</table>")
        elif kind == "img":
            alt, path = c
            out.append(f"<p><img alt='{html.escape(alt)}' "
                       f"src='{html.escape(os.path.relpath(path, base))}'></p>")
        elif kind == "code":
            out.append(f"<pre>{html.escape(c)}</pre>")
    out.append("</body></html>")
    return "\n".join(out)


def write_campaign_report(ds: xr.Dataset, path) -> Path:
    """Write a markdown (``.md``) or HTML (``.html``) report of a campaign dataset.

    Figures (PNG) go to ``<report stem>_figures/`` next to the report and are linked with
    relative paths, so the folder can be moved as a whole.

    Parameters
    ----------
    ds : xarray.Dataset
        A ``campaign/1`` dataset with statistics (:func:`uqrotor.campaign.run_campaign`).
    path : path-like
        Report file; the extension chooses the format.

    Returns
    -------
    pathlib.Path
        The report file.
    """
    from uqrotor.errors import InvalidInputError

    path = Path(path)
    if path.suffix not in (".md", ".html"):
        raise InvalidInputError(f"report path must end in .md or .html, got {str(path)!r}")
    figdir = path.with_name(path.stem + "_figures")
    blocks = _blocks(ds, figdir, "")
    text = (_markdown if path.suffix == ".md" else _html)(blocks, path.parent)
    path.write_text(text, encoding="utf-8")
    return path


def plot_ensemble_comparison(a: np.ndarray, b: np.ndarray, path=None, *, labels=("A", "B"),
                             xlabel: str = "", title: str = ""):
    """Overlaid histograms and empirical CDFs of two ensembles of one QoI."""
    plt = _plt(path)
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    bins = np.histogram_bin_edges(np.concatenate([a, b]), bins="auto")
    for k, (v, lab) in enumerate(zip((a, b), labels)):
        axes[0].hist(v, bins=bins, density=True, alpha=0.45, color=f"C{k}",
                     label=f"{lab} (n={v.size})")
        axes[0].axvline(np.median(v), color=f"C{k}", ls="--", lw=1.2)
        axes[1].step(np.sort(v), np.arange(1, v.size + 1) / v.size, where="post",
                     color=f"C{k}", label=lab)
    axes[0].set(xlabel=xlabel, ylabel="probability density")
    axes[1].set(xlabel=xlabel, ylabel="cumulative probability")
    for ax in axes:
        ax.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    return _finish(fig, path)
