"""Mass-conserving (JFO / Elrod-Adams) cavitation: kernels.jfo and cavitation='jfo'.

Closed forms (1-D pocket slider with rupture and reformation, long journal bearing),
discrete mass conservation against an independent NumPy flux balance, agreement with the
Reynolds (Swift-Stieber) model where the film is well fed, the starved bearing of paper 001,
grid convergence, difference coefficients and input errors. See docs/design/jfo.md.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from uqrotor.errors import ConvergenceError, InvalidInputError
from uqrotor.kernels import jfo as kj
from uqrotor.kernels import reynolds as kr
from uqrotor.physics.bearing import BearingGeometry, Grid, JournalBearing, SupplyHole
from uqrotor.physics.bearing.reynolds import ReynoldsProblem

# paper 001 (Smolik, Polach, Rendl), Tab. 1: D 38 mm, L 20 mm, c 40.5 um, mu 28.3 mPa s,
# 5 mm supply bore at 180 deg (here in uqrotor's frame: the horizontal side; the bundled
# data/bearings/smolik_poorly_lubricated.toml reads the paper's angle from the top and puts
# the bore at the bottom, 270 deg), supply 1.25 bar abs, ambient 1.00 bar, saturation 0.98 bar
# -> gauge supply 25 kPa, cavitation -2 kPa; speed 140 Hz (inside the 0.9X band, 130-160 Hz)
P001 = dict(diameter=0.038, length=0.020, radial_clearance=40.5e-6,
            supply_holes=(SupplyHole(diameter=5e-3, angle_deg=180.0),),
            supply_pressure=25e3, cavitation_pressure=-2e3)
MU001 = 0.0283
OMEGA001 = 2 * math.pi * 140.0


def starved_geometry():
    return BearingGeometry(**P001)


def numpy_net_flux(prob, p, theta, x, y, vx, vy, omega):
    """Net volumetric inflow [m^3/s] of every control volume, written independently of the
    kernel from the discretisation of docs/design/jfo.md: face film from the journal
    position, face viscosity the nodal mean, Couette flux ``U/2 h_face theta_upwind``,
    Poiseuille ``-h^3/(12 mu) dp/ds``, squeeze ``theta dh/dt`` per unit area."""
    g = prob.geometry
    m, n = p.shape
    r, dth, dz = g.radius, 2 * math.pi / m, g.length / (n - 1)
    th = prob.theta
    mu = prob.viscosity
    h_e = (g.radial_clearance - x * np.cos(th + dth / 2) - y * np.sin(th + dth / 2))[:, None]
    h_n = (g.radial_clearance - x * np.cos(th) - y * np.sin(th))[:, None] * np.ones((1, n - 1))
    mu_e = 0.5 * (mu + np.roll(mu, -1, 0))
    mu_n = 0.5 * (mu[:, 1:] + mu[:, :-1])
    # east-face flow (+theta) per face [m^3/s], theta of the upwind (west) node
    qe = (omega * r / 2 * h_e * theta
          - h_e**3 / (12 * mu_e) * (np.roll(p, -1, 0) - p) / (r * dth)) * dz
    qn = -h_n**3 / (12 * mu_n) * (p[:, 1:] - p[:, :-1]) / dz * r * dth
    dhdt = (-vx * np.cos(th) - vy * np.sin(th))[:, None]
    inflow = np.zeros((m, n))
    inflow += np.roll(qe, 1, 0) - qe
    inflow[:, :-1] -= qn
    inflow[:, 1:] += qn
    inflow -= theta * dhdt * r * dth * dz
    return inflow, qe


# -- closed forms -------------------------------------------------------------------------
def pocket_slider(n_cells):
    """1-D parallel slider with a pocket, inlet pressurised, run through the kernel.

    Slider ``0 <= s <= Ls`` (the circumference between a fixed inlet column at ``p_s`` and a
    fixed outlet column at 0), land ``h1``, pocket ``h2 = 2 h1`` on ``(Ls/4, 3 Ls/4)``. A
    1000 m long bearing makes the axial conductance ~1e-11 of the circumferential one: 1-D.

    Closed form (JFO, p_cav = 0): the inlet land carries ``Q = U h1/2 + h1^3 p_s/(12 mu a)``
    and the film ruptures at the pocket edge ``a``; the cavitated pocket carries the content
    ``theta = 2 Q / (U h2)`` by Couette flow; the film reforms at ``f`` where the full-film
    flow of the rest of the pocket and the outlet land equals Q:
    ``b - f = (Q - U h1/2)(Ls - b) h2^3 / ((U h2/2 - Q) h1^3)``; pressure linear in each
    full-film segment, peak ``p_b = 12 mu (Q - U h1/2)(Ls - b) / h1^3`` at ``b``. ``p_s`` is
    chosen to put the front half way through the pocket.
    """
    radius, omega, mu = 0.05, 100.0, 0.02
    u = omega * radius
    h1, h2 = 20e-6, 40e-6
    m = n_cells * 4 // 3
    n = 5
    dx = radius * 2 * math.pi / m
    ls = n_cells * dx
    a, b = 0.25 * ls, 0.75 * ls
    r3 = (h2 / h1) ** 3
    target = 0.5 * (b - a)
    q = (target * u * h2 / 2 + r3 * (ls - b) * u * h1 / 2) / (target + r3 * (ls - b))
    ps = (q - u * h1 / 2) * 12 * mu * a / h1**3
    s = np.arange(m) * dx
    dh = np.zeros((m, n))
    dh[(s > a) & (s < b), :] = h2 - h1
    fixed = np.ones((m, n), np.uint8)
    fixed[1:n_cells, 1:-1] = 0
    pfix = np.zeros((m, n))
    pfix[0, :] = ps
    mu_a = np.full((m, n), mu)
    geo = np.array([h1, radius, 1e3, 0.0, 0.0])
    state = np.array([0, 0, 0, 0, 0, 0, 0, 0, omega], float)
    opts = np.array([2.0, 1.9, 1e-9, 200000, 0.0, 0.0, 1.0])
    p = pfix.copy()
    theta = np.ones((m, n))
    out = kj.jfo_film_force(p, theta, fixed, pfix, dh, mu_a, kr.viscosity_factors(mu_a, geo),
                            geo, state, opts, kr.trig_tables(m, 0.0),
                            np.empty(kj.jfo_work_size(m, n)))
    front = b - (q - u * h1 / 2) * (ls - b) * r3 / (u * h2 / 2 - q)
    p_b = 12 * mu * (q - u * h1 / 2) * (ls - b) / h1**3

    def exact(x):
        if x <= a:
            return ps * (1 - x / a)
        if x <= front:
            return 0.0
        if x <= b:
            return p_b * (x - front) / (b - front)
        return p_b * (ls - x) / (ls - b)

    pe = np.array([exact(x) for x in s[:n_cells + 1]])
    return dict(out=out, p=p[:n_cells + 1, 2], theta=theta[:n_cells + 1, 2], pe=pe, p_b=p_b,
                theta_cav=2 * q / (u * h2), front_cell=front / dx, a_cell=a / dx)


def test_pocket_slider_closed_form_rupture_transport_reformation():
    """Against the closed form of :func:`pocket_slider`. The discrete pocket edges are faces
    of mean thickness (h1 + h2)/2, a first-order smearing: the pressure error is 0.25 % of
    the peak on 60 cells and halves with each refinement (measured 2.5e-3, 1.2e-3); the
    tolerances are 1.5x those. The cavitated content equals 2Q/(U h2) to round-off (pure
    Couette transport at constant h) except in the two edge cells: the first sits behind
    the smeared step face, the front node is partly filled (the front lies inside it)."""
    errs = []
    for cells in (60, 120):
        r = pocket_slider(cells)
        assert r["out"][6] == 0 and r["out"][5] < 1e-9
        err = np.max(np.abs(r["p"] - r["pe"])) / r["p_b"]
        errs.append(err)
        cav = np.where(r["theta"] < 1.0)[0]
        # rupture at the pocket's leading edge, reformation at the closed-form front
        assert abs(cav.min() - r["a_cell"]) <= 1.0
        assert abs(cav.max() - r["front_cell"]) <= 1.0
        interior = r["theta"][cav[1:-1]]  # the edge nodes sit next to the smeared step
        np.testing.assert_allclose(interior, r["theta_cav"], rtol=1e-9)
    assert errs[0] < 3.75e-3 and errs[1] < 1.9e-3
    assert errs[1] < 0.6 * errs[0]  # first order: the error halves


def long_bearing_reference(eps, c, radius, mu, omega, groove_deg, width_deg):
    """1-D long-bearing JFO solution for a journal at (0, -eps c) fed by one axial groove
    (p = 0, full film) in the converging zone with ``h(groove) > h_rupture`` (no
    reformation before the groove): full film from the groove's downstream edge with flow
    ``U h_r / 2``, ``dp/dphi = 6 mu omega R^2 (h - h_r) / h^3``, rupture where p returns to 0
    with ``h = h_r`` (Swift-Stieber, which JFO shares), then the film content ``h_r / h``."""
    def h(f):
        return c * (1 + eps * math.sin(f))

    def integral(a, b, hr):
        return quad(lambda f: (h(f) - hr) / h(f) ** 3, a, b, limit=200, epsabs=1e-2,
                    epsrel=1e-10)[0]

    down = math.radians(groove_deg + 0.5 * width_deg)
    fr = brentq(lambda f: integral(down, f, h(f)), math.radians(271.0),
                math.radians(269.0) + math.pi)
    hr = h(fr)
    k = 6 * mu * omega * radius**2

    def pressure(f):
        f = f % (2 * math.pi)
        f = f if f >= down else f + 2 * math.pi
        return k * integral(down, f, hr) if f <= fr else 0.0

    return fr, hr, pressure


def test_long_bearing_matches_one_dimensional_jfo():
    """L/D = 8, grooves 10 deg at 180 deg (converging zone), eps 0.6: mid-plane pressure
    against the 1-D closed form (quadrature). End leakage decays like exp(-z/R) from the ends,
    so the mid-plane (8 R from each end) is 1-D to ~3e-4; measured max error 3.3e-4 of the
    peak on 180x17; tolerance 1e-3. The rupture node is within one cell (2 deg) of the closed
    form; the content h_r/h is checked away from the rupture cell (where the face upwinding
    smears the transition over a cell) to 2 %."""
    eps, c, radius, mu, omega = 0.6, 1e-4, 0.05, 0.02, 100.0
    fr, hr, pressure = long_bearing_reference(eps, c, radius, mu, omega, 180.0, 10.0)
    g = BearingGeometry(diameter=2 * radius, length=16 * radius, radial_clearance=c,
                        layout="two-axial-groove", groove_angles_deg=(180.0,),
                        groove_width_deg=10.0)
    prob = ReynoldsProblem(g, Grid(180, 17), mu, cavitation="jfo", tolerance=1e-7)
    sol = prob.solve(0.0, -eps * c, 0.0, 0.0, omega)
    j = 8
    phi = prob.theta
    pe = np.array([pressure(f) for f in phi])
    p = sol.pressure[:, j]
    assert np.max(np.abs(p - pe)) < 1e-3 * pe.max()
    th = sol.film_fraction[:, j]
    deg = np.degrees(phi) % 360
    first_cav = deg[np.argmax((th < 1) & (deg > 270))]
    assert abs(first_cav - math.degrees(fr)) <= 2.0 + 1e-9
    h = prob.film_thickness(0.0, -eps * c)[:, j]
    away = (th < 1) & (np.abs(deg - math.degrees(fr)) > 4.0)
    np.testing.assert_allclose(th[away], hr / h[away], rtol=0.02)
    # Reynolds reforms in the converging zone before the groove from no supply: differs
    ref = ReynoldsProblem(g, Grid(180, 17), mu, cavitation="reynolds").solve(
        0.0, -eps * c, 0.0, 0.0, omega)
    assert np.max(np.abs(ref.pressure[:, j] - pe)) > 0.05 * pe.max()


# -- mass conservation ----------------------------------------------------------------------
@pytest.mark.parametrize("velocity", [(0.0, 0.0), (2e-4, -1e-4)])
def test_discrete_mass_conservation(velocity):
    """Starved paper-001 bearing (supply hole, p_cav < 0), with and without squeeze: every
    control volume's net inflow from an independent NumPy flux balance is below 1e-5 of the
    Couette flow through a cell (tolerance 1e-7 relative mass residual, plus round-off of the
    differences of O(1) fluxes); the kernel's own residual agrees; and globally the supply
    inflow equals side leakage + squeeze uptake to the same level."""
    g = starved_geometry()
    prob = ReynoldsProblem(g, Grid(120, 21), MU001, cavitation="jfo", tolerance=1e-8)
    x, y = 8e-6, -14e-6
    vx, vy = velocity
    sol = prob.solve(x, y, vx, vy, OMEGA001)
    assert sol.converged and sol.residual <= 1e-8
    th = sol.film_fraction
    assert th.min() < 0.9  # the test exercises a cavitated, partly filled zone
    inflow, qe = numpy_net_flux(prob, sol.pressure, th, x, y, vx, vy, OMEGA001)
    free = ~prob.boundary.fixed.astype(bool)
    scale = np.max(np.abs(qe))
    assert np.max(np.abs(inflow[free])) < 1e-5 * scale
    flows = prob.flows(sol, x, y, vx, vy, OMEGA001)
    assert abs(flows["imbalance"]) < 1e-6 * flows["supply_inflow"]
    assert flows["imbalance"] == pytest.approx(inflow[free].sum(), abs=1e-6 * scale)
    assert flows["supply_inflow"] == pytest.approx(
        flows["side_flow"] + flows["squeeze"] + flows["imbalance"], rel=1e-9)
    if velocity == (0.0, 0.0):
        assert flows["squeeze"] == 0.0
        assert flows["supply_inflow"] == pytest.approx(flows["side_flow"], rel=1e-5)
    else:
        assert abs(flows["squeeze"]) > 0.01 * flows["side_flow"]
    # the Reynolds film at the same state does not balance (it creates oil where it reforms)
    rsol = ReynoldsProblem(g, Grid(120, 21), MU001).solve(x, y, vx, vy, OMEGA001)
    rin, _ = numpy_net_flux(prob, rsol.pressure, np.ones_like(th), x, y, vx, vy, OMEGA001)
    assert np.max(np.abs(rin[free])) > 1e-2 * scale


# -- JFO vs Reynolds ------------------------------------------------------------------------
def test_well_fed_full_bearing_agrees_with_reynolds():
    """360 deg bush fed by one axial groove at ambient pressure at 150 deg, just upstream of
    the converging zone (attitude ~67 deg puts the thickest film at ~157 deg): the film
    is full from the groove, ruptures where Swift-Stieber puts it and is fed again at the
    groove, so JFO and Reynolds solve the same discrete problem in the pressurised zone.
    Equilibria agree to the solver tolerance (measured 1e-6 in eps, 1e-4 deg): tolerance
    1e-4 relative and 0.01 deg. Stiffness: JFO by central differences (step 1e-3 c), Reynolds
    by the linearised route; agree within 2 % of the largest coefficient (the difference
    quotient straddles switching nodes; measured below 1 %)."""
    g = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6,
                        layout="two-axial-groove", groove_angles_deg=(150.0,),
                        groove_width_deg=10.0)
    omega = 3000 * 2 * math.pi / 60
    opr = JournalBearing(g, 0.02).equilibrium(1373.0, omega)
    opj = JournalBearing(g, 0.02, cavitation="jfo").equilibrium(1373.0, omega)
    assert opj.converged
    assert opj.eccentricity_ratio == pytest.approx(opr.eccentricity_ratio, rel=1e-4)
    assert abs(opj.attitude_angle_deg - opr.attitude_angle_deg) < 0.01
    kscale = np.max(np.abs(opr.stiffness))
    assert np.max(np.abs(opj.stiffness - opr.stiffness)) < 0.02 * kscale
    cscale = np.max(np.abs(opr.damping))
    assert np.max(np.abs(opj.damping - opr.damping)) < 0.05 * cscale
    # mass balance at equilibrium: the groove feeds exactly the side leakage
    assert opj.inlet_flow == pytest.approx(opj.side_flow, rel=0.02)
    assert opj.film_fraction.shape == opj.pressure.shape
    assert opj.film_fraction.min() < 1.0


def test_two_axial_groove_loaded_pad_identical_unloaded_pad_unfed():
    """Standard two-axial-groove bearing (grooves at 0 and 180 deg, 20 deg wide), journal at
    eps 0.3 below and right of centre. The full-length grooves decouple the pads. The loaded
    pad (190-350 deg) is fed with a full film by its groove: JFO and Reynolds pressures
    there agree to the solver tolerance (1e-4 of the peak). The upper pad starts diverging
    at the groove, so under JFO its film ruptures at once and the content h_g/h never
    refills the gap before the next groove: no pressure; Reynolds instead reforms from
    nothing and builds a small hump. The JFO force therefore equals the Reynolds force minus
    the Reynolds upper-pad force (to 1e-3 of the force)."""
    g = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6,
                        layout="two-axial-groove")
    omega = 3000 * 2 * math.pi / 60
    eps = 0.3
    x, y = 0.5 * eps * 90e-6, -math.sqrt(0.75) * eps * 90e-6
    pj = ReynoldsProblem(g, Grid(72, 17), 0.02, cavitation="jfo").solve(x, y, 0, 0, omega)
    prob_r = ReynoldsProblem(g, Grid(72, 17), 0.02)
    pr = prob_r.solve(x, y, 0, 0, omega)
    deg = np.degrees(prob_r.theta) % 360
    lower = deg > 180
    upper = ~lower
    peak = pr.pressure.max()
    assert np.max(np.abs(pj.pressure[lower] - pr.pressure[lower])) < 1e-4 * peak
    assert np.max(np.abs(pj.pressure[upper])) < 1e-6 * peak
    assert pr.pressure[upper].max() > 0.05 * peak
    p_up = np.where(upper[:, None], pr.pressure, 0.0)
    f_up = np.array(kr.integrate_force(p_up, prob_r.geo, prob_r.trig)[:2])
    fj = pj.force
    assert np.linalg.norm(fj - (pr.force - f_up)) < 1e-3 * np.linalg.norm(pr.force)
    # the unloaded-pad hump is 5 % of the Reynolds force at this state
    assert np.linalg.norm(fj - pr.force) > 0.02 * np.linalg.norm(pr.force)


def test_starved_bearing_paper001():
    """Paper 001's poorly lubricated bearing (5 mm hole at 180 deg, gauge supply 25 kPa,
    cavitation -2 kPa; 120x21: the paper's 121x21 made even, which put the hole on the same
    nodes as the other tests; the Reynolds solver used for the comparison once stalled on
    odd n_theta, fixed since, see test_reynolds_kernel), 800 N at 140 Hz. Under
    JFO only the band of the circumference downstream of the hole is full; elsewhere the
    film reaching the
    converging zone is the partly filled content of the cavitated zone, so it reforms late
    (theta < 1 at the start of the converging zone off the hole's band) and the pressure
    zone is shorter. Measured: eps 0.446 vs 0.370 (Reynolds), attitude 39.7 vs 60.7 deg,
    side flow 1.2e-6 vs 4.0e-6 m^3/s. Asserted: eps at least 10 % larger, attitude at least
    10 deg smaller, side flow less than half, the hole feeds the side flow (JFO mass
    balance), theta < 0.8 at the hole's angle off its band and 1 inside it."""
    g = starved_geometry()
    kw = dict(grid="120x21")
    opr = JournalBearing(g, MU001, **kw).equilibrium(800.0, OMEGA001)
    b = JournalBearing(g, MU001, cavitation="jfo", **kw)
    opj = b.equilibrium(800.0, OMEGA001)
    assert opj.converged
    assert opj.eccentricity_ratio > 1.1 * opr.eccentricity_ratio
    assert opj.attitude_angle_deg < opr.attitude_angle_deg - 10.0
    assert opj.side_flow < 0.5 * opr.side_flow
    assert opj.inlet_flow == pytest.approx(opj.side_flow, rel=0.02)
    th = opj.film_fraction
    prob = b.problem
    deg = np.degrees(prob.theta) % 360
    i_hole = int(np.argmin(np.abs(deg - 180.0)))
    i_after = int(np.argmin(np.abs(deg - 200.0)))  # converging zone, past the hole
    assert th[i_hole, 10] == 1.0  # hole node: full
    assert th[i_after, 10] == 1.0  # full band downstream of the hole
    assert th[i_after, 3] < 0.8  # off the band: the reformation zone is partly filled
    # and there the Reynolds film is already pressurised, the JFO one is not
    sol_r = JournalBearing(g, MU001, **kw).solve(opj.x, opj.y, 0.0, 0.0, OMEGA001)
    assert sol_r.pressure[i_after, 3] > 1e5
    assert opj.pressure[i_after, 3] == pytest.approx(g.cavitation_pressure)
    # JSON summary: the film fraction and supply flow appear for the JFO film only
    d = opj.to_dict()
    assert d["min_film_fraction"] == pytest.approx(float(th.min()))
    assert d["inlet_flow_m3_s"] == pytest.approx(opj.side_flow, rel=0.02)
    assert "min_film_fraction" not in opr.to_dict()


def test_grid_convergence_of_jfo_load():
    """One 20 deg axial groove at 90 deg, journal displaced along +x (eps 0.5): the groove
    sits in the diverging zone, the film ruptures behind it, the content h_g/h refills the
    gap in the converging zone (a JFO reformation front, ~270 deg) and the pressure zone
    runs from there through the minimum film. Load on 72x17, 144x33, 288x65 (grooves on
    grid lines): the changes shrink at first order (the upwinded content and the front
    cell; measured 9.1 N then 4.7 N, ratio 1.9), asserted ratio 1.5-3; the Richardson
    estimate of the 72x17 (default-grid) error is 0.65 %, asserted < 1 %. (Reynolds at the
    same state converges faster and is 4 % off: it reforms at the thickest film.)"""
    g = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6,
                        layout="two-axial-groove", groove_angles_deg=(90.0,),
                        groove_width_deg=20.0)
    omega = 3000 * 2 * math.pi / 60
    x, y = 0.5 * 90e-6, 0.0
    loads = []
    for grid in ((72, 17), (144, 33), (288, 65)):
        prob = ReynoldsProblem(g, Grid(*grid), 0.02, cavitation="jfo", tolerance=1e-7)
        loads.append(np.linalg.norm(prob.solve(x, y, 0.0, 0.0, omega).force))
    d1, d2 = loads[0] - loads[1], loads[1] - loads[2]
    assert 1.5 < d1 / d2 < 3.0
    limit = loads[2] - d2 * d2 / (d1 - d2)  # Richardson with the observed ratio
    assert abs(loads[0] - limit) / limit < 0.01
    rey = ReynoldsProblem(g, Grid(72, 17), 0.02).solve(x, y, 0.0, 0.0, omega)
    assert np.linalg.norm(rey.force) > 1.02 * limit


# -- coefficients ---------------------------------------------------------------------------
def test_difference_coefficients_step_study():
    """Central-difference stiffness of the starved bearing at steps 1e-2, 1e-3, 1e-4 c:
    the steps 1e-3 and 1e-4 agree within 1 % of the largest coefficient (truncation
    O(step^2) below the switching noise), 1e-2 is still within 5 %; the default step is
    1e-3."""
    g = starved_geometry()
    prob = ReynoldsProblem(g, Grid(120, 21), MU001, cavitation="jfo")
    x, y = 8e-6, -14e-6
    sol = prob.solve(x, y, 0.0, 0.0, OMEGA001)
    ks = {}
    for step in (1e-2, 1e-3, 1e-4):
        d, _, res = prob.difference_derivatives(sol, x, y, 0.0, 0.0, OMEGA001, step=step)
        assert np.all(res <= 1e-8)
        ks[step] = -d[:2, :2].T
    scale = np.max(np.abs(ks[1e-3]))
    assert np.max(np.abs(ks[1e-3] - ks[1e-4])) < 0.01 * scale
    assert np.max(np.abs(ks[1e-2] - ks[1e-3])) < 0.05 * scale


# -- status, warm start, input errors -------------------------------------------------------
def test_warm_start_and_nonconvergence_status():
    g = starved_geometry()
    prob = ReynoldsProblem(g, Grid(120, 21), MU001, cavitation="jfo", max_iterations=3)
    with pytest.raises(ConvergenceError, match="JFO .* did not converge in 3 sweeps"):
        prob.solve(8e-6, -14e-6, 0.0, 0.0, OMEGA001)
    sol = prob.solve(8e-6, -14e-6, 0.0, 0.0, OMEGA001, raise_on_failure=False)
    assert not sol.converged and sol.iterations == 3
    prob = ReynoldsProblem(g, Grid(120, 21), MU001, cavitation="jfo")
    cold = prob.solve(8e-6, -14e-6, 0.0, 0.0, OMEGA001)
    warm = prob.solve(8.08e-6, -14.14e-6, 0.0, 0.0, OMEGA001)
    assert warm.iterations < cold.iterations
    again = prob.solve(8e-6, -14e-6, 0.0, 0.0, OMEGA001, pressure=cold.pressure,
                       film_fraction=cold.film_fraction)
    np.testing.assert_allclose(again.force, cold.force, rtol=1e-5)
    b = JournalBearing(g, MU001, cavitation="jfo", grid="120x21")
    fx, fy = b.force(8e-6, -14e-6, 0.0, 0.0, OMEGA001)
    np.testing.assert_allclose([fx, fy], cold.force, rtol=1e-4)


def test_bad_input():
    g = starved_geometry()
    with pytest.raises(InvalidInputError, match="cavitation must be one of .*'jfo'.* got 'elrod'"):
        JournalBearing(g, MU001, cavitation="elrod")
    full = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6)
    with pytest.raises(InvalidInputError, match="cavitation 'jfo' needs an oil supply"):
        JournalBearing(full, 0.02, cavitation="jfo")
    with pytest.raises(InvalidInputError,
                       match="cavitation must be 'reynolds' or 'none' with thermal model 'thd'"):
        JournalBearing(g, lubricant="ISO-VG-32", thermal="thd", cavitation="jfo")
    prob = ReynoldsProblem(g, Grid(120, 21), MU001, cavitation="jfo")
    with pytest.raises(InvalidInputError, match="film_fraction must be a finite array"):
        prob.solve(0.0, -1e-5, 0.0, 0.0, OMEGA001, film_fraction=np.ones((3, 3)))
    with pytest.raises(InvalidInputError, match="film_fraction must be None"):
        ReynoldsProblem(g, Grid(120, 21), MU001).solve(0.0, -1e-5, 0.0, 0.0, OMEGA001,
                                                       film_fraction=np.ones((120, 21)))


def test_reversed_rotation_mirrors_the_film():
    """Mirror symmetry about the y axis: a groove at 90 deg maps onto itself, x -> -x and
    omega -> -omega (the upwind side and the sweep direction reverse). The mirrored solve
    must give (-Fx, Fy) and the mirrored film fraction to solver tolerance (1e-5)."""
    g = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6,
                        layout="two-axial-groove", groove_angles_deg=(90.0,),
                        groove_width_deg=20.0)
    prob = ReynoldsProblem(g, Grid(72, 17), 0.02, cavitation="jfo")
    a = prob.solve(30e-6, -20e-6, 0.0, 0.0, 300.0, warm_start=False)
    b = prob.solve(-30e-6, -20e-6, 0.0, 0.0, -300.0, warm_start=False)
    np.testing.assert_allclose(b.force, [-a.force[0], a.force[1]],
                               rtol=1e-5 * np.linalg.norm(a.force) / abs(a.force[0]))
    # node i at phi_i = phi0 + i dphi mirrors onto pi - phi_i
    phi = prob.theta
    k = [int(np.argmin(np.abs((np.pi - f - phi + np.pi) % (2 * np.pi) - np.pi))) for f in phi]
    assert np.allclose(np.cos(phi[k]), -np.cos(phi), atol=1e-12)
    assert np.max(np.abs(b.film_fraction[k] - a.film_fraction)) < 1e-3
    assert a.film_fraction.min() < 0.9
