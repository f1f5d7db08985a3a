"""Design description: magnets, carts, sheet and the robot, with the paper's prototype.

All quantities are SI and carry their unit in the field name (``height_m``, ``mass_kg``).
Objects are immutable and validated; an unknown field is an error, never ignored.

Geometry is given in each cart's own frame (docs/model.md, "Frames and signs"): origin at the
cart's magnet centre ``Q``, ``y`` normal to the cart's surface pointing from the sheet into the
cart, so that the cart's surface is the line ``y = -h``. The master's ``+x`` is the direction
of travel. The slave's frame is the master's turned by ``pi`` (Eq. 6; ``pi - gamma`` on the
ramp), so the slave's own ``+x`` points AGAINST the direction of travel: the prototype's slave
wheel at ``x = -20 mm`` rides 20 mm ahead of the slave magnet in the world, its skid at
``x = +20 mm`` trails 20 mm behind.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator, model_validator

from .geometry import cart_contacts, rectangle_circle_clearance
from .magnetics import MU0

__all__ = [
    "Magnet",
    "ArrayMagnet",
    "MagnetRow",
    "Cart",
    "Sheet",
    "Robot",
    "prototype",
    "ASSUMPTIONS",
    "assumptions_kept",
    "NDFEB_POLARIZATION_T",
    "magnet_half_length_m",
    "magnet_half_size_m",
    "magnet_clearance_m",
    "row_spacing_m",
    "design_warnings",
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


def _footprint(magnet: Magnet) -> tuple[str, float, float]:
    """A magnet's body seen along its axis (the cart's ``y``): ``("circle", r, r)`` of a
    cylinder (or a dipole recording a diameter), ``("box", half x, half z)`` of a block, or
    ``("point", 0, 0)`` when no size is given, m."""
    if magnet.diameter_m is not None and magnet.shape != "block":
        return "circle", magnet.diameter_m / 2, magnet.diameter_m / 2
    if magnet.width_m is not None and magnet.depth_m is not None and magnet.shape != "cylinder":
        return "box", magnet.width_m / 2, magnet.depth_m / 2
    return "point", 0.0, 0.0


def _bodies_overlap(a: Magnet, pa: tuple[float, ...], b: Magnet, pb: tuple[float, ...]) -> bool:
    """Whether the bodies of magnets ``a`` and ``b`` centred at ``pa``, ``pb`` (x, y, z in the
    cart's frame, m) share volume (touching is fine); two magnets without sizes overlap only
    at the same point."""
    dx, dy, dz = (abs(u - v) for u, v in zip(pa, pb, strict=True))
    if dy >= ((a.length_m or 0.0) + (b.length_m or 0.0)) / 2 and dy > 0:
        return False
    (ka, ax, az), (kb, bx, bz) = _footprint(a), _footprint(b)
    if ka == kb == "point":
        return dx == dz == 0
    if "box" not in (ka, kb) or "circle" not in (ka, kb):  # circles, or boxes and points
        if "circle" in (ka, kb):
            return math.hypot(dx, dz) < ax + bx
        return dx < ax + bx and dz < az + bz
    (hx, hz), r = ((ax, az), bx) if ka == "box" else ((bx, bz), ax)  # a box and a circle
    return math.hypot(max(dx - hx, 0.0), max(dz - hz, 0.0)) < r


def row_spacing_m(magnet: Magnet, axis: str = "x") -> float:
    """The least pitch (m) of a row of ``magnet`` along the cart's ``axis`` ("x" or "z") at
    which neighbours do not overlap: its diameter, or its block's width (x) or depth (z); 0
    for a magnet without sizes."""
    _, half_x, half_z = _footprint(magnet)
    return 2 * (half_z if axis == "z" else half_x)


def _check_magnets_apart(cart: Cart) -> None:
    """Refuse a cart whose own magnets overlap: a row's ``pitch_m`` closer than a magnet's
    size along the row, two ``[[cart.magnets]]`` bodies that share volume (or, without sizes,
    the same place), and a row given together with an array (the array replaces it)."""
    row = cart.magnet_row
    if cart.magnets is not None:
        if row.count > 1:
            raise ValueError(
                f"magnet_row.count = {row.count}: a cart with [[magnets]] tables ignores its "
                "magnet_row; give either the row or the array"
            )
        for j, b in enumerate(cart.magnets):
            for i, a in enumerate(cart.magnets[:j]):
                pa, pb = (a.x_m, a.y_m, a.z_m), (b.x_m, b.y_m, b.z_m)
                if _bodies_overlap(a, pa, b, pb):
                    where = ", ".join(f"{v:g}" for v in pb)
                    raise ValueError(
                        f"magnets.{j} = (x, y, z) ({where}) m: overlaps magnets.{i} at "
                        f"({', '.join(f'{v:g}' for v in pa)}) m; two magnets cannot share "
                        "space: move them apart by at least their size"
                    )
        return
    if row.count == 1:
        return
    size = row_spacing_m(cart.magnet, row.axis)
    if row.pitch_m < size:
        raise ValueError(
            f"magnet_row.pitch_m = {row.pitch_m!r}: the row's magnets ({size * 1e3:g} mm "
            f"across along {row.axis}) would overlap; expected a pitch of at least {size:g} m"
        )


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


#: The strongest permanent magnets (N55 NdFeB) have a remanent polarisation of about 1.48 T.
MAX_POLARIZATION_T = 1.5


def _dimension_volume_m3(magnet: Magnet) -> float | None:
    """Volume from whatever dimensions are given (a 'dipole' may record its real size)."""
    return _volume(magnet.__dict__)


def magnet_half_size_m(
    magnet: Magnet, mu0: float = MU0, moment_Am2: ArrayLike | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Half the width (along the cart's x) and half the length (along the magnet's axis, normal
    to the cart) of the magnet's body in the plane of motion, m, carrying ``moment_Am2``
    (A·m²; default the design's; an array gives arrays).

    A magnet of moment ``m`` holds at least the volume ``m mu0 / J``. Given dimensions are the
    body, unless they cannot hold the moment even at the strongest polarisation
    (:data:`MAX_POLARIZATION_T`): the stated dimensions are then wrong, and each is at least
    the side of the cube that holds it at that polarisation. A dimension not given is
    estimated from the moment at ``polarization_T`` (NdFeB's 1.3 T if not given): the length
    as the cube's side ``(m mu0 / J)^(1/3)``; the width as the cube's side, or, with the
    length given, the side of the square section that holds the moment at that length.
    """
    m = np.asarray(magnet.moment_Am2 if moment_Am2 is None else moment_Am2, dtype=float)
    polarization = magnet.polarization_T or NDFEB_POLARIZATION_T
    volume = _dimension_volume_m3(magnet)
    strongest_side = (m * mu0 / MAX_POLARIZATION_T) ** (1 / 3)
    holds = True if volume is None else m <= 1.05 * MAX_POLARIZATION_T * volume / mu0
    width = magnet.diameter_m if magnet.diameter_m is not None else magnet.width_m

    def given(value: float) -> NDArray[np.float64]:
        return np.where(holds, value, np.maximum(value, strongest_side)) / 2

    length = magnet.length_m
    cube_side = (m * mu0 / polarization) ** (1 / 3)
    half_length = cube_side / 2 if length is None else given(length)
    if width is not None:
        half_width = given(width)
    elif length is not None:
        half_width = np.sqrt(m * mu0 / (polarization * length)) / 2
    else:
        half_width = cube_side / 2
    return half_width, half_length


def magnet_half_length_m(magnet: Magnet, mu0: float = MU0) -> tuple[float, bool]:
    """Half the magnet's length along its axis (normal to the cart), m, and whether it is given
    (:func:`magnet_half_size_m`: a length that cannot hold the moment, or none, is estimated)."""
    half = float(magnet_half_size_m(magnet, mu0)[1])
    return half, bool(magnet.length_m is not None and half == magnet.length_m / 2)


def magnet_clearance_m(robot: Robot, thickness_m: float | None = None) -> float:
    """Free gap between the two magnets across a flat sheet, m (<= 0: they overlap or touch).

    ``(h_r - a_r) + t + (h_f - a_f)`` with ``a`` half a magnet's length along its axis
    (:func:`magnet_half_length_m`; estimated from the moment for a bare point dipole). A
    validated design with given magnet lengths always has a positive gap; a dipole whose
    estimated size exceeds its height can make it negative.
    """
    t = robot.sheet.thickness_m if thickness_m is None else thickness_m
    a_r, _ = magnet_half_length_m(robot.master.magnet, robot.mu0)
    a_f, _ = magnet_half_length_m(robot.slave.magnet, robot.mu0)
    return (robot.master.magnet.height_m - a_r) + t + (robot.slave.magnet.height_m - a_f)


#: A sheet at least this thick (m) is mentioned: most likely millimetres typed as metres.
VERY_THICK_SHEET_M = 0.05

#: A friction coefficient above this is mentioned: rare for a wheel or a skid on a sheet.
HIGH_FRICTION = 1.0

#: Ranges outside which a valid value is unusual enough to mention (SI), by field.
_TYPICAL: dict[str, tuple[float, float]] = {
    "mass_kg": (0.005, 20.0),
    "magnet.moment_Am2": (1e-3, 50.0),
    "magnet.height_m": (5e-4, 0.1),
    "wheel_radius_m": (5e-4, 0.15),
}


def design_warnings(robot: Robot) -> list[tuple[str, str]]:
    """Valid but suspicious values: ``(field path, message)`` pairs, most likely a unit slip.

    These do not stop a run (the design is physically possible); the command line prints
    them as warnings.
    """
    out: list[tuple[str, str]] = []
    sheet = robot.sheet
    if sheet.thickness_m >= VERY_THICK_SHEET_M:
        out.append(
            (
                "sheet.thickness_m",
                f"{sheet.thickness_m:g} m = {sheet.thickness_m * 1e3:g} mm is a very thick "
                "sheet (the paper's are 1-6 mm); lengths are in metres",
            )
        )
    if sheet.ramp_angle_deg < 1.0:
        out.append(
            (
                "sheet.ramp_angle_deg",
                f"{sheet.ramp_angle_deg:g} degrees is a very shallow ramp; if you gave "
                f"radians, that is {math.degrees(sheet.ramp_angle_deg):.3g} degrees",
            )
        )
    for name in ("master", "slave"):
        cart: Cart = getattr(robot, name)
        for key, (lo, hi) in _TYPICAL.items():
            value = cart.magnet.moment_Am2 if key == "magnet.moment_Am2" else None
            if key == "magnet.height_m":
                value = cart.magnet.height_m
            elif value is None:
                value = getattr(cart, key)
            if not lo <= value <= hi:
                out.append(
                    (f"{name}.{key}", f"{value:g} is outside the usual range [{lo:g}, {hi:g}]")
                )
        for key in ("wheel_friction", "skid_friction"):
            value = getattr(cart, key)
            if value > HIGH_FRICTION:
                out.append(
                    (
                        f"{name}.{key}",
                        f"a friction coefficient of {value:g} is above {HIGH_FRICTION:g}, rare for "
                        "a wheel or a skid on a sheet (the prototype's are 0.01 to 0.67); is it "
                        "the right value?",
                    )
                )
        half, given = magnet_half_length_m(cart.magnet, robot.mu0)
        if not given and half >= cart.magnet.height_m:
            out.append(
                (
                    f"{name}.magnet.height_m",
                    f"a magnet of {cart.magnet.moment_Am2:g} A·m² is at least "
                    f"{2 * half * 1e3:.1f} mm long, so its centre cannot be only "
                    f"{cart.magnet.height_m * 1e3:g} mm above the cart's surface: it would "
                    "overlap the sheet; give magnet.length_m or raise height_m",
                )
            )
        volume = _dimension_volume_m3(cart.magnet)
        if volume is not None:
            strongest = MAX_POLARIZATION_T * volume / robot.mu0
            if cart.magnet.moment_Am2 > 1.05 * strongest:
                out.append(
                    (
                        f"{name}.magnet.moment_Am2",
                        f"{cart.magnet.moment_Am2:g} A·m² is more than a magnet of the given "
                        f"size can hold (at most {strongest:.3g} A·m² at {MAX_POLARIZATION_T} T)",
                    )
                )
        lo_x, hi_x = sorted((cart.wheel_x_m, cart.skid_x_m))
        if not lo_x <= cart.com_x_m <= hi_x:
            out.append(
                (
                    f"{name}.com_x_m",
                    f"the centre of mass (x = {cart.com_x_m:g} m) lies outside the wheelbase "
                    f"[{lo_x:g}, {hi_x:g}] m: only the magnets keep the cart from tipping",
                )
            )
    return out


#: Dimensions the paper does not give (Figure 10 has no numbers): assumed, overridable.
ASSUMPTIONS: dict[str, str] = {
    "master.magnet.height_m": "magnet centre 8 mm above the master surface",
    "slave.magnet.height_m": "magnet centre 6 mm above the slave surface",
    "master.wheel_x_m": "driven wheel 40 mm behind the magnet (trailing)",
    "master.skid_x_m": "skid 40 mm ahead of the magnet (leading)",
    "slave.wheel_x_m": (
        "slave wheel 20 mm AHEAD of its magnet in the direction of travel "
        "(own x = -20 mm: the slave's +x points against the travel)"
    ),
    "slave.skid_x_m": (
        "slave skid 20 mm BEHIND its magnet in the direction of travel "
        "(own x = +20 mm: the slave's +x points against the travel)"
    ),
    "master.wheel_radius_m": "driven wheel radius 16 mm",
    "slave.wheel_radius_m": "slave wheel radius 6 mm",
    "master.com_x_m": "master centre of mass 10 mm behind the magnet",
    "master.com_y_m": "master centre of mass 15 mm above the magnet (away from the sheet)",
    "slave.com_x_m": "slave centre of mass in line with its magnet",
    "slave.com_y_m": "slave centre of mass 4 mm above its magnet (away from the sheet)",
    "sheet.thickness_m": "typical sheet, 3 mm",
    "sheet.park_thickness_m": "parking gap 20 mm (paper's Fig. 14b dashed curve)",
    "sheet.ramp_angle_deg": "ramp angle 10 degrees",
    "sheet.bend_radius_m": "bend radius 0.3 m (Experiment 2)",
    "master.magnet.diameter_m": "NdFeB cylinder 13.5 mm x 6.7 mm at 1.3 T has the paper's moment",
    "slave.magnet.diameter_m": "NdFeB cylinder 13.5 mm x 6.7 mm at 1.3 T has the paper's moment",
    "master.magnet.length_m": "cylinder 6.7 mm long (with 13.5 mm and 1.3 T: the paper's moment)",
    "slave.magnet.length_m": "cylinder 6.7 mm long (with 13.5 mm and 1.3 T: the paper's moment)",
    "master.track_width_m": "driven wheels 60 mm apart on one axle (3-D model)",
    "slave.track_width_m": "slave wheels 30 mm apart (3-D model)",
    "master.side_friction": (
        "not set: the driven wheels grip sideways with their wheel_friction (isotropic cone, "
        "3-D model)"
    ),
    "slave.side_friction": "slave wheels' side grip 0.5, hard rubber on the sheet (3-D model)",
    "master.magnet.polarization_T": "NdFeB, 1.3 T (a common grade; not given by the paper)",
    "slave.magnet.polarization_T": "NdFeB, 1.3 T (a common grade; not given by the paper)",
}


#: Assumptions that hold only together with other fields (the cylinder that "has the paper's
#: moment" needs its diameter, length, polarisation and moment all unchanged).
_ASSUMED_WITH: dict[str, tuple[str, ...]] = {
    f"{cart}.magnet.{name}_m": tuple(
        f"{cart}.magnet.{other}"
        for other in ("diameter_m", "length_m", "polarization_T", "moment_Am2")
    )  # fmt: skip
    for cart in ("master", "slave")
    for name in ("diameter", "length")
}


def _field_values(model: BaseModel, prefix: str = "") -> dict[str, object]:
    out: dict[str, object] = {}
    for name in type(model).model_fields:
        value = getattr(model, name)
        if isinstance(value, BaseModel):
            out.update(_field_values(value, f"{prefix}{name}."))
        else:
            out[prefix + name] = value
    return out


def assumptions_kept(robot: Robot) -> dict[str, str]:
    """The :data:`ASSUMPTIONS` that still describe ``robot``: field path -> the assumption.

    An assumption holds where the design keeps the prototype's value (and the values it goes
    with, for the magnets' assumed size); a value the design changed is the user's, and the
    assumption's words ("typical sheet, 3 mm") would be wrong next to it.
    """
    given, assumed = _field_values(robot), _field_values(prototype())
    return {
        path: text
        for path, text in ASSUMPTIONS.items()
        if all(given[p] == assumed[p] for p in _ASSUMED_WITH.get(path, (path,)))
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
    # Table 1 and the assumed Figure 10 geometry (docs/model.md, "Assumptions of the
    # prototype"), as (master, slave); each cart's
    # own frame: the slave's +x points against the direction of travel
    carts = {
        "mass_kg": (0.200, 0.045),
        "wheel_x_m": (-0.040, -0.020),
        "skid_x_m": (0.040, 0.020),
        "wheel_radius_m": (0.016, 0.006),
        "com_x_m": (-0.010, 0.0),
        "com_y_m": (0.015, 0.004),
        "wheel_friction": (0.67, 0.01),
        "skid_friction": (0.05, 0.05),
        # the three-dimensional model's lateral geometry (assumed)
        "track_width_m": (0.06, 0.03),
        "side_friction": (None, 0.5),  # the master: its traction coefficient (isotropic)
    }
    heights_m = (0.008, 0.006)
    master, slave = (
        Cart(magnet=Magnet(height_m=heights_m[i], **magnet), **{k: v[i] for k, v in carts.items()})
        for i in (0, 1)
    )
    return Robot(name="prototype", master=master, slave=slave, sheet=Sheet())
