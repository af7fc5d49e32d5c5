"""Interactive explorations: a figure built once, controls that update its artists in place.

Each explorer separates the three parts: a pure ``*_data`` function computes what a control
position shows; the constructor builds the figure once (static artists, empty lines);
:meth:`update` sets the artists' data and asks the canvas to redraw. The controls call
:meth:`update`, and tests call it (or set a control's value) directly to check the figure's
data, since nbval cannot see into widget outputs.

One module per chapter: :mod:`.testbed` (chapter 1), :mod:`.modes` (chapter 2), … Figures use the ipympl canvas (``%matplotlib widget`` is not needed: the canvas is made
directly, so static figures in the same notebook stay inline PNGs).
"""
from __future__ import annotations

from matplotlib.figure import Figure

from .. import figures

__all__ = ["widget_figure"]


def widget_figure(figsize=(8.0, 3.4), **subplot_kw):
    """A matplotlib figure on an ipympl canvas widget, with the workbook's style.

    Returns ``(fig, axes)``; ``fig.canvas`` is the widget to display. Without ipympl (a plain
    Python session) the figure is a normal Agg figure, so the same code runs in tests.
    """
    with figures.style():
        fig = Figure(figsize=figsize, layout="constrained")
        axes = fig.subplots(**subplot_kw) if subplot_kw else fig.subplots()
    import matplotlib

    backend = matplotlib.get_backend()
    try:
        # Importing ipympl switches pyplot's backend to the widget one (ipympl#623); switch
        # it back so that static figures made afterwards stay inline PNGs.
        from ipympl.backend_nbagg import Canvas, FigureManager
        if matplotlib.get_backend() != backend:
            matplotlib.use(backend)
    except ImportError:  # pragma: no cover - ipympl is in environment.txt
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        FigureCanvasAgg(fig)
        return fig, axes
    canvas = Canvas(fig)
    FigureManager(canvas, 0)          # ipympl's canvas needs a manager for its toolbar
    canvas.header_visible = False     # the figure has its own title
    canvas.toolbar_position = "right"
    canvas.resizable = False
    return fig, axes


