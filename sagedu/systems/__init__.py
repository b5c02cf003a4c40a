"""Layer 3, systems: the protocol every system satisfies (``SquareSystem``), square systems
with named unknowns and parameters (``ik_system``, ``fk_system``, ``System.free``), and the
state of a solution by name.
"""

from sagedu.systems._augmented import (
    LengthCurve,
    Pinned,
    Plane,
    full_system,
    plane_system,
)
from sagedu.systems._constructors import (
    exact_coordinates,
    fk_system,
    ik_system,
    ik_system_underdetermined,
)
from sagedu.systems._curve_systems import (
    CombinedSystem,
    FoldCurve,
    StabilityCurve,
)
from sagedu.systems._evaluator import (
    Evaluator,
    evaluator_for,
)
from sagedu.systems._fold_systems import (
    DeterminantSystem,
    MooreSpence,
)
from sagedu.systems._parameters import (
    parameter_name,
    parse_parameter,
    state_value,
)
from sagedu.systems._protocol import (
    DifferentiableSystem,
    OneEquationMore,
    SquareSystem,
    scaled_jacobian,
)
from sagedu.systems._state import (
    StateView,
)
from sagedu.systems._system import (
    System,
)

__all__ = [
    "Plane",
    "plane_system",
    "full_system",
    "Pinned",
    "LengthCurve",
    "ik_system",
    "fk_system",
    "ik_system_underdetermined",
    "exact_coordinates",
    "FoldCurve",
    "CombinedSystem",
    "StabilityCurve",
    "Evaluator",
    "evaluator_for",
    "MooreSpence",
    "DeterminantSystem",
    "parameter_name",
    "state_value",
    "parse_parameter",
    "SquareSystem",
    "DifferentiableSystem",
    "OneEquationMore",
    "scaled_jacobian",
    "StateView",
    "System",
]
