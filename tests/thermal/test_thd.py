"""Thermal models: heat balance, isoviscous limit, Petroff, grid convergence, coupling, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.errors import ConvergenceError, InvalidInputError
from uqrotor.physics.bearing import BearingGeometry, JournalBearing
from uqrotor.physics.bearing.lubricant import ExponentialLaw, Lubricant, user_oil
from uqrotor.physics.bearing.thermal import (
    EffectiveTemperatureModel,
    THDModel,
    make_thermal_model,
)

C = 90e-6
T40 = 313.15
RPM = 2 * math.pi / 60
# the paper-004 bearing and oil (issue 3)
GROOVED = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C,
                          layout="two-axial-groove")
FULL = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C)
OIL = user_oil(0.02, beta=0.03)


@pytest.mark.parametrize("geometry, model", [
    (GROOVED, THDModel()),
    (GROOVED, THDModel(bush_htc=800.0, journal_htc=300.0, bush_temperature=330.0)),
    (FULL, THDModel(bush_htc=500.0, journal_htc=200.0)),
    (FULL, EffectiveTemperatureModel(carry_over=0.6)),
], ids=["grooved-adiabatic", "grooved-walls", "full-walls", "full-effective"])
def test_heat_balance_within_one_percent(geometry, model):
    """Dissipated power = heat carried away by the flows (grooves, ends, the mass the
    Reynolds condition creates and destroys) + heat through the walls. The issue asks 1 %;
    the conservative upwind scheme closes it to the Gauss-Seidel tolerance (measured 1e-8)."""
    b = JournalBearing(geometry, lubricant=OIL, thermal=model)
    op = b.equilibrium(1373.0, 4000 * RPM)
    hb = op.thermal.heat_balance
    assert hb["relative_error"] < 0.01
    assert abs(hb["dissipation"] - hb["convected"] - hb["walls"]) < 0.01 * hb["dissipation"]
    assert op.thermal_iterations >= 2 and op.converged
    assert T40 < op.outlet_temperature <= op.max_temperature
    if model.name == "thd" and model.bush_htc > 0:
        assert hb["walls"] > 0.05 * hb["dissipation"]  # the wall term is exercised


@pytest.mark.parametrize("model", ["thd", "effective"])
def test_beta_to_zero_reproduces_the_isoviscous_solution(model):
    """beta = 0: the viscosity field is the supply value everywhere, so the coupled solve is
    the isothermal one up to the re-solve from a warm start in the second fixed-point
    iteration (coefficients within the SOR tolerance 1e-5; measured 3e-6); beta = 1e-9 1/K
    moves eps by O(beta dT) ~ 1e-8, well inside the Newton tolerance (1e-4 of the load)."""
    iso = JournalBearing(GROOVED, 0.02).equilibrium(1373.0, 4000 * RPM)
    b0 = JournalBearing(GROOVED, lubricant=user_oil(0.02, beta=0.0), thermal=model)
    op0 = b0.equilibrium(1373.0, 4000 * RPM)
    assert op0.eccentricity_ratio == pytest.approx(iso.eccentricity_ratio, rel=1e-9)
    np.testing.assert_allclose(op0.stiffness, iso.stiffness, rtol=1e-5)
    np.testing.assert_allclose(op0.damping, iso.damping, rtol=1e-5)
    b1 = JournalBearing(GROOVED, lubricant=user_oil(0.02, beta=1e-9), thermal=model)
    op1 = b1.equilibrium(1373.0, 4000 * RPM)
    assert op1.eccentricity_ratio == pytest.approx(iso.eccentricity_ratio, rel=1e-6)
    np.testing.assert_allclose(op1.stiffness, iso.stiffness, rtol=1e-5)
    assert op1.max_temperature > T40 + 10.0  # the temperature rise itself is not small


def _petroff_bearing(grid, beta, model):
    oil = user_oil(0.02, beta=beta)
    return JournalBearing(GROOVED, lubricant=oil, thermal=model, grid=grid), oil


def test_concentric_adiabatic_rise_is_petroff():
    """Concentric journal, two pads, hot oil discharged at the grooves (carry-over 0): every
    pad carries the Couette flow U c L / 2 and dissipates mu U^2 / c per area, so the exit
    rise is Petroff's dT = 2 mu U R theta_pad / (rho cp c^2). The finite-volume pad spans
    (n_pad nodes) x dtheta = 160 deg - dtheta (grooves occupy width + one cell): against that
    arc the upwind scheme is exact (round-off); against 160 deg it is within dtheta / 160 deg."""
    omega = 3000 * RPM
    u = omega * GROOVED.radius
    for model in (THDModel(carry_over=0.0), EffectiveTemperatureModel(carry_over=0.0)):
        b, oil = _petroff_bearing("72x17", 0.0, model)
        sol, tsol = b.thermal.solve_at(0.0, 0.0, omega)
        assert np.all(sol.pressure == 0.0)
        d_theta = 2 * math.pi / 72
        n_pad = int(np.count_nonzero(b.thermal.group[:, 8] < 0)) // 2
        rise = 2 * 0.02 * u * GROOVED.radius / (860.0 * 2000.0 * C**2)  # per radian
        assert tsol.outlet_temperature - T40 == pytest.approx(rise * n_pad * d_theta,
                                                              rel=1e-9)
        assert tsol.outlet_temperature - T40 == pytest.approx(
            rise * math.radians(160.0), rel=d_theta / math.radians(160.0) + 1e-9)
        assert tsol.heat_balance["relative_error"] < 1e-9
    # the THD field rises linearly along each pad (constant flux, constant source)
    t_mid = tsol.temperature  # effective: uniform
    assert np.ptp(t_mid) == 0.0


def test_concentric_rise_with_temperature_dependent_viscosity():
    """beta > 0: the pad ODE rho cp U c / 2 dT/(R dtheta) = mu(T) U^2 / c gives
    exp(beta dT) = 1 + beta a theta (a = the Petroff rise per radian at the supply
    viscosity). The coupled fixed point converges to it at first order in dtheta (upwind,
    nodal viscosity): measured 0.25 / 0.12 / 0.06 % on 72 / 144 / 288 nodes."""
    omega = 3000 * RPM
    u = omega * GROOVED.radius
    beta = 0.03
    a = 2 * 0.02 * u * GROOVED.radius / (860.0 * 2000.0 * C**2)
    errors = []
    for m in (72, 144, 288):
        b, _ = _petroff_bearing(f"{m}x9", beta, THDModel(carry_over=0.0, tolerance=1e-6))
        _, tsol = b.thermal.solve_at(0.0, 0.0, omega)
        n_pad = int(np.count_nonzero(b.thermal.group[:, 4] < 0)) // 2
        theta = n_pad * 2 * math.pi / m  # the heated finite-volume arc (see Petroff test)
        exact = math.log1p(beta * a * theta) / beta
        errors.append(abs(tsol.max_temperature - T40 - exact) / exact)
    assert errors[1] < 0.55 * errors[0] and errors[2] < 0.55 * errors[1]
    assert errors[0] < 0.004


def test_grid_convergence_of_tmax_and_eps():
    """Paper-004 bearing at 4000 rpm, THD adiabatic: T_max and eps converge monotonically
    (measured differences 0.83 / 0.46 K and 2.1e-3 / 1.4e-3 for 36x9 -> 72x17 -> 144x33,
    about first order: upwind convection, free boundary)."""
    vals = []
    for grid in ("36x9", "72x17", "144x33"):
        b = JournalBearing(GROOVED, lubricant=OIL, thermal="thd", grid=grid)
        op = b.equilibrium(1373.0, 4000 * RPM)
        vals.append((op.max_temperature, op.eccentricity_ratio))
    (t1, e1), (t2, e2), (t3, e3) = vals
    assert t1 < t2 < t3 and e1 < e2 < e3
    assert abs(t3 - t2) < 0.75 * abs(t2 - t1)
    assert abs(e3 - e2) < 0.8 * abs(e2 - e1)
    # first-order extrapolation: the default-grid T_max is within 1.5 K of the limit
    assert abs(t2 - (2 * t3 - t2)) < 1.5


def test_thermal_coefficients_are_those_of_the_frozen_field():
    """The 8 coefficients of a THD operating point are the derivatives at the converged
    viscosity field held fixed: central differences of force() (which uses that field) agree
    to 3e-3 (step 1e-3 c: SOR error 1e-5 |F| / 2e-3 c is 0.1 % of K, truncation ~1e-6)."""
    b = JournalBearing(GROOVED, lubricant=OIL, thermal="thd")
    op = b.equilibrium(1373.0, 4000 * RPM)
    iso = JournalBearing(GROOVED, lubricant=OIL).equilibrium(1373.0, 4000 * RPM)
    assert op.eccentricity_ratio > iso.eccentricity_ratio + 0.05  # hot oil: journal sinks
    h = 1e-3 * C
    k_fd = np.zeros((2, 2))
    for j in range(2):
        dq = np.zeros(2)
        dq[j] = h
        fp = np.array(b.force(*(op.position + dq), 0.0, 0.0, op.speed))
        fm = np.array(b.force(*(op.position - dq), 0.0, 0.0, op.speed))
        k_fd[:, j] = -(fp - fm) / (2 * h)
    np.testing.assert_allclose(op.stiffness, k_fd, rtol=3e-3,
                               atol=3e-3 * np.abs(op.stiffness).max())
    k2, c2 = b.coefficients_at(op.x, op.y, op.speed)
    np.testing.assert_allclose(k2, op.stiffness, rtol=1e-3, atol=1e-3 * np.abs(k2).max())
    assert op.to_dict()["thermal_iterations"] == op.thermal_iterations


def test_isothermal_points_carry_no_thermal_numbers():
    op = JournalBearing(GROOVED, 0.02).equilibrium(1373.0, 2000 * RPM)
    assert math.isnan(op.max_temperature) and op.thermal_iterations is None
    d = op.to_dict()
    assert d["max_temperature_C"] is None and d["thermal_iterations"] is None
    assert d["power_loss_W"] == d["friction_power_W"]
    assert "moment_N_m" not in d
    b = JournalBearing(GROOVED, lubricant="ISO-VG-46", supply_temperature=323.15)
    assert b.viscosity == pytest.approx(b.lubricant.viscosity(323.15))


def test_errors():
    with pytest.raises(InvalidInputError, match="lubricant must be given for thermal model "
                                                "'thd'"):
        JournalBearing(GROOVED, 0.02, thermal="thd")
    with pytest.raises(InvalidInputError, match="model must be 'finite' for thermal model"):
        JournalBearing(GROOVED, lubricant=OIL, thermal="effective", model="short")
    with pytest.raises(InvalidInputError, match="thermal must be one of 'isothermal', "
                                                "'effective', 'thd', got 'tehd'"):
        make_thermal_model("tehd")
    with pytest.raises(InvalidInputError, match="supply_temperature must be >= the pour "
                                                "point 243.15 K"):
        JournalBearing(GROOVED, lubricant=OIL, thermal="thd", supply_temperature=230.0)
    with pytest.raises(InvalidInputError, match="viscosity must be None when a lubricant"):
        JournalBearing(GROOVED, 0.02, lubricant=OIL)
    with pytest.raises(InvalidInputError, match="carry_over must lie in"):
        THDModel(carry_over=1.5)
    with pytest.raises(InvalidInputError, match="relaxation must lie in"):
        THDModel(relaxation=0.0)
    with pytest.raises(InvalidInputError, match="bush_htc must be a finite number >= 0"):
        THDModel(bush_htc=-1.0)
    b = JournalBearing(GROOVED, lubricant=OIL, thermal=THDModel(max_iterations=2))
    with pytest.raises(ConvergenceError, match="thd thermal iteration did not converge in 2"):
        b.equilibrium(1373.0, 4000 * RPM)
    # the film leaves the oil's valid range: the message says it is the film temperature
    narrow = Lubricant("narrow", ExponentialLaw(0.02, T40, 0.03, t_min=250.0, t_max=320.0),
                       860.0, 2000.0, 0.13)
    b = JournalBearing(GROOVED, lubricant=narrow, thermal="thd")
    with pytest.raises(InvalidInputError, match=r"temperature must lie in .*film "
                                                r"temperature of the thd model"):
        b.equilibrium(1373.0, 4000 * RPM)


@pytest.mark.parametrize("model", ["thd", "effective"])
def test_hot_film_far_from_the_supply_viscosity_converges(model):
    """ISO VG 68, light load, 6000 rpm: the first iterate (supply viscosity everywhere) puts
    the film at ~3000 K, far outside Walther's range; intermediate iterates evaluate the law
    clamped to its range and the relaxation adapts to the feedback slope ln(mu_s / mu), so
    the fixed point converges (to ~100 C) instead of failing on the first iterate. The
    converged field satisfies its own viscosity to the tolerance and lies inside the range."""
    b = JournalBearing(GROOVED, lubricant="ISO-VG-68", thermal=model)
    op = b.equilibrium(300.0, 6000 * RPM)
    assert op.converged and op.thermal.residual <= b.thermal_model.tolerance
    assert 360.0 < op.max_temperature < b.lubricant.t_max
    hist = b.thermal.relaxation_history
    assert min(hist) < 0.6  # the adaptive relaxation was needed
    assert op.thermal.heat_balance["relative_error"] < 1e-6
