"""The multistart engine of sagedu.analyses: completeness estimates, uniform rotations, seeded
chunks that give the same roots wherever they run (in-process and on a 2-worker Dask
LocalCluster bound to 127.0.0.1), merging by certificates, and Ctrl-C."""

from __future__ import annotations

import math
import os
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sagedu
import sagedu.model.robots as robots
from sagedu.analyses._coverage import StopRule, completeness
from sagedu.analyses._engine import ChunkResult, run_chunks
from sagedu.analyses._fk_search import fk_search
from sagedu.analyses._fk_starts import fk_chunk, hanging_box
from sagedu.analyses._rotations import rotation_step, sample_rotations
from sagedu.analyses._twist import twist_jacobian, twist_newton
from sagedu.errors import Interrupted, InvalidInputError
from sagedu.model._pose import rotation_matrix
from sagedu.solvers._certify import certify
from sagedu.solvers._newton import newton
from sagedu.systems._constructors import fk_system

sys.path.insert(0, os.path.join(os.path.dirname(__file__), os.pardir, "benchmarks"))
from fk_baseline import LENGTHS, Baseline, multistart, to_sagedu  # noqa: E402

#: MARIONET-CRANE lengths near those of the paper's pose (section III.A.2, rounded to cm): a
#: 6-cable FK that is fast enough for many tests
MARIONET_L0 = [13.97, 19.10, 18.39, 11.31, 8.77, 15.69]
#: The paper's pose of section III.A.2 as 6 coordinates
MARIONET_Q = np.array([1.196, 11.83, 2.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def marionet_ik():
    """MARIONET-CRANE's IK solutions at the paper's pose (the FK's exact lengths)."""
    return sagedu.ik_solutions(robots.marionet_crane(), sagedu.Pose(list(MARIONET_Q[:3])))


# ------------------------------------------------------------------ completeness


@given(st.lists(st.integers(min_value=0, max_value=50), min_size=0, max_size=30))
def test_completeness_laws(hits):
    """For any hit counts: 0 <= coverage <= 1; the Chao1 estimate is at least the number
    found; with no singleton nothing is estimated missing; coverage is 1 - f1 / N."""
    c = completeness(hits)
    assert 0.0 <= c.coverage <= 1.0
    assert c.estimated_total >= c.found == len(hits)
    f1 = sum(1 for h in hits if h == 1)
    if f1 == 0:
        assert c.estimated_missing == 0
    n = sum(hits)
    if n:
        assert c.coverage == pytest.approx(1 - f1 / n)


def test_completeness_against_hand_computation():
    """Counts (5, 4, 1, 1, 1, 2): N = 14, f1 = 3, f2 = 1; Good-Turing 1 - 3/14, bias-corrected
    Chao1 6 + 3 * 2 / (2 * 2) = 7.5 (worked by hand)."""
    c = completeness([5, 4, 1, 1, 1, 2])
    assert (c.successes, c.singletons, c.doubletons) == (14, 3, 1)
    assert c.coverage == pytest.approx(11 / 14)
    assert c.estimated_total == pytest.approx(7.5)


def test_completeness_refuses_negative_counts():
    with pytest.raises(InvalidInputError):
        completeness([3, -1])


def test_stop_rule_needs_every_condition():
    rule = StopRule(min_starts=100, min_successes=20, new_rate=0.01, missing=0.5, factor=2)
    good = completeness([30, 30])
    assert rule.done(100, good, last_new=50)
    assert not rule.done(99, good)  # too few starts
    assert not rule.done(500, completeness([5, 5]))  # too few successes
    assert not rule.done(500, completeness([30, 30, 1]))  # a singleton: 1/61 > 1%
    assert not rule.done(100, good, last_new=51)  # a discovery too recent
    assert not rule.done(500, completeness([60, 60, 2]))  # the rarest found reached twice
    assert rule.done(500, completeness([60, 60, 3]))


# ------------------------------------------------------------------ starts


def test_rotations_are_uniform_over_so3():
    """Haar measure on SO(3): the rotation angle theta has the CDF (theta - sin theta) / pi,
    and the mean rotation matrix is 0. 20000 samples: Kolmogorov-Smirnov distance below 0.015
    (the 1% critical value is 1.63 / sqrt(20000) = 0.0115; 0.015 leaves room for the seed),
    and every entry of the mean within 0.03 (5 standard deviations of sqrt(1/3 / 20000))."""
    R = sample_rotations(np.random.default_rng(7), 20000)
    np.testing.assert_allclose(R @ R.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape),
                               atol=1e-12)
    assert np.allclose(np.linalg.det(R), 1.0)
    theta = np.sort(np.arccos(np.clip((np.trace(R, axis1=1, axis2=2) - 1) / 2, -1, 1)))
    cdf = (theta - np.sin(theta)) / math.pi
    emp = np.arange(1, len(theta) + 1) / len(theta)
    assert np.max(np.abs(emp - cdf)) < 0.015
    assert np.max(np.abs(R.mean(axis=0))) < 0.03


def test_hanging_box_is_below_the_anchors_and_between_them():
    rob = robots.cogiro()
    lo, hi = hanging_box(rob, [10.0] * 8)
    assert hi[2] == pytest.approx(rob.A[:, 2].min())
    assert (lo[:2] == rob.A[:, :2].min(axis=0)).all() and (hi[:2] == rob.A[:, :2].max(axis=0)).all()
    assert lo[2] < hi[2] - 10.0


def test_a_chunk_is_a_pure_function_of_its_seed():
    """Same (seed, chunk): identical roots, bit for bit; another chunk: other starts."""
    rob = robots.marionet_crane()
    a = fk_chunk(rob, MARIONET_L0, 3, 1, 6)
    b = fk_chunk(rob, MARIONET_L0, 3, 1, 6)
    assert [s for s, _ in a.roots] == [s for s, _ in b.roots]
    for (_, u), (_, v) in zip(a.roots, b.roots, strict=True):
        np.testing.assert_array_equal(u, v)
    assert all(6 <= s < 12 for s, _ in a.roots)
    assert len(a.roots) + sum(a.rejected.values()) >= 6


# ------------------------------------------------------------------ searches


def _search(L0=MARIONET_L0, **kw):
    never = StopRule(min_starts=10**9)  # a fixed number of starts, whatever the hits
    return fk_search(robots.marionet_crane(), L0, chunk_size=10, max_starts=60,
                     stop=never, hop=False, **kw)


def test_fk_search_finds_certified_distinct_solutions_with_statistics(marionet_ik):
    """60 starts at the lengths of the first IK solution at the paper's pose: every solution
    certified, pairwise provably distinct, a residual at rounding level; the IK pose (1.196,
    11.83, 2, R = I) is among them within 1e-8 (m, rad; the FK Jacobian is moderately
    conditioned); each solution has hits and a first start; coverage and Chao1 reported."""
    sols = _search(marionet_ik[0].L0)
    assert len(sols) >= 1 and sols.starts == 60
    assert len(sols.hits) == len(sols.first_found) == len(sols)
    assert all(h >= 1 for h in sols.hits) and all(0 <= f < 60 for f in sols.first_found)
    assert 0 <= sols.coverage <= 1 and sols.estimated_total >= len(sols)
    assert min(np.max(np.abs(s.state["pose"] - MARIONET_Q)) for s in sols) < 1e-8
    for i, a in enumerate(sols):
        F = a.system.residual(a.u) / a.system.equation_scale
        assert np.max(np.abs(F)) < 1e-9
        assert a.certificate.certified
        for b in sols.solutions[i + 1:]:
            assert a.certificate.distinct_from(b.certificate)


def test_dask_local_cluster_gives_the_in_process_result():
    """The same seed and starts on a 2-worker LocalCluster (127.0.0.1): the same solutions,
    bit for bit, the same hits and first starts."""
    pytest.importorskip("dask.distributed")
    here = _search()
    there = _search(workers=2)
    assert len(here) == len(there)
    for a, b in zip(here, there, strict=True):
        np.testing.assert_array_equal(a.u, b.u)
    assert here.hits == there.hits and here.first_found == there.first_found


def test_ctrl_c_returns_the_partial_set():
    """A KeyboardInterrupt in the middle (from the progress callback, as Ctrl-C would arrive
    between chunks): Interrupted carries the solutions merged so far, marked partial."""
    calls = []

    def progress(sols):
        calls.append(sols.starts)
        if len(calls) == 3:
            raise KeyboardInterrupt

    with pytest.raises(Interrupted) as info:
        _search(progress=progress)
    part = info.value.partial
    assert part.partial and part.stopped == "interrupted" and part.starts == 30


def test_run_chunks_stops_on_the_rule_and_refuses_bad_sizes():
    merged = []

    def chunk(seed, k, size):
        return ChunkResult(k, roots=[(k * size, np.zeros(1))])

    state = run_chunks(chunk, (), merged.append, seed=0, chunk_size=5, max_starts=100,
                       stop=lambda starts: starts >= 15)
    assert [r.chunk for r in merged] == [0, 1, 2] and state["starts"] == 15
    # issue 18: the stop is said as what it is, a stopping rule (no "completeness")
    assert state["stopped"] == "stopping rule met" and state["by_rule"]
    state = run_chunks(chunk, (), merged.append, seed=0, chunk_size=5, max_starts=100,
                       stop=lambda starts: "no new root" if starts >= 10 else "")
    assert state["stopped"] == "no new root" and state["starts"] == 10
    state = run_chunks(chunk, (), merged.append, seed=0, chunk_size=5, max_starts=12,
                       stop=lambda starts: False)
    assert state["stopped"] == "max_starts = 12 reached" and not state["by_rule"]
    with pytest.raises(InvalidInputError):
        run_chunks(chunk, (), merged.append, seed=0, chunk_size=0, max_starts=10,
                   stop=lambda s: False)


def test_fk_of_each_marionet_ik_solution_finds_its_pose(marionet_ik):
    """Benchmark item of the FK-search issue, as a test: at the lengths of each of
    MARIONET-CRANE's two IK solutions at the paper's pose, 200 starts of the search (a fixed
    budget: this test also runs on the slow numpy fallback) find that IK pose within 1e-8."""
    rob = robots.marionet_crane()
    assert len(marionet_ik) == 2
    for s in marionet_ik:
        sols = fk_search(rob, s.L0, hop=False, max_starts=200, chunk_size=20,
                         stop=StopRule(min_starts=10**9))
        assert min(np.max(np.abs(f.state["pose"] - MARIONET_Q)) for f in sols) < 1e-8


# ------------------------------------------------------------------ large rotations


def _quarter_turned(robot):
    """``robot`` with its platform frame turned a quarter turn about y: ``b' = Ry(-pi/2) b =
    (-b_z, b_y, b_x)``, exact (a signed permutation of the data as written). The state of
    ``robot`` at rotation R is the state of the new robot at ``R Ry(pi/2)``."""
    def turn(v):
        v = np.asarray(v, dtype=object)
        return np.stack([-v[..., 2], v[..., 1], v[..., 0]], axis=-1)

    return robot.replace(B=turn(robot.exact["B"]),
                         center_of_mass=turn(robot.exact["center_of_mass"]))


def test_twist_steps_are_regular_at_the_gimbal_lock(marionet_ik):
    """MARIONET-CRANE with its platform frame turned a quarter turn about y: the FK state of
    the first IK solution at the paper's pose has pitch = pi/2 exactly, where roll-pitch-yaw
    coordinates fail (the pose Jacobian loses rank: roll and yaw turn about the same axis,
    smallest singular value below 1e-12 of the largest). The twist Jacobian there is that of
    the original robot at R = I (the same physical state, the twist in the world frame; to
    1e-9 relative), regular; and twist_newton from 5 cm and 0.1 rad off (a start whose angles
    straddle the lock) returns to it (rotation matrices within 1e-9)."""
    rob = robots.marionet_crane()
    s = marionet_ik[0]
    turned = _quarter_turned(rob)
    fk0, fk1 = fk_system(rob, s.L0), fk_system(turned, s.L0)
    u0 = fk0.pack(q=MARIONET_Q, Fx=s.Fx, Fz=s.Fz, alpha=s.alpha)
    u1 = fk1.pack(q=np.r_[MARIONET_Q[:3], 0.0, math.pi / 2, 0.0], Fx=s.Fx, Fz=s.Fz,
                  alpha=s.alpha)
    assert np.max(np.abs(fk1.residual(u1) / fk1.equation_scale)) < 1e-9
    scaled = fk1.equation_scale[:, None]
    sv_pose = np.linalg.svd(fk1.jacobian(u1) / scaled, compute_uv=False)
    assert sv_pose[-1] < 1e-12 * sv_pose[0]
    J1, J0 = twist_jacobian(fk1, u1), fk0.jacobian(u0, wrt="twist")
    assert np.max(np.abs(J1 - J0)) < 1e-9 * np.max(np.abs(J0))
    sv = np.linalg.svd(J1 / scaled, compute_uv=False)
    assert sv[-1] > 1e-6 * sv[0]
    start = u1.copy()
    start[:6] = rotation_step(u1[:6], [0.05, -0.03, 0.04, 0.06, 0.05, -0.06])
    v, ok = twist_newton(fk1, start)
    assert ok
    np.testing.assert_allclose(rotation_matrix(*v[3:6]), rotation_matrix(*u1[3:6]), atol=1e-9)
    np.testing.assert_allclose(v[:3], MARIONET_Q[:3], atol=1e-9)


def test_a_flipped_platform_is_found_and_certified():
    """COGIRO at the minimum-norm lengths of the FK-search issue (IK at (1, 0, 2), R = I):
    50 starts of the search find a solution with the platform upside down (R_33 < 0: turned
    by more than 90 degrees), certified; the independent numpy formulation of the FK
    (benchmarks/fk_baseline.py: its own catenary and statics, the cable planes from the pose)
    has a residual below 1e-9 there (scaled, rows in m and in units of the weight)."""
    L0 = LENGTHS["min-norm"]
    sols = fk_search(robots.cogiro(), L0, max_starts=50, chunk_size=25, hop=False,
                     stop=StopRule(min_starts=10**9))
    flipped = [f for f in sols if rotation_matrix(*f.state["pose"][3:])[2, 2] < 0]
    assert flipped
    base = Baseline.of(robots.cogiro(), L0)
    for f in flipped:
        assert f.certificate.certified
        q = f.state["pose"]
        F = base.residual(q[None, :3], rotation_matrix(*q[3:])[None], f.Fx[None], f.Fz[None])
        assert np.max(np.abs(F)) < 1e-9


def test_baseline_solutions_are_certified_and_have_attachments_above_anchors():
    """The independent baseline's solutions at the minimum-norm lengths (300 starts) are
    genuine: sagedu's certificate holds for each on the same equations with the suspended
    check lifted (Robot.replace(suspended=False)); and some of them have an attachment above
    its anchor, the region the paper's suspended model excludes (section II) and the reason
    a search of the preset robot does not return them."""
    rob = robots.cogiro().replace(suspended=False)
    L0 = LENGTHS["min-norm"]
    sols, _ = multistart(rob, L0, 300, seed=1)
    assert len(sols) >= 3
    above = 0
    for s in sols:
        system, u = to_sagedu(rob, L0, s)
        res = newton(system, u)
        assert res.converged and certify(system, res.u).certified
        _, d, _, _ = Baseline.of(rob, L0).geometry(s["c"][None], s["R"][None])
        above += bool((d[0, :, 2] > 0).any())
    assert above >= 1


@pytest.mark.slow
def test_default_search_finds_every_baseline_solution():
    """COGIRO at the minimum-norm lengths with attachments above anchors allowed: every
    solution of the independent baseline (2000 starts) is provably (same_root of the
    certificates) among those of sagedu's default search."""
    rob = robots.cogiro().replace(suspended=False)
    L0 = LENGTHS["min-norm"]
    found = fk_search(robots.cogiro(), L0, above_anchors=True)
    sols, _ = multistart(rob, L0, 2000, seed=2)
    assert len(sols) >= 10
    for s in sols:
        system, u = to_sagedu(rob, L0, s)
        v = newton(system, system.canonical(newton(system, u).u)).u
        # a uniqueness ball far larger than the existence balls proves that the other
        # certificate, computed from other floats, encloses the same root
        cert = certify(system, v, domain_factor=1e6)
        assert any(cert.same_root(f.certificate) for f in found)


def test_fk_search_says_its_evidence_region_and_budget(marionet_ik):
    """Issue 18: the multistart's solutions are each "proved"; its "no other solution" is
    "searched" with the box and SO(3) of its starts and its budget; the hit statistics are
    stated as the one fact they rest on (f1), and a stop by the rule says the rule."""
    import json

    sols = _search(marionet_ik[0].L0)
    d = json.loads(json.dumps(sols.to_dict()))
    assert d["evidence"] == "searched" and {s["evidence"] for s in d["solutions"]} == {"proved"}
    assert d["region"]["kind"] == "FK" and "SO(3)" in d["region"]["starts"]
    lo, hi = hanging_box(robots.marionet_crane(), marionet_ik[0].L0)
    assert d["region"]["box"] == [lo.tolist(), hi.tolist()]
    assert d["budget"]["max_starts"] == 60 and d["budget"]["stopping_rule"]["rule"] == "StopRule"
    assert [s["hits"] for s in d["solutions"]] == sols.hits
    f1 = d["hit_statistics"]["singletons"]
    assert d["hit_statistics"]["summary"] == completeness(sols.hits).summary()
    assert (f1 == 0) == d["hit_statistics"]["summary"].startswith("no solution reached")
    assert d["coverage"] == sols.coverage and d["estimated_total"] == sols.estimated_total
    ruled = fk_search(robots.marionet_crane(), marionet_ik[0].L0, chunk_size=10,
                      max_starts=200, hop=False,
                      stop=StopRule(min_starts=20, min_successes=5, factor=1.5, min_hits=2))
    assert ruled.stopped_by_rule and ruled.stopped.startswith("stopping rule met")
