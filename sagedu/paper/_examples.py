"""Ready-made solved states of the paper's robots, for first steps and for the docstrings.

Every example in sagedu's docstrings starts from one of two states of the paper, so that the
reader sees the function at work, not the setup:

* section III.A.1, the symmetric 6-cable robot at ``(0, 0, 2)``, ``R = I``, with its
  equal-tension IK solution (:func:`sagedu.paper.symmetric_solution`); the same state solves the
  FK at its rest lengths. :func:`symmetric_state`, :func:`symmetric_ik`, :func:`symmetric_fk`.
* section III.A.2, MARIONET-CRANE at ``(1.196, 11.83, 2)`` (:data:`sagedu.paper.MARIONET_POSE`),
  with the IK solution reached from cables 1 % longer than their chords. :func:`marionet_ik`.

Each call builds its objects afresh (the arrays are the caller's to modify).
"""

from __future__ import annotations

import numpy as np

import sagedu.model.robots as robots
from sagedu.analyses._ik_search import reduced_ik
from sagedu.model._kinematics import cable_geometry
from sagedu.model._pose import Pose
from sagedu.model._robot import Robot
from sagedu.paper._paper import MARIONET_POSE, symmetric_solution
from sagedu.solvers._newton import newton
from sagedu.systems._constructors import fk_system, ik_system
from sagedu.systems._system import System

__all__ = ["symmetric_state", "symmetric_ik", "symmetric_fk", "marionet_ik"]


def symmetric_state() -> tuple[Robot, Pose, np.ndarray, np.ndarray, np.ndarray]:
    """The symmetric robot and its equal-tension IK solution at ``(0, 0, 2)`` (III.A.1).

    Returns
    -------
    robot : Robot
        :func:`sagedu.robots.symmetric_six`.
    pose : Pose
        ``(0, 0, 2)``, ``R = I``.
    L0, Fx, Fz : ndarray (6,)
        Rest lengths (m) and attachment forces (N) solving eq. 2 and 4.

    Examples
    --------
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> robot.n, bool(np.allclose(L0, L0[0])), bool(np.allclose(6 * Fz, -robot.weight))
    (6, True, True)
    """
    robot = robots.symmetric_six()
    return (robot, *symmetric_solution(robot))


def symmetric_ik() -> tuple[Robot, System, np.ndarray]:
    """The IK system of :func:`symmetric_state` and its solution vector ``(L0, Fx, Fz)``.

    Returns
    -------
    robot : Robot
    ik : System
        :func:`sagedu.systems.ik_system` at the symmetric pose.
    u : ndarray (18,)
        The equal-tension solution, packed in ``ik``'s order.

    Examples
    --------
    >>> robot, ik, u = symmetric_ik()
    >>> bool(np.abs(ik.residual(u) / ik.equation_scale).max() < 1e-10)
    True
    """
    robot, pose, L0, Fx, Fz = symmetric_state()
    ik = ik_system(robot, pose)
    return robot, ik, ik.pack(L0=L0, Fx=Fx, Fz=Fz)


def symmetric_fk() -> tuple[Robot, System, np.ndarray]:
    """The FK system at the rest lengths of :func:`symmetric_state`, and its solution there.

    Returns
    -------
    robot : Robot
    fk : System
        :func:`sagedu.systems.fk_system` at the symmetric state's ``L0``.
    u : ndarray (24,)
        The symmetric pose with its forces and cable-plane angles, packed in ``fk``'s order.

    Examples
    --------
    >>> robot, fk, u = symmetric_fk()
    >>> fk.state(u)["pose"].tolist()
    [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]
    """
    robot, pose, L0, Fx, Fz = symmetric_state()
    fk = fk_system(robot, L0)
    return robot, fk, fk.pack(q=pose.coordinates, Fx=Fx, Fz=Fz,
                              alpha=ik_system(robot, pose).alpha)


def marionet_ik() -> tuple[Robot, System, np.ndarray]:
    """MARIONET-CRANE's IK at the pose of section III.A.2 and one of its solutions.

    The solution is the one Newton reaches from cables 1 % longer than their chords (with the
    catenary of each cable at that length as the start, :func:`sagedu.analyses.reduced_ik`).

    Returns
    -------
    robot : Robot
        :func:`sagedu.robots.marionet_crane`.
    ik : System
        :func:`sagedu.systems.ik_system` at :data:`sagedu.paper.MARIONET_POSE`.
    u : ndarray (18,)
        The solution, packed in ``ik``'s order.

    Raises
    ------
    ConvergenceError
        Never for the preset; raised by :func:`sagedu.solvers.newton` if the robot file changed
        so that the start no longer converges.

    Examples
    --------
    >>> robot, ik, u = marionet_ik()
    >>> bool(np.abs(ik.residual(u) / ik.equation_scale).max() < 1e-10)
    True
    """
    robot = robots.marionet_crane()
    ik = ik_system(robot, MARIONET_POSE)
    d, _ = cable_geometry(robot, ik.q)
    result = newton(ik, reduced_ik(ik, 1.01 * np.linalg.norm(d, axis=1)))
    return robot, ik, result.solution
