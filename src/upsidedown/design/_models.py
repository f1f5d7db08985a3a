"""The validated design objects: magnets, carts, sheet and the robot (SI; the frames are
described in :mod:`upsidedown.design`)."""

from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator, model_validator

from ..geometry import cart_contacts, rectangle_circle_clearance
from ..magnetics import MU0
from ._overlap import _check_magnets_apart

__all__ = [
    "Magnet",
    "ArrayMagnet",
    "MagnetRow",
    "Cart",
    "Sheet",
    "Robot",
    "NDFEB_POLARIZATION_T",
]

#: Remanent polarisation assumed for a magnet whose material is not given (sintered NdFeB), T.
NDFEB_POLARIZATION_T = 1.3


class _Frozen(BaseModel):
    model_config = ConfigDict(
        frozen=True, extra="forbid", validate_default=True, allow_inf_nan=False
    )

    @field_validator("*", mode="before")
    @classmethod
    def _no_text_for_numbers(cls, value: object, info: ValidationInfo) -> object:
        """A number field takes a number: not ``true``, not ``"8mm"`` (Pydantic would coerce)."""
        name = info.field_name or ""
        field_type = cls.model_fields[name].annotation if name else None
        annotation = str(field_type) if name else ""
        if field_type is bool and not isinstance(value, bool):  # not "yes", not 1
            raise ValueError(f"expected true or false, got {_shown(value)}")
        if field_type is int and isinstance(value, (bool, str)):  # not "3", not true
            raise ValueError(f"expected a whole number, got {_shown(value)}")
        if "float" not in annotation:
            return value
        if isinstance(value, bool):
            raise ValueError(f"expected a number, got the boolean {str(value).lower()}")
        if isinstance(value, str):
            hint = ""
            if name.endswith("_m"):
                hint = "; lengths are plain numbers in metres, e.g. 0.008 for 8 mm"
            raise ValueError(f"expected a number, got the text {value!r}{hint}")
        return value


def _shown(value: object) -> str:
    """A value as a message shows it: ``the text '3'``, ``the boolean true``, ``1``."""
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"the text {value!r}"
    return repr(value)


def _volume(fields: dict[str, Any]) -> float | None:
    """Volume (m³) of the finite magnet the fields describe (dimensions of its shape, or of
    the cylinder/block a ``dipole`` records), None when they do not describe one."""
    try:
        d, length = fields.get("diameter_m"), fields.get("length_m")
        w, depth = fields.get("width_m"), fields.get("depth_m")
        shape = fields.get("shape", "dipole")
        if shape in ("cylinder", "dipole") and d is not None and length is not None:
            return math.pi * float(d) ** 2 / 4 * float(length)
        if shape in ("block", "dipole") and not (w is None or depth is None or length is None):
            return float(w) * float(depth) * float(length)
    except (TypeError, ValueError):
        return None
    return None


class Magnet(_Frozen):
    """A cart's magnet, magnetised normal to the cart surface.

    The point dipole of the paper is described by its ``moment_Am2``. Finite magnets (for the
    Magpylib model) add a shape and dimensions; ``moment_Am2`` then follows from
    ``polarization_T * volume / mu0`` unless given. When both are given the moment is what
    both models use (the finite model magnetises the body with ``M = m / V``, so a moment
    sweep stays consistent) and ``polarization_T`` is a record of the material.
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

    @model_validator(mode="before")
    @classmethod
    def _moment_from_polarization(cls, data: object) -> object:
        """A finite magnet given by polarisation and no moment: ``m = J V / mu0``."""
        if not isinstance(data, dict) or "moment_Am2" in data or data.get("polarization_T") is None:
            return data
        volume = _volume(data)
        if volume is None:
            return data
        try:
            return {**data, "moment_Am2": float(data["polarization_T"]) * volume / MU0}
        except (TypeError, ValueError):
            return data  # the field validators report the bad value

    @model_validator(mode="after")
    def _check_shape(self) -> Magnet:
        if self.shape == "cylinder" and (self.diameter_m is None or self.length_m is None):
            raise ValueError("shape = 'cylinder': a cylinder magnet needs diameter_m and length_m")
        if self.shape == "block" and (
            self.width_m is None or self.length_m is None or self.depth_m is None
        ):
            raise ValueError("shape = 'block': a block magnet needs width_m, depth_m and length_m")
        if self.length_m is not None and self.length_m / 2 >= self.height_m:
            raise ValueError(
                f"length_m = {self.length_m!r}: the magnet would overlap the sheet (it pokes "
                f"through the cart's surface); expected half its length to be less than "
                f"height_m = {self.height_m!r}"
            )
        return self

    @property
    def polarization(self) -> float | None:
        """Polarisation ``J = mu0 m / V`` of the finite magnet, T (None for a bare dipole)."""
        volume = _volume(self.__dict__)
        return None if volume is None else MU0 * self.moment_Am2 / volume

    @property
    def volume_m3(self) -> float | None:
        """Volume of a finite magnet, m³ (None for a point dipole)."""
        d, length, w, depth = self.diameter_m, self.length_m, self.width_m, self.depth_m
        if self.shape == "cylinder" and d is not None and length is not None:
            return math.pi * d**2 / 4 * length
        if self.shape == "block" and w is not None and depth is not None and length is not None:
            return w * depth * length
        return None  # a point dipole (the validators require a cylinder's or block's sizes)


class ArrayMagnet(Magnet):
    """One magnet of a cart's array (``[[master.magnets]]``), in the cart's own frame.

    Its centre is at ``(x_m, y_m, z_m)``: ``y_m`` its height above the cart's surface (also
    accepted as ``height_m``), ``x_m`` along the cart, ``z_m`` across it (docs/model.md,
    "Heading and the lateral direction (three-dimensional model)"). Its moment points along
    the cart's ``+y`` or ``-y`` (``direction``; a master magnet pointing into the sheet is
    ``-y``, a slave magnet pointing away from it ``+y``: the two attract), or at
    ``angle_deg`` from ``+y`` towards ``+x`` (a Halbach row along the cart). Shape, moment,
    dimensions and polarisation as for :class:`Magnet`.
    """

    x_m: float = Field(0.0, ge=-2.0, le=2.0, description="x of the magnet centre, cart frame, m")
    z_m: float = Field(
        0.0, ge=-2.0, le=2.0, description="lateral position z of the magnet centre, m"
    )
    direction: Literal["+y", "-y"] = Field(
        "-y", description="moment along the cart's +y (away from the sheet) or -y (into it)"
    )
    angle_deg: float | None = Field(
        None, ge=-360.0, le=360.0, description="moment direction from +y towards +x, degrees"
    )

    @model_validator(mode="before")
    @classmethod
    def _y_is_height(cls, data: object) -> object:
        """``y_m`` is the magnet centre's height above the surface: ``height_m`` by its name
        in the three-dimensional model."""
        if not isinstance(data, dict) or "y_m" not in data:
            return data
        data = dict(data)
        y = data.pop("y_m")
        if "height_m" in data and data["height_m"] != y:
            raise ValueError(
                f"y_m = {y!r} and height_m = {data['height_m']!r}: both give the magnet's "
                "height above the surface; give y_m only"
            )
        data["height_m"] = y
        return data

    @property
    def y_m(self) -> float:
        """Height of the magnet centre above the cart's surface, m."""
        return self.height_m


class MagnetRow(_Frozen):
    """The cart's single magnet repeated in a row (``[master.magnet_row]``; docs/model.md,
    "Heading and the lateral direction (three-dimensional model)"): ``count`` copies of
    ``[cart.magnet]``, ``pitch_m`` apart along the cart's ``x`` (or ``z``), centred on its
    reference point, every one with the magnet's moment, along the same direction or, with
    ``alternate``, in turn reversed. ``count = 1`` is the single magnet. A cart with
    ``[[cart.magnets]]`` ignores it."""

    count: int = Field(1, ge=1, le=16, description="magnets in the row")
    pitch_m: float = Field(0.015, gt=0, le=0.5, description="distance between neighbours, m")
    axis: Literal["x", "z"] = Field("x", description="along the cart (x) or across it (z)")
    alternate: bool = Field(False, description="every other magnet reversed")


class Cart(_Frozen):
    """A cart (master or slave) in its own frame.

    ``x`` is along the cart's surface, ``y`` from the sheet into the cart, origin at the magnet
    centre. For the master ``+x`` is the direction of travel; the slave's frame is turned by
    ``pi``, so for the slave ``+x`` points against the direction of travel (a negative
    ``wheel_x_m`` puts the slave's wheel ahead of its magnet in the world).

    The wheel is the driven wheel on the master and the passive rolling wheel on the slave;
    the skid is point-like. For the master ``wheel_friction`` is the wheel-sheet friction
    coefficient ``mu_0r`` (traction); for the slave it is the rolling resistance ``mu_0f``.
    """

    mass_kg: float = Field(gt=0, le=1e3, description="mass, kg")
    magnet: Magnet
    wheel_x_m: float = Field(
        ge=-2.0, le=2.0, description="x of the wheel contact (and axle), own frame, m"
    )
    skid_x_m: float = Field(ge=-2.0, le=2.0, description="x of the skid contact, own frame, m")
    wheel_radius_m: float = Field(gt=0, le=0.5, description="wheel radius, m")
    com_x_m: float = Field(
        ge=-2.0, le=2.0, description="centre of mass x, relative to the magnet centre, m"
    )
    com_y_m: float = Field(
        ge=-2.0, le=2.0, description="centre of mass y, relative to the magnet centre, m"
    )
    wheel_friction: float = Field(
        ge=0, le=2, description="wheel coefficient: traction (master) or rolling resistance"
    )
    skid_friction: float = Field(ge=0, le=2, description="skid friction coefficient")
    # the three-dimensional model (docs/model.md, "Heading and the lateral direction
    # (three-dimensional model)"); None: the model's assumed default
    track_width_m: float | None = Field(
        None, gt=0, le=2.0, description="distance between the two wheels of the axle, m"
    )
    skid_z_m: float = Field(0.0, ge=-1.0, le=1.0, description="lateral position z of the skid, m")
    com_z_m: float = Field(0.0, ge=-1.0, le=1.0, description="centre of mass z, m")
    side_friction: float | None = Field(
        None,
        ge=0,
        le=2,
        description="wheels' side-grip coefficient across their rolling direction (none: the "
        "master's wheel_friction; the slave's 0.5)",
    )
    magnet_row: MagnetRow = Field(
        MagnetRow(), description="the single magnet repeated in a row (count 1: one magnet)"
    )
    magnets: tuple[ArrayMagnet, ...] | None = Field(
        None,
        min_length=1,
        max_length=64,
        description="magnet array ([[cart.magnets]]); replaces the single magnet's moment",
    )

    @model_validator(mode="after")
    def _check_geometry(self) -> Cart:
        if abs(self.wheel_x_m - self.skid_x_m) <= self.wheel_radius_m:
            raise ValueError(
                f"skid_x_m = {self.skid_x_m!r}: expected the skid more than one wheel radius "
                f"({self.wheel_radius_m} m) away from the wheel (wheel_x_m = {self.wheel_x_m!r})"
            )
        if not (min(self.wheel_x_m, self.skid_x_m) < 0 < max(self.wheel_x_m, self.skid_x_m)):
            raise ValueError(
                f"wheel_x_m = {self.wheel_x_m!r} and skid_x_m = {self.skid_x_m!r}: expected "
                "the wheel and the skid on opposite sides of the magnet (x = 0), otherwise the "
                "cart tips over its magnet"
            )
        _check_magnets_apart(self)
        if self.com_y_m <= -self.magnet.height_m:
            raise ValueError(
                f"com_y_m = {self.com_y_m!r}: puts the centre of mass on or below the cart's "
                f"surface (y = -magnet.height_m = {-self.magnet.height_m!r}); expected it inside "
                "the cart, above its surface"
            )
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
                f"park_thickness_m = {self.park_thickness_m!r}: expected at least the sheet's "
                f"thickness_m = {self.thickness_m!r} (the ramp widens the gap to the park slot)"
            )
        if self.face == "convex" and self.thickness_m >= self.bend_radius_m:
            raise ValueError(
                f"thickness_m = {self.thickness_m!r}: on a convex face the sheet must be "
                f"thinner than bend_radius_m = {self.bend_radius_m!r}"
            )
        return self


def _bend_clearance(cart: Cart, radius: float, concave: bool, half: tuple[float, float]) -> float:
    """Clearance (m) of the part ``half = (half_width, half_length)`` of a cart's magnet from the
    cart's face of a bend of ``radius`` (docs/model.md, "Impossible geometry")."""
    contacts = cart_contacts(
        cart.wheel_x_m, cart.skid_x_m, cart.magnet.height_m, cart.wheel_radius_m, radius, concave
    )
    assert contacts.axis is not None  # a circle of finite radius has an axis
    return float(rectangle_circle_clearance(*half, contacts.axis, radius, inside=concave))


def _check_bend_clearance(
    name: str, cart: Cart, rho: float, t: float, concave: bool, face: str
) -> None:
    """Refuse a design whose own bend (``sheet.bend_radius_m = rho``, the master's ``face``)
    curves into a magnet of ``cart`` (riding the concave or the convex face): its given
    dimensions (width, length; those not given count as 0), or its centre."""
    magnet = cart.magnet
    width = magnet.diameter_m if magnet.diameter_m is not None else magnet.width_m
    half = ((width or 0.0) / 2, (magnet.length_m or 0.0) / 2)
    offset = 0.0 if name == "master" else (t if face == "concave" else -t)
    clearance = _bend_clearance(cart, rho + offset, concave, half)
    if clearance > 0:
        return
    own = "concave" if concave else "convex"
    if half == (0.0, 0.0):
        what = f"the {name}'s magnet centre would lie beyond the {own} face"
    else:
        sizes = zip(half, ("wide", "long"), strict=True)
        size = " x ".join(f"{2 * h * 1e3:g} mm {word}" for h, word in sizes if h)
        what = f"the {name}'s magnet ({size}) would cut into the {own} face"
    from scipy.optimize import brentq  # noqa: PLC0415 - SciPy only for this message

    hint = ""
    try:  # the smallest design radius at which it clears (it clears on a flat sheet)
        clears = lambda r: _bend_clearance(cart, r + offset, concave, half)  # noqa: E731
        hint = f"; it clears from bend_radius_m = {brentq(clears, rho, 1e3, xtol=1e-9):.4g} m"
    except ValueError:
        pass
    raise ValueError(
        f"sheet.bend_radius_m = {rho!r}: {what} of radius {rho + offset:g} m, by "
        f"{-clearance * 1e3:.3g} mm (the master rides the {face} face){hint}"
    )


class Robot(_Frozen):
    """The whole design: master, slave, sheet and the environment constants."""

    name: str = "design"
    master: Cart
    slave: Cart
    sheet: Sheet = Sheet()
    gravity_m_s2: float = Field(9.81, gt=0, le=100, description="gravitational acceleration")
    mu0: float = Field(MU0, gt=0, description="magnetic permeability, N/A²")
    motor_torque_limit_Nm: float | None = Field(
        1.2, gt=0, le=1e3, description="largest torque the motor gives at the wheel, N·m"
    )

    @field_validator("mu0")
    @classmethod
    def _check_mu0(cls, value: float) -> float:
        # the sheet is non-magnetic: its permeability is that of vacuum, 4 pi 1e-7 N/A²
        if not 1.2e-6 <= value <= 1.3e-6:
            raise ValueError(
                f"expected the vacuum permeability, about 1.257e-6 N/A² (the sheet is "
                f"non-magnetic), got {value!r}"
            )
        return value

    @model_validator(mode="after")
    def _check_robot(self) -> Robot:
        if self.master.wheel_friction <= 0:
            raise ValueError(
                f"master.wheel_friction = {self.master.wheel_friction!r}: expected > 0, the "
                "master's wheel drives the robot and without friction it transmits no traction"
            )
        sheet = self.sheet
        rho, t = sheet.bend_radius_m, sheet.thickness_m
        # on the bend each cart rides a circle: its contacts must fit on it (Section 3.3)
        faces = (
            ("master", self.master, rho, sheet.face == "concave"),
            (
                "slave",
                self.slave,
                rho + t if sheet.face == "concave" else rho - t,
                sheet.face != "concave",
            ),
        )
        for name, cart, radius, concave in faces:
            reach = max(abs(cart.wheel_x_m), abs(cart.skid_x_m))
            if reach >= radius:
                raise ValueError(
                    f"sheet.bend_radius_m = {rho!r}: the {name}'s wheel and skid (up to {reach} m "
                    f"from its magnet) do not fit on a bend of radius {radius:g} m"
                )
            if concave and cart.wheel_radius_m >= radius:
                raise ValueError(
                    f"{name}.wheel_radius_m = {cart.wheel_radius_m!r}: the wheel does not fit "
                    f"inside the concave face of radius {radius:g} m (sheet.bend_radius_m)"
                )
            _check_bend_clearance(name, cart, rho, t, concave, sheet.face)
        return self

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
