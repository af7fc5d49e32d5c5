"""Self-checks for chapter 3, sensors and positive realness. Every expected value is computed
here, from the parameters and the thesis's equations; each check says the precision its
question asks for (:class:`beamlab.exercises.Expected`) and is registered with
:func:`beamlab.exercises.exercise`."""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from ..beam import modes
from ..params import testbed
from ..passivity import drop_hub_angle_state, feedback_abscissa
from ..plant import plant
from ..sensors import linear_strain_relative_error, positive_real_limit
from . import CheckResult, Expected, Hints, exercise, judge, judge_parts

__all__ = ["check_one_percent_slope", "check_limit_three_modes", "check_gauge0_mode_count",
           "check_critical_gain", "CRITICAL_GAIN_GAUGE_M", "HINTS", "hint"]

#: The gauge position of Exercise 3.4 [m].
CRITICAL_GAIN_GAUGE_M = 0.1

#: The hint of every exercise of the chapter (a wrong or pending verdict shows it).
HINTS = {
    "Exercise 3.1": "solve (1 + w'²)^(3/2) − 1 = 0.01 for w' (brentq between 0 and 1, or "
                    "invert it by hand); give w' in radians and, converted, in degrees.",
    "Exercise 3.2": "evaluate m.shape(x, derivative=2)[i] for i = 1, 2, 3 on a fine grid of x, "
                    "find each mode's first sign change away from the hub, refine it with "
                    "brentq, and take the smallest; give it in millimetres.",
    "Exercise 3.3": "mode i's first curvature zero moves towards the hub as i grows: find the "
                    "first mode whose zero lies below 6.5 mm (beamlab.sensors."
                    "positive_real_limit on beamlab.modes(p, 80) gives every mode's first zero "
                    "in .first_zero_m).",
    "Exercise 3.4": "build the plant with gauge_positions=[0.1], drop the hub-angle state "
                    "(beamlab.passivity.drop_hub_angle_state), sweep k on a log grid with "
                    "beamlab.passivity.feedback_abscissa, and refine the first sign change with "
                    "brentq.",
}


#: ``hint("Exercise N.M")``: the folded hint of one of chapter 3's exercises.
hint = Hints("chapter 3", HINTS)


def _thesis():
    return testbed("hughes1992")


# --- Exercise 3.1 ---------------------------------------------------------------------------
def _slope_expected() -> dict:
    exact = brentq(lambda s: linear_strain_relative_error(s) - 0.01, 0.0, 1.0, xtol=1e-14)
    series = math.sqrt(0.01 / 1.5)          # the first-order estimate (3/2) w'² = 1 %
    message = "the small-slope estimate from (3/2)w'² = 0.01; solve the exact relation instead."
    # Radians to 3 figures (where the estimate agrees), degrees to 4 (where it does not).
    return {
        "slope_rad": Expected(exact, unit="rad", sig_figs=3, given=(0.01, 1.0)),
        "slope_deg": Expected(math.degrees(exact), unit="deg", sig_figs=4, given=(0.01, 1.0),
                              mistakes=[(math.degrees(series), message, 1e-4)]),
    }


@exercise("Exercise 3.1", expected=_slope_expected)
def check_one_percent_slope(*, slope_rad=..., slope_deg=...) -> CheckResult:
    """Exercise 3.1: the slope w' at which the linear law (3.48) overstates the strain of the
    exact relation (3.47) by 1 %, in radians to 3 significant figures and in degrees to 4.

    Parameters
    ----------
    slope_rad : float
        The slope w' [rad]. ``...`` or None: not done yet.
    slope_deg : float
        The same slope [deg]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict on both parts, with what a wrong answer looks like.
    """
    return judge_parts("Exercise 3.1", {"slope_rad": slope_rad, "slope_deg": slope_deg},
                       _slope_expected(), hint=HINTS["Exercise 3.1"])


# --- Exercise 3.2 ---------------------------------------------------------------------------
def _limit_expected() -> Expected:
    limit = positive_real_limit(modes(_thesis(), 3), 3)
    mistakes = [(z * 1e3, f"that is where mode {i} changes sign; another mode does so nearer "
                          "the hub.")
                for i, z in enumerate(limit.first_zero_m, 1)
                if np.isfinite(z) and i != limit.mode]
    five = positive_real_limit(modes(_thesis(), 5), 5)
    mistakes.append((five.x_m * 1e3, "that is x* for five modes (§3.5); the question's "
                                     "designer models three."))
    return Expected(limit.x_m * 1e3, unit="mm", sig_figs=4, mistakes=mistakes)


@exercise("Exercise 3.2", expected=_limit_expected)
def check_limit_three_modes(x_mm) -> CheckResult:
    """Exercise 3.2: x* [mm] for a three-mode model, where the first curvature φ_i''(x),
    i ≤ 3, changes sign, to 4 significant figures.

    Parameters
    ----------
    x_mm : float
        The answer, x* [mm]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 3.2", x_mm, _limit_expected(), hint=HINTS["Exercise 3.2"])


# --- Exercise 3.3 ---------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _gauge0_mode_count(n_max: int = 100) -> int:
    p = _thesis()
    x0 = p.gauge_positions[0]
    zeros = positive_real_limit(modes(p, n_max), n_max).first_zero_m
    below = np.nonzero(np.nan_to_num(zeros, nan=np.inf) < x0)[0]
    if not below.size:
        raise RuntimeError(f"no mode up to {n_max} changes sign before gauge #0")
    return int(below[0]) + 1


def _mode_count_expected() -> Expected:
    n = _gauge0_mode_count()
    return Expected(n, unit="count", kind="count", given=(5.0, 6.5, 80.0), mistakes=[
        (n - 1, "that is the largest number of modes that still keeps every entry positive; "
                "the question asks for the first that does not.", 0.0)])


@exercise("Exercise 3.3", expected=_mode_count_expected)
def check_gauge0_mode_count(n_modes) -> CheckResult:
    """Exercise 3.3: the smallest number of modelled modes for which gauge #0's C row has a
    negative entry (its rate is then no longer PR for every damping), a whole number.

    Parameters
    ----------
    n_modes : int
        The answer, a number of flexible modes. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    res = judge("Exercise 3.3", n_modes, _mode_count_expected(), hint=HINTS["Exercise 3.3"])
    if res.ok:
        n = _gauge0_mode_count()
        return CheckResult(res.exercise, True, f"{n} is right: with {n} modes mode {n}'s "
                           "curvature changes sign before 6.5 mm; with one fewer every entry "
                           "is positive.")
    return res


# --- Exercise 3.4 ---------------------------------------------------------------------------
@lru_cache(maxsize=2)
def _critical_gain(x_m: float = CRITICAL_GAIN_GAUGE_M) -> tuple[float, float]:
    """The exact critical gain and its first-order estimate 2ζ_5ω_5/|c_5b_5|."""
    p = _thesis()
    full = plant(p, 5, units="ad", gauge_positions=[x_m], outputs=["gauge0_rate"])
    sys = drop_hub_angle_state(full)
    k = np.logspace(-6, 2, 161)
    a = feedback_abscissa(sys, k)
    j = int(np.argmax(a > 0))
    if a[j] <= 0:
        raise RuntimeError("the loop stays stable up to k = 100")
    exact = brentq(lambda g: float(feedback_abscissa(sys, [g])[0]), k[j - 1], k[j],
                   xtol=1e-14, rtol=1e-12)
    cb = full.C[0, 3::2] * full.B[3::2, 0]
    sigma = np.asarray(p.measured_damping_ratio[:5]) * 2 * np.pi * np.asarray(
        p.measured_freq_hz[:5])
    worst = int(np.argmin(cb))
    return float(exact), float(2 * sigma[worst] / abs(cb[worst]))


def _critical_gain_expected() -> Expected:
    exact, first_order = _critical_gain()
    # 4 figures: to 3 the first-order estimate would pass as well.
    return Expected(exact, unit="", sig_figs=4, given=(0.1, 100.0, 5.0), mistakes=[
        (first_order, "that is the first-order estimate 2ζ₅ω₅/|c₅b₅|; the question asks for "
                      "the exact crossing (refine it with brentq).", 5e-4)])


@exercise("Exercise 3.4", expected=_critical_gain_expected)
def check_critical_gain(k_critical) -> CheckResult:
    """Exercise 3.4: the smallest gain k > 0 at which u = −k·(gauge rate) destabilises the
    five-mode plant, for a gauge at 100 mm, to 4 significant figures (AD units of command per
    AD unit/s of gauge rate).

    Parameters
    ----------
    k_critical : float
        The answer, k [AD units of command per AD unit/s of gauge rate]. ``...`` or None: not
        done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 3.4", k_critical, _critical_gain_expected(),
                 hint=HINTS["Exercise 3.4"])
