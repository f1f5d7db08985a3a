"""Magnet arrays of point dipoles (docs/model.md, "Heading and the lateral direction
(three-dimensional model)"): the summed force is minus the gradient of the summed energy, the
torque minus its derivative with respect to a rotation, the master's torque from the
angular-momentum balance equals the direct sum, and an array whose magnets sit at one point is
the single magnet of the summed moment."""

from __future__ import annotations

import numpy as np
import pytest

from upsidedown.design import ArrayMagnet, prototype
from upsidedown.magnetics import dipole_force, dipole_torque
from upsidedown.spatial import (
    MagnetSet,
    SpatialParams,
    array_energy,
    array_interaction,
    slave_rotation,
    solve_heading,
)


def _random_set(rng, count, spread=0.01):
    positions = rng.uniform(-spread, spread, (count, 3))
    moments = rng.normal(0, 0.5, (count, 3))
    return MagnetSet(positions, moments)


def _rotation_about(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


@pytest.mark.parametrize("seed", range(5))
def test_array_force_is_minus_the_energy_gradient(seed):
    rng = np.random.default_rng(seed)
    master, slave = _random_set(rng, 3), _random_set(rng, 4, 0.008)
    offset = np.array([rng.uniform(-0.01, 0.01), -0.03, rng.uniform(-0.01, 0.01)])
    rot = slave_rotation(rng.uniform(-1, 1))
    force = array_interaction(master, slave, offset, rot).force
    h = 1e-7
    grad = np.array([
        (array_energy(master, slave, offset + h * e, rot)
         - array_energy(master, slave, offset - h * e, rot)) / (2 * h)
        for e in np.eye(3)
    ])  # fmt: skip
    assert np.allclose(force, -grad, rtol=1e-6, atol=1e-9 * np.abs(force).max())


@pytest.mark.parametrize("seed", range(5))
def test_array_torque_is_minus_the_energy_derivative_of_a_rotation(seed):
    """Turning the slave by a small angle about an axis through its reference point changes
    the energy by minus the torque about that axis times the angle."""
    rng = np.random.default_rng(10 + seed)
    master, slave = _random_set(rng, 2), _random_set(rng, 3, 0.008)
    offset = np.array([0.004, -0.025, -0.003])
    rot = slave_rotation(0.3)
    torque = array_interaction(master, slave, offset, rot).slave_torque
    h = 1e-6
    for axis in np.eye(3):
        up = array_energy(master, slave, offset, _rotation_about(axis, h) @ rot)
        down = array_energy(master, slave, offset, _rotation_about(axis, -h) @ rot)
        assert np.isclose(torque @ axis, -(up - down) / (2 * h), rtol=1e-6,
                          atol=1e-9 * np.abs(torque).max())  # fmt: skip


def test_master_torque_equals_the_direct_sum_over_pairs():
    rng = np.random.default_rng(4)
    master, slave = _random_set(rng, 3), _random_set(rng, 2, 0.008)
    offset = np.array([0.003, -0.022, 0.002])
    rot = slave_rotation(-0.4)
    inter = array_interaction(master, slave, offset, rot)
    direct = np.zeros(3)
    for pk, mk in zip(master.positions, master.moments, strict=True):
        for pj, mj in zip(slave.positions, slave.moments, strict=True):
            centre, mj_m = offset + rot @ pj, rot @ mj
            # the slave's field acting on the master magnet, about the master's reference
            on_master = dipole_force(mj_m, mk, pk - centre)
            direct += dipole_torque(mj_m, mk, pk - centre) + np.cross(pk, on_master)
    assert np.allclose(inter.master_torque, direct, rtol=1e-10, atol=1e-15)


def test_array_at_one_point_is_the_single_magnet_of_the_summed_moment():
    """Three master magnets and two slave magnets at the reference points, moments adding to
    the prototype's: the same results as the single magnets, at every heading."""
    robot = prototype()
    m = robot.master.magnet.moment_Am2
    master_array = tuple(
        ArrayMagnet(y_m=robot.master.magnet.height_m, moment_Am2=share * m, direction="-y")
        for share in (0.5, 0.3, 0.2)
    )
    slave_array = tuple(
        ArrayMagnet(y_m=robot.slave.magnet.height_m, moment_Am2=share * m, direction="+y")
        for share in (0.6, 0.4)
    )
    arrays = robot.model_copy(
        update={
            "master": robot.master.model_copy(update={"magnets": master_array}),
            "slave": robot.slave.model_copy(update={"magnets": slave_array}),
        }
    )
    headings = np.radians(np.linspace(0, 180, 7))
    theta = np.radians([-90, -30, 0, 45])[:, None]
    single = solve_heading(SpatialParams.from_robot(robot), 0.003, theta, headings)
    array = solve_heading(SpatialParams.from_robot(arrays), 0.003, theta, headings)
    assert np.array_equal(single.failures, array.failures)
    # the arrays' bare magnets have the size their moments need, the single magnet its recorded
    # 13.5 x 6.7 mm cylinder: the forces agree, the clearances need not
    sizes = {"magnet_clearance_m", "sheet_clearance_m"}
    for name, value in single.as_dict().items():
        if value.dtype.kind == "f" and name not in sizes:
            other = array.as_dict()[name]
            assert np.allclose(value, other, rtol=1e-10, atol=1e-13, equal_nan=True), name


def test_an_array_of_one_magnet_at_the_reference_point_is_the_single_magnet():
    robot = prototype()
    one = (ArrayMagnet(y_m=robot.master.magnet.height_m, moment_Am2=0.995, direction="-y"),)
    arrays = robot.model_copy(update={"master": robot.master.model_copy(update={"magnets": one})})
    p_single, p_array = SpatialParams.from_robot(robot), SpatialParams.from_robot(arrays)
    assert np.allclose(p_single.master.magnets.moments, p_array.master.magnets.moments)
    assert np.allclose(p_single.master.magnets.positions, p_array.master.magnets.positions)


def test_halbach_angle_points_the_moment():
    robot = prototype()
    row = (
        ArrayMagnet(y_m=0.008, x_m=-0.01, angle_deg=180.0),
        ArrayMagnet(y_m=0.008, x_m=0.0, angle_deg=90.0),
        ArrayMagnet(y_m=0.008, x_m=0.01, direction="+y"),
    )
    arrays = robot.model_copy(update={"master": robot.master.model_copy(update={"magnets": row})})
    moments = SpatialParams.from_robot(arrays).master.magnets.moments
    assert np.allclose(moments / 0.995, [[0, -1, 0], [1, 0, 0], [0, 1, 0]], atol=1e-15)
    positions = SpatialParams.from_robot(arrays).master.magnets.positions
    assert np.allclose(positions[:, 0], [-0.01, 0.0, 0.01])
    assert np.allclose(positions[:, 1], 0.0)  # y_m = the reference height
