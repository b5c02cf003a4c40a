"""The curve systems built on the Moore-Spence system of a fold: :class:`FoldCurve` (a fold
with two parameters free: the *sing* curves of the paper's Fig. 4 right, and the FK fold curves
in a plane of two lengths), :class:`StabilityCurve` (the IK of a plane of poses with ``J_FK``
singular: where an IK branch loses stability, ``det K = 0``) and :class:`CombinedSystem`
(``J_IK`` and ``J_FK`` singular at one state: two Moore-Spence blocks, square).

Like the other augmented systems of :mod:`sagedu.systems` (``Pinned``, ``LengthCurve``), they
are one equation short of square (or square), traced by
:func:`sagedu.continuation.trace_curve` and located by the analyses; their base
:class:`sagedu.systems.MooreSpence` is in this layer too.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sagedu.errors import InvalidInputError
from sagedu.systems._augmented import Plane, full_system
from sagedu.systems._fold_systems import MooreSpence
from sagedu.systems._system import System

__all__ = ["FoldCurve", "StabilityCurve", "CombinedSystem"]


class FoldCurve(MooreSpence):
    """The Moore-Spence system of a fold with two parameters free: its solutions form the
    fold (*sing*) curve in the plane.

    Unknowns ``w = (y, v)`` with ``y`` the unknowns of ``aug`` (both plane coordinates, then
    ``L0, Fx, Fz, alpha``) and ``v`` a null vector of ``F_u`` (the columns of the cable
    unknowns); equations those of :class:`sagedu.analyses.MooreSpence`, whose evaluation
    (every backend, second derivatives for certificates) this class reuses: one equation short
    of square.

    Parameters
    ----------
    aug : System
        :func:`plane_system`, two pose coordinates free.
    y0 : array
        A point of ``aug`` near the fold curve (sets the scales).
    v0 : array (aug.n_equations,)
        An approximate null vector of ``F_u`` there (sets ``l`` and the scale of ``v``).
    columns : sequence of int, optional
        The columns of ``aug``'s Jacobian that ``v`` multiplies (default: every column but the
        pose coordinates'); :class:`CombinedSystem` also uses those of ``J_FK``.

    Examples
    --------
    >>> from sagedu import robots
    >>> from sagedu.systems import Plane, plane_system
    >>> aug = plane_system(robots.marionet_crane(), Plane.parse("z=2"), 1.196, 11.83)
    >>> y0 = aug.pack(q=aug.q, L0=np.full(6, 15.0), Fx=np.full(6, 100.0),
    ...               Fz=np.full(6, -100.0), alpha=aug.alpha)
    >>> fc = FoldCurve(aug, y0, np.ones(24))
    >>> fc.n_unknowns, fc.n_equations, fc.is_square
    (50, 49, False)
    >>> w = fc.pack(y0, np.ones(24))
    >>> e = np.zeros(50); e[1] = 1e-5  # the column of y_g
    >>> fd = (fc.residual(w + e) - fc.residual(w - e)) / 2e-5
    >>> bool(np.allclose(fd, fc.jacobian(w)[:, 1], rtol=1e-6, atol=1e-6))
    True
    """

    kind = "fold curve"
    is_square = False

    def __init__(self, aug: System, y0: Any, v0: Any, columns: Any = None):
        self.aug = aug
        self.param = aug.layout.pose_unknowns[0]
        self.N = aug.n_equations
        npose = len(aug.layout.pose_unknowns)
        # the null vector's columns: the cable unknowns (J_IK's block) unless given
        self.ucols = list(range(npose, aug.n_unknowns)) if columns is None else list(columns)
        y0 = np.asarray(y0, dtype=float)
        v0 = np.asarray(v0, dtype=float)
        self._yscale = aug.unknown_scale(y0)
        self._vscale = np.full(len(v0), float(np.max(np.abs(v0))))
        self.l = v0 / float(v0 @ v0)
        g = np.abs(np.asarray(aug.jacobian(y0), dtype=float)[:, self.ucols]) @ np.abs(v0)
        self._gscale = np.maximum(g, 1e-12 * float(np.max(g)))

    def rescaled_at(self, w: Any) -> FoldCurve:
        """The same curve system with the scales and the normalisation ``l`` of its point
        ``w`` (where a force has grown by orders of magnitude since the start)."""
        y, v = self.split(w)
        return FoldCurve(self.aug, y, v, columns=self.ucols)


class StabilityCurve:
    """The IK of a plane of poses with ``J_FK`` singular at the IK state: its solutions form
    the curves where an IK branch loses (or changes) stability.

    At an IK solution (the equilibrium at its own lengths) ``det J_FK = det C_c * det K``
    (:mod:`sagedu.model`'s stiffness: the Schur complement of ``J_FK``'s cable block ``C_c``),
    and ``det C_c != 0`` for ``Fx > 0`` and no attachment straight below its anchor. So the
    stiffness ``K`` is singular exactly where ``J_FK`` is, with the null vectors related by
    ``u = (dW, dc)``, ``K dW = 0``: the curve is the Moore-Spence system of ``J_FK`` on the IK
    surface over the plane,

        ``F(y) = 0``, ``J_FK(y) u = 0``, ``m . u = 1``,

    ``y`` the unknowns of :func:`sagedu.systems.plane_system` (the two plane coordinates, then
    ``L0, Fx, Fz, alpha``), ``u`` on ``J_FK``'s columns (pose, ``Fx, Fz, alpha``; the pose
    columns of the plane's fixed coordinates and the orientation included, their values held):
    ``2N + 1`` equations in ``N + 2 + N`` unknowns, one short of square. It is the
    :class:`FoldCurve` of ``J_FK`` on :func:`sagedu.systems.full_system` with the fixed pose
    coordinates left out of the unknowns (as :class:`CombinedSystem` holds them), so it reuses
    the generated first and second derivatives: the points are certified like a fold curve's.
    A bordered system rather than ``det K = 0`` or ``lambda_min(K) = 0``: it is smooth and
    regular at a simple zero of ``det K`` (a determinant's derivative needs the whole inverse,
    a smallest eigenvalue is not differentiable where two cross), and needs no derivative of
    the Schur complement.

    Parameters
    ----------
    aug : System
        :func:`sagedu.systems.plane_system`.
    plane : Plane
        Its plane (the fixed values, as written, are held exactly).
    y0 : array (aug.n_unknowns,)
        A point of ``aug`` near the curve (sets the scales).
    u0 : array (aug.n_equations,)
        An approximate null vector of ``J_FK`` there.

    Examples
    --------
    >>> from sagedu.paper import MARIONET_POSE
    >>> from sagedu.analyses import ik_solutions
    >>> from sagedu.systems import plane_system
    >>> from sagedu import robots
    >>> robot = robots.marionet_crane()
    >>> s = ik_solutions(robot, MARIONET_POSE, max_starts=3)[0]
    >>> plane = Plane.parse("z=2")
    >>> aug = plane_system(robot, plane, *MARIONET_POSE[:2])
    >>> y0 = aug.pack(q=aug.q, L0=s.L0, Fx=s.Fx, Fz=s.Fz, alpha=s.alpha)
    >>> sc = StabilityCurve(aug, plane, y0, np.ones(24))
    >>> sc.n_unknowns, sc.n_equations, sc.names[:2], sc.names[-1]
    (50, 49, ['x_g', 'y_g'], 'u_24')
    >>> w = sc.pack(y0, np.ones(24))
    >>> e = np.zeros(50); e[0] = 1e-6
    >>> fd = (sc.residual(w + e) - sc.residual(w - e)) / 2e-6
    >>> J = sc.jacobian(w)
    >>> bool(np.allclose(fd, J[:, 0], rtol=1e-5, atol=1e-6 * np.abs(J[:, 0]).max()))
    True
    """

    kind = "stability curve"
    is_square = False

    def __init__(self, aug: System, plane: Plane, y0: Any, u0: Any):
        self.aug = aug
        self.plane = plane
        full = full_system(aug.robot, aug.q)
        self.full = full
        self.N = aug.n_equations
        pose = ("x", "y", "z", "roll", "pitch", "yaw")
        self.fixed_cols = [pose.index(c) for c in (plane.fixed, "roll", "pitch", "yaw")]
        self.fixed_values = [plane.value, *plane.orientation]
        # the unknowns of aug, in aug's order, as columns of full
        self.free_cols = [full.index(nm) for nm in aug.names]
        m6 = full.n_unknowns
        self._cols = self.free_cols + list(range(m6, m6 + self.N))
        self._where = {c: k for k, c in enumerate(self._cols)}
        fk_cols = [k for k, nm in enumerate(full.names) if not nm.startswith("L0_")]
        self.fk = FoldCurve(full, self.expand(np.asarray(y0, dtype=float)), u0,
                            columns=fk_cols)

    @property
    def n_unknowns(self) -> int:
        """``aug``'s unknowns and ``u``."""
        return len(self.free_cols) + self.N

    @property
    def n_equations(self) -> int:
        """``F``, ``J_FK u`` and the normalisation: ``2 N + 1``."""
        return 2 * self.N + 1

    @property
    def names(self) -> list[str]:
        """``aug``'s names, then ``u_1`` ... ``u_N``."""
        return self.aug.names + [f"u_{k + 1}" for k in range(self.N)]

    @property
    def positive(self) -> np.ndarray:
        """``aug``'s (every ``L0`` and ``Fx``)."""
        return self.aug.positive

    @property
    def equation_scale(self) -> np.ndarray:
        """The Moore-Spence block's."""
        return self.fk.equation_scale

    def unknown_scale(self, w: Any) -> np.ndarray:
        """The block's scales (fixed at construction), on the columns of ``w``."""
        return self.fk.unknown_scale(None)[self._cols]

    def expand(self, y: Any, bk: Any = None) -> np.ndarray:
        """The full state (every pose coordinate) from ``y``, the fixed ones at their values
        (in ``bk``'s arithmetic: exact decimals in ball arithmetic)."""
        return _full_state(self, y, bk)

    def split(self, w: Any) -> tuple:
        """``(y, u)``: ``y`` the unknowns of ``aug``."""
        m = len(self.free_cols)
        return w[:m], w[m:]

    def pack(self, y: Any, u: Any) -> np.ndarray:
        """``w`` from ``(y, u)``."""
        return np.concatenate([np.asarray(y), np.asarray(u)])

    def _block(self, w, bk):
        y, u = self.split(w)
        return self.fk.pack(self.expand(y, bk), u)

    def residual(self, w: Any, bk: Any = None) -> np.ndarray:
        """``(F, J_FK u, m . u - 1)``."""
        return self.fk.residual(self._block(w, bk), bk)

    def jacobian(self, w: Any, bk: Any = None) -> np.ndarray:
        """The block's Jacobian without the fixed coordinates' columns."""
        return self.fk.jacobian(self._block(w, bk), bk)[:, self._cols]

    def derivatives(self, w: Any, order: int, bk: Any = None) -> tuple:
        """The block's second derivatives, those in a fixed coordinate left out."""
        rows, cols, vals = self.fk.derivatives(self._block(w, bk), order, bk)
        keep = [k for k, (a, b) in enumerate(cols)
                if int(a) in self._where and int(b) in self._where]
        C = np.array([(self._where[int(cols[k][0])], self._where[int(cols[k][1])])
                      for k in keep], int).reshape(-1, 2)
        C.sort(axis=1)
        out = np.empty(len(keep), dtype=vals.dtype)
        for j, k in enumerate(keep):
            out[j] = vals[k]
        return np.asarray(rows)[keep].astype(int), C, out

    def rescaled_at(self, w: Any) -> StabilityCurve:
        """The same curve system with the scales and normalisation of its point ``w``."""
        y, u = self.split(np.asarray(w, dtype=float))
        return StabilityCurve(self.aug, self.plane, y, u)


class CombinedSystem:
    """Both ``J_IK`` and ``J_FK`` singular at one state: a square system of two Moore-Spence
    blocks sharing the state.

    Unknowns ``(y, v, u)``: ``y`` the two plane coordinates and the cable unknowns ``L0, Fx,
    Fz, alpha`` (``4n + 2``), ``v`` a null vector of the IK block (columns ``L0, Fx, Fz,
    alpha``: singular exactly when ``J_IK`` is, the ``alpha`` block being diagonal and
    regular), ``u`` a null vector of ``J_FK`` (columns pose, ``Fx, Fz, alpha``, eq. 7 with
    pose-coordinate columns). Equations: ``F(y) = 0`` (``3n``), ``F_u v = 0``, ``l . v = 1``,
    ``J_FK u = 0``, ``m . u = 1``: ``9n + 2`` of each, so the points where the IK fold curve of
    a plane meets an FK singularity are isolated solutions. The two blocks are
    :class:`FoldCurve` instances on :func:`full_system` (every pose coordinate an unknown,
    those of the plane's fixed ones held at their values), whose residuals, Jacobians and
    second derivatives this class assembles.

    The same assembly serves any two-parameter family: ``plane`` may instead name the fixed
    unknowns of ``full`` with their values (for COGIRO's FK fold curves in ``(L0^1, L0^2)``,
    :mod:`sagedu.analyses`: the pose free, ``L0^3 ... L0^8`` fixed), and for ``n > 6`` the IK
    block is the square IK of :func:`sagedu.systems.ik_system` with the lengths ``given``
    (its columns leave them out).

    Parameters
    ----------
    full : System
        :func:`full_system`, or any system with every pose coordinate, ``L0``, ``Fx``, ``Fz``
        and ``alpha`` unknown (pose coordinates first).
    plane : Plane or dict
        The plane, or ``{unknown name: value}`` of the fixed unknowns (values as written:
        decimal strings stay exact in the certificate's balls).
    y6 : array (full.n_unknowns,)
        A state near the combined singularity.
    v0, u0 : arrays (full.n_equations,)
        Approximate null vectors of the IK and FK blocks there.
    given : sequence of str
        ``L0`` names left out of the IK block (``n - 6`` of them; none for ``n = 6``).

    Examples
    --------
    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE
    >>> from sagedu.analyses import ik_solutions
    >>> from sagedu.systems import Plane, full_system
    >>> robot = robots.marionet_crane()
    >>> s = ik_solutions(robot, MARIONET_POSE, max_starts=3)[0]
    >>> full = full_system(robot, s.system.q)
    >>> y6 = full.pack(q=s.system.q, L0=s.L0, Fx=s.Fx, Fz=s.Fz, alpha=s.alpha)
    >>> cs = CombinedSystem(full, Plane.parse("z=2"), y6, np.ones(24), np.ones(24))
    >>> cs.n_unknowns, cs.n_equations, cs.is_square
    (74, 74, True)
    >>> w = cs.pack(cs.reduce(y6), np.ones(24), np.ones(24))
    >>> e = np.zeros(74); e[1] = 1e-5
    >>> fd = (cs.residual(w + e) - cs.residual(w - e)) / 2e-5
    >>> bool(np.allclose(fd, cs.jacobian(w)[:, 1], rtol=1e-6, atol=1e-6))
    True
    """

    kind = "combined"
    is_square = True

    def __init__(self, full: System, plane: Plane | dict, y6: Any, v0: Any, u0: Any,
                 given: Any = ()):
        self.full = full
        self.plane = plane
        self.N = full.n_equations
        if isinstance(plane, Plane):
            names = ("x", "y", "z", "roll", "pitch", "yaw")
            fixed = [plane.fixed, "roll", "pitch", "yaw"]
            self.fixed_cols = [names.index(c) for c in fixed]
            self.fixed_values = [plane.value, *plane.orientation]
        else:
            self.fixed_cols = [full.index(c) for c in plane]
            self.fixed_values = list(plane.values())
        self.free_cols = [k for k in range(full.n_unknowns) if k not in self.fixed_cols]
        y6 = np.asarray(y6, dtype=float).copy()
        y6[self.fixed_cols] = [float(v) for v in self.fixed_values]
        npose = len(full.layout.pose_unknowns)
        skip = {full.index(g) for g in given}
        # J_IK's block: every cable unknown (the given lengths left out); J_FK's: every
        # unknown but the lengths (eq. 7 with pose-coordinate columns)
        ik_cols = [k for k in range(npose, full.n_unknowns) if k not in skip]
        fk_cols = [k for k, nm in enumerate(full.names) if not nm.startswith("L0_")]
        if len(ik_cols) != self.N or len(fk_cols) != self.N:
            raise InvalidInputError(f"the IK and FK blocks need {self.N} columns each, got "
                                    f"{len(ik_cols)} and {len(fk_cols)} (give n - 6 lengths "
                                    "in `given`)")
        self.ik = FoldCurve(full, y6, v0, columns=ik_cols)
        self.fk = FoldCurve(full, y6, u0, columns=fk_cols)

    @property
    def n_unknowns(self) -> int:
        """``len(y) + 2 N``."""
        return len(self.free_cols) + 2 * self.N

    @property
    def n_equations(self) -> int:
        """``N`` (F), ``N + 1`` (IK block), ``N + 1`` (FK block)."""
        return 3 * self.N + 2

    @property
    def names(self) -> list[str]:
        """The state's names, ``v_1`` ..., ``u_1`` ..."""
        fn = self.full.names
        return ([fn[k] for k in self.free_cols] + [f"v_{k + 1}" for k in range(self.N)]
                + [f"u_{k + 1}" for k in range(self.N)])

    @property
    def positive(self) -> np.ndarray:
        """Every ``L0`` and ``Fx``."""
        return np.array([k for k, s in enumerate(self.names) if s.startswith(("L0_", "Fx_"))])

    @property
    def equation_scale(self) -> np.ndarray:
        """Those of the IK block, then the FK block's null-vector rows."""
        return np.concatenate([self.ik.equation_scale, self.fk.equation_scale[self.N:]])

    def unknown_scale(self, w: Any) -> np.ndarray:
        """The blocks' scales (fixed at construction)."""
        s_ik = self.ik.unknown_scale(None)
        s_fk = self.fk.unknown_scale(None)
        m = self.full.n_unknowns
        return np.concatenate([s_ik[self.free_cols], s_ik[m:], s_fk[m:]])

    def reduce(self, y6: Any) -> np.ndarray:
        """The state without the fixed pose coordinates."""
        return np.asarray(y6)[self.free_cols]

    def expand(self, y: Any, bk: Any = None) -> np.ndarray:
        """The full state: ``y`` with the fixed coordinates at their values."""
        return _full_state(self, y, bk)

    def split(self, w: Any) -> tuple:
        """``(y, v, u)``."""
        m = len(self.free_cols)
        return w[:m], w[m:m + self.N], w[m + self.N:]

    def pack(self, y: Any, v: Any, u: Any) -> np.ndarray:
        """``w`` from ``(y, v, u)``."""
        return np.concatenate([np.asarray(y), np.asarray(v), np.asarray(u)])

    def residual(self, w: Any, bk: Any = None) -> np.ndarray:
        """``(F, F_u v, l . v - 1, J_FK u, m . u - 1)``."""
        y, v, u = self.split(w)
        y6 = self.expand(y, bk)
        R1 = self.ik.residual(self.ik.pack(y6, v), bk)
        R2 = self.fk.residual(self.fk.pack(y6, u), bk)
        return np.concatenate([R1, R2[self.N:]])

    def _map(self, col: int, second: bool) -> int | None:
        """Column of a block's Jacobian -> column of ``w`` (None: a fixed coordinate)."""
        m6, m = self.full.n_unknowns, len(self.free_cols)
        if col < m6:
            return None if col in self.fixed_cols else self.free_cols.index(col)
        return m + (self.N if second else 0) + col - m6

    def jacobian(self, w: Any, bk: Any = None) -> np.ndarray:
        """The blocks' Jacobians, their columns mapped onto ``w``."""
        from sagedu.numbers._backend import backend_of

        bk = bk or backend_of(w)
        y, v, u = self.split(w)
        y6 = self.expand(y, bk)
        J1 = self.ik.jacobian(self.ik.pack(y6, v), bk)
        J2 = self.fk.jacobian(self.fk.pack(y6, u), bk)[self.N:]
        out = bk.zeros((self.n_equations, self.n_unknowns))
        for J, second, r0 in ((J1, False, 0), (J2, True, J1.shape[0])):
            for c in range(J.shape[1]):
                k = self._map(c, second)
                if k is not None:
                    out[r0:r0 + J.shape[0], k] = J[:, c]
        return out

    def derivatives(self, w: Any, order: int, bk: Any = None) -> tuple:
        """The blocks' second derivatives, mapped onto ``w`` (rows of ``F`` once)."""
        from sagedu.numbers._backend import backend_of

        bk = bk or backend_of(w)
        y, v, u = self.split(w)
        y6 = self.expand(y, bk)
        R, C, V = [], [], []
        blocks = ((self.ik, v, False, 0, 0), (self.fk, u, True, self.N, 2 * self.N + 1))
        for blk, z, second, skip, r0 in blocks:
            rows, cols, vals = blk.derivatives(blk.pack(y6, z), order, bk)
            for i, (a, b), val in zip(rows, cols, vals, strict=True):
                if int(i) < skip:
                    continue  # F's Hessian: the IK block has it already
                ka, kb = self._map(int(a), second), self._map(int(b), second)
                if ka is None or kb is None:
                    continue
                R.append(r0 + int(i) - skip)
                C.append((ka, kb) if ka <= kb else (kb, ka))
                V.append(val)
        vals_out = np.empty(len(V), dtype=object if bk.name != "float" else float)
        for k, x in enumerate(V):
            vals_out[k] = x
        return np.array(R, int), np.array(C, int).reshape(-1, 2), vals_out


def _full_state(curve: Any, y: Any, bk: Any) -> np.ndarray:
    """``y`` in the free columns of ``curve.full``'s unknowns, the fixed coordinates at their
    values (exact decimals in ball arithmetic): shared by the plane's curve systems."""
    from sagedu.numbers._backend import backend_of

    bk = bk or backend_of(y)
    out = np.empty(curve.full.n_unknowns, dtype=object if bk.name != "float" else float)
    out[curve.free_cols] = np.asarray(y)
    for k, val in zip(curve.fixed_cols, curve.fixed_values, strict=True):
        out[k] = bk.number(val) if bk.name != "float" else float(val)
    return out
