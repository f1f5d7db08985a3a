"""A user's file is never lost or replaced silently, by any command that writes.

In-process through :func:`upsidedown.cli.main`. The rule (``upsidedown.io.atomic``): an
existing output is refused (exit 2, the path named) unless ``--force``; ``--force`` replaces
only a regular file or a folder upsidedown wrote; a link is written through; nothing is left
behind (no temporary, no lock, no folder made on the way) when a command is refused or fails.
The computation behind each command is replaced by a stand-in that fails the test if reached:
every refusal comes before any computing.
"""

from __future__ import annotations

import contextlib
import errno
import os
import socket
import stat
from pathlib import Path

import pytest

import upsidedown.calibration
import upsidedown.cli.basic
import upsidedown.cli.route
import upsidedown.figures
import upsidedown.figures.dipole_error
import upsidedown.studies.optimize
import upsidedown.studies.sweep
from upsidedown.calibration.examples import data_path
from upsidedown.io import FOLDER_MARKER


@pytest.fixture
def no_computing(monkeypatch, never):
    """Every long computation behind a writer is a stand-in that fails if reached."""
    monkeypatch.setattr(upsidedown.studies.sweep, "_solve_chunk", never)
    monkeypatch.setattr(upsidedown.studies.optimize, "search_design", never)
    monkeypatch.setattr(upsidedown.cli.route, "evaluate_route", never)
    monkeypatch.setattr(upsidedown.figures, "make_figures", never)
    monkeypatch.setattr(upsidedown.figures.dipole_error, "dipole_error_map", never)
    monkeypatch.setattr(upsidedown.cli.basic, "run_analyses", never)
    monkeypatch.setattr(upsidedown.calibration, "calibrate", never)


PULL = str(data_path("example_pull.csv"))
#: Every command that writes: (arguments with OUT for the output, kind of output, file name).
WRITERS = {
    "init": (["init", "OUT"], "file", "robot.toml"),
    "sweep": (["sweep", "--over", "t=1mm:2mm:2", "--out", "OUT"], "file", "s.nc"),
    "design --write": (["design", "--vary", "t=1mm:6mm", "--write", "OUT"], "file", "best.toml"),
    "route": (["route", "--out", "OUT"], "folder", "route-out"),
    "figures": (["figures", "--only", "fig3", "--out", "OUT"], "folder", "figs"),
    "dipole-error": (["dipole-error", "--out", "OUT"], "folder", "map"),
    "run": (["run", "--out", "OUT"], "folder", "report"),
    "calibrate --write": (
        ["calibrate", PULL, "--fit", "polarization", "--write", "OUT"], "file", "fitted.toml"
    ),
    "calibrate --out": (["calibrate", PULL, "--fit", "polarization", "--out", "OUT"], "folder",
                        "calib"),
}  # fmt: skip


def _args(name: str, out) -> list[str]:
    return [str(out) if a == "OUT" else a for a in WRITERS[name][0]]


def _existing(tmp_path, name: str, upsidedown_wrote: bool = False):
    """An output of the writer ``name`` that is already there, holding the user's work."""
    _, kind, filename = WRITERS[name]
    out = tmp_path / filename
    if kind == "file":
        out.write_text("my work")
    else:
        out.mkdir()
        (out / "mine.txt").write_text("my work")
        if upsidedown_wrote:
            (out / FOLDER_MARKER).write_text("written by upsidedown\n")
    return out


def _content(out) -> str:
    return out.read_text() if out.is_file() else (out / "mine.txt").read_text()


@pytest.mark.parametrize("name", WRITERS)
def test_every_writer_refuses_an_existing_output_without_force(
    run_main, tmp_path, no_computing, name
):
    out = _existing(tmp_path, name)
    status, text = run_main(*_args(name, out))
    assert status == 2, text
    assert str(out) in text and "--force" in text
    assert _content(out) == "my work"
    assert sorted(p.name for p in tmp_path.iterdir()) == [out.name], "no temporary, no lock"


@pytest.mark.parametrize("name", [n for n, w in WRITERS.items() if w[1] == "folder"])
def test_force_never_replaces_a_folder_upsidedown_did_not_write(
    run_main, tmp_path, no_computing, name
):
    out = _existing(tmp_path, name)
    status, text = run_main(*_args(name, out), "--force")
    assert status == 2 and "not written by upsidedown" in text and str(out) in text
    assert _content(out) == "my work"


@pytest.mark.parametrize("name", [n for n, w in WRITERS.items() if w[1] == "folder"])
def test_force_never_replaces_a_report_folder_you_added_a_file_to(run_main, tmp_path, name):
    """A folder upsidedown wrote, with the user's own design file put into it since."""
    from upsidedown.io import claim_output

    out = tmp_path / "out"
    with claim_output(out, "folder") as claim:
        (claim.temp / "index.html").write_text("report")
    (out / "my-robot.toml").write_text("my work")
    status, text = run_main(*_args(name, out), "--force")
    assert status == 2 and "my-robot.toml, which upsidedown did not write" in text
    assert (out / "my-robot.toml").read_text() == "my work"


def test_example_data_writes_all_five_files_or_none(run_main, tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    (tmp_path / "example_exp2.csv").write_text("my own measurements")
    status, text = run_main("example-data", tmp_path)
    assert status == 2 and f"{tmp_path / 'example_exp2.csv'} exists; use --force" in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["example_exp2.csv", "notes.txt"]
    assert (tmp_path / "example_exp2.csv").read_text() == "my own measurements"
    assert run_main("example-data", tmp_path, "--force")[0] == 0
    assert len(list(tmp_path.glob("*.csv"))) == 4 and (tmp_path / "notes.txt").exists()


def test_sweep_route_and_figures_replace_their_own_output_with_force(run_main, tmp_path):
    nc = tmp_path / "s.nc"
    nc.write_text("old")
    status, text = run_main("sweep", "--over", "t=1mm:2mm:2", "--out", nc, "--force")
    assert status == 0, text
    assert nc.read_bytes().startswith(b"\x89HDF")
    route = tmp_path / "route-out"
    assert run_main("route", "--out", route, "--resolution", "0.05")[0] == 0
    (route / "route.json").write_text("{}")  # changed, not added: still upsidedown's
    status, text = run_main("route", "--out", route, "--resolution", "0.05", "--force")
    assert status == 0, text
    assert (route / "route.json").read_text() != "{}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["route-out", "s.nc"]


# ---------------------------------------------------------------- not a file, not a folder


def _full_device(tmp_path):
    """A character device like /dev/full: a private node of its own when root (root could
    replace the real /dev/full if the rule broke), else /dev/full itself (safe: only root may
    replace a node in /dev)."""
    if os.geteuid() != 0:
        return Path("/dev/full")
    node = tmp_path / "full"
    os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 7))
    return node


def _device_like(tmp_path, what: str):
    if what == "device":
        return _full_device(tmp_path)
    path = tmp_path / what
    if what == "fifo":
        os.mkfifo(path)
    else:
        # bound by its name from inside the folder: a socket's path is limited to about 100
        # bytes, and a long temporary folder (a user's, a CI's) is longer than that
        with socket.socket(socket.AF_UNIX) as sock, contextlib.chdir(tmp_path):
            sock.bind(what)
    return path


@pytest.mark.parametrize("what", ["device", "fifo", "socket"])
@pytest.mark.parametrize("name", ["init", "sweep", "design --write"])
def test_force_refuses_devices_fifos_and_sockets(run_main, tmp_path, no_computing, name, what):
    target = _device_like(tmp_path, what)
    before = os.lstat(target)
    status, text = run_main(*_args(name, target), "--force")
    assert status == 2, text
    assert "upsidedown writes only regular files and folders" in text and str(target) in text
    after = os.lstat(target)
    assert stat.S_IFMT(after.st_mode) == stat.S_IFMT(before.st_mode)
    assert (after.st_ino, after.st_rdev) == (before.st_ino, before.st_rdev)


def test_init_dev_full_force_keeps_the_device(run_main, tmp_path):
    """``init /dev/full --force`` used to replace the device node with a regular file."""
    device = _full_device(tmp_path)
    status, text = run_main("init", device, "--force")
    assert status == 2 and f"{device}: is a character device" in text
    assert stat.S_ISCHR(os.lstat(device).st_mode)


@pytest.mark.parametrize("name", [n for n, w in WRITERS.items() if w[1] == "folder"])
def test_a_folder_output_that_is_a_fifo_is_refused(run_main, tmp_path, no_computing, name):
    fifo = _device_like(tmp_path, "fifo")
    status, text = run_main(*_args(name, fifo), "--force")
    assert status == 2 and "is a named pipe (fifo)" in text


# ---------------------------------------------------------------- symbolic links


def test_a_symlinked_output_file_is_written_through(run_main, tmp_path):
    real = tmp_path / "results" / "run42.nc"
    real.parent.mkdir()
    real.write_text("old")
    link = tmp_path / "latest.nc"
    link.symlink_to(real)
    status, text = run_main("sweep", "--over", "t=1mm:2mm:2", "--out", link)
    assert status == 2 and f"{link} (a link to {real}) exists" in text
    status, text = run_main("sweep", "--over", "t=1mm:2mm:2", "--out", link, "--force")
    assert status == 0, text
    assert link.is_symlink() and os.readlink(link) == str(real), "the link stays a link"
    assert real.read_bytes().startswith(b"\x89HDF"), "the file it points to is replaced"


def test_a_dangling_link_writes_where_it_points(run_main, tmp_path):
    real = tmp_path / "design.toml"
    link = tmp_path / "robot.toml"
    link.symlink_to(real.name)
    assert run_main("init", link)[0] == 0
    assert link.is_symlink() and "ASSUMED" in real.read_text()


def test_a_symlinked_report_folder_is_written_through(run_main, tmp_path, monkeypatch):
    monkeypatch.setattr(upsidedown.cli.basic, "run_analyses", lambda *a: {"phases": []})
    monkeypatch.setattr(
        "upsidedown.report.report_started",
        lambda *a, **k: contextlib.nullcontext(lambda *a, **k: None),
    )
    real = tmp_path / "reports" / "r1"
    real.parent.mkdir()
    link = tmp_path / "latest"
    link.symlink_to(real, target_is_directory=True)
    for force in ([], ["--force"]):
        status, text = run_main("run", "--out", link, *force)
        assert status == 0, text
        assert link.is_symlink() and (real / "summary.json").is_file()


def test_a_symlink_loop_is_refused(run_main, tmp_path, no_computing):
    (tmp_path / "a").symlink_to(tmp_path / "b")
    (tmp_path / "b").symlink_to(tmp_path / "a")
    status, text = run_main("init", tmp_path / "a", "--force")
    assert status == 2 and str(tmp_path / "a") in text
    assert (tmp_path / "a").is_symlink() and (tmp_path / "b").is_symlink()


# ---------------------------------------------------------------- paths


@pytest.mark.parametrize(
    "name", ["my report", "rapport été", "отчёт", "报告 📈", "-leading-dash", "a'quote\"s"]
)
def test_names_with_spaces_and_unicode(run_main, tmp_path, name):
    design = tmp_path / f"{name}.toml"
    assert run_main("init", design)[0] == 0
    status, text = run_main("init", design)
    assert status == 2 and str(design) in text
    assert sorted(p.name for p in tmp_path.iterdir()) == [design.name]


def test_a_name_too_long_for_the_file_system_is_refused(run_main, tmp_path, no_computing):
    long = tmp_path / ("x" * 300 + ".toml")
    status, text = run_main("init", long)
    assert status == 2 and "File name too long" in text
    assert list(tmp_path.iterdir()) == []


def test_a_long_name_still_gets_a_temporary_and_a_lock(run_main, tmp_path):
    """A 240-byte name leaves no room for '.NAME.1a2b3c4d.upsidedown-tmp': temporaries and the
    lock use a shortened name with a hash."""
    long = tmp_path / ("é" * 115 + ".toml")  # 235 bytes
    assert len(os.fsencode(long.name)) > 230
    assert run_main("init", long)[0] == 0
    assert [p.name for p in tmp_path.iterdir()] == [long.name]


def test_a_deep_new_path_is_made_and_removed_again_on_failure(run_main, tmp_path, monkeypatch):
    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(upsidedown.cli.basic, "run_analyses", full)
    out = tmp_path / "a" / "b" / "c" / "report"
    status, text = run_main("run", "--out", out)
    assert status == 2 and f"cannot write to {out}: No space left on device" in text
    assert list(tmp_path.iterdir()) == [], "the folders made for it are gone too"


def test_the_current_folder_is_not_an_output(run_main, tmp_path, monkeypatch, no_computing):
    monkeypatch.chdir(tmp_path)
    status, text = run_main("route", "--out", ".")
    assert status == 2 and "is the current folder" in text
    assert list(tmp_path.iterdir()) == []


def test_an_output_inside_a_file_is_refused(run_main, tmp_path, no_computing):
    (tmp_path / "notes.txt").write_text("x")
    for name in WRITERS:
        status, text = run_main(*_args(name, tmp_path / "notes.txt" / "out.toml"))
        assert status == 2 and "notes.txt is a file, not a folder" in text, name
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]


@pytest.fixture
def read_only_folder(tmp_path):
    """A folder nobody can write in: a read-only tmpfs when root (root ignores permissions),
    else mode 0555."""
    folder = tmp_path / "ro"
    folder.mkdir()
    if os.geteuid() == 0:
        import subprocess

        done = subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", folder])
        if done.returncode != 0:
            pytest.skip("cannot mount a read-only tmpfs")
        yield folder
        subprocess.run(["umount", folder], check=True)
    else:
        folder.chmod(0o555)
        yield folder
        folder.chmod(0o755)


@pytest.mark.parametrize("name", WRITERS)
def test_a_read_only_folder_is_refused_before_computing(
    run_main, read_only_folder, no_computing, name
):
    filename = WRITERS[name][2]
    status, text = run_main(*_args(name, read_only_folder / filename))
    assert status == 2, text
    assert str(read_only_folder / filename) in text
    assert "Read-only file system" in text or "Permission denied" in text
