"""A traced curve of a plane put in proved pseudo-arclength tubes (issue 21, item 3: the
cross-section curves of :func:`sagedu.analyses.cross_section`).

A curve system ``F(w) = 0`` (one equation short of square, :func:`trace_curve`) closed by the
arclength row is square:

    G(w, sigma) = ( F(w) ;  a . (w - w_ref) - sigma ) = 0,

the system of :mod:`sagedu.continuation._arc_tubes` with the plane's curve for the branch.
Each tube is the parametric Krawczyk test :func:`sagedu.continuation.parametric_krawczyk` of
``G`` over an interval of ``sigma`` (an :class:`sagedu.continuation.ArcTube`): for every
``sigma`` in it, exactly one point of the curve on the hyperplane lies in the tube's box, and
``G_w`` is nonsingular there (``F_w`` of full rank: the curve is a regular arc). The first
tube contains the Kantorovich ball of the curve's first traced point (the square system with
one plane coordinate pinned, :class:`sagedu.systems.Pinned`), each next tube the previous
one's end enclosure: the chain is one connected arc of the true curve from that point.

The interval enclosures of ``F`` and its derivatives over boxes are those of the compiled
kernels (:class:`sagedu.compiled.BoxEvaluator`) of the kinematic system under the curve system
and the pinned rows (linear), :class:`CurveBoxes`: this covers the length-limit curves
(:class:`sagedu.systems.LengthCurve`). A fold curve (Moore-Spence, :class:`FoldCurve`) or a
stability curve has the first derivatives of the kinematic system among its equations, and the
test's second-order terms would need third derivatives, which the kernels do not give: those
curves are not put in tubes here (:func:`curve_boxes` returns None; their evidence stays that
of the float trace and its certified sample points).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagedu.continuation._arc_tubes import ArcTube, Bordered
from sagedu.continuation._corrector import bordered_tangent
from sagedu.continuation._tubes import parametric_krawczyk
from sagedu.continuation._walk import walk
from sagedu.errors import SageduError
from sagedu.evidence import NUMERICAL, PROVED, Evidence
from sagedu.numbers._backend import get_backend
from sagedu.solvers._certify import arb_precision, certify
from sagedu.systems._augmented import Pinned
from sagedu.systems._system import System

__all__ = ["CurveBoxes", "curve_boxes", "CurveTubes", "curve_tubes"]


class CurveBoxes:
    """Interval enclosures over boxes of a curve system made of a kinematic system and pinned
    rows (:class:`sagedu.systems.Pinned`, :class:`sagedu.systems.LengthCurve`), as
    :class:`sagedu.compiled.BoxEvaluator` gives them: ``residual``, ``jacobian``, ``hessian``.

    Parameters
    ----------
    cs : Pinned
        Over a :class:`sagedu.systems.System` (the plane's, alpha among its unknowns).
    jit : bool, optional
    """

    def __init__(self, cs: Any, jit: bool | None = None):
        from sagedu.compiled._interval import box_evaluator

        pins = []
        base = cs
        while isinstance(base, Pinned):
            pins.append((base.k, base.value))
            base = base.base
        if not isinstance(base, System):
            raise TypeError("CurveBoxes needs pinned rows over a kinematic System")
        self.cs, self.base, self.pins = cs, base, pins[::-1]
        self.ev = box_evaluator(base, jit=jit)

    def _pin_rows(self, lo, hi):
        import flint

        from sagedu.compiled._interval import arb_interval

        out = []
        with arb_precision(128):
            for k, v in self.pins:
                out.append(arb_interval(flint.arb(lo[k]) + (flint.arb(hi[k]) - flint.arb(lo[k]))
                                        * flint.arb(0.5, 0.5) - get_backend("arb").number(v)))
        return np.array(out).reshape(-1, 2)

    def residual(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``F`` over the box, rounded outward."""
        flo, fhi = self.ev.residual(lo, hi)
        p = self._pin_rows(lo, hi)
        return np.append(flo, p[:, 0]), np.append(fhi, p[:, 1])

    def jacobian(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``F_w`` over the box (the pinned rows: unit rows)."""
        jlo, jhi = self.ev.jacobian(lo, hi)
        rows = np.zeros((len(self.pins), jlo.shape[1]))
        for i, (k, _) in enumerate(self.pins):
            rows[i, k] = 1.0
        return np.vstack([jlo, rows]), np.vstack([jhi, rows])

    def hessian(self, lo: np.ndarray, hi: np.ndarray) -> tuple:
        """The kinematic system's (the pinned rows are linear)."""
        return self.ev.hessian(lo, hi)


def curve_boxes(cs: Any, jit: bool | None = None) -> CurveBoxes | None:
    """:class:`CurveBoxes` of a curve system, or None when its enclosures are not available
    (a fold or a stability curve: module docstring)."""
    try:
        return CurveBoxes(cs, jit)
    except (TypeError, SageduError):
        return None


def _tight_end(bd: Bordered, tube: ArcTube, w1: np.ndarray, h: float, n: int, cs: Any
               ) -> tuple[np.ndarray, np.ndarray] | None:
    """A tight enclosure of the tube's point at ``sigma = h``: the Krawczyk test of ``G`` at
    the fixed ``sigma = h`` on a small box around the float point ``w1``; when that box lies
    inside the tube's box at ``h`` (where the tube's point is unique), it holds the tube's
    point. Without it the end enclosure of the parametric test (as wide as the tube's
    third-order remainder) would be the next link, and the links would grow along the chain.
    None when the test fails (the caller keeps the parametric enclosure)."""
    sc = cs.unknown_scale(w1)
    try:
        M = np.linalg.inv(bd.matrix(w1) * sc)
        tg = bd.tangent(w1)
    except (SageduError, np.linalg.LinAlgError):
        return None
    got = parametric_krawczyk(bd, np.append(w1, h), sc, M, tg, n, list(range(n)), h, h, h,
                              None, bd.fc_arb)
    if got is None:
        return None
    rad = np.nextafter(got[0] * sc, np.inf)
    c = tube.center_at(h)
    slack = 8 * 2.0 ** -52 * (np.abs(c) + np.abs(w1))
    if not np.all(np.abs(w1 - c) + rad + slack < tube.radii * tube.scale):
        return None
    return w1.copy(), rad


@dataclass
class CurveTubes:
    """A traced curve in proved tubes (:func:`curve_tubes`).

    Attributes
    ----------
    tubes : list of ArcTube
        Linked, from the certified first point.
    length : float
        The arclength asked (scaled units of the first point), the float trace's.
    reached : float
        The arclength the tubes cover.
    inside : int
        How many of the traced points checked a tube contains (decided in mpmath,
        :meth:`sagedu.continuation.ArcTube.contains`).
    points : int
        The traced points checked.
    stopped : str
    seconds : float
    """

    tubes: list = field(default_factory=list)
    length: float = 0.0
    reached: float = 0.0
    inside: int = 0
    points: int = 0
    stopped: str = ""
    seconds: float = 0.0

    @property
    def evidence(self) -> Evidence:
        """``"proved"`` when the tubes cover the whole traced arclength; else
        ``"numerical"`` (the part covered is still proved, ``reached``)."""
        return PROVED if self.tubes and self.reached >= self.length else NUMERICAL

    def to_dict(self) -> dict:
        """The JSON's ``"followed"``."""
        return {"evidence": self.evidence, "tubes": len(self.tubes), "seconds": self.seconds,
                "arclength": self.length, "covered": self.reached,
                "points_inside": self.inside, "points": self.points, "stopped": self.stopped}


def curve_tubes(cs: Any, W: Any, coords: tuple = (0, 1), *, boxes: CurveBoxes | None = None,
                step: float = 1e-3, max_step: float = 0.1, min_step: float = 1e-9,
                max_tubes: int = 20_000, check_points: int = 40) -> CurveTubes:
    """Put a traced curve (:func:`trace_curve`'s points ``W``) in proved pseudo-arclength
    tubes, from its first point over the float trace's arclength (module docstring).

    Parameters
    ----------
    cs : curve system
        With enclosures (:func:`curve_boxes`).
    W : array (m, n)
        The traced points, in order.
    coords : (int, int)
        The plane's columns (the first point is certified with the one along which the curve
        moves most pinned).
    boxes : CurveBoxes, optional
    step, max_step, min_step : float
        Arclength steps (scaled).
    max_tubes : int
    check_points : int
        Count how many of that many traced points (spread along the trace) a tube contains
        (mpmath, 50 digits; a diagnostic: the float points are within float64 accuracy of the
        curve, not on it); 0: none.

    Returns
    -------
    CurveTubes

    Raises
    ------
    sagedu.errors.ConvergenceError
        The first point could not be certified.
    """
    from sagedu.compiled._interval import arb_interval
    from sagedu.errors import ConvergenceError

    t_start = time.perf_counter()
    W = np.asarray(W, dtype=float)
    boxes = boxes or CurveBoxes(cs)
    out = CurveTubes(points=len(W))
    w0 = W[0]
    s0 = cs.unknown_scale(w0)
    seg = np.diff(W, axis=0) / s0
    out.length = float(np.sum(np.linalg.norm(seg, axis=1)))
    d = np.abs(W[1, list(coords)] - W[0, list(coords)]) if len(W) > 1 else np.array([0, 1])
    c = coords[int(np.argmax(d))]
    cert = certify(Pinned(cs, c, float(w0[c])), w0)
    if not cert.certified:
        raise ConvergenceError("the curve's first point could not be certified")
    with arb_precision(128):
        import flint

        r = flint.arb(cert.existence_radius)
        ends = np.array([arb_interval(flint.arb(float(cert.center[k])) + flint.arb(0, 1) * r
                                      * flint.arb(float(cert.scale[k])))
                         for k in range(len(w0))])
    mid = 0.5 * ends[:, 0] + 0.5 * ends[:, 1]
    link0 = (mid, np.nextafter(np.maximum(ends[:, 1] - mid, mid - ends[:, 0]), np.inf))
    J0 = np.asarray(cs.jacobian(w0), dtype=float) * s0
    guide = (W[1] - W[0]) / s0 if len(W) > 1 else None
    t_u = bordered_tangent(J0, guide if guide is not None else np.eye(len(w0))[0])
    if guide is not None and t_u @ guide < 0:
        t_u = -t_u
    n = len(w0)
    ucols = list(range(n))

    def advance(s, s_new, state):
        link, t_u = state
        h = s_new - s
        a = t_u / s0
        w_ref = link[0].copy()
        bd = Bordered(boxes, boxes.cs, a, w_ref)
        lo_b, hi_b = bd.row(np.append(link[0] - link[1], 0.0),
                            np.append(link[0] + link[1], 0.0))
        if not hi_b < 0.25 * h:
            return None
        pm = 0.5 * (lo_b + h)
        wm = bd.correct(w_ref + pm * s0 * t_u, pm)
        if wm is None:
            return None
        sc = cs.unknown_scale(wm)
        try:
            M = np.linalg.inv(bd.matrix(wm) * sc)
            tg = bd.tangent(wm)
        except (SageduError, np.linalg.LinAlgError):
            return None
        if not (np.isfinite(M).all() and np.isfinite(tg).all()):
            return None
        got = parametric_krawczyk(bd, np.append(wm, pm), sc, M, tg, n, ucols, lo_b, h, pm,
                                  link, bd.fc_arb, link_at=(lo_b, hi_b))
        if got is None:
            return None
        radii, width, contraction, end, kappa = got
        w1 = bd.correct(wm + (h - pm) * tg + 0.5 * (h - pm) ** 2 * kappa, h)
        if w1 is None:
            return None
        try:
            t_new = bordered_tangent(np.asarray(cs.jacobian(w1), dtype=float) * s0, t_u)
        except (SageduError, np.linalg.LinAlgError):
            return None
        out.tubes.append(ArcTube(float(s), float(lo_b), float(h), w_ref, a.copy(), wm.copy(),
                                 tg.copy(), kappa.copy(), radii.copy(), sc.copy(),
                                 float(width), float(contraction),
                                 (link[0].copy(), link[1].copy()),
                                 (end[0].copy(), end[1].copy()), (math.nan, math.nan)))
        grow = 2.0 if contraction < 0.25 else 1.5 if contraction < 0.5 else 1.2
        return (_tight_end(bd, out.tubes[-1], w1, h, n, cs) or (end[0], end[1]), t_new), grow

    done = walk(advance, (link0, t_u), 0.0, out.length, float(min(step, out.length)),
                h_min=min_step, h_max=max_step, max_steps=max_tubes)
    out.reached = float(done.t)  # type: ignore[arg-type]
    out.stopped = {"reached": "the traced arclength covered",
                   "step below h_min": "step below min_step (no tube proved there)",
                   "max_steps": f"max_tubes = {max_tubes} reached"}.get(done.stopped,
                                                                        done.stopped)
    if check_points and out.tubes:
        k = 0
        picks = sorted(set(np.linspace(0, len(W) - 1, min(check_points, len(W))).round()
                           .astype(int).tolist()))
        out.points = len(picks)
        for w in W[picks]:
            for j in range(max(0, k - 2), len(out.tubes)):
                if out.tubes[j].contains(w):
                    out.inside += 1
                    k = j
                    break
    out.seconds = time.perf_counter() - t_start
    return out
