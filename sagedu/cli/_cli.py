"""The ``sagedu`` command line: the parser of every command and :func:`main`.

Usage::

    sagedu robot list                         # the preset robots
    sagedu robot show marionet-crane          # a preset or a robot file, as a table
    sagedu robot show my-robot.toml --json    # ... or as JSON / TOML (a robot file)
    sagedu ik marionet-crane --pose 1.196 11.83 2 [--max-length 25] [--json]
    sagedu fk marionet-crane --L0 L1 L2 L3 L4 L5 L6 [--json]
    sagedu fold marionet-crane --pose 1.196 11.83 2 --along x [--json]
    sagedu fold cogiro --L0 L1 ... L8 --along L0_1 --direction -1 [--range LO HI] [--json]
    sagedu reproduce [--only III] [--json]    # the paper's numbers, computed
    sagedu figures [--out figures]            # the paper's Fig. 3, 4 (left), 5 and 6

Every option is checked before any computation starts (a bad value is a usage error, exit
status 2, with the reason). The long commands (ik, fk, fold, reproduce, figures) report their
progress on stderr (a line redrawn on a terminal, a line every few seconds otherwise; nothing
for the first 2 s: :class:`sagedu.presentation.Progress`); ``--quiet`` turns that off. Ctrl-C
stops any command: it prints what was complete, says "interrupted" and exits with status 130.
Every solution, fold, branch end, type and ``reproduce`` row says what backs it
(:mod:`sagedu.evidence`): an ``evidence`` key in the JSON, in words in the text.

Adding a command
----------------
Each command is a module ``sagedu/cli/_<name>.py`` with a function ``add(subparsers)`` that
adds its parser with ``subparsers.add_parser(...)`` (or :func:`sagedu.cli._common.command`)
and sets ``func`` (with ``set_defaults``) on every leaf to a handler ``handler(args) -> int``;
append its ``add`` to :data:`COMMANDS`. What the commands share (option types, the common
options, JSON, the status line) is in :mod:`sagedu.cli._common`. Handlers print to
``sys.stdout`` and raise :class:`sagedu.SageduError` for bad input: :func:`main` turns that
into ``sagedu: error: <message>`` on stderr and exit status 2, the same as argparse's own usage
errors. A long handler reports progress through :func:`sagedu.cli._common.progress` and, on
Ctrl-C, prints what it completed before letting the ``KeyboardInterrupt`` go on to
:func:`main`. Heavy imports go inside handlers so that ``sagedu --help`` stays fast.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Callable, Sequence
from typing import Any

from sagedu.cli._app import add as add_app
from sagedu.cli._combined import add as add_combined
from sagedu.cli._common import EXIT_INTERRUPTED, EXIT_USAGE, needs_subcommand
from sagedu.cli._figures import add as add_figures
from sagedu.cli._fk import add as add_fk
from sagedu.cli._fold import add as add_fold
from sagedu.cli._ik import add as add_ik
from sagedu.cli._path import add as add_path
from sagedu.cli._reproduce import add as add_reproduce
from sagedu.cli._robot import add as add_robot
from sagedu.cli._workspace import add as add_workspace
from sagedu.errors import SageduError

__all__ = ["COMMANDS", "build_parser", "main"]

#: The commands, each a function adding its subparser, in the order ``sagedu --help`` lists
#: them (see the module docstring).
COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [
    add_robot, add_ik, add_fk, add_fold, add_reproduce, add_figures, add_app, add_workspace,
    add_path, add_combined]


def build_parser() -> argparse.ArgumentParser:
    """The ``sagedu`` argument parser with every command of :data:`COMMANDS`.

    Returns
    -------
    argparse.ArgumentParser
        Each leaf command sets ``func``, its handler ``handler(args) -> int``.

    Examples
    --------
    >>> args = build_parser().parse_args(["ik", "marionet-crane", "--pose", "1.196", "11.83", "2"])
    >>> args.robot, args.pose  # the pose as written
    ('marionet-crane', ['1.196', '11.83', '2'])
    """
    from sagedu import __version__

    parser = argparse.ArgumentParser(
        prog="sagedu",
        description="Kinematics and singularities of cable-driven parallel robots with "
                    "sagging (Irvine) cables.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    parser.set_defaults(func=needs_subcommand(parser))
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
        0 on success, 2 on a usage error or a :class:`SageduError` (printed as
        ``sagedu: error: <message>`` on stderr), 130 after Ctrl-C (what was complete is
        printed first, then ``sagedu: interrupted`` on stderr). Python warnings (for example
        a :class:`sagedu.model.DegenerateRobotWarning`) are printed as
        ``sagedu: warning: <message>``.

    Examples
    --------
    >>> main(["robot", "list"])  # doctest: +ELLIPSIS
    marionet-crane   6 cables  MARIONET-CRANE, 6 cables, paper Table I; ...
    0
    >>> main(["robot", "show", "no-such-robot"])  # the message goes to stderr
    2
    """
    try:
        parser = build_parser()
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # --help, --version and usage errors: return, do not exit
            if exc.code is None:
                return 0
            return exc.code if isinstance(exc.code, int) else EXIT_USAGE
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            try:
                return args.func(args)
            except SageduError as exc:
                print(f"{parser.prog}: error: {exc}", file=sys.stderr)
                return EXIT_USAGE
    except KeyboardInterrupt:
        print("sagedu: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def _show_warning(message: Any, category: Any, filename: Any, lineno: Any, file: Any = None,
                  line: Any = None) -> None:
    print(f"sagedu: warning: {message}", file=sys.stderr)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
