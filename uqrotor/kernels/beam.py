"""Timoshenko shaft-element matrices (numba kernels, numpy only, never raise).

Element DOFs (8, two nodes ``a`` and ``b``), global frame of docs/design/frames.md::

    [x_a, y_a, rot_x_a, rot_y_a, x_b, y_b, rot_x_b, rot_y_b]

Bending in the x-z plane uses ``(x, rot_y)`` with ``rot_y = +dx/dz``; bending in the y-z
plane uses ``(y, rot_x)`` with ``rot_x = -dy/dz`` (right-handed rotations about +x, +y).
Each plane is the classical Timoshenko element with interdependent interpolation
(Friswell, Penny, Garvey & Lees 2010, sec. 5.4; Nelson 1980) written for the plane DOFs
``(w_1, psi_1, w_2, psi_2)`` with ``psi ~ dw/dz``; the y-z plane is mapped with the signs
``(+1, -1, +1, -1)``.

The gyroscopic matrix ``G`` multiplies the spin speed: ``M q'' + (C + Omega G) q' + K q = f``.
For a slice of polar inertia ``J_p`` per length it couples ``rot_x`` and ``rot_y`` as
``J_p Omega [[0, 1], [-1, 0]]`` (Euler's equations for small tilts of a spinning body).

Readable Python replaced by these kernels: ``tests/rotor/test_beam.py``
integrates the shape functions by Gauss quadrature and must agree to round-off.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["plane_element_matrices", "shaft_element_matrices"]

# element DOF indices of each bending plane and the sign mapping plane -> global DOF
_XZ_INDEX = np.array([0, 3, 4, 7])
_YZ_INDEX = np.array([1, 2, 5, 6])
_YZ_SIGN = np.array([1.0, -1.0, 1.0, -1.0])


@njit(cache=True)
def plane_element_matrices(l, e, i, kappa_g_a, rho_a, rho_i):
    """Stiffness, translational and rotary mass of a plane Timoshenko element.

    Parameters (SI): ``l`` length, ``e`` Young's modulus, ``i`` second moment of area,
    ``kappa_g_a`` shear stiffness kappa G A (0 or inf-like -> no shear: pass ``0.0`` to
    neglect shear deformation), ``rho_a`` mass per length, ``rho_i`` rotary inertia per length
    (0 to neglect it). Plane DOFs ``(w1, psi1, w2, psi2)``. Returns ``(k, mt, mr)`` (4x4 each).
    """
    if kappa_g_a > 0.0:
        phi = 12.0 * e * i / (kappa_g_a * l * l)
    else:
        phi = 0.0
    p2 = phi * phi
    k = np.empty((4, 4))
    c = e * i / (l ** 3 * (1.0 + phi))
    k[0, 0] = 12.0 * c
    k[0, 1] = 6.0 * l * c
    k[0, 2] = -12.0 * c
    k[0, 3] = 6.0 * l * c
    k[1, 1] = (4.0 + phi) * l * l * c
    k[1, 2] = -6.0 * l * c
    k[1, 3] = (2.0 - phi) * l * l * c
    k[2, 2] = 12.0 * c
    k[2, 3] = -6.0 * l * c
    k[3, 3] = (4.0 + phi) * l * l * c

    mt = np.empty((4, 4))
    ct = rho_a * l / (840.0 * (1.0 + phi) ** 2)
    mt[0, 0] = (312.0 + 588.0 * phi + 280.0 * p2) * ct
    mt[0, 1] = (44.0 + 77.0 * phi + 35.0 * p2) * l * ct
    mt[0, 2] = (108.0 + 252.0 * phi + 140.0 * p2) * ct
    mt[0, 3] = -(26.0 + 63.0 * phi + 35.0 * p2) * l * ct
    mt[1, 1] = (8.0 + 14.0 * phi + 7.0 * p2) * l * l * ct
    mt[1, 2] = (26.0 + 63.0 * phi + 35.0 * p2) * l * ct
    mt[1, 3] = -(6.0 + 14.0 * phi + 7.0 * p2) * l * l * ct
    mt[2, 2] = (312.0 + 588.0 * phi + 280.0 * p2) * ct
    mt[2, 3] = -(44.0 + 77.0 * phi + 35.0 * p2) * l * ct
    mt[3, 3] = (8.0 + 14.0 * phi + 7.0 * p2) * l * l * ct

    mr = np.empty((4, 4))
    cr = rho_i / (30.0 * l * (1.0 + phi) ** 2)
    mr[0, 0] = 36.0 * cr
    mr[0, 1] = (3.0 - 15.0 * phi) * l * cr
    mr[0, 2] = -36.0 * cr
    mr[0, 3] = (3.0 - 15.0 * phi) * l * cr
    mr[1, 1] = (4.0 + 5.0 * phi + 10.0 * p2) * l * l * cr
    mr[1, 2] = -(3.0 - 15.0 * phi) * l * cr
    mr[1, 3] = (-1.0 - 5.0 * phi + 5.0 * p2) * l * l * cr
    mr[2, 2] = 36.0 * cr
    mr[2, 3] = -(3.0 - 15.0 * phi) * l * cr
    mr[3, 3] = (4.0 + 5.0 * phi + 10.0 * p2) * l * l * cr

    for r in range(4):
        for s in range(r):
            k[r, s] = k[s, r]
            mt[r, s] = mt[s, r]
            mr[r, s] = mr[s, r]
    return k, mt, mr


@njit(cache=True)
def shaft_element_matrices(l, e, i, kappa_g_a, rho_a, rho_i, rho_ip):
    """Mass, stiffness and gyroscopic (per unit spin) 8x8 matrices of a shaft element.

    ``rho_ip`` is the polar inertia per length (rho * polar second moment, kg m); pass
    ``rho_i = 0`` to drop rotary inertia and ``rho_ip = 0`` to drop gyroscopics. Other
    arguments as :func:`plane_element_matrices`. Returns ``(m, k, g)``.
    """
    kp, mt, mr = plane_element_matrices(l, e, i, kappa_g_a, rho_a, rho_i)
    # shape of the rotation field: mr / rho_i (recomputed with unit inertia to stay finite)
    _, _, rshape = plane_element_matrices(l, e, i, kappa_g_a, rho_a, 1.0)
    m = np.zeros((8, 8))
    k = np.zeros((8, 8))
    g = np.zeros((8, 8))
    mp = mt + mr
    for r in range(4):
        ix = _XZ_INDEX[r]
        iy = _YZ_INDEX[r]
        sr = _YZ_SIGN[r]
        for s in range(4):
            jx = _XZ_INDEX[s]
            jy = _YZ_INDEX[s]
            ss = _YZ_SIGN[s]
            k[ix, jx] = kp[r, s]
            m[ix, jx] = mp[r, s]
            k[iy, jy] = sr * ss * kp[r, s]
            m[iy, jy] = sr * ss * mp[r, s]
            # x-plane rows, y-plane columns: +rho_ip R S ; y rows, x columns: -S rho_ip R
            g[ix, jy] = rho_ip * rshape[r, s] * ss
            g[iy, jx] = -sr * rho_ip * rshape[r, s]
    return m, k, g
