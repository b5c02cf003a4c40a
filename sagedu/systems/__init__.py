"""Layer 3, systems: square systems with named unknowns and parameters (``ik_system``,
``fk_system``, ``System.free``), and the augmented systems of a plane of poses (``Plane``,
``plane_system``, ``full_system``, ``Pinned``, ``LengthCurve``).
"""

from sagedu.systems._augmented import (
    LengthCurve,
    Pinned,
    Plane,
    full_system,
    plane_system,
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
    "Plane",
    "plane_system",
    "full_system",
    "Pinned",
    "LengthCurve",
]
