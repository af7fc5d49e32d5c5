"""Self-checks for chapter 9, fibre-optic sensing and phase compensation (fibre report).
Every expected value is computed here from the parameters and the printed equations; the
report's design (its transfer functions, readings, gains, the linear range's 5 %) is read from
:mod:`beamlab.fibre_report`. Each question states its precision, and the :class:`Expected`
of each check says the same (the rules are :mod:`beamlab.exercises.rules`)."""
from __future__ import annotations

from .. import fibre, published
from ..fibre_report import (LINEAR_RANGE_ERROR, SLEWING_BEAM_READING, compensator,
                            report_design, report_factors, report_tf)
from ..params import testbed
from ..phase_compensation import compensator_phase, departure_angles, required_phase, wrap_deg
from . import CheckResult, Expected, Hints, exercise, judge

__all__ = ["check_linear_range", "check_lag_phase", "check_cofs_departure",
           "check_first_pole_compensator_phase", "check_slewing_departure", "hint", "HINTS"]

HINT_9_1 = ("solve 1 - sin(x)/x = 0.05 for x in (0, pi) with scipy.optimize.brentq; the answer "
            "is in radians.")
HINT_9_2 = ("evaluate (s**2 + 6.6*s + 21.6)/(s**2 + 0.44*s + 0.098) at s = 1.1j and take "
            "np.degrees(np.angle(...)).")
HINT_9_3 = ("phi = 180 + sum of angles from the zeros - sum of angles from the other poles, at "
            "p_1 = -0.02 + 1.1j; s^3 is three zeros at 0.")
HINT_9_4 = ("fr.report_design(p).uncompensated[0].imag is the frequency; evaluate G(1j*w) and "
            "take its angle in degrees.")
HINT_9_5 = ("poles -0.4 ± 4.8j and -1.3 ± 33j, zeros 0, -1.15, -0.5 ± 61j; the gain -2.3 is "
            "negative, so the angle condition starts from 0 deg, not 180 deg.")

#: Hints of the questions answered in words (shown by :func:`hint`).
HINTS = {
    "Exercise 9.4": ("Compare the phase G adds with the phase the model asks for at that pole "
                     "(sec. 9.4's table). Then look at where the departure angle points without "
                     "G: a pole that leaves almost vertically needs only a little push to lean "
                     "left. G's zeros and poles act at the pole itself, not only at jω."),
    "Exercise 9.5": ("Two things a beam model fixes without any angle: a beam's second bending "
                     "mode lies far above its first, and a vibration mode is lightly damped "
                     "(Remark 2 of App. A excludes heavily damped poles). Check the printed "
                     "pair against both, and compare the read pair with sec. 9.4's model of "
                     "the same beam."),
}


#: ``hint("Exercise N.M")``: the folded hint of one of chapter 9's exercises.
hint = Hints("chapter 9", HINTS)


def _linear_range_expected() -> Expected:
    return Expected(fibre.linear_range(LINEAR_RANGE_ERROR), unit="rad", sig_figs=3,
                    given=(5.0, 100 * LINEAR_RANGE_ERROR, LINEAR_RANGE_ERROR, 12.0),
                    mistakes=[(fibre.linear_range(0.01), "that is the 1 % range; the exercise "
                               "asks for 5 %.", 1e-3)])


@exercise("Exercise 9.1", expected=_linear_range_expected)
def check_linear_range(delta_gamma_rad) -> CheckResult:
    """Exercise 9.1: the largest fibre phase |ΔΓ| [rad] for which eq. 12's linear
    approximation is within 5 % of the sine, to 3 significant figures.

    Parameters
    ----------
    delta_gamma_rad : float
        The student's answer [rad].

    Returns
    -------
    CheckResult
    """
    return judge("Exercise 9.1", delta_gamma_rad, _linear_range_expected(), hint=HINT_9_1)


def _lag_phase_expected() -> Expected:
    printed = published.load("vt_fiber1989_appA_compensator_phase").value(
        "quantity", "lag_compensator_phase", "phase_deg")
    return Expected(float(compensator_phase(report_tf(7), 1.1)[0]), unit="deg", decimals=1,
                    given=(6.6, 21.6, 0.44, 0.098, 1.1, 7.0),
                    mistakes=[(printed, "the report's round number; compute the phase of eq. 7 "
                                        "itself.", 1e-3)])


@exercise("Exercise 9.2", expected=_lag_phase_expected)
def check_lag_phase(phase_deg) -> CheckResult:
    """Exercise 9.2: arg C_lag(j 1.1) [deg] of App. A eq. 7, to 1 decimal place.

    Parameters
    ----------
    phase_deg : float
        The student's answer [deg].

    Returns
    -------
    CheckResult
    """
    return judge("Exercise 9.2", phase_deg, _lag_phase_expected(), hint=HINT_9_2)


def _cofs_departure_expected() -> Expected:
    k, z, p = report_factors(5)
    expected = float(departure_angles((z, p), gain_sign=1 if k > 0 else -1).angle_deg[0])
    printed = next(float(r["phi_deg"]) for r in
                   published.load("vt_fiber1989_appA_departure_angles").rows
                   if r["example"] == "cofs1_mast" and r["mode"] == "1")
    return Expected(expected, unit="deg", decimals=1, given=(-0.02, 1.1, 5.0),
                    mistakes=[(printed, "what the report prints; eq. 5 as printed does not give "
                                        "it (it needs the actuator pole pair eq. 5 lacks, "
                                        "sec. 9.3). Compute the angle of eq. 5 as printed.",
                               1e-3),
                              (float(required_phase(expected)), "that is the phase to add "
                               "(180 - phi), not the departure angle phi.", 1e-3)])


@exercise("Exercise 9.3", expected=_cofs_departure_expected)
def check_cofs_departure(angle_deg) -> CheckResult:
    """Exercise 9.3: the departure angle [deg] of the COFS-I mast's first-mode pole from eq. 5
    as printed (positive gain, negative feedback), to 1 decimal place.

    Parameters
    ----------
    angle_deg : float
        The student's answer [deg].

    Returns
    -------
    CheckResult
    """
    return judge("Exercise 9.3", angle_deg, _cofs_departure_expected(), hint=HINT_9_3)


def _first_pole_phase_expected() -> Expected:
    d = report_design(testbed("vt_fiber1989"))
    return Expected(float(compensator_phase(compensator(), d.uncompensated[0].imag)[0]),
                    unit="deg", decimals=1, given=(2.0, 7.0, 30.0, 50.0, 60.0),
                    mistakes=[(float(d.required_deg[0]), "that is the phase the model asks "
                               "for at the first pole (sec. 9.4), not the phase G adds there.",
                               1e-3)])


@exercise("Exercise 9.4", expected=_first_pole_phase_expected)
def check_first_pole_compensator_phase(phase_deg) -> CheckResult:
    """Exercise 9.4: the phase [deg] G(s) of eq. 50 adds at the first uncompensated pole's
    frequency (Im s of the first pole, the recorded gains), to 1 decimal place.

    Parameters
    ----------
    phase_deg : float
        The student's answer [deg].

    Returns
    -------
    CheckResult
    """
    return judge("Exercise 9.4", phase_deg, _first_pole_phase_expected(), hint=HINT_9_4)


def _slewing_departure_expected() -> Expected:
    k, z, p = report_factors(9, reading=SLEWING_BEAM_READING)
    expected = float(departure_angles((z, p), gain_sign=1 if k > 0 else -1).angle_deg[0])
    kl, zl, pl = report_factors(9)
    literal = departure_angles((zl, pl), gain_sign=1 if kl > 0 else -1, max_damping=1.0)
    at_48 = float(literal.angle_deg[int(abs(literal.freq_rad_s - 4.8).argmin())])
    printed = next(float(r["phi_deg"]) for r in
                   published.load("vt_fiber1989_appA_departure_angles").rows
                   if r["example"] == "slewing_beam" and r["mode"] == "1")
    return Expected(expected, unit="deg", decimals=1,
                    given=(1.3, 33.0, 3.3, 4.8, -2.3, 2.3, 9.0),
                    mistakes=[(printed, "the report's whole-degree number; compute the angle to "
                                        "a tenth of a degree.", 1e-3),
                              (at_48, "that is eq. 9 with the printed 3.3² (the 3.3 rad/s "
                                      "pair); read the second pair as 33².", 1e-3),
                              (float(wrap_deg(expected + 180.0)), "off by 180 deg: eq. 9's "
                               "gain -2.3 is negative, so start from 0 deg, not 180 deg.",
                               1e-3)])


@exercise("Exercise 9.5", expected=_slewing_departure_expected)
def check_slewing_departure(angle_deg) -> CheckResult:
    """Exercise 9.5: the departure angle [deg] of the 4.8 rad/s pole of App. A eq. 9 read with
    (s + 1.3)² + 33² for the printed 3.3², for positive gain k on eq. 9 (whose own gain is
    −2.3), negative feedback, to 1 decimal place.

    Parameters
    ----------
    angle_deg : float
        The student's answer [deg].

    Returns
    -------
    CheckResult
    """
    return judge("Exercise 9.5", angle_deg, _slewing_departure_expected(), hint=HINT_9_5)
