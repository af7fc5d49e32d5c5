"""Chapter 7's figures: observers and the distortion of the synthesized output (thesis §4.6,
Figs 5.4–5.6 and 5.8, Table 4.2's modes 4–5).

Each function draws what the chapter computed and returns its artists; none designs an
observer. The data are duck-typed, so that this module imports no design layer:

* an *observer view* (``beamlab.thesis.ObserverView``) has ``freq_hz`` [Hz],
  ``ideal_mag_db``, ``actual_mag_db`` [dB], ``ideal_phase_deg``, ``actual_phase_deg`` [deg],
  ``stable``, ``distortion`` [1] and ``k2``;
* a *scan series* (``beamlab.thesis.ScanSeries``) has ``kind``, ``setting`` (its grid),
  ``built``, ``stable``, ``distortion`` [1], ``rhp_zeros_coupled``, ``rhp_zeros_decoupled``,
  ``fig5_8_pattern`` and ``spr_damping`` (mode → damping ratio, NaN where the PD + SPR loop
  is unstable), one value per grid point;
* a *stated design* (``beamlab.thesis.ObserverDesign``) has ``setting`` and ``distortion``.
"""
from __future__ import annotations

import numpy as np
from matplotlib.ticker import NullFormatter

from ..figures import MODE_COLOURS
from . import figure_and_axes
from ..figure_cache import stored_figure

__all__ = ["KIND_TITLES", "ORDER_LABELS", "synthesized_output_plot",
           "observer_comparison_plot", "spr_rows_comparison_plot", "observer_scan_plot",
           "unmodelled_damping_plot"]

BLUE, RED, GREEN, ORANGE, GREY = "#1f5fa8", "#c0392b", "#2e8b57", "#d98c1f", "#999999"
#: Ticks of every phase axis [deg].
PHASE_TICKS_DEG = (-360, -270, -180, -90, 0, 90, 180)
#: Each observer kind's panel title.
KIND_TITLES = {"place": "pole placement", "reduced": "reduced order", "lqe": "LQE"}
#: The legend entry of the shading where the thesis's order of distortion holds, per kind
#: (``beamlab.thesis.ObserverScan.order_holds``).
ORDER_LABELS = {"place": "reduced order < pole placement at equal speed",
                "reduced": "reduced order < pole placement at equal speed",
                "lqe": "LQE distorts most (against the stated place, reduced)"}
_SCAN_KINDS = ("place", "reduced", "lqe")


def _band_text(band_hz) -> str:
    lo, hi = band_hz
    if not 0 < lo < hi:
        raise ValueError(f"band_hz = {band_hz!r} Hz: need 0 < low < high")
    return f"{lo:g}–{hi:g} Hz"


@stored_figure
def synthesized_output_plot(view, axes=None, *, colour=BLUE, label=None, lw=1.8, ideal=True,
                            ideal_label="ideal (eq. 4.53)", pr_band=True) -> dict:
    """Ideal (eq. 4.53, dashed) and actual (eq. 4.62) r → ŷ_spr of one observer: magnitude
    on the first axes, phase with the ±90° positive-real band on the second.

    Parameters
    ----------
    view : observer view
        As the module docstring says (e.g. ``beamlab.thesis.observer_view_data``'s).
    axes : two matplotlib Axes, optional
        (magnitude, phase); a new 2 × 1 figure with a shared x axis when None.
    colour : str, keyword-only
        The actual response's colour.
    label : str, optional, keyword-only
        The actual response's legend entry (on the magnitude).
    lw : float, keyword-only
        The actual response's line width.
    ideal : bool, keyword-only
        Also draw the ideal response (the caller may draw it once for several views).
    ideal_label : str, keyword-only
        The ideal response's legend entry.
    pr_band : bool, keyword-only
        Shade the positive-real band ±90° on the phase (once for several views).

    Returns
    -------
    dict
        ``{"figure", "axes", "ideal": (magnitude, phase) Line2D or None, "actual": (magnitude,
        phase) Line2D, "pr_band": Polygon or None}``.

    Raises
    ------
    ValueError
        If ``axes`` does not hold two Axes.
    """
    fig, (mag, phase) = figure_and_axes(axes, 2, 1, figsize=(6.4, 5.0), sharex=True)
    out = {"figure": fig, "axes": (mag, phase), "ideal": None}
    if ideal:
        ideal_mag = mag.semilogx(view.freq_hz, view.ideal_mag_db, "k--", lw=1.2,
                                 label=ideal_label)[0]
    actual_mag = mag.semilogx(view.freq_hz, view.actual_mag_db, color=colour, lw=lw,
                              label=label)[0]
    out["pr_band"] = phase.axhspan(-90, 90, color=GREEN, alpha=0.10) if pr_band else None
    if ideal:
        out["ideal"] = (ideal_mag, phase.semilogx(view.freq_hz, view.ideal_phase_deg, "k--",
                                                  lw=1.2)[0])
    out["actual"] = (actual_mag, phase.semilogx(view.freq_hz, view.actual_phase_deg,
                                                color=colour, lw=lw)[0])
    phase.set_xlabel("frequency (Hz)")
    return out


def _phase_axis(ax) -> None:
    ax.set_yticks(list(PHASE_TICKS_DEG))
    ax.set_ylim(-400, 200)


@stored_figure
def observer_comparison_plot(views, axes=None, *, band_hz, k1: int,
                             figsize=(13.0, 5.4)) -> dict:
    """Figs 5.4–5.6 side by side: one column per observer, ideal vs actual r → ŷ_spr
    (magnitude above, phase below), the distortion band shaded, an unstable loop in red.

    Parameters
    ----------
    views : dict of str to observer view
        Column title → view, all on the same plant (the same ``k2``).
    axes : 2 × len(views) array of matplotlib Axes, optional
        A new figure (shared x, rows sharing y) when None.
    band_hz : (float, float), keyword-only
        The band [Hz] the distortion is judged in, shaded in every panel.
    k1 : int, keyword-only
        Flexible modes of the design model, for the title.
    figsize : (float, float), keyword-only
        Size [in] of a new figure.

    Returns
    -------
    dict
        ``{"figure", "axes", "columns": [synthesized_output_plot's dict per view],
        "bands": [Polygon]}``.

    Raises
    ------
    ValueError
        If there are no views, they are on plants with different ``k2``, the band is
        empty, or ``axes`` does not hold two rows of one Axes per view.
    """
    views = dict(views)
    if not views:
        raise ValueError("views is empty: one observer view per column is needed")
    k2 = {v.k2 for v in views.values()}
    if len(k2) != 1:
        raise ValueError(f"views must share one plant: k2 = {sorted(k2)}")
    (k2,) = k2
    _band_text(band_hz)
    fig, axes = figure_and_axes(axes, 2, len(views), figsize=figsize, sharex=True,
                                sharey="row")
    axes = np.asarray(axes, dtype=object).reshape(2, len(views))
    out = {"figure": fig, "axes": axes, "columns": [], "bands": []}
    for j, (title, v) in enumerate(views.items()):
        out["columns"].append(synthesized_output_plot(
            v, axes[:, j], colour=BLUE if v.stable else RED, label=f"actual, k2 = {k2}"))
        axes[0, j].set_title(title + ("" if v.stable else "\n(closed loop UNSTABLE)"),
                             fontsize=9)
        for ax in axes[:, j]:
            out["bands"].append(ax.axvspan(*band_hz, color=GREY, alpha=0.08))
    first = next(iter(views.values()))
    axes[0, 0].set_ylabel("|T(jω)| (dB)")
    axes[1, 0].set_ylabel("phase of T (deg)")
    _phase_axis(axes[1, 0])
    axes[0, 0].set_xlim(first.freq_hz[0], first.freq_hz[-1])
    axes[0, 0].legend(loc="lower left", fontsize=8)
    fig.suptitle(f"Torque reference → synthesized output, ideal vs actual (k1 = {k1}, "
                 f"k2 = {k2})")
    return out


@stored_figure
def spr_rows_comparison_plot(views_by_row, axes=None, *, band_hz, k1: int,
                             colours=(BLUE, ORANGE, GREEN), figsize=(11.0, 5.4)) -> dict:
    """Cf. Fig. 5.8: the coupled and the decoupled synthesized output (one column each) with
    several observers, each labelled with its distortion.

    Parameters
    ----------
    views_by_row : dict of str to dict of str to observer view
        Table 4.3's row ("coupled", "decoupled") → observer label → view; the ideal response
        is drawn once per column, from the first view.
    axes : 2 × len(views_by_row) array of matplotlib Axes, optional
        A new figure with a shared x axis when None.
    band_hz : (float, float), keyword-only
        The band [Hz] of the distortion in the legends.
    k1 : int, keyword-only
        Flexible modes of the design model, for the titles.
    colours : sequence of str, keyword-only
        One colour per observer, in the order given.
    figsize : (float, float), keyword-only
        Size [in] of a new figure.

    Returns
    -------
    dict
        ``{"figure", "axes", "columns": {row: [synthesized_output_plot's dict per view]}}``.

    Raises
    ------
    ValueError
        If a column has more observers than colours, or no views, or ``axes`` has the wrong
        number of Axes.
    """
    band = _band_text(band_hz)
    fig, axes = figure_and_axes(axes, 2, len(views_by_row), figsize=figsize, sharex=True)
    axes = np.asarray(axes, dtype=object).reshape(2, len(views_by_row))
    out = {"figure": fig, "axes": axes, "columns": {}}
    for j, (row, views) in enumerate(views_by_row.items()):
        if not views or len(views) > len(colours):
            raise ValueError(f"views_by_row[{row!r}] has {len(views)} views for "
                             f"{len(colours)} colours")
        drawn = []
        for i, ((label, v), colour) in enumerate(zip(views.items(), colours)):
            drawn.append(synthesized_output_plot(
                v, axes[:, j], colour=colour, lw=1.5, ideal=i == 0, ideal_label="ideal",
                pr_band=i == 0, label=f"{label}: {100 * v.distortion:.0f} %"))
        out["columns"][row] = drawn
        axes[0, j].set_title(f"{row} SPR output, k1 = {k1}, k2 = {next(iter(views.values())).k2}")
        axes[0, j].legend(loc="lower left", fontsize=8, title=f"max distortion {band}",
                          title_fontsize=8)
    first = next(iter(next(iter(views_by_row.values())).values()))
    axes[0, 0].set_ylabel("|T(jω)| (dB)")
    axes[1, 0].set_ylabel("phase (deg)")
    axes[0, 0].set_xlim(first.freq_hz[0], first.freq_hz[-1])
    for ax in axes[1]:
        _phase_axis(ax)
    fig.suptitle("Coupled vs decoupled synthesized outputs with observers (cf. Fig. 5.8)")
    return out


def _shade(ax, x, mask, **kw) -> list:
    """Shade the runs of grid points ``x`` where ``mask`` holds (a log grid: half a step each
    side); the label goes to the first span only."""
    h = np.sqrt(x[1] / x[0])
    spans, i = [], 0
    while i < len(x):
        if mask[i]:
            j = i
            while j + 1 < len(x) and mask[j + 1]:
                j += 1
            spans.append(ax.axvspan(x[i] / h, x[j] * h, lw=0, **kw))
            i = j + 1
        else:
            i += 1
    return spans


def _setting_axis(ax, kind: str) -> None:
    """Log x axis with plain tick labels: speeds 0.3–10, or LQE noise ratios."""
    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(NullFormatter())
    if kind != "lqe":
        ax.set_xlim(0.27, 11.0)
        ax.set_xticks([0.3, 1, 3, 10], ["0.3", "1", "3", "10"])
    ax.set_xlabel("noise ratio (sensor / process)" if kind == "lqe"
                  else "speed (× the design modes' frequencies)")


def _check_series(series) -> None:
    missing = [k for k in _SCAN_KINDS if k not in series]
    if missing:
        raise ValueError(f"series lacks the kinds {missing}: one per kind of "
                         f"{', '.join(_SCAN_KINDS)} is needed")
    for k in _SCAN_KINDS:
        if np.size(series[k].setting) < 2:
            raise ValueError(f"series[{k!r}] has {np.size(series[k].setting)} grid points: "
                             "at least two are needed")


@stored_figure
def observer_scan_plot(series, stated, axes=None, *, order_holds, band_hz, k1: int, k2: int,
                       order_labels=ORDER_LABELS, titles=KIND_TITLES,
                       figsize=(13.0, 6.4)) -> dict:
    """The observer scan: distortion (top row) and right-half-plane zeros of both SPR rows
    (bottom row) against each kind's setting, shaded where the thesis's order of distortion
    (§5.2) and Fig. 5.8's pattern of zeros hold.

    Parameters
    ----------
    series : dict of str to scan series
        ``"place"``, ``"reduced"``, ``"lqe"`` → its series (one column each, in that order).
    stated : dict of str to stated design
        The stated design of each kind, drawn as a star.
    axes : 2 × 3 array of matplotlib Axes, optional
        A new figure (columns sharing x, rows sharing y) when None.
    order_holds : dict of str to array of bool, keyword-only
        Per kind, where the thesis's order holds at each grid point
        (``beamlab.thesis.ObserverScan.order_holds``), shaded green in the top row.
    band_hz : (float, float), keyword-only
        The distortion's band [Hz], for the axis label.
    k1, k2 : int, keyword-only
        Design and unmodelled modes, for the title.
    order_labels, titles : dict of str to str, keyword-only
        Legend entry of the order shading, and panel title, per kind.
    figsize : (float, float), keyword-only
        Size [in] of a new figure.

    Returns
    -------
    dict
        ``{"figure", "axes", "distortion": {kind: (stable, unstable, stated) Line2D},
        "zeros": {kind: [Line2D]}, "shading": {kind: [Polygon]}}``.

    Raises
    ------
    ValueError
        If a kind is missing or has fewer than two grid points, a mask does not match its
        grid, the band is empty, or ``axes`` does not hold 2 × 3 Axes.
    """
    _check_series(series)
    band = _band_text(band_hz)
    for k in _SCAN_KINDS:
        if np.shape(order_holds[k]) != np.shape(series[k].setting):
            raise ValueError(f"order_holds[{k!r}] has shape {np.shape(order_holds[k])}, its "
                             f"grid {np.shape(series[k].setting)}")
    fig, axes = figure_and_axes(axes, 2, 3, figsize=figsize, sharex="col", sharey="row")
    out = {"figure": fig, "axes": axes, "distortion": {}, "zeros": {}, "shading": {}}
    for j, kind in enumerate(_SCAN_KINDS):
        s = series[kind]
        x = np.asarray(s.setting, dtype=float)
        ok, st = np.asarray(s.built, bool), np.asarray(s.stable, bool)
        dist = 100 * np.asarray(s.distortion, dtype=float)
        ax = axes[0, j]
        out["shading"][kind] = _shade(ax, x, np.asarray(order_holds[kind], bool), color=GREEN,
                                      alpha=0.15, label=order_labels[kind])
        sd = stated[kind]
        out["distortion"][kind] = (
            ax.plot(x, np.where(st, dist, np.nan), "o-", color=BLUE, ms=3, lw=1.2,
                    label="stable loop")[0],            # NaN: the line breaks at unstable designs
            ax.plot(x[ok & ~st], dist[ok & ~st], "o", mfc="white", mec=RED, ms=3,
                    label="unstable loop")[0],
            ax.plot(sd.setting, 100 * sd.distortion, "*", color="k", ms=10,
                    label="stated design")[0])
        ax.set_yscale("log")
        ax.set_ylim(0.1, 1e4)
        ax.set_title(titles[kind])
        ax.legend(loc="lower left", fontsize=7)
        ax = axes[1, j]
        nc = np.asarray(s.rhp_zeros_coupled, dtype=float)
        nd = np.asarray(s.rhp_zeros_decoupled, dtype=float)
        pattern = np.asarray(s.fig5_8_pattern, bool)
        out["shading"][kind] += _shade(ax, x, pattern & st, color=GREEN, alpha=0.2,
                                       label="Fig. 5.8's pattern, stable loop")
        out["shading"][kind] += _shade(ax, x, pattern & ~st, color=RED, alpha=0.12,
                                       label="Fig. 5.8's pattern, unstable loop")
        out["zeros"][kind] = []
        for n, colour, label, off in ((nc, BLUE, "coupled row", -0.08),
                                      (nd, ORANGE, "decoupled row", 0.08)):
            out["zeros"][kind] += ax.plot(x[st], n[st] + off, "o", color=colour, ms=3,
                                          label=f"{label}, stable")
            out["zeros"][kind] += ax.plot(x[ok & ~st], n[ok & ~st] + off, "o", mfc="white",
                                          mec=colour, ms=3, label=f"{label}, unstable")
        _setting_axis(ax, kind)
        ax.set_ylim(-0.5, 15.5)
        ax.legend(loc="upper left", fontsize=6.5)
    axes[0, 0].set_ylabel(f"max distortion {band} (%)")
    axes[1, 0].set_ylabel("right-half-plane zeros of T")
    axes[1, 0].set_yticks(range(0, 9, 2))
    fig.suptitle(f"Observer scan, k1 = {k1}, k2 = {k2}: distortion and right-half-plane zeros "
                 "(shaded: where the thesis's pattern holds; Fig. 5.8's: decoupled row "
                 "non-minimum phase, coupled not)", fontsize=10)
    return out


@stored_figure
def unmodelled_damping_plot(series, axes=None, *, printed, ideal, open_loop, k2: int,
                            titles=KIND_TITLES, figsize=(13.0, 5.8)) -> dict:
    """The damping ratio of each unmodelled mode (one row per mode) under PD + SPR closed on
    each observer's estimate (one column per kind), against Table 4.2's printed value, the
    ideal-state loop and the open loop; gaps where the loop is unstable.

    Parameters
    ----------
    series : dict of str to scan series
        ``"place"``, ``"reduced"``, ``"lqe"`` → its series; the modes are the keys of its
        ``spr_damping``.
    axes : len(modes) × 3 array of matplotlib Axes, optional
        A new figure (columns sharing x, rows sharing y) when None.
    printed, ideal, open_loop : dict of int to float, keyword-only
        Per mode, the damping ratio [1] Table 4.2 prints for PD + SPR, of the ideal-state
        PD + SPR loop (chapter 6), and of the open loop (Table 3.1); drawn as lines.
    k2 : int, keyword-only
        Unmodelled modes, for the title.
    titles : dict of str to str, keyword-only
        Panel title per kind.
    figsize : (float, float), keyword-only
        Size [in] of a new figure.

    Returns
    -------
    dict
        ``{"figure", "axes", "damping": {(mode, kind): Line2D}, "references": {(mode, kind):
        (printed, ideal, open loop) Line2D}}``.

    Raises
    ------
    ValueError
        If a kind is missing or has fewer than two grid points, the kinds do not have the
        same modes, a reference value is missing or not positive, or ``axes`` has the wrong
        shape.
    """
    _check_series(series)
    modes = sorted(series[_SCAN_KINDS[0]].spr_damping)
    if not modes or any(sorted(series[k].spr_damping) != modes for k in _SCAN_KINDS):
        raise ValueError("every kind's spr_damping must have the same (unmodelled) modes")
    for name, ref in (("printed", printed), ("ideal", ideal), ("open_loop", open_loop)):
        bad = [m for m in modes if not (m in ref and ref[m] > 0)]
        if bad:
            raise ValueError(f"{name} has no positive damping ratio for modes {bad}")
    fig, axes = figure_and_axes(axes, len(modes), 3, figsize=figsize, sharex="col",
                                sharey="row")
    axes = np.asarray(axes, dtype=object).reshape(len(modes), 3)
    out = {"figure": fig, "axes": axes, "damping": {}, "references": {}}
    for i, m in enumerate(modes):
        for j, kind in enumerate(_SCAN_KINDS):
            ax = axes[i, j]
            s = series[kind]
            out["damping"][m, kind] = ax.plot(
                s.setting, s.spr_damping[m], "o-", color=MODE_COLOURS[m % len(MODE_COLOURS)],
                ms=3, lw=1.2, label=f"ζ{m}, PD + SPR on the estimate")[0]
            out["references"][m, kind] = (
                ax.axhline(printed[m], color="k", ls="--", lw=1.2, label="Table 4.2, PD + SPR"),
                ax.axhline(ideal[m], color="#7f7f7f", ls=":", lw=1.5,
                           label="ideal states (chapter 6)"),
                ax.axhline(open_loop[m], color="#bdbdbd", ls="-", lw=1.0,
                           label="open loop (Table 3.1)"))
            ax.set_yscale("log")
            _setting_axis(ax, kind)
            if i == 0:
                ax.set_title(f"{titles[kind]} (stable PD + SPR loops)")
                ax.set_xlabel("")
        axes[i, 0].set_ylabel(f"damping ratio ζ{m}")
        axes[i, 0].legend(loc="lower left", fontsize=7)
    names = " and ".join(str(m) for m in modes)
    fig.suptitle(f"Modes {names} under PD + SPR closed on each observer's estimate "
                 f"(k2 = {k2}; gaps: unstable loop)")
    return out
