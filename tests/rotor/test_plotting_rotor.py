"""Rotor plots draw what the datasets hold."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from uqrotor.errors import InvalidInputError  # noqa: E402
from uqrotor.physics.rotor.rig import load_rig  # noqa: E402
from uqrotor.plotting.rotor import (  # noqa: E402
    plot_campbell,
    plot_mode_shapes,
    plot_unbalance_response,
)
from uqrotor.solvers.modal import (  # noqa: E402
    modal_analysis,
    stability_threshold,
    unbalance_response,
)

RIG = Path(__file__).resolve().parents[2] / "data" / "rigs" / "decastro2008_laval.toml"


@pytest.fixture(scope="module")
def rig():
    return load_rig(RIG)


def test_campbell_and_modes(rig):
    speeds = np.linspace(*rig.speed_range, 6)
    ds = stability_threshold(rig.system, speeds, n_modes=3).to_dataset()
    ax = plot_campbell(ds)
    # 3 modes x (forward, backward) + 1X line (+ unstable marks, threshold)
    assert len(ax.lines) >= 7
    np.testing.assert_allclose(ax.lines[0].get_xdata(), ds["speed_rpm"].values)
    m = modal_analysis(rig.system, rig.operating_speed, 3)
    ax2 = plot_mode_shapes(m.to_dataset(rig.system.rotor.node_positions))
    assert len(ax2.lines) == 4  # 3 shapes + zero line
    np.testing.assert_allclose(ax2.lines[0].get_xdata(), rig.system.rotor.node_positions)
    plt.close("all")


def test_unbalance_plot(rig):
    ds = unbalance_response(rig.system, np.linspace(*rig.speed_range, 5)).to_dataset()
    fig, (a1, a2) = plt.subplots(2)
    plot_unbalance_response(ds, a1, phase_ax=a2)
    assert len(a1.lines) == len(rig.system.probes)
    np.testing.assert_allclose(a1.lines[0].get_ydata(),
                               ds["probe_amplitude"].isel(probe=0).values * 1e6)
    with pytest.raises(InvalidInputError, match="must be a 'modal' dataset"):
        plot_campbell(ds)
    plt.close("all")
