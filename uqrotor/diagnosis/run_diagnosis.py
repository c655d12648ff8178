"""``diagnose_runs``: a rig file and its run files in, a :class:`RunDiagnosis` out.

Reads and checks the inputs before any work (the rig TOML, the runs through
:func:`uqrotor.diagnosis.measurement.load_runs`, the output path of the extended rig),
instantiates the cause library for the rig (:func:`uqrotor.diagnosis.causes.causes_for`),
builds the forward model (:class:`uqrotor.diagnosis.evidence.RigEvidenceModel`) and the
likelihood, runs :func:`uqrotor.diagnosis.verdict.diagnose_likelihood` and writes the
extended rig (:mod:`uqrotor.diagnosis.extend`).
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path

from uqrotor.diagnosis.inference import (
    MODEL_AMPLITUDE_SD,
    MODEL_SPEED_SD,
    SPEED_SHIFT,
    RunLikelihood,
)
from uqrotor.diagnosis.nuisance import UnbalanceRange
from uqrotor.diagnosis.tolerance import Tolerance
from uqrotor.diagnosis.verdict import SIGNIFICANCE, RunDiagnosis, diagnose_likelihood
from uqrotor.errors import ConfigError, InvalidInputError
from uqrotor.validation import check_choice, check_int, check_range

__all__ = ["diagnose_runs", "check_output_path"]


def _read_rig(rig_file) -> tuple[dict, str, str]:
    path = Path(rig_file)
    if not path.is_file():
        raise ConfigError("rig file does not exist", file=str(path))
    try:
        text = path.read_text(encoding="utf-8")
        doc = tomllib.loads(text)
    except UnicodeDecodeError:
        raise ConfigError("is not a UTF-8 text file (a rig TOML is expected)",
                          file=str(path)) from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"is not valid TOML: {exc}", file=str(path)) from None
    return doc, text, str(path)


def _load(runs) -> tuple[list, list[str]]:
    import xarray as xr

    items = list(runs)
    if not items:
        raise InvalidInputError("runs must name at least one run file or dataset, got none")
    files = [str(r) if not isinstance(r, xr.Dataset) else str(r.attrs.get("file", ""))
             for r in items]
    try:
        from uqrotor.diagnosis.measurement import load_runs
    except ImportError:   # pragma: no cover - the loader lands with the measurement module
        if not all(isinstance(r, xr.Dataset) for r in items):
            raise InvalidInputError("loading run files needs uqrotor.diagnosis.measurement; "
                                    "pass measurement/2 datasets") from None
        return items, files
    return load_runs(items), files


def _probes(runs) -> list[dict]:
    from uqrotor.diagnosis.causes import probe_spec

    seen, out = set(), []
    for run in runs:
        for name, z, a, h in zip(run["probe"].values, run["probe_position"].values,
                                 run["probe_angle"].values, run["probe_housing"].values,
                                 strict=True):
            if str(name) not in seen:
                seen.add(str(name))
                out.append(probe_spec(str(name), float(z), float(a), str(h)))
    return out


def _select_causes(all_causes, names) -> list:
    if names is None:
        return [c for c in all_causes if c.default]
    chosen = []
    allowed = sorted({c.name for c in all_causes} | {c.kind for c in all_causes})
    for n in names:
        match = [c for c in all_causes if c.name == n or c.kind == n]
        if not match:
            raise InvalidInputError(f"cause must be one of {allowed}, got {n!r}")
        chosen += [c for c in match if c not in chosen]
    return chosen


def _rig_tolerances(document: dict, file: str, probes: list[dict]
                    ) -> tuple[list[Tolerance], UnbalanceRange | None]:
    """The rig's ``[tolerances]`` (:mod:`uqrotor.physics.rotor.tolerances`) as tolerances on
    the forward model's parameters, and the stated residual-unbalance range (a nuisance
    prior, not propagated)."""
    if "tolerances" not in document:
        return [], None
    import math

    from uqrotor.physics.rotor.rig import parse_rig
    from uqrotor.physics.rotor.tolerances import expand_tolerances

    rig = parse_rig(document, file=file)
    bearings = document.get("bearings", [])
    names = [str(t.get("name", f"bearing{i}")) for i, t in enumerate(bearings)]
    clear = {n: float(t["radial_clearance"]) for n, t in zip(names, bearings, strict=True)}
    visc = [float(t["viscosity"]) for t in bearings if "viscosity" in t]
    offsets = {n: tuple(float(v) for v in t.get("offset", (0.0, 0.0)))
               for n, t in zip(names, bearings, strict=True)}
    u = [float(t.get("mass_radius", 0.0)) for t in document.get("unbalances", [])]
    spec_keys = {s.quantity for s in rig.tolerances}
    if "viscosity" in spec_keys and not visc:
        raise ConfigError("a viscosity tolerance needs a constant 'viscosity' in the bearings",
                          file=file, key="tolerances.viscosity")
    expanded = expand_tolerances(rig.tolerances, clearances=clear,
                                 viscosity=visc[0] if visc else math.nan, offsets=offsets,
                                 probes=[p["name"] for p in probes],
                                 unbalance_mass_radius=max(u) if u else math.nan)
    out, mag, ang = [], None, None
    for t in expanded:
        if t.parameter == "unbalance_mass_radius":
            mag = t
        elif t.parameter == "unbalance_phase":
            ang = t
        else:
            out.append(Tolerance(t.parameter, t.nominal, t.width, t.distribution, t.units))
    rng = None
    if mag is not None or ang is not None:
        default = UnbalanceRange()
        u_max = max(u) if u else math.nan
        rel = (mag.width / u_max if mag is not None and u_max > 0 else default.magnitude)
        rng = UnbalanceRange(
            magnitude=rel, angle=ang.width if ang is not None else default.angle,
            magnitude_distribution=mag.distribution if mag is not None else "uniform",
            angle_distribution=ang.distribution if ang is not None else "uniform")
    return out, rng


def _fit_run_index(fit_run, names: list[str]) -> int | None:
    if fit_run is None:
        return None
    if isinstance(fit_run, int) and not isinstance(fit_run, bool):
        if 0 <= fit_run < len(names):
            return fit_run
        raise InvalidInputError(f"fit_run must be a run name {names} or an index 0.."
                                f"{len(names) - 1}, got {fit_run}")
    if str(fit_run) in names:
        return names.index(str(fit_run))
    raise InvalidInputError(f"fit_run must be one of the runs {names}, got {fit_run!r}")


def diagnose_runs(rig_file, runs, *, causes=None, fit_run=None, holdout: float = 0.5,
                  bearing_model: str | None = None, linear_method: str = "tabulated",
                  slow_roll: str = "estimate", unbalance_range: UnbalanceRange | None = None,
                  tolerances=None, workers: int = 1, significance: float = SIGNIFICANCE,
                  extended_rig=None, model=None, use_above_onset: bool = False,
                  model_speed_sd: float = MODEL_SPEED_SD, shifted_model=None,
                  model_amplitude_sd: float = MODEL_AMPLITUDE_SD) -> RunDiagnosis:
    """Diagnose a rig from its runs: every candidate cause fitted, selected on a second run,
    the verdict, and the extended rig written out.

    Parameters
    ----------
    rig_file : path-like
        The nominal rig TOML (docs/design/rotor_model.md; ``[tolerances]`` optional).
    runs : sequence of path-like or xarray.Dataset
        ``measurement/2`` run files (``RUN.nc`` or a CSV + TOML import) or datasets.
    causes : sequence of str, optional
        Cause names or kinds (``probe_angle`` = every ``probe_angle[p]``); default the
        default library (:func:`uqrotor.diagnosis.causes.causes_for`).
    fit_run : str or int, optional
        The run fitted first (name or index; default the first); the others are predicted.
    holdout : float
        One run: fraction of its speeds held out for the gain, in [0, 0.8].
    bearing_model : str, optional
        Override every bearing's film model ("short", "finite", "table").
    linear_method : str
        Forward model's bearing coefficients: "tabulated" (fast) or "full".
    slow_roll : {"estimate", "fit"}
        Slow roll estimated from each run's slow-roll speeds (its error a common
        covariance) or fitted.
    unbalance_range : UnbalanceRange, optional
        Stated range of the residual unbalance about the rig's ``[[unbalances]]`` (default
        +-50 % and +-30 deg when the rig's tolerances do not state it).
    tolerances : sequence of Tolerance, optional
        Override the rig's ``[tolerances]``.
    workers : int
        Candidate fits in parallel (joblib processes); the result does not depend on it.
    significance : float
        delta BIC a candidate needs (default 10).
    extended_rig : path-like, optional
        Write the rig extended by the found cause there (verdict ``cause`` only).
    model : object, optional
        A forward model to use instead of :class:`uqrotor.diagnosis.evidence.
        RigEvidenceModel` (tests, studies).
    use_above_onset : bool
        Keep 1X / dc readings above a measured onset.
    model_speed_sd : float
        Relative standard deviation of the model's speed scale (default 0.5 %: its
        natural frequencies and onset are known only that well; 0 switches the nuisance
        off). A second forward model at the runs' speeds x (1 + 0.2 %) gives its column.
    shifted_model : object, optional
        That second model, for a given ``model``.
    model_amplitude_sd : float
        Relative accuracy of the model's 1X readings (default 0.5 %; 0: off), added to
        each reading's noise: a model-form error of that size is not a finding.

    Returns
    -------
    RunDiagnosis
    """
    check_choice("slow_roll", slow_roll, ("estimate", "fit"))
    check_choice("linear_method", linear_method, ("tabulated", "full"))
    holdout = check_range("holdout", holdout, 0.0, 0.8)
    workers = check_int("workers", workers, minimum=1)
    model_speed_sd = check_range("model_speed_sd", model_speed_sd, 0.0, 0.2)
    model_amplitude_sd = check_range("model_amplitude_sd", model_amplitude_sd, 0.0, 0.5)
    doc, text, file = _read_rig(rig_file)
    datasets, files = _load(runs)
    names = [str(r.attrs.get("run", f"run{i}")) for i, r in enumerate(datasets)]
    f_idx = _fit_run_index(fit_run, names)
    if extended_rig is not None:
        check_output_path(Path(extended_rig), "extended_rig")
    from uqrotor.diagnosis.causes import causes_for

    probes = _probes(datasets)
    library = causes_for(doc, file=file, probes=probes, bearing_model=bearing_model)
    chosen = _select_causes(library, causes)
    tol, stated_range = _rig_tolerances(doc, file, probes)
    if tolerances is not None:
        tol = list(tolerances)
    if unbalance_range is None:
        unbalance_range = stated_range
    shifted = None
    if model is None:
        from uqrotor.diagnosis.evidence import RigEvidenceModel

        model = RigEvidenceModel(doc, file, datasets, bearing_model=bearing_model,
                                 linear_method=linear_method)
        if model_speed_sd:
            shifted = RigEvidenceModel(doc, file, [_speed_shifted(d) for d in datasets],
                                       bearing_model=bearing_model,
                                       linear_method=linear_method,
                                       seal_reference_speed=model.seal_reference_speed)
    elif model_speed_sd:
        shifted = shifted_model
        if shifted is None:
            raise InvalidInputError("a given forward model needs shifted_model (the same "
                                    "model at the runs' speeds x (1 + SPEED_SHIFT)) when "
                                    "model_speed_sd > 0; or pass model_speed_sd=0")
    # sensing-angle tolerances are linear nuisances (a projection); the others are fitted
    angles = {t.name[len("angle_offset["):-1]: t.std for t in tol
              if t.name.startswith("angle_offset[")}
    nonlinear = [t for t in tol if not t.name.startswith("angle_offset[")]
    lik = RunLikelihood(model, datasets, doc, slow_roll=slow_roll,
                        unbalance_range=unbalance_range, use_above_onset=use_above_onset,
                        angle_tolerances=angles, model_speed_sd=model_speed_sd or None,
                        shifted_model=shifted,
                        model_amplitude_sd=model_amplitude_sd or None)
    result = diagnose_likelihood(lik, chosen, tolerances=nonlinear, fit_run=f_idx,
                                 holdout=holdout, workers=workers, significance=significance,
                                 angle_tolerances=[t for t in tol
                                                   if t.name.startswith("angle_offset[")])
    result.rig_file, result.run_files = file, files
    result.notes = [*(n for c in library for n in getattr(c, "notes", ())
                      if c in chosen), *result.notes]
    if extended_rig is not None and result.verdict == "cause":
        result.extended_rig = str(_write_extended(doc, file, result, Path(extended_rig),
                                                  probes, getattr(model, "facts", None)))
    elif extended_rig is not None:
        result.notes.append(f"no extended rig written: the verdict is {result.verdict!r}")
    return result


def _speed_shifted(ds):
    """The run with its speeds times ``1 + SPEED_SHIFT`` (for the speed-scale column)."""
    f = 1.0 + SPEED_SHIFT
    out = ds.assign_coords(speed=ds["speed"] * f)
    if "speed_rpm" in out.coords:
        out = out.assign_coords(speed_rpm=out["speed_rpm"] * f)
    return out


def check_output_path(path: Path, what: str) -> None:
    """Fail before any work when ``path`` cannot be written."""
    if path.exists() and path.is_dir():
        raise InvalidInputError(f"{what} must be a file path, got the folder {path}")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InvalidInputError(f"{what} folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise InvalidInputError(f"{what} folder {parent} is not writable")


def _write_extended(doc: dict, file: str, result: RunDiagnosis, path: Path, probes,
                    facts=None) -> Path:
    """The nominal rig plus the found cause as ordinary rig keys (the cause library's
    :func:`~uqrotor.diagnosis.causes.apply_parameters`, written by ``extend.py``)."""
    best = result.best
    params = best.model_params if best is not None else {}
    from uqrotor.diagnosis import extend

    note = "runs " + ", ".join(result.run_names)
    return Path(extend.write_extended_rig(path, doc, params, cause=best.name if best else None,
                                          file=file, probes=probes, note=note,
                                          facts=facts))
