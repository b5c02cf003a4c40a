"""Write derivations/equations.tex from the SymPy expressions of sagedu.model.

Usage::

    python derivations/export_latex.py            # (re)write equations.tex
    python derivations/export_latex.py --check    # exit 1 if equations.tex is out of date

The text comes from :func:`sagedu.model.document`, the same pieces that the notebook
``irvine_and_jacobians.ipynb`` displays. The output depends on the SymPy version (named in the
file's second line): a different SymPy may print the same expressions differently.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sagedu.model import document

TARGET = Path(__file__).with_name("equations.tex")


def main(argv: list[str] | None = None) -> int:
    """Write (or with ``--check`` compare) ``equations.tex``; returns the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="do not write; exit 1 if the file differs from what would be written")
    parser.add_argument("-o", "--output", type=Path, default=TARGET, help="file to write")
    args = parser.parse_args(argv)
    text = document()
    if args.check:
        current = args.output.read_text() if args.output.exists() else ""
        if current != text:
            print(f"{args.output} is out of date: run python {Path(__file__).name}",
                  file=sys.stderr)
            return 1
        print(f"{args.output} is up to date")
        return 0
    args.output.write_text(text)
    print(f"wrote {args.output} ({len(text)} characters)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
