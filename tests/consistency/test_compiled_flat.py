"""The whole flat solve in one compiled loop (``statics.compiled_flat``) against the NumPy
path, field by field and to the last bit: random designs, ramps of every kind (diverging,
converging, ending under the robot), magnet rows, a motor's torque limit, batches of every
shape; and a design changed in place after a solve is solved anew, not from a kept plan. The
bent solve's loop (``statics.compiled_bent``) against the NumPy path within the search's
tolerance (``compiled_checks.assert_close``).

Skipped where Numba is not installed (the ``fast`` extra).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from compiled_checks import assert_close, assert_same, travel_per_q

import upsidedown as ud
from upsidedown.conditions import Failure
from upsidedown.design import MagnetRow
from upsidedown.statics import compiled
from upsidedown.statics.compiled_bent import solve_cylinder_compiled
from upsidedown.statics.compiled_flat import solve_flat_compiled

pytest.importorskip("numba")


def numpy_path(monkeypatch, params, *args):
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numpy")
    try:
        return ud.solve_flat(params, *args)
    finally:
        monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numba")


def compiled_path(monkeypatch, params, thickness, theta, travel=0.0, gamma=0.0, length=np.inf):
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numba")
    solved = solve_flat_compiled(params, thickness, theta, travel, gamma, length)
    assert solved is not None  # the compiled loop ran
    return solved


def both(monkeypatch, params, *args):
    want = numpy_path(monkeypatch, params, *args)
    got = compiled_path(monkeypatch, params, *args)
    assert_same(want, got)
    assert_same(want, ud.solve_flat(params, *args))  # the public solve takes it
    return want


def random_design(rng, n, robot=None):
    return ud.Params.from_robot(
        robot or ud.prototype(),
        magnet_moment=rng.uniform(0.2, 2.0, n),
        slave_mass=rng.uniform(0.01, 1.0, n),
        slave_wheel_friction=rng.uniform(0.05, 1.2, n),
        master_wheel_friction=rng.uniform(0.2, 1.0, n),
        master_com_x=rng.uniform(-0.03, 0.03, n),
    )


@pytest.mark.parametrize("seed", [0, 1])
def test_random_designs_on_ramps_give_the_same_bits(monkeypatch, seed):
    rng = np.random.default_rng(seed)
    n = 6000
    robot = ud.prototype().model_copy(update={"motor_torque_limit_Nm": 0.02})
    params = random_design(rng, n, robot)
    gamma = rng.uniform(-0.6, 0.6, n)
    gamma[::7] = 0.0  # flat points among the ramps
    length = np.where(rng.random(n) < 0.5, np.inf, rng.uniform(0.0, 0.05, n))
    args = (rng.uniform(0.0, 0.02, n), rng.uniform(-np.pi, np.pi, n),
            rng.uniform(-0.1, 0.1, n), gamma, length)  # fmt: skip
    failures = np.asarray(both(monkeypatch, params, *args).failures)
    assert (failures == 0).any()
    for failure in (Failure.NO_SLAVE_EQUILIBRIUM, Failure.SLAVE_WHEEL_LIFTED, Failure.WHEEL_SLIP,
                    Failure.MOTOR_TORQUE, Failure.SHEETS_MEET, Failure.MAGNETS_TOUCH):  # fmt: skip
        assert (failures & int(failure)).any(), failure


def test_a_sheet_that_is_flat_everywhere_gives_the_same_bits(monkeypatch):
    # no ramp anywhere: the clearances take the aligned boxes' gap (rectangle_gap's shortcut)
    rng = np.random.default_rng(5)
    n = 3000
    params = random_design(rng, n)
    both(monkeypatch, params, rng.uniform(0.0, 0.01, n), rng.uniform(-np.pi, np.pi, n))
    # one point on a tiny ramp turns the shortcut off for the whole batch
    gamma = np.zeros(n)
    gamma[17] = 1e-9
    both(monkeypatch, params, rng.uniform(0.0, 0.01, n), rng.uniform(-np.pi, np.pi, n), 0.0,
         gamma)  # fmt: skip


def test_magnet_rows_and_arrays_give_the_same_bits(monkeypatch):
    base = ud.prototype()
    row = MagnetRow(count=3, pitch_m=0.012)
    robot = base.model_copy(update={
        "master": base.master.model_copy(update={"magnet_row": row}),
        "slave": base.slave.model_copy(update={"magnet_row": MagnetRow(count=2, pitch_m=0.02)}),
    })  # fmt: skip
    params = ud.Params.from_robot(robot)
    assert params.magnet_bodies.master.x.shape[-1] == 3
    theta = np.linspace(-np.pi, np.pi, 41)
    both(monkeypatch, params, np.linspace(0.0, 0.01, 11)[:, None], theta)
    both(monkeypatch, params, 0.004, theta, 0.02, np.linspace(-0.4, 0.4, 41), 0.03)


@pytest.mark.parametrize(
    "thickness, theta",
    [
        (0.003, 0.2),  # one point
        (np.zeros(0), 0.0),  # no point
        ([0.002, 0.004], [[0.0], [1.0], [-1.5]]),  # lists, broadcast to (3, 2)
        (np.linspace(0.001, 0.006, 4)[:, None], np.linspace(-1.5, 1.5, 5)),
    ],
)
def test_batches_of_every_shape_give_the_same_bits(monkeypatch, thickness, theta):
    params = ud.Params.from_robot(ud.prototype())
    both(monkeypatch, params, thickness, theta)
    # designs on their own axis, broadcast against the sheet and the gravity
    designs = ud.Params.from_robot(
        ud.prototype(), magnet_moment=np.linspace(0.4, 1.4, 3)[:, None, None]
    )
    both(monkeypatch, designs, np.linspace(0.001, 0.006, 4)[:, None], np.linspace(-1.5, 1.5, 5))


def test_a_design_changed_in_place_is_solved_anew(monkeypatch):
    params = ud.Params.from_robot(ud.prototype(), magnet_moment=np.array([0.9, 1.0]))
    with pytest.raises(ValueError, match="read-only"):  # from_robot's arrays are its own
        params.master.moment[...] = 0.3
    # a design built by hand may share an array that changes after a solve
    moment = np.array([0.9, 1.0])
    master = dataclasses.replace(params.master, moment=moment)
    params = dataclasses.replace(params, master=master)
    first = compiled_path(monkeypatch, params, 0.003, 0.5)
    moment[...] = 0.3
    again = both(monkeypatch, params, 0.003, 0.5)
    assert not np.array_equal(np.asarray(first.slave_position), np.asarray(again.slave_position))


def test_other_magnetic_models_are_left_to_the_numpy_path(monkeypatch):
    params = ud.Params.from_robot(ud.prototype())
    model = ud.magnetics.DipoleModel(2.0, 2.0, params.mu0)
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numba")
    assert (
        solve_flat_compiled(params.with_magnetic_model(model), 0.003, 0.0, 0.0, 0.0, np.inf) is None
    )
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numpy")
    assert solve_flat_compiled(params, 0.003, 0.0, 0.0, 0.0, np.inf) is None


def bent_both(monkeypatch, params, thickness, theta, radius, concave):
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numpy")
    want = ud.solve_cylinder(params, thickness, theta, radius, concave)
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numba")
    got = solve_cylinder_compiled(params, thickness, theta, radius, concave)
    assert got is not None  # the compiled loop ran
    per_q = travel_per_q(params, thickness, radius, concave)
    assert_close(want, got, per_q)
    assert_close(want, ud.solve_cylinder(params, thickness, theta, radius, concave), per_q)
    return want


@pytest.mark.parametrize("concave", [True, False])
def test_bent_solves_of_every_shape_agree_within_the_search_tolerance(monkeypatch, concave):
    params = ud.Params.from_robot(ud.prototype())
    theta = np.linspace(-np.pi, np.pi, 37)
    bent_both(monkeypatch, params, 0.003, 0.2, 0.3, concave)  # one point
    bent_both(monkeypatch, params, 0.003, 0.2, 0.3, concave)  # again: the kept tables
    bent_both(monkeypatch, params, 0.003, 0.2, 0.5, concave)  # another radius: its own
    bent_both(monkeypatch, params, np.zeros(0), 0.0, 0.3, concave)  # no point
    grid = bent_both(monkeypatch, params, np.linspace(0.0005, 0.01, 6)[:, None], theta,
                     np.linspace(0.05, 1.0, 5)[:, None, None], concave)  # fmt: skip
    failures = np.asarray(grid.failures)
    assert (failures == 0).any() and (failures != 0).any()
    designs = ud.Params.from_robot(
        ud.prototype(), magnet_moment=np.linspace(0.4, 1.4, 3)[:, None], slave_mass=[0.05, 0.2]
    )
    bent_both(monkeypatch, designs, 0.004, theta[:, None, None], 0.2, concave)


def test_magnet_rows_on_a_bend_agree_within_the_search_tolerance(monkeypatch):
    base = ud.prototype()
    robot = base.model_copy(update={
        "master": base.master.model_copy(update={"magnet_row": MagnetRow(count=3, pitch_m=0.012)}),
    })  # fmt: skip
    params = ud.Params.from_robot(robot)
    theta = np.linspace(-np.pi, np.pi, 41)
    for concave in (True, False):
        bent_both(monkeypatch, params, np.linspace(0.001, 0.01, 7)[:, None], theta, 0.15, concave)


def test_a_batch_the_numpy_path_solves_builds_no_plan(monkeypatch):
    from upsidedown.statics import compiled_flat

    def refuse(*_):
        raise AssertionError("a plan was built for a batch the NumPy path solves")

    monkeypatch.setattr(compiled_flat, "DesignPlan", refuse)
    monkeypatch.setattr(compiled_flat, "_BY_OBJECT", {})
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numpy")
    params = ud.Params.from_robot(ud.prototype())
    assert np.asarray(ud.solve_flat(params, 0.003, 0.2).slave_position).shape == ()
    assert np.asarray(ud.solve_cylinder(params, 0.003, 0.2, 0.3).slave_position).shape == ()
    monkeypatch.delenv(compiled.KERNEL_VARIABLE)
    monkeypatch.setattr(compiled, "_LOADED", False)  # not loaded: a small batch takes NumPy
    assert not compiled_flat.takes_compiled(params, (compiled.COMPILED_MIN_POINTS - 1,))
    ud.solve_flat(params, np.full(10, 0.003), 0.2)
