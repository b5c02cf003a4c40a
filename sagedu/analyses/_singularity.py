"""Transitional: the names that :mod:`sagedu.analyses._workspace` and
:mod:`sagedu.analyses._fk_curves` still import from here (issue 18 split this module).

The singularity module became four rooms: the rank rule (:mod:`sagedu.solvers._rank`), the
augmented systems (:mod:`sagedu.systems._fold_systems`), the classification
(:mod:`sagedu.analyses._classify`) and fold location (:mod:`sagedu.analyses._folds`). Delete
this file once those two modules import from there.
"""

from __future__ import annotations

from sagedu.analyses._classify import classify
from sagedu.systems._fold_systems import MooreSpence

__all__: list[str] = []

_REEXPORTED = (MooreSpence, classify)
