"""Routes: files, validation, and that a one-segment route equals the single-phase analysis."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from upsidedown import prototype
from upsidedown.analysis import climb_profile, parking_profile
from upsidedown.conditions import Failure
from upsidedown.design import magnet_half_length_m
from upsidedown.route import (
    RouteError,
    builtin_route,
    check_route,
    evaluate_batch,
    evaluate_route,
    plot_route,
    route_from_dict,
    route_report_section,
    write_profile_csv,
)
from upsidedown.statics import (
    Params,
    solve_cylinder,
    solve_flat,
    solve_master_alone,
    solve_parked,
)

ROBOT = prototype()
PARAMS = Params.from_robot(ROBOT)


def one(segment: dict, **route) -> dict:
    return {"name": "one", "segment": [segment], **route}


def test_builtin_route_is_figure2_track():
    route = builtin_route()
    kinds = [s.kind for s in route.segment]
    assert kinds[:3] == ["floor", "ramp", "park"]
    assert "bend" in kinds and any(getattr(s, "theta_deg", None) == 90 for s in route.segment)
    assert [s.action for s in route.segment if s.kind == "park"] == ["park", "engage"]


def test_one_wall_segment_equals_solve_flat_at_theta_zero():
    res = evaluate_route(route_from_dict(one({"kind": "straight", "theta_deg": 0})), ROBOT)
    eq = solve_flat(PARAMS, ROBOT.sheet.thickness_m, 0.0)
    prof = res.profile
    assert np.allclose(prof["traction_margin"], float(eq.traction_margin), rtol=0, atol=1e-14)
    assert np.allclose(prof["master_wheel_normal_N"], float(eq.master_wheel_normal_N))
    assert np.allclose(prof["slave_skid_normal_N"], float(eq.slave_skid_normal_N))
    assert np.all(res.failures == int(eq.failures))
    # the prototype slips on a 3 mm wall (MODEL.md's qualitative picture)
    assert not res.ok and res.first_failure.failures == ["wheel_slip"]
    assert res.length_m == pytest.approx(0.2)


def test_one_bend_segment_equals_solve_cylinder_and_has_arc_length():
    seg = {"kind": "bend", "theta_from_deg": -90, "theta_to_deg": 90, "radius_m": 0.3,
           "points": 19}  # fmt: skip
    res = evaluate_route(route_from_dict(one(seg)), ROBOT, refine=False)
    theta = np.linspace(-math.pi / 2, math.pi / 2, 19)
    eq = solve_cylinder(PARAMS, ROBOT.sheet.thickness_m, theta, 0.3, concave=True)
    np.testing.assert_allclose(res.profile["traction_margin"], eq.traction_margin, atol=1e-12)
    np.testing.assert_array_equal(res.failures, eq.failures)
    np.testing.assert_allclose(res.profile["s_m"], 0.3 * (theta + math.pi / 2), atol=1e-12)
    assert res.segments[0].worst_margin == pytest.approx(float(np.nanmin(eq.traction_margin)))


def test_one_park_segment_equals_parking_analysis():
    res = evaluate_route(
        route_from_dict(one({"kind": "park", "points": 1201})), ROBOT, refine=False
    )
    park = parking_profile(ROBOT)  # the same 1201 offsets over 12 magnet distances
    drive = res.profile["traction_margin"][1:]
    np.testing.assert_allclose(drive, park.equilibrium.traction_margin, atol=1e-12)
    np.testing.assert_allclose(res.profile["s_m"][1:], park.offsets_m, atol=1e-12)
    assert int(np.bitwise_or.reduce(res.failures)) == park.failures
    assert res.segments[0].worst_margin == pytest.approx(
        min(park.worst_margin, float(park.approach.traction_margin))
    )


def test_park_failures_are_named_cannot_drive_away_and_slave_not_pulled():
    # a heavy-magnet design on a thin slot: the master cannot break free
    robot = ROBOT.replace(**{"sheet.park_thickness_m": 0.004})
    res = evaluate_route(route_from_dict(one({"kind": "park"})), robot)
    assert "cannot_drive_away" in res.first_failure.failures
    assert "wheel_slip" not in res.first_failure.failures
    # a slot so deep the slave is not pulled along before the bumper
    robot = ROBOT.replace(**{"sheet.park_thickness_m": 0.060})
    res = evaluate_route(route_from_dict(one({"kind": "park"})), robot)
    assert res.first_failure.s_m == 0.0
    assert "slave_not_pulled" in res.first_failure.failures


def test_one_ramp_segment_equals_solve_flat_along_the_travel():
    res = evaluate_route(route_from_dict(one({"kind": "ramp", "points": 11})), ROBOT, refine=False)
    sheet = ROBOT.sheet
    gamma = math.radians(sheet.ramp_angle_deg)
    length = (sheet.park_thickness_m - sheet.thickness_m) / math.tan(gamma)
    travel = np.linspace(0, length, 11)
    eq = solve_flat(PARAMS, sheet.thickness_m, -math.pi / 2, travel, gamma)
    np.testing.assert_allclose(res.profile["traction_margin"], eq.traction_margin, atol=1e-12)
    np.testing.assert_array_equal(res.failures, eq.failures)
    # the gap under the master reaches t_park at the end of the ramp
    assert res.profile["thickness_m"][-1] == pytest.approx(sheet.park_thickness_m)


def test_ramp_down_mirrors_the_gap():
    res = evaluate_route(
        route_from_dict(one({"kind": "ramp", "direction": "down", "points": 5})), ROBOT
    )
    gaps = res.profile["thickness_m"]
    assert gaps[0] == pytest.approx(ROBOT.sheet.park_thickness_m)
    assert gaps[-1] == pytest.approx(ROBOT.sheet.thickness_m)


def test_floor_alone_equals_master_alone():
    data = one({"kind": "floor", "mode": "alone"}, start="parked")
    res = evaluate_route(route_from_dict(data), ROBOT)
    eq = solve_master_alone(PARAMS, -math.pi / 2)
    assert res.profile["traction_margin"][0] == pytest.approx(float(eq.traction_margin))
    assert res.ok


def test_engage_is_parking_reversed():
    data = one({"kind": "park", "action": "engage", "points": 41}, start="parked")
    res = evaluate_route(route_from_dict(data), ROBOT, refine=False)
    offsets = res.profile["parameter"][:-1]
    assert offsets[0] > offsets[-1] == 0.0  # the master closes in on the parked slave
    eq = solve_parked(PARAMS, ROBOT.sheet.park_thickness_m, -math.pi / 2, -offsets)
    np.testing.assert_allclose(res.profile["traction_margin"][:-1], eq.traction_margin)


def test_first_failure_position_is_refined_between_good_and_bad():
    res = evaluate_route(route_from_dict(one({"kind": "ramp"})), ROBOT)
    ff = res.first_failure
    assert ff is not None and ff.failures == ["slave_skid_lifted"]
    gamma = math.radians(ROBOT.sheet.ramp_angle_deg)
    L = ff.s_m  # the route starts at the ramp
    before, after = solve_flat(PARAMS, ROBOT.sheet.thickness_m, -math.pi / 2,
                               np.array([L - 1e-6, L + 1e-6]), gamma).failures  # fmt: skip
    assert before == 0 and after & int(Failure.SLAVE_SKID_LIFTED)


def test_prototype_on_builtin_route_fails_on_the_ramp_first_and_slips_on_the_bend():
    res = evaluate_route(builtin_route(), ROBOT)
    assert not res.ok
    assert res.first_failure.segment == 1
    bends = [s for s in res.segments if s.kind == "bend"]
    assert bends and all("wheel_slip" in s.to_dict()["failures"] for s in bends)
    assert res.segments[-1].end_m == pytest.approx(res.length_m)


def test_batch_equals_single_evaluations():
    route = builtin_route()
    masses = np.array([0.2, 0.5])
    batch = evaluate_batch(route, ROBOT, {"master_mass": masses}, resolution=0.3, chunk=1)
    for k, m in enumerate(masses):
        single = evaluate_route(route, ROBOT, resolution=0.3, refine=False, master_mass=m)
        assert batch.ok[k] == single.ok
        # undefined margins (a lifted wheel) make the worst margin -inf / None, never NaN
        expected = -math.inf if single.worst_margin is None else single.worst_margin
        assert batch.worst_margin[k] == pytest.approx(expected, abs=1e-12)
        assert batch.first_segment[k] == single.first_failure.segment


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"segment": [{"kind": "floor", "lenght_m": 1}]}, "did you mean 'length_m'"),
        ({"segments": []}, "did you mean 'segment'"),
        ({"segment": [{"kind": "bnd"}]}, "did you mean 'bend'"),
        ({"segment": [{"kind": "bend", "theta_from_deg": 0}]}, "theta_to_deg: required"),
        ({"segment": [{"kind": "floor", "length_m": -1}]}, "segment[0] (floor).length_m"),
        ({"segment": [{"kind": "floor", "mode": "alone"}]}, "park it first"),
        ({"segment": [{"kind": "park"}, {"kind": "bend", "theta_from_deg": 0,
                                         "theta_to_deg": 9}]}, "action = 'engage'"),
        ({"segment": [{"kind": "straight"}]}, "give theta_deg"),
        # the design files' wording: path, value given, what is expected, a suggestion
        ({"segment": [{"kind": "floor", "lenght_m": 1}]},
         "segment[0] (floor).lenght_m = 1: unknown key (did you mean 'length_m'?)"),
        ({"segment": [{"kind": "floor", "zzz": 1}]}, "known keys: name, points"),
        ({"segment": [{"kind": "ramp", "angle_deg": 95}]},
         "segment[0] (ramp).angle_deg = 95: expected a number < 90"),
        ({"segment": [{"kind": "floor", "length_m": "a"}]},
         "length_m = the text 'a': expected a number in m"),
    ],
)  # fmt: skip
def test_route_validation_names_the_field(data, message):
    with pytest.raises(RouteError) as err:
        route_from_dict(data, "r.toml")
    assert message in str(err.value)
    assert str(err.value).startswith("r.toml: invalid route")


def test_bend_direction_must_match_the_face():
    route = route_from_dict(one({"kind": "bend", "theta_from_deg": 90, "theta_to_deg": -90}))
    with pytest.raises(RouteError, match="concave face the gravity angle grows"):
        check_route(route, ROBOT)
    convex = route_from_dict(
        one({"kind": "bend", "theta_from_deg": 90, "theta_to_deg": -90, "face": "convex"})
    )
    check_route(convex, ROBOT)


def test_a_bend_the_carts_do_not_fit_is_refused():
    route = route_from_dict(
        one({"kind": "bend", "theta_from_deg": -90, "theta_to_deg": 0, "radius_m": 0.03})
    )
    with pytest.raises(RouteError, match="do not fit this bend"):
        check_route(route, ROBOT)


def test_outputs_plot_csv_and_report_section(tmp_path):
    res = evaluate_route(builtin_route(), ROBOT, resolution=0.3)
    png, csv = tmp_path / "r.png", tmp_path / "r.csv"
    plot_route(res, png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    write_profile_csv(res, csv)
    lines = csv.read_text().splitlines()
    assert len(lines) == 1 + len(res.profile["s_m"])
    assert "wheel_slip" in csv.read_text()
    html = route_report_section(res, "figs/r.png")
    assert '<img src="figs/r.png"' in html and "FAILS" in html


def test_the_margin_axis_is_clipped_like_the_surface_figures():
    """One deep spike (the finite model's -88.8 on the bend) must not run the margin axis to
    -90: margins are drawn clipped at MARGIN_FLOOR, and the clipping is labelled."""
    import dataclasses

    from upsidedown.figures.style import MARGIN_FLOOR

    res = evaluate_route(builtin_route(), ROBOT, resolution=0.3)
    margin = res.profile["traction_margin"].copy()
    margin[np.nanargmin(margin)] = -88.8
    spiked = dataclasses.replace(res, profile={**res.profile, "traction_margin": margin})
    fig = plot_route(spiked)
    ax = fig.axes[0]
    low, high = ax.get_ylim()
    assert MARGIN_FLOOR - 0.2 < low < MARGIN_FLOOR and high < 1.2
    assert "clipped" in ax.get_ylabel()
    assert any("clipped" in t.get_text() for t in ax.get_legend().get_texts())
    drawn = np.concatenate([line.get_ydata() for line in ax.get_lines()])
    assert np.nanmin(drawn.astype(float)) >= MARGIN_FLOOR
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_bend_first_failure_is_the_climb_slip_angle():
    # the route's refined first failure on a bend and climb.py's slip angle (its own root
    # search) agree: the taped prototype slips on the way up a 0.3 m bend (MODEL.md)
    seg = {"kind": "bend", "theta_from_deg": -90, "theta_to_deg": 90, "radius_m": 0.3}
    res = evaluate_route(route_from_dict(one(seg)), ROBOT)
    ff = res.first_failure
    slip = climb_profile(ROBOT).theta_slip_deg()
    assert ff.failures == ["wheel_slip"] and ff.parameter_name == "theta_deg"
    assert ff.parameter == pytest.approx(slip, abs=1e-3)
    assert ff.s_m == pytest.approx(0.3 * math.radians(ff.parameter + 90), rel=1e-9)


@settings(max_examples=15, deadline=None)
@given(
    theta=st.floats(-180, 180),
    t_mm=st.floats(0.5, 8.0),
    mass=st.floats(0.05, 1.0),
)
def test_any_straight_segment_equals_the_core(theta, t_mm, mass):
    seg = {"kind": "straight", "theta_deg": theta, "thickness_m": t_mm * 1e-3}
    res = evaluate_route(route_from_dict(one(seg)), ROBOT, master_mass=mass)
    eq = solve_flat(Params.from_robot(ROBOT, master_mass=mass), t_mm * 1e-3, math.radians(theta))
    np.testing.assert_allclose(res.profile["traction_margin"], eq.traction_margin, atol=1e-12)
    np.testing.assert_array_equal(res.failures, int(eq.failures))
    assert res.ok == (int(eq.failures) == 0)


_FIELDS = {
    "floor": {"mode": st.sampled_from(["coupled", "alone", "x"]), "length_m": st.floats(-1, 2)},
    "straight": {"theta_deg": st.floats(-400, 400), "length_m": st.floats(0.01, 1)},
    "bend": {
        "theta_from_deg": st.floats(-200, 200),
        "theta_to_deg": st.floats(-200, 200),
        "radius_m": st.floats(0.005, 2),
        "face": st.sampled_from(["concave", "convex"]),
    },
    "ramp": {
        "angle_deg": st.floats(0.5, 60),
        "end_thickness_m": st.floats(0.001, 0.05),
        "direction": st.sampled_from(["up", "down"]),
        "theta_deg": st.floats(-90, 90),
    },
    "park": {
        "action": st.sampled_from(["park", "engage"]),
        "distance_m": st.floats(0.01, 0.5),
        "theta_deg": st.floats(-90, 90),
    },
}


@st.composite
def _segment(draw):
    kind = draw(st.sampled_from(sorted(_FIELDS)))
    seg = {"kind": kind, "points": 5}
    for key, strategy in _FIELDS[kind].items():
        if draw(st.booleans()):
            seg[key] = draw(strategy)
    if draw(st.booleans()):
        seg["thickness_m"] = draw(st.floats(0.0005, 0.03))
    return seg


@settings(max_examples=40, deadline=None)
@given(segments=st.lists(_segment(), min_size=1, max_size=4), start=st.sampled_from(["coupled",
       "parked"]))  # fmt: skip
def test_any_route_is_evaluated_or_refused_by_name(segments, start):
    # whatever the file says: a RouteError naming the problem, or a result whose undefined
    # values are always explained by failure flags (never a silent NaN)
    try:
        route = route_from_dict({"segment": segments, "start": start})
        res = evaluate_route(route, ROBOT, refine=False)
    except RouteError as err:
        assert "segment" in str(err) or "route" in str(err)
        return
    margin = res.profile["traction_margin"]
    assert np.all(np.isfinite(margin) | (res.failures != 0))
    assert np.all(np.isfinite(res.profile["s_m"]))
    assert res.ok == bool(np.all(res.failures == 0))


def test_ramp_failure_agrees_with_the_ramp_analysis():
    # one definition of the ramp (L up to (t_park - t) / tan(gamma)) and one root finder: the
    # route's ramp fails where the ramp phase does, to the last bit
    from upsidedown.analysis import ramp_profile

    first = ramp_profile(ROBOT).first_failure
    res = evaluate_route(route_from_dict(one({"kind": "ramp"})), ROBOT)
    assert res.first_failure.parameter == first.value
    assert res.first_failure.flags == first.flags


def test_magnets_touching_is_checked_along_the_route():
    # low magnets on a thin sheet: the free gap (h_r - a_r) + t + (h_f - a_f) closes
    route = route_from_dict(one({"kind": "floor", "length_m": 0.1}))
    a_r, _ = magnet_half_length_m(ROBOT.master.magnet, ROBOT.mu0)
    a_f, _ = magnet_half_length_m(ROBOT.slave.magnet, ROBOT.mu0)
    h = 0.002
    t = np.array([0.5, 0.99, 1.01, 1.5]) * (a_r + a_f - 2 * h)  # gap closes at the middle
    heights = {"master_magnet_height": h, "slave_magnet_height": h}
    batch = evaluate_batch(route, ROBOT, {"t": t, **heights})
    touch = (batch.flags & int(Failure.MAGNETS_TOUCH)) != 0
    np.testing.assert_array_equal(touch, [True, True, False, False])
    single = evaluate_route(route, ROBOT, t=float(t[0]), **heights)
    assert "magnets_touch" in single.first_failure.failures
    # the nominal design's magnets never touch on the Figure 2 track
    assert not np.any(evaluate_route(builtin_route(), ROBOT).failures & int(Failure.MAGNETS_TOUCH))


def test_touching_is_checked_at_every_pose_parked_too():
    # magnets 0.5 mm above their surfaces reach 2.85 mm into a 4 mm slot from both sides: they
    # overlap while the master is over the parked slave and part once it has driven far enough
    # away (the core checks every pose it solves); in the sheet they are all the way
    route = route_from_dict(one({"kind": "park", "points": 5, "thickness_m": 0.004}))
    heights = {"master_magnet_height": 0.0005, "slave_magnet_height": 0.0005}
    res = evaluate_route(route, ROBOT, refine=False, **heights)
    touch = (res.failures & int(Failure.MAGNETS_TOUCH)) != 0
    # ride-along point, then the master 0, 1/4, ... of the drive-away ahead of the slave
    np.testing.assert_array_equal(touch, [True, True, False, False, False, False])
    assert np.all(res.failures & int(Failure.MAGNET_IN_SHEET))
    assert np.all(np.isnan(res.profile["traction_margin"]))  # no forces where none can exist
