"""A signal whose handler runs where Python ignores exceptions (an object's finaliser, a fork's
callback) is delivered again and stops the command where it can stop, without a traceback."""

from __future__ import annotations

import gc
import os
import signal
import sys
import time

import pytest

import upsidedown.cli as cli
from upsidedown.cli.exits import Terminated, signals_as_exceptions, swallowed_signal


class SignalledWhileFinalised:
    """An object whose finaliser receives ``signum`` (its handler runs inside ``__del__``)."""

    def __init__(self, signum: int):
        self.signum = signum

    def __del__(self):
        os.kill(os.getpid(), self.signum)
        for _ in range(1000):  # the handler runs here, inside the finaliser
            pass


def busy(seconds: float = 5.0) -> None:
    """Python instructions (where a signal's handler can run) for up to ``seconds``."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        pass


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP])
def test_a_sigterm_swallowed_by_a_finaliser_is_raised_after_it(signum, capsys):
    with pytest.raises(Terminated) as raised, signals_as_exceptions():
        obj = SignalledWhileFinalised(signum)
        del obj
        gc.collect()
        busy()
    assert raised.value.signum == signum
    assert "Traceback" not in capsys.readouterr().err  # nothing "ignored" was printed


def test_ctrl_c_swallowed_by_a_finaliser_is_raised_after_it(capsys):
    with pytest.raises(KeyboardInterrupt), signals_as_exceptions():
        obj = SignalledWhileFinalised(signal.SIGINT)
        del obj
        busy()
    assert "Traceback" not in capsys.readouterr().err


def test_other_unraisable_exceptions_go_to_the_hook_as_before(monkeypatch):
    class Broken:
        def __del__(self):
            raise ValueError("a broken finaliser")

    seen = []
    monkeypatch.setattr(sys, "unraisablehook", seen.append)
    with signals_as_exceptions():
        obj = Broken()
        del obj
        assert sys.unraisablehook is not seen.append  # its own, while the block runs
    assert [str(u.exc_value) for u in seen] == ["a broken finaliser"]
    assert sys.unraisablehook == seen.append  # put back


def test_a_command_that_ran_to_its_end_although_signalled_exits_as_signalled(capsys, monkeypatch):
    class Late:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGTERM)
            for _ in range(1000):
                pass

    def command(args, settings):
        obj = Late()
        del obj  # the handler runs in the finaliser; sent again 5 ms later
        return 0  # but the command ends first

    monkeypatch.setattr(cli, "_run", command)
    assert cli.main(["--version"]) == 143
    assert swallowed_signal() == signal.SIGTERM
    assert "terminated (SIGTERM)" in capsys.readouterr().err
