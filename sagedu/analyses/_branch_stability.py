"""The stability of the results: each solution's verdict, and a branch's at its start and end.

:func:`sagedu.analyses.stability` gives the verdict of one equilibrium (stable, unstable with
its index, or undecided, with its evidence). This module attaches it to the results that
every caller shows:

* :class:`StabilityView`, the mixin of :class:`sagedu.Solution` and
  :class:`sagedu.analyses.SingularSolution`: a ``stability`` property, computed on first use
  and kept with the object (one evaluation per object), dropped when the object is pickled (a
  result loaded from the cache, a solution sent to a Dask worker and a memo key are what they
  were before it was computed; it is recomputed on use);
* :func:`stability_dict`, the verdict as the CLI's JSON gives it (``Stability.to_dict`` with
  ``verdict`` and ``smallest``);
* :func:`branch_stability` and :func:`branch_end_stability`: a branch followed from a
  certified solution (paper sections III.A.2 and IV.A) at its start, just before its end, at
  its end and just past it.

**At a fold.** Where an FK branch in a length turns back, ``J_FK`` is singular and so is the
stiffness ``K`` (``det J_FK`` is a nonzero multiple of ``det K``, :mod:`sagedu.model.
_stiffness`): one eigenvalue is zero there. The verdict at the fold itself is then undecided,
with the smallest eigenvalue's enclosure around 0 (on the fold's certified box when the fold
is certified). What a branch "ends with" is the verdict at its last regular point before the
fold (``before_end``: certified there and proved when the pivots' signs are), and the partner
branch's at its first point past the fold (``past_end``): along a branch the index changes by
one at a fold (a saddle-node). An IK branch in a pose coordinate folds where ``J_IK`` is
singular, which is not a singularity of ``K``: there the verdict at the fold is usually
decided.
"""

from __future__ import annotations

import contextlib
from dataclasses import replace
from typing import Any

from sagedu.analyses._stability import Stability, stability_at
from sagedu.errors import SageduError
from sagedu.evidence import NUMERICAL, PROVED, Evidence, weakest
from sagedu.model._stiffness import rotation_length
from sagedu.solvers._certify import certify
from sagedu.solvers._newton import newton

__all__ = ["StabilityView", "stability_dict", "point_stability", "fold_stability",
           "branch_stability", "branch_end_stability", "nearest_zero", "eigenvalue_signs",
           "POLISH_DPS"]

POLISH_DPS = 30
"""Digits of the Newton polish and certificate of a branch point whose float64 certified box
is too wide to decide the pivots' signs (:func:`point_stability`)."""

#: where a cached verdict is kept on a frozen result (dropped by ``__getstate__``)
_SLOT = "_stability"

#: what a verdict at a branch point may meet (an end at Fx -> 0, a stall): no verdict then
_FAILURES = (SageduError, ArithmeticError, ValueError)


class StabilityView:
    """The ``stability`` of a result that holds ``system``, ``u`` and perhaps a
    ``certificate`` (a mixin: :class:`sagedu.Solution`, :class:`sagedu.analyses.
    SingularSolution`).

    Examples
    --------
    >>> from sagedu.paper import symmetric_fk
    >>> from sagedu.analyses import Solution
    >>> from sagedu.solvers import certify
    >>> import pickle
    >>> robot, fk, u = symmetric_fk()
    >>> sol = Solution(u, fk, certify(fk, u))
    >>> before = pickle.dumps(sol)
    >>> sol.stability.label(), sol.stability is sol.stability
    ('stable', True)
    >>> pickle.dumps(sol) == before  # the verdict is not pickled
    True
    """

    system: Any
    u: Any

    @property
    def stability(self) -> Stability:
        """The verdict (:func:`sagedu.analyses.stability_at`): proved on the certified box of a
        certified solution, numerical otherwise; computed once per object."""
        cached = self.__dict__.get(_SLOT)
        if cached is None:
            cached = stability_at(self.system, self.u, getattr(self, "certificate", None))
            object.__setattr__(self, _SLOT, cached)  # frozen dataclasses too
        return cached

    def __getstate__(self) -> dict:
        # the cached verdict is not part of the result: a pickle (the cache, Dask, a memo
        # key) is the same before and after it was computed
        state = dict(self.__dict__)
        state.pop(_SLOT, None)
        return state


def stability_dict(s: Stability, **where: Any) -> dict:
    """The JSON form of a verdict: :meth:`Stability.to_dict` (``stable``, ``index``,
    ``eigenvalues``, ``bounds``, ``evidence``, ``length``, ``reason``) with ``verdict``
    (:meth:`Stability.label`) and ``smallest`` (the smallest scaled eigenvalue's enclosure,
    N/m), ``nearest_zero`` (:func:`nearest_zero`), ``eigenvalue_signs``
    (:func:`eigenvalue_signs`), then ``where`` (e.g. ``at``, ``parameter``).

    Examples
    --------
    >>> d = stability_dict(Stability(False, 2, [-3.0, 1.0], None, "numerical", 1.0), at="x")
    >>> d["verdict"], d["smallest"], d["nearest_zero"], d["at"]
    ('unstable (index 2)', [-3.0, -3.0], [1.0, 1.0], 'x')
    """
    d = s.to_dict()
    d["verdict"] = s.label()
    d["smallest"] = [float(v) for v in s.smallest]
    d["nearest_zero"] = nearest_zero(s)
    d["eigenvalue_signs"] = eigenvalue_signs(s)
    d.update(where)
    return d


def nearest_zero(s: Stability) -> list[float] | None:
    """The scaled eigenvalue nearest to zero, N/m, as ``[lower, upper]``: its proved
    enclosure when the verdict has them, else its float64 value twice; None without
    eigenvalues. At a fold it is the eigenvalue that goes through zero (the smallest, the
    most negative, is another one when the index is not 0).

    Examples
    --------
    >>> nearest_zero(Stability(None, None, [-5.0, 0.25, 3.0], None, "numerical", 1.0))
    [0.25, 0.25]
    """
    if s.bounds:
        lo, hi = min(s.bounds, key=lambda b: 0.0 if b[0] <= 0 <= b[1] else min(abs(b[0]),
                                                                                abs(b[1])))
        return [float(lo), float(hi)]
    if not s.eigenvalues:
        return None
    v = float(min(s.eigenvalues, key=abs))
    return [v, v]


def eigenvalue_signs(s: Stability) -> dict | None:
    """The signs of the eigenvalues from their proved enclosures: ``negative`` (enclosure
    below 0), ``positive`` (above 0), ``undecided`` (containing 0), ``evidence = "proved"``;
    None without enclosures.

    At a certified FK fold the verdict is undecided (``K`` is singular there), but the
    enclosures usually separate the other eigenvalues from zero: ``undecided = 1`` and
    ``negative = k`` prove that the two branches meeting there have index ``k`` and ``k + 1``
    next to it (the eigenvalue that goes through zero is the only one that changes sign).

    Examples
    --------
    >>> eigenvalue_signs(Stability(None, None, [-2.0, 0.0, 3.0],
    ...                            [(-2.1, -1.9), (-1e-6, 1e-6), (2.9, 3.1)], "numerical", 1.0))
    {'negative': 1, 'positive': 1, 'undecided': 1, 'evidence': 'proved'}
    """
    if not s.bounds:
        return None
    neg = sum(hi < 0 for _, hi in s.bounds)
    pos = sum(lo > 0 for lo, _ in s.bounds)
    return {"negative": neg, "positive": pos, "undecided": len(s.bounds) - neg - pos,
            "evidence": PROVED}


def _certified_verdict(system: Any, u: Any, dps: int | None) -> Stability | None:
    """Newton from ``u`` (float64, or mpmath at ``dps`` digits), its certificate, and the
    verdict on the certified box; None when Newton or the certificate fails."""
    import mpmath

    ctx = mpmath.workdps(dps) if dps else contextlib.nullcontext()
    with ctx:
        try:
            r = newton(system, u, dps=dps)
            if not r.converged:
                return None
            cert = certify(system, r.u)
        except _FAILURES:
            return None
        if not cert.certified:
            return None
        return stability_at(system, r.u, cert)


def point_stability(system: Any, u: Any, certified: bool = True) -> Stability:
    """The verdict at a point of a branch, proved where possible.

    A branch point is a float64 corrector result. When ``certified``, it is polished by
    Newton and certified (Kantorovich, :func:`sagedu.solvers.certify`), and the verdict taken
    on the certified box (proved when the pivots' signs are decided there); when the float64
    box is too wide for that (on COGIRO a radius of 3e-13 already is, next to one of 1e-13
    that is not), the same at :data:`POLISH_DPS` digits (about 40 ms on COGIRO). Otherwise,
    or without ``certified``, the float64 eigenvalues at the point (numerical).

    Parameters
    ----------
    system : System
        The IK or FK system at the point's parameter value (``Branch.system_at(k)``).
    u : array
        The point's unknowns.
    certified : bool
        Try to prove the verdict.

    Returns
    -------
    Stability

    Examples
    --------
    >>> from sagedu.paper import marionet_ik
    >>> robot, ik, u = marionet_ik()
    >>> point_stability(ik, u).evidence, point_stability(ik, u, certified=False).evidence
    ('proved', 'numerical')
    """
    tried = []
    if certified:
        for dps in (None, POLISH_DPS):
            s = _certified_verdict(system, u, dps)
            if s is not None and s.stable is not None:
                return s
            if s is not None:
                tried.append(s.reason)
    f = stability_at(system, u, None)
    if tried and f.stable is not None:
        return replace(f, reason=f"{tried[-1]}; float64 eigenvalues at the point")
    return f


def fold_stability(fold: Any) -> Stability:
    """The verdict at a located fold (:class:`sagedu.analyses.Fold`): on its certified box
    (the fold's augmented system, the parameter an unknown) when the fold is certified, else
    at its point (numerical). At an FK fold in a length ``K`` is singular: undecided, the
    smallest eigenvalue's enclosure around 0 (module docstring).

    Parameters
    ----------
    fold : Fold

    Returns
    -------
    Stability
    """
    cert = fold.certificate if fold.certified else None
    return stability_at(fold.aug, fold.y, cert)


def _guarded(system: Any, verdict: Any) -> Stability:
    """``verdict()``, or an undecided one saying why there is none (a branch's last point
    at ``Fx -> 0`` or where it stalled may have no finite stiffness)."""
    try:
        return verdict()
    except _FAILURES as exc:
        return Stability(None, None, [], None, NUMERICAL, rotation_length(system.robot),
                         f"no verdict: {exc}")


def _point_entry(branch: Any, k: int, at: str, certified: bool) -> dict:
    system = branch.system_at(k)
    s = _guarded(system, lambda: point_stability(system, branch.points[k].u, certified))
    return stability_dict(s, at=at, point=k, parameter=float(branch.points[k].parameter))


def branch_stability(start: Any, branch: Any, fold: Any = None, *,
                     certified: bool = True) -> dict:
    """A branch's stability at its start and at its end (module docstring).

    Parameters
    ----------
    start : Solution
        The certified solution the branch starts from (its :attr:`stability`: proved).
    branch : Branch
        The branch followed from it (:func:`sagedu.follow_arclength`); its first fold event,
        if any, is its end.
    fold : Fold, optional
        That fold located (:func:`sagedu.analyses.locate_fold`).
    certified : bool
        Certify the branch points used (``before_end``, ``past_end``, the last point), so
        that their verdicts can be proved.

    Returns
    -------
    dict
        ``start``, ``end``, ``before_end``, ``past_end``: each :func:`stability_dict` with
        ``at`` (where, in words), ``parameter`` and, for branch points, ``point`` (index into
        ``branch.points``); ``past_end`` is None for an end that is not a fold or has no point
        past it. ``end`` is at the located fold (``at = "fold"``: undecided at an FK fold, K
        singular), at the last regular point before a fold that was not located, or at the
        branch's last point. ``before_end`` is at the last regular point before the fold (the
        last point when the end is not a fold). ``index_start``, ``index_end`` (the indices
        of ``start`` and ``before_end``: what the branch starts and ends with, None when
        undecided), ``stable_start``, ``stable_end``, and ``evidence``, the weakest of the
        two.

    Examples
    --------
    MARIONET-CRANE's first IK branch at the pose of section III.A.2, a few steps in ``x_g``
    (no fold yet: the end is the last point):

    >>> from sagedu.continuation import follow_arclength
    >>> from sagedu.paper import marionet_ik
    >>> from sagedu.analyses import Solution
    >>> robot, ik, u = marionet_ik()
    >>> sol = Solution(u, ik, certify(ik, u))
    >>> d = branch_stability(sol, follow_arclength(ik, u, "x", h=0.01, max_steps=3))
    >>> d["start"]["verdict"], d["end"]["at"], d["past_end"], d["evidence"]
    ('stable', 'last point', None, 'proved')
    """
    first = start.stability
    s0 = stability_dict(first, at="start solution",
                        parameter=float(branch.points[0].parameter) if branch.points else None)
    past = None
    if branch.folds:
        k = branch.folds[0].index
        before = _point_entry(branch, k - 1, "last regular point before the fold", certified)
        if k < len(branch.points):
            past = _point_entry(branch, k, "first point past the fold (the partner branch)",
                                certified)
        if fold is not None:
            end = stability_dict(_guarded(fold.aug, lambda: fold_stability(fold)), at="fold",
                                 parameter=float(fold.value))
        else:
            end = dict(before, at="last regular point before the fold (the fold was not "
                                  "located)")
    else:
        last = len(branch.points) - 1
        end = _point_entry(branch, last, "last point", certified)
        before = end
    ev: Evidence = weakest(first.evidence, before["evidence"])
    return {"start": s0, "end": end, "before_end": before, "past_end": past,
            "index_start": first.index, "index_end": before["index"],
            "stable_start": first.stable, "stable_end": before["stable"], "evidence": ev}


def branch_end_stability(end: Any) -> dict:
    """:func:`branch_stability` of one branch end of :func:`sagedu.analyses.follow_to_ends`
    (a :class:`sagedu.analyses.BranchEnd`: its ``start``, ``branch`` and ``fold``); the
    ``stability`` entry of its ``to_dict()`` and of ``sagedu fold --L0 --json``.

    Parameters
    ----------
    end : BranchEnd

    Returns
    -------
    dict
        As :func:`branch_stability`; ``index_start`` and ``index_end`` are the section IV
        table's start and end indices.
    """
    return branch_stability(end.start, end.branch, end.fold)
