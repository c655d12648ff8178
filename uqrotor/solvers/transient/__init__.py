"""Nonlinear transient of a rotor on fluid-film bearings, bearing forces at every step/stage.

Modules: ``model`` (TransientModel, attachments, builders, ShortBearing), ``run``
(simulate_transient and the numba drivers), ``film_state`` (the RK4 path of film-state
bearings), ``result`` (TransientResult and its dataset).

=============================  ===============================================================
name                           job
=============================  ===============================================================
``TransientModel``             matrices ``M, K, C, G`` + bearings (journal and housing DOFs)
                               + loads; ``from_matrices``, ``from_system`` (RotorSystem)
``ShortBearing``               closed-form short (Ocvirk) bearing with the bearing protocol;
                               selects the numba path
``rigid_rotor``                4-DOF rigid rotor on two bearings (tests, Lund's criterion)
``jeffcott_rotor``             6-DOF Jeffcott rotor: disk on a massless shaft, two journals
``simulate_transient``         fixed-step RK4 (default) or implicit HHT-alpha, from an
                               equilibrium or a given state
``TransientResult``            histories, status/message/success, events -> ``xr.Dataset``
=============================  ===============================================================

Equation of motion (``n`` DOFs, SI units)::

    M q'' + (C + omega(t) G) q' + K q = f_static + f_unbalance + f_rotating + sum f_bearing

Two paths compute the same thing: numba loops
(:mod:`uqrotor.kernels.integrators`) when every bearing is closed-form short
(``short_bearing_parameters()`` as :class:`ShortBearing`, or ``JournalBearing(model='short')``),
and Python loops (:mod:`uqrotor.solvers.stepper`) for any object with
``force(x, y, vx, vy, speed) -> (Fx, Fy)`` and ``radial_clearance`` (the finite-length
``JournalBearing``; HHT also needs ``coefficients_at``). Status codes: 0 finished, 1 not
converged (bearing solve or HHT Newton), 2 contact (eccentricity ratio >= ``contact_ratio``,
default 0.98), 4 non-finite state. See docs/design/transient.md.

Film-state protocol (optional): a bearing with ``film_memory = True`` and the methods
``film_start(x, y, vx, vy, speed)``, ``film_stage_force(x, y, vx, vy, speed, tau)`` and
``film_accept(x, y, vx, vy, speed, tau)`` (``JournalBearing(cavitation='jfo',
film_memory=True)``: the transient mass-conserving film, docs/design/jfo.md) is stepped by
RK4 with its film content frozen at the step start during the stages (``tau`` the stage's
time from the step start) and advanced on acceptance; bearings without it are untouched.
"""

from uqrotor.solvers.transient.model import (
    BearingAttachment,
    ShortBearing,
    StaticState,
    TransientModel,
    jeffcott_rotor,
    rigid_rotor,
)
from uqrotor.solvers.transient.result import TransientResult
from uqrotor.solvers.transient.run import (
    INTEGRATORS,
    METHODS,
    STATUS_MESSAGES,
    simulate_transient,
)

__all__ = [
    "ShortBearing",
    "BearingAttachment",
    "TransientModel",
    "StaticState",
    "TransientResult",
    "rigid_rotor",
    "jeffcott_rotor",
    "simulate_transient",
    "METHODS",
    "INTEGRATORS",
    "STATUS_MESSAGES",
]
