"""Interactive widgets for the notebooks (ipywidgets; import this module only where needed).

:func:`cable_explorer` shows one sagging cable next to the straight ideal and elastic cables
of the same endpoint (:mod:`sagedu.plots`), driven either by the forces ``(Fx, Fz)`` at B or by
the endpoint ``(x, z)``. The figure is a plain :class:`matplotlib.figure.Figure` rendered to
PNG into an :class:`ipywidgets.Image`, so that it works with any matplotlib backend, needs no
``ipympl``, and its callbacks run without a front end: setting a slider's ``value`` in a test
redraws the figure and the readout.

:func:`kinematics_explorer` follows the IK solutions of a robot (by default MARIONET-CRANE at
the paper's pose) while sliders move the platform: warm-started Newton and a Kantorovich
certificate per solution at each move, drawn with :func:`sagedu.plots.plot_robot`.
"""

from __future__ import annotations

import html
import io
from dataclasses import dataclass

import ipywidgets as w
import numpy as np

from .cable import G, cable_forces
from .errors import SageduError
from .plots import CableModels, plot_cable, update_cable
from .robots import CABLE_EA, CABLE_MU

__all__ = ["CableExplorer", "cable_explorer", "KinematicsExplorer", "kinematics_explorer",
           "TrackedSolution"]

FORCES, ENDPOINT = "forces", "endpoint"


class CableExplorer(w.VBox):
    """A sagging cable driven by sliders; see :func:`cable_explorer`.

    Attributes
    ----------
    mode : ipywidgets.ToggleButtons
        ``"forces"`` (sliders ``Fx``, ``Fz`` drive, eq. 2 gives the endpoint) or
        ``"endpoint"`` (sliders ``x``, ``z`` drive, :func:`sagedu.cable_forces` gives the
        forces).
    L0, Fx, Fz, x, z : ipywidgets.FloatSlider
        Rest length (m), force of the platform on the cable at B (N), endpoint (m). The
        sliders that do not drive follow the result and are disabled.
    image : ipywidgets.Image
        The figure, as PNG.
    readout : ipywidgets.HTML
        Endpoint, forces and tensions at A and B, or the error message.
    models : CableModels or None
        What is drawn (``None`` before the first successful update).
    error : str or None
        The message of the last failed update, ``None`` if it succeeded.
    """

    def __init__(self, L0: float, Fx: float, Fz: float, EA: float, mu: float, g: float,
                 dpi: int = 80):
        from matplotlib.figure import Figure

        self.EA, self.mu, self.g, self.dpi = float(EA), float(mu), float(g), dpi
        self.models: CableModels | None = None
        self.error: str | None = None
        self._quiet = False  # set while the sliders are moved by the code, not by the user
        style = {"description_width": "9em"}
        layout = w.Layout(width="30em")

        def slider(desc, value, lo, hi, step):
            return w.FloatSlider(value=value, min=lo, max=hi, step=step, description=desc,
                                 continuous_update=False, readout_format=".4g", style=style,
                                 layout=layout)

        self.mode = w.ToggleButtons(options=[("drive by forces (Fx, Fz)", FORCES),
                                             ("drive by endpoint (x, z)", ENDPOINT)],
                                    value=FORCES)
        self.L0 = slider("rest length L0 (m)", L0, 0.5, 30.0, 0.05)
        self.Fx = slider("Fx (N)", Fx, 0.0, 200.0, 0.1)
        self.Fz = slider("Fz (N)", Fz, -200.0, 50.0, 0.1)
        self.x = slider("x of B (m)", 0.0, 0.0, 30.0, 0.01)
        self.z = slider("z of B (m)", 0.0, -30.0, 10.0, 0.01)
        self.image = w.Image(format="png")
        self.readout = w.HTML()

        self.figure = Figure(figsize=(6.0, 4.5))
        ax = self.figure.add_subplot()
        self.artists = plot_cable(ax, Fx, Fz, L0, EA, mu, g)

        for s in (self.L0, self.Fx, self.Fz, self.x, self.z):
            s.observe(self._on_change, names="value")
        self.mode.observe(self._on_change, names="value")
        controls = w.VBox([self.mode, self.L0, self.Fx, self.Fz, self.x, self.z, self.readout])
        super().__init__([w.HBox([self.image, controls])])
        self.update()

    # ---------------------------------------------------------------- callbacks
    def _on_change(self, change: dict) -> None:
        if not self._quiet:
            self.update()

    def update(self) -> None:
        """Recompute from the driving sliders, then redraw the figure and the readout."""
        by_forces = self.mode.value == FORCES
        for s in (self.Fx, self.Fz):
            s.disabled = not by_forces
        for s in (self.x, self.z):
            s.disabled = by_forces
        L0 = self.L0.value
        try:
            if by_forces:
                Fx, Fz = self.Fx.value, self.Fz.value
            else:
                Fx, Fz = (float(f) for f in cable_forces(self.x.value, self.z.value, L0,
                                                         self.EA, self.mu, self.g))
            m = update_cable(self.artists, Fx, Fz, L0, self.EA, self.mu, self.g)
        except SageduError as exc:
            self._fail(exc, by_forces)
            return
        self.models, self.error = m, None
        if by_forces:
            self._follow(self.x, m.x)
            self._follow(self.z, m.z)
        else:
            self._follow(self.Fx, m.Fx)
            self._follow(self.Fz, m.Fz)
        self._render()
        self.readout.value = _readout(m)

    def _fail(self, exc: SageduError, by_forces: bool) -> None:
        """Keep the last figure and say what went wrong and what to do."""
        what = ("eq. 2 cannot be evaluated for these forces" if by_forces else
                "no forces found that put the cable's end at this (x, z) "
                "(sagedu.cable_forces failed)")
        self.error = f"{what}: {exc}"
        self.readout.value = (
            '<div style="color:#b00020"><b>Cannot draw this cable.</b><br>'
            f"{html.escape(self.error)}<br>Move a slider back to a reachable value.</div>"
        )

    def _follow(self, s: w.FloatSlider, value: float) -> None:
        """Show a computed value on a non-driving slider, widening its range if needed."""
        self._quiet = True
        try:
            if value > s.max:
                s.max = value
            if value < s.min:
                s.min = value
            s.value = value
        finally:
            self._quiet = False

    def _render(self) -> None:
        buf = io.BytesIO()
        self.figure.savefig(buf, format="png", dpi=self.dpi, bbox_inches="tight")
        self.image.value = buf.getvalue()


def _readout(m: CableModels) -> str:
    """The numbers of a drawn cable, as HTML."""
    fa = m.ends.force_on_anchor_A
    rows = [
        ("endpoint B", f"x = {m.x:.6g} m, z = {m.z:.6g} m  (||AB|| = {m.chord:.6g} m)"),
        ("force on cable at B", f"Fx = {m.Fx:.6g} N, Fz = {m.Fz:.6g} N"),
        ("tension at A", f"{m.tension_A:.6g} N  (pull on the winch ({float(fa[0]):.4g}, "
                         f"{float(fa[1]):.4g}) N)"),
        ("tension at B", f"{m.tension_B:.6g} N"),
        ("rest length", f"sagging {m.L0:.6g} m, straight elastic {m.L0_elastic:.6g} m, "
                        f"ideal {m.L0_ideal:.6g} m"),
    ]
    body = "".join(f"<tr><td style='padding-right:1em'>{k}</td><td>{html.escape(v)}</td></tr>"
                   for k, v in rows)
    return f"<table style='font-family:monospace;font-size:90%'>{body}</table>"


def cable_explorer(L0: float = 10.0, Fx: float = 10.0, Fz: float = -2.0, EA: float = CABLE_EA,
                   mu: float = CABLE_MU, g: float = G, dpi: int = 80) -> CableExplorer:
    """An interactive sagging cable, next to the straight ideal and elastic cables.

    Sliders set the rest length ``L0`` and either the force ``(Fx, Fz)`` that the platform
    applies on the cable at B (the endpoint follows from eq. 2) or, with the toggle, the
    endpoint ``(x, z)`` (the forces follow from :func:`sagedu.cable_forces`; its failure is
    shown as a message). The figure is :func:`sagedu.plots.plot_cable`; the readout gives the
    endpoint and the tensions at A and B.

    Parameters
    ----------
    L0, Fx, Fz : float
        Initial rest length (m) and forces (N).
    EA, mu, g : float
        Axial stiffness (N), linear density (kg/m), gravity (m/s^2); by default the cable of
        the presets (:data:`sagedu.robots.CABLE_EA`, :data:`sagedu.robots.CABLE_MU`).
    dpi : int
        Resolution of the rendered figure.

    Returns
    -------
    CableExplorer
        An :class:`ipywidgets.VBox`; display it (last expression of a cell).
    """
    return CableExplorer(L0, Fx, Fz, EA, mu, g, dpi=dpi)


# ------------------------------------------------------------------ IK of a whole robot

#: The pose of paper section III.A.2 (MARIONET-CRANE, R = I), m.
MARIONET_POSE = (1.196, 11.83, 2.0)
#: Newton iterations allowed per step of :class:`KinematicsExplorer` (a warm start close to a
#: regular solution needs a handful; near a fold the step is halved instead).
NEWTON_ITERATIONS = 25
#: Newton runs allowed per solution and move (keeps a slider callback well under a second).
NEWTON_RUNS = 40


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
    """

    index: int
    system: object
    u: np.ndarray
    pose: np.ndarray
    ok: bool = True
    message: str = "certified"
    certificate: object = None
    iterations: int = 0

    @property
    def state(self) -> dict:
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
        Per solution: certified or not, ``h``, existence radius, guaranteed digits, lengths;
        or why it was lost.
    solutions : sagedu.SolutionSet
        The search at the initial pose (done once).
    tracked : list of TrackedSolution
        The solutions at the sliders' pose.
    """

    def __init__(self, robot, q0, solutions, *, span, step, max_halvings: int, dpi: int,
                 figsize_per_solution: float = 3.6):
        from matplotlib.figure import Figure

        from .plots import plot_robot

        self.robot, self.q0 = robot, np.array(q0, dtype=float)
        self.solutions = solutions
        self.max_halvings, self.dpi = int(max_halvings), dpi
        self.max_length = robot.max_length
        self._quiet = False
        self.tracked = [TrackedSolution(k + 1, s.system, np.array(s.u, dtype=float),
                                        self.q0.copy(), True, "certified", s.certificate)
                        for k, s in enumerate(solutions)]
        self._initial = [(t.system, t.u.copy(), t.certificate) for t in self.tracked]
        spans = np.broadcast_to(np.asarray(span, dtype=float), (3,))
        style = {"description_width": "6em"}
        layout = w.Layout(width="28em")

        def slider(name, k):
            return w.FloatSlider(value=self.q0[k], min=self.q0[k] - spans[k],
                                 max=self.q0[k] + spans[k], step=step, description=name,
                                 continuous_update=False, readout_format=".4f", style=style,
                                 layout=layout)

        self.x = slider("x_g (m)", 0)
        self.y = slider("y_g (m)", 1)
        self.z = slider("z_g (m)", 2)
        self.reset = w.Button(description="back to the initial pose")
        self.image = w.Image(format="png")
        self.readout = w.HTML()
        m = max(1, len(self.tracked))
        self.figure = Figure(figsize=(figsize_per_solution * m, figsize_per_solution))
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
        for s in (self.x, self.y, self.z):
            s.observe(self._on_change, names="value")
        self.reset.on_click(lambda _: self.back_to_start())
        controls = w.VBox([self.x, self.y, self.z, self.reset])
        super().__init__([w.HBox([controls, self.readout]), self.image])
        self._redraw()

    # ---------------------------------------------------------------- callbacks
    @property
    def pose(self) -> np.ndarray:
        """The sliders' pose coordinates."""
        q = self.q0.copy()
        q[:3] = (self.x.value, self.y.value, self.z.value)
        return q

    def _on_change(self, change: dict) -> None:
        if not self._quiet:
            self.update()

    def update(self) -> None:
        """Re-solve every solution at the sliders' pose, then redraw and rewrite the readout.

        Cheap by design: warm-started Newton (:func:`sagedu.newton`) from the last solution
        found, straight to the new pose; if that fails, the step is halved (at most
        ``max_halvings`` times, as the paper does with its increment) and the move is made in
        pieces. Then one certificate (:func:`sagedu.certify`) per solution. No search, no
        SymPy.
        """
        q = self.pose
        before = [(t.system, t.u, t.pose) for t in self.tracked]
        for t in self.tracked:
            self._track(t, q)
        # two solutions that reach the same root (one jumped to the other's branch): keep the
        # first, and the other's warm start where it was
        for j, t in enumerate(self.tracked):
            for o in self.tracked[:j]:
                if t.ok and o.ok and not t.certificate.distinct_from(o.certificate):
                    t.system, t.u, t.pose = before[j]
                    t.ok = False
                    t.message = (f"Newton reached the same root as solution {o.index} "
                                 "(it left its own branch)")
        self._redraw()

    def _track(self, t: TrackedSolution, q: np.ndarray) -> None:
        from .certify import certify

        base = t.system.with_values(x=q[0], y=q[1], z=q[2])
        q_from = t.pose

        def system_at(f):
            p = q_from + f * (q - q_from)
            return base if f == 1.0 else t.system.with_values(x=p[0], y=p[1], z=p[2])

        res, iterations, msg = _walk(system_at, t.u, self.max_halvings,
                                     max_iter=NEWTON_ITERATIONS)
        t.iterations = iterations
        if res is None or not res.converged:
            t.ok, t.certificate = False, None
            t.message = f"no solution found near the last one: Newton failed ({msg})"
            return
        cert = certify(base, res.u)
        t.certificate = cert
        if not cert.certified:
            t.ok = False
            t.message = f"Newton converged but the certificate refused: {cert.reason}"
            return
        t.system, t.u, t.pose = base, np.array(res.u, dtype=float), q.copy()
        t.ok, t.message = True, "certified"

    def back_to_start(self) -> None:
        """Restore the initial pose and solutions (the search's)."""
        for t, (system, u, cert) in zip(self.tracked, self._initial, strict=True):
            t.system, t.u, t.pose, t.certificate = system, u.copy(), self.q0.copy(), cert
            t.ok, t.message, t.iterations = True, "certified", 0
        self._quiet = True
        try:
            self.x.value, self.y.value, self.z.value = self.q0[:3]
        finally:
            self._quiet = False
        self._redraw()

    # ---------------------------------------------------------------- drawing
    def _redraw(self) -> None:
        from .plots import update_robot

        for t, a in zip(self.tracked, self.artists, strict=True):
            if t.ok:
                update_robot(a, self.robot, t.state)
                a.ax.set_title(f"IK solution {t.index}", fontsize=9, color="k")
            else:
                a.set_visible(False)
                a.ax.set_title(f"IK solution {t.index}: lost", fontsize=9, color="#b00020")
        buf = io.BytesIO()
        self.figure.savefig(buf, format="png", dpi=self.dpi)
        self.image.value = buf.getvalue()
        self.readout.value = self._readout()

    def _readout(self) -> str:
        q = self.pose
        head = (f"<b>pose</b> x_g = {q[0]:.4f} m, y_g = {q[1]:.4f} m, z_g = {q[2]:.4f} m "
                f"({len(self.tracked)} solutions of the search at the initial pose)")
        rows = []
        for t in self.tracked:
            if t.ok:
                c = t.certificate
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
                    f"<td>{min(st['Fx']):.4g}</td><td>{L0}{note}</td></tr>")
            else:
                rows.append(f"<tr><td>{t.index}</td><td colspan='6' style='color:#b00020'>"
                            f"<b>not drawn:</b> {html.escape(t.message)}</td></tr>")
        table = ("<table style='font-family:monospace;font-size:85%'><tr><th>sol.</th>"
                 "<th>status</th><th>h</th><th>radius</th><th>digits</th><th>min Fx (N)</th>"
                 "<th>L0 (m)</th></tr>" + "".join(rows) + "</table>")
        return f"<div>{head}<br>{table}</div>"


def kinematics_explorer(robot=None, pose=None, *, solutions=None, search: dict | None = None,
                        span=0.02, step: float = 0.0005, max_halvings: int = 6,
                        dpi: int = 72) -> KinematicsExplorer:
    """The IK solutions of a robot at a pose, followed while sliders move the platform.

    The search (:func:`sagedu.ik_solutions`, with the robot's ``max_length``) runs once, at
    ``pose``. Moving a slider re-solves each solution by Newton's method warm-started from its
    last position (paper section III.A.2: the branches are followed by small increments of
    the pose) and certifies it (:func:`sagedu.certify`); the readout gives, per solution,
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
        An :class:`ipywidgets.VBox`; display it (last expression of a cell).
    """
    from .errors import InvalidInputError
    from .pose import Pose
    from .robots import marionet_crane
    from .solutions import ik_solutions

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


# ------------------------------------------------------------ singularities (notebooks 03, 04)

__all__ += ["SymmetricExplorer", "symmetric_explorer", "MarionetFoldExplorer",
            "marionet_fold_explorer"]


def _walk(system_at, u, max_halvings: int, max_iter: int = 60):
    """Warm-started Newton from ``u``, a solution of ``system_at(0)``, to ``system_at(1)``.

    The whole move is tried first; after a failure the next piece is halved (at most
    ``max_halvings`` times, as the paper does with its increment), after a success doubled
    again, for at most ``NEWTON_RUNS`` Newton runs. Returns ``(result, iterations, message)``
    with ``result`` the converged :class:`NewtonResult` at ``system_at(1)``, or None.
    """
    from .newton import newton

    done, frac = 0.0, 1.0  # fraction of the move made, and of the next step
    iterations, msg = 0, ""
    min_frac = 0.5 ** max_halvings
    res = None
    for _ in range(NEWTON_RUNS):
        if done >= 1.0:
            return res, iterations, msg
        nxt = min(1.0, done + frac)
        try:
            res = newton(system_at(nxt), u, max_iter=max_iter)
        except SageduError as exc:
            res, msg = None, str(exc)
        if res is not None:
            iterations += res.iterations
            msg = res.message
        if res is not None and res.converged:
            done, u = nxt, res.u
            frac = min(1.0, 2 * frac)
        else:
            frac /= 2
            if frac < min_frac:
                return None, iterations, msg
    if done < 1.0:
        return None, iterations, f"{NEWTON_RUNS} Newton runs did not reach the end"
    return res, iterations, msg


def _png(figure, dpi: int) -> bytes:
    buf = io.BytesIO()
    figure.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return buf.getvalue()


def _table(rows) -> str:
    body = "".join(f"<tr><td style='padding-right:1em'>{html.escape(k)}</td>"
                   f"<td>{html.escape(v)}</td></tr>" for k, v in rows)
    return f"<table style='font-family:monospace;font-size:90%'>{body}</table>"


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
    """

    def __init__(self, robot, height: float, span_mm: float, step_mm: float, dpi: int):
        from matplotlib.figure import Figure

        from .kinematics import cable_angles
        from .reproduce import symmetric_solution
        from .systems import fk_system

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
        self.classification = None
        style = {"description_width": "12em"}
        layout = w.Layout(width="32em")

        def slider(desc):
            return w.FloatSlider(value=0.0, min=-span_mm, max=span_mm, step=step_mm,
                                 description=desc, continuous_update=False,
                                 readout_format=".1f", style=style, layout=layout)

        self.dL1 = slider("ΔL0 of cable 1 (mm)")
        self.dL2 = slider("ΔL0 of cable 2 (mm)")
        self.reset = w.Button(description="back to the symmetric pose")
        self.image = w.Image(format="png")
        self.readout = w.HTML()
        self.figure = Figure(figsize=(8.0, 3.0))
        self.axes = self.figure.subplots(1, 2, gridspec_kw={"width_ratios": [1, 2.4]})
        for s in (self.dL1, self.dL2):
            s.observe(lambda change: self.update(), names="value")
        self.reset.on_click(lambda _: self._reset())
        controls = w.VBox([self.dL1, self.dL2, self.reset, self.readout])
        super().__init__([controls, self.image])
        self.update()

    def _reset(self) -> None:
        self.dL1.value = 0.0
        self.dL2.value = 0.0

    def _solve(self, key):
        """Warm-started Newton on the FK system, from the nearest state already solved; the
        move is cut in halves (at most 6 times) where Newton fails on the whole of it."""
        if key in self._solved:
            return self._solved[key], 0
        near = min(self._solved, key=lambda k: (k[0] - key[0]) ** 2 + (k[1] - key[1]) ** 2)

        def system_at(f):
            return self._system_at(tuple(a + f * (b - a) for a, b in zip(near, key,
                                                                           strict=True)))

        res, its, msg = _walk(system_at, self._solved[near], 6)
        if res is None:
            raise SageduError(f"warm-started Newton on the FK did not converge: {msg}")
        self._solved[key] = res.u
        return res.u, its

    def _system_at(self, key):
        L0 = self.L0_symmetric.copy()
        L0[0] += key[0]
        L0[1] += key[1]
        return self.system.with_values(L0=L0)

    def update(self) -> None:
        """Solve the FK at the sliders' lengths, classify, redraw."""
        from .plots import plot_singular_values
        from .singularity import classify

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
        a1, a2 = self.axes
        a1.clear()
        a2.clear()
        plot_singular_values(a1, c.sv_J, tol=c.tol,
                             title=f"J (eq. 5): rank {c.rank_J} of 6")
        plot_singular_values(a2, c.sv_J_IK, tol=c.tol, color="C1",
                             title=f"J_IK (scaled): rank {c.rank_J_IK} of 18")
        a2.set_ylabel("")
        self.image.value = _png(self.figure, self.dpi)
        self.readout.value = self._readout()

    def _readout(self) -> str:
        st, c = self.state, self.classification
        dq = st["pose"] - self.q_symmetric
        if (self.dL1.value, self.dL2.value) == (0.0, 0.0):
            how = ("the symmetric solution (sagedu.reproduce.symmetric_solution): no Newton, "
                   "J_IK is singular here")
        elif self.iterations == 0:
            how = "warm-started Newton on the FK (solved before: kept)"
        else:
            how = f"warm-started Newton on the FK, {self.iterations} iteration(s)"
        return _table([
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


def symmetric_explorer(robot=None, height: float = 2.0, span_mm: float = 50.0,
                       step_mm: float = 1.0, dpi: int = 72) -> SymmetricExplorer:
    """The symmetric robot of paper section III.A.1 at, and near, its symmetric pose.

    At the symmetric pose (centre of mass on the axis at ``height``, ``R = I``) the state is
    :func:`sagedu.reproduce.symmetric_solution`: ``J`` has rank 3 and ``J_IK`` rank 15, so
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
    """
    from .robots import symmetric_six

    return SymmetricExplorer(symmetric_six() if robot is None else robot, height, span_mm,
                             step_mm, dpi)


class _Curve:
    """One IK solution curve of MARIONET-CRANE up to the fold: nodes for interpolation."""

    def __init__(self, branch, fold):
        j = branch.folds[0].index
        self.system = branch.system
        xf = float(fold.value)
        u_fold = branch.system.pack(L0=fold.state["L0"], Fx=fold.state["Fx"],
                                    Fz=fold.state["Fz"])
        self.x = np.append(branch.parameters[:j], xf)
        self.u = np.vstack([np.stack([p.u for p in branch.points[:j]]), u_fold[None, :]])
        self.det_sign = float(np.sign(branch.points[0].det))


class MarionetFoldExplorer(w.VBox):
    """MARIONET-CRANE's two IK branches and their fold (paper Fig. 3 and 4) with a slider on
    ``x_g``; see :func:`marionet_fold_explorer`.

    Attributes
    ----------
    x : ipywidgets.FloatSlider
        ``x_g``, m.
    to_fold : ipywidgets.Button
        Puts the slider at the fold.
    image, readout : ipywidgets.Image, ipywidgets.HTML
    status : str
        ``"two solutions"``, ``"fold"`` or ``"no solution"``.
    points : list of dict
        Per branch, at the slider's ``x_g``: ``L0_1``, ``value`` (of ``quantity``), ``det``
        (``det J_IK``), ``det_J``,
        ``min_Fx``, ``classification`` and ``how`` (Newton iterations, or ``"interpolated"``);
        empty beyond the fold.
    fold : sagedu.Fold
    fold_tolerance : float
        ``|x_g - fold| <=`` this counts as the fold (half a slider step).
    """

    def __init__(self, branches, fold, step: float, dpi: int, quantity: str = "L0_1"):
        from matplotlib.figure import Figure

        from .plots import plot_branches

        self.fold, self.dpi, self.quantity = fold, dpi, quantity
        self.branches = list(branches)
        self.curves = [_Curve(b, fold) for b in self.branches]
        self.robot = self.branches[0].system.robot
        self.x_fold = float(fold.value)
        x0 = float(min(c.x[0] for c in self.curves))
        x_max = round(self.x_fold + 0.5 * (self.x_fold - x0), 5)
        self.fold_tolerance = 0.5 * step
        self.status = ""
        self.points: list[dict] = []
        self.x = w.FloatSlider(value=x0, min=x0, max=x_max, step=step, description="x_g (m)",
                               continuous_update=False, readout_format=".5f",
                               layout=w.Layout(width="36em"))
        self.to_fold = w.Button(description="go to the fold")
        self.image = w.Image(format="png")
        self.readout = w.HTML()
        self.figure = Figure(figsize=(9.0, 3.4))
        a1, a2 = self.figure.subplots(1, 2)
        self.axes = (a1, a2)
        self.markers = []
        for ax, qty in ((a1, self.quantity), (a2, "det")):
            plot_branches(ax, self.branches, qty, upto_fold=True, fold=fold)
            ax.set_xlim(x0 - 0.02 * (x_max - x0), x_max)
            self.markers.append([ax.plot([], [], "o", ms=8, mfc="none", mew=2,
                                         color=f"C{k}")[0] for k in range(len(self.curves))])
        self.cursors = [ax.axvline(x0, color="C3", lw=1) for ax in self.axes]
        a1.set_title("L0_1 (paper Fig. 4, left)" if quantity == "L0_1" else quantity,
                     fontsize=9)
        a1.ticklabel_format(axis="y", useOffset=False)
        a2.set_title("det J_IK (paper Fig. 3, left)", fontsize=9)
        a1.legend(fontsize=7)
        self.x.observe(lambda change: self.update(), names="value")
        self.to_fold.on_click(lambda _: setattr(self.x, "value", self.x_fold))
        super().__init__([w.HBox([self.x, self.to_fold]), self.image, self.readout])
        self.update()

    def _point(self, curve: _Curve, x: float) -> dict:
        """The IK solution of one curve at ``x``: linear interpolation between the nodes
        around ``x`` as the start, then float64 Newton; the interpolated state is kept (and
        said so) if Newton fails or lands on the other curve (sign of ``det J_IK``)."""
        from .continuation import point_diagnostics
        from .newton import newton
        from .plots import _state_value

        j = int(np.clip(np.searchsorted(curve.x, x, side="right") - 1, 0, len(curve.x) - 2))
        t = (x - curve.x[j]) / (curve.x[j + 1] - curve.x[j])
        start = (1 - t) * curve.u[j] + t * curve.u[j + 1]
        sys_x = curve.system.with_values(x=x)
        r = newton(sys_x, start, max_iter=20)
        u, how = start, "interpolated (Newton did not converge)"
        if r.converged:
            det = point_diagnostics(sys_x, r.u)[0]
            if np.sign(det) == curve.det_sign:
                u, how = r.u, f"Newton, {r.iterations} iteration(s)"
            else:
                how = "interpolated (Newton went to the other branch)"
        det, det_J, mfx = point_diagnostics(sys_x, u)
        st = sys_x.state(u)
        from .singularity import classify

        c = classify(self.robot, st["pose"], st["L0"], st["Fx"], st["Fz"], st["alpha"],
                     confirm=False)
        return {"L0_1": float(st["L0"][0]), "value": _state_value(st, self.quantity),
                "det": det, "det_J": det_J, "min_Fx": mfx,
                "classification": c, "how": how}

    def update(self) -> None:
        """Place the markers at the slider's x_g and say what is there."""
        from .plots import fold_value

        x = float(self.x.value)
        f = self.fold
        if x > self.x_fold + self.fold_tolerance:
            self.status, self.points = "no solution", []
        elif abs(x - self.x_fold) <= self.fold_tolerance:
            c = f.classification
            p = {"L0_1": float(f.state["L0"][0]), "value": fold_value(f, self.quantity),
                 "det": 0.0,
                 "det_J": float(c.det_J) if c else float("nan"),
                 "min_Fx": float(np.min(f.state["Fx"])), "classification": c,
                 "how": f"the located fold (sagedu.locate_fold, {f.digits} certified digits)"}
            self.status, self.points = "fold", [p for _ in self.curves]
        else:
            self.status = "two solutions"
            self.points = [self._point(cv, x) for cv in self.curves]
        for k, _ in enumerate(self.curves):
            for ax_markers, qty in zip(self.markers, ("value", "det"), strict=True):
                data = ([x], [self.points[k][qty]]) if self.points else ([], [])
                ax_markers[k].set_data(*data)
        for cur in self.cursors:
            cur.set_xdata([x, x])
        self.image.value = _png(self.figure, self.dpi)
        self.readout.value = self._readout(x)

    def _readout(self, x: float) -> str:
        f = self.fold
        if self.status == "no solution":
            return (f"<p><b>x_g = {x:.6f} m: no IK solution.</b> Beyond the fold at x_g = "
                    f"{f.value_string[:12]}... m both branches have ended: the two IK "
                    "solutions met there and neither continues to a larger x_g (paper "
                    "Fig. 4, right: with L0 &le; 25 m the IK has no solution beyond this "
                    "singular curve, a border of the workspace).</p>")
        if self.status == "fold":
            head = (f"<p><b>x_g = {x:.6f} m: the fold</b>, x_g = {html.escape(f.value_string)} "
                    f"m (&plusmn; {f.radius:.0e}): the two IK solutions coincide.</p>")
        else:
            head = (f"<p><b>x_g = {x:.6f} m: two IK solutions</b> (fold at x_g = "
                    f"{f.value_string[:12]}... m, {self.x_fold - x:.2e} m further).</p>")
        rows = []
        for k, p in enumerate(self.points):
            c = p["classification"]
            rows.append(("both branches" if self.status == "fold" else f"branch {k + 1}",
                         f"L0_1 = {p['L0_1']:.6f} m, det J_IK = {p['det']:.4g}, "
                         f"det J = {p['det_J']:.5g}, min Fx = {p['min_Fx']:.5g} N; "
                         f"{c.type} (rank J {c.rank_J}, rank J_IK {c.rank_J_IK}); "
                         f"{p['how']}"))
            if self.status == "fold":
                break
        return head + _table(rows)


def marionet_fold_explorer(branches=None, fold=None, step: float = 1e-5, dpi: int = 72,
                           quantity: str = "L0_1") -> MarionetFoldExplorer:
    """MARIONET-CRANE's fold (paper section III.A.2) with a slider on ``x_g``.

    The two IK branches from the paper's pose and their fold are computed once, by
    :func:`sagedu.reproduce.marionet_branches` (pseudo-arclength through the fold) and
    :func:`sagedu.reproduce.first_fold`, or given. The slider's callback only interpolates
    between the branch points around ``x_g`` and corrects by float64 Newton (no search, no
    SymPy, no mpmath): markers on the plots of ``L0^1`` and ``det J_IK`` (paper Fig. 4 and 3,
    left), and, per branch, the singularity type at float64 precision (the float64 half of
    :func:`sagedu.classify`: ``"regular"`` away from the fold). Within half a step of the fold
    the readout is the located fold and its classification (``"full IK"``); beyond it, there
    is no IK solution.

    Parameters
    ----------
    branches : list of sagedu.Branch, optional
        The branches of :func:`~sagedu.reproduce.marionet_branches`.
    fold : sagedu.Fold, optional
        Default :func:`~sagedu.reproduce.first_fold` of the first branch.
    step : float
        Slider step, m.
    dpi : int
        Resolution of the rendered figure.
    quantity : str
        What the left plot shows against ``x_g`` (:func:`sagedu.plots.branch_values`):
        ``"L0_1"`` as in the paper's Fig. 4; with the preset data the two branches' ``L0_1``
        differ by only about 2e-5 m, ``"L0_3"`` and ``"L0_6"`` by metres.
    """
    from .reproduce import first_fold, marionet_branches

    if branches is None:
        _, branches = marionet_branches()
    if fold is None:
        fold = first_fold(branches[0])
    return MarionetFoldExplorer(branches, fold, step, dpi, quantity)
