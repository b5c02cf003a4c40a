"""Exceptions raised by sagedu.

Every error the package raises on purpose derives from :class:`SageduError`, so that a
caller (or a notebook cell) can catch the package's own complaints without hiding a bug.
"""

from __future__ import annotations

__all__ = [
    "SageduError",
    "InvalidInputError",
    "InvalidRobotError",
    "UnknownPresetError",
    "IrvineSingularityError",
    "ConvergenceError",
    "NoSolutionError",
    "FloatOverflowError",
    "Interrupted",
]


class SageduError(Exception):
    """Base class of every exception raised by sagedu."""


class InvalidInputError(SageduError, ValueError):
    """An argument has the wrong shape, a non-finite value or a value outside its domain."""


class InvalidRobotError(InvalidInputError):
    """A robot description (file or arguments) is malformed or physically meaningless."""


class UnknownPresetError(InvalidRobotError, KeyError):
    """A preset robot name that sagedu does not ship."""

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0]) if self.args else ""


class IrvineSingularityError(SageduError, ArithmeticError):
    """A quantity is evaluated at Fx = 0, where the Irvine partials are unbounded."""


class ConvergenceError(SageduError, ArithmeticError):
    """An iterative solver stopped without meeting its tolerance."""


class NoSolutionError(SageduError):
    """A problem that provably, or by the documented search, has no solution."""


class FloatOverflowError(SageduError, OverflowError):
    """A float64 evaluation overflows (or turns invalid) for these inputs.

    The values are too large for double precision in this formula; mpmath numbers (any
    exponent) do not have that limit.
    """


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during a long computation, with what was completed before it.

    A :class:`KeyboardInterrupt`, so that it stops the caller as Ctrl-C does; ``partial`` is
    the part of the result that was complete (a :class:`sagedu.SolutionSet` marked
    ``partial = True``, the rows done, ...), or None. The CLI prints it, says "interrupted" and
    exits with status 130.
    """

    def __init__(self, partial=None, what: str = ""):
        super().__init__(what or "interrupted")
        self.partial = partial
        self.what = what
