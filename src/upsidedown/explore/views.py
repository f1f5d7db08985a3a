"""What the page shows for a state, as JSON-ready data, from the library's own functions.

- :func:`point_view`: the operating point as ``upsidedown point --json`` gives it
  (:func:`upsidedown.analysis.operating_point`, which decides whether the magnets touch), the
  robot drawn there (:mod:`.scene`) and the design table with its assumptions
  (:func:`upsidedown.report.design_rows`); at a heading, as ``upsidedown point --heading``
  gives it (:mod:`.heading_views`);
- :func:`phases_view`: the verdict per phase, as ``upsidedown run`` and ``check`` give it
  (:func:`upsidedown.analysis.flat_phases` and :func:`upsidedown.analysis.bend_phases`);
- :func:`margin_map`: the traction margin over inclination x thickness from the sweep
  engine (:func:`upsidedown.studies.sweep.sweep`), on the point's surface, with its other
  inputs fixed at the point's values (at a heading: the three-dimensional model's map there).

No physics here: these functions choose what to solve and format the results.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..analysis import bend_phases, flat_phases, operating_point
from ..design import Robot
from ..io import to_jsonable
from ..report import design_rows
from .scene import robot_scene
from .state import State

__all__ = [
    "point_view",
    "design_view",
    "phases_view",
    "margin_map",
    "map_spec",
    "map_payload",
    "MAP_THETA_POINTS",
    "MAP_T_POINTS",
    "MAP_T_RANGE_M",
]

#: The map's grid: inclinations from floor to ceiling, 1 degree apart, and sheet thicknesses.
MAP_THETA_POINTS = 181
MAP_T_POINTS = 51
#: Thicknesses of the map (Fig. 11's range), widened to hold the point's thickness.
MAP_T_RANGE_M = (0.001, 0.006)
#: Upper ends the thickness range is widened to, in turn, m.
_WIDER_T_M = (0.01, 0.015, 0.02, 0.03, 0.05, 0.1, 0.2, 0.5)


def point_view(robot: Robot, options: dict[str, Any]) -> dict:
    """The operating point (the dict ``upsidedown point --json`` prints) and its scene; with
    ``heading_rad`` the three-dimensional model's point (``upsidedown point --heading``)."""
    if "heading_rad" in options:
        from .heading_views import heading_point_view

        return heading_point_view(robot, options)
    op = operating_point(robot, **options)
    result = to_jsonable(op.to_dict())
    result["scene"] = to_jsonable(robot_scene(robot, op, result["failures"]))
    return result


def design_view(robot: Robot) -> list[dict]:
    """The design table of the report: every field, its value and its assumption (if any)."""
    return to_jsonable(
        [
            {"path": r["path"], "value": r["value"], "assumed": r["assumed"]}
            for r in design_rows(robot)
        ]
    )


def phases_view(robot: Robot) -> list[dict]:
    """Verdicts per phase: floor, wall, ceiling, any inclination, ramp, parking, free floor,
    bend (the phases of ``upsidedown run``)."""
    verdicts = list(flat_phases(robot)) + list(bend_phases(robot))
    return to_jsonable([v.to_dict() for v in verdicts])


def map_spec(state: State) -> dict[str, Any]:
    """The sweep that makes the state's map: surface, fixed inputs (SI, radians) and the
    thickness range (m). Two states with one spec share one map."""
    o = state.options
    sheet = state.robot.sheet
    fixed: dict[str, Any] = {}
    if o["surface"] == "cylinder":
        fixed["rho"] = sheet.bend_radius_m if o["bend_radius_m"] is None else o["bend_radius_m"]
        fixed["face"] = o["face"] or sheet.face
    elif o["park_offset_m"] is not None:
        fixed["park_offset"] = o["park_offset_m"]
    elif "heading_rad" in o:  # the three-dimensional model (flat sheets, driving)
        fixed["heading"] = o["heading_rad"]
    else:
        fixed["gamma"] = o["ramp_angle_rad"]
        fixed["travel"] = o["travel_m"]
    parked = "park_offset" in fixed
    t = o["thickness_m"]
    if t is None:
        t = sheet.park_thickness_m if parked else sheet.thickness_m
    lo, hi = MAP_T_RANGE_M
    lo = min(lo, t / 2)
    if t > hi:
        hi = next((w for w in _WIDER_T_M if w >= 1.2 * t), t * 1.2)
    if fixed.get("face") == "convex":
        hi = min(hi, 0.9 * fixed["rho"])
    return {"surface": o["surface"], "fixed": fixed, "t_range_m": (lo, hi), "t": t}


def margin_map(robot: Robot, spec: dict[str, Any]):
    """The traction margin over ``theta`` x ``t`` (sweep Dataset, dims ``theta``, ``t``)."""
    from ..studies.sweep import sweep

    lo, hi = spec["t_range_m"]
    return sweep(
        robot,
        {
            "theta": np.radians(np.linspace(-90.0, 90.0, MAP_THETA_POINTS)),
            "t": np.linspace(lo, hi, MAP_T_POINTS),
        },
        surface=spec["surface"],
        quantities=["traction_margin"],
        fixed=spec["fixed"],
    )


def map_payload(ds) -> dict:
    """The map for the page: axes (the sweep's inclinations in radians, and in degrees to
    show), the margin (rows: thickness, columns: inclination; None where undefined) and the
    failure flags."""
    margin = ds["traction_margin"].transpose("t", "theta").values
    failures = ds["failures"].transpose("t", "theta").values
    return {
        "theta_rad": ds["theta"].values.tolist(),
        "theta_deg": np.degrees(ds["theta"].values).tolist(),
        "t_m": ds["t"].values.tolist(),
        "traction_margin": np.where(np.isfinite(margin), margin, None).tolist(),
        "failures": failures.tolist(),
        "surface": ds.attrs["surface"],
        "mode": ds.attrs["mode"],
        "model": ds.attrs.get("model", "planar"),
        "heading_deg": (
            float(np.degrees(ds.attrs["fixed_heading"])) if "fixed_heading" in ds.attrs else None
        ),
    }
