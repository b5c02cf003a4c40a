"""The potential energy of the platform and its cables at fixed rest lengths ``L0``.

At fixed ``L0`` a pose of the platform fixes every attachment point ``B_i``; each cable then
takes the one shape of eq. 2 that ends there (its 2 x 2 end-force problem,
:func:`sagedu.model.cable_forces`: the flexibility of eq. 2 is positive definite for
``Fx > 0``, so the forces are unique). The potential energy of the pose is

    V(pose) = sum_i [U_e,i + U_g,i] + m g z_C,

the cables' elastic and gravitational energies plus the platform's weight (``z_C`` the height
of the centre of mass C).

One cable (frame and signs of :mod:`sagedu.model`'s Irvine cable: origin at the anchor A,
``z`` up, ``(Fx, Fz)`` the force of the platform **on** the cable at B, ``w = mu g`` per unit
unstretched length). Along the unstretched arc ``s`` from A (``s = 0``) to B (``s = L0``)
the horizontal tension is ``H = Fx`` and the vertical one ``V(s) = Fz - w (L0 - s)``, from
``v = Fz - w L0`` at A to ``u = Fz`` at B; the tension is ``T = sqrt(H^2 + V^2)`` and the
tangent of the stretched cable ``dz/ds = (1 + T/EA) V/T``. Write ``r1 = |(H, u)|`` and
``r2 = |(H, v)|`` (the tensions at B and A), ``s+ = u + v``, ``rs = r1 + r2``.

* **Elastic energy** (Hooke on the unstretched length: ``T^2 / (2 EA)`` per unit of ``s``).
  With ``dV = w ds``::

      U_e = int_0^L0 T^2/(2 EA) ds = (1/(2 EA)) [H^2 L0 + (u^3 - v^3)/(3 w)]
          = L0/(2 EA) [H^2 + (u^2 + v^2 + s+^2)/6],

  using ``u - v = w L0``: a sum of squares, nothing cancels.

* **Gravitational energy**, relative to the height of A (the world's adds the constant
  ``w L0 z_A``). Integrating by parts (``z(0) = 0``)::

      U_g = int_0^L0 w z(s) ds = int_0^L0 w (L0 - s) z'(s) ds
          = (1/w) int_v^u (u - V) (V/EA + V/sqrt(H^2 + V^2)) dV.

  The elastic part is ``(w L0^2/EA)(u + 2 v)/6``. The catenary part, with
  ``int V^2/r dV = (V r - H^2 asinh(V/H))/2``, is as printed
  ``(1/w)[u (r1 - r2) - (u r1 - v r2)/2 + H^2 D/2]``, ``D = asinh(u/H) - asinh(v/H)``: its
  terms are of size ``T^2/w`` while the result is at most ``w L0^2/2`` in magnitude
  (``|u - V| <= w L0``, ``|V|/r <= 1``), so it would lose ``log10(T/(w L0))`` digits (three to
  six on a taut robot cable). With ``r1 - r2 = w L0 s+/rs`` (eq. 2's own cancellation-free
  difference) and ``u r1 - v r2 = w L0 (rs + s+^2/rs)/2`` the ``1/w`` goes away::

      U_g = (w L0^2/EA)(u + 2 v)/6 + (L0/(4 rs)) (4 u s+ - rs^2 - s+^2) + H^2 D/(2 w),

  and ``H D/w = x - H L0/EA`` is eq. 2's own horizontal span ``x`` (its cancellation-free
  form). Every term left is of size ``T L0`` at most: the absolute error is a few units of
  ``eps T L0``, the scale at which the total energy is rounded anyway (the platform's
  ``m g z_C`` is a tension times a height). A vertical cable (``H = 0``) needs no special
  case (``r1 = |u|``, ``r2 = |v|``, ``x = 0``).

Theorem (the FK equations are the stationarity conditions of ``V``)
--------------------------------------------------------------------
A cable in equilibrium with its end held at B has ``d(U_e + U_g)/dB = f``, the force that
holds it there, i.e. the force of the platform on the cable, ``f_i = (Fx cos alpha, Fx sin
alpha, Fz)`` in the world frame (the virtual work of the end force; the envelope theorem: the
cable's interior is at its own equilibrium, so moving the end changes the energy by the end
force's work alone). A twist ``W = (dC, dtheta)`` of the platform (a translation of C and the
rotation ``exp(dtheta^) R`` about C) moves ``B_i`` by ``dC + dtheta x r_i``, ``r_i = C B_i``,
and C up by ``dC_z``. So, at **any** pose (not only at an equilibrium),

    dV/dW = (sum_i f_i + (0, 0, m g), sum_i r_i x f_i) = E_s,

the six static rows of eq. 4 as :func:`sagedu.model.static_rows` writes them, evaluated with
the forces of the cables' end-force problems: the FK equations (eq. 2, 3 for the cables, E_s
for the platform) say exactly that the pose is a stationary point of ``V``. Differentiating
once more, ``dE_s/dW`` with the cables following their equations is the stiffness ``K`` of
:func:`sagedu.model.stiffness` (the Schur complement of ``J_FK``'s blocks), and at an
equilibrium it is the Hessian of ``W -> V(pose moved by W)`` at ``W = 0``: the two differ by
a term linear in the moment rows of ``E_s`` (rotations about different axes do not commute),
which vanishes there; so ``K`` is symmetric at an equilibrium and not elsewhere, and a
minimum of ``V`` (a stable equilibrium) is where ``K`` is positive definite.

Everything here is generic over float64 and mpmath (one code path, as the rest of
:mod:`sagedu.model`); ``tests/test_stability.py`` checks the gradient against ``E_s`` and
the Hessian against ``K`` at 40 digits.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sagedu._docstrings import shared_docs
from sagedu.errors import InvalidInputError
from sagedu.model._cable import cable_forces, irvine_unchecked
from sagedu.model._constants import G
from sagedu.model._kinematics import pose_coordinates, static_rows
from sagedu.model._pose import rotation_matrix
from sagedu.model._robot import Robot
from sagedu.model._scalar import weight_terms
from sagedu.numbers._backend import Backend, as_bool, backend_of
from sagedu.numbers._types import Numbers, PoseLike

__all__ = ["cable_energy", "PotentialEnergy", "potential_energy", "energy_terms",
           "energy_gradient", "forces_at_pose", "twist_rotation"]


def _check(bk: Backend, name: str, a: np.ndarray, positive: bool = False,
           nonneg: bool = False) -> None:
    if bk.name == "arb":
        return
    import mpmath

    fin = np.isfinite(a) if bk.name == "float" else \
        np.array([mpmath.isfinite(v) for v in a.reshape(-1)], dtype=bool)
    if not np.all(fin):
        raise InvalidInputError(f"{name} has a non-finite value")
    if positive and not as_bool(a > 0).all():
        raise InvalidInputError(f"{name} must be > 0")
    if nonneg and not as_bool(a >= 0).all():
        raise InvalidInputError(f"{name} must be >= 0")


def cable_energy(Fx: Numbers, Fz: Numbers, L0: Numbers, EA: Numbers, mu: Numbers,
                 g: Numbers = G) -> tuple[Any, Any]:
    """Elastic and gravitational energy of one Irvine cable (module docstring), J.

    Parameters
    ----------
    Fx, Fz : float, array or mpmath number
        Force of the platform on the cable at B, N (``Fx >= 0``; cable frame of eq. 2).
    L0 : float, array or mpmath number
        Unstretched length, m (> 0).
    EA, mu, g : float, array or mpmath number
        Axial stiffness (N), linear density (kg/m), gravity (m/s^2), all > 0.

    Returns
    -------
    elastic, gravitational : numbers or arrays of the backend
        ``int T^2/(2 EA) ds`` and ``int w z ds`` over the unstretched length, ``z`` measured
        from the anchor A (add ``w L0 z_A`` for the world's zero).

    Raises
    ------
    InvalidInputError
        Non-finite values, ``Fx < 0``, non-positive ``L0``, ``EA``, ``mu`` or ``g``.

    Examples
    --------
    A nearly inextensible cable hanging straight up from A carries its weight: its
    gravitational energy is ``w L0^2 / 2`` (its centre of mass at ``L0/2``):

    >>> el, gr = cable_energy(0.0, 1000.0, 10.0, 1e12, 0.1, g=10.0)
    >>> round(float(gr), 6), bool(0 < el < 1e-5)
    (50.0, True)

    Against the integral of the height along the cable (:func:`sagedu.model.cable_shape`):

    >>> from sagedu.model import cable_shape
    >>> s, x, z = cable_shape(100.0, 50.0, 10.0, 1e6, 0.1, num=2001)
    >>> _, gr = cable_energy(100.0, 50.0, 10.0, 1e6, 0.1)
    >>> bool(np.isclose(gr, 0.1 * 9.81 * np.trapezoid(z, s), rtol=1e-6))
    True
    """
    bk = backend_of(Fx, Fz, L0, EA, mu, g)
    a = [bk.asarray(v) for v in (Fx, Fz, L0, EA, mu, g)]
    for name, v, pos, nn in zip(("Fx", "Fz", "L0", "EA", "mu", "g"), a,
                                (False, False, True, True, True, True),
                                (True, False, False, False, False, False), strict=True):
        _check(bk, name, v, positive=pos, nonneg=nn)
    shape = np.broadcast_shapes(*(v.shape for v in a))
    H, u, L0, EA, mu, g = (np.broadcast_to(v, shape) for v in a)
    elastic, grav = _cable_energy(bk, H, u, L0, EA, mu, g)
    if shape == ():
        dtype = object if bk.name != "float" else float
        return np.asarray(elastic, dtype=dtype)[()], np.asarray(grav, dtype=dtype)[()]
    return elastic, grav


def _cable_energy(bk: Backend, H, u, L0, EA, mu, g):
    """The module docstring's closed forms, element-wise on arrays of one backend."""
    if bk.name == "float":
        wL0, v, s = weight_terms(u, mu, g, L0)  # w L0 carried exactly into v and s
    else:
        wL0 = mu * g * L0
        v, s = u - wL0, 2 * u - wL0
    r1, r2 = bk.hypot(H, u), bk.hypot(H, v)
    rs = r1 + r2
    elastic = L0 / (2 * EA) * (H * H + (u * u + v * v + s * s) / 6)
    x, _ = irvine_unchecked(bk, H, u, L0, EA, mu, g)
    stretch = wL0 * L0 / EA * (u + 2 * v) / 6
    # rs = r1 + r2 >= |u| + |v| >= u - v = w L0 > 0: no division by zero
    chain = L0 / (4 * rs) * (4 * u * s - rs * rs - s * s) + H * (x - H * L0 / EA) / 2
    return elastic, stretch + chain


@dataclass(frozen=True)
class PotentialEnergy:
    """The potential energy of a pose at fixed ``L0`` and its parts (module docstring).

    Attributes
    ----------
    total : number
        ``V``, J (world frame: heights from ``z = 0``).
    elastic, gravitational : arrays (n,)
        Each cable's elastic energy and its gravitational energy (world frame), J.
    platform : number
        ``m g z_C``, J.
    Fx, Fz, alpha : arrays (n,)
        The cables' forces (their end-force problems at this pose) and planes.
    gradient : array (6,)
        ``dV/dW``: the static rows ``E_s`` at these forces (force, moment about C).
    """

    total: Any
    elastic: np.ndarray
    gravitational: np.ndarray
    platform: Any
    Fx: np.ndarray
    Fz: np.ndarray
    alpha: np.ndarray
    gradient: np.ndarray


def twist_rotation(theta: Numbers, bk: Backend | None = None) -> np.ndarray:
    """``exp(theta^)``: the rotation by ``|theta|`` about ``theta`` (Rodrigues' formula).

    Parameters
    ----------
    theta : sequence of 3 numbers
        Rotation vector, rad (world frame).
    bk : Backend, optional
        By default chosen from ``theta``.

    Returns
    -------
    ndarray (3, 3)
        ``I + (sin t / t) S + (2 sin^2(t/2) / t^2) S^2`` with ``S = theta^``, ``t = |theta|``
        (no cancellation for small ``t``).

    Examples
    --------
    >>> R = twist_rotation([0.0, 0.0, np.pi / 2])
    >>> (R @ [1.0, 0.0, 0.0]).round(12).tolist()
    [0.0, 1.0, 0.0]
    """
    bk = bk or backend_of(theta)
    th = bk.asarray(theta)
    if th.shape != (3,):
        raise InvalidInputError("a rotation vector has 3 components")
    zero, one = bk.number(0.0), bk.number(1.0)
    S = np.array([[zero, -th[2], th[1]], [th[2], zero, -th[0]], [-th[1], th[0], zero]],
                 dtype=object if bk.name != "float" else float)
    eye = np.array([[one if i == j else zero for j in range(3)] for i in range(3)],
                   dtype=S.dtype)
    t2 = th[0] * th[0] + th[1] * th[1] + th[2] * th[2]
    if bk.name != "arb" and not t2 > 0:
        return eye
    t = bk.sqrt(bk.asarray([t2]))[0]
    half = bk.sin(bk.asarray([t / 2]))[0]
    a = bk.sin(bk.asarray([t]))[0] / t
    b = 2 * half * half / t2
    return eye + a * S + b * S.dot(S)


def _placed(robot: Robot, pose: PoseLike, twist: Numbers | None, bk: Backend):
    """``(C, R)`` of the pose moved by the twist: ``C + dC``, ``exp(dtheta^) R``."""
    q = pose_coordinates(bk, pose)
    C = q[:3].copy()
    R = rotation_matrix(q[3], q[4], q[5], backend=bk)
    if twist is not None:
        W = bk.asarray(twist)
        if W.shape != (6,):
            raise InvalidInputError("a twist has 6 components (dC, dtheta)")
        C = C + W[:3]
        R = twist_rotation(W[3:], bk).dot(R)
    return C, R


def _backend(pose, *values):
    return backend_of(pose.coordinates if hasattr(pose, "coordinates") else pose, *values)


@shared_docs
def forces_at_pose(robot: Robot, L0: Numbers, pose: PoseLike, twist: Numbers | None = None,
                   start: tuple[Numbers, Numbers] | None = None) -> tuple[Any, Any, Any]:
    """Each cable's forces at a pose, at fixed ``L0``: its own 2 x 2 end-force problem.

    Parameters
    ----------
    {robot}
    L0 : sequence of n numbers
        Rest lengths, m.
    {pose}
    twist : sequence of 6 numbers, optional
        Move the pose first by the twist ``(dC, dtheta)``: ``C + dC``, ``exp(dtheta^) R``.
    start : (Fx, Fz), optional
        Warm start of :func:`sagedu.model.cable_forces` (e.g. the forces of a nearby pose).

    Returns
    -------
    Fx, Fz, alpha : arrays (n,)
        Forces of the platform on the cables (N) and the cables' planes (rad, eq. 3), at the
        precision of :func:`sagedu.model.cable_forces` (1e-15 relative in float64,
        ``10^(3 - dps)`` in mpmath).

    Raises
    ------
    InvalidInputError
        Wrong lengths or an invalid pose or twist.
    ConvergenceError
        A cable's end-force problem did not converge.

    Examples
    --------
    At an IK solution the end-force problems give the IK forces back:

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> Fx2, Fz2, _ = forces_at_pose(robot, L0, pose)
    >>> bool(np.allclose(Fx2, Fx, rtol=1e-9) and np.allclose(Fz2, Fz, rtol=1e-9))
    True
    """
    bk = _backend(pose, L0, twist)
    Fx, Fz, alpha, _, _ = _forces(robot, L0, pose, twist, start, bk)
    return Fx, Fz, alpha


def _forces(robot, L0, pose, twist, start, bk):
    n = robot.n
    L0 = bk.asarray(L0)
    if L0.shape != (n,):
        raise InvalidInputError(f"L0 must have {n} values (one per cable)")
    _check(bk, "L0", L0, positive=True)
    C, R = _placed(robot, pose, twist, bk)
    data = robot.numbers(bk)
    r = data.B_rel.dot(R.T)
    d = C + r - data.A
    x = bk.hypot(d[:, 0], d[:, 1])
    alpha = bk.atan2(d[:, 1], d[:, 0])
    Fx, Fz = cable_forces(x, d[:, 2], L0, data.EA, data.mu, data.g, start=start)
    return bk.asarray(Fx), bk.asarray(Fz), alpha, r, C


@shared_docs
def energy_terms(robot: Robot, L0: Numbers, pose: PoseLike, twist: Numbers | None = None,
                 start: tuple[Numbers, Numbers] | None = None) -> PotentialEnergy:
    """The potential energy of a pose at fixed ``L0``, its parts and its gradient.

    Parameters
    ----------
    {robot}
    L0 : sequence of n numbers
        Rest lengths, m.
    {pose}
    twist, start
        As in :func:`forces_at_pose`.

    Returns
    -------
    PotentialEnergy
        In the backend of the inputs (float64 or mpmath at ``mpmath.mp.dps``).

    Raises
    ------
    InvalidInputError, ConvergenceError
        As :func:`forces_at_pose`.

    Examples
    --------
    At an equilibrium the gradient (the static rows ``E_s``) vanishes:

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> e = energy_terms(robot, L0, pose)
    >>> bool(np.abs(e.gradient).max() < 1e-8), e.elastic.shape
    (True, (6,))
    """
    bk = _backend(pose, L0, twist)
    Fx, Fz, alpha, r, C = _forces(robot, L0, pose, twist, start, bk)
    data = robot.numbers(bk)
    elastic, grav = _cable_energy(bk, Fx, Fz, bk.asarray(L0), data.EA, data.mu, data.g)
    grav = grav + data.w * bk.asarray(L0) * data.A[:, 2]
    platform = data.weight * C[2]
    total = platform + sum(elastic) + sum(grav)
    E_s = static_rows(r, bk.cos(alpha), bk.sin(alpha), Fx, Fz, data.weight)
    return PotentialEnergy(total, elastic, grav, platform, Fx, Fz, alpha, E_s)


@shared_docs
def potential_energy(robot: Robot, L0: Numbers, pose: PoseLike, twist: Numbers | None = None,
                     start: tuple[Numbers, Numbers] | None = None) -> Any:
    """``V``: the cables' elastic and gravitational energy plus the platform's weight, J.

    A function of the pose alone at fixed ``L0`` (each cable's shape follows from its end);
    its gradient in the twist coordinates is the static residual ``E_s``
    (:func:`energy_gradient`) and its Hessian at an equilibrium the stiffness ``K``
    (:func:`sagedu.model.stiffness`): module docstring.

    Parameters
    ----------
    {robot}
    L0 : sequence of n numbers
        Rest lengths, m.
    {pose}
    twist, start
        As in :func:`forces_at_pose`.

    Returns
    -------
    number
        float, or an mpmath number at ``mpmath.mp.dps``.

    Raises
    ------
    InvalidInputError, ConvergenceError
        As :func:`forces_at_pose`.

    Examples
    --------
    The symmetric robot at its equilibrium: lifting the platform by 1 mm costs energy, and so
    does lowering it (a stable equilibrium):

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> V0 = potential_energy(robot, L0, pose)
    >>> up = potential_energy(robot, L0, pose, twist=[0, 0, 1e-3, 0, 0, 0])
    >>> down = potential_energy(robot, L0, pose, twist=[0, 0, -1e-3, 0, 0, 0])
    >>> bool(up > V0 and down > V0)
    True
    """
    return energy_terms(robot, L0, pose, twist, start).total


@shared_docs
def energy_gradient(robot: Robot, L0: Numbers, pose: PoseLike, twist: Numbers | None = None,
                    start: tuple[Numbers, Numbers] | None = None) -> np.ndarray:
    """``dV/dW`` at a pose: the static rows ``E_s`` at the cables' own forces (the envelope
    theorem of the module docstring), force then moment about C.

    Parameters
    ----------
    {robot}
    L0 : sequence of n numbers
        Rest lengths, m.
    {pose}
    twist, start
        As in :func:`forces_at_pose`.

    Returns
    -------
    ndarray (6,)
        N and N m; minus the wrench that cables and gravity exert on the platform.

    Raises
    ------
    InvalidInputError, ConvergenceError
        As :func:`forces_at_pose`.

    Examples
    --------
    Against a central difference of the energy along a translation:

    >>> from sagedu.paper import symmetric_state
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> h = 1e-4
    >>> W = [0.1, 0.0, 0.0, 0.0, 0.0, 0.0]
    >>> g = energy_gradient(robot, L0, pose, twist=W)
    >>> Wp, Wm = [0.1 + h, 0, 0, 0, 0, 0], [0.1 - h, 0, 0, 0, 0, 0]
    >>> fd = (potential_energy(robot, L0, pose, twist=Wp)
    ...       - potential_energy(robot, L0, pose, twist=Wm)) / (2 * h)
    >>> bool(np.isclose(g[0], fd, rtol=1e-5))
    True
    """
    return energy_terms(robot, L0, pose, twist, start).gradient
