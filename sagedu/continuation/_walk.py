"""Where every warm-started path starts and how it moves: the checked parameter, the polished
start in the augmented system, and the step-halving walk (paper section III.A.2).

The certified following of :func:`sagedu.continuation.follow_certified`, the Krawczyk tubes,
pseudo-arclength and the FK homotopy of the searches all start with :func:`branch_start` or
move with :func:`walk`; only what one step is differs.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from sagedu._docstrings import shared_docs
from sagedu.errors import ConvergenceError, InvalidInputError
from sagedu.solvers._newton import newton
from sagedu.systems._parameters import parameter_name
from sagedu.systems._system import System

__all__ = ["check_parameter", "branch_start", "Walk", "walk"]


def check_parameter(system: System, param: str | tuple[str, int]) -> str:
    """The canonical name of ``param``, refused if it is not a fixed value of the system."""
    name = parameter_name(param)
    try:
        system.parameter_value(name)
    except InvalidInputError:
        raise
    if system.layout.pose_unknowns and name in system.layout.pose_unknowns:
        raise InvalidInputError(f"{name} is an unknown of the system, not a parameter")
    return name


@shared_docs
def branch_start(system: System, u0: ArrayLike, param: str | tuple[str, int], direction: int
                 ) -> tuple[str, System, int, np.ndarray, np.ndarray]:
    """Where every branch following starts: the checked parameter, the augmented system
    ``system.free(param)``, the parameter's index in it and the start polished by Newton.

    Parameters
    ----------
    system : System
        The square system, the parameter fixed.
    u0 : array
        A solution of ``system`` (or close to one).
    param : str or (str, int)
        The parameter to free (:func:`check_parameter`).
    direction : int
        +1 or -1.

    Returns
    -------
    name : str
    aug : System
    kp : int
        ``aug.index(name)``.
    y : ndarray (aug.n_unknowns,)
        The start in ``aug``'s unknowns, float64.
    u : ndarray (system.n_unknowns,)
        The same start in ``system``'s unknowns, as Newton returned it.

    Raises
    ------
    {raises_start}

    Examples
    --------
    >>> from sagedu.paper import marionet_ik
    >>> robot, ik, u = marionet_ik()
    >>> name, aug, kp, y, u = branch_start(ik, u, "x", 1)
    >>> name, aug.names[kp], float(y[kp])
    ('x', 'x_g', 1.196)
    """
    name = check_parameter(system, param)
    if direction not in (1, -1):
        raise InvalidInputError("direction must be +1 or -1")
    res = newton(system, u0)
    if not res.converged:
        raise ConvergenceError(f"the start is not a solution: {res.message}")
    aug = system.free(name)
    q, L0, Fx, Fz, alpha = system.unpack(np.asarray(res.u, dtype=float))
    y = aug.pack(q=q, L0=L0, Fx=Fx, Fz=Fz, alpha=alpha).astype(float)
    return name, aug, aug.index(name), y, res.u


# ------------------------------------------------------------------ step-halving walk


@dataclass
class Walk:
    """Where :func:`walk` stopped.

    Attributes
    ----------
    t : float or mpmath number
        The parameter value reached (of the last accepted step).
    u : object
        The solution there (what the last accepted ``advance`` returned).
    h : float
        The step that would have been tried next.
    accepted, tries : int
        Accepted steps, and calls of ``advance``.
    stopped : str
        ``"reached"`` (``t == t_end``), ``"step below h_min"``, ``"max_tries"`` or
        ``"max_steps"``.

    Examples
    --------
    >>> w = walk(lambda t, t_new, u: (u, 1.0), None, 0.0, 1.0, 0.5, h_min=0.1)
    >>> w.reached, w.t, w.accepted
    (True, 1.0, 2)
    >>> walk(lambda t, t_new, u: None, None, 0.0, 1.0, 0.5, h_min=0.1).reached
    False
    """

    t: object
    u: object
    h: float
    accepted: int
    tries: int
    stopped: str

    @property
    def reached(self) -> bool:
        """Whether the walk got to ``t_end``."""
        return self.stopped == "reached"


def walk(advance: Callable[[Any, Any, Any], tuple[Any, float] | None], u: Any, t: Any, t_end: Any,
         h: float, *, h_min: float, h_max: float = math.inf, max_tries: int | None = None,
         max_steps: int | None = None) -> Walk:
    """Move a solution from ``t`` towards ``t_end`` in steps that halve on failure.

    The paper's increment rule (section III.A.2): try a step; if it fails, halve it, down to
    ``h_min``; after a success, let ``advance`` say by how much the next step may grow (at
    most ``h_max``). Every warm-started path of sagedu is this walk: the certified branch
    following of :func:`follow_certified`, the FK homotopy of the searches and the widgets'
    moves; only ``advance``, what a step is, differs.

    Parameters
    ----------
    advance : callable
        ``advance(t, t_new, u)`` returns ``None`` if the step from ``t`` to ``t_new`` fails,
        else ``(u_new, grow)``: the solution at ``t_new`` and the factor for the next step.
    u : object
        The solution at ``t``.
    t, t_end : float or mpmath number
        Start and end of the walk; ``t_end`` may be infinite (then the walk ends only by
        ``h_min``, ``max_tries`` or ``max_steps``). The last step is clipped to ``t_end``.
    h, h_min, h_max : float
        First, smallest and largest step (positive).
    max_tries, max_steps : int, optional
        Stop after that many calls of ``advance``, or accepted steps.

    Returns
    -------
    Walk
        Where it stopped and why.

    Examples
    --------
    Halving until a step of at most 0.3 is accepted, then doubling:

    >>> def advance(t, t_new, u):
    ...     return (u + 1, 2.0) if t_new - t <= 0.3 else None
    >>> w = walk(advance, 0, 0.0, 1.0, 1.0, h_min=1e-3)
    >>> w.stopped, w.accepted, w.tries
    ('reached', 4, 8)
    """
    sign = 1 if t_end >= t else -1
    accepted = tries = 0
    while True:
        if (t_end - t) * sign <= 0:
            return Walk(t, u, h, accepted, tries, "reached")
        if max_steps is not None and accepted >= max_steps:
            return Walk(t, u, h, accepted, tries, "max_steps")
        if max_tries is not None and tries >= max_tries:
            return Walk(t, u, h, accepted, tries, "max_tries")
        t_new = t + sign * h
        if (t_new - t_end) * sign > 0:
            t_new = t_end
        tries += 1
        out = advance(t, t_new, u)
        if out is None:
            h /= 2
            if h < h_min:
                return Walk(t, u, h, accepted, tries, "step below h_min")
        else:
            u, grow = out
            t = t_new
            accepted += 1
            h = min(h_max, h * grow)
