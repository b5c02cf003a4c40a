"""The engines that run a search's starts: chunks in this process or on Dask, or one by one.

* **Chunks** (:func:`run_chunks`). Starts are numbered; chunk ``k`` holds starts ``k * size ...
  (k + 1) * size - 1`` and draws its random numbers from ``numpy.random.default_rng([seed, k])``
  alone, so that a chunk gives the same roots wherever it runs. Chunks are merged in their
  order, and the stopping rule is read after each merge: the same seed and number of starts
  give the same set of solutions whether the chunks run in this process or on a Dask cluster.
* **Scale-out.** ``workers=N`` runs the chunks on a :class:`dask.distributed.LocalCluster` bound
  to 127.0.0.1; ``client=`` (a :class:`dask.distributed.Client`) or ``scheduler=`` (its
  address) on an existing cluster. The default runs in this process: Dask is imported only when
  asked for.
* **One start at a time** (:func:`run_starts`): the sequential searches, whose starts share
  state (one random generator, the roots already known for deflation), run in this process
  and read their stopping rule after every start.

Both stop by their rule, ``max_starts`` or a time limit, and say why (``stopped``).
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagedu.analyses._coverage import Completeness, Patience
from sagedu.analyses._solutions import Solution, SolutionSet
from sagedu.errors import Interrupted, InvalidInputError, SageduError

__all__ = ["ChunkResult", "ChunkProgress", "run_chunks", "run_starts", "check_search_limits",
           "client_for"]


@dataclass
class ChunkResult:
    """What one chunk of starts gave: converged roots and why the others failed.

    Attributes
    ----------
    chunk : int
    roots : list of (int, ndarray)
        ``(start index, unknown vector)`` of every start that converged (float64).
    failed : list of (int, ndarray)
        The last iterate of the first few starts whose Newton failed: a singular root (where
        Newton loses its quadratic convergence) may be next to them.
    rejected : dict
        Reason -> count for the starts that did not.
    seconds : float
    """

    chunk: int
    roots: list = field(default_factory=list)
    rejected: dict = field(default_factory=dict)
    seconds: float = 0.0
    failed: list = field(default_factory=list)  # (start, last iterate): a few, see fk_chunk

    def reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1



class ChunkProgress:
    """Progress on stderr: a tqdm bar on a terminal, periodic plain lines otherwise."""

    def __init__(self, enabled: bool, desc: str, every: float = 5.0) -> None:
        self.enabled, self.desc, self.every = enabled, desc, every
        self.bar = None
        self.last = time.perf_counter()
        if enabled and sys.stderr.isatty():
            from tqdm.auto import tqdm

            self.bar = tqdm(desc=desc, unit="start", leave=False, file=sys.stderr)

    def update(self, starts_done: int, n_new: int, c: Completeness) -> None:
        if not self.enabled:
            return
        text = f"{c.found} solutions, {c.singletons} of them reached by one start only"
        if self.bar is not None:
            self.bar.update(n_new)
            self.bar.set_postfix_str(text)
        elif time.perf_counter() - self.last >= self.every:
            self.last = time.perf_counter()
            print(f"{self.desc}: {starts_done} starts, {text}", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def client_for(workers: int | None, client: Any, scheduler: str | None) -> tuple[Any, Any]:
    """``(client, cluster_to_close)`` for the options, or ``(None, None)`` in-process."""
    if client is not None:
        return client, None
    if scheduler is None and not workers:
        return None, None
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as exc:
        raise InvalidInputError("running a search on Dask needs dask.distributed: "
                                "pip install 'dask[distributed]'") from exc
    if scheduler is not None:
        return Client(scheduler), None
    assert workers is not None  # (not scheduler and not workers) returned above
    if workers < 1:
        raise InvalidInputError(f"workers must be >= 1, not {workers}")
    cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address=None)
    return Client(cluster), cluster


def run_chunks(chunk_fn: Callable[..., ChunkResult], args: tuple, merge: Callable,
               *, seed: int, chunk_size: int, max_starts: int,
               stop: Callable[[int], bool | str], time_limit: float | None = None,
               workers: int | None = None, client: Any = None, scheduler: str | None = None,
               on_chunk: Callable | None = None) -> dict:
    """Run ``chunk_fn(*args, seed, k, chunk_size)`` for k = 0, 1, ... and merge in order.

    Parameters
    ----------
    chunk_fn : callable
        A pure, picklable function returning a :class:`ChunkResult`.
    args : tuple
        Its leading arguments (picklable).
    merge : callable
        ``merge(result)`` folds one chunk into the caller's state, in chunk order.
    seed, chunk_size, max_starts : int
        At most ``ceil(max_starts / chunk_size)`` chunks.
    stop : callable
        ``stop(starts_done)`` after each merge: True (or a non-empty string, the reason in
        words) ends the search.
    time_limit : float, optional
        Seconds; checked after each merge.
    workers, client, scheduler :
        Where the chunks run (module docstring). With Dask, a few chunks more than the workers
        are kept in flight and the unmerged ones are cancelled when the search stops.
    on_chunk : callable, optional
        ``on_chunk(starts_done)`` after each merge (progress).

    Returns
    -------
    dict
        ``starts`` (merged), ``chunks``, ``stopped`` (why, in words), ``by_rule`` (whether the
        stopping rule ended it, rather than a limit), ``interrupted`` (bool), ``seconds``.
    """
    if chunk_size < 1 or max_starts < 1:
        raise InvalidInputError("chunk_size and max_starts must be >= 1")
    n_chunks = -(-max_starts // chunk_size)
    t0 = time.perf_counter()
    dask_client, cluster = client_for(workers, client, scheduler)
    state: dict[str, Any] = {"starts": 0, "chunks": 0, "interrupted": False, "by_rule": False,
                             "stopped": f"max_starts = {max_starts} reached"}

    def merged(res: ChunkResult) -> bool:
        merge(res)
        state["chunks"] += 1
        state["starts"] = min(max_starts, state["chunks"] * chunk_size)
        if on_chunk is not None:
            on_chunk(state["starts"])
        why = stop(state["starts"])
        if why:
            state["stopped"] = why if isinstance(why, str) else "stopping rule met"
            state["by_rule"] = True
            return True
        if time_limit is not None and time.perf_counter() - t0 > time_limit:
            state["stopped"] = f"time limit {time_limit:g} s"
            return True
        return False

    try:
        if dask_client is None:
            for k in range(n_chunks):
                if merged(chunk_fn(*args, seed, k, chunk_size)):
                    break
        else:
            ahead = 2 * max(1, len(dask_client.scheduler_info().get("workers", {})) or 1)
            futures: dict[int, Any] = {}
            nxt = 0
            try:
                for k in range(n_chunks):
                    while nxt < n_chunks and nxt < k + ahead:
                        futures[nxt] = dask_client.submit(chunk_fn, *args, seed, nxt,
                                                          chunk_size, pure=False)
                        nxt += 1
                    if merged(futures.pop(k).result()):
                        break
            finally:
                for f in futures.values():
                    f.cancel()
    except KeyboardInterrupt:
        state["stopped"], state["interrupted"] = "interrupted", True
    finally:
        if cluster is not None:
            dask_client.close()
            cluster.close()
    state["seconds"] = time.perf_counter() - t0
    return state



def run_starts(attempt: Callable[[int, SolutionSet], Solution | None], max_starts: int,
               patience: int, progress: bool | Callable, desc: str,
               time_limit: float | None = None, sols: SolutionSet | None = None
               ) -> SolutionSet:
    """The loop of the sequential searches: ``attempt(k, sols)`` tries start k and returns the
    new Solution or None; stop after ``patience`` fruitless starts in a row (the rule
    :class:`sagedu.analyses.Patience`), ``max_starts`` or ``time_limit`` seconds. Ctrl-C raises
    :class:`sagedu.errors.Interrupted` carrying what was found (``partial = True``).

    ``sols``: the set to fill (a new one by default).

    ``progress``: False, True (a tqdm bar: starts, solutions, fruitless starts) or a callable
    ``progress(sols)`` called after every start (the CLI's status line).

    Floating-point overflow or an invalid operation inside a start (float64 cannot represent
    the model there) rejects that start instead of leaking a numpy warning or a NaN.
    """
    check_search_limits(max_starts, patience, time_limit)
    rule = Patience(patience)
    if sols is None:
        sols = SolutionSet()
    sols.patience, sols.max_starts, sols.stop_rule = patience, max_starts, rule.to_dict()
    callback = progress if callable(progress) else None
    bar = None
    if progress is True:
        from tqdm.auto import tqdm

        # no total: the search stops on patience, long before max_starts as a rule
        bar = tqdm(total=None, desc=desc, unit=" starts", leave=False)
    t0 = time.perf_counter()
    fruitless = 0
    last_new = 0
    try:
        for k in range(max_starts):
            if time_limit is not None and time.perf_counter() - t0 > time_limit:
                sols.stopped = f"time limit {time_limit:g} s"
                break
            sols.starts = k + 1
            try:
                with np.errstate(over="raise", invalid="raise", divide="raise"):
                    found = attempt(k, sols)
            except SageduError:
                sols.reject("start outside the model's domain")
                found = None
            except FloatingPointError:
                sols.reject("float64 overflow or invalid operation")
                found = None
            if found is not None:
                fruitless, last_new = 0, k + 1
                sols.history.append((k + 1, time.perf_counter() - t0, len(sols)))
            else:
                fruitless += 1
            sols.fruitless = fruitless
            if bar is not None:
                bar.update(1)
                bar.set_postfix(solutions=len(sols), singular=len(sols.singular),
                                fruitless=f"{fruitless}/{patience}")
            if callback is not None:
                callback(sols)
            if rule.done(k + 1, None, last_new):
                sols.stopped = rule.reason(k + 1, None, last_new)
                sols.stopped_by_rule = True
                break
        else:
            sols.stopped = f"max_starts = {max_starts} reached"
    except KeyboardInterrupt as exc:
        sols.stopped = "interrupted"
        sols.partial = True
        sols.seconds = time.perf_counter() - t0
        raise Interrupted(sols, desc) from exc
    finally:
        if bar is not None:
            bar.close()
    sols.seconds = time.perf_counter() - t0
    return sols


def check_search_limits(max_starts: int, patience: int, time_limit: float | None) -> None:
    """The stopping rule's parameters are checked before the first start."""
    for name, v in (("max_starts", max_starts), ("patience", patience)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise InvalidInputError(f"{name} must be an integer >= 1, got {v!r}")
    if time_limit is not None and (isinstance(time_limit, bool)
                                   or not isinstance(time_limit, (int, float))
                                   or not math.isfinite(time_limit) or time_limit <= 0):
        raise InvalidInputError(f"time_limit must be a finite number of seconds > 0, "
                                f"got {time_limit!r}")
