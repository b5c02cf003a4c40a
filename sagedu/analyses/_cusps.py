"""Cusps of the fold curves of a cross-section: where a traced *sing* curve turns back in the
plane of poses (the cusp of its projection), located on a fine trace nearby.

At a cusp the IK has two more solutions inside a thin wedge than outside; the two outer sheets
of the wedge have the same sign of ``det J_IK`` and can be joined around the cusp point
(:func:`sagedu.analyses.around_cusp`, a path of :func:`sagedu.analyses.ik_path`). A cusp point
here is a traced float point (``"numerical"``), to the traced points' spacing.
"""

from __future__ import annotations

import math

import numpy as np

from sagedu.analyses._cross_sections import CrossSection
from sagedu.continuation._curves import trace_curve
from sagedu.errors import SageduError
from sagedu.evidence import NUMERICAL

__all__ = ["fold_cusps", "CUSP_CHORD"]


#: Chord tolerance (m) of the fold curves that :func:`sagedu.analyses.ik_path` traces for
#: their cusps.
CUSP_CHORD = 1e-4


def fold_cusps(section: CrossSection, spread: float = 1e-3, refine: bool = True) -> list[dict]:
    """The cusps of a cross-section's fold curves: where a traced *sing* curve turns back in
    the plane (its ``"cusp"`` events).

    At a cusp the fold curve is smooth in the state space but its tangent there is the null
    vector of ``J_IK`` (no component in the plane), so its projection on the plane stops and
    turns back: two pieces of the sing curve leave the point in the same direction and bound a
    thin wedge, in which the IK has two more solutions than outside (three sheets over the
    wedge, one outside, locally). The two outer sheets have the same sign of ``det J_IK``
    and are joined around the cusp point (:func:`sagedu.analyses.around_cusp`).

    Parameters
    ----------
    section : CrossSection
        From :func:`sagedu.analyses.cross_section` (its curves may be traced with a coarse
        chord).
    spread : float
        Distance (m) from the cusp point at which the wedge's axis is measured.
    refine : bool
        Trace the fold curve again near each cusp (:func:`sagedu.continuation.trace_curve`
        with its default
        chord, in a box of half-width ``spread`` or more) and locate the cusp on that trace.

    Returns
    -------
    list of dict
        One per cusp: ``curve`` (index in ``section.curves``), ``point`` (the plane's two
        coordinates: the traced point where the plane steps are shortest, the cusp point to
        the traced points' spacing there), ``axis`` (unit vector in the plane along which the
        wedge opens), ``state`` (the IK state there, as :meth:`sagedu.continuation.Curve.state`),
        ``evidence`` (``"numerical"``: a traced float point).

    Examples
    --------
    See :func:`sagedu.analyses.ik_path` (MARIONET-CRANE's cusp at ``z_g = 1``,
    ``tests/test_workspace_paths.py``).
    """
    out: list[dict] = []
    for k, c in enumerate(section.curves):
        if c.kind != "sing":
            continue
        for e in c.events:
            if e.kind != "cusp":
                continue
            W = c.w
            j, axis = _cusp_on(W[:, :2], e.index, spread)
            if refine:
                half = max(spread, 4 * float(np.max(np.linalg.norm(
                    W[max(j - 1, 0):j + 2, :2] - W[j, :2], axis=1))))
                a, b = W[j, :2]
                try:
                    fine, _, _ = trace_curve(c.system, W[j], (a - half, a + half, b - half,
                                                              b + half))
                except SageduError:
                    fine = W[:0]
                P = fine[:, :2]
                d = np.diff(P, axis=0)
                turns = np.nonzero(np.einsum("ij,ij->i", d[:-1], d[1:]) < 0)[0] + 1
                if len(turns):
                    i = int(turns[np.argmin(np.linalg.norm(P[turns] - W[j, :2], axis=1))])
                    W = fine
                    j, axis = _cusp_on(P, i, spread)
            if any(math.dist(q["point"], W[j, :2]) < 1e-6 for q in out):
                continue  # the same cusp, on a curve traced twice
            y, _ = c.system.split(W[j])
            out.append({"curve": k, "point": tuple(float(v) for v in W[j, :2]),
                        "axis": tuple(float(v) for v in axis), "state": c.system.aug.state(y),
                        "evidence": NUMERICAL})
    return out


def _cusp_on(P: np.ndarray, index: int, spread: float) -> tuple[int, np.ndarray]:
    """The point of the polyline ``P`` nearest a turn back at ``index`` (shortest steps on
    both sides) and the unit axis along which its two sides leave it."""
    m = len(P)
    step = np.r_[np.inf, np.linalg.norm(np.diff(P, axis=0), axis=1), np.inf]
    lo, hi = max(index - 2, 1), min(index + 2, m - 2)
    j = min(range(lo, hi + 1), key=lambda i: step[i] + step[i + 1]) if lo <= hi else index
    d = np.linalg.norm(P - P[j], axis=1)
    ends = []
    for way in (-1, 1):
        i = j
        while 0 < i < m - 1 and d[i] < spread:
            i += way
        ends.append((P[i] - P[j]) / max(d[i], 1e-300))
    axis = ends[0] + ends[1]
    return j, axis / max(float(np.linalg.norm(axis)), 1e-300)

