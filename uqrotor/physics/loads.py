"""External loads on a rotor and prescribed speed profiles for transient analyses.

=========================  ==================================================================
name                       job
=========================  ==================================================================
``SpeedProfile``           constant speed, or a linear run-up / run-down with prescribed
                           angular acceleration; shaft angle = integral of speed
``Unbalance``              unbalance mass at a radius and phase on a DOF pair, with the
                           angular-acceleration term (de Castro et al. 2008, eq. 9)
``RotatingLoad``           transverse force rotating with the shaft, magnitude
                           ``P = magnitude + unbalance_moment * omega^2``
``K1RandomLoad``           the k-1 random load algorithm (Pietkiewicz et al. 2017, sec. 4)
                           applied to a ``RotatingLoad``; draws the factor sequence
``RandomLoadSequence``     the drawn k-1 sequence (signs, dP1 in percent, factors)
``RandomForce``            a weak broadband (Gaussian, held) force along a shaft-fixed
                           direction: the seeding perturbation of run-ups
                           (docs/design/onset.md); ``broadband_force`` makes the isotropic
                           pair at one DOF pair
``ForceSequence``          the drawn ``RandomForce`` factors
``static_force_vector``    assemble a static force vector (e.g. gravity or a side load)
=========================  ==================================================================

Frames and signs follow ``docs/design/frames.md``: global ``x`` horizontal, ``y`` up, rotation
from +x towards +y; the shaft angle ``phi(t)`` is measured from +x in the rotation sense.
Forces are in N, speeds in rad/s, angular accelerations in rad/s^2, times in s.

The unbalance force of a mass ``m`` at radius ``e`` and phase ``beta`` (angle of the mass at
``phi = 0``) follows from the acceleration of the mass point ``e (cos(psi), sin(psi))``,
``psi = phi + beta``: the force on the shaft is ::

    F = m e (omega^2 cos(psi) + alpha sin(psi),  omega^2 sin(psi) - alpha cos(psi))

(de Castro et al. 2008, eq. 9; the torsional coupling of their eq. 10 is neglected as in their
eq. 11: the speed profile is prescribed).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_finite, check_int, check_nonnegative, check_positive

__all__ = [
    "SpeedProfile",
    "Unbalance",
    "RotatingLoad",
    "K1RandomLoad",
    "RandomLoadSequence",
    "RandomForce",
    "ForceSequence",
    "broadband_force",
    "static_force_vector",
]

STANDARD_GRAVITY = 9.80665  # m/s^2
#: default seeding perturbation of rig runs: RMS broadband force per direction at every
#: journal over the rotor weight per bearing (docs/design/onset.md)
PERTURBATION_LEVEL = 1e-3
#: hold time of the perturbation draws, s (white within 1 % up to ~55 Hz from 1X)
PERTURBATION_INTERVAL = 1e-3
#: speed profiles of a rig run (``uqrotor.solvers.rig_runs.simulate_rig``)
SPEED_PROFILES = ("ramp", "steps")


# --------------------------------------------------------------------------------------------
# speed profiles
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SpeedProfile:
    """Prescribed rotor speed: a linear ramp from ``initial_speed`` that holds ``final_speed``.

    ``omega(t) = initial_speed + acceleration * t`` for ``t < ramp_end``, then
    ``final_speed``; the shaft angle is the exact integral of the speed
    (``phi(0) = initial_angle``). ``acceleration = 0`` gives constant speed.

    Parameters
    ----------
    initial_speed : float
        Speed at ``t = 0``, rad/s, >= 0.
    acceleration : float, optional
        Angular acceleration during the ramp, rad/s^2 (negative for a run-down). Default 0.
    final_speed : float, optional
        Speed held once reached, rad/s, >= 0. Required when ``acceleration != 0``.
    initial_angle : float, optional
        Shaft angle at ``t = 0``, rad. Default 0.

    Examples
    --------
    >>> p = SpeedProfile.run_up(0.0, 100.0, 50.0)     # 0 -> 100 rad/s at 50 rad/s^2
    >>> float(p.speed(1.0)), float(p.speed(3.0)), float(p.angle(2.0))
    (50.0, 100.0, 100.0)
    """

    initial_speed: float
    acceleration: float = 0.0
    final_speed: float | None = None
    initial_angle: float = 0.0

    def __post_init__(self) -> None:
        w0 = check_nonnegative("initial_speed", self.initial_speed, "rad/s")
        a = check_finite("acceleration", self.acceleration, "rad/s^2")
        check_finite("initial_angle", self.initial_angle, "rad")
        if a == 0.0:
            w1 = w0 if self.final_speed is None else check_nonnegative(
                "final_speed", self.final_speed, "rad/s")
            if w1 != w0:
                raise InvalidInputError(
                    f"final_speed must equal initial_speed ({w0} rad/s) when acceleration is 0,"
                    f" got {self.final_speed}")
        else:
            if self.final_speed is None:
                raise InvalidInputError(
                    "final_speed must be given (rad/s) when acceleration is non-zero, got None")
            w1 = check_nonnegative("final_speed", self.final_speed, "rad/s")
            if (w1 - w0) * a < 0.0:
                raise InvalidInputError(
                    f"final_speed must lie in the direction of the acceleration ({a} rad/s^2) "
                    f"from initial_speed {w0} rad/s, got {w1}")
        object.__setattr__(self, "initial_speed", w0)
        object.__setattr__(self, "acceleration", a)
        object.__setattr__(self, "final_speed", w1)
        object.__setattr__(self, "initial_angle", float(self.initial_angle))

    # constructors --------------------------------------------------------------------------
    @classmethod
    def constant(cls, speed: float, initial_angle: float = 0.0) -> SpeedProfile:
        """Constant speed ``speed`` (rad/s)."""
        return cls(speed, 0.0, None, initial_angle)

    @classmethod
    def run_up(cls, initial_speed: float, final_speed: float, acceleration: float,
               initial_angle: float = 0.0) -> SpeedProfile:
        """Linear run-up (or run-down) between two speeds (rad/s) at ``|acceleration|``."""
        a = check_positive("|acceleration|", abs(check_finite("acceleration", acceleration)),
                           "rad/s^2")
        sign = 1.0 if float(final_speed) >= float(initial_speed) else -1.0
        return cls(initial_speed, sign * a, final_speed, initial_angle)

    run_down = run_up

    @classmethod
    def from_duration(cls, initial_speed: float, final_speed: float, duration: float,
                      initial_angle: float = 0.0) -> SpeedProfile:
        """Linear ramp between two speeds (rad/s) over ``duration`` (s)."""
        d = check_positive("duration", duration, "s")
        if float(final_speed) == float(initial_speed):
            return cls.constant(initial_speed, initial_angle)
        return cls(initial_speed, (float(final_speed) - float(initial_speed)) / d, final_speed,
                   initial_angle)

    # evaluation ----------------------------------------------------------------------------
    @property
    def ramp_end(self) -> float:
        """Time at which ``final_speed`` is reached, s (0 for a constant speed)."""
        if self.acceleration == 0.0:
            return 0.0
        return (self.final_speed - self.initial_speed) / self.acceleration

    def as_array(self) -> np.ndarray:
        """``[initial_speed, acceleration, ramp_end, initial_angle]`` for the numba kernels."""
        return np.array([self.initial_speed, self.acceleration, self.ramp_end,
                         self.initial_angle])

    def speed(self, time):
        """Speed at ``time`` (s), rad/s."""
        t = np.asarray(time, dtype=float)
        return np.where(t < self.ramp_end, self.initial_speed + self.acceleration * t,
                        self.final_speed)

    def angular_acceleration(self, time):
        """Angular acceleration at ``time`` (s), rad/s^2."""
        t = np.asarray(time, dtype=float)
        return np.where(t < self.ramp_end, self.acceleration, 0.0)

    def angle(self, time):
        """Shaft angle at ``time`` (s), rad (exact integral of :meth:`speed`)."""
        t = np.asarray(time, dtype=float)
        te = self.ramp_end
        tr = np.minimum(t, te)
        return (self.initial_angle + self.initial_speed * tr + 0.5 * self.acceleration * tr ** 2
                + self.final_speed * np.maximum(t - te, 0.0))


# --------------------------------------------------------------------------------------------
# unbalance and rotating loads
# --------------------------------------------------------------------------------------------
def _check_dof(name: str, value) -> int:
    return check_int(name, value, minimum=0)


@dataclass(frozen=True)
class Unbalance:
    """An unbalance mass on a rotor DOF pair.

    Parameters
    ----------
    mass : float
        Unbalance mass m, kg, >= 0.
    radius : float
        Radius e of the mass from the shaft axis, m, >= 0.
    phase : float
        Angle of the mass from +x (rotation sense) when the shaft angle is 0, rad.
    dof_x, dof_y : int
        Indices of the x and y translation DOFs the force acts on.

    Examples
    --------
    >>> u = Unbalance(1e-3, 0.1, 0.0, 0, 1)
    >>> [round(float(f), 6) for f in u.force(0.0, 100.0, 0.0)]
    [1.0, 0.0]
    """

    mass: float
    radius: float
    phase: float
    dof_x: int
    dof_y: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", check_nonnegative("mass", self.mass, "kg"))
        object.__setattr__(self, "radius", check_nonnegative("radius", self.radius, "m"))
        object.__setattr__(self, "phase", check_finite("phase", self.phase, "rad"))
        object.__setattr__(self, "dof_x", _check_dof("dof_x", self.dof_x))
        object.__setattr__(self, "dof_y", _check_dof("dof_y", self.dof_y))
        if self.dof_x == self.dof_y:
            raise InvalidInputError(f"dof_y must differ from dof_x ({self.dof_x}), got "
                                    f"{self.dof_y}")

    @property
    def moment(self) -> float:
        """Unbalance moment ``m e``, kg m."""
        return self.mass * self.radius

    def force(self, angle, speed, acceleration):
        """Force on the shaft (N) at shaft angle (rad), speed (rad/s), acceleration (rad/s^2).

        Returns ``(Fx, Fy)``, arrays broadcast from the inputs (eq. 9 of de Castro 2008).
        """
        psi = np.asarray(angle, dtype=float) + self.phase
        w2 = np.asarray(speed, dtype=float) ** 2
        a = np.asarray(acceleration, dtype=float)
        me = self.moment
        return me * (w2 * np.cos(psi) + a * np.sin(psi)), me * (w2 * np.sin(psi) - a * np.cos(psi))


@dataclass(frozen=True)
class RotatingLoad:
    """Transverse force rotating with the shaft: ``P (cos(phi + phase), sin(phi + phase))``.

    The magnitude is ``P = magnitude + magnitude_per_speed * omega + unbalance_moment *
    omega^2`` (N): a constant force, a centrifugal-like force (the base force of Pietkiewicz
    et al. 2017: 0.0257 kg at 0.18 m, ``unbalance_moment = 0.0257 * 0.18``), a force growing
    with the speed (the shaft damping on a residual bow's rotation,
    :func:`uqrotor.solvers.transient.model.bow_rotating_loads`), or a sum.

    Parameters
    ----------
    dof_x, dof_y : int
        DOFs the force acts on.
    magnitude : float, optional
        Speed-independent part of P, N, >= 0. Default 0.
    unbalance_moment : float, optional
        Coefficient of ``omega^2``, kg m, >= 0. Default 0.
    phase : float, optional
        Angle of the force at shaft angle 0, rad. Default 0.
    magnitude_per_speed : float, optional
        Coefficient of ``omega``, N s/rad, >= 0. Default 0.
    """

    dof_x: int
    dof_y: int
    magnitude: float = 0.0
    unbalance_moment: float = 0.0
    phase: float = 0.0
    magnitude_per_speed: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "dof_x", _check_dof("dof_x", self.dof_x))
        object.__setattr__(self, "dof_y", _check_dof("dof_y", self.dof_y))
        if self.dof_x == self.dof_y:
            raise InvalidInputError(f"dof_y must differ from dof_x ({self.dof_x}), got "
                                    f"{self.dof_y}")
        object.__setattr__(self, "magnitude", check_nonnegative("magnitude", self.magnitude, "N"))
        object.__setattr__(self, "unbalance_moment", check_nonnegative(
            "unbalance_moment", self.unbalance_moment, "kg m"))
        object.__setattr__(self, "phase", check_finite("phase", self.phase, "rad"))
        object.__setattr__(self, "magnitude_per_speed", check_nonnegative(
            "magnitude_per_speed", self.magnitude_per_speed, "N s/rad"))

    @classmethod
    def pietkiewicz2017(cls, dof_x: int, dof_y: int, phase: float = 0.0) -> RotatingLoad:
        """The base force of Pietkiewicz et al. (2017), sec. 4: 0.0257 kg at 0.18 m."""
        return cls(dof_x, dof_y, 0.0, 0.0257 * 0.18, phase)

    def base_magnitude(self, speed):
        """Deterministic magnitude P at ``speed`` (rad/s), N."""
        w = np.asarray(speed, dtype=float)
        return self.magnitude + (self.magnitude_per_speed + self.unbalance_moment * w) * w

    def force(self, angle, speed, factor=1.0):
        """Force (Fx, Fy) in N at shaft angle (rad) and speed (rad/s), times ``factor``."""
        p = self.base_magnitude(speed) * np.asarray(factor, dtype=float)
        psi = np.asarray(angle, dtype=float) + self.phase
        return p * np.cos(psi), p * np.sin(psi)


@dataclass(frozen=True)
class RandomLoadSequence:
    """A drawn k-1 sequence: one entry per update interval.

    Attributes
    ----------
    sign : ndarray of int
        Drawn signs, +1 or -1.
    delta_percent : ndarray
        Drawn ``dP1`` in percent, in ``[0, max_percent]``.
    factor : ndarray
        ``P_rand / P = 1 + sign * dP1 / 100``.
    update_interval : float
        Time between updates, s; entry ``k`` applies on ``[k, k+1) * update_interval``.
    """

    sign: np.ndarray
    delta_percent: np.ndarray
    factor: np.ndarray
    update_interval: float

    def factor_at(self, time):
        """Factor applied at ``time`` (s); the last entry is held beyond the sequence."""
        k = np.floor(np.asarray(time, dtype=float) / self.update_interval + 1e-9).astype(int)
        return self.factor[np.clip(k, 0, self.factor.size - 1)]


@dataclass(frozen=True)
class K1RandomLoad:
    """The k-1 random load algorithm of Pietkiewicz, Banaszek & Zywica (2017), sec. 4.

    At every update (every time step in the paper): 1) draw a sign +1 or -1 (equal
    probability); 2) draw ``dP1`` uniformly in ``[0, max_percent]`` (paper: 20);
    3) ``dP = sign * dP1 / 100 * P``; 4) ``P_rand = P + dP``. ``P`` is the deterministic
    magnitude of ``load`` at the current speed, so ``P_rand / P`` lies in
    ``[1 - max_percent/100, 1 + max_percent/100]`` (0.8 to 1.2 in the paper).

    Parameters
    ----------
    load : RotatingLoad
        The deterministic rotating force P.
    max_percent : float, optional
        Upper end of ``dP1``, percent, in [0, 100]. Default 20.
    update_interval : float or None, optional
        Time between draws, s. ``None`` (default) draws at every integrator time step.

    Examples
    --------
    >>> k1 = K1RandomLoad(RotatingLoad.pietkiewicz2017(0, 1))
    >>> seq = k1.draw(1000, np.random.default_rng(1), update_interval=1e-4)
    >>> bool(seq.factor.min() >= 0.8 and seq.factor.max() <= 1.2)
    True
    """

    load: RotatingLoad
    max_percent: float = 20.0
    update_interval: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.load, RotatingLoad):
            raise InvalidInputError(f"load must be a RotatingLoad, got {self.load!r}")
        mp = check_nonnegative("max_percent", self.max_percent, "percent")
        if mp > 100.0:
            raise InvalidInputError(f"max_percent must be in [0, 100] percent, got {mp}")
        object.__setattr__(self, "max_percent", mp)
        if self.update_interval is not None:
            object.__setattr__(self, "update_interval",
                               check_positive("update_interval", self.update_interval, "s"))

    def n_updates(self, duration: float, time_step: float) -> tuple[int, float]:
        """Number of draws needed for ``duration`` (s) and the interval used (s)."""
        interval = time_step if self.update_interval is None else self.update_interval
        return int(math.floor(duration / interval + 1e-9)) + 1, interval

    def draw(self, n_updates: int, rng: np.random.Generator, *,
             update_interval: float) -> RandomLoadSequence:
        """Draw ``n_updates`` k-1 factors with ``rng`` (a seeded ``numpy.random.Generator``).

        Draw order per update: the sign, then ``dP1`` (vectorised: all signs, then all
        ``dP1``), so a given generator state always gives the same sequence.
        """
        n = check_int("n_updates", n_updates, minimum=1)
        if not isinstance(rng, np.random.Generator):
            raise InvalidInputError(f"rng must be a numpy.random.Generator, got {rng!r}")
        dt = check_positive("update_interval", update_interval, "s")
        sign = np.where(rng.integers(0, 2, size=n) == 1, 1, -1).astype(np.int8)
        delta = rng.uniform(0.0, self.max_percent, size=n)
        return RandomLoadSequence(sign=sign, delta_percent=delta,
                                  factor=1.0 + sign * delta / 100.0, update_interval=dt)


@dataclass(frozen=True)
class ForceSequence:
    """Drawn :class:`RandomForce` factors: entry ``k`` applies on ``[k, k+1) *
    update_interval`` (s); ``factor`` are standard normal draws."""

    factor: np.ndarray
    update_interval: float


@dataclass(frozen=True)
class RandomForce:
    """A weak broadband force: ``load.magnitude * g_k`` along the shaft-fixed direction of
    ``load`` (angle ``phi(t) + load.phase``), ``g_k ~ N(0, 1)`` independent, each held for
    ``update_interval``.

    Two of them at phases 0 and pi/2 on one DOF pair (:func:`broadband_force`) make the
    complex force ``F_x + i F_y = sigma (g_1 + i g_2) exp(i phi)``: circular Gaussian, the
    same in every direction, RMS ``sigma`` per direction, white up to ~``0.1 /
    update_interval`` (hold spectrum ``sigma^2 tau sinc^2(pi (f - f_run) tau)`` per direction,
    N^2/Hz two-sided, centred on the running frequency because the direction turns with the
    shaft). It is the seeding perturbation of the run-ups (docs/design/onset.md): it keeps
    every mode excited at a small stationary level, so an unstable mode grows from a stated
    level, not from round-off.

    Parameters
    ----------
    load : RotatingLoad
        DOF pair, RMS force ``magnitude`` (N, > 0) and ``phase``; ``unbalance_moment`` must
        be 0.
    update_interval : float
        Hold time of each draw, s (> 0).
    """

    load: RotatingLoad
    update_interval: float

    def __post_init__(self) -> None:
        if not isinstance(self.load, RotatingLoad):
            raise InvalidInputError(f"load must be a RotatingLoad, got {self.load!r}")
        check_positive("load.magnitude (RMS force)", self.load.magnitude, "N")
        if self.load.unbalance_moment != 0.0:
            raise InvalidInputError(f"load.unbalance_moment must be 0 for a RandomForce, got "
                                    f"{self.load.unbalance_moment}")
        object.__setattr__(self, "update_interval",
                           check_positive("update_interval", self.update_interval, "s"))

    def n_updates(self, duration: float, time_step: float) -> tuple[int, float]:
        """Number of draws for ``duration`` (s) and the interval used (s; ``time_step`` is
        not used: the hold time is the force's own)."""
        del time_step
        return int(math.floor(duration / self.update_interval + 1e-9)) + 1, \
            self.update_interval

    def draw(self, n_updates: int, rng: np.random.Generator, *,
             update_interval: float) -> ForceSequence:
        """Draw ``n_updates`` standard normal factors with ``rng``."""
        n = check_int("n_updates", n_updates, minimum=1)
        if not isinstance(rng, np.random.Generator):
            raise InvalidInputError(f"rng must be a numpy.random.Generator, got {rng!r}")
        return ForceSequence(factor=rng.standard_normal(n),
                             update_interval=check_positive("update_interval",
                                                            update_interval, "s"))


def broadband_force(dof_x: int, dof_y: int, rms: float,
                    update_interval: float) -> tuple[RandomForce, RandomForce]:
    """The isotropic broadband force at one DOF pair: two :class:`RandomForce` at phases 0
    and pi/2, RMS ``rms`` (N) per direction, held ``update_interval`` (s).

    Examples
    --------
    >>> a, b = broadband_force(0, 1, 2.0, 1e-3)
    >>> a.load.magnitude, round(b.load.phase, 4)
    (2.0, 1.5708)
    """
    return (RandomForce(RotatingLoad(dof_x, dof_y, rms, 0.0, 0.0), update_interval),
            RandomForce(RotatingLoad(dof_x, dof_y, rms, 0.0, 0.5 * math.pi), update_interval))


def static_force_vector(n_dof: int, entries: Iterable[tuple[int, float]] | dict) -> np.ndarray:
    """Static force vector of length ``n_dof`` (N) from ``(dof, value)`` pairs (summed).

    Examples
    --------
    >>> static_force_vector(4, {1: -10.0, 3: -10.0})
    array([  0., -10.,   0., -10.])
    """
    n = check_int("n_dof", n_dof, minimum=1)
    f = np.zeros(n)
    items = entries.items() if isinstance(entries, dict) else entries
    for dof, value in items:
        d = check_int("dof", dof, minimum=0)
        if d >= n:
            raise InvalidInputError(f"dof must be < n_dof ({n}), got {d}")
        f[d] += check_finite(f"force at dof {d}", value, "N")
    return f
