"""Progress reports on stderr for the long commands of the CLI.

A :class:`Progress` holds one status line that the computation updates (``set``) whenever it
knows more (rows done, starts tried, solutions found); a background thread prints it:

* on a terminal, one line redrawn in place, a few times a second;
* otherwise (a log file, a pipe, a CI job), one line every ``interval`` seconds, so that a
  long run shows that it is alive and how far it got without filling the log.

Nothing is printed during the first ``delay`` seconds, so that short commands stay silent.
The thread only reads the status string: the computation never waits for it.

Two environment variables set the defaults (an explicit argument wins): ``SAGEDU_PROGRESS_DELAY``
(seconds, default 2) and ``SAGEDU_PROGRESS_INTERVAL`` (seconds between lines when not on a
terminal, default 5). A test that waits for a status line sets them to 0 and a fraction of a
second, so that it sees the line however fast the machine and however warm its caches.
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from typing import TextIO

__all__ = ["Progress", "env_seconds"]


def env_seconds(name: str, default: float) -> float:
    """The number of seconds in the environment variable ``name`` (finite, >= 0), else
    ``default`` (also when it is not a number: progress lines never stop a command).

    >>> env_seconds("SAGEDU_NO_SUCH_VARIABLE", 2.0)
    2.0
    """
    try:
        v = float(os.environ.get(name, ""))
    except ValueError:
        return default
    return v if math.isfinite(v) and v >= 0 else default


class Progress:
    """A status line on ``stream`` (default ``sys.stderr``), printed by a daemon thread.

    Parameters
    ----------
    desc : str
        What runs (the command), printed before the status.
    enabled : bool
        ``False`` (``--quiet``) prints nothing at all.
    delay : float, optional
        Seconds before the first print (default ``$SAGEDU_PROGRESS_DELAY``, else 2).
    interval : float, optional
        Seconds between lines when ``stream`` is not a terminal (default
        ``$SAGEDU_PROGRESS_INTERVAL``, else 5); on a terminal the line is redrawn every 0.25 s.
    """

    def __init__(self, desc: str, enabled: bool = True, stream: TextIO | None = None,
                 delay: float | None = None, interval: float | None = None) -> None:
        self.desc = desc
        self.enabled = enabled
        self.stream = sys.stderr if stream is None else stream
        try:
            self.tty = bool(self.stream.isatty())
        except (AttributeError, ValueError):
            self.tty = False
        self.delay = env_seconds("SAGEDU_PROGRESS_DELAY", 2.0) if delay is None else delay
        if interval is None:
            interval = 0.25 if self.tty else env_seconds("SAGEDU_PROGRESS_INTERVAL", 5.0)
        self.interval = interval
        self.status = "starting"
        self.t0 = time.perf_counter()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._drawn = 0  # width of the line drawn in place (terminal)
        self._thread: threading.Thread | None = None

    # ------------------------------------------------------------------ use
    def __enter__(self) -> Progress:
        if self.enabled:
            self._thread = threading.Thread(target=self._run, name="sagedu-progress",
                                            daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def set(self, status: str) -> None:
        """Replace the status (cheap: the thread prints it when due)."""
        self.status = status

    def note(self, line: str) -> None:
        """Print a line that stays (a completed stage), if past the initial delay."""
        if not self.enabled or time.perf_counter() - self.t0 < self.delay:
            return
        with self._lock:
            self._clear()
            self.stream.write(f"{self.desc}: {line}\n")
            self.stream.flush()

    def close(self) -> None:
        """Stop the thread and erase the line drawn in place."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        with self._lock:
            self._clear()

    # ------------------------------------------------------------------ thread
    def line(self) -> str:
        return f"{self.desc}: {self.status} [{time.perf_counter() - self.t0:.0f} s]"

    def _run(self) -> None:
        if self._stop.wait(self.delay):
            return
        while True:
            with self._lock:
                text = self.line()
                if self.tty:
                    pad = max(0, self._drawn - len(text))
                    self.stream.write("\r" + text + " " * pad)
                    self._drawn = len(text)
                else:
                    self.stream.write(text + "\n")
                self.stream.flush()
            if self._stop.wait(self.interval):
                return

    def _clear(self) -> None:
        if self.tty and self._drawn:
            self.stream.write("\r" + " " * self._drawn + "\r")
            self.stream.flush()
            self._drawn = 0
