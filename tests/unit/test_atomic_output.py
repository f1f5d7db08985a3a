"""Atomic output: files and folders get the permissions open() and mkdir() would give them,
and an error leaves the old file and no temporary behind."""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest

from upsidedown.design import prototype
from upsidedown.io import atomic_folder, atomic_path, atomic_write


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
