"""The transient with the lead's JournalBearing: short model on the numba path, finite-length
model on the Python path (warm-started SOR at every RK stage)."""

from __future__ import annotations

import numpy as np
import pytest

from uqrotor.physics.loads import Unbalance
from uqrotor.solvers.transient import ShortBearing, rigid_rotor, simulate_transient

journal_bearing = pytest.importorskip("uqrotor.physics.bearing.journal_bearing")
JournalBearing = journal_bearing.JournalBearing

DIMS = dict(diameter=0.05, length=0.02, radial_clearance=50e-6, viscosity=0.02)
SPEED = 2 * np.pi * 100.0


def _unbalanced(bearing):
    return rigid_rotor(171.66, bearing).with_loads(
        unbalances=[Unbalance(2e-3, 0.05, 0.0, 0, 1), Unbalance(2e-3, 0.05, 0.0, 2, 3)])


def test_journal_bearing_short_model_uses_numba_and_matches_short_bearing():
    jb = JournalBearing.from_dimensions(model="short", **DIMS)
    a = simulate_transient(_unbalanced(jb), SPEED, 0.05, 5e-5, save_every=20)
    b = simulate_transient(_unbalanced(ShortBearing(0.025, 0.02, 50e-6, 0.02)), SPEED, 0.05,
                           5e-5, save_every=20)
    assert a.method == "numba"
    # same closed-form kernel; equilibria from two solvers agree to ~1e-10 relative
    np.testing.assert_allclose(a.displacement, b.displacement, rtol=0, atol=1e-14)


def test_finite_length_bearings_on_the_python_path():
    fin = tuple(JournalBearing.from_dimensions(grid="64x16", **DIMS) for _ in range(2))
    res = simulate_transient(_unbalanced(fin), SPEED, 0.02, 1e-4, save_every=5)
    assert res.method == "python" and res.success and res.n_steps == 200
    # the finite-length film at L/D = 0.4 carries the load at a larger eccentricity than
    # short-bearing theory predicts, but the same order (short theory: eps 0.55 here)
    short = simulate_transient(_unbalanced(ShortBearing(0.025, 0.02, 50e-6, 0.02)), SPEED,
                               0.02, 1e-4, save_every=5)
    e_fin, e_short = res.eccentricity_ratio[0, 0], short.eccentricity_ratio[0, 0]
    assert e_short < e_fin < 0.9
    # film forces balance the weight at the start (equilibrium) to the SOR tolerance
    w = 171.66 * 9.80665
    assert res.bearing_force[0, :, 1].sum() == pytest.approx(w, rel=1e-4)
    # the orbit moves: unbalance response of a few micrometres
    assert np.ptp(res.journal_position[:, 0, 0]) > 1e-7


def test_finite_length_bearings_with_hht():
    """HHT on the Python path uses the finite bearing's exact linearisation for Newton;
    at dt = 1e-4 s it follows RK4 to O(dt^2): < 1 % of the unbalance orbit."""
    fin = tuple(JournalBearing.from_dimensions(grid="64x16", **DIMS) for _ in range(2))
    model = _unbalanced(fin)
    rk4 = simulate_transient(model, SPEED, 0.02, 1e-4)
    hht = simulate_transient(model, SPEED, 0.02, 1e-4, integrator="hht")
    assert hht.success and hht.method == "python" and hht.newton_iterations["max"] <= 6
    orbit = np.ptp(rk4.displacement[:, 0])
    assert np.max(np.abs(hht.displacement - rk4.displacement)) < 0.01 * orbit
