"""Notebook 01 (one sagging cable): :func:`cable_explorer`.

One sagging cable next to the straight ideal and elastic cables of the same endpoint
(:mod:`sagedu.model`, drawn by :mod:`sagedu.plots`), driven either by the forces
``(Fx, Fz)`` at B or by the endpoint ``(x, z)``.
"""

from __future__ import annotations

import html

import ipywidgets as w

from sagedu._docstrings import shared_docs
from sagedu.errors import SageduError
from sagedu.model._cable import G, cable_forces
from sagedu.model._cable_models import CableModels
from sagedu.model.robots import CABLE_EA, CABLE_MU
from sagedu.presentation.plots import plot_cable, update_cable
from sagedu.presentation.widgets._common import BlitPNG, figure_image

__all__ = ["CableExplorer", "cable_explorer", "FORCES", "ENDPOINT"]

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

    Examples
    --------
    In endpoint mode the forces follow from :func:`sagedu.cable_forces`, and the drawn cable
    ends where the sliders put it:

    >>> e = cable_explorer(dpi=20)
    >>> e.mode.value = ENDPOINT
    >>> e.x.value = 8.0
    >>> e.error, round(e.models.x, 9), e.Fx.disabled
    (None, 8.0, True)
    """

    def __init__(self, L0: float, Fx: float, Fz: float, EA: float, mu: float, g: float,
                 dpi: int = 80):
        from matplotlib.figure import Figure

        self.EA, self.mu, self.g, self.dpi = float(EA), float(mu), float(g), dpi
        self.models: CableModels | None = None
        self.error: str | None = None
        self._quiet = False  # set while the sliders are moved by the code, not by the user
        style = {"description_width": "11em"}
        layout = w.Layout(width="34em")

        def slider(desc, value, lo, hi, step):
            """One of the explorer's sliders."""
            return w.FloatSlider(value=value, min=lo, max=hi, step=step, description=desc,
                                 continuous_update=False, readout_format=".4g", style=style,
                                 layout=layout)

        self.mode = w.ToggleButtons(options=[("drive by forces (Fx, Fz)", FORCES),
                                             ("drive by endpoint (x, z)", ENDPOINT)],
                                    value=FORCES, style={"button_width": "15em"})
        self.L0 = slider("rest length L0 (m)", L0, 0.5, 30.0, 0.05)
        self.Fx = slider("Fx (N)", Fx, 0.0, 200.0, 0.1)
        self.Fz = slider("Fz (N)", Fz, -200.0, 50.0, 0.1)
        self.x = slider("x of B (m)", 0.0, 0.0, 30.0, 0.01)
        self.z = slider("z of B (m)", 0.0, -30.0, 10.0, 0.01)
        self.readout = w.HTML()

        self.figure = Figure(figsize=(6.0, 4.5))
        # fixed margins: room for the title, the axis labels and any tick label
        self.figure.subplots_adjust(left=0.12, right=0.98, bottom=0.11, top=0.93)
        ax = self.figure.add_subplot()
        # the numbers (rest lengths, tensions) are in the readout, not in the figure: a text
        # that changes at every move would be redrawn glyph by glyph at every frame
        self.artists = plot_cable(ax, Fx, Fz, L0, EA, mu, g, show_text=False)
        ax.set_title("the cable in its vertical plane (equal scales)", fontsize=9)
        self.image = figure_image(self.figure, dpi)
        a = self.artists
        # the view is kept while the cable fits in it (see _keep_view): then only the cable
        # and its arrows are drawn at a move (the legend stays in the background, in the
        # upper corner that a cable hanging below its chord leaves empty)
        self._frame = BlitPNG(self.figure, dpi, [a.sagging, a.chord, a.points, a.pulls,
                                                 a.straight_pull])
        # the first view already has the margin a move would give it: the first small move
        # keeps it (instead of zooming out)
        self._widen()

        for s in (self.L0, self.Fx, self.Fz, self.x, self.z):
            s.observe(self._on_change, names="value")
        self.mode.observe(self._on_change, names="value")
        controls = w.VBox([self.mode, self.L0, self.Fx, self.Fz, self.x, self.z, self.readout])
        super().__init__([w.HBox([self.image, controls],
                                 layout=w.Layout(flex_flow="row wrap", align_items="flex-start"))])
        self.update()

    # ---------------------------------------------------------------- callbacks
    def _on_change(self, change: dict) -> None:
        """A slider moved: update, unless the code itself moved it."""
        if not self._quiet:
            self.update()

    def update(self) -> None:
        """Recompute from the driving sliders, then redraw the figure and the readout.

        The sliders' callbacks call it; a failure keeps the last figure and puts the message
        in :attr:`error` and the readout.

        Examples
        --------
        >>> e = cable_explorer(dpi=20)
        >>> e.Fx.value = 20.0  # calls update
        >>> e.models.Fx, bool(e.x.value == e.models.x)
        (20.0, True)
        """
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
            ax = self.artists.ax
            view = (*ax.get_xlim(), *ax.get_ylim())
            m = update_cable(self.artists, Fx, Fz, L0, self.EA, self.mu, self.g)
            self._keep_view(view)
        except SageduError as exc:
            self._fail(exc, by_forces)
            return
        self.models, self.error = m, None
        # the figure first: it is what a student watches, and the browser then updates the
        # sliders that follow while the kernel writes the readout
        self._render()
        if by_forces:
            self._follow(self.x, m.x)
            self._follow(self.z, m.z)
        else:
            self._follow(self.Fx, m.Fx)
            self._follow(self.Fz, m.Fz)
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

    def _keep_view(self, view: tuple[float, float, float, float]) -> None:
        """Back to the previous view if the new fit lies inside it and fills at least 60 %
        of its width and of its height; otherwise a new view around the new fit, and a new
        background for the frames."""
        ax = self.artists.ax
        x0, x1, z0, z1 = view
        n0, n1 = ax.get_xlim()
        m0, m1 = ax.get_ylim()
        inside = x0 <= n0 and n1 <= x1 and z0 <= m0 and m1 <= z1
        if inside and n1 - n0 >= 0.6 * (x1 - x0) and m1 - m0 >= 0.6 * (z1 - z0):
            ax.set_xlim(x0, x1)
            ax.set_ylim(z0, z1)
        else:
            self._widen()

    def _widen(self) -> None:
        """A new view around the cable as drawn, 10 % wider on each side, so that the next
        small moves fit in it; a new background for the frames."""
        ax = self.artists.ax
        n0, n1 = ax.get_xlim()
        m0, m1 = ax.get_ylim()
        dx, dz = 0.1 * (n1 - n0), 0.1 * (m1 - m0)
        ax.set_xlim(n0 - dx, n1 + dx)
        ax.set_ylim(m0 - dz, m1 + dz)
        self._frame.invalidate()

    def _render(self) -> None:
        """The figure into the image widget."""
        self.image.value = self._frame()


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


@shared_docs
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
        {widget_display}

    See Also
    --------
    sagedu.plots.plot_cable : The figure.
    sagedu.model.cable_models : The three cables drawn and read out.

    Examples
    --------
    >>> e = cable_explorer(L0=10.0, Fx=10.0, Fz=-2.0, dpi=20)
    >>> e.error, e.image.value[:4] == b"\\x89PNG", e.models.L0
    (None, True, 10.0)
    """
    return CableExplorer(L0, Fx, Fz, EA, mu, g, dpi=dpi)


