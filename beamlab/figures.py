"""The workbook's one textbook look for static figures: style, colours, new figures.

:data:`STYLE` (serif text, light grid, fixed DPI) with :func:`use_style` and :func:`style`;
:data:`MODE_COLOURS` and :data:`CONTROLLER_COLOURS`, shared by the static figures
(:mod:`beamlab.plotting`), the browser-drawn ones (:mod:`beamlab.live`, the explorers) and
the slew animation; :func:`new_figure` for a figure outside pyplot and
:func:`figure_to_png`. Nothing here draws data: the chapters' figures are in
:mod:`beamlab.plotting`.
"""
from __future__ import annotations

from contextlib import contextmanager

import matplotlib as mpl
from matplotlib.figure import Figure

from .figure_cache import StoredCanvas

__all__ = ["STYLE", "use_style", "style", "new_figure", "figure_to_png",
           "MODE_COLOURS", "CONTROLLER_COLOURS"]

#: The workbook's matplotlib settings (serif text like a textbook, light grid, no top/right
#: spines, fixed DPI so saved figures are the same size everywhere).
STYLE = {
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "font.family": "serif",
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.fontsize": 9,
    "legend.frameon": False,
    "lines.linewidth": 1.6,
    "figure.constrained_layout.use": True,
    "svg.hashsalt": "beamlab",
    "mathtext.fontset": "dejavuserif",   # maths in the same serif as the text
}

#: One colour per mode number, the same in every chapter (mode 0 = rigid body).
MODE_COLOURS = ("#222222", "#1f5fa8", "#c0392b", "#2e8b57", "#8e44ad", "#d68910",
                "#17a2b8", "#7f8c8d", "#a0522d", "#2c3e50")


#: One colour per controller in every step-response figure (chapter 8): PD, PD + SPR.
CONTROLLER_COLOURS = {"pd": "#d98c1f", "pd+spr": "#1f5fa8"}


def use_style() -> None:
    """Apply :data:`STYLE` for the rest of the session (call once at a notebook's top).

    It updates ``matplotlib.rcParams``, the one global setting the workbook changes.
    """
    mpl.rcParams.update(STYLE)


@contextmanager
def style():
    """Apply :data:`STYLE` within a ``with`` block only."""
    with mpl.rc_context(STYLE):
        yield


def new_figure(nrows: int = 1, ncols: int = 1, *, figsize=(6.4, 3.6), **kwargs):
    """A figure not registered with pyplot (no global state), and its axes.

    Parameters
    ----------
    nrows, ncols : int
        The grid of axes.
    figsize : (float, float)
        Width and height [inch].
    **kwargs
        Passed to ``Figure.subplots`` (``sharex``, ``sharey``, ...).

    Returns
    -------
    fig : matplotlib.figure.Figure
        The figure, constrained layout, drawn in :data:`STYLE`, on a
        :class:`beamlab.figure_cache.StoredCanvas` (so that a plotting function decorated
        with :func:`~beamlab.figure_cache.stored_figure` has its PNG stored).
    axes : matplotlib.axes.Axes or numpy.ndarray of Axes
        As ``Figure.subplots`` returns them.
    """
    with mpl.rc_context(STYLE):
        fig = Figure(figsize=figsize, layout="constrained")
        StoredCanvas(fig)
        axes = fig.subplots(nrows, ncols, **kwargs)
    return fig, axes


def figure_to_png(fig: Figure) -> bytes:
    """PNG bytes of a figure (for tests and static displays).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.

    Returns
    -------
    bytes
        The PNG file, at the figure's DPI.
    """
    from io import BytesIO
    buf = BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()
