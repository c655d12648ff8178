"""Generic stochastic layer: it sees a model only as ``evaluate(params, rng) -> named arrays``.

======================================  =====================================================
module                                  job (in the order a campaign uses them)
======================================  =====================================================
:mod:`uqrotor.uq.parameters`            uncertain inputs (uniform, normal, truncated normal,
                                        lognormal, beta, fixed), Gaussian copula, germ maps
:mod:`uqrotor.uq.designs`               MC, LHS, Sobol'/Halton QMC, Saltelli, Morris,
                                        quadrature and sparse-grid nodes (seeded)
:mod:`uqrotor.uq.runner`                run a model over the samples: serial, joblib/loky or
                                        Dask; failure statuses; checkpoint chunks; resume
:mod:`uqrotor.uq.polynomial_chaos`      PCE by OLS, LARS, OMP or projection; LOO error;
                                        moments, quantiles, PDF, Sobol from coefficients
:mod:`uqrotor.uq.sensitivity`           Saltelli/Jansen Sobol' (SALib, bootstrap), Morris
:mod:`uqrotor.uq.statistics`            two ensembles compared: mean/median shift with
                                        bootstrap CI, Hodges-Lehmann, Cliff's delta, U test
:mod:`uqrotor.uq.benchmark_functions`   Ishigami and Sobol' G with exact indices (+ models)
:mod:`uqrotor.uq.config_paths`          dotted paths (``bearings.*.viscosity``) into a config
======================================  =====================================================

This package never imports :mod:`uqrotor.physics`; :mod:`uqrotor.campaign` is the glue.
"""

from uqrotor.uq.designs import DESIGN_METHODS, Design, create_design
from uqrotor.uq.parameters import DISTRIBUTIONS, Parameter, ParameterSpace, parse_parameter_space
from uqrotor.uq.polynomial_chaos import PCE_METHODS, PolynomialChaosExpansion, fit_pce
from uqrotor.uq.runner import Model, OutputSpec, run_samples, sample_rng
from uqrotor.uq.sensitivity import (
    MorrisResult,
    SobolIndices,
    morris_screening,
    pce_sobol_indices,
    sobol_indices,
)
from uqrotor.uq.statistics import EnsembleComparison, compare_ensembles

__all__ = [
    # functions
    "parse_parameter_space", "create_design", "run_samples", "sample_rng", "fit_pce",
    "sobol_indices", "morris_screening", "pce_sobol_indices", "compare_ensembles",
    # classes
    "Parameter", "ParameterSpace", "Design", "Model", "OutputSpec",
    "PolynomialChaosExpansion", "SobolIndices", "MorrisResult", "EnsembleComparison",
    # constants
    "DISTRIBUTIONS", "DESIGN_METHODS", "PCE_METHODS",
]
