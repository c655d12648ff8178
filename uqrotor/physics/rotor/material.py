"""Isotropic elastic material of a shaft (frozen description, SI units)."""

from __future__ import annotations

from dataclasses import dataclass

from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_positive, check_range

__all__ = ["Material"]


@dataclass(frozen=True)
class Material:
    """Linear elastic isotropic material.

    Give the Poisson ratio or the shear modulus (or both, if they are consistent the pair
    is kept as given; the shear modulus wins in the element matrices).

    Parameters
    ----------
    youngs_modulus : float
        Young's modulus E, Pa.
    density : float
        Mass density rho, kg/m^3.
    poisson_ratio : float, optional
        Poisson ratio nu, in (-1, 0.5). Default: derived from G as E/(2G) - 1.
    shear_modulus : float, optional
        Shear modulus G, Pa. Default: E / (2 (1 + nu)).
    name : str
        Label for reports.

    Examples
    --------
    >>> steel = Material(youngs_modulus=2.1e11, density=7850.0, poisson_ratio=0.3)
    >>> round(steel.shear_modulus / 1e9, 2)
    80.77
    """

    youngs_modulus: float
    density: float
    poisson_ratio: float | None = None
    shear_modulus: float | None = None
    name: str = "material"

    def __post_init__(self) -> None:
        e = check_positive("youngs_modulus", self.youngs_modulus, "Pa")
        check_positive("density", self.density, "kg/m^3")
        if self.poisson_ratio is None and self.shear_modulus is None:
            raise InvalidInputError(
                "Material needs poisson_ratio or shear_modulus, got neither")
        if self.poisson_ratio is not None:
            nu = check_range("poisson_ratio", self.poisson_ratio, -1.0, 0.5,
                             low_inclusive=False, high_inclusive=False)
        if self.shear_modulus is not None:
            g = check_positive("shear_modulus", self.shear_modulus, "Pa")
            if self.poisson_ratio is None:
                nu = e / (2.0 * g) - 1.0
                if not -1.0 < nu < 0.5:
                    raise InvalidInputError(
                        f"shear_modulus must give a Poisson ratio E/(2G)-1 in (-1, 0.5), "
                        f"got G = {g} Pa (nu = {nu:.4g})")
                object.__setattr__(self, "poisson_ratio", nu)
        else:
            object.__setattr__(self, "shear_modulus", e / (2.0 * (1.0 + nu)))
