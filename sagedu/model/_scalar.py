"""The scalar loops that the numpy path and the compiled path both run (paper eq. 2).

Plain Python on one number at a time, or element-wise on numpy arrays: Dekker's error-free
product and Knuth's error-free sum, the exact weight term ``w L0 = mu g L0`` of the
cancellation-free eq. 2 (:mod:`sagedu.model`'s cable module), and the one bracketed root
finder of the package. :mod:`sagedu.model` calls them as they are, on floats, mpmath numbers
and arrays; :mod:`sagedu.compiled` copies this source into its generated module and compiles
it with numba, so that both paths round alike. It sits in the model so that the model needs
nothing from the compiled path.
"""

# ruff: noqa: N803  (the paper's symbols: Fz, L0)

# (no ``from __future__``: sagedu.compiled copies this source into a module whose first line
# has it; annotations stay unevaluated there and here they name only builtins and these)
from collections.abc import Callable
from typing import Any

__all__ = ["two_prod", "two_sum", "weight_terms", "monotone_root"]

_SPLIT = 134217729.0  # 2**27 + 1 (Dekker)


def two_prod(a: Any, b: Any) -> tuple[Any, Any]:
    """``(p, e)`` with ``p = fl(a b)`` and ``p + e = a b`` exactly (Dekker's product)."""
    p = a * b
    c = _SPLIT * a
    ah = c - (c - a)
    al = a - ah
    c = _SPLIT * b
    bh = c - (c - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def two_sum(a: Any, b: Any) -> tuple[Any, Any]:
    """``(s, e)`` with ``s = fl(a + b)`` and ``s + e = a + b`` exactly (Knuth's sum)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def weight_terms(Fz: Any, mu: Any, g: Any, L0: Any) -> tuple[Any, Any, Any]:
    """``(w L0, Fz - w L0, 2 Fz - w L0)`` with ``w L0 = mu g L0`` carried to twice float64's
    precision, so that the differences lose nothing to cancellation (element-wise: the numpy
    path of :mod:`sagedu.model` calls it on arrays)."""
    w, ew = two_prod(mu, g)
    hi, lo = two_prod(w, L0)
    lo = lo + ew * L0
    t, et = two_sum(Fz, -hi)
    v = t + (et - lo)
    t2, et2 = two_sum(2.0 * Fz, -hi)
    s = t2 + (et2 - lo)
    return hi + lo, v, s


def monotone_root(f: Callable[..., Any], args: tuple, lo: Any, hi: Any, flo: Any, fhi: Any,
                  tol_x: Any) -> Any:
    """Root of ``t -> f(t, *args)``, increasing, bracketed by ``lo < hi`` with values ``flo < 0
    < fhi`` (Illinois regula falsi, at most 400 steps).

    The one root finder of the package: :mod:`sagedu.model` runs it as plain Python on floats
    and mpmath numbers, the compiled path on float64 (:mod:`sagedu.compiled` inlines it at each
    call, so that ``f`` is a known function there and the callers stay cacheable). Returns the
    midpoint of the final bracket, which holds the root whatever happened: its width (at most
    ``tol_x``, or two adjacent floats) is the accuracy.
    """
    side = 0
    for _ in range(400):
        if hi - lo <= tol_x:
            break
        m = (lo * fhi - hi * flo) / (fhi - flo)
        if not lo < m < hi:
            m = (lo + hi) / 2
            if not lo < m < hi:
                break  # the bracket is two adjacent numbers: as fine as it gets
        fm = f(m, *args)
        if fm == 0:
            return m
        # Illinois: the end that stays twice in a row has its value halved (no stagnation)
        if fm < 0:
            lo, flo = m, fm
            if side == -1:
                fhi = fhi / 2
            side = -1
        else:
            hi, fhi = m, fm
            if side == 1:
                flo = flo / 2
            side = 1
    return (lo + hi) / 2
