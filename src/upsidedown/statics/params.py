"""The batched core's inputs: design parameters as broadcastable arrays (SI).

:meth:`Params.from_robot` reads a :class:`~upsidedown.design.Robot`; any quantity of
:data:`OVERRIDES` may be replaced by an array (a batch of designs). The names and the design
fields they set come from :mod:`upsidedown.quantities`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from operator import attrgetter

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..design import Robot
from ..magnetics import DipoleModel, MagneticModel

__all__ = ["OVERRIDES", "CART_FIELDS", "CartParams", "Params"]

Array = NDArray[np.float64]

#: Names accepted by :meth:`Params.from_robot` as array overrides, with the design field(s).
OVERRIDES: dict[str, tuple[str, ...]] = {
    "master_mass": ("master.mass_kg",),
    "slave_mass": ("slave.mass_kg",),
    "magnet_moment": ("master.magnet.moment_Am2", "slave.magnet.moment_Am2"),
    "master_moment": ("master.magnet.moment_Am2",),
    "slave_moment": ("slave.magnet.moment_Am2",),
    "master_wheel_friction": ("master.wheel_friction",),
    "master_skid_friction": ("master.skid_friction",),
    "slave_wheel_friction": ("slave.wheel_friction",),
    "slave_skid_friction": ("slave.skid_friction",),
    "master_magnet_height": ("master.magnet.height_m",),
    "slave_magnet_height": ("slave.magnet.height_m",),
    "master_com_x": ("master.com_x_m",),
    "master_com_y": ("master.com_y_m",),
    "gravity": ("gravity_m_s2",),
}

#: Each cart parameter of the solvers and the design field it comes from (path in a Cart).
CART_FIELDS: dict[str, str] = {
    "mass": "mass_kg",
    "height": "magnet.height_m",
    "wheel_x": "wheel_x_m",
    "skid_x": "skid_x_m",
    "wheel_radius": "wheel_radius_m",
    "com_x": "com_x_m",
    "com_y": "com_y_m",
    "wheel_friction": "wheel_friction",
    "skid_friction": "skid_friction",
    "moment": "magnet.moment_Am2",
}


@dataclass(frozen=True)
class CartParams:
    """One cart's parameters as arrays (SI)."""

    mass: Array
    height: Array
    wheel_x: Array
    skid_x: Array
    wheel_radius: Array
    com_x: Array
    com_y: Array
    wheel_friction: Array
    skid_friction: Array
    moment: Array


@dataclass(frozen=True)
class Params:
    """Design parameters as broadcastable arrays; what the batched core consumes.

    Build it with :meth:`from_robot`, overriding any of :data:`OVERRIDES` with arrays.
    """

    master: CartParams
    slave: CartParams
    gravity: Array
    mu0: float
    motor_torque_limit: float | None
    magnetic_model: MagneticModel | None = field(default=None, compare=False)

    @classmethod
    def from_robot(cls, robot: Robot, **overrides: ArrayLike) -> Params:
        unknown = set(overrides) - set(OVERRIDES)
        if unknown:
            raise KeyError(
                f"unknown parameter override(s) {sorted(unknown)}; known: {sorted(OVERRIDES)}"
            )

        key_of = {path: key for key, path in CART_FIELDS.items()}

        def cart(c, prefix: str) -> CartParams:
            values = {key: attrgetter(path)(c) for key, path in CART_FIELDS.items()}
            for name, paths in OVERRIDES.items():
                if name not in overrides:
                    continue
                for path in paths:
                    if path.startswith(prefix + "."):
                        values[key_of[path.removeprefix(prefix + ".")]] = overrides[name]
            return CartParams(**{k: np.asarray(v, dtype=float) for k, v in values.items()})

        return cls(
            master=cart(robot.master, "master"),
            slave=cart(robot.slave, "slave"),
            gravity=np.asarray(overrides.get("gravity", robot.gravity_m_s2), dtype=float),
            mu0=robot.mu0,
            motor_torque_limit=robot.motor_torque_limit_Nm,
        )

    def magnets(self) -> MagneticModel:
        """The magnetic model in use (point dipoles unless another was attached)."""
        if self.magnetic_model is not None:
            return self.magnetic_model
        return DipoleModel(self.master.moment, self.slave.moment, self.mu0)

    def with_magnetic_model(self, model: MagneticModel) -> Params:
        return dataclasses.replace(self, magnetic_model=model)
