"""Notebook 04 (MARIONET-CRANE's IK fold): :func:`marionet_fold_explorer`.

The two IK branches of paper section III.A.2 and the fold where they meet (Fig. 3 and 4),
with a slider on ``x_g``.
"""

from __future__ import annotations

import html
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

import ipywidgets as w
import numpy as np

from sagedu._docstrings import shared_docs
from sagedu.analyses._classify import classify
from sagedu.analyses._folds import fold_value
from sagedu.continuation._continuation import point_diagnostics
from sagedu.paper._paper import first_fold, marionet_branches
from sagedu.presentation.plots import plot_branches
from sagedu.presentation.widgets._common import BlitPNG, figure_image, html_table
from sagedu.solvers._newton import newton
from sagedu.systems._parameters import state_value

if TYPE_CHECKING:
    from sagedu.analyses import Fold
    from sagedu.continuation import Branch

__all__ = ["MarionetFoldExplorer", "marionet_fold_explorer"]


class _Curve:
    """One IK solution curve of MARIONET-CRANE up to the fold: nodes for interpolation."""

    def __init__(self, branch: Branch, fold: Fold) -> None:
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

    Examples
    --------
    See :func:`marionet_fold_explorer`.
    """

    def __init__(self, branches: Iterable[Branch], fold: Fold, step: float, dpi: int,
                 quantity: str = "L0_3") -> None:
        from matplotlib.figure import Figure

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
        self.to_fold = w.Button(description="go to the fold", layout=w.Layout(width="auto"))
        self.readout = w.HTML()
        self.figure = Figure(figsize=(10.0, 3.6))
        self.figure.subplots_adjust(left=0.08, right=0.98, bottom=0.15, top=0.91, wspace=0.28)
        a1, a2 = self.figure.subplots(1, 2)
        self.image = figure_image(self.figure, dpi)
        self.axes = (a1, a2)
        self.markers = []
        for ax, qty in ((a1, self.quantity), (a2, "det")):
            plot_branches(ax, self.branches, qty, upto_fold=True, fold=fold)
            ax.set_xlim(x0 - 0.02 * (x_max - x0), x_max)
            self.markers.append([ax.plot([], [], "o", ms=8, mfc="none", mew=2,
                                         color=f"C{k}")[0] for k in range(len(self.curves))])
        self.cursors = [ax.axvline(x0, color="C3", lw=1) for ax in self.axes]
        a1.set_title("L0_1 (paper Fig. 4, left)" if quantity == "L0_1" else
                     f"{quantity}: the two branches meet at the fold", fontsize=9)
        a1.ticklabel_format(axis="y", useOffset=False)
        a2.set_title("det J_IK (paper Fig. 3, left)", fontsize=9)
        a1.legend(fontsize=7)
        # only the markers and the cursors move: the curves are drawn once
        self._frame = BlitPNG(self.figure, dpi,
                              [m for ms in self.markers for m in ms] + self.cursors)
        self.x.observe(lambda change: self.update(), names="value")
        self.to_fold.on_click(lambda _: setattr(self.x, "value", self.x_fold))
        super().__init__([w.HBox([self.x, self.to_fold]), self.image, self.readout])
        self.update()

    def _point(self, curve: _Curve, x: float) -> dict:
        """The IK solution of one curve at ``x``: linear interpolation between the nodes
        around ``x`` as the start, then float64 Newton; the interpolated state is kept (and
        said so) if Newton fails or lands on the other curve (sign of ``det J_IK``)."""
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
        c = classify(self.robot, st["pose"], st["L0"], st["Fx"], st["Fz"], st["alpha"],
                     confirm=False)
        return {"L0_1": float(st["L0"][0]), "value": state_value(st, self.quantity),
                "det": det, "det_J": det_J, "min_Fx": mfx,
                "classification": c, "how": how}

    def update(self) -> None:
        """Place the markers at the slider's x_g and say what is there.

        Examples
        --------
        See :func:`marionet_fold_explorer` (moving the slider calls it).
        """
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
        self.image.value = self._frame()
        self.readout.value = self._readout(x)

    def _readout(self, x: float) -> str:
        """The readout's HTML at x_g = x."""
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
        return head + html_table(rows)


@shared_docs
def marionet_fold_explorer(branches: Sequence[Branch] | None = None, fold: Fold | None = None,
                           step: float = 2.5e-5, dpi: int = 72,
                           quantity: str = "L0_3") -> MarionetFoldExplorer:
    """MARIONET-CRANE's fold (paper section III.A.2) with a slider on ``x_g``.

    The two IK branches from the paper's pose and their fold are computed once, by
    :func:`sagedu.paper.marionet_branches` (pseudo-arclength through the fold) and
    :func:`sagedu.paper.first_fold`, or given. The slider's callback only interpolates
    between the branch points around ``x_g`` and corrects by float64 Newton (no search, no
    SymPy, no mpmath): markers on the plots of ``L0^1`` and ``det J_IK`` (paper Fig. 4 and 3,
    left), and, per branch, the singularity type at float64 precision (the float64 half of
    :func:`sagedu.classify`: ``"regular"`` away from the fold). Within half a step of the fold
    the readout is the located fold and its classification (``"full IK"``); beyond it, there
    is no IK solution.

    Parameters
    ----------
    branches : list of sagedu.Branch, optional
        The branches of :func:`~sagedu.paper.marionet_branches`.
    fold : sagedu.Fold, optional
        Default :func:`~sagedu.paper.first_fold` of the first branch.
    step : float
        Slider step, m: one arrow key moves the markers by about two pixels.
    dpi : int
        Resolution of the rendered figure.
    quantity : str
        What the left plot shows against ``x_g`` (:func:`sagedu.continuation.branch_values`):
        ``"L0_1"`` as in the paper's Fig. 4; with the preset data the two branches' ``L0_1``
        differ by only about 2e-5 m (their markers overlap), ``"L0_3"`` (the default) and
        ``"L0_6"`` by metres, so that the two markers are seen to meet at the fold.

    Returns
    -------
    MarionetFoldExplorer
        {widget_display}

    Raises
    ------
    InvalidInputError
        A branch did not fold (from :func:`~sagedu.paper.first_fold`).

    Examples
    --------
    The branches and the fold take some ten seconds to compute:

    >>> e = marionet_fold_explorer(dpi=20)  # doctest: +SKIP
    >>> e.x.value = e.x_fold - 1e-3  # doctest: +SKIP
    >>> e.status, [p["classification"].type for p in e.points]  # doctest: +SKIP
    ('two solutions', ['regular', 'regular'])
    >>> e.x.value = e.x_fold + 1e-3  # doctest: +SKIP
    >>> e.status, e.points  # doctest: +SKIP
    ('no solution', [])
    """
    if branches is None:
        _, branches = marionet_branches()
    if fold is None:
        fold = first_fold(branches[0])
    return MarionetFoldExplorer(branches, fold, step, dpi, quantity)
