"""Fixtures of the explorer's tests: one real explorer server (``upsidedown explore`` in a
subprocess) and one headless Chromium (the system's), shared by a module's tests."""

from __future__ import annotations

import pytest
from explore_support import CHROMIUM_ARGS, start_server, stop_server


@pytest.fixture(scope="module")
def explorer():
    """One explorer server for a module's browser tests."""
    server = start_server()
    yield server
    stop_server(server)


# --------------------------------------------------------------------------- the browser


@pytest.fixture(scope="module")
def browser(chromium):
    """The system's Chromium (:func:`chromium`: skipped without one), driven by Playwright;
    closed (and Playwright's event loop with it) when the module's tests are done, so that
    later tests may run their own loops."""
    path = chromium
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=path, args=CHROMIUM_ARGS)
        yield chromium
        chromium.close()


@pytest.fixture
def page(browser, explorer):
    """A fresh page; every request that would leave 127.0.0.1 is refused and recorded."""
    context = browser.new_context(accept_downloads=True, viewport={"width": 1600, "height": 1000})
    outside: list[str] = []
    problems: list[str] = []

    def guard(route) -> None:
        url = route.request.url
        if url.startswith(("http://127.0.0.1:", "data:", "blob:")):
            route.continue_()
        else:
            outside.append(url)
            route.abort()

    context.route("**/*", guard)
    tab = context.new_page()
    tab.on("pageerror", lambda err: problems.append(f"page error: {err}"))
    tab.on(
        "console", lambda m: problems.append(f"console: {m.text}") if m.type == "error" else None
    )
    tab.outside_requests = outside
    tab.problems = problems
    yield tab
    context.close()
    assert not outside, f"requests that left 127.0.0.1: {outside}"
