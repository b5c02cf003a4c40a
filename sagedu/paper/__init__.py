"""Layer 7, the paper: its experiments as workflows and constants, its two solved states, its table
of numbers (``sagedu reproduce``) and its figures (:mod:`sagedu.paper.figures`, loaded on first
use: it needs matplotlib).
"""

from sagedu.paper._examples import (
    marionet_ik,
    symmetric_fk,
    symmetric_ik,
    symmetric_state,
)
from sagedu.paper._paper import (
    COGIRO_COMBINED_BOX,
    COGIRO_L0,
    COGIRO_L0_MIN_TENSION,
    COGIRO_MAX_TUBES,
    COGIRO_POSE,
    MARIONET_POSE,
    MARIONET_POSE_TEXT,
    MARIONET_SECTION_BOX,
    PAPER_IV_COUNTS,
    PAPER_IV_PAIRS,
    PAPER_TABLE_III,
    PAPER_TABLE_IV,
    cogiro_combined_search,
    cogiro_fk_singularities,
    cogiro_fk_study,
    cogiro_lengths,
    cond_J_IK_along,
    figure_5_branch,
    first_fold,
    format_tables_III_IV,
    marionet_branches,
    symmetric_solution,
    table_III,
    table_IV,
    taut_and_sagging,
    up_to_fold,
)
from sagedu.paper._reproduce import (
    PAPER,
    SECTIONS,
    Row,
    format_table,
    reproduce,
)
from sagedu.paper._stability_iv import (
    COGIRO_LENGTH_SETS,
    cogiro_fold_stability,
    cogiro_jump,
    cogiro_stable_counts,
    format_stability_IV,
    reference_branch,
)

__all__ = [
    "symmetric_state",
    "symmetric_ik",
    "symmetric_fk",
    "marionet_ik",
    "MARIONET_POSE",
    "MARIONET_POSE_TEXT",
    "MARIONET_SECTION_BOX",
    "COGIRO_POSE",
    "symmetric_solution",
    "marionet_branches",
    "first_fold",
    "up_to_fold",
    "cogiro_lengths",
    "COGIRO_L0",
    "COGIRO_L0_MIN_TENSION",
    "COGIRO_MAX_TUBES",
    "PAPER_IV_COUNTS",
    "cogiro_fk_singularities",
    "PAPER_TABLE_III",
    "PAPER_TABLE_IV",
    "PAPER_IV_PAIRS",
    "table_III",
    "table_IV",
    "format_tables_III_IV",
    "taut_and_sagging",
    "figure_5_branch",
    "cond_J_IK_along",
    "cogiro_fk_study",
    "COGIRO_COMBINED_BOX",
    "cogiro_combined_search",
    "Row",
    "reproduce",
    "format_table",
    "SECTIONS",
    "PAPER",
    "cogiro_fold_stability",
    "cogiro_stable_counts",
    "cogiro_jump",
    "format_stability_IV",
    "COGIRO_LENGTH_SETS",
    "reference_branch",
]


def __getattr__(name: str):
    # figures need optional libraries: imported on first attribute access
    if name in ('figures',):
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
