"""The ``sagedu`` command line.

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
for the first 2 s); ``--quiet`` turns that off. Ctrl-C stops any command: it prints what was
complete, says "interrupted" and exits with status 130.

Adding a command
----------------
A command group is a function ``add(subparsers)`` that adds its parser with
``subparsers.add_parser(...)`` and sets ``func`` (with ``set_defaults``) on every leaf to a
handler ``handler(args) -> int``; append it to :data:`COMMANDS`. Handlers print to
``sys.stdout`` and raise :class:`sagedu.SageduError` for bad input: :func:`main` turns that
into ``sagedu: error: <message>`` on stderr and exit status 2, the same as argparse's own usage
errors. A long handler reports progress through :func:`_progress` and, on Ctrl-C, prints what
it completed before letting the ``KeyboardInterrupt`` go on to :func:`main`. Heavy imports go
inside handlers so that ``sagedu --help`` stays fast.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from collections.abc import Callable, Sequence

from sagedu.errors import SageduError

__all__ = ["COMMANDS", "build_parser", "main"]

#: Exit status of a usage error or of a :class:`SageduError` (argparse's convention).
EXIT_USAGE = 2
#: Exit status after Ctrl-C (128 + SIGINT, the shell's convention).
EXIT_INTERRUPTED = 130

#: Digits accepted by ``fold --dps``: below 20 mpmath adds nothing to the float64 Newton
#: (16 digits) that starts it; above 100 the run time grows fast (30 s at 100 digits, 460 s
#: at 5000 on the test machine) and nothing beyond 100 is tested.
DPS_RANGE = (20, 100)

_COORDS = ["x", "y", "z", "roll", "pitch", "yaw"]


# ------------------------------------------------------------------ option types
# argparse calls these on the strings given; ArgumentTypeError becomes
# "sagedu CMD: error: argument --opt: <message>", exit status 2, before anything runs


def _finite(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r}: a finite number is required")
    return v


def _positive(text: str) -> float:
    v = _finite(text)
    if v <= 0:
        raise argparse.ArgumentTypeError(f"{text!r}: must be > 0")
    return v


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None


def _count(text: str) -> int:
    v = _integer(text)
    if v < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: must be >= 1")
    return v


def _seed(text: str) -> int:
    v = _integer(text)
    if v < 0:
        raise argparse.ArgumentTypeError(f"{text!r}: seeds are integers >= 0")
    return v


def _dps(text: str) -> int:
    v = _integer(text)
    lo, hi = DPS_RANGE
    if not lo <= v <= hi:
        raise argparse.ArgumentTypeError(
            f"{v} is outside {lo}..{hi}: below {lo} digits mpmath adds nothing to the float64 "
            f"start; above {hi} the run time grows fast and nothing is tested")
    return v


def _quiet_parent() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(add_help=False)
    _flag(p, "-q", "--quiet", help="no progress reports on stderr")
    return p


def _progress(args: argparse.Namespace, desc: str):
    """The status line of a long command (:class:`sagedu.presentation.Progress`)."""
    from sagedu.presentation._progress import Progress

    return Progress(desc, enabled=not getattr(args, "quiet", False))


def _interruptible(bar, report: Callable, run: Callable):
    """``run()``; on Ctrl-C, close the status line ``bar``, print ``report(partial)`` of the
    part done (the ``partial`` of :class:`sagedu.errors.Interrupted`, if any) and stop."""
    from sagedu.errors import Interrupted

    try:
        return run()
    except Interrupted as exc:
        bar.close()
        if exc.partial is not None:
            report(exc.partial)
        raise


def _search_status(bar, what: str) -> Callable:
    """A search's progress callback: starts tried, solutions, the stopping rule's count."""
    def update(sols) -> None:
        extra = f" + {len(sols.singular)} singular" if sols.singular else ""
        if sols.hits:  # the complete search: its completeness estimate
            rule = (f"coverage {sols.coverage:.3f}, estimated total "
                    f"{sols.estimated_total:.1f} (it stops when nothing seems missing)")
        else:
            rule = (f"{sols.fruitless} of {sols.patience} starts without a new one (then it "
                    "stops)")
        bar.set(f"{what}: {sols.starts} starts, {len(sols)} certified solution(s){extra}; "
                f"{rule}")

    return update

Handler = Callable[[argparse.Namespace], int]


# ------------------------------------------------------------------------ robot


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


def _positive_decimal(text: str) -> str:
    """A positive finite number, kept as its text (a length as written)."""
    from decimal import Decimal

    _decimal(text)
    if not Decimal(text) > 0:
        raise argparse.ArgumentTypeError(f"{text!r}: must be > 0")
    return text


def _pose_from(values: list[str]):
    """The Pose of ``--pose X Y Z [ROLL PITCH YAW]``, as written."""
    from sagedu.errors import InvalidInputError
    from sagedu.model._pose import Pose

    if len(values) not in (3, 6):
        raise InvalidInputError("--pose takes X Y Z or X Y Z ROLL PITCH YAW (radians)")
    return Pose(values[:3], values[3:] if len(values) == 6 else None)


def _print_json(obj) -> None:
    """Print ``obj`` as indented JSON (numpy values converted)."""
    print(json.dumps(obj, indent=2, default=_json_default))


def _json_default(o):
    """JSON form of what ``json`` cannot encode: numpy arrays and scalars, else ``str``."""
    import numpy as np

    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    return str(o)


#: Printed under the table: what the numbers are.
_LEGEND = ("h: the Kantorovich quantity beta*eta*gamma (a root is proved within the radius "
           "when h <= 1/2); radius: of the existence ball, in the scaled max norm (relative "
           "for lengths and forces). Forces: (Fx, Fz) applied by the platform on each cable at "
           "B, in the cable's frame (x horizontal from A, z up), N; L0: unstretched lengths, "
           "m; pose: m and rad.")


def _state_lines(st: dict, kind: str) -> list[str]:
    lines = []
    if kind == "FK":
        q = st["pose"]
        lines.append("  pose x y z (m) roll pitch yaw (rad): "
                     + " ".join(f"{v:.10g}" for v in q))
    lines.append("  L0 (m): " + " ".join(f"{v:.10g}" for v in st["L0"]))
    lines.append("  Fx (N): " + " ".join(f"{v:.6g}" for v in st["Fx"]))
    lines.append("  Fz (N): " + " ".join(f"{v:.6g}" for v in st["Fz"]))
    return lines


def _solutions_table(sols, kind: str) -> str:
    """Plain-text listing of IK or FK solutions with their certificates."""
    lines = []
    for k, s in enumerate(sols, start=1):
        c = s.certificate
        lines.append(f"solution {k}: certified {c.certified} (h = {c.h:.2e}, radius "
                     f"{c.existence_radius:.1e}, {c.digits} digits)")
        lines += _state_lines(s.state, kind)
    for k, s in enumerate(getattr(sols, "singular", ()), start=1):
        c = s.classification
        lines.append(f"singular solution {k}: NOT certified (rank J = {c.rank_J}, rank "
                     f"J_{kind} = {s.rank} of {s.n_unknowns}; residual {s.residual_norm:.1e}): "
                     f"{s.reason}")
        lines += _state_lines(s.state, kind)
    if len(sols) or sols.singular:
        lines.append(_LEGEND)
    return "\n".join(lines)


def _search(args: argparse.Namespace, robot, kind: str, run, where: str = "") -> int:
    """Run a search with a status line; print its report, also the part found before
    Ctrl-C."""
    with _progress(args, f"sagedu {kind.lower()}") as bar:
        sols = _interruptible(bar, lambda part: _report(args, robot, part, kind, where),
                              lambda: run(_search_status(bar, f"{kind} search")))
    return _report(args, robot, sols, kind, where)


def _ik(args: argparse.Namespace) -> int:
    """All IK solutions found at a pose."""
    from sagedu.analyses._solutions import ik_solutions
    from sagedu.model.robots import load

    robot = load(args.robot)
    pose = _pose_from(args.pose)
    max_length = math.inf if args.no_limit else args.max_length
    return _search(args, robot, "IK", lambda cb: ik_solutions(
        robot, pose, max_length=max_length, seed=args.seed, free=tuple(args.free or ()),
        max_starts=args.max_starts, time_limit=args.time_limit, progress=cb), f" at {pose}")


def _report(args: argparse.Namespace, robot, sols, kind: str, where: str = "") -> int:
    """Print a search's solutions as JSON (``--json``) or as a table."""
    stopped = sols.stopped + (" (partial result)" if sols.partial else "")
    if args.json:
        entries = [s.to_dict() for s in sols]
        if sols.hits:  # the complete search's statistics, per solution
            for d, h, f in zip(entries, sols.hits, sols.first_found, strict=True):
                d.update(hits=h, first_found=f)
        _print_json({"robot": robot.name, "solutions": entries,
                     "singular_solutions": [s.to_dict() for s in sols.singular],
                     "singular_starts": sols.singular_starts,
                     "starts": sols.starts, "seconds": sols.seconds, "stopped": sols.stopped,
                     "partial": sols.partial, **_completeness_json(sols)})
    else:
        sing = (f" and {len(sols.singular)} singular solution(s), not isolated or multiple, "
                f"not certified ({sols.singular_starts} starts reached one)"
                if sols.singular else "")
        print(f"{robot.name}: {len(sols)} certified {kind} solution(s){sing}{where} "
              f"({sols.starts} starts, {sols.seconds:.1f} s; stopped: {stopped})")
        if sols.hits:
            print(f"completeness: Good-Turing coverage {sols.coverage:.4f}, Chao1 estimate "
                  f"{sols.estimated_total:.1f} solutions; hits per solution "
                  f"{list(sols.hits)} (first found at start {list(sols.first_found)}; -1: "
                  "by branch hopping)")
        table = _solutions_table(sols, kind)
        if table:
            print(table)
    return 0


def _completeness_json(sols) -> dict:
    """The complete search's statistics for ``--json`` (nothing for the IK search)."""
    if not sols.hits:
        return {}
    return {"coverage": sols.coverage, "estimated_total": sols.estimated_total}


def _fk(args: argparse.Namespace) -> int:
    """All FK solutions at given lengths: the complete search (:func:`sagedu.fk_search`)."""
    from sagedu.analyses._search import fk_search
    from sagedu.model.robots import load

    robot = load(args.robot)
    hop = "auto" if args.hop is None else args.hop
    return _search(args, robot, "FK", lambda cb: fk_search(
        robot, args.L0, seed=args.seed, max_starts=args.max_starts, time_limit=args.time_limit,
        hop=hop, workers=args.workers, scheduler=args.scheduler, progress=cb,
        above_anchors=args.above_anchors))


_ROBOT_HELP = "a preset name (see 'sagedu robot list') or a .toml/.json robot file"
_POSE_HELP = "X Y Z [ROLL PITCH YAW]: centre of mass (m), angles (rad)"
_LENGTHS_HELP = "one unstretched length per cable (m)"
_TIME_HELP = "stop after that many seconds (default: no limit)"


def _command(subparsers: argparse._SubParsersAction, name: str, help: str, description: str,
             func: Handler, robot: bool = True) -> argparse.ArgumentParser:
    """Add the command ``sagedu NAME [ROBOT] ...`` with ``-q/--quiet`` and handler ``func``;
    ``robot``: its first argument is the robot (a preset or a file)."""
    p = subparsers.add_parser(name, help=help, parents=[_quiet_parent()],
                              description=description)
    if robot:
        p.add_argument("robot", metavar="ROBOT", help=_ROBOT_HELP)
    p.set_defaults(func=func)
    return p


def _add_pose(p, required: bool = True, more: str = "") -> None:
    """``--pose X Y Z [ROLL PITCH YAW]``, kept as written (decimals); ``p`` a parser or a
    group, ``more`` continues the help."""
    p.add_argument("--pose", nargs="+", type=_decimal, required=required, metavar="V",
                   help=_POSE_HELP + more)


def _add_lengths(p, required: bool = True, more: str = "") -> None:
    """``--L0 L ...``, one unstretched length per cable, kept as written (as :func:`_add_pose`)."""
    p.add_argument("--L0", nargs="+", type=_positive_decimal, required=required, metavar="L",
                   help=_LENGTHS_HELP + more)


def _add_seed(p: argparse.ArgumentParser, help: str) -> None:
    p.add_argument("--seed", type=_seed, default=0, help=help)


def _add_budget(p: argparse.ArgumentParser, max_starts: int, starts_help: str,
                time_help: str = _TIME_HELP) -> None:
    """``--max-starts N`` and ``--time-limit SECONDS``: when a search stops."""
    p.add_argument("--max-starts", type=_count, default=max_starts, metavar="N",
                   help=starts_help)
    p.add_argument("--time-limit", type=_positive, default=None, metavar="SECONDS",
                   help=time_help)


def _flag(p, *names: str, help: str) -> None:
    """An option without a value, true if given; ``p`` a parser or a group."""
    p.add_argument(*names, action="store_true", help=help)


def _add_json(p: argparse.ArgumentParser, contents: str) -> None:
    """``--json``: print one JSON object, whose ``contents`` the help states."""
    _flag(p, "--json", help="print one JSON object" + contents)


def _add_length_limit(p: argparse.ArgumentParser) -> None:
    limit = p.add_mutually_exclusive_group()
    limit.add_argument("--max-length", type=_positive, default=None, metavar="M",
                       help="keep only solutions with every L0 <= M metres (default: the "
                            "robot's max_length, if it has one)")
    _flag(limit, "--no-limit", help="ignore any length limit, the robot's included")


def _add_ik_fk(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``ik`` and ``fk`` commands."""
    ik = _command(subparsers, "ik", "all IK solutions at a pose",
                  "Search the IK solutions (L0, Fx, Fz) at a pose; each is certified by the "
                  "Kantorovich theorem. Roots where J_IK is singular (not isolated, as at the "
                  "symmetric pose of the paper's section III.A.1) cannot be certified: they are "
                  "reported apart, with the ranks of J and J_IK.", _ik)
    _add_pose(ik)
    _add_length_limit(ik)
    ik.add_argument("--free", nargs="*", choices=_COORDS,
                    help="pose coordinates that become unknowns (robots with < 6 cables)")
    _add_seed(ik, "seed of the random starts (the search is reproducible; default 0)")
    _add_budget(ik, 2000, "try at most N starts (default 2000; the search stops earlier after "
                          "150 starts in a row that find nothing new)")
    _add_json(ik, " (solutions, singular solutions, starts, seconds, why it stopped)")

    fk = _command(subparsers, "fk", "all FK solutions at given cable lengths",
                  "Search the FK solutions (pose, Fx, Fz, alpha) at given lengths L0; each is "
                  "certified (roots where J_FK is singular are reported apart, with their "
                  "ranks).", _fk)
    _add_lengths(fk)
    _add_seed(fk, "seed of the random starts: the same seed and number of starts give the same "
                  "solutions, in this process or on Dask (default 0)")
    _add_budget(fk, 100_000, "try at most N starts (default 100000; the search stops earlier "
                             "when its completeness estimate says nothing is missing: "
                             "Good-Turing coverage and Chao1, see sagedu.analyses)")
    # three states: auto (neither flag), always (--hop), never (--no-hop)
    fk.add_argument("--hop", action=argparse.BooleanOptionalAction, default=None,
                    help="follow the solutions' branches through their folds back to the "
                         "lengths (branch hopping finds solutions random starts miss): --hop "
                         "always, from every solution (about a minute per solution on COGIRO); "
                         "--no-hop never; by default only when the starts leave doubt "
                         "(stopped by a limit, or a solution reached once)")
    _flag(fk, "--above-anchors", help="also the solutions with an attachment above its anchor "
                                      "(outside the suspended model of paper section II, where the "
                                      "equations still hold)")
    where = fk.add_mutually_exclusive_group()
    where.add_argument("--workers", type=_count, default=None, metavar="N",
                       help="run the starts on a Dask LocalCluster of N worker processes on "
                            "127.0.0.1 (default: in this process)")
    where.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="run the starts on an existing Dask cluster, e.g. "
                            "tcp://127.0.0.1:8786")
    _add_json(fk, " (solutions with hits and first_found, starts, seconds, coverage, "
                  "estimated_total, why it stopped)")


# ------------------------------------------------------------------------ fold


def _fold_range(args: argparse.Namespace, c: float, default: tuple[float, float] | None = None,
                start: str = "the pose's") -> tuple[float, float]:
    """The range of the moving parameter: in either order, not empty, around its starting
    value ``c`` (``default``, else +-1 around it, without ``--range``)."""
    from sagedu.errors import InvalidInputError

    if not args.range:
        return default if default is not None else (c - 1.0, c + 1.0)
    lo, hi = sorted(args.range)
    if lo == hi:
        raise InvalidInputError(f"--range {lo:g} {hi:g} is empty: give two different values")
    if not lo < c < hi:
        raise InvalidInputError(f"--range [{lo:g}, {hi:g}] does not contain {start} "
                                f"{args.along} = {c:g}: the branch starts there")
    return lo, hi


def _along(text: str) -> str:
    """``--along``: a pose coordinate, or ``L0_<i>`` (checked against the robot later)."""
    import re

    if text in _COORDS or re.fullmatch(r"L0_[1-9][0-9]*", text):
        return text
    raise argparse.ArgumentTypeError(
        f"{text!r}: a pose coordinate ({', '.join(_COORDS)}) with --pose, or a length L0_i "
        "with --L0")


def _fold(args: argparse.Namespace) -> int:
    """Follow each IK branch along a pose coordinate and locate its first fold; or, with
    ``--L0``, each FK branch along a length to its end (:func:`_fold_fk`)."""
    from sagedu.analyses._folds import locate_fold
    from sagedu.analyses._solutions import ik_solutions
    from sagedu.continuation._continuation import follow_arclength
    from sagedu.errors import InvalidInputError, NoSolutionError
    from sagedu.model.robots import load

    if args.L0 is not None:
        return _fold_fk(args)
    if args.along not in _COORDS:
        raise InvalidInputError(f"--along {args.along}: with --pose the moving parameter is a "
                                f"pose coordinate ({', '.join(_COORDS)}); a length L0_i moves "
                                "with --L0 (the FK branches)")
    robot = load(args.robot)
    pose = _pose_from(args.pose)
    lo, hi = _fold_range(args, float(pose.coordinates[_COORDS.index(args.along)]))
    folds: list[dict] = []
    missing: list[str] = []
    with _progress(args, "sagedu fold") as bar:
        try:
            sols = ik_solutions(robot, pose, seed=args.seed,
                                max_length=math.inf if args.no_limit else args.max_length,
                                progress=_search_status(bar, "IK search"))
            if not len(sols):
                raise NoSolutionError(f"no IK solution at {pose} ({sols.starts} starts): "
                                      "nothing to follow")
            for k, s in enumerate(sols, start=1):
                bar.set(f"branch {k} of {len(sols)}: following {args.along} in [{lo:g}, "
                        f"{hi:g}] ({len(folds)} fold(s) located)")
                b = follow_arclength(s.system, s.u, args.along, direction=args.direction,
                                     h=args.step, max_folds=1, bounds=(lo, hi))
                if not b.folds:
                    missing.append(f"branch {k}: no fold of {args.along} in [{lo:g}, {hi:g}] "
                                   f"({b.stopped})")
                    continue
                bar.set(f"branch {k} of {len(sols)}: locating the fold to {args.dps} digits "
                        f"and classifying it ({len(folds)} fold(s) located)")
                i = b.folds[0].index
                f = locate_fold(b.system_at(i), b.points[i].u, args.along, dps=args.dps)
                folds.append(f.to_dict(branch=k))
        except KeyboardInterrupt:
            bar.close()
            _fold_report(args, robot, folds, missing, partial=True)
            raise
    return _fold_report(args, robot, folds, missing)


def _fold_fk(args: argparse.Namespace) -> int:
    """``fold ROBOT --L0 ... --along L0_i``: every FK solution at the lengths followed to its
    branch's end (:func:`sagedu.analyses.follow_to_ends`)."""
    from dataclasses import replace

    from sagedu.analyses._branch_ends import follow_to_ends
    from sagedu.analyses._search import fk_search
    from sagedu.errors import Interrupted, InvalidInputError, NoSolutionError
    from sagedu.model.robots import load
    from sagedu.systems._system import fk_system

    robot = load(args.robot)
    if args.along in _COORDS:
        raise InvalidInputError(f"--along {args.along}: with --L0 the pose is unknown; the "
                                "moving parameter is a length L0_i (a pose coordinate moves "
                                "with --pose, the IK branches)")
    i = int(args.along.split("_")[1])
    if not 1 <= i <= robot.n:
        raise InvalidInputError(f"--along {args.along}: {robot.name} has {robot.n} cables "
                                f"(L0_1 ... L0_{robot.n})")
    target = fk_system(robot, args.L0)  # checks the count and the values of --L0
    start = float(target.L0[i - 1])
    # default: down to 0.1 m (the paper's stop), up to three times the start
    bounds = _fold_range(args, start, (0.1, 3.0 * start), "the starting")
    follow_robot = replace(robot, suspended=False) if args.past_anchors else robot
    with _progress(args, "sagedu fold") as bar:
        try:
            sols = fk_search(robot, args.L0, seed=args.seed, max_starts=args.max_starts,
                             time_limit=args.time_limit,
                             progress=_search_status(bar, "FK search"))
        except Interrupted:
            bar.close()
            print("sagedu: interrupted during the FK search: no branch followed yet",
                  file=sys.stderr)
            raise
        if not len(sols):
            raise NoSolutionError(f"no FK solution at these lengths ({sols.starts} starts): "
                                  "nothing to follow")

        def status(k, total, text):
            bar.set(f"{text} in [{bounds[0]:g}, {bounds[1]:g}], locating its folds to "
                    f"{args.dps} digits")

        ends = _interruptible(bar, lambda part: _fold_fk_report(args, part), lambda: follow_to_ends(
            sols, args.along, args.direction, bounds, dps=args.dps, max_folds=args.max_folds,
            perturb=not args.no_perturb, seed=args.seed, robot=follow_robot, h=args.step,
            progress=status))
    return _fold_fk_report(args, ends)


#: FK branch ends that say why without a certificate (the others are certified folds).
_EXPLAINED_ENDS = ("range", "model_edge", "Fx_zero")


def _fold_fk_report(args: argparse.Namespace, ends) -> int:
    """Print the FK branch ends; status 1 if an end is neither certified nor explained."""
    if args.json:
        _print_json(ends.to_dict())
    else:
        print(f"{ends.robot.name}: {ends.n_start} FK solution(s) followed along "
              f"{ends.parameter} (direction {ends.direction:+d}, range [{ends.bounds[0]:g}, "
              f"{ends.bounds[1]:g}]), {ends.seconds:.1f} s"
              + (" (interrupted: partial result)" if ends.interrupted else ""))
        for e in ends.ends:
            d = e.to_dict()
            what = (f"fold at {ends.parameter} = {d['value']} ({d['digits']} digits, certified "
                    f"{d['certified']}), type {d['type']}" if e.fold is not None else
                    f"{e.end} at {ends.parameter} = {d['value']}: {e.reason}")
            chain = d["partner_chain"]
            back = ("" if chain["returns_to"] is None else
                    f"; the partner branch returns to solution {chain['returns_to'] + 1}"
                    + (" (new: the search had missed it)" if chain["new"] else ""))
            pair = "" if e.pair is None else f"; pair with branch {e.pair + 1}"
            diag = ("" if d["det_J"] is None else
                    f"; |J_FK| = {d['det_J_FK']:.3g}, |J| = {d['det_J']:.3g}, cond J_IK = "
                    f"{d['cond_J_IK']:.3g}, max Fx = {d['max_Fx']:.3g} N")
            print(f"branch {e.index + 1}: {what}{diag}{pair}{back}")
        counts = ends.counts()
        print("counts: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    bad = [e for e in ends.ends if not (e.certified or e.end in _EXPLAINED_ENDS)]
    for e in bad:
        print(f"sagedu: branch {e.index + 1}: end {e.end!r} neither certified nor explained "
              f"({e.reason})", file=sys.stderr)
    return 1 if bad else 0


def _fold_report(args: argparse.Namespace, robot, folds, missing, partial=False) -> int:
    if args.json:
        _print_json({"robot": robot.name, "folds": folds, "no_fold": missing,
                     "partial": partial})
    else:
        for f in folds:
            print(f"branch {f['branch']}: fold at {f['parameter']} = {f['value']} "
                  f"({f['digits']} digits, certified {f['certified']}, radius "
                  f"{f['radius']:.1e}); type {f['type']}, det J = {f['det_J']:.6g}, "
                  f"min Fx = {f['min_Fx']:.6g} N")
    for m in missing:
        print(f"sagedu: {m}", file=sys.stderr)
    return 1 if missing else 0


def _add_fold(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``fold`` command."""
    fold = _command(
        subparsers, "fold", "locate and certify where IK or FK branches meet",
        "With --pose: from each IK solution at the pose, follow its branch along "
                    "one pose coordinate (pseudo-arclength), locate the first fold to many "
                    "digits (Moore-Spence and the paper's determinant system), certify it "
                    "(Kantorovich) and classify it; exit status 1 if a branch does not fold "
                    "within the range. With --L0: every FK solution at the lengths (the "
                    "complete search) is followed along a length L0_i to its end (paper "
                    "section IV.A): a fold (located, certified, classified, with |J_FK|, |J|, "
                    "cond J_IK and max Fx), the range's end, the model's edge or Fx -> 0; "
                    "through each fold the partner branch is followed until the length comes "
                    "back (a solution at the lengths, known or new) or turns again; exit "
                    "status 1 if an end is neither certified nor explained.", _fold)
    start = fold.add_mutually_exclusive_group(required=True)
    _add_pose(start, False, "; the IK solutions there are followed along a pose coordinate")
    _add_lengths(start, False, "; every FK solution there is followed along a length L0_i to "
                               "its branch's end (paper section IV.A): a certified fold, the "
                               "range's end or an explained stop")
    fold.add_argument("--along", required=True, type=_along, metavar="PARAM",
                      help=f"the parameter that moves: a pose coordinate ({', '.join(_COORDS)})"
                           " with --pose, a length L0_1 ... L0_n with --L0")
    _add_length_limit(fold)
    fold.add_argument("--range", nargs=2, type=_finite, metavar=("LO", "HI"),
                      help="range of the parameter to explore, in either order, around its "
                           "starting value (default: +-1 around a coordinate; 0.1 m to 3 "
                           "times the starting length)")
    fold.add_argument("--direction", type=int, choices=[1, -1], default=1,
                      help="which way to start along the branch: +1 (default) or -1 (the "
                           "sign of the first arclength step in the parameter; the paper "
                           "decreases L0_1: -1)")
    fold.add_argument("--max-folds", type=_count, default=4, metavar="N",
                      help="--L0: folds followed per branch, the first and the partner chain "
                           "after it (default 4)")
    _flag(fold, "--no-perturb", help="--L0: skip the paper's perturbation check (lengths moved by "
                                     "< 0.01 mm, homotopy back) at each first fold")
    _flag(fold, "--past-anchors", help="--L0: follow the branches on where an attachment rises "
                                       "above its anchor's height (eq. 2 holds there; a suspended "
                                       "robot's model stops at that edge, end 'model_edge')")
    _add_budget(fold, 100_000, "--L0: at most N starts of the FK search (default 100000; it "
                               "stops earlier by its completeness estimate)",
                "--L0: stop the FK search after that many seconds")
    fold.add_argument("--step", type=_positive, default=0.01,
                      help="initial arclength step (scaled units; default 0.01)")
    lo, hi = DPS_RANGE
    fold.add_argument("--dps", type=_dps, default=40,
                      help=f"mpmath digits of the fold location, {lo} to {hi} (default 40; "
                           "about dps - 5 digits are certified)")
    _add_seed(fold, "seed of the IK or FK search's random starts (default 0)")
    _add_json(fold, ": the folds (value, digits, certified, radius, type, det J, min Fx) and "
                    "the branches without a fold; with --L0 also 'branches' (per starting FK "
                    "solution: pose, end, value, digits, certified, type, det_J_FK, det_J, "
                    "cond_J_IK, max_Fx, pair, partner_chain) and 'counts'")


# ------------------------------------------------------------------------ reproduce


def _reproduce(args: argparse.Namespace) -> int:
    """``sagedu reproduce``: the paper's numbers, as a table or JSON."""
    from sagedu.errors import Interrupted
    from sagedu.paper._reproduce import reproduce

    tables: dict = {}
    with _progress(args, "sagedu reproduce") as bar:
        try:
            rows = reproduce(only=args.only, dps=args.dps, progress=bar.set, tables=tables)
        except Interrupted as exc:
            bar.close()
            if exc.partial:
                _rows_report(args, exc.partial, partial=True, tables=tables)
            raise
    return _rows_report(args, rows, tables=tables)


def _rows_report(args: argparse.Namespace, rows, partial: bool = False,
                 tables: dict | None = None) -> int:
    from sagedu.paper._reproduce import format_table

    tables = tables or {}
    if args.json:
        _print_json({"rows": [r.to_dict() for r in rows], "partial": partial,
                     "tables": {k: {f: v for f, v in t.items() if f != "text"}
                                for k, t in tables.items()}})
    else:
        print(format_table(rows))
        for t in tables.values():
            print()
            print(t["text"])
        if partial:
            print(f"(interrupted: the {len(rows)} rows above are the sections completed)")
    return 0


def _out_dir(out: str):
    """The figures' folder, created if need be; a file or an unwritable place is an error."""
    import os
    from pathlib import Path

    from sagedu.errors import InvalidInputError

    path = Path(out)
    if path.exists() and not path.is_dir():
        raise InvalidInputError(f"--out {out}: exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidInputError(f"--out {out}: cannot create the folder "
                                f"({exc.strerror or exc})") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise InvalidInputError(f"--out {out}: the folder is not writable")
    return path


def _figures(args: argparse.Namespace) -> int:
    """``sagedu figures``: write the paper's figures, print their paths."""
    from sagedu.paper.figures import figures

    out = _out_dir(args.out)
    with _progress(args, "sagedu figures") as bar:
        bar.set("following both IK branches of MARIONET-CRANE along x, tracing the "
                "cross-section, COGIRO's FK branches along L0_1 (section IV, cached), then "
                "drawing")
        paths = figures(out)
    for p in paths:
        print(p)
    return 0


def _add_reproduce(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``reproduce`` and ``figures`` commands."""
    rep = _command(subparsers, "reproduce", "compute the paper's numbers and compare",
                   "Compute every number of the paper that sagedu reproduces and print a table "
                   "(id, paper, computed, agreement, note). Ids are stable: see "
                   "sagedu.paper.", _reproduce, robot=False)
    rep.add_argument("--only", metavar="SECTION",
                     help="a section or prefix: III, III.A.1, III.A.2, IV, IV.A")
    rep.add_argument("--dps", type=_dps, default=40,
                     help="working digits of the section III computations (default 40, within "
                          "the supported 20..100; the ranks and types do not depend on it)")
    _add_json(rep, ": the rows (id, quantity, paper, computed, agrees, note)")
    fig = _command(subparsers, "figures", "regenerate the paper's figures",
                   "Regenerate the paper's figures that sagedu reproduces (Fig. 3, Fig. 4 left "
                   "and right: the cross-section of sagedu.analyses; Fig. 5 and 6: COGIRO's FK "
                   "singularity, from the section IV experiment, kept on disk by sagedu.memo) "
                   "as PNG files.", _figures, robot=False)
    fig.add_argument("--out", default="figures",
                     help="output folder, created if need be (default: figures)")


# ------------------------------------------------------------------------ workspace, path


def _workspace(args: argparse.Namespace) -> int:
    """``sagedu workspace``: the boundary curves of a cross-section (Fig. 4 right)."""
    from sagedu.analyses._workspace import Plane, cross_section
    from sagedu.model.robots import load

    robot = load(args.robot)
    plane = Plane.parse(args.plane)
    limit = math.inf if args.no_limit else (args.max_length or robot.max_length)
    return _reported(args, "sagedu workspace", _workspace_report, lambda status: cross_section(
        robot, plane, args.box, limit, reference=args.reference, scan=args.scan,
        seed=args.seed, progress=status))


def _reported(args: argparse.Namespace, desc: str, report, run) -> int:
    """``report(args, run(status))`` with a status line; on Ctrl-C, report the part done and
    stop (:func:`_interruptible`)."""
    with _progress(args, desc) as bar:
        result = _interruptible(bar, lambda part: report(args, part), lambda: run(bar.set))
    return report(args, result)


def _workspace_report(args: argparse.Namespace, cx) -> int:
    import numpy as np

    if args.json:
        _print_json(cx.to_dict())
        return 0
    a, b = cx.plane.coords
    print(f"{cx.robot.name}, plane {cx.plane.fixed} = {cx.plane.value}, box {a} in "
          f"[{cx.box[0]:g}, {cx.box[1]:g}], {b} in [{cx.box[2]:g}, {cx.box[3]:g}], "
          f"limit {'none' if cx.max_length is None else f'{cx.max_length:g} m'}: "
          f"{len(cx.curves)} curve(s), {cx.seconds:.1f} s")
    for k, c in enumerate(cx.curves):
        name = "sing" if c.kind == "sing" else f"L0_{c.cable} = {cx.max_length:g}"
        certs = c.certificates.values()
        print(f"curve {k}: {name}, {len(c.w)} points, max residual "
              f"{float(np.max(c.residuals)):.1e}, {sum(ct.certified for ct in certs)}/"
              f"{len(certs)} sample points certified, types {sorted(set(c.types.values()))}, "
              f"ends: {', '.join(c.stopped)}")
        for e in c.events:
            if e.kind != "box":
                print(f"    {e.kind} at ({e.point[0]:.9f}, {e.point[1]:.9f}): {e.note}")
    for p in cx.pieces:
        c = cx.curves[p["curve"]]
        P = c.points[p["start"]:p["stop"] + 1]
        print(f"piece of curve {p['curve']}: branch {p['branch']}, "
              f"{'bounds the region' if p['active'] else 'outside the limits'}, from "
              f"({P[0, 0]:.6f}, {P[0, 1]:.6f}) to ({P[-1, 0]:.6f}, {P[-1, 1]:.6f})")
    return 0


def _path(args: argparse.Namespace) -> int:
    """``sagedu path``: can two IK solutions be joined without crossing a singularity?"""
    from sagedu.analyses._workspace import ik_path
    from sagedu.model.robots import load

    robot = load(args.robot)
    limit = math.inf if args.no_limit else args.max_length
    plane = None if args.plane == "none" else args.plane
    return _reported(args, "sagedu path", _path_report, lambda status: ik_path(
        robot, _pose_from(args.pose), args.from_, args.to, limit, seed=args.seed, plane=plane,
        spacing=args.spacing, radius=args.radius, progress=status))


def _path_report(args: argparse.Namespace, ans) -> int:
    """Print a PathAnswer (JSON or text with the path's grid nodes); the exit status."""
    if args.json:
        _print_json(ans.to_dict())
    else:
        print(ans.reason)
        for k, p in enumerate(ans.path):
            if p["node"]:
                print(f"  {k}: pose {' '.join(f'{v:.9g}' for v in p['pose'][:3])}, L0 "
                      f"{' '.join(f'{v:.6g}' for v in p['L0'])}, certified {p['certified']}, "
                      f"det J_IK sign {p['det_sign']:+d}")
    return 0 if ans.exists else 1


def _add_workspace(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``workspace`` and ``path`` commands."""
    ws = _command(subparsers, "workspace",
                  "trace a cross-section's singular and length-limit curves",
                  "Trace the curves that bound a cross-section of the workspace in a plane "
                  "(paper Fig. 4 right): fold curves (sing), where two IK branches meet, and "
                  "length-limit curves L0_i = max_length, by pseudo-arclength, with events and "
                  "a certified sample of points.", _workspace)
    ws.add_argument("--plane", default="z=2", help="the fixed coordinate: x=V, y=V or z=V "
                                                   "(default z=2; orientation R = I)")
    ws.add_argument("--box", nargs=4, type=_finite, required=True,
                    metavar=("AMIN", "AMAX", "BMIN", "BMAX"),
                    help="the part of the plane, in its two free coordinates (m)")
    ws.add_argument("--reference", nargs=2, type=_finite, metavar=("A", "B"),
                    help="the anchor point whose IK solutions seed the curves (default: the "
                         "box's centre)")
    ws.add_argument("--scan", type=int, default=2,
                    help="scan lines across the box that seed more curves (default 2)")
    _add_length_limit(ws)
    _add_seed(ws, "seed of the IK searches")
    _add_json(ws, ": curves (kind, cable, branch, active, points), traced (events, certified "
                  "sample), reference")
    pa = _command(subparsers, "path", "can two IK solutions be joined without a singularity?",
                  "Decide whether IK solutions I and J at the pose can be joined by a path in "
                  "(pose, L0) space keeping J_IK regular: a proof that none exists when det J_IK "
                  "has opposite signs at them, else a search over a grid of poses in a plane "
                  "through the pose, then loops of poses round the cusps of the fold curves in "
                  "the grid's box (exit status 0 if a path is found, 1 if none exists or it is "
                  "undecided; the reason says which).", _path)
    _add_pose(pa)
    pa.add_argument("--from", dest="from_", type=int, required=True, metavar="I",
                    help="the first IK solution, from 1 (as 'sagedu ik' numbers them)")
    pa.add_argument("--to", type=int, required=True, metavar="J", help="the second one")
    _add_length_limit(pa)
    _add_seed(pa, "seed of the IK search")
    pa.add_argument("--plane", choices=("x", "y", "z", "none"), default="z",
                    help="the pose coordinate kept fixed by the search for a path between "
                         "solutions with equal signs of det J_IK (default z; none: a 3-D grid "
                         "in x, y, z)")
    pa.add_argument("--spacing", type=_finite, default=0.1,
                    help="grid spacing of that search (m, default 0.1)")
    pa.add_argument("--radius", type=int, default=10,
                    help="the grid spans pose +- radius * spacing (default 10)")
    _add_json(pa, ": exists, reason, path (pose, L0, Fx, Fz, certified, det_J_IK), "
                  "closest_approach, extremes, region")


# ------------------------------------------------------------------------ combined


def _combined(args: argparse.Namespace) -> int:
    """``sagedu combined``: COGIRO's FK fold curves searched for combined singularities."""
    from sagedu.paper._paper import cogiro_combined_search

    return _reported(args, "sagedu combined", _combined_report,
                     lambda status: cogiro_combined_search(short=args.short, progress=status))


def _combined_report(args: argparse.Namespace, search) -> int:
    if args.json:
        _print_json(search.to_dict())
        return 0
    print(search.summary())
    for e in search.extent():
        (a0, a1), (b0, b1) = e["range"]
        print(f"curve {e['curve']} (fold {e['seed'] + 1}): {e['points']} points, length "
              f"{e['length']:.3g} m, L0 in [{a0:.4g}, {a1:.4g}] x [{b0:.4g}, {b1:.4g}], ends: "
              f"{', '.join(e['stopped'])}; min sigma(J_IK) {e['min_sigma_J_IK']:.2e}, "
              f"{e['brackets']} bracket(s)")
    for f in search.found:
        if f.get("located"):
            print(f"  det J_IK = 0 at L0 = ({f['point'][0]:.10f}, {f['point'][1]:.10f}): "
                  f"certified {f['certified']} ({f['digits']} digits), {f['type']}, rank "
                  f"J_IK {f['ranks']['J_IK']}")
    return 0


def _add_combined(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``combined`` command."""
    cb = subparsers.add_parser(
        "combined", help="search COGIRO's FK fold curves for combined singularities",
        parents=[_quiet_parent()],
        description="Trace the FK fold curve in (L0_1, L0_2) through every certified FK fold "
                    "of section IV (COGIRO), watch J_IK along it, and locate, certify and "
                    "classify every sign change of the square IK's determinant "
                    "(sagedu.paper.cogiro_combined_search).")
    _flag(cb, "--short", help="only the FK branch from the IK pose (one fold, one curve)")
    _add_json(cb, ": extent (per curve), found (located, certified, classified), summary")
    cb.set_defaults(func=_combined)


# ------------------------------------------------------------------------ driver

#: Command groups, each a function adding its subparser (see the module docstring).
def _add_app(subparsers: argparse._SubParsersAction) -> None:
    """``sagedu app``: the notebooks as a Voilà app (:mod:`sagedu.presentation`)."""
    from sagedu.presentation._app import add_app_command

    add_app_command(subparsers)


COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = [
    _add_robot, _add_ik_fk, _add_fold, _add_reproduce, _add_app, _add_workspace,
    _add_combined]


def _needs_subcommand(parser: argparse.ArgumentParser) -> Handler:
    """A handler for a group invoked without a command: usage on stderr, status 2."""
    def handler(args: argparse.Namespace) -> int:
        """Print the usage and the error; return the usage status."""
        parser.print_usage(sys.stderr)
        print(f"{parser.prog}: error: a command is required", file=sys.stderr)
        return EXIT_USAGE

    return handler


def build_parser() -> argparse.ArgumentParser:
    """The ``sagedu`` argument parser with every command group of :data:`COMMANDS`.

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


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"sagedu: warning: {message}", file=sys.stderr)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
