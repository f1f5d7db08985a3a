"""The finite magnets' compiled arctangent and logarithm (:mod:`upsidedown.statics.
compiled_math`) against NumPy's: within one unit in the last place over the table's poses
and the ends of every range reduction; and the interaction they serve, the lanes' against the
one-point function's, to the last bit (``test_compiled_finite.py`` compares the whole solves).

Skipped where Numba is not installed (the ``fast`` extra).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba")

import numba  # noqa: E402
from compiled_checks import ulps  # noqa: E402

from upsidedown.statics import compiled_math  # noqa: E402
from upsidedown.statics.compiled import point_function  # noqa: E402

# compiled as the package compiles them (NumPy's error model: 1 / 0 is inf, not an error)
_direction = point_function(compiled_math.direction)
_logarithm = point_function(compiled_math.logarithm)


@numba.njit
def _directions(y, x, out):
    for i in range(y.shape[0]):
        out[i] = _direction(y[i], x[i])


@numba.njit
def _logarithms(x, out):
    for i in range(x.shape[0]):
        out[i] = _logarithm(x[i])


def directions(y, x):
    """:func:`compiled_math.direction` of each pair, the arrays broadcast."""
    y, x = (np.ascontiguousarray(a, dtype=float) for a in np.broadcast_arrays(y, x))
    out = np.empty(y.size)
    _directions(y.ravel(), x.ravel(), out)
    return out.reshape(y.shape)


def test_direction_is_arctan2_within_one_ulp_for_a_slave_below_the_master():
    rng = np.random.default_rng(0)
    # the table's poses: a slave 0.1-60 mm below the master, at any angle short of beside it
    depth = 10.0 ** rng.uniform(-4, np.log10(0.06), 400_000)
    side = depth * np.tan(rng.uniform(-np.pi / 2, np.pi / 2, depth.size))
    assert ulps(directions(side, depth), np.arctan2(side, depth)).max() <= 1.0
    # the reductions' ends (|y / x| = 7/16, 11/16, 19/16, 39/16) and either side of them
    ends = np.array([0.4375, 0.6875, 1.1875, 2.4375])
    ratio = np.concatenate([ends, np.nextafter(ends, 0), np.nextafter(ends, 9)])
    ratio = np.concatenate([ratio, -ratio])
    x = 10.0 ** rng.uniform(-5, 0, (ratio.size, 50))
    y = ratio[:, None] * x
    assert ulps(directions(y, x), np.arctan2(y, x)).max() <= 1.0
    # far from the axis and next to it, and huge and tiny sides
    y = np.array([0.0, 1e-300, -1e-300, 5e-324, 1e-20, 1e20, -1e300, np.inf, -np.inf, np.nan])
    x = np.ones_like(y)
    assert ulps(directions(y, x), np.arctan2(y, x)).max() <= 1.0
    assert np.isnan(directions(1.0, np.nan))


def test_logarithm_within_one_ulp_over_its_range():
    rng = np.random.default_rng(1)
    powers = np.sqrt(2.0) * 2.0 ** np.arange(6)
    x = np.concatenate([
        rng.uniform(1.0, compiled_math.LOG_MAX, 1_000_000),
        1.0 + rng.uniform(0.0, 1e-6, 10_000),  # next to 1, where ln x is about x - 1
        [1.0, np.nextafter(1.0, 2.0), np.nextafter(compiled_math.LOG_MAX, 0.0), np.nan],
        powers, np.nextafter(powers, 0.0), np.nextafter(powers, np.inf), 2.0 ** np.arange(6),
    ])  # fmt: skip
    got = np.empty_like(x)
    _logarithms(x, got)
    assert ulps(got, np.log(x)).max() <= 1.0
    assert got[x == 1.0][0] == 0.0
