"""Notebook 06 (COGIRO's FK singularities, paper section IV.A): :func:`cogiro_fold_explorer`
and :func:`cogiro_jump_explorer`.

Every FK branch of the experiment (:func:`sagedu.paper.cogiro_fk_study`) moves with one slider
on ``L0^1``: the robots at that length in 3D, and a branch plot where two solutions are seen
to merge at a fold; stable pieces of branches (index 0, :func:`sagedu.analyses.stability_events`)
are drawn thick, unstable ones thin. The jump past the reference branch's fold
(:func:`sagedu.paper.cogiro_jump`) plays along its steepest-descent path with a slider.
"""

from __future__ import annotations

import html
from typing import TYPE_CHECKING, Any

import ipywidgets as w
import numpy as np

from sagedu._docstrings import shared_docs
from sagedu.model._geometry import robot_geometry
from sagedu.presentation.widgets._common import BlitPNG, figure_image, html_table

if TYPE_CHECKING:
    from collections.abc import Iterable

    from mpl_toolkits.mplot3d.axes3d import Axes3D

    from sagedu.analyses import BranchEnds, BranchStability, Fold, Jump
    from sagedu.continuation import Branch

__all__ = ["Piece", "branch_pieces", "CogiroFoldExplorer", "cogiro_fold_explorer",
           "CogiroJumpExplorer", "cogiro_jump_explorer", "piece_indices"]


class Piece:
    """A stretch of a followed branch between two turning points of ``L0^1``: the parameter
    is monotone on it, so each ``L0^1`` in its range is one FK solution, found by linear
    interpolation between the two branch points around it (no solve: fast).

    Attributes
    ----------
    branch : int
        Index of the starting solution (``BranchEnds.ends``).
    order : int
        0 for the starting branch, 1 for the partner past the first fold, 2 ...
    t : ndarray
        ``L0^1`` at the points, increasing.
    u : ndarray
        The unknowns at the points (rows, in the order of ``t``).
    system : System
        The FK system of the branch (its ``L0^1`` is set at each use).
    index : int or None
        The stiffness index on the piece (constant between two folds), when known
        (:func:`piece_indices`).
    """

    index: int | None = None

    def __init__(self, branch: int, order: int, b: Branch, lo: int, hi: int,
                 ends: tuple[Fold | None, Fold | None] = (None, None)) -> None:
        self.branch, self.order, self.system = branch, order, b.system
        ts = list(b.parameters[lo:hi + 1])
        us = [p.u for p in b.points[lo:hi + 1]]
        # the located folds at the piece's ends, where the branch turns, close it exactly
        for where, fold in zip((0, len(ts)), ends, strict=True):
            if fold is not None:
                st = fold.state
                ts.insert(where, float(fold.value))
                us.insert(where, b.system.pack(q=np.asarray(st["pose"], dtype=float),
                                              Fx=np.asarray(st["Fx"], dtype=float),
                                              Fz=np.asarray(st["Fz"], dtype=float),
                                              alpha=np.asarray(st["alpha"], dtype=float)))
        t, u = np.asarray(ts, dtype=float), np.stack(us)
        if t[0] > t[-1]:
            t, u = t[::-1], u[::-1]
        self.t, self.u = np.asarray(t, dtype=float), u

    @property
    def label(self) -> str:
        """``branch k`` or ``partner of k`` (numbered from 1), ``(k, fold 2)`` after that."""
        k = self.branch + 1
        return (f"branch {k}" if self.order == 0 else f"partner of {k}" if self.order == 1
                else f"branch {k} after fold {self.order}")

    def covers(self, t: float) -> bool:
        """``t`` is within the piece's range."""
        return bool(self.t[0] <= t <= self.t[-1])

    def state(self, t: float) -> dict:
        """The interpolated state at ``L0^1 = t`` (in range)."""
        j = int(np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 2))
        s = (t - self.t[j]) / (self.t[j + 1] - self.t[j]) if self.t[j + 1] > self.t[j] else 0.0
        u = (1 - s) * self.u[j] + s * self.u[j + 1]
        return self.system.with_values(L0_1=float(t)).state(u)


def piece_indices(pieces: list[Piece], stability: list[BranchStability]) -> None:
    """Set each piece's :attr:`Piece.index` from :func:`sagedu.analyses.stability_events`: the
    starting solution's index on the first piece, then the index after each fold.

    Examples
    --------
    >>> piece_indices([], [])
    """
    by = {b.branch: b for b in stability}
    for p in pieces:
        b = by.get(p.branch)
        if b is None:
            continue
        p.index = (b.start.index if p.order == 0 else
                   b.folds[p.order - 1].after.index if p.order - 1 < len(b.folds) else None)


def branch_pieces(study: BranchEnds, max_order: int = 1) -> list[Piece]:
    """Every branch of ``study`` cut at its folds into :class:`Piece` objects, up to the
    piece ``max_order`` (1: the starting branch and the partner past its first fold).

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds
    max_order : int

    Returns
    -------
    list of Piece

    Examples
    --------
    >>> from sagedu.paper import cogiro_fk_study
    >>> pieces = branch_pieces(cogiro_fk_study(short=True))  # doctest: +SKIP
    >>> [p.label for p in pieces]  # doctest: +SKIP
    ['branch 1', 'partner of 1']
    """
    out = []
    for k, e in enumerate(study.ends):
        b = e.branch
        located = [e.fold, *e.chain] if e.fold is not None else []
        # the fold events in order, with their located fold where there is one
        folds = [located[j] if j < len(located) else None for j in range(len(b.folds))]
        # a fold event lies between the points index - 1 and index
        starts = [0, *[f.index for f in b.folds]]
        stops = [*[f.index - 1 for f in b.folds], len(b.points) - 1]
        at = [None, *folds, None]
        for order, (lo, hi) in enumerate(zip(starts, stops, strict=True)):
            if order > max_order or hi - lo < 1:
                break
            out.append(Piece(k, order, b, lo, hi, (at[order], at[order + 1])))
    return out


class CogiroFoldExplorer(w.VBox):
    """COGIRO's FK branches along ``L0^1`` with one slider; see :func:`cogiro_fold_explorer`.

    Attributes
    ----------
    L0_1 : ipywidgets.FloatSlider
        ``L0^1``, m.
    to_fold : ipywidgets.Dropdown
        Puts the slider at a branch's fold.
    robot_image, plot_image, readout : ipywidgets.Image, ipywidgets.Image, ipywidgets.HTML
    pieces : list of Piece
    current : list of (Piece, dict)
        The FK solutions at the slider's ``L0^1``: each piece that covers it and its state.
    status : str
        ``"N solutions"``, or ``"fold of branch k"`` within ``fold_tolerance`` of a fold.
    """

    def __init__(self, study: BranchEnds, quantity: str, dpi: int, step: float,
                 max_order: int, stability: list[BranchStability] | None = None) -> None:
        from matplotlib.colors import to_rgba
        from matplotlib.figure import Figure

        self.study, self.robot, self.quantity, self.dpi = study, study.robot, quantity, dpi
        self.pieces = branch_pieces(study, max_order)
        if stability is not None:
            piece_indices(self.pieces, stability)
        # RGBA of each piece (its branch's colour), converted once rather than at every move
        self._colors = np.array([to_rgba(f"C{p.branch % 10}") for p in self.pieces])
        self.folds = [(k, e.fold) for k, e in enumerate(study.ends) if e.fold is not None]
        self.fold_tolerance = 0.5 * step
        t_start = max(float(p.t[-1]) for p in self.pieces)
        t_min = min(float(p.t[0]) for p in self.pieces)
        # start where the experiment starts, at the lengths of the FK solutions (the partner
        # branches may run past them)
        # (on the slider's grid, just below them: the branches go down from there)
        t_value = min(max(np.floor(float(study.L0[0]) / step) * step, t_min), t_start)
        self.L0_1 = w.FloatSlider(value=t_value, min=np.floor(t_min / step) * step,
                                  max=t_start, step=step,
                                  description="L0^1 (m)", continuous_update=False,
                                  readout_format=".4f", layout=w.Layout(width="36em"))
        # the first entry says what the list is for (a value None would show an empty box)
        options = [("go to a fold ...", -1)] + [(f"fold of branch {k + 1}: L0^1 = "
                                                 f"{f.value_string[:8]}", k)
                                                for k, f in self.folds]
        self.to_fold = w.Dropdown(options=options, value=-1, layout=w.Layout(width="auto"))
        self.readout = w.HTML()
        # 3D: the robots at the slider's length. The axes, panes, ticks and anchors are drawn
        # once (a 3-D axes costs most of a full frame); a move draws the robots on them, as
        # three artists for all of them (every cable, every platform, every attachment:
        # a 3-D artist costs its projection and its draw call, whatever its size)
        from mpl_toolkits.mplot3d.art3d import Line3DCollection

        self.robot_figure = Figure(figsize=(5.2, 4.2))
        self.robot_figure.subplots_adjust(left=0, right=1, bottom=0, top=0.93)
        ax3 = self.robot_figure.add_subplot(projection="3d")
        ax3.plot(*np.asarray(self.robot.A, dtype=float).T, "^", color="k", ms=5)
        # solid cables: the starting branches; dashed: the partners past a fold
        self.cables = Line3DCollection([], linewidths=1.3)
        self.platforms = Line3DCollection([], colors="k", linewidths=1.5)
        ax3.add_collection(self.cables)
        ax3.add_collection(self.platforms)
        (self.attachments,) = ax3.plot([], [], [], "o", color="k", ms=3)
        for axis in "xyz":
            getattr(ax3, f"set_{axis}label")(f"{axis} (m)")
        self._fit(ax3)
        ax3.view_init(elev=20, azim=-60)
        self.ax3 = ax3
        ax3.set_title(" ", fontsize=9)
        self._robot_frame = BlitPNG(self.robot_figure, dpi, [
            ax3.title, self.cables, self.platforms, self.attachments])
        self.robot_image = figure_image(self.robot_figure, dpi)
        # 2D: the quantity against L0^1 on every piece, markers at the slider's length
        self.plot_figure = Figure(figsize=(5.2, 4.2))
        self.plot_figure.subplots_adjust(left=0.17, right=0.97, bottom=0.12, top=0.88)
        ax = self.plot_figure.add_subplot()
        for p in self.pieces:
            k = self.study.ends[p.branch].branch.system.index(quantity)
            # thick: a stable piece (index 0); thin: unstable (index >= 1)
            what = "" if p.index is None else " (stable)" if p.index == 0 else \
                f" (index {p.index})"
            ax.plot(p.t, [float(v) for v in p.u[:, k]], "-" if p.order == 0 else "--",
                    color=f"C{p.branch % 10}", lw=2.8 if p.index == 0 else 1.0,
                    label=p.label + what)
        for _, f in self.folds:
            ax.plot([float(f.value)], [_quantity(f.state, quantity)], "kx", ms=7)
        ax.set_xlabel("$L_0^1$ (m)")
        ax.set_ylabel(quantity)
        ax.set_title("solid: branches from the start; dashed: partners past a fold (x);\n"
                     "thick: stable (K positive definite); thin: unstable", fontsize=8)
        ax.grid(alpha=0.3)
        if len(self.pieces) <= 8:
            ax.legend(fontsize=7)
        # with more pieces a legend would hide the curves: the readout names the piece instead
        # one artist for the markers of every piece (rings in the piece's colour)
        self.markers = ax.scatter([], [], s=49, facecolors="none", linewidths=2, zorder=3)
        self.cursor = ax.axvline(t_value, color="C3", lw=1)
        self._frame = BlitPNG(self.plot_figure, dpi, [self.markers, self.cursor])
        self.plot_image = figure_image(self.plot_figure, dpi)
        self.status = ""
        self.current: list[tuple[Piece, dict]] = []
        self.L0_1.observe(lambda change: self.update(), names="value")
        self.to_fold.observe(self._go_to_fold, names="value")
        super().__init__([w.HBox([self.L0_1, self.to_fold]),
                          w.HBox([self.robot_image, self.plot_image]), self.readout])
        self.update()

    def _fit(self, ax3: Axes3D) -> None:
        """Fixed limits: every anchor and every attachment of every piece's ends."""
        parts = [np.asarray(self.robot.A, dtype=float)]
        for p in self.pieces:
            for t in (float(p.t[0]), float(p.t[-1])):
                st = p.state(t)
                parts.append(np.asarray(st["pose"][:3], dtype=float)[None, :])
        pts = np.vstack(parts)
        lo, hi = pts.min(axis=0) - 0.5, pts.max(axis=0) + 0.5
        lo[2] = min(lo[2], 0.0)
        ax3.set_xlim(lo[0], hi[0])
        ax3.set_ylim(lo[1], hi[1])
        ax3.set_zlim(lo[2], hi[2])
        ax3.set_box_aspect(tuple(hi - lo))

    def _go_to_fold(self, change: dict) -> None:
        if change["new"] < 0:
            return
        f = dict(self.folds)[change["new"]]
        self.L0_1.value = float(f.value)
        self.to_fold.value = -1  # back to its prompt: the same fold can be chosen again

    def update(self) -> None:
        """Move every robot and marker to the slider's ``L0^1`` and say what is there.

        Examples
        --------
        See :func:`cogiro_fold_explorer` (moving the slider calls it).
        """
        t = float(self.L0_1.value)
        # the pieces there, by index (their colours in self._colors)
        self._on = [j for j, p in enumerate(self.pieces) if p.covers(t)]
        self.current = [(self.pieces[j], self.pieces[j].state(t)) for j in self._on]
        near = [(k, f) for k, f in self.folds if abs(float(f.value) - t) <= self.fold_tolerance]
        n = self.n_solutions = _distinct_poses([st for _, st in self.current])
        self.status = (f"fold of branch {near[0][0] + 1}" if near
                       else f"{n} solution{'' if n == 1 else 's'}")
        self.markers.set_offsets(np.array([[t, _quantity(st, self.quantity)]
                                           for _, st in self.current]).reshape(-1, 2))
        self.markers.set_edgecolor(self._colors[self._on].tolist())
        self._draw_robots()
        self.cursor.set_xdata([t, t])
        self.ax3.title.set_text(f"L0^1 = {t:.4f} m: {n} FK solution(s)")
        self.robot_image.value = self._robot_frame()
        self.plot_image.value = self._frame()
        self.readout.value = self._readout(t, near)

    def _draw_robots(self) -> None:
        """The robots of :attr:`current` into the three artists of the 3-D view."""
        geos = [robot_geometry(self.robot, st, num=25) for _, st in self.current]
        n = self.robot.n
        self.cables.set_segments([c for g in geos for c in g.cables])
        self.cables.set_color(np.repeat(self._colors[self._on], n,
                                        axis=0).reshape(-1, 4))
        self.cables.set_linestyle(["-" if p.order == 0 else "--"
                                   for p, _ in self.current for _ in range(n)])
        self.platforms.set_segments([g.platform for g in geos])
        att = np.concatenate([g.attachments for g in geos]) if geos else np.empty((0, 3))
        self.attachments.set_data_3d(*att.T)

    def _readout(self, t: float, near: list[tuple[int, Fold]]) -> str:
        n = self.n_solutions  # counted by update, which calls this
        m = len(self.current)
        head = (f"<p><b>L0^1 = {t:.5f} m: {n} FK solution(s)</b> on {m} branch "
                f"piece{'' if m == 1 else 's'} (a partner branch that came back runs through "
                "a solution that starts a branch too)")
        if near:
            k, f = near[0]
            e = self.study.ends[k]
            head += (f"; <b>the fold of branch {k + 1}</b> at L0^1 = "
                     f"{html.escape(f.value_string)} m ({f.digits} certified digits, "
                     f"{html.escape(str(e.type))}): branch {k + 1} and its partner merge here")
        head += ".</p>"
        rows = []
        for p, st in self.current:
            q = np.asarray(st["pose"], dtype=float)
            Fx = np.asarray(st["Fx"], dtype=float)
            what = ("" if p.index is None else ": stable" if p.index == 0 else
                    f": unstable (index {p.index})")
            rows.append((p.label + what, f"C = ({q[0]:.3f}, {q[1]:.3f}, {q[2]:.3f}) m, "
                                         f"max Fx = {Fx.max():.3g} N, min Fx = {Fx.min():.3g} N"))
        return head + html_table(rows)


def _quantity(state: dict, quantity: str) -> float:
    """A pose coordinate (``"z_g"`` ...) or a cable quantity (``"Fx_1"`` ...) of a state."""
    from sagedu.model._pose import COORDINATES
    from sagedu.systems._parameters import state_value

    name = quantity.removesuffix("_g")  # the unknowns x_g, y_g, z_g are pose x, y, z
    if name in COORDINATES:
        return float(state["pose"][COORDINATES.index(name)])
    return float(state_value(state, quantity))


@shared_docs
def cogiro_fold_explorer(study: BranchEnds | None = None, quantity: str = "z_g", dpi: int = 72,
                         step: float = 1e-3, max_order: int = 1,
                         stability: list[BranchStability] | bool | None = True
                         ) -> CogiroFoldExplorer:
    """COGIRO's FK branches (paper section IV.A) with one slider on ``L0^1``.

    The branches are computed once (:func:`sagedu.paper.cogiro_fk_study`) or given; the
    slider's callback only interpolates between branch points (:class:`Piece`), for every
    branch at once: the robots in 3D (solid cables: the starting branches; dashed: the
    partners past a fold) and ``quantity`` against ``L0^1``, where a branch and its partner
    meet at the fold (black cross). Within half a step of a fold the readout names it, with
    its certified value and type.

    Parameters
    ----------
    study : sagedu.analyses.BranchEnds, optional
        Default ``cogiro_fk_study(short=sagedu.ci_mode())``.
    quantity : str
        What the right plot shows: an unknown of the FK system (``"z_g"``, ``"x_g"``,
        ``"Fx_1"`` ...).
    dpi : int
    step : float
        Slider step, m.
    max_order : int
        Pieces per branch beyond the first (:func:`branch_pieces`).
    stability : list of BranchStability or bool
        The index of every piece (:func:`sagedu.analyses.stability_events`); True (default):
        computed (kept on disk, :mod:`sagedu.memo`); False or None: not shown.

    Returns
    -------
    CogiroFoldExplorer
        {widget_display}

    Examples
    --------
    >>> from sagedu.paper import cogiro_fk_study
    >>> e = cogiro_fold_explorer(cogiro_fk_study(short=True), dpi=20)  # doctest: +SKIP
    >>> e.L0_1.value = float(e.folds[0][1].value) + 0.05  # doctest: +SKIP
    >>> e.status  # doctest: +SKIP
    '2 solutions'
    """
    if study is None:
        from sagedu.paper._paper import cogiro_fk_study
        from sagedu.presentation._nbutil import ci_mode

        study = cogiro_fk_study(short=ci_mode())
    if stability is True:
        from sagedu.analyses._jumps import stability_events
        from sagedu.memo import cached

        stability = cached(stability_events, study)
    return CogiroFoldExplorer(study, quantity, dpi, step, max_order,
                              stability if isinstance(stability, list) else None)


def _distinct_poses(states: Iterable[dict], tol: float = 1e-3) -> int:
    # the same solution seen on two pieces (a partner back at a starting solution) counts once
    # (interpolated on two polylines of one curve: equal to about 1e-4, distinct solutions are
    # centimetres apart except at a fold, where they are one);
    # angles compared modulo a whole turn
    kept: list[np.ndarray] = []
    for st in states:
        q = np.asarray(st["pose"], dtype=float)
        for r in kept:
            d = q - r
            d[3:] = (d[3:] + np.pi) % (2 * np.pi) - np.pi
            if np.max(np.abs(d)) <= tol:
                break
        else:
            kept.append(q)
    return len(kept)


class CogiroJumpExplorer(w.VBox):
    """The jump past a fold, along its steepest-descent path; see :func:`cogiro_jump_explorer`.

    Attributes
    ----------
    jump : sagedu.analyses.Jump
    step : ipywidgets.IntSlider
        The frame along the path (0: released at the fold, last: landed).
    play : ipywidgets.Play
        Runs the slider (an animation).
    frames : list of dict
        The state at each frame (the cables solved at the path's pose).
    s : ndarray
        Distance travelled by the centre of mass at each frame, m.
    robot_image, plot_image, readout : ipywidgets.Image, ipywidgets.Image, ipywidgets.HTML
    """

    def __init__(self, jump: Jump, robot: Any, dpi: int, frames: int) -> None:
        from matplotlib.figure import Figure
        from mpl_toolkits.mplot3d.art3d import Line3DCollection

        from sagedu.analyses._descent import GradientFlow
        from sagedu.presentation._stability_plots import plot_descent

        self.jump, self.robot, self.dpi = jump, robot, dpi
        path = jump.path
        system = jump.landing.system
        flow = GradientFlow(system)
        self.index = path.thinned(frames)
        self.frames = [system.state(flow.at(path.q[k])[0]) for k in self.index]
        s_all = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(path.q[:, :3], axis=0), axis=1))]
        self.s = s_all[self.index]
        last = len(self.frames) - 1
        self.step = w.IntSlider(value=0, min=0, max=last, description="descent",
                                continuous_update=False, layout=w.Layout(width="30em"))
        self.play = w.Play(value=0, min=0, max=last, interval=150, description="play")
        w.jslink((self.play, "value"), (self.step, "value"))
        self.readout = w.HTML()
        # 3D: the robot at the fold (grey), where it lands (green), and the moving one
        self.robot_figure = Figure(figsize=(5.2, 4.2))
        self.robot_figure.subplots_adjust(left=0, right=1, bottom=0, top=0.93)
        ax3 = self.robot_figure.add_subplot(projection="3d")
        ax3.plot(*np.asarray(robot.A, dtype=float).T, "^", color="k", ms=5)
        for st, color, style in ((self.frames[0], "0.6", ":"), (self.frames[-1], "C2", "--")):
            g = robot_geometry(robot, st, num=25)
            ax3.add_collection(Line3DCollection(g.cables, colors=color, linewidths=1.0,
                                                linestyles=style))
            ax3.plot(*g.platform.T, "-", color=color, lw=1.2)
        self.cables = Line3DCollection([], colors="C0", linewidths=1.5)
        self.platform = Line3DCollection([], colors="k", linewidths=1.8)
        ax3.add_collection(self.cables)
        ax3.add_collection(self.platform)
        pts = np.vstack([np.asarray(robot.A, dtype=float)]
                        + [np.asarray(st["pose"][:3], dtype=float)[None, :] for st in self.frames])
        lo, hi = pts.min(axis=0) - 0.5, pts.max(axis=0) + 0.5
        lo[2] = min(lo[2], 0.0)
        for axis, a, b in zip("xyz", lo, hi, strict=True):
            getattr(ax3, f"set_{axis}lim")(a, b)
            getattr(ax3, f"set_{axis}label")(f"{axis} (m)")
        ax3.set_box_aspect(tuple(hi - lo))
        ax3.view_init(elev=20, azim=-60)
        ax3.set_title(" ", fontsize=9)
        self.ax3 = ax3
        self._robot_frame = BlitPNG(self.robot_figure, dpi, [ax3.title, self.cables,
                                                             self.platform])
        self.robot_image = figure_image(self.robot_figure, dpi)
        # 2D: the energy along the path, a marker at the frame
        self.plot_figure = Figure(figsize=(5.2, 4.2))
        self.plot_figure.subplots_adjust(left=0.2, right=0.97, bottom=0.12, top=0.9)
        ax = self.plot_figure.add_subplot()
        plot_descent(ax, path)
        ax.set_title("steepest descent past the fold: dotted grey, the robot at the fold;\n"
                     "dashed green, where it lands (a stable FK solution)", fontsize=8)
        ax.legend(fontsize=7, loc="upper right")
        (self.marker,) = ax.plot([], [], "o", ms=9, mfc="none", mec="k", mew=2)
        self._frame = BlitPNG(self.plot_figure, dpi, [self.marker])
        self.plot_image = figure_image(self.plot_figure, dpi)
        self.step.observe(lambda change: self.update(), names="value")
        super().__init__([w.HBox([self.play, self.step]),
                          w.HBox([self.robot_image, self.plot_image]), self.readout])
        self.update()

    def update(self) -> None:
        """Draw the robot at the slider's frame and say where it is.

        Examples
        --------
        See :func:`cogiro_jump_explorer` (moving the slider calls it).
        """
        k = int(self.step.value)
        st = self.frames[k]
        g = robot_geometry(self.robot, st, num=25)
        self.cables.set_segments(g.cables)
        self.platform.set_segments([g.platform])
        p = self.jump.path
        j = int(self.index[k])
        self.marker.set_data([self.s[k]], [p.energy[j]])
        self.ax3.title.set_text(f"frame {k} of {len(self.frames) - 1}: C moved "
                                f"{self.s[k]:.3f} m")
        self.robot_image.value = self._robot_frame()
        self.plot_image.value = self._frame()
        q = np.asarray(st["pose"], dtype=float)
        head = (f"<p><b>L0^1 = {html.escape(self.jump.L0[0])} m</b> ({self.jump.delta:g} m past "
                f"the fold at {html.escape(self.jump.fold_value[:10])}): frame {k}, energy "
                f"{p.energy[j]:.4g} J from the start, static residual {p.residual[j]:.2g} m g "
                f"(the path is a float flow: {p.evidence}).</p>")
        if k == len(self.frames) - 1:
            where = (f"solution {self.jump.lands_on + 1} of the complete search there"
                     if self.jump.lands_on is not None else "a certified FK solution")
            head += (f"<p>Landed: {html.escape(where)}, "
                     f"{html.escape(self.jump.landing_stability.describe())}.</p>")
        self.readout.value = head + html_table([
            ("pose", f"C = ({q[0]:.3f}, {q[1]:.3f}, {q[2]:.3f}) m, angles ({q[3]:.3f}, "
                     f"{q[4]:.3f}, {q[5]:.3f}) rad"),
            ("smallest stiffness eigenvalue", f"{p.smallest[j]:.4g} N/m (at this pose; "
                                              "negative: the energy curves down here)")])


def cogiro_jump_explorer(jump: Jump | None = None, robot: Any = None, dpi: int = 72,
                         frames: int = 60) -> CogiroJumpExplorer:
    """The jump past the reference branch's fold (section IV.A) with a slider (and a play
    button) along its steepest-descent path (:func:`sagedu.paper.cogiro_jump`).

    Parameters
    ----------
    jump : sagedu.analyses.Jump, optional
        Default ``cogiro_jump(short=sagedu.ci_mode())``.
    robot : Robot, optional
        To draw (default: the landing solution's).
    dpi : int
    frames : int
        Frames along the path (evenly spread along its length).

    Returns
    -------
    CogiroJumpExplorer

    Examples
    --------
    >>> from sagedu.paper import cogiro_jump
    >>> e = cogiro_jump_explorer(cogiro_jump(short=True), dpi=20)  # doctest: +SKIP
    >>> e.step.value = e.step.max  # doctest: +SKIP
    >>> "Landed" in e.readout.value  # doctest: +SKIP
    True
    """
    if jump is None:
        from sagedu.paper._stability_iv import cogiro_jump
        from sagedu.presentation._nbutil import ci_mode

        jump = cogiro_jump(short=ci_mode())
    return CogiroJumpExplorer(jump, jump.landing.system.robot if robot is None else robot, dpi,
                              frames)
