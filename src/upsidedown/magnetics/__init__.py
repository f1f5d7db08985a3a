"""Magnetics: the paper's point dipoles (:mod:`.dipole`, Eq. 1-3) and finite magnets
(:mod:`.finite`, Magpylib, an optional extra; imported only when used).

What the statics call is a :class:`MagneticModel`: :class:`DipoleModel` or
:class:`~upsidedown.magnetics.finite.FiniteMagnetModel`.
"""

from .dipole import (
    MU0,
    DipoleModel,
    MagneticModel,
    dipole_energy,
    dipole_field,
    dipole_force,
    dipole_torque,
    planar_dipole_interaction,
)

__all__ = [
    "MU0",
    "dipole_field",
    "dipole_force",
    "dipole_torque",
    "dipole_energy",
    "planar_dipole_interaction",
    "MagneticModel",
    "DipoleModel",
]
