"""Stability of an equilibrium (issue "Stability of every equilibrium"): the potential energy,
its gradient and Hessian, the stiffness ``K``, and an independent oracle (MoorPy).

* the energy of :mod:`sagedu.model` (``potential_energy``): its gradient in the twist
  coordinates is the static residual ``E_s`` at any pose, its Hessian at an equilibrium is
  ``K`` (:func:`sagedu.model.stiffness`), both at 40 digits;
* central differences of the wrench (the cables' forces re-solved) give ``K``;
* ``K`` is symmetric at an equilibrium and not elsewhere;
* ``det J_FK = det C_c det K`` and ``sign det J_FK = (-1)^n (-1)^index`` at COGIRO's FK
  solutions;
* MoorPy (water density 0, no seabed) gives the same ``K`` and the same indices at COGIRO's
  14 FK solutions at the preset lengths of section IV;
* at the fold of COGIRO's reference branch (section IV, ``L0_1* = 3.6948`` m) the smallest
  eigenvalue goes as ``sqrt(L0_1 - L0_1*)`` on both branches;
* the arb ``L D L^T`` inertia of random symmetric matrices is numpy's.

The COGIRO FK search runs once for the module (about 12-20 s on the shared test machine).
"""

from __future__ import annotations

import sys

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sagedu import robots
from sagedu.analyses import fk_search, reduced_fk
from sagedu.model import (
    angular_velocity_matrix,
    cable_energy,
    cable_geometry,
    cable_shape,
    energy_gradient,
    energy_terms,
    fk_jacobian,
    forces_at_pose,
    potential_energy,
    rotation_length,
    scaled_stiffness,
    stiffness,
    stiffness_from_jacobian,
    twist_rotation,
)
from sagedu.paper import COGIRO_L0, COGIRO_POSE, cogiro_fk_study
from sagedu.solvers import certify, ldl_inertia, polish
from sagedu.systems import fk_system

ROBOT = robots.cogiro()
N = ROBOT.n


# ------------------------------------------------------------------ fixtures


@pytest.fixture(scope="module")
def cogiro_solutions():
    """COGIRO's FK solutions at the preset lengths, attachments above anchors allowed
    (section IV.A; 14 of them), as float64 unknown vectors with their system."""
    sols = fk_search(ROBOT, list(COGIRO_L0), above_anchors=True)
    return [(s.system, np.asarray(s.u, dtype=float)) for s in sols]


@pytest.fixture(scope="module")
def reference_fk():
    """The FK solution at the IK pose (1, 0, 2) (the reference branch), float64."""
    fk = fk_system(ROBOT.replace(suspended=False), list(COGIRO_L0))
    u = reduced_fk(fk, np.array([*COGIRO_POSE, 0.0, 0.0, 0.0]))
    assert u is not None and certify(fk, u).certified
    return fk, u


def _polished(system, u, digits):
    """``(q, L0, Fx, Fz, alpha)`` of the solution refined to ``digits`` digits (mpmath at
    the current working precision, which the caller sets above ``digits``)."""
    res = polish(system, u, digits)
    assert res.converged
    return system.unpack(np.asarray(res.u))


def _mp_max(a):
    return max(abs(v) for v in np.asarray(a).reshape(-1))


# ------------------------------------------------------------------ the closed forms


@pytest.mark.parametrize("Fx, Fz", [(100.0, 50.0), (100.0, -50.0), (1.0, 5000.0),
                                    (30.0, 2.0), (3000.0, 0.0), (0.0, -800.0)])
def test_cable_energy_is_its_integrals(Fx, Fz):
    """The closed forms of the module docstring against the integrals they replace, at 40
    digits: ``int T^2/(2 EA) ds`` and ``int w z(s) ds`` with ``z(s)`` the end height of the
    sub-cable of length ``s`` (eq. 2), by mpmath's quadrature. Slack, taut, near-vertical,
    vertical (``Fx = 0``) and both-ends-pulling-down cables."""
    L0, EA, mu, g = mpmath.mpf(7), mpmath.mpf(1e5), mpmath.mpf("0.5"), mpmath.mpf("9.81")
    with mpmath.workdps(40):
        H, u = mpmath.mpf(Fx), mpmath.mpf(Fz)
        w = mu * g

        def z(s):
            if s == 0:
                return mpmath.mpf(0)
            _, _, zs = cable_shape(H, u - w * (L0 - s), s, EA, mu, g, num=2)
            return zs[-1]

        el_q = mpmath.quad(lambda s: (H**2 + (u - w * (L0 - s))**2) / (2 * EA), [0, L0])
        gr_q = w * mpmath.quad(z, [0, L0 / 2, L0])
        el, gr = cable_energy(H, u, L0, EA, mu, g)
        scale = (abs(H) + abs(u) + w * L0) * L0
        assert abs(el - el_q) < mpmath.mpf(10) ** -35 * scale
        assert abs(gr - gr_q) < mpmath.mpf(10) ** -35 * scale
    # float64: absolute error a few eps T L0 (module docstring)
    el_f, gr_f = cable_energy(Fx, Fz, 7.0, 1e5, 0.5, 9.81)
    assert abs(gr_f - float(gr_q)) < 50 * np.finfo(float).eps * float(scale)
    assert abs(el_f - float(el_q)) < 50 * np.finfo(float).eps * float(scale)


def test_twist_rotation_is_a_rotation_at_40_digits():
    with mpmath.workdps(40):
        th = [mpmath.mpf("0.3"), mpmath.mpf("-0.2"), mpmath.mpf("0.7")]
        R = twist_rotation(th)
        RtR = R.T.dot(R)
        assert _mp_max(RtR - np.eye(3)) < mpmath.mpf(10) ** -38
        # the axis is fixed
        assert _mp_max(R.dot(np.array(th, dtype=object)) - np.array(th, dtype=object)) \
            < mpmath.mpf(10) ** -38


# ------------------------------------------------------------------ gradient and Hessian


def _gradient_fd(q, L0, start, h):
    """Central differences of the energy along the six twist directions."""
    g = []
    for j in range(6):
        e = [0] * 6
        e[j] = h
        p = potential_energy(ROBOT, L0, q, twist=e, start=start)
        e[j] = -h
        m = potential_energy(ROBOT, L0, q, twist=e, start=start)
        g.append((p - m) / (2 * h))
    return np.array(g, dtype=object)


def test_energy_gradient_is_the_static_residual_at_40_digits(reference_fk):
    """dV/dW = E_s (the module docstring's theorem), at an FK solution (where both vanish)
    and at a pose that is not an equilibrium (where E_s is of the order of the weight).

    Central differences with ``h = 1e-18`` at 60 digits: truncation ``h^2 V''' / 6``,
    measured 2e-33 of ``m g`` (1e-27 with ``h = 1e-15``: the third derivative is large,
    the cables' sag changes over millimetres), rounding ``10^-57 V / h ~ 1e-35`` N; 28 digits
    are asked for (the issue: at least 25)."""
    fk, u = reference_fk
    with mpmath.workdps(60):
        q, L0, Fx, Fz, alpha = _polished(fk, u, 45)
        h = mpmath.mpf(10) ** -18
        weight = mpmath.mpf(ROBOT.weight)
        # at the equilibrium: E_s = 0 to the solution's digits, and so is the gradient
        E_s = energy_gradient(ROBOT, L0, q, start=(Fx, Fz))
        fd = _gradient_fd(q, L0, (Fx, Fz), h)
        assert _mp_max(E_s) < mpmath.mpf(10) ** -40 * weight
        assert _mp_max(fd - E_s) < mpmath.mpf(10) ** -28 * weight
        # off equilibrium: a pose 2-3 cm and 0.01-0.02 rad away
        q_off = q + np.array([mpmath.mpf(v) for v in
                              ("0.02", "-0.01", "0.03", "0.01", "0.02", "-0.015")],
                             dtype=object)
        Fx1, Fz1, _ = forces_at_pose(ROBOT, L0, q_off, start=(Fx, Fz))
        E_off = energy_gradient(ROBOT, L0, q_off, start=(Fx1, Fz1))
        fd_off = _gradient_fd(q_off, L0, (Fx1, Fz1), h)
        assert _mp_max(E_off) > weight / 10  # really off equilibrium
        assert _mp_max(fd_off - E_off) < mpmath.mpf(10) ** -28 * _mp_max(E_off)


def test_energy_hessian_is_the_stiffness_at_40_digits(reference_fk):
    """At an equilibrium the Hessian of ``W -> V(pose moved by W)`` is ``K``: second central
    differences of the energy (``h = 1e-18`` at 70 digits: truncation measured 1e-32 of
    ``max |K|``, rounding ``10^-67 V / h^2 ~ 1e-31`` J/m^2 against entries of 1e3-1e5)
    against :func:`stiffness` at the same point (the FK solution polished to 50 digits, where
    the moment rows that separate the Hessian from ``K`` are below 1e-50). Tolerance 1e-28 of
    ``max |K|``."""
    fk, u = reference_fk
    with mpmath.workdps(70):
        q, L0, Fx, Fz, alpha = _polished(fk, u, 50)
        K = stiffness(ROBOT, L0, q, Fx, Fz, alpha)
        h = mpmath.mpf(10) ** -18
        start = (Fx, Fz)

        def V(W):
            return potential_energy(ROBOT, L0, q, twist=W, start=start)

        V0 = V([0] * 6)
        Hs = np.empty((6, 6), dtype=object)
        for i in range(6):
            e = [0] * 6
            e[i] = 2 * h
            Vp = V(e)
            e[i] = -2 * h
            Vm = V(e)
            Hs[i, i] = (Vp - 2 * V0 + Vm) / (4 * h * h)
            for j in range(i + 1, 6):
                vals = []
                for si, sj in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
                    e = [0] * 6
                    e[i], e[j] = si * h, sj * h
                    vals.append(V(e))
                Hs[i, j] = Hs[j, i] = (vals[0] - vals[1] - vals[2] + vals[3]) / (4 * h * h)
        rel = _mp_max(Hs - K) / _mp_max(K)
        assert rel < mpmath.mpf(10) ** -28, mpmath.nstr(rel, 3)


def _wrench_fd(q, L0, start, h):
    """Central differences of E_s along the twist, every cable's forces re-solved."""
    cols = []
    for j in range(6):
        e = [0] * 6
        e[j] = h
        p = energy_gradient(ROBOT, L0, q, twist=e, start=start)
        e[j] = -h
        m = energy_gradient(ROBOT, L0, q, twist=e, start=start)
        cols.append((p - m) / (2 * h))
    return np.array(cols, dtype=object).T


def test_wrench_differences_give_the_stiffness_at_40_digits(reference_fk):
    """``K = dE_s/dW`` with the cables following: central differences of the wrench (each
    cable's end-force problem re-solved at 60 digits, ``h = 1e-18``: truncation measured
    5e-33 of ``max |K|``) against :func:`stiffness`, at the equilibrium and off it; tolerance
    1e-28.
    Also: ``K`` is symmetric at the equilibrium (to its digits) and not off it."""
    fk, u = reference_fk
    with mpmath.workdps(60):
        q, L0, Fx, Fz, alpha = _polished(fk, u, 45)
        h = mpmath.mpf(10) ** -18
        K = stiffness(ROBOT, L0, q, Fx, Fz, alpha)
        fd = _wrench_fd(q, L0, (Fx, Fz), h)
        assert _mp_max(fd - K) < mpmath.mpf(10) ** -28 * _mp_max(K)
        assert _mp_max(K - K.T) < mpmath.mpf(10) ** -38 * _mp_max(K)
        q_off = q + np.array([mpmath.mpf(v) for v in
                              ("0.02", "-0.01", "0.03", "0.01", "0.02", "-0.015")],
                             dtype=object)
        Fx1, Fz1, alpha1 = forces_at_pose(ROBOT, L0, q_off, start=(Fx, Fz))
        K_off = stiffness(ROBOT, L0, q_off, Fx1, Fz1, alpha1)
        fd_off = _wrench_fd(q_off, L0, (Fx1, Fz1), h)
        assert _mp_max(fd_off - K_off) < mpmath.mpf(10) ** -28 * _mp_max(K_off)
        # off equilibrium the moment rows' twist terms make K unsymmetric
        assert _mp_max(K_off - K_off.T) > mpmath.mpf(10) ** -3 * _mp_max(K_off)


def test_stiffness_symmetric_at_every_fk_solution_float64(cogiro_solutions):
    """float64: ``K`` is symmetric to rounding (1e-9 of its largest entry: the FK solutions
    are certified to about 1e-11 and eq. 2's partials carry eps times the tension over the
    length) at the 14 solutions, and far from it 3 cm away."""
    for system, u in cogiro_solutions:
        q, L0, Fx, Fz, alpha = system.unpack(u)
        K = stiffness(ROBOT, L0, q, Fx, Fz, alpha)
        assert np.abs(K - K.T).max() < 1e-9 * np.abs(K).max()
    q_off = q + np.array([0.02, -0.01, 0.03, 0.01, 0.02, -0.015])
    Fx1, Fz1, alpha1 = forces_at_pose(ROBOT, L0, q_off, start=(Fx, Fz))
    K = stiffness(ROBOT, L0, q_off, Fx1, Fz1, alpha1)
    assert np.abs(K - K.T).max() > 1e-3 * np.abs(K).max()


# ------------------------------------------------------------------ determinants


def _det_check(robot, system, u):
    """``(det J_FK, det C_c, det K, index)`` at 30 digits; ``index`` from numpy's
    eigenvalues of ``K`` (independent of the arb ``L D L^T``)."""
    n = robot.n
    q, L0, Fx, Fz, alpha = _polished(system, u, 30)
    J = fk_jacobian(robot, L0, q, Fx, Fz, alpha, wrt="twist")
    K = stiffness_from_jacobian(J, n)
    dJ = mpmath.det(mpmath.matrix(J.tolist()))
    dC = mpmath.det(mpmath.matrix(J[:3 * n, 6:].tolist()))
    dK = mpmath.det(mpmath.matrix(K.tolist()))
    Kf = np.array(K.tolist(), dtype=float)
    return dJ, dC, dK, int((np.linalg.eigvalsh((Kf + Kf.T) / 2) < 0).sum())


def test_det_J_FK_is_det_C_c_times_det_K(cogiro_solutions):
    """``det J_FK = det C_c det K`` (Schur) and, in sagedu's row and column order,
    ``sign det C_c = (-1)^(n(n+1)/2)`` so ``sign det J_FK = (-1)^(n(n+1)/2) (-1)^index``
    (module docstring of the stiffness: ``(-1)^n`` per cable, times the sign of the shuffle
    of the Irvine columns), at 30 digits: at COGIRO's 14 FK solutions (n = 8: the issue's
    ``(-1)^index``) and at the symmetric robot's FK solution (n = 6, stable: ``det J_FK <
    0``, where ``(-1)^n (-1)^index`` would be wrong)."""
    from sagedu.paper import symmetric_fk

    cases = [(ROBOT, system, u) for system, u in cogiro_solutions]
    six, fk6, u6 = symmetric_fk()
    cases.append((six, fk6, u6))
    indices = []
    with mpmath.workdps(40):
        for robot, system, u in cases:
            dJ, dC, dK, index = _det_check(robot, system, u)
            n = robot.n
            assert abs(dJ - dC * dK) < mpmath.mpf(10) ** -25 * abs(dJ)
            assert mpmath.sign(dC) == (-1) ** (n * (n + 1) // 2)
            assert mpmath.sign(dJ) == (-1) ** (n * (n + 1) // 2) * (-1) ** index
            indices.append(index)
    assert indices[-1] == 0 and mpmath.sign(dJ) == -1  # the six-cable case
    assert indices[:-1].count(0) == 1  # COGIRO: one stable (the issue)


# ------------------------------------------------------------------ MoorPy


def _moorpy_stiffness(q, L0, tol=1e-10):
    """The same robot in MoorPy: a free body (the platform, its reference point the centre
    of mass, rCG = 0), water density 0, the seabed 10 km below (no contact: CB < 0), one
    line per cable from the platform's attachment (line end A) to its anchor (end B), each
    solved to ``tol`` m. Returns MoorPy's analytic system stiffness, the net force on the
    body and the lines' profile types (1: a free catenary, no fallback approximation)."""
    import moorpy

    ms = moorpy.System(depth=1e4, rho=0.0, g=float(ROBOT.g))
    body = ms.addBody(0, np.array(q, dtype=float), m=float(ROBOT.mass), v=0.0,
                      rCG=np.zeros(3))
    for i in range(N):
        ms.addPoint(1, np.zeros(3))
        body.attachPoint(len(ms.pointList), np.asarray(ROBOT.B_rel[i], dtype=float))
        on_platform = len(ms.pointList)
        ms.addPoint(1, np.asarray(ROBOT.A[i], dtype=float))
        anchor = len(ms.pointList)
        line_type = {"name": f"cable{i}", "m": float(ROBOT.mu[i]), "d_vol": 0.0,
                     "w": float(ROBOT.mu[i] * ROBOT.g), "EA": float(ROBOT.EA[i])}
        ms.addLine(float(L0[i]), line_type, pointA=on_platform, pointB=anchor)
    ms.initialize()
    for line in ms.lineList:
        line.staticSolve(tol=tol)
    K = ms.getSystemStiffnessA(DOFtype="free")
    return K, body.getForces(), [line.info["ProfileType"] for line in ms.lineList]


def _breakpoint_is_an_error(*args, **kwargs):
    raise RuntimeError("MoorPy called breakpoint() (it does so before some of its errors)")


def test_moorpy_gives_the_same_stiffness_and_indices(cogiro_solutions, monkeypatch):
    """MoorPy 1.3.0's analytic stiffness (``System.getSystemStiffnessA``, rotations about the
    world axes at the body's reference point, restoring sign: MoorPy's ``K`` is also
    ``-d(wrench on the body)/dW``) equals sagedu's ``K`` at the 14 FK solutions of COGIRO at
    the lengths of section IV, and so does the index.

    Tolerance 1e-8 of the largest entry of the scaled matrices: MoorPy solves each line to
    ``Tol = 1e-10`` m on its ends, which the lines' axial stiffness ``EA/L0`` (up to 1e7/8
    N/m on COGIRO) turns into force errors of about 1e-4 N on tensions up to 1e5 N; measured:
    3e-11. The four solutions with every attachment below its anchor (the suspended model's
    4) are among them."""
    monkeypatch.setattr(sys, "breakpointhook", _breakpoint_is_an_error)
    monkeypatch.setenv("PYTHONBREAKPOINT", "0")
    assert len(cogiro_solutions) == 14
    length = rotation_length(ROBOT)
    worst, suspended, indices = 0.0, [], []
    for system, u in cogiro_solutions:
        q, L0, Fx, Fz, alpha = system.unpack(u)
        K = scaled_stiffness(stiffness(ROBOT, L0, q, Fx, Fz, alpha), length)
        K_m, force, profiles = _moorpy_stiffness(q, L0)
        K_m = scaled_stiffness(K_m, length)
        assert profiles == [1] * N, profiles
        # MoorPy sees the same equilibrium: net force and moment on the body ~ 0
        assert np.abs(force).max() < 1e-8 * np.hypot(Fx, Fz).max()
        rel = np.abs(K_m - K).max() / np.abs(K).max()
        worst = max(worst, rel)
        index = int((np.linalg.eigvalsh((K + K.T) / 2) < 0).sum())
        assert index == int((np.linalg.eigvalsh((K_m + K_m.T) / 2) < 0).sum())
        indices.append(index)
        d, _ = cable_geometry(ROBOT, q)
        suspended.append(bool((d[:, 2] < 0).all()))
    assert worst < 1e-8, worst
    assert indices.count(0) == 1 and max(indices) == 3  # the issue: one stable, others 1-3
    assert sum(suspended) == 4
    assert [i for i, s in zip(indices, suspended, strict=True) if s].count(0) == 1


# ------------------------------------------------------------------ the fold


DISTANCES = ("1e-4", "1e-5", "1e-6", "1e-7", "1e-8")


def test_smallest_eigenvalue_goes_as_sqrt_distance_at_the_fold():
    """At the fold of COGIRO's reference branch (section IV, ``L0_1* = 3.6948`` m, the
    short study's first fold) the smallest scaled eigenvalue of ``K`` is ``c sqrt(d)`` with
    ``d = L0_1 - L0_1*``, on the branch before the fold (stable) and on its partner after
    the turn (index 1): a saddle-node. Points on both sides from the fold point ``u*`` and
    its null vector ``v``: the FK equations with ``L0_1`` free and ``v . (u - u*) = t`` (30
    digits), ``t`` chosen for ``d = 1e-4, ..., 1e-8`` m from ``d ~ a t^2``. The log-log slope
    of ``|lambda_min|`` against ``d`` is 0.5 within 0.005 (measured 0.4989 and 0.5011: the
    next term of the expansion is ``O(sqrt(d))`` relative). At the fold itself ``K`` is
    singular with the pose part of ``v`` as its null vector."""
    study = cogiro_fk_study(short=True, cache=False)
    fold = study.ends[0].fold
    assert abs(float(fold.value) - 3.6948) < 1e-4
    aug = fold.aug
    length = rotation_length(ROBOT)
    with mpmath.workdps(30):
        y0 = np.array([mpmath.mpf(v) for v in fold.y], dtype=object)
        v = np.array([mpmath.mpf(x) for x in fold.v], dtype=object)
        m = len(v)
        vn = v / mpmath.norm(list(v))
        row = [*vn, 0]
        size = 1 + max(abs(x) for x in y0)

        def bordered(t):
            # the FK equations with L0_1 free, and vn . (u - u*) = t
            y = y0.copy()
            y[:m] = y0[:m] + t * vn
            for _ in range(20):
                F = [*aug.residual(y, None), vn.dot(y[:m] - y0[:m]) - t]
                A = mpmath.matrix([*np.asarray(aug.jacobian(y, None)).tolist(), row])
                dy = mpmath.lu_solve(A, mpmath.matrix(F))
                y = y - np.array(list(dy), dtype=object)
                if max(abs(x) for x in dy) < mpmath.mpf(10) ** -22 * size:
                    return y
            raise AssertionError("Newton on the bordered FK system did not converge")

        # L0_1 - L0_1* = a t^2 + O(t^3) along the branch: a from one small step, then the
        # steps that give the distances wanted
        t0 = mpmath.mpf("1e-3")
        a = (bordered(t0)[-1] - y0[-1]) / t0**2
        slopes, signs = [], []
        for side in (1, -1):
            pts = []
            for want in DISTANCES:
                y = bordered(side * mpmath.sqrt(mpmath.mpf(want) / a))
                q, L0, Fx, Fz, alpha = aug.unpack(y)
                K = scaled_stiffness(stiffness(ROBOT, L0, q, Fx, Fz, alpha), length)
                Kf = np.array(K.tolist(), dtype=float)
                lam = np.linalg.eigvalsh((Kf + Kf.T) / 2)[0]
                pts.append((float(y[-1] - y0[-1]), lam))
            d = np.array([p[0] for p in pts])
            lam = np.array([p[1] for p in pts])
            assert (d > 0).all()  # the two branches live above the fold
            slopes.append(np.polyfit(np.log(d), np.log(np.abs(lam)), 1)[0])
            signs.append(np.sign(lam))
    assert all(abs(s - 0.5) < 0.005 for s in slopes), slopes
    # at the fold itself K is singular and its null vector is the pose part of J_FK's
    # (as a twist: W = (dC, E(q) d(angles)))
    with mpmath.workdps(30):
        q, L0, Fx, Fz, alpha = aug.unpack(y0)
        K = np.array(stiffness(ROBOT, L0, q, Fx, Fz, alpha).tolist(), dtype=float)
        E = np.array(angular_velocity_matrix(q[3], q[4], q[5]).tolist(), dtype=float)
    vf = np.array([float(x) for x in v])
    W = np.concatenate([vf[:3], E @ vf[3:6]])
    lam, vec = np.linalg.eigh((K + K.T) / 2)
    k = int(np.argmin(np.abs(lam)))
    assert abs(lam[k]) < 1e-9 * np.abs(lam).max()
    assert abs(vec[:, k] @ W) / np.linalg.norm(W) > 1 - 1e-9
    # one side stable (positive smallest eigenvalue), the other not
    assert {int(signs[0][0]), int(signs[1][0])} == {1, -1}
    assert all(len(set(s)) == 1 for s in signs)


# ------------------------------------------------------------------ inertia


@given(seed=st.integers(0, 2**32 - 1), size=st.integers(1, 6),
       signs=st.lists(st.booleans(), min_size=6, max_size=6),
       mags=st.lists(st.floats(0.1, 100.0), min_size=6, max_size=6),
       length=st.floats(0.01, 10.0))
def test_ldl_inertia_is_numpys_and_scaling_keeps_it(seed, size, signs, mags, length):
    """Random symmetric matrices ``Q diag(lambda) Q^T`` with ``0.1 <= |lambda| <= 100`` (well
    away from singular): the arb ``L D L^T`` inertia is proved and is the count of numpy's
    eigenvalue signs; :func:`scaled_stiffness` (a congruence) keeps it."""
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.standard_normal((size, size)))
    lam = np.array([m if s else -m for s, m in zip(signs[:size], mags[:size], strict=True)])
    K = (Q * lam) @ Q.T
    K = (K + K.T) / 2
    neg = int((np.linalg.eigvalsh(K) < 0).sum())
    inertia = ldl_inertia(K)
    # the floats are exact balls; a pivot ball holds zero only where the pivot is 0
    assert inertia.decided and inertia.evidence == "proved"
    assert (inertia.negative, inertia.positive) == (neg, size - neg)
    if size == 6:
        Ks = scaled_stiffness(K, length)
        assert int((np.linalg.eigvalsh((Ks + Ks.T) / 2) < 0).sum()) == neg
        scaled = ldl_inertia(Ks)
        assert scaled.decided and scaled.negative == neg


def test_energy_terms_add_up(reference_fk):
    """``total`` is the platform's ``m g z_C`` plus every cable's two energies, and the
    forces are the FK solution's."""
    fk, u = reference_fk
    q, L0, Fx, Fz, alpha = fk.unpack(u)
    e = energy_terms(ROBOT, L0, q)
    assert np.isclose(e.total, e.platform + e.elastic.sum() + e.gravitational.sum(),
                      rtol=1e-14)
    assert np.isclose(e.platform, ROBOT.weight * q[2], rtol=1e-14)
    assert np.allclose(e.Fx, Fx, rtol=1e-8) and np.allclose(e.Fz, Fz, rtol=1e-8, atol=1e-6)


def test_printed_energy_has_the_end_force_as_its_gradient():
    """The derivation's envelope identity on the printed expressions (``derivations/``,
    :func:`sagedu.model.cable_energy_expressions`): at fixed ``L0``, ``dU = Fx dx + Fz dz``
    with ``(x, z)`` of eq. 2, i.e. ``dU/dF = (dx/dF)^T F``, by SymPy's derivatives at 50
    digits at slack, taut and downward-pulling cables; and the printed form is what
    :func:`cable_energy` evaluates."""
    import sympy as sp

    from sagedu.model import cable_energy_expressions, irvine_expressions

    Fx, Fz, L0, EA, w = sp.symbols("F_x F_z L_0 EA w", positive=True)
    U = sum(cable_energy_expressions(Fx, Fz, L0, EA, w))
    x, z = irvine_expressions(Fx, Fz, L0, EA, w)
    for vals in ((100, 50, 10, 10**6, sp.Rational(981, 1000)),
                 (3, -40, 7, 10**5, 5), (2000, 3, 9, 10**7, 4)):
        at = dict(zip((Fx, Fz, L0, EA, w), vals, strict=True))
        for F in (Fx, Fz):
            lhs = sp.diff(U, F).evalf(50, subs=at)
            rhs = (Fx * sp.diff(x, F) + Fz * sp.diff(z, F)).evalf(50, subs=at)
            assert abs(lhs - rhs) < 1e-40 * (1 + abs(lhs)), (vals, F)
        with mpmath.workdps(40):
            mp = [mpmath.mpf(sp.Rational(v).p) / sp.Rational(v).q for v in vals]
            e, g = cable_energy(*mp, mpmath.mpf(1))  # g = 1: the last value is w
            total = sp.Float(str(e + g), 40)
        assert abs(total - U.evalf(45, subs=at)) < 1e-30 * (1 + abs(total))
