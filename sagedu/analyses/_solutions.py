"""All the solutions one can find: IK at a pose, FK at given lengths.

Neither problem has a closed form and both may have many solutions (paper [21], [27]). The
searches here are seeded and documented, every solution returned is certified (Kantorovich,
:mod:`sagedu.solvers`) and proved distinct from the others (disjoint existence balls, each root
unique in its ball), and each search says how many starts it used and why it stopped.

IK search (:func:`ik_solutions`)
    The first start is the straight elastic cable carrying the minimum-norm ideal tension
    (:func:`ideal_tensions`); every other draws, for every cable, a slack ratio ``s``
    log-uniformly in ``[1e-4, max_slack]`` and sets ``L0 = chord (1 + s)``. Given ``L0``, each
    cable's forces follow from the one-cable inverse problem (:func:`sagedu.cable_forces`,
    unique), which leaves the 6 static equations in the 6 unknown lengths: a *reduced* Newton
    on those is well behaved because every iterate has exact catenaries. The reduced Newton
    runs :data:`BATCH` starts side by side (each with its own steps: the results are those of
    one start at a time). Its end point starts the full Newton; a root within
    :data:`SAME_ROOT` of one already found counts as that one, any other is certified. The
    search stops after ``patience`` consecutive starts that bring nothing new, or after
    ``max_starts``.

FK search (:func:`fk_solutions`)
    A start samples a pose near the workspace centre, solves the IK there (as above, with
    :func:`default_fixed_lengths` if ``n > 6``), and carries its lengths to the target ones by
    a homotopy ``L0(t) = L0_s + t (L0 - L0_s)``,
    followed in t by warm-started Newton with step halving. At ``t = 1`` Newton is deflated
    (Farrell et al.) so that it is pushed away from the roots already known; if that brings
    nothing new, deflated Newton also starts from the start state itself with the target
    lengths. Every other start is *direct*: a pose sampled anywhere below the anchors, where
    each cable gets the exact catenary of its target length (:func:`sagedu.cable_forces`), so
    that only the 6 static equations are off; a reduced Newton in the 6 pose coordinates
    (:func:`reduced_fk`, every iterate with exact catenaries) goes from there, or deflated
    Newton on the full system if it fails. Same stopping rule.

Singular roots
    Where the system's Jacobian is singular at the roots (the symmetric pose of section III.A.1:
    rank J_IK = 15 of 18, the IK solutions are not isolated) Newton fails and no certificate
    can exist. The first IK start and starts whose Newton fails (up to
    :data:`SINGULAR_TRIES` per search) are handed to a minimum-norm Gauss-Newton
    (:func:`sagedu.analyses.singular_root`); a root it reaches with a rank-deficient
    Jacobian is kept in ``SolutionSet.singular`` with its ranks, flagged singular and not
    certified. It does not reset the stopping rule's count (a manifold of roots would keep
    the search going).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import sagedu.compiled._jit as jit
from sagedu._docstrings import shared_docs
from sagedu.continuation._continuation import walk
from sagedu.errors import Interrupted, InvalidInputError, SageduError
from sagedu.model._cable import cable_forces
from sagedu.model._kinematics import cable_geometry
from sagedu.model._layout import FK_LAYOUT
from sagedu.model._robot import Robot
from sagedu.solvers._certify import Certificate, certify
from sagedu.solvers._newton import NewtonResult, newton
from sagedu.systems._constructors import fk_system, ik_system
from sagedu.systems._state import StateView
from sagedu.systems._system import System

__all__ = ["Solution", "SolutionSet", "ik_solutions", "fk_solutions", "reduced_ik", "reduced_fk",
           "ideal_tensions", "default_fixed_lengths"]


@dataclass(frozen=True)
class Solution(StateView):
    """One certified solution: the unknown vector, its state and its certificate.

    Attributes
    ----------
    u : ndarray
        The unknown vector of ``system``.
    system : sagedu.systems.System
        The IK or FK system it solves.
    certificate : sagedu.solvers.Certificate
        Its Kantorovich certificate.

    Examples
    --------
    The FK solution of the symmetric robot at its equal-tension lengths (section III.A.1):

    >>> from sagedu.paper import symmetric_fk
    >>> from sagedu.solvers import certify
    >>> robot, fk, u = symmetric_fk()
    >>> sol = Solution(u, fk, certify(fk, u))
    >>> sol.pose.position.round(9).tolist(), bool(np.allclose(sol.Fz, -robot.weight / 6))
    ([0.0, 0.0, 2.0], True)
    >>> sorted(sol.state)
    ['Fx', 'Fz', 'L0', 'alpha', 'pose']
    """

    u: np.ndarray
    system: System
    certificate: Certificate


    def to_dict(self) -> dict:
        """JSON-ready description (the CLI's ``--json`` entries).

        Returns
        -------
        dict
            ``L0``, ``Fx``, ``Fz`` lists (and ``pose``, ``alpha`` for an FK solution), with the
            certificate's ``certified``, ``radius``, ``uniqueness_radius``, ``digits``, ``h``.

        Examples
        --------
        >>> from sagedu.paper import symmetric_fk
        >>> from sagedu.solvers import certify
        >>> robot, fk, u = symmetric_fk()
        >>> d = Solution(u, fk, certify(fk, u)).to_dict()
        >>> import json; d["certified"], round(json.loads(json.dumps(d))["pose"]["z"], 9)
        (True, 2.0)
        """
        c = self.certificate
        d = self.state_dict()
        d.update({"certified": bool(c.certified), "radius": c.existence_radius,
                  "uniqueness_radius": c.uniqueness_radius, "digits": c.digits, "h": c.h})
        return d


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
        Why the search stopped.
    rejected : dict
        Count of failed starts per reason.
    history : list of (int, float, int)
        ``(start index, seconds, count)`` at each new solution.

    Examples
    --------
    >>> sols = SolutionSet()
    >>> sols.reject("newton did not converge"); sols.reject("newton did not converge")
    >>> len(sols), sols.rejected
    (0, {'newton did not converge': 2})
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

    def __len__(self) -> int:
        return len(self.solutions)

    def __iter__(self):
        return iter(self.solutions)

    def __getitem__(self, k) -> Solution:
        return self.solutions[k]

    def add(self, sol: Solution) -> bool:
        """Keep ``sol`` if it is provably distinct from every kept solution.

        Parameters
        ----------
        sol : Solution
            A certified solution.

        Returns
        -------
        bool
            Whether it was kept.

        Examples
        --------
        A solution is kept once; the same root certified again is recognised:

        >>> from sagedu.paper import symmetric_fk
        >>> from sagedu.solvers import certify
        >>> robot, fk, u = symmetric_fk()
        >>> sols = SolutionSet()
        >>> sols.add(Solution(u, fk, certify(fk, u))), sols.add(Solution(u, fk, certify(fk, u)))
        (True, False)
        """
        for other in self.solutions:
            if not sol.certificate.distinct_from(other.certificate):
                return False
        self.solutions.append(sol)
        return True

    def reject(self, reason: str) -> None:
        """Count one failed start under ``reason`` (see the class example).

        Parameters
        ----------
        reason : str
            Why the start failed.
        """
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def add_singular(self, sing) -> bool:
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


MAX_SINGULAR = 20
"""Singular roots a search keeps (a manifold of roots would otherwise give one per start)."""

SINGULAR_TRIES = 12
"""Minimum-norm Gauss-Newton runs (:func:`sagedu.analyses.singular_root`) a search
spends on starts where Newton failed: the first start, and starts whose full Newton did not
converge, until this many have been tried."""


def _run_search(attempt, max_starts: int, patience: int, progress, desc: str,
                time_limit: float | None = None) -> SolutionSet:
    """The loop shared by the searches: ``attempt(k, sols)`` tries start k and returns the new
    Solution or None; stop after ``patience`` fruitless starts in a row, ``max_starts`` or
    ``time_limit`` seconds. Ctrl-C raises :class:`Interrupted` carrying what was found
    (``partial = True``).

    ``progress``: False, True (a tqdm bar: starts, solutions, fruitless starts) or a callable
    ``progress(sols)`` called after every start (the CLI's status line).

    Floating-point overflow or an invalid operation inside a start (float64 cannot represent
    the model there) rejects that start instead of leaking a numpy warning or a NaN.
    """
    _check_search_limits(max_starts, patience, time_limit)
    sols = SolutionSet(patience=patience, max_starts=max_starts)
    callback = progress if callable(progress) else None
    bar = None
    if progress is True:
        from tqdm.auto import tqdm

        # no total: the search stops on patience, long before max_starts as a rule
        bar = tqdm(total=None, desc=desc, unit=" starts", leave=False)
    t0 = time.perf_counter()
    fruitless = 0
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
                fruitless = 0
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
            if fruitless >= patience:
                sols.stopped = f"{patience} consecutive starts found nothing new"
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


def _check_search_limits(max_starts, patience, time_limit) -> None:
    """The stopping rule's parameters are checked before the first start."""
    for name, v in (("max_starts", max_starts), ("patience", patience)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise InvalidInputError(f"{name} must be an integer >= 1, got {v!r}")
    if time_limit is not None and (isinstance(time_limit, bool)
                                   or not isinstance(time_limit, (int, float))
                                   or not math.isfinite(time_limit) or time_limit <= 0):
        raise InvalidInputError(f"time_limit must be a finite number of seconds > 0, "
                                f"got {time_limit!r}")


# ---------------------------------------------------------------------- IK


def _geometry(robot: Robot, q):
    """Horizontal and vertical reach ``(x_r, z_r)`` of each cable at pose coordinates q."""
    d, _ = cable_geometry(robot, q)
    xr = np.hypot(d[:, 0], d[:, 1])
    return xr, d[:, 2]


BATCH = 32
"""Starts whose reduced Newton runs side by side in :func:`ik_solutions`."""

SAME_ROOT = 1e-8
"""A converged start this close (scaled max norm) to a solution already found is that
solution: it is counted as fruitless without a certificate of its own. Distinct solutions
returned are still proved distinct (disjoint balls)."""


def reduced_ik(system: System, L0_start, max_iter: int = 60, tol: float = 1e-11):
    """Solve the IK at a pose in the lengths only (module docstring); float64.

    ``L0_start`` is one start ``(n,)`` or a batch ``(K, n)``: the K reduced Newton runs go
    side by side, each with its own steps and line search, so that numpy's per-call cost is
    shared (the answer for each start is the one it gets alone).

    Returns the full unknown vector of ``system`` at the end point, or None if the reduced
    Newton fails (a list of those for a batch). The result is only a start: the caller runs
    the full Newton and certifies.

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
    xr, z = _geometry(robot, system.q)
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
def ideal_tensions(robot: Robot, pose) -> np.ndarray:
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
def default_fixed_lengths(robot: Robot, pose) -> dict:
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
    xr, z = _geometry(robot, pose)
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


def _try_singular(system: System, u0, sols: SolutionSet, max_length):
    """A start where Newton failed may lie next to a singular root (module
    :mod:`sagedu.analyses`): minimum-norm Gauss-Newton from there, while the search's
    budget of :data:`SINGULAR_TRIES` lasts. A singular root is kept in ``sols.singular`` (it
    does not count as a new solution for the stopping rule); a regular root goes through
    :func:`_finish`."""
    from sagedu.analyses._singular_roots import singular_root

    if sols.singular_tries >= SINGULAR_TRIES:
        return None
    sols.singular_tries += 1
    u, sing = singular_root(system, u0)
    if u is None:
        return None
    if sing is None:
        return _finish(system, u, sols, max_length, singular=False)
    if max_length is not None and (sing.L0 > max_length).any():
        sols.reject("a cable longer than max_length")
        return None
    sols.add_singular(sing)
    return None


def _finish(system: System, u0, sols: SolutionSet, max_length, digits=None,
            singular: bool = True):
    """Full Newton, certificate, filters and distinctness for one start."""
    res: NewtonResult = newton(system, u0)
    if not res.converged:
        sols.reject("newton did not converge")
        if singular:
            _try_singular(system, res.u, sols, max_length)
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
        # Newton came back to a root already certified: no new certificate needed to say so
        sols.reject("already known")
        return None
    cert = certify(system, res.u)
    if not cert.certified:
        sols.reject("not certified")
        return None
    sol = Solution(res.u, system, cert)
    if not sols.add(sol):
        sols.reject("already known")
        return None
    return sol


def ik_solutions(robot: Robot, pose, max_length: float | None = None, *, seed: int = 0,
                 max_starts: int = 2000, patience: int = 150, max_slack: float = 60.0,
                 fixed_lengths: dict | None = None, free=(), progress=False,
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
    _check_search_limits(max_starts, patience, time_limit)
    if robot.n > 6 and fixed_lengths is None:
        fixed_lengths = default_fixed_lengths(robot, pose)
    system = ik_system(robot, pose, fixed_lengths=fixed_lengths, free=free)
    xr, z = _geometry(robot, system.q)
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

    def attempt(k, sols):
        """Start k of the IK search."""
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
                _try_singular(system, system.pack(L0=L0s, Fx=Fx0, Fz=Fz0), sols, max_length)
            return None
        return _finish(system, u0, sols, max_length)

    return _run_search(attempt, max_starts, patience, progress, "IK starts", time_limit)


def _free_start(system: System, L0s, xr, z):
    """A start of an IK with free pose coordinates: exact catenaries of lengths L0s."""
    Fx, Fz = cable_forces(xr, z, L0s, system.robot.EA, system.robot.mu, system.robot.g)
    return system.pack(L0=L0s, Fx=Fx, Fz=Fz, alpha=system.alpha)


# ---------------------------------------------------------------------- FK


def _ik_start_at(robot: Robot, q, rng, tries: int = 4, fixed_lengths=None):
    """An IK solution at pose coordinates q (the straight elastic start first)."""
    system = ik_system(robot, q, fixed_lengths=fixed_lengths)
    xr, z = _geometry(robot, system.q)
    chord = np.hypot(xr, z)
    tau = np.maximum(ideal_tensions(robot, system.q), 0.0)
    for k in range(tries):
        if k == 0 and rng.uniform() < 0.25:
            L0s = chord / (1 + tau / robot.EA)
        else:
            # slack and taut cables alike: the FK solutions of the paper mix both
            L0s = chord * (1 + 10.0 ** rng.uniform(-4, 1.5, robot.n))
        u = reduced_ik(system, L0s, max_iter=25)
        if u is None:
            continue
        res = newton(system, u)
        if res.converged and (system.state(res.u)["Fx"] > 0).all():
            return system, res.u
    return None


def _homotopy(robot: Robot, L0_from, L0_to, q, Fx, Fz, alpha, max_steps=400):
    """Carry an FK solution at ``L0_from`` to ``L0_to`` (natural parameter t in [0, 1])."""
    base = fk_system(robot, L0_from)
    u0 = base.pack(q=q, Fx=Fx, Fz=Fz, alpha=alpha)
    if jit.enabled():
        # the same steps, compiled (sagedu.compiled)
        return jit.homotopy_fk(base, u0, np.asarray(L0_from, dtype=float),
                               np.asarray(L0_to, dtype=float), max_steps)
    prev: list = []  # the last accepted (t, u): a secant predictor for the next step

    def advance(t, t_new, u):
        """One homotopy step from t to t_new (a secant predictor, then Newton)."""
        sys_new = base.with_values(L0=L0_from + t_new * (L0_to - L0_from))
        guess = u if not prev else u + (u - prev[1]) * ((t_new - t) / (t - prev[0]))
        try:
            res = newton(sys_new, guess, max_iter=12)
        except SageduError:
            return None
        if not (res.converged and res.iterations <= 8):
            return None
        prev[:] = [t, u]
        return res.u, (1.5 if res.iterations <= 3 else 1.0)

    done = walk(advance, u0, 0.0, 1.0, 0.05, h_min=1e-6, h_max=0.25, max_tries=max_steps)
    return done.u if done.reached else None


def _deflated_newton(system: System, u0, known: list, power: float = 2.0, shift: float = 1.0,
                     max_iter: int = 60):
    """Newton on ``m(u) F(u)`` with ``m = prod_k (1/||u - u_k||^p + shift)`` (deflation)."""
    u = np.array(u0, dtype=float)
    if not known:
        return newton(system, u)
    if jit.enabled() and system.is_square:
        # the same iteration, compiled (sagedu.compiled)
        u = jit.deflated_steps(system, u, known, power, shift, max_iter)
        return None if u is None else newton(system, u)
    pos = system.positive
    for _ in range(max_iter):
        s = system.unknown_scale(u)
        try:
            F = system.residual(u)
            J = system.jacobian(u)
            d = np.linalg.solve(J, -F)
        except (SageduError, np.linalg.LinAlgError):
            return None
        grad = np.zeros_like(u)
        for uk in known:
            e = (u - uk) / s
            r2 = float(e @ e)
            if r2 == 0:
                return None
            r_p = r2 ** (-power / 2)
            grad += (-power * r2 ** (-power / 2 - 1) * e / s) / (r_p + shift)
        denom = 1 - float(grad @ d)
        step = d / denom if abs(denom) > 1e-12 else d
        t = 1.0
        for k in pos:
            if step[k] < 0:
                t = min(t, 0.9 * u[k] / -step[k])
        u = u + t * step
        if np.max(np.abs(t * step) / s) < 1e-10:
            break
    return newton(system, u)


def reduced_fk(system: System, q0, max_iter: int = 60, tol: float = 1e-11,
               max_move: tuple[float, float] = (1.0, 0.5)):
    """Solve the FK at given lengths in the pose only, from pose coordinates ``q0``; float64.

    The FK analogue of :func:`reduced_ik`: at every iterate each cable is the exact catenary
    of its length between its anchor and its attachment point (:func:`sagedu.cable_forces`),
    so eq. 2 and eq. 3 hold and only the 6 static equations remain, in the 6 pose
    coordinates. Their Jacobian is the Schur complement of the cable block of the FK
    Jacobian: with rows (cables, statics) and columns (pose, cable unknowns),
    ``J_r = D - C A^-1 B``. Steps move the position by at most ``max_move[0]`` m and the
    angles by ``max_move[1]`` rad, with a backtracking line search on the static residual.

    Returns the full unknown vector of ``system`` at the end point, or None; the caller runs
    the full Newton and certifies.

    Parameters
    ----------
    system : System
        An FK system (:func:`sagedu.systems.fk_system`).
    q0 : array (6,)
        Start pose coordinates.
    max_iter : int
        Iterations allowed.
    tol : float
        Converged when the static residual, relative to the weight, is below ``tol``.
    max_move : (float, float)
        Largest move per step of the position (m) and of the angles (rad).

    Returns
    -------
    ndarray or None
        The unknown vector at the end point.

    Examples
    --------
    The symmetric robot at the lengths of its equal-tension solution (section III.A.1), from a
    pose 10 cm off, returns to the symmetric pose:

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> u = reduced_fk(fk_system(robot, L0), [0.1, 0.1, 1.9, 0.0, 0.0, 0.0])
    >>> bool(np.allclose(u[:6], pose.coordinates, atol=1e-9))
    True
    """
    robot = system.robot
    n = robot.n
    if jit.enabled() and system.layout == FK_LAYOUT:
        # the same iteration, compiled (sagedu.compiled)
        return jit.reduced_fk(system, q0, max_iter, tol, max_move)
    L0 = np.asarray(system.L0, dtype=float)
    m = 3 * n  # the rows E_I and E_alpha, and the columns Fx, Fz, alpha

    def evaluate(q):
        """Unknown vector with exact catenaries at q, its static rows and their norm."""
        d, _ = cable_geometry(robot, q)
        if not (d[:, 2] < 0).all():
            return None, None, math.inf
        try:
            Fx, Fz = cable_forces(np.hypot(d[:, 0], d[:, 1]), d[:, 2], L0, robot.EA, robot.mu,
                                  robot.g)
        except SageduError:
            return None, None, math.inf
        if not (Fx > 0).all():
            return None, None, math.inf
        u = system.pack(q=q, Fx=Fx, Fz=Fz, alpha=np.arctan2(d[:, 1], d[:, 0]))
        Es = system.residual(u)[m:]
        return u, Es, float(np.max(np.abs(Es))) / robot.weight

    q = np.asarray(q0, dtype=float)
    u, Es, rn = evaluate(q)
    if u is None:
        return None
    for _ in range(max_iter):
        if rn < tol:
            break
        try:
            J = system.jacobian(u)
            Jr = J[m:, :6] - J[m:, 6:] @ np.linalg.solve(J[:m, 6:], J[:m, :6])
            dq = np.linalg.solve(Jr, -Es)
        except (SageduError, np.linalg.LinAlgError):
            return None
        big = max(np.max(np.abs(dq[:3])) / max_move[0], np.max(np.abs(dq[3:])) / max_move[1])
        t = 1.0 if big <= 1 else 1.0 / big
        while t > 1e-8:
            u_t, Es_t, rt = evaluate(q + t * dq)
            if rt < (1 - 1e-4 * t) * rn:
                break
            t /= 2
        else:
            return None
        q, u, Es, rn = q + t * dq, u_t, Es_t, rt
    return u if rn <= 1e-6 else None


def _direct_fk_start(target: System, q, known: list, sols: SolutionSet):
    """Start the FK at a sampled pose with each cable's exact catenary of its target length
    (:func:`sagedu.cable_forces`): only the 6 static equations are off. The reduced Newton
    in the pose (:func:`reduced_fk`) goes from there; if it fails, deflated Newton on the full
    system."""
    robot = target.robot
    d, _ = cable_geometry(robot, q)
    if not (d[:, 2] < 0).all():
        sols.reject("start pose above an anchor")
        return None
    xr = np.hypot(d[:, 0], d[:, 1])
    alpha = np.arctan2(d[:, 1], d[:, 0])
    u_r = reduced_fk(target, q)
    if u_r is not None:
        return _finish(target, u_r, sols, None)
    Fx, Fz = cable_forces(xr, d[:, 2], target.L0, robot.EA, robot.mu, robot.g)
    u0 = target.pack(q=q, Fx=Fx, Fz=Fz, alpha=alpha)
    res = _deflated_newton(target, u0, known) if known else newton(target, u0)
    if res is None or not res.converged:
        sols.reject("newton did not converge")
        # next to a root where J_FK is singular Newton fails as it does here
        return _try_singular(target, u0 if res is None else res.u, sols, None)
    return _finish(target, res.u, sols, None)


def fk_solutions(robot: Robot, L0, *, seed: int = 0, max_starts: int = 400,
                 patience: int = 60, center=None, spread=None, angle_spread: float = 0.15,
                 direct_angle: float = math.pi, deflation: bool = True,
                 progress=False, time_limit: float | None = None) -> SolutionSet:
    """All the FK solutions at lengths ``L0`` that the seeded search finds (module docstring).

    Parameters
    ----------
    robot : Robot
    L0 : array (n,)
    seed, max_starts, patience : as in :func:`ik_solutions`.
    center, spread : array (3,), optional
        Where the poses of homotopy starts are sampled: uniformly in ``center +- spread``
        (position), with angles uniform in ``+-angle_spread`` rad. Default: above the
        anchors' centroid at 40% of their mean height, and a fifth of the anchors' extent.
    direct_angle : float
        Direct starts sample their position in the whole region below the lowest anchor
        (within the anchors' horizontal extent, at most the longest cable below it) and their
        angles uniformly in ``+-direct_angle`` rad.
    deflation : bool
        Deflate the known roots in the final Newton at ``t = 1``.
    time_limit : float, optional
        Stop after that many seconds.

    progress : bool or callable
        As in :func:`ik_solutions`.

    Returns
    -------
    SolutionSet
        ``history`` lists ``(start, seconds, solutions found)`` at each new solution; roots
        where ``J_FK`` is singular are in ``singular`` (as in :func:`ik_solutions`).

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
    _check_search_limits(max_starts, patience, time_limit)
    target = fk_system(robot, L0)
    check_fk_lengths(robot, target.L0)
    if center is None:
        c = robot.A.mean(axis=0)
        center = np.array([c[0], c[1], 0.4 * c[2]])
    if spread is None:
        ext = robot.A.max(axis=0) - robot.A.min(axis=0)
        spread = np.array([ext[0] / 5, ext[1] / 5, robot.A[:, 2].min() / 5])
    center, spread = np.asarray(center, float), np.asarray(spread, float)
    if center.shape != (3,) or spread.shape != (3,):
        raise InvalidInputError("center and spread must have 3 components")
    rng = np.random.default_rng(seed)
    known: list[np.ndarray] = []

    # direct starts sample the whole region a platform on these cables can reach: below the
    # lowest anchor by at most the longest cable, inside the anchors' horizontal extent
    low, high = robot.A.min(axis=0), robot.A.max(axis=0)
    L0_max = float(np.max(np.asarray(target.L0, dtype=float)))
    box_lo = np.array([low[0], low[1], low[2] - L0_max])
    box_hi = np.array([high[0], high[1], low[2]])

    def attempt(k, sols):
        """Start k of the FK search: odd starts direct, even ones by homotopy."""
        if k % 2 == 1:
            # a direct start: catenaries of the target lengths at the sampled pose
            q = np.concatenate([rng.uniform(box_lo, box_hi),
                                rng.uniform(-direct_angle, direct_angle, 3)])
            found = _direct_fk_start(target, q, known, sols)
        else:
            q = np.concatenate([center + spread * rng.uniform(-1, 1, 3),
                                rng.uniform(-angle_spread, angle_spread, 3)])
            found = _homotopy_fk_start(target, q, rng, known, sols, deflation)
        if found is not None:
            known.append(np.array(found.u, dtype=float))
        return found

    return _run_search(attempt, max_starts, patience, progress, "FK starts", time_limit)


def check_fk_lengths(robot: Robot, L0) -> None:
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


def _homotopy_fk_start(target: System, q, rng, known: list, sols: SolutionSet,
                       deflation: bool):
    """An IK solution at the sampled pose, carried to the target lengths by the homotopy."""
    robot, n = target.robot, target.robot.n
    L0 = np.asarray(target.L0, dtype=float)
    fixed = default_fixed_lengths(robot, q) if n > 6 else None
    start = _ik_start_at(robot, q, rng, fixed_lengths=fixed)
    if start is None:
        sols.reject("no IK at the start pose")
        return None
    isys, ui = start
    st = isys.state(ui)
    found = None
    u = _homotopy(robot, st["L0"], L0, st["pose"], st["Fx"], st["Fz"], st["alpha"])
    if u is None:
        sols.reject("homotopy lost")
    else:
        res = _deflated_newton(target, u, known) if deflation and known else None
        if res is None or not res.converged:
            res = newton(target, u)
        if res.converged:
            found = _finish(target, res.u, sols, None)
        else:
            sols.reject("newton did not converge")
            found = _try_singular(target, res.u, sols, None)
    if found is None and deflation and known:
        # the start state itself, lengths replaced by the target's, is a start in another
        # basin: deflated Newton from there
        u_direct = target.pack(q=st["pose"], Fx=st["Fx"], Fz=st["Fz"], alpha=st["alpha"])
        res = _deflated_newton(target, u_direct, known)
        if res is not None and res.converged:
            found = _finish(target, res.u, sols, None)
    return found
