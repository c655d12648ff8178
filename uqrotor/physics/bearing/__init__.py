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
==================  ==========================================================================
"""

from uqrotor.physics.bearing.coefficients import (
    LundStability,
    dimensionless_coefficients,
    load_frame,
    lund_stability,
    to_load_frame,
)
from uqrotor.physics.bearing.geometry import LAYOUTS, BearingGeometry, SupplyHole
from uqrotor.physics.bearing.grid import Grid, default_grid, parse_grid
from uqrotor.physics.bearing.journal_bearing import (
    MODELS,
    JournalBearing,
    OperatingPoint,
    film_outputs,
    sommerfeld_number,
    threshold_crossing,
)
from uqrotor.physics.bearing.lubricant import (
    CATALOGUE,
    ExponentialLaw,
    Lubricant,
    ViscosityLaw,
    VogelLaw,
    WaltherLaw,
    get_lubricant,
    user_oil,
)
from uqrotor.physics.bearing.misalignment import (
    film_thickness,
    load_at,
    minimum_film,
    tilt_from_end_offsets,
)
from uqrotor.physics.bearing.reynolds import (
    CAVITATION_MODELS,
    ReynoldsProblem,
    ReynoldsSolution,
)
from uqrotor.physics.bearing.thermal import (
    THERMAL_MODELS,
    EffectiveTemperatureModel,
    IsothermalModel,
    THDModel,
    ThermalModel,
    ThermalSolution,
    ThermalSolver,
    make_thermal_model,
)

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
