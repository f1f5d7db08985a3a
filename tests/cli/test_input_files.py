"""Input files (design files, route files): one size cap, regular files only, the key named.

``route /dev/zero`` used to read until it was killed for using 23 GB of memory; every input
file the command line reads now goes through ``upsidedown.io.inputs.read_text_file``.
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

import upsidedown.cli.basic
import upsidedown.cli.route
from upsidedown.io import load_design
from upsidedown.io.inputs import MAX_INPUT_BYTES
from upsidedown.route import load_route

ROUTE = '[[segment]]\nkind = "straight"\ntheta_deg = 0\n'


@pytest.fixture(autouse=True)
def no_computing(monkeypatch, never):
    monkeypatch.setattr(upsidedown.cli.route, "evaluate_route", never)
    monkeypatch.setattr(upsidedown.cli.basic, "run_analyses", never)


ROUTE_COMMANDS = [
    ["route", "FILE", "--out", "OUT"],
    ["run", "--route", "FILE", "--out", "OUT"],
    ["robust", "FILE", "--tol", "t=0.1mm"],
    ["design", "FILE", "--vary", "t=1mm:6mm"],
]


def _args(command, path, tmp_path):
    return [path if a == "FILE" else str(tmp_path / "out") if a == "OUT" else a for a in command]


@pytest.mark.parametrize("command", ROUTE_COMMANDS, ids=lambda c: c[0])
def test_dev_null_as_route_file_is_refused(run_main, tmp_path, command):
    status, text = run_main(*_args(command, "/dev/null", tmp_path))
    words = "/dev/null: is a character device, not a regular file; a route file must be a file"
    assert status == 2 and words in text
    assert list(tmp_path.iterdir()) == []


def _memory_limit():
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))  # 3 GB: a regression fails here


@pytest.mark.parametrize("command", ROUTE_COMMANDS, ids=lambda c: c[0])
def test_dev_zero_as_route_file_is_refused_at_once(tmp_path, command):
    """In a subprocess with a memory limit: before the fix it read until killed (23 GB)."""
    done = subprocess.run(
        [sys.executable, "-m", "upsidedown", *_args(command, "/dev/zero", tmp_path)],
        capture_output=True, text=True, timeout=120, preexec_fn=_memory_limit, cwd=tmp_path,
    )  # fmt: skip
    words = "/dev/zero: is a character device, not a regular file; a route file must be a file"
    assert done.returncode == 2 and words in " ".join(done.stderr.split())
    assert list(tmp_path.iterdir()) == []


def test_a_route_file_over_1_mb_is_refused(run_main, tmp_path):
    big = tmp_path / "big.toml"
    big.write_text(ROUTE + "# padding\n" * (MAX_INPUT_BYTES // 10))
    assert big.stat().st_size > MAX_INPUT_BYTES
    status, text = run_main("route", big, "--out", tmp_path / "out")
    assert status == 2 and f"{big}: too large for a route file (over 1 MB)" in text


def test_design_and_route_files_share_the_cap(tmp_path):
    """Just under the cap is read; just over it is refused, for both kinds of file."""
    from upsidedown.errors import DesignError, RouteError

    for loader, text, error in ((load_design, "[sheet]\nthickness_m = 0.003\n", DesignError),
                                (load_route, ROUTE, RouteError)):  # fmt: skip
        path = tmp_path / "f.toml"
        pad = MAX_INPUT_BYTES - len(text)
        path.write_text(text + "#" * (pad - 1) + "\n")
        assert path.stat().st_size == MAX_INPUT_BYTES
        loader(path)
        path.write_text(text + "#" * pad + "\n")
        with pytest.raises(error, match="too large"):
            loader(path)


@pytest.mark.parametrize("option", [["point", "--design"], ["route", "--out", "o", "FILE"]])
def test_a_fifo_as_input_is_refused_without_waiting_for_a_writer(tmp_path, option):
    fifo = tmp_path / "input.toml"
    os.mkfifo(fifo)
    args = [str(fifo) if a == "FILE" else a for a in option]
    if option[0] == "point":
        args.append(str(fifo))
    done = subprocess.run(
        [sys.executable, "-m", "upsidedown", *args],
        capture_output=True,
        text=True,
        timeout=120,  # before the fix: it would wait for a writer for ever
        cwd=tmp_path,
    )
    assert done.returncode == 2 and "is a named pipe (fifo), not a regular file" in done.stderr


def test_a_symlinked_input_is_read_through(run_main, tmp_path):
    real = tmp_path / "real.toml"
    real.write_text("[master]\nmass_kg = 0.4\n")
    link = tmp_path / "link.toml"
    link.symlink_to(real)
    assert load_design(link).master.mass_kg == 0.4


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("[sheet]\nthickness_m = 0.003\nthickness_m = 0.002\n",
         "the key 'sheet.thickness_m' is set twice (lines 2 and 3); keep one"),
        ('name = "a"\n\n[master.magnet]\nheight_m = 0.01\n"height_m" = 0.02\n',
         "the key 'master.magnet.height_m' is set twice (lines 4 and 5)"),
        ("[master]\nmass_kg = 0.2\n[sheet]\nthickness_m = 0.003\n[master]\nmass_kg = 0.3\n",
         "the table [master] is given twice (line 5); put its keys under one [master]"),
        ("name = 'a'\nname = 'b'\n", "the key 'name' is set twice (lines 1 and 2)"),
    ],
)  # fmt: skip
def test_a_key_given_twice_in_a_design_file_is_named(run_main, tmp_path, text, words):
    path = tmp_path / "dup.toml"
    path.write_text(text)
    status, out = run_main("point", "--design", path)
    assert status == 2 and f"{path}: not valid TOML: {words}" in out


def test_a_key_given_twice_in_a_route_file_is_named(run_main, tmp_path):
    path = tmp_path / "dup.toml"
    path.write_text('[[segment]]\nkind = "floor"\nlength_m = 1\nlength_m = 2\n')
    status, out = run_main("route", path, "--out", tmp_path / "o")
    assert status == 2
    assert "not valid TOML: the key 'segment.length_m' is set twice (lines 3 and 4)" in out
