"""Fixed-step time steppers with the state machine of scipy's ``OdeSolver``.

Contract for a new method (subclass :class:`TimeStepper`):

1. implement ``_step_impl(self) -> (success, message)`` that advances ``self.t``/``self.y`` by
   ``self.dt`` (the last step is shortened to land on ``t_bound``);
2. do not touch ``status``: the public :meth:`TimeStepper.step` owns the state machine
   ``"running" -> "finished" | "failed"`` and counts steps (``n_steps``) and right-hand-side
   evaluations (``nfev``);
3. optional ``event(t, y) -> (status_code, message) | None`` callbacks are checked after every
   step; a non-``None`` answer ends the integration with ``status = "failed"``, the event's
   code in ``event_code`` and its time in ``event_time`` (e.g. journal contact, code 2).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable

import numpy as np

from uqrotor.errors import ContactError, ConvergenceError, InvalidInputError
from uqrotor.kernels.integrators import rk4_step, speed_profile_at, speed_profile_branch
from uqrotor.validation import check_finite, check_positive

__all__ = ["TimeStepper", "RK4Stepper", "STEPPERS", "run_rotor_rk4", "run_rotor_hht"]

_CONTACT_MESSAGE = "Journal contact: eccentricity ratio reached the contact limit."

EventFunction = Callable[[float, np.ndarray], "tuple[int, str] | None"]


class TimeStepper(ABC):
    """Base class of the fixed-step steppers.

    Parameters
    ----------
    fun : callable
        ``fun(t, y) -> dy/dt``.
    t0 : float
        Initial time, s.
    y0 : array_like
        Initial state.
    t_bound : float
        End time, s (> t0).
    dt : float
        Step, s (> 0).
    events : sequence of callables, optional
        ``event(t, y) -> (code, message)`` to stop, or ``None`` to continue.

    Attributes
    ----------
    t, y : float, ndarray
        Current time and state.
    status : str
        ``"running"``, ``"finished"`` or ``"failed"``.
    n_steps, nfev : int
        Steps taken and right-hand-side evaluations.
    event_code, event_time, message
        Set when an event or a non-finite state stops the integration.
    """

    #: Right-hand-side evaluations per step (for ``nfev``).
    n_stages = 1

    def __init__(self, fun, t0: float, y0, t_bound: float, dt: float, *,
                 events: tuple[EventFunction, ...] = ()):
        self.t = check_finite("t0", t0, "s")
        self.t0 = self.t
        self.t_bound = check_finite("t_bound", t_bound, "s")
        if not self.t_bound > self.t:
            raise InvalidInputError(f"t_bound must be > t0 ({self.t} s), got {self.t_bound}")
        self.dt = check_positive("dt", dt, "s")
        self.y = np.array(y0, dtype=float)
        if not np.all(np.isfinite(self.y)):
            raise InvalidInputError(f"y0 must contain only finite numbers, got {self.y}")
        self.fun = fun
        self.events = tuple(events)
        self.status = "running"
        self.n_steps = 0
        self.nfev = 0
        self.event_code: int | None = None
        self.event_time: float | None = None
        self.message = ""

    @abstractmethod
    def _step_impl(self) -> tuple[bool, str]:
        """Advance ``self.t``/``self.y`` by one step; return ``(ok, message)``."""

    def step(self) -> str | None:
        """Advance one step; return ``None`` or a message when the integration stopped."""
        if self.status != "running":
            raise RuntimeError("step() called on a stepper that is not running")
        success, message = self._step_impl()
        self.n_steps += 1
        self.nfev += self.n_stages
        if not success or not np.all(np.isfinite(self.y)):
            self.status = "failed"
            self.event_code = 4
            self.event_time = self.t
            self.message = message or f"non-finite state at t = {self.t:.6g} s"
            return self.message
        for event in self.events:
            answer = event(self.t, self.y)
            if answer is not None:
                self.status = "failed"
                self.event_code, self.message = int(answer[0]), str(answer[1])
                self.event_time = self.t
                return self.message
        if self.t >= self.t_bound - 1e-12 * max(1.0, abs(self.t_bound)):
            self.status = "finished"
            self.message = "The end of the integration interval was reached."
            return self.message
        return None


class RK4Stepper(TimeStepper):
    """Classical fixed-step RK4 (:func:`uqrotor.kernels.integrators.rk4_step`)."""

    n_stages = 4

    def _step_impl(self) -> tuple[bool, str]:
        t_next = min(self.t0 + (self.n_steps + 1) * self.dt, self.t_bound)
        self.y = rk4_step(self.fun, self.t, self.y, t_next - self.t)
        self.t = t_next
        return True, ""


#: Stepper classes by method name.
STEPPERS = {"RK4": RK4Stepper}


# ------------------------------------------------------------------------------------------
# Python-loop path of the rotor transient (any bearing object)
# ------------------------------------------------------------------------------------------
class _PythonRHS:
    """Right-hand side for the Python path; remembers the bearing forces of stage 1."""

    def __init__(self, model, profile, packed, dt):
        self.model = model
        self.profile = profile.as_array()
        (self.unb_dof, self.unb_moment, self.unb_phase, self.rot_dof, self.rot_mag,
         self.rot_per_speed, self.rot_moment, self.rot_phase, self.rot_factor,
         self.rot_interval) = packed
        self.dt = dt
        self.n = model.n_dof
        self.k_fac = np.zeros(self.rot_mag.size, dtype=int)
        self.capture = False
        self.t_branch = 0.0
        self.stage1_fb = np.zeros((len(model.bearings), 2))

    def set_step(self, step: int) -> None:
        n_fac = self.rot_factor.shape[1]
        self.t_branch = (step + 0.5) * self.dt
        self.k_fac = np.minimum(np.floor(step * self.dt / self.rot_interval + 1e-9),
                                n_fac - 1).astype(int)

    def factors(self) -> np.ndarray:
        return self.rot_factor[np.arange(self.rot_mag.size), self.k_fac]

    def __call__(self, t, y):
        n = self.n
        f, fb = self.net_force(t, y[:n], y[n:])
        if self.capture:
            self.stage1_fb = fb
            self.capture = False
        return np.concatenate([y[n:], self.model.mass_inverse @ f])

    def net_force(self, t, q, v):
        """Net force ``f`` (N) of the equation of motion and the bearing forces ``fb``."""
        m = self.model
        w, alpha, phi = speed_profile_branch(t, self.t_branch, self.profile)
        f = m.static_force - m.stiffness @ q - (m.damping + w * m.gyroscopic) @ v
        if m.speed_stiffness is not None:   # no n x n sum per force evaluation
            f -= w * (m.speed_stiffness @ q)
        if self.unb_moment.size:
            psi = phi + self.unb_phase
            c, s = np.cos(psi), np.sin(psi)
            np.add.at(f, self.unb_dof[:, 0], self.unb_moment * (w * w * c + alpha * s))
            np.add.at(f, self.unb_dof[:, 1], self.unb_moment * (w * w * s - alpha * c))
        if self.rot_mag.size:
            p = (self.rot_mag + (self.rot_per_speed + self.rot_moment * w) * w) * \
                self.factors()
            psi = phi + self.rot_phase
            np.add.at(f, self.rot_dof[:, 0], p * np.cos(psi))
            np.add.at(f, self.rot_dof[:, 1], p * np.sin(psi))
        if getattr(m, "moment_coupled", False):
            # moment-coupled films (rotation DOFs): force and moment, forces reported
            loads = m.bearing_loads(q, v, w)
            for b, a in enumerate(m.bearings):
                a.scatter(f, *loads[b])
            return f, loads[:, :2].copy()
        fb = m.bearing_forces(q, v, w)
        for b, a in enumerate(m.bearings):
            a.scatter(f, fb[b, 0], fb[b, 1])
        return f, fb

    def jacobian(self, t, q, v, c_q, c_v, alpha):
        """HHT Newton matrix ``c_q M + (1 + alpha)(K + K_b + c_v (C + w G + C_b))``."""
        m = self.model
        w = speed_profile_branch(t, self.t_branch, self.profile)[0]
        J = c_q * m.mass + (1.0 + alpha) * (m.stiffness_at(w)
                                            + c_v * (m.damping + w * m.gyroscopic))
        for a in m.bearings:
            if getattr(a, "moment", False):
                kb, cb = a.coefficients(q, v, w)  # 4x4 over (x, y, tilt_x, tilt_y)
            else:
                x, y, vx, vy = a.relative_state(q, v)
                try:
                    kb, cb = a.bearing.coefficients_at(x, y, w, vx=vx, vy=vy)
                except TypeError:  # coefficients_at(x, y, speed) without velocities
                    kb, cb = a.bearing.coefficients_at(x, y, w)
            a.scatter_matrix(J, (1.0 + alpha) * (np.asarray(kb) + c_v * np.asarray(cb)))
        return J


def _eccentricities(model, q, clear) -> np.ndarray:
    """Eccentricity ratio per bearing: the largest along the bearing for moment-coupled
    (tilted) films, the mid-plane one otherwise."""
    if getattr(model, "moment_coupled", False):
        return np.array([a.eccentricity(q) for a in model.bearings])
    r = np.array([a.relative_state(q, q)[:2] for a in model.bearings]).reshape(-1, 2)
    return np.hypot(r[:, 0], r[:, 1]) / clear


def run_rotor_rk4(model, profile, q0, v0, dt, n_steps, save_every, contact_ratio, packed):
    """Python-loop RK4 of a :class:`uqrotor.solvers.transient.TransientModel` (any bearing).

    Internal engine of ``simulate_transient(method="python")``: ``profile`` is a
    ``SpeedProfile``, ``packed`` the load arrays of ``transient._pack_loads``. Returns
    ``(t, q, v, bearing_force, factors, status, n_steps, event_time)`` like the numba loop.
    The bearing forces of a stored state are those of the next step's first stage (no extra
    bearing solve); ``ContactError`` / ``ConvergenceError`` of a bearing end the run with
    status 2 / 1.
    """
    n = model.n_dof
    rhs = _PythonRHS(model, profile, packed, dt)
    clear = np.array([a.bearing.radial_clearance for a in model.bearings])

    def contact(t, y):
        if not model.bearings:
            return None
        e = _eccentricities(model, y[:n], clear)
        if np.max(e) >= contact_ratio:
            return 2, _CONTACT_MESSAGE
        return None

    stepper = RK4Stepper(rhs, 0.0, np.concatenate([q0, v0]), n_steps * dt, dt,
                         events=(contact,))
    times, states, forces, factors = [0.0], [stepper.y.copy()], [None], []
    rhs.set_step(0)
    factors.append(rhs.factors())
    pending = 0  # stored row whose bearing forces are those of the next step's stage 1
    while stepper.status == "running":
        rhs.set_step(stepper.n_steps)
        rhs.capture = pending is not None
        raised = None
        try:
            stepper.step()
        except ContactError as exc:  # a stage left the clearance (finite-length bearings)
            raised = (2, exc)
        except ConvergenceError as exc:  # a Reynolds solve failed: status 1, not a crash
            raised = (1, exc)
        if raised is not None:
            # the step was not taken: the last stored state stands, the event is in the step
            stepper.status, stepper.event_code = "failed", raised[0]
            stepper.event_time = stepper.t + stepper.dt
            stepper.message = str(raised[1])
            if pending is not None and not rhs.capture:
                forces[pending] = rhs.stage1_fb
                pending = None
            if times[-1] != stepper.t:
                times.append(stepper.t)
                states.append(stepper.y.copy())
                forces.append(None)
                factors.append(rhs.factors())
                pending = len(forces) - 1
            break
        if pending is not None:
            forces[pending] = rhs.stage1_fb
            pending = None
        k = stepper.n_steps
        if k % save_every == 0 or stepper.status != "running":
            times.append(stepper.t)
            states.append(stepper.y.copy())
            forces.append(None)
            rhs.set_step(k)
            factors.append(rhs.factors())
            pending = len(forces) - 1
    if pending is not None:
        y = states[pending]
        try:
            with np.errstate(all="ignore"):
                forces[pending] = model.bearing_forces(y[:n], y[n:], float(
                    speed_profile_at(times[pending], rhs.profile)[0]))
        except (ContactError, ConvergenceError):
            forces[pending] = np.full((len(model.bearings), 2), np.nan)
    status = 0 if stepper.status == "finished" else int(stepper.event_code)
    event_time = np.nan if status == 0 else float(stepper.event_time)
    y = np.array(states)
    nb = len(model.bearings)
    fb = np.array(forces).reshape(-1, nb, 2) if nb else np.zeros((len(times), 0, 2))
    return (np.array(times), y[:, :n], y[:, n:], fb,
            np.array(factors).reshape(len(times), -1), status, stepper.n_steps, event_time)


def run_rotor_hht(model, profile, q0, v0, dt, n_steps, save_every, contact_ratio, packed,
                  alpha, newton_tolerance, max_newton):
    """Python-loop HHT-alpha of a ``TransientModel`` with any bearing object.

    Same scheme as :func:`uqrotor.kernels.integrators.hht_short_bearing_run`, with a
    *modified* Newton iteration: the Newton matrix (bearings' ``coefficients_at``, e.g. the
    exact linearisation of the finite-length ``JournalBearing``) is built once per step at
    the predictor and reused by the iterations. Stored bearing forces are those of the last
    Newton evaluation (within ``newton_tolerance`` of the stored state). Returns the tuple of
    :func:`run_rotor_rk4` and ``{"max", "total"}`` Newton counts; status 1 when Newton (or a
    bearing solve) does not converge, 2 on contact.
    """
    rhs = _PythonRHS(model, profile, packed, dt)
    clear = np.array([a.bearing.radial_clearance for a in model.bearings])
    beta = 0.25 * (1.0 - alpha) ** 2
    gamma = 0.5 - alpha
    c_q = 1.0 / (beta * dt * dt)
    c_v = gamma / (beta * dt)
    M = model.mass
    q, v = np.array(q0, dtype=float), np.array(v0, dtype=float)
    rhs.set_step(0)
    f0, fb = rhs.net_force(0.0, q, v)
    a = np.linalg.solve(M, f0)
    times, qs, vs, forces, factors = [0.0], [q.copy()], [v.copy()], [fb], [rhs.factors()]
    status, event_time, steps = 0, np.nan, 0
    newton_max = newton_total = 0
    for step in range(n_steps):
        t, t1 = step * dt, (step + 1) * dt
        rhs.set_step(step)
        q1 = q + dt * v + 0.5 * dt * dt * a
        converged = False
        J = None
        it = 0
        try:
            f0, _ = rhs.net_force(t, q, v)
            while it < max_newton:
                it += 1
                a1 = c_q * (q1 - q - dt * v) - (0.5 - beta) / beta * a
                v1 = v + dt * ((1.0 - gamma) * a + gamma * a1)
                f1, fb = rhs.net_force(t1, q1, v1)
                R = M @ a1 - (1.0 + alpha) * f1 + alpha * f0
                if J is None:
                    J = rhs.jacobian(t1, q1, v1, c_q, c_v, alpha)
                dq = np.linalg.solve(J, -R)
                q1 = q1 + dq
                if not np.all(np.isfinite(q1)):
                    break
                if np.max(np.abs(dq)) <= newton_tolerance:
                    converged = True
                    break
        except ContactError:
            status, event_time = 2, t1
        except ConvergenceError:
            status, event_time = 1, t1
        newton_total += it
        newton_max = max(newton_max, it)
        steps = step + 1
        if status:
            break
        if not converged:
            status, event_time = (4 if not np.all(np.isfinite(q1)) else 1), t1
            break
        a1 = c_q * (q1 - q - dt * v) - (0.5 - beta) / beta * a
        v = v + dt * ((1.0 - gamma) * a + gamma * a1)
        q, a = q1, a1
        hit = bool(model.bearings) and np.max(_eccentricities(model, q, clear)) >= \
            contact_ratio
        if hit:
            status, event_time = 2, t1
        if steps % save_every == 0 or hit or steps == n_steps:
            rhs.set_step(steps)
            times.append(t1)
            qs.append(q.copy())
            vs.append(v.copy())
            forces.append(fb)
            factors.append(rhs.factors())
        if hit:
            break
    nb = len(model.bearings)
    fb_arr = np.array(forces).reshape(-1, nb, 2) if nb else np.zeros((len(times), 0, 2))
    out = (np.array(times), np.array(qs), np.array(vs), fb_arr,
           np.array(factors).reshape(len(times), -1), status, steps, event_time)
    return out, {"max": int(newton_max), "total": int(newton_total)}
