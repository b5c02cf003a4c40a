"""What every ``sagedu`` command shares: option types, common options, JSON, progress, evidence.

The option types are what argparse calls on the strings given: an
``argparse.ArgumentTypeError`` becomes ``sagedu CMD: error: argument --opt: <message>``, exit
status 2, before anything runs (every option is checked before any computation starts). The
progress helpers put a long command's status line on stderr
(:class:`sagedu.presentation.Progress`) and, on Ctrl-C, print what was complete before the
``KeyboardInterrupt`` goes on to :func:`sagedu.cli.main`. Heavy imports stay inside the
functions, so that ``sagedu --help`` stays fast.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable
from typing import Any

__all__ = [
    "EXIT_USAGE", "EXIT_INTERRUPTED", "DPS_RANGE", "COORDS", "Handler",
    "ROBOT_HELP", "POSE_HELP", "LENGTHS_HELP", "TIME_HELP",
    "finite_arg", "positive_arg", "integer_arg", "count_arg", "seed_arg", "dps_arg",
    "decimal_arg", "positive_decimal_arg", "quiet_parent", "flag", "add_json", "add_seed",
    "add_budget", "add_length_limit", "add_pose", "add_lengths", "command", "needs_subcommand",
    "pose_from", "print_json", "json_default", "progress", "interruptible", "reported",
    "search_status", "evidence_words", "stability_words", "branch_stability_words",
    "STABILITY_LEGEND",
]

#: Exit status of a usage error or of a :class:`SageduError` (argparse's convention).
EXIT_USAGE = 2
#: Exit status after Ctrl-C (128 + SIGINT, the shell's convention).
EXIT_INTERRUPTED = 130

#: Digits accepted by ``fold --dps`` and ``reproduce --dps``: below 20 mpmath adds nothing to
#: the float64 Newton (16 digits) that starts it; above 100 the run time grows fast (30 s at
#: 100 digits, 460 s at 5000 on the test machine) and nothing beyond 100 is tested.
DPS_RANGE = (20, 100)

#: The pose coordinates, in the order of a pose vector.
COORDS = ["x", "y", "z", "roll", "pitch", "yaw"]

#: A leaf command's handler: the parsed arguments in, the exit status out.
Handler = Callable[[argparse.Namespace], int]

ROBOT_HELP = "a preset name (see 'sagedu robot list') or a .toml/.json robot file"
POSE_HELP = "X Y Z [ROLL PITCH YAW]: centre of mass (m), angles (rad)"
LENGTHS_HELP = "one unstretched length per cable (m)"
TIME_HELP = "stop after that many seconds (default: no limit)"


# ------------------------------------------------------------------ option types


def finite_arg(text: str) -> float:
    """A finite float."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"{text!r}: a finite number is required")
    return v


def positive_arg(text: str) -> float:
    """A finite float > 0."""
    v = finite_arg(text)
    if v <= 0:
        raise argparse.ArgumentTypeError(f"{text!r}: must be > 0")
    return v


def integer_arg(text: str) -> int:
    """An integer."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None


def count_arg(text: str) -> int:
    """An integer >= 1."""
    v = integer_arg(text)
    if v < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: must be >= 1")
    return v


def seed_arg(text: str) -> int:
    """A seed: an integer >= 0."""
    v = integer_arg(text)
    if v < 0:
        raise argparse.ArgumentTypeError(f"{text!r}: seeds are integers >= 0")
    return v


def dps_arg(text: str) -> int:
    """Working digits within :data:`DPS_RANGE`."""
    v = integer_arg(text)
    lo, hi = DPS_RANGE
    if not lo <= v <= hi:
        raise argparse.ArgumentTypeError(
            f"{v} is outside {lo}..{hi}: below {lo} digits mpmath adds nothing to the float64 "
            f"start; above {hi} the run time grows fast and nothing is tested")
    return v


def decimal_arg(text: str) -> str:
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


def positive_decimal_arg(text: str) -> str:
    """A positive finite number, kept as its text (a length as written)."""
    from decimal import Decimal

    decimal_arg(text)
    if not Decimal(text) > 0:
        raise argparse.ArgumentTypeError(f"{text!r}: must be > 0")
    return text


# ------------------------------------------------------------------ common options


def quiet_parent() -> argparse.ArgumentParser:
    """The parent parser of the long commands: ``-q/--quiet``."""
    p = argparse.ArgumentParser(add_help=False)
    flag(p, "-q", "--quiet", help="no progress reports on stderr")
    return p


def flag(p: Any, *names: str, help: str) -> None:
    """An option without a value, true if given; ``p`` a parser or a group."""
    p.add_argument(*names, action="store_true", help=help)


def add_json(p: argparse.ArgumentParser, contents: str) -> None:
    """``--json``: print one JSON object, whose ``contents`` the help states."""
    flag(p, "--json", help="print one JSON object" + contents)


def add_seed(p: argparse.ArgumentParser, help: str) -> None:
    """``--seed N`` (default 0)."""
    p.add_argument("--seed", type=seed_arg, default=0, help=help)


def add_budget(p: argparse.ArgumentParser, max_starts: int, starts_help: str,
               time_help: str = TIME_HELP) -> None:
    """``--max-starts N`` and ``--time-limit SECONDS``: when a search stops."""
    p.add_argument("--max-starts", type=count_arg, default=max_starts, metavar="N",
                   help=starts_help)
    p.add_argument("--time-limit", type=positive_arg, default=None, metavar="SECONDS",
                   help=time_help)


def add_length_limit(p: argparse.ArgumentParser) -> None:
    """``--max-length M`` or ``--no-limit``."""
    limit = p.add_mutually_exclusive_group()
    limit.add_argument("--max-length", type=positive_arg, default=None, metavar="M",
                       help="keep only solutions with every L0 <= M metres (default: the "
                            "robot's max_length, if it has one)")
    flag(limit, "--no-limit", help="ignore any length limit, the robot's included")


def add_pose(p: Any, required: bool = True, more: str = "") -> None:
    """``--pose X Y Z [ROLL PITCH YAW]``, kept as written (decimals); ``p`` a parser or a
    group, ``more`` continues the help."""
    p.add_argument("--pose", nargs="+", type=decimal_arg, required=required, metavar="V",
                   help=POSE_HELP + more)


def add_lengths(p: Any, required: bool = True, more: str = "") -> None:
    """``--L0 L ...``, one unstretched length per cable, kept as written (as
    :func:`add_pose`)."""
    p.add_argument("--L0", nargs="+", type=positive_decimal_arg, required=required,
                   metavar="L", help=LENGTHS_HELP + more)


def command(subparsers: argparse._SubParsersAction, name: str, help: str, description: str,
            func: Handler, robot: bool = True) -> argparse.ArgumentParser:
    """Add the command ``sagedu NAME [ROBOT] ...`` with ``-q/--quiet`` and handler ``func``;
    ``robot``: its first argument is the robot (a preset or a file)."""
    p = subparsers.add_parser(name, help=help, parents=[quiet_parent()],
                              description=description)
    if robot:
        p.add_argument("robot", metavar="ROBOT", help=ROBOT_HELP)
    p.set_defaults(func=func)
    return p


def needs_subcommand(parser: argparse.ArgumentParser) -> Handler:
    """A handler for a group invoked without a command: usage on stderr, status 2."""
    def handler(args: argparse.Namespace) -> int:
        """Print the usage and the error; return the usage status."""
        parser.print_usage(sys.stderr)
        print(f"{parser.prog}: error: a command is required", file=sys.stderr)
        return EXIT_USAGE

    return handler


def pose_from(values: list[str]) -> Any:
    """The Pose of ``--pose X Y Z [ROLL PITCH YAW]``, as written."""
    from sagedu.errors import InvalidInputError
    from sagedu.model._pose import Pose

    if len(values) not in (3, 6):
        raise InvalidInputError("--pose takes X Y Z or X Y Z ROLL PITCH YAW (radians)")
    return Pose(values[:3], values[3:] if len(values) == 6 else None)


# ------------------------------------------------------------------ JSON


def print_json(obj: Any) -> None:
    """Print ``obj`` as indented JSON (numpy values converted)."""
    print(json.dumps(obj, indent=2, default=json_default))


def json_default(o: Any) -> Any:
    """JSON form of what ``json`` cannot encode: numpy arrays and scalars, else ``str``."""
    import numpy as np

    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    return str(o)


def evidence_words(label: str) -> str:
    """``evidence: <the label in words>`` (:func:`sagedu.evidence.describe`), for the text
    output."""
    from sagedu.evidence import check, describe

    return f"evidence: {describe(check(label))}"


#: Printed under a table with verdicts: what they are.
STABILITY_LEGEND = ("stability: of the equilibrium (stable: the stiffness K is positive "
                    "definite; index: its number of negative eigenvalues; undecided: not "
                    "decided on the certified box, as at a fold where K is singular); "
                    "eigenvalues of K with rotations scaled by the platform's radius, N/m.")


def stability_words(d: dict) -> str:
    """A verdict in one short phrase, from its JSON form
    (:func:`sagedu.analyses.stability_dict`): ``stable (proved), smallest scaled eigenvalue
    238.3 N/m``, ``unstable, index 2 (proved), ...`` or ``undecided (numerical), eigenvalue
    nearest zero in [lo, hi] N/m``.

    Examples
    --------
    >>> stability_words({"stable": False, "index": 2, "evidence": "proved",
    ...                  "smallest": [-4.25e4, -4.25e4], "nearest_zero": [-3.0, -3.0]})
    'unstable, index 2 (proved), smallest scaled eigenvalue -4.25e+04 N/m'
    """
    def value(b: Any) -> str:
        if b is None:
            return "unknown"
        lo, hi = b
        return f"{lo:.4g} N/m" if lo == hi else f"in [{lo:.4g}, {hi:.4g}] N/m"

    ev = d["evidence"]
    if d["stable"] is None:
        signs = d.get("eigenvalue_signs")
        others = ("" if not signs or signs["undecided"] != 1 else
                  f"; the others {signs['negative']} negative, {signs['positive']} positive "
                  f"({signs['evidence']})")
        return (f"undecided ({ev}), eigenvalue nearest zero {value(d.get('nearest_zero'))}"
                f"{others}")
    verdict = "stable" if d["stable"] else f"unstable, index {d['index']}"
    return f"{verdict} ({ev}), smallest scaled eigenvalue {value(d.get('smallest'))}"


def branch_stability_words(d: dict, parameter: str) -> str:
    """A branch's stability (:func:`sagedu.analyses.branch_stability`) in one line: at the
    start, just before the end, at the end (a fold) and just past it."""
    def where(e: dict) -> str:
        return f"{parameter} = {e['parameter']:.10g}"

    parts = [f"start {stability_words(d['start'])}"]
    before, end, past = d["before_end"], d["end"], d["past_end"]
    if end["at"] == "fold":
        parts.append(f"before the fold ({where(before)}) {stability_words(before)}")
        parts.append(f"at the fold {stability_words(end)}")
    elif end["at"] == "last point":
        parts.append(f"at the end ({where(end)}) {stability_words(end)}")
    else:  # a fold that was not located: its last regular point
        parts.append(f"before the fold ({where(before)}) {stability_words(before)}")
    if past is not None:
        parts.append(f"past the fold ({where(past)}) {stability_words(past)}")
    return "stability: " + "; ".join(parts)


# ------------------------------------------------------------------ progress


def progress(args: argparse.Namespace, desc: str) -> Any:
    """The status line of a long command (:class:`sagedu.presentation.Progress`)."""
    from sagedu.presentation._progress import Progress

    return Progress(desc, enabled=not getattr(args, "quiet", False))


def interruptible(bar: Any, report: Callable[[Any], Any], run: Callable[[], Any]) -> Any:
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


def reported(args: argparse.Namespace, desc: str,
             report: Callable[[argparse.Namespace, Any], int],
             run: Callable[[Callable[[str], None]], Any]) -> int:
    """``report(args, run(status))`` with a status line; on Ctrl-C, report the part done and
    stop (:func:`interruptible`)."""
    with progress(args, desc) as bar:
        result = interruptible(bar, lambda part: report(args, part), lambda: run(bar.set))
    return report(args, result)


def search_status(bar: Any, what: str) -> Callable[[Any], None]:
    """A search's progress callback: starts tried, solutions, the stopping rule's count."""
    def update(sols: Any) -> None:
        extra = f" + {len(sols.singular)} singular" if sols.singular else ""
        if sols.hits:  # the FK search: its stopping rule (an estimate, not a proof)
            rule = sols.hit_summary()
        else:
            rule = (f"{sols.fruitless} of {sols.patience} starts without a new one (then it "
                    "stops)")
        bar.set(f"{what}: {sols.starts} starts, {len(sols)} certified solution(s){extra}; "
                f"{rule}")

    return update
