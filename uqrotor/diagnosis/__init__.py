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
"""

from uqrotor.diagnosis.data import MeasurementFileError, load_measurement, write_measurement
from uqrotor.diagnosis.diagnose import CandidateFit, Diagnosis, diagnose, fit_effect
from uqrotor.diagnosis.effects import EFFECTS, Effect, Parameter, effects_for
from uqrotor.diagnosis.model import BASELINE, MeasurementModel
from uqrotor.diagnosis.synthetic import synthesize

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
]
