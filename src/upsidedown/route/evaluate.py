"""A route evaluated for one design: its profile, the verdict of every segment, the first failure.

Departures and choices (docs/model.md, "Routes"):

* The ramp ends where the gap under the master reaches the end thickness,
  ``L = (t_end - t) / tan(gamma)`` (:func:`upsidedown.analysis.ramp_length_m`, as the ramp
  phase); the paper's dashed curve of Fig. 14b uses ``sin``, 1/cos(gamma) longer. A ramp's first
  failure is the ramp phase's root-found one (:func:`upsidedown.analysis.ramp_first_failure`).
* The slot's conditions are the parking analysis's (:func:`upsidedown.analysis.approach_failures`,
  :func:`upsidedown.analysis.drive_away_failures`).
* The quasistatic model drives forwards only; coming back means the master turned round.
* Junctions between segments are not modelled: each configuration lies on one surface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..analysis import APPROACH_LABEL, MagnetModelName, ramp_first_failure
from ..conditions import NamedFailures, failure_names, ranked_margin
from ..design import Robot
from .schema import ParkSegment, RampSegment, Route, check_route
from .solve import (
    PROFILE_KEYS,
    design_batch,
    path_positions,
    ramp_segment_flags,
    refine_failure,
    solve_route,
    solve_segment,
)

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

#: Where the slave is at a point of a route: riding with the master, parked in the slot, or
#: nowhere (the master alone on the floor).
SLAVE_STATES = ("with the master", "parked", "none")

__all__ = [
    "SLAVE_STATES",
    "FailurePoint",
    "SegmentSummary",
    "RouteResult",
    "evaluate_route",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class FailurePoint(NamedFailures):
    """Where a route first fails, and why (in words)."""

    segment: int
    segment_name: str
    kind: str
    s_m: float
    position: str
    flags: int
    parameter: float | None = None  # theta (deg), ramp travel L (m) or slot offset (m)
    parameter_name: str = "none"  # theta_deg, heading_deg, L_m, offset_m or none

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
    if parameter_name == "heading_deg":
        return f"heading = {value:+.1f} deg"
    if parameter_name == "L_m":
        return f"ramp travel L = {value * 1e3:.1f} mm"
    if parameter_name == "offset_m":
        if action == "park" and first:
            return APPROACH_LABEL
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
    magnet_model: str = "dipole"
    #: per point, where the slave is (:data:`SLAVE_STATES`): with the master, parked in the
    #: slot (its contact forces no condition, :data:`~upsidedown.analysis.PARKED_CONTACT_NOTE`)
    #: or none (the master alone: the slave's quantities and the bumper force are undefined)
    slave_state: NDArray[np.str_] = field(default_factory=lambda: np.array([], dtype=str))

    def point_label(self, j: int) -> str:
        """Path point ``j`` in words: its segment and position."""
        i = int(self.segment_index[j])
        return f"segment {i} ({self.route.label(i)}), {self.labels[j]}"

    def interval_label(self, j: int) -> str:
        """Where a failure first seen at path point ``j`` begins, in words: between the
        previous point of its segment and ``j`` (the sampling's resolution), or at ``j`` when
        it is the segment's first point."""
        i = int(self.segment_index[j])
        if j == 0 or int(self.segment_index[j - 1]) != i:
            return self.point_label(j)
        return (
            f"segment {i} ({self.route.label(i)}), between the samples at "
            f"{self.labels[j - 1]} and {self.labels[j]}"
        )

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
            "magnet_model": self.magnet_model,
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
            out["profile"]["slave"] = [str(v) for v in self.slave_state]
            out["profile"]["failures"] = [failure_names(f) for f in self.failures]
        return out


def evaluate_route(
    route: Route,
    robot: Robot,
    resolution: float = 1.0,
    refine: bool = True,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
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
    magnet_model : {"dipole", "finite"}
        Point dipoles (the paper's) or finite magnets (:mod:`upsidedown.magnetics.finite`).
    table_spec : TableSpec, optional
        The finite magnets' force-table grid (default: the full grid).
    **values : float
        Design values to use instead of ``robot``'s (:data:`DESIGN_VARIABLES`, SI, radians).
    """
    check_route(route, robot)
    ctx = design_batch(robot, values, 1, magnet_model, table_spec)
    solved = solve_route(route, ctx, resolution)
    start = 0.0
    parts, seg_idx, flags_all, summaries, labels, states = [], [], [], [], [], []
    first: FailurePoint | None = None
    for i, (seg, u, res) in enumerate(solved):
        length = float(res.length[0, 0])
        pu = path_positions(seg, u)[0]
        s = start + length * pu
        arrays = {k: v[0] for k, v in res.arrays.items()}
        arrays["s_m"] = s
        # where the slave is: with the master (its contacts are conditions), parked in the slot
        # (held by it: its contact forces are no condition) or nowhere (the master alone)
        on = np.broadcast_to(res.slave_checked[0], s.shape)
        parked = ~on & isinstance(seg, ParkSegment)
        states.append(np.where(on, SLAVE_STATES[0], np.where(parked, SLAVE_STATES[1],
                                                              SLAVE_STATES[2])))  # fmt: skip
        flags = res.flags[0]
        name = route.label(i)
        action = getattr(seg, "action", "")
        npts = len(s)

        def label(j: int, value=None, arrays=arrays, res=res, seg=seg, npts=npts) -> str:
            action = getattr(seg, "action", "")
            v = arrays["parameter"][j] if value is None else value
            edge = (j == 0) if action == "park" else (j == npts - 1)
            return _describe(res.parameter_name, float(v), seg.kind, edge, action)

        margin = ranked_margin(arrays["traction_margin"])
        k = int(np.argmin(margin))
        bad = np.nonzero(flags)[0]
        seg_first = None
        ramp_first = None
        if refine and isinstance(seg, RampSegment):  # root-found, as the ramp phase
            ramp_first = ramp_first_failure(ramp_segment_flags(seg, ctx), length)
        if ramp_first is not None:
            seg_first = FailurePoint(
                i, name, seg.kind, start + ramp_first.value, label(0, ramp_first.value),
                ramp_first.flags, ramp_first.value, res.parameter_name,
            )  # fmt: skip
        elif bad.size:
            j = int(bad[0])
            s_fail, position, fl = float(s[j]), label(j), int(flags[j])
            value = float(arrays["parameter"][j])
            is_ride = isinstance(seg, ParkSegment) and (
                (action == "park" and j == 0) or (action == "engage" and j == npts - 1)
            )
            j_ok = j - 1
            if refine and not is_ride and j_ok >= (1 if action == "park" else 0):
                uo, ub = float(pu[j_ok]), float(pu[j])
                ub = refine_failure(seg, ctx, uo, ub)
                res1 = solve_segment(seg, ctx, np.array([[ub]]))
                k1 = 1 if action == "park" else 0
                value = float(res1.arrays["parameter"][0, k1])
                s_fail = start + length * ub
                position = label(j, value)
                fl = int(res1.flags[0, k1]) or fl
            value = value if math.isfinite(value) else None
            seg_first = FailurePoint(
                i, name, seg.kind, s_fail, position, fl, value, res.parameter_name
            )
        if seg_first is not None and first is None:
            first = seg_first
        worst = float(margin[k])
        summaries.append(
            SegmentSummary(
                index=i,
                name=name,
                kind=seg.kind,
                start_m=start,
                end_m=start + length,
                works=seg_first is None and bad.size == 0,
                worst_margin=worst if math.isfinite(worst) else None,
                weakest=label(k),
                weakest_s_m=float(s[k]) if math.isfinite(worst) else None,
                flags=int(np.bitwise_or.reduce(flags))
                | (0 if seg_first is None else seg_first.flags),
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
        magnet_model=magnet_model,
        slave_state=np.concatenate(states),
    )
