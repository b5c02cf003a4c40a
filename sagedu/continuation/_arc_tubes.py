"""Certified path tracking through folds: Krawczyk tubes in pseudo-arclength.

:func:`sagedu.continuation.follow_tubes` proves a tube over every *parameter* step; near a
fold ``F_u`` becomes singular, the tubes shrink geometrically and stop before the turn. Here
the parameter ``p`` joins the unknowns, ``y = (u, p)``, and the system is closed by the
pseudo-arclength condition (Keller), as :func:`sagedu.continuation.follow_arclength` and
:mod:`sagedu.continuation._corrector` close it for the float continuation: for each tube a
float origin ``y_ref`` (the enclosure of the previous tube's end) and a direction ``a = t / S0``
(``t`` the unit float tangent in the scaled unknowns ``y / S0`` of the start), and the square
system in ``y`` with the parameter ``sigma``

    G(y, sigma) = ( F(y) ;  a . (y - y_ref) - sigma ) = 0.                      (*)

Its Jacobian ``G_y = [F_y ; a]`` is regular at a regular point of the curve ``F = 0`` and at a
simple fold alike (there ``F_u`` is singular, but ``F_y`` keeps full rank and its null vector,
the tangent, is not orthogonal to ``a``): the augmented system is square and regular through
the fold, which is the arclength parameterisation's whole role. Each tube is the parametric
Krawczyk test of :func:`sagedu.continuation.parametric_krawczyk` (the same theorem, the same
compiled interval kernels :class:`sagedu.compiled.BoxEvaluator` with the parameter column
``F_p``, the same box centred on a parabola and radii per unknown) applied to (*) over an
interval ``[sigma_lo, sigma_hi]``; the row of ``a`` is linear and exact (``a`` and ``y_ref``
are floats, its value enclosed in ball arithmetic).

What is proved, by each :class:`ArcTube`:

* **one point per sigma.** For every ``sigma`` in ``[sigma_lo, sigma_hi]`` the box
  ``center_at(sigma) +- radii * scale`` holds exactly one point ``y(sigma)`` of the curve
  ``F(y) = 0`` on the hyperplane ``a . (y - y_ref) = sigma``; ``G_y`` is nonsingular on the
  box, so ``sigma -> y(sigma)`` is continuous (smooth): the tube holds one arc of the curve, on
  which ``F_y`` has full rank (the curve is a regular 1-manifold there);
* **linked.** The previous tube's end point (enclosed by the same operator at its
  ``sigma_hi``: :attr:`ArcTube.start`) lies in this tube's box at every ``sigma`` its
  enclosure allows (the interval ``a . (start - y_ref)``, inside this tube's range): it is
  then this tube's point at that ``sigma``. Two arcs of a regular 1-manifold through a common
  point are one arc: the chain of tubes is **one connected curve**, from the certified start
  (a Kantorovich ball of the square system's root, with the parameter as written) on.

So where the parameter turns back (a fold of the branch, section III.A.2) the turn is inside
a proved tube, and the branch after the turn is proved to be the same curve as the one before
it: "the partner is found through the fold" becomes a theorem. A **turn** (:class:`ArcTurn`)
is proved when the parameter on a point inside a group of consecutive tubes (the middle of a
tube's box) is proved larger (smaller) than at the group's two ends: the parameter then has
an interior maximum (minimum) on that arc, and its value lies in the enclosure
:attr:`ArcTurn.value`. That the turn is one simple fold (a quadratic turn) is not claimed here:
it is the fold certificate's (:func:`sagedu.analyses.locate_fold`, Moore-Spence), whose point
:meth:`ArcTube.contains` can place inside the tube (then on this curve, by uniqueness).

Step control as :func:`sagedu.continuation.follow_tubes`: the walk of
:func:`sagedu.continuation.walk` in the arclength ``s`` (scaled units: ``sigma`` is ``s``
measured from the tube's origin), the step doubling after a test that passes with room
(contraction ``< 1/4``), growing 1.5 (``< 1/2``) or 1.2, halving after a failure.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from sagedu.continuation._corrector import bordered_tangent
from sagedu.continuation._tubes import parametric_krawczyk, start_enclosure
from sagedu.continuation._walk import branch_start, walk
from sagedu.errors import ConvergenceError, InvalidInputError, SageduError
from sagedu.evidence import NUMERICAL, PROVED, Evidence
from sagedu.numbers._backend import get_backend
from sagedu.solvers._certify import arb_precision
from sagedu.systems._system import System

__all__ = ["ArcTube", "ArcTurn", "ArcTubeBranch", "follow_arclength_tubes"]

_U = 2.0 ** -53


def _hull(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``[lo, hi]`` as midpoint and radius (the radius rounded up)."""
    m = 0.5 * lo + 0.5 * hi
    return m, np.nextafter(np.maximum(hi - m, m - lo), np.inf)


@dataclass(frozen=True)
class ArcTube:
    """One proved tube (module docstring): for every ``sigma`` in ``[sigma_lo, sigma_hi]``
    exactly one point of the curve with ``direction . (y - origin) = sigma`` lies in the box
    ``center_at(sigma) +- radii * scale`` (``y`` the augmented unknowns, the parameter among
    them at :attr:`ArcTubeBranch.kp`).

    Attributes
    ----------
    s0 : float
        The arclength (scaled) at ``sigma = 0``: the tube covers ``s`` in ``[s0 + sigma_lo,
        s0 + sigma_hi]``.
    sigma_lo, sigma_hi : float
    origin, direction : ndarray
        ``y_ref`` and ``a`` of the closing row (exact floats).
    center, tangent, curvature : ndarray
        The centre curve ``center + d tangent + d^2 curvature / 2``, ``d = sigma - sigma_mid``.
    radii, scale : ndarray
        The box's half-widths are ``radii * scale``.
    width, contraction : float
        As :class:`sagedu.continuation.Tube`.
    start, end : (ndarray, ndarray)
        Midpoint and radius enclosing the curve's point linked in (the previous tube's end, or
        the start's certified ball) and the point at ``sigma_hi``.
    parameter_range : (float, float)
        An enclosure of the parameter over the tube's boxes.
    """

    s0: float
    sigma_lo: float
    sigma_hi: float
    origin: np.ndarray
    direction: np.ndarray
    center: np.ndarray
    tangent: np.ndarray
    curvature: np.ndarray
    radii: np.ndarray
    scale: np.ndarray
    width: float
    contraction: float
    start: tuple[np.ndarray, np.ndarray]
    end: tuple[np.ndarray, np.ndarray]
    parameter_range: tuple[float, float]

    @property
    def s_lo(self) -> float:
        """The arclength at the tube's start."""
        return self.s0 + self.sigma_lo

    @property
    def s_hi(self) -> float:
        """The arclength at the tube's end."""
        return self.s0 + self.sigma_hi

    def center_at(self, sigma: float) -> np.ndarray:
        """The box's centre at ``sigma`` (float64)."""
        d = sigma - 0.5 * (self.sigma_lo + self.sigma_hi)
        return self.center + d * self.tangent + 0.5 * d * d * self.curvature

    def contains(self, y: ArrayLike, dps: int = 50) -> bool:
        """Whether the point ``y`` (augmented unknowns; floats or mpmath numbers) lies in the
        tube: ``sigma = direction . (y - origin)`` in the tube's range and ``y`` in the box at
        ``sigma``, decided in mpmath at ``dps`` digits (the tube's floats are exact there).

        A point of the curve that the tube contains is the tube's point at its ``sigma``
        (uniqueness): for instance a certified fold, which is then on this branch.
        """
        import mpmath

        with mpmath.workdps(dps):
            v = [mpmath.mpf(x) for x in np.asarray(y, dtype=object)]
            sig = mpmath.fsum(mpmath.mpf(float(a)) * (x - mpmath.mpf(float(o)))
                              for a, x, o in zip(self.direction, v, self.origin, strict=True))
            if not mpmath.mpf(self.sigma_lo) <= sig <= mpmath.mpf(self.sigma_hi):
                return False
            d = sig - (mpmath.mpf(self.sigma_lo) + mpmath.mpf(self.sigma_hi)) / 2
            for k, x in enumerate(v):
                c = (mpmath.mpf(float(self.center[k])) + d * mpmath.mpf(float(self.tangent[k]))
                     + d * d * mpmath.mpf(float(self.curvature[k])) / 2)
                if abs(x - c) > mpmath.mpf(float(self.radii[k])) * mpmath.mpf(
                        float(self.scale[k])):
                    return False
        return True


@dataclass(frozen=True)
class ArcTurn:
    """Where the parameter turns back along the chain (module docstring).

    Attributes
    ----------
    kind : str
        ``"max"`` or ``"min"`` of the parameter.
    first, last : int
        The tubes (indices into :attr:`ArcTubeBranch.tubes`) whose arc holds the turn.
    value : (float, float)
        An enclosure of the parameter's extremum there (proved), or the tubes' parameter
        range (numerical).
    evidence : str
        ``"proved"`` when the interior extremum is proved, ``"numerical"`` when only the float
        tangents' parameter component changes sign.
    """

    kind: str
    first: int
    last: int
    value: tuple[float, float]
    evidence: Evidence

    def to_dict(self) -> dict:
        """JSON-ready."""
        return {"kind": self.kind, "tubes": [self.first, self.last],
                "value": list(self.value), "evidence": self.evidence}


@dataclass
class ArcTubeBranch:
    """The outcome of :func:`follow_arclength_tubes`.

    Attributes
    ----------
    system : System
        The square system at the start.
    parameter : str
    kp : int
        The parameter's index in the augmented unknowns ``system.free(parameter)``.
    tubes : list of ArcTube
        Consecutive and linked: one curve (module docstring).
    turns : list of ArcTurn
        Where the parameter turns back (the folds of the branch), in order.
    steps, tries : int
        Tubes accepted and Krawczyk tests run.
    end : str
        ``"range"`` (the parameter left ``bounds``), ``"returned"`` (after a turn it crossed
        ``returns_to``), ``"folds"`` (``max_folds`` turns proved), ``"length"``
        (``max_length`` reached), ``"stalled"`` (the step fell below ``min_step``),
        ``"max_steps"``.
    stopped : str
        The same in words.
    seconds : float
    evidence : str
        ``"proved"``: every tube is a theorem and the chain is linked to the certified start
        (the arc covered is one branch); ``"numerical"`` when no tube was proved.
    u0 : ndarray
        The start (the square system's unknowns, polished by Newton).
    """

    system: System
    parameter: str
    kp: int
    tubes: list[ArcTube] = field(default_factory=list)
    turns: list[ArcTurn] = field(default_factory=list)
    steps: int = 0
    tries: int = 0
    end: str = ""
    stopped: str = ""
    seconds: float = 0.0
    evidence: Evidence = NUMERICAL
    u0: np.ndarray | None = None

    @property
    def parameter_range(self) -> tuple[float, float]:
        """An enclosure of the parameter over the whole chain."""
        if not self.tubes:
            return (math.nan, math.nan)
        return (min(t.parameter_range[0] for t in self.tubes),
                max(t.parameter_range[1] for t in self.tubes))

    @property
    def length(self) -> float:
        """The arclength covered (scaled units)."""
        return self.tubes[-1].s_hi if self.tubes else 0.0

    def parameter_at_end(self) -> tuple[float, float]:
        """An enclosure of the parameter at the chain's last point."""
        m, r = self.tubes[-1].end
        return float(np.nextafter(m[self.kp] - r[self.kp], -np.inf)), \
            float(np.nextafter(m[self.kp] + r[self.kp], np.inf))

    def locate(self, y: ArrayLike, dps: int = 50) -> int | None:
        """The index of a tube that contains the point ``y`` (:meth:`ArcTube.contains`), or
        None. A point of the curve found in a tube is this chain's point there: on the branch
        followed (a certified fold, or a solution of the square system at another parameter
        value, which is then proved to lie on this branch)."""
        import mpmath

        with mpmath.workdps(dps):
            p = mpmath.mpf(np.asarray(y, dtype=object)[self.kp])
        for k, t in enumerate(self.tubes):
            lo, hi = t.parameter_range
            if lo <= p <= hi and t.contains(y, dps):
                return k
        return None

    def to_dict(self) -> dict:
        """JSON-ready summary: evidence, tubes, seconds, the parameter range and the turns."""
        return {"evidence": self.evidence, "kind": "arclength tubes", "tubes": len(self.tubes),
                "tries": self.tries, "seconds": self.seconds, "parameter": self.parameter,
                "parameter_range": list(self.parameter_range), "length": self.length,
                "turns": [t.to_dict() for t in self.turns], "end": self.end,
                "stopped": self.stopped}


class _Stop(Exception):
    """Raised inside the walk's step when the chain has reached what was asked."""


class _Rewind(Exception):
    """Raised inside the walk's step when a turn was passed in long tubes: the walk restarts
    before them with a smaller step (``h``)."""

    def __init__(self, h: float):
        super().__init__(h)
        self.h = h


class _Bordered:
    """The square system (*) of the module docstring over the augmented system's boxes:
    ``residual``, ``jacobian`` and ``hessian`` as :class:`sagedu.compiled.BoxEvaluator` gives
    them, on the unknowns ``(y, sigma)``, the last row ``a . (y - y_ref) - sigma``."""

    def __init__(self, ev: Any, aug: System, a: np.ndarray, y_ref: np.ndarray):
        self.ev, self.aug, self.a, self.y_ref = ev, aug, a, y_ref
        self.n = len(a)

    def row(self, lo: np.ndarray, hi: np.ndarray) -> tuple[float, float]:
        """The closing row over a box, in ball arithmetic (outward)."""
        import flint

        from sagedu.compiled._interval import arb_interval

        with arb_precision(128):
            v = -(flint.arb(lo[-1]) + (flint.arb(hi[-1]) - flint.arb(lo[-1])) * flint.arb(0.5, 0.5))
            for k in range(self.n):
                x = flint.arb(lo[k]) + (flint.arb(hi[k]) - flint.arb(lo[k])) * flint.arb(0.5, 0.5)
                v += flint.arb(float(self.a[k])) * (x - flint.arb(float(self.y_ref[k])))
            return arb_interval(v)

    def residual(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        flo, fhi = self.ev.residual(lo[:-1], hi[:-1])
        glo, ghi = self.row(lo, hi)
        return np.append(flo, glo), np.append(fhi, ghi)

    def jacobian(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        jlo, jhi = self.ev.jacobian(lo[:-1], hi[:-1])
        m = jlo.shape[0]
        Jlo = np.zeros((m + 1, self.n + 1))
        Jhi = np.zeros((m + 1, self.n + 1))
        Jlo[:m, :-1], Jhi[:m, :-1] = jlo, jhi
        Jlo[m, :-1] = Jhi[m, :-1] = self.a
        Jlo[m, -1] = Jhi[m, -1] = -1.0
        return Jlo, Jhi

    def hessian(self, lo: np.ndarray, hi: np.ndarray) -> tuple:
        return self.ev.hessian(lo[:-1], hi[:-1])  # the closing row is linear

    def fc_arb(self, ym: np.ndarray) -> list | None:
        """``G`` at the point ``ym`` in ball arithmetic (the data as written)."""
        import flint

        ARB = get_backend("arb")
        with arb_precision(128):
            try:
                F = list(self.aug.residual(ARB.asarray(ym[:-1]), ARB))
            except SageduError:
                return None
            g = -flint.arb(float(ym[-1]))
            for k in range(self.n):
                g += flint.arb(float(self.a[k])) * (flint.arb(float(ym[k]))
                                                    - flint.arb(float(self.y_ref[k])))
            return F + [g]

    # float64 (the centres: nothing proved by them)
    def matrix(self, y: np.ndarray) -> np.ndarray:
        return np.vstack([self.aug.jacobian(y), self.a])

    def correct(self, y: np.ndarray, sigma: float) -> np.ndarray | None:
        """Newton on (*) at fixed ``sigma`` from ``y`` (float64)."""
        y = y.copy()
        s = self.aug.unknown_scale(y)
        for _ in range(12):
            try:
                G = np.append(self.aug.residual(y), self.a @ (y - self.y_ref) - sigma)
                d = np.linalg.solve(self.matrix(y), -G)
            except (SageduError, np.linalg.LinAlgError):
                return None
            if not np.isfinite(d).all():
                return None
            y = y + d
            if np.max(np.abs(d) / s) < 1e-15:
                break
        return y

    def tangent(self, y: np.ndarray) -> np.ndarray:
        """``dy/dsigma`` at ``y``: ``G_y t = (0, ..., 0, 1)``."""
        rhs = np.zeros(self.n)
        rhs[-1] = 1.0
        return np.linalg.solve(self.matrix(y), rhs)


def _arc_start(system: System, aug: System, name: str, kp: int, u: np.ndarray, bits: int
               ) -> tuple[np.ndarray, np.ndarray] | None:
    """The start's certified ball in all the augmented unknowns (the parameter as written:
    a pose coordinate exactly, another parameter as its stored value), midpoint and radius."""
    from sagedu.compiled._interval import arb_interval
    from sagedu.model._pose import COORDINATES
    ucols = [k for k in range(aug.n_unknowns) if k != kp]
    balls = start_enclosure(system, aug, ucols, u, bits)
    if balls is None:
        return None
    ARB = get_backend("arb")
    with arb_precision(max(bits, 128)):
        if name in COORDINATES:
            pb = system.fixed_coordinates(ARB)[COORDINATES.index(name)]
        else:
            pb = ARB.number(system.parameter_value(name))
        ends = np.zeros((aug.n_unknowns, 2))
        ends[kp] = arb_interval(pb)
        for j, k in enumerate(ucols):
            ends[k] = arb_interval(balls[j])
    return _hull(ends[:, 0], ends[:, 1])


def _quad_range(c: float, t: float, k: float, dlo: float, dhi: float, r: float
                ) -> tuple[tuple[float, float], tuple[float, float]]:
    """For the centre curve's component ``c + d t + d^2 k / 2`` over ``d`` in ``[dlo, dhi]``
    and a box half-width ``r``: ``(lo_in, hi_in)``, bounds that the curve's component reaches
    (its smallest value is at most ``lo_in``, its largest at least ``hi_in``), and
    ``(lo, hi)``, an enclosure of the component over the tube's boxes; float64 with the
    rounding of the few operations bounded by a relative slack."""
    ds = [dlo, dhi]
    if k != 0 and dlo < -t / k < dhi:
        ds.append(-t / k)
    vals = [c + d * t + 0.5 * d * d * k for d in ds]
    slack = 16 * _U * (abs(c) + max(abs(d * t) + abs(0.5 * d * d * k) for d in ds) + r) + 1e-300
    lo, hi = min(vals), max(vals)
    return (lo + r + slack, hi - r - slack), (lo - r - slack, hi + r + slack)


def _turn(tubes: list[ArcTube], kp: int, k: int, kind: str) -> ArcTurn:
    """The turn near tubes ``k``, ``k + 1`` (the float tangents' parameter component changes
    sign there): proved on the smallest group of tubes around them that shows an interior
    extremum (module docstring), else numerical."""
    n = len(tubes)
    groups = [(k, k), (k + 1, k + 1), (k, k + 1), (k - 1, k + 1), (k, k + 2), (k - 1, k + 2),
              (k - 2, k + 2), (k - 2, k + 3), (k - 3, k + 3)]
    for i, j in groups:
        if i < 0 or j >= n:
            continue
        am, ar = tubes[i].start
        cm, cr = tubes[j].end
        a = (float(np.nextafter(am[kp] - ar[kp], -np.inf)),
             float(np.nextafter(am[kp] + ar[kp], np.inf)))
        c = (float(np.nextafter(cm[kp] - cr[kp], -np.inf)),
             float(np.nextafter(cm[kp] + cr[kp], np.inf)))
        inner, outer = [], []
        for t in tubes[i:j + 1]:
            dm = 0.5 * (t.sigma_lo + t.sigma_hi)
            got = _quad_range(float(t.center[kp]), float(t.tangent[kp]),
                              float(t.curvature[kp]), t.sigma_lo - dm, t.sigma_hi - dm,
                              float(t.radii[kp] * t.scale[kp]))
            inner.append(got[0])
            outer.append(got[1])
        if kind == "max":
            b = max(x[1] for x in inner)
            ok = b > a[1] and b > c[1]
            value = (b, max(x[1] for x in outer))
        else:
            b = min(x[0] for x in inner)
            ok = b < a[0] and b < c[0]
            value = (min(x[0] for x in outer), b)
        if ok:
            return ArcTurn(kind, i, j, value, PROVED)
    lo = min(t.parameter_range[0] for t in tubes[k:k + 2])
    hi = max(t.parameter_range[1] for t in tubes[k:k + 2])
    return ArcTurn(kind, k, min(k + 1, n - 1), (lo, hi), NUMERICAL)


def follow_arclength_tubes(system: System, u0: ArrayLike, param: str | tuple[str, int],
                           direction: int = 1, step: float = 1e-3, max_step: float = 0.05,
                           min_step: float = 1e-9, bounds: tuple[float, float] | None = None,
                           max_folds: int | None = None, returns_to: float | None = None,
                           max_length: float | None = None, max_tubes: int = 10_000,
                           turn_step: float | None = 2e-3, bits: int = 64,
                           kernels: str = "auto") -> ArcTubeBranch:
    """Follow a branch through its folds in proved pseudo-arclength tubes (module docstring).

    Parameters
    ----------
    system : System
        Square system at the starting parameter value; ``u0`` one of its solutions (it is
        certified: the first tube must contain its Kantorovich ball).
    param : str
        The parameter (becomes an unknown of ``system.free(param)``).
    direction : +1 or -1
        Initial direction of the parameter.
    step, max_step, min_step : float
        First, largest and smallest arclength step, in the scaled unknowns of the start
        (:meth:`sagedu.systems.System.unknown_scale`; as :func:`follow_arclength`'s ``h``).
    bounds : (lo, hi), optional
        Stop when a tube's parameter range leaves this interval.
    max_folds : int, optional
        Stop once that many turns of the parameter are proved (with ``returns_to``: once one
        more is, before the return).
    returns_to : float, optional
        After a turn, stop as soon as the parameter at a tube's end is proved past this
        value (end ``"returned"``): the curve has come back to it.
    max_length : float, optional
        Stop at this arclength (scaled units).
    max_tubes : int
        Most tubes.
    turn_step : float or None
        Where the parameter turns back in tubes longer than this, the chain is taken again
        from before them in tubes shortened by 4 at each try, down to this length: the turn's
        enclosure (:attr:`ArcTurn.value`) is then about as wide as these tubes' boxes
        (MARIONET-CRANE from solution 1 at x = 1.196 through its fold back to x = 1.196:
        57 tubes, the fold enclosed in 1.3e-9, 0.7 s; without refinement 46 tubes and 3e-5).
        None: no refinement.
    bits : int
        Precision of the start's certificate.
    kernels : {"auto", "compiled", "python"}
        The interval kernels (:class:`sagedu.compiled.BoxEvaluator`): numba-compiled, or the
        same generated source in plain Python; ``"auto"``: compiled where the float64 path is.

    Returns
    -------
    ArcTubeBranch
        Its ``evidence`` is ``"proved"`` as soon as one tube is (the chain from the certified
        start is then one branch); ``end`` says whether what was asked was reached.

    Raises
    ------
    ConvergenceError
        The start is not a solution, or could not be certified (no tube can start there).
    InvalidInputError
        A bad parameter, direction or ``kernels``.

    Examples
    --------
    From MARIONET-CRANE's IK solution 1 at the paper's pose, through the fold at
    x = 1.19895... and back to x = 1.196 on the other branch:

    >>> from sagedu.paper import marionet_ik
    >>> robot, ik, u = marionet_ik()
    >>> arc = follow_arclength_tubes(ik, u, "x", returns_to=1.196)
    >>> arc.evidence, arc.end, [t.evidence for t in arc.turns]
    ('proved', 'returned', ['proved'])
    >>> lo, hi = arc.turns[0].value  # the fold x* = 1.19895104362... enclosed
    >>> bool(lo < 1.1989510436242 < hi and hi - lo < 1e-8)
    True
    """
    t_start = time.perf_counter()
    if kernels not in ("auto", "compiled", "python"):
        raise InvalidInputError(f"kernels must be auto, compiled or python, not {kernels!r}")
    from sagedu.compiled._interval import box_evaluator
    from sagedu.compiled._jit import enabled

    jit_on = enabled() if kernels == "auto" else kernels == "compiled"
    name, aug, kp, y0, u_start = branch_start(system, u0, param, direction)
    out = ArcTubeBranch(system, name, kp)
    ev = box_evaluator(aug, jit=jit_on)
    n = aug.n_unknowns
    s0 = aug.unknown_scale(y0)  # the arclength's scales, fixed along the chain
    link0 = _arc_start(system, aug, name, kp, np.asarray(u_start, dtype=float), bits)
    if link0 is None:
        raise ConvergenceError("the start could not be certified: no tube can start there")
    prev = np.zeros(n)
    prev[kp] = direction
    t_unit = bordered_tangent(aug.jacobian(y0) * s0, prev)
    if t_unit[kp] * direction < 0:
        t_unit = -t_unit
    ucols = list(range(n))
    n_proved = [0]
    tries = [0]
    states: list = []  # the walk's state at each tube's end
    cap = [max_step]  # the largest step now (smaller while a turn is refined)

    def advance(s, s_new, state):
        tries[0] += 1
        link, t_u = state
        h = s_new - s
        a = t_u / s0
        y_ref = link[0].copy()
        bd = _Bordered(ev, aug, a, y_ref)
        # the linked point's sigma: a . (link - y_ref), enclosed
        lo_b, hi_b = bd.row(np.append(link[0] - link[1], 0.0), np.append(link[0] + link[1], 0.0))
        if not hi_b < 0.25 * h:
            return None
        sig_lo = lo_b
        pm = 0.5 * (sig_lo + h)
        t_dir = s0 * t_u
        ym = bd.correct(y_ref + pm * t_dir, pm)
        if ym is None:
            return None
        sc = aug.unknown_scale(ym)
        try:
            G = bd.matrix(ym)
            M = np.linalg.inv(G * sc)
            tg = bd.tangent(ym)
        except (SageduError, np.linalg.LinAlgError):
            return None
        if not (np.isfinite(M).all() and np.isfinite(tg).all()):
            return None
        ymf = np.append(ym, pm)
        got = parametric_krawczyk(bd, ymf, sc, M, tg, n, ucols, sig_lo, h, pm, link,
                                  bd.fc_arb, link_at=(lo_b, hi_b))
        if got is None:
            return None
        radii, width, contraction, end, kappa = got
        y1 = bd.correct(ym + (h - pm) * tg + 0.5 * (h - pm) ** 2 * kappa, h)
        if y1 is None:
            return None
        try:
            t_new = bordered_tangent(aug.jacobian(y1) * s0, t_u)
        except (SageduError, np.linalg.LinAlgError):
            return None
        prange = _quad_range(ym[kp], tg[kp], kappa[kp], sig_lo - pm, h - pm,
                             radii[kp] * sc[kp])[1]
        tube = ArcTube(float(s), float(sig_lo), float(h), y_ref, a.copy(), ym.copy(), tg.copy(),
                       kappa.copy(), radii.copy(), sc.copy(), float(width), float(contraction),
                       (link[0].copy(), link[1].copy()), (end[0].copy(), end[1].copy()), prange)
        out.tubes.append(tube)
        k = len(out.tubes) - 1
        if k >= 1:
            t_prev = out.tubes[k - 1].tangent[kp]
            if np.sign(t_prev) != np.sign(tg[kp]) and tg[kp] != 0:
                longest = max(h, out.tubes[k - 1].sigma_hi - out.tubes[k - 1].sigma_lo)
                if turn_step is not None and longest > 1.001 * turn_step:
                    # passed in long tubes: again from before them, in shorter ones (the
                    # turn's enclosure is as wide as its tubes' boxes)
                    del out.tubes[k - 1:], states[k - 1:]
                    cap[0] = max(turn_step, 0.25 * longest)
                    raise _Rewind(cap[0])
                out.turns.append(ArcTurn("max" if t_prev > 0 else "min", k - 1, k,
                                         (math.nan, math.nan), NUMERICAL))
        # settle the turns whose neighbourhood is complete (two tubes past them)
        for i, turn in enumerate(out.turns):
            if turn.evidence == NUMERICAL and math.isnan(turn.value[0]) and k >= turn.last + 2:
                out.turns[i] = _turn(out.tubes, kp, turn.first, turn.kind)
                cap[0] = max_step  # past the turn: the steps may grow again
        n_proved[0] = sum(1 for t in out.turns if t.evidence == PROVED)
        if bounds is not None and (prange[0] < bounds[0] or prange[1] > bounds[1]):
            out.end, out.stopped = "range", f"{name} left [{bounds[0]}, {bounds[1]}]"
            raise _Stop
        if max_folds is not None and (n_proved[0] > max_folds or
                                      (n_proved[0] == max_folds and returns_to is None)):
            out.end, out.stopped = "folds", f"passed {n_proved[0]} fold(s), proved"
            raise _Stop
        if returns_to is not None and out.turns:
            e_lo = end[0][kp] - end[1][kp]
            e_hi = end[0][kp] + end[1][kp]
            last = out.turns[-1]
            past = e_hi < returns_to if last.kind == "max" else e_lo > returns_to
            if past and k > last.last:
                out.end = "returned"
                out.stopped = f"back at {name} = {returns_to} after {len(out.turns)} turn(s)"
                raise _Stop
        states.append(((end[0], end[1]), t_new))
        grow = 2.0 if contraction < 0.25 else 1.5 if contraction < 0.5 else 1.2
        return states[-1], min(grow, cap[0] / h)  # at most the cap (near a turn)

    end = math.inf if max_length is None else float(max_length)
    state, s_at, h_at = (link0, t_unit), 0.0, float(step)
    while True:
        try:
            done = walk(advance, state, s_at, end, h_at, h_min=min_step, h_max=max_step,
                        max_steps=max_tubes - len(out.tubes))
        except _Rewind as again:
            state = states[-1] if states else (link0, t_unit)
            s_at = out.tubes[-1].s_hi if out.tubes else 0.0
            h_at = again.h
            continue
        except _Stop:
            break
        out.end = {"reached": "length", "step below h_min": "stalled",
                   "max_steps": "max_steps"}.get(done.stopped, done.stopped)
        out.stopped = {"reached": f"arclength {max_length} reached",
                       "step below h_min": "step below min_step (no tube proved there)",
                       "max_steps": f"max_tubes = {max_tubes} reached"}.get(done.stopped,
                                                                            done.stopped)
        break
    # the turns left unsettled at the end: settled on the tubes there are
    for i, turn in enumerate(out.turns):
        if math.isnan(turn.value[0]):
            out.turns[i] = _turn(out.tubes, kp, turn.first, turn.kind)
    out.steps, out.tries = len(out.tubes), tries[0]
    out.evidence = PROVED if out.tubes else NUMERICAL
    out.u0 = np.asarray(u_start, dtype=float)
    out.seconds = time.perf_counter() - t_start
    return out
