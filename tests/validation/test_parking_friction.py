"""Coulomb friction mu |N| (Eq. 9) where the parked slave's normal forces are negative (Fig. 9).

Parked at the 20 mm gap, the prototype's slave is lifted off its surface over nearly the whole
drive-away: the slot's far wall presses it (a negative normal force), and it still rubs with
mu |N| against the forward pull. The linear law mu N of Eq. 16's printed rows turns that
friction round: the bumper force came out 0.208 N at its peak instead of 0.198 N, and positive
beyond d = 48 mm where it is negative. The core's sign patterns are checked against the scalar
reference (a fixed-point iteration on the friction forces) and against the law itself.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from upsidedown.analysis import parking_profile
from upsidedown.design import prototype
from upsidedown.reference import reference_point
from upsidedown.statics import Balances, Params, flat_track
from upsidedown.statics.balances import SIGN_PATTERNS, slave_matrix

ROBOT = prototype()
FLOOR = -math.pi / 2


@pytest.fixture(scope="module")
def park():
    return parking_profile(ROBOT)


def test_the_parked_slave_is_pressed_by_the_slot_over_nearly_all_the_drive_away(park):
    eq = park.equilibrium
    negative = (eq.slave_wheel_normal_N < 0) | (eq.slave_skid_normal_N < 0)
    assert negative.mean() > 0.99
    np.testing.assert_allclose(
        eq.slave_wheel_friction_N, ROBOT.slave.wheel_friction * np.abs(eq.slave_wheel_normal_N)
    )
    np.testing.assert_allclose(
        eq.slave_skid_friction_N, ROBOT.slave.skid_friction * np.abs(eq.slave_skid_normal_N)
    )


def test_bumper_force_of_fig_9_peaks_at_0_198_N_and_turns_negative_beyond_48_mm(park):
    bumper = park.equilibrium.slave_virtual_force_N
    k = int(np.argmax(bumper))
    assert bumper[k] == pytest.approx(0.19845, abs=1e-4)
    assert park.offsets_m[k] == pytest.approx(0.0129, abs=2e-4)
    sign = np.nonzero(np.diff(np.sign(bumper[1:])))[0] + 1  # the first point is ~0
    assert sign.size == 1 and park.offsets_m[sign[0]] == pytest.approx(0.0479, abs=2e-4)
    assert np.all(bumper[park.offsets_m > 0.049] < 0)


def test_the_linear_law_gives_the_old_bumper_force(park):
    """What changed is the law, nothing else: the pressed pattern's solution (mu N) at the
    same poses is the old curve, peaking at 0.208 N."""
    params = Params.from_robot(ROBOT)
    solver = Balances(params, flat_track(params, 0.02, 0.0, 0.0), FLOOR)
    (fx, fy, tau), _ = solver.slave_loads(-park.offsets_m)
    inv = solver.slave_inv
    linear = -(inv[..., 4, 0] * fx + inv[..., 4, 1] * fy + inv[..., 4, 4] * tau)
    assert np.max(linear) == pytest.approx(0.20822, abs=1e-4)
    assert np.all(linear[park.offsets_m > 0.049] > 0)  # the wrong sign


@pytest.mark.parametrize("offset", [0.005, 0.0129, 0.03, 0.0479, 0.08, 0.15])
def test_core_equals_the_fixed_point_reference(park, offset):
    from upsidedown.statics import solve_parked

    eq = solve_parked(Params.from_robot(ROBOT), 0.02, FLOOR, offset)
    ref = reference_point(ROBOT, "flat", 0.02, FLOOR, park_offset=offset)
    assert min(ref.slave_wheel_normal_N, ref.slave_skid_normal_N) < 0  # |N| matters here
    for key in ("slave_virtual_force_N", "slave_wheel_normal_N", "slave_skid_normal_N",
                "slave_wheel_friction_N", "slave_skid_friction_N"):  # fmt: skip
        assert float(getattr(eq, key)) == pytest.approx(getattr(ref, key), rel=1e-10, abs=1e-15)


@pytest.mark.parametrize("surface", ["flat", "concave", "convex"])
def test_one_sign_pattern_fits_the_prototype(surface):
    """The law mu |N| is piecewise linear; its four pieces' determinants share one sign, so
    exactly one sign pattern is consistent at every load (a coherently oriented map)."""
    params = Params.from_robot(ROBOT)
    if surface == "flat":
        track = flat_track(params, 0.003, 0.0, 0.0)
    else:
        from upsidedown.statics import cylinder_track

        track = cylinder_track(params, 0.003, 0.3, surface == "concave")
    s = params.slave
    dets = [
        np.linalg.det(slave_matrix(track.slave_contacts, a * s.wheel_friction,
                                   b * s.skid_friction, track.virtual))
        for a, b in ((1.0, 1.0), *SIGN_PATTERNS)
    ]  # fmt: skip
    assert len({np.sign(d) for d in dets}) == 1
