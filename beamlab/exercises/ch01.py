"""Self-checks for chapter 1, the testbed. Every expected value is computed here, from the
parameter set (``data/hughes1992.toml``) and Table 1.1 (``data/published``); each check says
the precision its question asks for (:class:`beamlab.exercises.Expected`) and is registered
with :func:`beamlab.exercises.exercise`."""
from __future__ import annotations

import math
from functools import lru_cache

from scipy.optimize import brentq

from .. import materials as mat
from ..beam import modes
from ..params import testbed
from ..plant import gain_chain
from . import CheckResult, Expected, Hints, exercise, judge, judge_parts

__all__ = ["check_corner_frequency", "check_strain_resolution", "check_mass_ratio",
           "check_carbon_fibre_mass_ratio", "check_fourth_frequency", "check_thickness_for_50hz",
           "HINTS", "hint", "LAG_FREQ_HZ"]

_ALUMINIUM = "aluminium_6061"
#: The frequency of Exercise 1.1's phase lag: mode 5, the highest the thesis models [Hz].
LAG_FREQ_HZ = 58.0

#: The hint of every exercise of the chapter (a wrong or pending verdict shows it).
HINTS = {
    "Exercise 1.1": "the lag 1/(τ_am s + 1) has its corner at ω = 1/τ_am rad/s; "
                    "p.electrical_time_constant_s is τ_am in seconds, and f = ω/2π. Its phase "
                    "at frequency f is −arctan(f/f_c): give the lag as a positive number of "
                    "degrees.",
    "Exercise 1.2": "one count is 1/(k_s k_ssc k_ad) of curvature w'' (eqs 3.59–3.63, "
                    "beamlab.gain_chain(p).curvature_to_ad); the film's strain is "
                    "ε = (d/2) w'' (eq. 3.48, d/2 = p.gauge_half_depth); 1 µε = 10⁻⁶.",
    "Exercise 1.3": "eq. 1.1: equal frequencies need w·√(E/ρ) equal, so "
                    "w_steel/w_al = c_al/c_steel; the mass goes as density × w.",
    "Exercise 1.4": "for fixed frequencies eq. 1.1 fixes w·√(E/ρ), so the mass per unit length "
                    "goes as density/√(E/ρ): the ratio is (ρ_cf/ρ_al)·(c_al/c_cf), with "
                    "c = √(E/ρ) (materials.wave_speed_m_s; aluminium is "
                    "materials.material('aluminium_6061')).",
    "Exercise 1.5": "beamlab.modes(p, 4).freq_hz holds the rigid mode at index 0, then "
                    "flexible modes 1–4. For the comparison: where in its band (clamped-free at "
                    "the bottom, pinned-free at the top) does the value sit, and where would "
                    "50 Hz sit?",
    "Exercise 1.6": "solve materials.hub_frequencies_hz('aluminium_6061', w, p.length)[3] = 50 "
                    "for w with scipy.optimize.brentq; eq. 1.1's two limits bracket the root.",
}


#: ``hint("Exercise N.M")``: the folded hint of one of chapter 1's exercises.
hint = Hints("chapter 1", HINTS)


def _thesis():
    return testbed("hughes1992")


# --- Exercise 1.1 ---------------------------------------------------------------------------
def _corner_expected() -> dict:
    p = _thesis()
    tau = p.electrical_time_constant_s
    corner = 1.0 / (2 * math.pi * tau)
    lag = math.degrees(math.atan(LAG_FREQ_HZ / corner))
    return {
        "freq_hz": Expected(corner, unit="Hz", sig_figs=3, given=(LAG_FREQ_HZ, 2.0), mistakes=[
            (1.0 / tau, f"1/τ_am = {1.0 / tau:.4g} is an angular frequency, in rad/s: the "
                        "thesis makes the same slip when it writes 'a 500 Hz bandwidth'. "
                        "Divide by 2π for Hz.")]),
        "lag_deg": Expected(lag, unit="deg", sig_figs=2, given=(LAG_FREQ_HZ, 2.0), mistakes=[
            (math.degrees(math.atan(LAG_FREQ_HZ * tau)),
             "that is the lag with 1/τ_am taken as the corner in Hz (the '500 Hz bandwidth'); "
             "the corner in Hz is 1/(2π τ_am)."),
            (90.0 - lag, "that is 90° minus the lag, arctan(f_c/f): the lag of the pole "
                         "1/(τ s + 1) at f is arctan(f/f_c).")]),
    }


@exercise("Exercise 1.1", expected=_corner_expected)
def check_corner_frequency(*, freq_hz=..., lag_deg=...) -> CheckResult:
    """Exercise 1.1: the corner frequency [Hz] of the amplifier–motor lag, 1/(2π τ_am), to 3
    significant figures, and its phase lag [deg] at 58 Hz to 2 significant figures (the nearest degree).

    Parameters
    ----------
    freq_hz : float
        The corner frequency [Hz]. ``...`` or None: not done yet.
    lag_deg : float
        The phase lag at 58 Hz, a positive number of degrees. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict on both parts, with what a wrong answer looks like.
    """
    return judge_parts("Exercise 1.1", {"freq_hz": freq_hz, "lag_deg": lag_deg},
                       _corner_expected(), hint=HINTS["Exercise 1.1"])


# --- Exercise 1.2 ---------------------------------------------------------------------------
def _strain_expected() -> Expected:
    p = _thesis()
    chain = gain_chain(p)
    expected = 1e6 * p.gauge_half_depth / abs(chain.curvature_to_ad)
    curvature = 1e6 / abs(chain.curvature_to_ad)
    return Expected(expected, unit="µε", sig_figs=3, mistakes=[
        (expected * chain.conditioner_gain, "that leaves out the signal conditioner's gain "
                                            f"k_ssc = {chain.conditioner_gain:.0f} (sec. 3.4.5)."),
        (curvature, "that is the curvature w'' of one count (×10⁶, in 1/m); multiply by the "
                    "gauge's distance from the neutral axis, d/2, to get strain."),
        (expected * (p.thickness / 2) / p.gauge_half_depth,
         "that is the strain at the beam's surface (half the thickness); the gauge film sits "
         f"farther out, at d/2 = {p.gauge_half_depth * 1e3:.4g} mm (eq. 3.30)."),
    ])


@exercise("Exercise 1.2", expected=_strain_expected)
def check_strain_resolution(microstrain) -> CheckResult:
    """Exercise 1.2: the strain in the gauge film [µε] that changes the A/D reading by one
    count, to 3 significant figures.

    Parameters
    ----------
    microstrain : float
        The answer [µε]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 1.2", microstrain, _strain_expected(), hint=HINTS["Exercise 1.2"])


# --- Exercise 1.3 ---------------------------------------------------------------------------
def _mass_ratio(a: str, b: str) -> float:
    """Mass of a beam of material ``a`` over one of ``b`` with the same frequencies (eq. 1.1)."""
    p = _thesis()
    return (mat.mass_for_frequency_kg(a, p.length, p.depth, 1, 1.0)
            / mat.mass_for_frequency_kg(b, p.length, p.depth, 1, 1.0))


def _mass_ratio_expected() -> Expected:
    expected = _mass_ratio("steel_302", _ALUMINIUM)
    steel, alu = mat.material("steel_302"), mat.material(_ALUMINIUM)
    return Expected(expected, unit="", sig_figs=3, mistakes=[
        (steel.density / alu.density, "that is the density ratio alone; to keep the "
                                      "frequencies the steel beam must also change thickness, "
                                      "by the ratio of √(E/ρ) (eq. 1.1)."),
        (1.0 / expected, "that is aluminium over steel: the question asks for steel over "
                         "aluminium."),
        (steel.density / alu.density * steel.wave_speed_m_s / alu.wave_speed_m_s,
         "the thickness ratio is upside down: a material with a lower √(E/ρ) needs a "
         "thicker beam for the same frequencies, so w_steel/w_al = c_al/c_steel."),
    ])


@exercise("Exercise 1.3", expected=_mass_ratio_expected)
def check_mass_ratio(ratio) -> CheckResult:
    """Exercise 1.3: mass of a steel-302 beam over the aluminium one with the same
    frequencies, to 3 significant figures.

    Parameters
    ----------
    ratio : float
        The answer, mass of steel over mass of aluminium [1]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 1.3", ratio, _mass_ratio_expected(), hint=HINTS["Exercise 1.3"])


# --- Exercise 1.4 ---------------------------------------------------------------------------
#: The question's material, which Table 1.1 does not list: a unidirectional carbon-fibre
#: laminate with its fibres along the beam (typical values, given in the question, not a
#: published result): E = 135 GPa, ρ = 1600 kg/m³.
CARBON_FIBRE = mat.Material("carbon_fibre_ud", "carbon-fibre laminate, fibres along the beam "
                            "(typical values)", 1600.0, 135e9,
                            mat.wave_speed_m_s(135e9, 1600.0))


def _carbon_ratio_expected() -> Expected:
    p = _thesis()
    cf, alu = CARBON_FIBRE, mat.material(_ALUMINIUM)
    ratio = (mat.mass_for_frequency_kg(cf, p.length, p.depth, 1, 1.0)
             / mat.mass_for_frequency_kg(alu, p.length, p.depth, 1, 1.0))
    thickness = alu.wave_speed_m_s / cf.wave_speed_m_s
    density = cf.density / alu.density
    return Expected(ratio, unit="", sig_figs=2, given=(135.0, 135e9, 1600.0), mistakes=[
        (density, "that is the density ratio alone; the stiffer fibre also lets the beam be "
                  "thinner for the same frequencies, by the ratio of √(E/ρ) (eq. 1.1)."),
        (thickness, "that is the thickness ratio w_cf/w_al alone; the mass also goes with "
                    "the density."),
        (density / thickness, "the thickness ratio is upside down: a material with a higher "
                              "√(E/ρ) needs a thinner beam, w_cf/w_al = c_al/c_cf."),
        (1.0 / ratio, "that is aluminium over carbon fibre: the question asks for carbon "
                      "fibre over aluminium."),
    ])


@exercise("Exercise 1.4", expected=_carbon_ratio_expected)
def check_carbon_fibre_mass_ratio(ratio) -> CheckResult:
    """Exercise 1.4: mass of a carbon-fibre beam (E = 135 GPa, ρ = 1600 kg/m³, not in Table
    1.1) over the aluminium one with the same frequencies (eq. 1.1), to 2 significant figures.

    Parameters
    ----------
    ratio : float
        The answer, mass of carbon fibre over mass of aluminium [1]. ``...`` or None: not
        done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 1.4", ratio, _carbon_ratio_expected(), hint=HINTS["Exercise 1.4"])


# --- Exercise 1.5 ---------------------------------------------------------------------------
def _fourth_expected() -> Expected:
    p = _thesis()
    m = modes(p, 4)
    band = mat.frequency_band_hz(_ALUMINIUM, p.thickness, p.length, n_modes=4)
    mistakes = [
        (float(band.clamped_hz[3]), "that is the clamped-free limit of eq. 1.1; the thesis hub "
                                    "is heavy, but not infinitely so."),
        (float(band.pinned_hz[3]), "that is the pinned-free limit of eq. 1.1 (no hub at all)."),
        (float(m.freq_hz[3]), "that is mode 3: index 0 of freq_hz is the rigid-body mode, so "
                              "mode 4 is freq_hz[4]."),
    ]
    if p.measured_freq_hz and len(p.measured_freq_hz) >= 4:
        mistakes.append((p.measured_freq_hz[3], "that is the measured frequency of Table 3.1; "
                                                "the question asks for the model's."))
    return Expected(float(m.freq_hz[4]), unit="Hz", sig_figs=4, given=(50.0,),
                    mistakes=mistakes)


@exercise("Exercise 1.5", expected=_fourth_expected)
def check_fourth_frequency(freq_hz) -> CheckResult:
    """Exercise 1.5: the fourth flexible frequency [Hz] of the testbed with its hub (eq. 3.7),
    to 4 significant figures.

    Parameters
    ----------
    freq_hz : float
        The answer [Hz]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 1.5", freq_hz, _fourth_expected(), hint=HINTS["Exercise 1.5"])


# --- Exercise 1.6 ---------------------------------------------------------------------------
@lru_cache(maxsize=4)
def _thickness_for_hub_frequency(target_hz: float) -> float:
    p = _thesis()
    lo, hi = (mat.thickness_for_frequency_m(_ALUMINIUM, p.length, 4, target_hz, lim)
              for lim in ("pinned", "clamped"))   # mode 4 lies between its limits
    return brentq(lambda w: mat.hub_frequencies_hz(_ALUMINIUM, w, p.length)[3] - target_hz,
                  0.99 * lo, 1.01 * hi, xtol=1e-15, rtol=1e-13)


def _thickness_expected() -> Expected:
    p = _thesis()
    return Expected(1e3 * _thickness_for_hub_frequency(50.0), unit="mm", sig_figs=4,
                    given=(50.0,), mistakes=[
        (1e3 * mat.thickness_for_frequency_m(_ALUMINIUM, p.length, 4, 50.0, "clamped"),
         "that is the clamped-free estimate of eq. 1.1 — a good first guess. With the real hub "
         "mode 4 sits a little above its clamped-free value, so a slightly thinner beam does."),
        (1e3 * mat.thickness_for_frequency_m(_ALUMINIUM, p.length, 4, 50.0, "pinned"),
         "that is the pinned-free estimate of eq. 1.1 (no hub); the thesis hub pulls mode 4 "
         "almost to its clamped-free value."),
    ])


@exercise("Exercise 1.6", expected=_thickness_expected)
def check_thickness_for_50hz(thickness_mm) -> CheckResult:
    """Exercise 1.6: the aluminium thickness [mm] that puts mode 4 at 50 Hz with the thesis
    hub, to 4 significant figures.

    Parameters
    ----------
    thickness_mm : float
        The answer [mm]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 1.6", thickness_mm, _thickness_expected(), hint=HINTS["Exercise 1.6"])
