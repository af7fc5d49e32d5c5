"""Self-checks for chapter 8, step responses (thesis §§5.1, 5.3). Every expected value is
computed here, from the parameters and beamlab's own simulations (the cached runs of
:func:`beamlab.interactive.steps.step_run`, so a check costs nothing after the notebook)."""
from __future__ import annotations

import math

import numpy as np

from .. import published
from ..interactive.steps import FRICTION_NM, friction_dead_band_deg, observer_for, step_run
from ..params import testbed
from ..simulate import closed_loop_system, component_near, damped_components, step_metrics
from . import CheckResult, check_number, near, not_done, pending

__all__ = ["check_rise_time", "check_settling_time", "check_residual_frequency",
           "check_envelope_time_constant", "check_friction_error", "residual_frequency_hz",
           "ringing_mode", "mode4_decay", "RESIDUAL_FROM_S", "HIGHPASS_HZ"]

#: Where Exercise 8.3 takes the residual's spectrum from [s].
RESIDUAL_FROM_S = 4.0
#: Below this [Hz] the spectrum is ignored: the rigid body and the heavily damped mode 1.
HIGHPASS_HZ = 3.0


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
                               "Fig. 5.2; the simulated hub reaches 90 % sooner — Exercise 8.2 "
                               "finds which time the 1.8 s is.", hint)
        tip = r.rise_time_s(0.9, "tip")
        if near(rise_time_s, tip, 0.005):
            return CheckResult(res.exercise, False, "that is the tip's rise time; the "
                               "exercise asks for the hub angle's.", hint)
        ten = r.rise_time_s(0.1, "hub")
        if near(rise_time_s, expected - ten, 0.01):
            return CheckResult(res.exercise, False, "that is the 10–90 % rise time; the "
                               "thesis's (and this exercise's) is from t = 0 to 90 %.", hint)
    return res


def check_settling_time(settling_s) -> CheckResult:
    """Exercise 8.2: the hub's 2 % settling time [s], PD, ideal observer, 5 true modes, 500 Hz
    (``control.step_info``, ``SettlingTimeThreshold=0.02``), to the sample (2 ms)."""
    p = _thesis()
    m = step_metrics(step_run(p, "ideal", False, False, 5, "pd"), "hub")
    spr = step_metrics(step_run(p, "ideal", False, False, 5, "pd+spr"), "hub")
    thesis = published.load("hughes1992_text").value("quantity", "step_rise_time_s", "value")
    hint = ("control.step_info(r.hub_angle_deg, r.t_s, final_output=45.0)['SettlingTime'] "
            "(its default threshold is 2 %): the first sample after the hub last lay outside "
            "45° ± 2 %.")
    # ±3 ms, a sample and a half; the thesis's number typed in lies outside
    return check_number("Exercise 8.2", settling_s, m.settling_2pct_s, unit="s", atol=3e-3,
                        rtol=0, hint=hint, mistakes=[
                            (thesis, "that is the thesis's 'approximately 1.8 s' typed in; "
                                     "compute the simulated loop's.", 1e-6),
                            (m.settling_5pct_s, "that is the 5 % settling time "
                                                "(SettlingTimeThreshold=0.05).", 2e-3),
                            (m.rise_0_90_s, "that is the 0–90 % rise time of Exercise 8.1.",
                             3e-3),
                            (m.rise_10_90_s, "that is step_info's RiseTime, from 10 to 90 %.",
                             3e-3),
                            (spr.settling_2pct_s, "that is PD + SPR's; the exercise asks for "
                                                  "PD's.", 1e-3)])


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
    spec[f < HIGHPASS_HZ] = 0.0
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
        zeta_ol = float(_thesis().measured_damping_ratio[mode - 1])
        return CheckResult(ex, True, f"{float(freq_hz):.4g} Hz: mode {mode}, whose closed-loop "
                           f"damping ratio is {zeta:.2g} ({zeta_ol:.2g} open loop): the PD law "
                           "damps it a little through the hub angle and rate, the SPR row, "
                           "designed on modes 0–3, not at all.")
    p = _thesis()
    for k, fk in enumerate(p.measured_freq_hz[:3], start=1):
        if near(freq_hz, float(fk), 0.1):
            return CheckResult(ex, False, f"that is near mode {k}, which both loops damp; "
                               "look for the largest peak of the spectrum.", hint)
    return res


def mode4_decay(params=None, controller: str = "pd"):
    """The :class:`beamlab.simulate.DampedComponent` of mode 4 in gauge #0 of the 45° step
    (ideal observer, 5 true modes, ``controller``), by the matrix pencil of
    :func:`beamlab.simulate.damped_components`."""
    p = params or _thesis()
    r = step_run(p, "ideal", False, False, 5, controller)
    return component_near(damped_components(r, "gauge0"), float(p.measured_freq_hz[3]))


def check_envelope_time_constant(tau_s) -> CheckResult:
    """Exercise 8.4: the envelope time constant [s] of mode 4 in gauge #0 (PD, ideal observer,
    5 true modes), within 3 %."""
    p = _thesis()
    expected = mode4_decay(p).time_constant_s
    f4 = float(p.measured_freq_hz[3])
    open_loop = 1.0 / (float(p.measured_damping_ratio[3]) * 2 * math.pi * f4)
    r = step_run(p, "ideal", False, False, 5, "pd")
    mode2 = component_near(damped_components(r, "gauge0"), float(p.measured_freq_hz[1]))
    hint = ("damped_components(r, 'gauge0') and component_near(..., 35.4) give it; or fit a "
            "straight line to the log of the band-passed envelope around 35.4 Hz (chapter 4's "
            "beamlab.identification.decay_envelope, eq. 3.75).")
    return check_number("Exercise 8.4", tau_s, expected, unit="s", rtol=0.03, hint=hint,
                        mistakes=[(open_loop, "that is mode 4's open-loop 1/(ζω) from Table "
                                              "3.1: the PD law adds a little damping through "
                                              "the hub.", 0.02),
                                  (mode2.time_constant_s, "that is mode 2's; what rings from "
                                                          "4 s is mode 4.", 0.03)])


def check_friction_error(error_deg) -> CheckResult:
    """Exercise 8.5: 45° − final hub angle [deg], PD, reduced-order observer (0.5×), friction
    FRICTION_NM, 5 true modes (predicted by the stick band or read from the simulation)."""
    p = _thesis()
    r = step_run(p, "reduced", False, True, 5, "pd")
    simulated = r.step_deg - r.steady_state("hub")
    band = friction_dead_band_deg(p, FRICTION_NM, observer_for(p, "reduced"), "pd")
    hint = ("45 − step_run(p, 'reduced', False, True, 5, 'pd').steady_state('hub'), or the "
            "stick band friction_dead_band_deg(p, FRICTION_NM, observer_for(p, 'reduced')).")
    res = check_number("Exercise 8.5", error_deg, simulated, unit="deg", rtol=0.02, hint=hint)
    if res.ok is False and near(error_deg, band, 0.02):
        return CheckResult(res.exercise, True, f"{float(error_deg):.4g}° is the stick band's "
                           f"half-width; the simulated hub stops {simulated:.4g}° short — at "
                           "its edge.")
    if res.ok is False:
        ideal = friction_dead_band_deg(p, FRICTION_NM, None, "pd")
        if near(error_deg, ideal, 0.05):
            return CheckResult(res.exercise, False, "that is the ideal observer's band: the "
                               "reduced-order observer's is wider (§8.6).", hint)
        if near(error_deg, -simulated, 0.02):
            return CheckResult(res.exercise, False, "the sign is flipped: the hub stops "
                               "short of 45°, so 45° − final angle is positive.", hint)
    return res
