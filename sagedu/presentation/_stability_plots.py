"""Drawing stable and unstable equilibria apart (issue "Stability of every equilibrium"):
the line style of a robot drawn at a stable or an unstable IK/FK solution, the legend that
says which is which, and the shading of a cross-section's stable regions.

A solution is drawn solid when it is stable (its stiffness ``K`` positive definite,
:func:`sagedu.analyses.stability`), faint and dash-dotted when unstable (some negative
eigenvalue), dotted when undecided. The verdicts come from :mod:`sagedu.analyses`; this module
only draws them (matplotlib is imported inside the functions).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # annotations only
    from matplotlib.axes import Axes
    from matplotlib.lines import Line2D

__all__ = ["plot_descent", "STABILITY_STYLES", "stability_style", "style_by_stability",
           "stability_handles", "shade_stable_regions"]

#: Line style and opacity of a robot drawn at a stable (True), unstable (False) or undecided
#: (None) equilibrium.
STABILITY_STYLES: dict[bool | None, dict[str, Any]] = {
    True: {"ls": "-", "alpha": 1.0},
    False: {"ls": "-.", "alpha": 0.45},
    None: {"ls": ":", "alpha": 0.7},
}


def stability_style(stability: Any) -> dict[str, Any]:
    """The line style of a solution from its :class:`sagedu.analyses.Stability` (or None).

    Parameters
    ----------
    stability : Stability or None

    Returns
    -------
    dict
        ``ls`` and ``alpha`` (:data:`STABILITY_STYLES`).

    Examples
    --------
    >>> from sagedu.analyses import Stability
    >>> stability_style(Stability(False, 1, [-1.0], None, "numerical", 1.0))["ls"]
    '-.'
    """
    return STABILITY_STYLES[None if stability is None else stability.stable]


def style_by_stability(artists: Any, stability: Any) -> None:
    """Restyle a robot drawn by :func:`sagedu.plots.plot_robot`: its cables and platform
    solid when stable, faint and dash-dotted when unstable, dotted when undecided.

    Parameters
    ----------
    artists : RobotArtists
    stability : Stability or None

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from sagedu.analyses import Stability
    >>> from sagedu.paper import symmetric_ik
    >>> from sagedu.presentation.plots import plot_robot
    >>> robot, ik, u = symmetric_ik()
    >>> a = plot_robot(Figure().add_subplot(projection="3d"), robot, ik.state(u))
    >>> style_by_stability(a, Stability(False, 2, [-1.0], None, "proved", 1.0))
    >>> a.cables.get_linestyle(), a.cables.get_alpha()
    ('-.', 0.45)
    """
    st = stability_style(stability)
    for line in (artists.cables, artists.platform):
        line.set_linestyle(st["ls"])
        line.set_alpha(st["alpha"])


def stability_handles(color: str = "C0") -> list[Line2D]:
    """Legend entries for :func:`style_by_stability`: stable, unstable, undecided.

    Parameters
    ----------
    color : str

    Returns
    -------
    list of Line2D

    Examples
    --------
    >>> [h.get_label() for h in stability_handles()][:2]
    ['stable: K positive definite', 'unstable: K has a negative eigenvalue']
    """
    from matplotlib.lines import Line2D

    labels = {True: "stable: K positive definite",
              False: "unstable: K has a negative eigenvalue", None: "undecided"}
    return [Line2D([], [], color=color, lw=1.3, label=labels[k], **STABILITY_STYLES[k])
            for k in (True, False, None)]


def shade_stable_regions(ax: Axes, regions: Any, colours: dict) -> None:
    """Fill each branch's stable regions of a cross-section in its colour, hatch its unstable
    ones (:class:`sagedu.analyses.StableRegions`), with legend entries.

    Parameters
    ----------
    ax : Axes
    regions : StableRegions
    colours : dict
        Branch (``"+"``, ``"-"``) -> colour.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from matplotlib.figure import Figure
    >>> lab = np.zeros((3, 3), int)
    >>> reg = SimpleNamespace(a=np.arange(3.0), b=np.arange(3.0), labels={"+": lab,
    ...     "-": lab - 1}, regions=[{"branch": "+", "id": 0, "verdict": "unstable"}],
    ...     stable=lambda br: np.zeros((3, 3), bool))
    >>> ax = Figure().add_subplot()
    >>> shade_stable_regions(ax, reg, {"+": "tab:blue", "-": "tab:red"})
    >>> [p.get_label() for p in ax.patches]
    ['branch + unstable']
    """
    from matplotlib.patches import Rectangle

    A, B = np.meshgrid(regions.a, regions.b)
    corner = (float(regions.a[0]), float(regions.b[0]))  # empty patches: legend entries
    for br in ("+", "-"):
        colour = colours[br]
        stable = regions.stable(br)
        unstable = np.zeros(A.shape, dtype=bool)
        for r in regions.regions:
            if r["branch"] == br and r["verdict"] in ("unstable", "mixed"):
                unstable |= regions.labels[br] == r["id"]
        hatch = "//" if br == "+" else "\\\\"
        if stable.any():
            ax.contourf(A, B, stable.astype(float), levels=[0.5, 1.5], colors=[colour],
                        alpha=0.13)
            ax.add_patch(Rectangle(corner, 0, 0, color=colour, alpha=0.13, lw=0,
                                   label=f"branch {br} stable (K > 0)"))
        if unstable.any():
            cs = ax.contourf(A, B, unstable.astype(float), levels=[0.5, 1.5], colors="none",
                             hatches=[hatch])
            for coll in getattr(cs, "collections", [cs]):
                coll.set_edgecolor(colour)
                coll.set_linewidth(0)
            ax.add_patch(Rectangle(corner, 0, 0, fill=False, lw=0, hatch=hatch,
                                   edgecolor=colour, label=f"branch {br} unstable"))


def plot_descent(ax: Axes, path: Any) -> Line2D:
    """The energy along a steepest-descent path (:func:`sagedu.analyses.steepest_descent`)
    against the distance the centre of mass has travelled: the start (a fold's pose) and the
    landing (a stable equilibrium) marked.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from matplotlib.figure import Figure
    >>> p = SimpleNamespace(q=np.c_[np.arange(3.0), np.zeros((3, 5))], energy=-np.arange(3.0))
    >>> plot_descent(Figure().add_subplot(), p).get_xdata().tolist()
    [0.0, 1.0, 2.0]
    """
    s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(path.q[:, :3], axis=0), axis=1))]
    (line,) = ax.plot(s, path.energy, "-", color="C0", lw=1.4, label="energy (J)")
    ax.plot(s[:1], path.energy[:1], "o", color="C3", label="released at the fold")
    ax.plot(s[-1:], path.energy[-1:], "o", color="C2", label="lands: stable")
    ax.set_xlabel("distance travelled by C (m)")
    ax.set_ylabel("energy from the start (J)")
    ax.grid(alpha=0.3)
    return line
