"""Rotor models: shaft elements, disks, supports, rig files (docs/design/rotor_model.md).

=====================  ===============================================================
module                 job
=====================  ===============================================================
``material``           :class:`Material` (E, density, Poisson ratio / shear modulus)
``elements``           :class:`ShaftElement` (Timoshenko), :class:`Disk`, :class:`PointMass`
``rotor``              :class:`Rotor`: assembly of M, K, G and Rayleigh damping
``supports``           bearings at nodes, spring supports, pedestals, loads, probes
``short_bearing``      :class:`ShortBearing`: closed-form bearing with the bearing protocol
``rig``                TOML rig files -> :class:`Rig` (:func:`load_rig`, :func:`build_bearing`)
=====================  ===============================================================

The system (rotor + supports + loads) is :class:`uqrotor.physics.system.RotorSystem`;
``rig`` builds one, so import it as ``uqrotor.physics.rotor.rig`` (not re-exported here: it
depends on ``physics.system``, which depends on this package).
"""

from uqrotor.physics.rotor.elements import Disk, PointMass, ShaftElement, shear_coefficient
from uqrotor.physics.rotor.material import Material
from uqrotor.physics.rotor.rotor import DOF_PER_NODE, Rotor, dof_index
from uqrotor.physics.rotor.short_bearing import ShortBearing
from uqrotor.physics.rotor.supports import (
    RIGID_STIFFNESS_FACTOR,
    BearingSupport,
    Pedestal,
    Probe,
    SpringSupport,
    StaticLoad,
    Unbalance,
)

__all__ = [
    "DOF_PER_NODE",
    "RIGID_STIFFNESS_FACTOR",
    "BearingSupport",
    "Disk",
    "Material",
    "Pedestal",
    "PointMass",
    "Probe",
    "Rotor",
    "ShaftElement",
    "ShortBearing",
    "SpringSupport",
    "StaticLoad",
    "Unbalance",
    "dof_index",
    "shear_coefficient",
]
