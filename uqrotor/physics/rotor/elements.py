"""Rotor elements: Timoshenko shaft elements, rigid disks and point masses (SI units).

The element matrices come from :mod:`uqrotor.kernels.beam`; DOF ordering per node is
``(x, y, rot_x, rot_y)`` (docs/design/rotor_model.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.kernels.beam import shaft_element_matrices
from uqrotor.physics.rotor.material import Material
from uqrotor.validation import check_int, check_nonnegative, check_positive

__all__ = ["ShaftElement", "Disk", "PointMass", "shear_coefficient"]


def shear_coefficient(poisson_ratio: float, diameter_ratio: float = 0.0) -> float:
    """Timoshenko shear coefficient of a (hollow) circular section (Cowper 1966).

    Parameters
    ----------
    poisson_ratio : float
        Poisson ratio nu.
    diameter_ratio : float
        Inner / outer diameter, in [0, 1).

    Returns
    -------
    float
        kappa = 6 (1 + nu) (1 + m^2)^2 / ((7 + 6 nu)(1 + m^2)^2 + (20 + 12 nu) m^2),
        ``m`` the diameter ratio; 6 (1 + nu) / (7 + 6 nu) for a solid section.

    Examples
    --------
    >>> round(shear_coefficient(0.3), 4)
    0.8864
    """
    m2 = diameter_ratio ** 2
    a = (1.0 + m2) ** 2
    return 6.0 * (1.0 + poisson_ratio) * a / ((7.0 + 6.0 * poisson_ratio) * a
                                                + (20.0 + 12.0 * poisson_ratio) * m2)


@dataclass(frozen=True)
class ShaftElement:
    """Uniform circular (optionally hollow) Timoshenko shaft element.

    Parameters
    ----------
    length : float
        Element length, m.
    outer_diameter : float
        Outer diameter, m.
    material : Material
        Shaft material.
    inner_diameter : float
        Bore diameter, m (0 for a solid shaft).
    shear : bool
        Include shear deformation (Timoshenko); False gives Euler-Bernoulli stiffness.
    rotary_inertia : bool
        Include rotary inertia of the cross-sections.
    gyroscopic : bool
        Include the gyroscopic matrix of the shaft itself.

    Examples
    --------
    >>> steel = Material(youngs_modulus=2.1e11, density=7850.0, poisson_ratio=0.3)
    >>> m, k, g = ShaftElement(0.1, 0.02, steel).matrices()
    >>> m.shape
    (8, 8)
    """

    length: float
    outer_diameter: float
    material: Material
    inner_diameter: float = 0.0
    shear: bool = True
    rotary_inertia: bool = True
    gyroscopic: bool = True

    def __post_init__(self) -> None:
        check_positive("length", self.length, "m")
        do = check_positive("outer_diameter", self.outer_diameter, "m")
        di = check_nonnegative("inner_diameter", self.inner_diameter, "m")
        if di >= do:
            raise InvalidInputError(
                f"inner_diameter must be < outer_diameter = {do} m, got {di}")
        if not isinstance(self.material, Material):
            raise InvalidInputError(f"material must be a Material, got {self.material!r}")

    @property
    def area(self) -> float:
        """Cross-section area, m^2."""
        return math.pi / 4.0 * (self.outer_diameter ** 2 - self.inner_diameter ** 2)

    @property
    def second_moment(self) -> float:
        """Diametral second moment of area I, m^4."""
        return math.pi / 64.0 * (self.outer_diameter ** 4 - self.inner_diameter ** 4)

    @property
    def mass(self) -> float:
        """Element mass, kg."""
        return self.material.density * self.area * self.length

    def matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return the 8x8 mass, stiffness and gyroscopic (per rad/s) matrices.

        Units: kg (kg m, kg m^2 for rotations), N/m (N, N m), kg m^2 (per rad/s of spin).
        """
        mat = self.material
        i = self.second_moment
        if self.shear:
            kappa = shear_coefficient(mat.poisson_ratio,
                                      self.inner_diameter / self.outer_diameter)
            kga = kappa * mat.shear_modulus * self.area
        else:
            kga = 0.0
        rho_a = mat.density * self.area
        rho_i = mat.density * i if self.rotary_inertia else 0.0
        rho_ip = 2.0 * mat.density * i if self.gyroscopic else 0.0
        return shaft_element_matrices(float(self.length), float(mat.youngs_modulus), float(i),
                                      float(kga), float(rho_a), float(rho_i), float(rho_ip))


@dataclass(frozen=True)
class Disk:
    """Rigid disk at a node.

    Parameters
    ----------
    node : int
        Rotor node index.
    mass : float
        Mass, kg.
    polar_inertia : float
        Polar moment of inertia Ip about the shaft axis, kg m^2.
    diametral_inertia : float
        Diametral moment of inertia Id about a transverse axis through the centre, kg m^2.
    name : str
        Label.

    Examples
    --------
    >>> d = Disk.from_geometry(2, diameter=0.095, thickness=0.043, density=7800.0)
    >>> round(d.mass, 3)
    2.377
    """

    node: int
    mass: float
    polar_inertia: float = 0.0
    diametral_inertia: float = 0.0
    name: str = "disk"

    def __post_init__(self) -> None:
        check_int("node", self.node, 0)
        check_positive("mass", self.mass, "kg")
        check_nonnegative("polar_inertia", self.polar_inertia, "kg m^2")
        check_nonnegative("diametral_inertia", self.diametral_inertia, "kg m^2")

    @classmethod
    def from_geometry(cls, node: int, diameter: float, thickness: float, density: float,
                      bore: float = 0.0, name: str = "disk") -> Disk:
        """Disk of a uniform cylinder (outer ``diameter``, ``thickness``, ``bore``; m, kg/m^3).

        Ip = m (r_o^2 + r_i^2) / 2, Id = m (3 (r_o^2 + r_i^2) + t^2) / 12.
        """
        do = check_positive("diameter", diameter, "m")
        t = check_positive("thickness", thickness, "m")
        rho = check_positive("density", density, "kg/m^3")
        di = check_nonnegative("bore", bore, "m")
        if di >= do:
            raise InvalidInputError(f"bore must be < diameter = {do} m, got {di}")
        m = rho * math.pi / 4.0 * (do ** 2 - di ** 2) * t
        r2 = (do ** 2 + di ** 2) / 4.0
        return cls(node, m, 0.5 * m * r2, m * (3.0 * r2 + t * t) / 12.0, name)

    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the 4x4 nodal mass and gyroscopic (per rad/s) matrices."""
        m = np.diag([self.mass, self.mass, self.diametral_inertia, self.diametral_inertia])
        g = np.zeros((4, 4))
        g[2, 3] = self.polar_inertia
        g[3, 2] = -self.polar_inertia
        return m, g


@dataclass(frozen=True)
class PointMass:
    """Translational point mass at a node (no rotary inertia), kg."""

    node: int
    mass: float
    name: str = "point mass"

    def __post_init__(self) -> None:
        check_int("node", self.node, 0)
        check_positive("mass", self.mass, "kg")
