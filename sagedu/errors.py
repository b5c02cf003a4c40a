"""Exceptions raised by sagedu.

Every error the package raises on purpose derives from :class:`SageduError`, so that a
caller (or a notebook cell) can catch the package's own complaints without hiding a bug.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "SageduError",
    "InvalidInputError",
    "InvalidRobotError",
    "UnknownPresetError",
    "IrvineSingularityError",
    "ConvergenceError",
    "NoSolutionError",
    "SingularMatrixError",
    "FloatOverflowError",
    "Interrupted",
]


class SageduError(Exception):
    """Base class of every exception raised by sagedu.

    Examples
    --------
    Catching it catches every complaint of the package, and nothing else:

    >>> from sagedu import irvine
    >>> try:
    ...     irvine(1.0, 0.0, -2.0, 1e6, 0.1)
    ... except SageduError as exc:
    ...     print(type(exc).__name__, "-", exc)
    InvalidInputError - L0 must be > 0
    """


class InvalidInputError(SageduError, ValueError):
    """An argument has the wrong shape, a non-finite value or a value outside its domain.

    It is also a :class:`ValueError`, so code written against the standard library's
    convention catches it too.

    Examples
    --------
    >>> from sagedu import irvine
    >>> try:
    ...     irvine(-1.0, 0.0, 2.0, 1e6, 0.1)
    ... except ValueError as exc:
    ...     print(isinstance(exc, InvalidInputError), str(exc).split(" (")[0])
    True Fx must be >= 0
    """


class InvalidRobotError(InvalidInputError):
    """A robot description (file or arguments) is malformed or physically meaningless.

    Examples
    --------
    >>> from sagedu import Robot
    >>> try:
    ...     Robot.from_dict({"name": "no cables"})
    ... except InvalidRobotError as exc:
    ...     print(isinstance(exc, InvalidInputError))
    True
    """


class UnknownPresetError(InvalidRobotError, KeyError):
    """A preset robot name that sagedu does not ship.

    A :class:`KeyError` as well (a preset is looked up by name), whose message is printed
    without the quotes that ``KeyError`` adds.

    Examples
    --------
    >>> from sagedu import robots
    >>> try:
    ...     robots.preset("hexapod")
    ... except KeyError as exc:
    ...     print(exc)
    unknown preset robot 'hexapod'; presets are marionet-crane, cogiro, symmetric-six
    """

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0]) if self.args else ""


class IrvineSingularityError(SageduError, ArithmeticError):
    """A quantity is evaluated at Fx = 0, where the Irvine partials are unbounded.

    ``Fx = 0`` is the removable singularity of eq. 2 (paper section III): the endpoint is
    defined there (``x = 0``), its partials are not.

    Examples
    --------
    >>> from sagedu import irvine, irvine_jacobian
    >>> float(irvine(0.0, 5.0, 2.0, 1e6, 0.1)[0])
    0.0
    >>> try:
    ...     irvine_jacobian(0.0, 5.0, 2.0, 1e6, 0.1)
    ... except IrvineSingularityError as exc:
    ...     print(exc)
    the Irvine partials are unbounded at Fx = 0
    """


class ConvergenceError(SageduError, ArithmeticError):
    """An iterative solver stopped without meeting its tolerance.

    Examples
    --------
    A Newton run that stopped early keeps its last iterate; asking for the solution raises:

    >>> from sagedu import NewtonResult
    >>> run = NewtonResult(u=None, converged=False, iterations=60, residual_norm=0.3,
    ...                    step_norm=0.1, message="iteration limit")
    >>> try:
    ...     run.solution
    ... except ConvergenceError as exc:
    ...     print(exc)
    Newton did not converge: iteration limit
    """


class SingularMatrixError(SageduError, ArithmeticError):
    """A linear solve met a singular matrix, or (in ball arithmetic) one that could not be
    proved nonsingular on its balls.

    Examples
    --------
    >>> issubclass(SingularMatrixError, ArithmeticError)
    True
    """


class NoSolutionError(SageduError):
    """A problem that provably, or by the documented search, has no solution.

    Examples
    --------
    >>> issubclass(NoSolutionError, SageduError), issubclass(NoSolutionError, ValueError)
    (True, False)
    """



class FloatOverflowError(SageduError, OverflowError):
    """A float64 evaluation overflows (or turns invalid) for these inputs.

    The values are too large for double precision in this formula; mpmath numbers (any
    exponent) do not have that limit.

    Examples
    --------
    >>> import mpmath
    >>> from sagedu import irvine
    >>> try:
    ...     irvine(1e200, 1e200, 1e200, 1e6, 0.1)
    ... except FloatOverflowError as exc:
    ...     print(str(exc).split(" (")[0])
    irvine: float64 cannot evaluate eq. 2 for these inputs
    >>> x, z = irvine(mpmath.mpf(1e200), mpmath.mpf(1e200), mpmath.mpf(1e200), 1e6, 0.1)
    >>> bool(x > 0)
    True
    """


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a long computation, with what was completed before it.

    A :class:`KeyboardInterrupt`, so that it stops the caller as Ctrl-C does; ``partial`` is
    the part of the result that was complete (a :class:`sagedu.SolutionSet` marked
    ``partial = True``, the rows done, ...), or None. The CLI prints it, says "interrupted" and
    exits with status 130.

    Parameters
    ----------
    partial : object, optional
        The completed part of the result.
    what : str, optional
        What was interrupted (the message).

    Examples
    --------
    >>> try:
    ...     raise Interrupted(partial=[1, 2], what="IK search")
    ... except KeyboardInterrupt as exc:
    ...     print(exc, exc.partial)
    IK search [1, 2]
    """

    def __init__(self, partial: Any = None, what: str = "") -> None:
        super().__init__(what or "interrupted")
        self.partial = partial
        self.what = what
