"""The paper's figures that sagedu reproduces, drawn from the workflows of :mod:`sagedu.paper`.

* :func:`figure_3` -- Fig. 3: ``|J_IK|`` on the two MARIONET-CRANE branches (left) and ``|J|``
  (right) against ``x_g``;
* :func:`figure_4` -- Fig. 4 (left): ``L0^1`` on both branches against ``x_g``;
* :func:`figure_4_right` -- Fig. 4 (right): a detail of the cross-section at ``z_g = 2`` with
  the cable lengths limited to 25 m (:func:`sagedu.analyses.cross_section`);
* :func:`figure_5` -- Fig. 5: COGIRO at a full FK singularity with four very taut and four
  sagging cables, in perspective and from the side;
* :func:`figure_6` -- Fig. 6: the condition number of ``J_IK`` against ``L0^1`` along the
  branch that ends there;
* :func:`figures` -- all of them into a folder (``sagedu figures``).

matplotlib is imported inside the functions, so importing this module is cheap.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from sagedu._docstrings import shared_docs
from sagedu.continuation._continuation import Branch
from sagedu.paper._paper import (
    cogiro_fk_singularities,
    cond_J_IK_along,
    figure_5_branch,
    marionet_branches,
    taut_and_sagging,
    up_to_fold,
)

if TYPE_CHECKING:  # annotations only
    from matplotlib.figure import Figure

    from sagedu.analyses._branch_ends import BranchEnds
    from sagedu.analyses._cross_sections import CrossSection

__all__ = ["figure_3", "figure_4", "figure_4_right", "figure_5", "figure_6", "figures"]


def _saved(fig, path):
    """``fig``, saved first to ``path`` (PNG, 120 dpi) unless that is None."""
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


@shared_docs
def figure_3(branches: list[Branch], path: str | Path | None = None) -> Figure:
    """Paper Fig. 3: det J_IK on both branches (left) and det J (right) against x_g.

    Parameters
    ----------
    branches : list of Branch
        The branches of :func:`sagedu.paper.marionet_branches`.
    {figure_path_returns}

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> figure_3([]).axes[0].get_ylabel()
    '$|\\\\mathbf{J}_{IK}|$'
    """
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for k, b in enumerate(branches):
        sl = up_to_fold(b)
        a1.plot(b.parameters[sl], b.dets[sl], ".-", ms=3, label=f"branch of IK solution {k + 1}")
        a2.plot(b.parameters[sl], b.det_Js[sl], ".-", ms=3,
                label=f"branch of IK solution {k + 1}")
    for a in (a1, a2):
        a.set_xlabel("$x_g$ (m)")
        if branches:
            a.legend()
        a.grid(alpha=0.3)
    a1.axhline(0, color="k", lw=0.5)
    a1.set_ylabel(r"$|\mathbf{J}_{IK}|$")
    a2.set_ylabel(r"$|\mathbf{J}|$")
    a1.set_title("det J_IK: the two branches meet where it vanishes")
    a2.set_title("det J: not zero at the fold")
    return _saved(fig, path)


def figure_4(branches: list[Branch], path: str | Path | None = None) -> Figure:
    """Paper Fig. 4 (left): L0 of cable 1 on both branches against x_g.

    The arguments and the result are those of :func:`figure_3`: the branches of
    :func:`sagedu.paper.marionet_branches`, where to save the PNG, and the figure.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> ax = figure_4([]).axes[0]
    >>> ax.get_xlabel(), ax.get_ylabel()
    ('$x_g$ (m)', '$L_0^1$ (m)')
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    for k, b in enumerate(branches):
        sl = up_to_fold(b)
        ax.plot(b.parameters[sl], b.values("L0_1")[sl], ".-", ms=3,
                label=f"branch of IK solution {k + 1}")
    ax.set_xlabel("$x_g$ (m)")
    ax.set_ylabel("$L_0^1$ (m)")
    ax.set_title("the two IK branches meet at the fold")
    ax.grid(alpha=0.3)
    if branches:
        ax.legend()
    return _saved(fig, path)


def figure_4_right(section: CrossSection, path: str | Path | None = None,
                   at_pose: list | None = None) -> Figure:
    """Paper Fig. 4 (right): the curves bounding the two branches' regions near the pose of
    section III.A.2 (the *sing* curve, where they meet, and the length limits), with the
    stable workspace: the stability curves (``det K = 0`` on a branch, dashed) and each
    branch's stable regions shaded.

    ``section`` is the :class:`sagedu.analyses.CrossSection` of
    :func:`sagedu.analyses.stable_cross_section` (box
    :data:`sagedu.paper.MARIONET_SECTION_BOX`); ``at_pose`` the IK solutions at the pose with
    their branch and stability (:func:`sagedu.analyses.ik_stability`), written in the title;
    ``path`` and the result are those of :func:`figure_3`.

    Examples
    --------
    >>> figure_4_right(None)  # doctest: +SKIP
    """
    import matplotlib.pyplot as plt

    from sagedu.paper._paper import MARIONET_POSE
    from sagedu.presentation.plots import plot_cross_section

    fig, ax = plt.subplots(figsize=(6, 6.4), constrained_layout=True)
    plot_cross_section(ax, section, pose=MARIONET_POSE[:2])
    title = (f"cross-section at z = {section.plane.value} m, L0 <= {section.max_length:g} m\n"
             "branches: sign of det J_IK; solid: the region's border")
    if getattr(section, "stability", None) is not None:
        count = sum(c.kind == "stability" for c in section.curves)
        title += (f"; shaded: stable (K > 0);\n{count} stability curve(s) det K = 0 "
                  "in the box")
    if at_pose:
        title += "\nat the star: " + ", ".join(
            f"solution {k + 1} (branch {e['branch']}) {e['stability'].label()}"
            for k, e in enumerate(at_pose)) + f" ({at_pose[0]['stability'].evidence})"
    ax.set_title(title, fontsize=8)
    ax.legend(fontsize=7, loc="lower left")
    return _saved(fig, path)


@shared_docs
def figure_5(study: BranchEnds, k: int | None = None,
             path: str | Path | None = None) -> Figure:
    """Paper Fig. 5: the robot at the end of branch ``k`` (a full FK singularity), in
    perspective (left) and seen from the side, along ``y`` (right).

    The very taut cables (``Fx >= 100 w L0``) are drawn in red, the sagging ones (``Fx <
    w L0``) in blue, the others in grey; the dashed lines are the straight chords.

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds
        :func:`sagedu.paper.cogiro_fk_singularities`' result.
    k : int, optional
        Index into ``study.ends`` of a branch that ended at a located fold; default
        :func:`sagedu.paper.figure_5_branch`.
    {figure_path_returns}

    Raises
    ------
    InvalidInputError
        Branch ``k`` has no located fold.

    Examples
    --------
    The section IV experiment takes a minute or more; its result is kept on disk:

    >>> fig = figure_5(cogiro_fk_singularities())  # doctest: +SKIP
    """
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    from sagedu.errors import InvalidInputError
    from sagedu.model._geometry import robot_geometry
    from sagedu.presentation.plots import plot_robot

    k = figure_5_branch(study) if k is None else k
    e = study.ends[k]
    if e.fold is None:
        raise InvalidInputError(f"branch {k + 1} ended by '{e.end}', not at a located fold")
    robot, state = study.robot, e.fold.state
    taut, sag = taut_and_sagging(robot, state)
    fig = plt.figure(figsize=(11, 4.6), constrained_layout=True)
    a3 = fig.add_subplot(1, 2, 1, projection="3d")
    arts = plot_robot(a3, robot, state, color="0.5")
    # plot_robot draws the cables as one line: redraw them one by one, in their class colour
    arts.cables.set_visible(False)
    geo = robot_geometry(robot, state)
    for i, pts in enumerate(geo.cables):
        a3.plot(*pts.T, "-", lw=1.3, color="C3" if i in taut else "C0" if i in sag else "0.5")
    a3.view_init(elev=22, azim=-60)
    # at true scale the z extent is a fifth of x's: a few z ticks, not one per metre on top of
    # each other; the z axis on the left edge of the box, away from the side view's z label
    a3.zaxis.set_major_locator(MaxNLocator(nbins=2, integer=True))
    a3.zaxis.set_ticks_position("lower")
    a3.zaxis.set_label_position("lower")
    a3.zaxis.set_rotate_label(False)
    a3.zaxis.label.set_rotation(90)
    # (the box a little smaller, at the same true-scale aspect, so that the label fits)
    a3.set_box_aspect([hi - lo for lo, hi in (a3.get_xlim3d(), a3.get_ylim3d(),
                                              a3.get_zlim3d())], zoom=0.9)
    a3.set_title(f"branch {k + 1} at its fold, L0^1 = {e.fold.value_string[:10]} m "
                 f"({e.type})", fontsize=9)
    side = fig.add_subplot(1, 2, 2)
    for i, pts in enumerate(geo.cables):
        side.plot(pts[:, 0], pts[:, 2], "-", lw=1.3,
                  color="C3" if i in taut else "C0" if i in sag else "0.5")
        side.plot([geo.anchors[i, 0], geo.attachments[i, 0]],
                  [geo.anchors[i, 2], geo.attachments[i, 2]], "--", color="0.7", lw=0.7)
    side.plot(geo.platform[:, 0], geo.platform[:, 2], "k-", lw=1.5)
    side.plot(geo.anchors[:, 0], geo.anchors[:, 2], "k^", ms=5)
    side.set_aspect("equal", adjustable="datalim")
    side.set_xlabel("x (m)")
    side.set_ylabel("z (m)")
    side.grid(alpha=0.3)
    side.plot([], [], "C3-", label=f"very taut ({len(taut)}): Fx >= 100 w L0")
    side.plot([], [], "C0-", label=f"sagging ({len(sag)}): Fx < w L0")
    side.legend(fontsize=8, loc="lower right")
    side.set_title("side view (along y)", fontsize=9)
    return _saved(fig, path)


@shared_docs
def figure_6(study: BranchEnds, k: int | None = None,
             path: str | Path | None = None) -> Figure:
    """Paper Fig. 6: the condition number of ``J_IK`` against ``L0^1`` along branch ``k``,
    from its start to its fold (:func:`sagedu.paper.cond_J_IK_along`).

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds
    k : int, optional
        Default :func:`sagedu.paper.figure_5_branch` (the branch of Fig. 5).
    {figure_path_returns}

    Examples
    --------
    :func:`figures` draws it with Fig. 5, from the same study, into ``figures/``.
    """
    import matplotlib.pyplot as plt

    k = figure_5_branch(study) if k is None else k
    L0_1, cond = cond_J_IK_along(study, k)
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    ax.semilogy(L0_1, cond, ".-", ms=3)
    e = study.ends[k]
    if e.fold is not None:
        ax.axvline(float(e.fold.value), color="C3", lw=0.8, label="the fold")
        ax.legend(fontsize=8)
    ax.invert_xaxis()  # the paper's experiment decreases L0^1
    ax.set_xlabel("$L_0^1$ (m), decreasing")
    ax.set_ylabel(r"condition number of $\mathbf{J}_{IK}$")
    ax.set_title(f"branch {k + 1}: J_IK stays regular up to the FK fold", fontsize=9)
    ax.grid(alpha=0.3, which="both")
    return _saved(fig, path)


def figures(out_dir: str | Path) -> list[Path]:
    """Regenerate the paper's figures that sagedu reproduces into ``out_dir``.

    Parameters
    ----------
    out_dir : str or Path
        Folder, created if missing.

    Returns
    -------
    list of Path
        The files written.

    Examples
    --------
    >>> [p.name for p in figures("figures")]  # doctest: +SKIP
    ['fig3_det_JIK_det_J.png', 'fig4_L0_1_branches.png', 'fig4_right_cross_section.png',
     'fig5_cogiro_fk_singularity.png', 'fig6_cond_J_IK.png']
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    _, branches = marionet_branches()
    paths = [out / "fig3_det_JIK_det_J.png", out / "fig4_L0_1_branches.png",
             out / "fig4_right_cross_section.png", out / "fig5_cogiro_fk_singularity.png",
             out / "fig6_cond_J_IK.png"]
    figure_3(branches, paths[0])
    figure_4(branches, paths[1])
    import sagedu.model.robots as robots
    from sagedu.analyses._stability_curves import ik_stability, stable_cross_section
    from sagedu.paper._paper import MARIONET_POSE, MARIONET_SECTION_BOX

    robot = robots.marionet_crane()
    section = stable_cross_section(robot, "z=2", MARIONET_SECTION_BOX,
                                   reference=MARIONET_POSE[:2], scan=1)
    figure_4_right(section, paths[2], ik_stability(robot, "z=2", MARIONET_POSE[:2]))
    study = cogiro_fk_singularities()
    k = figure_5_branch(study)
    figure_5(study, k, paths[3])
    figure_6(study, k, paths[4])
    return paths
