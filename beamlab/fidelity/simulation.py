"""Ledger rows of the step-response simulations (thesis §§5.1, 5.3; Figs 5.2, 5.3, 5.11).

The simulations are those of chapter 8: the 45° hub step at 500 Hz (Tustin is not needed with
the ideal observer: the law is a static gain on the sampled states), the true plant with the
five flexible modes of Table 3.1 (or only the three of the design model), Table 4.1's PD gains
and Table 4.3's coupled SPR weights. The claims are read from
``data/published/hughes1992_text.csv`` (``step_rise_time_s``, ``residual_ratio_spr_over_pd``,
``gauge0_bode_attenuation_modes23``).
"""
from __future__ import annotations

import numpy as np

from .. import published
from ..params import testbed
from ..reproduce import THESIS, Row
from ..simulate import gauge0_frequency_response, mode_peaks, simulate_step

__all__ = ["rows", "DESIGN_MODES", "RESIDUAL_FROM_S", "RESIDUAL_HIGHPASS_HZ", "MODE_BANDS_HZ",
           "bode_attenuation"]

DESIGN_MODES = 3
#: Fig. 5.3's close-up starts at t = 4 s.
RESIDUAL_FROM_S = 4.0
#: Between the closed-loop first mode (1.1 Hz) and the second (6.8 Hz): removes the settling.
RESIDUAL_HIGHPASS_HZ = 3.0
#: Bands around the closed-loop modes 2 and 3 (6.8 and 17.8 Hz) for the peak gains.
MODE_BANDS_HZ = ((5.0, 9.0), (14.0, 22.0))


def bode_attenuation(params=None, n_true: int = 5) -> np.ndarray:
    """PD peak gain / PD+SPR peak gain of r → gauge #0 at closed-loop modes 2 and 3."""
    p = params or testbed("hughes1992")
    f = np.logspace(0, 2, 2001)
    peaks = []
    for c in ("pd", "pd+spr"):
        fr = gauge0_frequency_response(p, f, n_true=n_true, design_modes=DESIGN_MODES,
                                       controller=c)
        peaks.append(mode_peaks(f, np.abs(fr.complex).ravel(), MODE_BANDS_HZ))
    return peaks[0] / peaks[1]


def rows() -> list[Row]:
    p = testbed("hughes1992")
    t = published.load("hughes1992_text")
    src = f"{THESIS} sec. 5.1"
    runs = {(c, n): simulate_step(p, n_true=n, design_modes=DESIGN_MODES, controller=c)
            for c in ("pd", "pd+spr") for n in (3, 5)}
    out = []
    rise = t.value("quantity", "step_rise_time_s", "value")
    for c in ("pd", "pd+spr"):
        for sig, what in (("hub", "hub angle"), ("tip", "tip displacement")):
            out.append(Row(
                f"hughes1992.sec5_1.rise_time_s.{sig}.{c.replace('+', '_')}",
                src + ", on Fig. 5.2", f"90 % rise time of the {what}, 45 deg step, "
                f"{c.upper()}, 5 true modes, 500 Hz", "s", rise,
                runs[(c, 5)].rise_time_s(signal=sig), 0.25, "rel", expected="mismatch",
                note=("+-25 %: 'approximately 1.8 seconds' read off a plot. Our rise follows "
                      "from the closed-loop poles that reproduce Table 4.2's PD column "
                      "(slowest real pole tau_0 = 0.378 s); 1.8 s would need a pole near "
                      "1/omega_r1 = 1.84 s at the start of the PD family (eq. 4.23), the same "
                      "discrepancy as the text's '1.85 s' (row "
                      "hughes1992.text.pd_slowest_real_time_constant_s), or a shaped reference "
                      "trajectory the thesis does not print. Both controllers rise alike, as "
                      "the text says")))
    bound = t.value("quantity", "residual_ratio_spr_over_pd", "value")
    for n, expected in ((3, "match"), (5, "mismatch")):
        for sig, unit in (("gauge0", "AD"), ("tip", "mm")):
            a = {c: runs[(c, n)].residual_amplitude(RESIDUAL_FROM_S, sig, RESIDUAL_HIGHPASS_HZ)
                 for c in ("pd", "pd+spr")}
            out.append(Row(
                f"hughes1992.sec5_1.residual_ratio.{sig}.n{n}", src + ", on Fig. 5.3",
                f"residual oscillation from t = 4 s, PD+SPR / PD, {sig}, {n} true modes "
                "(high-passed at 3 Hz)", "1", bound, a["pd+spr"] / a["pd"], 0.1, "below",
                expected=expected,
                note=(f"PD {a['pd']:.3g} {unit}, PD+SPR {a['pd+spr']:.3g} {unit}; 'less' "
                      "taken as at least 10 % less. " +
                      ("With only the design model's modes, the doubled damping of modes 2-3 "
                       "shows plainly." if n == 3 else
                       "With modes 4-5 in the plant the residual from 4 s is mode 4's "
                       "(35.4 Hz, measured zeta 0.0025: time constant 1.8 s), which neither "
                       "loop damps, so the two controllers ring alike; the thesis's claim holds "
                       "for the compensated modes only"))))
    att = bode_attenuation(p)
    pub = t.value("quantity", "gauge0_bode_attenuation_modes23", "value")
    for k, mode in enumerate((2, 3)):
        out.append(Row(
            f"hughes1992.sec5_3.gauge0_attenuation.{mode}", f"{THESIS} sec. 5.3, on Fig. 5.11",
            f"peak gain of r -> gauge #0 at closed-loop mode {mode}, PD / PD+SPR, 5 true modes",
            "1", pub, float(att[k]), 0.25, "rel",
            note="+-25 %: 'a factor of approximately two'; the thesis's figure is experimental, "
                 "ours the simulated closed loop with the ideal observer ('as predicted by the "
                 "simulations')"))
    return out
