"""Helpers for the teaching notebooks: run mode and small numerical demonstrations.

The notebooks in ``notebooks/`` hold prose, calls and prints only; what they compute lives
here (or in the rest of the package) so that it is tested and reused.

* :func:`ci_mode` and :func:`sweep_points` -- shorten long sweeps when run under CI.
* :func:`naive_irvine` -- eq. 2 exactly as printed, evaluated in float64 (the formula whose
  cancellation :func:`sagedu.irvine` avoids).
* :func:`cancellation_study` -- relative errors of the naive formula and of
  :func:`sagedu.irvine` against a high-precision mpmath reference.
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass

import mpmath
import numpy as np
from numpy.typing import ArrayLike

from sagedu.errors import InvalidInputError
from sagedu.model._cable import G, irvine

__all__ = ["ci_mode", "sweep_points", "naive_irvine", "CancellationStudy", "cancellation_study"]

_FALSE = {"", "0", "false", "no", "off"}


def ci_mode() -> bool:
    """Whether notebooks should run short (continuous integration, tests).

    Returns
    -------
    bool
        ``True`` when ``SAGEDU_CI`` is set to anything but ``0``/``false``/``no``/``off``,
        or, when ``SAGEDU_CI`` is unset, when ``CI`` is ``true`` or ``1`` (what CI services
        set). ``SAGEDU_CI=0`` forces full runs even under CI.

    Examples
    --------
    >>> import os
    >>> saved = os.environ.get("SAGEDU_CI")
    >>> os.environ["SAGEDU_CI"] = "off"
    >>> ci_mode()
    False
    >>> os.environ["SAGEDU_CI"] = "1"
    >>> ci_mode()
    True
    >>> if saved is None:
    ...     del os.environ["SAGEDU_CI"]
    ... else:
    ...     os.environ["SAGEDU_CI"] = saved
    """
    own = os.environ.get("SAGEDU_CI")
    if own is not None:
        return own.strip().lower() not in _FALSE
    return os.environ.get("CI", "").strip().lower() in {"true", "1"}


def sweep_points(full: int, short: int) -> int:
    """Number of points of a sweep: ``short`` in :func:`ci_mode`, ``full`` otherwise.

    Only figures and ignored outputs may depend on this number: a notebook's checked outputs
    must be the same in both modes.

    Parameters
    ----------
    full, short : int
        The number of points of the interactive and of the CI run.

    Returns
    -------
    int

    Examples
    --------
    >>> sweep_points(400, 40) == (40 if ci_mode() else 400)
    True
    """
    return int(short) if ci_mode() else int(full)


@functools.cache
def _naive_function():
    import sympy as sp

    import sagedu.model._symbolic as symbolic

    Fx, Fz, L0, EA, w = sp.symbols("F_x F_z L_0 EA w")
    x, z = symbolic.irvine_expressions(Fx, Fz, L0, EA, w)
    # plain numpy evaluation of the printed formula: this is the cancellation-prone version
    return sp.lambdify((Fx, Fz, L0, EA, w), (x, z), modules="numpy")


def naive_irvine(Fx: ArrayLike, Fz: ArrayLike, L0: ArrayLike, EA: float, mu: float,
                 g: float = G) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 2 evaluated as printed, in float64 (``numpy.arcsinh``, ``numpy.sqrt``).

    This is :func:`sagedu.model.irvine_expressions` turned into numpy code by
    ``sympy.lambdify``, with no rewriting. For a near-vertical cable (``|Fz| >> Fx`` and
    ``|Fz| >> mu g L0``) the differences ``asinh(Fz/Fx) - asinh((Fz - w L0)/Fx)`` and
    ``sqrt(Fx^2 + Fz^2) - sqrt(Fx^2 + (Fz - w L0)^2)`` subtract nearly equal numbers and lose
    about ``log10(|Fz| / (w L0))`` digits. ``Fx = 0`` is not allowed (division by zero).

    Parameters
    ----------
    Fx, Fz, L0, EA, mu, g
        As in :func:`sagedu.irvine` (float64 only).

    Returns
    -------
    x, z : float or ndarray
        Endpoint of the cable in its frame, m.

    Raises
    ------
    InvalidInputError
        Some ``Fx <= 0``.

    Examples
    --------
    A near-vertical cable carrying 5 kN, ``log10(Fz / (w L0))`` = 4.8: the printed formula
    loses about that many digits of ``z``, :func:`sagedu.irvine` none:

    >>> import mpmath
    >>> from sagedu import irvine
    >>> _, z = naive_irvine(1e-2, 5e3, 0.1, 1e6, 0.079)
    >>> _, z_sagedu = irvine(1e-2, 5e3, 0.1, 1e6, 0.079)
    >>> with mpmath.workdps(40):
    ...     _, z_ref = irvine(mpmath.mpf(1e-2), mpmath.mpf(5e3), mpmath.mpf(0.1), 1e6, 0.079)
    ...     errors = [float(abs((mpmath.mpf(float(v)) - z_ref) / z_ref)) for v in (z, z_sagedu)]
    >>> bool(1e-13 < errors[0] < 1e-10), bool(errors[1] < 1e-15)
    (True, True)
    """
    args = [np.asarray(a, dtype=float) for a in (Fx, Fz, L0, EA)]
    if np.any(args[0] <= 0):
        raise InvalidInputError("naive_irvine needs Fx > 0 (the printed formula divides by Fx)")
    x, z = _naive_function()(*args, float(mu) * float(g))
    return x, z


@dataclass(frozen=True)
class CancellationStudy:
    """Relative errors of two float64 evaluations of eq. 2 over a set of cables.

    Attributes
    ----------
    n : int
        Number of cables.
    naive_x, naive_z, sagedu_x, sagedu_z : ndarray
        Relative errors ``|value - reference| / |reference|`` per cable, where the reference
        is :func:`sagedu.irvine` in mpmath at ``dps`` digits.
    dps : int
        Digits of the reference.

    Examples
    --------
    See :func:`cancellation_study`.
    """

    n: int
    naive_x: np.ndarray
    naive_z: np.ndarray
    sagedu_x: np.ndarray
    sagedu_z: np.ndarray
    dps: int

    @staticmethod
    def order(errors: np.ndarray) -> int:
        """Decimal order of magnitude of the median error, ``round(log10(median))``.

        The median over many cables, unlike one cable's error, does not move when a libm
        rounds one ``asinh`` differently; errors below 1e-17 count as 1e-17.

        Parameters
        ----------
        errors : ndarray
            Relative errors.

        Returns
        -------
        int

        Examples
        --------
        >>> CancellationStudy.order(np.array([1e-10, 3e-10, 1e-9])), CancellationStudy.order([0.0])
        (-10, -17)
        """
        return round(math.log10(max(float(np.median(errors)), 1e-17)))


def cancellation_study(n: int = 200, seed: int = 0, dps: int = 50, EA: float = 4e5 * math.pi,
                       mu: float = 0.079, g: float = G) -> CancellationStudy:
    """Errors of the naive and of sagedu's eq. 2 for random near-vertical cables.

    The cables hang almost vertically under a heavy load: ``Fx`` log-uniform in
    ``[1e-3, 1] N``, ``Fz`` log-uniform in ``[1e3, 1e4] N`` and ``L0`` log-uniform in
    ``[0.05, 1] m``, so ``Fz / (mu g L0)`` is between about 1.3e3 and 2.6e5.

    Parameters
    ----------
    n : int
        Number of random cables (fixed ``seed``: the same cables every run).
    seed : int
        Seed of the random cables.
    dps : int
        Decimal digits of the mpmath reference.
    EA, mu, g : float
        The cables' axial stiffness (N), linear density (kg/m) and gravity (m/s^2).

    Returns
    -------
    CancellationStudy

    Examples
    --------
    The printed formula loses five or more digits; sagedu's keeps all but the last:

    >>> study = cancellation_study(n=20)
    >>> study.order(study.naive_x) >= -12, study.order(study.sagedu_x) <= -15
    (True, True)
    """
    rng = np.random.default_rng(seed)
    Fx = 10 ** rng.uniform(-3, 0, n)
    Fz = 10 ** rng.uniform(3, 4, n)
    L0 = 10 ** rng.uniform(math.log10(0.05), 0, n)
    nx, nz = naive_irvine(Fx, Fz, L0, EA, mu, g)
    sx, sz = irvine(Fx, Fz, L0, EA, mu, g)
    with mpmath.workdps(dps):
        Fx_mp, Fz_mp, L0_mp = (np.array([mpmath.mpf(float(v)) for v in a], dtype=object)
                               for a in (Fx, Fz, L0))
        rx, rz = irvine(Fx_mp, Fz_mp, L0_mp, mpmath.mpf(EA), mpmath.mpf(mu), mpmath.mpf(g))

        def rel(approx, ref):
            return np.array([float(abs((mpmath.mpf(float(a)) - r) / r))
                             for a, r in zip(approx, ref, strict=True)])

        return CancellationStudy(n, rel(nx, rx), rel(nz, rz), rel(sx, rx), rel(sz, rz), dps)
