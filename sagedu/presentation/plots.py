"""Drawing (matplotlib): one cable, a whole robot, branches and singular values.

* one cable: :func:`plot_cable` / :func:`update_cable` draw the sagging (Irvine) cable next to
  the straight ideal and elastic ones (:mod:`sagedu.model`, paper Fig. 1), and
  :func:`plot_tension_vs_length` the tension at B against the rest length;
* a robot in 3D: :func:`plot_robot` / :func:`update_robot` (points from
  :func:`sagedu.model.robot_geometry`), and :func:`plot_tangent_lines`, the legs of the
  parallel equivalent robot (:func:`sagedu.model.tangent_lines`);
* singularities: :func:`plot_branches` (a quantity along branches, paper Fig. 3 and 4) and
  :func:`plot_singular_values` (with the rank threshold of :func:`sagedu.classify`).

The numbers drawn come from the modules of their concepts; this module only draws.
matplotlib is imported inside the drawing functions only (and for annotations), so importing
this module (or ``sagedu``) does not import it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from sagedu.analyses._folds import fold_value
from sagedu.continuation._continuation import branch_values
from sagedu.model._cable import G
from sagedu.model._cable_models import CableModels, cable_models, tension_vs_length
from sagedu.model._geometry import RobotGeometry, TangentLines, robot_geometry, tangent_lines
from sagedu.solvers._rank import RANK_RTOL, numerical_rank

if TYPE_CHECKING:  # only for annotations: importing matplotlib is what this module avoids
    from collections.abc import Iterable, Sequence
    from typing import SupportsFloat

    from matplotlib.axes import Axes
    from matplotlib.lines import Line2D
    from matplotlib.quiver import Quiver
    from matplotlib.text import Text
    from mpl_toolkits.mplot3d.art3d import Line3D
    from mpl_toolkits.mplot3d.axes3d import Axes3D

    from sagedu.analyses import CombinedFKSearch, CrossSection, Fold, PathAnswer
    from sagedu.continuation import Branch, Curve
    from sagedu.model import Robot

__all__ = [
    "CableArtists",
    "plot_cable",
    "update_cable",
    "plot_tension_vs_length",
    "RobotArtists",
    "plot_robot",
    "update_robot",
    "plot_branches",
    "plot_singular_values",
    "plot_tangent_lines",
    "plot_cross_section",
    "plot_path",
    "plot_curve_sign",
    "plot_fk_fold_curves",
    "plot_descent",
    "ARROW_FRACTION",
    "SV_HEADROOM",
]

#: Length of the longest drawn force arrow, as a fraction of the figure's extent.
ARROW_FRACTION = 0.25

#: Top of the view of :func:`plot_singular_values`, in units of the largest value: three
#: decades above the bars, where the legend sits without covering any bar.
SV_HEADROOM = 1e3


@dataclass
class CableArtists:
    """What :func:`plot_cable` drew, for :func:`update_cable` to move.

    Attributes
    ----------
    ax : Axes
        The axes drawn into.
    sagging, chord, points : Line2D
        The sagging cable, the straight cables (chord AB) and the markers at A and B.
    pulls : Quiver
        The forces of the sagging cable on the anchor (at A) and on the platform (at B).
    straight_pull : Quiver
        The force of a straight cable of tension ``tension_B`` on the platform, along BA.
    label : Text or None
        Summary of rest lengths and tensions (``None`` without ``show_text``).
    force_scale : float or None
        Arrow length per newton, m/N; ``None`` rescales at every update so that the longest
        arrow is :data:`ARROW_FRACTION` of the figure.
    models : CableModels or None
        What is drawn now.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> artists = plot_cable(Figure().add_subplot(), 100.0, -50.0, 10.0, 1e5, 0.1)
    >>> xs, zs = artists.sagging.get_data()
    >>> bool(np.isclose(xs[-1], artists.models.x)), bool(np.isclose(zs[-1], artists.models.z))
    (True, True)
    """

    ax: Axes
    sagging: Line2D
    chord: Line2D
    points: Line2D
    pulls: Quiver
    straight_pull: Quiver
    label: Text | None
    force_scale: float | None
    models: CableModels | None = None


def plot_cable(ax: Axes, Fx: float, Fz: float, L0: float, EA: float, mu: float,
               g: float = G, *, num: int = 101, force_scale: float | None = None,
               show_text: bool = True, legend: bool = True) -> CableArtists:
    """Draw a sagging cable (eq. 2) with the straight cables of the same endpoint.

    The sagging cable is :func:`sagedu.cable_shape` in its vertical plane (A at the origin,
    ``x`` towards B, ``z`` up). The chord AB is the shape of both straight models, ideal and
    elastic (``rho = L0 + tau / k``, ``k = EA / L0``); the module docstring explains the
    matching. Arrows (from :func:`sagedu.cable_ends`) show what the sagging cable exerts on the
    anchor at A, ``(Fx, Fz - w L0)``, and on the platform at B, ``-(Fx, Fz)``, and, dashed, the
    pull ``tension_B`` of a straight cable at B along BA.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw; its aspect is set equal.
    Fx, Fz, L0, EA, mu, g : float
        As in :func:`cable_models`.
    num : int
        Points along the cable.
    force_scale : float, optional
        Arrow length per newton (m/N); by default the longest arrow is a quarter of the figure.
    show_text : bool
        Write the rest lengths and tensions in the axes.
    legend : bool
        Add a legend.

    Returns
    -------
    CableArtists
        The artists, to be passed to :func:`update_cable`.

    Raises
    ------
    InvalidInputError
        Invalid cable data (as :func:`sagedu.model.cable_models`).

    Examples
    --------
    The force on the platform at B is ``-(Fx, Fz)``, with tension ``hypot(Fx, Fz)``:

    >>> from matplotlib.figure import Figure
    >>> artists = plot_cable(Figure().add_subplot(), 100.0, -50.0, 10.0, 1e5, 0.1)
    >>> bool(np.isclose(artists.models.tension_B, np.hypot(100.0, 50.0)))
    True
    >>> len(artists.sagging.get_xdata()), artists.ax.get_aspect()
    (101, 1.0)
    """
    (sagging,) = ax.plot([], [], "-", color="C0", lw=2, label="sagging (Irvine, eq. 2)")
    (chord,) = ax.plot([], [], "--", color="C1", lw=1.5,
                       label="ideal and elastic (straight)")
    (points,) = ax.plot([], [], "o", color="k", ms=4)
    # the pulls lie along the cable (its tangents) and the chord: draw them on top
    quiver: dict[str, Any] = {"angles": "xy", "scale_units": "xy", "scale": 1.0,
                              "width": 0.008, "zorder": 3}
    pulls = ax.quiver([0, 0], [0, 0], [0, 0], [0, 0], color="C3", label="sagging cable's pulls",
                      **quiver)
    straight_pull = ax.quiver([0], [0], [0], [0], color="C1", alpha=0.7,
                              label="straight cable's pull", **quiver)
    label = ax.set_title("", fontsize=8, loc="left") if show_text else None
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m, horizontal, from A towards B)")
    ax.set_ylabel("z (m, up)")
    ax.grid(True, lw=0.3)
    artists = CableArtists(ax, sagging, chord, points, pulls, straight_pull, label, force_scale)
    update_cable(artists, Fx, Fz, L0, EA, mu, g, num=num)
    if legend:
        ax.legend(loc="upper right", fontsize=7)  # a cable hangs below its chord: empty there
    return artists


def update_cable(artists: CableArtists, Fx: float, Fz: float, L0: float, EA: float, mu: float,
                 g: float = G, *, num: int = 101) -> CableModels:
    """Move the artists of :func:`plot_cable` to a new cable; returns what is drawn.

    Raises whatever :func:`cable_models` raises (:class:`sagedu.InvalidInputError` for
    invalid data), leaving the artists as they were.

    Parameters
    ----------
    artists : CableArtists
        From :func:`plot_cable`.
    Fx, Fz, L0, EA, mu, g : float
        The new cable, as in :func:`plot_cable`.
    num : int
        Points along the cable.

    Returns
    -------
    CableModels
        The models drawn.

    Raises
    ------
    InvalidInputError
        Invalid cable data.

    Examples
    --------
    A larger horizontal force pulls the same cable straighter, so B moves away from A:

    >>> from matplotlib.figure import Figure
    >>> artists = plot_cable(Figure().add_subplot(), 100.0, -50.0, 10.0, 1e5, 0.1)
    >>> x_before = artists.models.x
    >>> bool(update_cable(artists, 200.0, -50.0, 10.0, 1e5, 0.1).x > x_before)
    True
    >>> update_cable(artists, -1.0, -50.0, 10.0, 1e5, 0.1)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: Fx must be >= 0 ...
    >>> artists.models.Fx  # unchanged
    200.0
    """
    m = cable_models(Fx, Fz, L0, EA, mu, g, num=num)
    _draw(artists, m)
    artists.models = m
    return m


def _draw(a: CableArtists, m: CableModels) -> None:
    """Set every artist's data from ``m`` and fit the view (arrows included)."""
    B = np.array([m.x, m.z])
    on_anchor = np.array(m.ends.force_on_anchor_A, dtype=float)
    on_platform = np.array(m.ends.force_on_platform_B, dtype=float)
    straight = -B / m.chord * m.tension_B if m.chord > 0 else np.zeros(2)
    extent = max(np.ptp(m.x_shape), np.ptp(m.z_shape), m.chord, 1e-9)
    scale = a.force_scale
    if scale is None:
        biggest = max(m.tension_A, m.tension_B)
        scale = ARROW_FRACTION * extent / biggest if biggest > 0 else 0.0
    a.sagging.set_data(m.x_shape, m.z_shape)
    a.chord.set_data([0.0, m.x], [0.0, m.z])
    a.points.set_data([0.0, m.x], [0.0, m.z])
    a.pulls.set_offsets(np.array([[0.0, 0.0], B]))
    U = scale * np.array([on_anchor[0], on_platform[0]])
    V = scale * np.array([on_anchor[1], on_platform[1]])
    a.pulls.set_UVC(U, V)
    a.straight_pull.set_offsets([B])
    a.straight_pull.set_UVC([scale * straight[0]], [scale * straight[1]])
    if a.label is not None:
        a.label.set_text(
            f"rest length: sagging {m.L0:.5g} m, elastic {m.L0_elastic:.5g} m, "
            f"ideal {m.L0_ideal:.5g} m\n"
            f"tension: sagging {m.tension_A:.4g} N at A, {m.tension_B:.4g} N at B"
        )
    # fit the cable and the arrow tips; the equal aspect then shapes the axes box
    xs = np.concatenate([m.x_shape, [U[0], m.x + U[1], m.x + scale * straight[0]]])
    zs = np.concatenate([m.z_shape, [V[0], m.z + V[1], m.z + scale * straight[1]]])
    pad = 0.08 * extent
    a.ax.set_xlim(xs.min() - pad, xs.max() + pad)
    a.ax.set_ylim(zs.min() - pad, zs.max() + pad)


# ------------------------------------------------------------ tension against rest length


def plot_tension_vs_length(ax: Axes, x: float, z: float, EA: float, mu: float, g: float = G,
                           *, excess: tuple[float, float] = (-0.002, 0.3),
                           num: int = 200) -> dict[str, Line2D]:
    """Plot :func:`tension_vs_length` against the excess length ``L0 / ||AB|| - 1``.

    Rest lengths run over ``||AB|| (1 + e)`` for ``e`` in ``excess`` (log tension axis). Below
    ``e = 0`` both cables are stretched and nearly agree; at ``e = 0`` the elastic model's
    tension drops to zero (slack), while the sagging cable keeps a finite tension: its weight
    still has to be carried.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    x, z : float
        Where the cable ends, relative to A (m, ``x > 0`` horizontal, ``z`` up).
    EA, mu, g : float
        Cable data, as in :func:`sagedu.model.cable_models`.
    excess : (float, float)
        Range of ``L0 / ||AB|| - 1``.
    num : int
        Rest lengths drawn.

    Returns
    -------
    dict
        ``"sagging"``, ``"elastic"`` and ``"ideal"`` (the vertical line ``L0 = ||AB||``).

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> lines = plot_tension_vs_length(ax, 8.0, -3.0, 1e5, 0.1)
    >>> sorted(lines), ax.get_yscale()
    (['elastic', 'ideal', 'sagging'], 'log')
    >>> bool((lines["sagging"].get_ydata() > 0).all())  # a sagging cable is never slack
    True
    """
    rho = math.hypot(x, z)
    e = np.linspace(excess[0], excess[1], int(num))
    sag, el = tension_vs_length(x, z, rho * (1 + e), EA, mu, g)
    (l_sag,) = ax.semilogy(100 * e, sag, "-", color="C0", lw=2, label="sagging (Irvine)")
    taut = el > 0
    (l_el,) = ax.semilogy(100 * e[taut], el[taut], "--", color="C1", lw=1.5,
                          label="straight elastic (slack for L0 > ||AB||)")
    l_id = ax.axvline(0.0, color="k", lw=1, ls=":", label="ideal: L0 = ||AB|| only")
    ax.set_xlabel("excess rest length  L0 / ||AB|| - 1  (%)")
    ax.set_ylabel("tension at B (N)")
    ax.set_title(f"cable ending at (x, z) = ({x:g}, {z:g}) m, ||AB|| = {rho:.4g} m",
                 fontsize=9)
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)
    return {"sagging": l_sag, "elastic": l_el, "ideal": l_id}


# ------------------------------------------------------------ a whole robot, in 3D


@dataclass
class RobotArtists:
    """What :func:`plot_robot` drew, for :func:`update_robot` to move.

    Attributes
    ----------
    ax : Axes
        The 3D axes drawn into.
    anchors, attachments, platform : Line3D
        Markers at the ``A_i`` and ``B_i`` and the platform polygon.
    cables : Line3D
        The sagging cables, as one line: cable after cable, separated by a row of NaN (one
        artist instead of ``n``: a 3D line costs its projection at every frame).
    chords : Line3D or None
        The straight chords ``A_i B_i`` (dashed), one line in the same way; None without
        ``chords``.
    fit : bool
        Refit the view at every update.
    num : int
        Points along each cable.
    platform_order : ndarray or None
        As given to :func:`plot_robot`.
    geometry : RobotGeometry or None
        What is drawn now.
    show_anchors : bool
        Whether the anchors are shown (:meth:`set_visible` keeps them hidden otherwise).
    true_scale : bool
        See :func:`plot_robot`.

    Examples
    --------
    The symmetric robot at its equal-tension solution (section III.A.1):

    >>> from matplotlib.figure import Figure
    >>> from sagedu.paper import symmetric_ik
    >>> robot, ik, u = symmetric_ik()
    >>> artists = plot_robot(Figure().add_subplot(projection="3d"), robot,
    ...                      ik.state(u))
    >>> x, y, z = artists.cables.get_data_3d()
    >>> int(np.isnan(x).sum()), len(artists.lines)  # 6 cables, 5 separators; 5 artists
    (5, 5)
    >>> artists.set_visible(False)
    >>> any(line.get_visible() for line in artists.lines)
    False
    """

    ax: Axes3D
    anchors: Line3D
    attachments: Line3D
    platform: Line3D
    cables: Line3D
    chords: Line3D | None
    fit: bool
    num: int
    platform_order: np.ndarray | None = None
    geometry: RobotGeometry | None = None
    show_anchors: bool = True
    true_scale: bool = True

    @property
    def lines(self) -> list[Line3D]:
        """Every artist, in drawing order (see the class example)."""
        return [self.anchors, self.attachments, self.platform, self.cables,
                *([self.chords] if self.chords is not None else [])]

    def set_visible(self, visible: bool) -> None:
        """Show or hide the whole robot (a widget hides a state it could not solve).

        Parameters
        ----------
        visible : bool
            The anchors stay hidden if :func:`plot_robot` was told not to draw them.

        Examples
        --------
        See the class example.
        """
        for line in self.lines:
            line.set_visible(bool(visible))
        self.anchors.set_visible(bool(visible) and self.show_anchors)


def plot_robot(ax3d: Axes3D, robot: Robot, state: dict, *, num: int = 41, chords: bool = True,
               color: str = "C0", label: str | None = None, anchors: bool = True,
               fit: bool = True, true_scale: bool = True, platform_color: str = "k",
               platform_order: Sequence[int] | np.ndarray | None = None) -> RobotArtists:
    """Draw a CDPR in 3D: anchors, platform, sagging cables and (dashed) their chords.

    The platform is the polygon through the attachment points ``B_i`` at the state's pose;
    each cable is its Irvine shape (eq. 2, :func:`sagedu.cable_shape`) in its vertical plane,
    turned by ``alpha_i`` about the vertical (eq. 3), see :func:`robot_geometry`. The dashed
    chords ``A_i B_i`` are what an ideal (straight) cable would be.

    Parameters
    ----------
    ax3d : mpl_toolkits.mplot3d.axes3d.Axes3D
        3D axes (``fig.add_subplot(projection="3d")``).
    robot : Robot
    state : dict
        ``pose``, ``L0``, ``Fx``, ``Fz``, ``alpha`` (:attr:`sagedu.Solution.state`).
    num : int
        Points along each cable.
    chords : bool
        Draw the straight chords, dashed.
    color : str
        Colour of the cables (several states can share one axes with different colours).
    label : str, optional
        Legend label of the cables.
    anchors : bool
        Draw the anchors (triangles); turn off when overlaying a second state.
    fit : bool
        Set the view to the drawn points (and again at every :func:`update_robot`).
    true_scale : bool
        With ``fit``: the same scale on the three axes. ``False`` fills a cubic box instead
        (useful when a very long cable hangs far below the robot).
    platform_color : str
    platform_order : sequence of int, optional
        See :func:`robot_geometry`.

    Returns
    -------
    RobotArtists
        To be passed to :func:`update_robot`.

    Raises
    ------
    InvalidInputError
        The state does not fit the robot (as :func:`robot_geometry`).

    Examples
    --------
    Each drawn cable runs from its anchor ``A_i`` to its attachment ``B_i``:

    >>> from matplotlib.figure import Figure
    >>> from sagedu.paper import symmetric_ik
    >>> robot, ik, u = symmetric_ik()
    >>> artists = plot_robot(Figure().add_subplot(projection="3d"), robot,
    ...                      ik.state(u))
    >>> geo = artists.geometry
    >>> bool(np.allclose(geo.cables[0][0], geo.anchors[0]))
    True
    >>> bool(np.allclose(geo.cables[0][-1], geo.attachments[0], atol=1e-9))
    True
    """
    geo = robot_geometry(robot, state, num=num, platform_order=platform_order)
    (anc,) = ax3d.plot(*geo.anchors.T, "^", color="k", ms=5, label="anchors A_i" if anchors
                       else None)
    anc.set_visible(anchors)
    (att,) = ax3d.plot(*geo.attachments.T, "o", color=platform_color, ms=3)
    (plat,) = ax3d.plot(*geo.platform.T, "-", color=platform_color, lw=1.5)
    (cables,) = ax3d.plot(*_joined(geo.cables).T, "-", color=color, lw=1.3,
                          label=label if label else None)
    chord_line = None
    if chords:
        (chord_line,) = ax3d.plot(*_joined(_chords(geo)).T, "--", color="0.55", lw=0.8,
                                  label="straight chords" if anchors else None)
    ax3d.set_xlabel("x (m)")
    ax3d.set_ylabel("y (m)")
    ax3d.set_zlabel("z (m)")
    artists = RobotArtists(ax3d, anc, att, plat, cables, chord_line, fit, int(num),
                           None if platform_order is None else np.asarray(platform_order, int),
                           geo, bool(anchors), bool(true_scale))
    if fit:
        _fit_3d(ax3d, geo.points(), true_scale)
    return artists


def update_robot(artists: RobotArtists, robot: Robot, state: dict) -> RobotGeometry:
    """Move the artists of :func:`plot_robot` to a new state, show them, and return it.

    Parameters
    ----------
    artists : RobotArtists
        From :func:`plot_robot`.
    robot : Robot
    state : dict
        As for :func:`plot_robot`.

    Returns
    -------
    RobotGeometry
        The points drawn.

    Raises
    ------
    InvalidInputError
        What :func:`robot_geometry` raises (a state that does not fit the robot); the artists
        are left as they were.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> from sagedu.paper import symmetric_ik
    >>> robot, ik, u = symmetric_ik()
    >>> state = ik.state(u)
    >>> artists = plot_robot(Figure().add_subplot(projection="3d"), robot, state)
    >>> artists.set_visible(False)
    >>> geo = update_robot(artists, robot, state)
    >>> artists.cables.get_visible(), geo.attachments.shape
    (True, (6, 3))
    """
    geo = robot_geometry(robot, state, num=artists.num, platform_order=artists.platform_order)
    artists.anchors.set_data_3d(*geo.anchors.T)
    artists.attachments.set_data_3d(*geo.attachments.T)
    artists.platform.set_data_3d(*geo.platform.T)
    artists.cables.set_data_3d(*_joined(geo.cables).T)
    if artists.chords is not None:
        artists.chords.set_data_3d(*_joined(_chords(geo)).T)
    for ln in artists.lines[1:]:
        ln.set_visible(True)
    if artists.fit:
        _fit_3d(artists.ax, geo.points(), artists.true_scale)
    artists.geometry = geo
    return geo


def _joined(parts: Sequence[np.ndarray]) -> np.ndarray:
    """Point arrays ``(k_i, 3)`` as one ``(sum k_i + len - 1, 3)`` array, a row of NaN between
    two parts: one line artist draws them all, with a gap at each NaN."""
    gap = np.full((1, 3), np.nan)
    out = [parts[0]] if len(parts) else [np.empty((0, 3))]
    for p in parts[1:]:
        out += [gap, p]
    return np.concatenate(out)


def _chords(geo: RobotGeometry) -> list[np.ndarray]:
    """The straight segments ``A_i B_i``."""
    return [np.stack([a, b]) for a, b in zip(geo.anchors, geo.attachments, strict=True)]


def _fit_3d(ax3d: Axes3D, pts: np.ndarray, true_scale: bool = True, pad: float = 0.05) -> None:
    """Limits around the points; a box aspect at true scale, or a cube."""
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = np.maximum(hi - lo, 1e-3 * max(float(np.max(hi - lo)), 1e-9))
    lo, hi = lo - pad * span, hi + pad * span
    ax3d.set_xlim(lo[0], hi[0])
    ax3d.set_ylim(lo[1], hi[1])
    ax3d.set_zlim(lo[2], hi[2])
    ax3d.set_box_aspect(tuple(hi - lo) if true_scale else (1.0, 1.0, 1.0))


# ------------------------------------------------------------ branches and singular values
# (singularity notebooks: sagedu.widgets.symmetric_explorer, marionet_fold_explorer)

#: axis labels of :func:`plot_branches`
_BRANCH_LABELS = {"det": r"$|\mathbf{J}_{IK}|$", "det_J": r"$|\mathbf{J}|$",
                  "min_Fx": r"min $F_x$ (N)", "L0_1": r"$L_0^1$ (m)"}


def plot_branches(ax: Axes, branches: Sequence[Branch], quantity: str, *,
                  upto_fold: bool = False, fold: Fold | None = None,
                  labels: Sequence[str] | None = None, marker: str = ".-") -> list[Line2D]:
    """Plot ``quantity`` (see :func:`branch_values`) against the branch parameter.

    Parameters
    ----------
    ax : Axes
    branches : sequence of sagedu.Branch
    quantity : str
    upto_fold : bool
        Keep only the points before each branch's first fold: the IK solution curve the
        branch started on (after the fold, an arclength branch runs back along the other
        curve).
    fold : sagedu.Fold, optional
        Append the fold point (:func:`fold_value`) to each curve, so that the curves meet
        where the branches join.
    labels : sequence of str, optional
        One per branch; default ``"from IK solution k"``.
    marker : str
        matplotlib format string of the curves.

    Returns
    -------
    list of Line2D
        One per branch.

    Examples
    --------
    A hand-made branch of three points whose determinant changes sign:

    >>> from matplotlib.figure import Figure
    >>> from sagedu.continuation import Branch, BranchPoint
    >>> points = [BranchPoint(1.0 + 0.1 * k, np.zeros(3), k - 1.0, 1.0, 2.0) for k in range(3)]
    >>> ax = Figure().add_subplot()
    >>> (line,) = plot_branches(ax, [Branch(None, "x", points)], "det")
    >>> line.get_ydata().tolist(), ax.get_xlabel()
    ([-1.0, 0.0, 1.0], '$x_g$ (m)')
    """
    lines: list[Line2D] = []
    for k, b in enumerate(branches):
        x = b.parameters
        y = branch_values(b, quantity)
        if upto_fold and b.folds:
            j = b.folds[0].index
            x, y = x[:j], y[:j]
        if fold is not None:
            x = np.append(x, float(fold.value))
            y = np.append(y, fold_value(fold, quantity))
        label = labels[k] if labels is not None else f"from IK solution {k + 1}"
        (ln,) = ax.plot(x, y, marker, ms=3, color=f"C{k}", label=label)
        lines.append(ln)
    if fold is not None:
        ax.axvline(float(fold.value), color="k", lw=0.8, ls=":", label="fold")
    if quantity == "det":
        ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel(f"${branches[0].parameter}_g$ (m)" if branches and
                  branches[0].parameter in ("x", "y", "z") else "parameter")
    ax.set_ylabel(_BRANCH_LABELS.get(quantity, quantity))
    ax.grid(alpha=0.3)
    return lines


def plot_singular_values(ax: Axes, sv: Iterable[SupportsFloat], *, tol: float = RANK_RTOL,
                         floor: float = 1e-20, title: str | None = None,
                         color: str = "C0") -> int:
    """Bar chart (log scale) of singular values, with the rank threshold ``tol * sv[0]``.

    Values at or below the threshold count as zeros for the numerical rank, as in
    :func:`sagedu.classify` (same default ``tol``); they are drawn in grey, and values below
    ``floor`` are drawn at ``floor`` (a log axis has no 0).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    sv : sequence of float or mpmath numbers
        Singular values, largest first.
    tol : float
        Relative rank threshold (:data:`sagedu.solvers.RANK_RTOL`).
    floor : float
        Smallest value drawn.
    title : str, optional
        Default: the numerical rank.
    color : str
        Colour of the values above the threshold.

    Returns
    -------
    int
        The numerical rank drawn.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> ax = Figure().add_subplot()
    >>> plot_singular_values(ax, [3.0, 1.0, 1e-14]), len(ax.patches), ax.get_title()
    (2, 3, 'numerical rank 2 of 3')
    """
    s = np.array([float(v) for v in sv])
    rank = numerical_rank(s, tol)
    thr = tol * float(s[0]) if len(s) else 0.0
    big = np.arange(len(s)) < rank
    k = np.arange(1, len(s) + 1)
    ax.bar(k, np.maximum(s, floor), color=[color if b else "0.6" for b in big])
    ax.set_yscale("log")
    ax.axhline(thr, color="C3", lw=1, ls="--", label=f"rank threshold {tol:g} x largest")
    ax.set_ylim(floor / 3, max(float(s.max()) if len(s) else 1.0, floor) * SV_HEADROOM)
    ax.set_xticks(k)
    ax.set_xlabel("index of the singular value")
    ax.set_ylabel("singular value")
    ax.set_title(title if title is not None else f"numerical rank {rank} of {len(s)}",
                 fontsize=9)
    ax.legend(fontsize=7, loc="upper right")  # above the bars (SV_HEADROOM)
    return rank


def plot_tangent_lines(ax: Axes, robot: Robot, state: dict, *, plane: str = "xz",
                       num: int = 41) -> TangentLines:
    """Side view (``plane`` ``"xz"`` or ``"yz"``) of the cables and of their tangents at
    ``B_i`` drawn up to their closest points to the vertical through the centre of mass.

    The tangents are the legs of the parallel equivalent robot
    (:func:`sagedu.model.tangent_lines`).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Where to draw.
    robot : Robot
    state : dict
        ``pose``, ``L0``, ``Fx``, ``Fz``, ``alpha``.
    plane : {"xz", "yz"}
        The vertical plane drawn.
    num : int
        Points along each cable.

    Returns
    -------
    TangentLines
        The tangents drawn.

    Raises
    ------
    KeyError
        ``plane`` is neither ``"xz"`` nor ``"yz"``.

    Examples
    --------
    At the symmetric pose (section III.A.1) the six tangents meet the vertical through the
    centre of mass at one height, the parallel-robot singularity of that section:

    >>> from matplotlib.figure import Figure
    >>> from sagedu.paper import symmetric_ik
    >>> robot, ik, u = symmetric_ik()
    >>> tl = plot_tangent_lines(Figure().add_subplot(), robot,
    ...                         ik.state(u))
    >>> bool(np.allclose(tl.closest[:, :2], 0.0, atol=1e-9))
    True
    >>> bool(np.allclose(tl.closest[:, 2], tl.closest[0, 2]))
    True
    """
    geo = robot_geometry(robot, state, num=num)
    tl = tangent_lines(robot, state)
    k = {"xz": 0, "yz": 1}[plane]
    for i, c in enumerate(geo.cables):
        ax.plot(c[:, k], c[:, 2], "-", color="C0", lw=1.5,
                label="cables (Irvine)" if i == 0 else None)
        seg = np.stack([tl.B[i], tl.closest[i]])
        ax.plot(seg[:, k], seg[:, 2], "--", color="C3", lw=1,
                label="tangents at B_i" if i == 0 else None)
    ax.plot(geo.platform[:, k], geo.platform[:, 2], "-", color="k", lw=2, label="platform")
    ax.plot(tl.closest[:, k], tl.closest[:, 2], "o", color="C3", ms=4, mfc="none")
    ax.axvline(float(tl.axis_xy[k]), color="0.5", lw=0.8, ls=":", label="vertical through C")
    ax.set_xlabel(f"{plane[0]} (m)")
    ax.set_ylabel("z (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    return tl



#: Colours of the cross-section's branches (sign of det J_IK; "+-": a fold curve).
BRANCH_COLOURS = {"+-": "black", "+": "tab:blue", "-": "tab:red"}


def plot_cross_section(ax: Axes, section: CrossSection, *, pose: Sequence[float] | None = None,
                       inactive: bool = True) -> list[Line2D]:
    """Draw a cross-section's curves (paper Fig. 4 right): the pieces that bound a branch's
    region solid, the rest (beyond the limits) dotted.

    Parameters
    ----------
    ax : Axes
    section : sagedu.analyses.CrossSection
    pose : (a, b), optional
        A point to mark (the pose of section III.A.2).
    inactive : bool
        Draw the pieces outside the limits too.

    Returns
    -------
    list of Line2D
        One per piece drawn.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from matplotlib.figure import Figure
    >>> from sagedu.systems import Plane
    >>> curve = SimpleNamespace(kind="sing", cable=None, points=np.array([[0, 0], [1, 1.0]]))
    >>> sec = SimpleNamespace(curves=[curve], plane=Plane.parse("z=2"), max_length=25.0,
    ...     pieces=[{"curve": 0, "start": 0, "stop": 1, "branch": "+-", "active": True}],
    ...     box=(0, 1, 0, 1))
    >>> len(plot_cross_section(Figure().add_subplot(), sec))
    1
    """
    lines: list[Line2D] = []
    labelled: set[str | None] = set()
    for p in section.pieces:
        if not (p["active"] or inactive):
            continue
        c = section.curves[p["curve"]]
        P = c.points[p["start"]:p["stop"] + 1]
        name = "sing" if c.kind == "sing" else f"$L_0^{c.cable}$ = {section.max_length:g}"
        label = f"{name} (branch {p['branch']})" if p["active"] else None
        if label in labelled:
            label = None
        labelled.add(label)
        (ln,) = ax.plot(P[:, 0], P[:, 1], color=BRANCH_COLOURS[p["branch"]],
                        lw=1.8 if p["active"] else 0.7, ls="-" if p["active"] else ":",
                        label=label)
        lines.append(ln)
        if p["active"] and len(P) > 1:
            m = len(P) // 2
            # on a light box: readable where another curve crosses the label
            ax.annotate(name, P[m], fontsize=8, color=BRANCH_COLOURS[p["branch"]],
                        xytext=(4, 4), textcoords="offset points",
                        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                              "alpha": 0.8})
    if pose is not None:
        ax.plot([pose[0]], [pose[1]], "k*", ms=9, label="pose of section III.A.2")
    a, b = section.plane.coords
    ax.set_xlim(section.box[0], section.box[1])
    ax.set_ylim(section.box[2], section.box[3])
    ax.set_xlabel(f"${a}_g$ (m)")
    ax.set_ylabel(f"${b}_g$ (m)")
    ax.grid(alpha=0.3)
    return lines


def plot_path(ax: Axes, answer: PathAnswer, coords: tuple[str, str] = ("x", "y"), *,
              cusp: bool = True) -> list[Line2D]:
    """Draw a path between two IK solutions (:func:`sagedu.analyses.ik_path`) in a plane of
    poses: its points as a line, the start pose, and the cusp point it goes round (when the
    path is a loop round a cusp).

    Parameters
    ----------
    ax : Axes
    answer : sagedu.analyses.PathAnswer
    coords : (str, str)
        The plane's two coordinates (``x``, ``y`` or ``z``).
    cusp : bool
        Mark the cusp point of ``answer.region["cusps"]["found"]``, if any.

    Returns
    -------
    list of Line2D

    Examples
    --------
    A loop round the point (0, 0), drawn on a figure without pyplot:

    >>> from matplotlib.figure import Figure
    >>> pts = [{"pose": [np.cos(t), np.sin(t), 1, 0, 0, 0]} for t in np.linspace(0, 6.3, 20)]
    >>> from types import SimpleNamespace
    >>> ans = SimpleNamespace(path=pts, region={"cusps": {"found": {"cusp": [0.0, 0.0]}}})
    >>> len(plot_path(Figure().add_subplot(), ans))
    3
    """
    k = [("x", "y", "z").index(c) for c in coords]
    P = np.array([[p["pose"][k[0]], p["pose"][k[1]]] for p in answer.path])
    lines: list[Line2D] = []
    if len(P):
        lines += ax.plot(P[:, 0], P[:, 1], "-", color="tab:green", lw=1.5,
                         label="path (certified points)")
        lines += ax.plot(P[:1, 0], P[:1, 1], "g*", ms=10, label="pose of the two solutions")
    found = (answer.region.get("cusps") or {}).get("found") if cusp else None
    if found:
        c = found["cusp"]
        lines += ax.plot([c[0]], [c[1]], "kx", ms=8, label="cusp point")
    ax.set_xlabel(f"${coords[0]}_g$ (m)")
    ax.set_ylabel(f"${coords[1]}_g$ (m)")
    return lines


def plot_curve_sign(ax: Axes, curve: Curve, key: str, name: str,
                    labelled: set[str] | None = None) -> list[Line2D]:
    """Draw a traced curve (its ``points``) in pieces of constant sign of ``curve.dets[key]``
    (blue ``> 0``, red ``< 0``), each sign labelled once per ``labelled`` set.

    Parameters
    ----------
    ax : Axes
    curve : sagedu.analyses.Curve
    key : str
        ``"det_J_FK"`` along an IK fold curve, ``"det_J_IK"`` along an FK fold curve.
    name : str
        The determinant's name in the legend (TeX).
    labelled : set, optional
        Labels already used (updated).

    Returns
    -------
    list of Line2D

    Examples
    --------
    See :func:`plot_fk_fold_curves`.
    """
    labelled = set() if labelled is None else labelled
    colours = {1: BRANCH_COLOURS["+"], -1: BRANCH_COLOURS["-"]}
    P = curve.points
    sg = np.sign(curve.dets[key]).astype(int)
    lines: list[Line2D] = []
    start = 0
    for j in range(1, len(P) + 1):
        if j == len(P) or sg[j] != sg[start]:
            seg = P[start:min(j + 1, len(P))]
            label = f"{name} {'>' if sg[start] > 0 else '<'} 0"
            (ln,) = ax.plot(seg[:, 0], seg[:, 1], color=colours.get(int(sg[start]), "k"),
                            lw=1.6, label=None if label in labelled else label)
            labelled.add(label)
            lines.append(ln)
            start = j
    return lines


def plot_fk_fold_curves(ax: Axes, search: CombinedFKSearch, *,
                        box: bool = False) -> list[Line2D]:
    """Draw FK fold curves in the plane of their two lengths, coloured by the sign of
    ``det J_IK`` (the square IK's, :mod:`sagedu.analyses`; :func:`plot_curve_sign`), the seed
    folds and the located points where it vanishes marked.

    Parameters
    ----------
    ax : Axes
    search : sagedu.analyses.CombinedFKSearch
    box : bool
        Set the axes' limits to the search's box (default: to the curves).

    Returns
    -------
    list of Line2D
        One per piece of constant sign.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from matplotlib.figure import Figure
    >>> c = SimpleNamespace(points=np.array([[1, 1], [1.1, 1.2], [1.2, 1.3]]),
    ...                     dets={"det_J_IK": np.array([1.0, -1.0, -2.0])})
    >>> s = SimpleNamespace(curves=[c], found=[], params=("L0_1", "L0_2"), box=(0, 2, 0, 2))
    >>> len(plot_fk_fold_curves(Figure().add_subplot(), s))
    2
    """
    lines: list[Line2D] = []
    labelled: set[str] = set()
    for c in search.curves:
        lines += plot_curve_sign(ax, c, "det_J_IK", "det $J_{IK}$", labelled)
    for f in getattr(search, "folds", []):
        ax.plot(*f["point"], "ko", ms=4, mfc="none",
                label=None if "o" in labelled else "fold of section IV")
        labelled.add("o")
    for f in search.found:
        if f.get("located"):
            ax.plot(*f["point"], "kx", ms=9, mew=2,
                    label=None if "x" in labelled else "det $J_{IK}$ = 0 (certified)")
            labelled.add("x")
    a, b = (f"$L_0^{p.split('_')[1]}$ (m)" for p in search.params)
    if box:
        ax.set_xlim(search.box[0], search.box[1])
        ax.set_ylim(search.box[2], search.box[3])
    ax.set_xlabel(a)
    ax.set_ylabel(b)
    ax.grid(alpha=0.3)
    return lines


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
