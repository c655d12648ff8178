"""Bad input to the bearing model: specific exceptions whose messages name argument, value
and the allowed range (issue 2, sec. 7)."""

from __future__ import annotations

import math

import pytest

from uqrotor.errors import ContactError, EquilibriumError, InvalidInputError
from uqrotor.physics.bearing import BearingGeometry, Grid, JournalBearing, parse_grid

GOOD = {"diameter": 0.1, "length": 0.05, "radial_clearance": 90e-6}


@pytest.mark.parametrize("name", ["diameter", "length", "radial_clearance"])
@pytest.mark.parametrize("value", [0.0, -1e-3, math.nan, math.inf, "abc"])
def test_geometry_values(name, value):
    args = dict(GOOD, **{name: value})
    with pytest.raises(InvalidInputError, match=rf"^{name} must be a finite number > 0 m, got"):
        BearingGeometry(**args)


def test_clearance_must_be_small_against_radius():
    with pytest.raises(InvalidInputError, match=r"radial_clearance must be << radius "
                                                r"\(c/R <= 0.02\), got c = 0.002 m"):
        BearingGeometry(diameter=0.1, length=0.05, radial_clearance=2e-3)


def test_unknown_layout_and_model():
    with pytest.raises(InvalidInputError, match=r"layout must be one of .*'full'.*got 'three'"):
        BearingGeometry(**GOOD, layout="three")
    with pytest.raises(InvalidInputError, match=r"model must be one of .*'short'.*got 'long'"):
        JournalBearing(BearingGeometry(**GOOD), 0.02, model="long")


@pytest.mark.parametrize("value", [0.0, -0.01, math.nan])
def test_viscosity(value):
    with pytest.raises(InvalidInputError, match=r"viscosity must be a finite number > 0 Pa s"):
        JournalBearing(BearingGeometry(**GOOD), value)


@pytest.fixture(scope="module")
def bearing():
    return JournalBearing(BearingGeometry(**GOOD), 0.02)


@pytest.mark.parametrize("load", [0.0, -10.0, math.nan])
def test_load(bearing, load):
    with pytest.raises(InvalidInputError, match=r"load must be a finite number > 0 N"):
        bearing.equilibrium(load, 300.0)


@pytest.mark.parametrize("speed", [0.0, -300.0, math.nan])
def test_speed(bearing, speed):
    with pytest.raises(InvalidInputError, match=r"speed must be a finite number > 0 rad/s"):
        bearing.equilibrium(1000.0, speed)


@pytest.mark.parametrize("model", ["finite", "short"])
def test_force_function_rejects_eccentricity_of_one_or_more(model):
    b = JournalBearing(BearingGeometry(**GOOD), 0.02, model=model)
    with pytest.raises(ContactError, match=r"eccentricity ratio must be < 1, got 1.2"):
        b.force(0.0, -1.2 * 90e-6, 0.0, 0.0, 300.0)
    with pytest.raises(ContactError, match=r"eccentricity ratio must be < 1, got 1 "):
        b.force(90e-6, 0.0, 0.0, 0.0, 300.0)
    with pytest.raises(InvalidInputError, match=r"vx must be finite, got nan"):
        b.force(0.0, 0.0, math.nan, 0.0, 300.0)


def test_grid_too_coarse_for_the_groove():
    geom = BearingGeometry(**GOOD, layout="two-axial-groove", groove_width_deg=20.0)
    with pytest.raises(InvalidInputError, match=r"grid n_theta = 24 is too coarse to resolve "
                                                r"a 20 deg groove .* use n_theta >= 36"):
        JournalBearing(geom, 0.02, grid=Grid(24, 9))


@pytest.mark.parametrize("text", ["64", "64x", "axb", "64x16x3"])
def test_grid_text(text):
    with pytest.raises(InvalidInputError, match=r"grid must be 'N_THETAxN_AXIAL'"):
        parse_grid(text)


def test_grid_counts():
    with pytest.raises(InvalidInputError, match=r"grid n_theta must be .*>= 16"):
        Grid(8, 17)
    with pytest.raises(InvalidInputError, match=r"grid n_axial must be .*>= 5"):
        Grid(64, 3)


def test_equilibrium_that_cannot_be_found(bearing):
    with pytest.raises(EquilibriumError, match=r"S = 9.824e-09; validated for S in "
                                               r"\(0.01, 20.0\)"):
        bearing.equilibrium(5e8, 1.0)
