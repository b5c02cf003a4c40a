"""Where a compiled float64 path plugs in below the layer that provides it.

:mod:`sagedu.compiled` sits above the model (its kernels are printed from the model's SymPy
derivation), yet :func:`sagedu.model.cable_forces`, the one-cable inverse of eq. 2, runs
compiled in float64 too. So that nothing below :mod:`sagedu.compiled` imports it, it
registers its loops here when it is imported (``import sagedu`` imports it), and the model
asks for them: :func:`float64_path` is the registered path while it is enabled, else None
(then the numpy loops run, with the same results to rounding).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = ["Float64Path", "register_float64_path", "float64_path"]


@dataclass(frozen=True)
class Float64Path:
    """The compiled loops a layer below :mod:`sagedu.compiled` may call.

    Attributes
    ----------
    enabled : callable
        ``enabled()`` is True while the path is on (``SAGEDU_JIT``, ``sagedu.compiled.use``).
    cable_forces : callable
        The loop of :func:`sagedu.model.cable_forces` on validated 1-D float64 arrays:
        ``cable_forces(x, z, L0, EA, mu, g, tol, max_iter, start) -> (Fx, Fz)``.
    """

    enabled: Callable[[], bool]
    cable_forces: Callable[..., Any]


_registered: list[Float64Path] = []


def register_float64_path(path: Float64Path) -> None:
    """Make ``path`` the compiled float64 path (the last registered wins).

    Parameters
    ----------
    path : Float64Path
    """
    _registered[:] = [path]


def float64_path() -> Float64Path | None:
    """The registered compiled path if it is enabled now, else None.

    Returns
    -------
    Float64Path or None

    Examples
    --------
    >>> import sagedu.compiled as compiled
    >>> with compiled.use(False):
    ...     float64_path() is None
    True
    """
    if _registered and _registered[0].enabled():
        return _registered[0]
    return None
