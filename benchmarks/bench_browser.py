"""How the notebooks feel in a real browser: load time in Voilà and slider latency.

Serves ``notebooks/`` with Voilà on 127.0.0.1 (as ``sagedu app`` does), opens each notebook in
headless Chromium (the system's ``/usr/bin/chromium``) and measures

* **load**: from the request to the moment Voilà has run every cell;
* **slider latency**: keypress (ArrowRight / ArrowLeft on a focused slider handle) to the
  first animation frame after a figure or a readout of the app changed, measured in the page
  (``performance.now()`` at the keydown and after the change; see ``tests/browser.py``).
  Each slider is moved ``--moves`` times one way then as many back (turning round at an end
  of its range); notebook 04 is also moved next to its fold (after "go to the fold");
* **done**: keypress to the result, for an app that first says it is computing (notebook
  07 traces a new cross-section in seconds; ``tests/browser.py``'s ``settle``).

Run::

    python benchmarks/bench_browser.py [--ci] [--moves 10] [--screens DIR] [NOTEBOOK ...]

``--ci`` runs the notebooks with ``SAGEDU_CI=1`` (short searches); without it they run as a
student gets them. ``--screens`` saves a screenshot of each app before and after one move of its
first slider (and, in notebook 04, at the fold). The
numbers depend on the machine's load: the script prints the load average next to them.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

# this checkout's sagedu and the browser helpers of its tests
sys.path[:0] = [str(Path(__file__).resolve().parents[1]),
                str(Path(__file__).resolve().parents[1] / "tests")]

from browser import (  # noqa: E402
    ROOT,
    at_max,
    at_min,
    controls,
    launch,
    open_notebook,
    page_problems,
    press,
    settle,
    voila_server,
)


def p95(values: list[float]) -> float:
    v = sorted(values)
    return v[min(len(v) - 1, round(0.95 * (len(v) - 1)))]


def _enable(page, handle) -> None:
    """A disabled slider (one that follows the others): switch the mode of the app."""
    if handle.locator("xpath=ancestor::*[@disabled]").count():
        page.locator(".widget-toggle-button:not(.mod-active)").first.click()
        page.wait_for_function("h => !h.closest('[disabled]')", arg=handle.element_handle(),
                               timeout=60_000)


def bench_notebook(browser, url: str, name: str, moves: int, screens: Path | None) -> dict:
    page = browser.new_page(viewport={"width": 1366, "height": 900}, device_scale_factor=2)
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    try:
        load = open_notebook(page, url, name, timeout_s=900)
        handles = controls(page)
        # the output that holds the app (its sliders)
        app = page.locator(".jp-OutputArea-output:has(.noUi-handle)").first \
            if handles.count() else None
        if screens and app is not None:
            app.scroll_into_view_if_needed()
            app.screenshot(path=str(screens / f"{name[:2]}_before.png"))
        elif screens:
            # no app (notebook 00): the top of the page, what a student sees first
            page.screenshot(path=str(screens / f"{name[:2]}_before.png"))
        lat: list[float] = []
        done: list[float] = []
        for k in range(handles.count()):
            h = handles.nth(k)
            _enable(page, h)
            # `moves` presses out and as many back; a slider at an end of its range turns
            # round (notebook 06's starts at its maximum, notebook 07's z_g reaches its own
            # in five steps)
            up = not at_max(h)
            for j in range(2 * moves):
                if j == moves:
                    up = not up
                if up and at_max(h):
                    up = False
                elif not up and at_min(h):
                    up = True
                lat.append(press(page, h, "ArrowRight" if up else "ArrowLeft"))
                done.append(settle(page))
                if screens and app is not None and k == 0 and j == 0:
                    # after one move of the first slider: what a student sees change
                    app.screenshot(path=str(screens / f"{name[:2]}_after.png"))
        near_fold: list[float] = []
        button = page.get_by_role("button", name="go to the fold")
        if button.count():
            button.click()
            page.wait_for_function(
                "() => document.body.innerText.includes('the two IK solutions coincide')",
                timeout=60_000)
            h = handles.nth(0)
            for key in ["ArrowLeft"] * moves + ["ArrowRight"] * moves:
                near_fold.append(press(page, h, key))
            if screens:
                app.screenshot(path=str(screens / f"{name[:2]}_fold.png"))
        return {"name": name, "load": load, "lat": lat, "done": done, "near_fold": near_fold,
                "problems": page_problems(page) + errors}
    finally:
        page.close()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("notebooks", nargs="*", help="names or prefixes (default: all)")
    ap.add_argument("--ci", action="store_true", help="short searches (SAGEDU_CI=1)")
    ap.add_argument("--moves", type=int, default=10, help="key presses each way per slider")
    ap.add_argument("--screens", type=Path, help="save screenshots here")
    args = ap.parse_args(argv)
    from playwright.sync_api import sync_playwright

    names = sorted(p.name for p in (ROOT / "notebooks").glob("*.ipynb"))
    if args.notebooks:
        names = [n for n in names if any(n.startswith(a) for a in args.notebooks)]
    env = dict(os.environ)
    env.pop("SAGEDU_CI", None)
    env.pop("CI", None)
    if args.ci:
        env["SAGEDU_CI"] = "1"
    if args.screens:
        args.screens.mkdir(parents=True, exist_ok=True)
    rows = []
    with voila_server(env=env) as url, sync_playwright() as pw:
        browser = launch(pw)
        for name in names:
            t0 = time.monotonic()
            r = bench_notebook(browser, url, name, args.moves, args.screens)
            r["load_avg"] = os.getloadavg()[0]
            rows.append(r)
            print(f"{name}: done in {time.monotonic() - t0:.0f} s", file=sys.stderr)
        browser.close()
    print(f"\n{'notebook':<32} {'load (s)':>8} {'moves':>5} {'median':>7} {'p95':>6} "
          f"{'done med':>8} {'done p95':>8} {'fold med':>8} {'fold p95':>8} {'loadavg':>7}"
          "  problems")

    def stats(values):
        return (f"{statistics.median(values):.0f}", f"{p95(values):.0f}") if values else ("-",
                                                                                         "-")

    for r in rows:
        (med, hi), (dm, dp), (fm, fp) = stats(r["lat"]), stats(r["done"]), stats(r["near_fold"])
        print(f"{r['name']:<32} {r['load']:8.1f} {len(r['lat']):5d} {med:>7} {hi:>6} {dm:>8} "
              f"{dp:>8} {fm:>8} {fp:>8} {r['load_avg']:7.1f}  {len(r['problems'])}")
    print("(latencies in ms: keypress to the next frame after the outputs changed; 'done': to "
          "the result, for an app that first says it is computing)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
