"""``sagedu path ROBOT --pose ... --from I --to J``: can two IK solutions be joined without
crossing a singularity (:func:`sagedu.analyses.ik_path`)?"""

from __future__ import annotations

import argparse
import math
from typing import Any

from sagedu.cli._common import (
    add_json,
    add_length_limit,
    add_pose,
    add_seed,
    command,
    evidence_words,
    finite_arg,
    pose_from,
    print_json,
    reported,
)

__all__ = ["add"]


def _path(args: argparse.Namespace) -> int:
    """``sagedu path``: can two IK solutions be joined without crossing a singularity?"""
    from sagedu.analyses._paths import ik_path
    from sagedu.model.robots import load

    robot = load(args.robot)
    limit = math.inf if args.no_limit else args.max_length
    plane = None if args.plane == "none" else args.plane
    return reported(args, "sagedu path", _path_report, lambda status: ik_path(
        robot, pose_from(args.pose), args.from_, args.to, limit, seed=args.seed, plane=plane,
        spacing=args.spacing, radius=args.radius, certified=not args.fast, progress=status))


def _path_report(args: argparse.Namespace, ans: Any) -> int:
    """Print a PathAnswer (JSON or text with the path's grid nodes); the exit status."""
    if args.json:
        print_json(ans.to_dict())
    else:
        ev = getattr(ans, "evidence", None)
        print(ans.reason + ("" if ev is None else f" ({evidence_words(ev)})"))
        fo = getattr(ans, "followed", None)
        if fo:
            print(f"followed: {fo['evidence']}, {fo['tubes']} tubes, {fo['seconds']:.2f} s")
        for k, p in enumerate(ans.path):
            if p["node"]:
                print(f"  {k}: pose {' '.join(f'{v:.9g}' for v in p['pose'][:3])}, L0 "
                      f"{' '.join(f'{v:.6g}' for v in p['L0'])}, certified {p['certified']}, "
                      f"det J_IK sign {p['det_sign']:+d}")
    return 0 if ans.exists else 1


def add(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``path`` command."""
    pa = command(subparsers, "path", "can two IK solutions be joined without a singularity?",
                 "Decide whether IK solutions I and J at the pose can be joined by a path in "
                 "(pose, L0) space keeping J_IK regular: a proof that none exists when det J_IK "
                 "has opposite signs at them, else a search over a grid of poses in a plane "
                 "through the pose, then loops of poses round the cusps of the fold curves in "
                 "the grid's box (exit status 0 if a path is found, 1 if none exists or it is "
                 "undecided; the reason says which).", _path)
    add_pose(pa)
    pa.add_argument("--from", dest="from_", type=int, required=True, metavar="I",
                    help="the first IK solution, from 1 (as 'sagedu ik' numbers them)")
    pa.add_argument("--to", type=int, required=True, metavar="J", help="the second one")
    add_length_limit(pa)
    add_seed(pa, "seed of the IK search")
    pa.add_argument("--plane", choices=("x", "y", "z", "none"), default="z",
                    help="the pose coordinate kept fixed by the search for a path between "
                         "solutions with equal signs of det J_IK (default z; none: a 3-D grid "
                         "in x, y, z)")
    pa.add_argument("--spacing", type=finite_arg, default=0.1,
                    help="grid spacing of that search (m, default 0.1)")
    pa.add_argument("--radius", type=int, default=10,
                    help="the grid spans pose +- radius * spacing (default 10)")
    pa.add_argument("--fast", action="store_true",
                    help="join the path's points by the float continuation only (evidence "
                         "numerical between them), instead of following the path in proved "
                         "tubes (the default: a certified regular path)")
    add_json(pa, ": exists, reason, path (pose, L0, Fx, Fz, certified, det_J_IK), "
                 "closest_approach, extremes, region, followed (evidence, tubes, seconds)")
