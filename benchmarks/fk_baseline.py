"""An independent FK multistart in plain numpy, to check what sagedu's search finds.

Nothing here comes from sagedu but the robot's data (anchors, attachments, cable, mass): the
catenary (Irvine's elastic catenary, paper eq. 2, written again from the formula), its partial
derivatives, the static equations, the Jacobian and the Newton are all written here, so that a
solution this finds and sagedu misses (or the reverse) says something about sagedu's search.

The system has 22 unknowns for COGIRO (6 + 2 n): the position ``c`` of the centre of mass, the
rotation ``R`` (platform to world), and per cable the force ``(Fx_i, Fz_i)`` that the platform
applies on the cable at ``B_i`` in the cable's vertical plane; the plane is the one through the
anchor ``A_i`` and ``B_i`` (its angle is not an unknown). Equations: per cable, the Irvine
endpoint equals the horizontal distance ``h_i`` and the height difference ``v_i`` of ``B_i``
from ``A_i``; then the six static equations ``sum_i f_i + (0, 0, m g) = 0`` and ``sum_i r_i x
f_i = 0`` with ``f_i = Fx_i u_i + Fz_i e_z``, ``u_i`` the horizontal unit vector from ``A_i``
towards ``B_i`` and ``r_i = R (b_i - c)``.

The rotation is updated multiplicatively, ``R <- exp([w]) R`` with ``w`` the Newton increment
(a rotation vector in the world frame): the parameterisation is regular at every rotation, a
flipped platform as well as ``R = I``.

Each start: ``c`` uniform in the box below the anchors (horizontal extent of the anchors, from
the lowest anchor down by the longest cable plus the platform size), ``R`` uniform over SO(3)
(a normalised Gaussian quaternion), each cable's force the exact catenary of its target length
between ``A_i`` and ``B_i`` at that pose (a 2 x 2 Newton per cable); then damped Newton on the
22 equations, all starts at once (batched numpy), with Armijo backtracking on the 2-norm of the
scaled residual (rows in m and in units of the platform weight) and steps cut to keep every
``Fx > 0``. A start converges when the scaled residual is below ``1e-10``; distinct solutions are
those whose positions, rotation matrices and scaled forces differ by more than ``1e-6``.

Usage::

    python benchmarks/fk_baseline.py [--starts 6000] [--seed 0] [--lengths min-norm|preset]

prints every solution found with its hits, then checks each with sagedu's certificate
(the only place sagedu is called).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import numpy as np

__all__ = ["Baseline", "LENGTHS", "catenary", "exact_catenary", "multistart", "to_sagedu"]


# ------------------------------------------------------------------ the catenary


def _asinh_diff(a, b):
    """``asinh(a) - asinh(b)`` without cancellation when ``a`` and ``b`` have the same sign."""
    same = a * b > 0
    den = np.where(same, a * np.sqrt(1 + b * b) + b * np.sqrt(1 + a * a), 1.0)
    safe = np.arcsinh(np.where(same, (a - b) * (a + b) / den, 0.0))
    return np.where(same, safe, np.arcsinh(a) - np.arcsinh(b))


def catenary(Fx, Fz, L0, EA, w):
    """Irvine's endpoint ``(x, z)`` and its partials in ``(Fx, Fz)``, elementwise.

    ``x = Fx L0/EA + (Fx/w)(asinh(Fz/Fx) - asinh((Fz - w L0)/Fx))``,
    ``z = Fz L0/EA - w L0^2/(2 EA) + (r1 - r2)/w`` with ``r1 = |(Fx, Fz)|``,
    ``r2 = |(Fx, Fz - w L0)|``; the square-root difference is written
    ``r1 - r2 = w L0 (2 Fz - w L0) / (r1 + r2)`` so that nothing cancels.

    Returns
    -------
    x, z, x_Fx, x_Fz, z_Fz : arrays (``z_Fx = x_Fz``)
    """
    wL = w * L0
    Fz2 = Fz - wL
    r1, r2 = np.hypot(Fx, Fz), np.hypot(Fx, Fz2)
    D = _asinh_diff(Fz / Fx, Fz2 / Fx)
    x = Fx * L0 / EA + Fx / w * D
    z = Fz * L0 / EA - w * L0 * L0 / (2 * EA) + L0 * (2 * Fz - wL) / (r1 + r2)
    inv_diff = wL * (wL - 2 * Fz) / (r1 * r2 * (r1 + r2))  # 1/r1 - 1/r2
    g = Fz * inv_diff + wL / r2  # Fz/r1 - (Fz - w L0)/r2
    x_Fx = L0 / EA + D / w - g / w
    x_Fz = Fx / w * inv_diff
    z_Fz = L0 / EA + g / w
    return x, z, x_Fx, x_Fz, z_Fz


def exact_catenary(h, v, L0, EA, w, max_iter: int = 100):
    """The forces ``(Fx, Fz)``, ``Fx > 0``, of the cable of rest length ``L0`` whose endpoint
    is at horizontal distance ``h`` and height ``v`` from its anchor; elementwise.

    Damped 2 x 2 Newton from the classical inextensible guess (sag parameter ``lambda``) or,
    for a cable shorter than its chord, from the straight stretched cable.

    Returns
    -------
    Fx, Fz : arrays
    ok : bool array
        Converged (relative endpoint error below 1e-13).
    """
    h, v, L0 = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (h, v, L0)))
    chord = np.hypot(h, v)
    slack = L0 > chord
    lam = np.sqrt(3 * np.maximum((L0 * L0 - v * v) / np.maximum(h * h, 1e-300) - 1, 0.0))
    lam = np.where(slack & (lam > 0.2), lam, 0.2)
    Fx = np.maximum(w * h / (2 * lam), EA * np.maximum(chord / L0 - 1, 0.0) * h / chord)
    Fx = np.maximum(Fx, 1e-6 * w * L0)
    Fz = Fx * v / np.maximum(h, 1e-300) + w * L0 / 2
    scale = np.maximum(chord, 1.0)

    def err(Fx, Fz):
        x, z, *_ = catenary(Fx, Fz, L0, EA, w)
        return np.hypot(x - h, z - v) / scale

    e = err(Fx, Fz)
    for _ in range(max_iter):
        todo = e > 1e-13
        if not todo.any():
            break
        x, z, a, b, d = catenary(Fx, Fz, L0, EA, w)
        det = a * d - b * b
        dFx = -((x - h) * d - (z - v) * b) / det
        dFz = -(a * (z - v) - b * (x - h)) / det
        t = np.ones_like(Fx)
        cut = dFx < 0
        t[cut] = np.minimum(1.0, 0.5 * Fx[cut] / -dFx[cut])
        t = np.where(todo & np.isfinite(dFx) & np.isfinite(dFz), t, 0.0)
        for _ in range(40):
            e_t = err(Fx + t * dFx, Fz + t * dFz)
            bad = ~(e_t < e) & (t > 0)
            if not bad.any():
                break
            t = np.where(bad, t / 2, t)
        t = np.where(e_t < e, t, 0.0)
        Fx, Fz = Fx + t * dFx, Fz + t * dFz
        e = np.where(t > 0, e_t, e)
        if not (t[todo] > 0).any():
            break
    return Fx, Fz, e <= 1e-13


# ------------------------------------------------------------------ the FK system


def _skew(v):
    """``[v]x`` for an array of vectors ``(..., 3)``."""
    z = np.zeros(v.shape[:-1])
    return np.stack([np.stack([z, -v[..., 2], v[..., 1]], -1),
                     np.stack([v[..., 2], z, -v[..., 0]], -1),
                     np.stack([-v[..., 1], v[..., 0], z], -1)], -2)


def _exp_so3(w):
    """Rodrigues: ``exp([w]x)`` for ``(..., 3)`` rotation vectors."""
    th = np.linalg.norm(w, axis=-1)[..., None, None]
    K = _skew(w)
    small = th < 1e-8
    s = np.where(small, 1.0 - th ** 2 / 6, np.sin(th) / np.where(small, 1.0, th))
    c = np.where(small, 0.5 - th ** 2 / 24, (1 - np.cos(th)) / np.where(small, 1.0, th) ** 2)
    return np.eye(3) + s * K + c * (K @ K)


@dataclass
class Baseline:
    """The FK system of one robot at lengths ``L0`` (module docstring), batched over poses."""

    A: np.ndarray  # (n, 3) anchors
    b: np.ndarray  # (n, 3) attachments relative to the centre of mass, platform frame
    L0: np.ndarray  # (n,)
    EA: np.ndarray  # (n,)
    w: np.ndarray  # (n,) mu g
    W: float  # platform weight m g

    @classmethod
    def of(cls, robot, L0) -> Baseline:
        """From a sagedu Robot's data (its numbers only)."""
        n = robot.n
        A = np.asarray(robot.A, dtype=float)
        b = np.asarray(robot.B, dtype=float) - np.asarray(robot.center_of_mass, dtype=float)
        EA = np.broadcast_to(np.asarray(robot.EA, dtype=float), (n,)).copy()
        w = np.broadcast_to(np.asarray(robot.mu, dtype=float) * float(robot.g), (n,)).copy()
        return cls(A, b, np.asarray(L0, dtype=float), EA, w, float(robot.mass) * float(robot.g))

    @property
    def n(self) -> int:
        return len(self.L0)

    def geometry(self, c, R):
        """``r_i = R b_i``, ``d_i = c + r_i - A_i``, ``h_i``, ``u_i`` for poses ``(N, 3)``,
        ``(N, 3, 3)``."""
        r = np.einsum("nij,kj->nki", R, self.b)
        d = c[:, None, :] + r - self.A
        h = np.hypot(d[..., 0], d[..., 1])
        u = np.zeros_like(d)
        u[..., 0], u[..., 1] = d[..., 0] / h, d[..., 1] / h
        return r, d, h, u

    def residual(self, c, R, Fx, Fz, jacobian: bool = False):
        """Scaled residual ``(N, 2n + 6)`` (rows: x equations, z equations in m; statics in
        units of ``m g``) and, if asked, its Jacobian in ``(c, w, Fx, Fz)``."""
        n, W = self.n, self.W
        r, d, h, u = self.geometry(c, R)
        x, z, x_Fx, x_Fz, z_Fz = catenary(Fx, Fz, self.L0, self.EA, self.w)
        f = Fx[..., None] * u
        f[..., 2] = Fz
        F = np.concatenate([x - h, z - d[..., 2], f.sum(1) / W, np.cross(r, f).sum(1) / W],
                           axis=1)
        F[:, 2 * n + 2] += 1.0
        if not jacobian:
            return F
        N = len(c)
        J = np.zeros((N, 2 * n + 6, 2 * n + 6))
        rx = _skew(r)  # (N, n, 3, 3)
        ez = np.array([0.0, 0.0, 1.0])
        # d(d_i) = dc - [r_i]x dw
        J[:, :n, 0:3] = -u
        J[:, :n, 3:6] = np.einsum("nki,nkij->nkj", u, rx)
        J[:, n:2 * n, 0:3] = -ez
        J[:, n:2 * n, 3:6] = rx[..., 2, :]
        idx = np.arange(n)
        J[:, idx, 6 + idx] = x_Fx
        J[:, idx, 6 + n + idx] = x_Fz
        J[:, n + idx, 6 + idx] = x_Fz
        J[:, n + idx, 6 + n + idx] = z_Fz
        # d(u_i) = P_i d(d_i), P_i = (diag(1, 1, 0) - u u^T) / h
        P = (np.diag([1.0, 1.0, 0.0]) - u[..., :, None] * u[..., None, :]) / h[..., None, None]
        FP = Fx[..., None, None] * P
        s = 2 * n
        J[:, s:s + 3, 0:3] = FP.sum(1) / W
        J[:, s:s + 3, 3:6] = -(FP @ rx).sum(1) / W
        J[:, s:s + 3, 6:6 + n] = u.transpose(0, 2, 1) / W
        J[:, s + 2, 6 + n:] = 1.0 / W
        rFP = rx @ FP
        fx = _skew(f)
        J[:, s + 3:, 0:3] = rFP.sum(1) / W
        J[:, s + 3:, 3:6] = (fx @ rx - rFP @ rx).sum(1) / W
        J[:, s + 3:, 6:6 + n] = np.einsum("nkij,nkj->nik", rx, u) / W
        J[:, s + 3:, 6 + n:] = rx[..., :, 2].transpose(0, 2, 1) / W
        return F, J

    def starts(self, rng: np.random.Generator, N: int):
        """``N`` random poses (module docstring) and the exact catenaries there."""
        size = float(np.max(np.linalg.norm(self.b, axis=1)))
        lo = np.r_[self.A[:, :2].min(0), self.A[:, 2].min() - self.L0.max() - size]
        hi = np.r_[self.A[:, :2].max(0), self.A[:, 2].min()]
        c = rng.uniform(lo, hi, (N, 3))
        q = rng.standard_normal((N, 4))  # uniform on the 3-sphere: R uniform on SO(3)
        v = np.linalg.norm(q[:, 1:], axis=1, keepdims=True)
        R = _exp_so3(2 * np.arctan2(v, q[:, :1]) * q[:, 1:] / v)
        _, d, h, _ = self.geometry(c, R)
        Fx, Fz, ok = exact_catenary(h, d[..., 2], self.L0, self.EA, self.w)
        return c, R, Fx, Fz, ok.all(axis=1)

    def newton(self, c, R, Fx, Fz, max_iter: int = 100, tol: float = 1e-10):
        """Damped Newton from every start at once; returns the end points and a converged
        mask (scaled residual max-norm below ``tol``, then two more full steps)."""
        n = self.n
        c, R, Fx, Fz = c.copy(), R.copy(), Fx.copy(), Fz.copy()
        F = self.residual(c, R, Fx, Fz)
        phi = np.einsum("ij,ij->i", F, F)
        active = np.isfinite(phi)
        done = np.zeros(len(c), bool)
        polish = np.zeros(len(c), int)
        for _ in range(max_iter):
            idx = np.flatnonzero(active)
            if not len(idx):
                break
            Fa, J = self.residual(c[idx], R[idx], Fx[idx], Fz[idx], jacobian=True)
            try:
                dx = np.linalg.solve(J, -Fa[..., None])[..., 0]
            except np.linalg.LinAlgError:
                dx = np.stack([np.linalg.lstsq(j, -f, rcond=None)[0]
                               for j, f in zip(J, Fa, strict=True)])
            ok = np.isfinite(dx).all(1)
            dFx = dx[:, 6:6 + n]
            t = np.ones(len(idx))
            with np.errstate(divide="ignore", invalid="ignore"):
                lim = np.where(dFx < 0, 0.9 * Fx[idx] / -dFx, np.inf).min(1)
            t = np.minimum(t, lim)
            t[~ok] = 0.0
            dx[~ok] = 0.0
            accepted = np.zeros(len(idx), bool)
            phi0 = phi[idx]
            for _ in range(40):
                trial = ~accepted & (t > 1e-10)
                if not trial.any():
                    break
                k = np.flatnonzero(trial)
                st = t[k, None] * dx[k]
                ct = c[idx[k]] + st[:, :3]
                Rt = _exp_so3(st[:, 3:6]) @ R[idx[k]]
                Fxt, Fzt = Fx[idx[k]] + st[:, 6:6 + n], Fz[idx[k]] + st[:, 6 + n:]
                with np.errstate(all="ignore"):
                    Ft = self.residual(ct, Rt, Fxt, Fzt)
                pt = np.einsum("ij,ij->i", Ft, Ft)
                good = np.isfinite(pt) & (pt <= (1 - 2e-4 * t[k]) * phi0[k])
                # at rounding level a full step that does not increase much is fine
                good |= np.isfinite(pt) & (phi0[k] < 1e-24) & (pt <= 4 * phi0[k])
                g = k[good]
                accepted[g] = True
                c[idx[g]], R[idx[g]] = ct[good], Rt[good]
                Fx[idx[g]], Fz[idx[g]] = Fxt[good], Fzt[good]
                phi[idx[g]] = pt[good]
                t[k[~good]] /= 2
            res = np.sqrt(phi[idx])
            small = np.array([np.max(np.abs(f)) for f in self.residual(
                c[idx], R[idx], Fx[idx], Fz[idx])]) < tol
            polish[idx[small]] += 1
            fin = small & (polish[idx] >= 3)
            done[idx[fin]] = True
            stop = fin | ~accepted | ~np.isfinite(res) | (np.abs(c[idx]).max(1) > 1e3)
            active[idx[stop]] = False
        F = self.residual(c, R, Fx, Fz)
        conv = done & (np.abs(F).max(1) < tol) & (Fx > 0).all(1)
        return c, R, Fx, Fz, conv


def multistart(robot, L0, starts: int, seed: int = 0, batch: int = 2000):
    """Every distinct solution reached from ``starts`` random starts (module docstring).

    Returns
    -------
    sols : list of dict
        ``c``, ``R``, ``Fx``, ``Fz``, ``hits``, ``first`` (start index).
    info : dict
        ``starts``, ``converged``, ``bad_start`` (a catenary failed), ``seconds``.
    """
    sys = Baseline.of(robot, L0)
    rng = np.random.default_rng(seed)
    sols: list[dict] = []
    t0 = time.perf_counter()
    info = {"starts": starts, "converged": 0, "bad_start": 0}
    for k0 in range(0, starts, batch):
        N = min(batch, starts - k0)
        c, R, Fx, Fz, ok = sys.starts(rng, N)
        info["bad_start"] += int((~ok).sum())
        c, R, Fx, Fz, conv = sys.newton(c[ok], R[ok], Fx[ok], Fz[ok])
        first = np.flatnonzero(ok)[conv] + k0
        info["converged"] += int(conv.sum())
        for j, s in zip(np.flatnonzero(conv), first, strict=True):
            scale = np.maximum(np.maximum(np.abs(Fx[j]), np.abs(Fz[j])), 1.0)
            for known in sols:
                if (np.abs(known["c"] - c[j]).max() < 1e-6
                        and np.abs(known["R"] - R[j]).max() < 1e-6
                        and (np.abs(known["Fx"] - Fx[j]) / scale).max() < 1e-6
                        and (np.abs(known["Fz"] - Fz[j]) / scale).max() < 1e-6):
                    known["hits"] += 1
                    break
            else:
                sols.append({"c": c[j], "R": R[j], "Fx": Fx[j], "Fz": Fz[j], "hits": 1,
                             "first": int(s)})
    info["seconds"] = time.perf_counter() - t0
    return sols, info


def to_sagedu(robot, L0, sol):
    """The FK system of sagedu at ``L0`` and the unknown vector of a baseline solution
    (roll-pitch-yaw of ``R``, cable angles of the planes through ``A_i`` and ``B_i``)."""
    from sagedu.model import angles_from_rotation
    from sagedu.systems import fk_system

    system = fk_system(robot, L0)
    sys = Baseline.of(robot, L0)
    _, d, _, _ = sys.geometry(sol["c"][None], sol["R"][None])
    q = np.r_[sol["c"], angles_from_rotation(sol["R"])]
    return system, system.pack(q=q, Fx=sol["Fx"], Fz=sol["Fz"],
                               alpha=np.arctan2(d[0, :, 1], d[0, :, 0]))


def main() -> None:
    from sagedu.model import robots
    from sagedu.solvers import certify, newton

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=6000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--lengths", choices=("min-norm", "preset"), default="min-norm")
    args = ap.parse_args()
    L0 = LENGTHS[args.lengths]
    rob = robots.cogiro()
    sols, info = multistart(rob, L0, args.starts, args.seed)
    print(f"{len(sols)} solutions from {info['starts']} starts ({info['converged']} converged, "
          f"{info['bad_start']} starts without a catenary) in {info['seconds']:.1f} s")
    certs = []
    for k, s in enumerate(sorted(sols, key=lambda s: -s["hits"])):
        system, u = to_sagedu(rob, L0, s)
        res = newton(system, u)
        cert = certify(system, res.u) if res.converged else None
        ok = cert is not None and cert.certified
        distinct = ok and all(cert.distinct_from(o) for o in certs)
        if ok:
            certs.append(cert)
        tilt = np.degrees(np.arccos(np.clip(s["R"][2, 2], -1, 1)))
        print(f"{k:2d} hits {s['hits']:5d} first {s['first']:5d} c {np.round(s['c'], 4)} "
              f"tilt {tilt:6.1f} deg max Fx {s['Fx'].max():9.1f} certified {ok} "
              f"distinct {distinct}")


#: COGIRO's two length sets of the FK-search issue (IK at (1, 0, 2), R = I): the preset's
#: tension distribution and the minimum-norm one
LENGTHS = {
    "preset": np.array([10.48902418, 9.83911826, 10.13475752, 9.68858419, 7.93285224,
                        8.41498472, 8.63657421, 8.66636277]),
    "min-norm": np.array([10.48139253, 9.83962541, 10.13636335, 9.68697818, 7.93266064,
                          8.4152374, 8.63641846, 8.96092533]),
}


if __name__ == "__main__":
    main()
