"""sagedu: kinematics and singularities of cable-driven parallel robots with sagging cables.

Reproduces and extends J-P. Merlet, "Singularity of cable-driven parallel robot with sagging
cables: preliminary investigation", ICRA 2019. Modules follow the paper's concepts:

* :mod:`sagedu.cable` -- the Irvine elastic catenary (eq. 2);
* :mod:`sagedu.symbolic` -- SymPy derivation of the partials and of the blocks of eq. 6-7;
* :mod:`sagedu.pose`, :mod:`sagedu.robot`, :mod:`sagedu.robots` -- poses, robots, presets;
* :mod:`sagedu.kinematics` -- the IK and FK residual systems and their Jacobians.
"""

from . import robots
from .backend import backend_of
from .cable import cable_ends, cable_forces, cable_shape, irvine, irvine_jacobian
from .errors import (
    ConvergenceError,
    InvalidInputError,
    InvalidRobotError,
    IrvineSingularityError,
    NoSolutionError,
    SageduError,
    UnknownPresetError,
)
from .kinematics import (
    FK_LAYOUT,
    IK_LAYOUT,
    Layout,
    as_mpmatrix,
    cable_angles,
    fk_jacobian,
    fk_residual,
    ik_jacobian,
    ik_jacobian_tau_beta,
    ik_residual,
    ik_residual_tau_beta,
    kinematic_blocks,
    wrench_matrix,
)
from .pose import Pose
from .robot import Robot

__version__ = "0.1.0"

__all__ = [
    "robots",
    "backend_of",
    "irvine",
    "irvine_jacobian",
    "cable_shape",
    "cable_ends",
    "cable_forces",
    "SageduError",
    "InvalidInputError",
    "InvalidRobotError",
    "UnknownPresetError",
    "IrvineSingularityError",
    "ConvergenceError",
    "NoSolutionError",
    "Layout",
    "IK_LAYOUT",
    "FK_LAYOUT",
    "ik_residual",
    "ik_jacobian",
    "ik_residual_tau_beta",
    "ik_jacobian_tau_beta",
    "fk_residual",
    "fk_jacobian",
    "wrench_matrix",
    "kinematic_blocks",
    "cable_angles",
    "as_mpmatrix",
    "Pose",
    "Robot",
]
