"""The numba Reynolds kernel against a readable NumPy/SciPy twin of the same discrete system.

The twin assembles the finite-volume operator as a sparse matrix from the formulas in the
kernel's docstring (written independently, vectorised) and solves it directly; with
cavitation the kernel's field is checked against the complementarity conditions of the
projected problem instead of against another iterative solver.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from uqrotor.errors import ContactError, ConvergenceError
from uqrotor.kernels import reynolds as kr
from uqrotor.physics.bearing import BearingGeometry, Grid, ReynoldsProblem
from uqrotor.physics.bearing.reynolds import sparse_operator

C = 90e-6
MU = 0.02
OMEGA = 314.159


def reference_system(problem: ReynoldsProblem, x, y, vx=0.0, vy=0.0, omega=OMEGA):
    """Sparse operator A and right-hand side b with A p = b on free nodes (NumPy twin)."""
    g = problem.geometry
    m, n = problem.grid.shape
    th = problem.theta
    dth = 2 * math.pi / m
    z = problem.z
    dz = g.length / (n - 1)
    mu = problem.viscosity

    def h_at(theta, zz):
        return g.radial_clearance - x * np.cos(theta) - y * np.sin(theta) + 0 * zz

    th_e = th[:, None] + 0.5 * dth
    th_w = th[:, None] - 0.5 * dth
    zz = z[None, :]
    h_e = h_at(th_e, zz)
    h_w = h_at(th_w, zz)
    h_n = h_at(th[:, None], zz + 0.5 * dz)
    mu_e = 0.5 * (mu + np.roll(mu, -1, axis=0))
    mu_n = 0.5 * (mu[:, :-1] + mu[:, 1:])
    ge = h_e**3 / (12 * mu_e) / (g.radius * dth) ** 2
    gn = h_n[:, :-1] ** 3 / (12 * mu_n) / dz**2
    rhs = 0.5 * omega * (h_e - h_w) / dth - vx * np.cos(th)[:, None] - vy * np.sin(th)[:, None]
    idx = np.arange(m * n).reshape(m, n)
    return sparse_operator(ge, gn), rhs.ravel(), idx


def full_problem(grid=None, cavitation="reynolds", tol=1e-10):
    geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C)
    return ReynoldsProblem(geom, grid or Grid(32, 9), MU, cavitation=cavitation, tolerance=tol,
                           max_iterations=100000)


def test_no_cavitation_matches_direct_sparse_solve():
    prob = full_problem(cavitation="none")
    x, y, vx, vy = 20e-6, -35e-6, 1e-3, -2e-3
    sol = prob.solve(x, y, vx, vy, OMEGA, warm_start=False)
    a, b, idx = reference_system(prob, x, y, vx, vy)
    free = idx[:, 1:-1].ravel()
    p_ref = np.zeros(a.shape[0])
    p_ref[free] = spla.spsolve(a[free][:, free].tocsc(), b[free])
    # the SOR stops at relative update 1e-10: the field agrees to ~1e-8 of its maximum
    err = np.max(np.abs(sol.pressure.ravel() - p_ref)) / np.max(np.abs(p_ref))
    assert err < 1e-7
    assert sol.converged and sol.residual < 1e-7


def test_cavitation_satisfies_complementarity():
    """p >= 0; A p = b where p > 0; A p - b <= 0 where p = 0 (the LCP of Swift-Stieber)."""
    prob = full_problem()
    x, y = 10e-6, -60e-6
    sol = prob.solve(x, y, 0.0, 0.0, OMEGA, warm_start=False)
    a, b, idx = reference_system(prob, x, y)
    p = sol.pressure.ravel()
    free = idx[:, 1:-1].ravel()
    r = (a @ p - b)[free]
    scale = np.max(np.abs(b[free]))
    pf = p[free]
    assert pf.min() >= 0.0
    active = pf > 1e-9 * pf.max()
    assert np.max(np.abs(r[active])) < 1e-6 * scale
    # at a cavitated node the unconstrained Gauss-Seidel value (A p - b) / D + p would be
    # negative: with p = 0 there, A p - b <= 0, i.e. the constraint p >= 0 is binding
    assert np.max(r[~active]) < 1e-6 * scale
    assert (~active).sum() > 0.3 * active.size  # about half the film is ruptured


def test_symmetric_half_sweep_equals_full_sweep():
    prob = full_problem(Grid(48, 13), tol=1e-10)
    state = prob.state_vector(15e-6, -50e-6, 0.0, 0.0, OMEGA)
    out = []
    for sym in (0.0, 1.0):
        p = prob.initial_pressure()
        opts = prob._opts.copy()
        opts[4], opts[5] = 1.0, sym
        res = kr.film_force(p, prob.boundary.fixed, prob.boundary.pressure,
                            prob.extra_thickness, prob.viscosity, prob._mfac, prob.geo, state,
                            opts, prob.trig, np.empty(kr.work_size(48, 13)))
        assert res[6] == kr.STATUS_CONVERGED
        out.append((p, np.array(res[:2])))
    assert np.max(np.abs(out[0][0] - out[1][0])) < 1e-7 * out[0][0].max()
    np.testing.assert_allclose(out[0][1], out[1][1], rtol=1e-7)


def test_warm_and_cold_starts_reach_the_same_force():
    prob = full_problem(Grid(64, 17), tol=1e-8)
    cold = prob.solve(5e-6, -40e-6, 0, 0, OMEGA, warm_start=False)
    prob.solve(0.0, -30e-6, 0, 0, OMEGA, warm_start=False)
    warm = prob.solve(5e-6, -40e-6, 0, 0, OMEGA)
    np.testing.assert_allclose(warm.force, cold.force, rtol=1e-6)


def test_contact_and_non_convergence_are_reported():
    prob = full_problem()
    with pytest.raises(ContactError, match="eccentricity ratio must be < 1, got 1.1"):
        prob.solve(0.0, -1.1 * C, 0, 0, OMEGA)
    strict = ReynoldsProblem(prob.geometry, prob.grid, MU, tolerance=1e-9, max_iterations=3)
    with pytest.raises(ConvergenceError, match="did not converge in 3 sweeps") as info:
        strict.solve(0.0, -0.5 * C, 0, 0, OMEGA)
    assert info.value.iterations == 3
    flagged = strict.solve(0.0, -0.5 * C, 0, 0, OMEGA, raise_on_failure=False)
    assert not flagged.converged and flagged.status == "not converged"


def test_axial_weights_integrate_a_parabola_exactly():
    for n in (5, 6, 9, 16, 17):
        length = 0.05
        z = np.linspace(-length / 2, length / 2, n)
        w = kr.axial_weights(n, length / (n - 1))
        assert math.isclose(np.sum(w * (length**2 / 4 - z**2)), length**3 / 6, rel_tol=1e-12)
        assert math.isclose(np.sum(w * z**3), 0.0, abs_tol=1e-15)


@pytest.mark.parametrize("eps, cavitation", [(0.3, "reynolds"), (0.7, "reynolds"),
                                             (0.5, "none")])
def test_linearised_coefficients_match_finite_differences(eps, cavitation):
    """Step-size study: central differences of the force converge to the linearised result.

    Steps 1e-2 .. 1e-4 of c: the difference shrinks ~quadratically (truncation) until the SOR
    tolerance (1e-11 here) sets a floor; at 1e-4 c it must agree within 1e-3 of |K|.
    """
    prob = full_problem(Grid(48, 13), cavitation=cavitation, tol=1e-11)
    x, y = 0.3 * eps * C, -math.sqrt(1 - 0.09) * eps * C
    sol = prob.solve(x, y, 0, 0, OMEGA, warm_start=False)
    derivs, _, _ = prob.perturbations(sol, x, y, 0, 0, OMEGA)
    jac = derivs[:4, :2].T  # jac[i, k] = dF_i/dq_k
    scale = np.max(np.abs(jac[:, :2]))
    errs = []
    for rel in (1e-2, 1e-3, 1e-4):
        h = rel * C
        fd = np.empty((2, 2))
        for k, (dx, dy) in enumerate(((h, 0.0), (0.0, h))):
            fp = prob.solve(x + dx, y + dy, 0, 0, OMEGA, warm_start=False).force
            fm = prob.solve(x - dx, y - dy, 0, 0, OMEGA, warm_start=False).force
            fd[:, k] = (fp - fm) / (2 * h)
        errs.append(np.max(np.abs(fd - jac[:, :2])) / scale)
    assert errs[-1] < 1e-3
    assert errs[1] < errs[0]
    # squeeze (velocity) derivatives: the force is linear in (vx, vy) on a fixed active set
    hv = 1e-4 * C * OMEGA
    fvp = prob.solve(x, y, hv, 0, OMEGA, warm_start=False).force
    fvm = prob.solve(x, y, -hv, 0, OMEGA, warm_start=False).force
    np.testing.assert_allclose((fvp - fvm) / (2 * hv), jac[:, 2], rtol=2e-3,
                               atol=2e-3 * np.max(np.abs(jac[:, 2:])))


def test_odd_circumferential_count_converges_to_the_same_field():
    """An odd n_theta breaks the red-black colouring at the seam only: still a convergent SOR
    ordering, same discrete solution as the direct solve."""
    prob = full_problem(Grid(33, 9), cavitation="none")
    x, y = 10e-6, -45e-6
    sol = prob.solve(x, y, 0.0, 0.0, OMEGA, warm_start=False)
    a, b, idx = reference_system(prob, x, y)
    free = idx[:, 1:-1].ravel()
    p_ref = np.zeros(a.shape[0])
    p_ref[free] = spla.spsolve(a[free][:, free].tocsc(), b[free])
    assert np.max(np.abs(sol.pressure.ravel() - p_ref)) < 1e-7 * np.max(np.abs(p_ref))


def test_tilt_perturbations_converge_and_match_finite_differences():
    """Tilt perturbation fields are antisymmetric in z (no net force): the stopping rule must
    still terminate, and the moment derivatives must match central differences."""
    prob = full_problem(Grid(48, 13), tol=1e-9)
    x, y = 10e-6, -40e-6
    sol = prob.solve(x, y, 0, 0, OMEGA, warm_start=False)
    derivs, its, _ = prob.perturbations(sol, x, y, 0, 0, OMEGA, n_pert=8)
    assert np.all(its < prob.max_iterations)
    h = 1e-6  # rad; L/2 * h = 25 nm = 3e-4 c
    mp = prob.solve(x, y, 0, 0, OMEGA, tilt=(h, 0.0), warm_start=False).moment
    mm = prob.solve(x, y, 0, 0, OMEGA, tilt=(-h, 0.0), warm_start=False).moment
    fd = (mp - mm) / (2 * h)
    np.testing.assert_allclose(derivs[4, 2:], fd, rtol=2e-3, atol=2e-3 * np.max(np.abs(fd)))
    # an aligned journal: tilting it gives a moment but (by symmetry) no net force; compare
    # with the force a parallel shift of the bearing edge (L/2 * tilt) would give
    scale = np.max(np.abs(derivs[0, :2])) * 0.5 * prob.geometry.length
    assert np.max(np.abs(derivs[4, :2])) < 1e-6 * scale


@pytest.mark.parametrize("m", [8, 9, 32, 33])
def test_split_layout_round_trip_and_ghosts(m):
    """The colour-split layout holds every node once and its ghost slots hold the periodic
    neighbours across the seam (node i = 2 (k - 1) + s, modulo m), for even and odd m."""
    n = 7
    p = np.arange(m * n, dtype=float).reshape(m, n) + 1.0
    pc, _, _, _ = kr._split_views(np.full(kr.work_size(m, n), np.nan), m, n)
    kr._split_field(p, pc)
    for j in range(n):
        for c in range(2):
            s = (c + j) % 2
            nl = (m - s + 1) // 2
            for k in range(nl + 2):
                assert pc[c, j, k] == p[(2 * (k - 1) + s) % m, j]
    back = np.zeros_like(p)
    kr._unsplit(pc, back, n)
    np.testing.assert_array_equal(back, p)


def test_odd_circumferential_count_keeps_gauss_seidel_order_at_the_seam():
    """Regression: with odd n_theta the seam joins two nodes of one colour. Reading the stale
    value of the first across the seam coupled the pair like Jacobi, which the over-relaxation
    (omega 1.79 on 121x21) destabilised: the paper-001 starved bearing (5 mm hole at 180 deg,
    supply 25 kPa, cavitation -2 kPa gauge) stalled at residual 3e-2 after 20000 sweeps. In
    Gauss-Seidel order the odd grid needs the sweeps of its even neighbour (57 on 120x21)."""
    from uqrotor.physics.bearing import SupplyHole

    geom = BearingGeometry(diameter=0.038, length=0.02, radial_clearance=40.5e-6,
                           supply_holes=(SupplyHole(diameter=5e-3, angle_deg=180.0),),
                           supply_pressure=25e3, cavitation_pressure=-2e3)
    sweeps = {}
    for grid in (Grid(120, 21), Grid(121, 21), Grid(63, 16), Grid(64, 16)):
        prob = ReynoldsProblem(geom, grid, 0.0283, max_iterations=2000)
        sol = prob.solve(6.4e-6, -1.33e-6, 0.0, 0.0, 879.6, warm_start=False)
        sweeps[grid.shape] = sol.iterations
    # same ordering => same contraction: within 20 % (a sweep or two of stopping-rule noise)
    assert sweeps[(121, 21)] <= 1.2 * sweeps[(120, 21)]
    assert sweeps[(63, 16)] <= 1.2 * sweeps[(64, 16)]
