"""Self-checks for chapter 7, observers and their distortion (thesis §4.6). Every expected
value is computed here, from the parameters and beamlab's own observer designs, with the
accurate pole placement (the default of :mod:`beamlab.thesis`; the explorer's fast one is never
used for an answer)."""
from __future__ import annotations

import re
from functools import lru_cache

import numpy as np

from ..observers import synthesized_output_tf
from ..params import testbed
from ..spr import mode_summary, spr_closed_loop
from ..thesis import (DESIGN_FLEX, DISTORTION_BAND_HZ, FREQ_HZ, SENSORS, STATED_OBSERVERS,
                      design_setup, evaluate_design, observer_view_data, speed_grid,
                      thesis_observer, thesis_pd_system, thesis_spr_design)
from . import CheckResult, Expected, Hints, exercise, judge, judge_parts, not_done

__all__ = ["check_reduced_order_states", "check_place_distortion", "check_spillover_speed",
           "check_unstable_observer", "check_fom_frequency", "check_zeta4_with_observer",
           "hint", "HINTS"]


def _thesis():
    return testbed("hughes1992")


#: Exercise 7.1's design model: all five flexible modes of chapter 6's plant modelled.
REDUCED_ORDER_K1 = 5

#: Exercise 7.1's sensors: the chapter's two and the tip position.
REDUCED_ORDER_SENSORS = (*SENSORS, "tip")

HINT_7_1 = ("the design model has 2(k₁ + 1) states; each independent sensor gives one "
            "combination of them directly (eq. 4.68), so the observer estimates only the rest.")
HINT_7_2 = ("observer_view_data(p, 'place', speed=2.0, k2=2).distortion, a fraction (not a "
            "percentage).")
HINT_7_3 = ("loop over beamlab.thesis.speed_grid() with "
            "observer_view_data(p, 'reduced', speed=s, k2=2) and stop at the first "
            ".stable == False.")
HINT_7_4 = ("observer_view_data(p, kind, speed=..., noise_ratio=..., k2=3) for the three stated "
            "designs (place 1.5×, LQE ratio 1e-4, reduced order 0.5×): .stable, and "
            ".max_closed_loop_real for the rightmost pole.")
HINT_7_5 = ("synthesized_output_tf(...) on 2π·FREQ_HZ with thesis_observer(p, 'place', "
            "speed=1.5); FREQ_HZ at the argmin of .actual.real; compare it with Table 3.1's "
            "frequencies for the mode.")
HINT_7_6 = ("evaluate_design(p, 'reduced', 0.5).spr_mode('damping', 4); or build "
            "observer_closed_loop(s['full'], 3, o, s['K'] + s['C_spr'], s['C_spr']) and take "
            "mode 4's pole (unmodelled_mode_poles). Chapter 6's ideal-state value is "
            "mode_summary(spr_closed_loop(thesis_spr_design())).damping_ratio[4].")

#: The hints of chapter 7's exercises, by label (the checks show them with a verdict that is
#: not "correct"; :func:`hint` folds them for the parts answered in words).
HINTS = {
    "Exercise 7.1": HINT_7_1,
    "Exercise 7.2": HINT_7_2,
    "Exercise 7.3": HINT_7_3,
    "Exercise 7.4": HINT_7_4,
    "Exercise 7.5": HINT_7_5 + " For the 'why': over which frequencies does each yardstick "
                    "look, and what does each count?",
    "Exercise 7.6": HINT_7_6 + " For the 'why': how does the reduced-order estimate contain "
                    "modes 4–5 (eq. 4.76)?",
}


#: ``hint("Exercise N.M")``: the folded hint of one of chapter 7's exercises.
hint = Hints("chapter 7", HINTS)


# --- Exercise 7.1 ----------------------------------------------------------------------------
def _reduced_states_expected() -> Expected:
    n_sensors = len(REDUCED_ORDER_SENSORS)
    full = 2 * (REDUCED_ORDER_K1 + 1)
    expected = full - n_sensors
    two = full - len(SENSORS)
    return Expected(expected, unit="count", kind="count",
                    given=(float(REDUCED_ORDER_K1), float(DESIGN_FLEX)),
                    mistakes=[(full, "the full-order observer's count: the reduced-order one "
                                     "does not re-estimate what the sensors measure."),
                              (two, f"that is the count with the chapter's {len(SENSORS)} "
                                    f"sensors; the exercise adds the tip, {n_sensors} in all."),
                              (2 * (DESIGN_FLEX + 1) - len(SENSORS),
                               "that is the chapter's own observer (k₁ = 3, two sensors).")])


@exercise("Exercise 7.1", expected=_reduced_states_expected)
def check_reduced_order_states(n_states) -> CheckResult:
    """Exercise 7.1: how many states the reduced-order observer of eqs 4.67–4.70 has for a
    design model with k_1 = :data:`REDUCED_ORDER_K1` flexible modes and the three sensors of
    :data:`REDUCED_ORDER_SENSORS`.

    Parameters
    ----------
    n_states : int
        The student's count (``...`` while not done).

    Returns
    -------
    CheckResult
        Right (2(k_1 + 1) − 3), or which slip it is (the full-order count, two sensors, the
        chapter's own observer; the chapter's k_1 with three sensors, 5, is k_1 itself and
        refused as a number from the question).
    """
    return judge("Exercise 7.1", n_states, _reduced_states_expected(), hint=HINT_7_1)


# --- Exercise 7.2 ----------------------------------------------------------------------------
#: Exercise 7.2's pole-placement speed [× the design modes' frequencies].
PLACE_SPEED = 2.0


@lru_cache(maxsize=1)
def _place_distortion_expected() -> Expected:
    v = observer_view_data(_thesis(), "place", speed=PLACE_SPEED, k2=2)
    lo, hi = DISTORTION_BAND_HZ
    return Expected(v.distortion, unit="", sig_figs=3, given=(PLACE_SPEED, 2.0, lo, hi))


def _is_small(answer, bound: float) -> bool:
    try:
        return abs(float(answer)) < bound
    except (TypeError, ValueError):
        return False


@exercise("Exercise 7.2", expected=_place_distortion_expected)
def check_place_distortion(distortion) -> CheckResult:
    """Exercise 7.2: max |actual/ideal − 1| in 0.5–20 Hz, pole placement at
    :data:`PLACE_SPEED` ×, k_2 = 2 (eqs 4.53, 4.62), to 3 significant figures.

    Parameters
    ----------
    distortion : float
        The student's fraction (``...`` while not done).

    Returns
    -------
    CheckResult
        Right to 3 significant figures, or the slip (a percentage, the k_2 = 0 value).
    """
    ex = "Exercise 7.2"
    if not not_done(distortion) and not isinstance(distortion, (str, bool)) \
            and _is_small(distortion, 1e-6):
        return CheckResult(ex, False, "that is (close to) zero, the k₂ = 0 value: without "
                           "unmodelled modes every observer reproduces eq. 4.53 exactly. Use "
                           "k2=2.", HINT_7_2)
    return judge(ex, distortion, _place_distortion_expected(), hint=HINT_7_2)


# --- Exercise 7.3 ----------------------------------------------------------------------------
@lru_cache(maxsize=4)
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


def _spillover_speed_expected() -> Expected:
    stable, unstable = _first_unstable_reduced()
    if unstable is None:
        raise RuntimeError("Exercise 7.3 expects an unstable reduced-order speed on the grid")
    mistakes = [] if stable is None else [
        (stable, f"{stable:.3g} × is still stable: go one step faster.", 1e-3)]
    return Expected(unstable, unit="", sig_figs=3, given=(2.0,), mistakes=mistakes)


@exercise("Exercise 7.3", expected=_spillover_speed_expected)
def check_spillover_speed(speed) -> CheckResult:
    """Exercise 7.3: the slowest reduced-order speed on the slider's grid that is unstable,
    k_2 = 2 (spillover), to 3 significant figures.

    Parameters
    ----------
    speed : float
        The student's speed [× the design modes' frequencies] (``...`` while not done).

    Returns
    -------
    CheckResult
        Right to 3 significant figures, or whether the answer is still stable or past the
        first unstable one.
    """
    ex = "Exercise 7.3"
    spec = _spillover_speed_expected()
    res = judge(ex, speed, spec, hint=HINT_7_3)
    if res.ok is True:
        stable, _ = _first_unstable_reduced()
        return CheckResult(ex, True, f"{res.message} The first unstable design on the grid "
                           f"({stable:.3g} × is still stable).")
    generic = re.search(r" is (too large|too small) \(|is close but not right", res.message)
    if res.ok is False and generic:
        x = float(speed)
        unstable = float(spec.value)
        where = ("is past the first unstable speed: a slower one already is unstable"
                 if x > unstable else "gives a stable closed loop: go faster")
        return CheckResult(ex, False, f"{x:.3g} × {where}.", HINT_7_3)
    return res


# --- Exercise 7.4 ----------------------------------------------------------------------------
#: Exercise 7.4's true plant: one more unmodelled mode than the chapter's k_2 = 2.
UNSTABLE_K2 = 3


@lru_cache(maxsize=1)
def _stated_with_k2():
    p = _thesis()
    return {kind_: observer_view_data(p, kind_, speed=d.speed, noise_ratio=d.noise_ratio,
                                      k2=UNSTABLE_K2)
            for kind_, d in STATED_OBSERVERS.items()}


def _unstable_expected() -> dict:
    designs = _stated_with_k2()
    unstable = [k for k, v in designs.items() if not v.stable]
    if len(unstable) != 1:
        raise RuntimeError(f"Exercise 7.4 expects exactly one unstable design with "
                           f"k2 = {UNSTABLE_K2}, the model gives {unstable}")
    kind = unstable[0]
    return {
        "kind": Expected(kind, kind="choice", options=tuple(designs),
                         mistakes=[(k, f"{k!r} stays stable with k₂ = {UNSTABLE_K2}; another "
                                       "does not.") for k in designs if k != kind]),
        "doubling_time_s": Expected(np.log(2.0) / designs[kind].max_closed_loop_real,
                                    unit="s", sig_figs=3, given=(float(UNSTABLE_K2),),
                                    mistakes=[(1.0 / designs[kind].max_closed_loop_real,
                                               "that is 1/Re s, the time in which the "
                                               "amplitude grows by e; doubling takes ln 2 "
                                               "times that.", 2e-3),
                                              (designs[kind].max_closed_loop_real,
                                               "that is Re s itself [rad/s]: the doubling "
                                               "time is ln 2 / Re s.", 2e-3)]),
    }


@exercise("Exercise 7.4", expected=_unstable_expected)
def check_unstable_observer(kind=..., doubling_time_s=...) -> CheckResult:
    """Exercise 7.4: which of the stated designs (place 1.5×, LQE 10⁻⁴, reduced order 0.5×)
    no longer gives a stable loop when the true plant has k_2 = :data:`UNSTABLE_K2`
    unmodelled modes (mode 6 added), and the time in which its growing oscillation doubles
    in amplitude, ln 2 / Re s of the loop's rightmost pole [s], to 3 significant figures.

    Parameters
    ----------
    kind : str
        The student's ``"place"``, ``"lqe"`` or ``"reduced"`` (``...`` while not done).
    doubling_time_s : float
        ln 2 / Re s of that loop's rightmost closed-loop pole [s] (``...`` while not done).

    Returns
    -------
    CheckResult
        Right, or what each part looks like.

    Raises
    ------
    RuntimeError
        If the model no longer has exactly one unstable stated design (the exercise would
        have no single answer).
    """
    return judge_parts("Exercise 7.4", {"kind": kind, "doubling_time_s": doubling_time_s},
                       _unstable_expected(), hint=HINT_7_4)


# --- Exercise 7.5 ----------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _fom_expected() -> dict:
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
    measured = np.asarray(p.measured_freq_hz, dtype=float)
    mode = int(np.argmin(np.abs(measured - expected))) + 1
    return {
        "freq_hz": Expected(expected, unit="Hz", sig_figs=4, given=(stated.speed, 2.0),
                            mistakes=[(in_band, "that is the lowest Re T inside 0.5–20 Hz; eq. "
                                                "4.66 takes the infimum over all "
                                                "frequencies.", 1e-3),
                                      (float(measured[mode - 1]),
                                       f"that is mode {mode}'s measured frequency (Table 3.1), "
                                       "close but not the grid point: give the element of "
                                       "FREQ_HZ at which Re T is lowest.", 1e-3)]),
        "mode": Expected(mode, unit="count", kind="count", given=(2.0,)),
    }


@exercise("Exercise 7.5", expected=_fom_expected)
def check_fom_frequency(freq_hz=..., mode=...) -> CheckResult:
    """Exercise 7.5: the point of the chapter's grid FREQ_HZ [Hz] at which the stated
    pole-placement observer (1.5×, k₂ = 2) reaches the infimum of Re T(jω) of eq. 4.66, to 4
    significant figures (the grid points are 2.3 % apart), and the mode that lies there.

    Parameters
    ----------
    freq_hz : float
        The student's frequency [Hz] (``...`` while not done).
    mode : int
        The mode at that frequency (``...`` while not done).

    Returns
    -------
    CheckResult
        Right, or the slip of each part (the in-band minimum, rad/s, the mode's measured
        frequency instead of the grid point).
    """
    return judge_parts("Exercise 7.5", {"freq_hz": freq_hz, "mode": mode}, _fom_expected(),
                       hint=HINT_7_5)


# --- Exercise 7.6 ----------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _zeta4_expected() -> dict:
    d = evaluate_design(_thesis(), "reduced", STATED_OBSERVERS["reduced"].speed)
    expected = d.spr_mode("damping", 4)
    ideal = mode_summary(spr_closed_loop(thesis_spr_design("coupled"))).damping_ratio[4]
    pd = mode_summary(thesis_pd_system()).damping_ratio[4]
    return {
        "zeta4": Expected(expected, unit="", sig_figs=3,
                          given=(STATED_OBSERVERS["reduced"].speed, 2.0, 4.0),
                          mistakes=[(ideal, "that is the ideal-state PD + SPR loop (chapter "
                                            "6): close the loop on the observer's estimate.",
                                     3e-3),
                                    (pd, "that is the PD loop alone.", 3e-3)]),
        "vs_ideal": Expected("above" if expected > ideal else "below", kind="choice",
                             options=("above", "below"),
                             mistakes=[("below" if expected > ideal else "above",
                                        "compare your ζ₄ with chapter 6's ideal-state value "
                                        "(thesis_spr_design's closed loop).")]),
    }


@exercise("Exercise 7.6", expected=_zeta4_expected)
def check_zeta4_with_observer(zeta4=..., vs_ideal=...) -> CheckResult:
    """Exercise 7.6: ζ₄ of PD + SPR closed on the stated reduced-order observer's estimate
    (0.5×, k₂ = 2; eq. 4.42 on the estimate), to 3 significant figures, and whether it lies
    above or below chapter 6's ideal-state value.

    Parameters
    ----------
    zeta4 : float
        The student's damping ratio (``...`` while not done).
    vs_ideal : {"above", "below"}
        Where it lies against the ideal-state value (``...`` while not done).

    Returns
    -------
    CheckResult
        Right, or the slip of each part (the ideal-state loop, the PD loop, a percentage).
    """
    return judge_parts("Exercise 7.6", {"zeta4": zeta4, "vs_ideal": vs_ideal},
                       _zeta4_expected(), hint=HINT_7_6)
