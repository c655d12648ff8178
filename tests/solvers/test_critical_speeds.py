"""Critical speeds are the 1X crossings of lightly damped modes only (issue 10 sec. 5): the
damping-ratio cut-off, and agreement of each bundled rig's critical speeds with the peaks of
its unbalance response."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import argrelmax

from uqrotor.physics.rotor.rig import load_rig
from uqrotor.solvers.modal import (
    CRITICAL_DAMPING_LIMIT,
    critical_speeds,
    stability_threshold,
    unbalance_response,
)
from uqrotor.solvers.results import CampbellResult

ROOT = Path(__file__).resolve().parents[2]
RPM = math.pi / 30


def _campbell(speeds, modes):
    """CampbellResult with modes ``(zeta, w_d(speed))``."""
    lam = np.array([[complex(-z * w / math.sqrt(1 - z * z), w) for z, w in
                     ((z, f(s)) for z, f in modes)] for s in speeds])
    return CampbellResult(np.asarray(speeds, float), lam, np.full(lam.shape, "forward"),
                          lam.real.max(axis=1))


def test_heavily_damped_crossings_are_not_critical_speeds():
    """A near-critically damped film mode (zeta 0.9, w_d = (1.2 - 0.006 (speed - 100)) x speed)
    crosses 1X at 133.3 rad/s; a lightly damped bending mode (zeta 0.03, constant 300 rad/s)
    at 300 rad/s. Only the second is a critical speed (amplification factor
    1 / (2 zeta) = 0.6 < 2.5 for the first); the cut-off is adjustable."""
    s = np.linspace(100.0, 400.0, 31)
    modes = [(0.9, lambda w: (1.2 - 0.006 * (w - 100.0)) * w), (0.03, lambda w: 300.0)]
    camp = _campbell(s, modes)
    crit, zeta = critical_speeds(camp, return_damping=True)
    np.testing.assert_allclose(crit, [300.0], rtol=1e-12)
    np.testing.assert_allclose(zeta, [0.03], rtol=1e-9)
    assert CRITICAL_DAMPING_LIMIT == 0.2
    both = critical_speeds(camp, max_damping_ratio=1.0)
    assert both.size == 2 and both[0] == pytest.approx(100.0 + 0.2 / 0.006, rel=0.01)


@pytest.mark.parametrize("rig_name, low_rpm, high_rpm, n_modes, n_crit", [
    ("decastro2008_laval", 800.0, 1800.0, 6, 2),        # short bearings (the paper's model)
    ("pietkiewicz2017_jeffcott", 1800.0, 3400.0, 6, 2),  # finite two-groove bearings
    ("three_journal_bearing", 600.0, 8000.0, 4, 1),      # three short bearings
])
def test_each_critical_speed_is_an_unbalance_response_peak(rig_name, low_rpm, high_rpm,
                                                           n_modes, n_crit):
    """Each critical speed (lightly damped mode at 1X) of a bundled rig lies within 2 % of a
    local maximum of the 1X unbalance response of one of its probes (a 0.5 % speed grid).
    The two-bearing rigs split their first bending mode into a horizontal and a vertical
    one (the film is stiffer along the load): Laval 1277 / 1333 rpm (zeta 0.03 / 0.01),
    paper-004 rotor 2409 / 2651 rpm (zeta 0.15 / 0.03). The heavily damped journal modes
    (zeta 0.3-0.9) are not listed. The three-bearing rotor has 6609 rpm (zeta 0.08) among
    1X crossings of journal modes at 953 rpm (zeta 0.87, the kind the issue found at
    556/558 rpm on a rotor with inboard bearings), 4042, 5546 and 8881 rpm (zeta 0.31, 0.43,
    0.25); with n_modes = 4 its six journal modes used to push every lightly damped mode
    out of the Campbell data (no critical listed)."""
    rig = load_rig(ROOT / "data" / "rigs" / f"{rig_name}.toml")
    st = stability_threshold(rig.system, np.linspace(low_rpm, high_rpm, 12) * RPM, n_modes)
    assert st.campbell.eigenvalues.shape[1] == n_modes
    crit = st.critical_speeds_rpm
    assert crit.size == n_crit
    assert np.all(np.asarray(st.critical_damping_ratios) <= CRITICAL_DAMPING_LIMIT)
    for c in crit:
        speeds = c * np.linspace(0.9, 1.1, 41)  # 0.5 % grid
        amp = np.abs(unbalance_response(rig.system, speeds * RPM).probe_response)
        peaks = np.concatenate([speeds[argrelmax(amp[:, j])[0]] for j in range(amp.shape[1])])
        assert np.min(np.abs(peaks - c)) <= 0.02 * c, (c, peaks)
    assert st.summary()["critical_damping_ratios"] == pytest.approx(
        list(st.critical_damping_ratios))
