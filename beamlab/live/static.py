"""Render a LiveFigure's current state with matplotlib (a static snapshot).

Used for printing or exporting an explorer's view, and by the slider benchmark as the
``interact`` + inline-matplotlib baseline of exactly the same figure.
"""
from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from .. import figures

__all__ = ["to_matplotlib"]

_MARKERS = {"o": "o", "D": "D", "s": "s", "x": "x"}


def _arr(values):
    return np.array([np.nan if v is None else v for v in (values or [])], dtype=float)


def _dash(dash):
    return (0, tuple(dash)) if dash else "-"


def _draw(ax, s: dict) -> None:
    kind = s.get("kind", "line")
    colour = s.get("color", "#222222")
    kw = {"zorder": 2 + (s.get("z") or 0), "alpha": s.get("alpha")}
    label = s.get("label")
    if kind == "line":
        ax.plot(_arr(s["x"]), _arr(s["y"]), color=colour, lw=s.get("width", 1.6),
                ls=_dash(s.get("dash")), marker=_MARKERS.get(s.get("marker")),
                ms=2 * (s.get("size") or 3), label=label, **kw)
    elif kind == "scatter":
        ax.plot(_arr(s["x"]), _arr(s["y"]), ls="none", marker=_MARKERS.get(s.get("marker"), "o"),
                ms=2 * (s.get("size") or 4), color=colour,
                mfc=s.get("markerfill", colour), mec=s.get("edge", colour), label=label, **kw)
    elif kind == "vline":
        for x in _arr(s["x"]):
            ax.axvline(x, color=colour, lw=s.get("width", 1.0), ls=_dash(s.get("dash")), **kw)
    elif kind == "hline":
        for y in _arr(s["y"]):
            ax.axhline(y, color=colour, lw=s.get("width", 1.0), ls=_dash(s.get("dash")), **kw)
    elif kind == "band":
        ax.fill_between(_arr(s["x"]), _arr(s["y"]), _arr(s["y2"]), color=s.get("fill", colour),
                        lw=0, label=label, **kw)
    elif kind == "hspan":
        for lo, hi in zip(_arr(s["y"]), _arr(s["y2"])):
            ax.axhspan(lo, hi, color=s.get("fill", colour), lw=0, **kw)
    elif kind == "rect":
        colours = s.get("colors") or [s.get("fill", colour)] * len(s["x"])
        for x0, x1, y0, y1, c in zip(_arr(s["x"]), _arr(s["x2"]), _arr(s["y"]), _arr(s["y2"]),
                                     colours):
            if s.get("fill") != "none":
                ax.fill_between([x0, x1], [y0, y0], [y1, y1], color=c, lw=0, **kw)
            if s.get("edge"):
                ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color=s["edge"], lw=1.0,
                        zorder=kw["zorder"])
    elif kind == "text":
        for x, y, t in zip(_arr(s["x"]), _arr(s["y"]), s.get("text", [])):
            ax.annotate(t, (x, y), xytext=(s.get("dx", 0), -s.get("dy", 0)),
                        textcoords="offset points", fontsize=s.get("size", 11) * 0.8,
                        ha={"left": "left", "right": "right"}.get(s.get("align"), "center"),
                        va="center", color=colour)


def to_matplotlib(widget) -> Figure:
    """A matplotlib Figure of a :class:`~beamlab.live.LiveFigure`'s current state.

    The same panels, series, titles and status banner as the browser draws, in the
    workbook's static style (:func:`beamlab.figures.style`): for saved figures and tests.

    Parameters
    ----------
    widget : beamlab.live.LiveFigure
        The figure to copy.

    Returns
    -------
    matplotlib.figure.Figure
        A new figure of the widget's size at 100 dpi (not attached to pyplot).
    """
    spec = widget.figure
    width, height = spec.get("width", 760), spec.get("height", 320)
    with figures.style():
        fig = Figure(figsize=(width / 100, height / 100), dpi=100, layout="none")
        series = list(widget.base_series.values()) + list(widget.series.values())
        for index, p in enumerate(spec.get("panels", [])):
            # the same margins in pixels as live.js
            x0, y0, x1, y1 = p.get("rect", [0, 0, 1, 1])
            m = {"left": 62, "right": 14, "top": 30, "bottom": 44, **p.get("margin", {})}
            left, right = x0 + m["left"] / width, x1 - m["right"] / width
            bottom, top = 1 - y1 + m["bottom"] / height, 1 - y0 - m["top"] / height
            ax = fig.add_axes([left, bottom, right - left, top - bottom])
            for s in sorted((s for s in series if s.get("panel", 0) == index),
                            key=lambda s: s.get("z") or 0):
                _draw(ax, s)
            for axis, setter in (("x", ax.set_xscale), ("y", ax.set_yscale)):
                setter(p[axis].get("scale", "linear"))
            if "lim" in p["x"]:
                ax.set_xlim(*p["x"]["lim"])
            if "lim" in p["y"]:
                ax.set_ylim(*p["y"]["lim"])
            if "ticks" in p["x"]:
                ax.set_xticks([v for v, _ in p["x"]["ticks"]], [t for _, t in p["x"]["ticks"]])
            if "ticks" in p["y"]:
                ax.set_yticks([v for v, _ in p["y"]["ticks"]], [t for _, t in p["y"]["ticks"]])
            ax.set_xlabel(p["x"].get("label", ""))
            ax.set_ylabel(p["y"].get("label", ""))
            ax.set_title(widget.titles.get(str(index), p.get("title", "")))
            if p.get("legend") != "none" and ax.get_legend_handles_labels()[0]:
                loc = p.get("legend", "upper right")
                ax.legend(loc=loc if loc in ("upper right", "upper left", "lower left",
                                              "lower right") else "best")
        if widget.status:
            fig.text(0.5, 0.97, widget.status, ha="center", va="top", color="white",
                     bbox={"facecolor": "#b3261e", "edgecolor": "none"})
    return fig
