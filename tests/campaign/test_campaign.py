"""Campaigns end to end: closed forms through the real runner, resume, config errors."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

from uqrotor.campaign import (
    MODELS,
    apply_overrides,
    get_path,
    load_campaign,
    register_model,
    run_campaign,
)
from uqrotor.errors import ConfigError, InvalidInputError
from uqrotor.storage.netcdf import ChunkStore, open_results
from uqrotor.storage.schema import validate_dataset
from uqrotor.uq.benchmark_functions import (
    ishigami_indices,
    sobol_g_indices,
    uniform_ratio_indices,
)

PI = math.pi


def _write(tmp_path: Path, text: str, name: str = "c.toml") -> Path:
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


ISHIGAMI = f"""
[campaign]
seed = 11
output = "ish.nc"
[model]
name = "ishigami"
[parameters.x1]
distribution = "uniform"
low = {-PI}
high = {PI}
[parameters.x2]
distribution = "uniform"
low = {-PI}
high = {PI}
[parameters.x3]
distribution = "uniform"
low = {-PI}
high = {PI}
[design]
method = "lhs"
samples = 100
[pce]
method = "lars"
max_order = 14
"""


def test_ishigami_pce_convergence_against_n(tmp_path):
    text = ISHIGAMI.replace("max_order = 14", "max_order = 14\nconvergence = true")
    ds = run_campaign(_write(tmp_path, text), progress=False)
    exact = ishigami_indices()["total"]
    st = ds["convergence_sensitivity_total"].sel(qoi="y")
    n = ds["n_runs"].values
    # the last point is the full 100-run fit (error <= 0.01); at 8-15 runs a degree-14
    # sparse PCE cannot resolve Ishigami (errors of 0.1 or more): the curve shows it
    assert np.abs(st.values[-1] - exact).max() <= 0.01
    assert np.nanmax(np.abs(st.values[n <= 15] - exact)) > 0.05


def test_ishigami_campaign_sparse_pce_within_001_with_100_runs(tmp_path):
    ds = run_campaign(_write(tmp_path, ISHIGAMI), progress=False)
    exact = ishigami_indices()
    # issue 5 target: max |error| <= 0.01 on all indices with <= 100 runs
    assert ds.sizes["sample"] == 100
    assert np.abs(ds["sensitivity_first"].sel(qoi="y").values - exact["first"]).max() <= 0.01
    assert np.abs(ds["sensitivity_total"].sel(qoi="y").values - exact["total"]).max() <= 0.01
    back = open_results(tmp_path / "ish.nc")
    assert validate_dataset(back, "campaign") == "campaign"
    assert back.attrs["seed_entropy"] == "11" and "ishigami" in back.attrs["config_text"]
    assert not (tmp_path / "ish.nc.chunks").exists()  # checkpoint removed after success
    # convergence against N is stored, ending at the full-sample mean
    assert back["convergence_mean"].sel(qoi="y").values[-1] == pytest.approx(
        float(back["mean"].sel(qoi="y")), rel=1e-12)


SHORT = """
[campaign]
seed = 3
output = "sb.nc"
chunk_size = 16
[model]
name = "short_bearing"
[model.config]
speed_rpm = 3000.0
[parameters.viscosity]
path = "viscosity"
distribution = "uniform"
low = 0.02
high = 0.04
units = "Pa s"
[parameters.load]
path = "load"
distribution = "uniform"
low = 1500.0
high = 2500.0
units = "N"
[design]
method = "sobol"
samples = 64
[pce]
method = "lars"
max_order = 8
qois = ["sommerfeld_number", "eccentricity_ratio"]
"""


def test_short_bearing_closed_forms_through_the_runner(tmp_path):
    ds = run_campaign(_write(tmp_path, SHORT), progress=False, keep_chunks=True)
    cfg = MODELS["short_bearing"].defaults
    r, l, c = 0.5 * cfg["diameter"], cfg["length"], cfg["radial_clearance"]
    mu, w = ds["input_viscosity"].values, ds["input_load"].values
    eps = ds["eccentricity_ratio"].values
    omega = 3000 * 2 * PI / 60
    # per sample: the Ocvirk load equation W(eps) (closed_forms.md) holds (bisection to 1e-15)
    load = (mu * omega * r * l**3 * eps / (4 * c**2 * (1 - eps**2) ** 2)
            * np.sqrt(PI**2 * (1 - eps**2) + 16 * eps**2))
    np.testing.assert_allclose(load, w, rtol=1e-9)
    np.testing.assert_allclose(ds["min_film_thickness"].values, c * (1 - eps), rtol=1e-12)
    assert np.all(ds["status"].values == 0)
    # Sommerfeld number S = k mu / W with mu ~ U(a, b), W ~ U(p, q) independent: exact
    # moments and Sobol indices; a degree <= 8 PCE of mu/W is accurate to ~1e-6.
    k = omega / (2 * PI) * l * 2 * r * (r / c) ** 2
    ex = uniform_ratio_indices(k, 0.02, 0.04, 1500.0, 2500.0)
    sel = {"qoi": "sommerfeld_number"}
    assert float(ds["pce_mean"].sel(sel)) == pytest.approx(ex["mean"], rel=1e-6)
    assert float(ds["pce_std"].sel(sel)) == pytest.approx(math.sqrt(ex["variance"]), rel=1e-4)
    np.testing.assert_allclose(ds["sensitivity_first"].sel(sel).values, ex["first"], atol=1e-4)
    np.testing.assert_allclose(ds["sensitivity_total"].sel(sel).values, ex["total"], atol=1e-4)
    # the sample mean of 64 scrambled-Sobol points is within 1 % of the exact mean
    assert float(ds["mean"].sel(sel)) == pytest.approx(ex["mean"], rel=0.01)
    # onset speed: the running speed meets Lund's threshold there
    assert np.all(ds["stability_margin"].values > 1)
    assert ChunkStore(tmp_path / "sb.nc.chunks").completed_chunks() == [0, 16, 32, 48]


def test_resume_computes_only_missing_chunks_and_matches(tmp_path):
    path = _write(tmp_path, SHORT)
    full = run_campaign(path, progress=False, keep_chunks=True)
    chunks = tmp_path / "sb.nc.chunks"
    (chunks / "chunk_00000016.nc").unlink()
    (chunks / "chunk_00000048.nc").unlink()
    (tmp_path / "sb.nc").unlink()
    with pytest.raises(ConfigError, match="resume it"):
        run_campaign(path, progress=False)
    calls = []
    inner = MODELS["short_bearing"]

    def counting(config):
        model = inner.factory(config)
        orig = model.evaluate

        def evaluate(overrides, rng):
            calls.append(1)
            return orig(overrides, rng)

        model.evaluate = evaluate
        return model

    register_model("short_bearing", counting, defaults=inner.defaults,
                   positive=inner.positive, replace=True)
    try:
        resumed = run_campaign(path, progress=False, resume=True)
    finally:
        MODELS["short_bearing"] = inner
    assert len(calls) == 32 + 1  # two chunks of 16, plus the nominal run
    for name in full.data_vars:
        np.testing.assert_array_equal(resumed[name].values, full[name].values, err_msg=name)


@pytest.mark.slow
def test_sobol_g_saltelli_within_bootstrap_tolerance(tmp_path):
    params = "\n".join(f"[parameters.x{i}]\ndistribution = \"uniform\"\nlow = 0.0\nhigh = 1.0"
                       for i in range(1, 7))
    text = f"""
[campaign]
seed = 2
output = "g.nc"
chunk_size = 4096
[model]
name = "sobol_g"
{params}
[design]
method = "saltelli"
samples = 2048
[sensitivity]
n_bootstrap = 100
"""
    ds = run_campaign(_write(tmp_path, text), progress=False)
    exact = sobol_g_indices()
    s1 = ds["sensitivity_first"].sel(qoi="y").values
    st = ds["sensitivity_total"].sel(qoi="y").values
    # N = 2048 base samples (16,384 runs): standard errors ~0.01-0.02; 0.05 is > 2.5 sigma
    assert np.abs(s1 - exact["first"]).max() < 0.05
    assert np.abs(st - exact["total"]).max() < 0.05
    lo = ds["sensitivity_total_ci_low"].sel(qoi="y").values
    hi = ds["sensitivity_total_ci_high"].sel(qoi="y").values
    assert np.all(lo <= st) and np.all(st <= hi) and ds.attrs["sensitivity_method"] == (
        "saltelli-jansen")


@pytest.mark.parametrize("edit, key, match", [
    (("[design]", "[dezign]"), "dezign", "unknown section"),
    (('name = "ishigami"', 'name = "turbine"'), "model.name",
     "name must be one of 'ishigami', 'sobol_g', 'short_bearing'.*got 'turbine'"),
    (('[parameters.x1]', '[parameters.x1]\npath = "x9"'), "parameters.x1.path",
     "path must reach numbers of the 'ishigami' model config, got 'x9'; allowed: a, b, x1"),
    (('samples = 100', 'samples = 6'), "design.samples",
     r"samples must be >= 8 \(2 \(d \+ 1\) for a sparse lars PCE in 3 parameters\), got 6"),
    (('method = "lars"', 'method = "least_squares"\norder = 10'), "design.samples",
     r"samples must be >= 286 \(the basis size of a degree-10 PCE"),
    (('output = "ish.nc"', 'output = "c.toml/ish.nc"'), "campaign.output",
     "output must be a path in a writable folder"),
    (('seed = 11', 'seed = -1'), "campaign.seed", "seed must be an integer >= 0, got -1"),
    (('method = "lhs"', 'method = "grid"'), "design.method", "method must be one of 'mc'"),
])
def test_config_errors_name_the_key_before_any_sample(tmp_path, edit, key, match):
    text = ISHIGAMI.replace(*edit)
    path = _write(tmp_path, text)
    with pytest.raises(ConfigError, match=match) as info:
        load_campaign(path)
    assert info.value.key == key and info.value.file == str(path)


def test_physical_parameter_support_must_stay_positive(tmp_path):
    text = SHORT.replace('distribution = "uniform"\nlow = 0.02\nhigh = 0.04',
                         'distribution = "normal"\nmean = 0.03\nsd = 0.003')
    with pytest.raises(ConfigError, match=r"\[parameters.viscosity\] normal distribution must "
                                          r"keep 'viscosity' > 0"):
        load_campaign(_write(tmp_path, text))
    bad = SHORT.replace("low = 1500.0\nhigh = 2500.0", "low = 2500.0\nhigh = 1500.0")
    with pytest.raises(ConfigError, match=r"\[parameters.load\] low must be < high"):
        load_campaign(_write(tmp_path, bad))
    with pytest.raises(ConfigError, match=r"\[model.config.sped_rpm\] is not a key of model "
                                          r"'short_bearing'; did you mean 'speed_rpm'\?"):
        load_campaign(_write(tmp_path, SHORT.replace("speed_rpm = 3000.0", "sped_rpm = 1.0")))


def test_paths_with_wildcards_and_indices():
    cfg = {"bearings": [{"c": 1.0}, {"c": 2.0}], "rotor": {"disks": [{"m": 3.0}]}}
    assert get_path(cfg, "bearings.*.c") == [1.0, 2.0]
    out = apply_overrides(cfg, {"bearings.*.c": 5.0, "rotor.disks.0.m": 4.0})
    assert out["bearings"][1]["c"] == 5.0 and out["rotor"]["disks"][0]["m"] == 4.0
    assert cfg["bearings"][0]["c"] == 1.0  # the input is not modified
    with pytest.raises(InvalidInputError, match="got 'rotor.mass'"):
        apply_overrides(cfg, {"rotor.mass": 1.0})


class _Linear:
    """y = x1 + 2 x2 (registered through the public hook)."""

    outputs = None

    def __init__(self, config):
        self.config = config

    def evaluate(self, overrides, rng):
        c = apply_overrides(self.config, overrides)
        return {"y": c["inputs"]["x1"] + 2 * c["inputs"]["x2"]}


def test_register_model_hook_and_gaussian_copula_end_to_end(tmp_path):
    register_model("linear_test", _Linear, defaults={"inputs": {"x1": 0.0, "x2": 0.0}},
                   replace=True)
    try:
        text = """
        [campaign]
        output = "lin.nc"
        [model]
        name = "linear_test"
        [parameters.a]
        path = "inputs.x1"
        distribution = "normal"
        mean = 0.0
        sd = 1.0
        [parameters.b]
        path = "inputs.x2"
        distribution = "normal"
        mean = 1.0
        sd = 1.0
        [correlation]
        parameters = ["a", "b"]
        matrix = [[1.0, 0.5], [0.5, 1.0]]
        [design]
        method = "lhs"
        samples = 20
        [pce]
        method = "least_squares"
        order = 1
        """
        ds = run_campaign(_write(tmp_path, text), progress=False)
    finally:
        MODELS.pop("linear_test")
    # Var(x1 + 2 x2) = 1 + 4 + 2 * 2 * 0.5 = 7, mean 2: the degree-1 PCE on the decorrelated
    # germ (Rosenblatt of the copula) is exact, so only round-off remains.
    assert float(ds["pce_mean"].sel(qoi="y")) == pytest.approx(2.0, abs=1e-9)
    assert float(ds["pce_std"].sel(qoi="y")) == pytest.approx(math.sqrt(7.0), rel=1e-9)
    x = np.stack([ds["input_a"].values, ds["input_b"].values])
    assert np.corrcoef(x)[0, 1] > 0.2  # the samples are correlated (r = 0.5, n = 20)


def test_quadrature_and_morris_campaigns(tmp_path):
    quad = ISHIGAMI.replace('method = "lhs"\nsamples = 100', 'method = "quadrature"\norder = 9')
    quad = quad.replace('method = "lars"\nmax_order = 14', 'method = "quadrature"')
    ds = run_campaign(_write(tmp_path, quad, "q.toml"), progress=False)
    exact = ishigami_indices()
    # 10-point Gauss-Legendre per dimension (1000 nodes), degree-9 projection: the weighted
    # mean is exact to round-off for the polynomial part; sin terms converge spectrally
    # (measured errors ~1e-4 on the indices, 0.005 allowed).
    assert ds.sizes["sample"] == 1000
    assert float(ds["mean"].sel(qoi="y")) == pytest.approx(exact["mean"], rel=1e-6)
    assert np.abs(ds["sensitivity_total"].sel(qoi="y").values - exact["total"]).max() < 0.005
    morris = ISHIGAMI.replace('method = "lhs"\nsamples = 100', 'method = "morris"\nsamples = 30')
    morris = morris.replace('[pce]\nmethod = "lars"\nmax_order = 14\n', "")
    ds = run_campaign(_write(tmp_path, morris, "m.toml"), progress=False)
    mu = ds["morris_mu_star"].sel(qoi="y").values
    # every Ishigami input matters (x3 only through its interaction with x1): each mu*
    # (effect per unit step of the input's probability) is well above 0.5
    assert ds.sizes["sample"] == 30 * 4 and np.all(mu > 0.5)


@pytest.mark.slow
def test_shipped_rotor_example_runs_end_to_end(tmp_path):
    import tomllib

    pytest.importorskip("uqrotor.campaign.models.rotor")
    example = Path(__file__).resolve().parents[2] / "data/campaigns/rotor_sensitivity.toml"
    cfg = tomllib.loads(example.read_text())
    cfg["design"]["samples"] = 10  # 2 (d + 1) = 10 is the least the sparse PCE accepts
    cfg["campaign"]["output"] = str(tmp_path / "rs.nc")
    cfg["statistics"] = {"deterministic": False}
    ds = run_campaign(load_campaign(cfg), progress=False)
    assert np.all(ds["status"].values == 0), ds["message"].values
    # every input reached the rig: the four input columns vary and the threshold responds
    for name in ("clearance", "viscosity", "unbalance", "misalignment"):
        assert np.ptp(ds[f"input_{name}"].values) > 0
    assert np.ptp(ds["threshold_speed"].values) > 1.0  # rad/s
    # a larger clearance lowers the threshold of plain bearings (Lund): rank correlation < 0
    from scipy.stats import spearmanr

    assert spearmanr(ds["input_clearance"].values, ds["threshold_speed"].values)[0] < -0.5
    # the bush tilt reaches the film: the most tilted sample's film is edge-loaded (largest
    # eccentricity along the bearing well above the mid-plane one), and the unbalance drives
    # the 1X response (proportional to it: rank correlation > 0.5)
    k = int(np.argmax(np.abs(ds["input_misalignment"].values)))
    assert ds["max_eccentricity_ratio"].values[k] > ds["eccentricity_ratio"].values[k] + 0.05
    assert spearmanr(ds["input_unbalance"].values,
                     ds["response_amplitude"].values)[0] > 0.5


def test_pce_quantiles_of_the_sommerfeld_number(tmp_path):
    text = SHORT.replace('qois = ["sommerfeld_number", "eccentricity_ratio"]',
                         'qois = ["sommerfeld_number"]')
    ds = run_campaign(_write(tmp_path, text), progress=False)
    # S = k mu / W; P(S <= s) for mu ~ U(a, b), W ~ U(p, q) by 1-D quadrature of
    # P(mu <= s W / k) over W; the surrogate is exact to ~1e-6 and 1e5 draws give quantile
    # errors ~0.3 % (5 % and 95 % levels), so 1 % is > 3 sigma.
    from scipy import integrate, optimize

    cfg = MODELS["short_bearing"].defaults
    r, l, c = 0.5 * cfg["diameter"], cfg["length"], cfg["radial_clearance"]
    k = 3000 / 60 * l * 2 * r * (r / c) ** 2
    a, b, p, q = 0.02, 0.04, 1500.0, 2500.0

    def cdf(s):
        def f(w):
            return np.clip((s * w / k - a) / (b - a), 0, 1) / (q - p)
        return integrate.quad(f, p, q)[0]

    for prob, val in zip(ds["quantile"].values,
                         ds["pce_quantile_value"].sel(qoi="sommerfeld_number").values):
        exact = optimize.brentq(lambda s, prob=prob: cdf(s) - prob, 0.01, 10)
        assert val == pytest.approx(exact, rel=0.01)
