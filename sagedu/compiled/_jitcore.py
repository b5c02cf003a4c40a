"""The loops of the float64 compiled path, as plain Python that numba compiles.

Its functions are not run as they are: :mod:`sagedu.compiled` copies the source into a
generated module, after the scalar loops it shares with the numpy path (the root finder and
the exact ``w L0`` of :mod:`sagedu.model`) and the kernels that :mod:`sagedu.model` prints
from the SymPy derivation, and compiles every function with ``numba.njit``. The two names
below that raise are placeholders for those generated kernels (``irvine_d1_full``: the
partials of eq. 2; ``cable_values``: the per-cable derivative rows of one system's layout).
Nothing here differentiates anything: every derivative comes from the generated kernels.

Each loop is the scalar (one element at a time) form of the numpy code it replaces, in the
same order of operations, so that the compiled and the numpy paths agree to rounding:

* :func:`irvine_xz` -- :func:`sagedu.model._irvine` (eq. 2, cancellation-free);
* :func:`cable_forces_one` -- :func:`sagedu.model.cable_forces` for one cable, with its
  bracketed fallback;
* :func:`evaluate` -- :meth:`sagedu.systems.System.residual` and ``jacobian``.

The solvers built on these (Newton, the reduced IK and FK, the pseudo-arclength step) are the
next room, :mod:`sagedu.compiled`'s ``_jitsolve``.
"""

# ruff: noqa: N806  (the paper's symbols: L0, Fx, Fz, J ...)

import math

import numpy as np

# the scalar loops shared with the numpy path (not copied into the generated module: it holds
# their source already, see sagedu.compiled._jit)
from sagedu.model._scalar import monotone_root, weight_terms


def irvine_d1_full(Fx: float, Fz: float, L0: float, EA: float, w: float
                   ) -> tuple[float, float, float, float, float, float]:  # pragma: no cover
    raise NotImplementedError  # replaced by generated code


def cable_values(L0: np.ndarray, Fx: np.ndarray, Fz: np.ndarray, alpha: np.ndarray,
                 q0: np.ndarray, q1: np.ndarray, q2: np.ndarray, q3: np.ndarray, q4: np.ndarray,
                 q5: np.ndarray, Ax: np.ndarray, Ay: np.ndarray, Az: np.ndarray, bx: np.ndarray,
                 by: np.ndarray, bz: np.ndarray, EA: np.ndarray, w: np.ndarray, V: np.ndarray
                 ) -> None:  # pragma: no cover
    raise NotImplementedError  # replaced by generated code


# ------------------------------------------------------------------ eq. 2, one cable
def irvine_xz(Fx: float, Fz: float, L0: float, EA: float, mu: float, g: float
              ) -> tuple[float, float]:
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
def start_forces(x: float, z: float, L0: float, EA: float, w: float) -> tuple[float, float]:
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


def _z_value(Fz: float, h: float, z: float, L0: float, EA: float, mu: float, g: float) -> float:
    return irvine_xz(h, Fz, L0, EA, mu, g)[1] - z


def _x_value(xi: float, x: float, z: float, L0: float, EA: float, mu: float, g: float, tol: float
             ) -> float:
    h = math.exp(xi)
    return irvine_xz(h, Fz_at(h, z, L0, EA, mu, g, tol), L0, EA, mu, g)[0] - x


def Fz_at(h: float, z: float, L0: float, EA: float, mu: float, g: float, tol: float) -> float:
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


def bracketed_forces(x: float, z: float, L0: float, EA: float, mu: float, g: float, tol: float
                     ) -> tuple[float, float, int]:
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


def cable_forces_one(x: float, z: float, L0: float, EA: float, mu: float, g: float, tol: float,
                     max_iter: int, Fx0: float, Fz0: float, warm: bool) -> tuple[float, float, int]:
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


def cable_forces_array(x: np.ndarray, z: np.ndarray, L0: np.ndarray, EA: np.ndarray, mu: np.ndarray,
                       g: np.ndarray, tol: float, max_iter: int, Fx0: np.ndarray, Fz0: np.ndarray,
                       warm: bool, Fx: np.ndarray, Fz: np.ndarray) -> int:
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


def rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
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


def geometry(q: np.ndarray, consts: np.ndarray, dr: np.ndarray) -> None:
    """``d = A_i B_i`` into ``dr[:, :3]`` and ``r = C B_i`` into ``dr[:, 3:]``."""
    R = rotation(q[3], q[4], q[5])
    for i in range(consts.shape[0]):
        for k in range(3):
            rk = consts[i, 3] * R[k, 0] + consts[i, 4] * R[k, 1] + consts[i, 5] * R[k, 2]
            dr[i, 3 + k] = rk
            dr[i, k] = q[k] + rk - consts[i, k]


def state(u: np.ndarray, s0: np.ndarray, upos: np.ndarray, n: int) -> np.ndarray:
    s = s0.copy()
    for k in range(u.shape[0]):
        s[upos[k]] = u[k]
    return s


def pairwise_sum(a: np.ndarray) -> float:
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


def prepare(u: np.ndarray, s0: np.ndarray, upos: np.ndarray, consts: np.ndarray, par: np.ndarray,
            iflags: np.ndarray, dr0: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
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


def wrench_column(terms: np.ndarray, i: int, Fx: float, Fz: float, ca: float, sa: float,
                  dr_i: np.ndarray) -> None:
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


def residual_into(s: np.ndarray, dr: np.ndarray, consts: np.ndarray, par: np.ndarray,
                  iflags: np.ndarray, F: np.ndarray) -> None:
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


def jacobian_into(s: np.ndarray, consts: np.ndarray, iflags: np.ndarray, npat: int, src: np.ndarray,
                  target: np.ndarray, J: np.ndarray) -> int:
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


def attachment_heights(u: np.ndarray, s0: np.ndarray, upos: np.ndarray, consts: np.ndarray,
                       par: np.ndarray, iflags: np.ndarray, dr0: np.ndarray, dz: np.ndarray
                       ) -> None:
    """``z(B_i) - z(A_i)`` at ``u`` into ``dz`` (what the domain check of :func:`prepare`
    tests), for the error message of :func:`sagedu.model.check_pose_below_anchors`."""
    _, dr, _ = prepare(u, s0, upos, consts, par, iflags, dr0)
    for i in range(consts.shape[0]):
        dz[i] = dr[i, 2]


def evaluate(u: np.ndarray, s0: np.ndarray, upos: np.ndarray, consts: np.ndarray, par: np.ndarray,
             iflags: np.ndarray, dr0: np.ndarray, npat: int, src: np.ndarray, target: np.ndarray,
             F: np.ndarray, J: np.ndarray, want_J: bool) -> int:
    """Residual (and Jacobian) at ``u``: status 0, 1 (domain) or 2 (Irvine singularity)."""
    s, dr, status = prepare(u, s0, upos, consts, par, iflags, dr0)
    if status:
        return status
    residual_into(s, dr, consts, par, iflags, F)
    if want_J:
        return jacobian_into(s, consts, iflags, npat, src, target, J)
    return 0
