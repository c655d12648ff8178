"""Misaligned journals: aligned limit, minimum film at the edge, restoring moment, load sign,
4x4 coefficients against differences of the nonlinear solve."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.errors import ContactError, InvalidInputError
from uqrotor.physics.bearing import BearingGeometry, JournalBearing
from uqrotor.physics.bearing.lubricant import user_oil
from uqrotor.physics.bearing.misalignment import (
    film_thickness,
    load_at,
    minimum_film,
    tilt_from_end_offsets,
)

C, L = 90e-6, 0.05
OMEGA = 300.0
GEOM = BearingGeometry(diameter=0.1, length=L, radial_clearance=C)
#: tilt that moves each bearing end by 20 % of the clearance
T20 = 0.2 * C / (0.5 * L)


@pytest.fixture(scope="module")
def bearing():
    return JournalBearing(GEOM, 0.02)


def test_zero_tilt_reproduces_the_aligned_results_exactly(bearing):
    aligned = bearing.equilibrium(1373.0, OMEGA)
    zero = bearing.equilibrium(1373.0, OMEGA, tilt=(0.0, 0.0))
    with_moments = bearing.equilibrium(1373.0, OMEGA, moment_coefficients=True)
    for op in (zero, with_moments):
        assert op.eccentricity_ratio == aligned.eccentricity_ratio
        np.testing.assert_array_equal(op.stiffness, aligned.stiffness)
        np.testing.assert_array_equal(op.damping, aligned.damping)
        assert op.friction_power == aligned.friction_power
        assert op.side_flow == aligned.side_flow
    np.testing.assert_array_equal(with_moments.stiffness_tilt[:2, :2], aligned.stiffness)
    # aligned, symmetric film: no moment, and forces and moments decouple (to round-off
    # against the force scale K c and moment scale K_tt)
    k4 = with_moments.stiffness_tilt
    assert np.abs(with_moments.moment).max() < 1e-9 * 1373.0 * L
    assert np.abs(k4[:2, 2:]).max() < 1e-6 * np.abs(k4[:2, :2]).max() * L
    assert np.abs(k4[2:, :2]).max() < 1e-6 * np.abs(k4[:2, :2]).max() * L


def test_minimum_film_moves_to_the_bearing_edge(bearing):
    """Tilt in the load plane with the +z end lower: the thinnest film is on the last axial
    row (z = +L/2) at the bottom, thinner than the aligned minimum."""
    aligned = bearing.equilibrium(1373.0, OMEGA)
    op = bearing.equilibrium(1373.0, OMEGA, tilt=(0.0, -T20))
    h_min, theta, z = minimum_film(bearing, op.position, op.tilt)
    assert z == pytest.approx(0.5 * L)
    assert h_min < aligned.min_film_thickness
    assert h_min == pytest.approx(op.min_film_thickness, rel=1e-12)
    h = film_thickness(bearing, op.position, op.tilt)
    assert np.all(h[:, -1].min() <= h.min(axis=0))
    # opposite tilt: the other edge
    _, _, z2 = minimum_film(bearing, *(lambda o: (o.position, o.tilt))(
        bearing.equilibrium(1373.0, OMEGA, tilt=(0.0, T20))))
    assert z2 == pytest.approx(-0.5 * L)


@pytest.mark.parametrize("tilt", [(0.0, -T20), (0.0, T20), (T20, 0.0), (0.7 * T20, -0.7 * T20)])
def test_the_film_moment_opposes_the_tilt(bearing, tilt):
    """The generalised moment (My, -Mx), conjugate to (tilt_x, tilt_y), does negative work on
    the tilt: the film straightens the journal; the direct tilt stiffnesses are positive."""
    op = bearing.equilibrium(1373.0, OMEGA, tilt=tilt)
    q_t = np.array([op.moment[1], -op.moment[0]])
    t = np.asarray(tilt)
    assert q_t @ t < 0.0
    assert abs(q_t @ t) > 0.3 * np.hypot(*q_t) * np.hypot(*t)  # mostly restoring
    k4 = op.stiffness_tilt
    assert k4[2, 2] > 0 and k4[3, 3] > 0


def test_load_capacity_against_tilt_sign(bearing):
    """At a fixed minimum film (largest eccentricity 0.6, at the edge) the load capacity
    falls as the tilt grows (measured 4604 -> 2929 -> 1958 N for edge shifts 0, 0.1, 0.2 c);
    at a fixed mid-plane eccentricity it rises (4604 -> 4705 -> 5050 N), because the film
    thins at one end and the pressure grows like 1/h^3."""
    edge, mid = [], []
    for frac in (0.0, 0.1, 0.2):
        tilt = (0.0, -frac * C / (0.5 * L))
        edge.append(load_at(bearing, 0.6, tilt, OMEGA, reference="edge")[0])
        mid.append(load_at(bearing, 0.6, tilt, OMEGA, reference="mid-plane")[0])
    assert edge[0] == pytest.approx(mid[0], rel=1e-12)
    assert edge[0] > edge[1] > edge[2]
    assert mid[0] < mid[1] < mid[2]
    # the edge reference really holds the largest eccentricity at 0.6
    _, sol = load_at(bearing, 0.6, (0.0, -T20), OMEGA, reference="edge")
    assert sol.min_film_thickness == pytest.approx(0.4 * C, rel=1e-9)


def test_tilt_coefficients_match_differences_of_the_nonlinear_solve():
    """At a tilted equilibrium, the 4x4 stiffness (exact linearisation) agrees with central
    differences of the nonlinear force and moment on a tolerance-1e-10 copy (step 1e-3 of the
    clearance and of the edge tilt: truncation and solver error ~1e-6; 1e-3 allowed)."""
    b = JournalBearing(GEOM, 0.02, tolerance=1e-8)
    op = b.equilibrium(1373.0, OMEGA, tilt=(0.3 * T20, -T20))
    k4 = op.stiffness_tilt
    q0 = np.array([op.x, op.y, *op.tilt])
    steps = np.array([1e-3 * C, 1e-3 * C, 1e-3 * T20, 1e-3 * T20])

    def gen_force(q):
        s = b.problem.solve(q[0], q[1], 0.0, 0.0, OMEGA, tilt=(q[2], q[3]))
        return np.array([s.force[0], s.force[1], s.moment[1], -s.moment[0]])

    k_fd = np.zeros((4, 4))
    for j in range(4):
        dq = np.zeros(4)
        dq[j] = steps[j]
        k_fd[:, j] = -(gen_force(q0 + dq) - gen_force(q0 - dq)) / (2 * steps[j])
    scale = np.abs(k4).max(axis=1, keepdims=True)
    assert np.max(np.abs(k4 - k_fd) / scale) < 1e-3


def test_tilt_with_the_thermal_model():
    b = JournalBearing(GEOM, lubricant=user_oil(0.02, beta=0.03), thermal="thd")
    op = b.equilibrium(1373.0, OMEGA, tilt=(0.0, -T20))
    assert op.converged and op.thermal_iterations >= 2
    d = op.to_dict()
    assert len(d["moment_N_m"]) == 2 and d["max_temperature_C"] > 40.0


def test_end_offsets_and_errors(bearing):
    tilt, centre = tilt_from_end_offsets((0.0, -10e-6), (0.0, -30e-6), L)
    np.testing.assert_allclose(tilt, [0.0, -20e-6 / L])
    np.testing.assert_allclose(centre, [0.0, -20e-6])
    limit = C / (0.5 * L)
    with pytest.raises(ContactError, match=r"tilt must be < c / \(L/2\) = 0.0036 rad"):
        bearing.equilibrium(1373.0, OMEGA, tilt=(0.0, 1.01 * limit))
    with pytest.raises(InvalidInputError, match="tilt must be a finite"):
        bearing.equilibrium(1373.0, OMEGA, tilt=(math.nan, 0.0))
    short = JournalBearing(GEOM, 0.02, model="short")
    with pytest.raises(InvalidInputError, match="tilt and moment coefficients need model "
                                                "'finite'"):
        short.equilibrium(1373.0, OMEGA, tilt=(0.0, T20))
    with pytest.raises(ContactError, match="journal touches the bush"):
        bearing.solve(0.0, -0.9 * C, 0.0, 0.0, OMEGA, tilt=(0.0, -0.5 * limit))
