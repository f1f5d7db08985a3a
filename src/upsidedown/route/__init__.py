"""Whole routes: a track as a sequence of segments, evaluated with the batched core.

A route file (TOML) lists the segments the master drives, in order (``[[segment]]`` tables of
kind ``floor``, ``straight``, ``bend``, ``ramp`` or ``park``; :mod:`.schema` describes them).
Every segment is sampled along its length and solved as one batched call of
:mod:`upsidedown.statics`, with design batches (an optimiser's population, Monte Carlo samples)
as a leading axis, with point dipoles or finite magnets (``magnet_model``). The result is the
profile along the path (the path coordinate is metres of master travel), a verdict per segment
and the first failure (where, which operating condition), or per-design reductions of a batch.

Modules, each readable in one sitting; the package keeps the public API:

* :mod:`.schema`: the route-file schema, its validation and loading, and the design-dependent
  checks (bend direction and fit, ramp ends);
* :mod:`.solve`: a design batch resolved, one segment solved by the core (with the
  magnets-touching check), every segment of a route;
* :mod:`.evaluate`: one design along the route (profile, verdicts, the refined first failure);
  the departures from the paper are listed there;
* :mod:`.batch`: a batch of designs along the route, reduced per design (the design search's
  and the Monte Carlo's);
* :mod:`.plot`: the margin plot, the profile CSV and the report section.
"""

from __future__ import annotations

from .batch import SLACK_KEYS, BatchResult, evaluate_batch
from .evaluate import FailurePoint, RouteResult, SegmentSummary, evaluate_route
from .plot import plot_route, route_report_section, write_profile_csv
from .schema import (
    BUILTIN_ROUTE,
    BUILTIN_ROUTES,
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
from .solve import (
    DEFAULT_POINTS,
    DESIGN_VARIABLES,
    PROFILE_KEYS,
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
    "BUILTIN_ROUTES",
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
