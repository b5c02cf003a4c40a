"""Stability of an equilibrium: which IK and FK solutions a real robot holds.

An FK solution is an equilibrium of the platform at fixed rest lengths; an IK solution is one
at its own lengths. The platform rests there only if the equilibrium is **stable**: its
stiffness ``K`` (:func:`sagedu.model.stiffness`, the Schur complement of ``J_FK``'s blocks,
the Hessian of the potential energy) is positive definite. With ``index`` negative
eigenvalues, the energy decreases along ``index`` independent directions and the platform
leaves.

The verdict, with its evidence (:mod:`sagedu.evidence`):

* **proved** -- the solution is certified (Kantorovich: a true root lies in a stated box).
  ``K`` is evaluated in ball arithmetic over that whole box, on the robot as written
  (lengths, anchors and cable data as exact decimals), so the balls contain the true root's
  ``K``; its inertia is then proved by an arb ``L D L^T`` and Sylvester's law of inertia
  (:func:`sagedu.solvers.ldl_inertia`). ``stable`` (index 0) or ``unstable`` with its index
  is a theorem about the true equilibrium;
* **numerical** -- the point is not certified (a float point of a branch), or the balls are
  too wide to decide a pivot's sign (near a fold, where the smallest eigenvalue goes through
  zero): the verdict is the float64 eigenvalues' (or ``None``: undecided), and the smallest
  eigenvalue's enclosure is reported when arb gives one.

The eigenvalues are those of ``diag(I, I/l) K diag(I, I/l)`` (:func:`sagedu.model.
scaled_stiffness`, ``l`` the platform's largest attachment radius), so translations and
rotations compare in N/m; the congruence keeps the inertia.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sagedu.errors import SageduError
from sagedu.evidence import NUMERICAL, PROVED, Evidence, describe
from sagedu.model._kinematics import cable_angles, jacobian
from sagedu.model._layout import FK_LAYOUT
from sagedu.model._robot import Robot
from sagedu.model._stiffness import rotation_length, scaled_stiffness, stiffness_from_jacobian
from sagedu.numbers._backend import FLOAT, get_backend
from sagedu.solvers._certify import Certificate, arb_precision
from sagedu.solvers._inertia import eigenvalue_enclosures, ldl_inertia
from sagedu.systems._system import System

__all__ = ["Stability", "stability", "stability_at", "STABILITY_BITS"]

STABILITY_BITS = 96
"""Precision (bits) of the ball evaluation of ``K`` for a float64-certified solution (more
for an mpmath one: its own precision plus 32)."""


@dataclass(frozen=True)
class Stability:
    """The stability verdict of one equilibrium (module docstring).

    Attributes
    ----------
    stable : bool or None
        True (``K`` positive definite), False (some negative eigenvalue), None (undecided).
    index : int or None
        The number of negative eigenvalues of ``K`` (None when undecided).
    eigenvalues : list of float
        The scaled eigenvalues, ascending, N/m (float64 midpoints).
    bounds : list of (float, float) or None
        Proved enclosures of the scaled eigenvalues, ascending (None when not proved).
    evidence : str
        ``"proved"`` or ``"numerical"``.
    length : float
        The rotation scale ``l``, m.
    reason : str
        What decided the verdict, or why it is undecided.

    Examples
    --------
    The symmetric robot at its equal-tension lengths (section III.A.1):

    >>> from sagedu.paper import symmetric_fk
    >>> from sagedu.analyses import Solution
    >>> from sagedu.solvers import certify
    >>> robot, fk, u = symmetric_fk()
    >>> s = stability(Solution(u, fk, certify(fk, u)))
    >>> s.stable, s.index, s.evidence
    (True, 0, 'proved')
    """

    stable: bool | None
    index: int | None
    eigenvalues: list
    bounds: list | None
    evidence: Evidence
    length: float
    reason: str = field(default="", repr=False)

    @property
    def smallest(self) -> tuple[float, float]:
        """The smallest scaled eigenvalue's enclosure (proved) or its float value twice."""
        if self.bounds:
            return self.bounds[0]
        v = self.eigenvalues[0] if self.eigenvalues else float("nan")
        return (v, v)

    def label(self) -> str:
        """``"stable"``, ``"unstable (index k)"`` or ``"undecided"``."""
        if self.stable is None:
            return "undecided"
        return "stable" if self.stable else f"unstable (index {self.index})"

    def describe(self) -> str:
        """One line: the verdict, the smallest eigenvalue, and what backs it."""
        lo, hi = self.smallest
        small = (f"smallest eigenvalue {lo:.4g} N/m" if lo == hi
                 else f"smallest eigenvalue in [{lo:.4g}, {hi:.4g}] N/m")
        return f"{self.label()}, {small} -- {describe(self.evidence)}"

    def to_dict(self) -> dict:
        """JSON-ready: ``stable``, ``index``, ``eigenvalues``, ``bounds``, ``evidence``,
        ``length``, ``reason``.

        Examples
        --------
        >>> Stability(True, 0, [1.0], [(0.5, 1.5)], "proved", 1.0).to_dict()["bounds"]
        [[0.5, 1.5]]
        """
        return {"stable": self.stable, "index": self.index,
                "eigenvalues": [float(v) for v in self.eigenvalues],
                "bounds": None if self.bounds is None else [[a, b] for a, b in self.bounds],
                "evidence": self.evidence, "length": self.length, "reason": self.reason}


def _float_verdict(K: np.ndarray, length: float, reason: str,
                   bounds: list | None = None) -> Stability:
    Ks = scaled_stiffness(np.asarray(K, dtype=float), length)
    ev = np.linalg.eigvalsh((Ks + Ks.T) / 2)
    if not np.isfinite(ev).all():
        return Stability(None, None, ev.tolist(), None, NUMERICAL, length,
                         "non-finite stiffness")
    index = int((ev < 0).sum())
    return Stability(index == 0, index, ev.tolist(), bounds, NUMERICAL, length, reason)


def _ball_box(u: np.ndarray, cert: Certificate) -> np.ndarray:
    import flint

    return np.array([flint.arb(get_backend("arb").number(u[k]), cert.radius_of(k))
                     for k in range(len(u))], dtype=object)


def stability_at(system: System, u: Any, certificate: Certificate | None = None) -> Stability:
    """The stability of the equilibrium at ``u`` of an IK or FK system (module docstring).

    Parameters
    ----------
    system : System
        An IK system (the equilibrium at the solution's own lengths) or an FK system.
    u : array
        Its unknowns at the equilibrium (float64 or mpmath).
    certificate : Certificate, optional
        When given and certified, ``K`` is enclosed over its existence box and the verdict is
        proved (when the pivots' signs are); otherwise the verdict is numerical.

    Returns
    -------
    Stability

    Examples
    --------
    MARIONET-CRANE's IK solution at the pose of section III.A.2, from the float64 point (a
    numerical verdict):

    >>> from sagedu.paper import marionet_ik
    >>> robot, system, u = marionet_ik()
    >>> stability_at(system, u).evidence
    'numerical'
    """
    robot: Robot = system.robot
    n = robot.n
    length = rotation_length(robot)
    q, L0, Fx, Fz, alpha = system.unpack(np.asarray(u), None)
    Jf = jacobian(robot, FK_LAYOUT, q, L0, Fx, Fz, alpha, None, wrt="twist")
    try:
        Kf = stiffness_from_jacobian(np.vectorize(float, otypes=[float])(Jf), n, FLOAT)
    except SageduError as exc:
        return Stability(None, None, [], None, NUMERICAL, length, f"no stiffness: {exc}")
    if certificate is None or not certificate.certified:
        return _float_verdict(Kf, length, "float64 eigenvalues at an uncertified point")
    import mpmath

    mp_point = np.asarray(u).dtype == object
    bits = max(STABILITY_BITS, mpmath.mp.prec + 32) if mp_point else STABILITY_BITS
    ARB = get_backend("arb")
    with arb_precision(bits):
        box = _ball_box(np.asarray(u), certificate)
        try:
            qb, L0b, Fxb, Fzb, alphab = system.unpack(box, ARB)
            if system.kind == "IK":
                alphab = cable_angles(robot, qb, ARB)
            Jb = jacobian(robot, FK_LAYOUT, qb, L0b, Fxb, Fzb, alphab, ARB, wrt="twist")
            Kb = scaled_stiffness(stiffness_from_jacobian(Jb, n, ARB), length)
        except SageduError as exc:
            return _float_verdict(Kf, length, f"the ball evaluation failed: {exc}")
        inertia = ldl_inertia(Kb)
        bounds = eigenvalue_enclosures(Kb)
    if not inertia.decided:
        v = _float_verdict(Kf, length, "")
        return Stability(None, None, v.eigenvalues, bounds, NUMERICAL, length,
                         "a pivot of L D L^T contains zero on the certified box (near a fold)")
    Ks = scaled_stiffness(Kf, length)
    ev = sorted(np.linalg.eigvalsh((Ks + Ks.T) / 2).tolist())
    if bounds is not None:
        ev = [0.5 * (a + b) for a, b in bounds]
    return Stability(inertia.negative == 0, inertia.negative, ev, bounds, PROVED, length,
                     "L D L^T in ball arithmetic on the certified box (Sylvester)")


def stability(solution: Any) -> Stability:
    """The stability of a certified IK or FK solution (:func:`stability_at`).

    Parameters
    ----------
    solution : Solution
        From an IK or FK search (anything with ``system``, ``u`` and ``certificate``).

    Returns
    -------
    Stability

    Examples
    --------
    >>> from sagedu.paper import marionet_ik
    >>> from sagedu.solvers import certify
    >>> from sagedu.analyses import Solution
    >>> robot, system, u = marionet_ik()
    >>> s = stability(Solution(u, system, certify(system, u)))
    >>> s.evidence, s.stable in (True, False)
    ('proved', True)
    """
    return stability_at(solution.system, solution.u, getattr(solution, "certificate", None))
