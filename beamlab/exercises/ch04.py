"""Self-checks for chapter 4, identifying the beam. Every expected value is computed here,
from the lab records of ``data/lab`` and the published Table 3.1."""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from .. import identification as ident
from .. import labdata, published
from . import CheckResult, check_number, near, not_done

__all__ = ["check_crest_factor", "check_decay_time_constant", "check_mode2_damping",
           "check_mode5_frequency"]


@lru_cache(maxsize=1)
def _lab() -> labdata.LabData:
    return labdata.load_lab()


def _one_period(rec: labdata.LabRecord) -> np.ndarray:
    return rec.signal("command")[:int(rec.meta["period_samples"])]


def check_crest_factor(crest) -> CheckResult:
    """Exercise 4.1: the crest factor of the crest-minimised multisine's command (one period)."""
    expected = ident.crest_factor(_one_period(_lab().multisine_crest))
    random_cf = ident.crest_factor(_one_period(_lab().multisine_random))
    return check_number("Exercise 4.1", crest, expected, rtol=1e-3,
                        hint="lab.multisine_crest.signal('command') is the command; take its "
                             "first period_samples samples and divide max|u| by the RMS "
                             "(or call identification.crest_factor).",
                        mistakes=[(random_cf, "the random-phase multisine's crest factor: use "
                                              "lab.multisine_crest."),
                                  (1 / expected, "that is RMS over peak: the crest factor is "
                                                 "peak over RMS (≥ 1).")])


def check_decay_time_constant(tau_s) -> CheckResult:
    """Exercise 4.2: τ_3 [s] from eq. 3.75 with Table 3.1's printed ζ_3 and its *calculated*
    frequency f_3, to 0.1 %.

    §3.8.2 says ζ_i "may be calculated since ω_i is known" without saying which ω_i; with
    the measured f̂_3 the printed τ_3 does not follow, with the calculated f_3 it does
    (ledger row ``hughes1992.table3_1.tau_s.3``, a reading). Recognised slips: the
    measured-frequency value, the printed τ_3 itself, f in Hz where ω in rad/s belongs.
    """
    t = published.load("hughes1992_table3_1")
    zeta = t.value("mode", 3, "zeta")
    f_calc, f_meas = t.value("mode", 3, "f_calc_hz"), t.value("mode", 3, "f_meas_hz")
    expected = 1.0 / (zeta * 2 * math.pi * f_calc)
    measured = 1.0 / (zeta * 2 * math.pi * f_meas)
    printed = t.value("mode", 3, "tau_s")
    return check_number("Exercise 4.2", tau_s, expected, unit="s", rtol=1e-3,
                        hint="eq. 3.75: 1/τ = ζ ω with ω = 2π f in rad/s; take f_3 from the "
                             "calculated column of Table 3.1 (f_calc_table[2]).",
                        mistakes=[(measured, "that uses the measured frequency f̂_3 (the "
                                             "dwell's); the exercise asks for the calculated "
                                             "f_3 of Table 3.1 — then compare the two."),
                                  (printed, "the τ_3 Table 3.1 prints; compute it from ζ_3 and "
                                            "the calculated f_3 instead, then compare."),
                                  (2 * math.pi * expected, "that uses f in Hz where ω in rad/s "
                                                           "belongs (multiply f by 2π)."),
                                  (2 * math.pi * measured, "that uses the measured f̂_3, and "
                                                           "in Hz where ω in rad/s belongs.")])


def check_mode2_damping(zeta) -> CheckResult:
    """Exercise 4.3: ζ_2 from the mode-2 dwell's gauge, band-passed, viscous + Coulomb fit,
    to 0.2 %. Recognised slips: the plain exponential fit, the fit without the band pass."""
    rec = _lab().dwell[1]
    args = (rec.t_s, rec.signal("gauge0"), float(rec.meta["t_off_s"]),
            float(rec.meta["dwell_freq_hz"]))
    expected = ident.decay_envelope(*args, bandpass=True, coulomb=True).damping_ratio
    plain = ident.decay_envelope(*args, bandpass=True, coulomb=False).damping_ratio
    unfiltered = ident.decay_envelope(*args, bandpass=False, coulomb=True).damping_ratio
    return check_number("Exercise 4.3", zeta, expected, rtol=2e-3,
                        hint="identification.decay_envelope(rec.t_s, rec.signal('gauge0'), "
                             "t_off, f_dwell, bandpass=True, coulomb=True).damping_ratio with "
                             "rec = lab.dwell[1] and its meta values.",
                        mistakes=[(plain, "the plain exponential fit: it reads the hub friction "
                                          "as damping. Use coulomb=True."),
                                  (unfiltered, "that is the viscous + Coulomb fit without the "
                                               "band pass. Use bandpass=True as well.")])


def check_mode5_frequency(freq_hz) -> CheckResult:
    """Exercise 4.4: mode 5's frequency [Hz] by peak picking on the crest multisine record."""
    est = ident.lab_frf(_lab().multisine_crest)
    peaks = ident.peak_frequencies(est, 6, interpolate=True)
    raw = ident.peak_frequencies(est, 6, interpolate=False)
    res = check_number("Exercise 4.4", freq_hz, float(peaks[4]), unit="Hz", rtol=1e-4,
                       hint="identification.lab_frf(lab.multisine_crest) gives the estimate; "
                            "identification.peak_frequencies(est, 6) the six peaks, "
                            "interpolated; mode 5 is the fifth.")
    if res.ok is False and not not_done(freq_hz) and near(freq_hz, float(raw[4]), 1e-6):
        return CheckResult(res.exercise, False, f"{float(freq_hz):.5g} Hz is the peak line "
                           "itself; interpolate between the lines (the default).", res.hint)
    return res
