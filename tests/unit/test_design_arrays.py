"""Magnet arrays in design files: ``[[cart.magnets]]`` tables and ``[cart.magnet_row]``,
written and read back; designs without them load and solve exactly as before."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest

from upsidedown.analysis import make_params
from upsidedown.design import ArrayMagnet, MagnetRow, prototype
from upsidedown.io import DesignError, design_from_dict, design_to_toml
from upsidedown.spatial import SpatialParams, single_magnet, solve_heading
from upsidedown.spatial.params import has_arrays, row_magnets
from upsidedown.statics import Params, solve_flat


def _with(robot, **carts):
    return robot.model_copy(
        update={
            name: getattr(robot, name).model_copy(update=change) for name, change in carts.items()
        }
    )


def test_array_tables_round_trip_through_toml():
    robot = prototype()
    row = tuple(
        ArrayMagnet(y_m=0.008, x_m=x, z_m=0.002 * i, moment_Am2=0.3, angle_deg=90.0 * i)
        for i, x in enumerate((-0.01, 0.0, 0.01))
    )
    arrays = _with(robot, master={"magnets": row}, slave={"magnet_row": MagnetRow(count=3)})
    text = design_to_toml(arrays)
    assert text.count("[[master.magnets]]") == 3 and "y_m = 0.008" in text
    assert "[slave.magnet_row]" in text
    assert design_from_dict(tomllib.loads(text)) == arrays


def test_a_design_file_without_arrays_loads_and_solves_as_before():
    robot = prototype()
    assert design_from_dict(tomllib.loads(design_to_toml(robot))) == robot
    assert not has_arrays(robot)
    assert make_params(robot).magnetic_model is None  # the planar core's own dipoles
    theta = np.radians(np.linspace(-90, 90, 7))
    a = solve_flat(make_params(robot), 0.003, theta)
    b = solve_flat(Params.from_robot(robot), 0.003, theta)
    for name, value in a.as_dict().items():
        assert np.array_equal(value, b.as_dict()[name], equal_nan=True), name


def test_array_magnet_height_is_y_m():
    data = {"master": {"magnets": [{"y_m": 0.009, "x_m": 0.01, "direction": "-y"}]}}
    robot = design_from_dict(data)
    assert robot.master.magnets[0].y_m == 0.009
    with pytest.raises(DesignError, match="give y_m only"):
        design_from_dict({"master": {"magnets": [{"y_m": 0.009, "height_m": 0.01}]}})
    with pytest.raises(DesignError, match="magnets"):
        design_from_dict({"master": {"magnets": [{"y_m": 0.009, "direction": "+x"}]}})


def test_a_row_of_one_is_the_single_magnet_and_padding_exerts_nothing():
    one = row_magnets(1, 0.02, 0.995, -1.0)
    single = single_magnet(0.995, -1.0)
    assert np.array_equal(one.positions, single.positions)
    assert np.array_equal(one.moments, single.moments)
    robot = prototype().replace(**{"slave.wheel_x_m": 0.02, "slave.skid_x_m": -0.02})
    counts = np.array([[1.0], [2.0], [3.0]])
    batch = row_magnets(counts, 0.012, 0.995, -1.0)
    p = SpatialParams.from_robot(robot, master_magnets=batch)
    together = solve_heading(p, 0.003, 0.0, np.radians([0.0, 60.0, 120.0]))
    for i, count in enumerate((1, 2, 3)):
        alone = _with(robot, master={"magnet_row": MagnetRow(count=count, pitch_m=0.012)})
        eq = solve_heading(SpatialParams.from_robot(alone), 0.003, 0.0, np.radians([0.0, 60, 120]))
        assert np.allclose(together.traction_margin[i], eq.traction_margin, rtol=1e-12,
                           atol=1e-13, equal_nan=True)  # fmt: skip


def test_finite_magnets_refuse_arrays_by_name():
    arrays = _with(prototype(), master={"magnet_row": MagnetRow(count=2)})
    with pytest.raises(ValueError, match="finite-magnet model covers one magnet a cart"):
        make_params(arrays, "finite")
