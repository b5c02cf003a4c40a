"""The solutions a search returns, and the one rule by which their roots are merged.

Every search of :mod:`sagedu.analyses` (IK at a pose, FK at given lengths) hands each converged
start to this module, which polishes it (full Newton, one representation per rotation), checks
the model's domain (``Fx > 0``, ``L0 > 0``, a length limit), certifies it (Kantorovich,
:func:`sagedu.solvers.certify`, in ball arithmetic on the robot as written) and merges it with
the solutions kept:

* within :data:`SAME_ROOT` (scaled max norm) of a kept solution, the start is counted as a hit
  of that solution without a certificate of its own: a float-level identity, used only for the
  hit statistics and the stopping rules (it adds no claim to the result);
* otherwise its certificate is compared with each kept one (:func:`identify`): **proved the
  same** (one existence box inside the other's uniqueness box, :meth:`Certificate.same_root`)
  it is that solution; **proved distinct** from every kept one (disjoint existence boxes,
  :meth:`Certificate.distinct_from`) it is a new solution; **neither proved** (the boxes meet
  but neither lies in the other's uniqueness box), it is merged with the first such solution
  as before, and the merge is recorded in ``SolutionSet.unproved_identities`` with evidence
  ``"numerical"``: the two may be one root, which nothing proves.

So the solutions of a :class:`SolutionSet` are each ``"proved"`` (certified) and pairwise proved
distinct; the set itself, "no other solution", is ``"searched"``: a negative result within the
region of its starts and its budget, both stated in :meth:`SolutionSet.to_dict`.

Singular roots
    Where the system's Jacobian is singular at the roots (the symmetric pose of section III.A.1:
    rank J_IK = 15 of 18, the IK solutions are not isolated) Newton fails and no certificate
    can exist. Starts whose Newton fails (up to :data:`SINGULAR_TRIES` per search) are handed to
    a minimum-norm Gauss-Newton (:func:`sagedu.analyses.singular_root`, :func:`try_singular`);
    a root it reaches with a rank-deficient Jacobian is kept in ``SolutionSet.singular`` with
    its ranks, flagged singular and not certified (evidence ``"numerical"``). It does not reset
    the stopping rule's count (a manifold of roots would keep the search going).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagedu.analyses._branch_stability import StabilityView, stability_dict
from sagedu.evidence import NUMERICAL, PROVED, SEARCHED, Evidence, describe
from sagedu.solvers._certify import Certificate, certify
from sagedu.solvers._newton import NewtonResult, newton
from sagedu.systems._state import StateView
from sagedu.systems._system import System

__all__ = ["Solution", "SolutionSet", "identify", "merge_root", "finish_start", "try_singular",
           "SAME_ROOT", "MAX_SINGULAR", "SINGULAR_TRIES"]

SAME_ROOT = 1e-8
"""A converged start this close (max norm in the systems' natural scales) to a solution already
kept is a new hit of it, without a certificate of its own (statistics only, no claim)."""

MAX_SINGULAR = 20
"""Singular roots a search keeps (a manifold of roots would otherwise give one per start)."""

SINGULAR_TRIES = 12
"""Minimum-norm Gauss-Newton runs (:func:`sagedu.analyses.singular_root`) a search
spends on starts where Newton failed: the first start, and starts whose full Newton did not
converge, until this many have been tried."""


@dataclass(frozen=True)
class Solution(StabilityView, StateView):
    """One certified solution: the unknown vector, its state and its certificate.

    Attributes
    ----------
    u : ndarray
        The unknown vector of ``system``.
    system : sagedu.systems.System
        The IK or FK system it solves.
    certificate : sagedu.solvers.Certificate
        Its Kantorovich certificate.
    evidence : str
        ``"proved"`` when the certificate holds (a true root of the robot as written lies in
        its existence ball, unique in its uniqueness ball); ``"numerical"`` otherwise.
    stability : sagedu.analyses.Stability
        Whether the platform rests there (:func:`sagedu.analyses.stability`: proved on the
        certified box, or numerical), computed on first use, once per object.

    Examples
    --------
    The FK solution of the symmetric robot at its equal-tension lengths (section III.A.1):

    >>> from sagedu.paper import symmetric_fk
    >>> from sagedu.solvers import certify
    >>> robot, fk, u = symmetric_fk()
    >>> sol = Solution(u, fk, certify(fk, u))
    >>> sol.pose.position.round(9).tolist(), bool(np.allclose(sol.Fz, -robot.weight / 6))
    ([0.0, 0.0, 2.0], True)
    >>> sorted(sol.state), sol.evidence
    (['Fx', 'Fz', 'L0', 'alpha', 'pose'], 'proved')
    """

    u: np.ndarray
    system: System
    certificate: Certificate

    @property
    def evidence(self) -> Evidence:
        """``"proved"`` for a certified root, ``"numerical"`` otherwise."""
        return PROVED if self.certificate.certified else NUMERICAL

    def to_dict(self) -> dict:
        """JSON-ready description (the CLI's ``--json`` entries).

        Returns
        -------
        dict
            ``L0``, ``Fx``, ``Fz`` lists (and ``pose``, ``alpha`` for an FK solution), with the
            certificate's ``certified``, ``radius``, ``uniqueness_radius``, ``digits``, ``h``,
            ``evidence``, and ``stability`` (:func:`sagedu.analyses.stability_dict`:
            ``stable``, ``index``, ``eigenvalues``, ``bounds``, ``evidence``, ``verdict``,
            ``smallest`` ...).

        Examples
        --------
        >>> from sagedu.paper import symmetric_fk
        >>> from sagedu.solvers import certify
        >>> robot, fk, u = symmetric_fk()
        >>> d = Solution(u, fk, certify(fk, u)).to_dict()
        >>> import json; d["certified"], round(json.loads(json.dumps(d))["pose"]["z"], 9)
        (True, 2.0)
        >>> d["evidence"], d["stability"]["verdict"], d["stability"]["evidence"]
        ('proved', 'stable', 'proved')
        """
        c = self.certificate
        d = self.state_dict()
        d.update({"certified": bool(c.certified), "radius": c.existence_radius,
                  "uniqueness_radius": c.uniqueness_radius, "digits": c.digits, "h": c.h,
                  "evidence": self.evidence, "stability": stability_dict(self.stability)})
        return d


def identify(cert: Certificate, kept: list[Solution]) -> tuple[int, Evidence | None]:
    """Which kept solution a certified root is, and what proves it (module docstring).

    Parameters
    ----------
    cert : Certificate
        The new root's certificate (certified).
    kept : list of Solution
        Certified solutions, pairwise proved distinct.

    Returns
    -------
    index : int
        The kept solution it is, or -1 when it is proved distinct from every one.
    evidence : str or None
        ``"proved"``: the same root, proved (:meth:`Certificate.same_root`, either way round);
        ``"numerical"``: not proved distinct from solution ``index`` and not proved the same
        (the first such one, when no kept solution is proved the same); None with index -1.

    Examples
    --------
    >>> from sagedu.paper import symmetric_fk
    >>> robot, fk, u = symmetric_fk()
    >>> sol = Solution(u, fk, certify(fk, u))
    >>> identify(certify(fk, u), [sol]), identify(sol.certificate, [])
    ((0, 'proved'), (-1, None))
    """
    unproved = -1
    for k, s in enumerate(kept):
        other = s.certificate
        if cert.distinct_from(other):
            continue
        if cert.same_root(other) or other.same_root(cert):
            return k, PROVED
        if unproved < 0:
            unproved = k
    return (unproved, NUMERICAL) if unproved >= 0 else (-1, None)


@dataclass
class SolutionSet:
    """The outcome of a search: solutions, starts used, time, and why it stopped.

    ``singular`` lists the roots found at which the system's Jacobian is rank-deficient
    (:class:`sagedu.analyses.SingularSolution`: not isolated or multiple, so not
    certified; at most :data:`MAX_SINGULAR`, pairwise farther apart than :data:`SAME_ROOT`
    times 100); ``singular_starts`` counts the starts that reached one. ``partial`` is True
    for the part of an interrupted search (``stopped = "interrupted"``, carried by
    :class:`sagedu.errors.Interrupted`). ``fruitless``, ``patience`` and ``max_starts`` are the
    stopping rule's state, for progress reports.

    Attributes
    ----------
    solutions : list of Solution
        Certified and pairwise provably distinct, in the order found.
    starts : int
        Starts used.
    seconds : float
        Wall time of the search.
    stopped : str
        Why the search stopped, in words.
    stopped_by_rule : bool
        Whether its stopping rule stopped it (rather than ``max_starts``, a time limit or
        Ctrl-C).
    stop_rule : dict
        The stopping rule and its parameters (:class:`sagedu.analyses.StopRule` or
        :class:`sagedu.analyses.Patience`).
    rejected : dict
        Count of failed starts per reason.
    history : list of (int, float, int)
        ``(start index, seconds, count)`` at each new solution.
    hits, first_found : list of int
        Per solution, for the multistart FK search: starts that reached it, and the first
        that did (-1: found by branch hopping). Empty for the sequential searches.
    coverage, estimated_total : float
        Good-Turing coverage and Chao1 estimate of the hits (:func:`sagedu.analyses.completeness`).
    unproved_identities : list of dict
        Certified roots merged with a kept solution they were not proved to be (module
        docstring): ``{"start", "solution", "evidence": "numerical"}``.
    region : dict
        Where the starts were drawn (the region of the negative result).
    evidence : str
        ``"searched"``: "no other solution" holds within ``region`` and the budget
        (``max_starts``, the time limit, the stopping rule); it is not a proof.

    Examples
    --------
    >>> sols = SolutionSet()
    >>> sols.reject("newton did not converge"); sols.reject("newton did not converge")
    >>> len(sols), sols.rejected, sols.evidence
    (0, {'newton did not converge': 2}, 'searched')
    """

    solutions: list[Solution] = field(default_factory=list)
    starts: int = 0
    seconds: float = 0.0
    stopped: str = ""
    rejected: dict = field(default_factory=dict)
    history: list = field(default_factory=list)  # (start index, seconds, count) at each find
    singular: list = field(default_factory=list)
    singular_starts: int = 0
    singular_tries: int = 0
    partial: bool = False
    fruitless: int = 0
    patience: int = 0
    max_starts: int = 0
    hits: list = field(default_factory=list)  # starts that reached each solution
    first_found: list = field(default_factory=list)  # the first start that did (-1: hopping)
    coverage: float = math.nan  # Good-Turing (sagedu.analyses.completeness)
    estimated_total: float = math.nan  # Chao1
    stopped_by_rule: bool = False
    stop_rule: dict = field(default_factory=dict)
    time_limit: float | None = None
    region: dict = field(default_factory=dict)
    unproved_identities: list = field(default_factory=list)
    evidence: Evidence = SEARCHED

    def __len__(self) -> int:
        return len(self.solutions)

    def __iter__(self) -> Iterator[Solution]:
        return iter(self.solutions)

    def __getitem__(self, k: int) -> Solution:
        return self.solutions[k]

    def add(self, sol: Solution, start: int | None = None) -> bool:
        """Keep ``sol`` if it is proved distinct from every kept solution (:func:`identify`).

        Parameters
        ----------
        sol : Solution
            A certified solution.
        start : int, optional
            The start that found it (recorded with a merge that is not proved).

        Returns
        -------
        bool
            Whether it was kept.

        Examples
        --------
        A solution is kept once; the same root certified again is recognised (proved):

        >>> from sagedu.paper import symmetric_fk
        >>> from sagedu.solvers import certify
        >>> robot, fk, u = symmetric_fk()
        >>> sols = SolutionSet()
        >>> sols.add(Solution(u, fk, certify(fk, u))), sols.add(Solution(u, fk, certify(fk, u)))
        (True, False)
        >>> sols.unproved_identities
        []
        """
        k, how = identify(sol.certificate, self.solutions)
        if k < 0:
            self.solutions.append(sol)
            return True
        if how != PROVED:
            self.unproved_identities.append({"start": start, "solution": k, "evidence": how})
        return False

    def reject(self, reason: str) -> None:
        """Count one failed start under ``reason`` (see the class example).

        Parameters
        ----------
        reason : str
            Why the start failed.
        """
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def add_singular(self, sing: Any) -> bool:
        """Count a singular root; keep it if it is not close to one already kept."""
        self.singular_starts += 1
        for other in self.singular:
            scale = sing.system.unknown_scale(sing.u)
            if float(np.max(np.abs(sing.u - other.u) / scale)) < 100 * SAME_ROOT:
                return False
        if len(self.singular) >= MAX_SINGULAR:
            return False
        self.singular.append(sing)
        return True

    def budget(self) -> dict:
        """The budget the negative result holds within: the limits, what was used, and the
        stopping rule."""
        return {"max_starts": self.max_starts, "time_limit": self.time_limit,
                "starts": self.starts, "seconds": self.seconds, "stopping_rule": self.stop_rule,
                "stopped_by_rule": self.stopped_by_rule}

    def hit_summary(self) -> str:
        """The hit statistics in words (:meth:`sagedu.analyses.Completeness.summary`: coverage
        and Chao1 as the one fact they rest on); empty for a sequential search.

        Examples
        --------
        >>> SolutionSet(hits=[40, 7, 3]).hit_summary()
        'no solution reached by one start only (f1 = 0: Good-Turing coverage 1, Chao1 = 3 found)'
        """
        from sagedu.analyses._coverage import completeness

        return completeness(self.hits).summary() if self.hits else ""

    def statement(self) -> str:
        """The negative result in words: what was searched, within which budget.

        Examples
        --------
        >>> s = SolutionSet(starts=10, max_starts=10, stopped="max_starts = 10 reached",
        ...                 region={"starts": "uniform poses"})
        >>> print(s.statement())  # doctest: +NORMALIZE_WHITESPACE
        no other solution found in 10 starts (uniform poses; max_starts 10; stopped:
        max_starts = 10 reached): searched (nothing found within the stated region and
        budget; not a proof)
        """
        where = f"{self.region['starts']}; " if self.region.get("starts") else ""
        limit = f"max_starts {self.max_starts}" + (
            f", time limit {self.time_limit:g} s" if self.time_limit is not None else "")
        return (f"no other solution found in {self.starts} starts ({where}{limit}; stopped: "
                f"{self.stopped}): {describe(self.evidence)}")

    def to_dict(self) -> dict:
        """JSON-ready: the solutions (each with its ``evidence``), the singular ones, and the
        set's own claim, "no other solution", with ``evidence = "searched"``, its ``region``
        and ``budget``.

        The keys the CLI printed before (``solutions``, ``singular_solutions``,
        ``singular_starts``, ``starts``, ``seconds``, ``stopped``, ``partial``, and for the
        multistart FK search ``hits`` and ``first_found`` per solution, ``coverage``,
        ``estimated_total``) keep their meaning.

        Examples
        --------
        >>> d = SolutionSet(starts=3, max_starts=3).to_dict()
        >>> d["evidence"], d["budget"]["max_starts"], d["solutions"]
        ('searched', 3, [])
        """
        from sagedu.analyses._coverage import completeness

        entries = [s.to_dict() for s in self.solutions]
        for d, h, f in zip(entries, self.hits, self.first_found, strict=False):
            d.update(hits=h, first_found=f)
        singular = []
        for s in self.singular:
            d = s.to_dict()
            # a float Gauss-Newton root with numerical ranks, never certified
            d.setdefault("evidence", getattr(s, "evidence", NUMERICAL))
            singular.append(d)
        out: dict[str, Any] = {
            "solutions": entries, "singular_solutions": singular,
            "singular_starts": self.singular_starts, "starts": self.starts,
            "seconds": self.seconds, "stopped": self.stopped, "partial": self.partial,
            "stopped_by_rule": self.stopped_by_rule, "evidence": self.evidence,
            "statement": self.statement(), "region": self.region, "budget": self.budget(),
            "unproved_identities": list(self.unproved_identities)}
        if self.hits:
            out.update(coverage=self.coverage, estimated_total=self.estimated_total,
                       hit_statistics=completeness(self.hits).to_dict())
        return out


def merge_root(system: System, u: np.ndarray, solutions: list, rejected: dict, *,
               unproved: list | None = None, start: int | None = None) -> tuple[int, bool]:
    """Fold one converged start into the kept solutions (module docstring).

    Parameters
    ----------
    system : System
        The square system the roots solve.
    u : ndarray
        A converged (float64) unknown vector.
    solutions : list of Solution
        The kept solutions; a new one is appended.
    rejected : dict
        Reason -> count, updated when ``u`` is not kept.
    unproved : list, optional
        Where a merge that is not proved is recorded (``SolutionSet.unproved_identities``).
    start : int, optional
        The start's index, recorded with such a merge.

    Returns
    -------
    index : int
        The solution ``u`` is (or became), -1 if it was rejected.
    new : bool
        Whether it is a new, certified, provably distinct solution.
    """
    def reject(reason: str) -> tuple[int, bool]:
        rejected[reason] = rejected.get(reason, 0) + 1
        return -1, False

    res = newton(system, u)
    if res.converged:
        res = newton(system, system.canonical(res.u))  # one representation per rotation
    if not res.converged:
        return reject("newton did not converge")
    u = res.u
    st = system.state(u)
    if (st["Fx"] <= 0).any() or (st["L0"] <= 0).any():
        return reject("Fx or L0 not positive")
    scale = system.unknown_scale(u)
    for k, s in enumerate(solutions):
        if float(np.max(np.abs(u - s.u) / scale)) < SAME_ROOT:
            return k, False  # a hit (statistics): no claim, no certificate
    cert = certify(system, u)
    if not cert.certified:
        return reject("not certified")
    k, how = identify(cert, solutions)
    if k >= 0:
        if how != PROVED and unproved is not None:
            unproved.append({"start": start, "solution": k, "evidence": how})
        return k, False
    solutions.append(Solution(u, system, cert))
    return len(solutions) - 1, True


def try_singular(system: System, u0: np.ndarray, sols: SolutionSet,
                 max_length: float | None) -> Solution | None:
    """A start where Newton failed may lie next to a singular root (module docstring):
    minimum-norm Gauss-Newton from there, while the search's budget of :data:`SINGULAR_TRIES`
    lasts. A singular root is kept in ``sols.singular`` (it does not count as a new solution
    for the stopping rule); a regular root goes through :func:`finish_start`."""
    from sagedu.analyses._singular_roots import singular_root

    if sols.singular_tries >= SINGULAR_TRIES:
        return None
    sols.singular_tries += 1
    u, sing = singular_root(system, u0)
    if u is None:
        return None
    if sing is None:
        return finish_start(system, u, sols, max_length, singular=False)
    if max_length is not None and (sing.L0 > max_length).any():
        sols.reject("a cable longer than max_length")
        return None
    sols.add_singular(sing)
    return None


def finish_start(system: System, u0: np.ndarray, sols: SolutionSet, max_length: float | None,
                 singular: bool = True, start: int | None = None) -> Solution | None:
    """Full Newton, filters, certificate and merging for one start of a sequential search
    (module docstring); the new Solution, or None (the reason counted in ``sols.rejected``).

    ``singular``: a start whose Newton fails is handed to :func:`try_singular`.
    """
    res: NewtonResult = newton(system, u0)
    if not res.converged:
        sols.reject("newton did not converge")
        if singular:
            try_singular(system, res.u, sols, max_length)
        return None
    if system.layout.pose_unknowns or "alpha" in system.layout.blocks:
        # one representation per rotation, then a last Newton from there
        res = newton(system, system.canonical(res.u))
        if not res.converged:
            sols.reject("newton did not converge")
            return None
    st = system.state(res.u)
    if (st["Fx"] <= 0).any() or (st["L0"] <= 0).any():
        sols.reject("Fx or L0 not positive")
        return None
    if max_length is not None and (st["L0"] > max_length).any():
        sols.reject("a cable longer than max_length")
        return None
    scale = system.unknown_scale(res.u)
    if any(float(np.max(np.abs(res.u - other.u) / scale)) < SAME_ROOT for other in sols):
        # Newton came back to a root already certified: a hit, no new claim
        sols.reject("already known")
        return None
    cert = certify(system, res.u)
    if not cert.certified:
        sols.reject("not certified")
        return None
    sol = Solution(res.u, system, cert)
    if not sols.add(sol, start):
        sols.reject("already known")
        return None
    return sol
