"""The ramp (Phase D) has one extent and one first failure, root-found, wherever it is printed.

The ramp ends where the gap under the master, ``t + L tan(gamma)`` (Eq. 4-5), reaches the parking
gap; the paper's ``(t_park - t) / sin(gamma)`` (Fig. 14b) overshoots it. The first failing travel
is bracketed on a grid and bisected on the failure indicator, independently of how finely the
profile is sampled, and the phases, ``run``, ``check``, routes and ``robust`` print that number.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from upsidedown.analysis import (
    RAMP_XTOL_M,
    flat_phases,
    ramp_length_m,
    ramp_profile,
    ramp_travel_to_park,
)
from upsidedown.conditions import Failure
from upsidedown.design import prototype
from upsidedown.geometry import planar_slave_pose
from upsidedown.route import builtin_route, evaluate_route
from upsidedown.statics import Params, solve_flat
from upsidedown.studies.robust import Tolerance, monte_carlo

ROBOT = prototype()
PARAMS = Params.from_robot(ROBOT)
FLOOR = -math.pi / 2
T, T_PARK = ROBOT.sheet.thickness_m, ROBOT.sheet.park_thickness_m
GAMMA = math.radians(ROBOT.sheet.ramp_angle_deg)


@pytest.mark.parametrize("gamma_deg", [5.0, 10.0, 30.0])
def test_the_ramp_ends_where_the_slave_surface_is_t_park_below_the_master(gamma_deg):
    """At L = ramp_length_m the slave surface passes t_park below the master surface at x = 0
    (the slave magnet's pose, Eq. 4-6, minus h_f along the slave's normal); at the paper's
    sin-travel it is already deeper."""
    gamma = math.radians(gamma_deg)
    h_r, h_f = ROBOT.master.magnet.height_m, ROBOT.slave.magnet.height_m

    def gap_under_master(travel: float) -> float:
        # the slave aligned under the master: s = L / cos(gamma)
        qx, qy, phi = planar_slave_pose(travel / math.cos(gamma), T, h_r, h_f, travel, gamma)
        normal = np.array([-math.sin(phi), math.cos(phi)])  # the slave frame's y'
        px, py = np.array([qx, qy]) - h_f * normal  # a point of the slave surface
        direction = np.array([math.cos(gamma), -math.sin(gamma)])
        y_at_0 = py + direction[1] * (0.0 - px) / direction[0]
        return -h_r - y_at_0

    length = float(ramp_length_m(T, T_PARK, gamma))
    assert length == pytest.approx((T_PARK - T) / math.tan(gamma), rel=1e-15)
    assert gap_under_master(length) == pytest.approx(T_PARK, rel=1e-12)
    paper = float(ramp_travel_to_park(T, T_PARK, gamma))
    assert paper == pytest.approx(length / math.cos(gamma), rel=1e-12)
    assert gap_under_master(paper) > T_PARK


def test_the_profile_runs_to_the_ramp_length():
    ramp = ramp_profile(ROBOT)
    assert ramp.length_m == float(ramp_length_m(T, T_PARK, GAMMA))
    assert ramp.travel_m[0] == 0.0 and ramp.travel_m[-1] == ramp.length_m


def test_the_first_failure_is_root_found_not_grid_limited():
    first = ramp_profile(ROBOT).first_failure
    assert first is not None and first.converged
    assert first.failures == ["slave_skid_lifted"]
    lo, hi = first.bracket
    assert hi == first.value and 0 < hi - lo <= RAMP_XTOL_M
    # an independent check of the crossing: the slave's skid normal force changes sign there
    eq = solve_flat(PARAMS, T, FLOOR, np.array([lo, hi]), GAMMA)
    assert eq.failures[0] == 0 and eq.failures[1] & int(Failure.SLAVE_SKID_LIFTED)
    assert eq.slave_skid_normal_N[0] > 0 >= eq.slave_skid_normal_N[1]
    # the profile's sampling does not move it
    for points in (11, 41, 1001):
        assert ramp_profile(ROBOT, points=points).first_failure == first


def test_a_ramp_that_fails_at_once_is_reported_at_its_start():
    robot = ROBOT.replace(**{"slave.mass_kg": 2.0, "sheet.thickness_m": 0.012})
    first = ramp_profile(robot).first_failure
    assert first.value == 0.0 and first.bracket == (0.0, 0.0) and first.iterations == 0


def test_a_ramp_that_works_has_no_first_failure():
    robot = ROBOT.replace(**{"sheet.park_thickness_m": 0.006})
    ramp = ramp_profile(robot)
    assert ramp.first_failure is None and not np.any(ramp.equilibrium.failures)
    assert next(v for v in flat_phases(robot) if v.phase == "ramp").works


def test_phase_route_and_robust_print_the_same_travel():
    first = ramp_profile(ROBOT).first_failure
    words = f"L = {first.value * 1e3:.1f} mm"
    phase = next(v for v in flat_phases(ROBOT) if v.phase == "ramp")
    assert phase.where == f"first fails at {words}"
    assert f"L = {ramp_profile(ROBOT).length_m * 1e3:.1f} mm" in phase.description
    for resolution in (0.5, 1.0, 2.0):
        route = evaluate_route(builtin_route(), ROBOT, resolution=resolution)
        ramp = route.segments[1]
        assert ramp.kind == "ramp" and ramp.first_failure.parameter == first.value
        assert route.first_failure.position == f"ramp travel {words}"
    mc = monte_carlo(builtin_route(), ROBOT, [Tolerance("friction", 0.0)], samples=4, seed=0)
    assert f"ramp travel {words}" in mc.nominal.verdict()
    # the samples' first failures are grid-limited: robust names the samples' interval
    assert "between the samples at ramp travel" in mc.most_common_point


def test_cli_commands_print_the_same_travel(cli, tmp_path):
    first = ramp_profile(ROBOT).first_failure
    where = f"first fails at L = {first.value * 1e3:.1f} mm"
    check = json.loads(cli("check", "--json").stdout)
    assert next(p for p in check["phases"] if p["phase"] == "ramp")["where"] == where
    route = json.loads(cli("route", "--json", "--out", tmp_path / "route").stdout)
    assert route["segments"][1]["first_failure"]["parameter"] == first.value
    robust = json.loads(cli("robust", "--tol", "friction=0", "--samples", "4", "--json").stdout)
    assert f"ramp travel L = {first.value * 1e3:.1f} mm" in robust["nominal"]["verdict"]
