"""Self-checks for chapter 6, the synthesized SPR loop. Every expected value is computed here,
from the parameters and the published tables."""
from __future__ import annotations

from functools import lru_cache

import numpy as np
import scipy.linalg as sla

from .. import published, spr, thesis
from . import (CheckResult, Expected, Hints, check_array, exercise, judge_parts,
               not_done, pending)

__all__ = ["check_alpha0", "check_coupled_row", "check_mode3_doubling",
           "check_spillover_phase", "hint", "HINTS"]

HINT_6_1 = ("scale thesis.spr_weights('coupled', alpha0=1.0) by a trial alpha_0 "
            "(.scaled(a), or thesis.spr_weights('coupled').with_alpha0(a)), design with "
            "spr.coupled_spr(sys_pd, w), read mode 0's time constant from "
            "spr.mode_summary(spr.spr_closed_loop(d)).time_constant_s[0] and let "
            "scipy.optimize.brentq find where it equals 0.40 s (search log10(alpha_0) between "
            "-3 and 0). Then compare with the band §6.3 prints for tau_0.")
HINT_6_2 = ("sys_pd = thesis.thesis_pd_system(); A = sys_pd.A[:8, :8], B = sys_pd.B[:8]; "
            "L = thesis.spr_weights('coupled').L; scipy's solve_continuous_lyapunov(a, q) "
            "solves a X + X aᵀ = q, so pass a = Aᵀ and q = −L; then C = Bᵀ P.")
HINT_6_3 = ("start from Table 4.3's (20, 60, 80) in the explorer and raise alpha_3/alpha_0 "
            "alone: in the coupled design each weight still acts mostly on its own mode, and "
            "the damping added is nearly proportional to the weight.")
HINT_6_4 = ("spr.spr_pr_test(thesis.thesis_spr_design('decoupled'), 'full') evaluates the "
            "output on the whole Σ_pd (its phase_min_deg and omega_at_min_rad_s), or use "
            "control.frequency_response of spr.spr_output(d, 'full') on a fine grid around "
            "35 Hz; the frequency of the dip names the mode.")

#: The hints of chapter 6's exercises, by label (the checks show them with a verdict that is
#: not "correct"; :func:`hint` folds them for the parts answered in words).
HINTS = {
    "Exercise 6.1": HINT_6_1 + " For the 'why': how much does the SPR loop move τ₀, and how "
                    "many digits does Table 4.2 print for it?",
    "Exercise 6.2": HINT_6_2,
    "Exercise 6.3": HINT_6_3,
    "Exercise 6.4": HINT_6_4 + " For the 'why': which modes did the Lyapunov equation see, and "
                    "how does a mode outside the design model reach the states the row reads?",
}


#: ``hint("Exercise N.M")``: the folded hint of one of chapter 6's exercises.
hint = Hints("chapter 6", HINTS)


# --- Exercise 6.1 ----------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _alpha0_expected() -> dict:
    expected = thesis.infer_alpha0(mode=0, quantity="time_constant_s")
    recorded = thesis.infer_alpha0()
    lo, hi = thesis.alpha0_rounding_range(mode=0, quantity="time_constant_s")
    tau0 = published.load("hughes1992_table4_2").value("mode", 0, "tau_spr_s")
    return {
        "alpha0": Expected(expected, unit="", sig_figs=3, given=(tau0,),
                           mistakes=[(recorded, "that is the α_0 recorded from mode 2's "
                                                "damping ratio 0.133 (§6.3); this exercise "
                                                "matches mode 0's time constant 0.40 s "
                                                "instead.", 2e-3),
                                     (expected / 20, "looks like α_0 divided by α_1/α_0 = 20: "
                                                     "the weights of Table 4.3 are relative "
                                                     "to α_0, which multiplies all of them.",
                                      0.02)]),
        "contradicts": Expected("no" if lo <= recorded <= hi else "yes", kind="choice",
                                options=("yes", "no"),
                                mistakes=[("yes" if lo <= recorded <= hi else "no",
                                           "compare the recorded α_0 with the band that τ₀'s "
                                           "printed rounding (0.38 → 0.40 s, two digits) "
                                           "allows, printed in §6.3.")]),
    }


@exercise("Exercise 6.1", expected=_alpha0_expected)
def check_alpha0(alpha0=..., contradicts=...) -> CheckResult:
    """Exercise 6.1: α_0 for which the coupled design (Table 4.3's relative weights) gives
    mode 0 Table 4.2's PD + SPR time constant, 0.40 s (its slowest real pole), to 3
    significant figures; and whether it contradicts the recorded α_0.

    Parameters
    ----------
    alpha0 : float
        The student's α_0 (controller units); ``...`` while not done.
    contradicts : {"yes", "no"}
        Whether this α_0 contradicts the recorded one; ``...`` while not done.

    Returns
    -------
    CheckResult
        ``ok`` True, False, or None while an answer is still ``...``; a message and a hint.
    """
    return judge_parts("Exercise 6.1", {"alpha0": alpha0, "contradicts": contradicts},
                       _alpha0_expected(), hint=HINT_6_1)


# --- Exercise 6.2 ----------------------------------------------------------------------------
def _coupled_row_expected() -> Expected:
    d = thesis.thesis_spr_design("coupled")
    return Expected(d.C[:d.n_design_states], kind="array")


@exercise("Exercise 6.2", expected=_coupled_row_expected)
def check_coupled_row(c_row) -> CheckResult:
    """Exercise 6.2: C_spr = BᵀP of eq. 4.41 on the eight-state design model (Table 4.3
    coupled weights), solved with ``scipy.linalg.solve_continuous_lyapunov``.

    Parameters
    ----------
    c_row : array_like
        The student's row, on the eight design states (or on all of Σ_pd, zero beyond
        them); ``...`` while not done.

    Returns
    -------
    CheckResult
        ``ok`` True, False, or None while the answer is still ``...``; a message and a hint.
    """
    d = thesis.thesis_spr_design("coupled")
    n = d.n_design_states
    expected = d.C[:n]
    if not_done(c_row):
        return pending("Exercise 6.2", HINT_6_2)
    try:
        value = np.ravel(np.asarray(c_row, dtype=float))
    except (TypeError, ValueError):
        return CheckResult("Exercise 6.2", False, "the answer should be an array of numbers.",
                           HINT_6_2)
    if value.size == d.C.size and np.allclose(value[n:], 0.0):
        value = value[:n]            # the row on the whole Σ_pd, zero beyond the design model
    if value.size == n:
        scale = np.abs(expected).max()
        if np.allclose(value, -expected, rtol=1e-4, atol=1e-6 * scale):
            return CheckResult("Exercise 6.2", False, "every entry has the wrong sign: the "
                               "Lyapunov equation has −L on its right (eq. 4.30).", HINT_6_2)
        sys_pd = d.sys_pd
        A, B = np.asarray(sys_pd.A)[:n, :n], np.asarray(sys_pd.B)[:n]
        transposed = (B.T @ sla.solve_continuous_lyapunov(A, -d.L)).ravel()
        if np.allclose(value, transposed, rtol=1e-4, atol=1e-6 * scale):
            return CheckResult("Exercise 6.2", False, "this solves A P + P Aᵀ = −L, not "
                               "eq. 4.30's Aᵀ P + P A = −L: pass A.T to "
                               "solve_continuous_lyapunov.", HINT_6_2)
    return check_array("Exercise 6.2", value, expected, rtol=1e-6,
                       atol=1e-9 * np.abs(expected).max(), hint=HINT_6_2)


# --- Exercise 6.3 ----------------------------------------------------------------------------
def _relative_weights(weights) -> np.ndarray:
    if isinstance(weights, spr.SPRWeights):
        return weights.relative[1:]
    rel = np.ravel(np.asarray(weights, dtype=float))
    if rel.size == 4:
        rel = rel[1:] / rel[0]
    if rel.size != 3:
        raise ValueError(f"give three relative weights (alpha_1/alpha_0, alpha_2/alpha_0, "
                         f"alpha_3/alpha_0), not {rel.size} numbers")
    return rel


def _mode3_expected() -> Expected:
    return Expected((20.0, 60.0, 240.0), kind="design")


@exercise("Exercise 6.3", expected=_mode3_expected)
def check_mode3_doubling(weights) -> CheckResult:
    """Exercise 6.3: relative weights for the coupled design that double mode 3's damping
    ratio of the Table 4.3 design while keeping modes 1 and 2 within 10 % of theirs.

    Parameters
    ----------
    weights : array_like or SPRWeights
        Three relative weights α_1/α_0, α_2/α_0, α_3/α_0 (or four absolute ones, or an
        :class:`beamlab.spr.SPRWeights`); ``...`` while not done.

    Returns
    -------
    CheckResult
        ``ok`` True, False, or None while the answer is still ``...``; a message and a hint.
    """
    ex = "Exercise 6.3"
    if not_done(weights):
        return pending(ex, HINT_6_3)
    try:
        rel = _relative_weights(weights)
        w = thesis.weights_from_relative([1.0, *rel])
    except (TypeError, ValueError) as exc:
        return CheckResult(ex, False, f"{exc}.", HINT_6_3)
    sys_pd = thesis.thesis_pd_system()
    ref = spr.mode_summary(spr.spr_closed_loop(thesis.thesis_spr_design("coupled")))
    try:
        got = spr.mode_summary(spr.spr_closed_loop(spr.coupled_spr(sys_pd, w)))
    except ValueError as exc:
        return CheckResult(ex, False, f"these weights give no design: {exc}.", HINT_6_3)
    missing = [i for i in (1, 2, 3) if i not in got.damping_ratio]
    if missing:
        return CheckResult(ex, False, f"with these weights mode {missing[0]} is overdamped "
                           "(its poles are real): far from 'within 10 %'.", HINT_6_3)
    ratio3 = got.damping_ratio[3] / ref.damping_ratio[3]
    changes = {i: got.damping_ratio[i] / ref.damping_ratio[i] - 1 for i in (1, 2)}
    summary = (f"ζ₃ = {got.damping_ratio[3]:.4f} (×{ratio3:.2f} of {ref.damping_ratio[3]:.4f}), "
               f"ζ₁ {changes[1]:+.1%}, ζ₂ {changes[2]:+.1%}")
    bad = [i for i in (1, 2) if abs(changes[i]) > 0.10]
    if bad:
        return CheckResult(ex, False, f"{summary}: mode {bad[0]} moves by more than 10 %.",
                           HINT_6_3)
    if not 1.9 <= ratio3 <= 2.1:
        direction = "not enough" if ratio3 < 1.9 else "too much"
        return CheckResult(ex, False, f"{summary}: {direction}; aim for a factor 1.9–2.1.",
                           HINT_6_3)
    return CheckResult(ex, True, f"{summary}: mode 3 doubled, modes 1–2 within 10 %.")


# --- Exercise 6.4 ----------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _spillover_expected() -> dict:
    d = thesis.thesis_spr_design("decoupled")
    res = spr.spr_pr_test(d, "full")
    expected = res.phase_min_deg
    ideal = spr.spr_pr_test(d, "design").phase_min_deg
    coupled = spr.spr_pr_test(thesis.thesis_spr_design("coupled"), "full").phase_min_deg
    own = spr.spr_pr_test(thesis.thesis_spr_design("decoupled", scaling="own_mode"),
                          "full").phase_min_deg
    # the mode whose resonance lies nearest the dip
    f_dip = res.omega_at_min_rad_s / (2 * np.pi)
    freqs = spr.mode_summary(d.sys_pd).freq_hz
    mode = min(freqs, key=lambda m: abs(freqs[m] - f_dip))
    return {
        "phase_deg": Expected(expected, unit="deg", decimals=1, given=(90.0, -90.0),
                              mistakes=[(ideal, "the design model's phase, which stays within "
                                                "±90° by construction; the exercise asks for "
                                                "the five-mode Σ_pd (model='full').",
                                         0.05 / max(abs(ideal), 1e-9)),
                                        (coupled, "that is the coupled row of §6.5; the "
                                                  "exercise asks for the decoupled one.",
                                         0.05 / max(abs(coupled), 1e-9)),
                                        (own, "that is the decoupled row with "
                                              "scaling='own_mode'; the thesis's design (and "
                                              "the default) is 'eig'.",
                                         0.05 / max(abs(own), 1e-9))]),
        "mode": Expected(int(mode), unit="count", kind="count"),
    }


@exercise("Exercise 6.4", expected=_spillover_expected)
def check_spillover_phase(phase_deg=..., mode=...) -> CheckResult:
    """Exercise 6.4: the lowest phase [deg] of r → C_sprd x for the thesis's decoupled row
    (Table 4.3, unit-length eigenvectors, ``scaling="eig"``) on the five-mode Σ_pd (modes 4–5
    outside the design model), to 1 decimal place, and the mode responsible.

    Parameters
    ----------
    phase_deg : float
        The student's lowest phase [deg]; ``...`` while not done.
    mode : int
        The mode at whose resonance the phase dips; ``...`` while not done.

    Returns
    -------
    CheckResult
        ``ok`` True, False, or None while an answer is still ``...``; a message and a hint.
    """
    return judge_parts("Exercise 6.4", {"phase_deg": phase_deg, "mode": mode},
                       _spillover_expected(), hint=HINT_6_4)
