"""Film-force tables (``model="table"``): the scaling identity against the Reynolds solver,
table vs direct forces, invariances, the short-bearing limit, derivative continuity, cache,
fallbacks, and equilibrium / coefficients / Lund threshold against the direct finite film.

The tables here are small (coarse Reynolds grids, loose build tolerances: seconds to build)
and shared per module; the bundled paper-004 bearing on its default grid is checked in
``tests/transient/test_film_table_transient.py`` (one build per session).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from uqrotor import BearingGeometry, JournalBearing
from uqrotor.errors import InvalidInputError
from uqrotor.kernels.short_bearing import short_bearing_force
from uqrotor.physics.bearing.film_table import (
    FilmTable,
    FilmTableFallbackWarning,
    TableSettings,
    film_table_for,
    reference_state,
    table_key,
)
from uqrotor.physics.bearing.grid import Grid
from uqrotor.physics.bearing.reynolds import ReynoldsProblem

C = 90e-6
TWO_GROOVE = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C,
                             layout="two-axial-groove", groove_width_deg=20.0)
FULL = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C)
#: small tables (seconds to build): 36x9 / 32x9 Reynolds grids, 2 % build tolerance; the
#: bundled bearing's default table (72x17, 0.4 %) is tested in the transient module
SMALL = TableSettings(eps_max=0.95, tolerance=2e-2, top_tolerance=5e-2, n_check=100,
                      n_beta=16)
GRID_2G = Grid(36, 9)
GRID_FULL = Grid(32, 9)


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("film_tables")


@pytest.fixture(scope="module")
def table_2g(cache):
    return film_table_for(TWO_GROOVE, GRID_2G, settings=SMALL, cache=cache, n_jobs=1,
                          progress=False)


@pytest.fixture(scope="module")
def table_full(cache):
    return film_table_for(FULL, GRID_FULL, settings=SMALL, cache=cache, n_jobs=1,
                          progress=False)


def _random_states(rng, n, eps_top=0.9, omega=(100.0, 800.0)):
    """Journal states (x, y, vx, vy, omega): eps up to ``eps_top``, velocities up to
    ``c omega`` in any direction (so omega - 2 phi' takes both signs)."""
    out = []
    for _ in range(n):
        eps = rng.uniform(0.0, eps_top)
        ph = rng.uniform(0.0, 2 * math.pi)
        w = rng.uniform(*omega)
        v = rng.uniform(0.0, 1.0) * C * w
        a = rng.uniform(0.0, 2 * math.pi)
        out.append((eps * C * math.cos(ph), eps * C * math.sin(ph), v * math.cos(a),
                    v * math.sin(a), w))
    return out


def _steady_scale(table, geometry, x, y, vx, vy, w, mu):
    """|F| of the steady film at the same position and squeeze magnitude s [N]."""
    eps, ph = math.hypot(x, y) / C, math.atan2(y, x)
    vt = -vx * math.sin(ph) + vy * math.cos(ph)
    vr = vx * math.cos(ph) + vy * math.sin(ph)
    s = math.hypot(eps * table.packed[1][4] * w - 2 * vt / C, 2 * vr / C)
    return mu * s * geometry.length * geometry.radius**3 / C**2 * np.hypot(
        *table.dimensionless(eps, ph, 0.0))


def _error(f_tab, f_dir, f_steady):
    """Table error over max(|F|, steady |F| at the same position and squeeze magnitude)."""
    return float(np.hypot(*(np.asarray(f_tab) - f_dir)) / max(np.hypot(*f_dir), f_steady))


# -- the physics the table rests on ------------------------------------------------------------
@pytest.mark.parametrize("geometry,grid", [(TWO_GROOVE, GRID_2G), (FULL, GRID_FULL)])
def test_scaling_identity_against_the_solver(geometry, grid):
    """The Reynolds force at any state equals ``mu s L R^3 / c^2`` times the dimensionless
    force of the reference state with the same (eps, phi, beta): the pressure depends on
    the state only through eps, phi and the direction of the squeeze vector
    ``(eps (omega - 2 phi'), 2 eps')``, linearly on its magnitude (on the grid, omega
    carries ``kappa = sin(dtheta/2)/(dtheta/2)`` from the face-difference Couette term).
    Checked to the solver tolerance (1e-9 here: 1e-6 relative agreement) at states with
    omega - 2 phi' > 0, < 0, pure squeeze and eps -> 0."""
    rng = np.random.default_rng(3)
    states = _random_states(rng, 6) + [
        (0.3 * C, -0.2 * C, 0.0, 0.0, 300.0),            # steady: beta = 0
        (0.5 * C, 0.1 * C, -0.4 * C * 300, 2.0 * C * 300, 300.0),  # omega - 2 phi' < 0
        (0.0, -0.6 * C, 0.0, -C * 50.0, 0.0),            # pure squeeze, no spin
        (1e-4 * C, 0.0, 0.3 * C * 200, 0.1 * C * 200, 200.0)]      # eps -> 0
    mu = 0.037
    prob = ReynoldsProblem(geometry, grid, mu, tolerance=1e-9)
    ref = ReynoldsProblem(geometry, grid, 1.0, tolerance=1e-9)
    scale = geometry.length * geometry.radius**3 / C**2
    for x, y, vx, vy, w in states:
        f = prob.solve(x, y, vx, vy, w, warm_start=False).force
        eps = math.hypot(x, y) / C
        ph = math.atan2(y, x)
        vr = vx * math.cos(ph) + vy * math.sin(ph)
        vt = -vx * math.sin(ph) + vy * math.cos(ph)
        # the grid's face-difference Couette term carries sin(dtheta/2) / (dtheta/2)
        kappa = math.sin(math.pi / grid.n_theta) / (math.pi / grid.n_theta)
        a, b = eps * kappa * w - 2 * vt / C, 2 * vr / C
        s, beta = math.hypot(a, b), math.atan2(b, a)
        f_ref = ref.solve(*reference_state(eps, ph, beta, C), warm_start=False).force
        expect = mu * s * f_ref  # the reference solve is at mu = 1 Pa s, s = 1 rad/s
        assert np.allclose(f, expect, rtol=1e-6, atol=1e-7 * np.hypot(*f)), (x, y, vx, vy, w)
        assert scale > 0


def test_force_is_zero_without_squeeze(table_2g):
    """s = 0 (no spin and no velocity, or a pure half-speed whirl): no pressure, no force."""
    fx, fy, st = table_2g.force(0.4 * C, 0.1 * C, 0.0, 0.0, 0.0, 0.02, 0.05, 0.05, C)
    assert (fx, fy, st) == (0.0, 0.0, 0)


# -- table against direct solves -------------------------------------------------------------
@pytest.mark.parametrize("name", ["table_2g", "table_full"])
def test_table_forces_match_the_direct_solve(name, request):
    """Forces at 150 random states (eps <= 0.9, any squeeze direction, omega - 2 phi' of
    both signs) against the direct solve on the same grid. The table was accepted at 2 %
    (its check states); independent states: largest error <= 3 % (a maximum over new
    states may exceed the accepted one), median <= 0.3 %. Error over max(|F|, steady |F|)
    (docs/design/film_table.md)."""
    table = request.getfixturevalue(name)
    geometry = TWO_GROOVE if name == "table_2g" else FULL
    grid = GRID_2G if name == "table_2g" else GRID_FULL
    mu = 0.02
    prob = ReynoldsProblem(geometry, grid, mu)
    rng = np.random.default_rng(11)
    errs = []
    for x, y, vx, vy, w in _random_states(rng, 150):
        f_dir = prob.solve(x, y, vx, vy, w).force
        f_tab = table.force(x, y, vx, vy, w, mu, geometry.radius, geometry.length, C)[:2]
        errs.append(_error(f_tab, f_dir, _steady_scale(table, geometry, x, y, vx, vy, w, mu)))
    assert max(errs) <= 3e-2, max(errs)
    assert np.median(errs) <= 3e-3, np.median(errs)


def test_build_record(table_2g):
    info = table_2g.info
    assert info["accepted"] and info["check_error_max_eps95"] <= SMALL.tolerance
    assert info["n_solves"] > 1000 and info["build_seconds"] > 0
    assert info["phi_period"] == pytest.approx(math.pi)  # two grooves 180 deg apart
    assert table_2g.shape == tuple(info["shape"])


def test_viscosity_speed_and_size_scale_out(table_2g):
    """F(lambda mu) = lambda F; F(lambda omega, lambda v) = lambda F (the squeeze vector
    scales); the clearance and the diameter (at fixed L/D) scale out as mu s L R^3 / c^2 -
    and so does the direct solve (checked: the table key is free of mu, c and D)."""
    x, y, vx, vy, w = 0.35 * C, -0.5 * C, 0.1 * C * 300, -0.2 * C * 300, 300.0
    R, L = TWO_GROOVE.radius, TWO_GROOVE.length
    f0 = np.array(table_2g.force(x, y, vx, vy, w, 0.02, R, L, C)[:2])
    f_mu = np.array(table_2g.force(x, y, vx, vy, w, 0.05, R, L, C)[:2])
    f_w = np.array(table_2g.force(x, y, 3 * vx, 3 * vy, 3 * w, 0.02, R, L, C)[:2])
    assert np.allclose(f_mu, 2.5 * f0, rtol=1e-12) and np.allclose(f_w, 3 * f0, rtol=1e-12)
    # the direct solve obeys the same scaling: a bearing twice the size, 1.5x the clearance
    big = BearingGeometry(diameter=0.2, length=0.1, radial_clearance=1.5 * C,
                          layout="two-axial-groove", groove_width_deg=20.0)
    assert table_key(big, GRID_2G, "reynolds", 1e-5, SMALL) == \
        table_key(TWO_GROOVE, GRID_2G, "reynolds", 1e-5, SMALL)
    k = 1.5
    fd_small = ReynoldsProblem(TWO_GROOVE, GRID_2G, 0.02).solve(x, y, vx, vy, w).force
    fd_big = ReynoldsProblem(big, GRID_2G, 0.02).solve(k * x, k * y, k * vx, k * vy, w).force
    # F ~ mu s L R^3 / c^2: L R^3 x 16, c^2 x 2.25, s unchanged (eps and eps' unchanged)
    assert np.allclose(fd_big, fd_small * 16 / k**2, rtol=1e-4)
    f_big = np.array(table_2g.force(k * x, k * y, k * vx, k * vy, w, 0.02, 0.1, 0.1, k * C)[:2])
    assert np.allclose(f_big, f0 * 16 / k**2, rtol=1e-12)


def test_short_bearing_limit():
    """At L/D = 0.1 the finite Swift-Stieber film tends to the short-bearing (Ocvirk) film
    with Guembel's condition (locally p ~ dh/dt, clipped where negative, including the
    squeeze terms), with an O((L/D)^2) difference: the table at L/D 0.1 is within 5 % of
    the closed form (largest over random states, over max(|F|, steady |F|)), and its error
    is at least 2.5x smaller than at L/D 0.2 (4x for a clean quadratic)."""
    rng = np.random.default_rng(5)
    states = _random_states(rng, 60, eps_top=0.8)
    worst = {}
    settings = TableSettings(eps_max=0.9, tolerance=1e-2, top_tolerance=5e-2, n_check=60,
                             n_beta=16, max_nodes=40_000)
    for ld in (0.1, 0.2):
        g = BearingGeometry(diameter=0.1, length=0.1 * ld, radial_clearance=C)
        table = FilmTable.build(g, Grid(32, 9), settings=settings, n_jobs=1, progress=False)
        errs = []
        for x, y, vx, vy, w in states:
            f_tab = table.force(x, y, vx, vy, w, 0.02, g.radius, g.length, C)[:2]
            f_sb = short_bearing_force(x, y, vx, vy, w, g.radius, g.length, C, 0.02)
            errs.append(_error(f_tab, np.array(f_sb), _steady_scale(table, g, x, y, vx, vy,
                                                                     w, 0.02)))
        worst[ld] = max(errs)
    assert worst[0.1] < 0.05, worst
    assert worst[0.2] > 2.5 * worst[0.1], worst


# -- derivatives -----------------------------------------------------------------------------
def test_jacobian_is_the_derivative_of_the_force(table_2g):
    """The analytic Jacobian equals central differences of the table force (step 1e-6 c:
    truncation ~1e-12, rounding ~1e-10 of the force scale), at random states."""
    R, L = TWO_GROOVE.radius, TWO_GROOVE.length
    rng = np.random.default_rng(2)
    for x, y, vx, vy, w in _random_states(rng, 20):
        _, _, jac, st = table_2g.force_jacobian(x, y, vx, vy, w, 0.02, R, L, C)
        assert st == 0
        num = np.zeros((2, 4))
        for k in range(4):
            h = 1e-6 * C * (1.0 if k < 2 else w)
            d = np.zeros(4)
            d[k] = h
            fp = table_2g.force(x + d[0], y + d[1], vx + d[2], vy + d[3], w, 0.02, R, L, C)
            fm = table_2g.force(x - d[0], y - d[1], vx - d[2], vy - d[3], w, 0.02, R, L, C)
            num[:, k] = (np.array(fp[:2]) - np.array(fm[:2])) / (2 * h)
        scale = np.abs(num).max(axis=1, keepdims=True)
        assert np.allclose(jac, num, atol=1e-5 * scale.max()), (jac, num)


def test_derivatives_are_continuous_across_knots(table_2g):
    """The interpolant is a C2 cubic spline: the Jacobian just left and right of a knot of
    each axis agrees to the change expected from its own slope over the gap (1e-9 c)."""
    R, L = TWO_GROOVE.radius, TWO_GROOVE.length
    u_knot = table_2g.u[5]
    eps_k = -math.expm1(-u_knot)
    phi_k = table_2g.info["phi0"] + table_2g.phi[3]
    w = 300.0
    for direction in ("eps", "phi"):
        if direction == "eps":
            pts = [(eps_k + d) for d in (-1e-9, 1e-9)]
            xy = [(e * C * math.cos(0.4 + phi_k), e * C * math.sin(0.4 + phi_k)) for e in pts]
        else:
            xy = [(0.5 * C * math.cos(phi_k + d), 0.5 * C * math.sin(phi_k + d))
                  for d in (-1e-9, 1e-9)]
        j = [table_2g.force_jacobian(x, y, 0.0, 0.0, w, 0.02, R, L, C)[2] for x, y in xy]
        assert np.allclose(j[0], j[1], rtol=1e-6, atol=1e-9 * np.abs(j[0]).max())


# -- cache, key, validation, fallbacks --------------------------------------------------------
def test_cache_round_trip(table_full, cache):
    files = list(cache.glob(f"film_table_{table_full.digest}.npz"))
    assert len(files) == 1
    again = FilmTable.load(files[0])
    assert again.key == table_full.key and again.digest == table_full.digest
    st = (0.3 * C, 0.2 * C, 0.01, -0.02, 250.0, 0.02, FULL.radius, FULL.length, C)
    assert again.force(*st) == table_full.force(*st)


def test_key_separates_what_defines_a_table():
    base = table_key(TWO_GROOVE, GRID_2G, "reynolds", 1e-5, SMALL)
    assert table_key(TWO_GROOVE, Grid(72, 17), "reynolds", 1e-5, SMALL) != base
    assert table_key(TWO_GROOVE, GRID_2G, "none", 1e-5, SMALL) != base
    assert table_key(FULL, GRID_2G, "reynolds", 1e-5, SMALL) != base
    wide = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C,
                           layout="two-axial-groove", groove_width_deg=30.0)
    assert table_key(wide, GRID_2G, "reynolds", 1e-5, SMALL) != base


@pytest.mark.parametrize("kwargs,match", [
    (dict(thermal="thd", lubricant="ISO-VG-32", viscosity=None), "model must be 'finite'"),
    (dict(film_memory=True, cavitation="jfo"), "film_memory=True needs"),
])
def test_table_model_rejects_what_it_cannot_serve(kwargs, match):
    g = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C,
                        layout="two-axial-groove", groove_width_deg=20.0)
    args = {"viscosity": 0.02, **kwargs}
    visc = args.pop("viscosity")
    with pytest.raises(InvalidInputError, match=match):
        JournalBearing(g, visc, model="table", table_cache=False, **args)


def test_supply_pressure_is_rejected():
    g = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C,
                        layout="two-axial-groove", supply_pressure=1e5)
    with pytest.raises(InvalidInputError, match="supply_pressure and cavitation_pressure"):
        JournalBearing(g, 0.02, model="table", table_cache=False)


def test_table_of_another_bearing_is_rejected(table_full):
    with pytest.raises(InvalidInputError, match="film_table must be built for this bearing"):
        JournalBearing(TWO_GROOVE, 0.02, model="table", grid=GRID_2G, film_table=table_full)


def test_out_of_range_falls_back_and_is_counted(table_2g):
    b = JournalBearing(TWO_GROOVE, 0.02, model="table", grid=GRID_2G, film_table=table_2g)
    f = b.force(0.3 * C, -0.4 * C, 0.0, 0.0, 300.0)
    assert b.table_film.fallbacks["eccentricity"] == 0 and b.table_film.calls == 1
    x, y = 0.97 * C * math.cos(-1.2), 0.97 * C * math.sin(-1.2)  # above eps_max 0.95
    with pytest.warns(FilmTableFallbackWarning, match="eps_max"):
        f_hi = b.force(x, y, 0.0, 0.0, 300.0)
    direct = ReynoldsProblem(TWO_GROOVE, GRID_2G, 0.02).solve(x, y, 0.0, 0.0, 300.0).force
    assert np.allclose(f_hi, direct, rtol=1e-4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # warned once per reason: no second warning
        b.force(x, y, 0.0, 0.0, 300.0)
        b.coefficients_at(x, y, 300.0)
    assert b.table_film.fallbacks["eccentricity"] == 3
    assert np.all(np.isfinite(f))
    with pytest.warns(FilmTableFallbackWarning, match="tilted"):
        op = b.equilibrium(1373.0, 300.0, tilt=(1e-4, 0.0))
    assert b.table_film.fallbacks["tilt"] == 1 and op.converged


# -- equilibrium, coefficients, Lund threshold against the direct finite film ------------------
@pytest.fixture(scope="module")
def bearings_2g(table_2g):
    return (JournalBearing(TWO_GROOVE, 0.02, model="table", grid=GRID_2G, film_table=table_2g),
            JournalBearing(TWO_GROOVE, 0.02, model="finite", grid=GRID_2G))


@pytest.mark.parametrize("rpm", [1500.0, 3000.0, 6000.0])
def test_equilibrium_coefficients_and_threshold_match_the_direct_film(bearings_2g, rpm):
    """Same (coarse 36x9) grid, same film: eccentricity within 0.1 % and attitude within
    0.1 deg; the 8 coefficients within 3 % of the largest of each matrix and Lund's threshold
    within 1.5 %: the direct coefficients are derivatives on the frozen cavitation set, the
    table's the derivative of the force map, and on this grid those differ by 1.3-1.9 %
    (central differences of the direct force over 0.003-0.01 c; 0.4-0.9 % on the default
    72x17 grid, where the bundled bearing's threshold is checked to 0.5 %,
    tests/transient/test_film_table_transient.py); friction power and side flow within 1 %
    (steady channels)."""
    tab, fin = bearings_2g
    w = rpm * math.pi / 30
    ot, of = tab.equilibrium(1373.0, w), fin.equilibrium(1373.0, w)
    assert ot.converged and ot.residual < 1e-9 and ot.grid.endswith("(table)")
    assert ot.eccentricity_ratio == pytest.approx(of.eccentricity_ratio, rel=1e-3)
    assert abs(ot.attitude_angle_deg - of.attitude_angle_deg) < 0.1
    assert np.abs(ot.stiffness - of.stiffness).max() < 3e-2 * np.abs(of.stiffness).max()
    assert np.abs(ot.damping - of.damping).max() < 3e-2 * np.abs(of.damping).max()
    assert ot.threshold_speed_rpm == pytest.approx(of.threshold_speed_rpm, rel=1.5e-2)
    assert ot.friction_power == pytest.approx(of.friction_power, rel=1e-2)
    assert ot.side_flow == pytest.approx(of.side_flow, rel=1e-2)
    assert ot.min_film_thickness == pytest.approx(C * (1 - ot.eccentricity_ratio))


def test_coefficients_at_match_the_direct_linearisation(bearings_2g):
    tab, fin = bearings_2g
    x, y, w = 0.2 * C, -0.45 * C, 350.0
    kt, ct = tab.coefficients_at(x, y, w)
    kf, cf = fin.coefficients_at(x, y, w)
    # 3 %: see test_equilibrium_coefficients_and_threshold_match_the_direct_film
    assert np.abs(kt - kf).max() < 3e-2 * np.abs(kf).max()
    assert np.abs(ct - cf).max() < 3e-2 * np.abs(cf).max()


def test_sweep_and_threshold_crossing(bearings_2g):
    from uqrotor.physics.bearing.journal_bearing import threshold_crossing

    tab, fin = bearings_2g
    speeds = np.linspace(4000, 9000, 6) * math.pi / 30
    st = threshold_crossing(tab.sweep(1373.0, speeds))
    sf = threshold_crossing(fin.sweep(1373.0, speeds))
    assert math.isfinite(st) and st == pytest.approx(sf, rel=1.5e-2)


# -- beyond isothermal: the effective-temperature film through the table -----------------------
def test_effective_temperature_route_against_the_direct_models(bundled_film_table):
    """``thermal="effective"`` with the table (viscosity as a scale; dissipation, inlet flow
    and leakage from the table's steady channels) reproduces the direct effective model
    (eccentricity to 0.1 %, effective temperature to 0.05 K, power to 0.2 %, threshold to
    0.5 %: the coefficient difference of the isothermal table), and its model-form error
    against the THD film at 1000 / 4000 / 7000 rpm (ISO VG 32 at 40 C, 1373 N; measured
    eps +0.2 / +3.0 / +4.4 %, peak temperature -2.9 / -3.1 / -4.2 K, threshold -0.9 / -2.0 /
    -1.7 %, docs/design/film_table.md) stays within 6 %, 6 K and 3 %."""
    kw = dict(lubricant="ISO-VG-32", supply_temperature=313.15)
    g = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C,
                        layout="two-axial-groove", groove_width_deg=20.0)
    tab = JournalBearing(g, model="table", thermal="effective", film_table=bundled_film_table,
                         **kw)
    eff = JournalBearing(g, model="finite", thermal="effective", **kw)
    thd = JournalBearing(g, model="finite", thermal="thd", **kw)
    for rpm in (1000.0, 4000.0, 7000.0):
        w = rpm * math.pi / 30
        ot, oe, oh = (b.equilibrium(1373.0, w) for b in (tab, eff, thd))
        assert ot.thermal_iterations >= 2 and ot.grid.endswith("(table)")
        assert ot.eccentricity_ratio == pytest.approx(oe.eccentricity_ratio, rel=1e-3)
        t_eff = ot.thermal.heat_balance["effective_temperature"]
        assert t_eff == pytest.approx(oe.thermal.heat_balance["effective_temperature"],
                                      abs=0.05)
        assert ot.power_loss == pytest.approx(oe.power_loss, rel=2e-3)
        assert ot.threshold_speed_rpm == pytest.approx(oe.threshold_speed_rpm, rel=5e-3)
        assert ot.eccentricity_ratio == pytest.approx(oh.eccentricity_ratio, rel=6e-2)
        assert abs(ot.max_temperature - oh.max_temperature) < 6.0
        assert ot.threshold_speed_rpm == pytest.approx(oh.threshold_speed_rpm, rel=3e-2)


@pytest.mark.parametrize("kwargs,match", [
    (dict(eps_max=1.0), "eps_max must lie in"), (dict(tolerance=0.0), "tolerance must lie in"),
    (dict(n_eps=8), "n_eps must be odd"), (dict(n_phi=5), "n_phi must be 0"),
    (dict(n_beta=9), "n_beta must be even")])
def test_settings_are_validated(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        TableSettings(**kwargs)


def test_cache_argument_is_validated():
    with pytest.raises(InvalidInputError, match="cache must be a folder path"):
        film_table_for(FULL, GRID_FULL, settings=SMALL, cache=3)
