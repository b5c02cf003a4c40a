"""A search's solutions on the command line (``sagedu ik`` and ``sagedu fk``): a status line
while it runs, then a table with each certificate and its evidence, or one JSON object."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

from sagedu.cli._common import (
    STABILITY_LEGEND,
    evidence_words,
    interruptible,
    print_json,
    progress,
    search_status,
    stability_words,
)
from sagedu.evidence import SEARCHED, describe

__all__ = ["run_search", "report", "solutions_table"]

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


def _stability_line(s: Any) -> str:
    """The solution's verdict (its ``stability``, the same as in its ``to_dict``)."""
    from sagedu.analyses._branch_stability import stability_dict

    return f"  stability: {stability_words(stability_dict(s.stability))}"


def solutions_table(sols: Any, kind: str) -> str:
    """Plain-text listing of IK or FK solutions with their certificates, evidence and
    stability verdicts."""
    lines = []
    for k, s in enumerate(sols, start=1):
        c = s.certificate
        ev = s.evidence
        lines.append(f"solution {k}: certified {c.certified} (h = {c.h:.2e}, radius "
                     f"{c.existence_radius:.1e}, {c.digits} digits); {evidence_words(ev)}")
        lines.append(_stability_line(s))
        lines += _state_lines(s.state, kind)
    for k, s in enumerate(getattr(sols, "singular", ()), start=1):
        c = s.classification
        ev = s.evidence
        lines.append(f"singular solution {k}: NOT certified (rank J = {c.rank_J}, rank "
                     f"J_{kind} = {s.rank} of {s.n_unknowns}; residual {s.residual_norm:.1e}): "
                     f"{s.reason}; {evidence_words(ev)}")
        lines.append(_stability_line(s))
        lines += _state_lines(s.state, kind)
    if len(sols) or sols.singular:
        lines.append(_LEGEND)
        lines.append(STABILITY_LEGEND)
    return "\n".join(lines)


def run_search(args: argparse.Namespace, robot: Any, kind: str,
               run: Callable[[Callable[[Any], None]], Any], where: str = "") -> int:
    """Run a search with a status line; print its report, also the part found before
    Ctrl-C."""
    with progress(args, f"sagedu {kind.lower()}") as bar:
        sols = interruptible(bar, lambda part: report(args, robot, part, kind, where),
                             lambda: run(search_status(bar, f"{kind} search")))
    return report(args, robot, sols, kind, where)


def report(args: argparse.Namespace, robot: Any, sols: Any, kind: str, where: str = "") -> int:
    """Print a search's solutions as JSON (``--json``) or as a table.

    Each solution carries its own ``evidence`` (its ``to_dict()``); the list as a whole, "no
    other solution", is what the search found within its budget: the top-level ``evidence``
    is ``"searched"`` (:mod:`sagedu.evidence`), and the text says so in words."""
    stopped = sols.stopped + (" (partial result)" if sols.partial else "")
    if args.json:
        # the set's own dict: every solution with its evidence, the set's "searched" claim
        # with its region and budget, and the keys printed before (SolutionSet.to_dict)
        print_json({"robot": robot.name, **sols.to_dict()})
    else:
        sing = (f" and {len(sols.singular)} singular solution(s), not isolated or multiple, "
                f"not certified ({sols.singular_starts} starts reached one)"
                if sols.singular else "")
        print(f"{robot.name}: {len(sols)} certified {kind} solution(s){sing}{where} "
              f"({sols.starts} starts, {sols.seconds:.1f} s; stopped: {stopped})")
        if sols.hits:
            # coverage and Chao1 come from the same hit counts: one fact, stated once
            print(f"hit statistics: {sols.hit_summary()}; hits per solution "
                  f"{list(sols.hits)} (first found at start {list(sols.first_found)}; -1: "
                  "by branch hopping)")
        # the statement ends with its label in words: "...: searched (nothing found ...)"
        print(f"{sols.statement().replace(': ' + describe(SEARCHED), '')}; "
              f"{evidence_words(SEARCHED)}")
        table = solutions_table(sols, kind)
        if table:
            print(table)
    return 0
