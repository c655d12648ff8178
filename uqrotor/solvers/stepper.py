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

from collections.abc import Callable

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.kernels.integrators import rk4_step
from uqrotor.validation import check_finite, check_positive

__all__ = ["TimeStepper", "RK4Stepper", "STEPPERS"]

EventFunction = Callable[[float, np.ndarray], "tuple[int, str] | None"]


class TimeStepper:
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

    def _step_impl(self) -> tuple[bool, str]:
        raise NotImplementedError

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
