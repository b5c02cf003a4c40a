"""Figures of one cable: the sagging (Irvine) cable next to the straight ideal and elastic ones.

matplotlib is imported inside the drawing functions only, so importing this module (or
``sagedu``) does not import it; :func:`cable_models` and :func:`tension_vs_length` are plain
numerics that the widgets and the notebooks share.

A whole robot is drawn in 3D by :func:`plot_robot` (anchors, platform, sagging cables and their
chords) and moved by :func:`update_robot`; :func:`robot_geometry` computes its points.

Comparing the three cable models
--------------------------------
The paper's introduction (and its Fig. 1) contrasts three models of a cable from A to B:

* **ideal**: straight segment, rest length ``L0 = ||AB||`` whatever the tension;
* **elastic**: straight segment, ``rho = ||AB|| = L0 + tau / k`` with ``k = EA / L0``, i.e.
  ``rho = L0 (1 + tau / EA)``;
* **sagging** (Irvine, eq. 2): the elastic catenary, which depends on the weight ``w = mu g``.

They are compared here **for the same endpoint B**, because that is the question of the
inverse kinematics: for a given pose, what rest length must a winch pay out, and along which
line does the cable pull the platform? Given the sagging cable's data ``(Fx, Fz, L0)``, its
endpoint ``B = (x, z)`` from eq. 2 is the common endpoint; then

* the ideal and the elastic cables have the same shape, the chord AB; they differ by their
  rest lengths, ``L0_ideal = ||AB||`` and ``L0_elastic = ||AB|| / (1 + tau_B / EA)``, where the
  elastic cable is taken to carry the tension ``tau_B = sqrt(Fx^2 + Fz^2)`` that the sagging
  cable exerts on the platform (same load on the platform);
* the straight cables pull the platform along BA, the sagging one along its tangent at B:
  ``-(Fx, Fz)``. That tangent, not the chord, is the leg of the paper's *parallel equivalent
  robot* (eq. 5);
* the sagging cable's tension grows from ``tau_B`` at B to ``tau_A`` at A (its weight),
  while a straight cable's tension is the same all along.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .cable import CableEnds, G, cable_ends, cable_forces, cable_shape, irvine
from .kinematics import cable_geometry

if TYPE_CHECKING:  # only for annotations: importing matplotlib is what this module avoids
    from matplotlib.axes import Axes
    from matplotlib.lines import Line2D
    from matplotlib.quiver import Quiver
    from matplotlib.text import Text

    from .robot import Robot

__all__ = [
    "CableModels",
    "cable_models",
    "CableArtists",
    "plot_cable",
    "update_cable",
    "tension_vs_length",
    "plot_tension_vs_length",
    "RobotGeometry",
    "robot_geometry",
    "RobotArtists",
    "plot_robot",
    "update_robot",
]

#: Length of the longest drawn force arrow, as a fraction of the figure's extent.
ARROW_FRACTION = 0.25


@dataclass(frozen=True)
class CableModels:
    """One cable under the three models, for the endpoint of the sagging cable.

    Attributes
    ----------
    Fx, Fz, L0, EA, mu, g : float
        Data of the sagging cable (force of the platform on the cable at B, N; rest length, m;
        axial stiffness, N; linear density, kg/m; gravity, m/s^2).
    x, z : float
        Endpoint B in the cable frame (:func:`sagedu.irvine`, eq. 2), m.
    s, x_shape, z_shape : ndarray
        Unstretched arc length from A and the sagging cable's points (:func:`cable_shape`).
    ends : CableEnds
        Forces at both ends of the sagging cable (:func:`cable_ends`).
    """

    Fx: float
    Fz: float
    L0: float
    EA: float
    mu: float
    g: float
    x: float
    z: float
    s: np.ndarray
    x_shape: np.ndarray
    z_shape: np.ndarray
    ends: CableEnds

    @property
    def chord(self) -> float:
        """``||AB||``: the length of the straight ideal and elastic cables, m."""
        return math.hypot(self.x, self.z)

    @property
    def tension_A(self) -> float:
        """Tension of the sagging cable at A, ``||(Fx, Fz - w L0)||``, N."""
        return float(self.ends.tension_A)

    @property
    def tension_B(self) -> float:
        """Tension of the sagging cable at B, ``||(Fx, Fz)||``, N."""
        return float(self.ends.tension_B)

    @property
    def L0_ideal(self) -> float:
        """Rest length of the ideal cable ending at B: ``||AB||``, m."""
        return self.chord

    @property
    def L0_elastic(self) -> float:
        """Rest length of the straight elastic cable ending at B under ``tension_B``, m.

        From ``rho = L0 + tau / k`` with ``k = EA / L0``: ``L0 = rho / (1 + tau / EA)``.
        """
        return self.chord / (1.0 + self.tension_B / self.EA)

    @property
    def angle_at_B(self) -> float:
        """Angle between the sagging cable's pull ``-(Fx, Fz)`` and the chord BA, radians.

        Zero for a massless cable; the line of the pull, not the chord, is the leg of the
        parallel equivalent robot (eq. 5).
        """
        return abs(math.atan2(self.Fz, self.Fx) - math.atan2(self.z, self.x))


def cable_models(Fx: float, Fz: float, L0: float, EA: float, mu: float, g: float = G,
                 num: int = 101) -> CableModels:
    """The sagging cable of data ``(Fx, Fz, L0)`` and the straight cables with its endpoint.

    Parameters
    ----------
    Fx, Fz : float
        Force applied by the platform on the cable at B, N (``Fx >= 0``), as in eq. 2.
    L0 : float
        Rest length of the sagging cable, m.
    EA, mu, g : float
        Axial stiffness (N), linear density (kg/m), gravity (m/s^2).
    num : int
        Number of points along the sagging cable.

    Returns
    -------
    CableModels
        See the module docstring for how the straight models are matched to it.
    """
    x, z = irvine(Fx, Fz, L0, EA, mu, g)
    s, xs, zs = cable_shape(Fx, Fz, L0, EA, mu, g, num=num)
    ends = cable_ends(Fx, Fz, L0, mu, g)
    return CableModels(float(Fx), float(Fz), float(L0), float(EA), float(mu), float(g),
                       float(x), float(z), np.asarray(s, float), np.asarray(xs, float),
                       np.asarray(zs, float), ends)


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
    """
    (sagging,) = ax.plot([], [], "-", color="C0", lw=2, label="sagging (Irvine, eq. 2)")
    (chord,) = ax.plot([], [], "--", color="C1", lw=1.5,
                       label="ideal and elastic (straight)")
    (points,) = ax.plot([], [], "o", color="k", ms=4)
    # the pulls lie along the cable (its tangents) and the chord: draw them on top
    quiver = {"angles": "xy", "scale_units": "xy", "scale": 1.0, "width": 0.008, "zorder": 3}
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
    a.pulls.set_offsets([[0.0, 0.0], B])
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


def tension_vs_length(x: float, z: float, L0: np.ndarray, EA: float, mu: float,
                      g: float = G) -> tuple[np.ndarray, np.ndarray]:
    """Tension at B of a sagging and of a straight elastic cable ending at ``(x, z)``.

    For each rest length, the sagging cable's forces solve eq. 2 (:func:`sagedu.cable_forces`)
    and its tension at B is ``||(Fx, Fz)||``. The straight elastic cable of the same rest length
    has ``tau = k (rho - L0)`` with ``k = EA / L0`` and ``rho = ||AB||``, and is slack
    (``tau = 0``) when ``L0 >= rho``. The ideal cable exists only at ``L0 = rho``.

    Returns
    -------
    sagging, elastic : ndarray
        Tensions at B, N, one per rest length.
    """
    L0 = np.asarray(L0, dtype=float)
    rho = math.hypot(x, z)
    Fx, Fz = cable_forces(np.full_like(L0, x), np.full_like(L0, z), L0, EA, mu, g)
    sag = np.hypot(Fx, Fz)
    elastic = np.maximum(EA * (rho - L0) / L0, 0.0)
    return sag, elastic


def plot_tension_vs_length(ax: Axes, x: float, z: float, EA: float, mu: float, g: float = G,
                           *, excess: tuple[float, float] = (-0.002, 0.3),
                           num: int = 200) -> dict[str, Line2D]:
    """Plot :func:`tension_vs_length` against the excess length ``L0 / ||AB|| - 1``.

    Rest lengths run over ``||AB|| (1 + e)`` for ``e`` in ``excess`` (log tension axis). Below
    ``e = 0`` both cables are stretched and nearly agree; at ``e = 0`` the elastic model's
    tension drops to zero (slack), while the sagging cable keeps a finite tension: its weight
    still has to be carried.

    Returns
    -------
    dict
        ``"sagging"``, ``"elastic"`` and ``"ideal"`` (the vertical line ``L0 = ||AB||``).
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


@dataclass(frozen=True)
class RobotGeometry:
    """Where the parts of a robot are in a given state (world frame, m).

    Attributes
    ----------
    anchors : ndarray (n, 3)
        The winch exits ``A_i``.
    attachments : ndarray (n, 3)
        The attachment points ``B_i`` at the state's pose, ``C + R (b_i - c)``.
    platform : ndarray (m, 3)
        A closed polygon through the attachments (its first point repeated at the end).
    cables : list of ndarray (num, 3)
        The sagging shape of each cable, from ``A_i`` to its lower end.
    ends : ndarray (n, 3)
        The lower ends of the drawn cables. For a solution of eq. 2 they are the attachments;
        :attr:`end_gap` measures how far they are from them otherwise.
    """

    anchors: np.ndarray
    attachments: np.ndarray
    platform: np.ndarray
    cables: list
    ends: np.ndarray

    @property
    def end_gap(self) -> float:
        """Largest distance between a cable's drawn end and its attachment point, m."""
        return float(np.max(np.linalg.norm(self.ends - self.attachments, axis=1)))

    def points(self) -> np.ndarray:
        """Every drawn point, ``(k, 3)`` (to fit a view)."""
        return np.concatenate([self.anchors, self.attachments, *self.cables])


def _platform_order(robot: Robot) -> np.ndarray:
    """Attachments ordered by their angle about the platform's z axis through their centroid
    (platform frame): a polygon around a roughly planar platform."""
    b = np.asarray(robot.B, dtype=float)
    c = b.mean(axis=0)
    return np.argsort(np.arctan2(b[:, 1] - c[1], b[:, 0] - c[0]), kind="stable")


def robot_geometry(robot: Robot, state: dict, num: int = 41,
                   platform_order=None) -> RobotGeometry:
    """The points :func:`plot_robot` draws for a state (plain numerics, no matplotlib).

    Each cable is :func:`sagedu.cable_shape` in its vertical plane, mapped to the world frame
    with its angle ``alpha_i`` (eq. 3): a point ``(x, z)`` of the plane of cable i is
    ``A_i + x (cos alpha_i, sin alpha_i, 0) + z (0, 0, 1)``.

    Parameters
    ----------
    robot : Robot
    state : dict
        ``pose`` (6 coordinates), ``L0``, ``Fx``, ``Fz``, ``alpha`` (arrays of n), as given by
        :attr:`sagedu.Solution.state` or :meth:`sagedu.System.state`.
    num : int
        Points along each cable.
    platform_order : sequence of int, optional
        Order of the attachments along the platform polygon; default: by angle about their
        centroid (:func:`_platform_order`).

    Raises
    ------
    sagedu.InvalidInputError
        If a cable cannot be evaluated (``Fx < 0`` or ``L0 <= 0``).
    """
    pose = np.asarray(state["pose"], dtype=float)
    d, _ = cable_geometry(robot, pose)
    A = np.asarray(robot.A, dtype=float)
    B = A + np.asarray(d, dtype=float)
    L0, Fx, Fz, alpha = (np.asarray(state[k], dtype=float) for k in ("L0", "Fx", "Fz", "alpha"))
    up = np.array([0.0, 0.0, 1.0])
    cables = []
    for i in range(robot.n):
        _, xs, zs = cable_shape(Fx[i], Fz[i], L0[i], robot.EA[i], robot.mu[i], robot.g, num=num)
        across = np.array([math.cos(alpha[i]), math.sin(alpha[i]), 0.0])
        cables.append(A[i] + np.outer(np.asarray(xs, float), across)
                      + np.outer(np.asarray(zs, float), up))
    order = _platform_order(robot) if platform_order is None else np.asarray(platform_order, int)
    poly = B[np.concatenate([order, order[:1]])]
    ends = np.array([c[-1] for c in cables])
    return RobotGeometry(A, B, poly, cables, ends)


@dataclass
class RobotArtists:
    """What :func:`plot_robot` drew, for :func:`update_robot` to move.

    Attributes
    ----------
    ax : Axes
        The 3D axes drawn into.
    anchors, attachments, platform : Line2D
        Markers at the ``A_i`` and ``B_i`` and the platform polygon (3D lines).
    cables : list of Line2D
        The sagging cables.
    chords : list of Line2D
        The straight chords ``A_i B_i`` (dashed); empty without ``chords``.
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
    """

    ax: Axes
    anchors: Line2D
    attachments: Line2D
    platform: Line2D
    cables: list
    chords: list
    fit: bool
    num: int
    platform_order: np.ndarray | None = None
    geometry: RobotGeometry | None = None
    show_anchors: bool = True
    true_scale: bool = True

    @property
    def lines(self) -> list:
        """Every artist, in drawing order."""
        return [self.anchors, self.attachments, self.platform, *self.cables, *self.chords]

    def set_visible(self, visible: bool) -> None:
        """Show or hide the whole robot (a widget hides a state it could not solve)."""
        for line in self.lines:
            line.set_visible(bool(visible))
        self.anchors.set_visible(bool(visible) and self.show_anchors)


def plot_robot(ax3d: Axes, robot: Robot, state: dict, *, num: int = 41, chords: bool = True,
               color: str = "C0", label: str | None = None, anchors: bool = True,
               fit: bool = True, true_scale: bool = True, platform_color: str = "k",
               platform_order=None) -> RobotArtists:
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
    """
    geo = robot_geometry(robot, state, num=num, platform_order=platform_order)
    (anc,) = ax3d.plot(*geo.anchors.T, "^", color="k", ms=5, label="anchors A_i" if anchors
                       else None)
    anc.set_visible(anchors)
    (att,) = ax3d.plot(*geo.attachments.T, "o", color=platform_color, ms=3)
    (plat,) = ax3d.plot(*geo.platform.T, "-", color=platform_color, lw=1.5)
    cables = []
    for i, pts in enumerate(geo.cables):
        (ln,) = ax3d.plot(*pts.T, "-", color=color, lw=1.3,
                          label=label if i == 0 and label else None)
        cables.append(ln)
    chord_lines = []
    if chords:
        for i in range(robot.n):
            seg = np.stack([geo.anchors[i], geo.attachments[i]])
            (ln,) = ax3d.plot(*seg.T, "--", color="0.55", lw=0.8,
                              label="straight chords" if i == 0 and anchors else None)
            chord_lines.append(ln)
    ax3d.set_xlabel("x (m)")
    ax3d.set_ylabel("y (m)")
    ax3d.set_zlabel("z (m)")
    artists = RobotArtists(ax3d, anc, att, plat, cables, chord_lines, fit, int(num),
                           None if platform_order is None else np.asarray(platform_order, int),
                           geo, bool(anchors), bool(true_scale))
    if fit:
        _fit_3d(ax3d, geo.points(), true_scale)
    return artists


def update_robot(artists: RobotArtists, robot: Robot, state: dict) -> RobotGeometry:
    """Move the artists of :func:`plot_robot` to a new state, show them, and return it.

    Raises what :func:`robot_geometry` raises, leaving the artists as they were.
    """
    geo = robot_geometry(robot, state, num=artists.num, platform_order=artists.platform_order)
    artists.anchors.set_data_3d(*geo.anchors.T)
    artists.attachments.set_data_3d(*geo.attachments.T)
    artists.platform.set_data_3d(*geo.platform.T)
    for ln, pts in zip(artists.cables, geo.cables, strict=True):
        ln.set_data_3d(*pts.T)
    for i, ln in enumerate(artists.chords):
        ln.set_data_3d(*np.stack([geo.anchors[i], geo.attachments[i]]).T)
    for ln in [artists.attachments, artists.platform, *artists.cables, *artists.chords]:
        ln.set_visible(True)
    if artists.fit:
        _fit_3d(artists.ax, geo.points(), artists.true_scale)
    artists.geometry = geo
    return geo


def _fit_3d(ax3d: Axes, pts: np.ndarray, true_scale: bool = True, pad: float = 0.05) -> None:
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

__all__ += ["branch_values", "fold_value", "plot_branches", "plot_singular_values"]


def _state_value(state: dict, name: str) -> float:
    """``"L0_1"``, ``"Fx_3"`` ... read from a state dict (``L0``, ``Fx``, ``Fz``, ``alpha``)."""
    block, _, index = name.rpartition("_")
    return float(state[block][int(index) - 1])


def branch_values(branch, quantity: str) -> np.ndarray:
    """A quantity along a :class:`sagedu.Branch`, one value per point.

    ``quantity`` is an unknown of the branch's system (``"L0_1"``, ``"Fx_3"`` ...), or
    ``"det"`` (the square Jacobian's determinant, ``det J_IK`` for an IK branch), ``"det_J"``
    (the wrench matrix J of eq. 5) or ``"min_Fx"``.
    """
    if quantity == "det":
        return branch.dets
    if quantity == "det_J":
        return branch.det_Js
    if quantity == "min_Fx":
        return np.array([p.min_Fx for p in branch.points])
    return branch.values(quantity)


def fold_value(fold, quantity: str) -> float:
    """The same quantities at a located fold (:class:`sagedu.Fold`): ``det`` is 0 there."""
    if quantity == "det":
        return 0.0
    if quantity == "det_J":
        return float(fold.classification.det_J) if fold.classification else math.nan
    if quantity == "min_Fx":
        return float(np.min(fold.state["Fx"]))
    return _state_value(fold.state, quantity)


#: axis labels of :func:`plot_branches`
_BRANCH_LABELS = {"det": r"$|\mathbf{J}_{IK}|$", "det_J": r"$|\mathbf{J}|$",
                  "min_Fx": r"min $F_x$ (N)", "L0_1": r"$L_0^1$ (m)"}


def plot_branches(ax: Axes, branches, quantity: str, *, upto_fold: bool = False, fold=None,
                  labels=None, marker: str = ".-") -> list[Line2D]:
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

    Returns
    -------
    list of Line2D
        One per branch.
    """
    lines = []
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


def plot_singular_values(ax: Axes, sv, *, tol: float = 1e-10, floor: float = 1e-20,
                         title: str | None = None, color: str = "C0"):
    """Bar chart (log scale) of singular values, with the rank threshold ``tol * sv[0]``.

    Values at or below the threshold count as zeros for the numerical rank, as in
    :func:`sagedu.classify` (same default ``tol``); they are drawn in grey, and values below
    ``floor`` are drawn at ``floor`` (a log axis has no 0).

    Returns
    -------
    int
        The numerical rank drawn.
    """
    s = np.array([float(v) for v in sv])
    thr = tol * float(s[0]) if len(s) else 0.0
    big = s > thr
    k = np.arange(1, len(s) + 1)
    ax.bar(k, np.maximum(s, floor), color=[color if b else "0.6" for b in big])
    ax.set_yscale("log")
    ax.axhline(thr, color="C3", lw=1, ls="--", label=f"rank threshold {tol:g} x largest")
    ax.set_ylim(floor / 3, max(float(s.max()) if len(s) else 1.0, floor) * 5)
    ax.set_xticks(k)
    ax.set_xlabel("index of the singular value")
    ax.set_ylabel("singular value")
    rank = int(big.sum())
    ax.set_title(title if title is not None else f"numerical rank {rank} of {len(s)}",
                 fontsize=9)
    ax.legend(fontsize=7, loc="lower left")
    return rank


__all__ += ["TangentLines", "tangent_lines", "plot_tangent_lines"]


@dataclass(frozen=True)
class TangentLines:
    """The cable tangents at the attachments: the legs of the parallel equivalent robot.

    Attributes
    ----------
    B : ndarray (n, 3)
        The attachment points, world frame, m.
    n : ndarray (n, 3)
        Unit tangents at ``B_i`` (the first three rows of the columns of ``J``, eq. 5).
    axis_xy : ndarray (2,)
        The vertical line they are compared with (default through the centre of mass).
    closest : ndarray (n, 3)
        For each tangent line, its point closest to that vertical line.
    distance : ndarray (n,)
        Distance from each tangent line to the vertical line, m (0: they meet).
    """

    B: np.ndarray
    n: np.ndarray
    axis_xy: np.ndarray
    closest: np.ndarray
    distance: np.ndarray


def tangent_lines(robot: Robot, state: dict, axis_xy=None) -> TangentLines:
    """The tangent lines of the cables at ``B_i`` and how they pass a vertical line.

    The tangent of cable i at ``B_i`` is the line through ``B_i`` along ``n_i``, the force
    direction of the parallel equivalent robot (:func:`sagedu.wrench_matrix`). For each, the
    point closest to the vertical line through ``axis_xy`` (default: below the centre of
    mass) solves a 2 x 2 least-squares problem; the distance is 0 when they meet.
    """
    from .kinematics import wrench_matrix

    pose = np.asarray(state["pose"], dtype=float)
    d, _ = cable_geometry(robot, pose)
    B = np.asarray(robot.A, dtype=float) + np.asarray(d, dtype=float)
    n = np.asarray(wrench_matrix(robot, pose, state["Fx"], state["Fz"]), dtype=float)[:3].T
    xy = pose[:2] if axis_xy is None else np.asarray(axis_xy, dtype=float)
    closest, dist = np.empty_like(B), np.empty(len(B))
    up = np.array([0.0, 0.0, 1.0])
    for i in range(len(B)):
        # B + t n  versus  (xy, 0) + s up: minimise |B + t n - (xy, 0) - s up|
        M = np.stack([n[i], -up], axis=1)
        rhs = np.array([xy[0], xy[1], 0.0]) - B[i]
        (t, s), *_ = np.linalg.lstsq(M, rhs, rcond=None)
        p = B[i] + t * n[i]
        closest[i] = p
        dist[i] = float(np.linalg.norm(p - np.array([xy[0], xy[1], s])))
    return TangentLines(B, n, np.asarray(xy, dtype=float), closest, dist)


def plot_tangent_lines(ax: Axes, robot: Robot, state: dict, *, plane: str = "xz",
                       num: int = 41) -> TangentLines:
    """Side view (``plane`` ``"xz"`` or ``"yz"``) of the cables and of their tangents at
    ``B_i`` drawn up to their closest points to the vertical through the centre of mass."""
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
