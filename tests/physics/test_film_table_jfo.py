"""Film tables of the quasi-steady mass-conserving (JFO) film: the homogeneity the table rests
on, table vs direct JFO solves at states the build never saw, equilibrium / coefficients /
threshold against the direct JFO film, the analytic Jacobian, the range (squeeze ratio,
negative spin) with its fallback, keys and settings.

The table is the session's ``jfo_film_table`` (tests/conftest.py: the bundled bearing on the
coarse 36x9 grid with the default JFO settings); transients with it are checked in
``tests/transient/test_film_table_jfo_transient.py``, the bundled bearing's 72x17 JFO table
is measured in ``benchmarks/bench_film_table.py``.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from uqrotor import BearingGeometry, JournalBearing
from uqrotor.errors import InvalidInputError
from uqrotor.kernels.film_table import STATUS_OK, STATUS_VELOCITY_RANGE
from uqrotor.physics.bearing.film_table import (
    JFO_SETTINGS,
    FilmTableFallbackWarning,
    TableSettings,
    default_settings,
    kappa_of,
    table_key,
)
from uqrotor.physics.bearing.grid import Grid
from uqrotor.physics.bearing.reynolds import ReynoldsProblem

C = 90e-6
MU = 0.02
TWO_GROOVE = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C,
                             layout="two-axial-groove", groove_width_deg=20.0)
GRID = Grid(36, 9)


@pytest.fixture(scope="module")
def table(jfo_film_table):
    assert jfo_film_table.key["grid"] == [GRID.n_theta, GRID.n_axial]
    assert jfo_film_table.key["length_to_diameter"] == 0.5
    return jfo_film_table


@pytest.fixture(scope="module")
def bearings(table):
    return (JournalBearing(TWO_GROOVE, MU, model="table", cavitation="jfo", grid=GRID,
                           film_table=table),
            JournalBearing(TWO_GROOVE, MU, model="finite", cavitation="jfo", grid=GRID))


def _states(rng, n, eps_top=0.9, ratio=3.0):
    """Journal states (x, y, vx, vy, omega) with eps up to ``eps_top`` and a squeeze vector
    of any direction up to ``ratio`` times the spin (the table's range)."""
    kappa = kappa_of(GRID)
    out = []
    for _ in range(n):
        # from eps 0.01: below 1e-3 the Jacobian is a central difference by design
        eps, ph = rng.uniform(0.01, eps_top), rng.uniform(0.0, 2 * math.pi)
        w = rng.uniform(100.0, 800.0)
        s, beta = rng.uniform(0.0, ratio) * w, rng.uniform(0.0, 2 * math.pi)
        vr = 0.5 * C * s * math.sin(beta)
        vt = 0.5 * C * (eps * kappa * w - s * math.cos(beta))
        cp, sp = math.cos(ph), math.sin(ph)
        out.append((eps * C * cp, eps * C * sp, vr * cp - vt * sp, vr * sp + vt * cp, w))
    return out


def test_jfo_force_is_homogeneous_in_spin_and_velocity():
    """What the table rests on: the discrete JFO force scales with the viscosity and is
    positively homogeneous of degree one in (spin, journal velocity) jointly (ambient
    supply and cavitation pressures); solver tolerance 1e-10, agreement 1e-6."""
    prob = ReynoldsProblem(TWO_GROOVE, GRID, MU, cavitation="jfo", tolerance=1e-10,
                           max_iterations=200_000)
    prob2 = ReynoldsProblem(TWO_GROOVE, GRID, 3 * MU, cavitation="jfo", tolerance=1e-10,
                            max_iterations=200_000)
    for x, y, vx, vy, w in [(0.3 * C, -0.5 * C, 0.02, -0.01, 300.0),
                            (-0.6 * C, 0.2 * C, -0.004, 0.03, 520.0)]:
        f = np.array(prob.solve(x, y, vx, vy, w).force)
        f2 = np.array(prob.solve(x, y, 2.5 * vx, 2.5 * vy, 2.5 * w).force)
        f3 = np.array(prob2.solve(x, y, vx, vy, w).force)
        assert np.allclose(f2, 2.5 * f, rtol=1e-6, atol=1e-9 * np.abs(f).max())
        assert np.allclose(f3, 3.0 * f, rtol=1e-6, atol=1e-9 * np.abs(f).max())


def test_jfo_table_forces_match_the_direct_solve(table):
    """200 states the build never saw (eps <= 0.9, squeeze vector of any direction up to 3x
    the spin) against the direct JFO solve on the same grid, error over max(|F|, the steady
    force at the same position and squeeze magnitude). The build's criterion is 0.5 % at
    all but 2 % of its check states (kinks where the film's topology changes); measured on
    these states max 0.56 %, 99th percentile 0.22 %, median 0.009 %; bounds 1 % and
    0.05 %."""
    prob = ReynoldsProblem(TWO_GROOVE, GRID, MU, cavitation="jfo")
    g = TWO_GROOVE
    kappa = kappa_of(GRID)
    errs = []
    for x, y, vx, vy, w in _states(np.random.default_rng(7), 200):
        fd = np.array(prob.solve(x, y, vx, vy, w).force)
        fx, fy, st = table.force(x, y, vx, vy, w, MU, g.radius, g.length, C)
        assert st == STATUS_OK
        eps, ph = math.hypot(x, y) / C, math.atan2(y, x)
        vr = vx * math.cos(ph) + vy * math.sin(ph)
        vt = -vx * math.sin(ph) + vy * math.cos(ph)
        s = math.hypot(eps * kappa * w - 2 * vt / C, 2 * vr / C)
        steady = MU * s * g.length * g.radius**3 / C**2 * np.hypot(
            *table.dimensionless(eps, ph, 0.0, math.atan(eps * kappa)))
        errs.append(np.hypot(fx - fd[0], fy - fd[1]) / max(np.hypot(*fd), steady))
    assert max(errs) <= 1e-2, max(errs)
    assert np.median(errs) <= 5e-4, np.median(errs)


def test_jfo_table_reproduces_the_mass_conserving_steady_film(table):
    """Steady states where mass conservation matters: the JFO film re-forms later than the
    Swift-Stieber film (the content from the cavitated zone is short of a full film), and
    the steady forces differ by 0.4-6 % on this grid. The JFO table follows the JFO solve
    within 0.5 % (measured <= 0.07 %): a table built from the wrong film would fail."""
    jfo = ReynoldsProblem(TWO_GROOVE, GRID, MU, cavitation="jfo")
    rey = ReynoldsProblem(TWO_GROOVE, GRID, MU, cavitation="reynolds")
    g = TWO_GROOVE
    for eps, ph in [(0.2, -1.0), (0.5, 0.9), (0.8, 2.0)]:
        x, y = eps * C * math.cos(ph), eps * C * math.sin(ph)
        fj = np.array(jfo.solve(x, y, 0.0, 0.0, 400.0).force)
        fr = np.array(rey.solve(x, y, 0.0, 0.0, 400.0).force)
        assert np.hypot(*(fj - fr)) > 4e-3 * np.hypot(*fj)
        ft = np.array(table.force(x, y, 0.0, 0.0, 400.0, MU, g.radius, g.length, C)[:2])
        assert np.hypot(*(ft - fj)) <= 5e-3 * np.hypot(*fj), (ft, fj)


@pytest.mark.parametrize("rpm,tol", [(1500.0, 5e-2), (4000.0, 5e-3), (7000.0, 5e-3)])
def test_jfo_table_equilibrium_coefficients_and_threshold(bearings, rpm, tol):
    """Equilibrium of the JFO table within 0.1 % in eccentricity and 0.1 deg in attitude of
    the direct JFO film, friction power within 0.1 %. The 8 coefficients (of the largest of
    each matrix) and Lund's threshold within ``tol``: measured 0.07 % / 0.09 % at 4000 rpm and
    0.001 % at 7000 rpm; at 1500 rpm (eps 0.48) 2.3 % and 3.3 %, where the direct film's
    coefficients are finite differences across a cavitation set that moves node by node on
    this coarse grid, and the table's the derivative of its smooth interpolant (the
    Reynolds table's 3 % / 1.5 % on the same grid, test_film_table.py)."""
    tab, fin = bearings
    w = rpm * math.pi / 30
    ot, of = tab.equilibrium(1373.0, w), fin.equilibrium(1373.0, w)
    assert ot.converged and ot.grid.endswith("(table)")
    assert ot.eccentricity_ratio == pytest.approx(of.eccentricity_ratio, rel=1e-3)
    assert abs(ot.attitude_angle_deg - of.attitude_angle_deg) < 0.1
    assert np.abs(ot.stiffness - of.stiffness).max() < tol * np.abs(of.stiffness).max()
    assert np.abs(ot.damping - of.damping).max() < tol * np.abs(of.damping).max()
    assert ot.threshold_speed_rpm == pytest.approx(of.threshold_speed_rpm, rel=tol)
    assert ot.friction_power == pytest.approx(of.friction_power, rel=1e-3)


def test_jfo_jacobian_is_the_derivative_of_the_force(table):
    """The analytic Jacobian (through eps, phi, beta and gamma) against central differences
    of the interpolant (1e-6 c, 1e-6 c omega): 1e-5 of the largest entry."""
    g = TWO_GROOVE
    args = (MU, g.radius, g.length, C)
    for x, y, vx, vy, w in _states(np.random.default_rng(3), 12, eps_top=0.85, ratio=2.0):
        _, _, jac, st = table.force_jacobian(x, y, vx, vy, w, *args)
        assert st == STATUS_OK
        num = np.zeros((2, 4))
        for k in range(4):
            d = np.zeros(4)
            d[k] = 1e-6 * C * (1.0 if k < 2 else w)
            fp = table.force(x + d[0], y + d[1], vx + d[2], vy + d[3], w, *args)
            fm = table.force(x - d[0], y - d[1], vx - d[2], vy - d[3], w, *args)
            num[:, k] = (np.array(fp[:2]) - np.array(fm[:2])) / (2 * d[k])
        for cols in (slice(0, 2), slice(2, 4)):
            scale = np.abs(num[:, cols]).max()
            assert np.abs(jac[:, cols] - num[:, cols]).max() <= 1e-5 * scale


def test_squeeze_dominated_states_fall_back_and_are_counted(table):
    """Beyond the table's squeeze ratio (s > 3 omega: a squeeze-dominated film) and at a
    negative spin the kernel refuses (status 4) and the bearing serves the direct solve,
    counted under 'velocity' and warned once."""
    g = TWO_GROOVE
    b = JournalBearing(TWO_GROOVE, MU, model="table", cavitation="jfo", grid=GRID,
                       film_table=table)
    x, y, w = 0.4 * C, -0.3 * C, 200.0
    vy = -2.5 * C * w  # radial squeeze 2 v_r / c = 5 omega > 3 omega
    assert table.force(x, y, 0.0, vy, w, MU, g.radius, g.length, C)[2] == \
        STATUS_VELOCITY_RANGE
    assert table.force(x, y, 0.0, 0.0, -w, MU, g.radius, g.length, C)[2] == \
        STATUS_VELOCITY_RANGE
    with pytest.warns(FilmTableFallbackWarning, match="squeeze-vector magnitude"):
        f = b.force(x, y, 0.0, vy, w)
    direct = ReynoldsProblem(TWO_GROOVE, GRID, MU, cavitation="jfo").solve(
        x, y, 0.0, vy, w).force
    assert np.allclose(f, direct, rtol=1e-4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        b.force(x, y, 0.0, 0.0, -w)
    assert b.table_film.fallbacks["velocity"] == 2


def test_jfo_keys_and_settings():
    base = table_key(TWO_GROOVE, GRID, "reynolds", 1e-5, TableSettings())
    jfo = table_key(TWO_GROOVE, GRID, "jfo", 1e-5, JFO_SETTINGS)
    assert jfo != base and jfo["settings"]["squeeze_ratio_max"] == 3.0
    # the JFO-only settings stay out of the other tables' keys (their caches stay valid)
    for k in ("n_gamma", "squeeze_ratio_max", "max_fail_fraction"):
        assert k not in base["settings"]
    wider = TableSettings(squeeze_ratio_max=5.0)
    assert table_key(TWO_GROOVE, GRID, "jfo", 1e-5, wider) != table_key(
        TWO_GROOVE, GRID, "jfo", 1e-5, TableSettings())
    assert table_key(TWO_GROOVE, GRID, "reynolds", 1e-5, wider) == base
    assert default_settings("jfo") is JFO_SETTINGS and default_settings("none") == TableSettings()
    with pytest.raises(InvalidInputError, match="n_gamma must be"):
        TableSettings(n_gamma=3)
    with pytest.raises(InvalidInputError, match="squeeze_ratio_max must lie in"):
        TableSettings(squeeze_ratio_max=0.0)
    with pytest.raises(InvalidInputError, match="max_fail_fraction must lie in"):
        TableSettings(max_fail_fraction=0.5)
    with pytest.raises(InvalidInputError, match="film_memory=True needs"):
        JournalBearing(TWO_GROOVE, MU, model="table", cavitation="jfo", film_memory=True,
                       table_cache=False)
