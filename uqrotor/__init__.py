"""uqrotor: rotor dynamics on hydrodynamic journal bearings under uncertainty.

The public API is collected here; each name lives in its home module and is imported on
first use (PEP 562), so ``import uqrotor`` stays fast and does not pull in xarray, chaospy
or matplotlib until they are needed. Units are SI throughout (speeds in rad/s unless a name
says ``_rpm``); frames and signs in ``docs/design/frames.md``.

============================  ==========================================================
name                          home module
============================  ==========================================================
BearingGeometry, SupplyHole   uqrotor.physics.bearing.geometry
Grid                          uqrotor.physics.bearing.grid
JournalBearing, OperatingPoint, sommerfeld_number, threshold_crossing
                              uqrotor.physics.bearing.journal_bearing
ReynoldsProblem               uqrotor.physics.bearing.reynolds
lund_stability                uqrotor.physics.bearing.coefficients
Lubricant, get_lubricant, user_oil, ExponentialLaw, VogelLaw, WaltherLaw (oils, ISO VG 32/46/68);
IsothermalModel, EffectiveTemperatureModel, THDModel, ThermalSolution; tilt_from_end_offsets
                              uqrotor.physics.bearing
Material, ShaftElement, Disk, PointMass, Rotor, BearingSupport, SpringSupport, Pedestal,
Unbalance, StaticLoad, Probe  uqrotor.physics.rotor (rig-level unbalance at a node; the
                              DOF-level one of the transient is uqrotor.physics.loads.Unbalance)
RotorSystem                   uqrotor.physics.system
load_rig                      uqrotor.physics.rotor.rig
solve_equilibrium             uqrotor.solvers.equilibrium
modal_analysis, campbell_diagram, critical_speeds, stability_threshold, unbalance_response
                              uqrotor.solvers.modal
TransientModel, TransientResult, simulate_transient
                              uqrotor.solvers.transient
SpeedProfile, RotatingLoad, K1RandomLoad (paper 004's k-1 random load)
                              uqrotor.physics.loads
detect_instability_onset, detect_onset_in_dataset
                              uqrotor.analysis.onset
run_campaign, load_campaign, register_model
                              uqrotor.campaign
compare_ensembles             uqrotor.uq.statistics
RotorModel, BearingTables     uqrotor.campaign.models.rotor (campaign model "rotor")
OnsetModel                    uqrotor.campaign.models.onset (campaign model "onset": run-up onsets)
BearingModel                  uqrotor.campaign.models.bearing (campaign model "bearing")
open_results                  uqrotor.storage.netcdf
============================  ==========================================================
"""

from __future__ import annotations

import importlib

from uqrotor import errors

__version__ = "0.1.0"

_LAZY = {
    "BearingGeometry": "uqrotor.physics.bearing.geometry",
    "SupplyHole": "uqrotor.physics.bearing.geometry",
    "Grid": "uqrotor.physics.bearing.grid",
    "JournalBearing": "uqrotor.physics.bearing.journal_bearing",
    "OperatingPoint": "uqrotor.physics.bearing.journal_bearing",
    "sommerfeld_number": "uqrotor.physics.bearing.journal_bearing",
    "threshold_crossing": "uqrotor.physics.bearing.journal_bearing",
    "ReynoldsProblem": "uqrotor.physics.bearing.reynolds",
    "lund_stability": "uqrotor.physics.bearing.coefficients",
    "Lubricant": "uqrotor.physics.bearing",
    "get_lubricant": "uqrotor.physics.bearing",
    "user_oil": "uqrotor.physics.bearing",
    "ExponentialLaw": "uqrotor.physics.bearing",
    "VogelLaw": "uqrotor.physics.bearing",
    "WaltherLaw": "uqrotor.physics.bearing",
    "THDModel": "uqrotor.physics.bearing",
    "EffectiveTemperatureModel": "uqrotor.physics.bearing",
    "IsothermalModel": "uqrotor.physics.bearing",
    "ThermalSolution": "uqrotor.physics.bearing",
    "tilt_from_end_offsets": "uqrotor.physics.bearing",
    "Material": "uqrotor.physics.rotor",
    "ShaftElement": "uqrotor.physics.rotor",
    "Disk": "uqrotor.physics.rotor",
    "PointMass": "uqrotor.physics.rotor",
    "Rotor": "uqrotor.physics.rotor",
    "BearingSupport": "uqrotor.physics.rotor",
    "SpringSupport": "uqrotor.physics.rotor",
    "Pedestal": "uqrotor.physics.rotor",
    "Unbalance": "uqrotor.physics.rotor",
    "StaticLoad": "uqrotor.physics.rotor",
    "Probe": "uqrotor.physics.rotor",
    "RotorSystem": "uqrotor.physics.system",
    "load_rig": "uqrotor.physics.rotor.rig",
    "solve_equilibrium": "uqrotor.solvers.equilibrium",
    "modal_analysis": "uqrotor.solvers.modal",
    "campbell_diagram": "uqrotor.solvers.modal",
    "critical_speeds": "uqrotor.solvers.modal",
    "stability_threshold": "uqrotor.solvers.modal",
    "unbalance_response": "uqrotor.solvers.modal",
    "TransientModel": "uqrotor.solvers.transient",
    "TransientResult": "uqrotor.solvers.transient",
    "simulate_transient": "uqrotor.solvers.transient",
    "SpeedProfile": "uqrotor.physics.loads",
    "RotatingLoad": "uqrotor.physics.loads",
    "K1RandomLoad": "uqrotor.physics.loads",
    "detect_instability_onset": "uqrotor.analysis.onset",
    "detect_onset_in_dataset": "uqrotor.analysis.onset",
    "run_campaign": "uqrotor.campaign",
    "load_campaign": "uqrotor.campaign",
    "register_model": "uqrotor.campaign",
    "compare_ensembles": "uqrotor.uq.statistics",
    "RotorModel": "uqrotor.campaign.models.rotor",
    "BearingTables": "uqrotor.campaign.models.rotor",
    "OnsetModel": "uqrotor.campaign.models.onset",
    "BearingModel": "uqrotor.campaign.models.bearing",
    "open_results": "uqrotor.storage.netcdf",
    "load_measurement": "uqrotor.diagnosis",
    "diagnose": "uqrotor.diagnosis",
    "synthesize": "uqrotor.diagnosis",
}

__all__ = sorted(_LAZY) + ["errors", "__version__"]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'uqrotor' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return __all__
