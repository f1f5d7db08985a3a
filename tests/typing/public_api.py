"""The public API as a typed user calls it, checked by mypy in strict mode (``.ci/run``).

Not a test module (pytest does not collect it): mypy reads it and the package's ``py.typed``,
and refuses a call of an unannotated public function, a wrong argument type or a result whose
type is not what the docs say. ``assert_type`` states the expected types.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, assert_type

import numpy as np
from numpy.typing import NDArray

import upsidedown as ud
from upsidedown.conditions import Failure
from upsidedown.io.schema import design_json_schema


def design() -> ud.Robot:
    robot = ud.prototype()
    assert_type(robot, ud.Robot)
    heavier = robot.replace(**{"master.mass_kg": 0.4})
    assert_type(heavier, ud.Robot)
    assert_type(robot.master, ud.Cart)
    assert_type(robot.master.magnet, ud.Magnet)
    assert_type(robot.sheet, ud.Sheet)
    assert_type(robot.sheet.thickness_m, float)
    assert_type(robot.motor_torque_limit_Nm, float | None)
    assert_type(ud.ASSUMPTIONS, dict[str, str])
    return heavier


def statics(robot: ud.Robot) -> NDArray[np.float64]:
    params = ud.Params.from_robot(robot)
    assert_type(params, ud.Params)
    eq = ud.solve_flat(params, np.linspace(0.001, 0.006, 11)[:, None], np.radians([0.0, 90.0]))
    assert_type(eq, ud.Equilibrium)
    flags = int(eq.failures.flat[0])
    names: list[str] = ud.failure_names(flags)
    words: list[str] = ud.explain(flags)
    assert_type(Failure.WHEEL_SLIP in Failure(flags), bool)
    del names, words
    margin = ud.traction_margin(1.0, 2.0, 0.67)
    assert_type(margin, NDArray[np.float64])
    return margin


def magnetics() -> None:
    r = np.array([[0.0, -0.01, 0.0]])
    m = np.array([[0.0, 1.0, 0.0]])
    field = ud.dipole_field(r, m)
    force = ud.dipole_force(m, m, r)
    torque = ud.dipole_torque(m, m, r)
    del field, force, torque
    assert_type(ud.MU0, float)


def files(path: Path) -> None:
    from upsidedown.io import load_design, write_design

    robot = load_design(path)
    assert_type(robot, ud.Robot)
    write_design(robot, path)
    schema = design_json_schema()
    assert_type(schema, dict[str, Any])
    assert_type(ud.__version__, str)
