"""Driving the notebooks in a real browser: Voilà on 127.0.0.1 and Debian's Chromium.

Shared by the browser test (``tests/test_browser.py``) and the latency benchmark
(``benchmarks/bench_browser.py``). Needs Playwright (the Python package only: the browser is
the system's ``/usr/bin/chromium``, never a Playwright download) and Voilà.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

__all__ = ["CHROMIUM", "CHROMIUM_ARGS", "voila_server", "launch", "open_notebook", "controls",
           "output_snapshot", "press", "settle", "at_max", "at_min", "page_problems", "ROOT"]

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = os.environ.get("SAGEDU_CHROMIUM", "/usr/bin/chromium")
#: headless, no network beyond localhost, nothing that phones home
CHROMIUM_ARGS = ["--headless=new", "--no-sandbox", "--disable-gpu",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run", "--disable-quic"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def voila_server(notebook_dir: Path | None = None, env: dict | None = None,
                 extra_args: tuple[str, ...] = (), log: Path | None = None):
    """Voilà serving ``notebook_dir`` (default ``notebooks/``) on 127.0.0.1; yields its URL.

    The kernels inherit ``env`` (default: this process's environment with the repository on
    ``PYTHONPATH``, so that they import this checkout's sagedu).
    """
    from sagedu.presentation._app import voila_command

    port = _free_port()
    env = dict(os.environ if env is None else env)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    cmd = voila_command(notebook_dir or ROOT / "notebooks", port=port, python=sys.executable,
                        extra_args=("--show_tracebacks=True", *extra_args))
    out = open(log, "w") if log else subprocess.DEVNULL  # noqa: SIM115
    proc = subprocess.Popen(cmd, env=env, stdout=out, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                urllib.request.urlopen(url + "/", timeout=2).close()
                break
            except OSError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError(f"Voilà did not start ({' '.join(cmd)})") from None
                time.sleep(0.2)
        yield url
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
        if log:
            out.close()


def chromium_available() -> bool:
    return Path(CHROMIUM).exists() or shutil.which(CHROMIUM) is not None


def launch(playwright):
    """Headless Chromium: the system's binary, never a downloaded one."""
    return playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)


#: the page is ready when Voilà has run every cell: its loading spinner (whole-page mode) and
#: its skeleton of the cells still to come (progressive rendering) are gone
_READY = """() => document.querySelectorAll('.jp-Cell').length > 0
  && !document.querySelector('#loading, .voila-skeleton-container, .spinner-container')"""


def open_notebook(page, base_url: str, name: str, timeout_s: float = 300.0) -> float:
    """Open ``name`` in Voilà and wait until every cell has run; return the seconds it took."""
    t0 = time.monotonic()
    page.goto(f"{base_url}/voila/render/{name}", timeout=timeout_s * 1e3,
              wait_until="domcontentloaded")
    page.wait_for_function(_READY, timeout=timeout_s * 1e3, polling=100)
    return time.monotonic() - t0


def controls(page):
    """The slider handles of the page (ipywidgets 8 draws sliders with noUiSlider)."""
    return page.locator(".noUi-handle")


#: what a student sees change after a move: every figure and every HTML readout (not the
#: slider's own readout)
_SNAPSHOT = """() => [...document.querySelectorAll('.jupyter-widgets img, .widget-html-content')]
  .map(e => e.tagName === 'IMG' ? e.src.length + ':' + e.src.slice(-64) : e.innerHTML)
  .join('\\n')"""


def output_snapshot(page) -> str:
    return page.evaluate(_SNAPSHOT)


#: keydown time, then the time of the first frame painted after the outputs changed
_ARM = """() => {
  window.__sagedu = {down: null, changed: null};
  const outputs = document.querySelectorAll('.jupyter-widgets img, .widget-html-content');
  const obs = new MutationObserver(() => {
    if (window.__sagedu.down === null || window.__sagedu.changed !== null) return;
    window.__sagedu.changed = -1;
    requestAnimationFrame(() => { window.__sagedu.changed = performance.now(); });
    obs.disconnect();
  });
  outputs.forEach(o => obs.observe(o, {attributes: true, childList: true, subtree: true,
                                         characterData: true}));
  document.addEventListener('keydown', () => {
    if (window.__sagedu.down === null) window.__sagedu.down = performance.now();
  }, {capture: true, once: true});
}"""


def at_max(handle) -> bool:
    """Whether a slider's handle cannot move up by a whole step (so that only ArrowLeft moves
    it): at its maximum, or less than a step below a maximum that is off the step grid
    (notebook 06's L0^1 starts at the experiment's length, just below its maximum), where
    noUiSlider's ArrowRight does nothing.

    Read from the noUiSlider object ipywidgets attaches to the slider, not from the handle's
    ``aria-valuenow``/``aria-valuemax``: noUiSlider writes those with one decimal, so that any
    slider whose range is narrower than 0.1 (notebook 04's x_g, 1.196 to 1.1995 m) reads "at
    its maximum" everywhere.
    """
    return handle.evaluate(
        "h => { const s = h.closest('.noUi-target').noUiSlider;"
        " return Number(s.get()) + Number(s.options.step) > Number(s.options.range.max); }")


def at_min(handle) -> bool:
    """Whether a slider's handle cannot move down by a whole step (:func:`at_max`'s mirror)."""
    return handle.evaluate(
        "h => { const s = h.closest('.noUi-target').noUiSlider;"
        " return Number(s.get()) - Number(s.options.step) < Number(s.options.range.min); }")


def press(page, handle, key: str = "ArrowRight", timeout_s: float = 60.0) -> float:
    """Focus a slider handle, press ``key`` and wait for the outputs to change.

    Returns the latency in ms, measured in the page: from the keydown event to the first
    animation frame after a figure or readout changed. Raises ``TimeoutError`` if nothing
    changed within ``timeout_s``.
    """
    handle.focus()
    page.evaluate(_ARM)
    page.keyboard.press(key)
    try:
        page.wait_for_function("() => window.__sagedu.changed > 0", timeout=timeout_s * 1e3,
                               polling="raf")
    except Exception as exc:  # playwright's TimeoutError
        raise TimeoutError(f"no output changed within {timeout_s} s after {key}") from exc
    return page.evaluate("() => window.__sagedu.changed - window.__sagedu.down")


#: an app that computes for seconds shows a readout of this class meanwhile
#: (``sagedu.presentation.widgets._common.BUSY``)
_BUSY = ".sagedu-busy"


def settle(page, timeout_s: float = 120.0) -> float:
    """After :func:`press`: wait until no app says it is busy; the ms since the keydown.

    What :func:`press` returned for an app that answers at once; for one that first says it
    is computing (notebook 07 traces a cross-section), the time to its result (within a
    frame and a round trip to the page).
    """
    if not page.evaluate(f"() => !!document.querySelector('{_BUSY}')"):
        return page.evaluate("() => window.__sagedu.changed - window.__sagedu.down")
    page.wait_for_function(f"() => !document.querySelector('{_BUSY}')",
                           timeout=timeout_s * 1e3, polling="raf")
    return page.evaluate("() => performance.now() - window.__sagedu.down")


#: Python errors shown in the page: a traceback in any output (the notebooks print some
#: exception *messages* on purpose, never a traceback)
_PROBLEMS = """() => [...document.querySelectorAll('.jp-OutputArea-output, .jp-RenderedText')]
  .map(e => e.innerText).filter(t => /Traceback/.test(t))"""


def page_problems(page) -> list[str]:
    """Texts of the page that show a Python error (a traceback or an exception)."""
    return page.evaluate(_PROBLEMS)
