"""The bends' compiled cosine and sine (:mod:`upsidedown.statics.compiled_trig`) against libm's
(NumPy's ``cos`` and ``sin``): within 1 ulp everywhere in its range, libm's own beyond it, the
lanes' turns the same as the one-point function's.

Skipped where Numba is not installed (the ``fast`` extra).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba")

import numba  # noqa: E402
from compiled_checks import ulps  # noqa: E402

from upsidedown.statics import compiled_lanes, compiled_trig  # noqa: E402
from upsidedown.statics.compiled import CONCAVE, CONVEX  # noqa: E402


@pytest.fixture(scope="module")
def cos_sin():
    """A compiled loop over :func:`compiled_trig.cos_sin`: ``(cos x, sin x)`` of an array."""
    function = compiled_trig.point_functions()[1]

    @numba.njit
    def both(x, cosines, sines):
        for i in range(x.shape[0]):
            cosines[i], sines[i] = function(x[i])

    def run(x):
        cosines, sines = np.empty_like(x), np.empty_like(x)
        both(x, cosines, sines)
        return cosines, sines

    return run


def angles(rng):
    quarter_turns = rng.integers(-120_000, 120_000, 100_000) * (np.pi / 2)
    return {
        "a bend's turns": rng.uniform(np.pi - 2.0, np.pi + 2.0, 1_000_000),
        "a few turns": rng.uniform(-10.0, 10.0, 1_000_000),
        "up to the range's end": rng.uniform(-1.0, 1.0, 200_000) * compiled_trig.REDUCED_MAX,
        # where the reduction cancels most: next to multiples of pi/2
        "next to quarter turns": np.concatenate(
            [
                quarter_turns,
                np.nextafter(quarter_turns, np.inf),
                np.nextafter(quarter_turns, -np.inf),
            ]
        ),  # fmt: skip
        "tiny": np.concatenate([[0.0, -0.0, 5e-324, -5e-324], np.geomspace(1e-300, 1e-3, 1000)]),
    }


def test_within_one_ulp_of_libm_in_its_range(cos_sin):
    for name, x in angles(np.random.default_rng(3)).items():
        cosines, sines = cos_sin(x)
        assert ulps(cosines, np.cos(x)).max() <= 1.0, name
        assert ulps(sines, np.sin(x)).max() <= 1.0, name
        assert np.array_equal(np.signbit(sines), np.signbit(np.sin(x))), name  # -0.0 too
    # and mostly the same bits: it is fdlibm's algorithm, libm rounds the same way mostly
    x = angles(np.random.default_rng(4))["a bend's turns"]
    assert (cos_sin(x)[0] == np.cos(x)).mean() > 0.9


def test_libm_beyond_its_range_and_nan_where_libm_has_nan(cos_sin):
    edge = compiled_trig.REDUCED_MAX
    x = np.array([np.nextafter(edge, np.inf), -2 * edge, 1e10, 1e300, np.inf, -np.inf, np.nan])
    with np.errstate(invalid="ignore"):
        want = np.cos(x), np.sin(x)
    for got, expected in zip(cos_sin(x), want, strict=True):
        np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize("kind", [CONCAVE, CONVEX])
def test_the_lanes_turns_are_the_one_point_function_s(cos_sin, kind):
    compiled_lanes.point_functions()
    turns = compiled_lanes._TURNS

    @numba.njit
    def lanes_turns(kind, lanes):
        turns(kind, lanes)

    rng = np.random.default_rng(5)
    lanes = np.zeros(compiled_lanes.LANE_SIZE)
    q = np.concatenate([rng.uniform(-1.0, 1.0, compiled_lanes.LANES - 2), [3e5, np.nan]])
    lanes[compiled_lanes.Q : compiled_lanes.Q + compiled_lanes.LANES] = q
    lanes_turns(kind, lanes)
    beta = np.pi + (q if kind == CONCAVE else -q)
    want_cos, want_sin = cos_sin(beta)
    rows = slice(0, compiled_lanes.LANES)
    np.testing.assert_array_equal(lanes[compiled_lanes.COS_BETA :][rows], want_cos)
    np.testing.assert_array_equal(lanes[compiled_lanes.SIN_BETA :][rows], want_sin)
