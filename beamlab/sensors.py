r"""Strain gauges: curvature, strain and voltage, and the sign pattern of a gauge's rate
(thesis §§3.4, 3.7).

A gauge pair at distance :math:`x` from the hub reads the beam's curvature
:math:`w''(x,t) = \sum_{i\ge1} q_i(t)\,\phi_i''(x)` (eq. 3.25; the rigid mode has none,
eq. 3.28). The strain in the gauge film, a distance :math:`d/2` from the neutral axis
(eqs 3.29–3.30: half the beam plus glue, substrate and half the film), is

.. math:: \varepsilon = \frac{d}{2}\,\frac{w''}{(1 + w'^2)^{3/2}}
          \;\approx\; \frac{d}{2}\,w'' \qquad (3.47,\ 3.48)

with :math:`w'` the slope relative to the hub (eq. 3.54); the bridge turns it into
:math:`V_{sg} = k_s w''` with :math:`k_s = -V_{sp}K(d/2)/2` (eqs 3.59–3.60).

A gauge's *rate* :math:`\dot V_{sg} = \sum_i c_i \dot q_i`, :math:`c_i = k\,\phi_i''(x)`, seen
from the torque, is :math:`\sum_i c_ib_i\,s/(s^2 + 2\zeta_i\omega_i s + \omega_i^2)`: positive
real for every damping exactly when every :math:`c_ib_i \ge 0` (eq. 4.13).
:func:`gauge_sign_pattern` gives those products and :func:`positive_real_limit` the position
beyond which one of them changes sign (§3.7, item 5). All functions are pure, over
:func:`beamlab.modes`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import binom

from .cache import persistent
from .beam import Modes
from .params import Testbed, check_count, check_value

__all__ = ["strain_gauge_gain", "linear_strain", "nonlinear_strain", "nonlinear_strain_series",
           "linear_strain_relative_error", "gauge_voltage", "curvature", "relative_slope",
           "gauge_rate_row", "GaugeSignPattern", "gauge_sign_pattern", "GaugeLimit",
           "positive_real_limit"]


def _positive(value, name: str, unit: str) -> float:
    return check_value(name, value, "positive", unit)


def strain_gauge_gain(params: Testbed) -> float:
    """k_s = −V_sp·K·(d/2)/2 [V·m] of eq. 3.60 from the bridge supply, gauge factor and d/2.

    Negative: the bridge's output falls as the cw+ gauge stretches (eq. 3.58). The thesis
    prints |k_s| = 8.775e-3 V·m (the ledger row ``hughes1992.text.strain_gauge_gain_v_m``).

    Parameters
    ----------
    params : Testbed
        A testbed with ``bridge_supply`` [V] and ``gauge_factor`` among its ``other`` values
        and a ``gauge_half_depth`` [m] (the thesis's).

    Returns
    -------
    float
        k_s [V·m] (negative).

    Raises
    ------
    ValueError
        If the testbed lacks the bridge supply, the gauge factor or the gauge half depth.
    """
    missing = [k for k in ("bridge_supply", "gauge_factor") if k not in params.other]
    if missing or params.gauge_half_depth is None:
        raise ValueError(f"testbed {params.name!r} lacks "
                         + ", ".join(missing + ([] if params.gauge_half_depth else
                                                ["gauge_half_depth"]))
                         + ": its document does not give the thesis's bridge")
    return -(params.other["bridge_supply"].value * params.other["gauge_factor"].value
             * params.gauge_half_depth / 2.0)


def linear_strain(curvature_per_m, half_depth_m: float) -> np.ndarray:
    """ε = (d/2)·w'' (eq. 3.48), the linear curvature–strain law [1].

    Parameters
    ----------
    curvature_per_m : array_like
        w''(x) [1/m].
    half_depth_m : float
        d/2, the neutral axis to the gauge film [m] (8.438e-4 m, eq. 3.30).

    Returns
    -------
    numpy.ndarray
        The strain ε [1], shaped like ``curvature_per_m``.
    """
    return _positive(half_depth_m, "half_depth_m", "m") * np.asarray(curvature_per_m, float)


def nonlinear_strain(curvature_per_m, slope, half_depth_m: float) -> np.ndarray:
    """ε = (d/2)·w''·(1 + w'²)^(−3/2) (eqs 3.47, 3.52): the exact geometric relation [1].

    ``slope`` is w'(x), the slope relative to the hub (eq. 3.54, see :func:`relative_slope`)
    [rad]; the factor is cos³ of the section's rotation (eq. 3.51).

    Parameters
    ----------
    curvature_per_m : array_like
        w''(x) [1/m].
    slope : array_like
        w'(x) relative to the hub [rad], broadcastable with ``curvature_per_m``.
    half_depth_m : float
        d/2 [m] (eq. 3.30).

    Returns
    -------
    numpy.ndarray
        The strain ε [1].
    """
    w1 = np.asarray(slope, dtype=float)
    return linear_strain(curvature_per_m, half_depth_m) * (1.0 + w1**2) ** -1.5


def nonlinear_strain_series(curvature_per_m, slope, half_depth_m: float, *,
                            order: int = 2) -> np.ndarray:
    """The power series of eqs 3.53 and 3.55: ε ≈ (d/2)·w''·Σ_k C(−3/2, k)·w'^{2k} [1].

    ``order`` is the highest power of w' kept (an even number): 0 is the linear law (3.48),
    2 the thesis's (d/2)w''(1 − (3/2)w'²) of eq. 3.53, 4 adds + (15/8)w'⁴, and so on. The
    series converges for |w'| < 1.

    Parameters
    ----------
    curvature_per_m : array_like
        w''(x) [1/m].
    slope : array_like
        w'(x) relative to the hub [rad].
    half_depth_m : float
        d/2 [m] (eq. 3.30).
    order : int
        Highest even power of w' kept (≥ 0).

    Returns
    -------
    numpy.ndarray
        The strain ε [1].

    Raises
    ------
    ValueError
        If ``order`` is not an even whole number ≥ 0.
    """
    rule = "the highest power of w' kept must be an even whole number ≥ 0"
    if check_count("order", order, minimum=0, rule=rule) % 2:
        raise ValueError(f"order = {order!r}: {rule}")
    u = np.asarray(slope, dtype=float) ** 2
    factor = sum(binom(-1.5, k) * u**k for k in range(order // 2 + 1))
    return linear_strain(curvature_per_m, half_depth_m) * factor


def linear_strain_relative_error(slope) -> np.ndarray:
    """(linear − exact)/exact = (1 + w'²)^{3/2} − 1: how much eq. 3.48 overstates the strain.

    About (3/2)·w'² for small slopes: 0.15 % at w' = 0.032 rad (about 1.8°), 1.5 % at
    w' = 0.1 rad.

    Parameters
    ----------
    slope : array_like
        w'(x) relative to the hub [rad].

    Returns
    -------
    numpy.ndarray
        The relative error [1] (≥ 0).
    """
    return (1.0 + np.asarray(slope, dtype=float) ** 2) ** 1.5 - 1.0


def gauge_voltage(curvature_per_m, k_s_v_m: float) -> np.ndarray:
    """V_sg = k_s·w''(x) [V] of the bridge (eq. 3.59), k_s from :func:`strain_gauge_gain`.

    Parameters
    ----------
    curvature_per_m : array_like
        w''(x) at the gauge [1/m].
    k_s_v_m : float
        The bridge gain k_s [V·m] (eq. 3.60).

    Returns
    -------
    numpy.ndarray
        The bridge voltage V_sg [V].

    Raises
    ------
    ValueError
        If ``k_s_v_m`` is not finite.
    """
    if not math.isfinite(k_s_v_m):
        raise ValueError(f"k_s_v_m = {k_s_v_m!r} V m: must be finite")
    return k_s_v_m * np.asarray(curvature_per_m, dtype=float)


def _modal_amplitudes(m: Modes, q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.ndim not in (1, 2) or q.shape[0] > m.n_flex + 1:
        raise ValueError(f"q has shape {q.shape}: give up to {m.n_flex + 1} modal amplitudes "
                         "(q_0, q_1, …) along its first axis")
    return q


def curvature(m: Modes, q, x) -> np.ndarray:
    """w''(x) = Σ_{i≥1} q_i φ_i''(x) [1/m] (eq. 3.25) for modal amplitudes q = (q_0, q_1, …).

    Parameters
    ----------
    m : Modes
        From :func:`beamlab.modes`.
    q : array_like, shape (k,) or (k, n_times)
        Modal amplitudes q_0 … q_{k−1} (k ≤ n_flex + 1, in the modes' normalisation),
        optionally over time along the second axis.
    x : array_like
        Positions from the hub [m].

    Returns
    -------
    numpy.ndarray, shape (len(x),) or (len(x), n_times)
        The curvature w''(x) [1/m].
    """
    q = _modal_amplitudes(m, q)
    return m.shape(x, derivative=2)[:q.shape[0]].T @ q


def relative_slope(m: Modes, q, x) -> np.ndarray:
    """w'(x) = Σ_i q_i [φ_i'(x) − φ_i'(0)] [rad]: the slope relative to the hub (eq. 3.54),
    the w' of the nonlinear correction (3.47).

    Parameters
    ----------
    m : Modes
        From :func:`beamlab.modes`.
    q : array_like, shape (k,) or (k, n_times)
        Modal amplitudes q_0 … q_{k−1} (k ≤ n_flex + 1), optionally over time.
    x : array_like
        Positions from the hub [m].

    Returns
    -------
    numpy.ndarray, shape (len(x),) or (len(x), n_times)
        The slope relative to the hub [rad].
    """
    q = _modal_amplitudes(m, q)
    k = q.shape[0]
    rel = m.shape(x, derivative=1)[:k] - m.slope_at_hub()[:k, None]
    return rel.T @ q


def gauge_rate_row(m: Modes, x_m: float, n_flex: int, *, gain: float = 1.0) -> np.ndarray:
    """The C row of a gauge's rate: gain·[0, φ_0''(x), 0, φ_1''(x), …] (eqs 3.26–3.27, 3.74).

    ``gain`` converts curvature to the signal (e.g. d/2 for strain, k_s for volts, the gain
    chain's ``curvature_to_ad`` for AD units).

    Parameters
    ----------
    m : Modes
        From :func:`beamlab.modes`.
    x_m : float
        Gauge position from the hub [m], on the beam.
    n_flex : int
        Flexible modes in the state (1 … ``m.n_flex``).
    gain : float
        Curvature [1/m] to signal.

    Returns
    -------
    numpy.ndarray, shape (2 (n_flex + 1),)
        The row on the state [q_0, q̇_0, q_1, q̇_1, …] (eq. 3.15).
    """
    curv = _curvatures(m, x_m, n_flex)
    row = np.zeros(2 * (n_flex + 1))
    row[1::2] = gain * curv
    return row


def _curvatures(m: Modes, x_m: float, n_flex: int) -> np.ndarray:
    check_count("n_flex", n_flex, minimum=1, maximum=m.n_flex,
                rule=f"must be a whole number from 1 to {m.n_flex} (the modes computed)")
    L = m.params.length
    if not (isinstance(x_m, (int, float, np.floating)) and 0 <= x_m <= L):
        raise ValueError(f"x_m = {x_m!r} m: a gauge must lie on the beam, 0 to {L} m from "
                         "the hub")
    curv = m.shape([float(x_m)], derivative=2)[:n_flex + 1, 0].copy()
    curv[0] = 0.0          # the rigid mode has no curvature (eq. 3.28)
    return curv


def _default_gain(params: Testbed) -> float:
    from .plant import gain_chain
    try:
        return gain_chain(params).curvature_to_ad
    except ValueError:
        if params.strain_gauge_gain_v_m is not None:
            return params.strain_gauge_gain_v_m
        raise ValueError(f"testbed {params.name!r} has no strain-gauge gain: pass gain= "
                         "(e.g. its gauge_half_depth for strain)") from None


@dataclass(frozen=True, eq=False)
class GaugeSignPattern:
    """The products c_i·b_i of a gauge-rate C row with the input gains (modes 1…n).

    ``products[i − 1]`` is c_i·b_i for flexible mode i (in the units of ``gain`` per N·m per
    unit modal mass); ``relative[i − 1]`` is the same divided by |its value at the hub|, so +1
    at x = 0 for every mode and −1 where the curvature has turned over completely.
    """

    x_m: float
    products: np.ndarray
    relative: np.ndarray
    gain: float

    @property
    def modes(self) -> np.ndarray:
        return np.arange(1, len(self.products) + 1)

    @property
    def negative_modes(self) -> tuple[int, ...]:
        """The modes whose product is negative (each one can break positive realness)."""
        return tuple(int(i) for i in self.modes[self.products < 0])

    @property
    def positive(self) -> bool:
        """True when every c_i·b_i ≥ 0: positive real for any damping (eq. 4.13)."""
        return not self.negative_modes


def gauge_sign_pattern(m: Modes, x_m: float, n_flex: int, *,
                       gain: float | None = None) -> GaugeSignPattern:
    """c_i·b_i = gain·φ_i''(x)·b_i for the flexible modes 1…n of a gauge at ``x_m`` [m].

    The torque → gauge-rate transfer function is Σ c_ib_i s/(s² + 2ζ_iω_i s + ω_i²)
    (§3.7, Fig. 3.8), PR for every damping exactly when all products are ≥ 0 (eq. 4.13).

    Parameters
    ----------
    m : Modes
        From :func:`beamlab.modes` (unit modal mass, so b_i = φ_i'(0)/ρ > 0).
    x_m : float
        Gauge position from the hub [m].
    n_flex : int
        Flexible modes modelled.
    gain : float, optional
        Curvature to signal; default the thesis's chain in AD units (``curvature_to_ad`` of
        :func:`beamlab.gain_chain`, negative through k_s of eq. 3.60). The sign matters: the
        hub condition EI φ_i''(0) = −ω_i² I_h φ_i'(0) makes every φ_i''(0)·b_i negative, so
        the bridge's negative k_s is what makes a gauge at the hub positive real (a strain
        ε = (d/2)w'' with ``gain`` = d/2 > 0 is the negative of a PR signal there).

    Returns
    -------
    GaugeSignPattern
        The products c_i·b_i of modes 1…n_flex and their values relative to the hub's.

    Raises
    ------
    ValueError
        If ``gain`` is zero or not finite (and, from the checks, for a gauge off the beam or
        an ``n_flex`` outside 1 … ``m.n_flex``).
    """
    g = _default_gain(m.params) if gain is None else float(gain)
    if not math.isfinite(g) or g == 0:
        raise ValueError(f"gain = {gain!r}: must be a non-zero finite number")
    b = m.input_gain[1:n_flex + 1]
    curv = _curvatures(m, x_m, n_flex)[1:]
    hub = m.shape([0.0], derivative=2)[1:n_flex + 1, 0]
    products = g * curv * b
    return GaugeSignPattern(x_m=float(x_m), products=products,
                            relative=products / np.abs(g * hub * b), gain=g)


@dataclass(frozen=True, eq=False)
class GaugeLimit:
    """Where a gauge's C row first changes sign (for ``n_flex`` modes).

    ``x_m`` is the smallest x > 0 at which some φ_i''(x) (i ≤ n_flex) changes sign from its
    value at the hub, and ``mode`` that mode; ``first_zero_m[i − 1]`` is mode i's first
    curvature zero (``nan`` if it has none before the tip, where every φ_i'' vanishes).
    """

    x_m: float
    mode: int
    first_zero_m: np.ndarray


@persistent
def positive_real_limit(m: Modes, n_flex: int) -> GaugeLimit:
    """x*: the gauge position beyond which the sign pattern fails (thesis §3.7, item 5).

    For 0 ≤ x < x* every c_i·b_i has the sign it has at the hub, so the gauge's rate is PR
    (with the thesis's k_s) for any damping; just beyond x*, mode ``mode``'s product is
    negative. Each mode's first curvature zero is bracketed on a grid fine against its
    wavelength and refined with ``scipy.optimize.brentq``. The free tip, where every
    curvature vanishes (φ''(L) = 0), is not a sign change.

    Parameters
    ----------
    m : Modes
        From :func:`beamlab.modes`.
    n_flex : int
        Flexible modes considered (1 … ``m.n_flex``).

    Returns
    -------
    GaugeLimit
        x* [m] and the mode whose curvature changes sign there (``x_m`` = L and ``mode`` 0
        if none does before the tip), with every mode's first curvature zero [m].
    """
    check_count("n_flex", n_flex, minimum=1, maximum=m.n_flex)
    L = m.params.length
    # ≥ 40 points per half wavelength π/k of the highest mode.
    n_pts = max(2001, int(40 * m.kl[n_flex]) + 1)
    x = np.linspace(0.0, L, n_pts)[:-1]            # the tip itself is left out
    curv = m.shape(x, derivative=2)[1:n_flex + 1]
    flipped = np.signbit(curv[:, 1:]) != np.signbit(curv[:, :1])
    has = flipped.any(axis=1)
    zeros = np.full(n_flex, np.nan)
    if not has.any():
        return GaugeLimit(x_m=float(L), mode=0, first_zero_m=zeros)
    rows = np.nonzero(has)[0]
    j = np.argmax(flipped[rows], axis=1)          # first grid interval with a flip
    a, b = x[j], x[j + 1]
    # Every mode's bracket at once: 50 halvings of a grid step reach ~1e-18 m.
    sign0 = np.signbit(curv[rows, 0])
    for _ in range(50):
        mid = 0.5 * (a + b)
        same = np.signbit(m.shape(mid, derivative=2)[rows + 1, np.arange(rows.size)]) == sign0
        a, b = np.where(same, mid, a), np.where(same, b, mid)
    zeros[rows] = 0.5 * (a + b)
    k = int(np.nanargmin(zeros))
    # x* itself, polished with brentq on its own bracket (the mode found above).
    r = int(np.nonzero(rows == k)[0][0])
    lo, hi = x[j[r]], x[j[r] + 1]
    x_star = brentq(lambda s: float(m.shape([s], derivative=2)[k + 1, 0]), lo, hi, xtol=1e-13, rtol=1e-13)
    zeros[k] = x_star
    return GaugeLimit(x_m=float(x_star), mode=k + 1, first_zero_m=zeros)
