"""Notebook 02 (kinematics): :func:`kinematics_explorer`.

Follows the IK solutions of a robot (by default MARIONET-CRANE at the paper's pose) while
sliders move the platform: warm-started Newton and a Kantorovich certificate per solution at
each move, then the stability of the equilibrium (:func:`sagedu.analyses.stability_at` on the
certified solution: proved in ball arithmetic), drawn with :func:`sagedu.plots.plot_robot`,
solid when stable and faint dash-dotted when unstable
(:func:`sagedu.presentation.style_by_stability`).
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import ipywidgets as w
import numpy as np

from sagedu._docstrings import shared_docs
from sagedu.analyses._ik_search import ik_solutions
from sagedu.analyses._stability import Stability, stability_at
from sagedu.errors import InvalidInputError
from sagedu.model._pose import Pose
from sagedu.model.robots import marionet_crane
from sagedu.paper._paper import MARIONET_POSE
from sagedu.presentation._stability_plots import stability_handles, style_by_stability
from sagedu.presentation.plots import plot_robot, update_robot
from sagedu.presentation.widgets._common import NEWTON_RUNS, BlitPNG, figure_image, newton_walk
from sagedu.solvers._certify import Certificate, certify
from sagedu.systems._system import System

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from sagedu.analyses import SolutionSet
    from sagedu.model import Robot

__all__ = ["TrackedSolution", "KinematicsExplorer", "kinematics_explorer", "NEWTON_ITERATIONS",
           "NEWTON_RUNS"]

#: Newton iterations allowed per step of :class:`KinematicsExplorer` (a warm start close to a
#: regular solution needs a handful; near a fold the step is halved instead).
NEWTON_ITERATIONS = 25


@dataclass
class TrackedSolution:
    """One IK solution followed by :class:`KinematicsExplorer` as the pose moves.

    Attributes
    ----------
    index : int
        1-based number of the solution (as in the search).
    system : sagedu.System
        The IK system at the current pose.
    u : ndarray
        The last converged unknown vector (the warm start of the next move).
    pose : ndarray (6,)
        The pose at which ``u`` was found.
    ok : bool
        Whether the solution was found *and certified* at the sliders' pose.
    message : str
        What happened (``"certified"``, or why not).
    certificate : sagedu.Certificate or None
        Kantorovich certificate at the current pose (None if Newton failed).
    iterations : int
        Newton iterations of the last move (all its steps).
    stability : sagedu.analyses.Stability or None
        The stability of the equilibrium at the certified solution (None before).

    Examples
    --------
    See :func:`kinematics_explorer`; :attr:`state` is ``system.state(u)``.
    """

    index: int
    system: System
    u: np.ndarray
    pose: np.ndarray
    ok: bool = True
    message: str = "certified"
    certificate: Certificate | None = None
    iterations: int = 0
    stability: Stability | None = None

    @property
    def state(self) -> dict:
        """The full state at ``u`` (:meth:`sagedu.systems.System.state`)."""
        return self.system.state(self.u)


class KinematicsExplorer(w.VBox):
    """The IK solutions of a robot, followed while sliders move the pose; see
    :func:`kinematics_explorer`.

    Attributes
    ----------
    x, y, z : ipywidgets.FloatSlider
        Position of the centre of mass, m (the orientation stays that of the initial pose).
    reset : ipywidgets.Button
        Back to the initial pose and solutions.
    image : ipywidgets.Image
        One 3D view per solution (:func:`sagedu.plots.plot_robot`), as PNG.
    readout : ipywidgets.HTML
        Per solution: certified or not, ``h``, existence radius, guaranteed digits, stable or
        not (with its evidence), lengths; or why it was lost.
    solutions : sagedu.SolutionSet
        The search at the initial pose (done once).
    tracked : list of TrackedSolution
        The solutions at the sliders' pose.
    lost_notes : list of matplotlib.text.Text
        Per solution, the note shown over its box while it is lost.

    Examples
    --------
    See :func:`kinematics_explorer`.
    """

    def __init__(self, robot: Robot, q0: ArrayLike, solutions: SolutionSet, *,
                 span: float | Sequence[float], step: float, max_halvings: int, dpi: int,
                 figsize_per_solution: float = 3.6) -> None:
        from matplotlib.figure import Figure

        self.robot, self.q0 = robot, np.array(q0, dtype=float)
        self.solutions = solutions
        self.max_halvings, self.dpi = int(max_halvings), dpi
        self.max_length = robot.max_length
        self._quiet = False
        self.tracked = [TrackedSolution(k + 1, s.system, np.array(s.u, dtype=float),
                                        self.q0.copy(), True, "certified", s.certificate)
                        for k, s in enumerate(solutions)]
        for t in self.tracked:
            t.stability = stability_at(t.system, t.u, t.certificate)
        self._initial = [(t.system, t.u.copy(), t.certificate, t.stability)
                         for t in self.tracked]
        spans = np.broadcast_to(np.asarray(span, dtype=float), (3,))
        style = {"description_width": "6em"}
        layout = w.Layout(width="28em")

        def slider(name, k):
            """The slider of pose coordinate k."""
            return w.FloatSlider(value=self.q0[k], min=self.q0[k] - spans[k],
                                 max=self.q0[k] + spans[k], step=step, description=name,
                                 continuous_update=False, readout_format=".4f", style=style,
                                 layout=layout)

        self.x = slider("x_g (m)", 0)
        self.y = slider("y_g (m)", 1)
        self.z = slider("z_g (m)", 2)
        self.reset = w.Button(description="back to the initial pose",
                              layout=w.Layout(width="fit-content"))
        self.readout = w.HTML()
        m = max(1, len(self.tracked))
        self.figure = Figure(figsize=(figsize_per_solution * m, figsize_per_solution))
        self.figure.subplots_adjust(left=0.0, right=0.92, bottom=0.14, top=0.93, wspace=0.22)
        self.image = figure_image(self.figure, dpi)
        self.artists = []
        for t in self.tracked:
            ax = self.figure.add_subplot(1, m, t.index, projection="3d")
            a = plot_robot(ax, robot, t.state, color=f"C{t.index - 1}")
            ax.set_title(f"IK solution {t.index}", fontsize=9)
            ax.tick_params(labelsize=6)
            self.artists.append(a)
        if not self.tracked:
            self.figure.add_subplot().text(0.5, 0.5, "no IK solution found at this pose",
                                           ha="center")
        else:
            # which style is which: the equilibrium's stiffness K (proved on the certificate)
            self.figure.legend(handles=stability_handles("0.3")[:2], loc="lower center",
                               ncol=2, fontsize=7, frameon=False)
        for s in (self.x, self.y, self.z):
            s.observe(self._on_change, names="value")
        self.reset.on_click(lambda _: self.back_to_start())
        # the 3D boxes stay as fitted to the initial pose (the sliders move the platform by
        # centimetres in a robot of 20 m): drawn once, then only the robots and the titles
        for a in self.artists:
            a.fit = False
        # a lost solution is said by a note over its empty box, shown only then: the titles
        # and the anchors never change, and stay in the background (redrawing the 3D axes
        # costs ten frames)
        self.lost_notes = [a.ax.text2D(0.5, 0.5, "lost: see the table", ha="center",
                                       va="center", transform=a.ax.transAxes, fontsize=9,
                                       color="#b00020", visible=False)
                           for a in self.artists]
        self._frame = BlitPNG(self.figure, dpi,
                              [ln for a in self.artists for ln in a.lines
                               if ln is not a.anchors] + self.lost_notes)
        controls = w.VBox([self.x, self.y, self.z, self.reset])
        super().__init__([w.HBox([controls, self.readout]), self.image])
        self._redraw()

    # ---------------------------------------------------------------- callbacks
    @property
    def pose(self) -> np.ndarray:
        """The sliders' pose coordinates (see :func:`kinematics_explorer`)."""
        q = self.q0.copy()
        q[:3] = (self.x.value, self.y.value, self.z.value)
        return q

    def _on_change(self, change: dict) -> None:
        """A slider moved: update, unless the code itself moved it."""
        if not self._quiet:
            self.update()

    def update(self) -> None:
        """Re-solve every solution at the sliders' pose, then redraw and rewrite the readout.

        Cheap by design: warm-started Newton (:func:`sagedu.solvers`) from the last solution
        found, straight to the new pose; if that fails, the step is halved (at most
        ``max_halvings`` times, as the paper does with its increment) and the move is made in
        pieces. The figure shows Newton's solutions at once; then one certificate
        (:func:`sagedu.solvers`) per solution, and a solution whose certificate is refused
        (or that reached another one's root) is taken out of the figure again before the
        readout is written; each certified solution's stability is judged on its certificate
        (:func:`sagedu.analyses.stability_at`) and its style follows. No search, no SymPy.

        Examples
        --------
        See :func:`kinematics_explorer` (moving a slider calls it).
        """
        q = self.pose
        before = [(t.system, t.u, t.pose) for t in self.tracked]
        for t in self.tracked:
            self._track(t, q)  # drawn in the last move's style until judged again
        # the figure first (what a student watches); the certificates take as long again
        self._draw_figure()
        withdrawn = False
        for t, prev in zip(self.tracked, before, strict=True):
            if t.ok and not self._certify(t):
                t.system, t.u, t.pose = prev
                withdrawn = True
        # two solutions that reach the same root (one jumped to the other's branch): keep the
        # first, and the other's warm start where it was
        for j, t in enumerate(self.tracked):
            for o in self.tracked[:j]:
                if (t.ok and o.ok and t.certificate is not None and o.certificate is not None
                        and not t.certificate.distinct_from(o.certificate)):
                    t.system, t.u, t.pose = before[j]
                    t.ok = False
                    t.message = (f"Newton reached the same root as solution {o.index} "
                                 "(it left its own branch)")
                    withdrawn = True
        for t in self.tracked:
            if t.ok:
                before_verdict = None if t.stability is None else t.stability.stable
                t.stability = stability_at(t.system, t.u, t.certificate)
                withdrawn |= t.stability.stable != before_verdict  # restyle
        if withdrawn:
            self._draw_figure()
        self.readout.value = self._readout()

    def _track(self, t: TrackedSolution, q: np.ndarray) -> None:
        """Carry one solution to pose q (halved steps); :meth:`_certify` then decides."""
        base = t.system.with_values(x=q[0], y=q[1], z=q[2])
        q_from = t.pose

        def system_at(f: float) -> System:
            """The IK system a fraction f of the way to q."""
            p = q_from + f * (q - q_from)
            return base if f == 1.0 else t.system.with_values(x=p[0], y=p[1], z=p[2])

        res, iterations, msg = newton_walk(system_at, t.u, self.max_halvings,
                                     max_iter=NEWTON_ITERATIONS)
        t.iterations = iterations
        if res is None or not res.converged:
            t.ok, t.certificate = False, None
            t.message = f"no solution found near the last one: Newton failed ({msg})"
            return
        t.system, t.u, t.pose = base, np.array(res.u, dtype=float), q.copy()
        t.ok, t.certificate, t.message = True, None, "Newton converged (not yet certified)"

    def _certify(self, t: TrackedSolution) -> bool:
        """Certify the solution Newton found (:func:`sagedu.solvers`); False if refused."""
        cert = certify(t.system, t.u)
        t.certificate = cert
        if not cert.certified:
            t.ok = False
            t.message = f"Newton converged but the certificate refused: {cert.reason}"
            return False
        t.message = "certified"
        return True

    def back_to_start(self) -> None:
        """Restore the initial pose and solutions (the search's).

        Examples
        --------
        See :func:`kinematics_explorer`.
        """
        for t, (system, u, cert, stab) in zip(self.tracked, self._initial, strict=True):
            t.system, t.u, t.pose, t.certificate = system, u.copy(), self.q0.copy(), cert
            t.stability = stab
            t.ok, t.message, t.iterations = True, "certified", 0
        self._quiet = True
        try:
            self.x.value, self.y.value, self.z.value = self.q0[:3]
        finally:
            self._quiet = False
        self._redraw()

    # ---------------------------------------------------------------- drawing
    def _redraw(self) -> None:
        """Draw the solutions found (hide the lost ones), render, rewrite the readout."""
        self._draw_figure()
        self.readout.value = self._readout()

    def _draw_figure(self) -> None:
        """Draw the solutions found (hide the lost ones) and render the figure."""
        for t, a, note in zip(self.tracked, self.artists, self.lost_notes, strict=True):
            if t.ok:
                update_robot(a, self.robot, t.state)
                style_by_stability(a, t.stability)
            else:
                a.set_visible(False)
            note.set_visible(not t.ok)
        self.image.value = self._frame()

    def _readout(self) -> str:
        """The readout's HTML: per solution its certificate and lengths, or why it was lost."""
        q = self.pose
        head = (f"<b>pose</b> x_g = {q[0]:.4f} m, y_g = {q[1]:.4f} m, z_g = {q[2]:.4f} m "
                f"({len(self.tracked)} solutions of the search at the initial pose)")
        rows = []
        for t in self.tracked:
            if t.ok:
                c = t.certificate
                assert c is not None  # a solution is ok only once certified
                st = t.state
                L0 = ", ".join(f"{v:.4f}" for v in st["L0"])
                note = ""
                if self.max_length is not None and (st["L0"] > self.max_length).any():
                    note = (f"<br><span style='color:#a05000'>a cable is longer than "
                            f"max_length = {self.max_length:g} m: not reachable by this "
                            "robot</span>")
                rows.append(
                    f"<tr><td>{t.index}</td><td style='color:#006000'>certified</td>"
                    f"<td>{c.h:.2e}</td><td>{c.existence_radius:.1e}</td><td>{c.digits}</td>"
                    f"<td>{self._stability_cell(t.stability)}</td>"
                    f"<td>{min(st['Fx']):.4g}</td><td>{L0}{note}</td></tr>")
            else:
                rows.append(f"<tr><td>{t.index}</td><td colspan='7' style='color:#b00020'>"
                            f"<b>not drawn:</b> {html.escape(t.message)}</td></tr>")
        table = ("<table style='font-family:monospace;font-size:85%'><tr><th>sol.</th>"
                 "<th>status</th><th>h</th><th>radius</th><th>digits</th><th>stability</th>"
                 "<th>min Fx (N)</th><th>L0 (m)</th></tr>" + "".join(rows) + "</table>")
        return f"<div>{head}<br>{table}</div>"

    @staticmethod
    def _stability_cell(st: Stability | None) -> str:
        """The readout's stability cell: the verdict, its smallest eigenvalue, its evidence."""
        if st is None:
            return "-"
        colour = {True: "#006000", False: "#b00020", None: "#a05000"}[st.stable]
        lo = st.smallest[0]
        return (f"<span style='color:{colour}'>{html.escape(st.label())}</span> "
                f"(min eig. {lo:.3g} N/m, {st.evidence})")


@shared_docs
def kinematics_explorer(robot: Robot | None = None,
                        pose: Pose | Sequence[float] | np.ndarray | None = None, *,
                        solutions: SolutionSet | None = None, search: dict | None = None,
                        span: float | Sequence[float] = 0.02, step: float = 0.0005,
                        max_halvings: int = 6, dpi: int = 72) -> KinematicsExplorer:
    """The IK solutions of a robot at a pose, followed while sliders move the platform.

    The search (:func:`sagedu.ik_solutions`, with the robot's ``max_length``) runs once, at
    ``pose``. Moving a slider re-solves each solution by Newton's method warm-started from its
    last position (paper section III.A.2: the branches are followed by small increments of
    the pose) and certifies it (:func:`sagedu.solvers`); the readout gives, per solution,
    the certificate's ``h``, existence radius and guaranteed digits. A solution that Newton
    loses (past a fold of its branch, where it meets another one) or that cannot be certified
    is not drawn, and the readout says why.

    Parameters
    ----------
    robot : Robot, optional
        Default: MARIONET-CRANE (:func:`sagedu.robots.marionet_crane`).
    pose : Pose or 3 or 6 coordinates, optional
        Default for MARIONET-CRANE: the paper's pose ``(1.196, 11.83, 2)``, ``R = I``.
    solutions : sagedu.SolutionSet, optional
        Solutions already found at ``pose`` (skips the search).
    search : dict, optional
        Keyword arguments of :func:`sagedu.ik_solutions` (``seed``, ``patience`` ...).
    span : float or 3 floats
        The sliders range over ``pose +- span`` (m). MARIONET-CRANE's solution 1 exists only
        for ``x_g`` within about 1 cm of the paper's pose.
    step : float
        Slider step (m).
    max_halvings : int
        If Newton fails on the direct step to the new pose, the step is halved, at most that
        many times (the smallest piece of a move is ``2**-max_halvings`` of it).
    dpi : int
        Resolution of the rendered figure.

    Returns
    -------
    KinematicsExplorer
        {widget_display}

    Raises
    ------
    InvalidInputError
        No pose for a robot other than MARIONET-CRANE, a pose of the wrong length, or
        solutions that are not IK solutions at the pose.

    Examples
    --------
    MARIONET-CRANE at the paper's pose (a short search; some seconds with the rendering):

    >>> from sagedu import robots
    >>> from sagedu.paper import MARIONET_POSE
    >>> from sagedu.analyses import ik_solutions
    >>> robot = robots.marionet_crane()
    >>> sols = ik_solutions(robot, MARIONET_POSE, max_starts=3)  # doctest: +SKIP
    >>> e = kinematics_explorer(robot, MARIONET_POSE, solutions=sols, dpi=20)  # doctest: +SKIP
    >>> e.x.value = 1.197  # doctest: +SKIP
    >>> [t.message for t in e.tracked]  # doctest: +SKIP
    ['certified', 'certified']
    >>> e.back_to_start(); float(e.pose[0])  # doctest: +SKIP
    1.196
    >>> kinematics_explorer(robots.cogiro())
    Traceback (most recent call last):
    ...
    sagedu.errors.InvalidInputError: give the pose at which to solve the IK of this robot
    """
    if robot is None:
        robot = marionet_crane()
    if pose is None:
        if robot.name != "marionet-crane":
            raise InvalidInputError("give the pose at which to solve the IK of this robot")
        pose = MARIONET_POSE
    if isinstance(pose, Pose):
        q0 = np.asarray(pose.coordinates, dtype=float)
    else:
        q0 = np.asarray(pose, dtype=float).reshape(-1)
        if q0.shape == (3,):
            q0 = np.concatenate([q0, np.zeros(3)])
        if q0.shape != (6,):
            raise InvalidInputError("the pose needs 3 (position) or 6 coordinates")
    if solutions is None:
        solutions = ik_solutions(robot, Pose.from_coordinates(q0), **(search or {}))
    for s in solutions:
        q = np.vectorize(float, otypes=[float])(s.system.q)
        if s.system.kind != "IK" or not np.allclose(q, q0, rtol=0, atol=1e-12):
            raise InvalidInputError(f"the solutions given are not IK solutions at the pose "
                                    f"{tuple(float(v) for v in q0)}")
    return KinematicsExplorer(robot, q0, solutions, span=span, step=step,
                              max_halvings=max_halvings, dpi=dpi)


