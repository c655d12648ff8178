"""The forward model of the run-level evidence (RigEvidenceModel).

The fast path (films by scaling, condensed equilibrium, reduced eigenproblem) is checked
against the ``"full"`` reference path (the extended rig TOML parsed and run through the
project's own solvers) and against the project's ``unbalance_response`` /
``stability_threshold`` on the nominal rig; physics checks: the bow's slow roll, the housing
probe relative to its pedestal, a misaligned bearing of a statically indeterminate rig,
the thermal cause against the thermal ``JournalBearing`` (effective-temperature model).
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from uqrotor.diagnosis.evidence import RigEvidenceModel
from uqrotor.errors import InvalidInputError
from uqrotor.physics.rotor.rig import parse_rig
from uqrotor.solvers.modal import stability_threshold, unbalance_response

ROOT = Path(__file__).resolve().parents[2]
LAVAL = ROOT / "data/rigs/decastro2008_laval.toml"
JEFFCOTT = ROOT / "data/rigs/pietkiewicz2017_jeffcott.toml"
RPM = 2 * math.pi / 60


def make_run(speeds_rpm, probes, added=(), name="run"):
    """Stand-in for a measurement/2 run (only what the forward model reads: speeds, probe
    coordinates, added unbalances); the diagnosis loader builds the real ones."""
    s = np.asarray(speeds_rpm, float) * RPM
    ds = xr.Dataset(coords={
        "speed": s, "probe": [p[0] for p in probes],
        "probe_position": ("probe", [p[1] for p in probes]),
        "probe_angle": ("probe", [math.radians(p[2]) for p in probes]),
        "probe_housing": ("probe", [p[3] for p in probes])})
    ds["amp_1x"] = (("speed", "probe"), np.zeros((s.size, len(probes))))
    ds.attrs.update(added_unbalances=json.dumps(list(added)), run=name)
    return ds


LAVAL_PROBES = [("bearing1_x", 0.0, 0.0, "bearing1"), ("bearing1_y", 0.0, 90.0, "bearing1"),
                ("disk_x", 0.29, 0.0, ""), ("disk_y", 0.29, 90.0, ""),
                ("mid_45", 0.2, 45.0, "")]  # between nodes, +45 deg


def _doc(path):
    return tomllib.loads(path.read_text())


@pytest.fixture(scope="module")
def laval_runs():
    s = np.linspace(400.0, 3000.0, 14)
    trial = [{"mass_radius": 1e-5, "angle_deg": 90.0, "position": 0.29},
             {"mass_radius": 4e-6, "angle_deg": 0.0, "position": 0.145}]
    return [make_run(s, LAVAL_PROBES, name="reference"),
            make_run(s[::2], LAVAL_PROBES[:4], trial, name="trial")]


def _flat(pred, key):
    return np.concatenate([np.ravel(v) for v in getattr(pred, key)])


def _agree(a, b, key, rtol):
    x, y = _flat(a, key), _flat(b, key)
    assert np.max(np.abs(x - y)) <= rtol * np.max(np.abs(y)), key


CASES = [
    {},
    {"viscosity_factor": 0.6},
    {"radial_clearance[bearing2]": 1.3e-4},
    {"pedestal_mass": 1.0, "pedestal_stiffness_x": 8e4, "pedestal_stiffness_y": 1.6e5,
     "pedestal_damping_ratio": 0.05},
    {"seal_stiffness": 2e3, "seal_cross_stiffness": 1.5e3, "seal_damping": 4.0,
     "seal_force_x": 5.0},
    {"bow_amplitude": 3e-5, "bow_angle": 1.0, "angle_offset[disk_x]": 0.05},
    {"viscosity_beta": 0.08, "viscosity_factor": 1.2},  # short film: EffectiveShortFilm
]


@pytest.mark.parametrize("params", CASES, ids=lambda p: ",".join(sorted(p)) or "nominal")
def test_fast_path_reproduces_the_full_reference(laval_runs, params):
    """Same equations, different numerics: agreement to the equilibrium tolerance (1e-9
    relative Newton, closed-form short film) and the onset's brentq tolerance (1e-5); the
    reduced eigenproblem is within that too."""
    doc = _doc(LAVAL)
    fast = RigEvidenceModel(doc, str(LAVAL), laval_runs).predict(params)
    full = RigEvidenceModel(doc, str(LAVAL), laval_runs, linear_method="full").predict(params)
    assert fast.status == 0 and full.status == 0, (fast.message, full.message)
    # the thermal cause's heat function is a bilinear interpolant of film solves on a
    # 0.01 x 1 deg grid (fast path) against the exact balance (full): 1e-4 near the critical
    rtol = 1e-4 if "viscosity_beta" in params else 1e-5
    for key in ("unbalance_response", "fixed_response", "bow_response", "dc"):
        if key == "fixed_response" and not params.get("bow_amplitude"):
            continue
        _agree(fast, full, key, rtol)
    if math.isfinite(full.onset_speed):
        assert fast.onset_speed == pytest.approx(full.onset_speed, rel=5e-5)
        assert fast.whirl_frequency == pytest.approx(full.whirl_frequency, rel=1e-4)
    else:
        assert math.isinf(fast.onset_speed)


def test_planes_and_the_project_unbalance_response(laval_runs):
    """The rig's own unbalance times the per-plane response is the project's unbalance
    response at the rig's probes; the onset is its stability threshold."""
    m = RigEvidenceModel(_doc(LAVAL), str(LAVAL), laval_runs)
    assert m.planes == pytest.approx([0.29, 0.145])
    np.testing.assert_allclose(m.stated_unbalance, [2e-5, 0.0])
    np.testing.assert_allclose(m.added_unbalance[1], [1e-5j, 4e-6])
    np.testing.assert_allclose(m.added_unbalance[0], [0.0, 0.0])
    pred = m.predict({})
    rig = parse_rig(_doc(LAVAL))
    s = laval_runs[0]["speed"].values
    ref = unbalance_response(rig.system, s).probe_response  # rig probes: the first four
    ours = pred.unbalance_response[0] @ m.stated_unbalance
    # 2e-4: the project's solve_equilibrium stops at 10 x the film's SOR tolerance (1e-4 of
    # the force, the short film included), near the critical amplified by ~2 Q
    np.testing.assert_allclose(ours[:, :4], ref, rtol=2e-4, atol=1e-9 * np.abs(ref).max())
    st = stability_threshold(rig.system, m.onset_scan)
    assert pred.onset_speed == pytest.approx(st.threshold_speed, rel=5e-5)
    assert pred.whirl_frequency == pytest.approx(st.whirl_frequency, rel=1e-4)
    assert pred.unbalance_response[1].shape == (7, 4, 2)
    assert pred.bow_response[1].shape == (7, 4) and pred.dc[0].shape == (14, 5)


@pytest.mark.parametrize("method", ["tabulated", "full"])
def test_half_sine_bow_with_shaft_damping_is_the_project_bow_response(method):
    """The bow cause's response (the half-sine, its forcing ``(1 + i Omega beta) K_shaft
    Q_bow``) is :func:`unbalance_response` of the rig with that ``[[bows]]`` block: the
    Laval rig with a shaft damping 40 x its own (``Omega beta`` up to 0.35, so a missing
    damping term would be 10-30 % off), both forward-model paths."""
    doc = _doc(LAVAL)
    doc["damping"]["rayleigh_beta"] = 1e-3
    probes = LAVAL_PROBES[:4]
    run = make_run(np.linspace(400.0, 3300.0, 12), probes)
    b = {"bow_amplitude": 3e-5, "bow_angle": 0.7}
    m = RigEvidenceModel(doc, str(LAVAL), [run], linear_method=method)
    pred = m.predict(b)
    assert pred.status == 0, pred.message
    bowed = copy.deepcopy(doc)
    bowed["bows"] = [{"shape": "half-sine", "amplitude": 3e-5, "angle_deg": math.degrees(0.7)}]
    ref = unbalance_response(parse_rig(bowed).system, run["speed"].values).probe_response
    ours = pred.fixed_response[0] + pred.unbalance_response[0] @ m.stated_unbalance
    # 2e-4: the project's equilibrium tolerance (as test_extend)
    np.testing.assert_allclose(ours, ref, rtol=2e-4, atol=1e-6 * np.abs(ref).max())
    # the profiled form is the same: bow_response per unit complex bow
    z = 3e-5 * np.exp(0.7j)
    np.testing.assert_allclose(pred.bow_response[0] * z + pred.unbalance_response[0]
                               @ m.stated_unbalance, ref, rtol=2e-4,
                               atol=1e-6 * np.abs(ref).max())


def test_bow_slow_roll_and_housing_relative_probes(laval_runs):
    """At slow roll the unit bow of the cause (the half-sine) reads the half-sine at each
    probe (0 at the bearings, 1 at mid-span, s(0.2) = sin(pi 0.2 / 0.58) off-node: the
    Hermite interpolation of the nodal shape) along its sensing angle; a probe on housing
    'bearing1' reads relative to the pedestal the support cause adds."""
    slow = make_run([5.0, 10.0], LAVAL_PROBES)
    m = RigEvidenceModel(_doc(LAVAL), str(LAVAL), [slow])
    b = m.predict({}).bow_response[0][0]
    s02 = math.sin(math.pi * 0.2 / 0.58)
    expect = np.array([0.0, 0.0, 1.0, np.exp(-0.5j * math.pi), s02 * np.exp(-0.25j * math.pi)])
    np.testing.assert_allclose(b, expect, atol=2e-3)  # at 5 rpm the film still bends it a bit
    support = {"pedestal_mass": 1.0, "pedestal_stiffness_x": 5e4, "pedestal_stiffness_y": 5e4,
               "pedestal_damping_ratio": 0.02}
    assert m.predict(support).status == 0
    # the absolute probe sees the housing's static sag under its load, the relative one not
    m_y = RigEvidenceModel(_doc(LAVAL), str(LAVAL), [make_run(
        [5.0, 10.0], [("rel", 0.0, 90.0, "bearing1"), ("abs", 0.0, 90.0, "")])])
    dc = m_y.predict(support).dc[0][0]
    weight_share = 0.5 * 9.80665 * (parse_rig(_doc(LAVAL)).system.rotor.total_mass) + 9.80665
    assert dc[1] - dc[0] == pytest.approx(-weight_share / 5e4, rel=2e-3)


def test_misalignment_of_a_statically_indeterminate_rig():
    """A third bearing under the disk: lifting its bush (offset_y > 0) unloads the outer
    bearings (their journals rise towards the bush centre) and the fast path agrees with the
    project's Newton on the whole system."""
    doc = _doc(LAVAL)
    mid = copy.deepcopy(doc["bearings"][0])
    mid.update(name="middle", position=0.145 * 1)
    doc["bearings"].insert(1, mid)
    run = make_run([900.0, 1500.0, 2400.0], [("b1_y", 0.0, 90.0, "bearing1"),
                                              ("mid_y", 0.145, 90.0, "middle"),
                                              ("disk_x", 0.29, 0.0, "")])
    fast = RigEvidenceModel(doc, "three.toml", [run])
    names = [c.name for c in fast.causes if c.applicable]
    assert "misalignment" in names
    p = {"offset_y[middle]": 3e-5}
    a, b = fast.predict(p), RigEvidenceModel(doc, "three.toml", [run],
                                             linear_method="full").predict(p)
    for key in ("unbalance_response", "dc"):
        _agree(a, b, key, 1e-5)
    nominal = fast.predict({})
    assert a.dc[0][0, 0] > nominal.dc[0][0, 0]  # bearing 1's journal rises
    assert a.dc[0][0, 1] - nominal.dc[0][0, 1] < 3e-5  # the middle one rises less than its bush


def test_thermal_cause_matches_the_thermal_journal_bearing():
    """Effective viscosity by the heat balance (fast path) vs the finite thermal
    ``JournalBearing(thermal="effective")`` through the extended rig: same film, same
    balance; the differences are the SOR tolerance (1e-5) amplified near the critical."""
    run = make_run([1500.0, 4000.0, 6500.0], [("bearing1_y", 0.0, 90.0, "bearing1"),
                                              ("disc_x", 0.7, 0.0, "")])
    p = {"viscosity_beta": 0.03, "viscosity_factor": 1.1}
    doc = _doc(JEFFCOTT)
    # the direct finite film on both sides (the tabulated default would use the film table,
    # whose own error is tested below)
    a = RigEvidenceModel(doc, str(JEFFCOTT), [run], bearing_model="finite").predict(p)
    b = RigEvidenceModel(doc, str(JEFFCOTT), [run], bearing_model="finite",
                         linear_method="full").predict(p)
    assert a.status == 0 and b.status == 0, (a.message, b.message)
    _agree(a, b, "unbalance_response", 2e-4)
    _agree(a, b, "dc", 2e-4)
    assert a.onset_speed == pytest.approx(b.onset_speed, rel=2e-4)
    iso = RigEvidenceModel(doc, str(JEFFCOTT), [run], bearing_model="finite").predict(
        {"viscosity_factor": 1.1})
    # hotter film at speed: lower viscosity, the journal sits lower (dc more negative)
    assert a.dc[0][-1, 0] < iso.dc[0][-1, 0]


def test_failures_are_recorded_and_bad_names_raise(laval_runs):
    m = RigEvidenceModel(_doc(LAVAL), str(LAVAL), laval_runs)
    bad = m.predict({"seal_force_x": 1e5})  # pushes the journals into their bushes
    assert bad.status == 1 and "Error" in bad.message
    assert np.all(np.isnan(bad.dc[0]))
    with pytest.raises(InvalidInputError, match="parameter must be one of"):
        m.predict({"viscosity": 0.5})
    with pytest.raises(InvalidInputError, match="must be > 0"):
        m.predict({"radial_clearance[bearing1]": -1e-5})
    bad_probe = make_run([500.0], [("disk_x", 0.29, 10.0, "")])
    with pytest.raises(InvalidInputError, match="within 1 mm / 1 deg"):
        RigEvidenceModel(_doc(LAVAL), str(LAVAL), [bad_probe])


def test_predictions_do_not_depend_on_the_previous_one(laval_runs):
    """The equilibria start from the last prediction's states: a prediction after another
    equals a fresh model's to the Newton tolerance (closed-form film: 1e-10 c)."""
    p1 = {"viscosity_factor": 2.0, "radial_clearance[bearing1]": 6e-5}
    p2 = {"viscosity_factor": 0.5, "pedestal_mass": 0.5, "pedestal_stiffness_x": 2e5,
          "pedestal_stiffness_y": 2e5, "pedestal_damping_ratio": 0.1}
    m = RigEvidenceModel(_doc(LAVAL), str(LAVAL), laval_runs)
    m.predict(p1)
    after = m.predict(p2)
    fresh = RigEvidenceModel(_doc(LAVAL), str(LAVAL), laval_runs).predict(p2)
    for key in ("unbalance_response", "dc"):
        _agree(after, fresh, key, 1e-7)
    assert after.onset_speed == pytest.approx(fresh.onset_speed, rel=1e-6)


def test_tabulated_finite_films_use_the_film_table_within_its_accuracy():
    """On the paper-004 rig the fast path evaluates the finite films through the film table
    (``model = "table"``, issue 11); against the direct finite film (full path): the table's
    stated accuracy, 0.5 % of the threshold, ~1 % of the 1X near the critical."""
    run = make_run(np.linspace(1000.0, 7000.0, 9), [("bearing1_y", 0.0, 90.0, "bearing1"),
                                                    ("disc_x", 0.7, 0.0, "")])
    doc = _doc(JEFFCOTT)
    fast = RigEvidenceModel(doc, str(JEFFCOTT), [run])
    assert fast.film_models == ["table", "table"]
    p = {"viscosity_factor": 0.8}
    a = fast.predict(p)
    b = RigEvidenceModel(doc, str(JEFFCOTT), [run], linear_method="full").predict(p)
    assert a.onset_speed == pytest.approx(b.onset_speed, rel=5e-3)
    _agree(a, b, "unbalance_response", 1e-2)
    _agree(a, b, "dc", 1e-3)
