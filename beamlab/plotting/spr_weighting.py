"""Chapter 6's figures: the SPR second loop's damping, its synthesized output, its weights.

Each function draws what the chapter computed (damping ratios, phase curves, damping ratios
over a weight scan) and returns its artists; none computes a design.
"""
from __future__ import annotations

import numpy as np
from matplotlib.ticker import NullFormatter

from ..figures import MODE_COLOURS, new_figure
from ..figure_cache import stored_figure

__all__ = ["DAMPING_BAR_COLOURS", "table4_2_damping_plot", "spr_output_phase_plot",
           "weight_sensitivity_plot"]

#: Bar colours of the damping comparison: open loop, PD, PD + SPR.
DAMPING_BAR_COLOURS = ("#bdbdbd", "#7f7f7f", "#1f5fa8")


def _check_same_length(name, values, n, unit="1"):
    if len(values) != n:
        raise ValueError(f"{name} has {len(values)} values ({unit}), one per mode ({n}) expected")


@stored_figure
def table4_2_damping_plot(damping, published_pd, published_spr, ax=None, *, modes=(1, 2, 3, 4, 5),
                          colours=DAMPING_BAR_COLOURS, design_modes=3):
    """Bars of the computed damping ratios per mode against Table 4.2's printed ones.

    Recreates the chapter's comparison with Table 4.2 of the thesis (PD and PD + SPR columns).

    Parameters
    ----------
    damping : dict of str to sequence of float
        Label → damping ratio ζ (dimensionless) of each mode in ``modes``, one bar group per
        entry (in order: open loop, PD, PD + SPR).
    published_pd, published_spr : sequence of float
        Table 4.2's ζ per mode in ``modes`` (PD, PD + SPR columns).
    ax : matplotlib Axes, optional
        Drawn on a new figure (7.0 × 3.8 in) when None.
    modes : sequence of int
        The mode numbers on the x axis.
    colours : sequence of str
        One colour per entry of ``damping``.
    design_modes : int
        Modes above this number are shaded as "not in the design model".

    Returns
    -------
    dict
        ``"figure"``: the Figure drawn on;
        ``"bars"``: the BarContainers (one per entry of ``damping``), ``"published"``: the two
        Line2D of Table 4.2's values, ``"legend"``: the figure legend.

    Raises
    ------
    ValueError
        If a sequence does not have one value per mode, or there are more entries than colours.
    """
    modes = np.asarray(modes)
    if len(damping) > len(colours):
        raise ValueError(f"damping has {len(damping)} entries but colours only {len(colours)}")
    for name, vals in (("published_pd", published_pd), ("published_spr", published_spr),
                       *damping.items()):
        _check_same_length(name, vals, len(modes))
    if ax is None:
        _, ax = new_figure(figsize=(7.0, 3.8))
    n = len(damping)
    bars = [ax.bar(modes + (k - (n - 1) / 2) * 0.26, list(zeta), width=0.24, color=colour,
                   label=label)
            for k, ((label, zeta), colour) in enumerate(zip(damping.items(), colours))]
    published = [
        *ax.plot(modes, list(published_pd), "o", mfc="white", mec="k", ms=5,
                 label="thesis Table 4.2, PD"),
        *ax.plot(modes + 0.26, list(published_spr), "kx", ms=7,
                 label="thesis Table 4.2, PD + SPR"),
    ]
    ax.axvspan(design_modes + 0.5, modes[-1] + 0.6, color="0.85", alpha=0.5, zorder=-1)
    ax.text((design_modes + 1 + modes[-1]) / 2, 0.55, "not in the\ndesign model", ha="center",
            va="center", fontsize=9)
    ax.set_yscale("log"); ax.set_ylim(8e-4, 1.5); ax.set_xlim(modes[0] - 0.5, modes[-1] + 0.6)
    ax.set_xticks(modes, [f"mode {i}" for i in modes])
    ax.set_ylabel("damping ratio ζ")
    ax.set_title("The SPR loop doubles the damping of modes 2 and 3 (Table 4.2)")
    legend = ax.figure.legend(loc="outside lower center", ncols=3, fontsize=8)
    return {"figure": ax.figure, "bars": bars, "published": published, "legend": legend}


@stored_figure
def spr_output_phase_plot(freq_hz, phase_design_deg, phase_full_deg, axes=None, *,
                          close_up_hz=(34.0, 37.0), close_up_deg=(-97, -78),
                          close_up_title="close-up at mode 4 (35.4 Hz)"):
    """Phase of the synthesized output r → C_spr x, on the design model and on the 5-mode plant.

    The positive-real band ±90° (the SPR condition, eqs 4.40–4.42 of the thesis) is shaded; the
    right panel is a close-up at mode 4.

    Parameters
    ----------
    freq_hz : array of float
        Frequencies (Hz), increasing.
    phase_design_deg, phase_full_deg : array of float
        Unwrapped phase (deg) on the design model (modes 0–3) and on the 5-mode Σ_pd.
    axes : two matplotlib Axes, optional
        Drawn on a new 1 × 2 figure (8.0 × 3.2 in, widths 2.2 : 1) when None.
    close_up_hz, close_up_deg : (float, float)
        Limits of the close-up panel (Hz, deg).
    close_up_title : str
        Title of the close-up panel.

    Returns
    -------
    dict
        ``"figure"``: the Figure drawn on;
        ``"full"``, ``"design"``: the Line2D per panel (left, right), ``"band"``: the two
        shaded ±90° spans.

    Raises
    ------
    ValueError
        If the phase arrays do not match ``freq_hz`` in length.
    """
    freq_hz = np.asarray(freq_hz, float)
    for name, ph in (("phase_design_deg", phase_design_deg), ("phase_full_deg", phase_full_deg)):
        if np.shape(ph) != freq_hz.shape:
            raise ValueError(f"{name} has shape {np.shape(ph)} (deg), freq_hz {freq_hz.shape} (Hz)")
    if axes is None:
        _, axes = new_figure(1, 2, figsize=(8.0, 3.2), width_ratios=(2.2, 1))
    out = {"figure": np.ravel(axes)[0].figure, "full": [], "design": [], "band": []}
    for ax, xlim, ylim, ticks in zip(axes, ((0.1, 1000.0), close_up_hz), ((-120, 120), close_up_deg),
                                     ([-90, 0, 90], [-95, -90, -85, -80])):
        out["band"].append(ax.axhspan(-90, 90, color="#2e8b57", alpha=0.12,
                                      label="±90°: positive real"))
        out["full"] += ax.plot(freq_hz, phase_full_deg, color="k", label="on the 5-mode Σ_pd")
        out["design"] += ax.plot(freq_hz, phase_design_deg, color="#1f5fa8", ls="--",
                                 label="on the design model (modes 0–3)")
        ax.set_xlim(*xlim); ax.set_ylim(*ylim); ax.set_yticks(ticks)
        ax.set_xlabel("frequency (Hz)")
    axes[0].set_xscale("log"); axes[0].set_ylabel("phase of r → C_spr x (deg)")
    axes[0].set_title("Synthesized output, coupled design")
    axes[1].set_title(close_up_title)
    axes[0].legend(loc="lower left", fontsize=8)
    return out


#: Line style and marker per mode in :func:`weight_sensitivity_plot` (curves that coincide stay
#: distinguishable).
_SWEEP_STYLE = {1: ("-", "o"), 2: ("--", "s"), 3: (":", "D"), 4: ("-.", "^"), 5: ("-", "v")}


@stored_figure
def weight_sensitivity_plot(factors, ratios, axes=None):
    """Damping ratio of each design mode, relative to Table 4.3's design, as its weight is scaled.

    Parameters
    ----------
    factors : array of float
        Factors on one relative weight α_i (Table 4.3's value = 1), dimensionless.
    ratios : dict of str to dict of int to array of float
        Design name ("coupled", "decoupled") → mode i → ζ_i / ζ_i(Table 4.3) at each factor
        (NaN where the mode is not found).
    axes : matplotlib Axes, one per design, optional
        Drawn on a new 1 × n figure (8.0 × 3.2 in, shared y) when None.

    Returns
    -------
    dict
        ``"figure"``: the Figure drawn on; ``"lines"``: design name → one Line2D per mode.

    Raises
    ------
    ValueError
        If a ratio array does not match ``factors`` in length, or ``axes`` are too few.
    """
    factors = np.asarray(factors, float)
    if axes is None:
        _, axes = new_figure(1, len(ratios), figsize=(8.0, 3.2), sharey=True)
    axes = np.ravel(axes)
    if len(axes) < len(ratios):
        raise ValueError(f"{len(ratios)} designs need as many axes, got {len(axes)}")
    out = {"figure": axes[0].figure, "lines": {}}
    for ax, (design, per_mode) in zip(axes, ratios.items()):
        lines = out["lines"][design] = []
        for i, ratio in per_mode.items():
            if np.shape(ratio) != factors.shape:
                raise ValueError(f"ratios[{design!r}][{i}] has shape {np.shape(ratio)}, "
                                 f"factors {factors.shape} (dimensionless)")
            # ζ₂ and ζ₃ of the coupled design lie on top of each other (both elasticities
            # ≈ 0.5): a dash and a marker of their own keep every mode's curve readable.
            dash, marker = _SWEEP_STYLE.get(i, ("-", None))
            lines += ax.plot(factors, ratio, color=MODE_COLOURS[i], linestyle=dash,
                             marker=marker, markevery=(i % 3, 3), markersize=4.5,
                             markerfacecolor="white", linewidth=1.6,
                             label=f"ζ{i} when α{i} is scaled")
        ax.set_xscale("log"); ax.set_yscale("log")
        ax.set_yticks([0.5, 1, 2, 5], ["0.5", "1", "2", "5"], minor=False)
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("factor on the weight (Table 4.3 = 1)")
        ax.set_title(f"{design} design")
    axes[0].set_ylabel("damping ratio / Table 4.3 design's")
    axes[-1].legend(loc="upper left", fontsize=8)
    return out
