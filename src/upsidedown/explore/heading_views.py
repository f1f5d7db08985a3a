"""What the page shows at a heading: the three-dimensional model's point, the robot seen from
above, and the traction margin over every heading at the point's inclination.

- :func:`heading_point_view`: :func:`upsidedown.spatial.heading_point` (flat sheet, point
  dipoles) and the plan view of the robot there (:func:`plan_scene`);
- :func:`heading_curve`: the margin and the failures over the headings of
  :func:`upsidedown.spatial.heading_span` at the point's inclination and thickness
  (:func:`upsidedown.spatial.heading_map`), with the library's verdict over them
  (:func:`upsidedown.spatial.wall_verdict`).

The model is stated in docs/model.md, "Heading and the lateral direction (three-dimensional
model)". No physics here: the library solves and decides, these functions choose and format.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..conditions import failure_names
from ..design import Robot
from ..geometry import planar_slave_pose
from ..io import to_jsonable
from ..spatial import (
    SpatialParams,
    gravity_vector,
    heading_map,
    heading_point,
    heading_span,
    wall_verdict,
)
from ..spatial.headings import WALL_POINTS
from .state import StateError

__all__ = ["heading_point_view", "heading_curve", "plan_scene", "curve_applies", "PLAN_PARTS"]

MM = 1e3

#: Which drawn part of the plan view each failure points at (the planar ones and the
#: three-dimensional model's own).
PLAN_PARTS: dict[str, tuple[str, ...]] = {
    "wheel_slip": ("master.wheel0", "master.wheel1"),
    "wheel_side_slip": ("master.wheel0", "master.wheel1"),
    "motor_torque": ("master.wheel0", "master.wheel1"),
    "master_wheel_lifted": ("master.wheel0", "master.wheel1"),
    "master_skid_lifted": ("master.skid",),
    "slave_wheel_lifted": ("slave.wheel0", "slave.wheel1"),
    "slave_skid_lifted": ("slave.skid",),
    "slave_side_slip": ("slave.wheel0", "slave.wheel1"),
    "master_tips_sideways": ("master.wheel0", "master.wheel1"),
    "slave_tips_sideways": ("slave.wheel0", "slave.wheel1"),
    "slave_yaw_unstable": ("slave",),
    "no_slave_equilibrium": ("slave",),
    "not_converged": ("slave",),
    "magnets_touch": ("master.magnet", "slave.magnet"),
    "magnet_in_sheet": ("master.magnet", "slave.magnet"),
}


def curve_applies(options: dict[str, Any]) -> str | None:
    """Why the heading curve does not apply to a point (None: it does): the
    three-dimensional model covers flat sheets while driving."""
    if options["surface"] != "flat":
        return "the three-dimensional model covers flat sheets only (not a bend)"
    if options["park_offset_m"] is not None:
        return "the three-dimensional model covers driving only (not parking)"
    if options["ramp_angle_rad"] != 0 or options["travel_m"] != 0:
        return "the three-dimensional model covers flat sheets only (not a ramp)"
    return None


def heading_point_view(robot: Robot, options: dict[str, Any]) -> dict:
    """The point at ``options["heading_rad"]`` as ``upsidedown point --heading --json``
    gives it, and its plan view (``scene``)."""
    try:
        point = heading_point(
            robot, options["theta_rad"], options["heading_rad"], options["thickness_m"]
        )
    except ValueError as err:  # a design error too: as ``upsidedown point --heading`` says it
        raise StateError({"heading": str(err)}) from None
    result = to_jsonable(point)
    result["scene"] = to_jsonable(plan_scene(robot, result, options["heading_rad"]))
    return result


def _rect(cx: float, cz: float, along: float, across: float) -> list[tuple[float, float]]:
    """A rectangle in the sheet's plane (x along the track, z across), m."""
    a, c = along / 2, across / 2
    return [(cx - a, cz - c), (cx + a, cz - c), (cx + a, cz + c), (cx - a, cz + c)]


def plan_scene(robot: Robot, point: dict, heading_rad: float) -> dict:
    """The robot seen from the master's side of the sheet at a heading: the sheet's plane
    turned so that the fall line points down the page (uphill up), the master's ``+x`` at
    ``heading`` from up. Lengths in mm, in-plane force components in N; the same schema as
    :func:`upsidedown.explore.scene.robot_scene` (``parts``, ``forces``, ``sheet``,
    ``failing``, ``slave_found``, ``gravity``), parts of kind ``body``, ``magnet``,
    ``tyre``, ``skid`` and ``com``.

    The slave is placed from the solved point: along the track by its offset (Eq. 4-6 on a
    flat sheet, :func:`upsidedown.geometry.planar_slave_pose`), across it by its lateral
    offset; its frame is the master's turned by pi (``x' = -x``, ``z' = z``)."""
    params = SpatialParams.from_robot(robot)
    lateral = point["lateral"]
    inputs = point["inputs"]
    theta = math.radians(inputs["theta_deg"])
    s, c = math.sin(heading_rad), math.cos(heading_rad)

    def world(x: float, z: float) -> list[float]:
        return [(-s * x + c * z) * MM, (c * x + s * z) * MM]

    def vector(fx: float, fz: float) -> list[float]:
        return [-s * fx + c * fz, c * fx + s * fz]

    def value(source: dict, key: str) -> float:
        v = source.get(key)
        return 0.0 if v is None else float(v)

    offset = point.get("slave_offset_m")
    found = "no_slave_equilibrium" not in point["failures"] and offset is not None
    t = inputs["thickness_m"]
    qx = float(
        planar_slave_pose(
            offset or 0.0, t, robot.master.magnet.height_m, robot.slave.magnet.height_m
        )[0]
    )
    qz = value(lateral, "slave_lateral_offset_m")
    places = {"master": lambda x, z: (x, z), "slave": lambda x, z: (qx - x, qz + z)}
    parts: list[dict] = []
    anchors: dict[str, tuple[float, float]] = {}
    for name in ("master", "slave"):
        cart, sp = getattr(robot, name), getattr(params, name)
        place = places[name]
        half = float(sp.track_width) / 2
        r = cart.wheel_radius_m
        xs = sorted((cart.wheel_x_m, cart.skid_x_m))
        body = [place(x, z) for x, z in _rect(sum(xs) / 2, 0.0, xs[1] - xs[0], 2 * half + r)]
        parts.append({"id": name, "kind": "body", "polygon": body})
        for i, z in enumerate((half, -half)):  # wheel 0 on the +z side
            tyre = [place(*p) for p in _rect(cart.wheel_x_m, z, 2 * r, 0.5 * r)]
            parts.append(
                {
                    "id": f"{name}.wheel{i}",
                    "kind": "tyre",
                    "polygon": tyre,
                    "contact": place(cart.wheel_x_m, z),
                }
            )
            anchors[f"{name}.wheel{i}"] = place(cart.wheel_x_m, z)
        skid_z = float(sp.skid_z)
        anchors[f"{name}.skid"] = skid = place(cart.skid_x_m, skid_z)
        anchors[f"{name}.axle"] = place(cart.wheel_x_m, 0.0)
        size = 0.25 * cart.magnet.height_m
        outline = [place(*p) for p in _rect(cart.skid_x_m, skid_z, size, size)]
        parts.append({"id": f"{name}.skid", "kind": "skid", "contact": skid, "polygon": outline})
        positions = np.asarray(sp.magnets.positions, dtype=float).reshape(-1, 3)
        side = max(0.3 * cart.magnet.height_m, 0.002)
        for k, (mx, _, mz) in enumerate(positions):
            parts.append(
                {
                    "id": f"{name}.magnet",
                    "kind": "magnet",
                    "index": k,
                    "polygon": [place(*p) for p in _rect(mx, mz, side, side)],
                }
            )
        anchors[f"{name}.com"] = place(cart.com_x_m, float(sp.com_z))
        parts.append({"id": f"{name}.com", "kind": "com", "center": anchors[f"{name}.com"]})
        anchors[name] = place(0.0, 0.0)
    g = robot.gravity_m_s2
    gx, _, gz = (float(v) for v in gravity_vector(theta, heading_rad))
    forces = []

    def force(fid: str, label: str, kind: str, at: str, fx: float, fz: float) -> None:
        forces.append(
            {"id": fid, "label": label, "kind": kind, "at": anchors[at], "vector": vector(fx, fz)}
        )

    for i in (0, 1):
        force(
            f"master.wheel{i}.traction",
            f"traction {i}",
            "friction",
            f"master.wheel{i}",
            value(lateral, f"master_wheel{i}_traction_N"),
            value(lateral, f"master_wheel{i}_side_force_N"),
        )
    force(
        "master.skid.friction",
        "skid friction",
        "friction",
        "master.skid",
        -value(point, "master_skid_friction_N"),
        0.0,
    )
    fmx, fmz = value(point, "magnetic_force_x_N"), value(lateral, "magnetic_force_z_N")
    force("master.magnetic", "F_m (on master)", "magnetic", "master", fmx, fmz)
    m, sl = robot.master.mass_kg, robot.slave.mass_kg
    force("master.weight", "m_r g", "weight", "master.com", m * g * gx, m * g * gz)
    if found:
        force("slave.magnetic", "−F_m (on slave)", "magnetic", "slave", -fmx, -fmz)
        force("slave.weight", "m_f g", "weight", "slave.com", sl * g * gx, sl * g * gz)
        # the slave's frictions act along its own +x', the master's -x (Eq. 16)
        force(
            "slave.wheels.friction",
            "F_μ0f + side",
            "friction",
            "slave.axle",
            -value(point, "slave_wheel_friction_N"),
            value(lateral, "slave_side_force_N"),
        )
        force(
            "slave.skid.friction",
            "F_μ1f",
            "friction",
            "slave.skid",
            -value(point, "slave_skid_friction_N"),
            0.0,
        )
    reach = 2.5 * max(abs(robot.master.wheel_x_m), abs(robot.master.skid_x_m), abs(qx) + 0.02)
    edge = reach * MM  # the sheet around the robot, square on the page
    failing: list[str] = []
    for name in point["failures"]:
        failing += [p for p in PLAN_PARTS.get(name, ()) if p not in failing]
    return {
        "frame": "plan: the sheet seen from the master's side, uphill up; mm",
        "view": "plan",
        "parts": [
            {
                **p,
                **{k: [world(*q) for q in p[k]] for k in ("polygon",) if k in p},
                **{k: world(*p[k]) for k in ("center", "contact") if k in p},
            }
            for p in parts
        ],
        "forces": [{**f, "at": world(*f["at"])} for f in forces],
        "sheet": {
            "master_face": [[-edge, edge], [edge, edge]],
            "slave_face": [[-edge, -edge], [edge, -edge]],
        },
        "failing": failing,
        "slave_found": found,
        "gravity": vector(gx, gz),
        "heading_deg": math.degrees(heading_rad),
    }


def heading_curve(robot: Robot, options: dict[str, Any]) -> dict:
    """The traction margin and the failures over every heading at the point's inclination
    and thickness (1 degree apart, :func:`upsidedown.spatial.heading_span`), the worst
    heading and the library's verdict over them, or why the curve does not apply."""
    reason = curve_applies(options)
    if reason is not None:
        return {"applies": False, "reason": reason}
    t = robot.sheet.thickness_m if options["thickness_m"] is None else options["thickness_m"]
    theta = options["theta_rad"]
    params = SpatialParams.from_robot(robot)
    headings = heading_span(params, WALL_POINTS)
    hm = heading_map(robot, t, headings_rad=headings, thetas_rad=np.array([theta]))
    margin = hm.margin[:, 0]
    flags = hm.failures[:, 0]
    verdict = wall_verdict(robot, t, theta)
    return to_jsonable(
        {
            "applies": True,
            "theta_deg": math.degrees(theta),
            "thickness_m": t,
            "heading_deg": np.round(np.degrees(headings), 6).tolist(),
            "traction_margin": [None if not np.isfinite(v) else float(v) for v in margin],
            "failures": [failure_names(int(f)) for f in flags],
            "symmetric": hm.symmetric,
            "worst": hm.worst(),
            "verdict": verdict.to_dict(),
        }
    )
