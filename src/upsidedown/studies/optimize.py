"""Design search: the design that maximises the worst traction margin along a route.

The search is :func:`scipy.optimize.differential_evolution` over box ranges of
:data:`upsidedown.quantities.DESIGN_VARIABLES`, with ``vectorized=True``: a whole population is one
call of the batched route evaluator (:func:`upsidedown.route.evaluate_batch`).

Objective (minimised), per design:

* every operating condition holds along the route and every user limit is met:
  ``-min T_mu`` over the route, in ``[-1, 0)``;
* otherwise ``1 + violation``, where ``violation`` sums how far each condition is from holding
  (normalised slacks: traction margin, normal forces over the cart's weight, ``1 - torque /
  limit``, relative excess over a limit) plus the fraction of the route where the slave has no
  equilibrium. Any infeasible design thus scores worse than any feasible one, and the penalty
  still slopes towards feasibility, so the search can find its way in.

A best score above 0 means that no sampled design satisfies every condition: the result is
reported as infeasible with the closest design, never as an optimum. The winner is re-checked
at full route resolution, and each varied parameter's feasible window around it is found by a
1-D scan (others held at the optimum) refined by bisection, also at full route resolution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np
from scipy.optimize import differential_evolution

from ..analysis import MagnetModelName
from ..conditions import failure_names
from ..design import Robot, row_spacing_m
from ..progress import task
from ..quantities import DESIGN_VARIABLES, check_seed, nominal_value
from ..route import (
    SLACK_KEYS,
    BatchResult,
    Route,
    RouteResult,
    evaluate_batch,
    evaluate_route,
)
from ..statics.compiled import prepare as prepare_compiled
from .windows import Window, binding_reasons, feasible_windows, format_value

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "Limit",
    "DERIVED_LIMITS",
    "Window",
    "DesignSearch",
    "search_design",
    "apply_values",
    "score_batch",
]

#: Limits on derived quantities (besides the design variables themselves), SI.
DERIVED_LIMITS = {
    "total_mass": "master mass + slave mass, kg",
    "motor_torque": "largest torque the motor gives at the wheel, N·m (sets the design's limit)",
}


@dataclass(frozen=True)
class Limit:
    """A user limit ``name op value`` (SI; angles in radians): ``master_mass <= 0.5``."""

    name: str
    op: Literal["<=", ">=", "="]
    value: float

    def __post_init__(self) -> None:
        if self.name not in DESIGN_VARIABLES and self.name not in DERIVED_LIMITS:
            raise ValueError(f"unknown limit {self.name!r}")
        if self.name == "motor_torque" and self.op != "=":
            raise ValueError("motor_torque is set with '=' (the motor's torque at the wheel)")

    def text(self) -> str:
        return f"{self.name} {self.op} {self.value:g}"


@dataclass(frozen=True)
class DesignSearch:
    """Result of :func:`search_design`. Values are SI (angles in radians)."""

    feasible: bool
    values: dict[str, float]
    margin: float | None  # worst traction margin over the route at ``values``
    score: float
    prototype_margin: float | None
    prototype_ok: bool
    route_result: RouteResult
    binding: list[str]
    windows: list[Window]
    ranges: dict[str, tuple[float, float]]
    limits: list[Limit]
    evaluations: int
    generations: int
    message: str
    robot: Robot | None = None
    closest_failures: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {
            "feasible": self.feasible,
            "message": self.message,
            "values": self.values,
            "margin": self.margin,
            "score": self.score,
            "prototype_margin": self.prototype_margin,
            "prototype_ok": self.prototype_ok,
            "magnet_model": self.route_result.magnet_model,
            "binding": self.binding,
            "windows": [w.to_dict() for w in self.windows],
            "ranges": {k: list(v) for k, v in self.ranges.items()},
            "limits": [lim.text() for lim in self.limits],
            "evaluations": self.evaluations,
            "generations": self.generations,
            "closest_failures": self.closest_failures,
            "route": self.route_result.to_dict(),
        }


def apply_values(robot: Robot, values: dict[str, float]) -> Robot:
    """A copy of ``robot`` with design-variable values (SI, radians); validated."""
    changes: dict[str, object] = {}
    for name, value in values.items():
        for path in DESIGN_VARIABLES[name].paths:
            if DESIGN_VARIABLES[name].integer:
                changes[path] = int(round(value))
            else:
                changes[path] = math.degrees(value) if path.endswith("_deg") else float(value)
    return robot.replace(**changes)


def _derived_violation(limits: list[Limit], values: dict[str, np.ndarray], robot: Robot, n: int):
    """Relative excess over the derived limits (0 where met), shape (n,)."""
    out = np.zeros(n)
    for lim in limits:
        if lim.name != "total_mass":
            continue
        m_r = values.get("master_mass", nominal_value(robot, "master_mass"))
        m_f = values.get("slave_mass", nominal_value(robot, "slave_mass"))
        total = np.broadcast_to(np.asarray(m_r) + np.asarray(m_f), (n,))
        excess = (total - lim.value) if lim.op == "<=" else (lim.value - total)
        if lim.op == "=":
            excess = np.abs(total - lim.value) - 1e-9
        out += np.maximum(excess, 0.0) / max(abs(lim.value), 1e-12)
    return out


def score_batch(batch: BatchResult, derived: np.ndarray | None = None) -> np.ndarray:
    """The search objective of every design in ``batch`` (see the module docstring)."""
    derived = np.zeros(batch.n) if derived is None else derived
    violation = np.zeros(batch.n)
    for key in SLACK_KEYS:
        s = batch.slack[key]
        violation += np.where(np.isfinite(s), np.maximum(-s, 0.0), 0.0)
    violation += batch.lost + derived
    # failures without a continuous slack (e.g. the solver did not converge)
    violation += np.where(~batch.ok & (violation == 0), 0.1, 0.0)
    feasible = batch.ok & (derived == 0)
    margin = np.where(np.isfinite(batch.worst_margin), batch.worst_margin, -1.0)
    return np.where(feasible, -margin, 1.0 + violation)


def _bounds(
    robot: Robot, ranges: dict[str, tuple[float, float]], limits: list[Limit]
) -> tuple[dict[str, tuple[float, float]], list[str]]:
    """Ranges narrowed by the limits on varied variables; reasons it is empty, if so."""
    out = dict(ranges)
    problems = []
    for lim in limits:
        if lim.name in DERIVED_LIMITS:
            continue
        if lim.name in out:
            lo, hi = out[lim.name]
            if lim.op == "<=":
                hi = min(hi, lim.value)
            elif lim.op == ">=":
                lo = max(lo, lim.value)
            else:
                lo = hi = lim.value
            if lo > hi:
                problems.append(f"the limit {lim.text()} excludes the whole range of {lim.name}")
            out[lim.name] = (lo, hi)
        else:
            v = nominal_value(robot, lim.name)
            ok = {"<=": v <= lim.value, ">=": v >= lim.value, "=": math.isclose(v, lim.value)}
            if not ok[lim.op]:
                problems.append(f"the design's fixed {lim.name} = {v:g} violates {lim.text()}")
    return out, problems


def _row_overlap(robot: Robot, values: dict[str, np.ndarray], n: int) -> np.ndarray:
    """How far the candidates' magnet rows overlap, relative to the magnet's size along the
    row (:func:`upsidedown.design.row_spacing_m`; 0 where they do not): a design the search
    must not return, as a design file with it is refused."""
    out = np.zeros(n)
    for name in ("master", "slave"):
        cart = getattr(robot, name)
        if cart.magnets is not None:
            continue
        row = cart.magnet_row
        count = np.broadcast_to(values.get(f"{name}_magnet_count", row.count), (n,))
        pitch = np.broadcast_to(values.get(f"{name}_magnet_pitch", row.pitch_m), (n,))
        size = row_spacing_m(cart.magnet, row.axis)
        if size > 0:  # relative, as the derived limits' excess
            out += np.where(count > 1, np.maximum(size - pitch, 0.0) / size, 0.0)
    return out


def _start_inside(x0: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The search's first point: the design's values ``x0`` pulled into ``[lo, hi]``, and in
    from an end where the range's rounded width puts the end itself outside it (SciPy checks
    ``(x - (lo + hi) / 2) / (hi - lo) + 1/2`` in ``[0, 1]``: 0.3:0.4 gives 1 + 2e-16 at 0.4)."""
    x = np.clip(x0, lo, hi)
    middle, width = 0.5 * (lo + hi), np.abs(hi - lo)
    for _ in range(8):  # a step or two of one ulp each is enough
        scaled = (x - middle) / width + 0.5
        if np.all((scaled >= 0) & (scaled <= 1)):
            break
        x = np.where(scaled > 1, np.nextafter(x, lo), np.where(scaled < 0, np.nextafter(x, hi), x))
    return x


def _limited_robot(robot: Robot, limits: list[Limit]) -> Robot:
    for lim in limits:
        if lim.name == "motor_torque":
            robot = robot.model_copy(update={"motor_torque_limit_Nm": float(lim.value)})
    return robot


def search_design(
    route: Route,
    robot: Robot,
    ranges: dict[str, tuple[float, float]],
    limits: list[Limit] | tuple = (),
    seed: int | None = None,
    popsize: int = 12,
    maxiter: int = 60,
    resolution: float = 0.5,
    tol: float = 1e-4,
    window_points: int = 41,
    windows: bool = True,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
) -> DesignSearch:
    """Find the design maximising the worst traction margin over ``route``.

    Parameters
    ----------
    route, robot
        The route and the base design (values not varied stay the design's).
    ranges : dict name -> (low, high)
        Search box of :data:`~upsidedown.quantities.DESIGN_VARIABLES` (SI, angles in radians).
    limits : list of Limit
        User limits: bounds on variables (narrow the box or check a fixed value),
        ``total_mass``, ``motor_torque`` (N·m at the wheel; replaces the design's).
    seed : int
        Seed of the search (reproducible runs).
    popsize, maxiter, tol
        Differential-evolution settings (population = ``popsize * len(ranges)``).
    resolution : float
        Route sampling during the search (the winner is re-checked at 1).
    window_points : int
        Points of each 1-D feasibility scan.
    windows : bool
        Compute the feasible windows (1-D scans) around the optimum, at full route resolution
        (a window found at the search's coarser sampling could include a short failure).
    magnet_model : {"dipole", "finite"}
        Point dipoles or finite magnets (:mod:`upsidedown.magnetics.finite`).
    table_spec : TableSpec, optional
        The finite magnets' force-table grid (default: the full grid).
    """
    limits = list(limits)
    if not ranges:
        raise ValueError("give at least one parameter to vary")
    check_seed(seed)
    prepare_compiled()  # hundreds of small batches: the compiled search pays for its import
    for name, (lo, hi) in ranges.items():
        if name not in DESIGN_VARIABLES:
            raise ValueError(f"unknown design variable {name!r}")
        if not lo < hi:
            raise ValueError(f"{name}: the range must have low < high, got {lo:g}:{hi:g}")
        why = DESIGN_VARIABLES[name].check(lo) or DESIGN_VARIABLES[name].check(hi)
        if why:
            raise ValueError(f"{name}: range {lo:g}:{hi:g} is not physical ({why})")
        for end in (lo, hi):  # the design's own checks (e.g. the carts fit the bend)
            try:
                apply_values(robot, {name: end})
            except ValueError as err:
                first = err.errors()[0]["msg"] if hasattr(err, "errors") else str(err)
                raise ValueError(
                    f"{name} = {DESIGN_VARIABLES[name].show(end)} (end of its range) makes the "
                    "design invalid: " + first.removeprefix("Value error, ")
                ) from err
    robot = _limited_robot(robot, limits)
    bounds, problems = _bounds(robot, ranges, limits)
    names = list(bounds)
    models = {"magnet_model": magnet_model, "table_spec": table_spec}
    proto_route = evaluate_route(route, robot, resolution=1.0, refine=False, **models)
    proto_margin = proto_route.worst_margin

    if problems:
        values = {k: 0.5 * (lo + hi) for k, (lo, hi) in ranges.items()}
        result = evaluate_route(route, robot, **models, **values)
        return DesignSearch(
            feasible=False,
            values=values,
            margin=result.worst_margin,
            score=math.inf,
            prototype_margin=proto_margin,
            prototype_ok=proto_route.ok,
            route_result=result,
            binding=problems,
            windows=[],
            ranges=dict(ranges),
            limits=limits,
            evaluations=0,
            generations=0,
            message="no design in these ranges satisfies every condition: " + "; ".join(problems),
            closest_failures=[],
        )

    fixed = [k for k in names if bounds[k][0] == bounds[k][1]]
    free = [k for k in names if k not in fixed]
    evaluations = 0

    def batch_of(columns: dict[str, np.ndarray], res: float) -> tuple[BatchResult, np.ndarray]:
        nonlocal evaluations
        n = len(next(iter(columns.values())))
        evaluations += n
        batch = evaluate_batch(route, robot, columns, n=n, resolution=res, **models)
        violation = _derived_violation(limits, columns, robot, n)
        return batch, violation + _row_overlap(robot, columns, n)

    def columns_of(x: np.ndarray) -> dict[str, np.ndarray]:
        x = np.atleast_2d(x)
        cols = {k: x[i] for i, k in enumerate(free)}
        for k in fixed:
            cols[k] = np.full(x.shape[1], bounds[k][0])
        return cols

    def objective(x: np.ndarray) -> np.ndarray:
        batch, derived = batch_of(columns_of(x), resolution)
        return score_batch(batch, derived)

    generations = 0
    if free:
        rng = np.random.default_rng(seed)
        x0 = np.array([nominal_value(robot, k) for k in free])
        lo = np.array([bounds[k][0] for k in free])
        hi = np.array([bounds[k][1] for k in free])

        with task(f"design search (at most {maxiter} generations)", total=maxiter) as advance:

            def callback(intermediate_result):
                nonlocal generations
                generations += 1
                advance()

            de = differential_evolution(
                objective,
                bounds=list(zip(lo, hi, strict=True)),
                popsize=popsize,
                maxiter=maxiter,
                tol=tol,
                rng=rng,
                polish=False,
                init="latinhypercube",
                x0=_start_inside(x0, lo, hi),
                vectorized=True,
                updating="deferred",
                callback=callback,
                integrality=[DESIGN_VARIABLES[k].integer for k in free],
            )
        best = {k: float(de.x[i]) for i, k in enumerate(free)}
        coarse_feasible = bool(de.fun < 0)
    else:
        best = {}
        coarse_feasible = False
    best.update({k: bounds[k][0] for k in fixed})
    batch, derived = batch_of({k: np.array([v]) for k, v in best.items()}, 1.0)
    score = float(score_batch(batch, derived)[0])
    result = evaluate_route(route, robot, **models, **best)

    feasible = bool(result.ok and derived[0] == 0)

    try:
        best_robot = apply_values(robot, best)
    except ValueError:
        best_robot = None

    scans = []
    if feasible and windows:
        # at full route resolution, as the optimum's own check: the windows are true
        scans = feasible_windows(best, bounds, free, batch_of, 1.0, window_points)
    binding = binding_reasons(result, batch, best, bounds, free, scans) if feasible else []
    if feasible:
        message = (
            f"optimum: worst traction margin {result.worst_margin:.3f} along the route "
            f"(prototype: " + ("undefined" if proto_margin is None else f"{proto_margin:.3f}") + ")"
        )
        closest: list[str] = []
    else:
        closest = failure_names(int(batch.flags[0]))
        if derived[0] > 0:
            closest.append("user_limit")
        shown = ", ".join(format_value(k, v) for k, v in best.items())
        why = result.verdict() if not result.ok else "it breaks a user limit (total_mass)"
        message = (
            f"no design in these ranges satisfies every condition; closest: {shown}, which {why}"
        )
        if coarse_feasible:  # the search's sampling of the route missed a short failure
            message = (
                f"the best design found ({shown}) passes at the search resolution "
                f"({resolution:g}) but not on the full route: it {why}; search again with a "
                "finer resolution"
            )
    return DesignSearch(
        feasible=feasible,
        values=best,
        margin=result.worst_margin,
        score=score,
        prototype_margin=proto_margin,
        prototype_ok=proto_route.ok,
        route_result=result,
        binding=binding,
        windows=scans,
        ranges={k: tuple(v) for k, v in bounds.items()},
        limits=limits,
        evaluations=evaluations,
        generations=generations,
        message=message,
        robot=best_robot,
        closest_failures=closest,
    )
