"""All the solutions one can find: IK at a pose, FK at given lengths.

Neither problem has a closed form and both may have many solutions (paper [21], [27]). The
searches here are seeded and documented, every solution returned is certified (Kantorovich,
:mod:`sagedu.certify`) and proved distinct from the others (disjoint existence balls, each root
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
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from . import jit
from .cable import cable_forces
from .certify import Certificate, certify
from .errors import InvalidInputError, SageduError
from .kinematics import FK_LAYOUT, cable_geometry
from .newton import NewtonResult, newton
from .pose import Pose
from .robot import Robot
from .systems import System, fk_system, ik_system

__all__ = ["Solution", "SolutionSet", "ik_solutions", "fk_solutions", "reduced_ik", "reduced_fk",
           "ideal_tensions", "default_fixed_lengths"]


@dataclass(frozen=True)
class Solution:
    """One certified solution: the unknown vector, its state and its certificate."""

    u: np.ndarray
    system: System
    certificate: Certificate

    @property
    def state(self) -> dict:
        return self.system.state(self.u)

    @property
    def L0(self) -> np.ndarray:
        return self.state["L0"]

    @property
    def Fx(self) -> np.ndarray:
        return self.state["Fx"]

    @property
    def Fz(self) -> np.ndarray:
        return self.state["Fz"]

    @property
    def alpha(self) -> np.ndarray:
        return self.state["alpha"]

    @property
    def pose(self) -> Pose:
        return Pose.from_coordinates(self.state["pose"])

    def to_dict(self) -> dict:
        """JSON-ready description (the CLI's ``--json`` entries)."""
        st = self.state
        c = self.certificate
        d = {"L0": st["L0"].tolist(), "Fx": st["Fx"].tolist(), "Fz": st["Fz"].tolist()}
        if self.system.kind == "FK":
            q = st["pose"]
            d["pose"] = {"x": q[0], "y": q[1], "z": q[2], "roll": q[3], "pitch": q[4],
                         "yaw": q[5]}
            d["alpha"] = st["alpha"].tolist()
        d.update({"certified": bool(c.certified), "radius": c.existence_radius,
                  "uniqueness_radius": c.uniqueness_radius, "digits": c.digits, "h": c.h})
        return d


@dataclass
class SolutionSet:
    """The outcome of a search: solutions, starts used, time, and why it stopped."""

    solutions: list[Solution] = field(default_factory=list)
    starts: int = 0
    seconds: float = 0.0
    stopped: str = ""
    rejected: dict = field(default_factory=dict)
    history: list = field(default_factory=list)  # (start index, seconds, count) at each find

    def __len__(self) -> int:
        return len(self.solutions)

    def __iter__(self):
        return iter(self.solutions)

    def __getitem__(self, k) -> Solution:
        return self.solutions[k]

    def add(self, sol: Solution) -> bool:
        """Keep ``sol`` if it is provably distinct from every kept solution."""
        for other in self.solutions:
            if not sol.certificate.distinct_from(other.certificate):
                return False
        self.solutions.append(sol)
        return True

    def reject(self, reason: str):
        self.rejected[reason] = self.rejected.get(reason, 0) + 1


def _run_search(attempt, max_starts: int, patience: int, progress: bool, desc: str,
                time_limit: float | None = None) -> SolutionSet:
    """The loop shared by the searches: ``attempt(k, sols)`` tries start k and returns the new
    Solution or None; stop after ``patience`` fruitless starts in a row, ``max_starts``,
    ``time_limit`` seconds, or Ctrl-C (what was found is kept)."""
    from tqdm.auto import tqdm

    sols = SolutionSet()
    t0 = time.perf_counter()
    fruitless = 0
    bar = tqdm(total=max_starts, desc=desc, disable=None if progress else True, leave=False)
    try:
        for k in range(max_starts):
            if time_limit is not None and time.perf_counter() - t0 > time_limit:
                sols.stopped = f"time limit {time_limit:g} s"
                break
            sols.starts = k + 1
            bar.update(1)
            try:
                found = attempt(k, sols)
            except SageduError:
                sols.reject("start outside the model's domain")
                found = None
            if found is not None:
                fruitless = 0
                sols.history.append((k + 1, time.perf_counter() - t0, len(sols)))
                bar.set_postfix(solutions=len(sols))
            else:
                fruitless += 1
                if fruitless >= patience:
                    sols.stopped = f"{patience} consecutive starts found nothing new"
                    break
        else:
            sols.stopped = f"max_starts = {max_starts} reached"
    except KeyboardInterrupt:
        sols.stopped = "interrupted"
    finally:
        bar.close()
    sols.seconds = time.perf_counter() - t0
    return sols


# ---------------------------------------------------------------------- IK


def _geometry(robot: Robot, q):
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
    from .cable import irvine_jacobian
    from .kinematics import static_rows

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
    if jit.enabled() and len(free) == 6:
        # the same iteration, one start at a time, compiled (sagedu.jit)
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


def ideal_tensions(robot: Robot, pose) -> np.ndarray:
    """Minimum-norm tensions of the massless straight-cable model at a pose (eq. 1).

    Used only to pick the ``n - 6`` fixed lengths of an over-actuated robot
    (:func:`default_fixed_lengths`).
    """
    d, r = cable_geometry(robot, pose)
    u = -d / np.linalg.norm(d, axis=1)[:, None]  # the cable pulls the platform towards A
    W = np.concatenate([u.T, np.cross(r, u).T])
    wrench = np.array([0, 0, robot.weight, 0, 0, 0.0])
    return np.linalg.lstsq(W, wrench, rcond=None)[0]


def default_fixed_lengths(robot: Robot, pose) -> dict:
    """sagedu's documented choice of the ``n - 6`` extra IK conditions for ``n > 6``.

    The last ``n - 6`` cables get the length of a sagging cable whose tension is the
    minimum-norm ideal tension at the pose (:func:`ideal_tensions`, floored at a tenth of the
    mean so that no chosen cable is slack): the inextensible catenary with horizontal force
    ``H`` through A and B has length ``sqrt(z^2 + (2 H / w sinh(w x / (2 H)))^2)``, shortened
    by the elastic stretch ``tau / EA``. Any other choice is allowed through ``fixed_lengths``.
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


def _finish(system: System, u0, sols: SolutionSet, max_length, digits=None):
    """Full Newton, certificate, filters and distinctness for one start."""
    res: NewtonResult = newton(system, u0)
    if not res.converged:
        sols.reject("newton did not converge")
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
                 fixed_lengths: dict | None = None, free=(), progress: bool = False
                 ) -> SolutionSet:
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
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    SolutionSet
        Certified, pairwise distinct solutions, in the order found. Interrupting (Ctrl-C)
        returns what was found so far with ``stopped = "interrupted"``. A root at which the
        Jacobian is singular (a parallel-robot singularity, for example the symmetric pose of
        section III.A.1) cannot be certified and is not returned; ``rejected`` counts why
        starts failed.
    """
    if max_length is None:
        max_length = robot.max_length
    if max_length is not None and math.isinf(max_length):
        max_length = None
    if robot.n > 6 and fixed_lengths is None:
        fixed_lengths = default_fixed_lengths(robot, pose)
    system = ik_system(robot, pose, fixed_lengths=fixed_lengths, free=free)
    xr, z = _geometry(robot, system.q)
    chord = np.hypot(xr, z)
    rng = np.random.default_rng(seed)

    def start_lengths(k):
        if k == 0 and not free:
            # first start: straight elastic cables carrying the ideal tensions
            tau = np.maximum(ideal_tensions(robot, system.q), 0.0)
            return chord / (1 + tau / robot.EA)
        slack = 10.0 ** rng.uniform(-4, math.log10(max_slack), robot.n)
        return chord * (1 + slack)

    ahead: dict[int, np.ndarray | None] = {}

    def attempt(k, sols):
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
            return None
        return _finish(system, u0, sols, max_length)

    return _run_search(attempt, max_starts, patience, progress, "IK starts")


def _free_start(system: System, L0s, xr, z):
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
    u = base.pack(q=q, Fx=Fx, Fz=Fz, alpha=alpha)
    if jit.enabled():
        # the same steps, compiled (sagedu.jit)
        return jit.homotopy_fk(base, u, np.asarray(L0_from, dtype=float),
                               np.asarray(L0_to, dtype=float), max_steps)
    t, dt = 0.0, 0.05
    prev = None
    for _ in range(max_steps):
        if t >= 1.0:
            return u
        t_new = min(1.0, t + dt)
        sys_new = base.with_values(L0=L0_from + t_new * (L0_to - L0_from))
        guess = u if prev is None else u + (u - prev[1]) * ((t_new - t) / (t - prev[0]))
        try:
            res = newton(sys_new, guess, max_iter=12)
        except SageduError:
            res = None
        if res is not None and res.converged and res.iterations <= 8:
            prev = (t, u)
            t, u = t_new, res.u
            if res.iterations <= 3:
                dt = min(0.25, dt * 1.5)
        else:
            dt /= 2
            if dt < 1e-6:
                return None
    return None


def _deflated_newton(system: System, u0, known: list, power: float = 2.0, shift: float = 1.0,
                     max_iter: int = 60):
    """Newton on ``m(u) F(u)`` with ``m = prod_k (1/||u - u_k||^p + shift)`` (deflation)."""
    u = np.array(u0, dtype=float)
    if not known:
        return newton(system, u)
    if jit.enabled() and system.is_square:
        # the same iteration, compiled (sagedu.jit)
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
    """
    robot = system.robot
    n = robot.n
    if jit.enabled() and system.layout == FK_LAYOUT:
        # the same iteration, compiled (sagedu.jit)
        return jit.reduced_fk(system, q0, max_iter, tol, max_move)
    L0 = np.asarray(system.L0, dtype=float)
    m = 3 * n  # the rows E_I and E_alpha, and the columns Fx, Fz, alpha

    def evaluate(q):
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
        return None
    return _finish(target, res.u, sols, None)


def fk_solutions(robot: Robot, L0, *, seed: int = 0, max_starts: int = 400,
                 patience: int = 60, center=None, spread=None, angle_spread: float = 0.15,
                 direct_angle: float = math.pi, deflation: bool = True,
                 progress: bool = False, time_limit: float | None = None) -> SolutionSet:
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

    Returns
    -------
    SolutionSet
        ``history`` lists ``(start, seconds, solutions found)`` at each new solution.
    """
    target = fk_system(robot, L0)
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
    if found is None and deflation and known:
        # the start state itself, lengths replaced by the target's, is a start in another
        # basin: deflated Newton from there
        u_direct = target.pack(q=st["pose"], Fx=st["Fx"], Fz=st["Fz"], alpha=st["alpha"])
        res = _deflated_newton(target, u_direct, known)
        if res is not None and res.converged:
            found = _finish(target, res.u, sols, None)
    return found
