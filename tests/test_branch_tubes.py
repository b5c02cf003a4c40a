"""Section IV.A's branches in proved tubes (issue 21 item 4): :func:`sagedu.analyses.prove_branch`
and the ``followed`` evidence of :func:`sagedu.analyses.follow_to_ends`.

The branch is COGIRO's FK solution at its IK pose (1, 0, 2) (the short study's,
:func:`sagedu.paper.cogiro_fk_study`), computed here without the results cache, followed as
``L0^1`` decreases; a few hundred tubes keep each test within seconds.
"""

from __future__ import annotations

import dataclasses

import mpmath
import numpy as np
import pytest

from sagedu.analyses import FollowedBranch, TubePiece, follow_to_ends, prove_branch
from sagedu.analyses._fk_starts import reduced_fk
from sagedu.analyses._solutions import Solution
from sagedu.model import robots
from sagedu.paper._paper import COGIRO_L0
from sagedu.solvers._certify import certify
from sagedu.solvers._newton import newton
from sagedu.systems._constructors import fk_system


@pytest.fixture(scope="module")
def start():
    """The certified FK solution of COGIRO at its IK lengths near the pose (1, 0, 2)."""
    fk = fk_system(robots.cogiro(), list(COGIRO_L0))
    u = reduced_fk(fk, np.array([1.0, 0.0, 2.0, 0.0, 0.0, 0.0]))
    cert = certify(fk, u)
    assert cert.certified
    return Solution(u, fk, cert)


@pytest.fixture(scope="module")
def short_range(start):
    """The branch from L0^1 = 10.48902418 down to 10.485 (the range's end): no fold, so that
    a few hundred tubes cover all of it."""
    lifted = dataclasses.replace(start.system.robot, suspended=False)
    return follow_to_ends([start], "L0_1", -1, (10.485, 31.0), dps=20, perturb=False,
                          robot=lifted, max_tubes=2000)


def test_a_branch_without_fold_is_proved_end_to_end(short_range):
    """Every piece is parameter tubes from the start to the float branch's last value (below
    the range), so ``followed`` is "proved"; the JSON says so with the tube count."""
    (e,) = short_range.ends
    f = e.followed
    assert e.end == "range" and f is not None
    assert [p.kind for p in f.pieces] == ["tubes"] and f.evidence == "proved"
    (p,) = f.pieces
    assert p.p_from == pytest.approx(10.48902418, abs=1e-12)
    # the tubes reach the float branch's last parameter value (stop_at), to the digit
    assert p.p_to == pytest.approx(float(e.branch.parameters[-1]), abs=1e-12) and p.p_to < 10.485
    d = e.to_dict()["followed"]
    assert d["evidence"] == "proved" and d["tubes"] == f.tubes == p.tubes > 10
    assert d["seconds"] > 0 and d["pieces"][0]["evidence"] == "proved"
    # a branch without a chain: its partner chain entry is as the branch
    assert e.to_dict()["partner_chain"]["evidence"] == "proved"


def test_tubes_contain_40_digit_points_of_the_branch(short_range):
    """At parameter values inside the first, a middle and the last tube, the FK solution
    polished to 40 digits from the tube's centre lies in the tube's box (the theorem the tube
    states), and the box is tight (a scaled radius below 1e-3)."""
    (e,) = short_range.ends
    tb = e.followed.pieces[0].tube_branch
    tubes = tb.tubes
    robot = e.branch.system.robot
    L0 = [mpmath.mpf(v) for v in COGIRO_L0]
    for tube in (tubes[0], tubes[len(tubes) // 2], tubes[-1]):
        for frac in (0.1, 0.5, 0.9):
            p = tube.p_lo + frac * (tube.p_hi - tube.p_lo)
            with mpmath.workdps(40):
                L0p = list(L0)
                L0p[0] = mpmath.mpf(p)
                sysp = fk_system(robot, L0p)
                c = tube.center_at(p)
                r = newton(sysp, c, dps=40)
                assert r.converged
                box = tube.radii * tube.scale
                dev = np.array([float(abs(mpmath.mpf(x) - mpmath.mpf(float(ci))))
                                for x, ci in zip(r.u, c, strict=True)])
            assert np.all(dev <= box), (p, float(np.max(dev / box)))
            assert float(np.max(tube.radii)) < 1e-3


def test_the_budget_leaves_the_rest_numerical(start):
    """With a budget of 30 tubes the branch to its first fold is proved only over its first
    tubes: the rest, and the passage through the fold, are the float continuation's, and the
    branch's ``followed`` (and the first fold's ``upto``) say "numerical"."""
    lifted = dataclasses.replace(start.system.robot, suspended=False)
    ends = follow_to_ends([start], "L0_1", -1, dps=20, max_folds=1, perturb=False,
                          robot=lifted, max_tubes=30)
    (e,) = ends.ends
    f = e.followed
    assert e.end == "fold" and f.tubes == 30
    kinds = [p.kind for p in f.pieces]
    assert kinds[:3] == ["tubes", "float", "fold"]
    assert [p.evidence for p in f.pieces[:3]] == ["proved", "numerical", "numerical"]
    assert f.evidence == "numerical" and f.upto(1) == "numerical"
    # the float piece ends at the certified fold's value; the fold piece goes on from there
    assert f.pieces[1].p_to == pytest.approx(float(e.fold.value), abs=1e-12)
    assert f.pieces[2].p_from == f.pieces[1].p_to
    assert e.to_dict()["followed"]["evidence"] == "numerical"


def test_certified_false_is_the_float_continuation_only(start):
    lifted = dataclasses.replace(start.system.robot, suspended=False)
    ends = follow_to_ends([start], "L0_1", -1, (10.485, 31.0), perturb=False, robot=lifted,
                          certified=False)
    (e,) = ends.ends
    d = e.to_dict()["followed"]
    assert e.followed is None and d["evidence"] == "numerical" and d["tubes"] == 0
    assert d["seconds"] == pytest.approx(e.branch.seconds)


def test_upto_and_evidence_of_pieces():
    """``upto(k)``: the pieces before fold k, and fold k placed on the branch by linked
    arclength tubes; a float passage through the fold proves neither."""
    f = FollowedBranch([TubePiece("tubes", 10.0, 9.0, 0, tubes=5),
                        TubePiece("fold", 9.0, 9.1, 0),
                        TubePiece("tubes", 9.1, 10.0, 1, tubes=7)], segments=2)
    assert f.tubes == 12 and f.evidence == "numerical"
    assert f.upto(1) == "numerical" and f.upto(2) == "numerical"
    arc = TubePiece("arc tubes", 9.0, 9.1, 0, tubes=3, linked_in=True, fold_on_branch=True)
    g = FollowedBranch([f.pieces[0], arc, f.pieces[2]], segments=2)
    # reaching the fold needs the link in only; the passage (a theorem) needs both links
    assert g.upto(1) == "proved" and arc.evidence == "numerical" and g.evidence == "numerical"
    assert FollowedBranch([TubePiece("tubes", 10.0, 9.0, 0, tubes=5)]).evidence == "proved"
    # a "tubes" piece without a tube proves nothing
    assert TubePiece("tubes", 1.0, 1.0, 0).evidence == "numerical"


def test_prove_branch_of_an_empty_branch():
    from sagedu.continuation import Branch

    out = prove_branch(Branch(None, "L0_1"), -1)
    assert out.pieces == [] and out.evidence == "numerical" and out.to_dict()["tubes"] == 0


def test_ball_in_arc_places_a_certified_root_on_the_arclength_chain():
    """MARIONET-CRANE's IK branch through its fold in arclength tubes: a small ball around a
    tube's centre lies in that tube (the geometry of the link: a certified root in such a
    ball is the chain's point there); the same ball moved by three box widths does not."""
    from sagedu.analyses import ball_in_arc
    from sagedu.continuation import follow_arclength_tubes
    from sagedu.paper import marionet_ik

    robot, ik, u = marionet_ik()
    arc = follow_arclength_tubes(ik, u, "x", returns_to=1.196)
    assert arc.evidence == "proved" and arc.turns
    kp = arc.kp
    k = len(arc.tubes) // 2
    t = arc.tubes[k]
    mid = t.center_at(0.5 * (t.sigma_lo + t.sigma_hi))
    rad = 1e-3 * t.radii * t.scale
    found = ball_in_arc(arc, mid, rad)
    assert found is not None and abs(found - k) <= 1
    off = mid + 3 * arc.tubes[found].radii * arc.tubes[found].scale
    off[kp] = mid[kp]
    assert ball_in_arc(arc, off, rad) is None


@pytest.mark.parametrize("param", ["L0_1", "L0_5"])
def test_box_evaluator_encloses_an_fk_system_with_a_freed_length(start, param):
    """The interval kernels on COGIRO's FK system with one length an unknown (the augmented
    system of section IV's branches): at a point, the enclosures of the residual and of the
    Jacobian (its column F_p included) hold the float64 values, a few ulps wide. (Before
    issue 21 the freed length was read as 0: cable i's two Irvine rows were off by metres.)"""
    from sagedu.compiled import BoxEvaluator
    from sagedu.continuation._walk import branch_start

    name, aug, kp, y, _ = branch_start(start.system, start.u, param, -1)
    ev = BoxEvaluator(aug)
    lo, hi = ev.residual(y, y)
    F = aug.residual(y)
    assert np.all(lo <= F + 1e-9) and np.all(F - 1e-9 <= hi) and np.all(hi - lo < 1e-8)
    jlo, jhi = ev.jacobian(y, y)
    J = aug.jacobian(y)
    tol = 1e-9 * (1 + np.abs(J))
    assert np.all(jlo <= J + tol) and np.all(J - tol <= jhi)
    assert np.max(np.abs(J[:, kp])) > 0.1  # the parameter column is there


@pytest.mark.slow
def test_branch_7_of_the_study_is_proved_end_to_end():
    """COGIRO's FK solution 7 (of the study's 14, above-anchors model) as L0^1 decreases: some
    1,100 parameter tubes to 4e-12 before the fold at L0^1 = 9.68247340569..., about 30
    arclength tubes through it (linked to both sides, the certified fold inside them), some
    450 parameter tubes on the partner branch back to the starting lengths, where the
    solution reached (11, the pair partner's start) lies in the last tube: every piece
    proved (about 20 s of tubes, after the FK search)."""
    from sagedu.analyses._fk_search import fk_search
    from sagedu.memo import cached

    rob = robots.cogiro()
    sols = cached(fk_search, rob, list(COGIRO_L0), above_anchors=True)
    pose = np.array([1.36478152, 1.12220918, 5.33996982, -0.69721048, 0.66362201, 2.64710521])
    k = int(np.argmin([np.abs(np.asarray(s.state["pose"], float) - pose).max() for s in sols]))
    assert np.abs(np.asarray(sols[k].state["pose"], float) - pose).max() < 1e-6
    ends = follow_to_ends(sols, "L0_1", -1, dps=20, max_folds=1, perturb=False,
                          robot=rob.replace(suspended=False), max_tubes=8000, only=[k])
    (e,) = ends.ends
    f = e.followed
    assert e.end == "fold" and e.certified and e.returns_to is not None
    assert [p.kind for p in f.pieces] == ["tubes", "arc tubes", "tubes"]
    arc = f.pieces[1]
    assert arc.linked_in and arc.linked_out and arc.fold_on_branch
    assert f.evidence == "proved" and f.upto(1) == "proved" and f.returns == "proved"
    d = e.to_dict()
    assert d["followed"]["evidence"] == "proved" and d["partner_chain"]["evidence"] == "proved"
