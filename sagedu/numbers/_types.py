"""Names for what the numeric layers pass around, for annotations (paper eq. 2-7 take numbers of
any backend: float64, mpmath or arb).

Aliases of :data:`typing.Any` as far as a type checker goes (a numpy object array of mpmath
numbers and a float64 array are one static type); they say to a reader what is expected.
"""

from typing import Any, TypeAlias

__all__ = ["Numbers", "PoseLike"]

#: A number or an array of numbers of one backend (float64, mpmath or arb), or what
#: :meth:`sagedu.numbers.Backend.asarray` converts (lists, exact inputs).
Numbers: TypeAlias = Any

#: A :class:`sagedu.model.Pose` or its 3 or 6 coordinates (numbers of any backend).
PoseLike: TypeAlias = Any
