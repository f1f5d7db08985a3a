"""Safe output with real processes: concurrent writers, real signals, a really full disk.

Each test runs ``python -m upsidedown`` in a subprocess. A full disk is a small tmpfs (when
the tests run as root and may mount one) or a file-size limit (RLIMIT_FSIZE, for anyone).
"""

from __future__ import annotations

import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from upsidedown.io import FOLDER_MARKER, STALE_AFTER_S

EXE = [sys.executable, "-m", "upsidedown"]


@pytest.fixture
def env(tmp_path_factory):
    """The command's environment: its own force-table cache, no debugging."""
    env = dict(os.environ)
    env["UPSIDEDOWN_CACHE"] = str(tmp_path_factory.mktemp("cache"))
    env.pop("UPSIDEDOWN_DEBUG", None)
    return env


def start(env, *args, **kwargs) -> subprocess.Popen:
    return subprocess.Popen(
        [*EXE, *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        **kwargs,
    )


def finish(proc: subprocess.Popen, timeout: float = 300) -> tuple[int, str, str]:
    out, err = proc.communicate(timeout=timeout)
    assert "Traceback" not in out + err and "internal error" not in err
    return proc.returncode, out, " ".join(err.replace("│", " ").split())


def temporaries(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if ".upsidedown-" in p.name)


def being_written(folder: Path) -> list[Path]:
    """The temporaries an output is written into (not its lock, which outlives the move)."""
    return [p for p in temporaries(folder) if p.name.endswith(".upsidedown-tmp")]


def processes_mentioning(path: Path) -> list[int]:
    """The processes whose command line mentions ``path`` (from /proc)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if str(path).encode() in (entry / "cmdline").read_bytes():
                    found.append(int(entry.name))
            except OSError:  # ended meanwhile
                continue
    return found


def wait_for(condition, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.02)


def test_two_runs_into_the_same_folder_exactly_one_wins(tmp_path, env):
    out = tmp_path / "report"
    procs = [start(env, "run", "--out", out, "--points", "6") for _ in range(2)]
    results = [finish(p) for p in procs]
    codes = sorted(code for code, _, _ in results)
    assert codes == [0, 2], results
    loser = next(err for code, _, err in results if code == 2)
    assert str(out) in loser
    assert "is writing it right now" in loser or "exists and is not empty" in loser
    assert (out / "index.html").is_file() and (out / "summary.json").is_file()
    assert [p.name for p in tmp_path.iterdir()] == ["report"], "no temporary, no lock left"


@pytest.mark.parametrize(
    ("signum", "code", "words"),
    [
        (signal.SIGINT, 130, "interrupted: nothing half-written was left behind"),
        (signal.SIGTERM, 143, "terminated (SIGTERM): nothing half-written was left behind"),
        (signal.SIGHUP, 129, "terminated (SIGHUP): nothing half-written was left behind"),
    ],
    ids=["SIGINT", "SIGTERM", "SIGHUP"],
)
@pytest.mark.parametrize("command", ["run", "route"])
def test_a_signal_while_writing_leaves_nothing(tmp_path, env, command, signum, code, words):
    out = tmp_path / "a" / "out"  # its folder "a" is made for it, and removed again
    for _ in range(5):  # a loaded machine may finish writing between a look and a signal
        proc = start(env, command, "--out", out)
        wait_for(lambda: (tmp_path / "a").exists() and being_written(tmp_path / "a"))
        proc.send_signal(signal.SIGSTOP)  # frozen: the temporary is still there, or not
        if being_written(tmp_path / "a"):
            break
        proc.send_signal(signal.SIGCONT)
        assert finish(proc)[0] == 0
        shutil.rmtree(tmp_path / "a")
    else:
        pytest.fail("the command always finished writing before it could be signalled")
    proc.send_signal(signum)  # delivered while it is still writing
    proc.send_signal(signal.SIGCONT)
    status, _, err = finish(proc)
    # Python may end an interrupted process by SIGINT itself (after the message and the
    # clean-up), so that its parent sees an interrupt: a shell's $? is 130 all the same
    assert status in ((code, -signal.SIGINT) if signum == signal.SIGINT else (code,)), err
    assert words in err
    left = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*"))
    if left:  # the signal landed in the final rename itself: the whole output, nothing else
        assert left[:2] == ["a", "a/out"] and (out / FOLDER_MARKER).is_file(), left
        assert not [p for p in left if p.endswith(("-tmp", "-old", "-lock"))], left
        assert (out / ("index.html" if command == "run" else "route.json")).is_file()


@pytest.mark.parametrize("suffix", [".nc", ".csv"])
def test_a_signal_while_a_sweep_streams_leaves_nothing(tmp_path, env, suffix):
    """A sweep writes its file chunk by chunk: SIGTERM once some chunks are in the temporary
    leaves no file, whole or half (the NetCDF one through HDF5, which must not crash)."""
    out = tmp_path / f"s{suffix}"
    # 20 million points: long enough (compiled, tens of seconds) that the signal always lands
    # while chunks stream; with 2 million the sweep sometimes ended first on a loaded machine
    proc = start(
        env, "sweep", "--over", "t=1mm:6mm:1000", "--over", "theta=-90:90:20000",
        "--chunk-size", "20000", "--out", out,
    )  # fmt: skip

    def streaming() -> bool:  # the temporary (its name keeps the suffix) has grown
        try:
            return any(
                p.stat().st_size > 100_000 for p in temporaries(tmp_path) if "-tmp" in p.name
            )
        except FileNotFoundError:
            return False

    wait_for(streaming)
    proc.send_signal(signal.SIGTERM)
    status, _, err = finish(proc)
    assert status == 143, err
    assert "terminated (SIGTERM): nothing half-written was left behind" in err
    assert list(tmp_path.iterdir()) == []


def test_a_killed_writer_leaves_a_temporary_the_next_one_removes_when_stale(tmp_path, env):
    proc = start(env, "run", "--out", tmp_path / "report")
    wait_for(lambda: any(p.is_dir() for p in temporaries(tmp_path)))
    proc.send_signal(signal.SIGKILL)  # no clean-up is possible
    proc.communicate(timeout=60)
    if Path("/proc/self/cmdline").exists():  # the figures' processes notice and end too
        wait_for(lambda: not processes_mentioning(tmp_path), timeout=60)
    [stale] = [p for p in temporaries(tmp_path) if p.is_dir()]
    assert (stale / FOLDER_MARKER).is_file()
    lock = tmp_path / ".report.upsidedown-lock"
    assert lock.is_file(), "the killed writer's lock file is left too (the lock itself is not)"
    # look-alikes upsidedown did not make: never removed, however old
    foreign = tmp_path / ".report.1a2b3c4d.upsidedown-tmp"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("years of work")
    other = tmp_path / ".notes.1a2b3c4d.tmp"
    other.write_text("someone else's temporary")
    long_ago = time.time() - 2 * STALE_AFTER_S
    for path in (foreign, other):
        os.utime(path, (long_ago, long_ago))
    # a young temporary may belong to a writer on another machine: kept
    assert finish(start(env, "init", tmp_path / "a.toml"))[0] == 0
    assert stale.exists()
    os.utime(stale, (long_ago, long_ago))
    os.utime(lock, (long_ago, long_ago))
    status, _, err = finish(start(env, "init", tmp_path / "b.toml"))
    assert status == 0 and f"removed 1 stale temporary of an interrupted upsidedown: {stale}" in err
    assert not stale.exists() and not lock.exists()
    assert (foreign / "thesis.tex").read_text() == "years of work" and other.exists()


def test_a_temporary_whose_writer_is_alive_is_never_removed(tmp_path, env):
    proc = start(env, "run", "--out", tmp_path / "report", "--points", "6")
    wait_for(lambda: any(p.is_dir() for p in temporaries(tmp_path)))
    [live] = [p for p in temporaries(tmp_path) if p.is_dir()]
    long_ago = time.time() - 2 * STALE_AFTER_S
    os.utime(live, (long_ago, long_ago))  # old, but its writer holds the lock
    assert finish(start(env, "init", tmp_path / "a.toml"))[0] == 0
    status, _, _ = finish(proc)
    assert status == 0 and (tmp_path / "report" / "index.html").is_file()


# ---------------------------------------------------------------- a full disk


@pytest.fixture
def small_disk(tmp_path, request):
    """A tmpfs of ``request.param`` kB (root only)."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    disk = tmp_path / "disk"
    disk.mkdir()
    size = f"size={request.param}k"
    if subprocess.run(["mount", "-t", "tmpfs", "-o", size, "tmpfs", disk]).returncode:
        pytest.skip("cannot mount a tmpfs")
    yield disk
    subprocess.run(["umount", disk], check=True)


SWEEP = ["sweep", "--over", "t=1mm:6mm:200", "--over", "theta=-90:90:100"]


@pytest.mark.parametrize(
    ("small_disk", "args"),
    [
        (256, [*SWEEP, "--out", "OUT/s.nc"]),
        (256, [*SWEEP, "--out", "OUT/s.csv"]),
        (192, ["route", "--out", "OUT/route"]),  # room for route.png and the CSV, not the JSON
        (64, ["figures", "--only", "fig5", "--out", "OUT/figs"]),
    ],
    ids=["sweep-nc", "sweep-csv", "route", "figures"],
    indirect=["small_disk"],
)
def test_a_full_disk_is_exit_2_and_leaves_nothing(small_disk, env, args):
    """``sweep --out X.nc`` used to die in HDF5 with a segmentation fault (exit 139); ``route``
    left route.png and route_profile.csv without route.json."""
    status, _, err = finish(start(env, *(a.replace("OUT", str(small_disk)) for a in args)))
    assert status == 2 and "No space left on device" in err
    assert list(small_disk.iterdir()) == []


def _file_size_limit(limit: int):
    def apply() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write beyond it fails with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return apply


@pytest.mark.parametrize("suffix", [".nc", ".csv"])
def test_a_file_size_limit_is_exit_2_and_leaves_nothing(tmp_path, env, suffix):
    out = tmp_path / f"s{suffix}"
    proc = start(
        env, "sweep", "--over", "t=1mm:6mm:200", "--over", "theta=-90:90:100", "--out", out,
        preexec_fn=_file_size_limit(100_000),
    )  # fmt: skip
    status, _, err = finish(proc)
    assert status == 2 and "File too large" in err
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- a closed pipe


def test_a_closed_output_pipe_exits_quietly(env):
    """``upsidedown point --json | true``: the reader is gone before anything is written."""
    read, write = os.pipe()
    os.close(read)
    proc = subprocess.run(
        [*EXE, "point", "--json"], stdout=write, stderr=subprocess.PIPE, text=True, env=env
    )
    os.close(write)
    assert proc.returncode == 141
    assert proc.stderr == ""
