"""Parking has one verdict (Section 3.4): the phases, ``ParkingResult``, routes and Fig. 9 agree.

Condition (ii): before the bumper the slave is pulled along on its surface; condition (i): the
master drives away from the parked slave. The translation from the balances' flags to these two
conditions is :func:`upsidedown.analysis.approach_failures` and
:func:`upsidedown.analysis.drive_away_failures`; every caller must give the same names.
"""

from __future__ import annotations

import numpy as np
import pytest

from upsidedown.analysis import (
    APPROACH_LABEL,
    approach_failures,
    drive_away_failures,
    flat_phases,
    parking_profile,
)
from upsidedown.conditions import Failure, failure_names
from upsidedown.design import prototype
from upsidedown.figures.slave import parking_forces
from upsidedown.route import evaluate_route, route_from_dict

PARK_ROUTE = route_from_dict({"segment": [{"kind": "park", "action": "park"}]})


def verdicts(robot) -> dict[str, list[str]]:
    """The slot's failure names from the phases, the parking analysis and a route."""
    phase = next(v for v in flat_phases(robot) if v.phase == "parking")
    park = parking_profile(robot)
    route = evaluate_route(PARK_ROUTE, robot)
    return {
        "phase": phase.failures,
        "parking": failure_names(park.failures),
        "route": failure_names(route.segments[0].flags),
    }


def test_a_thin_parking_gap_fails_by_cannot_drive_away_alone():
    """The wheel slips on the drive-away: that is condition (i), named once, everywhere."""
    robot = prototype().replace(**{"sheet.park_thickness_m": 0.004})
    got = verdicts(robot)
    assert got == {key: ["cannot_drive_away"] for key in got}
    # the raw balances do slip there: the translation is what removes the restated name
    park = parking_profile(robot)
    assert np.any(park.equilibrium.failures & int(Failure.WHEEL_SLIP))


def test_a_slipping_master_wheel_before_the_bumper_is_not_a_lost_slave():
    """Only the master's wheel slips on the approach and the slave is pressed on both contacts:
    the slave is pulled along (no slave_not_pulled); the wheel slip keeps its own name."""
    robot = prototype().replace(**{"master.wheel_friction": 0.0005})
    park = parking_profile(robot)
    assert failure_names(int(park.approach.failures[()])) == ["wheel_slip"]
    assert float(park.approach.slave_wheel_normal_N) > 0
    assert float(park.approach.slave_skid_normal_N) > 0
    got = verdicts(robot)
    assert got == {key: ["wheel_slip", "cannot_drive_away"] for key in got}
    assert park.slave_pulled and not park.can_drive_away
    ds = parking_forces(robot, points=11)
    assert ds.attrs["slave_pulled"] == 1 and ds.attrs["can_drive_away"] == 0


def test_a_slave_that_loses_its_surface_before_the_bumper_is_not_pulled():
    """A 100 mm parking gap: the slave drops off its surface before the bumper."""
    robot = prototype().replace(**{"sheet.park_thickness_m": 0.1})
    park = parking_profile(robot)
    approach = failure_names(int(park.approach.failures[()]))
    assert approach and set(approach) <= {
        "no_slave_equilibrium", "slave_wheel_lifted", "slave_skid_lifted"
    }  # fmt: skip
    got = verdicts(robot)
    assert got["phase"] == got["parking"] == got["route"]
    assert "slave_not_pulled" in got["phase"] and set(approach) <= set(got["phase"])
    phase = next(v for v in flat_phases(robot) if v.phase == "parking")
    assert phase.where == f"first fails at {APPROACH_LABEL}"
    assert not park.slave_pulled


def test_the_prototype_parks_and_its_phase_numbers_are_the_drive_away_s():
    robot = prototype()
    phase = next(v for v in flat_phases(robot) if v.phase == "parking")
    park = parking_profile(robot)
    assert phase.works and park.ok and verdicts(robot)["route"] == []
    assert phase.worst_margin == park.worst_margin
    assert phase.where == f"weakest at master {park.worst_offset_m * 1e3:.1f} mm ahead of the slave"


@pytest.mark.parametrize(
    ("flags", "approach", "drive"),
    [
        (0, 0, 0),
        (Failure.WHEEL_SLIP, Failure.WHEEL_SLIP, Failure.CANNOT_DRIVE_AWAY),
        (Failure.MASTER_WHEEL_LIFTED, Failure.MASTER_WHEEL_LIFTED,
         Failure.MASTER_WHEEL_LIFTED | Failure.CANNOT_DRIVE_AWAY),
        (Failure.MOTOR_TORQUE, Failure.MOTOR_TORQUE, Failure.MOTOR_TORQUE),
        (Failure.SLAVE_SKID_LIFTED, Failure.SLAVE_SKID_LIFTED | Failure.SLAVE_NOT_PULLED,
         Failure.SLAVE_SKID_LIFTED),
        (Failure.NO_SLAVE_EQUILIBRIUM,
         Failure.NO_SLAVE_EQUILIBRIUM | Failure.SLAVE_NOT_PULLED, Failure.NO_SLAVE_EQUILIBRIUM),
        (Failure.SLAVE_WHEEL_LIFTED | Failure.WHEEL_SLIP,
         Failure.SLAVE_WHEEL_LIFTED | Failure.WHEEL_SLIP | Failure.SLAVE_NOT_PULLED,
         Failure.SLAVE_WHEEL_LIFTED | Failure.CANNOT_DRIVE_AWAY),
    ],
)  # fmt: skip
def test_translation_of_each_flag(flags, approach, drive):
    """Section 3.4 word by word: (ii) concerns the slave alone, (i) the master's wheel alone."""
    batch = np.array([int(flags), 0])
    np.testing.assert_array_equal(approach_failures(batch), [int(approach), 0])
    np.testing.assert_array_equal(drive_away_failures(batch), [int(drive), 0])
