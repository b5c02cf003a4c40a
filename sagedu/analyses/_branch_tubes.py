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

**Through a fold** the parameter is not a coordinate of the branch: the piece from the last
parameter tube before the fold to the first point of the next segment is the float
continuation's (``"numerical"``) until pseudo-arclength tubes cover it. A piece the tubes did
not reach within their budget (``max_tubes``) is the float continuation's too.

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

from sagedu.continuation._tubes import TubeBranch, follow_tubes
from sagedu.errors import SageduError
from sagedu.evidence import NUMERICAL, PROVED, Evidence, weakest

__all__ = ["TubePiece", "FollowedBranch", "prove_branch", "followed_summary"]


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
    tube_branch : TubeBranch or None
        The tubes themselves (``kind == "tubes"``).
    """

    kind: str
    p_from: float
    p_to: float
    segment: int
    tubes: int = 0
    tests: int = 0
    seconds: float = 0.0
    stopped: str = ""
    tube_branch: TubeBranch | None = None

    @property
    def evidence(self) -> Evidence:
        """``"proved"`` for parameter tubes, else ``"numerical"``."""
        return PROVED if self.kind == "tubes" and self.tubes > 0 else NUMERICAL

    def to_dict(self) -> dict:
        """JSON-ready: ``kind``, ``from``, ``to``, ``segment``, ``tubes``, ``tests``,
        ``seconds``, ``stopped``, ``evidence``."""
        return {"kind": self.kind, "from": self.p_from, "to": self.p_to,
                "segment": self.segment, "tubes": self.tubes, "tests": self.tests,
                "seconds": self.seconds, "stopped": self.stopped, "evidence": self.evidence}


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
    """

    pieces: list[TubePiece] = field(default_factory=list)
    segments: int = 0
    seconds: float = 0.0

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
        """What backs the branch from its start up to its fold number ``fold`` (1: the
        first): ``"proved"`` when every piece before it is (the piece through that fold is
        not included: the fold itself is certified on its own, Moore-Spence)."""
        before = [p for p in self.pieces if p.segment < fold - 1 or
                  (p.segment == fold - 1 and p.kind != "fold")]
        return weakest(*(p.evidence for p in before)) if before else NUMERICAL

    def to_dict(self) -> dict:
        """The ``"followed"`` entry of ``sagedu fold --json``: ``evidence``, ``tubes``,
        ``seconds``, ``segments``, ``pieces`` (:meth:`TubePiece.to_dict`)."""
        return {"evidence": self.evidence, "tubes": self.tubes, "seconds": self.seconds,
                "segments": self.segments, "pieces": [p.to_dict() for p in self.pieces]}


def followed_summary(branch: Any, followed: FollowedBranch | None) -> dict:
    """The ``"followed"`` entry of a branch: ``followed``'s :meth:`FollowedBranch.to_dict`, or
    for a branch followed by the float continuation only (``certified=False``)
    ``{"evidence": "numerical", "tubes": 0, "seconds": <the float continuation's>,
    "segments": ..., "pieces": []}``."""
    if followed is not None:
        return followed.to_dict()
    return {"evidence": NUMERICAL, "tubes": 0, "seconds": float(branch.seconds),
            "segments": len(branch.folds) + 1, "pieces": []}


def _bounds(branch: Any) -> list[tuple[int, int]]:
    """The monotone segments as (first point, last point) of the float branch: cut at each
    fold event (between points ``index - 1`` and ``index``)."""
    cuts = [ev.index for ev in branch.folds]
    starts = [0, *cuts]
    ends = [k - 1 for k in cuts] + [len(branch.points) - 1]
    return list(zip(starts, ends, strict=True))


def prove_branch(branch: Any, direction: int, fold_values: Sequence[Any] | None = None,
                 *, max_tubes: int = 20_000, max_step: float = 0.2,
                 kernels: str = "auto") -> FollowedBranch:
    """Cover a float pseudo-arclength branch by parameter tubes, segment by segment (module
    docstring).

    Parameters
    ----------
    branch : Branch
        From :func:`sagedu.continuation.follow_arclength` (``branch.folds`` cut it).
    direction : +1 or -1
        The parameter's direction at the start (it flips at every fold).
    fold_values : list of float, optional
        The located folds' parameter values (:attr:`sagedu.analyses.Fold.value`): each fold
        event of the branch takes the nearest (within 1e-3), and the tubes of the segment
        before it go that far; a fold without one: to the float point before the turn.
    max_tubes : int
        Tubes for the whole branch; past them the rest is the float continuation's.
    max_step : float
        Largest parameter step of a tube.
    kernels : str
        As :func:`sagedu.continuation.follow_tubes`.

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
    given = [float(v) for v in (fold_values or [])]
    values: list[float | None] = []
    for ev in folds:
        near = [v for v in given if abs(v - float(ev.parameter)) <= 1e-3 * max(
            1.0, abs(v))]
        values.append(min(near, key=lambda v: abs(v - float(ev.parameter))) if near else None)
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
        if at_fold:
            nxt = params[b + 1] if b + 1 < len(params) else target
            out.pieces.append(TubePiece("fold", reached if gap <= tol else target, nxt, seg,
                                        stopped=f"through the fold at {branch.parameter} = "
                                        f"{target:.12g}: the float continuation"
                                        + (f" (the tubes stopped {gap:.1e} before it)"
                                           if gap <= tol else "")))
    out.seconds = time.perf_counter() - t0
    return out
