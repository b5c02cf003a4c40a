"""The kinematic systems of the paper: residuals (eq. 2-4) and Jacobians (eq. 6-7).

Unknowns and equations are ordered by a :class:`~sagedu.model.Layout` (the model's layout
module): free pose coordinates first, then one block of n values per cable quantity, in the
order ``L0, Fx, Fz, alpha``; the 2n Irvine equations ``E_I``, the n equations ``E_alpha`` when
``alpha`` is unknown, then the 6 static equations ``E_s``.

* IK at a pose (section III): unknowns ``(L0, Fx, Fz)``, equations ``(E_I, E_s)``; Jacobian
  ``J_IK = [[A', C1, C2], [0, C1^s, C2^s]]``. ``alpha_i`` follows from the pose.
* FK at given L0 (section IV, the paper's 3n + 6 formulation): unknowns
  ``(X, Fx, Fz, alpha)``, equations ``(E_I, E_alpha, E_s)``; Jacobian eq. 7.

The derivatives come from :mod:`sagedu.model`; the residuals are evaluated here with the
cancellation-free Irvine formula of :mod:`sagedu.model`. Every function takes float64 arrays or
mpmath numbers (then everything is computed at ``mpmath.mp.dps``) and returns numpy float
arrays or numpy object arrays of mpmath numbers accordingly (``sagedu.as_mpmatrix`` converts).
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

import sagedu.model._symbolic as symbolic
from sagedu._docstrings import shared_docs
from sagedu.errors import InvalidInputError, IrvineSingularityError
from sagedu.model._cable import irvine_unchecked
from sagedu.model._layout import BLOCKS, FK_LAYOUT, IK_LAYOUT, Layout
from sagedu.model._pose import COORDINATES, Pose, angular_velocity_matrix, rotation_matrix
from sagedu.model._robot import Robot, check_pose_below_anchors
from sagedu.numbers._backend import Backend, as_bool, backend_of
from sagedu.numbers._types import Numbers, PoseLike

__all__ = [
    "cable_geometry",
    "cable_angles",
    "pose_coordinates",
    "residual",
    "static_rows",
    "jacobian",
    "ik_residual",
    "ik_jacobian",
    "ik_residual_tau_beta",
    "ik_jacobian_tau_beta",
    "fk_residual",
    "fk_jacobian",
    "wrench_matrix",
    "kinematic_blocks",
    "as_mpmatrix",
    "kernel_for",
    "scatter_plan",
]

# ---------------------------------------------------------------- inputs


def _per_cable(bk: Backend, x, name: str, n: int, positive=False, nonneg=False) -> np.ndarray:
    try:
        a = bk.asarray(x)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be {n} numbers") from exc
    if a.shape != (n,):
        raise InvalidInputError(f"{name} must have {n} values (one per cable), got shape {a.shape}")
    if bk.name != "arb":
        import mpmath

        fin = np.isfinite(a) if bk.name == "float" else np.array([mpmath.isfinite(v) for v in a])
        if not fin.all():
            raise InvalidInputError(f"{name} has a non-finite value")
        if positive and not as_bool(a > 0).all():
            raise InvalidInputError(f"{name} must be > 0 for every cable")
        if nonneg and not as_bool(a >= 0).all():
            raise InvalidInputError(f"{name} must be >= 0 for every cable")
    return a


def pose_coordinates(bk: Backend, pose: PoseLike) -> np.ndarray:
    """The 6 pose coordinates ``(x, y, z, roll, pitch, yaw)`` as an array of ``bk``.

    Parameters
    ----------
    bk : Backend
        The arithmetic of the result.
    pose : Pose or sequence of 3 or 6 numbers
        Three coordinates mean ``R = I``.

    Returns
    -------
    ndarray (6,)

    Raises
    ------
    InvalidInputError
        Not 3 or 6 coordinates, or not finite.

    Examples
    --------
    >>> from sagedu.numbers import FLOAT
    >>> pose_coordinates(FLOAT, [1.0, 2.0, 3.0]).tolist()
    [1.0, 2.0, 3.0, 0.0, 0.0, 0.0]
    """
    if isinstance(pose, Pose):
        # the pose as written: float64 rounds it once, mpmath and arb convert the exact values
        q = pose.coordinates if bk.name == "float" else pose.exact
    else:
        q = np.asarray(pose, dtype=object)
        if q.shape == (3,):
            q = np.concatenate([q, [0, 0, 0]])
        if q.shape != (6,):
            raise InvalidInputError(
                "a pose is a sagedu.Pose or 6 coordinates (x, y, z, roll, pitch, yaw)"
            )
    q = bk.asarray(q)
    if bk.name == "float" and not np.isfinite(q).all():
        raise InvalidInputError("the pose has a non-finite coordinate")
    if bk.name == "mpmath":
        import mpmath

        if not all(mpmath.isfinite(v) for v in q):
            raise InvalidInputError("the pose has a non-finite coordinate")
    return q


@shared_docs
def cable_geometry(robot: Robot, q: PoseLike, bk: Backend | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """``d = A_i B_i`` and ``r = C B_i`` (world frame), arrays ``(n, 3)``, at pose coordinates q.

    Parameters
    ----------
    {robot}
    q : Pose or sequence of 3 or 6 numbers
        The pose (:func:`pose_coordinates`).
    bk : Backend, optional
        The arithmetic; by default chosen from ``q``.

    Returns
    -------
    d, r : ndarray (n, 3)
        ``d = C + R (b_i - c) - A_i`` and ``r = R (b_i - c)``.

    Raises
    ------
    {raises_pose}

    Examples
    --------
    >>> from sagedu import robots
    >>> d, r = cable_geometry(robots.symmetric_six(), [0.0, 0.0, 2.0])
    >>> d[0].tolist(), r[0].tolist()
    ([-4.5, 0.0, -6.0], [0.5, 0.0, 0.0])
    """
    bk = bk or backend_of(q)
    q = pose_coordinates(bk, q)
    R = rotation_matrix(q[3], q[4], q[5], backend=bk)
    data = robot.numbers(bk)  # the robot as written, at the working precision
    r = data.B_rel @ R.T
    d = q[:3] + r - data.A
    return d, r


@shared_docs
def cable_angles(robot: Robot, pose: PoseLike, bk: Backend | None = None) -> np.ndarray:
    """``alpha_i`` solving eq. 3 with ``x_i^r > 0`` at a pose (0 for a vertical cable).

    Parameters
    ----------
    {robot}
    {pose}
    bk : Backend, optional
        The arithmetic; by default chosen from ``pose``.

    Returns
    -------
    ndarray (n,)
        Angle of the horizontal direction from ``A_i`` towards ``B_i``, rad, in
        ``(-pi, pi]``.

    Raises
    ------
    {raises_pose}

    Examples
    --------
    At the centre of the symmetric robot, cable i points back to the axis, away from its
    anchor at angle ``(i - 1) 60`` degrees:

    >>> from sagedu import robots
    >>> alpha = cable_angles(robots.symmetric_six(), [0.0, 0.0, 2.0])
    >>> (np.degrees(alpha).round(9) + 0.0).tolist()
    [180.0, -120.0, -60.0, 0.0, 60.0, 120.0]
    """
    bk = bk or backend_of(pose)
    d, _ = cable_geometry(robot, pose, bk)
    return bk.atan2(d[:, 1], d[:, 0])


# ---------------------------------------------------------------- residual


@shared_docs
def residual(robot: Robot, layout: Layout, q: Numbers, L0: Numbers, Fx: Numbers, Fz: Numbers,
             alpha: Numbers, bk: Backend | None = None,
             geometry: tuple[np.ndarray, np.ndarray] | None = None) -> np.ndarray:
    """Residual of the equations of ``layout`` (module docstring), generic over backends.

    All arguments are given in full (pose coordinates ``q`` of length 6 and per-cable arrays);
    the layout only decides which rows are returned. ``geometry`` may pass ``(d, r)`` of
    :func:`cable_geometry` when the pose is fixed and they are already known.

    Parameters
    ----------
    {robot}
    layout : Layout
        Which quantities are unknowns and which equations are present, in order.
    q : array (6,)
        Pose coordinates.
    L0, Fx, Fz, alpha : arrays (n,)
        Per-cable values, already in the backend (unchecked: see :func:`ik_residual` and
        :func:`fk_residual` for the validating versions).
    bk : Backend, optional
        By default chosen from the inputs.
    geometry : (d, r), optional
        :func:`cable_geometry` at ``q``, if already computed.

    Returns
    -------
    ndarray (layout.n_equations(n),)

    Raises
    ------
    InvalidInputError
        (suspended robots) A pose that puts an attachment at or above its anchor.

    Examples
    --------
    >>> from sagedu.paper import symmetric_state
    >>> from sagedu import robots
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> alpha = cable_angles(robot, pose)
    >>> F = residual(robot, FK_LAYOUT, pose.coordinates, L0, Fx, Fz, alpha)
    >>> F.shape, bool(np.abs(F).max() < 1e-10)
    ((24,), True)
    """
    bk = bk or backend_of(q, L0, Fx, Fz, alpha)
    n = robot.n
    d, r = cable_geometry(robot, q, bk) if geometry is None else geometry
    if bk.name != "arb":
        check_pose_below_anchors(robot, d[:, 2])
    ca, sa = bk.cos(alpha), bk.sin(alpha)
    data = robot.numbers(bk)
    EA, mu, g = data.EA, data.mu, data.g
    x_irv, z_irv = irvine_unchecked(bk, Fx, Fz, L0, EA, mu, g)
    E_I = np.empty(2 * n, dtype=x_irv.dtype)
    E_I[0::2] = x_irv - (d[:, 0] * ca + d[:, 1] * sa)
    E_I[1::2] = z_irv - d[:, 2]
    parts = [E_I]
    if layout.alpha_rows:
        parts.append(-d[:, 0] * sa + d[:, 1] * ca)
    parts.append(static_rows(r, ca, sa, Fx, Fz, data.weight))
    return np.concatenate(parts)


def static_rows(r: Numbers, ca: Numbers, sa: Numbers, Fx: Numbers, Fz: Numbers, weight: Numbers
                ) -> np.ndarray:
    """The six static equations ``E_s = sum_i (f_i, CB_i x f_i) - (F_ext, 0)`` (eq. 4 times -1).

    ``f_i = (Fx_i cos(alpha_i), Fx_i sin(alpha_i), Fz_i)``, ``F_ext = (0, 0, -weight)``: the
    sign that makes ``dE_s/dtau = J`` (eq. 5). ``r`` is ``(n, 3)``; ``ca, sa, Fx, Fz`` are
    ``(..., n)`` with any leading batch dimensions (several states at one pose); the result is
    ``(..., 6)``. Generic over backends.

    Parameters
    ----------
    r : array (n, 3)
        ``C B_i``, world frame (:func:`cable_geometry`).
    ca, sa : arrays (..., n)
        ``cos(alpha_i)``, ``sin(alpha_i)``.
    Fx, Fz : arrays (..., n)
        Forces of the platform on the cables, N.
    weight : number
        Platform weight ``m g``, N.

    Returns
    -------
    ndarray (..., 6)
        Force rows, then moment rows about C.

    Examples
    --------
    One state solves the statics, the same state with the forces doubled does not:

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> _, r = cable_geometry(robot, pose)
    >>> alpha = cable_angles(robot, pose)
    >>> E = static_rows(r, np.cos(alpha), np.sin(alpha), np.stack([Fx, 2 * Fx]),
    ...                 np.stack([Fz, 2 * Fz]), robot.weight)
    >>> E.shape, bool(np.abs(E[0]).max() < 1e-10), round(float(E[1, 2]), 6)
    ((2, 6), True, -981.0)
    """
    f = (Fx * ca, Fx * sa, Fz)
    m = (
        r[:, 1] * f[2] - r[:, 2] * f[1],
        r[:, 2] * f[0] - r[:, 0] * f[2],
        r[:, 0] * f[1] - r[:, 1] * f[0],
    )
    E_s = np.stack([c.sum(axis=-1) for c in (*f, *m)], axis=-1)
    E_s[..., 2] = E_s[..., 2] + weight
    return E_s


# ---------------------------------------------------------------- Jacobians


@functools.cache
def scatter_plan(dk: Any, layout: Layout, n: int) -> tuple[np.ndarray, np.ndarray, bool]:
    """Where a derivative kernel's values go in a Jacobian of ``layout``.

    Parameters
    ----------
    dk : sagedu.model.DerivativeKernel
    layout : Layout
    n : int
        Number of cables.

    Returns
    -------
    tuple
        Flat target indices of the kept values in the ``(equations, unknowns)`` matrix, and
        which of the kernel's values are kept (the compiled path scatters with the same plan).
    """
    rows, cols = layout.scatter(n, dk.variables)
    ncol = layout.n_unknowns(n)
    keeps: list[np.ndarray] = []
    targets: list[np.ndarray] = []
    for (row, var) in dk.pattern:
        rr, cc = rows[row], cols[var]
        ok = (rr >= 0) & (cc >= 0)
        keeps.append(ok)
        targets.append(np.where(ok, rr * ncol + cc, -1))
    keep = np.concatenate(keeps)
    target = np.concatenate(targets)[keep]
    unique = len(np.unique(target)) == len(target)
    return keep, target, unique


def _scatter(bk: Backend, dk, layout: Layout, n: int, vals, shape) -> np.ndarray:
    """Assemble per-cable kernel values into a global matrix (summing shared pose columns)."""
    keep, target, unique = scatter_plan(dk, layout, n)
    V = np.empty((len(dk.pattern), n), dtype=float if bk.name == "float" else object)
    for k, val in enumerate(vals):
        V[k] = val
    V = V.ravel()[keep]
    out = bk.zeros(shape)
    flat = out.reshape(-1)
    if unique:
        flat[target] = V
    else:
        np.add.at(flat, target, V)
    return out


@functools.cache
def kernel_for(family: str, order: int, layout: Layout) -> Any:
    """The derivative kernel of ``family`` and ``order`` restricted to ``layout``'s unknowns.

    Parameters
    ----------
    family : {"X", "W", "TB"}
        The per-cable rows' variables (:func:`sagedu.model.kernel`).
    order : int
    layout : Layout

    Returns
    -------
    sagedu.model.DerivativeKernel
    """
    names = {"X": symbolic.VARS_X, "W": symbolic.VARS_W, "TB": symbolic.VARS_TB}[family]
    wanted = []
    for j, name in enumerate(names):
        if j < 4:
            canon = {"tau": "Fx", "beta": "Fz"}.get(name, name)
            if canon in layout.blocks or any(e == canon for e, _ in layout.extra):
                wanted.append(name)
        elif COORDINATES[j - 4] in layout.pose_unknowns:
            wanted.append(name)
    return symbolic.kernel(family, order, tuple(wanted))


def _kernel_args_X(bk, robot, q, L0, Fx, Fz, alpha):
    data = robot.numbers(bk)
    A, b, EA, w = data.A, data.B_rel, data.EA, data.w
    return (L0, Fx, Fz, alpha, *q, A[:, 0], A[:, 1], A[:, 2], b[:, 0], b[:, 1], b[:, 2], EA, w)


def _kernel_args_W(bk, robot, q, p1, p2, L0, alpha):
    d, r = cable_geometry(robot, q, bk)
    data = robot.numbers(bk)
    EA, w = data.EA, data.w
    z = bk.number(0.0)
    return (L0, p1, p2, alpha, z, z, z, z, z, z, *d.T, *r.T, EA, w)


@shared_docs
def jacobian(robot: Robot, layout: Layout, q: Numbers, L0: Numbers, Fx: Numbers, Fz: Numbers,
             alpha: Numbers, bk: Backend | None = None, wrt: str = "pose") -> np.ndarray:
    """Jacobian of :func:`residual` for ``layout``.

    ``wrt="pose"``: derivatives with respect to the pose coordinates (what Newton uses);
    ``wrt="twist"``: with respect to the twist ``W`` (the paper's eq. 6-7 blocks). The two
    differ by ``T = diag(I, E)`` on the pose columns (:mod:`sagedu.model`).

    Parameters
    ----------
    robot, layout, q, L0, Fx, Fz, alpha, bk
        As in :func:`residual`.
    wrt : {"pose", "twist"}
        Pose columns for the pose coordinates, or for the twist ``W``.

    Returns
    -------
    ndarray (layout.n_equations(n), layout.n_unknowns(n))

    Raises
    ------
    {raises_Fx0}
    InvalidInputError
        ``wrt`` is neither ``"pose"`` nor ``"twist"``.

    Examples
    --------
    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> alpha = cable_angles(robot, pose)
    >>> J = jacobian(robot, IK_LAYOUT, pose.coordinates, L0, Fx, Fz, alpha)
    >>> J.shape, int(np.linalg.matrix_rank(J))
    ((18, 18), 15)
    """
    bk = bk or backend_of(q, L0, Fx, Fz, alpha)
    n = robot.n
    if bk.name != "arb" and not as_bool(Fx != 0).all():
        raise IrvineSingularityError("the Jacobian is unbounded at Fx = 0 (Irvine singularity)")
    shape = (layout.n_equations(n), layout.n_unknowns(n))
    q = pose_coordinates(bk, q)
    if wrt == "pose" or not layout.pose_unknowns:
        dk = kernel_for("X", 1, layout)
        vals = dk(bk, *_kernel_args_X(bk, robot, q, L0, Fx, Fz, alpha))
    elif wrt == "twist":
        dk = kernel_for("W", 1, layout)
        vals = dk(bk, *_kernel_args_W(bk, robot, q, Fx, Fz, L0, alpha))
    else:
        raise InvalidInputError(f"wrt must be 'pose' or 'twist', not {wrt!r}")
    return _scatter(bk, dk, layout, n, vals, shape)


def hessian_entries(robot: Robot, layout: Layout, q, L0, Fx, Fz, alpha, bk: Backend,
                    order: int = 2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nonzero ``order``-th derivatives of the residual, for the certificates.

    Returns ``(rows, cols, vals)``: ``rows[m]`` the global equation, ``cols[m]`` a tuple of
    ``order`` global unknown indices (sorted), ``vals[m]`` the value. Pose-shared entries of
    ``E_s`` appear once per cable (their sum is the derivative).

    Parameters
    ----------
    robot, layout, q, L0, Fx, Fz, alpha, bk
        As in :func:`residual` (``bk`` required).
    order : int
        Derivative order, 2 for the Hessians.

    Returns
    -------
    rows : ndarray (m,) of int
    cols : ndarray (m, order) of int
    vals : ndarray (m,)

    Examples
    --------
    ``d2 z_irv / dFz2`` of cable 1 (equation 1, unknown ``Fz_1`` = column 12 of the IK)
    against a central difference of the Jacobian:

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> from sagedu.numbers import FLOAT
    >>> alpha = cable_angles(robot, pose)
    >>> rows, cols, vals = hessian_entries(robot, IK_LAYOUT, pose.coordinates, L0, Fx, Fz,
    ...                                    alpha, FLOAT)
    >>> m = (rows == 1) & (cols[:, 0] == 12) & (cols[:, 1] == 12)
    >>> h = 1e-3
    >>> Jp, Jm = (ik_jacobian(robot, pose, L0, Fx, Fz + s * h * np.eye(6)[0]) for s in (1, -1))
    >>> bool(np.isclose(vals[m].sum(), (Jp[1, 12] - Jm[1, 12]) / (2 * h), rtol=1e-6))
    True
    """
    n = robot.n
    q = pose_coordinates(bk, q)
    dk = kernel_for("X", order, layout)
    vals = dk(bk, *_kernel_args_X(bk, robot, q, L0, Fx, Fz, alpha))
    rows_map, cols_map = layout.scatter(n, dk.variables)
    R, C, V = [], [], []
    for entry, val in zip(dk.pattern, vals, strict=True):
        row, js = entry[0], entry[1:]
        rr = rows_map[row]
        cc = np.stack([cols_map[j] for j in js], axis=0)
        keep = (rr >= 0) & (cc >= 0).all(axis=0)
        if keep.any():
            R.append(rr[keep])
            C.append(cc[:, keep].T)
            V.append(np.broadcast_to(val, (n,))[keep])
    if not R:
        return np.zeros(0, int), np.zeros((0, order), int), bk.zeros(0)
    return np.concatenate(R), np.concatenate(C), np.concatenate(V)


# ---------------------------------------------------------------- public API


#: How each per-cable input of the IK is checked: (positive, non-negative)
_CHECKS = {"Fx": (False, True), "Fz": (False, False), "tau": (True, False),
           "beta": (False, False)}


def _ik_inputs(robot, pose, L0, first, second, names=("Fx", "Fz")):
    """Validated inputs of the IK functions: the forces as ``(Fx, Fz)`` or ``(tau, beta)``."""
    bk = backend_of(pose.coordinates if isinstance(pose, Pose) else pose, L0, first, second)
    n = robot.n
    q = pose_coordinates(bk, pose)
    L0 = _per_cable(bk, L0, "L0", n, positive=True)
    a, b = (_per_cable(bk, v, name, n, positive=_CHECKS[name][0], nonneg=_CHECKS[name][1])
            for v, name in zip((first, second), names, strict=True))
    alpha = cable_angles(robot, q, bk)
    return bk, q, L0, a, b, alpha


@shared_docs
def ik_residual(robot: Robot, pose: PoseLike, L0: Numbers, Fx: Numbers, Fz: Numbers) -> np.ndarray:
    """Residual of the IK system at a pose: ``(E_I, E_s)``, ``2n + 6`` values (eq. 2, 4).

    ``alpha_i`` are computed from the pose (eq. 3), so ``E_alpha`` holds by construction.

    Parameters
    ----------
    {robot}
    {pose}
    L0, Fx, Fz : sequences of n numbers
        Rest lengths (m, > 0) and forces of the platform on the cables (N, ``Fx >= 0``);
        floats or mpmath numbers.

    Returns
    -------
    ndarray (2n + 6,)
        ``x_1, z_1, ..., x_n, z_n`` (m) then the six static rows (N, N m).

    Raises
    ------
    InvalidInputError
        Wrong lengths, non-finite values, ``L0 <= 0``, ``Fx < 0``, or (suspended robots) an
        attachment at or above its anchor.

    Examples
    --------
    The symmetric robot's equal-tension solution (section III.A.1) solves it:

    >>> from sagedu.paper import symmetric_state
    >>> from sagedu import robots
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> F = ik_residual(robot, pose, L0, Fx, Fz)
    >>> F.shape, bool(np.abs(F).max() < 1e-10)
    ((18,), True)
    """
    bk, q, L0, Fx, Fz, alpha = _ik_inputs(robot, pose, L0, Fx, Fz)
    return residual(robot, IK_LAYOUT, q, L0, Fx, Fz, alpha, bk)


@shared_docs
def ik_jacobian(robot: Robot, pose: PoseLike, L0: Numbers, Fx: Numbers, Fz: Numbers) -> np.ndarray:
    """``J_IK = [[A', C1, C2], [0, C1^s, C2^s]]``, ``(2n + 6) x 3n`` (paper section III).

    Parameters
    ----------
    robot, pose, L0, Fx, Fz
        As in :func:`ik_residual`.

    Returns
    -------
    ndarray (2n + 6, 3n)
        Columns ``L0_1..n, Fx_1..n, Fz_1..n``.

    Raises
    ------
    InvalidInputError, IrvineSingularityError
        As :func:`ik_residual` (``Fx = 0`` for the second).

    Examples
    --------
    Against central differences of :func:`ik_residual`; at the symmetric pose ``J_IK`` is
    singular (rank 15 of 18, section III.A.1):

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> J = ik_jacobian(robot, pose, L0, Fx, Fz)
    >>> u, h = np.concatenate([L0, Fx, Fz]), 1e-6
    >>> F = lambda u: ik_residual(robot, pose, u[:6], u[6:12], u[12:])
    >>> fd = np.array([(F(u + h * e) - F(u - h * e)) / (2 * h) for e in np.eye(18)]).T
    >>> bool(np.abs(fd - J).max() < 1e-7), int(np.linalg.matrix_rank(J))
    (True, 15)
    """
    bk, q, L0, Fx, Fz, alpha = _ik_inputs(robot, pose, L0, Fx, Fz)
    return jacobian(robot, IK_LAYOUT, q, L0, Fx, Fz, alpha, bk)


def _tau_beta(bk, Fx, Fz):
    return bk.hypot(Fx, Fz), bk.atan2(Fz, Fx)


@shared_docs
def ik_residual_tau_beta(robot: Robot, pose: PoseLike, L0: Numbers, tau: Numbers, beta: Numbers
                         ) -> np.ndarray:
    """The IK residual in the ``(L0, tau, beta)`` unknowns (``Fx = tau cos beta``, ...).

    Parameters
    ----------
    {ik_tau_beta}

    Returns
    -------
    ndarray (2n + 6,)
        The same values as :func:`ik_residual` at ``Fx = tau cos(beta)``,
        ``Fz = tau sin(beta)``.

    Raises
    ------
    InvalidInputError
        Wrong lengths, non-finite values, ``tau <= 0`` or an invalid pose.

    Examples
    --------
    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> F = ik_residual_tau_beta(robot, pose, L0, np.hypot(Fx, Fz), np.arctan2(Fz, Fx))
    >>> bool(np.abs(F - ik_residual(robot, pose, L0, Fx, Fz)).max() < 1e-10)
    True
    """
    bk = backend_of(pose.coordinates if isinstance(pose, Pose) else pose, L0, tau, beta)
    tau = _per_cable(bk, tau, "tau", robot.n, positive=True)
    beta = _per_cable(bk, beta, "beta", robot.n)
    return ik_residual(robot, pose, L0, tau * bk.cos(beta), tau * bk.sin(beta))


@shared_docs
def ik_jacobian_tau_beta(robot: Robot, pose: PoseLike, L0: Numbers, tau: Numbers, beta: Numbers
                         ) -> np.ndarray:
    """Jacobian of :func:`ik_residual_tau_beta`, ``(2n + 6) x 3n``; its lower-middle block
    ``C1^s`` is the wrench matrix ``J`` of eq. 5.

    Parameters
    ----------
    {ik_tau_beta}

    Returns
    -------
    ndarray (2n + 6, 3n)
        As :func:`ik_jacobian`, with the columns of ``tau_i`` and ``beta_i`` in place of those
        of ``Fx_i`` and ``Fz_i``.

    Raises
    ------
    InvalidInputError
        As :func:`ik_residual_tau_beta`.

    Examples
    --------
    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> J_tb = ik_jacobian_tau_beta(robot, pose, L0, np.hypot(Fx, Fz), np.arctan2(Fz, Fx))
    >>> bool(np.allclose(J_tb[12:, 6:12], wrench_matrix(robot, pose, Fx, Fz)))
    True
    """
    bk, q, L0, tau, beta, alpha = _ik_inputs(robot, pose, L0, tau, beta, ("tau", "beta"))
    n = robot.n
    dk = kernel_for("TB", 1, IK_LAYOUT)
    vals = dk(bk, *_kernel_args_W(bk, robot, q, tau, beta, L0, alpha))
    return _scatter(bk, dk, IK_LAYOUT, n, vals, (2 * n + 6, 3 * n))


def _fk_inputs(robot, L0, pose, Fx, Fz, alpha):
    bk = backend_of(L0, pose.coordinates if isinstance(pose, Pose) else pose, Fx, Fz, alpha)
    n = robot.n
    q = pose_coordinates(bk, pose)
    L0 = _per_cable(bk, L0, "L0", n, positive=True)
    Fx = _per_cable(bk, Fx, "Fx", n, nonneg=True)
    Fz = _per_cable(bk, Fz, "Fz", n)
    alpha = _per_cable(bk, alpha, "alpha", n)
    return bk, q, L0, Fx, Fz, alpha


@shared_docs
def fk_residual(robot: Robot, L0: Numbers, pose: PoseLike, Fx: Numbers, Fz: Numbers, alpha: Numbers
                ) -> np.ndarray:
    """Residual of the FK system: ``(E_I, E_alpha, E_s)``, ``3n + 6`` values (eq. 2-4).

    Parameters
    ----------
    {robot}
    L0 : sequence of n numbers
        The given rest lengths, m.
    {pose}
    Fx, Fz, alpha : sequences of n numbers
        Forces (N) and cable angles (rad), unknowns of the FK.

    Returns
    -------
    ndarray (3n + 6,)

    Raises
    ------
    InvalidInputError
        Wrong lengths, non-finite values, ``L0 <= 0``, ``Fx < 0`` or an invalid pose.

    Examples
    --------
    An IK solution with its cable angles is an FK solution:

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> F = fk_residual(robot, L0, pose, Fx, Fz, cable_angles(robot, pose))
    >>> F.shape, bool(np.abs(F).max() < 1e-10)
    ((24,), True)
    """
    bk, q, L0, Fx, Fz, alpha = _fk_inputs(robot, L0, pose, Fx, Fz, alpha)
    return residual(robot, FK_LAYOUT, q, L0, Fx, Fz, alpha, bk)


@shared_docs
def fk_jacobian(robot: Robot, L0: Numbers, pose: PoseLike, Fx: Numbers, Fz: Numbers, alpha: Numbers,
                wrt: str = "pose") -> np.ndarray:
    """Jacobian of the FK system, ``(3n + 6) x (3n + 6)``, columns ``(X, Fx, Fz, alpha)``.

    ``wrt="twist"`` gives the paper's ``J_FK`` (eq. 7) with pose columns for the twist ``W``;
    ``wrt="pose"`` (default) the derivative of :func:`fk_residual` with respect to the pose
    coordinates. Unlike the printed eq. 7, the rows ``E_s`` do depend on the orientation (the
    moment arms ``C B_i`` turn with the platform): that block, ``B^s``, is kept here.

    Parameters
    ----------
    robot, L0, pose, Fx, Fz, alpha
        As in :func:`fk_residual`.
    wrt : {"pose", "twist"}
        Pose columns for the pose coordinates, or for the twist ``W``.

    Returns
    -------
    ndarray (3n + 6, 3n + 6)

    Raises
    ------
    InvalidInputError
        As :func:`fk_residual`, or an unknown ``wrt``.
    {raises_Fx0}

    Examples
    --------
    At ``R = I`` the pose and twist columns coincide (``T = I``):

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> alpha = cable_angles(robot, pose)
    >>> J = fk_jacobian(robot, L0, pose, Fx, Fz, alpha)
    >>> J.shape, bool(np.allclose(J, fk_jacobian(robot, L0, pose, Fx, Fz, alpha, wrt="twist")))
    ((24, 24), True)
    """
    bk, q, L0, Fx, Fz, alpha = _fk_inputs(robot, L0, pose, Fx, Fz, alpha)
    return jacobian(robot, FK_LAYOUT, q, L0, Fx, Fz, alpha, bk, wrt=wrt)


@shared_docs
def wrench_matrix(robot: Robot, pose: PoseLike, Fx: Numbers, Fz: Numbers) -> np.ndarray:
    """The matrix ``J`` of eq. 5, ``6 x n``: column i is ``(n_i, C B_i x n_i)``.

    ``n_i = (Fx_i cos(alpha_i), Fx_i sin(alpha_i), Fz_i) / tau_i`` is the unit tangent of cable
    i at B_i (pointing along the force that the platform applies on the cable), and
    ``J tau = (F_ext, 0)`` at equilibrium. It is SymPy's ``dE_s/dtau`` (``C1^s`` in the
    ``(tau, beta, alpha)`` parameterisation).

    Parameters
    ----------
    {robot}
    {pose}
    Fx, Fz : sequences of n numbers
        Forces of the platform on the cables, N.

    Returns
    -------
    ndarray (6, n)

    Raises
    ------
    InvalidInputError
        Wrong lengths, non-finite values, ``Fx < 0``, a cable with no force, or an invalid
        pose.

    Examples
    --------
    At the symmetric pose the six legs meet on the axis: ``J`` has rank 3 (section III.A.1);
    ``J tau`` balances the weight:

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> J = wrench_matrix(robot, pose, Fx, Fz)
    >>> int(np.linalg.matrix_rank(J)), (J @ np.hypot(Fx, Fz)).round(9).tolist()
    (3, [0.0, 0.0, -981.0, 0.0, 0.0, 0.0])
    """
    bk = backend_of(pose.coordinates if isinstance(pose, Pose) else pose, Fx, Fz)
    n = robot.n
    q = pose_coordinates(bk, pose)
    Fx = _per_cable(bk, Fx, "Fx", n, nonneg=True)
    Fz = _per_cable(bk, Fz, "Fz", n)
    tau, beta = _tau_beta(bk, Fx, Fz)
    if not as_bool(tau > 0).all():
        raise InvalidInputError("a cable with zero force has no tangent: J is undefined")
    alpha = cable_angles(robot, q, bk)
    layout = Layout((), ("Fx",))  # the tau block, named after its position
    dk = kernel_for("TB", 1, layout)
    vals = dk(bk, *_kernel_args_W(bk, robot, q, tau, beta, bk.asarray(np.ones(n)), alpha))
    full = _scatter(bk, dk, layout, n, vals, (2 * n + 6, n))
    return full[2 * n:, :]


@shared_docs
def kinematic_blocks(robot: Robot, pose: PoseLike, L0: Numbers, Fx: Numbers, Fz: Numbers,
                     alpha: Numbers | None = None, tau_beta: bool = False) -> dict[str, np.ndarray]:
    """The numerical blocks of eq. 6 for the whole robot, as a dict of arrays.

    Keys ``A'`` (2n x n), ``B1`` (2n x 6), ``B2`` (n x 6), ``C1``, ``C2``, ``C3`` (2n x n),
    ``C1^alpha`` (n x n), ``C1^s``, ``C2^s``, ``C3^s`` (6 x n) and ``B^s`` (6 x 6, the
    dependence of E_s on the orientation that eq. 6-7 leave out). With ``tau_beta`` the
    second and third blocks are with respect to ``tau`` and ``beta`` (``C1^s = J``).
    ``alpha`` defaults to the angles of the pose (eq. 3).

    Parameters
    ----------
    {robot}
    {pose}
    {L0_Fx_Fz}
    alpha : sequence of n numbers, optional
        Cable angles (rad).
    tau_beta : bool
        Force columns for ``(tau, beta)`` instead of ``(Fx, Fz)``.

    Returns
    -------
    dict of str to ndarray

    Raises
    ------
    InvalidInputError
        Wrong lengths, non-finite values, ``L0 <= 0``, ``Fx < 0`` or an invalid pose.
    {raises_Fx0}

    Examples
    --------
    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> blocks = kinematic_blocks(robot, pose, L0, Fx, Fz, tau_beta=True)
    >>> blocks["A'"].shape, blocks["B1"].shape, blocks["C1^s"].shape
    ((12, 6), (12, 6), (6, 6))
    >>> bool(np.allclose(blocks["C1^s"], wrench_matrix(robot, pose, Fx, Fz)))
    True
    """
    bk = backend_of(pose.coordinates if isinstance(pose, Pose) else pose, L0, Fx, Fz, alpha)
    n = robot.n
    q = pose_coordinates(bk, pose)
    L0 = _per_cable(bk, L0, "L0", n, positive=True)
    Fx = _per_cable(bk, Fx, "Fx", n, nonneg=True)
    Fz = _per_cable(bk, Fz, "Fz", n)
    alpha = cable_angles(robot, q, bk) if alpha is None else _per_cable(bk, alpha, "alpha", n)
    if not as_bool(Fx != 0).all():
        raise IrvineSingularityError("the blocks of eq. 6 are unbounded at Fx = 0 "
                                     "(Irvine singularity)")
    layout = Layout(COORDINATES, BLOCKS)
    if tau_beta:
        p1, p2 = _tau_beta(bk, Fx, Fz)
        dk = kernel_for("TB", 1, layout)
    else:
        p1, p2 = Fx, Fz
        dk = kernel_for("W", 1, layout)
    vals = dk(bk, *_kernel_args_W(bk, robot, q, p1, p2, L0, alpha))
    J = _scatter(bk, dk, layout, n, vals, (layout.n_equations(n), layout.n_unknowns(n)))
    I, Ia, Is = slice(0, 2 * n), slice(2 * n, 3 * n), slice(3 * n, 3 * n + 6)
    W = slice(0, 6)
    c = [slice(6 + k * n, 6 + (k + 1) * n) for k in range(4)]
    return {
        "A'": J[I, c[0]], "B1": J[I, W], "B2": J[Ia, W],
        "C1": J[I, c[1]], "C2": J[I, c[2]], "C3": J[I, c[3]],
        "C1^alpha": J[Ia, c[3]],
        "C1^s": J[Is, c[1]], "C2^s": J[Is, c[2]], "C3^s": J[Is, c[3]],
        "B^s": J[Is, W],
    }


@shared_docs
def pose_to_twist_matrix(q: PoseLike, bk: Backend | None = None) -> np.ndarray:
    """``T = diag(I_3, E)`` with ``W = T dq/dt`` (:mod:`sagedu.model`).

    Parameters
    ----------
    q : Pose or sequence of 3 or 6 numbers
        The pose (:func:`pose_coordinates`).
    bk : Backend, optional
        The arithmetic; by default chosen from the inputs.

    Returns
    -------
    ndarray (6, 6)

    Raises
    ------
    {raises_pose}

    Examples
    --------
    >>> T = pose_to_twist_matrix([0.1, 0.2, 2.0, 0.1, 0.3, -0.2])
    >>> bool(np.isclose(np.linalg.det(T), np.cos(0.3)))
    True
    """
    bk = bk or backend_of(q)
    q = pose_coordinates(bk, q)
    T = bk.zeros((6, 6))
    for i in range(3):
        T[i, i] = bk.number(1.0)
    T[3:, 3:] = angular_velocity_matrix(q[3], q[4], q[5], backend=bk)
    return T


def as_mpmatrix(a: Numbers) -> Any:
    """A numpy array (float or object) as an ``mpmath.matrix``.

    Parameters
    ----------
    a : array_like, 1-D or 2-D
        Floats or mpmath numbers.

    Returns
    -------
    mpmath.matrix
        A column for a 1-D array.

    Examples
    --------
    >>> M = as_mpmatrix(np.array([[1.0, 2.0], [3.0, 4.0]]))
    >>> M.rows, M.cols, float(M[1, 0])
    (2, 2, 3.0)
    """
    import mpmath

    a = np.asarray(a)
    if a.ndim == 1:
        return mpmath.matrix([mpmath.mpf(v) for v in a])
    return mpmath.matrix([[mpmath.mpf(v) for v in row] for row in a])
