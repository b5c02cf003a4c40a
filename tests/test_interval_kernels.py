"""The compiled interval kernels (``sagedu.compiled``'s interval room) on MARIONET-CRANE's IK
system along x (the augmented system of ``follow_tubes``): on random boxes around points of
the branch, the enclosures contain the 40-digit values of the residual and the Jacobian at
sampled points of the box, and python-flint's enclosures' midpoints; their widths are
comparable to arb's (printed ratio)."""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from _helpers_solvers import marionet_solution

from sagedu.compiled._interval import BoxEvaluator, arb_interval
from sagedu.continuation._walk import branch_start
from sagedu.numbers._backend import get_backend
from sagedu.solvers._certify import arb_precision

MP = get_backend("mpmath")
ARB = get_backend("arb")


@pytest.fixture(scope="module")
def setup():
    system, u = marionet_solution(0)
    _, aug, kp, y, _ = branch_start(system, u, "x", 1)
    return aug, y, BoxEvaluator(aug, jit=True)


def _boxes(aug, y, rng, k=4):
    s = aug.unknown_scale(y)
    for rel in (1e-9, 1e-6, 1e-4)[:k]:
        c = y + rel * s * rng.uniform(-1, 1, len(y))
        rad = rel * s * rng.uniform(0.1, 1, len(y))
        yield c - rad, c + rad


def test_enclosures_contain_40_digit_values(setup):
    """At 5 sampled points of each of 3 boxes (relative widths 1e-9 to 1e-4), the residual and
    Jacobian computed at 40 digits (mpmath, the robot's data as written) lie in the
    compiled enclosures."""
    aug, y, ev = setup
    rng = np.random.default_rng(1)
    for lo, hi in _boxes(aug, y, rng):
        Flo, Fhi = ev.residual(lo, hi)
        Jlo, Jhi = ev.jacobian(lo, hi)
        assert np.isfinite(Flo).all() and np.isfinite(Jhi).all()
        for _ in range(5):
            x = lo + (hi - lo) * rng.uniform(0, 1, len(y))
            x = np.minimum(np.maximum(x, lo), hi)
            with mpmath.workdps(40):
                F = aug.residual(MP.asarray(x), MP)
                J = aug.jacobian(MP.asarray(x), MP)
                for i, f in enumerate(F):
                    assert mpmath.mpf(Flo[i]) <= f <= mpmath.mpf(Fhi[i])
                for (i, k), v in np.ndenumerate(J):
                    assert mpmath.mpf(Jlo[i, k]) <= v <= mpmath.mpf(Jhi[i, k])


def test_enclosures_contain_arb_midpoints_and_compare_in_width(setup):
    """python-flint's enclosure of the residual and Jacobian over the same box (balls of the
    box, 128 bits): its midpoints lie in the compiled enclosures, and the compiled widths
    are within a factor 100 of arb's (both naive interval evaluations of the same
    expressions; the ratio is printed)."""
    import flint

    aug, y, ev = setup
    rng = np.random.default_rng(2)
    ratios = []
    for lo, hi in list(_boxes(aug, y, rng))[1:]:
        Flo, Fhi = ev.residual(lo, hi)
        Jlo, Jhi = ev.jacobian(lo, hi)
        with arb_precision(128):
            box = ARB.asarray([flint.arb(0.5 * a + 0.5 * b, 0.5 * (b - a) * (1 + 1e-15))
                               for a, b in zip(lo, hi, strict=True)])
            Fb = aug.residual(box, ARB)
            Jb = aug.jacobian(box, ARB)
        for i, f in enumerate(Fb):
            f = flint.arb(f)
            m = float(f.mid())
            assert Flo[i] <= m <= Fhi[i]
            a, b = arb_interval(f)
            if b - a > 0:
                ratios.append((Fhi[i] - Flo[i]) / (b - a))
        for (i, k), v in np.ndenumerate(Jb):
            v = flint.arb(v)
            m = float(v.mid())
            assert Jlo[i, k] <= m <= Jhi[i, k]
            a, b = arb_interval(v)
            if b - a > 1e-300:
                ratios.append((Jhi[i, k] - Jlo[i, k]) / (b - a))
    ratios = np.array(ratios)
    print(f"compiled/arb width ratio: median {np.median(ratios):.3g}, max {ratios.max():.3g}")
    assert np.median(ratios) < 10 and ratios.max() < 100


def test_python_path_gives_the_same_enclosures(setup):
    """Without numba (``SAGEDU_JIT=0``) the same generated interval source runs as Python:
    identical enclosures (same operations, same rounding)."""
    aug, y, ev = setup
    py = BoxEvaluator(aug, jit=False)
    lo, hi = next(_boxes(aug, y, np.random.default_rng(3), 2))
    for a, b in zip(ev.jacobian(lo, hi), py.jacobian(lo, hi), strict=True):
        assert np.array_equal(a, b)
    for a, b in zip(ev.hessian(lo, hi)[2:], py.hessian(lo, hi)[2:], strict=True):
        assert np.array_equal(a, b)


def test_interval_elementary_functions():
    """The outward-rounded elementary functions contain the 40-digit values at their ends and
    inside (sin and cos across a maximum and a minimum too)."""
    import sagedu.compiled._interval_ops as ops

    rng = np.random.default_rng(4)
    cases = [("sqrt", 0.3, 2.0), ("asinh", -3.0, 5.0), ("sin", 1.2, 1.9), ("sin", 4.5, 4.9),
             ("cos", -0.2, 0.3), ("cos", 3.0, 3.3), ("log1p", -0.5, 3.0), ("exp", -2.0, 1.0)]
    for name, a, b in cases:
        lo, hi = getattr(ops, "i_" + name)((a, b))
        for x in [a, b, *rng.uniform(a, b, 20)]:
            with mpmath.workdps(40):
                v = getattr(mpmath, name)(mpmath.mpf(x))
                assert mpmath.mpf(lo) <= v <= mpmath.mpf(hi), (name, x)
    assert ops.i_sin((1.2, 1.9))[1] == 1.0 and ops.i_cos((3.0, 3.3))[0] == -1.0
    assert np.isnan(ops.i_div((1.0, 1.0), (-1.0, 1.0))[0])
