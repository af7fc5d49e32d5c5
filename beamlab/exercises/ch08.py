"""Self-checks for chapter 8, step responses (thesis §§5.1, 5.3). Every expected value is
computed here, from the parameters and beamlab's own simulations (the cached runs of
:func:`beamlab.interactive.steps.step_run`, so a check costs nothing after the notebook)."""
from __future__ import annotations

import numpy as np

from .. import published
from ..fidelity.simulation import RESIDUAL_FROM_S, RESIDUAL_HIGHPASS_HZ
from ..interactive.steps import FRICTION_NM, friction_dead_band_deg, observer_for, step_run
from ..params import testbed
from ..simulate import closed_loop_system
from . import CheckResult, check_number, near, not_done, pending

__all__ = ["check_rise_time", "check_residual_amplitude", "check_residual_frequency",
           "check_friction_error", "residual_frequency_hz", "ringing_mode"]


def _thesis():
    return testbed("hughes1992")


def check_rise_time(rise_time_s) -> CheckResult:
    """Exercise 8.1: the hub's 90 % rise time [s], PD, ideal observer, 5 true modes, 500 Hz."""
    p = _thesis()
    r = step_run(p, "ideal", False, False, 5, "pd")
    expected = r.rise_time_s(0.9, "hub")
    hint = ("step_run(p, 'ideal', False, False, 5, 'pd').rise_time_s(0.9, 'hub'): the first "
            "time the hub reaches 0.9 × 45° = 40.5°.")
    res = check_number("Exercise 8.1", rise_time_s, expected, unit="s", rtol=0.01, hint=hint)
    if res.ok is False:
        thesis = published.load("hughes1992_text").value("quantity", "step_rise_time_s",
                                                          "value")
        if near(rise_time_s, thesis, 0.02):
            return CheckResult(res.exercise, False, f"{thesis:g} s is the thesis's reading of "
                               "Fig. 5.2; the simulation here rises faster (see the ledger "
                               "row in §8.2).", hint)
        tip = r.rise_time_s(0.9, "tip")
        if near(rise_time_s, tip, 0.005):
            return CheckResult(res.exercise, False, "that is the tip's rise time; the "
                               "exercise asks for the hub angle's.", hint)
        ten = r.rise_time_s(0.1, "hub")
        if near(rise_time_s, expected - ten, 0.01):
            return CheckResult(res.exercise, False, "that is the 10–90 % rise time; the "
                               "thesis's (and this exercise's) is from t = 0 to 90 %.", hint)
    return res


def check_residual_amplitude(amplitude_ad) -> CheckResult:
    """Exercise 8.2: residual oscillation of gauge #0 from t = 4 s [AD], PD, 5 true modes."""
    p = _thesis()
    r = step_run(p, "ideal", False, False, 5, "pd")
    expected = r.residual_amplitude(RESIDUAL_FROM_S, "gauge0", RESIDUAL_HIGHPASS_HZ)
    hint = (f"r.residual_amplitude({RESIDUAL_FROM_S:g}, 'gauge0', highpass_hz="
            f"{RESIDUAL_HIGHPASS_HZ:g}): half the peak-to-peak from t = 4 s, after the 3 Hz "
            "high pass.")
    res = check_number("Exercise 8.2", amplitude_ad, expected, unit="AD", rtol=0.01, hint=hint)
    if res.ok is False:
        three = step_run(p, "ideal", False, False, 3, "pd").residual_amplitude(
            RESIDUAL_FROM_S, "gauge0", RESIDUAL_HIGHPASS_HZ)
        if near(amplitude_ad, three, 0.05):
            return CheckResult(res.exercise, False, "that is the 3-true-mode plant's: use "
                               "n_true = 5.", hint)
    return res


def residual_frequency_hz(response, t_from_s: float = RESIDUAL_FROM_S) -> float:
    """The frequency [Hz] of the largest peak in the spectrum of gauge #0 from ``t_from_s``
    (mean removed, Hann window, zero-padded to 0.05 Hz bins)."""
    t, g = response.t_s, response.gauge0_ad
    y = g[t >= t_from_s]
    y = (y - y.mean()) * np.hanning(y.size)
    dt = float(t[1] - t[0])
    n = max(y.size, int(round(1 / (0.05 * dt))))
    spec = np.abs(np.fft.rfft(y, n))
    f = np.fft.rfftfreq(n, dt)
    spec[f < RESIDUAL_HIGHPASS_HZ] = 0.0
    return float(f[np.argmax(spec)])


def ringing_mode(params=None, n_true: int = 5) -> tuple[int, float, float]:
    """What rings on after the step (PD, ideal observer, ``n_true`` true modes): (flexible mode
    number, frequency of gauge #0's residual [Hz] by :func:`residual_frequency_hz`, damping
    ratio of the closed-loop pole nearest to it)."""
    p = params or _thesis()
    f = residual_frequency_hz(step_run(p, "ideal", False, False, n_true, "pd"))
    cl = closed_loop_system(p, n_true=n_true, design_modes=3, controller="pd")
    lam = np.linalg.eigvals(np.asarray(cl.A, float))
    osc = lam[lam.imag > 1e-6]
    pole = osc[np.argmin(np.abs(osc.imag / (2 * np.pi) - f))]
    measured = np.asarray(p.measured_freq_hz, float)
    return int(np.argmin(np.abs(measured - f)) + 1), f, float(-pole.real / abs(pole))


def check_residual_frequency(freq_hz) -> CheckResult:
    """Exercise 8.3: the frequency [Hz] of gauge #0's residual from 4 s, PD, 5 true modes."""
    ex = "Exercise 8.3"
    hint = ("take the FFT of r.gauge0_ad[r.t_s >= 4] (minus its mean) and find the largest "
            "peak above 3 Hz (residual_frequency_hz(r) in beamlab.exercises.ch08 does it).")
    if not_done(freq_hz):
        return pending(ex, hint)
    mode, f, zeta = ringing_mode()
    # ±0.5 Hz: a 2 s record resolves 0.5 Hz without zero padding.
    res = check_number(ex, freq_hz, f, unit="Hz", atol=0.5, rtol=0, hint=hint)
    if res.ok:
        return CheckResult(ex, True, f"{float(freq_hz):.4g} Hz: mode {mode}, whose closed-loop "
                           f"damping ratio is {zeta:.2g} — what it had open loop, since "
                           "neither law acts on it.")
    p = _thesis()
    for k, fk in enumerate(p.measured_freq_hz[:3], start=1):
        if near(freq_hz, float(fk), 0.1):
            return CheckResult(ex, False, f"that is near mode {k}, which both loops damp; "
                               "look for the largest peak of the spectrum.", hint)
    return res


def check_friction_error(error_deg) -> CheckResult:
    """Exercise 8.4: 45° − final hub angle [deg], PD, reduced-order observer (0.5×), friction
    FRICTION_NM, 5 true modes (predicted by the stick band or read from the simulation)."""
    p = _thesis()
    r = step_run(p, "reduced", False, True, 5, "pd")
    simulated = r.step_deg - r.steady_state("hub")
    band = friction_dead_band_deg(p, FRICTION_NM, observer_for(p, "reduced"), "pd")
    hint = ("45 − step_run(p, 'reduced', False, True, 5, 'pd').steady_state('hub'), or the "
            "stick band friction_dead_band_deg(p, FRICTION_NM, observer_for(p, 'reduced')).")
    res = check_number("Exercise 8.4", error_deg, simulated, unit="deg", rtol=0.02, hint=hint)
    if res.ok is False and near(error_deg, band, 0.02):
        return CheckResult(res.exercise, True, f"{float(error_deg):.4g}° is the stick band's "
                           f"half-width; the simulated hub stops {simulated:.4g}° short — at "
                           "its edge.")
    if res.ok is False:
        ideal = friction_dead_band_deg(p, FRICTION_NM, None, "pd")
        if near(error_deg, ideal, 0.05):
            return CheckResult(res.exercise, False, "that is the ideal observer's band: the "
                               "reduced-order observer's is wider (§8.5).", hint)
        if near(error_deg, -simulated, 0.02):
            return CheckResult(res.exercise, False, "the sign is flipped: the hub stops "
                               "short of 45°, so 45° − final angle is positive.", hint)
    return res
