"""Self-checks for chapter 5, the hub PD design by root locus. Every expected value is computed
here from the parameters (the thesis testbed, the 5-mode plant in AD units)."""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.optimize import minimize_scalar

from ..params import testbed
from ..pd import (minimum_omega_r, pd_closed_loop, pd_family, pole_table, rigid_body_design,
                  rigid_body_plant)
from ..plant import plant
from ..thesis import PLANT_FLEX, table4_1_gains
from . import CheckResult, Expected, Hints, exercise, judge

__all__ = ["check_minimum_omega_r", "check_design_omega_r", "check_faster_design_time_constant",
           "faster_design_poles", "FASTER_DESIGN_HZ",
           "check_mode2_peak_damping", "check_mode1_real_axis", "hint", "HINTS"]

#: The hint of each exercise's check (shown with a verdict that is not "correct").
HINTS = {
    "Exercise 5.1": "d_i = (2 ζ_r ω_r − b)/a must not be negative (eq. 4.20); b is the "
                    "rigid-body pole 1/τ_0, rigid_body_plant(sys).b.",
    "Exercise 5.2": "eq. 4.16 says ω_r² = a·p; a is rigid_body_plant(sys).a and p is Table "
                    "4.1's proportional gain (p_gain, from beamlab.thesis.table4_1_gains()).",
    "Exercise 5.3": "take the family's gains at ω_r = 2π·1 rad/s, fam = pd_family(rigid, "
                    "[2 * np.pi * 1.0]), build pd_closed_loop(sys, fam.p[0], fam.d[0]), and "
                    "among the real eigenvalues of its A take the one nearest the origin: "
                    "τ = −1/Re s.",
    "Exercise 5.4": "scan ω_r from minimum_omega_r(rigid) to 2π·4 rad/s, take the pole "
                    "labelled '2' from pole_table at each, and refine the largest "
                    "damping_ratio (scipy.optimize.minimize_scalar).",
    "Exercise 5.5": "along the family, count the complex pairs of pole_table(...): the first "
                    "ω_r with only four flexible pairs is where mode 1 has reached the real "
                    "axis; refine it by bisection.",
}
#: Hints to the questions each exercise asks in words (after its check).
WHY_HINTS = {
    "Exercise 5.1": "Put ω_r a little below your answer into eq. 4.20: what sign does d take, "
                    "and what does a negative rate gain do to the loop?",
    "Exercise 5.2": "Convert your ω_r to Hz and compare it with the 0.5–4 Hz of §4.4.2.",
    "Exercise 5.3": "Look at mode 1's damping ratio in pole_table(...) of the same loop, and "
                    "at the D/A command the 45° step asks for at t = 0 (p·ψ_ref) against the "
                    "±2047 AD the converter has.",
    "Exercise 5.4": "Compare your ω_r with Table 4.1's design (Exercise 5.2) and ζ_2 at both "
                    "(§5.4 printed the ratios to the open loop).",
    "Exercise 5.5": "The pair leaves the real axis again a little higher (the band shaded in "
                    "§5.3): compare the band's width with the distance from its top to Table "
                    "4.1's design.",
}


#: ``hint("Exercise N.M")``: the folded hint of one of chapter 5's exercises.
hint = Hints("chapter 5", {**HINTS, **WHY_HINTS})

#: Flexible modes of the plant (:data:`beamlab.thesis.PLANT_FLEX`).
N_FLEX = PLANT_FLEX
#: Exercise 5.3's member of the design family [Hz]: a faster design than Table 4.1's.
FASTER_DESIGN_HZ = 1.0
#: The ω_r range searched [rad/s]: the family's start (eq. 4.23) to 4 Hz.
_OMEGA_MAX_RAD_S = 2 * np.pi * 4.0


@lru_cache(maxsize=1)
def _setup():
    sys = plant(testbed("hughes1992"), N_FLEX, units="ad", normalisation="hub_angle")
    return sys, rigid_body_plant(sys)


def _poles_at(omega_r_rad_s: float):
    sys, rigid = _setup()
    fam = pd_family(rigid, [omega_r_rad_s])
    return pole_table(pd_closed_loop(sys, float(fam.p[0]), float(fam.d[0])), N_FLEX)


def _mode(poles, label):
    return next((mp for mp in poles if mp.mode == label), None)



def _minimum_expected() -> Expected:
    _, rigid = _setup()
    return Expected(minimum_omega_r(rigid, zeta_r=1.0), unit="rad/s", sig_figs=4,
                    given=(1.0,), mistakes=(
                        (rigid.b, "that is b = 1/τ_0 itself: d = 0 where 2 ζ_r ω_r = b, so "
                                  "divide by 2 ζ_r.", 2e-3),))


@exercise("Exercise 5.1", expected=_minimum_expected)
def check_minimum_omega_r(omega_rad_s) -> CheckResult:
    """Exercise 5.1: the smallest useful ω_r of the design family [rad/s] (eq. 4.23, ζ_r = 1),
    to 4 significant figures.

    Parameters
    ----------
    omega_rad_s : float
        The student's ω_r1 [rad/s]; ``...`` while not done.

    Returns
    -------
    CheckResult
        ``ok`` True, False, or None while the answer is still ``...``; a message and a hint.
    """
    return judge("Exercise 5.1", omega_rad_s, _minimum_expected(), hint=HINTS["Exercise 5.1"])


def _design_expected() -> Expected:
    _, rigid = _setup()
    p_gain, d_gain = table4_1_gains()
    expected = rigid_body_design(rigid, p_gain, d_gain).omega_r_rad_s
    return Expected(expected, unit="rad/s", sig_figs=4, mistakes=(
        (np.sqrt(p_gain / rigid.a), "that is √(p/a): eq. 4.16 is ω_r² = a·p.", 2e-3),))


@exercise("Exercise 5.2", expected=_design_expected)
def check_design_omega_r(omega_rad_s) -> CheckResult:
    """Exercise 5.2: the rigid-body design ω_r [rad/s] behind Table 4.1's gains (eq. 4.16),
    to 4 significant figures.

    Parameters
    ----------
    omega_rad_s : float
        The student's ω_r [rad/s]; ``...`` while not done.

    Returns
    -------
    CheckResult
        ``ok`` True, False, or None while the answer is still ``...``; a message and a hint.
    """
    return judge("Exercise 5.2", omega_rad_s, _design_expected(), hint=HINTS["Exercise 5.2"])


def faster_design_poles(*, omega_r_hz: float = FASTER_DESIGN_HZ):
    """The pole table (as :func:`beamlab.pd.pole_table`) of the family's gains at ``omega_r_hz``
    [Hz] (ζ_r = 1, eqs 4.19–4.20) on the full 5-mode plant: Exercise 5.3's design.

    Parameters
    ----------
    omega_r_hz : float, keyword-only
        The design's ω_r [Hz] (default :data:`FASTER_DESIGN_HZ`).

    Returns
    -------
    list of beamlab.pd.ModePole

    Raises
    ------
    ValueError
        If ``omega_r_hz`` is not a positive frequency.
    """
    if not np.isfinite(omega_r_hz) or omega_r_hz <= 0:
        raise ValueError(f"omega_r_hz = {omega_r_hz!r} Hz: must be a positive frequency")
    return _poles_at(2 * np.pi * float(omega_r_hz))


def _faster_expected() -> Expected:
    sys, rigid = _setup()
    poles = faster_design_poles()
    p_gain, d_gain = table4_1_gains()
    design = _mode(pole_table(pd_closed_loop(sys, p_gain, d_gain), N_FLEX), "0").time_constant_s
    w_r = 2 * np.pi * FASTER_DESIGN_HZ
    return Expected(_mode(poles, "0").time_constant_s, unit="s", sig_figs=4,
                    given=(FASTER_DESIGN_HZ, 0.38, 1.85), mistakes=(
        (design, "that is Table 4.1's design (Table 4.2's mode 0), not the family's member "
                 f"at {FASTER_DESIGN_HZ:g} Hz.", 2e-3),
        (_mode(poles, "1").time_constant_s, "that is mode 1's pair (τ = 1/(ζω)), not a real "
                                            "pole.", 2e-3),
        (_mode(poles, "0b").time_constant_s, "that is the fast real pole far to the left; "
                                             "the slowest is the one nearest the origin.",
         2e-3),
        (1.0 / w_r, "that is 1/ω_r, the rigid-body-only double pole: with the flexible "
                    "modes the pair splits.", 2e-3),
        (1.0 / rigid.b, "that is the open-loop τ_0 of the hub friction (Table 3.1), not the "
                        "closed loop's.", 2e-3)))


@exercise("Exercise 5.3", expected=_faster_expected)
def check_faster_design_time_constant(tau_s) -> CheckResult:
    """Exercise 5.3: the time constant [s] of the slowest real closed-loop pole with the
    family's gains at ω_r = :data:`FASTER_DESIGN_HZ` (ζ_r = 1, eqs 4.19–4.20) on the full
    (5-mode) plant, to 4 significant figures. Recognised slips: Table 4.1's design, mode 1's
    pair, the fast real pole, 1/ω_r, the open-loop τ_0; the question's 0.38 s and 1.85 s are
    refused.

    Parameters
    ----------
    tau_s : float
        The student's time constant [s]; ``...`` while not done.

    Returns
    -------
    CheckResult
        ``ok`` True, False, or None while the answer is still ``...``; a message and a hint.
    """
    return judge("Exercise 5.3", tau_s, _faster_expected(), hint=HINTS["Exercise 5.3"])


def _zeta2(omega_r_rad_s: float) -> float:
    mp = _mode(_poles_at(omega_r_rad_s), "2")
    return mp.damping_ratio if mp is not None else np.nan


@lru_cache(maxsize=1)
def _mode2_peak() -> tuple[float, float]:
    """(ω_r [rad/s], ζ_2) where mode 2's damping ratio peaks along the family."""
    _, rigid = _setup()
    grid = np.linspace(minimum_omega_r(rigid, zeta_r=1.0), _OMEGA_MAX_RAD_S, 400)
    zeta = np.array([_zeta2(w) for w in grid])
    k = int(np.nanargmax(zeta))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    best = minimize_scalar(lambda w: -_zeta2(w), bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-7})
    return float(best.x), float(-best.fun)


def _peak_expected() -> Expected:
    w_peak, _ = _mode2_peak()
    # The peak is flat: 1 % in ω_r changes ζ_2 by far less than 1 %.
    return Expected(w_peak, unit="rad/s", rtol=1e-2, mistakes=(
        (w_peak / (2 * np.pi), "that is the peak's ω_r in Hz (or, by coincidence, the log10 "
                               "of it in rad/s): give ω_r in rad/s (multiply the Hz by 2π)."),))


@exercise("Exercise 5.4", expected=_peak_expected)
def check_mode2_peak_damping(omega_rad_s) -> CheckResult:
    """Exercise 5.4: the ω_r [rad/s] along the family at which mode 2's damping ratio peaks,
    within 1 % (the peak is flat).

    Parameters
    ----------
    omega_rad_s : float
        The student's ω_r [rad/s]; ``...`` while not done.

    Returns
    -------
    CheckResult
        ``ok`` True, False, or None while the answer is still ``...``; a message and a hint.
    """
    return judge("Exercise 5.4", omega_rad_s, _peak_expected(), hint=HINTS["Exercise 5.4"])


@lru_cache(maxsize=1)
def _mode1_break_in() -> float:
    """The smallest ω_r [rad/s] at which mode 1's pair has reached the real axis."""
    _, rigid = _setup()

    def on_axis(w: float) -> bool:           # fewer complex pairs than flexible modes
        return sum(1 for mp in _poles_at(w) if not mp.is_real) < N_FLEX

    grid = np.linspace(minimum_omega_r(rigid, zeta_r=1.0), _OMEGA_MAX_RAD_S, 800)
    k = next(i for i, w in enumerate(grid) if on_axis(w))
    lo, hi = grid[k - 1], grid[k]
    for _ in range(60):                      # bisection on the event itself
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if on_axis(mid) else (mid, hi)
    return 0.5 * (lo + hi)


def _meet_expected() -> Expected:
    return Expected(_mode1_break_in(), unit="rad/s", sig_figs=3)


@exercise("Exercise 5.5", expected=_meet_expected)
def check_mode1_real_axis(omega_rad_s) -> CheckResult:
    """Exercise 5.5: the smallest ω_r [rad/s] at which mode 1's poles meet on the real axis,
    to 3 significant figures.

    Parameters
    ----------
    omega_rad_s : float
        The student's ω_r [rad/s]; ``...`` while not done.

    Returns
    -------
    CheckResult
        ``ok`` True, False, or None while the answer is still ``...``; a message and a hint.
    """
    return judge("Exercise 5.5", omega_rad_s, _meet_expected(), hint=HINTS["Exercise 5.5"])
