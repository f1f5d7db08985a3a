"""Timings of the explorer (``upsidedown explore``). Run by hand, not in the test suite:

    python benchmarks/explore_bench.py              # needs the explore extra and Chromium
    python benchmarks/explore_bench.py --frameworks # also the import time of Dash and Panel,
                                                    # where they happen to be installed

Prints, for one run on this machine:

1. start-up: from the command to the first page served, and to the start design's results
   computed (the server computes them while the page loads), wall and CPU time of the server;
2. update latency in the browser, from a change (a value typed, a slider dragged) to every
   result on the page: operating-point changes and design changes, median and worst;
3. rapid slider moves: 100 slider steps at once in each of 1 and 3 tabs: requests the pages
   sent, results the server computed, dropped as stale or shared, and how long until every
   tab shows its last state;
4. the server's own compute time per result (point, map, phases), median.

The machine is shared: the load average is printed; CPU times show the work itself.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "explore"))

from explore_support import (  # noqa: E402
    CHROMIUM_ARGS,
    SLIDER_BURST,
    start_server,
    stop_server,
)


def chromium_path() -> str | None:
    """The tests' lookup of the system's Chromium (``tests/conftest.py``)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "tests_conftest", HERE.parent / "tests" / "conftest.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.chromium_path()


APPLIED = (
    "document.body.dataset.version !== '0' && "
    "document.body.dataset.applied === document.body.dataset.version"
)


def cpu_seconds(pid: int) -> float | None:
    """User + system CPU time of a running process (Linux), s."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def load() -> str:
    try:
        return " / ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "?"


def start_up() -> None:
    print("1. start-up")
    for run in range(3):
        started = time.perf_counter()
        server = start_server()
        page_s = time.perf_counter() - started
        while True:
            compute = json.loads(server.get("/api/stats"))["compute"]
            if "phases.warm-up" in compute:
                break
            time.sleep(0.02)
        ready_s = time.perf_counter() - started
        cpu = cpu_seconds(server.proc.pid)
        warm = {k: round(v["median_ms"]) for k, v in compute.items()}
        print(
            f"   run {run + 1}: first page {page_s:.2f} s, start design's results {ready_s:.2f} s "
            f"(server CPU {cpu:.2f} s; warm-up ms {warm})"
        )
        stop_server(server)


def frameworks() -> None:
    print("   import time of the frameworks considered (user+sys CPU, best of 3):")
    for module in ("starlette.applications, uvicorn", "dash", "panel", "bokeh.server.server"):
        best = None
        for _ in range(3):
            before = os.times()
            code = subprocess.run(
                [sys.executable, "-c", f"import {module}"], check=False
            ).returncode
            after = os.times()
            if code:
                best = None
                break
            spent = (after.children_user - before.children_user) + (
                after.children_system - before.children_system
            )
            best = spent if best is None else min(best, spent)
        print(f"     {module}: {'not installed' if best is None else f'{best:.2f} s'}")


def browser_timings(server) -> None:
    from playwright.sync_api import sync_playwright

    path = chromium_path()
    if path is None:
        print("2-3. no Chromium: no browser timings")
        return
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=path, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1600, "height": 1000})
        page.goto(server.url + "?theta=0")
        page.wait_for_function(APPLIED, timeout=60_000)
        first = page.evaluate("window.explorer.timings[0].ms")
        print(f"2. update latency (browser; first load of the page's results {first:.0f} ms)")

        def typed(key: str, values) -> list[float]:
            out = []
            entry = page.locator(f'[data-entry="{key}"]')
            for value in values:
                entry.fill(str(value))
                entry.press("Enter")
                page.wait_for_function(APPLIED, timeout=60_000)
                out.append(page.evaluate("window.explorer.timings.at(-1).ms"))
            return out

        point = typed("theta", [-80 + 8 * i for i in range(20)])
        point_kinds = page.evaluate("window.explorer.shownAfter.slice()")
        design = typed("master.mass_kg", [f"{0.15 + 0.01 * i:.2f}" for i in range(12)])
        kinds = page.evaluate("window.explorer.shownAfter.slice()")[len(point_kinds) :]
        for name, ms in (("operating point (theta typed)", point), ("design (mass typed)", design)):
            print(
                f"   {name}: median {statistics.median(ms):.0f} ms, worst {max(ms):.0f} ms "
                f"({len(ms)} changes)"
            )
        each = {
            kind: statistics.median(k["ms"] for k in kinds if k["name"] == kind)
            for kind in ("point", "map", "phases")
        }
        print(
            "   design changes, each result on the page (median): "
            + ", ".join(f"{kind} {ms:.0f} ms" for kind, ms in each.items())
        )
        drags = []
        slider = page.locator('[data-slider="theta"]')
        for target in (0.2, 0.8, 0.4, 0.6):
            box = slider.bounding_box()
            y = box["y"] + box["height"] / 2
            x0 = box["x"] + 8 + float(slider.input_value()) / 1000 * (box["width"] - 16)
            page.mouse.move(x0, y)
            page.mouse.down()
            for step in range(1, 21):
                x = x0 + (box["x"] + 8 + target * (box["width"] - 16) - x0) * step / 20
                page.mouse.move(x, y)
            released = time.perf_counter()
            page.mouse.up()
            page.wait_for_function(APPLIED, timeout=60_000)
            drags.append((time.perf_counter() - released) * 1e3)
        print(
            f"   slider dragged (20 mouse moves): last state shown {statistics.median(drags):.0f}"
            f" ms after the mouse is released (median of {len(drags)})"
        )

        print("3. rapid slider moves (100 steps at once per tab)")
        for tabs_n in (1, 3):
            context = browser.new_context()
            tabs = [context.new_page() for _ in range(tabs_n)]
            for i, tab in enumerate(tabs):
                tab.goto(f"{server.url}?theta={10 * i}")
            for tab in tabs:
                tab.wait_for_function(APPLIED, timeout=60_000)
            before = server.stats()["counts"]
            started = time.perf_counter()
            for i, tab in enumerate(tabs):
                tab.evaluate(SLIDER_BURST, ["master.mass_kg", 150 + 20 * i, 100])
            for tab in tabs:
                tab.wait_for_function(APPLIED, timeout=120_000)
            elapsed = time.perf_counter() - started
            after = server.stats()["counts"]

            def delta(name: str, after=after, before=before) -> int:
                return sum(
                    after.get(f"{e}.{name}", 0) - before.get(f"{e}.{name}", 0)
                    for e in ("point", "map", "phases")
                )

            print(
                f"   {tabs_n} tab(s) x 100 steps: {delta('requests')} requests sent, "
                f"{delta('computed')} results computed, {delta('superseded')} dropped as stale, "
                f"{delta('shared')} shared, {delta('cached')} from the cache; every tab on its "
                f"last state after {elapsed:.2f} s"
            )
            context.close()
        browser.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frameworks", action="store_true", help="also time Dash and Panel")
    args = parser.parse_args()
    print(f"explorer timings, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, load {load()}")
    start_up()
    if args.frameworks:
        frameworks()
    server = start_server()
    try:
        browser_timings(server)
        compute = server.stats()["compute"]
        print("4. server compute per result (wall, in its worker thread): " + ", ".join(
            f"{k} {v['median_ms']:.0f} ms" for k, v in compute.items() if "warm" not in k
        ))  # fmt: skip
    finally:
        stop_server(server)
    print(f"load average at the end: {load()}")


if __name__ == "__main__":
    main()
