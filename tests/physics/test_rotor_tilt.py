"""Journal tilt in the rotor: the shaft slope at a bearing node (and a tilted bush) enters the
film, its moment acts on the rotation DOFs (static equilibrium, linear analyses, transients).

Cost: about 25 s (finite-length films of the paper-004 rig; the tilt-free references of the
four bundled rigs)."""

from __future__ import annotations

import copy
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

from uqrotor.errors import ConfigError, InvalidInputError
from uqrotor.physics.loads import SpeedProfile
from uqrotor.physics.rotor.rig import load_rig, parse_rig
from uqrotor.physics.rotor.supports import BearingSupport
from uqrotor.physics.system import FILM_FROM_ROTOR, STANDARD_GRAVITY, film_tilt
from uqrotor.solvers.equilibrium import solve_equilibrium
from uqrotor.solvers.modal import (
    campbell_diagram,
    linearized_matrices,
    stability_threshold,
    unbalance_response,
)
from uqrotor.solvers.rig_runs import default_time_step
from uqrotor.solvers.transient import TransientModel, simulate_transient

RIGS = Path(__file__).resolve().parents[2] / "data" / "rigs"
JEFFCOTT = RIGS / "pietkiewicz2017_jeffcott.toml"
RPM = math.pi / 30


def _doc(path=JEFFCOTT) -> dict:
    return tomllib.loads(path.read_text())


def _jeffcott(tilts=None, film_moment=True, **bearing_keys):
    """The paper-004 rig with moment-coupled films and bush tilts (dy/dz per bearing)."""
    d = _doc()
    for i, b in enumerate(d["bearings"]):
        b["film_moment"] = film_moment
        b.update(bearing_keys)
        if tilts is not None:
            b["tilt"] = [0.0, tilts[i]]
    return parse_rig(d)


# --------------------------------------------------------------------------------------
# the one mapping of shaft rotations onto the film's tilt
# --------------------------------------------------------------------------------------
def test_shaft_rotations_map_onto_film_slopes():
    """A rigid rotation of the FE rotor is in the null space of its stiffness matrix, which
    fixes the sign convention of the element matrices (rot_x = -dy/dz, rot_y = +dx/dz, not an
    assumption of this test); the film must read that rotation as tilt = (dx/dz, dy/dz)."""
    rig = _jeffcott()
    s = rig.system
    z = s.rotor.node_positions
    k = s.stiffness_matrix()
    slope = 1e-4
    for axis, expect in (("x", (slope, 0.0)), ("y", (0.0, slope))):
        q = np.zeros(s.n_dof)
        if axis == "x":  # x = slope z: rot_y = +slope
            q[0::4], q[3::4] = slope * z, slope
        else:  # y = slope z: rot_x = -slope
            q[1::4], q[2::4] = slope * z, -slope
        assert np.abs(k @ q).max() < 1e-9 * np.abs(k).max() * slope
        tilt, _ = s.bearing_relative_tilt(q)
        np.testing.assert_allclose(tilt, [expect, expect], rtol=1e-12, atol=0.0)
        j = 4 * s.bearings[1].node
        assert film_tilt(q[j + 2], q[j + 3]) == pytest.approx(expect, rel=1e-12)
    # virtual work: the generalised film forces Q = (Fx, Fy, My, -Mx) on the film coordinates
    # equal (Fx, Fy, Mx, My) on the rotor's (x, y, rot_x, rot_y)
    fx, fy, mx, my = 3.0, -5.0, 0.7, -1.1
    q_gen = np.array([fx, fy, my, -mx])
    np.testing.assert_array_equal(FILM_FROM_ROTOR.T @ q_gen, [fx, fy, mx, my])
    f = s.scatter_bearing_forces(np.array([[fx, fy, mx, my], [0.0, 0.0, 0.0, 0.0]]))
    np.testing.assert_array_equal(f[:4], [fx, fy, mx, my])


# --------------------------------------------------------------------------------------
# tilt-free rigs: today's answers
# --------------------------------------------------------------------------------------
#: computed with the code before journal tilt (commit 17580ba): threshold on a 12-point grid
#: of the rig's speed range (rad/s), |probe response| of the first two probes and the
#: Campbell eigenvalues (2 modes) at grid points 2, 6, 10. The tilt-free path calls the same
#: film functions in the same order, so the numbers agree to the last bit (checked: 0.0
#: difference); 1e-12 allows a BLAS with another summation order. A change of the film
#: solver itself (not of the rotor coupling) would need new numbers.
TODAY = {
    "decastro2008_laval": {
        "threshold": 268.42614424519024,
        "probe_abs": [[8.107863570840837e-07, 5.120127737055578e-07],
                      [1.105955028896087e-06, 8.211146223645978e-07],
                      [7.426471125501088e-07, 6.092395131334431e-07]],
        "eig": [[-79.97634032925436, 67.37284045715064], [-82.7514317339799, 70.51615925912297],
                [-1.1628422733738972, 133.3667005957485],
                [-127.53592427551897, 134.60416361939215],
                [1.2321338708969591, 134.6645127326728],
                [-2.0883732319064094, 139.16280789820905]]},
    "pietkiewicz2017_jeffcott": {
        "threshold": 452.9442128022807,
        "probe_abs": [[1.9074046114836437e-05, 1.9338940445955774e-05],
                      [3.2905454421290714e-05, 3.241281897726556e-05],
                      [2.417395490168568e-05, 2.4034450852124264e-05]],
        "eig": [[-82.94835263470807, 102.10318500475184],
                [-82.35132607900637, 112.10588273037513],
                [-109.47488974559886, 227.23666222206126],
                [-4.43158108845288, 230.34984708567757],
                [16.9603893216658, 246.32271191427563],
                [-10.052405985896762, 277.10123962381186]]},
    "three_journal_bearing": {
        "threshold": 985.1406065638531,
        "probe_abs": [[2.342517496386194e-06, 1.765514584770963e-06],
                      [1.0709353871988006e-05, 1.1087917405747922e-05],
                      [6.56908257097569e-06, 7.182286652279478e-06]],
        "eig": [[-212.49125022510455, 193.49633536238585],
                [-167.86273859414962, 194.62314740870306],
                [-350.03667171412104, 453.42876772522266],
                [-70.62636837303793, 477.0446011502085],
                [24.7645162874854, 524.7434207251669], [22.6110272613533, 534.7300729004787]]},
    "paper000_three_bearing": {
        "probe_abs": [[2.820626033220257e-06, 1.5945798633215585e-06],
                      [1.3766660497860498e-05, 9.294031530016217e-06],
                      [5.935341953583827e-06, 4.7998270017346395e-06]],
        "eig": [[-110247.3965682094, 9.761767278639315], [-84.29838736070475, 60.688751575710846],
                [-102589.97698244716, 2.4383464536513486],
                [-110250.37623222999, 23.808545908703472],
                [-102591.99774394126, 8.387862829267997],
                [-110250.79519665067, 37.23301449090647]]},
}


@pytest.mark.parametrize("name", sorted(TODAY))
def test_tilt_free_rigs_give_todays_answers(name):
    rig = load_rig(RIGS / f"{name}.toml")
    s = rig.system
    assert not any(s.bearing_moment_coupled())  # default "auto": none is tilted or L/D >= 1
    ref = TODAY[name]
    speeds = np.linspace(*rig.speed_range, 12)
    if "threshold" in ref:
        st = stability_threshold(s, speeds, n_modes=4)
        assert st.threshold_speed == pytest.approx(ref["threshold"], rel=1e-12)
    sub = speeds[[2, 6, 10]]
    ur = unbalance_response(s, sub)
    np.testing.assert_allclose(np.abs(ur.probe_response)[:, :2], ref["probe_abs"], rtol=1e-12)
    eig = campbell_diagram(s, sub, n_modes=2).eigenvalues.ravel()
    np.testing.assert_allclose(np.column_stack((eig.real, eig.imag)), ref["eig"], rtol=1e-12)


# --------------------------------------------------------------------------------------
# moment coefficients in the rotor against differences of the film
# --------------------------------------------------------------------------------------
def test_rotor_moment_coefficients_match_differences_of_the_film():
    """At the equilibrium of the rig with a tilted bush, the global bearing stiffness and
    damping on the journal's (x, y, rot_x, rot_y) (4x4 film coefficients mapped by
    FILM_FROM_ROTOR) agree with central differences of the global film force-and-moment
    vector. Films at tolerance 1e-10, step 1e-4 of c, of c/(L/2) and of those times the
    speed: solver error / step ~1e-6, truncation ~1e-8 (measured 1.2e-7 for the stiffness;
    a step of 1e-3 can straddle a change of the discrete cavitated set, a kink of the force:
    1.7e-2 measured at a 0.7 mrad tilt). Asserted: 1e-4 of each row's largest term."""
    rig = _jeffcott(tilts=(1.5e-3, 0.0), tolerance=1e-10)
    s = rig.system
    w = 3000 * RPM
    eq = solve_equilibrium(s, w)
    q0 = eq.displacement
    kb, cb = s.bearing_matrices(q0, w)
    c = s.bearings[0].bearing.radial_clearance
    half = 0.5 * s.bearings[0].bearing.geometry.length
    dofs = [0, 1, 2, 3]
    steps = np.array([c, c, c / half, c / half]) * 1e-4
    k_fd = np.zeros((4, 4))
    c_fd = np.zeros((4, 4))
    zero = np.zeros(s.n_dof)
    for col, (j, h) in enumerate(zip(dofs, steps)):
        e = np.zeros(s.n_dof)
        e[j] = h
        fp = s.bearing_force_vector(q0 + e, zero, w)[dofs]
        fm = s.bearing_force_vector(q0 - e, zero, w)[dofs]
        k_fd[:, col] = -(fp - fm) / (2 * h)
        ev = e * w
        fp = s.bearing_force_vector(q0, ev, w)[dofs]
        fm = s.bearing_force_vector(q0, -ev, w)[dofs]
        c_fd[:, col] = -(fp - fm) / (2 * h * w)
    for exact, fd in ((kb[np.ix_(dofs, dofs)], k_fd), (cb[np.ix_(dofs, dofs)], c_fd)):
        scale = np.abs(exact).max(axis=1, keepdims=True)
        assert np.max(np.abs(exact - fd) / scale) < 1e-4
    # the moment rows are real: tilt stiffness about 1e-2..1 of K_xx L^2 (the film's
    # translational stiffness spread over its length) and restoring
    kxx = eq.stiffness[0, 1, 1]
    assert kb[2, 2] > 1e-3 * kxx * (2 * half) ** 2 and kb[3, 3] > 0


# --------------------------------------------------------------------------------------
# static equilibrium with a tilted bush
# --------------------------------------------------------------------------------------
def test_tilted_bush_equilibrium_balances_forces_and_moments():
    """The free rotor on its two films: the film forces carry the weight, and the moments
    about the x axis through z = 0 of the film forces (-z Fy), the film moments Mx and the
    weight cancel (the rigid rotation y = z, rot_x = -1 is in the null space of the shaft
    stiffness, so this is the static residual projected on it). The film moment of the
    tilted bush is not negligible (> 1 % of W L / 2), it is restoring (the generalised
    moment (My, -Mx) does negative work on the film tilt), and the transient model's
    equilibrium is the same point."""
    tilt = 1.5e-3
    aligned = solve_equilibrium(_jeffcott().system, 3000 * RPM)
    rig = _jeffcott(tilts=(tilt, 0.0))
    s = rig.system
    eq = solve_equilibrium(s, 3000 * RPM)
    assert eq.success
    weight = s.rotor.total_mass * STANDARD_GRAVITY
    f = eq.bearing_force
    m = eq.bearing_moment
    z = s.rotor.node_positions[[b.node for b in s.bearings]]
    assert f[:, 1].sum() == pytest.approx(weight, rel=1e-4)
    assert abs(f[:, 0].sum()) < 1e-4 * weight
    g = s.gravity_force()
    q_rot = np.zeros(s.n_dof)
    q_rot[1::4][: s.rotor.n_nodes] = s.rotor.node_positions
    q_rot[2::4][: s.rotor.n_nodes] = -1.0
    moment_x = -(z * f[:, 1]).sum() + m[:, 0].sum() - q_rot @ g
    span = z[1] - z[0]
    assert abs(moment_x) < 1e-4 * weight * span
    assert abs(m[0, 0]) > 1e-2 * weight * 0.5 * s.bearings[0].bearing.geometry.length
    # restoring: (My, -Mx) . (tilt_x, tilt_y) < 0, mostly along the tilt
    q_t = np.array([m[0, 1], -m[0, 0]])
    t_rel = eq.journal_tilt[0]
    assert q_t @ t_rel < -0.5 * np.hypot(*q_t) * np.hypot(*t_rel)
    # the film sees the bush tilt plus the shaft's own sag slope at the journal
    assert t_rel[1] == pytest.approx(aligned.journal_tilt[0, 1] - tilt, rel=1e-2)
    assert eq.edge_eccentricity_ratio[0] > eq.eccentricity_ratio[0]
    ds = eq.to_dataset()
    assert ds["bearing_moment"].attrs["units"] == "N m"
    assert ds["journal_tilt"].attrs["units"] == "rad"
    st = TransientModel.from_system(s).static_equilibrium(3000 * RPM)
    np.testing.assert_allclose(st.displacement, eq.displacement, atol=1e-4 * 90e-6)


# --------------------------------------------------------------------------------------
# threshold: direction
# --------------------------------------------------------------------------------------
def test_tilted_bushes_raise_the_threshold():
    """Both bushes tilted by 2 mrad (edge shift 0.56 c), the rotor symmetric (crossed
    tilts). Direction: the tilted film carries the load near the end where the journal
    comes closest to the bush; there the local eccentricity is large (edge 0.78 against
    0.37 aligned) and a plain bearing at a larger eccentricity is stiffer, more direct and
    less cross-coupled (Lund's criterion: the whirl ratio falls and the threshold rises with
    eps). The mid-plane eccentricity falls (0.30 against 0.33), which alone would lower the
    threshold, but the edge governs: the threshold rises. Measured 4328 -> 4542 rpm (+5 %);
    asserted > +2 %. Aligned reference with the moment coupled too, so the difference is
    the tilt alone."""
    speeds = np.linspace(3000, 6000, 7) * RPM
    aligned = stability_threshold(_jeffcott().system, speeds).threshold_speed
    tilted_rig = _jeffcott(tilts=(2e-3, -2e-3))
    tilted = stability_threshold(tilted_rig.system, speeds).threshold_speed
    assert tilted > 1.02 * aligned
    eq = solve_equilibrium(tilted_rig.system, 3000 * RPM)
    assert np.all(eq.edge_eccentricity_ratio > 0.7)


def test_moment_coupling_is_used_by_the_linear_matrices():
    """With the moment coupled the rotation DOFs of the journals get film stiffness (zero
    without); in (x, y) the direct film stiffness stays (1e-3), the cross-coupled terms move
    by a few % (measured 3.6 %): the coupled film sees the 0.28 mrad sag slope of the shaft
    at the journal, which the force-only film ignores."""
    s0 = _jeffcott(film_moment=False).system
    s1 = _jeffcott().system
    w = 3000 * RPM
    _, _, k0 = linearized_matrices(s0, w)
    _, _, k1 = linearized_matrices(s1, w)
    assert k1[2, 2] > k0[2, 2] and k1[3, 3] > k0[3, 3]
    np.testing.assert_allclose(np.diag(k1[:2, :2]), np.diag(k0[:2, :2]), rtol=1e-3)
    np.testing.assert_allclose(k1[:2, :2], k0[:2, :2], rtol=5e-2)
    assert not np.allclose(k1[:2, :2], k0[:2, :2], rtol=1e-3)


# --------------------------------------------------------------------------------------
# transient
# --------------------------------------------------------------------------------------
def test_transient_holds_the_tilted_equilibrium():
    """Started at the static equilibrium of the tilted-bush rig (solved by the rotor
    system's Newton, :func:`solve_equilibrium`) without unbalance, the Python RK4 path (film
    force and moment at every stage, through BearingAttachment) stays there: the moment
    enters the transient as in the statics (a missing or wrong-signed moment leaves a 4 N m
    imbalance at the journal that starts a tilt motion at once: checked by flipping it)."""
    d = _doc()
    d.pop("unbalances")
    for b in d["bearings"]:
        b["film_moment"] = True
    d["bearings"][0]["tilt"] = [0.0, 1.5e-3]
    rig = parse_rig(d)
    model = TransientModel.from_system(rig.system)
    assert model.moment_coupled and model.bearings[0].rot_dof_x == 2
    w = 3000 * RPM
    dt = default_time_step(model, w)
    q0 = solve_equilibrium(rig.system, w).displacement
    res = simulate_transient(model, SpeedProfile.constant(w), 200 * dt, dt, save_every=20,
                             initial_state=(q0, np.zeros_like(q0)))
    assert res.status == 0 and res.method == "python"
    drift = np.abs(res.displacement - res.displacement[0]).max()
    assert drift < 1e-3 * 90e-6
    # rotations at the tilted journal are held by the film moment
    assert abs(res.displacement[-1, 2] - res.displacement[0, 2]) < 1e-6


# --------------------------------------------------------------------------------------
# rig keys
# --------------------------------------------------------------------------------------
def test_rig_keys_tilt_and_film_moment():
    d = _doc()
    rig = parse_rig(copy.deepcopy(d))
    assert rig.system.bearing_moment_coupled() == [False, False]  # auto, L/D 0.5
    long = copy.deepcopy(d)
    for b in long["bearings"]:
        b["length"] = 0.1  # L/D 1: a long journal couples its moment by default
    assert parse_rig(long).system.bearing_moment_coupled() == [True, True]
    tilted = copy.deepcopy(d)
    tilted["bearings"][1]["tilt"] = [1e-4, 0.0]
    s = parse_rig(tilted).system
    assert s.bearing_moment_coupled() == [False, True]
    np.testing.assert_array_equal(s.bearing_tilts(), [[0.0, 0.0], [1e-4, 0.0]])
    for mutate, key, text in [
        (lambda b: b.update(tilt=[1e-4, 0.0], film_moment=False), "bearings[0].film_moment",
         "must be true or \"auto\" for a tilted bush"),
        (lambda b: b.update(tilt=[1e-4, 0.0], model="short"), "bearings[0].tilt",
         "needs model = \"finite\""),
        (lambda b: b.update(film_moment=True, model="short"), "bearings[0].film_moment",
         "carries no moment"),
        (lambda b: b.update(film_moment="yes"), "bearings[0].film_moment",
         "must be true, false or \"auto\""),
        (lambda b: b.update(tilt=[1e-4]), "bearings[0].tilt", "must be a pair"),
    ]:
        bad = copy.deepcopy(d)
        mutate(bad["bearings"][0])
        with pytest.raises(ConfigError, match=re.escape(text)) as err:
            parse_rig(bad)
        assert err.value.key == key
    with pytest.raises(InvalidInputError, match="tilt must be"):
        BearingSupport("b", 0, rig.system.bearings[0].bearing, tilt=(1e-4, 0.0))
