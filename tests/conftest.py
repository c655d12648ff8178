"""Session fixtures shared across test folders."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def bundled_film_table(tmp_path_factory):
    """The film table of the bundled paper-004 bearing (two axial grooves, L/D 0.5) on its
    default 72x17 grid with the default settings, built once per session into a tmp cache
    (about 0.5 M Reynolds solves; docs/design/film_table.md). Afterwards every
    ``JournalBearing(model="table")`` of that bearing in this process takes it from the
    in-process memo (no file under ``~/.cache``)."""
    from uqrotor.physics.bearing.film_table import film_table_for
    from uqrotor.physics.rotor.rig import load_rig
    from uqrotor.solvers.rig_runs import with_bearing_model

    rig = with_bearing_model(load_rig("data/rigs/pietkiewicz2017_jeffcott.toml"), "finite")
    b = rig.system.bearings[0].bearing
    return film_table_for(b.geometry, b.grid, n_jobs=2, progress=False,
                          cache=tmp_path_factory.mktemp("film_tables"))


#: the coarse grid of the JFO-table tests (the direct JFO run-ups they compare with cost about
#: 25 s per simulated second on it, a quarter of the default 72x17 grid's)
JFO_TEST_GRID = "36x9"


@pytest.fixture(scope="session")
def jfo_film_table(tmp_path_factory):
    """The JFO film table (``cavitation="jfo"``, :data:`JFO_SETTINGS`) of the bundled
    paper-004 bearing on the coarse :data:`JFO_TEST_GRID`, built once per session into a tmp
    cache (about 2.8 M JFO solves, 40-60 s on 2 workers); every table bearing of that
    geometry, grid and cavitation model in this process then takes it from the memo."""
    from uqrotor.physics.bearing.film_table import film_table_for
    from uqrotor.physics.bearing.grid import parse_grid
    from uqrotor.physics.rotor.rig import load_rig
    from uqrotor.solvers.rig_runs import with_bearing_model

    rig = with_bearing_model(load_rig("data/rigs/pietkiewicz2017_jeffcott.toml"), "finite")
    b = rig.system.bearings[0].bearing
    return film_table_for(b.geometry, parse_grid(JFO_TEST_GRID), "jfo", n_jobs=2,
                          progress=False, cache=tmp_path_factory.mktemp("jfo_film_tables"))
