"""Newton's method for the kinematic systems, in float64 or at any mpmath precision.

One implementation serves both: the backend (float64 arrays, or numpy object arrays of mpmath
numbers at ``dps`` digits) is the only difference. Steps are halved until the scaled residual
decreases (a full step is also taken when its simplified correction shows Newton's quadratic
contraction: the default ``damping="hybrid"``), or, with ``damping="natural"``, until the
natural monotonicity test holds (P.
Deuflhard, *Newton Methods for Nonlinear Problems*, 2004: the simplified Newton correction at
the trial point, computed with the factors of the current Jacobian, is smaller than the
Newton correction); they are cut so that every ``Fx`` and ``L0`` stays > 0 (eq. 2 is only
meaningful there). A run that does not converge says so: its :class:`NewtonResult` has
``converged = False`` and :attr:`NewtonResult.solution` raises. In float64 the same iteration
runs compiled (:mod:`sagedu.compiled`) unless ``SAGEDU_JIT=0``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import mpmath
import numpy as np
from numpy.typing import ArrayLike

import sagedu.compiled._jit as jit
from sagedu._docstrings import shared_docs
from sagedu.errors import ConvergenceError, InvalidInputError, SageduError
from sagedu.numbers._backend import FLOAT, MPMATH, Backend
from sagedu.systems._protocol import SquareSystem
from sagedu.systems._system import System

__all__ = ["NewtonResult", "linear_solver", "newton", "polish", "solve_linear", "DAMPINGS",
           "THETA", "HYBRID_STEP"]

#: The step rules of :func:`newton`, in the order of the compiled path's mode numbers.
DAMPINGS = ("residual", "natural", "hybrid")

#: The contraction ``|J(u)^-1 F(u + du)| / |du|`` (scaled max norms) below which the hybrid
#: damping takes a full step that raises the residual. Newton's affine-invariant theory
#: (Deuflhard 2004) reads it as ``h / 2`` with ``h = omega |du|``; ``h <= 1/2`` is where a
#: root is guaranteed close by.
THETA = 0.25

#: The longest full step (scaled max norm: relative for lengths and forces) that the hybrid
#: damping takes on the contraction test: past a fold, a nearly singular Jacobian makes
#: steps of 1.5 (150 % of a length or force) look contracting (MARIONET-CRANE 3 mm past its
#: fold at x_g = 1.199), while the warm starts that need the test step less than 0.2.
HYBRID_STEP = 0.5


@dataclass(frozen=True)
class NewtonResult:
    """Outcome of :func:`newton`.

    Attributes
    ----------
    u : array
        Last iterate (float64 or object array of mpmath numbers).
    converged : bool
    iterations : int
    residual_norm : float
        ``max_i |F_i(u)| / scale_i`` (equation scales of the system).
    step_norm : float
        Last correction in the scaled max norm (relative for lengths and forces).
    message : str
    dps : int or None
        Working precision (None for float64).

    Examples
    --------
    A result is true when it converged; :attr:`solution` refuses one that did not:

    >>> r = NewtonResult(np.zeros(2), False, 60, 1e-3, 1e-2, "no convergence in 60 iterations")
    >>> bool(r)
    False
    >>> r.solution
    Traceback (most recent call last):
    ...
    sagedu.errors.ConvergenceError: Newton did not converge: no convergence in 60 iterations
    """

    u: np.ndarray
    converged: bool
    iterations: int
    residual_norm: float
    step_norm: float
    message: str
    dps: int | None = None

    @property
    def solution(self) -> np.ndarray:
        """``u`` if converged, else raise :class:`ConvergenceError` with the reason.

        Raises
        ------
        ConvergenceError
            The run did not converge.

        Examples
        --------
        >>> NewtonResult(np.ones(2), True, 3, 0.0, 0.0, "converged").solution.tolist()
        [1.0, 1.0]
        """
        if not self.converged:
            raise ConvergenceError(f"Newton did not converge: {self.message}")
        return self.u

    def __bool__(self) -> bool:
        """Whether the run converged."""
        return self.converged


def linear_solver(bk: Backend, A: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """A function ``b -> A^{-1} b`` in the backend, factoring ``A`` once.

    Parameters
    ----------
    bk : Backend
        :data:`~sagedu.numbers.FLOAT` or :data:`~sagedu.numbers.MPMATH` (at the current
        ``mpmath.mp.dps``).
    A : ndarray (m, m)
        The matrix, float64 or an object array of mpmath numbers.

    Returns
    -------
    callable
        ``solve(b)`` for right-hand sides ``b`` of length ``m``, in the backend.

    Raises
    ------
    ZeroDivisionError
        ``A`` is singular or not finite (raised by the returned function; for a non-finite
        float64 matrix already here).

    Examples
    --------
    >>> from sagedu.numbers import FLOAT
    >>> solve = linear_solver(FLOAT, np.array([[2.0, 0.0], [1.0, 4.0]]))
    >>> solve(np.array([2.0, 9.0])).tolist()
    [1.0, 2.0]
    >>> linear_solver(FLOAT, np.ones((2, 2)))(np.ones(2))
    Traceback (most recent call last):
    ...
    ZeroDivisionError: singular matrix
    """
    if bk.name == "float":
        if not np.isfinite(A).all():
            raise ZeroDivisionError("non-finite matrix")

        def solve(b):
            """``A^-1 b`` in float64."""
            try:
                x = np.linalg.solve(A, b)
            except np.linalg.LinAlgError:
                raise ZeroDivisionError("singular matrix") from None
            if not np.isfinite(x).all():
                raise ZeroDivisionError("singular matrix")
            return x

        return solve
    # Arb's floating-point solver (python-flint) at the working precision: the same
    # elimination as mpmath's lu_solve, a hundred times faster on the 60 x 60 systems of a
    # fold; a Newton correction needs no error bound (the certificates are computed apart)
    import flint

    from sagedu.numbers._backend import get_backend

    ARB = get_backend("arb")
    prec = mpmath.mp.prec + 16
    old = flint.ctx.prec
    try:
        flint.ctx.prec = prec
        M = flint.arb_mat([[ARB.number(x) for x in row] for row in A])
    finally:
        flint.ctx.prec = old

    def solve_mp(b):
        """``A^-1 b`` in mpmath numbers (Arb's approximate solve)."""
        saved = flint.ctx.prec
        try:
            flint.ctx.prec = prec
            x = M.solve(flint.arb_mat([[ARB.number(v)] for v in b]), algorithm="approx")
            out = [MPMATH.number(x[i, 0]) for i in range(len(b))]
        finally:
            flint.ctx.prec = saved
        if not all(mpmath.isfinite(v) for v in out):
            raise ZeroDivisionError("singular matrix")
        return np.array(out, dtype=object)

    return solve_mp


def solve_linear(bk: Backend, A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve ``A x = b`` in the backend; raises ``ZeroDivisionError`` if A is singular.

    Parameters
    ----------
    bk : Backend
        The arithmetic, as for :func:`linear_solver`.
    A : ndarray (m, m)
    b : ndarray (m,)

    Returns
    -------
    ndarray (m,)
        ``x``, in the backend.

    Raises
    ------
    ZeroDivisionError
        ``A`` is singular.

    Examples
    --------
    >>> import mpmath
    >>> from sagedu.numbers import MPMATH
    >>> A = np.array([[mpmath.mpf(3), 0], [0, 1]], dtype=object)
    >>> x = solve_linear(MPMATH, A, np.array([1, 1], dtype=object))
    >>> bool(abs(3 * x[0] - 1) < 1e-15), x[1]
    (True, mpf('1.0'))
    """
    return linear_solver(bk, A)(b)


def _scaled_max(bk, v, scale) -> float:
    """``max_i |v_i| / scale_i`` in the backend, as a float (0 for an empty vector)."""
    if bk.name == "float":
        return float(np.max(np.abs(v) / scale)) if len(v) else 0.0
    return float(max(abs(x) / s for x, s in zip(v, scale, strict=True))) if len(v) else 0.0


@shared_docs
def newton(system: SquareSystem, u0: ArrayLike, dps: int | None = None,
           tol: float | None = None, max_iter: int = 60, check_start: bool = True,
           damping: str = "hybrid") -> NewtonResult:
    """Solve ``system.residual(u) = 0`` from ``u0``.

    Parameters
    ----------
    {system}
    u0 : array
        Start (floats or mpmath numbers).
    dps : int, optional
        mpmath decimal digits; ``None`` for float64.
    tol : float, optional
        Converged when the scaled Newton correction is below ``tol`` (default ``1e-13`` in
        float64, ``10**(3 - dps)`` in mpmath) and the scaled residual is small. Once the
        residual is small, the simplified Newton step ``J(u_k)^-1 F(u_k+1)`` (the factors of
        ``J(u_k)`` reused) estimates the error; when it is below ``tol`` the run stops, and
        when one such step is predicted to reach ``tol`` it is taken instead of a new
        Jacobian. ``step_norm`` is then that estimate.
    max_iter : int
    check_start : bool
        Raise :class:`InvalidInputError` if the start has some ``Fx <= 0`` or ``L0 <= 0``.
    damping : {"hybrid", "residual", "natural"}
        How a step is judged. ``"residual"`` halves it until the scaled residual decreases
        (Armijo), which keeps Newton close to the start's root but, next to a fold, halves
        the long steps again and again; ``"natural"`` until the natural monotonicity test
        holds (module docstring), which converges in a few iterations next to a fold but goes
        further, so that past a fold it may reach another root; ``"hybrid"`` (default) is
        residual damping that also takes a full step whose simplified correction contracts
        by :data:`THETA` (Newton's quadratic regime around a nearby root) and is at most
        :data:`HYBRID_STEP` long. Chosen on
        ``benchmarks/bench_jit.py --damping`` (warm starts at 0.1 to 5 times the distance to
        the nearest fold, both presets, 42 cases): hybrid reached the start's root in 18,
        another root in none (median 4 iterations); residual in 11, none (median 34);
        natural in 24, but two starts past a fold reached another branch's root.

    Returns
    -------
    NewtonResult
        Converged or not, with the reason (:attr:`NewtonResult.message`).

    Raises
    ------
    InvalidInputError
        The system is not square, ``damping`` is unknown, or the start has the wrong length,
        a non-finite value, or (with ``check_start``) some ``Fx <= 0`` or ``L0 <= 0``.

    Examples
    --------
    The FK of the symmetric robot at the lengths of its equal-tension IK solution (section
    III.A.1), started 1 cm off in position, returns to that pose:

    >>> from sagedu.paper import symmetric_fk
    >>> robot, fk, u = symmetric_fk()
    >>> result = newton(fk, u + np.r_[0.01, 0.01, 0.01, np.zeros(21)])
    >>> result.converged, bool(np.allclose(result.solution, u, atol=1e-8))
    (True, True)
    >>> newton(fk, -u)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: the start has Fx_1, ... <= 0 (they must be > 0)
    """
    if not system.is_square:
        raise InvalidInputError(
            f"Newton needs a square system; this one has {system.n_equations} equations "
            f"and {system.n_unknowns} unknowns"
        )
    if damping not in DAMPINGS:
        raise InvalidInputError(f"damping must be one of {', '.join(map(repr, DAMPINGS))}, "
                                f"not {damping!r}")
    mode = DAMPINGS.index(damping)
    if dps is None:
        tol = 1e-13 if tol is None else tol
        if jit.enabled() and isinstance(system, System):
            return _newton_compiled(system, u0, float(tol), max_iter, check_start, mode)
        return _newton(system, FLOAT, u0, tol, max_iter, check_start, None, mode)
    with mpmath.workdps(int(dps)):
        t = mpmath.mpf(10) ** (3 - int(dps)) if tol is None else mpmath.mpf(tol)
        return _newton(system, MPMATH, u0, t, max_iter, check_start, int(dps), mode)


def _checked_start(system, bk, u0, check_start) -> np.ndarray:
    """``u0`` as a checked array of the backend (length, finite, positive unknowns > 0)."""
    u = bk.asarray(u0).copy()
    if u.shape != (system.n_unknowns,):
        raise InvalidInputError(
            f"the start must have {system.n_unknowns} values, got shape {u.shape}"
        )
    if bk.name == "float" and not np.isfinite(u).all():
        raise InvalidInputError("the start has a non-finite value")
    pos = system.positive
    if check_start and len(pos) and not np.all(u[pos] > 0):
        bad = [system.names[k] for k in pos if not u[k] > 0]
        raise InvalidInputError(f"the start has {', '.join(bad)} <= 0 (they must be > 0)")
    return u


def _newton_compiled(system: System, u0, tol, max_iter, check_start, mode) -> NewtonResult:
    """The same iteration as :func:`_newton` in float64, compiled (:mod:`sagedu.compiled`)."""
    u = _checked_start(system, FLOAT, u0, check_start)
    out, code, it, rn, sn = jit.newton(system.compiled_plan(),
                                       np.ascontiguousarray(u, dtype=float), tol,
                                       int(max_iter), mode, THETA, HYBRID_STEP)
    if code == 10:
        try:
            with jit.use(False):
                system.residual(u)
            msg = "the start is outside the model's domain"
        except SageduError as exc:
            msg = f"the start is outside the model's domain: {exc}"
    elif code == 15:
        msg = f"no convergence in {max_iter} iterations"
    else:
        msg = jit.NEWTON_MESSAGES[code]
    return NewtonResult(out, code <= 2, it, rn, sn, msg, None)


def _newton(system, bk, u0, tol, max_iter, check_start, dps, mode) -> NewtonResult:
    """The iteration of :func:`newton` in one backend (arguments checked by the caller;
    ``mode`` the index of the damping in :data:`DAMPINGS`)."""
    natural, hybrid = mode == 1, mode == 2
    u = _checked_start(system, bk, u0, check_start)
    pos = system.positive
    eq_scale = system.equation_scale
    u_scale = system.unknown_scale(u)
    res_tol = 1e-9 if bk.name == "float" else float(tol) ** 0.5
    noise = 1e-13 if bk.name == "float" else float(tol) * 1e-2

    def fail(msg, it, rn, sn):
        """A result that did not converge, with the reason."""
        return NewtonResult(u, False, it, rn, sn, msg, dps)

    try:
        F = system.residual(u, bk)
    except SageduError as exc:
        return fail(f"the start is outside the model's domain: {exc}", 0, math.inf, math.inf)
    rn = _scaled_max(bk, F, eq_scale)
    if not math.isfinite(rn):
        return fail("non-finite residual at the start", 0, rn, math.inf)
    sn = math.inf
    solve: Callable[[np.ndarray], np.ndarray] | None = None  # factors of the last Jacobian
    du = None  # the next correction, when it is a simplified one (old factors)
    t_last = 1.0
    for it in range(1, max_iter + 1):
        if du is None:
            try:
                solve = linear_solver(bk, system.jacobian(u, bk))
                du = solve(-F)
            except ZeroDivisionError:
                return fail("singular Jacobian", it, rn, sn)
            except SageduError as exc:
                return fail(str(exc), it, rn, sn)
            # natural damping: after a damped step, try at most four times that damping
            # (Deuflhard's rule of thumb), not the full step again
            t = min(1.0, 4 * t_last) if natural else 1.0
        else:
            t = 1.0
        assert solve is not None  # factored in the first iteration, before any reuse
        shrinking = pos[np.asarray(du[pos] < 0, dtype=bool)]
        if len(shrinking):
            # stop 10 % short of Fx = 0 or L0 = 0
            t = min(t, min(float(0.9 * u[k] / -du[k]) for k in shrinking))
        sn_full = _scaled_max(bk, du, u_scale)
        accepted = False
        while t > 1e-12:
            trial = u + du * (t if bk.name == "float" else mpmath.mpf(t))
            du_bar = None
            try:
                Ft = system.residual(trial, bk)
                rt = _scaled_max(bk, Ft, eq_scale)
                if natural:
                    # natural monotonicity test: the simplified correction at the trial
                    # point, J(u)^-1 F(trial) with the factors at hand, must be smaller than
                    # the Newton correction. It does not depend on how the equations are
                    # scaled, and it accepts the long steps that a nearly singular Jacobian
                    # (a nearby fold) needs, where a residual test halves them again and again
                    du_bar = solve(-Ft)
                    progress = _scaled_max(bk, du_bar, u_scale) <= (1 - t / 4) * sn_full
                else:
                    progress = rt <= (1 - 1e-4 * t) * rn
                    if hybrid and not progress and t == 1.0 and sn_full <= HYBRID_STEP:
                        # a full step that the residual rejects is taken if its simplified
                        # correction contracts by THETA: Newton's quadratic regime around a
                        # root close to u (a warm start next to a fold, where the first step
                        # raises the residual before it collapses); not a long step, which a
                        # nearly singular Jacobian can make look contracting
                        du_bar = solve(-Ft)
                        progress = _scaled_max(bk, du_bar, u_scale) <= THETA * sn_full
            except (SageduError, ZeroDivisionError):
                rt, progress = math.inf, False
            if math.isfinite(rt) and (progress or rt == 0.0
                                      or (sn_full * t < float(tol) * 10 and rt <= 2 * rn)):
                accepted = True
                break
            t /= 2
        if not accepted:
            return fail("damping failed: no step along the Newton direction shows progress "
                        "(near a singularity, or no solution nearby)", it, rn, sn)
        u, F, rn = trial, Ft, rt
        sn = sn_full * t
        t_last = t
        du = None
        if t == 1.0 and rn <= res_tol:
            # the simplified correction estimates the error of the new point
            try:
                du_bar = solve(-F) if du_bar is None else du_bar
                sn_bar = _scaled_max(bk, du_bar, u_scale)
            except ZeroDivisionError:  # pragma: no cover - these factors solved before
                sn_bar = math.inf
            if sn_bar <= float(tol):
                return NewtonResult(u, True, it, rn, sn_bar, "converged", dps)
            if sn_full > 0 and sn_bar / sn_full * sn_bar <= float(tol):
                # its contraction says that one step with the old factors reaches tol: take
                # it and save a Jacobian (Newton with reuse of the last factors)
                du = du_bar
        if rn <= noise and sn <= float(tol) ** 0.5:
            # residual at rounding level: an ill-conditioned Jacobian keeps the correction
            # above tol, but no further step can improve the point
            return NewtonResult(u, True, it, rn, sn, "converged (residual at rounding level)",
                                dps)
        if rn == 0.0:
            return NewtonResult(u, True, it, rn, sn, "converged (zero residual)", dps)
    return fail(f"no convergence in {max_iter} iterations", max_iter, rn, sn)


@shared_docs
def polish(system: SquareSystem, u: ArrayLike, digits: int, max_iter: int = 30) -> NewtonResult:
    """Refine a (float64) solution to ``digits`` significant digits by mpmath Newton.

    Works at ``digits + 10`` decimal digits; quadratic convergence means a handful of steps.

    Parameters
    ----------
    {system}
    u : array
        A float64 solution (or close to one).
    digits : int
        Significant digits wanted, >= 1.
    max_iter : int
        Iterations allowed.

    Returns
    -------
    NewtonResult
        In mpmath numbers, ``dps = digits + 10``.

    Raises
    ------
    InvalidInputError
        ``digits < 1``, or as :func:`newton`.

    Examples
    --------
    A float64 FK solution refined to 16 digits: the exact FK at the rounded lengths lies within
    float64 rounding of it, and the residual vanishes to the working precision:

    >>> import mpmath
    >>> from sagedu.paper import symmetric_fk
    >>> robot, fk, u = symmetric_fk()
    >>> fine = polish(fk, u + 1e-9, 16)
    >>> fine.converged, fine.dps, bool(abs(fine.solution[2] - 2) < 1e-13)
    (True, 26, True)
    >>> with mpmath.workdps(26):
    ...     bool(max(abs(fk.residual(fine.u))) < 1e-20)
    True
    """
    if digits < 1:
        raise InvalidInputError("digits must be >= 1")
    dps = int(digits) + 10
    with mpmath.workdps(dps):
        u_mp = MPMATH.asarray(u)
        return newton(system, u_mp, dps=dps, tol=mpmath.mpf(10) ** (-digits - 3),
                      max_iter=max_iter)
