"""Monte Carlo robustness: zero tolerances = deterministic, seeds, and an analytic check."""

import math

import numpy as np
import pytest

from upsidedown import prototype
from upsidedown.route import builtin_route, evaluate_route, route_from_dict
from upsidedown.statics import Params, solve_flat
from upsidedown.studies.optimize import apply_values
from upsidedown.studies.robust import Tolerance, monte_carlo

ROBOT = prototype()
ROUTE = builtin_route()
TOLS = [
    Tolerance("friction", 0.10, relative=True),
    Tolerance("t", 0.0002),
    Tolerance("magnet_moment", 0.05, relative=True),
    Tolerance("mass", 0.05, relative=True),
]
GOOD = apply_values(ROBOT, {"t": 0.00187, "magnet_moment": 1.52})


@pytest.mark.parametrize("robot", [ROBOT, GOOD], ids=["prototype", "good"])
def test_zero_tolerances_equal_the_deterministic_answer(robot):
    zero = [Tolerance(t.name, 0.0, t.relative) for t in TOLS]
    res = monte_carlo(ROUTE, robot, zero, samples=50, seed=1, resolution=0.3)
    nominal = evaluate_route(ROUTE, robot, resolution=0.3, refine=False)
    assert res.probability == float(nominal.ok)
    if not nominal.ok:
        ff = nominal.first_failure
        key = f"segment {ff.segment} ({ROUTE.label(ff.segment)}): {ff.failures[0]}"
        assert res.first_where == {key: 50}
    margin = nominal.worst_margin
    assert res.worst_margin_quantiles["p50"] == pytest.approx(margin)


def test_seeded_runs_are_reproducible_and_independent_of_chunks():
    a = monte_carlo(ROUTE, ROBOT, TOLS, samples=300, seed=7, resolution=0.3, chunk=300)
    b = monte_carlo(ROUTE, ROBOT, TOLS, samples=300, seed=7, resolution=0.3, chunk=64)
    timing = {"elapsed_s": 0, "summary": ""}
    assert a.to_dict() | timing == b.to_dict() | timing
    c = monte_carlo(ROUTE, GOOD, TOLS, samples=300, seed=8, resolution=0.3)
    d = monte_carlo(ROUTE, GOOD, TOLS, samples=300, seed=9, resolution=0.3)
    assert c.successes != d.successes or c.worst_margin_quantiles != d.worst_margin_quantiles


def test_wheel_friction_tolerance_matches_the_analytic_probability():
    # On a wall the wheel's demand |R|/N does not depend on mu_0r: the route succeeds
    # exactly when mu_0r > |R|/N, so with mu uniform in mu0 (1 +- a) the probability is known.
    route = route_from_dict({"segment": [{"kind": "straight", "theta_deg": 0}]})
    eq = solve_flat(Params.from_robot(ROBOT), ROBOT.sheet.thickness_m, 0.0)
    mu_c = float(abs(eq.wheel_traction_N) / eq.master_wheel_normal_N)
    mu0, a, n = ROBOT.master.wheel_friction, 0.10, 4000
    expected = (mu0 * (1 + a) - mu_c) / (2 * a * mu0)
    res = monte_carlo(route, ROBOT, [Tolerance("master_wheel_friction", a, True)],
                      samples=n, seed=3)  # fmt: skip
    sigma = math.sqrt(expected * (1 - expected) / n)
    assert abs(res.probability - expected) < 4 * sigma
    assert res.most_common_failure == "wheel_slip"
    lo, hi = res.interval95
    assert lo < res.probability < hi
    sens = res.sensitivity["master_wheel_friction"]
    assert sens["success_high"] > sens["success_low"]  # more friction, more success


def test_normal_distribution_and_groups_expand():
    res = monte_carlo(ROUTE, GOOD, TOLS, samples=200, seed=1, distribution="normal",
                      resolution=0.3)  # fmt: skip
    assert set(res.sensitivity) >= {"master_moment", "slave_moment", "slave_skid_friction", "t"}
    # every failing sample has one first failure, counted by condition and by place, and
    # fails somewhere in the condition it first failed in
    failures = res.samples - res.successes
    assert sum(res.first_condition.values()) == sum(res.first_where.values()) == failures
    for condition, count in res.first_condition.items():
        assert count <= res.any_condition[condition] <= failures
    uniform = monte_carlo(ROUTE, GOOD, TOLS, samples=200, seed=1, resolution=0.3)
    assert res.worst_margin_quantiles != uniform.worst_margin_quantiles  # another distribution


def test_tolerances_that_draw_impossible_values_are_errors():
    with pytest.raises(ValueError, match="thickness <= 0"):
        monte_carlo(ROUTE, ROBOT, [Tolerance("t", 0.004)], samples=50, seed=1)
    with pytest.raises(ValueError, match="master_mass"):
        monte_carlo(ROUTE, ROBOT, [Tolerance("master_mass", 3.0, True)], samples=50, seed=1)


def test_bad_tolerances_are_errors():
    with pytest.raises(ValueError, match="unknown tolerance"):
        Tolerance("frcition", 0.1)
    with pytest.raises(ValueError, match="two tolerances"):
        monte_carlo(ROUTE, ROBOT, [Tolerance("mass", 0.1, True), Tolerance("master_mass", 0.01)],
                    samples=5)  # fmt: skip


def test_ten_thousand_samples_are_interactive():
    # the chunked batched evaluator: 10,000 samples of a 3-segment route in a few seconds
    route = route_from_dict({"segment": [
        {"kind": "floor"}, {"kind": "bend", "theta_from_deg": -90, "theta_to_deg": 90},
        {"kind": "straight", "theta_deg": 90}]})  # fmt: skip
    res = monte_carlo(route, GOOD, TOLS, samples=10_000, seed=1, resolution=0.25)
    assert res.samples == 10_000
    assert res.elapsed_s < 20
    assert np.isfinite(res.probability)
