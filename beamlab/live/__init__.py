"""LiveFigure: interactive figures drawn in the browser, computed in the kernel.

Why: an ipympl figure re-rendered as a PNG on every slider move takes 125–170 ms from key
press to pixels on this kind of machine; drawing in the browser from a few arrays of numbers
takes a small fraction of that. The kernel keeps all the computing (the model, the design, the
simulation); the browser only draws lines, markers, bands and text on a canvas with the same
look as the workbook's static matplotlib figures (serif text, light grid, left and bottom
spines, the mode colours of :data:`beamlab.figures.MODE_COLOURS`).

How: a :class:`LiveFigure` is one widget holding its controls (sliders, log sliders, toggle
buttons, dropdowns, check boxes, buttons) and its figure. Moving a control sends the value
to the kernel; the widget calls its ``on_change(values)`` function, which returns what
changed (series, panel titles, a text line, a status banner), and sends that back in one
message. At most one request is in flight: values that arrive meanwhile replace each other,
so dragging never queues up stale work. Static parts of the figure (``base_series``) are
sent once. A callback that takes long can show a status banner at once
(:meth:`LiveFigure.show_status`) before its update follows. A control that does nothing in
the current mode can be disabled (greyed, not focusable): ``disabled=True`` in its spec,
:meth:`LiveFigure.set_disabled`, or a ``disabled`` key in an ``on_change`` result; the state
travels in the same update message.

The figure's own interactions cost the kernel nothing: a cursor read-out of the nearest
curve point (with the axis units), drag-to-zoom on a panel (double-click or "reset"
restores it; the zoom survives updates), and a "PNG" button that downloads the view. Sliders
have a typed value box, so that a published value (0.3349, 60, 1.5) can be entered exactly.

Explorers are written as: a pure ``*_data`` function; a constructor that builds the
LiveFigure with its static series; an ``update(**values)`` that turns data into series.
Tests call :meth:`LiveFigure.set_value` and read :attr:`LiveFigure.series`.
"""
from __future__ import annotations

import math
import time
import traceback
from collections import OrderedDict
from pathlib import Path
from typing import Any, Callable, Mapping

import anywidget
import numpy as np
import traitlets

__all__ = ["LiveFigure", "packed_series", "panel", "line", "scatter", "vline", "hline", "band", "hspan",
           "rect", "text", "slider", "logslider", "toggle", "dropdown", "checkbox", "button",
           "with_y", "RecentSettings", "DASHED", "DOTTED", "DASHDOT"]

_HERE = Path(__file__).resolve().parent
DASHED, DOTTED, DASHDOT = [6, 4], [1.5, 3], [7, 3, 1.5, 3]


class RecentSettings:
    """What an explorer showed for its most recent settings, so that a setting shown before
    (a toggle pressed back, a slider returned) is redrawn from memory at no kernel cost.

    Parameters
    ----------
    max_size : int, keyword-only
        How many settings are kept; the least recently used goes first.
    """

    def __init__(self, *, max_size: int = 64):
        if isinstance(max_size, bool) or not isinstance(max_size, int) or max_size < 1:
            raise ValueError(f"max_size = {max_size!r}: a whole number of settings ≥ 1")
        self.max_size = max_size
        self._items: OrderedDict = OrderedDict()

    def get(self, key):
        """What was kept for ``key`` (now the most recent), or None.

        Parameters
        ----------
        key : hashable
            The setting.

        Returns
        -------
        object or None
        """
        if key not in self._items:
            return None
        self._items.move_to_end(key)
        return self._items[key]

    def put(self, key, value) -> None:
        """Keep ``value`` for ``key``, forgetting the least recent setting beyond ``max_size``.

        Parameters
        ----------
        key : hashable
            The setting.
        value : object
            What was shown for it.

        Returns
        -------
        None
        """
        self._items[key] = value
        self._items.move_to_end(key)
        while len(self._items) > self.max_size:
            self._items.popitem(last=False)

    def __len__(self) -> int:
        return len(self._items)


#: Exact powers of ten (10**22 is the largest a float holds exactly).
_POW10 = 10.0 ** np.arange(23)
#: Below this many numbers, :func:`_numbers` formats each (faster than numpy's overhead).
_SHORT = 48
#: The number lists of a series, sent as binary float32 in updates.
_ARRAY_KEYS = ("x", "y", "x2", "y2")


def _numbers(values, digits: int = 6) -> list:
    """A JSON-safe list of floats, each to ``digits`` significant digits (far finer than a
    pixel, on linear and log axes alike; rounded values let an update skip the series that did
    not change). NaN and ±inf become None: JSON has neither.

    The value is ``float(f"{v:.6g}")``. Long lists are rounded at once, from an exact power of
    ten (per number, chapter 5's 7000 numbers took 7.7 ms, at once 0.5 ms; the tests compare
    the two); short ones per number, which is faster below about fifty."""
    arr = np.asarray(values, dtype=float).ravel()
    if arr.size < _SHORT:
        fmt = f"{{:.{digits}g}}".format
        return [float(fmt(v)) if math.isfinite(v) else None for v in arr.tolist()]
    finite = np.isfinite(arr)
    out = np.where(finite, arr, 0.0)
    nonzero = np.flatnonzero(out)
    if nonzero.size:
        a = out[nonzero]
        shift = digits - 1 - np.floor(np.log10(np.abs(a))).astype(int)
        power = _POW10[np.minimum(np.abs(shift), 22)]
        rounded = np.where(shift >= 0, np.round(a * power) / power, np.round(a / power) * power)
        far = np.abs(shift) > 22                   # below 1e-17 or so: no exact power of ten
        if far.any():
            fmt = f"{{:.{digits}g}}".format
            rounded[far] = [float(fmt(v)) for v in a[far].tolist()]
        out[nonzero] = rounded
    numbers = out.tolist()
    for i in np.flatnonzero(~finite).tolist():
        numbers[i] = None
    return numbers


def packed_series(series: Mapping[str, dict]) -> tuple[dict, list]:
    """Series for an update message: their number lists as one binary float32 buffer.

    JSON text of a few thousand numbers cost more than the figure's computing (formatting and
    parsing them took 12 ms for chapter 5's locus); float32 keeps 7 significant digits, more
    than the 6 the series are rounded to. Each list becomes ``{"f32": [offset, length]}`` into
    the buffer; None (a break in a line) becomes NaN. A list that several series hold (the
    same object: e.g. one time axis, from :func:`with_y` on templates sharing it) is packed
    once and referenced by each.

    Parameters
    ----------
    series : mapping of str to dict
        Series (from :func:`line`, :func:`scatter`, ...), by id.

    Returns
    -------
    series : dict
        The same series with their lists replaced by references.
    buffers : list of bytes
        One buffer (none if no series has numbers).
    """
    chunks, offset, out = [], 0, {}
    packed: dict = {}                      # id of a list already in the buffer → its place
    for key, s in series.items():
        s = dict(s)
        for name in _ARRAY_KEYS:
            values = s.get(name)
            if isinstance(values, list) and values:
                place = packed.get(id(values))
                if place is None:
                    chunks.append(np.array(values, dtype=np.float32))  # None → NaN
                    place = packed[id(values)] = [offset, len(values)]
                    offset += len(values)
                s[name] = {"f32": list(place)}
        out[key] = s
    return out, ([np.concatenate(chunks).tobytes()] if chunks else [])


def _series(kind: str, panel: int, **kw) -> dict:
    out = {"kind": kind, "panel": int(panel)}
    for key, value in kw.items():
        if value is None:
            continue
        if key in ("x", "y", "x2", "y2"):
            value = _numbers(value)
        out[key] = value
    return out


# --- series ---------------------------------------------------------------------------------

def with_y(series: dict, y) -> dict:
    """A copy of ``series`` with new y values (same x, style and panel): for an update that
    moves only the curve, so the x values are formatted once, in the template.

    Parameters
    ----------
    series : dict
        A series from :func:`line`, :func:`scatter`, ... (the template).
    y : array_like
        The new y values (data units of the panel), as many as the template's x.

    Returns
    -------
    dict
        The new series.
    """
    return {**series, "y": _numbers(y)}


def line(x, y, *, panel: int = 0, color: str = "#222222", width: float = 1.6, dash=None,
         label: str | None = None, marker: str | None = None, size: float | None = None,
         alpha: float | None = None, z: float | None = None, nolimits: bool | None = None) -> dict:
    """A polyline (NaN breaks it); ``dash`` e.g. :data:`DASHED`.

    Parameters
    ----------
    x, y : array_like
        The points, in the panel's data units.
    panel : int
        Index of the panel (in the list given to :class:`LiveFigure`).
    color : str
        CSS colour.
    width : float
        Line width [CSS px].
    dash : list of float, optional
        Dash pattern [CSS px] (:data:`DASHED`, :data:`DOTTED`, :data:`DASHDOT`); None solid.
    label : str, optional
        Legend entry.
    marker : str, optional
        A marker at each point (as :func:`scatter`).
    size : float, optional
        Marker size [CSS px].
    alpha : float, optional
        Opacity in [0, 1].
    z : float, optional
        Drawing order (higher on top).
    nolimits : bool, optional
        If true, the line does not widen the panel's automatic limits.

    Returns
    -------
    dict
        The series, for ``base_series`` or an ``on_change`` result.
    """
    return _series("line", panel, x=x, y=y, color=color, width=width, dash=dash, label=label,
                   marker=marker, size=size, alpha=alpha, z=z, nolimits=nolimits)


def scatter(x, y, *, panel: int = 0, color: str = "#222222", marker: str = "o", size: float = 4,
            label: str | None = None, markerfill: str | None = None, edge: str | None = None,
            z: float | None = None) -> dict:
    """Markers: ``"o"`` circle, ``"D"`` diamond, ``"s"`` square, ``"x"`` cross.

    Parameters
    ----------
    x, y : array_like
        The points, in the panel's data units.
    panel : int
        Index of the panel.
    color : str
        CSS colour of the markers (fill and edge, unless ``markerfill`` or ``edge``).
    marker : str
        ``"o"``, ``"D"``, ``"s"`` or ``"x"``.
    size : float
        Marker size [CSS px].
    label : str, optional
        Legend entry.
    markerfill : str, optional
        Fill colour, if other than ``color``.
    edge : str, optional
        Edge colour, if other than ``color``.
    z : float, optional
        Drawing order.

    Returns
    -------
    dict
        The series.
    """
    return _series("scatter", panel, x=x, y=y, color=color, marker=marker, size=size,
                   label=label, markerfill=markerfill, edge=edge, z=z)


def vline(x, *, panel: int = 0, color: str = "#333333", width: float = 1.0, dash=None,
          label: str | None = None, z: float | None = None) -> dict:
    """Vertical lines at each x (they do not set the axis limits).

    Parameters
    ----------
    x : float or array_like
        Positions, in the panel's x units.
    panel : int
        Index of the panel.
    color : str
        CSS colour.
    width : float
        Line width [CSS px].
    dash : list of float, optional
        Dash pattern [CSS px]; None solid.
    label : str, optional
        Legend entry.
    z : float, optional
        Drawing order.

    Returns
    -------
    dict
        The series.
    """
    return _series("vline", panel, x=np.atleast_1d(x), color=color, width=width, dash=dash,
                   label=label, z=z)


def hline(y, *, panel: int = 0, color: str = "#333333", width: float = 1.0, dash=None,
          label: str | None = None, z: float | None = None, nolimits: bool = True) -> dict:
    """Horizontal lines at each y.

    Parameters
    ----------
    y : float or array_like
        Positions, in the panel's y units.
    panel : int
        Index of the panel.
    color : str
        CSS colour.
    width : float
        Line width [CSS px].
    dash : list of float, optional
        Dash pattern [CSS px]; None solid.
    label : str, optional
        Legend entry.
    z : float, optional
        Drawing order.
    nolimits : bool
        If true (default), the lines do not widen the panel's automatic limits.

    Returns
    -------
    dict
        The series.
    """
    return _series("hline", panel, y=np.atleast_1d(y), color=color, width=width, dash=dash,
                   label=label, z=z, nolimits=nolimits)


def band(x, y_low, y_high, *, panel: int = 0, color: str = "#1f5fa8", alpha: float = 0.2,
         label: str | None = None, z: float | None = -1) -> dict:
    """A filled band between two curves.

    Parameters
    ----------
    x, y_low, y_high : array_like
        The abscissae and the lower and upper curves, in the panel's data units.
    panel : int
        Index of the panel.
    color : str
        CSS fill colour.
    alpha : float
        Opacity in [0, 1].
    label : str, optional
        Legend entry.
    z : float, optional
        Drawing order (default below the lines).

    Returns
    -------
    dict
        The series.
    """
    return _series("band", panel, x=x, y=y_low, y2=y_high, fill=color, color=color,
                   alpha=alpha, label=label, z=z)


def hspan(y_low, y_high, *, panel: int = 0, color: str = "#1f5fa8", alpha: float = 0.12,
          label: str | None = None, z: float | None = -2) -> dict:
    """Horizontal stripes across the panel, e.g. the ±90° band of a phase plot.

    Parameters
    ----------
    y_low, y_high : float or array_like
        Lower and upper edge of each stripe, in the panel's y units.
    panel : int
        Index of the panel.
    color : str
        CSS fill colour.
    alpha : float
        Opacity in [0, 1].
    label : str, optional
        Legend entry.
    z : float, optional
        Drawing order (default below everything else).

    Returns
    -------
    dict
        The series (it does not set the axis limits).
    """
    return _series("hspan", panel, y=np.atleast_1d(y_low), y2=np.atleast_1d(y_high),
                   fill=color, color=color, alpha=alpha, label=label, z=z, nolimits=True)


def rect(x0, x1, y0, y1, *, panel: int = 0, color: str = "#1f5fa8", colors=None,
         alpha: float = 0.3, edge: str | None = None, label: str | None = None,
         z: float | None = -1) -> dict:
    """Boxes [x0[i], x1[i]] × [y0[i], y1[i]]; ``colors`` one fill per box.

    Parameters
    ----------
    x0, x1, y0, y1 : array_like
        The boxes' edges, in the panel's data units.
    panel : int
        Index of the panel.
    color : str
        CSS fill colour of every box (unless ``colors``).
    colors : sequence of str, optional
        One fill colour per box.
    alpha : float
        Opacity in [0, 1].
    edge : str, optional
        Edge colour; None no edge.
    label : str, optional
        Legend entry.
    z : float, optional
        Drawing order.

    Returns
    -------
    dict
        The series.
    """
    return _series("rect", panel, x=x0, x2=x1, y=y0, y2=y1, fill=color, color=color,
                   colors=list(colors) if colors is not None else None, alpha=alpha,
                   edge=edge, label=label, z=z)


def text(x, y, strings, *, panel: int = 0, color: str = "#222222", size: float = 11,
         align: str = "left", dx: float = 0, dy: float = 0, z: float | None = 5) -> dict:
    """Text at data coordinates.

    Parameters
    ----------
    x, y : float or array_like
        Anchor of each string, in the panel's data units.
    strings : str or sequence of str
        The texts, one per anchor.
    panel : int
        Index of the panel.
    color : str
        CSS colour.
    size : float
        Font size [CSS px].
    align : str
        ``"left"``, ``"center"`` or ``"right"`` of the anchor.
    dx, dy : float
        Offset from the anchor [CSS px].
    z : float, optional
        Drawing order.

    Returns
    -------
    dict
        The series.
    """
    return _series("text", panel, x=np.atleast_1d(x), y=np.atleast_1d(y),
                   text=[str(s) for s in np.atleast_1d(strings)], color=color, size=size,
                   align=align, dx=dx, dy=dy, z=z)


def panel(rect=(0.0, 0.0, 1.0, 1.0), *, title: str = "", xlabel: str = "", ylabel: str = "",
          xscale: str = "linear", yscale: str = "linear", xlim=None, ylim=None,
          xticks=None, yticks=None, legend: str = "upper right", margin: Mapping | None = None,
          grid: bool = True) -> dict:
    """One axes: ``rect`` = (x0, y0, x1, y1) as fractions of the figure, top-left origin.

    ``xticks``/``yticks``: explicit ``[(value, label), …]``; ``legend``: ``"upper right"``,
    ``"upper left"``, ``"lower left"``, ``"lower right"`` or ``"none"``.

    Parameters
    ----------
    rect : (float, float, float, float)
        (x0, y0, x1, y1), fractions of the figure, origin top left.
    title : str
        Panel title (an ``on_change`` result's ``titles`` may replace it).
    xlabel, ylabel : str
        Axis labels, with their units.
    xscale, yscale : {"linear", "log"}
        Axis scales.
    xlim, ylim : (float, float), optional
        Fixed limits; None: from the data.
    xticks, yticks : sequence of (float, str), optional
        Explicit ticks (value, label).
    legend : str
        Where the legend goes, or ``"none"``.
    margin : mapping, optional
        Margins in CSS px (``left``, ``right``, ``top``, ``bottom``).
    grid : bool
        Draw the light grid.

    Returns
    -------
    dict
        The panel, for :class:`LiveFigure`'s ``panels``.

    Raises
    ------
    ValueError
        If a scale is neither ``"linear"`` nor ``"log"``.
    """
    for name, scale in (("xscale", xscale), ("yscale", yscale)):
        if scale not in ("linear", "log"):
            raise ValueError(f"{name} = {scale!r}: choose 'linear' or 'log'")
    axis = lambda label, scale, lim, ticks: {  # noqa: E731
        k: v for k, v in (("label", label), ("scale", scale),
                          ("lim", None if lim is None else [float(lim[0]), float(lim[1])]),
                          ("ticks", None if ticks is None else [[float(v), str(t)]
                                                                for v, t in ticks]))
        if v is not None}
    out = {"rect": [float(v) for v in rect], "title": title, "legend": legend, "grid": grid,
           "x": axis(xlabel, xscale, xlim, xticks), "y": axis(ylabel, yscale, ylim, yticks)}
    if margin:
        out["margin"] = dict(margin)
    return out


# --- controls -------------------------------------------------------------------------------

def slider(name: str, label: str, min: float, max: float, value: float, *,
           step: float | None = None, unit: str = "", digits: int = 3,
           disabled: bool = False) -> dict:
    """A linear slider (arrow keys move it by ``step``), with a box to type its value in
    exactly (clamped to the range).

    Parameters
    ----------
    name : str
        The key of its value in ``on_change(values)``.
    label : str
        Text shown beside it.
    min, max : float
        Range, in the unit ``unit``.
    value : float
        Starting value, in [min, max].
    step : float, optional
        Arrow-key step; None: any value. A typed value need not be on a step.
    unit : str
        Unit shown after the value.
    digits : int
        Significant digits of the value shown (a typed value is shown as typed).
    disabled : bool
        Start greyed out and not focusable (see :meth:`LiveFigure.set_disabled`).

    Returns
    -------
    dict
        The control, for :class:`LiveFigure`'s ``controls``.

    Raises
    ------
    ValueError
        Unless min < max and min ≤ value ≤ max.
    """
    if not min < max or not min <= value <= max:
        raise ValueError(f"slider {name!r}: need min < max and min ≤ value ≤ max, got "
                         f"{min!r}, {max!r}, {value!r}")
    return {"name": name, "kind": "slider", "label": label, "min": float(min), "max": float(max),
            "value": float(value), "step": "any" if step is None else float(step), "unit": unit,
            "digits": digits, "disabled": bool(disabled)}


def logslider(name: str, label: str, min: float, max: float, value: float, *,
              step_decades: float = 0.02, unit: str = "", digits: int = 3,
              disabled: bool = False) -> dict:
    """A slider on a log scale (``step_decades`` per arrow key), with a box to type its value
    in exactly (clamped to the range).

    Parameters
    ----------
    name : str
        The key of its value in ``on_change(values)``.
    label : str
        Text shown beside it.
    min, max : float
        Range (positive), in the unit ``unit``.
    value : float
        Starting value, in [min, max].
    step_decades : float
        Arrow-key step [decades]. A typed value need not be on a step.
    unit : str
        Unit shown after the value.
    digits : int
        Significant digits of the value shown (a typed value is shown as typed).
    disabled : bool
        Start greyed out and not focusable (see :meth:`LiveFigure.set_disabled`).

    Returns
    -------
    dict
        The control.

    Raises
    ------
    ValueError
        Unless 0 < min < max and min ≤ value ≤ max.
    """
    if not 0 < min < max or not min <= value <= max:
        raise ValueError(f"logslider {name!r}: need 0 < min < max and min ≤ value ≤ max, got "
                         f"{min!r}, {max!r}, {value!r}")
    return {"name": name, "kind": "logslider", "label": label, "min": float(min),
            "max": float(max), "value": float(value), "step": float(step_decades), "unit": unit,
            "digits": digits, "disabled": bool(disabled)}


def toggle(name: str, label: str, options, value, *, disabled: bool = False) -> dict:
    """Toggle buttons, one pressed: ``options`` = [(label, value), …].

    Parameters
    ----------
    name : str
        The key of its value in ``on_change(values)``.
    label : str
        Text shown beside it.
    options : sequence of (str, object)
        (button label, value) pairs.
    value : object
        The value pressed at the start, one of the options' values.
    disabled : bool
        Start greyed out and not focusable (see :meth:`LiveFigure.set_disabled`).

    Returns
    -------
    dict
        The control.

    Raises
    ------
    ValueError
        If ``value`` is not among the options.
    """
    options = [[str(lbl), v] for lbl, v in options]
    if value not in [v for _, v in options]:
        raise ValueError(f"toggle {name!r}: value {value!r} is not among the options")
    return {"name": name, "kind": "toggle", "label": label, "options": options, "value": value,
            "disabled": bool(disabled)}


def dropdown(name: str, label: str, options, value, *, disabled: bool = False) -> dict:
    """A dropdown: ``options`` = [(label, value), …].

    Parameters
    ----------
    name : str
        The key of its value in ``on_change(values)``.
    label : str
        Text shown beside it.
    options : sequence of (str, object)
        (entry label, value) pairs.
    value : object
        The value chosen at the start, one of the options' values.
    disabled : bool
        Start greyed out and not focusable (see :meth:`LiveFigure.set_disabled`).

    Returns
    -------
    dict
        The control.

    Raises
    ------
    ValueError
        If ``value`` is not among the options.
    """
    spec = toggle(name, label, options, value, disabled=disabled)
    spec["kind"] = "dropdown"
    return spec


def checkbox(name: str, label: str, *, value: bool = False, disabled: bool = False) -> dict:
    """A check box.

    Parameters
    ----------
    name : str
        The key of its value in ``on_change(values)``.
    label : str
        Text shown beside it.
    value : bool
        Checked at the start.
    disabled : bool
        Start greyed out and not focusable (see :meth:`LiveFigure.set_disabled`).

    Returns
    -------
    dict
        The control.
    """
    return {"name": name, "kind": "checkbox", "label": label, "value": bool(value),
            "disabled": bool(disabled)}


def button(name: str, text: str, *, disabled: bool = False) -> dict:
    """A push button: its value counts the clicks.

    Parameters
    ----------
    name : str
        The key of its click count in ``on_change(values)``.
    text : str
        The button's caption.
    disabled : bool
        Start greyed out and not focusable (see :meth:`LiveFigure.set_disabled`).

    Returns
    -------
    dict
        The control.
    """
    return {"name": name, "kind": "button", "label": "", "text": text, "value": 0,
            "disabled": bool(disabled)}


class LiveFigure(anywidget.AnyWidget):
    """Controls plus a browser-drawn figure; the kernel computes, the browser draws.

    Parameters
    ----------
    panels : list of dict
        From :func:`panel`.
    controls : list of dict
        From :func:`slider`, :func:`logslider`, :func:`toggle`, :func:`dropdown`,
        :func:`checkbox`, :func:`button`.
    on_change : callable
        ``on_change(values) -> dict`` with any of ``series`` (id → series dict), ``titles``
        (panel index → str), ``text`` (an HTML line under the controls), ``status`` (a red
        banner over the figure; ``""`` for none) and ``values`` (control name → new value, for
        a callback that moves controls itself, e.g. a reset button; the browser's controls
        follow) and ``disabled`` (control name → bool, for a control that does nothing in the
        new mode; names not given keep their state). Called once at construction.
    base_series : dict, optional
        Static series (id → series dict), sent once.
    width, height : int
        Figure size in CSS pixels.
    title : str
        Name of the figure, for the file its "PNG" button saves (``<title>.png``); default the
        first panel's title, else ``figure``.

    Raises
    ------
    ValueError
        If two controls share a name.
    """

    _esm = _HERE / "live.js"
    _css = _HERE / "live.css"
    # Synced once: the figure's layout, its controls and its static series.
    figure = traitlets.Dict().tag(sync=True)
    controls = traitlets.List().tag(sync=True)
    base_series = traitlets.Dict().tag(sync=True)
    # What changes travels as one small message per update carrying only the series that
    # changed (a synced Dict would resend every series every time); a new view asks for all.

    def __init__(self, panels: list, controls: list,
                 on_change: Callable[[dict], Mapping[str, Any]],
                 base_series: Mapping[str, dict] | None = None, width: int = 760,
                 height: int = 320, *, title: str = "", **kwargs):
        names = [c["name"] for c in controls]
        if len(set(names)) != len(names):
            raise ValueError(f"control names must be unique, got {names}")
        super().__init__(figure={"panels": list(panels), "width": int(width),
                                 "height": int(height), "title": str(title)},
                         controls=list(controls), base_series=dict(base_series or {}), **kwargs)
        #: The current state, as the browser shows it.
        self.values: dict = {c["name"]: c["value"] for c in controls}
        #: Control name → True if greyed out (it does nothing in the current mode).
        self.disabled: dict = {c["name"]: bool(c.get("disabled", False)) for c in controls}
        self.series: dict = {}
        self.titles: dict = {}
        self.text = ""
        self.status = ""
        self.seq = 0
        self.kernel_ms = 0.0
        self._on_change = on_change
        self._specs = {c["name"]: c for c in controls}
        self.last_error: str | None = None
        self.n_updates = 0
        self._notes = 0
        self.on_msg(self._handle_message)
        self._apply(dict(self.values), seq=0)

    # --- kernel side of the protocol -------------------------------------------------------
    def _handle_message(self, _widget, content, _buffers) -> None:
        if not isinstance(content, dict):
            return
        if content.get("type") == "control":
            self.set_value(content.get("name"), content.get("value"), ack=content.get("seq"))
        elif content.get("type") == "sync":          # a new view: send the whole state
            self._send_state(self.series, full=True)

    def _send_state(self, series: dict, full: bool = False, ack=None) -> None:
        # seq counts the kernel's updates; ack names the browser request this one answers
        sent, buffers = packed_series(series)
        self.send({"type": "update", "full": full, "series": sent, "titles": self.titles,
                   "text": self.text, "status": self.status, "values": self.values,
                   "disabled": self.disabled, "seq": self.seq, "ack": ack,
                   "kernel_ms": self.kernel_ms}, buffers=buffers)

    def _spec(self, name: str) -> dict:
        spec = self._specs.get(name)
        if spec is None:
            raise ValueError(f"no control named {name!r}; controls: {', '.join(self._specs)}")
        return spec

    def _coerce(self, name: str, value):
        spec = self._spec(name)
        kind = spec["kind"]
        if kind in ("slider", "logslider"):
            # A typed value arrives as typed: a number, or its text ("0.3349", " 60 ").
            unit = f" {spec['unit']}" if spec["unit"] else ""
            try:
                if isinstance(value, bool):
                    raise TypeError
                number = float(value.strip() if isinstance(value, str) else value)
            except (TypeError, ValueError):
                raise ValueError(f"{name} = {value!r}: not a number (the slider takes "
                                 f"{spec['min']:g} to {spec['max']:g}{unit})") from None
            if not math.isfinite(number):
                raise ValueError(f"{name} = {value!r}: not a finite number")
            return min(max(number, spec["min"]), spec["max"])
        if kind in ("toggle", "dropdown"):
            options = [v for _, v in spec["options"]]
            if value not in options:
                raise ValueError(f"{name} = {value!r}: not one of {options}")
            return value
        if kind == "checkbox":
            return bool(value)
        return int(value)   # button click count

    def set_value(self, name: str, value, ack=None) -> None:
        """Set one control (as the browser does) and update the figure.

        Parameters
        ----------
        name : str
            The control's name.
        value : object
            Its new value: a slider's a number or its text (``"0.3349"``, as typed), clamped
            to the range; a toggle's or dropdown's one of its options.
        ack : int, optional
            The browser request this answers (sent back with the update).

        Raises
        ------
        ValueError
            If there is no such control, or the value is not a number (slider) or not an
            option (toggle, dropdown).
        """
        values = dict(self.values)
        values[name] = self._coerce(name, value)
        self._apply(values, seq=self.seq + 1, ack=ack)

    def set_values(self, **changes) -> None:
        """Set several controls at once and update the figure once.

        Parameters
        ----------
        **changes
            Control name → new value.

        Raises
        ------
        ValueError
            As :meth:`set_value`.
        """
        values = dict(self.values)
        for name, value in changes.items():
            values[name] = self._coerce(name, value)
        self._apply(values, seq=self.seq + 1)

    def set_disabled(self, name: str, disabled: bool = True) -> None:
        """Grey out a control (not focusable, its value kept), or enable it again.

        For a control that does nothing in the current mode (e.g. a noise ratio under pole
        placement). An explorer whose mode is itself a control returns ``disabled`` from its
        ``on_change`` instead, so that the state travels with that update.

        Parameters
        ----------
        name : str
            The control's name.
        disabled : bool
            True to disable, False to enable.

        Raises
        ------
        ValueError
            If there is no such control.
        """
        self._spec(name)
        if self.disabled[name] != bool(disabled):
            self.disabled = {**self.disabled, name: bool(disabled)}
            self.seq += 1
            self._send_state({})

    def show_status(self, status: str) -> None:
        """Show ``status`` in the figure at once, while the kernel is still computing.

        For a callback that takes long (e.g. a simulation run on a button): call it from
        ``on_change`` before the work; the browser draws the banner as soon as the message
        arrives, and the update that follows replaces it. The message is an ordinary update
        answering no request (as :meth:`set_disabled`'s), with no series, so the browser keeps
        waiting for the answer to its control.

        Parameters
        ----------
        status : str
            The banner's text (``""`` for none).
        """
        self.status = str(status)
        self.seq += 1
        self._notes += 1
        self._send_state({})

    def _apply(self, values: dict, seq: int, ack=None) -> None:
        t0 = time.perf_counter()
        self._notes = 0                       # show_status messages sent during this update
        disabled = self.disabled
        try:
            result = dict(self._on_change(values) or {})
            if "values" in result:      # the callback moves controls itself (e.g. a reset)
                values = {**values, **{name: self._coerce(name, value)
                                       for name, value in result["values"].items()}}
            if "disabled" in result:    # controls that do nothing in the new mode
                disabled = dict(disabled)
                for name, flag in result["disabled"].items():
                    self._spec(name)            # an unknown name is an error
                    disabled[name] = bool(flag)
            self.last_error = None
        except Exception as exc:  # noqa: BLE001 - a control must never break the figure
            self.last_error = traceback.format_exc()
            result = {"status": f"cannot show this setting: {exc}"}
        changed = {k: v for k, v in result.get("series", {}).items() if self.series.get(k) != v}
        self.series = {**self.series, **changed}
        self.values = values
        self.disabled = disabled
        if "titles" in result:
            self.titles = {str(k): v for k, v in result["titles"].items()}
        if "text" in result:
            self.text = result["text"]
        self.status = result.get("status", "")
        self.kernel_ms = round((time.perf_counter() - t0) * 1e3, 3)
        self.seq = seq + self._notes          # after any show_status of this update
        self._send_state(changed, ack=ack)
        self.n_updates += 1
