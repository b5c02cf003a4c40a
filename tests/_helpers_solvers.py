"""Shared, cached inputs of the solver tests (Newton, certificates, searches, continuation,
singularities).

The expensive MARIONET-CRANE computations (the seeded IK search, the arclength branches) are
cached with ``functools.cache`` so that every test module of one pytest run shares them. Only
the inputs come from sagedu here; the checks live in the test modules. The helpers that the
checks rely on (an mpmath Newton, the scaled residual, the random robots) are written without
sagedu's solvers: they call only ``System.residual`` / ``System.jacobian``.
"""

from __future__ import annotations

import functools
import math

import mpmath
import numpy as np

import sagedu
from sagedu.numbers._backend import MPMATH

#: The pose of paper section III.A.2 (R = I), as the paper writes it and in float64.
MARIONET_POSE_TEXT = ("1.196", "11.83", "2")
MARIONET_POSE = (1.196, 11.83, 2.0)
#: Fold location of the preset data (the issue's value; the paper prints 1.1989510436242703461).
MARIONET_FOLD = mpmath.mpf("1.19895104362426953")


def marionet():
    return sagedu.model.robots.marionet_crane()


@functools.cache
def marionet_ik(max_length: float | None = None, seed: int = 0):
    """``ik_solutions`` at the paper's pose as written, ``patience = 30`` (several seconds:
    cached)."""
    return sagedu.ik_solutions(marionet(), sagedu.Pose(list(MARIONET_POSE_TEXT)),
                               max_length=max_length, seed=seed, patience=30)


def marionet_solution(k: int = 0):
    """``(system, u)`` of IK solution k of the default (25 m) search, seed 0."""
    sols = marionet_ik()
    return sols[k].system, np.array(sols[k].u, dtype=float)


@functools.cache
def marionet_arclength(k: int = 0):
    """Pseudo-arclength branch in x from IK solution k, through one fold."""
    system, u = marionet_solution(k)
    return sagedu.follow_arclength(system, u, "x", max_folds=1)


def scaled_residual(system, u) -> float:
    """``max_i |F_i(u)| / equation_scale_i`` at the precision of ``u`` (as an mpf if u is)."""
    F = system.residual(u)
    sc = system.equation_scale
    return max(abs(f) / float(s) for f, s in zip(F, sc, strict=True))


def mp_newton(system, u, dps: int, iterations: int = 12):
    """Plain (undamped) Newton at ``dps`` digits with ``mpmath.lu_solve``.

    Independent of :mod:`sagedu.newton`: a fixed number of full steps from a point already
    close to the root (quadratic convergence doubles the digits per step, so 12 steps from
    16 digits reach far more than 80). Returns an object array of mpf.
    """
    with mpmath.workdps(dps):
        w = MPMATH.asarray(np.asarray(u))
        for _ in range(iterations):
            F = system.residual(w, MPMATH)
            J = system.jacobian(w, MPMATH)
            d = mpmath.lu_solve(mpmath.matrix(J.tolist()), mpmath.matrix([-f for f in F]))
            w = np.array([w[i] + d[i] for i in range(len(w))], dtype=object)
        return w


def scaled_distance_mp(a, b, scale, dps: int = 60):
    """``max_k |a_k - b_k| / scale_k`` computed at ``dps`` digits (exact float inputs)."""
    with mpmath.workdps(dps):
        return max(abs(mpmath.mpf(x) - mpmath.mpf(y)) / mpmath.mpf(float(s))
                   for x, y, s in zip(a, b, scale, strict=True))


# ----------------------------------------------------------------------------- random robots


def random_six_cable_robot(rng):
    """A random suspended 6-cable robot (ranges of the brief).

    Anchors near a circle (radius 4-8 m, jittered angles) at heights 5-10 m; platform
    attachments within 0.5 m of the centre of mass (a box of half-side 0.5 m); per-cable
    ``EA`` log-uniform in [1e5, 1e7] N, ``mu`` uniform in [0.01, 0.5] kg/m; mass uniform in
    [10, 200] kg.
    """
    n = 6
    ang = 2 * np.pi * (np.arange(n) + rng.uniform(-0.25, 0.25, n)) / n
    rad = rng.uniform(4.0, 8.0, n)
    A = np.stack([rad * np.cos(ang), rad * np.sin(ang), rng.uniform(5.0, 10.0, n)], axis=1)
    B = rng.uniform(-0.5, 0.5, (n, 3))
    return sagedu.Robot(
        name="random-six",
        A=A,
        B=B,
        EA=np.exp(rng.uniform(math.log(1e5), math.log(1e7), n)),
        mu=rng.uniform(0.01, 0.5, n),
        mass=float(rng.uniform(10.0, 200.0)),
    )


def random_decimal_robot(rng):
    """:func:`random_six_cable_robot` with its data written as short decimals (strings:
    millimetres, 6 significant digits of EA, ...), as a robot file would give them."""
    r = random_six_cable_robot(rng)
    return sagedu.Robot(
        name="random-decimal-six",
        A=[[f"{v:.3f}" for v in row] for row in r.A],
        B=[[f"{v:.3f}" for v in row] for row in r.B],
        EA=[f"{v:.6g}" for v in r.EA],
        mu=[f"{v:.4f}" for v in r.mu],
        mass=f"{r.mass:.2f}",
    )


def random_pose_under_anchors(rng):
    """Centre of mass within 1 m of the axis at heights 0-2.5 m, angles within 0.1 rad."""
    return np.concatenate([rng.uniform(-1.0, 1.0, 2), rng.uniform(0.0, 2.5, 1),
                           rng.uniform(-0.1, 0.1, 3)])


def straight_cable_start(system):
    """A Newton start for the IK: straight elastic cables carrying ideal tensions.

    Computed here from the geometry alone: unit vectors ``e_i`` from ``A_i`` to ``B_i``,
    tensions ``tau`` from the 6 static equations of massless straight cables (least squares),
    ``L0 = chord / (1 + tau / EA)`` and ``(Fx, Fz) = tau (horizontal part, vertical part)`` of
    ``e_i`` (the force of the platform on the cable at B). Returns None if a tension is not
    positive (the pose is not in the ideal workspace).
    """
    robot = system.robot
    q = np.asarray(system.q, dtype=float)
    R = sagedu.model._pose.rotation_matrix(*q[3:])
    r = (robot.B - robot.center_of_mass) @ R.T
    d = q[:3] + r - robot.A
    chord = np.linalg.norm(d, axis=1)
    e = d / chord[:, None]
    W = np.concatenate([-e.T, np.cross(r, -e).T])
    tau = np.linalg.lstsq(W, np.array([0, 0, robot.weight, 0, 0, 0.0]), rcond=None)[0]
    if not (tau > 0).all():
        return None
    L0 = chord / (1 + tau / robot.EA)
    Fx = tau * np.hypot(e[:, 0], e[:, 1])
    Fz = tau * e[:, 2]
    return system.pack(L0=L0, Fx=Fx, Fz=Fz)


def random_ik_root(rng, decimal: bool = False):
    """A random robot, a pose and a float IK solution ``(system, u)`` with every Fx > 0.

    With ``decimal``, the robot's data and the pose are short decimals (strings), so that
    the robot as written is not its float64 rounding.

    The root is found by sagedu's Newton from :func:`straight_cable_start` (these are only
    the inputs of the certificate tests; that they are roots is checked by the tests
    themselves, at 50 digits). Returns None when the draw gives nothing (the caller draws
    again).
    """
    robot = random_decimal_robot(rng) if decimal else random_six_cable_robot(rng)
    q = random_pose_under_anchors(rng)
    if decimal:
        q = [f"{v:.3f}" for v in q[:3]] + [f"{v:.4f}" for v in q[3:]]
    try:
        system = sagedu.ik_system(robot, q)
    except sagedu.SageduError:
        return None
    u0 = straight_cable_start(system)
    if u0 is None:
        return None
    try:
        res = sagedu.newton(system, u0)
    except sagedu.SageduError:
        return None
    if res.converged and (system.state(res.u)["Fx"] > 0).all():
        return system, np.array(res.u, dtype=float)
    return None


def random_roots(seed: int, count: int, decimal: bool = False):
    """``count`` random ``(system, u)`` roots, reproducibly from ``seed``."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        r = random_ik_root(rng, decimal)
        if r is not None:
            out.append(r)
    return out


def random_direction(rng, size: int) -> np.ndarray:
    """A random direction of unit max norm (so that ``rel * scale * d`` is at scaled
    distance exactly ``rel``, up to rounding)."""
    d = rng.standard_normal(size)
    return d / np.max(np.abs(d))


@functools.cache
def marionet_fold():
    """``locate_fold`` at the arclength point where the tangent turned (branch 0), default
    40 digits (a couple of seconds: cached)."""
    branch = marionet_arclength(0)
    k = branch.folds[0].index
    return sagedu.locate_fold(branch.system_at(k), branch.points[k].u, "x")


# ----------------------------------------------------------------------------- independent fold


def _preset_decimals(name: str) -> dict:
    """A preset robot file read with every number kept as its decimal text."""
    import tomllib

    with open(sagedu.__path__[0] + f"/data/{name}.toml", "rb") as fh:
        return tomllib.load(fh, parse_float=str)


def independent_fold(x0: float, u0, dps: int = 30):
    """MARIONET-CRANE's fold in x at (x, 11.83, 2), R = I, computed without sagedu.

    The robot and pose come from the decimal strings of the preset file and of the paper; eq. 2
    written as printed (asinh form, fine at 30 digits), its partials as derived in
    REFERENCE.md, the statics ``sum f_i + (0, 0, m g) = 0`` and ``sum b_i x f_i = 0``; the
    fold is the paper's augmented system ``(F(x, u) = 0, det J_IK(x, u) = 0)`` in the 19
    unknowns ``(x, L0, Fx, Fz)``, solved by Newton with a central-difference Jacobian at
    ``dps + 4`` digits. ``(x0, u0)``, floats, is only the start. Returns ``(x, L0, Fx, Fz)``
    as mpf numbers.
    """
    data = _preset_decimals("marionet-crane")
    with mpmath.workdps(dps + 4):
        mpf = mpmath.mpf
        g = mpf(data["g"])
        m = mpf(data["platform"]["mass"])
        EA = mpf(data["cable"]["EA"])
        w = mpf(data["cable"]["mu"]) * g
        A = [[mpf(v) for v in c["A"]] for c in data["cables"]]
        B = [[mpf(v) for v in c["B"]] for c in data["cables"]]
        y_c, z_c = mpf("11.83"), mpf("2")
        n = len(A)

        def geometry(x):
            out = []
            for a, b in zip(A, B, strict=True):
                d = [x + b[0] - a[0], y_c + b[1] - a[1], z_c + b[2] - a[2]]
                out.append((mpmath.atan2(d[1], d[0]), mpmath.hypot(d[0], d[1]), d[2], b))
            return out

        def equations(v):
            x, L0, Fx, Fz = v[0], v[1:1 + n], v[1 + n:1 + 2 * n], v[1 + 2 * n:]
            geo = geometry(x)
            F, J = [], mpmath.zeros(3 * n, 3 * n)
            for i, (_al, xr, zr, _) in enumerate(geo):
                L, h, V = L0[i], Fx[i], Fz[i]
                r1, r2 = mpmath.hypot(h, V), mpmath.hypot(h, V - w * L)
                D = mpmath.asinh(V / h) - mpmath.asinh((V - w * L) / h)
                F.append(h * L / EA + h / w * D - xr)
                F.append(V * L / EA - w * L**2 / (2 * EA) + (r1 - r2) / w - zr)
                Q = (V / r1 - (V - w * L) / r2) / w
                J[2 * i, i] = h * (1 / EA + 1 / r2)
                J[2 * i, n + i] = L / EA + D / w - Q
                J[2 * i, 2 * n + i] = h / w * (1 / r1 - 1 / r2)
                J[2 * i + 1, i] = (V - w * L) * (1 / EA + 1 / r2)
                J[2 * i + 1, n + i] = h / w * (1 / r1 - 1 / r2)
                J[2 * i + 1, 2 * n + i] = L / EA + Q
            force, moment = [mpf(0)] * 3, [mpf(0)] * 3
            for i, (al, _, _, b) in enumerate(geo):
                c, s = mpmath.cos(al), mpmath.sin(al)
                f = [Fx[i] * c, Fx[i] * s, Fz[i]]
                mom = [b[1] * f[2] - b[2] * f[1], b[2] * f[0] - b[0] * f[2],
                       b[0] * f[1] - b[1] * f[0]]
                force = [p + q for p, q in zip(force, f, strict=True)]
                moment = [p + q for p, q in zip(moment, mom, strict=True)]
                e1 = [c, s, mpf(0)]
                col_fx = e1 + [b[1] * 0 - b[2] * s, b[2] * c - b[0] * 0, b[0] * s - b[1] * c]
                col_fz = [mpf(0), mpf(0), mpf(1), b[1], -b[0], mpf(0)]
                for k in range(6):
                    J[2 * n + k, n + i] = col_fx[k]
                    J[2 * n + k, 2 * n + i] = col_fz[k]
            force[2] += m * g
            F += force + moment
            # rows in metres and in the weight, columns in metres and in newtons (as a
            # Hadamard-bounded quantity the determinant is then O(1))
            scale_r = [1] * (2 * n) + [m * g] * 6
            scale_c = [10] * n + [100] * (2 * n)
            Js = mpmath.matrix(3 * n, 3 * n)
            for p in range(3 * n):
                for q in range(3 * n):
                    Js[p, q] = J[p, q] / scale_r[p] * scale_c[q]
            return F + [mpmath.det(Js)]

        v = [mpf(x0)] + [mpf(float(t)) for t in u0]
        h = mpf(10) ** (-(dps + 4) // 2)
        for _ in range(8):
            F0 = equations(v)
            Jn = mpmath.matrix(len(v), len(v))
            for k in range(len(v)):
                step = h * max(abs(v[k]), 1)
                vp, vm = list(v), list(v)
                vp[k] += step
                vm[k] -= step
                Fp, Fm = equations(vp), equations(vm)
                for i in range(len(v)):
                    Jn[i, k] = (Fp[i] - Fm[i]) / (2 * step)
            d = mpmath.lu_solve(Jn, mpmath.matrix([-f for f in F0]))
            v = [a + b for a, b in zip(v, d, strict=True)]
            if max(abs(d[k]) / max(abs(v[k]), 1) for k in range(len(v))) < mpf(10) ** (-dps - 2):
                break
        return v[0], v[1:1 + n], v[1 + n:1 + 2 * n], v[1 + 2 * n:]


@functools.cache
def marionet_independent_fold():
    """:func:`independent_fold` started from the float state of sagedu's located fold."""
    fold = marionet_fold()
    st = fold.state
    u0 = np.concatenate([st["L0"], st["Fx"], st["Fz"]])
    return independent_fold(float(fold.value), u0, 30)
