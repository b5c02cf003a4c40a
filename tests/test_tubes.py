"""Certified path tracking with tubes (``sagedu.continuation``): every step proved for all parameter
values in it, consecutive tubes linked. Checked against 40-digit roots recomputed
independently (mpmath Newton at sampled parameter values), on MARIONET-CRANE as written."""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from _helpers_solvers import marionet_solution, mp_newton

import sagedu
from sagedu.continuation._tubes import follow_tubes


@pytest.fixture(scope="module")
def tubes():
    system, u = marionet_solution(0)
    return system, follow_tubes(system, u, "x", step=1e-6, max_points=12)


def test_tubes_are_contiguous_and_proved(tubes):
    """12 steps, contiguous in x (each tube starts where the previous ended), each with its
    Krawczyk image strictly inside its box."""
    _, tb = tubes
    assert tb.steps == 12 and len(tb.tubes) == 12
    assert tb.tubes[0].p_lo == pytest.approx(1.196, abs=1e-15)
    for a, b in zip(tb.tubes, tb.tubes[1:], strict=False):
        assert a.p_hi == b.p_lo
    for t in tb.tubes:
        assert 0 < t.width < t.radius
    assert tb.reached == tb.tubes[-1].p_hi


def test_tubes_contain_the_roots(tubes):
    """At the two ends and the middle of every step, the root of the IK at that x (recomputed
    at 40 digits by a plain mpmath Newton from the tube's centre line, with the alpha
    unknowns of the augmented system) lies in the tube's box at that x (around its centre
    curve, :meth:`Tube.center_at`)."""
    system, tb = tubes
    aug = system.free("x")
    kp = aug.index("x")
    ucols = [k for k in range(aug.n_unknowns) if k != kp]
    for t in tb.tubes:
        pm = 0.5 * (t.p_lo + t.p_hi)
        for p in (t.p_lo, pm, t.p_hi):
            line = t.center_at(p)
            sys_p = system.with_values(x=p)
            # the system's own unknowns (L0, Fx, Fz) from the augmented ones
            names = [aug.names[k] for k in ucols]
            u = np.array([line[names.index(nm)] for nm in sys_p.names])
            root = mp_newton(sys_p, u, 40)
            with mpmath.workdps(40):
                for nm, r in zip(sys_p.names, root, strict=True):
                    j = names.index(nm)
                    c = mpmath.mpf(float(line[j]))
                    assert abs(r - c) <= mpmath.mpf(t.radius) * mpmath.mpf(float(t.scale[j]))


def test_tubes_are_the_default():
    """Issue 21, item 3: ``follow_certified`` proves tubes by default (evidence "proved");
    ``certified=False`` is the paper's scheme (a Branch of certified points, "numerical" as a
    branch); ``mode=`` still works, deprecated; the paper-only options are refused with
    tubes."""
    system, u = marionet_solution(0)
    t = sagedu.follow_certified(system, u, "x", step=1e-4, max_points=3)
    assert isinstance(t, sagedu.continuation.TubeBranch)
    assert t.evidence == "proved" and t.steps == 3 and t.to_dict()["tubes"] == 3
    b = sagedu.follow_certified(system, u, "x", step=1e-4, max_points=3, certified=False)
    assert len(b.points) == 3 and b.evidence == "numerical"
    with pytest.warns(DeprecationWarning):
        old = sagedu.follow_certified(system, u, "x", step=1e-4, max_points=3, mode="paper")
    assert len(old.points) == 3
    with pytest.warns(DeprecationWarning):
        assert sagedu.follow_certified(system, u, "x", step=1e-4, max_points=2,
                                       mode="tubes").steps == 2
    with pytest.raises(sagedu.InvalidInputError):
        sagedu.follow_certified(system, u, "x", mode="other")
    with pytest.raises(sagedu.InvalidInputError):
        sagedu.follow_certified(system, u, "x", dps=30)
    arc = sagedu.follow_certified(system, u, "x", through_folds=True, max_folds=1)
    assert isinstance(arc, sagedu.continuation.ArcTubeBranch)
    assert arc.evidence == "proved" and arc.end == "folds" and arc.turns[0].evidence == "proved"


@pytest.mark.slow
def test_tubes_reach_the_fold():
    """From x = 1.196 to the fold (x* = 1.19895104362426953539...): the proved tubes get
    within 1e-6 of it, and never beyond it (past the fold there is no root near the branch:
    a tube there would be a false theorem). Contiguous all the way."""
    from _helpers_solvers import marionet_fold

    system, u = marionet_solution(0)
    tb = follow_tubes(system, u, "x", step=1e-6, min_step=1e-13, max_points=20_000)
    x_fold = marionet_fold().value
    assert tb.stopped == "close to a singularity"
    assert tb.reached < x_fold
    assert x_fold - tb.reached < 1e-6
    for a, b in zip(tb.tubes, tb.tubes[1:], strict=False):
        assert a.p_hi == b.p_lo


# ------------------------------------------------------------------ compiled interval kernels
def _recheck(aug, tube, shift=None, p=None, p1=None, link=None):
    """The compiled test again over a tube's step, from its own centre curve (``shift``: a
    tampered centre, scaled units)."""
    from sagedu.compiled._interval import BoxEvaluator
    from sagedu.continuation import parametric_krawczyk

    kp = aug.index("x")
    ucols = [k for k in range(aug.n_unknowns) if k != kp]
    p = tube.p_lo if p is None else p
    p1 = tube.p_hi if p1 is None else p1
    pm = 0.5 * (p + p1)
    ym = np.zeros(aug.n_unknowns)
    ym[kp] = pm
    ym[ucols] = tube.center_at(pm)
    if shift is not None:
        ym[ucols] = ym[ucols] + shift * tube.scale
    s = tube.scale
    M = np.linalg.inv(aug.jacobian(ym)[:, ucols] * s)
    J = aug.jacobian(ym)
    t = np.linalg.solve(J[:, ucols], -J[:, kp])
    return parametric_krawczyk(BoxEvaluator(aug), ym, s, M, t, kp, ucols, p, p1, pm, link)


@pytest.fixture(scope="module")
def grown_tubes():
    """Compiled tubes whose steps have grown (the default kernels): 30 steps from 1e-6."""
    system, u = marionet_solution(0)
    return system, follow_tubes(system, u, "x", step=1e-6, max_points=30)


def test_compiled_tubes_grow_and_contain_40_digit_points(grown_tubes):
    """The steps grow (contraction well below 1) to more than 1e-5; at 3 random parameter
    values inside each of 5 steps, the 40-digit root lies in the tube's box (its radius per
    unknown, ``radii``)."""
    system, tb = grown_tubes
    assert tb.steps == 30
    assert max(t.p_hi - t.p_lo for t in tb.tubes) > 1e-5
    aug = system.free("x")
    kp = aug.index("x")
    names = [aug.names[k] for k in range(aug.n_unknowns) if k != kp]
    rng = np.random.default_rng(5)
    for t in tb.tubes[-5:]:
        assert t.width < t.radius and t.contraction < 1
        for p in rng.uniform(t.p_lo, t.p_hi, 3):
            sys_p = system.with_values(x=float(p))
            line = t.center_at(float(p))
            u = np.array([line[names.index(nm)] for nm in sys_p.names])
            root = mp_newton(sys_p, u, 40)
            with mpmath.workdps(40):
                for nm, r in zip(sys_p.names, root, strict=True):
                    j = names.index(nm)
                    assert abs(r - mpmath.mpf(float(line[j]))) <= \
                        mpmath.mpf(float(t.radii[j])) * mpmath.mpf(float(t.scale[j]))


def test_a_tampered_step_fails(grown_tubes):
    """The test passes again from a tube's own centre; with the centre moved by 20 box radii
    in one unknown (the box then lies beside the true branch) it fails, and so does a step
    that runs past the fold (x* = 1.19895...: no root there), and so does the link when the
    previous tube's end enclosure is moved off the branch."""
    system, tb = grown_tubes
    aug = system.free("x")
    t = tb.tubes[-1]
    assert _recheck(aug, t) is not None
    for j in (0, 7, 20):
        shift = np.zeros(len(t.scale))
        shift[j] = 20 * t.radius
        assert _recheck(aug, t, shift) is None
    assert _recheck(aug, t, p1=1.1995) is None
    # the link: the previous tube's end enclosure must lie in this box at p_lo
    prev = tb.tubes[-2]
    end_prev = _recheck(aug, prev)[3]
    assert _recheck(aug, t, link=end_prev) is not None
    moved = (end_prev[0] + 20 * t.radius * t.scale, end_prev[1])
    assert _recheck(aug, t, link=moved) is None


def test_compiled_and_arb_agree_on_a_sample_of_steps():
    """The arb reference accepts 6 steps; the compiled test accepts the same steps, from the
    same centres."""
    system, u = marionet_solution(0)
    ref = follow_tubes(system, u, "x", step=2e-6, max_points=6, kernels="arb")
    assert ref.steps == 6
    aug = system.free("x")
    for t in ref.tubes:
        got = _recheck(aug, t)
        assert got is not None
        assert got[1] <= got[0].max() and got[2] < 1


def test_kernels_is_checked():
    system, u = marionet_solution(0)
    with pytest.raises(sagedu.InvalidInputError):
        follow_tubes(system, u, "x", kernels="gpu")


def test_compiled_tubes_reach_the_fold_in_few_tubes():
    """Issue 21, item 1: from x = 1.196 the compiled tubes get within 1e-9 of the fold
    (x* = 1.19895104362426953539..., located and certified at 40 digits), never beyond it,
    contiguous, in at most twice as many tubes as the float pseudo-arclength continuation
    has steps up to the fold as :func:`sagedu.paper.marionet_branches` sets it up (arclength
    steps 0.005 to 0.02; measured: 64 tubes against 47 steps, under a second)."""
    from _helpers_solvers import marionet_fold

    system, u = marionet_solution(0)
    tb = follow_tubes(system, u, "x", step=1e-6, min_step=1e-13, max_points=2_000)
    x_fold = float(marionet_fold().value)
    assert tb.stopped == "close to a singularity"
    assert tb.reached < x_fold and x_fold - tb.reached < 1e-9
    assert tb.tubes[-1].p_hi == tb.reached
    for a, b in zip(tb.tubes, tb.tubes[1:], strict=False):
        assert a.p_hi == b.p_lo
    branch = sagedu.follow_arclength(system, u, "x", h=0.005, h_max=0.02, max_folds=1,
                                     bounds=(1.10, 1.30))
    float_steps = branch.folds[0].index
    assert tb.steps <= 2 * float_steps
