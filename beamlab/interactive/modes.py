"""Chapter 2's exploration: the hub inertia from pinned-free to clamped-free."""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .. import figures
from ..beam import hub_inertia_sweep, modes
from ..params import Testbed
from . import widget_figure

__all__ = ["HUB_INERTIA_RANGE", "HubInertiaView", "hub_inertia_view_data", "HubInertiaExplorer"]


#: The hub-inertia slider's range [kg·m²]: 1e-6 behaves as pinned-free (I_h = 0) and 1e3 as
#: clamped-free (I_h → ∞) for the thesis beam to better than 0.1 % in the first four modes.
HUB_INERTIA_RANGE = (1e-6, 1e3)


@dataclass(frozen=True)
class HubInertiaView:
    """What the chapter-2 explorer shows for one hub inertia and one mode (tip-normalised)."""

    x: np.ndarray
    shape: np.ndarray            # φ_mode(x) at this hub inertia, φ(L) = 1
    pinned_shape: np.ndarray     # the I_h = 0 limit
    clamped_shape: np.ndarray    # the I_h → ∞ limit
    freq_hz: float
    pinned_hz: float
    clamped_hz: float
    hub_inertia: float
    mode: int


@lru_cache(maxsize=16)
def _limit_shapes(params: Testbed, n: int, n_points: int):
    x = np.linspace(0.0, params.length, n_points)
    pinned = modes(params.replace(hub_inertia=0.0), n, "unit_tip")
    # Clamped-free: a hub inertia so large that I_h k³/ρ ≫ 1 for every mode shown.
    clamped = modes(params.replace(hub_inertia=1e12 * params.beam_inertia), n, "unit_tip")
    return x, pinned.shape(x), clamped.shape(x), pinned.freq_hz, clamped.freq_hz


def hub_inertia_view_data(params: Testbed, hub_inertia: float, mode: int, n_modes: int = 4,
                          n_points: int = 201) -> HubInertiaView:
    """Compute the chapter-2 view: mode ``mode``'s shape and frequency at ``hub_inertia``."""
    if not 1 <= mode <= n_modes:
        raise ValueError(f"mode = {mode!r}: choose a flexible mode from 1 to {n_modes}")
    x, pinned, clamped, pinned_hz, clamped_hz = _limit_shapes(params, n_modes, n_points)
    m = modes(params.replace(hub_inertia=float(hub_inertia)), n_modes, "unit_tip")
    return HubInertiaView(x=x, shape=m.shape(x)[mode], pinned_shape=pinned[mode],
                          clamped_shape=clamped[mode], freq_hz=float(m.freq_hz[mode]),
                          pinned_hz=float(pinned_hz[mode]), clamped_hz=float(clamped_hz[mode]),
                          hub_inertia=float(hub_inertia), mode=mode)


class HubInertiaExplorer:
    """Chapter 2: a log-scale hub-inertia slider and a mode selector.

    Left: the selected mode's shape (tip-normalised) with the pinned-free and clamped-free
    shapes dashed. Right: the first four frequencies against hub inertia, the current value
    marked. Use ``display(explorer.widget)``; :meth:`update` is what the controls call.
    """

    def __init__(self, params: Testbed, n_modes: int = 4):
        import ipywidgets as w

        self.params, self.n_modes = params, n_modes
        lo, hi = HUB_INERTIA_RANGE
        self.sweep = hub_inertia_sweep(params, np.logspace(np.log10(lo), np.log10(hi), 181),
                                       n_modes)
        self.fig, (self.ax_shape, self.ax_freq) = widget_figure((8.6, 3.5), ncols=2)
        ax = self.ax_shape
        (self.line_pinned,) = ax.plot([], [], ls=":", color="0.35", label="pinned-free limit")
        (self.line_clamped,) = ax.plot([], [], ls="--", color="0.35", label="clamped-free limit")
        (self.line_shape,) = ax.plot([], [], lw=2.2, label="this hub inertia")
        ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
        ax.set_xlim(0.0, params.length)
        ax.set_ylim(-1.6, 1.6)
        ax.set_xlabel("distance from the hub $x$ (m)")
        ax.set_ylabel(r"$\phi_i(x)/\phi_i(L)$")
        ax.legend(loc="lower left")
        self.freq_artists = figures.plot_frequency_sweep(self.sweep, self.ax_freq,
                                                         modes=range(1, n_modes + 1),
                                                         marker_inertia=params.hub_inertia)
        (self.point,) = self.ax_freq.plot([], [], "o", color="0.1", ms=6, zorder=5)
        self.ax_freq.set_title("frequencies between the two limits")
        self.ax_freq.legend(loc="upper right", fontsize=7)

        self.slider = w.FloatLogSlider(value=params.hub_inertia, base=10, min=np.log10(lo),
                                       max=np.log10(hi), step=0.02,
                                       description="hub inertia",
                                       readout_format=".2e", continuous_update=True,
                                       layout=w.Layout(width="480px"))
        self.mode_buttons = w.ToggleButtons(options=[(str(i), i) for i in range(1, n_modes + 1)],
                                            value=1, description="mode",
                                            style={"button_width": "40px"})
        self.readout = w.HTML()
        self.slider.observe(self._on_change, names="value")
        self.mode_buttons.observe(self._on_change, names="value")
        self.widget = w.VBox([w.HBox([self.slider, w.HTML("kg m²")]), self.mode_buttons,
                              self.readout, self.fig.canvas])
        self.update(params.hub_inertia, 1)

    def _on_change(self, _change=None) -> None:
        self.update(self.slider.value, self.mode_buttons.value)

    def update(self, hub_inertia: float, mode: int) -> HubInertiaView:
        """Show ``mode`` at ``hub_inertia`` [kg·m²]; returns the data shown."""
        view = hub_inertia_view_data(self.params, hub_inertia, mode, self.n_modes)
        colour = figures.MODE_COLOURS[mode]
        self.line_shape.set_data(view.x, view.shape)
        self.line_shape.set_color(colour)
        self.line_pinned.set_data(view.x, view.pinned_shape)
        self.line_clamped.set_data(view.x, view.clamped_shape)
        self.ax_shape.set_title(f"mode {mode}: {view.freq_hz:.2f} Hz "
                                f"(pinned {view.pinned_hz:.2f}, clamped {view.clamped_hz:.2f})")
        self.freq_artists["marker"].set_xdata([hub_inertia, hub_inertia])
        self.point.set_data([hub_inertia], [view.freq_hz])
        where = (view.freq_hz - view.clamped_hz) / (view.pinned_hz - view.clamped_hz)
        self.readout.value = (f"I<sub>h</sub> = {hub_inertia:.3g} kg m², I<sub>h</sub>/(ρL³/3) "
                              f"= {hub_inertia / self.params.beam_inertia:.3g}: mode {mode} "
                              f"at {view.freq_hz:.3f} Hz, {where:.0%} of the way from the "
                              "clamped-free to the pinned-free frequency")
        self.fig.canvas.draw_idle()
        self.view = view
        return view
