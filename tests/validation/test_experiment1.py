"""Experiment 1 (paper Section 5.1, Fig. 16): minimum sheet thickness to break free in parking.

The paper measures, for master masses 0.2, 0.4, 0.6 and 1.2 kg, the thinnest parking gap at
which the master drives away from the parked slave, and plots it as the index ``t / mu_0r``.
Its trend: the heavier master breaks free at a thinner sheet (more weight on the driven wheel,
more traction against the same magnetic drag). The paper publishes no numbers; with the
assumed Figure 10 geometry (MODEL.md) the point-dipole model gives a few millimetres.
"""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from upsidedown import prototype
from upsidedown.analysis import break_free_thickness, experiment_park
from upsidedown.statics import Params, solve_parked

ROBOT = prototype()
MASSES = (0.2, 0.4, 0.6, 1.2)
FLOOR = -math.pi / 2


@pytest.fixture(scope="module")
def result():
    return experiment_park(ROBOT)


@pytest.fixture(scope="module")
def points(result):
    return result.points()


def worst_margin(t, mass, robot=ROBOT):
    """Independent worst traction margin over the drive-away: dense scan, then refined."""
    params = Params.from_robot(robot, master_mass=mass)
    d = robot.master.magnet.height_m + t + robot.slave.magnet.height_m
    offsets = np.linspace(0.0, 15 * d, 3001)
    margin = solve_parked(params, t, FLOOR, offsets).traction_margin
    margin = np.where(np.isnan(margin), -1.0, margin)
    k = int(np.argmin(margin))
    lo, hi = offsets[max(k - 1, 0)], offsets[min(k + 1, offsets.size - 1)]
    res = minimize_scalar(
        lambda s: float(solve_parked(params, t, FLOOR, s).traction_margin[()]),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-9},
    )
    return min(float(res.fun), float(margin[k]))


def test_points_cover_the_paper_masses(result, points):
    assert [p["master_mass_kg"] for p in points] == list(MASSES)
    assert list(result.master_masses_kg) == list(MASSES)
    for p in points:
        assert set(p) == {
            "master_mass_kg", "t_min_m", "index", "status", "converged", "bracket_m", "iterations"
        }  # fmt: skip
    np.testing.assert_array_equal(result.t_min_m, [p["t_min_m"] for p in points])
    frame = result.to_dataframe()
    assert list(frame.index) == list(MASSES)
    np.testing.assert_array_equal(frame["t_min"], result.t_min_m)


def test_each_root_keeps_the_root_finder_s_convergence(result):
    """brentq's report survives: converged, iterations, and a bracket of gaps actually
    evaluated, not free at its lower end and free at its upper end, around the root."""
    for mass, root in zip(MASSES, result.break_free, strict=True):
        assert root.status == "root" and root.converged
        assert 0 < root.iterations < 100 and root.function_calls >= root.iterations
        lo, hi = root.bracket_m
        assert lo <= root.thickness_m <= hi and hi - lo <= 2 * root.xtol_m
        assert worst_margin(lo, mass) <= 1e-4 and worst_margin(hi, mass) > -1e-4


def test_the_ends_of_the_search_range_are_named():
    """Free already at the thinnest gap searched: that gap, with its status; free nowhere:
    None; neither is a converged root."""
    free = break_free_thickness(ROBOT, t_range_m=(0.015, 0.2))
    assert free.thickness_m == 0.015 and free.status == "free_at_lower_end"
    assert not free.converged and free.bracket_m is None
    never = break_free_thickness(ROBOT, t_range_m=(1e-4, 0.004))
    assert never.thickness_m is None and never.status == "never_free" and not never.converged
    assert never.to_dict()["thickness_m"] is None


def test_heavier_master_breaks_free_at_a_thinner_sheet(points):
    t_min = [p["t_min_m"] for p in points]
    assert all(t is not None for t in t_min)
    assert np.all(np.diff(t_min) < 0), t_min


def test_t_min_in_a_plausible_range(points):
    t02 = points[0]["t_min_m"]
    # a few millimetres for the 0.2 kg prototype, and below the 20 mm parking gap it uses
    assert 0.002 < t02 < 0.015
    assert t02 < ROBOT.sheet.park_thickness_m
    for p in points:
        assert 0 < p["t_min_m"] < 0.02


def test_index_times_the_wheel_friction_is_a_second_solvers_break_free_gap(points):
    """The paper's index ``t_min / mu_0r``: times ``mu_0r`` it is the gap at which the
    calibration's solver (the worst margin refined between grid points, to 1e-12 m) finds the
    master breaking free, within the analysis grid's documented 1.5e-4 (docs/model.md,
    "Experiments (Eq. 21)")."""
    from upsidedown.calibration.solvers import OK, break_free_gaps

    masses = np.array([p["master_mass_kg"] for p in points])
    refined, status = break_free_gaps(ROBOT, "dipole", masses, {}, np.zeros_like(masses))
    assert np.all(status == OK)
    index = np.array([p["index"] for p in points])
    assert index * ROBOT.master.wheel_friction == pytest.approx(refined, rel=1.5e-4)
    assert np.all(np.diff(index) < 0)  # a heavier master breaks free at a thinner gap


@pytest.mark.parametrize("k", [0, 1, 2, 3])
def test_worst_margin_vanishes_at_t_min(points, k):
    """The claimed root: worst margin ~0 there, negative just thinner, positive just thicker."""
    mass, t = points[k]["master_mass_kg"], points[k]["t_min_m"]
    assert abs(worst_margin(t, mass)) < 1e-4  # grid-limited: ~3e-6 seen
    assert worst_margin(0.97 * t, mass) < 0 < worst_margin(1.03 * t, mass)


def test_mass_override_equals_edited_design(points):
    """The batched override path and a design with another mass give the same t_min."""
    heavy = ROBOT.replace(**{"master.mass_kg": 0.6})
    assert break_free_thickness(heavy).thickness_m == pytest.approx(points[2]["t_min_m"], rel=1e-6)


def test_more_wheel_friction_breaks_free_thinner():
    """The untaped wheel (rubber-PMMA, mu_0r ~ 0.90) needs a thinner gap than the taped one."""
    taped = break_free_thickness(ROBOT).thickness_m
    untaped = break_free_thickness(ROBOT.replace(**{"master.wheel_friction": 0.9})).thickness_m
    assert untaped < taped


def test_t_min_is_the_thinnest_gap_that_works(points):
    """Every thinner gap fails somewhere on the drive-away (the root is the smallest one)."""
    mass, t_min = points[0]["master_mass_kg"], points[0]["t_min_m"]
    for t in np.linspace(1e-4, 0.97 * t_min, 6):
        assert worst_margin(t, mass) < 0
