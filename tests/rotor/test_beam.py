"""Shaft FE model against closed forms: Euler-Bernoulli and Timoshenko beams, Jeffcott."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import eigh

from uqrotor.kernels.beam import plane_element_matrices, shaft_element_matrices
from uqrotor.physics.rotor.elements import Disk, ShaftElement, shear_coefficient
from uqrotor.physics.rotor.material import Material
from uqrotor.physics.rotor.rotor import Rotor, dof_index

STEEL = Material(youngs_modulus=2.1e11, density=7850.0, poisson_ratio=0.3)


def _uniform_rotor(length, diameter, n_el, shear=True, rotary=True, material=STEEL):
    el = ShaftElement(length / n_el, diameter, material, shear=shear, rotary_inertia=rotary)
    return Rotor([el] * n_el)


def _frequencies(rotor, fixed=()):
    """Natural frequencies (rad/s) of the undamped non-rotating rotor with DOFs removed."""
    m, k = rotor.mass_matrix(), rotor.stiffness_matrix()
    keep = np.setdiff1d(np.arange(rotor.n_dof), np.asarray(fixed, dtype=int))
    w2 = eigh(k[np.ix_(keep, keep)], m[np.ix_(keep, keep)], eigvals_only=True)
    return np.sqrt(np.clip(w2, 0.0, None))


def _pinned(rotor):
    n = rotor.n_nodes - 1
    return [dof_index(0, "x"), dof_index(0, "y"), dof_index(n, "x"), dof_index(n, "y")]


def _plane_reference(l, e, i, kga, rho_a, rho_i, n=4):
    """Slow NumPy twin of the kernel: Gauss quadrature of the interdependent shape functions.

    Transverse displacement w(xi) and cross-section rotation psi(xi) of Friswell et al. (2010,
    eq. 5.73-5.75); bending strain psi', shear strain w' - psi.
    """
    phi = 12 * e * i / (kga * l * l) if kga > 0 else 0.0
    xg, wg = np.polynomial.legendre.leggauss(n)
    k = np.zeros((4, 4))
    mt = np.zeros((4, 4))
    mr = np.zeros((4, 4))
    for xq, wq in zip(xg, wg):
        s = 0.5 * (xq + 1.0)
        dz = 0.5 * l * wq
        c = 1.0 / (1.0 + phi)
        # w shape functions
        nw = c * np.array([1 - 3 * s**2 + 2 * s**3 + phi * (1 - s),
                           l * (s - 2 * s**2 + s**3 + 0.5 * phi * (s - s**2)),
                           3 * s**2 - 2 * s**3 + phi * s,
                           l * (-s**2 + s**3 - 0.5 * phi * (s - s**2))])
        npsi = c * np.array([(6 * s**2 - 6 * s) / l,
                             1 - 4 * s + 3 * s**2 + phi * (1 - s),
                             (-6 * s**2 + 6 * s) / l,
                             -2 * s + 3 * s**2 + phi * s])
        dpsi = c * np.array([(12 * s - 6) / l**2, (-4 + 6 * s - phi) / l,
                             (-12 * s + 6) / l**2, (-2 + 6 * s + phi) / l])
        dnw = c * np.array([(-6 * s + 6 * s**2 - phi) / l,
                            1 - 4 * s + 3 * s**2 + 0.5 * phi * (1 - 2 * s),
                            (6 * s - 6 * s**2 + phi) / l,
                            -2 * s + 3 * s**2 - 0.5 * phi * (1 - 2 * s)])
        gam = dnw - npsi
        k += dz * e * i * np.outer(dpsi, dpsi)
        if kga > 0:
            k += dz * kga * np.outer(gam, gam)
        mt += dz * rho_a * np.outer(nw, nw)
        mr += dz * rho_i * np.outer(npsi, npsi)
    return k, mt, mr


@pytest.mark.parametrize("kga", [0.0, 3.0e7])
def test_plane_kernel_matches_quadrature(kga):
    # exact polynomial integrands (degree <= 6, 4-point Gauss exact to 7): round-off tolerance
    args = (0.3, 2.1e11, 4.9e-7, kga, 15.4, 3.8e-3)
    for a, b in zip(plane_element_matrices(*args), _plane_reference(*args)):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-12 * np.abs(b).max())


def test_element_matrices_symmetry_and_gyroscopic_skew():
    m, k, g = shaft_element_matrices(0.2, 2.1e11, 4.9e-7, 3.0e7, 15.4, 3.8e-3, 7.6e-3)
    np.testing.assert_allclose(m, m.T, atol=0)
    np.testing.assert_allclose(k, k.T, atol=0)
    np.testing.assert_allclose(g, -g.T, atol=0)
    # rigid translation and rigid rotation about a transverse axis are zero-energy modes
    z = np.array([0.0, 0.2])
    trans = np.array([1, 0, 0, 0, 1, 0, 0, 0.0])
    tilt = np.array([z[0], 0, 0, 1, z[1], 0, 0, 1.0])  # x = z * rot_y, rot_y = dx/dz
    tilt_y = np.array([0, -z[0], 1, 0, 0, -z[1], 1, 0.0])  # y = -z rot_x
    for v in (trans, tilt, tilt_y):
        assert np.abs(k @ v).max() < 1e-6 * np.abs(k).max()


def test_shear_coefficient_solid():
    # Cowper (1966) solid circle: 6 (1 + nu) / (7 + 6 nu)
    assert shear_coefficient(0.3) == pytest.approx(7.8 / 8.8, rel=1e-14)


def test_pinned_pinned_euler_bernoulli():
    # omega_n = (n pi / L)^2 sqrt(EI / rho A); 20 elements: FE error of cubic elements
    # ~1e-5 for the first modes, 0.5 % is the acceptance.
    length, d = 1.0, 0.02
    rotor = _uniform_rotor(length, d, 20, shear=False, rotary=False)
    w = _frequencies(rotor, _pinned(rotor))
    e = rotor.elements[0]
    ref = [(n * math.pi / length) ** 2 * math.sqrt(STEEL.youngs_modulus * e.second_moment
                                                   / (STEEL.density * e.area)) for n in (1, 2, 3)]
    # each frequency appears twice (x-z and y-z planes)
    np.testing.assert_allclose(w[0:6:2], ref, rtol=5e-3)
    np.testing.assert_allclose(w[1:6:2], ref, rtol=5e-3)
    assert abs(w[0] / ref[0] - 1) < 1e-4


def test_pinned_pinned_timoshenko_thick_shaft():
    # Thick shaft (L/D = 5) where shear and rotary inertia lower omega_1 by several percent.
    # Closed form (simply supported Timoshenko beam, k = n pi / L):
    #   rho^2 I / (kappa G) w^4 - (rho A + rho I k^2 + E I rho k^2 / (kappa G)) w^2 + E I k^4 = 0
    length, d = 0.5, 0.1
    rotor = _uniform_rotor(length, d, 20)
    w = _frequencies(rotor, _pinned(rotor))
    e = rotor.elements[0]
    a, i = e.area, e.second_moment
    rho, ym = STEEL.density, STEEL.youngs_modulus
    kg = shear_coefficient(STEEL.poisson_ratio) * STEEL.shear_modulus
    ref = []
    for n in (1, 2):
        kn = n * math.pi / length
        c2 = rho**2 * i / kg
        c1 = rho * a + rho * i * kn**2 + ym * i * rho * kn**2 / kg
        c0 = ym * i * kn**4
        ref.append(math.sqrt((c1 - math.sqrt(c1**2 - 4 * c2 * c0)) / (2 * c2)))
    eb = (math.pi / length) ** 2 * math.sqrt(ym * i / (rho * a))
    assert ref[0] < 0.97 * eb  # the check is sensitive to the Timoshenko terms
    np.testing.assert_allclose(w[[0, 2]], ref, rtol=5e-3)


def test_free_free_euler_bernoulli():
    # beta_n L = 4.7300408, 7.8532046, 10.9956078; omega = (beta L)^2 / L^2 sqrt(EI / rho A)
    length, d = 1.2, 0.03
    rotor = _uniform_rotor(length, d, 20, shear=False, rotary=False)
    w = _frequencies(rotor)
    assert np.all(w[:4] < 1e-3 * w[4])  # two rigid-body modes per plane
    e = rotor.elements[0]
    c = math.sqrt(STEEL.youngs_modulus * e.second_moment / (STEEL.density * e.area))
    ref = np.array([4.7300408, 7.8532046, 10.9956078]) ** 2 / length**2 * c
    np.testing.assert_allclose(w[4:10:2], ref, rtol=5e-3)


def test_jeffcott_critical_speed():
    # Massless pinned shaft with a disk at mid-span: omega = sqrt(k/m), k = 48 E I / L^3.
    # Shaft density 1e-3 kg/m^3 (shaft mass ~ 1e-7 of the disk's): tolerance 1e-4.
    light = Material(youngs_modulus=2.1e11, density=1e-3, poisson_ratio=0.3)
    length, d, m = 0.6, 0.012, 2.4
    el = ShaftElement(length / 4, d, light, shear=False)
    rotor = Rotor([el] * 4, disks=[Disk(2, m)])
    w = _frequencies(rotor, _pinned(rotor))
    k = 48 * light.youngs_modulus * el.second_moment / length**3
    assert w[0] == pytest.approx(math.sqrt(k / m), rel=1e-4)
    assert w[1] == pytest.approx(math.sqrt(k / m), rel=1e-4)


def test_rotor_properties_and_errors():
    rotor = _uniform_rotor(1.0, 0.02, 4)
    assert rotor.node_at(0.5) == 2
    assert rotor.total_mass == pytest.approx(STEEL.density * math.pi / 4 * 0.02**2, rel=1e-12)
    with pytest.raises(ValueError, match="position must be a node position"):
        rotor.node_at(0.3)
    with pytest.raises(ValueError, match="node of 'disk' must be in"):
        Rotor(rotor.elements, disks=[Disk(7, 1.0)])
    with pytest.raises(ValueError, match="inner_diameter must be <"):
        ShaftElement(0.1, 0.02, STEEL, inner_diameter=0.03)
    g = rotor.gyroscopic_matrix()
    np.testing.assert_allclose(g, -g.T, atol=0)


def _timoshenko_free_free_det(om, length, e_mod, i, rho, a, kga):
    """Determinant of the exact free-free Timoshenko boundary problem at omega (rad/s).

    Harmonic solutions w = cosh(az), sinh(az), cos(bz), sin(bz) with the section rotation
    psi from kGA (w'' - psi') + rho A w^2 w = 0; a^2, -b^2 the roots of
    E I kGA s^2 + w^2 (E I rho A + kGA rho I) s + rho A w^2 (rho I w^2 - kGA) = 0.
    Free ends: bending moment E I psi' = 0 and shear kGA (w' - psi) = 0 at z = 0, L.
    """
    c2 = e_mod * i * kga
    c1 = om**2 * (e_mod * i * rho * a + kga * rho * i)
    c0 = rho * a * om**2 * (rho * i * om**2 - kga)
    disc = math.sqrt(c1 * c1 - 4 * c2 * c0)
    ka = math.sqrt((-c1 + disc) / (2 * c2))
    kb = math.sqrt((c1 + disc) / (2 * c2))
    aa = (kga * ka**2 + rho * a * om**2) / (kga * ka)
    ab = (rho * a * om**2 - kga * kb**2) / (kga * kb)

    def rows(z):
        return [[aa * ka * math.cosh(ka * z), aa * ka * math.sinh(ka * z),
                 ab * kb * math.cos(kb * z), ab * kb * math.sin(kb * z)],
                [(ka - aa) * math.sinh(ka * z), (ka - aa) * math.cosh(ka * z),
                 -(kb + ab) * math.sin(kb * z), (kb + ab) * math.cos(kb * z)]]

    m = np.array(rows(0.0) + rows(length))
    return np.linalg.det(m / np.abs(m).max(axis=0))


def test_free_free_timoshenko_thick_shaft():
    # Thick shaft L/D = 5 (shear + rotary inertia lower omega_1 by ~9 % vs Euler-Bernoulli).
    # Reference: roots of the exact Timoshenko boundary determinant (bracketed on a fine grid,
    # brentq). 20 elements agree to ~0.2 % for the first two flexible modes: 0.5 % tolerance.
    from scipy.optimize import brentq

    length, d = 0.5, 0.1
    rotor = _uniform_rotor(length, d, 20)
    w = _frequencies(rotor)
    e = rotor.elements[0]
    args = (length, STEEL.youngs_modulus, e.second_moment, STEEL.density, e.area,
            shear_coefficient(STEEL.poisson_ratio) * STEEL.shear_modulus * e.area)
    grid = np.linspace(100.0, 1.1 * w[6], 2000)
    vals = [_timoshenko_free_free_det(o, *args) for o in grid]
    roots = [brentq(_timoshenko_free_free_det, grid[j], grid[j + 1], args=args)
             for j in range(grid.size - 1) if vals[j] * vals[j + 1] < 0]
    eb = 4.7300408**2 / length**2 * math.sqrt(
        STEEL.youngs_modulus * e.second_moment / (STEEL.density * e.area))
    assert roots[0] < 0.93 * eb
    np.testing.assert_allclose(w[[4, 6]], roots[:2], rtol=5e-3)
