"""Section IV.A's experiment seen through stability: which FK solutions COGIRO holds, the index
along every branch, and where the platform jumps at the reference branch's fold.

* :func:`cogiro_fold_stability`: :func:`sagedu.analyses.stability_events` of the study
  (:func:`sagedu.paper.cogiro_fk_study`): the index of every branch at its start, its end and on
  both sides of each fold;
* :func:`cogiro_stable_counts`: how many of the complete search's FK solutions are stable at
  :data:`sagedu.paper.COGIRO_L0` and at :data:`sagedu.paper.COGIRO_L0_MIN_TENSION`, in the
  suspended model (every attachment below its anchor) and with the solutions above the anchors
  (the model the study follows);
* :func:`cogiro_jump`: :func:`sagedu.analyses.release_from_fold` at the reference branch's
  fold (the branch from the IK pose (1, 0, 2): stable from ``L0^1 = 10.489`` down to its fold),
  the landing identified among the complete search's solutions just past the fold;
* :func:`format_stability_IV`: the table ``sagedu reproduce --only IV`` prints.

Every result is kept on disk (:mod:`sagedu.memo`), as the study is.
"""

from __future__ import annotations

from typing import Any

import numpy as np

import sagedu.model.robots as robots
from sagedu.analyses._branch_stability import point_stability
from sagedu.analyses._fk_search import fk_search
from sagedu.analyses._jumps import (
    RELEASE_DELTA,
    BranchStability,
    Jump,
    past_fold_lengths,
    release_from_fold,
    stability_events,
)
from sagedu.analyses._stability import stability
from sagedu.evidence import SEARCHED, weakest
from sagedu.paper._paper import COGIRO_L0, COGIRO_L0_MIN_TENSION, cogiro_fk_study

__all__ = ["cogiro_fold_stability", "cogiro_stable_counts", "cogiro_jump", "format_stability_IV",
           "COGIRO_LENGTH_SETS", "reference_branch"]

#: The two sets of lengths at COGIRO's pose (1, 0, 2) whose FK solutions are counted: the
#: preset tensions' (the study's start) and the minimum-norm tensions'.
COGIRO_LENGTH_SETS = {"preset": COGIRO_L0, "minimum-norm": COGIRO_L0_MIN_TENSION}


def reference_branch(study: Any) -> int:
    """The index (into ``study.ends``) of the branch from the FK solution at the IK pose
    (1, 0, 2), ``R = I``: the branch the experiment starts from.

    Examples
    --------
    >>> reference_branch(cogiro_fk_study(short=True))  # doctest: +SKIP
    0
    """
    for k, e in enumerate(study.ends):
        if np.allclose(np.asarray(e.start.state["pose"], dtype=float), [1, 0, 2, 0, 0, 0],
                       atol=1e-6):
            return k
    return 0


def cogiro_fold_stability(short: bool = False, cache: bool = True) -> list[BranchStability]:
    """:func:`sagedu.analyses.stability_events` of section IV.A's study.

    Parameters
    ----------
    short : bool
        The short study (:func:`sagedu.paper.cogiro_fk_study`): the reference branch only.
    cache : bool
        Keep and reuse the result on disk (:mod:`sagedu.memo`).

    Returns
    -------
    list of BranchStability

    Examples
    --------
    >>> b = cogiro_fold_stability(short=True)[0]  # doctest: +SKIP
    >>> b.start.label(), [f.change for f in b.folds][:2]  # doctest: +SKIP
    ('stable', [1, -1])
    """
    from sagedu.memo import cached

    study = cogiro_fk_study(short=short, cache=cache)
    return cached(stability_events, study) if cache else stability_events(study)


def _verdict(sol: Any) -> Any:
    """The solution's stability on its own certificate; where the float64 box leaves a pivot
    undecided, on a 30-digit certificate (:func:`sagedu.analyses.point_stability`)."""
    v = stability(sol)
    return point_stability(sol.system, sol.u) if v.index is None else v


def _counts(sets: dict) -> list[dict]:
    rob = robots.cogiro()
    from sagedu.memo import cached

    rows = []
    for name, L0 in sets.items():
        for above in (False, True):
            sols = cached(fk_search, rob, list(L0), above_anchors=above)
            verdicts = [_verdict(s) for s in sols]
            stable = [k for k, v in enumerate(verdicts) if v.stable]
            rows.append({"lengths": name, "above_anchors": above, "solutions": len(sols),
                         "stable": len(stable), "stable_solutions": [k + 1 for k in stable],
                         "indices": [v.index for v in verdicts],
                         "stable_poses": [np.asarray(sols[k].state["pose"], dtype=float).tolist()
                                          for k in stable],
                         "verdict_evidence": weakest(*(v.evidence for v in verdicts))
                         if verdicts else SEARCHED,
                         # the count is what the search found (a stopping rule), each verdict
                         # proved: the weaker of the two
                         "evidence": weakest(SEARCHED, *(v.evidence for v in verdicts)),
                         "stopped": sols.stopped})
    return rows


def cogiro_stable_counts(cache: bool = True) -> list[dict]:
    """The stable FK solutions of COGIRO at the lengths of :data:`COGIRO_LENGTH_SETS`.

    For each set of lengths and each model (suspended: :func:`sagedu.fk_search` as the preset
    says; above anchors: ``above_anchors=True``, the model the study follows), the complete
    search's solutions and the stability of each (:func:`sagedu.analyses.stability`).

    Parameters
    ----------
    cache : bool
        Keep and reuse the searches and the verdicts on disk (:mod:`sagedu.memo`).

    Returns
    -------
    list of dict
        ``lengths`` (``"preset"`` or ``"minimum-norm"``), ``above_anchors``, ``solutions``,
        ``stable`` (the count), ``stable_solutions`` (numbers from 1), ``indices`` (per
        solution), ``stable_poses``, ``verdict_evidence`` (the weakest verdict's),
        ``evidence`` (of the count: ``"searched"``, the search's stopping rule), ``stopped``.

    Examples
    --------
    >>> [r["stable"] for r in cogiro_stable_counts()]  # doctest: +SKIP
    [1, 1, 1, 1]
    """
    from sagedu.memo import cached

    return cached(_counts, COGIRO_LENGTH_SETS) if cache else _counts(COGIRO_LENGTH_SETS)


def _jump(short: bool, delta: float, search: bool) -> Jump:
    from sagedu.memo import cached

    study = cogiro_fk_study(short=short)
    k = reference_branch(study)
    solutions = None
    if search:
        L0 = past_fold_lengths(study, k, delta)
        # the same model as the study's start (its robot lifts the suspended restriction)
        solutions = cached(fk_search, robots.cogiro(), L0, above_anchors=True)
    return release_from_fold(study, study.ends[k].index, delta=delta, solutions=solutions)


def cogiro_jump(short: bool = False, cache: bool = True, delta: float = RELEASE_DELTA,
                search: bool | None = None) -> Jump:
    """Where COGIRO's platform goes past the fold of the reference branch (section IV.A).

    The branch from the IK pose (1, 0, 2) is stable from ``L0^1 = 10.489`` down to its fold
    (:func:`cogiro_fold_stability`); at ``L0^1* - delta`` the platform is released along the
    fold's unstable direction and follows the steepest descent of the energy
    (:func:`sagedu.analyses.release_from_fold`); with ``search``, the complete search at those
    lengths (:func:`sagedu.fk_search`, ``above_anchors=True`` as the study) names the
    solution it lands on.

    Parameters
    ----------
    short : bool
        From the short study (the same branch and fold).
    cache : bool
        Keep and reuse the result on disk (:mod:`sagedu.memo`).
    delta : float
        m past the fold.
    search : bool, optional
        Run the complete search at the lengths past the fold (some ten seconds); default: not
        for the short study, yes otherwise.

    Returns
    -------
    Jump

    Examples
    --------
    >>> jump = cogiro_jump()  # doctest: +SKIP
    >>> jump.lands_on + 1, jump.landing_stability.label()  # doctest: +SKIP
    (2, 'stable')
    """
    from sagedu.memo import cached

    search = not short if search is None else search
    return cached(_jump, short, delta, search) if cache else _jump(short, delta, search)


def format_stability_IV(branches: list[BranchStability], counts: list[dict],
                        jump: Jump | None) -> str:
    """The stability table of section IV.A: the index per branch, the stable FK solutions at
    both sets of lengths, and the jump from the reference branch's fold.

    Parameters
    ----------
    branches : list of BranchStability
    counts : list of dict
        :func:`cogiro_stable_counts`.
    jump : Jump or None

    Returns
    -------
    str

    Examples
    --------
    >>> print(format_stability_IV([], [], None))
    Stability (issue 20): the index of K (negative stiffness eigenvalues) along each branch
      branch  start  end  end kind  folds: index before -> after (stable side)
      ------  -----  ---  --------  --------------------------------------
    """
    def ix(s) -> str:
        return "?" if s.index is None else str(s.index)

    lines = ["Stability (issue 20): the index of K (negative stiffness eigenvalues) along each "
             "branch",
             "  branch  start  end  end kind  folds: index before -> after (stable side)",
             "  ------  -----  ---  --------  --------------------------------------"]
    for b in branches:
        folds = ", ".join(f"{f.value[:7]}: {ix(f.before)}->{ix(f.after)}"
                          + {"before": " (before)", "after": " (after)", None: ""}[f.stable_side]
                          for f in b.folds)
        lines.append(f"  {b.branch + 1:>6}  {ix(b.start):>5}  {ix(b.end):>3}  {b.end_kind:>8}  "
                     f"{folds or '-'}")
    if branches:
        every = [f for b in branches for f in b.folds]
        ev = weakest(*(b.evidence for b in branches), *(f.evidence for f in every))
        lines.append(f"  the index changes by exactly one at {sum(f.changes_by_one for f in every)}"
                     f" of {len(every)} folds; each index {ev} (arb L D L^T on certified points:"
                     " the start, the last point before each turn and the first after it); "
                     "stable side: the side of the fold whose equilibrium is stable")
    if counts:
        lines += ["", "  stable FK solutions at COGIRO's pose (1, 0, 2) lengths (complete search"
                  ", each verdict proved)",
                  "  lengths       model          solutions  stable  which  indices"]
        for r in counts:
            model = "above anchors" if r["above_anchors"] else "suspended"
            lines.append(f"  {r['lengths']:<12}  {model:<13}  {r['solutions']:>9}  "
                         f"{r['stable']:>6}  {str(r['stable_solutions']):<5}  {r['indices']}")
    if jump is not None:
        lines += ["", "  the jump at the reference branch's fold:"]
        lines += ["    " + line for line in jump.describe().splitlines()]
    return "\n".join(lines)
