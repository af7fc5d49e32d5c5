"""The testbed's figures (chapter 1): the signal loop of thesis Fig. 3.2.

Compute and plot apart: the gains written in the blocks come from
:func:`beamlab.plant.gain_chain`; this module only draws the diagram on an axes and returns
what it drew.
"""
from __future__ import annotations

from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

from ..figures import new_figure
from ..params import Testbed
from ..plant import gain_chain
from ..figure_cache import stored_figure

__all__ = ["testbed_diagram_plot"]

#: The title chapter 1 gives the diagram.
DIAGRAM_TITLE = "The testbed's signal loop (after thesis Fig. 3.2)"


@stored_figure
def testbed_diagram_plot(params: Testbed, ax=None, *, title: str = DIAGRAM_TITLE,
                         figsize=(9.0, 4.1)) -> dict:
    """Block diagram of the testbed's signal loop (after thesis Fig. 3.2).

    Parameters
    ----------
    params : Testbed
        The testbed whose gain chain (eqs 3.19, 3.24, 3.59–3.64) is written in the blocks.
    ax : matplotlib Axes, optional
        Where to draw; a new figure from :func:`beamlab.figures.new_figure` when None.
    title : str, keyword-only
        The axes title.
    figsize : tuple of float, keyword-only
        Figure size in inches, used only when ``ax`` is None.

    Returns
    -------
    dict
        ``{"figure": Figure, "ax": Axes, "patches": list of Patch, "texts": list of Text,
        "title": Text}``: the boxes and arrows, the labels, and the title.

    Raises
    ------
    TypeError
        If ``params`` is not a :class:`beamlab.params.Testbed`.
    """
    if not isinstance(params, Testbed):
        raise TypeError(f"params must be a beamlab Testbed, got {type(params).__name__}")
    if ax is None:
        _, ax = new_figure(figsize=figsize)
    n_patches, n_texts = len(ax.patches), len(ax.texts)
    _draw_testbed_diagram(ax, params)
    title_text = ax.set_title(title)
    return {"figure": ax.figure, "ax": ax, "patches": list(ax.patches[n_patches:]),
            "texts": list(ax.texts[n_texts:]), "title": title_text}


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


def _draw_testbed_diagram(ax, params: Testbed) -> None:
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
