"""The multistart engine of sagedu.search: completeness estimates, uniform rotations, seeded
chunks that give the same roots wherever they run (in-process and on a 2-worker Dask
LocalCluster bound to 127.0.0.1), merging by certificates, and Ctrl-C."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import sagedu
from sagedu import robots
from sagedu.errors import Interrupted, InvalidInputError
from sagedu.search import (
    ChunkResult,
    StopRule,
    completeness,
    fk_chunk,
    fk_search,
    hanging_box,
    run_chunks,
    sample_rotations,
)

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
    assert state["stopped"] == "completeness estimate reached"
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
