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
from sagedu.backend import MPMATH

#: The pose of paper section III.A.2 (R = I), as the paper writes it and in float64.
MARIONET_POSE_TEXT = ("1.196", "11.83", "2")
MARIONET_POSE = (1.196, 11.83, 2.0)
#: Fold location of the preset data (the issue's value; the paper prints 1.1989510436242703461).
MARIONET_FOLD = mpmath.mpf("1.19895104362426953")


def marionet():
    return sagedu.robots.marionet_crane()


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
    R = sagedu.pose.rotation_matrix(*q[3:])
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
