"""The HTML report: content (design, verdicts, figures, experiments, data links) and a real
browser rendering it with every figure loaded."""

from __future__ import annotations

import json
import re
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import pytest

from upsidedown import prototype, report
from upsidedown.design import ASSUMPTIONS

FIGS = ["fig5", "fig14a", "fig16"]


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.imgs, self.hrefs, self.ids = [], [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.imgs.append(a["src"])
        if tag == "a" and "href" in a:
            self.hrefs.append(a["href"])
        if "id" in a:
            self.ids.append(a["id"])


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    robot = prototype()
    analyses = report.compute_analyses(robot)
    page = report.build_report(robot, out, analyses=analyses, figures=FIGS, points=8)
    return out, page, analyses


def _parse(page: Path) -> _Links:
    links = _Links()
    links.feed(page.read_text(encoding="utf-8"))
    return links


def test_report_links_resolve_and_show_every_figure(built):
    out, page, _ = built
    assert page == out / "index.html"
    links = _parse(page)
    assert links.imgs == [f"figures/{n}.png" for n in FIGS]
    for ref in links.imgs + links.hrefs:
        if ref.startswith("#"):
            assert ref[1:] in links.ids, ref
            continue
        assert not re.match(r"^[a-z]+:", ref), f"absolute link {ref}"
        assert (out / ref).is_file() and (out / ref).stat().st_size > 0, ref
    for kind in ("nc", "csv"):
        for n in FIGS:
            assert f"figures/{n}.{kind}" in links.hrefs
    # SVG only when asked for: the page shows the PNG and says how to get the SVG
    assert not list((out / "figures").glob("*.svg"))
    assert not any(ref.endswith(".svg") for ref in links.hrefs)
    assert "upsidedown run --svg" in page.read_text(encoding="utf-8")


def test_report_with_svg_links_every_figures_svg(tmp_path):
    robot = prototype()
    analyses = report.compute_analyses(robot)
    page = report.build_report(
        robot, tmp_path, analyses=analyses, figures=FIGS[:2], points=6, svg=True
    )
    links = _parse(page)
    assert links.imgs == [f"figures/{n}.png" for n in FIGS[:2]]
    for n in FIGS[:2]:
        assert "<svg" in (tmp_path / "figures" / f"{n}.svg").read_text(encoding="utf-8")[:2000]
        assert links.hrefs.count(f"figures/{n}.svg") == 2  # under the figure, in the data table
    assert "<th>SVG</th>" in page.read_text(encoding="utf-8")


def test_report_design_table_has_units_and_flags_assumptions(built):
    _, page, _ = built
    text = page.read_text(encoding="utf-8")
    for path in ASSUMPTIONS:
        row = re.search(rf"<code>{re.escape(path)}</code>.*?</tr>", text, re.S)
        assert row, path
        assert "assumed" in row.group(0), path
    mass_row = re.search(r"<code>master\.mass_kg</code>.*?</tr>", text, re.S).group(0)
    assert "<td>kg</td>" in mass_row and "assumed" not in mass_row
    moment_row = re.search(r"<code>master\.magnet\.moment_Am2</code>.*?</tr>", text, re.S)
    assert "A·m²" in moment_row.group(0)


def test_changed_assumed_value_is_no_longer_flagged():
    robot = prototype().replace(**{"master.wheel_x_m": -0.05})
    rows = {r["path"]: r for r in report.design_rows(robot)}
    assert rows["master.wheel_x_m"]["assumed"] is None
    assert rows["master.skid_x_m"]["assumed"] == ASSUMPTIONS["master.skid_x_m"]
    assert rows["master.wheel_x_m"]["unit"] == "m"


def test_report_verdicts_and_experiments(built):
    _, page, analyses = built
    text = page.read_text(encoding="utf-8")
    phases = analyses["phases"]
    assert {p["phase"] for p in phases} >= {"floor", "ceiling", "parking", "bend"}
    for p in phases:
        row = re.search(rf"<td><b>{re.escape(p['phase'])}</b></td>.*?</tr>", text, re.S)
        assert row, p["phase"]
        assert ("works" if p["works"] else "FAILS") in row.group(0)
        for name in p["failures"]:
            assert name.replace("_", " ") in row.group(0)
    failing = [p["phase"] for p in phases if not p["works"]]
    assert f"fails in {len(failing)} of {len(phases)}" in text
    for point in analyses["experiment_park"]:
        assert f"{point['t_min_m'] * 1e3:.3f}" in text
    for point in analyses["experiment_slip"]["points"]:
        assert f"{point['theta_slip_deg']:+.1f}" in text
    assert "model (point-dipole)" in text


def test_added_section_appears_and_text_is_escaped(tmp_path):
    def route(ctx):
        (ctx.out_dir / "route.csv").write_text("x\n1\n")
        ctx.add_data_file(ctx.out_dir / "route.csv", "route margins (CSV)")
        return f"<h2>Route</h2><p>{ctx.extras['msg']}</p>"

    sections = report.with_section(report.DEFAULT_SECTIONS, "route", route, after="experiments")
    names = [n for n, _ in sections]
    assert names[names.index("experiments") + 1] == "route" and names[-1] == "data"
    assert "route" not in [n for n, _ in report.DEFAULT_SECTIONS]  # a new sequence, no state
    with pytest.raises(KeyError, match="no section"):
        report.with_section(sections, "x", lambda ctx: "", before="nowhere")
    robot = prototype().replace(name="<script>alert(1)</script>")
    page = report.build_report(
        robot,
        tmp_path,
        analyses={"phases": []},
        figures=[],
        extras={"msg": "route ok"},
        sections=sections,
    )
    text = page.read_text(encoding="utf-8")
    assert '<section id="route"><h2>Route</h2><p>route ok</p></section>' in text
    assert "<script>" not in text and "&lt;script&gt;" in text
    assert "<img" not in text
    assert '<a href="route.csv">route.csv</a> — route margins (CSV)' in text


# --------------------------------------------------------------------------- real browser


_PROBE = """
<script>
window.addEventListener('load', function () {
  var out = [];
  document.querySelectorAll('img').forEach(function (im) {
    out.push({src: im.getAttribute('src'), complete: im.complete, w: im.naturalWidth});
  });
  var pre = document.createElement('pre');
  pre.id = 'img-probe';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>
"""


def _render_image_status(browser: str, page: Path, tmp_path: Path) -> list[dict]:
    """Load a copy of ``page`` (same folder, so relative links hold) with a probe script
    that writes every <img>'s load status into the DOM; return it from ``--dump-dom``."""
    probe = page.with_name("_probe_" + page.name)
    probe.write_text(
        page.read_text(encoding="utf-8").replace("</body>", _PROBE + "</body>"), "utf-8"
    )
    try:
        result = subprocess.run(
            [
                browser,
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--no-first-run",
                f"--user-data-dir={tmp_path / 'profile'}",
                "--virtual-time-budget=10000",
                "--dump-dom",
                probe.as_uri(),
            ],
            capture_output=True,
            text=True,
            timeout=90,
        )
    finally:
        probe.unlink()
    match = re.search(r'<pre id="img-probe">(.*?)</pre>', result.stdout, re.S)
    assert match, f"no probe output; stderr: {result.stderr[-2000:]}"
    return json.loads(match.group(1).replace("&quot;", '"').replace("&amp;", "&"))


@pytest.fixture(scope="module")
def browser(chromium):
    """The system's Chromium (skipped without one), to render the report."""
    return chromium


def test_report_renders_in_chromium_with_every_figure_loaded(built, browser, tmp_path):
    _, page, _ = built
    status = _render_image_status(browser, page, tmp_path)
    assert [s["src"] for s in status] == [f"figures/{n}.png" for n in FIGS]
    for s in status:
        assert s["complete"] and s["w"] > 0, s


def test_browser_probe_detects_a_missing_figure(built, browser, tmp_path):
    """The check above can fail: a page whose image is missing reports naturalWidth 0."""
    out, _, _ = built
    broken = out / "broken.html"
    broken.write_text(
        '<!DOCTYPE html><html><body><img src="figures/nope.png"></body></html>', "utf-8"
    )
    try:
        status = _render_image_status(browser, broken, tmp_path)
    finally:
        broken.unlink()
    assert status == [{"src": "figures/nope.png", "complete": True, "w": 0}]
