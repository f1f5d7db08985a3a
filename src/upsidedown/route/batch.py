"""A route evaluated for a batch of designs (an optimiser's population, Monte Carlo samples):
per-design reductions, vectorised (docs/model.md, "Routes").
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..analysis import MagnetModelName
from ..conditions import Failure, ranked_margin
from ..design import Robot
from ..progress import task
from .schema import Route, check_route
from .solve import DesignBatch, concat_segments, design_batch, solve_route

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = ["BatchResult", "SLACK_KEYS", "evaluate_batch"]

Array = NDArray[np.float64]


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
        """The number of designs in the batch."""
        return self.ok.shape[0]

    @classmethod
    def concatenate(cls, parts: list[BatchResult]) -> BatchResult:
        """The batches ``parts`` of one route, in order, as one (designs along the first axis)."""
        if len(parts) == 1:
            return parts[0]
        joined: dict[str, object] = {}
        for name in (f.name for f in fields(cls)):
            if name == "point_segment":  # the route's, the same in every part
                joined[name] = parts[0].point_segment
            elif name == "slack":
                joined[name] = {
                    k: np.concatenate([p.slack[k] for p in parts]) for k in parts[0].slack
                }
            else:
                joined[name] = np.concatenate([getattr(p, name) for p in parts])
        return cls(**joined)


#: Condition slacks reported by :func:`evaluate_batch` (all > 0 in a working design).
SLACK_KEYS = (
    "traction_margin",
    "master_wheel_normal",
    "master_skid_normal",
    "slave_wheel_normal",
    "slave_skid_normal",
    "motor_torque",
)


def _reduce(route: Route, ctx: DesignBatch, resolution: float) -> BatchResult:
    solved = solve_route(route, ctx, resolution)
    arrays = concat_segments([res.arrays for _, _, res in solved])
    flags = np.concatenate([np.broadcast_to(res.flags, (ctx.n, res.flags.shape[1]))
                            for _, _, res in solved], axis=1)  # fmt: skip
    checked = np.concatenate([res.slave_checked for _, _, res in solved], axis=1)
    seg_of = np.concatenate(
        [np.full(res.flags.shape[1], i) for i, (_, _, res) in enumerate(solved)]
    )
    margin = arrays["traction_margin"]
    safe = ranked_margin(margin)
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
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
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
    magnet_model : {"dipole", "finite"}
        Point dipoles or finite magnets (the same table for every design: moments may vary,
        magnet dimensions are the design's).
    table_spec : TableSpec, optional
        The finite magnets' force-table grid (default: the full grid).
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
    starts = range(0, n, chunk)
    with task(f"route {route.name}: {n:,} designs", total=n) as advance:
        for lo in starts:
            hi = min(n, lo + chunk)
            part = {k: v[lo:hi] for k, v in arrays.items()}
            ctx = design_batch(robot, part, hi - lo, magnet_model, table_spec)
            parts.append(_reduce(route, ctx, resolution))
            advance(hi - lo)
    return BatchResult.concatenate(parts)
