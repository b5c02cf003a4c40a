"""Which quantities of the kinematic equations are unknown, and in which order (paper eq. 6-7).

Unknowns are ordered as in the paper's block matrices: free pose coordinates first, then one
block of n values per cable quantity, in the order ``L0, Fx, Fz, alpha``, then single cable
quantities (``extra``). Equations: the 2n Irvine equations ``E_I`` (interleaved per cable:
``x_1, z_1, x_2, z_2, ...``), then the n equations ``E_alpha`` when ``alpha`` is unknown, then
the 6 static equations ``E_s``. A :class:`Layout` knows the names, the natural scales and where
each derivative of a per-cable kernel lands in the Jacobian; it evaluates nothing.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from sagedu.errors import InvalidInputError
from sagedu.model._pose import COORDINATES

__all__ = ["BLOCKS", "Layout", "IK_LAYOUT", "FK_LAYOUT"]

BLOCKS = ("L0", "Fx", "Fz", "alpha")


@dataclass(frozen=True)
class Layout:
    """Which quantities are unknowns, and how they are ordered.

    Parameters
    ----------
    pose_unknowns : tuple of str
        Pose coordinates (names in ``sagedu.model.COORDINATES``) that are unknowns, in order.
    blocks : tuple of str
        Per-cable quantities that are unknowns, a subsequence of ``("L0", "Fx", "Fz",
        "alpha")``. ``E_alpha`` rows are present exactly when ``alpha`` is unknown.
    extra : tuple of (str, int)
        Single-cable quantities outside the blocks that are unknowns too, as ``(name, i)``
        with ``i`` the cable's index from 0 (for example the ``L0`` of the cable whose length
        is the parameter of a fold, appended after the blocks).

    Raises
    ------
    InvalidInputError
        An unknown pose coordinate or block name, a coordinate listed twice, blocks out of
        order, or an ``extra`` quantity that is in the blocks.

    Examples
    --------
    The FK of section IV: 6 pose unknowns and three blocks, ``3n + 6`` unknowns and equations:

    >>> FK_LAYOUT.n_unknowns(8), FK_LAYOUT.n_equations(8)
    (30, 30)
    >>> Layout(("z",), ("Fx", "Fz"), extra=(("L0", 0),)).unknown_names(2)
    ['z_g', 'Fx_1', 'Fx_2', 'Fz_1', 'Fz_2', 'L0_1']
    >>> Layout((), ("Fz", "Fx"))
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: blocks must be an ordered subset of ('L0', 'Fx', 'Fz', 'alpha')
    """

    pose_unknowns: tuple[str, ...] = ()
    blocks: tuple[str, ...] = ("L0", "Fx", "Fz")
    extra: tuple[tuple[str, int], ...] = ()

    def __post_init__(self):
        for name, i in self.extra:
            if name not in BLOCKS or name in self.blocks or i < 0:
                raise InvalidInputError(f"extra unknown {(name, i)!r} is not a single-cable "
                                        "quantity outside the blocks")
        for c in self.pose_unknowns:
            if c not in COORDINATES:
                raise InvalidInputError(
                    f"{c!r} is not a pose coordinate; expected one of {', '.join(COORDINATES)}"
                )
        if len(set(self.pose_unknowns)) != len(self.pose_unknowns):
            raise InvalidInputError("a pose coordinate is listed twice")
        if tuple(b for b in BLOCKS if b in self.blocks) != tuple(self.blocks):
            raise InvalidInputError(f"blocks must be an ordered subset of {BLOCKS}")

    @property
    def alpha_rows(self) -> bool:
        """Whether the ``E_alpha`` rows (eq. 3) are equations: exactly when alpha is unknown."""
        return "alpha" in self.blocks

    def n_unknowns(self, n: int) -> int:
        """Number of unknowns for a robot of ``n`` cables.

        Parameters
        ----------
        n : int
            Number of cables (the robot's ``n``).

        Returns
        -------
        int
            The pose unknowns, one entry of each block per cable, and the extra unknowns.

        Examples
        --------
        >>> IK_LAYOUT.n_unknowns(6)
        18
        """
        return len(self.pose_unknowns) + n * len(self.blocks) + len(self.extra)

    def n_equations(self, n: int) -> int:
        """Number of equations for ``n`` cables: ``2n`` (E_I), ``n`` (E_alpha) if present, 6.

        Parameters
        ----------
        n : int
            The robot's cable count.

        Returns
        -------
        int

        Examples
        --------
        >>> IK_LAYOUT.n_equations(6), FK_LAYOUT.n_equations(6)
        (18, 24)
        """
        return 2 * n + (n if self.alpha_rows else 0) + 6

    def unknown_scale(self, L0: ArrayLike, Fx: ArrayLike, Fz: ArrayLike) -> np.ndarray:
        """Natural size of each unknown, in this layout's order.

        m for lengths and positions, rad for angles, and the larger force component of its
        cable (at least 1 N) for forces: dividing a Jacobian's columns by these (and its rows
        by :meth:`equation_scale`) makes ranks and norms independent of units.

        Parameters
        ----------
        L0, Fx, Fz : array_like (n,)
            The state's rest lengths (m) and forces (N); converted to float64.

        Returns
        -------
        ndarray (n_unknowns,)

        Examples
        --------
        >>> IK_LAYOUT.unknown_scale([10.0], [0.5], [-200.0]).tolist()
        [10.0, 200.0, 200.0]
        """
        L0, Fx, Fz = (np.asarray(a, dtype=float).ravel() for a in (L0, Fx, Fz))
        force = np.maximum(np.maximum(np.abs(Fx), np.abs(Fz)), 1.0)
        per = {"L0": np.maximum(np.abs(L0), 1.0), "Fx": force, "Fz": force,
               "alpha": np.ones_like(L0)}
        # one concatenation (called for every converged start of the searches)
        return np.concatenate([np.ones(len(self.pose_unknowns))] + [per[b] for b in self.blocks]
                              + [np.array([per[b][i] for b, i in self.extra], dtype=float)])

    def equation_scale(self, weight: float, n: int) -> np.ndarray:
        """Natural size of each equation: m for the geometric rows (E_I, E_alpha), the
        platform weight (N) for the six static rows E_s.

        Parameters
        ----------
        weight : float
            Platform weight ``m g``, N.
        n : int
            Cables: ``2n`` (or ``3n`` with E_alpha) geometric rows come first.

        Returns
        -------
        ndarray (n_equations,)

        Examples
        --------
        >>> FK_LAYOUT.equation_scale(981.0, 1).tolist()
        [1.0, 1.0, 1.0, 981.0, 981.0, 981.0, 981.0, 981.0, 981.0]
        """
        geo = 2 * n + (n if self.alpha_rows else 0)
        return np.concatenate([np.ones(geo), np.full(6, float(weight))])

    def unknown_names(self, n: int) -> list[str]:
        """Names of the unknowns in order (``x_g``, ..., ``L0_1``, ...; cables from 1).

        Parameters
        ----------
        n : int
            How many cables (names ``_1`` to ``_n``).

        Returns
        -------
        list of str
            :meth:`n_unknowns` names, as :class:`sagedu.systems.System` uses them.

        Examples
        --------
        >>> IK_LAYOUT.unknown_names(2)
        ['L0_1', 'L0_2', 'Fx_1', 'Fx_2', 'Fz_1', 'Fz_2']
        """
        names = [c + "_g" if c in "xyz" else c for c in self.pose_unknowns]
        for b in self.blocks:
            names += [f"{b}_{i + 1}" for i in range(n)]
        return names + [f"{b}_{i + 1}" for b, i in self.extra]

    def equation_names(self, n: int) -> list[str]:
        """Names of the equations in order (module docstring; cables from 1).

        Parameters
        ----------
        n : int
            Number of cables of the robot.

        Returns
        -------
        list of str
            ``E_I_x_i``, ``E_I_z_i`` per cable, ``E_alpha_i`` if present, then the six ``E_s``.

        Examples
        --------
        >>> FK_LAYOUT.equation_names(1)
        ['E_I_x_1', 'E_I_z_1', 'E_alpha_1',
         'E_s_fx', 'E_s_fy', 'E_s_fz', 'E_s_mx', 'E_s_my', 'E_s_mz']
        """
        names = [f"E_I_{c}_{i + 1}" for i in range(n) for c in "xz"]
        if self.alpha_rows:
            names += [f"E_alpha_{i + 1}" for i in range(n)]
        return names + ["E_s_fx", "E_s_fy", "E_s_fz", "E_s_mx", "E_s_my", "E_s_mz"]

    def scatter(self, n: int, variables: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
        """Where a per-cable kernel's entries go in this layout's matrices.

        Parameters
        ----------
        n : int
            Number of cables.
        variables : tuple of str
            The kernel's variables (:attr:`sagedu.model.DerivativeKernel.variables`).

        Returns
        -------
        rows : ndarray (9, n) of int
            Global equation of each local row (module docstring of :mod:`sagedu.model`)
            and cable; -1 where the row is not an equation of the layout.
        cols : ndarray (len(variables), n) of int
            Global unknown of each local variable and cable; -1 where it is not an unknown.

        Examples
        --------
        >>> from sagedu.model import VARS_X
        >>> rows, cols = IK_LAYOUT.scatter(2, VARS_X)
        >>> rows[:, 1].tolist(), cols[:4, 1].tolist()
        ([2, 3, -1, 4, 5, 6, 7, 8, 9], [1, 3, 5, -1])
        """
        return _layout_scatter(self, n, variables)


@functools.cache
def _layout_scatter(layout: Layout, n: int, variables: tuple[str, ...]):
    """Global (row, column) of each (local row, local variable, cable) of a kernel."""
    k = len(layout.pose_unknowns)
    base_s = 2 * n + (n if layout.alpha_rows else 0)
    rows = np.full((9, n), -1)
    for i in range(n):
        rows[0, i], rows[1, i] = 2 * i, 2 * i + 1
        if layout.alpha_rows:
            rows[2, i] = 2 * n + i
        rows[3:9, i] = base_s + np.arange(6)
    cols = np.full((len(variables), n), -1)
    for j, name in enumerate(variables[:4]):
        canon = {"tau": "Fx", "beta": "Fz"}.get(name, name)
        if canon in layout.blocks:
            cols[j] = k + layout.blocks.index(canon) * n + np.arange(n)
        for e, (name_e, i_e) in enumerate(layout.extra):
            if name_e == canon and i_e < n:
                cols[j, i_e] = k + len(layout.blocks) * n + e
    for j in range(4, len(variables)):
        coord = COORDINATES[j - 4]
        if coord in layout.pose_unknowns:
            cols[j] = layout.pose_unknowns.index(coord)
    return rows, cols


IK_LAYOUT = Layout((), ("L0", "Fx", "Fz"))
FK_LAYOUT = Layout(COORDINATES, ("Fx", "Fz", "alpha"))
