"""``sagedu reproduce [--only SECTION]``: the paper's numbers computed and compared, row by
row (:func:`sagedu.paper.reproduce`), each row with the evidence it rests on."""

from __future__ import annotations

import argparse

from sagedu.cli._common import add_json, command, dps_arg, print_json, progress

__all__ = ["add"]


def _reproduce(args: argparse.Namespace) -> int:
    """``sagedu reproduce``: the paper's numbers, as a table or JSON."""
    from sagedu.errors import Interrupted
    from sagedu.paper._reproduce import reproduce

    tables: dict = {}
    with progress(args, "sagedu reproduce") as bar:
        try:
            rows = reproduce(only=args.only, dps=args.dps, progress=bar.set, tables=tables)
        except Interrupted as exc:
            bar.close()
            if exc.partial:
                _rows_report(args, exc.partial, partial=True, tables=tables)
            raise
    return _rows_report(args, rows, tables=tables)


def _rows_report(args: argparse.Namespace, rows: list, partial: bool = False,
                 tables: dict | None = None) -> int:
    from sagedu.paper._reproduce import format_table

    tables = tables or {}
    if args.json:
        print_json({"rows": [r.to_dict() for r in rows], "partial": partial,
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


def add(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``reproduce`` command."""
    rep = command(subparsers, "reproduce", "compute the paper's numbers and compare",
                  "Compute every number of the paper that sagedu reproduces and print a table "
                  "(id, paper, computed, agreement, note). Ids are stable: see "
                  "sagedu.paper.", _reproduce, robot=False)
    rep.add_argument("--only", metavar="SECTION",
                     help="a section or prefix: III, III.A.1, III.A.2, IV, IV.A")
    rep.add_argument("--dps", type=dps_arg, default=40,
                     help="working digits of the section III computations (default 40, within "
                          "the supported 20..100; the ranks and types do not depend on it)")
    add_json(rep, ": the rows (id, quantity, paper, computed, agrees, note)")
