"""The paper's figures that sagedu reproduces, drawn from the workflows of :mod:`sagedu.paper`.

* :func:`figure_3` -- Fig. 3: ``|J_IK|`` on the two MARIONET-CRANE branches (left) and ``|J|``
  (right) against ``x_g``;
* :func:`figure_4` -- Fig. 4 (left): ``L0^1`` on both branches against ``x_g``;
* :func:`figures` -- all of them into a folder (``sagedu figures``).

matplotlib is imported inside the functions, so importing this module is cheap.
"""

from __future__ import annotations

from pathlib import Path

from .continuation import Branch
from .paper import marionet_branches, up_to_fold

__all__ = ["figure_3", "figure_4", "figures"]


def figure_3(branches: list[Branch], path=None):
    """Paper Fig. 3: det J_IK on both branches (left) and det J (right) against x_g.

    Parameters
    ----------
    branches : list of Branch
        The branches of :func:`sagedu.paper.marionet_branches`.
    path : str or Path, optional
        Where to save the figure (PNG, 120 dpi).

    Returns
    -------
    matplotlib.figure.Figure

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
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def figure_4(branches: list[Branch], path=None):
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
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def figures(out_dir) -> list[Path]:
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
    >>> figures("figures")  # doctest: +SKIP
    [PosixPath('figures/fig3_det_JIK_det_J.png'), PosixPath('figures/fig4_L0_1_branches.png')]
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    _, branches = marionet_branches()
    paths = [out / "fig3_det_JIK_det_J.png", out / "fig4_L0_1_branches.png"]
    figure_3(branches, paths[0])
    figure_4(branches, paths[1])
    return paths
