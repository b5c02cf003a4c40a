"""The FK search: every FK solution at given lengths that a seeded multistart finds (IV.A).

One search, :func:`fk_search`, with two sets of options:

* the default, the multistart of section IV.A: chunks of uniform starts
  (:func:`sagedu.analyses.fk_chunk`) run in order, in this process or on Dask
  (:func:`sagedu.analyses.run_chunks`), merged by certificates
  (:func:`sagedu.analyses.merge_root`) with hit counts per solution, stopped by
  :class:`sagedu.analyses.StopRule`; then, with ``hop``, every solution found seeds more by
  :func:`hop_branches` (following its branches through their folds back to the lengths);
* ``starts=HomotopyStarts(...)``, ``stop=Patience(...)``: the quick search
  (:func:`fk_solutions` is that call), starts run one at a time.

Every solution returned is certified (``"proved"``: Kantorovich, ball arithmetic, on the robot
as written) and proved distinct from the others; a certified root that is neither proved
distinct from a kept one nor proved the same is merged with it and recorded
(``unproved_identities``, :mod:`sagedu.analyses`). "No other solution" is ``"searched"``: it
holds within the region of the starts (``region``) and the budget (``max_starts``, the time
limit, the stopping rule), which :meth:`SolutionSet.to_dict` states.

Which solutions exist depends on the model's domain. The paper's suspended model (section II)
keeps every attachment below its anchor, and so do the presets (``Robot.suspended``); eq. 2-4
also hold beyond, and ``above_anchors=True`` searches there too. An independent numpy
multistart (``benchmarks/fk_baseline.py``) finds 18 solutions of COGIRO at the minimum-norm
lengths of the FK-search issue, all certified by :func:`sagedu.solvers.certify` with the check
lifted; 14 of them have some attachment above its anchor, and the 4 others are what the
suspended search finds.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from sagedu.analyses._coverage import Patience, StopRule, completeness
from sagedu.analyses._engine import (
    ChunkProgress,
    ChunkResult,
    check_search_limits,
    run_chunks,
    run_starts,
)
from sagedu.analyses._fk_starts import HomotopyStarts, fk_chunk, hanging_box
from sagedu.analyses._solutions import Solution, SolutionSet, merge_root
from sagedu.errors import Interrupted, InvalidInputError, SageduError
from sagedu.model._robot import Robot
from sagedu.solvers._newton import newton
from sagedu.systems._constructors import fk_system

__all__ = ["fk_search", "fk_solutions", "hop_branches", "check_fk_lengths"]


def check_fk_lengths(robot: Robot, L0: Any) -> None:
    """Reject lengths at which eq. 2 cannot be evaluated in float64, before any start.

    Each cable is evaluated hanging vertically with the platform's whole weight (``Fx = 0``,
    ``Fz = -m g``), the smallest forces of any start: if eq. 2 overflows there, every start
    would, and the search would only reject them one by one.
    """
    from sagedu.errors import FloatOverflowError
    from sagedu.model._cable import irvine

    L = np.asarray(L0, dtype=float)
    try:
        irvine(np.zeros_like(L), np.full_like(L, -robot.weight), L, robot.EA, robot.mu,
               robot.g)
    except FloatOverflowError as exc:
        raise FloatOverflowError(f"lengths L0 up to {float(np.max(L)):.3g} m are beyond what "
                                 f"the float64 FK search can evaluate ({exc})") from None




def hop_branches(solution: Solution, *, lengths: Sequence[int] | None = None,
                 max_folds: int = 3, max_steps: int = 600,
                 h_max: float = 0.1) -> list[np.ndarray]:
    """Roots at the same lengths reached by following a solution's branches through folds.

    Section IV follows FK branches in one length; a branch that folds turns back, and where it
    crosses the original length again it is at another FK solution of the original lengths
    (new or known). For each length ``L0_i`` and both directions, the branch is followed by
    pseudo-arclength (:func:`sagedu.follow_arclength`) through up to ``max_folds`` folds;
    every crossing of the original value after a fold is corrected by Newton at the original
    lengths.

    Parameters
    ----------
    solution : Solution
        A solution of an FK system.
    lengths : sequence of int, optional
        Cable indices (0-based) to move; default all.
    max_folds, max_steps : int
        Per branch.
    h_max : float
        Largest arclength step (scaled units).

    Returns
    -------
    list of ndarray
        Converged unknown vectors at the original lengths (not certified; see
        :func:`sagedu.analyses.merge_root`).
    """
    from sagedu.continuation._arclength import follow_arclength

    system = solution.system
    L0 = np.asarray(system.L0, dtype=float)
    out = []
    for i in range(system.robot.n) if lengths is None else lengths:
        name = f"L0_{i + 1}"
        target = float(L0[i])
        for direction in (1, -1):
            try:
                b = follow_arclength(system, solution.u, name, direction=direction, h=0.02,
                                     h_max=h_max, bounds=(0.05 * target, 3.0 * target),
                                     max_steps=max_steps, max_folds=max_folds)
            except SageduError:
                continue
            if not b.folds:
                continue
            p = b.parameters
            first = b.folds[0].index
            for k in range(first, len(p) - 1):
                if (p[k] - target) * (p[k + 1] - target) > 0 or p[k] == p[k + 1]:
                    continue
                t = (target - p[k]) / (p[k + 1] - p[k])
                guess = (1 - t) * b.points[k].u + t * b.points[k + 1].u
                try:
                    res = newton(system, guess)
                except SageduError:
                    continue
                if res.converged:
                    out.append(np.asarray(res.u, dtype=float))
    return out




# ------------------------------------------------------------------ the FK search


def fk_search(robot: Robot, L0: Any, *, seed: int = 0, chunk_size: int = 50,
              max_starts: int = 100_000, stop: StopRule | Patience | None = None,
              time_limit: float | None = None, hop: bool | str = "auto",
              workers: int | None = None, client: Any = None, scheduler: str | None = None,
              progress: bool | Callable = False, above_anchors: bool = False,
              starts: str | HomotopyStarts = "uniform") -> SolutionSet:
    """Every FK solution at lengths ``L0`` that the seeded multistart finds (section IV.A).

    With the default ``starts="uniform"``, chunks of :func:`sagedu.analyses.fk_chunk` starts
    run in order (in this process, or on Dask with ``workers``, ``client`` or ``scheduler``)
    and are merged by certificates; then, with ``hop``, every solution found seeds more by
    :func:`hop_branches`. With ``starts=HomotopyStarts(...)`` (or ``"homotopy"``) the starts
    of the quick search run one at a time in this process (:func:`fk_solutions`). The search
    stops by ``stop`` (default :class:`sagedu.analyses.StopRule` for uniform starts,
    ``Patience(60)`` for homotopy starts), ``max_starts`` or ``time_limit``.

    Parameters
    ----------
    robot : Robot
    L0 : array_like (n,)
        Rest lengths, m.
    seed : int
        The same seed and number of starts give the same solutions wherever the chunks run.
    chunk_size, max_starts : int
    stop : StopRule or Patience, optional
    time_limit : float, optional
        Seconds, checked after each chunk (after each start for homotopy starts).
    hop : bool or "auto"
        Follow every solution's branches through their folds back to ``L0``. ``"auto"``
        (default): only when the starts leave doubt, i.e. the stopping rule did not stop them
        (``max_starts`` or ``time_limit`` did), or some solution was reached by one start
        only. Hopping costs about a minute per solution on COGIRO (16 branches through their
        folds), while a search stopped by its rule had every solution hit several times;
        ``benchmarks/bench_search.py`` measures what it adds. With homotopy starts only
        ``hop=True`` hops (they keep no hit counts).
    workers, client, scheduler :
        Dask scale-out (:mod:`sagedu.analyses`, the engine); uniform starts only.
    progress : bool or callable
        True: progress on stderr (a bar on a terminal, periodic lines otherwise); a callable
        is called with the SolutionSet after each chunk (each start for homotopy starts).
    above_anchors : bool
        Also the solutions where an attachment is above its anchor. The paper's model of a
        suspended robot (section II, "we assume here that B is always below A") excludes them,
        and so does a preset (``Robot.suspended``); eq. 2-4 still hold there, and they are
        certified on the same equations with that check lifted (the solutions' systems are
        those of ``robot.replace(suspended=False)``). On COGIRO most FK
        solutions are of this kind (``benchmarks/bench_search.py``).
    starts : "uniform", "homotopy" or HomotopyStarts
        Where the starts come from (:mod:`sagedu.analyses`, the FK starts).

    Returns
    -------
    SolutionSet
        Certified solutions (``evidence = "proved"``), pairwise proved distinct; for uniform
        starts ``hits`` and ``first_found`` per solution, ``coverage`` and
        ``estimated_total`` (:func:`sagedu.analyses.completeness`); ``starts``, ``seconds``,
        ``stopped``, and the set's ``evidence = "searched"`` with its ``region`` and budget.

    Raises
    ------
    sagedu.errors.Interrupted
        On Ctrl-C, with the SolutionSet found so far (``partial = True``).
    InvalidInputError
        Invalid options, or lengths for which eq. 2 overflows float64
        (:func:`check_fk_lengths`).

    Examples
    --------
    >>> from sagedu import robots
    >>> L0 = [13.97, 19.10, 18.39, 11.31, 8.77, 15.69]
    >>> sols = fk_search(robots.marionet_crane(), L0, max_starts=100, hop=False)  # doctest: +SKIP
    >>> len(sols) >= 1, sols.coverage > 0  # doctest: +SKIP
    (True, True)
    """
    if above_anchors and robot.suspended:
        robot = robot.replace(suspended=False)
    if hop not in (True, False, "auto"):
        raise InvalidInputError(f"hop must be True, False or 'auto', not {hop!r}")
    if starts == "homotopy":
        starts = HomotopyStarts()
    if not (starts == "uniform" or isinstance(starts, HomotopyStarts)):
        raise InvalidInputError(f"starts must be 'uniform', 'homotopy' or a HomotopyStarts, "
                                f"not {starts!r}")
    if isinstance(starts, HomotopyStarts):
        if workers or client is not None or scheduler is not None:
            raise InvalidInputError("homotopy starts share their state and run in this "
                                    "process: no workers, client or scheduler")
        rule = Patience() if stop is None else stop
        if not isinstance(rule, Patience):
            raise InvalidInputError("homotopy starts stop by Patience (no hit statistics)")
        check_search_limits(max_starts, rule.patience, time_limit)
        target = fk_system(robot, L0)
        check_fk_lengths(robot, target.L0)
        sols = SolutionSet(time_limit=time_limit, region=starts.region(target))
        attempt = starts.attempts(target, seed)  # the options are checked before any start
        sols = run_starts(attempt, max_starts, rule.patience, progress, "FK starts",
                          time_limit, sols)
        sols.region.update(seed=seed, attachments_above_anchors=bool(above_anchors))
        if hop is True:
            _hop_all(target, sols, time.perf_counter() - sols.seconds)
        return sols
    return _uniform_search(robot, L0, seed=seed, chunk_size=chunk_size, max_starts=max_starts,
                           rule=StopRule() if stop is None else stop, time_limit=time_limit,
                           hop=hop, workers=workers, client=client, scheduler=scheduler,
                           progress=progress, above_anchors=above_anchors)


def _hop_all(target: Any, sols: SolutionSet, t0: float) -> None:
    """Branch hopping from every solution, those found by hopping included (hits stay 0)."""
    found, hits, first = sols.solutions, sols.hits, sols.first_found
    k = 0
    while k < len(found):  # solutions found by hopping hop in turn
        for u in hop_branches(found[k]):
            j, new = merge_root(target, u, found, sols.rejected,
                                unproved=sols.unproved_identities, start=-1)
            if new:  # found by hopping: no start reached it
                if hits or first:
                    hits.append(0)
                    first.append(-1)
                sols.history.append((-1, time.perf_counter() - t0, len(found)))
        k += 1
    sols.region["hop"] = True


def _uniform_search(robot: Robot, L0: Any, *, seed: int, chunk_size: int, max_starts: int,
                    rule: StopRule | Patience, time_limit: float | None, hop: bool | str,
                    workers: int | None, client: Any, scheduler: str | None,
                    progress: bool | Callable, above_anchors: bool) -> SolutionSet:
    """:func:`fk_search` with uniform starts, in chunks."""
    target = fk_system(robot, L0)
    check_fk_lengths(robot, target.L0)  # lengths float64 cannot evaluate: an error up front
    L0f = np.asarray(target.L0, dtype=float)
    lo, hi = hanging_box(robot, L0f)
    sols = SolutionSet(max_starts=max_starts, time_limit=time_limit, stop_rule=rule.to_dict(),
                       region={"kind": "FK", "starts": "positions uniform in the box, "
                               "orientations uniform over SO(3), exact catenaries",
                               "box": [lo.tolist(), hi.tolist()], "seed": seed,
                               "attachments_above_anchors": not robot.suspended, "hop": False})
    found, hits, first = sols.solutions, sols.hits, sols.first_found
    t0 = time.perf_counter()
    callback = progress if callable(progress) else None
    bar = ChunkProgress(progress is True, "FK search")
    done = {"starts": 0}

    def merge(res: ChunkResult) -> None:
        for reason, count in res.rejected.items():
            sols.rejected[reason] = sols.rejected.get(reason, 0) + count
        reached: dict[int, set] = {}  # start -> the solutions its roots are
        for start, u in res.roots:
            try:
                k, new = merge_root(target, u, found, sols.rejected,
                                    unproved=sols.unproved_identities, start=start)
            except SageduError:
                sols.reject("start outside the model's domain")
                continue
            if new:
                hits.append(0)
                first.append(start)
                sols.history.append((start + 1, time.perf_counter() - t0, len(found)))
            if k >= 0:
                reached.setdefault(start, set()).add(k)
        for ks in reached.values():
            for k in ks:
                hits[k] += 1
        for start, u in res.failed:
            singular_fallback(start, u)

    def singular_fallback(start: int, u: np.ndarray) -> None:
        # a start next to a root where J_FK is rank-deficient: kept apart, with its ranks
        # (sagedu.analyses), within the searches' budget of tries
        from sagedu.analyses._singular_roots import singular_root
        from sagedu.analyses._solutions import SINGULAR_TRIES

        if sols.singular_tries >= SINGULAR_TRIES:
            return
        sols.singular_tries += 1
        try:
            root, sing = singular_root(target, u)
        except SageduError:
            return
        if sing is not None:
            sols.add_singular(sing)
        elif root is not None:
            k, new = merge_root(target, root, found, sols.rejected,
                                unproved=sols.unproved_identities, start=start)
            if new:
                hits.append(1)
                first.append(start)

    def status(starts: int) -> None:
        c = completeness(hits)
        sols.starts, sols.coverage, sols.estimated_total = starts, c.coverage, c.estimated_total
        bar.update(starts, starts - done["starts"], c)
        done["starts"] = starts
        if callback is not None:
            callback(sols)

    def should_stop(starts: int) -> str:
        last_new = max((f + 1 for f in first), default=0)
        c = completeness(hits)
        if hits and rule.done(starts, c, last_new):
            return rule.reason(starts, c, last_new)
        return ""

    try:
        state = run_chunks(fk_chunk, (robot, L0f), merge, seed=seed, chunk_size=chunk_size,
                           max_starts=max_starts, stop=should_stop, time_limit=time_limit,
                           workers=workers, client=client, scheduler=scheduler,
                           on_chunk=status)
        interrupted = state["interrupted"]
        sols.stopped, sols.stopped_by_rule = state["stopped"], state["by_rule"]
        if hop == "auto":
            hop = not state["by_rule"] or completeness(hits).singletons > 0
        if hop and not interrupted:
            _hop_all(target, sols, t0)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        bar.close()
    c = completeness(hits)
    sols.coverage, sols.estimated_total = c.coverage, c.estimated_total
    sols.seconds = time.perf_counter() - t0
    if interrupted:
        sols.stopped, sols.partial, sols.stopped_by_rule = "interrupted", True, False
        raise Interrupted(sols, "FK search")
    return sols


def fk_solutions(robot: Robot, L0: Any, *, seed: int = 0, max_starts: int = 400,
                 patience: int = 60, center: Any = None, spread: Any = None,
                 angle_spread: float = 0.15, direct_angle: float = math.pi,
                 deflation: bool = True, progress: bool | Callable = False,
                 time_limit: float | None = None) -> SolutionSet:
    """The quick FK search: :func:`fk_search` with homotopy starts and patience.

    ``fk_search(robot, L0, starts=HomotopyStarts(center, spread, angle_spread, direct_angle,
    deflation), stop=Patience(patience), hop=False, seed=seed, max_starts=max_starts,
    progress=progress, time_limit=time_limit)``: a few hundred starts near the workspace
    centre and below the anchors (:class:`sagedu.analyses.HomotopyStarts`), stopped after
    ``patience`` consecutive starts that found nothing new. The multistart of section IV.A,
    with its hit statistics, is :func:`fk_search`'s default.

    Parameters
    ----------
    robot : Robot
    L0 : array (n,)
    seed, max_starts, patience : as in :func:`sagedu.ik_solutions`.
    center, spread, angle_spread, direct_angle, deflation :
        The starts (:class:`sagedu.analyses.HomotopyStarts`).
    progress : bool or callable
        As in :func:`sagedu.ik_solutions`.
    time_limit : float, optional
        Stop after that many seconds.

    Returns
    -------
    SolutionSet
        ``history`` lists ``(start, seconds, solutions found)`` at each new solution; roots
        where ``J_FK`` is singular are in ``singular`` (as in :func:`sagedu.ik_solutions`).

    Raises
    ------
    sagedu.errors.Interrupted
        On Ctrl-C, with the partial SolutionSet.
    InvalidInputError
        Lengths for which eq. 2 overflows float64 (:func:`check_fk_lengths`).
        ``L0`` is invalid (as :func:`sagedu.systems.fk_system`), or ``center``/``spread``
        do not have 3 components.

    Examples
    --------
    The FK of COGIRO at the lengths of its IK at the paper's pose (section IV.A; a search of
    a minute or more, see the README):

    >>> from sagedu import robots
    >>> from sagedu.paper import cogiro_lengths
    >>> normal, _ = cogiro_lengths()  # doctest: +SKIP
    >>> sols = fk_solutions(robots.cogiro(), normal.L0, time_limit=60)  # doctest: +SKIP
    >>> any(np.allclose(s.pose.position, [1.0, 0.0, 2.0], atol=1e-6)
    ...     for s in sols)  # doctest: +SKIP
    True
    """
    check_search_limits(max_starts, patience, time_limit)
    return fk_search(robot, L0, seed=seed, max_starts=max_starts, stop=Patience(patience),
                     time_limit=time_limit, hop=False, progress=progress,
                     starts=HomotopyStarts(center, spread, angle_spread, direct_angle,
                                           deflation))
