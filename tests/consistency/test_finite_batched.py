"""Finite magnets in the batched core: a batch gives every point what it gets on its own.

The equilibrium search evaluates only the points still iterating, through
``FiniteMagnetModel.take`` (the statics' point evaluator).
 Truths used: the same design solved
alone, point by point; the whole-batch evaluation the core falls back to for models it cannot
restrict to a subset; the model's own interaction on the whole batch.

A coarse table (a small grid, Magpylib mesh level 1) in a folder of its own keeps this fast:
what is checked is the bookkeeping of the batch, not the table's accuracy.
"""

import os
import stat

import numpy as np
import pytest

from upsidedown.design import prototype
from upsidedown.magnetics import finite
from upsidedown.magnetics.finite import FiniteMagnetModel, TableSpec, finite_model
from upsidedown.statics import Params, solve_cylinder, solve_flat

SPEC = TableSpec(n_psi=21, n_w=9, n_delta=7, mesh_level=1)
ROBOT = prototype()
rng = np.random.default_rng(11)
SLAVE_MASS = rng.uniform(0.05, 0.4, (5, 1))
MOMENT = rng.uniform(0.6, 1.2, (5, 1))
THETA = np.radians(np.array([-90.0, -40.0, 0.0, 35.0, 90.0]))


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return finite.TableCache(tmp_path_factory.mktemp("upsidedown-cache-batched"))


def params_for(cache, **overrides) -> Params:
    params = Params.from_robot(ROBOT, **overrides)
    return params.with_magnetic_model(finite_model(ROBOT, params, SPEC, cache))


SOLVES = {
    "ramp": lambda p, theta: solve_flat(p, 0.003, theta, 0.015, np.radians(12.0)),
    "flat": lambda p, theta: solve_flat(p, 0.002, theta),
    "concave": lambda p, theta: solve_cylinder(p, 0.003, theta, 0.3),
    "convex": lambda p, theta: solve_cylinder(p, 0.003, theta, 0.3, concave=False),
}


def assert_same(batch, point, index):
    for key, value in batch.as_dict().items():
        np.testing.assert_array_equal(value[index], getattr(point, key), err_msg=key)


@pytest.mark.parametrize("surface", sorted(SOLVES))
def test_batch_equals_points_solved_alone(cache, surface):
    solve = SOLVES[surface]
    batch = solve(params_for(cache, slave_mass=SLAVE_MASS, magnet_moment=MOMENT), THETA)
    assert batch.shape == (SLAVE_MASS.size, THETA.size)
    assert batch.ok.any() and batch.converged.any()
    for i in range(SLAVE_MASS.size):
        alone = params_for(cache, slave_mass=SLAVE_MASS[i, 0], magnet_moment=MOMENT[i, 0])
        for j in range(THETA.size):
            assert_same(batch, solve(alone, THETA[j]), (i, j))


class _Counted:
    """A finite model behind an unknown type, counting the poses it is asked about; with
    ``take=False`` it cannot be restricted (the core then evaluates the whole batch)."""

    def __init__(self, model: FiniteMagnetModel, take: bool, counter: list[int]):
        self.model, self.counter = model, counter
        self.touching = model.touching
        if take:
            self.take = lambda index, shape: _Counted(model.take(index, shape), True, counter)

    def interaction(self, rx, ry, phi):
        self.counter[0] += np.broadcast(rx, ry, phi).size
        return self.model.interaction(rx, ry, phi)


@pytest.mark.parametrize("surface", sorted(SOLVES))
def test_subset_evaluation_equals_whole_batch(cache, surface):
    params = params_for(cache, slave_mass=SLAVE_MASS, magnet_moment=MOMENT)
    theta = np.linspace(-np.pi / 2, np.pi / 2, 13)
    results, counts = [], []
    for take in (True, False):
        counter = [0]
        model = _Counted(params.magnetic_model, take, counter)
        results.append(SOLVES[surface](params.with_magnetic_model(model), theta))
        counts.append(counter[0])
    subset, whole = results
    for key, value in subset.as_dict().items():
        np.testing.assert_array_equal(value, getattr(whole, key), err_msg=key)
    assert counts[0] < counts[1]  # only the points still iterating are evaluated


def test_take_picks_the_points_of_the_batch(cache):
    model = params_for(cache, master_moment=MOMENT, slave_moment=MOMENT.T).magnetic_model
    shape = (MOMENT.size, MOMENT.size)
    r = rng.uniform(0.012, 0.03, shape)
    psi = rng.uniform(-0.8, 0.8, shape)
    poses = r * np.sin(psi), -r * np.cos(psi), np.pi + rng.uniform(-0.3, 0.3, shape)
    full = [a.ravel() for a in model.interaction(*poses)]
    index = np.array([0, 3, 7, 8, 24, 12])
    part = model.take(index, shape).interaction(*(a.ravel()[index] for a in poses))
    for got, want in zip(part, full, strict=True):
        np.testing.assert_array_equal(got, want[index])
    flat = model.take(np.arange(r.size), shape)  # a flattened batch restricts like a 1-D one
    again = flat.take(index, (r.size,)).interaction(*(a.ravel()[index] for a in poses))
    for got, want in zip(again, part, strict=True):
        np.testing.assert_array_equal(got, want)
    for one in (0.9, [[0.9]]):  # one moment (of any shape) stays one value
        single = params_for(cache, magnet_moment=np.array(one)).magnetic_model.take(index, shape)
        assert single.master_moment.shape == () and single.slave_moment.shape == ()


def test_take_shares_the_fallback_warning(cache, caplog):
    model = params_for(cache).magnetic_model
    view = model.take(np.arange(1), (1,))
    tilted = (np.array([0.0]), np.array([-0.02]), np.array([np.pi + 1.2]))  # beyond the table
    with caplog.at_level("WARNING", logger="upsidedown.magnetics.finite"):
        view.interaction(*tilted)
        model.interaction(*tilted)
        view.take(np.arange(1), (1,)).interaction(*tilted)
    warnings = [r for r in caplog.records if "beyond the force table" in r.getMessage()]
    assert len(warnings) == 1  # once per model, its views included


def test_cache_file_has_normal_permissions(tmp_path):
    folder = tmp_path / "cache"
    mask = os.umask(0)
    os.umask(mask)
    values = np.arange(12.0).reshape(2, 2, 3)
    path = folder / "force-table-x.npz"
    finite.cache.save_table(path, values)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask  # not mkstemp's 0600
    with np.load(path) as data:
        np.testing.assert_array_equal(data["values"], values)
    assert sorted(p.name for p in folder.iterdir()) == [path.name]  # no temporary file left


def test_one_moment_of_batch_shape(cache):
    """A moment given as a (1, 1) array (one design of a batch) broadcasts like a scalar."""
    thickness = np.array([[0.002], [0.004]])
    one = solve_flat(params_for(cache, magnet_moment=np.array([[0.9]])), thickness, THETA)
    scalar = solve_flat(params_for(cache, magnet_moment=0.9), thickness, THETA)
    assert one.shape == scalar.shape == (2, THETA.size)
    for key, value in one.as_dict().items():
        np.testing.assert_array_equal(value, getattr(scalar, key), err_msg=key)
