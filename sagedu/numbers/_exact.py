"""Input data kept exactly as written, converted once per backend and precision.

Robot files, presets and the command line give their numbers as decimals (``-3.259``,
``1.196``). A decimal is not a binary float: rounding it on reading would make every
high-precision result and every certificate a statement about a slightly different robot.
So sagedu keeps each datum *exact*:

* decimals (``str``, :class:`decimal.Decimal`), :class:`fractions.Fraction`, ``int``, Python
  floats (a float is the dyadic rational it holds) and mpmath numbers become a
  :class:`~fractions.Fraction`;
* numbers that are not rational -- ``cos(2 pi k / 6)`` of the symmetric robot -- stay SymPy
  expressions.

:func:`to_backend` converts exact data to a backend's numbers: float64 rounds once (correctly
rounded), mpmath converts at the working precision, and the ball backend (arb) makes balls that
contain the exact value. A certificate computed in ball arithmetic is therefore a statement
about the robot and the pose *as written*.
"""

from __future__ import annotations

import decimal
import math
from fractions import Fraction
from typing import Any

import mpmath
import numpy as np

from sagedu.errors import InvalidInputError

__all__ = ["Exact", "to_exact", "exact_array", "to_backend", "to_float", "exact_text",
           "is_exact_input"]

#: An exact datum: a rational, or a SymPy expression for an irrational constant.
Exact = Any


def is_exact_input(x: Any) -> bool:
    """Whether ``x`` is a number given as text or as an exact type (not a binary float)."""
    return isinstance(x, (str, decimal.Decimal, Fraction))


def to_exact(x: Any, what: str = "value") -> Exact:
    """``x`` as an exact number (module docstring).

    Parameters
    ----------
    x : int, float, str, Decimal, Fraction, mpmath.mpf, numpy number or SymPy expression
    what : str
        Name of the datum, for the error message.

    Returns
    -------
    Fraction or sympy.Expr

    Raises
    ------
    InvalidInputError
        Not a finite real number.

    Examples
    --------
    >>> to_exact("-3.259")
    Fraction(-3259, 1000)
    >>> to_exact(0.5)
    Fraction(1, 2)
    """
    if isinstance(x, Fraction):
        return x
    if isinstance(x, bool):
        raise InvalidInputError(f"{what} must be a number, got {x!r}")
    if isinstance(x, (int, np.integer)):
        return Fraction(int(x))
    if isinstance(x, (float, np.floating)):
        if not math.isfinite(float(x)):
            raise InvalidInputError(f"{what} has a non-finite value")
        return Fraction(float(x))
    if isinstance(x, decimal.Decimal):
        if not x.is_finite():
            raise InvalidInputError(f"{what} has a non-finite value")
        return Fraction(x)
    if isinstance(x, str):
        try:
            d = decimal.Decimal(x.strip())
        except decimal.InvalidOperation:
            try:
                return Fraction(x.strip())
            except ValueError:
                raise InvalidInputError(f"{what}: {x!r} is not a number") from None
        return to_exact(d, what)
    if isinstance(x, mpmath.mpf):
        if not mpmath.isfinite(x):
            raise InvalidInputError(f"{what} has a non-finite value")
        sign, man, exp, _ = x._mpf_
        v = Fraction(int(man)) * (Fraction(2) ** int(exp))
        return -v if sign else v
    if type(x).__module__.startswith("flint"):
        if not x.is_exact():
            raise InvalidInputError(f"{what}: a ball of nonzero radius is not one number")
        man, exp = x.mid().man_exp()
        return Fraction(int(man)) * (Fraction(2) ** int(exp))
    try:
        import sympy

        if isinstance(x, sympy.Basic):
            if x.is_Rational:
                return Fraction(int(x.p), int(x.q))
            if not (x.is_real and x.is_finite):
                raise InvalidInputError(f"{what}: {x} is not a finite real number")
            return x
    except ImportError:  # pragma: no cover
        pass
    raise InvalidInputError(f"{what} must be a number, got {type(x).__name__}")


def exact_array(x: Any, what: str = "value") -> np.ndarray:
    """An object array of exact numbers (:func:`to_exact`) with the shape of ``x``."""
    a = np.asarray(x, dtype=object)
    out = np.empty(a.shape, dtype=object)
    for idx, v in np.ndenumerate(a):
        out[idx] = to_exact(v, what)
    return out


# ------------------------------------------------------------------ conversion


def _sympy_eval(expr, table):
    """Evaluate a SymPy expression with the operations of ``table`` (a small closed set:
    rationals, pi, +, *, integer and half-integer powers, sqrt, sin, cos)."""
    import sympy

    if expr.is_Rational:
        return table["q"](int(expr.p), int(expr.q))
    if expr is sympy.pi:
        return table["pi"]()
    if expr.is_Add:
        args = [_sympy_eval(a, table) for a in expr.args]
        out = args[0]
        for a in args[1:]:
            out = out + a
        return out
    if expr.is_Mul:
        args = [_sympy_eval(a, table) for a in expr.args]
        out = args[0]
        for a in args[1:]:
            out = out * a
        return out
    if expr.is_Pow:
        base, e = expr.args
        b = _sympy_eval(base, table)
        if e.is_Integer:
            k = int(e)
            out = table["q"](1, 1)
            for _ in range(abs(k)):
                out = out * b
            return out if k >= 0 else table["q"](1, 1) / out
        if e == sympy.Rational(1, 2):
            return table["sqrt"](b)
        if e == sympy.Rational(-1, 2):
            return table["q"](1, 1) / table["sqrt"](b)
    if isinstance(expr, sympy.sin):
        return table["sin"](_sympy_eval(expr.args[0], table))
    if isinstance(expr, sympy.cos):
        return table["cos"](_sympy_eval(expr.args[0], table))
    raise InvalidInputError(f"cannot evaluate the exact datum {expr} (only rationals, pi, "
                            "+, *, powers, sqrt, sin, cos are supported)")


def _mp_table(prec: int):
    def q(p, d):
        return mpmath.mpf(mpmath.libmp.from_rational(p, d, prec + 20, "n"))

    return {"q": q, "pi": lambda: +mpmath.pi, "sqrt": mpmath.sqrt, "sin": mpmath.sin,
            "cos": mpmath.cos}


def _arb_table():
    import flint

    return {"q": lambda p, d: flint.arb(flint.fmpq(p, d)), "pi": flint.arb.pi,
            "sqrt": lambda x: x.sqrt(), "sin": lambda x: x.sin(), "cos": lambda x: x.cos()}


def to_float(x: Exact) -> float:
    """The float64 nearest to an exact number (rational: correctly rounded)."""
    if isinstance(x, Fraction):
        return float(x)
    with mpmath.workprec(113):
        return float(_sympy_eval(x, _mp_table(113)))


def _to_mpf(x: Exact):
    prec = mpmath.mp.prec
    if isinstance(x, Fraction):
        return mpmath.mpf(mpmath.libmp.from_rational(x.numerator, x.denominator, prec, "n"))
    with mpmath.workprec(prec + 20):
        v = _sympy_eval(x, _mp_table(prec + 20))
    return +v


def _to_arb(x: Exact):
    import flint

    if isinstance(x, Fraction):
        if x.denominator == 1:
            return flint.arb(x.numerator)
        return flint.arb(flint.fmpq(x.numerator, x.denominator))
    return _sympy_eval(x, _arb_table())


def to_backend(values: Any, bk: Any) -> np.ndarray:
    """Exact numbers as numbers of the backend ``bk`` (module docstring), same shape.

    float64: one correct rounding; mpmath: rounded at ``mpmath.mp.prec``; arb: balls (at the
    current ``flint.ctx.prec``) that contain the exact value.
    """
    a = np.asarray(values, dtype=object)
    conv = {"float": to_float, "mpmath": _to_mpf, "arb": _to_arb}[bk.name]
    if bk.name == "float":
        out = np.empty(a.shape, dtype=float)
    else:
        out = np.empty(a.shape, dtype=object)
    for idx, v in np.ndenumerate(a):
        out[idx] = conv(v if isinstance(v, Fraction) else to_exact(v))
    return out


def exact_text(x: Exact) -> str:
    """Decimal text of an exact number: every digit if the expansion terminates (a decimal
    as written, or a float written out in full), else the float's shortest repr.

    Examples
    --------
    >>> exact_text(Fraction(-3259, 1000))
    '-3.259'
    >>> exact_text(Fraction(1, 3))
    '0.3333333333333333'
    """
    if not isinstance(x, Fraction):
        return repr(to_float(x))
    d = x.denominator
    twos = fives = 0
    while d % 2 == 0:
        d //= 2
        twos += 1
    while d % 5 == 0:
        d //= 5
        fives += 1
    if d != 1:
        return repr(float(x))
    k = max(twos, fives)
    scaled = int(x * 10 ** k)
    with decimal.localcontext() as ctx:
        ctx.prec = len(str(abs(scaled))) + 2  # every digit: nothing rounded
        text = format(decimal.Decimal(scaled).scaleb(-k), "f")
    if "." not in text:
        text += ".0"
    return text
