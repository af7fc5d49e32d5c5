"""Self-checks for chapter 4, identifying the beam. Every expected value is computed here,
from the lab records of ``data/lab`` and the published Table 3.1."""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from .. import identification as ident
from .. import labdata, published
from . import CheckResult, Expected, Hints, exercise, judge

__all__ = ["check_crest_factor", "check_decay_time_constant", "check_mode2_damping",
           "check_mode5_offset", "schroeder_period", "hint", "HINTS"]

#: The hint of each exercise's check (shown with a verdict that is not "correct").
HINTS = {
    "Exercise 4.1": "identification.multisine(N, lines, phases='schroeder', rms=100.0) with "
                    "N = meta['period_samples'] and lines = meta['lines'] of "
                    "lab.multisine_random is one period; divide max|u| by the RMS (or call "
                    "identification.crest_factor).",
    "Exercise 4.2": "eq. 3.75: 1/τ = ζ ω with ω = 2π f in rad/s; take f_3 from the calculated "
                    "column of Table 3.1 (f_calc_table[2]).",
    "Exercise 4.3": "identification.decay_envelope(rec.t_s, rec.signal('gauge0'), t_off, "
                    "f_dwell, bandpass=True, coulomb=True).damping_ratio with rec = "
                    "lab.dwell[1] and its meta values.",
    "Exercise 4.4": "identification.lab_frf(lab.multisine_crest) gives the estimate, "
                    "identification.peak_frequencies(est, 6)[4] mode 5's interpolated peak; "
                    "subtract Table 3.1's f_5 (f_table[4]) and divide by the line spacing "
                    "fs / N.",
}
#: Hints to the questions each exercise asks in words (after its check).
WHY_HINTS = {
    "Exercise 4.1": "At the same peak command, the RMS can grow by the ratio of two crest "
                    "factors; the power at each line goes with the square of the RMS.",
    "Exercise 4.2": "Compare your τ_3 with the printed one and the rounding it allows, then "
                    "do the same with the measured frequency (§ 4.6's table): which ω makes "
                    "all six modes agree?",
    "Exercise 4.3": "Coulomb friction takes a fixed amplitude per cycle, a viscous damper a "
                    "fixed fraction: what does a pure exponential make of the difference, "
                    "late in the decay where the amplitude is small?",
    "Exercise 4.4": "The parabola through three dB values moves the peak between the lines; "
                    "how far is the peak line itself from 58.0 Hz, in lines?",
}


#: ``hint("Exercise N.M")``: the folded hint of one of chapter 4's exercises.
hint = Hints("chapter 4", {**HINTS, **WHY_HINTS})


@lru_cache(maxsize=1)
def _lab() -> labdata.LabData:
    return labdata.load_lab()


def _one_period(rec: labdata.LabRecord) -> np.ndarray:
    return rec.signal("command")[:int(rec.meta["period_samples"])]


def schroeder_period(rec: labdata.LabRecord | None = None) -> np.ndarray:
    """One period of the multisine with Schroeder's phases on a lab multisine's lines.

    Parameters
    ----------
    rec : LabRecord, optional
        The multisine record whose period length, lines and RMS it copies (default: the
        random-phase multisine, ``lab.multisine_random``).

    Returns
    -------
    ndarray
        The command over one period, in AD units, at the record's RMS (§3.8.4, Schroeder's
        phases φ_k = −π k'(k'−1)/K).
    """
    rec = _lab().multisine_random if rec is None else rec
    u = _one_period(rec)
    return ident.multisine(int(rec.meta["period_samples"]), rec.meta["lines"],
                           phases="schroeder", rms=float(np.sqrt(np.mean(u ** 2))))


def _crest_expected() -> Expected:
    expected = ident.crest_factor(schroeder_period())
    random_cf = ident.crest_factor(_one_period(_lab().multisine_random))
    crest_cf = ident.crest_factor(_one_period(_lab().multisine_crest))
    return Expected(expected, unit="", sig_figs=3, given=(100.0,), mistakes=(
        (random_cf, "the random-phase multisine's crest factor, printed in § 4.2: build the "
                    "signal with phases='schroeder'."),
        (crest_cf, "the crest-minimised record's crest factor, printed in § 4.2: build the "
                   "signal with phases='schroeder'."),
        (1 / expected, "that is RMS over peak: the crest factor is peak over RMS (≥ 1).")))


@exercise("Exercise 4.1", expected=_crest_expected)
def check_crest_factor(crest) -> CheckResult:
    """Exercise 4.1: the crest factor of one period of the multisine with Schroeder's phases
    on the lab multisine's lines (§3.8.4), to 3 significant figures. Recognised slips: the
    random-phase and the crest-minimised records' crest factors (printed in § 4.2), RMS over
    peak, and the slips of a dimensionless number (:mod:`beamlab.exercises.rules`).

    Parameters
    ----------
    crest : float
        The answer, the crest factor [1]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 4.1", crest, _crest_expected(), hint=HINTS["Exercise 4.1"])


def _tau3_expected() -> Expected:
    t = published.load("hughes1992_table3_1")
    zeta = t.value("mode", 3, "zeta")
    f_calc, f_meas = t.value("mode", 3, "f_calc_hz"), t.value("mode", 3, "f_meas_hz")
    expected = 1.0 / (zeta * 2 * math.pi * f_calc)
    measured = 1.0 / (zeta * 2 * math.pi * f_meas)
    printed = t.value("mode", 3, "tau_s")
    return Expected(expected, unit="s", sig_figs=3, mistakes=(
        (measured, "that uses the measured frequency f̂_3 (the dwell's); the exercise asks "
                   "for the calculated f_3 of Table 3.1 — then compare the two."),
        (printed, "the τ_3 Table 3.1 prints; compute it from ζ_3 and the calculated f_3 "
                  "instead, then compare."),
        (2 * math.pi * expected, "that uses f in Hz where ω in rad/s belongs (multiply f by "
                                 "2π)."),
        (2 * math.pi * measured, "that uses the measured f̂_3, and in Hz where ω in rad/s "
                                 "belongs.")))


@exercise("Exercise 4.2", expected=_tau3_expected)
def check_decay_time_constant(tau_s) -> CheckResult:
    """Exercise 4.2: τ_3 [s] from eq. 3.75 with Table 3.1's printed ζ_3 and its *calculated*
    frequency f_3, to 3 significant figures.

    §3.8.2 says ζ_i "may be calculated since ω_i is known" without saying which ω_i; with
    the measured f̂_3 the printed τ_3 does not follow, with the calculated f_3 it does
    (ledger row ``hughes1992.table3_1.tau_s.3``, a reading). Recognised slips: the
    measured-frequency value, the printed τ_3 itself, f in Hz where ω in rad/s belongs.

    Parameters
    ----------
    tau_s : float
        The answer, τ_3 [s]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 4.2", tau_s, _tau3_expected(), hint=HINTS["Exercise 4.2"])


def _zeta2_expected() -> Expected:
    rec = _lab().dwell[1]
    args = (rec.t_s, rec.signal("gauge0"), float(rec.meta["t_off_s"]),
            float(rec.meta["dwell_freq_hz"]))
    expected = ident.decay_envelope(*args, bandpass=True, coulomb=True).damping_ratio
    plain = ident.decay_envelope(*args, bandpass=True, coulomb=False).damping_ratio
    unfiltered = ident.decay_envelope(*args, bandpass=False, coulomb=True).damping_ratio
    truth = published.load("hughes1992_table3_1").value("mode", 2, "zeta")
    return Expected(expected, unit="", sig_figs=4, mistakes=(
        (plain, "the plain exponential fit: it reads the hub friction as damping. Use "
                "coulomb=True."),
        (unfiltered, "that is the viscous + Coulomb fit without the band pass. Use "
                     "bandpass=True as well."),
        (truth, "that is Table 3.1's ζ_2, the value the lab data were made with: identify "
                "it from the record.", 1e-9)))


@exercise("Exercise 4.3", expected=_zeta2_expected)
def check_mode2_damping(zeta) -> CheckResult:
    """Exercise 4.3: ζ_2 from the mode-2 dwell's gauge, band-passed, viscous + Coulomb fit,
    to 4 significant figures (the fit is within 0.2 % of the lab's truth, so three figures
    would accept Table 3.1's printed ζ_2 itself). Recognised slips: the plain exponential
    fit, the fit without the band pass, Table 3.1's ζ_2.

    Parameters
    ----------
    zeta : float
        The answer, ζ_2 [1]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 4.3", zeta, _zeta2_expected(), hint=HINTS["Exercise 4.3"])


def _offset_expected() -> Expected:
    rec = _lab().multisine_crest
    spacing_hz = rec.sample_rate_hz / int(rec.meta["period_samples"])
    f5 = published.load("hughes1992_table3_1").value("mode", 5, "f_meas_hz")
    est = ident.lab_frf(rec)
    expected = (float(ident.peak_frequencies(est, 6, interpolate=True)[4]) - f5) / spacing_hz
    raw = (float(ident.peak_frequencies(est, 6, interpolate=False)[4]) - f5) / spacing_hz
    other = (float(ident.peak_frequencies(ident.lab_frf(_lab().multisine_random), 6)[4])
             - f5) / spacing_hz
    return Expected(expected, unit="", sig_figs=2, given=(f5,), mistakes=(
        (expected * spacing_hz, "that is the offset in Hz; divide it by the line spacing "
                                "fs / N."),
        (raw, "that is the peak line itself; interpolate between the lines (the default of "
              "peak_frequencies)."),
        (other, "that is the random-phase multisine's peak; use lab.multisine_crest."),
        (100 * expected, "that is a percentage of a line; give the fraction.")))


@exercise("Exercise 4.4", expected=_offset_expected)
def check_mode5_offset(offset_lines) -> CheckResult:
    """Exercise 4.4: how far mode 5's frequency, picked from the crest-minimised multisine's
    estimate (interpolated), lies from Table 3.1's measured f_5, in units of the line spacing
    f_s/N (dimensionless, to 2 significant figures). The question's 58.0 Hz is refused.

    Recognised slips: the offset in Hz, the offset of the peak line itself (no
    interpolation), the random-phase record's offset, a percentage of a line.

    Parameters
    ----------
    offset_lines : float
        The answer, in line spacings f_s/N [1]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 4.4", offset_lines, _offset_expected(), hint=HINTS["Exercise 4.4"])
