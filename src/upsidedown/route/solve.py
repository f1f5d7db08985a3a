"""One route segment solved for a design batch with the batched core (SI, radians inside).

Evaluation (all SI inside, angles in radians): every segment is sampled on a normalised
coordinate ``u`` in [0, 1] and solved as one batched call of :mod:`upsidedown.statics`, with
design batches (an optimiser's population, Monte Carlo samples) as a leading axis. The path
coordinate is metres of master travel: ``length_m`` on floors and straights, ``rho |dtheta|`` on
bends, the ramp travel ``L`` and the drive-away distance in the slot.

The quantities a design search or a Monte Carlo varies are
:data:`upsidedown.quantities.DESIGN_VARIABLES`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..analysis import (
    PARK_SEARCH_DISTANCES,
    MagnetModelName,
    approach_failures,
    bisect_first_failure,
    drive_away_failures,
    make_params,
    ramp_length_m,
)
from ..design import Robot
from ..progress import task
from ..quantities import DESIGN_VARIABLES, ROUTE_PROFILE_KEYS, SPATIAL_INPUTS, nominal_value
from ..statics import (
    OVERRIDES,
    Params,
    solve_cylinder,
    solve_flat,
    solve_master_alone,
    solve_parked,
)
from .schema import (
    BendSegment,
    FloorSegment,
    ParkSegment,
    RampSegment,
    Route,
    StraightSegment,
)

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "DESIGN_VARIABLES",
    "nominal_value",
    "DEFAULT_POINTS",
    "PROFILE_KEYS",
    "DesignBatch",
    "design_batch",
    "SegmentSolution",
    "solve_segment",
    "ramp_segment_length",
    "ramp_segment_flags",
    "segment_positions",
    "path_positions",
    "concat_segments",
    "solve_route",
    "refine_failure",
]

Array = NDArray[np.float64]

# --------------------------------------------------------------------------- evaluation


#: Default samples per segment, by kind (segments with constant conditions are solved once).
DEFAULT_POINTS = {"bend": 91, "straight": 61, "ramp": 41, "park": 81}


@dataclass
class DesignBatch:
    """A design batch, resolved: arrays of shape ``(n, 1)`` (SI)."""

    robot: Robot
    params: Params
    n: int
    magnet_model: str
    t: Array
    t_park: Array
    ramp_angle: Array
    rho: Array
    t_scale: Array
    t_delta: Array
    park_scale: Array
    park_delta: Array
    #: the array overrides of the core (planar names and the three-dimensional model's)
    overrides: dict = field(default_factory=dict)
    _spatial: object = None

    def spatial_params(self):
        """The batch's parameters for the three-dimensional model (built once, when a
        segment has a heading)."""
        if self._spatial is None:
            from ..spatial import SpatialParams  # noqa: PLC0415

            self._spatial = SpatialParams.from_robot(self.robot, **self.overrides)
        return self._spatial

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


def design_batch(
    robot: Robot,
    values: dict[str, ArrayLike],
    n: int,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
) -> DesignBatch:
    """Resolve design values (``DESIGN_VARIABLES`` names plus the sheet tolerance terms
    ``t_scale``, ``t_delta``, ``t_park_scale``, ``t_park_delta``) to ``(n, 1)`` arrays, with
    the magnet model (``dipole`` or ``finite`` on the table grid ``table_spec``,
    :func:`upsidedown.analysis.make_params`)."""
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
    # wheel frictions (statics.balances.slave_matrix and master_matrix stack rows of one
    # shape): give the magnet height the batch shape when a friction of that cart varies.

    for cart in ("master", "slave"):
        frictions = {f"{cart}_skid_friction", f"{cart}_wheel_friction"}
        height = f"{cart}_magnet_height"
        if frictions & set(overrides) and height not in overrides:
            nominal = getattr(robot, cart).magnet.height_m
            overrides[height] = np.full((n, 1), nominal)
    params = make_params(robot, magnet_model, table_spec, **overrides)
    lateral = {k: col(k, 0.0) for k in values if k in SPATIAL_INPUTS}
    rows = {"master_magnet_count", "master_magnet_pitch", "slave_magnet_count",
            "slave_magnet_pitch"} & set(values)  # fmt: skip
    if rows:  # magnet rows of a batch of lengths: the planar and the 3-D core get the arrays
        params, sets = _row_arrays(robot, params, {k: col(k, 0.0) for k in rows})
        lateral.update(sets)

    sheet = robot.sheet
    return DesignBatch(
        robot=robot,
        params=params,
        n=n,
        magnet_model=magnet_model,
        t=col("t", sheet.thickness_m),
        t_park=col("t_park", sheet.park_thickness_m),
        ramp_angle=col("ramp_angle", math.radians(sheet.ramp_angle_deg)),
        rho=col("rho", sheet.bend_radius_m),
        t_scale=col("t_scale", 1.0),
        t_delta=col("t_delta", 0.0),
        park_scale=col("t_park_scale", 1.0),
        park_delta=col("t_park_delta", 0.0),
        overrides={**overrides, **lateral},
    )


def _row_arrays(robot: Robot, params: Params, values: dict[str, Array]):
    """The carts' magnet rows for a batch of row lengths and pitches: the planar core's
    magnetic model and the three-dimensional core's ``master_magnets``/``slave_magnets``."""
    from ..spatial.params import row_magnets  # noqa: PLC0415
    from ..spatial.planar import ArrayPlanarModel  # noqa: PLC0415

    sets = {}
    for name, sign in (("master", -1.0), ("slave", 1.0)):
        cart = getattr(robot, name)
        if cart.magnets and {f"{name}_magnet_count", f"{name}_magnet_pitch"} & set(values):
            raise ValueError(
                f"the {name}'s [[{name}.magnets]] fix its magnets: its row cannot be varied"
            )
        row = cart.magnet_row
        count = values.get(f"{name}_magnet_count", row.count)
        pitch = values.get(f"{name}_magnet_pitch", row.pitch_m)
        moment = getattr(params, name).moment
        if cart.magnets:
            from ..spatial.params import cart_magnets  # noqa: PLC0415

            sets[f"{name}_magnets"] = cart_magnets(cart, name, moment)
        else:
            sets[f"{name}_magnets"] = row_magnets(count, pitch, moment, sign, row.axis,
                                                  row.alternate)  # fmt: skip
    model = ArrayPlanarModel(sets["master_magnets"], sets["slave_magnets"], params.mu0)
    return params.with_magnetic_model(model), sets


#: Per-point quantities of a route profile (arrays along the path).
PROFILE_KEYS = ROUTE_PROFILE_KEYS


@dataclass
class SegmentSolution:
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


def concat_segments(parts: list[dict[str, Array]]) -> dict[str, Array]:
    """Profiles of consecutive stretches ``(n, P_i)`` joined along the path axis."""
    return {k: np.concatenate([p[k] for p in parts], axis=1) for k in parts[0]}


def _resolved_points(seg, resolution: float) -> int:
    if seg.points is not None:
        return seg.points
    if isinstance(seg, FloorSegment) or (
        isinstance(seg, StraightSegment)
        and seg.theta_deg is not None
        and (seg.headings_deg is None or seg.heading_deg is not None)
    ):
        return 2
    return max(3, int(round(DEFAULT_POINTS[seg.kind] * resolution)))


def _constant(shape: tuple[int, int], eq, length: Array, name: str) -> SegmentSolution:
    """A segment with the same conditions all along: solved once, repeated at its ends."""
    n, p = shape
    arrays = _from_eq(eq, (n, 1))
    arrays = {k: np.repeat(v, p, axis=1) for k, v in arrays.items()}
    flags = np.repeat(np.broadcast_to(eq.failures, (n, 1)), p, axis=1)
    return SegmentSolution(arrays, flags, length, name, np.ones((1, p), bool))


def solve_segment(seg, ctx: DesignBatch, u: Array) -> SegmentSolution:
    """Solve one segment at normalised positions ``u`` (shape ``(1, P)`` or ``(n, P)``) with
    the batched core (the three-dimensional one at a heading), arrays ``(n, P)``. The core
    decides every condition, impossible geometry included (a ramp is as long as its segment:
    beyond it the sheet is flat again)."""
    return _solve_core(seg, ctx, u)


def ramp_segment_length(seg: RampSegment, ctx: DesignBatch) -> Array:
    """A ramp segment's travel, ``(t_end - t) / tan(gamma)`` (:func:`upsidedown.analysis.
    ramp_length_m`), m, ``(n, 1)``."""
    gamma = ctx.ramp_angle if seg.angle_deg is None else np.radians(float(seg.angle_deg))
    thin, thick = ctx.sheet(seg.thickness_m), ctx.gap(seg.end_thickness_m)
    return np.maximum(ramp_length_m(thin, thick, gamma), 0.0)


def ramp_segment_flags(seg: RampSegment, ctx: DesignBatch):
    """``flags_at(L)``: the Failure flags of a ramp segment at travels ``L`` (m, 1-D), for
    :func:`upsidedown.analysis.ramp_first_failure` (one design)."""

    def flags_at(travel) -> np.ndarray:
        travel = np.atleast_1d(np.asarray(travel, dtype=float))[None, :]
        return _ramp(seg, ctx, travel).flags[0]

    return flags_at


def _ramp(seg: RampSegment, ctx: DesignBatch, travel: Array) -> SegmentSolution:
    """A ramp segment at travels ``travel`` (m, ``(1, P)`` or ``(n, P)``) from its start."""
    p, n = ctx.params, ctx.n
    shape = (n, travel.shape[-1])
    gamma = ctx.ramp_angle if seg.angle_deg is None else np.radians(float(seg.angle_deg))
    thin = ctx.sheet(seg.thickness_m)
    thick = ctx.gap(seg.end_thickness_m)
    theta = math.radians(seg.theta_deg)
    length = ramp_segment_length(seg, ctx)  # beyond it the sheet is flat again
    if seg.direction == "up":
        eq = solve_flat(p, thin, theta, travel, gamma, length)
        gap = thin + travel * np.tan(gamma)
    else:
        eq = solve_flat(p, thick, theta, travel, -gamma, length)
        gap = thick - travel * np.tan(gamma)
    out = SegmentSolution(
        _from_eq(eq, shape), np.broadcast_to(eq.failures, shape), length,
        "L_m", np.ones((1, shape[1]), bool),
    )  # fmt: skip
    out.arrays["parameter"] = np.broadcast_to(travel, shape).copy()
    out.arrays["thickness_m"] = np.broadcast_to(gap, shape).copy()
    return out


def _solve_core(seg, ctx: DesignBatch, u: Array) -> SegmentSolution:
    """The segment's configurations from the batched core, arrays ``(n, P)``."""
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
    if isinstance(seg, StraightSegment) and seg.headings_deg is not None:
        return _solve_heading_segment(seg, ctx, u)
    if isinstance(seg, StraightSegment):
        a, b = (math.radians(x) for x in seg.thetas_deg)
        length = np.full((n, 1), seg.length_m)
        t = ctx.sheet(seg.thickness_m)
        if a == b:
            out = _constant(shape, solve_flat(p, t, a), length, "theta_deg")
        else:
            theta = a + (b - a) * u
            eq = solve_flat(p, t, theta)
            out = SegmentSolution(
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
        out = SegmentSolution(
            _from_eq(eq, shape), flags, rho * abs(b - a), "theta_deg", np.ones((1, shape[1]), bool)
        )
        out.arrays["parameter"] = np.broadcast_to(np.degrees(theta), shape).copy()
        out.arrays["thickness_m"] = np.broadcast_to(t, shape).copy()
        return out
    if isinstance(seg, RampSegment):
        return _ramp(seg, ctx, ramp_segment_length(seg, ctx) * u)
    if isinstance(seg, ParkSegment):
        gap = ctx.gap(seg.thickness_m)
        theta = math.radians(seg.theta_deg)
        if seg.distance_m is None:
            # as the parking analysis: PARK_SEARCH_DISTANCES magnet distances at the gap
            length = PARK_SEARCH_DISTANCES * (p.master.height + gap + p.slave.height)
        else:
            length = np.asarray(seg.distance_m, dtype=float)
        # the slave pulled along at the parking gap, before the bumper / after engaging
        ride = solve_flat(p, gap, theta)
        ride_arrays = _from_eq(ride, (n, 1))
        # Section 3.4 in the slot: conditions (ii) and (i), as the parking analysis states them
        ride_flags = approach_failures(np.broadcast_to(ride.failures, (n, 1)))
        if seg.action == "park":
            offset = length * u  # master ahead of the parked slave
            eq = solve_parked(p, gap, theta, offset)
            drive = drive_away_failures(np.broadcast_to(eq.failures, shape))
            arrays = concat_segments([ride_arrays, _from_eq(eq, shape, bumper=True)])
            flags = np.concatenate([ride_flags, drive], axis=1)
            param = np.concatenate([np.zeros((n, 1)), np.broadcast_to(offset, shape)], axis=1)
            checked = np.zeros((1, shape[1] + 1), bool)
            checked[0, 0] = True
        else:
            offset = length * (1.0 - u)  # parked slave this far ahead of the master
            eq = solve_parked(p, gap, theta, -offset)
            arrays = concat_segments([_from_eq(eq, shape, bumper=True), ride_arrays])
            flags = np.concatenate([np.broadcast_to(eq.failures, shape), ride_flags], axis=1)
            param = np.concatenate([np.broadcast_to(offset, shape), np.zeros((n, 1))], axis=1)
            checked = np.zeros((1, shape[1] + 1), bool)
            checked[0, -1] = True
        out = SegmentSolution(arrays, flags, np.broadcast_to(length, (n, 1)), "offset_m", checked)
        out.arrays["parameter"] = param
        out.arrays["thickness_m"] = np.broadcast_to(gap, param.shape).copy()
        return out
    raise TypeError(f"unknown segment {seg!r}")  # pragma: no cover


def _solve_heading_segment(seg: StraightSegment, ctx: DesignBatch, u: Array) -> SegmentSolution:
    """A straight segment at a heading, or a turn on the sheet, by the three-dimensional model
    (:func:`upsidedown.spatial.solve_heading`; point dipoles)."""
    from ..spatial import solve_heading  # noqa: PLC0415

    if ctx.magnet_model != "dipole":
        raise ValueError(
            "a segment with a heading is solved by the three-dimensional model, which uses "
            "point dipoles (magnet model 'dipole')"
        )
    n = ctx.n
    shape = (n, u.shape[-1])
    (ta, tb), (ha, hb) = seg.thetas_deg, seg.headings_deg
    theta = math.radians(ta) + math.radians(tb - ta) * u
    heading = math.radians(ha) + math.radians(hb - ha) * u
    t = ctx.sheet(seg.thickness_m)
    length = np.full((n, 1), seg.length_m)
    eq = solve_heading(ctx.spatial_params(), t, theta, heading)
    out = SegmentSolution(
        _from_eq(eq, shape), np.broadcast_to(eq.failures, shape).copy(), length,
        "heading_deg", np.ones((1, shape[1]), bool),
    )  # fmt: skip
    out.arrays["parameter"] = np.broadcast_to(np.degrees(heading), shape).copy()
    out.arrays["thickness_m"] = np.broadcast_to(t, shape).copy()
    return out


def segment_positions(points: int) -> Array:
    """``points`` normalised positions ``u`` from the start (0) to the end (1) of a segment,
    shape ``(1, points)``."""
    return np.linspace(0.0, 1.0, points)[None, :]


def path_positions(seg, u: Array) -> Array:
    """Normalised path position of each output point (park adds its ride-along point)."""
    if isinstance(seg, ParkSegment):
        if seg.action == "park":
            return np.concatenate([np.zeros((u.shape[0], 1)), u], axis=1)
        return np.concatenate([u, np.ones((u.shape[0], 1))], axis=1)
    return u


def solve_route(route: Route, ctx: DesignBatch, resolution: float):
    """Every segment of ``route`` for the design batch ``ctx``, sampled at ``resolution`` times
    the default points per segment: a list of ``(segment, u, SegmentSolution)``."""
    out = []
    designs = f", {ctx.n:,} designs" if ctx.n > 1 else ""
    with task(f"route {route.name}: segments{designs}", total=len(route.segment)) as advance:
        for seg in route.segment:
            u = segment_positions(_resolved_points(seg, resolution))
            res = solve_segment(seg, ctx, u)
            res.length = np.broadcast_to(res.length, (ctx.n, 1))
            out.append((seg, u, res))
            advance()
    return out


def refine_failure(seg, ctx: DesignBatch, u_ok: float, u_bad: float, iterations: int = 30) -> float:
    """The first failing position ``u`` of ``seg`` between a working ``u_ok`` and a failing
    ``u_bad`` (normalised positions), bisected ``iterations`` times (one design)."""
    k = 1 if (isinstance(seg, ParkSegment) and seg.action == "park") else 0

    def flags_at(u: float) -> int:
        return int(solve_segment(seg, ctx, np.array([[u]])).flags[0, k])

    return bisect_first_failure(flags_at, u_ok, u_bad, 0, 0.0, iterations).value
