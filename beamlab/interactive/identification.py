"""Chapter 4's exploration: identifying the beam from the lab records (thesis §3.8).

Left: the Bode magnitude command → gauge #0 estimated from one lab record (PRBN by Welch's
H1, or a multisine by the DFT ratio over its periods) against the true plant's, with the
picked peaks (a pick near no true mode is drawn as a noise peak, and a mode the picking missed
is named in the status line, with why); right: the free decay of one sine dwell after
switch-off with its envelope (top), and the envelope with the two fits of eq. 3.75 (plain
exponential, and viscous + Coulomb) on a log axis (bottom), where a decay over decades is a
straight line. Controls: the test signal,
the record length (in multisine periods of 4096 samples), extra sensor noise on the Bode record's
gauge, the mode, and the band pass.

The records are fixed (``data/lab``), so everything but the added noise is computed once, in
the constructor: the 21 Bode estimates (three signals, seven record lengths) and the twelve
decay analyses (six modes, band pass on and off). The noise
is a precomputed unit-variance sequence per record, scaled by the slider (added after the
A/D, not re-quantised); for PRBN the Welch spectra of signal and noise are kept apart, so
the H1 estimate of any noise level is arithmetic (the cross spectrum is bilinear).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from .. import live
from .. import identification as ident
from .. import labdata
from ..params import Testbed, testbed

__all__ = ["SIGNALS", "PERIODS_RANGE", "NOISE_RANGE_AD", "BAND_HZ", "DECAY_SPAN_S",
           "PEAK_MATCH_HZ", "BodeView", "DecayView", "bode_view_data", "decay_view_data",
           "IdentificationExplorer"]

#: The test-signal choices: (label, record name).
SIGNALS = (("PRBN (Welch H1)", "prbn"), ("multisine, random phases", "multisine_random"),
           ("multisine, crest-minimised", "multisine_crest"))
#: Record length in multisine periods (the first period of a multisine is its transient).
PERIODS_RANGE = (2, 8)
#: Extra sensor noise on gauge #0 [AD units RMS].
NOISE_RANGE_AD = (0.0, 40.0)
#: The band shown and judged [Hz] (the multisine's).
BAND_HZ = (0.5, 100.0)
#: The decay panel's span after switch-off [s].
DECAY_SPAN_S = (-0.5, 9.5)
_NOISE_SEED = 4
#: A picked peak within this of a true mode's frequency [Hz] is that mode's (four lines of
#: 0.122 Hz, the Hann window's spread); any other is a peak of the noise.
PEAK_MATCH_HZ = 0.5
#: The lab's true frequencies (Table 3.1, measured), where peak heights are judged [Hz].
_MODES_HZ = tuple(testbed("hughes1992").measured_freq_hz)


@dataclass(frozen=True, eq=False)
class BodeView:
    """One Bode estimate against the truth: frequencies [Hz], |Ĥ| and |H| [AD/AD], the picked
    peaks [Hz] (fewer than six, with ``error``, when noise hides some), the RMS dB error over
    the band and each mode's peak-height error [dB]."""

    signal: str
    periods: int
    noise_ad: float
    freq_hz: np.ndarray
    magnitude: np.ndarray
    true_magnitude: np.ndarray
    peaks_hz: np.ndarray
    error_db: float
    peak_error_db: np.ndarray
    crest: float
    error: str = ""
    averages: int = 0

    def matched(self, modes_hz) -> tuple[np.ndarray, np.ndarray]:
        """Which true modes the picked peaks found, and which picks are noise.

        Parameters
        ----------
        modes_hz : array_like
            The true modal frequencies [Hz].

        Returns
        -------
        found : numpy.ndarray of bool
            Per mode: a pick lies within :data:`PEAK_MATCH_HZ` of it.
        spurious : numpy.ndarray of bool
            Per pick: no mode lies within :data:`PEAK_MATCH_HZ` of it.
        """
        modes = np.asarray(modes_hz, dtype=float)
        if self.peaks_hz.size == 0:
            return np.zeros(modes.size, dtype=bool), np.zeros(0, dtype=bool)
        near = np.abs(self.peaks_hz[None, :] - modes[:, None]) <= PEAK_MATCH_HZ
        return near.any(axis=1), ~near.any(axis=0)


@dataclass(frozen=True, eq=False)
class DecayView:
    """One dwell's decay analysis: the plain and the viscous + Coulomb fits (eq. 3.75)."""

    mode: int
    bandpass: bool
    noise_ad: float
    plain: ident.DecayFit | None
    coulomb: ident.DecayFit | None
    error: str = ""


def _db_text(values) -> str:
    """Peak-height errors, e.g. "−5.9/−2.2/…", one decimal each."""
    return "/".join(f"{v:+.1f}".replace("-", "−") for v in values)


def _noise(n: int, salt: int) -> np.ndarray:
    return np.random.default_rng(_NOISE_SEED + salt).standard_normal(n)


def bode_view_data(lab: labdata.LabData, truth_at, signal: str, periods: int, noise_ad: float,
                   unit_noise: np.ndarray | None = None) -> BodeView:
    """The Bode estimate of ``signal`` from its first ``periods`` × 4096 samples, gauge #0
    with ``noise_ad`` × ``unit_noise`` added; ``truth_at(freq_hz)`` the true response.

    A multisine record is estimated with :func:`beamlab.identification.frf_periodic` (first
    period skipped), PRBN with :func:`~beamlab.identification.frf_welch` (4096-sample
    segments); the peaks are picked as in §3.8.1.

    Parameters
    ----------
    lab : beamlab.labdata.LabData
        The lab records.
    truth_at : callable
        ``truth_at(freq_hz)`` → the true complex response command → gauge #0 [AD/AD].
    signal : str
        The record: ``"prbn"``, ``"multisine_random"`` or ``"multisine_crest"``.
    periods : int
        Record length used, in periods of 4096 samples.
    noise_ad : float
        RMS of the extra noise on gauge #0 [AD units].
    unit_noise : numpy.ndarray, optional
        Unit-RMS noise samples (at least the record's); default a fixed-seed draw.

    Returns
    -------
    BodeView
        The estimate, the truth, the peaks [Hz] and the errors [dB].
    """
    rec = lab.record(signal)
    period = int(lab.multisine_random.meta["period_samples"])
    n = int(periods) * period
    u = rec.signal("command")[:n]
    y = rec.signal("gauge0")[:n]
    if noise_ad > 0:
        y = y + noise_ad * (unit_noise[:n] if unit_noise is not None else _noise(n, 0))
    if "period_samples" in rec.meta:
        est = ident.frf_periodic(u, y, period, rec.sample_rate_hz, rec.meta["lines"],
                                 skip_periods=1)
    else:
        est = ident.frf_welch(u, y, rec.sample_rate_hz, nperseg=period, band_hz=BAND_HZ)
    return _bode_view(est, truth_at, signal, periods, noise_ad,
                      ident.crest_factor(rec.signal("command")[:period]))


def _bode_view(est, truth_at, signal, periods, noise_ad, crest) -> BodeView:
    averages = int(getattr(est, "n_averages", 0) or 0)
    truth = truth_at(est.freq_hz)
    err = ""
    peaks = np.array([])
    for n in range(6, 0, -1):       # as many of the six as are prominent and reliable
        try:
            peaks = ident.peak_frequencies(est, n, band_hz=BAND_HZ)
            break
        except ValueError as exc:
            err = err or str(exc)
    err = "" if peaks.size == 6 else (
        f"only {peaks.size} of the 6 peaks stand out (prominence ≥ 6 dB where the estimate is "
        "reliable)")
    return BodeView(signal, int(periods), float(noise_ad), est.freq_hz, est.magnitude,
                    np.abs(truth), peaks, ident.frf_error_db(est, truth, BAND_HZ),
                    ident.peak_height_error_db(est, truth, _MODES_HZ), crest, err, averages)


def _welch_parts(u, y0, n, fs: float, nperseg: int) -> dict:
    """The Welch spectra of u, y0 and the unit noise n, so that the H1 estimate and the
    coherence of y0 + σn follow for any σ by arithmetic (csd is bilinear)."""
    kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2,
              detrend="constant")
    f, puu = signal.welch(u, **kw)
    parts = {"f": f, "puu": puu, "puy": signal.csd(u, y0, **kw)[1],
             "pun": signal.csd(u, n, **kw)[1], "pyy": signal.welch(y0, **kw)[1],
             "pyn": signal.csd(y0, n, **kw)[1].real, "pnn": signal.welch(n, **kw)[1],
             "n_avg": 1 + (u.size - nperseg) // (nperseg - nperseg // 2)}
    return parts


def _welch_estimate(parts: dict, sigma: float) -> ident.FrequencyResponseEstimate:
    puy = parts["puy"] + sigma * parts["pun"]
    pyy = parts["pyy"] + 2 * sigma * parts["pyn"] + sigma**2 * parts["pnn"]
    keep = (parts["f"] >= BAND_HZ[0]) & (parts["f"] <= BAND_HZ[1])
    coh = np.abs(puy[keep]) ** 2 / (parts["puu"][keep] * pyy[keep])
    return ident.FrequencyResponseEstimate(parts["f"][keep], puy[keep] / parts["puu"][keep],
                                           "welch-h1", parts["n_avg"],
                                           coherence=np.clip(coh, 0.0, 1.0))


def decay_view_data(lab: labdata.LabData, mode: int, *, bandpass: bool, noise_ad: float,
                    unit_noise: np.ndarray | None = None) -> DecayView:
    """Both decay fits of mode ``mode``'s dwell (gauge #0, ``noise_ad`` added).

    :func:`beamlab.identification.decay_fits`: the plain exponential of eq. 3.75 and the
    viscous + Coulomb envelope.

    Parameters
    ----------
    lab : beamlab.labdata.LabData
        The lab records.
    mode : int
        The dwell's mode, 1 … 6.
    bandpass : bool
        Band-pass before the envelope fit (§3.8.4 item 3).
    noise_ad : float
        RMS of the extra noise on gauge #0 [AD units].
    unit_noise : numpy.ndarray, optional
        Unit-RMS noise samples, as long as the record; default a fixed-seed draw.

    Returns
    -------
    DecayView
        Both fits, or None for both with ``error`` saying why the fit failed.

    Raises
    ------
    ValueError
        If ``mode`` is not one of the dwells' modes.
    """
    if mode not in range(1, len(lab.dwell) + 1):
        raise ValueError(f"mode = {mode!r}: choose 1-{len(lab.dwell)}")
    rec = lab.dwell[mode - 1]
    y = rec.signal("gauge0")
    if noise_ad > 0:
        y = y + noise_ad * (unit_noise if unit_noise is not None else _noise(y.size, mode))
    args = (rec.t_s, y, float(rec.meta["t_off_s"]), float(rec.meta["dwell_freq_hz"]))
    try:
        plain, coul = ident.decay_fits(*args, bandpass=bandpass)
    except ValueError as exc:
        return DecayView(mode, bool(bandpass), float(noise_ad), None, None, str(exc))
    return DecayView(mode, bool(bandpass), float(noise_ad), plain, coul)


_EST, _TRUE, _PEAK = "#1f5fa8", "#222222", "#c0392b"
_ENV, _PLAIN, _COUL, _SIG = "#c0392b", "#d68910", "#2e8b57", "#9aa5b1"


class IdentificationExplorer:
    """Chapter 4: test signal, record length, noise, mode and band pass (five controls).

    ``display(explorer.widget)`` (a :class:`beamlab.live.LiveFigure`); :meth:`update` is what
    the controls call; :attr:`bode` and :attr:`decay` hold the data shown.
    """

    def __init__(self, params: Testbed | None = None, lab: labdata.LabData | None = None):
        self.params = params or testbed("hughes1992")
        self.lab = lab or labdata.load_lab()
        self.true_freq_hz = np.array(self.params.measured_freq_hz)
        self.true_zeta = np.array(self.params.measured_damping_ratio)
        period = int(self.lab.multisine_random.meta["period_samples"])
        fs = self.lab.prbn.sample_rate_hz
        # The true response on the whole DFT grid of one period (every estimate lies on it).
        sys = labdata.true_plant(self.params)
        grid = np.arange(period // 2 + 1) * fs / period
        grid_resp = np.empty(grid.size, dtype=complex)
        grid_resp[0] = np.nan
        grid_resp[1:] = ident.model_frf(sys, grid[1:], "gauge0", dt_s=1.0 / fs)
        self._grid_df = fs / period

        def truth_at(f):
            return grid_resp[np.rint(np.asarray(f) / self._grid_df).astype(int)]

        self._truth_at = truth_at
        self._noise = {name: _noise(self.lab.record(name).n_samples, j)
                       for j, (_, name) in enumerate(SIGNALS)}
        # PRBN: the Welch spectra of each record length, so the noise slider costs arithmetic.
        prbn = self.lab.prbn
        self._welch = {
            k: _welch_parts(prbn.signal("command")[:k * period], prbn.signal("gauge0")[:k * period],
                            self._noise["prbn"][:k * period], fs, period)
            for k in range(PERIODS_RANGE[0], PERIODS_RANGE[1] + 1)}
        self._prbn_crest = ident.crest_factor(prbn.signal("command")[:period])
        # Every (signal, record length) without added noise, so that those two controls only
        # look up; a noise level is computed when chosen (and the last one kept).
        self._bode_cache: dict = {}
        for _, name in SIGNALS:
            for k in range(PERIODS_RANGE[0], PERIODS_RANGE[1] + 1):
                view = self._bode_view(name, k, 0.0)
                self._bode_cache[(name, k, 0.0)] = (view, self._bode_series(view))
        # The noise-free decays of every mode, with and without the band pass.
        self._decay_cache: dict = {}
        for mode in range(1, len(self.lab.dwell) + 1):
            for bp in (False, True):
                view = decay_view_data(self.lab, mode, bandpass=bp, noise_ad=0.0)
                self._decay_cache[(mode, bp, 0.0)] = (view, self._decay_series(view))
        self.bode: BodeView | None = None
        self.decay: DecayView | None = None

        band = (grid >= BAND_HZ[0]) & (grid <= BAND_HZ[1])
        base = {
            "true": live.line(grid[band], np.abs(grid_resp[band]), color=_TRUE, width=1.2,
                              dash=live.DASHED, label="true plant (ZOH, with conditioner)", z=3),
            "true_f": live.vline(self.true_freq_hz, color="#00000030", width=1.0, z=-3),
            "zero": live.hline([0.0], panel=1, color="#00000040", width=1.0, z=-3),
            "off": live.vline([0.0], panel=1, color="#00000060", width=1.0, dash=live.DOTTED,
                              z=-3),
            "off_log": live.vline([0.0], panel=2, color="#00000060", width=1.0,
                                  dash=live.DOTTED, z=-3),
        }
        ticks = [(v, f"{v:g}") for v in (0.5, 1, 2, 5, 10, 20, 50, 100)]
        panels = [
            live.panel((0.0, 0.0, 0.55, 1.0), xlabel="frequency (Hz)",
                       ylabel="|gauge #0 / command| (AD/AD)", xscale="log", yscale="log",
                       xlim=BAND_HZ, ylim=(1e-4, 60.0), xticks=ticks, legend="lower left"),
            live.panel((0.57, 0.0, 1.0, 0.5), xlabel="time after switch-off (s)",
                       ylabel="gauge #0 (AD units)", legend="upper right"),
            live.panel((0.57, 0.5, 1.0, 1.0), title="envelope and eq. 3.75 fits (log axis)",
                       xlabel="time after switch-off (s)", ylabel="envelope (AD units)",
                       yscale="log", legend="upper right", margin={"top": 26}),
        ]
        controls = [
            live.dropdown("signal", "test signal", SIGNALS, "multisine_random"),
            live.slider("periods", f"record length (periods of {period / fs:.2f} s)",
                        PERIODS_RANGE[0],
                        PERIODS_RANGE[1], PERIODS_RANGE[1], step=1, digits=1),
            live.slider("noise", "extra noise on the Bode record", NOISE_RANGE_AD[0], NOISE_RANGE_AD[1],
                        0.0, step=0.5, unit="AD RMS", digits=3),
            live.dropdown("mode", "decay of mode", [(f"mode {i}", i) for i in range(1, 7)], 1),
            live.checkbox("bandpass", "band pass before the envelope", value=True),
        ]
        self.widget = live.LiveFigure(panels, controls, self._on_change, base_series=base,
                                      width=840, height=520)

    def _on_change(self, values: dict) -> dict:
        return self.update(values["signal"], int(round(values["periods"])), values["noise"],
                           int(values["mode"]), bandpass=bool(values["bandpass"]))

    def update(self, signal: str, periods: int, noise_ad: float, mode: int, *,
               bandpass: bool) -> dict:
        """Show the estimate and the decay for these control values; returns the changes.

        Parameters
        ----------
        signal : str
            The Bode record: ``"prbn"``, ``"multisine_random"`` or ``"multisine_crest"``.
        periods : int
            Record length, in periods of 4096 samples.
        noise_ad : float
            RMS of the extra noise on the Bode record [AD units].
        mode : int
            The mode whose decay is shown, 1 … 6.
        bandpass : bool
            Show the band-passed decay.

        Returns
        -------
        dict
            The :class:`beamlab.live.LiveFigure` update: ``series``, ``titles``, ``text``,
            ``status``.

        Raises
        ------
        ValueError
            For an unknown ``signal``.
        """
        names = [v for _, v in SIGNALS]
        if signal not in names:
            raise ValueError(f"signal = {signal!r}: choose one of {', '.join(names)}")
        bkey = (signal, periods, float(noise_ad))
        if bkey not in self._bode_cache:
            view = self._bode_view(signal, periods, float(noise_ad))
            self._bode_cache = {k: v for k, v in self._bode_cache.items() if k[2] == 0.0}
            self._bode_cache[bkey] = (view, self._bode_series(view))
        self.bode, bode_series = self._bode_cache[bkey]
        # The decays are the lab's own (precomputed); the noise slider acts on the Bode record.
        self.decay, decay_series = self._decay_cache[(mode, bool(bandpass), 0.0)]

        b, d = self.bode, self.decay
        status = []
        missed_txt = self._missed_text(b)
        if missed_txt:
            status.append(missed_txt)
        elif b.error:
            status.append(b.error)
        if d.error:
            status.append(f"decay fit failed: {d.error}")
        label = dict((v, k) for k, v in SIGNALS)[signal]
        peaks = ", ".join(f"{f:.2f}" for f in b.peaks_hz) if b.peaks_hz.size else "—"
        zeta_txt = "—"
        if d.coulomb is not None:
            z0 = self.true_zeta[mode - 1]
            zeta_txt = (f"ζ<sub>{mode}</sub>: plain {d.plain.damping_ratio:.4f} "
                        f"({d.plain.damping_ratio / z0 - 1:+.0%}), viscous + Coulomb "
                        f"{d.coulomb.damping_ratio:.4f} ({d.coulomb.damping_ratio / z0 - 1:+.0%}); "
                        f"lab truth {z0:.4f}")
        return {
            "series": {**bode_series, **decay_series},
            "titles": {0: f"{label} · {b.periods * 8.192:.0f} s · crest factor {b.crest:.2f}",
                       1: f"mode {mode} decay" + (" (band-passed)" if bandpass else ""),
                       2: f"mode {mode}: envelope and eq. 3.75 fits (log axis)"},
            "text": (f"peaks (Hz): {peaks} · peak heights {_db_text(b.peak_error_db)} dB, "
                     f"{b.error_db:.1f} dB rms over the band<br>{zeta_txt}"),
            "status": " · ".join(status),
        }

    def _missed_text(self, b: BodeView) -> str:
        """What the status line says when the picking missed a true mode: which, which picks
        are noise instead, and why (too few averages, or the added noise)."""
        found, spurious = b.matched(self.true_freq_hz)
        if found.all():
            return ""
        missed = [i + 1 for i in range(found.size) if not found[i]]
        names = ", ".join(f"mode {i} ({self.true_freq_hz[i - 1]:g} Hz)" for i in missed)
        noise = b.peaks_hz[spurious]
        picks = (f"; the pick{'s' if noise.size > 1 else ''} at "
                 + ", ".join(f"{f:.2f}" for f in noise) + " Hz "
                 + ("are peaks" if noise.size > 1 else "is a peak") + " of the noise"
                 if noise.size else "")
        df = b.freq_hz[1] - b.freq_hz[0] if b.freq_hz.size > 1 else float("nan")
        them = "it" if len(missed) == 1 else "them"
        if b.noise_ad > 0:
            return f"{names} not found{picks}: the added noise hides {them}"
        if b.averages <= 1:
            why = ("one period after the transient is averaged, so no scatter between periods "
                   "is known to reject noise peaks by")
        else:
            why = (f"{b.averages} averages leave the scatter near the antiresonances as "
                   f"prominent as the missed peak{'s' if len(missed) > 1 else ''}")
        return (f"{names} not found{picks}: the record is too short to resolve {them} — {why} "
                f"(the line spacing, {df:.3f} Hz, is the same for every record length and far "
                "finer than the mode spacing: more averages, not a finer resolution, are "
                "needed)")

    def _bode_view(self, signal: str, periods: int, noise_ad: float) -> BodeView:
        if signal == "prbn":
            return _bode_view(_welch_estimate(self._welch[periods], noise_ad), self._truth_at,
                              signal, periods, noise_ad, self._prbn_crest)
        return bode_view_data(self.lab, self._truth_at, signal, periods, noise_ad,
                              self._noise[signal])

    def _bode_series(self, v: BodeView) -> dict:
        top = (np.interp(v.peaks_hz, v.freq_hz, v.magnitude) if v.peaks_hz.size
               else np.zeros(0))
        _, spurious = v.matched(self.true_freq_hz)
        return {
            "estimate": live.line(v.freq_hz, v.magnitude, color=_EST, width=1.2,
                                  label="estimate", z=2),
            "peaks": live.scatter(v.peaks_hz[~spurious], top[~spurious], color=_PEAK,
                                  marker="D", size=4.5, markerfill="white",
                                  label="picked peaks", z=4),
            "noise_peaks": live.scatter(v.peaks_hz[spurious], top[spurious], color=_PEAK,
                                        marker="x", size=6.0,
                                        label="picked, but a noise peak" if spurious.any()
                                        else None, z=5),
        }

    def _decay_series(self, v: DecayView) -> dict:
        if v.coulomb is None:
            empty, empty_log = live.line([], [], panel=1), live.line([], [], panel=2)
            return {"signal": empty, "envelope": empty, "envelope_log": empty_log,
                    "fit_plain": empty_log, "fit_coulomb": empty_log}
        t_off = v.plain.t_off_s
        rec = self.lab.dwell[v.mode - 1]
        lo = t_off + DECAY_SPAN_S[0]
        # Show about five time constants (at most DECAY_SPAN_S), the signal at full rate for
        # the fast modes, at ≥ 20 samples a period for the slow ones; the envelope at 50 Hz.
        hi = t_off + min(DECAY_SPAN_S[1], 5 * v.coulomb.time_constant_s)
        f = float(rec.meta["dwell_freq_hz"])
        q = max(1, int(rec.sample_rate_hz / (20 * f)))
        t_all = rec.t_s
        before = (t_all >= lo) & (t_all < t_off)
        y_before = rec.signal("gauge0")[before] - np.mean(rec.signal("gauge0")[-1000:])
        td, xd = v.plain.t_s, v.plain.signal
        in_span = td <= hi
        t_show = (np.concatenate([t_all[before], td[in_span]]) - t_off)[::q]
        y_show = np.concatenate([y_before, xd[in_span]])[::q]
        step = max(1, int(rec.sample_rate_hz / 50))
        w0, w1 = v.coulomb.fit_window_s
        tf = np.linspace(w0, min(w1, hi), 120)
        env_t, env_y = td[in_span][::step] - t_off, v.plain.envelope[in_span][::step]
        floor = 1e-3 * float(np.max(env_y)) if env_y.size else 1e-3

        def positive(y):                      # a log axis: clip at a thousandth of the top
            return np.maximum(np.nan_to_num(y, nan=floor), floor)

        return {
            "signal": live.line(t_show, y_show, panel=1, color=_SIG, width=0.8,
                                label="gauge #0" + (", band-passed" if v.bandpass else ""), z=1),
            "envelope": live.line(env_t, env_y, panel=1,
                                  color=_ENV, width=1.3, label="envelope",
                                  z=2),
            "envelope_log": live.line(env_t, positive(env_y), panel=2, color=_ENV, width=1.3,
                                      label="envelope", z=2),
            "fit_plain": live.line(tf - t_off, positive(v.plain.fitted_envelope(tf)), panel=2,
                                   color=_PLAIN, width=1.6, dash=live.DASHED,
                                   label="exponential (3.75)", z=3),
            "fit_coulomb": live.line(tf - t_off, positive(v.coulomb.fitted_envelope(tf)),
                                     panel=2, color=_COUL, width=1.6, dash=live.DOTTED,
                                     label="viscous + Coulomb", z=4),
        }

