"""Short-bearing (Ocvirk) pi-film forces with squeeze terms, in closed form.

Numba kernels (``@njit(cache=True)``, float64 scalars in, tuples out, SI units, never raise).
Frame and signs follow ``docs/design/frames.md``: global frame, ``theta`` from +x towards +y
(the rotation sense), film ``h = c - x cos(theta) - y sin(theta)``, force of the film **on**
the journal.

Derivation (the readable Python this kernel replaces)
-----------------------------------------------------
The short-bearing Reynolds equation ``d/dz(h^3/(12 mu) dp/dz) = (omega/2) dh/dtheta + dh/dt``
with ``p(+-L/2) = 0`` gives ``p = (6 mu / h^3)(z^2 - L^2/4) s(theta)`` with the "squeeze-wedge"
term ``s = (omega/2) dh/dtheta + dh/dt = A sin(theta) + B cos(theta)``,
``A = omega x / 2 - vy`` and ``B = -(omega y / 2 + vx)``. The axial integral is
``int p dz = -mu L^3 s / h^3``. ``s`` is a pure sinusoid, so the positive-pressure region
(``s < 0``) is always the half circle ``(alpha, alpha + pi)`` with ``cos(alpha) = -A/rho``,
``sin(alpha) = B/rho``, ``rho = hypot(A, B)``; the pi-film force is then ::

    F = -R int_{alpha}^{alpha+pi} (int p dz) (cos, sin) dtheta
      = (mu R L^3 / c^3) [A I_sc + B I_cc,  A I_ss + B I_sc],

with ``I_ij = int trig_i trig_j / (1 - X cos - Y sin)^3 dtheta`` over the half circle,
``X = x/c``, ``Y = y/c``. These follow from the second derivatives (alpha held fixed) of
the half-circle integral (Capone's ``G``; de Castro et al. 2008, eq. 5)::

    G(X, Y) = int_{alpha}^{alpha+pi} dtheta / (1 - X cos - Y sin)
            = (2 / sqrt(D)) [pi/2 + atan(Q / sqrt(D))],
    D = 1 - X^2 - Y^2,  Q = Y cos(alpha) - X sin(alpha),

``I_cc = G_XX / 2``, ``I_sc = G_XY / 2``, ``I_ss = G_YY / 2``. With ``P = X cos(alpha) +
Y sin(alpha)``, ``E = 1 - P^2 = D + Q^2``, ``w = 1/sqrt(D)``, ``T = pi/2 + atan(Q w)``,
``g1 = (P Y - sin(alpha))/E`` and ``g2 = (cos(alpha) - P X)/E``::

    G_XX = 2 w^3 T (1 + 3 X^2 w^2) + 6 X w^4 g1 + 2 w^2 dg1/dX
    G_YY = 2 w^3 T (1 + 3 Y^2 w^2) + 6 Y w^4 g2 + 2 w^2 dg2/dY
    G_XY = 6 X Y w^5 T + 2 X w^4 g2 + 4 Y w^4 g1 + 2 w^2 dg1/dY

These forms have no removable singularity at the centred position (eps -> 0), unlike the
expansions in powers of ``1/eps``. They are checked against adaptive quadrature of the
pressure integral in ``tests/kernels/test_short_bearing.py``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from uqrotor.physics.bearing.ocvirk import equilibrium as _ocvirk_equilibrium

__all__ = ["short_bearing_force", "short_bearing_coefficients", "short_bearing_equilibrium"]


@njit(cache=True)
def short_bearing_force(x, y, vx, vy, omega, radius, length, clearance, viscosity):
    """Short-bearing pi-film force on the journal, squeeze terms included.

    Parameters
    ----------
    x, y : float
        Journal centre relative to the bush centre, global frame (m).
    vx, vy : float
        Journal centre velocity (m/s).
    omega : float
        Journal spin speed (rad/s), positive from +x towards +y; 0 gives pure squeeze.
    radius : float
        Journal radius R (m).
    length : float
        Bearing length L (m).
    clearance : float
        Radial clearance c (m).
    viscosity : float
        Dynamic viscosity mu (Pa s).

    Returns
    -------
    (Fx, Fy) : tuple of float
        Film force on the journal (N). ``(nan, nan)`` if ``x^2 + y^2 >= c^2`` (contact);
        ``(0, 0)`` if the journal is at rest and not spinning (no film pressure).

    Examples
    --------
    >>> fx, fy = short_bearing_force(2e-5, -5e-5, 0.0, 0.0, 157.08, 0.05, 0.03, 1e-4, 0.1)
    """
    X = x / clearance
    Y = y / clearance
    D = 1.0 - X * X - Y * Y
    if not D > 0.0:
        return math.nan, math.nan
    A = 0.5 * omega * x - vy
    B = -(0.5 * omega * y + vx)
    rho = math.sqrt(A * A + B * B)
    if rho == 0.0:
        return 0.0, 0.0
    ca = -A / rho
    sa = B / rho
    w2 = 1.0 / D
    w = math.sqrt(w2)
    w3 = w2 * w
    w4 = w2 * w2
    w5 = w4 * w
    P = X * ca + Y * sa
    Q = Y * ca - X * sa
    E = 1.0 - P * P
    E2 = E * E
    T = 0.5 * math.pi + math.atan(Q * w)
    g1 = (P * Y - sa) / E
    g2 = (ca - P * X) / E
    dg1_dx = ca * (Y * (1.0 + P * P) - 2.0 * P * sa) / E2
    dg2_dy = sa * (2.0 * P * ca - X * (1.0 + P * P)) / E2
    dg1_dy = ((P + sa * Y) * E + 2.0 * P * sa * (P * Y - sa)) / E2
    i_cc = w3 * T * (1.0 + 3.0 * X * X * w2) + 3.0 * X * w4 * g1 + w2 * dg1_dx
    i_ss = w3 * T * (1.0 + 3.0 * Y * Y * w2) + 3.0 * Y * w4 * g2 + w2 * dg2_dy
    i_sc = 3.0 * X * Y * w5 * T + X * w4 * g2 + 2.0 * Y * w4 * g1 + w2 * dg1_dy
    scale = viscosity * radius * length ** 3 / clearance ** 3
    return scale * (A * i_sc + B * i_cc), scale * (A * i_ss + B * i_sc)


@njit(cache=True)
def short_bearing_coefficients(x, y, vx, vy, omega, radius, length, clearance, viscosity):
    """Stiffness ``K = -dF/dq`` (N/m) and damping ``C = -dF/dq'`` (N s/m), 2x2 each, at the
    journal state (x, y, vx, vy): central differences of :func:`short_bearing_force` with
    steps 1e-6 c and 1e-6 c max(|omega|, 1 rad/s) (truncation ~1e-12 relative)."""
    h = 1e-6 * clearance
    hv = h * max(abs(omega), 1.0)
    k = np.empty((2, 2))
    c = np.empty((2, 2))
    for j in range(2):
        dx = h if j == 0 else 0.0
        dy = h if j == 1 else 0.0
        fxp, fyp = short_bearing_force(x + dx, y + dy, vx, vy, omega, radius, length,
                                       clearance, viscosity)
        fxm, fym = short_bearing_force(x - dx, y - dy, vx, vy, omega, radius, length,
                                       clearance, viscosity)
        k[0, j] = -(fxp - fxm) / (2.0 * h)
        k[1, j] = -(fyp - fym) / (2.0 * h)
        dvx = hv if j == 0 else 0.0
        dvy = hv if j == 1 else 0.0
        fxp, fyp = short_bearing_force(x, y, vx + dvx, vy + dvy, omega, radius, length,
                                       clearance, viscosity)
        fxm, fym = short_bearing_force(x, y, vx - dvx, vy - dvy, omega, radius, length,
                                       clearance, viscosity)
        c[0, j] = -(fxp - fxm) / (2.0 * hv)
        c[1, j] = -(fyp - fym) / (2.0 * hv)
    return k, c


#: the static equilibrium (bisection on the quartic in ``eps^2``, closed_forms.md), compiled
#: from the plain-Python closed form :func:`uqrotor.physics.bearing.ocvirk.equilibrium`: one
#: source for the numba kernel (transients, rotor equilibria) and the numba-free CLI path
#: (``(eps, attitude, x, y, iterations, residual)``: eccentricity ratio, attitude angle from
#: the load line to the line of centres in the rotation sense [rad], journal centre [m],
#: bisection iterations, final bracket width in ``eps^2``, converged when <= 1e-15)
short_bearing_equilibrium = njit(cache=True)(_ocvirk_equilibrium)
