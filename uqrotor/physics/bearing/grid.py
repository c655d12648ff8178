"""The bearing's (angle x axial) finite-difference grid and its Dirichlet mask.

Nodes: ``theta_i = theta0 + i * 2 pi / n_theta`` (periodic; with an odd ``n_theta`` the
red-black colouring meets itself at the seam, which only makes the sweep there sequential) and
``z_j = -L/2 + j L / (n_axial - 1)`` with rows ``j = 0`` and ``n_axial - 1`` on the bearing
ends (ambient pressure). ``theta0`` is chosen so that grid lines fall on the groove edges
whenever the groove width and pad length are whole multiples of the spacing: then the pads are
represented exactly (see docs/design/bearing_numerics.md for the measured effect).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.physics.bearing.geometry import BearingGeometry
from uqrotor.validation import check_int

__all__ = ["Grid", "BoundaryConditions", "parse_grid", "default_grid", "build_boundary"]

#: the smallest number of grid intervals a groove must span to be resolved
MIN_GROOVE_CELLS = 2.0


@dataclass(frozen=True)
class Grid:
    """Node counts of the Reynolds grid.

    Parameters
    ----------
    n_theta : int
        Nodes around the circumference (>= 16). Even counts give a clean red-black
        colouring; odd counts are allowed (the sweep stays a convergent SOR ordering).
    n_axial : int
        Nodes along the length including both ends (>= 5).
    """

    n_theta: int
    n_axial: int

    def __post_init__(self):
        n_theta = check_int("grid n_theta", self.n_theta, minimum=16)
        n_axial = check_int("grid n_axial", self.n_axial, minimum=5)
        object.__setattr__(self, "n_theta", n_theta)
        object.__setattr__(self, "n_axial", n_axial)

    @property
    def shape(self) -> tuple[int, int]:
        """(n_theta, n_axial)."""
        return (self.n_theta, self.n_axial)

    def __str__(self) -> str:
        return f"{self.n_theta}x{self.n_axial}"


def parse_grid(text: str) -> Grid:
    """Parse ``'64x16'`` into a :class:`Grid` (raises InvalidInputError naming the format)."""
    parts = str(text).lower().split("x")
    if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
        raise InvalidInputError(
            f"grid must be 'N_THETAxN_AXIAL' with two integers, e.g. '64x16', got {text!r}")
    return Grid(int(parts[0]), int(parts[1]))


def default_grid(geometry: BearingGeometry) -> Grid:
    """The default grid: meets the validation tolerances of tests/validation at low cost.

    ``full``: 64 x 17. ``two-axial-groove``: the smallest even ``n_theta >= 64`` whose spacing
    puts nodes on both groove edges (72 for the 20 deg groove), with 17 axial nodes. An odd
    axial count puts a node on the mid-plane and makes the axial force quadrature pure
    Simpson (symmetric); the measured errors against Lund & Thomsen (1978) are in
    docs/design/bearing_numerics.md.
    """
    if geometry.layout == "two-axial-groove":
        w = geometry.groove_width_deg
        for n in range(64, 400, 2):
            d = 360.0 / n
            if _is_multiple(w, d) and _pads_aligned(geometry, d):
                return Grid(n, 17)
        return Grid(128, 17)
    return Grid(64, 17)


def _is_multiple(a: float, d: float) -> bool:
    k = a / d
    return abs(k - round(k)) < 1e-9 and round(k) >= 1


def _pads_aligned(geometry: BearingGeometry, d: float) -> bool:
    centres = [math.degrees(c) for c in geometry.groove_centres_rad]
    w = geometry.groove_width_deg
    edges = [c - 0.5 * w for c in centres]
    return all(_is_multiple((e - edges[0]) % 360.0 or d, d) for e in edges)


@dataclass(frozen=True)
class BoundaryConditions:
    """Grid offset, Dirichlet mask and Dirichlet pressures for one geometry and grid.

    Attributes
    ----------
    theta0 : float
        Angle of node 0 [rad].
    fixed : ndarray of uint8, shape (n_theta, n_axial)
        1 at Dirichlet nodes (bearing ends, grooves, holes).
    pressure : ndarray, shape (n_theta, n_axial)
        Dirichlet pressures [Pa] at fixed nodes, 0 elsewhere.
    supply : ndarray of bool
        True at groove/hole nodes (for inlet flow and thermal mixing).
    """

    theta0: float
    fixed: np.ndarray
    pressure: np.ndarray
    supply: np.ndarray

    @property
    def theta(self) -> np.ndarray:
        """Node angles [rad]."""
        m = self.fixed.shape[0]
        return self.theta0 + np.arange(m) * (2.0 * math.pi / m)


def build_boundary(geometry: BearingGeometry, grid: Grid) -> BoundaryConditions:
    """Place the grid and mark Dirichlet nodes; raise if a groove or hole is not resolved."""
    m, n = grid.shape
    dtheta = 2.0 * math.pi / m
    centres = geometry.groove_centres_rad
    half = 0.5 * geometry.groove_width_rad
    if centres:
        cells = geometry.groove_width_rad / dtheta
        if cells < MIN_GROOVE_CELLS:
            raise InvalidInputError(
                f"grid n_theta = {m} is too coarse to resolve a {geometry.groove_width_deg:g} deg "
                f"groove (it spans {cells:.2f} cells, at least {MIN_GROOVE_CELLS:g} needed); "
                f"use n_theta >= {math.ceil(MIN_GROOVE_CELLS * 360.0 / geometry.groove_width_deg)}")
        theta0 = centres[0] - half  # a node on the first groove's leading edge
    else:
        theta0 = 0.0
    theta = theta0 + np.arange(m) * dtheta
    z = -0.5 * geometry.length + np.arange(n) * (geometry.length / (n - 1))
    supply = np.zeros((m, n), dtype=bool)
    tol = 1e-9 * dtheta
    for c in centres:
        # angular distance from the groove centre, wrapped to [-pi, pi)
        d = (theta - c + math.pi) % (2.0 * math.pi) - math.pi
        inside = np.abs(d) <= half + tol
        supply[inside, 1:-1] = True
    radius = geometry.radius
    for hole in geometry.supply_holes:
        c = math.radians(hole.angle_deg)
        d = (theta - c + math.pi) % (2.0 * math.pi) - math.pi
        dist2 = (radius * d)[:, None] ** 2 + (z[None, :] - hole.axial_position) ** 2
        inside = dist2 <= (0.5 * hole.diameter) ** 2 * (1 + 1e-9)
        inside[:, [0, -1]] = False
        if not inside.any():
            raise InvalidInputError(
                f"grid {grid} is too coarse to resolve the {hole.diameter * 1e3:g} mm supply hole "
                f"at {hole.angle_deg:g} deg: no grid node lies inside it; refine the grid "
                f"(spacing {radius * dtheta * 1e3:.2f} mm x "
                f"{geometry.length / (n - 1) * 1e3:.2f} mm)")
        supply |= inside
    fixed = np.zeros((m, n), dtype=np.uint8)
    fixed[:, 0] = 1
    fixed[:, -1] = 1
    fixed[supply] = 1
    pressure = np.zeros((m, n))
    pressure[supply] = geometry.supply_pressure
    return BoundaryConditions(theta0=theta0, fixed=fixed, pressure=pressure, supply=supply)
