"""The explorer's server without a browser: routes, messages, downloads, bad requests, and
how it keeps work from piling up."""

from __future__ import annotations

import asyncio
import re
import threading
import time
from urllib.parse import quote

import pytest
from explore_support import run_cli
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytest.importorskip("starlette", reason="the explorer needs the explore extra")
from starlette.testclient import TestClient  # noqa: E402

from upsidedown.design import prototype  # noqa: E402
from upsidedown.explore import server as server_module  # noqa: E402
from upsidedown.explore.server import Explorer, create_app  # noqa: E402
from upsidedown.explore.state import read_state  # noqa: E402
from upsidedown.explore.views import map_spec, margin_map  # noqa: E402
from upsidedown.io import load_design  # noqa: E402
from upsidedown.studies.sweep_files import load  # noqa: E402

BASE = "http://127.0.0.1"


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(), base_url=BASE, raise_server_exceptions=False) as c:
        yield c


def test_page_and_assets_are_served_locally(client):
    page = client.get("/")
    assert page.status_code == 200
    refs = re.findall(r'(?:src|href)="([^"]+)"', page.text)
    assert refs and all(r.startswith(("/", "#", "data:")) for r in refs), refs
    for ref in refs:
        if ref.startswith("/"):
            response = client.get(ref)
            assert response.status_code == 200, ref
    js = client.get("/vendor/plotly.min.js")
    assert js.headers["content-type"].startswith("text/javascript")
    assert len(js.content) > 1_000_000  # the whole library, not a loader
    for asset in ("/static/explore.js", "/static/explore.css"):
        text = client.get(asset).text.replace("http://www.w3.org/2000/svg", "")  # a name only
        assert not re.search(r"https?://", text), asset  # nothing fetched from elsewhere


def test_controls(client):
    body = client.get("/api/controls").json()
    assert {"design", "point", "start"} <= set(body)
    assert body["start"] == ""


def test_point_route(client):
    body = client.get("/api/point?t=0.004&theta=0&master.mass_kg=0.3").json()
    assert body["point"]["inputs"]["thickness_m"] == 0.004
    assert body["design_query"] == "master.mass_kg=0.3"
    assert {r["path"] for r in body["design"] if r["assumed"]} >= {"master.wheel_x_m"}
    assert "pinned" not in body
    pinned = client.get("/api/point?theta=0&pin=master.mass_kg%3D0.4").json()["pinned"]
    assert pinned["inputs"]["theta_deg"] == 0.0
    assert "scene" not in pinned


def test_assumed_fields_follow_the_design(client):
    rows = {r["path"]: r for r in client.get("/api/point?master.wheel_x_m=-0.05").json()["design"]}
    assert rows["master.wheel_x_m"]["assumed"] is None  # the user's value, not ours
    assert rows["master.skid_x_m"]["assumed"]


def test_bad_state_is_400_with_messages_by_field(client):
    response = client.get("/api/point?master.mass_kg=-1&t=3")
    assert response.status_code == 400
    errors = response.json()["errors"]
    assert set(errors) == {"master.mass_kg", "t"}
    for name in ("map", "phases"):
        assert client.get(f"/api/{name}?master.mass_kg=-1").status_code == 400


def test_map_and_phases_are_sent_once_per_change(client):
    first = client.get("/api/map?theta=10").json()
    key = first["key"]
    assert len(first["map"]["traction_margin"]) == len(first["map"]["t_m"])
    again = client.get(f"/api/map?theta=80&have={key}").json()
    assert again == {"unchanged": True, "key": key}
    other = client.get(f"/api/map?theta=80&master.mass_kg=0.3&have={key}").json()
    assert other["key"] != key and "map" in other
    phases = client.get("/api/phases?theta=10").json()
    assert client.get(f"/api/phases?theta=-5&have={phases['key']}").json()["unchanged"]
    counts = client.get("/api/stats").json()["counts"]
    assert counts["map.unchanged"] >= 1 and counts["phases.unchanged"] >= 1


def test_design_download_loads_back_and_checks(client, capsys, tmp_path):
    response = client.get("/download/design.toml?master.mass_kg=0.3&theta=0&name=my%20robot")
    assert response.status_code == 200
    assert 'filename="my-robot.toml"' in response.headers["content-disposition"]
    path = tmp_path / "my-robot.toml"
    path.write_bytes(response.content)
    assert load_design(path) == prototype().replace(**{"master.mass_kg": 0.3, "name": "my robot"})
    code, _, err = run_cli(capsys, "check", str(path))
    assert code in (0, 1), err  # a verdict, not bad input
    assert client.get("/download/design.toml?master.mass_kg=-1").status_code == 400


def test_a_design_name_in_any_script_gives_an_ascii_file_name(client):
    """Header values are Latin-1 on the wire: letters outside ASCII (here U+00AA, a Latin-1
    byte that is no UTF-8) become dashes in the offered file name."""
    response = client.get("/download/design.toml?name=%C2%AAb%C3%A9")
    assert response.status_code == 200
    assert 'filename="-b-.toml"' in response.headers["content-disposition"]


@pytest.mark.parametrize("suffix", ["csv", "nc"])
def test_map_download_is_the_map(client, tmp_path, suffix):
    query = "theta=0&surface=cylinder&rho=0.4"
    response = client.get(f"/download/map.{suffix}?{query}")
    assert response.status_code == 200
    path = tmp_path / f"map.{suffix}"
    path.write_bytes(response.content)
    ds = load(path)
    state = read_state(query)
    expected = margin_map(state.robot, map_spec(state))
    assert ds["traction_margin"].dims == ("theta", "t")
    assert ds["traction_margin"].values.tobytes() == expected["traction_margin"].values.tobytes()
    assert ds.attrs["surface"] == "cylinder"


def test_unknown_routes_and_types(client):
    assert client.get("/download/map.xlsx").status_code == 404
    missing = client.get("/nothing")
    assert missing.status_code == 404 and missing.json()["error"]


def test_other_host_names_are_refused():
    with TestClient(create_app(), base_url="http://evil.example") as c:
        assert c.get("/api/controls").status_code == 400
    with TestClient(create_app(allowed_hosts=["*"]), base_url="http://evil.example") as c:
        assert c.get("/api/controls").status_code == 200


def test_an_internal_error_is_a_message_and_the_server_goes_on(client, monkeypatch):
    def broken(state):
        raise RuntimeError("boom")

    monkeypatch.setitem(
        server_module.VIEWS, "point", (lambda s: "x" + repr(time.time()), broken, False)
    )
    with TestClient(create_app(), base_url=BASE, raise_server_exceptions=False) as c:
        response = c.get("/api/point?theta=1")
        assert response.status_code == 500
        assert response.json()["error"] == "internal error: RuntimeError: boom"
        assert c.get("/api/phases?theta=1").status_code == 200


_TEXT = st.text(alphabet=st.characters(codec="utf-8"), max_size=30)
_KEYS = st.one_of(
    st.sampled_from(["t", "theta", "surface", "rho", "face", "gamma", "travel", "park_offset",
                     "pin", "master.mass_kg", "master.magnet.shape", "sheet.face", "master",
                     "master.magnet", "name", "mu0", "seq", "client", "have"]),
    _TEXT,
)  # fmt: skip


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(pairs=st.lists(st.tuples(_KEYS, _TEXT), max_size=6), route=st.sampled_from(
    ["/api/point", "/api/map", "/api/phases", "/download/design.toml"]))  # fmt: skip
def test_no_request_crashes_the_server(client, pairs, route):
    query = "&".join(f"{quote(k)}={quote(v)}" for k, v in pairs)
    response = client.get(f"{route}?{query}")
    assert response.status_code in (200, 400), (query, response.text[:300])
    if response.status_code == 400:
        errors = response.json()["errors"]
        assert errors and all(isinstance(m, str) and m for m in errors.values())


# --------------------------------------------------------------------------- coalescing


def _run(coroutine_function):
    """Run ``coroutine_function()`` on an event loop of its own thread (Playwright's sync API,
    when the browser tests ran first, keeps a loop running in this one)."""
    out = []
    thread = threading.Thread(target=lambda: out.append(asyncio.run(coroutine_function())))
    thread.start()
    thread.join(30)
    assert out, "the scenario did not finish"
    return out[0]


class _FakeRequest:
    def __init__(self, client="", seq="", gone=False):
        self.query_params = {"client": client, "seq": seq}
        self._gone = gone

    async def is_disconnected(self) -> bool:
        return self._gone


def test_stale_and_abandoned_requests_are_not_computed():
    ex = Explorer(workers=1)
    computed = []

    async def scenario():
        gate = threading.Event()

        def slow():
            gate.wait(5)
            computed.append("slow")
            return {"v": 0}

        def compute(tag):
            computed.append(tag)
            return {"v": tag}

        ex.note(_FakeRequest("a", "1"), "point")
        running = asyncio.create_task(ex.result(_FakeRequest("a", "1"), "point", "k1", slow))
        await asyncio.sleep(0.05)  # the one worker is busy now
        ex.note(_FakeRequest("a", "2"), "point")
        stale = asyncio.create_task(
            ex.result(_FakeRequest("a", "2"), "point", "k2", lambda: compute(2))
        )
        await asyncio.sleep(0.01)
        ex.note(_FakeRequest("a", "3"), "point")  # a newer request of the same page arrives
        newest = asyncio.create_task(
            ex.result(_FakeRequest("a", "3"), "point", "k3", lambda: compute(3))
        )
        away = _FakeRequest("b", "1", gone=True)  # its page went away
        gone = asyncio.create_task(ex.result(away, "point", "k4", lambda: compute(4)))
        await asyncio.sleep(0.01)
        gate.set()
        return await asyncio.gather(running, stale, newest, gone)

    results = _run(scenario)
    assert results == [{"v": 0}, None, {"v": 3}, None]
    assert computed == ["slow", 3]
    assert ex.stats["point.superseded"] == 2


def test_identical_requests_share_one_computation():
    ex = Explorer(workers=2)
    calls = []

    def compute():
        calls.append(1)
        time.sleep(0.2)
        return {"v": 1}

    async def scenario():
        return await asyncio.gather(
            *(ex.result(_FakeRequest(f"tab{i}", "1"), "map", "same", compute) for i in range(5))
        )

    assert _run(scenario) == [{"v": 1}] * 5
    assert calls == [1]
    assert ex.stats["map.shared"] == 4
    assert _run(lambda: ex.result(_FakeRequest(), "map", "same", compute)) == {"v": 1}
    assert ex.stats["map.cached"] == 1 and calls == [1]


def test_warm_up_fills_the_cache():
    ex = Explorer([("master.mass_kg", "0.3")])
    ex.warm_up()
    state = read_state("master.mass_kg=0.3")
    for key_of, _, _ in server_module.VIEWS.values():
        assert key_of(state) in ex.cache
