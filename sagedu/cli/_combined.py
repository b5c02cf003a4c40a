"""``sagedu combined [--short]``: COGIRO's FK fold curves searched for combined singularities
(:func:`sagedu.paper.cogiro_combined_search`, paper section IV.A's last claim)."""

from __future__ import annotations

import argparse
from typing import Any

from sagedu.cli._common import add_json, evidence_words, flag, print_json, quiet_parent, reported

__all__ = ["add"]


def _combined(args: argparse.Namespace) -> int:
    """``sagedu combined``: COGIRO's FK fold curves searched for combined singularities."""
    from sagedu.paper._paper import cogiro_combined_search

    return reported(args, "sagedu combined", _combined_report,
                    lambda status: cogiro_combined_search(short=args.short, progress=status))


def _combined_report(args: argparse.Namespace, search: Any) -> int:
    if args.json:
        print_json(search.to_dict())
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
            ev = f.get("evidence")
            print(f"  det J_IK = 0 at L0 = ({f['point'][0]:.10f}, {f['point'][1]:.10f}): "
                  f"certified {f['certified']} ({f['digits']} digits), {f['type']}, rank "
                  f"J_IK {f['ranks']['J_IK']}" + ("" if ev is None else f"; {evidence_words(ev)}"))
    return 0


def add(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``combined`` command."""
    cb = subparsers.add_parser(
        "combined", help="search COGIRO's FK fold curves for combined singularities",
        parents=[quiet_parent()],
        description="Trace the FK fold curve in (L0_1, L0_2) through every certified FK fold "
                    "of section IV (COGIRO), watch J_IK along it, and locate, certify and "
                    "classify every sign change of the square IK's determinant "
                    "(sagedu.paper.cogiro_combined_search).")
    flag(cb, "--short", help="only the FK branch from the IK pose (one fold, one curve)")
    add_json(cb, ": extent (per curve), found (located, certified, classified), summary")
    cb.set_defaults(func=_combined)
