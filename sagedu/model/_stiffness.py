"""The platform's stiffness at an equilibrium: a Schur complement of ``J_FK`` (eq. 7).

At fixed rest lengths ``L0`` the FK unknowns split into the platform's displacement and the
cables' own unknowns ``c = (Fx, Fz, alpha)``, and the FK equations into the cables' ``3n``
equations ``E_c = (E_I, E_alpha)`` (eq. 2, 3) and the six static equations ``E_s`` (eq. 4).
With the pose columns for the twist ``W = (dC, dtheta)`` (a translation of the centre of mass
C and a small rotation about it), ``J_FK`` reads::

    J_FK = [[ B_c   C_c ],     B_c = dE_c/dW  (3n x 6),  C_c = dE_c/dc  (3n x 3n)
            [ B^s   C^s ]]     B^s = dE_s/dW  (6 x 6),   C^s = dE_s/dc  (6 x 3n)

A displacement ``dW`` with the cables following (their ends move, their forces stay on eq. 2
and their planes on eq. 3: ``C_c dc = -B_c dW``) changes the static equations by ``K dW`` with

    K = B^s - C^s C_c^{-1} B_c,

the Schur complement of ``C_c`` in ``J_FK``. ``E_s`` is the wrench of the forces that the
platform applies on the cables, plus its weight (:func:`sagedu.model.static_rows`): minus the
wrench that cables and gravity exert on the platform. So ``K`` is the platform's **stiffness**:
a displacement ``dW`` from an equilibrium meets the restoring wrench ``-K dW``. It is the
Hessian of the potential energy (:mod:`sagedu.model`, ``potential_energy``) in the twist
coordinates, symmetric at an equilibrium (where the wrench is zero, the terms that the twist's
non-commuting rotations add to the Hessian vanish); off equilibrium it is not symmetric.

Determinants: by the Schur determinant formula

    det J_FK = det C_c * det K.

``C_c`` is block diagonal by cable once each cable's rows ``(E_I,x, E_I,z, E_alpha)`` and
columns ``(Fx, Fz, alpha)`` are taken together (cable i's three unknowns enter only its three
equations; ``dE_I/dalpha = -E_alpha = 0`` at a solution): ``det`` of cable i's block is
``det(d(x, z)/d(Fx, Fz))_i * (dE_alpha/dalpha)_i``. The first factor is the Jacobian
determinant of the Irvine map (eq. 2), positive for ``Fx > 0`` (the end-force problem is well
posed); the second is ``-rho_i``, minus the horizontal distance from the anchor to the
attachment. In :data:`sagedu.model.FK_LAYOUT`'s order (rows ``x_1, z_1, x_2, z_2, ...``
interleaved, columns one block of n per quantity ``Fx``, then ``Fz``) the two orders differ by
a perfect shuffle of the ``2n`` Irvine columns, of sign ``(-1)^(n(n-1)/2)``; so

    sign det C_c = (-1)^n (-1)^(n(n-1)/2) = (-1)^(n(n+1)/2),
    sign det J_FK = (-1)^(n(n+1)/2) (-1)^index

(``(-1)^n (-1)^index`` for COGIRO's 8 cables, ``-(-1)^index`` for 6; the pose columns instead
of the twist multiply ``det J_FK`` by ``cos(pitch) > 0``). The sign of ``det J_FK`` carries
the parity of the number of negative stiffness eigenvalues, and nothing more; the index itself
needs ``K``.

Everything here is generic over the backends (float64, mpmath, arb): the Jacobian comes from
the one SymPy source (:mod:`sagedu.model`), the Schur complement from the backend's linear
solve.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sagedu._docstrings import shared_docs
from sagedu.errors import SingularMatrixError
from sagedu.model._kinematics import cable_angles, jacobian, pose_coordinates
from sagedu.model._layout import FK_LAYOUT
from sagedu.model._robot import Robot
from sagedu.numbers._backend import Backend, backend_of
from sagedu.numbers._types import Numbers, PoseLike

__all__ = ["stiffness", "stiffness_from_jacobian", "rotation_length", "scaled_stiffness",
           "solve_matrix"]


def solve_matrix(bk: Backend, A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A^{-1} B`` in the backend of the arrays (float64, mpmath or arb).

    Parameters
    ----------
    bk : Backend
        The arithmetic.
    A : ndarray (m, m)
    B : ndarray (m, k)

    Returns
    -------
    ndarray (m, k)
        float64, or an object array of mpmath numbers or arb balls (an enclosure of
        ``A^{-1} B`` for every matrix in the balls of ``A`` and ``B``).

    Raises
    ------
    SingularMatrixError
        ``A`` is singular (float64, mpmath) or not provably nonsingular (arb).

    Examples
    --------
    >>> from sagedu.numbers import FLOAT
    >>> solve_matrix(FLOAT, np.array([[2.0, 0.0], [0.0, 4.0]]), np.eye(2)).tolist()
    [[0.5, 0.0], [0.0, 0.25]]
    """
    if bk.name == "float":
        try:
            return np.linalg.solve(A, B)
        except np.linalg.LinAlgError as exc:
            raise SingularMatrixError(f"singular matrix: {exc}") from None
    if bk.name == "mpmath":
        import mpmath

        # mpmath's lu_solve takes one right-hand side; the LU factors are cached on the
        # matrix object, so A is factorised once for all columns
        Am = mpmath.matrix(A.tolist())
        out = np.empty(B.shape, dtype=object)
        try:
            for j in range(B.shape[1]):
                x = mpmath.lu_solve(Am, mpmath.matrix(B[:, j].tolist()))
                out[:, j] = [x[i] for i in range(B.shape[0])]
        except ZeroDivisionError:
            raise SingularMatrixError("singular matrix") from None
        return out
    import flint

    try:
        X = flint.arb_mat(A.tolist()).solve(flint.arb_mat(B.tolist()))
    except ZeroDivisionError:
        raise SingularMatrixError("the matrix is not provably nonsingular on its balls") from None
    return np.array([[X[i, j] for j in range(B.shape[1])] for i in range(B.shape[0])],
                    dtype=object)


def stiffness_from_jacobian(J_FK: np.ndarray, n: int, bk: Backend | None = None) -> np.ndarray:
    """``K = B^s - C^s C_c^{-1} B_c`` from ``J_FK`` with twist columns (module docstring).

    Parameters
    ----------
    J_FK : ndarray (3n + 6, 3n + 6)
        Rows ``(E_I, E_alpha, E_s)``, columns ``(W, Fx, Fz, alpha)``
        (:func:`sagedu.model.fk_jacobian` with ``wrt="twist"``).
    n : int
        Number of cables.
    bk : Backend, optional
        By default chosen from the entries.

    Returns
    -------
    ndarray (6, 6)
        Rows: the six static equations (force, moment about C); columns: the twist.

    Raises
    ------
    SingularMatrixError
        ``C_c`` is singular: a cable at its Irvine singularity or with its attachment straight
        below its anchor (the cable plane is undefined).

    Examples
    --------
    >>> from sagedu.paper import symmetric_state
    >>> from sagedu.model import fk_jacobian, cable_angles
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> J = fk_jacobian(robot, L0, pose, Fx, Fz, cable_angles(robot, pose), wrt="twist")
    >>> K = stiffness_from_jacobian(J, robot.n)
    >>> K.shape, bool(np.allclose(K, K.T, atol=1e-9 * abs(K).max()))
    ((6, 6), True)
    """
    J_FK = np.asarray(J_FK)
    bk = bk or backend_of(J_FK.ravel()[0])
    m = 3 * n
    B_c, C_c = J_FK[:m, :6], J_FK[:m, 6:]
    B_s, C_s = J_FK[m:, :6], J_FK[m:, 6:]
    return B_s - C_s.dot(solve_matrix(bk, C_c, B_c))


@shared_docs
def stiffness(robot: Robot, L0: Numbers, pose: PoseLike, Fx: Numbers, Fz: Numbers,
              alpha: Numbers | None = None) -> np.ndarray:
    """The platform's 6 x 6 stiffness matrix ``K`` at fixed ``L0`` (module docstring).

    ``K = dE_s/dW`` with the cables following their own equations: a small displacement
    ``dW = (dC, dtheta)`` from an equilibrium meets the restoring wrench ``-K dW`` (force, and
    moment about the centre of mass C). Symmetric at an equilibrium; the equilibrium is stable
    when ``K`` is positive definite.

    Parameters
    ----------
    {robot}
    L0 : sequence of n numbers
        Rest lengths, m.
    {pose}
    Fx, Fz : sequences of n numbers
        Forces of the platform on the cables at the equilibrium, N.
    alpha : sequence of n numbers, optional
        Cable angles (rad); by default those of the pose (eq. 3).

    Returns
    -------
    ndarray (6, 6)
        N/m (translation), N (mixed), N m/rad (rotation); in the backend of the inputs.

    Raises
    ------
    InvalidInputError
        Wrong lengths, non-finite values, ``L0 <= 0`` or ``Fx < 0``.
    {raises_Fx0}
    SingularMatrixError
        A cable whose own equations are singular (:func:`stiffness_from_jacobian`).

    Examples
    --------
    The symmetric robot hanging at its equal-tension lengths (section III.A.1) is stable:

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> K = stiffness(robot, L0, pose, Fx, Fz)
    >>> bool(np.linalg.eigvalsh((K + K.T) / 2).min() > 0)
    True
    """
    bk = backend_of(pose.coordinates if hasattr(pose, "coordinates") else pose, L0, Fx, Fz,
                    alpha)
    q = pose_coordinates(bk, pose)
    L0, Fx, Fz = (bk.asarray(v) for v in (L0, Fx, Fz))
    alpha = cable_angles(robot, q, bk) if alpha is None else bk.asarray(alpha)
    J = jacobian(robot, FK_LAYOUT, q, L0, Fx, Fz, alpha, bk, wrt="twist")
    return stiffness_from_jacobian(J, robot.n, bk)


def rotation_length(robot: Robot) -> float:
    """The length that makes rotations compare with translations: the largest distance from
    the centre of mass to an attachment point (at least 1 mm).

    A rotation ``dtheta`` moves the attachments by up to ``rotation_length * dtheta``; so
    ``diag(I, I / l) K diag(I, I / l)`` (:func:`scaled_stiffness`) has every entry in N/m.

    Parameters
    ----------
    {robot}

    Returns
    -------
    float
        m.

    Examples
    --------
    >>> from sagedu import robots
    >>> round(rotation_length(robots.cogiro()), 3) > 0
    True
    """
    B = np.asarray(robot.B, dtype=float) - np.asarray(robot.center_of_mass, dtype=float)
    return max(float(np.linalg.norm(B, axis=1).max()), 1e-3)


def scaled_stiffness(K: np.ndarray, length: float) -> np.ndarray:
    """``D K D`` with ``D = diag(1, 1, 1, 1/l, 1/l, 1/l)``: every entry in N/m.

    A congruence: by Sylvester's law of inertia it has the same number of negative, zero and
    positive eigenvalues as ``K``. Generic over backends (``length`` is converted exactly).

    Parameters
    ----------
    K : ndarray (6, 6)
    length : float
        :func:`rotation_length`, m.

    Returns
    -------
    ndarray (6, 6)

    Examples
    --------
    >>> scaled_stiffness(np.eye(6), 2.0).diagonal().tolist()
    [1.0, 1.0, 1.0, 0.25, 0.25, 0.25]
    """
    K = np.asarray(K)
    bk = backend_of(K.ravel()[0])
    inv = bk.number(1) / bk.number(length)
    d: list[Any] = [bk.number(1)] * 3 + [inv] * 3
    out = K.copy()
    for i in range(6):
        for j in range(6):
            out[i, j] = K[i, j] * d[i] * d[j]
    return out
