"""Where the parts of a robot are at a state: cable curves, platform outline, cable tangents.

* :func:`robot_geometry` -- the anchors ``A_i``, the attachments ``B_i`` at the pose, the
  platform polygon and the sagging shape of every cable (eq. 2 and 3), for drawing
  (:func:`sagedu.plots.plot_robot`) or for checking that a state closes;
* :func:`tangent_lines` -- the tangents of the cables at ``B_i``: the legs of the paper's
  *parallel equivalent robot*, whose Plucker vectors are the columns of ``J`` (eq. 5), and
  how they pass a vertical line (they all meet it at the symmetric pose of section III.A.1).

Plain numerics (no matplotlib).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sagedu._docstrings import shared_docs
from sagedu.model._cable import cable_shape
from sagedu.model._kinematics import cable_geometry, wrench_matrix
from sagedu.model._robot import Robot

__all__ = ["RobotGeometry", "robot_geometry", "attachment_order", "TangentLines",
           "tangent_lines"]


@dataclass(frozen=True)
class RobotGeometry:
    """Where the parts of a robot are in a given state (world frame, m).

    Attributes
    ----------
    anchors : ndarray (n, 3)
        The winch exits ``A_i``.
    attachments : ndarray (n, 3)
        The attachment points ``B_i`` at the state's pose, ``C + R (b_i - c)``.
    platform : ndarray (m, 3)
        A closed polygon through the attachments (its first point repeated at the end).
    cables : list of ndarray (num, 3)
        The sagging shape of each cable, from ``A_i`` to its lower end.
    ends : ndarray (n, 3)
        The lower ends of the drawn cables. For a solution of eq. 2 they are the attachments;
        :attr:`end_gap` measures how far they are from them otherwise.

    Examples
    --------
    At an IK solution (the symmetric robot's, section III.A.1) every cable ends at its
    attachment:

    >>> from sagedu.paper import symmetric_state
    >>> from sagedu import cable_angles
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> state = {"pose": pose.coordinates, "L0": L0, "Fx": Fx, "Fz": Fz,
    ...          "alpha": cable_angles(robot, pose)}
    >>> geometry = robot_geometry(robot, state, num=11)
    >>> len(geometry.cables), geometry.cables[0].shape, geometry.platform.shape
    (6, (11, 3), (7, 3))
    >>> bool(geometry.end_gap < 1e-12)
    True
    """

    anchors: np.ndarray
    attachments: np.ndarray
    platform: np.ndarray
    cables: list
    ends: np.ndarray

    @property
    def end_gap(self) -> float:
        """Largest distance between a cable's drawn end and its attachment point, m."""
        return float(np.max(np.linalg.norm(self.ends - self.attachments, axis=1)))

    def points(self) -> np.ndarray:
        """Every drawn point, ``(k, 3)`` (to fit a view).

        Returns
        -------
        numpy.ndarray
            The anchors, the attachments, then the points of every cable.

        Examples
        --------
        >>> from sagedu import robots
        >>> robot = robots.symmetric_six()
        >>> state = {"pose": [0, 0, 2, 0, 0, 0], "L0": [7.0] * 6, "Fx": [100.0] * 6,
        ...          "Fz": [-160.0] * 6, "alpha": np.linspace(0, 2 * np.pi, 6, endpoint=False)}
        >>> robot_geometry(robot, state, num=5).points().shape
        (42, 3)
        """
        return np.concatenate([self.anchors, self.attachments, *self.cables])


@shared_docs
def attachment_order(robot: Robot) -> np.ndarray:
    """Attachments ordered by their angle about the platform's z axis through their centroid
    (platform frame): a polygon around a roughly planar platform.

    Parameters
    ----------
    {robot}

    Returns
    -------
    numpy.ndarray
        A permutation of ``range(robot.n)``, by increasing angle in ``(-pi, pi]``.

    Examples
    --------
    >>> from sagedu import robots
    >>> attachment_order(robots.symmetric_six()).tolist()
    [4, 5, 0, 1, 2, 3]
    """
    b = np.asarray(robot.B, dtype=float)
    c = b.mean(axis=0)
    return np.argsort(np.arctan2(b[:, 1] - c[1], b[:, 0] - c[0]), kind="stable")


@shared_docs
def robot_geometry(robot: Robot, state: dict, num: int = 41,
                   platform_order: Sequence[int] | np.ndarray | None = None) -> RobotGeometry:
    """The points :func:`plot_robot` draws for a state (plain numerics, no matplotlib).

    Each cable is :func:`sagedu.cable_shape` in its vertical plane, mapped to the world frame
    with its angle ``alpha_i`` (eq. 3): a point ``(x, z)`` of the plane of cable i is
    ``A_i + x (cos alpha_i, sin alpha_i, 0) + z (0, 0, 1)``.

    Parameters
    ----------
    {robot}
    state : dict
        ``pose`` (6 coordinates), ``L0``, ``Fx``, ``Fz``, ``alpha`` (arrays of n), as given by
        :attr:`sagedu.Solution.state` or :meth:`sagedu.System.state`.
    num : int
        Points along each cable.
    platform_order : sequence of int, optional
        Order of the attachments along the platform polygon; default: by angle about their
        centroid (:func:`attachment_order`).

    Returns
    -------
    RobotGeometry

    Raises
    ------
    sagedu.InvalidInputError
        If a cable cannot be evaluated (``Fx < 0`` or ``L0 <= 0``).

    Examples
    --------
    A state that is not a solution is drawn too; its cables miss their attachments:

    >>> from sagedu import robots
    >>> robot = robots.symmetric_six()
    >>> state = {"pose": [0, 0, 2, 0, 0, 0], "L0": [7.0] * 6, "Fx": [100.0] * 6,
    ...          "Fz": [-160.0] * 6, "alpha": np.linspace(0, 2 * np.pi, 6, endpoint=False)}
    >>> bool(robot_geometry(robot, state).end_gap > 0.1)
    True
    """
    pose = np.asarray(state["pose"], dtype=float)
    d, _ = cable_geometry(robot, pose)
    A = np.asarray(robot.A, dtype=float)
    B = A + np.asarray(d, dtype=float)
    L0, Fx, Fz, alpha = (np.asarray(state[k], dtype=float) for k in ("L0", "Fx", "Fz", "alpha"))
    # every cable in one evaluation (rows: cables, columns: points along them)
    _, xs, zs = cable_shape(Fx, Fz, L0, np.asarray(robot.EA, dtype=float),
                            np.asarray(robot.mu, dtype=float), robot.g, num=num)
    xs, zs = np.asarray(xs, dtype=float), np.asarray(zs, dtype=float)
    pts = np.empty((robot.n, xs.shape[1], 3))
    pts[..., 0] = A[:, None, 0] + xs * np.cos(alpha)[:, None]
    pts[..., 1] = A[:, None, 1] + xs * np.sin(alpha)[:, None]
    pts[..., 2] = A[:, None, 2] + zs
    cables = list(pts)
    order = (attachment_order(robot) if platform_order is None
             else np.asarray(platform_order, int))
    poly = B[np.concatenate([order, order[:1]])]
    ends = np.array([c[-1] for c in cables])
    return RobotGeometry(A, B, poly, cables, ends)


@dataclass(frozen=True)
class TangentLines:
    """The cable tangents at the attachments: the legs of the parallel equivalent robot.

    Attributes
    ----------
    B : ndarray (n, 3)
        The attachment points, world frame, m.
    n : ndarray (n, 3)
        Unit tangents at ``B_i`` (the first three rows of the columns of ``J``, eq. 5).
    axis_xy : ndarray (2,)
        The vertical line they are compared with (default through the centre of mass).
    closest : ndarray (n, 3)
        For each tangent line, its point closest to that vertical line.
    distance : ndarray (n,)
        Distance from each tangent line to the vertical line, m (0: they meet).

    Examples
    --------
    See :func:`tangent_lines`.
    """

    B: np.ndarray
    n: np.ndarray
    axis_xy: np.ndarray
    closest: np.ndarray
    distance: np.ndarray


@shared_docs
def tangent_lines(robot: Robot, state: dict,
                  axis_xy: Sequence[float] | np.ndarray | None = None) -> TangentLines:
    """The tangent lines of the cables at ``B_i`` and how they pass a vertical line.

    The tangent of cable i at ``B_i`` is the line through ``B_i`` along ``n_i``, the force
    direction of the parallel equivalent robot (:func:`sagedu.wrench_matrix`). For each, the
    point closest to the vertical line through ``axis_xy`` (default: below the centre of
    mass) solves a 2 x 2 least-squares problem; the distance is 0 when they meet.

    Parameters
    ----------
    {robot}
    state : dict
        ``pose``, ``Fx``, ``Fz`` (as for :func:`robot_geometry`).
    axis_xy : sequence of 2 floats, optional
        Horizontal position of the vertical line, m.

    Returns
    -------
    TangentLines

    Examples
    --------
    At the symmetric robot's symmetric pose the six tangents meet on the vertical axis, at
    one height (section III.A.1: ``J`` has rank 3 there):

    >>> from sagedu.paper import symmetric_state
    >>> from sagedu import cable_angles
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> state = {"pose": pose.coordinates, "L0": L0, "Fx": Fx, "Fz": Fz,
    ...          "alpha": cable_angles(robot, pose)}
    >>> lines = tangent_lines(robot, state)
    >>> bool(lines.distance.max() < 1e-12), bool(np.ptp(lines.closest[:, 2]) < 1e-12)
    (True, True)
    >>> bool(np.allclose(np.linalg.norm(lines.n, axis=1), 1.0))
    True
    """
    pose = np.asarray(state["pose"], dtype=float)
    d, _ = cable_geometry(robot, pose)
    B = np.asarray(robot.A, dtype=float) + np.asarray(d, dtype=float)
    n = np.asarray(wrench_matrix(robot, pose, state["Fx"], state["Fz"]), dtype=float)[:3].T
    xy = pose[:2] if axis_xy is None else np.asarray(axis_xy, dtype=float)
    closest, dist = np.empty_like(B), np.empty(len(B))
    up = np.array([0.0, 0.0, 1.0])
    for i in range(len(B)):
        # B + t n  versus  (xy, 0) + s up: minimise |B + t n - (xy, 0) - s up|
        M = np.stack([n[i], -up], axis=1)
        rhs = np.array([xy[0], xy[1], 0.0]) - B[i]
        (t, s), *_ = np.linalg.lstsq(M, rhs, rcond=None)
        p = B[i] + t * n[i]
        closest[i] = p
        dist[i] = float(np.linalg.norm(p - np.array([xy[0], xy[1], s])))
    return TangentLines(B, n, np.asarray(xy, dtype=float), closest, dist)

