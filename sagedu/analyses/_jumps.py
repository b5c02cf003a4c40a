"""Folds as stability events, and where the platform goes when a stable branch ends.

Along a branch of FK solutions (fixed lengths but one, :func:`sagedu.analyses.follow_to_ends`)
the platform's stiffness ``K`` (:func:`sagedu.model.stiffness`, the Schur complement of
``J_FK``'s blocks) changes its inertia only where it is singular. ``det J_FK = det C_c det K``
with ``C_c`` (the cables' own block) regular, so ``K`` is singular exactly at the folds; a
fold is a **saddle-node**: one eigenvalue of ``K`` goes through zero (as the square root of
the distance to the fold, along the null vector of ``J_FK``), so the **index** (the number of
negative eigenvalues, :func:`sagedu.analyses.stability`) changes by exactly one from the
branch before the turn to the partner after it. :func:`stability_events` checks it on every
branch of a study: the index at each starting FK solution, at the last regular point before
each turn and the first after it, each point polished and certified (float64, or 30 digits
when the float64 box is too wide for the proof), so every index is **proved** where the arb
``L D L^T`` decides it.

**The jump.** A platform resting on a stable branch that ends at a fold has nowhere to stay
when the length moves past it: the two equilibria that met there are gone. A quasi-static
release goes down the potential energy from where it was. :func:`release_from_fold` takes the
lengths just past the fold (``L0_1* - delta`` for a branch that came down to it), starts at
the fold's pose displaced along the fold's unstable direction (the null vector of ``K``, the
pose part of the Moore-Spence null vector of ``J_FK``, turned into a twist), and follows the
**steepest descent** of the energy (:func:`steepest_descent`; not a dynamic simulation:
there is no inertia, damping or time scale of the real robot in it)::

    dW/dt = -M^{-1} E_s(pose),      M = diag(1, 1, 1, l^2, l^2, l^2),

``W`` the twist (translation of the centre of mass, rotation vector about it, world frame),
``E_s`` the six static equations (eq. 4) with every cable's ``(Fx, Fz)`` solved at the pose
from its own two equations (:func:`sagedu.cable_forces`): ``E_s`` is the gradient of the
potential energy in the twist (``K`` its Hessian), and ``l`` the rotation length
(:func:`sagedu.model.rotation_length`), so that a rotation and a translation of the
attachments weigh alike. In the scaled twist ``z = (dC, l dtheta)`` the flow is ``dz/dt =
-S E_s``, ``S = diag(1, 1, 1, 1/l, 1/l, 1/l)``, whose linearisation has the scaled stiffness
eigenvalues that :class:`sagedu.analyses.Stability` reports. The integrator is the
linearly implicit (Rosenbrock) Euler method ``(I + h S K S) dz = -h S E_s`` (stable on the
stiff directions: the taut cables make ``K``'s eigenvalues span six decades), its step
controlled by step doubling (the two half steps kept, their difference to the full step the
error estimate, at most ``tol`` per step), a largest move per step, and ``h`` times the
largest negative eigenvalue below one half (so that ``I + h S K S`` stays regular where the
energy curves down). It stops when the static residual is small; Newton on the full FK
system then polishes the end point, which is certified (Kantorovich) and its stability proved:
the **landing** solution is proved. The path is float64 (**numerical**); the energy along it
is the line integral of its gradient ``E_s`` along the path (the trapezoidal rule over the
accepted steps, relative to the start: a merit that decreases along a descent), numerical too.
That the platform goes to that solution is a claim about the float flow: **numerical**.

Which of the complete search's stable solutions at those lengths the landing is, is decided by
certificates (:func:`sagedu.analyses.identify`: the same root proved, or kept apart).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import mpmath
import numpy as np

from sagedu.analyses._branch_stability import point_stability
from sagedu.analyses._descent import DescentPath, GradientFlow, join_paths, steepest_descent
from sagedu.analyses._rotations import rotation_step
from sagedu.analyses._solutions import Solution, identify
from sagedu.analyses._stability import Stability, stability_at
from sagedu.analyses._twist import twist_jacobian
from sagedu.errors import ConvergenceError, InvalidInputError, SageduError
from sagedu.evidence import NUMERICAL, PROVED, Evidence, weakest
from sagedu.model._kinematics import pose_to_twist_matrix
from sagedu.model._stiffness import rotation_length, scaled_stiffness, stiffness_from_jacobian
from sagedu.solvers._certify import certify
from sagedu.solvers._newton import newton
from sagedu.systems._constructors import fk_system
from sagedu.systems._system import System

__all__ = ["PointStability", "FoldSides", "BranchStability", "stability_events", "branch_point",
           "Jump", "release_from_fold", "past_fold_lengths", "RELEASE_DELTA"]

#: How far past the fold the lengths of :func:`release_from_fold` go by default, m.
RELEASE_DELTA = 1e-3
_POSE = ("x_g", "y_g", "z_g", "roll", "pitch", "yaw")


# ------------------------------------------------------------------ the index at a point


@dataclass(frozen=True)
class PointStability:
    """The stability of the equilibrium at one point of a branch.

    Attributes
    ----------
    value : float
        The branch parameter there (``L0_1``, m).
    stability : Stability
        Its verdict (``evidence`` ``"proved"`` when the point was certified and the arb
        ``L D L^T`` decided every pivot).
    certified : bool
        The polished point was certified (a true FK solution lies in its box).
    pose : ndarray (6,)
        The platform's pose there (float64).
    """

    value: float
    stability: Stability
    certified: bool
    pose: np.ndarray = field(repr=False)

    @property
    def index(self) -> int | None:
        """The number of negative stiffness eigenvalues (None: undecided)."""
        return self.stability.index

    @property
    def evidence(self) -> Evidence:
        """The verdict's (:attr:`sagedu.analyses.Stability.evidence`)."""
        return self.stability.evidence

    def to_dict(self) -> dict:
        """JSON-ready: ``value``, ``certified``, ``pose``, ``stability`` (its ``to_dict``),
        ``evidence`` (the verdict's).

        Examples
        --------
        >>> s = Stability(True, 0, [1.0], None, "numerical", 1.0)
        >>> PointStability(2.5, s, False, np.zeros(6)).to_dict()["stability"]["index"]
        0
        """
        return {"value": self.value, "certified": self.certified,
                "pose": np.asarray(self.pose, dtype=float).tolist(),
                "stability": self.stability.to_dict(), "evidence": self.evidence}


def branch_point(system: System, u: Any, value: float = math.nan) -> PointStability:
    """The stability at a point of a branch, proved where possible: the verdict of
    :func:`sagedu.analyses.point_stability` (the point polished by Newton and certified, in
    float64 or at :data:`sagedu.analyses.POLISH_DPS` digits when the float64 box is too wide
    for the proof) with the branch parameter and the pose there.

    Parameters
    ----------
    system : System
        The FK system at the point's lengths.
    u : array
        Its unknowns (float64).
    value : float, optional
        The branch parameter there (recorded, not used).

    Returns
    -------
    PointStability
        ``numerical`` when Newton or the certificate failed, or the pivots stayed undecided.

    Examples
    --------
    >>> from sagedu.paper import symmetric_fk
    >>> robot, fk, u = symmetric_fk()
    >>> p = branch_point(fk, u)
    >>> p.stability.label(), p.evidence, p.certified
    ('stable', 'proved', True)
    """
    st = point_stability(system, u)
    pose = np.asarray(np.asarray(u, dtype=float)[:6])
    return PointStability(value, st, st.evidence == PROVED, pose)


# ------------------------------------------------------------------ folds as stability events


@dataclass(frozen=True)
class FoldSides:
    """One turn of a branch: the index on both sides, and which side is stable.

    Attributes
    ----------
    branch : int
        The starting solution's branch (0-based, into ``BranchEnds.ends``).
    order : int
        0 for the branch's first fold, 1, 2 ... along the partner chain.
    value : str
        The fold's parameter: its certified digits when located, else the float turn's.
    fold_evidence : str
        The location's (:attr:`sagedu.analyses.Fold.evidence`; ``"numerical"`` for a turn that
        was not located).
    before, after : PointStability
        The last regular point before the turn and the first after it.
    null_alignment : float or None
        ``|cos|`` between the fold's null vector (pose part, as a scaled twist) and the
        eigenvector of the scaled ``K`` at the fold whose eigenvalue is smallest in size: 1
        when ``K``'s singular direction is ``J_FK``'s (None for a turn not located).
    smallest_at_fold : float or None
        That eigenvalue, N/m (float64 at the fold's centre: near 0).
    """

    branch: int
    order: int
    value: str
    fold_evidence: Evidence
    before: PointStability
    after: PointStability
    null_alignment: float | None = None
    smallest_at_fold: float | None = None

    @property
    def change(self) -> int | None:
        """``after.index - before.index`` (None when either is undecided)."""
        if self.before.index is None or self.after.index is None:
            return None
        return self.after.index - self.before.index

    @property
    def changes_by_one(self) -> bool:
        """The index changes by exactly one across the fold (a saddle-node)."""
        return self.change in (1, -1)

    @property
    def stable_side(self) -> str | None:
        """``"before"`` or ``"after"``: the side whose equilibrium is stable; None when
        neither is (or undecided)."""
        if self.before.stability.stable:
            return "before"
        if self.after.stability.stable:
            return "after"
        return None

    @property
    def evidence(self) -> Evidence:
        """The weakest of both sides' verdicts: what backs the index change. (That both
        points lie on the branches meeting at this fold is the float continuation's.)"""
        return weakest(self.before.evidence, self.after.evidence)

    def describe(self) -> str:
        """One line: the fold, the indices on both sides, the stable side."""
        side = {"before": "stable before the turn", "after": "stable after the turn",
                None: "no stable side"}[self.stable_side]
        return (f"branch {self.branch + 1}, fold {self.order + 1} at {self.value[:12]}: index "
                f"{self.before.index} -> {self.after.index} ({side}; {self.evidence})")

    def to_dict(self) -> dict:
        """JSON-ready: every attribute, ``change``, ``changes_by_one``, ``stable_side``,
        ``evidence``."""
        return {"branch": self.branch, "order": self.order, "value": self.value,
                "fold_evidence": self.fold_evidence, "before": self.before.to_dict(),
                "after": self.after.to_dict(), "change": self.change,
                "changes_by_one": self.changes_by_one, "stable_side": self.stable_side,
                "null_alignment": self.null_alignment,
                "smallest_at_fold": self.smallest_at_fold, "evidence": self.evidence}


@dataclass(frozen=True)
class BranchStability:
    """The index along one branch of a study: at its start, at its end, at each fold.

    Attributes
    ----------
    branch : int
        0-based, into ``BranchEnds.ends``.
    start : Stability
        At the starting FK solution (certified: proved when decided).
    end : PointStability
        At the last regular point before the first fold (for a branch that does not fold,
        its last point).
    end_kind : str
        The branch end's code (``"fold"``, ``"range"`` ...).
    folds : list of FoldSides
        Every turn of the followed branch, in order.
    """

    branch: int
    start: Stability
    end: PointStability
    end_kind: str
    folds: list = field(default_factory=list)

    @property
    def stable_to_fold(self) -> bool:
        """Stable at its start and at its end before a fold: a branch a robot can ride down
        to the fold (and then jumps)."""
        return bool(self.start.stable and self.end.stability.stable and self.end_kind == "fold")

    @property
    def evidence(self) -> Evidence:
        """The weakest of the start's and the end's verdicts."""
        return weakest(self.start.evidence, self.end.evidence)

    def to_dict(self) -> dict:
        """JSON-ready: ``branch``, ``start`` and ``end`` (stability dicts), ``end_kind``,
        ``folds``, ``stable_to_fold``, ``evidence``."""
        return {"branch": self.branch, "start": self.start.to_dict(), "end": self.end.to_dict(),
                "end_kind": self.end_kind, "folds": [f.to_dict() for f in self.folds],
                "stable_to_fold": self.stable_to_fold, "evidence": self.evidence}


def _fold_twist(fold: Any) -> tuple[np.ndarray, np.ndarray]:
    """The fold's pose (float64) and the pose part of its null vector as a twist."""
    aug = fold.aug
    kp = aug.index(fold.parameter)
    ucols = [k for k in range(aug.n_unknowns) if k != kp]
    v = np.zeros(aug.n_unknowns)
    v[ucols] = np.vectorize(float, otypes=[float])(fold.v)
    q = np.asarray(fold.state["pose"], dtype=float)
    dq = np.array([v[aug.index(c)] for c in _POSE])
    W = np.asarray(pose_to_twist_matrix(q), dtype=float) @ dq
    return q, W


def _null_alignment(system: System, fold: Any) -> tuple[float | None, float | None]:
    """``|cos|`` between the fold's null twist and the scaled ``K``'s eigenvector of the
    eigenvalue smallest in size, and that eigenvalue (float64 at the fold's centre)."""
    try:
        q, W = _fold_twist(fold)
        st = fold.state
        u = system.pack(q=q, Fx=np.asarray(st["Fx"], dtype=float),
                        Fz=np.asarray(st["Fz"], dtype=float),
                        alpha=np.asarray(st["alpha"], dtype=float))
        sysf = system.with_values(**{fold.parameter: float(fold.value)})
        length = rotation_length(system.robot)
        K = scaled_stiffness(stiffness_from_jacobian(twist_jacobian(sysf, u), system.robot.n),
                             length)
        ev, vec = np.linalg.eigh((K + K.T) / 2)
    except (SageduError, np.linalg.LinAlgError):
        return None, None
    k = int(np.argmin(np.abs(ev)))
    z = W * np.array([1, 1, 1, length, length, length])  # the scaled twist
    cos = abs(float(vec[:, k] @ z)) / float(np.linalg.norm(z))
    return cos, float(ev[k])


def stability_events(study: Any) -> list[BranchStability]:
    """The index of every branch of a study at its start, its end and both sides of each fold.

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds
        :func:`sagedu.analyses.follow_to_ends`' result (e.g. :func:`sagedu.paper.
        cogiro_fk_study`).

    Returns
    -------
    list of BranchStability
        One per followed branch, in the order of ``study.ends``.

    Examples
    --------
    >>> from sagedu.paper import cogiro_fk_study
    >>> b = stability_events(cogiro_fk_study(short=True))[0]  # doctest: +SKIP
    >>> b.start.label(), b.folds[0].change, b.folds[0].stable_side  # doctest: +SKIP
    ('stable', 1, 'before')
    """
    out = []
    for e in study.ends:
        b = e.branch
        start = stability_at(e.start.system, e.start.u, e.start.certificate)
        located = [e.fold, *e.chain] if e.fold is not None else []
        sides = []
        for j, ev in enumerate(b.folds):
            k = ev.index
            before = branch_point(b.system_at(k - 1), b.points[k - 1].u,
                                     float(b.parameters[k - 1]))
            after = branch_point(b.system_at(k), b.points[k].u, float(b.parameters[k]))
            fold = located[j] if j < len(located) else None
            cos, small = _null_alignment(b.system, fold) if fold is not None else (None, None)
            sides.append(FoldSides(e.index, j, fold.value_string if fold is not None
                                   else f"{float(ev.parameter):.10g}",
                                   fold.evidence if fold is not None else NUMERICAL,
                                   before, after, cos, small))
        if sides:
            end = sides[0].before
        else:
            last = len(b.points) - 1
            end = branch_point(b.system_at(last), b.points[last].u,
                                  float(b.parameters[last]))
        out.append(BranchStability(e.index, start, end, e.end, sides))
    return out


# ------------------------------------------------------------------ the jump at a fold


@dataclass
class Jump:
    """Where the platform goes when its stable branch ends at a fold (module docstring).

    Attributes
    ----------
    branch : int
        The branch that ends at the fold (0-based, into ``BranchEnds.ends``).
    fold_value : str
        The fold's certified ``L0_1``.
    parameter : str
    delta : float
        How far past the fold the lengths are, m.
    L0 : list of str
        The lengths past the fold (decimal strings, as certified).
    displacement : ndarray (6,)
        The start's twist from the fold's pose (along the fold's null vector, descending).
    path : DescentPath
        The steepest descent (numerical).
    landing : Solution
        The end of the path, polished by Newton and certified (proved).
    landing_stability : Stability
        Its verdict (proved when decided).
    solutions : list of Solution or None
        The complete search's solutions at those lengths (when given).
    stabilities : list of Stability
        Their verdicts, in the same order.
    lands_on : int or None
        Which of ``solutions`` the landing is (0-based), or None (not given, or a solution
        the search did not find).
    identity_evidence : str or None
        ``"proved"``: the landing's certificate proves it the same root
        (:func:`sagedu.analyses.identify`); ``"numerical"``: not proved distinct, not proved
        the same.
    releases : int
        Displacements needed (more than one when the flow stopped at a saddle: it was pushed
        on along its unstable direction).
    fold : int
        Which located fold of the branch (0: its first).
    """

    branch: int
    fold_value: str
    parameter: str
    delta: float
    L0: list
    displacement: np.ndarray
    path: DescentPath
    landing: Solution
    landing_stability: Stability
    solutions: list | None = None
    stabilities: list = field(default_factory=list)
    lands_on: int | None = None
    identity_evidence: Evidence | None = None
    releases: int = 1
    fold: int = 0

    @property
    def stable_solutions(self) -> list[int]:
        """Indices (into :attr:`solutions`) of the stable ones."""
        return [k for k, s in enumerate(self.stabilities) if s.stable]

    @property
    def landing_evidence(self) -> Evidence:
        """The landing solution and its stability: proved when certified and decided."""
        return weakest(self.landing.evidence, self.landing_stability.evidence)

    @property
    def evidence(self) -> Evidence:
        """Of the claim "the platform goes to this solution": ``"numerical"`` (the path is a
        float flow), whatever the landing's proof."""
        return weakest(NUMERICAL, self.landing_evidence)

    def describe(self) -> str:
        """A few lines: the fold, the lengths, the landing, what backs each."""
        q = np.asarray(self.landing.state["pose"], dtype=float)
        where = ("a solution the search did not find" if self.lands_on is None and self.solutions
                 else f"solution {self.lands_on + 1} of the search" if self.lands_on is not None
                 else "(no search given)")
        lines = [
            (f"branch {self.branch + 1} ends at the fold" if self.fold == 0 else
             f"fold {self.fold + 1} of branch {self.branch + 1}'s partner chain is")
            + f" {self.parameter} = {self.fold_value[:12]}; released at {self.parameter} = "
            f"{self.L0[0]} ({self.delta:g} m past it)",
            f"steepest descent: {self.path.steps} steps, centre of mass moved "
            f"{self.path.length:.3f} m, energy {self.path.energy[-1]:.4g} J "
            f"({self.path.reason}; {self.path.evidence})",
            f"lands at C = ({q[0]:.4f}, {q[1]:.4f}, {q[2]:.4f}) m, angles "
            f"({q[3]:.4f}, {q[4]:.4f}, {q[5]:.4f}) rad: {where}"
            + (f" ({self.identity_evidence})" if self.identity_evidence else ""),
            f"the landing: {self.landing_stability.describe()}",
            (f"the search's stable solutions there: {[k + 1 for k in self.stable_solutions]} "
             f"of {len(self.solutions)}" if self.solutions is not None else ""),
            f"that the platform goes there: {self.evidence} (a float flow)"]
        return "\n".join(line for line in lines if line)

    def to_dict(self, max_points: int | None = None) -> dict:
        """JSON-ready: the fold, the lengths, ``path`` (:meth:`DescentPath.to_dict`, at most
        ``max_points`` poses when given),
        ``landing`` (the solution's ``to_dict`` with its ``stability``), ``lands_on``,
        ``identity_evidence``, ``stable_solutions``, ``stabilities`` and the evidence of each
        part (``landing_evidence``, ``path_evidence``, ``evidence``)."""
        land = self.landing.to_dict()
        land["stability"] = self.landing_stability.to_dict()
        return {"branch": self.branch, "fold": self.fold, "parameter": self.parameter,
                "fold_value": self.fold_value, "delta": self.delta, "L0": list(self.L0),
                "displacement": self.displacement.tolist(), "releases": self.releases,
                "path": self.path.to_dict(max_points), "landing": land,
                "lands_on": self.lands_on, "identity_evidence": self.identity_evidence,
                "solutions": None if self.solutions is None else len(self.solutions),
                "stable_solutions": self.stable_solutions,
                "stabilities": [s.to_dict() for s in self.stabilities],
                "landing_evidence": self.landing_evidence, "path_evidence": NUMERICAL,
                "evidence": self.evidence}


def _located(study: Any, branch: int, fold: int) -> tuple[Any, int]:
    """Branch ``branch``'s located fold number ``fold`` (0: its first, then its partner
    chain's) and the index of the branch point just after that turn."""
    e = study.ends[branch]
    located = [e.fold, *e.chain] if e.fold is not None else []
    if not 0 <= fold < min(len(located), len(e.branch.folds)):
        raise InvalidInputError(f"branch {branch + 1} has no located fold {fold + 1}")
    return located[fold], e.branch.folds[fold].index


def past_fold_lengths(study: Any, branch: int, delta: float = RELEASE_DELTA,
                      fold: int = 0) -> list[str]:
    """The study's lengths with its parameter moved ``delta`` past a fold of branch
    ``branch``.

    Past: on the side the branch does not come from (``L0_1* - delta`` for a branch that
    came down to its fold). Decimal strings (the fold's value rounded to 10 decimals, then
    moved), so that the FK system and its certificates are about lengths as written.

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds
    branch : int
        Index into ``study.ends``.
    delta : float
        m, > 0.
    fold : int
        Which located fold of the branch: 0 its first, 1, 2 ... its partner chain's (both
        branches meeting at a turn lie on the same side of it, so past it is the other side).

    Returns
    -------
    list of str

    Raises
    ------
    InvalidInputError
        The branch does not end at a located fold, the parameter is not a length, or
        ``delta <= 0``.

    Examples
    --------
    >>> from sagedu.paper import cogiro_fk_study
    >>> past_fold_lengths(cogiro_fk_study(short=True), 0)[0]  # doctest: +SKIP
    '3.6937907683'
    """
    if not study.parameter.startswith("L0_") or not delta > 0:
        raise InvalidInputError("the release moves a length L0_i by delta > 0")
    f, k = _located(study, branch, fold)
    b = study.ends[branch].branch
    side = 1.0 if float(b.parameters[k - 1]) > float(f.value) else -1.0
    i = int(study.parameter.split("_")[1]) - 1
    # the shortest decimal of each float64 length: the length as written when it was
    # written with at most 15 significant digits (COGIRO_L0's 8 decimals)
    L0 = [repr(float(x)) for x in np.asarray(study.L0, dtype=float)]
    with mpmath.workdps(30):
        L0[i] = mpmath.nstr(mpmath.mpf(f"{float(f.value):.10f}") - side * mpmath.mpf(delta),
                            15, strip_zeros=True)
    return L0


def release_from_fold(study: Any, branch: int | None = None, *, delta: float = RELEASE_DELTA,
                      fold: int = 0, solutions: Any = None, displacement: float = 1e-3,
                      **descent: Any) -> Jump:
    """Release the platform just past a fold and follow the steepest descent to where it
    rests (module docstring).

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds
        The study whose branch ends at the fold.
    branch : int, optional
        Which branch (0-based); default the first branch that is stable at its start and
        ends at a located fold.
    delta : float
        How far past the fold the lengths go, m (:func:`past_fold_lengths`).
    fold : int
        Which located fold of the branch (0: the first; 1, 2 ...: its partner chain's, for
        a stable stretch between two turns, :attr:`FoldSides.stable_side`).
    solutions : sequence of Solution, optional
        The complete search at those lengths (:func:`sagedu.fk_search` at
        :func:`past_fold_lengths`, with the study's ``above_anchors``): the landing is
        identified among them, and their stability computed.
    displacement : float
        The start's distance from the fold's pose along its null vector (scaled twist, m).
    **descent
        Passed on to :func:`steepest_descent` (``tol``, ``max_move`` ...).

    Returns
    -------
    Jump

    Raises
    ------
    InvalidInputError
        No such branch, or it does not end at a located fold.
    ConvergenceError
        The descent did not converge, or its end could not be polished and certified.

    Examples
    --------
    >>> from sagedu.paper import cogiro_fk_study
    >>> jump = release_from_fold(cogiro_fk_study(short=True))  # doctest: +SKIP
    >>> jump.landing_stability.label(), jump.landing_evidence  # doctest: +SKIP
    ('stable', 'proved')
    """
    if branch is None:
        cand = [e.index for e in study.ends if e.fold is not None and
                stability_at(e.start.system, e.start.u, e.start.certificate).stable]
        if not cand:
            raise InvalidInputError("no branch of the study is stable at its start and ends "
                                    "at a located fold")
        branch = cand[0]
    k = next((j for j, e in enumerate(study.ends) if e.index == branch), None)
    if k is None:
        raise InvalidInputError(f"the study has no branch {branch + 1}")
    the_fold, _ = _located(study, k, fold)
    L0 = past_fold_lengths(study, k, delta, fold)
    robot = study.robot
    system = solutions[0].system if solutions else fk_system(robot, L0)
    q_f, W_null = _fold_twist(the_fold)
    flow = GradientFlow(system)
    _, Es0, _ = flow.at(q_f)
    scale = float(np.max(np.abs(W_null / flow.S)))
    W_null = W_null / scale
    sign = -1.0 if float(Es0 @ W_null) > 0 else 1.0
    W0 = sign * displacement * W_null
    q0 = rotation_step(q_f, W0)
    paths = []
    releases = 0
    while True:
        releases += 1
        path = steepest_descent(system, q0, **descent)
        paths.append(path)
        if not path.converged:
            raise ConvergenceError(f"the steepest descent from the fold did not converge: "
                                   f"{path.reason}")
        res = newton(system, path.u)
        if not res.converged:
            raise ConvergenceError("the end of the descent could not be polished by Newton")
        u = system.canonical(res.u)
        cert = certify(system, u)
        if not cert.certified:
            raise ConvergenceError("the end of the descent could not be certified")
        landing = Solution(u, system, cert)
        st = stability_at(system, u, cert)
        if st.stable is not False or releases >= 3:
            break
        # a saddle (measure zero for the flow, but a float flow may end on one): push on
        # along its unstable direction
        _, _, Ks = flow.at(np.asarray(u[:6], dtype=float))
        lam, vec = np.linalg.eigh((Ks + Ks.T) / 2)
        q0 = rotation_step(np.asarray(u[:6], dtype=float), displacement * flow.S * vec[:, 0])
    path = join_paths(paths)
    jump = Jump(branch, the_fold.value_string, study.parameter, delta, L0, W0, path, landing,
                st, releases=releases, fold=fold)
    if solutions is not None:
        sols = list(solutions)
        jump.solutions = sols
        jump.stabilities = [stability_at(s.system, s.u, s.certificate) for s in sols]
        j, how = identify(cert, sols)
        for factor in (1e2, 1e4, 1e6):
            if how != NUMERICAL:
                break
            # two float64 polishes of one root differ by some 1e-15: more than the default
            # uniqueness ball (twice the existence radius) may hold; a wider one proves it
            wide = certify(system, u, domain_factor=factor)
            if wide.certified:
                j, how = identify(wide, sols)
        jump.lands_on, jump.identity_evidence = (j, how) if j >= 0 else (None, None)
    return jump
