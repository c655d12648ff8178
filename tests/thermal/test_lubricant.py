"""Lubricants: the viscosity laws reproduce their defining data, errors name what is allowed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.errors import InvalidInputError
from uqrotor.physics.bearing.lubricant import (
    CATALOGUE,
    KELVIN,
    ExponentialLaw,
    VogelLaw,
    WaltherLaw,
    get_lubricant,
    user_oil,
)


@pytest.mark.parametrize("name", list(CATALOGUE))
def test_catalogue_oils_pass_through_their_data_sheet_points(name):
    """Walther's two-point fit returns the catalogue kinematic viscosities at 40 and 100 C
    (exact interpolation: only round-off, 1e-12) and falls monotonically in between."""
    nu40, nu100, rho15, pour = CATALOGUE[name]
    oil = get_lubricant(name)
    law = oil.viscosity_law
    assert law.kinematic_viscosity(40.0 + KELVIN) == pytest.approx(nu40 * 1e-6, rel=1e-12)
    assert law.kinematic_viscosity(100.0 + KELVIN) == pytest.approx(nu100 * 1e-6, rel=1e-12)
    t = np.linspace(20.0, 120.0, 11) + KELVIN
    mu = oil.viscosity(t)
    assert np.all(np.diff(mu) < 0)
    # dynamic = kinematic x density (6.4e-4 1/K expansion from 15 C)
    rho40 = rho15 * (1 - 6.4e-4 * 25.0)
    assert oil.viscosity(40.0 + KELVIN) == pytest.approx(nu40 * 1e-6 * rho40, rel=1e-12)
    assert oil.pour_point == pytest.approx(pour + KELVIN)


def test_walther_against_a_hand_computed_astm_d341_value():
    """ASTM D341 straight line through (40 C, 46 cSt) and (100 C, 6.7 cSt), evaluated at
    70 C by hand: log10 log10(nu + 0.7) is linear in log10 T. Tolerance: round-off."""
    law = WaltherLaw(313.15, 46.0, 373.15, 6.7, lambda t: 870.0)
    y1, y2 = (math.log10(math.log10(v + 0.7)) for v in (46.0, 6.7))
    x1, x2, x = math.log10(313.15), math.log10(373.15), math.log10(343.15)
    y = y1 + (y2 - y1) * (x - x1) / (x2 - x1)
    assert law.kinematic_viscosity(343.15) == pytest.approx((10 ** 10**y - 0.7) * 1e-6,
                                                            rel=1e-12)


def test_exponential_and_vogel_laws():
    law = ExponentialLaw(0.02, 313.15, 0.03)
    assert law.viscosity(323.15) == pytest.approx(0.02 * math.exp(-0.3), rel=1e-14)
    assert law.temperature_coefficient(330.0) == pytest.approx(0.03, rel=1e-6)
    pts = [(313.15, 0.0275), (343.15, 0.0105), (373.15, 0.0047)]
    v = VogelLaw.from_points(pts)
    assert v.viscosity(np.array([p[0] for p in pts])) == pytest.approx(
        [p[1] for p in pts], rel=1e-9)


def test_user_oil_is_the_paper_004_oil():
    oil = user_oil(0.02, beta=0.03)
    assert oil.viscosity(313.15) == pytest.approx(0.02)
    assert oil.density_at(350.0) == 860.0 and oil.specific_heat_at(350.0) == 2000.0
    assert oil.conductivity_at(350.0) == 0.13
    assert user_oil(0.02).viscosity(400.0) == pytest.approx(0.02)  # beta = 0: isoviscous


def test_errors():
    with pytest.raises(InvalidInputError, match="lubricant must be one of ISO-VG-32, "
                                                "ISO-VG-46, ISO-VG-68, got 'VG 100'"):
        get_lubricant("VG 100")
    assert get_lubricant("iso vg 46").name == "ISO-VG-46"
    oil = get_lubricant("ISO-VG-68")
    with pytest.raises(InvalidInputError, match="must be >= the pour point 249.15 K"):
        oil.viscosity(240.0)
    with pytest.raises(InvalidInputError, match=r"temperature must lie in \[249.15, "):
        oil.viscosity(np.array([300.0, 600.0]))
    with pytest.raises(InvalidInputError, match="beta must be a finite number >= 0 1/K"):
        user_oil(0.02, beta=-0.01)
    with pytest.raises(InvalidInputError, match="beta must be a finite number >= 0"):
        ExponentialLaw(0.02, 313.15, -1.0)
    with pytest.raises(InvalidInputError, match="nu2 must be < nu1"):
        WaltherLaw(313.15, 5.0, 373.15, 6.0, lambda t: 870.0)
    with pytest.raises(InvalidInputError, match="c must be < t_min"):
        VogelLaw(1e-4, 900.0, 250.0)
