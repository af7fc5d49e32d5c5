"""Ledger rows of the SPR second loop (thesis §4.5): Table 4.2's PD + SPR column.

The design is the coupled one of eq. 4.30 with Table 4.3's relative weights on the thesis's
four-mode design model (modes 0–3, §4.1), around the PD loop of Table 4.1 on the plant with
five flexible modes (:func:`beamlab.spr.thesis_spr_design`). Its one unprinted number, the
weight scale α_0, was inferred from mode 2's damping ratio (``data/hughes1992.toml`` [other]
spr_alpha0): that row is marked ``.inferred`` and cannot fail; every other row is a
prediction.
"""
from __future__ import annotations

from .. import published
from ..reproduce import THESIS, Row
from ..spr import mode_summary, spr_closed_loop, thesis_spr_design

__all__ = ["rows"]

_SRC = f"{THESIS} Table 4.2, PD + SPR column"

#: Why modes 4-5 cannot be matched (declared, not derived from the result).
_SPILLOVER = (
    "modes 4-5 are outside the thesis's four-mode design model, so C_spr is zero on their "
    "states and the ideal-state loop leaves them near their PD values (zeta 0.0032, 0.0017; "
    "35.39, 58.00 Hz); the thesis prints damping BELOW the PD values (0.0026, 0.0013) and mode "
    "4 0.2 Hz lower, which static SPR feedback of the ideal states does not give. The printed "
    "numbers most likely include the observer of sec. 4.6 (the loop acts on an estimate of the "
    "four design modes, which modes 4-5 contaminate: observation spillover); see Chapter 6")


def rows() -> list[Row]:
    """Table 4.2's PD + SPR column recomputed from the coupled design (eqs 4.30, 4.40–4.41)."""
    t = published.load("hughes1992_table4_2")
    design = thesis_spr_design("coupled")
    s = mode_summary(spr_closed_loop(design))
    out = [Row(
        "hughes1992.table4_2.zeta_spr.2.inferred", _SRC + ", mode 2, zeta",
        "PD + SPR damping ratio of mode 2 (coupled design, eq. 4.30)", "1",
        t.value("mode", 2, "zeta_spr"), s.damping_ratio[2], 0.05, "rel",
        note="INFERRED, not a reproduction: this number fixed the weight scale alpha_0 "
             "(data/hughes1992.toml [other] spr_alpha0, beamlab.spr.infer_alpha0), so it "
             "matches by construction and cannot fail",
        kind="fitted", fitted_to="hughes1992.spr_alpha0")]

    f_tol = ("rel 0.5 %: the printed frequencies have three digits (17.7 is +-0.3 %); the "
             "plant's open-loop frequencies are the measured ones of Table 3.1")
    z_tol = ("rel 5 %: the damping ratios are printed to two or three digits (0.029 is "
             "+-1.7 %) and depend on the identified open-loop damping and the inferred "
             "actuator gain")
    for i in range(1, 6):
        bad = i == 4
        out.append(Row(
            f"hughes1992.table4_2.f_spr_hz.{i}", _SRC + f", mode {i}, f",
            f"PD + SPR natural frequency of mode {i}", "Hz", t.value("mode", i, "f_spr_hz"),
            s.freq_hz[i], 0.005, "rel", expected="mismatch" if bad else "match",
            note=_SPILLOVER if bad else f_tol))
    for i in (1, 3, 4, 5):
        bad = i >= 4
        out.append(Row(
            f"hughes1992.table4_2.zeta_spr.{i}", _SRC + f", mode {i}, zeta",
            f"PD + SPR damping ratio of mode {i}", "1", t.value("mode", i, "zeta_spr"),
            s.damping_ratio[i], 0.05, "rel", expected="mismatch" if bad else "match",
            note=_SPILLOVER if bad else z_tol))
    out.append(Row(
        "hughes1992.table4_2.tau_spr_s.0", _SRC + ", mode 0, tau",
        "PD + SPR time constant of the slowest real pole (rigid-body mode)", "s",
        t.value("mode", 0, "tau_spr_s"), s.time_constant_s[0], 0.02,
        note="abs 0.02 s: printed to two digits (0.40 +- 0.005 s) from a garbled OCR block; "
             "the SPR loop moves it only from 0.38 s (PD)"))
    # Mode 2's time constant is left out: tau = 1/(zeta omega) and its zeta is the inferred one.
    for i in (1, 3, 4, 5):
        bad = i >= 4
        out.append(Row(
            f"hughes1992.table4_2.tau_spr_s.{i}", _SRC + f", mode {i}, tau",
            f"PD + SPR decay time constant 1/(zeta omega) of mode {i}", "s",
            t.value("mode", i, "tau_spr_s"), s.time_constant_s[i], 0.05, "rel",
            expected="mismatch" if bad else "match",
            note=_SPILLOVER if bad else "rel 5 %, as the damping ratio it follows from "
                                        "(the tau column is read from a garbled OCR block)"))
    return out
