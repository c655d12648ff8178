"""Journal-bearing geometry and boundary conditions (validated, frozen).

Angles are in the global frame of ``docs/design/frames.md``: measured from +x (horizontal)
towards +y (up), the rotation sense. The default downward load acts along 270 deg, so the
``two-axial-groove`` layout puts its grooves at 0 and 180 deg (the horizontal split, +-90 deg
from the load line) unless ``groove_angles_deg`` says otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_choice, check_finite, check_positive, check_range

__all__ = ["LAYOUTS", "SupplyHole", "BearingGeometry"]

LAYOUTS = ("full", "two-axial-groove")

#: clearance ratio c/R above which the thin-film (Reynolds) assumption is not credible
MAX_CLEARANCE_RATIO = 0.02


@dataclass(frozen=True)
class SupplyHole:
    """A circular oil-supply hole in the bush, held at the supply pressure.

    Parameters
    ----------
    diameter : float
        Hole diameter [m].
    angle_deg : float
        Angular position of the hole centre [deg], global frame (from +x towards +y).
    axial_position : float, optional
        Axial position of the hole centre from the bearing mid-plane [m] (default 0).
    """

    diameter: float
    angle_deg: float
    axial_position: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "diameter", check_positive("supply hole diameter",
                                                            self.diameter, "m"))
        object.__setattr__(self, "angle_deg", check_finite("supply hole angle_deg",
                                                           self.angle_deg, "deg"))
        object.__setattr__(self, "axial_position", check_finite(
            "supply hole axial_position", self.axial_position, "m"))


@dataclass(frozen=True)
class BearingGeometry:
    """Plain cylindrical journal bearing: dimensions, layout and boundary pressures.

    Parameters
    ----------
    diameter : float
        Journal (nominal) diameter D [m].
    length : float
        Axial bearing length L [m].
    radial_clearance : float
        Radial clearance c [m]; must satisfy c/R <= 0.02 (thin film).
    layout : {'full', 'two-axial-groove'}
        ``full``: 360 deg bush, periodic in angle, fed at ambient pressure (the film ruptures by
        the cavitation condition). ``two-axial-groove``: two full-length axial grooves held at
        the supply pressure.
    groove_width_deg : float
        Angular width of each axial groove [deg] (default 20).
    groove_angles_deg : tuple of float, optional
        Groove centre angles [deg]; default (0, 180): +-90 deg from a downward load.
    supply_holes : tuple of SupplyHole
        Circular supply holes (any layout), held at the supply pressure.
    supply_pressure : float
        Gauge supply pressure in grooves and holes [Pa] (default 0).
    cavitation_pressure : float
        Gauge cavitation pressure [Pa] (default 0); must not exceed the supply pressure.

    Examples
    --------
    >>> g = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6,
    ...                     layout="two-axial-groove")
    >>> round(g.length_to_diameter, 3)
    0.5
    """

    diameter: float
    length: float
    radial_clearance: float
    layout: str = "full"
    groove_width_deg: float = 20.0
    groove_angles_deg: tuple[float, ...] | None = None
    supply_holes: tuple[SupplyHole, ...] = field(default_factory=tuple)
    supply_pressure: float = 0.0
    cavitation_pressure: float = 0.0

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "diameter", check_positive("diameter", self.diameter, "m"))
        set_(self, "length", check_positive("length", self.length, "m"))
        set_(self, "radial_clearance",
             check_positive("radial_clearance", self.radial_clearance, "m"))
        ratio = self.radial_clearance / self.radius
        if ratio > MAX_CLEARANCE_RATIO:
            raise InvalidInputError(
                f"radial_clearance must be << radius (c/R <= {MAX_CLEARANCE_RATIO}), got "
                f"c = {self.radial_clearance:g} m for R = {self.radius:g} m (c/R = {ratio:.3g})")
        check_choice("layout", self.layout, LAYOUTS)
        set_(self, "groove_width_deg",
             check_range("groove_width_deg", self.groove_width_deg, 0.0, 90.0, "deg",
                         low_inclusive=False))
        if self.groove_angles_deg is not None:
            if self.layout != "two-axial-groove":
                raise InvalidInputError(
                    f"groove_angles_deg is only allowed with layout 'two-axial-groove', "
                    f"got layout {self.layout!r}")
            angles = tuple(check_finite("groove_angles_deg", a, "deg")
                           for a in self.groove_angles_deg)
            if len(angles) < 1:
                raise InvalidInputError("groove_angles_deg must list at least one angle, got ()")
            set_(self, "groove_angles_deg", angles)
        holes = tuple(self.supply_holes)
        for h in holes:
            if not isinstance(h, SupplyHole):
                raise InvalidInputError(
                    f"supply_holes must contain SupplyHole objects, got {type(h).__name__}")
            if abs(h.axial_position) + 0.5 * h.diameter >= 0.5 * self.length:
                raise InvalidInputError(
                    f"supply hole at axial_position {h.axial_position:g} m with diameter "
                    f"{h.diameter:g} m must lie inside the bearing length {self.length:g} m")
        set_(self, "supply_holes", holes)
        set_(self, "supply_pressure", check_finite("supply_pressure", self.supply_pressure, "Pa"))
        set_(self, "cavitation_pressure",
             check_finite("cavitation_pressure", self.cavitation_pressure, "Pa"))
        if self.cavitation_pressure > 0.0 or self.cavitation_pressure > self.supply_pressure:
            raise InvalidInputError(
                "cavitation_pressure must be <= 0 Pa gauge (ambient) and <= supply_pressure "
                f"({self.supply_pressure:g} Pa), got {self.cavitation_pressure:g} Pa")

    @property
    def radius(self) -> float:
        """Journal radius R = D/2 [m]."""
        return 0.5 * self.diameter

    @property
    def length_to_diameter(self) -> float:
        """L/D [-]."""
        return self.length / self.diameter

    @property
    def groove_centres_rad(self) -> tuple[float, ...]:
        """Groove centre angles [rad] (empty for the full layout)."""
        if self.layout != "two-axial-groove":
            return ()
        angles = self.groove_angles_deg if self.groove_angles_deg is not None else (0.0, 180.0)
        return tuple(math.radians(a) for a in angles)

    @property
    def groove_width_rad(self) -> float:
        """Groove angular width [rad]."""
        return math.radians(self.groove_width_deg)
