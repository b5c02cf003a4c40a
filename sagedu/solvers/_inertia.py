"""The inertia of a symmetric matrix, proved in ball arithmetic.

The inertia of a real symmetric matrix ``K`` is the number of its negative, zero and positive
eigenvalues. Sylvester's law of inertia: a congruence ``P K P^T`` (``P`` nonsingular) keeps it.
A symmetric factorisation ``P K P^T = L D L^T`` with ``L`` unit lower triangular is such a
congruence, so the inertia of ``K`` is the count of the signs of the diagonal ``D``.

**Proved.** The factorisation is run in arb on balls that contain the true ``K``: every
pivot ``d_k`` is then a ball that contains the true pivot of *every* symmetric matrix in the
balls (arb's inclusion property, operation by operation). When no pivot ball contains zero,
the signs are the same for all of them, and so is the inertia: a theorem about the true
``K``. A pivot ball that contains zero leaves the inertia undecided (the matrix is, or may be,
singular to the precision of its balls: near a fold); the answer then says so.

The order of elimination (a symmetric permutation ``P``) only decides whether the proof
succeeds, not what it proves: it is chosen on the midpoints in float64, largest remaining
diagonal in absolute value first (diagonal pivoting), which keeps the pivots away from zero
for a well-conditioned ``K`` of any inertia except where every remaining diagonal entry is
near zero; then the arb run follows that order.

The balls are symmetrised first: ``(K + K^T)/2`` entry by entry contains the true ``K`` when
``K`` is symmetric and both ``K_ij`` and ``K_ji`` contain its entry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagedu.evidence import NUMERICAL, PROVED, Evidence
from sagedu.numbers._backend import get_backend

__all__ = ["Inertia", "ldl_inertia", "eigenvalue_enclosures"]


@dataclass(frozen=True)
class Inertia:
    """The signs of the pivots of ``P K P^T = L D L^T`` (module docstring).

    Attributes
    ----------
    negative, positive : int
        Pivots proved negative, positive.
    undecided : int
        Pivots whose ball contains zero (then nothing is proved about the inertia).
    pivots : list of (float, float)
        Each pivot's enclosure ``(lower, upper)``, in elimination order.
    order : list of int
        The elimination order (the permutation ``P``).

    Examples
    --------
    >>> import flint
    >>> inertia = ldl_inertia([[flint.arb(2), flint.arb(1)], [flint.arb(1), flint.arb(-3)]])
    >>> inertia.negative, inertia.positive, inertia.evidence
    (1, 1, 'proved')
    """

    negative: int
    positive: int
    undecided: int
    pivots: list = field(repr=False)
    order: list = field(repr=False)

    @property
    def decided(self) -> bool:
        """Whether every pivot's sign is proved."""
        return self.undecided == 0

    @property
    def evidence(self) -> Evidence:
        """``"proved"`` when every pivot's sign is proved, ``"numerical"`` otherwise."""
        return PROVED if self.decided else NUMERICAL


def _mid(x) -> float:
    return float(x.mid()) if hasattr(x, "mid") else float(x)


def _bounds(x) -> tuple[float, float]:
    """A ball's ends as floats rounded outward (never to nearest: half an ulp inside is not
    a bound)."""
    import flint

    if not x.is_finite():
        return (-math.inf, math.inf)
    lo, hi = x.lower(), x.upper()
    a, b = float(lo), float(hi)
    if flint.arb(a) > lo:
        a = math.nextafter(a, -math.inf)
    if flint.arb(b) < hi:
        b = math.nextafter(b, math.inf)
    return (a, b)


def _pivot_order(Kf: np.ndarray) -> list[int]:
    """Diagonal pivoting on the float64 midpoints: the order only, no claim."""
    A = np.array(Kf, dtype=float)
    left = list(range(A.shape[0]))
    order = []
    while left:
        k = max(left, key=lambda i: abs(A[i, i]))
        order.append(k)
        left.remove(k)
        d = A[k, k]
        if d != 0 and np.isfinite(d):
            col = A[:, k].copy()
            for i in left:
                A[i, left] -= col[i] * col[left] / d
    return order


def ldl_inertia(K: Any) -> Inertia:
    """The inertia of the symmetric matrix enclosed by the balls ``K``, proved (module
    docstring).

    Parameters
    ----------
    K : (m, m) array of arb balls, floats or mpmath numbers
        Balls that contain a symmetric matrix (floats and mpmath numbers are taken as exact).

    Returns
    -------
    Inertia
        ``evidence == "proved"`` when every pivot's sign is proved; then ``negative`` is the
        number of negative eigenvalues of every symmetric matrix in the balls.

    Examples
    --------
    A diagonal with one negative entry, and one whose ball contains zero:

    >>> import flint
    >>> ldl_inertia([[1.0, 0.0], [0.0, -1.0]]).negative
    1
    >>> i = ldl_inertia([[flint.arb(1), 0], [0, flint.arb(0, 1e-3)]])
    >>> i.undecided, i.evidence
    (1, 'numerical')
    """
    ARB = get_backend("arb")
    A = np.array(K, dtype=object)
    m = A.shape[0]
    S = np.empty((m, m), dtype=object)
    for i in range(m):
        for j in range(m):
            S[i, j] = (ARB.number(A[i, j]) + ARB.number(A[j, i])) / 2
    order = _pivot_order(np.vectorize(_mid, otypes=[float])(S))
    P = S[np.ix_(order, order)]
    neg = pos = und = 0
    pivots = []
    for k in range(m):
        d = P[k, k]
        pivots.append(_bounds(d))
        if d > 0:
            pos += 1
        elif d < 0:
            neg += 1
        else:
            # the sign of this pivot is not proved; the rest of the elimination would divide
            # by a ball containing zero, so the remaining pivots are undecided too
            und += m - k
            pivots.extend((-np.inf, np.inf) for _ in range(k + 1, m))
            break
        for i in range(k + 1, m):
            f = P[i, k] / d
            for j in range(k + 1, m):
                P[i, j] = P[i, j] - f * P[k, j]
    return Inertia(neg, pos, und, pivots, order)


def eigenvalue_enclosures(K: Any) -> list[tuple[float, float]] | None:
    """Enclosures of the eigenvalues of the symmetric matrix in the balls ``K``, ascending.

    arb's rigorous eigenvalue enclosure (python-flint ``acb_mat.eig``, Rump's method, for
    clustered eigenvalues too) of the symmetrised balls; the real part of each ball, rounded
    outward to floats (the eigenvalues of a symmetric matrix are real).

    Parameters
    ----------
    K : (m, m) array of arb balls, floats or mpmath numbers

    Returns
    -------
    list of (float, float) or None
        ``None`` when arb cannot isolate the eigenvalues (it then proves nothing).

    Examples
    --------
    >>> [tuple(round(v, 9) for v in e) for e in eigenvalue_enclosures([[2.0, 0.0], [0.0, -1.0]])]
    [(-1.0, -1.0), (2.0, 2.0)]
    """
    import flint

    ARB = get_backend("arb")
    A = np.array(K, dtype=object)
    m = A.shape[0]
    rows = [[(ARB.number(A[i, j]) + ARB.number(A[j, i])) / 2 for j in range(m)]
            for i in range(m)]
    try:
        ev = flint.acb_mat(flint.arb_mat(rows)).eig(multiple=True)
    except (ValueError, ArithmeticError):
        return None
    out = []
    for e in ev:
        if not e.is_finite():
            return None
        out.append(_bounds(e.real))
    return sorted(out)
