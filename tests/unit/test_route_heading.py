"""Route segments with a heading and the built-in window route (the three-dimensional model)."""

from __future__ import annotations

import numpy as np
import pytest

from upsidedown.design import prototype
from upsidedown.errors import RouteError
from upsidedown.route import builtin_route, evaluate_route, route_from_dict
from upsidedown.spatial import wall_verdict


def _route(*segments):
    return route_from_dict({"segment": [{"kind": "straight", **s} for s in segments]})


def test_a_straight_at_heading_zero_is_the_planar_straight():
    robot = prototype()
    planar = evaluate_route(_route({"theta_from_deg": -60, "theta_to_deg": 30}), robot)
    spatial = evaluate_route(
        _route({"theta_from_deg": -60, "theta_to_deg": 30, "heading_deg": 0}), robot
    )
    for key in ("traction_margin", "master_wheel_normal_N", "slave_offset_m"):
        a, b = spatial.profile[key], planar.profile[key]
        assert np.allclose(a, b, rtol=1e-9, atol=1e-12, equal_nan=True), key


def test_the_window_route_turns_and_fails_where_the_wall_verdict_says():
    robot = prototype().replace(
        **{"slave.wheel_x_m": 0.02, "slave.skid_x_m": -0.02, "sheet.thickness_m": 0.002}
    )
    route = builtin_route("window")
    assert [s.headings_deg for s in route.segment] == [
        (0.0, 0.0), (0.0, 90.0), (90.0, 90.0), (90.0, 180.0), (180.0, 180.0), (180.0, 90.0),
        (90.0, 90.0),
    ]  # fmt: skip
    result = evaluate_route(route, robot)
    first = result.first_failure
    assert first is not None and first.segment == 1  # in the first turn
    verdict = wall_verdict(robot)
    start = verdict.failing[0].start_deg  # the first failing heading on a 1-degree grid
    assert start - 1.0 <= first.parameter <= start
    assert "wheel_side_slip" in first.failures or "wheel_slip" in first.failures


@pytest.mark.parametrize(
    ("segment", "words"),
    [
        ({"theta_deg": 0, "heading_deg": 0, "heading_from_deg": 0, "heading_to_deg": 90},
         "not both"),
        ({"theta_deg": 0, "heading_from_deg": 0}, "both heading_from_deg"),
        ({"theta_from_deg": 0, "theta_to_deg": 30, "heading_from_deg": 0, "heading_to_deg": 9},
         "one theta_deg"),
    ],
)  # fmt: skip
def test_heading_fields_are_checked(segment, words):
    with pytest.raises(RouteError, match=words):
        _route(segment)


def test_an_unknown_builtin_route_is_named():
    with pytest.raises(RouteError, match="known: figure2, window"):
        builtin_route("stairs")
