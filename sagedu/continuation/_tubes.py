"""Certified path tracking: a tube around the branch over every parameter step, proved.

The paper's scheme (:func:`sagedu.continuation.follow_certified` with ``certified=False``)
certifies one point per step: Newton from the previous solution converges to the unique root
near it. That does not exclude that between two steps the branch followed is left for another
one. Here every step ``P = [p, p + h]`` is a theorem about *all* parameter values of the step:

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

**Compiled interval kernels** (``kernels="compiled"``, the default where numba is; the arb
evaluation above stays as the reference, ``kernels="arb"``). The same theorem, evaluated with
the interval forms of the generated SymPy kernels (:mod:`sagedu.compiled`'s interval room:
float64 intervals rounded outward, the robot's data and the fixed pose enclosing the
decimals as written) and midpoint-radius linear algebra whose every rounding is bounded.
Three refinements of the enclosure, not of the theorem:

* a radius per unknown (``Tube.radii``, grown by epsilon-inflation component by component),
  so that the box is long only where the branch needs room (near a fold, along its null
  direction);

* the box is centred on a *curve* ``c + dp t + dp^2 kappa / 2`` (``kappa`` the branch's
  float curvature at the centre; :meth:`Tube.center_at`), and ``F`` along it is enclosed by
  its second-order Taylor form with the remainder from the second derivatives over the box
  (``w^T H w + F_u kappa``, preconditioned before any magnitude is taken), so that a step
  is limited by third-order terms instead of the branch's bending;
* ``F_u`` over the box is ``F_u(c) + dp D + ...`` with ``M D`` formed before the interval
  ``dp`` multiplies it (the cancellation in ``M D`` kept).

Near a fold ``|M|`` grows and the float64 enclosure of ``F(c)`` (the data's ulps) would
dominate: there ``F(c)`` alone is evaluated at the point in ball arithmetic. After a test
that passes with room (``|I - M F_u S| < 1/4``, ``< 1/2``) the next step doubles (grows
1.5), else grows 1.2. Measured (``benchmarks/bench_tubes.py``): MARIONET-CRANE branch 1
from x = 1.196 to 1.8e-13 before its fold in 64 tubes (133 tests), 0.5 s on the 2 shared
cores; the float pseudo-arclength continuation takes 47 steps to the fold.

A failed test halves the step (the walk of :func:`sagedu.continuation.walk`); near a fold, where
``F_u`` becomes singular, the steps shrink geometrically and the walk stops at ``min_step``,
reported as *close to a singularity* with the last proved parameter value.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from sagedu.continuation._walk import branch_start, walk
from sagedu.errors import ConvergenceError, InvalidInputError, SageduError
from sagedu.evidence import NUMERICAL, PROVED, Evidence
from sagedu.numbers._backend import get_backend
from sagedu.solvers._certify import arb_precision, upper_bound
from sagedu.systems._system import System

__all__ = ["Tube", "TubeBranch", "follow_tubes", "parametric_krawczyk", "start_enclosure"]

_DEBUG = False  # print each test (development aid)


@dataclass(frozen=True)
class Tube:
    """One proved step: for every parameter ``p`` in ``[p_lo, p_hi]`` exactly one root lies in
    the box ``center_at(p) +- radii * scale`` (``radii``: the same ``radius`` for every
    unknown on the arb path), ``center_at(p) = center + dp tangent (+ dp^2 curvature / 2)``,
    ``dp = p - p_mid`` (the augmented unknowns without the parameter's own column, ``p_mid``
    the middle of the step); ``radius`` is the largest of ``radii`` (the root lies in
    ``center_at(p) +- radius * scale`` too), ``width`` (below ``radius``) bounds the scaled
    distance of the root to the centre curve; ``contraction`` (interval kernels) is the
    weighted row-sum norm ``max_i (|I - M F_u S| radii)_i / radii_i`` over the box."""

    p_lo: float
    p_hi: float
    center: np.ndarray
    tangent: np.ndarray
    radius: float
    scale: np.ndarray
    width: float
    contraction: float = math.nan
    curvature: np.ndarray | None = None
    radii: np.ndarray | None = None

    def center_at(self, p: float) -> np.ndarray:
        """The box's centre at ``p``: ``center + dp tangent (+ dp^2 curvature / 2)``,
        ``dp = p - p_mid`` (float64; the box is ``center_at(p) +- radius * scale``)."""
        dp = p - 0.5 * (self.p_lo + self.p_hi)
        c = self.center + dp * self.tangent
        if self.curvature is not None:
            c = c + 0.5 * dp * dp * self.curvature
        return c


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
    evidence : str
        ``"proved"`` once a tube is (module docstring: for every parameter value from
        ``start`` to ``reached`` exactly one root in the tube, the tubes linked to the
        certified start: one branch); ``"numerical"`` before.
    u0 : ndarray
        The start (the square system's unknowns, polished by Newton).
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
    evidence: Evidence = NUMERICAL
    u0: np.ndarray | None = None

    def to_dict(self) -> dict:
        """JSON-ready summary: evidence, tubes, seconds, the parameter range proved."""
        return {"evidence": self.evidence, "kind": "parameter tubes", "tubes": len(self.tubes),
                "tries": self.tries, "seconds": self.seconds, "parameter": self.parameter,
                "parameter_range": sorted([self.start, self.reached]),
                "stopped": self.stopped}


def _solve(J, b):
    return np.linalg.solve(J, b)


def follow_tubes(system: System, u0: ArrayLike, param: str | tuple[str, int], direction: int = 1,
                 step: float = 1e-3, max_step: float = 0.05, min_step: float = 1e-12,
                 stop_at: float | None = None, max_points: int = 10_000, bits: int = 64,
                 kernels: str = "auto") -> TubeBranch:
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
        Precision of the ball arithmetic (``kernels="arb"``).
    kernels : {"auto", "compiled", "python", "arb"}
        How the test is evaluated: ``"compiled"``, the interval kernels of
        :mod:`sagedu.compiled` under numba (float64 intervals rounded outward, the data as
        written enclosed); ``"python"``, the same generated interval source run without numba;
        ``"arb"``, python-flint balls (the reference, slow). ``"auto"``: compiled where the
        float64 path is (:func:`sagedu.compiled.enabled`), else python. With interval kernels
        the step grows by up to 2 after a test that passes with room (a contraction
        ``|I - M F_u S|`` well below 1), instead of 1.5 after every success.

    Returns
    -------
    TubeBranch
    """

    t0 = time.perf_counter()
    if kernels not in ("auto", "compiled", "python", "arb"):
        raise InvalidInputError(f"kernels must be auto, compiled, python or arb, not {kernels!r}")
    if kernels == "auto":
        from sagedu.compiled._jit import enabled

        kernels = "compiled" if enabled() else "python"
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

    ev = None
    if kernels != "arb":
        from sagedu.compiled._interval import BoxEvaluator

        ev = BoxEvaluator(aug, jit=kernels == "compiled")

    def fc_arb(ym):
        """F at the float point ``ym`` in ball arithmetic (the data as written)."""
        with arb_precision(max(bits, 128)):
            try:
                return list(aug.residual(ARB.asarray(ym), ARB))
            except SageduError:
                return None

    def centre(y, p, p1):
        """The float centre of the step's box (the middle of [p, p1], corrected), its scales,
        the preconditioner and the tangent there: nothing is proved by them."""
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
        return pm, ym, s, M, t

    def interval_step(y, p, p1, link):
        """The parametric test over [p, p1] with the interval kernels."""
        got0 = centre(y, p, p1)
        if got0 is None:
            return None
        pm, ym, s, M, t = got0
        got = parametric_krawczyk(ev, ym, s, M, t, kp, ucols, p, p1, pm, link, fc_arb)
        if got is None:
            return None
        radii, width, contraction, end, kappa = got
        y1 = correct(_predict(ym, t + 0.5 * (p1 - pm) * kappa, p1 - pm), p1)
        if y1 is None:
            return None
        tube = Tube(min(p, p1), max(p, p1), ym[ucols].copy(), t.copy(), float(radii.max()), s,
                    width, contraction, kappa, radii)
        return tube, end, y1

    def krawczyk_step(y, p, p1, link):
        """The parametric test over [p, p1]; returns (tube, end enclosure, y at p1)."""
        import flint

        if ev is not None:
            return interval_step(y, p, p1, link)

        got0 = centre(y, p, p1)
        if got0 is None:
            return None
        pm, ym, s, M, t = got0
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
        grow = 1.5
        if ev is not None:
            c = tube.contraction
            grow = 2.0 if c < 0.25 else 1.5 if c < 0.5 else 1.2
        return (y1, end), grow

    link0 = start_enclosure(system, aug, ucols, u_start, bits)
    if link0 is None:
        raise ConvergenceError("the start could not be certified: no tube can start there")
    if ev is not None:
        from sagedu.compiled._interval import arb_interval

        ends = np.array([arb_interval(b) for b in link0])
        link0 = _mr(ends[:, 0], ends[:, 1])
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
    out.evidence = PROVED if out.tubes else NUMERICAL
    out.u0 = np.asarray(u_start, dtype=float)
    out.seconds = time.perf_counter() - t0
    return out


def start_enclosure(system: System, aug: System, ucols: list[int], u: ArrayLike,
                    bits: int = 64) -> list | None:
    """Balls around the start's root, in the augmented unknowns ``ucols`` (the parameter's
    own column excluded): the Kantorovich existence box for the system's unknowns, the exact
    cable angles of the pose (arb) for ``alpha``. The first tube must contain them (it then
    holds the start's root). None when the start is not certified.

    Parameters
    ----------
    system : System
        The square system at the start; ``aug`` its augmented system ``system.free(param)``.
    ucols : list of int
        Columns of ``aug`` (not the parameter's).
    u : array
        The start (a solution of ``system``, float64).
    bits : int
        Precision of the balls.

    Returns
    -------
    list of flint.arb, or None
    """
    import flint

    from sagedu.model._kinematics import cable_angles
    from sagedu.solvers._certify import certify

    u = np.asarray(u, dtype=float)
    cert = certify(system, u)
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


# ------------------------------------------------------------------ compiled interval path
# Midpoint-radius arithmetic in float64 (round to nearest) with every rounding error bounded
# and added to the radius: for a point matrix A and <m, r>, fl(A m) differs from A m by at
# most gamma_n |A| |m| + n eta (any summation order, FMA or not), and a computed sum of
# nonnegative terms underestimates the exact one by at most a factor (1 - gamma_n); both are
# covered by the factors below (gamma_n < 1.01 n u for n u < 0.01).
_U = 2.0 ** -53
_ETA = 1e-300


def _rup(x, k: int = 4):
    """An upper bound of a nonnegative expression of at most ``k - 1`` roundings."""
    return x * (1 + k * _U) + _ETA


def _mr(lo, hi):
    """``[lo, hi]`` as midpoint and radius."""
    m = 0.5 * lo + 0.5 * hi
    r = np.nextafter(np.maximum(hi - m, m - lo), np.inf)
    return m, r


def _pm_mat(A, m, r):
    """``A <m, r>`` for a point matrix ``A``."""
    n = A.shape[1]
    g = 1.01 * (n + 2) * _U
    aA = np.abs(A)
    mc = A @ m
    rc = (aA @ r + 2 * g * (aA @ np.abs(m)) + n * _ETA) * (1 + 2 * g)
    return mc, rc


def _mr_matvec(Am, Ar, x):
    """``<Am, Ar> x`` for a point vector ``x``."""
    n = Am.shape[1]
    g = 1.01 * (n + 2) * _U
    ax = np.abs(x)
    mc = Am @ x
    rc = (Ar @ ax + 2 * g * (np.abs(Am) @ ax) + n * _ETA) * (1 + 2 * g)
    return mc, rc


def _mr_mr_matvec(Am, Ar, xm, xr):
    """``<Am, Ar> <xm, xr>``."""
    n = Am.shape[1]
    g = 1.01 * (n + 2) * _U
    aAm, axm = np.abs(Am), np.abs(xm)
    mc = Am @ xm
    rc = (aAm @ xr + Ar @ (axm + xr) + 2 * g * (aAm @ axm) + n * _ETA) * (1 + 2 * g)
    return mc, rc


def _scal(am, ar, bm, br):
    """``<am, ar> <bm, br>`` elementwise (scalars broadcast)."""
    m = am * bm
    return m, _rup(np.abs(am) * br + ar * (np.abs(bm) + br) + _U * np.abs(m), 6)


def _add(*terms):
    """The sum of midpoint-radius terms."""
    m = terms[0][0]
    r = terms[0][1]
    k = len(terms)
    for tm, tr in terms[1:]:
        m = m + tm
        r = r + tr
    am = sum(np.abs(t[0]) for t in terms)
    return m, _rup(r + 1.01 * k * _U * am, 2 * k + 2)


def _interval_of(lo, hi, x):
    """Lower and upper ends of ``lo + x`` etc. are built by the caller; this is ``[a, b]``
    of a float ``x`` times an interval ``[lo, hi]``, rounded outward."""
    a, b = lo * x, hi * x
    return np.nextafter(np.minimum(a, b), -np.inf), np.nextafter(np.maximum(a, b), np.inf)


def parametric_krawczyk(ev: Any, ym: np.ndarray, s: np.ndarray, M: np.ndarray, t: np.ndarray,
                        kp: int, ucols: list[int], p: float, p1: float, pm: float,
                        link: tuple[np.ndarray, np.ndarray] | None,
                        fc_arb: Callable[[np.ndarray], list | None] | None = None,
                        link_at: tuple[float, float] | None = None,
                        radii: np.ndarray | None = None) -> tuple | None:
    """The parametric Krawczyk test over ``[p, p1]`` (module docstring) with interval kernels
    ``ev`` (:class:`sagedu.compiled.BoxEvaluator` of the augmented system, or any object with
    its ``residual``, ``jacobian`` and ``hessian`` over boxes), in midpoint-radius float64
    arithmetic with every rounding bounded.

    The system is ``F(u, p) = 0`` with the unknowns ``ucols`` and the parameter column ``kp``
    of ``ev``'s unknowns (square in ``ucols``); ``ym`` the centre (``ym[kp] = pm``), ``s`` the
    box's scales, ``M`` an approximate inverse of ``F_u(ym) S``, ``t`` the float tangent
    ``du/dp`` at ``ym``. ``link`` (midpoint, radius; unscaled), when given, encloses a root
    that must lie in the box at ``p`` (at the parameter values ``link_at = (lo, hi)``, when
    given: a root whose parameter is only known to lie in ``[lo, hi]``, inside ``[p, p1]``).
    ``fc_arb(y)``, when given, encloses ``F`` at a point in ball arithmetic (used where the
    float64 enclosure of ``F(c)`` would dominate the test). ``radii`` (scaled), when given,
    fix the box: it is tested as it is (no epsilon-inflation), to check a given tube.

    Returns
    -------
    tuple or None
        ``(r, width, contraction, end, kappa)`` (``r`` the radii per unknown, scaled;
        ``end``: midpoint and radius of the root at ``p1``, unscaled; ``kappa`` the centre
        curve's curvature), or None when the test fails.
    """
    # an overflow or an invalid operation makes a non-finite enclosure: a failed test
    with np.errstate(over="ignore", invalid="ignore"):
        return _krawczyk(ev, ym, s, M, t, kp, ucols, p, p1, pm, link, fc_arb, link_at, radii)


def _krawczyk(ev, ym, s, M, t, kp, ucols, p, p1, pm, link, fc_arb, link_at, radii):
    """The body of :func:`parametric_krawczyk`."""
    from sagedu.compiled._interval import arb_interval

    N = len(ucols)
    n_aug = N + 1
    w = np.zeros(n_aug)
    w[kp] = 1.0
    w[ucols] = t
    lo_p, hi_p = min(p, p1), max(p, p1)
    dlo = float(np.nextafter(lo_p - pm, -np.inf))
    dhi = float(np.nextafter(hi_p - pm, np.inf))
    hmax = max(-dlo, dhi)
    dPm, dPr = _mr(np.array(dlo), np.array(dhi))
    # at the centre (c, p_m): F and J enclosed (the data as written)
    Flo, Fhi = ev.residual(ym, ym)
    Fm, Fr = _mr(Flo, Fhi)
    Jlo, Jhi = ev.jacobian(ym, ym)
    Jm, Jr = _mr(Jlo, Jhi)
    if not (np.isfinite(Fr).all() and np.isfinite(Jr).all()):
        return None
    MF = _pm_mat(M, Fm, Fr)
    if float(np.max(MF[1])) > 1e-9 and fc_arb is not None:
        # near a fold |M| is large and the float64 enclosure of F(c) (the data's ulps)
        # dominates the test: F(c) at the point in ball arithmetic instead
        Fb = fc_arb(ym)
        if Fb is not None:
            ends = np.array([arb_interval(v) for v in Fb])
            Fm, Fr = _mr(ends[:, 0], ends[:, 1])
            MF = _pm_mat(M, Fm, Fr)
    Jw = _mr_matvec(Jm, Jr, w)
    MJw = _pm_mat(M, *Jw)
    JSm = Jm[:, ucols] * s
    JSr = _rup(Jr[:, ucols] * s + _U * np.abs(JSm))
    MJS = _pm_mat(M, JSm, JSr)
    eye = np.eye(N)
    Z0m = eye - MJS[0]
    Z0r = _rup(MJS[1] + _U * np.abs(Z0m))
    aM = np.abs(M)
    gN = 1.01 * (N + 2) * _U

    sz = np.zeros(n_aug)
    sz[ucols] = s
    kap_aug = np.zeros(n_aug)

    def contract(H_rows, H_cols, vm, vr, v, szr=sz):
        """``H . v`` (midpoint, radius) over the box from per-cable entries, both halves of
        the symmetric ones, and the bound ``|H| szr`` (for the Ra term)."""
        a_, b_ = H_cols[:, 0], H_cols[:, 1]
        off = a_ != b_
        ri = np.concatenate([H_rows, H_rows[off]])
        ca = np.concatenate([a_, b_[off]])
        cb = np.concatenate([b_, a_[off]])
        vm2 = np.concatenate([vm, vm[off]])
        vr2 = np.concatenate([vr, vr[off]])
        flat = ri * n_aug + ca
        prod = vm2 * v[cb]
        Dm = np.zeros(N * n_aug)
        Dabs = np.zeros(N * n_aug)
        Dr = np.zeros(N * n_aug)
        Ra = np.zeros(N * n_aug)
        cnt = np.zeros(N * n_aug)
        np.add.at(Dm, flat, prod)
        np.add.at(Dabs, flat, np.abs(prod))
        np.add.at(Dr, flat, vr2 * np.abs(v[cb]))
        np.add.at(Ra, flat, (np.abs(vm2) + vr2) * szr[cb])
        np.add.at(cnt, flat, 1.0)
        kmax = float(cnt.max()) + 2
        Dr = _rup(Dr + 2.02 * kmax * _U * Dabs, int(2 * kmax + 4))
        Ra = _rup(Ra, int(2 * kmax + 4))
        return (Dm.reshape(N, n_aug), Dr.reshape(N, n_aug)), Ra.reshape(N, n_aug)

    # the branch's curvature at the centre, in float (nothing proved by it: the box is
    # centred on the parabola c + dp t + dp^2 kappa / 2, and the test encloses the rest)
    H_rows, H_cols, hlo0, hhi0 = ev.hessian(ym, ym)
    (D0m, _), _ = contract(H_rows, H_cols, 0.5 * hlo0 + 0.5 * hhi0, np.zeros(len(hlo0)), w)
    kappa = -s * (M @ (D0m @ w))
    if not np.isfinite(kappa).all():
        return None
    kap_aug[ucols] = kappa

    def shifted(d):
        """``ym[ucols] + d t + d^2 kappa / 2`` for an interval ``d`` (midpoint, radius)."""
        dd = _scal(d[0], d[1], d[0], d[1])
        return _add((ym[ucols], np.zeros(N)), _scal(d[0], d[1], t, 0.0),
                    _scal(0.5 * dd[0], 0.5 * dd[1], kappa, 0.0))

    r_link = np.zeros(N)
    if link is not None:
        a0, b0 = (p, p) if link_at is None else link_at
        if link_at is not None and not min(p, p1) <= a0 <= b0 <= max(p, p1):
            return None
        d0 = _mr(np.array(float(np.nextafter(a0 - pm, -np.inf))),
                 np.array(float(np.nextafter(b0 - pm, np.inf))))
        base = shifted(d0)
        dm, dr = _add(link, (-base[0], base[1]))
        r_link = _rup(np.abs(dm) + dr) / s
        if not np.isfinite(r_link).all():
            return None
    # a radius per unknown (scaled), grown by epsilon-inflation
    r = np.maximum(2.0 * (MF[1] + np.abs(MF[0])), 1.25 * r_link) + 1e-14
    if radii is not None:  # a given box: tested as it is, not inflated
        r = np.asarray(radii, dtype=float).copy()
    r_aug = np.zeros(n_aug)
    lo_box = np.empty(n_aug)
    hi_box = np.empty(n_aug)
    lo_box[kp], hi_box[kp] = lo_p, hi_p
    tl, th = _interval_of(dlo, dhi, t)
    h2 = float(_rup(np.array(0.5 * hmax * hmax)))  # dp^2 / 2 in [0, h2]
    kl, kh = _interval_of(0.0, h2, kappa)
    JcK = _mr_matvec(Jm[:, ucols], Jr[:, ucols], kappa)
    for _ in range(10):
        rs = np.nextafter(r * s, np.inf)
        r_aug[ucols] = r
        lo_box[ucols] = np.nextafter(np.nextafter(np.nextafter(ym[ucols] + tl, -np.inf) + kl,
                                                  -np.inf) - rs, -np.inf)
        hi_box[ucols] = np.nextafter(np.nextafter(np.nextafter(ym[ucols] + th, np.inf) + kh,
                                                  np.inf) + rs, np.inf)
        H_rows, H_cols, hlo, hhi = ev.hessian(lo_box, hi_box)
        hm, hr = _mr(hlo, hhi)
        if not np.isfinite(hr).all():
            return None
        # D = H(box) w, Dk = H(box) (0, kappa) and Ra = |H(box)| sz
        (Dm, Dr), Ra = contract(H_rows, H_cols, hm, hr, w, _rup(sz * r_aug))
        (Km_, Kr_), _ = contract(H_rows, H_cols, hm, hr, kap_aug)
        DSm = Dm[:, ucols] * s
        DSr = _rup(Dr[:, ucols] * s + _U * np.abs(DSm))
        MDS = _pm_mat(M, DSm, DSr)
        KSm = Km_[:, ucols] * s
        KSr = _rup(Kr_[:, ucols] * s + _U * np.abs(KSm))
        MKS = _pm_mat(M, KSm, KSr)
        MRa = (aM @ (Ra[:, ucols] * s)) * (1 + 4 * gN) + N * _ETA
        # Z = I - M J_u(X, P) S, J_u(X, P) in J(c) + dp D + dp^2/2 Dk + [-Ra, Ra]
        # (Ra = |H(box)| S r: the radius of the box enters there)
        Zm = Z0m
        Zr = _rup(Z0r + hmax * (np.abs(MDS[0]) + MDS[1]) + h2 * (np.abs(MKS[0]) + MKS[1])
                  + MRa, 10)
        Zabs = np.abs(Zm) + Zr
        Zrr = _rup(Zabs @ r, N + 4)  # Z [-r, r] (midpoint 0)
        contraction = float(np.max(Zrr / r))
        # F along the centre curve: F(c) + dp J(c) w + dp^2/2 phi''(s), |s| <= hmax, with
        # phi''(s) in [w^T H w + J(c) kappa] + 3 s H(w, kappa) + 3/2 s^2 H(kappa, kappa)
        Q0 = _add(_mr_matvec(Dm, Dr, w), JcK)
        MQ0 = _pm_mat(M, *Q0)
        MQ1 = _pm_mat(M, *_mr_matvec(Dm[:, ucols], Dr[:, ucols], kappa))
        MQ2 = _pm_mat(M, *_mr_matvec(Km_[:, ucols], Kr_[:, ucols], kappa))
        a2 = 0.5 * h2
        T2 = _add(_scal(a2, a2, MQ0[0], MQ0[1]),
                  (np.zeros(N), _rup(h2 * (3 * hmax * (np.abs(MQ1[0]) + MQ1[1])
                                           + 1.5 * hmax * hmax * (np.abs(MQ2[0]) + MQ2[1])),
                                     10)))
        K = _add((-MF[0], MF[1]),
                 _scal(-dPm, dPr, MJw[0], MJw[1]),
                 (-T2[0], T2[1]),
                 (np.zeros(N), Zrr))
        Kabs = _rup(np.abs(K[0]) + K[1])
        width = float(np.max(Kabs))
        if _DEBUG:
            print("compiled step", p, p1, "r", r, "width", width, "contraction", contraction,
                  "MF", np.max(np.abs(MF[0]) + MF[1]),
                  "dP MJw", hmax * np.max(np.abs(MJw[0]) + MJw[1]),
                  "T2", np.max(np.abs(T2[0]) + T2[1]))
        if np.all(Kabs < r):
            break
        if not math.isfinite(width) or radii is not None:
            return None
        r = np.maximum(1.5 * Kabs, r) + 1e-14
    else:
        return None
    # the root at the step's end, enclosed by the same operator with p = p1
    d1 = _mr(np.array(float(np.nextafter(p1 - pm, -np.inf))),
             np.array(float(np.nextafter(p1 - pm, np.inf))))
    G1 = _add((-MF[0], MF[1]), _scal(-d1[0], d1[1], MJw[0], MJw[1]), (-T2[0], T2[1]))
    E = _add(G1, _mr_mr_matvec(Zm, Zr, *K))
    for _ in range(3):
        E = _add(G1, _mr_mr_matvec(Zm, Zr, *E))
    end = _add(shifted(d1), _scal(E[0], E[1], s, 0.0))
    if link is not None and not np.all(_rup(np.abs(dm) + dr) < np.nextafter(r * s, -np.inf)):
        if _DEBUG:
            print("link fails")
        return None
    return r, width, contraction, end, kappa
