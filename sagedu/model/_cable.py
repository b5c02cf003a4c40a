"""One sagging cable: the Irvine elastic catenary (paper eq. 2).

Frame of the cable: origin at the winch exit A, ``z`` up, ``x`` horizontal from A towards the
vertical projection of B. ``(Fx, Fz)`` is the force that the platform applies **on the cable**
at B (REFERENCE.md section 1); the cable pulls the platform with ``-(Fx, Fz)``.
``w = mu g`` is the weight per unit of unstretched length and ``EA`` the axial stiffness.

Numerics
--------
Eq. 2 written as printed loses every digit in two places: the difference
``asinh(Fz/Fx) - asinh((Fz - w L0)/Fx)`` when both arguments are large and of one sign
(near-vertical cables), and ``sqrt(Fx^2+Fz^2) - sqrt(Fx^2+(Fz-wL0)^2)``. With
``u = Fz``, ``v = Fz - w L0``, ``r1 = |(Fx, u)|``, ``r2 = |(Fx, v)|`` and ``s = u + v``:

* ``r1 - r2 = w L0 s / (r1 + r2)``, so ``z = s L0 (1/(2 EA) + 1/(r1 + r2))``: one product;
* for ``v >= 0``: ``asinh(u/Fx) - asinh(v/Fx) = log1p(w L0 (1 + s/(r1 + r2)) / (v + r2))``,
  a sum of positive terms; for ``u <= 0`` the same after ``(u, v) -> (-v, -u)`` (asinh is odd);
  for ``u > 0 > v`` the two asinh terms add and nothing cancels.

What remains is the rounding of ``v`` and ``s`` themselves when ``Fz`` is close to ``w L0`` or
``w L0 / 2``: ``w L0 = mu g L0`` is therefore formed exactly (a double-double product in
float64, an exact product in mpmath) before it is subtracted. The result is then accurate to a
few units in the last place over the whole range of forces and lengths tested.

``Fx = 0`` is the removable singularity of eq. 2 (paper section III): ``x = 0`` there.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import mpmath
import numpy as np

import sagedu.model._symbolic as symbolic
from sagedu._docstrings import shared_docs
from sagedu.errors import (
    ConvergenceError,
    FloatOverflowError,
    InvalidInputError,
    IrvineSingularityError,
    SageduError,
)
from sagedu.model._constants import G
from sagedu.model._scalar import monotone_root, weight_terms
from sagedu.numbers._backend import Backend, as_bool, backend_of
from sagedu.numbers._float64_path import float64_path
from sagedu.numbers._types import Numbers

__all__ = [
    "G",
    "irvine",
    "irvine_unchecked",
    "irvine_jacobian",
    "cable_shape",
    "CableEnds",
    "cable_ends",
    "cable_forces",
]

# --------------------------------------------------------------------- exact w L0
def _weight_terms(bk: Backend, Fz, mu, g, L0):
    """``(w L0, Fz - w L0, 2 Fz - w L0)`` with ``w L0 = mu g L0`` formed exactly."""
    if bk.name == "float":
        # Dekker's error-free products and sums, element-wise: the compiled path's code
        return weight_terms(Fz, mu, g, L0)
    # mpmath: products with exact=True keep every bit; the subtraction rounds once
    mul = np.frompyfunc(lambda a, b: mpmath.fmul(a, b, exact=True), 2, 1)
    wl = mul(mul(mu, g), L0)
    sub = np.frompyfunc(mpmath.fsub, 2, 1)
    return sub(wl, 0), sub(Fz, wl), sub(2 * Fz, wl)


def irvine_unchecked(bk: Backend, Fx: Numbers, Fz: Numbers, L0: Numbers, EA: Numbers, mu: Numbers,
                     g: Numbers) -> tuple[Any, Any]:
    """Eq. 2 without validation: :func:`irvine` for callers that have checked their inputs.

    Parameters
    ----------
    bk : Backend
        The backend the inputs already belong to.
    Fx, Fz, L0, EA, mu, g : arrays of the backend
        As in :func:`irvine` (``Fx > 0``; ``Fx = 0`` gives ``x = 0``, the removable limit).

    Returns
    -------
    x, z : arrays of the backend
        The endpoint B in the cable's plane, m (cancellation-free in float64 and mpmath; the
        generated kernel of :func:`sagedu.model.irvine_stable_expressions` in arb: one text
        for every ball, without branches, and balls as narrow at 1e7 N as at 1 N).

    Examples
    --------
    >>> from sagedu.numbers import FLOAT
    >>> x, z = irvine_unchecked(FLOAT, np.array([10.0]), np.array([-2.0]), np.array([10.0]),
    ...                         1.0e6, 0.08, 9.81)
    >>> bool(0 < x[0] < 10 and z[0] < 0)
    True
    """
    if bk.name == "arb":
        # balls need no branch on signs: the kernel's single, cancellation-free text serves
        x, z = symbolic.irvine_kernel(0)(bk, Fx, Fz, L0, EA, mu * g)
        return x, z
    w = mu * g
    wL0, v, s = _weight_terms(bk, Fz, mu, g, L0)
    h, u = Fx, Fz  # Irvine's names: the horizontal force, the vertical force at B
    r1, r2 = bk.hypot(h, u), bk.hypot(h, v)  # the tensions at B and at A
    rs = r1 + r2
    z = s * L0 * (1 / (2 * EA) + 1 / rs)

    where = bk.where
    pos = as_bool(v >= 0)
    neg = as_bool(u <= 0)
    zero = as_bool(h == 0)
    one = bk.number(1.0)
    # every branch is evaluated on safe operands and the right one selected afterwards
    den_pos = where(pos & ~zero, v + r2, one)
    den_neg = where(neg & ~zero, r1 - u, one)
    h_safe = where(zero, one, h)
    D_pos = bk.log1p(wL0 * (1 + s / rs) / den_pos)
    D_neg = bk.log1p(wL0 * (1 - s / rs) / den_neg)
    D_mix = bk.asinh(u / h_safe) + bk.asinh(-v / h_safe)
    D = where(pos, D_pos, where(neg, D_neg, D_mix))
    x = h * L0 / EA + (h / w) * D
    x = where(zero, bk.number(0.0), x)
    return x, z


#: Largest magnitude of a float64 input of eq. 2: products of three inputs (``w L0^2``,
#: ``Fx^2 + Fz^2`` times a length) stay far from float64's 1.8e308 below it. Checked before
#: either path (numpy or compiled) runs, so that both refuse the same inputs.
FLOAT64_INPUT_LIMIT = 1e100


def _float64_guard(func):
    """Float64 overflow in eq. 2 (inputs near 1e150 and beyond are squared or multiplied
    together) is a :class:`FloatOverflowError` naming the function, not ``inf``, NaN and
    numpy warnings."""
    @functools.wraps(func)
    def guarded(*args, **kwargs):
        for v in (*args, *kwargs.values()):
            a = np.asarray(v) if isinstance(v, (float, np.floating, np.ndarray)) else None
            if a is not None and a.dtype.kind == "f":
                a = a.astype(np.float64)  # float32 and float16 compared in float64
            # non-finite values are the input checks' to report, with the argument's name
            if a is not None and a.dtype.kind == "f" and \
                    bool((np.abs(a[np.isfinite(a)]) > FLOAT64_INPUT_LIMIT).any()):
                raise FloatOverflowError(
                    f"{func.__name__}: float64 cannot evaluate eq. 2 for these inputs (a value "
                    f"beyond {FLOAT64_INPUT_LIMIT:g}); the values are too large for double "
                    "precision (mpmath numbers are not limited)")
        try:
            with np.errstate(over="raise", invalid="raise", divide="raise"):
                return func(*args, **kwargs)
        except SageduError:
            raise
        except (FloatingPointError, OverflowError) as exc:
            raise FloatOverflowError(
                f"{func.__name__}: float64 cannot evaluate eq. 2 for these inputs ({exc}); "
                "the values are too large for double precision (mpmath numbers are not "
                "limited)") from None

    return guarded


def _check_number_type(name, value) -> None:
    """Only numbers: a string, bytes or a bool is an error naming the argument.

    Decimal strings are not parsed here: float("0.1") would round silently, and the exact
    decimal reading belongs to the data-taking functions; ``mpmath.mpf("0.1")`` is the way
    to pass a decimal at the working precision.
    """
    if isinstance(value, (str, bytes)):
        raise InvalidInputError(f"{name} must be a number or an array of numbers, not the "
                                f"string {value!r} (pass float({value!r}) or "
                                f"mpmath.mpf({value!r}))")
    if isinstance(value, (bool, np.bool_)):
        raise InvalidInputError(f"{name} must be a number, not the bool {value!r}")
    if isinstance(value, (list, tuple, np.ndarray)):
        a = value if isinstance(value, np.ndarray) else np.asarray(value, dtype=object)
        if a.dtype.kind in "USb":
            raise InvalidInputError(f"{name} must be numbers, not an array of {a.dtype}")
        if a.dtype == object:
            for v in a.reshape(-1):
                if isinstance(v, (str, bytes, bool, np.bool_)) or (
                        isinstance(v, (list, tuple, np.ndarray))):
                    _check_number_type(name, v)


def _prepare(names_values, allow_zero=("Fx",), positive=("L0", "EA", "mu", "g")):
    """Broadcast, convert and validate inputs; the backend is picked from their types."""
    for name, value in names_values.items():
        _check_number_type(name, value)
    bk = backend_of(*names_values.values())
    arrays = {}
    for name, value in names_values.items():
        try:
            a = bk.asarray(value)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"{name} must be a number or an array of numbers") from exc
        arrays[name] = a
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrays.values()))
    except ValueError as exc:
        shapes = ", ".join(f"{k}{v.shape}" for k, v in arrays.items())
        raise InvalidInputError(f"inputs of incompatible shapes: {shapes}") from exc
    if bk.name != "arb":
        for name, a in arrays.items():
            fin = _finite(bk, a)
            if not fin.all():
                raise InvalidInputError(f"{name} has a non-finite value")
            if name in positive and not as_bool(a > 0).all():
                raise InvalidInputError(f"{name} must be > 0")
            if name in allow_zero and not as_bool(a >= 0).all():
                raise InvalidInputError(
                    f"{name} must be >= 0 (the horizontal force on the cable points away from A)"
                )
    return bk, shape, arrays


def _finite(bk, a):
    if bk.name == "float":
        return np.isfinite(a)
    return np.asarray(np.frompyfunc(mpmath.isfinite, 1, 1)(a), dtype=bool)


def _unwrap(shape, *values):
    if shape == ():
        return tuple(v[()] if isinstance(v, np.ndarray) else v for v in values)
    return values


@_float64_guard
def irvine(Fx: Numbers, Fz: Numbers, L0: Numbers, EA: Numbers, mu: Numbers, g: Numbers = G
           ) -> tuple[Any, Any]:
    """Endpoint ``(x, z)`` of a sagging elastic cable, paper eq. 2.

    Parameters
    ----------
    Fx, Fz : float, array or mpmath number
        Force applied by the platform on the cable at B, N; ``Fx >= 0``.
    L0 : float, array or mpmath number
        Unstretched length, m (> 0).
    EA : float
        Axial stiffness ``E A0``, N (> 0).
    mu : float
        Linear density, kg/m (> 0).
    g : float, optional
        Gravitational acceleration, m/s^2.

    Returns
    -------
    x, z : arrays (float64 or object arrays of mpmath numbers) or scalars
        Horizontal and vertical coordinates of B in the cable frame, m. ``x = 0`` at ``Fx = 0``.

    Raises
    ------
    InvalidInputError
        Non-finite values, ``Fx < 0``, non-positive ``L0``, ``EA``, ``mu`` or ``g``, shapes
        that do not broadcast, or values that are not numbers: ``int``, ``float``, numpy
        numbers and arrays, mpmath numbers (and python-flint ``arb`` balls) are accepted;
        ``str``, ``bytes`` and ``bool`` are rejected (a decimal string would be rounded
        silently: pass ``mpmath.mpf("0.1")`` for a decimal at the working precision).
    FloatOverflowError
        float64 overflows for these inputs (magnitudes near 1e150 and beyond).

    Notes
    -----
    Vectorised over any broadcastable shapes. mpmath inputs are evaluated at the working
    precision ``mpmath.mp.dps``; the backend is chosen from the types of the inputs.

    Examples
    --------
    >>> x, z = irvine(100.0, 50.0, 10.0, 1e6, 0.1)
    >>> round(float(x), 12), round(float(z), 12)
    (9.115472783715, 4.107886346848)

    A nearly massless cable is a straight spring along the force, ``L0 (1 + tau / EA)`` long:

    >>> x, z = irvine(3.0, 4.0, 10.0, 1e4, 1e-9, g=1.0)
    >>> bool(np.isclose(x / z, 3 / 4) and np.isclose(np.hypot(x, z), 10 * (1 + 5 / 1e4)))
    True

    mpmath numbers select the mpmath backend, at the working precision:

    >>> import mpmath
    >>> with mpmath.workdps(30):
    ...     x, z = irvine(mpmath.mpf(100), mpmath.mpf(50), mpmath.mpf(10), 1e6, 0.1)
    >>> x
    mpf('9.11547278371536525561203661685195')
    """
    bk, shape, a = _prepare({"Fx": Fx, "Fz": Fz, "L0": L0, "EA": EA, "mu": mu, "g": g})
    x, z = irvine_unchecked(bk, a["Fx"], a["Fz"], a["L0"], a["EA"], a["mu"], a["g"])
    x = np.broadcast_to(x, shape)
    z = np.broadcast_to(z, shape)
    if bk.name == "float":
        x, z = np.array(x), np.array(z)
    return _unwrap(shape, x, z)


@_float64_guard
@shared_docs
def irvine_jacobian(Fx: Numbers, Fz: Numbers, L0: Numbers, EA: Numbers, mu: Numbers, g: Numbers = G
                    ) -> np.ndarray:
    """Partials of eq. 2: array ``(..., 2, 3)`` of ``d(x, z)/d(Fx, Fz, L0)``.

    The expressions are SymPy's derivatives of eq. 2, generated from
    :func:`sagedu.model.irvine_stable_expressions` (no cancellation at high tension).
    They are unbounded at ``Fx = 0`` (the Irvine singularity), where this raises
    :class:`IrvineSingularityError`. They fill the cable's blocks of eq. 6 (``A'``, ``C1``,
    ``C2``).

    Parameters
    ----------
    Fx, Fz, L0, EA, mu, g
        As in :func:`irvine`.

    Returns
    -------
    numpy.ndarray
        Shape ``(..., 2, 3)`` (the broadcast shape of the inputs, then the matrix):
        ``[[dx/dFx, dx/dFz, dx/dL0], [dz/dFx, dz/dFz, dz/dL0]]``; an object array for
        mpmath inputs.

    Raises
    ------
    InvalidInputError, IrvineSingularityError
        As :func:`irvine`.

    Examples
    --------
    The flexibility block is symmetric, and ``dx/dL0 = Fx (1/EA + 1/r2)``:

    >>> J = irvine_jacobian(100.0, 50.0, 10.0, 1e6, 0.1)
    >>> bool(np.isclose(J[0, 1], J[1, 0]))
    True
    >>> r2 = np.hypot(100.0, 50.0 - 0.1 * 9.81 * 10.0)
    >>> bool(np.isclose(J[0, 2], 100.0 * (1 / 1e6 + 1 / r2), rtol=1e-14))
    True
    """
    bk, shape, a = _prepare({"Fx": Fx, "Fz": Fz, "L0": L0, "EA": EA, "mu": mu, "g": g})
    if bk.name != "arb" and as_bool(a["Fx"] == 0).any():
        raise IrvineSingularityError("the Irvine partials are unbounded at Fx = 0")
    k = symbolic.irvine_kernel(1)
    vals = k(bk, a["Fx"], a["Fz"], a["L0"], a["EA"], a["mu"] * a["g"])
    out = bk.zeros((*shape, 2, 3))
    for (row, col), val in zip(k.pattern, vals, strict=True):
        out[..., row, col] = val
    return out


@_float64_guard
def cable_shape(Fx: Numbers, Fz: Numbers, L0: Numbers, EA: Numbers, mu: Numbers, g: Numbers = G,
                num: int = 101) -> tuple[Any, Any, Any]:
    """Points along the cable, from A (``s = 0``) to B (``s = L0``).

    The piece of cable between A and the point at unstretched arc length ``s`` from A is itself
    an Irvine cable of length ``s``, pulled at its lower end by the rest of the cable with the
    force ``(Fx, Fz - w (L0 - s))``; its endpoint is the point sought.

    Parameters
    ----------
    Fx, Fz, L0, EA, mu, g
        As in :func:`irvine`: scalars for one cable, or arrays (broadcast together) for
        several cables at once, evaluated together (a robot's cables:
        :func:`sagedu.model.robot_geometry`).
    num : int, optional
        Number of points per cable, at least 2.

    Returns
    -------
    s, x, z : arrays of shape ``(num,)``, or ``(*shape, num)`` for inputs of ``shape``
        Unstretched arc length from A and the point's coordinates in the cable frame, m.

    Raises
    ------
    InvalidInputError
        ``num < 2``, or data that :func:`irvine` rejects.

    Examples
    --------
    The curve runs from A to the endpoint of eq. 2:

    >>> s, x, z = cable_shape(100.0, 50.0, 10.0, 1e6, 0.1, num=5)
    >>> s.tolist()
    [0.0, 2.5, 5.0, 7.5, 10.0]
    >>> xB, zB = irvine(100.0, 50.0, 10.0, 1e6, 0.1)
    >>> bool(x[0] == z[0] == 0 and np.isclose(x[-1], xB) and np.isclose(z[-1], zB))
    True

    Two cables at once are the two cables one at a time:

    >>> s2, x2, z2 = cable_shape([100.0, 80.0], 50.0, 10.0, 1e6, 0.1, num=5)
    >>> x2.shape, bool((x2[0] == x).all() and (z2[0] == z).all())
    ((2, 5), True)
    """
    if int(num) < 2:
        raise InvalidInputError("num must be at least 2")
    bk, shape, a = _prepare({"Fx": Fx, "Fz": Fz, "L0": L0, "EA": EA, "mu": mu, "g": g})
    # every input with a last axis along the cable: shape (*shape, 1)
    Fx, Fz, L0, EA, mu, g = (np.broadcast_to(a[k], shape)[..., None]
                             for k in ("Fx", "Fz", "L0", "EA", "mu", "g"))
    k = np.arange(num, dtype=float) if bk.name == "float" else \
        np.array(list(range(num)), dtype=object)
    s = L0 * k / (num - 1)
    s[..., -1] = L0[..., 0]  # exactly L0 (L0 * k / k can be off by one ulp)
    inner = s[..., 1:]
    x, z = irvine_unchecked(bk, Fx + 0 * inner, Fz - mu * g * (L0 - inner), inner, EA, mu, g)
    zero = bk.zeros((*shape, 1))
    return s, np.concatenate([zero, x], axis=-1), np.concatenate([zero, z], axis=-1)


@dataclass(frozen=True)
class CableEnds:
    """Forces at both ends of one cable (cable frame, N).

    Attributes
    ----------
    force_on_platform_B : tuple
        What the cable exerts on the platform at B, ``-(Fx, Fz)``.
    force_on_anchor_A : tuple
        What the cable exerts on the winch at A, ``(Fx, Fz - w L0)``.
    tension_B, tension_A : number or array
        Their magnitudes; ``tension_A - tension_B`` never exceeds the cable weight ``w L0``.

    Examples
    --------
    >>> ends = cable_ends(100.0, 50.0, 10.0, 0.1)
    >>> [float(f) for f in ends.force_on_anchor_A]
    [100.0, 40.19]
    >>> bool(abs(ends.tension_A - ends.tension_B) <= 0.1 * 9.81 * 10.0)
    True
    """

    force_on_platform_B: tuple
    force_on_anchor_A: tuple
    tension_B: Any
    tension_A: Any


@_float64_guard
def cable_ends(Fx: Numbers, Fz: Numbers, L0: Numbers, mu: Numbers, g: Numbers = G) -> CableEnds:
    """Tension vectors at both ends of a cable (REFERENCE.md section 1).

    Parameters
    ----------
    Fx, Fz, L0, mu, g
        As in :func:`irvine`.
        (``EA`` is not needed: the forces at the ends do not depend on it.)

    Returns
    -------
    CableEnds
        Scalars for scalar inputs, arrays of the broadcast shape otherwise.

    Raises
    ------
    InvalidInputError
        Data that :func:`irvine` rejects (``EA`` aside): non-finite or non-numeric values,
        ``Fx < 0``, non-positive ``L0``, ``mu`` or ``g``, shapes that do not broadcast.

    Examples
    --------
    The vertical forces at the two ends differ by the cable's weight ``w L0``:

    >>> ends = cable_ends(30.0, -12.0, 5.0, 0.2, g=10.0)
    >>> float(ends.force_on_platform_B[1] + ends.force_on_anchor_A[1])
    -10.0
    """
    bk, shape, a = _prepare({"Fx": Fx, "Fz": Fz, "L0": L0, "mu": mu, "g": g},
                            positive=("L0", "mu", "g"))
    _, v, _ = _weight_terms(bk, a["Fz"], a["mu"], a["g"], a["L0"])
    tB = bk.hypot(a["Fx"], a["Fz"])
    tA = bk.hypot(a["Fx"], v)
    Fx_, Fz_, v_, tB, tA = _unwrap(shape, a["Fx"], a["Fz"], v, tB, tA)
    return CableEnds((-Fx_, -Fz_), (Fx_, v_), tB, tA)


def _start(bk: Backend, x, z, L0, EA, w):
    """Starts for the one-cable inverse problem, element-wise.

    A taut cable (chord >= L0) starts from the straight elastic cable carrying half its own
    weight at each end; a slack one from the inextensible catenary, whose horizontal force
    follows from ``(sinh(l)/l)^2 ~ 1 + l^2/3`` with ``l = w x / (2 Fx)`` and whose vertical
    force at B then follows in closed form from ``z``.
    """
    chord = bk.hypot(x, z)
    taut = as_bool(chord >= L0)
    one = bk.number(1.0)
    chord_safe = bk.where(chord > 0, chord, one)
    # taut: start above the true tension (elastic tension plus the whole weight): from above,
    # the sag, which falls like 1/T^2, is small and Newton sees a nearly linear problem
    T = EA * (chord / L0 - 1) + w * L0
    Fx_t, Fz_t = T * x / chord_safe, T * z / chord_safe + w * L0 / 2
    x_safe = bk.where(x > 0, x, one)
    lam2 = ((L0 * L0 - z * z) / (x_safe * x_safe) - 1) * 3
    lam = bk.where(as_bool(lam2 > 0.04), bk.sqrt(bk.where(lam2 > 0, lam2, one)), 0.2 * one)
    lam = bk.where(as_bool(lam > 50), 50 * one, lam)
    Fx_s = w * x / (2 * lam)
    d, a = w * z, w * L0 / 2
    den = bk.where(taut, one, 4 * a * a - d * d)
    Fz_s = a + d / 2 * bk.sqrt(1 + 4 * Fx_s * Fx_s / den)
    return bk.where(taut, Fx_t, Fx_s), bk.where(taut, Fz_t, Fz_s)


@_float64_guard
def cable_forces(x: Numbers, z: Numbers, L0: Numbers, EA: Numbers, mu: Numbers, g: Numbers = G,
                 tol: float | None = None, max_iter: int = 40,
                 start: tuple[Numbers, ...] | None = None) -> tuple[Any, Any]:
    """The forces ``(Fx, Fz)`` that put the end of a cable of length ``L0`` at ``(x, z)``.

    Damped Newton on eq. 2, element-wise over arrays, that never goes more than 90% of the way
    to ``Fx = 0`` in a step. The Jacobian of eq. 2 is the cable's flexibility matrix,
    symmetric positive definite for ``Fx > 0``, so the solution is unique and the Newton
    direction decreases the residual. Where Newton stalls (a near-vertical cable has ``Fx``
    many decades below its tension; the
    sag of a taut cable varies like 1/T^2: strongly nonlinear), two nested monotone solves take
    over (:func:`_bracketed_forces`), which always converge. A vertical cable (``x = 0``) has
    ``Fx = 0`` and its ``Fz`` is found by a bracketed solve (``z`` increases with ``Fz``).

    Parameters
    ----------
    x, z : float, array or mpmath number
        Endpoint in the cable frame, m; ``x >= 0``.
    L0, EA, mu, g
        As in :func:`irvine`.
    tol : float, optional
        Relative tolerance on the endpoint (relative to ``|x| + |z| + L0``); default ``1e-15``
        in float64 and ``10**(3 - mp.dps)`` in mpmath.
    max_iter : int, optional
        Newton iterations before the bracketed solve takes over.
    start : (Fx, Fz), optional
        A warm start (for example the forces of a nearby solution).

    Returns
    -------
    Fx, Fz : arrays or scalars, with the broadcast shape of the inputs.

    Raises
    ------
    InvalidInputError
        ``x < 0`` (the cable frame's ``x`` axis points towards B), non-finite or non-positive
        data.
    ConvergenceError
        Newton did not reach ``tol``.

    Examples
    --------
    The inverse of :func:`irvine`:

    >>> x, z = irvine(100.0, 50.0, 10.0, 1e6, 0.1)
    >>> Fx, Fz = cable_forces(x, z, 10.0, 1e6, 0.1)
    >>> bool(np.isclose(Fx, 100.0, rtol=1e-12) and np.isclose(Fz, 50.0, rtol=1e-12))
    True

    Arrays are solved element by element, here a slack and a taut cable:

    >>> Fx, Fz = cable_forces(np.array([6.0, 9.0]), np.array([-3.0, -4.0]), 9.5, 1e6, 0.1)
    >>> x, z = irvine(Fx, Fz, 9.5, 1e6, 0.1)
    >>> bool(np.allclose(x, [6.0, 9.0], atol=1e-12) and np.allclose(z, [-3.0, -4.0], atol=1e-12))
    True
    """
    bk, shape, a = _prepare({"x": x, "z": z, "L0": L0, "EA": EA, "mu": mu, "g": g},
                            allow_zero=("x",))
    x, z, L0, EA, mu, g = (np.broadcast_to(a[k], shape).reshape(-1) if shape else
                           a[k].reshape(1) for k in ("x", "z", "L0", "EA", "mu", "g"))
    fast = float64_path() if bk.name == "float" else None
    if fast is not None:
        # the same iteration, one cable at a time, compiled (sagedu.compiled registers it)
        if start is not None:
            start = tuple(np.array(np.broadcast_to(bk.asarray(v), shape).reshape(-1),
                                   dtype=float) for v in start)
        xf, zf, L0f, EAf, muf, gf = (np.array(v, dtype=float) for v in (x, z, L0, EA, mu, g))
        Fx, Fz = fast.cable_forces(xf, zf, L0f, EAf, muf, gf, 1e-15 if tol is None else tol,
                                  max_iter, start)
        if shape == ():
            return Fx[0], Fz[0]
        return Fx.reshape(shape), Fz.reshape(shape)
    w = mu * g
    if tol is None:
        tol = 1e-15 if bk.name == "float" else mpmath.mpf(10) ** (3 - mpmath.mp.dps)
    scale = abs(x) + abs(z) + L0
    vertical = as_bool(x == 0)
    if start is None:
        Fx, Fz = _start(bk, x, z, L0, EA, w)
    else:
        Fx, Fz = (np.broadcast_to(bk.asarray(v), shape).reshape(-1).copy() for v in start)
        Fx = bk.where(as_bool(Fx > 0), Fx, _start(bk, x, z, L0, EA, w)[0])
    one = bk.number(1.0)
    Fx = bk.where(vertical, one, Fx)
    k = symbolic.irvine_kernel(1)

    def norm(Fx, Fz):
        xi, zi = irvine_unchecked(bk, Fx, Fz, L0, EA, mu, g)
        rx, rz = xi - x, zi - z
        return rx, rz, np.maximum(abs(rx), abs(rz)) if bk.name == "float" else \
            np.array([max(abs(p), abs(q)) for p, q in zip(rx, rz, strict=True)], dtype=object)

    rx, rz, nrm = norm(Fx, Fz)
    done = vertical | as_bool(nrm <= tol * scale)
    for _ in range(max_iter):
        if done.all():
            break
        vals = dict(zip(k.pattern, k(bk, Fx, Fz, L0, EA, w), strict=True))
        jx1, jx2 = vals[(0, 0)], vals[(0, 1)]
        jz1, jz2 = vals[(1, 0)], vals[(1, 1)]
        det = jx1 * jz2 - jx2 * jz1
        dFx = -(jz2 * rx - jx2 * rz) / det
        dFz = -(-jz1 * rx + jx1 * rz) / det
        # never go more than 90% of the way to Fx = 0 in one step
        t = bk.where(as_bool(Fx + dFx <= 0), 0.9 * Fx / -bk.where(dFx < 0, dFx, -one), one)
        t = bk.where(done, 0 * one, t)
        for _ls in range(40):
            nFx, nFz = Fx + t * dFx, Fz + t * dFz
            nrx, nrz, nn = norm(nFx, nFz)
            ok = done | as_bool(nn < (1 - 1e-4 * t) * nrm) | as_bool(nn <= tol * scale)
            if ok.all():
                break
            t = bk.where(ok, t, t / 2)
        else:
            # no decrease anywhere along the Newton direction: that is convergence if the
            # residual is already at the rounding level of the endpoint, failure otherwise
            stalled = ~ok & as_bool(nrm <= 1e3 * tol * scale)
            done = done | stalled
            if not (ok | stalled).all():
                break
            t = bk.where(ok, t, 0 * one)
            nFx, nFz = Fx + t * dFx, Fz + t * dFz
            nrx, nrz, nn = norm(nFx, nFz)
        Fx, Fz, rx, rz, nrm = nFx, nFz, nrx, nrz, nn
        done = done | as_bool(nrm <= tol * scale)
    for i in np.flatnonzero(~done):
        # Newton stalled (strongly nonlinear sag of a taut or near-vertical cable): the nested
        # monotone solve always converges
        Fx[i], Fz[i] = _bracketed_forces(bk, x[i], z[i], L0[i], EA[i], mu[i], g[i], tol)
    for i in np.flatnonzero(vertical):
        Fx[i] = 0 * one
        Fz[i] = _Fz_at(bk, 0 * L0[i], z[i], L0[i], EA[i], mu[i], g[i], tol)
    if shape == ():
        return Fx[0], Fz[0]
    return Fx.reshape(shape), Fz.reshape(shape)


def _endpoint(bk, h, Fz, L0, EA, mu, g):
    """Eq. 2 for one cable, ``(x, z)`` as scalars of the backend (a float64 or an mpf: numpy
    gives 0-d arrays, and mpmath's element-wise functions plain numbers)."""
    x, z = irvine_unchecked(bk, bk.asarray(h), bk.asarray(Fz), L0, EA, mu, g)
    return np.asarray(x)[()], np.asarray(z)[()]


def _Fz_at(bk, h, z, L0, EA, mu, g, tol):
    """The ``Fz`` for which a cable with horizontal force ``h`` ends at height ``z``.

    ``z`` increases with ``Fz`` (``dz/dFz = L0/EA + (Fz/r1 - (Fz - w L0)/r2)/w > 0``), so the
    root is unique and a bracket found by doubling holds it.
    """
    def zf(Fz):
        return _endpoint(bk, h, Fz, L0, EA, mu, g)[1] - z

    w = mu * g
    lo, hi = -(w * L0 + abs(h) + 1), w * L0 + abs(h) + 1
    flo, fhi = zf(lo), zf(hi)
    while flo > 0:
        lo = 2 * lo
        flo = zf(lo)
    while fhi < 0:
        hi = 2 * hi
        fhi = zf(hi)
    return monotone_root(zf, (), lo, hi, flo, fhi, tol * (abs(lo) + abs(hi) + w * L0))


def _bracketed_forces(bk, x, z, L0, EA, mu, g, tol):
    """``(Fx, Fz)`` by two nested monotone solves (global, slower than Newton).

    With ``Fz(h)`` from :func:`_Fz_at`, ``x(h, Fz(h))`` increases with ``h``: its derivative is
    ``det(K) / (dz/dFz) > 0`` for the positive definite flexibility K of eq. 2. So the root in
    ``log h`` is unique; it is bracketed by decades.
    """
    w = mu * g

    def gx(xi):
        h = _exp_scalar(bk, xi)
        return _endpoint(bk, h, _Fz_at(bk, h, z, L0, EA, mu, g, tol), L0, EA, mu, g)[0] - x

    xi0 = _log_scalar(bk, w * L0 + EA * 1e-6)
    lo, hi = xi0 - 2, xi0 + 2
    flo, fhi = gx(lo), gx(hi)
    while flo > 0:
        lo = lo - 5
        flo = gx(lo)
        if lo < -700:
            raise ConvergenceError("cable_forces: no bracket for Fx")
    while fhi < 0:
        hi = hi + 5
        fhi = gx(hi)
        if hi > 700:
            raise ConvergenceError("cable_forces: no bracket for Fx")
    xi = monotone_root(gx, (), lo, hi, flo, fhi, tol * (1 + abs(lo) + abs(hi)))
    h = _exp_scalar(bk, xi)
    Fz = _Fz_at(bk, h, z, L0, EA, mu, g, tol)
    # the nested solves leave the last digits to the bracket widths: a few Newton steps on the
    # 2 x 2 system, each kept only if it lowers the residual, recover them
    k = symbolic.irvine_kernel(1)

    def res(h, Fz):
        xi_, zi_ = _endpoint(bk, h, Fz, L0, EA, mu, g)
        return xi_ - x, zi_ - z

    rx, rz = res(h, Fz)
    for _ in range(4):
        vals = dict(zip(k.pattern, k(bk, h, Fz, L0, EA, w), strict=True))
        a, b, c, d = vals[(0, 0)], vals[(0, 1)], vals[(1, 0)], vals[(1, 1)]
        det = a * d - b * c
        dh, dFz = -(d * rx - b * rz) / det, -(-c * rx + a * rz) / det
        if not h + dh > 0:
            break
        nrx, nrz = res(h + dh, Fz + dFz)
        if max(abs(nrx), abs(nrz)) >= max(abs(rx), abs(rz)):
            break
        h, Fz, rx, rz = h + dh, Fz + dFz, nrx, nrz
    return h, Fz


def _exp_scalar(bk, a):
    return mpmath.exp(a) if bk.name == "mpmath" else math.exp(a)


def _log_scalar(bk, a):
    return mpmath.log(a) if bk.name == "mpmath" else math.log(a)
