"""``sagedu robot list`` and ``sagedu robot show``: the preset robots and robot files."""

from __future__ import annotations

import argparse
import json

from sagedu.cli._common import needs_subcommand

__all__ = ["add"]


def _robot_list(args: argparse.Namespace) -> int:
    """Print one line per preset: its name, number of cables and description."""
    from sagedu.model.robots import PRESETS

    for name, factory in PRESETS.items():
        robot = factory()
        print(f"{name:<16} {robot.n} cables  {robot.description}")
    return 0


def _robot_show(args: argparse.Namespace) -> int:
    """Print a preset or a robot file as a table, JSON or TOML."""
    from sagedu.model.robots import load

    robot = load(args.robot)
    if args.format == "json":
        print(json.dumps(robot.to_dict(), indent=2))
    elif args.format == "toml":
        print(robot.to_toml(), end="")
    else:
        print(robot.describe())
    return 0


def add(subparsers: argparse._SubParsersAction) -> None:
    """The ``robot`` command group: ``robot list``, ``robot show``."""
    robot = subparsers.add_parser(
        "robot",
        help="inspect preset robots and robot files",
        description="Inspect the preset robots and robot files (TOML or JSON).",
    )
    robot.set_defaults(func=needs_subcommand(robot))
    sub = robot.add_subparsers(title="robot commands", metavar="COMMAND")

    lst = sub.add_parser("list", help="list the preset robots",
                         description="List the preset robots shipped with sagedu.")
    lst.set_defaults(func=_robot_list)

    show = sub.add_parser(
        "show",
        help="show a preset robot or a robot file",
        description="Show a preset robot (see 'sagedu robot list') or a robot file as a "
                    "table, or as JSON or TOML in the robot file format.",
    )
    show.add_argument("robot", metavar="PRESET|FILE",
                      help="a preset name (e.g. marionet-crane) or a .toml/.json robot file")
    fmt = show.add_mutually_exclusive_group()
    fmt.add_argument("--json", dest="format", action="store_const", const="json",
                     help="print the robot as JSON (same keys as a robot file)")
    fmt.add_argument("--toml", dest="format", action="store_const", const="toml",
                     help="print the robot as a TOML robot file")
    show.set_defaults(func=_robot_show, format="table")
