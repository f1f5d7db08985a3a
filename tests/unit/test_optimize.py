"""Design search: feasible optimum at least as good as the prototype; infeasible reported."""

import math

import numpy as np
import pytest

from upsidedown import prototype
from upsidedown.route import builtin_route, evaluate_batch, evaluate_route, route_from_dict
from upsidedown.studies.optimize import Limit, apply_values, score_batch, search_design

ROBOT = prototype()
ROUTE = builtin_route()
FAST = dict(popsize=6, maxiter=8, resolution=0.3, window_points=9)


@pytest.fixture(scope="module")
def found():
    ranges = {"t": (0.001, 0.006), "magnet_moment": (0.5, 2.0)}
    return search_design(ROUTE, ROBOT, ranges, seed=3, **FAST)


def test_optimum_is_feasible_and_beats_the_prototype(found):
    assert found.feasible
    assert found.route_result.ok  # re-checked at full resolution
    proto = evaluate_route(ROUTE, ROBOT)
    assert not proto.ok
    assert found.margin > 0 > found.prototype_margin
    assert found.prototype_margin == pytest.approx(proto.worst_margin)
    # the optimum, applied to the design, evaluates to the same margin
    robot = apply_values(ROBOT, found.values)
    assert robot.sheet.thickness_m == pytest.approx(found.values["t"])
    assert robot.slave.magnet.moment_Am2 == pytest.approx(found.values["magnet_moment"])
    assert evaluate_route(ROUTE, robot).worst_margin == pytest.approx(found.margin)
    for name, (lo, hi) in found.ranges.items():
        assert lo <= found.values[name] <= hi


def test_windows_contain_the_optimum_and_are_feasible_inside(found):
    # true windows: their edges work on the full route, not only at the search's sampling
    for w in found.windows:
        assert w.low <= w.optimum <= w.high
        for edge in (w.low, w.high):
            values = dict(found.values, **{w.name: edge})
            assert evaluate_route(ROUTE, ROBOT, refine=False, **values).ok, (w, edge)
            batch = evaluate_batch(ROUTE, ROBOT, {k: [v] for k, v in values.items()})
            assert batch.ok[0], (w, edge)
    assert found.binding and "weakest point" in found.binding[0]


def test_search_is_reproducible_with_a_seed():
    ranges = {"t": (0.001, 0.006), "magnet_moment": (0.5, 2.0)}
    fast = FAST | {"maxiter": 3, "windows": False}
    a = search_design(ROUTE, ROBOT, ranges, seed=11, **fast)
    b = search_design(ROUTE, ROBOT, ranges, seed=11, **fast)
    assert a.values == b.values and a.margin == b.margin


def test_known_infeasible_space_is_reported_as_infeasible():
    # a 3-5 kg master cannot climb the bend of Figure 2 with the prototype's magnets
    res = search_design(ROUTE, ROBOT, {"master_mass": (3.0, 5.0)}, seed=0, **FAST)
    assert not res.feasible
    assert res.message.startswith("no design in these ranges satisfies every condition; closest:")
    assert res.closest_failures and res.windows == []
    assert res.score > 1.0


def test_limits_narrow_the_ranges_and_can_exclude_everything():
    res = search_design(ROUTE, ROBOT, {"master_mass": (0.1, 0.6), "t": (0.001, 0.006)},
                        [Limit("master_mass", "<=", 0.15)], seed=1, **FAST)  # fmt: skip
    assert res.values["master_mass"] <= 0.15
    bad = search_design(ROUTE, ROBOT, {"master_mass": (0.3, 0.6)},
                        [Limit("master_mass", "<=", 0.2)], **FAST)  # fmt: skip
    assert not bad.feasible and "excludes the whole range" in bad.message


def test_motor_torque_limit_is_a_condition():
    # a wall climb at a torque limit below what the wheel needs fails on torque only
    route = route_from_dict({"segment": [{"kind": "straight", "theta_deg": 0}]})
    res = search_design(route, ROBOT, {"t": (0.001, 0.002)},
                        [Limit("motor_torque", "=", 1e-4)], **FAST)  # fmt: skip
    assert not res.feasible and "motor_torque" in res.closest_failures


def test_score_orders_feasible_before_infeasible():
    batch = evaluate_batch(
        ROUTE,
        ROBOT,
        {"t": [0.00187, 0.00187, 0.004], "magnet_moment": [1.52, 1.2, 0.6]},
        resolution=0.3,
    )
    score = score_batch(batch)
    feasible = batch.ok
    assert feasible.any() and not feasible.all()
    assert np.all(score[feasible] < 0) and np.all(score[~feasible] > 1)
    assert math.isclose(score[feasible][0], -batch.worst_margin[feasible][0])


def test_search_varies_the_lateral_geometry_and_a_magnet_count_over_every_heading():
    """On the built-in 'headings' route (a full turn on a wall) the search varies the track
    width and the number of magnets in the master's row (whole numbers) and maximises the
    worst margin over all headings."""
    from upsidedown.spatial import wall_verdict

    robot = ROBOT.replace(
        **{"slave.wheel_x_m": 0.02, "slave.skid_x_m": -0.02, "sheet.thickness_m": 0.002}
    )
    route = builtin_route("headings")
    res = search_design(
        route,
        robot,
        {"master_track_width": (0.04, 0.12), "master_magnet_count": (1.0, 3.0)},
        popsize=5,
        maxiter=4,
        seed=1,
    )
    count = res.values["master_magnet_count"]
    assert count == round(count) and 1 <= count <= 3
    assert res.robot.master.magnet_row.count == round(count)
    assert res.margin > res.prototype_margin
    # the optimum's margin is the worst over every heading of the design it names
    verdict = wall_verdict(res.robot, points=181)
    assert res.margin == pytest.approx(verdict.worst_margin, abs=0.02)
    windows = {w.name: w for w in res.windows}
    assert windows["master_magnet_count"].low == round(windows["master_magnet_count"].low)


@pytest.mark.parametrize(
    "ranges",
    [
        {"master_wheel_friction": (0.3, 0.4)},  # below the design's 0.67; 0.4 - 0.3 rounds up
        {"master_wheel_friction": (0.7, 0.9)},  # above it
        {"t": (0.0041, 0.0057), "master_wheel_friction": (0.3, 0.4)},
    ],
    ids=lambda r: ",".join(f"{k}={lo}:{hi}" for k, (lo, hi) in r.items()),
)
def test_a_range_that_excludes_the_design_s_own_value_is_searched(ranges):
    # the search starts from the design's value pulled into the ranges: inside them even when
    # the range's floating-point width puts its upper end a rounding error beyond it
    found = search_design(ROUTE, ROBOT, ranges, seed=1, **FAST | {"maxiter": 2, "windows": False})
    for name, (lo, hi) in ranges.items():
        assert lo <= found.values[name] <= hi


def test_the_search_never_returns_a_row_of_overlapping_magnets():
    """A row's pitch below the magnet's 13.5 mm diameter is refused in a design file; the
    search over a row's count and pitch must not return one either (its windows neither)."""
    route = route_from_dict({"segment": [{"kind": "straight", "theta_deg": 0}]})
    ranges = {"master_magnet_count": (1.0, 3.0), "master_magnet_pitch": (0.004, 0.03)}
    res = search_design(route, ROBOT, ranges, seed=2, popsize=6, maxiter=6, window_points=9)
    count, pitch = res.values["master_magnet_count"], res.values["master_magnet_pitch"]
    assert res.feasible
    assert count == 1 or pitch >= 0.0135, res.values
    assert res.robot is not None and res.robot.master.magnet_row.pitch_m == pitch
    for w in res.windows:
        if w.name == "master_magnet_pitch" and count > 1:
            assert w.low >= 0.0135, w
