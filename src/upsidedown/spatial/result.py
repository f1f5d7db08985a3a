"""The solved three-dimensional configurations: :class:`SpatialEquilibrium`.

It carries every field of the planar :class:`~upsidedown.statics.Equilibrium` under the same
name and meaning (a wheel pair's normal force is the sum over the pair, the master's traction
the sum of its two wheels), so that tables and sweeps read both alike, plus the lateral
quantities of the three-dimensional model. SI units; arrays over the batch shape.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..statics import Equilibrium
from ..statics.result import FLOAT_FIELDS as PLANAR_FLOAT_FIELDS

__all__ = [
    "SpatialEquilibrium",
    "SPATIAL_FIELDS",
    "ALL_FLOAT_FIELDS",
    "SIDE_SPLIT_MODEL",
    "SLAVE_MODEL",
]

Array = NDArray[np.float64]

#: How the margin splits an axle's side force between its wheels (reported with results).
SIDE_SPLIT_MODEL = "most favourable split of the side force between the two driven wheels"

#: How the slave's lateral position and yaw are decided (reported with results).
SLAVE_MODEL = (
    "slave on two free wheels and a skid, heading with the master; lateral offset where its "
    "yaw moment about its axle vanishes"
)

#: The fields the three-dimensional model adds to the planar ones (name: meaning, SI).
SPATIAL_FIELDS: dict[str, str] = {
    "slave_lateral_offset_m": "slave reference point's offset across the track, +z (m)",
    "slave_yaw_couple_Nm": "couple that would hold the slave's yaw (residual, about 0), N·m",
    "slave_side_force_N": "side force of the slave's wheel pair on the slave, along +z (N)",
    "slave_side_margin": "1 - |side force| / (side grip x the pair's normal force)",
    "slave_wheel0_normal_N": "normal force, slave wheel on the +z side (N)",
    "slave_wheel1_normal_N": "normal force, slave wheel on the -z side (N)",
    "slave_course_stiffness_N": "yaw moment about the slave's axle per metre of lateral offset "
    "(> 0 steers it back), N·m/m",
    "slave_course_growth_per_m": "growth rate of a small lateral disturbance per metre of "
    "travel (> 0 grows), 1/m",
    "magnetic_force_z_N": "magnetic force on the master, z (master frame), N",
    "magnetic_torque_master_x_Nm": "magnetic torque on the master about x (roll), N·m",
    "magnetic_torque_master_y_Nm": "magnetic torque on the master about y (yaw), N·m",
    "master_wheel0_normal_N": "normal force, master wheel on the +z side (N)",
    "master_wheel1_normal_N": "normal force, master wheel on the -z side (N)",
    "master_wheel0_traction_N": "traction of the master wheel on the +z side, +x (N)",
    "master_wheel1_traction_N": "traction of the master wheel on the -z side, +x (N)",
    "master_side_force_N": "summed side force of the master's wheels, along +z (N)",
    "master_wheel0_side_force_N": "side force of the +z wheel at the most favourable split (N)",
    "master_wheel1_side_force_N": "side force of the -z wheel at the most favourable split (N)",
    "master_wheel0_usage": "cone usage of the master wheel on the +z side",
    "master_wheel1_usage": "cone usage of the master wheel on the -z side",
    "traction_only_margin": "1 - the worst wheel's usage by its traction alone (no side force)",
}


@dataclass(frozen=True)
class SpatialEquilibrium:
    """Solved configurations of the three-dimensional model (SI; arrays over the batch shape).

    ``planar`` holds the planar fields (see :class:`~upsidedown.statics.Equilibrium`; its
    ``failures`` are the full three-dimensional flags), ``extra`` the fields of
    :data:`SPATIAL_FIELDS`.
    """

    planar: Equilibrium
    extra: dict[str, Array]

    def __getattr__(self, name: str):
        if name in ("planar", "extra"):
            raise AttributeError(name)
        if name in self.extra:
            return self.extra[name]
        return getattr(self.planar, name)

    @property
    def ok(self) -> NDArray[np.bool_]:
        return self.planar.failures == 0

    @property
    def shape(self) -> tuple[int, ...]:
        return self.planar.shape

    def as_dict(self) -> dict[str, Array]:
        return {**self.planar.as_dict(), **self.extra}

    def apply(self, function: Callable[[np.ndarray], np.ndarray]) -> SpatialEquilibrium:
        """The same configurations with ``function`` applied to every field."""
        return SpatialEquilibrium(
            self.planar.apply(function), {k: function(v) for k, v in self.extra.items()}
        )


#: Every float field of a :class:`SpatialEquilibrium`.
ALL_FLOAT_FIELDS = (*PLANAR_FLOAT_FIELDS, *SPATIAL_FIELDS)
