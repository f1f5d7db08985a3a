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

from ..design import Robot, magnet_half_size_m
from ..magnetics import DipoleModel, MagneticModel
from ..quantities import CART_FIELDS, OVERRIDES

__all__ = [
    "OVERRIDES",
    "CART_FIELDS",
    "CartParams",
    "CartBodies",
    "cart_bodies",
    "MagnetBodies",
    "Params",
    "frozen_values",
]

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
class CartBodies:
    """A cart's magnets' bodies in the plane of motion, for the clearances: rectangles aligned
    with the cart's frame, arrays ``(..., K)`` for ``K`` magnets (m): centre ``(x, y)`` in the
    cart's frame (the single magnet at its origin), half the width along the cart's ``x`` and
    half the length along its ``y`` (the given dimensions, or estimated from the moment for a
    bare dipole: :func:`~upsidedown.design.magnet_half_size_m`)."""

    x: Array
    y: Array
    half_width: Array
    half_length: Array


def frozen_values(value: ArrayLike) -> Array:
    """``value`` (SI, in its own unit) as a float array of its own that cannot be written to:
    a design's numbers stay what they were when it was built, as the solvers keep what they
    derive from them (docs/model.md, "Numerical method")."""
    array = np.array(value, dtype=float)
    array.flags.writeable = False
    return array


def cart_bodies(cart, mu0: float, moment) -> CartBodies:
    """The bodies of ``cart``'s magnets (a :class:`~upsidedown.design.Cart`; docs/model.md,
    "Impossible geometry"): one at the origin,
    a row along ``x`` of ``magnet_row.count`` copies ``pitch_m`` apart (a row across ``z``
    projects onto the single one), or each magnet of ``[[cart.magnets]]`` at ``(x_m, y_m - h)``
    with its own size. ``moment`` (A·m², may be a batch) sizes the single magnet and a row."""
    array = getattr(cart, "magnets", None)
    if array:
        h = cart.magnet.height_m
        sizes = [magnet_half_size_m(m, mu0) for m in array]
        values = ([m.x_m for m in array], [m.height_m - h for m in array],
                  [w for w, _ in sizes], [a for _, a in sizes])  # fmt: skip
        return CartBodies(*(frozen_values(v) for v in values))
    width, length = magnet_half_size_m(cart.magnet, mu0, moment)
    row = getattr(cart, "magnet_row", None)
    count = 1 if row is None or row.axis != "x" else row.count
    along = (np.arange(count) - (count - 1) / 2) * (0.0 if count == 1 else row.pitch_m)
    zero = np.zeros(count)
    return CartBodies(*(frozen_values(v) for v in (along, zero, width[..., None] + zero,
                                                    length[..., None] + zero)))  # fmt: skip


@dataclass(frozen=True)
class MagnetBodies:
    """Both carts' magnets' bodies (:class:`CartBodies`; sizes in m), for the clearances."""

    master: CartBodies
    slave: CartBodies


@dataclass(frozen=True)
class Params:
    """Design parameters as broadcastable arrays (SI); what the batched core consumes.

    Build it with :meth:`from_robot`, overriding any of :data:`OVERRIDES` with arrays (copied:
    its arrays are its own and read-only, so that what a solve derives from a design and keeps
    stays true; for another design, build another).
    """

    master: CartParams
    slave: CartParams
    gravity: Array
    mu0: float
    motor_torque_limit: float | None
    magnet_bodies: MagnetBodies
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
            return CartParams(**{k: frozen_values(v) for k, v in values.items()})

        master, slave = cart(robot.master, "master"), cart(robot.slave, "slave")
        bodies = MagnetBodies(
            cart_bodies(robot.master, robot.mu0, master.moment),
            cart_bodies(robot.slave, robot.mu0, slave.moment),
        )
        return cls(
            master=master,
            slave=slave,
            magnet_bodies=bodies,
            gravity=frozen_values(overrides.get("gravity", robot.gravity_m_s2)),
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
