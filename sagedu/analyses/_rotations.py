"""Rotations for the FK searches: uniform sampling over SO(3) and the twist step.

The FK searches start at orientations drawn uniformly over all of SO(3) (:func:`sample_rotations`,
a random unit quaternion) and, near the gimbal lock of the roll-pitch-yaw angles (``pitch =
+-pi/2``, where the angles of eq. 6-7 are singular), step on the rotation matrix itself:
``R <- exp([omega]x) R`` (:func:`turn`, :func:`rotation_step`), which is regular at every rotation.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sagedu.model._pose import angles_from_rotation, rotation_matrix

__all__ = ["sample_rotations", "rotation_step", "turn"]


def sample_rotations(rng: np.random.Generator, k: int) -> np.ndarray:
    """``k`` rotation matrices drawn uniformly over SO(3) (Haar measure).

    A unit quaternion with independent standard normal components is uniform on the 3-sphere,
    and the sphere covers SO(3) twice, uniformly.

    Returns
    -------
    ndarray (k, 3, 3)

    Examples
    --------
    >>> R = sample_rotations(np.random.default_rng(0), 4)
    >>> bool(np.allclose(R @ R.transpose(0, 2, 1), np.eye(3)))
    True
    >>> bool(np.allclose(np.linalg.det(R), 1))
    True
    """
    q = rng.standard_normal((k, 4))
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], axis=1)


def rotation_step(q: Any, W: Any) -> np.ndarray:
    """Pose coordinates after the twist step ``W = (v, omega)``: ``C + v`` and
    ``exp([omega]x) R``, returned as canonical roll-pitch-yaw angles.

    The step is taken on the rotation matrix, so it means the same at every rotation; only its
    result is written back in angles (:func:`sagedu.model.angles_from_rotation`), which
    represent every rotation, the gimbal-locked ones (``pitch = +-pi/2``) included.

    Parameters
    ----------
    q : array (6,)
        Pose coordinates ``(x, y, z, roll, pitch, yaw)``.
    W : array (6,)
        Translation (m) and rotation vector (rad), world frame.

    Returns
    -------
    ndarray (6,)

    Examples
    --------
    A quarter turn about y from R = I lands at the gimbal lock, a further quarter turn past it:

    >>> q = rotation_step(np.zeros(6), [0, 0, 0, 0, np.pi / 2, 0])
    >>> np.round(q[4], 12)
    np.float64(1.570796326795)
    >>> R = rotation_matrix(*rotation_step(q, [0, 0, 0, 0, np.pi / 2, 0])[3:])
    >>> bool(np.allclose(R, np.diag([-1.0, 1.0, -1.0])))
    True
    """
    q = np.asarray(q, dtype=float)
    W = np.asarray(W, dtype=float)
    R = turn(W[3:], rotation_matrix(*q[3:]))
    return np.concatenate([q[:3] + W[:3], angles_from_rotation(R, check=False)])


def turn(w: np.ndarray, R: np.ndarray) -> np.ndarray:
    """``exp([w]x) R``: the rotation ``R`` turned by the rotation vector ``w`` (rad, world
    frame), by Rodrigues' formula.

    Examples
    --------
    >>> R = turn(np.array([0.0, 0.0, np.pi / 2]), np.eye(3))
    >>> bool(np.allclose(R @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]))
    True
    """
    th = math.sqrt(float(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]))
    K = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if th < 1e-8:
        a, b = 1.0, 0.5
    else:
        a, b = math.sin(th) / th, (1 - math.cos(th)) / (th * th)
    return R + a * (K @ R) + b * (K @ (K @ R))


