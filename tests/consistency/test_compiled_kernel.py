"""The compiled (Numba) equilibrium search against the NumPy path: on flat sheets the same
results to the last bit, on bent sheets within the search's tolerance and 1e-12 of each
quantity's scale (``compiled_checks.assert_close``), on random batches that contain every
kind of failure; and when each path runs.

Skipped where Numba is not installed (the ``fast`` extra); the NumPy path is then the only one.
"""

from __future__ import annotations

import numpy as np
import pytest
from compiled_checks import assert_close, assert_same, travel_per_q

import upsidedown as ud
from upsidedown.conditions import Failure
from upsidedown.statics import compiled

pytest.importorskip("numba")


def both(monkeypatch, solve):
    """``solve()`` through the NumPy path and through the compiled loop."""
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numpy")
    reference = solve()
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numba")
    return reference, solve()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_designs_and_poses_give_the_same_bits(monkeypatch, seed):
    rng = np.random.default_rng(seed)
    n = 30_000
    params = ud.Params.from_robot(
        ud.prototype(),
        magnet_moment=rng.uniform(0.2, 2.0, n),
        slave_mass=rng.uniform(0.01, 1.0, n),
    )
    t, theta = rng.uniform(0.0, 0.03, n), rng.uniform(-np.pi, np.pi, n)
    travel, gamma = rng.uniform(-0.1, 0.1, n), rng.uniform(-0.6, 0.6, n)
    reference, fast = both(monkeypatch, lambda: ud.solve_flat(params, t, theta, travel, gamma))
    assert_same(reference, fast)
    failures = np.asarray(reference.failures)
    # the batch holds working points and the failures the search itself decides
    assert (failures == 0).any()
    for failure in (Failure.NO_SLAVE_EQUILIBRIUM, Failure.SLAVE_WHEEL_LIFTED):
        assert (failures & int(failure)).any(), failure
    assert np.isnan(np.asarray(reference.slave_offset_m)).any()


def test_the_benchmark_grid_and_a_scalar_give_the_same_bits(monkeypatch):
    params = ud.Params.from_robot(ud.prototype())
    t = np.linspace(0.001, 0.006, 41)[:, None]
    theta = np.radians(np.linspace(-90.0, 90.0, 181))[None, :]
    assert_same(*both(monkeypatch, lambda: ud.solve_flat(params, t, theta)))
    assert_same(*both(monkeypatch, lambda: ud.solve_flat(params, 0.003, 0.3)))


def test_the_grid_of_designs_gives_the_same_bits(monkeypatch):
    params = ud.Params.from_robot(ud.prototype(), magnet_moment=np.linspace(0.3, 1.5, 60)[:, None])
    theta = np.linspace(-np.pi / 2, np.pi / 2, 90)
    assert_same(*both(monkeypatch, lambda: ud.solve_flat(params, 0.004, theta)))


@pytest.mark.parametrize("n_designs", [7, 900])  # a packed block, and views
def test_designs_that_change_the_balance_matrices_give_the_same_bits(monkeypatch, n_designs):
    rng = np.random.default_rng(n_designs)
    column = lambda lo, hi: rng.uniform(lo, hi, (n_designs, 1))  # noqa: E731
    params = ud.Params.from_robot(
        ud.prototype(),
        slave_wheel_friction=column(0.05, 1.2),
        slave_skid_friction=column(0.05, 1.2),
        master_skid_friction=column(0.05, 1.0),
        master_wheel_friction=column(0.3, 1.0),
        master_com_x=column(-0.03, 0.03),
        slave_magnet_height=column(0.004, 0.02),
        gravity=column(1.0, 20.0),
    )
    theta = np.linspace(-np.pi, np.pi, 9)
    assert_same(*both(monkeypatch, lambda: ud.solve_flat(params, 0.004, theta, 0.01, 0.1)))
    assert_same(*both(monkeypatch, lambda: ud.solve_parked(params, 0.004, theta, 0.02)))


def test_the_compiled_loop_finds_the_equilibrium_it_reports(monkeypatch):
    # independent of the NumPy path: the virtual force vanishes at the slave's position
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numba")
    params = ud.Params.from_robot(ud.prototype())
    theta = np.linspace(-np.pi / 2, np.pi / 2, 37)
    eq = ud.solve_flat(params, 0.003, theta)
    ok = np.asarray(eq.failures) & int(Failure.NO_SLAVE_EQUILIBRIUM) == 0
    assert ok.sum() > 30
    residual = np.asarray(eq.slave_virtual_force_N)[ok]
    weight = float(np.asarray(params.slave.mass)) * params.gravity
    assert np.max(np.abs(residual)) < 1e-6 * weight


@pytest.mark.parametrize("concave", [True, False])
def test_bent_sheets_agree_within_the_search_tolerance(monkeypatch, concave):
    rng = np.random.default_rng(7 + concave)
    n = 20_000
    params = ud.Params.from_robot(
        ud.prototype(),
        magnet_moment=rng.uniform(0.2, 2.0, n),
        slave_mass=rng.uniform(0.01, 1.0, n),
    )
    t, theta = rng.uniform(0.0005, 0.02, n), rng.uniform(-np.pi, np.pi, n)
    radius = rng.uniform(0.05, 2.0, n)
    reference, fast = both(
        monkeypatch, lambda: ud.solve_cylinder(params, t, theta, radius, concave)
    )
    assert_close(reference, fast, travel_per_q(params, t, radius, concave))
    failures = np.asarray(reference.failures)
    assert (failures == 0).any()
    assert (failures & int(Failure.NO_SLAVE_EQUILIBRIUM)).any()
    # the compiled loop finds the equilibrium it reports: the virtual force vanishes there
    ok = (failures & int(Failure.NO_SLAVE_EQUILIBRIUM)) == 0
    residual = np.abs(np.asarray(fast.slave_virtual_force_N)[ok])
    weight = np.asarray(params.slave.mass) * params.gravity
    assert np.nanmax(residual / np.broadcast_to(weight, (n,))[ok]) < 1e-6


def test_when_the_compiled_loop_runs(monkeypatch):
    monkeypatch.delenv(compiled.KERNEL_VARIABLE, raising=False)
    monkeypatch.setattr(compiled, "_LOADED", False)  # not loaded in this process yet
    assert not compiled.use_compiled(compiled.COMPILED_MIN_POINTS - 1)  # small: NumPy
    assert compiled.use_compiled(compiled.COMPILED_MIN_POINTS)
    assert compiled.prepare()  # loaded: every batch takes it from now on
    assert compiled.use_compiled(1)
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numpy")
    assert not compiled.use_compiled(10**9)
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numba")
    assert compiled.use_compiled(1)
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "fortran")
    with pytest.raises(ValueError, match="UPSIDEDOWN_KERNEL='fortran'"):
        compiled.use_compiled(1)


def test_without_numba_the_numpy_path_runs(monkeypatch):
    monkeypatch.setattr(compiled, "numba_available", lambda: False)
    monkeypatch.setattr(compiled, "_LOADED", False)
    monkeypatch.delenv(compiled.KERNEL_VARIABLE, raising=False)
    assert not compiled.use_compiled(10**9)
    assert not compiled.prepare()
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numba")
    with pytest.raises(ModuleNotFoundError, match="upsidedown\\[fast\\]"):
        compiled.use_compiled(1)


def test_switched_off_the_compiled_loop_is_not_loaded(monkeypatch):
    monkeypatch.setattr(compiled, "_LOADED", False)
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, "numpy")
    assert not compiled.prepare()
    assert not compiled._LOADED


def test_the_compiled_gap_of_turned_rectangles_is_geometry_s_to_the_bit():
    from upsidedown.geometry import rectangle_gap
    from upsidedown.statics.compiled_geometry import rectangle_gap as compiled_gap

    rng = np.random.default_rng(11)
    n = 50_000
    first = (rng.uniform(0.001, 0.02, n), rng.uniform(0.001, 0.02, n))
    second = (rng.uniform(0.0, 0.02, (n, 1))[:, 0], 0.005)  # arrays and one value
    rx, ry = rng.uniform(-0.05, 0.05, n), rng.uniform(-0.05, 0.05, n)
    phi = rng.uniform(-np.pi, np.pi, n)
    want = rectangle_gap(first, second, rx, ry, phi)
    got = compiled_gap(first, second, rx, ry, phi)
    np.testing.assert_array_equal(got, want)
    assert (want < 0).any() and (want > 0).any()  # overlapping and separated pairs
    # broadcasting as the clearances use it: (points, master bodies, slave bodies)
    shaped = compiled_gap((0.01, 0.01), (0.004, 0.006), rx[:, None, None], ry[:, None, None],
                          phi[:, None, None])  # fmt: skip
    assert shaped.shape == (n, 1, 1)
    np.testing.assert_array_equal(
        shaped,
        rectangle_gap(
            (0.01, 0.01), (0.004, 0.006), rx[:, None, None], ry[:, None, None], phi[:, None, None]
        ),  # fmt: skip
    )


def test_the_compiled_gap_keeps_numpy_s_nan_rules_and_ties():
    from upsidedown.geometry import rectangle_gap
    from upsidedown.statics.compiled_geometry import rectangle_gap as compiled_gap

    rng = np.random.default_rng(12)
    n = 2_000
    values = np.array([np.nan, np.inf, -np.inf, 0.0, -0.0, 0.01, 0.005, -0.005])
    # NaN and infinities anywhere, exact contact (the corners' projections tied) and zero sizes
    first = (rng.choice(values, n), rng.choice(values, n))
    second = (rng.choice(values, n), rng.choice(values, n))
    rx, ry = rng.choice(values, n), rng.choice(values, n)
    phi = rng.choice(np.array([np.pi, np.pi / 2, 0.0, 3.0, np.nan, np.inf]), n)
    with np.errstate(all="ignore"):
        want = rectangle_gap(first, second, rx, ry, phi)
        got = compiled_gap(first, second, rx, ry, phi)
    np.testing.assert_array_equal(got, want)
    assert np.isnan(want).any() and np.isfinite(want).any()
