"""Rigorous certificates that a true solution lies near a computed one.

Two independent tests, both in ball arithmetic (python-flint's ``arb``: every quantity is an
interval that provably contains the exact value; rounding is outward):

* :func:`certify` -- the **Kantorovich theorem** (paper ref. [25]; REFERENCE.md section 3).
  With ``beta >= ||J(u0)^-1||``, ``eta >= ||J(u0)^-1 F(u0)||`` and ``gamma`` a Lipschitz
  constant of ``J`` on a closed ball ``D`` around ``u0``, if ``h = beta gamma eta <= 1/2`` then
  a zero exists within ``t* = 2 eta / (1 + sqrt(1 - 2h))`` of ``u0`` and it is the only one
  within ``min(radius of D, (1 + sqrt(1 - 2h)) / (beta gamma))``.
* :func:`krawczyk` -- the **Krawczyk test**: if
  ``K(X) = u0 - M F(u0) + (I - M J(X)) (X - u0)`` lies inside the box ``X``, ``X`` holds exactly
  one zero.

Scaling. Both are applied to ``G(y) = M F(S y)``: ``S`` is the diagonal of natural sizes of the
unknowns (:meth:`sagedu.systems.System.unknown_scale`), so radii are relative (a radius of
``1e-12`` means every length and force within ``1e-12`` of its own size, every angle within
``1e-12`` rad); ``M`` is a floating-point approximation of ``(J(u0) S)^-1`` (any nonsingular
matrix is allowed: it changes the equations, not their zeros).

``gamma`` is bounded from the second derivatives of the residual (from SymPy) evaluated in ball
arithmetic over the whole ball ``D``: ``||J_G(y) - J_G(y')|| <= gamma ||y - y'||`` with
``gamma = max_i sum_{j,k} sup_D |(M H S S)_{ijk}|``. Nothing is sampled.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import mpmath
import numpy as np
from numpy.typing import ArrayLike

from sagedu._docstrings import shared_docs
from sagedu.errors import InvalidInputError, SageduError
from sagedu.numbers._backend import get_backend
from sagedu.systems._protocol import DifferentiableSystem, SquareSystem

__all__ = ["Certificate", "KrawczykResult", "certify", "krawczyk", "certified_solution",
           "floor_log10", "certified_digits"]


@contextmanager
def arb_precision(bits: int):
    """Set python-flint's working precision to ``bits`` inside the block."""
    import flint

    old = flint.ctx.prec
    flint.ctx.prec = int(bits)
    try:
        yield
    finally:
        flint.ctx.prec = old


def _bits_for(u) -> int:
    """Working precision for a point: 53 bits for floats, the mpmath precision + margin."""
    if isinstance(u, np.ndarray) and u.dtype == object and len(u) and isinstance(u[0], mpmath.mpf):
        return max(mpmath.mp.prec, 53) + 32
    return 53 + 11


def upper_bound(x) -> float:
    """A float >= every point of ``|x|``, x a ball (inf if x is not finite).

    The ball's upper bound is rounded *up* to a float (never to nearest: a bound half an ulp
    too small is not a bound)."""
    import flint

    if not isinstance(x, flint.arb):
        return float(x)
    if not x.is_finite():
        return math.inf
    u = abs(x).upper()
    v = float(u)
    if math.isfinite(v) and flint.arb(v) < u:
        v = math.nextafter(v, math.inf)
    return v


def _lower(x) -> float:
    """A float <= every point of the ball x (-inf if x is not finite), rounded down."""
    import flint

    if not isinstance(x, flint.arb):
        return float(x)
    if not x.is_finite():
        return -math.inf
    lo = x.lower()
    v = float(lo)
    if math.isfinite(v) and flint.arb(v) > lo:
        v = math.nextafter(v, -math.inf)
    return v


def _row_sum_upper(A, nrows: int, ncols: int, weights=None) -> float:
    """``max_i sum_j w_j |A_ij|`` bounded above: the sums are taken in ball arithmetic and
    rounded up once (a float sum of upper bounds can round below the true sum)."""
    import flint

    best = 0.0
    for i in range(nrows):
        acc = flint.arb(0)
        for j in range(ncols):
            a = abs(A[i, j])
            acc = acc + (a if weights is None else a * weights[j])
        best = max(best, upper_bound(acc))
    return best


def _mid_float_matrix(A) -> np.ndarray:
    """Midpoints of an ``arb_mat`` as a float64 array."""
    return np.array([[float(A[i, j].mid()) for j in range(A.ncols())] for i in range(A.nrows())])


def _mat(rows):
    """An ``arb_mat`` from rows of arb numbers."""
    import flint

    return flint.arb_mat([list(r) for r in rows])


def _preconditioned(system, u0, bits):
    """Shared first part of both tests: exact centre, scaling, F(u0), J(u0) S and M."""
    import flint

    ARB = get_backend("arb")
    s = system.unknown_scale(u0)
    uc = ARB.asarray(u0)  # exact: floats and mpf numbers are dyadic
    F0 = system.residual(uc, ARB)
    J0 = system.jacobian(uc, ARB)
    N = system.n_unknowns
    S_arb = [flint.arb(float(v)) for v in s]
    J0S = _mat([[J0[i, j] * S_arb[j] for j in range(N)] for i in range(N)])
    try:
        approx = np.linalg.inv(_mid_float_matrix(J0S)) if bits <= 64 else None
    except np.linalg.LinAlgError:
        approx = None
    if approx is None or not np.isfinite(approx).all():
        try:
            inv = J0S.mid().inv()
        except ZeroDivisionError:
            return None
        M = _mat([[inv[i, j].mid() for j in range(N)] for i in range(N)])
    else:
        M = _mat([[flint.arb(float(v)) for v in row] for row in approx])
    Fcol = flint.arb_mat([[f] for f in F0])
    return s, S_arb, uc, Fcol, J0S, M


@dataclass(frozen=True)
class Certificate:
    """A Kantorovich certificate (module docstring); radii are in the scaled max norm.

    Attributes
    ----------
    certified : bool
        ``h <= 1/2`` was proved: a zero exists within ``existence_radius``.
    beta, eta, gamma, h : float
        Upper bounds, rounded outward.
    existence_radius : float
        A zero lies within this (scaled) distance of ``center``.
    uniqueness_radius : float
        ... and it is the only zero within this distance (0 if not certified).
    domain_radius : float
        Radius of the ball ``D`` over which ``gamma`` was bounded.
    scale : array
        Natural sizes ``S`` of the unknowns: the root's component k is within
        ``existence_radius * scale[k]`` of ``center[k]``.
    digits : int
        Guaranteed significant digits of the least accurate nonzero component.
    center : array
        The point certified.
    reason : str
        Why it was certified (``"h <= 1/2"``) or refused.

    Examples
    --------
    The FK solution of the symmetric robot at its equal-tension lengths (section III.A.1),
    certified in float64 ball arithmetic:

    >>> from sagedu.paper import symmetric_fk
    >>> from sagedu.solvers import newton
    >>> robot, fk, u = symmetric_fk()
    >>> cert = certify(fk, newton(fk, u).solution)
    >>> cert.certified, cert.h <= 0.5, cert.digits >= 10
    (True, True, True)
    >>> cert.existence_radius < cert.uniqueness_radius <= cert.domain_radius
    True
    """

    certified: bool
    beta: float
    eta: float
    gamma: float
    h: float
    existence_radius: float
    uniqueness_radius: float
    domain_radius: float
    scale: np.ndarray
    digits: int
    center: np.ndarray
    reason: str

    def radius_of(self, k: int) -> float:
        """Absolute radius of the enclosure of unknown k.

        Parameters
        ----------
        k : int
            Position of the unknown in ``u``.

        Returns
        -------
        float
            In the unknown's unit (m, N or rad).

        Examples
        --------
        >>> c = Certificate(True, 1.0, 1e-9, 1.0, 1e-9, 2e-9, 1.0, 1.0, np.array([10.0, 1.0]),
        ...                 8, np.array([12.0, 0.5]), "h <= 1/2")
        >>> c.radius_of(0) >= 2e-08
        True

        The product is rounded up (a bound rounded to nearest may fall half an ulp short):

        >>> from fractions import Fraction
        >>> c = Certificate(True, 1.0, 1e-9, 1.0, 1e-9, 1e-9, 1.0, 1.0, np.array([5.0]), 0,
        ...                 np.array([1.0]), "h <= 1/2")
        >>> Fraction(1e-9) * 5 > Fraction(1e-9 * 5), Fraction(c.radius_of(0)) >= Fraction(1e-9) * 5
        (True, True)
        """
        with arb_precision(128):  # the product of two doubles is exact at 106 bits
            return upper_bound(_ball(self.existence_radius) * _ball(float(self.scale[k])))

    def contains(self, u: Any) -> bool:
        """Whether ``u`` provably lies in the existence ball (scaled max norm): compared in
        ball arithmetic from the exact values of ``u``, the centre, the radius and the scales
        (no float rounding can turn an outside point into an inside one)."""
        with _compare_context(self.center, u):
            c, x, sc = _balls(self.center), _balls(u), _balls(self.scale)
            r = _ball(self.existence_radius)
            return all(bool(abs(xk - ck) <= r * sk)
                       for ck, xk, sk in zip(c, x, sc, strict=True))

    def same_root(self, other: Certificate) -> bool:
        """Whether two certificates provably enclose the same zero: ``other``'s existence box
        lies inside this one's uniqueness box, component by component, in exact (ball)
        arithmetic."""
        if not (self.certified and other.certified):
            return False
        with _compare_context(self.center, other.center):
            ru, r2 = _ball(self.uniqueness_radius), _ball(other.existence_radius)
            return all(bool(abs(a - b) + r2 * t <= ru * s) for a, b, s, t in self._paired(other))

    def distinct_from(self, other: Certificate) -> bool:
        """Whether two certificates provably enclose different zeros: their existence boxes are
        disjoint in some component, proved in exact (ball) arithmetic."""
        if not (self.certified and other.certified):
            return False
        with _compare_context(self.center, other.center):
            r1, r2 = _ball(self.existence_radius), _ball(other.existence_radius)
            return any(bool(abs(a - b) > r1 * s + r2 * t) for a, b, s, t in self._paired(other))

    def _paired(self, other: Certificate):
        # (centre, other's centre, scale, other's scale) per component, as balls; called
        # inside _compare_context so that the balls have the working precision
        return zip(_balls(self.center), _balls(other.center), _balls(self.scale),
                   _balls(other.scale), strict=True)


@contextmanager
def _compare_context(*centres):
    """Precision for comparing exact centres: enough that differences of their numbers are
    exact in practice (a ball otherwise, and the comparison stays rigorous)."""
    bits = 53
    for c in centres:
        for x in np.asarray(c).ravel():
            if isinstance(x, mpmath.mpf):
                bits = max(bits, x._mpf_[3])
    with arb_precision(2 * bits + 64):
        yield


def _ball(x):
    """A number (float, int, mpmath, arb) as a ball containing it exactly."""
    return get_backend("arb").number(x)


def _balls(v) -> list:
    return [_ball(x) for x in np.asarray(v).ravel()]


def _exact(x: Any) -> Fraction:
    """A float, int or mpmath number as the rational it is (all are dyadic)."""
    if isinstance(x, mpmath.mpf):
        man, exp = x.man_exp
        return Fraction(int(man)) * Fraction(2) ** int(exp)
    return Fraction(x)


def floor_log10(x: Any) -> int:
    """``floor(log10(x))`` for ``x > 0``, exactly: ``x`` (a float, int, mpmath number or
    Fraction) is taken as the rational it is and compared with powers of ten in integer
    arithmetic (a float ``log10`` can be off by one next to a power of ten).

    Parameters
    ----------
    x : float, int, mpmath number or Fraction

    Returns
    -------
    int

    Examples
    --------
    >>> floor_log10(1000), floor_log10(999.9999999999999), floor_log10(0.001)
    (3, 2, -3)
    >>> floor_log10(Fraction(1) / Fraction(1e-3)), math.floor(-math.log10(1e-3))
    (2, 3)
    """
    q = x if isinstance(x, Fraction) else _exact(x)
    if q <= 0:
        raise InvalidInputError("floor_log10 needs x > 0")
    f = float(q)  # an estimate, corrected exactly below
    d = int(math.floor(math.log10(f))) if 0 < f < math.inf else 0
    while Fraction(10) ** d > q:
        d -= 1
    while Fraction(10) ** (d + 1) <= q:
        d += 1
    return d


def certified_digits(x: Any, radius: float) -> int:
    """``floor(log10(|x| / radius))``, exactly (:func:`floor_log10`), at least 1 (0 for
    ``x = 0``): the significant digits of ``x`` that the enclosure ``x +- radius``
    guarantees, the last one to +-1 unit.

    Parameters
    ----------
    x : float or mpmath number
    radius : float
        > 0.

    Returns
    -------
    int

    Examples
    --------
    The float 1e-3 is a little above 1/1000, so ``1 +- 1e-3`` guarantees 2 digits, not the 3
    that ``log10(1) - log10(1e-3)`` gives in floating point:

    >>> certified_digits(mpmath.mpf(1), 1e-3), certified_digits(mpmath.mpf(1000), 1.0)
    (2, 3)
    """
    ax, r = abs(_exact(x)), _exact(radius)
    if ax == 0:
        return 0
    if r <= 0:
        raise InvalidInputError("the radius must be > 0")
    return max(1, floor_log10(ax / r))


def _digits(center: Any, scale: Any, radius: float) -> int:
    """Guaranteed significant digits, each component counted relative to the larger of its
    value and its natural size (an angle of 1e-17 rad known to 1e-14 rad has 14 digits):
    ``min_k floor(log10(ref_k / (radius s_k)))``, exactly (:func:`floor_log10`)."""
    if radius <= 0:
        return 99
    if not math.isfinite(radius):
        return 0
    r = _exact(radius)
    worst: int | None = None
    for c, s in zip(center, scale, strict=True):
        sk = _exact(float(s))
        ref = max(abs(_exact(c) if isinstance(c, mpmath.mpf) else _exact(float(c))), sk)
        d = floor_log10(ref / (r * sk))
        worst = d if worst is None else min(worst, d)
    return 0 if worst is None else max(0, worst)


@shared_docs
def certify(system: DifferentiableSystem, u: ArrayLike, dps: int | None = None,
            domain_factor: float = 2.0) -> Certificate:
    """Kantorovich certificate of a zero of ``system`` near ``u``.

    Parameters
    ----------
    {system}
    u : array
        The approximate zero (float64, or mpmath numbers for a high-precision certificate).
    dps : int, optional
        Decimal digits of the ball arithmetic; default: enough for ``u``'s own precision.
    domain_factor : float
        The ball ``D`` has radius ``domain_factor * eta`` (>= 2 so that it contains the
        existence ball, ``t* <= 2 eta``). A larger ``D`` gives a larger uniqueness radius and a
        larger ``gamma``.

    Returns
    -------
    Certificate
        ``certified`` is False (with the reason) when the theorem's hypotheses cannot be
        proved: never a false positive, but sometimes a refusal of a true root.

    Raises
    ------
    InvalidInputError
        The system is not square, or ``domain_factor < 2``.

    Examples
    --------
    The FK of the symmetric robot (section III.A.1): the float64 Newton solution is certified;
    a point 0.5 m off in height is refused, with the reason:

    >>> from sagedu.paper import symmetric_fk
    >>> robot, fk, u = symmetric_fk()
    >>> cert = certify(fk, u)
    >>> cert.certified, bool(abs(u[2] - 2.0) <= cert.radius_of(2) + 1e-12)
    (True, True)
    >>> far = u.copy(); far[2] += 0.5
    >>> certify(fk, far).certified
    False
    """
    if not system.is_square:
        raise InvalidInputError("a certificate needs a square system")
    if domain_factor < 2.0:
        raise InvalidInputError("domain_factor must be >= 2 (D must contain the existence ball)")
    import flint

    bits = _bits_for(u) if dps is None else int(dps * 3.33) + 16
    N = system.n_unknowns
    center = np.asarray(u).copy()

    def refuse(reason, **kw):
        """A refusal with the bounds known so far."""
        base = dict(beta=math.inf, eta=math.inf, gamma=math.inf, h=math.inf)
        base.update(kw)
        return Certificate(False, base["beta"], base["eta"], base["gamma"], base["h"], math.inf,
                           0.0, 0.0, system.unknown_scale(center), 0, center, reason)

    with arb_precision(bits):
        try:
            pre = _preconditioned(system, center, bits)
        except SageduError as exc:
            return refuse(f"the point is outside the model's domain: {exc}")
        if pre is None:
            return refuse("J(u) is singular to working precision")
        s, S_arb, uc, Fcol, J0S, M = pre
        P = M * J0S
        try:
            Pinv = P.inv()
        except ZeroDivisionError:
            return refuse("could not prove J(u) nonsingular")
        beta = _row_sum_upper(Pinv, N, N)
        step = Pinv * (M * Fcol)
        eta = max(upper_bound(step[i, 0]) for i in range(N))
        if not (math.isfinite(beta) and math.isfinite(eta)):
            return refuse("non-finite bounds at the point", beta=beta, eta=eta)
        rho = max(domain_factor * eta * (1 + 1e-9), 1e-300)
        # the ball D as a box of arb intervals, component k: u_k +- rho s_k
        ARB = get_backend("arb")
        box = np.array([flint.arb(uc[k], flint.arb(rho) * S_arb[k]) for k in range(N)],
                       dtype=object)
        try:
            gamma = _gamma(system, box, M, S_arb, ARB)
        except SageduError as exc:
            return refuse(f"the ball leaves the model's domain: {exc}", beta=beta, eta=eta)
        if not math.isfinite(gamma):
            return refuse("the second derivatives are unbounded on the ball", beta=beta, eta=eta)
        hb = flint.arb(beta) * flint.arb(gamma) * flint.arb(eta)
        h = upper_bound(hb)
        if not h <= 0.5:
            return refuse(f"h = {h:.3g} > 1/2: the point is not close enough to a root for "
                          "the theorem", beta=beta, eta=eta, gamma=gamma, h=h)
        root = (1 - 2 * flint.arb(h)).sqrt()
        t_star = upper_bound(2 * flint.arb(eta) / (1 + root))
        if gamma > 0:
            uniq = (1 + root) / (flint.arb(beta) * flint.arb(gamma))
            r_u = min(rho, _lower(uniq))
        else:
            r_u = rho
    return Certificate(True, beta, eta, gamma, h, t_star, r_u, rho, s,
                       _digits(center, s, t_star), center, "h <= 1/2")


def _gamma(system, box, M, S_arb, ARB) -> float:
    """``max_i sum_{j,k} sup |(M H S S)_{ijk}|`` over the box (module docstring)."""
    import flint

    rows, cols, vals = system.derivatives(box, 2, ARB)
    N = system.n_unknowns
    pairs: dict[tuple[int, int], int] = {}
    for j, k in cols:
        pairs.setdefault((int(j), int(k)), len(pairs))
    if not pairs:
        return 0.0
    H = [[flint.arb(0)] * len(pairs) for _ in range(system.n_equations)]
    for l_, (j, k), v in zip(rows, cols, vals, strict=True):
        p = pairs[(int(j), int(k))]
        H[int(l_)][p] = H[int(l_)][p] + v * S_arb[int(j)] * S_arb[int(k)]
    MH = M * flint.arb_mat(H)
    mult = [flint.arb(1 if j == k else 2) for (j, k) in pairs]
    return _row_sum_upper(MH, N, len(pairs), mult)


@dataclass(frozen=True)
class KrawczykResult:
    """Outcome of :func:`krawczyk`: ``certified`` means exactly one zero in the box of
    (scaled) radius ``radius`` around ``center``.

    Attributes
    ----------
    certified : bool
        ``K(X)`` was proved inside ``X``.
    radius : float
        Scaled radius of the box ``X`` (0 if not certified).
    contraction : float
        Upper bound of ``||I - M J(X)||`` at the last box tried (< 1 for a useful box).
    scale : array
        Natural sizes of the unknowns (the box's component k has radius
        ``radius * scale[k]``).
    center : array
        The point tested.
    reason : str
        Why it was certified or refused.

    Examples
    --------
    >>> r = KrawczykResult(False, 0.0, 2.0, np.ones(1), np.zeros(1), "J(u) singular")
    >>> r.certified, r.reason
    (False, 'J(u) singular')
    """

    certified: bool
    radius: float
    contraction: float
    scale: np.ndarray
    center: np.ndarray
    reason: str


@shared_docs
def krawczyk(system: SquareSystem, u: ArrayLike, radii: Sequence[float] | None = None,
             dps: int | None = None) -> KrawczykResult:
    """Krawczyk test of a zero near ``u`` (module docstring).

    Tries the scaled box radii ``radii`` (default: 1.5, 2, 4 and 16 times the Newton step
    length) and returns the first that proves existence and uniqueness.

    Parameters
    ----------
    {system}
    u : array
        The approximate zero (float64 or mpmath numbers).
    radii : sequence of float, optional
        Scaled box radii to try, in order.
    dps : int, optional
        Decimal digits of the ball arithmetic; default: enough for ``u``'s own precision.

    Returns
    -------
    KrawczykResult
        Not certified (with the reason) when no radius works.

    Raises
    ------
    InvalidInputError
        The system is not square.

    Examples
    --------
    The FK of the symmetric robot (section III.A.1), an independent check of :func:`certify`:

    >>> from sagedu.paper import symmetric_fk
    >>> robot, fk, u = symmetric_fk()
    >>> k = krawczyk(fk, u)
    >>> k.certified, k.contraction < 1, k.reason
    (True, True, 'K(X) inside X')
    >>> krawczyk(fk, u, radii=[1e-300]).certified
    False
    """
    import flint

    if not system.is_square:
        raise InvalidInputError("the Krawczyk test needs a square system")
    bits = _bits_for(u) if dps is None else int(dps * 3.33) + 16
    N = system.n_unknowns
    center = np.asarray(u).copy()
    s = system.unknown_scale(center)
    with arb_precision(bits):
        try:
            pre = _preconditioned(system, center, bits)
        except SageduError as exc:
            return KrawczykResult(False, 0.0, math.inf, s, center, str(exc))
        if pre is None:
            return KrawczykResult(False, 0.0, math.inf, s, center, "J(u) singular")
        s, S_arb, uc, Fcol, J0S, M = pre
        g0 = M * Fcol
        step = max(upper_bound(g0[i, 0]) for i in range(N))
        if radii is None:
            radii = [f * step for f in (1.5, 2.0, 4.0, 16.0)] if step > 0 else [1e-300]
        ARB = get_backend("arb")
        last = "no radius tried"
        kappa = math.inf
        for r in radii:
            r = float(r)
            box = np.array([flint.arb(uc[k], flint.arb(r) * S_arb[k]) for k in range(N)],
                           dtype=object)
            try:
                JX = system.jacobian(box, ARB)
            except SageduError as exc:
                last = f"the box leaves the model's domain: {exc}"
                continue
            JXS = _mat([[JX[i, j] * S_arb[j] for j in range(N)] for i in range(N)])
            Z = flint.arb_mat(N, N)
            for i in range(N):
                Z[i, i] = flint.arb(1)
            Z = Z - M * JXS
            kappa = _row_sum_upper(Z, N, N)
            Y = flint.arb_mat([[flint.arb(0, r)] for _ in range(N)])
            K = -g0 + Z * Y
            worst = max(upper_bound(K[i, 0]) for i in range(N))
            if worst < r:
                return KrawczykResult(True, r, kappa, s, center, "K(X) inside X")
            last = f"K(X) not inside X at radius {r:.3g} (max |K| = {worst:.3g})"
        return KrawczykResult(False, 0.0, kappa, s, center, last)


@shared_docs
def certified_solution(system: DifferentiableSystem, u: ArrayLike, digits: int
                       ) -> tuple[np.ndarray, Certificate]:
    """Refine ``u`` by mpmath Newton and certify it to ``digits`` significant digits.

    Returns ``(u_mp, certificate)``; the certificate's ``digits >= digits`` is checked, and a
    :class:`~sagedu.errors.ConvergenceError` is raised if Newton or the certificate fails.
    This is the paper's ALIAS claim made checkable: every component of the root is within
    ``existence_radius * scale`` of the returned value.

    Parameters
    ----------
    {system}
    u : array
        A float64 approximate zero.
    digits : int
        Significant digits wanted (the paper reports 50).

    Returns
    -------
    u_mp : ndarray of mpmath numbers
        The refined zero.
    certificate : Certificate
        Certified, with ``digits >= digits``.

    Raises
    ------
    ConvergenceError
        Newton did not converge, or the certificate failed or gave fewer digits.
    InvalidInputError
        ``digits < 1``, or the system is not square.

    Examples
    --------
    >>> from sagedu.paper import symmetric_fk
    >>> robot, fk, u = symmetric_fk()
    >>> u_mp, cert = certified_solution(fk, u, 20)
    >>> cert.certified, cert.digits >= 20, type(u_mp[0]).__name__
    (True, True, 'mpf')
    """
    from sagedu.errors import ConvergenceError
    from sagedu.solvers._newton import polish

    res = polish(system, u, digits)
    if not res.converged:
        raise ConvergenceError(f"polishing to {digits} digits failed: {res.message}")
    with mpmath.workdps(digits + 10):
        cert = certify(system, res.u)
    if not cert.certified:
        raise ConvergenceError(f"the {digits}-digit solution could not be certified: "
                               f"{cert.reason}")
    if cert.digits < digits:
        raise ConvergenceError(f"certified only {cert.digits} digits, {digits} asked")
    return res.u, cert
