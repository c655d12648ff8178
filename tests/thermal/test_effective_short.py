"""The short film at its effective temperature (``model = "short"``, ``thermal =
"effective"``): self-consistent heat balance, load balance, frozen-viscosity dynamics, and
agreement with the finite film's effective model on the paper-002 bearing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.physics.bearing.config import bearing_from_config
from uqrotor.physics.bearing.effective_short import EffectiveShortFilm

TABLE = dict(diameter=0.031, length=0.01, radial_clearance=90e-6, viscosity=0.04,
             layout="full", model="short", thermal="effective", viscosity_beta=0.03)
RPM = 2 * math.pi / 60


def test_heat_balance_is_self_consistent_and_balances_the_load():
    b = bearing_from_config(TABLE)
    assert isinstance(b, EffectiveShortFilm)
    w = 4000 * RPM
    op = b.equilibrium((0.0, -40.0), w)
    # the film carries the load at the effective viscosity
    np.testing.assert_allclose(b.force(op.x, op.y, 0.0, 0.0, w), (0.0, 40.0), atol=1e-9)
    # the effective viscosity is the law's at the heat balance's temperature
    rise, _ = b._rise(op.x, op.y, b.ratio * w)
    assert op.effective_viscosity == pytest.approx(0.04 * math.exp(-0.03 * rise), rel=1e-8)
    assert 0 < rise < op.outlet_temperature - 313.15
    # dynamics: the isothermal short film at the frozen effective viscosity
    iso = {k: v for k, v in TABLE.items() if k not in ("thermal", "viscosity_beta")}
    iso = bearing_from_config({**iso, "viscosity": op.effective_viscosity})
    k, c = b.coefficients_at(op.x, op.y, w)
    k0, c0 = iso.coefficients_at(op.x, op.y, w)
    np.testing.assert_allclose(k, k0, rtol=1e-6)
    np.testing.assert_allclose(c, c0, rtol=1e-6)
    np.testing.assert_allclose(op.damping, c, rtol=1e-9)
    assert b.short_bearing_parameters()[3] == pytest.approx(op.effective_viscosity)


@pytest.mark.parametrize(("rpm", "load"), [(1500, 15.0), (3000, 60.0), (6000, 60.0)])
def test_agrees_with_the_finite_films_effective_model(rpm, load):
    """L/D = 0.32: the short film's dissipation and flows are within ~3 % of the finite
    film's (its eccentricity 3-4 % lower), so the effective viscosities agree to ~0.2 %."""
    short = bearing_from_config(TABLE).equilibrium((0.0, -load), rpm * RPM)
    finite = bearing_from_config({**TABLE, "model": "finite"}).equilibrium((0.0, -load),
                                                                            rpm * RPM)
    assert short.effective_viscosity == pytest.approx(finite.effective_viscosity, rel=3e-3)
    assert short.outlet_temperature - 313.15 == pytest.approx(
        finite.outlet_temperature - 313.15, rel=0.04)
