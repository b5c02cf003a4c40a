"""Shared fixtures and helpers of the sagedu test suite.

Helpers here are plain functions (imported by the test modules with ``from conftest import``)
so that every test states its own tolerances. They are written independently of sagedu: the
reference Irvine formula, the finite differences, the random robots and the rotations do not
call the code under test.
"""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath
import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import sagedu

settings.register_profile(
    "sagedu",
    deadline=None,
    max_examples=100,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("sagedu")

EPS = float(np.finfo(float).eps)
G = 9.81  # the paper's g, also sagedu's default


# ----------------------------------------------------------------------------- precision


@pytest.fixture(autouse=True)
def _mpmath_precision_is_restored():
    """Every test must leave ``mpmath.mp`` as it found it (and so must sagedu).

    A leaked precision change would silently alter every later mpmath computation; the
    fixture restores the precision and then fails the test that leaked it.
    """
    prec = mpmath.mp.prec
    yield
    leaked = mpmath.mp.prec
    mpmath.mp.prec = prec
    assert leaked == prec, f"mpmath precision changed from {prec} to {leaked} bits"


def mpf(x):
    """Exact conversion of a float (or anything mpmath accepts) to ``mpmath.mpf``."""
    return mpmath.mpf(float(x)) if isinstance(x, (float, np.floating, int)) else mpmath.mpf(x)


def to_mp(a):
    """A float array as a numpy object array of exactly equal ``mpmath.mpf`` numbers."""
    a = np.asarray(a, dtype=float)
    out = np.empty(a.shape, dtype=object)
    for idx in np.ndindex(a.shape):
        out[idx] = mpmath.mpf(float(a[idx]))
    return out


def mp_to_float(a):
    return np.vectorize(float, otypes=[float])(np.asarray(a, dtype=object))


# ----------------------------------------------------------------------------- reference


def irvine_reference(Fx, Fz, L0, EA, mu, g=G, dps=80):
    """Paper eq. 2 exactly as printed in REFERENCE.md section 1, at ``dps`` digits.

    Float inputs are converted exactly (an IEEE double is a dyadic rational); ``w = mu g``
    is then formed at 80 digits, which holds the 106-bit product exactly. The printed formula
    cancels badly for near-vertical cables and for ``Fz`` close to ``w L0`` or ``w L0 / 2``,
    but the worst loss over the tested ranges is about 50 digits (the relative distance of
    ``2 Fz`` to ``w L0`` is at least 2**-160), leaving 30 correct digits at 80.
    """
    with mpmath.workdps(dps):
        Fx, Fz, L0, EA, mu, g = (mpf(v) for v in (Fx, Fz, L0, EA, mu, g))
        w = mu * g
        if Fx == 0:
            x = mpmath.mpf(0)
        else:
            x = Fx * L0 / EA + (Fx / w) * (mpmath.asinh(Fz / Fx) - mpmath.asinh((Fz - w * L0) / Fx))
        z = (
            Fz * L0 / EA
            - w * L0**2 / (2 * EA)
            + (mpmath.sqrt(Fx**2 + Fz**2) - mpmath.sqrt(Fx**2 + (Fz - w * L0) ** 2)) / w
        )
        return x, z


def irvine_partials_reference(Fx, Fz, L0, EA, mu, g=G, dps=80):
    """The analytic partials written in REFERENCE.md section 1, ``[[x_Fx, x_Fz, x_L0],
    [z_Fx, z_Fz, z_L0]]`` as an ``mpmath.matrix`` at ``dps`` digits (exact input conversion)."""
    with mpmath.workdps(dps):
        Fx, Fz, L0, EA, mu, g = (mpf(v) for v in (Fx, Fz, L0, EA, mu, g))
        w = mu * g
        v = Fz - w * L0
        r1 = mpmath.sqrt(Fx**2 + Fz**2)
        r2 = mpmath.sqrt(Fx**2 + v**2)
        x_Fx = L0 / EA + (mpmath.asinh(Fz / Fx) - mpmath.asinh(v / Fx)) / w - (Fz / r1 - v / r2) / w
        x_Fz = (Fx / w) * (1 / r1 - 1 / r2)
        z_Fz = L0 / EA + (Fz / r1 - v / r2) / w
        x_L0 = Fx * (1 / EA + 1 / r2)
        z_L0 = v * (1 / EA + 1 / r2)
        return mpmath.matrix([[x_Fx, x_Fz, x_L0], [x_Fz, z_Fz, z_L0]])


# ----------------------------------------------------------------------------- robots


def random_robot(rng, n=None, suspended=True):
    """A random suspended robot built directly with :class:`sagedu.Robot`.

    Anchors: around a circle of radius 4-10 m at heights 6-12 m (jittered angles), so that
    the cables fan out; attachments in a 1.2 m x 1.2 m x 0.6 m box; per-cable ``EA`` log-uniform
    in [1e4, 1e7] N and ``mu`` in [0.01, 1] kg/m; mass in [10, 500] kg; a centre of mass
    within 0.1 m of the platform-frame origin.
    """
    n = int(rng.integers(3, 9)) if n is None else n
    ang = 2 * np.pi * (np.arange(n) + rng.uniform(-0.3, 0.3, n)) / n
    rad = rng.uniform(4, 10, n)
    A = np.stack([rad * np.cos(ang), rad * np.sin(ang), rng.uniform(6, 12, n)], axis=1)
    B = np.stack([rng.uniform(-0.6, 0.6, n), rng.uniform(-0.6, 0.6, n),
                  rng.uniform(-0.3, 0.3, n)], axis=1)
    # the data are these binary numbers exactly (Fraction(float) is exact): the robot "as
    # written" (sagedu.numbers._exact) is then the one the tests' float and mpmath references use
    def exact(a):
        return np.vectorize(Fraction, otypes=[object])(np.asarray(a, dtype=float))

    return sagedu.Robot(
        name="random",
        A=exact(A),
        B=exact(B),
        EA=exact(np.exp(rng.uniform(np.log(1e4), np.log(1e7), n))),
        mu=exact(np.exp(rng.uniform(np.log(0.01), np.log(1.0), n))),
        mass=Fraction(float(rng.uniform(10, 500))),
        center_of_mass=exact(rng.uniform(-0.1, 0.1, 3)),
        suspended=suspended,
    )


def random_pose_coordinates(rng):
    """Centre of mass within 2 m of the axis at heights 0-3 m; angles within 0.3 rad."""
    return np.concatenate([rng.uniform(-2, 2, 2), rng.uniform(0, 3, 1), rng.uniform(-0.3, 0.3, 3)])


def rotation(roll, pitch, yaw, lib=np):
    """``Rz(yaw) Ry(pitch) Rx(roll)``, written here independently of sagedu.model._pose."""
    cr, sr, cp, sp, cy, sy = (lib.cos(roll), lib.sin(roll), lib.cos(pitch), lib.sin(pitch),
                              lib.cos(yaw), lib.sin(yaw))
    Rx = [[1, 0, 0], [0, cr, -sr], [0, sr, cr]]
    Ry = [[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]
    Rz = [[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]
    dtype = object if lib is mpmath else float
    return np.array(Rz, dtype=dtype) @ np.array(Ry, dtype=dtype) @ np.array(Rx, dtype=dtype)


def angles_of(R, lib=np):
    """Roll, pitch, yaw of a rotation matrix (inverse of :func:`rotation` for |pitch| < pi/2)."""
    asin = mpmath.asin if lib is mpmath else math.asin
    atan2 = mpmath.atan2 if lib is mpmath else math.atan2
    return atan2(R[2, 1], R[2, 2]), asin(-R[2, 0]), atan2(R[1, 0], R[0, 0])


def skew(w):
    return np.array([[0 * w[0], -w[2], w[1]], [w[2], 0 * w[0], -w[0]], [-w[1], w[0], 0 * w[0]]],
                    dtype=np.asarray(w).dtype)


def rotation_exp(omega, lib=np):
    """``exp([omega]_x)`` by Rodrigues' formula (float or mpmath)."""
    omega = np.asarray(omega)
    theta = lib.sqrt(sum(o * o for o in omega))
    K = skew(omega)
    eye = np.eye(3) if lib is np else np.array(mpmath.eye(3).tolist(), dtype=object)
    if theta == 0:
        return eye + K
    return eye + (lib.sin(theta) / theta) * K + ((1 - lib.cos(theta)) / theta**2) * (K @ K)


def twist_moved_coordinates(q, W, t, lib=np):
    """Pose coordinates after moving pose ``q`` along the twist ``W = (v, omega)`` for time t.

    The centre of mass moves by ``t v`` and the platform turns by ``exp(t [omega]_x)`` in the
    world frame, so ``d/dt`` at ``t = 0`` of any function of the pose is its twist derivative.
    """
    q = np.asarray(q)
    R0 = rotation(*q[3:], lib=lib)
    R = rotation_exp(np.asarray(W[3:]) * t, lib=lib) @ R0
    out = np.empty(6, dtype=object if lib is mpmath else float)
    out[:3] = q[:3] + t * np.asarray(W[:3])
    out[3:] = angles_of(R, lib=lib)
    return out


# ----------------------------------------------------------------------------- derivatives


def fd_jacobian(f, y, rel_step=1e-5):
    """Central finite differences of a vector function, step ``rel_step * max(|y_j|, 1)``.

    Returns ``(J, h)`` with the steps ``h`` used, so that tests can compare in scaled units.
    """
    y = np.asarray(y, dtype=float)
    h = rel_step * np.maximum(np.abs(y), 1.0)
    cols = []
    for j in range(y.size):
        yp, ym = y.copy(), y.copy()
        yp[j] += h[j]
        ym[j] -= h[j]
        hj = yp[j] - ym[j]  # the step actually taken
        cols.append((np.asarray(f(yp), dtype=float) - np.asarray(f(ym), dtype=float)) / hj)
    return np.stack(cols, axis=1), h


def mp_jacobian(f, y):
    """Jacobian of a vector function by ``mpmath.diff``, column by column.

    ``mpmath.diff`` evaluates ``f`` at extra working precision (twice the precision plus
    guard bits) with a step of ``2**-(prec + 10)``, so the result is correct to about the
    working precision when ``f`` is evaluated at the precision in force.
    """
    y = np.asarray(y, dtype=object)
    cols = []
    for j in range(y.size):

        def fj(t, j=j):
            yy = y.copy()
            yy[j] = yy[j] + t
            return np.asarray(f(yy), dtype=object)

        cols.append(np.asarray(mpmath.diff(fj, mpmath.mpf(0)), dtype=object))
    return np.stack(cols, axis=1)


def assert_rows_close(J, ref, scale, rtol, what=""):
    """``|J - ref| <= rtol * max_k |ref_ik| scale_k / scale_j`` entry by entry.

    Entries are compared in scaled units ``J_ij scale_j`` (the change of residual i for a
    change of unknown j by its typical size) against the largest scaled entry of their row.
    Rows of eq. 2 (metres) and eq. 4 (newtons) and columns of lengths, forces and angles
    differ by orders of magnitude; a single matrix-wide scale would hide errors in the
    small rows. A row that is identically zero in ``ref`` must be exactly zero in ``J``.
    """
    J = np.asarray(J)
    ref = np.asarray(ref)
    assert J.shape == ref.shape, (J.shape, ref.shape)
    scale = np.asarray(scale, dtype=float)
    obj = J.dtype == object or ref.dtype == object
    if obj:
        with mpmath.workdps(60):
            diff = np.array([[abs(mpmath.mpf(a) - mpmath.mpf(b)) for a, b in
                               zip(ra, rb, strict=True)]
                             for ra, rb in zip(J, ref, strict=True)], dtype=object)
            S = np.array([[abs(mpmath.mpf(b)) * s for b, s in zip(rb, scale, strict=True)]
                          for rb in ref],
                         dtype=object)
            rowmax = np.array([max(r) for r in S], dtype=object)
            bad = [(i, j, float(diff[i, j] * scale[j] / rowmax[i]) if rowmax[i] else
                    float(diff[i, j]))
                   for i in range(J.shape[0]) for j in range(J.shape[1])
                   if diff[i, j] * scale[j] > rtol * rowmax[i]]
    else:
        diff = np.abs(J - ref) * scale
        rowmax = (np.abs(ref) * scale).max(axis=1, keepdims=True)
        mask = diff > rtol * rowmax
        bad = [(i, j, float(diff[i, j] / rowmax[i, 0]) if rowmax[i, 0] else float(diff[i, j]))
               for i, j in zip(*np.nonzero(mask), strict=True)]
    assert not bad, f"{what}: {len(bad)} entries differ, worst (row, col, scaled error): " + str(
        sorted(bad, key=lambda b: -b[2])[:5]
    )
