"""Hit statistics of a multistart search, and the rules that stop it.

A multistart search (paper section IV.A needs every FK solution of COGIRO) runs random starts,
each by Newton to a root or to nothing, and records for each solution found how many starts
reached it (``hits``) and the first start that did. This module turns those counts into the
numbers a stopping rule reads, and holds the rules:

* :func:`completeness`: from the numbers ``f1`` and ``f2`` of solutions hit once and twice among
  ``N`` successful starts, the Good-Turing estimate ``f1 / N`` of the probability that the next
  successful start finds a solution not yet seen (``coverage = 1 - f1 / N``) and the
  bias-corrected Chao1 estimate ``S + f1 (f1 - 1) / (2 (f2 + 1))`` of the number of solutions.
  Both read one fact, ``f1``: with no solution hit once, coverage is 1 and Chao1 is ``S``
  whatever the other counts (:meth:`Completeness.summary` says it once, not as two checks).
* :class:`StopRule`: the multistart's rule (``f1 = 0``, a budget of starts since the last new
  solution, every solution hit several times);
* :class:`Patience`: stop after a number of consecutive starts that found nothing new.

A search stopped by either rule has searched, it has not proved that nothing is left: its set of
solutions is a negative result within the region of its starts and its budget
(:data:`sagedu.evidence.SEARCHED`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sagedu.errors import InvalidInputError

__all__ = ["Completeness", "completeness", "StopRule", "Patience"]


@dataclass(frozen=True)
class Completeness:
    """The hit statistics of a multistart search: what its stopping rule reads.

    Attributes
    ----------
    found : int
        Solutions found, ``S``.
    successes : int
        Starts that reached one of them, ``N``.
    singletons, doubletons : int
        ``f1`` and ``f2``: solutions hit exactly once and exactly twice.
    coverage : float
        Good-Turing coverage ``1 - f1 / N``: the estimated probability that the next successful
        start lands on a solution already found (0 when ``N = 0``).
    estimated_total : float
        Bias-corrected Chao1 estimate of the number of solutions, ``S + f1 (f1 - 1) /
        (2 (f2 + 1))``.
    rarest : int
        The smallest hit count of a solution that starts reached (0 if none did).
    """

    found: int
    successes: int
    singletons: int
    doubletons: int
    coverage: float
    estimated_total: float
    rarest: int = 0

    @property
    def estimated_missing(self) -> float:
        """``estimated_total - found``: solutions estimated not yet seen."""
        return self.estimated_total - self.found

    def summary(self) -> str:
        """The statistics in words, as the one fact they rest on: how many solutions were
        reached by one start only (``f1``).

        With ``f1 = 0`` the coverage is 1 and Chao1 equals the number found whatever the other
        counts: one fact, stated once.

        Examples
        --------
        >>> completeness([40, 12, 3]).summary()
        'no solution reached by one start only (f1 = 0: Good-Turing coverage 1, Chao1 = 3 found)'
        >>> print(completeness([5, 4, 1, 1, 1]).summary())  # doctest: +NORMALIZE_WHITESPACE
        3 of 5 solutions reached by one start only (f1 = 3 of 12 successful starts):
        Good-Turing coverage 0.7500, Chao1 estimate 8.0
        """
        if self.successes and self.singletons == 0:
            return (f"no solution reached by one start only (f1 = 0: Good-Turing coverage 1, "
                    f"Chao1 = {self.found} found)")
        return (f"{self.singletons} of {self.found} solutions reached by one start only "
                f"(f1 = {self.singletons} of {self.successes} successful starts): Good-Turing "
                f"coverage {self.coverage:.4f}, Chao1 estimate {self.estimated_total:.1f}")

    def to_dict(self) -> dict:
        """JSON-ready: the counts the estimates are computed from, then the estimates.

        Examples
        --------
        >>> d = completeness([3, 1]).to_dict()
        >>> d["singletons"], d["coverage"], d["estimated_total"]
        (1, 0.75, 2.0)
        """
        return {"found": self.found, "successes": self.successes,
                "singletons": self.singletons, "doubletons": self.doubletons,
                "rarest": self.rarest, "coverage": self.coverage,
                "estimated_total": self.estimated_total, "summary": self.summary()}


def completeness(hits: Sequence[int]) -> Completeness:
    """Good-Turing coverage and the Chao1 estimate from the hit counts of the solutions.

    Parameters
    ----------
    hits : sequence of int
        How many successful starts reached each solution found; 0 for a solution found
        otherwise (by branch hopping): it counts as found, not as sampled.

    Returns
    -------
    Completeness

    Examples
    --------
    Ten solutions, each hit many times: nothing seems missing.

    >>> c = completeness([40] * 10)
    >>> c.coverage, c.estimated_total
    (1.0, 10.0)

    Three singletons among 12 hits: a quarter of the next successes may be new.

    >>> c = completeness([5, 4, 1, 1, 1])
    >>> c.coverage, c.estimated_total
    (0.75, 8.0)
    """
    h = np.asarray(list(hits), dtype=int)
    if (h < 0).any():
        raise InvalidInputError("hit counts must be >= 0")
    S, N = len(h), int(h.sum())
    f1, f2 = int((h == 1).sum()), int((h == 2).sum())
    coverage = 1.0 - f1 / N if N else 0.0
    rarest = int(h[h > 0].min()) if (h > 0).any() else 0
    return Completeness(S, N, f1, f2, coverage, S + f1 * (f1 - 1) / (2 * (f2 + 1)), rarest)


@dataclass(frozen=True)
class StopRule:
    """The stopping rule of the multistart FK search (besides its start and time limits).

    Stop when all of these hold:

    * at least ``min_starts`` starts and ``min_successes`` successful ones;
    * the Good-Turing probability of a new solution, ``1 - coverage``, is at most
      ``new_rate``, and the Chao1 estimate of solutions not yet seen is at most ``missing``;
    * at least ``factor`` times as many starts as when the last new solution was found;
    * every solution that starts reached was reached at least ``min_hits`` times.

    With ``min_hits >= 2`` no solution is hit once (``f1 = 0``), so the Good-Turing and Chao1
    conditions then hold by themselves (coverage 1, nothing estimated missing): the rule reads
    one fact about the hit counts, not two independent confirmations.

    The last two conditions are there because the two estimates only see the solutions already
    hit: a rare solution (one start in a thousand reaches it) leaves no trace in them until it
    is found. Running ``factor`` times longer than the last discovery keeps searching in
    proportion to how long discoveries have been taking; ``min_hits`` runs until a solution as
    rare as the rarest one found would have been expected ``min_hits`` times (missed with
    probability about ``exp(-min_hits)``). Measured (``benchmarks/bench_search.py``, COGIRO
    at the preset's lengths, attachments above anchors allowed): without ``min_hits`` the
    search stopped at 2000 starts with 13 solutions, the rarest hit twice, while a 14th
    (reached by 1 start in 500) first appeared at start 2197.

    Examples
    --------
    >>> rule = StopRule(min_starts=100, min_successes=50, new_rate=0.01, missing=0.5, factor=3)
    >>> rule.done(300, completeness([30, 30, 30]), last_new=100)
    True
    >>> rule.done(299, completeness([30, 30, 30]), last_new=100)
    False
    >>> rule.done(300, completeness([30, 30, 1]), last_new=100)
    False
    """

    min_starts: int = 2000
    min_successes: int = 100
    new_rate: float = 0.005
    missing: float = 0.5
    factor: float = 3.0
    min_hits: int = 3

    def done(self, starts: int, c: Completeness, last_new: int = 0) -> bool:
        """Whether the search may stop after ``starts`` starts with hit statistics ``c``, the
        last new solution having been found at start ``last_new``."""
        return (starts >= self.min_starts and c.successes >= self.min_successes
                and 1.0 - c.coverage <= self.new_rate and c.estimated_missing <= self.missing
                and starts >= self.factor * last_new and c.rarest >= self.min_hits)

    def reason(self, starts: int, c: Completeness, last_new: int = 0) -> str:
        """Why a search that this rule stopped stopped, in words (what was observed).

        Examples
        --------
        >>> print(StopRule().reason(3000, completeness([30, 30, 30]), last_new=120))
        ... # doctest: +NORMALIZE_WHITESPACE
        stopping rule met: no new solution in the 2880 starts after start 120, every solution
        reached by at least 30 starts (3000 starts)
        """
        return (f"stopping rule met: no new solution in the {starts - last_new} starts after "
                f"start {last_new}, every solution reached by at least {c.rarest} starts "
                f"({starts} starts)")

    def to_dict(self) -> dict:
        """The rule's parameters (JSON-ready)."""
        return {"rule": "StopRule", "min_starts": self.min_starts,
                "min_successes": self.min_successes, "new_rate": self.new_rate,
                "missing": self.missing, "factor": self.factor, "min_hits": self.min_hits}


@dataclass(frozen=True)
class Patience:
    """Stop after ``patience`` consecutive starts that found nothing new.

    The rule of the sequential searches (:func:`sagedu.ik_solutions`, the homotopy starts of
    :func:`sagedu.fk_search`): the start count since the last new solution is all it reads.

    Examples
    --------
    >>> rule = Patience(60)
    >>> rule.done(100, completeness([3]), last_new=40), rule.done(99, completeness([3]), 40)
    (True, False)
    >>> rule.reason(100, completeness([3]), 40)
    '60 consecutive starts found nothing new'
    """

    patience: int = 60

    def done(self, starts: int, c: Completeness | None = None, last_new: int = 0) -> bool:
        """Whether ``patience`` starts have passed since start ``last_new`` found the last
        new solution (``c`` is not read: the rule needs no statistics)."""
        return starts - last_new >= self.patience

    def reason(self, starts: int, c: Completeness | None = None, last_new: int = 0) -> str:
        """Why a search that this rule stopped stopped."""
        return f"{self.patience} consecutive starts found nothing new"

    def to_dict(self) -> dict:
        """The rule's parameters (JSON-ready)."""
        return {"rule": "Patience", "patience": self.patience}

