"""The explorer in a real browser (the system's Chromium through Playwright), against a real
``upsidedown explore``: what the page shows is what ``upsidedown point``, ``run`` and
``check`` say for the state in its URL. The ``page`` fixture refuses and reports every request
that would leave 127.0.0.1."""

from __future__ import annotations

import json
from urllib.parse import parse_qsl, urlparse

import pytest
from explore_support import SLIDER_BURST, cli_point, design_file, run_cli

from upsidedown.analysis import POINT_KEYS
from upsidedown.explore.state import read_state
from upsidedown.explore.views import map_payload, map_spec, margin_map, phases_view
from upsidedown.io import load_design

pytest.importorskip("uvicorn", reason="the explorer needs the explore extra")

APPLIED = (
    "document.body.dataset.version !== '0' && "
    "document.body.dataset.applied === document.body.dataset.version"
)


def wait(page, timeout_ms: float = 30_000) -> None:
    page.wait_for_function(APPLIED, timeout=timeout_ms)


def open_state(page, explorer, query: str = "") -> None:
    page.goto(explorer.url + (f"?{query}" if query else ""))
    wait(page)


def shown(page) -> dict[str, str]:
    """Every headline number on the page: data-quantity -> data-value (SI, full precision)."""
    return page.evaluate(
        "Object.fromEntries([...document.querySelectorAll('[data-quantity]')]"
        ".map(e => [e.dataset.quantity, e.dataset.value]))"
    )


def query_of(page) -> str:
    return urlparse(page.url).query


def assert_matches_cli(page, capsys, tmp_path) -> dict:
    """The page's numbers are those of ``upsidedown point --json`` for the page's URL."""
    expected = cli_point(capsys, query_of(page), tmp_path)
    numbers = shown(page)
    compared = 0
    for key in POINT_KEYS:
        if key not in numbers:
            continue
        if expected[key] is None:
            assert numbers[key] == "", key
        else:
            assert float(numbers[key]) == expected[key], key
        compared += 1
    assert compared >= 12
    assert numbers["ok"] == str(expected["ok"]).lower()
    return expected


def drag(page, selector: str, fraction: float) -> None:
    """Drag a slider's thumb to ``fraction`` of its track with the mouse, as a person does."""
    box = page.locator(selector).bounding_box()
    value = float(page.locator(selector).input_value()) / 1000
    y = box["y"] + box["height"] / 2
    page.mouse.move(box["x"] + 8 + value * (box["width"] - 16), y)
    page.mouse.down()
    for step in range(1, 11):
        f = value + (fraction - value) * step / 10
        page.mouse.move(box["x"] + 8 + f * (box["width"] - 16), y)
    page.mouse.up()


def map_shown(page) -> dict:
    return page.evaluate("window.explorer.results().map.map")


def test_page_matches_point_and_run_and_stays_offline(page, explorer, capsys, tmp_path):
    query = "t=0.004&theta=0&master.mass_kg=0.3"
    open_state(page, explorer, query)
    assert query_of(page) == query
    expected = assert_matches_cli(page, capsys, tmp_path)
    margin = page.locator('[data-quantity="traction_margin"]')
    assert margin.inner_text() == f"{expected['traction_margin']:.4g}"  # as the CLI prints it
    assert page.locator("#verdict-word").inner_text() == ("works" if expected["ok"] else "FAILS")
    assert page.locator('[data-entry="master.mass_kg"]').input_value() == "0.3"
    assert page.locator('[data-entry="t"]').input_value() == "0.004"
    # the phases, as 'upsidedown run' computes them for this design
    phases = phases_view(read_state(query).robot)
    rows = page.locator("#phases tbody tr")
    assert rows.count() == len(phases)
    for i, v in enumerate(phases):
        row = rows.nth(i)
        assert row.get_attribute("data-phase") == v["phase"]
        assert row.locator("[data-works]").get_attribute("data-works") == str(v["works"]).lower()
        cell = row.locator("td.margin").get_attribute("data-value")
        assert (float(cell) if cell else None) == v["worst_margin"]
    # the map is the sweep for this state, with the point marked
    state = read_state(query)
    assert map_shown(page) == json.loads(
        json.dumps(map_payload(margin_map(state.robot, map_spec(state))))
    )
    marker = page.evaluate("document.getElementById('map').data.find(t => t.name === 'this point')")
    assert marker["x"] == [0] and marker["y"] == [pytest.approx(4.0)]
    # the robot is drawn, the slipping wheel marked
    assert "master.wheel" in page.evaluate("window.explorer.results().point.point.scene.failing")
    assert page.locator('#scene [data-part="master.wheel"].failing').count() == 1
    assert page.locator("#scene [data-force]").count() >= 10
    assert not [p for p in page.problems if "page error" in p], page.problems


def test_numbers_are_printed_as_the_command_line_prints_them(page, explorer):
    """The page formats numbers as ``upsidedown point`` does (``{value:.4g}``)."""
    values = [0.1857, -0.003, 1.0, 12.34, 1.2566e-06, 98765.4, -2.5e-13, 0.000123456, 100.0, 0.0]
    page.goto(explorer.url)
    page.wait_for_function("window.explorer !== undefined")
    shown = page.evaluate("(vs) => vs.map((v) => window.explorer.g4(v))", values)
    assert shown == [f"{v:.4g}" for v in values]


def test_moving_sliders_moves_numbers_and_map(page, explorer, capsys, tmp_path):
    open_state(page, explorer, "t=0.003&theta=-90")
    before = shown(page)
    map_before = map_shown(page)
    drag(page, '[data-slider="theta"]', 0.55)  # towards the wall
    wait(page)
    assert "theta=" in query_of(page) and "theta=-90" not in query_of(page)
    assert shown(page)["traction_margin"] != before["traction_margin"]
    assert_matches_cli(page, capsys, tmp_path)
    assert map_shown(page) == map_before  # the map does not depend on the inclination
    drag(page, '[data-slider="master.mass_kg"]', 0.8)  # a heavier master
    wait(page)
    assert "master.mass_kg=" in query_of(page)
    assert_matches_cli(page, capsys, tmp_path)
    after = map_shown(page)
    assert after["traction_margin"] != map_before["traction_margin"]
    state = read_state(query_of(page))
    assert after == json.loads(json.dumps(map_payload(margin_map(state.robot, map_spec(state)))))


def test_state_from_a_link_with_a_pinned_design(page, explorer, capsys, tmp_path):
    query = "t=0.004&theta=0&master.mass_kg=0.3&master.skid_x_m=0.05&pin=master.mass_kg%3D0.2"
    open_state(page, explorer, query)
    assert_matches_cli(page, capsys, tmp_path)
    # assumed values are marked as in the report: the skid is the link's, the wheel still ours
    assert page.locator('[data-key="master.wheel_x_m"] .badge.assumed').count() == 1
    assert page.locator('[data-key="master.skid_x_m"] .badge.assumed').count() == 0
    pinned = cli_point(capsys, "t=0.004&theta=0", tmp_path)  # the pinned design: the prototype
    value = page.locator('[data-pinned-quantity="traction_margin"]').get_attribute("data-value")
    assert float(value) == pinned["traction_margin"]
    assert page.locator("#phases thead th", has_text="pinned: verdict").count() == 1
    names = page.evaluate("document.getElementById('map').data.map(t => t.name)")
    assert "pinned design: T_μ = 0" in names
    page.locator("#unpin").click()
    wait(page)
    assert "pin=" not in query_of(page)
    assert page.locator("[data-pinned-quantity]").count() == 0


def test_download_the_design_and_check_it(page, explorer, capsys, tmp_path):
    open_state(page, explorer, "theta=0&master.mass_kg=0.35&sheet.thickness_m=0.004")
    with page.expect_download() as info:
        page.locator("#download-design").click()
    path = tmp_path / info.value.suggested_filename
    info.value.save_as(path)
    assert path.name == "prototype.toml"
    robot = load_design(path)
    assert robot == read_state(query_of(page)).robot
    code, _, err = run_cli(capsys, "check", str(path))
    assert code in (0, 1), err  # a verdict on the design, not bad input
    with page.expect_download() as info:
        page.locator("#download-csv").click()
    assert info.value.suggested_filename == "prototype-traction-margin-map.csv"


def test_invalid_values_get_the_command_line_message(page, explorer, capsys, tmp_path):
    open_state(page, explorer, "theta=0")
    entry = page.locator('[data-entry="master.mass_kg"]')
    entry.fill("-1")
    entry.press("Enter")
    wait(page)
    message = page.locator('[data-error-for="master.mass_kg"]')
    code, _, err = run_cli(
        capsys, "check", str(design_file([("master.mass_kg", "-1")], tmp_path / "bad.toml"))
    )
    assert code == 2
    assert message.inner_text() in err.splitlines()[1].strip()
    assert message.inner_text() == "master.mass_kg = -1: expected a number > 0.0 (kg)"
    assert page.locator("#errors-banner").is_visible()
    assert "master.mass_kg=-1" in query_of(page)
    t = page.locator('[data-entry="t"]')
    t.fill("3")
    t.press("Enter")
    wait(page)
    code, _, err = run_cli(capsys, "point", "--t", "3")
    assert code == 2
    assert page.locator('[data-error-for="t"]').inner_text() == err.strip().removeprefix("error: ")
    entry.fill("0.25")
    entry.press("Enter")
    t.fill("3mm")
    t.press("Enter")
    wait(page)
    assert message.inner_text() == "" and page.locator('[data-error-for="t"]').inner_text() == ""
    assert not page.locator("#errors-banner").is_visible()
    assert_matches_cli(page, capsys, tmp_path)


def test_rapid_slider_moves_do_not_pile_up(browser, explorer, capsys, tmp_path):
    """A hundred slider steps at once in each of three tabs: each page sends at most one
    request per kind at a time, the server computes a few, and every tab ends on its last
    state."""
    context = browser.new_context()
    tabs = [context.new_page() for _ in range(3)]
    try:
        for i, tab in enumerate(tabs):
            tab.goto(f"{explorer.url}?theta=0&t=0.00{3 + i}")
        for tab in tabs:
            wait(tab)
        counts = explorer.stats()["counts"]
        for i, tab in enumerate(tabs):
            tab.evaluate(SLIDER_BURST, ["master.mass_kg", 200 + 10 * i, 100])
        for tab in tabs:
            wait(tab, 60_000)
        after = explorer.stats()["counts"]
        requests = after.get("point.requests", 0) - counts.get("point.requests", 0)
        computed = after.get("map.computed", 0) - counts.get("map.computed", 0)
        assert requests <= 3 * 15, requests  # not 300: the pages coalesce
        assert computed <= requests
        for tab in tabs:
            assert_matches_cli(tab, capsys, tmp_path)
            mass = dict(parse_qsl(query_of(tab)))["master.mass_kg"]
            assert tab.locator('[data-entry="master.mass_kg"]').input_value() == mass
        print(f"3 tabs x 100 slider steps: {requests} point requests, {computed} maps computed")
    finally:
        context.close()


def test_update_latency(page, explorer):
    """From a change to every result on the page: measured in the browser."""
    open_state(page, explorer, "theta=0")
    for i in range(8):
        page.locator('[data-entry="theta"]').fill(str(-80 + 20 * i))
        page.locator('[data-entry="theta"]').press("Enter")
        wait(page)
    for i in range(6):
        page.locator('[data-entry="master.mass_kg"]').fill(f"{0.21 + 0.01 * i:.2f}")
        page.locator('[data-entry="master.mass_kg"]').press("Enter")
        wait(page)
    timings = page.evaluate("window.explorer.timings.map(t => t.ms)")
    point_ms = sorted(timings[1:9])
    design_ms = sorted(timings[9:])
    print(
        f"update latency: operating point median {point_ms[4]:.0f} ms (max {point_ms[-1]:.0f}); "
        f"design median {design_ms[3]:.0f} ms (max {design_ms[-1]:.0f})"
    )
    assert point_ms[4] < 1000 and design_ms[3] < 2000  # generous: a shared 2-core machine
