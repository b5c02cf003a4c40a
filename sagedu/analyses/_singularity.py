"""Singularities: locate a fold to many digits, certify it, and say what kind it is.

Where two solution branches meet (a *fold* of the branch in the parameter), the square system's
Jacobian is singular, so no Newton-type certificate applies to the system itself. Two regular
augmented systems locate the point instead; both have the parameter as an extra unknown:

* the paper's system (section III.A.2, "G_1"): the equations plus ``|J_IK| = 0`` (or
  ``|J_FK| = 0``), solved by Newton whose Jacobian needs the derivative of a determinant. The
  paper takes it by Jacobi's formula, as the sum over rows of the determinants with that row
  replaced by its derivative; that sum equals ``trace(adj(M) dM)`` (expand each determinant
  along the replaced row), which is how it is computed here, with ``adj(M) = det(M) M^-1``.
* the Moore-Spence system ``F(y) = 0, F_u(y) v = 0, l . v = 1`` (REFERENCE.md section 3),
  regular at a quadratic fold, certified here by the Kantorovich theorem in ball arithmetic
  (:func:`sagedu.solvers.certify`), its second derivatives coming from SymPy's third derivatives
  of the residual.

:func:`classify` then names the point: Irvine (some ``Fx = 0``), parallel-robot (``rank J <
6``), full IK (``J_IK`` singular, ``J`` regular), full FK, or combined (IK and FK singular).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import mpmath
import numpy as np

from sagedu._docstrings import shared_docs
from sagedu.errors import ConvergenceError, InvalidInputError, SageduError
from sagedu.model._kinematics import jacobian, wrench_matrix
from sagedu.model._layout import FK_LAYOUT, IK_LAYOUT
from sagedu.numbers._backend import MPMATH, Backend, backend_of
from sagedu.solvers._certify import Certificate, certify
from sagedu.solvers._newton import NewtonResult, newton
from sagedu.systems._parameters import state_value
from sagedu.systems._protocol import OneEquationMore
from sagedu.systems._system import System

__all__ = ["MooreSpence", "DeterminantSystem", "Fold", "fold_value", "locate_fold",
           "Classification", "classify", "singular_values", "numerical_rank", "RANK_RTOL",
           "prove_ranks", "certified_minor"]


# ------------------------------------------------------------------ augmented systems


def _det_indices(aug: System, name: str):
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

    def residual(self, w, bk: Backend | None = None) -> np.ndarray:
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

    def jacobian(self, w, bk: Backend | None = None) -> np.ndarray:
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

    def __init__(self, aug: System, param: str, y0, v0):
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

    def unknown_scale(self, w) -> np.ndarray:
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

    def split(self, w):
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

    def pack(self, y, v) -> np.ndarray:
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

    def derivatives(self, w, order: int, bk: Backend | None = None):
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

    def __init__(self, aug: System, param: str, y0):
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

    def unknown_scale(self, y) -> np.ndarray:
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


# ------------------------------------------------------------------ fold location


@dataclass
class Fold:
    """A located and (if ``certified``) proved fold of a branch.

    ``value`` is the parameter at the fold (mpmath number), ``value_string`` its certified
    digits, ``radius`` the proved bound on ``|value - true fold|``. ``det_value`` is the
    parameter from the paper's determinant system and ``agree`` whether it lies within the
    Moore-Spence enclosure (plus its own Newton accuracy).

    Attributes
    ----------
    parameter : str
    value : mpmath number
        The parameter at the fold.
    value_string : str
        Its certified digits.
    digits : int
        Certified significant digits of ``value``.
    radius : float
        Proved bound on ``|value - true fold|`` (inf if not certified).
    certified : bool
    certificate : Certificate or None
        The Kantorovich certificate of the Moore-Spence system.
    det_value : mpmath number
        The fold's parameter from the paper's system ``G_1`` (nan if Newton failed there).
    agree : bool
    state : dict
        Float64 ``pose``, ``L0``, ``Fx``, ``Fz``, ``alpha`` at the fold.
    aug : System
        The augmented system (parameter free).
    y, v : ndarray
        The fold point of ``aug`` and the null vector (mpmath numbers).
    classification : Classification or None
    seconds : float
    dps : int
        Working digits.
    system : MooreSpence or None
        The system certified (its ``l`` normalises ``v``).

    Examples
    --------
    The fold of MARIONET-CRANE's first two branches in ``x_g`` (section III.A.2; a search and
    a continuation of some seconds):

    >>> from sagedu.paper import first_fold, marionet_branches
    >>> _, branches = marionet_branches()  # doctest: +SKIP
    >>> fold = first_fold(branches[0])  # doctest: +SKIP
    >>> fold.certified, fold.agree, fold.digits >= 30  # doctest: +SKIP
    (True, True, True)
    """

    parameter: str
    value: Any
    value_string: str
    digits: int
    radius: float
    certified: bool
    certificate: Certificate | None
    det_value: Any
    agree: bool
    state: dict
    aug: System
    y: np.ndarray
    v: np.ndarray
    classification: Classification | None = None
    seconds: float = 0.0
    dps: int = 40
    #: the Moore-Spence system the certificate is about (:func:`sagedu.analyses.same_fold`
    #: certifies another fold's point in it)
    system: MooreSpence | None = None

    def to_dict(self, branch: int | None = None) -> dict:
        """JSON-ready description (the CLI's ``--json`` fold entries).

        Parameters
        ----------
        branch : int, optional
            Branch number, put first when given.

        Returns
        -------
        dict
            ``parameter``, ``value`` (the certified digits), ``digits``, ``type``, ``det_J``,
            ``min_Fx``, ``certified``, ``radius``, ``paper_system_value``, ``methods_agree``.

        Examples
        --------
        A hand-made fold (values invented) shows the layout:

        >>> state = {"Fx": np.array([3.0, 1.5]), "L0": np.array([10.0, 12.0])}
        >>> fold = Fold("x", mpmath.mpf("1.25"), "1.25", 3, 1e-3, True, None,
        ...             mpmath.mpf("1.25"), True, state, None, np.zeros(0), np.zeros(0))
        >>> d = fold.to_dict(branch=1)
        >>> list(d)[:3], d["min_Fx"], d["type"]
        (['branch', 'parameter', 'value'], 1.5, None)
        """
        c = self.classification
        d = {"parameter": self.parameter, "value": self.value_string, "digits": self.digits,
             "type": c.type if c else None, "det_J": c.det_J if c else None,
             "min_Fx": float(np.min(self.state["Fx"])), "certified": self.certified,
             "radius": self.radius, "paper_system_value": mpmath.nstr(self.det_value, 30),
             "methods_agree": self.agree}
        if branch is not None:
            d = {"branch": branch, **d}
        return d


def fold_value(fold: Fold, quantity: str) -> float:
    """A quantity at a located fold, as :func:`sagedu.continuation.branch_values` gives it
    along a branch.

    Parameters
    ----------
    fold : Fold
    quantity : str
        A cable quantity (``"L0_1"`` ...), ``"det"`` (0 at a fold), ``"det_J"`` or
        ``"min_Fx"``.

    Returns
    -------
    float
        NaN for ``"det_J"`` when the fold was not classified.

    Examples
    --------
    A hand-made fold (values invented):

    >>> state = {"Fx": np.array([3.0, 1.5]), "L0": np.array([10.0, 12.0])}
    >>> fold = Fold("x", mpmath.mpf("1.25"), "1.25", 3, 1e-3, True, None,
    ...             mpmath.mpf("1.25"), True, state, None, np.zeros(0), np.zeros(0))
    >>> fold_value(fold, "L0_2"), fold_value(fold, "det"), fold_value(fold, "min_Fx")
    (12.0, 0.0, 1.5)
    >>> math.isnan(fold_value(fold, "det_J"))
    True
    """
    if quantity == "det":
        return 0.0
    if quantity == "det_J":
        return float(fold.classification.det_J) if fold.classification else math.nan
    if quantity == "min_Fx":
        return float(np.min(fold.state["Fx"]))
    return state_value(fold.state, quantity)


def _null_vector(A: np.ndarray) -> np.ndarray:
    """The right singular vector of the smallest singular value."""
    _, _, Vt = np.linalg.svd(A)
    return Vt[-1]


def _digits_string(x, radius_abs: float) -> tuple[str, int]:
    """Decimal digits of x that the enclosure ``x +- radius`` guarantees (last one +-1)."""
    if radius_abs <= 0:
        return mpmath.nstr(x, 40), 40
    ax = abs(x)
    if ax == 0:
        return "0", 0
    digits = int(math.floor(math.log10(float(ax)) - math.log10(radius_abs)))
    digits = max(1, digits)
    return mpmath.nstr(x, digits, strip_zeros=False), digits


#: Scaled residual of the float64 Moore-Spence iterate accepted as the start of the mpmath
#: refinement when the float64 corrections do not reach Newton's tolerance (rounding noise)
_FLOAT_FOLD_RESIDUAL = 1e-9
#: Digits beyond ``dps`` at which :func:`locate_fold` works (cancellation at high tension)
_GUARD_DIGITS = 10


def locate_fold(system: System, u, param, dps: int = 40, certify_fold: bool = True,
                classify_fold: bool = True) -> Fold:
    """Locate the fold near ``(system, u)`` in ``param`` to about ``dps - 5`` digits.

    Parameters
    ----------
    system : System
        A square system at a parameter value close to the fold (for example the last point of
        :func:`sagedu.continuation.follow_certified`, or the arclength point where the tangent
        turned); ``u`` its solution there.
    param : str
        The branch's parameter; it becomes an unknown.
    dps : int
        Digits asked for: the Newton runs and the certificate work at ``dps + 10`` (guard
        digits against eq. 2's cancellation at high tension) and stop at a correction of
        ``10^(3 - dps)``.
    certify_fold : bool
        Certify the Moore-Spence solution (Kantorovich, in ball arithmetic).
    classify_fold : bool
        Classify the fold's state (:func:`classify`).

    Returns
    -------
    Fold
        The fold's parameter value with its certified digits, the paper's determinant system's
        value for comparison, and the state there.

    Raises
    ------
    ConvergenceError
        Newton on the Moore-Spence system did not converge: no fold near this point (nothing is
        invented).

    Examples
    --------
    From the point of MARIONET-CRANE's first branch where the arclength tangent turned
    (section III.A.2; :func:`sagedu.paper.first_fold` does this):

    >>> from sagedu.paper import marionet_branches
    >>> _, branches = marionet_branches()  # doctest: +SKIP
    >>> b = branches[0]  # doctest: +SKIP
    >>> k = b.folds[0].index  # doctest: +SKIP
    >>> fold = locate_fold(b.system_at(k), b.points[k].u, "x")  # doctest: +SKIP
    >>> fold.certified, fold.value_string[:14], fold.classification.type  # doctest: +SKIP
    (True, '1.198951043624', 'full IK')

    The parameter must be one of the system's fixed values:

    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE
    >>> from sagedu.systems import ik_system
    >>> ik = ik_system(robots.marionet_crane(), MARIONET_POSE)
    >>> locate_fold(ik, np.ones(18), "L0_1")
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: L0_1 is already an unknown
    """
    t0 = time.perf_counter()
    aug = system.free(param)
    kp = aug.index(param)
    q, L0, Fx, Fz, alpha = system.unpack(np.asarray(u, dtype=float))
    y0 = aug.pack(q=q, L0=L0, Fx=Fx, Fz=Fz, alpha=alpha).astype(float)
    ucols = [k for k in range(aug.n_unknowns) if k != kp]
    s = aug.unknown_scale(y0)
    Fu = aug.jacobian(y0)[:, ucols] * s[ucols] / aug.equation_scale[:, None]
    v0 = _null_vector(Fu) * s[ucols]
    # float Newton first (cheap), then the digits in mpmath
    ms = MooreSpence(aug, param, y0, v0)
    w0 = ms.pack(y0, v0)
    r = newton(ms, w0, max_iter=40)
    # a float64 residual at rounding level is enough of a start for the mpmath refinement
    # (where forces reach 1e5 N the float corrections stall at ~1e-12, above Newton's tol)
    if not (r.converged or r.residual_norm < _FLOAT_FOLD_RESIDUAL):
        raise ConvergenceError(f"no fold near this point: Newton on the Moore-Spence system "
                               f"failed ({r.message})")
    w = r.u
    ms = MooreSpence(aug, param, ms.split(w)[0], ms.split(w)[1])
    # guard digits: where forces reach 1e5-1e6 N eq. 2 loses ~6 digits to cancellation, and
    # Newton's corrections would stall above a tolerance of 10^(3 - dps) at dps digits
    work = dps + _GUARD_DIGITS
    tol = mpmath.mpf(10) ** (3 - dps)
    with mpmath.workdps(work):
        rm: NewtonResult = newton(ms, MPMATH.asarray(w), dps=work, tol=tol, max_iter=30)
        if not rm.converged:
            raise ConvergenceError(f"the fold could not be refined to {dps} digits: "
                                   f"{rm.message}")
        wm = rm.u
        cert = certify(ms, wm) if certify_fold else None
        y, v = ms.split(wm)
        value = y[kp]
        # the paper's system, from the same start, for comparison
        ds = DeterminantSystem(aug, param, y0)
        rd = newton(ds, MPMATH.asarray(ms.split(w)[0]), dps=work, tol=tol, max_iter=30)
        det_value = rd.u[kp] if rd.converged else mpmath.nan
    if cert is not None and cert.certified:
        radius = cert.existence_radius * float(cert.scale[kp])
        text, digits = _digits_string(value, radius)
        # both methods must agree to the certified digits
        agree = bool(rd.converged and abs(det_value - value) <= radius + 10.0 ** (5 - dps) *
                     abs(value))
    else:
        radius, text, digits = math.inf, mpmath.nstr(value, 15), 0
        agree = bool(rd.converged and abs(det_value - value) <= 10.0 ** (10 - dps) * abs(value))
    with mpmath.workdps(work):  # the fixed exact lengths and pose at the working precision
        qf, L0f, Fxf, Fzf, af = aug.unpack(y)
    state = {"pose": np.vectorize(float, otypes=[float])(qf),
             "L0": np.vectorize(float, otypes=[float])(L0f),
             "Fx": np.vectorize(float, otypes=[float])(Fxf),
             "Fz": np.vectorize(float, otypes=[float])(Fzf),
             "alpha": np.vectorize(float, otypes=[float])(af)}
    fold = Fold(str(param), value, text, digits, radius,
                bool(cert is not None and cert.certified), cert, det_value, agree, state, aug,
                y, v, None, 0.0, work, ms)
    if classify_fold:
        with mpmath.workdps(dps):
            fold.classification = classify(aug.robot, qf, L0f, Fxf, Fzf, af,
                                           kind=system.kind)
            if cert is not None and cert.certified:
                _prove_fold_ranks(fold, ms, cert)
    fold.seconds = time.perf_counter() - t0
    return fold


def _prove_fold_ranks(fold: Fold, ms: MooreSpence, cert: Certificate) -> None:
    """Turn the fold's rank statements into theorems, on the whole certified enclosure.

    The Moore-Spence certificate proves that a point ``(y*, v*)`` of the enclosure solves
    ``F(y*) = 0, F_u(y*) v* = 0, l . v* = 1``: ``F_u(y*)`` is singular (``v* != 0``). With
    ``alpha`` unknown, ``F_u`` is block triangular, ``[[J_IK, C3], [0, D]]`` with ``D`` the
    diagonal ``dE_alpha / dalpha``; if ``D`` is nonsingular on the enclosure, ``J_IK(y*)`` is
    singular. For an FK system ``F_u`` is ``J_FK`` itself (pose columns in angle rates, an
    invertible change from the twist where ``cos(pitch) != 0``). A certified nonzero
    ``(N - 1)``-minor of ``J_IK`` (``J_FK``) on the whole enclosure then gives corank exactly 1,
    and certified full-rank minors of the other matrices on it make the type (full IK, full
    FK) a theorem about the true fold of the robot as written.
    """
    import flint

    from sagedu.numbers._backend import get_backend
    from sagedu.solvers._certify import arb_precision

    c = fold.classification
    if c is None:
        return
    ARB = get_backend("arb")
    aug = fold.aug
    n_y = aug.n_unknowns
    bits = max(mpmath.mp.prec, 53) + 32
    with arb_precision(bits):
        r = flint.arb(cert.existence_radius)
        y_box = np.array([flint.arb(ARB.number(cert.center[k]), r * flint.arb(
            float(cert.scale[k]))) for k in range(n_y)], dtype=object)
        try:
            qb, L0b, Fxb, Fzb, ab = aug.unpack(y_box, ARB)
            Jb = aug.jacobian(y_box, ARB)
        except SageduError:
            return
        names, eqs = aug.names, aug.equation_names
        arows = [i for i, e in enumerate(eqs) if e.startswith("E_alpha")]
        acols = [k for k, nm in enumerate(names) if nm.startswith("alpha_")]
        D_ok = bool(arows) and len(arows) == len(acols) and all(
            not ARB.number(Jb[i, j]).contains(0) for i, j in zip(arows, acols, strict=True)) \
            and all(ARB.number(Jb[i, j]).is_zero() for i in arows for j in range(n_y)
                    if j not in acols and names[j] != fold.parameter
                    and not names[j].endswith("_g") and names[j] not in
                    ("roll", "pitch", "yaw"))
    ranks = {"J": c.rank_J, "J_IK": c.rank_J_IK, "J_FK": c.rank_J_FK}
    box = prove_ranks(aug.robot, qb, L0b, Fxb, Fzb, ab, ranks, None, bits=bits)
    N_ik = 3 * aug.robot.n
    # FK: F_u is J_FK with the pose's columns in roll-pitch-yaw rates; J_FK's twist columns
    # differ by the rates-to-twist map, invertible where cos(pitch) != 0
    N_fk = 3 * aug.robot.n + 6
    with arb_precision(bits):
        twist_ok = aug.kind == "FK" and not ARB.number(qb[4]).cos().contains(0)
    for k, text in box.items():
        if text.startswith("not proved"):
            continue
        if k == "J_FK" and c.rank_J_FK == N_fk - 1 and twist_ok:
            c.proofs[k] = (f"rank = {N_fk - 1} exactly at the fold: singular there (the "
                           "certified Moore-Spence enclosure holds a null vector; cos(pitch) "
                           "!= 0 on it) and " + text + " on the whole enclosure")
            c.notes = [m for m in c.notes if not m.startswith("rank J_FK <=")]
        elif k == "J_IK" and c.rank_J_IK == N_ik - 1 and D_ok:
            c.proofs[k] = (f"rank = {N_ik - 1} exactly at the fold: singular there (the "
                           "certified Moore-Spence enclosure holds a null vector) and "
                           + text + " on the whole enclosure")
            c.notes = [m for m in c.notes if not m.startswith("rank J_IK <=")]
        else:
            c.proofs[k] = text + " on the whole certified enclosure"
    c.confirmed = all(not p.startswith("not proved") for p in c.proofs.values())


# ------------------------------------------------------------------ classification


def singular_values(A, dps: int | None = None) -> np.ndarray:
    """Singular values, largest first, in float64 or in mpmath at ``dps`` digits.

    Parameters
    ----------
    A : array (m, k)
        Float64 or mpmath entries.
    dps : int, optional
        mpmath decimal digits; None for float64 (LAPACK).

    Returns
    -------
    ndarray (min(m, k),)
        Float64, or an object array of mpmath numbers.

    Examples
    --------
    >>> singular_values(np.diag([3.0, 1.0, 2.0])).tolist()
    [3.0, 2.0, 1.0]
    >>> singular_values(np.diag([3.0, 1.0, 2.0]), dps=30)[-1]
    mpf('1.0')
    """
    if dps is None:
        return np.linalg.svd(np.asarray(A, dtype=float), compute_uv=False)
    with mpmath.workdps(dps):
        S = mpmath.svd_r(mpmath.matrix(np.asarray(A).tolist()), compute_uv=False)
        vals = sorted((S[i] for i in range(S.rows)), reverse=True)
        return np.array(vals, dtype=object)


#: Default relative threshold of a float64 numerical rank: a singular value at or below
#: ``RANK_RTOL`` times the largest counts as zero (float64 Jacobians of the scaled systems are
#: accurate to about 1e-13 relative, so a true zero lands far below and a regular one far above).
RANK_RTOL = 1e-10


def numerical_rank(sv, tol: float = RANK_RTOL) -> int:
    """The number of singular values above ``tol`` times the largest.

    The one rank decision of sagedu: :func:`classify`, the plots and the notebooks call it.

    Parameters
    ----------
    sv : sequence of float or mpmath numbers
        Singular values, largest first (:func:`singular_values`).
    tol : float
        Relative threshold.

    Returns
    -------
    int

    Examples
    --------
    >>> numerical_rank([2.0, 1.0, 1e-14])
    2
    >>> numerical_rank([])
    0
    """
    top = float(sv[0]) if len(sv) else 0.0
    return int(sum(1 for s in sv if float(s) > tol * top))


@dataclass
class Classification:
    """What kind of singular point a state is, with the evidence.

    ``types`` lists every applicable kind among ``"Irvine"``, ``"parallel robot"``,
    ``"full IK"``, ``"full FK"``, ``"combined"``; ``type`` is the one to report (``"regular"``
    if none). ``sv_*`` are the singular values of the scaled matrices; ``gaps`` the ratio
    ``sigma_r / sigma_{r+1}`` at each reported rank; ``proofs`` what ball arithmetic proved
    (``confirmed``: every reported rank r is proved to be at least r).

    Attributes
    ----------
    types : list of str
    rank_J, rank_J_IK, rank_J_FK : int
        Numerical ranks of J (eq. 5), ``J_IK`` and ``J_FK`` (eq. 7); -1 at an Irvine
        singularity (not computed).
    det_J : float
        ``det J`` for 6 cables, else J's smallest singular value.
    min_Fx : float
        Smallest ``Fx``, N.
    sv_J, sv_J_IK, sv_J_FK : ndarray
        Singular values of the scaled matrices, largest first.
    confirmed : bool
        The second precision gave the same ranks.
    tol : float
        Relative rank threshold used.
    notes : list of str
        Caveats for reports.

    Examples
    --------
    The symmetric pose of section III.A.1 is a parallel-robot singularity (rank J = 3):

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> c = classify(robot, pose, L0, Fx, Fz, confirm=False)
    >>> c.type, c.rank_J, c.rank_J_IK
    ('parallel robot', 3, 15)
    >>> c.summary()[:40]
    'parallel robot: rank J = 3, rank J_IK = '
    """

    types: list[str]
    rank_J: int
    rank_J_IK: int
    rank_J_FK: int
    det_J: float
    min_Fx: float
    sv_J: np.ndarray
    sv_J_IK: np.ndarray
    sv_J_FK: np.ndarray
    confirmed: bool
    tol: float
    notes: list[str] = field(default_factory=list)
    #: per matrix (``"J"``, ``"J_IK"``, ``"J_FK"``): ``sigma_r / sigma_{r+1}``, the gap at the
    #: reported rank r (inf at full rank)
    gaps: dict = field(default_factory=dict)
    #: per matrix: what ball arithmetic proved about its rank (text), e.g. ``"rank >= 17
    #: (certified 17 x 17 minor)"``; a rank deficiency not listed here is only numerical
    proofs: dict = field(default_factory=dict)

    @property
    def type(self) -> str:
        """The kind to report: ``"combined"`` first, then parallel robot, full IK, full FK,
        Irvine; ``"regular"`` if none."""
        if not self.types:
            return "regular"
        for t in ("combined", "parallel robot", "full IK", "full FK", "Irvine"):
            if t in self.types:
                return t
        return self.types[0]

    def summary(self) -> str:
        """One line: the type, the three ranks, ``det J`` and ``min Fx``.

        Returns
        -------
        str

        Examples
        --------
        See the class example.
        """
        return (f"{self.type}: rank J = {self.rank_J}, rank J_IK = {self.rank_J_IK}, "
                f"rank J_FK = {self.rank_J_FK}, det J = {self.det_J:.6g}, "
                f"min Fx = {self.min_Fx:.6g}")


def _scaled(A, row_scale, col_scale):
    """``diag(1 / row_scale) A diag(col_scale)``."""
    A = np.asarray(A)
    if A.dtype == object:
        # mpmath entries: the scales as mpf (exact), so that no product falls back to float64
        r = np.array([mpmath.mpf(float(v)) for v in row_scale], dtype=object)
        c = np.array([mpmath.mpf(float(v)) for v in col_scale], dtype=object)
        return (A / r[:, None]) * c[None, :]
    return (A / np.asarray(row_scale, dtype=float)[:, None]) * np.asarray(col_scale,
                                                                           dtype=float)[None, :]


def classify(robot, pose, L0, Fx, Fz, alpha=None, kind: str = "IK", tol: float | None = None,
             dps: int | None = None, confirm: bool = True) -> Classification:
    """Classify the state ``(pose, L0, Fx, Fz, alpha)`` (paper sections III and IV).

    Ranks are numerical ranks of the matrices scaled by the natural sizes of equations and
    unknowns, with relative tolerance ``tol`` (default ``10**(-dps/2)`` for mpmath inputs,
    ``1e-10`` for float64). With ``confirm`` (default) every reported rank r is then proved
    to be at least r in ball arithmetic (:func:`prove_ranks`: a certified nonzero r x r minor
    at the state, the robot's data as written) and ``confirmed`` says whether all three
    proofs succeeded; a rank *deficiency* is numerical (its evidence, the gap
    ``sigma_r / sigma_{r+1}``, is in ``gaps`` and ``notes``) unless proved otherwise, as
    :func:`locate_fold` does for a fold's corank. ``confirm=False`` is the float64-only version
    for slider callbacks. For a deficiency that holds by symmetry, give the data exactly (e.g.
    :func:`sagedu.robots.symmetric_six`) and the state at the working precision: float64 data
    break the symmetry at ~1e-16. A cable with ``Fx = 0`` is an Irvine singularity: the
    Jacobians are unbounded there, so only that is reported.

    Parameters
    ----------
    robot : Robot
    pose : Pose or 6 coordinates
    L0, Fx, Fz : arrays (n,)
        The state (float64 or mpmath numbers).
    alpha : array (n,), optional
        Cable angles; default: from the pose (eq. 3).
    kind : str
        ``"IK"`` or ``"FK"``: the kind of system the state comes from (kept for the callers;
        both Jacobians are examined).
    tol : float, optional
        Relative rank threshold.
    dps : int, optional
        Digits of the first computation for mpmath inputs.
    confirm : bool
        Recompute the ranks in mpmath at ``max(30, 2 dps)`` digits.

    Returns
    -------
    Classification

    Examples
    --------
    An IK solution of MARIONET-CRANE at the pose of section III.A.2 is regular; the symmetric
    pose of the symmetric robot (III.A.1) is a parallel-robot singularity:

    >>> from sagedu import robots
    >>> from sagedu.model import cable_geometry
    >>> from sagedu.paper import MARIONET_POSE, symmetric_solution
    >>> from sagedu.analyses import reduced_ik
    >>> from sagedu.systems import ik_system
    >>> robot = robots.marionet_crane()
    >>> ik = ik_system(robot, MARIONET_POSE)
    >>> d, _ = cable_geometry(robot, ik.q)
    >>> st = ik.state(newton(ik, reduced_ik(ik, 1.01 * np.linalg.norm(d, axis=1))).solution)
    >>> classify(robot, MARIONET_POSE, st["L0"], st["Fx"], st["Fz"], confirm=False).type
    'regular'
    >>> sym = robots.symmetric_six()
    >>> pose, L0, Fx, Fz = symmetric_solution(sym)
    >>> c = classify(sym, pose, L0, Fx, Fz)  # doctest: +SKIP
    >>> c.type, c.confirmed  # doctest: +SKIP
    ('parallel robot', True)
    >>> classify(sym, pose, L0, np.zeros(6), Fz).type
    'Irvine'
    """
    bk = backend_of(pose, L0, Fx, Fz, alpha)
    if dps is None:
        dps = mpmath.mp.dps if bk.name == "mpmath" else 16
    if tol is None:
        tol = 10.0 ** (-dps / 2) if bk.name == "mpmath" else RANK_RTOL
    from sagedu.model._kinematics import cable_angles, pose_coordinates

    q = pose_coordinates(bk, pose)
    L0a, Fxa, Fza = bk.asarray(L0), bk.asarray(Fx), bk.asarray(Fz)
    f = np.vectorize(float, otypes=[float])
    mfx = float(min(f(Fxa)))
    if mfx <= 0:
        empty = np.zeros(0)
        return Classification(["Irvine"], -1, -1, -1, math.nan, mfx, empty, empty, empty,
                              True, tol, ["some Fx = 0: the Irvine partials (and J_IK, J_FK) "
                                          "are unbounded; ranks not computed"])
    al = cable_angles(robot, q, bk) if alpha is None else bk.asarray(alpha)
    n = robot.n
    W = wrench_matrix(robot, q, Fxa, Fza)
    JIK = jacobian(robot, IK_LAYOUT, q, L0a, Fxa, Fza, al, bk)
    JFK = jacobian(robot, FK_LAYOUT, q, L0a, Fxa, Fza, al, bk, wrt="twist")
    w, cols = robot.weight, (f(L0a), f(Fxa), f(Fza))
    # rows and columns scaled as the IK and FK systems scale them (FK columns: the twist)
    ik_rows, ik_cols = IK_LAYOUT.equation_scale(w, n), IK_LAYOUT.unknown_scale(*cols)
    fk_rows, fk_cols = FK_LAYOUT.equation_scale(w, n), FK_LAYOUT.unknown_scale(*cols)
    mats = {"J": W, "J_IK": _scaled(JIK, ik_rows, ik_cols),
            "J_FK": _scaled(JFK, fk_rows, fk_cols)}
    work = None if bk.name == "float" else dps
    sv1 = {k: singular_values(m, work) for k, m in mats.items()}
    r1 = {k: numerical_rank(v, tol) for k, v in sv1.items()}
    gaps = {k: _gap(v, r1[k]) for k, v in sv1.items()}
    notes = []
    proofs: dict = {}
    if confirm:
        # the rank lower bounds, proved in ball arithmetic from the state's exact numbers
        # (a different computation from the SVD: a certified nonzero r x r minor)
        from sagedu.model._pose import Pose

        qx = pose.exact if isinstance(pose, Pose) else q
        proofs = prove_ranks(robot, qx, L0a, Fxa, Fza, al, r1, mats)
        confirmed = all(not p.startswith("not proved") for p in proofs.values())
    else:
        confirmed = False
        notes.append("float64 only: no rank proved")
    for k, r in r1.items():
        size = mats[k].shape[0] if k == "J_FK" else min(mats[k].shape)
        if r < size:
            notes.append(f"rank {k} <= {r} is numerical: sigma_{r + 1} / sigma_1 = "
                         f"{_ratio(sv1[k], r):.1e} at {dps} digits, gap sigma_{r} / "
                         f"sigma_{r + 1} = {gaps[k]:.1e}")
    full = {"J": min(W.shape), "J_IK": min(JIK.shape), "J_FK": JFK.shape[0]}
    types = []
    par = r1["J"] < full["J"]
    ik_sing = r1["J_IK"] < full["J_IK"]
    fk_sing = r1["J_FK"] < full["J_FK"]
    if par:
        types.append("parallel robot")
        notes.append("J rank-deficient (parallel-robot singularity); the ranks of J_IK and J_FK "
                     "are reported as computed (the paper's section IV argument that J_FK is "
                     "then singular does not hold in general)")
    else:
        if ik_sing and fk_sing:
            types.append("combined")
        if ik_sing:
            types.append("full IK")
        if fk_sing:
            types.append("full FK")
    dJ = float(np.linalg.det(f(W))) if W.shape == (6, 6) else float(sv1["J"][-1])
    return Classification(types, r1["J"], r1["J_IK"], r1["J_FK"], dJ, mfx, sv1["J"],
                          sv1["J_IK"], sv1["J_FK"], confirmed, tol, notes, gaps, proofs)


def _gap(sv, r: int) -> float:
    """``sigma_r / sigma_{r+1}`` (inf at full rank or if ``sigma_{r+1} = 0``)."""
    if r <= 0 or r >= len(sv):
        return math.inf
    lo = float(sv[r])
    return math.inf if lo == 0 else float(sv[r - 1]) / lo


def _ratio(sv, r: int) -> float:
    return float(sv[r]) / float(sv[0]) if len(sv) > r and float(sv[0]) > 0 else 0.0


def _pivots(A: np.ndarray, r: int) -> tuple[list[int], list[int]]:
    """Rows and columns of an r x r minor of ``A`` likely to be far from singular: Gaussian
    elimination with complete pivoting, r steps (float64)."""
    B = np.array(A, dtype=float)
    rows: list[int] = []
    cols: list[int] = []
    for _ in range(r):
        C = np.abs(B)
        C[rows, :] = -1.0
        C[:, cols] = -1.0
        i, j = np.unravel_index(int(np.argmax(C)), C.shape)
        if C[i, j] <= 0:
            break
        rows.append(int(i))
        cols.append(int(j))
        B = B - np.outer(B[:, j], B[i, :]) / B[i, j]
    return rows, cols


def _equilibrated(A: np.ndarray) -> np.ndarray:
    """Rows, then columns, divided by their largest entry (for choosing pivots)."""
    A = A / np.maximum(np.abs(A).max(axis=1, keepdims=True), 1e-300)
    return A / np.maximum(np.abs(A).max(axis=0, keepdims=True), 1e-300)


def certified_minor(M_arb, A_float, r: int):
    """A ball enclosing the determinant of an r x r minor of ``M_arb`` (the minor chosen by
    pivoting on ``A_float``, a float approximation of the same matrix, scaled as the ranks
    are). Returns ``(det_ball, rows, cols)``; ``rank M >= r`` is proved when the ball
    excludes 0. ``M_arb`` may be evaluated over a box of states: the proof then holds at
    every state of the box."""
    import flint

    if r == 0:
        return flint.arb(1), [], []
    rows, cols = _pivots(A_float, r)
    if len(rows) < r:
        return flint.arb(0, math.inf), rows, cols
    from sagedu.numbers._backend import get_backend

    ARB = get_backend("arb")
    sub = flint.arb_mat([[ARB.number(M_arb[i, j]) for j in cols] for i in rows])
    return sub.det(), rows, cols


def prove_ranks(robot, q, L0, Fx, Fz, alpha, ranks: dict, mats_float: dict | None,
                bits: int | None = None) -> dict:
    """Prove ``rank >= r`` for J, J_IK and J_FK in ball arithmetic (:func:`certified_minor`).

    ``q, L0, Fx, Fz, alpha`` may be exact numbers (floats, mpmath: the state itself) or arb
    balls (a box of states, e.g. a fold's certified enclosure: then the bound holds at every
    state of the box); the robot's data enter as balls that contain them as written. Returns
    a dict of texts per matrix: ``"full rank (...)"``, ``"rank >= r (...)"`` or
    ``"not proved: ..."``.
    """
    from sagedu.errors import SageduError
    from sagedu.numbers._backend import get_backend
    from sagedu.solvers._certify import arb_precision

    ARB = get_backend("arb")
    if bits is None:
        bits = max(mpmath.mp.prec, 53) + 32
    out = {}
    with arb_precision(bits):
        try:
            qa, L0b, Fxb, Fzb, ab = (ARB.asarray(v) for v in (q, L0, Fx, Fz, alpha))
            W = wrench_matrix(robot, qa, Fxb, Fzb)
            JIK = jacobian(robot, IK_LAYOUT, qa, L0b, Fxb, Fzb, ab, ARB)
            JFK = jacobian(robot, FK_LAYOUT, qa, L0b, Fxb, Fzb, ab, ARB, wrt="twist")
        except (SageduError, ValueError, ZeroDivisionError) as exc:
            return {k: f"not proved: ball evaluation failed ({exc})" for k in ranks}
        arb_mats = {"J": W, "J_IK": JIK, "J_FK": JFK}
        for k, r in ranks.items():
            M = arb_mats[k]
            size = M.shape[0] if k == "J_FK" else min(M.shape)
            if mats_float is None:
                A = _equilibrated(np.vectorize(lambda x: float(ARB.number(x).mid()),
                                               otypes=[float])(M))
            else:
                A = np.vectorize(float, otypes=[float])(mats_float[k])
            d, _, _ = certified_minor(M, A, r)
            if d.is_finite() and not d.contains(0):
                what = "full rank" if r == size else f"rank >= {r}"
                out[k] = f"{what} (certified {r} x {r} minor, |det| >= {float(abs(d).lower()):.2e})"
            else:
                out[k] = f"not proved: the {r} x {r} minor's enclosure contains 0"
    return out

