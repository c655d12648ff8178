"""uqrotor: rotor dynamics on hydrodynamic journal bearings under uncertainty.

The public API is collected here; each name is imported from its home module. Units are SI
throughout (speeds in rad/s unless a name says ``_rpm``); frames in ``docs/design/frames.md``.
"""

from uqrotor import errors
from uqrotor.physics.bearing import (
    BearingGeometry,
    Grid,
    JournalBearing,
    OperatingPoint,
    ReynoldsProblem,
    SupplyHole,
    lund_stability,
    sommerfeld_number,
)

__version__ = "0.1.0"

__all__ = [
    "BearingGeometry",
    "Grid",
    "JournalBearing",
    "OperatingPoint",
    "ReynoldsProblem",
    "SupplyHole",
    "errors",
    "lund_stability",
    "sommerfeld_number",
    "__version__",
]
