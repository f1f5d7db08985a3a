"""What the page shows is what the command line and the library say: one verdict."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from explore_support import cli_point, run_cli

from upsidedown import analysis
from upsidedown.analysis import POINT_KEYS
from upsidedown.design import prototype
from upsidedown.explore.controls import design_controls, output_controls, point_controls
from upsidedown.explore.state import POINT_OPTIONS, read_state
from upsidedown.explore.views import (
    MAP_T_POINTS,
    MAP_THETA_POINTS,
    map_payload,
    map_spec,
    margin_map,
    phases_view,
    point_view,
)
from upsidedown.report import design_rows

STATES = [
    "t=0.004&theta=0&master.mass_kg=0.3",
    "theta=30",
    "t=3mm&theta=-30&surface=cylinder&rho=0.3",
    "t=2mm&theta=60&surface=cylinder&rho=0.5&face=convex",
    "park_offset=15mm&theta=-90",
    "t=3mm&gamma=10&travel=50mm&theta=20",
    "t=0.004&theta=90&master.magnet.moment_Am2=1.5&slave.mass_kg=0.06&motor_torque_limit_Nm=none",
]


@pytest.mark.parametrize("query", STATES)
def test_point_is_upsidedown_point(capsys, tmp_path, query):
    state = read_state(query)
    view = point_view(state.robot, state.options)
    scene = view.pop("scene")
    assert scene["parts"]
    assert view == cli_point(capsys, query, tmp_path)


def test_magnets_touch_as_point_says(capsys, tmp_path):
    """The magnet check of `point` (a dipole too big for its height) is applied too: the
    core's, at the solved pose. (The slave's 6.7 mm magnet sits 4.5 mm up: at 4 mm it would
    reach into its convex face of the design's 0.3 m bend, which the design refuses.)"""
    query = (
        "t=0.0005&theta=-90&master.magnet.height_m=0.002&master.magnet.length_m=none"
        "&slave.magnet.height_m=0.0045"
    )
    view = point_view(read_state(query).robot, read_state(query).options)
    assert "magnets_touch" in view["failures"]
    view.pop("scene")
    assert view == cli_point(capsys, query, tmp_path)


def test_phases_are_those_of_run():
    robot = prototype().replace(**{"master.mass_kg": 0.3})
    expected = [v.to_dict() for v in analysis.flat_phases(robot)]
    from upsidedown.analysis import bend_phases

    expected += [v.to_dict() for v in bend_phases(robot)]
    assert phases_view(robot) == json.loads(json.dumps(expected))


def test_phases_verdicts_are_those_of_check(capsys, tmp_path):
    path = tmp_path / "d.toml"
    path.write_text("[master]\nmass_kg = 0.3\n")
    code, out, _ = run_cli(capsys, "check", str(path), "--json")
    checked = {p["phase"]: p for p in json.loads(out)["phases"]}
    for v in phases_view(read_state("master.mass_kg=0.3").robot):
        assert checked[v["phase"]]["works"] == v["works"]
        assert checked[v["phase"]]["worst_margin"] == v["worst_margin"]


@pytest.mark.parametrize("query", STATES[:6])
def test_map_cells_are_operating_points(query):
    """Cells of the map equal operating points solved one by one at their inputs."""
    state = read_state(query)
    spec = map_spec(state)
    payload = map_payload(margin_map(state.robot, spec))
    assert len(payload["theta_deg"]) == MAP_THETA_POINTS and len(payload["t_m"]) == MAP_T_POINTS
    t_point = spec["t"]
    assert payload["t_m"][0] <= t_point <= payload["t_m"][-1]
    options = dict(state.options)
    for i, j in ((0, 0), (25, 120), (MAP_T_POINTS - 1, MAP_THETA_POINTS - 1), (10, 45)):
        options.update(
            thickness_m=payload["t_m"][i], theta_rad=math.radians(payload["theta_deg"][j])
        )
        op = analysis.operating_point(state.robot, **options)
        expected = float(op.equilibrium.traction_margin)
        got = payload["traction_margin"][i][j]
        if math.isnan(expected):
            assert got is None
        else:
            assert got == pytest.approx(expected, rel=1e-9, abs=1e-12)
        assert payload["failures"][i][j] == int(op.equilibrium.failures)


def test_map_follows_the_point_mode_and_holds_its_thickness():
    assert map_spec(read_state("theta=0"))["fixed"] == {"gamma": 0.0, "travel": 0.0}
    assert map_spec(read_state("gamma=10&travel=0.05"))["fixed"]["gamma"] == math.radians(10)
    assert map_spec(read_state("park_offset=0.01"))["fixed"] == {"park_offset": 0.01}
    assert map_spec(read_state("park_offset=0.01"))["t"] == prototype().sheet.park_thickness_m
    cyl = map_spec(read_state("surface=cylinder&rho=0.5&face=convex&t=2mm"))
    assert cyl["surface"] == "cylinder" and cyl["fixed"] == {"rho": 0.5, "face": "convex"}
    wide = map_spec(read_state("t=0.025"))
    assert wide["t_range_m"][1] >= 0.025
    assert map_spec(read_state("t=0.0002"))["t_range_m"][0] <= 0.0002
    # a theta slider does not change the map
    assert map_spec(read_state("theta=10")) == map_spec(read_state("theta=80"))


def test_every_design_field_is_a_control_with_its_unit():
    controls = design_controls()
    paths = [f["path"] for g in controls for f in g["fields"]]
    rows = design_rows(prototype())
    order = [r["path"] for r in rows]
    for group in controls:  # each table's fields in the order of the design file
        inside = [f["path"] for f in group["fields"]]
        assert inside == sorted(inside, key=order.index)
    # every field but a magnet array's tables and a row's switch (set in the design file)
    assert set(paths) == {
        r["path"] for r in rows if not r["path"].endswith((".magnets", ".alternate"))
    }
    groups = [g["group"] for g in controls]
    assert groups == [
        "", "master", "master.magnet", "master.magnet_row", "slave", "slave.magnet",
        "slave.magnet_row", "sheet",
    ]  # fmt: skip
    by_path = {f["path"]: f for g in controls for f in g["fields"]}
    assert by_path["master.mass_kg"]["unit"] == "kg"
    assert by_path["master.magnet.moment_Am2"]["unit"] == "A·m²"
    assert by_path["sheet.face"]["choices"] == ["concave", "convex"]
    assert by_path["master.magnet.width_m"]["optional"] is True
    assert by_path["master.wheel_friction"]["subgroup"] == "friction"
    assert by_path["master.wheel_x_m"]["assumption"]
    for f in by_path.values():
        if f["kind"] == "number":
            lo, hi = f["slider"]["min"], f["slider"]["max"]
            assert lo < hi
            b = f["bounds"]
            assert lo >= b.get("ge", -np.inf) and hi <= b.get("le", np.inf)
            assert lo > b.get("gt", -np.inf) or f["slider"]["scale"] == "linear"
            if f["default"] is not None:
                assert lo <= f["default"] <= hi, f["path"]


def test_point_controls_are_the_options_of_point():
    controls = point_controls()
    assert {c["key"] for c in controls} == set(POINT_OPTIONS)
    by_key = {c["key"]: c for c in controls}
    assert by_key["theta"]["unit"] == "deg" and by_key["theta"]["bounds"] == {
        "ge": -180.0,
        "le": 180.0,
    }
    assert by_key["t"]["unit"] == "m" and by_key["t"]["symbol"] == "t"
    for c in controls:
        if c["kind"] == "number":
            b, sl = c["bounds"], c["slider"]
            assert b.get("ge", -np.inf) <= sl["min"] < sl["max"] <= b.get("le", np.inf)


def test_headline_numbers_are_the_rows_of_point(capsys):
    """Every row of ``upsidedown point``'s table is a headline number, labelled alike."""
    code, out, _ = run_cli(capsys, "point", "--theta", "0", "--surface", "cylinder")
    assert code == 0  # on a bend: the table has the slave's angle too
    outputs = output_controls()
    assert [o["key"] for o in outputs] == list(POINT_KEYS)  # the clearances among them
    for o in outputs:
        assert (o["label"] in out) == o["in_table"], o["label"]
