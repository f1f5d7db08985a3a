"""The registry of named quantities (upsidedown.quantities) and the tables derived from it."""

from __future__ import annotations

import dataclasses
import math
from typing import Annotated

import numpy as np
import pytest
from pydantic import TypeAdapter, ValidationError

from upsidedown import quantities as q
from upsidedown.design import Robot, prototype
from upsidedown.errors import SweepError
from upsidedown.io import did_you_mean
from upsidedown.spatial import SPATIAL_FIELDS
from upsidedown.statics import CartParams, Equilibrium, Params
from upsidedown.statics.result import FLOAT_FIELDS
from upsidedown.studies.sweep import sweep

ROBOT = prototype()


def _field_accepts(path: str, value_si: float) -> bool:
    """What Pydantic's own validation of the design field says (the field alone)."""
    model: type = Robot
    *parents, leaf = path.split(".")
    for key in parents:
        model = model.model_fields[key].annotation
    value = math.degrees(value_si) if leaf.endswith("_deg") else value_si
    try:
        TypeAdapter(Annotated[float, *model.model_fields[leaf].metadata]).validate_python(value)
    except ValidationError:
        return False
    return True


@pytest.mark.parametrize("name", [n for n, x in q.INPUTS.items() if x.path is not None])
def test_bounds_are_the_design_fields(name):
    """At and just beyond both ends: accepted exactly where the design field accepts it."""
    var = q.INPUTS[name]
    for end in (var.low, var.high):
        assert end is not None, name  # every design field of the registry is bounded
        for value in (end - 1e-9 * max(1.0, abs(end)), end, end + 1e-9 * max(1.0, abs(end))):
            accepted = _field_accepts(var.path, value)
            if name == "master_wheel_friction" and value == 0:
                accepted = False  # the design (Robot) refuses a master wheel without friction
            assert var.accepts(value) == accepted, (name, value)


def test_overrides_set_their_design_fields():
    """Each override reaches exactly the cart parameters of the fields it names."""
    base = Params.from_robot(ROBOT)
    for name, paths in q.OVERRIDES.items():
        params = Params.from_robot(ROBOT, **{name: 123.0})
        if name == "gravity":
            assert float(params.gravity) == 123.0
            continue
        changed = {
            f"{cart}.{q.CART_FIELDS[f.name]}"
            for cart in ("master", "slave")
            for f in dataclasses.fields(CartParams)
            if float(getattr(getattr(params, cart), f.name))
            != float(getattr(getattr(base, cart), f.name))
        }
        assert changed == set(paths), name


def test_cart_fields_are_the_solver_parameters():
    assert set(q.CART_FIELDS) == {f.name for f in dataclasses.fields(CartParams)}


def test_outputs_name_every_equilibrium_quantity():
    assert set(FLOAT_FIELDS) | {"iterations"} <= set(q.OUTPUTS)
    assert set(q.SWEEP_QUANTITIES) == set(FLOAT_FIELDS) | {"iterations"} | set(q.SPATIAL_OUTPUTS)
    # the three-dimensional model's own results are registered, in its order
    assert tuple(SPATIAL_FIELDS) == q.SPATIAL_OUTPUTS
    assert set(q.HEADING_POINT_KEYS) <= set(q.SPATIAL_OUTPUTS)
    for keys in (q.POINT_KEYS, q.CLIMB_PROFILE_KEYS):
        assert set(keys) <= {f.name for f in dataclasses.fields(Equilibrium)}


def test_aliases_point_into_their_tables():
    for table in (q.SWEEP_PARAMETERS, q.DESIGN_VARIABLES):
        for alias, name in q.aliases(table).items():
            assert name in table and alias not in q.aliases(table).values()
    assert did_you_mean("mass", q.DESIGN_VARIABLES, q.aliases(q.DESIGN_VARIABLES)) == "master_mass"
    assert did_you_mean("ramp_angle", q.SWEEP_PARAMETERS, q.aliases(q.SWEEP_PARAMETERS)) == "gamma"
    assert q.PLAUSIBLE_MAX_M["thickness"] == q.PLAUSIBLE_MAX_M["t"] == 0.2


def test_show_and_check_speak_the_units_people_read():
    t, angle, mass = q.INPUTS["t"], q.INPUTS["ramp_angle"], q.INPUTS["master_mass"]
    assert t.show(0.003) == "3 mm" and mass.show(0.25) == "0.25 kg"
    assert angle.show(math.radians(10)) == "10 deg"
    assert t.check(0.3) == "t must be <= 200 mm, got 300 mm"
    assert angle.check(math.radians(95)) == "the ramp angle must lie between 0 and 90 degrees"
    assert q.INPUTS["master_wheel_friction"].range_text() == "(0, 2]"
    assert q.nominal_value(ROBOT, "ramp_angle") == pytest.approx(math.radians(10.0))


def test_the_sweep_takes_the_registry_bounds_in_si():
    """t stops where design files stop (0.2 m, was 0.5 m); angles are radians."""
    with pytest.raises(SweepError, match=r"t = 0\.3 m is out of range \(0, 0\.2\]"):
        sweep(ROBOT, {"t": np.array([0.3])})
    with pytest.raises(SweepError, match="master_wheel_friction"):
        sweep(ROBOT, {"master_wheel_friction": np.array([0.0])})
    with pytest.raises(SweepError, match="theta = 4 rad"):
        sweep(ROBOT, {"theta": np.array([4.0])})
    ds = sweep(ROBOT, {"theta": np.array([0.0, math.pi / 2])})
    assert ds["theta"].attrs["units"] == "rad"


def test_seed_check():
    q.check_seed(None)
    q.check_seed(np.int64(3))
    for bad in (-1, 1.5, True, "1"):
        with pytest.raises(ValueError, match="whole number"):
            q.check_seed(bad)
