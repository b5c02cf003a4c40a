"""``sagedu ik ROBOT --pose ...``: every IK solution found at a pose, each certified
(Kantorovich, paper section III), the singular ones apart with their ranks."""

from __future__ import annotations

import argparse
import math

from sagedu.cli._common import (
    COORDS,
    add_budget,
    add_json,
    add_length_limit,
    add_pose,
    add_seed,
    command,
    pose_from,
)
from sagedu.cli._search_report import run_search

__all__ = ["add"]


def _ik(args: argparse.Namespace) -> int:
    """All IK solutions found at a pose."""
    from sagedu.analyses._ik_search import ik_solutions
    from sagedu.model.robots import load

    robot = load(args.robot)
    pose = pose_from(args.pose)
    max_length = math.inf if args.no_limit else args.max_length
    return run_search(args, robot, "IK", lambda cb: ik_solutions(
        robot, pose, max_length=max_length, seed=args.seed, free=tuple(args.free or ()),
        max_starts=args.max_starts, time_limit=args.time_limit, progress=cb), f" at {pose}")


def add(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``ik`` command."""
    ik = command(subparsers, "ik", "all IK solutions at a pose",
                 "Search the IK solutions (L0, Fx, Fz) at a pose; each is certified by the "
                 "Kantorovich theorem. Roots where J_IK is singular (not isolated, as at the "
                 "symmetric pose of the paper's section III.A.1) cannot be certified: they are "
                 "reported apart, with the ranks of J and J_IK.", _ik)
    add_pose(ik)
    add_length_limit(ik)
    ik.add_argument("--free", nargs="*", choices=COORDS,
                    help="pose coordinates that become unknowns (robots with < 6 cables)")
    add_seed(ik, "seed of the random starts (the search is reproducible; default 0)")
    add_budget(ik, 2000, "try at most N starts (default 2000; the search stops earlier after "
                         "150 starts in a row that find nothing new)")
    add_json(ik, " (solutions and singular solutions, each with its stability, starts, "
                 "seconds, why it stopped)")
