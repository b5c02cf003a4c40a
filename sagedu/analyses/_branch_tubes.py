"""A followed branch proved: its float continuation covered by Krawczyk tubes, piece by piece.

:func:`sagedu.analyses.follow_to_ends` follows each FK solution's branch by float
pseudo-arclength (:func:`sagedu.continuation.follow_arclength`), through its folds; here that
branch is made a theorem where the tubes succeed. The float branch is cut at its folds into
*monotone segments* (the parameter moves one way between two turns: ``L0^1`` decreases from the
start to the first fold, increases on the partner branch to the second...). Each segment is
followed again in **parameter tubes** (:func:`sagedu.continuation.follow_tubes`, the
parametric Krawczyk test with the compiled interval kernels of :mod:`sagedu.compiled`): from
the segment's first point (certified, Kantorovich) to its last parameter value, or, where the
segment ends at a fold, until the steps shrink next to it (within about 1e-12 of the fold:
``J_FK`` becomes singular there and no parameter tube can pass). For every parameter value of
a segment's tubes exactly one root lies in each tube's box and consecutive tubes hold the same
root: the segment is one branch, which the float continuation cannot have left for another.

**Through a fold** the parameter is not a coordinate of the branch. Where the parameter tubes
came within 1e-6 of the fold, **arclength tubes** (:func:`sagedu.continuation.
follow_arclength_tubes`: the parameter an unknown, the pseudo-arclength row closing the system)
go from the certified root at the float point before the turn through it, until the parameter
is past the next segment's first point (piece ``"arc tubes"``). The piece is proved when it is
*linked* at both ends: that starting root's Kantorovich ball lies in the previous segment's
parameter tube at its parameter value (so it is that tube's root), and the root where the next
segment's tubes start lies in one of its tubes (:func:`ball_in_arc`): the chain from the start
through the fold to the next segment is then one connected branch, the partner branch a
theorem. The certified fold (Moore-Spence) is placed on it when its enclosure lies in one of
the arclength tubes (``fold_on_branch``): the branch is proved to reach that fold
(:meth:`FollowedBranch.upto`), the claim behind a *pair* (:func:`sagedu.analyses.same_fold`).
Otherwise (the parameter tubes stopped farther, or the arclength tubes failed), and for a part
the tubes did not reach within their budget (``max_tubes``), the piece is the float
continuation's (``"numerical"``).

:class:`FollowedBranch` records the pieces (:class:`TubePiece`), how many tubes, how long; its
:attr:`~FollowedBranch.evidence` is ``"proved"`` only where every piece of the branch is
proved (:func:`sagedu.evidence.weakest`), and :meth:`FollowedBranch.upto` says what backs the
branch up to a given fold (the first: the end; the later ones: the partner chain).

Measured on COGIRO (8 cables, the FK system of 30 unknowns plus ``L0^1``, above-anchors
model; the compiled kernels, 2 shared cores): one Krawczyk test about 7 ms (the interval
residual, Jacobian and second derivatives over a box: 0.3 ms of it); the branch of the
FK solution at the IK pose from ``L0^1 = 10.489`` to 4.5e-12 before its first fold at 3.6948
in 4,144 tubes (7,977 tests), 59 s; the float continuation takes about 250 steps there.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagedu.continuation._arc_tubes import follow_arclength_tubes
from sagedu.continuation._tubes import TubeBranch, follow_tubes
from sagedu.errors import SageduError
from sagedu.evidence import NUMERICAL, PROVED, Evidence, weakest

__all__ = ["TubePiece", "FollowedBranch", "prove_branch", "followed_summary", "ball_in_arc"]


@dataclass
class TubePiece:
    """One piece of a followed branch and what backs it.

    Attributes
    ----------
    kind : str
        ``"tubes"`` (parameter tubes, proved), ``"fold"`` (through a fold: the float
        continuation from the last tube before it to the next segment's first point),
        ``"float"`` (a part the tubes did not reach: budget or a failed test).
    p_from, p_to : float
        The parameter's range of the piece, in the order followed.
    segment : int
        The monotone segment (0: from the start to the first fold; ``k``: after fold ``k``).
    tubes : int
        Tubes of the piece (0 for a float piece).
    tests : int
        Krawczyk tests run.
    seconds : float
    stopped : str
        Why the tubes stopped (:attr:`sagedu.continuation.TubeBranch.stopped`) or what the
        float piece is.
    tube_branch : TubeBranch or ArcTubeBranch or None
        The tubes themselves (``kind == "tubes"`` or ``"arc tubes"``).
    linked_in, linked_out : bool
        (``"arc tubes"``) The chain is linked to the previous segment (the certified root
        where it starts lies in that segment's parameter tube there) and to the next (the
        certified root where the next segment's tubes start lies in one of its tubes,
        :func:`ball_in_arc`).
    fold_on_branch : bool
        (``"arc tubes"``) The certified fold's enclosure lies in one of its tubes: the fold is
        the point of this branch there (uniqueness in the tube).
    """

    kind: str
    p_from: float
    p_to: float
    segment: int
    tubes: int = 0
    tests: int = 0
    seconds: float = 0.0
    stopped: str = ""
    tube_branch: Any = None
    linked_in: bool = False
    linked_out: bool = False
    fold_on_branch: bool = False

    @property
    def linked(self) -> bool:
        """Linked at both ends."""
        return self.linked_in and self.linked_out

    @property
    def evidence(self) -> Evidence:
        """``"proved"`` for parameter tubes, and for arclength tubes through a fold that are
        linked at both ends (one connected curve from the previous segment's tubes to the
        next's: the branch after the turn is the same); else ``"numerical"``. Where the
        parameter turns inside them is the certified fold's claim (``fold_on_branch``), not
        this one's."""
        if self.kind == "tubes":
            return PROVED if self.tubes > 0 else NUMERICAL
        if self.kind == "arc tubes" and self.linked and self.tube_branch is not None:
            return PROVED if self.tube_branch.evidence == PROVED else NUMERICAL
        return NUMERICAL

    def to_dict(self) -> dict:
        """JSON-ready: ``kind``, ``from``, ``to``, ``segment``, ``tubes``, ``tests``,
        ``seconds``, ``stopped``, ``evidence``."""
        d = {"kind": self.kind, "from": self.p_from, "to": self.p_to,
             "segment": self.segment, "tubes": self.tubes, "tests": self.tests,
             "seconds": self.seconds, "stopped": self.stopped, "evidence": self.evidence}
        if self.kind == "arc tubes":
            d.update(linked_in=self.linked_in, linked_out=self.linked_out,
                     fold_on_branch=self.fold_on_branch)
        return d


@dataclass
class FollowedBranch:
    """How a branch was followed (:func:`prove_branch`).

    Attributes
    ----------
    pieces : list of TubePiece
        In the order followed, covering the float branch from its start to its end.
    segments : int
        Monotone segments of the branch (its folds plus one).
    seconds : float
    returns : str or None
        Where the branch came back to the starting value at a known solution
        (``prove_branch``'s ``returns``): ``"proved"`` when that solution's certified ball
        lies in the last tube there (it is the branch's point), else ``"numerical"``.
    """

    pieces: list[TubePiece] = field(default_factory=list)
    segments: int = 0
    seconds: float = 0.0
    returns: Evidence | None = None

    @property
    def chain_evidence(self) -> Evidence:
        """What backs the partner chain: the whole branch's evidence, and, where the branch
        comes back to the starting value, that the solution it reaches there is the one
        named (its certified ball inside the last tube there, :attr:`returns`)."""
        if self.returns is None:
            return self.evidence
        return weakest(self.evidence, self.returns)

    @property
    def tubes(self) -> int:
        """Tubes in all."""
        return sum(p.tubes for p in self.pieces)

    @property
    def evidence(self) -> Evidence:
        """``"proved"`` when every piece is proved (the whole branch, through its folds, is
        one branch), else ``"numerical"``."""
        return weakest(*(p.evidence for p in self.pieces)) if self.pieces else NUMERICAL

    def upto(self, fold: int) -> Evidence:
        """What backs that the branch from its start reaches its fold number ``fold`` (1:
        the first): ``"proved"`` when every piece before that fold is, and the fold's
        certified enclosure lies in the arclength tubes through it (``fold_on_branch``)."""
        before = [p for p in self.pieces if p.segment < fold - 1 or
                  (p.segment == fold - 1 and p.kind in ("tubes", "float"))]
        at = [p for p in self.pieces if p.segment == fold - 1 and p.kind in ("fold",
                                                                             "arc tubes")]
        if not before or not at:
            return NUMERICAL
        reach = PROVED if at[0].fold_on_branch and at[0].linked_in else NUMERICAL
        return weakest(reach, *(p.evidence for p in before))

    def to_dict(self) -> dict:
        """The ``"followed"`` entry of ``sagedu fold --json``: ``evidence``, ``tubes``,
        ``seconds``, ``segments``, ``returns``, ``pieces`` (:meth:`TubePiece.to_dict`)."""
        return {"evidence": self.evidence, "tubes": self.tubes, "seconds": self.seconds,
                "segments": self.segments, "returns": self.returns,
                "pieces": [p.to_dict() for p in self.pieces]}


def followed_summary(branch: Any, followed: FollowedBranch | None) -> dict:
    """The ``"followed"`` entry of a branch: ``followed``'s :meth:`FollowedBranch.to_dict`, or
    for a branch followed by the float continuation only (``certified=False``)
    ``{"evidence": "numerical", "tubes": 0, "seconds": <the float continuation's>,
    "segments": ..., "pieces": []}``."""
    if followed is not None:
        return followed.to_dict()
    return {"evidence": NUMERICAL, "tubes": 0, "seconds": float(branch.seconds),
            "segments": len(branch.folds) + 1, "returns": None, "pieces": []}


def _turned(mid: np.ndarray, rad: np.ndarray, ref: np.ndarray, angles: Sequence[int]
            ) -> tuple[np.ndarray, np.ndarray]:
    """``mid`` with its angle coordinates shifted by whole turns next to ``ref``'s (the
    systems are exactly 2 pi-periodic in roll, pitch and yaw), the rounding of the shift
    added to ``rad``."""
    if not len(angles):
        return mid, rad
    mid, rad = mid.copy(), rad.copy()
    for j in angles:
        k = round((ref[j] - mid[j]) / (2 * np.pi))
        if k:
            mid[j] = mid[j] + k * 2 * np.pi
            rad[j] = rad[j] + 4 * np.spacing(abs(mid[j]) + abs(k) * 7.0)
    return mid, rad


def ball_in_arc(arc: Any, mid: np.ndarray, rad: np.ndarray, margin: float = 0.99,
                angles: Sequence[int] = ()) -> int | None:
    """A tube of an arclength chain whose box holds the whole ball ``mid +- rad`` (augmented
    unknowns, the parameter at ``arc.kp``), or None.

    For a ball, ``sigma = a . (y - origin)`` ranges over ``a . (mid - origin) +- delta``,
    ``delta = |a| . rad``; it must lie in the tube's range, and every coordinate of the ball
    in the box at every such ``sigma``: ``|mid - center_at(sigma_m)| + rad + |tangent| delta +
    (|d| delta + delta^2 / 2) |curvature| <= margin * radii * scale`` (``d`` the offset of
    ``sigma_m`` from the tube's middle). The margin (1 %) is far above the float64 rounding of
    these sums. A point of the curve in the ball (a certified root) is then the tube's point
    at its ``sigma`` (uniqueness in the tube): on the chain's branch. The coordinates
    ``angles`` are first shifted by whole turns next to each tube's centre.
    """
    mid0 = np.asarray(mid, dtype=float)
    rad0 = np.asarray(rad, dtype=float)
    for k, t in enumerate(arc.tubes):
        lo, hi = t.parameter_range
        if not lo <= mid0[arc.kp] <= hi:
            continue
        mid, rad = _turned(mid0, rad0, t.center, angles)
        a = np.asarray(t.direction, dtype=float)
        sig = float(a @ (mid - t.origin))
        delta = float(np.abs(a) @ rad) * (1 + 1e-12)
        if not (t.sigma_lo < sig - delta and sig + delta < t.sigma_hi):
            continue
        d = sig - 0.5 * (t.sigma_lo + t.sigma_hi)
        dev = (np.abs(mid - t.center_at(sig)) + rad + np.abs(t.tangent) * delta
               + (abs(d) * delta + 0.5 * delta * delta) * np.abs(t.curvature))
        if np.all(dev <= margin * t.radii * t.scale):
            return k
    return None


def _ball_in_tube(tb: TubeBranch, p: float, dp: float, mid0: np.ndarray, rad0: np.ndarray,
                  unique: tuple[np.ndarray, np.ndarray] | None = None,
                  margin: float = 0.99, angles: Sequence[int] = ()) -> bool:
    """Whether a parameter tube of ``tb`` holds the root of the ball ``mid +- rad`` (the
    unknowns) at every parameter value in ``p +- dp``: the ball in its box at ``p`` (the
    centre's move over ``dp``, tangent and curvature, added), or, with ``unique`` (a ball
    where that root is the only one, a Kantorovich uniqueness ball at the fixed ``p``,
    ``dp = 0``), the tube's box at ``p`` inside it (then the tube's root is that root)."""
    for t in tb.tubes:
        if t.p_lo <= p - dp and p + dp <= t.p_hi:
            box = (t.radii if t.radii is not None else t.radius) * t.scale
            off = abs(p - 0.5 * (t.p_lo + t.p_hi))
            move = np.abs(t.tangent) * dp
            if t.curvature is not None:
                move = move + (off * dp + 0.5 * dp * dp) * np.abs(t.curvature)
            c = t.center_at(p)
            mid, rad = _turned(mid0, rad0, c, angles)
            if np.all(np.abs(mid - c) + rad + move <= margin * box):
                return True
            uc = _turned(unique[0], np.zeros_like(box), c, angles) if unique else None
            if unique is not None and uc is not None and np.all(
                    np.abs(c - uc[0]) + uc[1] + box + move <= margin * unique[1]):
                return True
    return False


def _root_ball(system: Any, u: np.ndarray, unique: bool = False
               ) -> tuple[np.ndarray, np.ndarray] | None:
    """The Kantorovich ball of the root near ``u`` (midpoint, radius per unknown; with
    ``unique`` the uniqueness ball, rounded down), or None."""
    from sagedu.solvers._certify import certify

    try:
        c = certify(system, np.asarray(u, dtype=float))
    except SageduError:
        return None
    if not c.certified:
        return None
    mid = np.array([float(x) for x in c.center])
    sc = np.asarray(c.scale, dtype=float)
    if unique:
        return mid, np.nextafter(float(c.uniqueness_radius) * sc, 0.0) * (1 - 1e-12)
    return mid, np.nextafter(float(c.existence_radius) * sc, np.inf)


def _through_fold(branch: Any, k: int, d: int, prev: TubeBranch | None, fold: Any,
                  budget: int, seg: int, kernels: str) -> TubePiece:
    """Arclength tubes through the fold between points ``k - 1`` and ``k`` of the float
    branch (:func:`sagedu.continuation.follow_arclength_tubes`), from the certified root at
    point ``k - 1`` until the parameter is proved past point ``k``'s; linked to ``prev`` (the
    segment's parameter tubes) and to the root at point ``k`` (wherever the chain stops, the
    link holds if that root lies in one of its tubes); the certified ``fold`` (None if not
    located) looked for in its tubes."""
    t1 = time.perf_counter()
    p0 = float(branch.parameters[k - 1])
    p1 = float(branch.parameters[k])
    name = branch.parameter
    try:
        arc = follow_arclength_tubes(branch.system_at(k - 1), branch.points[k - 1].u, name, d,
                                     max_step=0.2, returns_to=p1, max_tubes=budget,
                                     kernels=kernels)
    except SageduError as exc:
        return TubePiece("fold", p0, p1, seg, seconds=time.perf_counter() - t1,
                         stopped=f"through the fold: the float continuation (no arclength "
                         f"tube: {exc})")
    piece = TubePiece("arc tubes", p0, p1, seg, len(arc.tubes), arc.tries,
                      time.perf_counter() - t1, arc.stopped, arc)
    if not arc.tubes:
        piece.kind = "fold"
        return piece
    kp = arc.kp
    aug_names = list(branch.system_at(k).free(name).names)
    ang = [j for j, nm in enumerate(aug_names) if nm in ("roll", "pitch", "yaw")]
    ang_u = [j - (j > kp) for j in ang if j != kp]  # the same without the parameter
    # in: the chain's start (its linked-in ball) inside the parameter tube at p0
    m0, r0 = arc.tubes[0].start
    cols = [j for j in range(len(m0)) if j != kp]
    dp = abs(float(m0[kp]) - p0) + float(r0[kp])
    piece.linked_in = prev is not None and _ball_in_tube(prev, p0, dp * (1 + 1e-12),
                                                         m0[cols], r0[cols], angles=ang_u)
    if prev is not None and not piece.linked_in:
        # or: the tube's box at p0 inside the uniqueness ball of the same root (the arc's
        # start ball in it too), so that both hold that one root
        uq = _root_ball(branch.system_at(k - 1), branch.points[k - 1].u, unique=True)
        if uq is not None and len(uq[0]) == len(cols):
            ma, ra = _turned(m0[cols], r0[cols], uq[0], ang_u)
            if np.all(np.abs(ma - uq[0]) + ra <= 0.99 * uq[1]):
                # the uniqueness ball is at p0 exactly, the tube's box over p0 +- dp inside it
                piece.linked_in = _ball_in_tube(prev, p0, dp * (1 + 1e-12), ma, ra, unique=uq,
                                                angles=ang_u)
    # out: the root at point k (where the next segment's tubes start) inside the chain
    sys_k = branch.system_at(k)
    ball = _root_ball(sys_k, branch.points[k].u)
    if ball is not None and [n for j, n in enumerate(aug_names) if j != kp] == list(
            sys_k.names):
        # the augmented unknowns are the system's and the parameter (an FK system in L0_i)
        mid = np.insert(ball[0], kp, p1)
        rad = np.insert(ball[1], kp, 0.0)
        piece.linked_out = ball_in_arc(arc, mid, rad, angles=ang) is not None
    if fold is not None and fold.certified and fold.certificate is not None:
        c = fold.certificate
        n = len(fold.y)
        mid = np.array([float(x) for x in c.center[:n]])
        rad = np.nextafter(float(c.existence_radius) * np.asarray(c.scale[:n], dtype=float),
                           np.inf)
        piece.fold_on_branch = ball_in_arc(arc, mid, rad, angles=ang) is not None
    return piece


def _bounds(branch: Any) -> list[tuple[int, int]]:
    """The monotone segments as (first point, last point) of the float branch: cut at each
    fold event (between points ``index - 1`` and ``index``)."""
    cuts = [ev.index for ev in branch.folds]
    starts = [0, *cuts]
    ends = [k - 1 for k in cuts] + [len(branch.points) - 1]
    return list(zip(starts, ends, strict=True))


def prove_branch(branch: Any, direction: int, located: Sequence[Any] | None = None,
                 *, max_tubes: int = 20_000, max_step: float = 0.2,
                 kernels: str = "auto", returns: Any = None) -> FollowedBranch:
    """Cover a float pseudo-arclength branch by parameter tubes, segment by segment (module
    docstring).

    Parameters
    ----------
    branch : Branch
        From :func:`sagedu.continuation.follow_arclength` (``branch.folds`` cut it).
    direction : +1 or -1
        The parameter's direction at the start (it flips at every fold).
    located : list of Fold, optional
        The located folds (:func:`sagedu.analyses.locate_fold`): each fold event of the
        branch takes the nearest (within 1e-3 in the parameter); the tubes of the segment
        before it go to its value, and the arclength tubes through it look for its certified
        enclosure (``fold_on_branch``); a fold without one: to the float point before the
        turn.
    max_tubes : int
        Tubes for the whole branch; past them the rest is the float continuation's.
    max_step : float
        Largest parameter step of a tube.
    kernels : str
        As :func:`sagedu.continuation.follow_tubes`.
    returns : Solution, optional
        The known solution the branch comes back to at the starting value (a partner
        chain's return, :attr:`sagedu.analyses.BranchEnd.returns_to`): checked to lie in the
        last tube there (:attr:`FollowedBranch.returns`).

    Returns
    -------
    FollowedBranch

    Examples
    --------
    >>> from sagedu.continuation import Branch
    >>> prove_branch(Branch(None, "L0_1"), -1).evidence
    'numerical'
    """
    t0 = time.perf_counter()
    out = FollowedBranch(segments=len(branch.folds) + 1 if branch.points else 0)
    if not branch.points:
        return out
    folds = list(branch.folds)
    # each fold event's located value: the nearest one given (a fold not located has none)
    given = list(located or [])
    folds_located: list[Any] = []
    for ev in folds:
        p_ev = float(ev.parameter)
        near = [f for f in given if abs(float(f.value) - p_ev) <= 1e-3 * max(
            1.0, abs(p_ev))]
        folds_located.append(min(near, key=lambda f: abs(float(f.value) - p_ev))
                             if near else None)
    values = [None if f is None else float(f.value) for f in folds_located]
    params = [float(v) for v in branch.parameters]
    budget = int(max_tubes)
    for seg, (a, b) in enumerate(_bounds(branch)):
        d = direction if seg % 2 == 0 else -direction
        at_fold = seg < len(folds)
        fv = values[seg] if at_fold else None
        target = float(fv) if fv is not None else params[b]
        p_a = params[a]
        reached = p_a
        n0 = len(out.pieces)
        last = None
        if budget > 0 and (target - p_a) * d > 0:
            t1 = time.perf_counter()
            try:
                tb = follow_tubes(branch.system_at(a), branch.points[a].u, branch.parameter,
                                  d, step=min(1e-3, abs(target - p_a) / 4 or 1e-3),
                                  max_step=max_step, stop_at=target, max_points=budget,
                                  kernels=kernels)
            except SageduError as exc:
                tb = None
                why = f"no tube: {exc}"
            if tb is not None and tb.tubes:
                reached = float(tb.reached)
                last = tb
                budget -= len(tb.tubes)
                out.pieces.append(TubePiece("tubes", p_a, reached, seg, len(tb.tubes),
                                            tb.tries, time.perf_counter() - t1, tb.stopped,
                                            tb))
            elif tb is not None:
                why = f"no tube: {tb.stopped}"
            if tb is None or not tb.tubes:
                out.pieces.append(TubePiece("float", p_a, params[b], seg, 0, 0,
                                            time.perf_counter() - t1, why))
                reached = params[b]
        # what the tubes did not reach in this segment: the float continuation's
        gap = abs(target - reached)
        tol = (1e-6 if at_fold else 1e-9) * max(1.0, abs(target))
        if gap > tol and all(p.kind == "tubes" for p in out.pieces[n0:]):
            out.pieces.append(TubePiece("float", reached, target, seg, stopped=(
                "the tubes' budget ran out" if budget <= 0 else "not reached by the tubes")))
        if at_fold and gap <= tol and budget > 0 and last is not None and b + 1 < len(params):
            piece = _through_fold(branch, b + 1, d, last, folds_located[seg], budget, seg,
                                  kernels)
            budget -= piece.tubes
            out.pieces.append(piece)
        elif at_fold:
            nxt = params[b + 1] if b + 1 < len(params) else target
            out.pieces.append(TubePiece("fold", reached if gap <= tol else target, nxt, seg,
                                        stopped=f"through the fold at {branch.parameter} = "
                                        f"{target:.12g}: the float continuation"
                                        + (f" (the tubes stopped {gap:.1e} before it)"
                                           if gap <= tol else "")))
    if returns is not None:
        out.returns = NUMERICAL
        last_piece = out.pieces[-1] if out.pieces else None
        ball = _root_ball(returns.system, returns.u)
        if last_piece is not None and last_piece.kind == "tubes" and ball is not None:
            p = float(returns.system.parameter_value(branch.parameter))
            names = list(returns.system.names)
            ang = [j for j, nm in enumerate(names) if nm in ("roll", "pitch", "yaw")]
            if _ball_in_tube(last_piece.tube_branch, p, 0.0, *ball, angles=ang):
                out.returns = PROVED
    out.seconds = time.perf_counter() - t0
    return out
