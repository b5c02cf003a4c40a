"""The Irvine elastic catenary (paper eq. 2): accuracy, domain, and independent checks.

References used here, all independent of sagedu's implementation:

* eq. 2 exactly as printed in REFERENCE.md section 1, evaluated at 80 digits with exact
  conversion of the float inputs (``conftest.irvine_reference``);
* the equilibrium ODE of an elastic cable integrated along its unstretched arc length;
* the analytic partials of REFERENCE.md section 1 (``conftest.irvine_partials_reference``);
* ``mpmath.diff`` and central finite differences.
"""

from __future__ import annotations

import math
import warnings

import mpmath
import numpy as np
import pytest
from conftest import (
    EPS,
    G,
    assert_rows_close,
    irvine_partials_reference,
    irvine_reference,
    mp_to_float,
    mpf,
    to_mp,
)
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import sagedu
from sagedu import InvalidInputError, IrvineSingularityError

RANGES = {"Fx": (1e-9, 1e5), "Fz": (1e-9, 1e5), "L0": (0.1, 1e3), "EA": (1e3, 1e8),
          "mu": (1e-3, 5.0)}

# ----------------------------------------------------------------------------- inputs


def log_uniform(rng, lo, hi, size=None):
    return np.exp(rng.uniform(np.log(lo), np.log(hi), size))


def random_irvine_inputs(rng, size):
    """Vectorised random inputs over the ranges of the brief.

    A third of the cases have a log-uniform ``|Fz|`` of random sign, a third ``Fz = w L0 (1 +
    delta)`` and a third ``Fz = w L0 / 2 (1 + delta)``, with ``|delta|`` log-uniform in
    [1e-16, 1e-1] and of random sign: the two places where eq. 2 as printed cancels.
    """
    Fx = log_uniform(rng, *RANGES["Fx"], size)
    L0 = log_uniform(rng, *RANGES["L0"], size)
    EA = log_uniform(rng, *RANGES["EA"], size)
    mu = log_uniform(rng, *RANGES["mu"], size)
    w = mu * G
    kind = rng.integers(0, 3, size)
    sign = rng.choice([-1.0, 1.0], size)
    delta = rng.choice([-1.0, 1.0], size) * log_uniform(rng, 1e-16, 1e-1, size)
    Fz = np.select([kind == 0, kind == 1, kind == 2],
                   [sign * log_uniform(rng, *RANGES["Fz"], size), w * L0 * (1 + delta),
                    w * L0 / 2 * (1 + delta)])
    return Fx, Fz, L0, EA, mu


def log_floats(lo, hi):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0**e)


@st.composite
def irvine_inputs(draw):
    """Hypothesis version of :func:`random_irvine_inputs` (plus ``Fz = 0``)."""
    Fx = draw(log_floats(*RANGES["Fx"]))
    L0 = draw(log_floats(*RANGES["L0"]))
    EA = draw(log_floats(*RANGES["EA"]))
    mu = draw(log_floats(*RANGES["mu"]))
    w = mu * G
    sign = draw(st.sampled_from([-1.0, 1.0]))
    delta = draw(st.sampled_from([-1.0, 1.0])) * draw(log_floats(1e-16, 1e-1))
    Fz = draw(st.one_of(
        st.just(0.0),
        log_floats(*RANGES["Fz"]).map(lambda f: sign * f),
        st.just(w * L0 * (1 + delta)),
        st.just(w * L0 / 2 * (1 + delta)),
    ))
    return Fx, Fz, L0, EA, mu


def assert_matches_reference(x, z, xr, zr, rtol, what=""):
    """``|x - xr| <= rtol |xr|`` and ``|z - zr| <= rtol (|xr| + |zr|)``, element-wise."""
    with mpmath.workdps(80):
        for k, (xi, zi, xri, zri) in enumerate(zip(np.ravel(x), np.ravel(z), np.ravel(xr),
                                                   np.ravel(zr), strict=True)):
            ex = abs(mpf(xi) - xri)
            ez = abs(mpf(zi) - zri)
            assert ex <= rtol * abs(xri), f"{what} case {k}: x = {xi}, reference {xri}"
            assert ez <= rtol * (abs(xri) + abs(zri)), f"{what} case {k}: z = {zi}, ref {zri}"


# ----------------------------------------------------------------------------- accuracy


@settings(max_examples=200)
@given(irvine_inputs())
@example((1e-9, 1e5, 1000.0, 1e8, 5.0))  # near-vertical: |Fz/Fx| = 1e14, both asinh > 0
@example((1e-9, -1e5, 0.1, 1e3, 1e-3))  # near-vertical the other way
@example((1.0, 0.5 * 0.079 * G * 25.0 * (1 + 1e-16), 25.0, 1e6, 0.079))  # Fz ~ w L0 / 2
def test_irvine_float_matches_80_digit_reference(args):
    """Float64 eq. 2 is accurate to 1e-13 over the whole input range.

    The tolerance is about 500 ulp: the cancellation-free formula of ``sagedu.model`` loses no
    digits except the rounding of a handful of operations, so a failure signals a
    cancellation that has come back (the printed formula gives O(1) errors in these cases).
    ``z`` is measured relative to ``|x| + |z|``: when ``Fz = w L0 / 2`` exactly, ``z = 0`` and
    only an error relative to the size of the endpoint is meaningful.
    """
    x, z = sagedu.irvine(*args)
    xr, zr = irvine_reference(*args)
    assert_matches_reference(x, z, xr, zr, 1e-13, str(args))


@pytest.mark.parametrize("seed", range(4))
def test_irvine_float_batch_matches_80_digit_reference(seed):
    """1000 vectorised random cases per seed (4000 in all), same tolerance and reasoning as
    :func:`test_irvine_float_matches_80_digit_reference`."""
    rng = np.random.default_rng(1000 + seed)
    args = random_irvine_inputs(rng, 1000)
    x, z = sagedu.irvine(*args)
    assert x.shape == z.shape == (1000,) and x.dtype == z.dtype == np.float64
    ref = [irvine_reference(*a) for a in zip(*args, strict=True)]
    assert_matches_reference(x, z, [r[0] for r in ref], [r[1] for r in ref], 1e-13,
                             f"seed {seed}")


def test_irvine_mpmath_40_digits_matches_80_digit_reference():
    """At ``mp.dps = 40`` the mpmath path is accurate to 1e-35 (relative, as for floats).

    300 cases with genuinely 40-digit inputs (floats times ``1 + 1e-25 u``), the
    near-cancellation ones built at 40 digits from ``w L0`` itself, ``|delta|`` down to 1e-38.
    1e-35 leaves 5 digits for rounding, as 1e-13 does in float64 (3.5 digits).
    """
    rng = np.random.default_rng(40)
    N = 300
    Fx, Fz, L0, EA, mu = random_irvine_inputs(rng, N)
    kind = rng.integers(0, 3, N)
    delta = rng.choice([-1.0, 1.0], N) * log_uniform(rng, 1e-38, 1e-1, N)
    with mpmath.workdps(40):
        jitter = [1 + mpmath.mpf(u) * mpmath.mpf("1e-25") for u in rng.uniform(-1, 1, 5 * N)]
        Fx_m, Fz_m, L0_m, EA_m, mu_m = (
            np.array([mpf(v) * jitter[k * N + i] for i, v in enumerate(a)], dtype=object)
            for k, a in enumerate((Fx, Fz, L0, EA, mu))
        )
        wl = mu_m * mpf(G) * L0_m
        one = [1 + mpf(d) for d in delta]
        Fz_m = np.array([Fz_m[i] if kind[i] == 0 else
                         (wl[i] * one[i] if kind[i] == 1 else wl[i] / 2 * one[i])
                         for i in range(N)], dtype=object)
        x, z = sagedu.irvine(Fx_m, Fz_m, L0_m, EA_m, mu_m)
        assert x.shape == (N,) and all(isinstance(v, mpmath.mpf) for v in x)
    ref = [irvine_reference(*a) for a in zip(Fx_m, Fz_m, L0_m, EA_m, mu_m, strict=True)]
    assert_matches_reference(x, z, [r[0] for r in ref], [r[1] for r in ref],
                             mpmath.mpf("1e-35"), "mp.dps=40")


def test_irvine_mpmath_scalar_gives_mpf_at_working_precision():
    """Scalar mpmath inputs give ``mpmath.mpf`` scalars carrying the working precision."""
    with mpmath.workdps(50):
        x, z = sagedu.irvine(mpmath.mpf(100), mpmath.mpf(-50), 10.0, 1e5, 0.1)
        assert isinstance(x, mpmath.mpf) and isinstance(z, mpmath.mpf)
        xr, zr = irvine_reference(100.0, -50.0, 10.0, 1e5, 0.1)
        assert abs(x - xr) < mpmath.mpf("1e-45") * abs(xr)
        assert abs(z - zr) < mpmath.mpf("1e-45") * (abs(xr) + abs(zr))


# ----------------------------------------------------------------------------- Fx = 0


@pytest.mark.parametrize("Fz", [-300.0, -1e-9, 0.0, 1.0, 0.079 * G * 10.0, 1e5])
def test_irvine_vertical_cable_gives_x_zero_without_warning(Fz):
    """``Fx = 0`` is the removable singularity: ``x`` is exactly 0, ``z`` finite and equal to
    the limit of eq. 2, and no warning (divide by zero, invalid value) is emitted."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        x, z = sagedu.irvine(0.0, Fz, 10.0, 1e5, 0.079)
        xs, zs = sagedu.irvine(np.array([0.0, 1.0, 0.0]), Fz, 10.0, 1e5, 0.079)
        with mpmath.workdps(30):
            xm, zm = sagedu.irvine(mpmath.mpf(0), mpf(Fz), 10.0, 1e5, 0.079)
    assert x == 0.0 and xs[0] == 0.0 and xs[2] == 0.0 and xm == 0
    assert np.isfinite(z) and np.isfinite(zs).all() and mpmath.isfinite(zm)
    _, zr = irvine_reference(0.0, Fz, 10.0, 1e5, 0.079)
    for zz in (z, zs[0], zs[2]):
        assert abs(zz - float(zr)) <= 1e-13 * abs(float(zr)) + 1e-300
    assert abs(zm - zr) <= mpmath.mpf("1e-25") * abs(zr) + mpmath.mpf("1e-300")
    assert xs[1] > 0


def test_irvine_jacobian_at_zero_Fx_raises_irvine_singularity():
    """The partials are unbounded at ``Fx = 0`` (paper section III, "Irvine singularity")."""
    with pytest.raises(IrvineSingularityError):
        sagedu.irvine_jacobian(0.0, -10.0, 10.0, 1e5, 0.079)
    with pytest.raises(IrvineSingularityError):
        sagedu.irvine_jacobian(np.array([1.0, 0.0]), -10.0, 10.0, 1e5, 0.079)
    with mpmath.workdps(30), pytest.raises(IrvineSingularityError):
        sagedu.irvine_jacobian(mpmath.mpf(0), -10.0, 10.0, 1e5, 0.079)


# ----------------------------------------------------------------------------- shapes


def test_irvine_broadcasts_and_matches_elementwise_calls():
    """Inputs of shapes (3, 1), (4,) and scalars broadcast to (3, 4); each element equals the
    scalar evaluation bit for bit (the same operations are applied element-wise)."""
    Fx = np.array([[1.0], [50.0], [1e3]])
    Fz = np.array([-100.0, -1.0, 3.0, 200.0])
    x, z = sagedu.irvine(Fx, Fz, 12.0, 2e5, 0.3)
    assert x.shape == z.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            xs, zs = sagedu.irvine(float(Fx[i, 0]), float(Fz[j]), 12.0, 2e5, 0.3)
            assert x[i, j] == xs and z[i, j] == zs
    L0 = np.array([[5.0, 10.0, 20.0, 40.0]] * 3)
    x2, z2 = sagedu.irvine(Fx, Fz, L0, np.full((3, 4), 2e5), [0.3, 0.3, 0.3, 0.3])
    assert x2.shape == z2.shape == (3, 4)
    xs, zs = sagedu.irvine(1.0, -1.0, 10.0, 2e5, 0.3)
    assert x2[0, 1] == xs and z2[0, 1] == zs


def test_irvine_scalars_give_scalars():
    x, z = sagedu.irvine(10.0, -5.0, 10.0, 1e5, 0.1)
    assert np.ndim(x) == 0 and np.ndim(z) == 0
    assert isinstance(x, float) and isinstance(z, float)
    J = sagedu.irvine_jacobian(10.0, -5.0, 10.0, 1e5, 0.1)
    assert J.shape == (2, 3)
    assert sagedu.irvine_jacobian(np.ones(4), -5.0, 10.0, 1e5, 0.1).shape == (4, 2, 3)


GOOD = {"Fx": 10.0, "Fz": -5.0, "L0": 10.0, "EA": 1e5, "mu": 0.1}
BAD_VALUES = [
    ("Fx", math.nan), ("Fz", math.nan), ("L0", math.nan), ("EA", math.nan), ("mu", math.nan),
    ("Fx", math.inf), ("Fz", -math.inf), ("L0", math.inf), ("EA", math.inf), ("mu", math.inf),
    ("Fx", -1e-300), ("Fx", -1.0), ("L0", 0.0), ("L0", -1.0), ("EA", 0.0), ("EA", -1e5),
    ("mu", 0.0), ("mu", -0.1), ("Fz", "abc"), ("L0", [1.0, math.nan]),
]


@pytest.mark.parametrize("func", ["irvine", "irvine_jacobian"])
@pytest.mark.parametrize(("name", "value"), BAD_VALUES)
def test_irvine_rejects_bad_input_naming_the_argument(func, name, value):
    kwargs = dict(GOOD, **{name: value})
    with pytest.raises(InvalidInputError, match=rf"\b{name}\b"):
        getattr(sagedu, func)(**kwargs)


@pytest.mark.parametrize(("name", "value"), [("Fx", math.nan), ("Fx", -1.0), ("L0", 0.0),
                                             ("Fz", math.inf), ("mu", -1.0)])
def test_irvine_rejects_bad_mpmath_input_naming_the_argument(name, value):
    with mpmath.workdps(30):
        kwargs = {k: mpmath.mpf(v) for k, v in dict(GOOD, **{name: value}).items()}
        with pytest.raises(InvalidInputError, match=rf"\b{name}\b"):
            sagedu.irvine(**kwargs)


def test_irvine_rejects_incompatible_shapes_naming_them():
    with pytest.raises(InvalidInputError, match=r"Fx.*Fz|Fz.*Fx"):
        sagedu.irvine(np.ones(2), np.ones(3), 10.0, 1e5, 0.1)
    with pytest.raises(InvalidInputError, match="L0"):
        sagedu.irvine(1.0, np.ones(3), np.ones((2, 2)), 1e5, 0.1)


def test_cable_functions_reject_bad_input():
    with pytest.raises(InvalidInputError, match="L0"):
        sagedu.cable_shape(1.0, -1.0, -2.0, 1e5, 0.1)
    with pytest.raises(InvalidInputError, match="num"):
        sagedu.cable_shape(1.0, -1.0, 2.0, 1e5, 0.1, num=1)
    with pytest.raises(InvalidInputError, match="mu"):
        sagedu.cable_ends(1.0, -1.0, 2.0, math.nan)
    with pytest.raises(InvalidInputError, match="EA"):
        sagedu.cable_forces(1.0, -1.0, 2.0, 0.0, 0.1)
    with pytest.raises(InvalidInputError, match="z"):
        sagedu.cable_forces(1.0, math.nan, 2.0, 1e5, 0.1)


# ----------------------------------------------------------------------------- ODE


def catenary_ode_endpoint(Fx, Fz, L0, EA, mu, s_eval=None):
    """Integrate the elastic cable from A to B along the unstretched arc length s.

    The tension ``T(s)`` is the force that the part of the cable beyond s (towards B) exerts
    on the part before it. At A it is the force the cable exerts on the winch, ``(Fx, Fz - w
    L0)`` (REFERENCE.md section 1); equilibrium of an element gives ``dT/ds = (0, w)``, and
    the element stretches along ``T`` by Hooke's law: ``dr/ds = (1 + |T|/EA) T/|T|``.
    State ``(x, z, Tx, Tz)``, DOP853 with rtol 1e-12.
    """
    w = mu * G

    def rhs(s, y):
        T = math.hypot(y[2], y[3])
        k = 1 / EA + 1 / T
        return [y[2] * k, y[3] * k, 0.0, w]

    scale = abs(Fx) + abs(Fz) + w * L0
    sol = solve_ivp(rhs, (0.0, L0), [0.0, 0.0, Fx, Fz - w * L0], method="DOP853", rtol=1e-12,
                    atol=[1e-14 * L0, 1e-14 * L0, 1e-14 * scale, 1e-14 * scale],
                    t_eval=s_eval, dense_output=False)
    assert sol.success
    return sol


def ode_cases(seed, count):
    """Random cables for the ODE: ``Fx / (w L0)`` log-uniform in [1e-3, 1e2] (sagging to taut),
    ``Fz / (w L0)`` uniform in [-2, 3] (B below the lowest point, vertex inside, cable rising
    to B), other data over the full ranges."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        L0 = float(log_uniform(rng, *RANGES["L0"]))
        EA = float(log_uniform(rng, *RANGES["EA"]))
        mu = float(log_uniform(rng, *RANGES["mu"]))
        w = mu * G
        out.append((float(log_uniform(rng, 1e-3, 1e2)) * w * L0,
                    float(rng.uniform(-2, 3)) * w * L0, L0, EA, mu))
    return out


@pytest.mark.parametrize("case", ode_cases(7, 25))
def test_irvine_endpoint_matches_integrated_catenary_ode(case):
    """The endpoint of the integrated cable is eq. 2's ``(x, z)``, and the tension reaching B
    is the force ``(Fx, Fz)`` (the force convention of REFERENCE.md, checked end to end).

    Tolerance 1e-10 relative to ``|x| + |z|``: DOP853's local tolerance is 1e-12 and the
    global error of an adaptive integration is typically 10-100 times its local tolerance.
    """
    Fx, Fz, L0, EA, mu = case
    sol = catenary_ode_endpoint(Fx, Fz, L0, EA, mu)
    x, z = sagedu.irvine(Fx, Fz, L0, EA, mu)
    scale = abs(x) + abs(z)
    assert abs(sol.y[0, -1] - x) <= 1e-10 * scale
    assert abs(sol.y[1, -1] - z) <= 1e-10 * scale
    assert abs(sol.y[2, -1] - Fx) <= 1e-12 * (abs(Fx) + abs(Fz))
    assert abs(sol.y[3, -1] - Fz) <= 1e-12 * (abs(Fx) + abs(Fz) + mu * G * L0)


@pytest.mark.parametrize("case", ode_cases(8, 10))
def test_cable_shape_points_follow_the_catenary_ode(case):
    """``cable_shape`` runs from A = (0, 0) at s = 0 to B = irvine endpoint at s = L0, and
    each point is the integrated cable at the same arc length (same tolerance as the
    endpoint test, 1e-10 of ``|x| + |z|``)."""
    Fx, Fz, L0, EA, mu = case
    s, xs, zs = sagedu.cable_shape(Fx, Fz, L0, EA, mu, num=21)
    assert s.shape == xs.shape == zs.shape == (21,)
    assert s[0] == 0 and s[-1] == L0, "the arc lengths must span exactly [0, L0]"
    assert np.all(np.diff(s) > 0)
    assert xs[0] == 0 and zs[0] == 0
    x, z = sagedu.irvine(Fx, Fz, L0, EA, mu)
    scale = abs(x) + abs(z)
    assert abs(xs[-1] - x) <= 1e-14 * scale and abs(zs[-1] - z) <= 1e-14 * scale
    sol = catenary_ode_endpoint(Fx, Fz, L0, EA, mu, s_eval=np.minimum(s, L0))
    np.testing.assert_allclose(sol.y[0], xs, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(sol.y[1], zs, rtol=0, atol=1e-10 * scale)


@pytest.mark.parametrize("case", ode_cases(9, 10))
def test_cable_shape_pieces_are_irvine_cables_seen_from_B(case):
    """Additivity: the piece from the point at arc length s to B is itself an Irvine cable of
    length ``L0 - s`` pulled at B by ``(Fx, Fz)``, so ``B - P(s) = irvine(Fx, Fz, L0 - s)``.

    (sagedu builds P(s) from the other piece, A to P(s), so this is not its own formula.)
    Tolerance 1e-12 of ``L0 + |x| + |z|``: the force on the piece ``A P(s)``,
    ``Fz - w (L0 - s)``, is a rounded subtraction whose error ``eps w L0`` moves the point by
    up to ``eps w L0 * dz/dFz <= 2 eps L0``.
    """
    Fx, Fz, L0, EA, mu = case
    s, xs, zs = sagedu.cable_shape(Fx, Fz, L0, EA, mu, num=11)
    xe, ze = sagedu.irvine(Fx, Fz, L0, EA, mu)
    xp, zp = sagedu.irvine(Fx, Fz, L0 - s[:-1], EA, mu)
    tol = 1e-12 * (L0 + abs(xe) + abs(ze))
    np.testing.assert_allclose(xe - xs[:-1], xp, rtol=0, atol=tol)
    np.testing.assert_allclose(ze - zs[:-1], zp, rtol=0, atol=tol)


def test_cable_shape_in_mpmath_ends_at_the_irvine_endpoint():
    with mpmath.workdps(30):
        args = [mpmath.mpf(v) for v in (20.0, -3.0, 15.0, 1e5, 0.2)]
        s, xs, zs = sagedu.cable_shape(*args, num=5)
        x, z = sagedu.irvine(*args)
        assert all(isinstance(v, mpmath.mpf) for v in (*s, *xs, *zs))
        assert s[0] == 0 and s[-1] == args[2]
        assert abs(xs[-1] - x) < mpmath.mpf("1e-27") * abs(x)
        assert abs(zs[-1] - z) < mpmath.mpf("1e-27") * (abs(x) + abs(z))


# ----------------------------------------------------------------------------- cable_ends


@st.composite
def cable_states(draw):
    L0 = draw(log_floats(*RANGES["L0"]))
    mu = draw(log_floats(*RANGES["mu"]))
    w = mu * G
    Fx = draw(log_floats(1e-6, 1e4)) * w * L0
    Fz = draw(st.sampled_from([-1.0, 1.0])) * draw(log_floats(1e-6, 1e4)) * w * L0
    return Fx, Fz, L0, mu


@settings(max_examples=200)
@given(cable_states())
def test_cable_ends_forces_and_tensions(state):
    """Forces at both ends (REFERENCE.md section 1): on the platform ``-(Fx, Fz)``, on the
    anchor ``(Fx, Fz - w L0)`` (to 4 ulp of ``|Fz| + w L0``: formed with an exact ``w L0``),
    tensions their norms (4 ulp), and ``|tension_A - tension_B| <= w L0`` (the weight is the
    only other force on the cable) up to the rounding of the two tensions, ``4 eps (tA + tB)``.

    The exact difference is ``tA - tB = w L0 (w L0 - 2 Fz) / (tA + tB)``: positive (B below A,
    ``z < 0``) when ``Fz < w L0 / 2``, negative when ``Fz > w L0 / 2``. The sign is asserted
    only when that exact difference exceeds the rounding of the tensions, ``8 eps (tA + tB)``.
    """
    Fx, Fz, L0, mu = state
    w = mu * G
    e = sagedu.cable_ends(Fx, Fz, L0, mu)
    assert e.force_on_platform_B[0] == -Fx and e.force_on_platform_B[1] == -Fz
    assert e.force_on_anchor_A[0] == Fx
    with mpmath.workdps(60):
        wl = mpf(mu) * mpf(G) * mpf(L0)
        exact = mpf(Fz) - wl
        assert abs(e.force_on_anchor_A[1] - exact) <= 4 * EPS * (abs(Fz) + w * L0)
        tA, tB = mpmath.hypot(Fx, exact), mpmath.hypot(Fx, Fz)
        dT_exact = float(wl * (wl - 2 * mpf(Fz)) / (tA + tB))
    assert e.tension_B == pytest.approx(float(tB), rel=4 * EPS)
    assert e.tension_A == pytest.approx(float(tA), rel=4 * EPS)
    dT = e.tension_A - e.tension_B
    rounding = 4 * EPS * (e.tension_A + e.tension_B)
    assert abs(dT) <= w * L0 + rounding
    assert abs(dT - dT_exact) <= rounding
    if dT_exact > 2 * rounding:
        assert dT > 0 and Fz < w * L0 / 2
        _, z = sagedu.irvine(Fx, Fz, L0, 1e6, mu)
        assert z < 0
    elif dT_exact < -2 * rounding:
        assert dT < 0


def test_cable_ends_of_a_hanging_cable_and_vectorised():
    """A cable hanging from A with its end B at the vertex (``Fz = 0``) has ``tension_A -
    tension_B`` strictly between 0 and ``w L0``; vectorised inputs give arrays."""
    e = sagedu.cable_ends(np.array([10.0, 100.0]), 0.0, 20.0, 0.5)
    w = 0.5 * G
    assert np.all(e.tension_A - e.tension_B > 0)
    assert np.all(e.tension_A - e.tension_B < w * 20.0)
    assert np.shape(e.tension_A) == (2,)


# ----------------------------------------------------------------------------- inverse


def stiffness_norm(Fx, Fz, L0, EA, mu):
    """``||K||_2`` with ``K`` the inverse of the flexibility ``d(x, z)/d(Fx, Fz)``.

    From the REFERENCE.md partials at 40 digits. The flexibility is symmetric and at least
    ``L0/EA`` times the identity, so ``||K||_2 = 1/lambda_min <= EA/L0``. At ``Fx = 0`` the
    bound ``EA/L0`` itself is used: ``z(Fz)`` of a vertical cable has kinks at ``Fz = 0`` and
    ``Fz = w L0`` where ``dz/dFz`` drops from ``L0/EA + 2/w`` to ``L0/EA``, and near a kink the
    stiffer side sets how well ``Fz`` is determined.
    """
    if Fx == 0:
        return EA / L0
    F = irvine_partials_reference(Fx, Fz, L0, EA, mu, dps=40)
    with mpmath.workdps(40):
        a, b, c = F[0, 0], F[0, 1], F[1, 1]
        lam_min = (a + c) / 2 - mpmath.sqrt(((a - c) / 2) ** 2 + b * b)
        return float(1 / lam_min)


def check_round_trip(Fx, Fz, L0, EA, mu):
    """forces -> endpoint -> cable_forces -> forces.

    The endpoint is known to about ``delta = 1e-14 (|x| + |z| + L0)`` (cable_forces' relative
    tolerance, which is at most 1e-14, plus a few ulp of evaluation), and a change ``delta``
    of the endpoint changes the forces by at most ``||K|| delta`` (``K`` the cable's stiffness):
    the recovered forces must be within ``2 ||K|| delta + 1e-12 tau`` of the originals. Since
    ``||K|| <= EA/L0`` this is also a bound relative to the tension, ``(2e-14 EA (|x| + |z| +
    L0) / L0 + 1e-12 tau)``, tight for taut cables. The endpoint of the recovered forces must
    reproduce ``(x, z)`` to ``2 delta``.
    """
    x, z = sagedu.irvine(Fx, Fz, L0, EA, mu)
    Fx2, Fz2 = sagedu.cable_forces(x, z, L0, EA, mu)
    tau = math.hypot(Fx, Fz)
    delta = 1e-14 * (abs(x) + abs(z) + L0)
    tol = 2 * stiffness_norm(Fx, Fz, L0, EA, mu) * delta + 1e-12 * tau
    err = math.hypot(Fx2 - Fx, Fz2 - Fz)
    assert err <= tol, f"forces {(Fx2, Fz2)} instead of {(Fx, Fz)} for (x, z) = {(x, z)}"
    x2, z2 = sagedu.irvine(Fx2, Fz2, L0, EA, mu)
    assert abs(x2 - x) <= 2 * delta and abs(z2 - z) <= 2 * delta
    if Fx == 0:
        assert Fx2 == 0


@st.composite
def inverse_cases(draw):
    """``Fx / (w L0)`` log-uniform in [1e-6, 1e4] (very slack to taut: at 1e4 the strain is
    up to ``w L0 1e4 / EA``), signed ``Fz / (w L0)`` likewise; one case in ten vertical."""
    L0 = draw(log_floats(*RANGES["L0"]))
    EA = draw(log_floats(*RANGES["EA"]))
    mu = draw(log_floats(*RANGES["mu"]))
    w = mu * G
    Fx = draw(st.one_of(st.just(0.0), log_floats(1e-6, 1e4).map(lambda f: f * w * L0)))
    Fz = draw(st.sampled_from([-1.0, 1.0])) * draw(log_floats(1e-6, 1e4)) * w * L0
    return Fx, Fz, L0, EA, mu


@settings(max_examples=200)
@given(inverse_cases())
@example((0.0, -3.0, 10.0, 1e5, 0.1))  # vertical, B below the cable's weight: Fz < 0
@example((0.0, 5.0, 10.0, 1e5, 0.1))  # vertical, 0 < Fz < w L0
@example((1e4 * 0.079 * G * 25, -300.0, 25.0, 1e3, 0.079))  # taut, 100 % strain
def test_cable_forces_inverts_irvine(case):
    """Round trip of :func:`check_round_trip` on random cables, taut, slack and vertical."""
    check_round_trip(*case)


def inverse_batch(seed, count):
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        L0 = float(log_uniform(rng, *RANGES["L0"]))
        EA = float(log_uniform(rng, *RANGES["EA"]))
        mu = float(log_uniform(rng, *RANGES["mu"]))
        w = mu * G
        Fx = 0.0 if k % 10 == 0 else float(log_uniform(rng, 1e-6, 1e4)) * w * L0
        Fz = float(rng.choice([-1, 1]) * log_uniform(rng, 1e-6, 1e4)) * w * L0
        out.append((Fx, Fz, L0, EA, mu))
    return out


@pytest.mark.parametrize("seed", range(2))
def test_cable_forces_inverts_irvine_seeded_batch(seed):
    """The same round trip on 500 seeded cables per seed: a deterministic sample in which
    a rare failure cannot hide behind hypothesis' randomness."""
    failures = []
    for case in inverse_batch(500 + seed, 500):
        try:
            check_round_trip(*case)
        except (AssertionError, sagedu.ConvergenceError) as exc:
            failures.append((case, type(exc).__name__))
    assert not failures, f"{len(failures)} of 500 round trips failed, e.g. {failures[:3]}"


@pytest.mark.parametrize("case", [
    (3.41390075417621e-05, -2.6219350325006635e-05, 0.4756593213725164, 328593.1225009406,
     2.0163321595201906),
    (3.502517095115858e-05, 5.0733920829491464e-05, 0.2245953634228925, 78795.91953023728,
     2.0684307866228577),
    (0.0004755017134387031, -0.0007757148818687329, 7.009677181453033, 2146112.9894348416,
     0.7247475550517373),
    (1.0795612512664528e-07, -6.477405241185524e-08, 0.9169041242896844, 6046.357880664273,
     0.003301077187255629),
    (9.81e-06, 9.81, 1.0, 1e5, 1.0),  # found by hypothesis: vertex at A, B above A
])
def test_cable_forces_near_vertical_hanging_cable(case):
    """Regression cases from the seeded batch and hypothesis: near-vertical cables with
    their lowest point at one end (``Fx / (w L0) ~ 1e-5``, and ``|Fz| ~ Fx`` or
    ``Fz = w L0``). The inverse problem is well posed there (``2 ||K|| delta / tau <= 3e-8``):
    the forces must be recovered (with a start near the answer cable_forces does converge)."""
    check_round_trip(*case)


def test_cable_forces_inverts_irvine_in_mpmath_30_digits():
    """mpmath round trip at 30 digits: forces within ``2 ||K|| delta + 1e-25 tau`` with
    ``delta = 1e-24 (|x| + |z| + L0)`` (cable_forces' default relative tolerance is at most
    ``10**(5 - dps)``, plus rounding)."""
    rng = np.random.default_rng(30)
    for _ in range(30):
        L0 = float(log_uniform(rng, *RANGES["L0"]))
        EA = float(log_uniform(rng, *RANGES["EA"]))
        mu = float(log_uniform(rng, *RANGES["mu"]))
        w = mu * G
        Fx = float(log_uniform(rng, 1e-4, 1e3)) * w * L0
        Fz = float(rng.choice([-1, 1]) * log_uniform(rng, 1e-4, 1e3)) * w * L0
        K = stiffness_norm(Fx, Fz, L0, EA, mu)
        with mpmath.workdps(30):
            m = [mpf(v) for v in (Fx, Fz, L0, EA, mu)]
            x, z = sagedu.irvine(*m)
            Fx2, Fz2 = sagedu.cable_forces(x, z, *m[2:])
            assert isinstance(Fx2, mpmath.mpf) and isinstance(Fz2, mpmath.mpf)
            delta = mpmath.mpf("1e-24") * (abs(x) + abs(z) + m[2])
            err = mpmath.hypot(Fx2 - m[0], Fz2 - m[1])
            assert err <= 2 * K * delta + mpmath.mpf("1e-25") * mpmath.hypot(m[0], m[1]), (
                Fx, Fz, L0, EA, mu)


@pytest.mark.parametrize("case", [
    (0.0, -3.0, 10.0, 1e5, 0.1),  # vertical: the monotone solve on z(Fz)
    (0.0, 5.0, 10.0, 1e5, 0.1),
    (3.0, -2.0, 10.0, 1e5, 0.1),  # with max_iter=0: the nested monotone solves alone
    (2e3, 50.0, 10.0, 1e5, 0.1),
])
def test_cable_forces_bracketed_solves_in_mpmath_30_digits(case):
    """The bracketed solves of cable_forces on mpmath numbers (the root finder it shares with
    the compiled path): forces within the bound of the test above, ``2 ||K|| delta + 1e-25
    tau``, for a vertical cable and, Newton switched off, for a slack and a taut one."""
    K = stiffness_norm(*case)
    with mpmath.workdps(30):
        m = [mpf(v) for v in case]
        x, z = sagedu.irvine(*m)
        Fx2, Fz2 = sagedu.cable_forces(x, z, *m[2:], max_iter=0)
        assert isinstance(Fx2, mpmath.mpf) and isinstance(Fz2, mpmath.mpf)
        delta = mpmath.mpf("1e-24") * (abs(x) + abs(z) + m[2])
        err = mpmath.hypot(Fx2 - m[0], Fz2 - m[1])
        assert err <= 2 * K * delta + mpmath.mpf("1e-25") * mpmath.hypot(m[0], m[1]), case


def test_cable_forces_rejects_negative_x():
    with pytest.raises(InvalidInputError, match=r"\bx\b"):
        sagedu.cable_forces(-1e-3, -5.0, 10.0, 1e5, 0.1)


# ----------------------------------------------------------------------------- scaling


@settings(max_examples=200)
@given(irvine_inputs(), st.integers(-30, 30))
def test_irvine_scaling_by_powers_of_two_is_exact(args, j):
    """REFERENCE.md section 2: ``(Fx, Fz, EA, mu) -> k (Fx, Fz, EA, mu)`` leaves ``(x, z)``
    unchanged. With ``k = 2**j`` the scaled inputs are exact and every operation of a correct
    float evaluation scales exactly, so the two results may differ only by rounding
    inside operations that do not scale (none are expected): tolerance 4 ulp."""
    Fx, Fz, L0, EA, mu = args
    k = 2.0**j
    x, z = sagedu.irvine(Fx, Fz, L0, EA, mu)
    xk, zk = sagedu.irvine(k * Fx, k * Fz, L0, k * EA, k * mu)
    assert abs(xk - x) <= 4 * EPS * abs(x)
    assert abs(zk - z) <= 4 * EPS * (abs(x) + abs(z))


@settings(max_examples=200)
@given(irvine_inputs(), log_floats(1e-3, 1e3))
def test_irvine_scaling_law_for_any_factor(args, k):
    """Scaling by any k: the only difference allowed is what the rounding of the scaled
    inputs (relative 1 ulp each) implies, plus the accuracy of both evaluations.

    The input sensitivity is ``S = |Fx x_Fx| + |Fz x_Fz| + |EA x_EA| + |mu x_mu|`` (same for
    z); by Euler's identity for the degree-0 homogeneity,
    ``mu x_mu = -(Fx x_Fx + Fz x_Fz + EA x_EA)``, so ``S <= 2 (|Fx x_Fx| + |Fz x_Fz| +
    |EA x_EA|)`` with ``EA x_EA = -Fx L0 / EA``, ``EA z_EA = -(Fz - w L0 / 2) L0 / EA``.
    Tolerance ``2e-13 (|x| + |z|) + 4 eps S``.
    """
    Fx, Fz, L0, EA, mu = args
    x, z = sagedu.irvine(Fx, Fz, L0, EA, mu)
    xk, zk = sagedu.irvine(k * Fx, k * Fz, L0, k * EA, k * mu)
    P = irvine_partials_reference(Fx, Fz, L0, EA, mu, dps=40)
    w = mu * G
    Sx = 2 * (abs(Fx * float(P[0, 0])) + abs(Fz * float(P[0, 1])) + abs(Fx * L0 / EA))
    Sz = 2 * (abs(Fx * float(P[1, 0])) + abs(Fz * float(P[1, 1]))
              + abs((Fz - w * L0 / 2) * L0 / EA))
    size = abs(x) + abs(z)
    assert abs(xk - x) <= 2e-13 * abs(x) + 4 * EPS * Sx
    assert abs(zk - z) <= 2e-13 * size + 4 * EPS * Sz


# ----------------------------------------------------------------------------- partials


def partials_cases(seed, count):
    """Moderately conditioned cables for derivative checks: ``Fx / (w L0)`` log-uniform in
    [1e-2, 1e2], ``Fz / (w L0)`` uniform in [-3, 3]. (The printed partials, which
    sagedu's kernel evaluates, cancel for near-vertical cables; eq. 2 itself does not.)"""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(count):
        L0 = float(log_uniform(rng, *RANGES["L0"]))
        EA = float(log_uniform(rng, *RANGES["EA"]))
        mu = float(log_uniform(rng, *RANGES["mu"]))
        w = mu * G
        out.append((float(log_uniform(rng, 1e-2, 1e2)) * w * L0,
                    float(rng.uniform(-3, 3)) * w * L0, L0, EA, mu))
    return out


def partial_scales(Fx, Fz, L0, mu):
    """Typical sizes of ``(Fx, Fz, L0)``, used to compare partials in scaled units."""
    f = math.hypot(Fx, Fz) + mu * G * L0
    return np.array([f, f, L0])


@pytest.mark.parametrize("case", partials_cases(11, 40))
def test_irvine_jacobian_matches_central_differences(case):
    """Float partials against central differences of eq. 2 (float).

    Step ``1e-5`` of each variable's typical size; truncation ``~(1e-5)^2`` and rounding
    ``~eps / 1e-5`` of the row's scale, both below 1e-9: tolerance 1e-7 per row in scaled
    units (:func:`conftest.assert_rows_close`).
    """
    Fx, Fz, L0, EA, mu = case
    J = sagedu.irvine_jacobian(Fx, Fz, L0, EA, mu)
    c = partial_scales(Fx, Fz, L0, mu)
    y0 = np.array([Fx, Fz, L0])
    fd = np.zeros((2, 3))
    for j in range(3):
        h = 1e-5 * c[j]
        yp, ym = y0.copy(), y0.copy()
        yp[j] += h
        ym[j] -= h
        fd[:, j] = (np.array(sagedu.irvine(*yp, EA, mu)) - np.array(sagedu.irvine(*ym, EA, mu))) \
            / (yp[j] - ym[j])
    assert_rows_close(J, fd, c, 1e-7, f"irvine_jacobian vs FD at {case}")


@pytest.mark.parametrize("case", partials_cases(12, 12))
def test_irvine_jacobian_mpmath_matches_mpmath_diff(case):
    """mpmath partials at 30 digits against ``mpmath.diff`` of eq. 2 (mpmath path), to 1e-20
    of the row's scale: 10 digits of margin for the cancellation in the printed partials
    and for the rounding at 30 digits."""
    Fx, Fz, L0, EA, mu = case
    c = partial_scales(Fx, Fz, L0, mu)
    with mpmath.workdps(30):
        m = [mpf(v) for v in case]
        J = sagedu.irvine_jacobian(*m)
        assert J.dtype == object and isinstance(J[0, 0], mpmath.mpf)
        D = np.empty((2, 3), dtype=object)
        for j in range(3):

            def f(t, j=j):
                y = list(m[:3])
                y[j] = y[j] + t
                return np.array(sagedu.irvine(*y, m[3], m[4]), dtype=object)

            D[:, j] = mpmath.diff(f, mpmath.mpf(0))
    assert_rows_close(J, D, c, 1e-20, f"mpmath irvine_jacobian vs mpmath.diff at {case}")


@pytest.mark.parametrize("case", partials_cases(13, 40))
def test_irvine_jacobian_matches_reference_analytic_partials(case):
    """Against the partials written in REFERENCE.md section 1 (an independent derivation),
    evaluated at 80 digits: float kernel to 1e-10 of the row scale (the printed partials
    lose up to ~3 digits by cancellation in this moderate range), mpmath kernel at 30 digits
    to 1e-25; the matrix is symmetric (``x_Fz = z_Fx``, a flexibility matrix) and positive
    definite."""
    Fx, Fz, L0, EA, mu = case
    c = partial_scales(Fx, Fz, L0, mu)
    P = irvine_partials_reference(*case)
    Pf = mp_to_float(np.array(P.tolist(), dtype=object))
    J = sagedu.irvine_jacobian(*case)
    assert_rows_close(J, Pf, c, 1e-10, f"float irvine_jacobian vs REFERENCE at {case}")
    with mpmath.workdps(30):
        Jm = sagedu.irvine_jacobian(*[mpf(v) for v in case])
    assert_rows_close(Jm, np.array(P.tolist(), dtype=object), c, 1e-25,
                      f"mpmath irvine_jacobian vs REFERENCE at {case}")
    assert abs(J[0, 1] - J[1, 0]) <= 1e-12 * max(abs(J[0, 1]), abs(J[0, 0]), abs(J[1, 1]))
    assert J[0, 0] > 0 and J[1, 1] > 0 and J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0] > 0


def test_to_mp_helper_is_exact():
    """The test helpers' float -> mpf conversion is exact (guards every reference above)."""
    a = np.array([0.1, 1e-300, 9.81])
    m = to_mp(a)
    assert all(mpmath.mpf(float(v)) == v for v in m)
    with mpmath.workdps(80):
        assert mpf(0.1) != mpmath.mpf("0.1")


# ----------------------------------------------------------------------------- slow sweeps


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(20))
def test_irvine_float_large_sweep_matches_80_digit_reference(seed):
    """100 000 cases in all (slow; same tolerance and reasoning as the fast batch)."""
    rng = np.random.default_rng(20_000 + seed)
    args = random_irvine_inputs(rng, 5000)
    x, z = sagedu.irvine(*args)
    ref = [irvine_reference(*a) for a in zip(*args, strict=True)]
    assert_matches_reference(x, z, [r[0] for r in ref], [r[1] for r in ref], 1e-13,
                             f"sweep {seed}")


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(20))
def test_cable_forces_large_sweep(seed):
    """20 000 round trips in all (slow; as the seeded batch of the fast suite)."""
    failures = []
    for case in inverse_batch(30_000 + seed, 1000):
        try:
            check_round_trip(*case)
        except (AssertionError, sagedu.ConvergenceError) as exc:
            failures.append((case, type(exc).__name__))
    assert not failures, f"{len(failures)} of 1000 round trips failed, e.g. {failures[:3]}"
