"""Journal-bearing models: geometry, grid, Reynolds solver, equilibrium and coefficients.

==================  ==========================================================================
module              job
==================  ==========================================================================
geometry, grid      dimensions, layout, Reynolds grid and Dirichlet mask
reynolds            the Reynolds problem: cavitation 'reynolds' / 'none' (numba kernels in
                    ``uqrotor.kernels.reynolds``) and mass-conserving 'jfo'
                    (``uqrotor.kernels.jfo``)
lubricant           viscosity-temperature laws, oil properties, ISO VG catalogue
thermal             isothermal / effective / THD models (kernel ``uqrotor.kernels.energy``)
journal_bearing     JournalBearing: force, equilibrium (thermal, tilt), coefficients, Lund
misalignment        tilt from end offsets, film thickness, minimum film, load at fixed eps
coefficients        dimensionless coefficients, load frame, Lund stability
config              [bearing] TOML tables
ocvirk              closed forms of the static short (Ocvirk) bearing, numba-free
==================  ==========================================================================
"""

# Lazy exports (PEP 562): importing one submodule (the short model's config, geometry, closed
# forms) does not import the Reynolds and energy kernels, i.e. numba (issue 12).
_EXPORTS = {
    'LundStability': 'coefficients',
    'dimensionless_coefficients': 'coefficients',
    'load_frame': 'coefficients',
    'lund_stability': 'coefficients',
    'to_load_frame': 'coefficients',
    'LAYOUTS': 'geometry',
    'BearingGeometry': 'geometry',
    'SupplyHole': 'geometry',
    'Grid': 'grid',
    'default_grid': 'grid',
    'parse_grid': 'grid',
    'MODELS': 'journal_bearing',
    'JournalBearing': 'journal_bearing',
    'OperatingPoint': 'journal_bearing',
    'film_outputs': 'journal_bearing',
    'sommerfeld_number': 'journal_bearing',
    'threshold_crossing': 'journal_bearing',
    'CATALOGUE': 'lubricant',
    'ExponentialLaw': 'lubricant',
    'Lubricant': 'lubricant',
    'ViscosityLaw': 'lubricant',
    'VogelLaw': 'lubricant',
    'WaltherLaw': 'lubricant',
    'get_lubricant': 'lubricant',
    'user_oil': 'lubricant',
    'film_thickness': 'misalignment',
    'load_at': 'misalignment',
    'minimum_film': 'misalignment',
    'tilt_from_end_offsets': 'misalignment',
    'CAVITATION_MODELS': 'reynolds',
    'ReynoldsProblem': 'reynolds',
    'ReynoldsSolution': 'reynolds',
    'THERMAL_MODELS': 'thermal',
    'EffectiveTemperatureModel': 'thermal',
    'IsothermalModel': 'thermal',
    'THDModel': 'thermal',
    'ThermalModel': 'thermal',
    'ThermalSolution': 'thermal',
    'ThermalSolver': 'thermal',
    'make_thermal_model': 'thermal',
}


__all__ = [
    "CATALOGUE",
    "CAVITATION_MODELS",
    "LAYOUTS",
    "MODELS",
    "THERMAL_MODELS",
    "BearingGeometry",
    "EffectiveTemperatureModel",
    "ExponentialLaw",
    "IsothermalModel",
    "Lubricant",
    "THDModel",
    "ThermalModel",
    "ThermalSolution",
    "ThermalSolver",
    "ViscosityLaw",
    "VogelLaw",
    "WaltherLaw",
    "film_thickness",
    "get_lubricant",
    "load_at",
    "make_thermal_model",
    "minimum_film",
    "tilt_from_end_offsets",
    "user_oil",
    "Grid",
    "JournalBearing",
    "LundStability",
    "OperatingPoint",
    "ReynoldsProblem",
    "ReynoldsSolution",
    "SupplyHole",
    "default_grid",
    "dimensionless_coefficients",
    "film_outputs",
    "load_frame",
    "lund_stability",
    "parse_grid",
    "sommerfeld_number",
    "threshold_crossing",
    "to_load_frame",
]


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
