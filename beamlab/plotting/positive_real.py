"""Chapter 3's figures: strain laws (eqs 3.47-3.55) and positive realness of the velocity outputs
(eq. 4.11, thesis Fig. 3.7).

Every function draws what the chapter computed (arrays with unit-bearing names, a
:class:`beamlab.passivity.PRFrequencyResult`, or :class:`NyquistPanel`) and returns its
artists; none computes a design or a response.
"""
from __future__ import annotations

from dataclasses import dataclass

import matplotlib.ticker as mticker
import numpy as np

from .. import figures
from . import figure_and_axes
from ..passivity import PRFrequencyResult
from ..figure_cache import stored_figure

__all__ = ["strain_law_error_plot", "pr_bode_plot", "NyquistPanel", "pr_nyquist_plot",
           "curvature_sign_plot", "feedback_abscissa_plot"]

#: The colour of "not positive real" in every chapter 3 figure.
NOT_PR_COLOUR = "#b3261e"


@stored_figure
def strain_law_error_plot(slope_rad, linear_error, series_error: dict, ax=None) -> dict:
    """Relative error of the strain laws against eq. 3.47, against the slope w'.

    Parameters
    ----------
    slope_rad : array_like
        Slope relative to the hub w' [rad].
    linear_error : array_like
        Relative error of the linear law (3.48), as a fraction (drawn in %).
    series_error : dict of int to array_like
        Relative error (fraction) of the series (3.55) truncated at each order (2 and 4 in the
        chapter).
    ax : Axes, optional
        A new figure when None.

    Returns
    -------
    dict
        ``{"figure", "linear": Line2D, "series": [Line2D per order], "secondary": the
        top axis in degrees}``.

    Raises
    ------
    ValueError
        If an error array does not have the length of ``slope_rad``.
    """
    slope_rad = np.asarray(slope_rad, dtype=float)
    for name, err in (("linear_error", linear_error), *((f"series_error[{k}]", v)
                                                        for k, v in series_error.items())):
        if np.shape(err) != slope_rad.shape:
            raise ValueError(f"{name} must have the shape of slope_rad {slope_rad.shape} "
                             f"(fraction), got {np.shape(err)}")
    fig, ax = figure_and_axes(ax, figsize=(7.0, 3.4))
    out = {"figure": fig, "series": []}
    out["linear"] = ax.semilogy(slope_rad, 100 * np.asarray(linear_error),
                                color=figures.MODE_COLOURS[1],
                                label=r"linear law (3.48): $(1+w'^2)^{3/2} - 1$")[0]
    for colour, (order, err) in enumerate(sorted(series_error.items()), 2):
        out["series"] += ax.semilogy(slope_rad, 100 * np.asarray(err),
                                     color=figures.MODE_COLOURS[colour], ls="--",
                                     label=f"series (3.55) to $w'^{order}$")
    ax.axhline(1.0, color="0.4", lw=0.8, ls=":")
    ax.text(0.005, 1.25, "1 %", color="0.3", fontsize=9)
    top = ax.secondary_xaxis("top", functions=(np.degrees, np.radians))
    top.set_xlabel("slope relative to the hub (deg)")
    out["secondary"] = top
    ax.set_xlim(0, 0.4)
    ax.set_ylim(1e-7, 30)
    ax.set_xlabel("slope relative to the hub $w'$ (rad)")
    ax.set_ylabel("relative strain error (%)")
    ax.set_title("How far the curvature–strain laws are from eq. 3.47")
    ax.legend(loc="lower right")
    return out


@stored_figure
def pr_bode_plot(tests, axes=None, *, f_lim_hz=(0.1, 100.0), mode_freq_hz=None) -> dict:
    """Thesis Fig. 3.7: Bode plots of D/A command → velocity outputs, PR ones in green.

    Every panel has its own frequency tick labels; the ±90° band (where a positive real
    phase stays) is shaded and labelled beside each phase panel; with ``mode_freq_hz`` each
    mode's frequency is a dotted vertical line on every panel, numbered on the top row.

    Parameters
    ----------
    tests : sequence of (str, PRFrequencyResult)
        A label and the frequency test (eq. 4.11) of each output, one row each.
    axes : (n, 2) Axes, optional
        Magnitude and phase columns; a new figure when None.
    f_lim_hz : (float, float)
        Frequency axis limits [Hz].
    mode_freq_hz : sequence of float, optional
        The modes' frequencies [Hz] (mode 1 first), marked on every panel.

    Returns
    -------
    dict
        ``{"figure", "magnitude": [Line2D per row], "phase": [Line2D per row],
        "mode_lines": [Line2D], "band_labels": [Text per row]}``.

    Raises
    ------
    ValueError
        If ``tests`` is empty, or an entry is not a PRFrequencyResult, or a mode frequency is
        not a positive number.
    """
    tests = list(tests)
    if not tests:
        raise ValueError("tests must hold at least one (label, PRFrequencyResult)")
    for label, res in tests:
        if not isinstance(res, PRFrequencyResult):
            raise ValueError(f"tests[{label!r}] must be a PRFrequencyResult, got "
                             f"{type(res).__name__}")
    modes_hz = np.asarray([] if mode_freq_hz is None else mode_freq_hz, dtype=float).ravel()
    if modes_hz.size and not (np.all(np.isfinite(modes_hz)) and np.all(modes_hz > 0)):
        raise ValueError(f"mode_freq_hz must be positive frequencies in Hz, got {mode_freq_hz!r}")
    n = len(tests)
    fig, axes = figure_and_axes(axes, n, 2, figsize=(8.6, 2.35 * n), sharex=True)
    axes = np.reshape(axes, (n, 2))
    out = {"figure": fig, "magnitude": [], "phase": [], "mode_lines": [], "band_labels": []}
    band_colour = figures.MODE_COLOURS[3]
    for row, ((label, res), (ax_mag, ax_ph)) in enumerate(zip(tests, axes)):
        f_hz = res.omega_rad_s / (2 * np.pi)
        colour = band_colour if res.ok else NOT_PR_COLOUR
        out["magnitude"] += ax_mag.loglog(f_hz, np.abs(res.response), color=colour)
        out["phase"] += ax_ph.semilogx(f_hz, np.degrees(np.unwrap(np.angle(res.response))),
                                       color=colour)
        ax_ph.axhspan(-90, 90, color=band_colour, alpha=0.12, lw=0)
        out["band_labels"].append(ax_ph.text(
            1.02, 0.0, "±90°:\nPR band", transform=ax_ph.get_yaxis_transform(), ha="left",
            va="center", fontsize=8, color=band_colour))
        ax_mag.set_ylabel("|T| (1/s)")
        ax_ph.set_ylabel("phase (deg)")
        ax_ph.set_yticks(np.arange(90 * np.floor(res.phase_min_deg / 90),
                                   90 * np.ceil(res.phase_max_deg / 90) + 1, 90))
        verdict = "positive real" if res.ok else "not positive real"
        pad = 17 if row == 0 and modes_hz.size else 6     # room for the mode numbers
        ax_mag.set_title(f"{label}: magnitude", fontsize=10, pad=pad)
        ax_ph.set_title(f"{label}: phase ({verdict})", fontsize=10, pad=pad)
        for ax in (ax_mag, ax_ph):
            ax.tick_params(labelbottom=True)          # frequency ticks on every panel
            ax.xaxis.set_major_formatter(mticker.FuncFormatter(lambda v, _: f"{v:g}"))
            for f in modes_hz:
                out["mode_lines"].append(ax.axvline(f, color="0.55", lw=0.7, ls=":",
                                                    zorder=0))
        if row == 0:
            for ax in (ax_mag, ax_ph):
                for i, f in enumerate(modes_hz, 1):
                    if f_lim_hz[0] <= f <= f_lim_hz[1]:
                        ax.annotate(f"{i}", (f, 1.0), xycoords=("data", "axes fraction"),
                                    xytext=(0, 1), textcoords="offset points", ha="center",
                                    va="bottom", fontsize=7.5, color="0.35")
    for ax in axes.ravel():
        ax.set_xlim(*f_lim_hz)
    for ax in axes[-1]:
        ax.set_xlabel("frequency (Hz)")
    marks = " · dotted: the modes, numbered at the top" if modes_hz.size else ""
    fig.suptitle("D/A command → velocity outputs, five flexible modes (cf. thesis Fig. 3.7)"
                 f"\nshaded: the ±90° band of a positive real phase{marks}", fontsize=11)
    return out


@dataclass(frozen=True)
class NyquistPanel:
    """One Nyquist panel of chapter 3.

    Attributes
    ----------
    label : str
        The output's name in the title.
    response : ndarray
        T(jω) on a frequency grid (complex) [1/s].
    mode_diameters : ndarray
        c_i b_i / (2 ζ_i ω_i) of modes 1, 2, ... [1/s]: the diameter of mode i's circle alone.
    """

    label: str
    response: np.ndarray
    mode_diameters: np.ndarray


@stored_figure
def pr_nyquist_plot(panels, axes=None) -> dict:
    """Nyquist plots of velocity outputs with each mode's circle diameter marked (eq. 4.11).

    Parameters
    ----------
    panels : sequence of NyquistPanel
        One panel each, side by side.
    axes : sequence of Axes, optional
        A new 1×n figure when None.

    Returns
    -------
    dict
        ``{"figure", "curves": [Line2D per panel], "dots": [[Line2D per mode] per panel]}``.

    Raises
    ------
    ValueError
        If ``panels`` is empty or ``axes`` has another length.
    """
    panels = list(panels)
    if not panels:
        raise ValueError("panels must hold at least one NyquistPanel")
    fig, axes = figure_and_axes(axes, 1, len(panels), figsize=(4.3 * len(panels), 3.8))
    axes = np.ravel(axes)
    out = {"figure": fig, "curves": [], "dots": []}
    for ax, panel in zip(axes, panels):
        T = np.asarray(panel.response)
        out["curves"] += ax.plot(T.real, T.imag, color="0.2", lw=1.1)
        dots = []
        for k, d in enumerate(np.asarray(panel.mode_diameters, dtype=float), 1):
            colour = figures.MODE_COLOURS[k % len(figures.MODE_COLOURS)]
            dots += ax.plot(d, 0, "o", ms=6, color=colour, zorder=3)
            ax.annotate(str(k), (d, 0), xytext=(0, 7 if k % 2 else -14),
                        textcoords="offset points", ha="center", color=colour, fontsize=9)
        out["dots"].append(dots)
        lo = min(T.real.min(), -0.08 * T.real.max())
        ax.axvspan(lo, 0, color=NOT_PR_COLOUR, alpha=0.07, lw=0)      # the left half plane
        ax.axvline(0, color=NOT_PR_COLOUR, lw=1.0)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("Re T(jω) (1/s)")
        ax.set_ylabel("Im T(jω) (1/s)")
        ax.set_title(f"Nyquist plot, {panel.label}")
    fig.suptitle("Each mode draws a circle through the origin; the numbered dots are mode i's "
                 r"diameter $c_ib_i/(2\zeta_i\omega_i)$ alone")
    return out


@stored_figure
def curvature_sign_plot(x_m, curvature_ratio, ax=None, *, limit_x_m: float,
                        gauge_x_m: float) -> dict:
    """The sign of c_i b_i along the beam: φ_i''(x)/φ_i''(0) of each mode (eq. 3.56).

    Parameters
    ----------
    x_m : array_like
        Distance from the hub [m] (drawn in mm).
    curvature_ratio : array_like, shape (n_modes, len(x_m))
        φ_i''(x)/φ_i''(0) of modes 1, 2, ...
    ax : Axes, optional
        A new figure when None.
    limit_x_m : float
        x* [m]: the gauge positions below it give a PR rate output (shaded).
    gauge_x_m : float
        The thesis's gauge #0 [m].

    Returns
    -------
    dict
        ``{"figure", "lines": [Line2D per mode], "limit": Line2D, "gauge": Line2D}``.

    Raises
    ------
    ValueError
        If ``curvature_ratio``'s rows do not have the length of ``x_m``.
    """
    x_mm = 1e3 * np.asarray(x_m, dtype=float)
    curv = np.atleast_2d(np.asarray(curvature_ratio, dtype=float))
    if curv.shape[1] != x_mm.size:
        raise ValueError(f"curvature_ratio must have rows of length len(x_m) = {x_mm.size}, "
                         f"got shape {curv.shape}")
    fig, ax = figure_and_axes(ax, figsize=(7.4, 3.4))
    out = {"figure": fig, "lines": []}
    for i, c in enumerate(curv, 1):
        out["lines"] += ax.plot(x_mm, c, color=figures.MODE_COLOURS[i % len(figures.MODE_COLOURS)],
                                label=f"mode {i}")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.axvspan(0, limit_x_m * 1e3, color=figures.MODE_COLOURS[3], alpha=0.08, lw=0)
    out["limit"] = ax.axvline(limit_x_m * 1e3, color=NOT_PR_COLOUR, ls="--", lw=1.2)
    ax.annotate(f"$x^*$ = {limit_x_m * 1e3:.1f} mm", (limit_x_m * 1e3, -0.55),
                xytext=(8, 0), textcoords="offset points", color=NOT_PR_COLOUR)
    out["gauge"] = ax.axvline(gauge_x_m * 1e3, color="0.2", lw=1.0)
    ax.annotate("gauge #0", (gauge_x_m * 1e3, 0.6), xytext=(6, 0), textcoords="offset points")
    ax.set_xlim(0, x_mm.max())
    ax.set_xlabel("gauge position $x$ (mm from the hub)")
    ax.set_ylabel(r"$\phi_i''(x)\,/\,\phi_i''(0)$")
    ax.set_title("The sign of $c_ib_i$ along the beam (five modes): positive real in the "
                 "shaded part")
    ax.legend(loc="upper right", fontsize=8)
    return out


@stored_figure
def feedback_abscissa_plot(gains, curves, ax=None) -> dict:
    """Static rate feedback u = −k y: the closed loop's spectral abscissa against k.

    Parameters
    ----------
    gains : array_like
        Feedback gains k [AD units of command per AD unit/s].
    curves : sequence of (str, colour, array_like)
        A legend label, a colour and max Re λ of the closed loop at each gain [1/s].
    ax : Axes, optional
        A new figure when None.

    Returns
    -------
    dict
        ``{"figure", "lines": [Line2D per curve]}``.

    Raises
    ------
    ValueError
        If a curve does not have the length of ``gains``.
    """
    gains = np.asarray(gains, dtype=float)
    fig, ax = figure_and_axes(ax, figsize=(7.2, 3.4))
    out = {"figure": fig, "lines": []}
    for label, colour, abscissa in curves:
        if np.shape(abscissa) != gains.shape:
            raise ValueError(f"curve {label!r} must have the shape of gains {gains.shape}, "
                             f"got {np.shape(abscissa)}")
        out["lines"] += ax.semilogx(gains, abscissa, color=colour, label=label)
    ax.axhline(0, color="0.3", lw=0.8)
    ax.set_yscale("symlog", linthresh=0.1)
    ax.set_xlabel("feedback gain $k$ (AD units of command per AD unit/s)")
    ax.set_ylabel(r"max Re $\lambda$ of the closed loop (1/s)")
    ax.set_title("Static rate feedback $u = -k\\,y$: stable for every $k$ only with a PR output")
    ax.legend(loc="upper left")
    return out
