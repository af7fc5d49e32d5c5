"""Self-checks for chapter 3, sensors and positive realness. Every expected value is computed
here, from the parameters and the thesis's equations."""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from ..beam import modes
from ..params import testbed
from ..passivity import drop_hub_angle_state, feedback_abscissa
from ..plant import plant
from ..sensors import linear_strain_relative_error, positive_real_limit
from . import CheckResult, check_number, near, not_done, pending

__all__ = ["check_one_percent_slope", "check_limit_three_modes", "check_gauge0_mode_count",
           "check_critical_gain", "CRITICAL_GAIN_GAUGE_M"]

#: The gauge position of Exercise 3.4 [m].
CRITICAL_GAIN_GAUGE_M = 0.1


def _thesis():
    return testbed("hughes1992")


def check_one_percent_slope(slope_rad) -> CheckResult:
    """Exercise 3.1: the slope w' [rad] at which the linear law (3.48) overstates the strain of
    the exact relation (3.47) by 1 %.

    Parameters
    ----------
    slope_rad : float
        The answer, the slope w' [rad]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    expected = brentq(lambda s: linear_strain_relative_error(s) - 0.01, 0.0, 1.0, xtol=1e-14)
    series = math.sqrt(0.01 / 1.5)          # the first-order estimate (3/2) w'² = 1 %
    return check_number("Exercise 3.1", slope_rad, expected, unit="rad", rtol=1e-4,
                        hint="solve (1 + w'²)^(3/2) − 1 = 0.01 for w' (brentq between 0 and 1, "
                             "or invert it by hand); the answer is in radians.",
                        mistakes=[(series, "the small-slope estimate from (3/2)w'² = 0.01; "
                                           "solve the exact relation instead.")])



def check_limit_three_modes(x_mm) -> CheckResult:
    """Exercise 3.2: x* [mm] for a three-mode model: where the first curvature φ_i''(x),
    i ≤ 3, changes sign.

    Parameters
    ----------
    x_mm : float
        The answer, x* [mm]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    m = modes(_thesis(), 3)
    limit = positive_real_limit(m, 3)
    expected = limit.x_m * 1e3
    res = check_number("Exercise 3.2", x_mm, expected, unit="mm", rtol=1e-4,
                       hint="evaluate m.shape(x, derivative=2)[i] for i = 1, 2, 3 on a fine grid of x, find "
                            "each mode's first sign change away from the hub, refine it with "
                            "brentq, and take the smallest; give it in millimetres.")
    if res.ok is False:
        for i, z in enumerate(limit.first_zero_m, 1):
            if np.isfinite(z) and i != limit.mode and near(x_mm, z * 1e3, rtol=1e-3):
                return CheckResult(res.exercise, False, f"{float(x_mm):.6g} mm is where mode "
                                   f"{i} changes sign; another mode does so nearer the hub.",
                                   res.hint)
    return res


def _gauge0_mode_count(n_max: int = 100) -> int:
    p = _thesis()
    x0 = p.gauge_positions[0]
    zeros = positive_real_limit(modes(p, n_max), n_max).first_zero_m
    below = np.nonzero(np.nan_to_num(zeros, nan=np.inf) < x0)[0]
    if not below.size:
        raise RuntimeError(f"no mode up to {n_max} changes sign before gauge #0")
    return int(below[0]) + 1


def check_gauge0_mode_count(n_modes) -> CheckResult:
    """Exercise 3.3: the smallest number of modelled modes for which gauge #0's C row has a
    negative entry (its rate is then no longer PR for every damping).

    Parameters
    ----------
    n_modes : int
        The answer, a number of flexible modes. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    ex = "Exercise 3.3"
    hint = ("mode i's first curvature zero moves towards the hub as i grows: find the first "
            "mode whose zero lies below 6.5 mm (beamlab.sensors.positive_real_limit on "
            "beamlab.modes(p, 80) gives every mode's first zero in .first_zero_m).")
    if not_done(n_modes):
        return pending(ex, hint)
    expected = _gauge0_mode_count()
    try:
        value = float(n_modes)
    except (TypeError, ValueError):
        return CheckResult(ex, False, f"the answer should be a whole number, not {n_modes!r}.",
                           hint)
    if value != int(value):
        return CheckResult(ex, False, f"{value:g} is not a whole number of modes.", hint)
    n = int(value)
    if n == expected:
        return CheckResult(ex, True, f"{n} is right: with {n} modes mode {n}'s curvature changes "
                           "sign before 6.5 mm; with one fewer every entry is positive.")
    if n == expected - 1:
        return CheckResult(ex, False, f"{n} is the largest number of modes that still keeps "
                           "every entry positive; the question asks for the first that does not.",
                           hint)
    return CheckResult(ex, False, f"{n} is too {'small' if n < expected else 'large'}.", hint)


def _critical_gain(x_m: float = CRITICAL_GAIN_GAUGE_M) -> float:
    p = _thesis()
    sys = drop_hub_angle_state(plant(p, 5, units="ad", gauge_positions=[x_m],
                                     outputs=["gauge0_rate"]))
    k = np.logspace(-6, 2, 161)
    a = feedback_abscissa(sys, k)
    j = int(np.argmax(a > 0))
    if a[j] <= 0:
        raise RuntimeError("the loop stays stable up to k = 100")
    return brentq(lambda g: float(feedback_abscissa(sys, [g])[0]), k[j - 1], k[j],
                  xtol=1e-14, rtol=1e-12)


def check_critical_gain(k_critical) -> CheckResult:
    """Exercise 3.4: the smallest gain k > 0 at which u = −k·(gauge rate) destabilises the
    five-mode plant, for a gauge at 100 mm (AD units of command per AD unit/s of gauge rate).

    Parameters
    ----------
    k_critical : float
        The answer, k [AD units of command per AD unit/s of gauge rate]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    expected = _critical_gain()
    res = check_number("Exercise 3.4", k_critical, expected, rtol=2e-3,
                       hint="build the plant with gauge_positions=[0.1], drop the hub-angle "
                            "state (beamlab.passivity.drop_hub_angle_state), sweep k on a log "
                            "grid with beamlab.passivity.feedback_abscissa, and refine the first "
                            "sign change with brentq.")
    return res
