"""Closed forms of the statically loaded short (Ocvirk, pi-film) bearing, without numba.

The static operating point of ``JournalBearing(model='short')`` (equilibrium, film force,
coefficients, friction power, side flow, peak pressure) in plain Python: a one-speed
``uqrotor bearing --model short`` then imports neither numba nor the Reynolds grid machinery
(issue 12, ``docs/design/cli.md``). The general squeeze-film force used in transients stays
the numba kernel :mod:`uqrotor.kernels.short_bearing`; ``tests/physics/test_ocvirk.py`` checks
both agree (equilibrium bit for bit, force and coefficients to rounding).

Notation: ``U = Omega R``, ``eps = e / c``; the journal spins from +x towards +y, the film
pressure is ``p = (6 mu / h^3)(z^2 - L^2/4)(Omega/2) dh/dtheta`` where positive (the pi film)
and zero elsewhere. SI units throughout.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["equilibrium", "static_force", "dimensionless_coefficients", "coefficients",
           "friction_torque", "side_flow", "max_pressure", "pressure_field"]


def equilibrium(load, omega, radius, length, clearance, viscosity):
    """Static equilibrium under a downward load: the quartic in ``eps^2`` of closed_forms.md.

    Plain Python that numba also compiles: the kernel
    :func:`uqrotor.kernels.short_bearing.short_bearing_equilibrium` is this function under
    ``njit`` (one source; only numba-compatible constructs here).

    Parameters
    ----------
    load : float
        Load magnitude W [N] along -y, > 0.
    omega : float
        Spin speed [rad/s], > 0.
    radius, length, clearance : float
        R, L, c [m].
    viscosity : float
        mu [Pa s].

    Returns
    -------
    (eps, attitude, x, y, iterations, residual) : tuple
        Eccentricity ratio, attitude angle [rad] (load line to line of centres, rotation
        sense), journal centre [m], bisection iterations, final bracket width in ``eps^2``
        (converged when <= 1e-15).
    """
    ss = 2.0 * radius * omega * viscosity * length ** 3 / (8.0 * clearance ** 2 * load)
    ss2 = ss * ss
    pi2 = math.pi * math.pi
    lo = 0.0
    hi = 1.0
    iterations = 0
    while hi - lo > 1e-15 and iterations < 200:
        mid = 0.5 * (lo + hi)
        quartic = (((mid - 4.0) * mid + (6.0 - ss2 * (16.0 - pi2))) * mid
                   - (4.0 + pi2 * ss2)) * mid + 1.0
        if quartic > 0.0:
            lo = mid
        else:
            hi = mid
        iterations += 1
    e2 = 0.5 * (lo + hi)
    eps = math.sqrt(e2)
    attitude = math.atan2(math.pi * math.sqrt(1.0 - e2), 4.0 * eps)
    x = clearance * eps * math.sin(attitude)
    y = -clearance * eps * math.cos(attitude)
    return eps, attitude, x, y, iterations, hi - lo


def static_force(eps, omega, radius, length, clearance, viscosity):
    """Film force on a journal at rest at eccentricity ``eps`` [N]: ``(F_r, F_t)``.

    ``F_r = -mu U L^3 eps^2 / (c^2 (1 - eps^2)^2)`` along the line of centres (negative:
    towards the bush centre), ``F_t = pi mu U L^3 eps / (4 c^2 (1 - eps^2)^(3/2))``
    perpendicular to it in the rotation sense.
    """
    u = omega * radius
    s = 1.0 - eps * eps
    scale = viscosity * u * length ** 3 / clearance ** 2
    return -scale * eps * eps / (s * s), scale * math.pi * eps / (4.0 * s * math.sqrt(s))


def dimensionless_coefficients(eps):
    """Ocvirk ``K c/W`` and ``B c Omega/W`` in Lund's frame, 2x2 each.

    Lund's frame as :func:`uqrotor.physics.bearing.coefficients.load_frame`: ``x_L`` along the
    load, ``y_L`` a quarter turn from it in the rotation sense. Analytic derivatives of the
    pi-film force at the equilibrium ``eps`` (closed_forms.md, whose ``u`` axis points the
    other way: the cross terms change sign).
    """
    e2 = eps * eps
    pi2 = math.pi ** 2
    h0 = (pi2 * (1 - e2) + 16 * e2) ** -1.5
    s = math.sqrt(1 - e2)
    a_uu = 4 * h0 * (pi2 * (2 - e2) + 16 * e2)
    a_uv = h0 * math.pi * (pi2 * (1 - e2) ** 2 - 16 * e2 ** 2) / (eps * s)
    a_vu = -h0 * math.pi * (pi2 * (1 - e2) * (1 + 2 * e2) + 32 * e2 * (1 + e2)) / (eps * s)
    a_vv = 4 * h0 * (pi2 * (1 + 2 * e2) + 32 * e2 * (1 + e2) / (1 - e2))
    b_uu = 2 * math.pi * h0 * s * (pi2 * (1 + 2 * e2) - 16 * e2) / eps
    b_uv = -8 * h0 * (pi2 * (1 + 2 * e2) - 16 * e2)
    b_vv = 2 * math.pi * h0 * (pi2 * (1 - e2) ** 2 + 48 * e2) / (eps * s)
    # x_L = v (load direction), y_L = -u: K_L = [[a_vv, -a_vu], [-a_uv, a_uu]]
    return (np.array([[a_vv, -a_vu], [-a_uv, a_uu]]),
            np.array([[b_vv, -b_uv], [-b_uv, b_uu]]))


def coefficients(eps, load, omega, clearance):
    """Global-frame stiffness [N/m] and damping [N s/m] at the equilibrium under ``load``.

    ``load`` is the (Wx, Wy) vector [N] on the journal; Lund's frame rows ``t`` as in
    :func:`uqrotor.physics.bearing.coefficients.load_frame`: ``K = t^T K_L t W / c``,
    ``C = t^T B_L t W / (c Omega)``.
    """
    w = np.asarray(load, dtype=float)
    wmag = float(np.hypot(w[0], w[1]))
    u = w / wmag
    t = np.array([[u[0], u[1]], [-u[1], u[0]]])
    k_l, b_l = dimensionless_coefficients(eps)
    return t.T @ k_l @ t * (wmag / clearance), t.T @ b_l @ t * (wmag / (clearance * omega))


def friction_torque(eps, omega, radius, length, clearance, viscosity):
    """Viscous torque on the journal [N m] of the pi film with a striated cavitated zone.

    Shear ``tau = mu Omega R / h * fill + h / (2R) dp/dtheta`` integrated over the journal
    (as ``film_outputs``): the full half circle gives ``pi / sqrt(1 - eps^2)``, the cavitated
    half with the film fraction ``h_r / h`` (``h_r = c (1 - eps)``, the film at the rupture
    line, the minimum film) gives ``pi / ((1 + eps) sqrt(1 - eps^2))``, and the pressure term
    integrates by parts to ``(x F_y - y F_x) / 2 = e F_t / 2``::

        T = (mu Omega R^3 L / c) pi (1 + 1/(1 + eps)) / sqrt(1 - eps^2) + eps c F_t / 2
    """
    s = math.sqrt(1.0 - eps * eps)
    couette = (viscosity * omega * radius ** 3 * length / clearance) * math.pi * (
        1.0 + 1.0 / (1.0 + eps)) / s
    _, f_t = static_force(eps, omega, radius, length, clearance, viscosity)
    return couette + 0.5 * eps * clearance * f_t


def side_flow(eps, omega, radius, length, clearance):
    """Axial leakage through both ends [m^3/s]: ``Q = eps Omega R c L``.

    At each end the outflow per unit circumference is ``(L/2)(Omega/2)(-dh/dtheta)`` over
    the pi film, which integrates to ``(L/2)(Omega/2) R (h_max - h_min) = eps Omega R c L/2``.
    """
    return eps * omega * radius * clearance * length


def max_pressure(eps, omega, length, clearance, viscosity):
    """Peak film pressure [Pa], at the mid-plane where ``cos(psi) = (1 - sqrt(1 + 24 eps^2))
    / (4 eps)`` (``psi`` from the maximum film):
    ``p = 3 mu Omega L^2 eps sin(psi) / (4 c^2 (1 + eps cos(psi))^3)``."""
    if eps == 0.0:
        return 0.0
    cpsi = (1.0 - math.sqrt(1.0 + 24.0 * eps * eps)) / (4.0 * eps)
    spsi = math.sqrt(1.0 - cpsi * cpsi)
    return (3.0 * viscosity * omega * length ** 2 * eps * spsi
            / (4.0 * clearance ** 2 * (1.0 + eps * cpsi) ** 3))


def pressure_field(theta, z, x, y, omega, length, clearance, viscosity) -> np.ndarray:
    """The pi-film pressure [Pa] at angles ``theta`` [rad] (n_theta,) and axial positions
    ``z`` [m] (n_axial,) from the mid-plane, journal centre (x, y) [m], at rest."""
    th = np.asarray(theta, dtype=float)[:, None]
    zz = np.asarray(z, dtype=float)[None, :]
    h = clearance - x * np.cos(th) - y * np.sin(th)
    dhdth = x * np.sin(th) - y * np.cos(th)
    p = 6.0 * viscosity * (0.5 * omega * dhdth) * (zz ** 2 - 0.25 * length ** 2) / h ** 3
    return np.maximum(p, 0.0)
