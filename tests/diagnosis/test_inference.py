"""The run-level inference and verdict (uqrotor.diagnosis.inference, selection, verdict) on
an analytic stand-in forward model: closed-form checks of the fits and of every verdict.

The stand-in (tests/diagnosis/standin_evidence.py) follows the forward-model contract at
microsecond cost; the statistical acceptance tests on data our model did not make are
diagdata's (tests/diagnosis/test_virtual_rig*.py).
"""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from uqrotor.diagnosis.inference import RunLikelihood, fit_cause, from_unit, to_unit
from uqrotor.diagnosis.tolerance import Tolerance
from uqrotor.diagnosis.verdict import diagnose_likelihood

HERE = Path(__file__).parent


def _standin():
    if "standin_evidence" not in sys.modules:
        spec = importlib.util.spec_from_file_location("standin_evidence",
                                                      HERE / "standin_evidence.py")
        mod = importlib.util.module_from_spec(spec)
        sys.modules["standin_evidence"] = mod
        spec.loader.exec_module(mod)
    return sys.modules["standin_evidence"]


S = _standin()
U_TRUE = 2.1e-4 * np.exp(1j * math.radians(33.0))      # residual unbalance, 5 % / 3 deg off
SLOW = np.array([3e-6 + 1e-6j, -2e-6j, 1e-6, 4e-6 + 2e-6j])


def _case(truth, *, seed=1, runs=2, onset=None, dc=True, bow=0j, slow=SLOW, rig_runs=None,
          **kw):
    """Synthesised runs of the stand-in (reference run + trial-weight run) and a
    likelihood over them."""
    base = [S.empty_run("ref", onset=onset, dc=dc),
            S.empty_run("trial", added=[(1.0e-4, 90.0, 0.3)], onset=onset, dc=dc)][:runs]
    model = S.StandinEvidenceModel(base)
    data = S.synthesize(model, base, truth, unbalance=U_TRUE, slow_roll=slow,
                        dc_reference=[1e-4, 2e-4, 0.0, -1e-4] if dc else None, seed=seed,
                        bow=bow)
    if rig_runs is not None:          # per-run truths (a rig that changed between runs)
        data = [S.synthesize(model, base, t, unbalance=U_TRUE, slow_roll=slow,
                             dc_reference=[1e-4, 2e-4, 0.0, -1e-4], seed=seed + i)[i]
                for i, t in enumerate(rig_runs)]
    model = S.StandinEvidenceModel(data)
    return RunLikelihood(model, data, S.RIG_DOCUMENT, **kw)


def _causes(names=None, confound=False):
    c = S.standin_causes(confound)
    return c if names is None else [x for x in c if x.name in names]


def test_nominal_rig_with_slow_roll_and_scattered_unbalance_is_none():
    """Every probe has its own 2-4.5 um runout and the residual unbalance is 5 % / 3 deg off
    the stated one: nuisances, never a cause. Six noise draws: ``none`` each time, no
    candidate supported (the bow, whose slow-roll signature is a runout, included)."""
    for seed in range(6):
        d = diagnose_likelihood(_case({}, seed=seed), _causes())
        assert d.verdict == "none", (seed, d.summary)
        assert not any(c.supported for c in d.candidates)
        assert d.baseline.adequacy_p > 1e-3


def test_a_cause_is_named_with_honest_intervals():
    """stiffness x 1.08: named every time; its 95 % interval covers the truth in at least 6
    of 8 draws (P(<= 5 of 8 | 95 %) = 0.6 %), the interval is narrow (< 1 % wide), the
    residual unbalance is recovered and the gain on the trial run is > 90 %."""
    covered = 0
    for seed in range(8):
        d = diagnose_likelihood(_case({"stiffness_factor": 1.08}, seed=seed), _causes())
        assert d.verdict == "cause" and d.cause == "stiffness", d.summary
        p = d.parameters[0]
        lo, hi = p["interval"]
        covered += lo <= 1.08 <= hi
        assert hi - lo < 0.01
        assert d.gain["fraction"] > 0.9 and d.gain["tested_run"] == "trial"
        u = d.nuisances["residual_unbalance"][0]
        assert u["mass_radius"] == pytest.approx(abs(U_TRUE), rel=0.01)
        assert u["angle_deg"] == pytest.approx(33.0, abs=1.0)
    assert covered >= 6


def test_one_run_uses_held_out_speeds():
    d = diagnose_likelihood(_case({"stiffness_factor": 1.08}, runs=1), _causes(),
                            holdout=0.5)
    assert d.verdict == "cause" and d.cause == "stiffness"
    assert "held-out" in d.gain["tested_run"] and d.gain["fraction"] > 0.9


def test_a_cause_contradicted_by_the_second_run_is_not_named():
    """The rig changed between runs (stiffness x 1.08 in the reference run only): the fit on
    the reference run predicts the trial run worse than the nominal model: contradicted,
    not the cause; nothing explains both runs: ``unknown``."""
    lik = _case({}, rig_runs=[{"stiffness_factor": 1.08}, {}])
    d = diagnose_likelihood(lik, _causes())
    stiff = next(c for c in d.candidates if c.name == "stiffness")
    assert not stiff.supported and ("contradicted" in stiff.reason
                                    or "not confirmed" in stiff.reason)
    assert stiff.gain["fraction"] < 0
    assert d.verdict == "unknown" and d.cause is None


def test_an_effect_seen_only_in_the_onset_is_found_through_it():
    """Cross-coupled seal stiffness changes nothing but the onset speed (stand-in): found
    through the onset reading, with the cross-coupling within its interval."""
    d = diagnose_likelihood(_case({"seal_cross_stiffness": 1500.0}, onset=100.0), _causes())
    assert d.verdict == "cause" and d.cause == "seal", d.summary
    p = {q["name"]: q for q in d.parameters}
    lo, hi = p["seal_cross_stiffness"]["interval"]
    assert lo <= 1500.0 <= hi
    # the static force of the seal is not seen by these data: undetermined, not a bound
    assert p["static_force_x"].get("undetermined") and not p["static_force_x"]["at_bound"]
    assert math.isinf(p["static_force_x"]["std_error"])


def test_a_seal_that_needs_a_fluid_faster_than_the_shaft_is_not_named():
    """The same data with the forward model's seal reference speed known: the stand-in seal
    has no damping, so its cross-coupling needs a swirl ratio kc / (C Omega_ref) beyond 1:
    implausible, not the cause, and the verdict says why (an effect outside the library;
    the stand-in's damping factor, which moves its onset alike, is left out)."""
    lik = _case({"seal_cross_stiffness": 1500.0}, onset=100.0)
    lik.model.seal_reference_speed = 100.0
    d = diagnose_likelihood(lik, _causes(["stiffness", "seal", "bow", "probe_angle[p0]"]))
    seal = next(c for c in d.candidates if c.name == "seal")
    assert seal.implausible and not seal.supported and "swirl ratio" in seal.reason
    assert seal.delta_bic > 10
    assert d.verdict == "unknown" and d.cause is None, d.summary


def test_designed_confound_is_ambiguous_until_the_separating_measurement_is_added():
    """Without gap readings a static+dynamic stiffness change and a dynamic-only one give the
    same 1X: ``ambiguous``, both named, and the separating measurement is the dc gap; with
    the gap readings the same truth is resolved."""
    causes = _causes(["stiffness", "dynamic_stiffness", "damping"], confound=True)
    d = diagnose_likelihood(_case({"stiffness_factor": 1.08}, dc=False), causes)
    assert d.verdict == "ambiguous", d.summary
    assert set(d.ambiguous_with) == {"stiffness", "dynamic_stiffness"}
    assert "dc gap" in d.separating_measurement
    j = d.to_json()
    assert sorted(j["cause"]) == ["dynamic_stiffness", "stiffness"]
    assert any(c.get("separating_measurement") for c in j["candidates"])
    d2 = diagnose_likelihood(_case({"stiffness_factor": 1.08}, dc=True), causes)
    assert d2.verdict == "cause" and d2.cause == "stiffness", d2.summary


def test_a_force_outside_the_library_is_unknown_with_the_residual_shown():
    """A rotating force of constant magnitude at the disc (no cause has it; its low-speed
    part looks like slow roll, its dynamic part partly like a bow): ``unknown``, with the
    remaining residual per evidence kind in the summary."""
    d = diagnose_likelihood(_case({"extra_force": 3.0}), _causes())
    assert d.verdict == "unknown", d.summary
    assert d.cause is None and not d.parameters
    assert "1x_real" in d.summary and "nothing in the library" in d.summary
    assert d.baseline.chi2 / d.baseline.dof > 1.3 and d.baseline.adequacy_p < 1e-6


def test_a_parameter_inside_its_tolerance_is_not_a_finding():
    """stiffness x 1.03 inside a +-5 % tolerance: ``none`` (the nominal rig with its
    stiffness fitted inside the tolerance is adequate; the stiffness cause is flagged);
    x 1.10 outside it: the cause."""
    tol = [Tolerance("stiffness_factor", 1.0, 0.05)]
    d = diagnose_likelihood(_case({"stiffness_factor": 1.03}), _causes(), tolerances=tol)
    assert d.verdict == "none", d.summary
    stiff = next(c for c in d.candidates if c.name == "stiffness")
    assert "within its stated tolerance" in stiff.reason
    assert d.baseline.parameters[0]["value"] == pytest.approx(1.03, abs=0.002)
    d2 = diagnose_likelihood(_case({"stiffness_factor": 1.10}), _causes(), tolerances=tol)
    assert d2.verdict == "cause" and d2.cause == "stiffness"
    assert d2.band.tolerances == tuple(tol) and d2.baseline.band_check is not None


def test_probe_angle_offsets_by_projection_equal_the_direct_prediction():
    lik = _case({})
    lik.predict({})                                   # the base is cached: projection path
    params = {"angle_offset[p0]": 0.07, "angle_offset[p2]": -0.03}
    rot = lik.predict(params)
    direct = lik.model.predict(params)
    for attr in ("unbalance_response", "bow_response", "dc"):
        for a, b in zip(getattr(rot, attr), getattr(direct, attr), strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-18)
    d = diagnose_likelihood(_case({"angle_offset[p0]": math.radians(4.0)}), _causes())
    assert d.verdict == "cause" and d.cause == "probe_angle[p0]"
    lo, hi = d.parameters[0]["interval"]
    assert lo <= math.radians(4.0) <= hi


def test_fit_maps_and_failures():
    p = S.standin_causes()[0].parameters[0]                   # log on [0.25, 4]
    assert to_unit(p, 1.0) == pytest.approx(0.5)
    assert from_unit(p, to_unit(p, 1.7)) == pytest.approx(1.7)
    lik = _case({"stiffness_factor": 1.08})
    lik.model.fail_above = 2.0                                 # the model fails above x2
    view = lik.view("all", np.ones(lik.obs.n_rows, dtype=bool))
    fit = fit_cause(lik, S.standin_causes()[0], view)
    assert fit.params["stiffness_factor"] == pytest.approx(1.08, rel=1e-3)
    failed = lik.evaluate(view, {"stiffness_factor": 3.0})
    assert failed.status == 1 and "stand-in failure" in failed.message
    assert np.all(failed.residual == 1e3)


def test_result_json_and_skipped_candidates():
    d = diagnose_likelihood(_case({"stiffness_factor": 1.08}), _causes(confound=True))
    j = d.to_json()
    assert list(j) == ["verdict", "cause", "parameters", "nuisances", "gain", "candidates",
                       "extended_rig"]
    json.dumps(j, allow_nan=False)                            # strict JSON
    assert j["verdict"] == "cause" and j["cause"] == "stiffness"
    assert set(j["parameters"][0]) >= {"name", "value", "interval", "units"}
    assert set(j["gain"]) == {"fitted_run", "tested_run", "chi2_before", "chi2_after",
                              "fraction", "interval"}
    cands = {c["name"]: c for c in j["candidates"]}
    assert cands["nominal"]["status"] == "baseline"
    assert cands["misalignment"]["status"] == "skipped"
    assert "statically determinate" in cands["misalignment"]["reason"]
    assert {"residual_unbalance", "slow_roll", "dc_reference"} <= set(j["nuisances"])
    assert all(c["status"] in ("baseline", "fitted", "skipped", "failed")
               for c in j["candidates"])


def test_result_does_not_depend_on_the_worker_count():
    causes = _causes(["damping", "stiffness", "probe_angle[p0]"])
    one = diagnose_likelihood(_case({"damping_factor": 0.7}), causes, workers=1)
    two = diagnose_likelihood(_case({"damping_factor": 0.7}), causes, workers=2)
    # the same result; numbers to round-off (the workers run single-threaded BLAS, the
    # parent may not: sums in another order)
    _same(one.to_json(), two.to_json())
    assert one.verdict == "cause" and one.cause == "damping"


def _same(a, b, path="json"):
    if isinstance(a, dict):
        assert set(a) == set(b), path
        for k in a:
            _same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and isinstance(b, float):
        assert a == pytest.approx(b, rel=1e-6, abs=1e-12), path
    else:
        assert a == b, path


def _shifted(runs, f):
    return [r.assign_coords(speed=r["speed"] * f, speed_rpm=r["speed_rpm"] * f) for r in runs]


def test_a_model_speed_error_within_the_model_accuracy_is_not_a_finding():
    """The truth's natural frequencies 0.2 % above the model's (stiffness x 1.004, inside
    the 0.1-0.7 % the issue quotes between uqrotor and an independent simulator): without
    the model-accuracy allowances that is a 'stiffness' finding (the noise is 0.3 % of the
    peak); with the model's speed scale known to 0.5 % and its 1X to 0.5 % it is ``none``
    (the fitted scale ~ +0.2 %); stiffness x 1.10 is still found."""
    from uqrotor.diagnosis.inference import SPEED_SHIFT

    def lik(truth, sd):
        base = [S.empty_run("ref", dc=False),
                S.empty_run("trial", added=[(1.0e-4, 90.0, 0.3)], dc=False)]
        data = S.synthesize(S.StandinEvidenceModel(base), base, truth, unbalance=U_TRUE,
                            slow_roll=SLOW, seed=5)
        return RunLikelihood(S.StandinEvidenceModel(data), data, S.RIG_DOCUMENT,
                             model_speed_sd=sd, model_amplitude_sd=sd,
                             shifted_model=S.StandinEvidenceModel(
                                 _shifted(data, 1 + SPEED_SHIFT)) if sd else None)

    causes = _causes(["stiffness", "damping"])
    off = diagnose_likelihood(lik({"stiffness_factor": 1.004}, None), causes)
    assert off.verdict == "cause" and off.cause == "stiffness"
    on = diagnose_likelihood(lik({"stiffness_factor": 1.004}, 0.005), causes)
    assert on.verdict == "none", on.summary
    assert on.nuisances["model_speed_scale"] == pytest.approx(0.002, abs=0.001)
    big = diagnose_likelihood(lik({"stiffness_factor": 1.10}, 0.005), causes)
    assert big.verdict == "cause" and big.cause == "stiffness"
    assert big.parameters[0]["interval"][0] <= 1.10 <= big.parameters[0]["interval"][1]


def _nesting_causes():
    """stiffness, damping, and a richer cause that is ``stiffness`` at damping_factor = 1."""
    from uqrotor.diagnosis.causes import Cause, Parameter

    rich = Cause("stiffness_damping", "stiffness_damping", "stiffness and damping factors", (
        Parameter("stiffness_factor", "1", 0.25, 4.0, "log", 1.0, ""),
        Parameter("damping_factor", "1", 0.2, 5.0, "log", 1.0, "")),
        nests=(("stiffness", {"damping_factor": 1.0}),))
    return _causes(["stiffness", "damping"]) + [rich]


def test_a_richer_cause_is_named_over_the_one_it_nests_only_when_its_extra_parameter_earns_it():
    """A cause that contains another (thermal contains viscosity at beta = 0): with a
    stiffness change only, the richer fit's extra parameter is not needed and the nested
    cause is named (the richer one's reason says so); with a damping change as well, spread
    over the whole speed range, the richer cause is named."""
    causes = _nesting_causes()
    d = diagnose_likelihood(_case({"stiffness_factor": 1.08}), causes)
    assert d.verdict == "cause" and d.cause == "stiffness", d.summary
    rich = next(c for c in d.candidates if c.name == "stiffness_damping")
    assert not rich.supported and "not needed beyond stiffness" in rich.reason, rich.reason
    d2 = diagnose_likelihood(_case({"stiffness_factor": 1.08, "damping_factor": 0.8}), causes)
    assert d2.verdict == "cause" and d2.cause == "stiffness_damping", d2.summary
    rich = next(c for c in d2.candidates if c.name == "stiffness_damping")
    assert any("BIC advantage over stiffness" in n for n in rich.notes)


def _stub_likelihood(res_simple, res_rich, speeds):
    """A likelihood-shaped stub: two fits' whitened residuals over rows of two runs at the
    same speeds (run, speed index, kind 0), plus one onset row per run."""
    from types import SimpleNamespace

    n_s = len(speeds)
    run = np.r_[np.zeros(n_s, int), np.ones(n_s, int), 0, 1]
    si = np.r_[np.arange(n_s), np.arange(n_s), -1, -1]
    kind = np.r_[np.zeros(2 * n_s, int), 3, 3]
    res = {"simple": np.asarray(res_simple, float), "rich": np.asarray(res_rich, float)}

    def evaluate(view, params, linear=()):
        return SimpleNamespace(status=0, residual=res[params["which"]])

    ds = SimpleNamespace(values=np.asarray(speeds, float))
    lik = SimpleNamespace(evaluate=evaluate,
                          obs=SimpleNamespace(rows={"run": run, "speed_index": si,
                                                    "kind": kind}),
                          runs=[{"speed": ds}, {"speed": ds}])
    view = SimpleNamespace(n_data=run.size, rows=np.arange(run.size))
    return lik, view


def test_nested_evidence_removes_the_most_influential_speed():
    """The jackknife of the nested rule, by hand: the richer fit gains 30 in chi2 at one
    speed (both runs together) and 0.5 at every other speed; with N = 22 rows and one
    extra parameter the advantage is 30 + 9 x 0.5 - ln 22 and the jackknifed advantage
    drops the one speed's 30."""
    from uqrotor.diagnosis.selection import CandidateResult
    from uqrotor.diagnosis.verdict import AMBIGUITY, _nested_rule, nested_evidence

    speeds = np.linspace(50.0, 300.0, 10)
    gain = np.full(10, 0.25)                # per run: 0.5 per speed over the two runs
    gain[6] = 15.0                          # 30 at speed 6
    rich = np.ones(22)
    simple = np.ones(22)
    simple[:10] = simple[10:20] = np.sqrt(1.0 + gain)
    lik, view = _stub_likelihood(simple, rich, speeds)
    a = CandidateResult("a", "a", "", "fitted", supported=True, params={"which": "simple"},
                        n_parameters=1, bic=0.0)
    b = CandidateResult("b", "b", "", "fitted", supported=True, params={"which": "rich"},
                        n_parameters=2, bic=-10.0)
    ev = nested_evidence(lik, view, b, a)
    assert ev["advantage"] == pytest.approx(30.0 + 4.5 - math.log(22))
    assert ev["jackknifed"] == pytest.approx(4.5 - math.log(22))
    assert ev["group"] == pytest.approx(speeds[6])
    assert ev["jackknifed"] < AMBIGUITY
    from uqrotor.diagnosis.causes import Cause, Parameter

    ca = Cause("a", "a", "", (Parameter("x", "1", 0.5, 2.0, "log", 1.0, ""),))
    cb = Cause("b", "b", "", (Parameter("x", "1", 0.5, 2.0, "log", 1.0, ""),
                              Parameter("y", "1", 0.5, 2.0, "log", 1.0, "")),
               nests=(("a", {"y": 1.0}),))
    pairs = _nested_rule(lik, view, [a, b], [ca, cb], 10.0)
    assert not b.supported and a.supported and not pairs
    assert f"{speeds[6] * 30 / math.pi:.0f} rpm" in b.reason
    # the same total advantage spread over every speed survives the jackknife
    gain = np.full(10, 1.725)
    simple = np.ones(22)
    simple[:10] = simple[10:20] = np.sqrt(1.0 + gain)
    lik, view = _stub_likelihood(simple, rich, speeds)
    b.supported, b.reason = True, ""
    ev = nested_evidence(lik, view, b, a)
    assert ev["jackknifed"] == pytest.approx(ev["advantage"] - 2 * 1.725) and \
        ev["jackknifed"] >= 10.0
    assert not _nested_rule(lik, view, [a, b], [ca, cb], 10.0) and b.supported


def test_gain_is_the_fraction_of_the_excess_misfit_removed():
    """(chi2_before - chi2_after) / (chi2_before - min(chi2_after, dof)): a fit down to
    the noise level gains 1, half-way 0.5; without an excess the plain ratio (sign kept)."""
    from types import SimpleNamespace

    from uqrotor.diagnosis.selection import _gain

    n = 100
    test = SimpleNamespace(n_data=n, free=np.arange(0), groups=np.arange(n))

    def ev(chi2):
        return SimpleNamespace(residual=np.full(n, math.sqrt(chi2 / n)), chi2=chi2)

    assert _gain(test, ev(300.0), ev(90.0), "a", "b")["fraction"] == pytest.approx(1.0)
    assert _gain(test, ev(300.0), ev(200.0), "a", "b")["fraction"] == pytest.approx(0.5)
    worse = _gain(test, ev(80.0), ev(90.0), "a", "b")
    assert worse["fraction"] == pytest.approx(1 - 90.0 / 80.0)
    assert worse["interval"][1] < 0


def test_equally_good_fits_of_different_physics_are_ambiguous():
    """BIC within 2, or (different physics) chi2 within 2 whatever the parameter count;
    for the same physics (nested, or one kind) only BIC counts."""
    from uqrotor.diagnosis.selection import CandidateResult
    from uqrotor.diagnosis.verdict import _equally_good

    def cand(name, kind, params, chi2, k):
        return CandidateResult(name, kind, "", "fitted", chi2=chi2,
                               bic=chi2 + k * math.log(500.0), params=params)

    best = cand("misalignment", "misalignment", {"offset_x[b]": 0.0, "offset_y[b]": 0.0},
                100.0, 2)
    seal = cand("seal", "seal", {"seal_stiffness": 0.0, "seal_cross_stiffness": 0.0,
                                 "seal_damping": 0.0, "seal_force_x": 0.0}, 98.6, 4)
    assert seal.bic - best.bic > 2 and _equally_good(seal, best)
    visc = cand("viscosity", "viscosity", {"viscosity_factor": 1.0}, 100.0, 1)
    thermal = cand("thermal", "thermal", {"viscosity_factor": 1.0, "viscosity_beta": 0.0},
                   99.0, 2)
    assert not _equally_good(thermal, visc)          # nested: its extra parameter must pay
    one = cand("support[b1]", "support", {"pedestal_mass[b1]": 1.0}, 99.5, 4)
    alike = cand("support", "support", {"pedestal_mass": 1.0}, 100.0, 4 - 1)
    assert one.bic - alike.bic > 2 and not _equally_good(one, alike)   # one kind: BIC
    far = cand("clearance", "clearance", {"radial_clearance[b]": 1e-4}, 130.0, 1)
    assert not _equally_good(far, best)
