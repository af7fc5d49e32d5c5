"""Chapter 1's exploration: the beam's material, thickness and length (thesis §1.2, Table 1.1).

:func:`material_view_data` computes, for one material of Table 1.1 and one beam geometry, the
eq. 1.1 frequency bands of modes 1–4 (pinned-free to clamped-free), the frequencies with the
thesis's hub, the beam's mass and a gravity-sag proxy; :class:`MaterialExplorer` shows them
with a material dropdown and thickness/length sliders, updating one figure in place.

:func:`draw_testbed_diagram` draws the chapter's static block diagram of the testbed (after
the thesis's Fig. 3.2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch, Rectangle

from .. import figures
from .. import materials as mat
from ..params import Testbed
from ..plant import gain_chain
from . import widget_figure

__all__ = ["TARGET_FREQ_HZ", "THICKNESS_RANGE_M", "LENGTH_RANGE_M", "FREQ_AXIS_HZ",
           "MaterialView", "material_view_data", "MaterialExplorer", "draw_testbed_diagram"]

#: The thesis's target for the fourth frequency, "close to 50 Hz" (§1.2) [Hz].
TARGET_FREQ_HZ = 50.0
#: Thickness slider range [m]: 0.4–10 mm, log scale (the thesis's 1/16 in on the grid).
THICKNESS_RANGE_M = (0.4e-3, 10.0e-3)
#: Length slider range [m].
LENGTH_RANGE_M = (0.5, 2.0)
#: The explorer's (fixed, log) frequency axis [Hz]: the whole slider range fits.
FREQ_AXIS_HZ = (0.02, 3000.0)

_THICKNESS_STEP = 0.01      # log10 step of the thickness slider
_LENGTH_STEP = 0.002        # m; 1.098 m lies on this grid


@dataclass(frozen=True)
class MaterialView:
    """What the chapter-1 explorer shows for one material and beam geometry (SI units)."""

    material: mat.Material
    thickness_m: float
    length_m: float
    depth_m: float
    hub_inertia: float          # kg m², kept from the thesis testbed
    pinned_hz: np.ndarray       # eq. 1.1, I_h = 0, modes 1..n
    clamped_hz: np.ndarray      # eq. 1.1, I_h → ∞
    hub_hz: np.ndarray          # eqs 3.7–3.8 with the hub inertia
    mass_kg: float
    beam_inertia: float         # ρL³/3 about the hub axis [kg m²]
    sag_m: float                # self-weight tip sag proxy (materials.self_weight_sag_m)

    @property
    def n_modes(self) -> int:
        return len(self.hub_hz)


def material_view_data(params: Testbed, material_key, thickness_m: float, length_m: float,
                       n_modes: int = 4) -> MaterialView:
    """Compute the chapter-1 view; ``ValueError`` (naming the parameter) for bad input.

    Parameters
    ----------
    params : Testbed
        The testbed whose depth and hub inertia are kept (the thesis's).
    material_key : str or Material
        A row of Table 1.1.
    thickness_m, length_m : float
        The beam's thickness in the bending direction and its length [m].
    """
    band = mat.frequency_band_hz(material_key, thickness_m, length_m, n_modes)
    beam = mat.beam_testbed(material_key, thickness_m, length_m, params)
    hub_hz = mat.hub_frequencies_hz(material_key, thickness_m, length_m, base=params,
                                    n_modes=n_modes)
    return MaterialView(
        material=mat.material(material_key), thickness_m=float(thickness_m),
        length_m=float(length_m), depth_m=beam.depth, hub_inertia=beam.hub_inertia,
        pinned_hz=band.pinned_hz, clamped_hz=band.clamped_hz, hub_hz=hub_hz,
        mass_kg=mat.beam_mass_kg(material_key, thickness_m, length_m, beam.depth),
        beam_inertia=beam.beam_inertia,
        sag_m=mat.self_weight_sag_m(material_key, length_m, beam.depth))


class MaterialExplorer:
    """Chapter 1: a material dropdown and log-thickness / length sliders.

    Left: for modes 1–4 the band between the clamped-free (bottom) and pinned-free (top)
    frequencies of eq. 1.1, with a diamond at the frequency the thesis hub gives, the thesis
    beam's bands outlined for comparison, the 50 Hz target of §1.2 and the Nyquist frequency
    of the 500 Hz loop. Right: the beam's mass and sag proxy relative to the thesis beam.
    Use ``display(explorer.widget)``; :meth:`update` is what the controls call.
    """

    def __init__(self, params: Testbed, n_modes: int = 4):
        import ipywidgets as w

        self.params, self.n_modes = params, n_modes
        self.reference = material_view_data(params, "aluminium_6061", params.thickness,
                                            params.length, n_modes)
        self.fig, (self.ax, self.ax_bar) = widget_figure(
            (8.8, 4.6), ncols=2, gridspec_kw={"width_ratios": [2.4, 1.0]})
        self._build_bands()
        self._build_bars()

        keys = mat.material_keys()
        self.material_menu = w.Dropdown(options=[(mat.material(k).name, k) for k in keys],
                                        value="aluminium_6061", description="material")
        e0 = math.log10(params.thickness * 1e3)
        lo = e0 - _THICKNESS_STEP * round((e0 - math.log10(THICKNESS_RANGE_M[0] * 1e3))
                                          / _THICKNESS_STEP)
        hi = e0 + _THICKNESS_STEP * round((math.log10(THICKNESS_RANGE_M[1] * 1e3) - e0)
                                          / _THICKNESS_STEP)
        self.thickness_slider = w.FloatLogSlider(
            value=params.thickness * 1e3, base=10, min=lo, max=hi, step=_THICKNESS_STEP,
            description="thickness", readout_format=".3g", continuous_update=True,
            layout=w.Layout(width="420px"))
        self.length_slider = w.FloatSlider(
            value=params.length, min=LENGTH_RANGE_M[0], max=LENGTH_RANGE_M[1],
            step=_LENGTH_STEP, description="length", readout_format=".3f",
            continuous_update=True, layout=w.Layout(width="420px"))
        self.reset_button = w.Button(description="thesis beam", icon="undo",
                                     tooltip="back to the thesis's aluminium beam")
        self.readout = w.HTML()
        for control in (self.material_menu, self.thickness_slider, self.length_slider):
            control.observe(self._on_change, names="value")
        self.reset_button.on_click(self._on_reset)
        self.widget = w.VBox([
            w.HBox([self.material_menu, self.reset_button]),
            w.HBox([self.thickness_slider, w.HTML("mm (log scale)")]),
            w.HBox([self.length_slider, w.HTML("m")]),
            self.readout, self.fig.canvas])
        self.update("aluminium_6061", params.thickness, params.length)

    # --- figure ------------------------------------------------------------------------
    def _build_bands(self) -> None:
        ax, ref, n = self.ax, self.reference, self.n_modes
        half = 0.28
        self.bands, self.ref_bands = [], []
        for i in range(1, n + 1):
            colour = figures.MODE_COLOURS[i % len(figures.MODE_COLOURS)]
            band = Rectangle((i - half, 1.0), 2 * half, 1.0, facecolor=colour, alpha=0.28,
                             edgecolor=colour, lw=1.2, zorder=2)
            ax.add_patch(band)
            self.bands.append(band)
            outline = Rectangle((i - half - 0.04, ref.clamped_hz[i - 1]), 2 * half + 0.08,
                                ref.pinned_hz[i - 1] - ref.clamped_hz[i - 1], fill=False,
                                edgecolor="0.25", lw=0.9, ls=(0, (3, 2)), zorder=3)
            ax.add_patch(outline)
            self.ref_bands.append(outline)
        x = np.arange(1, n + 1)
        (self.line_pinned,) = ax.plot(x, np.ones(n), ls="none", marker="_", ms=22, mew=1.6,
                                      color="0.15", zorder=4)
        (self.line_clamped,) = ax.plot(x, np.ones(n), ls="none", marker="_", ms=22, mew=1.6,
                                       color="0.15", zorder=4)
        (self.line_hub,) = ax.plot(x, np.ones(n), ls="none", marker="D", ms=6.5, color="0.1",
                                   mfc="white", mew=1.5, zorder=5)
        self.hub_labels = [ax.text(i + half + 0.1, 1.0, "", va="center", ha="left",
                                   fontsize=8, color="0.1", zorder=6) for i in x]
        self.target_line = ax.axhline(TARGET_FREQ_HZ, color="#b3261e", ls="--", lw=1.1,
                                      zorder=1)
        nyquist = (self.params.sample_rate_hz or 500.0) / 2
        self.nyquist_line = ax.axhline(nyquist, color="0.45", ls=":", lw=1.1, zorder=1)
        ax.set_yscale("log")
        ax.set_ylim(*FREQ_AXIS_HZ)
        ax.set_xlim(0.4, n + 0.9)
        ax.set_xticks(x, [f"mode {i}" for i in x])
        ax.grid(axis="x", visible=False)
        ax.set_ylabel("natural frequency (Hz)")
        handles = [
            Rectangle((0, 0), 1, 1, facecolor="0.6", alpha=0.4, edgecolor="0.4"),
            self.line_hub,
            Rectangle((0, 0), 1, 1, fill=False, edgecolor="0.25", ls=(0, (3, 2))),
            self.target_line, self.nyquist_line]
        labels = ["clamped-free to pinned-free (eq. 1.1)", "with the thesis hub (eq. 3.7)",
                  "thesis beam (Al, 1.59 mm, 1.098 m)",
                  f"{TARGET_FREQ_HZ:.0f} Hz: §1.2's target for mode 4",
                  f"{nyquist:.0f} Hz: Nyquist of the {2 * nyquist:.0f} Hz loop"]
        self.fig.legend(handles, labels, loc="outside lower center", ncols=3, fontsize=8)
        self.error_text = ax.text(0.5, 0.5, "", transform=ax.transAxes, ha="center",
                                  va="center", fontsize=9, color="#b3261e", wrap=True,
                                  bbox={"boxstyle": "round", "fc": "#fdecea", "ec": "#b3261e"},
                                  visible=False, zorder=10)

    def _build_bars(self) -> None:
        ax = self.ax_bar
        ref = self.reference
        self.bar_names = ("beam mass", "sag proxy")
        self.bar_refs = (ref.mass_kg, ref.sag_m)
        self.bar_lines, self.bar_labels = [], []
        for y, colour in ((1, "#1f5fa8"), (0, "#d68910")):
            (line,) = ax.plot([1.0, 1.0], [y, y], color=colour, lw=5, solid_capstyle="butt",
                              marker="o", markevery=[1], ms=9, zorder=3)
            self.bar_lines.append(line)
            self.bar_labels.append(ax.text(1.0, y + 0.3, "", va="center", ha="center",
                                           fontsize=8))
        ax.axvline(1.0, color="0.25", ls=(0, (3, 2)), lw=0.9)
        ax.set_xscale("log")
        ax.set_xlim(0.01, 100.0)
        ax.set_xticks([0.01, 0.1, 1, 10, 100], ["×0.01", "×0.1", "×1", "×10", "×100"])
        ax.set_ylim(-0.6, 1.7)
        ax.set_yticks([1, 0], list(self.bar_names))
        ax.grid(axis="y", visible=False)
        ax.set_xlabel("relative to the thesis beam")
        ax.set_title("mass and gravity sag")

    # --- controls ----------------------------------------------------------------------
    def _on_change(self, _change=None) -> None:
        self.update(self.material_menu.value, self.thickness_slider.value * 1e-3,
                    self.length_slider.value)

    def _on_reset(self, _button=None) -> None:
        # Setting the three controls fires _on_change for each; the last one shows the beam.
        self.material_menu.value = "aluminium_6061"
        self.thickness_slider.value = self.params.thickness * 1e3
        self.length_slider.value = self.params.length
        self._on_change()

    def update(self, material_key, thickness_m: float, length_m: float) -> MaterialView | None:
        """Show ``material_key`` at ``thickness_m`` and ``length_m`` [m]; returns the data shown.

        An invalid position does not raise: the figure says what is wrong and hides the bands
        (the return value is then ``None``).
        """
        try:
            view = material_view_data(self.params, material_key, thickness_m, length_m,
                                      self.n_modes)
        except ValueError as exc:
            self._show_error(str(exc))
            return None
        self.error_text.set_visible(False)
        for i, band in enumerate(self.bands):
            band.set_visible(True)
            band.set_y(view.clamped_hz[i])
            band.set_height(view.pinned_hz[i] - view.clamped_hz[i])
        x = np.arange(1, self.n_modes + 1)
        for line, y in ((self.line_pinned, view.pinned_hz), (self.line_clamped, view.clamped_hz),
                        (self.line_hub, view.hub_hz)):
            line.set_data(x, y)
            line.set_visible(True)
        for i, label in enumerate(self.hub_labels):
            label.set_position((label.get_position()[0], view.hub_hz[i]))
            label.set_text(_hz(view.hub_hz[i]))
        self.ax.set_title(f"{view.material.name}: w = {view.thickness_m * 1e3:.3g} mm, "
                          f"L = {view.length_m:.3f} m")
        for line, label, value, ref, text in zip(
                self.bar_lines, self.bar_labels, (view.mass_kg, view.sag_m), self.bar_refs,
                (f"{view.mass_kg:.3g} kg", _length_text(view.sag_m))):
            ratio = value / ref
            y = line.get_ydata()[0]
            line.set_data([1.0, ratio], [y, y])
            line.set_visible(True)
            label.set_position((min(max(ratio, 0.03), 30.0), y + 0.3))
            label.set_text(f"{text} (×{ratio:.2g})")
        f4 = view.hub_hz[min(3, view.n_modes - 1)]
        n4 = min(4, view.n_modes)
        self.readout.value = (
            f"mode {n4} with the thesis hub: <b>{f4:.1f} Hz</b> (band "
            f"{view.clamped_hz[n4 - 1]:.1f}–{view.pinned_hz[n4 - 1]:.1f} Hz; target "
            f"{TARGET_FREQ_HZ:.0f} Hz) · mode 1: {view.hub_hz[0]:.2f} Hz · mass "
            f"{view.mass_kg:.3g} kg · hub/beam inertia I<sub>h</sub>/(ρL³/3) = "
            f"{view.hub_inertia / view.beam_inertia:.3g} · sag proxy {view.sag_m * 1e6:.3g} µm")
        self.fig.canvas.draw_idle()
        self.view = view
        return view

    def _show_error(self, message: str) -> None:
        for artist in (*self.bands, self.line_pinned, self.line_clamped, self.line_hub,
                       *self.bar_lines):
            artist.set_visible(False)
        for label in (*self.hub_labels, *self.bar_labels):
            label.set_text("")
        self.ax.set_title("no beam to show")
        self.error_text.set_text("cannot show this beam:\n" + message)
        self.error_text.set_visible(True)
        self.readout.value = f'<span style="color:#b3261e">cannot show this beam: {message}</span>'
        self.fig.canvas.draw_idle()
        self.view = None


def _hz(f: float) -> str:
    return f"{f:#.3g} Hz" if f < 100 else f"{f:.0f} Hz"


def _length_text(x_m: float) -> str:
    return f"{x_m * 1e6:.3g} µm" if x_m < 1e-3 else f"{x_m * 1e3:.3g} mm"


# --- static block diagram (thesis Fig. 3.2) -------------------------------------------------

def _box(ax, x, y, w, h, title, detail="", colour="#eef3fa", edge="#1f5fa8", gap=0.06):
    ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.02,rounding_size=0.08",
                                fc=colour, ec=edge, lw=1.2, zorder=2))
    ax.text(x + w / 2, y + h / 2 + (gap if detail else 0), title, ha="center",
            va="bottom" if detail else "center", fontsize=9, weight="bold", zorder=3)
    if detail:
        ax.text(x + w / 2, y + h / 2 - gap, detail, ha="center", va="top", fontsize=8,
                zorder=3)


def _arrow(ax, start, end, label="", where="above", **kw):
    ax.add_patch(FancyArrowPatch(start, end, arrowstyle="-|>", mutation_scale=11, lw=1.1,
                                 color="0.15", zorder=1, shrinkA=0, shrinkB=0, **kw))
    if label:
        mx, my = (start[0] + end[0]) / 2, (start[1] + end[1]) / 2
        dy = {"above": 0.14, "below": -0.14}.get(where, 0.0)
        dx = {"right": 0.08, "left": -0.08}.get(where, 0.0)
        ha = {"right": "left", "left": "right"}.get(where, "center")
        ax.text(mx + dx, my + dy, label, ha=ha, va="center", fontsize=7.5, color="0.15")


def draw_testbed_diagram(ax, params: Testbed) -> None:
    """Block diagram of the testbed's signal loop (after thesis Fig. 3.2) on ``ax``.

    The gains written in the blocks are read from ``params`` (eqs 3.19, 3.24, 3.59–3.64).
    """
    chain = gain_chain(params)
    rate = params.sample_rate_hz
    ax.set_xlim(0, 10.9)
    ax.set_ylim(-0.35, 4.75)
    ax.set_axis_off()
    # The computer side: real-time computer with the D/A and A/D cards (dashed frame).
    ax.add_patch(FancyBboxPatch((0.05, 0.05), 4.15, 4.5, boxstyle="round,pad=0.02",
                                fc="none", ec="0.55", lw=1.0, ls=(0, (4, 3)), zorder=0))
    ax.text(0.15, 4.4, "computer with D/A and A/D cards (VMEbus)", fontsize=7.5, color="0.35",
            va="center")
    _box(ax, 0.2, 0.35, 1.55, 3.75, "control\nalgorithm",
         f"Transputers,\n{rate:.0f} Hz loop,\nsignals in\nAD units", colour="#f4f4f4",
         edge="0.3", gap=0.12)
    row = {"cmd": 3.45, "hub": 2.1, "gauge": 0.75}
    h = 0.8
    x_mid, w_mid = 4.75, 2.2
    x_beam, w_beam = 7.85, 2.95
    _box(ax, 2.35, row["cmd"] - h / 2, 1.6, h, "12-bit D/A",
         f"$k_{{da}}$ = {chain.da_gain_v * 1e3:.2f} mV/AD")
    _box(ax, 2.35, row["hub"] - h / 2, 1.6, h, "12-bit A/D",
         f"$k_{{ad}}$ = {chain.ad_gain_per_v:.1f} AD/V")
    _box(ax, 2.35, row["gauge"] - h / 2, 1.6, h, "12-bit A/D",
         f"$k_{{ad}}$ = {chain.ad_gain_per_v:.1f} AD/V")
    _box(ax, x_mid, row["cmd"] - h / 2, w_mid, h, "amplifier + DC motor",
         f"$k_ak_m$ ≈ {chain.amp_motor_gain_nm_per_v:.3f} N m/V", colour="#fdf3e6",
         edge="#d68910")
    _box(ax, x_mid, row["hub"] - h / 2, w_mid, h, "potentiometer",
         f"$k_p$ = {chain.pot_gain_v_per_rad:.3f} V/rad", colour="#fdf3e6", edge="#d68910")
    _box(ax, x_mid, row["gauge"] - h / 2, w_mid, h, "signal conditioner",
         f"$k_{{ssc}}$ = {chain.conditioner_gain:.0f}", colour="#fdf3e6", edge="#d68910")
    _box(ax, x_beam, 1.65, w_beam, 2.2, "flexible beam\n& hub",
         f"{params.thickness * 1e3:.2f} mm × {params.depth * 1e3:.0f} mm × "
         f"{params.length:.3f} m\n$I_h$ = {params.hub_inertia:.3g} kg m²",
         colour="#eaf5ee", edge="#2e8b57")
    _box(ax, x_beam, row["gauge"] - h / 2, w_beam, h, "strain-gauge bridges",
         f"$|k_s|$ = {abs(chain.strain_gauge_gain_v_m) * 1e3:.3f} mV m", colour="#fdf3e6",
         edge="#d68910")
    # Signals.
    right = x_mid + w_mid
    _arrow(ax, (1.75, row["cmd"]), (2.35, row["cmd"]), "$u$", "above")
    _arrow(ax, (3.95, row["cmd"]), (x_mid, row["cmd"]), "$V_m$", "above")
    _arrow(ax, (right, row["cmd"]), (x_beam, row["cmd"]), r"torque $\tau$", "above")
    _arrow(ax, (x_beam, row["hub"]), (right, row["hub"]), r"angle $\psi$", "above")
    _arrow(ax, (x_mid, row["hub"]), (3.95, row["hub"]), r"$V_\psi$", "above")
    _arrow(ax, (2.35, row["hub"]), (1.75, row["hub"]), "$y_h$", "above")
    _arrow(ax, (x_beam + w_beam / 2, 1.65), (x_beam + w_beam / 2, row["gauge"] + h / 2),
           "curvature $w''(x_j)$", "right")
    _arrow(ax, (x_beam, row["gauge"]), (right, row["gauge"]), "$V_{sg}$", "above")
    _arrow(ax, (x_mid, row["gauge"]), (3.95, row["gauge"]), "", "above")
    _arrow(ax, (2.35, row["gauge"]), (1.75, row["gauge"]), "$y_{sg}$", "above")
    ax.text(5.45, -0.2, "linear model: quantisation $f_Q(x) = x$; at low frequency the amplifier "
            "lag $T_{am}(s) \\approx 1$ and the conditioner $T_{ssc}(s) \\approx k_{ssc}$",
            ha="center", va="center", fontsize=7.5, color="0.3", style="italic")
