"""A signal that lands in the middle of making or moving a temporary leaves nothing behind.

The command line turns Ctrl-C, SIGTERM and SIGHUP into exceptions; one that arrived between a
``mkdir`` and the assignment of the folder's name used to leave the temporary folder behind
(seen under load in tests/cli/test_safe_output_processes.py). The steps that must not be cut
in two hold the signals until they are done (``io.atomic.signals_deferred``).
"""

from __future__ import annotations

import os
import signal

import pytest

from upsidedown.io import atomic

pytestmark = pytest.mark.skipif(not hasattr(signal, "pthread_sigmask"), reason="POSIX only")


class EndedError(Exception):
    pass


@pytest.fixture
def sigterm_raises():
    def handler(signum, frame):
        raise EndedError(signum)

    old = signal.signal(signal.SIGTERM, handler)
    yield
    signal.signal(signal.SIGTERM, old)


def test_a_held_signal_is_delivered_when_the_block_ends(sigterm_raises):
    reached = []
    with pytest.raises(EndedError), atomic.signals_deferred():
        os.kill(os.getpid(), signal.SIGTERM)
        reached.append("the rest of the block")  # not cut short
    assert reached == ["the rest of the block"]


@pytest.mark.parametrize("kind", ["folder", "file"])
def test_a_signal_while_the_temporary_is_made_leaves_nothing(
    tmp_path, monkeypatch, sigterm_raises, kind
):
    # the signal arrives right after the temporary exists, before the claim has its name
    real_marker, real_open = atomic.write_marker, os.open

    def marker_then_signal(folder, manifest):
        real_marker(folder, manifest)
        os.kill(os.getpid(), signal.SIGTERM)

    def open_then_signal(path, *args, **kwargs):
        fd = real_open(path, *args, **kwargs)
        if str(path).endswith("-tmp"):  # the temporary file (not the lock)
            os.kill(os.getpid(), signal.SIGTERM)
        return fd

    if kind == "folder":
        monkeypatch.setattr(atomic, "write_marker", marker_then_signal)
    else:
        monkeypatch.setattr(atomic.os, "open", open_then_signal)
    out = tmp_path / "a" / "out"
    with pytest.raises(EndedError), atomic.claim_output(out, kind):
        pytest.fail("the signal is delivered before the block runs")
    assert list(tmp_path.iterdir()) == []  # no temporary, no lock, no folder made for it


def test_a_signal_while_the_output_moves_into_place_leaves_it_whole(
    tmp_path, monkeypatch, sigterm_raises
):
    out = tmp_path / "report"
    real_rename = os.rename

    def rename_then_signal(src, dst):
        real_rename(src, dst)
        os.kill(os.getpid(), signal.SIGTERM)

    with pytest.raises(EndedError), atomic.claim_output(out, "folder") as claim:
        (claim.temp / "index.html").write_text("done")
        monkeypatch.setattr(atomic.os, "rename", rename_then_signal)
    monkeypatch.undo()
    # the move completed before the signal: the whole output, no temporary or lock beside it
    assert (out / "index.html").read_text() == "done"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]
