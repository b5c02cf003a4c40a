"""Roots at which the Jacobian of the search's system is singular (paper section III.A.1).

At such a root the Kantorovich theorem cannot apply (it needs ``J^-1``), Newton loses its
quadratic convergence and the searches of :mod:`sagedu.analyses` used to discard the start.
The paper's example: the symmetric 6-cable robot at its symmetric pose, where every cable
carries the same forces, ``J`` has rank 3 and ``J_IK`` rank 15 of 18, so the IK solutions are
not isolated.

:func:`singular_root` runs a minimum-norm Gauss-Newton (steps through the truncated SVD of the
scaled Jacobian: they stay finite where ``J`` is rank-deficient, and converge quadratically
onto a manifold of roots of constant rank) from the point where a search gave up. If that
reaches a root (scaled residual <= :data:`ROOT_TOL`) whose scaled Jacobian has numerical rank
below the number of unknowns (the one rank rule, :func:`sagedu.solvers.numerical_rank` at
:data:`sagedu.solvers.RANK_RTOL`, the rule :func:`sagedu.classify` applies to the same matrix),
the root is returned as a :class:`SingularSolution` with its ranks: flagged singular, never
certified. Its evidence is ``"numerical"``: the root is a float64 point (no certificate can
exist where the Jacobian is singular) and its rank deficiency rests on the SVD.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from sagedu.analyses._branch_stability import StabilityView, stability_dict
from sagedu.errors import SageduError
from sagedu.evidence import NUMERICAL, Evidence
from sagedu.solvers._rank import numerical_rank
from sagedu.systems._protocol import scaled_jacobian
from sagedu.systems._state import StateView

if TYPE_CHECKING:  # annotations only: systems and singularity import the searches' layer
    from sagedu.analyses._classify import Classification
    from sagedu.systems._system import System

__all__ = ["SingularSolution", "min_norm_newton", "singular_root", "ROOT_TOL", "STEP_RTOL"]

ROOT_TOL = 1e-12
"""Largest scaled residual (``max |F_i| / scale_i``) of a singular root, float64."""

STEP_RTOL = 1e-9
"""Truncation of the minimum-norm Gauss-Newton steps: singular values below ``STEP_RTOL`` times
the largest are dropped from the pseudo-inverse. Not a rank decision (that is
:func:`sagedu.solvers.numerical_rank` at :data:`sagedu.solvers.RANK_RTOL`, ten times smaller):
a direction whose singular value lies between the two is kept in the rank but left out of the
step, where ``1 / sigma`` would throw the iterate far along a nearly singular direction. Its
value decides which point of a manifold of roots the iteration reaches, so it stays the one
the searches were run with."""


@dataclass(frozen=True)
class SingularSolution(StabilityView, StateView):
    """A root of a search's system at which its Jacobian is rank-deficient.

    Attributes
    ----------
    u : array
        The unknown vector (float64).
    system : System
    rank : int
        Numerical rank of the system's scaled Jacobian (``J_IK`` for an IK search, ``J_FK``
        for an FK search) at relative tolerance :data:`sagedu.solvers.RANK_RTOL`, of
        ``n_unknowns``.
    residual_norm : float
        Scaled residual at ``u``.
    classification : sagedu.analyses.Classification
        Ranks of ``J``, ``J_IK`` and ``J_FK`` (:func:`sagedu.classify`), with their own
        evidence (at most ``"proved_at_point"``: ``u`` is not a certified root).
    evidence : str
        ``"numerical"``: the root is a float64 point and its rank deficiency rests on the SVD.
    stability : sagedu.analyses.Stability
        Its verdict at the float64 point (:func:`sagedu.analyses.stability_at`, numerical).
    """

    u: np.ndarray
    system: System
    rank: int
    residual_norm: float
    classification: Classification

    certified = False  # Kantorovich needs an invertible Jacobian
    singular = True
    evidence: Evidence = NUMERICAL

    @property
    def n_unknowns(self) -> int:
        """The number of unknowns of the system."""
        return self.system.n_unknowns

    @property
    def reason(self) -> str:
        """Why the root is not certified, in words."""
        name = "J_IK" if self.system.kind == "IK" else "J_FK"
        return (f"{name} has rank {self.rank} of {self.n_unknowns}: the root is not isolated "
                "(or is multiple), so the Kantorovich theorem cannot certify it")

    def to_dict(self) -> dict:
        """JSON-ready description (the CLI's ``--json`` entries)."""
        c = self.classification
        d = self.state_dict()
        d.update({"singular": True, "certified": False, "rank": self.rank,
                  "n_unknowns": self.n_unknowns, "rank_J": c.rank_J, "rank_J_IK": c.rank_J_IK,
                  "rank_J_FK": c.rank_J_FK, "type": c.type,
                  "residual": self.residual_norm, "reason": self.reason,
                  "evidence": self.evidence, "type_evidence": c.evidence,
                  "rank_evidence": dict(c.rank_evidence),
                  "stability": stability_dict(self.stability)})
        return d


def _scaled_jacobian(system: Any, u: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`sagedu.systems.scaled_jacobian` with the two scales it used."""
    es = np.asarray(system.equation_scale, dtype=float)
    return scaled_jacobian(system, u), es, np.asarray(system.unknown_scale(u), dtype=float)


def _norm(system: Any, u: Any, es: np.ndarray) -> float:
    try:
        F = np.asarray(system.residual(u), dtype=float)
    except (SageduError, FloatingPointError):
        return math.inf
    r = float(np.max(np.abs(F) / es))
    return r if math.isfinite(r) else math.inf


def min_norm_newton(system: System, u0: Any, max_iter: int = 60, rtol: float = STEP_RTOL
                    ) -> tuple[np.ndarray, float]:
    """Gauss-Newton with minimum-norm steps (truncated SVD of the scaled Jacobian).

    Each step is ``-J^+ F`` with the singular values below ``rtol`` times the largest
    dropped (:data:`STEP_RTOL`), halved until the scaled
    residual decreases and cut so that every ``Fx`` and ``L0`` stays > 0. Returns the last
    iterate and its scaled residual.
    """
    u = np.array(u0, dtype=float)
    pos = system.positive
    try:
        J, es, s = _scaled_jacobian(system, u)
    except (SageduError, FloatingPointError, np.linalg.LinAlgError):
        return u, math.inf
    rn = _norm(system, u, es)
    for _ in range(max_iter):
        if not math.isfinite(rn) or rn <= ROOT_TOL:
            break
        try:
            J, es, s = _scaled_jacobian(system, u)
            if not np.isfinite(J).all():
                break
            U, S, Vt = np.linalg.svd(J)
        except (SageduError, FloatingPointError, np.linalg.LinAlgError):
            break
        F = np.asarray(system.residual(u), dtype=float) / es
        r = int(np.sum(S > rtol * S[0]))  # the step's truncation (STEP_RTOL), not a rank
        d = -(Vt[:r].T @ ((U[:, :r].T @ F) / S[:r])) * s
        t = 1.0
        for k in pos:
            if d[k] < 0:
                t = min(t, 0.9 * u[k] / -d[k])
        while t > 1e-10:
            rt = _norm(system, u + t * d, es)
            if rt < (1 - 1e-4 * t) * rn:
                break
            t /= 2
        else:
            break
        u, rn = u + t * d, rt
    return u, rn


def singular_root(system: System, u0: Any, max_iter: int = 60
                  ) -> tuple[np.ndarray | None, SingularSolution | None]:
    """Look for a root near ``u0`` (module docstring).

    Returns ``(u, singular)``: ``u`` the root reached (None if none), ``singular`` a
    :class:`SingularSolution` if the Jacobian is rank-deficient there, else None (a regular
    root, for the caller to certify).
    """
    from sagedu.analyses._classify import classify

    u, rn = min_norm_newton(system, u0, max_iter=max_iter)
    if not rn <= ROOT_TOL:
        return None, None
    st = system.state(u)
    if (st["Fx"] <= 0).any() or (st["L0"] <= 0).any():
        return None, None
    J, _, _ = _scaled_jacobian(system, u)
    S = np.linalg.svd(J, compute_uv=False)
    rank = numerical_rank(S)
    if rank >= system.n_unknowns:
        return u, None
    c = classify(system.robot, st["pose"], st["L0"], st["Fx"], st["Fz"], st["alpha"],
                 kind=system.kind)
    return u, SingularSolution(u, system, rank, rn, c)
