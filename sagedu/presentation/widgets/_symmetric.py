"""Notebook 03 (singularity types): :func:`symmetric_explorer`.

The symmetric 6-cable robot of paper section III.A.1 at, and near, its symmetric pose, where
``J`` and ``J_IK`` lose rank (a parallel-robot singularity).
"""

from __future__ import annotations

import html
from typing import TYPE_CHECKING

import ipywidgets as w
import numpy as np

from sagedu._docstrings import shared_docs
from sagedu.analyses._classify import Classification, classify
from sagedu.errors import SageduError
from sagedu.model._kinematics import cable_angles
from sagedu.model.robots import symmetric_six
from sagedu.paper._paper import symmetric_solution
from sagedu.presentation.plots import SV_HEADROOM, plot_singular_values
from sagedu.presentation.widgets._common import BlitPNG, figure_image, html_table, newton_walk
from sagedu.solvers._rank import numerical_rank
from sagedu.systems._constructors import fk_system

if TYPE_CHECKING:
    from sagedu.model import Robot
    from sagedu.systems import System

__all__ = ["SymmetricExplorer", "symmetric_explorer"]


class SymmetricExplorer(w.VBox):
    """The symmetric 6-cable robot of paper section III.A.1, moved off its symmetric pose;
    see :func:`symmetric_explorer`.

    Attributes
    ----------
    dL1, dL2 : ipywidgets.FloatSlider
        Change of the rest lengths of cables 1 and 2 from their values at the symmetric pose,
        mm. The platform goes where these lengths put it (the FK).
    reset : ipywidgets.Button
        Back to the symmetric pose.
    image : ipywidgets.Image
        Singular values of ``J`` (left) and of the scaled ``J_IK`` (right), log scale.
    readout : ipywidgets.HTML
        Pose, ranks, singularity type, Newton iterations, or the error message.
    state : dict
        The current state (``pose``, ``L0``, ``Fx``, ``Fz``, ``alpha``).
    classification : sagedu.Classification
        :func:`sagedu.classify` of the current state.
    iterations : int
        Newton iterations of the last move (0 at the symmetric pose: no Newton there).
    error : str or None
        Why the last move failed (the figure and readout then keep the previous state).

    Examples
    --------
    See :func:`symmetric_explorer`.
    """

    def __init__(self, robot: Robot, height: float, span_mm: float, step_mm: float,
                 dpi: int) -> None:
        from matplotlib.figure import Figure

        self.robot, self.dpi = robot, dpi
        pose, L0, Fx, Fz = symmetric_solution(robot, height)
        self.L0_symmetric = np.asarray(L0, dtype=float)
        self.q_symmetric = np.asarray(pose.coordinates, dtype=float)
        alpha = cable_angles(robot, self.q_symmetric)
        self.system = fk_system(robot, self.L0_symmetric)
        self.u_symmetric = self.system.pack(q=self.q_symmetric, Fx=Fx, Fz=Fz, alpha=alpha)
        self._solved = {(0.0, 0.0): self.u_symmetric}
        self.error: str | None = None
        self.iterations = 0
        self.state: dict = {}
        self.classification: Classification | None = None
        style = {"description_width": "12em"}
        layout = w.Layout(width="32em")

        def slider(desc):
            """A length slider, mm."""
            return w.FloatSlider(value=0.0, min=-span_mm, max=span_mm, step=step_mm,
                                 description=desc, continuous_update=False,
                                 readout_format=".1f", style=style, layout=layout)

        self.dL1 = slider("ΔL0 of cable 1 (mm)")
        self.dL2 = slider("ΔL0 of cable 2 (mm)")
        self.reset = w.Button(description="back to the symmetric pose",
                              layout=w.Layout(width="fit-content"))
        self.readout = w.HTML()
        self.figure = Figure(figsize=(8.0, 3.2))
        self.figure.subplots_adjust(left=0.09, right=0.99, bottom=0.16, top=0.9, wspace=0.2)
        self.axes = self.figure.subplots(1, 2, gridspec_kw={"width_ratios": [1, 2.4]})
        self.image = figure_image(self.figure, dpi)
        self._bars: list = []  # per axes: (bars, threshold line), once drawn
        self._quiet = False  # set while the reset moves both sliders
        for s in (self.dL1, self.dL2):
            s.observe(self._on_change, names="value")
        self.reset.on_click(lambda _: self._reset())
        controls = w.VBox([self.dL1, self.dL2, self.reset, self.readout])
        self.readout.layout.min_width = "40em"
        super().__init__([controls, self.image])
        self.update()

    def _on_change(self, change: dict) -> None:
        if not self._quiet:
            self.update()

    def _reset(self) -> None:
        """Both sliders back to 0 at once, then one update (no state in between)."""
        self._quiet = True
        try:
            self.dL1.value = 0.0
            self.dL2.value = 0.0
        finally:
            self._quiet = False
        self.update()

    def _solve(self, key: tuple[float, float]) -> tuple[np.ndarray, int]:
        """Warm-started Newton on the FK system, from the nearest state already solved; the
        move is cut in halves (at most 6 times) where Newton fails on the whole of it."""
        if key in self._solved:
            return self._solved[key], 0
        near = min(self._solved, key=lambda k: (k[0] - key[0]) ** 2 + (k[1] - key[1]) ** 2)

        def system_at(f: float) -> System:
            """The FK system a fraction f of the way from the nearest solved lengths."""
            return self._system_at(tuple(a + f * (b - a) for a, b in zip(near, key,
                                                                           strict=True)))

        res, its, msg = newton_walk(system_at, self._solved[near], 6)
        if res is None:
            raise SageduError(f"warm-started Newton on the FK did not converge: {msg}")
        self._solved[key] = res.u
        return res.u, its

    def _system_at(self, key: tuple[float, ...]) -> System:
        """The FK system at the symmetric lengths changed by ``key`` (m) on cables 1, 2."""
        L0 = self.L0_symmetric.copy()
        L0[0] += key[0]
        L0[1] += key[1]
        return self.system.with_values(L0=L0)

    def update(self) -> None:
        """Solve the FK at the sliders' lengths, classify, redraw.

        Examples
        --------
        See :func:`symmetric_explorer` (moving a slider calls it).
        """
        key = (self.dL1.value * 1e-3, self.dL2.value * 1e-3)
        try:
            u, its = self._solve(key)
            sys_k = self._system_at(key)
            st = sys_k.state(u)
            # float64 ranks only: the second-precision confirmation costs 0.2 s a move
            c = classify(self.robot, st["pose"], st["L0"], st["Fx"], st["Fz"], st["alpha"],
                         confirm=False)
        except SageduError as exc:
            self.error = str(exc)
            self.readout.value = (
                '<div style="color:#b00020"><b>No equilibrium found for these lengths.</b><br>'
                f"{html.escape(self.error)}<br>Move a slider back.</div>")
            return
        self.error, self.state, self.classification, self.iterations = None, st, c, its
        self._draw(c)
        self.image.value = self._frame()
        self.readout.value = self._readout()

    def _draw(self, c: Classification) -> None:
        """The singular values: drawn by :func:`sagedu.plots.plot_singular_values` the first
        time, then only the bars' heights and colours, the threshold and the titles change
        (the same picture, without rebuilding the axes at every move)."""
        # the titles do not say the ranks (the readout does, and the grey bars show them):
        # a title that changes redraws the whole background, ten frames' worth
        panels = ((c.sv_J, "C0", "singular values of J (eq. 5)"),
                  (c.sv_J_IK, "C1", "singular values of J_IK (scaled)"))
        if not self._bars:
            for ax, (sv, color, title) in zip(self.axes, panels, strict=True):
                plot_singular_values(ax, sv, tol=c.tol, color=color, title=title)
                self._bars.append((ax.containers[0], ax.lines[0]))
            self.axes[1].set_ylabel("")
            # the axes, the legends (above the bars) and the titles stay (log ticks and text
            # are most of a frame's cost): only the bars and the thresholds are drawn at a move
            moving = [a for bars, thr in self._bars for a in (*bars, thr)]
            self._frame = BlitPNG(self.figure, self.dpi, moving)
            return
        floor = 1e-20  # plot_singular_values' default
        for ax, (sv, color, _), (bars, thr) in zip(self.axes, panels, self._bars, strict=True):
            s = np.array([float(v) for v in sv])
            rank = numerical_rank(s, c.tol)
            for k, (bar, v) in enumerate(zip(bars, s, strict=True)):
                bar.set_height(max(v, floor))
                bar.set_color(color if k < rank else "0.6")
            thr.set_ydata([c.tol * s[0]] * 2)
            biggest = max(float(s.max()), floor)
            if not 0.3 * SV_HEADROOM <= ax.get_ylim()[1] / biggest <= 10 * SV_HEADROOM:
                # the largest value reached the legend or fell far: new limits, new background
                ax.set_ylim(floor / 3, SV_HEADROOM * biggest)
                self._frame.invalidate()

    def _readout(self) -> str:
        """The readout's HTML: pose change, ranks, type, how it was solved."""
        st, c = self.state, self.classification
        assert c is not None  # written after a successful update only
        dq = st["pose"] - self.q_symmetric
        if (self.dL1.value, self.dL2.value) == (0.0, 0.0):
            how = ("the symmetric solution (sagedu.paper.symmetric_solution): no Newton, "
                   "J_IK is singular here")
        elif self.iterations == 0:
            how = "warm-started Newton on the FK (solved before: kept)"
        else:
            how = f"warm-started Newton on the FK, {self.iterations} iteration(s)"
        return html_table([
            ("platform moved by", f"x {1e3 * dq[0]:+.2f} mm, y {1e3 * dq[1]:+.2f} mm, "
                                  f"z {1e3 * dq[2]:+.2f} mm"),
            ("turned by", f"roll {1e3 * dq[3]:+.2f}, pitch {1e3 * dq[4]:+.2f}, "
                          f"yaw {1e3 * dq[5]:+.2f} mrad"),
            ("Fx", f"{np.min(st['Fx']):.4g} to {np.max(st['Fx']):.4g} N"),
            ("rank J", f"{c.rank_J} of 6"),
            ("rank J_IK", f"{c.rank_J_IK} of 18"),
            ("rank J_FK", f"{c.rank_J_FK} of 24"),
            ("type (sagedu.classify)", c.type),
            ("solved by", how),
        ])


@shared_docs
def symmetric_explorer(robot: Robot | None = None, height: float = 2.0, span_mm: float = 50.0,
                       step_mm: float = 1.0, dpi: int = 72) -> SymmetricExplorer:
    """The symmetric robot of paper section III.A.1 at, and near, its symmetric pose.

    At the symmetric pose (centre of mass on the axis at ``height``, ``R = I``) the state is
    :func:`sagedu.paper.symmetric_solution`: ``J`` has rank 3 and ``J_IK`` rank 15, so
    Newton cannot be used on the IK there. Two sliders change the rest lengths of cables 1
    and 2; the platform moves to where the new lengths put it, found by warm-started Newton
    on the FK system (:func:`sagedu.fk_system`), which is regular at the symmetric state
    (rank ``J_FK`` = 24). The readout gives the pose change and the ranks and type from
    :func:`sagedu.classify`; the figure the singular values of ``J`` and ``J_IK``.

    Why lengths and not a pose slider: for this robot ``J`` has rank at most 5 at *every*
    pose with ``R = I`` (the horizontal projections of the ``A_i`` and ``B_i`` are
    homothetic, so every cable plane contains one vertical line, which every cable tangent
    meets), so the IK is singular along any x offset. Changing cable 1 alone keeps the mirror
    symmetry of the robot in the plane of cable 1 (rank J = 5); changing both breaks every
    symmetry and ``J`` recovers rank 6.

    Parameters
    ----------
    robot : Robot, optional
        Default :func:`sagedu.robots.symmetric_six`.
    height : float
        Height of the symmetric pose, m.
    span_mm, step_mm : float
        Slider range (``+- span_mm``) and step, mm.
    dpi : int
        Resolution of the rendered figure.

    Returns
    -------
    SymmetricExplorer
        {widget_display}

    Raises
    ------
    ConvergenceError
        The symmetric solution could not be computed (see
        :func:`sagedu.paper.symmetric_solution`).

    Examples
    --------
    At the symmetric pose ``J`` has rank 3; lengthening cables 1 and 2 breaks every symmetry
    and ``J`` recovers rank 6 (some seconds: warm-started Newton on the 24 FK unknowns):

    >>> e = symmetric_explorer(dpi=20)  # doctest: +SKIP
    >>> e.classification.type, e.classification.rank_J  # doctest: +SKIP
    ('parallel robot', 3)
    >>> e.dL1.value = 5.0; e.dL2.value = 3.0  # doctest: +SKIP
    >>> e.error, e.classification.rank_J  # doctest: +SKIP
    (None, 6)
    """
    return SymmetricExplorer(symmetric_six() if robot is None else robot, height, span_mm,
                             step_mm, dpi)


