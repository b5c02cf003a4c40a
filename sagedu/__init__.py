"""sagedu: kinematics and singularities of cable-driven parallel robots with sagging cables.

Reproduces and extends J-P. Merlet, "Singularity of cable-driven parallel robot with sagging
cables: preliminary investigation", ICRA 2019. The subpackages are the layers of the paper's
story, in the order a reader meets them (ARCHITECTURE.md):

* :mod:`sagedu.numbers` -- float64, mpmath and arb balls behind one code path; exact data;
* :mod:`sagedu.model` -- the Irvine cable (eq. 2), poses, robots and presets (Tables I, II),
  the kinematic residuals and Jacobians (eq. 2-7), and the SymPy source of every derivative;
* :mod:`sagedu.compiled` -- the same generated kernels compiled (numba), a backend;
* :mod:`sagedu.systems` -- square systems with named unknowns and parameters;
* :mod:`sagedu.solvers` -- Newton in any precision, Kantorovich and Krawczyk certificates;
* :mod:`sagedu.continuation` -- branches followed along a parameter, through folds;
* :mod:`sagedu.analyses` -- all-solutions searches, singularities, branch ends,
  cross-sections, paths, combined singularities;
* :mod:`sagedu.paper` -- the paper's experiments, its numbers and figures;
* :mod:`sagedu.presentation` -- drawing, the notebook apps, the web app, progress;
* :mod:`sagedu.cli` -- the ``sagedu`` command.

Every claim that sagedu reports says what backs it (:mod:`sagedu.evidence`).

``import sagedu`` imports neither matplotlib nor ipywidgets: ``sagedu.plots``,
``sagedu.widgets`` and ``sagedu.figures`` are loaded on first use. The import paths of the
flat layout before the subpackages (``sagedu.workspace``...) still work, with a
``DeprecationWarning`` naming the new one (``sagedu._compat``).
"""

from importlib import metadata as _metadata

from sagedu import (
    analyses,
    continuation,
    errors,
    evidence,
    memo,
    model,
    numbers,
    paper,
    solvers,
    systems,
)
from sagedu._compat import MOVED as _MOVED
from sagedu._compat import install as _install_old_paths
from sagedu._compat import old_module as _old_module
from sagedu.analyses import (
    Classification,
    Fold,
    Solution,
    SolutionSet,
    classify,
    fk_search,
    fk_solutions,
    ik_solutions,
    locate_fold,
)
from sagedu.continuation import Branch, follow_arclength, follow_certified
from sagedu.errors import (
    ConvergenceError,
    InvalidInputError,
    InvalidRobotError,
    IrvineSingularityError,
    NoSolutionError,
    SageduError,
    UnknownPresetError,
)
from sagedu.model import (
    FK_LAYOUT,
    IK_LAYOUT,
    Layout,
    Pose,
    Robot,
    as_mpmatrix,
    cable_angles,
    cable_ends,
    cable_forces,
    cable_shape,
    fk_jacobian,
    fk_residual,
    ik_jacobian,
    ik_jacobian_tau_beta,
    ik_residual,
    ik_residual_tau_beta,
    irvine,
    irvine_jacobian,
    kinematic_blocks,
    robots,
    wrench_matrix,
)
from sagedu.numbers import backend_of
from sagedu.presentation import ci_mode, sweep_points
from sagedu.solvers import (
    Certificate,
    KrawczykResult,
    NewtonResult,
    certified_solution,
    certify,
    krawczyk,
    newton,
    numerical_rank,
    polish,
)
from sagedu.systems import System, fk_system, ik_system

_install_old_paths()

try:  # the version is pyproject.toml's, read from the installed metadata
    __version__ = _metadata.version("sagedu")
except _metadata.PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0+unknown"

__all__ = [
    # the layers
    "numbers", "model", "systems", "solvers", "continuation", "analyses", "paper", "errors",
    "evidence", "memo", "robots", "backend_of", "ci_mode", "sweep_points",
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

#: names loaded on first use (they import matplotlib or ipywidgets)
_LAZY = {"plots": "sagedu.presentation.plots", "widgets": "sagedu.presentation.widgets",
         "figures": "sagedu.paper.figures", "presentation": "sagedu.presentation",
         "compiled": "sagedu.compiled", "cli": "sagedu.cli"}


def __getattr__(name: str):
    import importlib

    if name in _LAZY:
        return importlib.import_module(_LAZY[name])
    if name in _MOVED:  # a module of the old flat layout: its stand-in, with a warning
        return _old_module(name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
