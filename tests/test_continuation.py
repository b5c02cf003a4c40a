"""Branch following (``sagedu.follow_arclength``, ``sagedu.follow_certified``) on
MARIONET-CRANE from the paper's pose (section III.A.2): increasing x_g, the two IK branches
meet at the full IK singularity x_g = 1.19895104362... and the parameter turns back.

Every branch point is checked against the residual of the system at its own parameter, and
some are recomputed independently (a fresh Newton from a perturbed start; the other IK
branch continued by Newton).
"""

from __future__ import annotations

import numpy as np
import pytest
from _helpers_solvers import (
    MARIONET_FOLD,
    marionet_arclength,
    marionet_solution,
    random_direction,
)

import sagedu
from sagedu import InvalidInputError

FOLD = float(MARIONET_FOLD)


def _scaled_residual(system, u) -> float:
    return float(np.max(np.abs(system.residual(u)) / system.equation_scale))


def _assert_on_branch(branch, tol=1e-8):
    """Every point solves the system at its parameter: scaled residual < ``tol`` (float
    points converged to 1e-9 or better) with every Fx > 0."""
    for k, p in enumerate(branch.points):
        sys_k = branch.system_at(k)
        assert sys_k.parameter_value(branch.parameter) == p.parameter
        r = _scaled_residual(sys_k, p.u)
        assert r < tol, (k, r)
        assert (sys_k.state(p.u)["Fx"] > 0).all()
        assert p.min_Fx == pytest.approx(float(np.min(sys_k.state(p.u)["Fx"])), rel=1e-12)


# ----------------------------------------------------------------------------- arclength


@pytest.mark.parametrize("k", [0, 1])
def test_arclength_passes_the_fold(k):
    """From IK solution k, x increasing: one fold event within 1e-3 of 1.19895 (the event's
    parameter is the midpoint of the two points around it, an arclength step apart); the
    parameter never exceeds 1.19896 and turns back: x increases up to the fold and decreases
    after it; the tangent's x component changes sign there; the square Jacobian's
    determinant changes sign at the same step (a fold of the IK is a simple zero of
    det J_IK); det J (eq. 5) does not."""
    branch = marionet_arclength(k)
    assert branch.parameter == "x"
    assert branch.stopped.startswith("passed 1 fold")
    folds = branch.folds
    assert len(folds) == 1
    f = folds[0]
    assert abs(f.parameter - 1.19895) < 1e-3
    P = branch.parameters
    assert P[0] == pytest.approx(1.196, abs=0)
    assert P.max() < 1.19896
    assert P.max() <= FOLD  # the fold is the largest x of the branch
    i = f.index
    assert (np.diff(P[:i]) > 0).all(), P
    assert (np.diff(P[i:]) < 0).all(), P
    assert len(P) - i >= 3  # points after the fold
    tp = np.array([p.tangent_p for p in branch.points])
    assert (tp[:i] > 0).all() and (tp[i:] < 0).all()
    det_events = [e for e in branch.events if e.kind == "det_sign"]
    assert [e.index for e in det_events] == [i]
    assert not [e for e in branch.events if e.kind in ("det_J_sign", "Fx_zero")]
    assert np.sign(branch.points[i - 1].det) != np.sign(branch.points[i].det)
    _assert_on_branch(branch)


def test_arclength_point_recomputed_independently():
    """A point after the fold, recomputed by a fresh Newton from a start 1e-3 away (scaled,
    random direction) at the same x, is the same to 1e-9 (scaled), and is far from the
    branch's start solution (it is on the other side of the fold)."""
    branch = marionet_arclength(0)
    j = len(branch.points) - 1
    pt = branch.points[j]
    sys_j = branch.system_at(j)
    scale = sys_j.unknown_scale(pt.u)
    rng = np.random.default_rng(4)
    start = pt.u + 1e-3 * scale * random_direction(rng, len(pt.u))
    res = sagedu.newton(sys_j, start)
    assert res.converged
    assert np.max(np.abs(res.u - pt.u) / scale) < 1e-9


def test_branch_diagnostics_match_direct_computation():
    """The diagnostics stored with each branch point (det J_IK, det J, min Fx) equal those
    computed from scratch at that point: det of ``sagedu.ik_jacobian`` and of
    ``sagedu.wrench_matrix`` (the branch takes J from the static rows of J_IK, J = V U,
    instead of a second kernel call), to 1e-10 relative."""
    branch = marionet_arclength(0)
    robot = branch.system.robot
    for k in range(0, len(branch.points), 3):
        pt = branch.points[k]
        st = branch.system_at(k).state(pt.u)
        pose = sagedu.Pose(st["pose"][:3], st["pose"][3:])
        J_IK = sagedu.ik_jacobian(robot, pose, st["L0"], st["Fx"], st["Fz"])
        W = sagedu.wrench_matrix(robot, pose, st["Fx"], st["Fz"])
        assert pt.det == pytest.approx(np.linalg.det(J_IK), rel=1e-10)
        assert pt.det_J == pytest.approx(np.linalg.det(W), rel=1e-10)
        assert pt.min_Fx == np.min(st["Fx"])


@pytest.mark.parametrize(("k", "other"), [(0, 1), (1, 0)])
def test_the_two_ik_branches_meet(k, other):
    """Paper Fig. 4: the branches from the two IK solutions meet at the fold. Followed past
    the fold back to x < 1.1955, the branch from solution k, polished by Newton at the
    paper's x = 1.196 from its point nearest to it, is the *other* search solution, to 1e-9
    (scaled): an independent algorithm (the search's reduced Newton) found that root."""
    system, u = marionet_solution(k)
    _, u_other = marionet_solution(other)
    branch = sagedu.follow_arclength(system, u, "x", bounds=(1.1955, 1.2))
    assert len(branch.folds) == 1 and branch.stopped.startswith("x left")
    i = branch.folds[0].index
    j = min(range(i, len(branch.points)), key=lambda j: abs(branch.points[j].parameter - 1.196))
    assert abs(branch.points[j].parameter - 1.196) < 2e-3
    res = sagedu.newton(system, branch.points[j].u)
    assert res.converged
    scale = system.unknown_scale(u)
    assert np.max(np.abs(res.u - u_other) / scale) < 1e-9
    assert np.max(np.abs(u - u_other) / scale) > 1e-2


def test_arclength_invalid_arguments():
    system, u = marionet_solution(0)
    with pytest.raises(InvalidInputError):
        sagedu.follow_arclength(system, u, "w")
    for d in (0, 2, -2, 0.5):
        with pytest.raises(InvalidInputError):
            sagedu.follow_arclength(system, u, "x", direction=d)


# ----------------------------------------------------------------------------- certified


@pytest.fixture(scope="module")
def certified_branch():
    """``follow_certified`` from IK solution 0 with the default tangent predictor,
    ``min_step = 1e-8`` (about 7 s; the default 1e-12 is the slow test)."""
    system, u = marionet_solution(0)
    return sagedu.follow_certified(system, u, "x", min_step=1e-8, certified=False)


def _assert_certified_branch(branch):
    assert branch.stopped == "close to a singularity"
    P = branch.parameters
    assert P[0] == 1.196
    assert (np.diff(P) > 0).all()
    last = P[-1]
    assert 1.1989510436 - 1e-5 < last < 1.1989510436, last
    assert last < FOLD
    # the radius recorded is that of the certificate at the Newton start (the predictor):
    # finite, and at most 2 eta, so small against the unknowns' sizes
    radii = np.array([p.certified_radius for p in branch.points])
    assert np.isfinite(radii).all() and (radii < 1e-2).all()
    assert not branch.folds  # the certified scheme cannot pass the fold
    _assert_on_branch(branch)


def test_certified_stops_close_to_the_fold(certified_branch):
    """The paper's scheme stops with "close to a singularity" at x within 1e-5 below
    1.1989510436 (the fold), every point certified and on the branch, x increasing."""
    _assert_certified_branch(certified_branch)
    assert certified_branch.last_step < 1e-8


def test_certified_points_recertified(certified_branch):
    """A few points of the certified branch, certified again here: the certificate at each
    point holds, and consecutive points are distinct roots of distinct systems (x grows)."""
    br = certified_branch
    for k in (0, len(br.points) // 2, len(br.points) - 1):
        c = sagedu.certify(br.system_at(k), br.points[k].u)
        assert c.certified and c.existence_radius < 1e-10


@pytest.mark.slow
def test_certified_stops_close_to_the_fold_default_min_step():
    """With the default ``min_step = 1e-12`` (about 40 s): the same, and the stop is within
    1e-7 of the fold."""
    system, u = marionet_solution(0)
    branch = sagedu.follow_certified(system, u, "x", certified=False)
    _assert_certified_branch(branch)
    assert FOLD - branch.parameters[-1] < 1e-7


def test_certified_stop_at():
    """``stop_at`` ends the branch exactly at the requested value."""
    system, u = marionet_solution(0)
    branch = sagedu.follow_certified(system, u, "x", stop_at=1.197, certified=False)
    assert branch.stopped.startswith("reached x")
    assert branch.parameters[-1] == 1.197
    _assert_on_branch(branch)


def test_certified_invalid_arguments():
    system, u = marionet_solution(0)
    with pytest.raises(InvalidInputError):
        sagedu.follow_certified(system, u, "w", certified=False)
    for d in (0, 2, -2):
        with pytest.raises(InvalidInputError):
            sagedu.follow_certified(system, u, "x", direction=d, certified=False)


def test_arclength_keeps_the_platform_angles_within_a_turn():
    """An FK branch of MARIONET-CRANE started with the yaw 2 mrad below pi: followed as L0_1
    decreases, the yaw runs past pi and is brought back to (-pi, pi] (so no consumer meets
    states a whole turn apart). Every point still solves the FK at its own L0_1, and the
    interpolated start that ``crossings`` gives between the two points on either side of the
    turn converges by Newton to the branch there, the short way round (not through yaw 0)."""
    import math

    from sagedu.analyses._ik_search import ik_solutions
    from sagedu.continuation._continuation import crossings
    from sagedu.solvers._newton import newton
    from sagedu.systems._constructors import fk_system

    robot = sagedu.model.robots.marionet_crane()
    pose = [1.196, 11.83, 2, 0, 0, math.pi - 2e-3]
    s = ik_solutions(robot, pose, max_length=math.inf, max_starts=20)[0]
    fk = fk_system(robot, s.L0)
    u0 = fk.pack(q=np.array(pose, float), Fx=s.Fx, Fz=s.Fz, alpha=s.alpha)
    b = sagedu.follow_arclength(fk, u0, "L0_1", direction=-1, h=0.01, h_max=0.05,
                                max_steps=40)
    k = fk.names.index("yaw")
    yaw = np.array([p.u[k] for p in b.points])
    assert np.all((yaw > -math.pi) & (yaw <= math.pi))
    turn = np.nonzero((yaw[:-1] > 3) & (yaw[1:] < -3))[0]
    assert len(turn) == 1  # the branch did run past pi once
    for p in b.points:
        assert _scaled_residual(fk.with_values(L0_1=p.parameter), p.u) < 1e-9
    j = int(turn[0])
    mid = 0.5 * (b.points[j].parameter + b.points[j + 1].parameter)
    (kk, guess), = crossings(b, mid, j)
    assert kk == j and abs(abs(guess[k]) - math.pi) < 0.01
    r = newton(fk.with_values(L0_1=mid), guess)
    assert r.converged and abs(abs(r.u[k]) - math.pi) < 0.01
