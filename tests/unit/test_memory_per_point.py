"""The solver's memory per point, as the performance page and the sweep guide state it."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

import upsidedown as ud
from upsidedown.statics import compiled


@pytest.mark.parametrize(("kernel", "low", "high"), [("numpy", 330, 530), ("numba", 180, 260)])
def test_a_solve_peaks_at_a_stated_size_a_point(monkeypatch, kernel, low, high):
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
    # the NumPy path: "about 430 bytes a point, its results included" (measured 420-440);
    # the compiled flat solve writes the results and little else: about 210 (the results'
    # 22 floats and 3 counters are 201 bytes)
    assert low < peak / n < high, peak / n
    assert kept / n < peak / n
