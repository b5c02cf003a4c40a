"""The solvers of the float64 compiled path, as plain Python that numba compiles.

The second half of the loops that :mod:`sagedu.compiled` copies into its generated module
(after :mod:`sagedu.compiled`'s ``_jitcore``, whose evaluation of a system's residual and
Jacobian they call): the LU factorisation with partial pivoting, and the iterations built on it,
each the scalar form of the numpy code it replaces, in the same order of operations:

* :func:`newton_solve` -- :func:`sagedu.solvers.newton` in float64, both dampings;
* :func:`reduced_ik_batch` -- :func:`sagedu.analyses.reduced_ik` over a batch of starts;
* :func:`reduced_fk_one` -- :func:`sagedu.analyses.reduced_fk`;
* :func:`deflated_steps`, :func:`homotopy_fk` -- the deflated Newton and the FK length
  homotopy of the searches;
* :func:`arclength_step` -- one pseudo-arclength step of
  :func:`sagedu.continuation.follow_arclength`, with its point diagnostics.
"""

# ruff: noqa: N803, N806  (the paper's symbols: L0, Fx, Fz, J ...)

import math

import numpy as np

# the loops of sagedu.compiled._jitcore that these call (not copied into the generated module:
# it holds their source already, see sagedu.compiled._jit)
from sagedu.compiled._jitcore import (
    cable_forces_one,
    evaluate,
    geometry,
    irvine_d1_full,
    jacobian_into,
    pairwise_sum,
    residual_into,
    state,
    wrench_column,
)


# ------------------------------------------------------------------ linear algebra
def lu_factor(A: np.ndarray, LU: np.ndarray, piv: np.ndarray) -> bool:
    """LU with partial pivoting of a square matrix into ``LU``; False if singular."""
    m = A.shape[0]
    for i in range(m):
        for j in range(m):
            v = A[i, j]
            if not math.isfinite(v):
                return False
            LU[i, j] = v
    for k in range(m):
        p = k
        big = abs(LU[k, k])
        for i in range(k + 1, m):
            if abs(LU[i, k]) > big:
                big = abs(LU[i, k])
                p = i
        piv[k] = p
        if big == 0.0:
            return False
        if p != k:
            for j in range(m):
                tmp = LU[k, j]
                LU[k, j] = LU[p, j]
                LU[p, j] = tmp
        inv = LU[k, k]
        for i in range(k + 1, m):
            LU[i, k] = LU[i, k] / inv
            f = LU[i, k]
            if f != 0.0:
                for j in range(k + 1, m):
                    LU[i, j] -= f * LU[k, j]
    return True


def lu_solve(LU: np.ndarray, piv: np.ndarray, b: np.ndarray, x: np.ndarray) -> bool:
    """Solve with the factors of :func:`lu_factor`; False if the result is not finite."""
    m = LU.shape[0]
    for i in range(m):
        x[i] = b[i]
    for k in range(m):
        p = piv[k]
        if p != k:
            tmp = x[k]
            x[k] = x[p]
            x[p] = tmp
    for i in range(m):
        acc = x[i]
        for j in range(i):
            acc -= LU[i, j] * x[j]
        x[i] = acc
    for i in range(m - 1, -1, -1):
        acc = x[i]
        for j in range(i + 1, m):
            acc -= LU[i, j] * x[j]
        x[i] = acc / LU[i, i]
    for i in range(m):
        if not math.isfinite(x[i]):
            return False
    return True


def scaled_max(v: np.ndarray, scale: np.ndarray) -> float:
    m = 0.0
    for i in range(v.shape[0]):
        a = abs(v[i]) / scale[i]
        if a > m or a != a:
            m = a
    return m


def unknown_scale(u: np.ndarray, s0: np.ndarray, upos: np.ndarray, n: int) -> np.ndarray:
    """:meth:`sagedu.systems.System.unknown_scale`."""
    s = state(u, s0, upos, n)
    out = np.empty(u.shape[0])
    for k in range(u.shape[0]):
        p = upos[k]
        if p < 6:
            out[k] = 1.0
            continue
        block = (p - 6) // n
        i = (p - 6) % n
        if block == 0:
            out[k] = max(abs(s[6 + i]), 1.0)
        elif block == 3:
            out[k] = 1.0
        else:
            out[k] = max(max(abs(s[6 + n + i]), abs(s[6 + 2 * n + i])), 1.0)
    return out


# ------------------------------------------------------------------ Newton
# outcome codes: 0 converged, 1 converged (rounding level), 2 converged (zero residual),
# 10 start outside the domain, 11 non-finite residual at the start, 12 singular Jacobian,
# 13 Irvine singularity in the Jacobian, 14 damping failed, 15 no convergence


def newton_solve(u0: np.ndarray, s0: np.ndarray, upos: np.ndarray, consts: np.ndarray,
                 par: np.ndarray, iflags: np.ndarray, dr0: np.ndarray, npat: int, src: np.ndarray,
                 target: np.ndarray, eq_scale: np.ndarray, pos: np.ndarray, tol: float,
                 max_iter: int, mode: int, theta: float, max_step: float, out: np.ndarray
                 ) -> tuple[int, int, float, float]:
    """:func:`sagedu.solvers._newton` in float64. ``out`` receives the last iterate; returns
    ``(code, iterations, residual_norm, step_norm)``."""
    n = consts.shape[0]
    m = u0.shape[0]
    u = u0.copy()
    u_scale = unknown_scale(u, s0, upos, n)
    natural = mode == 1
    res_tol = 1e-9
    noise = 1e-13
    F = np.empty(eq_scale.shape[0])
    J = np.empty((eq_scale.shape[0], m))
    LU = np.empty((m, m))
    piv = np.empty(m, np.int64)
    du = np.empty(m)
    du_bar = np.empty(m)
    rhs = np.empty(m)
    Ft = np.empty(eq_scale.shape[0])
    trial = np.empty(m)
    st = evaluate(u, s0, upos, consts, par, iflags, dr0, npat, src, target, F, J, False)
    out[:] = u
    if st:
        return 10, 0, math.inf, math.inf
    rn = scaled_max(F, eq_scale)
    if not math.isfinite(rn):
        return 11, 0, rn, math.inf
    sn = math.inf
    have_du = False  # the next correction is a simplified one (old factors)
    t_last = 1.0
    for it in range(1, max_iter + 1):
        if not have_du:
            st = evaluate(u, s0, upos, consts, par, iflags, dr0, npat, src, target, F, J, True)
            if st == 2:
                out[:] = u
                return 13, it, rn, sn
            if not lu_factor(J, LU, piv):
                out[:] = u
                return 12, it, rn, sn
            for i in range(m):
                rhs[i] = -F[i]
            if not lu_solve(LU, piv, rhs, du):
                out[:] = u
                return 12, it, rn, sn
            t = min(1.0, 4 * t_last) if natural else 1.0
        else:
            t = 1.0
        for k in pos:
            if du[k] < 0:
                t = min(t, 0.9 * u[k] / -du[k])
        sn_full = scaled_max(du, u_scale)
        accepted = False
        have_bar = False
        rt = math.inf
        while t > 1e-12:
            for i in range(m):
                trial[i] = u[i] + du[i] * t
            have_bar = False
            st = evaluate(trial, s0, upos, consts, par, iflags, dr0, npat, src, target, Ft, J,
                          False)
            if st:
                rt, progress = math.inf, False
            else:
                rt = scaled_max(Ft, eq_scale)
                progress = not natural and rt <= (1 - 1e-4 * t) * rn
                if natural or (mode == 2 and not progress and t == 1.0
                               and sn_full <= max_step):
                    # the simplified correction: natural monotonicity, or the hybrid's
                    # contraction test of a full step
                    for i in range(m):
                        rhs[i] = -Ft[i]
                    if lu_solve(LU, piv, rhs, du_bar):
                        have_bar = True
                        bound = (1 - t / 4) * sn_full if natural else theta * sn_full
                        progress = scaled_max(du_bar, u_scale) <= bound
                    else:
                        rt, progress = math.inf, False
            if math.isfinite(rt) and (progress or rt == 0.0
                                      or (sn_full * t < tol * 10 and rt <= 2 * rn)):
                accepted = True
                break
            t /= 2
        if not accepted:
            out[:] = u
            return 14, it, rn, sn
        for i in range(m):
            u[i] = trial[i]
            F[i] = Ft[i]
        rn = rt
        sn = sn_full * t
        t_last = t
        have_du = False
        if t == 1.0 and rn <= res_tol:
            if not have_bar:
                for i in range(m):
                    rhs[i] = -F[i]
                ok = lu_solve(LU, piv, rhs, du_bar)
                sn_bar = scaled_max(du_bar, u_scale) if ok else math.inf
            else:
                sn_bar = scaled_max(du_bar, u_scale)
            if sn_bar <= tol:
                out[:] = u
                return 0, it, rn, sn_bar
            if sn_full > 0 and sn_bar / sn_full * sn_bar <= tol:
                for i in range(m):
                    du[i] = du_bar[i]
                have_du = True
        if rn <= noise and sn <= math.sqrt(tol):
            out[:] = u
            return 1, it, rn, sn
        if rn == 0.0:
            out[:] = u
            return 2, it, rn, sn
    out[:] = u
    return 15, max_iter, rn, sn


# ------------------------------------------------------------------ reduced IK
def reduced_static(L: np.ndarray, xr: np.ndarray, zc: np.ndarray, consts: np.ndarray,
                   par: np.ndarray, ca: np.ndarray, sa: np.ndarray, dr0: np.ndarray, Fg: np.ndarray,
                   Fzg: np.ndarray, warm: bool, Fx: np.ndarray, Fz: np.ndarray, Es: np.ndarray
                   ) -> float:
    """Forces (exact catenaries) and static residual at lengths ``L``; its scaled max norm,
    ``inf`` outside the model's domain or when a cable became vertical."""
    n = consts.shape[0]
    g = par[0]
    for i in range(n):
        a, b, st = cable_forces_one(xr[i], zc[i], L[i], consts[i, 6], consts[i, 7], g,
                                    1e-15, 40, Fg[i], Fzg[i], warm)
        if st:
            return math.inf
        Fx[i] = a
        Fz[i] = b
    terms = np.empty((6, n))
    for i in range(n):
        wrench_column(terms, i, Fx[i], Fz[i], ca[i], sa[i], dr0[i])
    rn = 0.0
    for k in range(6):
        Es[k] = pairwise_sum(terms[k])
    Es[2] = Es[2] + par[1]
    for k in range(6):
        a = abs(Es[k])
        if a > rn or a != a:
            rn = a
    rn = rn / par[1]
    for i in range(n):
        if not Fx[i] > 0:
            return math.inf
    return rn


def reduced_ik_one(L0: np.ndarray, free: np.ndarray, xr: np.ndarray, zc: np.ndarray,
                   consts: np.ndarray, par: np.ndarray, ca: np.ndarray, sa: np.ndarray,
                   dr0: np.ndarray, colx: np.ndarray, colz: np.ndarray, max_iter: int, tol: float,
                   Fx: np.ndarray, Fz: np.ndarray) -> bool:
    """:func:`sagedu.analyses.reduced_ik` for one start; True when it ends at a point whose
    scaled static residual is at most 1e-6 (``L0``, ``Fx``, ``Fz`` hold it)."""
    n = consts.shape[0]
    g = par[0]
    nf = free.shape[0]
    Es = np.empty(6)
    zero = np.zeros(n)
    rn = reduced_static(L0, xr, zc, consts, par, ca, sa, dr0, zero, zero, False, Fx, Fz, Es)
    if not math.isfinite(rn):
        return False
    dF = np.empty((n, 2))
    Jr = np.empty((6, nf))
    dL = np.empty(nf)
    L_try = np.empty(n)
    Fg = np.empty(n)
    Fzg = np.empty(n)
    Fx_t = np.empty(n)
    Fz_t = np.empty(n)
    Es_t = np.empty(6)
    LU = np.empty((6, 6))
    piv = np.empty(6, np.int64)
    rhs = np.empty(6)
    for _ in range(max_iter):
        if rn < tol:
            break
        for i in range(n):
            a, b, c, d, e, f = irvine_d1_full(Fx[i], Fz[i], L0[i], consts[i, 6], consts[i, 8])
            # d(Fx, Fz)/dL0 = -[[a, b], [d, e]]^-1 (c, f)
            det = a * e - b * d
            dF[i, 0] = -(e * c - b * f) / det
            dF[i, 1] = -(-d * c + a * f) / det
        for r in range(6):
            for j in range(nf):
                i = free[j]
                Jr[r, j] = colx[r, i] * dF[i, 0] + colz[r, i] * dF[i, 1]
        for r in range(6):
            rhs[r] = -Es[r]
        if nf != 6 or not lu_factor(Jr, LU, piv) or not lu_solve(LU, piv, rhs, dL):
            return False
        t = 1.0
        for j in range(nf):
            if dL[j] < 0:
                t = min(t, 0.5 * L0[free[j]] / -dL[j])
        while True:
            for i in range(n):
                L_try[i] = L0[i]
            for j in range(nf):
                L_try[free[j]] = L0[free[j]] + t * dL[j]
            for i in range(n):
                dLi = L_try[i] - L0[i]
                Fg[i] = max(Fx[i] + dF[i, 0] * dLi, 0.5 * Fx[i])
                Fzg[i] = Fz[i] + dF[i, 1] * dLi
            rt = reduced_static(L_try, xr, zc, consts, par, ca, sa, dr0, Fg, Fzg, True, Fx_t,
                                Fz_t, Es_t)
            if rt < (1 - 1e-4 * t) * rn:
                for i in range(n):
                    L0[i] = L_try[i]
                    Fx[i] = Fx_t[i]
                    Fz[i] = Fz_t[i]
                for r in range(6):
                    Es[r] = Es_t[r]
                rn = rt
                break
            t /= 2
            if t <= 1e-8:
                return False
    _ = g
    return rn <= 1e-6


def reduced_ik_batch(L0s: np.ndarray, free: np.ndarray, xr: np.ndarray, zc: np.ndarray,
                     consts: np.ndarray, par: np.ndarray, ca: np.ndarray, sa: np.ndarray,
                     dr0: np.ndarray, colx: np.ndarray, colz: np.ndarray, max_iter: int, tol: float,
                     Fx: np.ndarray, Fz: np.ndarray, ok: np.ndarray) -> None:
    """:func:`reduced_ik_one` for every row of ``L0s`` (lengths overwritten in place)."""
    for k in range(L0s.shape[0]):
        ok[k] = reduced_ik_one(L0s[k], free, xr, zc, consts, par, ca, sa, dr0, colx, colz,
                               max_iter, tol, Fx[k], Fz[k])


# ------------------------------------------------------------------ reduced FK
def fk_point(q: np.ndarray, s: np.ndarray, consts: np.ndarray, par: np.ndarray, iflags: np.ndarray,
             dr: np.ndarray, F: np.ndarray) -> float:
    """Exact catenaries of the lengths in ``s`` at pose ``q``: fills the state (pose, Fx, Fz,
    alpha), the geometry and the residual; the scaled static residual, or inf outside the
    model's domain (attachment not below its anchor, no catenary, a vertical cable)."""
    n = consts.shape[0]
    g = par[0]
    for k in range(6):
        s[k] = q[k]
    geometry(q, consts, dr)
    for i in range(n):
        if not dr[i, 2] < 0:
            return math.inf
    for i in range(n):
        xr = math.hypot(dr[i, 0], dr[i, 1])
        a, b, st = cable_forces_one(xr, dr[i, 2], s[6 + i], consts[i, 6], consts[i, 7], g,
                                    1e-15, 40, 0.0, 0.0, False)
        if st or not a > 0:
            return math.inf
        s[6 + n + i] = a
        s[6 + 2 * n + i] = b
        s[6 + 3 * n + i] = math.atan2(dr[i, 1], dr[i, 0])
    residual_into(s, dr, consts, par, iflags, F)
    rn = 0.0
    for k in range(6):
        a = abs(F[3 * n + k])
        if a > rn or a != a:
            rn = a
    return rn / par[1]


def reduced_fk_one(q0: np.ndarray, s0: np.ndarray, consts: np.ndarray, par: np.ndarray,
                   iflags: np.ndarray, npat: int, src: np.ndarray, target: np.ndarray,
                   max_iter: int, tol: float, move_p: float, move_a: float, s_out: np.ndarray
                   ) -> bool:
    """:func:`sagedu.analyses.reduced_fk`: Newton in the pose on the static rows, every
    iterate with exact catenaries; the reduced Jacobian is the Schur complement
    ``D - C A^-1 B`` of the cable block of the FK Jacobian. True when the end point has a
    scaled static residual of at most 1e-6 (its full state in ``s_out``)."""
    n = consts.shape[0]
    m = 3 * n
    nu = m + 6
    s = s0.copy()
    s_t = s0.copy()
    dr = np.empty((n, 6))
    F = np.empty(nu)
    F_t = np.empty(nu)
    J = np.empty((nu, nu))
    A = np.empty((m, m))
    LU = np.empty((m, m))
    piv = np.empty(m, np.int64)
    col = np.empty(m)
    sol = np.empty(m)
    X = np.empty((m, 6))
    Jr = np.empty((6, 6))
    LU6 = np.empty((6, 6))
    piv6 = np.empty(6, np.int64)
    rhs = np.empty(6)
    dq = np.empty(6)
    q = q0.copy()
    q_t = np.empty(6)
    rn = fk_point(q, s, consts, par, iflags, dr, F)
    if not math.isfinite(rn):
        return False
    for _ in range(max_iter):
        if rn < tol:
            break
        if jacobian_into(s, consts, iflags, npat, src, target, J) != 0:
            return False
        for i in range(m):
            for j in range(m):
                A[i, j] = J[i, 6 + j]
        if not lu_factor(A, LU, piv):
            return False
        for c in range(6):
            for i in range(m):
                col[i] = J[i, c]
            if not lu_solve(LU, piv, col, sol):
                return False
            for i in range(m):
                X[i, c] = sol[i]
        for r in range(6):
            for c in range(6):
                acc = 0.0
                for k in range(m):
                    acc += J[m + r, 6 + k] * X[k, c]
                Jr[r, c] = J[m + r, c] - acc
            rhs[r] = -F[m + r]
        if not lu_factor(Jr, LU6, piv6) or not lu_solve(LU6, piv6, rhs, dq):
            return False
        big = max(max(abs(dq[0]), abs(dq[1]), abs(dq[2])) / move_p,
                  max(abs(dq[3]), abs(dq[4]), abs(dq[5])) / move_a)
        t = 1.0 if big <= 1 else 1.0 / big
        found = False
        rt = math.inf
        while t > 1e-8:
            for k in range(6):
                q_t[k] = q[k] + t * dq[k]
            rt = fk_point(q_t, s_t, consts, par, iflags, dr, F_t)
            if rt < (1 - 1e-4 * t) * rn:
                found = True
                break
            t /= 2
        if not found:
            return False
        for k in range(6):
            q[k] = q_t[k]
        for k in range(s.shape[0]):
            s[k] = s_t[k]
        for k in range(nu):
            F[k] = F_t[k]
        rn = rt
    for k in range(s.shape[0]):
        s_out[k] = s[k]
    return rn <= 1e-6


# ------------------------------------------------------------------ deflation
def deflated_steps(u0: np.ndarray, known: np.ndarray, power: float, shift: float, max_iter: int,
                   s0: np.ndarray, upos: np.ndarray, consts: np.ndarray, par: np.ndarray,
                   iflags: np.ndarray, dr0: np.ndarray, npat: int, src: np.ndarray,
                   target: np.ndarray, pos: np.ndarray, out: np.ndarray) -> bool:
    """The deflated iteration of :func:`sagedu.analyses._deflated_newton` (Farrell et al.),
    Newton on ``m(u) F(u)`` with ``m = prod_k (1/||u - u_k||^p + shift)``. False where the
    numpy code returns None (a residual outside the domain, a singular Jacobian, a known
    root hit exactly); ``out`` receives the end point."""
    n = consts.shape[0]
    nu = u0.shape[0]
    neq = nu
    u = u0.copy()
    F = np.empty(neq)
    J = np.empty((neq, nu))
    LU = np.empty((nu, nu))
    piv = np.empty(nu, np.int64)
    rhs, d, grad, e, step = np.empty((5, nu))  # five work vectors
    for _ in range(max_iter):
        sc = unknown_scale(u, s0, upos, n)
        if evaluate(u, s0, upos, consts, par, iflags, dr0, npat, src, target, F, J, True):
            return False
        if not lu_factor(J, LU, piv):
            return False
        for i in range(nu):
            rhs[i] = -F[i]
        if not lu_solve(LU, piv, rhs, d):
            return False
        for i in range(nu):
            grad[i] = 0.0
        for k in range(known.shape[0]):
            r2 = 0.0
            for i in range(nu):
                e[i] = (u[i] - known[k, i]) / sc[i]
                r2 += e[i] * e[i]
            if r2 == 0:
                return False
            r_p = r2 ** (-power / 2)
            c = -power * r2 ** (-power / 2 - 1)
            for i in range(nu):
                grad[i] += (c * e[i] / sc[i]) / (r_p + shift)
        gd = 0.0
        for i in range(nu):
            gd += grad[i] * d[i]
        denom = 1 - gd
        for i in range(nu):
            step[i] = d[i] / denom if abs(denom) > 1e-12 else d[i]
        t = 1.0
        for k in pos:
            if step[k] < 0:
                t = min(t, 0.9 * u[k] / -step[k])
        big = 0.0
        for i in range(nu):
            u[i] = u[i] + t * step[i]
            big = max(big, abs(t * step[i]) / sc[i])
        if big < 1e-10:
            break
    for i in range(nu):
        out[i] = u[i]
    return True


# ------------------------------------------------------------------ FK length homotopy
def homotopy_fk(u0: np.ndarray, L_from: np.ndarray, L_to: np.ndarray, s0: np.ndarray,
                upos: np.ndarray, consts: np.ndarray, par: np.ndarray, iflags: np.ndarray,
                dr0: np.ndarray, npat: int, src: np.ndarray, target: np.ndarray,
                eq_scale: np.ndarray, pos: np.ndarray, max_steps: int, out: np.ndarray) -> bool:
    """:func:`sagedu.analyses._homotopy`: an FK solution at lengths ``L_from`` carried to
    ``L_to`` along ``L0(t) = L_from + t (L_to - L_from)``, warm-started Newton (at most 12
    iterations, a step kept if at most 8) with a secant predictor and step halving. True
    with the end point in ``out``; False where the numpy code returns None."""
    n = consts.shape[0]
    nu = u0.shape[0]
    u = u0.copy()
    prev_u = np.empty(nu)
    prev_t = 0.0
    have_prev = False
    s = s0.copy()
    guess = np.empty(nu)
    res_u = np.empty(nu)
    t, dt = 0.0, 0.05
    for _ in range(max_steps):
        if t >= 1.0:
            for i in range(nu):
                out[i] = u[i]
            return True
        t_new = min(1.0, t + dt)
        for i in range(n):
            s[6 + i] = L_from[i] + t_new * (L_to[i] - L_from[i])
        if have_prev:
            ratio = (t_new - t) / (t - prev_t)
            for i in range(nu):
                guess[i] = u[i] + (u[i] - prev_u[i]) * ratio
        else:
            for i in range(nu):
                guess[i] = u[i]
        ok = True
        for i in range(nu):
            if not math.isfinite(guess[i]):
                ok = False
        for k in pos:
            if not guess[k] > 0:
                ok = False  # the numpy code's newton refuses such a start
        it = 0
        if ok:
            code, it, rn, sn = newton_solve(guess, s, upos, consts, par, iflags, dr0, npat, src,
                                            target, eq_scale, pos, 1e-13, 12, 0, 0.0, 0.0, res_u)
            ok = code <= 2 and it <= 8
        if ok:
            for i in range(nu):
                prev_u[i] = u[i]
                u[i] = res_u[i]
            prev_t = t
            have_prev = True
            t = t_new
            if it <= 3:
                dt = min(0.25, dt * 1.5)
        else:
            dt /= 2
            if dt < 1e-6:
                return False
    return False


# ------------------------------------------------------------------ pseudo-arclength
def lu_det(LU: np.ndarray, piv: np.ndarray) -> float:
    """The determinant from the factors of :func:`lu_factor`."""
    d = 1.0
    for k in range(LU.shape[0]):
        d *= LU[k, k]
        if piv[k] != k:
            d = -d
    return d


def arclength_step(y: np.ndarray, t_vec: np.ndarray, h: float, h_min: float, s: np.ndarray,
                   s0: np.ndarray, upos: np.ndarray, consts: np.ndarray, par: np.ndarray,
                   iflags: np.ndarray, dr0: np.ndarray, npat: int, src: np.ndarray,
                   target: np.ndarray, eq_scale: np.ndarray, pos: np.ndarray, drows: np.ndarray,
                   dcols: np.ndarray, ifx: np.ndarray, ifz: np.ndarray, cx: int, cz: int,
                   z_out: np.ndarray, t_out: np.ndarray, Jsq: np.ndarray, W: np.ndarray,
                   diag: np.ndarray) -> tuple[int, float, int]:
    """One step of :func:`sagedu.continuation.follow_arclength` on its augmented system:
    the predictor ``y / s + h t``, the chord corrector on the bordered system (its Jacobian
    at the predicted point serves every iteration; at most 10), ``h`` halved down to
    ``h_min`` until a correction converges with every ``L0``, ``Fx`` > 0; then the unit
    tangent at the new point (oriented by ``t``) and the diagnostics of
    :func:`sagedu.continuation.point_diagnostics` from the same Jacobian: the square matrix
    ``Jsq`` (rows ``drows``, columns ``dcols``), its determinant, the wrench matrix ``W`` (J of
    eq. 5 from the static rows, as ``continuation._wrench_from_jacobian``), its determinant
    for 6 cables (NaN otherwise: the caller takes the singular value) and min Fx, into
    ``diag``.

    Returns ``(code, h, it)``: 0 accepted (``z_out`` the scaled point, ``t_out`` its tangent),
    1 no step accepted down to ``h_min``, 2 accepted but the tangent failed (the caller
    redoes it with numpy, which raises what the numpy path raises).
    """
    n = consts.shape[0]
    m = eq_scale.shape[0]
    nu = y.shape[0]
    F = np.empty(m)
    J = np.empty((m, nu))
    A = np.empty((nu, nu))
    LU = np.empty((nu, nu))
    piv = np.empty(nu, np.int64)
    G, dz, z, zp, yz = np.empty((5, nu))  # five work vectors
    accepted = False
    it_used = 0
    while h >= h_min:
        for i in range(nu):
            zp[i] = y[i] / s[i] + h * t_vec[i]
            z[i] = zp[i]
        ok = False
        have_A = False
        for it in range(10):
            it_used = it
            for i in range(nu):
                yz[i] = z[i] * s[i]
            if evaluate(yz, s0, upos, consts, par, iflags, dr0, npat, src, target, F, J,
                        not have_A):
                break
            for i in range(m):
                F[i] = F[i] / eq_scale[i]
            if not have_A:
                for i in range(m):
                    for j in range(nu):
                        A[i, j] = (J[i, j] * s[j]) / eq_scale[i]
                for j in range(nu):
                    A[m, j] = t_vec[j]
                if not lu_factor(A, LU, piv):
                    break
                have_A = True
            dot = 0.0
            for i in range(nu):
                dot += t_vec[i] * (z[i] - zp[i])
            for i in range(m):
                G[i] = -F[i]
            G[m] = -dot
            if not lu_solve(LU, piv, G, dz):
                break
            big = 0.0
            for i in range(nu):
                z[i] = z[i] + dz[i]
                big = max(big, abs(dz[i]))
            fmax = 0.0
            for i in range(m):
                a = abs(F[i])
                if a > fmax or a != a:
                    fmax = a
            if big < 1e-11 and fmax < 1e-8:
                ok = True
                break
        if ok:
            accepted = True
            for k in pos:
                if not z[k] * s[k] > 0:
                    accepted = False
            if accepted:
                break
        h /= 2
    if not accepted:
        return 1, h, it_used
    for i in range(nu):
        z_out[i] = z[i]
        yz[i] = z[i] * s[i]
    # the tangent: [J s; t] t_new = e_last, normalised
    if evaluate(yz, s0, upos, consts, par, iflags, dr0, npat, src, target, F, J, True):
        return 2, h, it_used
    for i in range(m):
        for j in range(nu):
            A[i, j] = J[i, j] * s[j]
    for j in range(nu):
        A[m, j] = t_vec[j]
        G[j] = 0.0
    G[m] = 1.0
    if not lu_factor(A, LU, piv) or not lu_solve(LU, piv, G, dz):
        return 2, h, it_used
    nrm = 0.0
    for i in range(nu):
        nrm += dz[i] * dz[i]
    nrm = math.sqrt(nrm)
    for i in range(nu):
        t_out[i] = dz[i] / nrm
    # the diagnostics of the point, from the same (unscaled) Jacobian
    k = drows.shape[0]
    for a in range(k):
        for b in range(dcols.shape[0]):
            Jsq[a, b] = J[drows[a], dcols[b]]
    if k == dcols.shape[0]:
        LUs = np.empty((k, k))
        pivs = np.empty(k, np.int64)
        diag[0] = lu_det(LUs, pivs) if lu_factor(Jsq, LUs, pivs) else 0.0
    else:
        diag[0] = math.nan
    min_fx = math.inf
    for i in range(n):
        min_fx = min(min_fx, yz[ifx[i]])
    diag[2] = min_fx
    for i in range(n):
        fx, fz = yz[ifx[i]], yz[ifz[i]]
        tau = math.hypot(fx, fz)
        for r in range(6):
            W[r, i] = Jsq[k - 6 + r, cx + i] * (fx / tau) + Jsq[k - 6 + r, cz + i] * (fz / tau)
    diag[1] = math.nan
    if n == 6:
        LUw = np.empty((6, 6))
        pivw = np.empty(6, np.int64)
        diag[1] = lu_det(LUw, pivw) if lu_factor(W, LUw, pivw) else 0.0
    return 0, h, it_used
