"""Ledger rows of the hub PD design (thesis §4.4): Table 4.2's PD column and the text's claims.

Table 4.1's gains on the full plant (rigid body + the five flexible modes of Table 3.1, with
their measured frequencies and damping ratios, in AD units and the hub-angle normalisation)
are compared with Table 4.2's PD column. The amplifier–motor gain k_a·k_m, unreadable in
Table A.3, was inferred once from Table 4.1 through eqs 4.16–4.17 at ζ_r = 1
(``data/hughes1992.toml``); Table 4.2 played no part, so every row here is a prediction.

The text after Table 4.2 makes claims of its own (a mode-1 damping ratio "close to 1/2", a
slowest real pole of 1.85 s, mode 2's damping up "by a factor of six" for the chosen gains and
"by a factor of three" at most along the locus). Their rows are built from
``data/published/hughes1992_text.csv`` where that file holds them (keys ``pd_*``); a key it
lacks gives no row.
"""
from __future__ import annotations

import numpy as np

from .. import published
from ..params import testbed
from ..pd import (minimum_omega_r, pd_closed_loop, pd_family, pole_table, rigid_body_plant,
                  table4_1_gains)
from ..plant import plant
from ..reproduce import THESIS, Row

__all__ = ["rows", "N_FLEX"]

#: Flexible modes in the plant: the five of Table 4.2.
N_FLEX = 5

_PREDICTION = ("a prediction: k_a k_m was inferred from Table 4.1 at zeta_r = 1 "
               "(data/hughes1992.toml), Table 4.2 was not used")


def _closed_loop():
    sys = plant(testbed("hughes1992"), N_FLEX, units="ad", normalisation="hub_angle")
    p, d = table4_1_gains()
    return sys, {mp.mode: mp for mp in pole_table(pd_closed_loop(sys, p, d), N_FLEX)}


def _table4_2(poles) -> list[Row]:
    t = published.load("hughes1992_table4_2")
    src = f"{THESIS} Table 4.2, PD column"
    out = []
    for i in range(1, N_FLEX + 1):
        mp = poles[str(i)]
        out.append(Row(
            f"hughes1992.table4_2.f_pd_hz.{i}", src + f", mode {i}, f",
            f"closed-loop frequency of mode {i}, Table 4.1 gains (eq. 4.29)", "Hz",
            t.value("mode", i, "f_pd_hz"), mp.freq_hz, 0.005, "rel",
            note="±0.5 %: three printed figures; " + _PREDICTION if i == 1 else ""))
    rounding = max(published.half_unit(t.text("mode", i, "zeta_pd")) / t.value("mode", i, "zeta_pd")
                   for i in range(1, N_FLEX + 1))
    for i in range(1, N_FLEX + 1):
        mp = poles[str(i)]
        out.append(Row(
            f"hughes1992.table4_2.zeta_pd.{i}", src + f", mode {i}, zeta",
            f"closed-loop damping ratio of mode {i}, Table 4.1 gains", "1",
            t.value("mode", i, "zeta_pd"), mp.damping_ratio, 0.05, "rel",
            note=(f"±5 %: the ratios are printed to two or three figures (up to "
                  f"±{rounding:.1%} by rounding alone) and depend on the identified open-loop "
                  "damping and the inferred actuator gain") if i == 1 else ""))
    out.append(Row(
        "hughes1992.table4_2.tau_pd_s.0", src + ", mode 0, tau",
        "time constant of the slowest real closed-loop pole, Table 4.1 gains", "s",
        t.value("mode", 0, "tau_pd_s"), poles["0"].time_constant_s, 0.02,
        note="±0.02 s: the printed 0.38 s to about its last digit; the other real pole "
             f"({poles['0b'].time_constant_s:.3f} s) is not in the table"))
    for i in range(1, N_FLEX + 1):
        mp = poles[str(i)]
        out.append(Row(
            f"hughes1992.table4_2.tau_pd_s.{i}", src + f", mode {i}, tau (garbled OCR block)",
            f"decay time constant 1/(zeta omega) of mode {i}'s closed-loop pair", "s",
            t.value("mode", i, "tau_pd_s"), mp.time_constant_s, 0.05, "rel",
            note=("±5 %, as zeta: tau = 1/(zeta omega) and the frequencies agree to 0.5 %; the "
                  "tau column, read from a garbled OCR block, is consistent with the printed "
                  "f and zeta") if i == 1 else ""))
    return out


def _text_claims(sys, poles) -> list[Row]:
    try:
        t = published.load("hughes1992_text")
    except published.DataFileError:
        return []
    rigid = rigid_body_plant(sys)
    open_zeta2 = testbed("hughes1992").measured_damping_ratio[1]

    def zeta2(w):
        fam = pd_family(rigid, [w])
        pm = {mp.mode: mp for mp in pole_table(pd_closed_loop(sys, fam.p[0], fam.d[0]), N_FLEX)}
        return pm["2"].damping_ratio if "2" in pm else np.nan

    src = f"{THESIS} sec. 4.4.3, text after Table 4.2"
    w1 = minimum_omega_r(rigid)
    w_peak, zeta_peak = _peak(zeta2, w1, 2 * np.pi * 4.0)
    gain_now = poles["2"].damping_ratio / open_zeta2
    claims = {
        "pd_mode1_damping_ratio": (
            poles["1"].damping_ratio, "mode 1's closed-loop damping ratio",
            lambda printed: 0.05, "mismatch",
            f"the text says 'close to 1/2' (tolerance ±0.05 for 'close to'); Table 4.1's gains "
            f"give {poles['1'].damping_ratio:.2f}, as Table 4.2 prints: the table, not the "
            "text, follows from the model"),
        "pd_mode1_freq_hz": (
            poles["1"].freq_hz, "mode 1's closed-loop natural frequency [Hz]",
            published.half_unit, "match", ""),
        "pd_slowest_real_time_constant_s": (
            poles["0"].time_constant_s, "slowest real pole's time constant [s]",
            published.half_unit, "mismatch",
            f"disagrees with Table 4.2's PD tau_0, which the model reproduces "
            f"({poles['0'].time_constant_s:.3f} s); the printed value is close to "
            f"1/omega_r1 = 2 tau_0 = {1 / w1:.3f} s, the double pole at the start of the "
            "family (eq. 4.23), not at Table 4.1's gains"),
        "pd_mode2_damping_gain": (
            gain_now, "mode 2's damping ratio with Table 4.1's gains over its open-loop one",
            lambda printed: 0.5, "match", ""),
        "pd_mode2_damping_peak_gain": (
            zeta_peak / open_zeta2,
            "mode 2's largest damping ratio along the family (to 4 Hz) over its open-loop one",
            lambda printed: 0.5, "mismatch",
            f"along the family mode 2's damping peaks at {zeta_peak / open_zeta2:.1f} times "
            f"the open-loop ratio (omega_r = {w_peak / (2 * np.pi):.3f} Hz), hardly more than "
            f"the {gain_now:.1f} times of the chosen gains, which the text itself puts at "
            "about six: 'a factor of three' at the peak contradicts both"),
    }
    out = []
    units = {"pd_mode1_freq_hz": "Hz", "pd_slowest_real_time_constant_s": "s"}
    for key, (computed, quantity, tol, expected, note) in claims.items():
        try:
            printed = t.text("quantity", key, "value")
        except KeyError:
            continue                        # not (yet) in the published file: no row
        out.append(Row(f"hughes1992.text.{key}", src, quantity, units.get(key, ""),
                       float(printed), float(computed), float(tol(printed)),
                       expected=expected, note=note))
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


def rows() -> list[Row]:
    """Table 4.2's PD column, and the text's claims present in the published file."""
    sys, poles = _closed_loop()
    return _table4_2(poles) + _text_claims(sys, poles)
