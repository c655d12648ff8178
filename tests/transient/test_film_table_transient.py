"""Film-table bearings in transients and rotor analyses: the bundled paper-004 rig
(``data/rigs/pietkiewicz2017_jeffcott.toml``, two-groove bearings on the default 72x17 grid)
with the table against the direct finite-length film.

The table of the bundled bearing is built once per session into a tmp cache
(``bundled_film_table`` in tests/conftest.py; the in-process memo then serves every table
bearing of the rig).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqrotor.physics.rotor.rig import load_rig
from uqrotor.solvers.rig_runs import (
    linear_threshold,
    onset_summary,
    rigid_support_frequency,
    simulate_rig,
    with_bearing_model,
)
from uqrotor.solvers.transient import simulate_transient
from uqrotor.solvers.transient.model import TransientModel

RIG = "data/rigs/pietkiewicz2017_jeffcott.toml"
RPM = math.pi / 30.0


@pytest.fixture(scope="module")
def rigs(bundled_film_table):
    """(table rig, finite rig); the table from the session fixture (tests/conftest.py)."""
    rig = load_rig(RIG)
    table = with_bearing_model(rig, "table")
    for b in table.system.bearings:
        assert b.bearing.table_film.table is bundled_film_table
    return table, with_bearing_model(rig, "finite")


def test_bundled_table_accuracy(rigs):
    """The build's own check (500 random states + 125 steady states against direct solves):
    within 0.4 % up to eps 0.95 (the issue's criterion is 0.5 %), relative to the local
    force magnitude but never less than the steady force at the same position."""
    info = rigs[0].system.bearings[0].bearing.table_film.table.info
    assert info["check_error_max_eps95"] <= 4e-3
    assert info["check_error_max_steady"] <= 3e-2  # up to eps 0.98 (the grid's own limit)


def test_bundled_table_forces_at_new_random_states(rigs):
    """200 states the build never saw (eps <= 0.95, centre velocities up to c omega in any
    direction, 100-800 rad/s; another seed) against the direct solve on the same 72x17 grid:
    within 0.5 % (the issue's criterion) of max(|F|, steady |F| at the same position and
    squeeze magnitude), median below 0.05 %."""
    from uqrotor.physics.bearing.reynolds import ReynoldsProblem

    jb = rigs[0].system.bearings[0].bearing
    g, table, c, mu = jb.geometry, jb.table_film.table, jb.radial_clearance, 0.02
    prob = ReynoldsProblem(g, jb.grid, mu)
    kappa = table.packed[1][4]
    rng = np.random.default_rng(2024)
    errs = []
    for _ in range(200):
        eps, ph = rng.uniform(0.0, 0.95), rng.uniform(0.0, 2 * math.pi)
        w = rng.uniform(100.0, 800.0)
        v, a = rng.uniform(0.0, 1.0) * c * w, rng.uniform(0.0, 2 * math.pi)
        x, y, vx, vy = eps * c * math.cos(ph), eps * c * math.sin(ph), v * math.cos(a), \
            v * math.sin(a)
        f_dir = prob.solve(x, y, vx, vy, w).force
        f_tab = np.array(table.force(x, y, vx, vy, w, mu, g.radius, g.length, c)[:2])
        vr = vx * math.cos(ph) + vy * math.sin(ph)
        vt = -vx * math.sin(ph) + vy * math.cos(ph)
        s = math.hypot(eps * kappa * w - 2 * vt / c, 2 * vr / c)
        steady = mu * s * g.length * g.radius**3 / c**2 * np.hypot(
            *table.dimensionless(eps, ph, 0.0))
        errs.append(np.hypot(*(f_tab - f_dir)) / max(np.hypot(*f_dir), steady))
    assert max(errs) <= 5e-3, max(errs)
    assert np.median(errs) <= 5e-4, np.median(errs)


@pytest.fixture(scope="module")
def thresholds(rigs):
    """Linear stability of the table rig and of the direct-finite rig on the rig's speed grid
    (the CLI's defaults: 6 modes)."""
    table, finite = rigs
    lo, hi = table.speed_range
    speeds = np.linspace(lo, hi, table.n_speeds)
    return linear_threshold(table, speeds, n_modes=6), linear_threshold(finite, speeds,
                                                                        n_modes=6)


def test_linear_threshold_matches_the_direct_film(thresholds):
    """Rotor stability threshold (kinetostatic equilibrium and bearing coefficients at every
    grid speed, then the refinement) with the table within 0.5 % of the direct finite film
    (measured 4331 vs 4325 rpm; the short film gives 4490)."""
    st, sf = thresholds
    assert st.threshold_speed_rpm == pytest.approx(sf.threshold_speed_rpm, rel=5e-3)
    assert st.whirl_frequency == pytest.approx(sf.whirl_frequency, rel=5e-3)


def test_table_rig_takes_the_numba_path(rigs):
    table, _ = rigs
    sim = simulate_rig(table, speed_start=3000 * RPM, duration=0.01)
    assert sim.status == 0 and sim.method == "numba"
    hht = simulate_rig(table, speed_start=3000 * RPM, duration=0.01, integrator="hht")
    assert hht.status == 0 and hht.method == "numba"
    # the equilibrium start is static: the journal barely moves in 10 ms without unbalance
    # growth (RK4 and HHT agree to 1 % of the clearance)
    c = 90e-6
    d = np.abs(sim.dataset["journal_position"].values[-1]
               - hht.dataset["journal_position"].values[-1]).max()
    assert d < 1e-2 * c


def test_contact_ratio_above_the_table_uses_the_python_path(rigs):
    """A contact ratio above the table's eps_max (0.98) cannot be served by the numba path
    without leaving the table: 'auto' takes the Python path (direct solve beyond the table,
    counted), 'numba' refuses."""
    from uqrotor.errors import InvalidInputError

    table, _ = rigs
    model = TransientModel.from_system(table.system)
    res = simulate_transient(model, 3000 * RPM, 2e-4, 1e-5, contact_ratio=0.99)
    assert res.method == "python" and res.status == 0
    with pytest.raises(InvalidInputError, match="film-table bearing whose table reaches"):
        simulate_transient(model, 3000 * RPM, 2e-4, 1e-5, contact_ratio=0.99, method="numba")


def test_orbit_matches_the_direct_film(rigs):
    """0.5 s at 5000 rpm (above the 4325 rpm threshold: the whirl grows out of the start
    transient) from the static equilibrium, RK4 at the default step: the journal orbits of
    the table (numba) and of the direct finite film (Python path, Reynolds at every stage)
    differ by at most 1 % of the clearance (measured 0.50 %; the direct film at SOR tolerance
    1e-4 instead of 1e-5 differs from itself by 0.64 %: the growing whirl amplifies every
    force difference; the short film: 130 %)."""
    table, finite = rigs
    a = simulate_rig(table, speed_start=5000 * RPM, duration=0.5, output_step=1e-4)
    b = simulate_rig(finite, speed_start=5000 * RPM, duration=0.5, output_step=1e-4)
    assert a.status == b.status == 0 and a.method == "numba" and b.method == "python"
    assert a.dataset.attrs["film_table_fallbacks"] == 0
    assert a.dataset.attrs["film_tables"].split() == [
        sup.bearing.table_film.table.digest for sup in table.system.bearings]
    c = 90e-6
    pa, pb = a.dataset["journal_position"].values, b.dataset["journal_position"].values
    assert pa.shape == pb.shape
    assert np.abs(pa - pb).max() <= 1e-2 * c


@pytest.mark.slow
def test_runup_onset_matches_the_direct_film(rigs):
    """A k-1 run-up 4000 -> 4900 rpm in 0.96 s (seed 1; the linear threshold is 4325 rpm):
    the detected onset with the table is within 1 % of the direct finite-film run-up's, same
    classification (whirl). Slow: the direct film costs ~80 s of CPU per simulated second.
    (Measured on 4000 -> 5400 rpm in 1.5 s: both 4525 rpm.)"""
    table, finite = rigs
    kw = dict(speed_start=4000 * RPM, speed_stop=4900 * RPM, duration=0.96, k1=True, seed=1,
              output_step=2e-4)
    out = []
    for rig in (table, finite):
        sim = simulate_rig(rig, **kw)
        assert sim.status == 0
        summary, _ = onset_summary(sim.dataset, natural_frequency=rigid_support_frequency(rig))
        out.append(summary)
    assert out[0]["classification"] == out[1]["classification"] != "none"
    assert out[0]["onset_speed_rpm"] == pytest.approx(out[1]["onset_speed_rpm"], rel=1e-2)


def test_cli_bearing_model_table_serves_every_analysis(thresholds, capsys):
    """``uqrotor rotor RIG --analysis stability --bearing-model table``: the override reaches
    the linear analyses too (threshold 4331 rpm with the table, 4325 with the direct film).
    The CLI's threshold is the table rig's to round-off and not the direct film's (the rig
    file's own model): within 0.5 % of the direct film alone would pass with the option
    ignored."""
    import json

    from uqrotor.cli.main import main

    st, sf = thresholds
    rc = main(["rotor", RIG, "--analysis", "stability", "--bearing-model", "table", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert rc == 0
    assert data["threshold_speed_rpm"] == pytest.approx(st.threshold_speed_rpm, rel=1e-9)
    gap = abs(st.threshold_speed_rpm - sf.threshold_speed_rpm)
    assert gap > 5e-4 * sf.threshold_speed_rpm  # measured 0.14 %: distinguishable
    assert abs(data["threshold_speed_rpm"] - sf.threshold_speed_rpm) > 0.5 * gap
