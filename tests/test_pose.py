"""Poses: roll-pitch-yaw rotations, their inverse, and the twist matrix ``E`` of eq. 6."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from conftest import EPS, rotation, to_mp
from hypothesis import given, settings
from hypothesis import strategies as st

import sagedu
from sagedu import InvalidInputError, Pose
from sagedu.model._kinematics import pose_to_twist_matrix
from sagedu.model._pose import angles_from_rotation, angular_velocity_matrix, rotation_matrix

angle = st.floats(-math.pi, math.pi)
pitch = st.floats(-1.5, 1.5)


@settings(max_examples=200)
@given(angle, st.floats(-math.pi, math.pi), angle)
def test_rotation_matrix_is_orthonormal_and_is_Rz_Ry_Rx(roll, p, yaw):
    """``R R^T = I`` and ``det R = 1`` to 10 ulp; and R equals ``Rz(yaw) Ry(pitch) Rx(roll)``
    written independently in the tests (10 ulp: products of O(1) terms)."""
    R = rotation_matrix(roll, p, yaw)
    assert R.shape == (3, 3) and R.dtype == np.float64
    np.testing.assert_allclose(R @ R.T, np.eye(3), rtol=0, atol=10 * EPS)
    assert abs(np.linalg.det(R) - 1) <= 10 * EPS
    np.testing.assert_allclose(R, rotation(roll, p, yaw), rtol=0, atol=10 * EPS)


@settings(max_examples=200)
@given(angle, pitch, angle)
def test_angles_from_rotation_inverts_rotation_matrix(roll, p, yaw):
    """For ``|pitch| < 1.5`` the angles come back to within ``1e-12``: ``asin`` near
    ``pitch = 1.5`` amplifies the rounding of ``R[2, 0]`` by ``1/cos(1.5) ~ 14`` (and roll,
    yaw by the same), far below the tolerance; angles near ``+-pi`` are compared modulo
    ``2 pi``."""
    r2, p2, y2 = angles_from_rotation(rotation_matrix(roll, p, yaw))

    def close(a, b):
        return abs(math.remainder(a - b, 2 * math.pi)) <= 1e-12

    assert close(r2, roll) and abs(p2 - p) <= 1e-12 and close(y2, yaw)
    assert Pose([0, 0, 0], rotation_matrix(roll, p, yaw)).angles == pytest.approx(
        [r2, p2, y2], abs=0)


def test_angles_from_rotation_rejects_non_rotations():
    with pytest.raises(InvalidInputError):
        angles_from_rotation(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(InvalidInputError):
        angles_from_rotation(2 * np.eye(3))
    with pytest.raises(InvalidInputError):
        angles_from_rotation(np.eye(2))
    with pytest.raises(InvalidInputError):
        angles_from_rotation(np.full((3, 3), math.nan))


def skew_inverse(S):
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


@settings(max_examples=100)
@given(angle, pitch, angle, st.lists(st.floats(-1, 1), min_size=3, max_size=3))
def test_angular_velocity_matrix_from_finite_differences_of_R(roll, p, yaw, rates):
    """``omega = E d(angles)/dt``: with ``R(t) = R(angles + t rates)``, ``[omega]_x =
    dR/dt R^T`` (central differences, step 1e-6: truncation ~1e-12, rounding ~1e-10), so
    ``E @ rates`` must equal the skew part's vector to 1e-8; the finite-difference matrix is
    also checked to be skew (1e-8)."""
    a = np.array([roll, p, yaw])
    rates = np.array(rates)
    h = 1e-6
    Rdot = (rotation_matrix(*(a + h * rates)) - rotation_matrix(*(a - h * rates))) / (2 * h)
    S = Rdot @ rotation_matrix(*a).T
    np.testing.assert_allclose(S + S.T, 0, atol=1e-8)
    E = angular_velocity_matrix(*a)
    np.testing.assert_allclose(E @ rates, skew_inverse(S), rtol=0, atol=1e-8)
    assert abs(np.linalg.det(E) - math.cos(p)) <= 1e-14
    T = pose_to_twist_matrix(np.concatenate([[1.0, 2.0, 3.0], a]))
    np.testing.assert_array_equal(T[3:, 3:], E)
    np.testing.assert_array_equal(T[:3, :3], np.eye(3))


def test_angular_velocity_matrix_mpmath_matches_mpmath_diff():
    """The same identity at 30 digits with ``mpmath.diff`` (tolerance 1e-25)."""
    rng = np.random.default_rng(4)
    for _ in range(5):
        a = rng.uniform(-1.2, 1.2, 3)
        rates = rng.uniform(-1, 1, 3)
        with mpmath.workdps(30):
            am, rm = to_mp(a), to_mp(rates)
            E = angular_velocity_matrix(*am)
            assert E.dtype == object and isinstance(E[0, 0], mpmath.mpf)

            def R_of(t, am=am, rm=rm):
                return np.array(rotation_matrix(*(am + t * rm)), dtype=object)

            Rdot = np.array(mpmath.diff(R_of, mpmath.mpf(0)), dtype=object)
            S = Rdot @ R_of(mpmath.mpf(0)).T
            w = skew_inverse(S)
            got = E @ rm
            for k in range(3):
                assert abs(got[k] - w[k]) < mpmath.mpf("1e-25")


def test_mpmath_rotation_is_orthonormal_to_working_precision():
    with mpmath.workdps(40):
        R = rotation_matrix(*to_mp([0.3, -0.7, 2.5]))
        assert R.dtype == object and all(isinstance(v, mpmath.mpf) for v in R.flat)
        P = R @ R.T
        for i in range(3):
            for j in range(3):
                assert abs(P[i, j] - (1 if i == j else 0)) < mpmath.mpf("1e-38")


def test_pose_construction_and_coordinates():
    p = Pose([1.196, 11.83, 2.0])
    np.testing.assert_array_equal(p.coordinates, [1.196, 11.83, 2.0, 0, 0, 0])
    np.testing.assert_array_equal(p.R, np.eye(3))
    p2 = Pose([1, 2, 3], [0.1, 0.2, 0.3])
    assert Pose.from_coordinates(p2.coordinates) == p2
    np.testing.assert_allclose(p2.R, rotation(0.1, 0.2, 0.3), atol=1e-15)
    assert "Pose(" in repr(p2)


def test_pose_replace_changes_one_coordinate():
    p = Pose([1, 2, 3], [0.1, 0.2, 0.3])
    q = p.replace(x=1.5, yaw=-0.4)
    np.testing.assert_array_equal(q.coordinates, [1.5, 2, 3, 0.1, 0.2, -0.4])
    np.testing.assert_array_equal(p.coordinates, [1, 2, 3, 0.1, 0.2, 0.3])  # unchanged


def test_pose_replace_with_unknown_coordinate_raises():
    with pytest.raises(InvalidInputError, match="w_x"):
        Pose([1, 2, 3]).replace(w_x=1.0)
    with pytest.raises(InvalidInputError, match="X"):
        Pose([1, 2, 3]).replace(X=1.0)


@pytest.mark.parametrize(("position", "rotation_"), [
    ([1, 2], None),
    ([1, 2, math.nan], None),
    ([1, 2, math.inf], None),
    ([1, 2, 3], [0.1, 0.2]),
    ([1, 2, 3], [0.1, math.nan, 0.2]),
    (["a", 2, 3], None),
    ([1, 2, 3], np.diag([1.0, 1.0, -1.0])),
])
def test_pose_rejects_bad_input(position, rotation_):
    with pytest.raises(InvalidInputError):
        Pose(position, rotation_)


def test_mpmath_poses_work_through_the_kinematics():
    """A Pose of mpmath numbers keeps them (object arrays of mpf), its R is an mpmath
    rotation, and the residual evaluated at it is an mpmath array that agrees with the
    float evaluation (1e-12 of the residual's size)."""
    robot = sagedu.model.robots.marionet_crane()
    L0, Fx, Fz = np.full(6, 10.0), np.full(6, 100.0), np.full(6, -50.0)
    with mpmath.workdps(30):
        p = Pose([mpmath.mpf("1.196"), mpmath.mpf("11.83"), mpmath.mpf(2)],
                 [mpmath.mpf("0.01"), 0, 0])
        assert p.coordinates.dtype == object
        assert all(isinstance(v, mpmath.mpf) for v in p.coordinates)
        assert isinstance(p.R[1, 2], mpmath.mpf)
        r = sagedu.ik_residual(robot, p, L0, Fx, Fz)
        J = sagedu.ik_jacobian(robot, p, L0, Fx, Fz)
        q = p.replace(z=mpmath.mpf("2.5"))
        assert isinstance(q.coordinates[2], mpmath.mpf) and q.coordinates[2] == mpmath.mpf("2.5")
    assert r.dtype == object and isinstance(r[0], mpmath.mpf)
    assert J.dtype == object and J.shape == (18, 18)
    rf = sagedu.ik_residual(robot, Pose([1.196, 11.83, 2.0], [0.01, 0, 0]), L0, Fx, Fz)
    rm = np.array([float(v) for v in r])
    np.testing.assert_allclose(rm, rf, rtol=0, atol=1e-12 * np.abs(rf).max())
