"""The fibre-sensor and phase-compensation figures of chapter 9 (App. A of the report).

Compute and plot apart: the chapter computes the intensities (eqs 6, 12), the root loci
(:func:`beamlab.phase_compensation.root_locus`), the damping scans
(:class:`beamlab.phase_compensation.DampingScan`) and the slews; these functions only draw
them and return their artists.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import axes_of_shape
from ..figures import new_figure
from ..linsys import RootLocus
from ..phase_compensation import DAMPING_READINGS, DampingScan
from ..figure_cache import stored_figure

__all__ = ["FibreResponse", "Locus", "LocusPanel", "fibre_response_plot", "root_locus_plot",
           "root_locus_panels_plot", "damping_scan_plot", "slew_plot"]

BLUE, RED, GREY, GREEN, BLACK = "#1f5fa8", "#c0392b", "#7f7f7f", "#2e8b57", "#222222"
AXIS_GREY = "#999999"


# --- eqs 6 and 12: the fibre's intensity ---------------------------------------------------------

@dataclass(frozen=True, eq=False)
class FibreResponse:
    """What the fibre figure draws (eqs 6 and 12 of App. A), all computed by the chapter.

    ``intensity`` is I/I_p at the optical phases ``gamma_rad``; ``quadrature_rad`` and
    ``quadrature_intensity`` the marked quadrature points; ``output`` is I_f/I_p at the fibre
    phases ``dgamma_rad``, ``linear_output`` its linear approximation there, and
    ``linear_range_rad`` the half-width of the linear range shaded."""

    gamma_rad: np.ndarray
    intensity: np.ndarray
    quadrature_rad: np.ndarray
    quadrature_intensity: np.ndarray
    dgamma_rad: np.ndarray
    output: np.ndarray
    linear_output: np.ndarray
    linear_range_rad: float


@stored_figure
def fibre_response_plot(data: FibreResponse, axes=None, *, figsize=(10.0, 3.4)) -> dict:
    """Eq. 6 (intensity at a lobe peak against the optical phase) and eq. 12 (output at
    quadrature, DC removed, with its linear approximation and the 5 % linear range).

    Parameters
    ----------
    data : FibreResponse
        The computed intensities.
    axes : pair of matplotlib Axes, optional
        Left (eq. 6) and right (eq. 12) panels; a new 1 × 2 figure when None.
    figsize : tuple of float, keyword-only
        Figure size in inches, used only when ``axes`` is None.

    Returns
    -------
    dict
        ``{"figure", "axes", "intensity": Line2D, "quadrature": Line2D, "annotation":
        Annotation, "range": Polygon, "output": Line2D, "linear": Line2D}``; the phases are
        drawn in degrees on the left, in radians on the right.

    Raises
    ------
    TypeError
        If ``data`` is not a :class:`FibreResponse`.
    ValueError
        If ``axes`` is not two axes.
    """
    if not isinstance(data, FibreResponse):
        raise TypeError(f"data must be a FibreResponse, got {type(data).__name__}")
    axes = axes_of_shape(axes, (2,))
    if axes is None:
        _, axes = new_figure(1, 2, figsize=figsize)
    a0, a1 = axes
    out = {"figure": a0.figure, "axes": axes}
    out["intensity"] = a0.plot(np.degrees(data.gamma_rad), data.intensity, color=BLUE)[0]
    out["quadrature"] = a0.plot(np.degrees(data.quadrature_rad), data.quadrature_intensity,
                                "o", ls="none", color=RED)[0]
    out["annotation"] = a0.annotate("quadrature point Γ₀ = 270°", (270, 0.5), (330, 0.85),
                                    arrowprops=dict(arrowstyle="->"))
    a0.set(xlabel="optical phase Γ (deg)", ylabel="I / I_p",
           title="eq. 6: intensity at a lobe peak", xticks=np.arange(0, 721, 90))
    x5 = data.linear_range_rad
    out["range"] = a1.axvspan(-x5, x5, color=GREEN, alpha=0.12,
                              label="5 % linear range (Exercise 9.1)")
    out["output"] = a1.plot(data.dgamma_rad, data.output, color=BLUE,
                            label="eq. 12: (I_p/2) sin ΔΓ")[0]
    out["linear"] = a1.plot(data.dgamma_rad, data.linear_output, "--", color=GREY,
                            label="linear approximation K ∫ε dz")[0]
    a1.set(xlabel="fibre phase ΔΓ = α∫ε dz (rad)", ylabel="I_f / I_p", ylim=(-1.2, 1.2),
           title="eq. 12: output at quadrature, DC removed")
    a1.legend(loc="upper left")
    return out


# --- root loci (App. A Figs 3, 6, 8, 10) ---------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Locus:
    """One computed root locus and how to draw it: its colour and its legend label."""

    locus: RootLocus
    colour: str = BLUE
    label: str = "k > 0"


def _items_of(items, cls, name: str) -> list:
    """``items`` as a list, checked: not empty, every element a ``cls``."""
    items = list(items)
    if not items:
        raise ValueError(f"{name} is empty: give at least one {cls.__name__}")
    for item in items:
        if not isinstance(item, cls):
            raise TypeError(f"{name} must hold {cls.__name__} objects, got {type(item).__name__}")
    return items


@stored_figure
def root_locus_plot(loci, ax=None, *, zeros=None, marked_poles=None, marked_label=None,
                    xlim=None, ylim=None, title=None,
                    open_loop_label: str = "open-loop poles", hz_axis: bool = True,
                    figsize=(6.4, 4.2)) -> dict:
    """Root loci 1 + k L(s) = 0 in the upper half plane (after App. A Figs 3, 6, 8 and 10).

    Every locus draws its branches (one line per branch, the first labelled) and its
    open-loop poles (crosses, labelled ``open_loop_label`` on the first locus only); then the
    open-loop zeros (circles), the marked closed-loop poles (squares) and the imaginary axis.
    The axes are in the report's units, Re s in 1/s and Im s in rad/s (the report states its
    frequencies in rad/s: "5 radians per second"); with ``hz_axis`` a right-hand axis gives
    Im s / 2π in Hz.

    Parameters
    ----------
    loci : sequence of Locus
        Computed loci (:func:`beamlab.phase_compensation.root_locus`) with colour and label.
    ax : matplotlib Axes, optional
        A new figure when None.
    zeros : array of complex, keyword-only, optional
        Open-loop zeros to mark, in 1/s.
    marked_poles : array of complex, keyword-only, optional
        Closed-loop poles at a chosen gain, in 1/s, labelled ``marked_label``.
    marked_label : str, keyword-only, optional
        The legend label of ``marked_poles``.
    xlim, ylim : pair of float, keyword-only, optional
        Limits of Re s (1/s) and Im s (rad/s).
    title : str, keyword-only, optional
    open_loop_label : str, keyword-only
    hz_axis : bool, keyword-only
        Add a right-hand axis with Im s / 2π [Hz].
    figsize : tuple of float, keyword-only
        Used only when ``ax`` is None.

    Returns
    -------
    dict
        ``{"figure", "ax", "branches": list (one list of Line2D per locus), "open_loop": list
        of Line2D (one per locus), "zeros": Line2D or None, "marked": Line2D or None,
        "hz_axis": the secondary Axes or None}``.

    Raises
    ------
    TypeError
        If an element of ``loci`` is not a :class:`Locus`.
    ValueError
        If ``loci`` is empty.
    """
    loci = _items_of(loci, Locus, "loci")
    if ax is None:
        _, ax = new_figure(figsize=figsize)
    out = {"figure": ax.figure, "ax": ax, "branches": [], "open_loop": [], "zeros": None,
           "marked": None}
    for n, lc in enumerate(loci):
        poles = lc.locus.poles
        out["branches"].append([
            ax.plot(poles[:, j].real, poles[:, j].imag, color=lc.colour, lw=1.1,
                    label=lc.label if j == 0 else None)[0]
            for j in range(poles.shape[1])])
        ol = poles[0]
        out["open_loop"].append(ax.plot(ol.real, ol.imag, "x", color=BLACK, ms=7,
                                        label=open_loop_label if n == 0 else None)[0])
    if zeros is not None:
        zz = np.asarray(zeros, dtype=complex)
        out["zeros"] = ax.plot(zz.real, zz.imag, "o", mfc="none", color=BLACK,
                               label="zeros")[0]
    if marked_poles is not None:
        cl = np.asarray(marked_poles, dtype=complex)
        out["marked"] = ax.plot(cl.real, cl.imag, "s", mfc="none", color=BLACK, ms=8,
                                label=marked_label)[0]
    ax.axvline(0, color=AXIS_GREY, lw=0.8)
    ax.set(xlabel="Re s (1/s)", ylabel="Im s (rad/s)")
    if xlim is not None:
        ax.set_xlim(xlim)
    if ylim is not None:
        ax.set_ylim(ylim)
    if title is not None:
        ax.set_title(title)
    ax.legend(loc="upper left")
    out["hz_axis"] = None
    if hz_axis:
        two_pi = 2 * np.pi
        sec = ax.secondary_yaxis("right", functions=(lambda w: w / two_pi,
                                                     lambda f: f * two_pi))
        sec.set_ylabel("frequency Im s / 2π (Hz)")
        out["hz_axis"] = sec
    return out


@dataclass(frozen=True, eq=False)
class LocusPanel:
    """One panel of a row of root loci: :func:`root_locus_plot`'s data and options.

    ``loci`` are the :class:`Locus` drawn; ``zeros`` and ``marked_poles`` (1/s) are marked
    with ``marked_label``; ``xlim`` (1/s), ``ylim`` (rad/s) and ``title`` as in
    :func:`root_locus_plot`."""

    loci: tuple
    title: str | None = None
    xlim: tuple | None = None
    ylim: tuple | None = None
    zeros: np.ndarray | None = None
    marked_poles: np.ndarray | None = None
    marked_label: str | None = None


@stored_figure
def root_locus_panels_plot(panels, axes=None, *, figsize=None) -> dict:
    """Root loci side by side, one :class:`LocusPanel` per panel (App. A Figs 3, 6, 8, 10).

    Parameters
    ----------
    panels : sequence of LocusPanel
        The panels, left to right.
    axes : array of matplotlib Axes, optional
        One per panel; a new figure 4.2 in high when None (5.5 in wide per panel for one or
        two panels, 14 in for three, 14/3 in per panel for more).
    figsize : tuple of float, keyword-only, optional
        Size [in] of a new figure, instead of the default.

    Returns
    -------
    dict
        ``{"figure", "axes", "panels": [root_locus_plot's dict per panel]}``.

    Raises
    ------
    TypeError
        If an element of ``panels`` is not a :class:`LocusPanel`.
    ValueError
        If ``panels`` is empty, or ``axes`` does not hold one Axes per panel.
    """
    panels = _items_of(panels, LocusPanel, "panels")
    given = axes_of_shape(axes, (len(panels),))
    if given is None:
        width = 5.5 * len(panels) if len(panels) < 3 else 14.0 / 3 * len(panels)
        _, given = new_figure(1, len(panels), figsize=figsize or (width, 4.2))
        given = np.atleast_1d(given)
    out = {"figure": given[0].figure, "axes": given, "panels": []}
    for ax, pn in zip(given, panels):
        out["panels"].append(root_locus_plot(
            pn.loci, ax, zeros=pn.zeros, marked_poles=pn.marked_poles,
            marked_label=pn.marked_label, xlim=pn.xlim, ylim=pn.ylim, title=pn.title))
    return out

# --- damping increases (App. A: "16 % and 28 %") -------------------------------------------------

@stored_figure
def damping_scan_plot(scans, axes=None, *, printed, ratio_band, readings=DAMPING_READINGS,
                      figsize=(14.0, 7.0)) -> dict:
    """Each mode's damping change and the ratio of the increases along the stable gains,
    one row per reading of "an increase of x % in damping" (points or relative).

    Parameters
    ----------
    scans : sequence of (str, DampingScan)
        Named computed scans (:func:`beamlab.fibre_report.report_damping_scan`, ...),
        one column each; the last column compares their ratios.
    axes : array of matplotlib Axes, optional
        Shape (len(readings), len(scans) + 1); a new figure when None.
    printed : pair of float, keyword-only
        The printed increases of modes 1 and 2 [%] (dashed lines); the gain where mode 1
        reaches ``printed[0]`` is marked.
    ratio_band : pair of float, keyword-only
        The interval of mode 2 / mode 1 the printed values allow under rounding (shaded).
    readings : sequence of str, keyword-only
        Readings of :data:`beamlab.phase_compensation.DAMPING_READINGS`, one row each.
    figsize : tuple of float, keyword-only
        Used only when ``axes`` is None.

    Returns
    -------
    dict
        ``{"figure", "axes", "change": {(reading, name, mode): Line2D}, "printed":
        {(reading, name, mode): Line2D}, "gain_marks": {(reading, name): Line2D},
        "ratio": {(reading, name): Line2D}, "band": {reading: Polygon}}``; x is the gain over
        the scan's stability limit (dimensionless).

    Raises
    ------
    TypeError
        If a scan is not a :class:`beamlab.phase_compensation.DampingScan`.
    ValueError
        If ``axes`` has the wrong shape or a reading is unknown.
    """
    scans = list(scans)
    for name, s in scans:
        if not isinstance(s, DampingScan):
            raise TypeError(f"scan {name!r} must be a DampingScan, got {type(s).__name__}")
    for reading in readings:
        if reading not in DAMPING_READINGS:
            raise ValueError(f"reading = {reading!r}: one of {DAMPING_READINGS}")
    shape = (len(readings), len(scans) + 1)
    axes = axes_of_shape(axes, shape)
    if axes is None:
        _, axes = new_figure(*shape, figsize=figsize)
        axes = np.asarray(axes, dtype=object).reshape(shape)
    first, second = printed
    colours = {1: BLUE, 2: RED}
    out = {"figure": axes[0, 0].figure, "axes": axes, "change": {}, "printed": {},
           "gain_marks": {}, "ratio": {}, "band": {}}
    for row, reading in enumerate(readings):
        unit = "points" if reading == "points" else "% of itself"
        for col, (name, s) in enumerate(scans):
            ax = axes[row, col]
            x = s.gains / s.stability_limit
            for m in (1, 2):
                out["change"][reading, name, m] = ax.plot(
                    x, s.change(reading)[:, m - 1], color=colours[m], lw=1.4,
                    label=f"mode {m}")[0]
                value = (first, second)[m - 1]
                out["printed"][reading, name, m] = ax.axhline(
                    value, color=colours[m], ls="--", lw=0.9,
                    label=f"printed {value:.0f} (mode {m})")
            k16 = s.gain_for_change(1, first, reading)
            if np.isfinite(k16):
                out["gain_marks"][reading, name] = ax.plot(
                    [k16 / s.stability_limit] * 2, [first, s.change_at_gain(k16, 2, reading)],
                    "o", color=BLACK, ms=5, label="gain where mode 1 gains 16")[0]
            ax.set(xlabel="k / (stability limit)", ylabel=f"damping change ({unit})",
                   title=f"{name}: {reading}")
            if reading == "relative":
                ax.set_ylim(-50, 400)
            ax.legend(loc="upper left", fontsize=8)
        ax = axes[row, len(scans)]
        for name, s in scans:
            out["ratio"][reading, name] = ax.plot(s.gains / s.stability_limit, s.ratio(reading),
                                                  lw=1.4, label=name)[0]
        out["band"][reading] = ax.axhspan(*ratio_band, color=GREEN, alpha=0.2,
                                          label="printed 28/16 (rounding)")
        ax.set(xlabel="k / (stability limit)", ylabel="mode 2 increase / mode 1 increase",
               title=f"ratio of the increases: {reading}", ylim=(0, 5))
        ax.legend(loc="upper left", fontsize=8)
    return out


# --- slews (App. A Figs 11-15) -------------------------------------------------------------------

@stored_figure
def slew_plot(views, titles, axes=None, *, fibre_band, figsize=(13.0, 5.8)) -> dict:
    """Open- and closed-loop slews: the fibre signal (top row) and the tip position (bottom
    row), one column per slew (after App. A Figs 11–15).

    Parameters
    ----------
    views : sequence of slew views
        Objects with ``t_s`` [s], ``fibre_open``, ``fibre_closed`` (I_f/(I_p/2)),
        ``tip_open_m``, ``tip_closed_m`` [m] and ``tip_target_m`` [m] (as
        ``beamlab.fibre_report.SlewView``), one column each.
    titles : sequence of str
        One title per column.
    axes : array of matplotlib Axes, optional
        Shape (2, len(views)); a new figure with shared time axes when None.
    fibre_band : float, keyword-only
        Half-width of the fibre's linear range in I_f/(I_p/2) (shaded in the top row).
    figsize : tuple of float, keyword-only
        Used only when ``axes`` is None.

    Returns
    -------
    dict
        ``{"figure", "axes", "band": list of Polygon, "fibre": list of (open, closed) Line2D,
        "tip": list of (open, closed, target) Line2D}``; tip positions drawn in mm.

    Raises
    ------
    ValueError
        If ``titles`` does not match ``views`` or ``axes`` has the wrong shape.
    """
    views, titles = list(views), list(titles)
    if len(titles) != len(views):
        raise ValueError(f"titles has {len(titles)} entries for {len(views)} views")
    axes = axes_of_shape(axes, (2, len(views)))
    if axes is None:
        _, axes = new_figure(2, len(views), figsize=figsize, sharex=True)
        axes = np.asarray(axes, dtype=object).reshape(2, len(views))
    out = {"figure": axes[0, 0].figure, "axes": axes, "band": [], "fibre": [], "tip": []}
    for j, (v, title) in enumerate(zip(views, titles)):
        top, bottom = axes[0, j], axes[1, j]
        out["band"].append(top.axhspan(-fibre_band, fibre_band, color=GREEN, alpha=0.12,
                                       label="5 % linear range" if j == 0 else None))
        out["fibre"].append((
            top.plot(v.t_s, v.fibre_open, color=GREY, lw=1.2, label="open loop")[0],
            top.plot(v.t_s, v.fibre_closed, color=BLUE, lw=1.4, label="closed loop")[0]))
        top.set(title=title, ylim=(-1.1, 1.1))
        out["tip"].append((
            bottom.plot(v.t_s, 1e3 * v.tip_open_m, color=GREY, lw=1.2, label="open loop")[0],
            bottom.plot(v.t_s, 1e3 * v.tip_closed_m, color=BLUE, lw=1.4,
                        label="closed loop")[0],
            bottom.axhline(1e3 * v.tip_target_m, color=BLACK, ls="--", lw=0.9,
                           label="rigid-body target")))
        bottom.set(xlabel="time (s)")
    axes[0, 0].set_ylabel("fibre I_f / (I_p/2)")
    axes[1, 0].set_ylabel("tip position (mm)")
    axes[0, 0].legend(loc="lower right")
    axes[1, 0].legend(loc="lower right")
    return out
