"""The slave's course, simulated: its lateral equilibrium and its stability against an
independent time-stepping of its quasistatic motion (docs/model.md, "Heading and the lateral
direction (three-dimensional model)").

The simulation knows nothing of the holding couple ``C`` or of the course analysis: step by
step of the master's travel it solves the slave's six balance equations with the skid's
friction along its actual sliding direction, the wheels' rolling resistance along the slave's
heading and their side force across it, and the kinematic condition that the axle moves along
the heading (no side slip), for the new position, yaw and contact forces (implicit Euler,
``scipy.optimize.fsolve``).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import fsolve

from upsidedown.design import prototype
from upsidedown.spatial import SpatialParams, array_interaction, slave_rotation, solve_heading


class SlaveMotion:
    """The slave's quasistatic motion behind a master driving at unit speed along +x."""

    def __init__(self, robot, thickness, theta, heading):
        self.p = SpatialParams.from_robot(robot)
        m, s = robot.master, robot.slave
        self.s = s
        self.y_f = -(m.magnet.height_m + thickness + s.magnet.height_m)
        self.g = robot.gravity_m_s2 * np.array(
            [-np.cos(theta) * np.cos(heading), np.sin(theta), -np.cos(theta) * np.sin(heading)]
        )
        h, w = s.magnet.height_m, s.track_width_m
        self.wheels = [np.array([s.wheel_x_m, -h, w / 2]), np.array([s.wheel_x_m, -h, -w / 2])]
        self.skid = np.array([s.skid_x_m, -h, s.skid_z_m])
        self.axle = np.array([s.wheel_x_m, -h, 0.0])
        self.com = np.array([s.com_x_m, s.com_y_m, s.com_z_m])

    def equations(self, u, old, dxi):
        n0, n1, ns, lat = u[:4]
        sx, sz, delta = u[4] * 1e-3, u[5] * 1e-3, u[6]
        rot = slave_rotation(delta)
        qf = np.array([sx, self.y_f, sz])
        ex, ey, ez = rot[:, 0], rot[:, 1], rot[:, 2]
        omega = np.array([0.0, (delta - old[2]) / dxi, 0.0])
        v_q = np.array([(sx - old[0]) / dxi + 1.0, 0.0, (sz - old[1]) / dxi])

        def velocity(point):
            return v_q + np.cross(omega, rot @ point)

        v_skid = velocity(self.skid)
        v_skid[1] = 0.0
        slide = v_skid / np.linalg.norm(v_skid)
        s = self.s
        forces = [
            (self.wheels[0], n0 * ey + s.wheel_friction * n0 * ex),
            (self.wheels[1], n1 * ey + s.wheel_friction * n1 * ex),
            (self.skid, ns * ey - s.skid_friction * ns * slide),
            (self.axle, lat * ez),
        ]
        inter = array_interaction(self.p.master.magnets, self.p.slave.magnets, qf, rot, self.p.mu0)
        weight = s.mass_kg * self.g
        total_f = sum(f for _, f in forces) + inter.force + weight
        total_m = (
            sum(np.cross(rot @ pt, f) for pt, f in forces)
            + inter.slave_torque
            + np.cross(rot @ self.com, weight)
        )
        no_side_slip = velocity(self.axle) @ ez
        return np.concatenate([total_f, total_m / 0.02, [10.0 * no_side_slip]])

    def run(self, start, steps, dxi):
        """March ``steps`` steps of ``dxi`` metres from ``start = (sx, sz, delta)``; returns the
        states (steps + 1, 3)."""
        weight = self.s.mass_kg * 9.81
        u = np.array([weight, weight, weight, 0.0, start[0] * 1e3, start[1] * 1e3, start[2]])
        old = np.array(start, dtype=float)
        states = [old.copy()]
        for _ in range(steps):
            u, info, _, msg = fsolve(self.equations, u, args=(old, dxi), xtol=1e-13,
                                     full_output=True)  # fmt: skip
            assert np.abs(info["fvec"]).max() < 1e-11, msg
            old = np.array([u[4] * 1e-3, u[5] * 1e-3, u[6]])
            states.append(old.copy())
        return np.array(states)


def trailing():
    return prototype().replace(**{"slave.wheel_x_m": 0.02, "slave.skid_x_m": -0.02})


def test_the_simulated_slave_settles_at_the_solvers_equilibrium():
    """A slave with trailing wheels, engaged aligned (no offset, no yaw), driven across a
    wall: it settles where the solver puts it, with the master's heading."""
    robot, t, theta, heading = trailing(), 0.003, 0.0, np.radians(60)
    eq = solve_heading(SpatialParams.from_robot(robot), t, theta, heading)
    motion = SlaveMotion(robot, t, theta, heading)
    states = motion.run((float(eq.slave_offset_m), 0.0, 0.0), 400, 5e-4)
    sx, sz, delta = states[-1]
    assert abs(sx - float(eq.slave_offset_m)) < 1e-9
    assert abs(sz - float(eq.slave_lateral_offset_m)) < 1e-9
    assert abs(delta) < 1e-5  # decays from about 0.02 rad
    assert abs(float(eq.slave_lateral_offset_m)) > 1e-4  # it did move sideways


@pytest.mark.parametrize(
    ("robot", "heading_deg"), [(prototype(), 0.0), (prototype(), 70.0)], ids=["up", "across"]
)
def test_a_leading_wheel_slave_turns_away_at_the_predicted_rate(robot, heading_deg):
    """The prototype's slave (its wheels ahead of its magnet): a 1 µm offset grows at the
    growth rate the course analysis reports."""
    t, theta, heading = 0.003, 0.0, np.radians(heading_deg)
    eq = solve_heading(SpatialParams.from_robot(robot), t, theta, heading)
    rate = float(eq.slave_course_growth_per_m)
    assert rate > 0 and float(eq.slave_course_stiffness_N) < 0
    motion = SlaveMotion(robot, t, theta, heading)
    sx, sz = float(eq.slave_offset_m), float(eq.slave_lateral_offset_m)
    dxi = 0.02 / rate
    states = motion.run((sx, sz + 1e-6, 0.0), 250, dxi)
    deviation = np.abs(states[:, 1] - sz)
    travel = dxi * np.arange(states.shape[0])
    late = slice(150, None)
    slope = np.polyfit(travel[late], np.log(deviation[late]), 1)[0]
    implicit = -np.log(1 - rate * dxi) / dxi  # what implicit Euler makes of the rate
    assert slope == pytest.approx(implicit, rel=0.02)


def test_a_trailing_wheel_slave_returns_to_its_course():
    robot, t, theta, heading = trailing(), 0.003, 0.0, np.radians(30)
    eq = solve_heading(SpatialParams.from_robot(robot), t, theta, heading)
    rate = float(eq.slave_course_growth_per_m)
    assert rate < 0 and float(eq.slave_course_stiffness_N) > 0
    motion = SlaveMotion(robot, t, theta, heading)
    sx, sz = float(eq.slave_offset_m), float(eq.slave_lateral_offset_m)
    states = motion.run((sx, sz + 1e-5, 0.0), 200, 0.02 / abs(rate))
    deviation = np.abs(states[:, 1] - sz)
    assert deviation[-1] < 1e-3 * deviation[0]
