"""JFO film tables in transients: the paper-004 rig with mass-conserving (quasi-steady JFO)
bearings on the coarse 36x9 grid, the table (numba RK4) against the direct JFO film (Python
path, a JFO solve per bearing and stage).

The table is the session's ``jfo_film_table`` (tests/conftest.py); the rig's table bearings
find it in the in-process memo by their key. The direct JFO run-ups cost about 25 s of CPU
per simulated second on this grid.
"""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from uqrotor.physics.rotor.rig import parse_rig
from uqrotor.solvers.rig_runs import onset_summary, rigid_support_frequency, simulate_rig

RIG = "data/rigs/pietkiewicz2017_jeffcott.toml"
RPM = math.pi / 30.0
C = 90e-6


def _jfo_rig(model: str, grid: str):
    text = open(RIG, encoding="utf-8").read()
    doc = tomllib.loads(text)
    for b in doc["bearings"]:
        b.update(model=model, cavitation="jfo", grid=grid)
    return parse_rig(doc, file=RIG, config_text=text)


@pytest.fixture(scope="module")
def rigs(jfo_film_table):
    grid = "x".join(map(str, jfo_film_table.key["grid"]))  # the session table's grid
    table = _jfo_rig("table", grid)
    for b in table.system.bearings:
        assert b.bearing.table_film.table is jfo_film_table
    return table, _jfo_rig("finite", grid)


def test_jfo_orbit_matches_the_direct_film(rigs):
    """0.5 s at 5000 rpm from the static equilibrium (the whirl grows out of the start
    transient to eps 0.81): the journal orbits of the JFO table (numba) and of the direct JFO
    film differ by at most 1.5 % of the clearance. Measured 1.16 %; the direct JFO film at
    SOR tolerance 1e-4 instead of 1e-5 differs from itself by 0.91 % (the growing whirl
    amplifies every force difference), so the bound is the direct film's own resolution.
    (The bundled 72x17 grid's JFO table: 0.75 %, docs/design/film_table.md.)"""
    table, finite = rigs
    kw = dict(speed_start=5000 * RPM, duration=0.5, output_step=1e-4)
    a = simulate_rig(table, **kw)
    b = simulate_rig(finite, **kw)
    assert a.status == b.status == 0 and a.method == "numba" and b.method == "python"
    assert a.dataset.attrs["film_table_fallbacks"] == 0
    pa, pb = a.dataset["journal_position"].values, b.dataset["journal_position"].values
    assert pa.shape == pb.shape
    assert np.abs(pb).max() > 0.7 * C  # a grown whirl, not a static journal
    assert np.abs(pa - pb).max() <= 1.5e-2 * C


def test_jfo_runup_onset_matches_the_direct_film(rigs):
    """A k-1 run-up 4000 -> 4900 rpm in 0.96 s (seed 1): the detected onset with the JFO
    table is within 1 % of the direct JFO film's (measured: both 4455 rpm), same
    classification (whirl); the orbits differ by at most 2 % of the clearance (measured
    1.33 %; on the 72x17 grid both onsets are 4531 rpm and the orbits differ by 0.2 %)."""
    table, finite = rigs
    kw = dict(speed_start=4000 * RPM, speed_stop=4900 * RPM, duration=0.96, k1=True, seed=1,
              output_step=2e-4)
    out, pos = [], []
    for rig in (table, finite):
        sim = simulate_rig(rig, **kw)
        assert sim.status == 0
        summary, _ = onset_summary(sim.dataset, natural_frequency=rigid_support_frequency(rig))
        out.append(summary)
        pos.append(sim.dataset["journal_position"].values)
    assert out[0]["classification"] == out[1]["classification"] == "whirl"
    assert out[0]["onset_speed_rpm"] == pytest.approx(out[1]["onset_speed_rpm"], rel=1e-2)
    assert np.abs(pos[0] - pos[1]).max() <= 2e-2 * C


def test_jfo_table_beyond_its_range_stops_the_numba_run(rigs):
    """A journal state the JFO table does not hold (a squeeze vector above 3x the spin: here
    a start at 300 rpm with a large journal velocity) stops the numba run with status 5 at
    the last accepted state, never an extrapolated force (a campaign sample records it as
    status 4, 'other error'); the Python path serves it with the direct solve (counted)."""
    from uqrotor.physics.bearing.film_table import FilmTableFallbackWarning
    from uqrotor.solvers.transient import simulate_transient
    from uqrotor.solvers.transient.model import TransientModel
    from uqrotor.solvers.transient.run import campaign_status

    table, _ = rigs
    model = TransientModel.from_system(table.system)
    w = 300 * RPM
    q0 = np.zeros(model.n_dof)
    v0 = np.zeros(model.n_dof)
    for a in model.bearings:
        q0[a.dof_y] = -0.5 * C
        v0[a.dof_y] = -2.5 * C * w  # 2 v_r / c = 5 omega
    res = simulate_transient(model, w, 1e-3, 1e-5, initial_state=(q0, v0), method="numba")
    assert res.status == 5 and "velocity range" in res.message
    assert res.events["table_range"] == pytest.approx(0.0)
    # a campaign records it as 'other error' (its convention has no status 5)
    assert campaign_status(res.status) == 4
    assert [campaign_status(k) for k in (0, 1, 2, 4)] == [0, 1, 2, 4]
    with pytest.warns(FilmTableFallbackWarning, match="beyond the JFO table"):
        py = simulate_transient(model, w, 2e-5, 1e-5, initial_state=(q0, v0),
                                method="python")
    assert py.status == 0
    assert table.system.bearings[0].bearing.table_film.fallbacks["velocity"] >= 1
