"""How the slave's position ``q`` along its track maps to its pose (paper Eq. 4-7, 14).

``q`` is ``s`` in metres on a flat (or ramped) sheet and ``alpha`` in radians on a cylinder.
A :class:`Track` also carries both carts' contact geometry and the search window of the
equilibrium.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..geometry import (
    CartContacts,
    aligned_slave_angle,
    cart_contacts,
    cylinder_slave_pose,
    planar_slave_pose,
)
from .params import Params

__all__ = ["Track", "flat_track", "cylinder_track"]

Array = NDArray[np.float64]


@dataclass
class Track:
    """How the slave's position ``q`` maps to its pose, for one kind of sheet."""

    #: ``pose_fn(q, *pose_args) -> (qx, qy, phi)``; the arguments are arrays (or scalars) that
    #: broadcast with the batch, so that a subset of its points can be posed on its own
    pose_fn: object
    pose_args: tuple
    aligned: Array  # q at the aligned pose
    half_window: Array  # search window half-width around ``aligned`` (units of q)
    length_per_q: Array  # metres of slave-magnet travel per unit of q
    virtual: tuple[Array, Array]  # direction of F_eps in the slave frame
    slave_contacts: CartContacts
    master_contacts: CartContacts
    is_angle: bool
    #: what ``pose`` computes, as arrays, for the fast evaluator (:class:`DipoleKernel`):
    #: flat: ``{"x0", "y0", "dx", "dy", "phi"}`` with ``Q_f = (x0 + q dx, y0 - q dy)``;
    #: cylinder: ``{"mx", "my", "fx", "fy", "sign"}`` (axes in both frames, beta = pi + sign q)
    pose_data: dict = field(default_factory=dict)
    #: the sheet, for the clearances (:mod:`.clearance`): flat: ``{"thickness", "travel",
    #: "gamma", "ramp_length"}`` (:func:`~upsidedown.geometry.ramp_sheet_thickness`);
    #: cylinder: ``{"thickness", "radius", "slave_radius", "concave"}`` (m; concave: the master
    #: on the concave face)
    sheet: dict = field(default_factory=dict)

    def pose(self, q):
        """``(qx, qy, phi)``: the slave magnet centre in the master frame (m) and the slave
        frame's rotation (rad) at positions ``q`` (broadcasting with the batch)."""
        return self.pose_fn(q, *self.pose_args)


def flat_track(p: Params, thickness, travel, ramp_angle, ramp_length=np.inf) -> Track:
    """The slave's track on a flat or ramped sheet (Eq. 4-7): ``thickness`` ``t`` at the
    ramp's start, ``travel`` ``L`` (m), ``ramp_angle`` ``gamma`` (rad, > 0 diverging) and the
    ramp's ``ramp_length`` (m of master travel; beyond it the sheet is flat again, ``inf``: a
    ramp without end), which only the clearances use."""
    thickness = np.asarray(thickness, dtype=float)
    travel = np.asarray(travel, dtype=float)
    gamma = np.asarray(ramp_angle, dtype=float)
    m, s = p.master, p.slave
    gap = thickness + travel * np.tan(gamma)
    distance = m.height + gap + s.height / np.cos(gamma)

    # 0-d, not batch-shaped: the slave matrix (and its inverse) then stays one per design
    one = np.ones(())
    cg, sg = np.cos(gamma), np.sin(gamma)
    pose_data = {  # planar_slave_pose, term by term
        "x0": -travel,
        "y0": -(np.asarray(m.height) + thickness + np.asarray(s.height) / cg),
        "dx": cg,
        "dy": sg,
        "phi": np.pi - gamma,
    }
    return Track(
        pose_fn=planar_slave_pose,
        pose_args=(thickness, m.height, s.height, travel, gamma),
        aligned=travel / np.cos(gamma),
        half_window=1.5 * distance,
        length_per_q=one,
        virtual=(one, 0 * one),
        slave_contacts=cart_contacts(s.wheel_x, s.skid_x, s.height, s.wheel_radius),
        master_contacts=cart_contacts(m.wheel_x, m.skid_x, m.height, m.wheel_radius),
        is_angle=False,
        pose_data=pose_data,
        sheet={"thickness": thickness, "travel": travel, "gamma": gamma,
               "ramp_length": np.asarray(ramp_length, dtype=float)},
    )  # fmt: skip


def cylinder_track(p: Params, thickness, radius, concave: bool) -> Track:
    """The slave's track on a sheet bent with ``radius`` ``rho`` (m, the master's face) of
    ``thickness`` (m), the master on the concave face or not (Eq. 14)."""
    thickness = np.asarray(thickness, dtype=float)
    radius = np.asarray(radius, dtype=float)
    m, s = p.master, p.slave
    slave_radius = radius + thickness if concave else radius - thickness
    mc = cart_contacts(m.wheel_x, m.skid_x, m.height, m.wheel_radius, radius, concave=concave)
    sc = cart_contacts(
        s.wheel_x, s.skid_x, s.height, s.wheel_radius, slave_radius, concave=not concave
    )
    ox, oy = sc.axis
    arm = np.hypot(ox, oy)  # slave magnet distance from the axis
    # F_eps acts at Q_f along the tangent of its circle about the axis, pointing along +x'
    ex, ey = -oy / arm, ox / arm
    flip = np.where(ex < 0, -1.0, 1.0)
    aligned = aligned_slave_angle(mc.axis, sc.axis, concave)
    distance = m.height + thickness + s.height

    def pose(q, mx, my, fx, fy):
        return cylinder_slave_pose(q, (mx, my), (fx, fy), concave)

    return Track(
        pose_fn=pose,
        pose_args=(*mc.axis, *sc.axis),
        aligned=aligned,
        half_window=1.5 * distance / arm,
        length_per_q=arm,
        virtual=(ex * flip, ey * flip),
        slave_contacts=sc,
        master_contacts=mc,
        is_angle=True,
        pose_data={"mx": mc.axis[0], "my": mc.axis[1], "fx": ox, "fy": oy, "sign": concave},
        sheet={"thickness": thickness, "radius": radius, "slave_radius": slave_radius,
               "concave": concave},
    )  # fmt: skip
