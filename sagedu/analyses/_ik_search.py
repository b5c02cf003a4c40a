"""The IK search: all the IK solutions at a pose that a seeded multistart finds (sec. III).

The IK at a pose has no closed form and may have many solutions (paper [21], [27]). The search
(:func:`ik_solutions`) is seeded and documented:

* The first start is the straight elastic cable carrying the minimum-norm ideal tension
  (:func:`ideal_tensions`); every other draws, for every cable, a slack ratio ``s``
  log-uniformly in ``[1e-4, max_slack]`` and sets ``L0 = chord (1 + s)``.
* Given ``L0``, each cable's forces follow from the one-cable inverse problem
  (:func:`sagedu.cable_forces`, unique), which leaves the 6 static equations in the 6 unknown
  lengths: a *reduced* Newton on those (:func:`reduced_ik`) is well behaved because every
  iterate has exact catenaries. It runs :data:`BATCH` starts side by side (each with its own
  steps: the results are those of one start at a time).
* Its end point starts the full Newton, and the root is certified and merged by the one rule
  of :mod:`sagedu.analyses` (:func:`sagedu.analyses.finish_start`: a hit of a known solution,
  a new solution proved distinct, or a merge recorded as not proved).
* The search stops after ``patience`` consecutive starts that bring nothing new
  (:class:`sagedu.analyses.Patience`), after ``max_starts`` or after a time limit; what it
  returns beyond its solutions ("no other solution") is ``"searched"`` within those starts.

With ``n > 6`` cables the IK is a family; ``n - 6`` lengths are fixed
(:func:`default_fixed_lengths`, or the caller's); with ``n < 6`` pose coordinates become
unknowns (``free``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import sagedu.compiled._jit as jit
from sagedu._docstrings import shared_docs
from sagedu.analyses._engine import check_search_limits, run_starts
from sagedu.analyses._solutions import Solution, SolutionSet, finish_start, try_singular
from sagedu.errors import InvalidInputError, SageduError
from sagedu.model._cable import cable_forces
from sagedu.model._kinematics import cable_geometry
from sagedu.model._robot import Robot
from sagedu.systems._constructors import ik_system
from sagedu.systems._system import System

__all__ = ["ik_solutions", "reduced_ik", "ideal_tensions", "default_fixed_lengths",
           "cable_reach", "BATCH"]


def cable_reach(robot: Robot, q: Any) -> tuple[np.ndarray, np.ndarray]:
    """Horizontal and vertical reach ``(x_r, z_r)`` of each cable at pose coordinates q.

    Examples
    --------
    >>> from sagedu import robots
    >>> xr, z = cable_reach(robots.marionet_crane(), [1.196, 11.83, 2.0, 0, 0, 0])
    >>> bool((xr > 0).all()), bool((z < 0).all())
    (True, True)
    """
    d, _ = cable_geometry(robot, q)
    xr = np.hypot(d[:, 0], d[:, 1])
    return xr, d[:, 2]


BATCH = 32
"""Starts whose reduced Newton runs side by side in :func:`ik_solutions`."""


def reduced_ik(system: System, L0_start: Any, max_iter: int = 60,
               tol: float = 1e-11) -> Any:
    """Solve the IK at a pose in the lengths only (module docstring); float64.

    ``L0_start`` is one start ``(n,)`` or a batch ``(K, n)``: the K reduced Newton runs go
    side by side, each with its own steps and line search, so that numpy's per-call cost is
    shared (the answer for each start is the one it gets alone).

    Returns the full unknown vector of ``system`` at the end point, or None if the reduced
    Newton fails (a list of those for a batch: hence the annotation ``Any``). The result is
    only a start: the caller runs the full Newton and certifies.

    Parameters
    ----------
    system : System
        An IK system (:func:`sagedu.systems.ik_system`); its lengths that are not unknowns
        stay fixed.
    L0_start : array (n,) or (K, n)
        Start lengths, m.
    max_iter : int
        Iterations per start.
    tol : float
        Converged when the static residual, relative to the weight, is below ``tol``.

    Returns
    -------
    ndarray or None, or a list of those
        The unknown vector at the end point of each start.

    Examples
    --------
    MARIONET-CRANE at the pose of section III.A.2, from cables 1 % longer than their chords;
    the end point solves the full IK (eq. 2 exactly, eq. 4 to the tolerance):

    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE
    >>> robot = robots.marionet_crane()
    >>> system = ik_system(robot, MARIONET_POSE)
    >>> d, _ = cable_geometry(robot, system.q)
    >>> u = reduced_ik(system, 1.01 * np.linalg.norm(d, axis=1))
    >>> bool(np.abs(system.residual(u) / system.equation_scale).max() < 1e-9)
    True
    >>> len(reduced_ik(system, np.full((3, 6), 15.0)))
    3
    """
    robot = system.robot
    n = robot.n
    starts = np.asarray(L0_start, dtype=float)
    single = starts.ndim == 1
    starts = starts.reshape(-1, n)
    K = len(starts)
    xr, z = cable_reach(robot, system.q)
    free = [i for i in range(n) if "L0" in system.layout.blocks
            or ("L0", i) in system.layout.extra]
    L0 = np.tile(np.asarray(system.L0, dtype=float), (K, 1))
    L0[:, free] = starts[:, free]
    EA, mu, g = robot.EA, robot.mu, robot.g
    from sagedu.model._cable import irvine_jacobian
    from sagedu.model._kinematics import static_rows

    _, r = cable_geometry(robot, system.q)
    ca, sa = np.cos(system.alpha), np.sin(system.alpha)
    scale = robot.weight

    def evaluate(L, guess):
        """Forces (exact catenaries), static residual and its scaled max norm, per row;
        a row outside the model's domain gets the norm inf."""
        try:
            Fx, Fz = cable_forces(xr, z, L, EA, mu, g, start=guess)
        except SageduError:
            if len(L) == 1:
                return np.ones_like(L), np.zeros_like(L), np.zeros((1, 6)), np.array([math.inf])
            rows = [evaluate(L[i:i + 1], None if guess is None else
                             (guess[0][i:i + 1], guess[1][i:i + 1])) for i in range(len(L))]
            return tuple(np.concatenate(c) for c in zip(*rows, strict=True))
        Es = static_rows(r, ca, sa, Fx, Fz, robot.weight)
        rn = np.max(np.abs(Es), axis=1) / scale
        rn[~(Fx > 0).all(axis=1)] = math.inf  # a cable became vertical
        return Fx, Fz, Es, rn

    Fx, Fz, Es, rn = evaluate(L0, None)
    alive = np.isfinite(rn)
    # the wrenches of unit changes of Fx_i and Fz_i (columns of eq. 5's J, split by component)
    horizontal = np.stack([ca, sa, 0 * ca], axis=1)
    colx = np.concatenate([horizontal.T, np.cross(r, horizontal).T])
    colz = np.concatenate([np.stack([0 * ca, 0 * ca, 1 + 0 * ca]),
                           np.cross(r, np.array([0.0, 0.0, 1.0])).T])
    # j, k: a start's row in a loop, then the rows of a batch's line search
    j: Any
    k: Any
    if jit.enabled() and len(free) == 6:
        # the same iteration, one start at a time, compiled (sagedu.compiled)
        L0, Fx, Fz, good = jit.reduced_ik(system, L0, free, xr, z, r, ca, sa, colx, colz,
                                          max_iter, tol)
        out = [system.pack(L0=L0[k], Fx=Fx[k], Fz=Fz[k]) if good[k] else None
               for k in range(K)]
        return out[0] if single else out
    for _ in range(max_iter):
        idx = np.flatnonzero(alive & (rn >= tol))
        if not len(idx):
            break
        Ji = irvine_jacobian(Fx[idx], Fz[idx], L0[idx], EA, mu, g)  # (m, n, 2, 3)
        dF = -np.linalg.solve(Ji[..., :2], Ji[..., 2:3])[..., 0]  # d(Fx, Fz)/dL0, (m, n, 2)
        Jr = (colx * dF[:, None, :, 0] + colz * dF[:, None, :, 1])[:, :, free]
        dL = np.full((len(idx), len(free)), np.nan)
        for j, k in enumerate(idx):
            try:
                dL[j] = np.linalg.lstsq(Jr[j], -Es[k], rcond=None)[0] if len(free) != 6 \
                    else np.linalg.solve(Jr[j], -Es[k])
            except np.linalg.LinAlgError:
                alive[k] = False
        Lf = L0[idx][:, free]
        # never more than half way to L0 = 0 in one step
        cut = np.where(dL < 0, 0.5 * Lf / np.where(dL < 0, -dL, 1.0), np.inf)
        t = np.minimum(1.0, np.min(cut, axis=1))
        searching = alive[idx].copy()
        while searching.any():
            j = np.flatnonzero(searching)
            k = idx[j]
            L_try = L0[k].copy()
            L_try[:, free] = Lf[j] + t[j, None] * dL[j]
            # first-order prediction of the forces: cable_forces then needs a step or two
            dLall = L_try - L0[k]
            guess = (np.maximum(Fx[k] + dF[j, :, 0] * dLall, 0.5 * Fx[k]),
                     Fz[k] + dF[j, :, 1] * dLall)
            Fx_t, Fz_t, Es_t, rt = evaluate(L_try, guess)
            ok = rt < (1 - 1e-4 * t[j]) * rn[k]
            acc, kk = j[ok], k[ok]
            L0[kk], Fx[kk], Fz[kk], Es[kk], rn[kk] = (L_try[ok], Fx_t[ok], Fz_t[ok], Es_t[ok],
                                                      rt[ok])
            searching[acc] = False
            t[j[~ok]] /= 2
            lost = j[~ok][t[j[~ok]] <= 1e-8]
            alive[idx[lost]] = False
            searching[lost] = False
    out = [system.pack(L0=L0[k], Fx=Fx[k], Fz=Fz[k]) if alive[k] and rn[k] <= 1e-6 else None
           for k in range(K)]
    return out[0] if single else out


@shared_docs
def ideal_tensions(robot: Robot, pose: Any) -> np.ndarray:
    """Minimum-norm tensions of the massless straight-cable model at a pose (eq. 1).

    Used only to pick the ``n - 6`` fixed lengths of an over-actuated robot
    (:func:`default_fixed_lengths`).

    Parameters
    ----------
    {robot_pose}

    Returns
    -------
    ndarray (n,)
        Tensions, N, positive when a cable pulls; the least-squares solution of
        ``J^-T tau = (0, 0, m g, 0, 0, 0)``.

    Examples
    --------
    Without sag the symmetric robot at its symmetric pose shares the weight equally:

    >>> from sagedu import robots
    >>> robot = robots.symmetric_six()
    >>> tau = ideal_tensions(robot, [0.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    >>> bool(np.allclose(tau, tau[0])), bool(tau[0] > robot.weight / 6)
    (True, True)
    """
    d, r = cable_geometry(robot, pose)
    u = -d / np.linalg.norm(d, axis=1)[:, None]  # the cable pulls the platform towards A
    W = np.concatenate([u.T, np.cross(r, u).T])
    wrench = np.array([0, 0, robot.weight, 0, 0, 0.0])
    return np.linalg.lstsq(W, wrench, rcond=None)[0]


@shared_docs
def default_fixed_lengths(robot: Robot, pose: Any) -> dict:
    """sagedu's documented choice of the ``n - 6`` extra IK conditions for ``n > 6``.

    The last ``n - 6`` cables get the length of a sagging cable whose tension is the
    minimum-norm ideal tension at the pose (:func:`ideal_tensions`, floored at a tenth of the
    mean so that no chosen cable is slack): the inextensible catenary with horizontal force
    ``H`` through A and B has length ``sqrt(z^2 + (2 H / w sinh(w x / (2 H)))^2)``, shortened
    by the elastic stretch ``tau / EA``. Any other choice is allowed through ``fixed_lengths``.

    Parameters
    ----------
    {robot_pose}

    Returns
    -------
    dict
        ``{cable index (0-based): L0}`` for cables 7 ... n; empty for ``n <= 6``.

    Examples
    --------
    COGIRO (8 cables) at the pose of section IV.A: cables 7 and 8 carry large ideal tensions
    there, so their lengths are close to their chords:

    >>> from sagedu import robots
    >>> from sagedu.paper import COGIRO_POSE
    >>> robot = robots.cogiro()
    >>> fixed = default_fixed_lengths(robot, COGIRO_POSE)
    >>> d, _ = cable_geometry(robot, COGIRO_POSE)
    >>> sorted(fixed), all(abs(fixed[i] / np.linalg.norm(d[i]) - 1) < 0.01 for i in fixed)
    ([6, 7], True)
    >>> default_fixed_lengths(robots.marionet_crane(), [1.196, 11.83, 2.0])
    {}
    """
    n = robot.n
    if n <= 6:
        return {}
    xr, z = cable_reach(robot, pose)
    chord = np.hypot(xr, z)
    tau = ideal_tensions(robot, pose)
    floor = 0.1 * float(np.mean(np.abs(tau)))
    out = {}
    for i in range(6, n):
        t = max(float(tau[i]), floor)
        H = t * xr[i] / chord[i]
        w = robot.w[i]
        L = math.sqrt(z[i] ** 2 + (2 * H / w * math.sinh(w * xr[i] / (2 * H))) ** 2)
        out[i] = float(L / (1 + t / robot.EA[i]))
    return out


def ik_solutions(robot: Robot, pose: Any, max_length: float | None = None, *, seed: int = 0,
                 max_starts: int = 2000, patience: int = 150, max_slack: float = 60.0,
                 fixed_lengths: dict | None = None, free: Sequence[str] = (),
                 progress: bool | Callable = False,
                 time_limit: float | None = None) -> SolutionSet:
    """All the IK solutions at ``pose`` that the seeded search finds (module docstring).

    Parameters
    ----------
    robot : Robot
    pose : Pose or coordinates
    max_length : float, optional
        Keep only solutions with every ``L0 <= max_length``; default: the robot's own limit.
        Pass ``math.inf`` for no limit at all.
    seed : int
        Seed of the random starts (the search is reproducible).
    max_starts, patience : int
        Stop after ``max_starts`` starts, or after ``patience`` consecutive starts that found
        nothing new.
    max_slack : float
        Largest slack ratio ``L0 / chord - 1`` of a start.
    fixed_lengths : dict, optional
        For ``n > 6``; default :func:`default_fixed_lengths`.
    free : sequence of str
        For ``n < 6``: pose coordinates that become unknowns.
    progress : bool or callable
        True: a tqdm bar; a callable: called with the SolutionSet after every start.
    time_limit : float, optional
        Stop after that many seconds.

    Returns
    -------
    SolutionSet
        Certified, pairwise distinct solutions, in the order found. A root at which ``J_IK``
        is singular (for example the symmetric pose of section III.A.1, where the solutions
        are not isolated) cannot be certified: it is in ``singular``, with its ranks, not
        among the solutions. ``rejected`` counts why starts failed.

    Raises
    ------
    sagedu.errors.Interrupted
        On Ctrl-C (a KeyboardInterrupt); its ``partial`` is the SolutionSet found so far,
        with ``partial = True``.
    InvalidInputError
        The pose or the options are invalid (as :func:`sagedu.systems.ik_system`).

    Examples
    --------
    Two starts at the pose of section III.A.2 already find two of MARIONET-CRANE's IK
    solutions (the full search finds the paper's count: ``sagedu reproduce``):

    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE
    >>> sols = ik_solutions(robots.marionet_crane(), MARIONET_POSE, max_starts=3)
    >>> len(sols) >= 2, sols.starts, all(s.certificate.certified for s in sols)
    (True, 3, True)
    >>> sols[0].certificate.distinct_from(sols[1].certificate)
    True
    """
    if max_length is None:
        max_length = robot.max_length
    if max_length is not None and (isinstance(max_length, bool) or not isinstance(
            max_length, (int, float)) or math.isnan(max_length) or max_length <= 0):
        raise InvalidInputError(f"max_length must be a number > 0 (math.inf: no limit), got "
                                f"{max_length!r}")
    if max_length is not None and math.isinf(max_length):
        max_length = None
    check_search_limits(max_starts, patience, time_limit)
    if robot.n > 6 and fixed_lengths is None:
        fixed_lengths = default_fixed_lengths(robot, pose)
    system = ik_system(robot, pose, fixed_lengths=fixed_lengths, free=free)
    xr, z = cable_reach(robot, system.q)
    chord = np.hypot(xr, z)
    rng = np.random.default_rng(seed)

    def start_lengths(k):
        """Start k's lengths: the straight elastic cables first, then random slack."""
        if k == 0 and not free:
            # first start: straight elastic cables carrying the ideal tensions
            tau = np.maximum(ideal_tensions(robot, system.q), 0.0)
            return chord / (1 + tau / robot.EA)
        slack = 10.0 ** rng.uniform(-4, math.log10(max_slack), robot.n)
        return chord * (1 + slack)

    ahead: dict[int, np.ndarray | None] = {}

    def attempt(k: int, sols: SolutionSet) -> Solution | None:
        """Start k of the IK search."""
        u0: np.ndarray | None
        if free:
            u0 = _free_start(system, start_lengths(k), xr, z)
        else:
            if k not in ahead:
                # the reduced Newton runs BATCH starts side by side (same starts, same
                # results as one by one, several times faster); the stopping rule still
                # looks at them one at a time, in order
                ks = range(k, min(k + BATCH, max_starts))
                batch = reduced_ik(system, np.array([start_lengths(j) for j in ks]))
                ahead.clear()
                ahead.update(zip(ks, batch, strict=True))
            u0 = ahead.pop(k)
        if u0 is None:
            sols.reject("reduced Newton failed")
            if k == 0 and not free:
                # the straight-cable start with the ideal tensions fails where J_IK is
                # singular at the roots (section III.A.1): look for a singular root there
                L0s = start_lengths(0)
                Fx0, Fz0 = cable_forces(xr, z, L0s, robot.EA, robot.mu, robot.g)
                try_singular(system, system.pack(L0=L0s, Fx=Fx0, Fz=Fz0), sols, max_length)
            return None
        return finish_start(system, u0, sols, max_length, start=k)

    sols = SolutionSet(time_limit=time_limit, region={
        "kind": "IK", "pose": [float(v) for v in system.q],
        "starts": "the straight elastic cables with the ideal tensions, then every cable's "
                  f"slack ratio L0 / chord - 1 log-uniform in [1e-4, {max_slack:g}]",
        "max_length": None if max_length is None else float(max_length), "seed": seed})
    return run_starts(attempt, max_starts, patience, progress, "IK starts", time_limit, sols)


def _free_start(system: System, L0s: np.ndarray, xr: np.ndarray,
                z: np.ndarray) -> np.ndarray:
    """A start of an IK with free pose coordinates: exact catenaries of lengths L0s."""
    Fx, Fz = cable_forces(xr, z, L0s, system.robot.EA, system.robot.mu, system.robot.g)
    return system.pack(L0=L0s, Fx=Fx, Fz=Fz, alpha=system.alpha)
