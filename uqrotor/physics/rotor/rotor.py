"""Free-free rotor: shaft elements in a row, disks, point masses, Rayleigh damping.

Global DOF ``4 * node + j`` with ``j`` = 0: x, 1: y, 2: rot_x, 3: rot_y (m and rad; see
docs/design/rotor_model.md). Equation of motion of the free rotor::

    M q'' + (C + Omega G) q' + K q = f,   C = alpha M + beta K.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.physics.rotor.elements import Disk, PointMass, ShaftElement
from uqrotor.validation import check_nonnegative

__all__ = ["Rotor", "DOF_PER_NODE", "dof_index"]

#: lateral DOFs per node: x, y, rot_x, rot_y
DOF_PER_NODE = 4
_DIRECTIONS = {"x": 0, "y": 1, "rot_x": 2, "rot_y": 3}


def dof_index(node: int, direction: str) -> int:
    """Global DOF index of ``direction`` ("x", "y", "rot_x", "rot_y") at ``node``."""
    return DOF_PER_NODE * node + _DIRECTIONS[direction]


@dataclass(frozen=True)
class Rotor:
    """Shaft elements in a row (node ``i`` between elements ``i-1`` and ``i``) plus inertias.

    Parameters
    ----------
    elements : sequence of ShaftElement
        From the drive end (z = 0) to the non-drive end.
    disks : sequence of Disk
    point_masses : sequence of PointMass
    rayleigh_alpha : float
        Mass-proportional damping factor alpha, 1/s.
    rayleigh_beta : float
        Stiffness-proportional damping factor beta, s.

    Examples
    --------
    >>> from uqrotor.physics.rotor.material import Material
    >>> steel = Material(2.1e11, 7850.0, poisson_ratio=0.3)
    >>> rotor = Rotor([ShaftElement(0.25, 0.05, steel)] * 4)
    >>> rotor.n_nodes, rotor.n_dof
    (5, 20)
    """

    elements: Sequence[ShaftElement]
    disks: Sequence[Disk] = field(default_factory=tuple)
    point_masses: Sequence[PointMass] = field(default_factory=tuple)
    rayleigh_alpha: float = 0.0
    rayleigh_beta: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "elements", tuple(self.elements))
        object.__setattr__(self, "disks", tuple(self.disks))
        object.__setattr__(self, "point_masses", tuple(self.point_masses))
        if len(self.elements) == 0:
            raise InvalidInputError("elements must hold at least one ShaftElement, got none")
        for e in self.elements:
            if not isinstance(e, ShaftElement):
                raise InvalidInputError(f"elements must be ShaftElement objects, got {e!r}")
        for d in (*self.disks, *self.point_masses):
            if d.node >= self.n_nodes:
                raise InvalidInputError(
                    f"node of {d.name!r} must be in [0, {self.n_nodes - 1}], got {d.node}")
        check_nonnegative("rayleigh_alpha", self.rayleigh_alpha, "1/s")
        check_nonnegative("rayleigh_beta", self.rayleigh_beta, "s")

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return len(self.elements) + 1

    @property
    def n_dof(self) -> int:
        """Number of rotor DOFs (4 per node)."""
        return DOF_PER_NODE * self.n_nodes

    @property
    def node_positions(self) -> np.ndarray:
        """Axial node positions z, m (node 0 at z = 0)."""
        return np.concatenate([[0.0], np.cumsum([e.length for e in self.elements])])

    @property
    def total_mass(self) -> float:
        """Shaft + disks + point masses, kg."""
        return (sum(e.mass for e in self.elements) + sum(d.mass for d in self.disks)
                + sum(p.mass for p in self.point_masses))

    def node_at(self, position: float, tol: float = 1e-9) -> int:
        """Index of the node at axial ``position`` (m); raises if none lies within ``tol`` m."""
        z = self.node_positions
        i = int(np.argmin(np.abs(z - position)))
        if abs(z[i] - position) > tol * max(1.0, z[-1]):
            raise InvalidInputError(
                f"position must be a node position of the rotor (m, nodes at "
                f"{np.array2string(z, precision=4)}), got {position}")
        return i

    def _assemble(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        n = self.n_dof
        m = np.zeros((n, n))
        k = np.zeros((n, n))
        g = np.zeros((n, n))
        for i, e in enumerate(self.elements):
            me, ke, ge = e.matrices()
            s = slice(DOF_PER_NODE * i, DOF_PER_NODE * i + 8)
            m[s, s] += me
            k[s, s] += ke
            g[s, s] += ge
        for d in self.disks:
            md, gd = d.matrices()
            s = slice(DOF_PER_NODE * d.node, DOF_PER_NODE * d.node + 4)
            m[s, s] += md
            g[s, s] += gd
        for p in self.point_masses:
            j = DOF_PER_NODE * p.node
            m[j, j] += p.mass
            m[j + 1, j + 1] += p.mass
        return m, k, g

    def mass_matrix(self) -> np.ndarray:
        """Global mass matrix (n_dof x n_dof; kg, kg m, kg m^2)."""
        return self._assemble()[0]

    def stiffness_matrix(self) -> np.ndarray:
        """Global shaft stiffness matrix (N/m, N, N m)."""
        return self._assemble()[1]

    def gyroscopic_matrix(self) -> np.ndarray:
        """Global gyroscopic matrix G (skew; multiply by the spin speed in rad/s)."""
        return self._assemble()[2]

    def damping_matrix(self) -> np.ndarray:
        """Rayleigh damping ``alpha M + beta K`` (N s/m ...)."""
        m, k, _ = self._assemble()
        return self.rayleigh_alpha * m + self.rayleigh_beta * k
