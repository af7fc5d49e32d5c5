"""The identification toolkit (thesis §3.8): test signals, frequency-response estimates,
peak picking, the decay envelope of eq. 3.75, modal gains — on signals whose answers are
known in closed form, independently of the lab data."""
import math

import control as ct
import numpy as np
import pytest
from scipy import signal

from beamlab import identification as ident

FS = 500.0


def test_prbn_levels_and_period():
    """±A, crest factor 1, and the m-sequence repeats with period 2^nbits - 1."""
    u = ident.prbn(3000, 2.5, nbits=10)
    assert set(np.unique(u)) == {-2.5, 2.5}
    assert ident.crest_factor(u) == pytest.approx(1.0)
    np.testing.assert_array_equal(u[:1023], u[1023:2046])
    held = ident.prbn(40, 1.0, clock_divider=4, nbits=5)
    assert np.all(held.reshape(10, 4) == held.reshape(10, 4)[:, :1])
    with pytest.raises(ValueError, match="clock_divider"):
        ident.prbn(10, 1.0, clock_divider=0)


def test_multisine_spectrum_and_crest():
    """Flat amplitude at exactly the chosen lines, the RMS asked for; Schroeder and the
    crest iteration beat random phases, and one sinusoid has crest factor sqrt 2."""
    n = 1024
    lines = ident.multisine_lines(n, FS, (1.0, 60.0))
    assert lines[0] * FS / n >= 1.0 and lines[-1] * FS / n <= 60.0
    cf = {}
    for ph in ident.PHASES:
        x = ident.multisine(n, lines, phases=ph, rms=3.0, seed=1)
        X = np.abs(np.fft.rfft(x))
        assert np.sqrt(np.mean(x**2)) == pytest.approx(3.0)
        np.testing.assert_allclose(X[lines], X[lines][0], rtol=1e-9)
        mask = np.ones(X.size, bool)
        mask[lines] = False
        assert X[mask].max() < 1e-9 * X[lines][0]
        cf[ph] = ident.crest_factor(x)
    assert cf["crest"] < cf["schroeder"] < cf["random"]
    assert ident.crest_factor(ident.multisine(64, [3], phases="schroeder")) == pytest.approx(
        math.sqrt(2))
    x2 = ident.multisine(n, lines, n_periods=3)
    np.testing.assert_array_equal(x2[:n], x2[2 * n:])
    with pytest.raises(ValueError, match="phases"):
        ident.multisine(n, lines, phases="nice")
    with pytest.raises(ValueError, match="lines"):
        ident.multisine(n, [0, 5])


def _oscillator(f_hz=10.0, zeta=0.01, gain=1.0):
    w = 2 * math.pi * f_hz
    return ct.ss(ct.tf([gain * w**2], [1, 2 * zeta * w, w**2]), inputs=["u"], outputs=["y"])


def test_periodic_estimate_is_exact_without_noise():
    """A periodic multisine through an LTI system: the DFT ratio equals the ZOH model's
    response at every line (no leakage), and the scatter is zero."""
    sys = _oscillator(zeta=0.05)
    n = 2048
    lines = ident.multisine_lines(n, FS, (1.0, 50.0))
    u = ident.multisine(n, lines, n_periods=6, seed=3)
    d = ct.c2d(sys, 1 / FS, "zoh")
    y = ct.forced_response(d, U=u).outputs
    est = ident.frf_periodic(u, y, n, FS, lines, skip_periods=2)
    truth = ident.model_frf(sys, est.freq_hz, "y", dt_s=1 / FS)
    np.testing.assert_allclose(est.response, truth, rtol=2e-4)
    assert est.n_averages == 4 and np.all(est.std < 1e-3 * np.abs(truth))
    assert ident.frf_error_db(est, truth) < 1e-2


def test_welch_h1_and_peak_picking():
    """H1 of PRBN through a resonance finds the resonance within the line spacing, with a
    coherence near 1 away from it; peak picking refuses to invent missing peaks."""
    sys = _oscillator(12.3, 0.05)
    u = ident.prbn(2**14, 1.0, nbits=14)
    y = ct.forced_response(ct.c2d(sys, 1 / FS, "zoh"), U=u).outputs
    est = ident.frf_welch(u, y, FS, nperseg=2048)
    assert est.method == "welch-h1" and est.n_averages == 15
    f = ident.peak_frequencies(est, 1, band_hz=(1, 100))
    assert abs(f[0] - 12.3) < est.resolution_hz / 2
    assert np.median(est.coherence[(est.freq_hz > 1) & (est.freq_hz < 100)]) > 0.99
    with pytest.raises(ValueError, match="only 1 peaks"):
        ident.peak_frequencies(est, 2, band_hz=(1, 100))


def test_decay_envelope_recovers_damping_eq_3_75():
    """A free decay A e^{-ζωt} cos(ω_d t): τ = 1/(ζω) and ζ come back to 0.1 %, with and
    without the band pass; a second, distant mode is removed by it."""
    f, zeta = 17.8, 0.0097
    w = 2 * math.pi * f
    t = np.arange(0, 12, 1 / FS)
    t_off = 2.0
    s = np.where(t < t_off, np.cos(w * t), np.exp(-zeta * w * (t - t_off))
                 * np.cos(w * math.sqrt(1 - zeta**2) * (t - t_off) + w * t_off))
    for bp in (False, True):
        fit = ident.decay_envelope(t, s, t_off, f, bandpass=bp)
        assert fit.damping_ratio == pytest.approx(zeta, rel=1e-3)
        assert fit.time_constant_s == pytest.approx(1 / (zeta * w), rel=1e-3)
        assert fit.freq_hz == pytest.approx(f, rel=1e-4)
    other = 0.5 * np.cos(2 * math.pi * 7.15 * t)
    dirty = ident.decay_envelope(t, s + other, t_off, f, bandpass=False)
    clean = ident.decay_envelope(t, s + other, t_off, f, bandpass=True)
    assert abs(clean.damping_ratio / zeta - 1) < 0.01 < abs(dirty.damping_ratio / zeta - 1)


def test_coulomb_envelope():
    """An envelope (A + c) e^{-t/τ} - c: the plain fit overestimates the damping, the
    viscous + Coulomb fit recovers τ and c."""
    f, tau, c = 5.0, 2.0, 0.15
    t = np.arange(0, 12, 1 / FS)
    t_off = 1.0
    env = np.where(t < t_off, 1.0, np.maximum((1 + c) * np.exp(-(t - t_off) / tau) - c, 0))
    s = env * np.cos(2 * math.pi * f * t)
    plain, coul = ident.decay_fits(t, s, t_off, f, floor=0.2)
    assert coul.time_constant_s == pytest.approx(tau, rel=0.01)
    assert coul.coulomb_offset == pytest.approx(c, rel=0.05)
    assert plain.time_constant_s < 0.9 * tau


def _switched_off_decay(f, zeta, c_rel, t_s, t_off):
    """A dwell at f switched off at t_off, then the viscous + Coulomb envelope
    (1 + c) e^{-ζω t} - c (c = c_rel, until it reaches zero)."""
    w = 2 * math.pi * f
    after = np.clip(t_s - t_off, 0, None)
    env = np.where(t_s < t_off, 1.0,
                   np.maximum((1 + c_rel) * np.exp(-zeta * w * after) - c_rel, 0.0))
    phase = np.where(t_s < t_off, w * t_s, w * t_off + w * math.sqrt(1 - zeta**2) * after)
    return env * np.cos(phase)


def test_bandpass_settle_time():
    """ln(1/r)/(πB sin(π/2n)); after it the band-passed envelope of a switched-off decay is
    within the residual (plus the envelope's own ripple) of the true one, after the former
    default 3/(πB) it is not."""
    assert ident.bandpass_settle_time(1.0) == pytest.approx(
        math.log(100) * math.sqrt(2) / math.pi)
    assert ident.bandpass_settle_time(2.0, order=1, residual=0.05) == pytest.approx(
        math.log(20) / (2 * math.pi))
    f, zeta = 2.83, 0.0229
    t = np.arange(0, 30, 1 / FS)
    t_off = 15.0
    y = _switched_off_decay(f, zeta, 0.0, t, t_off)
    band = (0.8 * f, 1.2 * f)
    x = signal.sosfiltfilt(signal.butter(2, band, btype="bandpass", fs=FS, output="sos"), y)
    after = t >= t_off
    err = np.abs(np.abs(signal.hilbert(x[after]))
                 / np.exp(-zeta * 2 * math.pi * f * (t[after] - t_off)) - 1)
    B = band[1] - band[0]
    at = lambda ts: err[int(round(ts * FS))]
    assert at(ident.bandpass_settle_time(B)) < 0.01 < at(3 / (math.pi * B))
    for call, match in ((lambda: ident.bandpass_settle_time(0.0), "bandwidth_hz = 0.0 Hz"),
                        (lambda: ident.bandpass_settle_time(1.0, order=0), "order"),
                        (lambda: ident.bandpass_settle_time(1.0, residual=1.5), "residual")):
        with pytest.raises(ValueError, match=match):
            call()


def test_coulomb_envelope_after_the_band_pass():
    """With the lab's friction on mode 1 (constant-rate loss 3 % of the amplitude per
    time constant) the band-passed viscous + Coulomb fit recovers ζ to 0.3 % once the
    filter's switch-off transient has settled; starting after 3/(πB), the residue of the
    edge reads as friction and ζ comes out more than 0.8 % high."""
    f, zeta, c = 2.83, 0.0229, 0.03
    t = np.arange(0, 30, 1 / FS)
    y = _switched_off_decay(f, zeta, c, t, 15.0)
    fit = ident.decay_envelope(t, y, 15.0, f, bandpass=True, coulomb=True)
    assert fit.damping_ratio == pytest.approx(zeta, rel=3e-3)
    assert fit.fit_window_s[0] - 15.0 == pytest.approx(
        ident.bandpass_settle_time(0.4 * f), abs=2 / FS)
    early = ident.decay_envelope(t, y, 15.0, f, bandpass=True, coulomb=True,
                                 settle_s=3 / (math.pi * 0.4 * f))
    assert early.damping_ratio > 1.008 * zeta
    bare = ident.decay_envelope(t, y, 15.0, f, bandpass=False, coulomb=True)
    assert bare.damping_ratio == pytest.approx(zeta, rel=1e-2)


def test_steady_and_modal_gain():
    """The dwell gain equals the model's response; the modal gain of an isolated mode is
    its residue b c = gain·ω² here."""
    f, zeta, g = 10.0, 0.02, 3.0
    sys = _oscillator(f, zeta, g)
    t = np.arange(0, 20, 1 / FS)
    fd = 9.9
    u = np.sin(2 * math.pi * fd * t)
    y = ct.forced_response(sys, T=t, U=u).outputs
    G = ident.steady_gain(t, u, y, fd, (12, 20))
    # (forced_response interpolates the input linearly between samples: 0.1 % at 10 Hz)
    assert G == pytest.approx(ident.model_frf(sys, [fd], "y")[0], rel=3e-3)
    r = ident.modal_gain(G, fd, f, zeta)
    assert r.real == pytest.approx(g * (2 * math.pi * f) ** 2, rel=3e-3)
    assert abs(r.imag) < 3e-3 * abs(r)


@pytest.mark.parametrize("call, match", [
    (lambda: ident.frf_welch([1, 2, 3], [1, 2], FS), "differ in length"),
    (lambda: ident.frf_welch(np.ones(10), np.ones(10), FS, nperseg=20), "nperseg"),
    (lambda: ident.frf_periodic(np.ones(100), np.ones(100), 64, FS), "periods"),
    (lambda: ident.decay_envelope(np.arange(10.0), np.ones(10), 20.0, 1.0), "t_off_s"),
    (lambda: ident.multisine_lines(100, FS, (300, 400)), "band_hz"),
    (lambda: ident.crest_factor(np.zeros(5)), "crest factor"),
    (lambda: ident.model_frf(_oscillator(), [1.0], "tip"), "output"),
])
def test_bad_input_names_the_parameter(call, match):
    with pytest.raises(ValueError, match=match):
        call()
