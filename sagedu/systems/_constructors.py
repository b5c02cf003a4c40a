"""The IK and FK systems of the paper, built from a robot and a pose or rest lengths.

* :func:`ik_system` -- the IK at a pose (paper section III): ``u = (L0, Fx, Fz)``.
  For ``n > 6`` cables the IK is underdetermined; ``fixed_lengths`` supplies the ``n - 6``
  extra conditions (chosen lengths). For ``n < 6``, ``free`` names ``6 - n`` pose coordinates
  that become unknowns (with the angles ``alpha`` and eq. 3).
* :func:`ik_system_underdetermined` -- the IK with every ``L0`` unknown, square or not.
* :func:`fk_system` -- the FK at given L0 (section IV): ``u = (X, Fx, Fz, alpha)``, 3n + 6.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from sagedu._docstrings import shared_docs
from sagedu.errors import InvalidInputError
from sagedu.model._kinematics import cable_angles, cable_geometry, pose_coordinates
from sagedu.model._layout import FK_LAYOUT, Layout
from sagedu.model._pose import Pose
from sagedu.model._robot import Robot, check_pose_below_anchors
from sagedu.numbers._backend import backend_of
from sagedu.numbers._types import Numbers, PoseLike
from sagedu.systems._system import System

__all__ = ["ik_system", "fk_system", "ik_system_underdetermined", "exact_coordinates"]


def exact_coordinates(pose: PoseLike) -> np.ndarray:
    """The 6 pose coordinates as written (exact numbers, :mod:`sagedu.numbers`).

    Parameters
    ----------
    pose : Pose or sequence of 3 or 6 numbers (floats, decimal strings, Decimal, Fraction,
        mpmath numbers)

    Returns
    -------
    ndarray (6,) of objects
    """
    from sagedu.numbers._exact import exact_array

    if isinstance(pose, Pose):
        return pose.exact.copy()
    q = list(np.asarray(pose, dtype=object).ravel())
    if len(q) == 3:
        q += [0, 0, 0]
    if len(q) != 6:
        raise InvalidInputError("a pose is a sagedu.Pose or 6 coordinates (x, y, z, roll, "
                                "pitch, yaw)")
    return exact_array(q, "pose")



@shared_docs
def ik_system(robot: Robot, pose: PoseLike, fixed_lengths: dict | None = None,
              free: Sequence[str] = ()) -> System:
    """The IK system at ``pose``: unknowns ``(L0, Fx, Fz)``, equations ``(E_I, E_s)``.

    Parameters
    ----------
    {robot_pose}
    fixed_lengths : dict {cable index (0-based): L0}, optional
        For ``n > 6``: the ``n - 6`` extra conditions that make the IK square. Those lengths
        are then given, not unknown (the documented choice of sagedu; the tension distribution
        follows from the equations).
    free : sequence of pose coordinate names
        For ``n < 6``: the ``6 - n`` pose coordinates that become unknowns.

    Returns
    -------
    System
        Square, ``kind="IK"``; the angles ``alpha`` are fixed by the pose (eq. 3).

    Raises
    ------
    InvalidInputError
        The system would not be square, a fixed length is not positive or names no cable, or
        the pose is not below the anchors.

    Examples
    --------
    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE
    >>> system = ik_system(robots.marionet_crane(), MARIONET_POSE)
    >>> system.kind, system.n_unknowns
    ('IK', 18)
    >>> ik_system(robots.cogiro(), [1.0, 0.0, 2.0])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: the IK of a 8-cable robot ... give 2 lengths with fixed_lengths
    >>> square = ik_system(robots.cogiro(), [1.0, 0.0, 2.0], fixed_lengths={6: 10.0, 7: 10.0})
    >>> square.is_square, square.names[-1], "L0_7" in square.names
    (True, 'L0_6', False)
    """
    n = robot.n
    bk = backend_of(pose.coordinates if isinstance(pose, Pose) else pose)
    q = pose_coordinates(bk, pose)

    check_pose_below_anchors(robot, np.vectorize(float, otypes=[float])(
        cable_geometry(robot, q, bk)[0][:, 2]))
    alpha = cable_angles(robot, q, bk)
    zeros = np.zeros(n)
    L0 = np.ones(n)
    fixed_lengths = dict(fixed_lengths or {})
    for i, value in fixed_lengths.items():
        if not 0 <= int(i) < n:
            raise InvalidInputError(f"fixed_lengths names cable {i}, the robot has {n}")
        if not np.isfinite(value) or value <= 0:
            raise InvalidInputError(f"fixed length of cable {int(i) + 1} must be > 0")
        L0[int(i)] = value
    from sagedu.numbers._exact import to_exact

    L0_exact = np.array([to_exact(fixed_lengths.get(i, 1)) if i in fixed_lengths else
                         to_exact(1) for i in range(n)], dtype=object) if fixed_lengths else None
    sys = System(robot, Layout((), ("L0", "Fx", "Fz")), q, L0, zeros, zeros.copy(), alpha, "IK",
                 q_exact=exact_coordinates(pose), L0_exact=L0_exact)
    if fixed_lengths:
        # the chosen lengths leave the L0 block: keep the others as single unknowns
        keep = [i for i in range(n) if i not in fixed_lengths]
        sys = replace(sys, layout=Layout((), ("Fx", "Fz"), tuple(("L0", i) for i in keep)))
    for c in free:
        sys = sys.free(c)
    if not sys.is_square:
        hint = ""
        if n > 6:
            hint = f": give {n - 6} lengths with fixed_lengths"
        elif n < 6:
            hint = f": free {6 - n} pose coordinates with free=..."
        raise InvalidInputError(
            f"the IK of a {n}-cable robot has {sys.n_equations} equations and "
            f"{sys.n_unknowns} unknowns{hint}"
        )
    return sys


@shared_docs
def ik_system_underdetermined(robot: Robot, pose: PoseLike) -> System:
    """The IK at ``pose`` with every ``L0`` unknown, square or not (``n > 6``: more unknowns
    than equations), for continuation along the solution manifold.

    Parameters
    ----------
    {robot_pose}

    Returns
    -------
    System
        Unknowns ``(L0, Fx, Fz)``, ``2n + 6`` equations.

    Examples
    --------
    >>> from sagedu import robots
    >>> system = ik_system_underdetermined(robots.cogiro(), [1.0, 0.0, 2.0])
    >>> system.n_unknowns, system.n_equations
    (24, 22)
    """
    bk = backend_of(pose.coordinates if isinstance(pose, Pose) else pose)
    q = pose_coordinates(bk, pose)
    n = robot.n
    return System(robot, Layout((), ("L0", "Fx", "Fz")), q, np.ones(n), np.zeros(n),
                  np.zeros(n), cable_angles(robot, q, bk), "IK", q_exact=exact_coordinates(pose))


def fk_system(robot: Robot, L0: Numbers) -> System:
    """The FK system at lengths ``L0``: unknowns ``(X, Fx, Fz, alpha)``, 3n + 6 equations.

    Section IV: ``F_FK(X, Fx, Fz, alpha) = 0`` with ``E_I`` (eq. 2), ``E_alpha`` (eq. 3) and
    ``E_s`` (eq. 4); its Jacobian is ``J_FK`` (eq. 7).

    Parameters
    ----------
    robot : Robot
    L0 : array (n,)
        Rest lengths, m (floats, mpmath or arb numbers).

    Returns
    -------
    System
        Square, ``kind="FK"``.

    Raises
    ------
    InvalidInputError
        ``L0`` has the wrong length, or a value that is not finite and positive.

    Examples
    --------
    >>> from sagedu import robots
    >>> system = fk_system(robots.marionet_crane(), np.full(6, 12.0))
    >>> system.names[:3], system.n_unknowns, system.is_square
    (['x_g', 'y_g', 'z_g'], 24, True)
    >>> fk_system(robots.marionet_crane(), np.full(6, -1.0))
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: L0 must be > 0 for every cable
    """
    n = robot.n
    bk = backend_of(L0)
    L0a = bk.asarray(L0)
    if L0a.shape != (n,):
        raise InvalidInputError(f"L0 must have {n} values (one per cable), got shape {L0a.shape}")
    vals = np.vectorize(float, otypes=[float])(L0a)
    if not np.isfinite(vals).all():
        raise InvalidInputError("L0 has a non-finite value")
    if (vals <= 0).any():
        raise InvalidInputError("L0 must be > 0 for every cable")
    zeros = np.zeros(n)
    from sagedu.numbers._exact import exact_array

    return System(robot, FK_LAYOUT, np.zeros(6), L0a, zeros, zeros.copy(), zeros.copy(), "FK",
                  L0_exact=exact_array(np.asarray(L0, dtype=object).ravel(), "L0"))
