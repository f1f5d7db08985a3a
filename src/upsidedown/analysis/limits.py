"""Which input made a configuration impossible, and the nearest value of it that is possible.

A configuration that cannot exist (the magnets overlap, the sheet's faces meet, a magnet lies in
the sheet: :data:`~upsidedown.conditions.IMPOSSIBLE_GEOMETRY`, docs/model.md, "Impossible
geometry") is a named failure wherever a batch meets it. When one configuration is asked for on
its own (``upsidedown point``, ``upsidedown climb``) and an input given for it, not the design,
makes it impossible, :func:`geometry_limit` says which input and how far it can go: the command
line refuses the point and names the option.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import ArrayLike

from ..conditions import IMPOSSIBLE_GEOMETRY, NamedFailures
from ..design import Robot
from ..statics import Equilibrium, Params, solve_cylinder, solve_flat, solve_parked
from .models import MagnetModelName, make_params

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = ["Configuration", "configuration", "solve_configuration", "GeometryLimit",
           "geometry_limit"]  # fmt: skip

#: Rounds of the batched bisection and the values tried in each: 32^6 ~ 1e9 parts of the range.
_ROUNDS, _TRIES = 6, 33


@dataclass(frozen=True)
class Configuration:
    """One configuration's inputs, resolved against the design (SI, radians)."""

    theta_rad: ArrayLike
    thickness_m: float
    surface: Literal["flat", "cylinder"] = "flat"
    bend_radius_m: float | None = None
    face: Literal["concave", "convex"] | None = None
    ramp_angle_rad: float = 0.0
    travel_m: float = 0.0
    park_offset_m: float | None = None

    @property
    def parked(self) -> bool:
        return self.park_offset_m is not None and self.surface == "flat"


def configuration(
    robot: Robot,
    theta_rad: ArrayLike,
    thickness_m: float | None = None,
    surface: Literal["flat", "cylinder"] = "flat",
    bend_radius_m: float | None = None,
    face: Literal["concave", "convex"] | None = None,
    ramp_angle_rad: float = 0.0,
    travel_m: float = 0.0,
    park_offset_m: float | None = None,
) -> Configuration:
    """The inputs of :func:`~.point.operating_point` with the design's defaults filled in: the
    thickness is the sheet's (the parking gap when parked), the bend and face the design's."""
    sheet = robot.sheet
    parked = park_offset_m is not None and surface == "flat"
    default_t = sheet.park_thickness_m if parked else sheet.thickness_m
    t = default_t if thickness_m is None else thickness_m
    if surface == "cylinder":
        rho = sheet.bend_radius_m if bend_radius_m is None else bend_radius_m
        return Configuration(theta_rad, t, surface, rho, face or sheet.face)
    if park_offset_m is not None:
        return Configuration(theta_rad, t, surface, park_offset_m=park_offset_m)
    return Configuration(theta_rad, t, surface, ramp_angle_rad=ramp_angle_rad, travel_m=travel_m)


def solve_configuration(params: Params, c: Configuration, **values: ArrayLike) -> Equilibrium:
    """Solve ``c`` with the batched core, any of its inputs replaced by ``values`` (arrays that
    broadcast with ``theta_rad``)."""
    get = lambda name: values.get(name, getattr(c, name))  # noqa: E731
    if c.surface == "cylinder":
        concave = get("face") == "concave"
        return solve_cylinder(
            params, get("thickness_m"), c.theta_rad, get("bend_radius_m"), concave
        )
    if c.parked:
        return solve_parked(params, get("thickness_m"), c.theta_rad, get("park_offset_m"))
    return solve_flat(params, get("thickness_m"), c.theta_rad, get("travel_m"),
                      get("ramp_angle_rad"))  # fmt: skip


@dataclass(frozen=True)
class GeometryLimit(NamedFailures):
    """Why a configuration asked for cannot exist: the input to blame (``name``, a field of
    :class:`Configuration`; several joined by ", " when only together they make it impossible),
    the value asked for, the nearest possible value on the way to the design's (``limit``; the
    design's face for ``face``; None for several inputs) and whether it is the ``largest`` or
    the ``smallest`` possible one. ``flags`` are the impossible-geometry failures at the value
    asked for."""

    name: str
    value: float | str | None
    limit: float | str | None
    bound: Literal["largest", "smallest", "only"]
    flags: int


def _impossible(eq: Equilibrium) -> np.ndarray:
    """Per value tried (the leading axis), whether any of its configurations is impossible."""
    flags = np.asarray(eq.failures) & int(IMPOSSIBLE_GEOMETRY)
    return (flags != 0).reshape(flags.shape[0], -1).any(axis=-1)


def _boundary(params: Params, c: Configuration, name: str, good: float, bad: float) -> float:
    """The possible value of ``name`` nearest ``bad`` between a possible ``good`` and an
    impossible ``bad``: a batched bisection, :data:`_TRIES` values a round."""
    theta_axes = np.ndim(c.theta_rad)
    for _ in range(_ROUNDS):
        tries = np.linspace(good, bad, _TRIES)
        shaped = tries.reshape((-1,) + (1,) * max(theta_axes, 0))
        impossible = _impossible(solve_configuration(params, c, **{name: shaped}))
        impossible[0] = False  # ``good`` is possible
        k = int(np.argmax(impossible)) if impossible.any() else _TRIES - 1
        good, bad = float(tries[k - 1]), float(tries[k])
    return good


def geometry_limit(
    robot: Robot,
    c: Configuration,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
) -> GeometryLimit | None:
    """The input that makes configuration ``c`` impossible, or None.

    None when ``c`` can exist, and when the design cannot exist even with every input at its
    own value (the design's sheet, no ramp): the design is to blame then, and each of its
    configurations carries the failure. Otherwise the first of ramp travel, ramp angle,
    thickness, bend radius and face whose own value (no ramp; the design's sheet, bend and face)
    makes ``c`` possible, with the possible value nearest the one asked for.
    """
    params = make_params(robot, magnet_model, table_spec)
    one = lambda **values: solve_configuration(params, c, **values)  # noqa: E731
    flags = int(np.bitwise_or.reduce(np.ravel(one().failures))) & int(IMPOSSIBLE_GEOMETRY)
    if not flags:
        return None
    own = configuration(robot, c.theta_rad, surface=c.surface,
                        park_offset_m=c.park_offset_m)  # fmt: skip
    neutral = {
        "travel_m": 0.0,
        "ramp_angle_rad": 0.0,
        "thickness_m": own.thickness_m,
        "bend_radius_m": own.bend_radius_m,
        "face": own.face,
    }
    given = [name for name, value in neutral.items() if getattr(c, name) != value]
    for name in given:
        if _impossible(one(**{name: _lead(neutral[name], c)})).any():
            continue
        value = getattr(c, name)
        if name == "face":
            return GeometryLimit(name, value, neutral[name], "only", flags)
        limit = _boundary(params, c, name, float(neutral[name]), float(value))
        return GeometryLimit(name, value, limit, "largest" if value > limit else "smallest", flags)
    if not given or _impossible(solve_configuration(params, c, **{
            n: _lead(neutral[n], c) for n in given})).any():  # fmt: skip
        return None  # the design itself cannot exist here
    return GeometryLimit(", ".join(given), None, None, "only", flags)


def _lead(value, c: Configuration):
    """``value`` with a leading axis of one (the values tried) before ``theta_rad``'s axes."""
    if isinstance(value, str):
        return value
    return np.reshape(float(value), (1,) + (1,) * np.ndim(c.theta_rad))
