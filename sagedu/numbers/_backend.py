"""Number backends: one code path for float64, mpmath and ball (arb) arithmetic.

Every numerical routine in sagedu is written once, against numpy arrays. In float64 the
arrays have ``dtype=float64``; in arbitrary precision they are numpy *object* arrays whose
elements are ``mpmath.mpf`` numbers, and for rigorous enclosures their elements are
``flint.arb`` balls. numpy applies ``+ - * /`` element by element to object arrays, so
only the elementary functions (``sqrt``, ``asinh`` ...) and the linear algebra need a
per-backend table; that table is :class:`Backend`.

The backend of a computation is chosen from its inputs (:func:`backend_of`): any mpmath
number makes it ``mpmath``, any arb ball makes it ``arb``, otherwise it is ``float``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from decimal import Decimal
from fractions import Fraction
from typing import Any

import mpmath
import numpy as np

from sagedu.errors import InvalidInputError

__all__ = ["Backend", "FLOAT", "MPMATH", "backend_of", "get_backend", "as_bool"]


def as_bool(a: Any) -> np.ndarray:
    """A comparison's result as a boolean array, whatever the backend produced.

    Comparisons of object arrays (mpmath numbers, arb balls) give object arrays of bools;
    this makes them usable as masks and in ``.all()`` / ``.any()``.

    Parameters
    ----------
    a : bool, array of bool or object array of bools
        The result of a comparison.

    Returns
    -------
    numpy.ndarray
        ``dtype=bool``, same shape as ``a``.

    Examples
    --------
    >>> import mpmath
    >>> as_bool(np.array([mpmath.mpf(1), mpmath.mpf(-1)], dtype=object) > 0).tolist()
    [True, False]
    """
    return np.asarray(a, dtype=bool)


def _ufunc(fn):
    """Element-wise version of a scalar function, for numpy object arrays."""
    return np.frompyfunc(fn, 1, 1)


@dataclass(frozen=True)
class Backend:
    """Elementary functions and linear algebra for one kind of number.

    Attributes
    ----------
    name : str
        ``"float"``, ``"mpmath"`` or ``"arb"``.
    namespace : dict
        Names used by generated kernels (``sqrt``, ``asinh``, ``sin``, ``cos``, ``log``,
        ``_q`` for exact rationals).

    Examples
    --------
    The same expression in float64 and at 30 digits:

    >>> import mpmath
    >>> for bk in (FLOAT, MPMATH):
    ...     with mpmath.workdps(30):
    ...         print(bk.name, bk.asinh(bk.asarray([1.0]))[0])
    float 0.881373587019543
    mpmath 0.881373587019543025232609324979
    """

    name: str
    namespace: dict[str, Any] = field(repr=False)

    # ------------------------------------------------------------------ scalars
    def __getattr__(self, item: str):
        try:
            return self.namespace[item]
        except KeyError:  # pragma: no cover - programming error
            raise AttributeError(item) from None

    def asarray(self, x: Any) -> np.ndarray:
        """Convert ``x`` to an array of this backend's numbers.

        Parameters
        ----------
        x : number, sequence or array
            Floats, ints, strings (mpmath reads them at the working precision), mpmath
            numbers or arb balls.

        Returns
        -------
        numpy.ndarray
            float64 for the float backend, an object array otherwise.

        Raises
        ------
        InvalidInputError
            (arb) A non-finite value, which no ball encloses.

        Examples
        --------
        >>> MPMATH.asarray(["0.1", 2]).tolist()
        [mpf('0.10000000000000001'), mpf('2.0')]
        >>> FLOAT.asarray([1, 2]).dtype
        dtype('float64')
        """
        return self.namespace["_asarray"](x)

    def zeros(self, shape: int | tuple[int, ...]) -> np.ndarray:
        """An array of this backend's zeros.

        Parameters
        ----------
        shape : int or tuple of int
            Shape of the array.

        Returns
        -------
        numpy.ndarray
            float64 zeros, or an object array filled with the backend's zero.

        Examples
        --------
        >>> MPMATH.zeros((1, 2))
        array([[mpf('0.0'), mpf('0.0')]], dtype=object)
        """
        if self.name == "float":
            return np.zeros(shape)
        out = np.empty(shape, dtype=object)
        zero = self.namespace["_from_float"](0.0)
        out.fill(zero)
        return out

    def number(self, x: Any) -> Any:
        """One number of this backend from a float, int or string.

        Parameters
        ----------
        x : float, int, str or a number of another backend
            The value; a string is read at the working precision.

        Returns
        -------
        float, mpmath.mpf or flint.arb

        Examples
        --------
        >>> import mpmath
        >>> with mpmath.workdps(25):
        ...     print(MPMATH.number("0.1") * 3)
        0.3
        >>> FLOAT.number(3)
        3.0
        """
        return self.namespace["_from_float"](x)


def _float_asarray(x) -> np.ndarray:
    if type(x) is np.ndarray and x.dtype == np.float64:
        return x
    a = np.asarray(x)
    if a.dtype == object:
        a = np.vectorize(float, otypes=[float])(a) if a.size else a.astype(float)
    return a.astype(float, copy=False)


def _mp_scalar(x):
    if isinstance(x, mpmath.mpf):
        return x
    if isinstance(x, (str, Fraction, Decimal)) or type(x).__module__.startswith("sympy"):
        # exact data (a decimal as written): one rounding at the working precision
        from sagedu.numbers._exact import to_backend

        return to_backend(x, MPMATH)[()]
    try:
        import flint

        if isinstance(x, flint.arb):
            man, exp = x.mid().man_exp()  # the exact midpoint, rounded once
            return mpmath.mpf((int(man), int(exp)))
    except ImportError:  # pragma: no cover
        pass
    return mpmath.mpf(x)


def _mp_asarray(x) -> np.ndarray:
    a = np.asarray(x, dtype=object)
    if a.shape:
        return np.frompyfunc(_mp_scalar, 1, 1)(a)
    return np.asarray(_mp_scalar(a[()]), dtype=object)


def _make_float() -> Backend:
    ns = {
        "sqrt": np.sqrt,
        "asinh": np.arcsinh,
        "sin": np.sin,
        "cos": np.cos,
        "log": np.log,
        "log1p": np.log1p,
        "hypot": np.hypot,
        "atan2": np.arctan2,
        "Abs": np.abs,
        "_q": lambda p, q: p / q,
        "_asarray": _float_asarray,
        "_from_float": float,
        "where": np.where,
    }
    return Backend("float", ns)


def _make_mpmath() -> Backend:
    ns = {
        "sqrt": _ufunc(mpmath.sqrt),
        "asinh": _ufunc(mpmath.asinh),
        "sin": _ufunc(mpmath.sin),
        "cos": _ufunc(mpmath.cos),
        "log": _ufunc(mpmath.log),
        "log1p": _ufunc(mpmath.log1p),
        "hypot": np.frompyfunc(mpmath.hypot, 2, 1),
        "atan2": np.frompyfunc(mpmath.atan2, 2, 1),
        "Abs": _ufunc(abs),
        "_q": lambda p, q: mpmath.mpf(p) / q,
        "_asarray": _mp_asarray,
        "_from_float": _mp_scalar,
        "where": lambda c, a, b: np.where(c, a, b),
    }
    return Backend("mpmath", ns)


def _make_arb() -> Backend:
    import flint

    def to_arb(x):
        if isinstance(x, flint.arb):
            return x
        if isinstance(x, mpmath.mpf):
            if not mpmath.isfinite(x):
                raise InvalidInputError(f"cannot enclose non-finite value {x!r} in a ball")
            # exact: an mpf is the dyadic rational (-1)**sign * man * 2**exp
            sign, man, exp, _ = x._mpf_
            a = flint.arb((flint.fmpz(int(man)), flint.fmpz(int(exp))))
            return -a if sign else a
        if isinstance(x, int):
            return flint.arb(x)
        if isinstance(x, float):
            if not math.isfinite(x):
                raise InvalidInputError(f"cannot enclose non-finite value {x!r} in a ball")
            return flint.arb(x)
        if isinstance(x, (str, Fraction, Decimal)) or type(x).__module__.startswith("sympy"):
            # a ball that contains the exact value as written (flint.arb("-3.259") alike)
            from sagedu.numbers._exact import to_backend

            return to_backend(x, get_backend("arb"))[()]
        return flint.arb(x)

    def asarray(x):
        a = np.asarray(x, dtype=object)
        if a.shape:
            return np.frompyfunc(to_arb, 1, 1)(a)
        return np.asarray(to_arb(a[()]), dtype=object)

    ns = {
        "sqrt": _ufunc(lambda x: x.sqrt()),
        "asinh": _ufunc(lambda x: x.asinh()),
        "sin": _ufunc(lambda x: x.sin()),
        "cos": _ufunc(lambda x: x.cos()),
        "log": _ufunc(lambda x: x.log()),
        "log1p": _ufunc(lambda x: x.log1p()),
        "hypot": np.frompyfunc(lambda x, y: (x * x + y * y).sqrt(), 2, 1),
        "atan2": np.frompyfunc(lambda y, x: flint.arb.atan2(y, x), 2, 1),
        "Abs": _ufunc(abs),
        "_q": lambda p, q: flint.arb(p) / q,
        "_asarray": asarray,
        "_from_float": to_arb,
        "where": None,  # ball comparisons are three-valued: the arb path never branches
    }
    return Backend("arb", ns)


FLOAT = _make_float()
MPMATH = _make_mpmath()
_ARB: Backend | None = None


def __getattr__(name: str):
    # ARB is built on first use so that importing sagedu does not import flint.
    if name == "ARB":
        return get_backend("arb")
    raise AttributeError(name)


def get_backend(name: str) -> Backend:
    """The backend called ``name`` (``"float"``, ``"mpmath"`` or ``"arb"``).

    Parameters
    ----------
    name : str
        ``"float"``, ``"mpmath"`` or ``"arb"`` (the arb backend is built, and flint imported,
        on first request).

    Returns
    -------
    Backend

    Raises
    ------
    InvalidInputError
        Any other name.

    Examples
    --------
    >>> get_backend("mpmath") is MPMATH
    True
    >>> ball = get_backend("arb").number(0.1)
    >>> bool(ball.mid() == 0.1 and ball.rad() == 0)
    True
    """
    global _ARB
    if name == "float":
        return FLOAT
    if name == "mpmath":
        return MPMATH
    if name == "arb":
        if _ARB is None:
            _ARB = _make_arb()
        return _ARB
    raise InvalidInputError(f"unknown backend {name!r}; expected 'float', 'mpmath' or 'arb'")


def _kind(x) -> str:
    if isinstance(x, mpmath.mpf):
        return "mpmath"
    if isinstance(x, (float, int, np.floating, np.integer)):
        return "float"
    if type(x).__module__.startswith("flint"):
        return "arb"
    if isinstance(x, np.ndarray):
        if x.dtype != object:
            return "float"
        kinds = {_kind(e) for e in x.flat}
        return "arb" if "arb" in kinds else ("mpmath" if "mpmath" in kinds else "float")
    if isinstance(x, (list, tuple)):
        kinds = {_kind(e) for e in x}
        return "arb" if "arb" in kinds else ("mpmath" if "mpmath" in kinds else "float")
    if isinstance(x, mpmath.matrix):
        return "mpmath"
    return "float"


def backend_of(*values: Any) -> Backend:
    """The backend that the given inputs call for: arb > mpmath > float.

    Parameters
    ----------
    *values : numbers, arrays, lists or tuples (``None`` is skipped)
        Inputs of a computation; arrays and sequences are inspected element by element.

    Returns
    -------
    Backend
        arb if any input holds an arb ball, else mpmath if any holds an mpmath number, else
        float.

    Examples
    --------
    >>> import mpmath
    >>> backend_of(1.0, np.zeros(3)).name
    'float'
    >>> backend_of(1.0, [2.0, mpmath.mpf(3)], None).name
    'mpmath'
    """
    kinds = {_kind(v) for v in values if v is not None}
    if "arb" in kinds:
        return get_backend("arb")
    if "mpmath" in kinds:
        return MPMATH
    return FLOAT
