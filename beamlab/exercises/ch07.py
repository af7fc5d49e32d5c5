"""Self-checks for chapter 7, observers and their distortion (thesis §4.6). Every expected
value is computed here, from the parameters and beamlab's own observer designs, with the
accurate pole placement (the default of :mod:`beamlab.thesis`; the explorer's fast one is never
used for an answer)."""
from __future__ import annotations

import numpy as np

from ..observers import synthesized_output_tf
from ..params import testbed
from ..spr import mode_summary, spr_closed_loop
from ..thesis import (DESIGN_FLEX, DISTORTION_BAND_HZ, FREQ_HZ, SENSORS, STATED_OBSERVERS,
                      design_setup, evaluate_design, observer_view_data, speed_grid,
                      thesis_observer, thesis_pd_system, thesis_spr_design)
from . import CheckResult, check_choice, check_number, near, not_done, pending

__all__ = ["check_reduced_order_states", "check_place_distortion", "check_spillover_speed",
           "check_unstable_observer", "check_fom_frequency", "check_zeta4_with_observer"]


def _thesis():
    return testbed("hughes1992")


#: Exercise 7.1's design model: all five flexible modes of chapter 6's plant modelled.
REDUCED_ORDER_K1 = 5


def check_reduced_order_states(n_states) -> CheckResult:
    """Exercise 7.1: how many states the reduced-order observer of eqs 4.67–4.70 has for a
    design model with k_1 = :data:`REDUCED_ORDER_K1` flexible modes and the two sensors.

    Parameters
    ----------
    n_states : int
        The student's count (``...`` while not done).

    Returns
    -------
    CheckResult
        Right (2(k_1 + 1) − 2), or which slip it is (the full-order count, the chapter's k_1).
    """
    full = 2 * (REDUCED_ORDER_K1 + 1)
    expected = full - len(SENSORS)
    chapter = 2 * (DESIGN_FLEX + 1) - len(SENSORS)
    return check_number("Exercise 7.1", n_states, expected, rtol=0, atol=0.01,
                        hint="the design model has 2(k₁ + 1) states; each independent sensor "
                             "gives one of them (a combination) directly, eq. 4.68.",
                        mistakes=[(full, "the full-order observer's count: the reduced-order "
                                         "one does not re-estimate what the sensors measure.",
                                   1e-4),
                                  (chapter, f"that is the count for the chapter's k₁ = {DESIGN_FLEX}; "
                                            f"the exercise models k₁ = {REDUCED_ORDER_K1} "
                                            "flexible modes.", 1e-4)])


#: Exercise 7.2's pole-placement speed [× the design modes' frequencies].
PLACE_SPEED = 2.0


def check_place_distortion(distortion) -> CheckResult:
    """Exercise 7.2: max |actual/ideal − 1| in 0.5–20 Hz, pole placement at
    :data:`PLACE_SPEED` ×, k_2 = 2 (eqs 4.53, 4.62).

    Parameters
    ----------
    distortion : float
        The student's fraction (``...`` while not done).

    Returns
    -------
    CheckResult
        Right to 0.1 %, or the slip (a percentage, the k_2 = 0 value).
    """
    v = observer_view_data(_thesis(), "place", speed=PLACE_SPEED, k2=2)
    ideal = observer_view_data(_thesis(), "place", speed=PLACE_SPEED, k2=0)
    res = check_number("Exercise 7.2", distortion, v.distortion, rtol=1e-3,
                       hint="observer_view_data(p, 'place', speed=2.0, k2=2).distortion, a "
                            "fraction (not a percentage).")
    if res.ok is False and near(distortion, 100 * v.distortion, rtol=1e-3):
        return CheckResult(res.exercise, False, "that is the percentage: give the fraction "
                           "(divide by 100).", res.hint)
    if res.ok is False and _is_small(distortion, 1e-6 + ideal.distortion):
        return CheckResult(res.exercise, False, "that is (close to) zero, the k₂ = 0 value: "
                           "without unmodelled modes every observer reproduces eq. 4.53 "
                           "exactly. Use k2=2.", res.hint)
    return res


def _first_unstable_reduced(k2: int = 2):
    p = _thesis()
    last_stable = None
    for s in speed_grid():
        try:
            v = observer_view_data(p, "reduced", speed=float(s), k2=k2)
        except ValueError:
            continue
        if not v.stable:
            return last_stable, float(s)
        last_stable = float(s)
    return last_stable, None


def check_spillover_speed(speed) -> CheckResult:
    """Exercise 7.3: the slowest reduced-order speed on the slider's grid that is unstable,
    k_2 = 2 (spillover).

    Parameters
    ----------
    speed : float
        The student's speed [× the design modes' frequencies] (``...`` while not done).

    Returns
    -------
    CheckResult
        Right to 0.1 %, or whether the answer is still stable or past the first unstable one.
    """
    ex = "Exercise 7.3"
    hint = ("loop over beamlab.thesis.speed_grid() with "
            "observer_view_data(p, 'reduced', speed=s, k2=2) and stop at the first "
            ".stable == False.")
    if not_done(speed):
        return pending(ex, hint)
    stable, unstable = _first_unstable_reduced()
    try:
        x = float(speed)
    except (TypeError, ValueError):
        return CheckResult(ex, False, f"{speed!r} is not a number.", hint)
    if unstable is None:
        return CheckResult(ex, False, "no speed on the grid is unstable.", hint)
    if np.isclose(x, unstable, rtol=1e-3):
        return CheckResult(ex, True, f"{x:.3g} × the mode frequencies: the first unstable "
                           f"design ({stable:.3g} × is still stable).")
    if stable is not None and stable * (1 - 1e-3) <= x < unstable:
        return CheckResult(ex, False, f"{x:.3g} × is still stable: go one step faster.", hint)
    if x > unstable:
        return CheckResult(ex, False, f"{x:.3g} × is unstable, but a slower speed already is.",
                           hint)
    return CheckResult(ex, False, f"{x:.3g} × gives a stable closed loop.", hint)


def _is_small(answer, bound: float) -> bool:
    try:
        return abs(float(answer)) < bound
    except (TypeError, ValueError):
        return False


#: Exercise 7.4's true plant: one more unmodelled mode than the chapter's k_2 = 2.
UNSTABLE_K2 = 3


def check_unstable_observer(kind) -> CheckResult:
    """Exercise 7.4: which of the stated designs (place 1.5×, LQE 10⁻⁴, reduced order 0.5×)
    no longer gives a stable loop when the true plant has k_2 = :data:`UNSTABLE_K2`
    unmodelled modes (mode 6 added).

    Parameters
    ----------
    kind : str
        The student's ``"place"``, ``"lqe"`` or ``"reduced"`` (``...`` while not done).

    Returns
    -------
    CheckResult
        Right, with the crossing pole's real part, or the answer's own rightmost pole.

    Raises
    ------
    RuntimeError
        If the model no longer has exactly one unstable stated design (the exercise would
        have no single answer).
    """
    p = _thesis()
    designs = {kind_: observer_view_data(p, kind_, speed=d.speed, noise_ratio=d.noise_ratio,
                                         k2=UNSTABLE_K2)
               for kind_, d in STATED_OBSERVERS.items()}
    unstable = [k for k, v in designs.items() if not v.stable]
    if len(unstable) != 1:
        raise RuntimeError(f"Exercise 7.4 expects exactly one unstable design with "
                           f"k2 = {UNSTABLE_K2}, the model gives {unstable}")
    expected = unstable[0]
    hint = (f"observer_view_data(p, kind, speed=..., noise_ratio=..., k2={UNSTABLE_K2}).stable "
            "for the three stated designs (place 1.5×, LQE ratio 1e-4, reduced order 0.5×).")
    res = check_choice("Exercise 7.4", kind, expected, options=tuple(designs), hint=hint)
    if res.ok is True:
        v = designs[expected]
        return CheckResult(res.exercise, True, f"{kind!r} is right: with k₂ = {UNSTABLE_K2} "
                           f"its loop's rightmost pole has Re s = "
                           f"{v.max_closed_loop_real:+.3f} rad/s.")
    if res.ok is False and kind in designs:
        v = designs[kind]
        return CheckResult(res.exercise, False, f"{kind!r} stays stable with k₂ = "
                           f"{UNSTABLE_K2} (rightmost pole Re s = "
                           f"{v.max_closed_loop_real:+.3f} rad/s); another does not.", hint)
    return res


def check_fom_frequency(freq_hz) -> CheckResult:
    """Exercise 7.5: the point of the chapter's grid FREQ_HZ [Hz] at which the stated
    pole-placement observer (1.5×, k₂ = 2) reaches the infimum of Re T(jω) of eq. 4.66.

    The grid point is asked for, so 0.1 % is accepted (the points are 2.3 % apart); an answer
    within 3 % (a finer grid, or mode 4's printed frequency) is told it is close but not the
    grid point.

    Parameters
    ----------
    freq_hz : float
        The student's frequency [Hz] (``...`` while not done).

    Returns
    -------
    CheckResult
        Right to 0.1 %, or the slip (the in-band minimum, rad/s, close but not the grid point).
    """
    p = _thesis()
    s = design_setup(p, 2)
    stated = STATED_OBSERVERS["place"]
    r = synthesized_output_tf(s["full"], DESIGN_FLEX,
                              thesis_observer(p, "place", speed=stated.speed), s["K"],
                              s["C_spr"], 2 * np.pi * FREQ_HZ)
    expected = float(FREQ_HZ[np.argmin(r.actual.real)])
    lo, hi = DISTORTION_BAND_HZ
    band = (FREQ_HZ >= lo) & (FREQ_HZ <= hi)
    in_band = float(FREQ_HZ[band][np.argmin(r.actual.real[band])])
    res = check_number("Exercise 7.5", freq_hz, expected, unit="Hz", rtol=1e-3,
                       hint="synthesized_output_tf(...) on 2π·FREQ_HZ with "
                            "thesis_observer(p, 'place', speed=1.5); FREQ_HZ at the argmin "
                            "of .actual.real.",
                       mistakes=[(in_band, "that is the lowest Re T inside 0.5–20 Hz; eq. "
                                           "4.66 takes the infimum over all frequencies.",
                                  1e-3)])
    if res.ok is False and near(freq_hz, expected, rtol=0.03):
        return CheckResult(res.exercise, False, "close (within 3 %), but not the grid point: "
                           "give the element of FREQ_HZ at which Re T is lowest.", res.hint)
    return res


def check_zeta4_with_observer(zeta4) -> CheckResult:
    """Exercise 7.6: ζ₄ of PD + SPR closed on the stated reduced-order observer's estimate
    (0.5×, k₂ = 2; eq. 4.42 on the estimate), to 0.5 % (the reduced-order range printed in
    §7.6 ends within 1 %).

    Parameters
    ----------
    zeta4 : float
        The student's damping ratio (``...`` while not done).

    Returns
    -------
    CheckResult
        Right to 0.5 %, or the slip (the ideal-state loop, the PD loop, a percentage).
    """
    d = evaluate_design(_thesis(), "reduced", STATED_OBSERVERS["reduced"].speed)
    expected = d.spr_mode("damping", 4)
    ideal = mode_summary(spr_closed_loop(thesis_spr_design("coupled"))).damping_ratio[4]
    pd = mode_summary(thesis_pd_system()).damping_ratio[4]
    return check_number("Exercise 7.6", zeta4, expected, rtol=5e-3,
                        hint="evaluate_design(p, 'reduced', 0.5).spr_mode('damping', 4); or "
                             "build observer_closed_loop(s['full'], 3, o, s['K'] + s['C_spr'], "
                             "s['C_spr']) and take mode 4's pole (unmodelled_mode_poles).",
                        mistakes=[(ideal, "that is the ideal-state PD + SPR loop (chapter 6): "
                                          "close the loop on the observer's estimate.", 3e-3),
                                  (pd, "that is the PD loop alone.", 3e-3),
                                  (100 * expected, "that is a percentage: give the ratio.",
                                   1e-2)])
