"""JournalBearing: closed-form limits, grid convergence, equilibrium robustness, stability."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from uqrotor.physics.bearing import (
    BearingGeometry,
    Grid,
    JournalBearing,
    lund_stability,
    threshold_crossing,
)

C, MU, OMEGA = 90e-6, 0.02, 300.0
REFERENCE = Path(__file__).resolve().parents[2] / "data" / "reference"


def ocvirk_load(eps, length, radius, omega=OMEGA, mu=MU, c=C):
    u = omega * radius
    return (mu * u * length**3 * eps / (4 * c**2 * (1 - eps**2) ** 2)
            * math.sqrt(math.pi**2 * (1 - eps**2) + 16 * eps**2))


@pytest.mark.parametrize("eps", [0.2, 0.5, 0.8])
def test_short_bearing_limit(eps):
    """L/D = 1/16: the finite-length load is Ocvirk's within 2 % (issue 2).

    The remaining difference is physical (circumferential flow, O((L/D)^2)) plus the 64-node
    circumferential discretisation: measured 0.2-1.5 %.
    """
    geom = BearingGeometry(diameter=0.1, length=0.1 / 16, radial_clearance=C)
    b = JournalBearing(geom, MU, grid=Grid(64, 9))
    sol = b.solve(0.0, -eps * C, 0.0, 0.0, OMEGA)
    ratio = math.hypot(*sol.force) / ocvirk_load(eps, geom.length, geom.radius)
    assert 0.98 < ratio <= 1.0


@pytest.mark.parametrize("eps", [0.2, 0.5, 0.8])
def test_long_bearing_limit_full_sommerfeld(eps):
    """L/D = 8, no cavitation, against the full-Sommerfeld long bearing.

    The bearing-averaged load of a finite bearing is lower than the infinite one by the end
    leakage: for the linearised problem exactly the factor ``1 - (2R/L) tanh(L/2R)`` (0.875
    at L/D = 8), so the whole-bearing S is 14 % above the long-bearing S at any finite L/D
    <= 8 and the '3 % at L/D = 8' in the issue cannot hold for the total load. What the long
    theory does predict is the mid-plane load per unit length (end effect cosh(L/2R)^-1 =
    7e-4 there): within 3 %. The whole-bearing load is checked against the end-corrected
    factor at small eps (2 %), and the attitude angle is 90 deg as in full Sommerfeld.
    """
    d, ld = 0.1, 8.0
    geom = BearingGeometry(diameter=d, length=ld * d, radial_clearance=C)
    b = JournalBearing(geom, MU, grid=Grid(64, 65), cavitation="none")
    sol = b.solve(0.0, -eps * C, 0.0, 0.0, OMEGA)
    r = 0.5 * d
    w_long_per_length = (12 * math.pi * MU * OMEGA * r**3 * eps
                         / (C**2 * (2 + eps**2) * math.sqrt(1 - eps**2)))
    p_mid = sol.pressure[:, 32]
    th = b.problem.theta
    fx_mid = -np.sum(p_mid * np.cos(th)) * r * (2 * math.pi / len(th))
    assert abs(fx_mid / w_long_per_length - 1.0) < 0.03
    assert abs(math.degrees(math.atan2(sol.force[0], -sol.force[1]))) == pytest.approx(90.0,
                                                                                       abs=0.01)
    if eps <= 0.2:
        end_factor = 1 - (2 * r / geom.length) * math.tanh(geom.length / (2 * r))
        w = math.hypot(*sol.force)
        assert abs(w / (w_long_per_length * geom.length * end_factor) - 1.0) < 0.02


def test_grid_convergence():
    """Load and coefficients converge with refinement; the default grid's error is small.

    Grids refined by 2 (64x17 ... 512x129) at eps 0.5. Measured (docs/design/
    bearing_numerics.md): the load converges fast (64x17: 6e-4 from the finest), the
    coefficients at ~order 1.5 with an oscillation as the Swift-Stieber free boundary moves
    from cell to cell (64x17: 1.5-3.5 %, 128x33: 0.5-1.4 %, 256x65: 0.2-0.4 %). The test
    asks for errors against the finest grid that fall with every refinement and bounds the
    default-size grid's error (load 0.1 %, coefficients 4 %).
    """
    geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C)
    vals = []
    for grid in (Grid(64, 17), Grid(128, 33), Grid(256, 65), Grid(512, 129)):
        b = JournalBearing(geom, MU, grid=grid, tolerance=1e-9, max_iterations=200000)
        x, y = 20e-6, -40e-6
        k, c = b.coefficients_at(x, y, OMEGA)
        f = b.solve(x, y, 0.0, 0.0, OMEGA).force
        vals.append(np.array([math.hypot(*f), k[0, 0], k[1, 1], c[0, 0], c[1, 1]]))
    v = np.array(vals)
    err = np.abs(v[:-1] - v[-1]) / np.abs(v[-1])
    assert np.all(err[1] < err[0]) and np.all(err[2] < err[1]), err
    assert err[0, 0] < 1e-3
    assert np.all(err[0, 1:] < 0.04), err[0]
    assert np.all(err[2] < 0.006), err[2]
    # Richardson on the load (smooth convergence): the observed order from 64/128/256 and the
    # extrapolated value from 128/256 predict the 512x129 load better than 256x65 itself
    load = v[:, 0]
    order = math.log2(abs(load[1] - load[0]) / abs(load[2] - load[1]))
    assert order > 1.5
    extrapolated = load[2] + (load[2] - load[1]) / (2**order - 1)
    assert abs(extrapolated - load[3]) < abs(load[2] - load[3])


def test_equilibrium_balances_the_load_and_is_rotation_invariant():
    geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C)
    b = JournalBearing(geom, MU, grid=Grid(64, 17), tolerance=1e-8)
    down = b.equilibrium(2000.0, OMEGA)
    f = b.solve(down.x, down.y, 0.0, 0.0, OMEGA).force
    assert np.hypot(*(f + down.load)) / 2000.0 < 1e-6
    # the full bearing has no preferred direction (beyond the grid): load along +x instead
    side = b.equilibrium(np.array([2000.0, 0.0]), OMEGA)
    assert side.eccentricity_ratio == pytest.approx(down.eccentricity_ratio, abs=2e-3)
    assert side.attitude_angle_deg == pytest.approx(down.attitude_angle_deg, abs=0.5)
    for name in ("Kxx", "Kxy", "Kyx", "Kyy", "Bxx", "Byy"):
        assert side.dimensionless[name] == pytest.approx(down.dimensionless[name], rel=0.02,
                                                         abs=0.02)


@pytest.mark.parametrize("layout", ["full", "two-axial-groove"])
@pytest.mark.parametrize("ld", [0.25, 0.5, 1.0, 2.0])
def test_equilibrium_is_robust_over_the_design_range(layout, ld):
    """S = 0.01 ... 20 and L/D 0.25 ... 2 (issue 2): converges, eps falls as S grows."""
    d = 0.1
    geom = BearingGeometry(diameter=d, length=ld * d, radial_clearance=C, layout=layout)
    b = JournalBearing(geom, MU)
    eps = []
    for s in (0.01, 0.1, 1.0, 20.0):
        load = MU * (OMEGA / (2 * math.pi)) * ld * d * d * (0.5 * d / C) ** 2 / s
        op = b.equilibrium(load, OMEGA)
        assert op.converged and op.residual < 1e-3
        assert op.sommerfeld_number == pytest.approx(s, rel=1e-12)
        eps.append(op.eccentricity_ratio)
    assert all(e1 > e2 for e1, e2 in zip(eps, eps[1:]))
    assert eps[0] > 0.8 and eps[-1] < 0.1


def test_short_model_reproduces_friswell_example_5_5_1():
    """All printed digits of Friswell et al. (2010), Example 5.5.1 (0.5 %)."""
    ref = json.loads((REFERENCE / "friswell_2010_example_5_5_1.json").read_text())
    i, o = ref["inputs"], ref["outputs"]
    b = JournalBearing.from_dimensions(diameter=i["diameter_m"], length=i["length_m"],
                                       radial_clearance=i["radial_clearance_m"],
                                       viscosity=i["viscosity_Pa_s"], model="short")
    op = b.equilibrium(i["load_N"], i["speed_rpm"] * 2 * math.pi / 60)
    assert op.eccentricity_ratio == pytest.approx(o["eccentricity_ratio"], rel=5e-3)
    assert op.attitude_angle_deg == pytest.approx(o["attitude_angle_deg"], rel=5e-3)
    np.testing.assert_allclose(op.stiffness / 1e6, o["stiffness_MN_per_m"], rtol=5e-3)
    np.testing.assert_allclose(op.damping / 1e3, o["damping_kNs_per_m"], rtol=5e-3)


def test_short_and_finite_agree_for_a_short_bearing():
    geom = BearingGeometry(diameter=0.1, length=0.1 / 16, radial_clearance=C)
    fin = JournalBearing(geom, MU, grid=Grid(64, 9)).equilibrium(200.0, OMEGA)
    sho = JournalBearing(geom, MU, model="short").equilibrium(200.0, OMEGA)
    assert fin.eccentricity_ratio == pytest.approx(sho.eccentricity_ratio, abs=0.01)
    np.testing.assert_allclose(fin.stiffness, sho.stiffness, rtol=0.06,
                               atol=0.06 * np.abs(sho.stiffness).max())


def test_lund_criterion_whirl_ratio_and_stability_region():
    """Plain two-groove bearing: gamma near 0.5 at small eps; stable at all speeds beyond
    eps ~ 0.75-0.8 (issue 2; Lund & Thomsen's table gives the same picture)."""
    geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C,
                           layout="two-axial-groove")
    b = JournalBearing(geom, MU)
    small = b.equilibrium(150.0, OMEGA)  # S ~ 6
    assert small.eccentricity_ratio < 0.1
    assert 0.45 < small.whirl_frequency_ratio < 0.52
    assert math.isfinite(small.threshold_speed_rpm)
    heavy = b.equilibrium(20000.0, OMEGA)  # S ~ 0.05, eps ~ 0.85
    assert heavy.eccentricity_ratio > 0.8
    assert heavy.stability.stable_at_all_speeds
    assert heavy.to_dict()["threshold_speed_rpm"] is None


def test_threshold_crossing_over_a_speed_sweep():
    """The onset is where the running speed meets Lund's threshold; consistent with the
    per-point criterion on both sides."""
    geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C,
                           layout="two-axial-groove")
    b = JournalBearing(geom, MU)
    speeds = np.linspace(100, 1000, 10)
    pts = b.sweep(1373.0, speeds)
    onset = threshold_crossing(pts)
    assert math.isfinite(onset)
    for op in pts:
        if op.speed < onset - 1e-9:
            assert op.speed < op.stability.threshold_speed
        elif op.speed > onset + 100:
            assert op.speed > op.stability.threshold_speed


def test_lund_stability_closed_form_example():
    """gamma^2 and K_eq for an isotropic, cross-coupled bearing: K_eq = K, gamma = k/(c w)."""
    coeffs = {"Kxx": 2.0, "Kyy": 2.0, "Kxy": 1.0, "Kyx": -1.0, "Bxx": 4.0, "Byy": 4.0,
              "Bxy": 0.0, "Byx": 0.0}
    st = lund_stability(coeffs, 1e-4)
    assert st.equivalent_stiffness == pytest.approx(2.0)
    assert st.whirl_frequency_ratio == pytest.approx(0.25)  # gamma^2 = (k/B)^2 = 1/16
    assert st.threshold_speed == pytest.approx(math.sqrt(2.0 / 0.0625 * 9.80665 / 1e-4))


def test_default_grid_is_refined_at_high_eccentricity():
    """Beyond eps 0.85 the default grid is refined 2x; the coefficients then stay within
    Lund's tolerances of a 288x65 solution down to S = 0.02 (measured: 72x17 alone was
    1.8x over the tolerance on Bxy there)."""
    geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C,
                           layout="two-axial-groove")
    load = MU * (OMEGA / (2 * math.pi)) * 0.05 * 0.1 * (0.05 / C) ** 2 / 0.02
    op = JournalBearing(geom, MU).equilibrium(load, OMEGA)
    assert op.grid == "144x33" and op.to_dict()["grid"] == "144x33"
    ref = JournalBearing(geom, MU, grid="288x65", tolerance=1e-7).equilibrium(load, OMEGA)
    assert ref.grid == "288x65"  # an explicit grid is never changed
    assert op.eccentricity_ratio == pytest.approx(ref.eccentricity_ratio, abs=1e-3)
    for name, r in ref.dimensionless.items():
        tol = 0.15 if abs(r) < 1.5 else 0.08 * abs(r)
        assert abs(op.dimensionless[name] - r) < 0.5 * tol, name
    light = JournalBearing(geom, MU).equilibrium(load / 20, OMEGA)
    assert light.grid == "72x17"
