"""Every solution's branch followed to its end: folds certified, pairs, partner branches.

The experiment of the paper's section IV.A, generic in the robot, the lengths and the
parameter: from each FK solution at lengths ``L0``, one length (``L0_1``) moves, the others
fixed, and the branch is followed until it ends. A branch ends

* at a **fold** (``end = "fold"``): the length turns back, two FK branches meet, ``J_FK`` is
  singular. The fold is located by the Moore-Spence system and the paper's determinant system
  (``L0_1`` unknown, ``|J_FK| = 0``, Jacobi's formula), certified in ball arithmetic
  (:func:`sagedu.analyses.locate_fold`) and classified (full FK, parallel robot, combined,
  Irvine), its ranks proved on the certified enclosure where that proof succeeds
  (:attr:`sagedu.analyses.Classification.evidence` says what holds);
* when the length leaves the range (``"range"``: the paper's ``L0^1 < 0.1``);
* at the edge of the model (``"model_edge"``: an attachment reaches its anchor's height, which
  the suspended model excludes), at ``Fx -> 0`` (``"Fx_zero"``), or where no step is accepted
  down to the smallest (``"stalled"``, with the reason of
  :func:`sagedu.continuation.follow_arclength`); ``"max_steps"`` if the step budget ran out.

At each end, :func:`end_diagnostics` gives the paper's Table III and IV quantities: ``|J_FK|``,
``|J|`` (for ``n > 6`` cables the 6 x n wrench matrix has no determinant: ``sqrt(det(J J^T))``
and every 6 x 6 minor), the condition number of ``J_IK`` and the largest ``Fx``.

**Pairs and partners.** Two starting branches whose certified folds are proved to be one
point (:func:`same_fold`: both certified enclosures hold the same root of the Moore-Spence
system) are a *pair*: the paper's full FK singularities. That the two float branches lead to
those folds is what the continuation found (numerical). For the others the paper
perturbs all ``L0`` by less than 0.01 mm and follows a homotopy back
(:func:`perturbation_partner`). Here the pseudo-arclength continuation also goes *through* the
fold: past the turning point it is on the partner branch, followed until the length comes back
to its starting value (a solution at the original lengths, matched with the known ones by
certificates, :func:`sagedu.analyses.merge_root`: known, or new) or turns again (the chain of
folds is recorded, each fold located and certified).

Public API (other modules build on it):

* :func:`follow_to_ends` ``(solutions, param="L0_1", direction=-1, bounds=None, *, dps=40,
  max_folds=4, perturb=True, seed=0, robot=None, h=0.02, h_max=0.2, max_steps=4000, only=None,
  progress=None, certified=True, max_tubes=20000) -> BranchEnds``; ``BranchEnd.followed``: the
  branch in proved tubes (:mod:`sagedu.analyses._branch_tubes`), each piece with its evidence.
* :class:`BranchEnds`: ``robot``, ``parameter``, ``L0``, ``solutions`` (the starting ones
  first, then those found through partners), ``n_start``, ``ends`` (one :class:`BranchEnd`
  per starting solution), ``counts()`` (``fk_solutions``, ``stops_below_range``, ``pairs``,
  ``folds``, ``non_parallel``, ``partners_found``, ``combined``, ``found_by_partners``...),
  ``to_dict()`` (the CLI's JSON), ``seconds``, ``interrupted``.
* :class:`BranchEnd`: ``index``, ``start`` (Solution), ``branch`` (Branch), ``end``,
  ``reason``, ``fold`` (Fold or None), ``diagnostics`` (:class:`EndDiagnostics`), ``chain``
  (folds after the first), ``returns_to`` (index into ``BranchEnds.solutions`` or None),
  ``returned_new``, ``pair``, ``perturbation`` (:class:`PerturbationPartner` or None),
  ``end_state``; ``value``, ``digits``, ``certified``, ``type``; ``to_dict()``.
* :class:`EndDiagnostics` and :func:`end_diagnostics` ``(robot, state, dps=None)``.
* :func:`same_fold` ``(a, b) -> bool`` and :func:`perturbation_partner`.

**Evidence** (:mod:`sagedu.evidence`). A fold located by the Moore-Spence system and
certified (Kantorovich on the augmented system) is ``"proved"``; a branch end that is only the
float continuation's (a turn of the parameter seen as a sign change, a fold not located, the
range, the model's edge, a stall) is ``"numerical"``; a pair is ``"proved"`` (its two folds
are one point), its ``followed`` says what backs that both branches lead there (their tubes up
to the fold); a partner chain is as its branch's ``followed``; the perturbation check rests on
homotopies: ``"numerical"``. Each end, fold, pair and partner entry of the JSON has its label.
Ctrl-C raises :class:`sagedu.errors.Interrupted` (``partial``: the BranchEnds so far).
"""

from __future__ import annotations

import contextlib
import itertools
import math
import time
from collections.abc import Callable, Collection, Iterable
from dataclasses import dataclass, field, replace
from typing import Any

import mpmath
import numpy as np

from sagedu.analyses._branch_stability import branch_end_stability
from sagedu.analyses._branch_tubes import FollowedBranch, followed_summary, prove_branch
from sagedu.analyses._folds import Fold, locate_fold
from sagedu.continuation._arclength import follow_arclength
from sagedu.continuation._continuation import Branch, crossings
from sagedu.errors import ConvergenceError, Interrupted, InvalidInputError, SageduError
from sagedu.evidence import NUMERICAL, PROVED, Evidence, weakest
from sagedu.model._kinematics import jacobian, wrench_matrix
from sagedu.model._layout import FK_LAYOUT, IK_LAYOUT
from sagedu.model._robot import Robot
from sagedu.numbers._backend import MPMATH, get_backend
from sagedu.solvers._certify import arb_precision, certify
from sagedu.solvers._newton import newton
from sagedu.systems._constructors import fk_system
from sagedu.systems._system import System

__all__ = ["EndDiagnostics", "end_diagnostics", "PerturbationPartner", "perturbation_partner",
           "same_fold", "BranchEnd", "BranchEnds", "follow_to_ends"]


# ------------------------------------------------------------------ diagnostics at an end


@dataclass(frozen=True)
class EndDiagnostics:
    """The paper's Table III and IV quantities at one state (:func:`end_diagnostics`).

    Attributes
    ----------
    det_J_FK : float
        ``det J_FK`` (eq. 7, columns: the platform's twist, then ``Fx``, ``Fz``, ``alpha``), SI
        units, as the paper's Table IV gives it (evaluated at the working precision).
    det_J_FK_scaled : float
        The determinant of ``J_FK`` scaled by the natural sizes of its equations and unknowns,
        over Hadamard's bound (the product of its column norms): in [-1, 1], 0 at a
        singularity, independent of units.
    det_J : float
        ``det J`` (eq. 5) for 6 cables; for ``n > 6``, ``sqrt(det(J J^T))`` (the product of
        J's singular values: 0 exactly when J loses rank).
    minors : ndarray
        ``|det|`` of every 6 x 6 minor of J (6 of the n cables, in lexicographic order of the
        cable sets; one value for 6 cables).
    cond_J_IK : float
        ``sigma_max / sigma_min`` of ``J_IK`` (rows E_I and E_s, columns L0, Fx, Fz; 2n + 6 by
        3n), in SI units as the paper's Table III.
    cond_J_IK_scaled : float
        The same for ``J_IK`` scaled by natural sizes.
    max_Fx, min_Fx : float
        Largest and smallest ``Fx``, N.
    """

    det_J_FK: float
    det_J_FK_scaled: float
    det_J: float
    minors: np.ndarray
    cond_J_IK: float
    cond_J_IK_scaled: float
    max_Fx: float
    min_Fx: float

    def to_dict(self) -> dict:
        """JSON-ready: every attribute, the minors as ``{"count", "min", "max"}``.

        Examples
        --------
        >>> d = EndDiagnostics(1e-90, 1e-40, 0.1, np.array([0.2, 0.05]), 1e5, 1e3, 7e4, 2.0)
        >>> d.to_dict()["J_minors"]
        {'count': 2, 'min': 0.05, 'max': 0.2}
        """
        m = np.asarray(self.minors, dtype=float)
        return {"det_J_FK": self.det_J_FK, "det_J_FK_scaled": self.det_J_FK_scaled,
                "det_J": self.det_J,
                "J_minors": {"count": int(m.size), "min": float(m.min()) if m.size else None,
                             "max": float(m.max()) if m.size else None},
                "cond_J_IK": self.cond_J_IK, "cond_J_IK_scaled": self.cond_J_IK_scaled,
                "max_Fx": self.max_Fx, "min_Fx": self.min_Fx}


def _det_over_hadamard(M) -> float:
    """``det M / prod(column norms)`` (float64; mpmath entries through mpmath)."""
    if np.asarray(M).dtype == object:
        A = mpmath.matrix(np.asarray(M).tolist())
        norms = [mpmath.sqrt(sum(A[i, j] ** 2 for i in range(A.rows))) for j in range(A.cols)]
        return float(mpmath.det(A) / mpmath.fprod(norms))
    M = np.asarray(M, dtype=float)
    return float(np.linalg.det(M / np.linalg.norm(M, axis=0)))


def _cond(M) -> float:
    """``sigma_max / sigma_min`` (float64 SVD of the float64 matrix)."""
    sv = np.linalg.svd(np.vectorize(float, otypes=[float])(np.asarray(M)), compute_uv=False)
    return float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf


def end_diagnostics(robot: Robot, state: dict, dps: int | None = None) -> EndDiagnostics:
    """``|J_FK|``, ``|J|`` (and J's 6 x 6 minors), ``cond J_IK`` and the largest ``Fx`` at a
    state (paper section IV.A, Tables III and IV).

    Parameters
    ----------
    robot : Robot
    state : dict
        ``pose`` (6 coordinates), ``L0``, ``Fx``, ``Fz`` and ``alpha`` (float64 or mpmath
        numbers, as :meth:`sagedu.systems.System.state` or :attr:`sagedu.Fold.state`).
    dps : int, optional
        Evaluate the determinants in mpmath at ``dps`` digits (at a located fold, where
        ``|J_FK|`` is far below float64's rounding of a 30 x 30 determinant).

    Returns
    -------
    EndDiagnostics

    Examples
    --------
    At the FK solution of the symmetric robot at its equal-tension lengths (section III.A.1)
    J is rank-deficient (a parallel-robot singularity), and ``J_FK`` with it:

    >>> from sagedu import robots
    >>> from sagedu.model import cable_angles
    >>> from sagedu.paper import symmetric_solution
    >>> robot = robots.symmetric_six()
    >>> pose, L0, Fx, Fz = symmetric_solution(robot)
    >>> st = {"pose": pose.coordinates, "L0": L0, "Fx": Fx, "Fz": Fz,
    ...       "alpha": cable_angles(robot, pose.coordinates)}
    >>> d = end_diagnostics(robot, st)
    >>> bool(abs(d.det_J) < 1e-12), d.minors.shape, bool(d.max_Fx == Fx.max())
    (True, (1,), True)
    """
    with mpmath.workdps(dps) if dps else contextlib.nullcontext():
        bk = MPMATH if dps else None
        conv = (lambda v: MPMATH.asarray(v)) if dps else (lambda v: np.asarray(v, dtype=float))
        q, L0, Fx, Fz, al = (conv(state[k]) for k in ("pose", "L0", "Fx", "Fz", "alpha"))
        n = robot.n
        W = wrench_matrix(robot, q, Fx, Fz)
        Wf = np.vectorize(float, otypes=[float])(W)
        if n == 6:
            dJ = float(mpmath.det(mpmath.matrix(W.tolist()))) if dps else float(
                np.linalg.det(Wf))
            minors = np.array([abs(dJ)])
        else:
            G = W @ W.T
            dJ = float(mpmath.sqrt(max(mpmath.det(mpmath.matrix(G.tolist())), 0))) if dps \
                else float(np.sqrt(max(np.linalg.det(Wf @ Wf.T), 0.0)))
            minors = np.array([abs(float(np.linalg.det(Wf[:, list(c)])))
                               for c in itertools.combinations(range(n), 6)])
        JFK = jacobian(robot, FK_LAYOUT, q, L0, Fx, Fz, al, bk, wrt="twist")
        JIK = jacobian(robot, IK_LAYOUT, q, L0, Fx, Fz, al, bk)
        f = np.vectorize(float, otypes=[float])
        cols = (f(L0), f(Fx), f(Fz))
        fk_rows = FK_LAYOUT.equation_scale(robot.weight, n)
        fk_cols = FK_LAYOUT.unknown_scale(*cols)
        ik_rows = IK_LAYOUT.equation_scale(robot.weight, n)
        ik_cols = IK_LAYOUT.unknown_scale(*cols)
        if dps:
            det_fk = float(mpmath.det(mpmath.matrix(JFK.tolist())))
            r = np.array([mpmath.mpf(float(v)) for v in fk_rows], dtype=object)
            c = np.array([mpmath.mpf(float(v)) for v in fk_cols], dtype=object)
            scaled = _det_over_hadamard((JFK / r[:, None]) * c[None, :])
        else:
            det_fk = float(np.linalg.det(f(JFK)))
            scaled = _det_over_hadamard(f(JFK) / fk_rows[:, None] * fk_cols[None, :])
        JIKf = f(JIK)
        return EndDiagnostics(det_fk, scaled, dJ, minors, _cond(JIKf),
                              _cond(JIKf / ik_rows[:, None] * ik_cols[None, :]),
                              float(np.max(cols[1])), float(np.min(cols[1])))


# ------------------------------------------------------------------ folds: same or not


def _fixed_values(aug: System, param: str) -> list:
    """The fixed lengths and pose coordinates of ``aug`` other than ``param``, as the system
    evaluates them in ball arithmetic (exact as written when known, else the float64 ones)."""
    L0 = aug.L0 if aug.L0_exact is None else aug.L0_exact
    q = aug.q if aug.q_exact is None else aug.q_exact
    coords = ("x", "y", "z", "roll", "pitch", "yaw")
    return ([x for k, x in enumerate(np.asarray(L0).ravel()) if f"L0_{k + 1}" != param]
            + [x for k, x in enumerate(np.asarray(q).ravel()) if coords[k] != param])


def _box_inside(cert: Any, box: list) -> bool:
    """Whether every point of ``box`` (balls, one per unknown) provably lies in the
    uniqueness ball of ``cert`` (scaled max norm), in ball arithmetic."""
    ARB = get_backend("arb")
    ru = ARB.number(cert.uniqueness_radius)
    return all(bool(abs(x - ARB.number(c)) <= ru * ARB.number(float(s)))
               for x, c, s in zip(box, cert.center, cert.scale, strict=True))


def same_fold(a: Fold, b: Fold) -> bool:
    """Whether two certified folds are provably the same point (a *pair* of branches).

    What is proved when it returns True: the true folds that ``a``'s and ``b``'s certificates
    enclose are one point of the augmented system (same robot, parameter and fixed values,
    compared as the systems evaluate them). ``b``'s point, its angles shifted by whole turns
    next to ``a``'s and its null vector normalised for ``a``'s Moore-Spence system, is
    certified in that system (:func:`sagedu.solvers.certify`) over a ball wide enough to reach
    both folds' existence boxes; then, in ball arithmetic,

    * ``a``'s existence box lies in the uniqueness ball of that certificate
      (:meth:`sagedu.solvers.Certificate.same_root`): ``a``'s true fold is its root;
    * ``b``'s own existence box (in ``b``'s Moore-Spence system), mapped into ``a``'s system
      (the same turns added to the angles, ``v`` divided by ``l_a . v``, which is proved
      nonzero on the box), lies in the same uniqueness ball: ``b``'s true fold, a root of
      ``a``'s system after that map (the system is exactly 2 pi-periodic in the angles), is
      that root too.

    Parameters
    ----------
    a, b : Fold
        Folds of the same augmented system (same robot, parameter and fixed values).

    Returns
    -------
    bool
        False when either is not certified, or the sameness could not be proved (then they
        may still be the same: no claim).

    Examples
    --------
    >>> state = {"Fx": np.array([3.0]), "L0": np.array([10.0])}
    >>> f = Fold("L0_1", mpmath.mpf(5), "5", 1, math.inf, False, None, mpmath.nan, False,
    ...          state, None, np.zeros(0), np.zeros(0))
    >>> same_fold(f, f)
    False
    """
    if not (a.certified and b.certified) or a.parameter != b.parameter or a.system is None:
        return False
    ms = a.system
    ca, cb = a.certificate, b.certificate
    if ca is None or cb is None or b.system is None:
        return False
    if len(b.y) != len(a.y) or a.aug.names != b.aug.names or a.aug.robot is not b.aug.robot \
            and a.aug.robot != b.aug.robot:
        return False
    # the same fixed values (the freed parameter's stored value is only where it was freed),
    # compared exactly as the ball evaluations use them
    fa, fb = _fixed_values(a.aug, a.parameter), _fixed_values(b.aug, a.parameter)
    if len(fa) != len(fb) or not all(bool(x == y) for x, y in zip(fa, fb, strict=True)):
        return False
    # cheap refusal first: values apart by more than both radii
    if abs(float(a.value - b.value)) > 1e3 * (a.radius + b.radius) + 1e-12 * abs(float(a.value)):
        return False
    n = len(a.y)
    angles = [k for k, name in enumerate(a.aug.names) if name in ("roll", "pitch", "yaw")]
    with mpmath.workdps(max(a.dps, b.dps)):
        lv = sum((mpmath.mpf(float(c)) * x for c, x in zip(ms.l, b.v, strict=True)),
                 mpmath.mpf(0))
        if lv == 0:
            return False
        # the same pose may carry its angles 2 pi apart (follow_arclength keeps them in
        # (-pi, pi], but a fold at yaw ~ pi can be reached as pi - e and as -pi + e): the
        # system is 2 pi-periodic in them exactly, so shift b's angles next to a's first
        yb = np.array(b.y, dtype=object)

        def turns_to_a(x: Any, k: int) -> int:
            """Whole turns that bring angle k of a point next to ``a``'s."""
            return int(mpmath.nint((mpmath.mpf(a.y[k]) - mpmath.mpf(x)) / (2 * mpmath.pi)))

        for k in angles:
            yb[k] = mpmath.mpf(yb[k]) + turns_to_a(yb[k], k) * 2 * mpmath.pi
        # the turns of b's certified box (its centre is b's point as certified)
        turns = {k: turns_to_a(cb.center[k], k) for k in angles}
        w = ms.pack(yb, np.array([x / lv for x in b.v], dtype=object))
        try:
            c0 = certify(ms, w)
            if not c0.certified:
                return False
            # the uniqueness ball around b's point must hold both existence boxes: bound
            # gamma over a ball that large (the existence radius stays b's); b's box is
            # centred at w, its v part divided by l_a . v
            sc = np.asarray(c0.scale, dtype=float)
            reach_a = max(abs(float(w[k] - ca.center[k])) / sc[k] + ca.existence_radius *
                          float(ca.scale[k]) / sc[k] for k in range(len(sc)))
            reach_b = max(2 * cb.existence_radius * float(cb.scale[k]) / sc[k] *
                          (1.0 if k < n else 1.0 / abs(float(lv))) for k in range(len(sc)))
            reach = max(reach_a, reach_b)
            factor = max(2.0, 2.0 * reach / max(c0.eta, 1e-300))
            cert = certify(ms, w, domain_factor=factor) if factor > 2.0 else c0
        except SageduError:
            return False
    if not cert.same_root(ca):
        return False
    # b's own enclosure, mapped into a's system, must lie in the same uniqueness ball
    import flint

    ARB = get_backend("arb")
    bits = 2 * max(mpmath.mp.prec, 53, max(a.dps, b.dps) * 4) + 64
    with arb_precision(bits):
        r = ARB.number(cb.existence_radius)
        box = [ARB.number(x) + (r * ARB.number(float(s))) * flint.arb(0, 1)
               for x, s in zip(cb.center, cb.scale, strict=True)]
        for k in angles:
            box[k] = box[k] + turns[k] * 2 * flint.arb.pi()
        lv_box = sum((ARB.number(float(c)) * x for c, x in zip(ms.l, box[n:], strict=True)),
                     flint.arb(0))
        if lv_box.contains(0):
            return False
        mapped = box[:n] + [x / lv_box for x in box[n:]]
        return _box_inside(cert, mapped)


# ------------------------------------------------------------------ the paper's perturbation


@dataclass
class PerturbationPartner:
    """The paper's check that a second branch meets at a fold (section IV.A).

    All lengths at the fold are perturbed by less than ``size`` (paper: 0.01 mm); Newton from
    points next to the fold (along its null vector) gives the FK solutions there; each is
    followed by the homotopy ``L0 = L0n + eps (L0s - L0n)`` towards the fold's lengths until it
    stalls (``eps`` close to 1: the branches meet there).

    Attributes
    ----------
    L0n : ndarray
        The perturbed lengths used.
    roots : list of ndarray
        Distinct certified FK solutions at ``L0n`` next to the fold.
    eps_reached : list of float
        For each root, how far the homotopy got (1 = the fold's lengths reached).
    tries : int
        Perturbations tried.
    found : bool
        Two distinct certified roots next to the fold, each of whose homotopies stalls at
        ``eps`` >= 0.99 or reaches 1: numerical evidence (a float homotopy) that two
        branches meet at the fold.
    evidence : str
        ``"numerical"`` (see ``found``).
    """

    L0n: np.ndarray
    roots: list = field(default_factory=list)
    eps_reached: list = field(default_factory=list)
    tries: int = 0
    found: bool = False

    @property
    def evidence(self) -> Evidence:
        """``"numerical"``: the two roots next to the fold are certified, but that their
        branches meet at the fold rests on a float homotopy."""
        return NUMERICAL


def perturbation_partner(fold: Fold, *, size: float = 1e-5, seed: int = 0, tries: int = 6,
                         robot: Robot | None = None) -> PerturbationPartner:
    """The paper's perturbation method at a located fold (:class:`PerturbationPartner`).

    Parameters
    ----------
    fold : Fold
        A fold of an FK system in one length (:func:`sagedu.analyses.locate_fold`).
    size : float
        Largest perturbation of each length, m (paper: less than 0.01 mm).
    seed : int
        Seed of the perturbations.
    tries : int
        Perturbations tried until two roots are found (the lengths must fall on the side of
        the fold where the two solutions exist).
    robot : Robot, optional
        Default: the fold's.

    Returns
    -------
    PerturbationPartner

    Raises
    ------
    InvalidInputError
        The fold is not one of an FK system in a length.
    """
    aug = fold.aug
    if aug.kind != "FK" or not fold.parameter.startswith("L0_"):
        raise InvalidInputError("the perturbation method applies to a fold of an FK system in "
                                "a length L0_i")
    robot = aug.robot if robot is None else robot
    kp = aug.index(fold.parameter)
    i = int(fold.parameter.split("_")[1]) - 1
    f = np.vectorize(float, otypes=[float])
    y = f(fold.y)
    L0s = np.asarray(aug.L0, dtype=float).copy()
    L0s[i] = y[kp]
    fk_s = fk_system(robot, L0s)
    q, L0, Fx, Fz, alpha = aug.unpack(y)
    u_s = fk_s.pack(q=q, Fx=Fx, Fz=Fz, alpha=alpha)
    ucols = [k for k in range(aug.n_unknowns) if k != kp]
    v = f(fold.v)
    v = v / np.max(np.abs(v / aug.unknown_scale(y)[ucols]))  # unit scaled step
    rng = np.random.default_rng(seed)
    out = PerturbationPartner(L0s)
    for t in range(tries):
        out.tries = t + 1
        L0n = L0s + rng.uniform(-size, size, len(L0s))
        fk_n = fk_system(robot, L0n)
        roots: list = []
        certs: list = []
        for sign, eps in itertools.product((1, -1), (1e-3, 1e-2, 3e-2)):
            try:
                r = newton(fk_n, u_s + sign * eps * v)
            except SageduError:
                continue
            if not r.converged:
                continue
            c = certify(fk_n, r.u)
            if c.certified and all(c.distinct_from(o) for o in certs) and \
                    float(np.max(np.abs(r.u - u_s) / fk_n.unknown_scale(u_s))) < 0.2:
                roots.append(np.asarray(r.u, dtype=float))
                certs.append(c)
        if len(roots) >= 2:
            out.L0n, out.roots = L0n, roots
            out.eps_reached = [_homotopy_to(robot, L0n, L0s, u) for u in roots]
            out.found = all(e >= 0.99 for e in out.eps_reached)
            return out
    return out


def _homotopy_to(robot, L0n, L0s, u, h_min: float = 1e-12) -> float:
    """How far the FK homotopy ``L0 = L0n + eps (L0s - L0n)`` follows ``u`` from eps = 0 (the
    step-halving walk with warm-started Newton, :func:`sagedu.continuation.walk`)."""
    from sagedu.continuation._continuation import walk

    def advance(e, e_new, uu):
        sys_e = fk_system(robot, L0n + e_new * (L0s - L0n))
        try:
            r = newton(sys_e, uu, max_iter=12)
        except SageduError:
            return None
        return (r.u, 1.5) if r.converged else None

    done = walk(advance, u, 0.0, 1.0, 0.05, h_min=h_min, h_max=0.25, max_steps=400)
    return float(done.t)  # type: ignore[arg-type]  # a float walk: t is a float


# ------------------------------------------------------------------ one branch to its end


@dataclass
class BranchEnd:
    """Where one starting solution's branch ended, and what is there.

    Attributes
    ----------
    index : int
        The starting solution (0-based, into :attr:`BranchEnds.solutions`).
    start : Solution
    branch : Branch
        The pseudo-arclength branch, through its folds.
    end : str
        ``"fold"`` (the branch turned: its first fold), else the branch's end code
        (:data:`sagedu.continuation.END_CODES`: ``"range"``, ``"model_edge"``, ``"Fx_zero"``,
        ``"stalled"``, ``"max_steps"``, ``"interrupted"``).
    reason : str
        The end in words.
    fold : Fold or None
        The first fold, located, and (if ``fold.certified``) certified; classified.
    diagnostics : EndDiagnostics or None
        At the fold, else at the branch's last point.
    chain : list of Fold
        The folds met after the first (the partner chain).
    returns_to : int or None
        The solution at the starting lengths the branch came back to after its folds (index
        into :attr:`BranchEnds.solutions`), if it did.
    returned_new : bool
        That solution was not among the starting ones.
    pair : int or None
        The other starting branch whose certified fold is proved to be the same point
        (:func:`same_fold`).
    perturbation : PerturbationPartner or None
        The paper's check at the fold.
    end_state : dict
        Float64 state at the end (``pose``, ``L0``, ``Fx``, ``Fz``, ``alpha``).
    notes : list of str
    followed : FollowedBranch or None
        The branch in proved tubes (:func:`sagedu.analyses.prove_branch`; None: float only).
    evidence : str
        Of the end (:attr:`evidence`): ``"proved"`` for a certified fold, else
        ``"numerical"``.
    """

    index: int
    start: Any
    branch: Branch
    end: str
    reason: str
    fold: Fold | None = None
    diagnostics: EndDiagnostics | None = None
    chain: list = field(default_factory=list)
    returns_to: int | None = None
    returned_new: bool = False
    pair: int | None = None
    perturbation: PerturbationPartner | None = None
    end_state: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    followed: FollowedBranch | None = None

    @property
    def value(self) -> str:
        """The parameter at the end: a fold's certified digits, else the last point's value
        (float64, 10 digits)."""
        if self.fold is not None:
            return self.fold.value_string
        return f"{float(self.branch.parameters[-1]):.10g}" if self.branch.points else ""

    @property
    def digits(self) -> int:
        """Certified significant digits of :attr:`value` (0 if not a certified fold)."""
        return self.fold.digits if self.fold is not None and self.fold.certified else 0

    @property
    def certified(self) -> bool:
        """The end is a certified fold."""
        return bool(self.fold is not None and self.fold.certified)

    @property
    def evidence(self) -> Evidence:
        """What backs the end: a certified fold's ``"proved"``; otherwise ``"numerical"`` (the
        float continuation's end: a turn of the parameter whose fold was not certified, the
        range, the model's edge, ``Fx -> 0``, a stall, the step budget)."""
        if self.end == "fold" and self.fold is not None:
            return self.fold.evidence
        return NUMERICAL

    @property
    def type_evidence(self) -> Evidence | None:
        """What backs the fold's type (:attr:`sagedu.analyses.Classification.evidence`),
        None when the end has no classified fold."""
        c = self.fold.classification if self.fold is not None else None
        return c.evidence if c is not None else None

    @property
    def type(self) -> str | None:
        """The fold's type (:attr:`sagedu.analyses.Classification.type`), else None."""
        c = self.fold.classification if self.fold is not None else None
        return c.type if c is not None else None

    def to_dict(self) -> dict:
        """The CLI's ``branches`` entry (issue 11 item 7).

        Returns
        -------
        dict
            ``index``, ``pose`` (the starting pose, the keys of ``sagedu fk --json``),
            ``end``, ``reason``, ``value``, ``digits``, ``certified``, ``evidence`` (of the
            end), ``type``, ``type_evidence``, ``det_J_FK``, ``det_J``, ``cond_J_IK``,
            ``max_Fx`` (and the other diagnostics), ``pair``, ``pair_evidence``
            (``"proved"`` for a pair, else None), ``partner_chain`` (``{"folds": [values],
            "certified": [...], "fold_evidence": [...], "returns_to": index or None, "new":
            bool, "evidence": "numerical"}``), ``perturbation`` (with its ``evidence``),
            ``stability`` (at the start and the end, :func:`sagedu.analyses.branch_end_stability`).
        """
        q = self.start.state["pose"]
        pose = {"x": q[0], "y": q[1], "z": q[2], "roll": q[3], "pitch": q[4], "yaw": q[5]}
        d: dict = {"index": self.index, "pose": pose, "end": self.end, "reason": self.reason,
                   "value": self.value, "digits": self.digits, "certified": self.certified,
                   "evidence": self.evidence, "type": self.type,
                   "type_evidence": self.type_evidence}
        diag = self.diagnostics.to_dict() if self.diagnostics is not None else {
            k: None for k in ("det_J_FK", "det_J", "cond_J_IK", "max_Fx")}
        d.update(diag)
        d["pair"] = self.pair
        # a pair is set only when same_fold proved the two folds one point
        d["pair_evidence"] = PROVED if self.pair is not None else None
        # the partner branch is the float continuation through the fold; its folds carry
        # their own labels
        d["partner_chain"] = {"folds": [f.value_string for f in self.chain],
                              "certified": [f.certified for f in self.chain],
                              "fold_evidence": [f.evidence for f in self.chain],
                              "returns_to": self.returns_to, "new": self.returned_new,
                              "evidence": getattr(self.followed, "chain_evidence", NUMERICAL)}
        p = self.perturbation
        d["perturbation"] = None if p is None else {
            "found": p.found, "roots": len(p.roots), "eps_reached": p.eps_reached,
            "tries": p.tries, "evidence": p.evidence}
        if self.fold is not None:
            d["fold"] = self.fold.to_dict()
        d["notes"] = list(self.notes)
        d["followed"] = followed_summary(self.branch, self.followed)
        d["stability"] = branch_end_stability(self)
        return d


@dataclass
class BranchEnds:
    """The outcome of :func:`follow_to_ends` (module docstring).

    Attributes
    ----------
    robot : Robot
        The robot the branches were followed on.
    parameter : str
    direction : int
    bounds : (float, float)
    L0 : ndarray
        The starting lengths.
    solutions : list of Solution
        The starting solutions (``n_start`` of them), then the solutions at the same lengths
        reached only through partner branches.
    n_start : int
    ends : list of BranchEnd
        One per starting solution followed (fewer if interrupted).
    seconds : float
    interrupted : bool
    search : object
        The search that gave the starting solutions (a SolutionSet), if known.
    start_robot : Robot
        The starting solutions' robot (``robot`` may lift its suspended restriction).
    """

    robot: Any
    parameter: str
    direction: int
    bounds: tuple
    L0: np.ndarray
    solutions: list
    n_start: int
    ends: list = field(default_factory=list)
    seconds: float = 0.0
    interrupted: bool = False
    search: Any = None
    start_robot: Any = None

    def __post_init__(self):
        if self.start_robot is None:
            self.start_robot = self.robot

    @property
    def found_by_partners(self) -> list[int]:
        """Indices of the solutions reached only through partner branches."""
        return list(range(self.n_start, len(self.solutions)))

    def pairs(self) -> list[tuple[int, int]]:
        """The pairs ``(i, j)``, ``i < j``, of starting branches ending at the same fold."""
        return sorted({(min(e.index, e.pair), max(e.index, e.pair)) for e in self.ends
                       if e.pair is not None})

    def counts(self) -> dict:
        """The section IV.A counts (the paper's in brackets: 50 solutions, 2 stops below 0.1,
        7 pairs, 34 non-parallel with partners).

        Returns
        -------
        dict
            ``fk_solutions`` (starting solutions), ``followed``, ``folds`` (branches ending
            at a fold), ``certified_folds``, ``stops_below_range`` (left the range at its low
            end: the paper's L0^1 < 0.1), ``left_range_high``, ``model_edge``, ``Fx_zero``,
            ``stalled``, ``max_steps``, ``pairs``, ``non_parallel`` (folds not paired whose J
            is regular), ``partners_found`` (of those, how many have a partner shown: the
            branch went on through the fold, or the perturbation found it), ``partners_by_
            perturbation``, ``returned`` (partner branches that came back to the starting
            lengths), ``combined``, ``parallel``, ``found_by_partners`` (solutions at the
            starting lengths reached only through partner branches) and
            ``found_by_partners_in_model`` (those that satisfy the starting solutions' model:
            for a suspended robot, every attachment below its anchor).
        """
        ends = self.ends
        lo = self.bounds[0]
        pair_set = {e.index for e in ends if e.pair is not None}
        folds = [e for e in ends if e.end == "fold"]
        np_ = [e for e in folds if e.index not in pair_set and e.type != "parallel robot"]

        def through(e):
            b = e.branch
            k = b.folds[0].index if b.folds else None
            return k is not None and len(b.points) > k + 2

        return {
            "fk_solutions": self.n_start, "followed": len(ends), "folds": len(folds),
            "certified_folds": sum(e.certified for e in folds),
            "stops_below_range": sum(e.end == "range" and e.branch.parameters[-1] < lo
                                     for e in ends),
            "left_range_high": sum(e.end == "range" and e.branch.parameters[-1] >= lo
                                   for e in ends),
            **{k: sum(e.end == k for e in ends) for k in ("model_edge", "Fx_zero", "stalled",
                                                          "max_steps")},
            "pairs": len(self.pairs()), "non_parallel": len(np_),
            "partners_found": sum(through(e) or (e.perturbation is not None and
                                                 e.perturbation.found) for e in np_),
            "partners_by_perturbation": sum(e.perturbation is not None and e.perturbation.found
                                            for e in np_),
            "returned": sum(e.returns_to is not None for e in ends),
            "combined": sum(e.type == "combined" for e in folds),
            "parallel": sum(e.type == "parallel robot" for e in folds),
            "found_by_partners": len(self.found_by_partners),
            "found_by_partners_in_model": sum(_in_model(self.start_robot, self.solutions[k])
                                              for k in self.found_by_partners),
        }

    def to_dict(self) -> dict:
        """JSON-ready: ``robot``, ``parameter``, ``L0``, ``folds`` (one entry per located
        fold, first folds and chains, as :meth:`sagedu.analyses.Fold.to_dict` with the
        ``branch`` index), ``branches`` (:meth:`BranchEnd.to_dict`), ``pairs`` (``{"branches":
        [i, j], "evidence": "proved"}``: their folds are proved one point, :func:`same_fold`),
        ``new_solutions`` (the solutions reached only through partners, as ``sagedu fk
        --json``), ``counts``, ``seconds``, ``partial``."""
        folds, by = [], {e.index: e for e in self.ends}
        for e in self.ends:
            for f in ([e.fold] if e.fold is not None else []) + list(e.chain):
                folds.append(f.to_dict(branch=e.index))
        return {"robot": self.robot.name, "parameter": self.parameter,
                "direction": self.direction, "range": list(self.bounds),
                "L0": np.asarray(self.L0, dtype=float).tolist(), "folds": folds,
                "branches": [e.to_dict() for e in self.ends],
                "pairs": [{"branches": [i, j], "evidence": PROVED, "followed": _upto(by, i, j)}
                          for i, j in self.pairs()],
                "new_solutions": [self.solutions[k].to_dict() for k in self.found_by_partners],
                "counts": self.counts(), "seconds": self.seconds, "partial": self.interrupted}


def _upto(by: dict, *index: int) -> Evidence:
    """What backs that these branches reach their first folds (FollowedBranch.upto)."""
    return weakest(*(by[i].followed.upto(1) if by[i].followed else NUMERICAL for i in index))


def _fold_or_none(branch: Branch, k: int, param: str, dps: int, notes: list) -> Fold | None:
    """The fold near point k, located and certified; None (with a note) if Moore-Spence does
    not converge there."""
    try:
        return locate_fold(branch.system_at(k), branch.points[k].u, param, dps=dps)
    except (ConvergenceError, SageduError) as exc:
        notes.append(f"fold near {param} = {branch.points[k].parameter:.10g} not located: {exc}")
        return None


def _follow_one(index: int, sol, system: System, param: str, direction: int, bounds,
                known: list, *, dps: int, max_folds: int, perturb: bool, seed: int,
                h: float, h_max: float, max_steps: int) -> BranchEnd:
    """One starting solution's branch to its end (see :func:`follow_to_ends`)."""
    from sagedu.analyses._solutions import merge_root

    start_value = float(system.parameter_value(param))
    # one turn more than max_folds stops the following: after its last allowed fold the
    # branch may still come back to the starting value
    b = follow_arclength(system, sol.u, param, direction=direction, h=h, h_max=h_max,
                         bounds=bounds, max_steps=max_steps, max_folds=max_folds + 1,
                         returns_to=start_value, rescale=True)
    notes: list = []
    if b.folds:
        k = b.folds[0].index
        fold = _fold_or_none(b, k, param, dps, notes)
        end = BranchEnd(index, sol, b, "fold", f"{param} turns back: two FK branches meet "
                        f"(then: {b.stopped})", fold, notes=notes)
        if fold is not None:
            end.end_state = fold.state
            end.diagnostics = end_diagnostics(system.robot, _mp_state(fold),
                                              dps=fold.dps)
            if perturb:
                end.perturbation = perturbation_partner(fold, seed=seed + index)
        else:
            end.end_state = b.state(k)
            end.diagnostics = end_diagnostics(system.robot, end.end_state)
        for ev in b.folds[1:max_folds]:
            f2 = _fold_or_none(b, ev.index, param, dps, notes)
            if f2 is not None:
                end.chain.append(f2)
        if len(b.folds) > max_folds:
            notes.append(f"the partner chain turns again near {param} = "
                         f"{b.folds[max_folds].parameter:.10g} (fold {max_folds + 1}: not "
                         "followed further, max_folds)")
        if b.end == "returned":
            for _, guess in crossings(b, start_value, b.folds[-1].index)[-1:]:
                try:
                    j, new = merge_root(system, guess, known, {})
                except SageduError as exc:
                    notes.append(f"the partner branch's return could not be polished: {exc}")
                    continue
                if j >= 0:
                    end.returns_to, end.returned_new = j, new
                    if new and not _in_model(sol.system.robot, known[j]):
                        notes.append(f"solution {j + 1}, reached through the partner branch, "
                                     "has an attachment above its anchor: outside the "
                                     "suspended model the starting solutions come from")
                else:
                    notes.append("the partner branch came back to the starting lengths but "
                                 "its solution there could not be certified")
    else:
        end = BranchEnd(index, sol, b, b.end, b.stopped, notes=notes)
        last = len(b.points) - 1
        end.end_state = b.state(last)
        try:
            end.diagnostics = end_diagnostics(system.robot, end.end_state)
        except SageduError as exc:
            notes.append(f"no diagnostics at the last point: {exc}")
    return end


def _in_model(robot, sol) -> bool:
    """Whether a solution satisfies ``robot``'s model (a suspended robot: every attachment
    below its anchor)."""
    from sagedu.model._kinematics import cable_geometry
    from sagedu.model._robot import check_pose_below_anchors

    try:
        check_pose_below_anchors(robot, cable_geometry(robot, sol.state["pose"])[0][:, 2])
    except InvalidInputError:
        return False
    return True


def _mp_state(fold: Fold) -> dict:
    """The fold's state at its working precision (mpmath numbers), for the diagnostics."""
    with mpmath.workdps(fold.dps):  # the fixed lengths as written, at that precision
        qf, L0f, Fxf, Fzf, af = fold.aug.unpack(fold.y)
    return {"pose": qf, "L0": L0f, "Fx": Fxf, "Fz": Fzf, "alpha": af}


def follow_to_ends(solutions: Iterable[Any], param: str = "L0_1", direction: int = -1,
                   bounds: tuple[float, float] | None = None, *, dps: int = 40,
                   max_folds: int = 4, perturb: bool = True, seed: int = 0,
                   robot: Robot | None = None, h: float = 0.02, h_max: float = 0.2,
                   max_steps: int = 4000, only: Collection[int] | None = None,
                   progress: Callable[[int, int, str], Any] | None = None,
                   certified: bool = True, max_tubes: int = 20_000) -> BranchEnds:
    """Follow every solution's branch in ``param`` to its end (module docstring).

    Parameters
    ----------
    solutions : sequence of Solution
        Certified solutions of one FK system (e.g. :func:`sagedu.fk_search`'s SolutionSet).
    param : str
        The moving parameter, ``"L0_i"`` (or any parameter of the system).
    direction : +1 or -1
        Which way the parameter moves first (the paper decreases ``L0^1``: -1).
    bounds : (lo, hi), optional
        Range of the parameter; default ``(0.1, 3 * start)`` for a length (the paper stops at
        ``L0^1 < 0.1``), ``start +- 1`` otherwise. Must contain the starting value.
    dps : int
        Digits of the fold location and certificates (about ``dps - 5`` certified).
    max_folds : int
        Folds located per branch (the first, then the partner chain); the following stops
        when the branch turns once more (noted) or comes back to the starting value.
    perturb : bool
        Also run the paper's perturbation check at each first fold.
    seed : int
        Seed of the perturbations.
    robot : Robot, optional
        Follow on this robot instead of the solutions' (same lengths), e.g. COGIRO with
        ``suspended = False`` to go on where an attachment rises above its anchor's height
        (the Irvine equations hold there; the suspended model excludes it).
    h, h_max, max_steps :
        Arclength steps and budget per branch (:func:`sagedu.follow_arclength`).
    only : sequence of int, optional
        Follow only these solutions (0-based); the others still count as known solutions
        when a partner branch comes back to the starting lengths.
    progress : callable, optional
        ``progress(k, total, text)`` before each branch.
    certified, max_tubes :
        Cover each branch by proved tubes (:func:`sagedu.analyses.prove_branch`, at most
        ``max_tubes`` per branch; its ``followed``); False: the float continuation only.

    Returns
    -------
    BranchEnds

    Raises
    ------
    InvalidInputError
        No solutions, solutions of different systems, a bad parameter or direction, or bounds
        that do not contain the starting value.
    sagedu.errors.Interrupted
        On Ctrl-C, with the BranchEnds completed so far.

    Examples
    --------
    >>> follow_to_ends([])
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: no solutions to follow
    """
    from sagedu.continuation._continuation import check_parameter

    t0 = time.perf_counter()
    sols = list(solutions)
    if not sols:
        raise InvalidInputError("no solutions to follow")
    if direction not in (1, -1):
        raise InvalidInputError("direction must be +1 or -1")
    system = sols[0].system
    if robot is not None:
        system = replace(system, robot=robot, _cache={})
    name = check_parameter(system, param)
    start = float(system.parameter_value(name))
    if bounds is None:
        bounds = (0.1, 3.0 * start) if name.startswith("L0_") else (start - 1.0, start + 1.0)
    lo, hi = sorted(float(v) for v in bounds)
    if not lo <= start <= hi or lo == hi:
        raise InvalidInputError(f"the range [{lo:g}, {hi:g}] does not contain the starting "
                                f"{name} = {start:g}")
    L0 = np.asarray(system.L0, dtype=float)
    known = list(sols)
    out = BranchEnds(system.robot, name, direction, (lo, hi), L0, known, len(sols),
                     search=solutions if hasattr(solutions, "starts") else None,
                     start_robot=sols[0].system.robot)
    try:
        for k, s in enumerate(sols):
            if not np.array_equal(np.asarray(s.system.L0, dtype=float), L0):
                raise InvalidInputError(f"solution {k} solves another system (other lengths)")
            if only is not None and k not in only:
                continue
            if progress is not None:
                progress(k, len(sols), f"branch {k + 1} of {len(sols)}: following {name}")
            end = _follow_one(k, s, system, name, direction, (lo, hi), known, dps=dps,
                              max_folds=max_folds, perturb=perturb, seed=seed, h=h,
                              h_max=h_max, max_steps=max_steps)
            if certified:
                end.followed = prove_branch(end.branch, direction, [
                    f for f in [end.fold, *end.chain] if f is not None], max_tubes=max_tubes,
                    returns=None if end.returns_to is None else known[end.returns_to])
            out.ends.append(end)
        _pair_up(out)
    except KeyboardInterrupt as exc:
        out.interrupted = True
        out.seconds = time.perf_counter() - t0
        _pair_up(out)
        raise Interrupted(out, "branch ends") from exc
    out.seconds = time.perf_counter() - t0
    return out


def _pair_up(out: BranchEnds) -> None:
    """Set ``pair`` for starting branches whose first folds are provably the same."""
    ends = [e for e in out.ends if e.fold is not None and e.fold.certified]
    for a, b in itertools.combinations(ends, 2):
        if a.pair is None and b.pair is None and same_fold(a.fold, b.fold):
            a.pair, b.pair = b.index, a.index
