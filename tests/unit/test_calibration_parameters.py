"""The fittable names: what each sets in the design, bounds, conflicts (calibration.parameters)."""

import math

import numpy as np
import pytest

from upsidedown import prototype
from upsidedown.calibration.parameters import (
    FITTABLE,
    UnknownParameterError,
    apply,
    bounds,
    changed_paths,
    check_names,
    design_value,
    resolve,
)
from upsidedown.design import Magnet
from upsidedown.magnetics import MU0
from upsidedown.quantities import FIT, INPUTS, OVERRIDES

ROBOT = prototype()


def test_the_names_the_issue_asks_for_are_fittable():
    for name in (
        "polarization",
        "master_polarization",
        "slave_polarization",
        "magnet_moment",
        "master_wheel_friction",
        "master_skid_friction",
        "slave_wheel_friction",
        "slave_skid_friction",
        "gap_offset",
        "master_magnet_height",
        "slave_magnet_height",
    ):
        assert name in FITTABLE


def test_every_path_is_a_design_field():
    data = ROBOT.model_dump()
    for entry in FITTABLE.values():
        for path in entry.paths:
            node = data
            for key in path.split("."):
                node = node[key]


def test_the_names_are_the_registrys_fit_role():
    assert {n: x for n, x in INPUTS.items() if FIT in x.roles} == FITTABLE
    assert INPUTS["gap_offset"].path is None  # an offset of every gap, no design field


def test_bounds_come_from_the_design_fields():
    assert (FITTABLE["polarization"].low, FITTABLE["polarization"].high) == (0.0, 2.0)
    assert (FITTABLE["slave_skid_friction"].low, FITTABLE["slave_skid_friction"].high) == (
        0.0,
        2.0,
    )
    assert FITTABLE["magnet_moment"].high == 1e3
    assert bounds(ROBOT, "polarization")[0] > 0  # the fit stays off the excluded end
    # the magnet's centre stays more than half its length above the surface
    assert bounds(ROBOT, "master_magnet_height")[0] == ROBOT.master.magnet.length_m / 2
    assert bounds(ROBOT, "master_wheel_friction")[0] > 0


def test_unknown_names_and_conflicts():
    with pytest.raises(UnknownParameterError, match="did you mean 'polarization'"):
        check_names(["polarisatoin"])
    with pytest.raises(UnknownParameterError, match="did you mean 'polarization'"):
        check_names(["remanence"])  # a word people type for it
    with pytest.raises(UnknownParameterError, match="both set master.magnet"):
        check_names(["polarization", "master_moment"])
    with pytest.raises(UnknownParameterError, match="both set slave.magnet"):
        check_names(["slave_polarization", "magnet_moment"])
    with pytest.raises(UnknownParameterError, match="given twice"):
        check_names(["gap_offset", "gap_offset"])
    assert check_names(["master_polarization", "slave_polarization", "gap_offset"])


def test_design_values():
    j_r, j_f = ROBOT.master.magnet.polarization, ROBOT.slave.magnet.polarization
    assert design_value(ROBOT, "polarization") == pytest.approx(math.sqrt(j_r * j_f))
    assert design_value(ROBOT, "master_wheel_friction") == 0.67
    assert design_value(ROBOT, "gap_offset") == 0.0
    assert design_value(ROBOT, "slave_magnet_height") == 0.006


def test_a_polarisation_scales_the_moment_with_j_over_the_design_j():
    res = resolve(ROBOT, {"polarization": np.array([1.2, 1.3])})
    volume = MU0 * ROBOT.master.magnet.moment_Am2 / ROBOT.master.magnet.polarization
    assert np.allclose(res.overrides["master_moment"], np.array([1.2, 1.3]) * volume / MU0)
    assert np.allclose(res.overrides["slave_moment"], res.overrides["master_moment"])
    assert set(res.overrides) <= set(OVERRIDES)
    res = resolve(ROBOT, {"master_wheel_friction": 0.5, "gap_offset": 1e-4})
    assert res.overrides == {"master_wheel_friction": 0.5} and res.gap_offset == 1e-4


def test_polarisation_needs_dimensions():
    bare = ROBOT.replace(
        **{f"{c}.magnet.{f}": None for c in ("master", "slave") for f in ("diameter_m", "length_m")}
    )
    with pytest.raises(UnknownParameterError, match="needs the magnet's dimensions"):
        resolve(bare, {"polarization": 1.2})
    assert resolve(bare, {"magnet_moment": 0.9}).overrides["slave_moment"] == 0.9


def test_apply_writes_polarisation_and_the_consistent_moment():
    robot = apply(ROBOT, {"polarization": 1.22, "master_wheel_friction": 0.55, "gap_offset": 1e-4})
    for cart in (robot.master, robot.slave):
        assert cart.magnet.polarization_T == 1.22
        assert cart.magnet.polarization == pytest.approx(1.22, rel=1e-12)
        # the design file's own rule: a magnet given by J and its dimensions has m = J V / mu0
        fields = {k: v for k, v in cart.magnet.model_dump().items() if k != "moment_Am2"}
        again = Magnet(**fields)
        assert cart.magnet.moment_Am2 == pytest.approx(again.moment_Am2, rel=1e-12)
    assert robot.master.wheel_friction == 0.55
    assert set(changed_paths("polarization")) == {
        "master.magnet.polarization_T",
        "master.magnet.moment_Am2",
        "slave.magnet.polarization_T",
        "slave.magnet.moment_Am2",
    }
