"""Experiment 2 (paper Section 5.2, Fig. 17), model side: slip angle climbing a 0.3 m bend.

The paper publishes its measurements only as a plot, so the model is checked against what
the text states (heavier master or thicker sheet -> earlier slip; MODEL.md: with the default
design every one of the 16 points slips on the way up) and against independent truths: the
slip angle is where the traction margin crosses zero (scipy's brentq on it agrees), the
batched call equals one-design-at-a-time solves, and failures other than slip are found and
named as precisely.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from upsidedown.analysis import (
    EXPERIMENT2_MASSES_KG,
    EXPERIMENT2_THICKNESSES_M,
    climb_profile,
    experiment_slip,
)
from upsidedown.conditions import Failure
from upsidedown.design import prototype
from upsidedown.statics import Params, solve_cylinder

ROBOT = prototype()


@pytest.fixture(scope="module")
def result():
    return experiment_slip(ROBOT)


@pytest.fixture(scope="module")
def points(result):
    return result.points()


def test_the_table_forms_agree(result, points):
    """The points, the (mass, thickness) Dataset and the DataFrame hold the same angles."""
    ds = result.to_xarray()
    assert ds.theta_slip.dims == ("master_mass", "t") and ds.theta_slip.shape == (4, 4)
    for p in points:
        at = {"master_mass": p["master_mass_kg"], "t": p["t_m"]}
        assert float(ds.theta_slip.sel(at)) == p["theta_slip_deg"]
        assert str(ds.failure.sel(at).values) == p["failure"]
    assert bool(ds.converged.all())
    assert float(ds.slip_bracket.max()) <= math.degrees(1e-7)
    frame = result.to_dataframe()
    assert len(frame) == 16 and list(frame["theta_slip"]) == [p["theta_slip_deg"] for p in points]


def _grid(points, key):
    values = [p[key] for p in points]
    return np.array(values, dtype=float).reshape(4, 4)  # (mass, thickness)


def test_sixteen_points_all_slip_on_the_way_up(points):
    assert len(points) == 16
    assert {tuple(p) for p in points} == {
        ("master_mass_kg", "t_m", "theta_slip_deg", "failure", "failures")
    }
    pairs = [(p["master_mass_kg"], p["t_m"]) for p in points]
    assert pairs == [(m, t) for m in EXPERIMENT2_MASSES_KG for t in EXPERIMENT2_THICKNESSES_M]
    for p in points:
        assert p["theta_slip_deg"] is not None
        assert -90.0 < p["theta_slip_deg"] < 90.0
        assert p["failure"] == "wheel_slip"


def test_heavier_master_or_thicker_sheet_slips_earlier(points):
    """Fig. 17 / Section 5.2: theta_slip falls with the master mass and with t."""
    slip = _grid(points, "theta_slip_deg")
    assert np.all(np.diff(slip, axis=0) < 0)  # heavier master, same sheet
    assert np.all(np.diff(slip, axis=1) < 0)  # thicker sheet, same master


def test_batched_equals_one_design_at_a_time(points):
    """The master-mass array override gives what a design with that mass gives."""
    for p in points[::5]:
        robot = ROBOT.replace(**{"master.mass_kg": p["master_mass_kg"]})
        alone = climb_profile(robot, rho=0.3, t=p["t_m"])
        assert alone.theta_slip_deg() == pytest.approx(p["theta_slip_deg"], abs=1e-5)
        assert alone.failure() == p["failures"]


def test_slip_angle_is_the_zero_of_the_traction_margin(points):
    """At theta_slip the margin is zero: brentq on T_mu(theta) finds the same angle."""
    for p in points[::3]:
        params = Params.from_robot(ROBOT, master_mass=p["master_mass_kg"])

        def margin(theta, params=params, t=p["t_m"]):
            return float(solve_cylinder(params, t, theta, 0.3).traction_margin)

        slip = math.radians(p["theta_slip_deg"])
        root = brentq(margin, slip - math.radians(1.0), slip + math.radians(1.0), xtol=1e-12)
        assert slip == pytest.approx(root, abs=2e-7)
        assert margin(slip - 1e-5) > 0 > margin(slip + 1e-5)


def test_slip_angle_resolution_and_diagnostics():
    climb = climb_profile(ROBOT, xtol_rad=1e-7)
    assert climb.converged
    assert 0 < climb.slip_bracket_rad <= 1e-7
    assert climb.iterations > 0
    # the statics at the slip angle: the margin has just reached zero there
    assert abs(float(climb.at_slip.traction_margin)) < 1e-6
    assert climb.at_slip.failures & Failure.WHEEL_SLIP
    # the grid agrees: the last grid angle before theta_slip works, the next one fails
    k = np.searchsorted(climb.theta_rad, climb.theta_slip_rad)
    assert climb.equilibrium.failures[k - 1] == 0
    assert climb.equilibrium.failures[k] & Failure.WHEEL_SLIP


def test_a_robot_that_reaches_the_top():
    """On the convex face the prototype's magnets sit closer: it climbs to the ceiling."""
    climb = climb_profile(ROBOT, rho=0.3, t=0.003, face="convex")
    assert climb.reaches_top
    assert climb.theta_slip_deg() is None
    assert climb.failure() == []
    assert climb.to_dict()["failure"] is None
    assert climb.worst_margin > 0


def test_weak_magnets_lose_the_slave_at_the_bottom():
    """A failure already at the first angle is reported there and named, not hidden as NaN."""
    climb = climb_profile(ROBOT, magnet_moment=0.05)
    assert climb.theta_slip_deg() == pytest.approx(-90.0)
    names = climb.failure()
    assert names and set(names) & {
        "no_slave_equilibrium",
        "slave_wheel_lifted",
        "slave_skid_lifted",
    }


def test_a_lifting_skid_is_found_as_precisely_as_a_slip():
    """With a grippy wheel on a tight bend the master's skid lifts first (R_perp1r = 0)."""
    climb = climb_profile(ROBOT, rho=0.1, t=0.003, master_wheel_friction=2.0)
    assert climb.failure() == ["master_skid_lifted"]
    params = Params.from_robot(ROBOT, master_wheel_friction=2.0)
    at = solve_cylinder(params, 0.003, climb.theta_slip_rad, 0.1)
    assert abs(float(at.master_skid_normal_N)) < 1e-6
    before = solve_cylinder(params, 0.003, climb.theta_slip_rad - 1e-5, 0.1)
    assert before.failures == 0


def test_bad_inputs_are_errors():
    with pytest.raises(ValueError, match="face"):
        climb_profile(ROBOT, face="inside")
    with pytest.raises(ValueError, match="thinner"):
        climb_profile(ROBOT, rho=0.002, t=0.003, face="convex")
    with pytest.raises(ValueError, match="increasing"):
        climb_profile(ROBOT, theta_rad_array=[0.5, 0.1])
    with pytest.raises(KeyError, match="unknown parameter override"):
        climb_profile(ROBOT, master_weight=0.3)
    with pytest.raises(ValueError, match="rho"):
        climb_profile(ROBOT, rho=-0.3)
