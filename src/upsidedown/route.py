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

# The code lives in four modules, each readable in one sitting; this module keeps the public API:
#   route_file   the route-file schema, its validation and loading; design-dependent checks
#   route_solve  design variables, a design batch resolved, one segment solved by the core
#   route_eval   one design along the route (profile, verdicts) and per-design batch reductions
#   route_plot   the margin plot, the profile CSV and the report section (the edge)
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
