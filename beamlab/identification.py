r"""Identifying the beam from input/output records (thesis §3.8).

The thesis identified three sets of modal parameters on the testbed (§3.8): the oscillation
frequencies f_i from the peaks of an experimental Bode plot (§3.8.1), the damping ratios ζ_i
from the decay envelope after a sine dwell at f_i is switched off (§3.8.2, eq. 3.75), and the
modal input/output gains from the same dwell (§3.8.3); §3.8.4 proposes improvements, two of
which are here: a multisine test signal instead of PRBN, and a band-pass filter before the
decay analysis.

Test signals
    :func:`prbn` (a maximal-length ±A binary sequence, ``scipy.signal.max_len_seq``),
    :func:`multisine` (equal-amplitude sinusoids at the DFT frequencies of one period with
    random, Schroeder or crest-factor-minimised phases, §3.8.4 item 1), :func:`crest_factor`.
Frequency response
    :func:`frf_welch` (the H1 estimate P_uy/P_uu with ``scipy.signal.csd``/``welch`` and the
    coherence, for PRBN) and :func:`frf_periodic` (the DFT ratio Y(k)/U(k) averaged over the
    periods of a periodic multisine, with its standard error from the period-to-period
    scatter); :func:`model_frf` for a model's response at the same frequencies,
    :func:`frf_error_db` and :func:`peak_height_error_db` to judge an estimate against it.
Modal parameters
    :func:`peak_frequencies` (peak picking with parabolic interpolation, §3.8.1),
    :func:`decay_envelope` (eq. 3.75, optionally after a zero-phase Butterworth band pass,
    §3.8.4 item 3), :func:`steady_gain` and :func:`modal_gain` (§3.8.3), and
    :func:`identify_modes`, the whole procedure on a set of lab records, returning an
    :class:`Identification`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import control as ct
import numpy as np
from scipy import optimize, signal

from .params import check_count, check_value

__all__ = ["PHASES", "SETTLE_RESIDUAL", "FrequencyResponseEstimate", "DecayFit", "IdentifiedMode",
           "Identification", "prbn", "multisine_lines", "multisine", "crest_factor",
           "frf_welch", "frf_periodic", "model_frf", "frf_error_db", "peak_height_error_db", "peak_frequencies",
           "decay_envelope", "decay_fits", "bandpass_settle_time", "steady_gain", "modal_gain", "identify_modes", "lab_frf"]

#: The phase choices of :func:`multisine`.
PHASES = ("random", "schroeder", "crest")
#: Fraction of a band pass's switch-off transient left when a band-passed decay fit starts
#: (:func:`bandpass_settle_time`).
SETTLE_RESIDUAL = 0.01


# --- test signals -----------------------------------------------------------------------------

def prbn(n_samples: int, amplitude: float = 1.0, *, clock_divider: int = 1,
         nbits: int | None = None) -> np.ndarray:
    """Pseudo-random binary noise: a maximal-length sequence of ±``amplitude`` (§3.8.1).

    Parameters
    ----------
    n_samples : int
        Length of the returned signal [samples].
    amplitude : float
        The two levels ±amplitude (its RMS and its peak; crest factor 1).
    clock_divider : int
        Samples each bit is held (1: the bits change every sample, a flat spectrum to the
        Nyquist frequency; d: most power below f_s/(2d)).
    nbits : int, optional
        Register length of ``scipy.signal.max_len_seq`` (period 2^nbits − 1 bits); default
        the smallest whose period covers the record.

    Returns
    -------
    numpy.ndarray, shape (n_samples,)
        The signal, each sample +amplitude or −amplitude (units of ``amplitude``).
    """
    n = _whole("n_samples", n_samples)
    d = _whole("clock_divider", clock_divider)
    _positive("amplitude", amplitude, "")
    n_bits_needed = math.ceil(n / d)
    if nbits is None:
        nbits = max(2, math.ceil(math.log2(n_bits_needed + 1)))
    seq = signal.max_len_seq(_whole("nbits", nbits))[0].astype(float) * 2.0 - 1.0
    bits = np.resize(seq, n_bits_needed)
    return amplitude * np.repeat(bits, d)[:n]


def multisine_lines(period_samples: int, sample_rate_hz: float, band_hz) -> np.ndarray:
    """The DFT line numbers k (frequencies k f_s/N) of one period inside ``band_hz`` [Hz].

    The lines a multisine (:func:`multisine`) excites to cover a band (§3.8.4 item 1).

    Parameters
    ----------
    period_samples : int
        N, samples per period.
    sample_rate_hz : float
        Sample rate f_s [Hz].
    band_hz : (float, float)
        Lowest and highest frequency [Hz], 0 < low < high ≤ f_s/2.

    Returns
    -------
    numpy.ndarray of int
        The lines k with low ≤ k f_s/N ≤ high, ascending.

    Raises
    ------
    ValueError
        If the band is not inside (0, f_s/2] or holds no DFT line of the period.
    """
    n = _whole("period_samples", period_samples)
    fs = _positive("sample_rate_hz", sample_rate_hz, "Hz")
    lo, hi = (float(v) for v in band_hz)
    if not 0 < lo < hi <= fs / 2:
        raise ValueError(f"band_hz = {band_hz!r} Hz: need 0 < low < high ≤ f_s/2 = {fs / 2} Hz")
    k = np.arange(math.ceil(lo * n / fs), math.floor(hi * n / fs) + 1)
    if k.size == 0:
        raise ValueError(f"band_hz = {band_hz!r} Hz holds no DFT line of a {n}-sample period "
                         f"(spacing {fs / n:.4g} Hz)")
    return k


def multisine(period_samples: int, lines, *, phases: str = "random", rms: float = 1.0,
              n_periods: int = 1, seed: int = 0, iterations: int = 200) -> np.ndarray:
    r"""A periodic multisine: equal-amplitude sinusoids at DFT lines of one period (§3.8.4).

    .. math:: u(t) = A\sum_{k\in K}\cos(2\pi k t/(N T) + \varphi_k)

    The thesis: "a better narrowband signal than PRBN would be one composed of equal amounts
    of sinusoids at the discrete fourier series frequencies with a random constant phase
    shift applied to each sinusoid … It may also be possible to specify the individual
    sinusoid constant phase shifts rather than set them randomly in order to minimize the
    maximum test signal peak".

    Parameters
    ----------
    period_samples : int
        N, samples per period (the DFT length of the analysis).
    lines : array_like of int
        The excited DFT lines k (1 ≤ k < N/2), e.g. from :func:`multisine_lines`.
    phases : {"random", "schroeder", "crest"}
        ``"random"``: φ_k uniform on [0, 2π) (``numpy.random.default_rng(seed)``);
        ``"schroeder"``: φ_k = −π k'(k'−1)/K over the K lines (k' = 1…K), a low crest factor
        in closed form; ``"crest"``: Schroeder's phases refined by ``iterations`` rounds of
        clipping the time signal and restoring the flat amplitude spectrum (the
        "clip-and-restore" iteration of Van der Ouderaa et al., 1988), which lowers the crest
        factor further.
    rms : float
        RMS of the signal (its amplitudes A = rms·√(2/K)).
    n_periods : int
        Periods returned, one after another.
    seed : int
        Seed of the random phases (``phases="random"`` only).
    iterations : int
        Clip-and-restore rounds (``phases="crest"`` only).

    Returns
    -------
    numpy.ndarray, shape (n_periods · period_samples,)
        The signal (units of ``rms``).

    Raises
    ------
    ValueError
        If ``lines`` are not distinct lines in [1, N/2), or ``phases`` is not one of
        :data:`PHASES`.
    """
    n = _whole("period_samples", period_samples)
    k = np.asarray(lines, dtype=int).ravel()
    if k.size == 0 or k.min() < 1 or k.max() >= n / 2 or np.unique(k).size != k.size:
        raise ValueError(f"lines: need distinct DFT lines 1 ≤ k < N/2 = {n / 2:g}, got "
                         f"{k.size} lines in [{k.min() if k.size else '-'}, "
                         f"{k.max() if k.size else '-'}]")
    if phases not in PHASES:
        raise ValueError(f"phases = {phases!r}: choose one of {', '.join(PHASES)}")
    _positive("rms", rms, "")
    reps = _whole("n_periods", n_periods)
    K = k.size
    if phases == "random":
        phi = np.random.default_rng(seed).uniform(0.0, 2 * np.pi, K)
    else:
        j = np.arange(1, K + 1)
        phi = -np.pi * j * (j - 1) / K
    spec = np.zeros(n // 2 + 1, dtype=complex)
    spec[k] = np.exp(1j * phi)
    x = np.fft.irfft(spec, n)
    if phases == "crest":
        for _ in range(_whole("iterations", iterations)):
            # Clip the peaks a little, keep the phases of the clipped signal's spectrum at the
            # excited lines with the flat amplitudes: each round lowers the peak.
            level = 0.9 * np.abs(x).max()
            X = np.fft.rfft(np.clip(x, -level, level))
            spec = np.zeros_like(spec)
            spec[k] = np.exp(1j * np.angle(X[k]))
            x = np.fft.irfft(spec, n)
    x *= rms / np.sqrt(np.mean(x**2))
    return np.tile(x, reps)


def crest_factor(x) -> float:
    """Peak over RMS, max|x|/√(mean x²) (1 for a binary signal, √2 for one sinusoid).

    The figure of merit of a test signal (§3.8.4 item 1): the lower it is, the more power the
    D/A range lets into the beam.

    Parameters
    ----------
    x : array_like
        The signal (any units).

    Returns
    -------
    float
        The crest factor (dimensionless, ≥ 1).

    Raises
    ------
    ValueError
        If ``x`` is empty or all zero.
    """
    x = np.asarray(x, dtype=float).ravel()
    rms = math.sqrt(float(np.mean(x**2))) if x.size else 0.0
    if rms == 0:
        raise ValueError("x: the crest factor of an all-zero (or empty) signal is undefined")
    return float(np.abs(x).max() / rms)


# --- frequency response ---------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class FrequencyResponseEstimate:
    """An estimated frequency response y/u at ``freq_hz`` [Hz].

    ``response`` is complex (output units per input unit); ``coherence`` (H1 only) is the
    magnitude-squared coherence γ² in [0, 1]; ``std`` (periodic only) the standard error of
    ``response`` from the scatter between periods; ``n_averages`` the segments or periods
    averaged; ``method`` ``"welch-h1"`` or ``"periodic"``.
    """

    freq_hz: np.ndarray
    response: np.ndarray
    method: str
    n_averages: int
    coherence: np.ndarray | None = None
    std: np.ndarray | None = None

    @property
    def magnitude(self) -> np.ndarray:
        return np.abs(self.response)

    @property
    def magnitude_db(self) -> np.ndarray:
        return 20 * np.log10(np.maximum(np.abs(self.response), 1e-300))

    @property
    def phase_deg(self) -> np.ndarray:
        return np.degrees(np.unwrap(np.angle(self.response)))

    @property
    def resolution_hz(self) -> float:
        """The spacing of the frequency grid [Hz]."""
        return float(np.median(np.diff(self.freq_hz))) if self.freq_hz.size > 1 else math.nan


def _pair(u, y) -> tuple[np.ndarray, np.ndarray]:
    u = np.asarray(u, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if u.size != y.size:
        raise ValueError(f"u and y differ in length: {u.size} and {y.size} samples")
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(y))):
        raise ValueError("u and y must be finite")
    return u, y


def frf_welch(u, y, sample_rate_hz: float, *, nperseg: int = 4096, window: str = "hann",
              band_hz=None) -> FrequencyResponseEstimate:
    r"""The H1 estimate :math:`\hat H = \hat P_{uy}/\hat P_{uu}` by Welch averaging (PRBN).

    ``scipy.signal.csd``/``welch`` with ``window`` and 50 % overlap; the coherence
    :math:`\gamma^2 = |P_{uy}|^2/(P_{uu}P_{yy})` says how much of the output is explained
    linearly by the input (noise and nonlinearity lower it). The frequency resolution is
    f_s/``nperseg``; the window spreads a resonance over its main lobe, which flattens the
    sharp, lightly damped peaks of the beam when their half-power width 2ζf is not much
    wider than that.

    Parameters
    ----------
    u, y : array_like
        Input and output records, same length.
    sample_rate_hz : float
        Sample rate f_s [Hz].
    nperseg : int
        Samples per segment (≤ the record length).
    window : str
        The segments' window (``scipy.signal.get_window`` name).
    band_hz : (float, float), optional
        Keep only the frequencies in this band [Hz].

    Returns
    -------
    FrequencyResponseEstimate
        Ĥ at the positive frequencies of the segment DFT [Hz] (output units per input
        unit), with the coherence, method ``"welch-h1"``.

    Raises
    ------
    ValueError
        If ``nperseg`` is longer than the record (and, from the checks, for records of
        different length or non-finite samples).
    """
    u, y = _pair(u, y)
    fs = _positive("sample_rate_hz", sample_rate_hz, "Hz")
    seg = _whole("nperseg", nperseg)
    if seg > u.size:
        raise ValueError(f"nperseg = {seg} samples: longer than the record ({u.size})")
    kw = dict(fs=fs, window=window, nperseg=seg, noverlap=seg // 2, detrend="constant")
    f, puy = signal.csd(u, y, **kw)
    _, puu = signal.welch(u, **kw)
    _, pyy = signal.welch(y, **kw)
    with np.errstate(divide="ignore", invalid="ignore"):
        h = puy / puu
        coh = np.abs(puy) ** 2 / (puu * pyy)
    keep = _band(f, band_hz) & (puu > 0) & (f > 0)    # DC: removed by the detrending
    n_avg = 1 + (u.size - seg) // (seg - seg // 2)
    return FrequencyResponseEstimate(f[keep], h[keep], "welch-h1", n_avg,
                                     coherence=np.clip(coh[keep].real, 0.0, 1.0))


def frf_periodic(u, y, period_samples: int, sample_rate_hz: float, lines=None, *,
                 skip_periods: int = 1, n_periods: int | None = None) -> FrequencyResponseEstimate:
    r"""The DFT-ratio estimate for a periodic input: :math:`\hat H(k) = \bar Y(k)/\bar U(k)`.

    The record is cut into periods of N samples; the first ``skip_periods`` are dropped (the
    transient of switching the signal on), the DFT of each remaining period is taken and
    averaged, and the ratio taken at the excited lines. With a whole number of periods the
    DFT has no leakage: each line is the steady-state response at exactly that frequency.
    The standard error :math:`\sigma_{\hat H} = s_Y/(|\bar U|\sqrt{P})` comes from the
    scatter s_Y of the P periods' output spectra (the input repeats exactly).

    Parameters
    ----------
    u, y : array_like
        Input and output records, same length (a whole number of periods is used).
    period_samples : int
        N, samples per period of the input.
    sample_rate_hz : float
        Sample rate f_s [Hz].
    lines : array_like of int, optional
        The excited lines; default those where the input's DFT is not negligible.
    skip_periods : int
        Leading periods dropped (≥ 0).
    n_periods : int, optional
        Periods averaged after those skipped (default all that remain).

    Returns
    -------
    FrequencyResponseEstimate
        Ĥ at the lines' frequencies k f_s/N [Hz] (output units per input unit), with its
        standard error (NaN for a single period), method ``"periodic"``.

    Raises
    ------
    ValueError
        If the record does not hold ``skip_periods`` + ``n_periods`` periods.
    """
    u, y = _pair(u, y)
    n = _whole("period_samples", period_samples)
    fs = _positive("sample_rate_hz", sample_rate_hz, "Hz")
    check_count("skip_periods", skip_periods, minimum=0)
    total = u.size // n
    available = total - skip_periods
    p = available if n_periods is None else _whole("n_periods", n_periods)
    if available < 1 or p > available:
        raise ValueError(f"the record holds {total} periods of {n} samples: cannot skip "
                         f"{skip_periods} and average {p}")
    start = skip_periods * n
    U = np.fft.rfft(u[start:start + p * n].reshape(p, n), axis=1)
    Y = np.fft.rfft(y[start:start + p * n].reshape(p, n), axis=1)
    Um, Ym = U.mean(axis=0), Y.mean(axis=0)
    if lines is None:
        mag = np.abs(Um)
        k = np.nonzero(mag > 1e-6 * mag.max())[0]
        k = k[k > 0]
    else:
        k = np.asarray(lines, dtype=int).ravel()
    std = (np.std(Y[:, k], axis=0, ddof=1) / (np.abs(Um[k]) * math.sqrt(p)) if p > 1
           else np.full(k.size, np.nan))
    return FrequencyResponseEstimate(k * fs / n, Ym[k] / Um[k], "periodic", p, std=std)


def model_frf(sys: ct.StateSpace, freq_hz, output: str, *, dt_s: float | None = None) -> np.ndarray:
    """A model's complex response from its (single) input to ``output`` at ``freq_hz`` [Hz].

    With ``dt_s`` the model is first discretised with a zero-order hold
    (``control.c2d``): that is the response sampled data measure, command samples held by
    the D/A to sensor samples (it differs from the continuous one by the hold's half-sample
    delay and aliasing, visible near the Nyquist frequency).

    Parameters
    ----------
    sys : control.StateSpace
        The model, single input, with named outputs (e.g. :func:`beamlab.plant.plant`).
    freq_hz : array_like
        Frequencies [Hz].
    output : str
        The output label (e.g. ``"gauge0"``).
    dt_s : float, optional
        Sample period [s] of the zero-order-hold discretisation; None: the continuous model.

    Returns
    -------
    numpy.ndarray of complex
        The response at each frequency (output units per input unit).

    Raises
    ------
    ValueError
        If the model has no output ``output``.
    """
    if output not in sys.output_labels:
        raise ValueError(f"output = {output!r}: the model has {', '.join(sys.output_labels)}")
    j = sys.output_labels.index(output)
    model = sys if dt_s is None else ct.c2d(sys, _positive("dt_s", dt_s, "s"), method="zoh")
    f = np.asarray(freq_hz, dtype=float).ravel()
    resp = ct.frequency_response(model[j, 0], 2 * np.pi * f)
    return np.asarray(resp.complex).reshape(-1)


def frf_error_db(estimate: FrequencyResponseEstimate, truth, band_hz=None) -> float:
    """RMS over the band of 20 log10(|Ĥ|/|H|) [dB]: a single number for a Bode estimate's
    quality (bias and scatter together) against the true response ``truth`` at
    ``estimate.freq_hz``.

    Parameters
    ----------
    estimate : FrequencyResponseEstimate
        The estimate Ĥ.
    truth : array_like of complex
        The true response H at ``estimate.freq_hz`` (e.g. :func:`model_frf`).
    band_hz : (float, float), optional
        Only the frequencies in this band [Hz] (a bound may be None); default all.

    Returns
    -------
    float
        The RMS magnitude error [dB].

    Raises
    ------
    ValueError
        If ``truth`` does not have one value per frequency of the estimate.
    """
    truth = np.asarray(truth).ravel()
    if truth.size != estimate.freq_hz.size:
        raise ValueError(f"truth has {truth.size} values for {estimate.freq_hz.size} "
                         "frequencies")
    keep = _band(estimate.freq_hz, band_hz)
    ratio = np.abs(estimate.response[keep]) / np.abs(truth[keep])
    return float(np.sqrt(np.mean((20 * np.log10(ratio)) ** 2)))


def peak_height_error_db(estimate: FrequencyResponseEstimate, truth, freq_hz, *,
                         half_width_hz: float = 0.4) -> np.ndarray:
    """For each resonance in ``freq_hz`` [Hz]: 20 log10 of the estimate's highest |Ĥ| over
    the truth's highest |H| within ±``half_width_hz`` [dB] — how well a Bode estimate keeps
    the height of a sharp peak (a window's leakage and friction lower it).

    Parameters
    ----------
    estimate : FrequencyResponseEstimate
        The estimate Ĥ.
    truth : array_like of complex
        The true response H at ``estimate.freq_hz``.
    freq_hz : float or array_like
        The resonance frequencies [Hz].
    half_width_hz : float
        Half width of the window searched around each resonance [Hz].

    Returns
    -------
    numpy.ndarray
        One peak-height error per resonance [dB] (negative: the estimate's peak is lower).

    Raises
    ------
    ValueError
        If ``truth`` does not have one value per frequency of the estimate, or no
        frequency of the estimate lies within ±``half_width_hz`` of a resonance.
    """
    truth = np.abs(np.asarray(truth)).ravel()
    if truth.size != estimate.freq_hz.size:
        raise ValueError(f"truth has {truth.size} values for {estimate.freq_hz.size} "
                         "frequencies")
    _positive("half_width_hz", half_width_hz, "Hz")
    out = []
    for f in np.atleast_1d(np.asarray(freq_hz, dtype=float)):
        near = np.abs(estimate.freq_hz - f) <= half_width_hz
        if not near.any():
            raise ValueError(f"freq_hz = {f!r} Hz: no estimate within ±{half_width_hz} Hz")
        out.append(20 * math.log10(estimate.magnitude[near].max() / truth[near].max()))
    return np.array(out)


# --- modal parameters -----------------------------------------------------------------------

def peak_frequencies(estimate: FrequencyResponseEstimate, n_peaks: int, *, band_hz=None,
                     min_prominence_db: float = 6.0, interpolate: bool = True,
                     max_rel_std: float = 0.05, min_coherence: float = 0.5) -> np.ndarray:
    """The frequencies [Hz] of the ``n_peaks`` most prominent peaks of |Ĥ|, ascending (§3.8.1).

    "Since each mode is very poorly damped … the experimentally obtained bode magnitude plot
    peak locations determine the oscillation frequencies" (§3.8.1). Peaks are found by
    ``scipy.signal.find_peaks`` on the magnitude in dB with a minimum prominence; each is
    refined by fitting a parabola through the dB values of the peak line and its two
    neighbours (a lightly damped resonance is close to a parabola in dB near its top), which
    places it between the lines. Without interpolation the error is up to half the
    frequency spacing. The peak of |H| lies at f√(1 − 2ζ²), within 0.06 % of f for ζ < 0.025.

    Noise makes peaks of its own, largest next to the deep antiresonances where the output
    is small: a candidate is kept only where the estimate is reliable, its relative standard
    error below ``max_rel_std`` (periodic estimates) or its coherence at least
    ``min_coherence`` (Welch estimates).

    Parameters
    ----------
    estimate : FrequencyResponseEstimate
        The Bode estimate Ĥ.
    n_peaks : int
        How many peaks to return.
    band_hz : (float, float), optional
        Search only this band [Hz] (a bound may be None); default all frequencies.
    min_prominence_db : float
        Least prominence of a peak [dB].
    interpolate : bool
        Refine each peak by the parabola through three lines.
    max_rel_std : float
        Largest relative standard error of a kept peak (periodic estimates).
    min_coherence : float
        Least coherence γ² of a kept peak (Welch estimates).

    Returns
    -------
    numpy.ndarray, shape (n_peaks,)
        The peak frequencies [Hz], ascending.

    Raises
    ------
    ValueError
        If fewer than ``n_peaks`` peaks are prominent and reliable enough.
    """
    n = _whole("n_peaks", n_peaks)
    f = estimate.freq_hz
    db = estimate.magnitude_db
    keep = np.nonzero(_band(f, band_hz))[0]
    f_b, db_b = f[keep], db[keep]
    idx, props = signal.find_peaks(db_b, prominence=float(min_prominence_db))
    if estimate.std is not None:
        rel = estimate.std[keep][idx] / estimate.magnitude[keep][idx]
        ok = ~(rel > max_rel_std)          # NaN (one period: no scatter known) passes
    elif estimate.coherence is not None:
        ok = estimate.coherence[keep][idx] >= min_coherence
    else:
        ok = np.ones(idx.size, dtype=bool)
    idx, props = idx[ok], {k: v[ok] for k, v in props.items()}
    if idx.size < n:
        raise ValueError(f"n_peaks = {n}: only {idx.size} peaks with a prominence of at least "
                         f"{min_prominence_db} dB in the band")
    best = np.sort(idx[np.argsort(props["prominences"])[::-1][:n]])
    out = []
    for i in best:
        fi = f_b[i]
        if interpolate and 0 < i < f_b.size - 1:
            a, b, c = db_b[i - 1], db_b[i], db_b[i + 1]
            denom = a - 2 * b + c
            shift = 0.5 * (a - c) / denom if denom < 0 else 0.0
            fi = fi + float(np.clip(shift, -0.5, 0.5)) * (f_b[i + 1] - f_b[i - 1]) / 2
        out.append(fi)
    return np.array(out)


@dataclass(frozen=True, eq=False)
class DecayFit:
    r"""The decay-envelope fit of one free decay (eq. 3.75).

    ``time_constant_s`` τ of the fitted envelope e^{−t/τ}; ``damped_freq_hz`` the
    oscillation frequency of the decay (slope of the analytic signal's phase); ``freq_hz``
    the natural frequency :math:`\omega_n = \sqrt{\omega_d^2 + 1/\tau^2}`; ``damping_ratio``
    ζ = 1/(τ ω_n) (eq. 3.75). ``t_s``, ``signal``, ``envelope`` the analysed decay (after
    ``t_off_s``; band-passed if ``bandpass_hz`` is not None); ``fit_window_s`` the fitted
    span; ``fit_amplitude`` the fitted envelope's value at t_off; ``coulomb_offset`` c of the
    viscous + Coulomb envelope (0 for the plain exponential).
    """

    t_off_s: float
    time_constant_s: float
    damping_ratio: float
    freq_hz: float
    damped_freq_hz: float
    t_s: np.ndarray
    signal: np.ndarray
    envelope: np.ndarray
    fit_window_s: tuple[float, float]
    fit_amplitude: float
    bandpass_hz: tuple[float, float] | None
    coulomb_offset: float = 0.0

    def fitted_envelope(self, t_s=None) -> np.ndarray:
        """The fitted envelope (A + c) e^{−(t − t_off)/τ} − c at ``t_s`` (default the decay's
        times); c = ``coulomb_offset`` is 0 for the plain exponential of eq. 3.75.

        Parameters
        ----------
        t_s : array_like, optional
            Times [s]; default ``self.t_s``.

        Returns
        -------
        numpy.ndarray
            The envelope at ``t_s`` (units of the analysed signal).
        """
        t = self.t_s if t_s is None else np.asarray(t_s, dtype=float)
        c = self.coulomb_offset
        return (self.fit_amplitude + c) * np.exp(-(t - self.t_off_s) / self.time_constant_s) - c


def decay_envelope(t_s, y, t_off_s: float, freq_hz: float, *, bandpass: bool = False,
                   half_bandwidth: float = 0.2, order: int = 2, settle_s: float | None = None,
                   floor: float = 0.1, end_s: float | None = None,
                   coulomb: bool = False) -> DecayFit:
    r"""The damping ratio from the envelope of a free decay (thesis §3.8.2, eq. 3.75).

    "A sinusoid was applied at the corresponding center frequency until a steady state
    situation was reached and then abruptly removed at time t_1; the envelope of each sensor
    response after t_1 exponentially decays with a time constant τ_i given by
    :math:`1/\tau_i = \zeta_i\omega_i` (3.75)".

    The envelope is the magnitude of the analytic signal (``scipy.signal.hilbert``) of the
    mean-free record; log(envelope) is fitted by a straight line (least squares) from
    ``t_off_s + settle_s`` until the envelope first falls below ``floor`` × its value there
    (or ``end_s``). With ``bandpass`` the record is first filtered by a Butterworth band
    pass of ``order`` around ``freq_hz`` (±``half_bandwidth`` × freq_hz), forward and
    backward (``scipy.signal.sosfiltfilt``, zero phase), §3.8.4 item 3: it removes the other
    modes, the rigid-body drift and the harmonics friction adds. On a steady decay
    e^{−t/τ}cos ωt a zero-phase filter whose band is much wider than the mode's half-power
    width 2ζf acts as a gain (within 0.1 % of its gain on cos ωt for ±20 % bands), which
    changes neither τ nor, with ``coulomb``, the fitted τ of the viscous + Coulomb envelope
    (a gain on each part only changes A_0 and k). Near the switch-off it does change the
    envelope: running forward and backward it smears the edge both ways in time, and the
    smear dies out only at the rate of the filter's slowest pole. The plain exponential
    barely notices the residue, but the viscous + Coulomb envelope's third parameter reads
    its curvature as friction (about +1 % on ζ of a clean decay with the lab's friction if
    the fit started after three time constants 1/(πB), the former default). So ``settle_s``
    defaults to :func:`bandpass_settle_time`, when the edge's transient has fallen to
    :data:`SETTLE_RESIDUAL` (6.5/(πB) for order 2, B the bandwidth; at least two periods;
    without the band pass two periods).

    Hub Coulomb friction opposes the hub's motion with a constant torque, so each cycle it
    takes energy in proportion to the amplitude (viscous damping: to its square); with the
    mode's energy ∝ A², it removes a fixed *amplitude* per cycle — the envelope shrinks at
    a constant rate k besides the viscous e^{−t/τ}: the plain exponential then reads too
    much damping, most at small amplitudes. With ``coulomb`` the envelope is fitted
    (``scipy.optimize.curve_fit``) by the solution of dA/dt = −A/τ − k,
    :math:`A(t) = (A_0 + k\tau)e^{-t/\tau} - k\tau`, and τ is the viscous part alone — a
    way to "estimate the coulomb friction and include corresponding … compensation during
    the identification" (§3.8.4 item 2).

    Parameters
    ----------
    t_s, y : array_like
        Times [s] and the sensor record (any units).
    t_off_s : float
        When the dwell sinusoid was switched off [s].
    freq_hz : float
        The dwell (mode centre) frequency [Hz]: the band-pass centre.
    bandpass : bool
        Filter first (§3.8.4 item 3).
    half_bandwidth : float
        The pass band's half width as a fraction of ``freq_hz`` (0.2: ±20 %).
    order : int
        Butterworth order of the band pass (``scipy.signal.butter``).
    settle_s : float, optional
        Time after ``t_off_s`` before the fit starts [s] (default above: with ``bandpass``
        :func:`bandpass_settle_time` of the pass band, at least two periods of
        ``freq_hz``; without, two periods).
    floor : float
        The fit ends where the envelope has fallen to this fraction of its start.
    end_s : float, optional
        Latest time fitted [s] (default: just before the record's end).
    coulomb : bool
        Fit the viscous + Coulomb envelope instead of the plain exponential.

    Returns
    -------
    DecayFit

    Raises
    ------
    ValueError
        For a switch-off outside the record, a decay too short to fit (a narrow band pass
        may need longer to settle than the record lasts), or an envelope that does not
        decay.
    """
    prep = _decay_prepare(t_s, y, t_off_s, freq_hz, bandpass, half_bandwidth, order, settle_s,
                          floor, end_s)
    return _decay_fit(prep, coulomb)


def decay_fits(t_s, y, t_off_s: float, freq_hz: float, **kwargs) -> tuple[DecayFit, DecayFit]:
    """Both fits of :func:`decay_envelope` — the plain exponential and the viscous + Coulomb
    envelope — from one filtering and one analytic signal (same keyword arguments, without
    ``coulomb``).

    Parameters
    ----------
    t_s, y : array_like
        Times [s] and the sensor record (any units).
    t_off_s : float
        When the dwell sinusoid was switched off [s].
    freq_hz : float
        The dwell frequency [Hz].
    **kwargs
        ``bandpass`` (default False), ``half_bandwidth``, ``order``, ``settle_s``, ``floor``,
        ``end_s``, as for :func:`decay_envelope`.

    Returns
    -------
    (DecayFit, DecayFit)
        The plain exponential fit and the viscous + Coulomb fit.

    Raises
    ------
    ValueError
        For a keyword :func:`decay_envelope` does not take (besides ``coulomb``), and for
        the same reasons as :func:`decay_envelope`.
    """
    kwargs.setdefault("bandpass", False)
    names = ("bandpass", "half_bandwidth", "order", "settle_s", "floor", "end_s")
    unknown = set(kwargs) - set(names)
    if unknown:
        raise ValueError(f"decay_fits: unknown arguments {sorted(unknown)}")
    defaults = dict(half_bandwidth=0.2, order=2, settle_s=None, floor=0.1, end_s=None)
    defaults.update(kwargs)
    prep = _decay_prepare(t_s, y, t_off_s, freq_hz, *(defaults[n] for n in names))
    return _decay_fit(prep, False), _decay_fit(prep, True)


def bandpass_settle_time(bandwidth_hz: float, *, order: int = 2,
                         residual: float = SETTLE_RESIDUAL) -> float:
    r"""How long a Butterworth band pass takes to forget a switch-off edge [s].

    A band pass of ``order`` n (``scipy.signal.butter(n, …, btype="bandpass")``, 2n poles)
    and width B [Hz] has, near its centre, the poles of the low-pass prototype scaled by
    πB (half the width in rad/s): the slowest decays at the rate :math:`\pi B\sin(\pi/2n)`.
    Run forward and backward (``sosfiltfilt``) it smears the switch-off edge of a dwell
    both ways in time, and that smear dies out at the same rate. So the residue falls to
    ``residual`` of the edge after

    .. math:: t_s = \frac{\ln(1/r)}{\pi B\,\sin(\pi/2n)}

    (6.5/(πB) for n = 2 and r = 1 %). :func:`decay_envelope` starts its fit no earlier.

    Parameters
    ----------
    bandwidth_hz : float
        Width B of the pass band, upper minus lower edge [Hz].
    order : int
        Butterworth order n of the band pass.
    residual : float
        Fraction r of the edge's transient left when the fit starts, in (0, 1).

    Returns
    -------
    float
        The settle time t_s [s].

    Raises
    ------
    ValueError
        For a non-positive ``bandwidth_hz``, an ``order`` that is not a whole number ≥ 1 or
        a ``residual`` outside (0, 1).
    """
    b = _positive("bandwidth_hz", bandwidth_hz, "Hz")
    n = _whole("order", order)
    if not (isinstance(residual, (int, float, np.floating)) and 0 < residual < 1):
        raise ValueError(f"residual = {residual!r}: must lie in (0, 1) (a fraction of the "
                         "edge's transient)")
    return math.log(1.0 / residual) / (math.pi * b * math.sin(math.pi / (2 * n)))


@lru_cache(maxsize=64)
def _bandpass_sos(order: int, lo: float, hi: float, fs: float) -> np.ndarray:
    return signal.butter(order, (lo, hi), btype="bandpass", fs=fs, output="sos")


def _decay_prepare(t_s, y, t_off_s, freq_hz, bandpass, half_bandwidth, order, settle_s, floor,
                   end_s) -> dict:
    t, yv = _pair(t_s, y)
    f0 = _positive("freq_hz", freq_hz, "Hz")
    fs = 1.0 / float(np.median(np.diff(t)))
    if not t[0] <= t_off_s < t[-1]:
        raise ValueError(f"t_off_s = {t_off_s!r} s lies outside the record "
                         f"[{t[0]:.3g}, {t[-1]:.3g}] s")
    if not 0 < floor < 1:
        raise ValueError(f"floor = {floor!r}: must lie in (0, 1)")
    x = yv - np.mean(yv[t >= t_off_s + 0.8 * (t[-1] - t_off_s)])   # offset: the decay's tail
    band = None
    if bandpass:
        if not 0 < half_bandwidth < 1:
            raise ValueError(f"half_bandwidth = {half_bandwidth!r}: must lie in (0, 1) "
                             "(a fraction of freq_hz)")
        band = (f0 * (1 - half_bandwidth), min(f0 * (1 + half_bandwidth), 0.99 * fs / 2))
        sos = _bandpass_sos(_whole("order", order), band[0], band[1], round(fs, 9))
        x = signal.sosfiltfilt(sos, x)
        default_settle = max(bandpass_settle_time(band[1] - band[0], order=order), 2.0 / f0)
    else:
        default_settle = 2.0 / f0
    settle = default_settle if settle_s is None else float(settle_s)
    after = t >= t_off_s
    td, xd = t[after], x[after]
    analytic = signal.hilbert(xd)
    env = np.abs(analytic)
    # Skip the edge at the end too: the Hilbert transform of a cut record rings there.
    stop = td[-1] - max(2.0 / f0, 0.02 * (td[-1] - td[0])) if end_s is None else float(end_s)
    start_i = int(np.searchsorted(td, t_off_s + settle))
    stop_i = int(np.searchsorted(td, stop))
    if stop_i - start_i < 10:
        raise ValueError(f"the decay after t_off_s = {t_off_s} s is too short to fit "
                         f"(settle {settle:.3g} s, end {stop:.3g} s)")
    # The envelope after the settle time, smoothed over a period, decides where to stop.
    win = max(1, int(round(fs / f0)))
    smooth = np.convolve(env[start_i:stop_i], np.ones(win) / win, mode="same")
    below = np.nonzero(smooth < floor * smooth[min(win, smooth.size - 1)])[0]
    below = below[below > win]
    if below.size:
        stop_i = start_i + int(below[0])
    if stop_i - start_i < 10:
        raise ValueError("the envelope falls below the floor at once: no decay to fit")
    return dict(t_off=float(t_off_s), td=td, xd=xd, env=env, analytic=analytic,
                sl=slice(start_i, stop_i), band=band)


def _decay_fit(prep: dict, coulomb: bool) -> DecayFit:
    td, env, sl, t_off = prep["td"], prep["env"], prep["sl"], prep["t_off"]
    tt, ee = td[sl] - t_off, env[sl]
    slope, intercept = np.polyfit(tt, np.log(np.maximum(ee, 1e-300)), 1)
    if not slope < 0:
        raise ValueError(f"the envelope does not decay (fitted rate {-slope:.3g} 1/s): no "
                         "damping to identify")
    tau = -1.0 / slope
    amp0, offset = math.exp(intercept), 0.0
    if coulomb:
        # Viscous plus Coulomb damping: dA/dt = -A/tau - k gives A = (A0 + k tau) e^{-t/tau}
        # - k tau, an exponential sinking towards a negative offset -c (c = k tau >= 0).
        def model(tv, a, rate, c):
            return (a + c) * np.exp(-rate * tv) - c

        def jac(tv, a, rate, c):
            e = np.exp(-rate * tv)
            return np.column_stack([e, -(a + c) * tv * e, e - 1.0])

        try:
            (a, rate, c), _ = optimize.curve_fit(
                model, tt, ee, p0=(amp0, 1.0 / tau, 0.0), jac=jac,
                bounds=([0.0, 1e-9, 0.0], [np.inf, np.inf, np.inf]))
        except RuntimeError as exc:
            raise ValueError(f"the viscous + Coulomb envelope fit did not converge: {exc}") \
                from None
        tau, amp0, offset = 1.0 / rate, float(a), float(c)
    phase = np.unwrap(np.angle(prep["analytic"][sl]))
    wd = abs(np.polyfit(td[sl], phase, 1)[0])
    wn = math.sqrt(wd**2 + 1.0 / tau**2)
    return DecayFit(t_off_s=t_off, time_constant_s=float(tau),
                    damping_ratio=float(1.0 / (tau * wn)), freq_hz=wn / (2 * math.pi),
                    damped_freq_hz=wd / (2 * math.pi), t_s=td, signal=prep["xd"], envelope=env,
                    fit_window_s=(float(td[sl.start]), float(td[sl.stop - 1])),
                    fit_amplitude=amp0, bandpass_hz=prep["band"], coulomb_offset=offset)


def steady_gain(t_s, u, y, freq_hz: float, window_s) -> complex:
    r"""The complex gain Y/U at ``freq_hz`` from a steady sine dwell (§3.8.3).

    Both records are fitted over ``window_s`` = (t_start, t_end) by least squares with
    :math:`a\cos\omega t + b\sin\omega t + c` (the offset c is discarded); the gain is the
    ratio of the phasors a − jb.

    Parameters
    ----------
    t_s, u, y : array_like
        Times [s], input and output records, same length.
    freq_hz : float
        The dwell frequency [Hz].
    window_s : (float, float)
        The steady part of the dwell fitted, (t_start, t_end) [s].

    Returns
    -------
    complex
        The gain Y/U (output units per input unit).

    Raises
    ------
    ValueError
        If the window holds fewer than 4 samples or the input has no component at
        ``freq_hz`` there.
    """
    t, uv = _pair(t_s, u)
    _, yv = _pair(t_s, y)
    w = 2 * math.pi * _positive("freq_hz", freq_hz, "Hz")
    t0, t1 = (float(v) for v in window_s)
    sel = (t >= t0) & (t <= t1)
    if sel.sum() < 4:
        raise ValueError(f"window_s = {window_s!r} s holds fewer than 4 samples")
    M = np.column_stack([np.cos(w * t[sel]), np.sin(w * t[sel]), np.ones(sel.sum())])
    cu = np.linalg.lstsq(M, uv[sel], rcond=None)[0]
    cy = np.linalg.lstsq(M, yv[sel], rcond=None)[0]
    pu, py = complex(cu[0], -cu[1]), complex(cy[0], -cy[1])
    if pu == 0:
        raise ValueError("the input has no component at freq_hz in the window")
    return py / pu


def modal_gain(gain: complex, dwell_freq_hz: float, freq_hz: float, damping_ratio: float) -> complex:
    r"""The modal input/output gain b_i c_ij of an isolated mode from a dwell gain (§3.8.3).

    Near an isolated, lightly damped mode the response is
    :math:`H(j\omega) \approx r/(\omega_i^2 - \omega^2 + 2j\zeta_i\omega_i\omega)` with the
    residue r = b_i c_ij (the product of the mode's rows of B and C, invariant under the
    mode's scaling). So :math:`r = H(j\omega)(\omega_i^2 - \omega^2 + 2j\zeta_i\omega_i\omega)`
    at the dwell frequency ω. It is returned complex: for the modal model r is real, so its
    phase measures what the model leaves out (the sample-and-hold delay, the gauge
    conditioner's low pass, the other modes).

    Parameters
    ----------
    gain : complex
        The dwell gain H(jω) (:func:`steady_gain`; output units per input unit).
    dwell_freq_hz : float
        The dwell frequency ω/2π [Hz].
    freq_hz : float
        The mode's natural frequency ω_i/2π [Hz].
    damping_ratio : float
        The mode's damping ratio ζ_i.

    Returns
    -------
    complex
        The residue r = b_i c_ij (output units per input unit, per s²).
    """
    w = 2 * math.pi * _positive("dwell_freq_hz", dwell_freq_hz, "Hz")
    wi = 2 * math.pi * _positive("freq_hz", freq_hz, "Hz")
    z = float(damping_ratio)
    return complex(gain) * (wi**2 - w**2 + 2j * z * wi * w)


@dataclass(frozen=True)
class IdentifiedMode:
    """One flexible mode as identified: f_i [Hz] (peak picking), ζ_i and τ_i [s] (decay
    envelope, eq. 3.75), the decay's own frequency [Hz] and the complex modal gain
    b_i c_ij of the sensor used (§3.8.3, :func:`modal_gain`; output units per command unit
    per s²)."""

    mode: int
    freq_hz: float
    damping_ratio: float
    time_constant_s: float
    decay_freq_hz: float
    modal_gain: complex


@dataclass(frozen=True)
class Identification:
    """The identified modal parameters (§3.8) and how they were obtained."""

    modes: tuple[IdentifiedMode, ...]
    sensor: str
    frf_method: str
    bandpass: bool
    coulomb: bool
    resolution_hz: float

    @property
    def freq_hz(self) -> np.ndarray:
        return np.array([m.freq_hz for m in self.modes])

    @property
    def damping_ratio(self) -> np.ndarray:
        return np.array([m.damping_ratio for m in self.modes])

    @property
    def modal_gain(self) -> np.ndarray:
        return np.array([m.modal_gain for m in self.modes])


def identify_modes(frf_record, dwell_records, *, sensor: str = "gauge0", bandpass: bool = True,
                   coulomb: bool = False, n_modes: int | None = None) -> Identification:
    """The thesis's procedure (§3.8.1–3.8.3) on lab records (:mod:`beamlab.labdata`).

    1. f_i: :func:`peak_frequencies` of the frequency response from ``frf_record`` (a
       multisine record: :func:`frf_periodic`, first period skipped; a PRBN record:
       :func:`frf_welch` with 4096-sample segments), command → ``sensor``;
    2. ζ_i, τ_i: :func:`decay_envelope` of each dwell record's ``sensor`` after its switch-off
       (band-passed with ``bandpass``, the viscous + Coulomb envelope with ``coulomb``);
    3. the modal gain: :func:`steady_gain` over the last third of the dwell, then
       :func:`modal_gain` with the identified f_i, ζ_i.

    Parameters
    ----------
    frf_record : beamlab.labdata.LabRecord
        The broadband (multisine or PRBN) record.
    dwell_records : iterable of beamlab.labdata.LabRecord
        One sine-dwell record per mode, ascending (``meta`` has ``dwell_freq_hz`` and
        ``t_off_s``).
    sensor : str
        The sensor signal analysed (``"gauge0"``, ``"hub_angle"``, ...).
    bandpass : bool
        Band-pass each decay before the envelope fit (§3.8.4 item 3).
    coulomb : bool
        Fit the viscous + Coulomb envelope.
    n_modes : int, optional
        Modes identified; default the number of dwell records.

    Returns
    -------
    Identification
        f_i [Hz], ζ_i, τ_i [s] and the modal gains of modes 1…n.

    Raises
    ------
    ValueError
        If ``n_modes`` exceeds the number of dwell records (and from the steps, e.g. too few
        peaks).
    """
    dwell = tuple(dwell_records)
    n = len(dwell) if n_modes is None else _whole("n_modes", n_modes)
    if n > len(dwell):
        raise ValueError(f"n_modes = {n}: only {len(dwell)} dwell records")
    est = lab_frf(frf_record, sensor)
    peaks = peak_frequencies(est, n, band_hz=(0.5 * est.resolution_hz * 4, None))
    modes = []
    for i, (rec, f_peak) in enumerate(zip(dwell[:n], peaks), start=1):
        f_dwell = float(rec.meta["dwell_freq_hz"])
        t_off = float(rec.meta["t_off_s"])
        fit = decay_envelope(rec.t_s, rec.signal(sensor), t_off, f_dwell, bandpass=bandpass,
                             coulomb=coulomb)
        g = steady_gain(rec.t_s, rec.signal("command"), rec.signal(sensor), f_dwell,
                        (t_off * 2 / 3, t_off - 1.0 / rec.sample_rate_hz))
        modes.append(IdentifiedMode(i, float(f_peak), fit.damping_ratio, fit.time_constant_s,
                                    fit.freq_hz, modal_gain(g, f_dwell, f_peak,
                                                            fit.damping_ratio)))
    return Identification(tuple(modes), sensor, est.method, bool(bandpass), bool(coulomb),
                          est.resolution_hz)


def lab_frf(record, sensor: str = "gauge0", *, n_periods: int | None = None,
            n_samples: int | None = None, nperseg: int = 4096) -> FrequencyResponseEstimate:
    """The frequency response command → ``sensor`` of a lab record: :func:`frf_periodic`
    for a multisine (its ``period_samples`` and ``lines``, first period skipped, ``n_periods``
    averaged), :func:`frf_welch` for PRBN (the first ``n_samples``, segments of ``nperseg``
    samples or the whole record if shorter; every positive frequency of the segment DFT).

    Parameters
    ----------
    record : beamlab.labdata.LabRecord
        A broadband lab record (multisine or PRBN).
    sensor : str
        The output signal.
    n_periods : int, optional
        Periods averaged (multisine); default all after the first.
    n_samples : int, optional
        Leading samples used (PRBN); default all.
    nperseg : int
        Welch segment length (PRBN) [samples].

    Returns
    -------
    FrequencyResponseEstimate
        The estimate command → ``sensor`` (sensor units per D/A command unit).
    """
    u, y = record.signal("command"), record.signal(sensor)
    if "period_samples" in record.meta:
        return frf_periodic(u, y, record.meta["period_samples"], record.sample_rate_hz,
                            record.meta["lines"], skip_periods=1, n_periods=n_periods)
    m = u.size if n_samples is None else _whole("n_samples", n_samples)
    return frf_welch(u[:m], y[:m], record.sample_rate_hz, nperseg=min(nperseg, m))


# --- helpers ------------------------------------------------------------------------------------

def _band(f, band_hz) -> np.ndarray:
    if band_hz is None:
        return np.ones(np.shape(f), dtype=bool)
    lo, hi = band_hz
    lo = -np.inf if lo is None else float(lo)
    hi = np.inf if hi is None else float(hi)
    return (f >= lo) & (f <= hi)


def _whole(name: str, value) -> int:
    return check_count(name, value, minimum=1)


def _positive(name: str, value, unit: str) -> float:
    return check_value(name, value, "positive", unit)
