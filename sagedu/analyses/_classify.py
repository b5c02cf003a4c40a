"""What kind of singular point a state is, with the evidence (paper sections III and IV).

:func:`classify` names a state: Irvine (some ``Fx = 0``), parallel-robot (``rank J < 6``, the
wrench matrix of eq. 5), full IK (``J_IK`` singular, ``J`` regular), full FK (``J_FK`` of eq. 7
singular), or combined (IK and FK singular). The ranks are numerical ranks of the scaled
matrices (the one rule of :mod:`sagedu.solvers`, :func:`sagedu.solvers.numerical_rank`); each
reported rank ``r`` is then proved to be at least ``r`` in ball arithmetic
(:func:`prove_ranks`: a certified nonzero ``r x r`` minor).

What that proves is said by :attr:`Classification.evidence` (:mod:`sagedu.evidence`):

* ``"proved"`` -- every reported rank (and so the type) holds on the whole certified enclosure
  of a true root: only :func:`sagedu.analyses.locate_fold` gives that, at a certified fold,
  where the Moore-Spence certificate also proves the corank;
* ``"proved_at_point"`` -- the reported ranks hold at the state given (a computed point: a float
  Newton point, the symmetric pose of section III.A.1, the centre of an enclosure), not
  necessarily at the true root near it;
* ``"numerical"`` -- float64 only (``confirm=False``), or some rank rests on the SVD alone: a
  rank *deficiency* is numerical unless a fold's certificate proves it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import mpmath
import numpy as np

from sagedu.evidence import NUMERICAL, PROVED_AT_POINT, Evidence, describe, weakest
from sagedu.model._kinematics import FK_LAYOUT, IK_LAYOUT, jacobian, wrench_matrix
from sagedu.numbers._backend import backend_of
from sagedu.solvers._rank import numerical_rank, prove_rank, rank_rtol, singular_values

__all__ = ["Classification", "classify", "prove_ranks"]

#: the matrices classified, in order
MATRICES = ("J", "J_IK", "J_FK")


@dataclass
class Classification:
    """What kind of singular point a state is, with the evidence.

    ``types`` lists every applicable kind among ``"Irvine"``, ``"parallel robot"``,
    ``"full IK"``, ``"full FK"``, ``"combined"``; ``type`` is the one to report (``"regular"``
    if none). ``sv_*`` are the singular values of the scaled matrices; ``gaps`` the ratio
    ``sigma_r / sigma_{r+1}`` at each reported rank; ``proofs`` what ball arithmetic proved,
    and where; ``evidence`` what backs the reported ranks and type (module docstring).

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
        ``evidence == "proved"``: every reported rank, and so the type, is proved on the whole
        certified enclosure of a true root (never from a proof at a point).
    tol : float
        Relative rank threshold used.
    notes : list of str
        Caveats for reports.
    rank_evidence : dict
        Per matrix (``"J"``, ``"J_IK"``, ``"J_FK"``): the evidence of its reported rank, both
        bounds (a full rank needs only the lower one; a deficiency is ``"numerical"`` unless
        a fold's certificate proves the corank).
    evidence : str
        The weakest of ``rank_evidence``: what backs the type.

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
    >>> c.evidence, c.to_dict()["evidence"]
    ('numerical', 'numerical')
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
    rank_evidence: dict = field(default_factory=dict)
    evidence: Evidence = NUMERICAL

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
        """One line: the type, the three ranks, ``det J``, ``min Fx`` and the evidence in
        words (:meth:`evidence_text`).

        Returns
        -------
        str

        Examples
        --------
        See the class example.
        """
        return (f"{self.type}: rank J = {self.rank_J}, rank J_IK = {self.rank_J_IK}, "
                f"rank J_FK = {self.rank_J_FK}, det J = {self.det_J:.6g}, "
                f"min Fx = {self.min_Fx:.6g}; evidence: {self.evidence_text()}")

    def evidence_text(self) -> str:
        """The evidence in words, per matrix where they differ (for reports).

        Returns
        -------
        str

        Examples
        --------
        >>> from sagedu.paper import symmetric_state
        >>> c = classify(*symmetric_state(), confirm=False)
        >>> c.evidence_text()
        'numerical (floating-point evidence only)'
        """
        if len(set(self.rank_evidence.values())) <= 1:
            return describe(self.evidence)
        return "; ".join(f"rank {k}: {describe(v)}" for k, v in self.rank_evidence.items())

    def to_dict(self) -> dict:
        """JSON-ready: ``type``, ``types``, the three ranks, ``det_J``, ``min_Fx``,
        ``proofs``, ``rank_evidence``, ``evidence``, ``confirmed``, ``notes``.

        Returns
        -------
        dict

        Examples
        --------
        See the class example.
        """
        return {"type": self.type, "types": list(self.types), "rank_J": self.rank_J,
                "rank_J_IK": self.rank_J_IK, "rank_J_FK": self.rank_J_FK,
                "det_J": self.det_J, "min_Fx": self.min_Fx, "proofs": dict(self.proofs),
                "rank_evidence": dict(self.rank_evidence), "evidence": self.evidence,
                "confirmed": self.confirmed, "notes": list(self.notes)}


def _scaled(A: Any, row_scale: Any, col_scale: Any) -> np.ndarray:
    """``diag(1 / row_scale) A diag(col_scale)``."""
    A = np.asarray(A)
    if A.dtype == object:
        # mpmath entries: the scales as mpf (exact), so that no product falls back to float64
        r = np.array([mpmath.mpf(float(v)) for v in row_scale], dtype=object)
        c = np.array([mpmath.mpf(float(v)) for v in col_scale], dtype=object)
        return (A / r[:, None]) * c[None, :]
    return (A / np.asarray(row_scale, dtype=float)[:, None]) * np.asarray(col_scale,
                                                                           dtype=float)[None, :]


def classify(robot: Any, pose: Any, L0: Any, Fx: Any, Fz: Any, alpha: Any = None,
             kind: str = "IK", tol: float | None = None, dps: int | None = None,
             confirm: bool = True) -> Classification:
    """Classify the state ``(pose, L0, Fx, Fz, alpha)`` (paper sections III and IV).

    Ranks are numerical ranks of the matrices scaled by the natural sizes of equations and
    unknowns, with relative tolerance ``tol`` (default :func:`sagedu.solvers.rank_rtol`:
    ``10**(-dps/2)`` for mpmath inputs, :data:`sagedu.solvers.RANK_RTOL` for float64). With
    ``confirm`` (default) every reported rank r is then proved to be at least r in ball
    arithmetic (:func:`prove_ranks`: a certified nonzero r x r minor at the state, the robot's
    data as written): a theorem about the state given, a computed point, so a full rank so
    proved has ``rank_evidence`` ``"proved_at_point"``, and ``confirmed`` stays False (it is
    set only by a proof on a certified enclosure, :func:`sagedu.analyses.locate_fold`). A
    rank *deficiency* is numerical (its evidence, the gap ``sigma_r / sigma_{r+1}``, is in
    ``gaps`` and ``notes``) unless proved otherwise, as :func:`sagedu.analyses.locate_fold`
    does for a fold's corank. ``confirm=False`` is the float64-only version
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
        Prove the reported ranks' lower bounds in ball arithmetic at the state.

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
    >>> from sagedu.solvers import newton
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
    >>> c.type, c.rank_evidence, c.confirmed  # doctest: +SKIP
    ('parallel robot', {'J': 'numerical', 'J_IK': 'numerical', 'J_FK': 'proved_at_point'}, False)
    >>> classify(sym, pose, L0, np.zeros(6), Fz).type
    'Irvine'
    """
    bk = backend_of(pose, L0, Fx, Fz, alpha)
    if dps is None:
        dps = mpmath.mp.dps if bk.name == "mpmath" else 16
    if tol is None:
        tol = rank_rtol(dps if bk.name == "mpmath" else None)
    from sagedu.model._kinematics import cable_angles, pose_coordinates

    q = pose_coordinates(bk, pose)
    L0a, Fxa, Fza = bk.asarray(L0), bk.asarray(Fx), bk.asarray(Fz)
    f = np.vectorize(float, otypes=[float])
    mfx = float(min(f(Fxa)))
    if mfx <= 0:
        empty = np.zeros(0)
        # Fx <= 0 is read off the state exactly: a fact about that point
        return Classification(["Irvine"], -1, -1, -1, math.nan, mfx, empty, empty, empty,
                              False, tol, ["some Fx = 0: the Irvine partials (and J_IK, J_FK) "
                                           "are unbounded; ranks not computed"],
                              evidence=PROVED_AT_POINT)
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
        proofs = {k: p if p.startswith("not proved") else p + " at the given state"
                  for k, p in prove_ranks(robot, qx, L0a, Fxa, Fza, al, r1, mats).items()}
    else:
        notes.append("float64 only: no rank proved")
    full = {"J": min(W.shape), "J_IK": min(JIK.shape), "J_FK": JFK.shape[0]}
    # a proved lower bound at the state is the whole rank only when the rank is full; a
    # deficiency rests on the SVD (numerical) at a point that is not a certified fold
    rank_ev = {k: PROVED_AT_POINT if k in proofs and not proofs[k].startswith("not proved")
               and r1[k] == full[k] else NUMERICAL for k in MATRICES}
    for k, r in r1.items():
        size = mats[k].shape[0] if k == "J_FK" else min(mats[k].shape)
        if r < size:
            notes.append(f"rank {k} <= {r} is numerical: sigma_{r + 1} / sigma_1 = "
                         f"{_ratio(sv1[k], r):.1e} at {dps} digits, gap sigma_{r} / "
                         f"sigma_{r + 1} = {gaps[k]:.1e}")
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
                          sv1["J_IK"], sv1["J_FK"], False, tol, notes, gaps, proofs, rank_ev,
                          weakest(*rank_ev.values()))


def _gap(sv: Any, r: int) -> float:
    """``sigma_r / sigma_{r+1}`` (inf at full rank or if ``sigma_{r+1} = 0``)."""
    if r <= 0 or r >= len(sv):
        return math.inf
    lo = float(sv[r])
    return math.inf if lo == 0 else float(sv[r - 1]) / lo


def _ratio(sv: Any, r: int) -> float:
    return float(sv[r]) / float(sv[0]) if len(sv) > r and float(sv[0]) > 0 else 0.0


def prove_ranks(robot: Any, q: Any, L0: Any, Fx: Any, Fz: Any, alpha: Any, ranks: dict,
                mats_float: dict | None, bits: int | None = None) -> dict:
    """Prove ``rank >= r`` for J, J_IK and J_FK in ball arithmetic
    (:func:`sagedu.solvers.certified_minor`).

    ``q, L0, Fx, Fz, alpha`` may be exact numbers (floats, mpmath: the state itself; the
    bound is then a theorem about that point) or arb balls (a box of states, e.g. a fold's
    certified enclosure: then the bound holds at every state of the box); the robot's data
    enter as balls that contain them as written.

    Parameters
    ----------
    robot : Robot
    q, L0, Fx, Fz, alpha : arrays
        The state, or a box of states.
    ranks : dict
        Matrix name (``"J"``, ``"J_IK"``, ``"J_FK"``) -> the rank r to prove.
    mats_float : dict, optional
        Float approximations of the scaled matrices, to choose the minors' pivots; default:
        the equilibrated midpoints of the ball matrices.
    bits : int, optional
        Ball precision; default the mpmath precision + 32 bits.

    Returns
    -------
    dict
        Texts per matrix: ``"full rank (...)"``, ``"rank >= r (...)"`` or
        ``"not proved: ..."``.

    Examples
    --------
    >>> from sagedu.paper import symmetric_state
    >>> from sagedu.model import cable_angles
    >>> robot, pose, L0, Fx, Fz = symmetric_state()
    >>> al = cable_angles(robot, pose.coordinates)
    >>> p = prove_ranks(robot, pose.coordinates, L0, Fx, Fz, al, {"J": 6, "J_FK": 24}, None)
    >>> p["J"][:10], p["J_FK"][:9]
    ('not proved', 'full rank')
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
            A = None if mats_float is None else np.vectorize(float, otypes=[float])(
                mats_float[k])
            ok, d = prove_rank(M, r, A)
            if ok:
                what = "full rank" if r == size else f"rank >= {r}"
                out[k] = f"{what} (certified {r} x {r} minor, |det| >= {float(abs(d).lower()):.2e})"
            else:
                out[k] = f"not proved: the {r} x {r} minor's enclosure contains 0"
    return out
