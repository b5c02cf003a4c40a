"""Layer 3, systems: square systems with named unknowns and parameters (``ik_system``,
``fk_system``, ``System.free``); the augmented systems of a fold (``MooreSpence``,
``DeterminantSystem``).
"""

from sagedu.systems._fold_systems import (
    DeterminantSystem,
    MooreSpence,
)
from sagedu.systems._system import (
    OneEquationMore,
    System,
    fk_system,
    ik_system,
    parameter_name,
    scaled_jacobian,
    state_value,
)

__all__ = [
    "System",
    "ik_system",
    "fk_system",
    "parameter_name",
    "state_value",
    "OneEquationMore",
    "scaled_jacobian",
    "MooreSpence",
    "DeterminantSystem",
]
