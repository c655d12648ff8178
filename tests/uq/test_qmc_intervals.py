"""Issue 12 sec. 4: Sobol-index intervals that reflect the quasi-MC error.

SALib's bootstrap resamples scrambled Sobol' points as if they were iid: its intervals are
10-100x wider than the actual error. With ``replicates = R`` independent scramblings the index
is the mean of R unbiased estimates and the interval the Student-t interval of that mean.
Stated rate: over 40 independent Ishigami campaigns (N = 128, R = 8, 5120 runs each; 6
indices each) the 95 % intervals cover the exact index in 88-100 % of the 240 cases (measured
95.4 %; a binomial 95 % count of 240 has a standard deviation of 1.4 %, the 6 indices of a
campaign are correlated), and the typical |error| / half-width is 0.15-0.6 (0.30 for an exact
t interval: median |t_7| / t_7,0.975 = 0.71 / 2.36), where the bootstrap gives < 0.1.
"""

from __future__ import annotations

import numpy as np
import pytest

from uqrotor.uq.benchmark_functions import ishigami, ishigami_indices
from uqrotor.uq.designs import create_design
from uqrotor.uq.parameters import parse_parameter_space
from uqrotor.uq.sensitivity import sobol_indices

PI = np.pi
SPACE = parse_parameter_space({f"x{i}": {"distribution": "uniform", "low": -PI, "high": PI}
                               for i in (1, 2, 3)})
EXACT = ishigami_indices()


def _ratios(replicates: int, n: int, seeds) -> tuple[np.ndarray, list[str]]:
    out, kinds = [], []
    for seed in seeds:
        design = create_design(SPACE, "saltelli", n, seed=seed, replicates=replicates)
        r = sobol_indices(SPACE, design, ishigami(*design.physical), n_bootstrap=50)
        kinds.append(r.interval)
        for est, ci, exact in ((r.first, r.first_ci, EXACT["first"]),
                               (r.total, r.total_ci, EXACT["total"])):
            half = 0.5 * (ci[:, 1] - ci[:, 0])
            np.testing.assert_allclose(0.5 * (ci[:, 1] + ci[:, 0]), est, atol=1e-12)
            out.append(np.abs(est - exact) / half)
    return np.concatenate(out), kinds


def test_replicate_intervals_cover_the_actual_error_at_their_nominal_rate():
    ratios, kinds = _ratios(8, 128, range(40))
    assert set(kinds) == {"replicates"} and ratios.size == 240
    coverage = float(np.mean(ratios <= 1.0))
    assert 0.88 <= coverage <= 1.0, coverage
    assert 0.15 <= float(np.median(ratios)) <= 0.6


def test_bootstrap_intervals_on_one_scrambling_are_far_too_wide():
    # the same 5120 runs as one scrambling: the bootstrap interval dwarfs the error
    ratios, kinds = _ratios(1, 1024, range(4))
    assert set(kinds) == {"bootstrap"}
    assert float(np.median(ratios)) < 0.1


def test_replicates_only_for_saltelli_designs():
    from uqrotor.errors import InvalidInputError

    with pytest.raises(InvalidInputError, match=r"design.replicates must be 1 for method "
                                                r"'sobol'"):
        create_design(SPACE, "sobol", 64, seed=0, replicates=4)
    d = create_design(SPACE, "saltelli", 16, seed=0, replicates=3)
    assert d.size == 3 * 16 * 5 and d.replicates == 3
    # independent scramblings: the three blocks differ
    blocks = np.split(d.unit, 3, axis=1)
    assert not np.allclose(blocks[0], blocks[1])


def test_campaign_with_replicates_says_what_its_intervals_are(tmp_path):
    from uqrotor.campaign import load_campaign, run_campaign
    from uqrotor.errors import ConfigError
    from uqrotor.plotting.uq import _interval_note

    cfg = {"campaign": {"seed": 3, "output": str(tmp_path / "i.nc"), "chunk_size": 400},
           "model": {"name": "ishigami"},
           "parameters": {f"x{i}": {"distribution": "uniform", "low": -PI, "high": PI}
                          for i in (1, 2, 3)},
           "design": {"method": "saltelli", "samples": 32, "replicates": 4},
           "statistics": {"deterministic": False}}
    ds = run_campaign(load_campaign(cfg), progress=False)
    assert ds.sizes["sample"] == 4 * 32 * 5
    assert ds.attrs["sensitivity_interval"] == "replicates"
    lo = ds["sensitivity_total_ci_low"].sel(qoi="y").values
    hi = ds["sensitivity_total_ci_high"].sel(qoi="y").values
    assert np.all(lo < hi)
    # the report's text for each kind of interval
    assert "mean over 4 independent scramblings" in _interval_note(ds.attrs)
    boot = _interval_note({"sensitivity_interval": "bootstrap"})
    assert "10-100x too wide" in boot and "replicates = 8" in boot
    cfg["design"] = {"method": "lhs", "samples": 32, "replicates": 2}
    with pytest.raises(ConfigError, match=r"\[design.replicates\] replicates must be 1 for "
                                          r"method 'lhs'"):
        load_campaign(cfg)
