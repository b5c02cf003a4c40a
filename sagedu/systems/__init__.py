"""Layer 3, systems: the protocol every system satisfies (``SquareSystem``), square systems
with named unknowns and parameters (``ik_system``, ``fk_system``, ``System.free``), and the
state of a solution by name.
"""

from sagedu.systems._constructors import fk_system, ik_system
from sagedu.systems._evaluator import Evaluator, evaluator_for
from sagedu.systems._parameters import parameter_name, state_value
from sagedu.systems._protocol import (
    DifferentiableSystem,
    OneEquationMore,
    SquareSystem,
    scaled_jacobian,
)
from sagedu.systems._state import StateView
from sagedu.systems._system import System

__all__ = [
    "SquareSystem",
    "DifferentiableSystem",
    "System",
    "ik_system",
    "fk_system",
    "parameter_name",
    "state_value",
    "OneEquationMore",
    "scaled_jacobian",
    "StateView",
    "Evaluator",
    "evaluator_for",
]
