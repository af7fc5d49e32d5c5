"""Self-checks for chapter 8, step responses (thesis §§5.1, 5.3). Every expected value is
computed here, from the parameters and beamlab's own simulations (the cached runs of
:func:`beamlab.thesis.step_run`, so a check costs nothing after the notebook). Each check is
registered with what it expects (:func:`beamlab.exercises.exercise`), in the precision its
question states; :func:`hint` gives the hints of the questions answered in words."""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from .. import published
from ..params import testbed
from ..responses import rise_time_s, settling_time_s, steady_state, step_metrics
from ..simulate import closed_loop_system, component_near, damped_components, half_count_time_s
from ..thesis import (DESIGN_FLEX, FRICTION_NM, STEP_DEG, friction_dead_band_deg, step_gains,
                      step_observer, step_run)
from . import CheckResult, Expected, Hints, exercise, judge, judge_parts, near, not_done

__all__ = ["check_delay_time", "check_settling_time", "check_residual_frequency",
           "check_half_count_time", "check_friction_error", "residual_frequency_hz",
           "ringing_mode", "mode4_decay", "mode4_half_count_time_s", "hint", "HINTS",
           "RESIDUAL_FROM_S", "HIGHPASS_HZ", "DELAY_LEVEL", "SETTLING_BAND", "HALF_COUNT_AD",
           "FRICTION_OBSERVER"]

#: Exercise 8.1's level: the delay time is the time to half the step.
DELAY_LEVEL = 0.5
#: Exercise 8.2's settling band (a fraction of the step): tighter than §8.2's 2 %.
SETTLING_BAND = 0.01
#: Exercise 8.4's threshold [AD units]: half an A/D count, below which a 12-bit reading of a
#: signal that oscillates about zero no longer changes.
HALF_COUNT_AD = 0.5
#: Exercise 8.5's observer (one of beamlab.thesis.STEP_OBSERVERS: the stated pole placement,
#: :data:`beamlab.thesis.STATED_OBSERVERS`, as :func:`beamlab.thesis.step_observer` builds it).
FRICTION_OBSERVER = "place"
#: Where Exercise 8.3 takes the residual's spectrum from [s].
RESIDUAL_FROM_S = 4.0
#: Below this [Hz] the spectrum is ignored: the rigid body and the heavily damped mode 1.
HIGHPASS_HZ = 3.0
#: Exercise 8.3's tolerance on the frequency [Hz]: a 2 s record resolves 0.5 Hz without zero
#: padding.
RESIDUAL_ATOL_HZ = 0.5

#: The hints of the chapter's exercises: the check's (how to compute it) and, for the parts
#: answered in words, the "why" hint that :func:`hint` shows folded.
HINTS = {
    "Exercise 8.1": ("rise_time_s(r, 'hub_angle_deg', target=r.step_deg, level=0.5) "
                     "(beamlab.responses) of r = step_run(p, 'ideal', quantise=False, "
                     "friction=False, n_true=5, controller='pd'): the first sample at which "
                     "the hub reaches half the step."),
    "Exercise 8.2": ("settling_time_s(r, 'hub_angle_deg', target=r.step_deg, threshold=0.01) "
                     "(beamlab.responses; control.step_info's SettlingTimeThreshold=0.01): the "
                     "first sample after the hub last lay outside 45° ± 1 %."),
    "Exercise 8.3": ("take the FFT of r.gauge0_ad[r.t_s >= 4] (minus its mean) and find the "
                     "largest peak above 3 Hz (residual_frequency_hz(r) in "
                     "beamlab.exercises.ch08 does it); the mode is the one of Table 3.1 "
                     "(p.measured_freq_hz) nearest that frequency."),
    "Exercise 8.4": ("c = component_near(damped_components(r, 'gauge0_ad'), "
                     "p.measured_freq_hz[3]) gives the envelope c.envelope(t) = "
                     "A e^(−(t − t_ref)/τ); solve A e^(−(t − t_ref)/τ) = 0.5 for t. Or fit a "
                     "straight line to the log of the band-passed envelope around mode 4 "
                     "(chapter 4's beamlab.identification.decay_envelope, eq. 3.75)."),
    "Exercise 8.5": ("45 − steady_state(step_run(p, 'place', quantise=False, friction=True, "
                     "n_true=5, controller='pd'), 'hub_angle_deg') (beamlab.responses), or the "
                     "stick band friction_dead_band_deg(p, FRICTION_NM, "
                     "observer=step_observer(p, 'place'))."),
}
#: The hints of the questions answered in words (shown folded by :func:`hint`).
WHY_HINTS = {
    "Exercise 8.2": ("After about 1.5 s the hub creeps in along one real pole (chapter 5, "
                     "Table 4.2's slowest): what does an exponential 45° − ψ ∝ e^(−t/τ₀) take "
                     "to halve its error? And which band did the thesis have in mind?"),
    "Exercise 8.4": ("On the log-scale figure of §8.3 each mode's envelope is a straight line. "
                     "What changes in that line, and what in an amplitude, if the window starts "
                     "a second later?"),
    "Exercise 8.5": ("The stick band is u_c / |G_ψ(0)| (§8.6): which of the two factors does "
                     "the observer change, and which does the experiment fix?"),
}


#: ``hint("Exercise N.M")``: the folded hint of one of chapter 8's exercises.
hint = Hints("chapter 8", WHY_HINTS)


def _thesis():
    return testbed("hughes1992")


def _pd_run(**kw):
    options = dict(quantise=False, friction=False, n_true=5, controller="pd")
    options.update(kw)
    return step_run(_thesis(), "ideal", **options)


# --- Exercise 8.1 ------------------------------------------------------------------------------
def _delay_time_expected() -> Expected:
    r = _pd_run()
    expected = rise_time_s(r, "hub_angle_deg", target=r.step_deg, level=DELAY_LEVEL)
    m = step_metrics(r, "hub_angle_deg", target=r.step_deg)
    tip = rise_time_s(r, "tip_mm", target=float(r.tip_mm[-1]), level=DELAY_LEVEL)
    return Expected(expected, unit="s", rtol=0.01, given=(DELAY_LEVEL * STEP_DEG, STEP_DEG),
                    mistakes=((m.rise_0_90_s, "that is the 0–90 % rise time of §8.2; the delay "
                                              "time is the time to 50 %.", 0.01),
                              (m.rise_10_90_s, "that is step_info's RiseTime, from 10 to 90 %.",
                               0.01),
                              (tip, "that is the tip's; the exercise asks for the hub angle's.",
                               0.005)))


@exercise("Exercise 8.1", expected=_delay_time_expected)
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
    return judge("Exercise 8.1", delay_time_s, _delay_time_expected(),
                 hint=HINTS["Exercise 8.1"])


# --- Exercise 8.2 ------------------------------------------------------------------------------
def _settling_expected() -> Expected:
    r = _pd_run()
    expected = settling_time_s(r, "hub_angle_deg", target=r.step_deg, threshold=SETTLING_BAND)
    m = step_metrics(r, "hub_angle_deg", target=r.step_deg)
    r_spr = _pd_run(controller="pd+spr")
    spr = settling_time_s(r_spr, "hub_angle_deg", target=r_spr.step_deg,
                          threshold=SETTLING_BAND)
    thesis = published.load("hughes1992_text").value("quantity", "step_rise_time_s", "value")
    return Expected(expected, unit="s", decimals=2, given=(STEP_DEG, SETTLING_BAND),
                    mistakes=((thesis, "that is the thesis's 'approximately 1.8 s' typed in; "
                                       "compute the simulated loop's.", 1e-6),
                              (m.settling_2pct_s, "that is the 2 % settling time of §8.2 "
                                                  "(step_info's default threshold); set "
                                                  "SettlingTimeThreshold=0.01.", 2e-3),
                              (m.settling_5pct_s, "that is the 5 % settling time "
                                                  "(SettlingTimeThreshold=0.05).", 2e-3),
                              (m.rise_0_90_s, "that is the 0–90 % rise time.", 3e-3),
                              (spr, "that is PD + SPR's; the exercise asks for PD's.", 1e-3)))


@exercise("Exercise 8.2", expected=_settling_expected)
def check_settling_time(settling_s) -> CheckResult:
    """Exercise 8.2: the hub's 1 % settling time [s], PD, ideal observer, 5 true modes, 500 Hz
    (``control.step_info``, ``SettlingTimeThreshold=0.01``), to 2 decimal places.

    Parameters
    ----------
    settling_s : float
        The student's answer [s].

    Returns
    -------
    CheckResult
    """
    return judge("Exercise 8.2", settling_s, _settling_expected(), hint=HINTS["Exercise 8.2"])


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


# --- Exercise 8.3 ------------------------------------------------------------------------------
def _residual_expected() -> dict:
    p = _thesis()
    mode, f, _ = ringing_mode()
    measured = [float(x) for x in p.measured_freq_hz]
    near_modes = tuple((measured[k - 1], f"that is near mode {k} ({measured[k - 1]:g} Hz), which "
                        "both loops damp; look for the largest peak of the spectrum.", 0.1)
                       for k in range(1, 4))
    wrong_modes = tuple((k, f"mode {k} is damped by both loops long before t = 4 s; the "
                         "residual is the mode of Table 3.1 nearest the frequency you found.")
                        for k in range(1, 4))
    # ±0.5 Hz, an absolute tolerance (the messages say "within ±0.5 Hz")
    return {"freq_hz": Expected(f, unit="Hz", rtol=0.0, atol=RESIDUAL_ATOL_HZ,
                                given=(RESIDUAL_FROM_S, HIGHPASS_HZ), mistakes=near_modes),
            "mode": Expected(mode, unit="count", kind="count", mistakes=wrong_modes)}


@exercise("Exercise 8.3", expected=_residual_expected)
def check_residual_frequency(freq_hz=..., mode=...) -> CheckResult:
    """Exercise 8.3: the frequency [Hz] of gauge #0's residual from 4 s (PD, 5 true modes),
    within 0.5 Hz, and the flexible mode it is (its number).

    Parameters
    ----------
    freq_hz : float
        The student's frequency [Hz].
    mode : int
        The student's mode number (1, 2, …, as Table 3.1).

    Returns
    -------
    CheckResult
    """
    ex = "Exercise 8.3"
    res = judge_parts(ex, {"freq_hz": freq_hz, "mode": mode}, _residual_expected(),
                      hint=HINTS[ex])
    if res.ok:
        k, _, zeta = ringing_mode()
        zeta_ol = float(_thesis().measured_damping_ratio[k - 1])
        return CheckResult(ex, True, f"{res.message} Mode {k}'s closed-loop damping ratio is "
                           f"{zeta:.2g} ({zeta_ol:.2g} open loop): the PD law damps it a "
                           "little through the hub angle and rate, the SPR row, designed on "
                           "modes 0–3, not at all.")
    return res


# --- Exercise 8.4 ------------------------------------------------------------------------------
def _half_count_expected() -> Expected:
    comp = _thesis_mode4("pd")
    r = _pd_run()
    rq = _pd_run(quantise=True)
    return Expected(mode4_half_count_time_s(), unit="s", rtol=0.03,
                    given=(HALF_COUNT_AD, RESIDUAL_FROM_S),
                    mistakes=((comp.time_constant_s, "that is mode 4's envelope time constant "
                               "τ; the envelope needs ln(A/0.5) of them from t_ref.", 0.03),
                              (half_count_time_s(r), "that is when the whole gauge #0 signal "
                               "stays within half a count (modes 4 and 5 together); the "
                               "exercise asks for mode 4's envelope.", 0.005),
                              (half_count_time_s(rq), "that is when the 12-bit reading last "
                               "changes; the exercise asks for mode 4's envelope in the "
                               "unquantised signal.", 0.005)))


@exercise("Exercise 8.4", expected=_half_count_expected)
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
    return judge("Exercise 8.4", t_s, _half_count_expected(), hint=HINTS["Exercise 8.4"])


# --- Exercise 8.5 ------------------------------------------------------------------------------
def _friction_error_deg(observer: str) -> tuple[float, float]:
    """(simulated 45° − final hub angle, stick band half-width) [deg], PD, 5 true modes."""
    p = _thesis()
    r = step_run(p, observer, quantise=False, friction=True, n_true=5, controller="pd")
    band = friction_dead_band_deg(p, FRICTION_NM, observer=step_observer(p, observer),
                                  controller="pd")
    return float(r.step_deg - steady_state(r, "hub_angle_deg")), float(band)


def _friction_expected() -> Expected:
    simulated, _ = _friction_error_deg(FRICTION_OBSERVER)
    others = (("ideal", "that is the ideal observer's: an observer that knows no friction "
                        "widens the band."),
              ("reduced", "that is the reduced-order observer's of §8.6; the exercise asks for "
                          "the pole-placement observer's."))
    mistakes = []
    for obs, meaning in others:
        for value in _friction_error_deg(obs):
            mistakes.append((value, meaning, 0.02))
    return Expected(simulated, unit="deg", rtol=0.01, given=(STEP_DEG,),
                    mistakes=tuple(mistakes))


@exercise("Exercise 8.5", expected=_friction_expected)
def check_friction_error(error_deg) -> CheckResult:
    """Exercise 8.5: 45° − final hub angle [deg], PD, the stated pole-placement observer
    (:func:`beamlab.thesis.step_observer`), friction FRICTION_NM, 5 true modes (read from the
    simulation or predicted by the stick band), within 1 %.

    Parameters
    ----------
    error_deg : float
        The student's answer [deg].

    Returns
    -------
    CheckResult
    """
    ex = "Exercise 8.5"
    res = judge(ex, error_deg, _friction_expected(), hint=HINTS[ex])
    simulated, band = _friction_error_deg(FRICTION_OBSERVER)
    if res.ok is False and near(error_deg, band, rtol=0.01) and not not_done(error_deg):
        return CheckResult(ex, True, f"{float(error_deg):.4g}° is the stick band's half-width; "
                           f"the simulated hub stops at its edge, {simulated:.4g}° short.")
    return res
