"""Self-checks for chapter 1, the testbed. Every expected value is computed here, from the
parameter set (``data/hughes1992.toml``) and Table 1.1 (``data/published``)."""
from __future__ import annotations

import math

from scipy.optimize import brentq

from .. import materials as mat
from ..beam import modes
from ..params import testbed
from ..plant import gain_chain
from . import CheckResult, check_choice, check_number, near

__all__ = ["check_corner_frequency", "check_strain_resolution", "check_mass_ratio",
           "check_lightest_material", "check_fourth_frequency", "check_thickness_for_50hz"]

_ALUMINIUM = "aluminium_6061"


def _thesis():
    return testbed("hughes1992")


def _near(answer, value: float, rtol: float = 1e-3) -> bool:
    return near(answer, value, rtol=rtol)


def _slip(res: CheckResult, answer, slips) -> CheckResult:
    """Replace a failed check's message by the first specific slip that matches."""
    if res.ok is not False:
        return res
    for value, message in slips:
        if _near(answer, value):
            return CheckResult(res.exercise, False, message, res.hint)
    return res


def check_corner_frequency(freq_hz) -> CheckResult:
    """Exercise 1.1: the corner frequency [Hz] of the amplifier–motor lag, 1/(2π τ_am).

    Parameters
    ----------
    freq_hz : float
        The answer [Hz]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    tau = _thesis().electrical_time_constant_s
    expected = 1.0 / (2 * math.pi * tau)
    res = check_number("Exercise 1.1", freq_hz, expected, unit="Hz",
                       hint="the lag 1/(τ_am s + 1) has its corner at ω = 1/τ_am rad/s; "
                            "p.electrical_time_constant_s is τ_am in seconds, and f = ω/2π.")
    return _slip(res, freq_hz, [
        (1.0 / tau, f"1/τ_am = {1.0 / tau:.4g} is an angular frequency, in rad/s: the "
                    "thesis makes the same slip when it writes 'a 500 Hz bandwidth'. Divide "
                    "by 2π for Hz."),
    ])


def _strain_per_count() -> float:
    p = _thesis()
    return p.gauge_half_depth / abs(gain_chain(p).curvature_to_ad)


def check_strain_resolution(microstrain) -> CheckResult:
    """Exercise 1.2: the strain in the gauge film [µε] that changes the A/D reading by one count.

    Parameters
    ----------
    microstrain : float
        The answer [µε]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    p = _thesis()
    chain = gain_chain(p)
    expected = 1e6 * _strain_per_count()
    curvature = 1e6 / abs(chain.curvature_to_ad)
    res = check_number("Exercise 1.2", microstrain, expected, unit="µε",
                       hint="one count is 1/(k_s k_ssc k_ad) of curvature w'' (eqs 3.59–3.63, "
                            "beamlab.gain_chain(p).curvature_to_ad); the film's strain is "
                            "ε = (d/2) w'' (eq. 3.48, d/2 = p.gauge_half_depth); "
                            "1 µε = 10⁻⁶.")
    return _slip(res, microstrain, [
        (expected * 1e-6, "that is the strain as a plain number; the question asks for "
                          "microstrain (multiply by 10⁶)."),
        (expected * chain.conditioner_gain, "that leaves out the signal conditioner's gain "
                                            f"k_ssc = {chain.conditioner_gain:.0f} (sec. 3.4.5)."),
        (curvature, "that is the curvature w'' of one count (×10⁶, in 1/m); multiply by the "
                    "gauge's distance from the neutral axis, d/2, to get strain."),
        (expected * (p.thickness / 2) / p.gauge_half_depth,
         "that is the strain at the beam's surface (half the thickness); the gauge film sits "
         f"farther out, at d/2 = {p.gauge_half_depth * 1e3:.4g} mm (eq. 3.30)."),
    ])


def _mass_ratio(a: str, b: str) -> float:
    """Mass of a beam of material ``a`` over one of ``b`` with the same frequencies (eq. 1.1)."""
    p = _thesis()
    return (mat.mass_for_frequency_kg(a, p.length, p.depth, 1, 1.0)
            / mat.mass_for_frequency_kg(b, p.length, p.depth, 1, 1.0))


def check_mass_ratio(ratio) -> CheckResult:
    """Exercise 1.3: mass of a steel-302 beam over the aluminium one with the same frequencies.

    Parameters
    ----------
    ratio : float
        The answer, mass of steel over mass of aluminium [1]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    expected = _mass_ratio("steel_302", _ALUMINIUM)
    steel, alu = mat.material("steel_302"), mat.material(_ALUMINIUM)
    res = check_number("Exercise 1.3", ratio, expected, unit="",
                       hint="eq. 1.1: equal frequencies need w·√(E/ρ) equal, so "
                            "w_steel/w_al = c_al/c_steel; the mass goes as density × w.")
    return _slip(res, ratio, [
        (steel.density / alu.density, "that is the density ratio alone; to keep the "
                                      "frequencies the steel beam must also change thickness, "
                                      "by the ratio of √(E/ρ) (eq. 1.1)."),
        (1.0 / expected, "that is aluminium over steel: the question asks for steel over "
                         "aluminium."),
        (steel.density / alu.density * steel.wave_speed_m_s / alu.wave_speed_m_s,
         "the thickness ratio is upside down: a material with a lower √(E/ρ) needs a "
         "thicker beam for the same frequencies, so w_steel/w_al = c_al/c_steel."),
    ])


def check_lightest_material(key) -> CheckResult:
    """Exercise 1.4: which Table 1.1 material gives the lightest beam for given frequencies.

    Parameters
    ----------
    key : str
        The answer, a key of Table 1.1 (e.g. "steel_302"). ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    keys = mat.material_keys()
    p = _thesis()
    mass = {k: mat.mass_for_frequency_kg(k, p.length, p.depth, 1, 1.0) for k in keys}
    expected = min(mass, key=mass.get)
    least_dense = min(keys, key=lambda k: mat.material(k).density)
    res = check_choice("Exercise 1.4", key, expected, options=keys,
                       hint="for fixed frequencies eq. 1.1 fixes w·√(E/ρ), so the mass per "
                            "unit length goes as density/√(E/ρ); compare it across Table 1.1 "
                            "(answer with one of the keys, e.g. 'steel_302').")
    if res.ok is False and key == least_dense and key != expected:
        ratio = mass[key] / mass[expected]
        return CheckResult(res.exercise, False,
                           f"{key!r} is the least dense, but its low √(E/ρ) forces a beam "
                           f"{mat.material(expected).wave_speed_m_s / mat.material(key).wave_speed_m_s:.1f}"
                           f" times thicker, which ends up {ratio:.2f} times heavier.", res.hint)
    return res


def check_fourth_frequency(freq_hz) -> CheckResult:
    """Exercise 1.5: the fourth flexible frequency [Hz] of the testbed with its hub (eq. 3.7).

    Parameters
    ----------
    freq_hz : float
        The answer [Hz]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    p = _thesis()
    m = modes(p, 4)
    expected = float(m.freq_hz[4])
    band = mat.frequency_band_hz(_ALUMINIUM, p.thickness, p.length, n_modes=4)
    res = check_number("Exercise 1.5", freq_hz, expected, unit="Hz", rtol=2e-4,
                       hint="beamlab.modes(p, 4).freq_hz holds the rigid mode at index 0, "
                            "then flexible modes 1–4.")
    slips = [
        (float(band.clamped_hz[3]), "that is the clamped-free limit of eq. 1.1; the thesis hub "
                                    "is heavy, but not infinitely so."),
        (float(band.pinned_hz[3]), "that is the pinned-free limit of eq. 1.1 (no hub at all)."),
        (float(m.freq_hz[3]), "that is mode 3: index 0 of freq_hz is the rigid-body mode, so "
                              "mode 4 is freq_hz[4]."),
    ]
    if p.measured_freq_hz and len(p.measured_freq_hz) >= 4:
        slips.append((p.measured_freq_hz[3], "that is the measured frequency of Table 3.1; "
                                             "the question asks for the model's."))
    return _slip(res, freq_hz, slips)


def _thickness_for_hub_frequency(target_hz: float) -> float:
    p = _thesis()
    lo, hi = (mat.thickness_for_frequency_m(_ALUMINIUM, p.length, 4, target_hz, lim)
              for lim in ("pinned", "clamped"))   # mode 4 lies between its limits
    return brentq(lambda w: mat.hub_frequencies_hz(_ALUMINIUM, w, p.length)[3] - target_hz,
                  0.99 * lo, 1.01 * hi, xtol=1e-15, rtol=1e-13)


def check_thickness_for_50hz(thickness_mm) -> CheckResult:
    """Exercise 1.6: the aluminium thickness [mm] that puts mode 4 at 50 Hz with the thesis hub.

    Parameters
    ----------
    thickness_mm : float
        The answer [mm]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    p = _thesis()
    expected = 1e3 * _thickness_for_hub_frequency(50.0)
    res = check_number("Exercise 1.6", thickness_mm, expected, unit="mm", rtol=5e-4,
                       hint="solve materials.hub_frequencies_hz('aluminium_6061', w, p.length)[3]"
                            " = 50 for w with scipy.optimize.brentq; eq. 1.1's two limits "
                            "bracket the root.")
    return _slip(res, thickness_mm, [
        (1e3 * mat.thickness_for_frequency_m(_ALUMINIUM, p.length, 4, 50.0, "clamped"),
         "that is the clamped-free estimate of eq. 1.1 — a good first guess. With the real hub "
         "mode 4 sits a little above its clamped-free value, so a slightly thinner beam does."),
        (1e3 * mat.thickness_for_frequency_m(_ALUMINIUM, p.length, 4, 50.0, "pinned"),
         "that is the pinned-free estimate of eq. 1.1 (no hub); the thesis hub pulls mode 4 "
         "almost to its clamped-free value."),
    ])
