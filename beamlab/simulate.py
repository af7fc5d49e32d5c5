r"""The digital implementation of the controllers: sampled simulation of a 45° hub step
(thesis §5.1, with the A/D–D/A of eqs 3.63–3.66 and the conditioner filter of eq. 3.61).

§5 of the thesis: "The compensators and observers are converted to discrete form using the
bilinear Tustin transformation and a sampling frequency of 500 Hz … In each case reference
trajectories are applied in the form of open loop plant modal states." This module does
exactly that:

* :func:`discretise_controller` — the observer and the law :math:`u = r - (K_{pd} + C_{spr})
  \hat x` as one continuous state space, converted by ``control.c2d(method="tustin")``.
* :func:`simulate_steps` — a *true* plant with more flexible modes than the design model,
  integrated exactly between samples (zero-order hold on the D/A output:
  :math:`x_{k+1} = \Phi x_k + \Gamma u_k` with :math:`\Phi, \Gamma` from one
  ``scipy.linalg.expm`` of the augmented matrix), the discrete controller at :math:`f_s`,
  and between them the nonlinearities of :class:`SimulationOptions`: 12-bit A/D and D/A
  rounding, hub Coulomb friction, the strain-gauge conditioner's low pass, sensor noise —
  many cases in one pass; :func:`simulate_step` is its case of one.
* :func:`simulate_continuous_step` — the ideal continuous closed loop (no sampling), for the
  discrete-versus-continuous comparison (``control.forced_response``).
* :func:`ideal_law_row` — the law with the ideal observer of §5.1: the hub PD on the true
  plant's hub angle and rate (every mode), the SPR row on the design modes' states, the loop
  chapters 5–6 reproduce.
* :func:`damped_components` (the matrix pencil: each mode's decay rate, the same from any
  window) and :func:`half_count_time_s` for reading a step; the step metrics are
  :func:`beamlab.responses.step_metrics`'s.

Every simulation returns a :class:`beamlab.responses.TimeResponse` with the signals
``hub_angle_deg`` [deg], ``gauge0_ad`` [AD units, as the A/D reads it: after the conditioner
filter and rounding when those are on], ``tip_mm`` [mm] and ``command_ad`` [AD units, the D/A
command]; ``info`` ``step_deg`` (the commanded hub step [deg]), ``n_true`` (the true plant's
flexible modes) and ``sample_rate_hz``; ``states`` the true plant's modal states at each
sample (rows; hub-angle normalisation, AD units, as ``beamlab.plant(params, n_true,
units="ad", normalisation="hub_angle")``), for :func:`deflected_shape`.

The gains are the caller's (:class:`LoopGains`: the PD gains and the SPR row): this module
carries no design of its own (the thesis's is :func:`beamlab.thesis.controller_gains`).

The reference ("modal", the thesis's choice): the open-loop plant's modal state of a hub at
rest at the step angle is :math:`x_{ref} = [q_{0,ref}, 0, 0, \dots]` — the rigid-body mode
displaced so that the hub angle row reads the step, every rate and flexible amplitude zero.
It is an equilibrium of the open-loop plant (the rigid column of A is zero), and the law
:math:`u = K(x_{ref} - \hat x)`, i.e. :math:`r = K x_{ref}` held constant from t = 0, makes it
the closed loop's equilibrium too, whatever K (PD or PD + SPR). ``reference="hub"`` instead
feeds :math:`r = k_p\,\psi_{ref}` (the PD convention of :func:`beamlab.pd.pd_step_response`).

Timing convention: the sensors are read at :math:`t_k`, the command computed from them and
written to the D/A at the same :math:`t_k` (computation delay neglected, as the thesis's
simulations do), and held until :math:`t_{k+1}`.

Units: the plant is ``beamlab.plant(params, n, units="ad", normalisation="hub_angle")``, so the
controller works in AD units as the testbed's computer does; the results are returned as a
student reads them: hub angle [deg], gauge #0 [AD units], tip [mm], command [AD units].
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import control as ct
import numpy as np

from .cache import persistent
from .linsys import is_complex, zoh
from .observers import FullStateObserver, ReducedOrderObserver
from .params import Testbed, check_count, check_value
from .plant import gain_chain, plant
from .responses import TimeResponse
from .spr import feedback_gains

__all__ = ["AD_FULL_SCALE", "DA_LIMIT_AD", "SimulationOptions", "LoopGains",
           "controller_state_space", "controller_matrices",
           "discretise_controller", "ideal_law_row", "simulate_step",
           "simulate_continuous_step", "closed_loop_system", "deflected_shape",
           "sample_rate_sweep", "gauge0_frequency_response", "mode_peaks", "StepCase",
           "simulate_steps", "AD_FULL_SCALE", "CONDITIONER_FREQ_HZ",
           "CONDITIONER_DAMPING", "DampedComponent", "damped_components", "component_near",
           "DECAY_FROM_S", "half_count_time_s", "settles"]

#: Half the 12-bit range: the A/D and D/A read and write integers in [−2048, 2047] (eqs 3.63–3.66,
#: 2048 AD units per 10 V).
AD_FULL_SCALE = 2048
#: The largest command magnitude the D/A writes without clipping [AD units]: its range is
#: −2048 … 2047, so |u| ≤ 2047 is inside it on both sides.
DA_LIMIT_AD = AD_FULL_SCALE - 1
#: The conditioner's second-order low pass, ζ = 1 at 100 Hz (eq. 3.61, §3.4.5).
CONDITIONER_FREQ_HZ = 100.0
CONDITIONER_DAMPING = 1.0

SENSORS = ("hub_angle", "gauge0")

#: Where :func:`damped_components` starts reading a step's residual by default [s]: after the
#: manoeuvre (the hub is within 10 % of the step by about 1.2 s). Any later start gives the
#: same decay rates (the response after the step is a sum of damped exponentials).
DECAY_FROM_S = 1.0


@dataclass(frozen=True)
class SimulationOptions:
    """What lies between the digital controller and the beam in :func:`simulate_step`.

    Attributes
    ----------
    sample_rate_hz : float
        f_s [Hz]; the thesis's 500 Hz (§5).
    quantise : bool
        12-bit A/D and D/A (eqs 3.63–3.66): in controller units a count is one AD unit, so the
        sensors are rounded to integers and clipped to [−2048, 2047], and so is the command.
    coulomb_friction_nm : float
        Hub Coulomb friction torque τ_c [N·m]; 0 = off. Applied as a torque on the hub, i.e.
        through the plant's input column (a hub torque enters every mode as the motor's does),
        held over each sample, with the stick rule of :func:`simulate_step`.
    conditioner_filter : bool
        The gauge signal passes the conditioner's low pass ω_c²/(s + ω_c)², ω_c = 2π·100 rad/s
        (eq. 3.61, ζ = 1), integrated exactly with the plant.
    sensor_noise : float
        Standard deviation of white noise added to each sensor reading [AD units] (before
        rounding); 0 = off.
    seed : int
        Seed of the noise generator (``numpy.random.default_rng``).
    """

    sample_rate_hz: float = 500.0
    quantise: bool = False
    coulomb_friction_nm: float = 0.0
    conditioner_filter: bool = False
    sensor_noise: float = 0.0
    seed: int = 0

    def __post_init__(self):
        check_value("sample_rate_hz", self.sample_rate_hz, "positive", "Hz")
        check_value("coulomb_friction_nm", self.coulomb_friction_nm, "nonnegative", "N·m")
        check_value("sensor_noise", self.sensor_noise, "nonnegative", "AD units")


@dataclass(frozen=True, eq=False)
class LoopGains:
    r"""The gains of the two-loop law :math:`u = r - (p\,y_{hub} + d\,\dot y_{hub}) -
    C_{spr}\hat x_1` (eqs 4.25, 4.40), in controller (AD) units: the caller's design (the
    thesis's: :func:`beamlab.thesis.step_gains`).

    Attributes
    ----------
    kp : float
        The PD law's proportional gain p [AD per AD of hub angle] (Table 4.1's for the thesis).
    kd : float
        The PD law's rate gain d [AD per AD/s of hub rate, i.e. s].
    C_spr : array_like or None
        The SPR row on the design model's states (length 2(design_modes + 1), or the true
        plant's 2(n_true + 1)); None: the PD law alone.

    Raises
    ------
    ValueError
        If a gain is not finite or ``C_spr`` is not a finite row.
    """

    kp: float
    kd: float
    C_spr: np.ndarray | None = None

    def __post_init__(self):
        for name in ("kp", "kd"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) \
                    or not math.isfinite(v):
                raise ValueError(f"{name} = {v!r} (controller units): must be a finite number")
            object.__setattr__(self, name, float(v))
        if self.C_spr is not None:
            c = np.array(np.ravel(np.asarray(self.C_spr, dtype=float)))
            if c.size == 0 or not np.all(np.isfinite(c)):
                raise ValueError(f"C_spr has {c.size} entries, not all finite: need a finite "
                                 "row on the design states (AD units)")
            c.setflags(write=False)
            object.__setattr__(self, "C_spr", c)

    @property
    def label(self) -> str:
        """``"pd"`` or ``"pd_spr"`` (with an SPR row): the name the closed loop carries."""
        return "pd" if self.C_spr is None else "pd_spr"


# --- decay rates --------------------------------------------------------------------------------

@dataclass(frozen=True)
class DampedComponent:
    r"""One damped exponential :math:`c\,e^{\lambda t}` of a signal (a complex pair counted
    once): ``freq_hz`` = |λ|/2π, the natural frequency (as Table 4.2's f), ``damped_freq_hz``
    = Im λ/2π (0 for a real one), ``decay_rate_1_s`` = −Re λ, ``time_constant_s`` = −1/Re λ
    (the envelope's time constant, eq. 3.75; Table 4.2's τ), ``damping_ratio`` = −Re λ/|λ|,
    ``amplitude`` the envelope at ``t_ref_s`` (2|c| for a pair: its peak value; |c| for a
    real one), in the signal's unit."""

    freq_hz: float
    damped_freq_hz: float
    decay_rate_1_s: float
    time_constant_s: float
    damping_ratio: float
    amplitude: float
    t_ref_s: float

    def envelope(self, t_s) -> np.ndarray:
        """The envelope A e^{−(t − t_ref)/τ} at ``t_s`` [s], in the signal's unit.

        Parameters
        ----------
        t_s : array_like
            Times [s].

        Returns
        -------
        numpy.ndarray
        """
        t = np.asarray(t_s, float)
        return self.amplitude * np.exp(-self.decay_rate_1_s * (t - self.t_ref_s))


@persistent
def damped_components(response: TimeResponse, signal: str = "gauge0_ad", *,
                      t_from_s: float = DECAY_FROM_S, t_to_s: float | None = None,
                      every: int = 2, rel_tol: float = 1e-10) -> tuple[DampedComponent, ...]:
    r"""The damped exponentials a simulated step is made of, by the matrix-pencil method.

    After the step (a constant reference from t = 0) a *linear* loop's response is exactly a
    sum :math:`y_k = \sum_i c_i z_i^k` over the closed loop's poles, sampled
    (:math:`z_i = e^{\lambda_i T}`). The matrix pencil (Hua & Sarkar 1990) finds the
    :math:`z_i` from the samples: the Hankel matrix of :math:`y_k` has rank equal to the
    number of components; its leading right singular vectors V (singular values above
    ``rel_tol`` × the largest) give :math:`z_i` as the eigenvalues of
    :math:`V_1^+V_2` (V without its last and its first row), and least squares gives the
    :math:`c_i`. The decay rates are those of the sampled loop (:func:`beamlab.linsys.zoh` and the
    law at 500 Hz), so they differ from the continuous closed loop's poles by the sampling
    (a few % at mode 2).

    Unlike the amplitude left in a window, a decay rate is the same whichever window it is
    read from (a test checks it to 1e-6); the amplitudes are referred to ``t_from_s``. A
    nonlinear record (12-bit rounding, friction) is not such a sum, and the fit then means
    little: check it against the record (``DampedComponent.envelope``).

    Parameters
    ----------
    response : TimeResponse
        A simulated step (:func:`simulate_step`).
    signal : str
        The signal's name (``"gauge0_ad"``, ``"hub_angle_deg"``, ``"tip_mm"``,
        ``"command_ad"``).
    t_from_s, t_to_s : float, keyword-only
        The span read [s] (default from :data:`DECAY_FROM_S` to the end).
    every : int, keyword-only
        Use every ``every``-th sample (2: 250 Hz from 500 Hz, Nyquist 125 Hz, above the six
        modes of Table 3.1).
    rel_tol : float, keyword-only
        Relative singular-value threshold for the number of components.

    Returns
    -------
    tuple of DampedComponent
        Oscillating components (one per pair, Im λ > 0), then real ones, each group slowest
        decay first.

    Raises
    ------
    ValueError
        For a span outside the record or too short, a bad ``every`` or ``rel_tol``, or a
        signal that is not finite.
    """
    y = response.signal(signal)
    t = response.t_s
    t_to = t[-1] if t_to_s is None else float(t_to_s)
    check_count("every", every, minimum=1, rule="a whole number of samples ≥ 1")
    if not 0 < rel_tol < 1:
        raise ValueError(f"rel_tol = {rel_tol!r}: must lie in (0, 1)")
    if not (t[0] <= t_from_s < t_to <= t[-1]):
        raise ValueError(f"t_from_s = {t_from_s!r} s, t_to_s = {t_to_s!r} s: need a span "
                         f"inside the record [{t[0]:.3g}, {t[-1]:.3g}] s")
    sel = (t >= t_from_s - 1e-12) & (t <= t_to + 1e-12)
    tt, yy = t[sel][::every], np.asarray(y[sel][::every], float)
    if not np.all(np.isfinite(yy)):
        raise ValueError(f"signal = {signal!r}: the response is not finite (an unstable loop)")
    if yy.size < 40:
        raise ValueError(f"the span {t_from_s:g}–{t_to:g} s holds {yy.size} samples after "
                         "decimation: too few (need 40)")
    dt = float(tt[1] - tt[0])
    pencil = min(150, yy.size // 3)
    H = np.lib.stride_tricks.sliding_window_view(yy, pencil + 1)
    _, sv, Vh = np.linalg.svd(H, full_matrices=False)
    if sv[0] == 0:
        return ()
    m = int(np.sum(sv > rel_tol * sv[0]))
    V = Vh[:m].T
    z = np.linalg.eigvals(np.linalg.pinv(V[:-1]) @ V[1:]).astype(complex)
    lam = np.log(z) / dt
    Z = np.exp(np.outer(tt - tt[0], lam))
    c = np.linalg.lstsq(Z, yy.astype(complex), rcond=None)[0]
    out_osc, out_real = [], []
    for lk, ck, oscillating in zip(lam, c, is_complex(lam)):
        if oscillating:
            if lk.imag < 0:
                continue
            item = (lk, 2 * abs(ck))
            out_osc.append(item)
        else:
            out_real.append((complex(lk.real, 0.0), abs(ck)))

    def comp(lk, amp):
        rate = -lk.real
        return DampedComponent(freq_hz=float(abs(lk) / (2 * np.pi)),
                               damped_freq_hz=float(lk.imag / (2 * np.pi)),
                               decay_rate_1_s=float(rate),
                               time_constant_s=float(1 / rate) if rate != 0 else math.inf,
                               damping_ratio=float(rate / abs(lk)) if abs(lk) > 0 else math.nan,
                               amplitude=float(amp), t_ref_s=float(tt[0]))

    key = lambda item: item[0].real                 # noqa: E731  (slowest decay first)
    return tuple(comp(*i) for i in sorted(out_osc, key=key, reverse=True)) + \
        tuple(comp(*i) for i in sorted(out_real, key=key, reverse=True))


def component_near(components, freq_hz: float, *, rel_tol: float = 0.1) -> DampedComponent | None:
    """The oscillating component of :func:`damped_components` whose natural frequency is
    nearest ``freq_hz`` [Hz] (within ``rel_tol`` of it), or None.

    Parameters
    ----------
    components : sequence of DampedComponent
        From :func:`damped_components`.
    freq_hz : float
        The frequency looked for [Hz], positive.
    rel_tol : float, keyword-only
        How far (a fraction of ``freq_hz``) the nearest component may lie.

    Returns
    -------
    DampedComponent or None

    Raises
    ------
    ValueError
        If ``freq_hz`` is not positive and finite.
    """
    if not (math.isfinite(freq_hz) and freq_hz > 0):
        raise ValueError(f"freq_hz = {freq_hz!r} Hz: must be positive")
    osc = [c for c in components if c.damped_freq_hz > 0]
    if not osc:
        return None
    best = min(osc, key=lambda c: abs(c.freq_hz - freq_hz))
    return best if abs(best.freq_hz - freq_hz) <= rel_tol * freq_hz else None


def settles(response: TimeResponse, *, swing: float = 0.5) -> bool:
    """Whether a sampled step run settles: finite, and gauge #0 over the last second swings
    less than ``swing`` of its largest swing during the manoeuvre (the first 2 s) — no
    divergence, no sustained limit cycle. A stable loop's residual is a few AD units against
    a peak of about 1000 (chapter 8's rule).

    Parameters
    ----------
    response : TimeResponse
        A simulated step (signals ``gauge0_ad``, ``hub_angle_deg``).
    swing : float, keyword-only
        The largest late swing accepted, as a fraction of the early one.

    Returns
    -------
    bool
    """
    g, h, t = response.gauge0_ad, response.hub_angle_deg, response.t_s
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(h))):
        return False
    early = float(np.max(np.abs(g[t <= 2.0])))
    late = float(np.max(np.abs(g[t >= t[-1] - 1.0])))
    return bool(late <= swing * early)


def half_count_time_s(response: TimeResponse) -> float:
    """The last time [s] at which gauge #0 is half an A/D count or more away from its final
    value: after it, a 12-bit reading (rounded to whole counts, eqs 3.63–3.66) no longer
    changes.

    Parameters
    ----------
    response : TimeResponse
        A simulated step (:func:`simulate_step`), with the signal ``gauge0_ad``.

    Returns
    -------
    float
        The time [s]; 0 if gauge #0 never is half a count away from its final value, NaN if
        the record is not finite (a loop that diverges).
    """
    g = response.gauge0_ad
    if not np.all(np.isfinite(g)):
        return math.nan
    away = np.nonzero(np.abs(g - g[-1]) >= 0.5)[0]
    return float(response.t_s[away[-1]]) if away.size else 0.0


# --- the controller ---------------------------------------------------------------------------

def _check_observer(observer):
    if not isinstance(observer, (FullStateObserver, ReducedOrderObserver)):
        raise ValueError(f"observer = {type(observer).__name__}: pass the result of "
                         "place_observer, lqe_observer or reduced_order_observer (or None for "
                         "the ideal observer of §5.1 in simulate_step)")


def _gain_row(observer, K, C_spr) -> np.ndarray:
    n1 = observer.design.nstates
    k = np.ravel(np.asarray(K, dtype=float))
    if C_spr is not None:
        c = np.ravel(np.asarray(C_spr, dtype=float))
        if c.size < n1:
            raise ValueError(f"C_spr has {c.size} entries; the design model has {n1} states")
        k = k + c[:n1]
    if k.size != n1:
        raise ValueError(f"K has {k.size} entries; the design model has {n1} states")
    return k



def controller_state_space(observer, K, C_spr=None) -> ct.StateSpace:
    r"""The continuous compensator: observer + law :math:`u = r - (K_{pd} + C_{spr})\hat x`
    (eqs 4.46–4.50, 4.67–4.70), inputs ``[reference, *sensors]``, output ``command``.

    With the observer :math:`\dot w = A_o w + B_u u + B_y y`, :math:`\hat x = C_o w + D_y y`
    and :math:`u = r - K\hat x` substituted:
    :math:`\dot w = (A_o - B_uKC_o)w + B_u r + (B_y - B_uKD_y)y`,
    :math:`u = -KC_o w + r - KD_y y`.

    Parameters
    ----------
    observer : FullStateObserver or ReducedOrderObserver
        The observer (:mod:`beamlab.observers`) of the design model.
    K : array_like
        The PD row on the design model's states (AD units).
    C_spr : array_like, optional
        The SPR row on the design model's states (at least as long; None: PD alone).

    Returns
    -------
    control.StateSpace
        Named inputs ``reference`` and the observer's sensors, output ``command``.

    Raises
    ------
    ValueError
        For something that is not an observer of :mod:`beamlab.observers`, or rows of
        another length than the design model's states.
    """
    A, B, C, D, sensors = controller_matrices(observer, K, C_spr)
    return ct.ss(A, B, C, D, states=list(observer.sys.state_labels),
                 inputs=["reference"] + sensors, outputs=["command"], name="compensator")


def controller_matrices(observer, K, C_spr=None) -> tuple:
    """The matrices of :func:`controller_state_space` as plain arrays, and the sensors it
    reads (no state-space object: for a caller that rebuilds the compensator on every move of
    a control).

    Parameters
    ----------
    observer : FullStateObserver or ReducedOrderObserver
        The observer (:mod:`beamlab.observers`) of the design model.
    K : array_like
        The PD row on the design model's states (AD units).
    C_spr : array_like, optional
        The SPR row on the design model's states (None: PD alone).

    Returns
    -------
    A, B, C, D : numpy.ndarray
        The compensator, inputs ``[reference, *sensors]``, output the command.
    sensors : list of str
        The observer's sensors, in the order of B's and D's columns after the first.

    Raises
    ------
    ValueError
        As :func:`controller_state_space`.
    """
    _check_observer(observer)
    k = _gain_row(observer, K, C_spr)[None, :]
    o = observer.sys
    Ao, Bo, Co, Do = (np.asarray(m, float) for m in (o.A, o.B, o.C, o.D))
    Bu, By, Du, Dy = Bo[:, :1], Bo[:, 1:], Do[:, :1], Do[:, 1:]
    if np.any(Du != 0):
        raise ValueError("the observer's x̂ depends directly on u: not an observer of "
                         "beamlab.observers")
    A = Ao - Bu @ k @ Co
    B = np.hstack([Bu, By - Bu @ k @ Dy])
    C = -k @ Co
    D = np.hstack([np.ones((1, 1)), -k @ Dy])
    return A, B, C, D, list(observer.design.output_labels)


def discretise_controller(observer, K, C_spr=None, *, fs: float) -> ct.StateSpace:
    """The compensator of :func:`controller_state_space` in discrete form by the bilinear
    Tustin transformation at ``fs`` [Hz] (thesis §5: Tustin, 500 Hz), ``control.c2d``.

    Parameters
    ----------
    observer : FullStateObserver or ReducedOrderObserver
    K : array_like
        The PD row on the design model's states.
    C_spr : array_like, optional
        The SPR row on the design model's states.
    fs : float, keyword-only
        The sample rate [Hz].

    Returns
    -------
    control.StateSpace
        Discrete (``dt`` = 1/fs), with the inputs and output of :func:`controller_state_space`.

    Raises
    ------
    ValueError
        For a sample rate that is not positive (and as :func:`controller_state_space`).
    """
    check_value("fs", fs, "positive", "Hz")
    return ct.c2d(controller_state_space(observer, K, C_spr), 1.0 / fs, method="tustin")


def ideal_law_row(params: Testbed, *, n_true: int, design_modes: int,
                  gains: LoopGains) -> np.ndarray:
    r"""The ideal-observer law's feedback row on the true plant's states (§5.1, eqs 4.25, 4.40).

    The law is :math:`u = r - (p\,y_{hub} + d\,\dot y_{hub}) - C_{spr}x_1`: the hub PD acts on
    the hub angle and rate as the potentiometer measures them — the hub-angle and hub-rate rows
    of the *true* plant, every flexible mode of it included (eq. 4.25 on the full plant,
    :math:`p\,B_{shift}^T + d\,B^T`, :func:`beamlab.spr.feedback_gains`) — and the SPR row on
    the states of the design model's modes :math:`x_1` (zero on the modes it leaves out). This
    is the loop whose poles chapter 5 (Table 4.2's PD column,
    :func:`beamlab.pd.pd_closed_loop`) and chapter 6 (the PD + SPR column,
    :func:`beamlab.spr.spr_closed_loop`) reproduce.

    Parameters
    ----------
    params : Testbed
    n_true : int, keyword-only
        Flexible modes of the true plant.
    design_modes : int, keyword-only
        Flexible modes of the design model (the SPR row's states), 1 ≤ design_modes ≤ n_true.
    gains : LoopGains, keyword-only
        The PD gains and the SPR row (of the design model's length 2(design_modes + 1) or the
        true plant's 2(n_true + 1)).

    Returns
    -------
    numpy.ndarray
        The row :math:`K_x`, length 2(n_true + 1), so that u = r − K_x x.

    Raises
    ------
    ValueError
        For inconsistent mode counts, gains that are not a :class:`LoopGains` or an SPR row of
        another length.
    """
    return _ideal_row(params, n_true, design_modes, gains)


def _check_gains(gains) -> None:
    if not isinstance(gains, LoopGains):
        raise ValueError(f"gains = {type(gains).__name__}: pass a LoopGains (the thesis's: "
                         "beamlab.thesis.step_gains)")


def _ideal_row(params, n_true, design_modes, gains) -> np.ndarray:
    """The row of :func:`ideal_law_row`."""
    _check_modes(n_true, design_modes)
    _check_gains(gains)
    n1, n = 2 * (design_modes + 1), 2 * (int(n_true) + 1)
    row = feedback_gains(_ad_plant(params, int(n_true)), gains.kp, gains.kd)
    if gains.C_spr is not None:
        c = gains.C_spr
        if c.size not in (n1, n):
            raise ValueError(f"C_spr has {c.size} entries; the design model has {n1} states "
                             f"and the true plant {n}")
        c = c if c.size == n else c[:n1]
        row = row + np.r_[c, np.zeros(n - c.size)]
    return row


@lru_cache(maxsize=64)
def _ad_plant(params: Testbed, n: int, outputs: tuple | None = None) -> ct.StateSpace:
    """``plant(params, n, units="ad", normalisation="hub_angle"[, outputs])``, built once
    (a plant costs about 1 ms, most of it python-control's signal names; a judged design
    built eight); its matrices read-only."""
    kw = {} if outputs is None else {"outputs": list(outputs)}
    sys = plant(params, n, units="ad", normalisation="hub_angle", **kw)
    for m in (sys.A, sys.B, sys.C, sys.D):
        m.setflags(write=False)
    return sys


def _law(params, n_true, design_modes, gains):
    """(K, C_spr, K_x): the design model's PD row and SPR row, which an observer's
    compensator uses, and the ideal-observer row on the true plant's states
    (:func:`ideal_law_row`)."""
    Kx = _ideal_row(params, n_true, design_modes, gains)
    model = _ad_plant(params, int(design_modes))
    return feedback_gains(model, gains.kp, gains.kd), gains.C_spr, Kx


def _sampled_controller(observer, K, C_spr, fs):
    """The Tustin compensator's matrices and the sensors it reads (which must be among
    :data:`SENSORS`, the ones the simulations provide)."""
    ctrl = discretise_controller(observer, K, C_spr, fs=fs)
    sensors = list(ctrl.input_labels[1:])
    unknown = [s for s in sensors if s not in SENSORS]
    if unknown:
        raise ValueError(f"the observer reads {unknown}; the simulation provides "
                         f"{', '.join(SENSORS)}")
    Ad, Bd, Cd, Dd = (np.asarray(m, float) for m in (ctrl.A, ctrl.B, ctrl.C, ctrl.D))
    return Ad, Bd, Cd, Dd, sensors


# --- the simulation ---------------------------------------------------------------------------

def _check_modes(n_true, design_modes) -> None:
    try:
        check_count("n_true", n_true, minimum=1)
        check_count("design_modes", design_modes, minimum=1, maximum=n_true)
    except ValueError:
        raise ValueError(f"n_true = {n_true!r}, design_modes = {design_modes!r}: need whole "
                         "numbers with 1 ≤ design_modes ≤ n_true") from None


def _check_step(step_deg, duration_s) -> None:
    for name, v, unit in (("step_deg", step_deg, "deg"), ("duration_s", duration_s, "s")):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) \
                or not math.isfinite(v):
            raise ValueError(f"{name} = {v!r} {unit}: must be a finite number")
    if not duration_s > 0:
        raise ValueError(f"duration_s = {duration_s!r} s: must be positive")


def _true_plant(params, n_true, design_modes, conditioner: bool):
    _check_modes(n_true, design_modes)
    sys = _ad_plant(params, int(n_true), ("hub_angle", "hub_rate", "gauge0", "tip"))
    A, B, C = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C))
    if conditioner:
        # Two filter states driven by the gauge row: f'' + 2ζω f' + ω² f = ω² gauge.
        w = 2 * np.pi * CONDITIONER_FREQ_HZ
        n = A.shape[0]
        Af = np.array([[0.0, 1.0], [-w**2, -2 * CONDITIONER_DAMPING * w]])
        A = np.block([[A, np.zeros((n, 2))], [np.zeros((2, n)), Af]])
        A[n + 1, :n] = w**2 * C[2]
        B = np.vstack([B, np.zeros((2, 1))])
        C = np.hstack([C, np.zeros((4, 2))])
        C[2] = 0.0
        C[2, n] = 1.0
    return sys, A, B, C


def _reference(sys, Kx, step_ad: float, reference: str, gains: LoopGains) -> float:
    if reference == "modal":
        # x_ref: the rigid-body modal amplitude that makes the hub read the step (§5: "open
        # loop plant modal states"); r = K x_ref.
        c_hub = np.asarray(sys.C)[0]
        return float(Kx[0] * step_ad / c_hub[0])
    if reference == "hub":
        return float(gains.kp * step_ad)
    raise ValueError(f"reference = {reference!r}: choose 'modal' or 'hub'")


def _step_response(t, hub_ad, gauge_ad, tip_m, command_ad, *, chain, step_deg, n_true,
                   sample_rate_hz, states=None) -> TimeResponse:
    """The simulations' one result: AD and metres converted to what a student reads."""
    to_deg = 180.0 / math.pi / chain.angle_to_ad
    return TimeResponse(t, {"hub_angle_deg": hub_ad * to_deg, "gauge0_ad": gauge_ad,
                            "tip_mm": tip_m * 1e3, "command_ad": command_ad},
                        states=states, info={"step_deg": float(step_deg), "n_true": int(n_true),
                                             "sample_rate_hz": float(sample_rate_hz)})


@dataclass(frozen=True)
class StepCase:
    """One simulation of :func:`simulate_steps`: what may differ from case to case.

    Attributes
    ----------
    n_true : int
        Flexible modes of the true plant (≥ ``design_modes``; ≤ 6, the measured dampings).
    design_modes : int
        Flexible modes of the design model (the observer's and the SPR row's).
    gains : LoopGains
        The law's gains (the thesis's: :func:`beamlab.thesis.step_gains`).
    observer : FullStateObserver, ReducedOrderObserver or None
        ``None``: the ideal observer of §5.1 (see :func:`simulate_step`).
    options : SimulationOptions
        The hardware between the controller and the beam.
    """

    n_true: int
    design_modes: int
    gains: LoopGains
    observer: object = None
    options: SimulationOptions = SimulationOptions()


def simulate_step(params: Testbed, *, n_true: int, design_modes: int, gains: LoopGains,
                  observer=None, options: SimulationOptions = SimulationOptions(),
                  step_deg: float = 45.0, duration_s: float = 6.0,
                  reference: str = "modal") -> TimeResponse:
    r"""A hub step of the sampled loop (thesis §5.1, Fig. 5.2): true plant, D/A, A/D, digital
    compensator — :func:`simulate_steps` for one case, with the modal states kept.

    Parameters
    ----------
    params : Testbed
    n_true : int, keyword-only
        Flexible modes of the true plant (≥ ``design_modes``; ≤ 6, the measured dampings).
    design_modes : int, keyword-only
        Flexible modes of the design model (the observer's; the thesis: 3).
    gains : LoopGains, keyword-only
        The law's gains (the thesis's: :func:`beamlab.thesis.step_gains`).
    observer : FullStateObserver, ReducedOrderObserver or None, keyword-only
        ``None``: the ideal observer of §5.1 — the law of :func:`ideal_law_row`: the PD on
        the true plant's hub angle and rate (every mode), the SPR row on the true design-mode
        states x_1 (no estimator, still sampled and held; the A/D rounding and noise then
        reach only the returned gauge reading, not the law; the D/A rounding still applies).
    options : SimulationOptions, keyword-only
    step_deg : float, keyword-only
        The hub step [deg] (the thesis: 45°).
    duration_s : float, keyword-only
        Length [s].
    reference : {"modal", "hub"}, keyword-only
        See the module notes (the thesis's "modal" is the default).

    Returns
    -------
    TimeResponse
        Signals ``hub_angle_deg``, ``gauge0_ad``, ``tip_mm``, ``command_ad``; info
        ``step_deg``, ``n_true``, ``sample_rate_hz``; the true plant's modal states.

    Raises
    ------
    ValueError
        For options that are not a :class:`SimulationOptions`, a step or duration that is not
        finite (or a duration not positive), inconsistent mode counts, gains that are not a
        :class:`LoopGains`, an unknown reference or an observer the loop cannot use.

    Notes
    -----
    Each sample k: the sensors (hub angle; gauge #0, through the conditioner filter if on) are
    read, noise added, rounded and clipped if quantising; the discrete compensator gives the
    command, rounded and clipped if quantising; the command and the friction torque are held
    over [t_k, t_{k+1}) and the plant is advanced exactly (:func:`beamlab.linsys.zoh`).

    Friction rule (stated, a Karnopp-type stick–slip on the rigid-body mode, evaluated per
    sample): let ω be the rigid-body modal rate q̇_0 and Δω = b_0 u_c T the rate change one
    sample of full Coulomb torque gives it (u_c = τ_c / (k_da k_a k_m) the torque in command
    units). If |ω| ≤ Δω and the motor torque is within τ_c, the hub *sticks*: friction cancels
    the motor torque (no torque on the beam) and q̇_0 is set to zero; otherwise it *slips*:
    friction −τ_c·sign(ω) (sign of the motor torque if ω = 0). One level serves as static
    and dynamic threshold. The flexible modes ring on freely while the rigid mode is stuck —
    an approximation of a clamped hub.
    """
    if not isinstance(options, SimulationOptions):
        raise ValueError(f"options = {type(options).__name__}: pass a SimulationOptions")
    case = StepCase(n_true=n_true, design_modes=design_modes, gains=gains, observer=observer,
                    options=options)
    return simulate_steps(params, [case], step_deg=step_deg, duration_s=duration_s,
                          reference=reference, keep_states=True)[0]


def simulate_steps(params: Testbed, cases, *, step_deg: float = 45.0, duration_s: float = 6.0,
                   reference: str = "modal", keep_states: bool = False,
                   fused: bool = False) -> list[TimeResponse]:
    """The sampled loop of :func:`simulate_step` for many cases in lockstep: one pass over
    the samples for all of them.

    A sampled loop with quantisation or friction has to be stepped sample by sample in
    Python — the rounding and the stick rule act between samples, so no linear solver
    (``control.forced_response`` of the discrete loop) does it — and one 6 s step at 500 Hz
    costs 20–180 ms that way with numpy calls on its scalars, too slow for an explorer that
    shows any of 64 settings. Here every case's plant, compensator and nonlinearity
    parameters are padded to common sizes and stacked, so each sample is a handful of batched
    ``numpy.matmul`` calls for all cases: 128 cases cost about as much as a few single runs.
    A case of one (:func:`simulate_step`) drops the batch axis and does the rounding and the
    stick rule on Python floats (the same operations, so the same numbers bit for bit).

    ``fused=True`` instead runs each case with plant and compensator in one state vector, two
    small products a sample (one for a linear case): about 15 ms and 4 ms for a 6 s step at
    500 Hz, against 60–200 ms. The sums are grouped otherwise, so the numbers agree with the
    default's to round-off (≈ 1e-14 of each signal's range; ``tests/test_simulate.py``
    compares both with a plain transcription of the rules), not bit for bit: the default
    keeps the grouping every chapter and the ledger were computed with.

    Parameters
    ----------
    params : Testbed
    cases : sequence of StepCase
        The cases; all must share the sample rate.
    step_deg : float, keyword-only
        The hub step [deg].
    duration_s : float, keyword-only
        Length [s].
    reference : {"modal", "hub"}, keyword-only
        See the module notes.
    keep_states : bool, keyword-only
        Keep each case's modal states (for :func:`deflected_shape`; 3001 × 2(n_true + 1)
        numbers a case at 500 Hz for 6 s).
    fused : bool, keyword-only
        Run each case with the fused loop (see above): faster for a few cases, the same
        numbers to round-off.

    Returns
    -------
    list of TimeResponse
        One per case, in order, as :func:`simulate_step`'s (``states`` None unless
        ``keep_states``).

    Raises
    ------
    ValueError
        For an empty or mistyped sequence of cases, cases at different sample rates, a step
        or duration that is not finite (or a duration not positive), and as
        :func:`simulate_step`.
    """
    cases = list(cases)
    if not cases or not all(isinstance(c, StepCase) for c in cases):
        raise ValueError("cases: give a non-empty sequence of StepCase")
    rates = {c.options.sample_rate_hz for c in cases}
    if len(rates) != 1:
        raise ValueError(f"cases: all must share one sample_rate_hz (got {sorted(rates)} Hz)")
    _check_step(step_deg, duration_s)
    fs = rates.pop()
    dt = 1.0 / fs
    n_steps = int(round(duration_s * fs)) + 1
    chain = gain_chain(params)
    step_ad = math.radians(step_deg) * chain.angle_to_ad
    lim_lo, lim_hi = -AD_FULL_SCALE, AD_FULL_SCALE - 1

    parts = []
    for c in cases:
        if c.observer is not None:
            _check_observer(c.observer)
        sys, A, B, C = _true_plant(params, c.n_true, c.design_modes, c.options.conditioner_filter)
        K, C_spr, Kx = _law(params, c.n_true, c.design_modes, c.gains)
        Phi, Gam = zoh(A, B, dt)
        part = dict(Phi=Phi, gam=Gam[:, 0], C=C,
                    r=_reference(sys, Kx, step_ad, reference, c.gains),
                    Kx=np.r_[Kx, np.zeros(A.shape[0] - Kx.size)], ideal=c.observer is None,
                    u_c=c.options.coulomb_friction_nm / chain.command_to_torque,
                    b0=abs(B[1, 0]), quant=c.options.quantise, noise=c.options.sensor_noise,
                    seed=c.options.seed, nx_plant=sys.nstates, dt=dt)
        if c.observer is not None:
            Ad, Bd, Cd, Dd, sensors = _sampled_controller(c.observer, K, C_spr, fs)
            # Inputs reordered to [r, hub_angle, gauge0]; a sensor it does not read gets zeros.
            cols = [0] + [1 + SENSORS.index(s) for s in sensors]
            Bfull, Dfull = np.zeros((Ad.shape[0], 3)), np.zeros((1, 3))
            Bfull[:, cols], Dfull[:, cols] = Bd, Dd[:1]
            part.update(Ad=Ad, Bd=Bfull, Cd=Cd[0], Dd=Dfull[0])
        parts.append(part)

    nb = len(parts)
    t = np.arange(n_steps) * dt
    if fused or nb == 1:
        out = []
        run = _run_fused if fused else _run_single
        for c, p in zip(cases, parts):
            with np.errstate(over="ignore", invalid="ignore"):   # an unstable case overflows
                hub, gauge, tip, command, states = run(p, n_steps, keep_states)
            out.append(_step_response(t, hub, gauge, tip, command, chain=chain,
                                      step_deg=step_deg, n_true=c.n_true, sample_rate_hz=fs,
                                      states=states))
        return out
    nx = max(p["Phi"].shape[0] for p in parts)
    nw = max([p["Ad"].shape[0] for p in parts if "Ad" in p] or [1])
    Phi = np.zeros((nb, nx, nx))
    gam, Kx, Cm = np.zeros((nb, nx)), np.zeros((nb, nx)), np.zeros((nb, 4, nx))
    Ad, Bd, Cd, Dd = (np.zeros((nb, nw, nw)), np.zeros((nb, nw, 3)), np.zeros((nb, nw)),
                      np.zeros((nb, 3)))
    for b, p in enumerate(parts):
        n = p["Phi"].shape[0]
        Phi[b, :n, :n], gam[b, :n], Kx[b, :n], Cm[b, :, :n] = p["Phi"], p["gam"], p["Kx"], p["C"]
        if "Ad" in p:
            m = p["Ad"].shape[0]
            Ad[b, :m, :m], Bd[b, :m], Cd[b, :m], Dd[b] = p["Ad"], p["Bd"], p["Cd"], p["Dd"]
    r = np.array([p["r"] for p in parts])
    ideal = np.array([p["ideal"] for p in parts])
    quant = np.array([p["quant"] for p in parts])
    u_c = np.array([p["u_c"] for p in parts])
    dw = np.array([p["b0"] for p in parts]) * u_c * dt
    noise = np.zeros((nb, n_steps, 2))
    for b, p in enumerate(parts):
        if p["noise"]:
            rng = np.random.default_rng(p["seed"])
            noise[b] = rng.normal(0.0, p["noise"], (n_steps, 2))

    x, w = np.zeros((nb, nx)), np.zeros((nb, nw))
    out = np.empty((n_steps, nb, 4))
    cmd = np.empty((n_steps, nb))
    read = np.empty((n_steps, nb, 2))
    states = np.empty((n_steps, nb, nx)) if keep_states else None
    # What no case of the batch has is skipped (the same numbers, fewer numpy calls a sample).
    any_noise, any_quant, any_friction = bool(noise.any()), bool(quant.any()), bool(np.any(u_c > 0))
    any_ideal, any_observer = bool(ideal.any()), not bool(ideal.all())
    all_quant, all_friction = bool(quant.all()), bool(np.all(u_c > 0))
    def mv(M, v):
        return np.matmul(M, v[:, :, None])[:, :, 0]

    def dot(a, b):
        return np.einsum("bi,bi->b", a, b)
    with np.errstate(over="ignore", invalid="ignore"):     # an unstable case may overflow
        for k in range(n_steps):
            y = mv(Cm, x)
            out[k] = y
            if keep_states:
                states[k] = x
            meas = y[..., [0, 2]]
            if any_noise:
                meas = meas + noise[..., k, :]
            if any_quant:
                rounded = np.clip(np.round(meas), lim_lo, lim_hi)
                meas = rounded if all_quant else np.where(quant[..., None], rounded, meas)
            read[k] = meas
            if any_ideal:
                u = r - dot(Kx, x)
            if any_observer:
                yin = np.concatenate([r[..., None], meas], axis=-1)
                u_obs = dot(Cd, w) + dot(Dd, yin)
                w = mv(Ad, w) + mv(Bd, yin)
                u = np.where(ideal, u, u_obs) if any_ideal else u_obs
            if any_quant:
                rounded = np.clip(np.round(u), lim_lo, lim_hi)
                u = rounded if all_quant else np.where(quant, rounded, u)
            cmd[k] = u
            u_eff = u
            if any_friction:
                rate = x[..., 1]
                stick = (u_c > 0) & (np.abs(rate) <= dw) & (np.abs(u) <= u_c)
                s = np.where(rate != 0, np.sign(rate), np.sign(u))
                u_eff = np.where(stick, 0.0, u - u_c * s)
                if not all_friction:
                    u_eff = np.where(u_c > 0, u_eff, u)
                x[..., 1] = np.where(stick, 0.0, rate)
            x = mv(Phi, x) + gam * u_eff[..., None]

    return [_step_response(t, out[:, b, 0], read[:, b, 1], out[:, b, 3], cmd[:, b], chain=chain,
                           step_deg=step_deg, n_true=cases[b].n_true, sample_rate_hz=fs,
                           states=None if states is None
                           else states[:, b, :parts[b]["nx_plant"]])
            for b in range(nb)]


def _quantised(v: float, lo: float, hi: float) -> float:
    """``np.clip(np.round(v), lo, hi)`` on a Python float (rounding half to even, as numpy;
    NaN stays NaN)."""
    if v >= hi:
        return hi
    if v <= lo:
        return lo
    return v if v != v else float(round(v))


def _run_single(p: dict, n_steps: int, keep_states: bool) -> tuple:
    """A case of one of :func:`simulate_steps`'s loop: the batched loop's operations on
    one case, in the same order (the same matrix–vector products, so the same numbers bit
    for bit), with its rounding, clipping and stick rule on Python floats instead of numpy
    calls on 0-d arrays (a third of the time).

    Returns
    -------
    tuple
        As :func:`_run_fused`.
    """
    # C-contiguous copies, as the batched loop's padded stacks (the same BLAS kernels)
    Phi, gam, Cm, Kx = (np.array(p[k], dtype=float, order="C") for k in ("Phi", "gam", "C", "Kx"))
    ideal = bool(p["ideal"])
    r = float(p["r"])
    quant = bool(p["quant"])
    u_c = float(p["u_c"])
    dw = float(p["b0"]) * u_c * p["dt"]
    lo, hi = float(-AD_FULL_SCALE), float(AD_FULL_SCALE - 1)
    noise = (np.random.default_rng(p["seed"]).normal(0.0, p["noise"], (n_steps, 2)).tolist()
             if p["noise"] else None)
    if not ideal:
        Ad, Bd, Cd, Dd = (np.array(p[k], dtype=float, order="C") for k in ("Ad", "Bd", "Cd", "Dd"))
        w = np.zeros(Ad.shape[0])
    x = np.zeros(Phi.shape[0])
    ys, xs, reads, cmds = [], [], [], []
    friction = u_c > 0
    for k in range(n_steps):
        y = Cm @ x
        ys.append(y)
        xs.append(x)
        m_hub, _, m_gauge, _ = y.tolist()
        if noise is not None:
            m_hub += noise[k][0]
            m_gauge += noise[k][1]
        if quant:
            m_hub, m_gauge = _quantised(m_hub, lo, hi), _quantised(m_gauge, lo, hi)
        reads.append(m_gauge)
        if ideal:
            u = r - float(Kx @ x)
        else:
            yin = np.array((r, m_hub, m_gauge))
            u = float(Cd @ w) + float(Dd @ yin)
            w = Ad @ w + Bd @ yin
        if quant:
            u = _quantised(u, lo, hi)
        cmds.append(u)
        u_eff = u
        if friction:
            rate = float(x[1])
            if abs(rate) <= dw and abs(u) <= u_c:
                u_eff = 0.0
                x = x.copy()                        # the state as read stays in the record
                x[1] = 0.0
            else:
                v = rate if rate != 0 else u
                u_eff = u - u_c * (1.0 if v > 0 else -1.0 if v < 0 else v)
        x = Phi @ x + gam * u_eff
    y = np.array(ys)
    states = np.array(xs)[:, :p["nx_plant"]] if keep_states else None
    return y[:, 0], np.array(reads), y[:, 3], np.array(cmds), states


def _run_fused(p: dict, n_steps: int, keep_states: bool) -> tuple:
    """One case of :func:`simulate_steps`'s loop (``p`` one of its ``parts``), the same
    sample by sample rules with the state of plant and compensator in one vector z.

    What a sample reads is s = P z (the four outputs, the law's linear part, the rigid-body
    rate); the rounding, clipping and the stick rule act on Python floats; the next state is
    ``z' = F [z; 1; m_hub; m_gauge; u_eff]`` (F holds Φ, Γ, the compensator's A_d and B_d,
    and B_d's reference column times r). One product a sample, with [F; P F], gives the next
    z and its s at once. A case without a nonlinearity (no rounding, friction or noise) folds
    the measurements and the law into F: z' = M [z; 1]. The numbers are those of the
    default loop to round-off (the sums are grouped otherwise); ``tests/test_simulate.py``
    compares both with a plain transcription of the rules.

    Returns
    -------
    tuple
        hub [AD], gauge #0 as read [AD], tip [m], command [AD] (arrays, one value a
        sample) and the plant's states (rows, or None unless ``keep_states``).
    """
    Phi, gam, Cm, Kx = p["Phi"], p["gam"], p["C"], p["Kx"]
    nx = Phi.shape[0]
    ideal = bool(p["ideal"])
    nw = 0 if ideal else p["Ad"].shape[0]
    nz = nx + nw
    r = float(p["r"])
    quant = bool(p["quant"])
    u_c = float(p["u_c"])
    dw = float(p["b0"]) * u_c * p["dt"]
    noise_sd = float(p["noise"])
    lo, hi = float(-AD_FULL_SCALE), float(AD_FULL_SCALE - 1)
    # P: rows hub, hub rate, gauge #0, tip (the plant's outputs), the law's linear part
    # (K_x·x for the ideal law, C_d·w for a compensator), the rigid-body rate q̇_0.
    P = np.zeros((6, nz + 4))
    P[:4, :nx] = Cm
    if ideal:
        P[4, :nx] = Kx
    else:
        P[4, nx:nz] = p["Cd"]
        dd_r, dd_hub, dd_gauge = (float(v) for v in p["Dd"])
        dd_r *= r
    P[5, 1] = 1.0
    # F: z' from [z; 1; m_hub; m_gauge; u_eff].
    F = np.zeros((nz, nz + 4))
    F[:nx, :nx] = Phi
    F[:nx, nz + 3] = gam
    if not ideal:
        Bd = p["Bd"]
        F[nx:, nx:nz] = p["Ad"]
        F[nx:, nz] = Bd[:, 0] * r
        F[nx:, nz + 1] = Bd[:, 1]
        F[nx:, nz + 2] = Bd[:, 2]
    if not (quant or u_c > 0 or noise_sd):
        # Linear: m = (P_hub, P_gauge) z, u = r − P_law z or P_law z + D_d [r, m]; so
        # z' = M [z; 1] with M = F ∘ (z, 1, m, u), and the outputs follow after the loop.
        Lin = np.zeros((nz + 4, nz + 4))
        Lin[:nz, :nz] = np.eye(nz)
        Lin[nz, nz] = 1.0
        Lin[nz + 1], Lin[nz + 2] = P[0], P[2]
        if ideal:
            Lin[nz + 3] = -P[4]
            Lin[nz + 3, nz] = r
        else:
            Lin[nz + 3] = P[4] + dd_hub * P[0] + dd_gauge * P[2]
            Lin[nz + 3, nz] = dd_r
        M = np.zeros((nz + 1, nz + 1))
        M[:nz] = (F @ Lin)[:, :nz + 1]
        M[nz, nz] = 1.0
        Za = np.zeros((n_steps, nz + 1))
        Za[:, nz] = 1.0
        dot = np.dot
        for k in range(n_steps - 1):
            dot(M, Za[k], out=Za[k + 1])
        y = Za @ P[:4, :nz + 1].T
        u = Za @ Lin[nz + 3, :nz + 1]
        states = np.array(Za[:, :p["nx_plant"]]) if keep_states else None
        return y[:, 0], y[:, 2], y[:, 3], u, states
    noise = (np.random.default_rng(p["seed"]).normal(0.0, noise_sd, (n_steps, 2)).tolist()
             if noise_sd else None)
    # Each row of W: [z, s, 1, m_hub, m_gauge, u_eff], s = P z what the sample reads. One
    # product G row gives the next row's z and s at once (G = [F; P F] on [z, 1, m, u]).
    ns = P.shape[0]
    G = np.zeros((nz + ns, nz + ns + 4))
    G[:nz, :nz], G[:nz, nz + ns:] = F[:, :nz], F[:, nz:]
    PF = P[:, :nz] @ F
    G[nz:, :nz], G[nz:, nz + ns:] = PF[:, :nz], PF[:, nz:]
    W = np.zeros((n_steps + 1, nz + ns + 4))
    W[:, nz + ns] = 1.0
    rows, reads, cmds = [], [], []
    append_row, append_read, append_cmd = rows.append, reads.append, cmds.append
    dot = np.dot
    i_hub, i_gauge, i_u = nz + ns + 1, nz + ns + 2, nz + ns + 3
    friction = u_c > 0
    for k in range(n_steps):
        row = W[k]
        s = row[nz:nz + ns].tolist()
        append_row(s)
        m_hub, m_gauge = s[0], s[2]
        if noise is not None:
            m_hub += noise[k][0]
            m_gauge += noise[k][1]
        if quant:       # np.clip(np.round(m), lo, hi), on floats (half to even; NaN stays)
            m_hub = hi if m_hub >= hi else lo if m_hub <= lo else (
                float(round(m_hub)) if m_hub == m_hub else m_hub)
            m_gauge = hi if m_gauge >= hi else lo if m_gauge <= lo else (
                float(round(m_gauge)) if m_gauge == m_gauge else m_gauge)
        append_read(m_gauge)
        if ideal:
            u = r - s[4]
        else:
            u = s[4] + (dd_r + dd_hub * m_hub + dd_gauge * m_gauge)
        if quant:
            u = hi if u >= hi else lo if u <= lo else (float(round(u)) if u == u else u)
        append_cmd(u)
        u_eff = u
        stuck = False
        if friction:
            rate = s[5]
            if abs(rate) <= dw and abs(u) <= u_c:
                stuck, u_eff = True, 0.0
            else:
                v = rate if rate != 0 else u
                u_eff = u - u_c * (1.0 if v > 0 else -1.0 if v < 0 else v)
        row[i_hub] = m_hub
        row[i_gauge] = m_gauge
        row[i_u] = u_eff
        if stuck:
            row[1] = 0.0
            dot(G, row, out=W[k + 1, :nz + ns])
            row[1] = rate                   # the state as read, for the record
        else:
            dot(G, row, out=W[k + 1, :nz + ns])
    y = np.array(rows)
    states = np.array(W[:n_steps, :p["nx_plant"]]) if keep_states else None
    return y[:, 0], np.array(reads), y[:, 3], np.array(cmds), states


def closed_loop_system(params: Testbed, *, n_true: int, design_modes: int, gains: LoopGains,
                       observer=None) -> ct.StateSpace:
    r"""The continuous closed loop: true plant of ``n_true`` flexible modes, the observer and
    the law :math:`u = r - (K_{pd} + C_{spr})\hat x` (eqs 4.46–4.50, 4.67–4.70) — or, with
    the ideal observer, the law of :func:`ideal_law_row`, whose poles are Table 4.2's (chapters
    5–6) — no sampling, no nonlinearities.

    Parameters
    ----------
    params : Testbed
    n_true : int, keyword-only
        Flexible modes of the true plant.
    design_modes : int, keyword-only
        Flexible modes of the design model.
    gains : LoopGains, keyword-only
        The law's gains.
    observer : FullStateObserver, ReducedOrderObserver or None, keyword-only
        None: the ideal observer of §5.1.

    Returns
    -------
    control.StateSpace
        Input ``reference`` r [AD units, the command the law adds]; outputs ``hub_angle``
        [AD], ``hub_rate`` [AD/s], ``gauge0`` [AD], ``tip`` [m], ``command`` [AD]; states the
        plant's ``q0, q0_dot, …`` then the observer's ``w0, …``. Its ``gauge0`` frequency
        response is the closed-loop Bode plot of Fig. 5.11 (for a reference excitation).

    Raises
    ------
    ValueError
        For an observer not of :mod:`beamlab.observers`, and as :func:`ideal_law_row`.
    """
    if observer is not None:
        _check_observer(observer)
    sys, A, B, C = _true_plant(params, n_true, design_modes, False)
    K, C_spr, Kx = _law(params, n_true, design_modes, gains)
    if observer is None:
        A_cl, B_cl = A - B @ Kx[None, :], B
        C_cl = C
        u_row, u_r = -Kx[None, :], 1.0
        names = list(sys.state_labels)
    else:
        c = controller_state_space(observer, K, C_spr)
        Ac, Bc, Cc, Dc = (np.asarray(m, float) for m in (c.A, c.B, c.C, c.D))
        Cs = C[[SENSORS.index(s) * 2 for s in c.input_labels[1:]]]   # rows 0 and 2 of C
        # u = Cc w + Dc_r r + Dc_y Cs x
        Dr, Dy = Dc[:, :1], Dc[:, 1:]
        Br, By = Bc[:, :1], Bc[:, 1:]
        A_cl = np.block([[A + B @ Dy @ Cs, B @ Cc], [By @ Cs, Ac]])
        B_cl = np.vstack([B @ Dr, Br])
        C_cl = np.hstack([C, np.zeros((C.shape[0], Ac.shape[0]))])
        u_row, u_r = np.hstack([Dy @ Cs, Cc]), float(Dr[0, 0])
        names = list(sys.state_labels) + [f"w{j}" for j in range(Ac.shape[0])]
    C_all = np.vstack([C_cl, u_row])
    D_all = np.zeros((C_all.shape[0], 1))
    D_all[-1, 0] = u_r
    return ct.ss(A_cl, B_cl, C_all, D_all, states=names, inputs=["reference"],
                 outputs=["hub_angle", "hub_rate", "gauge0", "tip", "command"],
                 name=f"{params.name}_closed_loop_{gains.label}")


def simulate_continuous_step(params: Testbed, *, n_true: int, design_modes: int,
                             gains: LoopGains, observer=None, step_deg: float = 45.0,
                             duration_s: float = 6.0, sample_rate_hz: float = 500.0,
                             reference: str = "modal") -> TimeResponse:
    """The ideal continuous closed loop (:func:`closed_loop_system`: plant + continuous
    observer + law, no sampling, no nonlinearities), evaluated at ``sample_rate_hz`` for
    comparison with :func:`simulate_step`, by ``control.forced_response`` (exact for the
    constant reference).

    Parameters
    ----------
    params : Testbed
    n_true, design_modes : int, keyword-only
        Flexible modes of the true plant and of the design model.
    gains : LoopGains, keyword-only
        The law's gains.
    observer : FullStateObserver, ReducedOrderObserver or None, keyword-only
        None: the ideal observer of §5.1.
    step_deg : float, keyword-only
        The hub step [deg].
    duration_s : float, keyword-only
        Length [s].
    sample_rate_hz : float, keyword-only
        The rate [Hz] at which the response is evaluated.
    reference : {"modal", "hub"}, keyword-only
        See the module notes.

    Returns
    -------
    TimeResponse
        As :func:`simulate_step`'s (the gauge unrounded, unfiltered).

    Raises
    ------
    ValueError
        For a rate that is not positive, a step or duration that is not finite (or a duration
        not positive), and as :func:`closed_loop_system`.
    """
    SimulationOptions(sample_rate_hz=sample_rate_hz)          # validates the rate
    _check_step(step_deg, duration_s)
    cl = closed_loop_system(params, n_true=n_true, design_modes=design_modes, gains=gains,
                            observer=observer)
    _, _, Kx = _law(params, n_true, design_modes, gains)
    chain = gain_chain(params)
    step_ad = math.radians(step_deg) * chain.angle_to_ad
    sys = plant(params, int(n_true), units="ad", normalisation="hub_angle", outputs=["hub_angle"])
    r = _reference(sys, Kx, step_ad, reference, gains)
    n_steps = int(round(duration_s * sample_rate_hz)) + 1
    t = np.arange(n_steps) / sample_rate_hz
    res = ct.forced_response(cl, T=t, U=np.full(n_steps, r), return_x=True)
    y, x = np.asarray(res.outputs), np.asarray(res.states)
    return _step_response(t, y[0], y[2], y[3], y[4], chain=chain, step_deg=step_deg,
                          n_true=n_true, sample_rate_hz=sample_rate_hz,
                          states=x[:sys.nstates].T)


def deflected_shape(params: Testbed, response: TimeResponse, stations_m) -> np.ndarray:
    r"""The beam's flexural deflection during a simulated step [mm], rows = samples,
    columns = ``stations_m``.

    :math:`w(x,t) - x\,\theta(t)`: the lateral displacement of eq. 3.13 (all the true
    plant's modes) minus the line tangent to the beam at the hub, i.e. the bending the strain
    gauges see, with the hub's rotation taken out. Add :math:`x\,\theta` back (and draw it
    in the rotating frame) for the picture of the whole beam.

    Parameters
    ----------
    params : Testbed
    response : TimeResponse
        A step with modal states and ``n_true`` in its info (:func:`simulate_step`,
        :func:`simulate_continuous_step`).
    stations_m : array_like
        Positions along the beam [m], within [0, L].

    Returns
    -------
    numpy.ndarray
        Shape (samples, stations) [mm].

    Raises
    ------
    ValueError
        For a response without modal states, or a station off the beam.
    """
    n_true = response.info.get("n_true", 0)
    if response.states is None or n_true < 1:
        raise ValueError("response has no modal states: use a TimeResponse from simulate_step "
                         "or simulate_continuous_step")
    x = np.ravel(np.asarray(stations_m, float))
    sys = plant(params, n_true, units="ad", normalisation="hub_angle",
                stations_m=x, outputs=[f"disp{j}" for j in range(x.size)])
    w_m = response.states @ np.asarray(sys.C, float).T
    theta_rad = np.radians(response.hub_angle_deg)
    return 1e3 * (w_m - theta_rad[:, None] * x[None, :])


def sample_rate_sweep(params: Testbed, rates_hz, *, n_true: int, design_modes: int,
                      gains: LoopGains, observer=None, duration_s: float = 6.0,
                      progress=None) -> list[TimeResponse]:
    """:func:`simulate_step` at each sample rate of ``rates_hz`` (ideal A/D, D/A), e.g. for
    the discrete-versus-continuous comparison of §5.

    Parameters
    ----------
    params : Testbed
    rates_hz : array_like
        The sample rates [Hz].
    n_true, design_modes : int, keyword-only
        Flexible modes of the true plant and of the design model.
    gains : LoopGains, keyword-only
        The law's gains.
    observer : FullStateObserver, ReducedOrderObserver or None, keyword-only
    duration_s : float, keyword-only
        Length [s].
    progress : True, callable or None, keyword-only
        ``True`` shows a progress bar (:func:`beamlab.progress.progress_bar`), a callable is
        called ``progress(done, total)``; ``None`` is silent.

    Returns
    -------
    list of TimeResponse
        One per rate, in order.

    Raises
    ------
    ValueError
        For a rate that is not positive, and as :func:`simulate_step`.
    """
    from .progress import progress_bar
    rates = [float(r) for r in np.ravel(rates_hz)]
    for r in rates:
        SimulationOptions(sample_rate_hz=r)
    report = progress_bar(len(rates), "sample rates") if progress is True else progress
    out = []
    for k, rate in enumerate(rates):
        out.append(simulate_step(params, n_true=n_true, design_modes=design_modes,
                                 gains=gains, observer=observer, duration_s=duration_s,
                                 options=SimulationOptions(sample_rate_hz=rate)))
        if report is not None:
            report(k + 1, len(rates))
    return out


def gauge0_frequency_response(params: Testbed, freq_hz, *, n_true: int, design_modes: int,
                              gains: LoopGains, observer=None) -> ct.FrequencyResponseData:
    """Closed-loop frequency response reference r → strain gauge #0 [AD/AD] (Fig. 5.11 of the
    thesis: the experimental Bode magnitude at gauge #0, PD vs PD + SPR), from
    :func:`closed_loop_system` by ``control.frequency_response``.

    Parameters
    ----------
    params : Testbed
    freq_hz : array_like
        Frequencies [Hz], positive.
    n_true, design_modes : int, keyword-only
        Flexible modes of the true plant and of the design model.
    gains : LoopGains, keyword-only
        The law's gains.
    observer : FullStateObserver, ReducedOrderObserver or None, keyword-only

    Returns
    -------
    control.FrequencyResponseData

    Raises
    ------
    ValueError
        For frequencies that are not positive and finite, and as :func:`closed_loop_system`.
    """
    f = np.ravel(np.asarray(freq_hz, float))
    if f.size == 0 or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ValueError("freq_hz: need positive, finite frequencies [Hz]")
    cl = closed_loop_system(params, n_true=n_true, design_modes=design_modes, gains=gains,
                            observer=observer)
    g = cl[cl.output_index["gauge0"], cl.input_index["reference"]]
    return ct.frequency_response(g, 2 * np.pi * f)


def mode_peaks(freq_hz, magnitude, bands_hz) -> np.ndarray:
    """The largest ``magnitude`` within each band ``(lo_hz, hi_hz)`` of ``bands_hz`` — the
    closed-loop peak gain of an isolated flexible mode, which under differential feedback is
    inversely proportional to its damping ratio (§5.3 of the thesis, on Fig. 5.11).

    Parameters
    ----------
    freq_hz : array_like
        Frequencies [Hz].
    magnitude : array_like
        The magnitude at each frequency.
    bands_hz : sequence of (float, float)
        The bands [Hz].

    Returns
    -------
    numpy.ndarray
        One peak per band.

    Raises
    ------
    ValueError
        For a band that holds no frequency.
    """
    f = np.ravel(np.asarray(freq_hz, float))
    m = np.ravel(np.asarray(magnitude, float))
    peaks = []
    for lo, hi in bands_hz:
        sel = (f >= lo) & (f <= hi)
        if not sel.any():
            raise ValueError(f"band ({lo!r}, {hi!r}) Hz holds no frequency of freq_hz")
        peaks.append(float(m[sel].max()))
    return np.array(peaks)
