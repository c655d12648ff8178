"""Rig runs: a rig file -> transient runs, the linear threshold and onset summaries (the glue
the CLI, the studies and the campaign models share).

=============================  ===============================================================
name                           job
=============================  ===============================================================
``with_bearing_model``         the same rig with every bearing's film model replaced
``rig_transient_model``        :class:`~uqrotor.solvers.transient.TransientModel` of a rig,
                               unbalances optionally turned into k-1 random loads
``default_time_step``          a stable fixed step for RK4 / HHT on the rig's FE model
``simulate_rig``               constant speed or run-up/run-down in segments (progress
                               callback), one ``transient/1`` dataset
``linear_threshold``           the stability threshold over a speed grid (None on failure)
``onset_summary``              onset speed / classification of a run-up dataset
``rigid_support_frequency``    first natural frequency with the journals pinned (whip lock)
=============================  ===============================================================

Speeds are rad/s inside; names ending in ``_rpm`` are rpm. See docs/design/transient.md for
the integrator and docs/design/rotor_model.md for the rig schema.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from uqrotor.errors import ConfigError, ContactError, ConvergenceError, InvalidInputError
from uqrotor.physics.loads import K1RandomLoad, RotatingLoad, SpeedProfile
from uqrotor.physics.rotor.rig import BEARING_MODELS, Rig, parse_rig
from uqrotor.validation import check_choice, check_int, check_positive

__all__ = ["with_bearing_model", "rig_transient_model", "default_time_step", "simulate_rig",
           "onset_summary", "linear_threshold", "rigid_support_frequency", "SimulationOutcome"]

_RPM = 2.0 * math.pi / 60.0
_REPO = Path(__file__).resolve().parents[1]
_DEFAULT_RIG = "data/rigs/pietkiewicz2017_jeffcott.toml"


# --------------------------------------------------------------------------------------------
# rig helpers
# --------------------------------------------------------------------------------------------
def with_bearing_model(rig: Rig, model: str | None) -> Rig:
    """The rig re-parsed with ``model`` (``"short"`` | ``"finite"`` | ``"table"``) for every
    bearing (``"table"`` keeps each bearing's grid: the table reproduces that grid's film).

    ``None`` returns ``rig`` unchanged. Needs the rig's ``config_text`` (a rig from
    :func:`~uqrotor.physics.rotor.rig.load_rig` has it).
    """
    if model is None:
        return rig
    check_choice("bearing model", model, BEARING_MODELS)
    if not rig.config_text:
        raise InvalidInputError("rig must carry its config_text to change the bearing model, "
                                "got an empty one")
    data = tomllib.loads(rig.config_text)
    for b in data.get("bearings", []):
        b["model"] = model
        if model == "short":
            b.pop("grid", None)
    return parse_rig(data, file=rig.file, config_text=rig.config_text)


def rig_transient_model(rig: Rig, *, k1: bool = False, k1_percent: float = 20.0,
                        k1_interval: float | None = None):
    """Transient model of a rig; with ``k1`` its unbalances become k-1 random loads.

    The k-1 load (paper 004 sec. 4) randomises the magnitude of each unbalance force
    ``m e omega^2`` by ``+-U[0, k1_percent] %`` per update (``k1_interval`` s, default every
    step); the deterministic unbalances are then removed so the force is not counted twice.

    Raises
    ------
    InvalidInputError
        ``k1`` with a rig that has no ``[[unbalances]]``.
    """
    from uqrotor.solvers.transient import TransientModel

    model = TransientModel.from_system(rig.system)
    if not k1:
        return model
    if not model.unbalances:
        raise ConfigError("must define at least one unbalance for the k-1 random load (the "
                          "randomised transverse force is the unbalance force), got none",
                          file=rig.file, key="unbalances")
    loads = [K1RandomLoad(RotatingLoad(u.dof_x, u.dof_y, 0.0, u.moment, u.phase),
                          max_percent=k1_percent, update_interval=k1_interval)
             for u in model.unbalances]
    # a residual bow's rotating loads (already in the model) stay deterministic
    return model.with_loads(unbalances=[], rotating_loads=[*model.rotating_loads, *loads])


def default_time_step(model, max_speed: float, integrator: str = "rk4") -> float:
    """Fixed step, s. RK4: ``min(T_rev / 100, 1.5 / rho)`` with ``rho`` the spectral radius
    of the structural first-order matrix ``[[0, I], [-M^-1 K, -M^-1 (C + Omega G)]]`` at
    ``max_speed`` (explicit stability: ``|lambda| dt < 2.8`` on both axes, the margin covers
    the film modes; stiffness-proportional damping ``beta K`` puts ``beta omega_max^2`` on
    the real axis). HHT: ``T_rev / 100`` capped at 1e-4 s (implicit, accuracy-limited)."""
    w = max(float(max_speed), 1.0)
    dt = min(2.0 * math.pi / w / 100.0, 1e-4)
    if integrator == "rk4":
        n = model.n_dof
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -model.mass_inverse @ model.stiffness
        a[n:, n:] = -model.mass_inverse @ (model.damping + w * model.gyroscopic)
        rho = float(np.max(np.abs(np.linalg.eigvals(a))))
        if rho > 0.0:
            dt = min(dt, 1.5 / rho)
    return dt


@dataclass
class SimulationOutcome:
    """A rig run: the dataset, status, and the bookkeeping a summary needs."""

    dataset: xr.Dataset
    status: int
    message: str
    n_steps: int
    time_step: float
    integrator: str
    method: str


def _concat(parts: list[xr.Dataset]) -> xr.Dataset:
    """Join segment datasets along time (dropping the repeated first row of each later
    segment) and the k-1 draws along ``k1_update``."""
    if len(parts) == 1:
        return parts[0]
    k1_vars = [v for v in parts[0].data_vars if "k1_update" in parts[0][v].dims]
    timed = []
    for i, p in enumerate(parts):
        q = p.drop_vars(k1_vars + (["k1_update"] if "k1_update" in p.coords else []))
        timed.append(q if i == 0 else q.isel(time=slice(1, None)))
    static = [v for v in timed[0].data_vars if "time" not in timed[0][v].dims]
    out = xr.concat(timed, dim="time", data_vars="minimal", coords="minimal",
                    compat="override", join="exact")
    for v in static:
        out[v] = timed[0][v]
    if k1_vars:
        k1 = xr.concat([p[k1_vars] for p in parts], dim="k1_update", data_vars="minimal",
                       coords="minimal", compat="override")
        k1 = k1.assign_coords(k1_update=np.arange(k1.sizes["k1_update"]))
        for v in k1_vars:
            out[v] = k1[v]
    out.attrs = dict(parts[0].attrs)
    return out


def simulate_rig(rig: Rig, *, speed_start: float, speed_stop: float | None = None,
                 duration: float, time_step: float | None = None, k1: bool = False,
                 k1_percent: float = 20.0, k1_interval: float | None = None,
                 seed: int | None = None, integrator: str = "rk4", hht_alpha: float = -0.05,
                 output_step: float = 1e-4, segments: int | None = None,
                 progress: Callable[[float], None] | None = None,
                 rng: np.random.Generator | None = None,
                 contact_ratio: float = 0.98) -> SimulationOutcome:
    """Nonlinear transient of a rig: constant speed or a linear ramp, from equilibrium.

    Parameters
    ----------
    rig : Rig
    speed_start : float
        Speed at t = 0, rad/s (> 0: the start is the static equilibrium at this speed).
    speed_stop : float, optional
        Speed at ``duration``, rad/s (default ``speed_start``: constant speed). Lower than
        ``speed_start`` for a run-down.
    duration : float
        Simulated time, s.
    time_step : float, optional
        Fixed step, s (default :func:`default_time_step`).
    k1, k1_percent, k1_interval
        k-1 random load (see :func:`rig_transient_model`).
    seed : int, optional
        Entropy of the root ``SeedSequence`` of the k-1 draws (default 0).
    integrator : {"rk4", "hht"}
        ``"hht"`` needs short bearings (numba path).
    hht_alpha : float
        HHT parameter in [-1/3, 0].
    output_step : float
        Approximate stored sample interval, s (rounded to a whole number of steps).
    segments : int, optional
        Number of integration segments (default: ~1 per 50 000 steps, at most 50); each
        continues from the last state, speed and shaft angle of the previous one, the k-1
        draws come from one generator in order.
    progress : callable, optional
        Called with the fraction done after every segment.
    rng : numpy.random.Generator, optional
        Generator of the k-1 draws (a campaign's per-sample generator); default
        ``default_rng(SeedSequence(seed))``.
    contact_ratio : float
        Eccentricity ratio that ends the run as contact (status 2), (0, 1].

    Returns
    -------
    SimulationOutcome
        Status 0 finished, 1/2/4 as in :func:`~uqrotor.solvers.transient.simulate_transient`
        (the run stops at the first failing segment; the dataset holds what was computed).
    """
    from uqrotor.solvers.transient import simulate_transient

    w0 = check_positive("speed_start", speed_start, "rad/s")
    w1 = w0 if speed_stop is None else check_positive("speed_stop", speed_stop, "rad/s")
    duration = check_positive("duration", duration, "s")
    model = rig_transient_model(rig, k1=k1, k1_percent=k1_percent, k1_interval=k1_interval)
    dt = (default_time_step(model, max(w0, w1), integrator) if time_step is None
          else check_positive("time_step", time_step, "s"))
    save_every = max(1, int(round(check_positive("output_step", output_step, "s") / dt)))
    n_total = int(math.ceil(duration / dt - 1e-9))
    if segments is None:
        segments = int(min(50, max(1, round(n_total / 50_000))))
    segments = check_int("segments", segments, minimum=1)
    n_total = int(math.ceil(n_total / save_every)) * save_every  # uniform output grid
    per = int(math.ceil(n_total / segments / save_every)) * save_every
    bounds = list(range(0, n_total, per)) + [n_total]
    accel = (w1 - w0) / duration
    entropy = 0 if seed is None else check_int("seed", seed, minimum=0)
    if rng is None:
        rng = np.random.default_rng(np.random.SeedSequence(entropy))
    parts, status, message, steps = [], 0, "", 0
    t0, state, angle = 0.0, "equilibrium", 0.0
    for k in range(len(bounds) - 1):
        n_k = bounds[k + 1] - bounds[k]
        ws = float(np.clip(w0 + accel * t0, min(w0, w1), max(w0, w1)))
        profile = (SpeedProfile.constant(ws, angle) if accel == 0.0 or ws == w1 else
                   SpeedProfile(ws, accel, w1, angle))
        res = simulate_transient(model, profile, n_k * dt, dt, initial_state=state, rng=rng,
                                 save_every=save_every, integrator=integrator,
                                 hht_alpha=hht_alpha if integrator == "hht" else 0.0,
                                 seed_entropy=entropy if k1 else None,
                                 contact_ratio=contact_ratio)
        ds = res.to_dataset(rig.config_text)
        ds = ds.assign_coords(time=ds["time"].values + t0)
        parts.append(ds)
        steps += res.n_steps
        status, message = res.status, res.message
        if progress is not None:
            progress(bounds[k + 1] / n_total)
        if status != 0:
            break
        t0 = bounds[k + 1] * dt
        state = (res.displacement[-1].copy(), res.velocity[-1].copy())
        angle = float(res.angle[-1])
    out = _concat(parts)
    out.attrs.update({"status": int(status), "message": message, "n_steps": int(steps),
                      "success": int(status == 0), "segments": len(parts)})
    return SimulationOutcome(out, int(status), message, int(steps), dt, res.integrator,
                             res.method)


def linear_threshold(rig: Rig, speeds, n_modes: int = 4):
    """:func:`~uqrotor.solvers.modal.stability_threshold` over ``speeds`` (rad/s), or None
    when an equilibrium or the refinement fails (the failure is not hidden: the caller
    reports the missing threshold)."""
    from uqrotor.solvers.modal import stability_threshold

    try:
        return stability_threshold(rig.system, np.asarray(speeds, dtype=float), n_modes,
                                   config_text=rig.config_text)
    except (ConvergenceError, ContactError):
        return None


def onset_summary(ds: xr.Dataset, location=None, natural_frequency: float | None = None,
                  window_duration: float | None = None) -> tuple[dict, Any]:
    """``onset_speed_rpm``, ``classification`` (whirl / whip / none), whirl and whip onsets,
    the sub-synchronous frequency ratio at the onset and ``instability_end_speed_rpm`` (mean
    speed of the last window of the first unstable run: on a run-down, where the
    sub-synchronous motion dies out), from a ``transient/1`` run; and the
    :class:`~uqrotor.analysis.onset.InstabilityOnset` itself."""
    from uqrotor.analysis.onset import detect_onset_in_dataset

    o = detect_onset_in_dataset(ds, location, natural_frequency=natural_frequency,
                                window_duration=window_duration)
    ratio, end = float("nan"), float("nan")
    if o.detected:
        i = int(np.argmin(np.abs(o.time - o.onset_time)))
        ratio = float(o.subsynchronous_ratio[i])
        j = i
        while j + 1 < o.unstable.size and o.unstable[j + 1]:
            j += 1
        end = float(o.speed[j] * 60.0 / (2.0 * math.pi))
    return {"onset_speed_rpm": float(o.onset_speed_rpm) if o.detected else float("nan"),
            "classification": o.classification if o.detected else "none",
            "whirl_onset_speed_rpm": float(o.whirl_onset_speed_rpm),
            "whip_onset_speed_rpm": float(o.whip_onset_speed_rpm),
            "subsynchronous_ratio_at_onset": ratio,
            "instability_end_speed_rpm": end}, o


def rigid_support_frequency(rig: Rig) -> float:
    """First natural frequency, Hz, of the rotor at rest with its journals pinned (bearing
    translations grounded by a penalty, pedestals ignored): the frequency oil whip locks near
    on a flexible rotor (Muszynska; paper 004 sec. 5)."""
    from scipy.linalg import eigh

    system = rig.system
    m = system.mass_matrix()
    k = system.stiffness_matrix().copy()
    penalty = system.rigid_support_stiffness()
    for _, jx, jy, _, _ in system.bearing_attachments():
        k[jx, jx] += penalty
        k[jy, jy] += penalty
    lam = eigh(k, m, eigvals_only=True, subset_by_index=[0, 0])
    return float(np.sqrt(max(lam[0], 0.0)) / (2.0 * math.pi))
