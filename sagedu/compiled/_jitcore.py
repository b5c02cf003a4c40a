"""The loops of the float64 compiled path, as plain Python that numba compiles.

Its functions are not run as they are, but for :func:`monotone_root` (the one root finder)
and :func:`weight_terms`, which :mod:`sagedu.model` also calls, on floats and mpmath numbers
and on numpy arrays. :mod:`sagedu.compiled` copies the source into a generated module after the
kernels that :mod:`sagedu.model` prints from the SymPy derivation, and compiles every
function with ``numba.njit``. The two names below that raise are placeholders for those
generated kernels (``irvine_d1_full``: the partials of eq. 2; ``cable_values``: the per-cable
derivative rows of one system's layout). Nothing here differentiates anything: every
derivative comes from the generated kernels.

Each loop is the scalar (one element at a time) form of the numpy code it replaces, in the
same order of operations, so that the compiled and the numpy paths agree to rounding:

* :func:`irvine_xz` -- :func:`sagedu.model._irvine` (eq. 2, cancellation-free);
* :func:`cable_forces_one` -- :func:`sagedu.model.cable_forces` for one cable, with its
  bracketed fallback;
* :func:`evaluate` -- :meth:`sagedu.systems.System.residual` and ``jacobian``;
* :func:`newton_solve` -- :func:`sagedu.solvers.newton` in float64, both dampings;
* :func:`reduced_ik_batch` -- :func:`sagedu.analyses.reduced_ik` over a batch of starts.
"""

# ruff: noqa: N806  (the paper's symbols: L0, Fx, Fz, J ...)

import math

import numpy as np


def irvine_d1_full(Fx, Fz, L0, EA, w):  # pragma: no cover - replaced by generated code
    raise NotImplementedError


def cable_values(L0, Fx, Fz, alpha, q0, q1, q2, q3, q4, q5, Ax, Ay, Az, bx, by, bz, EA, w,
                 V):  # pragma: no cover - replaced by generated code
    raise NotImplementedError


# ------------------------------------------------------------------ eq. 2, one cable
_SPLIT = 134217729.0  # 2**27 + 1 (Dekker)


def two_prod(a, b):
    """``(p, e)`` with ``p = fl(a b)`` and ``p + e = a b`` exactly (Dekker's product)."""
    p = a * b
    c = _SPLIT * a
    ah = c - (c - a)
    al = a - ah
    c = _SPLIT * b
    bh = c - (c - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def two_sum(a, b):
    """``(s, e)`` with ``s = fl(a + b)`` and ``s + e = a + b`` exactly (Knuth's sum)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def weight_terms(Fz, mu, g, L0):
    """``(w L0, Fz - w L0, 2 Fz - w L0)`` with ``w L0 = mu g L0`` carried to twice float64's
    precision, so that the differences lose nothing to cancellation (element-wise: the numpy
    path of :mod:`sagedu.model` calls it on arrays)."""
    w, ew = two_prod(mu, g)
    hi, lo = two_prod(w, L0)
    lo = lo + ew * L0
    t, et = two_sum(Fz, -hi)
    v = t + (et - lo)
    t2, et2 = two_sum(2.0 * Fz, -hi)
    s = t2 + (et2 - lo)
    return hi + lo, v, s


def irvine_xz(Fx, Fz, L0, EA, mu, g):
    """Eq. 2 in the cancellation-free form of :mod:`sagedu.model`, one cable."""
    w = mu * g
    wL0, v, s = weight_terms(Fz, mu, g, L0)
    u = Fz
    h = Fx
    r1 = math.hypot(h, u)
    r2 = math.hypot(h, v)
    rs = r1 + r2
    z = s * L0 * (1 / (2 * EA) + 1 / rs)
    if h == 0:
        return 0.0, z
    if v >= 0:
        D = math.log1p(wL0 * (1 + s / rs) / (v + r2))
    elif u <= 0:
        D = math.log1p(wL0 * (1 - s / rs) / (r1 - u))
    else:
        D = math.asinh(u / h) + math.asinh(-v / h)
    return h * L0 / EA + (h / w) * D, z


# ------------------------------------------------------------------ one-cable inverse
def start_forces(x, z, L0, EA, w):
    """``sagedu.model._start`` for one cable."""
    chord = math.hypot(x, z)
    chord_safe = chord if chord > 0 else 1.0
    if chord >= L0:
        T = EA * (chord / L0 - 1) + w * L0
        return T * x / chord_safe, T * z / chord_safe + w * L0 / 2
    x_safe = x if x > 0 else 1.0
    lam2 = ((L0 * L0 - z * z) / (x_safe * x_safe) - 1) * 3
    lam = math.sqrt(lam2 if lam2 > 0 else 1.0) if lam2 > 0.04 else 0.2
    if lam > 50:
        lam = 50.0
    Fx_s = w * x / (2 * lam)
    d, a = w * z, w * L0 / 2
    den = 4 * a * a - d * d
    return Fx_s, a + d / 2 * math.sqrt(1 + 4 * Fx_s * Fx_s / den)


def _z_value(Fz, h, z, L0, EA, mu, g):
    return irvine_xz(h, Fz, L0, EA, mu, g)[1] - z


def _x_value(xi, x, z, L0, EA, mu, g, tol):
    h = math.exp(xi)
    return irvine_xz(h, Fz_at(h, z, L0, EA, mu, g, tol), L0, EA, mu, g)[0] - x


def monotone_root(f, args, lo, hi, flo, fhi, tol_x):
    """Root of ``t -> f(t, *args)``, increasing, bracketed by ``lo < hi`` with values ``flo < 0
    < fhi`` (Illinois regula falsi, at most 400 steps).

    The one root finder of the package: :mod:`sagedu.model` runs it as plain Python on floats
    and mpmath numbers, the compiled path on float64 (:mod:`sagedu.compiled` inlines it at each
    call, so that ``f`` is a known function there and the callers stay cacheable). Returns the
    midpoint of the final bracket, which holds the root whatever happened: its width (at most
    ``tol_x``, or two adjacent floats) is the accuracy.
    """
    side = 0
    for _ in range(400):
        if hi - lo <= tol_x:
            break
        m = (lo * fhi - hi * flo) / (fhi - flo)
        if not lo < m < hi:
            m = (lo + hi) / 2
            if not lo < m < hi:
                break  # the bracket is two adjacent numbers: as fine as it gets
        fm = f(m, *args)
        if fm == 0:
            return m
        # Illinois: the end that stays twice in a row has its value halved (no stagnation)
        if fm < 0:
            lo, flo = m, fm
            if side == -1:
                fhi = fhi / 2
            side = -1
        else:
            hi, fhi = m, fm
            if side == 1:
                flo = flo / 2
            side = 1
    return (lo + hi) / 2


def Fz_at(h, z, L0, EA, mu, g, tol):
    """``sagedu.model._Fz_at``: the Fz that puts the end at height z for horizontal force h."""
    w = mu * g
    lo, hi = -(w * L0 + abs(h) + 1), w * L0 + abs(h) + 1
    flo = _z_value(lo, h, z, L0, EA, mu, g)
    fhi = _z_value(hi, h, z, L0, EA, mu, g)
    while flo > 0:
        lo = 2 * lo
        flo = _z_value(lo, h, z, L0, EA, mu, g)
    while fhi < 0:
        hi = 2 * hi
        fhi = _z_value(hi, h, z, L0, EA, mu, g)
    return monotone_root(_z_value, (h, z, L0, EA, mu, g), lo, hi, flo, fhi,
                         tol * (abs(lo) + abs(hi) + w * L0))


def bracketed_forces(x, z, L0, EA, mu, g, tol):
    """``sagedu.model._bracketed_forces``; status 1 when no bracket is found."""
    w = mu * g
    xi0 = math.log(w * L0 + EA * 1e-6)
    lo, hi = xi0 - 2, xi0 + 2
    flo = _x_value(lo, x, z, L0, EA, mu, g, tol)
    fhi = _x_value(hi, x, z, L0, EA, mu, g, tol)
    while flo > 0:
        lo = lo - 5
        flo = _x_value(lo, x, z, L0, EA, mu, g, tol)
        if lo < -700:
            return 1.0, 0.0, 1
    while fhi < 0:
        hi = hi + 5
        fhi = _x_value(hi, x, z, L0, EA, mu, g, tol)
        if hi > 700:
            return 1.0, 0.0, 1
    xi = monotone_root(_x_value, (x, z, L0, EA, mu, g, tol), lo, hi, flo, fhi,
                       tol * (1 + abs(lo) + abs(hi)))
    h = math.exp(xi)
    Fz = Fz_at(h, z, L0, EA, mu, g, tol)
    xi_, zi_ = irvine_xz(h, Fz, L0, EA, mu, g)
    rx, rz = xi_ - x, zi_ - z
    for _ in range(4):
        a, b, _c0, c, d, _c1 = irvine_d1_full(h, Fz, L0, EA, w)
        det = a * d - b * c
        dh, dFz = -(d * rx - b * rz) / det, -(-c * rx + a * rz) / det
        if not h + dh > 0:
            break
        xi_, zi_ = irvine_xz(h + dh, Fz + dFz, L0, EA, mu, g)
        nrx, nrz = xi_ - x, zi_ - z
        if max(abs(nrx), abs(nrz)) >= max(abs(rx), abs(rz)):
            break
        h, Fz, rx, rz = h + dh, Fz + dFz, nrx, nrz
    return h, Fz, 0


def cable_forces_one(x, z, L0, EA, mu, g, tol, max_iter, Fx0, Fz0, warm):
    """``sagedu.model.cable_forces`` for one cable: ``(Fx, Fz, status)``, status 1 when no
    bracket holds the root (the numpy path raises ConvergenceError there)."""
    w = mu * g
    scale = abs(x) + abs(z) + L0
    vertical = x == 0
    if warm:
        Fx, Fz = Fx0, Fz0
        if not Fx > 0:
            Fx = start_forces(x, z, L0, EA, w)[0]
    else:
        Fx, Fz = start_forces(x, z, L0, EA, w)
    if vertical:
        Fx = 1.0
    xi, zi = irvine_xz(Fx, Fz, L0, EA, mu, g)
    rx, rz = xi - x, zi - z
    nrm = max(abs(rx), abs(rz))
    done = vertical or nrm <= tol * scale
    failed = False
    for _ in range(max_iter):
        if done:
            break
        jx1, jx2, _a, jz1, jz2, _b = irvine_d1_full(Fx, Fz, L0, EA, w)
        det = jx1 * jz2 - jx2 * jz1
        dFx = -(jz2 * rx - jx2 * rz) / det
        dFz = -(-jz1 * rx + jx1 * rz) / det
        t = 0.9 * Fx / -dFx if Fx + dFx <= 0 else 1.0
        ok = False
        for _ls in range(40):
            nFx, nFz = Fx + t * dFx, Fz + t * dFz
            xi, zi = irvine_xz(nFx, nFz, L0, EA, mu, g)
            nrx, nrz = xi - x, zi - z
            nn = max(abs(nrx), abs(nrz))
            ok = nn < (1 - 1e-4 * t) * nrm or nn <= tol * scale
            if ok:
                break
            t = t / 2
        if not ok:
            if nrm <= 1e3 * tol * scale:
                done = True  # stalled at the rounding level of the endpoint: converged
                break
            failed = True
            break
        Fx, Fz, rx, rz, nrm = nFx, nFz, nrx, nrz, nn
        done = nrm <= tol * scale
    status = 0
    if (not done or failed) and not vertical:
        Fx, Fz, status = bracketed_forces(x, z, L0, EA, mu, g, tol)
    if vertical:
        Fx = 0.0
        Fz = Fz_at(0.0, z, L0, EA, mu, g, tol)
    return Fx, Fz, status


def cable_forces_array(x, z, L0, EA, mu, g, tol, max_iter, Fx0, Fz0, warm, Fx, Fz):
    """:func:`cable_forces_one` over 1-D arrays; returns the worst status."""
    worst = 0
    for i in range(x.shape[0]):
        a, b, st = cable_forces_one(x[i], z[i], L0[i], EA[i], mu[i], g[i], tol, max_iter,
                                    Fx0[i], Fz0[i], warm)
        Fx[i] = a
        Fz[i] = b
        worst = max(worst, st)
    return worst


# ------------------------------------------------------------------ systems
# consts: (n, 9) per cable: A (3), b (3), EA, mu, w; par: g, weight, suspended
# iflags: alpha_mode (0: from the state, 1: from the pose), pose_fixed, alpha_rows, unique


def rotation(roll, pitch, yaw):
    """``sagedu.model.rotation_matrix``: ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    cr, cp, cy = math.cos(roll), math.cos(pitch), math.cos(yaw)
    sr, sp, sy = math.sin(roll), math.sin(pitch), math.sin(yaw)
    R = np.empty((3, 3))
    R[0, 0] = cy * cp
    R[0, 1] = cy * sp * sr - sy * cr
    R[0, 2] = cy * sp * cr + sy * sr
    R[1, 0] = sy * cp
    R[1, 1] = sy * sp * sr + cy * cr
    R[1, 2] = sy * sp * cr - cy * sr
    R[2, 0] = -sp
    R[2, 1] = cp * sr
    R[2, 2] = cp * cr
    return R


def geometry(q, consts, dr):
    """``d = A_i B_i`` into ``dr[:, :3]`` and ``r = C B_i`` into ``dr[:, 3:]``."""
    R = rotation(q[3], q[4], q[5])
    for i in range(consts.shape[0]):
        for k in range(3):
            rk = consts[i, 3] * R[k, 0] + consts[i, 4] * R[k, 1] + consts[i, 5] * R[k, 2]
            dr[i, 3 + k] = rk
            dr[i, k] = q[k] + rk - consts[i, k]


def state(u, s0, upos, n):
    s = s0.copy()
    for k in range(u.shape[0]):
        s[upos[k]] = u[k]
    return s


def pairwise_sum(a):
    """numpy's summation order for fewer than 128 terms (8 partial sums from 8 terms on)."""
    m = a.shape[0]
    if m < 8:
        res = 0.0
        for i in range(m):
            res += a[i]
        return res
    r = np.empty(8)
    for j in range(8):
        r[j] = a[j]
    i = 8
    while i < m - (m % 8):
        for j in range(8):
            r[j] += a[i + j]
        i += 8
    res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < m:
        res += a[i]
        i += 1
    return res


def prepare(u, s0, upos, consts, par, iflags, dr0):
    """Full state and geometry at ``u``; status 1 if an attachment is not below its anchor."""
    n = consts.shape[0]
    s = state(u, s0, upos, n)
    if iflags[1]:
        dr = dr0
    else:
        dr = np.empty((n, 6))
        geometry(s[:6], consts, dr)
    if iflags[0] == 1 and not iflags[1]:
        for i in range(n):
            s[6 + 3 * n + i] = math.atan2(dr[i, 1], dr[i, 0])
    status = 0
    if par[2] != 0:
        for i in range(n):
            if not dr[i, 2] < 0:
                status = 1
    return s, dr, status


def wrench_column(terms, i, Fx, Fz, ca, sa, dr_i):
    """Column ``i`` of the wrench sum: the force of cable ``i`` on the platform,
    ``(Fx cos(alpha), Fx sin(alpha), Fz)``, and its moment ``r x f`` about C (``r = dr_i[3:]``)."""
    f0, f1, f2 = Fx * ca, Fx * sa, Fz
    r0, r1, r2 = dr_i[3], dr_i[4], dr_i[5]
    terms[0, i] = f0
    terms[1, i] = f1
    terms[2, i] = f2
    terms[3, i] = r1 * f2 - r2 * f1
    terms[4, i] = r2 * f0 - r0 * f2
    terms[5, i] = r0 * f1 - r1 * f0


def residual_into(s, dr, consts, par, iflags, F):
    """:func:`sagedu.model.residual` at the full state ``s``."""
    n = consts.shape[0]
    g = par[0]
    ca = np.empty(n)
    sa = np.empty(n)
    for i in range(n):
        alpha = s[6 + 3 * n + i]
        ca[i] = math.cos(alpha)
        sa[i] = math.sin(alpha)
        L0, Fx, Fz = s[6 + i], s[6 + n + i], s[6 + 2 * n + i]
        x, z = irvine_xz(Fx, Fz, L0, consts[i, 6], consts[i, 7], g)
        F[2 * i] = x - (dr[i, 0] * ca[i] + dr[i, 1] * sa[i])
        F[2 * i + 1] = z - dr[i, 2]
    base = 2 * n
    if iflags[2]:
        for i in range(n):
            F[base + i] = -dr[i, 0] * sa[i] + dr[i, 1] * ca[i]
        base += n
    terms = np.empty((6, n))
    for i in range(n):
        wrench_column(terms, i, s[6 + n + i], s[6 + 2 * n + i], ca[i], sa[i], dr[i])
    for k in range(6):
        F[base + k] = pairwise_sum(terms[k])
    F[base + 2] = F[base + 2] + par[1]


def jacobian_into(s, consts, iflags, npat, src, target, J):
    """:func:`sagedu.model.jacobian` (pose columns) at the full state ``s``; status 2 at
    ``Fx = 0`` (the Irvine singularity)."""
    n = consts.shape[0]
    for i in range(n):
        if s[6 + n + i] == 0:
            return 2
    V = np.empty((npat, n))
    qs = np.empty((6, n))
    for j in range(6):
        for i in range(n):
            qs[j, i] = s[j]
    cable_values(s[6:6 + n], s[6 + n:6 + 2 * n], s[6 + 2 * n:6 + 3 * n], s[6 + 3 * n:6 + 4 * n],
                 qs[0], qs[1], qs[2], qs[3], qs[4], qs[5],
                 consts[:, 0], consts[:, 1], consts[:, 2], consts[:, 3], consts[:, 4],
                 consts[:, 5], consts[:, 6], consts[:, 8], V)
    flat = J.reshape(-1)
    flat[:] = 0.0
    Vf = V.reshape(-1)
    if iflags[3]:
        for k in range(src.shape[0]):
            flat[target[k]] = Vf[src[k]]
    else:
        for k in range(src.shape[0]):
            flat[target[k]] += Vf[src[k]]
    return 0


def attachment_heights(u, s0, upos, consts, par, iflags, dr0, dz):
    """``z(B_i) - z(A_i)`` at ``u`` into ``dz`` (what the domain check of :func:`prepare`
    tests), for the error message of :func:`sagedu.model.check_pose_below_anchors`."""
    _, dr, _ = prepare(u, s0, upos, consts, par, iflags, dr0)
    for i in range(consts.shape[0]):
        dz[i] = dr[i, 2]


def evaluate(u, s0, upos, consts, par, iflags, dr0, npat, src, target, F, J, want_J):
    """Residual (and Jacobian) at ``u``: status 0, 1 (domain) or 2 (Irvine singularity)."""
    s, dr, status = prepare(u, s0, upos, consts, par, iflags, dr0)
    if status:
        return status
    residual_into(s, dr, consts, par, iflags, F)
    if want_J:
        return jacobian_into(s, consts, iflags, npat, src, target, J)
    return 0


# ------------------------------------------------------------------ linear algebra
def lu_factor(A, LU, piv):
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


def lu_solve(LU, piv, b, x):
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


def scaled_max(v, scale):
    m = 0.0
    for i in range(v.shape[0]):
        a = abs(v[i]) / scale[i]
        if a > m or a != a:
            m = a
    return m


def unknown_scale(u, s0, upos, n):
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


def newton_solve(u0, s0, upos, consts, par, iflags, dr0, npat, src, target, eq_scale, pos,
                 tol, max_iter, mode, theta, max_step, out):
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
def reduced_static(L, xr, zc, consts, par, ca, sa, dr0, Fg, Fzg, warm, Fx, Fz, Es):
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


def reduced_ik_one(L0, free, xr, zc, consts, par, ca, sa, dr0, colx, colz, max_iter, tol,
                   Fx, Fz):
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


def reduced_ik_batch(L0s, free, xr, zc, consts, par, ca, sa, dr0, colx, colz, max_iter, tol,
                     Fx, Fz, ok):
    """:func:`reduced_ik_one` for every row of ``L0s`` (lengths overwritten in place)."""
    for k in range(L0s.shape[0]):
        ok[k] = reduced_ik_one(L0s[k], free, xr, zc, consts, par, ca, sa, dr0, colx, colz,
                               max_iter, tol, Fx[k], Fz[k])


# ------------------------------------------------------------------ reduced FK
def fk_point(q, s, consts, par, iflags, dr, F):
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


def reduced_fk_one(q0, s0, consts, par, iflags, npat, src, target, max_iter, tol, move_p,
                   move_a, s_out):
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
def deflated_steps(u0, known, power, shift, max_iter, s0, upos, consts, par, iflags, dr0,
                   npat, src, target, pos, out):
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
def homotopy_fk(u0, L_from, L_to, s0, upos, consts, par, iflags, dr0, npat, src, target,
                eq_scale, pos, max_steps, out):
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
def lu_det(LU, piv):
    """The determinant from the factors of :func:`lu_factor`."""
    d = 1.0
    for k in range(LU.shape[0]):
        d *= LU[k, k]
        if piv[k] != k:
            d = -d
    return d


def arclength_step(y, t_vec, h, h_min, s, s0, upos, consts, par, iflags, dr0, npat, src,
                   target, eq_scale, pos, drows, dcols, ifx, ifz, cx, cz, z_out, t_out, Jsq, W,
                   diag):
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
