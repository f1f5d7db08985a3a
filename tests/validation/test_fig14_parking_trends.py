"""Paper Fig. 14 (traction margin in parking and on the ramp) and Fig. 9 (forces in parking).

Trends the paper states (Section 4): for thin sheets the margin is null or negative past a
certain drive-away distance (the master cannot leave the parked slave), thicker parking gaps
help; far from the slave the master drives as if alone; lower ramp angles keep a larger margin.
The paper's dashed curve ``L = (t_park - t) / sin(gamma)`` overshoots t_park by 1/cos(gamma); the
ramp phase ends at ``(t_park - t) / tan(gamma)``, where the gap under the master reaches it.
"""

import math

import numpy as np
import pytest

from upsidedown import prototype
from upsidedown.analysis import parking_profile, ramp_profile
from upsidedown.conditions import Failure
from upsidedown.statics import Params, solve_master_alone, solve_parked

ROBOT = prototype()
FLOOR = -math.pi / 2


@pytest.fixture(scope="module")
def profiles():
    return {t: parking_profile(ROBOT, t) for t in (0.004, 0.008, 0.012, 0.016, 0.020)}


def test_fig14a_margin_falls_as_the_sheet_gets_thinner(profiles):
    worst = [profiles[t].worst_margin for t in sorted(profiles)]
    assert np.all(np.diff(worst) > 0), worst
    # thin sheet: the wheel slips somewhere on the way out, and the verdict says so
    thin = profiles[0.004]
    assert thin.worst_margin < 0
    assert thin.failures & Failure.CANNOT_DRIVE_AWAY and not thin.ok
    # the prototype's parking gap: it drives away
    assert profiles[0.020].worst_margin > 0 and profiles[0.020].ok


@pytest.mark.parametrize("t", [0.008, 0.020])
def test_fig14a_worst_margin_is_interior_and_recovers_far_away(profiles, t):
    p = profiles[t]
    margin = p.equilibrium.traction_margin
    k = int(np.argmin(margin))
    assert 0 < k < margin.size - 1  # a minimum at some s > 0, not at either end
    assert p.worst_offset_m == pytest.approx(p.offsets_m[k])
    assert margin[0] > p.worst_margin + 0.1 and margin[-1] > p.worst_margin + 0.1
    # far away the master drives as if alone (Phase F)
    alone = solve_master_alone(Params.from_robot(ROBOT), FLOOR).traction_margin[()]
    far = solve_parked(Params.from_robot(ROBOT), t, FLOOR, 0.5).traction_margin[()]
    assert far == pytest.approx(alone, abs=1e-5)
    assert margin[-1] == pytest.approx(alone, abs=2e-3)


def test_fig9_bumper_force_peaks_and_decays(profiles):
    for t in (0.008, 0.020):
        p = profiles[t]
        bumper = p.equilibrium.slave_virtual_force_N
        k = int(np.argmax(bumper))
        assert 0 < k < bumper.size - 1
        peak = bumper[k]
        assert peak > 0
        # rises to the peak, then decays (one hump) below a tenth of it and stays there.
        # (Far away a small tail of about mu * m_f g remains: the parked slave's normal forces
        # turn negative on the floor and the friction law mu*N then flips sign; see report.)
        assert np.all(np.diff(bumper[: k + 1]) > -1e-12)
        j = k + int(np.argmax(bumper[k:] < 0.1 * peak))
        assert j > k and np.all(np.diff(bumper[k : j + 1]) < 0)
        assert np.all(np.abs(bumper[j:]) < 0.1 * peak)
        # aligned over the slave the magnet does not pull it sideways: friction holds it,
        # the bumper is not needed (F_eps <= 0)
        assert bumper[0] <= 0
    # a thinner gap pulls the slave harder into the bumper
    assert profiles[0.008].equilibrium.slave_virtual_force_N.max() > (
        profiles[0.020].equilibrium.slave_virtual_force_N.max()
    )


def test_fig9_bumper_force_is_the_horizontal_pull_less_friction(profiles):
    """R_hc = F_eps: the magnet's forward pull on the slave minus its (kinetic) friction."""
    eq = profiles[0.012].equilibrium
    pull = -eq.magnetic_force_x_N  # forward force on the slave = minus the one on the master
    friction = eq.slave_wheel_friction_N + eq.slave_skid_friction_N
    np.testing.assert_allclose(eq.slave_virtual_force_N, pull - friction, atol=1e-12)


def test_parking_needs_the_slave_pulled_before_the_bumper():
    """Condition ii: at the parking gap the slave, before the bumper, still rides along."""
    p = parking_profile(ROBOT, 0.020)
    assert p.approach.failures[()] == 0
    far_too_thick = parking_profile(ROBOT, 0.05)
    assert far_too_thick.failures & Failure.SLAVE_NOT_PULLED


def test_fig14b_lower_ramp_angles_keep_a_larger_margin():
    worst = []
    for gamma_deg in (5.0, 10.0, 20.0):
        r = ramp_profile(ROBOT, math.radians(gamma_deg), points=41)
        # the ramp ends where the gap under the master, t + L tan(gamma), reaches t_park
        assert 0.003 + r.travel_m[-1] * math.tan(math.radians(gamma_deg)) == pytest.approx(0.020)
        margin = r.equilibrium.traction_margin
        worst.append(float(np.nanmin(margin)))
        # along the ramp the gap grows and the master is freed: margin rises with L
        assert np.all(np.diff(margin) > 0)
    assert worst[0] > worst[1] > worst[2]


def test_why_the_ramp_exists():
    """The paper's argument for Phase D: the thin sheet that suits driving (here the floor at
    the design's 3 mm) blocks parking; the master only gets away at the thicker gap t_park."""
    from upsidedown.statics import solve_flat

    t = ROBOT.sheet.thickness_m
    assert solve_flat(Params.from_robot(ROBOT), t, FLOOR).failures[()] == 0
    assert parking_profile(ROBOT, t).failures & Failure.CANNOT_DRIVE_AWAY
    assert parking_profile(ROBOT).ok  # at t_park
