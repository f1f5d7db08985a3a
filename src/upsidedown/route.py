"""Whole routes: a track as a sequence of segments, evaluated with the batched core.

A route file (TOML) lists the segments the master drives, in order (``[[segment]]`` tables of
kind ``floor``, ``straight``, ``bend``, ``ramp`` or ``park``; :mod:`upsidedown.route_file`
describes them). Every segment is sampled along its length and solved as one batched call of
:mod:`upsidedown.statics`, with design batches (an optimiser's population, Monte Carlo samples)
as a leading axis, with point dipoles or finite magnets (``magnet_model``). The result is the
profile along the path (the path coordinate is metres of master travel), a verdict per segment
and the first failure (where, which operating condition), or per-design reductions of a batch.

The code lives in four modules, each readable in one sitting; this one keeps the public API:

* :mod:`upsidedown.route_file`: the route-file schema, its validation and loading, and the
  design-dependent checks (bend direction and fit, ramp ends);
* :mod:`upsidedown.route_solve`: the design variables, a design batch resolved, one segment
  solved by the core (with the magnets-touching check);
* :mod:`upsidedown.route_eval`: one design along the route (profile, verdicts, the refined first
  failure) and per-design reductions of a batch; the departures from the paper are listed there;
* :mod:`upsidedown.route_plot`: the margin plot, the profile CSV and the report section.
"""

from __future__ import annotations

from .route_eval import (
    SLACK_KEYS,
    BatchResult,
    FailurePoint,
    RouteResult,
    SegmentSummary,
    evaluate_batch,
    evaluate_route,
)
from .route_file import (
    BUILTIN_ROUTE,
    BendSegment,
    FloorSegment,
    ParkSegment,
    RampSegment,
    Route,
    RouteError,
    Segment,
    StraightSegment,
    builtin_route,
    check_route,
    load_route,
    route_from_dict,
)
from .route_plot import plot_route, route_report_section, write_profile_csv
from .route_solve import (
    DEFAULT_POINTS,
    DESIGN_VARIABLES,
    PROFILE_KEYS,
    DesignVariable,
    nominal_value,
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
    "DEFAULT_POINTS",
    "Segment",
    "plot_route",
    "write_profile_csv",
    "route_report_section",
]
