"""Layer 5, continuation: the warm-started step-halving walk, the paper's certified steps, pseudo-
arclength through folds, and Krawczyk tubes (over parameter steps, and in pseudo-arclength
through folds).
"""

from sagedu.continuation._arc_tubes import (
    ArcTube,
    ArcTubeBranch,
    ArcTurn,
    follow_arclength_tubes,
)
from sagedu.continuation._arclength import (
    follow_arclength,
)
from sagedu.continuation._bracket import (
    bracket_fraction,
    bracket_point,
    sign_brackets,
)
from sagedu.continuation._continuation import (
    END_CODES,
    Branch,
    BranchPoint,
    Event,
    branch_values,
    crossings,
    follow_certified,
    platform_angles,
    point_diagnostics,
    sampled_branch,
)
from sagedu.continuation._corrector import (
    RESIDUAL_TOL,
    STEP_TOL,
    Correction,
    bordered_tangent,
    correct,
    null_vector,
)
from sagedu.continuation._curves import (
    Curve,
    CurveEvent,
    solve_square,
    trace_curve,
)
from sagedu.continuation._tubes import (
    Tube,
    TubeBranch,
    follow_tubes,
    parametric_krawczyk,
    start_enclosure,
)
from sagedu.continuation._walk import (
    Walk,
    branch_start,
    check_parameter,
    walk,
)

__all__ = [
    "follow_arclength",
    "sign_brackets",
    "bracket_fraction",
    "bracket_point",
    "BranchPoint",
    "Event",
    "Branch",
    "branch_values",
    "follow_certified",
    "point_diagnostics",
    "sampled_branch",
    "END_CODES",
    "crossings",
    "platform_angles",
    "Correction",
    "correct",
    "bordered_tangent",
    "null_vector",
    "STEP_TOL",
    "RESIDUAL_TOL",
    "Curve",
    "CurveEvent",
    "trace_curve",
    "solve_square",
    "Tube",
    "TubeBranch",
    "follow_tubes",
    "parametric_krawczyk",
    "start_enclosure",
    "check_parameter",
    "branch_start",
    "Walk",
    "walk",
    "ArcTube",
    "ArcTurn",
    "ArcTubeBranch",
    "follow_arclength_tubes",
]
