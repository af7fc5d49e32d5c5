"""Self-checks for chapter 8, step responses (thesis §§5.1, 5.3). Every expected value is
computed here, from the parameters and beamlab's own simulations (the cached runs of
:func:`beamlab.thesis.step_run`, so a check costs nothing after the notebook)."""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from .. import published
from ..params import testbed
from ..responses import rise_time_s, settling_time_s, steady_state, step_metrics
from ..simulate import closed_loop_system, component_near, damped_components, half_count_time_s
from ..thesis import (DESIGN_FLEX, FRICTION_NM, friction_dead_band_deg, step_gains, step_observer,
                      step_run)
from . import CheckResult, check_number, near, not_done, pending

__all__ = ["check_delay_time", "check_settling_time", "check_residual_frequency",
           "check_half_count_time", "check_friction_error", "residual_frequency_hz",
           "ringing_mode", "mode4_decay", "mode4_half_count_time_s", "RESIDUAL_FROM_S",
           "HIGHPASS_HZ", "DELAY_LEVEL", "SETTLING_BAND", "HALF_COUNT_AD", "FRICTION_OBSERVER"]

#: Exercise 8.1's level: the delay time is the time to half the step.
DELAY_LEVEL = 0.5
#: Exercise 8.2's settling band (a fraction of the step): tighter than §8.2's 2 %.
SETTLING_BAND = 0.01
#: Exercise 8.4's threshold [AD units]: half an A/D count, below which a 12-bit reading of a
#: signal that oscillates about zero no longer changes.
HALF_COUNT_AD = 0.5
#: Exercise 8.5's observer (one of beamlab.thesis.STEP_OBSERVERS).
FRICTION_OBSERVER = "place"
#: Where Exercise 8.3 takes the residual's spectrum from [s].
RESIDUAL_FROM_S = 4.0
#: Below this [Hz] the spectrum is ignored: the rigid body and the heavily damped mode 1.
HIGHPASS_HZ = 3.0


def _thesis():
    return testbed("hughes1992")


def check_delay_time(delay_time_s) -> CheckResult:
    """Exercise 8.1: the hub's delay time [s], the time to reach half the step (0–50 %), PD,
    ideal observer, 5 true modes, 500 Hz, within 1 %.

    Parameters
    ----------
    delay_time_s : float
        The student's answer [s].

    Returns
    -------
    CheckResult
    """
    p = _thesis()
    r = step_run(p, "ideal", quantise=False, friction=False, n_true=5, controller="pd")
    expected = rise_time_s(r, "hub_angle_deg", target=r.step_deg, level=DELAY_LEVEL)
    hint = ("rise_time_s(r, 'hub_angle_deg', target=r.step_deg, level=0.5) "
            "(beamlab.responses) of r = step_run(p, 'ideal', quantise=False, friction=False, "
            "n_true=5, controller='pd'): the first sample at which the hub reaches "
            "0.5 × 45° = 22.5°.")
    m = step_metrics(r, "hub_angle_deg", target=r.step_deg)
    return check_number("Exercise 8.1", delay_time_s, expected, unit="s", rtol=0.01, hint=hint,
                        mistakes=[(m.rise_0_90_s, "that is the 0–90 % rise time of §8.2; the "
                                                  "delay time is the time to 50 %.", 0.01),
                                  (m.rise_10_90_s, "that is step_info's RiseTime, from 10 to "
                                                   "90 %.", 0.01),
                                  (rise_time_s(r, "tip_mm", target=float(r.tip_mm[-1]),
                                               level=DELAY_LEVEL),
                                   "that is the tip's; the exercise asks for the hub angle's.",
                                   0.005)])


def check_settling_time(settling_s) -> CheckResult:
    """Exercise 8.2: the hub's 1 % settling time [s], PD, ideal observer, 5 true modes, 500 Hz
    (``control.step_info``, ``SettlingTimeThreshold=0.01``), to the sample (2 ms).

    Parameters
    ----------
    settling_s : float
        The student's answer [s].

    Returns
    -------
    CheckResult
    """
    p = _thesis()
    r = step_run(p, "ideal", quantise=False, friction=False, n_true=5, controller="pd")
    expected = settling_time_s(r, "hub_angle_deg", target=r.step_deg, threshold=SETTLING_BAND)
    m = step_metrics(r, "hub_angle_deg", target=r.step_deg)
    r_spr = step_run(p, "ideal", quantise=False, friction=False, n_true=5, controller="pd+spr")
    spr = settling_time_s(r_spr, "hub_angle_deg", target=r_spr.step_deg,
                          threshold=SETTLING_BAND)
    thesis = published.load("hughes1992_text").value("quantity", "step_rise_time_s", "value")
    hint = ("settling_time_s(r, 'hub_angle_deg', target=r.step_deg, threshold=0.01) "
            "(beamlab.responses; control.step_info's SettlingTimeThreshold=0.01): the first "
            "sample after the hub last lay outside 45° ± 1 %.")
    # ±3 ms, a sample and a half; the 2 % settling time and the thesis's number lie outside
    return check_number("Exercise 8.2", settling_s, expected, unit="s", atol=3e-3, rtol=0,
                        hint=hint, mistakes=[
                            (thesis, "that is the thesis's 'approximately 1.8 s' typed in; "
                                     "compute the simulated loop's.", 1e-6),
                            (m.settling_2pct_s, "that is the 2 % settling time of §8.2 "
                                                "(step_info's default threshold); set "
                                                "SettlingTimeThreshold=0.01.", 2e-3),
                            (m.settling_5pct_s, "that is the 5 % settling time "
                                                "(SettlingTimeThreshold=0.05).", 2e-3),
                            (m.rise_0_90_s, "that is the 0–90 % rise time.", 3e-3),
                            (spr, "that is PD + SPR's; the exercise asks for PD's.", 1e-3)])


def residual_frequency_hz(response, *, t_from_s: float = RESIDUAL_FROM_S) -> float:
    """The frequency [Hz] of the largest peak in the spectrum of gauge #0 from ``t_from_s``
    (mean removed, Hann window, zero-padded to 0.05 Hz bins).

    Parameters
    ----------
    response : TimeResponse
        A simulated step (signal ``gauge0_ad``).
    t_from_s : float, keyword-only
        Where the spectrum's record starts [s].

    Returns
    -------
    float
    """
    t, g = response.t_s, response.gauge0_ad
    y = g[t >= t_from_s]
    y = (y - y.mean()) * np.hanning(y.size)
    dt = float(t[1] - t[0])
    n = max(y.size, int(round(1 / (0.05 * dt))))
    spec = np.abs(np.fft.rfft(y, n))
    f = np.fft.rfftfreq(n, dt)
    spec[f < HIGHPASS_HZ] = 0.0
    return float(f[np.argmax(spec)])


def ringing_mode(params=None, *, n_true: int = 5) -> tuple[int, float, float]:
    """What rings on after the step (PD, ideal observer, ``n_true`` true modes): (flexible mode
    number, frequency of gauge #0's residual [Hz] by :func:`residual_frequency_hz`, damping
    ratio of the closed-loop pole nearest to it).

    Parameters
    ----------
    params : Testbed, optional
        Default the thesis's testbed.
    n_true : int, keyword-only
        Flexible modes of the true plant.

    Returns
    -------
    tuple
        (mode, frequency [Hz], damping ratio).
    """
    p = params or _thesis()
    f = residual_frequency_hz(step_run(p, "ideal", quantise=False, friction=False,
                                       n_true=n_true, controller="pd"))
    cl = closed_loop_system(p, n_true=n_true, design_modes=DESIGN_FLEX, gains=step_gains(p, "pd"))
    lam = np.linalg.eigvals(np.asarray(cl.A, float))
    osc = lam[lam.imag > 1e-6]
    pole = osc[np.argmin(np.abs(osc.imag / (2 * np.pi) - f))]
    measured = np.asarray(p.measured_freq_hz, float)
    return int(np.argmin(np.abs(measured - f)) + 1), f, float(-pole.real / abs(pole))


def check_residual_frequency(freq_hz) -> CheckResult:
    """Exercise 8.3: the frequency [Hz] of gauge #0's residual from 4 s, PD, 5 true modes.

    Parameters
    ----------
    freq_hz : float
        The student's answer [Hz].

    Returns
    -------
    CheckResult
    """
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
        if near(freq_hz, float(fk), rtol=0.1):
            return CheckResult(ex, False, f"that is near mode {k}, which both loops damp; "
                               "look for the largest peak of the spectrum.", hint)
    return res


def mode4_decay(params=None, controller: str = "pd"):
    """The :class:`beamlab.simulate.DampedComponent` of mode 4 in gauge #0 of the 45° step
    (ideal observer, 5 true modes, ``controller``), by the matrix pencil of
    :func:`beamlab.simulate.damped_components`.

    Parameters
    ----------
    params : Testbed, optional
        Default the thesis's testbed.
    controller : {"pd", "pd+spr"}

    Returns
    -------
    DampedComponent or None
    """
    p = params or _thesis()
    r = step_run(p, "ideal", quantise=False, friction=False, n_true=5, controller=controller)
    return component_near(damped_components(r, "gauge0_ad"), float(p.measured_freq_hz[3]))


@lru_cache(maxsize=2)
def _thesis_mode4(controller: str):
    """:func:`mode4_decay` of the thesis testbed, computed once per controller for the checks."""
    return mode4_decay(None, controller)


def mode4_half_count_time_s(params=None, controller: str = "pd") -> float:
    """When mode 4's envelope in gauge #0 of the 45° step (ideal observer, 5 true modes,
    ``controller``) falls below half an A/D count [s]: t_ref + τ ln(A / ½) of
    :func:`mode4_decay` (eq. 3.75's envelope).

    Parameters
    ----------
    params : Testbed, optional
        Default the thesis's testbed (cached).
    controller : {"pd", "pd+spr"}

    Returns
    -------
    float
    """
    comp = _thesis_mode4(controller) if params is None else mode4_decay(params, controller)
    return float(comp.t_ref_s + comp.time_constant_s * math.log(comp.amplitude / HALF_COUNT_AD))


def check_half_count_time(t_s) -> CheckResult:
    """Exercise 8.4: the time [s] at which mode 4's envelope in gauge #0 (PD, ideal observer,
    5 true modes) falls below half an A/D count, within 3 %.

    Parameters
    ----------
    t_s : float
        The student's answer [s].

    Returns
    -------
    CheckResult
    """
    p = _thesis()
    expected = mode4_half_count_time_s()
    comp = _thesis_mode4("pd")
    r = step_run(p, "ideal", quantise=False, friction=False, n_true=5, controller="pd")
    rq = step_run(p, "ideal", quantise=True, friction=False, n_true=5, controller="pd")
    hint = ("c = component_near(damped_components(r, 'gauge0_ad'), 35.4) gives the envelope "
            "c.envelope(t) = A e^(−(t − t_ref)/τ); solve A e^(−(t − t_ref)/τ) = 0.5 for t. Or "
            "fit a straight line to the log of the band-passed envelope around 35.4 Hz "
            "(chapter 4's beamlab.identification.decay_envelope, eq. 3.75).")
    return check_number("Exercise 8.4", t_s, expected, unit="s", rtol=0.03, hint=hint,
                        mistakes=[(comp.time_constant_s, "that is mode 4's envelope time "
                                   "constant τ; the envelope needs ln(A/0.5) of them from "
                                   "t_ref.", 0.03),
                                  (half_count_time_s(r), "that is when the whole gauge #0 "
                                   "signal stays within half a count (modes 4 and 5 "
                                   "together); the exercise asks for mode 4's envelope.", 0.005),
                                  (half_count_time_s(rq), "that is when the 12-bit reading "
                                   "last changes; the exercise asks for mode 4's envelope "
                                   "in the unquantised signal.", 0.005)])


def check_friction_error(error_deg) -> CheckResult:
    """Exercise 8.5: 45° − final hub angle [deg], PD, chapter 7's pole-placement observer
    (1.5×), friction FRICTION_NM, 5 true modes (read from the simulation or predicted by the
    stick band), within 1 %.

    Parameters
    ----------
    error_deg : float
        The student's answer [deg].

    Returns
    -------
    CheckResult
    """
    p = _thesis()
    r = step_run(p, FRICTION_OBSERVER, quantise=False, friction=True, n_true=5, controller="pd")
    simulated = r.step_deg - steady_state(r, "hub_angle_deg")
    band = friction_dead_band_deg(p, FRICTION_NM, observer=step_observer(p, FRICTION_OBSERVER),
                                  controller="pd")
    hint = ("45 − steady_state(step_run(p, 'place', quantise=False, friction=True, n_true=5, "
            "controller='pd'), 'hub_angle_deg') (beamlab.responses), or the stick band "
            "friction_dead_band_deg(p, FRICTION_NM, observer=step_observer(p, 'place')).")
    res = check_number("Exercise 8.5", error_deg, simulated, unit="deg", rtol=0.01, hint=hint)
    if res.ok is False and near(error_deg, band, rtol=0.01):
        return CheckResult(res.exercise, True, f"{float(error_deg):.4g}° is the stick band's "
                           f"half-width; the simulated hub stops {simulated:.4g}° short — at "
                           "its edge.")
    if res.ok is False:
        others = [("ideal", "that is the ideal observer's: an observer that knows no friction "
                            "widens the band"),
                  ("reduced", "that is the reduced-order observer's of §8.6; the exercise "
                              "asks for the pole-placement observer's")]
        for obs, meaning in others:
            sim = r.step_deg - steady_state(step_run(p, obs, quantise=False, friction=True,
                                                     n_true=5, controller="pd"),
                                            "hub_angle_deg")
            edge = friction_dead_band_deg(p, FRICTION_NM, observer=step_observer(p, obs),
                                          controller="pd")
            if near(error_deg, sim, rtol=0.02) or near(error_deg, edge, rtol=0.02):
                return CheckResult(res.exercise, False, meaning + ".", hint)
        if near(error_deg, -simulated, rtol=0.01):
            return CheckResult(res.exercise, False, "the sign is flipped: the hub stops "
                               "short of 45°, so 45° − final angle is positive.", hint)
    return res
