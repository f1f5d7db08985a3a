"""The design check decides every condition from the same flags as the phases.

``check_design``'s operating conditions are those of the "any inclination" phase's configurations
(a straight sheet from floor to ceiling): a condition holds exactly when none of its failure flags
is set there, so ``check``, ``run`` and the library can never disagree about it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from upsidedown.analysis import (
    CONDITIONS,
    INCLINATIONS_DEG,
    bend_phases,
    check_design,
    flat_phases,
    make_params,
    straight_sheet,
)
from upsidedown.conditions import Failure, failure_names
from upsidedown.design import prototype

DESIGNS = {
    "prototype": {},
    "a 2 kg slave, lost on steep sheets": {"slave.mass_kg": 2.0},
    "a 1 kg master, centre of mass far ahead": {"master.mass_kg": 1.0, "master.com_x_m": 0.1},
    "a 1 kg master, centre of mass far behind": {"master.mass_kg": 1.0, "master.com_x_m": -0.1},
    "a feeble motor": {"motor_torque_limit_Nm": 0.001},
    "no motor limit, grippy wheel": {"motor_torque_limit_Nm": None, "master.wheel_friction": 1.2},
    "a 30 mm sheet": {"sheet.thickness_m": 0.03, "sheet.park_thickness_m": 0.04},
}


def _conditions(result: dict) -> dict[str, dict]:
    return {c["condition"]: c for c in result["conditions"]}


@pytest.mark.parametrize("changes", DESIGNS.values(), ids=DESIGNS.keys())
def test_every_condition_is_the_any_inclination_phase_s_flags(changes):
    robot = prototype().replace(**changes)
    result = check_design(robot)
    phase = next(v for v in flat_phases(robot) if v.phase == "any inclination")
    rows = _conditions(result)
    for condition in CONDITIONS:
        if condition.name not in rows:  # no motor limit: no motor row
            assert condition.name == "motor_torque" and robot.motor_torque_limit_Nm is None
            continue
        names = set(failure_names(condition.flags))
        assert rows[condition.name]["holds"] == (not names & set(phase.failures)), condition.name
    # the traction margin is the phase's worst margin, to the bit
    assert rows["traction"]["margin"] == phase.worst_margin
    assert rows["traction_reserve"]["margin"] == phase.worst_margin
    assert result["phases"] == [v.to_dict() for v in flat_phases(robot) + bend_phases(robot)]


def test_a_slave_lost_somewhere_does_not_fail_the_master_s_conditions():
    """A 2 kg slave is lost on steep sheets: that is slave_follows, and nothing else. The
    master's contacts and wheel hold wherever the slave rides, and their margins are the
    smallest there (before, undefined forces failed every margin)."""
    robot = prototype().replace(**{"slave.mass_kg": 2.0})
    eq = straight_sheet(make_params(robot), robot.sheet.thickness_m)
    lost = (eq.failures & int(Failure.NO_SLAVE_EQUILIBRIUM)) != 0
    assert lost.any() and not lost.all()
    rows = _conditions(check_design(robot))
    assert not rows["slave_follows"]["holds"]
    riding = ~lost
    for name, values in (
        ("master_wheel_pressed", eq.master_wheel_normal_N),
        ("master_skid_pressed", eq.master_skid_normal_N),
    ):
        assert rows[name]["margin"] == float(np.min(values[riding]))
        assert rows[name]["holds"] == bool(np.min(values[riding]) > 0)
    problems = check_design(robot)["problems"]
    assert not any("master's driven wheel pressed" in p for p in problems)


def test_the_traction_condition_is_eq_20_and_the_reserve_is_the_requirement():
    """A margin above 0 but below --min-margin: traction holds (Eq. 19-20), the reserve does
    not, and the check fails by the reserve alone."""
    robot = prototype().replace(**{"master.wheel_friction": 0.9})
    eq = straight_sheet(make_params(robot), robot.sheet.thickness_m)
    worst = float(np.min(eq.traction_margin))
    assert 0 < worst < 0.5
    result = check_design(robot, min_margin=0.5)
    rows = _conditions(result)
    assert rows["traction"]["holds"] and not rows["traction_reserve"]["holds"]
    assert rows["traction_reserve"]["margin"] == worst
    assert not result["ok"]
    assert _conditions(check_design(robot, min_margin=0.0))["traction_reserve"]["holds"]


def test_the_motor_spare_fraction_is_the_largest_torque_s():
    robot = prototype().replace(**{"motor_torque_limit_Nm": 0.5})
    eq = straight_sheet(make_params(robot), robot.sheet.thickness_m)
    rows = _conditions(check_design(robot))
    largest = float(np.max(eq.wheel_torque_Nm))
    assert rows["motor_torque"]["margin"] == pytest.approx(1 - largest / 0.5, rel=1e-14)
    assert rows["motor_torque"]["holds"] == (largest <= 0.5)


def test_the_inclinations_are_floor_to_ceiling_one_degree_apart():
    assert INCLINATIONS_DEG[0] == -90.0 and INCLINATIONS_DEG[-1] == 90.0
    np.testing.assert_allclose(np.diff(INCLINATIONS_DEG), 1.0)
    eq = straight_sheet(make_params(prototype()), 0.003)
    assert eq.shape == (181,)
    assert math.isclose(float(np.degrees(np.radians(INCLINATIONS_DEG))[90]), 0.0, abs_tol=1e-12)
