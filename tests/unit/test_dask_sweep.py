"""The Dask backend of the sweep engine gives the same Dataset as the in-memory path."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from upsidedown.design import prototype
from upsidedown.studies.sweep import SweepError, sweep

pytest.importorskip("distributed")

ROBOT = prototype()


def test_local_cluster_matches_in_memory_flat_and_cylinder():
    over = {"t": np.linspace(0.001, 0.006, 5), "theta": np.radians(np.linspace(-90.0, 90.0, 9))}
    for surface in ("flat", "cylinder"):
        direct = sweep(ROBOT, over, surface=surface, chunk_size=7)
        remote = sweep(ROBOT, over, surface=surface, chunk_size=7, dask="local")
        xr.testing.assert_identical(remote, direct)
        assert remote["ok"].any() and not remote["ok"].all()  # a sweep with both outcomes


def test_local_cluster_parking_with_overrides():
    over = {"park_offset": np.linspace(0.0, 0.04, 6), "master_mass": np.array([0.2, 1.2])}
    direct = sweep(ROBOT, over, chunk_size=4, quantities=["traction_margin"])
    remote = sweep(ROBOT, over, chunk_size=4, quantities=["traction_margin"], dask="local")
    xr.testing.assert_identical(remote, direct)


def test_unreachable_scheduler_is_a_named_error():
    import dask.config

    with (
        dask.config.set({"distributed.comm.timeouts.connect": "0.5s"}),
        pytest.raises(SweepError, match="cannot reach the Dask scheduler"),
    ):
        sweep(ROBOT, {"t": np.array([0.003])}, dask="tcp://127.0.0.1:1")


@pytest.mark.parametrize("address", ["ftp://x", "tcp://127.0.0.1:1", "local"])
def test_a_dask_sweep_leaves_dasks_global_scheduler_as_it_was(address):
    """A client made for a sweep is never Dask's default: one that failed to connect used to
    leave the global scheduler set to it, and a later, local sweep then failed (exit 70)."""
    import dask.config

    before = dask.config.get("scheduler", None)
    with dask.config.set({"distributed.comm.timeouts.connect": "0.5s"}):
        try:
            sweep(ROBOT, {"t": np.array([0.003])}, dask=address)
        except SweepError:
            assert address != "local"
    assert dask.config.get("scheduler", None) == before
    assert bool(sweep(ROBOT, {"t": np.array([0.003])})["ok"].size)  # and the next one runs


def test_local_worker_processes_match_in_memory_and_stream_in_order(tmp_path):
    """``local:2``: two worker processes of one thread; chunks finish out of order, the file
    gets them in order (a CSV must), the results are the in-memory sweep's."""
    from upsidedown.studies.sweep import load, stream_sweep

    over = {"t": np.linspace(0.001, 0.006, 5), "theta": np.radians(np.linspace(-90.0, 90.0, 9))}
    direct = sweep(ROBOT, over, chunk_size=4)
    remote = sweep(ROBOT, over, chunk_size=4, dask="local:2")
    xr.testing.assert_identical(remote, direct)
    summary = stream_sweep(ROBOT, over, tmp_path / "s.csv", chunk_size=4, dask="local:2")
    xr.testing.assert_identical(load(summary.path), direct)


@pytest.mark.parametrize("address", ["local:0", "local:two", "local:", "locally"])
def test_a_bad_local_cluster_is_a_named_error(address):
    with pytest.raises(SweepError, match=f"dask .*{address!r}"):
        sweep(ROBOT, {"t": np.array([0.003])}, dask=address)
