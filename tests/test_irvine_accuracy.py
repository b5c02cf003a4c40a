"""Accuracy of eq. 2 and of its partials at high tension (issue 11, item 4).

COGIRO's FK branches reach horizontal forces of 1e5 to 5e6 N, where eq. 2 as printed is a
difference of two terms of size ``|F| / w`` (~7e5 m) whose result is a few metres, and every
partial again such a difference. The kernels are generated from
:func:`sagedu.model._symbolic.irvine_stable_expressions`; here they are compared, in float64, with
eq. 2 **as printed**, evaluated at 60 digits by mpmath from the exact float inputs, and
differentiated by :func:`mpmath.diff` (an independent path: no sagedu code).

The bound. An algorithm whose every operation rounds once, and that has no cancellation
beyond what the function itself has, returns ``f(x (1 + delta))`` with ``|delta|`` a few
units of roundoff ``eps`` for each input ``x``: its relative error is at most a few ``eps``
times the componentwise condition number of ``f``,
``kappa = sum_i |x_i df/dx_i| / |f|`` over the inputs ``Fx, Fz, L0, EA, w``. The test asserts
``|got - f| <= C eps (1 + kappa) |f|`` with ``C = 64``. One partial has a cancellation of its
own that is not about tension: ``dx/dFx = L0/EA + (A - S)/w`` with ``A`` the asinh
difference and ``S`` the sine difference, both ~``w L0 / |F|`` and equal to leading order for
a near-horizontal cable; its ``kappa`` gets the condition of that sum,
``(L0/EA + (A + S)/w) / |dx/dFx|`` (at most about ``1 / sin(theta)^2`` and ``EA / |F|``),
which is small at high tension. The printed formula, for comparison, has errors of order
``eps |F| / (w L0)``: it fails this bound by factors of 1e2-1e3 at 1e7 N (asserted below).
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sagedu.model._symbolic as symbolic
from sagedu.model.robots import CABLE_EA, CABLE_MU
from sagedu.numbers._backend import FLOAT

EPS = float(np.finfo(float).eps)
C = 64
G = 9.81
KEYS = ((0,), (1,), (0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2))


def _printed(Fx, Fz, L0, EA, w):
    """Eq. 2 as printed (paper, REFERENCE.md section 1), at the working precision."""
    x = Fx * L0 / EA + Fx / w * (mpmath.asinh(Fz / Fx) - mpmath.asinh((Fz - w * L0) / Fx))
    z = (Fz * L0 / EA - w * L0**2 / (2 * EA)
         + (mpmath.sqrt(Fx**2 + Fz**2) - mpmath.sqrt(Fx**2 + (Fz - w * L0) ** 2)) / w)
    return x, z


def reference(Fx, Fz, L0, EA, w, dps=60):
    """``key -> (value, kappa)`` for ``x, z`` and the six partials in ``(Fx, Fz, L0)``.

    The printed formula at ``dps`` digits loses at most ~8 digits over the ranges below, and
    ``mpmath.diff`` works at raised precision: more than 40 correct digits remain."""
    with mpmath.workdps(dps):
        p = [mpmath.mpf(float(v)) for v in (Fx, Fz, L0, EA, w)]
        out = {}
        for row in (0, 1):
            def f(*a, row=row):
                return _printed(*a)[row]

            for col in (None, 0, 1, 2):
                base = [0] * 5
                if col is not None:
                    base[col] = 1
                val = mpmath.diff(f, p, tuple(base))
                terms = []
                for i in range(5):
                    o = list(base)
                    o[i] += 1
                    terms.append(abs(p[i] * mpmath.diff(f, p, tuple(o))))
                kappa = mpmath.fsum(terms) / abs(val)
                if (row, col) == (0, 0):
                    # the sum L0/EA + (A - S)/w of the module docstring
                    Fx_, u, L0_, EA_, w_ = p
                    v = u - w_ * L0_
                    A = mpmath.asinh(u / Fx_) - mpmath.asinh(v / Fx_)
                    S = u / mpmath.hypot(Fx_, u) - v / mpmath.hypot(Fx_, v)
                    kappa += (L0_ / EA_ + (A + S) / w_) / abs(val)
                out[(row,) if col is None else (row, col)] = (val, kappa)
        return out


def computed(Fx, Fz, L0, EA, w):
    k0, k1 = symbolic.irvine_kernel(0), symbolic.irvine_kernel(1)
    got = dict(zip(k0.pattern, k0(FLOAT, Fx, Fz, L0, EA, w), strict=True))
    got.update(zip(k1.pattern, k1(FLOAT, Fx, Fz, L0, EA, w), strict=True))
    return got


def excess(got, ref):
    """``key -> error / (C eps (1 + kappa))`` (``<= 1`` means within the bound)."""
    out = {}
    for key in got:
        val, kappa = ref[key]
        err = abs(mpmath.mpf(float(got[key])) - val) / abs(val)
        out[key] = float(err / (C * EPS * (1 + kappa)))
    return out


W_COGIRO = CABLE_MU * G


@pytest.mark.parametrize("Fx", [1.0, 1e2, 1e4, 1e5, 1e6, 5e6, 1e7])
@pytest.mark.parametrize("slope", [-1e3, -3.0, -0.5, -1e-3, 0.0, 1e-3, 0.4, 2.5, 1e3])
def test_kernels_within_a_few_ulps_times_kappa_cogiro_cable(Fx, slope):
    """The COGIRO cable (EA, mu of the preset), 12.5 m, ``Fz = slope Fx``: taut and slack,
    near-horizontal and near-vertical, from 1 N to 1e7 N."""
    args = (Fx, slope * Fx, 12.5, CABLE_EA, W_COGIRO)
    bad = {k: e for k, e in excess(computed(*args), reference(*args)).items() if e > 1}
    assert not bad, f"beyond {C} eps (1 + kappa): {bad}"


@settings(max_examples=60)
@given(log_Fx=st.floats(0, 7), log_slope=st.floats(-3, 3), sign=st.sampled_from([-1, 1]),
       L0=st.floats(0.5, 30), log_EA=st.floats(4, 8), mu=st.floats(0.01, 1.0))
def test_kernels_within_a_few_ulps_times_kappa_any_cable(log_Fx, log_slope, sign, L0, log_EA,
                                                        mu):
    """The same law for any cable and any force direction in the ranges of the strategy."""
    Fx = 10.0**log_Fx
    args = (Fx, sign * 10.0**log_slope * Fx, L0, 10.0**log_EA, mu * G)
    bad = {k: e for k, e in excess(computed(*args), reference(*args)).items() if e > 1}
    assert not bad, f"beyond {C} eps (1 + kappa): {bad}"


def test_printed_formula_fails_the_bound_at_high_tension():
    """The check has teeth: eq. 2 and its partial ``dx/dFz = (Fx/w)(1/r1 - 1/r2)`` as printed,
    in float64, at 1e7 N on the COGIRO cable, are far beyond the bound that the kernels meet
    (``x`` and ``z`` are mostly elastic stretch at this tension, which hides part of the loss;
    the partial has no elastic term and shows all of it)."""
    Fx, Fz, L0, EA, w = 1e7, 2.5e7, 12.5, CABLE_EA, W_COGIRO
    x, z = _printed_float(Fx, Fz, L0, EA, w)
    r1, r2 = np.hypot(Fx, Fz), np.hypot(Fx, Fz - w * L0)
    x_Fz = Fx / w * (1 / r1 - 1 / r2)
    ex = excess({(0,): x, (1,): z, (0, 1): x_Fz}, reference(Fx, Fz, L0, EA, w))
    assert ex[(0, 1)] > 1e3 and ex[(0,)] > 1e2, ex


def _printed_float(Fx, Fz, L0, EA, w):
    x = Fx * L0 / EA + Fx / w * (np.arcsinh(Fz / Fx) - np.arcsinh((Fz - w * L0) / Fx))
    z = (Fz * L0 / EA - w * L0**2 / (2 * EA)
         + (np.sqrt(Fx**2 + Fz**2) - np.sqrt(Fx**2 + (Fz - w * L0) ** 2)) / w)
    return x, z


@settings(max_examples=200)
@given(log_Fx=st.floats(0, 7), slope=st.floats(-1e3, 1e3), L0=st.floats(0.5, 30))
def test_flexibility_is_positive_definite_at_any_tension(log_Fx, slope, L0):
    """The flexibility ``d(x, z)/d(Fx, Fz)`` of eq. 2 is symmetric positive definite for
    ``Fx > 0`` (REFERENCE.md section 1); the float64 kernel keeps its diagonal positive and
    its two off-diagonal entries identical at any tension (the printed form, at 1e7 N, can
    round ``dz/dFz`` to the wrong side of ``L0/EA``)."""
    Fx = 10.0**log_Fx
    got = computed(Fx, slope * Fx, L0, CABLE_EA, W_COGIRO)
    assert got[(0, 0)] > 0 and got[(1, 1)] > L0 / CABLE_EA
    assert got[(0, 1)] == got[(1, 0)]


def test_kernel_cache_key_follows_the_expressions():
    """The kernels' cache key is the text of :mod:`sagedu.model._symbolic`: the stable form is part
    of it, so no cached kernel of the printed form can be loaded."""
    import inspect

    key = symbolic.irvine_kernel(1).kernel.key
    assert inspect.getsource(symbolic.irvine_stable_expressions) in key
    assert inspect.getsource(symbolic.stable_form) in key


@pytest.mark.parametrize("Fx", [1.0, 1e4, 1e7])
def test_balls_contain_the_reference_and_stay_narrow_at_high_tension(Fx):
    """In ball arithmetic (arb, 53 bits) the same kernels enclose the 60-digit value and their
    radius stays a few ulps at any tension (eq. 2 as printed gave radii of 1e-9 at 1e7 N:
    what a certified continuation step must beat)."""
    flint = pytest.importorskip("flint")
    from sagedu.numbers._backend import get_backend

    AR = get_backend("arb")
    args = (Fx, 2.5 * Fx, 12.5, CABLE_EA, W_COGIRO)
    balls = [np.array([flint.arb(v)], dtype=object) for v in args[:3]]
    k0, k1 = symbolic.irvine_kernel(0), symbolic.irvine_kernel(1)
    got = dict(zip(k0.pattern, (b[0] for b in k0(AR, *balls, flint.arb(args[3]),
                                                   flint.arb(args[4]))), strict=True))
    got.update(zip(k1.pattern, (b[0] for b in k1(AR, *balls, flint.arb(args[3]),
                                                  flint.arb(args[4]))), strict=True))
    ref = reference(*args)
    for key, ball in got.items():
        val = ref[key][0]
        with mpmath.workdps(60):
            mid = mpmath.ldexp(*(int(t) for t in ball.mid().man_exp()))
            rad = mpmath.ldexp(*(int(t) for t in ball.rad().man_exp()))
            assert abs(mid - val) <= rad, key  # exact midpoint and radius of the ball
        assert float(ball.rad()) <= 1e-13 * abs(float(val)), (key, ball)


@settings(max_examples=40)
@given(log_Fx=st.floats(3, 7), slope=st.floats(-3, 3), L0=st.floats(0.5, 30),
       jit_on=st.booleans())
def test_cable_inverse_at_high_tension_is_as_accurate_as_its_conditioning(log_Fx, slope, L0,
                                                                         jit_on):
    """:func:`sagedu.cable_forces` (numpy and compiled paths) inverts eq. 2 at 1e3-1e7 N to
    the accuracy its conditioning allows: the endpoint, computed at 60 digits from exact
    forces and rounded to float64, is inverted with a residual at most ``tol = 1e-15`` of
    ``|x| + |z| + L0`` (plus the endpoint's own rounding), so the forces' error is at most
    ``||K^-1||_inf (2 tol + 2 eps) (|x| + |z| + L0)`` with ``K`` the flexibility
    ``d(x, z)/d(Fx, Fz)`` at 60 digits (times 4 for the rounding of the partials)."""
    import sagedu.compiled._jit as jit
    from sagedu.model._cable import cable_forces

    Fx = 10.0**log_Fx
    Fz = slope * Fx
    ref = reference(Fx, Fz, L0, CABLE_EA, W_COGIRO)
    x, z = float(ref[(0,)][0]), float(ref[(1,)][0])
    with mpmath.workdps(60):
        K = mpmath.matrix([[ref[(0, 0)][0], ref[(0, 1)][0]], [ref[(1, 0)][0], ref[(1, 1)][0]]])
        Kinv = K**-1
        norm = max(abs(Kinv[i, 0]) + abs(Kinv[i, 1]) for i in range(2))
    scale = abs(x) + abs(z) + L0
    bound = 4 * float(norm) * (2e-15 + 2 * EPS) * scale
    with jit.use(jit_on):
        gFx, gFz = cable_forces(x, z, L0, CABLE_EA, CABLE_MU)
    assert abs(gFx - Fx) <= bound and abs(gFz - Fz) <= bound, (gFx - Fx, gFz - Fz, bound)
