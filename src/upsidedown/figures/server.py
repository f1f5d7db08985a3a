"""Figures made in other processes, while the caller goes on.

One forked process, the figures' server, imports what every figure needs (the preload:
Matplotlib, xarray and its NetCDF writer, SciPy's root finders, about a second of CPU time)
while the process that forked it carries on (``upsidedown run`` computes its analyses
meanwhile, on the other core). The server then forks the workers, which share what it has
imported, hands them the figures, heaviest first, and sends each figure back to the caller in
the order asked for.

The server, not the caller, imports and forks: on two cores the caller's analyses then run
during the imports instead of after them, and the caller never imports Matplotlib.
"""

from __future__ import annotations

import contextlib
import gc
import multiprocessing as mp
import os
import pickle
import signal
import threading
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from ..io.atomic import signals_deferred
from ..progress import forking, reporting

__all__ = ["served"]


@contextlib.contextmanager
def served(
    names: Sequence[str],
    order: Sequence[str],
    job: Callable[[str], Any],
    workers: int,
    unless_threads: bool = True,
) -> Iterator[Callable[[], Any] | None]:
    """``job(name)`` for each of ``names`` in ``workers`` processes of a forked server.

    ``order`` is the order in which the workers take them (the heaviest first). Yields a
    function that returns the next result in ``names`` order (waiting for it) and raises here
    what a worker raised; or None, for one worker, and (with ``unless_threads``) when this
    process runs other threads while forking (forking them can deadlock): the caller then
    runs the jobs itself. Leaving the block before every result is received (an error,
    Ctrl-C) stops the server and its workers.
    """
    if workers <= 1:
        yield None
        return
    context = mp.get_context("fork")
    receiving, sending = context.Pipe(duplex=False)
    server = None
    expected = len(names)

    def receive() -> Any:
        nonlocal expected
        try:
            status, value = receiving.recv()
        except EOFError:
            server.join()
            raise RuntimeError(
                f"the figures' process ended (exit code {server.exitcode}) before sending "
                "every figure"
            ) from None
        expected -= 1
        if status == "error":
            raise value
        return pickle.loads(value)

    try:
        # a caller's thread (progress bars) stops meanwhile; a signal that arrives meanwhile
        # is handled after the fork (Python ignores what a handler raises in the fork's
        # callbacks), here, where the server is stopped again
        with forking(), signals_deferred():
            if not (unless_threads and threading.active_count() > 1):
                server = context.Process(
                    target=_serve,
                    args=(sending, list(names), list(order), job, workers, gc.isenabled()),
                    name="upsidedown-figures",
                )
                server.start()
        sending.close()  # the server's end: the pipe reports the end when the server ends
        yield None if server is None else receive
    finally:
        sending.close()
        if server is not None:
            if expected:  # not every result wanted (an error, Ctrl-C): stop it and its workers
                server.terminate()
                server.join(_STOP_WAIT_S)
                if server.is_alive():  # pragma: no cover - a SIGTERM before its handlers
                    server.kill()
            server.join()  # otherwise it ends on its own once its workers have
        receiving.close()


def _serve(
    sending, names: list[str], order: list[str], job, workers: int, collecting: bool
) -> None:
    """The server's life: preload, fork the workers, send the results in order."""
    # Ctrl-C reaches the whole process group: the caller handles it and stops this process;
    # SIGTERM (the caller's terminate) ends the workers with this process (the ``with``
    # below); the command line's SIGHUP handler, inherited by fork, cleans up the caller's
    # files and is not this process's to run
    parent = os.getppid()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _raise_exit)
    if hasattr(signal, "SIGHUP"):
        signal.signal(signal.SIGHUP, _raise_exit)
    try:
        with reporting(None):
            gc.disable()  # no full collection walks the many objects the preload's imports make
            _preload()
            gc.freeze()  # the workers' collections skip what they share with this process
            context = mp.get_context("fork")
            with contextlib.ExitStack() as stack:  # leaving it early stops the workers
                with signals_deferred():  # handled after the fork, not lost in its callbacks
                    pool = stack.enter_context(
                        context.Pool(workers, initializer=_quiet_worker, initargs=(collecting,))
                    )
                pending = {name: pool.apply_async(_pickled, (job, name)) for name in order}
                for name in names:
                    sending.send(("ok", _waited(pending[name], parent)))
                pool.close()
                pool.join()
    except (SystemExit, BrokenPipeError):  # stopped, or the caller is gone: nothing to say
        raise SystemExit(0) from None
    except BaseException as exc:  # an import, a worker's figure: raised in the caller
        sending.send(("error", _picklable(exc)))
    finally:
        sending.close()


def _waited(result, parent: int, poll_s: float = 0.5):
    """``result.get()``; ``SystemExit`` once the caller is gone (killed: it cannot stop this
    process), which stops the workers too."""
    while True:
        try:
            return result.get(poll_s)
        except mp.TimeoutError:
            if os.getppid() != parent:
                raise SystemExit(0) from None


def _pickled(job, name: str) -> bytes:
    # what the worker made, pickled once, here: the server passes the bytes on untouched
    return pickle.dumps(job(name), protocol=pickle.HIGHEST_PROTOCOL)


#: How long a stopped server may take to stop its workers before it is killed (s).
_STOP_WAIT_S = 10.0


def _raise_exit(signum, frame) -> None:
    raise SystemExit(128 + signum)


def _picklable(exc: BaseException) -> BaseException:
    try:
        pickle.dumps(exc)
    except Exception:  # noqa: BLE001 - any exception that cannot travel is described instead
        return RuntimeError(f"{type(exc).__name__}: {exc}")
    return exc


def _quiet_worker(collecting: bool = True) -> None:
    # the server froze what it shares with the workers (gc.freeze) and stopped collecting
    # while it imported: a worker collects only what it makes itself (walking the shared
    # objects would cost time and copy the server's memory pages)
    if collecting:
        gc.enable()
    # Ctrl-C reaches the whole process group: the caller handles it and stops the server,
    # which stops the workers; SIGTERM simply ends a worker (the pool's terminate)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "SIGHUP"):
        signal.signal(signal.SIGHUP, signal.SIG_DFL)
    _WORKER_PROGRESS.enter_context(reporting(None))


def _preload() -> None:
    """Import and warm up what every worker needs (the model's solvers and sweeps, xarray and
    its NetCDF writer, Matplotlib with its fonts and contouring) once, in the server, before
    forking: the workers share it instead of each importing it again (about 1 s of CPU time
    each)."""
    import scipy.optimize  # noqa: F401, PLC0415 - the parking profile's root finder
    import xarray as xr  # noqa: PLC0415

    from .. import spatial  # noqa: F401, PLC0415 - the heading map
    from ..studies import sweep  # noqa: F401, PLC0415 - the response surfaces
    from .style import new_figure, render_data, render_figure  # noqa: PLC0415

    render_data(xr.Dataset({"x": ("i", [0.0])}, attrs={"title": "warm-up"}), "warm-up")
    fig, ax = new_figure(width=1.0, height=1.0)
    fig.colorbar(ax.contourf([[0.0, 1.0], [1.0, 2.0]], hatches=["//"]), ax=ax)
    ax.set_title("warm-up")
    render_figure(fig, ("png",))


#: Keeps a worker's ``reporting(None)`` open for the worker's life.
_WORKER_PROGRESS = contextlib.ExitStack()
