"""The robot the page draws: the forces on each cart, as drawn, balance (Newton's laws), the
slave sits where the solver put it, gravity points down and the failing contact is marked."""

from __future__ import annotations

import math

import numpy as np
import pytest

from upsidedown import analysis
from upsidedown.design import prototype
from upsidedown.explore.scene import robot_scene
from upsidedown.geometry import rotate

CASES = [
    dict(theta_rad=0.3),
    dict(theta_rad=-math.pi / 2, thickness_m=0.002),
    dict(theta_rad=math.pi / 2, thickness_m=0.002),
    dict(theta_rad=1.2, surface="cylinder"),
    dict(theta_rad=-1.0, surface="cylinder", face="convex", bend_radius_m=0.5),
    dict(theta_rad=-1.2, park_offset_m=0.02),
    dict(theta_rad=0.5, ramp_angle_rad=0.17, travel_m=0.05),
]


def _scene(robot, **kw):
    op = analysis.operating_point(robot, **kw)
    return op, robot_scene(robot, op, op.failures)


def _cross(p, f) -> float:
    return p[0] * f[1] - p[1] * f[0]


@pytest.mark.parametrize("kw", CASES)
def test_drawn_forces_balance_each_cart(kw):
    """Sum of the drawn forces on each cart is zero (Eq. 11 and 16), and so is the moment of
    the master's about its magnet centre plus the magnetic torque on it (Eq. 13). Computed
    from the arrows in the picture, not from the solver's equations."""
    robot = prototype()
    _, scene = _scene(robot, **kw)
    scale = max(np.hypot(*f["vector"]) for f in scene["forces"])
    for cart in ("master", "slave"):
        forces = [f for f in scene["forces"] if f["id"].startswith(cart + ".")]
        assert {f["kind"] for f in forces} >= {"contact", "friction", "magnetic", "weight"}
        total = np.sum([f["vector"] for f in forces], axis=0)
        assert np.hypot(*total) < 1e-9 * scale, (cart, total)
    master = [f for f in scene["forces"] if f["id"].startswith("master.")]
    moment = sum(_cross(np.array(f["at"]) / 1e3, f["vector"]) for f in master)
    moment += scene["magnetic_torque_master_Nm"]
    assert abs(moment) < 1e-9 * scale * 0.1


def test_a_wrong_sign_would_be_seen():
    """The balance check can fail: flipping the skid friction unbalances the master."""
    _, scene = _scene(prototype(), theta_rad=0.3)
    forces = [dict(f) for f in scene["forces"] if f["id"].startswith("master.")]
    for f in forces:
        if f["id"] == "master.skid.friction":
            f["vector"] = [-v for v in f["vector"]]
    total = np.sum([f["vector"] for f in forces], axis=0)
    assert np.hypot(*total) > 1e-3


@pytest.mark.parametrize("kw", CASES)
def test_slave_where_the_solver_put_it_and_gravity_down(kw):
    robot = prototype()
    op, scene = _scene(robot, **kw)
    eq = op.equilibrium
    theta = kw["theta_rad"]
    magnet = next(p for p in scene["parts"] if p["id"] == "slave.magnet")
    centre = np.mean(magnet["polygon"], axis=0) / 1e3
    # back from the world frame to the master frame: the slave magnet centre of Eq. 4 / 14
    x, y = rotate(centre[0], centre[1], -(theta + math.pi / 2))
    assert x == pytest.approx(float(eq.slave_x_m), abs=1e-12)
    assert y == pytest.approx(float(eq.slave_y_m), abs=1e-12)
    assert scene["gravity"] == pytest.approx([0.0, -1.0], abs=1e-12)
    weight = next(f for f in scene["forces"] if f["id"] == "master.weight")
    assert weight["vector"][0] == pytest.approx(0.0, abs=1e-12)
    assert weight["vector"][1] == pytest.approx(-robot.master.mass_kg * robot.gravity_m_s2)


def test_magnetic_forces_are_opposite():
    _, scene = _scene(prototype(), theta_rad=0.0)
    by_id = {f["id"]: f for f in scene["forces"]}
    assert by_id["slave.magnetic"]["vector"] == pytest.approx(
        [-v for v in by_id["master.magnetic"]["vector"]]
    )


def test_contacts_touch_the_faces_on_a_flat_sheet():
    """Each cart's wheel and skid contacts lie on the sheet face it rides on."""
    robot = prototype()
    _, scene = _scene(robot, theta_rad=-math.pi / 2, thickness_m=0.004)
    faces = scene["sheet"]
    parts = {p["id"]: p for p in scene["parts"]}
    for cart, face in (("master", "master_face"), ("slave", "slave_face")):
        (x0, y0), (x1, y1) = faces[face][0], faces[face][-1]
        for contact in (f"{cart}.wheel", f"{cart}.skid"):
            px, py = parts[contact]["contact"]
            assert abs((x1 - x0) * (py - y0) - (y1 - y0) * (px - x0)) < 1e-9 * abs(x1 - x0)
    # master upright on the floor: the master's face is the top of the sheet, 4 mm above the
    # slave's
    assert faces["master_face"][0][1] - faces["slave_face"][0][1] == pytest.approx(4.0)


def test_failing_contact_is_marked():
    robot = prototype()
    op, scene = _scene(robot, theta_rad=0.0, thickness_m=0.004)  # the wall: the wheel slips
    assert "wheel_slip" in op.failures
    assert scene["failing"] == ["master.wheel"]
    _, ok = _scene(robot, theta_rad=-math.pi / 2)
    assert ok["failing"] == []
    lifted = robot_scene(robot, op, ["slave_skid_lifted", "magnets_touch"])
    assert lifted["failing"] == ["slave.skid", "master.magnet", "slave.magnet"]


def test_lost_slave_is_drawn_without_its_forces():
    robot = prototype().replace(
        **{"master.magnet.moment_Am2": 0.01, "slave.magnet.moment_Am2": 0.01}
    )
    op, scene = _scene(robot, theta_rad=math.pi / 2)
    assert "no_slave_equilibrium" in op.failures
    assert scene["slave_found"] is False
    assert "slave" in scene["failing"]
    assert not [f for f in scene["forces"] if f["id"].startswith("slave.")]
    assert all(np.isfinite(np.asarray(p.get("polygon", [[0, 0]]))).all() for p in scene["parts"])


def test_wheel_drawn_to_scale():
    robot = prototype()
    _, scene = _scene(robot, theta_rad=-math.pi / 2)
    wheel = next(p for p in scene["parts"] if p["id"] == "master.wheel")
    assert wheel["radius"] == pytest.approx(robot.master.wheel_radius_m * 1e3)
    # tangent to the master's face: axle one radius above its contact, upright on the floor
    assert wheel["center"][1] - wheel["contact"][1] == pytest.approx(wheel["radius"])


@pytest.mark.parametrize("kw", CASES)
def test_both_faces_run_the_same_way(kw):
    """The sheet is drawn as the polygon between the faces: they must run in one direction
    (else the polygon crosses itself), a sheet thickness apart."""
    _, scene = _scene(prototype(), **kw)
    master = np.array(scene["sheet"]["master_face"])
    slave = np.array(scene["sheet"]["slave_face"])
    assert np.dot(master[-1] - master[0], slave[-1] - slave[0]) > 0
    t = analysis.operating_point(prototype(), **kw).inputs["thickness_m"] * 1e3
    assert np.min(np.hypot(*(slave[:, None, :] - master[None, :, :]).T)) >= t * (1 - 1e-9) - 1e-9


def test_each_magnet_of_a_row_or_an_array_is_drawn():
    """A row of three master magnets and a slave array of two: each magnet drawn at its place in
    its cart (the bodies the clearances use), to its size, all marked when the magnets touch."""
    base = prototype()
    h = base.slave.magnet.height_m
    robot = base.replace(
        **{
            "master.magnet_row.count": 3,
            "master.magnet_row.pitch_m": 0.02,
            "slave.magnets": [{"x_m": -0.01, "y_m": h}, {"x_m": 0.012, "y_m": h + 0.001}],
        }
    )
    op, scene = _scene(robot, theta_rad=-math.pi / 2)  # the floor: the frames are the world's
    magnets = {
        cart: [np.asarray(p["polygon"]) / 1e3 for p in scene["parts"] if p["id"] == cart]
        for cart in ("master.magnet", "slave.magnet")
    }
    assert [len(v) for v in magnets.values()] == [3, 2]
    centres = {cart: [poly.mean(axis=0) for poly in v] for cart, v in magnets.items()}
    master_x = [c[0] for c in centres["master.magnet"]]
    assert np.diff(master_x) == pytest.approx([0.02, 0.02], abs=1e-12)
    width = base.master.magnet.diameter_m
    for poly in magnets["master.magnet"]:
        assert np.ptp(poly[:, 0]) == pytest.approx(width, abs=1e-12)
    # the slave's frame is turned by pi: its x_m and its height above its face change sign
    (ax, ay), (bx, by) = centres["slave.magnet"]
    assert ax - bx == pytest.approx(0.022, abs=1e-9)
    assert ay - by == pytest.approx(0.001, abs=1e-9)
    touching = robot_scene(robot, op, ["magnets_touch"])
    assert touching["failing"] == ["master.magnet", "slave.magnet"]
