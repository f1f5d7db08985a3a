"""The explorer's heading control in a real browser (the system's Chromium through
Playwright) against a real ``upsidedown explore``: moving the heading switches the page to the
three-dimensional model, and what it shows is what ``upsidedown point --heading`` says."""

from __future__ import annotations

import pytest
from explore_support import cli_point, run_cli
from test_browser import assert_matches_cli, drag, open_state, query_of, shown, wait

from upsidedown.analysis import POINT_KEYS
from upsidedown.quantities import HEADING_POINT_KEYS

pytest.importorskip("uvicorn", reason="the explorer needs the explore extra")

#: A design whose slave holds its course (its wheels trail its magnet): on a wall at t = 2 mm
#: it works driving straight up and fails driving across.
QUERY = "theta=0&t=0.002&slave.wheel_x_m=0.02&slave.skid_x_m=-0.02"


def assert_heading_matches_cli(page, capsys, tmp_path) -> dict:
    """Every number the page shows is ``upsidedown point --heading --json``'s for its URL."""
    expected = cli_point(capsys, query_of(page), tmp_path)
    numbers = shown(page)
    compared = {**{k: expected[k] for k in POINT_KEYS if k in numbers}, **expected["lateral"]}
    assert set(HEADING_POINT_KEYS) <= set(compared) and len(compared) > 30
    for key, value in compared.items():
        if value is None:
            assert numbers[key] == "", key
        else:
            assert float(numbers[key]) == value, key
    assert numbers["ok"] == str(expected["ok"]).lower()
    return expected


def verdict(page) -> str:
    return page.locator("#verdict-word").inner_text()


def test_moving_the_heading_switches_to_the_three_dimensional_model(
    page, explorer, capsys, tmp_path
):
    open_state(page, explorer, QUERY)
    assert_matches_cli(page, capsys, tmp_path)  # no heading: the planar model
    assert page.locator("#lateral").is_hidden()
    assert page.locator('[data-entry="heading"]').input_value() == ""
    # the curve over headings at this inclination, with the library's verdict over them
    curve = page.evaluate("window.explorer.results().headings.headings")
    assert curve["applies"] and not curve["verdict"]["works"]
    assert page.locator("#heading-verdict").get_attribute("data-works") == "false"
    assert curve["verdict"]["verdict"] in page.locator("#heading-verdict").inner_text()
    # straight up: the three-dimensional model, and the design works there
    entry = page.locator('[data-entry="heading"]')
    entry.fill("0")
    entry.press("Enter")
    wait(page)
    assert "heading=0" in query_of(page)
    up = assert_heading_matches_cli(page, capsys, tmp_path)
    assert up["ok"] and verdict(page) == "works"
    assert page.locator("#lateral").is_visible()
    assert page.locator("#scene").get_attribute("data-view") == "plan"
    # drag the heading across the wall: the verdict turns, named by the library
    drag(page, '[data-slider="heading"]', 0.75)
    wait(page)
    heading = float(dict(p.split("=") for p in query_of(page).split("&"))["heading"])
    assert 60 < heading < 120
    across = assert_heading_matches_cli(page, capsys, tmp_path)
    assert not across["ok"] and verdict(page) == "FAILS"
    listed = page.locator("#verdict-text li").all_inner_texts()
    assert [t.split(":")[0] for t in listed] == [n.replace("_", " ") for n in across["failures"]]
    failing = page.evaluate("window.explorer.results().point.point.scene.failing")
    assert "master.wheel0" in failing
    assert page.locator('#scene [data-part="master.wheel0"].failing').count() == 1
    marker = page.evaluate(
        "document.getElementById('headings').data.find(t => t.name === 'this heading').x"
    )
    assert marker == [pytest.approx(heading), pytest.approx(heading)]
    # the map is the three-dimensional model's at this heading
    assert page.evaluate("window.explorer.results().map.map.model") == "three-dimensional"
    # back to the planar model
    page.locator('[data-key="heading"] button.reset').click()
    wait(page)
    assert "heading" not in query_of(page)
    assert page.locator("#lateral").is_hidden()
    assert_matches_cli(page, capsys, tmp_path)
    assert not [p for p in page.problems if "page error" in p], page.problems


def test_a_heading_where_the_model_does_not_apply_says_so(page, explorer, capsys):
    open_state(page, explorer, "heading=30&surface=cylinder")
    message = page.locator('[data-error-for="heading"]')
    code, _, err = run_cli(capsys, "point", "--heading=30", "--surface=cylinder")
    assert code == 2
    assert message.is_visible()
    assert " ".join(message.inner_text().split()) in " ".join(err.split())
    assert page.locator("#errors-banner").is_visible()
    page.locator('[data-key="heading"] button.reset').click()
    wait(page)
    assert message.inner_text() == "" and not page.locator("#errors-banner").is_visible()
    note = page.locator("#headings .plot-note").inner_text()
    assert "flat sheets only" in note  # no curve over headings on a bend
    # a heading, then the ramp: the heading applies while driving only, and goes
    open_state(page, explorer, "heading=45")
    page.locator('[data-entry="mode"]').select_option("ramp")
    wait(page)
    assert "heading" not in query_of(page) and "gamma=" in query_of(page)
    assert page.locator('[data-key="heading"]').is_hidden()
