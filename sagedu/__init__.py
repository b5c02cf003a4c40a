"""sagedu: kinematics and singularities of cable-driven parallel robots with sagging cables.

Reproduces and extends J-P. Merlet, "Singularity of cable-driven parallel robot with sagging
cables: preliminary investigation", ICRA 2019. Modules follow the paper's concepts:

* :mod:`sagedu.cable` -- the Irvine elastic catenary (eq. 2);
* :mod:`sagedu.symbolic` -- SymPy derivation of the partials and of the blocks of eq. 6-7;
* :mod:`sagedu.pose`, :mod:`sagedu.robot`, :mod:`sagedu.robots` -- poses, robots, presets;
* :mod:`sagedu.kinematics` -- the IK and FK residual systems and their Jacobians;
* :mod:`sagedu.systems`, :mod:`sagedu.newton`, :mod:`sagedu.certify` -- square systems, Newton
  in float64 and mpmath, Kantorovich and Krawczyk certificates in ball arithmetic;
* :mod:`sagedu.solutions` -- all-solutions searches for the IK and the FK;
* :mod:`sagedu.continuation`, :mod:`sagedu.singularity` -- branches, folds, classification;
* :mod:`sagedu.cable_models`, :mod:`sagedu.geometry` -- the three cable models side by side
  (Fig. 1), a robot's shape and the tangents of its parallel equivalent robot;
* :mod:`sagedu.paper`, :mod:`sagedu.reproduce`, :mod:`sagedu.figures` -- the paper's
  experiments, its table of numbers and its figures;
* :mod:`sagedu.plots`, :mod:`sagedu.widgets` -- drawing (matplotlib) and notebook apps
  (ipywidgets), imported on first use so that ``import sagedu`` needs neither;
* :mod:`sagedu.nbutil` -- the notebooks' run mode (:func:`ci_mode`) and demonstrations;
* :mod:`sagedu.cli` -- the ``sagedu`` command.
"""

from importlib import metadata as _metadata

from . import robots
from .backend import backend_of
from .cable import cable_ends, cable_forces, cable_shape, irvine, irvine_jacobian
from .certify import Certificate, KrawczykResult, certified_solution, certify, krawczyk
from .continuation import Branch, follow_arclength, follow_certified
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
from .nbutil import ci_mode, sweep_points
from .newton import NewtonResult, newton, polish
from .pose import Pose
from .robot import Robot
from .search import fk_search
from .singularity import Classification, Fold, classify, locate_fold, numerical_rank
from .solutions import Solution, SolutionSet, fk_solutions, ik_solutions
from .systems import System, fk_system, ik_system

try:  # the version is pyproject.toml's, read from the installed metadata
    __version__ = _metadata.version("sagedu")
except _metadata.PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0+unknown"

__all__ = [  # grouped by the module that defines each name
    "robots", "backend_of", "ci_mode", "sweep_points",
    # errors
    "SageduError", "InvalidInputError", "InvalidRobotError", "UnknownPresetError",
    "IrvineSingularityError", "ConvergenceError", "NoSolutionError",
    # cable (eq. 2)
    "irvine", "irvine_jacobian", "cable_shape", "cable_ends", "cable_forces",
    # kinematics (eq. 2-7)
    "Layout", "IK_LAYOUT", "FK_LAYOUT", "ik_residual", "ik_jacobian", "ik_residual_tau_beta",
    "ik_jacobian_tau_beta", "fk_residual", "fk_jacobian", "wrench_matrix", "kinematic_blocks",
    "cable_angles", "as_mpmatrix",
    # robots and poses
    "Pose", "Robot",
    # systems, Newton, certificates
    "System", "ik_system", "fk_system", "NewtonResult", "newton", "polish", "Certificate",
    "KrawczykResult", "certify", "krawczyk", "certified_solution",
    # searches, continuation, singularities
    "Solution", "SolutionSet", "ik_solutions", "fk_solutions", "fk_search", "Branch",
    "follow_certified", "follow_arclength", "Classification", "Fold", "classify", "locate_fold",
    "numerical_rank",
]


def __getattr__(name: str):
    # plots and widgets pull in matplotlib and ipywidgets: load them on first attribute access
    if name in ("plots", "widgets", "figures"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
