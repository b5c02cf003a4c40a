"""The ``sagedu`` command line.

Usage::

    sagedu robot list                         # the preset robots
    sagedu robot show marionet-crane          # a preset or a robot file, as a table
    sagedu robot show my-robot.toml --json    # ... or as JSON / TOML (a robot file)
    sagedu ik marionet-crane --pose 1.196 11.83 2 [--max-length 25] [--json]
    sagedu fk marionet-crane --L0 L1 L2 L3 L4 L5 L6 [--json]
    sagedu fold marionet-crane --pose 1.196 11.83 2 --along x [--json]
    sagedu reproduce [--only III] [--json]    # the paper's numbers, computed
    sagedu figures [--out figures]            # the paper's Fig. 3 and 4 (left)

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


# ------------------------------------------------------------------------ ik, fk


def _decimal(text: str) -> str:
    """A number on the command line, kept as its text: a pose is used as written (its
    float64 rounding is not the pose of a high-precision certificate)."""
    from decimal import Decimal, InvalidOperation

    try:
        ok = Decimal(text).is_finite()
    except InvalidOperation:
        ok = False
    if not ok:
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
    return text


def _pose_from(values: list[str]):
    from .errors import InvalidInputError
    from .pose import Pose

    if len(values) not in (3, 6):
        raise InvalidInputError("--pose takes X Y Z or X Y Z ROLL PITCH YAW (radians)")
    return Pose(values[:3], values[3:] if len(values) == 6 else None)


def _print_json(obj) -> None:
    print(json.dumps(obj, indent=2, default=_json_default))


def _json_default(o):
    import numpy as np

    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    return str(o)


def _solutions_table(sols, kind: str) -> str:
    lines = []
    for k, s in enumerate(sols, start=1):
        st = s.state
        c = s.certificate
        lines.append(f"solution {k}: certified {c.certified} (h = {c.h:.2e}, radius "
                     f"{c.existence_radius:.1e}, {c.digits} digits)")
        if kind == "FK":
            q = st["pose"]
            lines.append("  pose x y z roll pitch yaw: " + " ".join(f"{v:.10g}" for v in q))
        lines.append("  L0: " + " ".join(f"{v:.10g}" for v in st["L0"]))
        lines.append("  Fx: " + " ".join(f"{v:.6g}" for v in st["Fx"]))
        lines.append("  Fz: " + " ".join(f"{v:.6g}" for v in st["Fz"]))
    return "\n".join(lines)


def _ik(args: argparse.Namespace) -> int:
    """All IK solutions found at a pose."""
    import math

    from .robots import load
    from .solutions import ik_solutions

    robot = load(args.robot)
    pose = _pose_from(args.pose)
    max_length = args.max_length
    sols = ik_solutions(robot, pose, max_length=math.inf if args.no_limit else max_length,
                        seed=args.seed, free=tuple(args.free or ()), progress=not args.json)
    return _report(args, robot, sols, "IK", f" at {pose}")


def _report(args: argparse.Namespace, robot, sols, kind: str, where: str = "") -> int:
    """Print a search's solutions as JSON (``--json``) or as a table."""
    if args.json:
        _print_json({"robot": robot.name, "solutions": [s.to_dict() for s in sols],
                     "starts": sols.starts, "seconds": sols.seconds, "stopped": sols.stopped})
    else:
        print(f"{robot.name}: {len(sols)} {kind} solution(s){where} ({sols.starts} starts, "
              f"{sols.seconds:.1f} s; stopped: {sols.stopped})")
        print(_solutions_table(sols, kind))
    return 0


def _fk(args: argparse.Namespace) -> int:
    """All FK solutions found at given lengths."""
    from .robots import load
    from .solutions import fk_solutions

    robot = load(args.robot)
    sols = fk_solutions(robot, args.L0, seed=args.seed, max_starts=args.max_starts,
                        time_limit=args.time_limit, progress=not args.json)
    return _report(args, robot, sols, "FK")


def _add_ik_fk(subparsers: argparse._SubParsersAction) -> None:
    ik = subparsers.add_parser(
        "ik", help="all IK solutions at a pose",
        description="Search the IK solutions (L0, Fx, Fz) at a pose; each is certified by "
                    "the Kantorovich theorem. ROBOT is a preset or a robot file.")
    ik.add_argument("robot", metavar="ROBOT")
    ik.add_argument("--pose", nargs="+", type=_decimal, required=True, metavar="V",
                    help="X Y Z [ROLL PITCH YAW]: centre of mass (m), angles (rad)")
    ik.add_argument("--max-length", type=float, default=None,
                    help="keep solutions with every L0 <= M (default: the robot's limit)")
    ik.add_argument("--no-limit", action="store_true", help="ignore any length limit")
    ik.add_argument("--free", nargs="*", choices=["x", "y", "z", "roll", "pitch", "yaw"],
                    help="pose coordinates that become unknowns (robots with < 6 cables)")
    ik.add_argument("--seed", type=int, default=0)
    ik.add_argument("--json", action="store_true", help="print one JSON object")
    ik.set_defaults(func=_ik)

    fk = subparsers.add_parser(
        "fk", help="all FK solutions at given cable lengths",
        description="Search the FK solutions (pose, Fx, Fz, alpha) at given lengths L0; each "
                    "is certified. ROBOT is a preset or a robot file.")
    fk.add_argument("robot", metavar="ROBOT")
    fk.add_argument("--L0", nargs="+", type=_decimal, required=True, metavar="L",
                    help="one unstretched length per cable (m)")
    fk.add_argument("--seed", type=int, default=0)
    fk.add_argument("--max-starts", type=int, default=400)
    fk.add_argument("--time-limit", type=float, default=None, help="seconds")
    fk.add_argument("--json", action="store_true", help="print one JSON object")
    fk.set_defaults(func=_fk)


# ------------------------------------------------------------------------ fold


def _fold(args: argparse.Namespace) -> int:
    """Follow each IK branch along a pose coordinate and locate its first fold."""
    import math

    from .continuation import follow_arclength
    from .errors import NoSolutionError
    from .robots import load
    from .singularity import locate_fold
    from .solutions import ik_solutions

    robot = load(args.robot)
    pose = _pose_from(args.pose)
    sols = ik_solutions(robot, pose, max_length=math.inf if args.no_limit else args.max_length,
                        seed=args.seed)
    if not len(sols):
        raise NoSolutionError(f"no IK solution at {pose} ({sols.starts} starts): nothing to "
                              "follow")
    c = pose.coordinates[["x", "y", "z", "roll", "pitch", "yaw"].index(args.along)]
    lo, hi = args.range if args.range else (c - 1.0, c + 1.0)
    folds, missing = [], []
    for k, s in enumerate(sols, start=1):
        b = follow_arclength(s.system, s.u, args.along, direction=args.direction, h=args.step,
                             max_folds=1, bounds=(lo, hi))
        if not b.folds:
            missing.append(f"branch {k}: no fold of {args.along} in [{lo:g}, {hi:g}] "
                           f"({b.stopped})")
            continue
        i = b.folds[0].index
        f = locate_fold(b.system_at(i), b.points[i].u, args.along, dps=args.dps)
        folds.append(f.to_dict(branch=k))
    if args.json:
        _print_json({"robot": robot.name, "folds": folds, "no_fold": missing})
    else:
        for f in folds:
            print(f"branch {f['branch']}: fold at {f['parameter']} = {f['value']} "
                  f"({f['digits']} digits, certified {f['certified']}, radius "
                  f"{f['radius']:.1e}); type {f['type']}, det J = {f['det_J']:.6g}, "
                  f"min Fx = {f['min_Fx']:.6g}")
    for m in missing:
        print(f"sagedu: {m}", file=sys.stderr)
    return 1 if missing else 0


def _add_fold(subparsers: argparse._SubParsersAction) -> None:
    fold = subparsers.add_parser(
        "fold", help="locate and certify where IK branches meet",
        description="From each IK solution at the pose, follow its branch along one pose "
                    "coordinate (pseudo-arclength), locate the first fold to many digits "
                    "(Moore-Spence and the paper's determinant system), certify it "
                    "(Kantorovich) and classify it. Exit status 1 if a branch does not fold "
                    "within the range.")
    fold.add_argument("robot", metavar="ROBOT")
    fold.add_argument("--pose", nargs="+", type=_decimal, required=True, metavar="V",
                      help="X Y Z [ROLL PITCH YAW]")
    fold.add_argument("--along", required=True,
                      choices=["x", "y", "z", "roll", "pitch", "yaw"],
                      help="the pose coordinate that moves")
    fold.add_argument("--max-length", type=float, default=None)
    fold.add_argument("--no-limit", action="store_true", help="ignore any length limit")
    fold.add_argument("--range", nargs=2, type=float, metavar=("LO", "HI"),
                      help="range of the coordinate to explore (default: +-1 around the pose)")
    fold.add_argument("--direction", type=int, choices=[1, -1], default=1)
    fold.add_argument("--step", type=float, default=0.01, help="initial arclength step")
    fold.add_argument("--dps", type=int, default=40, help="digits of the fold location")
    fold.add_argument("--seed", type=int, default=0)
    fold.add_argument("--json", action="store_true")
    fold.set_defaults(func=_fold)


# ------------------------------------------------------------------------ reproduce


def _reproduce(args: argparse.Namespace) -> int:
    from .reproduce import format_table, reproduce

    rows = reproduce(only=args.only, dps=args.dps)
    if args.json:
        _print_json({"rows": [r.to_dict() for r in rows]})
    else:
        print(format_table(rows))
    return 0


def _figures(args: argparse.Namespace) -> int:
    from .figures import figures

    for p in figures(args.out):
        print(p)
    return 0


def _add_reproduce(subparsers: argparse._SubParsersAction) -> None:
    rep = subparsers.add_parser(
        "reproduce", help="compute the paper's numbers and compare",
        description="Compute every number of the paper that sagedu reproduces and print a "
                    "table (id, paper, computed, agreement, note). Ids are stable: see "
                    "sagedu.reproduce.")
    rep.add_argument("--only", metavar="SECTION",
                     help="a section or prefix: III, III.A.1, III.A.2, IV, IV.A")
    rep.add_argument("--dps", type=int, default=40,
                     help="digits of the section III computations (default 40)")
    rep.add_argument("--json", action="store_true")
    rep.set_defaults(func=_reproduce)
    fig = subparsers.add_parser(
        "figures", help="regenerate the paper's figures",
        description="Regenerate the paper's figures that sagedu reproduces (Fig. 3, Fig. 4 "
                    "left) as PNG files.")
    fig.add_argument("--out", default="figures", help="output folder (default: figures)")
    fig.set_defaults(func=_figures)


# ------------------------------------------------------------------------ driver

#: Command groups, each a function adding its subparser (see the module docstring).
COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [
    _add_robot, _add_ik_fk, _add_fold, _add_reproduce]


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
