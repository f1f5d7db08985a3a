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
from ..quantities import CART_FIELDS, OVERRIDES

__all__ = ["OVERRIDES", "CART_FIELDS", "CartParams", "Params"]

Array = NDArray[np.float64]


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
