"""RK4 with film-state bearings (film-content memory, docs/design/jfo.md)."""

from __future__ import annotations

import numpy as np

from uqrotor.errors import ContactError, ConvergenceError
from uqrotor.kernels.integrators import (
    rk4_step,
    speed_profile_at,
    speed_profile_branch,
)
from uqrotor.solvers.stepper import _PythonRHS

#: methods of the film-state protocol (with ``film_memory = True``)
FILM_HOOKS = ("film_start", "film_stage_force", "film_accept")


def _has_film_memory(bearing) -> bool:
    """Does the bearing carry a film state between time steps (film-state protocol)?"""
    return bool(getattr(bearing, "film_memory", False)) and all(
        callable(getattr(bearing, name, None)) for name in FILM_HOOKS)


class _FilmModelView:
    """The model as the RK4 right-hand side sees it, with the stage forces of film-state
    bearings taken against the content of the step start (``tau`` from the step start)."""

    def __init__(self, model):
        self._model = model
        self._film = [_has_film_memory(a.bearing) for a in model.bearings]
        self.tau = 0.0

    def __getattr__(self, name):
        return getattr(self._model, name)

    def bearing_forces(self, q, v, speed) -> np.ndarray:
        out = np.empty((len(self._model.bearings), 2))
        for b, a in enumerate(self._model.bearings):
            x, y, vx, vy = a.relative_state(q, v)
            if self._film[b]:
                out[b] = a.bearing.film_stage_force(x, y, vx, vy, speed, self.tau)
            else:
                out[b] = a.bearing.force(x, y, vx, vy, speed)
        return out

    def film_forces(self, q, v, speed, tau=None) -> np.ndarray:
        """Start (``tau`` None) or accept (``tau`` > 0) the film-state bearings at ``(q, v)``;
        plain forces for the others."""
        out = np.empty((len(self._model.bearings), 2))
        for b, a in enumerate(self._model.bearings):
            x, y, vx, vy = a.relative_state(q, v)
            if not self._film[b]:
                out[b] = a.bearing.force(x, y, vx, vy, speed)
            elif tau is None:
                out[b] = a.bearing.film_start(x, y, vx, vy, speed)
            else:
                out[b] = a.bearing.film_accept(x, y, vx, vy, speed, tau)
        return out


class _FilmRHS(_PythonRHS):
    """RK4 right-hand side whose film-state bearings see ``tau = t - t_step``."""

    def __init__(self, model, profile, packed, dt):
        super().__init__(_FilmModelView(model), profile, packed, dt)
        self.t_step = 0.0

    def __call__(self, t, y):
        self.model.tau = t - self.t_step
        return super().__call__(t, y)


def _run_rotor_rk4_film(model, profile, q0, v0, dt, n_steps, save_every, contact_ratio,
                        packed):
    """RK4 with film-state bearings (film-content memory); same outputs as ``run_rotor_rk4``.

    Per step: stage 1 takes the accepted film force of the step start (no solve), stages
    2-4 solve the backward-Euler film over ``tau = dt/2, dt/2, dt`` from the content of the
    step start (the content is frozen during the stages), and the accepted end state solves
    it over ``dt`` and stores the new content (``film_accept``): 4 film solves per step, as
    the quasi-steady path. Stored bearing forces are the accepted ones. Failures end the
    run with a status (1 a film solve did not converge, 2 contact, 4 non-finite state).
    """
    n = model.n_dof
    rhs = _FilmRHS(model, profile, packed, dt)
    view = rhs.model
    prof = rhs.profile
    clear = np.array([a.bearing.radial_clearance for a in model.bearings])
    t_bound = n_steps * dt
    y = np.concatenate([q0, v0]).astype(float)
    rhs.set_step(0)
    status, event_time, steps = 0, np.nan, 0
    try:
        fb = view.film_forces(q0, v0, float(speed_profile_at(0.0, prof)[0]))
    except ContactError:
        fb, status, event_time = np.full((len(model.bearings), 2), np.nan), 2, 0.0
    except ConvergenceError:
        fb, status, event_time = np.full((len(model.bearings), 2), np.nan), 1, 0.0
    times, states, forces, factors = [0.0], [y.copy()], [fb], [rhs.factors()]
    t = 0.0
    k = 0
    while status == 0 and k < n_steps:
        rhs.set_step(k)
        rhs.t_step = t
        t_next = min((k + 1) * dt, t_bound)
        h = t_next - t
        try:
            with np.errstate(all="ignore"):
                y_new = rk4_step(rhs, t, y, h)
            if not np.all(np.isfinite(y_new)):
                status, event_time = 4, t_next
                break
            w1 = float(speed_profile_branch(t_next, rhs.t_branch, prof)[0])
            fb = view.film_forces(y_new[:n], y_new[n:], w1, tau=h)
        except ContactError:
            status, event_time = 2, t_next
            break
        except ConvergenceError:
            status, event_time = 1, t_next
            break
        t, y, k = t_next, y_new, k + 1
        steps = k
        if model.bearings:
            r = np.array([a.relative_state(y[:n], y[:n])[:2] for a in model.bearings])
            if np.max(np.hypot(r[:, 0], r[:, 1]) / clear) >= contact_ratio:
                status, event_time = 2, t
        if k % save_every == 0 or k == n_steps or status:
            rhs.set_step(k)
            times.append(t)
            states.append(y.copy())
            forces.append(fb)
            factors.append(rhs.factors())
    ys = np.array(states)
    nb = len(model.bearings)
    fb_arr = np.array(forces).reshape(-1, nb, 2) if nb else np.zeros((len(times), 0, 2))
    return (np.array(times), ys[:, :n], ys[:, n:], fb_arr,
            np.array(factors).reshape(len(times), -1), status, steps, event_time)
