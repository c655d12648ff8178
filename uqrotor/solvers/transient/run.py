"""simulate_transient: validation, path selection (numba / Python / film state) and the
numba drivers."""

from __future__ import annotations

import math

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.kernels.integrators import (
    hht_short_bearing_run,
    rk4_short_bearing_run,
    speed_profile_at,
)
from uqrotor.physics.loads import (
    K1RandomLoad,
    RandomForce,
    RotatingLoad,
    SpeedProfile,
)
from uqrotor.solvers.stepper import run_rotor_hht, run_rotor_rk4
from uqrotor.solvers.transient.film_state import _has_film_memory, _run_rotor_rk4_film
from uqrotor.solvers.transient.model import TransientModel
from uqrotor.solvers.transient.result import TransientResult
from uqrotor.validation import (
    check_array_finite,
    check_choice,
    check_int,
    check_positive,
    check_range,
)

#: Integration paths accepted by :func:`simulate_transient`.
METHODS = ("auto", "numba", "python")
#: Time integrators accepted by :func:`simulate_transient`.
INTEGRATORS = ("rk4", "hht")
#: Status codes (docs/design/schema.md campaign convention) and their meaning.
STATUS_MESSAGES = {
    0: "The end of the integration interval was reached.",
    1: "A bearing force solve or the implicit (HHT) Newton iteration did not converge.",
    2: "Journal contact: eccentricity ratio reached the contact limit.",
    4: "Non-finite state: reduce the time step (or the journal left the clearance).",
    5: "A table bearing left its film table's velocity range (a JFO table: squeeze "
       "vector above squeeze_ratio_max times the spin, or a negative spin): raise "
       "squeeze_ratio_max or use model 'finite'.",
}


def campaign_status(status: int) -> int:
    """A transient's status in the campaign convention (docs/design/schema.md: 0 ok, 1 not
    converged, 2 contact, 3 timeout, 4 other error): the table-range stop (5) is 4."""
    return 4 if int(status) == 5 else int(status)


# --------------------------------------------------------------------------------------------
# simulation
# --------------------------------------------------------------------------------------------
def _draw_sequences(model: TransientModel, rng, duration: float, dt: float,
                    perturbation_rng=None):
    """Draw the factor sequence of every random rotating load, in the order of
    ``model.rotating_loads``: k-1 loads from ``rng``, :class:`RandomForce` loads from
    ``perturbation_rng`` (default ``rng``)."""
    sequences = []
    for r in model.rotating_loads:
        if isinstance(r, K1RandomLoad | RandomForce):
            gen = perturbation_rng if isinstance(r, RandomForce) and (
                perturbation_rng is not None) else rng
            if not isinstance(gen, np.random.Generator):
                name = ("perturbation_rng or rng" if isinstance(r, RandomForce) else "rng")
                raise InvalidInputError(
                    f"{name} must be a numpy.random.Generator when the model has a "
                    f"{type(r).__name__}, got {gen!r}")
            n_up, interval = r.n_updates(duration, dt)
            sequences.append(r.draw(n_up, gen, update_interval=interval))
        else:
            sequences.append(None)
    return sequences


def _pack_loads(model: TransientModel, sequences):
    unb_dof = np.array([[u.dof_x, u.dof_y] for u in model.unbalances], dtype=np.int64
                       ).reshape(-1, 2)
    unb_moment = np.array([u.moment for u in model.unbalances], dtype=float)
    unb_phase = np.array([u.phase for u in model.unbalances], dtype=float)
    bases = [r if isinstance(r, RotatingLoad) else r.load for r in model.rotating_loads]
    rot_dof = np.array([[b.dof_x, b.dof_y] for b in bases], dtype=np.int64).reshape(-1, 2)
    rot_mag = np.array([b.magnitude for b in bases], dtype=float)
    rot_per_speed = np.array([b.magnitude_per_speed for b in bases], dtype=float)
    rot_moment = np.array([b.unbalance_moment for b in bases], dtype=float)
    rot_phase = np.array([b.phase for b in bases], dtype=float)
    n_fac = max([1] + [s.factor.size for s in sequences if s is not None])
    rot_factor = np.ones((len(bases), n_fac))
    rot_interval = np.full(len(bases), 1e300)
    for i, s in enumerate(sequences):
        if s is not None:
            rot_factor[i, :s.factor.size] = s.factor
            rot_factor[i, s.factor.size:] = s.factor[-1]
            rot_interval[i] = s.update_interval
    return (unb_dof, unb_moment, unb_phase, rot_dof, rot_mag, rot_per_speed, rot_moment, rot_phase,
            rot_factor, rot_interval)


def simulate_transient(model: TransientModel, speed, t_end: float, dt: float, *,
                       initial_state="equilibrium", rng: np.random.Generator | None = None,
                       save_every: int = 1, method: str = "auto", contact_ratio: float = 0.98,
                       seed_entropy: int | None = None, integrator: str = "rk4",
                       hht_alpha: float = 0.0, newton_tolerance: float | None = None,
                       max_newton: int = 20,
                       perturbation_rng: np.random.Generator | None = None) -> TransientResult:
    """Integrate the nonlinear rotor-bearing equations with a fixed step.

    ``integrator="rk4"`` (default): explicit classical RK4, bearing forces at every stage.
    ``integrator="hht"``: implicit HHT-alpha (Newmark average acceleration for
    ``hht_alpha = 0``) with Newton iterations on the bearing forces at every step, for stiff
    models (fine FE meshes) whose highest modes would force a tiny explicit step (numba path
    for short bearings; Python path with modified Newton for bearings with
    ``coefficients_at``). The run stops with status 2 when any
    bearing reaches ``contact_ratio`` (reported in ``events["contact"]``), status 4 on a
    non-finite state, status 5 when a table bearing leaves its table's velocity range (the
    JFO table, ``events["table_range"]``). Step size: resolve the fastest relevant period
    (bearing-film modes, the running speed) with >= ~50 steps; see docs/design/transient.md.

    Parameters
    ----------
    model : TransientModel
    speed : float or SpeedProfile
        Constant speed (rad/s) or a profile (times from 0).
    t_end : float
        End time, s (the run starts at t = 0).
    dt : float
        Step, s.
    initial_state : "equilibrium" or (q0, v0), optional
        ``"equilibrium"``: static equilibrium at the initial speed, zero velocity.
    rng : numpy.random.Generator, optional
        Required if the model has a :class:`K1RandomLoad`; sequences are drawn in the order
        of ``model.rotating_loads``.
    save_every : int, optional
        Store every ``save_every``-th step (>= 1). Default 1.
    method : {"auto", "numba", "python"}, optional
        ``"auto"``: numba when every bearing has ``short_bearing_parameters()`` or is a
        film-table bearing (``JournalBearing(model="table")``) whose table reaches
        ``contact_ratio`` (a stage beyond the table then counts as contact).
    contact_ratio : float, optional
        Eccentricity ratio that counts as contact, (0, 1]. Default 0.98.
    seed_entropy : int, optional
        Entropy of the root ``SeedSequence`` the ``rng`` came from, stored in the dataset
        attributes (docs/design/rng.md).
    integrator : {"rk4", "hht"}, optional
        Time integrator, see above. Default ``"rk4"``.
    hht_alpha : float, optional
        HHT parameter in [-1/3, 0]; negative values damp the highest frequencies. Default 0.
    newton_tolerance : float, optional
        HHT Newton convergence on ``max |dq|``, m. Default 1e-9 x the smallest clearance.
    max_newton : int, optional
        HHT Newton iteration limit per step; exceeding it ends the run with status 1.
    perturbation_rng : numpy.random.Generator, optional
        Generator of the :class:`~uqrotor.physics.loads.RandomForce` draws (the seeding
        perturbation), default ``rng``: a separate stream keeps the perturbation the same
        with and without a k-1 load.

    Returns
    -------
    TransientResult

    Examples
    --------
    >>> model = rigid_rotor(50.0, ShortBearing(0.025, 0.02, 50e-6, 0.02))
    >>> res = simulate_transient(model, 300.0, 0.05, 2e-5, save_every=50)
    >>> res.success, res.n_steps
    (True, 2500)
    """
    if not isinstance(model, TransientModel):
        raise InvalidInputError(f"model must be a TransientModel, got {model!r}")
    profile = speed if isinstance(speed, SpeedProfile) else SpeedProfile.constant(
        check_range("speed", speed, 0.0, math.inf, "rad/s"))
    t_end = check_positive("t_end", t_end, "s")
    dt = check_positive("dt", dt, "s")
    n_steps = int(math.ceil(t_end / dt - 1e-9))
    save_every = check_int("save_every", save_every, minimum=1)
    check_choice("method", method, METHODS)
    check_choice("integrator", integrator, INTEGRATORS)
    alpha = check_range("hht_alpha", hht_alpha, -1.0 / 3.0, 0.0)
    max_newton = check_int("max_newton", max_newton, minimum=1)
    if newton_tolerance is None:
        newton_tolerance = 1e-9 * min((a.bearing.radial_clearance for a in model.bearings),
                                      default=1e-3)
    newton_tolerance = check_positive("newton_tolerance", newton_tolerance, "m")
    contact_ratio = check_range("contact_ratio", contact_ratio, 0.0, 1.0, low_inclusive=False)
    n = model.n_dof
    if isinstance(initial_state, str):
        check_choice("initial_state", initial_state, ("equilibrium",))
        w0 = float(profile.speed(0.0))
        if w0 <= 0.0 and model.bearings:
            raise InvalidInputError(
                "initial_state must be (q0, v0) when the initial speed is 0 (a film carries "
                "no static load at rest), got 'equilibrium'")
        q0 = model.static_equilibrium(w0).displacement
        v0 = np.zeros(n)
    else:
        try:
            q0, v0 = initial_state
        except (TypeError, ValueError):
            raise InvalidInputError(f"initial_state must be 'equilibrium' or (q0, v0), got "
                                    f"{initial_state!r}") from None
        q0 = check_array_finite("initial_state q0", q0, shape=(n,))
        v0 = check_array_finite("initial_state v0", v0, shape=(n,))
    short = all(_short_parameters(a.bearing) is not None
                or _table_parameters(a.bearing, contact_ratio) is not None
                for a in model.bearings)
    if method == "numba" and not short:
        raise InvalidInputError(
            "method must be 'python' or 'auto' when a bearing has no "
            "short_bearing_parameters() and is no film-table bearing whose table reaches the "
            f"contact ratio {contact_ratio:g}, got 'numba'")
    use_numba = method == "numba" or (method == "auto" and short)
    if integrator == "hht" and not use_numba and not all(
            callable(getattr(a.bearing, "coefficients_at", None)) for a in model.bearings):
        raise InvalidInputError("integrator must be 'rk4' when a bearing has no "
                                "coefficients_at(x, y, speed), got 'hht'")
    film = [_has_film_memory(a.bearing) for a in model.bearings]
    if any(film) and getattr(model, "moment_coupled", False):
        raise InvalidInputError(
            "bearings with film_memory cannot run with moment-coupled films (rotation DOFs): "
            "the transient film state carries no tilt; set film_moment = false")
    if any(film):
        if integrator != "rk4":
            raise InvalidInputError(
                f"integrator must be 'rk4' when a bearing has film_memory (the transient "
                f"film steps with RK4 stages), got {integrator!r}")
        ids = [id(a.bearing) for a, f in zip(model.bearings, film) if f]
        if len(set(ids)) != len(ids):
            raise InvalidInputError(
                "bearings with film_memory must be distinct objects (each carries its own "
                "film content), got one object at several attachments")
    sequences = _draw_sequences(model, rng, n_steps * dt, dt, perturbation_rng)
    packed = _pack_loads(model, sequences)
    newton = {}
    if any(film):
        out = _run_rotor_rk4_film(model, profile, q0, v0, dt, n_steps, save_every,
                                  contact_ratio, packed)
    elif use_numba and integrator == "hht":
        out, newton = _run_numba_hht(model, profile, q0, v0, dt, n_steps, save_every,
                                     contact_ratio, packed, alpha, newton_tolerance,
                                     max_newton)
    elif use_numba:
        out = _run_numba(model, profile, q0, v0, dt, n_steps, save_every, contact_ratio, packed)
    elif integrator == "hht":
        out, newton = run_rotor_hht(model, profile, q0, v0, dt, n_steps, save_every,
                                    contact_ratio, packed, alpha, newton_tolerance, max_newton)
    else:
        out = run_rotor_rk4(model, profile, q0, v0, dt, n_steps, save_every, contact_ratio,
                            packed)
    t, q, v, fb, fac, status, steps, event_time = out
    prof = profile.as_array()
    w = np.array([speed_profile_at(ti, prof)[0] for ti in t])
    ang = np.array([speed_profile_at(ti, prof)[2] for ti in t])
    jp = np.array([[a.relative_state(qi, qi)[:2] for a in model.bearings] for qi in q]
                  ).reshape(t.size, len(model.bearings), 2)
    clear = np.array([a.bearing.radial_clearance for a in model.bearings])
    ecc = np.hypot(jp[..., 0], jp[..., 1]) / clear if model.bearings else np.zeros((t.size, 0))
    events = {}
    if status == 1:
        events["newton_failure"] = float(event_time)
    elif status == 2:
        events["contact"] = float(event_time)
    elif status == 4:
        events["nonfinite"] = float(event_time)
    elif status == 5:
        events["table_range"] = float(event_time)
    message = STATUS_MESSAGES[int(status)]
    if status:
        message += f" (t = {event_time:.6g} s)"
    return TransientResult(
        time=t, displacement=q, velocity=v, speed=w, angle=ang, bearing_force=fb,
        journal_position=jp, eccentricity_ratio=ecc, random_load_factor=fac,
        random_load_sequences=sequences, status=int(status), message=message,
        n_steps=int(steps), events=events, dt=dt, method="numba" if use_numba else "python",
        integrator=integrator if integrator == "rk4" else f"hht(alpha={alpha:g})",
        newton_iterations=newton,
        dof_names=model.dof_names, nodes=model.nodes,
        bearing_names=tuple(a.name for a in model.bearings),
        seed_entropy=None if seed_entropy is None else check_int("seed_entropy", seed_entropy))


def _short_parameters(bearing) -> tuple[float, float, float, float] | None:
    """``(radius, length, clearance, viscosity)`` if the bearing is a closed-form short one.

    :class:`ShortBearing` (``short_bearing_parameters()``) or a
    ``uqrotor.physics.bearing.JournalBearing`` with ``model='short'``.
    """
    method = getattr(bearing, "short_bearing_parameters", None)
    if callable(method):
        return tuple(float(v) for v in method())
    geometry = getattr(bearing, "geometry", None)
    if getattr(bearing, "model", None) == "short" and geometry is not None:
        return (float(geometry.radius), float(geometry.length),
                float(geometry.radial_clearance), float(bearing.viscosity))
    return None


def _table_parameters(bearing, contact_ratio):
    """``(FilmTable, (radius, length, clearance, viscosity))`` of a film-table bearing whose
    table reaches ``contact_ratio`` (so the kernels never leave it before contact), else
    None. Builds (or loads) the table on first use."""
    if getattr(bearing, "model", None) != "table" or getattr(bearing, "table_film", None) is None:
        return None
    table = bearing.table_film.table
    if table.eps_max < contact_ratio:
        return None
    g = bearing.geometry
    return table, (float(g.radius), float(g.length), float(g.radial_clearance),
                   float(bearing.problem.viscosity.flat[0]))


def _bearing_arrays(model, contact_ratio=0.98):
    """Bearing DOFs, ``[radius, length, clearance, viscosity]``, bush centres and the film
    tables (index per bearing, -1 for short bearings; packed ``tab_i, tab_p, tab_f``)."""
    from uqrotor.kernels.film_table import TI_SIZE, TP_SIZE

    brg_dof = np.array([[a.dof_x, a.dof_y, a.housing_dof_x, a.housing_dof_y]
                        for a in model.bearings], dtype=np.int64).reshape(-1, 4)
    params, index, tables = [], [], []
    for a in model.bearings:
        short = _short_parameters(a.bearing)
        if short is not None:
            params.append(short)
            index.append(-1)
            continue
        table, par = _table_parameters(a.bearing, contact_ratio)
        params.append(par)
        ids = [id(t) for t in tables]
        if id(table) not in ids:
            tables.append(table)
            ids.append(id(table))
        index.append(ids.index(id(table)))
    brg_param = np.array(params, dtype=float).reshape(-1, 4)
    brg_centre = np.array([a.centre for a in model.bearings], dtype=float).reshape(-1, 2)
    tab_i = np.zeros((max(len(tables), 1), TI_SIZE), dtype=np.int64)
    tab_p = np.zeros((max(len(tables), 1), TP_SIZE))
    parts, pos = [], 0
    for k, t in enumerate(tables):
        ti, tp, tf = t.packed
        tab_i[k] = ti
        tab_i[k, [4, 5, 6, 7, 11, 12, 13, 16]] += pos  # offsets into the shared tab_f
        tab_p[k] = tp
        parts.append(tf)
        pos += tf.size
    tab_f = np.concatenate(parts) if parts else np.zeros(1)
    return (brg_dof, brg_param, brg_centre, np.array(index, dtype=np.int64), tab_i, tab_p,
            tab_f)


def _run_numba_hht(model, profile, q0, v0, dt, n_steps, save_every, contact_ratio, packed,
                   alpha, newton_tolerance, max_newton):
    (unb_dof, unb_moment, unb_phase, rot_dof, rot_mag, rot_per_speed, rot_moment, rot_phase,
     rot_factor, rot_interval) = packed
    brg = _bearing_arrays(model, contact_ratio)
    (t, q, v, fb, fac, _, status, steps, event_time, newton_max,
     newton_total) = hht_short_bearing_run(
        q0.copy(), v0.copy(), 0.0, dt, n_steps, save_every, contact_ratio, alpha,
        newton_tolerance, max_newton, model.mass, model.kernel_stiffness(), model.damping,
        model.gyroscopic, model.static_force, unb_dof, unb_moment, unb_phase, rot_dof,
        rot_mag, rot_per_speed, rot_moment, rot_phase, rot_factor, rot_interval, *brg,
        profile.as_array())
    return ((t, q, v, fb, fac, status, steps, event_time),
            {"max": int(newton_max), "total": int(newton_total)})


def _run_numba(model, profile, q0, v0, dt, n_steps, save_every, contact_ratio, packed):
    (unb_dof, unb_moment, unb_phase, rot_dof, rot_mag, rot_per_speed, rot_moment, rot_phase,
     rot_factor, rot_interval) = packed
    brg = _bearing_arrays(model, contact_ratio)
    t, q, v, fb, fac, _, status, steps, event_time = rk4_short_bearing_run(
        q0.copy(), v0.copy(), 0.0, dt, n_steps, save_every, contact_ratio,
        model.mass_inverse, model.kernel_stiffness(), model.damping, model.gyroscopic,
        model.static_force, unb_dof, unb_moment, unb_phase, rot_dof, rot_mag, rot_per_speed,
        rot_moment, rot_phase, rot_factor, rot_interval, *brg, profile.as_array())
    return t, q, v, fb, fac, status, steps, event_time
