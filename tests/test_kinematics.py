"""IK and FK residuals, their Jacobians, and the paper's statements about the blocks of eq. 6-7.

Every lambdified matrix is compared with derivatives of the corresponding residual computed
without the symbolic core: central finite differences in float64 and ``mpmath.diff`` at 30
digits. Twist derivatives are taken by really moving the platform along the twist
(``conftest.twist_moved_coordinates``, Rodrigues' formula), not through sagedu's ``E``.
"""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from conftest import (
    G,
    assert_rows_close,
    fd_jacobian,
    irvine_reference,
    mp_jacobian,
    mp_to_float,
    random_pose_coordinates,
    random_robot,
    rotation,
    to_mp,
    twist_moved_coordinates,
)
from hypothesis import given, settings
from hypothesis import strategies as st

import sagedu
from sagedu import IrvineSingularityError
from sagedu.model._kinematics import pose_to_twist_matrix

# ----------------------------------------------------------------------------- states


def random_state(seed, n=None):
    """A random robot and a random (not equilibrium) state: pose, ``L0`` within -2 %..+20 %
    of the chord, ``Fx`` log-uniform in [1, 1e3] N, ``Fz`` uniform in [-1e3, 5e2] N (both
    signs), and FK angles ``alpha`` within 0.1 rad of the pose's own (eq. 3 not satisfied)."""
    rng = np.random.default_rng(seed)
    robot = random_robot(rng, n)
    q = random_pose_coordinates(rng)
    n = robot.n
    R = rotation(*q[3:])
    d = q[:3] + (robot.B - robot.center_of_mass) @ R.T - robot.A
    chord = np.linalg.norm(d, axis=1)
    L0 = chord * rng.uniform(0.98, 1.2, n)
    Fx = np.exp(rng.uniform(0, np.log(1e3), n))
    Fz = rng.uniform(-1e3, 5e2, n)
    alpha = np.arctan2(d[:, 1], d[:, 0]) + rng.uniform(-0.1, 0.1, n)
    return robot, q, L0, Fx, Fz, alpha


def geometry(robot, q, lib=np):
    """``d = A_i B_i`` and ``r = C B_i`` (world frame), computed here from the definitions."""
    R = rotation(*q[3:], lib=lib)
    b = robot.B - robot.center_of_mass
    if lib is mpmath:
        b = to_mp(b)
        A = to_mp(robot.A)
    else:
        A = robot.A
    r = b @ R.T
    d = np.asarray(q[:3]) + r - A
    return d, r


SEEDS = range(8)
MP_SEEDS = range(3)
FD_RTOL = 1e-6
"""Finite differences: central, step 1e-5 of each unknown's size (``conftest.fd_jacobian``).
Truncation is ~(1e-5)^2 and rounding ~eps/1e-5 ~ 2e-11 of a row's scale, so the expected
error is ~1e-10 of the row's largest scaled entry: 1e-6 leaves four digits of margin and
still catches any wrong term (which is O(1) of its own entry)."""
MP_RTOL = mpmath.mpf("1e-20")
"""mpmath: the kernels at ``mp.dps = 30`` against ``mpmath.diff`` (which evaluates the
residual at twice the precision): ten digits of margin for rounding and for cancellation in
the printed formulas of eq. 2's partials."""


def scales(y):
    return np.maximum(np.abs(mp_to_float(y)), 1.0)


# ----------------------------------------------------------------------------- IK


@pytest.mark.parametrize("seed", SEEDS)
def test_ik_jacobian_matches_central_differences(seed):
    robot, q, L0, Fx, Fz, _ = random_state(seed)
    n = robot.n
    J = sagedu.ik_jacobian(robot, q, L0, Fx, Fz)
    assert J.shape == (2 * n + 6, 3 * n)

    def f(y):
        return sagedu.ik_residual(robot, q, y[:n], y[n:2 * n], y[2 * n:])

    y = np.concatenate([L0, Fx, Fz])
    D, _ = fd_jacobian(f, y)
    assert_rows_close(J, D, scales(y), FD_RTOL, f"ik_jacobian seed {seed}")


@pytest.mark.parametrize("seed", SEEDS)
def test_ik_jacobian_tau_beta_matches_central_differences(seed):
    robot, q, L0, Fx, Fz, _ = random_state(seed)
    n = robot.n
    tau, beta = np.hypot(Fx, Fz), np.arctan2(Fz, Fx)
    J = sagedu.ik_jacobian_tau_beta(robot, q, L0, tau, beta)
    assert J.shape == (2 * n + 6, 3 * n)

    def f(y):
        return sagedu.ik_residual_tau_beta(robot, q, y[:n], y[n:2 * n], y[2 * n:])

    y = np.concatenate([L0, tau, beta])
    D, _ = fd_jacobian(f, y)
    assert_rows_close(J, D, scales(y), FD_RTOL, f"ik_jacobian_tau_beta seed {seed}")


@pytest.mark.parametrize("seed", SEEDS)
def test_fk_jacobian_wrt_pose_matches_central_differences(seed):
    robot, q, L0, Fx, Fz, alpha = random_state(seed)
    n = robot.n
    J = sagedu.fk_jacobian(robot, L0, q, Fx, Fz, alpha)
    assert J.shape == (3 * n + 6, 3 * n + 6)

    def f(y):
        return sagedu.fk_residual(robot, L0, y[:6], y[6:6 + n], y[6 + n:6 + 2 * n], y[6 + 2 * n:])

    y = np.concatenate([q, Fx, Fz, alpha])
    D, _ = fd_jacobian(f, y)
    assert_rows_close(J, D, scales(y), FD_RTOL, f"fk_jacobian seed {seed}")


def blocks_matrix(kb, n):
    """The blocks of eq. 6 assembled in the column order ``(W, L0, p1, p2, alpha)`` and the
    row order ``(E_I, E_alpha, E_s)``, with the zero blocks the paper states."""
    Z = np.zeros
    dt = kb["C1"].dtype
    rows = [
        [kb["B1"], kb["A'"], kb["C1"], kb["C2"], kb["C3"]],
        [kb["B2"], Z((n, n), dt), Z((n, n), dt), Z((n, n), dt), kb["C1^alpha"]],
        [kb["B^s"], Z((6, n), dt), kb["C1^s"], kb["C2^s"], kb["C3^s"]],
    ]
    out = np.block(rows)
    if dt.kind == "O":
        out[out == 0] = mpmath.mpf(0)
    return out


def check_block_shapes(kb, n):
    expected = {"A'": (2 * n, n), "B1": (2 * n, 6), "B2": (n, 6), "C1": (2 * n, n),
                "C2": (2 * n, n), "C3": (2 * n, n), "C1^alpha": (n, n), "C1^s": (6, n),
                "C2^s": (6, n), "C3^s": (6, n), "B^s": (6, 6)}
    assert {k: v.shape for k, v in kb.items()} == expected


def twist_residual(robot, q, n, tau_beta, lib=np):
    """The FK residual (all rows of eq. 2-4) as a function of ``(W, L0, p1, p2, alpha)``, the
    pose moved along the twist W from q."""

    def f(y):
        W = y[:6]
        L0, p1, p2, alpha = (y[6 + k * n:6 + (k + 1) * n] for k in range(4))
        if tau_beta:
            cos = np.frompyfunc(mpmath.cos, 1, 1) if lib is mpmath else np.cos
            sin = np.frompyfunc(mpmath.sin, 1, 1) if lib is mpmath else np.sin
            Fx, Fz = p1 * cos(p2), p1 * sin(p2)
        else:
            Fx, Fz = p1, p2
        qq = twist_moved_coordinates(q, W, 1, lib=lib)
        return sagedu.fk_residual(robot, L0, qq, Fx, Fz, alpha)

    return f


@pytest.mark.parametrize("tau_beta", [False, True])
@pytest.mark.parametrize("seed", SEEDS)
def test_kinematic_blocks_match_central_differences(seed, tau_beta):
    """All blocks of eq. 6 (and ``B^s``) against central differences of the FK residual, the
    platform moved along each twist direction for the ``W`` columns."""
    robot, q, L0, Fx, Fz, alpha = random_state(seed)
    n = robot.n
    kb = sagedu.kinematic_blocks(robot, q, L0, Fx, Fz, alpha=alpha, tau_beta=tau_beta)
    check_block_shapes(kb, n)
    K = blocks_matrix(kb, n)
    p1, p2 = (np.hypot(Fx, Fz), np.arctan2(Fz, Fx)) if tau_beta else (Fx, Fz)
    y = np.concatenate([np.zeros(6), L0, p1, p2, alpha])
    D, _ = fd_jacobian(twist_residual(robot, q, n, tau_beta), y)
    assert_rows_close(K, D, scales(y), FD_RTOL, f"kinematic_blocks seed {seed}")


@settings(max_examples=30)
@given(st.integers(0, 2**32 - 1))
def test_ik_and_fk_jacobians_match_central_differences_hypothesis(seed):
    """The IK and FK (pose) Jacobians on hypothesis-chosen random robots and states."""
    robot, q, L0, Fx, Fz, alpha = random_state(seed)
    n = robot.n
    y = np.concatenate([L0, Fx, Fz])
    D, _ = fd_jacobian(lambda y: sagedu.ik_residual(robot, q, y[:n], y[n:2 * n], y[2 * n:]), y)
    assert_rows_close(sagedu.ik_jacobian(robot, q, L0, Fx, Fz), D, scales(y), FD_RTOL, "IK")
    y = np.concatenate([q, Fx, Fz, alpha])
    D, _ = fd_jacobian(lambda y: sagedu.fk_residual(robot, L0, y[:6], y[6:6 + n],
                                                    y[6 + n:6 + 2 * n], y[6 + 2 * n:]), y)
    assert_rows_close(sagedu.fk_jacobian(robot, L0, q, Fx, Fz, alpha), D, scales(y), FD_RTOL,
                      "FK")


# ----------------------------------------------------------------------------- mpmath


@pytest.mark.parametrize("seed", MP_SEEDS)
def test_ik_jacobians_match_mpmath_diff(seed):
    """``ik_jacobian`` and ``ik_jacobian_tau_beta`` at ``mp.dps = 30`` against ``mpmath.diff``
    of the mpmath residuals (tolerance: ``MP_RTOL``)."""
    robot, q, L0, Fx, Fz, _ = random_state(seed)
    n = robot.n
    tau, beta = np.hypot(Fx, Fz), np.arctan2(Fz, Fx)
    with mpmath.workdps(30):
        qm, Lm, Fxm, Fzm, taum, betam = (to_mp(a) for a in (q, L0, Fx, Fz, tau, beta))
        J = sagedu.ik_jacobian(robot, qm, Lm, Fxm, Fzm)
        assert J.dtype == object and isinstance(J[0, 0], mpmath.mpf)
        D = mp_jacobian(lambda y: sagedu.ik_residual(robot, qm, y[:n], y[n:2 * n], y[2 * n:]),
                        np.concatenate([Lm, Fxm, Fzm]))
        Jt = sagedu.ik_jacobian_tau_beta(robot, qm, Lm, taum, betam)
        Dt = mp_jacobian(lambda y: sagedu.ik_residual_tau_beta(robot, qm, y[:n], y[n:2 * n],
                                                               y[2 * n:]),
                         np.concatenate([Lm, taum, betam]))
    assert_rows_close(J, D, scales(np.concatenate([L0, Fx, Fz])), MP_RTOL, "ik_jacobian mp")
    assert_rows_close(Jt, Dt, scales(np.concatenate([L0, tau, beta])), MP_RTOL,
                      "ik_jacobian_tau_beta mp")


@pytest.mark.parametrize("seed", MP_SEEDS)
def test_fk_jacobian_matches_mpmath_diff(seed):
    robot, q, L0, Fx, Fz, alpha = random_state(seed)
    n = robot.n
    with mpmath.workdps(30):
        qm, Lm, Fxm, Fzm, am = (to_mp(a) for a in (q, L0, Fx, Fz, alpha))
        J = sagedu.fk_jacobian(robot, Lm, qm, Fxm, Fzm, am)
        D = mp_jacobian(lambda y: sagedu.fk_residual(robot, Lm, y[:6], y[6:6 + n],
                                                     y[6 + n:6 + 2 * n], y[6 + 2 * n:]),
                        np.concatenate([qm, Fxm, Fzm, am]))
    assert_rows_close(J, D, scales(np.concatenate([q, Fx, Fz, alpha])), MP_RTOL,
                      "fk_jacobian mp")


@pytest.mark.parametrize("tau_beta", [False, True])
@pytest.mark.parametrize("seed", MP_SEEDS)
def test_kinematic_blocks_match_mpmath_diff(seed, tau_beta):
    robot, q, L0, Fx, Fz, alpha = random_state(seed)
    n = robot.n
    p1, p2 = (np.hypot(Fx, Fz), np.arctan2(Fz, Fx)) if tau_beta else (Fx, Fz)
    with mpmath.workdps(30):
        qm, Lm, Fxm, Fzm, am, p1m, p2m = (to_mp(a) for a in (q, L0, Fx, Fz, alpha, p1, p2))
        if tau_beta:
            # the blocks at exactly the (tau, beta) that mpmath.diff differentiates around
            Fxm = p1m * np.frompyfunc(mpmath.cos, 1, 1)(p2m)
            Fzm = p1m * np.frompyfunc(mpmath.sin, 1, 1)(p2m)
        kb = sagedu.kinematic_blocks(robot, qm, Lm, Fxm, Fzm, alpha=am, tau_beta=tau_beta)
        K = blocks_matrix(kb, n)
        y = np.concatenate([to_mp(np.zeros(6)), Lm, p1m, p2m, am])
        D = mp_jacobian(twist_residual(robot, qm, n, tau_beta, lib=mpmath), y)
    assert_rows_close(K, D, scales(np.concatenate([np.zeros(6), L0, p1, p2, alpha])), MP_RTOL,
                      f"kinematic_blocks mp seed {seed}")


def test_mpmath_and_float_jacobians_agree():
    """The same kernels run on both backends: agreement to 1e-12 of the row scale (the float
    evaluation's accuracy for this moderately conditioned state)."""
    robot, q, L0, Fx, Fz, alpha = random_state(99)
    with mpmath.workdps(30):
        Jm = sagedu.fk_jacobian(robot, to_mp(L0), to_mp(q), to_mp(Fx), to_mp(Fz), to_mp(alpha))
        rm = sagedu.fk_residual(robot, to_mp(L0), to_mp(q), to_mp(Fx), to_mp(Fz), to_mp(alpha))
    J = sagedu.fk_jacobian(robot, L0, q, Fx, Fz, alpha)
    r = sagedu.fk_residual(robot, L0, q, Fx, Fz, alpha)
    y = np.concatenate([q, Fx, Fz, alpha])
    assert_rows_close(J, mp_to_float(Jm), scales(y), 1e-12, "float vs mpmath")
    assert rm.dtype == object and isinstance(rm[0], mpmath.mpf)
    np.testing.assert_allclose(r, mp_to_float(rm), rtol=1e-12, atol=1e-12 * np.abs(r).max())


# ----------------------------------------------------------------------------- residuals


@pytest.mark.parametrize("seed", range(4))
def test_residuals_match_an_independent_evaluation(seed):
    """``ik_residual`` and ``fk_residual`` against eq. 2-4 written out here: 80-digit Irvine
    endpoint, geometry from the definitions, ``E_s = sum_i (f_i, r_i x f_i) + (0, 0, m g, 0,
    0, 0)`` with ``f_i = (Fx cos a, Fx sin a, Fz)`` (the force on cable i; eq. 4 times -1).
    Tolerance 1e-12 of each row's terms (the float evaluation rounds a few operations)."""
    robot, q, L0, Fx, Fz, alpha = random_state(seed)
    n = robot.n
    d, r = geometry(robot, q)
    ref_xz = [irvine_reference(*a) for a in zip(Fx, Fz, L0, robot.EA, robot.mu, strict=True)]
    xi = np.array([float(a) for a, _ in ref_xz])
    zi = np.array([float(b) for _, b in ref_xz])
    f = np.stack([Fx * np.cos(alpha), Fx * np.sin(alpha), Fz], axis=1)
    Es = np.concatenate([f.sum(0), np.cross(r, f).sum(0)]) + np.array([0, 0, robot.mass * G,
                                                                        0, 0, 0])
    EI = np.empty(2 * n)
    EI[0::2] = xi - (d[:, 0] * np.cos(alpha) + d[:, 1] * np.sin(alpha))
    EI[1::2] = zi - d[:, 2]
    Ea = -d[:, 0] * np.sin(alpha) + d[:, 1] * np.cos(alpha)
    got = sagedu.fk_residual(robot, L0, q, Fx, Fz, alpha)
    ref = np.concatenate([EI, Ea, Es])
    size = np.concatenate([np.repeat(np.abs(d).sum(1) + L0, 2), np.abs(d).sum(1),
                           np.full(6, (np.abs(f).sum(1) * (1 + np.linalg.norm(r, axis=1))).sum()
                                   + robot.mass * G)])
    np.testing.assert_array_less(np.abs(got - ref), 1e-12 * size)
    # IK: alpha from the pose (eq. 3 with x^r > 0), E_alpha rows absent
    a0 = np.arctan2(d[:, 1], d[:, 0])
    np.testing.assert_allclose(sagedu.cable_angles(robot, q), a0, rtol=0, atol=1e-14)
    assert np.all(d[:, 0] * np.cos(a0) + d[:, 1] * np.sin(a0) > 0)
    got_ik = sagedu.ik_residual(robot, q, L0, Fx, Fz)
    ref_ik = sagedu.fk_residual(robot, L0, q, Fx, Fz, a0)
    assert got_ik.shape == (2 * n + 6,)
    np.testing.assert_allclose(got_ik, np.concatenate([ref_ik[:2 * n], ref_ik[3 * n:]]),
                               rtol=1e-13, atol=1e-13 * np.abs(ref_ik).max())
    np.testing.assert_allclose(ref_ik[2 * n:3 * n], 0, atol=1e-13 * np.abs(d).max())


def test_ik_residual_tau_beta_is_ik_residual_of_the_components():
    robot, q, L0, Fx, Fz, _ = random_state(5)
    tau, beta = np.hypot(Fx, Fz), np.arctan2(Fz, Fx)
    a = sagedu.ik_residual_tau_beta(robot, q, L0, tau, beta)
    b = sagedu.ik_residual(robot, q, L0, tau * np.cos(beta), tau * np.sin(beta))
    np.testing.assert_array_equal(a, b)


def test_layouts_name_every_row_and_column():
    n = 6
    assert len(sagedu.IK_LAYOUT.equation_names(n)) == 2 * n + 6
    assert len(sagedu.IK_LAYOUT.unknown_names(n)) == 3 * n
    assert len(sagedu.FK_LAYOUT.equation_names(n)) == 3 * n + 6
    assert len(sagedu.FK_LAYOUT.unknown_names(n)) == 3 * n + 6
    assert sagedu.FK_LAYOUT.unknown_names(n)[:6] == ["x_g", "y_g", "z_g", "roll", "pitch", "yaw"]
    assert sagedu.IK_LAYOUT.unknown_names(n)[0] == "L0_1"
    with pytest.raises(sagedu.InvalidInputError, match="spin"):
        sagedu.Layout(("spin",))
    with pytest.raises(sagedu.InvalidInputError):
        sagedu.Layout((), ("Fz", "L0"))


# ----------------------------------------------------------------------------- paper statements


def U_matrix(beta):
    """The paper's U (section II) for V stacked as ``(C1^s | C2^s)``.

    The paper indexes ``U[2i-1, i] = cos(beta_i)``, ``U[2i, i] = sin(beta_i)``: it orders the
    columns of V cable by cable, ``(Fx_1, Fz_1, Fx_2, ...)``. sagedu's V is the Fx block then
    the Fz block, so the same U is ``[diag(cos beta); diag(sin beta)]`` (rows permuted).
    """
    return np.vstack([np.diag(np.cos(beta)), np.diag(np.sin(beta))])


@pytest.mark.parametrize("seed", SEEDS)
def test_V_times_U_is_the_wrench_matrix(seed):
    """Paper section II: ``V U = J`` with ``V = (C1^s C2^s)`` in the (Fx, Fz) parameterisation,
    and therefore ``rank J <= rank V``; with 6 or more cables in general position both are 6.
    Tolerance 1e-13 of J's scale (a product of exact-ish entries)."""
    robot, q, L0, Fx, Fz, _ = random_state(seed)
    kb = sagedu.kinematic_blocks(robot, q, L0, Fx, Fz)
    V = np.hstack([kb["C1^s"], kb["C2^s"]])
    beta = np.arctan2(Fz, Fx)
    J = sagedu.wrench_matrix(robot, q, Fx, Fz)
    np.testing.assert_allclose(V @ U_matrix(beta), J, rtol=0, atol=1e-13 * np.abs(J).max())
    assert np.linalg.matrix_rank(U_matrix(beta)) == robot.n
    rJ, rV = np.linalg.matrix_rank(J), np.linalg.matrix_rank(V)
    assert rJ <= rV
    if robot.n >= 6:
        assert rJ == rV == 6


def test_rank_V_can_exceed_rank_J_at_the_symmetric_singularity():
    """The paper concludes ``rank V = rank J`` from ``V U = J`` and ``rank U = n``; only
    ``rank J <= rank V`` follows. At the symmetric robot's singular pose (section III.A.1,
    equal cables, platform on the axis) ``rank J = 3`` as the paper says, while the force
    parts ``(u_i, 0)`` of C1^s span the horizontal plane and the columns ``(e_z, r_i x e_z)``
    of C2^s three more dimensions: ``rank V = 5``. (Singular values below 1e-10 of the
    largest count as zero; the others are above 0.1 of it.)"""
    robot = sagedu.model.robots.symmetric_six()
    q = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    Fx, Fz, L0 = np.full(6, 200.0), np.full(6, -150.0), np.full(6, 8.0)
    kb = sagedu.kinematic_blocks(robot, q, L0, Fx, Fz)
    V = np.hstack([kb["C1^s"], kb["C2^s"]])
    J = sagedu.wrench_matrix(robot, q, Fx, Fz)

    def rank(M):
        s = np.linalg.svd(M, compute_uv=False)
        assert not np.any((s > 1e-10 * s[0]) & (s < 0.1 * s[0])), s
        return int((s > 1e-10 * s[0]).sum())

    assert rank(J) == 3
    assert rank(V) == 5
    np.testing.assert_allclose(V @ U_matrix(np.arctan2(Fz, Fx)), J, atol=1e-13)


@pytest.mark.parametrize("seed", SEEDS)
def test_C3s_has_a_zero_third_row_and_rank_at_most_5(seed):
    """``C3^s = dE_s/dalpha``: turning a cable plane moves its force horizontally, so the
    vertical force row is identically zero (the lines are horizontal) and ``rank <= 5``
    (``|C3^s| = 0`` for 6 cables, paper section II)."""
    robot, q, L0, Fx, Fz, _ = random_state(seed, n=[6, 8][seed % 2])
    for tb in (False, True):
        C3 = sagedu.kinematic_blocks(robot, q, L0, Fx, Fz, tau_beta=tb)["C3^s"]
        assert np.all(C3[2] == 0)
        assert np.linalg.matrix_rank(C3) <= 5
        assert np.linalg.matrix_rank(C3) == 5
    assert np.linalg.det(sagedu.kinematic_blocks(*random_state(seed, n=6)[:5])["C3^s"]) == 0


@pytest.mark.parametrize("seed", SEEDS)
def test_C2s_C3s_are_plucker_lines_perpendicular_to_the_tangents(seed):
    """Paper section II, (tau, beta) parameterisation: columns of ``C2^s`` and ``C3^s`` are
    (non-normalised) Plücker vectors ``(u, r_i x u)`` of lines through B_i perpendicular to
    the cable tangent n_i, and the line of ``C2^s`` is perpendicular to that of ``C3^s``.
    Tolerance 1e-12 of ``tau (1 + |r|)`` (dot and cross products of O(1) exact values)."""
    robot, q, L0, Fx, Fz, _ = random_state(seed)
    kb = sagedu.kinematic_blocks(robot, q, L0, Fx, Fz, tau_beta=True)
    J = sagedu.wrench_matrix(robot, q, Fx, Fz)
    _, r = geometry(robot, q)
    tau = np.hypot(Fx, Fz)
    tol = 1e-12 * tau * (1 + np.linalg.norm(r, axis=1))
    for key in ("C2^s", "C3^s"):
        u, m = kb[key][:3], kb[key][3:]
        assert np.all(np.abs((u * J[:3]).sum(0)) <= tol), key
        assert np.all(np.abs(m - np.cross(r, u.T).T) <= tol), key
        assert np.all(np.linalg.norm(u, axis=0) > 0), key
    assert np.all(np.abs((kb["C2^s"][:3] * kb["C3^s"][:3]).sum(0)) <= tol * tau)


@pytest.mark.parametrize("seed", SEEDS)
def test_wrench_matrix_columns_are_unit_tangents_and_their_moments(seed):
    """Eq. 5: column i of J is ``(n_i, C B_i x n_i)``, ``n_i = (Fx cos a, Fx sin a, Fz)/tau``
    with ``a`` the pose's cable angle; ``C1^s`` in the (tau, beta) parameterisation and the
    lower-middle block of ``ik_jacobian_tau_beta`` are that same matrix (1e-13)."""
    robot, q, L0, Fx, Fz, _ = random_state(seed)
    n = robot.n
    J = sagedu.wrench_matrix(robot, q, Fx, Fz)
    assert J.shape == (6, n)
    np.testing.assert_allclose(np.linalg.norm(J[:3], axis=0), 1.0, rtol=0, atol=1e-14)
    d, r = geometry(robot, q)
    a = np.arctan2(d[:, 1], d[:, 0])
    nvec = np.stack([Fx * np.cos(a), Fx * np.sin(a), Fz], axis=1) / np.hypot(Fx, Fz)[:, None]
    np.testing.assert_allclose(J[:3], nvec.T, rtol=0, atol=1e-14)
    np.testing.assert_allclose(J[3:], np.cross(r, nvec).T, rtol=0, atol=1e-13)
    kb = sagedu.kinematic_blocks(robot, q, L0, Fx, Fz, tau_beta=True)
    np.testing.assert_allclose(kb["C1^s"], J, rtol=0, atol=1e-13)
    Jt = sagedu.ik_jacobian_tau_beta(robot, q, L0, np.hypot(Fx, Fz), np.arctan2(Fz, Fx))
    np.testing.assert_allclose(Jt[2 * n:, n:2 * n], J, rtol=0, atol=1e-13)


def equilibrium_state(seed):
    """A random robot (6-8 cables) and forces with ``E_s = 0``: the platform's weight balanced.

    ``sum_i f_i = (0, 0, -m g)`` and ``sum_i r_i x f_i = 0`` is linear in ``(Fx, Fz)``; its
    matrix is written here from the definitions. Solved as the least-change correction of a
    plausible guess (every cable carrying ``m g / n`` downwards and as much sideways); seeds
    whose solution has some ``Fx <= 0`` are skipped to the next one.
    """
    for k in range(50):
        robot, q, L0, _, _, _ = random_state(1000 * seed + k, n=int(6 + seed % 3))
        n = robot.n
        d, r = geometry(robot, q)
        u = np.stack([d[:, 0], d[:, 1], 0 * d[:, 0]], axis=1)
        u /= np.linalg.norm(u, axis=1)[:, None]
        ez = np.array([0.0, 0.0, 1.0])
        V = np.vstack([np.hstack([u.T, np.tile(ez[:, None], n)]),
                       np.hstack([np.cross(r, u).T, np.cross(r, ez).T])])
        b = np.array([0, 0, -robot.mass * G, 0, 0, 0])
        y0 = np.concatenate([np.full(n, robot.mass * G / n), np.full(n, -robot.mass * G / n)])
        y = y0 + np.linalg.pinv(V) @ (b - V @ y0)
        if np.all(y[:n] > 1e-3 * robot.mass * G):
            return robot, q, L0, y[:n], y[n:]
    raise AssertionError("no equilibrium state found")  # pragma: no cover


@pytest.mark.parametrize("seed", range(4))
def test_wrench_matrix_times_tensions_is_the_weight_at_equilibrium(seed):
    """Eq. 5 and its sign convention: where ``E_s = 0`` (checked with ik_residual's last 6
    rows), ``J tau = (0, 0, -m g, 0, 0, 0)`` (``sum tau_i n_i`` is the total force applied by
    the platform on the cables: its weight). Tolerance 1e-10 of ``m g``."""
    robot, q, L0, Fx, Fz = equilibrium_state(seed)
    mg = robot.mass * G
    Es = sagedu.ik_residual(robot, q, L0, Fx, Fz)[2 * robot.n:]
    np.testing.assert_allclose(Es, 0, atol=1e-10 * mg)
    J = sagedu.wrench_matrix(robot, q, Fx, Fz)
    np.testing.assert_allclose(J @ np.hypot(Fx, Fz), [0, 0, -mg, 0, 0, 0], atol=1e-10 * mg)


@pytest.mark.parametrize("seed", SEEDS)
def test_ik_jacobian_has_the_paper_block_layout(seed):
    """Section III: ``J_IK = [[A', C1, C2], [0_{6 x n}, C1^s, C2^s]]`` (pose-derived alpha).
    Tolerance 1e-12 of the row scale (``ik_jacobian`` and the blocks come from different
    symbolic families: pose coordinates vs twist)."""
    robot, q, L0, Fx, Fz, _ = random_state(seed)
    n = robot.n
    J = sagedu.ik_jacobian(robot, q, L0, Fx, Fz)
    kb = sagedu.kinematic_blocks(robot, q, L0, Fx, Fz)
    ref = np.block([[kb["A'"], kb["C1"], kb["C2"]],
                    [np.zeros((6, n)), kb["C1^s"], kb["C2^s"]]])
    assert np.all(J[2 * n:, :n] == 0)
    assert_rows_close(J, ref, scales(np.concatenate([L0, Fx, Fz])), 1e-12, "J_IK layout")


@pytest.mark.parametrize("seed", SEEDS)
def test_fk_jacobian_wrt_twist_has_the_eq7_block_layout(seed):
    """Eq. 7, corrected: ``J_FK = [[B1, C1, C2, C3], [B2, 0, 0, C1^alpha],
    [B^s, C1^s, C2^s, C3^s]]``. The printed eq. 7 has ``0_{6x6}`` in place of ``B^s`` (and
    ``C1^s, C2^s`` in place of ``0, C1^alpha`` in the middle row): ``B^s`` is zero in its
    translation columns but not in its rotation columns, because the moment arms C B_i turn
    with the platform."""
    robot, q, L0, Fx, Fz, alpha = random_state(seed)
    n = robot.n
    J = sagedu.fk_jacobian(robot, L0, q, Fx, Fz, alpha, wrt="twist")
    kb = sagedu.kinematic_blocks(robot, q, L0, Fx, Fz, alpha=alpha)
    Z = np.zeros((n, n))
    ref = np.block([[kb["B1"], kb["C1"], kb["C2"], kb["C3"]],
                    [kb["B2"], Z, Z, kb["C1^alpha"]],
                    [kb["B^s"], kb["C1^s"], kb["C2^s"], kb["C3^s"]]])
    assert np.all(J[2 * n:3 * n, 6:6 + 2 * n] == 0)
    assert_rows_close(J, ref, scales(np.concatenate([np.zeros(6), Fx, Fz, alpha])), 1e-12,
                      "J_FK layout")
    Bs = kb["B^s"]
    assert np.all(Bs[:, :3] == 0) and np.all(Bs[:3, :] == 0)
    _, r = geometry(robot, q)
    f = np.stack([Fx * np.cos(alpha), Fx * np.sin(alpha), Fz], axis=1)
    size = (np.linalg.norm(r, axis=1) * np.linalg.norm(f, axis=1)).sum()
    assert np.abs(Bs[3:, 3:]).max() > 1e-3 * size


@pytest.mark.parametrize("seed", SEEDS)
def test_Bs_is_the_turning_of_the_moment_arms(seed):
    """``B^s``: the moment rows of E_s under a rotation ``omega``: ``r_i -> r_i + omega x r_i``,
    so column ``k`` is ``(0, sum_i (e_k x r_i) x f_i)``; and it is what central differences of
    ``fk_residual`` give when the platform really turns (Rodrigues' formula) -- the
    ``0_{6x6}`` of the printed eq. 7 would fail this. Tolerances: 1e-12 and ``FD_RTOL`` of the
    moment rows' scale."""
    robot, q, L0, Fx, Fz, alpha = random_state(seed)
    n = robot.n
    Bs = sagedu.kinematic_blocks(robot, q, L0, Fx, Fz, alpha=alpha)["B^s"]
    _, r = geometry(robot, q)
    f = np.stack([Fx * np.cos(alpha), Fx * np.sin(alpha), Fz], axis=1)
    ref = np.zeros((6, 6))
    for k in range(3):
        e = np.eye(3)[k]
        ref[3:, 3 + k] = np.cross(np.cross(e, r), f).sum(0)
    size = (np.linalg.norm(r, axis=1) * np.linalg.norm(f, axis=1)).sum()
    np.testing.assert_allclose(Bs, ref, rtol=0, atol=1e-12 * size)

    def Es(W):
        qq = twist_moved_coordinates(q, W, 1)
        return sagedu.fk_residual(robot, L0, qq, Fx, Fz, alpha)[3 * n:]

    D, _ = fd_jacobian(Es, np.zeros(6))
    np.testing.assert_allclose(D, ref, rtol=0, atol=FD_RTOL * size)


@pytest.mark.parametrize("seed", SEEDS)
def test_twist_and_pose_jacobians_differ_by_T(seed):
    """``fk_jacobian(wrt="pose") = fk_jacobian(wrt="twist") diag(T, I)`` with
    ``T = pose_to_twist_matrix(q) = diag(I_3, E)`` (chain rule, W = T dq/dt). 1e-12."""
    robot, q, L0, Fx, Fz, alpha = random_state(seed)
    n = robot.n
    Jp = sagedu.fk_jacobian(robot, L0, q, Fx, Fz, alpha, wrt="pose")
    Jw = sagedu.fk_jacobian(robot, L0, q, Fx, Fz, alpha, wrt="twist")
    T = pose_to_twist_matrix(q)
    assert T.shape == (6, 6)
    np.testing.assert_array_equal(T[:3, :3], np.eye(3))
    assert np.all(T[:3, 3:] == 0) and np.all(T[3:, :3] == 0)
    M = np.eye(3 * n + 6)
    M[:6, :6] = T
    y = np.concatenate([q, Fx, Fz, alpha])
    assert_rows_close(Jp, Jw @ M, scales(y), 1e-12, "pose vs twist Jacobian")
    if np.any(q[3:] != 0):
        assert not np.allclose(Jp[:, 3:6], Jw[:, 3:6])


JACOBIANS = {
    "ik_jacobian": lambda r, q, L0, Fx, Fz, a: sagedu.ik_jacobian(r, q, L0, Fx, Fz),
    "fk_jacobian_pose": lambda r, q, L0, Fx, Fz, a: sagedu.fk_jacobian(r, L0, q, Fx, Fz, a),
    "fk_jacobian_twist": lambda r, q, L0, Fx, Fz, a: sagedu.fk_jacobian(r, L0, q, Fx, Fz, a,
                                                                        wrt="twist"),
    "kinematic_blocks": lambda r, q, L0, Fx, Fz, a: sagedu.kinematic_blocks(r, q, L0, Fx, Fz),
    "kinematic_blocks_alpha": lambda r, q, L0, Fx, Fz, a: sagedu.kinematic_blocks(
        r, q, L0, Fx, Fz, alpha=a),
}


@pytest.mark.parametrize("backend", ["float", "mpmath"])
@pytest.mark.parametrize("name", list(JACOBIANS))
def test_jacobians_at_zero_Fx_raise_irvine_singularity(name, backend):
    """Paper section III: at ``Fx_i = 0`` eq. 2's partials are unbounded (Irvine
    singularity); every Jacobian must say so rather than return inf/NaN or warn."""
    robot, q, L0, Fx, Fz, alpha = random_state(3)
    Fx = Fx.copy()
    Fx[1] = 0.0
    args = (q, L0, Fx, Fz, alpha)
    with mpmath.workdps(30):
        if backend == "mpmath":
            args = tuple(to_mp(a) for a in args)
        with pytest.raises(IrvineSingularityError):
            JACOBIANS[name](robot, *args)


def test_residual_at_zero_Fx_is_finite():
    """The residual itself is regular at ``Fx = 0`` (``x = 0`` there, the removable
    singularity)."""
    robot, q, L0, Fx, Fz, alpha = random_state(3)
    Fx = Fx.copy()
    Fx[1] = 0.0
    assert np.isfinite(sagedu.ik_residual(robot, q, L0, Fx, Fz)).all()
    assert np.isfinite(sagedu.fk_residual(robot, L0, q, Fx, Fz, alpha)).all()


def test_ik_jacobian_of_marionet_crane_is_square_18x18():
    """Section III.A.2: MARIONET-CRANE's J_IK is 18 x 18."""
    robot = sagedu.model.robots.marionet_crane()
    q = np.array([1.196, 11.83, 2.0, 0, 0, 0])
    J = sagedu.ik_jacobian(robot, q, np.full(6, 10.0), np.full(6, 100.0), np.full(6, -50.0))
    assert J.shape == (18, 18) and J.dtype == np.float64
    assert math.isfinite(np.linalg.det(J))
