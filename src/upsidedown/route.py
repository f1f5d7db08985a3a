"""Whole routes: a track as a sequence of segments, evaluated with the batched core.

A route file (TOML) lists the segments the master drives, in order (``[[segment]]`` tables):

``floor``
    a horizontal sheet, the master upright; ``mode = "coupled"`` (slave under the sheet) or
    ``"alone"`` (the slave is parked; Phase F).
``straight``
    a flat sheet at one inclination ``theta_deg`` (0 wall, 90 ceiling; Phases A, C) or, with
    ``theta_from_deg``/``theta_to_deg``, a long gradual change of inclination treated as locally
    flat (the large-radius limit of a bend).
``bend``
    a sheet bent with radius ``radius_m`` from ``theta_from_deg`` to ``theta_to_deg`` on the
    ``concave`` or ``convex`` face (Phase B). Driving forward the gravity angle grows on a concave
    face and falls on a convex one, so the direction of the angles is checked. Angles beyond
    +90 degrees describe the way back down after the master turned round on the ceiling
    (``90 -> 270`` descends a concave bend head first).
``ramp``
    the slave surface diverges (``direction = "up"``, towards the park slot) or converges
    (``"down"``) at ``angle_deg`` between ``thickness_m`` and ``end_thickness_m`` (Phase D).
``park``
    the bumper slot at gap ``thickness_m`` (default the design's ``t_park``). ``action = "park"``:
    the slave is pulled along at the parking gap up to the bumper, then the master drives
    ``distance_m`` away from it; ``action = "engage"``: the reverse, the master comes back over
    the parked slave and pulls it out (Phase E, Section 3.4).

Each segment's sheet thickness defaults to the design's (``sheet.thickness_m``); radius, face,
ramp angle and parking gap likewise. The slave's state is tracked: coupled segments need the
slave with the master, ``floor`` with ``mode = "alone"`` and ``engage`` need it parked.

Evaluation (all SI inside, angles in radians): every segment is sampled on a normalised
coordinate ``u`` in [0, 1] and solved as one batched call of :mod:`upsidedown.statics`, with
design batches (an optimiser's population, Monte Carlo samples) as a leading axis. The path
coordinate is metres of master travel: ``length_m`` on floors and straights, ``rho |dtheta|`` on
bends, the ramp travel ``L`` and the drive-away distance in the slot.

Departures and choices (see MODEL.md):

* The ramp ends where the gap under the master reaches the end thickness,
  ``L = (t_end - t) / tan(gamma)`` (the core's gap ``t + L tan gamma``); the paper's dashed curve
  of Fig. 14b uses ``sin`` (:func:`upsidedown.analysis.ramp_travel_to_park`), 1/cos(gamma) longer.
* The quasistatic model drives forwards only; coming back means the master turned round.
* Junctions between segments are not modelled: each configuration lies on one surface.
"""

from __future__ import annotations

import difflib
import math
import os
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from .conditions import Failure, explain, failure_names
from .design import Robot
from .statics import (
    OVERRIDES,
    Params,
    solve_cylinder,
    solve_flat,
    solve_master_alone,
    solve_parked,
)

__all__ = [
    "FloorSegment",
    "StraightSegment",
    "BendSegment",
    "RampSegment",
    "ParkSegment",
    "Route",
    "RouteError",
    "load_route",
    "route_from_dict",
    "builtin_route",
    "BUILTIN_ROUTE",
    "DesignVariable",
    "DESIGN_VARIABLES",
    "nominal_value",
    "RouteResult",
    "SegmentSummary",
    "FailurePoint",
    "BatchResult",
    "evaluate_route",
    "evaluate_batch",
    "check_route",
    "PROFILE_KEYS",
    "SLACK_KEYS",
]

Array = NDArray[np.float64]

#: The built-in route: the paper's Figure 2 track, shipped as package data.
BUILTIN_ROUTE = "figure2_route.toml"

# Flags that mean "the master's wheel cannot drive" (turned into CANNOT_DRIVE_AWAY in the slot).
_DRIVE = int(Failure.WHEEL_SLIP | Failure.MASTER_WHEEL_LIFTED)
_SLAVE_LIFTED = int(Failure.SLAVE_WHEEL_LIFTED | Failure.SLAVE_SKID_LIFTED)

# --------------------------------------------------------------------------- route files


class _Segment(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str | None = Field(None, description="label used in tables and plots")
    points: int | None = Field(
        None, ge=2, le=5001, description="samples along the segment (default by kind)"
    )
    thickness_m: float | None = Field(
        None, gt=0, le=0.2, description="sheet thickness t, m (default: the design's)"
    )


class FloorSegment(_Segment):
    """A horizontal sheet, master upright (theta = -90 deg), coupled or alone."""

    kind: Literal["floor"]
    mode: Literal["coupled", "alone"] = Field(
        "coupled", description="coupled with the slave, or the master alone (slave parked)"
    )
    length_m: float = Field(0.2, gt=0, le=1e4, description="length driven, m")


class StraightSegment(_Segment):
    """A flat sheet at inclination ``theta_deg``, or a gradual change from/to (locally flat)."""

    kind: Literal["straight"]
    theta_deg: float | None = Field(
        None, ge=-360, le=360, description="gravity angle: -90 floor, 0 wall, 90 ceiling, deg"
    )
    theta_from_deg: float | None = Field(None, ge=-360, le=360, description="start angle, deg")
    theta_to_deg: float | None = Field(None, ge=-360, le=360, description="end angle, deg")
    length_m: float = Field(0.2, gt=0, le=1e4, description="length driven, m")

    @model_validator(mode="after")
    def _check(self) -> StraightSegment:
        ends = (self.theta_from_deg is None, self.theta_to_deg is None)
        if self.theta_deg is not None and ends != (True, True):
            raise ValueError("give either theta_deg or theta_from_deg/theta_to_deg, not both")
        if self.theta_deg is None and ends != (False, False):
            raise ValueError("give theta_deg, or both theta_from_deg and theta_to_deg")
        return self

    @property
    def thetas_deg(self) -> tuple[float, float]:
        if self.theta_deg is not None:
            return self.theta_deg, self.theta_deg
        return self.theta_from_deg, self.theta_to_deg


class BendSegment(_Segment):
    """A sheet bent with radius ``radius_m``, driven from one gravity angle to another."""

    kind: Literal["bend"]
    theta_from_deg: float = Field(ge=-360, le=360, description="gravity angle at entry, deg")
    theta_to_deg: float = Field(ge=-360, le=360, description="gravity angle at exit, deg")
    radius_m: float | None = Field(
        None, gt=0, le=1e3, description="radius of the master's face, m (default: design's)"
    )
    face: Literal["concave", "convex"] | None = Field(
        None, description="face the master drives on (default: the design's)"
    )

    @model_validator(mode="after")
    def _check(self) -> BendSegment:
        if self.theta_from_deg == self.theta_to_deg:
            raise ValueError("theta_from_deg and theta_to_deg must differ on a bend")
        return self


class RampSegment(_Segment):
    """The slave surface inclined by ``angle_deg`` between the thin and the thick gap."""

    kind: Literal["ramp"]
    angle_deg: float | None = Field(
        None, gt=0, lt=90, description="ramp angle gamma, deg (default: the design's)"
    )
    end_thickness_m: float | None = Field(
        None, gt=0, le=0.5, description="thick end of the ramp, m (default: design's t_park)"
    )
    direction: Literal["up", "down"] = Field(
        "up", description="up: the gap grows towards the slot; down: it shrinks leaving it"
    )
    theta_deg: float = Field(-90.0, ge=-360, le=360, description="gravity angle, deg")


class ParkSegment(_Segment):
    """The bumper slot: park the slave and drive away, or come back and engage it."""

    kind: Literal["park"]
    action: Literal["park", "engage"] = Field(
        "park", description="park: drive away from the parked slave; engage: the reverse"
    )
    distance_m: float | None = Field(
        None,
        gt=0,
        le=100,
        description="drive-away distance, m (default: 12 magnet distances at the gap)",
    )
    theta_deg: float = Field(-90.0, ge=-360, le=360, description="gravity angle, deg")


Segment = Annotated[
    FloorSegment | StraightSegment | BendSegment | RampSegment | ParkSegment,
    Field(discriminator="kind"),
]
_SEGMENT_TYPES = {
    "floor": FloorSegment,
    "straight": StraightSegment,
    "bend": BendSegment,
    "ramp": RampSegment,
    "park": ParkSegment,
}


class Route(BaseModel):
    """A whole track: segments in driving order and the slave's state at the start."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str = "route"
    description: str = ""
    start: Literal["coupled", "parked"] = Field(
        "coupled", description="the slave's state at the start"
    )
    segment: list[Segment] = Field(min_length=1, description="the segments, in driving order")

    @model_validator(mode="after")
    def _check_slave_state(self) -> Route:
        coupled = self.start == "coupled"
        for i, seg in enumerate(self.segment):
            where = f"segment[{i}] ({seg.kind} {seg.name or ''})".replace(" )", ")")
            if isinstance(seg, ParkSegment):
                if seg.action == "park" and not coupled:
                    raise ValueError(f"{where}: parks the slave, but it is already parked")
                if seg.action == "engage" and coupled:
                    raise ValueError(
                        f"{where}: engages the slave, but it is with the master, not parked"
                    )
                coupled = seg.action == "engage"
            elif isinstance(seg, FloorSegment) and seg.mode == "alone":
                if coupled:
                    raise ValueError(
                        f"{where}: the master drives alone, but the slave is with it; "
                        "park it first (a park segment)"
                    )
            elif not coupled:
                raise ValueError(
                    f"{where}: needs the slave with the master, but it is parked; "
                    "add a park segment with action = 'engage' first"
                )
        return self

    def label(self, index: int) -> str:
        seg = self.segment[index]
        return seg.name or seg.kind


class RouteError(ValueError):
    """A route file or route dictionary that cannot be used; the message names the field."""


def _format_route_errors(err: ValidationError, source: str) -> str:
    lines = [f"{source}: invalid route"]
    for e in err.errors():
        loc = list(e["loc"])
        path = []
        fields = list(Route.model_fields)
        if loc and loc[0] == "segment" and len(loc) >= 2 and isinstance(loc[1], int):
            path.append(f"segment[{loc[1]}]")
            rest = loc[2:]
            if rest and rest[0] in _SEGMENT_TYPES:
                fields = list(_SEGMENT_TYPES[rest[0]].model_fields)
                path[-1] += f" ({rest[0]})"
                rest = rest[1:]
            else:
                fields = sorted({f for t in _SEGMENT_TYPES.values() for f in t.model_fields})
            path.extend(str(p) for p in rest)
        else:
            path.extend(str(p) for p in loc)
        where = ".".join(path) or "(route)"
        value = e.get("input")
        if e["type"] == "extra_forbidden":
            hint = difflib.get_close_matches(str(loc[-1]), fields, n=1, cutoff=0.6)
            more = f" (did you mean {hint[0]!r}?)" if hint else ""
            lines.append(f"  {where}: unknown key{more}")
        elif e["type"] == "missing":
            lines.append(f"  {where}: required field is missing")
        elif e["type"] in ("union_tag_not_found", "union_tag_invalid"):
            kinds = ", ".join(_SEGMENT_TYPES)
            got = value.get("kind") if isinstance(value, dict) else None
            hint = difflib.get_close_matches(str(got), list(_SEGMENT_TYPES), n=1)
            more = f" (did you mean {hint[0]!r}?)" if got is not None and hint else ""
            shown = "is missing" if got is None else f"is {got!r}{more}"
            lines.append(f"  {where}: segment kind {shown}; expected one of {kinds}")
        else:
            msg = e["msg"].removeprefix("Value error, ")
            shown = "" if isinstance(value, (dict, list)) else f" (got {value!r})"
            lines.append(f"  {where}: {msg}{shown}")
    return "\n".join(lines)


def route_from_dict(data: dict, source: str = "route") -> Route:
    """Validate a route dictionary (as read from TOML); raises :class:`RouteError`."""
    try:
        return Route.model_validate(data)
    except ValidationError as err:
        raise RouteError(_format_route_errors(err, source)) from err


def load_route(path: str | os.PathLike) -> Route:
    """Read and validate a TOML route file; raises :class:`RouteError` naming the field."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError as err:
        raise RouteError(f"{path}: route file not found") from err
    except IsADirectoryError as err:
        raise RouteError(f"{path}: is a folder, expected a TOML route file") from err
    except OSError as err:
        raise RouteError(f"{path}: cannot read ({err.strerror})") from err
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as err:
        raise RouteError(f"{path}: not a text file (expected TOML)") from err
    except tomllib.TOMLDecodeError as err:
        raise RouteError(f"{path}: not valid TOML: {err}") from err
    return route_from_dict(data, str(path))


def builtin_route() -> Route:
    """The paper's Figure 2 track (``data/figure2_route.toml``)."""
    text = resources.files("upsidedown").joinpath("data", BUILTIN_ROUTE).read_text("utf-8")
    return route_from_dict(tomllib.loads(text), f"<built-in {BUILTIN_ROUTE}>")


# --------------------------------------------------------------------------- design variables


@dataclass(frozen=True)
class DesignVariable:
    """A quantity the design search and the Monte Carlo can vary (SI inside).

    ``kind`` says how a human writes it: ``length`` (m, or with a unit), ``angle`` (degrees),
    ``number`` (SI units of ``unit``). ``lowest`` is the open lower bound of physical values
    (``None``: any sign, e.g. a centre-of-mass offset); friction coefficients may be 0.
    """

    name: str
    kind: Literal["length", "angle", "number"]
    unit: str
    description: str
    path: str  # design field holding the nominal value
    lowest: float | None = 0.0
    friction: bool = False

    def check(self, value: float) -> str | None:
        """Why ``value`` (SI) is not physical, or None."""
        if self.friction:
            return None if value >= 0 else f"{self.name} must be >= 0"
        if self.name == "ramp_angle" and not 0 < value < math.pi / 2:
            return "the ramp angle must lie between 0 and 90 degrees"
        if self.lowest is not None and value <= self.lowest:
            return f"{self.name} must be > {self.lowest:g}"
        return None


def _variables() -> dict[str, DesignVariable]:
    out = {
        "t": DesignVariable("t", "length", "m", "sheet thickness", "sheet.thickness_m"),
        "t_park": DesignVariable(
            "t_park", "length", "m", "gap at the park slot", "sheet.park_thickness_m"
        ),
        "ramp_angle": DesignVariable(
            "ramp_angle", "angle", "rad", "ramp angle gamma", "sheet.ramp_angle_deg"
        ),
        "rho": DesignVariable("rho", "length", "m", "bend radius", "sheet.bend_radius_m"),
    }
    units = {"mass": "kg", "moment": "A·m²", "friction": "", "height": "m", "com": "m"}
    for name, paths in OVERRIDES.items():
        if name == "gravity":
            continue
        unit = next((u for k, u in units.items() if k in name), "")
        kind = "length" if unit == "m" else "number"
        out[name] = DesignVariable(
            name,
            kind,
            unit,
            name.replace("_", " "),
            paths[0],
            lowest=None if "com" in name else 0.0,
            friction="friction" in name,
        )
    return out


#: Everything ``--vary`` and ``--tol`` accept, by name.
DESIGN_VARIABLES: dict[str, DesignVariable] = _variables()


def nominal_value(robot: Robot, name: str) -> float:
    """The design's value of a :data:`DESIGN_VARIABLES` entry, SI (angles in radians)."""
    var = DESIGN_VARIABLES[name]
    node = robot
    for key in var.path.split("."):
        node = getattr(node, key)
    value = float(node)
    return math.radians(value) if var.path.endswith("_deg") else value


# --------------------------------------------------------------------------- evaluation


#: Default samples per segment, by kind (segments with constant conditions are solved once).
DEFAULT_POINTS = {"bend": 91, "straight": 61, "ramp": 41, "park": 81}


@dataclass
class _Context:
    """A design batch, resolved: arrays of shape ``(n, 1)`` (SI)."""

    robot: Robot
    params: Params
    n: int
    t: Array
    t_park: Array
    ramp_angle: Array
    rho: Array
    t_scale: Array
    t_delta: Array
    park_scale: Array
    park_delta: Array

    def sheet(self, value: float | None) -> Array:
        """Sheet thickness of a segment (its own, or the design's), with the tolerance, m."""
        base = self.t if value is None else value
        return _positive(base * self.t_scale + self.t_delta, "sheet thickness")

    def gap(self, value: float | None) -> Array:
        """Parking gap / thick ramp end (its own, or the design's t_park), m."""
        base = self.t_park if value is None else value
        return _positive(base * self.park_scale + self.park_delta, "parking gap")


def _positive(value: Array, what: str) -> Array:
    if np.any(~(np.asarray(value) > 0)):
        raise ValueError(f"the {what} must be > 0 m in every design of the batch")
    return value


def _context(robot: Robot, values: dict[str, ArrayLike], n: int) -> _Context:
    """Resolve design values (``DESIGN_VARIABLES`` names plus the sheet tolerance terms
    ``t_scale``, ``t_delta``, ``t_park_scale``, ``t_park_delta``) to ``(n, 1)`` arrays."""
    extra = {"t_scale", "t_delta", "t_park_scale", "t_park_delta"}
    unknown = set(values) - set(DESIGN_VARIABLES) - extra
    if unknown:
        raise KeyError(f"unknown design variable(s) {sorted(unknown)}")

    def col(name: str, default: float) -> Array:
        # values not varied stay scalars: the core then builds one geometry for the batch
        if name not in values:
            return np.asarray(default, dtype=float)
        v = np.asarray(values[name], dtype=float)
        return np.broadcast_to(v.reshape(-1, 1) if v.ndim else v, (n, 1)).astype(float)

    overrides = {k: col(k, 0.0) for k in values if k in OVERRIDES}
    # The core's contact matrices need the contact geometry to broadcast with batched skid /
    # wheel frictions (statics._slave_matrix/_master_matrix stack rows of one shape): give the
    # magnet height the batch shape when a friction of that cart varies.
    for cart in ("master", "slave"):
        frictions = {f"{cart}_skid_friction", f"{cart}_wheel_friction"}
        height = f"{cart}_magnet_height"
        if frictions & set(overrides) and height not in overrides:
            nominal = getattr(robot, cart).magnet.height_m
            overrides[height] = np.full((n, 1), nominal)
    params = Params.from_robot(robot, **overrides)
    sheet = robot.sheet
    return _Context(
        robot=robot,
        params=params,
        n=n,
        t=col("t", sheet.thickness_m),
        t_park=col("t_park", sheet.park_thickness_m),
        ramp_angle=col("ramp_angle", math.radians(sheet.ramp_angle_deg)),
        rho=col("rho", sheet.bend_radius_m),
        t_scale=col("t_scale", 1.0),
        t_delta=col("t_delta", 0.0),
        park_scale=col("t_park_scale", 1.0),
        park_delta=col("t_park_delta", 0.0),
    )


#: Per-point quantities of a route profile (arrays along the path).
PROFILE_KEYS = (
    "s_m",
    "parameter",
    "thickness_m",
    "traction_margin",
    "master_wheel_normal_N",
    "master_skid_normal_N",
    "wheel_traction_N",
    "wheel_torque_Nm",
    "slave_wheel_normal_N",
    "slave_skid_normal_N",
    "slave_offset_m",
    "bumper_force_N",
)


@dataclass
class _SegOut:
    """One segment solved for a design batch; arrays ``(n, P)``."""

    arrays: dict[str, Array]
    flags: NDArray[np.int64]
    length: Array  # (n, 1), m
    parameter_name: str  # what ``parameter`` holds: theta_deg, L_m, offset_m, none
    slave_checked: NDArray[np.bool_]  # (1, P): the slave must stay on its surface here


def _from_eq(eq, shape, bumper: bool = False) -> dict[str, Array]:
    b = lambda a: np.broadcast_to(np.asarray(a, dtype=float), shape)  # noqa: E731
    return {
        "traction_margin": b(eq.traction_margin),
        "master_wheel_normal_N": b(eq.master_wheel_normal_N),
        "master_skid_normal_N": b(eq.master_skid_normal_N),
        "wheel_traction_N": b(eq.wheel_traction_N),
        "wheel_torque_Nm": b(eq.wheel_torque_Nm),
        "slave_wheel_normal_N": b(eq.slave_wheel_normal_N),
        "slave_skid_normal_N": b(eq.slave_skid_normal_N),
        "slave_offset_m": b(eq.slave_offset_m),
        "bumper_force_N": b(eq.slave_virtual_force_N) if bumper else np.full(shape, np.nan),
    }


def _concat(parts: list[dict[str, Array]]) -> dict[str, Array]:
    return {k: np.concatenate([p[k] for p in parts], axis=1) for k in parts[0]}


def _resolved_points(seg, resolution: float) -> int:
    if seg.points is not None:
        return seg.points
    if isinstance(seg, FloorSegment) or (
        isinstance(seg, StraightSegment) and seg.theta_deg is not None
    ):
        return 2
    return max(3, int(round(DEFAULT_POINTS[seg.kind] * resolution)))


def _constant(shape: tuple[int, int], eq, length: Array, name: str) -> _SegOut:
    """A segment with the same conditions all along: solved once, repeated at its ends."""
    n, p = shape
    arrays = _from_eq(eq, (n, 1))
    arrays = {k: np.repeat(v, p, axis=1) for k, v in arrays.items()}
    flags = np.repeat(np.broadcast_to(eq.failures, (n, 1)), p, axis=1)
    return _SegOut(arrays, flags, length, name, np.ones((1, p), bool))


def _solve_segment(seg, ctx: _Context, u: Array) -> _SegOut:
    """Solve one segment at normalised positions ``u`` (shape ``(1, P)`` or ``(n, P)``)."""
    p, n = ctx.params, ctx.n
    u = np.asarray(u, dtype=float)
    shape = (n, u.shape[-1])
    if isinstance(seg, FloorSegment):
        length = np.full((n, 1), seg.length_m)
        if seg.mode == "alone":
            eq = solve_master_alone(p, np.full((n, 1), -math.pi / 2))
        else:
            eq = solve_flat(p, ctx.sheet(seg.thickness_m), -math.pi / 2)
        out = _constant(shape, eq, length, "none")
        if seg.mode == "alone":
            out.slave_checked = np.zeros((1, shape[1]), bool)
        out.arrays["parameter"] = np.full(shape, np.nan)
        out.arrays["thickness_m"] = np.broadcast_to(
            np.nan if seg.mode == "alone" else ctx.sheet(seg.thickness_m), shape
        ).copy()
        return out
    if isinstance(seg, StraightSegment):
        a, b = (math.radians(x) for x in seg.thetas_deg)
        length = np.full((n, 1), seg.length_m)
        t = ctx.sheet(seg.thickness_m)
        if a == b:
            out = _constant(shape, solve_flat(p, t, a), length, "theta_deg")
        else:
            theta = a + (b - a) * u
            eq = solve_flat(p, t, theta)
            out = _SegOut(
                _from_eq(eq, shape), np.broadcast_to(eq.failures, shape), length, "theta_deg",
                np.ones((1, shape[1]), bool),
            )  # fmt: skip
        out.arrays["parameter"] = np.broadcast_to(np.degrees(a + (b - a) * u), shape).copy()
        out.arrays["thickness_m"] = np.broadcast_to(t, shape).copy()
        return out
    if isinstance(seg, BendSegment):
        a, b = math.radians(seg.theta_from_deg), math.radians(seg.theta_to_deg)
        face = seg.face or ctx.robot.sheet.face
        # scalars where the batch shares a value: the core then builds one geometry
        rho = ctx.rho if seg.radius_m is None else np.asarray(seg.radius_m, dtype=float)
        t = ctx.sheet(seg.thickness_m)
        theta = a + (b - a) * u
        eq = solve_cylinder(p, t, theta, rho, concave=face == "concave")
        flags = np.broadcast_to(eq.failures, shape)
        out = _SegOut(
            _from_eq(eq, shape), flags, rho * abs(b - a), "theta_deg", np.ones((1, shape[1]), bool)
        )
        out.arrays["parameter"] = np.broadcast_to(np.degrees(theta), shape).copy()
        out.arrays["thickness_m"] = np.broadcast_to(t, shape).copy()
        return out
    if isinstance(seg, RampSegment):
        gamma = ctx.ramp_angle if seg.angle_deg is None else np.radians(float(seg.angle_deg))
        thin = ctx.sheet(seg.thickness_m)
        thick = ctx.gap(seg.end_thickness_m)
        length = np.maximum(thick - thin, 0.0) / np.tan(gamma)
        travel = length * u
        theta = math.radians(seg.theta_deg)
        if seg.direction == "up":
            eq = solve_flat(p, thin, theta, travel, gamma)
            gap = thin + travel * np.tan(gamma)
        else:
            eq = solve_flat(p, thick, theta, travel, -gamma)
            gap = thick - travel * np.tan(gamma)
        out = _SegOut(
            _from_eq(eq, shape), np.broadcast_to(eq.failures, shape), length, "L_m",
            np.ones((1, shape[1]), bool),
        )  # fmt: skip
        out.arrays["parameter"] = np.broadcast_to(travel, shape).copy()
        out.arrays["thickness_m"] = np.broadcast_to(gap, shape).copy()
        return out
    if isinstance(seg, ParkSegment):
        gap = ctx.gap(seg.thickness_m)
        theta = math.radians(seg.theta_deg)
        if seg.distance_m is None:
            length = 12.0 * (p.master.height + gap + p.slave.height)
        else:
            length = np.asarray(seg.distance_m, dtype=float)
        # the slave pulled along at the parking gap, before the bumper / after engaging
        ride = solve_flat(p, gap, theta)
        ride_arrays = _from_eq(ride, (n, 1))
        ride_flags = np.broadcast_to(ride.failures, (n, 1))
        ride_flags = np.where(ride_flags != 0, ride_flags | int(Failure.SLAVE_NOT_PULLED), 0)
        if seg.action == "park":
            offset = length * u  # master ahead of the parked slave
            eq = solve_parked(p, gap, theta, offset)
            drive = np.broadcast_to(eq.failures, shape)
            drive = np.where(
                drive & _DRIVE, (drive & ~int(Failure.WHEEL_SLIP)) | int(Failure.CANNOT_DRIVE_AWAY),
                drive,
            )  # fmt: skip
            arrays = _concat([ride_arrays, _from_eq(eq, shape, bumper=True)])
            flags = np.concatenate([ride_flags, drive], axis=1)
            param = np.concatenate([np.zeros((n, 1)), np.broadcast_to(offset, shape)], axis=1)
            checked = np.zeros((1, shape[1] + 1), bool)
            checked[0, 0] = True
        else:
            offset = length * (1.0 - u)  # parked slave this far ahead of the master
            eq = solve_parked(p, gap, theta, -offset)
            arrays = _concat([_from_eq(eq, shape, bumper=True), ride_arrays])
            flags = np.concatenate([np.broadcast_to(eq.failures, shape), ride_flags], axis=1)
            param = np.concatenate([np.broadcast_to(offset, shape), np.zeros((n, 1))], axis=1)
            checked = np.zeros((1, shape[1] + 1), bool)
            checked[0, -1] = True
        out = _SegOut(arrays, flags, np.broadcast_to(length, (n, 1)), "offset_m", checked)
        out.arrays["parameter"] = param
        out.arrays["thickness_m"] = np.broadcast_to(gap, param.shape).copy()
        return out
    raise TypeError(f"unknown segment {seg!r}")  # pragma: no cover


def _segment_u(seg, points: int) -> Array:
    return np.linspace(0.0, 1.0, points)[None, :]


def _path_u(seg, u: Array) -> Array:
    """Normalised path position of each output point (park adds its ride-along point)."""
    if isinstance(seg, ParkSegment):
        if seg.action == "park":
            return np.concatenate([np.zeros((u.shape[0], 1)), u], axis=1)
        return np.concatenate([u, np.ones((u.shape[0], 1))], axis=1)
    return u


def check_route(route: Route, robot: Robot) -> None:
    """Design-dependent consistency of a route (face direction, ramp ends); RouteError."""
    sheet = robot.sheet
    for i, seg in enumerate(route.segment):
        where = f"segment[{i}] ({seg.kind})"
        if isinstance(seg, BendSegment):
            face = seg.face or sheet.face
            rising = seg.theta_to_deg > seg.theta_from_deg
            if rising != (face == "concave"):
                want = "grows" if face == "concave" else "falls"
                raise RouteError(
                    f"{where}: driving forward on the {face} face the gravity angle {want}; "
                    f"theta_from_deg={seg.theta_from_deg:g} -> theta_to_deg={seg.theta_to_deg:g}"
                    " goes the other way (swap them, or change face)"
                )
            t = seg.thickness_m or sheet.thickness_m
            rho = seg.radius_m or sheet.bend_radius_m
            if face == "convex" and t >= rho:
                raise RouteError(f"{where}: on a convex face the sheet must be thinner than rho")
            try:  # the design's own checks: both carts' contacts must fit on their circles
                robot.replace(
                    **{
                        "sheet.thickness_m": t,
                        "sheet.park_thickness_m": max(t, sheet.park_thickness_m),
                        "sheet.bend_radius_m": rho,
                        "sheet.face": face,
                    }
                )
            except ValueError as err:
                detail = "; ".join(
                    e["msg"].removeprefix("Value error, ") for e in getattr(err, "errors", list)()
                ) or str(err)
                raise RouteError(
                    f"{where}: the carts do not fit this bend (radius_m = {rho:g}, "
                    f"thickness_m = {t:g}, {face}): {detail}"
                ) from err
        if isinstance(seg, RampSegment):
            thin = seg.thickness_m or sheet.thickness_m
            thick = seg.end_thickness_m or sheet.park_thickness_m
            if thick <= thin:
                raise RouteError(
                    f"{where}: end_thickness_m ({thick:g} m) must exceed the thin end "
                    f"thickness_m ({thin:g} m)"
                )


@dataclass(frozen=True)
class FailurePoint:
    """Where a route first fails, and why (in words)."""

    segment: int
    segment_name: str
    kind: str
    s_m: float
    position: str
    flags: int
    parameter: float | None = None  # theta (deg), ramp travel L (m) or slot offset (m)
    parameter_name: str = "none"  # theta_deg, L_m, offset_m or none

    @property
    def failures(self) -> list[str]:
        return failure_names(self.flags)

    @property
    def explanations(self) -> list[str]:
        return explain(self.flags)

    def sentence(self) -> str:
        return (
            f"fails first in segment {self.segment} ({self.segment_name}) at s = "
            f"{self.s_m * 1e3:.1f} mm ({self.position}): " + "; ".join(self.explanations)
        )

    def to_dict(self) -> dict:
        return {
            "segment": self.segment,
            "segment_name": self.segment_name,
            "kind": self.kind,
            "s_m": self.s_m,
            "position": self.position,
            "parameter": self.parameter,
            "parameter_name": self.parameter_name,
            "failures": self.failures,
            "explanations": self.explanations,
        }


@dataclass(frozen=True)
class SegmentSummary:
    """One segment of a route: its span, verdict, weakest point and first failure."""

    index: int
    name: str
    kind: str
    start_m: float
    end_m: float
    works: bool
    worst_margin: float | None
    weakest: str
    weakest_s_m: float | None
    flags: int
    first_failure: FailurePoint | None

    def to_dict(self) -> dict:
        return {
            "index": self.index,
            "name": self.name,
            "kind": self.kind,
            "start_m": self.start_m,
            "end_m": self.end_m,
            "works": self.works,
            "worst_margin": self.worst_margin,
            "weakest": self.weakest,
            "weakest_s_m": self.weakest_s_m,
            "failures": failure_names(self.flags),
            "first_failure": None if self.first_failure is None else self.first_failure.to_dict(),
        }


def _describe(parameter_name: str, value: float, kind: str, first: bool, action: str) -> str:
    if parameter_name == "theta_deg":
        return f"theta = {value:+.1f} deg"
    if parameter_name == "L_m":
        return f"ramp travel L = {value * 1e3:.1f} mm"
    if parameter_name == "offset_m":
        if action == "park" and first:
            return "before the bumper, slave pulled along at the parking gap"
        if action == "engage" and first:
            return "after engaging, slave pulled along at the parking gap"
        where = "ahead of" if action == "park" else "behind"
        return f"master {value * 1e3:.1f} mm {where} the parked slave"
    return "all along it (same conditions)"


@dataclass(frozen=True)
class RouteResult:
    """A route evaluated for one design: the profile along the path and the verdicts.

    ``profile`` maps :data:`PROFILE_KEYS` to arrays over the path points (SI; ``parameter`` is
    ``theta`` in degrees on bends/straights, ``L`` in m on ramps, the master-slave offset in m
    in the slot); ``segment_index`` and ``failures`` (Failure flags) are per point too.
    """

    route: Route
    robot: Robot
    profile: dict[str, Array]
    segment_index: NDArray[np.int64]
    failures: NDArray[np.int64]
    segments: list[SegmentSummary]
    first_failure: FailurePoint | None
    labels: list[str] = field(default_factory=list)

    def point_label(self, j: int) -> str:
        """Path point ``j`` in words: its segment and position."""
        i = int(self.segment_index[j])
        return f"segment {i} ({self.route.label(i)}), {self.labels[j]}"

    @property
    def ok(self) -> bool:
        return self.first_failure is None

    @property
    def worst_margin(self) -> float | None:
        vals = [s.worst_margin for s in self.segments]
        if any(v is None for v in vals):
            return None
        return float(min(vals))

    @property
    def weakest_segment(self) -> SegmentSummary:
        return min(
            self.segments,
            key=lambda s: -math.inf if s.worst_margin is None else s.worst_margin,
        )

    @property
    def length_m(self) -> float:
        return self.segments[-1].end_m

    def verdict(self) -> str:
        if self.ok:
            w = self.weakest_segment
            return (
                f"works along the whole route ({self.length_m:.2f} m); worst traction margin "
                f"{self.worst_margin:.3f} in segment {w.index} ({w.name}), {w.weakest}"
            )
        return self.first_failure.sentence()

    def to_dict(self, profile: bool = False) -> dict:
        out = {
            "route": self.route.name,
            "description": self.route.description,
            "design": self.robot.name,
            "ok": self.ok,
            "verdict": self.verdict(),
            "length_m": self.length_m,
            "worst_margin": self.worst_margin,
            "first_failure": None if self.first_failure is None else self.first_failure.to_dict(),
            "segments": [s.to_dict() for s in self.segments],
        }
        if profile:
            out["profile"] = {k: v for k, v in self.profile.items()}
            out["profile"]["segment_index"] = self.segment_index
            out["profile"]["failures"] = [failure_names(f) for f in self.failures]
        return out


def _run(route: Route, ctx: _Context, resolution: float):
    """All segments for a batch: list of (segment, u, _SegOut)."""
    out = []
    for seg in route.segment:
        u = _segment_u(seg, _resolved_points(seg, resolution))
        res = _solve_segment(seg, ctx, u)
        res.length = np.broadcast_to(res.length, (ctx.n, 1))
        out.append((seg, u, res))
    return out


def _refine(seg, ctx: _Context, u_ok: float, u_bad: float, iterations: int = 30) -> float:
    """Bisect the first failing position inside a sampled interval (one design)."""
    for _ in range(iterations):
        mid = 0.5 * (u_ok + u_bad)
        res = _solve_segment(seg, ctx, np.array([[mid]]))
        k = 1 if (isinstance(seg, ParkSegment) and seg.action == "park") else 0
        if res.flags[0, k] != 0:
            u_bad = mid
        else:
            u_ok = mid
    return u_bad


def evaluate_route(
    route: Route,
    robot: Robot,
    resolution: float = 1.0,
    refine: bool = True,
    **values: float,
) -> RouteResult:
    """Evaluate ``robot`` along ``route``: profile, segment verdicts and the first failure.

    Parameters
    ----------
    route, robot
    resolution : float
        Scale of the default samples per segment (1 = every 2 deg on bends).
    refine : bool
        Bisect the first failure's position between the last good and the first bad sample.
    **values : float
        Design values to use instead of ``robot``'s (:data:`DESIGN_VARIABLES`, SI, radians).
    """
    check_route(route, robot)
    ctx = _context(robot, values, 1)
    solved = _run(route, ctx, resolution)
    start = 0.0
    parts, seg_idx, flags_all, summaries, labels = [], [], [], [], []
    first: FailurePoint | None = None
    for i, (seg, u, res) in enumerate(solved):
        length = float(res.length[0, 0])
        pu = _path_u(seg, u)[0]
        s = start + length * pu
        arrays = {k: v[0] for k, v in res.arrays.items()}
        arrays["s_m"] = s
        # a parked slave is held by the slot: its contact forces are no condition, not shown
        on = np.broadcast_to(res.slave_checked[0], s.shape)
        for key in ("slave_wheel_normal_N", "slave_skid_normal_N", "slave_offset_m"):
            arrays[key] = np.where(on, arrays[key], np.nan)
        flags = res.flags[0]
        name = route.label(i)
        action = getattr(seg, "action", "")
        npts = len(s)

        def label(j: int, value=None, arrays=arrays, res=res, seg=seg, npts=npts) -> str:
            action = getattr(seg, "action", "")
            v = arrays["parameter"][j] if value is None else value
            edge = (j == 0) if action == "park" else (j == npts - 1)
            return _describe(res.parameter_name, float(v), seg.kind, edge, action)

        margin = np.where(np.isnan(arrays["traction_margin"]), -np.inf, arrays["traction_margin"])
        k = int(np.argmin(margin))
        bad = np.nonzero(flags)[0]
        seg_first = None
        if bad.size:
            j = int(bad[0])
            s_fail, position, fl = float(s[j]), label(j), int(flags[j])
            value = float(arrays["parameter"][j])
            is_ride = isinstance(seg, ParkSegment) and (
                (action == "park" and j == 0) or (action == "engage" and j == npts - 1)
            )
            j_ok = j - 1
            if refine and not is_ride and j_ok >= (1 if action == "park" else 0):
                uo, ub = float(pu[j_ok]), float(pu[j])
                ub = _refine(seg, ctx, uo, ub)
                res1 = _solve_segment(seg, ctx, np.array([[ub]]))
                k1 = 1 if action == "park" else 0
                value = float(res1.arrays["parameter"][0, k1])
                s_fail = start + length * ub
                position = label(j, value)
                fl = int(res1.flags[0, k1]) or fl
            value = value if math.isfinite(value) else None
            seg_first = FailurePoint(
                i, name, seg.kind, s_fail, position, fl, value, res.parameter_name
            )
            if first is None:
                first = seg_first
        worst = float(margin[k])
        summaries.append(
            SegmentSummary(
                index=i,
                name=name,
                kind=seg.kind,
                start_m=start,
                end_m=start + length,
                works=bad.size == 0,
                worst_margin=worst if math.isfinite(worst) else None,
                weakest=label(k),
                weakest_s_m=float(s[k]) if math.isfinite(worst) else None,
                flags=int(np.bitwise_or.reduce(flags)),
                first_failure=seg_first,
            )
        )
        parts.append(arrays)
        labels.extend(label(j) for j in range(npts))
        seg_idx.append(np.full(npts, i))
        flags_all.append(flags)
        start += length
    profile = {k: np.concatenate([p[k] for p in parts]) for k in PROFILE_KEYS}
    return RouteResult(
        route=route,
        robot=robot,
        profile=profile,
        segment_index=np.concatenate(seg_idx),
        failures=np.concatenate(flags_all).astype(np.int64),
        segments=summaries,
        first_failure=first,
        labels=labels,
    )


# --------------------------------------------------------------------------- batches


@dataclass(frozen=True)
class BatchResult:
    """Per-design reductions of a route over a batch of ``n`` designs (arrays of shape ``(n,)``).

    ``slack`` is the smallest normalised slack of every operating condition over the route
    (traction margin; normal forces over the cart's weight; ``1 - torque / limit``), the
    quantity a design search pushes above zero; ``lost`` the fraction of path points where the
    slave has no equilibrium (undefined forces).
    """

    ok: NDArray[np.bool_]
    worst_margin: Array  # min traction margin over the route; -inf where undefined somewhere
    worst_point: NDArray[np.int64]  # path point of the worst margin
    flags: NDArray[np.int64]  # union of the route's failure flags
    first_point: NDArray[np.int64]  # first failing path point, -1 if none
    first_flags: NDArray[np.int64]
    first_segment: NDArray[np.int64]  # -1 if none
    slack: dict[str, Array]
    lost: Array
    point_segment: NDArray[np.int64]  # (P,) segment index of each path point

    @property
    def n(self) -> int:
        return self.ok.shape[0]


#: Condition slacks reported by :func:`evaluate_batch` (all > 0 in a working design).
SLACK_KEYS = (
    "traction_margin",
    "master_wheel_normal",
    "master_skid_normal",
    "slave_wheel_normal",
    "slave_skid_normal",
    "motor_torque",
)


def _reduce(route: Route, ctx: _Context, resolution: float) -> BatchResult:
    solved = _run(route, ctx, resolution)
    arrays = _concat([res.arrays for _, _, res in solved])
    flags = np.concatenate([np.broadcast_to(res.flags, (ctx.n, res.flags.shape[1]))
                            for _, _, res in solved], axis=1)  # fmt: skip
    checked = np.concatenate([res.slave_checked for _, _, res in solved], axis=1)
    seg_of = np.concatenate(
        [np.full(res.flags.shape[1], i) for i, (_, _, res) in enumerate(solved)]
    )
    margin = arrays["traction_margin"]
    safe = np.where(np.isnan(margin), -np.inf, margin)
    worst_point = np.argmin(safe, axis=1)
    worst = np.take_along_axis(safe, worst_point[:, None], 1)[:, 0]
    bad = flags != 0
    any_bad = bad.any(axis=1)
    first_point = np.where(any_bad, np.argmax(bad, axis=1), -1)
    first_flags = np.where(
        any_bad, np.take_along_axis(flags, np.maximum(first_point, 0)[:, None], 1)[:, 0], 0
    )
    p = ctx.params
    w_r = np.broadcast_to(p.master.mass * p.gravity, (ctx.n, 1))
    w_f = np.broadcast_to(p.slave.mass * p.gravity, (ctx.n, 1))

    def lowest(a: Array) -> Array:
        a = np.where(np.isnan(a), np.inf, a)
        return np.min(a, axis=1) if a.shape[1] else np.full(ctx.n, np.inf)

    nan = np.nan
    slack = {
        "traction_margin": lowest(margin),
        "master_wheel_normal": lowest(arrays["master_wheel_normal_N"] / w_r),
        "master_skid_normal": lowest(arrays["master_skid_normal_N"] / w_r),
        "slave_wheel_normal": lowest(np.where(checked, arrays["slave_wheel_normal_N"] / w_f, nan)),
        "slave_skid_normal": lowest(np.where(checked, arrays["slave_skid_normal_N"] / w_f, nan)),
    }
    limit = p.motor_torque_limit
    slack["motor_torque"] = (
        np.full(ctx.n, np.inf) if limit is None else lowest(1.0 - arrays["wheel_torque_Nm"] / limit)
    )
    lost = np.mean((flags & int(Failure.NO_SLAVE_EQUILIBRIUM)) != 0, axis=1)
    return BatchResult(
        ok=~any_bad,
        worst_margin=worst,
        worst_point=worst_point,
        flags=np.bitwise_or.reduce(flags, axis=1),
        first_point=first_point,
        first_flags=first_flags,
        first_segment=np.where(any_bad, seg_of[np.maximum(first_point, 0)], -1),
        slack=slack,
        lost=lost,
        point_segment=seg_of,
    )


def evaluate_batch(
    route: Route,
    robot: Robot,
    values: dict[str, ArrayLike] | None = None,
    n: int | None = None,
    resolution: float = 1.0,
    chunk: int = 1000,
) -> BatchResult:
    """Evaluate a batch of designs along ``route``; per-design reductions (vectorised).

    Parameters
    ----------
    route, robot
        The route and the base design.
    values : dict of name -> array (n,)
        Design values per batch member (:data:`DESIGN_VARIABLES` names, SI, radians; plus
        the sheet tolerance terms ``t_scale``, ``t_delta``, ``t_park_scale``, ``t_park_delta``
        applied to every segment's thickness ``t' = t * scale + delta``).
    n : int
        Batch size (default: the length of the value arrays).
    resolution : float
        Scale of the default samples per segment.
    chunk : int
        Designs solved per call of the core, bounding memory (about ``chunk * points * 200`` B).
    """
    values = dict(values or {})
    check_route(route, robot)
    if n is None:
        sizes = {np.size(v) for v in values.values()} - {1}
        if len(sizes) > 1:
            raise ValueError(f"value arrays have different lengths {sorted(sizes)}")
        n = sizes.pop() if sizes else 1
    arrays = {
        k: np.broadcast_to(np.asarray(v, dtype=float).ravel(), (n,)) for k, v in values.items()
    }
    parts = []
    for lo in range(0, n, chunk):
        hi = min(n, lo + chunk)
        ctx = _context(robot, {k: v[lo:hi] for k, v in arrays.items()}, hi - lo)
        parts.append(_reduce(route, ctx, resolution))
    if len(parts) == 1:
        return parts[0]
    cat = lambda name: np.concatenate([getattr(p, name) for p in parts])  # noqa: E731
    return BatchResult(
        ok=cat("ok"),
        worst_margin=cat("worst_margin"),
        worst_point=cat("worst_point"),
        flags=cat("flags"),
        first_point=cat("first_point"),
        first_flags=cat("first_flags"),
        first_segment=cat("first_segment"),
        slack={k: np.concatenate([p.slack[k] for p in parts]) for k in parts[0].slack},
        lost=cat("lost"),
        point_segment=parts[0].point_segment,
    )


# --------------------------------------------------------------------------- output (edge)


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Index ranges ``[a, b]`` of consecutive True values."""
    out, start = [], None
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        if not m and start is not None:
            out.append((start, i - 1))
            start = None
    if start is not None:
        out.append((start, len(mask) - 1))
    return out


def plot_route(result: RouteResult, path: str | os.PathLike | None = None, ax=None):
    """Traction margin (top) and contact forces (bottom) along the route; failures shaded.

    Segment boundaries are dashed lines with the segment numbers; failing stretches are shaded
    red. Writes a PNG to ``path`` when given; returns the Matplotlib figure. Matplotlib is
    imported here only.
    """
    import matplotlib  # noqa: PLC0415 - only when drawing

    if path is not None and ax is None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt  # noqa: PLC0415

    prof = result.profile
    s = prof["s_m"]
    if ax is None:
        fig, (ax_m, ax_f) = plt.subplots(
            2, 1, figsize=(11, 6.5), sharex=True, gridspec_kw={"height_ratios": [3, 2]}
        )
    else:
        ax_m, ax_f = ax
        fig = ax_m.figure
    margin = prof["traction_margin"]
    for i in range(len(result.segments)):
        mask = result.segment_index == i
        ax_m.plot(s[mask], margin[mask], color="C0", lw=1.6, marker="." if mask.sum() <= 2 else "")
        ax_f.plot(s[mask], prof["master_wheel_normal_N"][mask], color="C0", lw=1.2)
        ax_f.plot(s[mask], prof["master_skid_normal_N"][mask], color="C1", lw=1.2)
        ax_f.plot(s[mask], prof["slave_wheel_normal_N"][mask], color="C2", lw=1.0, ls="--")
        ax_f.plot(s[mask], prof["slave_skid_normal_N"][mask], color="C3", lw=1.0, ls="--")
    from matplotlib.lines import Line2D  # noqa: PLC0415

    ax_f.legend(
        [Line2D([], [], color=c, ls=ls) for c, ls in (("C0", "-"), ("C1", "-"), ("C2", "--"),
                                                     ("C3", "--"))],
        ["master wheel R⊥0r", "master skid R⊥1r", "slave wheel F⊥0f", "slave skid F⊥1f"],
        fontsize=8, ncol=4, loc="best", framealpha=0.85,
    )  # fmt: skip
    for a in (ax_m, ax_f):
        for seg in result.segments:
            a.axvline(seg.start_m, color="0.6", ls=":", lw=0.8)
        for lo, hi in _runs(result.failures != 0):
            left, right = s[max(lo - 1, 0)], s[hi]
            short = 0.006 * max(result.length_m, 1e-9)  # keep short failures visible
            if right - left < short:
                mid = 0.5 * (left + right)
                left, right = mid - short / 2, mid + short / 2
            a.axvspan(left, right, color="red", alpha=0.25, lw=0)
        a.axhline(0.0, color="k", lw=0.8)
        a.grid(alpha=0.3)
    top = ax_m.get_ylim()[1]
    for seg in result.segments:
        mid = 0.5 * (seg.start_m + seg.end_m)
        ax_m.text(mid, top, str(seg.index), ha="center", va="bottom", fontsize=8)
    if result.first_failure is not None:
        ax_m.axvline(result.first_failure.s_m, color="red", lw=1.2)
    ax_m.set_ylabel("traction margin $T_\\mu$")
    ax_f.set_ylabel("normal force (N)")
    ax_f.set_xlabel("path coordinate s: master travel along the route (m)")
    status = "works" if result.ok else "FAILS (red: failing stretches, line: first failure)"
    ax_m.set_title(
        f"{result.route.name} with {result.robot.name}: {status}; segments numbered above",
        fontsize=10,
        pad=16,
    )
    fig.tight_layout()
    if path is not None:
        from .io import atomic_write  # noqa: PLC0415

        with atomic_write(path, "wb") as fh:
            fig.savefig(fh, format="png", dpi=110)
        plt.close(fig)
    return fig


def write_profile_csv(result: RouteResult, path: str | os.PathLike) -> None:
    """The profile along the route as CSV (SI units in the column names)."""
    import csv  # noqa: PLC0415

    from .io import atomic_write  # noqa: PLC0415

    keys = [k for k in PROFILE_KEYS if k != "s_m"]
    with atomic_write(path) as fh:
        writer = csv.writer(fh)
        writer.writerow(["s_m", "segment", "segment_name", "kind", "position", *keys, "failures"])
        for j in range(len(result.profile["s_m"])):
            i = int(result.segment_index[j])
            seg = result.route.segment[i]
            row = [f"{result.profile['s_m'][j]:.6g}", i, result.route.label(i), seg.kind]
            row.append(result.labels[j] if result.labels else "")
            for k in keys:
                v = float(result.profile[k][j])
                row.append(f"{v:.6g}" if math.isfinite(v) else "")
            row.append(";".join(failure_names(int(result.failures[j]))))
            writer.writerow(row)


def route_report_section(result: RouteResult, figure: str | None = "route.png") -> str:
    """HTML fragment for the report: verdict, a table of segments, the margin figure.

    ``figure`` is the PNG's path relative to the report page (None: no figure).
    """
    import html  # noqa: PLC0415

    e = html.escape
    rows = []
    for seg in result.segments:
        margin = "undefined" if seg.worst_margin is None else f"{seg.worst_margin:.3f}"
        verdict = "works" if seg.works else "FAILS"
        what = (
            e(seg.first_failure.position + ": " + ", ".join(seg.first_failure.failures))
            if seg.first_failure is not None
            else "weakest: " + e(seg.weakest)
        )
        cls = "ok" if seg.works else "fail"
        rows.append(
            f'<tr class="{cls}"><td>{seg.index}</td><td>{e(seg.name)}</td><td>{e(seg.kind)}</td>'
            f"<td>{seg.start_m:.3f}&ndash;{seg.end_m:.3f}</td><td>{verdict}</td>"
            f"<td>{margin}</td><td>{what}</td></tr>"
        )
    verdict = e(result.verdict())
    head = "works" if result.ok else "fails"
    parts = [
        f"<h2>Route: {e(result.route.name)}</h2>",
        f"<p>{e(result.route.description)}</p>" if result.route.description else "",
        f"<p><strong>The design {head} on this route</strong>: {verdict}.</p>",
    ]
    if result.first_failure is not None:
        items = "".join(f"<li>{e(t)}</li>" for t in result.first_failure.explanations)
        parts.append(f"<ul>{items}</ul>")
    parts.append(
        "<table><thead><tr><th>#</th><th>segment</th><th>kind</th><th>s (m)</th>"
        "<th>verdict</th><th>worst T<sub>&mu;</sub></th><th>where / what</th></tr></thead>"
        f"<tbody>{''.join(rows)}</tbody></table>"
    )
    if figure is not None:
        parts.append(
            f'<figure><img src="{e(figure)}" alt="traction margin along the route" '
            'style="max-width:100%"><figcaption>Traction margin and normal forces along the '
            "route (path coordinate: master travel); dotted lines separate the segments, red "
            "shading marks failing stretches.</figcaption></figure>"
        )
    return "\n".join(p for p in parts if p)
