"""Journal-bearing models: geometry, grid, Reynolds solver, equilibrium and coefficients."""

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
from uqrotor.physics.bearing.reynolds import ReynoldsProblem, ReynoldsSolution

__all__ = [
    "LAYOUTS",
    "MODELS",
    "BearingGeometry",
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
