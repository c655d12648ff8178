"""Response plots draw what the analysis functions compute (Agg backend, no display)."""

from __future__ import annotations

import math

import matplotlib
import numpy as np
import pytest

from uqrotor.errors import InvalidInputError
from uqrotor.physics.loads import SpeedProfile, Unbalance
from uqrotor.plotting.response import (
    plot_orbit,
    plot_orbit_size,
    plot_order_track,
    plot_spectrum,
    plot_time_history,
    plot_waterfall,
)
from uqrotor.solvers.transient import ShortBearing, rigid_rotor, simulate_transient

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def dataset():
    bearing = ShortBearing(0.025, 0.02, 50e-6, 0.02)
    model = rigid_rotor(171.66, bearing).with_loads(
        unbalances=[Unbalance(1e-3, 0.05, 0.0, 0, 1), Unbalance(1e-3, 0.05, 0.0, 2, 3)])
    res = simulate_transient(model, SpeedProfile.from_duration(400.0, 800.0, 1.0), 1.0, 2e-5,
                             save_every=5)
    return res.to_dataset()


def test_orbit_and_history_plot_the_journal_in_micrometres(dataset):
    import matplotlib.pyplot as plt

    ax = plot_orbit(dataset, "bearing_1", time_range=(0.9, 1.0), clearance=50e-6)
    x = dataset["journal_position"].sel(bearing="bearing_1", direction="x",
                                        time=slice(0.9, 1.0)).values
    np.testing.assert_allclose(ax.lines[0].get_xdata(), x * 1e6)
    assert max(ax.lines[1].get_xdata()) == pytest.approx(50.0)  # clearance circle
    ax2 = plot_time_history(dataset, "journal_2")
    assert len(ax2.lines) == 2
    plt.close("all")


def test_spectrum_waterfall_and_order_track(dataset):
    import matplotlib.pyplot as plt

    ax = plot_spectrum(dataset, "bearing_1", time_range=(0.5, 1.0), max_frequency=300.0)
    assert ax.get_xlim()[1] == 300.0
    ax = plot_waterfall(dataset, "bearing_1", window_duration=0.1, max_frequency=300.0)
    assert ax.get_ylabel() == "speed (rpm)"
    plot_waterfall(dataset, "bearing_1", window_duration=0.1, kind="cascade")
    a_amp, a_ph = plot_order_track(dataset, "bearing_1", window_duration=0.1)
    rpm = a_amp.lines[0].get_xdata()
    # speeds 400 -> 800 rad/s: window means within the ramp
    assert rpm.min() > 400 * 30 / math.pi and rpm.max() < 800 * 30 / math.pi
    assert np.all(a_amp.lines[0].get_ydata() > 0.0)
    assert np.all((a_ph.lines[0].get_ydata() >= 0.0) & (a_ph.lines[0].get_ydata() < 360.0))
    plt.close("all")


def test_orbit_size_plot(dataset):
    import matplotlib.pyplot as plt

    from uqrotor.analysis.orbits import track_orbit_size

    ax = plot_orbit_size(dataset, "bearing_1", window_duration=0.1)
    jp = dataset["journal_position"].sel(bearing="bearing_1")
    tr = track_orbit_size(dataset["time"].values, jp.sel(direction="x").values,
                          jp.sel(direction="y").values, dataset["speed"].values,
                          window_duration=0.1)
    np.testing.assert_allclose(ax.lines[0].get_ydata(), tr.size * 1e6)
    plt.close("all")


def test_unknown_location_is_reported(dataset):
    with pytest.raises(InvalidInputError, match="location must be one of"):
        plot_orbit(dataset, "disk")
