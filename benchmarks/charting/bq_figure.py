"""The bqplot version of a beamlab live figure (benchmark only).

bqplot's own way: one :class:`bqplot.Figure` per panel, one mark per series, an ipywidgets
slider whose observer computes the view (the explorer's ``update``, the same beamlab code
as the live figure's) and assigns the marks' ``x``/``y`` traits (each mark under
``hold_sync``, so its two arrays travel in one message). Only the series that changed are
assigned (as LiveFigure sends only those). Tooltips on the lines and scatters, and a
:class:`bqplot.Toolbar` per panel (pan-zoom, reset, save as PNG). ``timings`` keeps, per
update, the explorer's work and the trait assignments (the serialisation and sending of
the changed marks' arrays).
"""
from __future__ import annotations

import math
import time

import bqplot as bq
import ipywidgets as w
import numpy as np

_DASH = {(6, 4): "dashed", (1.5, 3): "dotted", (7, 3, 1.5, 3): "dash_dotted"}
_MARKER = {"o": "circle", "D": "diamond", "s": "square", "x": "cross"}
_LEGEND = {"upper right": "top-right", "upper left": "top-left", "lower left": "bottom-left",
           "lower right": "bottom-right"}


def _arr(values):
    return np.array([math.nan if v is None else v for v in values], dtype=float)


class BqFigure:
    """A LiveFigure's panels and series as bqplot figures, driven by ipywidgets sliders.

    Parameters
    ----------
    panels, base_series, width, height
        As :class:`beamlab.live.LiveFigure`'s.
    sliders : list of dict
        The LiveFigure controls to show (sliders and log sliders).
    on_change : callable
        ``on_change(values) -> dict`` with ``series``, ``titles``, ``text``, ``status``.
    """

    def __init__(self, panels, sliders, on_change, base_series, width, height):
        self.panels, self.on_change = panels, on_change
        self.values = {c["name"]: c["value"] for c in sliders}
        self.tooltip = bq.Tooltip(fields=["x", "y"], formats=[".4g", ".4g"])
        self.scales, self.figures, self.marks = [], [], {}
        for k, p in enumerate(panels):
            sx = self._scale(p["x"])
            sy = self._scale(p["y"])
            self.scales.append((sx, sy))
            axes = [bq.Axis(scale=sx, label=p["x"].get("label", ""), grid_lines="solid"),
                    bq.Axis(scale=sy, label=p["y"].get("label", ""), orientation="vertical",
                            grid_lines="solid")]
            x0, y0, x1, y1 = p["rect"]
            fig = bq.Figure(marks=[], axes=axes, title=p.get("title", ""), animation_duration=0,
                            fig_margin={"top": 30, "bottom": 44, "left": 62, "right": 14},
                            legend_location=_LEGEND.get(p.get("legend"), "top-right"),
                            layout=w.Layout(width=f"{(x1 - x0) * width:.0f}px",
                                            height=f"{(y1 - y0) * height:.0f}px"))
            fig.add_class(f"charting-bq-{k}")
            self.figures.append(fig)
        self.series = {}
        self._add(dict(base_series))
        self.text = w.HTML()
        self.status = w.HTML()
        self.timings: list[dict] = []
        self.controls = []
        for spec in sliders:
            if spec["kind"] == "logslider":
                c = w.FloatLogSlider(value=spec["value"], base=10, min=math.log10(spec["min"]),
                                     max=math.log10(spec["max"]), step=spec["step"],
                                     description=spec["label"], readout_format=".4g")
            else:
                c = w.FloatSlider(value=spec["value"], min=spec["min"], max=spec["max"],
                                  step=spec["step"], description=spec["label"])
            c.observe(lambda change, name=spec["name"]: self._moved(name, change["new"]), "value")
            self.controls.append(c)
        self._moved(None, None)
        toolbars = w.HBox([bq.Toolbar(figure=f) for f in self.figures])
        n = len(self.figures)
        rows = [w.HBox(self.figures[:2])] + self.figures[2:] if n > 2 else [w.HBox(self.figures)]
        self.widget = w.VBox([w.HBox(self.controls), self.text, self.status, toolbars, *rows])

    @staticmethod
    def _scale(axis):
        cls = bq.LogScale if axis.get("scale") == "log" else bq.LinearScale
        lim = axis.get("lim")
        return cls(min=lim[0], max=lim[1]) if lim else cls()

    def _mark(self, s):
        k = s.get("panel", 0)
        sx, sy = self.scales[k]
        scales = {"x": sx, "y": sy}
        kind = s["kind"]
        xlim = self.panels[k]["x"].get("lim") or (0.0, 1.0)
        ylim = self.panels[k]["y"].get("lim") or (0.0, 1.0)
        label = s.get("label")
        legend = {"labels": [label], "display_legend": True} if label else {}
        if kind == "line":
            return bq.Lines(x=_arr(s["x"]), y=_arr(s["y"]), scales=scales, colors=[s["color"]],
                            stroke_width=s.get("width", 1.6), tooltip=self.tooltip,
                            line_style=_DASH.get(tuple(s.get("dash") or ()), "solid"),
                            opacities=[s.get("alpha") or 1.0], **legend)
        if kind == "scatter":
            return bq.Scatter(x=_arr(s["x"]), y=_arr(s["y"]), scales=scales,
                              marker=_MARKER.get(s.get("marker", "o"), "circle"),
                              colors=[s.get("markerfill") or s["color"]],
                              stroke=s.get("edge") or s["color"], stroke_width=1,
                              default_size=int((2 * s.get("size", 4)) ** 2), tooltip=self.tooltip,
                              **legend)
        if kind in ("hline", "vline"):
            values = _arr(s["y"] if kind == "hline" else s["x"])
            span = np.array(xlim if kind == "hline" else ylim, dtype=float)
            a = np.tile(span, (len(values), 1))
            b = np.repeat(values[:, None], 2, axis=1)
            x, y = (a, b) if kind == "hline" else (b, a)
            return bq.Lines(x=x, y=y, scales=scales, colors=[s["color"]] * len(values),
                            stroke_width=s.get("width", 1.0),
                            line_style=_DASH.get(tuple(s.get("dash") or ()), "solid"), **legend)
        if kind == "hspan":
            lo, hi = _arr(s["y"])[0], _arr(s["y2"])[0]
            return bq.Lines(x=np.array(xlim, dtype=float), y=np.array([[lo, lo], [hi, hi]]),
                            scales=scales, fill="between", fill_colors=[s["color"]],
                            fill_opacities=[s.get("alpha", 0.12)], colors=[s["color"]],
                            stroke_width=0, **legend)
        if kind == "text":
            return bq.Label(x=_arr(s["x"]), y=_arr(s["y"]), text=list(s["text"]), scales=scales,
                            colors=[s["color"]], default_size=s.get("size", 11), font_unit="px",
                            font_weight="normal", x_offset=int(s.get("dx", 0)),
                            y_offset=int(s.get("dy", 0)))
        raise ValueError(f"series kind {kind!r} has no bqplot mark here")

    def _add(self, series):
        """New series: new marks, each figure's marks in drawing order."""
        for sid, s in series.items():
            self.marks[sid] = (self._mark(s), s)
        for k, fig in enumerate(self.figures):
            own = [(s.get("z") or 0, sid) for sid, (_, s) in self.marks.items()
                   if s.get("panel", 0) == k]
            fig.marks = [self.marks[sid][0] for _, sid in sorted(own)]

    def _moved(self, name, value):
        t0 = time.perf_counter()
        if name is not None:
            self.values[name] = value
        result = dict(self.on_change(self.values) or {})
        changed = {k: v for k, v in result.get("series", {}).items() if self.series.get(k) != v}
        self.series.update(changed)
        t1 = time.perf_counter()
        new = {sid: s for sid, s in changed.items() if sid not in self.marks}
        if new:
            self._add(new)
        for sid, s in changed.items():
            if sid in new:
                continue
            mark = self.marks[sid][0]
            if s["kind"] in ("line", "scatter", "text"):
                with mark.hold_sync():
                    mark.x, mark.y = _arr(s["x"]), _arr(s["y"])
            else:                                     # lines/stripes: rebuild the mark
                self._add({sid: s})
        for k, title in result.get("titles", {}).items():
            self.figures[int(k)].title = title
        if result.get("text", self.text.value) != self.text.value:
            self.text.value = result["text"]
        status = result.get("status", "")
        if status != self.status.value:
            self.status.value = status
        self.timings.append({"kernel_ms": (t1 - t0) * 1e3,
                             "send_ms": (time.perf_counter() - t1) * 1e3})


def from_pd_explorer(explorer) -> BqFigure:
    """The bqplot figure of chapter 5's :class:`beamlab.interactive.pd.HubPDExplorer`."""
    fig = explorer.widget.figure
    sliders = [c for c in explorer.widget.controls if c["kind"] in ("slider", "logslider")]
    return BqFigure(fig["panels"], sliders,
                    lambda v: explorer.update(v["omega_r"], v["zeta_r"]),
                    explorer.widget.base_series, fig["width"], fig["height"])
