"""The compiled finite-magnet flat solve (``statics.compiled_finite_flat``) and search
(``statics.compiled_finite``, with NumPy's contact forces) against the NumPy path, on random
batches of flat sheets: positions, forces, flags, convergence and NaNs; ramps, poses inside
the force table's boundary (searched again by the NumPy path), touching magnets, slaves
tilted beyond the table, points without an equilibrium.

Stated agreement (the compiled arctangent, logarithm and spline sums round differently from
NumPy's): positions within 1e-12 m, every other number within 1e-9 of its field's largest
value (a force: or of the largest magnetic force; the virtual force at the root is ~0),
the flags, convergence and NaNs the same; the Illinois steps the same for most points (how
many a point takes to reach the tolerance follows the last bits).

The whole solve searches 16 points side by side (``statics.compiled_finite_lanes``): its
results are the one-point compiled search's to the last bit, and ordinary points do not fall
back to the one-point search.

Skipped where Numba is not installed (the ``fast`` extra).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import upsidedown as ud
from upsidedown.conditions import Failure
from upsidedown.magnetics.finite import TableCache, TableSpec, finite_model
from upsidedown.statics import (
    compiled,
    compiled_finite,
    compiled_lanes,
    compiled_points,
)
from upsidedown.statics import solve as solve_module
from upsidedown.statics.tracks import flat_track

pytest.importorskip("numba")

SPEC = TableSpec(n_psi=21, n_w=9, n_delta=7, mesh_level=1)
ROBOT = ud.prototype()


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return TableCache(tmp_path_factory.mktemp("upsidedown-cache-compiled-finite"))


def random_params(cache, rng, n):
    params = ud.Params.from_robot(
        ROBOT,
        magnet_moment=rng.uniform(0.3, 2.0, n),
        slave_mass=rng.uniform(0.01, 1.0, n),
        slave_wheel_friction=rng.uniform(0.05, 1.2, n),
        master_com_x=rng.uniform(-0.03, 0.03, n),
    )
    return params.with_magnetic_model(finite_model(ROBOT, params, SPEC, cache))


def solve(monkeypatch, kernel, params, *args):
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, kernel)
    return ud.solve_flat(params, *args)


def assert_agree(want, got):
    """The stated agreement, field by field."""
    force = np.nanmax(np.abs(np.asarray(want.magnetic_force_y_N)), initial=0.0)
    for field in dataclasses.fields(want):
        a, b = (np.asarray(getattr(e, field.name)) for e in (want, got))
        assert b.shape == a.shape and b.dtype == a.dtype, field.name
        if field.name == "iterations":
            # the steps to the tolerance follow the last bits: most counts the same
            assert a.size == 0 or np.mean(b == a) >= 0.7, field.name
        elif a.dtype.kind != "f":
            np.testing.assert_array_equal(b, a, err_msg=field.name)
        else:
            np.testing.assert_array_equal(np.isnan(b), np.isnan(a), err_msg=field.name)
            size = max(np.nanmax(np.abs(a), initial=0.0), force if field.name.endswith("N") else 0)
            tol = 1e-12 if field.name in ("slave_position", "slave_offset_m") else 1e-9 * size
            np.testing.assert_allclose(b, a, rtol=0, atol=tol, err_msg=field.name)


@pytest.fixture
def counted(monkeypatch):
    """Counts the compiled whole solves, the compiled searches (``solve.ride``) and the
    points the NumPy path searched again."""
    calls = {"whole": 0, "search": 0, "again": 0}
    whole, search = solve_module.solve_flat_finite, solve_module.finite_search
    again = compiled_finite.search_equilibrium

    def counting_whole(*args):
        out = whole(*args)
        calls["whole"] += out is not None
        return out

    def counting_search(*args, **kwargs):
        out = search(*args, **kwargs)
        calls["search"] += out is not None
        return out

    def counting_again(ev, *args):
        calls["again"] += ev.size
        return again(ev, *args)

    monkeypatch.setattr(solve_module, "solve_flat_finite", counting_whole)
    monkeypatch.setattr(solve_module, "finite_search", counting_search)
    monkeypatch.setattr(compiled_finite, "search_equilibrium", counting_again)
    return calls


def searched(monkeypatch, params, thickness, theta):
    """The compiled search and NumPy's contact forces (``solve.ride``), where the whole
    solve leaves a batch."""
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numba")
    return solve_module.ride(params, flat_track(params, thickness, 0.0, 0.0), theta)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_flat_batches(monkeypatch, cache, counted, seed):
    rng = np.random.default_rng(seed)
    n = 1500
    params = random_params(cache, rng, n)
    thickness = rng.uniform(0.0005, 0.008, n)
    theta = rng.uniform(-np.pi / 2, np.pi / 2, n)
    want = solve(monkeypatch, "numpy", params, thickness, theta)
    got = solve(monkeypatch, "numba", params, thickness, theta)
    assert counted == {"whole": 1, "search": 0, "again": 0}  # the whole solve compiled
    assert_agree(want, got)
    assert_agree(want, searched(monkeypatch, params, thickness, theta))
    assert counted["search"] == 1
    failures = np.asarray(want.failures)
    assert (failures == 0).any() and (failures != 0).any()  # both kinds in the batch


def assert_same_bits(want, got):
    for field in dataclasses.fields(want):
        a, b = (np.asarray(getattr(e, field.name)) for e in (want, got))
        np.testing.assert_array_equal(b, a, err_msg=field.name)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_lanes_give_the_one_point_search_to_the_last_bit(monkeypatch, cache, counted, seed):
    """The whole solve (16 points side by side) against the one-point compiled search with
    NumPy's contact forces (``solve.ride``), on flat sheets and on ramps: every field, the
    Illinois steps too."""
    rng = np.random.default_rng(seed)
    n = 1500
    params = random_params(cache, rng, n)
    thickness, theta = rng.uniform(0.0005, 0.008, n), rng.uniform(-np.pi / 2, np.pi / 2, n)
    got = solve(monkeypatch, "numba", params, thickness, theta)
    assert_same_bits(searched(monkeypatch, params, thickness, theta), got)
    gamma = np.radians(rng.choice([-10.0, 0.0, 7.0], n))
    args = (thickness, theta, rng.uniform(0.0, 0.03, n), gamma, 0.04)
    got = solve(monkeypatch, "numba", params, *args)
    track = flat_track(params, thickness, args[2], gamma, 0.04)
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numba")
    assert_same_bits(solve_module.ride(params, track, theta), got)
    assert counted["whole"] == 2


def test_ordinary_points_are_searched_in_the_lanes(monkeypatch, cache):
    """One block of 16 ordinary points (the prototype at gravity angles across +-70 deg): none
    falls back to the one-point search, which is for humps and slaves that fall off."""
    scratch = []

    def kept(grid_points):
        scratch.append(compiled_lanes.lane_scratch(grid_points))
        return scratch[-1]

    monkeypatch.setattr(compiled_points, "lane_scratch", kept)
    params = ud.Params.from_robot(ROBOT)
    params = params.with_magnetic_model(finite_model(ROBOT, params, SPEC, cache))
    theta = np.radians(np.linspace(-70.0, 70.0, compiled_lanes.LANES))
    got = solve(monkeypatch, "numba", params, 0.003, theta)
    assert np.asarray(got.converged).all()  # every point has its equilibrium
    _, state, _ = scratch[-1]
    fallback = compiled_lanes.FALLBACK
    assert not state[fallback : fallback + compiled_lanes.LANES].any()


def test_ramps_in_one_loop(monkeypatch, cache, counted):
    rng = np.random.default_rng(4)
    n = 800
    params = random_params(cache, rng, n)
    thickness, theta = rng.uniform(0.001, 0.006, n), rng.uniform(-np.pi / 2, np.pi / 2, n)
    # ramp angles of both signs, ending under the robot or not
    gamma = np.radians(rng.choice([-10.0, 0.0, 7.0, 15.0], n))
    travel = rng.uniform(0.0, 0.03, n)
    args = (thickness, theta, travel, gamma, rng.uniform(0.005, 0.05, n))
    want = solve(monkeypatch, "numpy", params, *args)
    got = solve(monkeypatch, "numba", params, *args)
    assert counted["whole"] == 1
    assert np.any(np.asarray(want.failures) & Failure.SHEETS_MEET)
    assert_agree(want, got)


def test_tilts_beyond_the_table(monkeypatch, cache, counted):
    """A ramp steeper than the table's tilt: those points are NumPy's (the dipole fallback),
    the others the compiled search's."""
    rng = np.random.default_rng(5)
    n = 800
    params = random_params(cache, rng, n)
    thickness, theta = rng.uniform(0.001, 0.006, n), rng.uniform(-np.pi / 2, np.pi / 2, n)
    gamma = np.radians(rng.choice([0.0, 15.0, 50.0], n))
    args = (thickness, theta, rng.uniform(0.0, 0.03, n), gamma, 0.04)
    want = solve(monkeypatch, "numpy", params, *args)
    got = solve(monkeypatch, "numba", params, *args)
    assert counted["whole"] == 0 and counted["search"] == 1
    assert counted["again"] == int(np.sum(gamma > np.radians(45.0)))
    assert_agree(want, got)


def test_poses_inside_the_table_boundary_and_touching(monkeypatch, cache, counted):
    """Magnets closer than any sheet allows (a thickness below zero: the carts' faces
    overlap), so that the search visits poses inside the table's inner boundary (the NumPy
    path asks Magpylib there) and poses where the magnets touch (NaN forces)."""
    rng = np.random.default_rng(7)
    n = 600
    params = random_params(cache, rng, n)
    thickness = rng.uniform(-0.0076, -0.004, n)
    theta = rng.uniform(-np.pi / 2, np.pi / 2, n)
    want = solve(monkeypatch, "numpy", params, thickness, theta)
    got = solve(monkeypatch, "numba", params, thickness, theta)
    assert counted["whole"] == 0 and counted["search"] == 1
    assert 0 < counted["again"] < n  # some points searched again, not all
    assert np.any(np.asarray(want.failures) & Failure.MAGNETS_TOUCH)
    assert_agree(want, got)


def test_batch_shapes(monkeypatch, cache, counted):
    """A 2-D batch (designs by thickness), and one point."""
    rng = np.random.default_rng(3)
    params = random_params(cache, rng, 4)
    thickness = np.linspace(0.001, 0.005, 7)[:, None]
    want = solve(monkeypatch, "numpy", params, thickness, 0.3)
    got = solve(monkeypatch, "numba", params, thickness, 0.3)
    assert np.shape(got.slave_position) == (7, 4)
    assert_agree(want, got)
    one = random_params(cache, rng, 1)
    assert_agree(solve(monkeypatch, "numpy", one, 0.002, 0.1),
                 solve(monkeypatch, "numba", one, 0.002, 0.1))  # fmt: skip
    assert counted["whole"] == 2
