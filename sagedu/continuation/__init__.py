"""Layer 5, continuation: the warm-started step-halving walk, the paper's certified steps, pseudo-
arclength through folds (one corrector), the sign-change bracket, Krawczyk tubes, and the tracing
of curves one equation short of square.
"""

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
    branch_start,
    branch_values,
    crossings,
    follow_certified,
    platform_angles,
    point_diagnostics,
    walk,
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
    "Correction",
    "correct",
    "bordered_tangent",
    "null_vector",
    "STEP_TOL",
    "RESIDUAL_TOL",
    "sign_brackets",
    "bracket_fraction",
    "bracket_point",
    "Curve",
    "CurveEvent",
    "trace_curve",
    "solve_square",
]
