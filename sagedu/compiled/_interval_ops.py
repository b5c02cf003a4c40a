"""Outward-rounded interval arithmetic on ``(lo, hi)`` float64 pairs, one value at a time.

Like :mod:`sagedu.compiled._jitcore`, this is plain Python that the interval room
(:mod:`sagedu.compiled._interval`) copies into a generated module, after which numba compiles
it (or, with ``SAGEDU_JIT=0``, it runs as it is). Every function returns an interval that
contains the exact result of the operation on every pair of reals of its arguments:

* ``+ - * /`` are computed in round-to-nearest (the error at most half an ulp), then each
  end moved one ulp outward with ``np.nextafter``;
* ``sqrt`` is correctly rounded (IEEE 754): one ulp outward;
* ``asinh``, ``log``, ``log1p``, ``exp`` are monotone; the ends are the libm values moved
  :data:`LIBM_ULPS` ulps outward. Assumption (stated, not proved here): numba calls the C
  library's functions, and glibc documents their largest known errors on x86-64 as at most
  2 ulp for these (the glibc manual, "Known Maximum Errors in Math Functions"); 4 leaves a
  factor 2;
* ``sin``, ``cos``: the ends' values moved :data:`LIBM_ULPS` ulps outward (glibc: < 1 ulp),
  with +-1 included wherever a critical point ``k pi / 2`` may lie in the interval (tested
  with a margin of 1e-9 in units of pi, far above the rounding of the test for arguments
  below 1e6 rad; wider or larger intervals give [-1, 1]);
* a division by an interval that contains 0, ``sqrt`` of a negative lower end or any NaN
  give NaN ends: the callers treat a non-finite enclosure as a failed test.
"""

# ruff: noqa: N806

import math

import numpy as np

LIBM_ULPS = 4
_INF = math.inf
_NAN = math.nan
_PI = math.pi
_HALF_PI = 0.5 * math.pi


def _dn(x: float) -> float:
    return np.nextafter(x, -_INF)


def _up(x: float) -> float:
    return np.nextafter(x, _INF)


def _dn_libm(x: float) -> float:
    for _ in range(LIBM_ULPS):
        x = np.nextafter(x, -_INF)
    return x


def _up_libm(x: float) -> float:
    for _ in range(LIBM_ULPS):
        x = np.nextafter(x, _INF)
    return x


def i_q(p: float, q: float) -> tuple[float, float]:
    """The rational ``p / q`` (exact integers as floats)."""
    v = p / q
    if q == 1.0:
        return (v, v)
    return (_dn(v), _up(v))


def i_add(a: tuple[float, float], b: tuple[float, float]) -> tuple[float, float]:
    return (_dn(a[0] + b[0]), _up(a[1] + b[1]))


def i_sub(a: tuple[float, float], b: tuple[float, float]) -> tuple[float, float]:
    return (_dn(a[0] - b[1]), _up(a[1] - b[0]))


def i_neg(a: tuple[float, float]) -> tuple[float, float]:
    return (-a[1], -a[0])


def i_mul(a: tuple[float, float], b: tuple[float, float]) -> tuple[float, float]:
    p1 = a[0] * b[0]
    p2 = a[0] * b[1]
    p3 = a[1] * b[0]
    p4 = a[1] * b[1]
    lo = min(min(p1, p2), min(p3, p4))
    hi = max(max(p1, p2), max(p3, p4))
    if p1 != p1 or p2 != p2 or p3 != p3 or p4 != p4:
        return (_NAN, _NAN)
    return (_dn(lo), _up(hi))


def i_div(a: tuple[float, float], b: tuple[float, float]) -> tuple[float, float]:
    if not (b[0] > 0 or b[1] < 0):
        return (_NAN, _NAN)
    p1 = a[0] / b[0]
    p2 = a[0] / b[1]
    p3 = a[1] / b[0]
    p4 = a[1] / b[1]
    if p1 != p1 or p2 != p2 or p3 != p3 or p4 != p4:
        return (_NAN, _NAN)
    lo = min(min(p1, p2), min(p3, p4))
    hi = max(max(p1, p2), max(p3, p4))
    return (_dn(lo), _up(hi))


def i_pow(a: tuple[float, float], k: int) -> tuple[float, float]:
    if k == 0:
        return (1.0, 1.0)
    if k == 1:
        return a
    if k % 2 == 0:
        m = i_abs(a)
        r = m
        for _ in range(k - 1):
            r = (_dn(r[0] * m[0]), _up(r[1] * m[1]))
        return (max(r[0], 0.0), r[1])
    r = a
    for _ in range(k - 1):
        r = i_mul(r, a)
    return r


def i_abs(a: tuple[float, float]) -> tuple[float, float]:
    if a[0] >= 0:
        return a
    if a[1] <= 0:
        return (-a[1], -a[0])
    if a[0] != a[0] or a[1] != a[1]:
        return (_NAN, _NAN)
    return (0.0, max(-a[0], a[1]))


def i_sqrt(a: tuple[float, float]) -> tuple[float, float]:
    if not a[0] >= 0:
        return (_NAN, _NAN)
    return (max(_dn(math.sqrt(a[0])), 0.0), _up(math.sqrt(a[1])))


def i_asinh(a: tuple[float, float]) -> tuple[float, float]:
    return (_dn_libm(math.asinh(a[0])), _up_libm(math.asinh(a[1])))


def i_log(a: tuple[float, float]) -> tuple[float, float]:
    if not a[0] > 0:
        return (_NAN, _NAN)
    return (_dn_libm(math.log(a[0])), _up_libm(math.log(a[1])))


def i_log1p(a: tuple[float, float]) -> tuple[float, float]:
    if not a[0] > -1:
        return (_NAN, _NAN)
    return (_dn_libm(math.log1p(a[0])), _up_libm(math.log1p(a[1])))


def i_exp(a: tuple[float, float]) -> tuple[float, float]:
    return (max(_dn_libm(math.exp(a[0])), 0.0), _up_libm(math.exp(a[1])))


def _i_sincos(a: tuple[float, float], shift: float) -> tuple[float, float]:
    """sin(x + shift) over ``a`` (shift 0: sin; pi/2: cos, computed as cos itself)."""
    lo, hi = a[0], a[1]
    if not (hi - lo < 1.0 and abs(lo) < 1e6 and abs(hi) < 1e6):
        return (-1.0, 1.0)
    if shift == 0.0:
        s1, s2 = math.sin(lo), math.sin(hi)
        base = _HALF_PI  # maxima and minima of sin at pi/2 + k pi, value (-1)^k
    else:
        s1, s2 = math.cos(lo), math.cos(hi)
        base = 0.0  # of cos at k pi, value (-1)^k
    rlo = _dn_libm(min(s1, s2))
    rhi = _up_libm(max(s1, s2))
    t_lo = (lo - base) / _PI - 1e-9
    t_hi = (hi - base) / _PI + 1e-9
    k = math.ceil(t_lo)
    while k <= t_hi:
        if k % 2 == 0:
            rhi = 1.0
        else:
            rlo = -1.0
        k += 1
    return (max(rlo, -1.0), min(rhi, 1.0))


def i_sin(a: tuple[float, float]) -> tuple[float, float]:
    return _i_sincos(a, 0.0)


def i_cos(a: tuple[float, float]) -> tuple[float, float]:
    return _i_sincos(a, 1.0)
