"""Routes, design search and Monte Carlo with finite magnets (``magnet_model="finite"``).

On a coarse force table (built in well under a second into a temporary cache), as the finite
consistency tests do: what is checked is the wiring, not the table's accuracy.
"""

import json
import math

import numpy as np
import pytest

from upsidedown import prototype
from upsidedown.analysis import make_params
from upsidedown.route import builtin_route, evaluate_batch, evaluate_route, route_from_dict
from upsidedown.statics import solve_cylinder
from upsidedown.studies.optimize import search_design
from upsidedown.studies.robust import Tolerance, monte_carlo

ROBOT = prototype()
BEND = {"name": "bend", "segment": [{"kind": "bend", "theta_from_deg": -90,
                                     "theta_to_deg": 90, "points": 13}]}  # fmt: skip


@pytest.fixture(autouse=True)
def finite_coarse(shared_cache_folder, coarse_table):
    """Every finite model here on the coarse table, in the temporary cache folder."""
    return {"magnet_model": "finite", "table_spec": coarse_table}


def test_a_bend_with_finite_magnets_equals_the_core_with_the_finite_model(finite_coarse):
    res = evaluate_route(route_from_dict(BEND), ROBOT, refine=False, **finite_coarse)
    theta = np.linspace(-math.pi / 2, math.pi / 2, 13)
    sheet = ROBOT.sheet
    eq = solve_cylinder(make_params(ROBOT, "finite", finite_coarse["table_spec"]),
                        sheet.thickness_m, theta,
                        sheet.bend_radius_m, concave=True)  # fmt: skip
    np.testing.assert_allclose(res.profile["traction_margin"], eq.traction_margin, atol=1e-12)
    np.testing.assert_array_equal(res.failures, eq.failures)
    dipole = evaluate_route(route_from_dict(BEND), ROBOT, refine=False)
    assert not np.allclose(res.profile["traction_margin"], dipole.profile["traction_margin"])
    assert res.magnet_model == "finite" and res.to_dict()["magnet_model"] == "finite"


def test_a_finite_batch_equals_single_finite_evaluations(finite_coarse):
    route = builtin_route()
    moments = np.array([0.8, 1.6])
    batch = evaluate_batch(route, ROBOT, {"magnet_moment": moments}, **finite_coarse)
    for k, m in enumerate(moments):
        single = evaluate_route(route, ROBOT, refine=False, **finite_coarse,
                                magnet_moment=float(m))  # fmt: skip
        assert batch.ok[k] == single.ok
        expected = -math.inf if single.worst_margin is None else single.worst_margin  # undefined
        assert batch.worst_margin[k] == pytest.approx(expected, abs=1e-12)
        assert batch.flags[k] == np.bitwise_or.reduce(single.failures)


def test_search_and_monte_carlo_take_the_finite_model(finite_coarse):
    route = builtin_route()
    found = search_design(
        route,
        ROBOT,
        {"magnet_moment": (0.5, 2.0)},
        seed=1,
        popsize=5,
        maxiter=3,
        resolution=0.3,
        windows=False,
        **finite_coarse,
    )
    assert found.route_result.magnet_model == "finite"
    again = evaluate_route(route, ROBOT, **finite_coarse, **found.values)
    assert found.margin == pytest.approx(again.worst_margin)
    mc = monte_carlo(route, ROBOT, [Tolerance("friction", 0.1, True)], samples=20, seed=0,
                     resolution=0.3, **finite_coarse)  # fmt: skip
    assert mc.nominal.magnet_model == "finite" and mc.to_dict()["magnet_model"] == "finite"


@pytest.mark.parametrize(
    "args",
    [["route", "--out", "OUT"],
     ["design", "--vary", "magnet_moment=0.5:2", "--popsize", "4", "--maxiter", "2",
      "--resolution", "0.25"],
     ["robust", "--tol", "friction=10%", "-n", "10", "--resolution", "0.25"]],
)  # fmt: skip
def test_commands_take_magnet_model_finite(tmp_path, args, cli):
    args = [str(tmp_path / "o") if a == "OUT" else a for a in args]
    result = cli(*args, "--magnet-model", "finite", "--json")
    assert result.exit_code in (0, 1), result.output
    assert json.loads(result.stdout)["magnet_model"] == "finite"


@pytest.mark.parametrize(
    "command", [["route"], ["design", "--vary", "t=1mm:2mm"], ["robust", "--tol", "t=0.1mm"]]
)
def test_finite_model_needs_magnet_dimensions(tmp_path, command, cli):
    bare = tmp_path / "bare.toml"
    bare.write_text('[master.magnet]\nlength_m = "none"\n')
    args = [*command, "--design", str(bare), "--magnet-model", "finite", "-o", str(tmp_path)]
    result = cli(*(args if command == ["route"] else args[:-2]))

    assert result.exit_code == 2
    assert "dimensions" in result.output
