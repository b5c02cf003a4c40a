"""The rank of a matrix: one numerical rule, and a proof of its lower bound.

Numerical rank (:func:`numerical_rank`): the number of singular values above ``tol`` times the
largest, with ``tol`` from :func:`rank_rtol` -- :data:`RANK_RTOL` for float64 matrices,
``10^(-dps/2)`` for matrices computed with ``dps`` digits. It is the one rank decision of
sagedu: the classification of singular points (paper sections III and IV, ``rank J`` of eq. 5,
``J_IK`` and ``J_FK`` of eq. 7), the singular roots of a search (section III.A.1), the
minimum-norm Gauss-Newton steps and the plots all call it. A numerical rank is floating-point
evidence (``"numerical"``): a singular value below the threshold may be a small nonzero one.

Proved lower bound (:func:`certified_minor`, :func:`prove_rank`): ``rank M >= r`` holds when
the determinant of some ``r x r`` minor of ``M``, evaluated in ball arithmetic (python-flint),
excludes 0. ``M`` may be evaluated over a box of states: the bound then holds at every state of
the box.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import mpmath
import numpy as np

from sagedu.numbers._backend import get_backend

__all__ = ["RANK_RTOL", "rank_rtol", "singular_values", "numerical_rank", "certified_minor",
           "prove_rank"]

#: Relative threshold of a float64 numerical rank: a singular value at or below ``RANK_RTOL``
#: times the largest counts as zero. Why this value: the matrices it decides on are the scaled
#: Jacobians of sagedu's systems (equations and unknowns divided by their natural sizes), whose
#: float64 entries are accurate to about 1e-13 relative, so a singular value that is zero in
#: exact arithmetic comes out near 1e-13 to 1e-15 of the largest: 1e-10 leaves about three
#: orders of magnitude above that noise. A root that a float64 Newton reaches to a scaled
#: residual of 1e-12 is off the exactly singular point by about as much, which moves a zero
#: singular value by about as much too: still far below. On the other side, the smallest
#: singular value of a state at (scaled) distance ``d`` from a singularity is of order ``d``,
#: so a state within about 1e-10 of one is counted singular: float64 does not decide the rank
#: there (:func:`sagedu.analyses.classify` at higher precision, or the certified fold, does).
#: The symmetric robot turned off its axis, regular with sigma_6 / sigma_1 of 1e-8 to 1e-2,
#: stays regular (tests/test_singularity.py). One rule for all: the singular roots of the
#: searches used 1e-9 until issue 18, and then disagreed with ``classify`` on a root whose
#: ``sigma_17 / sigma_1`` lay between the two.
RANK_RTOL = 1e-10


def rank_rtol(dps: int | None = None) -> float:
    """The relative rank threshold of a matrix computed with ``dps`` digits: :data:`RANK_RTOL`
    for float64 (``dps`` None), ``10^(-dps/2)`` for mpmath (half the digits: a zero singular
    value comes out near ``10^-dps``, a regular one stays far above ``10^(-dps/2)``).

    Parameters
    ----------
    dps : int, optional
        Decimal digits of the computation; None for float64.

    Returns
    -------
    float

    Examples
    --------
    >>> rank_rtol(), rank_rtol(40)
    (1e-10, 1e-20)
    """
    return RANK_RTOL if dps is None else 10.0 ** (-dps / 2)


def singular_values(A: Any, dps: int | None = None) -> np.ndarray:
    """Singular values, largest first, in float64 or in mpmath at ``dps`` digits.

    Parameters
    ----------
    A : array (m, k)
        Float64 or mpmath entries.
    dps : int, optional
        mpmath decimal digits; None for float64 (LAPACK).

    Returns
    -------
    ndarray (min(m, k),)
        Float64, or an object array of mpmath numbers.

    Examples
    --------
    >>> singular_values(np.diag([3.0, 1.0, 2.0])).tolist()
    [3.0, 2.0, 1.0]
    >>> singular_values(np.diag([3.0, 1.0, 2.0]), dps=30)[-1]
    mpf('1.0')
    """
    if dps is None:
        return np.linalg.svd(np.asarray(A, dtype=float), compute_uv=False)
    with mpmath.workdps(dps):
        S = mpmath.svd_r(mpmath.matrix(np.asarray(A).tolist()), compute_uv=False)
        vals = sorted((S[i] for i in range(S.rows)), reverse=True)
        return np.array(vals, dtype=object)


def numerical_rank(sv: Sequence[Any] | np.ndarray, tol: float = RANK_RTOL) -> int:
    """The number of singular values above ``tol`` times the largest (module docstring).

    The one rank decision of sagedu: :func:`sagedu.analyses.classify`, the singular roots
    of the searches, the minimum-norm Gauss-Newton, the plots and the notebooks call it.

    Parameters
    ----------
    sv : sequence of float or mpmath numbers
        Singular values, largest first (:func:`singular_values`).
    tol : float
        Relative threshold (default :data:`RANK_RTOL`; :func:`rank_rtol` for mpmath).

    Returns
    -------
    int

    Examples
    --------
    >>> numerical_rank([2.0, 1.0, 1e-14])
    2
    >>> numerical_rank([])
    0
    """
    top = float(sv[0]) if len(sv) else 0.0
    return int(sum(1 for s in sv if float(s) > tol * top))


def _pivots(A: np.ndarray, r: int) -> tuple[list[int], list[int]]:
    """Rows and columns of an r x r minor of ``A`` likely to be far from singular: Gaussian
    elimination with complete pivoting, r steps (float64)."""
    B = np.array(A, dtype=float)
    rows: list[int] = []
    cols: list[int] = []
    for _ in range(r):
        C = np.abs(B)
        C[rows, :] = -1.0
        C[:, cols] = -1.0
        i, j = np.unravel_index(int(np.argmax(C)), C.shape)
        if C[i, j] <= 0:
            break
        rows.append(int(i))
        cols.append(int(j))
        B = B - np.outer(B[:, j], B[i, :]) / B[i, j]
    return rows, cols


def _equilibrated(A: np.ndarray) -> np.ndarray:
    """Rows, then columns, divided by their largest entry (for choosing pivots)."""
    A = A / np.maximum(np.abs(A).max(axis=1, keepdims=True), 1e-300)
    return A / np.maximum(np.abs(A).max(axis=0, keepdims=True), 1e-300)


def certified_minor(M_arb: Any, A_float: np.ndarray, r: int) -> tuple[Any, list[int], list[int]]:
    """A ball enclosing the determinant of an r x r minor of ``M_arb`` (the minor chosen by
    pivoting on ``A_float``, a float approximation of the same matrix, scaled as the ranks
    are). Returns ``(det_ball, rows, cols)``; ``rank M >= r`` is proved when the ball
    excludes 0. ``M_arb`` may be evaluated over a box of states: the proof then holds at
    every state of the box.

    Parameters
    ----------
    M_arb : array of arb balls (m, k)
    A_float : float array (m, k)
        Chooses the pivots only (any approximation will do: the proof is on ``M_arb``).
    r : int

    Returns
    -------
    det_ball : flint.arb
    rows, cols : list of int

    Examples
    --------
    >>> import flint
    >>> M = np.array([[flint.arb(2), flint.arb(1)], [flint.arb(4), flint.arb(2)]], dtype=object)
    >>> d, rows, cols = certified_minor(M, np.array([[2.0, 1.0], [4.0, 2.0]]), 1)
    >>> float(d.mid()), rows, cols
    (4.0, [1], [0])
    >>> certified_minor(M, np.array([[2.0, 1.0], [4.0, 2.0]]), 2)[0].contains(0)
    True
    """
    import flint

    if r == 0:
        return flint.arb(1), [], []
    rows, cols = _pivots(A_float, r)
    if len(rows) < r:
        return flint.arb(0, math.inf), rows, cols
    ARB = get_backend("arb")
    sub = flint.arb_mat([[ARB.number(M_arb[i, j]) for j in cols] for i in rows])
    return sub.det(), rows, cols


def prove_rank(M_arb: Any, r: int, A_float: np.ndarray | None = None) -> tuple[bool, Any]:
    """Try to prove ``rank M >= r`` (:func:`certified_minor`); the pivots come from
    ``A_float``, or from the equilibrated midpoints of ``M_arb``.

    Parameters
    ----------
    M_arb : array of arb balls (m, k)
    r : int
    A_float : float array (m, k), optional

    Returns
    -------
    proved : bool
        The minor's determinant ball is finite and excludes 0.
    det_ball : flint.arb

    Examples
    --------
    >>> import flint
    >>> M = np.array([[flint.arb(1), flint.arb(0)], [flint.arb(0), flint.arb(1, 2)]],
    ...              dtype=object)
    >>> prove_rank(M, 1)[0], prove_rank(M, 2)[0]
    (True, False)
    """
    ARB = get_backend("arb")
    if A_float is None:
        A_float = _equilibrated(np.vectorize(lambda x: float(ARB.number(x).mid()),
                                             otypes=[float])(M_arb))
    d, _, _ = certified_minor(M_arb, A_float, r)
    return bool(d.is_finite() and not d.contains(0)), d
