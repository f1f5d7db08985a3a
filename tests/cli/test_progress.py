"""Progress: the library reports it through a callback and never prints; the command line
draws Rich bars on a terminal only, and not under ``--json``."""

from __future__ import annotations

import os
import pty
import subprocess
import sys

import numpy as np
import pytest

from upsidedown.cli.progress import wanted
from upsidedown.design import prototype
from upsidedown.magnetics.finite import MagnetBody, TableCache
from upsidedown.progress import reporting, task
from upsidedown.studies.sweep import sweep

SWEEP = ["sweep", "--over", "t=1mm:6mm:400", "--over", "theta=-90:90:1000", "--chunk-size",
         "16000"]  # fmt: skip
BAR = "sweep (25 chunks of 16,000 points)"


def _in_a_terminal(args, cwd, env) -> tuple[int, str, str]:
    """Run ``upsidedown ARGS`` with stderr on a pseudo-terminal; returns (status, stdout,
    what the terminal received)."""
    main_fd, child_fd = pty.openpty()
    proc = subprocess.Popen(
        [sys.executable, "-m", "upsidedown", *args],
        stdin=child_fd, stdout=subprocess.PIPE, stderr=child_fd, cwd=cwd, env=env,
    )  # fmt: skip
    os.close(child_fd)
    received = b""
    while True:
        try:
            chunk = os.read(main_fd, 65536)
        except OSError:  # the child closed the terminal
            break
        if not chunk:
            break
        received += chunk
    os.close(main_fd)
    out = proc.stdout.read().decode()
    proc.stdout.close()
    return proc.wait(timeout=300), out, received.decode(errors="replace")


@pytest.fixture
def env():
    """Bars drawn from the first instant (a fast machine finishes any step in under the usual
    second before a bar appears)."""
    env = dict(os.environ)
    env.pop("UPSIDEDOWN_NO_PROGRESS", None)
    env["UPSIDEDOWN_PROGRESS_AFTER_S"] = "0"
    return env


def test_a_long_sweep_shows_a_bar_on_a_terminal(tmp_path, env):
    status, out, terminal = _in_a_terminal([*SWEEP, "--out", "s.nc"], tmp_path, env)
    assert status == 0, terminal
    assert BAR in terminal and "/25" in terminal
    assert BAR not in out, "bars go to stderr, never into the output"


def test_no_bar_when_stderr_is_not_a_terminal(tmp_path, env):
    done = subprocess.run(
        [sys.executable, "-m", "upsidedown", *SWEEP, "--out", "s.nc"],
        capture_output=True, text=True, cwd=tmp_path, env=env,
    )  # fmt: skip
    assert done.returncode == 0
    assert "chunks" not in done.stderr and "━" not in done.stderr


def test_no_bar_under_json_even_on_a_terminal(tmp_path, env):
    args = ["robust", "--tol", "friction=10%", "--samples", "8000", "--resolution", "0.5"]
    status, out, terminal = _in_a_terminal(args, tmp_path, env)
    assert status == 0 and "route figure2: 8,000 designs" in terminal, "a bar without --json"
    status, out, terminal = _in_a_terminal([*args, "--json"], tmp_path, env)
    assert status == 0
    assert "designs" not in terminal and "━" not in terminal
    assert out.lstrip().startswith("{")


def test_wanted_only_on_a_terminal_and_not_for_json(monkeypatch):
    class Terminal:
        def isatty(self):
            return True

    monkeypatch.delenv("UPSIDEDOWN_NO_PROGRESS", raising=False)
    assert wanted(["run"], Terminal())
    assert not wanted(["run", "--json"], Terminal())
    with open(os.devnull, "w") as devnull:
        assert not wanted(["run"], devnull)
    monkeypatch.setenv("UPSIDEDOWN_NO_PROGRESS", "1")
    assert not wanted(["run"], Terminal())


# ---------------------------------------------------------------- the library's callback


def _recorder():
    events = []
    return events, events.append


def test_a_sweep_reports_its_chunks_and_prints_nothing(capsys):
    events, record = _recorder()
    t = np.linspace(0.001, 0.006, 10)
    with reporting(record):
        sweep(prototype(), {"t": t}, chunk_size=3)
    kinds = [(e.kind, e.done, e.total) for e in events]
    assert kinds == [("start", 0, 4), *(("advance", k, 4) for k in (1, 2, 3, 4)),
                     ("finish", 4, 4)]  # fmt: skip
    assert capsys.readouterr() == ("", "")


def test_a_progress_argument_is_the_callback_for_that_call():
    events, record = _recorder()
    sweep(prototype(), {"t": np.linspace(0.001, 0.006, 4)}, chunk_size=2, progress=record)
    assert [e.kind for e in events] == ["start", "advance", "advance", "finish"]
    with pytest.raises(TypeError, match="callable"):
        sweep(prototype(), {"t": [0.003]}, progress=True)


def test_nothing_is_reported_without_a_callback():
    with task("quiet", total=3) as advance:
        advance()  # no callback: nothing to call, nothing printed


def test_a_step_that_fails_still_reports_its_end():
    events, record = _recorder()
    with reporting(record), pytest.raises(RuntimeError), task("doomed", total=2) as advance:
        advance()
        raise RuntimeError
    assert [e.kind for e in events] == ["start", "advance", "finish"]


def test_the_force_table_build_reports_progress(tmp_path, coarse_table):
    """The first finite-magnet run built the table for 50-110 s with no sign of progress."""
    events, record = _recorder()
    magnet = MagnetBody.cylinder(0.0135, 0.0067, 0.995)
    with reporting(record):
        TableCache(tmp_path).load(magnet, magnet, coarse_table)
    started = [e.description for e in events if e.kind == "start"]
    assert started[0].startswith("finite-magnet force table")
    assert any(d.startswith("Magpylib forces") for d in started[1:])
    assert [e.kind for e in events][-1] == "finish"
