"""Layer 5, continuation: the warm-started step-halving walk, the paper's certified steps, pseudo-
arclength through folds, and Krawczyk tubes.
"""

from sagedu.continuation._continuation import (
    END_CODES,
    Branch,
    BranchPoint,
    Event,
    branch_values,
    crossings,
    follow_arclength,
    follow_certified,
    platform_angles,
    point_diagnostics,
)
from sagedu.continuation._tubes import (
    Tube,
    TubeBranch,
    follow_tubes,
)
from sagedu.continuation._walk import (
    Walk,
    branch_start,
    check_parameter,
    walk,
)

__all__ = [
    "branch_start",
    "BranchPoint",
    "Event",
    "Branch",
    "branch_values",
    "follow_certified",
    "follow_arclength",
    "point_diagnostics",
    "walk",
    "END_CODES",
    "crossings",
    "platform_angles",
    "Tube",
    "TubeBranch",
    "follow_tubes",
    "Walk",
    "check_parameter",
]
