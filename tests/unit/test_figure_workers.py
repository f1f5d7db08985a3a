"""Figures made in worker processes: the same files as made in this process, errors raised
here, and no worker where there is nothing to share (one figure, progress bars, finite
magnets). Nothing here is timed (``benchmarks/run_bench.py`` shows the times)."""

from __future__ import annotations

import gc
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest

import upsidedown.figures as figures
from upsidedown import prototype
from upsidedown.figures import FIGURES, FigureSpec, figure_workers, make_figures

POINTS = 8
SOME = ["fig5", "fig9", "fig11", "fig16"]


def normalised_svg(data: bytes) -> bytes:
    # Matplotlib's SVG carries the time it was written and random ids for its clip paths and
    # glyphs, different on every save (in one process too): compare everything else
    data = re.sub(rb"<dc:date>[^<]*</dc:date>", b"", data)
    return re.sub(rb'(id="|url\(#|href="#)[A-Za-z0-9_]+', rb"\1X", data)


def file_contents(folder):
    out = {}
    for path in sorted(folder.iterdir()):
        data = path.read_bytes()
        out[path.name] = normalised_svg(data) if path.suffix == ".svg" else data
    return out


@pytest.fixture(scope="module")
def robot():
    return prototype()


def test_workers_write_the_same_files_as_one_process(robot, tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    serial = make_figures(robot, one, only=SOME, points=POINTS, workers=1)
    parallel = make_figures(robot, two, only=SOME, points=POINTS, workers=2)
    assert [r.name for r in parallel] == [r.name for r in serial] == SOME  # registry order
    assert file_contents(one) == file_contents(two)
    assert len(file_contents(one)) == 4 * len(SOME)  # png, svg, nc, csv
    for a, b in zip(serial, parallel, strict=True):
        assert a.title == b.title and a.caption == b.caption
        assert {k: p.name for k, p in a.files.items()} == {k: p.name for k, p in b.files.items()}
        assert a.data.identical(b.data)


def failing_compute(robot, **options):
    raise RuntimeError("no figure today")


def test_an_error_in_a_worker_is_raised_here(robot, tmp_path, monkeypatch):
    spec = FigureSpec("broken", "Broken", "raises", failing_compute, FIGURES["fig5"].plot)
    monkeypatch.setitem(figures.FIGURES, "broken", spec)
    with pytest.raises(RuntimeError, match="no figure today"):
        make_figures(robot, tmp_path, only=["fig5", "broken", "fig9"], points=POINTS, workers=2)
    assert not (tmp_path / "broken.png").exists()


def gc_state_compute(robot, **options):
    """fig5's data, with the garbage collector's state in the process that computed it."""
    ds = FIGURES["fig5"].compute(robot, **options)
    ds.attrs.update(pid=os.getpid(), collecting=int(gc.isenabled()), frozen=gc.get_freeze_count())
    return ds


def test_workers_collect_only_their_own_objects_and_this_process_is_left_as_it_was(
    robot, tmp_path, monkeypatch
):
    spec = FigureSpec("gc", "gc", "gc state", gc_state_compute, FIGURES["fig5"].plot)
    monkeypatch.setitem(figures.FIGURES, "gc", spec)
    made = make_figures(robot, tmp_path, only=["gc", "fig9"], points=POINTS, workers=2)
    attrs = next(r for r in made if r.name == "gc").data.attrs
    assert attrs["pid"] != os.getpid()  # made in a worker
    assert attrs["collecting"] == 1  # the worker collects its own garbage
    assert attrs["frozen"] > 1000  # but not the objects shared with this process
    assert gc.isenabled() and gc.get_freeze_count() == 0  # here: as before


def test_default_workers():
    assert figure_workers(1) == 1  # nothing to share
    assert figure_workers(12, progress=True) == 1  # the bars would interleave
    assert figure_workers(12, magnet_model="finite") == 1  # each worker would need the table
    assert 1 <= figure_workers(12) <= 12


def test_started_figures_not_waited_for_write_nothing(robot, tmp_path):
    with figures.figures_started(robot, tmp_path, only=SOME, points=POINTS, workers=2) as finish:
        assert callable(finish)  # the block leaves without calling it: the workers stop
    assert not list(tmp_path.iterdir())


def test_png_only_writes_no_svg_and_the_same_png(robot, tmp_path):
    both = make_figures(robot, tmp_path / "both", only=["fig5"], points=POINTS, workers=1)
    png = make_figures(
        robot, tmp_path / "png", only=["fig5"], points=POINTS, workers=1, formats=["png"]
    )
    assert set(png[0].files) == {"png", "nc", "csv"}
    assert png[0].files["png"].read_bytes() == both[0].files["png"].read_bytes()
    with pytest.raises(ValueError, match="png"):
        make_figures(robot, tmp_path / "bad", only=["fig5"], formats=["svg"])


PAUSED_THREAD = """
import contextlib, os, sys, threading
import xarray as xr
import upsidedown.figures as figures
from upsidedown import prototype
from upsidedown.figures import FigureSpec, make_figures
from upsidedown.figures.style import new_figure
from upsidedown.progress import paused_while_forking

def compute(robot, **options):
    return xr.Dataset({"x": ("i", [0.0, 1.0])}, attrs={"title": "pid", "pid": os.getpid()})

def plot(ds, ax=None):
    _, ax = new_figure(width=2.0, height=2.0)
    ax.plot(ds.x.values)
    return ax

for name in ("pid1", "pid2"):
    figures.FIGURES[name] = FigureSpec(name, name, "", compute, plot)
state = {"stop": threading.Event(), "pauses": 0}

def start():
    state["stop"].clear()
    state["thread"] = threading.Thread(target=state["stop"].wait, daemon=True)
    state["thread"].start()

@contextlib.contextmanager
def stopped():
    state["pauses"] += 1
    state["stop"].set()
    state["thread"].join()
    yield
    start()

start()
out = sys.argv[1]
made = make_figures(prototype(), out + "/a", only=["pid1", "pid2"])  # a thread runs
here = [r.data.attrs["pid"] == os.getpid() for r in made]
with paused_while_forking(stopped):
    made = make_figures(prototype(), out + "/b", only=["pid1", "pid2"])
print(here, [r.data.attrs["pid"] == os.getpid() for r in made], state["pauses"],
      state["thread"].is_alive())
state["stop"].set()
"""


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="one core: no workers")
def test_workers_are_forked_only_once_another_thread_is_paused(tmp_path):
    # in a fresh interpreter: here, other tests may have left threads of their own running
    done = subprocess.run(
        [sys.executable, "-c", PAUSED_THREAD, str(tmp_path)],
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    )
    # a thread runs: both figures made in this process; paused (once, then restarted): in
    # the workers
    assert done.stdout.split("\n")[0] == "[True, True] [False, False] 1 True", done.stderr


def descendants(pid: int) -> list[int]:
    """The processes below ``pid`` (its children, theirs, ...), from /proc."""
    parents = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:  # ended meanwhile
                continue
            parents[int(entry)] = int(stat.rsplit(")", 1)[1].split()[1])
    found, todo = [], [pid]
    while todo:
        above = todo.pop()
        below = [p for p, parent in parents.items() if parent == above]
        found += below
        todo += below
    return found


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="reads /proc")
def test_leaving_early_stops_the_server_and_its_workers(robot, tmp_path):
    before = set(descendants(os.getpid()))
    with figures.figures_started(robot, tmp_path, only=SOME, points=POINTS, workers=2):
        assert set(descendants(os.getpid())) > before  # the server (its workers follow)
    assert set(descendants(os.getpid())) == before  # stopped and waited for: none left
    made = make_figures(robot, tmp_path / "all", only=SOME, points=POINTS, workers=2)
    assert len(made) == len(SOME)
    assert set(descendants(os.getpid())) == before  # ended on their own


def test_an_error_in_the_servers_imports_is_raised_here(robot, tmp_path, monkeypatch):
    def broken_preload():
        raise ImportError("no Matplotlib today")

    monkeypatch.setattr(figures.server, "_preload", broken_preload)
    with pytest.raises(ImportError, match="no Matplotlib today"):
        make_figures(robot, tmp_path, only=SOME, points=POINTS, workers=2)
    assert not list(tmp_path.iterdir())


class EndedError(Exception):
    pass


def test_a_signal_that_arrives_while_forking_is_handled_after_the_fork(robot, tmp_path):
    # a handler run during a fork runs in the fork's callbacks, which ignore what it raises:
    # the signal would be lost; it is handled once the server is forked, and stops it all
    armed = {"pid": os.getpid(), "shots": 1}

    def signal_while_forking():
        if os.getpid() == armed["pid"] and armed["shots"]:
            armed["shots"] -= 1
            os.kill(os.getpid(), signal.SIGTERM)  # its handler runs inside the fork

    def ended(signum, frame):
        raise EndedError(signum)

    os.register_at_fork(before=signal_while_forking)  # cannot be removed: disarmed below
    before_handler = signal.signal(signal.SIGTERM, ended)
    before = set(descendants(os.getpid()))
    try:
        with pytest.raises(EndedError):
            make_figures(robot, tmp_path, only=SOME, points=POINTS, workers=2)
    finally:
        armed["shots"] = 0
        signal.signal(signal.SIGTERM, before_handler)
    assert set(descendants(os.getpid())) == before  # the server stopped and waited for
    assert not list(tmp_path.iterdir())
