"""The batched three-dimensional solver against the independent one-point reference
(``upsidedown.spatial.reference``: SciPy ``root`` and ``linprog``) on random points, and the
most favourable split against a brute-force scan."""

from __future__ import annotations

import numpy as np
import pytest
from spatial_designs import random_design

from upsidedown.conditions import Failure
from upsidedown.design import ArrayMagnet
from upsidedown.spatial import SpatialParams, most_favourable_split, solve_heading
from upsidedown.spatial.reference import reference_point


def _with_arrays(robot, rng):
    """An asymmetric master row and a slave pair, moments of the single magnets in total."""
    m = robot.master.magnet
    xs = rng.uniform(-0.012, 0.012, 3)
    master = tuple(
        ArrayMagnet(
            y_m=m.height_m + rng.uniform(-0.001, 0.001),
            x_m=x,
            z_m=rng.uniform(-5e-3, 5e-3),
            moment_Am2=m.moment_Am2 / 3,
            direction="-y",
        )
        for x in xs
    )
    s = robot.slave.magnet
    slave = tuple(
        ArrayMagnet(y_m=s.height_m, x_m=x, z_m=z, moment_Am2=s.moment_Am2 / 2, direction="+y")
        for x, z in ((-0.006, 0.002), (0.006, -0.001))
    )
    return robot.model_copy(
        update={
            "master": robot.master.model_copy(update={"magnets": master}),
            "slave": robot.slave.model_copy(update={"magnets": slave}),
        }
    )


@pytest.mark.parametrize("seed", range(12))
def test_batched_agrees_with_the_reference_on_random_points(seed):
    rng = np.random.default_rng(1000 + seed)
    robot = random_design(rng, symmetric=seed % 2 == 0)
    if seed % 3 == 0:
        robot = _with_arrays(robot, rng)
    p = SpatialParams.from_robot(robot)
    t = rng.uniform(0.001, 0.006)
    theta, heading = rng.uniform(-np.pi / 2, np.pi / 2), rng.uniform(-np.pi, np.pi)
    eq = solve_heading(p, t, theta, heading)
    ref = reference_point(p, t, theta, heading)
    assert not eq.failures & int(Failure.NO_SLAVE_EQUILIBRIUM)
    assert ref.converged
    assert abs(float(eq.slave_offset_m) - ref.sx) <= 1e-10
    assert abs(float(eq.slave_lateral_offset_m) - ref.sz) <= 1e-10
    scale = max(1.0, abs(float(eq.master_wheel_normal_N)))
    pairs = [
        (eq.slave_wheel0_normal_N, ref.slave_normals[0]),
        (eq.slave_wheel1_normal_N, ref.slave_normals[1]),
        (eq.slave_skid_normal_N, ref.slave_normals[2]),
        (eq.slave_side_force_N, ref.slave_side_force),
        (eq.master_wheel0_normal_N, ref.master_normals[0]),
        (eq.master_wheel1_normal_N, ref.master_normals[1]),
        (eq.master_skid_normal_N, ref.master_normals[2]),
        (eq.master_wheel0_traction_N, ref.master_tractions[0]),
        (eq.master_wheel1_traction_N, ref.master_tractions[1]),
        (eq.master_side_force_N, ref.master_side_force),
    ]
    for batched, reference in pairs:
        assert abs(float(batched) - reference) <= 1e-9 * scale
    if np.isfinite(eq.traction_margin):
        assert abs(float(eq.traction_margin) - ref.margin) <= 1e-8


def test_the_batch_is_the_points_one_by_one():
    rng = np.random.default_rng(5)
    robot = random_design(rng, symmetric=False)
    p = SpatialParams.from_robot(robot)
    theta = rng.uniform(-1.5, 1.5, 6)
    heading = rng.uniform(-3, 3, 6)
    together = solve_heading(p, 0.003, theta, heading)
    for i in range(6):
        alone = solve_heading(p, 0.003, theta[i], heading[i])
        assert np.isclose(
            together.traction_margin[i], alone.traction_margin, rtol=0, atol=1e-12, equal_nan=True
        )
        assert together.failures[i] == alone.failures


@pytest.mark.parametrize("seed", range(20))
def test_most_favourable_split_matches_a_brute_force_scan(seed):
    rng = np.random.default_rng(seed)
    t0, t1 = rng.normal(0, 1, 2)
    n0, n1 = rng.uniform(0.5, 3, 2)
    side = rng.normal(0, 2)
    mu, mus = rng.uniform(0.4, 1.0), rng.uniform(0.3, 1.0)
    split = most_favourable_split(t0, t1, n0, n1, side, mu, mus)
    l0 = np.linspace(-6, 6, 400_001)
    worst = np.maximum(np.hypot(t0 / mu, l0 / mus) / n0, np.hypot(t1 / mu, (side - l0) / mus) / n1)
    assert float(split.usage) <= worst.min() + 1e-12
    assert float(split.usage) >= worst.min() - 1e-4  # the scan's resolution
    u_at = max(
        np.hypot(t0 / mu, float(split.side0) / mus) / n0,
        np.hypot(t1 / mu, float(split.side1) / mus) / n1,
    )
    assert abs(u_at - float(split.usage)) <= 1e-12 * max(1.0, u_at)
    assert abs(float(split.side0 + split.side1) - side) <= 1e-12
