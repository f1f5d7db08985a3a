"""Route files: the schema of a track, its validation and loading (TOML).

A route file (TOML) lists the segments the master drives, in order (``[[segment]]`` tables):

``floor``
    a horizontal sheet, the master upright; ``mode = "coupled"`` (slave under the sheet) or
    ``"alone"`` (the slave is parked; Phase F).
``straight``
    a flat sheet at one inclination ``theta_deg`` (0 wall, 90 ceiling; Phases A, C) or, with
    ``theta_from_deg``/``theta_to_deg``, a long gradual change of inclination treated as locally
    flat (the large-radius limit of a bend). With ``heading_deg`` it drives across the sheet at
    that heading, with ``heading_from_deg``/``heading_to_deg`` it turns on it (the
    three-dimensional model).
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
"""

from __future__ import annotations

import os
import tomllib
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..design import Robot
from ..errors import RouteError
from ..io.inputs import parse_toml, read_text_file
from ..io.messages import BOUND_WORDS, describe_value, did_you_mean, unit_of

__all__ = [
    "BUILTIN_ROUTE",
    "BUILTIN_ROUTES",
    "FloorSegment",
    "StraightSegment",
    "BendSegment",
    "RampSegment",
    "ParkSegment",
    "Segment",
    "Route",
    "RouteError",
    "route_from_dict",
    "load_route",
    "builtin_route",
    "check_route",
]

Array = NDArray[np.float64]


#: The built-in route: the paper's Figure 2 track, shipped as package data.
BUILTIN_ROUTE = "figure2_route.toml"

#: Every built-in route by name: the Figure 2 track, a window-cleaning S-path on a vertical
#: pane and every heading on a wall (the three-dimensional model).
BUILTIN_ROUTES = {
    "figure2": BUILTIN_ROUTE,
    "window": "window_route.toml",
    "headings": "headings_route.toml",
}


#: Route files are read as written: a number is a number (not the text "0.003", not true),
#: finite, and a count a whole number (as design files are read).
_STRICT = ConfigDict(frozen=True, extra="forbid", strict=True, allow_inf_nan=False)


class _Segment(BaseModel):
    model_config = _STRICT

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
    """A flat sheet at inclination ``theta_deg``, or a gradual change from/to (locally flat).

    With a heading (``heading_deg``, or ``heading_from_deg``/``heading_to_deg`` for a turn on
    the sheet, treated as driving straight at each heading: the large-radius limit) it is solved
    by the three-dimensional model (docs/model.md, "Heading and the lateral direction
    (three-dimensional model)"); a turn keeps the inclination fixed.
    """

    kind: Literal["straight"]
    theta_deg: float | None = Field(
        None, ge=-360, le=360, description="gravity angle: -90 floor, 0 wall, 90 ceiling, deg"
    )
    theta_from_deg: float | None = Field(None, ge=-360, le=360, description="start angle, deg")
    theta_to_deg: float | None = Field(None, ge=-360, le=360, description="end angle, deg")
    heading_deg: float | None = Field(
        None, ge=-360, le=360, description="heading on the sheet: 0 up, 90 across, 180 down, deg"
    )
    heading_from_deg: float | None = Field(
        None, ge=-360, le=360, description="heading at the start of a turn, deg"
    )
    heading_to_deg: float | None = Field(
        None, ge=-360, le=360, description="heading at the end of a turn, deg"
    )
    length_m: float = Field(0.2, gt=0, le=1e4, description="length driven, m")

    @model_validator(mode="after")
    def _check(self) -> StraightSegment:
        ends = (self.theta_from_deg is None, self.theta_to_deg is None)
        if self.theta_deg is not None and ends != (True, True):
            raise ValueError("give either theta_deg or theta_from_deg/theta_to_deg, not both")
        if self.theta_deg is None and ends != (False, False):
            raise ValueError("give theta_deg, or both theta_from_deg and theta_to_deg")
        turn = (self.heading_from_deg is None, self.heading_to_deg is None)
        if self.heading_deg is not None and turn != (True, True):
            raise ValueError("give either heading_deg or heading_from_deg/heading_to_deg, not both")
        if turn[0] != turn[1]:
            raise ValueError("a turn needs both heading_from_deg and heading_to_deg")
        if turn == (False, False) and self.theta_deg is None:
            raise ValueError("a turn (heading_from_deg/heading_to_deg) needs one theta_deg")
        return self

    @property
    def thetas_deg(self) -> tuple[float, float]:
        if self.theta_deg is not None:
            return self.theta_deg, self.theta_deg
        return self.theta_from_deg, self.theta_to_deg

    @property
    def headings_deg(self) -> tuple[float, float] | None:
        """Heading at the start and the end (degrees), None: planar (straight up the sheet)."""
        if self.heading_deg is not None:
            return self.heading_deg, self.heading_deg
        if self.heading_from_deg is not None:
            return self.heading_from_deg, self.heading_to_deg
        return None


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

    model_config = _STRICT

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


#: How a route file lists its segments (for the messages about a missing or malformed list).
_TABLES_HINT = (
    "list them in driving order as [[segment]] tables, each with a kind "
    f"({', '.join(_SEGMENT_TYPES)}); see upsidedown/data/figure2_route.toml"
)


def _format_route_errors(err: ValidationError, source: str) -> str:
    """One line per problem: the field path, the value given and what was expected.

    The wording and the "did you mean" suggestions are the design files' (:mod:`upsidedown.io`).
    """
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
        kind = e["type"]
        ctx = e.get("ctx") or {}
        unit = unit_of(str(loc[-1])) if loc else ""
        given = "" if isinstance(value, (dict, list)) else f" = {describe_value(value)}"
        if kind == "extra_forbidden":
            hint = did_you_mean(str(loc[-1]), fields)
            more = f" (did you mean {hint!r}?)" if hint else f"; known keys: {', '.join(fields)}"
            lines.append(f"  {where}{given}: unknown key{more}")
        elif kind == "missing" and where == "segment":
            lines.append(f"  {where}: the route has no segments; {_TABLES_HINT}")
        elif kind == "missing":
            lines.append(f"  {where}: required field is missing")
        elif where == "segment" and isinstance(value, dict):
            lines.append(
                f"  {where}: a single [segment] table; write [[segment]] (double brackets) "
                "before each segment"
            )
        elif where == "segment" and kind in ("list_type", "too_short"):
            shown = " = []" if kind == "too_short" else given
            lines.append(f"  {where}{shown}: expected one or more segments; {_TABLES_HINT}")
        elif loc[:1] == ["segment"] and kind in ("model_attributes_type", "dict_type"):
            lines.append(f"  {where}{given}: expected a segment table; {_TABLES_HINT}")
        elif kind == "string_type":
            lines.append(f"  {where}{given}: expected text in quotes")
        elif kind in ("union_tag_not_found", "union_tag_invalid"):
            kinds = ", ".join(_SEGMENT_TYPES)
            got = value.get("kind") if isinstance(value, dict) else None
            hint = did_you_mean(str(got), list(_SEGMENT_TYPES)) if got is not None else None
            more = f" (did you mean {hint!r}?)" if hint else ""
            shown = "is missing" if got is None else f"is {got!r}{more}"
            lines.append(f"  {where}: segment kind {shown}; expected one of {kinds}")
        elif kind in BOUND_WORDS:
            bound = BOUND_WORDS[kind].format(**{k: ctx.get(k) for k in ("gt", "ge", "lt", "le")})
            expected = f"expected a number {bound}" + (f" ({unit})" if unit else "")
            lines.append(f"  {where}{given}: {expected}")
        elif kind in ("float_type", "float_parsing"):
            expected = "expected a number" + (f" in {unit}" if unit else "")
            lines.append(f"  {where}{given}: {expected}")
        elif kind in ("int_type", "int_parsing", "int_from_float"):
            lines.append(f"  {where}{given}: expected a whole number")
        elif kind == "finite_number":
            lines.append(f"  {where}{given}: expected a finite number")
        elif kind == "bool_type":
            lines.append(f"  {where}{given}: expected true or false")
        else:
            msg = e["msg"].removeprefix("Value error, ")
            if kind == "literal_error":
                msg = "expected " + msg.removeprefix("Input should be ")
            lines.append(f"  {where}{given}: {msg}")
    return "\n".join(lines)


def route_from_dict(data: dict, source: str = "route") -> Route:
    """Validate a route dictionary (as read from TOML); raises :class:`RouteError`."""
    try:
        return Route.model_validate(data)
    except ValidationError as err:
        raise RouteError(_format_route_errors(err, source)) from err


def load_route(path: str | os.PathLike) -> Route:
    """Read and validate a TOML route file; raises :class:`RouteError` naming the field.

    The file is read like a design file (:func:`upsidedown.io.inputs.read_text_file`: a
    regular UTF-8 file of at most 1 MB).
    """
    path = Path(path)
    text = read_text_file(path, "route file", RouteError)
    return route_from_dict(parse_toml(text, path, RouteError), str(path))


def builtin_route(name: str = "figure2") -> Route:
    """A built-in route (:data:`BUILTIN_ROUTES`): by default the paper's Figure 2 track
    (``data/figure2_route.toml``); ``"window"`` the S-path on a window pane, ``"headings"``
    a full turn on a wall."""
    if name not in BUILTIN_ROUTES:
        raise RouteError(f"no built-in route {name!r}; known: {', '.join(BUILTIN_ROUTES)}")
    file = BUILTIN_ROUTES[name]
    text = resources.files("upsidedown").joinpath("data", file).read_text("utf-8")
    return route_from_dict(tomllib.loads(text), f"<built-in {file}>")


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
