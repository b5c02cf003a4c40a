"""Figures of one cable: the sagging (Irvine) cable next to the straight ideal and elastic ones.

matplotlib is imported inside the drawing functions only, so importing this module (or
``sagedu``) does not import it; :func:`cable_models` and :func:`tension_vs_length` are plain
numerics that the widgets and the notebooks share.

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

if TYPE_CHECKING:  # only for annotations: importing matplotlib is what this module avoids
    from matplotlib.axes import Axes
    from matplotlib.lines import Line2D
    from matplotlib.quiver import Quiver
    from matplotlib.text import Text

__all__ = [
    "CableModels",
    "cable_models",
    "CableArtists",
    "plot_cable",
    "update_cable",
    "tension_vs_length",
    "plot_tension_vs_length",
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
