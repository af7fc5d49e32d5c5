"""The uPlot prototype of a beamlab live figure, through anywidget (benchmark only).

Kernel side of ``uplot_figure.js``: the protocol of :class:`beamlab.live.LiveFigure`,
mirrored (one control request in flight, only the series that changed, their numbers as one
float32 buffer packed by :func:`beamlab.live.packed_series`), so that the figure differs
from beamlab's only in what draws it. ``timings`` keeps, per update, the kernel's work
(``on_change`` and the comparison, as LiveFigure's ``kernel_ms``) and the packing and sending.
"""
from __future__ import annotations

import time
from pathlib import Path

import anywidget
import traitlets

from beamlab import live

HERE = Path(__file__).resolve().parent
UPLOT_JS = HERE / "uPlot.iife.min.js"
UPLOT_CSS = HERE / "uPlot.min.css"

_CSS = """
.charting-uplot { font-family: "DejaVu Serif", "Bitstream Vera Serif", Georgia, serif; color: #222; }
.charting-controls { display: flex; gap: 18px; margin: 2px 0 6px; font-size: 13px; }
.charting-control { display: inline-flex; align-items: center; gap: 8px; }
.charting-control input[type=range] { width: 260px; }
.charting-text { font-size: 12.5px; margin: 0 0 4px 4px; min-height: 1.2em; }
.charting-figure { position: relative; background: #fff; }
.charting-panel { position: absolute; }
.charting-panel .u-title { font-size: 13px; font-weight: normal; height: 20px; line-height: 20px; }
.charting-status { position: absolute; left: 30%; top: 6px; z-index: 5; background: rgba(179, 38, 30, 0.92);
  color: #fff; font-weight: bold; font-size: 13px; padding: 3px 12px; }
.charting-readout { position: absolute; z-index: 6; pointer-events: none; white-space: nowrap; font-size: 11.5px;
  padding: 2px 6px; background: rgba(255, 255, 255, 0.94); border: 1px solid #b8c4d6; border-radius: 3px; }
"""


class UPlotFigure(anywidget.AnyWidget):
    """A LiveFigure's panels, controls (sliders only) and series, drawn by uPlot.

    Parameters
    ----------
    panels, controls, base_series, width, height
        As :class:`beamlab.live.LiveFigure`'s (e.g. read from an explorer's widget).
    on_change : callable
        ``on_change(values) -> dict`` with ``series``, ``titles``, ``text``, ``status``.
    """

    _esm = UPLOT_JS.read_text() + "\n" + (HERE / "uplot_figure.js").read_text()
    _css = UPLOT_CSS.read_text() + _CSS
    figure = traitlets.Dict().tag(sync=True)
    controls = traitlets.List().tag(sync=True)
    base_series = traitlets.Dict().tag(sync=True)

    def __init__(self, panels, controls, on_change, base_series, width, height):
        super().__init__(figure={"panels": list(panels), "width": int(width), "height": int(height)},
                         controls=list(controls), base_series=dict(base_series))
        self.values = {c["name"]: c["value"] for c in controls}
        self._limits = {c["name"]: (c.get("min"), c.get("max")) for c in controls}
        self._on_change = on_change
        self.series, self.titles, self.text, self.status = {}, {}, "", ""
        self.seq, self.kernel_ms = 0, 0.0
        self.timings: list[dict] = []
        self.on_msg(self._handle)
        self._apply(dict(self.values))

    def _handle(self, _widget, content, _buffers):
        if not isinstance(content, dict):
            return
        if content.get("type") == "control":
            name, value = content["name"], float(content["value"])
            lo, hi = self._limits[name]
            values = dict(self.values, **{name: min(max(value, lo), hi)})
            self.seq += 1
            self._apply(values, ack=content.get("seq"))
        elif content.get("type") == "sync":
            self._send_update(self.series, full=True)

    def _apply(self, values, ack=None):
        t0 = time.perf_counter()
        result = dict(self._on_change(values) or {})
        changed = {k: v for k, v in result.get("series", {}).items() if self.series.get(k) != v}
        self.series = {**self.series, **changed}
        self.values = values
        if "titles" in result:
            self.titles = {str(k): v for k, v in result["titles"].items()}
        self.text = result.get("text", self.text)
        self.status = result.get("status", "")
        t1 = time.perf_counter()
        self.kernel_ms = round((t1 - t0) * 1e3, 3)
        self._send_update(changed, ack=ack)
        self.timings.append({"kernel_ms": self.kernel_ms,
                             "send_ms": (time.perf_counter() - t1) * 1e3})

    def _send_update(self, series, full=False, ack=None):
        sent, buffers = live.packed_series(series)
        self.send({"type": "update", "full": full, "series": sent, "titles": self.titles,
                   "text": self.text, "status": self.status, "values": self.values,
                   "seq": self.seq, "ack": ack, "kernel_ms": self.kernel_ms}, buffers=buffers)


def from_pd_explorer(explorer) -> UPlotFigure:
    """The uPlot figure of chapter 5's :class:`beamlab.interactive.pd.HubPDExplorer`: its
    panels, its ω_r and ζ_r sliders and its static series, computed by its ``update``."""
    fig = explorer.widget.figure
    return UPlotFigure(fig["panels"], explorer.widget.controls,
                       lambda v: explorer.update(v["omega_r"], v["zeta_r"]),
                       explorer.widget.base_series, fig["width"], fig["height"])
