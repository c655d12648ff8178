"""Linear analyses at the kinetostatic equilibrium: modes, Campbell, stability, unbalance.

At spin speed ``Omega`` the bearings are linearised at the equilibrium (``K_b``, ``C_b``,
speed-dependent) and the first-order form of
``M q'' + (C + C_b + Omega G) q' + (K + K_b) q = f`` is solved as the eigenproblem of ::

    A = [[0, I], [-M^-1 (K + K_b), -M^-1 (C + C_b + Omega G)]].

Underdamped eigenvalues ``lambda = -zeta w_n + i w_d`` (``Im > 0``) are the modes, sorted by
``w_d``. Critical speeds are the speeds where the damped natural frequency of a lightly damped
mode (``zeta <= 0.2``, :data:`CRITICAL_DAMPING_LIMIT`) equals the running speed (1X); the
stability threshold is the lowest speed where the largest real part of all
eigenvalues crosses zero (bracketed on the speed grid, refined by ``scipy.optimize.brentq``);
its whirl frequency is the imaginary part of that eigenvalue.

Performance (issue 5 sec. 10; results unchanged to round-off): within one Campbell/threshold
call the speed-independent matrices (``M``, ``K``, ``C``, ``G``, static force) are assembled
once (:class:`_CachedSystem`); the Campbell points compute eigenvalues only (LAPACK ``geev``
without vectors, ~1.6x cheaper) and the whirl direction of the kept modes from one inverse
iteration each on the n x n quadratic pencil (falling back to the full ``eig`` when two kept
frequencies nearly coincide, where the whirl of a degenerate pair is not defined by the
eigenvalues); the ``brentq`` evaluations need eigenvalues only and reuse the evaluation at
the returned root.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from uqrotor.errors import ConvergenceError, EquilibriumError, InvalidInputError
from uqrotor.physics.system import RotorSystem
from uqrotor.solvers.equilibrium import solve_equilibrium
from uqrotor.solvers.results import (
    CampbellResult,
    EquilibriumResult,
    ModalResult,
    StabilityResult,
    UnbalanceResult,
)
from uqrotor.validation import check_array_finite, check_finite, check_int

__all__ = [
    "linearized_matrices",
    "modal_analysis",
    "campbell_diagram",
    "critical_speeds",
    "CRITICAL_DAMPING_LIMIT",
    "stability_threshold",
    "unbalance_response",
]

#: |Re| below this fraction of the largest |lambda| counts as zero (rigid-body, undamped)
_REAL_TOL = 1e-9


class _CachedSystem:
    """Read-only view of a :class:`RotorSystem` whose speed-independent matrices and static
    force are assembled once (copies are handed out, so callers may modify them); every
    other attribute is the system's own. Valid while the system is not modified, i.e.
    within one analysis call."""

    _CACHED = ("mass_matrix", "stiffness_matrix", "damping_matrix", "gyroscopic_matrix",
               "speed_stiffness_matrix", "static_force")

    def __init__(self, system: RotorSystem):
        self._system = system
        self._memo: dict[str, np.ndarray] = {}

    def __getattr__(self, name: str):
        if name in _CachedSystem._CACHED:
            memo = self._memo
            if name not in memo:
                memo[name] = getattr(self._system, name)()
            value = memo[name]
            return lambda: value.copy()
        return getattr(self._system, name)


def _cached(system):
    return system if isinstance(system, _CachedSystem) else _CachedSystem(system)


@dataclass(frozen=True)
class LinearizedBearings:
    """Bearing coefficients at one speed, given rather than solved (bearing tables).

    ``stiffness``/``damping``: one 2x2 array per bearing, global frame; ``displacement`` is
    None (no kinetostatic state behind them).
    """

    stiffness: list
    damping: list
    displacement: None = None


def _equilibrium(system: RotorSystem, speed: float, initial=None):
    """Kinetostatic equilibrium at ``speed``, or the system's own linearised bearings.

    A system object may provide ``linearized_bearings(speed) -> (stiffness list, damping
    list)`` (e.g. :class:`uqrotor.campaign.models.rotor.BearingTables`: coefficients
    interpolated from Sommerfeld-number tables); the modal analyses then use those instead of
    solving the equilibrium with the nonlinear bearings.
    """
    if not system.bearings:
        return None
    provider = getattr(system, "linearized_bearings", None)
    if provider is not None:
        k, c = provider(speed)
        return LinearizedBearings(list(k), list(c))
    return solve_equilibrium(system, speed, initial=initial)


def linearized_matrices(system: RotorSystem, speed: float,
                        equilibrium: EquilibriumResult | None = None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return ``(M, C_total, K_total)`` at ``speed`` (rad/s), bearings linearised.

    ``C_total = C + C_b + speed G`` and ``K_total = K + K_b`` with the bearing coefficients at
    ``equilibrium`` (solved here when not given): 4x4 film blocks over (x, y, tilt_x, tilt_y)
    on the journal's (x, y, rot_x, rot_y) for moment-coupled bearings
    (:data:`uqrotor.physics.system.FILM_FROM_ROTOR`), 2x2 on (x, y) otherwise.
    """
    m = system.mass_matrix()
    c = system.damping_matrix() + speed * system.gyroscopic_matrix()
    k = system.stiffness_matrix() + speed * system.speed_stiffness_matrix()
    if system.bearings:
        eq = equilibrium if equilibrium is not None else _equilibrium(system, speed)
        # 4x4 film blocks (x, y, tilt_x, tilt_y) for moment-coupled bearings, else 2x2
        ks, cs = (eq.bearing_blocks() if hasattr(eq, "bearing_blocks")
                  else (list(eq.stiffness), list(eq.damping)))
        c = c + system.scatter_bearing_matrices(cs)
        k = k + system.scatter_bearing_matrices(ks)
    return m, c, k


def _whirl(vec: np.ndarray, n_nodes: int) -> str:
    t = vec[: 4 * n_nodes].reshape(n_nodes, 4)
    s = np.sum(np.imag(np.conj(t[:, 0]) * t[:, 1]))
    # x = Re(X e^{iwt}), y = Re(Y e^{iwt}) turns from +x to +y when Im(conj(X) Y) < 0
    return "forward" if s < 0 else "backward"


def _state_matrix(m, c, k) -> np.ndarray:
    n = m.shape[0]
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :] = -np.linalg.solve(m, np.hstack((k, c)))  # one factorisation of M for both
    return a


def _eig(m, c, k):
    n = m.shape[0]
    lam, vec = scipy.linalg.eig(_state_matrix(m, c, k))
    return lam, vec[:n]


def _eigvals(m, c, k) -> np.ndarray:
    return scipy.linalg.eigvals(_state_matrix(m, c, k), check_finite=False)


#: kept damped frequencies closer than this (relative) count as degenerate: full eig
_DEGENERATE = 1e-6


def _campbell_point(system, speed: float, n_modes: int, eq) -> tuple[np.ndarray, list, float]:
    """Eigenvalues, whirl labels and max real part of the ``n_modes`` kept modes at
    ``speed``: :func:`modal_analysis` without mode shapes (eigenvalues only; whirl from one
    inverse iteration per kept mode)."""
    m, c, k = linearized_matrices(system, speed, eq)
    a = _state_matrix(m, c, k)
    lam = scipy.linalg.eigvals(a, check_finite=False)
    scale = np.max(np.abs(lam))
    max_re = float(np.max(lam.real)) if lam.size else float("nan")
    if abs(max_re) < _REAL_TOL * scale:
        max_re = 0.0
    under = np.where(lam.imag > _REAL_TOL * scale)[0]
    srt = under[np.argsort(lam.imag[under])]
    order = srt[:n_modes]
    w = lam.imag[srt[: n_modes + 1]]
    if w.size > 1 and np.min(np.diff(w)) <= _DEGENERATE * scale:
        res = modal_analysis(system, speed, n_modes, equilibrium=eq)
        return res.eigenvalues, list(res.whirl), res.max_real_part
    n = m.shape[0]
    nn = system.rotor.n_nodes
    b = np.cos(np.arange(n) * 0.7) + 1j * np.sin(np.arange(n) * 1.3)
    whirl = []
    for j in order:
        # inverse iteration on the quadratic pencil: (s^2 M + s C + K)^-1 b is dominated by
        # the eigenvector x_j of the eigenvalue nearest s (residue of the resolvent), here
        # shifted off lambda_j by round-off so the matrix stays regular
        sj = lam[j] * (1.0 + 1e-12)
        v = np.linalg.solve((sj * sj) * m + sj * c + k, b)
        whirl.append(_whirl(v, nn))
    return lam[order], whirl, max_re


def modal_analysis(system: RotorSystem, speed: float, n_modes: int = 6, *,
                   equilibrium: EquilibriumResult | None = None) -> ModalResult:
    """Damped modes at spin ``speed`` (rad/s) about the kinetostatic equilibrium.

    Parameters
    ----------
    system : RotorSystem
    speed : float
        rad/s.
    n_modes : int
        Number of underdamped modes kept (lowest damped natural frequencies).
    equilibrium : EquilibriumResult, optional
        Reuse a solved equilibrium (else solved here when the system has bearings).

    Returns
    -------
    ModalResult

    Examples
    --------
    >>> from uqrotor.physics.rotor import Material, Rotor, ShaftElement, SpringSupport
    >>> from uqrotor.physics.system import RotorSystem
    >>> steel = Material(2.1e11, 7850.0, poisson_ratio=0.3)
    >>> s = RotorSystem(Rotor([ShaftElement(0.25, 0.05, steel)] * 4),
    ...                 supports=[SpringSupport("a", 0, 1e7), SpringSupport("b", 4, 1e7)])
    >>> res = modal_analysis(s, speed=0.0, n_modes=2)
    >>> [round(float(f), 1) for f in res.natural_frequency]
    [90.1, 90.1]
    """
    speed = check_finite("speed", speed, "rad/s")
    check_int("n_modes", n_modes, 1)
    m, c, k = linearized_matrices(system, speed, equilibrium)
    lam, vec = _eig(m, c, k)
    scale = np.max(np.abs(lam))
    max_re = float(np.max(lam.real)) if lam.size else float("nan")
    if abs(max_re) < _REAL_TOL * scale:
        max_re = 0.0
    under = np.where(lam.imag > _REAL_TOL * scale)[0]
    order = under[np.argsort(lam.imag[under])][:n_modes]
    nn = system.rotor.n_nodes
    shapes = vec[:, order].T.copy()
    for i in range(shapes.shape[0]):
        t = shapes[i, : 4 * nn].reshape(nn, 4)[:, :2].ravel()
        j = int(np.argmax(np.abs(t)))
        ref = t[j] if abs(t[j]) > 0 else shapes[i, np.argmax(np.abs(shapes[i]))]
        shapes[i] /= ref
    whirl = [_whirl(v, nn) for v in shapes]
    return ModalResult(speed=speed, eigenvalues=lam[order], mode_shapes=shapes, whirl=whirl,
                       max_real_part=max_re, n_nodes=nn)


def _speeds(speeds) -> np.ndarray:
    s = check_array_finite("speeds", speeds)
    if s.ndim != 1 or s.size < 1 or np.any(np.diff(s) <= 0):
        raise InvalidInputError(f"speeds must be a 1-D increasing array (rad/s), got {speeds!r}")
    return s


def campbell_diagram(system: RotorSystem, speeds, n_modes: int = 6, *,
                     config_text: str = "") -> CampbellResult:
    """Modes over ``speeds`` (rad/s, increasing), equilibria warm-started speed to speed.

    A speed whose equilibrium fails gets NaN eigenvalues and sets ``status`` 1 with the
    speed in ``message`` (the other speeds are kept).
    """
    s = _speeds(speeds)
    system = _cached(system)
    lam = np.full((s.size, n_modes), np.nan + 1j * np.nan)
    whirl = np.full((s.size, n_modes), "", dtype=object)
    max_re = np.full(s.size, np.nan)
    status, failed = 0, []
    q0 = None
    for i, w in enumerate(s):
        try:
            eq = _equilibrium(system, w, q0)
        except EquilibriumError:
            status = 1
            failed.append(w)
            q0 = None
            continue
        if eq is not None:
            q0 = eq.displacement
        ev, wh, mr = _campbell_point(system, w, n_modes, eq)
        nm = ev.size
        lam[i, :nm] = ev
        whirl[i, :nm] = wh
        max_re[i] = mr
    msg = "ok" if not failed else f"equilibrium failed at speeds {failed} rad/s"
    return CampbellResult(s, lam, whirl.astype(str), max_re, status, msg, config_text)


#: largest damping ratio of a mode whose 1X crossing is a critical speed: amplification
#: factor AF = 1 / (2 zeta) >= 2.5, below which API 684 calls a mode critically damped (its
#: unbalance response has no resonance peak to keep away from); docs/design/rotor_model.md
CRITICAL_DAMPING_LIMIT = 0.2


def critical_speeds(campbell: CampbellResult, *,
                    max_damping_ratio: float = CRITICAL_DAMPING_LIMIT,
                    return_damping: bool = False):
    """Speeds (rad/s) where a lightly damped mode's damped natural frequency crosses 1X.

    Linear interpolation of ``w_d(Omega) - Omega`` between grid speeds, per mode index; the
    damping ratio ``zeta = -Re(lambda) / |lambda|`` is interpolated to the crossing the same
    way, and crossings with ``zeta > max_damping_ratio`` (heavily damped film modes, e.g. the
    near-critically damped journal modes of a rotor on stiff shaft sections, whose response
    shows no peak) are dropped.

    Parameters
    ----------
    campbell : CampbellResult
    max_damping_ratio : float, optional
        Cut-off, default :data:`CRITICAL_DAMPING_LIMIT` (0.2: amplification factor 2.5).
    return_damping : bool, optional
        Also return the damping ratio at each crossing.

    Returns
    -------
    ndarray, or (ndarray, ndarray) with ``return_damping``
        Sorted critical speeds, rad/s (and their damping ratios).
    """
    zmax = check_finite("max_damping_ratio", max_damping_ratio)
    if zmax <= 0.0:
        raise InvalidInputError(f"max_damping_ratio must be > 0, got {max_damping_ratio}")
    s = campbell.speeds
    lam = campbell.eigenvalues
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = -lam.real / np.abs(lam)
    out = []
    for j in range(lam.shape[1]):
        g = lam[:, j].imag - s
        for i in range(s.size - 1):
            a, b = g[i], g[i + 1]
            if np.isfinite(a) and np.isfinite(b) and a > 0 >= b:
                f = a / (a - b)
                z = zeta[i, j] + f * (zeta[i + 1, j] - zeta[i, j])
                if z <= zmax:
                    out.append((s[i] + (s[i + 1] - s[i]) * f, z))
    out.sort()
    speeds = np.array([v for v, _ in out])
    if return_damping:
        return speeds, np.array([z for _, z in out])
    return speeds


def _max_real(system: RotorSystem, speed: float, q0=None) -> tuple[float, complex, np.ndarray]:
    eq = _equilibrium(system, speed, q0)
    m, c, k = linearized_matrices(system, speed, eq)
    lam = _eigvals(m, c, k)
    i = int(np.argmax(lam.real))
    re = lam.real[i]
    if abs(re) < _REAL_TOL * np.max(np.abs(lam)):
        re = 0.0
    return float(re), complex(lam[i]), (eq.displacement if eq is not None else None)


def stability_threshold(system: RotorSystem, speeds, n_modes: int = 6, *,
                        xtol: float = 1e-6, config_text: str = "") -> StabilityResult:
    """Stability threshold speed, whirl frequency and critical speeds over ``speeds``.

    Parameters
    ----------
    system : RotorSystem
    speeds : array_like
        Increasing speed grid, rad/s; the threshold is bracketed on it and refined by
        ``brentq`` to a relative ``xtol``.
    n_modes : int
        Modes kept in the Campbell data (critical speeds are searched among ``n_modes`` plus
        two per journal bearing).

    Returns
    -------
    StabilityResult
        ``threshold_speed`` NaN (message "stable over ...") when no eigenvalue crosses
        into the right half plane on the grid; "unstable at the lowest speed" when the
        first grid speed is already unstable (threshold then NaN, ``status`` 4).
    """
    system = _cached(system)
    # the critical speeds come from a Campbell with two extra modes per journal bearing: its
    # heavily damped journal modes (dropped by critical_speeds) sit among the lowest damped
    # frequencies and would otherwise push lightly damped modes out of the n_modes kept
    # (a three-bearing rotor with n_modes = 4 kept no lightly damped mode at all)
    n_extra = 2 * len(getattr(system, "bearings", ()) or ())
    wide = campbell_diagram(system, speeds, n_modes + n_extra, config_text=config_text)
    crit, crit_zeta = critical_speeds(wide, return_damping=True)
    camp = CampbellResult(wide.speeds, wide.eigenvalues[:, :n_modes], wide.whirl[:, :n_modes],
                          wide.max_real_part, wide.status, wide.message, wide.config_text)
    s = camp.speeds
    mr = camp.max_real_part
    idx = np.where(np.isfinite(mr) & (mr > 0))[0]
    if idx.size == 0:
        return StabilityResult(np.nan, np.nan, crit, camp, status=camp.status,
                               message=f"stable over {s[0]:.6g}-{s[-1]:.6g} rad/s",
                               critical_damping_ratios=crit_zeta)
    i = int(idx[0])
    if i == 0 or not np.isfinite(mr[i - 1]):
        return StabilityResult(np.nan, np.nan, crit, camp, status=4,
                               message=f"unstable at the lowest speed {s[i]:.6g} rad/s",
                               critical_damping_ratios=crit_zeta)
    memo: dict[float, tuple[float, complex, np.ndarray]] = {}

    def evaluate(w: float) -> tuple[float, complex, np.ndarray]:
        if w not in memo:
            memo[w] = _max_real(system, w)
        return memo[w]

    try:
        thr, info = brentq(lambda w: evaluate(w)[0], s[i - 1], s[i],
                           xtol=xtol * s[i], rtol=xtol, full_output=True)
    except (ValueError, EquilibriumError) as exc:  # pragma: no cover - defensive
        raise ConvergenceError(f"threshold refinement failed: {exc}") from None
    _, lam, _ = evaluate(thr)
    # the mode that goes unstable: nearest eigenvalue among the Campbell modes at s[i]
    row = camp.eigenvalues[i]
    mode = int(np.nanargmin(np.abs(row.imag - abs(lam.imag)))) if np.any(np.isfinite(row)) \
        else -1
    if not info.converged:  # pragma: no cover - brentq raises before this by default
        raise ConvergenceError(f"threshold refinement did not converge: {info.flag}",
                               iterations=info.iterations)
    return StabilityResult(thr, abs(lam.imag) / (2 * np.pi), crit, camp, mode,
                           status=camp.status,
                           message=f"threshold found (brentq, {info.iterations} iterations, "
                                   f"bracket {s[i - 1]:.6g}-{s[i]:.6g} rad/s)",
                           iterations=info.iterations, critical_damping_ratios=crit_zeta)


def unbalance_response(system: RotorSystem, speeds, *, config_text: str = "") -> UnbalanceResult:
    """Steady 1X response to the system's unbalances and residual bows over ``speeds``
    (rad/s).

    Solves ``(K_t - Omega^2 M + i Omega C_t) Q = Omega^2 f0 + f_bow`` at each speed with
    ``f0`` from :meth:`RotorSystem.unbalance_force_shape`, the bow forcing ``f_bow =
    (1 + i Omega beta) K_shaft Q_bow`` (elastic force and shaft damping on the bow's
    rotation, :meth:`RotorSystem.bow_force_shape`, zero without ``bows``) and the
    bearings linearised at the equilibrium of that speed. ``Q`` is the shaft's actual
    (bowed) position, what the probes read.
    """
    s = _speeds(speeds)
    f0 = system.unbalance_force_shape()
    bow = getattr(system, "bows", ())
    fb = system.bow_force_shape() if bow else np.zeros_like(f0)
    fbd = system.bow_damping_force_shape() if bow else np.zeros_like(f0)
    nn = system.rotor.n_nodes
    resp = np.full((s.size, nn, 2), np.nan + 0j)
    probes = np.full((s.size, len(system.probes)), np.nan + 0j)
    pv = np.array([system.probe_vector(p) for p in system.probes]).reshape(-1, system.n_dof)
    status, failed, q0 = 0, [], None
    for i, w in enumerate(s):
        try:
            eq = _equilibrium(system, w, q0)
        except EquilibriumError:
            status = 1
            failed.append(w)
            continue
        if eq is not None:
            q0 = eq.displacement
        m, c, k = linearized_matrices(system, w, eq)
        q = np.linalg.solve(k - w * w * m + 1j * w * c, w * w * f0 + fb + 1j * w * fbd)
        resp[i] = q[: 4 * nn].reshape(nn, 4)[:, :2]
        probes[i] = pv @ q
    msg = "ok" if not failed else f"equilibrium failed at speeds {failed} rad/s"
    return UnbalanceResult(s, resp, probes, [p.name for p in system.probes], status, msg,
                           config_text)
