"""Newton on an FK system with twist steps: regular at every rotation (eq. 6-7).

The FK unknowns write the platform's orientation as roll-pitch-yaw angles, whose Jacobian loses
rank at ``pitch = +-pi/2``. :func:`twist_newton` steps instead by a twist ``W = (v, omega)``
(:func:`sagedu.analyses.rotation_step`) with the Jacobian of :func:`twist_jacobian`, so that a
start at any rotation, a flipped platform or the gimbal lock, is treated alike; the angles are
only how each iterate is written.
"""

from __future__ import annotations

import math

import numpy as np

from sagedu.analyses._rotations import turn
from sagedu.errors import SageduError
from sagedu.model._pose import angles_from_rotation, rotation_matrix
from sagedu.systems._system import System

__all__ = ["twist_jacobian", "twist_newton"]


def twist_jacobian(system: System, u: np.ndarray) -> np.ndarray:
    """``dF/du`` of an FK system with its pose columns for the twist ``W`` (eq. 6-7).

    Regular at every rotation (the angle coordinates are not). Away from the gimbal lock it is
    the compiled pose Jacobian times ``T^-1`` on the angle columns (:mod:`sagedu.model`); near
    it (``|cos(pitch)| < 0.5``), the twist kernel itself
    (:func:`sagedu.model.jacobian` with ``wrt="twist"``).

    Examples
    --------
    >>> from sagedu import robots
    >>> from sagedu.systems import fk_system
    >>> fk = fk_system(robots.marionet_crane(), np.full(6, 12.0))
    >>> u = fk.pack(q=[1.0, 11.0, 2.0, 0.2, 1.0, -0.4], Fx=np.full(6, 100.0),
    ...             Fz=np.full(6, -60.0), alpha=np.linspace(0, 3, 6))
    >>> bool(np.allclose(twist_jacobian(fk, u), fk.jacobian(u, wrt="twist")))
    True
    """
    from sagedu.model._pose import angular_velocity_matrix

    q = np.asarray(u[:6], dtype=float)
    if abs(math.cos(q[4])) < 0.5:
        return system.jacobian(u, wrt="twist")
    J = np.array(system.jacobian(u), dtype=float)
    J[:, 3:6] = np.linalg.solve(angular_velocity_matrix(*q[3:]).T, J[:, 3:6].T).T
    return J


def twist_newton(system: System, u0: np.ndarray, max_iter: int = 60,
                 tol: float = 1e-10) -> tuple[np.ndarray, bool]:
    """Damped Newton on an FK system whose rotation steps are twists
    (:func:`sagedu.analyses.rotation_step`).

    Each step solves ``J_W d = -F`` (:func:`twist_jacobian`), is cut to keep every ``Fx`` and
    ``L0`` positive (at most 90 % of the way to 0), and is halved until the 2-norm of the
    scaled residual decreases (Armijo). A start at any rotation, a flipped platform or the
    gimbal lock, is treated alike. Float64; the result is for
    :func:`sagedu.analyses.merge_root` to polish and certify.

    Parameters
    ----------
    system : System
        An FK system (6 pose unknowns first).
    u0 : array
        The start.
    max_iter : int
    tol : float
        Converged when the scaled residual (max-norm) is below ``tol``.

    Returns
    -------
    u : ndarray
        The last iterate.
    converged : bool

    Examples
    --------
    MARIONET-CRANE's FK at the lengths of an IK solution, from 5 cm and 0.1 rad off:

    >>> from sagedu import robots, ik_solutions, Pose
    >>> from sagedu.systems import fk_system
    >>> ik = ik_solutions(robots.marionet_crane(), Pose([1.196, 11.83, 2.0]))[0]
    >>> fk = fk_system(robots.marionet_crane(), ik.L0)
    >>> u0 = fk.pack(q=[1.15, 11.8, 2.05, 0.1, -0.1, 0.1], Fx=ik.Fx, Fz=ik.Fz, alpha=ik.alpha)
    >>> u, ok = twist_newton(fk, u0)
    >>> ok, bool(np.allclose(u[:6], [1.196, 11.83, 2.0, 0, 0, 0], atol=1e-8))
    (True, True)
    """
    scale = system.equation_scale
    pos = system.positive
    u = np.array(u0, dtype=float)

    def value(v):
        try:
            F = np.asarray(system.residual(v), dtype=float) / scale
        except SageduError:
            return None, math.inf
        phi = float(F @ F)
        return F, phi if math.isfinite(phi) else math.inf

    F, phi = value(u)
    if F is None:
        return u, False
    R = rotation_matrix(*u[3:6])  # carried along: the angles are only its coordinates
    for _ in range(max_iter):
        if float(np.max(np.abs(F))) < tol:
            return u, True
        try:
            d = np.linalg.solve(twist_jacobian(system, u) / scale[:, None], -F)
        except (SageduError, np.linalg.LinAlgError):
            return u, False
        if not np.isfinite(d).all():
            return u, False
        t = 1.0
        shrink = pos[d[pos] < 0]
        if len(shrink):
            t = min(t, float(np.min(0.9 * u[shrink] / -d[shrink])))
        trial = u.copy()
        while t > 1e-8:
            Rt = turn(t * d[3:6], R)
            trial[:3] = u[:3] + t * d[:3]
            trial[3:6] = angles_from_rotation(Rt, check=False)
            trial[6:] = u[6:] + t * d[6:]
            Ft, pt = value(trial)
            if Ft is not None and pt <= (1 - 2e-4 * t) * phi:
                break
            t /= 2
        else:
            return u, False
        u, F, phi, R = trial, Ft, pt, Rt
    return u, float(np.max(np.abs(F))) < tol


