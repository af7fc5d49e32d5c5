"""Plotting helpers with one textbook look. Each takes ``ax=`` and returns its artists.

Computing lives elsewhere (:mod:`beamlab.beam`, :mod:`beamlab.plant`); these functions only
draw what they are given, so interactive views can update the returned artists in place.
"""
from __future__ import annotations

from contextlib import contextmanager

import matplotlib as mpl
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

from .beam import Modes
from .params import Testbed

__all__ = ["STYLE", "use_style", "style", "new_figure", "plot_mode_shapes",
           "plot_mode_shape_grid", "draw_testbed_diagram",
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
    """Apply :data:`STYLE` for the rest of the session (call once at a notebook's top)."""
    mpl.rcParams.update(STYLE)


@contextmanager
def style():
    """Apply :data:`STYLE` within a ``with`` block only."""
    with mpl.rc_context(STYLE):
        yield


def new_figure(nrows: int = 1, ncols: int = 1, *, figsize=(6.4, 3.6), **kwargs):
    """A figure not registered with pyplot (no global state), and its axes."""
    with mpl.rc_context(STYLE):
        fig = Figure(figsize=figsize, layout="constrained")
        axes = fig.subplots(nrows, ncols, **kwargs)
    return fig, axes


def _mode_label(i: int, m: Modes) -> str:
    if i == 0:
        return "rigid body (0)"
    return f"mode {i}: {m.freq_hz[i]:.2f} Hz"


def plot_mode_shapes(m: Modes, ax: Axes, modes=(0, 1, 2, 3), n_points: int = 301,
                     derivative: int = 0, **line_kw) -> list:
    """Draw mode shapes φ_i(x) (or a derivative) along the beam; returns the Line2D list.

    Parameters
    ----------
    m : Modes
        From :func:`beamlab.modes`.
    ax : matplotlib Axes
    modes : sequence of int
        Mode numbers (0 = rigid body).
    derivative : int
        0 shapes, 1 slopes, 2 curvatures.
    """
    x = np.linspace(0.0, m.params.length, n_points)
    phi = m.shape(x, derivative)
    lines = []
    for i in modes:
        kw = {"color": MODE_COLOURS[i % len(MODE_COLOURS)], "label": _mode_label(i, m)}
        kw.update(line_kw)
        lines += ax.plot(x, phi[i], **kw)
    ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
    ax.set_xlabel("distance from the hub $x$ (m)")
    ylabel = {0: r"$\phi_i(x)$", 1: r"$\phi_i'(x)$", 2: r"$\phi_i''(x)$"}.get(derivative, "")
    ax.set_ylabel(ylabel + " (unit modal mass)")
    ax.set_xlim(0.0, m.params.length)
    return lines


def plot_mode_shape_grid(m: Modes, axes, modes=(0, 1, 2, 3)) -> list:
    """Fig. 3.3 of the thesis: one panel per mode, scaled so that a_i = 1."""
    lines = []
    for ax, i in zip(np.ravel(axes), modes):
        lines += plot_mode_shapes(m, ax, modes=(i,))
        ax.set_title("rigid-body mode" if i == 0 else
                     f"flexible mode {i} ({m.freq_hz[i]:.2f} Hz)")
    return lines


def figure_to_png(fig: Figure) -> bytes:
    """PNG bytes of a figure (for tests and static displays)."""
    from io import BytesIO
    buf = BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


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
    from .plant import gain_chain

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
