"""Chapter 5's figures: the rigid-body PD design family and its root locus (thesis §4.4, Fig. 4.4).

Every function draws what the chapter computed (a :class:`beamlab.pd.PDFamily`, a
:class:`beamlab.linsys.RootLocus` along ω_r from :func:`beamlab.pd.pd_root_locus`, arrays
with unit-bearing names, or :class:`PDFamilyTrends`)
and returns its artists; none computes a design.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import figures
from . import figure_and_axes
from ..linsys import RootLocus
from ..pd import PDFamily
from ..figure_cache import stored_figure

__all__ = ["pd_family_plot", "mode_polyline", "pd_root_locus_plot", "pd_root_loci_plot",
           "PDFamilyTrends", "pd_family_trends_plot"]

_BAND_GREY = "0.85"


@stored_figure
def pd_family_plot(family: PDFamily, axes=None, *, printed_p: float, printed_d: float,
                   printed_omega_r_hz: float, omega_r1_rad_s: float,
                   band_hz: tuple[float, float]) -> dict:
    """The rigid-body PD design family: p_i and d_i against ω_r (eqs 4.19–4.20).

    Parameters
    ----------
    family : PDFamily
        From :func:`beamlab.pd.pd_family` (gains in AD units).
    axes : pair of Axes, optional
        The p and d panels; a new 1×2 figure when None.
    printed_p, printed_d : float
        Table 4.1's gains [AD/AD, AD/(AD/s)], drawn as diamonds at ``printed_omega_r_hz``.
    printed_omega_r_hz : float
        The ω_r of the Table 4.1 design [Hz].
    omega_r1_rad_s : float
        The smallest useful ω_r = b/2ζ_r (eq. 4.23) [rad/s], a dotted line.
    band_hz : (float, float)
        The range of interest of §4.4.2 [Hz], shaded.

    Returns
    -------
    dict
        ``{"figure", "p": Line2D, "d": Line2D, "printed": [Line2D, Line2D]}``.

    Raises
    ------
    ValueError
        If ``axes`` does not hold two Axes.
    """
    fig, axes = figure_and_axes(axes, 1, 2, figsize=(8.2, 3.2), sharex=True)
    ax_p, ax_d = axes
    f_hz = np.asarray(family.omega_r_rad_s) / (2 * np.pi)
    out = {"figure": fig, "printed": []}
    for ax, gain, key, name, printed in ((ax_p, family.p, "p", "$p_i$ (eq. 4.19)", printed_p),
                                         (ax_d, family.d, "d", "$d_i$ (eq. 4.20)", printed_d)):
        out[key] = ax.plot(f_hz, gain, color=figures.MODE_COLOURS[1], label=name)[0]
        ax.axvspan(*band_hz, color=_BAND_GREY, alpha=0.5, lw=0,
                   label="range of interest (§4.4.2)")
        ax.axvline(omega_r1_rad_s / (2 * np.pi), color="0.3", ls=":", lw=1.0,
                   label=r"$\omega_{r1} = b/2\zeta_r$ (eq. 4.23)")
        out["printed"] += ax.plot(printed_omega_r_hz, printed, "D", color=figures.MODE_COLOURS[2],
                                  mfc="white", label="Table 4.1")
        ax.set_xscale("log")
        ax.set_xlabel(r"rigid-body pole frequency $\omega_r$ (Hz)")
    ax_p.set_yscale("log")
    ax_p.set_ylabel("proportional gain $p$ (AD/AD)")
    ax_d.set_ylabel("rate gain $d$ (AD/(AD/s))")
    ax_p.set_title(r"$p_i = \omega_{ri}^2/a$")
    ax_d.set_title(r"$d_i = (2\zeta_r\omega_{ri} - b)/a$, $\zeta_r = 1$")
    ax_d.legend(loc="upper left")
    fig.suptitle("The rigid-body PD design family")
    return out


def mode_polyline(locus: RootLocus, mode: int) -> tuple[np.ndarray, np.ndarray]:
    """Every branch's stretches labelled ``mode`` (Table 4.2's label), as one polyline.

    The stretches are separated by NaN; a stretch keeps the next pole after it, so a branch
    that changes label (a pole leaving the real axis in a new pair) stays joined.

    Parameters
    ----------
    locus : beamlab.linsys.RootLocus
        From :func:`beamlab.pd.pd_root_locus` (with its Table 4.2 labels ``modes``).
    mode : int
        The mode label (0 = rigid body).

    Returns
    -------
    (ndarray, ndarray)
        Real parts [1/s] and imaginary parts [rad/s]; empty when no pole carries the label.

    Raises
    ------
    ValueError
        If the locus has no per-pole mode labels.
    """
    if locus.modes is None:
        raise ValueError("the locus has no mode labels (modes): pass one from "
                         "beamlab.pd.pd_root_locus")
    xs, ys = [], []
    nan = np.array([np.nan])
    for j in range(locus.poles.shape[1]):
        sel = locus.modes[:, j] == mode
        if not sel.any():
            continue
        keep = sel | np.concatenate([[False], sel[:-1]])
        z = np.where(keep, locus.poles[:, j], np.nan)
        xs += [z.real, nan]
        ys += [z.imag, nan]
    if not xs:
        return np.array([]), np.array([])
    return np.concatenate(xs), np.concatenate(ys)


@stored_figure
def pd_root_locus_plot(locus: RootLocus, ax=None, *, modes=None, xlim=None, ylim=None,
                       markers=None, open_loop: bool = True, marker_size: float = 2.2) -> dict:
    """One panel of thesis Fig. 4.4: the PD root locus along the design family.

    One colour per mode (:data:`beamlab.figures.MODE_COLOURS`), dots at the rows whose ω_r is
    in ``markers`` (their spacing is the thesis's measure of sensitivity), × at the open-loop
    poles.

    Parameters
    ----------
    locus : beamlab.linsys.RootLocus
        From :func:`beamlab.pd.pd_root_locus` (with its Table 4.2 labels ``modes``).
    ax : Axes, optional
        A new figure when None.
    modes : sequence of int, optional
        The mode labels to draw (default all).
    xlim, ylim : (float, float), optional
        Real [1/s] and imaginary [rad/s] axis limits.
    markers : array_like, optional
        The locus parameter (ω_r [rad/s]) of the rows to mark with dots.
    open_loop : bool, keyword-only
        Mark the open-loop poles with ×.
    marker_size : float, keyword-only
        Size of the dots [points].

    Returns
    -------
    dict
        ``{"lines": [Line2D per mode], "dots": [Line2D per mode], "open_loop": Line2D or None}``.

    Raises
    ------
    ValueError
        If ``marker_size`` is not positive or the locus has no mode labels.
    """
    if not marker_size > 0:
        raise ValueError(f"marker_size must be positive, got {marker_size!r} points")
    if ax is None:
        ax = figures.new_figure(figsize=(6.4, 4.0))[1]
    modes = range(locus.n_flex + 1) if modes is None else modes
    out = {"lines": [], "dots": [], "open_loop": None}
    rows = None if markers is None else np.isin(locus.parameter,
                                                np.asarray(markers, dtype=float))
    for m in modes:
        colour = figures.MODE_COLOURS[m % len(figures.MODE_COLOURS)]
        x, y = mode_polyline(locus, m)
        out["lines"] += ax.plot(x, y, color=colour, lw=1.2,
                                label="rigid body (0)" if m == 0 else f"mode {m}")
        if rows is not None:
            sel = (locus.modes == m) & rows[:, None]
            out["dots"] += ax.plot(locus.poles.real[sel], locus.poles.imag[sel], "o",
                                   color=colour, ms=marker_size, mew=0)
    if open_loop:
        ol = locus.open_loop_poles
        out["open_loop"] = ax.plot(ol.real, ol.imag, "x", color="0.1", ms=6, mew=1.3,
                                   label="open-loop poles")[0]
    ax.axhline(0.0, color="0.6", lw=0.7, zorder=0)
    ax.axvline(0.0, color="0.6", lw=0.7, zorder=0)
    if xlim is not None:
        ax.set_xlim(*xlim)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_xlabel("real part (1/s)")
    ax.set_ylabel("imaginary part (rad/s)")
    return out


@stored_figure
def pd_root_loci_plot(locus: RootLocus, axes=None, *, views, design_poles, markers=None,
                      modes=range(3), annotations=()) -> dict:
    """Thesis Fig. 4.4: the PD root locus in a close-up and a wider view, with a design's poles.

    Parameters
    ----------
    locus : beamlab.linsys.RootLocus
        From :func:`beamlab.pd.pd_root_locus` (with its Table 4.2 labels ``modes``).
    axes : pair of Axes, optional
        A new 1×2 figure (widths 1 : 1.4) when None.
    views : ((xlim, ylim), (xlim, ylim))
        The close-up's and the wider view's limits [1/s, rad/s].
    design_poles : array_like of complex
        The closed-loop poles of one design (the Table 4.1 gains) [1/s], hollow diamonds.
    markers : array_like, optional
        ω_r [rad/s] of the dotted rows, see :func:`pd_root_locus_plot`.
    modes : sequence of int
        The mode labels drawn.
    annotations : sequence of (panel, text, (x, y), (x_text, y_text))
        Arrows pointing at a branch, in data coordinates of panel 0 or 1.

    Returns
    -------
    dict
        ``{"figure", "panels": [dict per panel from pd_root_locus_plot], "design":
        [Line2D per panel], "annotations": [Annotation]}``.

    Raises
    ------
    ValueError
        If ``views`` does not hold two views or ``axes`` not two Axes.
    """
    if len(views) != 2:
        raise ValueError(f"views must hold two (xlim, ylim) pairs, got {len(views)}")
    fig, axes = figure_and_axes(axes, 1, 2, figsize=(9.4, 4.0),
                                gridspec_kw={"width_ratios": [1, 1.4]})
    design_poles = np.asarray(design_poles, dtype=complex)
    out = {"figure": fig, "panels": [], "design": [], "annotations": []}
    for ax, (xlim, ylim), title in zip(axes, views, ("close-up near the origin", "wider view")):
        out["panels"].append(pd_root_locus_plot(locus, ax, modes=modes, xlim=xlim, ylim=ylim,
                                                markers=markers))
        out["design"] += ax.plot(design_poles.real, design_poles.imag, "D", ms=6, mfc="white",
                                 mec="0.2", label="Table 4.1 design")
        ax.set_title(title)
    for panel, text, xy, xytext in annotations:
        out["annotations"].append(axes[panel].annotate(
            text, xy, xytext=xytext, arrowprops={"arrowstyle": "->", "color": "0.3"}))
    axes[1].legend(loc="lower left")
    fig.suptitle(r"Hub PD root loci as $\omega_r$ sweeps the design family (cf. thesis Fig. 4.4)"
                 "\n" r"s-plane in 1/s and rad/s; Table 4.2's $f = |s|/2\pi$ is in Hz")
    return out


@dataclass(frozen=True)
class PDFamilyTrends:
    """What chapter 5 reads off the root locus along the design family (§4.4.3).

    Attributes
    ----------
    omega_r_hz : ndarray
        The family's rigid-body pole frequencies [Hz] (the locus rows).
    slowest_real_pole_rad_s : ndarray
        |s| of the slowest real closed-loop pole at each row [1/s].
    zeta1 : ndarray
        Mode 1's damping ratio (NaN where it is on the real axis).
    zeta2_gain : ndarray
        Mode 2's damping ratio over its open-loop one.
    speed_hz : ndarray
        Mid-points of the dot intervals [Hz].
    mode1_speed_rad_s_per_hz : ndarray
        Mode 1's pole movement per Hz of ω_r between successive dots [1/s per Hz].
    real_axis_band_hz : (float, float)
        Where mode 1 is on the real axis [Hz].
    design_omega_r_hz : float
        The Table 4.1 design's ω_r [Hz].
    """

    omega_r_hz: np.ndarray
    slowest_real_pole_rad_s: np.ndarray
    zeta1: np.ndarray
    zeta2_gain: np.ndarray
    speed_hz: np.ndarray
    mode1_speed_rad_s_per_hz: np.ndarray
    real_axis_band_hz: tuple[float, float]
    design_omega_r_hz: float


@stored_figure
def pd_family_trends_plot(trends: PDFamilyTrends, axes=None) -> dict:
    """Four panels against ω_r: rigid-body speed, ζ₁, mode 1's pole speed, mode 2's damping.

    Parameters
    ----------
    trends : PDFamilyTrends
        What the chapter computed from the locus.
    axes : 2×2 Axes, optional
        A new 2×2 figure with a shared x axis when None.

    Returns
    -------
    dict
        ``{"figure", "lines": [Line2D per panel, row by row], "text": Text}``.

    Raises
    ------
    ValueError
        If ``axes`` does not hold four Axes.
    """
    fig, axes = figure_and_axes(axes, 2, 2, figsize=(8.6, 5.4), sharex=True)
    (a0, a1), (a2, a3) = axes
    f_hz = trends.omega_r_hz
    lines = []
    lines += a0.plot(f_hz, trends.slowest_real_pole_rad_s, color=figures.MODE_COLOURS[0])
    a0.set_ylabel(r"slowest real pole $1/\tau$ (1/s)")
    a0.set_title("rigid-body speed")
    lines += a1.plot(f_hz, trends.zeta1, color=figures.MODE_COLOURS[1])
    a1.set_ylabel(r"damping ratio $\zeta_1$")
    a1.set_title("mode 1 damping")
    lines += a2.semilogy(trends.speed_hz, trends.mode1_speed_rad_s_per_hz, ".",
                         color=figures.MODE_COLOURS[1], ms=4)
    a2.set_ylabel(r"mode 1 pole speed $|\Delta s|/\Delta f_r$ (1/s per Hz)")
    a2.set_title("mode 1 sensitivity (dot spacing)")
    lines += a3.plot(f_hz, trends.zeta2_gain, color=figures.MODE_COLOURS[2])
    a3.set_ylabel(r"$\zeta_2 / \zeta_{2,\,open\ loop}$")
    a3.set_title("mode 2 damping gain")
    for ax in axes.ravel():
        ax.axvspan(*trends.real_axis_band_hz, color=figures.MODE_COLOURS[1], alpha=0.15, lw=0)
        ax.axvline(trends.design_omega_r_hz, color="0.3", ls="--", lw=1.0)
        ax.set_xscale("log")
    for ax in (a2, a3):
        ax.set_xlabel(r"rigid-body pole frequency $\omega_r$ (Hz)")
    top = 0.9 * np.max(trends.slowest_real_pole_rad_s)
    text = a0.text(trends.design_omega_r_hz * 1.08, top, "Table 4.1", fontsize=9, color="0.3")
    fig.suptitle("Along the family: dashed, the Table 4.1 design; shaded, mode 1 on the real axis")
    return {"figure": fig, "lines": lines, "text": text}
