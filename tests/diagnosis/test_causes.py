"""The cause library: names, bounds, applicability with reasons, rig-document edits."""

import copy
import math
import tomllib
from pathlib import Path

import pytest

from uqrotor.diagnosis.causes import (
    CAUSES,
    apply_parameters,
    causes_for,
    split_name,
)
from uqrotor.errors import InvalidInputError
from uqrotor.physics.rotor.rig import parse_rig

ROOT = Path(__file__).resolve().parents[2]
LAVAL = ROOT / "data/rigs/decastro2008_laval.toml"
JEFFCOTT = ROOT / "data/rigs/pietkiewicz2017_jeffcott.toml"


def _doc(path):
    return tomllib.loads(path.read_text())


def _by_name(causes):
    return {c.name: c for c in causes}


def test_library_names_and_parameter_counts():
    causes = _by_name(causes_for(_doc(JEFFCOTT), file=str(JEFFCOTT)))
    for name in ("viscosity", "thermal", "clearance", "support", "seal", "misalignment",
                 "bow", "probe_angle[disc_x]"):
        assert name in causes
    for c in causes.values():
        assert c.kind in CAUSES
        if c.applicable:
            assert 1 <= len(c.parameters) <= 4, c.name
            for p in c.parameters:
                assert p.lower < p.upper
                assert p.lower <= p.start <= p.upper
        else:
            assert c.reason and not c.parameters
    assert causes["bow"].linear == ("bow_amplitude", "bow_angle")
    assert [p.name for p in causes["clearance"].parameters] == [
        "radial_clearance[bearing1]", "radial_clearance[bearing2]"]
    # the soft-pedestal prior reaches 1e4 N/m (the measured-data issue: 1e6 did not)
    sup = {p.name: p for p in causes["support"].parameters}
    assert sup["pedestal_stiffness_x"].lower == 1e4 and sup["pedestal_stiffness_y"].upper == 1e10
    assert sup["pedestal_stiffness_x"].transform == "log"


def test_misalignment_needs_a_statically_indeterminate_rig():
    c = _by_name(causes_for(_doc(JEFFCOTT)))["misalignment"]
    assert not c.applicable and "statically determinate" in c.reason
    doc = _doc(JEFFCOTT)
    # a third (middle) bearing makes the rig indeterminate: the middle bush is the cause
    mid = copy.deepcopy(doc["bearings"][0])
    mid.update(name="middle", position=0.7)
    doc["bearings"].insert(1, mid)
    doc["disks"][0]["position"] = 0.56
    c = _by_name(causes_for(doc))["misalignment"]
    assert c.applicable and c.options["bearing"] == "middle"
    assert [p.name for p in c.parameters] == ["offset_x[middle]", "offset_y[middle]"]


def test_thermal_applies_to_constant_viscosity_films_only():
    assert _by_name(causes_for(_doc(LAVAL)))["thermal"].applicable  # short: effective film
    doc = _doc(JEFFCOTT)
    for b in doc["bearings"]:
        b.pop("viscosity")
        b["lubricant"] = "ISO-VG-32"
    for name in ("thermal", "viscosity"):
        c = _by_name(causes_for(doc))[name]
        assert not c.applicable and "lubricant" in c.reason


def test_clearance_bound_breaking_the_c_over_r_check_is_clipped_and_said_so():
    doc = _doc(JEFFCOTT)
    for b in doc["bearings"]:
        b["radial_clearance"] = 0.7e-3  # c/R = 0.014: 2c breaks c/R <= 0.02
    c = _by_name(causes_for(doc))["clearance"]
    p = c.parameters[0]
    assert p.upper == pytest.approx(0.02 * 0.05)
    assert "clipped" in p.clipped and "c/R" in p.clipped
    assert len(c.notes) == 2
    # the clipped bound is a valid rig
    apply_parameters(doc, {"radial_clearance[bearing1]": p.upper})
    parse_rig(apply_parameters(doc, {"radial_clearance[bearing1]": p.upper}))


def test_apply_parameters_writes_ordinary_rig_keys():
    doc = _doc(JEFFCOTT)
    before = copy.deepcopy(doc)
    out = apply_parameters(doc, {
        "viscosity_factor": 0.5, "viscosity_beta": 0.03,
        "radial_clearance[bearing2]": 1e-4, "pedestal_mass": 20.0,
        "pedestal_stiffness_x": 1e7, "pedestal_stiffness_y": 2e7,
        "pedestal_damping_ratio": 0.1, "angle_offset[disc_y]": math.radians(3.0)})
    assert doc == before  # not modified in place
    b1, b2 = out["bearings"]
    assert b1["viscosity"] == pytest.approx(0.01) and b1["thermal"] == "effective"
    assert b1["viscosity_beta"] == 0.03 and b2["radial_clearance"] == 1e-4
    assert b1["pedestal"] == "bearing1_housing"
    ped = out["pedestals"][0]
    assert ped["stiffness"] == [1e7, 2e7]
    assert ped["damping"][0] == pytest.approx(2 * 0.1 * math.sqrt(1e7 * 20.0))
    assert out["probes"][1]["angle_deg"] == pytest.approx(93.0)


def test_bad_parameter_names_and_values_are_errors():
    doc = _doc(JEFFCOTT)
    with pytest.raises(InvalidInputError, match="radial_clearance\\[nope\\]"):
        apply_parameters(doc, {"radial_clearance[nope]": 1e-4})
    with pytest.raises(InvalidInputError, match="viscosity_factor must be > 0"):
        apply_parameters(doc, {"viscosity_factor": -1.0})
    with pytest.raises(InvalidInputError, match="new pedestal needs all"):
        apply_parameters(doc, {"pedestal_stiffness_x": 1e6})
    with pytest.raises(InvalidInputError, match="quantity\\[entity\\]"):
        split_name("a[b")


def test_support_starts_place_the_housing_mode_across_the_measured_range():
    """The support causes' start design: housing modes sqrt(k / m) at the stated fractions
    of the top speed (vertical at the stated ratios), inside the prior; no starts for
    causes whose generic design covers their prior; a bad speed is an error."""
    from uqrotor.diagnosis.causes import (
        SUPPORT_START_FREQUENCIES,
        SUPPORT_START_RATIOS,
        start_points,
    )

    lib = _by_name(causes_for(_doc(LAVAL)))
    w_top = 2 * math.pi * 60.0
    pts = start_points(lib["support"], w_top)
    assert len(pts) == len(SUPPORT_START_FREQUENCIES) * len(SUPPORT_START_RATIOS)
    bounds = {p.name: (p.lower, p.upper) for p in lib["support"].parameters}
    got = set()
    for q in pts:
        assert set(q) == set(bounds)
        for k, v in q.items():
            assert bounds[k][0] <= v <= bounds[k][1]
        wx = math.sqrt(q["pedestal_stiffness_x"] / q["pedestal_mass"])
        wy = math.sqrt(q["pedestal_stiffness_y"] / q["pedestal_mass"])
        got.add((round(wx / w_top, 6), round(wy / wx, 6)))
    assert got == {(round(f, 6), round(r, 6)) for f in SUPPORT_START_FREQUENCIES
                   for r in SUPPORT_START_RATIOS}
    assert start_points(lib["viscosity"], w_top) == []
    with pytest.raises(InvalidInputError, match="speed_max"):
        start_points(lib["support"], -1.0)


def test_seal_cross_coupling_is_stated_at_the_reference_speed_and_bounded_by_its_swirl():
    """The seal cause's cross-coupling grows with speed: written to the rig as
    ``cross_coupled_stiffness_per_speed = kc / Omega_ref``, so the rig's stiffness at the
    reference speed is the fitted ``kc``; facts without a forward model take the nominal
    rig's linear threshold as the reference. The fit starts pair each cross-coupling with
    the damping of swirl ratio 0.5; a cross-coupling beyond ``SEAL_MAX_SWIRL C Omega_ref``
    is implausible."""
    from uqrotor.diagnosis.causes import (
        SEAL_MAX_SWIRL,
        SEAL_START_CROSS,
        SEAL_START_SWIRL,
        RigFacts,
        implausibility,
        start_points,
    )
    from uqrotor.solvers.rig_runs import linear_threshold

    doc = _doc(LAVAL)
    facts = RigFacts.from_document(doc)
    out = apply_parameters(doc, {"seal_cross_stiffness": 900.0, "seal_damping": 3.0},
                           facts=facts)
    ref = facts.seal_reference_speed
    rig = parse_rig(doc)
    lo, hi = rig.speed_range
    thr = linear_threshold(rig, [lo + (1.25 * hi - lo) * i / 23 for i in range(24)])
    assert ref == pytest.approx(thr.threshold_speed, rel=1e-9) and lo < ref < 1.25 * hi
    seal = out["seals"][-1]
    assert seal["cross_coupled_stiffness_per_speed"] == pytest.approx(900.0 / ref)
    system = parse_rig(out).system
    j = 4 * facts.seal_node
    k_ref = system.speed_stiffness_matrix()[j, j + 1] * ref
    assert k_ref == pytest.approx(900.0)
    facts.seal_reference_speed = 2.0 * ref    # a forward model's reference is used as given
    again = apply_parameters(doc, {"seal_cross_stiffness": 900.0}, facts=facts)
    assert again["seals"][-1]["cross_coupled_stiffness_per_speed"] == pytest.approx(
        450.0 / ref)

    lib = _by_name(causes_for(doc))
    pts = start_points(lib["seal"], hi, ref)
    assert len(pts) == len(SEAL_START_CROSS) and start_points(lib["seal"], hi) == []
    for q in pts:
        assert q["seal_damping"] == pytest.approx(
            q["seal_cross_stiffness"] / (SEAL_START_SWIRL * ref))
    ok = {"seal_cross_stiffness": 900.0, "seal_damping": 900.0 / (0.9 * ref)}
    assert implausibility(lib["seal"], ok, ref) == []
    bad = {"seal_cross_stiffness": -900.0, "seal_damping": 900.0 / (1.5 * ref)}
    msg = implausibility(lib["seal"], bad, ref)
    assert len(msg) == 1 and "swirl ratio" in msg[0] and f"> {SEAL_MAX_SWIRL:g}" in msg[0]
    assert "inf" in implausibility(lib["seal"], {"seal_cross_stiffness": 5.0}, ref)[0]
    # only an established cross-coupling counts: an interval reaching 0 or the limit is not
    assert implausibility(lib["seal"], bad, ref, {"seal_cross_stiffness": (-2e3, 1e2)}) == []
    limit = SEAL_MAX_SWIRL * bad["seal_damping"] * ref
    assert implausibility(lib["seal"], bad, ref,
                          {"seal_cross_stiffness": (-2e3, -0.9 * limit)}) == []
    assert implausibility(lib["seal"], bad, ref,
                          {"seal_cross_stiffness": (-2e3, -1.1 * limit)}) != []
    assert implausibility(lib["viscosity"], {"viscosity_factor": 3.0}, ref) == []
    # the thermal cause starts at the nominal viscosity from a spread of coefficients
    from uqrotor.diagnosis.causes import THERMAL_START_BETA

    th = start_points(lib["thermal"], hi)
    assert [q["viscosity_beta"] for q in th] == list(THERMAL_START_BETA)
    assert all(q["viscosity_factor"] == 1.0 for q in th)


def test_thermal_nests_viscosity():
    """thermal at viscosity_beta = 0 (the rig's isothermal film) is the viscosity cause: the
    verdict's nested rule needs that stated."""
    lib = _by_name(causes_for(_doc(LAVAL)))
    assert lib["thermal"].nests == (("viscosity", {"viscosity_beta": 0.0}),)
    assert lib["viscosity"].nests == ()


def test_soft_pedestal_bound_scales_down_for_a_light_rig():
    """The pedestal stiffness prior reaches 1e4 N/m, and for a rig so light that 1e4 N/m
    still holds its housing mode well above its slow roll, 0.01 k_ref (the whole rotor on
    its pedestals at 0.1 x the first pinned frequency)."""
    from uqrotor.diagnosis.causes import RigFacts, support_stiffness_lower

    light = RigFacts.from_document(_doc(ROOT / "data/measurements/rigs/virtual_laval.toml"))
    assert light.k_ref < 1e6
    assert support_stiffness_lower(light) == pytest.approx(0.01 * light.k_ref)
    sup = _by_name(causes_for(light))["support"]
    assert sup.parameters[1].lower == pytest.approx(0.01 * light.k_ref)
    heavy = RigFacts.from_document(_doc(JEFFCOTT))
    assert heavy.k_ref >= 1e6 and support_stiffness_lower(heavy) == 1e4
