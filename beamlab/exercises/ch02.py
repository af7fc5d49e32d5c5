"""Self-checks for chapter 2, mode shapes. Every expected value is computed here."""
from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from ..beam import modes
from ..params import testbed
from . import CheckResult, check_number

__all__ = ["check_clamped_root", "check_heavier_hub", "check_node_position",
           "check_plain_inner_product"]


def _thesis():
    return testbed("hughes1992")


def check_clamped_root(kl) -> CheckResult:
    """Exercise 2.1: the first root k_1 L of the clamped-free equation 1 + cos kL cosh kL = 0.

    Parameters
    ----------
    kl : float
        The answer, k_1 L [1]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    expected = brentq(lambda z: 1 + np.cos(z) * np.cosh(z), 1.0, 3.0, xtol=1e-14)
    pinned = brentq(lambda z: np.tan(z) - np.tanh(z), 3.5, 4.5, xtol=1e-14)
    return check_number("Exercise 2.1", kl, expected, rtol=1e-6,
                        hint="bracket the first sign change of 1 + cos(z) cosh(z) between 1 "
                             "and 3 and use scipy.optimize.brentq; the answer is k L, no units.",
                        mistakes=[(pinned, "the pinned-free root (tan kL = tanh kL), not the "
                                           "clamped-free one.", 1e-4)])



def check_heavier_hub(freq_hz) -> CheckResult:
    """Exercise 2.2: mode 1's frequency [Hz] with the thesis hub inertia doubled.

    Parameters
    ----------
    freq_hz : float
        The answer [Hz]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    p = _thesis()
    expected = float(modes(p.replace(hub_inertia=2 * p.hub_inertia), 1).freq_hz[1])
    unchanged = float(modes(p, 1).freq_hz[1])
    return check_number("Exercise 2.2", freq_hz, expected, unit="Hz", rtol=1e-4,
                        hint="p.replace(hub_inertia=2 * p.hub_inertia) gives the modified "
                             "testbed; beamlab.modes(...).freq_hz[1] is mode 1 in Hz.",
                        mistakes=[(unchanged, "that is the frequency with the original hub: "
                                              "did you forget to change the hub inertia?")])


def check_node_position(x_node_m) -> CheckResult:
    """Exercise 2.3: where along the beam [m] mode 1's shape crosses zero (its node).

    Parameters
    ----------
    x_node_m : float
        The answer, the node's distance from the hub [m]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    m = modes(_thesis(), 1)
    L = m.params.length
    x = np.linspace(1e-3 * L, L, 2001)
    phi = m.shape(x)[1]
    i = int(np.nonzero(np.signbit(phi[:-1]) != np.signbit(phi[1:]))[0][0])
    expected = brentq(lambda s: m.shape([s])[1, 0], x[i], x[i + 1], xtol=1e-12)
    return check_number("Exercise 2.3", x_node_m, expected, unit="m", rtol=1e-4,
                        hint="evaluate m.shape(x)[1] on a fine grid, find where it changes "
                             "sign (not at the hub, x = 0), then refine with brentq.")


def check_plain_inner_product(value) -> CheckResult:
    """Exercise 2.4: ⟨φ_1, φ_2⟩ over [0, L] alone, without the hub term of eq. 3.11.

    Parameters
    ----------
    value : float
        The answer, in the unit modal mass normalisation [m³ per unit amplitude²]. ``...`` or None: not done yet.

    Returns
    -------
    CheckResult
        The verdict, with what a wrong answer looks like.
    """
    m = modes(_thesis(), 2)
    slope = m.slope_at_hub()
    expected = -m.params.hub_inertia / m.params.mass_per_length * slope[1] * slope[2]
    res = check_number("Exercise 2.4", value, expected, rtol=1e-5,
                       hint="integrate m.shape(x)[1] * m.shape(x)[2] over [0, L] "
                            "(scipy.integrate.quad, or np.trapezoid on a fine grid); it is "
                            "not zero: the hub term (I_h/rho) phi_1'(0) phi_2'(0) cancels it.")
    if res.ok is False and _small(value, 1e-6 * abs(expected)):
        return CheckResult(res.exercise, False, "that is (close to) zero: that is the weighted "
                           "product of eq. 3.11; here the hub term is left out.", res.hint)
    return res


def _small(answer, bound: float) -> bool:
    try:
        return abs(float(answer)) <= bound
    except (TypeError, ValueError):
        return False
