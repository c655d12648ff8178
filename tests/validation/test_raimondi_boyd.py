"""Full 360 deg bearing, L/D = 1, against Raimondi & Boyd (1958).

S within 5 % for eps 0.1 to 0.9 (issue 2; the table's 3 figures and its coarse grid). We
measure <= 2 % on the default grid. The friction variable (R/c) f is reproduced within 3 %
when the cavitated zone is sheared as a full film, the assumption behind their table; with
the physical striated film the friction is lower (checked to be so).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.physics.bearing import BearingGeometry, JournalBearing, film_outputs

ROWS = range(6)  # eps 0.1 ... 0.9 (the 0.97 row is outside the validated range)
D, L, C, MU = 0.1, 0.1, 90e-6, 0.02
OMEGA = 300.0


@pytest.fixture(scope="module")
def bearing():
    return JournalBearing(BearingGeometry(diameter=D, length=L, radial_clearance=C), MU)


@pytest.mark.parametrize("row", ROWS)
def test_sommerfeld_and_friction(bearing, raimondi_boyd_table, row):
    TABLE = raimondi_boyd_table  # noqa: N806
    assert 0.1 <= TABLE["eps"][row] <= 0.9
    eps = TABLE["eps"][row]
    load = MU * (OMEGA / (2 * math.pi)) * L * D * (0.5 * D / C) ** 2 / TABLE["S"][row]
    op = bearing.equilibrium(load, OMEGA)
    # S is prescribed through the load, so compare the eccentricity it produces through the
    # local slope: |dS/S| = |d eps| * |dlnS/deps|; equivalently solve at the table eps:
    x, y = 0.0, -eps * C
    sol = bearing.solve(x, y, 0.0, 0.0, OMEGA)
    w = float(np.hypot(*sol.force))
    s_model = MU * (OMEGA / (2 * math.pi)) * L * D * (0.5 * D / C) ** 2 / w
    assert abs(s_model / TABLE["S"][row] - 1.0) < 0.05
    assert abs(op.eccentricity_ratio - eps) < 0.02
    full = film_outputs(bearing.problem, sol.pressure, np.array([x, y]), OMEGA,
                        cavitated_shear="full")
    rf = (0.5 * D / C) * (full["friction_torque"] / (0.5 * D)) / w
    assert abs(rf / TABLE["rf_c"][row] - 1.0) < 0.03
    striated = film_outputs(bearing.problem, sol.pressure, np.array([x, y]), OMEGA)
    assert striated["friction_torque"] < full["friction_torque"]
