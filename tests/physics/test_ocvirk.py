"""The numba-free Ocvirk closed forms (``physics.bearing.ocvirk``) behind the static short model.

Checked against the numba kernel (itself checked against quadrature and the static Ocvirk
forms in ``tests/kernels/test_short_bearing.py``), against the grid post-processing the short
model used before (``film_outputs`` of the pi-film field: the closed forms are its limit), and
against the finite-length Reynolds solver at L/D = 1/16 (the short-bearing limit).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.kernels.short_bearing import (
    short_bearing_coefficients,
    short_bearing_equilibrium,
    short_bearing_force,
)
from uqrotor.physics.bearing import BearingGeometry, Grid, JournalBearing, film_outputs, ocvirk
from uqrotor.physics.bearing.journal_bearing import short_pressure_field

R, L, C, MU = 0.05, 0.025, 90e-6, 0.02


@pytest.mark.parametrize("load", [50.0, 1373.0, 2.0e4, 3.0e5])
def test_equilibrium_is_the_kernel_bit_for_bit(load):
    # same bisection in the same float operations: identical results, not just close
    assert ocvirk.equilibrium(load, 314.0, R, L, C, MU) == short_bearing_equilibrium(
        load, 314.0, R, L, C, MU)


@pytest.mark.parametrize("eps", [0.05, 0.4, 0.8, 0.97])
def test_static_force_and_coefficients_match_the_kernel(eps):
    # force: exact formulas both, rounding only (1e-12). Coefficients: the kernel's central
    # differences (step 1e-6 c) against the analytic derivatives: truncation ~1e-12 c^2 f''',
    # round-off ~1e-16 / 1e-6 = 1e-10 relative; 1e-7 of the largest entry bounds both
    omega = 250.0
    load = ocvirk_load(eps, omega)
    e, att, x, y, _, _ = ocvirk.equilibrium(load, omega, R, L, C, MU)
    assert e == pytest.approx(eps, rel=1e-9)
    fx, fy = short_bearing_force(x, y, 0.0, 0.0, omega, R, L, C, MU)
    f_r, f_t = ocvirk.static_force(e, omega, R, L, C, MU)
    er = np.array([x, y]) / math.hypot(x, y)
    assert fx * er[0] + fy * er[1] == pytest.approx(f_r, rel=1e-12)
    assert -fx * er[1] + fy * er[0] == pytest.approx(f_t, rel=1e-12)
    for w_vec in (np.array([0.0, -load]), load * np.array([math.cos(0.7), math.sin(0.7)])):
        # an oblique load: the isotropic film's solution rotated with the load
        u = w_vec / load
        q = np.array([[-u[1], -u[0]], [u[0], -u[1]]]) @ np.array([x, y])
        k_ref, c_ref = short_bearing_coefficients(q[0], q[1], 0.0, 0.0, omega, R, L, C, MU)
        k, c = ocvirk.coefficients(e, w_vec, omega, C)
        np.testing.assert_allclose(k, k_ref, rtol=0, atol=1e-7 * np.abs(k_ref).max())
        np.testing.assert_allclose(c, c_ref, rtol=0, atol=1e-7 * np.abs(c_ref).max())


def ocvirk_load(eps, omega):
    u = omega * R
    return (MU * u * L**3 * eps / (4 * C**2 * (1 - eps**2) ** 2)
            * math.sqrt(math.pi**2 * (1 - eps**2) + 16 * eps**2))


@pytest.mark.parametrize("eps", [0.3, 0.85])
def test_friction_side_flow_and_peak_are_the_limit_of_the_grid_post_processing(eps):
    """The short model's former numbers: ``film_outputs`` of the pi-film field on a grid.

    Side flow: the one-sided end difference of the (exactly parabolic) axial profile is low
    by the factor ``1 - dz/L``; with it removed the grid equals the closed form to the
    circumferential quadrature error (asserted 1e-3). Friction: the end rows (Dirichlet
    nodes) take the full-film shear in the cavitated zone, an O(dz/L) excess (measured 0.08 %
    at 129 axial nodes, 0.04 % at 257 at eps 0.3; twice that at 0.85): both grids above the
    closed form, the finer closer, and the first-order extrapolation 2 f(257) - f(129) within
    5e-4 (measured 1.1e-4 at 1024 circumferential nodes; 3e-5 at 4096, where the rupture-line
    detection no longer moves it). Peak pressure: the grid maximum is below the closed-form
    maximum and within 1e-4 of it at 1024 nodes (the peak falls between nodes).
    """
    omega = 300.0
    geom = BearingGeometry(diameter=2 * R, length=L, radial_clearance=C)
    x, y = eps * C * math.sin(0.6), -eps * C * math.cos(0.6)
    q_cf = ocvirk.side_flow(eps, omega, R, L, C)
    t_cf = ocvirk.friction_torque(eps, omega, R, L, C, MU)
    p_cf = ocvirk.max_pressure(eps, omega, L, C, MU)
    torques = []
    for grid in (Grid(1024, 129), Grid(1024, 257)):
        prob = JournalBearing(geom, MU, model="short", grid=grid).problem
        p = short_pressure_field(prob, x, y, omega)
        post = film_outputs(prob, p, np.array([x, y]), omega)
        dz_over_l = 1.0 / (grid.n_axial - 1)
        assert post["side_flow"] / (1.0 - dz_over_l) == pytest.approx(q_cf, rel=1e-3)
        assert post["friction_torque"] > t_cf
        torques.append(post["friction_torque"])
        assert p.max() <= p_cf
    assert torques[1] < torques[0]
    assert 2 * torques[1] - torques[0] == pytest.approx(t_cf, rel=5e-4)
    assert p.max() == pytest.approx(p_cf, rel=1e-4)
    # the peak: dense sampling of the mid-plane profile (1e-7: sampling step 1e-5 rad,
    # quadratic near the maximum)
    psi = np.linspace(0.0, math.pi, 300001)
    prof = 3 * MU * omega * L**2 * eps * np.sin(psi) / (4 * C**2 * (1 + eps * np.cos(psi))**3)
    assert prof.max() == pytest.approx(p_cf, rel=1e-7)


@pytest.mark.parametrize("eps", [0.2, 0.5, 0.8])
def test_finite_film_at_small_length_tends_to_the_closed_forms(eps):
    """L/D = 1/16, finite Reynolds solver (Swift-Stieber): side flow = Ocvirk's ``eps Omega R
    c L`` times the end-difference factor ``1 - dz/L`` within 0.2 % (measured 0.07-0.08 %:
    circumferential flow, O((L/D)^2)); friction torque above the closed form by the O(dz/L)
    end-row excess, within 1 % at 33 axial nodes (measured 0.3-0.7 %)."""
    omega = 300.0
    geom = BearingGeometry(diameter=0.1, length=0.1 / 16, radial_clearance=C)
    b = JournalBearing(geom, MU, grid=Grid(128, 33))
    q = np.array([0.0, -eps * C])
    post = film_outputs(b.problem, b.solve(q[0], q[1], 0.0, 0.0, omega).pressure, q, omega)
    r, length = geom.radius, geom.length
    assert post["side_flow"] / (1 - 1 / 32) == pytest.approx(
        ocvirk.side_flow(eps, omega, r, length, C), rel=2e-3)
    t_cf = ocvirk.friction_torque(eps, omega, r, length, C, MU)
    assert t_cf < post["friction_torque"] < 1.01 * t_cf


def test_short_operating_point_runs_on_the_closed_forms():
    b = JournalBearing.from_dimensions(diameter=0.1, length=0.05, radial_clearance=1e-4,
                                       viscosity=0.02, model="short")
    omega = 3000 * 2 * math.pi / 60
    op = b.equilibrium(2000.0, omega)
    assert b._problem is None  # no Reynolds problem (grid kernels) was built
    eps = op.eccentricity_ratio
    assert op.converged and op.residual < 1e-12 and 0 < op.iterations < 200
    assert op.side_flow == ocvirk.side_flow(eps, omega, 0.05, 0.05, 1e-4)
    assert op.friction_power == pytest.approx(
        omega * ocvirk.friction_torque(eps, omega, 0.05, 0.05, 1e-4, 0.02), rel=1e-15)
    assert op.min_film_thickness == pytest.approx(1e-4 * (1 - eps), rel=1e-15)
    # the pressure field (figures) is the grid one, built on demand
    np.testing.assert_array_equal(op.pressure,
                                  short_pressure_field(b.problem, *op.position, omega))
    assert op.pressure.max() <= op.max_pressure
    # the problem, once built, carries the viscosity (a thermal solver given it may change it)
    b.problem.set_viscosity(0.04)
    assert b.viscosity == pytest.approx(0.04, rel=1e-14)
    assert b.equilibrium(2000.0, omega).eccentricity_ratio < eps


def test_an_unresolvable_load_equation_is_an_arithmetic_error():
    # S ~ 1e-299: the quartic's root is not resolved in floating point (before: a division
    # by zero in Lund's criterion); the CLI reports an ArithmeticError as "broke down
    # numerically" (tests/cli/test_cli_errors.py). S ~ 1e-3 stays an ordinary point.
    b = JournalBearing.from_dimensions(diameter=0.1, length=0.05, radial_clearance=90e-6,
                                       viscosity=1e-300, model="short")
    with pytest.raises(ArithmeticError, match="not resolved in floating point"):
        b.equilibrium(1373.0, 314.0)
    b = JournalBearing.from_dimensions(diameter=0.1, length=0.05, radial_clearance=90e-6,
                                       viscosity=2e-5, model="short")
    op = b.equilibrium(1373.0, 314.0)
    assert op.converged and 1e-4 < op.sommerfeld_number < 1e-2
