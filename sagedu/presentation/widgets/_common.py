"""What the notebook apps share: rendering a figure, an HTML table, a warm-started move.

Figures are rendered by Agg at :data:`PIXEL_RATIO` device pixels per CSS pixel and shown in
an :class:`ipywidgets.Image` whose CSS size is fixed to the figure's (:func:`figure_image`):
crisp on a high-density screen, never stretched by the flexbox layout, so that an equal
aspect ratio stays equal. Each app fixes its figure's margins once (no ``bbox_inches="tight"``,
which costs a second layout pass at every move).
"""

from __future__ import annotations

import html
import struct
import zlib
from typing import TYPE_CHECKING, Any

import ipywidgets as w

from sagedu.continuation._continuation import walk
from sagedu.errors import SageduError
from sagedu.solvers._newton import newton

if TYPE_CHECKING:  # only for annotations: matplotlib and numpy are imported on first use
    from collections.abc import Callable, Iterable

    import numpy as np
    from matplotlib.artist import Artist
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike

    from sagedu.solvers import NewtonResult
    from sagedu.systems import SquareSystem

__all__ = ["png", "png_pixels", "figure_image", "BlitPNG", "html_table", "newton_walk",
           "NEWTON_RUNS", "PIXEL_RATIO", "BUSY"]

#: Device pixels per CSS pixel of the rendered figures: sharp on the usual 2x laptop screens;
#: a 1x screen downsamples them (still sharp).
PIXEL_RATIO = 2

#: CSS class of a readout shown while an app computes for seconds (notebook 07 traces a
#: cross-section): the page has an element of this class until the result replaces it
#: (``benchmarks/bench_browser.py`` waits for it to go)
BUSY = "sagedu-busy"

#: Newton runs allowed per solution and move (keeps a slider callback well under a second).
NEWTON_RUNS = 40


def png(figure: Figure, dpi: float, pixel_ratio: float = 1.0) -> bytes:
    """The figure as PNG bytes, ``dpi * pixel_ratio`` pixels per inch, margins as they are.

    Drawn by Agg into its buffer and encoded by :func:`png_pixels`.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
    dpi : float
        CSS pixels per inch (what :func:`figure_image` sizes the image for).
    pixel_ratio : float
        Device pixels per CSS pixel.

    Returns
    -------
    bytes
        The PNG file's content.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> png(Figure(figsize=(1, 1)), 10)[:4]
    b'\\x89PNG'
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if figure.dpi != dpi * pixel_ratio:
        figure.set_dpi(dpi * pixel_ratio)
    canvas = figure.canvas if isinstance(figure.canvas, FigureCanvasAgg) else \
        FigureCanvasAgg(figure)
    canvas.draw()
    return _encode(canvas)


def _encode(canvas: FigureCanvasAgg) -> bytes:
    """The canvas's pixels as PNG bytes (:func:`png_pixels`), RGBA as Agg holds them."""
    import numpy as np

    return png_pixels(np.asarray(canvas.buffer_rgba()))


def _chunk(tag: bytes, data: bytes) -> bytes:
    """One PNG chunk: length, tag, data, CRC of tag and data (PNG spec, section 5.3)."""
    return (struct.pack(">I", len(data)) + tag + data
            + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF))


def png_pixels(pixels: ArrayLike) -> bytes:
    """An 8-bit RGB or RGBA image as PNG bytes: every row filtered by "Up" (its difference
    from the row above), compressed by zlib at level 1.

    A figure of lines and text is mostly rows equal to the row above, which "Up" turns into
    zeros: a file as small as Pillow's adaptive filtering gives, in a third of the time (the
    filter is one numpy subtraction instead of five trial filters per row). An opaque RGBA
    image is encoded as it is: its alpha bytes filter to zeros, which cost less to compress
    than a copy without them costs to make. This is most of the cost of a frame of the apps.

    Parameters
    ----------
    pixels : ndarray (height, width, 3 or 4) of uint8
        RGB or RGBA.

    Returns
    -------
    bytes
        A PNG file: signature, ``IHDR``, one ``IDAT``, ``IEND``.

    Examples
    --------
    >>> import io
    >>> import numpy as np
    >>> from PIL import Image
    >>> rgba = np.random.default_rng(0).integers(0, 256, (5, 7, 4), dtype=np.uint8)
    >>> back = Image.open(io.BytesIO(png_pixels(rgba)))
    >>> back.mode, bool((np.asarray(back) == rgba).all())
    ('RGBA', True)
    >>> back = Image.open(io.BytesIO(png_pixels(rgba[:, :, :3])))
    >>> back.mode, bool((np.asarray(back) == rgba[:, :, :3]).all())
    ('RGB', True)
    """
    import numpy as np

    rows = np.ascontiguousarray(pixels, dtype=np.uint8)
    height, width, channels = rows.shape
    rows = rows.reshape(height, channels * width)
    raw = np.empty((height, channels * width + 1), np.uint8)
    raw[:, 0] = 2  # filter type Up (PNG spec, section 9.2); the first row has a zero row above
    raw[0, 1:] = rows[0]
    np.subtract(rows[1:], rows[:-1], out=raw[1:, 1:])  # modulo 256, as the filter is defined
    color_type = {3: 2, 4: 6}[channels]  # truecolour, truecolour with alpha
    header = struct.pack(">IIBBBBB", width, height, 8, color_type, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header)
            + _chunk(b"IDAT", zlib.compress(raw.tobytes(), 1)) + _chunk(b"IEND", b""))


class BlitPNG:
    """PNG frames of a figure in which only ``artists`` change (markers, cursors).

    Everything else (axes, curves, labels: most of the cost of a frame) is drawn once and
    kept as a pixel background; a frame restores it and draws the changing artists on it
    (matplotlib's blitting, here for images rather than for a screen). Valid while the rest
    of the figure stays as it is: the axes limits included.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
    dpi : float
        CSS pixels per inch.
    artists : iterable of matplotlib.artist.Artist
        The artists that change between frames (made animated: a full draw skips them), each
        in an axes of ``figure``.
    pixel_ratio : float
    """

    def __init__(self, figure: Figure, dpi: float, artists: Iterable[Artist],
                 pixel_ratio: float = PIXEL_RATIO) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        figure.set_dpi(dpi * pixel_ratio)
        self.figure, self.artists = figure, list(artists)
        self.canvas = FigureCanvasAgg(figure)
        for a in self.artists:
            a.set_animated(True)
        self._background = None

    def invalidate(self) -> None:
        """Redraw the background at the next frame (after a change of the static part)."""
        self._background = None

    def __call__(self) -> bytes:
        """The current frame, as PNG bytes."""
        if self._background is None:
            self.canvas.draw()
            self._background = self.canvas.copy_from_bbox(self.figure.bbox)
        else:
            self.canvas.restore_region(self._background)
        for a in self.artists:
            if not a.get_visible():  # a hidden 3-D line would still cost its projection
                continue
            if hasattr(a, "do_3d_projection"):
                # a 3-D collection: projected by the 3-D axes' draw, which a frame skips
                a.do_3d_projection()
            ax = a.axes
            assert ax is not None, "BlitPNG draws artists that are in axes"
            ax.draw_artist(a)
        return _encode(self.canvas)


def figure_image(figure: Figure, dpi: float) -> w.Image:
    """An empty :class:`ipywidgets.Image` of the figure's size at ``dpi`` CSS pixels per
    inch, which the layout cannot stretch or shrink (render into it with :func:`png` and
    :data:`PIXEL_RATIO`)."""
    width, height = (round(v * dpi) for v in figure.get_size_inches())
    return w.Image(format="png", layout=w.Layout(width=f"{width}px", height=f"{height}px",
                                                 min_width=f"{width}px", flex="0 0 auto",
                                                 object_fit="contain"))


def html_table(rows: Iterable[tuple[str, str]]) -> str:
    """A two-column HTML table of ``(label, value)`` text pairs, escaped.

    Parameters
    ----------
    rows : iterable of (str, str)
        Labels and values (plain text: ``<``, ``&`` ... are escaped).

    Returns
    -------
    str
        The HTML.

    Examples
    --------
    >>> html_table([("rank J", "6 of 6")])[:6]
    '<table'
    >>> "&lt;b&gt;" in html_table([("x", "<b>")])
    True
    """
    body = "".join(f"<tr><td style='padding-right:1em'>{html.escape(k)}</td>"
                   f"<td>{html.escape(v)}</td></tr>" for k, v in rows)
    return f"<table style='font-family:monospace;font-size:90%'>{body}</table>"


def newton_walk(system_at: Callable[[float], SquareSystem], u: ArrayLike, max_halvings: int,
                max_iter: int = 60) -> tuple[NewtonResult | None, int, str]:
    """Warm-started Newton from ``u``, a solution of ``system_at(0)``, to ``system_at(1)``.

    The whole move is tried first; after a failure the next piece is halved (at most
    ``max_halvings`` times, as the paper does with its increment), after a success doubled
    again, for at most :data:`NEWTON_RUNS` Newton runs: :func:`sagedu.continuation.walk` with
    Newton as the step.

    Parameters
    ----------
    system_at : callable
        ``system_at(f)`` is the system a fraction ``f`` in [0, 1] of the way.
    u : ndarray
        A solution of ``system_at(0)``.
    max_halvings : int
    max_iter : int
        Newton iterations per run.

    Returns
    -------
    result : NewtonResult or None
        The converged result at ``system_at(1)``, or None if the move failed.
    iterations : int
        Newton iterations of every run.
    message : str
        The last Newton message (why it failed, if it did).

    Examples
    --------
    The FK of the symmetric robot (section III.A.1) carried to cable 1 lengthened by 5 cm:

    >>> import numpy as np
    >>> from sagedu.paper import symmetric_fk
    >>> robot, fk, u = symmetric_fk()
    >>> L0_1 = fk.L0[0]
    >>> target = fk.with_values(L0_1=L0_1 + 0.05)
    >>> res, iterations, message = newton_walk(
    ...     lambda f: target if f == 1.0 else fk.with_values(L0_1=L0_1 + 0.05 * f), u, 4)
    >>> res.converged, bool(np.abs(target.residual(res.u)).max() < 1e-9)
    (True, True)
    """
    log: dict[str, Any] = {"iterations": 0, "message": "", "result": None}

    def advance(f: float, f_new: float, u: np.ndarray) -> tuple[np.ndarray, float] | None:
        """One Newton run from the solution at f to the system at f_new."""
        try:
            res = newton(system_at(f_new), u, max_iter=max_iter)
        except SageduError as exc:
            log["message"] = str(exc)
            return None
        log["iterations"] += res.iterations
        log["message"] = res.message
        if not res.converged:
            return None
        log["result"] = res
        return res.u, 2.0

    done = walk(advance, u, 0.0, 1.0, 1.0, h_min=0.5 ** max_halvings, h_max=1.0,
                max_tries=NEWTON_RUNS)
    if done.reached:
        return log["result"], log["iterations"], log["message"]
    if done.stopped == "max_tries":
        return None, log["iterations"], f"{NEWTON_RUNS} Newton runs did not reach the end"
    return None, log["iterations"], log["message"]
