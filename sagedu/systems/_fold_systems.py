"""The augmented systems of a fold: regular square systems whose root is the singular point.

Where two solution branches meet (a *fold* of the branch in the parameter), the square system's
Jacobian is singular, so no Newton-type certificate applies to the system itself. Two regular
augmented systems locate the point instead; both have the parameter as an extra unknown
(``aug``: a system with one unknown more than equations, :meth:`sagedu.systems.System.free`):

* :class:`DeterminantSystem`, the paper's system (section III.A.2, "G_1"): the equations plus
  ``|J_IK| = 0`` (or ``|J_FK| = 0``), solved by Newton whose Jacobian needs the derivative of a
  determinant. The paper takes it by Jacobi's formula, as the sum over rows of the
  determinants with that row replaced by its derivative; that sum equals
  ``trace(adj(M) dM)`` (expand each determinant along the replaced row), which is how it is
  computed here, with ``adj(M) = det(M) M^-1``.
* :class:`MooreSpence`, the Moore-Spence system ``F(y) = 0, F_u(y) v = 0, l . v = 1``
  (REFERENCE.md section 3), regular at a quadratic fold, so that the Kantorovich theorem
  (:func:`sagedu.solvers.certify`) can prove a root of it; its second derivatives come from
  SymPy's third derivatives of the residual.

Both offer what :func:`sagedu.solvers.newton` and :func:`sagedu.solvers.certify` call
(residual, Jacobian, scales; second derivatives for Moore-Spence), in every backend. Locating,
certifying and classifying a fold is :func:`sagedu.analyses.locate_fold`.
"""

from __future__ import annotations

from typing import Any

import mpmath
import numpy as np

from sagedu._docstrings import shared_docs
from sagedu.errors import InvalidInputError
from sagedu.numbers._backend import MPMATH, Backend, backend_of
from sagedu.systems._protocol import OneEquationMore
from sagedu.systems._system import System

__all__ = ["MooreSpence", "DeterminantSystem"]


def _det_indices(aug: System, name: str) -> tuple[list[int], list[int]]:
    """Rows and columns of ``aug``'s Jacobian forming the paper's square matrix:
    ``J_IK`` (rows E_I, E_s; columns L0, Fx, Fz) for IK, ``J_FK`` (all but the parameter)
    for FK."""
    names = aug.names
    eqs = aug.equation_names
    kp = aug.index(name)
    if aug.kind == "IK":
        cols = [k for k, s in enumerate(names) if s.startswith(("L0_", "Fx_", "Fz_")) and k != kp]
        rows = [i for i, s in enumerate(eqs) if not s.startswith("E_alpha")]
    else:
        cols = [k for k in range(len(names)) if k != kp]
        rows = list(range(len(eqs)))
    return rows, cols


class _FoldSystem:
    # what MooreSpence and DeterminantSystem share: the square-system interface that
    # sagedu.solvers.newton and sagedu.solvers.certify call, in every backend
    aug: System
    is_square = True

    @property
    def positive(self) -> np.ndarray:
        """Indices of unknowns that must stay > 0 (those of ``aug``)."""
        return self.aug.positive

    def residual(self, w: Any, bk: Backend | None = None) -> np.ndarray:
        """The equations (the class docstring gives them) at ``w``.

        Parameters
        ----------
        w : array (n_unknowns,)
        bk : Backend, optional
            The arithmetic (default: the one of ``w``).

        Returns
        -------
        ndarray (n_equations,)

        Examples
        --------
        See the class example.
        """
        bk = bk or backend_of(w)
        return self._residual(bk.asarray(w), bk)

    def jacobian(self, w: Any, bk: Backend | None = None) -> np.ndarray:
        """Jacobian of :meth:`residual` (second derivatives of ``aug`` enter its last rows).

        Parameters
        ----------
        w : array (n_unknowns,)
        bk : Backend, optional
            As for :meth:`residual`.

        Returns
        -------
        ndarray (n_equations, n_unknowns)

        Examples
        --------
        See the class example (checked against central differences).
        """
        bk = bk or backend_of(w)
        return self._jacobian(bk.asarray(w), bk)

    def _residual(self, w, bk: Backend) -> np.ndarray:
        raise NotImplementedError

    def _jacobian(self, w, bk: Backend) -> np.ndarray:
        raise NotImplementedError


@shared_docs
class MooreSpence(_FoldSystem):
    """The Moore-Spence system of a fold of ``aug`` (an augmented system, one more unknown
    than equations): unknowns ``w = (y, v)``; equations ``F(y)``, ``F_u(y) v``, ``l . v - 1``.

    It offers what :func:`sagedu.solvers.newton` and :func:`sagedu.solvers.certify` need
    (residual, Jacobian, sparse second derivatives, scales), in every backend.

    Parameters
    ----------
    {aug_param}
    y0 : array
        A point of ``aug`` near the fold: sets the scales of ``y``.
    v0 : array (aug.n_equations,)
        An approximate null vector of ``F_u`` there: sets ``l = v0 / |v0|^2`` and the scale
        of ``v``.

    Examples
    --------
    Away from a fold (an IK solution of MARIONET-CRANE, section III.A.2) the system is
    well defined and its Jacobian agrees with central differences of its residual:

    >>> from sagedu.paper import marionet_ik
    >>> robot, ik, u = marionet_ik()
    >>> aug = ik.free("x")
    >>> y0 = aug.pack(*ik.unpack(u))
    >>> ms = MooreSpence(aug, "x", y0, np.ones(aug.n_equations))
    >>> w = ms.pack(y0, np.ones(aug.n_equations))
    >>> ms.n_unknowns, ms.n_equations, ms.names[-1]
    (49, 49, 'v_24')
    >>> R, J = ms.residual(w), ms.jacobian(w)
    >>> bool(abs(R[-1]) < 1e-15), bool(np.abs(R[:24] / aug.equation_scale).max() < 1e-9)
    (True, True)
    >>> k = aug.index("Fx_1"); e = np.zeros(49); e[k] = 1e-4
    >>> fd = (ms.residual(w + e) - ms.residual(w - e)) / 2e-4
    >>> bool(np.allclose(fd, J[:, k], atol=1e-7))
    True
    """

    kind = "fold"

    def __init__(self, aug: System, param: str, y0: Any, v0: Any):
        self.aug = aug
        self.param = param
        self.kp = aug.index(param)
        self.N = aug.n_equations
        self.ucols = [k for k in range(aug.n_unknowns) if k != self.kp]
        y0 = np.asarray(y0)
        v0 = np.asarray(v0, dtype=float)
        self._yscale = aug.unknown_scale(y0)
        # v is only defined up to its normalisation: one scale for all its components
        self._vscale = np.full(len(v0), float(np.max(np.abs(v0))))
        # l . v = 1 normalises the null vector; l = v0 / |v0|^2 makes v0 satisfy it
        self.l = v0 / float(v0 @ v0)
        Fu = np.asarray(aug.jacobian(np.vectorize(float, otypes=[float])(y0)),
                        dtype=float)[:, self.ucols]
        g = np.abs(Fu) @ np.abs(v0)
        self._gscale = np.maximum(g, 1e-12 * float(np.max(g)))

    # shape ------------------------------------------------------------
    @property
    def n_unknowns(self) -> int:
        """Length of ``w = (y, v)``."""
        return self.aug.n_unknowns + self.N

    @property
    def n_equations(self) -> int:
        """``F``, ``F_u v`` and the normalisation: ``2 N + 1``."""
        return 2 * self.N + 1

    @property
    def names(self) -> list[str]:
        """The names of ``aug``'s unknowns, then ``v_1`` ... ``v_N``."""
        return self.aug.names + [f"v_{k + 1}" for k in range(self.N)]

    @property
    def equation_scale(self) -> np.ndarray:
        """Scales of ``F`` (``aug``'s), of ``F_u v`` (``|F_u| |v0|``) and 1."""
        return np.concatenate([self.aug.equation_scale, self._gscale, [1.0]])

    def unknown_scale(self, w: Any) -> np.ndarray:
        """Natural sizes of ``y`` (fixed at ``y0``) and of ``v`` (``max |v0|``).

        Parameters
        ----------
        w : array
            Ignored: the scales are fixed at construction.

        Returns
        -------
        ndarray (n_unknowns,)

        Examples
        --------
        See the class example; ``ms.unknown_scale(w)[-1]`` is ``max |v0|``.
        """
        return np.concatenate([self._yscale, self._vscale])

    def split(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(y, v)`` from ``w``.

        Parameters
        ----------
        w : array (n_unknowns,)

        Returns
        -------
        y, v : arrays
            Views into ``w``.

        Examples
        --------
        See :meth:`pack`.
        """
        n = self.aug.n_unknowns
        return w[:n], w[n:]

    def pack(self, y: Any, v: Any) -> np.ndarray:
        """``w`` from ``(y, v)``; the inverse of :meth:`split`.

        Parameters
        ----------
        y : array (aug.n_unknowns,)
        v : array (aug.n_equations,)

        Returns
        -------
        ndarray (n_unknowns,)

        Examples
        --------
        Any point will do for the packing (here all cables 15 m, 100 N):

        >>> from sagedu import robots
        >>> from sagedu.systems import ik_system
        >>> aug = ik_system(robots.marionet_crane(), (1.2, 11.8, 2.0)).free("x")
        >>> y0 = aug.pack(L0=np.full(6, 15.0), Fx=np.full(6, 100.0), Fz=np.full(6, -100.0))
        >>> ms = MooreSpence(aug, "x", y0, np.ones(24))
        >>> y, v = ms.split(ms.pack(y0, np.arange(24.0)))
        >>> bool(np.array_equal(y, y0)), v[:3].tolist()
        (True, [0.0, 1.0, 2.0])
        """
        return np.concatenate([np.asarray(y), np.asarray(v)])

    # evaluation -------------------------------------------------------
    def _residual(self, w, bk: Backend) -> np.ndarray:
        # (F(y), F_u(y) v, l . v - 1)
        y, v = self.split(w)
        F = self.aug.residual(y, bk)
        J = self.aug.jacobian(y, bk)[:, self.ucols]
        G = J @ v
        lv = sum((bk.number(float(c)) * x for c, x in zip(self.l, v, strict=True)),
                 bk.number(0.0)) - 1
        return np.concatenate([F, G, np.array([lv], dtype=F.dtype)])

    def _jacobian(self, w, bk: Backend) -> np.ndarray:
        # the rows F_u v differentiate with F's second derivatives
        y, v = self.split(w)
        n, N = self.aug.n_unknowns, self.N
        J = self.aug.jacobian(y, bk)
        out = bk.zeros((2 * N + 1, n + N))
        out[:N, :n] = J
        out[N:2 * N, n:] = J[:, self.ucols]
        vfull = self._vfull(v, bk)
        rows, cols, vals = self.aug.derivatives(y, 2, bk)
        for i, (a, b), val in zip(rows, cols, vals, strict=True):
            a, b = int(a), int(b)
            if vfull[a] is not None:
                out[N + int(i), b] = out[N + int(i), b] + val * vfull[a]
            if a != b and vfull[b] is not None:
                out[N + int(i), a] = out[N + int(i), a] + val * vfull[b]
        for k in range(N):
            out[2 * N, n + k] = bk.number(float(self.l[k]))
        return out

    def _vfull(self, v, bk):
        """``v`` indexed by columns of ``aug`` (None at the parameter's column)."""
        vf = [None] * self.aug.n_unknowns
        for j, c in enumerate(self.ucols):
            vf[c] = v[j]
        return vf

    def derivatives(self, w: Any, order: int, bk: Backend | None = None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sparse second derivatives of the residual (for the Kantorovich certificate).

        The rows ``F_u v`` need ``F``'s third derivatives.

        Parameters
        ----------
        w : array (n_unknowns,)
        order : int
            Must be 2.
        bk : Backend, optional
            The arithmetic (default: the one of ``w``).

        Returns
        -------
        rows, cols, vals
            As :meth:`sagedu.systems.System.derivatives`, ``cols`` pairs ``(a, b)`` with
            ``a <= b``.

        Raises
        ------
        InvalidInputError
            ``order`` is not 2.

        Examples
        --------
        >>> from sagedu import robots
        >>> from sagedu.paper import MARIONET_POSE
        >>> from sagedu.systems import ik_system
        >>> aug = ik_system(robots.marionet_crane(), MARIONET_POSE).free("x")
        >>> y0 = aug.pack(L0=np.full(6, 15.0), Fx=np.full(6, 100.0), Fz=np.full(6, -100.0))
        >>> ms = MooreSpence(aug, "x", y0, np.ones(24))
        >>> ms.derivatives(ms.pack(y0, np.ones(24)), 3)
        Traceback (most recent call last):
        ...
        sagedu.errors.InvalidInputError: MooreSpence provides second derivatives only
        >>> rows, cols, vals = ms.derivatives(ms.pack(y0, np.ones(24)), 2)  # doctest: +SKIP
        >>> bool((cols[:, 0] <= cols[:, 1]).all())  # doctest: +SKIP
        True
        """
        if order != 2:
            raise InvalidInputError("MooreSpence provides second derivatives only")
        bk = bk or backend_of(w)
        w = bk.asarray(w)
        y, v = self.split(w)
        n, N = self.aug.n_unknowns, self.N
        vfull = self._vfull(v, bk)
        vidx = {c: n + j for j, c in enumerate(self.ucols)}
        R, C, V = [], [], []

        def add(i, a, b, val):
            """One entry, its pair of columns sorted."""
            R.append(i)
            C.append((a, b) if a <= b else (b, a))
            V.append(val)

        r2, c2, v2 = self.aug.derivatives(y, 2, bk)
        for i, (a, b), val in zip(r2, c2, v2, strict=True):
            i, a, b = int(i), int(a), int(b)
            add(i, a, b, val)  # F's own Hessian
            # d2 (F_u v)_i / dy_b dv_j = F_{i, c(j), b}
            if a in vidx:
                add(N + i, b, vidx[a], val)
            if b in vidx and a != b:
                add(N + i, a, vidx[b], val)
        r3, c3, v3 = self.aug.derivatives(y, 3, bk)
        for i, trip, val in zip(r3, c3, v3, strict=True):
            i = int(i)
            trip = [int(t) for t in trip]
            for pick in sorted(set(trip)):
                if vfull[pick] is None:
                    continue
                rest = list(trip)
                rest.remove(pick)
                add(N + i, rest[0], rest[1], val * vfull[pick])
        if not R:
            return np.zeros(0, int), np.zeros((0, 2), int), bk.zeros(0)
        vals = np.empty(len(V), dtype=object if bk.name != "float" else float)
        for k, x in enumerate(V):
            vals[k] = x
        return np.array(R), np.array(C), vals


def _mp_det_inv(M, inverse: bool):
    """``(det M, M^-1 or None)`` for mpmath entries, at the working precision, by Arb
    (python-flint; midpoints of its balls): mpmath's own LU is a hundred times slower on the
    30 x 30 ``J_FK`` of COGIRO. Newton needs no error bound here."""
    import flint

    from sagedu.numbers._backend import get_backend

    ARB = get_backend("arb")
    saved = flint.ctx.prec
    try:
        flint.ctx.prec = mpmath.mp.prec + 16
        A = flint.arb_mat([[ARB.number(x) for x in row] for row in np.asarray(M)])
        d = MPMATH.number(A.det())
        inv = None
        if inverse:
            m = A.nrows()
            X = A.solve(flint.arb_mat([[int(i == j) for j in range(m)] for i in range(m)]),
                        algorithm="approx")
            inv = np.array([[MPMATH.number(X[i, j]) for j in range(m)] for i in range(m)],
                           dtype=object)
    finally:
        flint.ctx.prec = saved
    return d, inv


@shared_docs
class DeterminantSystem(OneEquationMore, _FoldSystem):
    """The paper's augmented system ``(F(y), det M(y) / D_ref)`` (module docstring), with
    the determinant's gradient from Jacobi's formula.

    ``M`` is ``J_IK`` (IK) or ``J_FK`` (FK) inside ``aug``'s Jacobian; ``D_ref`` is Hadamard's
    bound on ``|det M|`` at ``y0`` for ``M`` scaled by the natural sizes of its equations and
    unknowns (then brought back to ``M``'s units), so that the last equation is of order 1
    away from a singularity.

    Parameters
    ----------
    {aug_param}
    y0 : array
        A point of ``aug`` (sets ``D_ref`` and the scales).

    Examples
    --------
    At an IK solution of MARIONET-CRANE (section III.A.2) the last equation is
    ``det J_IK / D_ref`` and the last Jacobian row agrees with central differences:

    >>> from sagedu.paper import marionet_ik
    >>> robot, ik, u = marionet_ik()
    >>> aug = ik.free("x")
    >>> y0 = aug.pack(*ik.unpack(u))
    >>> ds = DeterminantSystem(aug, "x", y0)
    >>> ds.n_unknowns, ds.n_equations, len(ds.rows), len(ds.cols)
    (25, 25, 18, 18)
    >>> M = aug.jacobian(y0)[np.ix_(ds.rows, ds.cols)]
    >>> bool(np.isclose(ds.residual(y0)[-1], np.linalg.det(M) / ds.D_ref))
    True
    >>> k = aug.index("Fx_1"); e = np.zeros(25); e[k] = 1e-2
    >>> fd = (ds.residual(y0 + e) - ds.residual(y0 - e)) / 2e-2
    >>> bool(np.isclose(fd[-1], ds.jacobian(y0)[-1, k], rtol=1e-5))
    True
    """

    kind = "fold-det"

    def __init__(self, aug: System, param: str, y0: Any):
        self.aug = aug
        self.param = param
        self.rows, self.cols = _det_indices(aug, param)
        y0f = np.vectorize(float, otypes=[float])(np.asarray(y0))
        M = np.asarray(aug.jacobian(y0f), dtype=float)[np.ix_(self.rows, self.cols)]
        self._yscale = aug.unknown_scale(y0f)
        # Hadamard's bound of M scaled by the natural sizes of its rows and columns (the
        # scaled matrix's |det| is at most the product of its column norms), brought back to
        # M's units: unscaled, the bound of an ill-scaled J_FK (forces of 1e4 N beside
        # angles) exceeds |det M| by 1e60 and the last equation vanishes in rounding
        row_s = np.asarray(aug.equation_scale, dtype=float)[self.rows]
        col_s = self._yscale[self.cols]
        Ms = M / row_s[:, None] * col_s[None, :]
        log_c = float(np.sum(np.log(col_s)) - np.sum(np.log(row_s)))
        self.D_ref = float(np.exp(np.sum(np.log(np.linalg.norm(Ms, axis=0))) - log_c))

    @property
    def inner(self) -> System:
        """``aug``: the unknowns are its own, the equations its own and the determinant."""
        return self.aug

    @property
    def equation_scale(self) -> np.ndarray:
        """``aug``'s equation scales, and 1 for the scaled determinant."""
        return np.concatenate([self.aug.equation_scale, [1.0]])

    def unknown_scale(self, y: Any) -> np.ndarray:
        """Natural sizes of the unknowns, fixed at ``y0``.

        Parameters
        ----------
        y : array
            Ignored.

        Returns
        -------
        ndarray (n_unknowns,)

        Examples
        --------
        >>> from sagedu.paper import marionet_ik
        >>> robot, ik, u = marionet_ik()
        >>> aug = ik.free("x")
        >>> ds = DeterminantSystem(aug, "x", y0 := aug.pack(*ik.unpack(u)))
        >>> bool(np.array_equal(ds.unknown_scale(None), aug.unknown_scale(y0)))
        True
        """
        return self._yscale

    def _M(self, y, bk):
        """``aug``'s Jacobian at y and its square block M."""
        J = self.aug.jacobian(y, bk)
        return J, J[np.ix_(self.rows, self.cols)]

    @staticmethod
    def _det_inv(M, bk):
        """``det M`` and ``M^-1`` in the backend."""
        if bk.name == "float":
            return float(np.linalg.det(M)), np.linalg.inv(M)
        if bk.name == "mpmath":
            return _mp_det_inv(M, inverse=True)
        A = mpmath.matrix(M.tolist())
        d = mpmath.det(A)
        Ai = mpmath.inverse(A)
        return d, np.array(Ai.tolist(), dtype=object)

    def _residual(self, y, bk: Backend) -> np.ndarray:
        # (F(y), det M(y) / D_ref)
        F = self.aug.residual(y, bk)
        _, M = self._M(y, bk)
        if bk.name == "float":
            d = float(np.linalg.det(M))
        elif bk.name == "mpmath":
            d = _mp_det_inv(M, inverse=False)[0]
        else:
            d = mpmath.det(mpmath.matrix(M.tolist()))
        return np.concatenate([F, np.array([d / self.D_ref], dtype=F.dtype)])

    def _jacobian(self, y, bk: Backend) -> np.ndarray:
        # aug's Jacobian and the determinant's gradient trace(adj(M) dM/dy_b) / D_ref
        # (Jacobi's formula, the paper's row-replacement sum)
        J, M = self._M(y, bk)
        d, Minv = self._det_inv(M, bk)
        adj = Minv * d  # adj(M) = det(M) M^-1
        rpos = {r: k for k, r in enumerate(self.rows)}
        cpos = {c: k for k, c in enumerate(self.cols)}
        grad = [bk.number(0.0)] * self.aug.n_unknowns
        rows, cols, vals = self.aug.derivatives(y, 2, bk)
        # d det / dy_b = sum_ij adj_ji dM_ij / dy_b, dM_ij/dy_b = F_{i, col_j, b}
        for i, (a, b), val in zip(rows, cols, vals, strict=True):
            i, a, b = int(i), int(a), int(b)
            if i not in rpos:
                continue
            ri = rpos[i]
            if a in cpos:
                grad[b] = grad[b] + adj[cpos[a], ri] * val
            if b in cpos and a != b:
                grad[a] = grad[a] + adj[cpos[b], ri] * val
        last = np.array([g / self.D_ref for g in grad], dtype=J.dtype)
        return np.vstack([J, last[None, :]])
