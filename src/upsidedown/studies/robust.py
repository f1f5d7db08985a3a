"""Robustness: Monte Carlo over manufacturing tolerances along a whole route.

Each sample perturbs the design (friction coefficients, masses, magnet moments, sheet
thickness, ...) and the route is evaluated for all samples at once by the batched evaluator
(:func:`upsidedown.route.evaluate_batch`: samples are one more array axis, chunked to bound
memory). A sample succeeds when every operating condition holds along the whole route.

Tolerances (``Tolerance``) are absolute (SI; angles in radians) or relative (a fraction of the
nominal value). Groups expand to independent draws for each member:

* ``friction``: the four friction coefficients (master wheel and skid, slave wheel and skid);
* ``mass``: master and slave masses;
* ``magnet_moment``: each cart's magnet moment (master and slave drawn independently);
* ``t``: every segment's sheet thickness (one draw per sample for the whole sheet),
  ``t_park``: every parking gap and ramp end.

Distributions: ``uniform`` on ``nominal +- tol`` (default) or ``normal`` with standard
deviation ``tol``. A tolerance that would draw a non-positive mass, moment or thickness is an
error (named, never clipped in silence); friction coefficients are kept >= 0.
Runs are reproducible for a given seed (draws do not depend on the chunk size).
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np

from ..analysis import MagnetModelName
from ..conditions import Failure, failure_names
from ..design import Robot
from ..quantities import DESIGN_VARIABLES, check_seed, nominal_value
from ..route import (
    FloorSegment,
    ParkSegment,
    RampSegment,
    Route,
    RouteResult,
    evaluate_batch,
    evaluate_route,
)
from ..statics.compiled import prepare as prepare_compiled

if TYPE_CHECKING:
    from ..magnetics.finite import TableSpec

__all__ = [
    "Tolerance",
    "TOLERANCE_GROUPS",
    "RobustResult",
    "monte_carlo",
    "check_tolerances",
]

#: Tolerance names that expand to independent draws of several design variables.
TOLERANCE_GROUPS: dict[str, tuple[str, ...]] = {
    "friction": (
        "master_wheel_friction",
        "master_skid_friction",
        "slave_wheel_friction",
        "slave_skid_friction",
    ),
    "mass": ("master_mass", "slave_mass"),
    "magnet_moment": ("master_moment", "slave_moment"),
}

_SHEET = {"t": ("t_delta", "t_scale"), "t_park": ("t_park_delta", "t_park_scale")}


@dataclass(frozen=True)
class Tolerance:
    """``name`` varies by ``amount``: absolute (SI, radians) or, if ``relative``, a fraction."""

    name: str
    amount: float
    relative: bool = False

    def __post_init__(self) -> None:
        if self.name in DESIGN_VARIABLES and DESIGN_VARIABLES[self.name].integer:
            raise ValueError(f"{self.name} is a count of magnets; it takes no tolerance")
        known = set(DESIGN_VARIABLES) | set(TOLERANCE_GROUPS)
        if self.name not in known:
            raise ValueError(f"unknown tolerance {self.name!r}")
        if not (self.amount >= 0 and math.isfinite(self.amount)):
            raise ValueError(f"tolerance of {self.name} must be >= 0, got {self.amount!r}")

    def members(self) -> tuple[str, ...]:
        return TOLERANCE_GROUPS.get(self.name, (self.name,))

    def text(self) -> str:
        if self.relative:
            return f"{self.name} ±{self.amount:.3g} (relative)"
        return f"{self.name} ±{self.amount:.3g}"


@dataclass(frozen=True)
class RobustResult:
    """Outcome of :func:`monte_carlo`."""

    samples: int
    seed: int | None
    distribution: str
    tolerances: list[Tolerance]
    successes: int
    elapsed_s: float
    resolution: float
    nominal: RouteResult
    first_condition: dict[str, int]  # most fundamental failure at the first failing point
    first_where: dict[str, int]  # "segment i (name): condition" -> count
    any_condition: dict[str, int]  # samples in which the condition fails somewhere
    most_common_point: str | None  # where the first failure met most often begins, in words
    worst_margin_quantiles: dict[str, float | None]
    sensitivity: dict[str, dict[str, float]] = field(default_factory=dict)
    #: what was drawn besides the tolerances (a calibration's parameters), in words
    sampled: list[str] = field(default_factory=list)

    @property
    def probability(self) -> float:
        return self.successes / self.samples

    @property
    def interval95(self) -> tuple[float, float]:
        """Wilson score interval of the success probability (95 %)."""
        n, p, z = self.samples, self.probability, 1.959963984540054
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
        return max(0.0, centre - half), min(1.0, centre + half)

    @property
    def most_common_failure(self) -> str | None:
        if not self.first_condition:
            return None
        return max(self.first_condition.items(), key=lambda kv: kv[1])[0]

    def summary(self) -> str:
        lo, hi = self.interval95
        text = (
            f"success probability {self.probability:.2%} (95% interval {lo:.2%} to {hi:.2%}) "
            f"over {self.samples} samples in {self.elapsed_s:.2f} s"
        )
        if self.sampled:
            text += " (with " + ", ".join(self.sampled) + ")"
        if self.most_common_failure is not None:
            count = self.first_condition[self.most_common_failure]
            text += (
                f"; most common first failure: {self.most_common_failure} "
                f"({count / self.samples:.2%} of samples), most often at "
                f"{self.most_common_point}"
            )
        return text

    def to_dict(self) -> dict:
        lo, hi = self.interval95
        return {
            "samples": self.samples,
            "seed": self.seed,
            "distribution": self.distribution,
            "tolerances": [
                {"name": t.name, "amount": t.amount, "relative": t.relative}
                for t in self.tolerances
            ],
            "successes": self.successes,
            "probability": self.probability,
            "interval95": [lo, hi],
            "elapsed_s": self.elapsed_s,
            "resolution": self.resolution,
            "magnet_model": self.nominal.magnet_model,
            "summary": self.summary(),
            "most_common_failure": self.most_common_failure,
            "most_common_point": self.most_common_point,
            "first_condition": self.first_condition,
            "first_where": self.first_where,
            "any_condition": self.any_condition,
            "worst_margin_quantiles": self.worst_margin_quantiles,
            "sensitivity": self.sensitivity,
            "sampled": list(self.sampled),
            "nominal": {"ok": self.nominal.ok, "verdict": self.nominal.verdict()},
        }


def check_tolerances(tolerances: list[Tolerance]) -> None:
    """Refuse two tolerances on one design variable (a name twice, or a group and a member).

    Raises ``ValueError`` naming the tolerances and the variable they share, e.g.
    ``friction is given two tolerances (friction=10% and friction=5%)``.
    """
    first: dict[str, Tolerance] = {}
    for tol in tolerances:
        for name in tol.members():
            other = first.get(name)
            if other is None:
                first[name] = tol
                continue
            both = f"{_spec(other)} and {_spec(tol)}"
            if other.name == tol.name:
                raise ValueError(f"{tol.name} is given two tolerances ({both}); keep one")
            group = other.name if other.name in TOLERANCE_GROUPS else tol.name
            raise ValueError(
                f"{both} give {name} two tolerances (the group {group} is "
                f"{', '.join(TOLERANCE_GROUPS[group])}); keep one of them"
            )


def _spec(tol: Tolerance) -> str:
    """A tolerance as typed: ``friction=10%``, ``t=0.0002``."""
    if tol.relative:
        return f"{tol.name}={tol.amount * 100:g}%"
    return f"{tol.name}={DESIGN_VARIABLES[tol.members()[0]].show(tol.amount)}"


def _thinnest(route: Route, robot: Robot) -> dict[str, float]:
    """The thinnest sheet and the narrowest parking gap the route uses, m."""
    sheet, gaps = [], []
    for seg in route.segment:
        if isinstance(seg, ParkSegment):
            gaps.append(seg.thickness_m or robot.sheet.park_thickness_m)
            continue
        if isinstance(seg, FloorSegment) and seg.mode == "alone":
            continue
        sheet.append(seg.thickness_m or robot.sheet.thickness_m)
        if isinstance(seg, RampSegment):
            gaps.append(seg.end_thickness_m or robot.sheet.park_thickness_m)
    return {"t": min(sheet, default=math.inf), "t_park": min(gaps, default=math.inf)}


def _draw(
    tolerances: list[Tolerance],
    robot: Robot,
    samples: int,
    rng,
    distribution: str,
    thinnest: dict[str, float],
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Sampled design values, and each member's unit draw (for the sensitivity).

    A draw that makes a mass, a moment, a length or a thickness non-positive is an error
    (the tolerance is too wide for the distribution), never silently clipped; friction
    coefficients are kept >= 0.
    """
    check_tolerances(tolerances)
    values: dict[str, np.ndarray] = {}
    unit: dict[str, np.ndarray] = {}
    for tol in tolerances:
        for name in tol.members():
            if distribution == "uniform":
                u = rng.uniform(-1.0, 1.0, samples)
            else:
                u = rng.standard_normal(samples)
            unit[name] = u
            if name in _SHEET:
                delta, scale = _SHEET[name]
                if tol.relative:
                    values[scale] = 1.0 + tol.amount * u
                    lowest = thinnest[name] * float(np.min(values[scale]))
                else:
                    values[delta] = tol.amount * u
                    lowest = thinnest[name] + float(np.min(values[delta]))
                if lowest <= 0:
                    raise ValueError(
                        f"the tolerance of {name} makes the sheet/gap thickness <= 0 in some "
                        f"samples (thinnest on the route {thinnest[name] * 1e3:g} mm)"
                    )
                continue
            nominal = nominal_value(robot, name)
            v = nominal * (1.0 + tol.amount * u) if tol.relative else nominal + tol.amount * u
            if "friction" in name:
                v = np.maximum(v, 0.0)
            elif name == "ramp_angle":
                if np.any((v <= 0) | (v >= math.pi / 2)):
                    raise ValueError("the tolerance of ramp_angle leaves (0, 90) deg in samples")
            elif nominal > 0 and np.any(v <= 0):
                raise ValueError(f"the tolerance of {name} makes it <= 0 in some samples")
            var = DESIGN_VARIABLES[name]
            if var.high is not None and np.any(v > var.high):
                raise ValueError(
                    f"the tolerance of {tol.name} draws {name} above {var.show(var.high)}, the "
                    f"most a design file accepts ({var.path}), in some samples"
                )
            if var.low is not None and np.any(v < var.low):
                raise ValueError(
                    f"the tolerance of {tol.name} draws {name} below {var.show(var.low)}, the "
                    f"least a design file accepts ({var.path}), in some samples"
                )
            values[name] = v
    return values, unit


def monte_carlo(
    route: Route,
    robot: Robot,
    tolerances: list[Tolerance],
    samples: int = 10_000,
    seed: int | None = None,
    distribution: Literal["uniform", "normal"] = "uniform",
    resolution: float = 0.5,
    chunk: int = 1000,
    magnet_model: MagnetModelName = "dipole",
    table_spec: TableSpec | None = None,
    sampled: Mapping[str, np.ndarray] | None = None,
    sampled_from: str = "",
) -> RobustResult:
    """Probability that ``route`` succeeds under ``tolerances``, and what fails where.

    Parameters
    ----------
    route, robot
    tolerances : list of Tolerance
    samples : int
        Number of Monte Carlo samples.
    seed : int or None
        Seed of the draws (same seed, same answer).
    distribution : "uniform" or "normal"
        Uniform on ``nominal +- tol`` or normal with standard deviation ``tol``.
    resolution : float
        Route sampling (scale of the default points per segment; 1 = every 2 deg on bends).
    chunk : int
        Samples per call of the core (memory bound).
    magnet_model : {"dipole", "finite"}
        Point dipoles or finite magnets (:mod:`upsidedown.magnetics.finite`; moments may
        vary, the magnets' dimensions are the design's).
    table_spec : TableSpec, optional
        The finite magnets' force-table grid (default: the full grid).
    sampled : dict of arrays (samples,), optional
        Design values drawn elsewhere, one per sample (names of
        :func:`~upsidedown.route.evaluate_batch`: e.g. a calibration's parameters drawn from
        their covariance, :func:`upsidedown.calibration.sampling.design_overrides`); a
        tolerance may not vary them too, except the sheet's ``t_delta``/``t_park_delta``,
        which add.
    sampled_from : str - what they are, for the summary (e.g. "polarization drawn from
        calib.json").
    """
    if samples < 1:
        raise ValueError("samples must be >= 1")
    check_seed(seed)
    prepare_compiled()  # a batch per route segment and chunk: the compiled search pays
    if distribution not in ("uniform", "normal"):
        raise ValueError(f"distribution must be 'uniform' or 'normal', got {distribution!r}")
    rng = np.random.default_rng(seed)
    thinnest = _thinnest(route, robot)
    values, unit = _draw(list(tolerances), robot, samples, rng, distribution, thinnest)
    for name, drawn in (sampled or {}).items():
        drawn = np.asarray(drawn, dtype=float)
        if drawn.shape != (samples,):
            raise ValueError(f"sampled {name}: expected {samples} values, got shape {drawn.shape}")
        if name in values and name not in ("t_delta", "t_park_delta"):
            raise ValueError(
                f"{name} is drawn from {sampled_from or 'the samples given'} and has a "
                "tolerance too; keep one"
            )
        values[name] = values.get(name, 0.0) + drawn
        spread = float(np.std(drawn))
        if spread > 0:  # a unit draw for the sensitivity: the standardised value
            unit.setdefault(name, (drawn - float(np.mean(drawn))) / spread)
    models = {"magnet_model": magnet_model, "table_spec": table_spec}
    # the nominal design's first failure is root-found, as ``upsidedown route`` prints it
    nominal = evaluate_route(route, robot, resolution=resolution, **models)
    start = time.perf_counter()
    batch = evaluate_batch(
        route, robot, values, n=samples, resolution=resolution, chunk=chunk, **models
    )  # fmt: skip

    elapsed = time.perf_counter() - start

    first_condition: Counter[str] = Counter()
    first_where: Counter[str] = Counter()
    any_condition: Counter[str] = Counter()
    failing = np.nonzero(~batch.ok)[0]
    # the most fundamental flag at the first failing point (lowest bit)
    flags = batch.first_flags[failing]
    lowest = flags & -flags
    for f, count in zip(*np.unique(lowest, return_counts=True), strict=True):
        first_condition[failure_names(int(f))[0]] += int(count)
    pairs = np.stack([batch.first_segment[failing], lowest], axis=1)
    if pairs.size:
        for (seg, f), count in zip(*np.unique(pairs, axis=0, return_counts=True), strict=True):
            where = f"segment {int(seg)} ({route.label(int(seg))})"
            first_where[f"{where}: {failure_names(int(f))[0]}"] += int(count)
    for flag in Failure:
        count = int(np.count_nonzero(batch.flags & int(flag)))
        if count:
            any_condition[failure_names(int(flag))[0]] += count
    most_point = None
    if failing.size:
        points, counts = np.unique(batch.first_point[failing], return_counts=True)
        j = int(points[np.argmax(counts)])
        most_point = nominal.interval_label(j)  # samples' first failures: grid-limited
    finite = batch.worst_margin[np.isfinite(batch.worst_margin)]
    quantiles = {
        f"p{q:g}": (float(np.percentile(finite, q)) if finite.size else None)
        for q in (1, 5, 50, 95)
    }
    quantiles["undefined_fraction"] = 1.0 - finite.size / samples
    sensitivity = {}
    for name, u in unit.items():
        low, high = u < 0, u > 0
        sensitivity[name] = {
            "success_low": float(batch.ok[low].mean()) if low.any() else math.nan,
            "success_high": float(batch.ok[high].mean()) if high.any() else math.nan,
        }
    return RobustResult(
        samples=samples,
        seed=seed,
        distribution=distribution,
        tolerances=list(tolerances),
        successes=int(np.count_nonzero(batch.ok)),
        elapsed_s=elapsed,
        resolution=resolution,
        nominal=nominal,
        first_condition=dict(first_condition.most_common()),
        first_where=dict(first_where.most_common()),
        any_condition=dict(any_condition.most_common()),
        most_common_point=most_point,
        worst_margin_quantiles=quantiles,
        sensitivity=sensitivity,
        sampled=[sampled_from or f"{', '.join(sampled)} drawn"] if sampled else [],
    )
