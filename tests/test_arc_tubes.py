"""Proved tubes in pseudo-arclength, through folds (issue 21, item 2 and its Tests):
``sagedu.continuation.follow_arclength_tubes`` / ``follow_curve_tubes``.

* a constructed curve whose two branches pass within 1e-6 of each other: the float
  pseudo-arclength continuation (the package's own corrector) jumps to the other branch, the
  tubes do not;
* MARIONET-CRANE's branch 1 through its fold x* = 1.19895104362... (section III.A.2) and back
  to x = 1.196: 40-digit points of the curve, recomputed independently at sampled arclength
  values, lie in the tubes (the fold's tube included); the certified fold and solution 2 lie
  in the chain (the partner is the same curve, proved);
* a tampered tube (its box shrunk beside the true curve) fails: the 40-digit point is not in
  it, and the Krawczyk test from a moved centre does not pass.
"""

from __future__ import annotations

import dataclasses

import mpmath
import numpy as np
import pytest
from _helpers_solvers import marionet_fold, marionet_solution

import sagedu
from sagedu.compiled._interval import arb_interval
from sagedu.continuation import (
    bordered_tangent,
    check_tube,
    correct,
    follow_arclength_tubes,
    follow_curve_tubes,
)
from sagedu.continuation._arc_tubes import _quad_range
from sagedu.numbers._backend import MPMATH

# ------------------------------------------------------------------ two branches 8e-7 apart

#: u^2 - p^2 = EPS^2: the branches u = +-sqrt(p^2 + EPS^2) are 2 EPS = 8e-7 apart at p = 0
#: (below the 1e-6 of the issue's test), each turning by 90 degrees within a few EPS there.
EPS = 4e-7


class Hyperbola:
    """The curve ``F(u, p) = u^2 - p^2 - EPS^2 = 0`` in ``y = (u, p)``: float64 residual and
    Jacobian, and its residual in ball arithmetic (``bk`` the arb backend)."""

    names = ("u", "p")
    n_unknowns = 2

    def residual(self, y, bk=None):
        if bk is not None:  # arb: exact floats, the operations enclosed
            import flint

            return np.array([y[0] * y[0] - y[1] * y[1] - flint.arb(EPS) ** 2], dtype=object)
        return np.array([y[0] ** 2 - y[1] ** 2 - EPS ** 2])

    def jacobian(self, y):
        return np.array([[2 * y[0], -2 * y[1]]])

    def unknown_scale(self, y):
        return np.ones(2)


class HyperbolaBoxes:
    """Enclosures over boxes (the interface of :class:`sagedu.compiled.BoxEvaluator`), in arb
    ball arithmetic: ``BoxEvaluator`` evaluates the robot's kernels only, so this constructed
    curve uses the arb path."""

    @staticmethod
    def _ball(lo, hi):
        import flint

        return flint.arb(lo) + (flint.arb(hi) - flint.arb(lo)) * flint.arb(0.5, 0.5)

    def residual(self, lo, hi):
        import flint

        with flint.ctx.workprec(128):
            u, p = self._ball(lo[0], hi[0]), self._ball(lo[1], hi[1])
            e = arb_interval(u ** 2 - p ** 2 - flint.arb(EPS) ** 2)
        return np.array([e[0]]), np.array([e[1]])

    def jacobian(self, lo, hi):
        import flint

        with flint.ctx.workprec(128):
            ends = [arb_interval(2 * self._ball(lo[0], hi[0])),
                    arb_interval(-2 * self._ball(lo[1], hi[1]))]
        return np.array([[ends[0][0], ends[1][0]]]), np.array([[ends[0][1], ends[1][1]]])

    def hessian(self, lo, hi):
        # F_uu = 2, F_pp = -2 (one entry per symmetric pair, as BoxEvaluator lists them)
        return (np.array([0, 0]), np.array([[0, 0], [1, 1]]), np.array([2.0, -2.0]),
                np.array([2.0, -2.0]))


def _float_arclength(curve, y, t, h, steps):
    """Float pseudo-arclength with the package's corrector (``continuation.correct``) and
    tangent, fixed step ``h``: the float continuation, nothing proved."""
    path = [y]
    for _ in range(steps):
        c = correct(curve.residual, y + h * t, t, jacobian=curve.jacobian)
        assert c.converged
        y = c.z
        t = bordered_tangent(curve.jacobian(y), t)
        path.append(y)
    return np.array(path)


def test_float_continuation_jumps_where_the_tubes_do_not():
    """From (u, p) = (sqrt(0.02^2 + EPS^2), -0.02) on the upper branch, p increasing: the float
    continuation with steps 0.01 passes the corner and lands on the lower branch (u < 0 for
    p > 0: the other branch, 8e-7 away at p = 0); the proved tubes (same first and largest
    step) turn with the upper branch, shrinking to the branches' gap there, and end on it
    (u > 0), every tube's box strictly above u = 0, linked: one branch."""
    curve = Hyperbola()
    y0 = np.array([np.sqrt(0.02 ** 2 + EPS ** 2), -0.02])
    t0 = np.array([-1.0, 1.0]) / np.sqrt(2.0)
    path = _float_arclength(curve, y0, t0, 0.01, 5)
    assert path[-1][1] > 0.01 and path[-1][0] < 0  # jumped: u = -sqrt(p^2 + EPS^2)
    assert abs(path[-1][0] + np.hypot(path[-1][1], EPS)) < 1e-12

    arc = follow_curve_tubes(curve, y0, 1, HyperbolaBoxes(), step=0.01, max_step=0.01,
                             bounds=(-1.0, 0.02), turn_step=None)
    assert arc.evidence == "proved" and arc.end == "range", arc.stopped
    assert not arc.turns  # p increases along the upper branch: no fold
    m, r = arc.tubes[-1].end
    assert m[1] - r[1] > 0.01 and m[0] - r[0] > 0.01  # the end: p > 0, u > 0, proved
    for tube in arc.tubes:
        # the box's u-range over the tube (centre curve +- radius): above 0 everywhere
        pm = 0.5 * (tube.sigma_lo + tube.sigma_hi)
        (_, _), (lo_u, _) = _quad_range(tube.center[0], tube.tangent[0], tube.curvature[0],
                                        tube.sigma_lo - pm, tube.sigma_hi - pm,
                                        tube.radii[0] * tube.scale[0])
        assert lo_u > 0, tube
    # around the corner the tubes are of the gap's size (the walk halved its steps there)
    assert min(t.sigma_hi - t.sigma_lo for t in arc.tubes) < 1e-5
    for a, b in zip(arc.tubes, arc.tubes[1:], strict=False):
        # linked: each tube starts from the previous one's end enclosure
        assert np.array_equal(b.start[0], a.end[0]) and np.array_equal(b.start[1], a.end[1])
    # the tubes contain the true upper branch at sampled points (exact: u = sqrt(p^2 + EPS^2)
    # on the hyperplane of sigma, solved at 40 digits)
    for tube in arc.tubes[:: max(1, len(arc.tubes) // 12)]:
        for f in (1e-3, 0.5, 1 - 1e-3):  # inside the tube's range (its ends are shared)
            sigma = tube.sigma_lo + f * (tube.sigma_hi - tube.sigma_lo)
            y = _mp_curve_point(lambda w: [w[0] ** 2 - w[1] ** 2 - mpmath.mpf(EPS) ** 2],
                                lambda w: [[2 * w[0], -2 * w[1]]], tube, sigma)
            assert y[0] > 0 and tube.contains(y)


# ------------------------------------------------------------------ MARIONET-CRANE's fold


def _mp_curve_point(F, J, tube, sigma, dps=40, iterations=6):
    """The curve's point on the tube's hyperplane ``direction . (y - origin) = sigma`` by a
    plain mpmath Newton at ``dps`` digits from the tube's centre there (independent of the
    tubes' interval code)."""
    with mpmath.workdps(dps + 10):
        a = [mpmath.mpf(float(x)) for x in tube.direction]
        o = [mpmath.mpf(float(x)) for x in tube.origin]
        w = [mpmath.mpf(float(x)) for x in tube.center_at(float(sigma))]
        sig = mpmath.mpf(float(sigma))
        for _ in range(iterations):
            G = list(F(w)) + [mpmath.fsum(ai * (wi - oi) for ai, wi, oi in zip(a, w, o,
                                                                              strict=True))
                              - sig]
            A = [list(row) for row in J(w)] + [a]
            d = mpmath.lu_solve(mpmath.matrix(A), mpmath.matrix([-g for g in G]))
            w = [w[i] + d[i] for i in range(len(w))]
        return np.array(w, dtype=object)


@pytest.fixture(scope="module")
def marionet_arc():
    """MARIONET-CRANE's IK solution 1 at the paper's pose, followed in x through its fold and
    back to x = 1.196 (about a second)."""
    system, u = marionet_solution(0)
    arc = follow_arclength_tubes(system, u, "x", returns_to=1.196)
    return system, arc


def test_arclength_tubes_pass_the_fold_and_return(marionet_arc):
    """The chain is proved, passes one turn of x (a maximum, proved inside tubes, its value
    enclosed within 1e-8 around the 40-digit fold x* = 1.19895104362...), comes back to
    x = 1.196 ("returned"), and its tubes are contiguous in arclength; the certified fold
    (Moore-Spence, 40 digits) lies in the turn's tube, solution 1 in the first tube and
    solution 2 in a tube after the turn: the two IK solutions are one curve, proved."""
    system, arc = marionet_arc
    assert arc.evidence == "proved" and arc.end == "returned", arc.stopped
    assert [t.kind for t in arc.turns] == ["max"] and arc.turns[0].evidence == "proved"
    fold = marionet_fold()
    x_star = fold.value
    lo, hi = arc.turns[0].value
    assert lo < x_star < hi and hi - lo < 1e-8
    assert arc.parameter_range[0] < 1.196 < arc.parameter_range[1] < x_star + 1e-4
    for a, b in zip(arc.tubes, arc.tubes[1:], strict=False):
        assert a.s_hi >= b.s_lo and b.s_lo >= a.s_lo
    turn = arc.turns[0]
    k = arc.locate(fold.y[:len(fold.aug.names)])
    assert k is not None and turn.first <= k <= turn.last
    aug = system.free("x")
    sols = sagedu.ik_solutions(system.robot, sagedu.Pose(list(sagedu.paper.MARIONET_POSE_TEXT)),
                               seed=0)
    where = []
    for s in sols:
        q, L0, Fx, Fz, al = s.system.unpack(np.asarray(s.u, dtype=float))
        where.append(arc.locate(aug.pack(q=q, L0=L0, Fx=Fx, Fz=Fz, alpha=al).astype(float)))
    assert where[0] == 0 and where[1] is not None and where[1] > turn.last


def _sampled(arc):
    """Tubes to check: the first, two before the turn, the turn's, two after, the last."""
    k = arc.turns[0].first
    idx = sorted({0, k // 2, k - 1, k, arc.turns[0].last, k + 1, (k + len(arc.tubes)) // 2,
                  len(arc.tubes) - 1})
    return [i for i in idx if 0 <= i < len(arc.tubes)]


def _aug_mp(aug):
    return (lambda w: aug.residual(np.array(w, dtype=object), MPMATH),
            lambda w: aug.jacobian(np.array(w, dtype=object), MPMATH).tolist())


def test_arclength_tubes_contain_40_digit_points(marionet_arc):
    """At 2 random arclength values inside each of 8 sampled tubes (the fold's tube included), the
    curve's point recomputed at 40 digits lies in the tube's box there; near the fold its x
    is within the turn's enclosure of the maximum."""
    system, arc = marionet_arc
    aug = system.free("x")
    F, J = _aug_mp(aug)
    kp = arc.kp
    rng = np.random.default_rng(21)
    for i in _sampled(arc):
        tube = arc.tubes[i]
        for sigma in rng.uniform(tube.sigma_lo, tube.sigma_hi, 2):
            y = _mp_curve_point(F, J, tube, sigma)
            with mpmath.workdps(40):
                res = aug.residual(y, MPMATH)
                assert max(abs(r) for r in res) < mpmath.mpf(10) ** -30
            assert tube.contains(y), (i, sigma)
            if arc.turns[0].first <= i <= arc.turns[0].last:
                assert y[kp] <= arc.turns[0].value[1]


def test_a_tampered_tube_fails(marionet_arc):
    """Every tube around the fold passes :func:`check_tube` again (its own box, not inflated,
    and its link); the fold's tube with its centre moved by 20 box radii in one unknown fails,
    and so does a copy whose box is shrunk (radii / 1e4) and moved by 5 of its new radii, so
    that it lies beside the true curve: the 40-digit point of the curve is not in it."""
    from sagedu.compiled._interval import box_evaluator

    system, arc = marionet_arc
    aug = system.free("x")
    ev = box_evaluator(aug)
    turn = arc.turns[0]
    for tube in arc.tubes[turn.first - 1:turn.last + 2]:
        assert check_tube(aug, ev, tube)
    tube = arc.tubes[turn.first]
    F, J = _aug_mp(aug)
    y = _mp_curve_point(F, J, tube, 0.5 * (tube.sigma_lo + tube.sigma_hi))
    assert tube.contains(y)
    small = tube.radii * 1e-4
    for j in (0, 7, arc.kp):
        moved = tube.center.copy()
        moved[j] += 20 * tube.radii[j] * tube.scale[j]
        assert not check_tube(aug, ev, dataclasses.replace(tube, center=moved), link=False), j
        moved = tube.center.copy()
        moved[j] += 5 * small[j] * tube.scale[j]
        bad = dataclasses.replace(tube, radii=small, center=moved)
        assert not bad.contains(y), j
        assert not check_tube(aug, ev, bad, link=False), j


def test_follow_curve_tubes_checks_its_direction():
    with pytest.raises(sagedu.InvalidInputError):
        follow_curve_tubes(Hyperbola(), np.array([1.0, 0.0]), 1, HyperbolaBoxes(), direction=0)


# ------------------------------------------------------------------ sagedu fold --pose


def test_fold_ik_form_follows_in_proved_tubes_and_fast_is_numerical(capsys):
    """Issue 21, item 3: ``sagedu fold marionet-crane --pose 1.196 11.83 2 --along x --json``
    follows both branches in proved tubes ("followed": proved, tubes, seconds), the certified
    fold inside a tube of each chain, and each branch meets the other solution after the turn
    (the partner, proved on the same curve); with ``--fast`` the float continuation
    ("numerical", no tubes), the same folds (to 1e-15: float64 of 20-digit values)."""
    import json

    from sagedu.cli import main

    argv = ["fold", "marionet-crane", "--pose", "1.196", "11.83", "2", "--along", "x",
            "--json", "--quiet", "--dps", "20"]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["folds"]) == 2 and len(data["branches"]) == 2
    for f in data["folds"]:
        fw = f["followed"]
        assert fw["evidence"] == "proved" and fw["tubes"] > 10 and fw["seconds"] > 0
        assert f["certified"] and abs(float(f["value"]) - 1.1989510436242692) < 1e-13
        assert f["in_tube"]["contained"] and f["in_tube"]["evidence"] == "proved"
        lo, hi = f["in_tube"]["turn"]["value"]
        assert lo < float(f["value"]) < hi
    partners = {b["branch"]: [p["solution"] for p in b["partners"]] for b in data["branches"]}
    assert partners == {1: [2], 2: [1]}
    assert main(argv + ["--fast"]) == 0
    fast = json.loads(capsys.readouterr().out)
    for f, g in zip(fast["folds"], data["folds"], strict=True):
        assert f["followed"]["evidence"] == "numerical" and f["followed"]["tubes"] == 0
        # the same fold (located from other points: its digits may differ in the last one)
        assert abs(float(f["value"]) - float(g["value"])) < 1e-15


def test_fk_branch_along_a_length_in_arclength_tubes():
    """An FK system with a length freed (``fk.free("L0_1")``: the length an extra unknown after
    the blocks, as section IV follows its branches): the interval kernels read that unknown
    (the enclosure of the Jacobian's L0_1 column contains its float value, and is not 0), and
    the arclength tubes prove a stretch of MARIONET-CRANE's FK branch as L0_1 decreases."""
    from sagedu.compiled._interval import box_evaluator
    from sagedu.paper import marionet_ik
    from sagedu.systems import fk_system

    robot, ik, u = marionet_ik()
    q, L0, Fx, Fz, al = ik.unpack(u)
    fk = fk_system(robot, np.asarray(L0, dtype=float))
    v = fk.pack(q=np.asarray(ik.q, dtype=float), L0=L0, Fx=Fx, Fz=Fz, alpha=al)
    aug = fk.free("L0_1")
    y = aug.pack(q=np.asarray(ik.q, dtype=float), L0=L0, Fx=Fx, Fz=Fz, alpha=al).astype(float)
    jlo, jhi = box_evaluator(aug).jacobian(y, y)
    col = aug.jacobian(y)[:, aug.index("L0_1")]
    k = aug.index("L0_1")
    assert np.all(jlo[:, k] <= col + 1e-9 * (1 + abs(col))) and \
        np.all(col - 1e-9 * (1 + abs(col)) <= jhi[:, k])
    assert np.max(np.abs(col)) > 0.1
    arc = follow_arclength_tubes(fk, v, "L0_1", direction=-1, max_tubes=15)
    assert arc.evidence == "proved" and arc.steps == 15, arc.stopped
    lo, hi = arc.parameter_range
    assert lo < float(L0[0]) - 1e-3 and hi < float(L0[0]) + 1e-6
