"""Certified path tracking: a tube around the branch over every parameter step, proved.

The paper's scheme (:func:`sagedu.continuation.follow_certified`, ``mode="paper"``) certifies
one point per step: Newton from the previous solution converges to the unique root near it. That
does not exclude that between two steps the branch followed is left for another one. Here every
step ``P = [p, p + h]`` is a theorem about *all* parameter values of the step:

* **parametric Krawczyk test.** With ``c`` a float point near the branch at the step's middle
  ``p_m``, ``S`` the natural sizes of the unknowns, ``M`` an approximate inverse of
  ``F_u(c, p_m) S`` and ``X = c + S [-r, r]^N``, the mean-value form gives for every
  ``p`` in ``P`` and ``u`` in ``X``

      K(X, P) = -M (F(c, p_m) + F_p(X, P) (P - p_m)) + (I - M F_u(X, P) S) [-r, r]^N

  (in scaled coordinates), evaluated in ball arithmetic (python-flint) with ``p`` as the
  interval ``P`` and the robot's data as balls that contain them as written. If ``K`` lies in
  the interior of ``[-r, r]^N``, then for every ``p`` in ``P`` the box ``X`` holds exactly one
  root (Krawczyk), and ``c + S K`` encloses the root curve over the step: the *tube*. The
  Jacobian is then nonsingular on ``X x P``, so the root is a continuous function of ``p``.
* **linked tubes.** The same operator with ``P`` replaced by the step's end point ``p + h``
  encloses the root there; the next step is accepted only if that enclosure lies inside the
  next box ``X'``, where the root at ``p + h`` is unique. The roots of consecutive tubes are
  therefore the same root: the tubes are one branch, which cannot jump.

A failed test halves the step (the walk of :func:`sagedu.continuation.walk`); near a fold, where
``F_u`` becomes singular, the steps shrink geometrically and the walk stops at ``min_step``,
reported as *close to a singularity* with the last proved parameter value.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from sagedu.continuation._walk import branch_start, walk
from sagedu.errors import ConvergenceError, SageduError
from sagedu.numbers._backend import get_backend
from sagedu.solvers._certify import arb_precision, upper_bound
from sagedu.systems._system import System

__all__ = ["Tube", "TubeBranch", "follow_tubes"]

_DEBUG = False  # print each test (development aid)


@dataclass(frozen=True)
class Tube:
    """One proved step: for every parameter ``p`` in ``[p_lo, p_hi]`` exactly one root lies in
    the box ``center + (p - p_mid) tangent +- radius * scale`` (the augmented unknowns without
    the parameter's own column, ``p_mid`` the middle of the step); ``width`` (at most
    ``radius``) bounds the scaled distance of the root to the box's centre line."""

    p_lo: float
    p_hi: float
    center: np.ndarray
    tangent: np.ndarray
    radius: float
    scale: np.ndarray
    width: float


@dataclass
class TubeBranch:
    """The outcome of :func:`follow_tubes`.

    Attributes
    ----------
    tubes : list of Tube
        Consecutive, linked (module docstring).
    parameter : str
    start, reached : float
        First parameter value and the last one proved.
    steps, tries : int
        Accepted steps and Krawczyk tests run.
    stopped : str
    seconds : float
    """

    system: System
    parameter: str
    start: float
    reached: float = math.nan
    tubes: list[Tube] = field(default_factory=list)
    steps: int = 0
    tries: int = 0
    stopped: str = ""
    seconds: float = 0.0


def _solve(J, b):
    return np.linalg.solve(J, b)


def follow_tubes(system: System, u0: ArrayLike, param: str | tuple[str, int], direction: int = 1,
                 step: float = 1e-3, max_step: float = 0.05, min_step: float = 1e-12,
                 stop_at: float | None = None, max_points: int = 10_000, bits: int = 64
                 ) -> TubeBranch:
    """Follow a branch with a proved tube over every step (module docstring).

    Parameters
    ----------
    system : System
        Square system at the starting parameter value; ``u0`` a solution (float64).
    param : str
        The parameter (a pose coordinate or one cable quantity).
    direction : +1 or -1
    step, max_step, min_step : float
        First, largest and smallest parameter step.
    stop_at : float, optional
        Stop when the parameter reaches this value.
    max_points : int
        Most steps.
    bits : int
        Precision of the ball arithmetic.

    Returns
    -------
    TubeBranch
    """

    t0 = time.perf_counter()
    name, aug, kp, y0, u_start = branch_start(system, u0, param, direction)
    ucols = [k for k in range(aug.n_unknowns) if k != kp]
    p0 = float(system.parameter_value(name))
    out = TubeBranch(system, name, p0, p0)
    ARB = get_backend("arb")
    N = len(ucols)

    def correct(y, p):
        """Float Newton at fixed parameter p on the augmented system (a centre near the
        branch; nothing is proved here)."""
        y = y.copy()
        y[kp] = p
        s = aug.unknown_scale(y)[ucols]
        for _ in range(12):
            try:
                F = aug.residual(y)
                J = aug.jacobian(y)[:, ucols]
                d = _solve(J, -F)
            except (SageduError, np.linalg.LinAlgError):
                return None
            if not np.isfinite(d).all():
                return None
            y[ucols] = y[ucols] + d
            if np.max(np.abs(d) / s) < 1e-15:
                break
        return y

    def tangent(y):
        J = aug.jacobian(y)
        return _solve(J[:, ucols], -J[:, kp])

    def _predict(y, dy, dp):
        z = y.copy()
        z[kp] = y[kp] + dp
        z[ucols] = y[ucols] + dp * dy
        return z

    def krawczyk_step(y, p, p1, link):
        """The parametric test over [p, p1]; returns (tube, end enclosure, y at p1)."""
        import flint

        pm = 0.5 * (p + p1)
        try:
            ym = _predict(y, tangent(y), pm - p)
        except (SageduError, np.linalg.LinAlgError):
            return None
        ym = correct(ym, pm)
        if ym is None:
            return None
        s = aug.unknown_scale(ym)[ucols]
        try:
            Ju = aug.jacobian(ym)[:, ucols] * s
            M = np.linalg.inv(Ju)
            t = tangent(ym)
        except (SageduError, np.linalg.LinAlgError):
            return None
        if not (np.isfinite(M).all() and np.isfinite(t).all()):
            return None
        with arb_precision(bits):
            lo, hi = min(p, p1), max(p, p1)
            P = flint.arb(lo) + (flint.arb(hi) - flint.arb(lo)) * flint.arb(0.5, 0.5)
            pmb = ARB.number(pm)
            dP = P - pmb
            S = [flint.arb(float(v)) for v in s]
            T = [flint.arb(float(v)) for v in t]
            Mb = flint.arb_mat([[flint.arb(float(v)) for v in row] for row in M])
            yc = ARB.asarray(ym)
            try:
                Fc = aug.residual(yc, ARB)
                Jc = aug.jacobian(yc, ARB)
            except SageduError:
                return None
            n_aug = aug.n_unknowns
            w = [flint.arb(0)] * n_aug  # the direction of the centre line, d(u, p)/dp
            w[kp] = flint.arb(1)
            sz = [flint.arb(0)] * n_aug  # the box's half-widths per unit of r
            for j, k in enumerate(ucols):
                w[k] = T[j]
                sz[k] = S[j]
            Jc_w = [sum((ARB.number(Jc[i, k]) * w[k] for k in range(n_aug)), flint.arb(0))
                    for i in range(N)]
            Fcol = flint.arb_mat([[ARB.number(f)] for f in Fc])
            MF = Mb * Fcol
            eye = flint.arb_mat(N, N)
            for i in range(N):
                eye[i, i] = flint.arb(1)
            # the previous tube's root at p must fit in this tube at p (checked below)
            d0 = ARB.number(p) - pmb
            r_link = 0.0
            if link is not None:
                r_link = max(upper_bound((link[j] - (yc[k] + d0 * T[j])) / S[j])
                             for j, k in enumerate(ucols))
            # epsilon-inflation of the sheared box X(p) = c + (p - p_m) t + S [-r, r]^N
            r = max(2.0 * max(upper_bound(MF[i, 0]) for i in range(N)), 1.25 * r_link, 1e-14)
            for _ in range(6):
                rb = flint.arb(r)
                box = yc.copy()
                box[kp] = P
                for j, k in enumerate(ucols):
                    box[k] = yc[k] + dP * T[j] + flint.arb(0, 1) * rb * S[j]
                try:
                    hr, hc, hv = aug.derivatives(box, 2, ARB)
                except SageduError:
                    return None
                # centred form: J(u, p) in J(c) + (p - p_m) D + R over the box, with
                # D = H(box) . (1, t) (the second derivatives contracted with the centre
                # line's direction before any magnitude is taken) and R = |H(box)| S r
                D = [[flint.arb(0)] * n_aug for _ in range(N)]
                Ra = [[flint.arb(0)] * n_aug for _ in range(N)]
                for i, (a_, b_), v in zip(hr, hc, hv, strict=True):
                    i, a_, b_ = int(i), int(a_), int(b_)
                    v = ARB.number(v)
                    D[i][a_] = D[i][a_] + v * w[b_]
                    Ra[i][a_] = Ra[i][a_] + abs(v) * sz[b_]
                    if a_ != b_:
                        D[i][b_] = D[i][b_] + v * w[a_]
                        Ra[i][b_] = Ra[i][b_] + abs(v) * sz[a_]

                def entry(i, k, D=D, Ra=Ra, r=r):
                    return (ARB.number(Jc[i, k]) + dP * D[i][k]
                            + flint.arb(0, upper_bound(Ra[i][k]) * r))

                JuS = flint.arb_mat([[entry(i, k) * S[j] for j, k in enumerate(ucols)]
                                     for i in range(N)])
                # d/dp of F(c + (p - p_m) t + S z, p) = J (1, t): 0 at the centre, small
                # along the branch
                Gp = flint.arb_mat([[Jc_w[i] + dP * sum((D[i][k] * w[k] for k in range(n_aug)),
                                                        flint.arb(0))
                                     + flint.arb(0, upper_bound(sum((Ra[i][k] * abs(w[k])
                                                                for k in range(n_aug)),
                                                               flint.arb(0))) * r)]
                                    for i in range(N)])
                Z = eye - Mb * JuS
                ZY = Z * flint.arb_mat([[flint.arb(0, r)] for _ in range(N)])
                MG = Mb * Gp
                K = -(MF + MG * dP) + ZY
                width = max(upper_bound(K[i, 0]) for i in range(N))
                if _DEBUG:
                    print("step", p, p1, "r", r, "width", width)
                if width < r:
                    break
                if not math.isfinite(width):
                    return None
                r = 1.5 * width + 1e-14
            else:
                return None
            # the root at the step's end, enclosed by the same operator with p = p1
            # (z* = -M G(0, p1) + Z z* for the root z*, by the mean value theorem on the
            # segment [0, z*] of the box: so iterating from K stays an enclosure)
            d1 = ARB.number(p1) - pmb
            G1 = -(MF + MG * d1)
            E = G1 + ZY
            for _ in range(3):
                E = G1 + Z * E
            end = [yc[k] + d1 * T[j] + E[j, 0] * S[j] for j, k in enumerate(ucols)]
            if link is not None:
                # the previous tube's root at p (its end) must lie in this tube at p: then
                # it is this tube's (unique) root, and the two tubes are one branch
                for j, k in enumerate(ucols):
                    d = link[j] - (yc[k] + d0 * T[j])
                    if not (abs(d) < rb * S[j]):
                        if _DEBUG:
                            print("link fails", j, d, rb * S[j])
                        return None
        y1 = correct(_predict(ym, t, p1 - pm), p1)
        if y1 is None:
            return None
        tube = Tube(lo, hi, ym[ucols].copy(), t.copy(), r, s, width)
        return tube, end, y1

    def advance(p, p1, state):
        y, link = state
        got = krawczyk_step(y, p, p1, link)
        if got is None:
            return None
        tube, end, y1 = got
        out.tubes.append(tube)
        return (y1, end), 1.5

    link0 = _start_enclosure(system, aug, ucols, u_start, bits)
    if link0 is None:
        raise ConvergenceError("the start could not be certified: no tube can start there")
    end = direction * math.inf if stop_at is None else float(stop_at)
    if (end - p0) * direction < 0:
        end = p0
    done = walk(advance, (y0, link0), p0, end, float(step), h_min=min_step, h_max=max_step,
                max_steps=max_points)
    out.reached = float(done.t)  # type: ignore[arg-type]  # a float or an mpmath number
    out.steps, out.tries = done.accepted, done.tries
    out.stopped = {"reached": f"reached {name} = {stop_at}",
                   "step below h_min": "close to a singularity",
                   "max_steps": f"max_points = {max_points} reached"}.get(done.stopped,
                                                                         done.stopped)
    out.seconds = time.perf_counter() - t0
    return out


def _start_enclosure(system: System, aug: System, ucols, u, bits: int):
    """Balls around the start's root, in the augmented unknowns without the parameter: the
    Kantorovich existence box for the system's unknowns, the exact cable angles of the pose
    (arb) for ``alpha``. The first tube must contain them (it then holds the start's root)."""
    import flint

    from sagedu.model._kinematics import cable_angles
    from sagedu.solvers._certify import certify

    cert = certify(system, np.asarray(u, dtype=float))
    if not cert.certified:
        return None
    ARB = get_backend("arb")
    names = aug.names
    own = {nm: k for k, nm in enumerate(system.names)}
    with arb_precision(bits):
        angles = None
        out = []
        for k in ucols:
            nm = names[k]
            if nm in own:
                j = own[nm]
                out.append(flint.arb(ARB.number(float(u[j])),
                                     flint.arb(cert.existence_radius) * flint.arb(
                                         float(cert.scale[j]))))
            elif nm.startswith("alpha_"):
                if angles is None:
                    angles = cable_angles(system.robot, system.fixed_coordinates(ARB), ARB)
                out.append(angles[int(nm.split("_")[1]) - 1])
            else:
                return None
    return out
