"""``sagedu fold``: where branches fold, located to many digits, certified and classified.

With ``--pose``: each IK solution at the pose is followed along a pose coordinate to its
first fold (paper section III.A.2: Moore-Spence and the paper's determinant system,
Kantorovich), in proved pseudo-arclength tubes by default
(:func:`sagedu.continuation.follow_arclength_tubes`: the branch through the fold is one curve,
the certified fold lies in one of its tubes, and the other solutions at the pose met after the
turn are proved on the same branch), with ``--fast`` by the float continuation.

With ``--L0``: every FK solution at the lengths (the
multistart search, in the suspended model or, with ``--above-anchors``, beyond it) is followed
along a length ``L0_i`` to its branch's end (paper section IV.A): this is
:func:`sagedu.paper.cogiro_fk_singularities` on any robot, so that ``--along L0_1 --direction
-1 --above-anchors --past-anchors`` on COGIRO is the study of ``sagedu reproduce --only IV``.

The robot is used as written: its exact data (decimals of its file) are kept when the
following drops the suspended model's restriction (:meth:`sagedu.model.Robot.replace`), and
``--range`` is compared with the starting value as written (decimals, exactly), not with their
float64 roundings.
"""

from __future__ import annotations

import argparse
import math
import sys
from decimal import Decimal
from typing import Any

from sagedu.cli._common import (
    COORDS,
    DPS_RANGE,
    STABILITY_LEGEND,
    add_budget,
    add_json,
    add_length_limit,
    add_lengths,
    add_pose,
    add_seed,
    branch_stability_words,
    command,
    count_arg,
    decimal_arg,
    dps_arg,
    evidence_words,
    flag,
    interruptible,
    pose_from,
    positive_arg,
    print_json,
    progress,
    search_status,
)
from sagedu.cli._fk import ABOVE_ANCHORS_HELP
from sagedu.paper._paper import COGIRO_MAX_TUBES

__all__ = ["add", "fold_range"]

#: ``--step`` without a value: the IK branches' step, and follow_to_ends' own for --L0.
_IK_STEP = 0.01

#: FK branch ends that say why without a certificate (the others are certified folds).
_EXPLAINED_ENDS = ("range", "model_edge", "Fx_zero")


def fold_range(args: argparse.Namespace, start: str,
               default: tuple[float, float] | None = None,
               what: str = "the pose's") -> tuple[float, float]:
    """The range of the moving parameter: in either order, not empty, containing its starting
    value ``start`` (a decimal as written; ``default``, else +-1 around it, without
    ``--range``). The ends and the start are compared exactly, as written: an end equal to
    the start is inside (its float64 rounding may not be the start's)."""
    from sagedu.errors import InvalidInputError

    c = Decimal(start)
    if not args.range:
        return default if default is not None else (float(c) - 1.0, float(c) + 1.0)
    lo, hi = sorted(Decimal(v) for v in args.range)
    if lo == hi:
        raise InvalidInputError(f"--range {lo:g} {hi:g} is empty: give two different values")
    if not lo <= c <= hi:
        raise InvalidInputError(f"--range [{lo:g}, {hi:g}] does not contain {what} "
                                f"{args.along} = {c:g}: the branch starts there")
    return float(lo), float(hi)


def _along(text: str) -> str:
    """``--along``: a pose coordinate, or ``L0_<i>`` (checked against the robot later)."""
    import re

    if text in COORDS or re.fullmatch(r"L0_[1-9][0-9]*", text):
        return text
    raise argparse.ArgumentTypeError(
        f"{text!r}: a pose coordinate ({', '.join(COORDS)}) with --pose, or a length L0_i "
        "with --L0")


def _fold(args: argparse.Namespace) -> int:
    """Follow each IK branch along a pose coordinate and locate its first fold; or, with
    ``--L0``, each FK branch along a length to its end (:func:`_fold_fk`).

    By default each branch is followed in proved pseudo-arclength tubes
    (:func:`sagedu.continuation.follow_arclength_tubes`) through its first fold and, where it
    comes back, to the pose's value again: the fold, located and certified (Moore-Spence), is
    placed inside a tube of the chain (so on this branch), and any other solution at the pose
    found inside a tube after the turn is proved to be the same branch (the partner). With
    ``--fast``, the float pseudo-arclength continuation (numerical)."""
    from sagedu.analyses._branch_stability import branch_stability
    from sagedu.analyses._folds import locate_fold
    from sagedu.analyses._ik_search import ik_solutions
    from sagedu.continuation._arc_tubes import follow_arclength_tubes
    from sagedu.continuation._arclength import follow_arclength
    from sagedu.continuation._continuation import sampled_branch
    from sagedu.errors import InvalidInputError, NoSolutionError
    from sagedu.model.robots import load

    if args.L0 is not None:
        return _fold_fk(args)
    if args.along not in COORDS:
        raise InvalidInputError(f"--along {args.along}: with --pose the moving parameter is a "
                                f"pose coordinate ({', '.join(COORDS)}); a length L0_i moves "
                                "with --L0 (the FK branches)")
    robot = load(args.robot)
    pose = pose_from(args.pose)
    k_along = COORDS.index(args.along)
    start = args.pose[k_along] if k_along < len(args.pose) else "0"  # angles default to 0
    lo, hi = fold_range(args, start)
    h = _IK_STEP if args.step is None else args.step
    folds: list[dict] = []
    missing: list[str] = []
    branches: list[dict] = []
    how = "float pseudo-arclength" if args.fast else "proved tubes"
    with progress(args, "sagedu fold") as bar:
        try:
            sols = ik_solutions(robot, pose, seed=args.seed,
                                max_length=math.inf if args.no_limit else args.max_length,
                                progress=search_status(bar, "IK search"))
            if not len(sols):
                raise NoSolutionError(f"no IK solution at {pose} ({sols.starts} starts): "
                                      "nothing to follow")
            for k, s in enumerate(sols, start=1):
                bar.set(f"branch {k} of {len(sols)}: following {args.along} in [{lo:g}, "
                        f"{hi:g}] in {how} ({len(folds)} fold(s) located)")
                chain = None
                if args.fast:
                    b = follow_arclength(s.system, s.u, args.along, direction=args.direction,
                                         h=h, max_folds=1, bounds=(lo, hi))
                    followed = {"evidence": b.evidence, "kind": "float pseudo-arclength",
                                "tubes": 0, "steps": len(b.points) - 1, "seconds": b.seconds}
                else:
                    chain = follow_arclength_tubes(s.system, s.u, args.along,
                                                   direction=args.direction, step=h,
                                                   max_folds=1, bounds=(lo, hi),
                                                   returns_to=float(Decimal(start)))
                    b = sampled_branch(chain)
                    followed = chain.to_dict()
                # what backs "this is one branch" (the fold has its own evidence)
                entry: dict[str, Any] = {"branch": k, "evidence": followed["evidence"],
                                         "followed": followed}
                branches.append(entry)
                if chain is not None:
                    entry["partners"] = _partners(chain, sols, k - 1)
                if not b.folds:
                    missing.append(f"branch {k}: no fold of {args.along} in [{lo:g}, {hi:g}] "
                                   f"({b.stopped})")
                    continue
                bar.set(f"branch {k} of {len(sols)}: locating the fold to {args.dps} digits "
                        f"and classifying it ({len(folds)} fold(s) located)")
                i = b.folds[0].index
                f = locate_fold(b.system_at(i), b.points[i].u, args.along, dps=args.dps)
                # with the fold's own evidence, and the branch's stability at its start (the
                # certified IK solution), before, at and past the fold
                d = {**f.to_dict(branch=k), "followed": followed,
                     "stability": branch_stability(s, b, f)}
                if chain is not None:
                    d["in_tube"] = _fold_in_tube(chain, f)
                    d["partners"] = entry["partners"]
                folds.append(d)
        except KeyboardInterrupt:
            bar.close()
            _fold_report(args, robot, folds, missing, branches, partial=True)
            raise
    return _fold_report(args, robot, folds, missing, branches)


def _aug_ball(chain: Any, system: Any, sol: Any) -> tuple[Any, Any]:
    """A certified solution of the square system (at the start's pose) as a point of the
    chain's augmented unknowns, with the radius of its Kantorovich ball; the angles and the
    parameter (float64 values of the pose's exact ones) with a margin of 1e-12."""
    import numpy as np

    aug = system.free(chain.parameter)
    q, L0, Fx, Fz, al = sol.system.unpack(np.asarray(sol.u, dtype=float))
    y = aug.pack(q=q, L0=L0, Fx=Fx, Fz=Fz, alpha=al).astype(float)
    rad = np.full(aug.n_unknowns, 1e-12)
    cert = sol.certificate
    for j, nm in enumerate(sol.system.names):
        if nm in aug.names:
            rad[aug.index(nm)] = float(cert.existence_radius) * float(cert.scale[j])
    return y, rad


def _partners(chain: Any, sols: Any, own: int) -> list[dict]:
    """The other solutions at the pose that lie inside a tube of this branch's chain: proved
    to be on the same branch (module docstring of :mod:`sagedu.continuation._arc_tubes`)."""
    out = []
    for j, other in enumerate(sols):
        if j == own or not other.certificate.certified:
            continue
        y, rad = _aug_ball(chain, chain.system, other)
        t = chain.locate(y, radius=rad)
        if t is not None:
            past = any(t > turn.last for turn in chain.turns)
            out.append({"solution": j + 1, "tube": t, "past_turn": past,
                        "evidence": chain.evidence})
    return out


def _fold_in_tube(chain: Any, fold: Any) -> dict:
    """Whether the located fold's certified ball lies inside a tube of the chain (then the
    fold is this branch's turn), and the turn's enclosure from the tubes."""
    import numpy as np

    tube = None
    if fold.certified and fold.certificate is not None and \
            list(fold.aug.names) == list(chain.system.free(chain.parameter).names):
        n = len(fold.aug.names)
        rad = float(fold.certificate.existence_radius) * np.asarray(
            fold.certificate.scale, dtype=float)[:n]
        tube = chain.locate(fold.y[:n], radius=rad)
    turn = chain.turns[0] if chain.turns else None
    return {"tube": tube, "contained": tube is not None,
            "turn": None if turn is None else turn.to_dict(),
            "evidence": chain.evidence if tube is not None else "numerical"}


def _fold_fk(args: argparse.Namespace) -> int:
    """``fold ROBOT --L0 ... --along L0_i``: every FK solution at the lengths followed to its
    branch's end: the section IV.A study (:func:`sagedu.paper.cogiro_fk_singularities`) on
    this robot, its starting solutions from this command's search."""
    from sagedu.analyses._fk_search import fk_search
    from sagedu.errors import Interrupted, InvalidInputError, NoSolutionError
    from sagedu.model.robots import load
    from sagedu.paper._paper import cogiro_fk_singularities
    from sagedu.systems._constructors import fk_system

    robot = load(args.robot)
    if args.along in COORDS:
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
    bounds = fold_range(args, args.L0[i - 1], (0.1, 3.0 * start), "the starting")
    with progress(args, "sagedu fold") as bar:
        try:
            sols = fk_search(robot, args.L0, seed=args.seed, max_starts=args.max_starts,
                             time_limit=args.time_limit, above_anchors=args.above_anchors,
                             progress=search_status(bar, "FK search"))
        except Interrupted:
            bar.close()
            print("sagedu: interrupted during the FK search: no branch followed yet",
                  file=sys.stderr)
            raise
        if not len(sols):
            raise NoSolutionError(f"no FK solution at these lengths ({sols.starts} starts): "
                                  "nothing to follow")

        def status(k: int, total: int, text: str) -> None:
            bar.set(f"{text} in [{bounds[0]:g}, {bounds[1]:g}], locating its folds to "
                    f"{args.dps} digits")

        # the study itself, not a copy of it: the robot as written (its exact data, the
        # suspended restriction dropped by Robot.replace with --past-anchors)
        ends = interruptible(bar, lambda part: _fold_fk_report(args, part),
                             lambda: cogiro_fk_singularities(
                                 args.L0, robot=robot, suspended=not args.past_anchors,
                                 param=args.along, direction=args.direction, bounds=bounds,
                                 dps=args.dps, max_folds=args.max_folds,
                                 perturb=not args.no_perturb, seed=args.seed, solutions=sols,
                                 h=args.step, cache=False, progress=status,
                                 certified=not getattr(args, "fast", False),
                                 max_tubes=args.max_tubes))
    return _fold_fk_report(args, ends)


def _fold_fk_report(args: argparse.Namespace, ends: Any) -> int:
    """Print the FK branch ends; status 1 if an end is neither certified nor explained."""
    if args.json:
        # every branch end, fold, pair, partner chain and new solution states its own
        # evidence in its to_dict (sagedu.analyses.BranchEnds.to_dict)
        print_json(ends.to_dict())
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
            ev = d.get("evidence")
            words = "" if ev is None else f"; {evidence_words(ev)}"
            fw = d["followed"]
            print(f"branch {e.index + 1}: {what}{diag}{pair}{back}{words}; followed: "
                  f"{fw['evidence']} ({fw['tubes']} tubes, {fw['seconds']:.1f} s)")
            print(f"  {branch_stability_words(d['stability'], ends.parameter)}")
        counts = ends.counts()
        print("counts: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
        print(STABILITY_LEGEND)
    bad = [e for e in ends.ends if not (e.certified or e.end in _EXPLAINED_ENDS)]
    for e in bad:
        print(f"sagedu: branch {e.index + 1}: end {e.end!r} neither certified nor explained "
              f"({e.reason})", file=sys.stderr)
    return 1 if bad else 0


def _fold_report(args: argparse.Namespace, robot: Any, folds: list[dict], missing: list[str],
                 branches: list[dict] | None = None, partial: bool = False) -> int:
    if args.json:
        print_json({"robot": robot.name, "folds": folds, "no_fold": missing,
                    "branches": branches or [], "partial": partial})
    else:
        for f in folds:
            print(f"branch {f['branch']}: fold at {f['parameter']} = {f['value']} "
                  f"({f['digits']} digits, certified {f['certified']}, radius "
                  f"{f['radius']:.1e}); type {f['type']}, det J = {f['det_J']:.6g}, "
                  f"min Fx = {f['min_Fx']:.6g} N; {evidence_words(f['evidence'])}")
            print(f"  {_followed_words(f)}")
            print(f"  {branch_stability_words(f['stability'], f['parameter'])}")
        if folds:
            print(STABILITY_LEGEND)
    for m in missing:
        print(f"sagedu: {m}", file=sys.stderr)
    return 1 if missing else 0


def _followed_words(f: dict) -> str:
    """How the branch was followed, and whether its fold is proved on it, in words."""
    fw = f["followed"]
    if fw["evidence"] != "proved":
        return (f"followed by {fw['kind']} ({fw['steps']} steps, {fw['seconds']:.2f} s): "
                f"{evidence_words(fw['evidence'])}")
    text = (f"followed in {fw['tubes']} proved tubes ({fw['seconds']:.2f} s): one branch, "
            f"{evidence_words(fw['evidence'])}")
    it = f.get("in_tube") or {}
    if it.get("contained"):
        text += f"; the certified fold lies in tube {it['tube']} (on this branch)"
    for p in f.get("partners", []):
        text += (f"; solution {p['solution']} at the pose lies in tube {p['tube']}"
                 + (" past the turn (the partner branch is this curve, proved)"
                    if p["past_turn"] else " (on this branch, proved)"))
    return text


def add(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``fold`` command."""
    fold = command(
        subparsers, "fold", "locate and certify where IK or FK branches meet",
        "With --pose: from each IK solution at the pose, follow its branch along "
                    "one pose coordinate in proved pseudo-arclength tubes through its fold "
                    "(--fast: the float continuation), locate the first fold to many "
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
    add_pose(start, False, "; the IK solutions there are followed along a pose coordinate")
    add_lengths(start, False, "; every FK solution there is followed along a length L0_i to "
                              "its branch's end (paper section IV.A): a certified fold, the "
                              "range's end or an explained stop")
    fold.add_argument("--along", required=True, type=_along, metavar="PARAM",
                      help=f"the parameter that moves: a pose coordinate ({', '.join(COORDS)})"
                           " with --pose, a length L0_1 ... L0_n with --L0")
    add_length_limit(fold)
    fold.add_argument("--range", nargs=2, type=decimal_arg, metavar=("LO", "HI"),
                      help="range of the parameter to explore, in either order, around its "
                           "starting value (default: +-1 around a coordinate; 0.1 m to 3 "
                           "times the starting length)")
    fold.add_argument("--direction", type=int, choices=[1, -1], default=1,
                      help="which way to start along the branch: +1 (default) or -1 (the "
                           "sign of the first arclength step in the parameter; the paper "
                           "decreases L0_1: -1)")
    fold.add_argument("--max-folds", type=count_arg, default=4, metavar="N",
                      help="--L0: folds followed per branch, the first and the partner chain "
                           "after it (default 4)")
    flag(fold, "--no-perturb", help="--L0: skip the paper's perturbation check (lengths moved by "
                                    "< 0.01 mm, homotopy back) at each first fold")
    flag(fold, "--above-anchors", help="--L0: the FK search finds " + ABOVE_ANCHORS_HELP)
    flag(fold, "--past-anchors", help="--L0: follow the branches on where an attachment rises "
                                      "above its anchor's height (eq. 2 holds there; a suspended "
                                      "robot's model stops at that edge, end 'model_edge')")
    add_budget(fold, 100_000, "--L0: at most N starts of the FK search (default 100000; it "
                              "stops earlier by its completeness estimate)",
               "--L0: stop the FK search after that many seconds")
    fold.add_argument("--step", type=positive_arg, default=None,
                      help=f"initial arclength step (scaled units; default {_IK_STEP} with "
                           "--pose, that of sagedu.analyses.follow_to_ends, 0.02, with --L0)")
    flag(fold, "--fast", help="follow by the float continuation only, instead of proved tubes "
                              "(the default): with --pose each branch by the float "
                              "pseudo-arclength continuation, with --L0 every branch; each "
                              "branch's 'followed' evidence is then 'numerical'")
    fold.add_argument("--max-tubes", type=count_arg, default=COGIRO_MAX_TUBES, metavar="N",
                      help="--L0: proved parameter tubes per branch, from its start (default "
                           f"{COGIRO_MAX_TUBES}; the rest of the branch is the float "
                           "continuation's, as its 'followed' pieces say)")
    lo, hi = DPS_RANGE
    fold.add_argument("--dps", type=dps_arg, default=40,
                      help=f"mpmath digits of the fold location, {lo} to {hi} (default 40; "
                           "about dps - 5 digits are certified)")
    add_seed(fold, "seed of the IK or FK search's random starts (default 0)")
    add_json(fold, ": the folds (value, digits, certified, radius, type, det J, min Fx, "
                   "evidence, stability; with --pose also followed: evidence, tubes, "
                   "seconds, and in_tube: the certified fold inside a proved tube) and the "
                   "branches without a fold; with --pose 'branches' (per IK solution: "
                   "followed, partners: the other solutions proved on the same branch); "
                   "with --L0 also "
                   "'branches' (per starting FK solution: pose, end, value, digits, certified, "
                   "type, det_J_FK, det_J, cond_J_IK, max_Fx, pair, partner_chain, evidence, "
                   "stability, followed: evidence, tubes, seconds, pieces) and 'counts'; each "
                   "stability has the verdicts at the start, "
                   "before_end (the last regular point), end (the fold) and past_end")
