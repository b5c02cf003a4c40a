"""The paper's experiments as reusable workflows, and the paper's constants.

Everything that is specific to J-P. Merlet's ICRA 2019 experiments lives here, so that the
paper table (:mod:`sagedu.paper`), the command line, the figures (:mod:`sagedu.figures`),
the widgets and the notebooks run one and the same computation:

* section III.A.1: :func:`symmetric_solution`, the equal-tension IK solution of the symmetric
  6-cable robot at its symmetric pose (a parallel-robot singularity);
* section III.A.2: :data:`MARIONET_POSE`, :func:`marionet_branches` (the IK solutions of
  MARIONET-CRANE and their branches along ``x_g``) and :func:`first_fold` (the fold where they
  meet, located and certified);
* section IV.A: :data:`COGIRO_POSE` and :func:`cogiro_lengths`, the cable lengths of COGIRO from
  its IK at the paper's pose, the start of the FK experiment; :data:`COGIRO_L0` (those
  lengths, as :func:`cogiro_lengths` gives them) and :data:`COGIRO_L0_MIN_TENSION` (another
  tension distribution at the same pose); :func:`cogiro_fk_singularities`, the whole
  experiment (every FK solution's branch along ``L0_1`` followed to its end, folds certified,
  pairs and partners: :mod:`sagedu.analyses`).

Robots come from :mod:`sagedu.robots`; the generic machinery (searches, continuation, fold
location) from :mod:`sagedu.analyses`, :mod:`sagedu.continuation` and
:mod:`sagedu.analyses`.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Sequence
from importlib import resources
from typing import TYPE_CHECKING, Any

import numpy as np

import sagedu.model.robots as robots
from sagedu.analyses._folds import Fold, locate_fold
from sagedu.analyses._ik_search import ik_solutions
from sagedu.analyses._solutions import Solution, SolutionSet
from sagedu.continuation._arclength import follow_arclength
from sagedu.continuation._continuation import Branch
from sagedu.errors import ConvergenceError, InvalidInputError, NoSolutionError
from sagedu.model._cable import irvine, irvine_jacobian
from sagedu.model._kinematics import cable_geometry
from sagedu.model._pose import Pose
from sagedu.model._robot import Robot

if TYPE_CHECKING:  # annotations only
    from sagedu.analyses._branch_ends import BranchEnds
    from sagedu.analyses._combined import CombinedFKSearch

__all__ = ["MARIONET_POSE", "MARIONET_POSE_TEXT", "MARIONET_SECTION_BOX",
           "COGIRO_POSE", "symmetric_solution",
           "marionet_branches", "first_fold", "up_to_fold", "cogiro_lengths", "COGIRO_L0",
           "COGIRO_L0_MIN_TENSION", "COGIRO_MAX_TUBES", "PAPER_IV_COUNTS",
           "cogiro_fk_singularities",
           "PAPER_TABLE_III", "PAPER_TABLE_IV", "PAPER_IV_PAIRS", "table_III", "table_IV",
           "format_tables_III_IV", "taut_and_sagging", "figure_5_branch", "cond_J_IK_along",
           "cogiro_fk_study", "COGIRO_COMBINED_BOX", "cogiro_combined_search"]

#: The pose of section III.A.2 as the paper writes it (decimals, m), ``R = I``: what the
#: workflows compute with (a certificate is about this pose, not its float64 rounding).
MARIONET_POSE_TEXT = ("1.196", "11.83", "2")
#: The same pose in float64, MARIONET-CRANE's centre of mass (m).
MARIONET_POSE = tuple(float(v) for v in MARIONET_POSE_TEXT)
#: A detail of MARIONET-CRANE's cross-section at ``z_g = 2`` around that pose (Fig. 4 right):
#: ``(x_min, x_max, y_min, y_max)``, m (the paper does not give its frame).
MARIONET_SECTION_BOX = (1.1, 1.3, 11.7, 11.95)
#: The pose of section IV.A: COGIRO's centre of mass (m), ``R = I``.
COGIRO_POSE = (1.0, 0.0, 2.0)
#: COGIRO's lengths at :data:`COGIRO_POSE` from :func:`cogiro_lengths` (the "normal" IK
#: solution, 8 digits), m: the start of the section IV.A experiment.
COGIRO_L0 = ("10.48902418", "9.83911826", "10.13475752", "9.68858419", "7.93285224",
             "8.41498472", "8.63657421", "8.66636277")
#: COGIRO's lengths at the same pose for another tension distribution: the minimum-norm
#: tensions of :func:`sagedu.analyses.min_tension_ik` (8 digits), m.
COGIRO_L0_MIN_TENSION = ("10.48139253", "9.83962541", "10.13636335", "9.68697818",
                         "7.93266064", "8.4152374", "8.63641846", "8.96092533")
#: Proved tubes per branch of section IV.A's study (:func:`cogiro_fk_singularities`, ``sagedu
#: fold --L0``'s default): on COGIRO a tube takes 10 to 15 ms and covers some 1e-4 to 1e-2 of
#: L0^1, so a whole branch needs thousands. Measured with 2,000 per branch (27,153 tubes, about
#: 380 s on the 2 shared cores): branches 7 and 11 (the pair) proved end to end, back to the
#: starting lengths; branches 1, 5, 6 and 10 proved to their first fold and through it
#: (arclength tubes), the others up to the budget. This budget keeps ``sagedu reproduce --only
#: IV`` within about five minutes; past it each branch is the float continuation's (its
#: ``followed`` pieces say which part is which).
COGIRO_MAX_TUBES = 400
#: The box of the search for combined singularities along COGIRO's FK fold curves
#: (:func:`cogiro_combined_search`): ``(L0^1 min, max, L0^2 min, max)``, m, from 0.1 m (the
#: lower end of section IV.A's ``L0^1``) to about twice the lengths of :data:`COGIRO_L0`.
COGIRO_COMBINED_BOX = (0.1, 21.0, 0.1, 20.0)
#: The paper's counts of section IV.A (50 FK solutions, 2 stops below 0.1, 7 pairs, 34
#: non-parallel singularities with a partner found), keyed as :meth:`BranchEnds.counts`.
PAPER_IV_COUNTS = {"fk_solutions": 50, "stops_below_range": 2, "pairs": 7, "non_parallel": 34,
                   "partners_found": 34, "combined": 0}


# ------------------------------------------------------------------ III.A.1


def symmetric_solution(robot: Robot, height: float = 2.0, dps: int | None = None
                       ) -> tuple[Pose, np.ndarray, np.ndarray, np.ndarray]:
    """The equal-tension IK solution of the symmetric robot at its symmetric pose (III.A.1).

    At ``(0, 0, height)``, ``R = I``, symmetry gives every cable the same forces; the static
    equations (eq. 4) then reduce to ``6 Fz = -m g`` and the moments vanish for any ``Fx``, so
    each cable solves eq. 2 for ``(Fx, L0)`` with ``Fz = -m g / 6``. Newton on the full IK
    system cannot be used here: ``J_IK`` is singular at this pose, which is the point.

    Parameters
    ----------
    robot : Robot
        A robot whose anchors and attachments are symmetric about the vertical axis, such as
        :func:`sagedu.robots.symmetric_six`.
    height : float
        Height of the centre of mass, m.
    dps : int, optional
        Solve at this many digits (mpmath, from the robot's exact data) instead of float64.

    Returns
    -------
    pose : Pose
        The symmetric pose.
    L0, Fx, Fz : ndarray
        Rest lengths (m) and forces at the attachments (N), one per cable (mpmath numbers
        with ``dps``).

    Raises
    ------
    ConvergenceError
        The per-cable Newton did not converge.

    Examples
    --------
    >>> from sagedu import robots
    >>> pose, L0, Fx, Fz = symmetric_solution(robots.symmetric_six())
    >>> bool(np.allclose(Fz, Fz[0])), bool(np.allclose(L0, L0[0]))
    (True, True)
    """
    pose = Pose([0.0, 0.0, height])
    d, _ = cable_geometry(robot, pose.coordinates)
    xr = np.hypot(d[:, 0], d[:, 1])
    zr = d[:, 2]
    n = robot.n
    Fz = np.full(n, -robot.weight / n)
    L0 = np.hypot(xr, zr)
    Fx = -Fz * xr / np.abs(zr)
    for _ in range(100):
        x, z = irvine(Fx, Fz, L0, robot.EA, robot.mu, robot.g)
        r = np.stack([x - xr, z - zr], axis=1)
        if np.max(np.abs(r)) < 1e-14 * np.max(L0):
            break
        J = irvine_jacobian(Fx, Fz, L0, robot.EA, robot.mu, robot.g)
        A = J[:, :, [0, 2]]  # unknowns (Fx, L0)
        step = -np.linalg.solve(A, r[:, :, None])[:, :, 0]
        Fx = np.maximum(Fx + step[:, 0], 0.5 * Fx)
        L0 = L0 + step[:, 1]
    else:
        raise ConvergenceError("symmetric_solution: Newton did not converge")
    if dps is not None:
        L0, Fx, Fz = _symmetric_refined(robot, pose, L0, Fx, dps)
    return pose, L0, Fx, Fz


def _symmetric_refined(robot: Robot, pose: Pose, L0, Fx, dps: int):
    """Newton on each cable's eq. 2 in mpmath at ``dps`` digits, on the exact data (the
    angles 2 pi k / 6 of :func:`sagedu.robots.symmetric_six` evaluated at that precision), so
    that the solution is symmetric to ``dps`` digits, not to float64's."""
    import mpmath

    from sagedu.numbers._backend import MPMATH

    n = robot.n
    with mpmath.workdps(dps + 10):
        data = robot.numbers(MPMATH)
        d, _ = cable_geometry(robot, pose, MPMATH)
        xr = MPMATH.hypot(d[:, 0], d[:, 1])
        zr = d[:, 2]
        Fz = np.array([-data.weight / n] * n, dtype=object)
        L0 = MPMATH.asarray(L0)
        Fx = MPMATH.asarray(Fx)
        tol = mpmath.mpf(10) ** (-dps - 3) * max(L0)
        for _ in range(60):
            x, z = irvine(Fx, Fz, L0, data.EA, data.mu, data.g)
            r = [(x[i] - xr[i], z[i] - zr[i]) for i in range(n)]
            if max(max(abs(a), abs(b)) for a, b in r) < tol:
                break
            J = irvine_jacobian(Fx, Fz, L0, data.EA, data.mu, data.g)
            for i in range(n):
                A = mpmath.matrix([[J[i, 0, 0], J[i, 0, 2]], [J[i, 1, 0], J[i, 1, 2]]])
                step = mpmath.lu_solve(A, mpmath.matrix([-r[i][0], -r[i][1]]))
                Fx[i] = Fx[i] + step[0]
                L0[i] = L0[i] + step[1]
        else:
            raise ConvergenceError(f"symmetric_solution: Newton did not converge at {dps} "
                                   "digits")
    with mpmath.workdps(dps):
        return tuple(np.array([+v for v in a], dtype=object) for a in (L0, Fx, Fz))


# ------------------------------------------------------------------ III.A.2


def marionet_branches(max_length: float | None = None, seed: int = 0, h: float = 0.005,
                      h_max: float = 0.02,
                      bounds: tuple[float, float] = (1.10, 1.30), *, certified: bool = False
                      ) -> tuple[SolutionSet, list[Branch]]:
    """The IK solutions of MARIONET-CRANE at the paper's pose and their branches along x_g.

    Parameters
    ----------
    max_length : float, optional
        Longest rest length allowed in the search (default: the preset's 25 m).
    seed : int
        Seed of the search (:func:`sagedu.ik_solutions`).
    h, h_max : float
        First and largest arclength step of :func:`sagedu.follow_arclength` (with
        ``certified``: the first step of the tubes; their largest is 0.05).
    bounds : (float, float)
        Range of ``x_g`` followed, m.
    certified : bool
        Follow each branch in proved pseudo-arclength tubes through its fold
        (:func:`sagedu.continuation.follow_arclength_tubes`; each branch's ``evidence`` is then
        ``"proved"``, its points the tubes' centres, :func:`sagedu.continuation.sampled_branch`,
        and its ``chain`` the tubes) instead of the float continuation (the default: the
        figures' dense points).

    Returns
    -------
    solutions : SolutionSet
        The certified IK solutions at :data:`MARIONET_POSE` (paper: 2 with L0 <= 25 m).
    branches : list of Branch
        One per solution, followed by pseudo-arclength through its first fold and back
        (paper Fig. 3 and 4).

    Examples
    --------
    >>> sols, branches = marionet_branches()  # doctest: +SKIP
    >>> len(sols), [len(b.folds) for b in branches]  # doctest: +SKIP
    (2, [1, 1])
    >>> _, proved = marionet_branches(certified=True)  # doctest: +SKIP
    >>> [b.evidence for b in proved], [b.chain.turns[0].evidence for b in proved]  # doctest: +SKIP
    (['proved', 'proved'], ['proved', 'proved'])
    """
    rob = robots.marionet_crane()
    sols = ik_solutions(rob, Pose(list(MARIONET_POSE_TEXT)), max_length=max_length, seed=seed)
    if certified:
        from sagedu.continuation._arc_tubes import follow_arclength_tubes
        from sagedu.continuation._continuation import sampled_branch

        branches = []
        for s in sols:
            chain = follow_arclength_tubes(s.system, s.u, "x", step=h, max_folds=1,
                                           bounds=bounds)
            branches.append(sampled_branch(chain))
        return sols, branches
    branches = [follow_arclength(s.system, s.u, "x", h=h, h_max=h_max, max_folds=1,
                                 bounds=bounds) for s in sols]
    return sols, branches


def first_fold(branch: Branch, dps: int = 40) -> Fold:
    """Locate and certify the first fold of a branch (:func:`sagedu.locate_fold`).

    Parameters
    ----------
    branch : Branch
        A branch from :func:`sagedu.follow_arclength` that detected at least one fold.
    dps : int
        Working digits of the location and of the certificate.

    Returns
    -------
    Fold
        The fold, its certified digits and its classification.

    Raises
    ------
    InvalidInputError
        The branch did not fold within the range followed.
    ConvergenceError
        The fold could not be located (see :func:`sagedu.locate_fold`).

    Examples
    --------
    >>> _, branches = marionet_branches()  # doctest: +SKIP
    >>> first_fold(branches[0]).value_string[:14]  # doctest: +SKIP
    '1.198951043624'
    """
    if not branch.folds:
        raise InvalidInputError(f"the branch never folds in {branch.parameter} within the "
                                f"range followed ({branch.stopped})")
    k = branch.folds[0].index
    return locate_fold(branch.system_at(k), branch.points[k].u, branch.parameter, dps=dps)


def up_to_fold(branch: Branch) -> slice:
    """The points of a branch from its start to its first fold.

    One branch of the paper's figures: past the fold the arclength path runs back along the
    other branch.

    Parameters
    ----------
    branch : Branch

    Returns
    -------
    slice
        Indices into ``branch.points`` (all of them if the branch never folds).

    Examples
    --------
    >>> from sagedu.continuation import Branch
    >>> up_to_fold(Branch(None, "x"))
    slice(0, 0, None)
    """
    return slice(0, branch.folds[0].index + 1 if branch.folds else len(branch.points))


# ------------------------------------------------------------------ IV.A


def cogiro_lengths(robot: Robot | None = None) -> tuple[Solution, SolutionSet]:
    """COGIRO's cable lengths at the start of section IV.A: the IK at :data:`COGIRO_POSE`.

    COGIRO has 8 cables, so its IK is under-determined; the search fixes two lengths
    (:func:`sagedu.analyses.default_fixed_lengths`) and returns several solutions. The one
    with the shortest longest cable is the "normal" one, whose lengths the paper uses.

    Parameters
    ----------
    robot : Robot, optional
        Default :func:`sagedu.robots.cogiro`.

    Returns
    -------
    normal : Solution
        The IK solution whose ``L0`` starts the FK experiment.
    solutions : SolutionSet
        Every IK solution found.

    Raises
    ------
    NoSolutionError
        The IK search found no solution.

    Examples
    --------
    >>> normal, _ = cogiro_lengths()  # doctest: +SKIP
    >>> round(float(normal.L0[0]), 3)  # doctest: +SKIP
    10.489
    """
    rob = robots.cogiro() if robot is None else robot
    sols = ik_solutions(rob, Pose(list(COGIRO_POSE)), max_length=math.inf, patience=40)
    if not len(sols):
        raise NoSolutionError(f"no IK solution of {rob.name} at {COGIRO_POSE}")
    normal = min(sols, key=lambda s: float(np.max(s.L0)))
    return normal, sols


def cogiro_fk_singularities(L0: Sequence[Any] = COGIRO_L0, *, robot: Robot | None = None,
                            suspended: bool = False, param: str = "L0_1", direction: int = -1,
                            bounds: tuple[float, float] | None = None, dps: int = 40,
                            max_folds: int = 4, perturb: bool = True, seed: int = 0,
                            solutions: Sequence[Solution] | SolutionSet | None = None,
                            h: float | None = None, cache: bool = True,
                            progress: Callable[[int, int, str], None] | None = None,
                            certified: bool = True, max_tubes: int = COGIRO_MAX_TUBES
                            ) -> BranchEnds:
    """The experiment of section IV.A on COGIRO: every FK solution's branch to its end.

    Every FK solution at the lengths ``L0`` (the multistart search, :func:`sagedu.fk_search`,
    unless ``solutions`` are given) is followed as ``L0_1`` decreases, the other lengths fixed
    (:func:`sagedu.analyses.follow_to_ends`): each branch ends at a fold (located to
    ``dps - 5`` digits, certified, classified, with its diagnostics: Tables III and IV), at
    ``L0_1 < 0.1``, or at an explained stop; the continuation goes through each fold onto the
    partner branch and on until ``L0_1`` comes back (a solution at the same lengths, known or
    new) or it turns again. The search's and the following's results are kept on disk
    (:func:`sagedu.memo.cached`, keyed by every input).

    Parameters
    ----------
    L0 : sequence of 8 numbers or decimal strings
        The lengths, m (default :data:`COGIRO_L0`).
    robot : Robot, optional
        Default :func:`sagedu.robots.cogiro`.
    suspended : bool
        Keep the suspended model's restriction (every attachment below its anchor) while
        following. Default False: the branches go on where an attachment rises above its
        anchor's height (eq. 2 holds there; with the restriction most branches of the assumed
        COGIRO stop at that edge before they fold, ``end = "model_edge"``). The starting
        solutions are searched in the same model (:func:`sagedu.fk_search`'s
        ``above_anchors``).
    param, direction, bounds, dps, max_folds, perturb, seed :
        As :func:`sagedu.analyses.follow_to_ends` (the paper: ``L0_1``, decreasing, down
        to 0.1).
    solutions : sequence of Solution, optional
        The starting FK solutions (default: the search's; ``sagedu fold --L0`` gives its own
        search's, made with ``--above-anchors`` or not).
    h : float, optional
        The initial arclength step (default :func:`sagedu.analyses.follow_to_ends`'s).
    certified, max_tubes :
        Each branch also in proved parameter tubes, at most ``max_tubes`` per branch
        (:func:`sagedu.analyses.prove_branch`; default :data:`COGIRO_MAX_TUBES`); False: the
        float continuation only.
    cache : bool
        Keep and reuse the results on disk (:mod:`sagedu.memo`; ``SAGEDU_MEMO=0`` turns it
        off everywhere). A ``progress`` callback does not pickle: with one, the following is
        computed afresh (the search is still cached).
    progress : callable, optional
        ``progress(k, total, text)`` (see :func:`sagedu.analyses.follow_to_ends`).

    Returns
    -------
    BranchEnds
        ``search`` holds the search's SolutionSet; ``counts()`` the numbers to compare with
        :data:`PAPER_IV_COUNTS`.

    Examples
    --------
    >>> study = cogiro_fk_singularities()  # doctest: +SKIP
    >>> study.counts()["fk_solutions"], study.ends[0].end  # doctest: +SKIP
    (4, 'fold')
    """
    from sagedu.analyses._branch_ends import follow_to_ends
    from sagedu.analyses._fk_search import fk_search
    from sagedu.memo import cached

    rob = robots.cogiro() if robot is None else robot
    if solutions is None:
        # the same model for the start as for the branches: without the suspended restriction
        # the search also finds the solutions with an attachment above its anchor
        solutions = (cached(fk_search, rob, list(L0), above_anchors=not suspended) if cache
                     else fk_search(rob, list(L0), above_anchors=not suspended))
    follow_robot = rob if suspended else rob.replace(suspended=False)
    options: dict[str, Any] = {"dps": dps, "max_folds": max_folds, "perturb": perturb, "seed": seed,
               "robot": follow_robot, "certified": certified, "max_tubes": max_tubes}
    if h is not None:
        options["h"] = h
    if cache and progress is None:
        return cached(follow_to_ends, solutions, param, direction, bounds, **options)
    return follow_to_ends(solutions, param, direction, bounds, progress=progress, **options)


# ------------------------------------------------------------------ IV.A: Tables III and IV

# the tables as printed, in sagedu/data/paper_tables.toml: rows keyed by solution number
_TABLES = tomllib.loads((resources.files("sagedu") / "data" / "paper_tables.toml").read_text())
#: The paper's Table III (section IV.A): for each FK singularity ``sol``, the condition number
#: ``c`` of J_IK and the largest ``Fx`` (N) there. Solutions 9 and 12 ended at ``L0^1 < 0.1``.
PAPER_TABLE_III = {int(k): tuple(v) for k, v in _TABLES["III"].items()}
#: The paper's Table IV: for each of the 50 FK solutions, ``L0^1`` where the continuation
#: stopped, ``|J_FK|`` and ``|J|`` there; None for 9 and 12 (stopped at ``L0^1 < 0.1``).
PAPER_TABLE_IV = {int(k): tuple(v) or None for k, v in _TABLES["IV"].items()}
#: The paper's 7 pairs of branches ending at the same pose (section IV.A, text).
PAPER_IV_PAIRS = ((3, 16), (10, 15), (17, 18), (24, 50), (28, 46), (37, 41), (38, 45))


def table_III(study: BranchEnds) -> list[dict]:
    """The analogue of the paper's Table III: per branch, ``cond J_IK`` and the largest ``Fx``
    at its end.

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds
        :func:`cogiro_fk_singularities`' result.

    Returns
    -------
    list of dict
        One per starting solution, numbered from 1 as the paper's ``sol``: ``branch``,
        ``end``, ``cond_J_IK``, ``max_Fx`` (None where the end has no diagnostics),
        ``evidence`` (``"numerical"``: values evaluated in floating point, :mod:`sagedu.evidence`).

    Examples
    --------
    >>> table_III(cogiro_fk_singularities())[0]["branch"]  # doctest: +SKIP
    1
    """
    rows = []
    for e in study.ends:
        d = e.diagnostics
        rows.append({"branch": e.index + 1, "end": e.end,
                     "cond_J_IK": None if d is None else d.cond_J_IK,
                     "max_Fx": None if d is None else d.max_Fx,
                     # evaluated in floating point at the end's point (a fold's centre)
                     "evidence": "numerical"})
    return rows


def table_IV(study: BranchEnds) -> list[dict]:
    """The analogue of the paper's Table IV: per branch, ``L0^1`` at its end, ``|J_FK|`` and
    ``|J|`` there (``sqrt(det(J J^T))`` for COGIRO's 8 cables, see
    :class:`sagedu.analyses.EndDiagnostics`).

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds

    Returns
    -------
    list of dict
        ``branch``, ``end``, ``L0_1`` (the fold's certified digits as a string, else the last
        point's value), ``det_J_FK`` (SI units), ``det_J_FK_scaled`` (scaled, over Hadamard's
        bound), ``det_J``, ``pair`` (the other branch's number or None), ``evidence``
        (``"numerical"``: the determinants are evaluated in floating point).

    Examples
    --------
    >>> table_IV(cogiro_fk_singularities())[0]["end"]  # doctest: +SKIP
    'fold'
    """
    rows = []
    for e in study.ends:
        d = e.diagnostics
        rows.append({"branch": e.index + 1, "end": e.end, "L0_1": e.value,
                     "det_J_FK": None if d is None else d.det_J_FK,
                     "det_J_FK_scaled": None if d is None else d.det_J_FK_scaled,
                     "det_J": None if d is None else d.det_J,
                     "pair": None if e.pair is None else e.pair + 1,
                     # L0_1 of a certified fold is proved; the determinants are evaluated at
                     # its centre in floating point, so the row as a whole is numerical
                     "evidence": "numerical"})
    return rows


def _decades(values) -> str:
    """``10^a .. 10^b (median 10^m)`` of the magnitudes of the nonzero values."""
    logs = sorted(math.log10(abs(v)) for v in values if v not in (None, 0) and math.isfinite(v))
    if not logs:
        return "-"
    return (f"1e{math.floor(logs[0])} .. 1e{math.floor(logs[-1])} "
            f"(median 1e{math.floor(logs[len(logs) // 2])})")


def _g3(v) -> str:
    return "-" if v is None else f"{v:.3g}" if isinstance(v, float) else str(v)


def _side_by_side(head_ours, ours, head_paper, paper) -> list[str]:
    n = max(len(ours), len(paper))
    ours = ours + [[""] * len(head_ours)] * (n - len(ours))
    paper = paper + [[""] * len(head_paper)] * (n - len(paper))
    wo = [max(len(h), *(len(r[k]) for r in ours)) for k, h in enumerate(head_ours)]
    wp = [max(len(h), *(len(r[k]) for r in paper)) for k, h in enumerate(head_paper)]

    def line(a, b):
        return ("  ".join(c.rjust(w) for c, w in zip(a, wo, strict=True)) + "  |  "
                + "  ".join(c.rjust(w) for c, w in zip(b, wp, strict=True))).rstrip()

    out = [line(head_ours, head_paper), line(["-" * w for w in wo], ["-" * w for w in wp])]
    out += [line(a, b) for a, b in zip(ours, paper, strict=True)]
    return out


def format_tables_III_IV(study: BranchEnds) -> str:
    """Tables III and IV of this computation beside the paper's, and their orders of magnitude.

    The paper's COGIRO data (cables, mass, tension distribution) are not published and
    sagedu's preset assumes them (:func:`sagedu.robots.cogiro`): the rows are different
    solutions, not the same ones numbered alike. What can be compared is the structure (which
    ends, how many pairs) and the orders of magnitude, which the last lines give.

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds

    Returns
    -------
    str

    Examples
    --------
    >>> print(format_tables_III_IV(cogiro_fk_singularities()))  # doctest: +SKIP
    Table III (sagedu, COGIRO preset) | paper's Table III ...
    """
    t3, t4 = table_III(study), table_IV(study)
    p3 = sorted(PAPER_TABLE_III.items())
    p4 = sorted(PAPER_TABLE_IV.items())
    lines = ["Table III: condition number of J_IK and largest Fx (N) at each branch's end",
             "  left: sagedu, COGIRO preset (assumed cable data); right: the paper (its data)"]
    lines += ["  " + s for s in _side_by_side(
        ["branch", "end", "cond J_IK", "max Fx"],
        [[str(r["branch"]), r["end"], _g3(r["cond_J_IK"]), _g3(r["max_Fx"])] for r in t3],
        ["sol", "c", "Fx^m"], [[str(k), _g3(c), _g3(f)] for k, (c, f) in p3])]
    lines.append(f"  orders of magnitude, cond J_IK: sagedu {_decades(r['cond_J_IK'] for r in t3)}"
                 f"; paper {_decades(c for _, (c, _f) in p3)}")
    lines.append(f"  orders of magnitude, max Fx: sagedu {_decades(r['max_Fx'] for r in t3)}; "
                 f"paper {_decades(f for _, (_c, f) in p3)}")
    lines += ["", "Table IV: L0^1 at each branch's end, |J_FK| and |J| there "
              "(|J| = sqrt(det(J J^T)), 8 cables)",
              "  left: sagedu; right: the paper ('-': stopped at L0^1 < 0.1)"]
    lines += ["  " + s for s in _side_by_side(
        ["branch", "end", "L0^1", "|J_FK|", "scaled", "|J|", "pair"],
        [[str(r["branch"]), r["end"], r["L0_1"][:12], _g3(r["det_J_FK"]),
          _g3(r["det_J_FK_scaled"]), _g3(r["det_J"]), _g3(r["pair"])] for r in t4],
        ["sol", "L0^1", "|J_FK|", "|J|"],
        [[str(k), *(["-"] * 3 if v is None else [f"{v[0]:.2f}", _g3(v[1]), _g3(v[2])])]
         for k, v in p4])]
    lines.append(f"  orders of magnitude, |J_FK|: sagedu {_decades(r['det_J_FK'] for r in t4)}; "
                 f"paper {_decades(v[1] for v in PAPER_TABLE_IV.values() if v)}")
    lines.append(f"  orders of magnitude, |J|: sagedu {_decades(r['det_J'] for r in t4)}; "
                 f"paper {_decades(v[2] for v in PAPER_TABLE_IV.values() if v)}")
    lines.append("  (|J_FK| in SI units, as the paper's, at the located fold; 'scaled' is "
                 "|J_FK| of the matrix scaled by the natural sizes of its rows and columns, over "
                 "Hadamard's bound: in [-1, 1], 0 at a singularity; both say 'zero' to the "
                 "accuracy of the fold's location, which is all the paper's 1e-88 to 1e-105 "
                 "say)")
    return "\n".join(lines)


def taut_and_sagging(robot: Robot, state: dict, ratio: float = 100.0) -> tuple[list, list]:
    """The cables of a state that are very taut and those that sag (paper Fig. 5: "4
    extremely taught cables while the 4 others are sagging").

    A cable is *taut* when its horizontal force is at least ``ratio`` times its weight
    (``Fx >= ratio w L0``: its sag is below about ``1 / (8 ratio)`` of its length) and
    *sagging* when ``Fx`` is below its weight (``Fx < w L0``: its sag is a sizeable part of
    its length).

    Parameters
    ----------
    robot : Robot
    state : dict
        ``L0`` and ``Fx`` (arrays of n; any further keys are ignored).
    ratio : float

    Returns
    -------
    taut, sagging : list of int
        Cable indices (from 0).

    Examples
    --------
    >>> rob = robots.cogiro()
    >>> taut_and_sagging(rob, {"L0": [10.0] * 8, "Fx": [1e5, 1e5, 1e5, 1e5, 1, 1, 1, 50]})
    ([0, 1, 2, 3], [4, 5, 6])
    """
    L0 = np.asarray(state["L0"], dtype=float)
    Fx = np.asarray(state["Fx"], dtype=float)
    weight = np.asarray(robot.mu, dtype=float) * robot.g * L0
    return (np.flatnonzero(Fx >= ratio * weight).tolist(),
            np.flatnonzero(Fx < weight).tolist())


def figure_5_branch(study: BranchEnds) -> int:
    """The branch whose end is drawn in Fig. 5 and followed in Fig. 6: a certified full FK
    singularity with as many very taut as sagging cables (four and four for COGIRO's eight,
    as the paper's singularity 2), the largest spread of ``Fx`` breaking ties.

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds

    Returns
    -------
    int
        Index into ``study.ends``.

    Raises
    ------
    NoSolutionError
        No branch of ``study`` ended at a located fold (every end's ``fold`` is None).

    Examples
    --------
    >>> figure_5_branch(cogiro_fk_singularities())  # doctest: +SKIP
    3
    """
    best, key = None, None
    for k, e in enumerate(study.ends):
        if e.fold is None:
            continue
        taut, sag = taut_and_sagging(study.robot, e.fold.state)
        n = study.robot.n
        Fx = np.asarray(e.fold.state["Fx"], dtype=float)
        score = (e.certified, e.type == "full FK",
                 -abs(len(taut) - n // 2) - abs(len(sag) - n // 2),
                 float(np.log10(Fx.max() / max(Fx.min(), 1e-300))))
        if key is None or score > key:
            best, key = k, score
    if best is None:
        raise NoSolutionError("no branch ended at a located fold")
    return best


def cond_J_IK_along(study: BranchEnds, k: int) -> tuple[np.ndarray, np.ndarray]:
    """``L0^1`` and the condition number of ``J_IK`` along branch ``k`` up to its fold
    (paper Fig. 6), the fold itself last.

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds
    k : int
        Index into ``study.ends``.

    Returns
    -------
    L0_1, cond : ndarray
        In the order of the branch (``L0^1`` decreasing for the paper's experiment).

    Examples
    --------
    >>> L0_1, cond = cond_J_IK_along(cogiro_fk_singularities(), 0)  # doctest: +SKIP
    """
    from sagedu.analyses._branch_ends import end_diagnostics

    e = study.ends[k]
    b = e.branch
    stop = b.folds[0].index if b.folds else len(b.points) - 1
    params, conds = [], []
    for j in range(stop + 1):
        params.append(float(b.parameters[j]))
        conds.append(end_diagnostics(study.robot, b.state(j)).cond_J_IK)
    if e.fold is not None and e.diagnostics is not None:
        params.append(float(e.fold.value))
        conds.append(e.diagnostics.cond_J_IK)
    return np.array(params), np.array(conds)


def cogiro_fk_study(short: bool = False, cache: bool = True) -> BranchEnds:
    """Section IV.A's experiment in full, or its short form for a notebook under CI.

    ``short=False``: :func:`cogiro_fk_singularities` (the multistart FK search, every branch).
    ``short=True``: only the FK solution at the IK pose (1, 0, 2) (the FK branch the
    experiment starts from, found in a second from that pose by :func:`sagedu.analyses.
    reduced_fk` and certified), followed through two folds at 30 digits, without the
    perturbation test, its first ``COGIRO_MAX_TUBES // 4`` steps in proved tubes: some ten
    seconds instead of minutes.

    Parameters
    ----------
    short : bool
    cache : bool
        Keep and reuse the result on disk (:mod:`sagedu.memo`).

    Returns
    -------
    BranchEnds

    Raises
    ------
    NoSolutionError
        (short) The FK solution at the IK pose could not be certified.

    Examples
    --------
    >>> study = cogiro_fk_study(short=True)  # doctest: +SKIP
    >>> study.counts()["fk_solutions"], study.ends[0].end  # doctest: +SKIP
    (1, 'fold')
    """
    if not short:
        return cogiro_fk_singularities(cache=cache)
    from sagedu.memo import cached

    return cached(_short_study) if cache else _short_study()


def _short_study():
    from sagedu.analyses._branch_ends import follow_to_ends
    from sagedu.analyses._fk_starts import reduced_fk
    from sagedu.solvers._certify import certify
    from sagedu.systems._constructors import fk_system

    rob = robots.cogiro()
    fk = fk_system(rob, list(COGIRO_L0))
    u = reduced_fk(fk, np.array([*COGIRO_POSE, 0.0, 0.0, 0.0]))
    cert = None if u is None else certify(fk, u)
    if u is None or cert is None or not cert.certified:
        raise NoSolutionError("the FK solution of COGIRO at its IK pose was not certified")
    return follow_to_ends([Solution(u, fk, cert)], "L0_1", -1, dps=30, max_folds=2,
                          perturb=False, robot=rob.replace(suspended=False),
                          max_tubes=COGIRO_MAX_TUBES // 4)


# ------------------------------------------------------------------ beyond: combined singularities


def cogiro_combined_search(short: bool = False, cache: bool = True,
                           progress: bool | Callable[[str], None] = False,
                           **options: Any) -> CombinedFKSearch:
    """The search for combined singularities along COGIRO's FK fold curves (issue 14, part 2).

    Every certified FK fold of section IV.A (:func:`cogiro_fk_study`) is a point of a curve
    of FK folds in the plane ``(L0^1, L0^2)`` (the other lengths those of :data:`COGIRO_L0`);
    :func:`sagedu.analyses.combined_search` traces each within :data:`COGIRO_COMBINED_BOX`
    and watches ``J_IK`` along it (sagedu.analyses' module docstring says what is watched and
    why ``det J_IK`` of the paper's rectangular matrix has no sign for 8 cables).

    Parameters
    ----------
    short : bool
        The FK branch of :func:`cogiro_fk_study`'s short form only (one fold, one curve):
        for a notebook under CI.
    cache : bool
        Keep and reuse the result on disk (:mod:`sagedu.memo`, keyed by the inputs and the
        package's source); an interrupted search is not kept.
    progress : bool or callable
        A tqdm bar over the folds, or ``progress(text)`` (the result is then computed
        afresh).
    **options
        Passed on to :func:`sagedu.analyses.combined_search` (``box``, ``h``, ``h_max``,
        ``max_points``, ``max_segments``...).

    Returns
    -------
    sagedu.analyses.CombinedFKSearch

    Raises
    ------
    sagedu.errors.Interrupted
        Ctrl-C: ``partial`` is the search so far.

    Examples
    --------
    >>> search = cogiro_combined_search(short=True)  # doctest: +SKIP
    >>> search.found[0]["type"], search.found[0]["ranks"]["J_IK"]  # doctest: +SKIP
    (['full FK'], 22)
    """
    from sagedu.analyses._combined import combined_search
    from sagedu.memo import cached

    study = cogiro_fk_study(short=short, cache=cache)
    options.setdefault("box", COGIRO_COMBINED_BOX)
    if cache and not progress:
        return cached(combined_search, study, list(COGIRO_L0), **options)
    return combined_search(study, list(COGIRO_L0), progress=progress, **options)
