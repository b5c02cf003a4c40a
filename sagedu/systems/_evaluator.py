"""The evaluator of a system, bound once: what evaluating the kinematic equations (paper eq. 2-4)
and their Jacobian (eq. 6-7) needs that does not depend on the fixed values or on the state.

An :class:`Evaluator` is made when a :class:`~sagedu.systems.System` is built, for its robot,
layout and kind; it holds the shape (counts, names, where each unknown block sits in ``u``),
the natural scales of the equations, the unknowns that must stay positive, and the layout's
part of the compiled path (kernels chosen and compiled for this layout, the robot's data as
flat arrays; :mod:`sagedu.compiled`). :meth:`System.with_values <sagedu.systems.System.with_values>`
(moving a parameter) and every evaluation at a new state reuse it; only
:meth:`~sagedu.systems.System.free` (another layout) makes another one. The robot's numbers at
each backend and precision are bound once by the robot itself (:meth:`sagedu.model.Robot.numbers`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

import sagedu.compiled._jit as jit
from sagedu.model._layout import Layout
from sagedu.model._robot import Robot

__all__ = ["Evaluator", "evaluator_for"]


class Evaluator:
    """The state-independent part of a system's evaluation (see the module docstring).

    Parameters
    ----------
    robot : Robot
    layout : Layout
    kind : str
        ``"IK"`` or ``"FK"``.

    Attributes
    ----------
    n_unknowns, n_equations : int
    slices : dict of str to slice
        Where each unknown block (``"L0"``, ``"Fx"`` ...) sits in ``u``.
    positive : ndarray of int
        Indices of the unknowns that must stay > 0 (every ``L0`` and ``Fx``), read-only.
    equation_scale : ndarray
        m for the geometric rows, the platform weight for the static ones, read-only.

    Examples
    --------
    >>> from sagedu import robots
    >>> from sagedu.model import FK_LAYOUT
    >>> ev = Evaluator(robots.marionet_crane(), FK_LAYOUT, "FK")
    >>> ev.n_unknowns, ev.n_equations, ev.slices["Fx"], ev.matches(ev.robot, FK_LAYOUT, "FK")
    (24, 24, slice(6, 12, None), True)
    """

    def __init__(self, robot: Robot, layout: Layout, kind: str) -> None:
        n = robot.n
        self.robot = robot
        self.layout = layout
        self.kind = kind
        self.n_unknowns = layout.n_unknowns(n)
        self.n_equations = layout.n_equations(n)
        k = len(layout.pose_unknowns)
        self.slices = {b: slice(k + j * n, k + (j + 1) * n) for j, b in enumerate(layout.blocks)}
        names = layout.unknown_names(n)
        self.positive = np.array([i for i, s in enumerate(names) if s.startswith(("L0_", "Fx_"))],
                                 int)
        self.positive.setflags(write=False)
        self.equation_scale = layout.equation_scale(robot.weight, n)
        self.equation_scale.setflags(write=False)
        self._compiled: Any = None

    def matches(self, robot: Robot, layout: Layout, kind: str) -> bool:
        """Whether this evaluator is the one of a system of ``robot``, ``layout`` and ``kind``.

        Parameters
        ----------
        robot : Robot
        layout : Layout
        kind : str

        Returns
        -------
        bool
        """
        return robot is self.robot and kind == self.kind and layout == self.layout

    def compiled_layout(self) -> Any:
        """The layout's part of the compiled evaluation (:func:`sagedu.compiled` kernels and the
        robot's data as flat arrays), made on first use and kept.

        Returns
        -------
        object
            What :func:`sagedu.compiled.bind_plan` completes with a system's fixed values.
        """
        if self._compiled is None:
            self._compiled = jit.layout_plan(self.robot, self.layout, self.kind,
                                             self.equation_scale, self.positive,
                                             self.n_equations, self.n_unknowns)
        return self._compiled

    def __getstate__(self) -> dict:
        # the compiled part holds a module: a pickled evaluator compiles it again when used
        return {**self.__dict__, "_compiled": None}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        for a in (self.positive, self.equation_scale):
            a.setflags(write=False)


_EVALUATORS: dict[tuple[int, Layout, str], Evaluator] = {}


def evaluator_for(robot: Robot, layout: Layout, kind: str) -> Evaluator:
    """The one evaluator of ``(robot, layout, kind)`` in this process (systems built at other
    poses or lengths of one robot share it, kernels and all).

    Parameters
    ----------
    robot : Robot
    layout : Layout
    kind : str

    Returns
    -------
    Evaluator

    Examples
    --------
    >>> from sagedu import robots
    >>> from sagedu.model import IK_LAYOUT
    >>> robot = robots.marionet_crane()
    >>> evaluator_for(robot, IK_LAYOUT, "IK") is evaluator_for(robot, IK_LAYOUT, "IK")
    True
    """
    key = (id(robot), layout, kind)
    hit = _EVALUATORS.get(key)
    if hit is not None and hit.robot is robot:
        return hit
    if len(_EVALUATORS) > 256:
        _EVALUATORS.clear()
    hit = _EVALUATORS[key] = Evaluator(robot, layout, kind)
    return hit
