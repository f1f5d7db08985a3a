"""A sweep streamed to its file chunk by chunk (stream_sweep) writes the file save() writes
from the in-memory sweep, with memory bounded by the chunk, not the grid."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
import xarray as xr

from upsidedown.design import prototype
from upsidedown.studies.sweep import (
    MAX_STREAMED_POINTS,
    SweepError,
    load,
    save,
    stream_sweep,
    sweep,
)
from upsidedown.studies.sweep_files import flat_slabs
from upsidedown.studies.sweep_spec import point_bytes

ROBOT = prototype()
# three axes and chunks of 10 points: chunks start and end inside rows of every axis
FLAT = {
    "t": np.linspace(0.001, 0.006, 7),
    "theta": np.radians(np.linspace(-90.0, 90.0, 11)),
    "gamma": np.radians([0.0, 5.0, 10.0]),
}
CYLINDER = {"theta": np.radians(np.linspace(-90.0, 90.0, 9)), "rho": np.array([0.1, 0.3, 1.0])}
CASES = [
    pytest.param(FLAT, {}, id="flat-3d"),
    pytest.param(CYLINDER, {"surface": "cylinder"}, id="cylinder"),
    pytest.param(
        {"park_offset": np.linspace(0.0, 0.04, 6), "master_mass": np.array([0.2, 1.2])},
        {"quantities": ["traction_margin", "iterations"]},
        id="parking-iterations",
    ),
]


@pytest.mark.parametrize(("over", "options"), CASES)
@pytest.mark.parametrize("suffix", [".nc", ".csv"])
def test_the_streamed_file_is_the_saved_sweep(tmp_path, over, options, suffix):
    in_memory = sweep(ROBOT, over, chunk_size=10, **options)
    saved = save(in_memory, tmp_path / f"saved{suffix}")
    summary = stream_sweep(ROBOT, over, tmp_path / f"streamed{suffix}", chunk_size=10, **options)
    assert summary.path == tmp_path / f"streamed{suffix}"
    xr.testing.assert_identical(load(summary.path), in_memory)
    if suffix == ".csv":  # the same text, line by line
        assert summary.path.read_bytes() == saved.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([saved.name, summary.path.name])
    # the summary, gathered chunk by chunk, is the Dataset's
    assert summary.dims == dict(in_memory.sizes)
    assert summary.points == in_memory["ok"].size
    assert summary.ok_points == int(in_memory["ok"].sum())
    assert summary.failures == int(np.bitwise_or.reduce(in_memory["failures"].values.ravel()))
    margin = in_memory["traction_margin"].values
    finite = margin[np.isfinite(margin)]
    assert summary.traction_margin_range == (finite.min(), finite.max())


@pytest.mark.parametrize("shape", [(5,), (3, 4), (2, 3, 4), (3, 1, 5, 2)])
def test_flat_slabs_cover_every_point_once_in_order(shape):
    grid = np.arange(np.prod(shape)).reshape(shape)
    size = grid.size
    for start in range(size):
        for stop in range(start + 1, size + 1):
            pieces = list(flat_slabs(shape, start, stop))
            assert len(pieces) <= 2 * len(shape) - 1
            assert [a for _, a, _ in pieces] == [start] + [b for _, _, b in pieces[:-1]]
            assert pieces[-1][2] == stop
            for index, a, b in pieces:
                np.testing.assert_array_equal(grid[index].ravel(), np.arange(a, b))


def test_memory_is_bounded_by_the_chunk_not_the_grid(tmp_path):
    """Traced allocations (NumPy's arrays are traced) peak at a few chunks: 400,000 points'
    results are 59.6 MB (149 bytes a point); a chunk of 5,000 points: 0.75 MB of results and
    about 10 MB of the solver's temporaries (about 2 kB a point)."""
    over = {"t": np.linspace(0.001, 0.006, 400), "theta": np.radians(np.linspace(-90, 90, 1000))}
    results = 400_000 * point_bytes(18)
    stream_sweep(ROBOT, FLAT, tmp_path / "warm.nc")  # the imports' memory, once
    tracemalloc.start()
    try:
        stream_sweep(ROBOT, over, tmp_path / "s.nc", chunk_size=5_000)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < results / 4, f"peak {peak / 1e6:.1f} MB for {results / 1e6:.1f} MB of results"
    assert load(tmp_path / "s.nc")["ok"].shape == (400, 1000)


def test_an_error_while_streaming_leaves_nothing(tmp_path, monkeypatch):
    from upsidedown.studies import sweep as sweep_mod

    calls = []

    def failing(spec, start, stop):
        calls.append(start)
        if len(calls) == 3:
            raise KeyboardInterrupt  # Ctrl-C in the third chunk, after two were written
        return solve(spec, start, stop)

    solve = sweep_mod._solve_chunk
    monkeypatch.setattr(sweep_mod, "_solve_chunk", failing)
    for suffix in (".nc", ".csv"):
        calls.clear()
        with pytest.raises(KeyboardInterrupt):
            stream_sweep(ROBOT, FLAT, tmp_path / f"s{suffix}", chunk_size=10)
        assert list(tmp_path.iterdir()) == []


def test_streamed_sweeps_refuse_a_grid_over_their_limit_and_an_unknown_type(tmp_path):
    big = {"t": np.linspace(0.001, 0.006, 100_000), "theta": np.linspace(-1.5, 1.5, 30_000)}
    assert MAX_STREAMED_POINTS < 100_000 * 30_000
    with pytest.raises(SweepError, match=r"limit of 2,000,000,000 .* GB of its file"):
        stream_sweep(ROBOT, big, tmp_path / "s.nc")
    with pytest.raises(SweepError, match=r"unknown output type '\.txt'"):
        stream_sweep(ROBOT, FLAT, tmp_path / "s.txt")
    assert list(tmp_path.iterdir()) == []
