"""``sagedu fk ROBOT --L0 ...``: the FK solutions found at given lengths, by the multistart search
(:func:`sagedu.analyses.fk_search`, paper section IV), each certified."""

from __future__ import annotations

import argparse

from sagedu.cli._common import (
    add_budget,
    add_json,
    add_lengths,
    add_seed,
    command,
    count_arg,
    flag,
)
from sagedu.cli._search_report import run_search

__all__ = ["add", "ABOVE_ANCHORS_HELP"]

#: ``--above-anchors``, shared with ``fold --L0`` (the same search domain).
ABOVE_ANCHORS_HELP = ("also the solutions with an attachment above its anchor (outside the "
                      "suspended model of paper section II, where the equations still hold)")


def _fk(args: argparse.Namespace) -> int:
    """All FK solutions at given lengths: the multistart search (:func:`sagedu.fk_search`)."""
    from sagedu.analyses._fk_search import fk_search
    from sagedu.model.robots import load

    robot = load(args.robot)
    hop = "auto" if args.hop is None else args.hop
    return run_search(args, robot, "FK", lambda cb: fk_search(
        robot, args.L0, seed=args.seed, max_starts=args.max_starts, time_limit=args.time_limit,
        hop=hop, workers=args.workers, scheduler=args.scheduler, progress=cb,
        above_anchors=args.above_anchors))


def add(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``fk`` command."""
    fk = command(subparsers, "fk", "all FK solutions at given cable lengths",
                 "Search the FK solutions (pose, Fx, Fz, alpha) at given lengths L0; each is "
                 "certified (roots where J_FK is singular are reported apart, with their "
                 "ranks).", _fk)
    add_lengths(fk)
    add_seed(fk, "seed of the random starts: the same seed and number of starts give the same "
                 "solutions, in this process or on Dask (default 0)")
    add_budget(fk, 100_000, "try at most N starts (default 100000; the search stops earlier "
                            "when its completeness estimate says nothing is missing: "
                            "Good-Turing coverage and Chao1, see sagedu.analyses)")
    # three states: auto (neither flag), always (--hop), never (--no-hop)
    fk.add_argument("--hop", action=argparse.BooleanOptionalAction, default=None,
                    help="follow the solutions' branches through their folds back to the "
                         "lengths (branch hopping finds solutions random starts miss): --hop "
                         "always, from every solution (about a minute per solution on COGIRO); "
                         "--no-hop never; by default only when the starts leave doubt "
                         "(stopped by a limit, or a solution reached once)")
    flag(fk, "--above-anchors", help=ABOVE_ANCHORS_HELP)
    where = fk.add_mutually_exclusive_group()
    where.add_argument("--workers", type=count_arg, default=None, metavar="N",
                       help="run the starts on a Dask LocalCluster of N worker processes on "
                            "127.0.0.1 (default: in this process)")
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run the starts on an existing Dask cluster, e.g. "
                            "tcp://127.0.0.1:8786")
    add_json(fk, " (solutions with their stability, hits and first_found, starts, seconds, "
                 "coverage, estimated_total, why it stopped)")
