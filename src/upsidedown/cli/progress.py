"""Progress bars of the command line: the library's progress (:mod:`upsidedown.progress`)
drawn with Rich on stderr, on a terminal only, and only for steps that last.

A step appears once it has run for :data:`SHOW_AFTER_S` (so every step longer than about two
seconds shows a bar and quick ones never flicker) and disappears when it ends. Under
``--json``, or when stderr is not a terminal (a pipe, a file, a test), nothing is drawn.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager

from ..progress import ProgressEvent, paused_while_forking, reporting

__all__ = ["SHOW_AFTER_S", "NO_PROGRESS_VARIABLE", "SHOW_AFTER_VARIABLE", "wanted", "progress_bars"]

#: A step is drawn once it has run this long (s), unless :data:`SHOW_AFTER_VARIABLE` says.
SHOW_AFTER_S = 1.0

#: Set this environment variable (to anything) to never draw progress bars.
NO_PROGRESS_VARIABLE = "UPSIDEDOWN_NO_PROGRESS"

#: This environment variable sets :data:`SHOW_AFTER_S` (seconds; 0 draws every step).
SHOW_AFTER_VARIABLE = "UPSIDEDOWN_PROGRESS_AFTER_S"


def _show_after_s() -> float:
    try:
        return max(0.0, float(os.environ.get(SHOW_AFTER_VARIABLE, SHOW_AFTER_S)))
    except ValueError:
        return SHOW_AFTER_S


def wanted(args: Sequence[str], stream=None) -> bool:
    """Whether to draw progress bars for the command ``args``: on a terminal, not ``--json``."""
    stream = sys.stderr if stream is None else stream
    if "--json" in args or os.environ.get(NO_PROGRESS_VARIABLE):
        return False
    try:
        return stream.isatty()
    except (AttributeError, ValueError):  # a closed or unusual stream
        return False


@contextmanager
def progress_bars(enabled: bool, file=None) -> Iterator[None]:
    """While the block runs, draw the progress the library reports (if ``enabled``)."""
    if not enabled:
        with reporting(None):
            yield
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        SpinnerColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    after = _show_after_s()

    class LastingSteps(Progress):
        """Shows only the steps that have run for :data:`SHOW_AFTER_S` and are not done."""

        def get_renderables(self):
            lasting = [
                t
                for t in self.tasks
                if t.visible and not t.finished and (t.elapsed or 0.0) >= after
            ]
            if lasting:
                yield self.make_tasks_table(lasting)

    bars = LastingSteps(
        SpinnerColumn(),
        TextColumn("[progress.description]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=Console(file=file or sys.stderr),
        transient=True,
        redirect_stdout=False,
        redirect_stderr=False,
        refresh_per_second=5,
    )
    tasks: dict[int, object] = {}

    def show(event: ProgressEvent) -> None:
        if event.kind == "start":
            tasks[event.key] = bars.add_task(event.description, total=event.total)
        elif event.kind == "advance" and event.key in tasks:
            bars.update(tasks[event.key], completed=event.done, description=event.description)
        elif event.key in tasks:
            bars.remove_task(tasks.pop(event.key))

    threads = threading.active_count()

    @contextmanager
    def stopped() -> Iterator[None]:
        # the bars refresh from a thread of their own: stop it (wait until it has ended) while
        # the figures' worker processes are forked, so that they can be
        bars.stop()
        deadline = time.monotonic() + 1.0
        while threading.active_count() > threads and time.monotonic() < deadline:
            time.sleep(0.001)
        try:
            yield
        finally:
            bars.start()

    with bars, reporting(show), paused_while_forking(stopped):
        yield
