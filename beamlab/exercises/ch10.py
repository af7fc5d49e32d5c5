"""Self-checks for chapter 10, PZT actuation, LQR and drive-train non-linearities (drive-train
paper, seed 002). Every expected value is computed here from ``data/rpi_pzt1994.toml``, with
the paper's choices from :mod:`beamlab.pzt_paper`. Each question states its precision, and the
:class:`Expected` of each check says the same (the rules are :mod:`beamlab.exercises.rules`)."""
from __future__ import annotations

import numpy as np

from ..params import testbed
from .. import published
from ..pzt import clamped_free_modes, clamped_free_roots, placement
from ..pzt_paper import PLACEMENT_MODES, breakaway_gear_ratio, model, rotor_spring_hz
from . import CheckResult, Expected, Hints, exercise, judge

__all__ = ["check_five_mode_site", "check_table_b_slip", "check_breakaway_gear_ratio",
           "check_torsional_frequency", "EXERCISE_MODES", "hint", "HINTS"]

#: Modes superposed in Exercise 10.1 (Table 1 stops at four).
EXERCISE_MODES = 5

HINT_10_1 = ("evaluate beamlab.pzt.superposed_strain(p, 5, x) on a fine grid of x in [0, l], "
             "take |strain|, and find its first local maximum after the clamp (in cm: multiply "
             "metres by 100).")
HINT_10_2 = ("solve 2 pi f_1 = 1.8751**2 * t * sqrt(E / rho) for t, with f_1 Table B's "
             "fundamental in Hz (no 1/l², no 1/sqrt(12)).")
HINT_10_3 = ("at 10 V the motor gives k_motor k_amp x 10 V (Table F); geared N:1 the spindle "
             "gets N times that, which must exceed mu_static + the added friction.")
HINT_10_4 = ("k = 1/compliance in N m/rad; I_tot = p.hub_inertia + p.mass_per_length "
             "((R + l)^3 - R^3)/3 with R = other['hub_radius'].value and l = p.length; "
             "f = sqrt(k / I_tot) / (2 pi).")

#: Hints of the parts answered in words (shown by :func:`hint`).
HINTS = {
    "Exercise 10.2": ("Divide Table C's printed '~32 mm' by your thickness, and your thickness "
                      "by 1/8 in. Then ask which of the three slips (no 1/l², no 1/√12, the "
                      "thickness) could each alone explain Table B."),
    "Exercise 10.4": ("Put the three frequencies side by side: the beam's first clamped-free "
                      "mode (§10.1), yours, and the light rotor on the same spring. Which of "
                      "them can the hub loop reach on a direct drive, and what would N² I_motor "
                      "do to the last one?"),
}


#: ``hint("Exercise N.M")``: the folded hint of one of chapter 10's exercises.
hint = Hints("chapter 10", HINTS)


def _p():
    return testbed("rpi_pzt1994")


def _five_mode_site_expected() -> Expected:
    p = _p()
    n5 = EXERCISE_MODES
    expected = float(placement(p, n5).x_m[1] * 100)
    x = np.linspace(0.0, p.length, 20001)
    mistakes = []
    # The sum of |ψ_i''| (no signs) peaks elsewhere: a common slip.
    abs_sum = np.abs(clamped_free_modes(p, n5).shape(x, derivative=2)[1:]).sum(axis=0)
    inner = np.nonzero((abs_sum[1:-1] > abs_sum[:-2]) & (abs_sum[1:-1] >= abs_sum[2:]))[0]
    if inner.size:
        mistakes.append((float(x[inner[0] + 1] * 100), "that is the maximum of the sum of "
                         "|ψ_i''|: superpose the signed curvatures (all tips +1), then take the "
                         "absolute value.", 3e-3))
    for n in PLACEMENT_MODES:
        mistakes.append((float(placement(p, n).x_m[1] * 100), f"that is Table 1's x_2 for "
                         f"modes 1–{n}: superpose five modes.", 3e-3))
    return Expected(expected, unit="cm", decimals=1, mistakes=mistakes,
                    given=(1.0, float(n5), *map(float, PLACEMENT_MODES), 2.0, 10.3))


@exercise("Exercise 10.1", expected=_five_mode_site_expected)
def check_five_mode_site(x_cm) -> CheckResult:
    """Exercise 10.1: the first interior |strain| maximum of the superposed modes 1–5 (Table 1
    stops at four), in cm from the clamped end, with unit-tip shapes, to 1 decimal place.
    Recognises the sum of |ψ_i''| without signs, Table 1's own x_2 for three or four modes,
    and the unit slips of cm (metres, millimetres).

    Parameters
    ----------
    x_cm : float or Ellipsis
        The answer [cm] (``...`` while not done).

    Returns
    -------
    CheckResult
    """
    return judge("Exercise 10.1", x_cm, _five_mode_site_expected(), hint=HINT_10_1)


def _table_b_slip_expected() -> Expected:
    p = _p()
    f1 = published.load("rpi_pzt1994_tableB").value("mode", 1, "f_hz")
    alpha = float(clamped_free_roots(1)[0])
    c = float(np.sqrt(p.youngs_modulus / p.density))
    expected = 2 * np.pi * f1 / (alpha**2 * c)
    L = p.length
    printed_t = float(p.other["thickness_printed_si"].value)
    return Expected(
        float(expected), unit="m", sig_figs=3,
        given=(1.8751, 13.0, 12.0, printed_t, 1 / 8, p.thickness),
        mistakes=[
            (expected * L**2, "that keeps the 1/l²: eq. 13 read literally has none, because its "
                              "roots are the dimensionless alpha l."),
            (expected * np.sqrt(12), "that keeps the 1/sqrt(12) of sqrt(I/A): eq. 13's last "
                                     "form drops it."),
            (expected * np.sqrt(12) * L**2, "that is the thickness the correct formula would "
                                            "need: read eq. 13's last form literally."),
            (expected / (2 * np.pi), "that takes Table B's f in Hz as omega in rad/s: multiply "
                                     "by 2 pi first.")])


@exercise("Exercise 10.2", expected=_table_b_slip_expected)
def check_table_b_slip(thickness_m) -> CheckResult:
    """Exercise 10.2: the thickness t [m] with which eq. 13's last form taken literally,
    ω = α² t √(E/ρ) with the printed dimensionless root α = 1.8751 (no 1/l², no 1/√12) and
    Table C's E and ρ, gives exactly Table B's fundamental, to 3 significant figures.

    Parameters
    ----------
    thickness_m : float or Ellipsis
        The answer [m] (``...`` while not done).

    Returns
    -------
    CheckResult
    """
    return judge("Exercise 10.2", thickness_m, _table_b_slip_expected(), hint=HINT_10_2)


def _breakaway_expected() -> Expected:
    p = _p()
    o = p.other
    torque_max = p.amp_motor_gain_nm_per_v * o["command_voltage_max"].value
    return Expected(
        float(breakaway_gear_ratio(p)), unit="", sig_figs=3,
        given=(float(o["command_voltage_max"].value), float(o["added_friction"].value),
               13.0, 14.0),
        mistakes=[
            (float(o["added_friction"].value / torque_max),
             "that leaves out Table A's static friction, which the added friction comes on top "
             "of."),
            (float((o["dynamic_friction"].value + o["added_friction"].value) / torque_max),
             "that uses the dynamic friction: a hub at rest is held by the static one."),
            (float(torque_max / (o["static_friction"].value + o["added_friction"].value)),
             "that is the inverse: the ratio multiplies the motor's torque.")])


@exercise("Exercise 10.3", expected=_breakaway_expected)
def check_breakaway_gear_ratio(ratio) -> CheckResult:
    """Exercise 10.3: the smallest gear ratio N at which the motor, saturated at 10 V, can
    break the hub free of Table A's static friction plus the added 2.271 N m of Figs 13–14,
    to 3 significant figures.

    Parameters
    ----------
    ratio : float or Ellipsis
        The answer (dimensionless; ``...`` while not done).

    Returns
    -------
    CheckResult
    """
    return judge("Exercise 10.3", ratio, _breakaway_expected(), hint=HINT_10_3)


def _torsional_expected() -> Expected:
    p = _p()
    o = p.other
    i_tot = float(model(p, 1, include_motor_inertia=False).J[0, 0])   # I_hub + beam (eq. 23)
    k = 1.0 / o["compliance"].value
    return Expected(
        float(np.sqrt(k / i_tot) / (2 * np.pi)), unit="Hz", sig_figs=3,
        given=(0.14, 1e3 * o["compliance"].value, 3.0),
        mistakes=[(float(np.sqrt(k / p.hub_inertia) / (2 * np.pi)),
                   "that leaves out the beam's inertia about the spindle (Table C)."),
                  (float(rotor_spring_hz(p)), "that is the motor's rotor on the spring; the "
                   "question holds the motor and lets the hub and beam swing.", 1e-3)])


@exercise("Exercise 10.4", expected=_torsional_expected)
def check_torsional_frequency(freq_hz) -> CheckResult:
    """Exercise 10.4: the frequency [Hz] of the rigid hub + beam (I_tot) swinging on the
    drive-train compliance 0.14 mrad/(N m) with the motor held, to 3 significant figures.

    Parameters
    ----------
    freq_hz : float or Ellipsis
        The answer [Hz] (``...`` while not done).

    Returns
    -------
    CheckResult
    """
    return judge("Exercise 10.4", freq_hz, _torsional_expected(), hint=HINT_10_4)
