"""The pseudo-arclength corrector: one Newton-chord iteration on the bordered system, shared by
:func:`sagedu.continuation.follow_arclength` (a branch through folds, one parameter free) and
:func:`sagedu.continuation.trace_curve` (a curve of a system one equation short of square).

In scaled unknowns ``z = y / s`` (``s`` the unknowns' scales) and scaled equations ``F / e``, a
step of length ``h`` from a point ``z0`` with unit tangent ``t`` predicts ``zp = z0 + h t``
and corrects on the bordered system (Keller's pseudo-arclength condition)::

    F(z) / e = 0,        t . (z - zp) = 0,

whose Jacobian ``A = [J_z ; t]`` (``J_z = J s / e``) is regular at a regular point of the curve
and at a simple fold of the branch alike: the fold is passed without special handling. ``A``
is computed once per step (a chord method): at the predicted point for ``follow_arclength``
(the matrix ``jacobian`` argument), at the previous point for ``trace_curve`` (the ``matrix``
argument, built from the Jacobian it already has for the tangent). The iteration stops when
the update is below ``1e-11`` and the residual below ``1e-8`` in every component (scaled), or
after ``max_iter`` iterations (a refused step: the caller halves ``h``).

The compiled twin :func:`sagedu.compiled._jitcore.arclength_step` (numba, used by
``follow_arclength`` where its kernels apply) is the same algorithm written out in loops: the
predictor ``y / s + h t``, ``A`` at the predicted point (LU-factored once), at most 10 chord
iterations, the same two tolerances, the same acceptance (every ``L0``, ``Fx`` > 0) and the
same step halving; then :func:`bordered_tangent` at the new point.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sagedu.errors import SageduError

__all__ = ["Correction", "correct", "bordered_tangent", "null_vector", "STEP_TOL",
           "RESIDUAL_TOL"]

#: The corrector has converged when every component of the update (scaled unknowns) is below
#: this ...
STEP_TOL = 1e-11
#: ... and every scaled residual below this.
RESIDUAL_TOL = 1e-8


@dataclass(frozen=True)
class Correction:
    """The result of :func:`correct`.

    Attributes
    ----------
    z : ndarray
        The last iterate (scaled unknowns).
    converged : bool
        Both tolerances met; False also when an evaluation or the linear solve failed.
    iterations : int
        The index (from 0) of the last iteration run: the step controls of the callers grow
        ``h`` after a quick convergence.
    """

    z: np.ndarray
    converged: bool
    iterations: int


def correct(residual: Callable[[np.ndarray], np.ndarray], z_pred: np.ndarray,
            t: np.ndarray, *, matrix: np.ndarray | None = None,
            jacobian: Callable[[np.ndarray], np.ndarray] | None = None, max_iter: int = 10,
            solve: Callable[[np.ndarray, np.ndarray], np.ndarray] = np.linalg.solve
            ) -> Correction:
    """Correct the predicted point ``z_pred`` onto the curve, orthogonally to ``t`` (module
    docstring).

    Parameters
    ----------
    residual : callable
        ``z -> F(z s) / e``, the scaled residual (float array); a
        :class:`sagedu.errors.SageduError` ends the correction (not converged).
    z_pred : array
        The predicted point ``z0 + h t``.
    t : array
        The unit tangent of the step (scaled).
    matrix : array, optional
        The bordered matrix ``[J_z ; t]``, given.
    jacobian : callable, optional
        Else ``z -> J_z`` (scaled), evaluated once, at ``z_pred``, and bordered by ``t``.
    max_iter : int
    solve : callable
        ``(A, b) -> x``; ``numpy.linalg.solve`` by default (a ``LinAlgError`` ends the
        correction).

    Returns
    -------
    Correction

    Examples
    --------
    The unit circle ``x^2 + y^2 = 1`` from the point ``(1, 0)`` along its tangent ``(0, 1)``:

    >>> F = lambda z: np.array([z @ z - 1.0])
    >>> J = lambda z: 2.0 * z[None, :]
    >>> c = correct(F, np.array([1.0, 0.1]), np.array([0.0, 1.0]), jacobian=J)
    >>> c.converged, bool(abs(c.z @ c.z - 1) < 1e-12), float(c.z[1])
    (True, True, 0.1)
    """
    if (matrix is None) == (jacobian is None):
        raise ValueError("give the bordered matrix or the Jacobian, not both")
    z = np.array(z_pred, dtype=float, copy=True)
    A = matrix
    it = 0
    for it in range(max_iter):  # noqa: B007 (returned)
        try:
            F = np.asarray(residual(z), dtype=float)
            if A is None:
                A = np.vstack([jacobian(z), t])  # type: ignore[misc]
        except SageduError:
            return Correction(z, False, it)
        G = np.concatenate([F, [t @ (z - z_pred)]])
        try:
            dz = solve(A, -G)
        except np.linalg.LinAlgError:
            return Correction(z, False, it)
        z = z + dz
        if not np.all(np.isfinite(z)):
            return Correction(z, False, it)
        if np.max(np.abs(dz)) < STEP_TOL and np.max(np.abs(F)) < RESIDUAL_TOL:
            return Correction(z, True, it)
    return Correction(z, False, it)


def bordered_tangent(Jz: np.ndarray, prev: np.ndarray) -> np.ndarray:
    """The unit null vector of ``Jz`` (one row short of square), oriented along ``prev``: the
    solution of ``[Jz ; prev] t = e_last``, normalised.

    Parameters
    ----------
    Jz : array (m, m + 1)
        The (scaled) Jacobian at the point.
    prev : array (m + 1,)
        The previous tangent (or any vector not orthogonal to the new one).

    Returns
    -------
    ndarray (m + 1,)

    Raises
    ------
    numpy.linalg.LinAlgError
        The bordered matrix is singular.

    Examples
    --------
    >>> bordered_tangent(np.array([[1.0, 1.0]]), np.array([0.0, -1.0])).round(6).tolist()
    [0.707107, -0.707107]
    """
    A = np.vstack([Jz, prev])
    rhs = np.zeros(A.shape[0])
    rhs[-1] = 1.0
    t = np.linalg.solve(A, rhs)
    return t / np.linalg.norm(t)


def null_vector(A: np.ndarray) -> np.ndarray:
    """The right singular vector of the smallest singular value of ``A`` (unit; its sign is
    the SVD's).

    Examples
    --------
    >>> np.abs(null_vector(np.array([[1.0, 1.0]]))).round(6).tolist()
    [0.707107, 0.707107]
    """
    return np.linalg.svd(A)[2][-1]
