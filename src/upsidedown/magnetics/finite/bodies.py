"""Finite magnets' bodies: shape, dimensions and moment, their outline and the gap between them.

A magnet's ``width`` lies along its cart's ``x``, its ``length`` along the axis (normal to the
cart) and its ``depth`` along ``z`` (a cylinder's width and depth are its diameter); see
:mod:`upsidedown.magnetics.finite` for the frames.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal

from numpy.typing import ArrayLike

from ...errors import MagnetDimensionsError
from ...geometry import rectangle_gap
from .requirement import magpylib

__all__ = [
    "MagnetBody",
    "missing_dimensions",
    "robot_missing_dimensions",
    "magnet_dimensions_error",
    "body_gap",
]


def missing_dimensions(magnet, where: str = "magnet") -> list[str]:
    """Fields ``where.<field>`` a magnet lacks for the finite model (empty when it has enough;
    docs/model.md, "Finite magnets").

    A cylinder needs ``diameter_m`` and ``length_m``, a block ``width_m``, ``depth_m`` and
    ``length_m``; a point dipole (``shape = "dipole"``) either set. For a dipole missing both,
    the fields of the nearer shape (fewer missing; the cylinder on a tie) are named.
    """
    needs = {
        "cylinder": ("diameter_m", "length_m"),
        "block": ("width_m", "depth_m", "length_m"),
    }
    shapes = (magnet.shape,) if magnet.shape in needs else tuple(needs)
    lacking = [[f for f in needs[s] if getattr(magnet, f, None) is None] for s in shapes]
    if any(not fields for fields in lacking):
        return []
    best = min(lacking, key=len)
    return [f"{where}.{f}" for f in best]


def robot_missing_dimensions(robot) -> dict[str, list[str]]:
    """The fields each magnet of ``robot`` lacks for the finite model (docs/model.md, "Finite
    magnets"), by magnet
    (``{"master.magnet": ["master.magnet.length_m"]}``); empty when both have enough."""
    return {
        where: missing
        for where in ("master.magnet", "slave.magnet")
        if (missing := missing_dimensions(getattr(robot, where.split(".")[0]).magnet, where))
    }


def magnet_dimensions_error(problems: dict[str, list[str]]) -> MagnetDimensionsError:
    """The error naming every missing dimension of the finite model (docs/model.md, "Finite
    magnets"): ``problems`` maps a magnet (e.g.
    ``"master.magnet"``) to its missing fields (:func:`missing_dimensions`)."""
    missing = [f for fields in problems.values() for f in fields]
    shown = ", ".join(missing)
    return MagnetDimensionsError(
        f"the finite-magnet model needs the magnets' dimensions: {shown} "
        f"{'is' if len(missing) == 1 else 'are'} not set; give diameter_m and length_m "
        "(cylinder) or width_m, depth_m and length_m (block) in "
        + " and ".join(f"[{w}]" for w in problems)
    )


@dataclass(frozen=True)
class MagnetBody:
    """A uniformly magnetised magnet, magnetised along its axis (its cart's normal).

    Parameters
    ----------
    shape : "cylinder" or "block"
    width_m : float, m
        Extent along the cart's direction of travel (a cylinder's diameter).
    length_m : float, m
        Extent along the axis, normal to the cart's surface.
    depth_m : float, m
        Extent across the plane of motion (a cylinder's diameter).
    moment_Am2 : float, A·m²
        Magnetic moment ``M V``.
    """

    shape: Literal["cylinder", "block"]
    width_m: float
    length_m: float
    depth_m: float
    moment_Am2: float

    def __post_init__(self) -> None:
        if self.shape not in ("cylinder", "block"):
            raise ValueError(f"shape must be 'cylinder' or 'block', got {self.shape!r}")
        for name in ("width_m", "length_m", "depth_m", "moment_Am2"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if self.shape == "cylinder" and self.width_m != self.depth_m:
            raise ValueError("a cylinder's width_m and depth_m are both its diameter")

    @classmethod
    def cylinder(cls, diameter_m: float, length_m: float, moment_Am2: float) -> MagnetBody:
        return cls("cylinder", diameter_m, length_m, diameter_m, moment_Am2)

    @classmethod
    def block(
        cls, width_m: float, length_m: float, depth_m: float, moment_Am2: float
    ) -> MagnetBody:
        return cls("block", width_m, length_m, depth_m, moment_Am2)

    @classmethod
    def from_magnet(
        cls, magnet, moment_Am2: float | None = None, where: str = "magnet"
    ) -> MagnetBody:
        """The body of a :class:`upsidedown.design.Magnet`.

        A magnet recorded as ``shape="dipole"`` (the paper's model) is taken as a cylinder when
        it has ``diameter_m`` and ``length_m``, as a block when it has ``width_m``, ``depth_m``
        and ``length_m``. The moment is the design's ``moment_Am2`` unless given. Without
        dimensions it raises :class:`MagnetDimensionsError` naming the missing fields as
        ``where.<field>`` (e.g. ``where="master.magnet"``).
        """
        moment = magnet.moment_Am2 if moment_Am2 is None else moment_Am2
        missing = missing_dimensions(magnet, where)
        if missing:
            raise magnet_dimensions_error({where: missing})
        shape = magnet.shape
        if shape == "dipole":
            shape = "cylinder" if None not in (magnet.diameter_m, magnet.length_m) else "block"
        if shape == "cylinder":
            return cls.cylinder(magnet.diameter_m, magnet.length_m, moment)
        return cls.block(magnet.width_m, magnet.length_m, magnet.depth_m, moment)

    @property
    def volume_m3(self) -> float:
        if self.shape == "cylinder":
            return math.pi * self.width_m**2 / 4 * self.length_m
        return self.width_m * self.length_m * self.depth_m

    @property
    def magnetization_A_m(self) -> float:
        """Magnetisation ``M = m / V``, A/m."""
        return self.moment_Am2 / self.volume_m3

    def geometry_key(self) -> dict:
        """What the normalised table depends on (not the moment)."""
        return {"shape": self.shape, "w": self.width_m, "l": self.length_m, "d": self.depth_m}

    def with_moment(self, moment_Am2: float) -> MagnetBody:
        return dataclasses.replace(self, moment_Am2=moment_Am2)

    def meshing(self, level: int) -> tuple[int, int, int]:
        """Magpylib meshing triple for a mesh level (see :data:`DEFAULT_MESH`)."""
        level = int(level)
        if level < 1:
            raise ValueError(f"mesh level must be >= 1, got {level}")
        if self.shape == "cylinder":
            return (2 * level, level, level)
        return (level, level, level)

    def magpylib_object(self, position=(0.0, 0.0, 0.0), orientation=None):
        """The Magpylib magnet, axis (local z) magnetised with ``M``, at a pose (paths ok)."""
        magpy = magpylib()

        mag = (0.0, 0.0, self.magnetization_A_m)
        if self.shape == "cylinder":
            return magpy.magnet.Cylinder(
                dimension=(self.width_m, self.length_m),
                magnetization=mag,
                position=position,
                orientation=orientation,
            )
        # local axes (x, y, z) -> (travel, out of plane after the turn, axis)
        return magpy.magnet.Cuboid(
            dimension=(self.width_m, self.depth_m, self.length_m),
            magnetization=mag,
            position=position,
            orientation=orientation,
        )


def body_gap(master: MagnetBody, slave: MagnetBody, rx: ArrayLike, ry: ArrayLike, phi: ArrayLike):
    """Distance between the two magnets' bodies, m; ``<= 0`` when they touch or overlap
    (docs/model.md, "Impossible geometry").

    The outline of each body in the plane of motion (width by length), which for these bodies
    (axes in the plane) contains every other section: :func:`upsidedown.geometry.rectangle_gap`
    (exact for separated bodies; the negative separating-axis depth for overlapping ones).

    Parameters
    ----------
    master, slave : MagnetBody
    rx, ry : arrays, m - slave magnet centre in the master frame.
    phi : array, rad - slave frame rotation (pi: aligned).

    Returns
    -------
    gap : array of the broadcast shape, m
    """
    return rectangle_gap(
        (master.width_m / 2, master.length_m / 2),
        (slave.width_m / 2, slave.length_m / 2),
        rx,
        ry,
        phi,
    )
