"""The solver's memory per point, as the performance page and the sweep guide state it."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

import upsidedown as ud
from upsidedown.statics import compiled


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
def test_a_solve_peaks_at_about_430_bytes_a_point(monkeypatch, kernel):
    if kernel == "numba":
        pytest.importorskip("numba")
    monkeypatch.setenv(compiled.KERNEL_VARIABLE, kernel)
    params = ud.Params.from_robot(ud.prototype())
    n = 100_000
    rng = np.random.default_rng(0)
    t, theta = rng.uniform(0.001, 0.006, n), rng.uniform(-1.5, 1.5, n)
    ud.solve_flat(params, t[:100], theta[:100])  # imports and compiled loops loaded first
    tracemalloc.start()
    try:
        result = ud.solve_flat(params, t, theta)
        kept, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert np.asarray(result.traction_margin).shape == (n,)
    # "about 430 bytes a point of the block, its results included" (measured 420-440)
    assert 330 < peak / n < 530, peak / n
    assert kept / n < peak / n
