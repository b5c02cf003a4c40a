"""Every number of the paper that sagedu reproduces, computed from scratch.

:func:`reproduce` returns rows ``(id, quantity, paper, computed, agrees, note)``; the ids are
stable (the CLI's ``sagedu reproduce --json`` prints them):

=========================  ===============================================================
``III.A.1.rank_J``         symmetric 6-cable robot at its symmetric pose: rank of J (paper 3)
``III.A.1.rank_J_IK``      ... rank of J_IK (paper 15 of 18)
``III.A.2.ik_solutions``   MARIONET-CRANE at (1.196, 11.83, 2), R = I: IK solutions with
                           L0 <= 25 m (paper 2)
``III.A.2.fold_x``         x_g of the fold where those two branches meet (paper
                           1.1989510436242703461)
``III.A.2.fold_det_J``     |J| at the fold (paper 0.08538)
``III.A.2.fold_min_Fx``    lowest Fx at the fold (paper 1.1115666)
``III.A.2.fold_type``      singularity type at the fold (paper: full IK singularity)
``IV.A.L0_1``              COGIRO: L0 of cable 1 from the IK at (1, 0, 2) (paper 10.48214993)
``IV.A.fk_solutions``      COGIRO: FK solutions at those lengths (paper 50)
=========================  ===============================================================

How close a number must be, and why, is in each row's note. The cable and mass data of
MARIONET-CRANE are not in the paper (see its robot file); those of COGIRO are assumptions, so
section IV's numbers are reported, not expected to agree.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import asdict, dataclass

import mpmath
import numpy as np

from . import robots
from .continuation import Branch, follow_arclength
from .errors import ConvergenceError, InvalidInputError
from .pose import Pose
from .singularity import Fold, classify, locate_fold
from .solutions import fk_solutions, ik_solutions

__all__ = ["Row", "reproduce", "SECTIONS", "symmetric_solution", "marionet_branches",
           "MARIONET_POSE", "PAPER"]

MARIONET_POSE = (1.196, 11.83, 2.0)
#: The paper's numbers, as printed.
PAPER = {
    "III.A.1.rank_J": 3,
    "III.A.1.rank_J_IK": 15,
    "III.A.2.ik_solutions": 2,
    "III.A.2.fold_x": "1.1989510436242703461",
    "III.A.2.fold_det_J": 0.08538,
    "III.A.2.fold_min_Fx": 1.1115666,
    "III.A.2.fold_type": "full IK",
    "IV.A.L0_1": 10.48214993,
    "IV.A.fk_solutions": 50,
}
SECTIONS = ("III.A.1", "III.A.2", "IV.A")


@dataclass(frozen=True)
class Row:
    id: str
    quantity: str
    paper: object
    computed: object
    agrees: bool
    note: str

    def to_dict(self) -> dict:
        return asdict(self)


# ------------------------------------------------------------------ III.A.1


def symmetric_solution(robot, height: float = 2.0):
    """The equal-tension IK solution of the symmetric robot at its symmetric pose.

    At ``(0, 0, height)``, ``R = I``, symmetry gives every cable the same forces; the static
    equations (eq. 4) then reduce to ``6 Fz = -m g`` and the moments vanish for any ``Fx``, so
    each cable solves eq. 2 for ``(Fx, L0)`` with ``Fz = -m g / 6``. Newton on the full IK
    system cannot be used here: ``J_IK`` is singular at this pose, which is the point.

    Returns ``(pose, L0, Fx, Fz)`` as float arrays.
    """
    from .cable import irvine, irvine_jacobian
    from .kinematics import cable_geometry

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
    return pose, L0, Fx, Fz


def _rows_III_A_1() -> list[Row]:
    rob = robots.symmetric_six()
    pose, L0, Fx, Fz = symmetric_solution(rob)
    with mpmath.workdps(30):
        c = classify(rob, pose, L0, Fx, Fz)
    note = (f"symmetric_six() defaults (dimensions not in the paper); ranks of the scaled "
            f"matrices at relative tolerance {c.tol:g}, same decision at 60 digits: "
            f"{c.confirmed}; type: {c.type}")
    return [
        Row("III.A.1.rank_J", "rank J at the symmetric pose", PAPER["III.A.1.rank_J"],
            c.rank_J, c.rank_J == 3, note),
        Row("III.A.1.rank_J_IK", "rank J_IK (18 x 18) at the symmetric pose",
            PAPER["III.A.1.rank_J_IK"], c.rank_J_IK, c.rank_J_IK == 15, note),
    ]


# ------------------------------------------------------------------ III.A.2


def marionet_branches(max_length: float | None = None, seed: int = 0, h: float = 0.005,
                      h_max: float = 0.02, bounds=(1.10, 1.30)) -> tuple[list, list[Branch]]:
    """The IK solutions of MARIONET-CRANE at the paper's pose and their branches along x.

    Returns ``(solutions, branches)``; each branch is followed by pseudo-arclength through its
    first fold and back (paper Fig. 3 and 4).
    """
    rob = robots.marionet_crane()
    sols = ik_solutions(rob, Pose(list(MARIONET_POSE)), max_length=max_length, seed=seed)
    branches = [follow_arclength(s.system, s.u, "x", h=h, h_max=h_max, max_folds=1,
                                 bounds=bounds) for s in sols]
    return sols, branches


def first_fold(branch: Branch, dps: int = 40) -> Fold:
    """Locate and certify the first fold of a branch (:func:`sagedu.locate_fold`)."""
    if not branch.folds:
        raise InvalidInputError(f"the branch never folds in {branch.parameter} within the "
                                f"range followed ({branch.stopped})")
    k = branch.folds[0].index
    return locate_fold(branch.system_at(k), branch.points[k].u, branch.parameter, dps=dps)


def _rows_III_A_2(dps: int = 40) -> list[Row]:
    sols, branches = marionet_branches()
    rows = [Row("III.A.2.ik_solutions", "IK solutions with L0 <= 25 m at (1.196, 11.83, 2)",
                PAPER["III.A.2.ik_solutions"], len(sols), len(sols) == 2,
                f"seeded search, {sols.starts} starts, stopped: {sols.stopped}; each solution "
                "certified (Kantorovich)")]
    folds = [first_fold(b, dps) for b in branches if b.folds]
    if not folds:
        rows.append(Row("III.A.2.fold_x", "x_g of the fold", PAPER["III.A.2.fold_x"],
                        None, False, "no branch folded"))
        return rows
    f = folds[0]
    same = all(abs(g.value - f.value) <= g.radius + f.radius for g in folds[1:])
    paper_x = mpmath.mpf(PAPER["III.A.2.fold_x"])
    diff = float(abs(f.value - paper_x))
    rows.append(Row(
        "III.A.2.fold_x", "x_g at the fold (m)", PAPER["III.A.2.fold_x"], f.value_string,
        diff <= 1e-13 and f.certified,
        f"{f.digits} digits certified (Moore-Spence, Kantorovich, radius {f.radius:.1e}); the "
        f"paper's determinant system agrees: {f.agree}; both branches fold at the same point: "
        f"{same}; |computed - paper| = {diff:.1e} (must be <= 1e-13: the paper's last digits "
        "are float noise, and the preset cable data were fitted to the paper)"))
    c = f.classification
    rows.append(Row("III.A.2.fold_det_J", "|J| at the fold", PAPER["III.A.2.fold_det_J"],
                    round(c.det_J, 6), abs(c.det_J - 0.08538) < 5e-5,
                    "the paper prints 4 significant digits: agreement to 5e-5"))
    mfx = float(np.min(f.state["Fx"]))
    rows.append(Row("III.A.2.fold_min_Fx", "lowest Fx at the fold (N)",
                    PAPER["III.A.2.fold_min_Fx"], round(mfx, 6),
                    abs(mfx - 1.1115666) < 5e-7,
                    "reported as computed, not tuned: the preset cable data (fitted to the "
                    "fold location) give about 1.11170, 1e-4 relative from the paper's value"))
    rows.append(Row("III.A.2.fold_type", "singularity type at the fold",
                    PAPER["III.A.2.fold_type"], c.type, c.type == "full IK", c.summary()))
    return rows


# ------------------------------------------------------------------ IV.A


def _rows_IV_A(time_limit: float = 120.0) -> list[Row]:
    rob = robots.cogiro()
    sols = ik_solutions(rob, Pose([1.0, 0.0, 2.0]), max_length=math.inf, patience=40)
    if not len(sols):
        return [Row("IV.A.L0_1", "COGIRO L0_1 from the IK at (1, 0, 2)",
                    PAPER["IV.A.L0_1"], None, False, "no IK solution found")]
    normal = min(sols, key=lambda s: float(np.max(s.L0)))
    L0 = normal.L0
    rows = [Row("IV.A.L0_1", "COGIRO L0_1 from the IK at (1, 0, 2) (m)", PAPER["IV.A.L0_1"],
                round(float(L0[0]), 8), False,
                "not expected to agree: the paper's cable data, mass and tension distribution "
                "are unknown; sagedu assumes the MARIONET cable, 100 kg, and fixes the lengths "
                "of cables 7 and 8 (sagedu.solutions.default_fixed_lengths)")]
    fk = fk_solutions(rob, L0, time_limit=time_limit)
    rows.append(Row("IV.A.fk_solutions", "COGIRO FK solutions at those lengths",
                    PAPER["IV.A.fk_solutions"], len(fk), False,
                    f"{fk.starts} starts in {fk.seconds:.0f} s, stopped: {fk.stopped}; "
                    "different data, so a different count is expected"))
    return rows


#: What each section computes (progress reports).
_SECTION_WORK = {
    "III.A.1": "ranks at the symmetric pose of symmetric-six",
    "III.A.2": "MARIONET-CRANE: IK search, both branches along x, the fold to 40 digits",
    "IV.A": "COGIRO: IK at (1, 0, 2), then the FK search at its lengths (up to 120 s)",
}


def reproduce(only: str | None = None, dps: int = 40, progress=False) -> list[Row]:
    """Compute the rows of the sections asked (``"III"``, ``"III.A.2"``, ``"IV"`` ...).

    Parameters
    ----------
    only : str, optional
        A section or a prefix of one (:data:`SECTIONS`).
    dps : int
        Digits of the fold of section III.A.2.
    progress : bool or callable
        True: a line on stderr after each section; a callable: called with a status string
        (rows done of rows, the section running) before and after each section.

    Raises
    ------
    sagedu.errors.Interrupted
        On Ctrl-C; its ``partial`` is the list of the rows of the sections completed.
    """
    from .errors import Interrupted

    wanted = [s for s in SECTIONS if only is None or s.startswith(only)]
    if not wanted:
        raise InvalidInputError(f"unknown section {only!r}; sections are "
                                f"{', '.join(SECTIONS)} (or a prefix such as III)")
    total = sum(1 for k in PAPER if any(k.startswith(s + ".") for s in wanted))
    report = progress if callable(progress) else None
    rows: list[Row] = []
    try:
        for s in wanted:
            t0 = time.perf_counter()
            if report is not None:
                report(f"{len(rows)} of {total} rows done; section {s}: {_SECTION_WORK[s]}")
            if s == "III.A.1":
                rows += _rows_III_A_1()
            elif s == "III.A.2":
                rows += _rows_III_A_2(dps)
            elif s == "IV.A":
                rows += _rows_IV_A()
            if progress is True:
                print(f"[{s}: {len(rows)} of {total} rows, {time.perf_counter() - t0:.1f} s]",
                      file=sys.stderr)
            if report is not None:
                report(f"{len(rows)} of {total} rows done")
    except KeyboardInterrupt as exc:
        raise Interrupted(rows, "reproduce") from exc
    return rows


def format_table(rows: list[Row]) -> str:
    """A plain-text table of the rows."""
    head = ("id", "paper", "computed", "agrees")
    data = [(r.id, str(r.paper), str(r.computed), "yes" if r.agrees else "no") for r in rows]
    widths = [max(len(h), *(len(d[k]) for d in data)) for k, h in enumerate(head)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    for r, d in zip(rows, data, strict=True):
        lines.append("  ".join(c.ljust(w) for c, w in zip(d, widths, strict=True)))
        lines.append("    " + r.note)
    return "\n".join(lines)


# ------------------------------------------------------------------ figures


def _up_to_fold(b: Branch) -> slice:
    """The points of a branch from its start to its first fold (one branch of the paper's
    figures; past the fold the path runs back along the other one)."""
    return slice(0, b.folds[0].index + 1 if b.folds else len(b.points))


def figure_3(branches: list[Branch], path=None):
    """Paper Fig. 3: det J_IK on both branches (left) and det J (right) against x_g."""
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for k, b in enumerate(branches):
        sl = _up_to_fold(b)
        a1.plot(b.parameters[sl], b.dets[sl], ".-", ms=3, label=f"branch of IK solution {k + 1}")
        a2.plot(b.parameters[sl], b.det_Js[sl], ".-", ms=3,
                label=f"branch of IK solution {k + 1}")
    for a in (a1, a2):
        a.set_xlabel("$x_g$ (m)")
        a.legend()
        a.grid(alpha=0.3)
    a1.axhline(0, color="k", lw=0.5)
    a1.set_ylabel(r"$|\mathbf{J}_{IK}|$")
    a2.set_ylabel(r"$|\mathbf{J}|$")
    a1.set_title("det J_IK: the two branches meet where it vanishes")
    a2.set_title("det J: not zero at the fold")
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def figure_4(branches: list[Branch], path=None):
    """Paper Fig. 4 (left): L0 of cable 1 on both branches against x_g."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    for k, b in enumerate(branches):
        sl = _up_to_fold(b)
        ax.plot(b.parameters[sl], b.values("L0_1")[sl], ".-", ms=3,
                label=f"branch of IK solution {k + 1}")
    ax.set_xlabel("$x_g$ (m)")
    ax.set_ylabel("$L_0^1$ (m)")
    ax.set_title("the two IK branches meet at the fold")
    ax.grid(alpha=0.3)
    ax.legend()
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def figures(out_dir) -> list:
    """Regenerate the paper's figures that sagedu reproduces into ``out_dir``."""
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg", force=False)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    _, branches = marionet_branches()
    paths = [out / "fig3_det_JIK_det_J.png", out / "fig4_L0_1_branches.png"]
    figure_3(branches, paths[0])
    figure_4(branches, paths[1])
    return paths
