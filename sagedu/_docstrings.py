"""Docstring paragraphs that many functions share, written once.

Many functions take the same arguments (a robot, a pose, the forces of its cables) and raise
for the same reasons. Their numpydoc entries are written here once; a docstring names one by a
line holding only ``{name}``, and :func:`shared_docs` puts the paragraph there, indented as the
placeholder is. What :func:`help` and the doctests see is the filled docstring.

Examples
--------
>>> @shared_docs
... def height(robot, pose):
...     '''The height of the platform.
...
...     Parameters
...     ----------
...     {robot}
...     {pose}
...     '''
>>> print(height.__doc__.splitlines()[4])
    robot : Robot
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import TypeVar

__all__ = ["PARAGRAPHS", "shared_docs"]

#: The shared paragraphs, by name, without indentation.
PARAGRAPHS: dict[str, str] = {
    "robot": "robot : Robot\n    Anchors, attachments, cable data and platform.",
    "pose": ("pose : Pose or sequence of 3 or 6 numbers\n"
             "    Position of C (m), then roll, pitch, yaw (rad; 0 if omitted)."),
    "L0_Fx_Fz": ("L0, Fx, Fz : sequences of n numbers\n"
                 "    Rest lengths (m) and forces of the platform on the cables (N)."),
    "robot_pose": ("robot : Robot\n    Anchors, attachments, cable data and platform.\n"
                   "pose : Pose or 6 coordinates\n    Position of C (m), roll, pitch, yaw (rad)."),
    "aug_param": ("aug : System\n    The augmented system, ``system.free(param)``.\n"
                  "param : str\n    The freed parameter."),
    "raises_Fx0": "IrvineSingularityError\n    Some ``Fx = 0``.",
    "raises_start": ("InvalidInputError\n"
                     "    ``param`` is not a parameter of the system, or ``direction`` is not +1"
                     " or -1.\nConvergenceError\n"
                     "    ``u0`` is not a solution (Newton from it does not converge)."),
    "figure_path_returns": ("path : str or Path, optional\n"
                            "    Where to save the figure (PNG, 120 dpi).\n\n"
                            "Returns\n-------\nmatplotlib.figure.Figure\n"
                            "    The figure (saved to ``path`` if given)."),
    "bk_u": "bk : Backend, optional\n    The arithmetic (default: the one of ``u``).",
    "raises_pose": "InvalidInputError\n    An invalid pose.",
    "raises_u": "InvalidInputError\n    ``u`` has the wrong length.",
    "system": "system : sagedu.systems.System\n    A square system.",
    "widget_display": "An :class:`ipywidgets.VBox`; display it (last expression of a cell).",
    "ik_tau_beta": ("robot, pose, L0\n    As in :func:`sagedu.model.ik_residual`.\n"
                    "tau, beta : sequences of n numbers\n"
                    "    Tension at B (N, > 0) and angle of the force above the horizontal (rad),"
                    " paper\n    section II."),
}

_PLACEHOLDER = re.compile(r"^([ \t]*)\{(\w+)\}[ \t]*$", re.MULTILINE)

F = TypeVar("F", bound=Callable)


def shared_docs(obj: F) -> F:
    """Fill the ``{name}`` lines of ``obj``'s docstring with :data:`PARAGRAPHS`.

    Parameters
    ----------
    obj : function or class
        Its ``__doc__`` is rewritten in place.

    Returns
    -------
    The same object (a decorator).

    Raises
    ------
    KeyError
        A placeholder names no paragraph: a typo in sagedu's own docstrings, caught at import.

    Examples
    --------
    See the module docstring.
    """
    doc = obj.__doc__
    if doc:
        def fill(m: re.Match) -> str:
            indent = m.group(1)
            return "\n".join(indent + line if line else line
                             for line in PARAGRAPHS[m.group(2)].splitlines())

        obj.__doc__ = _PLACEHOLDER.sub(fill, doc)
    return obj
