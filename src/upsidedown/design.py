"""Design description: magnets, carts, sheet and the robot, with the paper's prototype.

All quantities are SI and carry their unit in the field name (``height_m``, ``mass_kg``).
Objects are immutable and validated; an unknown field is an error, never ignored.

Geometry is given in each cart's own frame (MODEL.md, "Frames and signs"): origin at the
cart's magnet centre ``Q``, ``x`` along the direction of travel, ``y`` normal to the cart's
surface pointing from the sheet into the cart. The cart's surface is the line ``y = -h``.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from .magnetics import MU0

__all__ = [
    "Magnet",
    "Cart",
    "Sheet",
    "Robot",
    "prototype",
    "ASSUMPTIONS",
]


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", validate_default=True)


class Magnet(_Frozen):
    """A cart's magnet, magnetised normal to the cart surface.

    The point dipole of the paper is described by its ``moment_Am2``. Finite magnets (for the
    Magpylib model) add a shape and dimensions; ``moment_Am2`` then follows from
    ``polarization_T * volume / mu0`` unless given.
    """

    moment_Am2: float = Field(0.995, gt=0, le=1e3, description="dipole moment, A·m²")
    height_m: float = Field(
        0.008, gt=0, le=1.0, description="magnet centre height above the cart's surface, m"
    )
    shape: Literal["dipole", "cylinder", "block"] = Field(
        "dipole", description="dipole (point, the paper's model), cylinder or block"
    )
    diameter_m: float | None = Field(None, gt=0, le=1.0, description="cylinder diameter, m")
    length_m: float | None = Field(
        None, gt=0, le=1.0, description="magnet length along its axis (normal to the cart), m"
    )
    width_m: float | None = Field(None, gt=0, le=1.0, description="block width along x, m")
    depth_m: float | None = Field(None, gt=0, le=1.0, description="block depth along z, m")
    polarization_T: float | None = Field(
        None, gt=0, le=2.0, description="remanent polarisation J = mu0*M of the material, T"
    )

    @model_validator(mode="after")
    def _check_shape(self) -> Magnet:
        if self.shape == "cylinder" and (self.diameter_m is None or self.length_m is None):
            raise ValueError("a cylinder magnet needs diameter_m and length_m")
        if self.shape == "block" and (
            self.width_m is None or self.length_m is None or self.depth_m is None
        ):
            raise ValueError("a block magnet needs width_m, depth_m and length_m")
        if self.length_m is not None and self.length_m / 2 >= self.height_m:
            raise ValueError(
                f"the magnet (length_m={self.length_m}) pokes through the cart surface: "
                f"its half-length must be less than height_m={self.height_m}"
            )
        return self

    @property
    def volume_m3(self) -> float | None:
        """Volume of a finite magnet, m³ (None for a point dipole)."""
        if self.shape == "cylinder":
            return math.pi * self.diameter_m**2 / 4 * self.length_m
        if self.shape == "block":
            return self.width_m * self.depth_m * self.length_m
        return None


class Cart(_Frozen):
    """A cart (master or slave) in its own frame.

    The wheel is the driven wheel on the master and the passive rolling wheel on the slave;
    the skid is point-like. For the master ``wheel_friction`` is the wheel-sheet friction
    coefficient ``mu_0r`` (traction); for the slave it is the rolling resistance ``mu_0f``.
    """

    mass_kg: float = Field(gt=0, le=1e3, description="mass, kg")
    magnet: Magnet
    wheel_x_m: float = Field(description="x of the wheel contact (and axle), m")
    skid_x_m: float = Field(description="x of the skid contact, m")
    wheel_radius_m: float = Field(gt=0, le=1.0, description="wheel radius, m")
    com_x_m: float = Field(description="centre of mass x, relative to the magnet centre, m")
    com_y_m: float = Field(description="centre of mass y, relative to the magnet centre, m")
    wheel_friction: float = Field(
        ge=0, le=2, description="wheel coefficient: traction (master) or rolling resistance"
    )
    skid_friction: float = Field(ge=0, le=2, description="skid friction coefficient")

    @model_validator(mode="after")
    def _check_geometry(self) -> Cart:
        if abs(self.wheel_x_m - self.skid_x_m) <= self.wheel_radius_m:
            raise ValueError(
                f"wheel_x_m={self.wheel_x_m} and skid_x_m={self.skid_x_m} must be more than "
                f"one wheel radius ({self.wheel_radius_m} m) apart"
            )
        if not (min(self.wheel_x_m, self.skid_x_m) < 0 < max(self.wheel_x_m, self.skid_x_m)):
            raise ValueError(
                f"the wheel (x={self.wheel_x_m}) and the skid (x={self.skid_x_m}) must lie on "
                "opposite sides of the magnet (x = 0), otherwise the cart tips over its magnet"
            )
        if self.wheel_radius_m > self.magnet.height_m + abs(self.com_y_m) + 0.5:
            raise ValueError(f"wheel_radius_m={self.wheel_radius_m} is implausibly large")
        return self


class Sheet(_Frozen):
    """The non-magnetic support sheet and the track features around it."""

    thickness_m: float = Field(0.003, gt=0, le=0.2, description="sheet thickness t, m")
    park_thickness_m: float = Field(
        0.020, gt=0, le=0.5, description="gap t_park at the park slot, m"
    )
    ramp_angle_deg: float = Field(
        10.0, gt=0, lt=90, description="ramp angle gamma between the sheets, degrees"
    )
    bend_radius_m: float = Field(
        0.3, gt=0, le=1e3, description="radius rho of the bent sheet (master face), m"
    )
    face: Literal["concave", "convex"] = Field(
        "concave", description="face of the bend the master drives on"
    )

    @model_validator(mode="after")
    def _check(self) -> Sheet:
        if self.park_thickness_m < self.thickness_m:
            raise ValueError(
                f"park_thickness_m={self.park_thickness_m} must not be smaller than "
                f"thickness_m={self.thickness_m}"
            )
        if self.face == "convex" and self.thickness_m >= self.bend_radius_m:
            raise ValueError("on a convex face the sheet must be thinner than bend_radius_m")
        return self


class Robot(_Frozen):
    """The whole design: master, slave, sheet and the environment constants."""

    name: str = "design"
    master: Cart
    slave: Cart
    sheet: Sheet = Sheet()
    gravity_m_s2: float = Field(9.81, gt=0, le=100, description="gravitational acceleration")
    mu0: float = Field(MU0, gt=0, description="magnetic permeability, N/A²")
    motor_torque_limit_Nm: float | None = Field(
        1.2, gt=0, description="largest torque the motor gives at the wheel, N·m"
    )

    def replace(self, **changes: object) -> Robot:
        """A copy with dotted-path changes, validated: ``replace(**{"master.mass_kg": 0.4})``."""
        data = self.model_dump()
        for path, value in changes.items():
            node = data
            keys = path.split(".")
            for key in keys[:-1]:
                if key not in node or not isinstance(node[key], dict):
                    raise KeyError(f"unknown design field {path!r}")
                node = node[key]
            if keys[-1] not in node:
                raise KeyError(f"unknown design field {path!r}")
            node[keys[-1]] = value
        return Robot.model_validate(data)


#: Dimensions the paper does not give (Figure 10 has no numbers): assumed, overridable.
ASSUMPTIONS: dict[str, str] = {
    "master.magnet.height_m": "magnet centre 8 mm above the master surface",
    "slave.magnet.height_m": "magnet centre 6 mm above the slave surface",
    "master.wheel_x_m": "driven wheel 40 mm behind the magnet",
    "master.skid_x_m": "skid 40 mm ahead of the magnet",
    "slave.wheel_x_m": "slave wheel 20 mm behind its magnet (own frame)",
    "slave.skid_x_m": "slave skid 20 mm ahead of its magnet (own frame)",
    "master.wheel_radius_m": "driven wheel radius 16 mm",
    "slave.wheel_radius_m": "slave wheel radius 6 mm",
    "master.com_x_m": "master centre of mass 10 mm behind the magnet",
    "master.com_y_m": "master centre of mass 15 mm above the magnet",
    "slave.com_x_m": "slave centre of mass above its magnet",
    "slave.com_y_m": "slave centre of mass 4 mm above its magnet",
    "sheet.thickness_m": "typical sheet, 3 mm",
    "sheet.park_thickness_m": "parking gap 20 mm (paper's Fig. 14b dashed curve)",
    "sheet.ramp_angle_deg": "ramp angle 10 degrees",
    "sheet.bend_radius_m": "bend radius 0.3 m (Experiment 2)",
    "master.magnet.diameter_m": "NdFeB cylinder 13.5 mm x 6.7 mm at 1.3 T has the paper's moment",
    "slave.magnet.diameter_m": "NdFeB cylinder 13.5 mm x 6.7 mm at 1.3 T has the paper's moment",
}


def prototype() -> Robot:
    """The paper's prototype: Table 1 values plus the assumed Figure 10 dimensions.

    The magnets are point dipoles of 0.995 A·m² (the paper's model). Their shape is also
    recorded as NdFeB cylinders, 13.5 mm diameter x 6.7 mm at 1.3 T (about the same moment),
    so the finite-magnet model can be used on the default design.
    """
    magnet = dict(
        moment_Am2=0.995,
        shape="dipole",
        diameter_m=0.0135,
        length_m=0.0067,
        polarization_T=1.3,
    )
    master = Cart(
        mass_kg=0.200,
        magnet=Magnet(height_m=0.008, **magnet),
        wheel_x_m=-0.040,
        skid_x_m=0.040,
        wheel_radius_m=0.016,
        com_x_m=-0.010,
        com_y_m=0.015,
        wheel_friction=0.67,
        skid_friction=0.05,
    )
    slave = Cart(
        mass_kg=0.045,
        magnet=Magnet(height_m=0.006, **magnet),
        wheel_x_m=-0.020,
        skid_x_m=0.020,
        wheel_radius_m=0.006,
        com_x_m=0.0,
        com_y_m=0.004,
        wheel_friction=0.01,
        skid_friction=0.05,
    )
    return Robot(name="prototype", master=master, slave=slave, sheet=Sheet())
