"""Steepest descent of the potential energy at fixed lengths (the path of a jump).

:func:`steepest_descent` integrates ``dW/dt = -M^{-1} E_s(pose)`` (the module docstring of
:mod:`sagedu.analyses` on jumps, :func:`sagedu.analyses.release_from_fold`, says why and with
which metric): the linearly implicit Euler method in the scaled twist, with step doubling.
:class:`GradientFlow` gives ``E_s`` and the scaled stiffness at a pose, every cable solved
there from its own two equations (:func:`sagedu.cable_forces`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from sagedu.analyses._rotations import rotation_step
from sagedu.analyses._twist import twist_jacobian
from sagedu.errors import ConvergenceError, InvalidInputError, SageduError
from sagedu.evidence import NUMERICAL, Evidence
from sagedu.model._cable import cable_forces
from sagedu.model._kinematics import cable_geometry
from sagedu.model._pose import rotation_matrix
from sagedu.model._stiffness import rotation_length, scaled_stiffness, stiffness_from_jacobian
from sagedu.systems._system import System

__all__ = ["DescentPath", "GradientFlow", "steepest_descent", "join_paths", "pose_distance"]


@dataclass
class DescentPath:
    """A steepest-descent path of the potential energy at fixed lengths (module docstring).

    Attributes
    ----------
    q : ndarray (m, 6)
        The poses along the path (accepted steps), the first the start.
    t : ndarray (m,)
        The flow's time, m/N (``dz/dt = -S E_s``).
    residual : ndarray (m,)
        ``max |E_s| / (m g)`` at each pose (the cables solved there).
    energy : ndarray (m,)
        The energy relative to the start, J: the trapezoidal line integral of ``E_s`` along
        the path (the module docstring's merit).
    smallest : ndarray (m,)
        The smallest eigenvalue of the scaled ``K`` at each pose, N/m.
    u : ndarray
        The FK unknowns at the last pose.
    converged : bool
        The residual went below the tolerance.
    steps, rejected : int
        Accepted and rejected steps.
    reason : str
        Why it stopped.
    metric_length : float
        ``l`` of the metric, m.
    potential : ndarray (m,) or None
        The potential energy at each pose, J, when :func:`steepest_descent` was given it.
    evidence : str
        ``"numerical"``: a float64 integration.
    """

    q: np.ndarray
    t: np.ndarray
    residual: np.ndarray
    energy: np.ndarray
    smallest: np.ndarray
    u: np.ndarray
    converged: bool
    steps: int
    rejected: int
    reason: str
    metric_length: float
    potential: np.ndarray | None = None

    @property
    def evidence(self) -> Evidence:
        """``"numerical"`` (float64 integration of the flow)."""
        return NUMERICAL

    @property
    def length(self) -> float:
        """Length of the path of the centre of mass, m."""
        return float(np.linalg.norm(np.diff(self.q[:, :3], axis=0), axis=1).sum())

    def arclength(self) -> np.ndarray:
        """The path's length from its start at each pose, m: translations of C and rotations
        times ``l`` (the angle between successive rotation matrices: the roll-pitch-yaw
        angles jump where the path passes the gimbal lock, the rotation does not)."""
        steps = [pose_distance(a, b, self.metric_length) for a, b in zip(self.q[:-1], self.q[1:],
                                                                          strict=True)]
        return np.concatenate([[0.0], np.cumsum(steps)])

    def thinned(self, max_points: int) -> np.ndarray:
        """Indices of at most ``max_points`` poses, evenly spread along the path's length,
        the first and the last included."""
        m = len(self.q)
        if m <= max_points:
            return np.arange(m)
        s = self.arclength()
        k = np.searchsorted(s, np.linspace(0.0, s[-1], max_points))
        return np.unique(np.concatenate([[0], np.clip(k, 0, m - 1), [m - 1]]))

    def to_dict(self, max_points: int | None = None) -> dict:
        """JSON-ready: ``poses``, ``t``, ``residual``, ``energy`` (the merit), ``potential``,
        ``smallest``, ``converged``, ``steps``, ``rejected``, ``reason``, ``length``,
        ``metric``, ``integrator``, ``evidence``; at most ``max_points`` poses when given
        (:meth:`thinned`)."""
        k = np.arange(len(self.q)) if max_points is None else self.thinned(max_points)
        return {"poses": self.q[k].tolist(), "t": self.t[k].tolist(),
                "residual": self.residual[k].tolist(), "energy": self.energy[k].tolist(),
                "potential": None if self.potential is None else self.potential[k].tolist(),
                "smallest": self.smallest[k].tolist(), "converged": self.converged,
                "steps": self.steps, "rejected": self.rejected, "reason": self.reason,
                "length": self.length,
                "metric": {"M": "diag(1, 1, 1, l^2, l^2, l^2)", "l": self.metric_length},
                "integrator": "linearly implicit Euler, step doubling", "evidence": NUMERICAL}


class GradientFlow:
    """``E_s`` and ``S K S`` at a pose of an FK system, the cables solved there.

    Attributes
    ----------
    system : System
        The FK system (its lengths fixed).
    l : float
        The rotation length of the metric, m (:func:`sagedu.model.rotation_length`).
    S : ndarray (6,)
        ``diag(1, 1, 1, 1/l, 1/l, 1/l)``: the scaled twist is ``W / S``.
    forces : (ndarray, ndarray) or None
        The warm start of the cables' ``(Fx, Fz)`` at the next pose.

    Examples
    --------
    At an equilibrium ``E_s`` vanishes (the symmetric robot of section III.A.1):

    >>> from sagedu.paper import symmetric_fk
    >>> robot, fk, u = symmetric_fk()
    >>> _, Es, Ks = GradientFlow(fk).at(u[:6])
    >>> bool(np.abs(Es).max() < 1e-9 * robot.weight), bool(np.linalg.eigvalsh(Ks).min() > 0)
    (True, True)
    """

    def __init__(self, system: System) -> None:
        self.system = system
        robot = system.robot
        self.robot, self.n = robot, robot.n
        self.L0 = np.asarray(system.L0, dtype=float)
        self.l = rotation_length(robot)
        self.S = np.array([1.0, 1.0, 1.0, 1 / self.l, 1 / self.l, 1 / self.l])
        self.forces: tuple | None = None

    def at(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The unknowns, ``E_s`` (N, N m) and the scaled ``S K S`` (N/m) at pose ``q``.

        Raises
        ------
        ConvergenceError
            A cable cannot be solved at ``q`` (or has no positive ``Fx``).
        """
        rob = self.robot
        d, _ = cable_geometry(rob, q)
        rho = np.hypot(d[:, 0], d[:, 1])
        Fx, Fz = cable_forces(rho, d[:, 2], self.L0, rob.EA, rob.mu, rob.g, start=self.forces)
        if not (np.all(np.isfinite(Fx)) and np.all(Fx > 0)):
            raise ConvergenceError("a cable has no positive Fx at this pose")
        u = self.system.pack(q=q, Fx=Fx, Fz=Fz, alpha=np.arctan2(d[:, 1], d[:, 0]))
        Es = np.asarray(self.system.residual(u), dtype=float)[3 * self.n:]
        K = stiffness_from_jacobian(twist_jacobian(self.system, u), self.n)
        return u, Es, scaled_stiffness(K, self.l)

    def step(self, q: np.ndarray, Es: np.ndarray, Ks: np.ndarray, h: float
             ) -> tuple[np.ndarray, np.ndarray]:
        """One linearly implicit Euler step ``(I + h S K S) dz = -h S E_s``: the new pose
        and the twist taken."""
        dz = np.linalg.solve(np.eye(6) + h * Ks, -h * self.S * Es)
        W = self.S * dz
        return rotation_step(q, W), W


def steepest_descent(system: System, q0: Any, *, tol: float = 1e-5, max_move: float = 0.05,
                     residual_tol: float = 1e-9, max_steps: int = 20_000,
                     h0: float = 1e-7, energy: Callable[[np.ndarray], Any] | None = None
                     ) -> DescentPath:
    """Follow the steepest descent of the potential energy from pose ``q0`` (module docstring).

    Parameters
    ----------
    system : System
        An FK system (the lengths fixed).
    q0 : array (6,)
        The start pose.
    tol : float
        Largest local error per step (the step-doubling estimate, scaled twist, m).
    max_move : float
        Largest move per step (scaled twist, m).
    residual_tol : float
        Stop when ``max |E_s| / (m g)`` is below it.
    max_steps : int
        Steps allowed (accepted and rejected).
    h0 : float
        First time step, m/N.
    energy : callable, optional
        ``energy(q)``: the potential energy at pose ``q`` (J), evaluated at every pose of
        the path into :attr:`DescentPath.potential` (e.g. ``lambda q: potential_energy(robot,
        L0, q)``); the path does not use it.

    Returns
    -------
    DescentPath
        ``converged`` False when the steps ran out or no step was accepted (``reason``).

    Raises
    ------
    InvalidInputError
        Not an FK system.
    ConvergenceError
        The cables cannot be solved at the start pose.

    Examples
    --------
    The symmetric robot at its equal-tension lengths (section III.A.1), released 10 cm off
    its stable equilibrium, goes back to it:

    >>> from sagedu.paper import symmetric_fk
    >>> robot, fk, u = symmetric_fk()
    >>> path = steepest_descent(fk, u[:6] + [0.1, 0.0, 0.0, 0.0, 0.0, 0.0])
    >>> path.converged, bool(np.allclose(path.q[-1], u[:6], atol=1e-6))
    (True, True)
    >>> bool(np.all(np.diff(path.energy) <= 0))
    True
    """
    if system.kind != "FK":
        raise InvalidInputError("steepest_descent follows an FK system (fixed lengths)")
    flow = GradientFlow(system)
    q = np.asarray(q0, dtype=float).copy()
    weight = float(system.robot.weight)
    u, Es, Ks = flow.at(q)
    flow.forces = tuple(system.state(u)[k] for k in ("Fx", "Fz"))
    qs, ts, res, en, sm = [q], [0.0], [float(np.abs(Es).max()) / weight], [0.0], []
    pot = [] if energy is None else [float(energy(q))]
    sm.append(float(np.linalg.eigvalsh((Ks + Ks.T) / 2)[0]))
    h, t, E, steps, rejected = h0, 0.0, 0.0, 0, 0
    reason, converged = "the steps ran out", False
    while steps + rejected < max_steps:
        if res[-1] < residual_tol:
            converged, reason = True, f"static residual below {residual_tol:g} m g"
            break
        lam = np.linalg.eigvalsh((Ks + Ks.T) / 2)
        if lam[0] < 0:  # keep I + h S K S regular where the energy curves down
            h = min(h, 0.5 / -lam[0])
        try:
            q_full, _ = flow.step(q, Es, Ks, h)
            q_half, W1 = flow.step(q, Es, Ks, h / 2)
            u_h, Es_h, Ks_h = flow.at(q_half)
            q_new, W2 = flow.step(q_half, Es_h, Ks_h, h / 2)
            u_n, Es_n, Ks_n = flow.at(q_new)
        except (SageduError, np.linalg.LinAlgError):
            rejected += 1
            h /= 4
            if h < 1e-30:
                reason = "no step accepted (the cables cannot be solved ahead)"
                break
            continue
        err = pose_distance(q_new, q_full, flow.l, norm="max")
        move = float(np.max(np.abs(np.concatenate([W1, W2]) / np.tile(flow.S, 2))))
        dE = 0.5 * float((Es + Es_h) @ W1) + 0.5 * float((Es_h + Es_n) @ W2)
        if err > tol or move > max_move or dE > 0:
            rejected += 1
            h *= max(0.2, 0.9 * math.sqrt(tol / max(err, 1e-300))) if err > tol else 0.5
            continue
        steps += 1
        t += h
        E += dE
        q, Es, Ks, u = q_new, Es_n, Ks_n, u_n
        flow.forces = tuple(system.state(u)[k] for k in ("Fx", "Fz"))
        qs.append(q)
        ts.append(t)
        res.append(float(np.abs(Es).max()) / weight)
        en.append(E)
        sm.append(float(np.linalg.eigvalsh((Ks + Ks.T) / 2)[0]))
        if energy is not None:
            pot.append(float(energy(q)))
        h *= min(4.0, 0.9 * math.sqrt(tol / max(err, 1e-300)))
    return DescentPath(np.array(qs), np.array(ts), np.array(res), np.array(en), np.array(sm),
                       u, converged, steps, rejected, reason, flow.l,
                       None if energy is None else np.array(pot))


def pose_distance(a: Any, b: Any, length: float, norm: str = "2") -> float:
    """The distance between two poses, m: the translation of C and ``length`` times the angle
    of the rotation from one orientation to the other (independent of how the angles write
    them, the gimbal lock included).

    Parameters
    ----------
    a, b : array (6,)
        Pose coordinates.
    length : float
        m per radian.
    norm : ``"2"`` or ``"max"``
        Euclidean, or the largest of the translation's components and the rotation's.

    Examples
    --------
    >>> round(pose_distance([0, 0, 0, 0, 0, 0], [0.3, 0, 0.4, 0, 0, np.pi / 2], 1.0), 6)
    1.648454
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    R = rotation_matrix(*a[3:]).T @ rotation_matrix(*b[3:])
    angle = math.acos(min(1.0, max(-1.0, (float(np.trace(R)) - 1.0) / 2.0)))
    d = b[:3] - a[:3]
    if norm == "max":
        return max(float(np.abs(d).max()), length * angle)
    return math.sqrt(float(d @ d) + (length * angle) ** 2)


def join_paths(paths: list[DescentPath]) -> DescentPath:
    """One path from successive descents (times and energies continued from the previous
    path's end).

    Examples
    --------
    >>> p = DescentPath(np.zeros((1, 6)), np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1),
    ...                 np.zeros(30), True, 0, 0, "", 1.0)
    >>> len(join_paths([p, p]).q)
    2
    """
    if len(paths) == 1:
        return paths[0]
    q, t, r, E, s = [paths[0].q], [paths[0].t], [paths[0].residual], [paths[0].energy], \
        [paths[0].smallest]
    for p in paths[1:]:
        q.append(p.q)
        t.append(p.t + t[-1][-1])
        r.append(p.residual)
        E.append(p.energy + E[-1][-1])
        s.append(p.smallest)
    last = paths[-1]
    return DescentPath(np.vstack(q), np.concatenate(t), np.concatenate(r), np.concatenate(E),
                       np.concatenate(s), last.u, last.converged,
                       sum(p.steps for p in paths), sum(p.rejected for p in paths),
                       last.reason, last.metric_length)
