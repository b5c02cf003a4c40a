"""What backs a claim: every solution, fold, rank, type, path and negative result says it.

Four labels, from strongest to weakest:

* ``"proved"`` -- a theorem about the true object: the claim holds on a certified enclosure
  (a Kantorovich ball or a Krawczyk box that contains the true root, proved in ball arithmetic
  about the robot as written in its file);
* ``"proved_at_point"`` -- a theorem about a computed point only (e.g. a rank proved at the
  centre of an enclosure, or at a float Newton point that is not a certified root): true of
  that point, not of the true object;
* ``"numerical"`` -- floating-point evidence only (float64 or mpmath without a proof);
* ``"searched"`` -- a negative result ("no further solution", "no combined singularity")
  within a stated region and budget: nothing was found there, which is not a proof of absence.
"""

from __future__ import annotations

from typing import Literal, get_args

__all__ = ["Evidence", "EVIDENCE", "PROVED", "PROVED_AT_POINT", "NUMERICAL", "SEARCHED",
           "weakest", "describe", "check"]

Evidence = Literal["proved", "proved_at_point", "numerical", "searched"]

PROVED: Evidence = "proved"
PROVED_AT_POINT: Evidence = "proved_at_point"
NUMERICAL: Evidence = "numerical"
SEARCHED: Evidence = "searched"

#: the labels, strongest first
EVIDENCE: tuple[Evidence, ...] = get_args(Evidence)

_WORDS = {
    "proved": "proved (on a certified enclosure of the true solution)",
    "proved_at_point": "proved at a computed point (not about the true solution)",
    "numerical": "numerical (floating-point evidence only)",
    "searched": "searched (nothing found within the stated region and budget; not a proof)",
}


def check(label: str) -> Evidence:
    """``label`` if it is one of the four labels, else ``ValueError``.

    >>> check("proved")
    'proved'
    """
    if label not in EVIDENCE:
        raise ValueError(f"evidence must be one of {EVIDENCE}, not {label!r}")
    return label  # type: ignore[return-value]


def weakest(*labels: Evidence) -> Evidence:
    """The weakest of several labels: a claim built on several others is as strong as its
    weakest part (``"searched"`` is a different kind, and counts as the weakest).

    >>> weakest("proved", "proved_at_point", "proved")
    'proved_at_point'
    """
    if not labels:
        raise ValueError("weakest() needs at least one label")
    return max((check(x) for x in labels), key=EVIDENCE.index)


def describe(label: Evidence) -> str:
    """The label in words, for text output and notebooks.

    >>> describe("numerical")
    'numerical (floating-point evidence only)'
    """
    return _WORDS[check(label)]
