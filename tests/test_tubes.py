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


def test_paper_mode_is_the_default():
    system, u = marionet_solution(0)
    b = sagedu.follow_certified(system, u, "x", step=1e-4, max_points=3)
    assert len(b.points) == 3
    with pytest.raises(sagedu.InvalidInputError):
        sagedu.follow_certified(system, u, "x", mode="other")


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
