"""Ledger rows of the step-response simulations (thesis §§5.1, 5.3; Figs 5.2, 5.3, 5.11).

The simulations are those of chapter 8: the 45° hub step at 500 Hz with the ideal observer
(the law is a static gain on the sampled states, so Tustin is not needed), Table 4.1's PD on
the true plant's hub angle and rate and Table 4.3's coupled SPR row on the design modes' states
(:func:`beamlab.simulate.ideal_law_row`: the loop whose poles chapters 5–6 reproduce), the
true plant with the three flexible modes of the design model or more.

How many modes the thesis's simulated beam had is not printed. Fig. 5.3's residual (about
0.2 AD of gauge #0 from t = 3.8 s) and its claim that PD + SPR damps the residual more fit a
three-mode beam (:data:`THESIS_SIM_TRUE_MODES`); the rows that depend on the choice are
``undetermined`` over :data:`N_TRUE_SCANNED`.

The claims are read from ``data/published/hughes1992_text.csv`` (``step_rise_time_s``,
``residual_ratio_spr_over_pd``, ``fig5_3_gauge0_residual_ad``,
``gauge0_bode_attenuation_modes23``).
"""
from __future__ import annotations

import math

import numpy as np

from ..cache import persistent
from .. import published
from ..params import testbed
from . import Row
from ..responses import residual_amplitude, step_metrics
from ..simulate import (AD_FULL_SCALE, DECAY_FROM_S, closed_loop_system,
                        component_near, damped_components, gauge0_frequency_response,
                        mode_peaks, simulate_step)
from ..thesis import CONTROLLERS, step_gains
from ..thesis import DESIGN_FLEX as DESIGN_MODES


THESIS = published.source("hughes1992")
__all__ = ["rows", "DESIGN_MODES", "THESIS_SIM_TRUE_MODES", "N_TRUE_SCANNED",
           "FIG5_3_WINDOW_S", "MODE_BANDS_HZ", "bode_attenuation", "mode_decay",
           "slowest_mode_decay", "simulated_runs"]

#: The number of true flexible modes the thesis's simulations most likely had (the figures
#: support it: row ``hughes1992.sec5_1.fig5_3_gauge0_residual_ad``); the thesis does not say.
THESIS_SIM_TRUE_MODES = 3
#: The true-mode counts scanned where a verdict depends on that unprinted choice (Table 3.1
#: lists five modes; Table 4.2 five).
N_TRUE_SCANNED = (3, 4, 5)
#: Fig. 5.3's close-up: from t = 3.8 s (its time axis, OCR "3.8 … 4.8 5") to 5 s.
FIG5_3_WINDOW_S = (3.8, 5.0)
#: Bands around the closed-loop modes 2 and 3 (6.8 and 17.8 Hz) for the peak gains.
MODE_BANDS_HZ = ((5.0, 9.0), (14.0, 22.0))

_CONTROLLERS = CONTROLLERS


def bode_attenuation(params=None, *, n_true: int = 5) -> np.ndarray:
    """PD peak gain / PD+SPR peak gain of r → gauge #0 at closed-loop modes 2 and 3.

    Parameters
    ----------
    params : Testbed, optional
        Default the thesis's testbed.
    n_true : int, keyword-only
        Flexible modes of the true plant.

    Returns
    -------
    numpy.ndarray
        The two ratios (modes 2 and 3, :data:`MODE_BANDS_HZ`).
    """
    p = params or testbed("hughes1992")
    f = np.logspace(0, 2, 2001)
    peaks = []
    for c in _CONTROLLERS:
        fr = gauge0_frequency_response(p, f, n_true=n_true, design_modes=DESIGN_MODES,
                                       gains=step_gains(p, c))
        peaks.append(mode_peaks(f, np.abs(fr.complex).ravel(), MODE_BANDS_HZ))
    return peaks[0] / peaks[1]


def _closed_loop_freq_hz(params, n_true: int, controller: str) -> dict:
    """Natural frequency [Hz] of each flexible mode's closed-loop pair (Table 4.2's labels)."""
    from ..pd import pole_table
    cl = closed_loop_system(params, n_true=n_true, design_modes=DESIGN_MODES,
                            gains=step_gains(params, controller))
    return {int(mp.mode): mp.freq_hz for mp in pole_table(np.asarray(cl.A, float), n_true)
            if mp.mode.isdigit() and mp.mode != "0"}


def mode_decay(params, response, *, mode: int, controller: str):
    """The :class:`beamlab.simulate.DampedComponent` of flexible ``mode`` in gauge #0 of a
    simulated step (matrix pencil from :data:`beamlab.simulate.DECAY_FROM_S`), matched to the
    closed-loop pole of that mode by frequency.

    Parameters
    ----------
    params : Testbed
    response : TimeResponse
        A simulated step (:func:`simulated_runs`).
    mode : int, keyword-only
        The flexible mode.
    controller : {"pd", "pd+spr"}, keyword-only
        The controller the step ran with.

    Returns
    -------
    DampedComponent

    Raises
    ------
    ValueError
        If the mode is not among gauge #0's components.
    """
    f = _closed_loop_freq_hz(params, response.n_true, controller)[mode]
    comp = component_near(damped_components(response, "gauge0_ad"), f)
    if comp is None:
        raise ValueError(f"mode {mode} ({f:.3g} Hz) is not among gauge #0's components")
    return comp


def slowest_mode_decay(params, runs: dict, *, n_true: int) -> tuple[int, float, float]:
    """(mode, τ PD [s], τ PD+SPR [s]) of the flexible mode that rings longest in gauge #0 of
    the PD step (the largest envelope time constant among modes 2…n_true).

    Parameters
    ----------
    params : Testbed
    runs : dict
        ``{(controller, n_true): TimeResponse}`` (:func:`simulated_runs`).
    n_true : int, keyword-only
        Flexible modes of the true plant.

    Returns
    -------
    tuple
        (mode, τ PD [s], τ PD+SPR [s]).
    """
    taus = {c: {m: mode_decay(params, runs[(c, n_true)], mode=m, controller=c).time_constant_s
                for m in range(2, n_true + 1)} for c in _CONTROLLERS}
    mode = max(taus["pd"], key=taus["pd"].get)
    return mode, taus["pd"][mode], taus["pd+spr"][mode]


def _rise_rows(p, t, runs) -> list[Row]:
    src = f"{THESIS} sec. 5.1, on Fig. 5.2"
    rise = t.value("quantity", "step_rise_time_s", "value")
    n = THESIS_SIM_TRUE_MODES
    arc_mm = 1e3 * p.length * math.radians(45.0)
    out = []
    for c in _CONTROLLERS:
        r, r5 = runs[(c, n)], runs[(c, 5)]
        peak_cmd = float(np.max(np.abs(r.command_ad)))
        for sig, what in (("hub", "hub angle"), ("tip", "tip displacement")):
            name, target = ("tip_mm", arc_mm) if sig == "tip" else ("hub_angle_deg", r.step_deg)
            m = step_metrics(r, name, target=target)
            m5 = step_metrics(r5, name, target=target)
            reach = (f"the {'45 deg' if sig == 'hub' else 'rigid arc'} is not reached within "
                     f"6 s (no overshoot: it creeps in)" if math.isnan(m.time_to_target_s) else
                     f"the target is reached at {m.time_to_target_s:.2f} s")
            out.append(Row(
                f"hughes1992.sec5_1.rise_time_s.{sig}.{c.replace('+', '_')}", src,
                f"the text's '90 % rise time' of the {what}, 45 deg step, {c.upper()}, "
                "read as the 2 % settling time (control.step_info)", "s", rise,
                m.settling_2pct_s, 0.1, kind="reading",
                note=(f"+-0.1 s: 'approximately 1.8 seconds' read off a plot. Read as the 2 % "
                      f"settling time the printed design gives {m.settling_2pct_s:.2f} s "
                      f"({n} true modes; {m5.settling_2pct_s:.2f} s with 5). The literal "
                      f"reading, the 0-90 % rise time, gives {m.rise_0_90_s:.2f} s; also tried: "
                      f"the 10-90 % rise time {m.rise_10_90_s:.2f} s, the 5 % settling time "
                      f"{m.settling_5pct_s:.2f} s, {reach}; overshoot "
                      f"{m.overshoot_pct:.1f} %. D/A saturation cannot slow the rise: the peak "
                      f"command is {peak_cmd:.0f} AD (at t = 0), within the D/A's "
                      f"+-{AD_FULL_SCALE - 1} AD. Both controllers settle alike, as the text "
                      "says")))
    return out


def _decay_rows(p, t, runs) -> list[Row]:
    src = f"{THESIS} sec. 5.1, on Figs 5.2-5.3"
    bound = t.value("quantity", "residual_ratio_spr_over_pd", "value")
    n = THESIS_SIM_TRUE_MODES
    out = []
    for mode in (2, 3):
        tau = {c: mode_decay(p, runs[(c, n)], mode=mode, controller=c).time_constant_s for c in _CONTROLLERS}
        tau5 = {c: mode_decay(p, runs[(c, 5)], mode=mode, controller=c).time_constant_s for c in _CONTROLLERS}
        ratio = tau["pd+spr"] / tau["pd"]
        common = (f"envelope time constants PD {tau['pd']:.3f} s, PD+SPR {tau['pd+spr']:.3f} s "
                  f"(ratio {tau5['pd+spr'] / tau5['pd']:.3f} with 5 true modes), by the matrix "
                  f"pencil on gauge #0 from t = {DECAY_FROM_S:g} s (the same from any later "
                  "start); 'less residual oscillation ... greater damping' taken as a ratio at "
                  "least 10 % below 1")
        if mode == 2:
            out.append(Row(
                f"hughes1992.sec5_1.residual_decay.{mode}", src,
                f"envelope time constant of mode {mode} in gauge #0, PD+SPR / PD, "
                f"{n} true modes", "1", bound, ratio, 0.1, "below", kind="fitted",
                fitted_to="hughes1992.spr_alpha0",
                note=common + "; fitted, not a prediction: alpha_0 was inferred from mode 2's "
                "PD+SPR damping ratio 0.133 = 2 x 0.066 (Table 4.2), which fixes this ratio "
                "near 1/2"))
        else:
            out.append(Row(
                f"hughes1992.sec5_1.residual_decay.{mode}", src,
                f"envelope time constant of mode {mode} in gauge #0, PD+SPR / PD, "
                f"{n} true modes", "1", bound, ratio, 0.1, "below", kind="prediction",
                note=common))
    scan = {k: slowest_mode_decay(p, runs, n_true=k) for k in N_TRUE_SCANNED}
    ratios = {k: v[2] / v[1] for k, v in scan.items()}
    lo, hi = min(ratios.values()), max(ratios.values())
    listing = "; ".join(f"{k} true modes: mode {scan[k][0]}, PD {scan[k][1]:.3f} s, PD+SPR "
                        f"{scan[k][2]:.3f} s, ratio {ratios[k]:.3f}" for k in N_TRUE_SCANNED)
    out.append(Row(
        "hughes1992.sec5_1.residual_decay.slowest", src,
        "envelope time constant of the mode that rings longest in gauge #0 (Fig. 5.3's "
        "residual), PD+SPR / PD", "1", bound, ratios[n], 0.1, "below", kind="undetermined",
        range_computed=(lo, hi),
        note=(f"depends on how many flexible modes the simulated beam had, which the thesis "
              f"does not print; computed for {n} (the number Fig. 5.3's residual supports, row "
              f"hughes1992.sec5_1.fig5_3_gauge0_residual_ad), range over "
              f"{', '.join(map(str, N_TRUE_SCANNED))}: {listing}. With modes 4-5 in the beam "
              "what rings longest is a mode neither design damps more (the PD acts on it "
              "through the hub, the SPR row not at all), so the two controllers ring alike: "
              "the claim is about a beam of the design model's modes")))
    return out


def _fig5_3_row(p, t, runs) -> list[Row]:
    key = "fig5_3_gauge0_residual_ad"
    try:
        printed = t.value("quantity", key, "value")
    except KeyError:
        return []
    lo_t, hi_t = FIG5_3_WINDOW_S
    amp = {k: residual_amplitude(runs[("pd", k)], "gauge0_ad", t_from_s=lo_t, t_to_s=hi_t)
           for k in N_TRUE_SCANNED}
    amp_spr = {k: residual_amplitude(runs[("pd+spr", k)], "gauge0_ad", t_from_s=lo_t,
                                     t_to_s=hi_t) for k in N_TRUE_SCANNED}
    n = THESIS_SIM_TRUE_MODES
    listing = "; ".join(f"{k} true modes: PD {amp[k]:.3f} AD, PD+SPR {amp_spr[k]:.3f} AD"
                        for k in N_TRUE_SCANNED)
    far = max(N_TRUE_SCANNED)
    return [Row(
        f"hughes1992.sec5_1.{key}", f"{THESIS} sec. 5.1, Fig. 5.3 (a)",
        f"half the peak-to-peak of gauge #0 (PD) from {lo_t:g} to {hi_t:g} s, simulated 45 deg "
        "step, ideal observer, unquantised", "AD", printed, amp[n], 0.5, "rel",
        kind="undetermined", range_computed=(min(amp.values()), max(amp.values())),
        note=(f"read off Fig. 5.3 (a)'s axis (OCR ticks about +-0.2 AD from t = 3.8 s), so "
              f"+-50 %. Depends on the unprinted number of true modes: {listing}. The figure "
              f"supports {n} modes: it is {printed / amp[n]:.1f} times the {n}-mode residual, "
              f"the {far}-mode one is {amp[far] / printed:.1f} times it. Below one A/D count, "
              "the figure shows an unquantised simulation"))]


def _attenuation_rows(p, t) -> list[Row]:
    att = bode_attenuation(p)
    pub = t.value("quantity", "gauge0_bode_attenuation_modes23", "value")
    out = []
    for k, mode in enumerate((2, 3)):
        common = ("+-25 %: 'a factor of approximately two'; the thesis's figure is "
                  "experimental, ours the simulated closed loop with the ideal observer, 5 true "
                  "modes ('as predicted by the simulations')")
        extra = dict(kind="prediction")
        if mode == 2:
            extra = dict(kind="fitted", fitted_to="hughes1992.spr_alpha0")
            common += ("; nearly circular: the peak ratio at an isolated mode is the damping "
                       "ratio gain, and alpha_0 was fitted to mode 2's PD+SPR damping ratio "
                       "0.133 = 2 x 0.066; mode 3's row is the prediction")
        out.append(Row(
            f"hughes1992.sec5_3.gauge0_attenuation.{mode}", f"{THESIS} sec. 5.3, on Fig. 5.11",
            f"peak gain of r -> gauge #0 at closed-loop mode {mode}, PD / PD+SPR, 5 true modes",
            "1", pub, float(att[k]), 0.25, "rel", note=common, **extra))
    return out


def simulated_runs(params=None) -> dict:
    """The ledger's simulations: ``{(controller, n_true): TimeResponse}`` for the 45° step,
    ideal observer, 500 Hz, 6 s, n_true in :data:`N_TRUE_SCANNED`.

    Parameters
    ----------
    params : Testbed, optional
        Default the thesis's testbed.

    Returns
    -------
    dict
    """
    p = params or testbed("hughes1992")
    return {(c, n): simulate_step(p, n_true=n, design_modes=DESIGN_MODES,
                                  gains=step_gains(p, c))
            for c in _CONTROLLERS for n in N_TRUE_SCANNED}


@persistent
def rows() -> list[Row]:
    """The step-response simulations' rows of the ledger (§§5.1, 5.3).

    Returns
    -------
    list of Row
    """
    p = testbed("hughes1992")
    t = published.load("hughes1992_text")
    runs = simulated_runs(p)
    return (_rise_rows(p, t, runs) + _decay_rows(p, t, runs) + _fig5_3_row(p, t, runs)
            + _attenuation_rows(p, t))
