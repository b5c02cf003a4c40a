"""The notebooks as a Voilà application on this machine: ``sagedu app [NOTEBOOK]``.

Voilà runs each notebook in a fresh kernel and shows its outputs and widgets without the code
cells, which is what a student needs to slide. The server listens on 127.0.0.1 only: it runs
code, so it is never exposed to the network from here (a class deployment puts it behind a
proxy with authentication, see the README).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
import urllib.request
import webbrowser
from collections.abc import Sequence
from pathlib import Path

from sagedu.errors import InvalidInputError

__all__ = ["notebooks_dir", "find_notebook", "voila_command", "app_url", "run_app",
           "add_app_command"]

#: Every setting Voilà gets from sagedu: render each cell as it finishes (the page shows the
#: text and the first figures while the long cells still run), no kernel for a closed tab
#: left behind for long, and a page that waits 10 minutes for its notebook: Voilà 0.5 runs
#: the whole notebook inside one message of the page's websocket and reads no pong meanwhile,
#: so with the default timeout (90 s) a first run that computes for longer (notebooks 04 and
#: 06 without cached results) lost its page, which then never finished loading.
VOILA_SETTINGS = ("--VoilaConfiguration.progressive_rendering=True",
                  "--MappingKernelManager.cull_idle_timeout=900",
                  "--MappingKernelManager.cull_interval=60",
                  # (a dict given whole: an item given as key=value would be a string)
                  '--Voila.tornado_settings={"websocket_ping_timeout": 600}')


def notebooks_dir() -> Path:
    """The ``notebooks/`` folder of this checkout (the course), or the current folder.

    Raises
    ------
    InvalidInputError
        If neither holds a notebook.
    """
    here = Path(__file__).resolve().parents[2] / "notebooks"
    for d in (here, Path.cwd() / "notebooks", Path.cwd()):
        if d.is_dir() and any(d.glob("*.ipynb")):
            return d
    raise InvalidInputError("no notebooks found: run `sagedu app` from the sagedu checkout "
                            "or from a folder holding the notebooks")


def find_notebook(name: str, root: Path) -> Path:
    """The notebook ``name`` of ``root``: a file name, a path, or a number prefix (``"02"``).

    Raises
    ------
    InvalidInputError
        If no notebook, or more than one, matches.

    Examples
    --------
    >>> find_notebook("01", notebooks_dir()).name
    '01_irvine_cable.ipynb'
    """
    p = Path(name)
    if p.suffix == ".ipynb" and p.is_file():
        return p.resolve()
    hits = sorted(q for q in root.glob("*.ipynb")
                  if q.name == name or q.stem == name or q.name.startswith(name))
    if len(hits) != 1:
        have = ", ".join(q.stem for q in sorted(root.glob("*.ipynb")))
        what = "no notebook" if not hits else "more than one notebook"
        raise InvalidInputError(f"{what} matches {name!r} in {root} (have: {have})")
    return hits[0]


def voila_command(target: Path | str, *, port: int = 8866, python: str | None = None,
                  open_browser: bool = False, extra_args: Sequence[str] = ()) -> list[str]:
    """The command that serves ``target`` (a notebook or a folder of them) with Voilà.

    Parameters
    ----------
    target : path
        A notebook (Voilà shows it) or a folder (Voilà lists its notebooks).
    port : int
    python : str, optional
        The interpreter that runs Voilà (default: this one).
    open_browser : bool
    extra_args : sequence of str
        More Voilà options (they come last, so they override :data:`VOILA_SETTINGS`).

    Examples
    --------
    >>> cmd = voila_command("notebooks", port=9000, python="python3")
    >>> cmd[:3], "--Voila.ip=127.0.0.1" in cmd, "--port=9000" in cmd
    (['python3', '-m', 'voila'], True, True)
    """
    cmd = [python or sys.executable, "-m", "voila", str(target), "--Voila.ip=127.0.0.1",
           f"--port={port}", *VOILA_SETTINGS]
    if not open_browser:
        cmd.append("--no-browser")
    return cmd + list(extra_args)


def app_url(port: int, notebook: Path | None) -> str:
    """Where the app is: the notebook's page, or the list of notebooks."""
    base = f"http://127.0.0.1:{port}"
    return f"{base}/voila/render/{notebook.name}" if notebook else f"{base}/"


def run_app(notebook: str | None = None, *, port: int = 8866, browser: bool = True,
            extra_args: Sequence[str] = ()) -> int:
    """Serve the course (or one notebook of it) on 127.0.0.1 until Ctrl-C; return the status.

    The server is started on the folder of notebooks (so that every notebook links to the
    others) and the browser opened on ``notebook`` when one is named.
    """
    if not 0 < port < 65536:
        raise InvalidInputError(f"port {port} is not in 1..65535")
    if importlib_missing("voila"):
        raise InvalidInputError("Voilà is not installed: pip install 'sagedu[notebooks]'")
    root = notebooks_dir()
    nb = find_notebook(notebook, root) if notebook else None
    if nb is not None and nb.parent != root:
        root = nb.parent
    env = dict(os.environ)
    # the kernels import the sagedu of this checkout, even when it is not installed
    pkg_root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join([pkg_root, *filter(None, [env.get("PYTHONPATH")])])
    cmd = voila_command(root, port=port, extra_args=extra_args)
    url = app_url(port, nb)
    print(f"sagedu app: serving {root} at {url} (Ctrl-C stops it)", file=sys.stderr)
    proc = subprocess.Popen(cmd, env=env)
    try:
        if browser and _wait_for(url, proc):
            webbrowser.open(url)
        return proc.wait()
    except KeyboardInterrupt:
        proc.terminate()
        proc.wait(10)
        raise


def importlib_missing(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is None


def _wait_for(url: str, proc: subprocess.Popen, timeout_s: float = 60.0) -> bool:
    """True once the server answers (False if it exited or did not answer in time)."""
    deadline = time.monotonic() + timeout_s
    while proc.poll() is None and time.monotonic() < deadline:
        try:
            urllib.request.urlopen(url.split("/voila/")[0] + "/", timeout=2).close()
            return True
        except OSError:
            time.sleep(0.3)
    return False


def add_app_command(subparsers: argparse._SubParsersAction) -> None:
    """``sagedu app [NOTEBOOK] [--port N] [--no-browser]`` (registered by :mod:`sagedu.cli`)."""
    app = subparsers.add_parser(
        "app", help="open the notebooks as a Voilà app on this machine",
        description="Serve the notebooks with Voilà on 127.0.0.1 and open the browser on "
                    "NOTEBOOK (a name or a number such as 02) or on the list of notebooks.")
    app.add_argument("notebook", nargs="?", help="notebook to open (default: the list)")
    app.add_argument("--port", type=int, default=8866, help="port (default 8866)")
    app.add_argument("--no-browser", action="store_true", help="do not open a browser")
    app.add_argument("--voila", action="append", default=[], metavar="OPTION",
                     help="one more Voilà option, e.g. "
                          "--voila=--MappingKernelManager.cull_idle_timeout=600 (repeatable)")
    app.set_defaults(func=lambda a: run_app(a.notebook, port=a.port, browser=not a.no_browser,
                                            extra_args=a.voila))
