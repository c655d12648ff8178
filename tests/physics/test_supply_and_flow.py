"""Supply grooves and holes, supply pressure, and the side-leakage output (mass balance)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.errors import InvalidInputError
from uqrotor.physics.bearing import BearingGeometry, Grid, JournalBearing, SupplyHole, film_outputs

C, MU, OMEGA = 90e-6, 0.02, 300.0


def face_fluxes(bearing, p, x, y):
    """Volumetric flows [m^3/s] through the circumferential (east) and axial (north) faces,
    from the same discretisation as the kernel (Couette + Poiseuille)."""
    g = bearing.geometry
    prob = bearing.problem
    m, n = p.shape
    r, dth, dz = g.radius, 2 * math.pi / m, g.length / (n - 1)
    th = prob.theta
    h_e = (g.radial_clearance - x * np.cos(th + dth / 2) - y * np.sin(th + dth / 2))[:, None]
    h_n = (g.radial_clearance - x * np.cos(th) - y * np.sin(th))[:, None]
    fe = (OMEGA * r * h_e / 2 - h_e**3 / (12 * MU) * (np.roll(p, -1, 0) - p) / (r * dth)) * dz
    gn = -h_n**3 / (12 * MU) * (p[:, 1:] - p[:, :-1]) / dz * r * dth
    return fe, gn


def test_groove_inflow_equals_side_leakage():
    """No cavitation, pressurised grooves: all oil entering from the grooves leaves at the
    ends; film_outputs' side flow equals the groove outflow to round-off."""
    geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C,
                           layout="two-axial-groove", supply_pressure=2e5)
    b = JournalBearing(geom, MU, cavitation="none", tolerance=1e-10, max_iterations=100000)
    x, y = 10e-6, -30e-6
    sol = b.solve(x, y, 0.0, 0.0, OMEGA)
    p = sol.pressure
    fe, gn = face_fluxes(b, p, x, y)
    m, n = p.shape
    # net outflow of every node (east - west + north - south); rows 0 and n-1 are the ends
    net = np.zeros((m, n))
    net[:, 1:-1] += fe[:, 1:-1] - np.roll(fe, 1, 0)[:, 1:-1]
    net[:, :-1] += gn
    net[:, 1:] -= gn
    supply = b.problem.boundary.supply
    free = ~b.problem.boundary.fixed.astype(bool)
    assert np.max(np.abs(net[free])) < 1e-8 * np.max(np.abs(fe))  # discrete conservation
    groove_out = net[supply].sum()
    end_in = -(net[:, 0].sum() + net[:, -1].sum())
    side = film_outputs(b.problem, p, np.array([x, y]), OMEGA)["side_flow"]
    assert groove_out > 0
    assert groove_out == pytest.approx(end_in, rel=1e-8)
    assert side == pytest.approx(end_in, rel=1e-6)


def test_supply_pressure_raises_flow_and_groove_pressure():
    flows = []
    for ps in (0.0, 1e5, 3e5):
        geom = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C,
                               layout="two-axial-groove", supply_pressure=ps)
        b = JournalBearing(geom, MU)
        op = b.equilibrium(2000.0, OMEGA)
        supply = b.problem.boundary.supply
        assert np.allclose(op.pressure[supply], ps)
        flows.append(op.side_flow)
    assert flows[0] < flows[1] < flows[2]


def test_supply_hole_of_paper_001():
    """A 5 mm hole at 180 deg (paper 001) is resolved on the default grid and held at the
    supply pressure; it changes the pressure field only locally at this load."""
    hole = SupplyHole(diameter=5e-3, angle_deg=180.0)
    plain = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C)
    fed = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=C, supply_holes=(hole,),
                          supply_pressure=1e5)
    b = JournalBearing(fed, MU, grid=Grid(128, 33))
    supply = b.problem.boundary.supply
    assert 4 <= supply.sum() <= 30
    th = np.degrees(b.problem.theta[np.nonzero(supply)[0]])
    assert np.all(np.abs(th - 180.0) < 5.0)
    op = b.equilibrium(2000.0, OMEGA)
    op0 = JournalBearing(plain, MU, grid=Grid(128, 33)).equilibrium(2000.0, OMEGA)
    assert np.allclose(op.pressure[supply], 1e5)
    assert op.eccentricity_ratio == pytest.approx(op0.eccentricity_ratio, abs=0.05)
    with pytest.raises(InvalidInputError, match="too coarse to resolve the 5 mm supply hole"):
        JournalBearing(fed, MU, grid=Grid(16, 6))  # nearest node 5 mm off the hole centre
