"""Platform poses and their link with the twist of eq. 6.

A pose is the position of the platform's centre of mass C in the world frame and the rotation
``R`` from the platform frame to the world frame. Orientation coordinates are roll-pitch-yaw
angles (radians), ``R = Rz(yaw) Ry(pitch) Rx(roll)``: smooth and one-to-one around ``R = I``
(they fail only at ``pitch = +-pi/2``, far from any pose of a suspended CDPR studied here).

Pose derivative and twist
-------------------------
The paper's eq. 6 uses the twist ``W = (v, omega)``: the velocity ``v`` of C and the angular
velocity ``omega``, both in the world frame. With ``q = (x_g, y_g, z_g, roll, pitch, yaw)``,

    v = d(x_g, y_g, z_g)/dt,      omega = E(roll, pitch, yaw) d(roll, pitch, yaw)/dt,

    E = [Rz Ry e_x | Rz e_y | e_z]
      = [[cos(yaw) cos(pitch), -sin(yaw), 0],
         [sin(yaw) cos(pitch),  cos(yaw), 0],
         [-sin(pitch),                0,  1]],

so ``W = T(q) dq/dt`` with ``T = diag(I_3, E)`` and ``det T = cos(pitch)``. A Jacobian with
respect to ``q`` (what Newton needs) is the twist Jacobian times ``T``; at ``R = I``, ``T = I``.
"""

from __future__ import annotations

import math
from typing import Any

import mpmath
import numpy as np

from sagedu.errors import InvalidInputError
from sagedu.numbers._backend import Backend, backend_of

#: a pose coordinate or angle: a float, an exact datum (str, Decimal, Fraction) or an mpmath
#: number
Scalar = Any

__all__ = ["Pose", "rotation_matrix", "angular_velocity_matrix", "angles_from_rotation"]

COORDINATES = ("x", "y", "z", "roll", "pitch", "yaw")


def rotation_matrix(roll: Scalar, pitch: Scalar, yaw: Scalar,
                    backend: Backend | None = None) -> np.ndarray:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` as a 3 x 3 array of the backend's numbers.

    Parameters
    ----------
    roll, pitch, yaw : float or mpmath number
        Angles about the fixed x, y and z axes, rad.
    backend : Backend, optional
        The arithmetic; by default chosen from the angles' types.

    Returns
    -------
    numpy.ndarray
        3 x 3, float64 or object (mpmath numbers); maps platform to world coordinates.

    Examples
    --------
    >>> R = rotation_matrix(0.0, 0.0, np.pi / 2)
    >>> np.round(R @ [1.0, 0.0, 0.0], 12) + 0.0
    array([0., 1., 0.])
    >>> R = rotation_matrix(0.3, -0.2, 1.1)
    >>> bool(np.allclose(R @ R.T, np.eye(3)) and np.isclose(np.linalg.det(R), 1.0))
    True
    """
    bk = backend or backend_of(roll, pitch, yaw)
    a = bk.asarray([roll, pitch, yaw])
    c, s = bk.cos(a), bk.sin(a)
    cr, cp, cy = c
    sr, sp, sy = s
    R = np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ],
        dtype=object if bk.name != "float" else float,
    )
    return R


def angular_velocity_matrix(roll: Scalar, pitch: Scalar, yaw: Scalar,
                            backend: Backend | None = None) -> np.ndarray:
    """``E`` with ``omega = E d(roll, pitch, yaw)/dt`` (module docstring).

    Parameters
    ----------
    roll, pitch, yaw : float or mpmath number
        The current angles, rad (``E`` does not depend on ``roll``).
    backend : Backend, optional
        The arithmetic; by default chosen from the angles' types.

    Returns
    -------
    numpy.ndarray
        3 x 3, float64 or object; ``det E = cos(pitch)``.

    Examples
    --------
    ``omega`` is the axial vector of ``dR/dt R^T``; against a central difference:

    >>> q, dq, h = np.array([0.3, -0.2, 1.1]), np.array([0.5, 1.0, -2.0]), 1e-6
    >>> dR = (rotation_matrix(*(q + h * dq)) - rotation_matrix(*(q - h * dq))) / (2 * h)
    >>> S = dR @ rotation_matrix(*q).T
    >>> omega = np.array([S[2, 1], S[0, 2], S[1, 0]])
    >>> bool(np.allclose(angular_velocity_matrix(*q) @ dq, omega, atol=1e-8))
    True
    """
    bk = backend or backend_of(roll, pitch, yaw)
    a = bk.asarray([pitch, yaw])
    (cp, cy), (sp, sy) = bk.cos(a), bk.sin(a)
    zero, one = bk.number(0.0), bk.number(1.0)
    return np.array(
        [[cy * cp, -sy, zero], [sy * cp, cy, zero], [-sp, zero, one]],
        dtype=object if bk.name != "float" else float,
    )


def angles_from_rotation(R: Any, check: bool = True) -> tuple[float, float, float]:
    """Roll, pitch, yaw of a rotation matrix (float64), inverse of :func:`rotation_matrix`.

    Parameters
    ----------
    R : array_like, 3 x 3
        A rotation matrix (orthogonal to 1e-9, determinant +1).
    check : bool
        Validate ``R`` (False: the caller's matrix is a rotation to rounding, as in a Newton
        loop that composes rotations; the angles are then those of its nearest rotation to
        first order).

    Returns
    -------
    roll, pitch, yaw : float
        Angles in rad, ``pitch`` in ``[-pi/2, pi/2]``.

    Raises
    ------
    InvalidInputError
        ``R`` is not a finite 3 x 3 rotation matrix.

    Examples
    --------
    >>> angles = angles_from_rotation(rotation_matrix(0.3, -0.2, 1.1))
    >>> bool(np.allclose(angles, (0.3, -0.2, 1.1)))
    True

    At the gimbal lock the angles still give the rotation back (roll and yaw are then one
    degree of freedom):

    >>> R = rotation_matrix(0.4, np.pi / 2 - 1e-9, -0.3)
    >>> bool(np.abs(rotation_matrix(*angles_from_rotation(R)) - R).max() < 1e-15)
    True
    >>> angles_from_rotation(np.diag([1.0, 1.0, -1.0]))
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: the 3 x 3 matrix given as rotation is not a rotation
    """
    R = np.asarray(R, dtype=float)
    if check and (R.shape != (3, 3) or not np.isfinite(R).all()):
        raise InvalidInputError("a rotation must be a finite 3 x 3 matrix")
    if check and (not np.allclose(R @ R.T, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0):
        raise InvalidInputError("the 3 x 3 matrix given as rotation is not a rotation")
    yaw = math.atan2(R[1, 0], R[0, 0])
    # M = Rz(yaw)^T R = Ry(pitch) Rx(roll) = [[cp, ., .], [0, cr, -sr], [-sp, ., .]]: its rows
    # carry pitch and roll at full size, not multiplied by cos(pitch) as R's last row does, so
    # that the angles give R back to rounding up to the gimbal lock (pitch = +-pi/2) included
    cy, sy = math.cos(yaw), math.sin(yaw)
    pitch = math.atan2(-R[2, 0], cy * R[0, 0] + sy * R[1, 0])
    roll = math.atan2(sy * R[0, 2] - cy * R[1, 2], cy * R[1, 1] - sy * R[0, 1])
    return roll, pitch, yaw


class Pose:
    """Position of the centre of mass and orientation of the platform.

    Parameters
    ----------
    position : sequence of 3 numbers
        World coordinates of the centre of mass C, m (floats or mpmath numbers).
    rotation : None, sequence of 3 angles, or 3 x 3 matrix
        ``None`` for ``R = I``; three numbers are roll, pitch, yaw in radians; a matrix is
        converted to those angles.

    Raises
    ------
    InvalidInputError
        A position or rotation of the wrong shape or with a non-finite value, or a matrix
        that is not a rotation.

    Attributes
    ----------
    position : numpy.ndarray
        ``(x, y, z)`` of C, m.
    angles : numpy.ndarray
        ``(roll, pitch, yaw)``, rad (object arrays of mpmath numbers if any input was one).

    Examples
    --------
    >>> Pose([1.196, 11.83, 2.0]).coordinates
    array([ 1.196, 11.83 ,  2.   ,  0.   ,  0.   ,  0.   ])
    >>> Pose([0, 0, 1], rotation_matrix(0.1, 0.0, 0.0))
    Pose(position=[0, 0, 1], rotation=[0.1, 0, 0])
    """

    __slots__ = ("position", "angles", "exact")

    def __init__(self, position: Any, rotation: Any = None) -> None:
        from sagedu.numbers._exact import exact_array

        pos_exact = _exact_vector(position, "position")
        pos = _vector(position, "position")
        if rotation is None:
            ang = np.zeros(3)
            ang_exact = exact_array(ang)
        else:
            rot = np.asarray(rotation, dtype=object if _has_mp(rotation) else float) \
                if not _is_text(rotation) else None
            if rot is not None and rot.shape == (3, 3):
                ang = np.array(angles_from_rotation(rot.astype(float)))
                ang_exact = exact_array(ang)
            else:
                ang_exact = _exact_vector(rotation, "rotation angles")
                ang = _vector(rotation, "rotation angles")
        if pos.dtype == object or ang.dtype == object:
            pos = np.array([mpmath.mpf(v) for v in pos], dtype=object)
            ang = np.array([mpmath.mpf(v) for v in ang], dtype=object)
        self.position = pos
        self.angles = ang
        #: the six coordinates as written (:mod:`sagedu.numbers`): what mpmath and arb use
        self.exact = np.concatenate([pos_exact, ang_exact])

    @classmethod
    def from_coordinates(cls, q: Any) -> Pose:
        """Pose from ``(x, y, z, roll, pitch, yaw)``.

        Parameters
        ----------
        q : sequence of 6 numbers
            Position of C (m) and roll, pitch, yaw (rad).

        Returns
        -------
        Pose
            Its :attr:`coordinates` are ``q``.

        Raises
        ------
        InvalidInputError
            Not 6 finite numbers.

        Examples
        --------
        >>> q = [1.0, 2.0, 3.0, 0.1, 0.2, 0.3]
        >>> Pose.from_coordinates(q).coordinates.tolist() == q
        True
        """
        _vector(q, "pose coordinates", 6)  # validates
        q = list(q)
        return cls(q[:3], q[3:])

    @property
    def coordinates(self) -> np.ndarray:
        """``(x, y, z, roll, pitch, yaw)``."""
        return np.concatenate([self.position, self.angles])

    @property
    def R(self) -> np.ndarray:
        """Rotation matrix from the platform frame to the world frame."""
        return rotation_matrix(*self.angles)

    def replace(self, **coords: Scalar) -> Pose:
        """A copy with some coordinates changed: ``pose.replace(x=1.2)``.

        Parameters
        ----------
        **coords : float or mpmath number
            New values, by name: ``x, y, z, roll, pitch, yaw``.

        Returns
        -------
        Pose
            A new pose; ``self`` is unchanged.

        Raises
        ------
        InvalidInputError
            An unknown coordinate name or a non-finite value.

        Examples
        --------
        >>> Pose([1.0, 2.0, 3.0]).replace(z=2.5, yaw=0.1)
        Pose(position=[1, 2, 2.5], rotation=[0, 0, 0.1])
        """
        # from the exact coordinates (a pose as written stays as written), unless mpmath
        q = self.coordinates.copy() if self.position.dtype == object else self.exact.copy()
        for name, value in coords.items():
            if name not in COORDINATES:
                raise InvalidInputError(
                    f"unknown pose coordinate {name!r}; expected one of {', '.join(COORDINATES)}"
                )
            q[COORDINATES.index(name)] = value
        return Pose.from_coordinates(q)

    def __repr__(self) -> str:
        p = ", ".join(f"{float(v):.6g}" for v in self.position)
        a = ", ".join(f"{float(v):.6g}" for v in self.angles)
        return f"Pose(position=[{p}], rotation=[{a}])"

    def __eq__(self, other) -> bool:
        return isinstance(other, Pose) and all(
            a == b for a, b in zip(self.coordinates, other.coordinates, strict=True)
        )

    __hash__ = None  # type: ignore[assignment]  # mutable arrays inside: not hashable


def _has_mp(x) -> bool:
    return backend_of(x).name == "mpmath"


def _is_text(x) -> bool:
    from sagedu.numbers._exact import is_exact_input

    try:
        return any(is_exact_input(v) for v in x)
    except TypeError:
        return False


def _exact_vector(x, what: str, size: int = 3) -> np.ndarray:
    from sagedu.numbers._exact import exact_array

    a = np.asarray(x, dtype=object)
    if a.shape != (size,):
        raise InvalidInputError(f"{what} must have {size} components, got shape {a.shape}")
    return exact_array(a, what)


def _vector(x, what: str, size: int = 3) -> np.ndarray:
    mp = _has_mp(x)
    try:
        if _is_text(x):
            from sagedu.numbers._backend import FLOAT
            from sagedu.numbers._exact import to_backend

            a = to_backend(_exact_vector(x, what, size), FLOAT)
        else:
            a = np.asarray(x, dtype=object if mp else float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{what} must be {size} numbers") from exc
    if a.shape != (size,):
        raise InvalidInputError(f"{what} must have {size} components, got shape {a.shape}")
    if not all(mpmath.isfinite(v) if mp else math.isfinite(v) for v in a):
        raise InvalidInputError(f"{what} has a non-finite value")
    return a
