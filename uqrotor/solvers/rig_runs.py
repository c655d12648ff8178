"""Rig runs: a rig file -> transient runs, the linear threshold and onset summaries (the glue
the CLI, the studies and the campaign models share).

=============================  ===============================================================
name                           job
=============================  ===============================================================
``with_bearing_model``         the same rig with every bearing's film model replaced
``rig_transient_model``        :class:`~uqrotor.solvers.transient.TransientModel` of a rig,
                               unbalances optionally turned into k-1 random loads
``default_time_step``          a stable fixed step for RK4 / HHT on the rig's FE model
``seeding_perturbation``       the small broadband force that seeds unstable modes
``simulate_rig``               constant speed, run-up/run-down or stepped speeds in segments
                               (progress callback), one ``transient/1`` dataset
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
from uqrotor.physics.loads import (
    PERTURBATION_INTERVAL,
    PERTURBATION_LEVEL,
    SPEED_PROFILES,
    K1RandomLoad,
    RotatingLoad,
    SpeedProfile,
)
from uqrotor.physics.rotor.rig import BEARING_MODELS, Rig, parse_rig, set_bearing_model
from uqrotor.validation import check_choice, check_int, check_nonnegative, check_positive

__all__ = ["with_bearing_model", "rig_transient_model", "seeding_perturbation",
           "default_time_step", "simulate_rig", "step_speeds", "onset_summary",
           "linear_threshold", "rigid_support_frequency", "SimulationOutcome",
           "PERTURBATION_LEVEL", "PERTURBATION_INTERVAL", "PROFILES"]

_RPM = 2.0 * math.pi / 60.0
#: spawn-key element of the perturbation stream (child of the run's SeedSequence)
PERTURBATION_KEY = 0x5EED
#: speed profiles of :func:`simulate_rig`
PROFILES = SPEED_PROFILES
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
    data = set_bearing_model(tomllib.loads(rig.config_text), model)
    return parse_rig(data, file=rig.file, config_text=rig.config_text)


def rig_transient_model(rig: Rig, *, k1: bool = False, k1_percent: float = 20.0,
                        k1_interval: float | None = None, perturbation: float = 0.0,
                        perturbation_interval: float = PERTURBATION_INTERVAL):
    """Transient model of a rig; with ``k1`` its unbalances become k-1 random loads; with
    ``perturbation > 0`` the seeding broadband force is added at every bearing journal.

    The k-1 load (paper 004 sec. 4) randomises the magnitude of each unbalance force
    ``m e omega^2`` by ``+-U[0, k1_percent] %`` per update (``k1_interval`` s, default every
    step); the deterministic unbalances are then removed so the force is not counted twice.
    The perturbation (:func:`seeding_perturbation`) comes after the k-1 loads in
    ``rotating_loads``.

    Raises
    ------
    InvalidInputError
        ``k1`` with a rig that has no ``[[unbalances]]``.
    """
    from uqrotor.solvers.transient import TransientModel

    model = TransientModel.from_system(rig.system)
    if k1:
        if not model.unbalances:
            raise ConfigError("must define at least one unbalance for the k-1 random load (the "
                              "randomised transverse force is the unbalance force), got none",
                              file=rig.file, key="unbalances")
        loads = [K1RandomLoad(RotatingLoad(u.dof_x, u.dof_y, 0.0, u.moment, u.phase),
                              max_percent=k1_percent, update_interval=k1_interval)
                 for u in model.unbalances]
        # a residual bow's rotating loads (already in the model) stay deterministic
        model = model.with_loads(unbalances=[], rotating_loads=[*model.rotating_loads, *loads])
    if perturbation > 0.0:
        extra, _ = seeding_perturbation(model, perturbation, perturbation_interval)
        model = model.with_loads(rotating_loads=[*model.rotating_loads, *extra])
    return model


def seeding_perturbation(model, level: float,
                         interval: float = PERTURBATION_INTERVAL) -> tuple[list, dict]:
    """The seeding perturbation of a rig's transient model (docs/design/onset.md).

    A weak broadband force at every bearing journal: circular Gaussian, RMS
    ``level x W_b`` per direction with ``W_b = m_rotor g / n_bearings`` (the rotor weight per
    bearing, whatever the orientation), each draw held ``interval`` s
    (:func:`~uqrotor.physics.loads.broadband_force`).

    Parameters
    ----------
    model : TransientModel
        With bearings and rotor nodes (``model.nodes``).
    level : float
        RMS force / weight per bearing, > 0 (default of the runs
        :data:`PERTURBATION_LEVEL`).
    interval : float
        Hold time, s.

    Returns
    -------
    (list of RandomForce, dict)
        The loads and the description stored in the JSON summaries and dataset attributes
        (``perturbation_level``, ``perturbation_rms_force_N``,
        ``perturbation_reference_force_N`` (the weight per bearing), ``perturbation_interval_s``,
        ``perturbation_psd_N2_Hz`` (two-sided, per direction, near the running frequency),
        ``perturbation_where``).
    """
    from uqrotor.physics.loads import STANDARD_GRAVITY, broadband_force

    level = check_positive("perturbation", level)
    interval = check_positive("perturbation_interval", interval, "s")
    if not model.bearings:
        raise InvalidInputError("perturbation must be 0 for a model without journal bearings "
                                f"(it acts at the journals), got {level}")
    u = np.zeros(model.n_dof)
    for _, dx, _ in model.nodes:
        u[dx] = 1.0
    mass = float(u @ model.mass @ u)
    reference = mass * STANDARD_GRAVITY / len(model.bearings)
    rms = level * reference
    loads = [f for a in model.bearings for f in broadband_force(a.dof_x, a.dof_y, rms, interval)]
    info = {"perturbation_level": level, "perturbation_rms_force_N": rms,
            "perturbation_reference_force_N": reference, "perturbation_interval_s": interval,
            "perturbation_psd_N2_Hz": rms * rms * interval,
            "perturbation_where": "broadband force at every bearing journal: RMS = level x "
                                  "rotor weight per bearing, per direction; circular "
                                  "Gaussian; each draw held perturbation_interval_s"}
    return loads, info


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
        a[n:, :n] = -model.mass_inverse @ model.stiffness_at(w)
        a[n:, n:] = -model.mass_inverse @ (model.damping + w * model.gyroscopic)
        rho = float(np.max(np.abs(np.linalg.eigvals(a))))
        if rho > 0.0:
            dt = min(dt, 1.5 / rho)
    return dt


@dataclass
class SimulationOutcome:
    """A rig run: the dataset, status, and the bookkeeping a summary needs.

    ``protocol`` holds the speed profile and the seeding perturbation as stored in the
    dataset attributes (``profile``; steps: ``step_rpm``, ``dwell_s``, ``n_speeds``;
    ``perturbation_level`` and, when > 0, the ``perturbation_*`` keys of
    :func:`seeding_perturbation`).
    """

    dataset: xr.Dataset
    status: int
    message: str
    n_steps: int
    time_step: float
    integrator: str
    method: str
    protocol: dict


def _concat(parts: list[xr.Dataset]) -> xr.Dataset:
    """Join segment datasets along time (dropping the repeated first row of each later
    segment) and the random draws along ``k1_update`` / ``perturbation_update``."""
    if len(parts) == 1:
        return parts[0]
    draws = {}
    for dim in ("k1_update", "perturbation_update"):
        names = [v for v in parts[0].data_vars if dim in parts[0][v].dims]
        if names:
            draws[dim] = names
    dropped = [v for names in draws.values() for v in names]
    timed = []
    for i, p in enumerate(parts):
        q = p.drop_vars(dropped + [d for d in draws if d in p.coords])
        timed.append(q if i == 0 else q.isel(time=slice(1, None)))
    static = [v for v in timed[0].data_vars if "time" not in timed[0][v].dims]
    out = xr.concat(timed, dim="time", data_vars="minimal", coords="minimal",
                    compat="override", join="exact")
    for v in static:
        out[v] = timed[0][v]
    for dim, names in draws.items():
        d = xr.concat([p[names] for p in parts], dim=dim, data_vars="minimal",
                      coords="minimal", compat="override")
        d = d.assign_coords({dim: np.arange(d.sizes[dim])})
        for v in names:
            out[v] = d[v]
    out.attrs = dict(parts[0].attrs)
    return out


def step_speeds(speed_start: float, speed_stop: float, step: float) -> np.ndarray:
    """Speeds of a stepped profile, rad/s: ``speed_start``, then ``+-step`` towards
    ``speed_stop``, ending on ``speed_stop`` (the last step may be shorter)."""
    w0 = check_positive("speed_start", speed_start, "rad/s")
    w1 = check_positive("speed_stop", speed_stop, "rad/s")
    dw = check_positive("step", step, "rad/s")
    n = int(math.floor(abs(w1 - w0) / dw + 1e-9))
    sign = 1.0 if w1 >= w0 else -1.0
    w = [w0 + sign * k * dw for k in range(n + 1)]
    if abs(w[-1] - w1) > 1e-9 * max(w0, w1):
        w.append(w1)
    return np.array(w)


def _perturbation_rng(rng: np.random.Generator) -> np.random.Generator:
    """Generator of the seeding perturbation: the child ``spawn_key + (PERTURBATION_KEY,)``
    of ``rng``'s SeedSequence (does not consume ``rng``; the same for a deterministic and a
    k-1 run of one seed, so matched runs share the perturbation realisation)."""
    ss = getattr(rng.bit_generator, "seed_seq", None)
    if not isinstance(ss, np.random.SeedSequence):
        raise InvalidInputError("rng must be created from a numpy.random.SeedSequence "
                                "(default_rng(SeedSequence(...))) to derive the perturbation "
                                f"stream, got a generator seeded by {type(ss).__name__}")
    return np.random.default_rng(np.random.SeedSequence(
        ss.entropy, spawn_key=(*ss.spawn_key, PERTURBATION_KEY), pool_size=ss.pool_size))


def simulate_rig(rig: Rig, *, speed_start: float, speed_stop: float | None = None,
                 duration: float | None = None, time_step: float | None = None,
                 k1: bool = False, k1_percent: float = 20.0, k1_interval: float | None = None,
                 seed: int | None = None, integrator: str = "rk4", hht_alpha: float = -0.05,
                 output_step: float = 1e-4, segments: int | None = None,
                 progress: Callable[[float], None] | None = None,
                 rng: np.random.Generator | None = None,
                 contact_ratio: float = 0.98, profile: str = "ramp",
                 step: float | None = None, dwell: float | None = None,
                 perturbation: float = PERTURBATION_LEVEL,
                 perturbation_interval: float = PERTURBATION_INTERVAL) -> SimulationOutcome:
    """Nonlinear transient of a rig from equilibrium: constant speed, a linear ramp, or a
    stepped profile; seeded by a small broadband perturbation (docs/design/onset.md).

    Parameters
    ----------
    rig : Rig
    speed_start : float
        Speed at t = 0, rad/s (> 0: the start is the static equilibrium at this speed).
    speed_stop : float, optional
        Final speed, rad/s (default ``speed_start``: constant speed). Lower than
        ``speed_start`` for a run-down.
    duration : float
        Simulated time, s (``profile="ramp"``; the ramp lasts the whole run).
    time_step : float, optional
        Fixed step, s (default :func:`default_time_step`).
    k1, k1_percent, k1_interval
        k-1 random load (see :func:`rig_transient_model`).
    seed : int, optional
        Entropy of the root ``SeedSequence`` of the k-1 and perturbation draws (default 0).
    integrator : {"rk4", "hht"}
        ``"hht"`` needs short bearings (numba path).
    hht_alpha : float
        HHT parameter in [-1/3, 0].
    output_step : float
        Approximate stored sample interval, s (rounded to a whole number of steps).
    segments : int, optional
        Ramp: number of integration segments (default ~1 per 50 000 steps, at most 50).
        Steps: not allowed (every speed is a segment, long dwells are split at 50 000 steps).
        Each segment continues from the last state, speed and shaft angle of the previous
        one; the random draws come from one generator per stream, in order.
    progress : callable, optional
        Called with the fraction done after every segment.
    rng : numpy.random.Generator, optional
        Generator of the k-1 draws (a campaign's per-sample generator); default
        ``default_rng(SeedSequence(seed))``. The perturbation uses a child stream of its
        SeedSequence (:func:`_perturbation_rng`).
    contact_ratio : float
        Eccentricity ratio that ends the run as contact (status 2), (0, 1].
    profile : {"ramp", "steps"}
        ``"steps"`` (paper 004's quasi-static procedure): hold ``speed_start``, then every
        speed of :func:`step_speeds` ``(speed_start, speed_stop, step)`` for ``dwell`` s each;
        the speed jumps between two time steps (the state, and a film's content, carry over).
    step : float
        Speed step, rad/s (``profile="steps"``).
    dwell : float
        Hold time per speed, s (``profile="steps"``; rounded up to whole output samples).
    perturbation : float
        Seeding broadband force at the journals, RMS per direction over the rotor weight per
        bearing (:func:`seeding_perturbation`); 0 switches it off (round-off seeding only).
        Default :data:`PERTURBATION_LEVEL`.
    perturbation_interval : float
        Hold time of its draws, s. Default :data:`PERTURBATION_INTERVAL`.

    Returns
    -------
    SimulationOutcome
        Status 0 finished, 1/2/4 as in :func:`~uqrotor.solvers.transient.simulate_transient`
        (the run stops at the first failing segment; the dataset holds what was computed).
    """
    from uqrotor.solvers.transient import simulate_transient

    check_choice("profile", profile, PROFILES)
    w0 = check_positive("speed_start", speed_start, "rad/s")
    w1 = w0 if speed_stop is None else check_positive("speed_stop", speed_stop, "rad/s")
    level = check_nonnegative("perturbation", perturbation)
    if profile == "ramp":
        if duration is None:
            raise InvalidInputError("duration must be given (s) for profile 'ramp', got None")
        duration = check_positive("duration", duration, "s")
        for name, v in (("step", step), ("dwell", dwell)):
            if v is not None:
                raise InvalidInputError(f"{name} must not be given for profile 'ramp' (it "
                                        f"belongs to profile 'steps'), got {v}")
    else:
        for name, v in (("duration", duration), ("segments", segments)):
            if v is not None:
                raise InvalidInputError(f"{name} must not be given for profile 'steps' (the "
                                        f"run lasts one dwell per speed), got {v}")
        if step is None or dwell is None:
            raise InvalidInputError(f"step (rad/s) and dwell (s) must be given for profile "
                                    f"'steps', got step={step}, dwell={dwell}")
        speeds = step_speeds(w0, w1, step)
        dwell = check_positive("dwell", dwell, "s")
    model = rig_transient_model(rig, k1=k1, k1_percent=k1_percent, k1_interval=k1_interval,
                                perturbation=level, perturbation_interval=perturbation_interval)
    protocol: dict[str, Any] = {"profile": profile, "perturbation_level": level}
    if level > 0.0:
        protocol.update(seeding_perturbation(model, level, perturbation_interval)[1])
    dt = (default_time_step(model, max(w0, w1), integrator) if time_step is None
          else check_positive("time_step", time_step, "s"))
    save_every = max(1, int(round(check_positive("output_step", output_step, "s") / dt)))
    # pieces: (speed at the start, acceleration, final speed, steps)
    if profile == "ramp":
        n_total = int(math.ceil(duration / dt - 1e-9))
        if segments is None:
            segments = int(min(50, max(1, round(n_total / 50_000))))
        segments = check_int("segments", segments, minimum=1)
        n_total = int(math.ceil(n_total / save_every)) * save_every  # uniform output grid
        per = int(math.ceil(n_total / segments / save_every)) * save_every
        bounds = list(range(0, n_total, per)) + [n_total]
        accel = (w1 - w0) / duration
        pieces = []
        for k in range(len(bounds) - 1):
            ws = float(np.clip(w0 + accel * bounds[k] * dt, min(w0, w1), max(w0, w1)))
            pieces.append((ws, 0.0 if ws == w1 else accel, w1, bounds[k + 1] - bounds[k]))
    else:
        n_dwell = int(math.ceil(dwell / dt / save_every - 1e-9)) * save_every
        chunk = max(save_every, (50_000 // save_every) * save_every)
        pieces = [(float(w), 0.0, float(w), min(chunk, n_dwell - j))
                  for w in speeds for j in range(0, n_dwell, chunk)]
        protocol.update({"step_rpm": float(step) / _RPM, "dwell_s": n_dwell * dt,
                         "n_speeds": int(speeds.size)})
    n_total = sum(p[3] for p in pieces)
    entropy = 0 if seed is None else check_int("seed", seed, minimum=0)
    if rng is None:
        rng = np.random.default_rng(np.random.SeedSequence(entropy))
    prng = _perturbation_rng(rng) if level > 0.0 else None
    parts, status, message, steps, done = [], 0, "", 0, 0
    t0, state, angle = 0.0, "equilibrium", 0.0
    for ws, accel, wf, n_k in pieces:
        speed = (SpeedProfile.constant(ws, angle) if accel == 0.0 else
                 SpeedProfile(ws, accel, wf, angle))
        res = simulate_transient(model, speed, n_k * dt, dt, initial_state=state, rng=rng,
                                 save_every=save_every, integrator=integrator,
                                 hht_alpha=hht_alpha if integrator == "hht" else 0.0,
                                 seed_entropy=entropy if (k1 or level > 0.0) else None,
                                 contact_ratio=contact_ratio, perturbation_rng=prng)
        ds = res.to_dataset(rig.config_text)
        ds = ds.assign_coords(time=ds["time"].values + t0)
        parts.append(ds)
        steps += res.n_steps
        done += n_k
        status, message = res.status, res.message
        if progress is not None:
            progress(done / n_total)
        if status != 0:
            break
        t0 = done * dt
        state = (res.displacement[-1].copy(), res.velocity[-1].copy())
        angle = float(res.angle[-1])
    out = _concat(parts)
    out.attrs.update({"status": int(status), "message": message, "n_steps": int(steps),
                      "success": int(status == 0), "segments": len(parts),
                      **{k: v for k, v in protocol.items()}})
    films = [b.bearing.table_film for b in rig.system.bearings
             if getattr(b.bearing, "table_film", None) is not None]
    if films:
        # film-table bearings: which tables, and how many calls the direct solve served
        out.attrs["film_tables"] = " ".join(f.table.digest for f in films)
        out.attrs["film_table_fallbacks"] = int(sum(sum(f.fallbacks.values()) for f in films))
    return SimulationOutcome(out, int(status), message, int(steps), dt, res.integrator,
                             res.method, protocol)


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
                  window_duration: float | None = None, **options) -> tuple[dict, Any]:
    """Onset summary of a ``transient/1`` run, and the
    :class:`~uqrotor.analysis.onset.InstabilityOnset` itself.

    Keys: ``onset_speed_rpm``, ``classification`` (whirl / whip / none), the whirl and whip
    onsets, ``subsynchronous_ratio_at_onset``, ``onset_growth_rate_1_s`` (growth rate of the
    sub-synchronous amplitude at the onset) with ``growth_rate_method``, and
    ``instability_end_speed_rpm`` (mean speed of the last window of the first self-excited
    run: on a run-down, where the sub-synchronous motion dies out). ``options`` go to
    :func:`~uqrotor.analysis.onset.detect_instability_onset` (e.g. ``overlap``).
    """
    from uqrotor.analysis.onset import detect_onset_in_dataset

    o = detect_onset_in_dataset(ds, location, natural_frequency=natural_frequency,
                                window_duration=window_duration, **options)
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
            "onset_growth_rate_1_s": float(o.onset_growth_rate),
            "growth_rate_method": o.growth_rate_method,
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
