"""Sommerfeld-number bearing tables (linear_method = "tabulated") against the full analysis."""

from __future__ import annotations

import numpy as np
import pytest

from uqrotor.campaign.models.rotor import BearingTables, RotorModel
from uqrotor.errors import InvalidInputError


@pytest.mark.parametrize("film, tol_rpm", [("short", 0.05), ("finite", 2.0)])
def test_tabulated_threshold_equals_the_full_analysis(film, tol_rpm):
    """The dimensionless coefficients depend on S alone (rigid, aligned, isothermal film,
    fixed load direction) and the two-bearing rotor's loads on statics alone, so the tables
    reproduce the full analysis up to the spline interpolation (16 points per decade of S:
    measured 0.01 rpm short, < 1 rpm finite on ~4400 rpm)."""
    full = RotorModel({"bearing_model": film})
    tab = RotorModel({"bearing_model": film, "linear_method": "tabulated"})
    rng = np.random.default_rng(0)
    for c, mu in ((84e-6, 0.018), (96e-6, 0.023)):
        o = {"bearings.*.radial_clearance": c, "bearings.*.viscosity": mu}
        a, b = full.evaluate(o, rng), tab.evaluate(o, rng)
        assert b["threshold_speed_rpm"] == pytest.approx(a["threshold_speed_rpm"], abs=tol_rpm)
        assert b["whirl_frequency"] == pytest.approx(a["whirl_frequency"], rel=1e-3)
        assert b["critical_speed_1"] == pytest.approx(a["critical_speed_1"], rel=2e-3)
        assert b["eccentricity_ratio"] == a["eccentricity_ratio"]  # same equilibrium solve
    assert len(tab._tables) == 1  # one table serves both bearings and every sample


def test_tables_refuse_systems_they_cannot_represent():
    model = RotorModel({"bearing_model": "short"})
    rig, _ = model.build({})
    with pytest.raises(InvalidInputError, match="linear_method 'tabulated' needs two bearings"):
        BearingTables(rig.system.__class__(rig.system.rotor, bearings=rig.system.bearings[:1]),
                      np.zeros((2, 2)))
    with pytest.raises(InvalidInputError, match=r"linear_method\] must be one of .full., .tabu"):
        RotorModel({"linear_method": "magic"})
