"""The notebooks in a real browser, as a student uses them: Voilà and headless Chromium.

Marked ``browser`` (not in the default run; ``.ci/run`` runs ``pytest -m browser``). For every
notebook: the page loads, every slider moves by keyboard (its handle focused, ArrowRight) and
a figure or readout changes, no JavaScript error, no Python traceback in the page. How fast is
not asserted here: ``benchmarks/bench_browser.py`` measures it.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from browser import (
    ROOT,
    at_max,
    chromium_available,
    controls,
    launch,
    open_notebook,
    output_snapshot,
    page_problems,
    press,
    settle,
    voila_server,
)

pytestmark = pytest.mark.browser

NOTEBOOKS = sorted(p.name for p in (ROOT / "notebooks").glob("*.ipynb"))
#: sliders each notebook must have (a notebook that lost its app fails here; 06: L0^1 and
#: the jump along its descent path)
SLIDERS = {"01": 5, "02": 3, "03": 2, "04": 1, "06": 2, "07": 2}


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    pytest.importorskip("voila")
    if not chromium_available():
        pytest.skip("no Chromium at /usr/bin/chromium (apt-get install chromium)")
    env = dict(os.environ)
    env.setdefault("SAGEDU_CI", "1")  # the short sweeps: this tests the app, not the search
    log = Path(tmp_path_factory.mktemp("voila")) / "voila.log"
    with voila_server(env=env, log=log) as url:
        yield url


@pytest.fixture(scope="module")
def browser():
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as pw:
        b = launch(pw)
        yield b
        b.close()


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_notebook_in_chromium(server, browser, name):
    page = browser.new_page(viewport={"width": 1366, "height": 900})
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    try:
        open_notebook(page, server, name)
        assert page_problems(page) == []
        handles = controls(page)
        assert handles.count() == SLIDERS.get(name[:2], 0)
        for k in range(handles.count()):
            handle = handles.nth(k)
            if handle.locator("xpath=ancestor::*[@disabled]").count():
                # a slider that follows the others (notebook 01's endpoint in force mode):
                # switch the mode with the toggle button that is not selected
                page.locator(".widget-toggle-button:not(.mod-active)").first.click()
                page.wait_for_function(
                    "h => !h.closest('[disabled]')", arg=handle.element_handle(),
                    timeout=30_000)
            before = output_snapshot(page)
            # a slider that starts at its maximum (notebook 06: L0^1 at the starting
            # lengths, the experiment decreases it) moves the other way
            press(page, handle, "ArrowLeft" if at_max(handle) else "ArrowRight")
            settle(page)  # an app that computes for seconds (notebook 07): its result
            assert output_snapshot(page) != before, f"slider {k + 1} changed nothing"
        assert page_problems(page) == []
        assert errors == []
    finally:
        page.close()
