"""All-solutions searches (``sagedu.ik_solutions``, ``sagedu.fk_solutions``) on
MARIONET-CRANE at the pose of paper section III.A.2, ``(1.196, 11.83, 2)``, ``R = I``.

The paper finds 2 IK solutions there (with its 25 m length limit); without a limit the
search must find at least 4, two of them with a cable longer than 190 m (the issue's
statement). Every returned solution is checked here independently of sagedu's kinematics:
eq. 2 at 80 digits (``conftest.irvine_reference``) and the static equations (eq. 4) written
out in the test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from _helpers_solvers import MARIONET_POSE, marionet, marionet_ik
from conftest import irvine_reference

import sagedu


def independent_ik_residual(robot, q, L0, Fx, Fz):
    """``(E_I, E_s)`` scaled by 1 m and by the weight, without sagedu's kinematics.

    Geometry: ``B_i = p + R (B_i^platform - com)``, ``d_i = B_i - A_i``; the cable plane's
    horizontal axis ``u_i = d_i,xy / |d_i,xy|``; eq. 2 at 80 digits must give
    ``(|d_i,xy|, d_i,z)``. Statics (eq. 4): the cables pull the platform with
    ``-(Fx_i u_i, Fz_i)``, gravity is ``(0, 0, -m g)``, moments about the centre of mass.
    """
    q = np.asarray(q, dtype=float)
    R = sagedu.model._pose.rotation_matrix(*q[3:])
    r = (robot.B - robot.center_of_mass) @ R.T
    d = q[:3] + r - robot.A
    xr = np.hypot(d[:, 0], d[:, 1])
    out = []
    for i in range(robot.n):
        x, z = irvine_reference(Fx[i], Fz[i], L0[i], robot.EA[i], robot.mu[i], g=robot.g)
        out += [float(x - xr[i]), float(z - d[i, 2])]
    u = np.stack([d[:, 0] / xr, d[:, 1] / xr, np.zeros(robot.n)], axis=1)
    Fa = -(Fx[:, None] * u + Fz[:, None] * np.array([0.0, 0.0, 1.0]))
    force = Fa.sum(axis=0) + np.array([0.0, 0.0, -robot.weight])
    moment = np.cross(r, Fa).sum(axis=0)
    return np.array(out), np.concatenate([force, moment]) / robot.weight


def _check_solution_set(robot, sols, max_length):
    """Checks shared by every IK search: certified, residuals (sagedu's and the
    independent one), Fx > 0, the length limit, pairwise distinctness, the report."""
    assert sols.starts > 0 and sols.stopped
    assert sols.seconds > 0
    assert len(sols.history) == len(sols)
    pose = sagedu.Pose(list(MARIONET_POSE))
    for s in sols:
        assert s.certificate.certified
        assert s.certificate.existence_radius < 1e-10
        st = s.state
        np.testing.assert_allclose(st["pose"], [*MARIONET_POSE, 0, 0, 0], atol=0)
        res = sagedu.ik_residual(robot, pose, st["L0"], st["Fx"], st["Fz"])
        scaled = np.abs(res) / s.system.equation_scale
        assert scaled.max() < 1e-9, scaled
        geo, stat = independent_ik_residual(robot, st["pose"], st["L0"], st["Fx"], st["Fz"])
        # float solutions: 1e-9 m on the Irvine rows, 1e-9 of the weight on the statics
        assert np.abs(geo).max() < 1e-9 and np.abs(stat).max() < 1e-9, (geo, stat)
        assert (st["Fx"] > 0).all()
        assert (st["L0"] > 0).all()
        if max_length is not None:
            assert (st["L0"] <= max_length).all()
    for i, a in enumerate(sols):
        for b in sols.solutions[i + 1:]:
            assert a.certificate.distinct_from(b.certificate)
            assert b.certificate.distinct_from(a.certificate)
            # and independently: far apart compared with the certified radii
            sa = a.system.unknown_scale(a.u)
            assert np.max(np.abs(a.u - b.u) / sa) > 1e-6


def _check_four_without_limit(sols):
    robot = marionet()
    _check_solution_set(robot, sols, None)
    assert len(sols) >= 4, (len(sols), sols.rejected, sols.stopped)
    long = [s for s in sols if s.L0.max() > 190.0]
    assert len(long) >= 2, [s.L0.max() for s in sols]


def test_ik_without_length_limit_finds_four_fast():
    """``max_length = inf``, seed 0, ``patience = 30``: at least 4 certified,
    pairwise-distinct IK solutions, two of which have a cable longer than 190 m (very slack
    cables). (With ``patience = 30`` seeds 1 and 2 stop after 3 solutions: the 193 m one
    needs more starts; the tests below run the documented default search.)"""
    _check_four_without_limit(marionet_ik(max_length=math.inf, seed=0))


def test_ik_default_search_finds_four():
    """The documented default search (``patience = 150``), seed 0: the 4 solutions, with the
    starts it used reported (172 here: the last new solution comes at start 22)."""
    sols = sagedu.ik_solutions(marionet(), sagedu.Pose(list(MARIONET_POSE)),
                               max_length=math.inf, seed=0)
    _check_four_without_limit(sols)
    assert sols.starts > 150 and "150 consecutive" in sols.stopped


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_ik_without_length_limit_finds_four(seed):
    """The same for other seeds (seed 1 finds the rarest solution only at start 105)."""
    sols = sagedu.ik_solutions(marionet(), sagedu.Pose(list(MARIONET_POSE)),
                               max_length=math.inf, seed=seed)
    _check_four_without_limit(sols)


def test_batched_reduced_ik_is_one_start_at_a_time():
    """``reduced_ik`` on a batch of 24 random starts gives, start by start, the result of
    running it on that start alone (same end point to 1e-12, same failures): the batch
    only shares numpy's per-call cost."""
    robot = marionet()
    system = sagedu.ik_system(robot, sagedu.Pose(list(MARIONET_POSE)))
    d, _ = sagedu.model._kinematics.cable_geometry(robot, system.q)
    chord = np.linalg.norm(d, axis=1)
    rng = np.random.default_rng(7)
    starts = chord * (1 + 10.0 ** rng.uniform(-4, math.log10(60), (24, robot.n)))
    batch = sagedu.analyses._ik_search.reduced_ik(system, starts)
    alone = [sagedu.analyses._ik_search.reduced_ik(system, s) for s in starts]
    assert sum(u is not None for u in alone) >= 12  # enough successes to compare
    for b, a in zip(batch, alone, strict=True):
        assert (a is None) == (b is None)
        if a is not None:
            assert np.max(np.abs(a - b) / np.maximum(np.abs(a), 1.0)) < 1e-12


def test_ik_with_robot_length_limit_finds_two():
    """With the robot's own limit (25 m), exactly the paper's 2 IK solutions (section
    III.A.2: "At this pose we have 2 IK solutions"); they share the short cables 1, 2, 4
    and 5 to within a centimetre (the two branches meet at the fold nearby) and differ in
    cables 3 and 6."""
    robot = marionet()
    assert robot.max_length == 25.0
    sols = marionet_ik()
    _check_solution_set(robot, sols, 25.0)
    assert len(sols) == 2, (len(sols), sols.rejected)
    a, b = sols[0].L0, sols[1].L0
    np.testing.assert_allclose(a[[0, 1, 3, 4]], b[[0, 1, 3, 4]], atol=1e-2)
    assert np.abs(a - b)[[2, 5]].min() > 1.0


@pytest.mark.slow
def test_ik_search_is_reproducible():
    """The same seed gives the same solutions (the search is seeded; slow: a second
    search)."""
    robot = marionet()
    again = sagedu.ik_solutions(robot, sagedu.Pose(list(MARIONET_POSE)), seed=0, patience=30)
    first = marionet_ik()
    assert len(again) == len(first)
    for s, t in zip(again, first, strict=True):
        np.testing.assert_array_equal(s.u, t.u)


def test_fk_of_ik_lengths_contains_the_pose():
    """FK at the lengths of IK solution 0 (15 starts, patience 10): one of the certified
    solutions is the original pose ``(1.196, 11.83, 2, 0, 0, 0)`` within 1e-8 (m, rad),
    with the IK's forces. 1e-8: the lengths are float64 and the FK Jacobian is moderately
    conditioned; any other FK solution is at least centimetres away."""
    robot = marionet()
    ik = marionet_ik()[0]
    L0 = ik.L0
    sols = sagedu.fk_solutions(robot, L0, max_starts=15, patience=10)
    assert sols.starts > 0 and sols.stopped
    assert len(sols) >= 1
    target = np.array([*MARIONET_POSE, 0.0, 0.0, 0.0])
    dist = [np.max(np.abs(s.state["pose"] - target)) for s in sols]
    k = int(np.argmin(dist))
    assert dist[k] < 1e-8, dist
    s = sols[k]
    assert s.certificate.certified
    np.testing.assert_allclose(s.Fx, ik.Fx, rtol=1e-6)
    np.testing.assert_allclose(s.Fz, ik.Fz, rtol=1e-6, atol=1e-6)
    np.testing.assert_array_equal(s.state["L0"], L0)
    for i, a in enumerate(sols):
        st = a.state
        res = sagedu.fk_residual(robot, L0, st["pose"], st["Fx"], st["Fz"], st["alpha"])
        assert np.max(np.abs(res) / a.system.equation_scale) < 1e-9
        assert (st["Fx"] > 0).all()
        for b in sols.solutions[i + 1:]:
            assert a.certificate.distinct_from(b.certificate)


def test_reduced_fk_returns_to_the_ik_pose():
    """``reduced_fk`` at the lengths of IK solution 0, started 5 cm and 0.05 rad away from
    the IK pose: the end point (after the full Newton) is the IK pose within 1e-8, and every
    iterate it returns satisfies eq. 2 and eq. 3 exactly (only the statics were solved for),
    so its E_I and E_alpha rows are at rounding level before any full Newton."""
    robot = marionet()
    ik = marionet_ik()[0]
    target = sagedu.fk_system(robot, ik.L0)
    q_ik = np.array([*MARIONET_POSE, 0.0, 0.0, 0.0])
    q0 = q_ik + np.array([0.05, -0.05, 0.05, 0.05, -0.05, 0.05])
    u = sagedu.analyses._fk_starts.reduced_fk(target, q0)
    assert u is not None
    F = target.residual(u) / target.equation_scale
    assert np.max(np.abs(F[:3 * robot.n])) < 1e-12
    assert np.max(np.abs(F[3 * robot.n:])) < 1e-6
    res = sagedu.newton(target, u)
    assert res.converged
    assert np.max(np.abs(target.state(res.u)["pose"] - q_ik)) < 1e-8


def test_reduced_fk_refuses_a_pose_above_the_anchors():
    """A start with the platform above an anchor is outside the model: None, not a result."""
    robot = marionet()
    target = sagedu.fk_system(robot, marionet_ik()[0].L0)
    q0 = np.array([1.196, 11.83, 50.0, 0.0, 0.0, 0.0])
    assert sagedu.analyses._fk_starts.reduced_fk(target, q0) is None


def test_cogiro_fk_finds_a_second_solution():
    """COGIRO at the lengths of its IK at (1, 0, 2), R = I (paper section IV.A; the paper,
    with its own cable data, reports 50 FK solutions): within 30 starts the search finds the
    IK pose itself and a second, certified solution in which four cables are taut
    (Fx > 500 N) and four sag (Fx < 10 N), the kind of configuration the paper describes
    for its FK solutions ("4 extremely taught cables while the 4 others are sagging").
    Each is checked against eq. 2 at 80 digits and the statics written out in this file."""
    robot = sagedu.model.robots.cogiro()
    q_ik = np.array([1.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    ik = sagedu.ik_solutions(robot, sagedu.Pose(q_ik[:3]), patience=30, max_length=math.inf)
    L0 = min(ik, key=lambda s: float(np.max(s.L0))).L0
    sols = sagedu.fk_solutions(robot, L0, max_starts=30, patience=30)
    assert len(sols) >= 2, (sols.rejected, sols.stopped)
    poses = [s.state["pose"] for s in sols]
    assert min(np.max(np.abs(q - q_ik)) for q in poses) < 1e-8
    split = [s for s in sols if np.sum(s.Fx > 500) == 4 and np.sum(s.Fx < 10) == 4]
    assert split, [np.round(s.Fx, 1) for s in sols]
    for s in sols:
        st = s.state
        assert s.certificate.certified
        geo, stat = independent_ik_residual(robot, st["pose"], L0, st["Fx"], st["Fz"])
        assert np.abs(geo).max() < 1e-9 and np.abs(stat).max() < 1e-9, (geo, stat)


# ------------------------------------------------------------------ issue 18: merging, evidence


def _cert(x, existence=1e-3, uniqueness=2e-3):
    """A hand-made certificate of a 2-unknown root at ``(x, 0)``, scales 1: only the radii
    and the centre matter to the comparisons."""
    from sagedu.solvers._certify import Certificate

    return Certificate(True, 1.0, 1e-9, 1.0, 1e-9, existence, uniqueness, 1.0,
                       np.array([1.0, 1.0]), 3, np.array([x, 0.0]), "h <= 1/2")


def test_merging_is_proved_or_recorded_as_numerical():
    """Issue 18, merging: a certified root is the kept one only when proved
    (:meth:`Certificate.same_root`, either way round); proved distinct, it is new; neither
    (existence boxes that meet, neither inside the other's uniqueness box: 1.5e-3 apart with
    radii 1e-3 and 2e-3) it is merged as before but the identity is recorded with evidence
    "numerical" (the old code took "not proved distinct" for "the same root")."""
    from sagedu.analyses._solutions import Solution, SolutionSet, identify

    kept = [Solution(np.zeros(2), None, _cert(0.0))]
    assert identify(_cert(0.5e-3), kept) == (0, "proved")  # 0.5e-3 + 1e-3 <= 2e-3
    assert identify(_cert(5e-3), kept) == (-1, None)  # disjoint boxes
    assert identify(_cert(1.5e-3), kept) == (0, "numerical")
    # same_root one way only (a small existence box inside a large uniqueness box)
    assert identify(_cert(0.5e-3, existence=1e-4, uniqueness=1e-4), kept) == (0, "proved")
    sols = SolutionSet(solutions=list(kept))
    assert not sols.add(Solution(np.zeros(2), None, _cert(0.5e-3)), start=3)
    assert sols.unproved_identities == []
    assert not sols.add(Solution(np.zeros(2), None, _cert(1.5e-3)), start=7)
    assert sols.unproved_identities == [{"start": 7, "solution": 0, "evidence": "numerical"}]
    assert sols.add(Solution(np.zeros(2), None, _cert(5e-3))) and len(sols) == 2


def test_solution_and_set_say_their_evidence():
    """Issue 18: every solution is "proved" (certified on the robot as written), the set's
    "no other solution" is "searched", with the region of its starts and its budget; the keys
    the CLI printed stay."""
    import json

    sols = sagedu.ik_solutions(marionet(), sagedu.Pose(list(MARIONET_POSE)), max_starts=4,
                               time_limit=600)
    d = json.loads(json.dumps(sols.to_dict()))
    assert d["evidence"] == "searched" and all(s["evidence"] == "proved"
                                               for s in d["solutions"])
    assert [s.evidence for s in sols] == ["proved"] * len(sols)
    for key in ("solutions", "singular_solutions", "singular_starts", "starts", "seconds",
                "stopped", "partial"):
        assert key in d
    assert d["budget"]["max_starts"] == 4 and d["budget"]["time_limit"] == 600
    assert d["budget"]["stopping_rule"] == {"rule": "Patience", "patience": 150}
    assert d["region"]["kind"] == "IK" and d["region"]["max_length"] == 25.0
    assert "searched" in d["statement"] and "4 starts" in d["statement"]


def test_quick_fk_search_is_fk_search_with_the_quick_options():
    """Issue 18, one FK search: fk_solutions is fk_search with homotopy starts and patience,
    the same roots bit for bit; and the homotopy starts refuse Dask (they share state)."""
    from sagedu.analyses import HomotopyStarts, Patience
    from sagedu.errors import InvalidInputError

    robot = marionet()
    L0 = marionet_ik()[0].L0
    a = sagedu.fk_solutions(robot, L0, max_starts=8, patience=8, seed=3)
    b = sagedu.fk_search(robot, L0, max_starts=8, stop=Patience(8), seed=3, hop=False,
                         starts=HomotopyStarts())
    assert len(a) == len(b) >= 1 and a.starts == b.starts == 8
    for s, t in zip(a, b, strict=True):
        np.testing.assert_array_equal(s.u, t.u)
    assert a.hits == [] and a.to_dict()["region"]["starts"].startswith("homotopy")
    with pytest.raises(InvalidInputError):
        sagedu.fk_search(robot, L0, starts="homotopy", workers=2)
    with pytest.raises(InvalidInputError):
        sagedu.fk_search(robot, L0, starts="somewhere")
