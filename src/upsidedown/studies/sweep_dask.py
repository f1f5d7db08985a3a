"""A sweep's chunks as tasks on a Dask cluster (the ``dask`` extra).

:func:`run_on_dask` is the Dask side of :func:`upsidedown.studies.sweep.sweep` and
:func:`~upsidedown.studies.sweep.stream_sweep`: ``"local"`` starts a cluster of threads in this
process (one worker, two threads), ``"local:N"`` one of ``N`` worker processes of one thread
each, and an address (``tcp://host:8786``) connects to a running scheduler. A few chunks per
worker thread are in flight at a time, and their results are handed on in order: the
coordinator holds a bounded number of chunks, whatever the grid's size.
"""

from __future__ import annotations

from collections.abc import Callable

from ..errors import SweepError

__all__ = ["run_on_dask", "local_cluster", "IN_FLIGHT_PER_THREAD"]

#: Chunks submitted per worker thread ahead of the next one handed on: enough that no
#: worker waits for the coordinator, few enough that memory stays a few chunks.
IN_FLIGHT_PER_THREAD = 2


def local_cluster(workers: int):
    """The cluster ``"local:N"`` starts: ``workers`` processes of one thread each (the
    compiled search holds Python's lock, so threads of one process would take turns).

    The workers keep the C library's own memory trimming: Dask's default for its workers
    (``MALLOC_TRIM_THRESHOLD_=65536``) turns every large temporary of the solver into fresh
    pages from the system, measured at 1.6x the CPU time of a sweep.
    """
    import dask.config
    from distributed import LocalCluster

    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}):
        return LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        )


def _client(address: str):
    """A client of the cluster ``address`` and the cluster started for it (or None)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError as err:  # pragma: no cover - dask is an optional extra
        raise SweepError("dask sweeps need the 'dask' extra: pip install upsidedown[dask]") from err
    if address == "local":
        # threads in this process: the chunks are NumPy work that releases the GIL
        cluster = LocalCluster(
            n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
        )
        return Client(cluster, set_as_default=False), cluster
    if address.startswith("local:"):
        cluster = local_cluster(int(address.removeprefix("local:")))
        return Client(cluster, set_as_default=False), cluster
    import dask.config

    # how long to wait for the scheduler: Dask's own setting (30 s unless configured)
    timeout = dask.config.get("distributed.comm.timeouts.connect")
    try:
        # not the default client: a client that fails to connect would otherwise leave
        # Dask's global scheduler set to it, for every later computation in the process
        return Client(address, timeout=timeout, set_as_default=False), None
    except (OSError, TimeoutError) as err:
        raise SweepError(f"cannot reach the Dask scheduler at {address}: {err}") from err
    except ValueError as err:  # an address Dask cannot read: an unknown scheme
        raise SweepError(f"not a Dask scheduler address: {address!r} ({err})") from err


def run_on_dask(
    solve: Callable, spec, bounds, sink: Callable, advance: Callable, address: str
) -> None:
    """Run ``solve(spec, start, stop)`` for every chunk of ``bounds`` on the cluster
    ``address``; hand the results to ``sink(start, stop, chunk)`` in order, calling
    ``advance()`` after each."""
    from distributed import as_completed

    client, cluster = _client(address)
    try:
        threads = sum(client.nthreads().values()) or 1
        window = max(2, IN_FLIGHT_PER_THREAD * threads)
        [remote_spec] = client.scatter([spec], broadcast=True)
        running = as_completed(loop=client.loop)
        index_of = {}
        submitted = 0

        def submit_up_to(limit: int) -> None:
            nonlocal submitted
            while submitted < min(limit, len(bounds)):
                start, stop = bounds[submitted]
                future = client.submit(solve, remote_spec, start, stop, pure=False)
                index_of[future.key] = submitted
                running.add(future)
                submitted += 1

        done: dict[int, object] = {}
        handed = 0
        submit_up_to(window)
        for future in running:
            done[index_of.pop(future.key)] = future.result()
            future.release()
            while handed in done:
                sink(*bounds[handed], done.pop(handed))
                handed += 1
                advance()
            submit_up_to(handed + window)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
