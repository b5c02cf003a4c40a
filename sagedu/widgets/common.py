"""What the notebook apps share: rendering a figure, an HTML table, a warm-started move."""

from __future__ import annotations

import html
import io
from typing import Any

from ..continuation import walk
from ..errors import SageduError
from ..newton import newton

__all__ = ["png", "html_table", "newton_walk", "NEWTON_RUNS"]

#: Newton runs allowed per solution and move (keeps a slider callback well under a second).
NEWTON_RUNS = 40


def png(figure, dpi: int) -> bytes:
    """The figure as PNG bytes, cropped to its content.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
    dpi : int

    Returns
    -------
    bytes

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> png(Figure(figsize=(1, 1)), 10)[:4]
    b'\\x89PNG'
    """
    buf = io.BytesIO()
    figure.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return buf.getvalue()


def html_table(rows) -> str:
    """A two-column HTML table of ``(label, value)`` text pairs, escaped.

    Parameters
    ----------
    rows : iterable of (str, str)
        Labels and values (plain text: ``<``, ``&`` ... are escaped).

    Returns
    -------
    str
        The HTML.

    Examples
    --------
    >>> html_table([("rank J", "6 of 6")])[:6]
    '<table'
    >>> "&lt;b&gt;" in html_table([("x", "<b>")])
    True
    """
    body = "".join(f"<tr><td style='padding-right:1em'>{html.escape(k)}</td>"
                   f"<td>{html.escape(v)}</td></tr>" for k, v in rows)
    return f"<table style='font-family:monospace;font-size:90%'>{body}</table>"


def newton_walk(system_at, u, max_halvings: int, max_iter: int = 60):
    """Warm-started Newton from ``u``, a solution of ``system_at(0)``, to ``system_at(1)``.

    The whole move is tried first; after a failure the next piece is halved (at most
    ``max_halvings`` times, as the paper does with its increment), after a success doubled
    again, for at most :data:`NEWTON_RUNS` Newton runs: :func:`sagedu.continuation.walk` with
    Newton as the step.

    Parameters
    ----------
    system_at : callable
        ``system_at(f)`` is the system a fraction ``f`` in [0, 1] of the way.
    u : ndarray
        A solution of ``system_at(0)``.
    max_halvings : int
    max_iter : int
        Newton iterations per run.

    Returns
    -------
    result : NewtonResult or None
        The converged result at ``system_at(1)``, or None if the move failed.
    iterations : int
        Newton iterations of every run.
    message : str
        The last Newton message (why it failed, if it did).

    Examples
    --------
    The FK of the symmetric robot (section III.A.1) carried to cable 1 lengthened by 5 cm:

    >>> import numpy as np
    >>> from sagedu import robots
    >>> from sagedu.paper import symmetric_solution
    >>> from sagedu.systems import fk_system, ik_system
    >>> robot = robots.symmetric_six()
    >>> pose, L0, Fx, Fz = symmetric_solution(robot)
    >>> fk = fk_system(robot, L0)
    >>> u = fk.pack(q=pose.coordinates, Fx=Fx, Fz=Fz, alpha=ik_system(robot, pose).alpha)
    >>> target = fk.with_values(L0_1=L0[0] + 0.05)
    >>> res, iterations, message = newton_walk(
    ...     lambda f: target if f == 1.0 else fk.with_values(L0_1=L0[0] + 0.05 * f), u, 4)
    >>> res.converged, bool(np.abs(target.residual(res.u)).max() < 1e-9)
    (True, True)
    """
    log: dict[str, Any] = {"iterations": 0, "message": "", "result": None}

    def advance(f, f_new, u):
        """One Newton run from the solution at f to the system at f_new."""
        try:
            res = newton(system_at(f_new), u, max_iter=max_iter)
        except SageduError as exc:
            log["message"] = str(exc)
            return None
        log["iterations"] += res.iterations
        log["message"] = res.message
        if not res.converged:
            return None
        log["result"] = res
        return res.u, 2.0

    done = walk(advance, u, 0.0, 1.0, 1.0, h_min=0.5 ** max_halvings, h_max=1.0,
                max_tries=NEWTON_RUNS)
    if done.reached:
        return log["result"], log["iterations"], log["message"]
    if done.stopped == "max_tries":
        return None, log["iterations"], f"{NEWTON_RUNS} Newton runs did not reach the end"
    return None, log["iterations"], log["message"]
