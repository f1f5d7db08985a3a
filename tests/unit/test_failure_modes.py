"""Every physical failure mode, constructed with a real design, is named in the result.

A failing design is a result, not an exception: each case below builds a plausible design (or
pose) in which one operating condition of Eq. 19-20 breaks, and asserts that the named flag is
set, explained in words, and that no undefined quantity is reported as a number.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from upsidedown.analysis import check_design, operating_point, parking_profile
from upsidedown.conditions import EXPLANATIONS, Failure, explain, failure_names
from upsidedown.design import prototype

FLOOR, WALL, CEILING = -90.0, 0.0, 90.0


def point(changes: dict, theta_deg: float, **kwargs):
    robot = prototype().replace(**changes) if changes else prototype()
    return operating_point(robot, math.radians(theta_deg), **kwargs)


CASES = [
    # (what happens, design changes, gravity angle, options, flag)
    ("slave left behind on a wall, thick sheet", {}, WALL, {"thickness_m": 0.02},
     Failure.NO_SLAVE_EQUILIBRIUM),
    ("a 2 kg slave slides down the wall", {"slave.mass_kg": 2.0}, WALL, {},
     Failure.NO_SLAVE_EQUILIBRIUM),
    ("slave falls off the underside of a 30 mm floor", {}, FLOOR, {"thickness_m": 0.03},
     Failure.SLAVE_WHEEL_LIFTED),
    ("slave falls off the underside of a 30 mm floor", {}, FLOOR, {"thickness_m": 0.03},
     Failure.SLAVE_SKID_LIFTED),
    ("master's centre of mass far ahead of the skid", {"master.mass_kg": 1.0,
     "master.com_x_m": 0.1}, FLOOR, {}, Failure.MASTER_WHEEL_LIFTED),
    ("master's centre of mass far behind the wheel", {"master.mass_kg": 1.0,
     "master.com_x_m": -0.1}, FLOOR, {}, Failure.MASTER_SKID_LIFTED),
    ("a 3 kg master falls off the ceiling", {"master.mass_kg": 3.0}, CEILING, {},
     Failure.MASTER_WHEEL_LIFTED),
    ("the taped prototype slips on a wall", {}, WALL, {}, Failure.WHEEL_SLIP),
    ("a feeble motor", {"motor_torque_limit_Nm": 0.001}, FLOOR, {}, Failure.MOTOR_TORQUE),
]  # fmt: skip


@pytest.mark.parametrize(
    ("what", "changes", "theta", "options", "flag"), CASES, ids=[c[0] for c in CASES]
)
def test_failure_mode_is_named(what, changes, theta, options, flag):
    result = point(changes, theta, **options)
    flags = int(result.equilibrium.failures[()])
    assert flags & flag, f"{what}: expected {flag.name}, got {failure_names(flags)}"
    data = result.to_dict()
    assert flag.name.lower() in data["failures"]
    assert EXPLANATIONS[flag] in data["explanations"]
    assert not data["ok"]
    for key, value in data.items():
        assert not (isinstance(value, float) and not math.isfinite(value)), key


def test_no_equilibrium_leaves_forces_undefined():
    data = point({}, WALL, thickness_m=0.02).to_dict()
    assert data["failures"] == ["no_slave_equilibrium"]
    for key in ("traction_margin", "master_wheel_normal_N", "slave_offset_m"):
        assert data[key] is None


def test_wheel_slip_means_non_positive_traction_margin():
    eq = point({}, WALL).equilibrium
    assert float(eq.traction_margin) <= 0 < float(eq.master_wheel_normal_N)


def test_slave_lifted_means_negative_normal_forces():
    eq = point({}, FLOOR, thickness_m=0.03).equilibrium
    assert float(eq.slave_wheel_normal_N) < 0 and float(eq.slave_skid_normal_N) < 0


def test_motor_torque_exceeds_the_limit():
    eq = point({"motor_torque_limit_Nm": 0.001}, FLOOR).equilibrium
    assert float(eq.wheel_torque_Nm) > 0.001


def test_cannot_drive_away_from_the_parked_slave():
    robot = prototype().replace(**{"sheet.park_thickness_m": 0.003})
    park = parking_profile(robot)
    assert park.failures & Failure.CANNOT_DRIVE_AWAY
    assert "cannot_drive_away" in failure_names(park.failures)
    assert park.worst_margin <= 0


def test_slave_not_pulled_to_a_far_park_slot():
    robot = prototype().replace(**{"sheet.park_thickness_m": 0.1})
    park = parking_profile(robot)
    assert park.failures & Failure.SLAVE_NOT_PULLED
    assert EXPLANATIONS[Failure.SLAVE_NOT_PULLED] in explain(park.failures)


def test_parked_slave_is_not_flagged_as_lifted():
    """Parked, the bumper holds the slave: its lifting is not a failure (MODEL.md)."""
    robot = prototype().replace(**{"sheet.park_thickness_m": 0.1})
    park = parking_profile(robot)
    lifted = Failure.SLAVE_WHEEL_LIFTED | Failure.SLAVE_SKID_LIFTED
    assert not np.any(park.equilibrium.failures & int(lifted))


def test_magnets_touch():
    """Moments too large for the magnets' stated size: real magnets that strong are at least
    (m mu0 / 1.5 T)^(1/3) long and reach through the sheet into each other. The library itself
    says so (not only the command line), and the forces of that configuration are undefined."""
    robot = prototype().replace(
        **{"master.magnet.moment_Am2": 40.0, "slave.magnet.moment_Am2": 20.0}
    )
    result = operating_point(robot, math.radians(FLOOR))
    data = result.to_dict()
    assert "magnets_touch" in result.failures and not result.ok
    assert data["magnet_clearance_m"] < 0 and data["traction_margin"] is None
    result = check_design(robot)
    clear = next(c for c in result["conditions"] if c["condition"] == "magnets_clear")
    assert not clear["holds"] and clear["margin"] < 0
    assert any(EXPLANATIONS[Failure.MAGNETS_TOUCH] in p for p in result["problems"])


def test_bare_dipoles_too_low_touch_across_a_thin_sheet():
    """4 mm magnet heights, no lengths, a 1 mm sheet: the bare dipoles' size (the cube that
    holds 0.995 A·m² at 1.3 T, 9.87 mm) leaves a free gap of 2 (4 - 4.94) + 1 = -0.87 mm."""
    bare = {f"{cart}.magnet.{key}": None for cart in ("master", "slave")
            for key in ("length_m", "diameter_m")}  # fmt: skip
    heights = {"master.magnet.height_m": 0.004, "slave.magnet.height_m": 0.004}
    result = point({**bare, **heights}, FLOOR, thickness_m=0.001)
    side = (0.995 * 1.257e-6 / 1.3) ** (1 / 3)
    gap = 2 * (0.004 - side / 2) + 0.001
    assert float(result.equilibrium.magnet_clearance_m) == pytest.approx(gap, rel=1e-12)
    assert gap == pytest.approx(-0.00087, abs=1e-5)
    assert result.failures == ["magnets_touch", "magnet_in_sheet"] and not result.ok
    # a thick sheet parts them, but each still reaches 0.94 mm into the sheet
    thick = point({**bare, **heights}, FLOOR, thickness_m=0.003)
    assert thick.failures == ["magnet_in_sheet"]
    assert float(thick.equilibrium.sheet_clearance_m) == pytest.approx(0.004 - side / 2)


def test_prototype_magnets_do_not_touch():
    data = operating_point(prototype(), math.radians(FLOOR)).to_dict()
    assert "magnets_touch" not in data["failures"]
    assert data["magnet_clearance_m"] == pytest.approx(0.0103)
    assert data["sheet_clearance_m"] == pytest.approx(0.006 - 0.00335)  # the slave: h_f - a_f


def test_ramp_failure_is_found_where_the_slave_skid_lifts():
    """The prototype's slave loses its skid contact on the way up the 10-degree ramp."""
    from upsidedown.analysis import flat_phases

    ramp = next(v for v in flat_phases(prototype()) if v.phase == "ramp")
    assert not ramp.works
    assert "slave_skid_lifted" in ramp.failures
    assert ramp.where.startswith("first fails at L =")


def test_every_flag_has_an_explanation():
    for flag in Failure:
        assert EXPLANATIONS[flag], flag
        assert failure_names(int(flag)) == [flag.name.lower()]


@pytest.mark.parametrize(
    ("what", "slave_mass", "surface", "theta_deg", "ahead"),
    [
        ("a 2 kg slave slides down behind a master climbing a wall", 2.0, "flat", WALL, False),
        ("a 0.5 kg slave on the built-in route's climb of the 0.3 m bend", 0.5, "cylinder", -64.0,
         False),
        ("a 0.5 kg slave runs ahead on the way down the bend (90 -> 270 deg)", 0.5, "cylinder",
         115.0, True),
        ("a 1 kg slave runs ahead down a straight sheet heading downhill", 1.0, "flat", 120.0,
         True),
    ],
)  # fmt: skip
def test_a_lost_slave_is_left_behind_or_runs_ahead_as_the_words_say(
    what, slave_mass, surface, theta_deg, ahead
):
    """``no_slave_equilibrium`` on a climb and on a descent: the net force on the slave along
    its track (Eq. 10, Eq. 15-18) has one sign all over the search window, backwards (left
    behind) or forwards (runs ahead), and the explanation names both cases."""
    from upsidedown.statics import Params, cylinder_track, flat_track, virtual_force

    robot = prototype().replace(**{"slave.mass_kg": slave_mass})
    params = Params.from_robot(robot)
    t, theta = robot.sheet.thickness_m, math.radians(theta_deg)
    if surface == "flat":
        eq = operating_point(robot, theta).equilibrium
        track = flat_track(params, t, 0.0, 0.0)
    else:
        eq = operating_point(robot, theta, surface="cylinder").equilibrium
        track = cylinder_track(params, t, robot.sheet.bend_radius_m, True)
    assert failure_names(int(eq.failures[()])) == ["no_slave_equilibrium"], what
    q = float(track.aligned) + float(track.half_window) * np.linspace(-1.0, 1.0, 401)
    force = np.asarray(virtual_force(params, track, theta, q))
    assert np.all(force > 0) if ahead else np.all(force < 0), what
    words = explain(int(Failure.NO_SLAVE_EQUILIBRIUM))[0]
    assert "left behind" in words and "heading downhill, runs ahead" in words
