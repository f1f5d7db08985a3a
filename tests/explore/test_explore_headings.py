"""The explorer at a heading (the three-dimensional model) without a browser: the point is
``upsidedown point --heading``'s, the curve over headings and the map are the library's, the
plan view's forces balance, refusals are messages, and designs with magnet arrays load."""

from __future__ import annotations

import json
import math
from urllib.parse import urlencode

import numpy as np
import pytest
from explore_support import cli_point, run_cli

pytest.importorskip("starlette", reason="the explorer needs the explore extra")
from starlette.testclient import TestClient  # noqa: E402

from upsidedown.explore import heading_views  # noqa: E402
from upsidedown.explore.server import create_app  # noqa: E402
from upsidedown.explore.state import design_pairs, read_state  # noqa: E402
from upsidedown.explore.views import map_payload, map_spec, margin_map  # noqa: E402
from upsidedown.io import load_design, to_jsonable  # noqa: E402
from upsidedown.quantities import HEADING_POINT_KEYS  # noqa: E402
from upsidedown.spatial import (  # noqa: E402
    SPATIAL_FIELDS,
    SpatialParams,
    heading_map,
    heading_point,
    heading_span,
    wall_verdict,
)

BASE = "http://127.0.0.1"
#: A design whose slave's wheels trail its magnet (it holds its course): on a wall at
#: t = 2 mm it works at headings 0-30 and 180 and fails across the wall.
TRAILING = "slave.wheel_x_m=0.02&slave.skid_x_m=-0.02"

ARRAY_TOML = """name = "array"
[[master.magnets]]
x_m = -0.01
y_m = 0.005
moment_Am2 = 0.6
[[master.magnets]]
x_m = 0.01
y_m = 0.005
z_m = 0.004
moment_Am2 = 0.6
[master.magnet_row]
alternate = true
[[slave.magnets]]
x_m = 0.0
y_m = 0.006
direction = "+y"
angle_deg = 20
moment_Am2 = 1.0
"""


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(), base_url=BASE, raise_server_exceptions=False) as c:
        yield c


def _json(value):
    return json.loads(json.dumps(to_jsonable(value)))


@pytest.mark.parametrize(
    "query", ["theta=0&heading=90", f"theta=0&t=0.002&heading=-45&{TRAILING}", "heading=180"]
)
def test_the_point_at_a_heading_is_heading_point(client, capsys, tmp_path, query):
    body = client.get(f"/api/point?{query}").json()
    point = dict(body["point"])
    scene = point.pop("scene")
    state = read_state(query)
    o = state.options
    expected = heading_point(state.robot, o["theta_rad"], o["heading_rad"], o["thickness_m"])
    assert point == _json(expected)  # every number, the verdict and the models, as they are
    assert point == cli_point(capsys, query, tmp_path)  # and as the command line prints them
    assert point["lateral"] and point["models"]["side_split"]
    assert scene["view"] == "plan" and scene["heading_deg"] == pytest.approx(
        math.degrees(o["heading_rad"])
    )


def test_without_a_heading_the_point_is_planar(client):
    point = client.get("/api/point?theta=0").json()["point"]
    assert "heading_deg" not in point["inputs"] and "lateral" not in point
    assert "view" not in point["scene"]  # the side view of the planar model


def test_the_verdict_moves_with_the_heading(client):
    up = client.get(f"/api/point?theta=0&t=0.002&heading=0&{TRAILING}").json()["point"]
    across = client.get(f"/api/point?theta=0&t=0.002&heading=90&{TRAILING}").json()["point"]
    assert up["ok"] and up["failures"] == []
    assert not across["ok"] and "wheel_slip" in across["failures"]
    assert len(across["explanations"]) == len(across["failures"])
    assert set(across["scene"]["failing"]) >= {"master.wheel0", "master.wheel1"}


@pytest.mark.parametrize(
    ("query", "option"),
    [
        ("heading=30&surface=cylinder", "--surface=cylinder"),
        ("heading=30&park_offset=0.01", "--park-offset=0.01"),
        ("heading=30&gamma=10", "--gamma=10"),
        ("heading=400", None),
        ("heading=north", None),
    ],
)
def test_a_heading_that_does_not_apply_is_the_command_line_message(client, capsys, query, option):
    response = client.get(f"/api/point?{query}")
    assert response.status_code == 400
    errors = response.json()["errors"]
    assert set(errors) == {"heading"}
    args = ["point", f"--heading={read_value(query, 'heading')}"] + ([option] if option else [])
    code, _, err = run_cli(capsys, *args)
    assert code == 2
    assert " ".join(errors["heading"].split()) in " ".join(err.split())
    for name in ("map", "headings"):
        assert client.get(f"/api/{name}?{query}").status_code == 400


def read_value(query: str, key: str) -> str:
    return dict(p.split("=") for p in query.split("&"))[key]


def test_a_design_the_model_refuses_is_a_message_next_to_the_heading(client, monkeypatch):
    def refuse(*args, **kwargs):
        raise ValueError("master.magnets: no such magnet")

    monkeypatch.setattr(heading_views, "heading_point", refuse)
    response = client.get("/api/point?heading=12.5")
    assert response.status_code == 400
    assert response.json() == {"errors": {"heading": "master.magnets: no such magnet"}}
    assert client.get("/api/point?theta=1").status_code == 200  # the server goes on


def test_the_curve_over_headings_is_the_library_s(client):
    query = f"theta=0&t=0.002&{TRAILING}"
    body = client.get(f"/api/headings?{query}&heading=10").json()
    curve = body["headings"]
    state = read_state(query)
    robot = state.robot
    headings = heading_span(SpatialParams.from_robot(robot), 181)
    hm = heading_map(robot, 0.002, headings_rad=headings, thetas_rad=np.array([0.0]))
    assert curve["applies"] and curve["symmetric"]
    assert curve["heading_deg"] == pytest.approx(np.degrees(headings), abs=1e-9)
    assert curve["traction_margin"] == _json(list(hm.margin[:, 0]))
    assert [bool(f) for f in curve["failures"]] == list(hm.failures[:, 0] != 0)
    assert curve["verdict"] == _json(wall_verdict(robot, 0.002, 0.0).to_dict())
    assert not curve["verdict"]["works"] and curve["verdict"]["failing"]
    assert curve["worst"] == _json(hm.worst())
    # the heading does not change the curve: sent once
    again = client.get(f"/api/headings?{query}&heading=80&have={body['key']}").json()
    assert again == {"unchanged": True, "key": body["key"]}


def test_the_curve_says_why_it_does_not_apply(client):
    for query, word in (("surface=cylinder", "bend"), ("park_offset=0.01", "parking")):
        curve = client.get(f"/api/headings?{query}").json()["headings"]
        assert curve["applies"] is False and word in curve["reason"]


def test_the_map_at_a_heading_is_the_heading_sweep(client):
    query = "theta=10&heading=60"
    body = client.get(f"/api/map?{query}").json()
    state = read_state(query)
    spec = map_spec(state)
    assert spec["fixed"] == {"heading": pytest.approx(math.radians(60))}
    ds = margin_map(state.robot, spec)
    assert ds.attrs["model"] == "three-dimensional"
    assert body["map"] == _json(map_payload(ds))
    assert body["map"]["heading_deg"] == pytest.approx(60.0)
    assert body["map"] != client.get("/api/map?theta=10").json()["map"]


def _sum(forces, cart: str) -> np.ndarray:
    return sum(np.array(f["vector"]) for f in forces if f["id"].startswith(f"{cart}."))


def _yaw(forces, cart: str) -> float:
    """Moment about the sheet normal of a cart's forces drawn, N·m (the page's axes, mm)."""
    return sum(
        (f["at"][0] * f["vector"][1] - f["at"][1] * f["vector"][0]) / 1e3
        for f in forces
        if f["id"].startswith(f"{cart}.")
    )


def _array_pairs(tmp_path) -> list[tuple[str, str]]:
    path = tmp_path / "array.toml"
    path.write_text(ARRAY_TOML, encoding="utf-8")
    return design_pairs(load_design(path))


@pytest.mark.parametrize("design", ["trailing", "array"])
@pytest.mark.parametrize("heading", [0.0, 35.0, 90.0, 150.0, -120.0])
def test_the_plan_view_s_forces_balance_each_cart(heading, design, tmp_path):
    """Newton and Euler on each cart in the sheet's plane: the in-plane components drawn
    (wheel tractions and side forces, frictions, the magnetic force, the weight) sum to zero,
    and their moment about the normal with the magnetic yaw torque too, on the master; on the
    slave, whose two rolling resistances are drawn as one force at its axle, the moment left
    is their couple, mu_0f (N_0 - N_1) w / 2 (the page is the sheet seen from the master's
    side: its turning sense is the frame's about -y). The fall line points down the page."""
    pairs = _array_pairs(tmp_path) if design == "array" else list(read_state(TRAILING).design_pairs)
    state = read_state([*pairs, ("theta", "-30"), ("t", "0.002"), ("heading", str(heading))])
    view = heading_views.heading_point_view(state.robot, state.options)
    scene, lateral = view["scene"], view["lateral"]
    assert scene["slave_found"]
    forces = scene["forces"]
    scale = max(abs(v) for f in forces for v in f["vector"])
    for cart in ("master", "slave"):
        assert np.abs(_sum(forces, cart)).max() < 1e-6 * scale, cart
    torque = lateral["magnetic_torque_master_y_Nm"]
    assert _yaw(forces, "master") + torque == pytest.approx(0.0, abs=1e-9 * scale)
    slave = state.robot.slave
    track = SpatialParams.from_robot(state.robot).slave.track_width
    couple = (
        slave.wheel_friction
        * (lateral["slave_wheel0_normal_N"] - lateral["slave_wheel1_normal_N"])
        * float(track)
        / 2
    )
    # the magnetic moment on the slave about the master's magnet is minus the master's torque
    # there (action and reaction about one point); the forces drawn otherwise leave the couple
    others = [f for f in forces if f["id"] != "slave.magnetic"]
    assert _yaw(others, "slave") - torque == pytest.approx(couple, abs=1e-9 * scale)
    assert scene["gravity"] == pytest.approx([0.0, -math.cos(math.radians(-30))], abs=1e-12)
    weight = next(f for f in forces if f["id"] == "master.weight")["vector"]
    assert weight[0] == pytest.approx(0.0, abs=1e-12) and weight[1] < 0


def test_designs_with_magnet_arrays_load_and_evaluate(client, capsys, tmp_path):
    path = tmp_path / "array.toml"
    path.write_text(ARRAY_TOML, encoding="utf-8")
    robot = load_design(path)
    pairs = design_pairs(robot)
    assert dict(pairs)["master.magnets"].startswith("[{")
    assert read_state(pairs).robot == robot  # the state holds the arrays as they are
    query = urlencode(pairs)
    planar = client.get("/api/point", params=[*pairs, ("theta", "0")])
    assert planar.status_code == 200, planar.text
    body = client.get("/api/point", params=[*pairs, ("theta", "0"), ("heading", "90")]).json()
    expected = heading_point(robot, 0.0, math.pi / 2)
    point = dict(body["point"])
    scene = point.pop("scene")
    assert point == _json(expected)
    code, out, err = run_cli(capsys, "point", "--theta=0", "--heading=90", f"--design={path}",
                             "--json")  # fmt: skip
    assert code == 0, err
    assert point == json.loads(out)
    magnets = [p for p in scene["parts"] if p["id"] == "master.magnet"]
    assert len(magnets) == 2  # every magnet of the array drawn
    assert client.get("/api/headings", params=pairs).json()["headings"]["applies"]
    assert query  # the design travels in a link
    pinned = client.get("/api/point", params=[("theta", "0"), ("pin", query)])
    assert pinned.status_code == 200, pinned.text
    assert pinned.json()["pinned"]["inputs"]["theta_deg"] == 0.0


def test_a_magnet_array_too_long_for_a_link_is_named():
    value = "[" + ", ".join(["{x_m = 0.0, y_m = 0.005, moment_Am2 = 0.01}"] * 200) + "]"
    with pytest.raises(ValueError, match=r"master\.magnets: value too long \(at most 8000\)"):
        read_state([("master.magnets", value)])


def test_the_explorer_starts_on_a_design_with_magnet_arrays(tmp_path):
    """``upsidedown explore --design`` with ``[[cart.magnets]]``: the start state is the
    design, arrays and all."""
    pairs = _array_pairs(tmp_path)
    with TestClient(create_app(pairs), base_url=BASE) as c:
        start = c.get("/api/controls").json()["start"]
        assert read_state(start).robot == read_state(pairs).robot
        body = c.get(f"/api/point?{start}&theta=0&heading=45").json()
        assert body["point"]["inputs"]["heading_deg"] == pytest.approx(45.0)


def test_the_lateral_numbers_are_the_rows_of_point_heading(client, capsys):
    """The page's numbers across the track are the rows ``upsidedown point --heading``
    prints, in its order and with its labels and units."""
    code, out, _ = run_cli(capsys, "point", "--theta", "0", "--heading", "90")
    assert code in (0, 1)
    rows = client.get("/api/controls").json()["lateral"]
    keys = [r["key"] for r in rows]
    assert keys[: len(HEADING_POINT_KEYS)] == list(HEADING_POINT_KEYS)
    assert sorted(keys) == sorted(SPATIAL_FIELDS)  # and every other lateral quantity after them
    for r in rows:
        assert (r["label"] in out) == r["in_table"], r["label"]
