"""Where the FK searches start, and how a start is run to a root (paper section IV.A).

Two kinds of starts, both pure functions of a seed, for :func:`sagedu.analyses.fk_search`:

* **Uniform** (:func:`fk_chunk`, the default): a position drawn uniformly in the region where
  the platform can hang (:func:`hanging_box`), an orientation drawn uniformly over all of SO(3)
  (:func:`sagedu.analyses.sample_rotations`), each cable the exact catenary of its target
  length at that pose (:func:`sagedu.cable_forces`); then the reduced Newton in the pose
  (:func:`reduced_fk`) and, where it fails, damped Newton on the full system, both keeping
  ``Fx > 0`` and ``L0 > 0``. Both work in roll-pitch-yaw angles, regular except at ``pitch =
  +-pi/2``; a start whose Newton fails near there is run again by
  :func:`sagedu.analyses.twist_newton`. Chunk ``k`` draws from ``default_rng([seed, k])``
  alone, so that it runs anywhere (a Dask worker) with the same roots.
* **Homotopy** (:class:`HomotopyStarts`, the quick options of :func:`sagedu.fk_solutions`):
  even starts sample a pose near the workspace centre, solve the IK there
  (:func:`sagedu.analyses.reduced_ik`, with :func:`sagedu.analyses.default_fixed_lengths` if
  ``n > 6``), and carry its lengths to the target ones by a homotopy ``L0(t) = L0_s + t (L0 -
  L0_s)`` followed in t by warm-started Newton with step halving; at ``t = 1`` Newton is
  deflated (Farrell et al.) so that it is pushed away from the roots already known, and if that
  brings nothing new, deflated Newton also starts from the start state itself with the target
  lengths. Odd starts are *direct*: a pose sampled anywhere below the anchors with exact
  catenaries, then :func:`reduced_fk` (or deflated Newton on the full system if it fails).
  These starts share one random generator and the known roots: they run one at a time
  (:func:`sagedu.analyses.run_starts`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

import sagedu.compiled._jit as jit
from sagedu.analyses._engine import ChunkResult
from sagedu.analyses._ik_search import (
    cable_reach,
    default_fixed_lengths,
    ideal_tensions,
    reduced_ik,
)
from sagedu.analyses._rotations import sample_rotations
from sagedu.analyses._solutions import Solution, SolutionSet, finish_start, try_singular
from sagedu.analyses._twist import twist_newton
from sagedu.continuation._continuation import walk
from sagedu.errors import InvalidInputError, SageduError
from sagedu.model._cable import cable_forces
from sagedu.model._kinematics import FK_LAYOUT, cable_geometry
from sagedu.model._pose import angles_from_rotation
from sagedu.model._robot import Robot
from sagedu.solvers._newton import newton
from sagedu.systems._constructors import fk_system, ik_system
from sagedu.systems._system import System

__all__ = ["hanging_box", "reduced_fk", "fk_chunk", "HomotopyStarts", "GIMBAL_LOCK",
           "FAILED_KEPT"]

#: Failed starts per chunk whose last iterate is kept for the singular-root fallback
FAILED_KEPT = 2

#: ``|cos(pitch)|`` below which a start whose Newton failed in angle coordinates is run
#: again by :func:`sagedu.analyses.twist_newton` (within 6 degrees of the lock; measured on
#: COGIRO, preset lengths, 1500 starts: 0.3 rescued 7 of 108 starts, all to solutions hit
#: hundreds of times, for 45 % of the search's time; 0.1 costs 20 %)
GIMBAL_LOCK = 0.1


# ------------------------------------------------------------------ uniform starts


def hanging_box(robot: Robot, L0: Any) -> tuple[np.ndarray, np.ndarray]:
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



def reduced_fk(system: System, q0: Any, max_iter: int = 60, tol: float = 1e-11,
               max_move: tuple[float, float] = (1.0, 0.5)) -> np.ndarray | None:
    """Solve the FK at given lengths in the pose only, from pose coordinates ``q0``; float64.

    The FK analogue of :func:`sagedu.analyses.reduced_ik`: at every iterate each cable is the
    exact catenary of its length between its anchor and its attachment point
    (:func:`sagedu.cable_forces`),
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


def fk_chunk(robot: Robot, L0: Any, seed: int, chunk: int, size: int) -> ChunkResult:
    """Run starts ``chunk * size`` to ``(chunk + 1) * size - 1`` of the FK search at ``L0``.

    Each start: a position uniform in :func:`hanging_box`, an orientation uniform over SO(3)
    (:func:`sagedu.analyses.sample_rotations`), the exact catenary of each target length at
    that pose; then :func:`sagedu.analyses.reduced_fk` (Newton in the 6 pose coordinates, eq. 2
    and 3 held exactly) and, if it fails, damped Newton on the full FK system, and if that fails
    within :data:`GIMBAL_LOCK` of ``pitch = +-pi/2``, :func:`sagedu.analyses.twist_newton`. A
    start that puts an attachment above its anchor is rejected for a suspended robot.
    Everything a start uses comes from ``default_rng([seed, chunk])``: a pure function of its
    arguments, so that it can run anywhere (a Dask worker) and give the same roots.

    Parameters
    ----------
    robot : Robot
    L0 : array_like (n,)
        The target rest lengths, m.
    seed, chunk, size : int

    Returns
    -------
    ChunkResult
        Converged roots (not yet certified; :func:`sagedu.analyses.merge_root` certifies and
        merges them).

    Examples
    --------
    >>> from sagedu import robots
    >>> r = fk_chunk(robots.marionet_crane(), [13.97, 19.10, 18.39, 11.31, 8.77, 15.69], 0, 0, 2)
    >>> len(r.roots) + sum(r.rejected.values())
    2
    """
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




# ------------------------------------------------------------------ homotopy starts


@dataclass(frozen=True)
class HomotopyStarts:
    """The starts of the quick FK search (module docstring): odd starts direct, even ones by
    homotopy from an IK solution near the workspace centre.

    Attributes
    ----------
    center, spread : array (3,), optional
        Where the poses of homotopy starts are sampled: uniformly in ``center +- spread``
        (position), with angles uniform in ``+-angle_spread`` rad. Default: above the
        anchors' centroid at 40% of their mean height, and a fifth of the anchors' extent.
    angle_spread : float
    direct_angle : float
        Direct starts sample their position in the whole region below the lowest anchor
        (within the anchors' horizontal extent, at most the longest cable below it) and their
        angles uniformly in ``+-direct_angle`` rad.
    deflation : bool
        Deflate the known roots in the final Newton at ``t = 1``.

    Examples
    --------
    >>> from sagedu import robots
    >>> box = HomotopyStarts().region(fk_system(robots.marionet_crane(), [12.0] * 6))
    >>> box["kind"], len(box["center"])
    ('FK', 3)
    """

    center: Any = None
    spread: Any = None
    angle_spread: float = 0.15
    direct_angle: float = math.pi
    deflation: bool = True

    def _boxes(self, target: System) -> tuple[np.ndarray, ...]:
        robot = target.robot
        center, spread = self.center, self.spread
        if center is None:
            c = robot.A.mean(axis=0)
            center = np.array([c[0], c[1], 0.4 * c[2]])
        if spread is None:
            ext = robot.A.max(axis=0) - robot.A.min(axis=0)
            spread = np.array([ext[0] / 5, ext[1] / 5, robot.A[:, 2].min() / 5])
        center, spread = np.asarray(center, float), np.asarray(spread, float)
        if center.shape != (3,) or spread.shape != (3,):
            raise InvalidInputError("center and spread must have 3 components")
        # direct starts sample the whole region a platform on these cables can reach: below
        # the lowest anchor by at most the longest cable, inside the anchors' horizontal extent
        low, high = robot.A.min(axis=0), robot.A.max(axis=0)
        L0_max = float(np.max(np.asarray(target.L0, dtype=float)))
        box_lo = np.array([low[0], low[1], low[2] - L0_max])
        box_hi = np.array([high[0], high[1], low[2]])
        return center, spread, box_lo, box_hi

    def region(self, target: System) -> dict:
        """Where the starts are drawn, for the search's negative result (JSON-ready)."""
        center, spread, lo, hi = self._boxes(target)
        return {"kind": "FK", "starts": "homotopy (even) and direct (odd) starts",
                "center": center.tolist(), "spread": spread.tolist(),
                "angle_spread": self.angle_spread, "direct_box": [lo.tolist(), hi.tolist()],
                "direct_angle": self.direct_angle, "deflation": self.deflation,
                "attachments_above_anchors": False}

    def attempts(self, target: System, seed: int
                 ) -> Callable[[int, SolutionSet], Solution | None]:
        """``attempt(k, sols)``: run start k into ``sols`` (for
        :func:`sagedu.analyses.run_starts`, in order: the starts share one generator and the
        known roots)."""
        center, spread, box_lo, box_hi = self._boxes(target)
        rng = np.random.default_rng(seed)
        known: list[np.ndarray] = []
        direct_angle, angle_spread, deflation = self.direct_angle, self.angle_spread, \
            self.deflation

        def attempt(k: int, sols: SolutionSet) -> Solution | None:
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

        return attempt


def _ik_start_at(robot: Robot, q, rng, tries: int = 4, fixed_lengths=None):
    """An IK solution at pose coordinates q (the straight elastic start first)."""
    system = ik_system(robot, q, fixed_lengths=fixed_lengths)
    xr, z = cable_reach(robot, system.q)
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
        return finish_start(target, u_r, sols, None)
    Fx, Fz = cable_forces(xr, d[:, 2], target.L0, robot.EA, robot.mu, robot.g)
    u0 = target.pack(q=q, Fx=Fx, Fz=Fz, alpha=alpha)
    res = _deflated_newton(target, u0, known) if known else newton(target, u0)
    if res is None or not res.converged:
        sols.reject("newton did not converge")
        # next to a root where J_FK is singular Newton fails as it does here
        return try_singular(target, u0 if res is None else res.u, sols, None)
    return finish_start(target, res.u, sols, None)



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
            found = finish_start(target, res.u, sols, None)
        else:
            sols.reject("newton did not converge")
            found = try_singular(target, res.u, sols, None)
    if found is None and deflation and known:
        # the start state itself, lengths replaced by the target's, is a start in another
        # basin: deflated Newton from there
        u_direct = target.pack(q=st["pose"], Fx=st["Fx"], Fz=st["Fz"], alpha=st["alpha"])
        res = _deflated_newton(target, u_direct, known)
        if res is not None and res.converged:
            found = finish_start(target, res.u, sols, None)
    return found
