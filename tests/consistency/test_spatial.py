"""The three-dimensional model against the planar one and its own symmetries.

docs/model.md, "Heading and the lateral direction (three-dimensional model)": at heading 0 a
design symmetric about the centre line is the planar model; on a floor or ceiling the heading
does not matter; mirror headings mirror the lateral forces; a slowly varied heading changes the
results continuously except where a named condition changes; each cart is in balance at the
solution.
"""

from __future__ import annotations

import numpy as np
import pytest
from spatial_designs import random_design, trailing_slave

from upsidedown.conditions import Failure
from upsidedown.design import prototype
from upsidedown.spatial import SpatialParams, array_interaction, slave_rotation, solve_heading
from upsidedown.spatial.result import ALL_FLOAT_FIELDS
from upsidedown.statics import Params, solve_flat
from upsidedown.statics.result import FLOAT_FIELDS

#: The conditions the planar model decides.
PLANAR_FLAGS = sum(int(f) for f in Failure if f < Failure.WHEEL_SIDE_SLIP)
THETAS = np.radians(np.linspace(-90, 90, 13))
#: Fields defined in both models (the slave's angle is NaN on flat sheets in both).
COMMON = [f for f in FLOAT_FIELDS if f != "slave_angle_rad"]


def _close(a, b, tol):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert np.array_equal(np.isnan(a), np.isnan(b))
    ok = ~np.isnan(a)
    scale = np.maximum(1.0, np.abs(b[ok]))
    assert np.all(np.abs(a[ok] - b[ok]) <= tol * scale), np.max(np.abs(a[ok] - b[ok]))


@pytest.mark.parametrize("seed", range(6))
def test_heading_zero_is_the_planar_model(seed):
    rng = np.random.default_rng(seed)
    robot = prototype() if seed == 0 else random_design(rng)
    t = np.array([0.001, 0.003, 0.006])[:, None]
    spatial = solve_heading(SpatialParams.from_robot(robot), t, THETAS, 0.0)
    planar = solve_flat(Params.from_robot(robot), t, THETAS)
    for name in COMMON:  # the requirement is 1e-9; the root is the planar core's own
        _close(getattr(spatial, name), getattr(planar, name), 1e-10)
    assert np.array_equal(spatial.failures & PLANAR_FLAGS, planar.failures)
    assert np.nanmax(np.abs(spatial.slave_lateral_offset_m)) <= 1e-12


def test_heading_zero_splits_the_pair_equally():
    eq = solve_heading(SpatialParams.from_robot(prototype()), 0.003, THETAS, 0.0)
    _close(eq.master_wheel0_normal_N, eq.master_wheel1_normal_N, 1e-12)
    _close(eq.slave_wheel0_normal_N, eq.slave_wheel1_normal_N, 1e-12)
    _close(eq.master_wheel0_traction_N, eq.master_wheel1_traction_N, 1e-12)
    _close(eq.master_side_force_N, 0 * eq.master_side_force_N, 1e-12)


@pytest.mark.parametrize("theta_deg", [-90.0, 90.0])
def test_on_a_floor_or_ceiling_the_heading_does_not_matter(theta_deg):
    rng = np.random.default_rng(7)
    robot = random_design(rng, symmetric=False)
    headings = np.radians(np.linspace(-180, 180, 25))
    eq = solve_heading(SpatialParams.from_robot(robot), 0.003, np.radians(theta_deg), headings)
    for name in ("traction_margin", "master_wheel0_normal_N", "slave_lateral_offset_m",
                 "master_wheel1_traction_N", "slave_side_force_N"):  # fmt: skip
        values = getattr(eq, name)
        assert np.nanmax(values) - np.nanmin(values) <= 1e-10 * max(1.0, np.nanmax(np.abs(values)))
    assert np.unique(eq.failures).size == 1


#: Lateral quantities that change sign under the mirror z -> -z, and pairs that swap.
ODD = ["slave_lateral_offset_m", "slave_side_force_N", "magnetic_force_z_N",
       "magnetic_torque_master_x_Nm", "magnetic_torque_master_y_Nm", "master_side_force_N",
       "slave_yaw_couple_Nm"]  # fmt: skip
SWAPPED = [("master_wheel0_normal_N", "master_wheel1_normal_N"),
           ("slave_wheel0_normal_N", "slave_wheel1_normal_N"),
           ("master_wheel0_traction_N", "master_wheel1_traction_N"),
           ("master_wheel0_usage", "master_wheel1_usage")]  # fmt: skip


def test_mirror_headings_give_mirrored_lateral_forces():
    rng = np.random.default_rng(3)
    robot = random_design(rng)
    headings = np.radians(np.linspace(5, 175, 18))
    theta = np.radians(np.linspace(-80, 80, 9))[:, None]
    p = SpatialParams.from_robot(robot)
    plus, minus = (
        solve_heading(p, 0.003, theta, headings),
        solve_heading(p, 0.003, theta, -headings),
    )
    assert np.array_equal(plus.failures, minus.failures)
    for name in ODD:
        _close(getattr(plus, name), -getattr(minus, name), 1e-9)
    for a, b in SWAPPED:
        _close(getattr(plus, a), getattr(minus, b), 1e-9)
    for name in ("traction_margin", "slave_offset_m", "wheel_traction_N", "master_skid_normal_N"):
        _close(getattr(plus, name), getattr(minus, name), 1e-9)
    assert np.nanmax(np.abs(plus.master_side_force_N)) > 0.1  # the test sees a side load


def test_a_slowly_turning_heading_gives_continuous_results():
    """Between neighbouring headings 0.25 degrees apart every result moves by at most a
    Lipschitz bound, except where the failure flags differ (a named failure)."""
    robot = trailing_slave()
    headings = np.radians(np.linspace(-180, 180, 1441))
    step = headings[1] - headings[0]
    for t, theta in ((0.002, 0.0), (0.003, np.radians(30)), (0.004, np.radians(-45))):
        eq = solve_heading(SpatialParams.from_robot(robot), t, theta, headings)
        same = (eq.failures[1:] == eq.failures[:-1]) & ~(
            eq.failures[1:] & int(Failure.NO_SLAVE_EQUILIBRIUM)
        ).astype(bool)
        assert same.mean() > 0.9
        for name in ("traction_margin", "slave_lateral_offset_m", "master_wheel0_normal_N",
                     "slave_offset_m", "master_wheel0_side_force_N"):  # fmt: skip
            values = getattr(eq, name)
            jumps = np.abs(np.diff(values))[same]
            typical = np.nanmax(np.abs(values)) + 1e-3
            assert np.nanmax(jumps) <= 5 * typical * step, name


def _balance(robot, t, theta, heading):
    """Net force and moment on each cart at the solution, from the reported contact forces
    and independently posed loads (master frame)."""
    p = SpatialParams.from_robot(robot)
    eq = solve_heading(p, t, theta, heading)
    m, s = robot.master, robot.slave
    g = robot.gravity_m_s2 * np.array(
        [-np.cos(theta) * np.cos(heading), np.sin(theta), -np.cos(theta) * np.sin(heading)]
    )
    qf = np.array([eq.slave_offset_m, eq.slave_y_m, eq.slave_lateral_offset_m], dtype=float)
    inter = array_interaction(p.master.magnets, p.slave.magnets, qf, slave_rotation(0.0), p.mu0)
    force, tau_f, tau_r = (np.asarray(a).reshape(3) for a in (inter.force, inter.slave_torque,
                                                               inter.master_torque))  # fmt: skip
    # master: contacts in the master frame
    h, w = m.magnet.height_m, m.track_width_m
    wheels = [np.array([m.wheel_x_m, -h, w / 2]), np.array([m.wheel_x_m, -h, -w / 2])]
    skid = np.array([m.skid_x_m, -h, m.skid_z_m])
    contact = [
        (wheels[0], np.array([eq.master_wheel0_traction_N, eq.master_wheel0_normal_N,
                              eq.master_wheel0_side_force_N], dtype=float)),
        (wheels[1], np.array([eq.master_wheel1_traction_N, eq.master_wheel1_normal_N,
                              eq.master_wheel1_side_force_N], dtype=float)),
        (skid, np.array([-m.skid_friction * eq.master_skid_normal_N, eq.master_skid_normal_N,
                         0.0], dtype=float)),
    ]  # fmt: skip
    com = np.array([m.com_x_m, m.com_y_m, m.com_z_m])
    weight = m.mass_kg * g
    f_master = sum(f for _, f in contact) + weight - force
    m_master = sum(np.cross(p_, f) for p_, f in contact) + np.cross(com, weight) + tau_r
    # slave: contacts in the slave frame at Q_f (x' = -x, y' = -y), then into the master frame
    flip = np.diag([-1.0, -1.0, 1.0])
    hf, wf = s.magnet.height_m, s.track_width_m
    n0, n1 = float(eq.slave_wheel0_normal_N), float(eq.slave_wheel1_normal_N)
    ns = float(eq.slave_skid_normal_N)
    contact_f = [
        (np.array([s.wheel_x_m, -hf, wf / 2]), np.array([s.wheel_friction * n0, n0, 0.0])),
        (np.array([s.wheel_x_m, -hf, -wf / 2]), np.array([s.wheel_friction * n1, n1, 0.0])),
        (np.array([s.skid_x_m, -hf, s.skid_z_m]), np.array([s.skid_friction * ns, ns, 0.0])),
        (np.array([s.wheel_x_m, -hf, 0.0]), np.array([0.0, 0.0, float(eq.slave_side_force_N)])),
    ]
    com_f = flip @ np.array([s.com_x_m, s.com_y_m, s.com_z_m])
    weight_f = s.mass_kg * g
    f_slave = sum(flip @ f for _, f in contact_f) + weight_f + force
    m_slave = (
        sum(np.cross(flip @ p_, flip @ f) for p_, f in contact_f)
        + np.cross(com_f, weight_f)
        + tau_f
    )
    return eq, (f_master, m_master), (f_slave, m_slave)


@pytest.mark.parametrize("seed", range(5))
def test_each_cart_is_in_balance_at_the_solution(seed):
    rng = np.random.default_rng(100 + seed)
    robot = random_design(rng, symmetric=False)
    theta, heading = rng.uniform(-1.4, 1.4), rng.uniform(-np.pi, np.pi)
    eq, master, slave = _balance(robot, 0.003, theta, heading)
    assert not eq.failures & int(Failure.NO_SLAVE_EQUILIBRIUM)
    scale = robot.master.mass_kg * 9.81 + abs(float(eq.master_wheel_normal_N))
    for f, mom in (master, slave):
        assert np.all(np.abs(f) <= 1e-10 * scale)
        assert np.all(np.abs(mom) <= 1e-10 * scale * 0.05)


def test_results_are_named_and_finite_where_the_slave_rides():
    eq = solve_heading(SpatialParams.from_robot(trailing_slave()), 0.003, THETAS[:, None],
                       np.radians(np.linspace(0, 180, 7)))  # fmt: skip
    rides = ~(eq.failures & int(Failure.NO_SLAVE_EQUILIBRIUM)).astype(bool)
    assert rides.all()
    for name in ALL_FLOAT_FIELDS:
        if name in ("slave_angle_rad",):
            continue
        value = getattr(eq, name)
        assert value.shape == rides.shape
        if name not in ("traction_margin", "master_wheel0_usage", "master_wheel1_usage"):
            assert np.all(np.isfinite(value[rides])), name


def _arrays_symmetric(robot):
    from upsidedown.design import ArrayMagnet, MagnetRow

    m = robot.master.magnet
    row = tuple(
        ArrayMagnet(y_m=m.height_m, x_m=x, z_m=z, moment_Am2=0.25, direction="-y")
        for x, z in ((-0.01, 0.006), (-0.01, -0.006), (0.012, 0.0), (0.0, 0.0))
    )
    return robot.model_copy(
        update={
            "master": robot.master.model_copy(update={"magnets": row}),
            "slave": robot.slave.model_copy(
                update={"magnet_row": MagnetRow(count=3, pitch_m=0.009, alternate=False)}
            ),
        }
    )


def test_symmetric_arrays_in_the_planar_core_are_the_heading_zero_model():
    """The planar core with an array model (the arrays' in-plane loads) and the
    three-dimensional model at heading 0 agree for arrays symmetric about the centre line."""
    from upsidedown.analysis import make_params

    robot = _arrays_symmetric(trailing_slave())
    t = np.array([0.002, 0.004])[:, None]
    planar = solve_flat(make_params(robot), t, THETAS)
    spatial = solve_heading(SpatialParams.from_robot(robot), t, THETAS, 0.0)
    for name in COMMON:
        _close(getattr(spatial, name), getattr(planar, name), 1e-9)
    assert np.array_equal(spatial.failures & PLANAR_FLAGS, planar.failures)


def test_thick_sheets_at_every_heading_have_a_named_result_everywhere():
    """Random designs on thick sheets, where the slave is pulled off its course: every point
    has an equilibrium or no_slave_equilibrium (NaN forces), none 'not_converged'."""
    rng = np.random.default_rng(42)
    seen_lost = 0
    for k in range(12):
        robot = random_design(rng, symmetric=bool(k % 2))
        t = rng.uniform(0.008, 0.014)
        eq = solve_heading(SpatialParams.from_robot(robot), t, THETAS[:, None],
                           np.radians(np.linspace(-180, 180, 37)))  # fmt: skip
        assert not np.any(eq.failures & int(Failure.NOT_CONVERGED))
        lost = (eq.failures & int(Failure.NO_SLAVE_EQUILIBRIUM)).astype(bool)
        seen_lost += int(lost.sum())
        assert np.all(np.isnan(eq.traction_margin[lost]))
        assert np.all(np.isfinite(eq.slave_lateral_offset_m[~lost]))
        assert np.all(np.abs(eq.slave_virtual_force_N[~lost]) < 1e-9)
    assert seen_lost > 0  # the scan reaches the edge of the slave's equilibrium
