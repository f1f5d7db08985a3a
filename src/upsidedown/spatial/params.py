"""Inputs of the three-dimensional core: the planar parameters plus the lateral geometry.

:meth:`SpatialParams.from_robot` reads a :class:`~upsidedown.design.Robot`. Every planar
quantity comes from :meth:`upsidedown.statics.Params.from_robot` (so the planar overrides,
``master_mass=...``, work here too); the lateral geometry (track widths, the skids' and
centres of mass' lateral positions, the wheels' side grip) and the magnet arrays are added.
Any of :data:`SPATIAL_OVERRIDES` may be an array (a batch of designs); ``master_magnets`` /
``slave_magnets`` take a :class:`~.magnets.MagnetSet`. SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..design import Robot
from ..statics import CartParams, Params
from .magnets import MagnetSet, single_magnet

__all__ = [
    "DEFAULT_TRACK_WIDTH_M",
    "DEFAULT_SLAVE_SIDE_FRICTION",
    "SPATIAL_OVERRIDES",
    "SpatialCart",
    "SpatialParams",
    "cart_magnets",
    "row_magnets",
    "has_arrays",
]

Array = NDArray[np.float64]

#: Distance between the two wheels of a cart's axle when the design does not give it, m
#: (assumed: a master about 10 cm long, a slave about 5 cm long).
DEFAULT_TRACK_WIDTH_M = {"master": 0.06, "slave": 0.03}

#: Side-grip coefficient of the slave's rolling wheels when the design does not give it
#: (assumed: a hard rubber wheel on the sheet). The master's driven wheels grip sideways with
#: their traction coefficient unless told otherwise (an isotropic Coulomb cone).
DEFAULT_SLAVE_SIDE_FRICTION = 0.5

#: Array overrides of the lateral geometry: name -> (cart, field of :class:`SpatialCart`).
SPATIAL_OVERRIDES: dict[str, tuple[str, str]] = {
    f"{cart}_{field}": (cart, field)
    for cart in ("master", "slave")
    for field in ("track_width", "skid_z", "com_z", "side_friction")
}


@dataclass(frozen=True)
class SpatialCart:
    """One cart in three dimensions (arrays broadcast over a batch of designs; SI).

    ``planar`` holds the planar parameters (mass, magnet height ``h``, wheel and skid ``x``,
    wheel radius, centre of mass ``x, y``, friction coefficients). The wheels are a pair at
    ``(wheel_x, -h, +-track_width/2)``; the skid is at ``(skid_x, -h, skid_z)``; the centre of
    mass at ``(com_x, com_y, com_z)``. ``side_friction`` is the wheels' grip across their
    rolling direction.
    """

    planar: CartParams
    track_width: Array
    skid_z: Array
    com_z: Array
    side_friction: Array
    magnets: MagnetSet


@dataclass(frozen=True)
class SpatialParams:
    """Design parameters of the three-dimensional core (SI; arrays broadcast over designs)."""

    master: SpatialCart
    slave: SpatialCart
    gravity: Array
    mu0: float
    motor_torque_limit: float | None
    planar: Params

    @classmethod
    def from_robot(cls, robot: Robot, **overrides: object) -> SpatialParams:
        """The robot's parameters; planar names (``master_mass``), :data:`SPATIAL_OVERRIDES`
        (``master_track_width``) and ``master_magnets`` / ``slave_magnets`` (a MagnetSet)
        may be overridden by arrays."""
        spatial = {k: overrides.pop(k) for k in list(overrides) if k in SPATIAL_OVERRIDES}
        magnet_sets = {
            k: overrides.pop(k) for k in ("master_magnets", "slave_magnets") if k in overrides
        }
        planar = Params.from_robot(robot, **overrides)
        carts = {}
        for name in ("master", "slave"):
            cart = getattr(robot, name)
            cp: CartParams = getattr(planar, name)
            values = {
                "track_width": _design_value(cart, "track_width_m", DEFAULT_TRACK_WIDTH_M[name]),
                "skid_z": _design_value(cart, "skid_z_m", 0.0),
                "com_z": _design_value(cart, "com_z_m", 0.0),
                "side_friction": _design_value(
                    cart,
                    "side_friction",
                    float(cart.wheel_friction) if name == "master" else DEFAULT_SLAVE_SIDE_FRICTION,
                ),
            }
            for key, (which, field) in SPATIAL_OVERRIDES.items():
                if which == name and key in spatial:
                    values[field] = spatial[key]
            magnets = magnet_sets.get(f"{name}_magnets")
            if magnets is None:
                magnets = cart_magnets(cart, name, cp.moment)
            elif "moment" in {k.removeprefix(f"{name}_") for k in overrides} or (
                "magnet_moment" in overrides
            ):
                raise ValueError(f"{name}_magnets and a moment override cannot both be given")
            carts[name] = SpatialCart(
                planar=cp,
                magnets=magnets,
                **{k: np.asarray(v, dtype=float) for k, v in values.items()},
            )
        return cls(
            master=carts["master"],
            slave=carts["slave"],
            gravity=planar.gravity,
            mu0=planar.mu0,
            motor_torque_limit=planar.motor_torque_limit,
            planar=planar,
        )


def _design_value(cart, field: str, default: float) -> float:
    """A lateral design field of ``cart``, or the assumed default when it is not given."""
    value = getattr(cart, field, None)
    return default if value is None else float(value)


def cart_magnets(cart, role: str, moment: ArrayLike) -> MagnetSet:
    """The cart's magnets as point dipoles in its own frame (docs/model.md, "Heading and the
    lateral direction (three-dimensional model)").

    A cart with ``[[cart.magnets]]`` (``cart.magnets``) has one dipole per entry at
    ``(x_m, y_m - h, z_m)`` (``h = magnet.height_m``, the height of the reference point), its
    moment along its direction; a cart with the single ``[cart.magnet]`` has one dipole at the
    reference point, along ``-y`` on the master and ``+y`` on the slave, of moment ``moment``
    (A·m², may be a batch).
    """
    array = getattr(cart, "magnets", None)
    sign = -1.0 if role == "master" else 1.0
    if not array:
        row = getattr(cart, "magnet_row", None)
        if row is None or row.count == 1:
            return single_magnet(moment, sign)
        return row_magnets(row.count, row.pitch_m, moment, sign, row.axis, row.alternate)
    height = float(cart.magnet.height_m)
    positions = np.array([[m.x_m, m.y_m - height, m.z_m] for m in array], dtype=float)
    moments = np.array([m.moment_Am2 * np.asarray(moment_direction(m)) for m in array])
    return MagnetSet(positions, moments)


def row_magnets(
    count: ArrayLike,
    pitch: ArrayLike,
    moment: ArrayLike,
    sign: float,
    axis: str = "x",
    alternate: bool = False,
) -> MagnetSet:
    """``count`` point dipoles ``pitch`` (m) apart along the cart's ``axis``, centred on its
    reference point, each of moment ``sign * moment`` along its ``y`` (A·m²; reversed every
    other one with ``alternate``). ``count``, ``pitch`` and ``moment`` may be batches
    (broadcast); the set has as many magnets as the largest count, the ones beyond a design's
    own count of zero moment (they exert nothing)."""
    count = np.asarray(count)
    if np.any(count < 1) or np.any(count != np.round(count)):
        raise ValueError(f"a magnet row needs a whole number of magnets >= 1, got {count}")
    count, pitch, moment = np.broadcast_arrays(
        count.astype(float), np.asarray(pitch, dtype=float), np.asarray(moment, dtype=float)
    )
    most = int(count.max()) if count.size else 1
    index = np.arange(most, dtype=float)
    along = (index - (count[..., None] - 1) / 2) * pitch[..., None]  # (..., K)
    active = index < count[..., None]
    flip = np.where(index % 2 == 1, -1.0, 1.0) if alternate else np.ones(most)
    strength = np.where(active, sign * moment[..., None] * flip, 0.0)
    zero = np.zeros_like(along)
    lateral = axis == "z"
    positions = np.stack([zero if lateral else along, zero, along if lateral else zero], -1)
    moments = np.stack([zero, strength, zero], axis=-1)
    return MagnetSet(np.where(active[..., None], positions, 0.0), moments)


def moment_direction(magnet) -> tuple[float, float, float]:
    """Unit moment direction of an array magnet in its cart's frame: ``angle_deg`` measured
    from the cart's ``+y`` towards ``+x`` (a Halbach row along ``x``), else ``direction``
    ``"+y"`` or ``"-y"``."""
    angle = getattr(magnet, "angle_deg", None)
    if angle is not None:
        a = math.radians(angle)
        return (math.sin(a), math.cos(a), 0.0)
    return (0.0, 1.0 if magnet.direction == "+y" else -1.0, 0.0)


def has_arrays(robot: Robot) -> bool:
    """Whether a cart of ``robot`` carries more than one magnet (``[[cart.magnets]]`` or a row
    of more than one)."""
    for cart in (robot.master, robot.slave):
        if (
            getattr(cart, "magnets", None)
            or getattr(cart, "magnet_row", None) is not None
            and (cart.magnet_row.count > 1)
        ):
            return True
    return False
