"""Tension distributions of over-actuated robots: the minimum-norm member of the IK family.

With ``n > 6`` cables the IK at a pose has ``3n`` unknowns ``(L0, Fx, Fz)`` for ``2n + 6``
equations (eq. 2 and 4): its solutions form a family of dimension ``n - 6``, and choosing one is
choosing how the weight is shared between the cables. sagedu's default fixes ``n - 6`` lengths
(:func:`sagedu.analyses.default_fixed_lengths`); :func:`min_tension_ik` picks instead the
member whose tensions at the attachments have the smallest Euclidean norm,

    minimise  sum_i (Fx_i^2 + Fz_i^2)   subject to   E_I = 0, E_s = 0,

a classical choice for cable robots (with straight massless cables it is the pseudo-inverse of
eq. 1). It is solved by a Gauss-Newton sequential quadratic programme on the family: a step in
the null space of ``J_IK`` that minimises the quadratic model of the objective, then Newton
corrections (minimum-norm) back onto ``E = 0``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sagedu.errors import ConvergenceError, InvalidInputError
from sagedu.model._robot import Robot
from sagedu.systems._constructors import ik_system, ik_system_underdetermined
from sagedu.systems._system import System

__all__ = ["min_tension_ik"]


def _correct(under: System, y: np.ndarray, tol: float = 1e-13,
             max_iter: int = 30) -> np.ndarray:
    """Minimum-norm Newton corrections of the under-determined IK back to ``E = 0``."""
    es = under.equation_scale
    for _ in range(max_iter):
        s = under.unknown_scale(y)
        F = under.residual(y) / es
        if float(np.max(np.abs(F))) < tol:
            return y
        J = under.jacobian(y) * s / es[:, None]
        y = y + s * np.linalg.lstsq(J, -F, rcond=None)[0]
    raise ConvergenceError("min_tension_ik: the corrector did not return to the IK family")


def min_tension_ik(robot: Robot, pose: Any, L0: Any, Fx: Any, Fz: Any, *, tol: float = 1e-10,
                   max_iter: int = 200) -> tuple[System, np.ndarray]:
    """The IK solution at ``pose`` with the smallest tension norm, from a solution nearby.

    Parameters
    ----------
    robot : Robot
        ``n > 6`` cables.
    pose : Pose or coordinates
    L0, Fx, Fz : array_like (n,)
        An IK solution at ``pose`` on the family's component to search (for example one of
        :func:`sagedu.ik_solutions`).
    tol : float
        Stop when the projected gradient, scaled, is below ``tol``.
    max_iter : int

    Returns
    -------
    system : System
        The square IK system whose ``n - 6`` fixed lengths (cables 7 to n) are those of the
        optimum, so that :func:`sagedu.solvers` and :func:`sagedu.solvers` apply to it.
    u : ndarray
        The optimum as an unknown vector of ``system``.

    Raises
    ------
    InvalidInputError
        ``n <= 6`` (the IK is not a family).
    ConvergenceError
        The iteration did not converge.

    Examples
    --------
    >>> from sagedu import robots, ik_solutions, Pose  # doctest: +SKIP
    >>> rob = robots.cogiro()  # doctest: +SKIP
    >>> s = ik_solutions(rob, Pose([1, 0, 2]), max_length=float("inf"))[0]  # doctest: +SKIP
    >>> system, u = min_tension_ik(rob, Pose([1, 0, 2]), s.L0, s.Fx, s.Fz)  # doctest: +SKIP
    >>> round(float(system.state(u)["L0"][0]), 5)  # doctest: +SKIP
    10.48139
    """
    n = robot.n
    if n <= 6:
        raise InvalidInputError(f"a {n}-cable robot has isolated IK solutions: no family "
                                "to choose from")
    under = ik_system_underdetermined(robot, pose)
    y = under.pack(L0=np.asarray(L0, float), Fx=np.asarray(Fx, float),
                   Fz=np.asarray(Fz, float))
    y = _correct(under, y)
    es = under.equation_scale
    force = np.zeros(3 * n, dtype=bool)
    force[n:] = True  # the unknowns are (L0, Fx, Fz) blocks
    for _ in range(max_iter):
        s = under.unknown_scale(y)
        J = under.jacobian(y) * s / es[:, None]
        N = np.linalg.svd(J)[2][2 * n + 6:].T  # orthonormal basis of the family's tangent
        grad = np.where(force, 2 * y * s, 0.0)  # d/dz of sum F^2, z = y / s
        H = np.diag(np.where(force, 2 * s * s, 0.0))
        g_red = N.T @ grad
        if float(np.max(np.abs(g_red))) < tol * max(1.0, float(np.max(np.abs(grad)))):
            break
        step = -N @ np.linalg.solve(N.T @ H @ N, g_red)
        obj = float(np.sum(y[force] ** 2))
        t = 1.0
        while t > 1e-6:
            try:
                y_new = _correct(under, y + t * s * step)
            except ConvergenceError:
                y_new = None
            if y_new is not None and float(np.sum(y_new[force] ** 2)) < obj:
                break
            t /= 2
        else:
            break  # no decrease along the step: at the optimum to working accuracy
        y = y_new
    else:
        raise ConvergenceError(f"min_tension_ik did not converge in {max_iter} iterations")
    _, L0o, Fxo, Fzo, _ = under.unpack(y)
    square = ik_system(robot, pose, fixed_lengths={i: float(L0o[i]) for i in range(6, n)})
    return square, square.pack(L0=L0o, Fx=Fxo, Fz=Fzo)
