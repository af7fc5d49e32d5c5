"""Chapter 4's figures: excitation signals, frequency-response estimates and decay fits
(thesis §3.5, eq. 3.75).

Every function draws what the chapter computed (:class:`ExcitationPanel`,
:class:`beamlab.identification.FrequencyResponseEstimate`, :class:`FRFZoom`,
:class:`beamlab.identification.DecayFit`) and returns its artists; none estimates anything.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import figures
from . import figure_and_axes
from ..identification import DecayFit, FrequencyResponseEstimate
from ..figure_cache import stored_figure

__all__ = ["ExcitationPanel", "excitation_plot", "FRFZoom", "frf_estimates_plot",
           "decay_fit_plot", "band_pass_decay_plot", "ESTIMATE_COLOURS",
           "ESTIMATE_LABELS"]

#: One colour per excitation in chapter 4's figures.
ESTIMATE_COLOURS = {"prbn": "#d68910", "multisine_random": "#1f5fa8",
                    "multisine_crest": "#2e8b57"}
#: The legend label of each estimate on the full band.
ESTIMATE_LABELS = {"prbn": "PRBN, Welch H1",
                   "multisine_random": "multisine (random phases), DFT ratio",
                   "multisine_crest": "multisine (crest-minimised)"}
_SHORT = {"prbn": "PRBN", "multisine_random": "random phases",
          "multisine_crest": "crest-minimised"}
_FIT_COLOUR = "#d68910"
_ENVELOPE_COLOUR = "#c0392b"


@dataclass(frozen=True)
class ExcitationPanel:
    """One excitation signal of chapter 4: a stretch of it and its spectrum.

    Attributes
    ----------
    name : str
        The signal's name (panel title).
    t_s : ndarray
        Times of the shown stretch [s].
    command : ndarray
        The command on ``t_s`` [AD units].
    peak : float
        max |command| over a whole period [AD units] (dashed lines).
    crest_factor : float
        Peak over RMS of a period.
    freq_hz : ndarray
        DFT line frequencies [Hz] (without DC).
    power : ndarray
        Power per DFT line [AD²].
    """

    name: str
    t_s: np.ndarray
    command: np.ndarray
    peak: float
    crest_factor: float
    freq_hz: np.ndarray
    power: np.ndarray


@stored_figure
def excitation_plot(panels, axes=None, *, band_hz: tuple[float, float],
                    figsize=(11.0, 5.0)) -> dict:
    """Excitation signals (a stretch of one period) above their spectra.

    Parameters
    ----------
    panels : sequence of ExcitationPanel
        One column each.
    axes : (2, n) Axes, optional
        A new 2×n figure when None.
    band_hz : (float, float)
        The multisine's band [Hz], shaded green in the spectra.
    figsize : (float, float)
        Size of a new figure [inches].

    Returns
    -------
    dict
        ``{"figure", "signals": [Line2D per column], "spectra": [Line2D per column]}``.

    Raises
    ------
    ValueError
        If ``panels`` is empty or ``axes`` does not hold 2×n Axes.
    """
    panels = list(panels)
    if not panels:
        raise ValueError("panels must hold at least one ExcitationPanel")
    n = len(panels)
    fig, axes = figure_and_axes(axes, 2, n, figsize=figsize)
    axes = np.reshape(axes, (2, n))
    out = {"figure": fig, "signals": [], "spectra": []}
    for j, panel in enumerate(panels):
        ax = axes[0, j]
        out["signals"] += ax.plot(panel.t_s, panel.command, lw=0.8, color=figures.MODE_COLOURS[1])
        ax.axhline(panel.peak, color="#c0392b", lw=0.8, ls="--")
        ax.axhline(-panel.peak, color="#c0392b", lw=0.8, ls="--")
        ax.set_title(f"{panel.name}\ncrest factor {panel.crest_factor:.2f}", fontsize=10)
        ax.set_xlabel("time (s)")
        ax.set_ylim(-420, 420)
        out["spectra"] += axes[1, j].semilogy(panel.freq_hz, panel.power, ".", ms=1.5,
                                              color="#222222")
        axes[1, j].axvspan(*band_hz, color="#2e8b57", alpha=0.1)
        axes[1, j].set_xlabel("frequency (Hz)")
        axes[1, j].set_ylim(1e-3, 1e3)
    axes[0, 0].set_ylabel("command (AD units)")
    axes[1, 0].set_ylabel("power per DFT line (AD²)")
    fig.suptitle("One period (first second shown) and its spectrum; green: the multisine's band, "
                 "dashed: the peak")
    return out


@dataclass(frozen=True)
class FRFZoom:
    """A zoom on one mode's resonance, with the true plant's magnitude there.

    Attributes
    ----------
    mode : int
        The mode number.
    centre_hz, half_width_hz : float
        The zoom's centre and half width [Hz].
    freq_hz : ndarray
        A fine grid across the zoom [Hz].
    true_magnitude : ndarray
        |true plant| on ``freq_hz`` [AD/AD].
    """

    mode: int
    centre_hz: float
    half_width_hz: float
    freq_hz: np.ndarray
    true_magnitude: np.ndarray


@stored_figure
def frf_estimates_plot(estimates: dict, *, true_magnitude, zooms, duration_s: float,
                       figure=None) -> dict:
    """Bode magnitude of the FRF estimates against the true plant, with zooms on resonances.

    Parameters
    ----------
    estimates : dict of str to FrequencyResponseEstimate
        Keyed ``"prbn"``, ``"multisine_random"``, ``"multisine_crest"``; the first two are drawn
        on the full band, all three in the zooms.
    true_magnitude : array_like
        |true plant| at ``estimates["multisine_random"].freq_hz`` [AD/AD].
    zooms : sequence of FRFZoom
        One bottom panel each.
    duration_s : float
        The record length [s] (in the title).
    figure : matplotlib Figure, optional
        Drawn into after clearing; a new figure when None.

    Returns
    -------
    dict
        ``{"figure", "bode": {key: Line2D}, "true": Line2D, "zooms": [{key: Line2D} per zoom]}``.

    Raises
    ------
    ValueError
        If a key is missing or ``true_magnitude`` does not match the estimate's grid.
    """
    for key in ESTIMATE_COLOURS:
        if not isinstance(estimates.get(key), FrequencyResponseEstimate):
            raise ValueError(f"estimates[{key!r}] must be a FrequencyResponseEstimate")
    ref = estimates["multisine_random"]
    if np.shape(true_magnitude) != ref.freq_hz.shape:
        raise ValueError(f"true_magnitude must have the shape of the multisine grid "
                         f"{ref.freq_hz.shape} (AD/AD), got {np.shape(true_magnitude)}")
    zooms = list(zooms)
    fig = figures.new_figure(figsize=(11.0, 6.2))[0] if figure is None else figure
    fig.clf()
    gs = fig.add_gridspec(2, max(len(zooms), 1), height_ratios=[1.4, 1.0])
    ax = fig.add_subplot(gs[0, :])
    out = {"figure": fig, "bode": {}, "zooms": []}
    for k in ("prbn", "multisine_random"):
        e = estimates[k]
        out["bode"][k] = ax.loglog(e.freq_hz, e.magnitude, lw=0.9, color=ESTIMATE_COLOURS[k],
                                   label=ESTIMATE_LABELS[k])[0]
    out["true"] = ax.loglog(ref.freq_hz, true_magnitude, "k--", lw=1.0,
                            label="true plant (ZOH)")[0]
    ax.set_xlim(0.5, 100)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("|gauge #0 / command| (AD/AD)")
    ax.legend(loc="lower left", ncols=3)
    ax.set_title(f"Bode magnitude from {duration_s:.1f} s of each record")
    for j, zoom in enumerate(zooms):
        axz = fig.add_subplot(gs[1, j])
        lines = {}
        for k in ESTIMATE_COLOURS:
            e = estimates[k]
            s = np.abs(e.freq_hz - zoom.centre_hz) <= zoom.half_width_hz
            lines[k] = axz.plot(e.freq_hz[s], e.magnitude[s], ".-", ms=3, lw=0.8,
                                color=ESTIMATE_COLOURS[k], label=_SHORT[k])[0]
        lines["true"] = axz.plot(zoom.freq_hz, zoom.true_magnitude, "k--", lw=1.0,
                                 label="true")[0]
        if j == 0:
            axz.legend(loc="upper left", fontsize=8)
            axz.set_ylabel("magnitude (AD/AD)")
        axz.set_title(f"mode {zoom.mode}, around {zoom.centre_hz:g} Hz", fontsize=10)
        axz.set_xlabel("frequency (Hz)")
        out["zooms"].append(lines)
    return out


@stored_figure
def decay_fit_plot(fit: DecayFit, coulomb_fit: DecayFit, quiet_fit: DecayFit, axes=None, *,
                   zeta_lab: float) -> dict:
    """A dwell record's free decay and its eq. 3.75 fits, with and without hub friction.

    Parameters
    ----------
    fit : DecayFit
        The plain exponential fit of the record (its band-passed signal and envelope drawn).
    coulomb_fit : DecayFit
        The viscous + Coulomb fit of the same record.
    quiet_fit : DecayFit
        The plain fit of the same experiment re-simulated without friction.
    axes : pair of Axes, optional
        A new 1×2 figure when None.
    zeta_lab : float
        The lab truth ζ₁ (in the title).

    Returns
    -------
    dict
        ``{"figure", "signal", "envelope", "log_envelope", "fit", "coulomb_fit", "quiet"}``
        (Line2D each).

    Raises
    ------
    ValueError
        If ``coulomb_fit`` has no fit window.
    """
    if coulomb_fit.fit_window_s is None or len(coulomb_fit.fit_window_s) != 2:
        raise ValueError("coulomb_fit.fit_window_s must be a (start, end) pair in s")
    fig, axes = figure_and_axes(axes, 1, 2, figsize=(11.0, 3.8))
    t_off = fit.t_off_s
    ts = fit.t_s - t_off
    out = {"figure": fig}
    out["signal"] = axes[0].plot(ts, fit.signal, lw=0.5, color="#9aa5b1",
                                 label="gauge #0, band-passed")[0]
    out["envelope"] = axes[0].plot(ts, fit.envelope, color=_ENVELOPE_COLOUR, lw=1.2,
                                   label="envelope")[0]
    axes[0].set_xlim(-0.2, 10)
    axes[0].set_xlabel("time after switch-off (s)")
    axes[0].set_ylabel("gauge #0 (AD units)")
    axes[0].set_title("mode 1 dwell record, after switch-off")
    axes[0].legend(loc="upper right")
    tf = np.linspace(*coulomb_fit.fit_window_s, 200)
    out["log_envelope"] = axes[1].semilogy(ts, fit.envelope, color=_ENVELOPE_COLOUR, lw=1.2,
                                           label="envelope, with friction")[0]
    out["fit"] = axes[1].semilogy(tf - t_off, fit.fitted_envelope(tf), "--", color=_FIT_COLOUR,
                                  lw=1.6, label=f"exponential fit: ζ = {fit.damping_ratio:.4f}")[0]
    out["coulomb_fit"] = axes[1].semilogy(
        tf - t_off, coulomb_fit.fitted_envelope(tf), ":", color="#2e8b57", lw=2.0,
        label=f"viscous + Coulomb fit: ζ = {coulomb_fit.damping_ratio:.4f}")[0]
    out["quiet"] = axes[1].semilogy(
        quiet_fit.t_s - t_off, quiet_fit.envelope, color="#1f5fa8", lw=1.0, alpha=0.7,
        label=f"without friction (re-simulated): ζ = {quiet_fit.damping_ratio:.4f}")[0]
    axes[1].axvspan(*(np.array(coulomb_fit.fit_window_s) - t_off), color="#999999", alpha=0.1)
    axes[1].set_xlim(-0.2, 10)
    axes[1].set_ylim(10, 3000)
    axes[1].set_xlabel("time after switch-off (s)")
    axes[1].set_ylabel("envelope (AD units, log)")
    axes[1].set_title(f"eq. 3.75 fits (grey: fitted span); lab truth ζ₁ = {zeta_lab}")
    axes[1].legend(loc="lower left", fontsize=8)
    return out


@stored_figure
def band_pass_decay_plot(cases, axes=None, *, title: str, figsize=(11.0, 3.2)) -> dict:
    """Decay-envelope fits (eq. 3.75) of one signal under several band passes, side by side.

    Parameters
    ----------
    cases : sequence of (str, DecayFit)
        A panel title and the fit.
    axes : sequence of Axes, optional
        A new 1×n figure with a shared y axis when None.
    title : str
        The figure's title.
    figsize : (float, float)
        Size of a new figure [inches].

    Returns
    -------
    dict
        ``{"figure", "envelopes": [Line2D per panel], "fits": [Line2D per panel]}``.

    Raises
    ------
    ValueError
        If ``cases`` is empty or an entry is not a DecayFit.
    """
    cases = list(cases)
    if not cases:
        raise ValueError("cases must hold at least one (title, DecayFit)")
    for name, fit in cases:
        if not isinstance(fit, DecayFit):
            raise ValueError(f"cases[{name!r}] must be a DecayFit, got {type(fit).__name__}")
    fig, axes = figure_and_axes(axes, 1, len(cases), figsize=figsize, sharey=True)
    axes = np.ravel(axes)
    out = {"figure": fig, "envelopes": [], "fits": []}
    for ax, (name, fit) in zip(axes, cases):
        t1 = fit.t_off_s
        out["envelopes"] += ax.semilogy(fit.t_s - t1, fit.envelope, color=_ENVELOPE_COLOUR,
                                        lw=1.2, label="envelope")
        tf = np.linspace(*fit.fit_window_s, 100)
        out["fits"] += ax.semilogy(tf - t1, fit.fitted_envelope(tf), "--", color=_FIT_COLOUR,
                                   label=f"fit: ζ = {fit.damping_ratio:.4f}")
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("time after switch-off (s)")
        ax.set_xlim(0, 12)
        ax.set_ylim(0.01, 3)
        ax.legend(loc="lower left", fontsize=8)
    axes[0].set_ylabel("envelope")
    fig.suptitle(title)
    return out
