"""Seeded multistart searches in chunks, with a completeness estimate, in-process or on Dask.

A search for all the solutions of a kinematic system (paper section IV.A needs every FK
solution of COGIRO) is a multistart: many random starts, each run by Newton to a root or to
nothing. This module is the engine every search shares:

* **Chunks.** Starts are numbered; chunk ``k`` holds starts ``k * size ... (k + 1) * size - 1``
  and draws its random numbers from ``numpy.random.default_rng([seed, k])`` alone, so that a
  chunk gives the same roots wherever it runs. Chunks are merged in their order, and the
  stopping rule is evaluated after each merge: the same seed and number of starts give the same
  set of solutions whether the chunks run in this process or on a Dask cluster.
* **Merging.** A converged start is polished and compared with the solutions kept: within
  :data:`SAME_ROOT` (scaled) of one, it is a new *hit* of it (statistics, no claim); otherwise
  it is certified (Kantorovich, :func:`sagedu.solvers.certify`) and kept only if its
  certificate proves it distinct from every kept one (:meth:`Certificate.distinct_from`).
* **Knowing when to stop.** Each solution records how many starts reached it (``hits``) and the
  first start that did (``first_found``). From the numbers ``f1`` and ``f2`` of solutions hit
  once and twice among ``N`` successful starts, the Good-Turing estimate of the probability that
  the next successful start finds a solution not yet seen is ``f1 / N`` (``coverage = 1 - f1 /
  N``) and the bias-corrected Chao1 estimate of the number of solutions is ``S + f1 (f1 - 1) /
  (2 (f2 + 1))``. The default stopping rule waits until both say that little is left.
* **Scale-out.** ``workers=N`` runs the chunks on a :class:`dask.distributed.LocalCluster` bound
  to 127.0.0.1; ``client=`` (a :class:`dask.distributed.Client`) or ``scheduler=`` (its
  address) on an existing cluster. The default runs in this process: Dask is imported only when
  asked for.

The FK starts (:func:`fk_chunk`) follow what a complete search needs: a position drawn uniformly
in the region where the platform can hang, an orientation drawn uniformly over all of SO(3)
(a random unit quaternion), each cable the exact catenary of its target length at that pose
(:func:`sagedu.cable_forces`), then the reduced Newton in the pose
(:func:`sagedu.analyses.reduced_fk`) and, where it fails, damped Newton on the full system
(:func:`sagedu.solvers`), both keeping ``Fx > 0`` and ``L0 > 0``. Both work in roll-pitch-yaw
angles, which are regular except at ``pitch = +-pi/2``; a start whose Newton fails near there
is run again by :func:`twist_newton`, whose rotation steps ``R <- exp([omega]x) R`` are
regular at every rotation (angles are only how the result is written, canonical ones).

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
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagedu.errors import InvalidInputError, SageduError
from sagedu.model._kinematics import cable_geometry
from sagedu.model._pose import angles_from_rotation, rotation_matrix
from sagedu.model._robot import Robot
from sagedu.solvers._certify import certify
from sagedu.solvers._newton import newton

__all__ = ["Completeness", "completeness", "StopRule", "ChunkResult", "fk_chunk",
           "sample_rotations", "hanging_box", "rotation_step", "twist_jacobian", "twist_newton",
           "run_chunks", "merge_root", "hop_branches", "fk_search", "SAME_ROOT"]

#: Failed starts per chunk whose last iterate is kept for the singular-root fallback
FAILED_KEPT = 2

#: ``|cos(pitch)|`` below which a start whose Newton failed in angle coordinates is run
#: again by :func:`twist_newton` (within 6 degrees of the lock; measured on COGIRO, preset
#: lengths, 1500 starts: 0.3 rescued 7 of 108 starts, all to solutions hit hundreds of times,
#: for 45 % of the search's time; 0.1 costs 20 %)
GIMBAL_LOCK = 0.1

#: Two converged starts closer than this (max-norm in the systems' natural scales) are counted
#: as hits of one solution without a new certificate.
SAME_ROOT = 1e-8


# ------------------------------------------------------------------ completeness


@dataclass(frozen=True)
class Completeness:
    """How complete a multistart search looks, from how often each solution was hit.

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
    """When a multistart search stops by itself (besides its start and time limits).

    Stop when all of these hold:

    * at least ``min_starts`` starts and ``min_successes`` successful ones;
    * the Good-Turing probability of a new solution, ``1 - coverage``, is at most
      ``new_rate``, and the Chao1 estimate of solutions not yet seen is at most ``missing``;
    * at least ``factor`` times as many starts as when the last new solution was found;
    * every solution that starts reached was reached at least ``min_hits`` times.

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
        """Whether the search may stop after ``starts`` starts with completeness ``c``, the
        last new solution having been found at start ``last_new``."""
        return (starts >= self.min_starts and c.successes >= self.min_successes
                and 1.0 - c.coverage <= self.new_rate and c.estimated_missing <= self.missing
                and starts >= self.factor * last_new and c.rarest >= self.min_hits)


# ------------------------------------------------------------------ FK starts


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


def sample_rotations(rng: np.random.Generator, k: int) -> np.ndarray:
    """``k`` rotation matrices drawn uniformly over SO(3) (Haar measure).

    A unit quaternion with independent standard normal components is uniform on the 3-sphere,
    and the sphere covers SO(3) twice, uniformly.

    Returns
    -------
    ndarray (k, 3, 3)

    Examples
    --------
    >>> R = sample_rotations(np.random.default_rng(0), 4)
    >>> bool(np.allclose(R @ R.transpose(0, 2, 1), np.eye(3)))
    True
    >>> bool(np.allclose(np.linalg.det(R), 1))
    True
    """
    q = rng.standard_normal((k, 4))
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], axis=1)


def hanging_box(robot: Robot, L0) -> tuple[np.ndarray, np.ndarray]:
    """The box where the centre of mass of a suspended platform on cables ``L0`` can be.

    Inside the anchors' horizontal extent (a suspended platform hangs between them), below the
    lowest anchor, and above it by at most the longest cable (plus the platform's size).

    Returns
    -------
    lo, hi : ndarray (3,)

    Examples
    --------
    >>> from sagedu import robots
    >>> lo, hi = hanging_box(robots.marionet_crane(), [10.0] * 6)
    >>> bool(hi[2] <= 8.649)
    True
    """
    A = np.asarray(robot.A, dtype=float)
    size = float(np.max(np.linalg.norm(np.asarray(robot.B_rel, dtype=float), axis=1)))
    low, high = A.min(axis=0), A.max(axis=0)
    depth = float(np.max(np.asarray(L0, dtype=float))) + size
    return np.array([low[0], low[1], low[2] - depth]), np.array([high[0], high[1], low[2]])


def rotation_step(q, W) -> np.ndarray:
    """Pose coordinates after the twist step ``W = (v, omega)``: ``C + v`` and
    ``exp([omega]x) R``, returned as canonical roll-pitch-yaw angles.

    The step is taken on the rotation matrix, so it means the same at every rotation; only its
    result is written back in angles (:func:`sagedu.model.angles_from_rotation`), which
    represent every rotation, the gimbal-locked ones (``pitch = +-pi/2``) included.

    Parameters
    ----------
    q : array (6,)
        Pose coordinates ``(x, y, z, roll, pitch, yaw)``.
    W : array (6,)
        Translation (m) and rotation vector (rad), world frame.

    Returns
    -------
    ndarray (6,)

    Examples
    --------
    A quarter turn about y from R = I lands at the gimbal lock, a further quarter turn past it:

    >>> q = rotation_step(np.zeros(6), [0, 0, 0, 0, np.pi / 2, 0])
    >>> np.round(q[4], 12)
    np.float64(1.570796326795)
    >>> R = rotation_matrix(*rotation_step(q, [0, 0, 0, 0, np.pi / 2, 0])[3:])
    >>> bool(np.allclose(R, np.diag([-1.0, 1.0, -1.0])))
    True
    """
    q = np.asarray(q, dtype=float)
    W = np.asarray(W, dtype=float)
    R = _turn(W[3:], rotation_matrix(*q[3:]))
    return np.concatenate([q[:3] + W[:3], angles_from_rotation(R, check=False)])


def _turn(w, R) -> np.ndarray:
    """``exp([w]x) R`` (Rodrigues' formula)."""
    th = math.sqrt(float(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]))
    K = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if th < 1e-8:
        a, b = 1.0, 0.5
    else:
        a, b = math.sin(th) / th, (1 - math.cos(th)) / (th * th)
    return R + a * (K @ R) + b * (K @ (K @ R))


def twist_jacobian(system, u) -> np.ndarray:
    """``dF/du`` of an FK system with its pose columns for the twist ``W`` (eq. 6-7).

    Regular at every rotation (the angle coordinates are not). Away from the gimbal lock it is
    the compiled pose Jacobian times ``T^-1`` on the angle columns (:mod:`sagedu.model`); near
    it (``|cos(pitch)| < 0.5``), the twist kernel itself
    (:func:`sagedu.model.jacobian` with ``wrt="twist"``).

    Examples
    --------
    >>> from sagedu import robots
    >>> from sagedu.systems import fk_system
    >>> fk = fk_system(robots.marionet_crane(), np.full(6, 12.0))
    >>> u = fk.pack(q=[1.0, 11.0, 2.0, 0.2, 1.0, -0.4], Fx=np.full(6, 100.0),
    ...             Fz=np.full(6, -60.0), alpha=np.linspace(0, 3, 6))
    >>> bool(np.allclose(twist_jacobian(fk, u), fk.jacobian(u, wrt="twist")))
    True
    """
    from sagedu.model._pose import angular_velocity_matrix

    q = np.asarray(u[:6], dtype=float)
    if abs(math.cos(q[4])) < 0.5:
        return system.jacobian(u, wrt="twist")
    J = np.array(system.jacobian(u), dtype=float)
    J[:, 3:6] = np.linalg.solve(angular_velocity_matrix(*q[3:]).T, J[:, 3:6].T).T
    return J


def twist_newton(system, u0, max_iter: int = 60, tol: float = 1e-10):
    """Damped Newton on an FK system whose rotation steps are twists (:func:`rotation_step`).

    Each step solves ``J_W d = -F`` (:func:`twist_jacobian`), is cut to keep every ``Fx`` and
    ``L0`` positive (at most 90 % of the way to 0), and is halved until the 2-norm of the
    scaled residual decreases (Armijo). A start at any rotation, a flipped platform or the
    gimbal lock, is treated alike. Float64; the result is for :func:`merge_root` to polish
    and certify.

    Parameters
    ----------
    system : System
        An FK system (6 pose unknowns first).
    u0 : array
        The start.
    max_iter : int
    tol : float
        Converged when the scaled residual (max-norm) is below ``tol``.

    Returns
    -------
    u : ndarray
        The last iterate.
    converged : bool

    Examples
    --------
    MARIONET-CRANE's FK at the lengths of an IK solution, from 5 cm and 0.1 rad off:

    >>> from sagedu import robots, ik_solutions, Pose
    >>> from sagedu.systems import fk_system
    >>> ik = ik_solutions(robots.marionet_crane(), Pose([1.196, 11.83, 2.0]))[0]
    >>> fk = fk_system(robots.marionet_crane(), ik.L0)
    >>> u0 = fk.pack(q=[1.15, 11.8, 2.05, 0.1, -0.1, 0.1], Fx=ik.Fx, Fz=ik.Fz, alpha=ik.alpha)
    >>> u, ok = twist_newton(fk, u0)
    >>> ok, bool(np.allclose(u[:6], [1.196, 11.83, 2.0, 0, 0, 0], atol=1e-8))
    (True, True)
    """
    scale = system.equation_scale
    pos = system.positive
    u = np.array(u0, dtype=float)

    def value(v):
        try:
            F = np.asarray(system.residual(v), dtype=float) / scale
        except SageduError:
            return None, math.inf
        phi = float(F @ F)
        return F, phi if math.isfinite(phi) else math.inf

    F, phi = value(u)
    if F is None:
        return u, False
    R = rotation_matrix(*u[3:6])  # carried along: the angles are only its coordinates
    for _ in range(max_iter):
        if float(np.max(np.abs(F))) < tol:
            return u, True
        try:
            d = np.linalg.solve(twist_jacobian(system, u) / scale[:, None], -F)
        except (SageduError, np.linalg.LinAlgError):
            return u, False
        if not np.isfinite(d).all():
            return u, False
        t = 1.0
        shrink = pos[d[pos] < 0]
        if len(shrink):
            t = min(t, float(np.min(0.9 * u[shrink] / -d[shrink])))
        trial = u.copy()
        while t > 1e-8:
            Rt = _turn(t * d[3:6], R)
            trial[:3] = u[:3] + t * d[:3]
            trial[3:6] = angles_from_rotation(Rt, check=False)
            trial[6:] = u[6:] + t * d[6:]
            Ft, pt = value(trial)
            if Ft is not None and pt <= (1 - 2e-4 * t) * phi:
                break
            t /= 2
        else:
            return u, False
        u, F, phi, R = trial, Ft, pt, Rt
    return u, float(np.max(np.abs(F))) < tol


def fk_chunk(robot: Robot, L0, seed: int, chunk: int, size: int) -> ChunkResult:
    """Run starts ``chunk * size`` to ``(chunk + 1) * size - 1`` of the FK search at ``L0``.

    Each start: a position uniform in :func:`hanging_box`, an orientation uniform over SO(3)
    (:func:`sample_rotations`), the exact catenary of each target length at that pose; then
    :func:`sagedu.analyses.reduced_fk` (Newton in the 6 pose coordinates, eq. 2 and 3 held
    exactly) and, if it fails, damped Newton on the full FK system, and if that fails within
    :data:`GIMBAL_LOCK` of ``pitch = +-pi/2``, :func:`twist_newton`. A start that puts an
    attachment above its anchor is rejected for a suspended robot. Everything a start uses
    comes from ``default_rng([seed, chunk])``: a pure function of its arguments, so that it can
    run anywhere (a Dask worker) and give the same roots.

    Parameters
    ----------
    robot : Robot
    L0 : array_like (n,)
        The target rest lengths, m.
    seed, chunk, size : int

    Returns
    -------
    ChunkResult
        Converged roots (not yet certified; :func:`run_chunks` certifies and merges).

    Examples
    --------
    >>> from sagedu import robots
    >>> r = fk_chunk(robots.marionet_crane(), [13.97, 19.10, 18.39, 11.31, 8.77, 15.69], 0, 0, 2)
    >>> len(r.roots) + sum(r.rejected.values())
    2
    """
    from sagedu.analyses._solutions import reduced_fk
    from sagedu.model._cable import cable_forces
    from sagedu.systems._constructors import fk_system

    t0 = time.perf_counter()
    target = fk_system(robot, L0)
    L0f = np.asarray(target.L0, dtype=float)
    out = ChunkResult(chunk)
    rng = np.random.default_rng([seed, chunk])
    lo, hi = hanging_box(robot, L0f)
    positions = rng.uniform(lo, hi, (size, 3))
    rotations = sample_rotations(rng, size)
    for j in range(size):
        start = chunk * size + j
        q = np.concatenate([positions[j], angles_from_rotation(rotations[j])])
        d, _ = cable_geometry(robot, q)
        if robot.suspended and not (d[:, 2] < 0).all():
            out.reject("start pose: an attachment above its anchor")
            continue
        try:
            u = reduced_fk(target, q)
            if u is None:
                Fx, Fz = cable_forces(np.hypot(d[:, 0], d[:, 1]), d[:, 2], L0f, robot.EA,
                                      robot.mu, robot.g)
                u0 = target.pack(q=q, Fx=Fx, Fz=Fz, alpha=np.arctan2(d[:, 1], d[:, 0]))
                res = newton(target, u0)
                last = np.asarray(res.u, dtype=float)
                u = last if res.converged else None
                if u is None and abs(math.cos(last[4])) < GIMBAL_LOCK:
                    # the angles degrade near pitch = +-pi/2: again with twist steps, which
                    # do not (they are slower, so only here)
                    last, ok = twist_newton(target, u0)
                    u = last if ok else None
                if u is None and len(out.failed) < FAILED_KEPT:
                    out.failed.append((start, last))
        except SageduError:
            out.reject("start outside the model's domain")
            continue
        if u is None:
            out.reject("newton did not converge")
            continue
        out.roots.append((start, np.asarray(u, dtype=float)))
    out.seconds = time.perf_counter() - t0
    return out


# ------------------------------------------------------------------ the engine


class _Progress:
    """Progress on stderr: a tqdm bar on a terminal, periodic plain lines otherwise."""

    def __init__(self, enabled: bool, desc: str, every: float = 5.0):
        self.enabled, self.desc, self.every = enabled, desc, every
        self.bar = None
        self.last = time.perf_counter()
        if enabled and sys.stderr.isatty():
            from tqdm.auto import tqdm

            self.bar = tqdm(desc=desc, unit="start", leave=False, file=sys.stderr)

    def update(self, starts_done: int, n_new: int, c: Completeness) -> None:
        if not self.enabled:
            return
        text = (f"{c.found} solutions, coverage {c.coverage:.3f}, "
                f"estimated total {c.estimated_total:.1f}")
        if self.bar is not None:
            self.bar.update(n_new)
            self.bar.set_postfix_str(text)
        elif time.perf_counter() - self.last >= self.every:
            self.last = time.perf_counter()
            print(f"{self.desc}: {starts_done} starts, {text}", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _client_for(workers: int | None, client, scheduler: str | None):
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
               *, seed: int, chunk_size: int, max_starts: int, stop: Callable[[int], bool],
               time_limit: float | None = None, workers: int | None = None, client=None,
               scheduler: str | None = None, on_chunk: Callable | None = None) -> dict:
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
        ``stop(starts_done)`` after each merge: True ends the search.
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
        ``starts`` (merged), ``chunks``, ``stopped`` (why), ``interrupted`` (bool).
    """
    if chunk_size < 1 or max_starts < 1:
        raise InvalidInputError("chunk_size and max_starts must be >= 1")
    n_chunks = -(-max_starts // chunk_size)
    t0 = time.perf_counter()
    dask_client, cluster = _client_for(workers, client, scheduler)
    state: dict[str, Any] = {"starts": 0, "chunks": 0, "interrupted": False,
                             "stopped": f"max_starts = {max_starts} reached"}

    def merged(res: ChunkResult) -> bool:
        merge(res)
        state["chunks"] += 1
        state["starts"] = min(max_starts, state["chunks"] * chunk_size)
        if on_chunk is not None:
            on_chunk(state["starts"])
        if stop(state["starts"]):
            state["stopped"] = "completeness estimate reached"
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


def merge_root(system, u, solutions: list, rejected: dict) -> tuple[int, bool]:
    """Fold one converged start into the kept solutions (module docstring, "Merging").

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

    Returns
    -------
    index : int
        The solution ``u`` is (or became), -1 if it was rejected.
    new : bool
        Whether it is a new, certified, provably distinct solution.
    """
    from sagedu.analyses._solutions import Solution

    def reject(reason):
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
            return k, False
    cert = certify(system, u)
    if not cert.certified:
        return reject("not certified")
    for k, s in enumerate(solutions):
        if not cert.distinct_from(s.certificate):
            return k, False
    solutions.append(Solution(u, system, cert))
    return len(solutions) - 1, True


# ------------------------------------------------------------------ branch hopping


def hop_branches(solution, *, lengths: Sequence[int] | None = None, max_folds: int = 3,
                 max_steps: int = 600, h_max: float = 0.1) -> list[np.ndarray]:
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
        :func:`merge_root`).
    """
    from sagedu.continuation._continuation import follow_arclength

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


def fk_search(robot: Robot, L0, *, seed: int = 0, chunk_size: int = 50,
              max_starts: int = 100_000, stop: StopRule | None = None,
              time_limit: float | None = None, hop: bool | str = "auto",
              workers: int | None = None,
              client=None, scheduler: str | None = None, progress=False,
              above_anchors: bool = False):
    """Every FK solution at lengths ``L0`` that a complete multistart finds (section IV.A).

    Chunks of :func:`fk_chunk` starts run in order (in this process, or on Dask with
    ``workers``, ``client`` or ``scheduler``) and are merged by certificates; then, with
    ``hop``, every solution found seeds more by :func:`hop_branches`. The search stops by
    ``stop`` (default :class:`StopRule`), ``max_starts`` or ``time_limit``.

    Parameters
    ----------
    robot : Robot
    L0 : array_like (n,)
        Rest lengths, m.
    seed : int
        The same seed and number of starts give the same solutions wherever the chunks run.
    chunk_size, max_starts : int
    stop : StopRule, optional
    time_limit : float, optional
        Seconds, checked after each chunk.
    hop : bool or "auto"
        Follow every solution's branches through their folds back to ``L0``. ``"auto"``
        (default): only when the starts leave doubt, i.e. they stopped by ``max_starts`` or
        ``time_limit`` rather than by the completeness estimate, or some solution was reached
        by one start only. Hopping costs about a minute per solution on COGIRO (16 branches
        through their folds), while a search that stopped by its estimate had every solution
        hit several times; ``benchmarks/bench_search.py`` measures what it adds.
    workers, client, scheduler :
        Dask scale-out (module docstring).
    progress : bool or callable
        True: progress on stderr (a bar on a terminal, periodic lines otherwise); a callable
        is called with the SolutionSet after each chunk.
    above_anchors : bool
        Also the solutions where an attachment is above its anchor. The paper's model of a
        suspended robot (section II, "we assume here that B is always below A") excludes them,
        and so does a preset (``Robot.suspended``); eq. 2-4 still hold there, and they are
        certified on the same equations with that check lifted (the solutions' systems are
        those of ``robot.replace(suspended=False)``). On COGIRO most FK
        solutions are of this kind (``benchmarks/bench_search.py``).

    Returns
    -------
    SolutionSet
        ``hits`` and ``first_found`` per solution, ``coverage`` and ``estimated_total``
        (:func:`completeness`), ``starts``, ``seconds``, ``stopped``.

    Raises
    ------
    sagedu.errors.Interrupted
        On Ctrl-C, with the SolutionSet found so far (``partial = True``).

    Examples
    --------
    >>> from sagedu import robots
    >>> L0 = [13.97, 19.10, 18.39, 11.31, 8.77, 15.69]
    >>> sols = fk_search(robots.marionet_crane(), L0, max_starts=100, hop=False)  # doctest: +SKIP
    >>> len(sols) >= 1, sols.coverage > 0  # doctest: +SKIP
    (True, True)
    """
    from sagedu.analyses._solutions import SolutionSet, check_fk_lengths
    from sagedu.errors import Interrupted
    from sagedu.systems._constructors import fk_system

    if above_anchors and robot.suspended:
        robot = robot.replace(suspended=False)
    if hop not in (True, False, "auto"):
        raise InvalidInputError(f"hop must be True, False or 'auto', not {hop!r}")
    target = fk_system(robot, L0)
    check_fk_lengths(robot, target.L0)  # lengths float64 cannot evaluate: an error up front
    stop = StopRule() if stop is None else stop
    sols = SolutionSet(max_starts=max_starts)
    found, hits, first = sols.solutions, sols.hits, sols.first_found
    t0 = time.perf_counter()
    callback = progress if callable(progress) else None
    bar = _Progress(progress is True, "FK search")
    done = {"starts": 0}

    def merge(res: ChunkResult) -> None:
        for reason, count in res.rejected.items():
            sols.rejected[reason] = sols.rejected.get(reason, 0) + count
        reached: dict[int, set] = {}  # start -> the solutions its roots are
        for start, u in res.roots:
            try:
                k, new = merge_root(target, u, found, sols.rejected)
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

    def singular_fallback(start: int, u) -> None:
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
            k, new = merge_root(target, root, found, sols.rejected)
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

    def should_stop(starts: int) -> bool:
        last_new = max((f + 1 for f in first), default=0)
        return bool(hits) and stop.done(starts, completeness(hits), last_new)

    try:
        state = run_chunks(fk_chunk, (robot, np.asarray(target.L0, dtype=float)), merge,
                           seed=seed, chunk_size=chunk_size, max_starts=max_starts,
                           stop=should_stop, time_limit=time_limit, workers=workers,
                           client=client, scheduler=scheduler, on_chunk=status)
        interrupted = state["interrupted"]
        sols.stopped = state["stopped"]
        if hop == "auto":
            hop = (state["stopped"] != "completeness estimate reached"
                   or completeness(hits).singletons > 0)
        if hop and not interrupted:
            k = 0
            while k < len(found):  # solutions found by hopping hop in turn
                for u in hop_branches(found[k]):
                    j, new = merge_root(target, u, found, sols.rejected)
                    if new:  # found by hopping: no start reached it (hits stay 0)
                        hits.append(0)
                        first.append(-1)
                        sols.history.append((-1, time.perf_counter() - t0, len(found)))
                k += 1
    except KeyboardInterrupt:
        interrupted = True
    finally:
        bar.close()
    c = completeness(hits)
    sols.coverage, sols.estimated_total = c.coverage, c.estimated_total
    sols.seconds = time.perf_counter() - t0
    if interrupted:
        sols.stopped, sols.partial = "interrupted", True
        raise Interrupted(sols, "FK search")
    return sols
