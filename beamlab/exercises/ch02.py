"""Self-checks for chapter 2, mode shapes. Every expected value is computed here; each check
says the precision its question asks for (:class:`beamlab.exercises.Expected`) and is
registered with :func:`beamlab.exercises.exercise`."""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from ..beam import modes
from ..params import testbed
from . import CheckResult, Expected, Hints, exercise, judge, not_done, pending

__all__ = ["check_clamped_root", "check_heavier_hub", "check_node_position",
           "check_plain_inner_product", "HINTS", "hint"]

#: The hint of every exercise of the chapter (a wrong or pending verdict shows it).
HINTS = {
    "Exercise 2.1": "bracket the first sign change of 1 + cos(z) cosh(z) between 1 and 3 and "
                    "use scipy.optimize.brentq; the answer is k L, no units.",
    "Exercise 2.2": "p.replace(hub_inertia=2 * p.hub_inertia) gives the modified testbed; "
                    "beamlab.modes(...).freq_hz[1] is mode 1 in Hz. A heavier hub moves every "
                    "frequency towards its clamped-free limit.",
    "Exercise 2.3": "evaluate m.shape(x)[1] on a fine grid, find where it changes sign (not "
                    "at the hub, x = 0), then refine with brentq. For the 'why': what does the "
                    "hub do in mode 1 when it is free to turn, and what when it is clamped?",
    "Exercise 2.4": "integrate m.shape(x)[1] * m.shape(x)[2] over [0, L] "
                    "(scipy.integrate.quad, or np.trapezoid on a fine grid). For the "
                    "explanation: eq. 3.11 with i ≠ j is zero; which of its two terms is left "
                    "out here?",
}


#: ``hint("Exercise N.M")``: the folded hint of one of chapter 2's exercises.
hint = Hints("chapter 2", HINTS)


def _thesis():
    return testbed("hughes1992")


# --- Exercise 2.1 ---------------------------------------------------------------------------
def _clamped_root_expected() -> Expected:
    expected = brentq(lambda z: 1 + np.cos(z) * np.cosh(z), 1.0, 3.0, xtol=1e-14)
    pinned = brentq(lambda z: np.tan(z) - np.tanh(z), 3.5, 4.5, xtol=1e-14)
    return Expected(expected, unit="", sig_figs=6, given=(1.0, 3.0), mistakes=[
        (pinned, "the pinned-free root (tan kL = tanh kL), not the clamped-free one.", 1e-4)])


@exercise("Exercise 2.1", expected=_clamped_root_expected)
def check_clamped_root(kl) -> CheckResult:
    """Exercise 2.1: the first root k_1 L of the clamped-free equation 1 + cos kL cosh kL = 0,
    to 6 significant figures.

    Parameters
    ----------
    kl : float
        The answer, k_1 L [1]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 2.1", kl, _clamped_root_expected(), hint=HINTS["Exercise 2.1"])


# --- Exercise 2.2 ---------------------------------------------------------------------------
def _heavier_hub_expected() -> Expected:
    p = _thesis()
    expected = float(modes(p.replace(hub_inertia=2 * p.hub_inertia), 1).freq_hz[1])
    unchanged = float(modes(p, 1).freq_hz[1])
    return Expected(expected, unit="Hz", sig_figs=4, given=(2.0,), mistakes=[
        (unchanged, "that is the frequency with the original hub: did you forget to change "
                    "the hub inertia?"),
        (float(modes(p.replace(hub_inertia=0.5 * p.hub_inertia), 1).freq_hz[1]),
         "that is the frequency with half the hub inertia: the question doubles it.")])


@exercise("Exercise 2.2", expected=_heavier_hub_expected)
def check_heavier_hub(freq_hz) -> CheckResult:
    """Exercise 2.2: mode 1's frequency [Hz] with the thesis hub inertia doubled, to 4
    significant figures.

    Parameters
    ----------
    freq_hz : float
        The answer [Hz]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 2.2", freq_hz, _heavier_hub_expected(), hint=HINTS["Exercise 2.2"])


# --- Exercise 2.3 ---------------------------------------------------------------------------
@lru_cache(maxsize=1)
def _node_m() -> float:
    m = modes(_thesis(), 1)
    L = m.params.length
    x = np.linspace(1e-3 * L, L, 2001)
    phi = m.shape(x)[1]
    i = int(np.nonzero(np.signbit(phi[:-1]) != np.signbit(phi[1:]))[0][0])
    return float(brentq(lambda s: m.shape([s])[1, 0], x[i], x[i + 1], xtol=1e-12))


def _node_expected() -> Expected:
    L = _thesis().length
    node = _node_m()
    return Expected(node, unit="m", sig_figs=3, mistakes=[
        (L - node, "that is the node's distance from the tip; the question measures from the "
                   "hub.")])


@exercise("Exercise 2.3", expected=_node_expected)
def check_node_position(x_node_m) -> CheckResult:
    """Exercise 2.3: where along the beam [m] mode 1's shape crosses zero (its node), to 3
    significant figures.

    Parameters
    ----------
    x_node_m : float
        The answer, the node's distance from the hub [m]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    return judge("Exercise 2.3", x_node_m, _node_expected(), hint=HINTS["Exercise 2.3"])


# --- Exercise 2.4 ---------------------------------------------------------------------------
def _inner_expected() -> Expected:
    m = modes(_thesis(), 2)
    slope = m.slope_at_hub()
    value = -m.params.hub_inertia / m.params.mass_per_length * slope[1] * slope[2]
    return Expected(float(value), unit="", sig_figs=3)


@exercise("Exercise 2.4", expected=_inner_expected)
def check_plain_inner_product(value) -> CheckResult:
    """Exercise 2.4: ⟨φ_1, φ_2⟩ over [0, L] alone, without the hub term of eq. 3.11, to 3
    significant figures.

    Parameters
    ----------
    value : float
        The answer, in the unit modal mass normalisation [m³ per unit amplitude²]. ``...`` or
        None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    spec = _inner_expected()
    ex, text = "Exercise 2.4", HINTS["Exercise 2.4"]
    if not_done(value):
        return pending(ex, text)
    if _small(value, 1e-6 * abs(float(spec.value))):
        return CheckResult(ex, False, "that is (close to) zero: that is the weighted product of "
                           "eq. 3.11; here the hub term is left out.", text)
    return judge(ex, value, spec, hint=text)


def _small(answer, bound: float) -> bool:
    if isinstance(answer, (str, bytes, bool)):
        return False
    try:
        return abs(float(answer)) <= bound
    except (TypeError, ValueError):
        return False
