"""Augmented kinematic systems of a plane of poses: the plane, the IK with two plane
coordinates free (one equation short of square: its solutions form curves), the IK with every
pose coordinate free (one Jacobian holding ``J_IK``, ``J_FK`` and ``J``), and the systems made
one equation longer by pinning an unknown (:class:`Pinned`, :class:`LengthCurve`).

In a plane of poses (the paper's ``z_g = 2``, ``R = I``, Fig. 4 right) the IK solutions form a
surface over the plane that folds along the *sing* curves and is cut by the length limits
``L0_i = max_length``; :class:`LengthCurve` is the system of a length-limit curve, and
:class:`Pinned` on a curve system is the square system of one of its points (a certificate, the
end of a curve on a box, where a fold curve meets a limit).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from sagedu.errors import InvalidInputError
from sagedu.model._robot import Robot
from sagedu.systems._constructors import ik_system
from sagedu.systems._protocol import OneEquationMore
from sagedu.systems._system import System

__all__ = ["Plane", "plane_system", "full_system", "Pinned", "LengthCurve"]


@dataclass(frozen=True)
class Plane:
    """A plane of poses: one position coordinate fixed, the orientation fixed.

    Attributes
    ----------
    fixed : str
        The fixed coordinate, ``"x"``, ``"y"`` or ``"z"``.
    value : str
        Its value as written (decimal text, m): the systems use it exactly.
    orientation : tuple of 3 str
        Roll, pitch, yaw as written (rad); the paper's ``R = I`` by default.

    Examples
    --------
    >>> p = Plane.parse("z=2")
    >>> p.coords, p.fixed, p.value
    (('x', 'y'), 'z', '2')
    >>> p.pose(1.196, 11.83)
    [1.196, 11.83, '2', '0', '0', '0']
    >>> Plane.parse("w=1")
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: plane must read x=V, y=V or z=V, not 'w=1'
    """

    fixed: str
    value: str
    orientation: tuple = ("0", "0", "0")

    @classmethod
    def parse(cls, text: str) -> Plane:
        """The plane of ``"z=2"`` (or ``x=...``, ``y=...``).

        Parameters
        ----------
        text : str

        Returns
        -------
        Plane

        Raises
        ------
        InvalidInputError
            Not of the form ``c=V`` with ``c`` in x, y, z and ``V`` a finite number.

        Examples
        --------
        See the class example.
        """
        name, sep, val = str(text).replace(" ", "").partition("=")
        bad = InvalidInputError(f"plane must read x=V, y=V or z=V, not {text!r}")
        if not sep or name not in ("x", "y", "z"):
            raise bad
        try:
            if not math.isfinite(float(val)):
                raise bad
        except ValueError:
            raise bad from None
        return cls(name, val)

    @property
    def coords(self) -> tuple[str, str]:
        """The two free coordinates, in the order x, y, z."""
        a, b = (c for c in ("x", "y", "z") if c != self.fixed)
        return a, b

    def pose(self, a: Any, b: Any) -> list:
        """The six pose coordinates of the point ``(a, b)`` of the plane.

        Parameters
        ----------
        a, b : float
            The free coordinates (m).

        Returns
        -------
        list
            x, y, z, roll, pitch, yaw (the fixed ones as written).

        Examples
        --------
        See the class example.
        """
        out: list = [None, None, None, *self.orientation]
        out[("x", "y", "z").index(self.fixed)] = self.value
        c1, c2 = self.coords
        out[("x", "y", "z").index(c1)] = a
        out[("x", "y", "z").index(c2)] = b
        return out


def plane_system(robot: Robot, plane: Plane, a: float, b: float) -> System:
    """The IK system at the point ``(a, b)`` of ``plane`` with both free coordinates as
    unknowns (and the angles ``alpha``, eq. 3): ``3n + 2`` unknowns, ``3n`` equations.

    Parameters
    ----------
    robot : Robot
    plane : Plane
    a, b : float
        The point (its values are unknowns; they set the fixed values' system).

    Returns
    -------
    System
        The IK system at that pose with the plane's two coordinates freed
        (:meth:`sagedu.systems.System.free`), first among the unknowns.

    Examples
    --------
    >>> from sagedu import robots
    >>> aug = plane_system(robots.marionet_crane(), Plane.parse("z=2"), 1.196, 11.83)
    >>> aug.names[:3], aug.n_unknowns, aug.n_equations
    (['x_g', 'y_g', 'L0_1'], 26, 24)
    """
    ik = ik_system(robot, plane.pose(a, b))
    c1, c2 = plane.coords
    return ik.free(c1).free(c2)


def full_system(robot: Robot, pose: Any) -> System:
    """The IK equations with all six pose coordinates and the angles ``alpha`` unknown
    (``3n`` equations, ``4n + 6`` unknowns): one Jacobian holds ``J_IK`` (rows ``E_I, E_s``,
    columns ``L0, Fx, Fz``), ``J_FK`` (all rows; columns pose, ``Fx, Fz, alpha``: eq. 7 with
    pose-coordinate columns) and, through ``J = V U`` (paper section II), the wrench matrix.

    Parameters
    ----------
    robot : Robot
    pose : 6 coordinates
        Any pose below the anchors (the values are unknowns).

    Returns
    -------
    System
        The IK system at ``pose`` with ``x, y, z, roll, pitch, yaw`` freed, in that order.

    Examples
    --------
    >>> from sagedu import robots
    >>> S = full_system(robots.marionet_crane(), [1.196, 11.83, 2, 0, 0, 0])
    >>> S.n_unknowns, S.n_equations, S.names[5]
    (30, 24, 'yaw')
    """
    sys = ik_system(robot, pose)
    for c in ("x", "y", "z", "roll", "pitch", "yaw"):
        sys = sys.free(c)
    return sys


class Pinned(OneEquationMore):
    """A system made one equation longer by the row ``w_k - value = 0``.

    On a curve system (one equation short of square) this is the square system of one point
    of the curve: with ``k`` a plane coordinate, the certificate of a sample point or the end
    of a curve on the box; with ``k`` the column of an ``L0_i``, where a fold curve meets a
    length limit. On :func:`plane_system` with ``k`` the column of ``L0_i`` it is a curve
    system, :class:`LengthCurve`.

    Parameters
    ----------
    base : System, a curve system (:class:`sagedu.analyses.FoldCurve`) or Pinned
    k : int
        Column of ``w`` pinned.
    value : float
        Its value (exact as given).

    Examples
    --------
    >>> from sagedu import robots
    >>> aug = plane_system(robots.marionet_crane(), Plane.parse("z=2"), 1.196, 11.83)
    >>> sq = Pinned(LengthCurve(aug, 2, 25.0), 1, 11.83)
    >>> sq.is_square, sq.n_unknowns, sq.n_equations
    (True, 26, 26)
    """

    def __init__(self, base: Any, k: int, value: Any):
        self.base = base
        self.k = int(k)
        self.value = value

    @property
    def aug(self) -> System:
        """The kinematic system underneath (the plane's)."""
        return getattr(self.base, "aug", self.base)

    @property
    def is_square(self) -> bool:
        """One row more than the base."""
        return self.n_unknowns == self.n_equations

    @property
    def inner(self) -> Any:
        """The base: the unknowns are its own, the equations its own and the pin."""
        return self.base

    @property
    def positive(self) -> np.ndarray:
        """The base's."""
        return self.base.positive

    @property
    def equation_scale(self) -> np.ndarray:
        """The base's, and the pinned unknown's natural size."""
        return np.concatenate([self.base.equation_scale, [max(1.0, abs(float(self.value)))]])

    def unknown_scale(self, w: Any) -> np.ndarray:
        """The base's."""
        return self.base.unknown_scale(w)

    def split(self, w: Any) -> tuple:
        """The base's ``(y, v)`` (``(w, empty)`` on a kinematic system)."""
        split = getattr(self.base, "split", None)
        return split(w) if split is not None else (w, w[:0])

    def residual(self, w: Any, bk: Any = None) -> np.ndarray:
        """The base's residual and ``w_k - value``."""
        R = self.base.residual(w, bk)
        return np.concatenate([R, np.array([w[self.k] - self.value], dtype=R.dtype)])

    def jacobian(self, w: Any, bk: Any = None) -> np.ndarray:
        """The base's Jacobian and the unit row of ``w_k``."""
        J = self.base.jacobian(w, bk)
        return np.vstack([J, _unit_row(J, self.k)])

    def derivatives(self, w: Any, order: int, bk: Any = None) -> tuple:
        """The base's (the pin is linear)."""
        return self.base.derivatives(w, order, bk)


class LengthCurve(Pinned):
    """The IK with two plane coordinates free and one rest length at its limit: its
    solutions form a length-limit curve ``L0_i = max_length`` (:class:`Pinned` on
    :func:`plane_system`).

    Parameters
    ----------
    aug : System
        :func:`plane_system`.
    cable : int
        The cable, from 0.
    max_length : float
        The limit, m.

    Examples
    --------
    >>> from sagedu import robots
    >>> aug = plane_system(robots.marionet_crane(), Plane.parse("z=2"), 1.196, 11.83)
    >>> lc = LengthCurve(aug, 2, 25.0)
    >>> lc.n_unknowns, lc.n_equations, lc.names[lc.k], lc.is_square
    (26, 25, 'L0_3', False)
    """

    kind = "length curve"

    def __init__(self, aug: System, cable: int, max_length: float):
        self.cable = int(cable)
        self.max_length = float(max_length)
        super().__init__(aug, aug.index(f"L0_{self.cable + 1}"), self.max_length)


def _unit_row(J: np.ndarray, k: int) -> np.ndarray:
    """The row ``e_k`` in the dtype of ``J`` (int 0 and 1 are exact in every backend)."""
    row = np.zeros((1, J.shape[1]), dtype=J.dtype)
    row[0, k] = 1
    return row

