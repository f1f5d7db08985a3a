"""The finite-magnet model without magnet dimensions: a design error naming the fields."""

from __future__ import annotations

import pytest

from upsidedown.design import prototype
from upsidedown.errors import MagnetDimensionsError
from upsidedown.io import DesignError, design_from_dict
from upsidedown.magnetics import finite


def test_finite_model_without_dimensions_is_a_design_error_naming_the_fields():
    robot = design_from_dict(
        {"master": {"magnet": {"length_m": "none"}}, "slave": {"magnet": {"diameter_m": "none"}}}
    )
    with pytest.raises(DesignError) as caught:
        finite.finite_model(robot)
    assert isinstance(caught.value, MagnetDimensionsError)
    text = str(caught.value)
    assert "master.magnet.length_m" in text and "slave.magnet.diameter_m" in text
    assert "[master.magnet] and [slave.magnet]" in text
    with pytest.raises(MagnetDimensionsError, match=r"slave\.magnet\.diameter_m"):
        finite.MagnetBody.from_magnet(robot.slave.magnet, where="slave.magnet")


def test_missing_dimensions():
    magnet = prototype().master.magnet
    assert finite.missing_dimensions(magnet, "master.magnet") == []
    bare = magnet.model_copy(update={"diameter_m": None, "length_m": None})
    assert finite.missing_dimensions(bare, "m") == ["m.diameter_m", "m.length_m"]
    block = bare.model_copy(update={"width_m": 0.01, "depth_m": 0.01})
    assert finite.missing_dimensions(block, "m") == ["m.length_m"]  # the nearer shape
    assert finite.missing_dimensions(block.model_copy(update={"length_m": 0.005})) == []
