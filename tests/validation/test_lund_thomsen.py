"""Two-axial-groove bearing, L/D = 0.5, against Lund & Thomsen (1978), Table 1a.

Tolerances (issue 2): eps within 0.015, attitude within 2 deg, each coefficient within 8 %
(0.15 absolute where |value| < 1.5). Their justification: the table is printed to 3
significant figures from a 1970s finite-difference grid; a converged grid of ours (288x65)
reproduces it within 0.4 % on the coefficients, and the default 72x17 grid (nodes on the
groove edges) is within 4.6 % (measured, docs/design/bearing_numerics.md), so 8 % leaves
margin for the table's own discretisation while still failing on any real error (a sign or
frame slip changes a coefficient by 100 %, a wrong groove treatment by >10 %).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.physics.bearing import BearingGeometry, JournalBearing

N_ROWS = 7  # rows in the bundled table (checked below)
NAMES = ("Kxx", "Kxy", "Kyx", "Kyy", "Bxx", "Bxy", "Byx", "Byy")
D, L, C, MU = 0.1, 0.05, 90e-6, 0.02
OMEGA = 2 * math.pi * 50.0


@pytest.fixture(scope="module")
def bearing():
    geom = BearingGeometry(diameter=D, length=L, radial_clearance=C, layout="two-axial-groove",
                           groove_width_deg=20.0)
    return JournalBearing(geom, MU)


def test_table_has_the_expected_rows(lund_table):
    assert len(lund_table["S"]) == N_ROWS


@pytest.mark.parametrize("row", range(N_ROWS))
def test_row(bearing, lund_table, row):
    TABLE = lund_table  # noqa: N806
    s = TABLE["S"][row]
    load = MU * (OMEGA / (2 * math.pi)) * L * D * (0.5 * D / C) ** 2 / s
    op = bearing.equilibrium(load, OMEGA)
    assert op.converged
    assert math.isclose(op.sommerfeld_number, s, rel_tol=1e-12)
    assert abs(op.eccentricity_ratio - TABLE["eps"][row]) < 0.015
    assert abs(op.attitude_angle_deg - TABLE["phi_deg"][row]) < 2.0
    for name in NAMES:
        ref = TABLE[name][row]
        got = op.dimensionless[name]
        if abs(ref) < 1.5:
            assert abs(got - ref) < 0.15, (name, got, ref)
        else:
            assert abs(got - ref) < 0.08 * abs(ref), (name, got, ref)


def test_lund_frame_is_the_load_frame(bearing):
    """Rotating the load rotates the global coefficients but leaves Lund's set unchanged
    for a full bearing; for the grooved bearing check the frame change itself."""
    op = bearing.equilibrium(5000.0, OMEGA)
    t = np.array([[0.0, -1.0], [1.0, 0.0]])  # rows e_xL (load, down), e_yL (horizontal)
    k_l = t @ op.stiffness @ t.T * C / 5000.0
    assert math.isclose(k_l[0, 1], op.dimensionless["Kxy"], rel_tol=1e-12)
    assert math.isclose(k_l[1, 0], op.dimensionless["Kyx"], rel_tol=1e-12)
