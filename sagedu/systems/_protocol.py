"""What every system of sagedu offers: the :class:`SquareSystem` protocol (paper eq. 2-7 and the
augmented systems of the analyses), and what is computed from that alone.

A system is a map ``F: R^n_unknowns -> R^n_equations`` with named unknowns, natural scales and
the unknowns that must stay positive; Newton (:func:`sagedu.solvers.newton`), the
certificates (:func:`sagedu.solvers.certify`), the walk and the tracers ask for nothing else.
:class:`~sagedu.systems.System` (the kinematic equations) and the augmented systems of
:mod:`sagedu.analyses` (``MooreSpence``, ``DeterminantSystem``, ``Pinned``, ``LengthCurve``,
``FoldCurve``, ``CombinedSystem``) all satisfy it; ``is_square`` says whether one is square
(``FoldCurve`` is a curve: one unknown more).
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from sagedu.numbers._backend import Backend

__all__ = ["SquareSystem", "DifferentiableSystem", "OneEquationMore", "scaled_jacobian"]


@runtime_checkable
class SquareSystem(Protocol):
    """The interface of every system: shape, names, scales, residual and Jacobian.

    The methods take the unknown vector ``u`` (float64, mpmath or arb numbers) and an optional
    backend positionally (the augmented systems name their vector ``w`` or ``y``).

    Examples
    --------
    >>> from sagedu.paper import marionet_ik
    >>> robot, ik, u = marionet_ik()
    >>> isinstance(ik, SquareSystem), isinstance(ik.free("x"), SquareSystem)
    (True, True)
    >>> isinstance(object(), SquareSystem)
    False
    """

    @property
    def n_unknowns(self) -> int:
        """Length of the unknown vector."""
        ...

    @property
    def n_equations(self) -> int:
        """Number of equations."""
        ...

    @property
    def is_square(self) -> bool:
        """Whether there are as many equations as unknowns (Newton and the certificates ask)."""
        ...

    @property
    def names(self) -> list[str]:
        """Names of the unknowns, in order."""
        ...

    @property
    def positive(self) -> np.ndarray:
        """Indices of the unknowns that must stay > 0 (lengths ``L0``, forces ``Fx``)."""
        ...

    @property
    def equation_scale(self) -> np.ndarray:
        """Natural size of each equation (m for the geometric rows, the platform's weight for
        the static ones)."""
        ...

    def unknown_scale(self, u: Any, /) -> np.ndarray:
        """Natural size of each unknown at ``u`` (positive float64)."""
        ...

    def residual(self, u: Any, bk: Backend | None = None, /) -> np.ndarray:
        """``F(u)``, in the backend of ``u`` (or ``bk``)."""
        ...

    def jacobian(self, u: Any, bk: Backend | None = None, /) -> np.ndarray:
        """``dF/du`` at ``u``."""
        ...


@runtime_checkable
class DifferentiableSystem(SquareSystem, Protocol):
    """A :class:`SquareSystem` with its higher derivatives, as the Kantorovich certificate
    needs (:func:`sagedu.solvers.certify` bounds the second derivatives over a box)."""

    def derivatives(self, u: Any, order: int, bk: Backend | None = None, /) -> Any:
        """Sparse ``order``-th derivatives ``(rows, cols, vals)`` at ``u``."""
        ...


class OneEquationMore:
    """A mixin for a system built on another, ``inner``, with its unknowns and one equation
    more (:class:`sagedu.analyses.DeterminantSystem`: a determinant;
    :class:`sagedu.analyses.Pinned`: a pinned unknown). The class says which system is
    ``inner``.

    Examples
    --------
    >>> from sagedu.paper import marionet_ik
    >>> robot, ik, u = marionet_ik()
    >>> class Extended(OneEquationMore):
    ...     inner = ik
    >>> Extended().n_unknowns == ik.n_unknowns, Extended().n_equations - ik.n_equations
    (True, 1)
    """

    inner: Any

    @property
    def n_unknowns(self) -> int:
        """Those of ``inner``."""
        return self.inner.n_unknowns

    @property
    def n_equations(self) -> int:
        """Those of ``inner``, and the one more."""
        return self.inner.n_equations + 1

    @property
    def names(self) -> list[str]:
        """The names of ``inner``'s unknowns."""
        return self.inner.names


def scaled_jacobian(system: SquareSystem, u: ArrayLike) -> np.ndarray:
    """The Jacobian at ``u`` in natural units, float64: rows divided by the equations' scales,
    columns multiplied by the unknowns' (``diag(1/equation_scale) J diag(unknown_scale)``).

    The scaling under which :func:`sagedu.analyses.classify` decides ranks and the
    continuation and curve tracers compare determinants and singular values, so that metres,
    newtons and radians weigh alike.

    Parameters
    ----------
    system : SquareSystem
        A :class:`~sagedu.systems.System` or an augmented system.
    u : array (n_unknowns,)
        The state.

    Returns
    -------
    ndarray (n_equations, n_unknowns)

    Examples
    --------
    >>> from sagedu.paper import marionet_ik
    >>> robot, system, u = marionet_ik()
    >>> J = scaled_jacobian(system, u)
    >>> J.shape, bool(np.isfinite(J).all())
    ((18, 18), True)
    """
    u = np.asarray(u, dtype=float)
    J = np.asarray(system.jacobian(u), dtype=float)
    es = np.asarray(system.equation_scale, dtype=float)
    return J / es[:, None] * np.asarray(system.unknown_scale(u), dtype=float)[None, :]
