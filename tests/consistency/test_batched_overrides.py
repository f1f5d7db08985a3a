"""Array overrides of any parameter give the same answers as one design at a time."""

import numpy as np
import pytest

import upsidedown as ud


@pytest.mark.parametrize(
    "name, values",
    [
        ("slave_skid_friction", [0.02, 0.05, 0.1]),
        ("slave_wheel_friction", [0.0, 0.01, 0.05]),
        ("master_skid_friction", [0.02, 0.05, 0.1]),
        ("master_wheel_friction", [0.5, 0.67, 0.9]),
        ("master_mass", [0.2, 0.4, 0.8]),
        ("magnet_moment", [0.6, 0.995, 1.4]),
    ],
)
@pytest.mark.parametrize("surface", ["flat", "cylinder"])
def test_batched_override_equals_scalar_designs(name, values, surface):
    robot = ud.prototype()

    def solve(params):
        if surface == "flat":
            return ud.solve_flat(params, 0.003, np.radians(-20.0))
        return ud.solve_cylinder(params, 0.003, np.radians(-20.0), 0.3)

    batched = solve(ud.Params.from_robot(robot, **{name: np.array(values)}))
    assert batched.shape == (3,)
    for i, value in enumerate(values):
        single = solve(ud.Params.from_robot(robot, **{name: value}))
        np.testing.assert_allclose(batched.traction_margin[i], single.traction_margin, rtol=1e-9)
        np.testing.assert_allclose(
            batched.master_wheel_normal_N[i], single.master_wheel_normal_N, rtol=1e-9
        )
        assert batched.failures[i] == single.failures
