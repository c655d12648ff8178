"""The two bundled statically indeterminate rigs: they parse, their static equilibria converge,
and a bush offset moves load between the bearings the way statics says."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from uqrotor.physics.rotor.rig import load_rig
from uqrotor.physics.system import STANDARD_GRAVITY, RotorSystem
from uqrotor.solvers.equilibrium import solve_equilibrium
from uqrotor.solvers.modal import modal_analysis, stability_threshold

RIGS = Path(__file__).resolve().parents[2] / "data" / "rigs"


def _with_offset(system: RotorSystem, name: str, offset) -> RotorSystem:
    bearings = [dataclasses.replace(b, offset=tuple(offset)) if b.name == name else b
                for b in system.bearings]
    return dataclasses.replace(system, bearings=bearings)


def _support_reactions(system: RotorSystem, q: np.ndarray) -> np.ndarray:
    """Force of each spring support on the shaft, (n_supports, 2), N."""
    out = []
    for s in system.supports:
        j = 4 * s.node
        out.append(-s.stiffness @ (q[j:j + 2] - np.asarray(s.offset)))
    return np.array(out)


def _probed(system: RotorSystem, node: int) -> bool:
    """Two probes at ``node`` whose sensing axes are independent (x/y or +-45 deg)."""
    angles = [p.angle for p in system.probes if p.node == node]
    return any(abs(math.sin(a - b)) > 0.5 for a in angles for b in angles)


@pytest.fixture(scope="module")
def paper000():
    return load_rig(RIGS / "paper000_three_bearing.toml")


@pytest.fixture(scope="module")
def three():
    return load_rig(RIGS / "three_journal_bearing.toml")


def test_paper000_rig_matches_the_paper(paper000):
    s = paper000.system
    # paper 000 sec. 3: rotor 2 m, 11.24 kg (0.1 %: the disc thickness is rounded to 0.1 mm)
    assert s.rotor.total_mass == pytest.approx(11.24, rel=1e-3)
    z = s.rotor.node_positions
    assert z[-1] - z[0] == pytest.approx(2.0)
    (left, right), (active,) = s.supports, s.bearings
    assert z[active.node] - z[left.node] == pytest.approx(0.663)
    assert z[right.node] - z[active.node] == pytest.approx(1.037)
    g = active.bearing.geometry
    assert (g.diameter, g.length / g.diameter, g.radial_clearance) == \
        pytest.approx((0.05, 0.8, 0.3e-3))
    assert g.layout == "full" and active.bearing.model == "finite"
    assert active.offset == (0.0, 1e-3)  # the paper's a_y = 1 mm case (Figs. 8-9)
    assert paper000.assumed and "paper 000" in paper000.source
    for node in [b.node for b in s.bearings] + [sp.node for sp in s.supports] \
            + [d.node for d in s.rotor.disks]:
        assert _probed(s, node), f"node {node} lacks a probe pair"


def test_paper000_rotor_on_ball_bearings_matches_condensed_model(paper000):
    """The paper's condensed rotor has eigenvalues 10.43, 43.04, 106.38 Hz (sec. 3); our
    reading is the rotor on its two ball bearings without the oil film. The shaft diameter
    was chosen for the first (so within 1 %); the second and third are a check of the assumed
    disc position and mass: within 10 % (the paper's condensed third is itself 5 % off its
    full model)."""
    s = dataclasses.replace(paper000.system, bearings=())
    f = modal_analysis(s, 0.0, n_modes=6).natural_frequency[::2]
    assert f[0] == pytest.approx(10.43, rel=0.01)
    np.testing.assert_allclose(f[1:], [43.04, 106.38], rtol=0.1)


def test_three_journal_bearing_rig_parses(three):
    s = three.system
    assert len(s.bearings) == 3 and not s.supports
    assert [s.rotor.node_positions[b.node] for b in s.bearings] == pytest.approx([0, 0.4, 0.8])
    assert all(b.bearing.radial_clearance == 50e-6 for b in s.bearings)
    for node in [b.node for b in s.bearings] + [d.node for d in s.rotor.disks]:
        assert _probed(s, node)
    assert three.assumed


@pytest.mark.parametrize("rig_name", ["paper000", "three"])
def test_static_equilibrium_converges_and_balances_weight(rig_name, request):
    rig = request.getfixturevalue(rig_name)
    s = rig.system
    eq = solve_equilibrium(s, rig.operating_speed)
    assert eq.success and eq.residual <= 1e-4
    # vertical force balance: films + ball bearings carry the weight; the finite film's own
    # tolerance (1e-5 relative) bounds the residual, hence 1e-4
    weight = s.rotor.total_mass * STANDARD_GRAVITY
    carried = eq.bearing_force[:, 1].sum() + (_support_reactions(s, eq.displacement)[:, 1].sum()
                                              if s.supports else 0.0)
    assert carried == pytest.approx(weight, rel=1e-4)
    assert np.all(eq.eccentricity_ratio < 0.9)


def test_paper000_raised_bush_takes_load_from_ball_bearings_by_the_lever_rule(paper000):
    """Raising the middle pedestal from a_y = 0 to the paper's +1 mm loads the journal more;
    the ball bearings lose that load in the ratio statics gives for a load at the journal:
    the changes of the three reactions are a self-equilibrated set, so moments about the
    journal give dR_left * 0.663 m = dR_right * 1.037 m. The supports are linear springs,
    the shaft linear: the ratio holds to the film tolerance (1e-4 relative)."""
    s = paper000.system
    w = paper000.operating_speed
    eq1 = solve_equilibrium(s, w)
    s0 = _with_offset(s, "active", (0.0, 0.0))
    eq0 = solve_equilibrium(s0, w)
    d_active = eq1.bearing_force[0, 1] - eq0.bearing_force[0, 1]
    d_sup = _support_reactions(s, eq1.displacement)[:, 1] \
        - _support_reactions(s0, eq0.displacement)[:, 1]
    # raising the bush by 1 mm: the shaft's flexibility at the journal (two-support beam,
    # 3 E I L / (a^2 b^2) = 2.9e4 N/m for the 22.6 mm shaft) says ~29 N; the collar stiffens
    # and the film softens the path, so 15-45 N
    assert 15.0 < d_active < 45.0
    assert d_sup == pytest.approx([-d_active * 1.037 / 1.7, -d_active * 0.663 / 1.7],
                                  rel=1e-3)
    # the static centreline follows: the journal sits higher in the raised bush's frame
    j = 4 * s.bearings[0].node + 1
    assert eq1.displacement[j] > eq0.displacement[j] + 0.5e-3


def test_three_bearing_middle_offset_shifts_load_share_and_threshold(three):
    """Raising the middle bush of the three-journal-bearing rig by 100 um loads it and
    unloads the outer two; lowering it does the reverse. Statics of a uniform two-span beam:
    with the outer bearings fixed, forcing the middle support up by d takes
    48 E I d / L^3 (L = 0.8 m; Euler-Bernoulli, shear only softens it), an upper bound since
    the films' compliance is in series with the shaft's; the films are several times stiffer
    than the shaft (~1e6 vs 1.5e5 N/m), so at least half of it. Symmetry: the outer bearings
    share the change equally (force balance: -1/2 each). The lightly loaded bearings then
    whirl first: the threshold drops by more than 5 % either way (9407 -> 7088 / 8688 rpm).
    """
    s = three.system
    w = three.operating_speed
    d = 100e-6
    ei = 2.1e11 * math.pi * 0.02**4 / 64
    bound = 48 * ei * d / 0.8**3
    eq0 = solve_equilibrium(s, w)
    speeds = np.linspace(*three.speed_range, three.n_speeds)
    thr0 = stability_threshold(s, speeds).threshold_speed
    for sign in (+1.0, -1.0):
        sd = _with_offset(s, "bearing2", (0.0, sign * d))
        eq = solve_equilibrium(sd, w)
        df = eq.bearing_force[:, 1] - eq0.bearing_force[:, 1]
        assert 0.5 * bound < sign * df[1] <= bound
        # force balance to the Newton tolerance: 10 x the bearing tolerance 1e-5 relative to
        # the 59 N weight, i.e. 6e-3 N
        np.testing.assert_allclose(df[[0, 2]], -df[1] / 2, atol=6e-3)
        # static centreline: the middle journal moves with its bush
        j = 4 * s.bearings[1].node + 1
        assert sign * (eq.displacement[j] - eq0.displacement[j]) > 0.5 * d
        thr = stability_threshold(sd, speeds).threshold_speed
        assert thr < 0.95 * thr0
