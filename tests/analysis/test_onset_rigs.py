"""Onset detection on simulated run-ups of the bundled rigs (issue 10 sec. 1 and 2): the free
vibration after a critical is not whip, the Laval rig's whip starts at or above its linear
threshold, and the growth seeded by the stated perturbation is the linear growth rate."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from uqrotor.physics.rotor.rig import load_rig, parse_rig
from uqrotor.solvers.modal import modal_analysis
from uqrotor.solvers.rig_runs import (
    PERTURBATION_LEVEL,
    linear_threshold,
    onset_summary,
    rigid_support_frequency,
    simulate_rig,
)

ROOT = Path(__file__).resolve().parents[2]
LAVAL = ROOT / "data" / "rigs" / "decastro2008_laval.toml"
JEFFCOTT = ROOT / "data" / "rigs" / "pietkiewicz2017_jeffcott.toml"
RPM = math.pi / 30
# paper 002 rig, short bearings: HHT at 5e-5 s (the Rayleigh beta K term limits RK4 to
# ~2e-6 s here; tests/cli/test_rotor_cli.py uses the same step for its run-down)
HHT = {"integrator": "hht", "time_step": 5e-5}


@pytest.fixture(scope="module")
def laval():
    return load_rig(LAVAL)


def test_laval_run_up_through_its_critical_below_the_threshold_has_no_onset(laval):
    """800 -> 2200 rpm in 2 s through the first critical (1277-1333 rpm); the linear
    threshold is 2563 rpm, so the rig is stable over the whole run. The free vibration left
    by the critical passage (22 Hz, 0.8X just above it) decays: no onset. The detector of
    before issue 10 reported whip at 1500 rpm here."""
    out = simulate_rig(laval, speed_start=800 * RPM, speed_stop=2200 * RPM, duration=2.0,
                       **HHT)
    assert out.status == 0
    st = linear_threshold(laval, np.linspace(800, 2200, 8) * RPM)
    assert st is not None and math.isnan(st.threshold_speed)  # stable over the run
    summary, o = onset_summary(out.dataset, "bearing1",
                               natural_frequency=rigid_support_frequency(laval))
    assert summary["classification"] == "none" and math.isnan(summary["onset_speed_rpm"])
    # the free vibration is there and seen above the 1X level just after the critical, at a
    # frequency that is neither whirl nor (below 2 f_n) whip, and it decays
    after = (o.speed / RPM > 1400) & (o.speed / RPM < 1700)
    seen = after & (o.subsynchronous_amplitude > o.threshold)
    assert seen.any() and np.all(o.subsynchronous_ratio[seen] > 0.7)
    assert not np.any(o.unstable)


def test_laval_run_up_reports_whip_at_or_above_its_linear_threshold(laval):
    """1000 -> 3300 rpm in 3 s (80 rad/s^2): whip locked near the 22.3 Hz natural frequency,
    detected at or above the 2563 rpm linear threshold (measured +4 %; the sub-synchronous
    amplitude must first grow past half the 1X amplitude) and below 1.1 x threshold. The
    growth rate at the onset is the fitted slope over three windows; the linear growth rate
    Re(lambda) rises along the ramp, so it is compared with Re(lambda) at the middle window
    (measured 4 %; 25 % allows for the perturbation's stationary part and the amplitude
    estimator)."""
    out = simulate_rig(laval, speed_start=1000 * RPM, speed_stop=3300 * RPM, duration=3.0,
                       **HHT)
    assert out.status == 0
    assert out.protocol["perturbation_level"] == PERTURBATION_LEVEL
    st = linear_threshold(laval, np.linspace(2000, 3300, 6) * RPM)
    thr = st.threshold_speed_rpm
    assert thr == pytest.approx(2563, rel=0.01)
    fn = rigid_support_frequency(laval)
    summary, o = onset_summary(out.dataset, "bearing1", natural_frequency=fn)
    assert summary["classification"] == "whip"
    assert thr <= summary["onset_speed_rpm"] <= 1.1 * thr
    i = int(np.argmin(np.abs(o.time - o.onset_time)))
    assert o.subsynchronous_frequency[i] == pytest.approx(fn, rel=0.1)
    sigma = modal_analysis(laval.system, o.speed[i + 1], 4).max_real_part
    assert sigma > 0
    assert summary["onset_growth_rate_1_s"] == pytest.approx(sigma, rel=0.25)


def test_perturbation_seeds_growth_at_the_linear_growth_rate():
    """Paper-004 rig, short bearings, no unbalance, constant 5000 rpm (linear threshold
    4490 rpm): started at the exact equilibrium, only the seeding perturbation excites the
    whirl mode, which then grows at Re(lambda) = 6.43 1/s of the linearised system. Over the
    linear phase (amplitude 0.1-10 um, 1e-3 to 0.1 of the clearance) the windowed growth rate
    must match it within 5 % (measured 1-3 %: the perturbation's stationary response and the
    estimator's scatter). Without the perturbation only the residual of the equilibrium solve
    seeds the mode: the same growth, from a level orders of magnitude lower."""
    data = tomllib.loads(JEFFCOTT.read_text())
    data.pop("unbalances")
    for b in data["bearings"]:
        b["model"] = "short"
    rig = parse_rig(data)
    speed = 5000 * RPM
    sigma = modal_analysis(rig.system, speed, 4).max_real_part
    assert sigma == pytest.approx(6.43, rel=0.01)
    fn = rigid_support_frequency(rig)
    seeded = simulate_rig(rig, speed_start=speed, duration=1.2)
    assert seeded.dataset.attrs["perturbation_level"] == PERTURBATION_LEVEL
    assert seeded.dataset.attrs["perturbation_rms_force_N"] == pytest.approx(
        PERTURBATION_LEVEL * 280 * 9.80665 / 2, rel=0.01)  # the 280 kg rotor, 2 bearings
    summary, o = onset_summary(seeded.dataset, "bearing1", natural_frequency=fn)
    assert summary["classification"] == "whirl"
    linear = o.unstable & (o.subsynchronous_amplitude > 1e-7) & (
        o.subsynchronous_amplitude < 1e-5)
    assert linear.sum() >= 4
    assert np.median(o.growth_rate[linear]) == pytest.approx(sigma, rel=0.05)
    bare = simulate_rig(rig, speed_start=speed, duration=1.2, perturbation=0.0)
    assert "perturbation_rms_force_N" not in bare.dataset.attrs
    _, ob = onset_summary(bare.dataset, "bearing1", natural_frequency=fn)
    assert np.all(ob.subsynchronous_amplitude[-3:] < 1e-3 * o.subsynchronous_amplitude[-3:])
