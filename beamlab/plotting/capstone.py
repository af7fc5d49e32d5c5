"""The capstone's figures (notebook ``08b_capstone_design``): a design's 45° step with the
hardware effects, its D/A command against the converter's range, and its modes' damping
against the PD law alone.

Each function draws a :class:`beamlab.capstone.CapstoneReport` (read by its attributes: the
runs ``response`` and ``linear_response``, ``mode_damping``, ``pd_mode_damping``, ...) and
returns its artists; none simulates or designs anything. A signal beyond its axis range (an
unstable loop, or the command the law asks for beyond the D/A's range) is clipped in the
drawing and the clipping is said in the panel.
"""
from __future__ import annotations

import math

import numpy as np

from . import figure_and_axes
from ..figure_cache import stored_figure

__all__ = ["COMMAND_RANGE_AD", "HUB_RANGE_DEG", "GAUGE_RANGE_AD", "capstone_plot",
           "capstone_damping_plot"]

#: The D/A's range [AD units], −2048 … 2047 (12 bits), drawn as a band.
COMMAND_RANGE_AD = (-2048.0, 2047.0)
#: The hub panel's range [deg]; beyond it a run is clipped in the drawing.
HUB_RANGE_DEG = (-45.0, 135.0)
#: The gauge panel's range [AD units] (the 12-bit A/D's).
GAUGE_RANGE_AD = (-2048.0, 2047.0)

_YOURS, _REF, _DEMAND = "#1f5fa8", "#888888", "#c0392b"


def _clipped(y, lo, hi):
    """``y`` clipped to [lo, hi] (non-finite values to NaN) and whether anything was."""
    y = np.asarray(y, float)
    beyond = ~np.isfinite(y) | (y < lo) | (y > hi)
    out = np.clip(np.where(np.isfinite(y), y, np.nan), lo, hi)
    return out, bool(beyond.any())


@stored_figure
def capstone_plot(report, axes=None, *, reference=None, label="your design",
                  reference_label="thesis design", title=None):
    """A design's 45° step with the hardware effects: hub angle, strain gauge #0 and the D/A
    command with the converter's ±2047 AD band.

    Parameters
    ----------
    report : CapstoneReport
        From :func:`beamlab.capstone.capstone_report`.
    axes : three matplotlib Axes, optional
        Drawn on a new 1 × 3 figure (13.0 × 3.8 in) when None.
    reference : CapstoneReport, optional
        A second design drawn in grey (e.g. the thesis's).
    label, reference_label : str, keyword-only
        Legend labels.
    title : str, optional
        The figure's title (default: the verdict-free description of the design).

    Returns
    -------
    dict of str to list
        ``"hub"``, ``"gauge0"``, ``"command"``: the lines (yours, then the reference's);
        ``"demand"``: the command the law asks for without the converters (dashed, if it
        leaves the range); ``"limits"``: the band and lines of the D/A's range and the 90 %
        line; ``"notes"``: the texts saying what was clipped.
    """
    fig, axes = figure_and_axes(axes, 1, 3, figsize=(13.0, 3.8))
    out = {"hub": [], "gauge0": [], "command": [], "demand": [], "limits": [], "notes": []}
    runs = [(report, label, _YOURS, 1.6)]
    if reference is not None:
        runs.insert(0, (reference, reference_label, _REF, 1.1))
    clipped = {0: False, 1: False, 2: False}
    for rep, lab, colour, lw in runs:
        r = rep.response
        for k, (key, y, (lo, hi)) in enumerate((("hub", r.hub_angle_deg, HUB_RANGE_DEG),
                                                ("gauge0", r.gauge0_ad, GAUGE_RANGE_AD),
                                                ("command", r.command_ad, COMMAND_RANGE_AD))):
            yc, cut = _clipped(y, lo, hi)
            clipped[k] |= cut
            out[key] += axes[k].plot(r.t_s, yc, color=colour, lw=lw, label=lab)
    lin = report.linear_response
    lo, hi = COMMAND_RANGE_AD
    u = np.asarray(lin.command_ad, float)
    if not np.all(np.isfinite(u)) or np.any(u < lo) or np.any(u > hi):
        span = 1.5 * hi
        uc, _ = _clipped(u, -span, span)
        out["demand"] += axes[2].plot(lin.t_s, uc, color=_DEMAND, lw=1.0, ls="--",
                                      label="asked for (no converters)")
        out["notes"].append(axes[2].text(0.98, 0.04, f"asked-for command clipped at ±{span:.0f} AD",
                                         transform=axes[2].transAxes, ha="right", fontsize=8,
                                         color=_DEMAND))
    out["limits"].append(axes[2].axhspan(lo, hi, color="#2e8b57", alpha=0.08, lw=0,
                                         label="D/A range ±2047 AD"))
    out["limits"] += [axes[2].axhline(v, color="#2e8b57", lw=0.8, ls=":") for v in (lo, hi)]
    step = float(report.response.info.get("step_deg", 45.0))
    out["limits"].append(axes[0].axhline(0.9 * step, color="#bbbbbb", ls="--", lw=0.8,
                                         label="90 % of the step"))
    out["limits"].append(axes[0].axhline(step, color="#888888", ls=":", lw=1.0,
                                         label="reference"))
    names = ("hub angle", "strain gauge #0", "D/A command")
    for k, (ax, sub, unit) in enumerate(zip(axes, names, ("angle (deg)", "gauge #0 (AD units)",
                                                          "command (AD units)"))):
        ax.set_title(f"({'abc'[k]}) {sub}")
        ax.set_xlabel("time (s)")
        ax.set_ylabel(unit)
        ax.set_xlim(0, float(report.response.t_s[-1]))
        if clipped[k]:
            out["notes"].append(ax.text(0.02, 0.96, "beyond the axis: clipped",
                                        transform=ax.transAxes, va="top", fontsize=8,
                                        color=_DEMAND))
    axes[0].set_ylim(min(-5.0, axes[0].get_ylim()[0]), max(1.15 * step, axes[0].get_ylim()[1]))
    axes[0].set_yticks(np.arange(0, 1.2 * step + 1e-9, 7.5 if step <= 60 else 15.0))
    axes[0].legend(loc="lower right")
    axes[2].legend(loc="upper right")
    fig.suptitle(title if title is not None else
                 f"45° step with 12-bit converters and friction, 500 Hz: {report.design.label}")
    return out


@stored_figure
def capstone_damping_plot(report, ax=None, *, reference=None, label="your design",
                          reference_label="thesis design"):
    """Closed-loop damping ratio of flexible modes 1–5 (log axis): the design's, the same PD
    law alone's, and optionally a reference design's.

    Parameters
    ----------
    report : CapstoneReport
        From :func:`beamlab.capstone.capstone_report`.
    ax : matplotlib Axes, optional
        Drawn on a new figure (6.4 × 3.6 in) when None.
    reference : CapstoneReport, optional
        A second design (e.g. the thesis's), drawn as open grey markers.
    label, reference_label : str, keyword-only
        Legend labels.

    Returns
    -------
    dict of str to list
        ``"design"``, ``"pd"``, ``"reference"``: the marker lines; ``"notes"``: the texts for
        modes whose pole could not be told apart.
    """
    _, ax = figure_and_axes(ax, 1, 1, figsize=(6.4, 3.6))
    out = {"design": [], "pd": [], "reference": [], "notes": []}
    modes = sorted(report.mode_damping)
    m = np.array(modes, float)

    def z(d):
        return np.array([d[k] for k in modes], float)

    out["pd"] += ax.plot(m - 0.12, z(report.pd_mode_damping), "s", color="#d98c1f", ms=6,
                         label="its PD law alone")
    if reference is not None:
        out["reference"] += ax.plot(m + 0.12, z(reference.mode_damping), "o", ms=7,
                                    markerfacecolor="none", color=_REF, label=reference_label)
    zd = z(report.mode_damping)
    out["design"] += ax.plot(m, zd, "D", color=_YOURS, ms=6, label=label)
    for k, v in zip(modes, zd):
        if not math.isfinite(v):
            out["notes"].append(ax.text(k, 1e-3, "merged", ha="center", fontsize=8,
                                        color=_DEMAND))
    ax.set_yscale("log")
    ax.set_ylim(5e-4, 1.5)
    ax.set_xticks(modes)
    ax.set_xticklabels([f"mode {k}" for k in modes])
    ax.set_xlabel("flexible mode")
    ax.set_ylabel("closed-loop damping ratio ζ")
    ax.set_title("Closed-loop damping by mode (continuous loop with the observer)")
    ax.legend(loc="upper right")
    return out
