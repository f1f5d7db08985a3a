"""The robot at one operating point, to scale, with the forces on it: what the page draws.

Everything is taken from the solved :class:`~upsidedown.analysis.OperatingPoint` and the
design: the contacts of each cart in its own frame (:func:`upsidedown.geometry.cart_contacts`,
the geometry the statics use), the slave's pose at its equilibrium (Eq. 4-6 on flat sheets,
Eq. 14 on a bend, through :mod:`upsidedown.geometry`) and the contact and magnetic forces
the solver found (Eq. 11-18). Nothing is solved here: the forces are placed and turned.

The picture is in the world frame: the master's frame (origin at its magnet centre) turned so
that gravity points down, ``-y`` (``theta = -90 deg``: the master upright on a floor; ``+90``:
upside down under a ceiling). Lengths are in mm, forces in N.

Signs (as in the statics, docs/model.md, "Frames and signs"): on the master the wheel's
traction acts along the contact tangent ``+t``, the skid's friction along ``-t``; on the slave
both frictions act along its own ``+t'`` (it is dragged along ``-x'``), and the force along
its track (the bumper's, when parked) along ``+x'``. The magnetic force on the slave is minus
the force on the master.
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis import OperatingPoint
from ..conditions import Failure
from ..design import Cart, Robot
from ..geometry import (
    aligned_slave_angle,
    cart_contacts,
    cylinder_slave_pose,
    gravity_direction,
    planar_slave_pose,
    rotate,
)
from ..statics.params import cart_bodies

__all__ = ["robot_scene", "FAILING_PARTS"]

#: Which drawn part each failure points at.
FAILING_PARTS: dict[Failure, tuple[str, ...]] = {
    Failure.NO_SLAVE_EQUILIBRIUM: ("slave",),
    Failure.SLAVE_WHEEL_LIFTED: ("slave.wheel",),
    Failure.SLAVE_SKID_LIFTED: ("slave.skid",),
    Failure.MASTER_WHEEL_LIFTED: ("master.wheel",),
    Failure.MASTER_SKID_LIFTED: ("master.skid",),
    Failure.WHEEL_SLIP: ("master.wheel",),
    Failure.MOTOR_TORQUE: ("master.wheel",),
    Failure.CANNOT_DRIVE_AWAY: ("master.wheel",),
    Failure.SLAVE_NOT_PULLED: ("slave",),
    Failure.NOT_CONVERGED: ("slave",),
    Failure.MAGNETS_TOUCH: ("master.magnet", "slave.magnet"),
    Failure.SHEETS_MEET: ("slave",),
    Failure.MAGNET_IN_SHEET: ("master.magnet", "slave.magnet"),
}

MM = 1e3


def _f(value) -> float:
    return float(np.asarray(value))


def _vec(x, y) -> np.ndarray:
    return np.array([_f(x), _f(y)])


def _magnet_boxes(cart: Cart, mu0: float) -> list[tuple[float, float, float, float]]:
    """Each of the cart's magnets as drawn: ``(x, y, width, length)`` in its frame, m (centre,
    width along x, length along y): the bodies the clearances use
    (:func:`upsidedown.statics.params.cart_bodies`: the single magnet, a row along x, or each
    magnet of an array, its dimensions or the smallest body that holds its moment)."""
    bodies = cart_bodies(cart, mu0, cart.magnet.moment_Am2)
    columns = np.broadcast_arrays(bodies.x, bodies.y, 2 * bodies.half_width, 2 * bodies.half_length)
    return [tuple(float(v) for v in box) for box in zip(*map(np.ravel, columns), strict=True)]


class _Frame:
    """A rigid placement: origin (master frame, m) and rotation (rad)."""

    def __init__(self, origin: np.ndarray, angle: float):
        self.origin, self.angle = origin, angle

    def point(self, x, y) -> np.ndarray:
        return self.origin + _vec(*rotate(_f(x), _f(y), self.angle))

    def vector(self, x, y) -> np.ndarray:
        return _vec(*rotate(_f(x), _f(y), self.angle))


def _cart_parts(name: str, cart: Cart, contacts, frame: _Frame, mu0: float) -> list[dict]:
    """Outline of a cart (schematic body; contacts, wheel, magnet and centre of mass to scale)."""
    h, r = cart.magnet.height_m, cart.wheel_radius_m
    xs = sorted((cart.wheel_x_m, cart.skid_x_m))
    boxes = _magnet_boxes(cart, mu0)
    highest = max(y + length / 2 for _, y, _, length in boxes)
    top = max(cart.com_y_m + 0.3 * h, 0.6 * h, highest + 0.2 * h)
    bottom = -h + 0.5 * min(r, h)
    body = [
        frame.point(x, y) for x, y in ((xs[0], bottom), (xs[1], bottom), (xs[1], top), (xs[0], top))
    ]
    magnets = [
        {
            "id": f"{name}.magnet",
            "kind": "magnet",
            "index": k,
            "polygon": [
                frame.point(x + dx * width / 2, y + dy * length / 2)
                for dx, dy in ((-1, -1), (1, -1), (1, 1), (-1, 1))
            ],
        }
        for k, (x, y, width, length) in enumerate(boxes)
    ]
    axle = frame.point(cart.wheel_x_m, -h + r)
    wheel_contact = frame.point(*contacts.wheel)
    skid = frame.point(*contacts.skid)
    skid_root = (
        frame.point(cart.skid_x_m - 0.25 * h, bottom),
        frame.point(cart.skid_x_m + 0.25 * h, bottom),
    )
    return [
        {"id": name, "kind": "body", "polygon": body},
        *magnets,
        {
            "id": f"{name}.wheel",
            "kind": "wheel",
            "center": axle,
            "radius": r,
            "contact": wheel_contact,
        },
        {
            "id": f"{name}.skid",
            "kind": "skid",
            "polygon": [skid_root[0], skid, skid_root[1]],
            "contact": skid,
        },
        {"id": f"{name}.com", "kind": "com", "center": frame.point(cart.com_x_m, cart.com_y_m)},
    ]


def _force(fid, label, kind, at, vector) -> dict:
    return {"id": fid, "label": label, "kind": kind, "at": at, "vector": vector}


#: The contact forces of each cart: (part, label, kind, result, contact, direction, sign):
#: ``sign * result`` along the contact's ``direction`` (its normal or tangent), Eq. 11 and 16.
MASTER_CONTACT_FORCES = (
    ("wheel.normal", "R⊥0r", "contact", "master_wheel_normal_N", "wheel", "wheel_normal", 1),
    ("wheel.traction", "Rμ0r", "friction", "wheel_traction_N", "wheel", "wheel_tangent", 1),
    ("skid.normal", "R⊥1r", "contact", "master_skid_normal_N", "skid", "skid_normal", 1),
    ("skid.friction", "Fμ1r", "friction", "master_skid_friction_N", "skid", "skid_tangent", -1),
)
SLAVE_CONTACT_FORCES = (
    ("wheel.normal", "F⊥0f", "contact", "slave_wheel_normal_N", "wheel", "wheel_normal", 1),
    ("wheel.friction", "Fμ0f", "friction", "slave_wheel_friction_N", "wheel", "wheel_tangent", 1),
    ("skid.normal", "F⊥1f", "contact", "slave_skid_normal_N", "skid", "skid_normal", 1),
    ("skid.friction", "Fμ1f", "friction", "slave_skid_friction_N", "skid", "skid_tangent", 1),
)


def _contact_forces(cart: str, contacts, frame: _Frame, value, table) -> list[dict]:
    return [
        _force(
            f"{cart}.{part}",
            label,
            kind,
            frame.point(*getattr(contacts, contact)),
            frame.vector(*(sign * value(result) * _vec(*getattr(contacts, direction)))),
        )
        for part, label, kind, result, contact, direction, sign in table
    ]


def _sheet_faces(robot: Robot, op: OperatingPoint, frame: _Frame, contacts, reach: float):
    """The faces the carts ride on, as polylines (master frame, m)."""
    inputs = op.inputs
    h_r = robot.master.magnet.height_m
    if inputs["surface"] == "cylinder":
        rho, t = inputs["bend_radius_m"], inputs["thickness_m"]
        concave = inputs["face"] == "concave"
        ox, oy = (_f(c) for c in contacts.axis)
        centre = math.atan2(-oy, -ox)  # direction from the axis to the master magnet
        span = min(reach / rho, math.pi * 0.9)
        angles = np.linspace(centre - span, centre + span, 97)
        slave_r = rho + t if concave else rho - t
        master_face = [np.array([ox + rho * math.cos(a), oy + rho * math.sin(a)]) for a in angles]
        slave_face = [
            np.array([ox + slave_r * math.cos(a), oy + slave_r * math.sin(a)]) for a in angles
        ]
        return master_face, slave_face
    master_face = [np.array([x, -h_r]) for x in (-reach, reach)]
    h_f = robot.slave.magnet.height_m
    # the slave's frame is turned by about pi: its face listed along the master's +x, like
    # the master's face (the sheet is the polygon between them)
    slave_face = sorted((frame.point(x, -h_f) for x in (-reach, reach)), key=lambda p: p[0])
    return master_face, slave_face


def robot_scene(robot: Robot, op: OperatingPoint, failures: list[str]) -> dict:
    """What to draw at ``op`` (the design ``robot`` solved there) with the failure names of
    the point's verdict: parts, forces and sheet faces in the world frame (mm, N).

    Returns ``{"parts", "forces", "sheet", "failing", "slave_found", "gravity", "frame"}``;
    every force is ``{"id", "label", "kind", "at" (mm), "vector" (N)}``, ``kind`` one of
    ``contact``, ``friction``, ``magnetic``, ``weight``, ``bumper``.
    """
    eq = op.equilibrium
    inputs = op.inputs
    m, s = robot.master, robot.slave
    theta = math.radians(inputs["theta_deg"])
    t = inputs["thickness_m"]
    gx, gy = (_f(g) for g in gravity_direction(theta))
    g = robot.gravity_m_s2
    found = not (int(eq.failures[()]) & int(Failure.NO_SLAVE_EQUILIBRIUM))
    parked = "park_offset_m" in inputs
    if inputs["surface"] == "cylinder":
        rho = inputs["bend_radius_m"]
        concave = inputs["face"] == "concave"
        mc = cart_contacts(
            m.wheel_x_m, m.skid_x_m, m.magnet.height_m, m.wheel_radius_m, rho, concave=concave
        )
        sc = cart_contacts(
            s.wheel_x_m,
            s.skid_x_m,
            s.magnet.height_m,
            s.wheel_radius_m,
            rho + t if concave else rho - t,
            concave=not concave,
        )
        alpha = _f(eq.slave_angle_rad)
        if not math.isfinite(alpha):
            alpha = _f(aligned_slave_angle(mc.axis, sc.axis, concave))
        qx, qy, phi = cylinder_slave_pose(alpha, mc.axis, sc.axis, concave)
    else:
        mc = cart_contacts(m.wheel_x_m, m.skid_x_m, m.magnet.height_m, m.wheel_radius_m)
        sc = cart_contacts(s.wheel_x_m, s.skid_x_m, s.magnet.height_m, s.wheel_radius_m)
        gamma = math.radians(inputs.get("ramp_angle_deg", 0.0))
        travel = inputs.get("travel_m", 0.0)
        q = _f(eq.slave_position)
        if not math.isfinite(q):
            q = travel / math.cos(gamma)
        qx, qy, phi = planar_slave_pose(q, t, m.magnet.height_m, s.magnet.height_m, travel, gamma)
    master = _Frame(np.zeros(2), 0.0)
    slave = _Frame(_vec(qx, qy), _f(phi))

    def value(name: str) -> float:
        v = _f(getattr(eq, name))
        return v if math.isfinite(v) else 0.0

    forces = _contact_forces("master", mc, master, value, MASTER_CONTACT_FORCES)
    forces += [
        _force("master.magnetic", "F_m (on master)", "magnetic", master.point(0.0, 0.0),
               _vec(value("magnetic_force_x_N"), value("magnetic_force_y_N"))),
        _force("master.weight", "m_r g", "weight", master.point(m.com_x_m, m.com_y_m),
               _vec(m.mass_kg * g * gx, m.mass_kg * g * gy)),
    ]  # fmt: skip
    if found:
        forces += _contact_forces("slave", sc, slave, value, SLAVE_CONTACT_FORCES)
        forces += [
            _force("slave.magnetic", "−F_m (on slave)", "magnetic", slave.point(0.0, 0.0),
                   -_vec(value("magnetic_force_x_N"), value("magnetic_force_y_N"))),
            _force("slave.weight", "m_f g", "weight", slave.point(s.com_x_m, s.com_y_m),
                   _vec(s.mass_kg * g * gx, s.mass_kg * g * gy)),
        ]  # fmt: skip
        if parked:  # the bumper holds the slave: the force along its track (Section 3.4)
            forces.append(
                _force(
                    "slave.bumper",
                    "bumper",
                    "bumper",
                    slave.point(0.0, 0.0),
                    slave.vector(value("slave_virtual_force_N"), 0.0),
                )
            )
    parts = _cart_parts("master", m, mc, master, robot.mu0)
    parts += _cart_parts("slave", s, sc, slave, robot.mu0)
    reach = 2.5 * max(abs(m.wheel_x_m), abs(m.skid_x_m), abs(_f(qx)) + abs(s.skid_x_m), 0.02)
    master_face, slave_face = _sheet_faces(robot, op, slave, mc, reach)

    turn = theta + math.pi / 2  # the master frame turned so that gravity points down

    def world(p) -> list[float]:
        x, y = rotate(float(p[0]), float(p[1]), turn)
        return [float(x) * MM, float(y) * MM]

    def world_vector(v) -> list[float]:
        x, y = rotate(float(v[0]), float(v[1]), turn)
        return [float(x), float(y)]

    for part in parts:
        for key in ("polygon",):
            if key in part:
                part[key] = [world(p) for p in part[key]]
        for key in ("center", "contact"):
            if key in part:
                part[key] = world(part[key])
        if "radius" in part:
            part["radius"] = part["radius"] * MM
    failing: list[str] = []
    flags = 0
    for name in failures:
        flags |= int(Failure[name.upper()]) if name.upper() in Failure.__members__ else 0
    for flag, names in FAILING_PARTS.items():
        if flags & int(flag):
            failing += [n for n in names if n not in failing]
    return {
        "frame": "world: gravity along -y; origin at the master's magnet centre; mm",
        "parts": parts,
        "forces": [
            {**f, "at": world(f["at"]), "vector": world_vector(f["vector"])} for f in forces
        ],
        "magnetic_torque_master_Nm": value("magnetic_torque_master_Nm"),
        "sheet": {
            "master_face": [world(p) for p in master_face],
            "slave_face": [world(p) for p in slave_face],
        },
        "failing": failing,
        "slave_found": found,
        "gravity": world_vector((gx, gy)),
    }
