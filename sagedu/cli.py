"""The ``sagedu`` command line.

Usage::

    sagedu robot list                         # the preset robots
    sagedu robot show marionet-crane          # a preset or a robot file, as a table
    sagedu robot show my-robot.toml --json    # ... or as JSON / TOML (a robot file)

Adding a command
----------------
A command group is a function ``add(subparsers)`` that adds its parser with
``subparsers.add_parser(...)`` and sets ``func`` (with ``set_defaults``) on every leaf to a
handler ``handler(args) -> int``; append it to :data:`COMMANDS`. Handlers print to
``sys.stdout`` and raise :class:`sagedu.SageduError` for bad input: :func:`main` turns that
into ``sagedu: error: <message>`` on stderr and exit status 2, the same as argparse's own usage
errors. Heavy imports go inside handlers so that ``sagedu --help`` stays fast.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence

from .errors import SageduError

__all__ = ["COMMANDS", "build_parser", "main"]

#: Exit status of a usage error or of a :class:`SageduError` (argparse's convention).
EXIT_USAGE = 2

Handler = Callable[[argparse.Namespace], int]


# ------------------------------------------------------------------------ robot


def _robot_list(args: argparse.Namespace) -> int:
    """Print one line per preset: its name, number of cables and description."""
    from .robots import PRESETS

    for name, factory in PRESETS.items():
        robot = factory()
        print(f"{name:<16} {robot.n} cables  {robot.description}")
    return 0


def _robot_show(args: argparse.Namespace) -> int:
    """Print a preset or a robot file as a table, JSON or TOML."""
    from .robots import load

    robot = load(args.robot)
    if args.format == "json":
        print(json.dumps(robot.to_dict(), indent=2))
    elif args.format == "toml":
        print(robot.to_toml(), end="")
    else:
        print(robot.describe())
    return 0


def _add_robot(subparsers: argparse._SubParsersAction) -> None:
    """The ``robot`` command group: ``robot list``, ``robot show``."""
    robot = subparsers.add_parser(
        "robot",
        help="inspect preset robots and robot files",
        description="Inspect the preset robots and robot files (TOML or JSON).",
    )
    robot.set_defaults(func=_needs_subcommand(robot))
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


# ------------------------------------------------------------------------ driver

#: Command groups, each a function adding its subparser (see the module docstring).
COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [_add_robot]


def _needs_subcommand(parser: argparse.ArgumentParser) -> Handler:
    """A handler for a group invoked without a command: usage on stderr, status 2."""
    def handler(args: argparse.Namespace) -> int:
        parser.print_usage(sys.stderr)
        print(f"{parser.prog}: error: a command is required", file=sys.stderr)
        return EXIT_USAGE

    return handler


def build_parser() -> argparse.ArgumentParser:
    """The ``sagedu`` argument parser with every command group of :data:`COMMANDS`."""
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="sagedu",
        description="Kinematics and singularities of cable-driven parallel robots with "
                    "sagging (Irvine) cables.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    parser.set_defaults(func=_needs_subcommand(parser))
    subparsers = parser.add_subparsers(title="commands", metavar="COMMAND")
    for add in COMMANDS:
        add(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``sagedu`` command line and return its exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        0 on success, 2 on a usage error or a :class:`sagedu.SageduError` (printed as
        ``sagedu: error: <message>`` on stderr).
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version and usage errors: return, do not exit
        if exc.code is None:
            return 0
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    try:
        return args.func(args)
    except SageduError as exc:
        print(f"{parser.prog}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
