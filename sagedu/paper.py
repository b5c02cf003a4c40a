"""The paper's experiments as reusable workflows, and the paper's constants.

Everything that is specific to J-P. Merlet's ICRA 2019 experiments lives here, so that the
paper table (:mod:`sagedu.reproduce`), the command line, the figures (:mod:`sagedu.figures`),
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
  pairs and partners: :mod:`sagedu.branch_ends`).

Robots come from :mod:`sagedu.robots`; the generic machinery (searches, continuation, fold
location) from :mod:`sagedu.solutions`, :mod:`sagedu.continuation` and
:mod:`sagedu.singularity`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import robots
from .cable import irvine, irvine_jacobian
from .continuation import Branch, follow_arclength
from .errors import ConvergenceError, InvalidInputError, NoSolutionError
from .kinematics import cable_geometry
from .pose import Pose
from .robot import Robot
from .singularity import Fold, locate_fold
from .solutions import Solution, SolutionSet, ik_solutions

__all__ = ["MARIONET_POSE", "MARIONET_POSE_TEXT", "COGIRO_POSE", "symmetric_solution",
           "marionet_branches", "first_fold", "up_to_fold", "cogiro_lengths", "COGIRO_L0",
           "COGIRO_L0_MIN_TENSION", "PAPER_IV_COUNTS", "cogiro_fk_singularities"]

#: The pose of section III.A.2 as the paper writes it (decimals, m), ``R = I``: what the
#: workflows compute with (a certificate is about this pose, not its float64 rounding).
MARIONET_POSE_TEXT = ("1.196", "11.83", "2")
#: The same pose in float64, MARIONET-CRANE's centre of mass (m).
MARIONET_POSE = tuple(float(v) for v in MARIONET_POSE_TEXT)
#: The pose of section IV.A: COGIRO's centre of mass (m), ``R = I``.
COGIRO_POSE = (1.0, 0.0, 2.0)
#: COGIRO's lengths at :data:`COGIRO_POSE` from :func:`cogiro_lengths` (the "normal" IK
#: solution, 8 digits), m: the start of the section IV.A experiment.
COGIRO_L0 = ("10.48902418", "9.83911826", "10.13475752", "9.68858419", "7.93285224",
             "8.41498472", "8.63657421", "8.66636277")
#: COGIRO's lengths at the same pose for another tension distribution: the minimum-norm
#: tensions of :func:`sagedu.tension.min_tension_ik` (8 digits), m.
COGIRO_L0_MIN_TENSION = ("10.48139253", "9.83962541", "10.13636335", "9.68697818",
                         "7.93266064", "8.4152374", "8.63641846", "8.96092533")
#: The paper's counts of section IV.A (50 FK solutions, 2 stops below 0.1, 7 pairs, 34
#: non-parallel singularities with a partner found), keyed as :meth:`BranchEnds.counts`.
PAPER_IV_COUNTS = {"fk_solutions": 50, "stops_below_range": 2, "pairs": 7, "non_parallel": 34,
                   "partners_found": 34, "combined": 0}


# ------------------------------------------------------------------ III.A.1


def symmetric_solution(robot: Robot, height: float = 2.0, dps: int | None = None):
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

    from .backend import MPMATH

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
                      bounds: tuple[float, float] = (1.10, 1.30)
                      ) -> tuple[SolutionSet, list[Branch]]:
    """The IK solutions of MARIONET-CRANE at the paper's pose and their branches along x_g.

    Parameters
    ----------
    max_length : float, optional
        Longest rest length allowed in the search (default: the preset's 25 m).
    seed : int
        Seed of the search (:func:`sagedu.ik_solutions`).
    h, h_max : float
        First and largest arclength step of :func:`sagedu.follow_arclength`.
    bounds : (float, float)
        Range of ``x_g`` followed, m.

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
    """
    rob = robots.marionet_crane()
    sols = ik_solutions(rob, Pose(list(MARIONET_POSE_TEXT)), max_length=max_length, seed=seed)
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
    (:func:`sagedu.solutions.default_fixed_lengths`) and returns several solutions. The one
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


def cogiro_fk_singularities(L0=COGIRO_L0, *, robot: Robot | None = None,
                            suspended: bool = False, param: str = "L0_1", direction: int = -1,
                            bounds: tuple[float, float] | None = None, dps: int = 40,
                            max_folds: int = 4, perturb: bool = True, seed: int = 0,
                            solutions=None, cache: bool = True, progress=None):
    """The experiment of section IV.A on COGIRO: every FK solution's branch to its end.

    Every FK solution at the lengths ``L0`` (the complete search, :func:`sagedu.fk_search`,
    unless ``solutions`` are given) is followed as ``L0_1`` decreases, the other lengths fixed
    (:func:`sagedu.branch_ends.follow_to_ends`): each branch ends at a fold (located to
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
        solutions are those of the suspended model either way.
    param, direction, bounds, dps, max_folds, perturb, seed :
        As :func:`sagedu.branch_ends.follow_to_ends` (the paper: ``L0_1``, decreasing, down
        to 0.1).
    solutions : sequence of Solution, optional
        The starting FK solutions (default: the search's).
    cache : bool
        Keep and reuse the results on disk (:mod:`sagedu.memo`; ``SAGEDU_MEMO=0`` turns it
        off everywhere). A ``progress`` callback does not pickle: with one, the following is
        computed afresh (the search is still cached).
    progress : callable, optional
        ``progress(k, total, text)`` (see :func:`sagedu.branch_ends.follow_to_ends`).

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
    from dataclasses import replace

    from .branch_ends import follow_to_ends
    from .memo import cached
    from .search import fk_search

    rob = robots.cogiro() if robot is None else robot
    if solutions is None:
        solutions = cached(fk_search, rob, list(L0)) if cache else fk_search(rob, list(L0))
    follow_robot = rob if suspended else replace(rob, suspended=False)
    options: dict[str, Any] = {"dps": dps, "max_folds": max_folds, "perturb": perturb, "seed": seed,
               "robot": follow_robot}
    if cache and progress is None:
        return cached(follow_to_ends, solutions, param, direction, bounds, **options)
    return follow_to_ends(solutions, param, direction, bounds, progress=progress, **options)
