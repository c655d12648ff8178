"""Measured data vs simulation: what the model gets wrong, why, and the gain of the fix.

========================================  ===================================================
module                                    job, in the order a diagnosis runs
========================================  ===================================================
:mod:`uqrotor.diagnosis.data`             CSV + sidecar -> ``measurement/1`` dataset (SI),
                                          every error naming file, column/key and value
:mod:`uqrotor.diagnosis.model`            the project's prediction of a measurement, with the
                                          adjustments the effects turn
:mod:`uqrotor.diagnosis.effects`          candidate extensions with units and prior bounds
:mod:`uqrotor.diagnosis.diagnose`         residuals, indicators, fits, BIC ranking, held-out
                                          gain, verdict
:mod:`uqrotor.diagnosis.synthetic`        measured-like data with a hidden effect + noise
:mod:`uqrotor.diagnosis.report`           text table, figure, netCDF with provenance
========================================  ===================================================

Run level (issue 9, docs/design/diagnosis_runs.md): ``measurement/2`` runs of a rig, every
probe and every kind of evidence at once:

========================================  ===================================================
:mod:`uqrotor.diagnosis.causes`           the cause library (diagphys)
:mod:`uqrotor.diagnosis.nuisance`         slow roll, residual unbalance, dc references:
                                          profiled in closed form
:mod:`uqrotor.diagnosis.tolerance`        stated tolerances -> PCE predictive band
:mod:`uqrotor.diagnosis.inference`        one likelihood over all evidence, cause fits
:mod:`uqrotor.diagnosis.selection`        baseline and candidate fits, gain, status
:mod:`uqrotor.diagnosis.verdict`          selection across runs, the verdict, the result
:mod:`uqrotor.diagnosis.run_diagnosis`    :func:`diagnose_runs` (files in, result out)
========================================  ===================================================
"""

from uqrotor.diagnosis.data import MeasurementFileError, load_measurement, write_measurement
from uqrotor.diagnosis.diagnose import CandidateFit, Diagnosis, diagnose, fit_effect
from uqrotor.diagnosis.effects import EFFECTS, Effect, Parameter, effects_for
from uqrotor.diagnosis.model import BASELINE, MeasurementModel
from uqrotor.diagnosis.synthetic import synthesize


def __getattr__(name):   # the run-level API, imported on first use
    lazy = {"diagnose_runs": "run_diagnosis", "RunDiagnosis": "verdict",
            "CandidateResult": "selection", "RunLikelihood": "inference",
            "Tolerance": "tolerance", "tolerance_band": "tolerance",
            "UnbalanceRange": "nuisance", "fit_cause": "inference"}
    if name in lazy:
        import importlib

        return getattr(importlib.import_module(f"uqrotor.diagnosis.{lazy[name]}"), name)
    raise AttributeError(f"module 'uqrotor.diagnosis' has no attribute {name!r}")

__all__ = [
    "load_measurement",
    "write_measurement",
    "synthesize",
    "diagnose",
    "fit_effect",
    "MeasurementModel",
    "BASELINE",
    "EFFECTS",
    "effects_for",
    "Effect",
    "Parameter",
    "CandidateFit",
    "Diagnosis",
    "MeasurementFileError",
    "diagnose_runs",
    "RunDiagnosis",
    "CandidateResult",
    "RunLikelihood",
    "Tolerance",
    "tolerance_band",
    "UnbalanceRange",
    "fit_cause",
]
