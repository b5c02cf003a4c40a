"""Interactive widgets for the notebooks (ipywidgets), one module per notebook app.

* ``_cable`` -- notebook 01: :func:`cable_explorer`, one sagging cable;
* ``_kinematics`` -- notebook 02: :func:`kinematics_explorer`, the IK
  solutions of a robot followed while sliders move the pose;
* ``_symmetric`` -- notebook 03: :func:`symmetric_explorer`, the symmetric
  robot of section III.A.1 near its parallel-robot singularity;
* ``_marionet_fold`` -- notebook 04: :func:`marionet_fold_explorer`,
  MARIONET-CRANE's two IK branches and their fold (section III.A.2);
* ``_cogiro_fold`` -- notebook 06: :func:`cogiro_fold_explorer`, COGIRO's
  FK branches along ``L0^1`` and their folds (section IV.A), stable pieces thick, and
  :func:`cogiro_jump_explorer`, the jump past a fold along its steepest descent;
* ``_workspace`` -- notebook 07: :func:`workspace_explorer`, a cross-section
  of the workspace (Fig. 4 right) with sliders on the plane's height and the length limit;
* ``_common`` -- what they share (rendering, tables, warm-started moves).

Figures are plain :class:`matplotlib.figure.Figure` objects rendered to PNG into an
:class:`ipywidgets.Image`, so that the apps work with any matplotlib backend and their
callbacks run without a front end: setting a slider's ``value`` in a test redraws the figure
and the readout. The numerics come from the package (no logic lives here that a script would
need).
"""

from sagedu.presentation.widgets._cable import ENDPOINT, FORCES, CableExplorer, cable_explorer
from sagedu.presentation.widgets._cogiro_fold import (
    CogiroFoldExplorer,
    CogiroJumpExplorer,
    cogiro_fold_explorer,
    cogiro_jump_explorer,
)
from sagedu.presentation.widgets._common import NEWTON_RUNS
from sagedu.presentation.widgets._kinematics import (
           NEWTON_ITERATIONS,
           KinematicsExplorer,
           TrackedSolution,
           kinematics_explorer,
)
from sagedu.presentation.widgets._marionet_fold import MarionetFoldExplorer, marionet_fold_explorer
from sagedu.presentation.widgets._symmetric import SymmetricExplorer, symmetric_explorer
from sagedu.presentation.widgets._workspace import WorkspaceExplorer, workspace_explorer

__all__ = ["CableExplorer", "cable_explorer", "FORCES", "ENDPOINT", "KinematicsExplorer",
           "kinematics_explorer", "TrackedSolution", "NEWTON_ITERATIONS", "NEWTON_RUNS",
           "SymmetricExplorer", "symmetric_explorer", "MarionetFoldExplorer",
           "marionet_fold_explorer", "CogiroFoldExplorer", "cogiro_fold_explorer",
           "CogiroJumpExplorer", "cogiro_jump_explorer",
           "WorkspaceExplorer", "workspace_explorer"]
