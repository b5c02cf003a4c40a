"""The sign-change bracket of a sampled function: where a monitor (a determinant, ``L0_i -
max_length``) vanishes between two consecutive points of a traced curve or branch.

One rule for every caller (fold curves, length limits, ``det J_FK`` and ``det J_IK`` along
curves, combined singularities): sample ``k`` brackets a zero when the function changes sign
strictly between samples ``k - 1`` and ``k``, or when sample ``k`` is exactly zero. The product
form ``sign(g[k-1]) * sign(g[k]) < 0`` misses the second case (a sample that lands on the zero
is neither positive nor negative), so that a curve traced through a point where, say, some
``L0_i`` equals the limit exactly lost that event. A run of exact zeros reports each of its
samples; a sign change across such a run is reported by its zeros.

The located point of a bracket is the linear interpolation of the samples (the secant's zero):
the start of a Newton refinement on the system with the monitor's equation added.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["sign_brackets", "bracket_fraction", "bracket_point"]


def sign_brackets(values: Any) -> np.ndarray:
    """The samples ``k`` that bracket a zero of a sampled function.

    Parameters
    ----------
    values : array (m,)
        The function at consecutive points (NaN: not a sign, never bracketed).

    Returns
    -------
    ndarray of int
        Increasing indices ``k``: either ``values[k] == 0`` exactly, or ``k >= 1`` and
        ``values[k - 1]``, ``values[k]`` are nonzero of opposite signs.

    Examples
    --------
    >>> sign_brackets([2.0, 1.0, -1.0, -3.0]).tolist()
    [2]
    >>> sign_brackets([1.0, 0.0, -1.0, 0.0, 0.0, 2.0]).tolist()  # each exact zero counted
    [1, 3, 4]
    >>> sign_brackets([0.0, 1.0]).tolist(), sign_brackets([]).tolist()
    ([0], [])
    """
    g = np.asarray(values, dtype=float).ravel()
    if g.size == 0:
        return np.zeros(0, dtype=int)
    s = np.sign(g)  # the signs, not the product of the values: 1e-200 * -1e-200 underflows
    hit = g == 0
    hit[1:] |= s[:-1] * s[1:] < 0
    return np.nonzero(hit)[0]


def bracket_fraction(values: Any, k: int) -> float:
    """Where in ``[k - 1, k]`` the secant of the samples vanishes, as a fraction ``f`` of the
    interval (the zero is near ``point[k - 1] + f (point[k] - point[k - 1])``): 1 when
    ``values[k]`` is exactly zero.

    Parameters
    ----------
    values : array (m,)
    k : int
        A bracket of :func:`sign_brackets`, ``k >= 1``.

    Returns
    -------
    float

    Examples
    --------
    >>> bracket_fraction([1.0, -3.0], 1), bracket_fraction([-2.0, 0.0], 1)
    (0.25, 1.0)
    """
    g = np.asarray(values, dtype=float)
    if g[k] == 0:
        return 1.0
    return float(g[k - 1] / (g[k - 1] - g[k]))


def bracket_point(values: Any, points: Any, k: int) -> np.ndarray:
    """The secant's estimate of the zero bracketed by sample ``k``: ``points[k]`` itself (a
    copy) when ``values[k]`` is exactly zero, else the linear interpolation between
    ``points[k - 1]`` and ``points[k]`` at :func:`bracket_fraction`.

    Parameters
    ----------
    values : array (m,)
    points : array (m, ...)
        What to interpolate (the curve's unknowns, its plane coordinates).
    k : int
        A bracket of :func:`sign_brackets`.

    Returns
    -------
    ndarray

    Examples
    --------
    >>> P = np.array([[0.0, 0.0], [4.0, 8.0]])
    >>> bracket_point([1.0, -3.0], P, 1).tolist(), bracket_point([0.0, 1.0], P, 0).tolist()
    ([1.0, 2.0], [0.0, 0.0])
    """
    g = np.asarray(values, dtype=float)
    P = np.asarray(points)
    if g[k] == 0:
        return np.array(P[k], copy=True)
    f = g[k - 1] / (g[k - 1] - g[k])
    return P[k - 1] + f * (P[k] - P[k - 1])
