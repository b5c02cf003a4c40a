"""Notebook 07 (cross-sections of the workspace): :func:`workspace_explorer`.

The curves bounding a cross-section (paper Fig. 4 right) with sliders on the plane's height
``z_g`` and on the cable length limit: each move traces the cross-section again
(:func:`sagedu.analyses.cross_section`, with a coarser chord tolerance than the figure's and
no certificates, so that a move takes seconds); sections already seen are kept.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import ipywidgets as w

from sagedu.analyses._cross_sections import cross_section
from sagedu.errors import InvalidInputError
from sagedu.model.robots import marionet_crane
from sagedu.paper._paper import MARIONET_POSE, MARIONET_SECTION_BOX
from sagedu.presentation.plots import plot_cross_section
from sagedu.presentation.widgets._common import BUSY, PIXEL_RATIO, figure_image, html_table, png

if TYPE_CHECKING:
    from sagedu.analyses import CrossSection
    from sagedu.model import Robot

__all__ = ["WorkspaceExplorer", "workspace_explorer"]


class WorkspaceExplorer(w.VBox):
    """A cross-section that redraws when ``z_g`` or the length limit moves; see
    :func:`workspace_explorer`.

    Attributes
    ----------
    z, max_length : ipywidgets.FloatSlider
    image, readout : ipywidgets.Image, ipywidgets.HTML
    section : sagedu.analyses.CrossSection
        The one drawn.
    sections : dict
        ``(z, max_length) -> CrossSection`` traced so far.
    frames : dict
        ``(z, max_length) -> (PNG bytes, readout HTML)`` drawn so far (shown again as they
        are when the sliders come back).
    """

    def __init__(self, robot: Robot, box: Sequence[float], reference: Sequence[float], z: float,
                 max_length: float, dpi: int, chord_tol: float,
                 section: CrossSection | None = None) -> None:
        from matplotlib.figure import Figure

        self.robot, self.box, self.reference = robot, tuple(box), tuple(reference)
        self.dpi, self.chord_tol = dpi, chord_tol
        self.sections: dict[tuple[float, float], CrossSection] = {}
        self.frames: dict[tuple[float, float], tuple[bytes, str]] = {}
        if section is not None:
            if section.max_length is None:
                # (a float() of None here was a TypeError): the slider's sections all have one
                raise InvalidInputError("the section given has no length limit: the explorer "
                                        "shows sections traced with max_length")
            self.sections[(round(float(section.plane.value), 6),
                           round(float(section.max_length), 6))] = section
        self.z = w.FloatSlider(value=z, min=z - 0.1, max=z + 0.1, step=0.02,
                               description="z_g (m)", continuous_update=False,
                               readout_format=".2f")
        self.max_length = w.FloatSlider(value=max_length, min=max_length - 1.0,
                                        max=max_length + 1.0, step=0.25,
                                        description="L0 max (m)", continuous_update=False)
        self.figure = Figure(figsize=(5.5, 5.5))
        # (right: room for half of the last x tick label)
        self.figure.subplots_adjust(left=0.15, right=0.94, bottom=0.1, top=0.93)
        self.ax = self.figure.subplots()
        self.image = figure_image(self.figure, dpi)
        self.readout = w.HTML()
        for s in (self.z, self.max_length):
            s.observe(lambda change: self.update(), names="value")
        super().__init__([w.HBox([self.z, self.max_length]), self.image, self.readout])
        self.update()

    def update(self) -> None:
        """Trace (or recall) the section at the sliders' values and draw it."""
        key = (round(float(self.z.value), 6), round(float(self.max_length.value), 6))
        if key in self.frames:
            # a section seen before: its frame as it was drawn (no redraw)
            self.section = self.sections[key]
            self.image.value, self.readout.value = self.frames[key]
            return
        if key not in self.sections:
            # tracing takes seconds: say so at once (the page marks it busy meanwhile)
            self.readout.value = (
                f"<p class='{BUSY}'>tracing the cross-section at z_g = {key[0]:.2f} m, "
                f"L0 &lt;= {key[1]:g} m (a few seconds) ...</p>")
            self.sections[key] = cross_section(
                self.robot, f"z={key[0]}", self.box, key[1], reference=self.reference,
                scan=0, h_max=0.5, chord_tol=self.chord_tol, certify_count=0,
                classify_count=0)
        self.section = sec = self.sections[key]
        self.ax.clear()
        plot_cross_section(self.ax, sec, pose=self.reference)
        self.ax.set_title(f"z_g = {key[0]:.2f} m, L0 <= {key[1]:g} m", fontsize=9)
        self.image.value = png(self.figure, self.dpi, PIXEL_RATIO)
        rows = []
        for p in sec.pieces:
            if not p["active"]:
                continue
            c = sec.curves[p["curve"]]
            name = "sing" if c.kind == "sing" else f"L0_{c.cable} = {key[1]:g} m"
            rows.append((f"{name}, branch {p['branch']}",
                         f"{p['stop'] - p['start'] + 1} points"))
        members = sec.reference["counts"]
        head = (f"<p>At the reference point {self.reference}: {members['+']} IK solution(s) "
                f"of branch +, {members['-']} of branch - within the limit; the curves "
                "below bound their regions.</p>")
        self.readout.value = head + html_table(rows)
        self.frames[key] = (self.image.value, self.readout.value)


def workspace_explorer(robot: Robot | None = None, box: Sequence[float] = MARIONET_SECTION_BOX,
                       reference: Sequence[float] = MARIONET_POSE[:2], z: float = 2.0,
                       max_length: float = 25.0, dpi: int = 72, chord_tol: float = 1e-4,
                       section: CrossSection | None = None) -> WorkspaceExplorer:
    """A cross-section of the workspace (paper Fig. 4 right) with sliders on ``z_g`` and on
    the length limit.

    Parameters
    ----------
    robot : Robot, optional
        Default MARIONET-CRANE.
    box : (xmin, xmax, ymin, ymax)
        Default :data:`sagedu.paper.MARIONET_SECTION_BOX`.
    reference : (x, y)
        The anchor point (default the pose of section III.A.2).
    z, max_length : float
        The sliders' starting values (the paper's 2 m and 25 m).
    dpi : int
    chord_tol : float
        Chord tolerance of the tracing (m; the figure's is 5e-7).
    section : CrossSection, optional
        A section already traced at the starting values (shown without tracing again).

    Returns
    -------
    WorkspaceExplorer

    Raises
    ------
    InvalidInputError
        ``section`` was traced without a length limit (``max_length`` None).

    Examples
    --------
    Each new position of a slider traces a section (seconds):

    >>> e = workspace_explorer(dpi=20)  # doctest: +SKIP
    >>> e.max_length.value = 24.5  # doctest: +SKIP
    >>> len(e.sections)  # doctest: +SKIP
    2
    """
    return WorkspaceExplorer(robot or marionet_crane(), box, reference, z, max_length, dpi,
                             chord_tol, section)
