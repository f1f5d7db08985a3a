"""Atomic output, empty batches and the finite model's design errors (issue 6 leftovers)."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest

from upsidedown.analysis import make_params
from upsidedown.design import prototype
from upsidedown.errors import MagnetDimensionsError
from upsidedown.geometry import cart_contacts
from upsidedown.io import DesignError, atomic_folder, atomic_path, atomic_write, design_from_dict
from upsidedown.magnetics import finite
from upsidedown.statics import solve_cylinder, solve_flat, solve_parked


@pytest.fixture
def umask():
    """Set the process umask for one test; restored afterwards."""
    saved = os.umask(0o022)
    os.umask(saved)

    def set_mask(mask: int) -> None:
        os.umask(mask)

    yield set_mask
    os.umask(saved)


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


# ---------------------------------------------------------------- permissions


@pytest.mark.parametrize("mask", [0o022, 0o002, 0o077])
def test_atomic_write_gives_a_new_file_the_permissions_open_would(tmp_path, umask, mask):
    umask(mask)
    with open(tmp_path / "plain.txt", "w") as fh:
        fh.write("x")
    with atomic_write(tmp_path / "atomic.txt") as fh:
        fh.write("x")
    with atomic_write(tmp_path / "atomic.bin", "wb") as fh:
        fh.write(b"x")
    expected = 0o666 & ~mask
    assert _mode(tmp_path / "plain.txt") == expected
    assert _mode(tmp_path / "atomic.txt") == expected
    assert _mode(tmp_path / "atomic.bin") == expected


def test_atomic_write_keeps_the_permissions_of_the_file_it_replaces(tmp_path, umask):
    umask(0o022)
    path = tmp_path / "design.toml"
    path.write_text("old")
    path.chmod(0o640)
    with atomic_write(path) as fh:
        fh.write("new")
    assert path.read_text() == "new"
    assert _mode(path) == 0o640
    path.chmod(0o444)  # read-only: still replaced (as before), and stays read-only
    with atomic_path(path) as tmp:
        tmp.write_text("by name")  # a writer that reopens the temporary file
    assert path.read_text() == "by name"
    assert _mode(path) == 0o444


def test_atomic_write_error_leaves_the_old_file_and_no_temporary(tmp_path):
    path = tmp_path / "data.json"
    path.write_text("old")
    with pytest.raises(RuntimeError), atomic_write(path) as fh:
        fh.write("half")
        raise RuntimeError("disk fell off")
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["data.json"]


def test_atomic_write_refuses_read_and_append_modes(tmp_path):
    for mode in ("r", "a"):
        with pytest.raises(ValueError, match="mode"), atomic_write(tmp_path / "x", mode):
            pass
    assert list(tmp_path.iterdir()) == []


def test_atomic_path_for_writers_that_need_a_name(tmp_path, umask):
    umask(0o022)
    path = tmp_path / "sub" / "table.npz"
    with atomic_path(path) as tmp:
        assert tmp.parent == path.parent and tmp.exists() and not path.exists()
        assert tmp.name.startswith(".") and tmp.suffix == ".npz"  # np.savez adds none
        np.savez(tmp, values=np.arange(3))
    assert _mode(path) == 0o644
    assert np.load(path)["values"].tolist() == [0, 1, 2]
    with pytest.raises(KeyboardInterrupt), atomic_path(path) as tmp:
        tmp.write_bytes(b"half")
        raise KeyboardInterrupt
    assert np.load(path)["values"].tolist() == [0, 1, 2]
    assert [p.name for p in path.parent.iterdir()] == ["table.npz"]


def test_atomic_folder_gets_mkdir_permissions(tmp_path, umask):
    umask(0o027)
    with atomic_folder(tmp_path / "report") as tmp:
        (tmp / "a.txt").write_text("x")
    assert _mode(tmp_path / "report") == 0o750
    assert [p.name for p in tmp_path.iterdir()] == ["report"]


@pytest.mark.parametrize("suffix", [".nc", ".csv"])
def test_sweep_save_files_get_normal_permissions(tmp_path, umask, suffix):
    from upsidedown.studies.sweep import load, save, sweep

    umask(0o022)
    ds = sweep(prototype(), {"t": [0.002, 0.003]}, quantities=["traction_margin"])
    path = save(ds, tmp_path / f"s{suffix}")
    assert _mode(path) == 0o644
    assert load(path)["traction_margin"].shape == (2,)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


# ---------------------------------------------------------------- empty batches


def test_cart_contacts_of_empty_batches_are_empty():
    empty = np.array([])
    flat = cart_contacts(0.03, -0.03, empty, 0.01)
    assert flat.axis is None and flat.wheel[0].shape == (0,) and flat.skid_normal[1].shape == (0,)
    bend = cart_contacts(0.03, -0.03, 0.005, 0.01, surface_radius=empty)
    assert bend.axis is not None and bend.axis[0].shape == (0,)
    assert bend.wheel[1].shape == (0,) and bend.wheel_tangent[0].shape == (0,)


@pytest.mark.parametrize(
    "solve",
    [
        lambda p, t: solve_flat(p, t, -np.pi / 2),
        lambda p, t: solve_cylinder(p, t, 0.0, 0.3),
        lambda p, t: solve_cylinder(p, t, 0.0, 0.3, concave=False),
        lambda p, t: solve_cylinder(p, 0.003, 0.0, t * 100),  # an empty array of radii
        lambda p, t: solve_parked(p, t, 0.0, 0.01),
    ],
    ids=["flat", "concave", "convex", "empty-radii", "parked"],
)
def test_solvers_accept_an_empty_batch(solve):
    params = make_params(prototype())
    for shape in ((0,), (0, 3)):
        eq = solve(params, np.full(shape, 0.003))
        assert eq.traction_margin.shape == shape
        assert eq.failures.shape == shape
        assert eq.slave_x_m.shape == shape


# ---------------------------------------------------------------- finite magnets


def test_finite_model_without_dimensions_is_a_design_error_naming_the_fields():
    robot = design_from_dict(
        {"master": {"magnet": {"length_m": "none"}}, "slave": {"magnet": {"diameter_m": "none"}}}
    )
    with pytest.raises(DesignError) as caught:
        finite.finite_model(robot)
    assert isinstance(caught.value, MagnetDimensionsError)
    text = str(caught.value)
    assert "master.magnet.length_m" in text and "slave.magnet.diameter_m" in text
    assert "[master.magnet] and [slave.magnet]" in text
    with pytest.raises(MagnetDimensionsError, match=r"slave\.magnet\.diameter_m"):
        finite.MagnetBody.from_magnet(robot.slave.magnet, where="slave.magnet")


def test_missing_dimensions():
    magnet = prototype().master.magnet
    assert finite.missing_dimensions(magnet, "master.magnet") == []
    bare = magnet.model_copy(update={"diameter_m": None, "length_m": None})
    assert finite.missing_dimensions(bare, "m") == ["m.diameter_m", "m.length_m"]
    block = bare.model_copy(update={"width_m": 0.01, "depth_m": 0.01})
    assert finite.missing_dimensions(block, "m") == ["m.length_m"]  # the nearer shape
    assert finite.missing_dimensions(block.model_copy(update={"length_m": 0.005})) == []


# ---------------------------------------------------------------- sweep sizes


def test_sweep_refuses_a_grid_over_the_limit(monkeypatch):
    from upsidedown.studies import sweep as sweep_mod

    monkeypatch.setattr(sweep_mod, "MAX_POINTS", 100)
    grid = {"t": np.linspace(0.001, 0.006, 11), "theta": np.radians(np.linspace(-90, 90, 10))}
    with pytest.raises(sweep_mod.SweepError, match=r"110 points \(t 11 x theta 10\).*limit of 100"):
        sweep_mod.sweep(prototype(), grid)
    ds = sweep_mod.sweep(prototype(), {"t": grid["t"], "theta": grid["theta"][:9]})
    assert ds["ok"].shape == (11, 9)


def test_sweep_range_check_names_the_first_bad_value():
    from upsidedown.studies.sweep import SweepError, sweep

    values = np.linspace(0.001, 0.006, 1000)
    values[700] = 0.7
    # the bound of the design field sheet.thickness_m (0.2 m), as design files
    with pytest.raises(SweepError, match=r"t = 0\.7 m is out of range \(0, 0\.2\]"):
        sweep(prototype(), {"t": values})
    with pytest.raises(SweepError, match="not a finite number"):
        sweep(prototype(), {"t": [0.002, np.nan]})
    # (0, 2]: the design refuses a master wheel without friction
    with pytest.raises(SweepError, match=r"master_wheel_friction = 3 is out of range \(0, 2\]$"):
        sweep(prototype(), {"master_wheel_friction": [0.5, 3.0]})
