"""Empty design batches: the geometry and every solver return empty arrays, no error."""

from __future__ import annotations

import numpy as np
import pytest

from upsidedown.analysis import make_params
from upsidedown.design import prototype
from upsidedown.geometry import cart_contacts
from upsidedown.statics import solve_cylinder, solve_flat, solve_parked


def test_cart_contacts_of_empty_batches_are_empty():
    empty = np.array([])
    flat = cart_contacts(0.03, -0.03, empty, 0.01)
    assert flat.axis is None and flat.wheel[0].shape == (0,) and flat.skid_normal[1].shape == (0,)
    bend = cart_contacts(0.03, -0.03, 0.005, 0.01, surface_radius=empty)
    assert bend.axis is not None and bend.axis[0].shape == (0,)
    assert bend.wheel[1].shape == (0,) and bend.wheel_tangent[0].shape == (0,)


@pytest.mark.parametrize(
    "solve",
    [
        lambda p, t: solve_flat(p, t, -np.pi / 2),
        lambda p, t: solve_cylinder(p, t, 0.0, 0.3),
        lambda p, t: solve_cylinder(p, t, 0.0, 0.3, concave=False),
        lambda p, t: solve_cylinder(p, 0.003, 0.0, t * 100),  # an empty array of radii
        lambda p, t: solve_parked(p, t, 0.0, 0.01),
    ],
    ids=["flat", "concave", "convex", "empty-radii", "parked"],
)
def test_solvers_accept_an_empty_batch(solve):
    params = make_params(prototype())
    for shape in ((0,), (0, 3)):
        eq = solve(params, np.full(shape, 0.003))
        assert eq.traction_margin.shape == shape
        assert eq.failures.shape == shape
        assert eq.slave_x_m.shape == shape
