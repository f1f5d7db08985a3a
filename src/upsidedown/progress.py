"""Progress of long computations, reported through a callback: the library never prints.

A long step of the library (a sweep's chunks, the finite magnets' force table, the figures,
a design search's generations, ...) wraps itself in :func:`task` and advances it; nothing
happens unless a caller installed a callback with :func:`reporting`. The command line installs
one that draws Rich progress bars on a terminal (:mod:`upsidedown.cli.progress`); a script can
install its own::

    from upsidedown.progress import reporting

    with reporting(lambda event: print(event.description, event.done, event.total)):
        ds = sweep(robot, {"t": t, "theta": theta})

The callback is held in a :class:`contextvars.ContextVar`: it reaches every call made inside
the ``with`` block (in this thread), with no argument passed down.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, ExitStack, contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Literal

__all__ = [
    "ProgressEvent",
    "ProgressCallback",
    "reporting",
    "task",
    "using",
    "paused_while_forking",
    "forking",
]


@dataclass(frozen=True)
class ProgressEvent:
    """One report about a long step.

    Attributes
    ----------
    kind : ``"start"``, ``"advance"`` or ``"finish"``.
    key : int — the step's identity (steps nest: a figure's sweep inside the figures).
    description : str — what is being done, in words ("sweep (chunks of 200000 points)").
    done : float — units of work done so far.
    total : float or None — units of work in all (None: unknown).
    """

    kind: Literal["start", "advance", "finish"]
    key: int
    description: str
    done: float
    total: float | None


#: What :func:`reporting` installs: called with every :class:`ProgressEvent`.
ProgressCallback = Callable[[ProgressEvent], None]

_CALLBACK: ContextVar[ProgressCallback | None] = ContextVar("upsidedown_progress", default=None)
_KEYS = itertools.count(1)
_PAUSES: ContextVar[tuple[Callable[[], AbstractContextManager], ...]] = ContextVar(
    "upsidedown_pauses", default=()
)


@contextmanager
def reporting(callback: ProgressCallback | None) -> Iterator[None]:
    """Send the progress of every step inside the block to ``callback`` (None: to nobody)."""
    token = _CALLBACK.set(callback)
    try:
        yield
    finally:
        _CALLBACK.reset(token)


@contextmanager
def using(progress: ProgressCallback | None) -> Iterator[None]:
    """For functions taking a ``progress`` argument: a callable is installed for the call
    (:func:`reporting`); None keeps the one already installed, if any."""
    if progress is None:
        yield
        return
    if not callable(progress):
        raise TypeError(f"progress must be a callable or None, got {progress!r}")
    with reporting(progress):
        yield


def _noop(amount: float = 1.0, description: str | None = None) -> None:
    return None


@contextmanager
def task(description: str, total: float | None = None) -> Iterator[Callable[..., None]]:
    """A long step: yields ``advance(amount=1, description=None)``; reports its start, each
    advance and its end (also on an exception) to the installed callback, if any."""
    callback = _CALLBACK.get()
    if callback is None:
        yield _noop
        return
    key = next(_KEYS)
    state = {"done": 0.0, "description": description}
    callback(ProgressEvent("start", key, description, 0.0, total))

    def advance(amount: float = 1.0, description: str | None = None) -> None:
        state["done"] += amount
        if description is not None:
            state["description"] = description
        callback(ProgressEvent("advance", key, state["description"], state["done"], total))

    try:
        yield advance
    finally:
        callback(ProgressEvent("finish", key, state["description"], state["done"], total))


@contextmanager
def paused_while_forking(pause: Callable[[], AbstractContextManager]) -> Iterator[None]:
    """Inside the block, the library enters ``pause()`` while it forks worker processes
    (:func:`forking`): a caller running a thread of its own (the command line's progress bars
    refresh from one) stops it there, since forking a process that runs other threads can
    deadlock the copy. The library forks only when no other thread runs."""
    token = _PAUSES.set((*_PAUSES.get(), pause))
    try:
        yield
    finally:
        _PAUSES.reset(token)


@contextmanager
def forking() -> Iterator[None]:
    """Around forking worker processes: every pause installed with
    :func:`paused_while_forking` is entered, and left after the block."""
    with ExitStack() as stack:
        for pause in _PAUSES.get():
            stack.enter_context(pause())
        yield
