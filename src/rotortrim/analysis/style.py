"""One plot style for every figure the package draws (the CLI's ``--plot``, ``rotortrim paper``, sweeps, the
example notebooks): sizes, grid, line widths, a colour-blind-safe colour cycle and the resolution of saved
files.

Every drawing function of :mod:`rotortrim.analysis` is decorated with :func:`styled` (it draws inside
``matplotlib.rc_context(STYLE)``, so a user's own rcParams are left alone), creates its figure with
:func:`new_figure` (Matplotlib's object API on the Agg canvas, no pyplot) and is written by
:func:`save_figure` (atomically). Notebooks and scripts call :func:`use` to draw in the same style.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from rotortrim._io import atomic_write

__all__ = ["COLORS", "DPI", "STYLE", "caption", "new_figure", "save_figure", "styled", "use"]

#: Okabe & Ito's colour-blind-safe palette (Color Universal Design, 2008), black last.
COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")
#: Resolution of every saved raster figure [dots per inch].
DPI = 110

#: The rcParams every figure is drawn with.
STYLE: dict[str, Any] = {
    "font.size": 9.0,
    "axes.titlesize": 9.5,
    "axes.labelsize": 9.0,
    "figure.titlesize": 10.5,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "legend.fontsize": 7.5,
    "legend.framealpha": 0.85,  # a legend over a curve lets the curve show through
    "axes.grid": True,
    "axes.grid.which": "both",
    "grid.alpha": 0.3,
    "grid.linewidth": 0.6,
    "lines.linewidth": 1.4,
    "lines.markersize": 4.0,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "savefig.dpi": DPI,
    "figure.dpi": DPI,
}


def _style() -> dict[Any, Any]:  # keys: rcParams names (newer Matplotlib types them as a Literal, older as str)
    from cycler import cycler

    return {**STYLE, "axes.prop_cycle": cycler(color=list(COLORS))}


def use() -> None:
    """Draw every later Matplotlib figure of this process in the package's style (for notebooks and scripts:
    updates the global ``matplotlib.rcParams``)."""
    import matplotlib

    matplotlib.rcParams.update(_style())


def styled(draw: Callable) -> Callable:
    """Decorator: run the drawing function ``draw`` inside ``matplotlib.rc_context`` of :data:`STYLE`, so that
    its figure has the package's style whatever the caller's rcParams are."""

    @functools.wraps(draw)
    def wrapper(*args, **kwargs):
        import matplotlib

        with matplotlib.rc_context(_style()):
            return draw(*args, **kwargs)

    return wrapper


def new_figure(width_in: float, height_in: float):
    """A :class:`matplotlib.figure.Figure` of ``width_in`` x ``height_in`` inches [in] with constrained layout
    on the Agg canvas (no pyplot, no window); call it inside a :func:`styled` function."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def caption(fig, text: str) -> None:
    """Write the one-line caption ``text`` (what the reader should see in the figure) under ``fig``, in
    italics, wrapped to the figure's width; constrained layout makes room for it."""
    import textwrap

    width = max(40, int(fig.get_figwidth() * 13))  # characters of the caption's size per line
    fig.supxlabel("\n".join(textwrap.wrap(text, width)), fontsize=STYLE["legend.fontsize"] + 0.5,
                  fontstyle="italic", ha="center")


def save_figure(fig, path: str | os.PathLike, dpi: int = DPI) -> Path:
    """Write ``fig`` to ``path`` atomically (never half-written), the format from the suffix (PNG by default,
    also .pdf, .svg), at ``dpi`` dots per inch for raster formats. Returns the path."""
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    atomic_write(path, lambda fh: fig.savefig(fh, format=fmt, dpi=dpi), binary=True)
    return path
