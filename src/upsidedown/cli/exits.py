"""Exit statuses of the command line, and the signals it turns into a clean exit.

Every way out of :func:`upsidedown.cli.main` ends in one of :class:`ExitCode`; the command
line reference lists :data:`MEANINGS` (``upsidedown.cli.EXIT_CODES``). Exit status 1 means
one thing only: a result fails (a design condition in ``check`` and ``design``, the fit in
``calibrate``); bad input is 2 and a bug is 70, never 1.

SIGTERM and SIGHUP are handled like Ctrl-C (SIGINT): the handler raises :class:`Terminated`
in the main thread, so every output being written is cleaned up on the way out (see
:mod:`upsidedown.io.atomic`), and the command exits with 128 + the signal's number.

Python runs a signal's handler at the next instruction, wherever that is: inside an object's
finaliser or a fork's callback, it ignores what the handler raises (and prints a traceback).
Such a signal is not lost here: it is delivered again, and handled where the command can stop.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from enum import IntEnum

__all__ = [
    "ExitCode",
    "MEANINGS",
    "Terminated",
    "SIGNAL_EXITS",
    "signals_as_exceptions",
    "swallowed_signal",
]


class ExitCode(IntEnum):
    """The exit statuses of ``upsidedown``."""

    OK = 0
    FAILS = 1
    BAD_INPUT = 2
    INTERNAL_ERROR = 70  # EX_SOFTWARE of sysexits.h
    HANGUP = 129  # 128 + SIGHUP
    INTERRUPTED = 130  # 128 + SIGINT
    BROKEN_PIPE = 141  # 128 + SIGPIPE
    TERMINATED = 143  # 128 + SIGTERM


#: What each status means, for every command.
MEANINGS: dict[ExitCode, str] = {
    ExitCode.OK: "done (check: every phase works with the margin; design: a feasible design "
    "found; calibrate: the fit converged)",
    ExitCode.FAILS: "a result fails: a design condition (check: some phase fails; design: no "
    "feasible design in the ranges) or calibrate's fit does not converge (its results are "
    "written all the same); nothing else exits 1",
    ExitCode.BAD_INPUT: "bad input, or an output refused: an unknown option or design key, a "
    "value out of range, an input file that is not a regular file or is over 1 MB, an existing "
    "output without --force, an output that cannot be written (no permission, a full disk), a "
    "missing optional package; a configuration that cannot exist asked for with point or "
    "climb (the option and its largest or smallest possible value are named)",
    ExitCode.INTERNAL_ERROR: "internal error: a bug in upsidedown, not in your input "
    "(UPSIDEDOWN_DEBUG=1 shows the traceback)",
    ExitCode.HANGUP: "the terminal closed (SIGHUP); cleaned up as for Ctrl-C",
    ExitCode.INTERRUPTED: "interrupted (Ctrl-C, SIGINT); nothing half-written is left behind",
    ExitCode.BROKEN_PIPE: "the output pipe closed (upsidedown point --json | head -1)",
    ExitCode.TERMINATED: "terminated (SIGTERM); nothing half-written is left behind",
}

#: The signals handled like Ctrl-C, and their exit statuses.
SIGNAL_EXITS: dict[int, ExitCode] = {
    signal.SIGTERM: ExitCode.TERMINATED,
    **({signal.SIGHUP: ExitCode.HANGUP} if hasattr(signal, "SIGHUP") else {}),
}


class Terminated(BaseException):  # noqa: N818 - a signal, not an error
    """Raised in the main thread by SIGTERM or SIGHUP (a :class:`BaseException`, like
    :class:`KeyboardInterrupt`, so that no ``except Exception`` swallows it)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name

    @property
    def exit_code(self) -> ExitCode:
        return SIGNAL_EXITS[self.signum]


def _raise_terminated(signum: int, frame) -> None:
    for other in SIGNAL_EXITS:  # a second signal must not cut the clean-up short
        signal.signal(other, signal.SIG_IGN)
    raise Terminated(signum)


@contextmanager
def signals_as_exceptions() -> Iterator[None]:
    """While the block runs, SIGTERM and SIGHUP raise :class:`Terminated` (main thread only;
    elsewhere the block runs unchanged). The previous handlers are restored afterwards."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    saved = {signum: signal.signal(signum, _raise_terminated) for signum in SIGNAL_EXITS}
    hook, sys.unraisablehook = sys.unraisablehook, _delivered_again(sys.unraisablehook)
    _SWALLOWED.clear()
    try:
        yield
    finally:
        for again in _AGAIN:  # none is sent once the block is left
            again.cancel()
            again.join()
        _AGAIN.clear()
        sys.unraisablehook = hook
        for signum, handler in saved.items():
            signal.signal(signum, handler)


def _delivered_again(fallback):
    """An unraisable-exception hook: a Ctrl-C or SIGTERM/SIGHUP that a finaliser or a fork's
    callback swallowed is recorded (:func:`swallowed_signal`) and sent to this process again a
    moment later, from another thread, so that its handler runs once this hook has returned
    (run from here, it would be swallowed again); anything else goes to ``fallback``."""

    def hook(unraisable) -> None:
        exc = unraisable.exc_value
        if isinstance(exc, Terminated):
            signum = exc.signum
            signal.signal(signum, _raise_terminated)  # its handler had set SIG_IGN
        elif isinstance(exc, KeyboardInterrupt):
            signum = signal.SIGINT
        else:
            fallback(unraisable)
            return
        _SWALLOWED.append(signum)
        again = threading.Timer(_AGAIN_AFTER_S, os.kill, (os.getpid(), signum))
        again.daemon = True
        _AGAIN.append(again)
        again.start()

    return hook


def swallowed_signal() -> int | None:
    """The last signal a finaliser swallowed inside :func:`signals_as_exceptions`, if any: a
    command that ran to its end although it was signalled still exits as signalled."""
    return _SWALLOWED[-1] if _SWALLOWED else None


#: How long after a swallowed signal it is sent again (s).
_AGAIN_AFTER_S = 0.005

#: The timers that send a swallowed signal again (cancelled when the block is left).
_AGAIN: list[threading.Timer] = []

#: The signals swallowed inside :func:`signals_as_exceptions` (see :func:`_delivered_again`).
_SWALLOWED: list[int] = []
