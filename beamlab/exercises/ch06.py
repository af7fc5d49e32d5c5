"""Self-checks for chapter 6, the synthesized SPR loop. Every expected value is computed here,
from the parameters and the published tables."""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from .. import spr, thesis
from . import CheckResult, check_array, check_number, not_done, pending

__all__ = ["check_alpha0", "check_coupled_row", "check_mode3_doubling",
           "check_spillover_phase"]


def check_alpha0(alpha0) -> CheckResult:
    """Exercise 6.1: α_0 for which the coupled design (Table 4.3's relative weights) gives
    mode 0 Table 4.2's PD + SPR time constant, 0.40 s (its slowest real pole).

    Parameters
    ----------
    alpha0 : float
        The student's α_0 (controller units); ``...`` while not done.

    Returns
    -------
    CheckResult
        ``ok`` True, False, or None while the answer is still ``...``; a message and a hint.
    """
    expected = thesis.infer_alpha0(mode=0, quantity="time_constant_s")
    recorded = thesis.infer_alpha0()
    return check_number("Exercise 6.1", alpha0, expected, rtol=2e-3,
                        hint="scale thesis.spr_weights('coupled', alpha0=1.0) by a trial "
                             "alpha_0 (.scaled(a)), design with spr.coupled_spr(sys_pd, w), "
                             "read mode 0's time constant from "
                             "spr.mode_summary(spr.spr_closed_loop(d)).time_constant_s[0] and "
                             "let scipy.optimize.brentq find where it equals 0.40 s (search "
                             "log10(alpha_0) between -3 and 0).",
                        mistakes=[(recorded, "that is the α_0 recorded from mode 2's damping "
                                             "ratio 0.133 (§6.3); this exercise matches mode "
                                             "0's time constant 0.40 s instead.", 2e-3),
                                  (expected / 20, "looks like α_0 divided by α_1/α_0 = 20: the "
                                                  "weights of Table 4.3 are relative to α_0, "
                                                  "which multiplies all of them.", 0.02)])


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
    hint = ("sys_pd = thesis.thesis_pd_system(); A = sys_pd.A[:8, :8], B = sys_pd.B[:8]; "
            "L = thesis.spr_weights('coupled').L; scipy's solve_continuous_lyapunov(a, q) "
            "solves a X + X aᵀ = q, so pass a = Aᵀ and q = −L; then C = Bᵀ P.")
    if not_done(c_row):
        return CheckResult("Exercise 6.2", None, "not done yet: replace the `...` with your "
                           "answer.", hint)
    try:
        value = np.ravel(np.asarray(c_row, dtype=float))
    except (TypeError, ValueError):
        return CheckResult("Exercise 6.2", False, "the answer should be an array of numbers.",
                           hint)
    if value.size == d.C.size and np.allclose(value[n:], 0.0):
        value = value[:n]            # the row on the whole Σ_pd, zero beyond the design model
    if value.size == n:
        scale = np.abs(expected).max()
        if np.allclose(value, -expected, rtol=1e-4, atol=1e-6 * scale):
            return CheckResult("Exercise 6.2", False, "every entry has the wrong sign: the "
                               "Lyapunov equation has −L on its right (eq. 4.30).", hint)
        sys_pd = d.sys_pd
        A, B = np.asarray(sys_pd.A)[:n, :n], np.asarray(sys_pd.B)[:n]
        transposed = (B.T @ sla.solve_continuous_lyapunov(A, -d.L)).ravel()
        if np.allclose(value, transposed, rtol=1e-4, atol=1e-6 * scale):
            return CheckResult("Exercise 6.2", False, "this solves A P + P Aᵀ = −L, not "
                               "eq. 4.30's Aᵀ P + P A = −L: pass A.T to "
                               "solve_continuous_lyapunov.", hint)
    return check_array("Exercise 6.2", value, expected, rtol=1e-6,
                       atol=1e-9 * np.abs(expected).max(), hint=hint)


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
    hint = ("start from Table 4.3's (20, 60, 80) in the explorer and raise alpha_3/alpha_0 "
            "alone: in the coupled design each weight still acts mostly on its own mode, and "
            "the damping added is nearly proportional to the weight.")
    if not_done(weights):
        return pending(ex, hint)
    try:
        rel = _relative_weights(weights)
        w = thesis.weights_from_relative([1.0, *rel])
    except (TypeError, ValueError) as exc:
        return CheckResult(ex, False, f"{exc}.", hint)
    sys_pd = thesis.thesis_pd_system()
    ref = spr.mode_summary(spr.spr_closed_loop(thesis.thesis_spr_design("coupled")))
    try:
        got = spr.mode_summary(spr.spr_closed_loop(spr.coupled_spr(sys_pd, w)))
    except ValueError as exc:
        return CheckResult(ex, False, f"these weights give no design: {exc}.", hint)
    missing = [i for i in (1, 2, 3) if i not in got.damping_ratio]
    if missing:
        return CheckResult(ex, False, f"with these weights mode {missing[0]} is overdamped "
                           "(its poles are real): far from 'within 10 %'.", hint)
    ratio3 = got.damping_ratio[3] / ref.damping_ratio[3]
    changes = {i: got.damping_ratio[i] / ref.damping_ratio[i] - 1 for i in (1, 2)}
    summary = (f"ζ₃ = {got.damping_ratio[3]:.4f} (×{ratio3:.2f} of {ref.damping_ratio[3]:.4f}), "
               f"ζ₁ {changes[1]:+.1%}, ζ₂ {changes[2]:+.1%}")
    bad = [i for i in (1, 2) if abs(changes[i]) > 0.10]
    if bad:
        return CheckResult(ex, False, f"{summary}: mode {bad[0]} moves by more than 10 %.",
                           hint)
    if not 1.9 <= ratio3 <= 2.1:
        direction = "not enough" if ratio3 < 1.9 else "too much"
        return CheckResult(ex, False, f"{summary}: {direction}; aim for a factor 1.9–2.1.",
                           hint)
    return CheckResult(ex, True, f"{summary}: mode 3 doubled, modes 1–2 within 10 %.")


def check_spillover_phase(phase_deg) -> CheckResult:
    """Exercise 6.4: the lowest phase [deg] of r → C_sprd x for the thesis's decoupled row
    (Table 4.3, unit-length eigenvectors, ``scaling="eig"``) on the five-mode Σ_pd (modes 4–5
    outside the design model).

    Parameters
    ----------
    phase_deg : float
        The student's lowest phase [deg]; ``...`` while not done.

    Returns
    -------
    CheckResult
        ``ok`` True, False, or None while the answer is still ``...``; a message and a hint.
    """
    d = thesis.thesis_spr_design("decoupled")
    expected = spr.spr_pr_test(d, "full").phase_min_deg
    ideal = spr.spr_pr_test(d, "design").phase_min_deg
    coupled = spr.spr_pr_test(thesis.thesis_spr_design("coupled"), "full").phase_min_deg
    own = spr.spr_pr_test(thesis.thesis_spr_design("decoupled", scaling="own_mode"),
                          "full").phase_min_deg
    return check_number("Exercise 6.4", phase_deg, expected, unit="deg", atol=0.5,
                        hint="spr.spr_pr_test(thesis.thesis_spr_design('decoupled'), 'full') "
                             "evaluates the output on the whole Σ_pd (its phase_min_deg), or "
                             "use control.frequency_response of spr.spr_output(d, 'full') on "
                             "a fine grid around 35 Hz.",
                        mistakes=[(ideal, "the design model's phase, which stays within ±90° "
                                          "by construction; the exercise asks for the "
                                          "five-mode Σ_pd (model='full').",
                                   0.5 / max(abs(ideal), 1e-9)),
                                  (coupled, "that is the coupled row of §6.5; the exercise "
                                            "asks for the decoupled one.",
                                   0.5 / max(abs(coupled), 1e-9)),
                                  (own, "that is the decoupled row with scaling='own_mode'; "
                                        "the thesis's design (and the default) is 'eig'.",
                                   0.2 / max(abs(own), 1e-9))])   # 0.6° from the answer
