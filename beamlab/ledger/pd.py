"""Ledger rows of the hub PD design (thesis §4.4): Table 4.2's PD column and the text's claims.

Table 4.1's gains on the full plant (rigid body + the five flexible modes of Table 3.1, with
their measured frequencies and damping ratios, in AD units and the hub-angle normalisation)
are compared with Table 4.2's PD column. The amplifier–motor gain k_a·k_m, unreadable in
Table A.3, was inferred once from Table 4.1 through eqs 4.16–4.17 at ζ_r = 1
(``data/hughes1992.toml``); no ledger row holds Table 4.1's numbers and Table 4.2 played no
part, so every Table 4.2 row here is a prediction.

The text after Table 4.2 makes claims of its own (a mode-1 damping ratio "close to 1/2", a
slowest real pole of 1.85 s, mode 2's damping up "by a factor of six" for the chosen gains and
"by a factor of three" at most along the locus). Before one is called ``not_reproducible`` the
readings the text allows are tried — Fig. 4.4's own model (the text's root locus has "the
first two flexible modes"), the calculated instead of the measured frequencies, a ratio of
decay rates instead of damping ratios, a time constant read as a rise or settling time — and
the note lists each with what it gives. Their rows are built from
``data/published/hughes1992_text.csv`` where that file holds them (keys ``pd_*``); a key it
lacks gives no row.
"""
from __future__ import annotations

import control as ct
import numpy as np
from scipy.optimize import brentq

from ..cache import persistent
from .. import published
from ..params import testbed
from ..pd import (minimum_omega_r, pd_closed_loop, pd_family, pd_step_response, pole_table,
                  rigid_body_plant)
from ..plant import plant
from ..spr import mode_summary, spr_closed_loop
from ..thesis import PLANT_FLEX, table4_1_gains, thesis_pd_system, thesis_spr_design
from . import Row


THESIS = published.source("hughes1992")
__all__ = ["rows", "N_FLEX"]

#: Flexible modes in the plant: the five of Table 4.2 (:data:`beamlab.thesis.PLANT_FLEX`).
N_FLEX = PLANT_FLEX

_PREDICTION = ("a prediction: k_a k_m was inferred from Table 4.1 at zeta_r = 1 "
               "(data/hughes1992.toml), Table 4.2 was not used")


def _closed_loop():
    params = testbed("hughes1992")
    sys = plant(params, N_FLEX, units="ad", normalisation="hub_angle")
    return sys, {mp.mode: mp for mp in pole_table(thesis_pd_system(params, n_flex=N_FLEX),
                                                  N_FLEX)}


def _table4_2(poles) -> list[Row]:
    t = published.load("hughes1992_table4_2")
    src = f"{THESIS} Table 4.2, PD column"
    out = []
    for i in range(1, N_FLEX + 1):
        mp = poles[str(i)]
        out.append(Row(
            f"hughes1992.table4_2.f_pd_hz.{i}", src + f", mode {i}, f",
            f"closed-loop frequency of mode {i}, Table 4.1 gains (eq. 4.29)", "Hz",
            t.value("mode", i, "f_pd_hz"), mp.freq_hz, 0.005, "rel", kind="prediction",
            note="±0.5 %: three printed figures; " + _PREDICTION if i == 1 else ""))
    rounding = max(published.half_unit(t.text("mode", i, "zeta_pd")) / t.value("mode", i, "zeta_pd")
                   for i in range(1, N_FLEX + 1))
    for i in range(1, N_FLEX + 1):
        mp = poles[str(i)]
        out.append(Row(
            f"hughes1992.table4_2.zeta_pd.{i}", src + f", mode {i}, zeta",
            f"closed-loop damping ratio of mode {i}, Table 4.1 gains", "1",
            t.value("mode", i, "zeta_pd"), mp.damping_ratio, 0.05, "rel", kind="prediction",
            note=(f"±5 %: the ratios are printed to two or three figures (up to "
                  f"±{rounding:.1%} by rounding alone) and depend on the identified open-loop "
                  "damping and the inferred actuator gain") if i == 1 else ""))
    out.append(Row(
        "hughes1992.table4_2.tau_pd_s.0", src + ", mode 0, tau",
        "time constant of the slowest real closed-loop pole, Table 4.1 gains", "s",
        t.value("mode", 0, "tau_pd_s"), poles["0"].time_constant_s, 0.02, kind="prediction",
        note="±0.02 s: the printed 0.38 s to about its last digit; the other real pole "
             f"({poles['0b'].time_constant_s:.3f} s) is not in the table"))
    for i in range(1, N_FLEX + 1):
        mp = poles[str(i)]
        out.append(Row(
            f"hughes1992.table4_2.tau_pd_s.{i}", src + f", mode {i}, tau (garbled OCR block)",
            f"decay time constant 1/(zeta omega) of mode {i}'s closed-loop pair", "s",
            t.value("mode", i, "tau_pd_s"), mp.time_constant_s, 0.05, "rel", kind="prediction",
            note=("±5 %, as zeta: tau = 1/(zeta omega) and the frequencies agree to 0.5 %; the "
                  "tau column, read from a garbled OCR block, is consistent with the printed "
                  "f and zeta") if i == 1 else ""))
    return out


def _poles(sys, p, d, n_flex) -> dict:
    return {mp.mode: mp for mp in pole_table(pd_closed_loop(sys, p, d), n_flex)}


def _family_poles(sys, rigid, w, n_flex) -> dict:
    fam = pd_family(rigid, [w])
    return _poles(sys, fam.p[0], fam.d[0], n_flex)


def _decay_rate(mp) -> float:
    return mp.damping_ratio * 2 * np.pi * mp.freq_hz


def _mode2_peak_gain(sys, n_flex, *, rate: bool = False) -> tuple[float, float, float]:
    """(ω_r at the peak [rad/s], mode 2's largest damping ratio along the family over its
    open-loop one, the same at Table 4.1's gains); ``rate``: decay rates ζω instead."""
    rigid = rigid_body_plant(sys)
    ol = _poles_open(sys, n_flex)["2"]
    base = _decay_rate(ol) if rate else ol.damping_ratio

    def measure(w):
        pm = _family_poles(sys, rigid, w, n_flex)
        if "2" not in pm:
            return np.nan
        return _decay_rate(pm["2"]) if rate else pm["2"].damping_ratio

    w_peak, peak = _peak(measure, minimum_omega_r(rigid), 2 * np.pi * 4.0)
    kp, kd = table4_1_gains()
    now = _poles(sys, kp, kd, n_flex)["2"]
    return w_peak, peak / base, (_decay_rate(now) if rate else now.damping_ratio) / base


def _poles_open(sys, n_flex) -> dict:
    return {mp.mode: mp for mp in pole_table(np.asarray(sys.A), n_flex)}


def _hub_step_times(sys) -> dict:
    """0–90 %, 10–90 % rise and 2 % settling time [s] of the hub's 45° step under Table 4.1's
    PD (control.step_info on :func:`beamlab.pd.pd_step_response`, 500 Hz, 6 s)."""
    kp, kd = table4_1_gains()
    t = np.arange(3001) / 500.0
    y = pd_step_response(sys, kp, kd, t, reference=1.0).hub_angle_ad
    return {"0-90 % rise": ct.step_info(y, t, final_output=1.0,
                                         RiseTimeLimits=(0.0, 0.9))["RiseTime"],
            "10-90 % rise": ct.step_info(y, t, final_output=1.0)["RiseTime"],
            "2 % settling": ct.step_info(y, t, final_output=1.0)["SettlingTime"]}


def _readings(params):
    """The alternative models the text's claims are tried on: Fig. 4.4's two-flexible-mode
    plant and the plant with the calculated frequencies of Table 3.1."""
    return {"the two-flexible-mode plant of Fig. 4.4":
            plant(params, 2, units="ad", normalisation="hub_angle"),
            "the calculated frequencies (5 modes)":
            plant(params, N_FLEX, units="ad", normalisation="hub_angle",
                  frequencies="calculated")}


def _text_claims(sys, poles) -> list[Row]:
    try:
        t = published.load("hughes1992_text")
    except published.DataFileError:
        return []
    params = testbed("hughes1992")
    rigid = rigid_body_plant(sys)
    kp, kd = table4_1_gains()
    src = f"{THESIS} sec. 4.4.3, text after Table 4.2"
    alt = _readings(params)
    alt_poles = {k: _poles(s, kp, kd, s.nstates // 2 - 1) for k, s in alt.items()}

    # mode 1's damping ratio "close to 1/2"
    z1_spr = mode_summary(spr_closed_loop(thesis_spr_design("coupled", params)).A
                          ).damping_ratio[1]
    design_w = float(np.sqrt(rigid.a * kp))

    def zeta1_minus_half(w):
        pm = _family_poles(sys, rigid, w, N_FLEX)
        return (pm["1"].damping_ratio if "1" in pm else 1.0) - 0.5

    w_half = brentq(zeta1_minus_half, design_w, 2 * np.pi * 4.0)
    z1_tried = "; ".join(f"on {k} {v['1'].damping_ratio:.2f}" for k, v in alt_poles.items())
    z1_note = (f"the text says 'close to 1/2' (+-0.05 for 'close to'); Table 4.1's gains give "
               f"{poles['1'].damping_ratio:.2f}, as Table 4.2 prints. Readings tried: {z1_tried}; "
               f"the PD+SPR loop {z1_spr:.2f}; along the family mode 1's damping ratio is 1/2 "
               f"only at omega_r = {w_half / (2 * np.pi):.2f} Hz, not at Table 4.1's "
               f"{design_w / (2 * np.pi):.2f} Hz. None gives 1/2: the table, not the text, "
               "follows from the model")

    # the slowest real pole's time constant "1.85 s"
    try:
        tau_printed = t.value("quantity", "pd_slowest_real_time_constant_s", "value")
    except KeyError:
        tau_printed = np.nan
    steps = _hub_step_times(sys)
    tau_tried = "; ".join(f"on {k} {v['0'].time_constant_s:.3f} s" for k, v in alt_poles.items())
    step_tried = ", ".join(f"{k} time {v:.2f} s" for k, v in steps.items())
    tau_note = (f"Table 4.1's gains put the slowest real pole at tau = "
                f"{poles['0'].time_constant_s:.3f} s, as Table 4.2 prints (0.38). Readings "
                f"tried: {tau_tried}; the other real pole {poles['0b'].time_constant_s:.3f} s; "
                f"mode 1's decay time constant 1/(zeta omega) {poles['1'].time_constant_s:.3f} s; "
                f"the time constant read as a time of the hub's 45 deg step: {step_tried}. "
                f"The nearest, the 2 % settling time, is "
                f"{abs(steps['2 % settling'] / tau_printed - 1):.1%} off, beyond the printed "
                f"figures, and not a pole's time constant: no reading gives {tau_printed:g} s")

    # mode 2's damping gains "six" (chosen gains) and "three" (peak along the locus)
    w_peak, peak, now = _mode2_peak_gain(sys, N_FLEX)
    _, peak_rate, now_rate = _mode2_peak_gain(sys, N_FLEX, rate=True)
    alt_peaks = {k: _mode2_peak_gain(s, s.nstates // 2 - 1) for k, s in alt.items()}
    peak_tried = "; ".join(f"on {k} {v[1]:.2f}" for k, v in alt_peaks.items())
    peak_note = (f"along the family (to 4 Hz) mode 2's damping ratio peaks at {peak:.2f} times "
                 f"the open-loop one (omega_r = {w_peak / (2 * np.pi):.3f} Hz), hardly more than "
                 f"the {now:.2f} of the chosen gains, which the text itself puts at about six. "
                 f"Readings tried: {peak_tried}; as a ratio of decay rates zeta omega "
                 f"{peak_rate:.2f} (chosen gains {now_rate:.2f}); the peak over the chosen "
                 f"gains' value {peak / now:.2f}. None gives three")
    claims = {
        "pd_mode1_damping_ratio": (
            poles["1"].damping_ratio, "mode 1's closed-loop damping ratio",
            lambda printed: 0.05, "not_reproducible", z1_note),
        "pd_mode1_freq_hz": (
            poles["1"].freq_hz, "mode 1's closed-loop natural frequency [Hz]",
            published.half_unit, "prediction", ""),
        "pd_slowest_real_time_constant_s": (
            poles["0"].time_constant_s, "slowest real pole's time constant [s]",
            published.half_unit, "not_reproducible", tau_note),
        "pd_mode2_damping_gain": (
            now, "mode 2's damping ratio with Table 4.1's gains over its open-loop one",
            lambda printed: 0.5, "prediction", ""),
        "pd_mode2_damping_peak_gain": (
            peak, "mode 2's largest damping ratio along the family (to 4 Hz) over its "
            "open-loop one", lambda printed: 0.5, "not_reproducible", peak_note),
    }
    out = []
    units = {"pd_mode1_freq_hz": "Hz", "pd_slowest_real_time_constant_s": "s"}
    for key, (computed, quantity, tol, kind, note) in claims.items():
        try:
            printed = t.text("quantity", key, "value")
        except KeyError:
            continue                        # not (yet) in the published file: no row
        out.append(Row(f"hughes1992.text.{key}", src, quantity, units.get(key, ""),
                       float(printed), float(computed), float(tol(printed)),
                       expected="mismatch" if kind == "not_reproducible" else "match",
                       kind=kind, note=note))
    return out


def _peak(f, lo: float, hi: float) -> tuple[float, float]:
    """Where f is largest on [lo, hi], and its value there (a grid, then a bounded
    refinement)."""
    from scipy.optimize import minimize_scalar

    grid = np.linspace(lo, hi, 200)
    values = np.array([f(w) for w in grid])
    k = int(np.nanargmax(values))
    best = minimize_scalar(lambda w: -f(w), bounds=(grid[max(k - 1, 0)],
                                                    grid[min(k + 1, len(grid) - 1)]),
                           method="bounded")
    if -best.fun >= values[k]:
        return float(best.x), float(-best.fun)
    return float(grid[k]), float(values[k])


@persistent
def rows() -> list[Row]:
    """Table 4.2's PD column, and the text's claims present in the published file.

    Returns
    -------
    list of Row
        The ``hughes1992.table4_2.*_pd*`` rows and the ``hughes1992.text.pd_*`` rows.
    """
    sys, poles = _closed_loop()
    return _table4_2(poles) + _text_claims(sys, poles)
