"""``sagedu figures [--out DIR]``: the paper's Fig. 3, 4, 5 and 6 as PNG files
(:func:`sagedu.paper.figures.figures`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from sagedu.cli._common import command, progress

__all__ = ["add"]


def _out_dir(out: str) -> Path:
    """The figures' folder, created if need be; a file or an unwritable place is an error."""
    import os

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
    with progress(args, "sagedu figures") as bar:
        bar.set("following both IK branches of MARIONET-CRANE along x, tracing the "
                "cross-section, COGIRO's FK branches along L0_1 (section IV, cached), then "
                "drawing")
        paths = figures(out)
    for p in paths:
        print(p)
    return 0


def add(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``figures`` command."""
    fig = command(subparsers, "figures", "regenerate the paper's figures",
                  "Regenerate the paper's figures that sagedu reproduces (Fig. 3, Fig. 4 left "
                  "and right: the cross-section of sagedu.analyses; Fig. 5 and 6: COGIRO's FK "
                  "singularity, from the section IV experiment, kept on disk by sagedu.memo) "
                  "as PNG files.", _figures, robot=False)
    fig.add_argument("--out", default="figures",
                     help="output folder, created if need be (default: figures)")
