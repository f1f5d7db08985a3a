"""The force table's interpolant (upsidedown.magnetics.finite.spline) against SciPy's.

Truths used: SciPy's not-a-knot interpolating spline (``make_interp_spline`` along each axis,
evaluated by ``NdBSpline``), an independent construction and evaluation of the same function;
the tabulated values at the grid's nodes; the same points evaluated alone and among others.
"""

import numpy as np
import pytest

from upsidedown.magnetics.finite import ForceTable, MagnetBody, TableSpec
from upsidedown.magnetics.finite.spline import UniformCubicSpline

GRID = (np.linspace(-1.2, 1.2, 9), np.linspace(0.0, 1.0, 6), np.linspace(-0.7, 0.7, 5))
rng = np.random.default_rng(3)


def scipy_spline(values):
    from scipy.interpolate import NdBSpline, make_interp_spline

    coef, knots = values, []
    for axis, grid in enumerate(GRID):
        spl = make_interp_spline(grid, coef, k=3, axis=axis)
        coef = np.moveaxis(spl.c, 0, axis)
        knots.append(spl.t)
    return NdBSpline(tuple(knots), coef, 3)


@pytest.fixture(scope="module")
def values():
    """Smooth values with some structure, plus noise (the spline interpolates any values)."""
    p, w, d = np.meshgrid(*GRID, indexing="ij")
    smooth = np.stack([np.sin(2 * p) * np.exp(-w), np.cos(p + d) * w**2, p * d - w], -1)
    return smooth + 0.1 * rng.normal(size=smooth.shape)


@pytest.fixture(scope="module")
def spline(values):
    return UniformCubicSpline([g[0] for g in GRID], [g[1] - g[0] for g in GRID], values)


def points(n, last=None):
    x = [rng.uniform(g[0], g[-1], n) for g in GRID]
    for axis, g in enumerate(GRID):  # the ends and the nodes
        x[axis][: 2 * g.size] = np.concatenate([g, g[::-1]])
    if last is not None:
        x[2] = np.full(n, last)
    return x


@pytest.mark.parametrize("last", [None, 0.0, 0.7, -0.31])
def test_equals_scipy_not_a_knot_spline(spline, values, last):
    x = points(3000, last)
    want = scipy_spline(values)(np.stack(x, -1))
    np.testing.assert_allclose(spline(*x), want, rtol=0, atol=1e-12 * np.abs(values).max())


def test_reproduces_the_nodes(spline, values):
    x = [a.ravel() for a in np.meshgrid(*GRID, indexing="ij")]
    got = spline(*x).reshape(values.shape)
    np.testing.assert_allclose(got, values, rtol=0, atol=1e-12 * np.abs(values).max())


def test_a_point_does_not_depend_on_the_others(spline):
    """Bit for bit: alone, among points of the same last coordinate (the summed plane), among
    points of other last coordinates (the four planes per point), in other chunks."""
    x = points(5000)
    x[2][:2500] = 0.2  # half of them share a tilt
    mixed = spline(*x)
    for i in (0, 1, 2499, 2500, 4999):
        alone = spline(*(a[i : i + 1] for a in x))
        np.testing.assert_array_equal(alone[0], mixed[i])
    same = spline(*(a[:2500] for a in x))
    np.testing.assert_array_equal(same, mixed[:2500])
    shifted = spline(*(a[7:] for a in x))
    np.testing.assert_array_equal(shifted, mixed[7:])


def test_force_table_correction_equals_its_scipy_reference():
    body = MagnetBody.cylinder(0.0135, 0.0067, 1.0)
    table = ForceTable.build(body, body, TableSpec(n_psi=9, n_w=6, n_delta=5, mesh_level=1))
    spec = table.spec
    psi = rng.uniform(-spec.psi_max_rad, spec.psi_max_rad, 500)
    w = rng.uniform(0, 1, 500)
    for delta in (rng.uniform(-spec.delta_max_rad, spec.delta_max_rad, 500), np.zeros(500)):
        got = table.correction(psi, w, delta)
        want = table.reference_correction(psi, w, delta)
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.abs(table.values).max())
