r"""The capstone: a PD + SPR controller with an observer, designed by the student and judged on
the thesis testbed with its hardware (chapters 5–8 put together).

The student makes four choices, a :class:`CapstoneDesign`:

1. the hub PD law by chapter 5's rule (eqs 4.19–4.20): the rigid-body pole pair
   :math:`\omega_r, \zeta_r` gives :math:`p = \omega_r^2/a`, :math:`d = (2\zeta_r\omega_r - b)/a`
   on the rigid-body plant :math:`a/(s(s+b))` (:func:`beamlab.pd.pd_family`);
2. the synthesized SPR loop of chapter 6 (eqs 4.30–4.43): coupled or decoupled, the scale
   :math:`\alpha_0` and the relative weights :math:`\alpha_i/\alpha_0` of modes 1–3 on the
   thesis's design model (modes 0–3, :data:`beamlab.thesis.DESIGN_FLEX`), around the
   student's own :math:`\Sigma_{pd}` (:func:`beamlab.spr.spr_design`); or none (PD alone);
3. the observer of chapter 7: the ideal one of §5.1 (the law reads the true design-mode
   states), pole placement or reduced order at a speed × the design modes' frequencies, or
   the LQE with a sensor-to-process noise ratio (:func:`beamlab.thesis.thesis_observer`).

:func:`capstone_law` builds the full law
:math:`u = r - (p\,y_{hub} + d\,\dot y_{hub}) - C_{spr}\hat x_1` (eqs 4.25, 4.40) as a
:class:`beamlab.simulate.LoopGains` and an observer; :func:`capstone_report` (or
:func:`capstone_reports` for several designs in one pass) judges it as chapter 8 runs the
thesis's: the 45° step on the true plant with five flexible modes
(:data:`beamlab.thesis.PLANT_FLEX`), the compensator in Tustin form at 500 Hz, with the
hardware effects — 12-bit A/D and D/A, hub Coulomb friction
:data:`beamlab.thesis.FRICTION_NM` (:func:`hardware_options`) — by
:func:`beamlab.simulate.simulate_steps`, beside the same loop without the converters and the
friction (what the law *asks* the D/A for). A :class:`CapstoneReport` holds the numbers:

* the hub's 0–90 % rise time and 2 % settling time (:func:`beamlab.responses.rise_time_s`,
  :func:`beamlab.responses.settling_time_s`, with the hardware);
* the peak D/A command against the converter's :data:`COMMAND_LIMIT_AD` (saturation
  flagged);
* the residual decay: the closed-loop damping ratio and envelope time constant of flexible
  modes 1–5 (continuous loop with its observer, :func:`beamlab.simulate.closed_loop_system`;
  poles told apart by :func:`mode_poles`) beside the student's PD law alone (the envelope time
  constants are those :func:`beamlab.simulate.damped_components` reads off the sampled step,
  to the sampling's few per cent: a test checks it);
* the gain and phase margins and the stability margin of the loop broken at the plant input
  (:func:`loop_transfer`, ``control.stability_margins``);
* stability three ways: the continuous loop, the sampled loop (:func:`sampled_loop_matrix`,
  spectral radius < 1) and the hardware run (it settles; :func:`settles`).

:func:`capstone_preview` is the fast half for an explorer: the same sampled loop without the
converters and the friction (the report's ``linear_response``, to rounding) from the loop's
matrices by matrix powers (:func:`beamlab.linsys.discrete_step_response`), with the modes and
the continuous and sampled stability of the report, in a few milliseconds;
:func:`assess_preview` judges what it can. The law's parts — the PD gains, the SPR row, the
observer — are cached by their own arguments, so a new setting recomputes only the parts it
changes.

:class:`Specification` states what is asked (the issue's: 90 % rise under 1.5 s, no D/A
saturation, mode 2's damping at least doubled against PD alone, stable with the hardware
effects) and :func:`assess` says item by item whether a report meets it, with numbers and
units; the exercise check and the explorer both read it. :func:`thesis_design` is the thesis's
own design in the same terms (Table 4.1's gains read back to ω_r, ζ_r; Table 4.3's coupled
weights with the inferred α_0; the reduced-order observer of its experiments, §5.3, at the
workbook's stated speed).

This module is at the published-design level: it reads :mod:`beamlab.thesis` (the testbed's
sizes, the stated observers, the friction, the step) and the core, and is read by the
consumers (``beamlab.interactive.capstone``, ``beamlab.exercises.capstone``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import control as ct
import numpy as np
from scipy.optimize import linear_sum_assignment

from .linsys import discrete_step_response, tustin, zoh
from .params import Testbed, testbed
from .pd import pd_closed_loop, pd_family, rigid_body_design, rigid_body_plant
from .plant import gain_chain, plant
from .responses import TimeResponse, rise_time_s, settling_time_s, steady_state
from .simulate import (AD_FULL_SCALE, DA_LIMIT_AD, SENSORS, LoopGains, SimulationOptions,
                       StepCase, closed_loop_system, controller_matrices, controller_state_space,
                       discretise_controller, ideal_law_row, settles, simulate_steps)
from .spr import DESIGNS, feedback_gains, spr_design
from .thesis import (DESIGN_FLEX, DURATION_S, FAST_PLACE_MAXITER, FRICTION_NM, NOISE_RANGE,
                     PLANT_FLEX, SPEED_RANGE, STATED_OBSERVERS, STEP_DEG, STEP_OBSERVERS,
                     alpha0_inferred, spr_weights, table4_1_gains, thesis_observer,
                     weights_from_relative)

__all__ = ["SPR_CHOICES", "OBSERVER_CHOICES", "COMMAND_LIMIT_AD", "N_TRUE", "SETTLE_SWING",
           "MIN_SHARE", "CapstoneDesign", "Specification", "SPEC", "thesis_design",
           "CapstoneLaw", "capstone_law", "hardware_options", "loop_transfer",
           "sampled_loop_matrix", "mode_poles", "settles", "CapstoneReport", "capstone_report",
           "capstone_reports", "CapstonePreview", "capstone_preview", "cached_report", "assess_preview",
           "SpecItem", "assess", "meets", "verdict_text"]

#: The SPR loop's choices: Table 4.3's two syntheses, or none (the PD law alone).
SPR_CHOICES = (*DESIGNS, "none")
#: The observer's choices (:data:`beamlab.thesis.STEP_OBSERVERS`): the ideal one of §5.1, the
#: reduced-order observer, pole placement, the LQE.
OBSERVER_CHOICES = STEP_OBSERVERS
#: The largest command magnitude the 12-bit D/A writes without clipping [AD units]
#: (:data:`beamlab.simulate.DA_LIMIT_AD`, eqs 3.63–3.66).
COMMAND_LIMIT_AD = DA_LIMIT_AD
#: Flexible modes of the true plant the design is judged on (Table 4.2's modes 1–5).
N_TRUE = PLANT_FLEX
#: A run "settles" if gauge #0 over its last second swings less than this fraction of its
#: largest swing in the first 2 s (chapter 8's rule; a stable loop's residual is a few AD
#: units against a peak of about 1000).
SETTLE_SWING = 0.5
#: :func:`mode_poles` gives a mode a pole only if at least this share of the pole's
#: participation lies in the mode's two states; otherwise the mode has merged with observer
#: poles (or become two real poles) and its damping is NaN.
MIN_SHARE = 0.2

# what a design's bounds are (the explorer's slider ranges lie inside them)
_ZETA_R_RANGE = (0.05, 5.0)
_OMEGA_R_RANGE_HZ = (0.01, 10.0)


def _number(name: str, value, unit: str, lo: float | None = None, hi: float | None = None,
            rule: str = "must be positive and finite") -> float:
    if isinstance(value, bool):
        x = math.nan
    else:
        try:
            x = float(value)
        except (TypeError, ValueError):
            x = math.nan
    ok = math.isfinite(x) and x > 0 and (lo is None or x >= lo) and (hi is None or x <= hi)
    if not ok:
        raise ValueError(f"{name} = {value!r} {unit}: {rule}".rstrip())
    return x


@dataclass(frozen=True)
class CapstoneDesign:
    """The student's choices: the hub PD pole pair, the SPR loop and the observer.

    Parameters
    ----------
    omega_r_hz : float
        The rigid-body pole frequency ω_r [Hz] of chapter 5's rule (eqs 4.16–4.20; chapter
        5's explorer shows it in Hz): p = ω_r²/a and d = (2ζ_rω_r − b)/a, with ω_r in rad/s.
    zeta_r : float
        The rigid-body damping ratio ζ_r [1].
    spr : {"coupled", "decoupled", "none"}
        The SPR synthesis of chapter 6 (eq. 4.41 or 4.43), or "none" for the PD law alone.
    alpha0 : float
        The Lyapunov weights' scale α_0 [controller units] (the thesis's inferred 0.3349).
    relative : sequence of three floats
        α_1/α_0, α_2/α_0, α_3/α_0 for flexible modes 1–3 (Table 4.3 prints 20, 60, 80
        coupled).
    observer : {"ideal", "reduced", "place", "lqe"}
        The observer of chapter 7 (:data:`OBSERVER_CHOICES`).
    speed : float
        Pole placement and reduced order: the observer poles at ``speed`` × the design
        modes' frequencies [1] (damping :data:`beamlab.thesis.OBSERVER_ZETA`).
    noise_ratio : float
        The LQE's sensor-to-process noise intensity ratio [1].

    Raises
    ------
    ValueError
        Naming the parameter, its value and unit, for a choice not offered or a number out of
        its range (ω_r 0.01–10 Hz, ζ_r 0.05–5, positive weights, the speed and noise ranges
        of chapter 7: :data:`beamlab.thesis.SPEED_RANGE`, :data:`beamlab.thesis.NOISE_RANGE`).
    """

    omega_r_hz: float
    zeta_r: float
    spr: str
    alpha0: float
    relative: tuple
    observer: str
    speed: float = 1.5
    noise_ratio: float = 1e-4

    def __post_init__(self):
        lo, hi = _OMEGA_R_RANGE_HZ
        object.__setattr__(self, "omega_r_hz", _number(
            "omega_r_hz", self.omega_r_hz, "Hz", lo, hi,
            f"the rigid-body pole frequency must lie in {lo:g}–{hi:g} Hz"))
        lo, hi = _ZETA_R_RANGE
        object.__setattr__(self, "zeta_r", _number(
            "zeta_r", self.zeta_r, "(damping ratio)", lo, hi,
            f"the rigid-body damping ratio must lie in {lo:g}–{hi:g}"))
        if self.spr not in SPR_CHOICES:
            raise ValueError(f"spr = {self.spr!r}: choose one of {', '.join(SPR_CHOICES)}")
        object.__setattr__(self, "alpha0", _number("alpha0", self.alpha0, "(controller units)"))
        try:
            rel = tuple(float(r) for r in np.ravel(np.asarray(self.relative, dtype=float)))
        except (TypeError, ValueError):
            rel = ()
        if len(rel) != DESIGN_FLEX:
            raise ValueError(f"relative = {self.relative!r}: give {DESIGN_FLEX} relative "
                             "weights alpha_i/alpha_0, one per flexible mode 1-3 of the "
                             "design model")
        for i, r in enumerate(rel):
            _number(f"relative[{i}]", r, f"(alpha_{i + 1}/alpha_0)")
        object.__setattr__(self, "relative", rel)
        if self.observer not in OBSERVER_CHOICES:
            raise ValueError(f"observer = {self.observer!r}: choose one of "
                             f"{', '.join(OBSERVER_CHOICES)}")
        lo, hi = SPEED_RANGE
        object.__setattr__(self, "speed", _number(
            "speed", self.speed, "× the design modes' frequencies", lo, hi,
            f"the observer speed must lie in {lo:g}–{hi:g}"))
        lo, hi = NOISE_RANGE
        object.__setattr__(self, "noise_ratio", _number(
            "noise_ratio", self.noise_ratio, "(sensor-to-process noise ratio)", lo, hi,
            f"the LQE noise ratio must lie in {lo:g}–{hi:g}"))

    def canonical(self) -> "CapstoneDesign":
        """The same law with the choices it does not use set to fixed values (α_0 = 1 and
        relative weights 1 for PD alone, speed 1.5 for the ideal observer and the LQE, noise
        ratio 1e-4 for all but the LQE): two designs that build the same law are equal.

        Returns
        -------
        CapstoneDesign
        """
        spr_used, speed_used = self.spr != "none", self.observer in ("place", "reduced")
        return replace(self, alpha0=self.alpha0 if spr_used else 1.0,
                       relative=self.relative if spr_used else (1.0,) * DESIGN_FLEX,
                       speed=self.speed if speed_used else 1.5,
                       noise_ratio=self.noise_ratio if self.observer == "lqe" else 1e-4)

    @property
    def omega_r_rad_s(self) -> float:
        """ω_r [rad/s]."""
        return 2 * math.pi * self.omega_r_hz

    @property
    def label(self) -> str:
        """A one-line description (fixed formats)."""
        law = ("PD alone" if self.spr == "none" else
               f"PD + {self.spr} SPR (alpha0 {self.alpha0:.4g}, relative "
               + "/".join(f"{r:.4g}" for r in self.relative) + ")")
        obs = {"ideal": "ideal observer",
               "place": f"pole placement {self.speed:.3g}x",
               "reduced": f"reduced order {self.speed:.3g}x",
               "lqe": f"LQE noise ratio {self.noise_ratio:.3g}"}[self.observer]
        return (f"omega_r {self.omega_r_hz:.4g} Hz, zeta_r {self.zeta_r:.3g}, {law}, {obs}")


@dataclass(frozen=True)
class Specification:
    """What a design must do (the capstone's specification), each item with its unit.

    Parameters
    ----------
    rise_90_max_s : float
        The hub's 0–90 % rise time of the 45° step, with the hardware effects, must be below
        this [s].
    command_limit_ad : float
        The peak |D/A command| must not exceed this [AD units] (:data:`COMMAND_LIMIT_AD`,
        the 12-bit converter's range): no saturation.
    mode2_factor_min : float
        Mode 2's closed-loop damping ratio (the full law with its observer, continuous loop)
        must be at least this multiple of its damping under the same PD law alone [1].
    stable : bool
        The loop must be stable with the hardware effects: continuous loop, sampled loop
        (Tustin, 500 Hz) and the hardware run (12-bit converters, friction) settling.

    Raises
    ------
    ValueError
        For a limit that is not positive and finite.
    """

    rise_90_max_s: float = 1.5
    command_limit_ad: float = COMMAND_LIMIT_AD
    mode2_factor_min: float = 2.0
    stable: bool = True

    def __post_init__(self):
        _number("rise_90_max_s", self.rise_90_max_s, "s")
        _number("command_limit_ad", self.command_limit_ad, "AD units")
        _number("mode2_factor_min", self.mode2_factor_min, "(ratio)")
        object.__setattr__(self, "stable", bool(self.stable))

    def text(self) -> str:
        """The specification in words (fixed formats).

        Returns
        -------
        str
        """
        items = [f"0-90 % rise time of the hub under {self.rise_90_max_s:g} s",
                 f"peak |D/A command| at most {self.command_limit_ad:g} AD (no saturation)",
                 f"mode 2's damping ratio at least {self.mode2_factor_min:g} x that of PD alone"]
        if self.stable:
            items.append("stable with the hardware effects (12-bit converters, friction, "
                         "500 Hz Tustin)")
        return "; ".join(items)


#: The capstone's specification (the issue's): 90 % rise under 1.5 s, no D/A saturation,
#: mode 2's damping at least doubled against PD alone, stable with the hardware effects.
SPEC = Specification()


def thesis_design(params: Testbed | None = None) -> CapstoneDesign:
    """The thesis's own design as a :class:`CapstoneDesign`, computed from the published data.

    ω_r and ζ_r are Table 4.1's gains read back by eqs 4.16–4.17
    (:func:`beamlab.pd.rigid_body_design`, so the law rebuilds Table 4.1's p and d); the SPR
    loop is Table 4.3's coupled row (eq. 4.41, the row §5 uses) with the inferred α_0
    (:func:`beamlab.thesis.alpha0_inferred`); the observer is the reduced-order one of the
    thesis's experiments (§5.3), at the workbook's stated speed
    (:data:`beamlab.thesis.STATED_OBSERVERS`; the thesis prints no observer poles).

    Parameters
    ----------
    params : Testbed, optional
        The thesis testbed (default ``hughes1992``).

    Returns
    -------
    CapstoneDesign
    """
    p = testbed("hughes1992") if params is None else params
    kp, kd = table4_1_gains()
    rb = rigid_body_design(rigid_body_plant(plant(p, DESIGN_FLEX, units="ad",
                                                  normalisation="hub_angle")), kp, kd)
    w = spr_weights("coupled", n_flex=DESIGN_FLEX, alpha0=alpha0_inferred(p))
    stated = STATED_OBSERVERS["reduced"]
    return CapstoneDesign(omega_r_hz=rb.omega_r_hz, zeta_r=rb.zeta_r, spr="coupled",
                          alpha0=float(w.alpha[0]), relative=tuple(w.relative[1:]),
                          observer="reduced", speed=stated.speed,
                          noise_ratio=stated.noise_ratio)


# --- the law -----------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class CapstoneLaw:
    """The full law built from a design.

    ``kp`` [AD per AD] and ``kd`` [s] the PD gains; ``gains`` the
    :class:`beamlab.simulate.LoopGains` (PD + the SPR row ``C_spr`` on the design model's
    states, None for PD alone); ``pd_gains`` the same PD law alone; ``K`` the PD row on the
    design states (eq. 4.25); ``observer`` the observer (None: the ideal one).
    """

    design: CapstoneDesign
    kp: float
    kd: float
    gains: LoopGains
    pd_gains: LoopGains
    K: np.ndarray
    C_spr: np.ndarray | None
    observer: object


def capstone_law(params: Testbed, design: CapstoneDesign, *,
                 place_maxiter: int = FAST_PLACE_MAXITER) -> CapstoneLaw:
    r"""Build the full law :math:`u = r - (p\,y_{hub} + d\,\dot y_{hub}) - C_{spr}\hat x_1`
    from a design.

    The PD gains by chapter 5's rule on the rigid-body plant of the design model
    (:func:`beamlab.pd.pd_family`, eqs 4.19–4.20); the SPR row by chapter 6's synthesis
    (:func:`beamlab.spr.spr_design`) with the weights
    :func:`beamlab.thesis.weights_from_relative` ``([1, *relative], alpha0=alpha0)`` around
    the design model closed by those PD gains (:func:`beamlab.pd.pd_closed_loop`); the
    observer by :func:`beamlab.thesis.thesis_observer` (chapter 7's).

    Parameters
    ----------
    params : Testbed
        The thesis testbed.
    design : CapstoneDesign
        The choices.
    place_maxiter : int, keyword-only
        Sweeps of the pole placement (default :data:`beamlab.thesis.FAST_PLACE_MAXITER`, as
        chapter 8's step runs).

    Returns
    -------
    CapstoneLaw

    Raises
    ------
    ValueError
        If ``design`` is not a :class:`CapstoneDesign`, ω_r lies below b/(2ζ_r) (eq. 4.23:
        d would be negative), the PD loop of the design model is not stable (no SPR
        synthesis), or the observer cannot be built.
    """
    if not isinstance(design, CapstoneDesign):
        raise ValueError(f"design = {type(design).__name__}: pass a CapstoneDesign(...)")
    kp, kd, K = _pd_law(params, design.omega_r_hz, design.zeta_r)
    C_spr = (None if design.spr == "none" else
             _spr_row(params, kp, kd, design.spr, design.alpha0, design.relative))
    observer = _observer(params, design, place_maxiter)
    return CapstoneLaw(design, kp, kd, LoopGains(kp=kp, kd=kd, C_spr=C_spr),
                       LoopGains(kp=kp, kd=kd), K, C_spr, observer)


# Each part of the law is cached by its own arguments, so a new setting recomputes only the
# parts it changes (the same calls, so the same numbers, as building the law afresh).

def _read_only(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@lru_cache(maxsize=8)
def _design_model(params: Testbed) -> ct.StateSpace:
    """The design model (modes 0–3, AD units, hub-angle normalisation): the PD and SPR rows'."""
    return plant(params, DESIGN_FLEX, units="ad", normalisation="hub_angle")


@lru_cache(maxsize=512)
def _pd_law(params: Testbed, omega_r_hz: float, zeta_r: float) -> tuple:
    """(p, d, K): chapter 5's rule on the design model's rigid-body plant, and the PD row."""
    model = _design_model(params)
    fam = pd_family(rigid_body_plant(model), 2 * math.pi * omega_r_hz, zeta_r=zeta_r)
    kp, kd = float(fam.p[0]), float(fam.d[0])
    return kp, kd, _read_only(feedback_gains(model, kp, kd))


@lru_cache(maxsize=512)
def _spr_row(params: Testbed, kp: float, kd: float, spr: str, alpha0: float,
             relative: tuple) -> np.ndarray:
    """The SPR row of chapter 6's synthesis around the design model closed by (p, d)."""
    model = _design_model(params)
    w = weights_from_relative([1.0, *relative], n_flex=DESIGN_FLEX, alpha0=alpha0)
    return _read_only(spr_design(pd_closed_loop(model, kp, kd), w, spr).C)


def _observer(params: Testbed, design: CapstoneDesign, place_maxiter: int):
    """The design's observer (None: the ideal one), cached by what it depends on."""
    if design.observer == "ideal":
        return None
    c = design.canonical()
    return _cached_observer(params, c.observer, c.speed, c.noise_ratio, place_maxiter)


@lru_cache(maxsize=256)
def _cached_observer(params, kind, speed, noise_ratio, place_maxiter):
    return thesis_observer(params, kind, speed=speed, noise_ratio=noise_ratio,
                           place_maxiter=place_maxiter)


def hardware_options() -> SimulationOptions:
    """The hardware effects of the judged run: 12-bit A/D and D/A, hub Coulomb friction
    :data:`beamlab.thesis.FRICTION_NM` (chapter 8's), 500 Hz (the compensator in Tustin form).

    Returns
    -------
    SimulationOptions
    """
    return SimulationOptions(sample_rate_hz=500.0, quantise=True,
                             coulomb_friction_nm=FRICTION_NM)


def _sensor_plant(params: Testbed, n_true: int, sensors) -> ct.StateSpace:
    return _cached_sensor_plant(params, int(n_true), tuple(sensors))


@lru_cache(maxsize=32)
def _cached_sensor_plant(params: Testbed, n_true: int, sensors: tuple) -> ct.StateSpace:
    """The true plant to ``sensors``, built once (its matrices read-only)."""
    sys = plant(params, n_true, units="ad", normalisation="hub_angle", outputs=list(sensors))
    for m in (sys.A, sys.B, sys.C, sys.D):
        m.setflags(write=False)
    return sys


def loop_transfer(params: Testbed, law: CapstoneLaw, *, n_true: int = N_TRUE) -> ct.StateSpace:
    r"""The loop broken at the plant input, :math:`L(s)`, continuous: a signal injected at the
    D/A command comes back through the beam, the sensors and the compensator as :math:`-L`
    times itself; the loop closed by :math:`u = r - (\dots)` is stable with margins
    ``control.stability_margins(L)``.

    Ideal observer: :math:`L = K_x(sI - A)^{-1}B` with the law's row on the true plant's
    states (:func:`beamlab.simulate.ideal_law_row`). With an observer:
    :math:`L = -G_y(s)P_y(s)`, :math:`P_y` the true plant from the command to the sensors
    the observer reads and :math:`G_y` the compensator from those sensors to the command
    (:func:`beamlab.simulate.controller_state_space`).

    Parameters
    ----------
    params : Testbed
    law : CapstoneLaw
        From :func:`capstone_law`.
    n_true : int, keyword-only
        Flexible modes of the true plant (default :data:`N_TRUE`).

    Returns
    -------
    control.StateSpace
        SISO, input and output the command [AD units].
    """
    if law.observer is None:
        sys = _sensor_plant(params, n_true, ["hub_angle"])
        Kx = ideal_law_row(params, n_true=n_true, design_modes=DESIGN_FLEX, gains=law.gains)
        return ct.ss(sys.A, sys.B, Kx[None, :], np.zeros((1, 1)), inputs=["command"],
                     outputs=["loop"], name="loop_at_plant_input")
    comp = controller_state_space(law.observer, law.K, law.C_spr)
    sensors = list(comp.input_labels[1:])
    Py = _sensor_plant(params, n_true, sensors)
    Gy = comp[:, 1:]
    L = ct.series(Py, Gy)
    return ct.ss(L.A, L.B, -np.asarray(L.C), -np.asarray(L.D), inputs=["command"],
                 outputs=["loop"], name="loop_at_plant_input")


def sampled_loop_matrix(params: Testbed, law: CapstoneLaw, *, n_true: int = N_TRUE,
                        sample_rate_hz: float = 500.0) -> np.ndarray:
    r"""The state matrix of the sampled closed loop, without the converters and the friction:
    the linear part of :func:`beamlab.simulate.simulate_steps`'s loop.

    The beam by zero-order hold, :math:`x_{k+1} = \Phi x_k + \Gamma u_k`
    (:func:`beamlab.linsys.zoh`); the compensator in Tustin form
    (:func:`beamlab.simulate.discretise_controller`), :math:`w_{k+1} = A_dw_k + B_ry_k`,
    :math:`u_k = C_dw_k + D_y y_k` (+ the reference), the sensors read and the command
    written at the same instant. So

    .. math:: \begin{bmatrix}x\\w\end{bmatrix}_{k+1} = \begin{bmatrix}\Phi + \Gamma D_yC_s &
       \Gamma C_d\\ B_yC_s & A_d\end{bmatrix}\begin{bmatrix}x\\w\end{bmatrix}_k,

    or :math:`\Phi - \Gamma K_x` with the ideal observer. The loop is stable if every
    eigenvalue lies inside the unit circle.

    Parameters
    ----------
    params : Testbed
    law : CapstoneLaw
    n_true : int, keyword-only
        Flexible modes of the true plant.
    sample_rate_hz : float, keyword-only
        f_s [Hz] (the thesis's 500 Hz).

    Returns
    -------
    numpy.ndarray
        Square: the plant's states, then the compensator's.
    """
    dt = 1.0 / _number("sample_rate_hz", sample_rate_hz, "Hz")
    if law.observer is None:
        sys = _sensor_plant(params, n_true, ["hub_angle"])
        Phi, Gam = zoh(np.asarray(sys.A, float), np.asarray(sys.B, float), dt)
        Kx = ideal_law_row(params, n_true=n_true, design_modes=DESIGN_FLEX, gains=law.gains)
        return Phi - Gam @ Kx[None, :]
    ctrl = discretise_controller(law.observer, law.K, law.C_spr, fs=1.0 / dt)
    sensors = list(ctrl.input_labels[1:])
    sys = _sensor_plant(params, n_true, sensors)
    Phi, Gam = zoh(np.asarray(sys.A, float), np.asarray(sys.B, float), dt)
    Cs = np.asarray(sys.C, float)
    Ad, Bd, Cd, Dd = (np.asarray(m, float) for m in (ctrl.A, ctrl.B, ctrl.C, ctrl.D))
    By, Dy = Bd[:, 1:], Dd[:, 1:]
    return np.block([[Phi + Gam @ Dy @ Cs, Gam @ Cd], [By @ Cs, Ad]])


def mode_poles(A_cl, n_flex: int) -> dict:
    r"""The closed-loop pole of each flexible mode 1…``n_flex`` of a loop whose leading states
    are the plant's (:math:`q_0, \dot q_0, q_1, \dot q_1, \dots`), the observer's after them.

    Each complex pole (Im s > 0) has participation factors :math:`|w_{ik}v_{ki}|` (left and
    right eigenvectors, :math:`WV = I`) in every state; the *share* of mode m is the sum over
    :math:`q_m, \dot q_m` over the sum over all states. The modes are matched one-to-one to
    the poles so that the total share is largest (``scipy.optimize.linear_sum_assignment``);
    a mode whose share in its pole is below :data:`MIN_SHARE` has merged with observer poles
    (or split into two real poles) and gets NaN. With the ideal observer this is the labelling
    of :func:`beamlab.pd.pole_table` (a test checks it).

    Parameters
    ----------
    A_cl : array_like
        The closed loop's state matrix.
    n_flex : int
        Flexible modes of the plant part.

    Returns
    -------
    dict
        ``{m: s}`` [rad/s], s complex (NaN + NaN j where none).
    """
    A = np.asarray(A_cl, float)
    lam, V = np.linalg.eig(A)
    W = np.linalg.inv(V)
    part = np.abs(W.T * V)                           # [state, eigenvalue]
    upper = np.flatnonzero(lam.imag > 1e-9 * np.maximum(1.0, np.abs(lam)))
    out = {m: complex(math.nan, math.nan) for m in range(1, n_flex + 1)}
    if upper.size == 0:
        return out
    total = part[:, upper].sum(axis=0)
    share = np.array([part[[2 * m, 2 * m + 1]][:, upper].sum(axis=0) / total
                      for m in range(1, n_flex + 1)])
    rows, cols = linear_sum_assignment(-share)
    for r, c in zip(rows, cols):
        if share[r, c] >= MIN_SHARE:
            out[r + 1] = complex(lam[upper[c]])
    return out


# --- the report --------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class CapstoneReport:
    """What a design does on the thesis testbed (:func:`capstone_report`).

    Runs: ``response`` the 45° step with the hardware effects (:func:`hardware_options`),
    ``linear_response`` the same sampled loop without converters and friction; both 6 s at
    500 Hz on five true flexible modes.

    Step (hardware run): ``rise_90_s`` [s] the hub's 0–90 % rise time, ``settling_2pct_s``
    [s] its 2 % settling time (NaN if still outside ±2 % of 45° at the end, e.g. stuck by
    friction), ``final_hub_deg`` [deg] its mean over the last 0.5 s.

    Command: ``peak_command_ad`` [AD] the largest |u| of either run (the linear run's is what
    the law asks for, the hardware run's is clipped at the D/A's range), ``saturated``
    whether it exceeds :data:`COMMAND_LIMIT_AD` or the hardware run hit the D/A's limits,
    ``saturated_s`` [s] how long the hardware run's command sat at a limit.

    Modes (continuous loop with the observer, :func:`mode_poles`): ``mode_freq_hz``,
    ``mode_damping``, ``mode_tau_s`` (envelope time constant −1/Re s) of modes 1–5;
    ``pd_mode_damping``, ``pd_mode_tau_s`` the same under the PD law alone (ideal observer:
    Table 4.2's PD column for the thesis's gains); ``mode2_factor`` = ζ_2 / ζ_2 of PD alone;
    ``residual_tau_s`` [s] the longest time constant of modes 1–5 (what rings longest).

    Margins (:func:`loop_transfer`, ``control.stability_margins``): ``gain_margin`` [ratio]
    (inf if the phase never crosses −180°), ``phase_margin_deg`` [deg] (the worst crossing of
    |L| = 1: with resonances |L| crosses 1 several times, and this can be negative in a stable
    loop), ``stability_margin`` [1] the smallest distance of L(jω) to −1 (1/peak sensitivity),
    ``phase_crossover_hz``, ``gain_crossover_hz`` [Hz].

    Stability: ``continuous_max_real`` [1/s] the rightmost closed-loop pole's real part,
    ``sampled_radius`` [1] the sampled loop's spectral radius (:func:`sampled_loop_matrix`),
    ``settles_with_hardware`` (:func:`settles` on the hardware run); ``stable`` all three.
    """

    design: CapstoneDesign
    law: CapstoneLaw
    response: TimeResponse
    linear_response: TimeResponse
    rise_90_s: float
    settling_2pct_s: float
    final_hub_deg: float
    peak_command_ad: float
    saturated: bool
    saturated_s: float
    mode_freq_hz: dict
    mode_damping: dict
    mode_tau_s: dict
    pd_mode_damping: dict
    pd_mode_tau_s: dict
    mode2_factor: float
    residual_tau_s: float
    gain_margin: float
    phase_margin_deg: float
    stability_margin: float
    phase_crossover_hz: float
    gain_crossover_hz: float
    continuous_max_real: float
    sampled_radius: float
    settles_with_hardware: bool

    @property
    def kp(self) -> float:
        """The PD law's p [AD per AD of hub angle]."""
        return self.law.kp

    @property
    def kd(self) -> float:
        """The PD law's d [AD per AD/s of hub rate, i.e. s]."""
        return self.law.kd

    @property
    def stable_continuous(self) -> bool:
        """Every pole of the continuous loop in the open left half plane."""
        return bool(self.continuous_max_real < 0)

    @property
    def stable_sampled(self) -> bool:
        """Every pole of the sampled loop (500 Hz, Tustin) inside the unit circle."""
        return bool(self.sampled_radius < 1)

    @property
    def stable(self) -> bool:
        """Stable continuous, sampled, and settling with the hardware effects."""
        return self.stable_continuous and self.stable_sampled and self.settles_with_hardware

    @property
    def gain_margin_db(self) -> float:
        """The gain margin [dB] (inf if none)."""
        return 20 * math.log10(self.gain_margin) if self.gain_margin > 0 else -math.inf

    def summary(self) -> str:
        """The report's numbers in fixed formats (several lines).

        Returns
        -------
        str
        """
        def f(x, fmt, unit=""):
            if isinstance(x, float) and math.isinf(x):
                return "inf" + unit
            return "—" if not math.isfinite(x) else format(x, fmt) + unit

        modes = ", ".join(f"{m}: {f(self.mode_damping[m], '.4f')} ({f(self.pd_mode_damping[m], '.4f')})"
                          for m in self.mode_damping)
        return "\n".join([
            self.design.label,
            f"  PD gains p = {self.kp:.4g} AD/AD, d = {self.kd:.4g} s",
            f"  hub: 0-90 % rise {f(self.rise_90_s, '.3f', ' s')}, 2 % settling "
            f"{f(self.settling_2pct_s, '.3f', ' s')}, final {f(self.final_hub_deg, '.2f', ' deg')}",
            f"  peak |D/A command| {_ad(self.peak_command_ad)} of {COMMAND_LIMIT_AD} AD "
            f"({'SATURATED' if self.saturated else 'within range'}"
            + (f", at the limit for {self.saturated_s:.3f} s" if self.saturated_s > 0 else "")
            + ")",
            f"  damping ratio by mode, your law (PD alone): {modes}",
            f"  mode 2: {f(self.mode2_factor, '.2f')} x PD alone, envelope tau "
            f"{f(self.mode_tau_s[2], '.3f', ' s')} (PD alone {f(self.pd_mode_tau_s[2], '.3f', ' s')}); "
            f"longest residual tau {f(self.residual_tau_s, '.2f', ' s')}",
            f"  margins at the plant input: gain {f(self.gain_margin, '.3g')} "
            f"({f(self.gain_margin_db, '.1f', ' dB')}), phase {f(self.phase_margin_deg, '.1f', ' deg')}, "
            f"stability margin {f(self.stability_margin, '.3f')}",
            f"  stable: continuous {self.stable_continuous} (max Re {self.continuous_max_real:.3g} 1/s), "
            f"sampled {self.stable_sampled} (radius {self.sampled_radius:.6f}), "
            f"hardware run settles {self.settles_with_hardware}"])


def _ad(x: float) -> str:
    """A command magnitude in AD units, fixed formats (a diverging run's in powers of ten)."""
    if not math.isfinite(x):
        return "not finite (the run diverges)"
    return f"{x:.0f} AD" if x < 1e5 else f"{x:.1e} AD (the run diverges)"


def _metric(fn, response, **kw) -> float:
    try:
        return fn(response, "hub_angle_deg", **kw)
    except ValueError:               # a run that is not finite (an unstable loop)
        return math.nan


def _mode_numbers(A, n_true):
    poles = mode_poles(A, n_true)
    freq = {m: abs(s) / (2 * math.pi) for m, s in poles.items()}
    zeta = {m: -s.real / abs(s) for m, s in poles.items()}
    with np.errstate(divide="ignore"):
        tau = {m: (-1.0 / s.real if s.real != 0 else math.inf) for m, s in poles.items()}
    return freq, zeta, tau


def _margins(L) -> tuple:
    gm, pm, sm, wpc, wgc, _ = ct.stability_margins(L)
    gm = math.inf if gm is None or not np.isfinite(gm) else float(gm)
    return (gm, float(pm), float(sm), float(wpc) / (2 * math.pi), float(wgc) / (2 * math.pi))


def _report(params, law, hw, lin, n_true) -> CapstoneReport:
    step = STEP_DEG
    rise = _metric(rise_time_s, hw, target=step, level=0.9)
    settle = _metric(settling_time_s, hw, target=step, threshold=0.02)
    final = (steady_state(hw, "hub_angle_deg") if np.all(np.isfinite(hw.hub_angle_deg))
             else math.nan)
    u_lin = np.asarray(lin.command_ad, float)
    u_hw = np.asarray(hw.command_ad, float)
    peak_lin = float(np.max(np.abs(u_lin))) if np.all(np.isfinite(u_lin)) else math.inf
    peak = max(peak_lin, float(np.max(np.abs(u_hw))))
    at_limit = (u_hw >= AD_FULL_SCALE - 1) | (u_hw <= -AD_FULL_SCALE)
    dt = float(hw.t_s[1] - hw.t_s[0])
    saturated = bool(peak > COMMAND_LIMIT_AD or at_limit.any())
    cl = closed_loop_system(params, n_true=n_true, design_modes=DESIGN_FLEX, gains=law.gains,
                            observer=law.observer)
    A_cl = np.asarray(cl.A, float)
    freq, zeta, tau = _mode_numbers(A_cl, n_true)
    pd_cl = closed_loop_system(params, n_true=n_true, design_modes=DESIGN_FLEX,
                               gains=law.pd_gains)
    _, pd_zeta, pd_tau = _mode_numbers(np.asarray(pd_cl.A, float), n_true)
    factor = zeta[2] / pd_zeta[2] if math.isfinite(zeta[2]) and pd_zeta[2] > 0 else math.nan
    finite_tau = [t for t in tau.values() if not math.isnan(t)]
    residual = max(finite_tau) if finite_tau else math.nan
    gm, pm, sm, fpc, fgc = _margins(loop_transfer(params, law, n_true=n_true))
    radius = float(np.max(np.abs(np.linalg.eigvals(
        sampled_loop_matrix(params, law, n_true=n_true,
                            sample_rate_hz=hw.info["sample_rate_hz"])))))
    return CapstoneReport(
        design=law.design, law=law, response=hw, linear_response=lin, rise_90_s=rise,
        settling_2pct_s=settle, final_hub_deg=final, peak_command_ad=peak, saturated=saturated,
        saturated_s=float(at_limit.sum()) * dt, mode_freq_hz=freq, mode_damping=zeta,
        mode_tau_s=tau, pd_mode_damping=pd_zeta, pd_mode_tau_s=pd_tau, mode2_factor=factor,
        residual_tau_s=residual, gain_margin=gm,
        phase_margin_deg=pm, stability_margin=sm, phase_crossover_hz=fpc,
        gain_crossover_hz=fgc, continuous_max_real=float(np.max(np.linalg.eigvals(A_cl).real)),
        sampled_radius=radius, settles_with_hardware=settles(hw, swing=SETTLE_SWING))


def capstone_reports(params: Testbed, designs, *, n_true: int = N_TRUE,
                     duration_s: float = DURATION_S) -> list[CapstoneReport]:
    """:func:`capstone_report` for several designs, their steps in one call of
    :func:`beamlab.simulate.simulate_steps` (a few designs each run alone in its fused loop,
    about 25 ms a design; many side by side, where a batch costs about as much as one run).

    Parameters
    ----------
    params : Testbed
        The thesis testbed.
    designs : sequence of CapstoneDesign
        The designs.
    n_true : int, keyword-only
        Flexible modes of the true plant (default :data:`N_TRUE`).
    duration_s : float, keyword-only
        Length of the step [s] (default 6 s, as chapter 8).

    Returns
    -------
    list of CapstoneReport
        One per design, in order.

    Raises
    ------
    ValueError
        As :func:`capstone_law`, or for an empty sequence.
    """
    designs = list(designs)
    if not designs:
        raise ValueError("designs: give at least one CapstoneDesign")
    laws = [capstone_law(params, d) for d in designs]
    cases = []
    for law in laws:
        cases += [StepCase(n_true=n_true, design_modes=DESIGN_FLEX, gains=law.gains,
                           observer=law.observer, options=hardware_options()),
                  StepCase(n_true=n_true, design_modes=DESIGN_FLEX, gains=law.gains,
                           observer=law.observer, options=SimulationOptions())]
    with np.errstate(over="ignore", invalid="ignore"):     # an unstable loop may overflow
        # A few designs (the explorer's button judges one): the fused loop, 25 ms for a
        # design's two runs against 200 ms side by side; many: side by side is cheaper.
        runs = simulate_steps(params, cases, step_deg=STEP_DEG, duration_s=duration_s,
                              fused=len(cases) < _FUSED_BELOW)
        return [_report(params, law, runs[2 * i], runs[2 * i + 1], n_true)
                for i, law in enumerate(laws)]


#: Below this many runs (two a design), :func:`capstone_reports` steps each run alone with
#: :func:`beamlab.simulate.simulate_steps`'s fused loop (5 µs a sample with the converters,
#: 1.5 µs without); from it on, side by side (about 60 µs a sample plus 2 µs a run).
_FUSED_BELOW = 48

_known_reports: dict = {}
_KNOWN_MAX = 64


def _cached_report(params: Testbed, design: CapstoneDesign) -> CapstoneReport:
    key = (params, design)
    if key in _known_reports:
        _known_reports[key] = _known_reports.pop(key)       # most recently used last
        return _known_reports[key]
    report = capstone_reports(params, [design])[0]
    _known_reports[key] = report
    while len(_known_reports) > _KNOWN_MAX:
        _known_reports.pop(next(iter(_known_reports)))
    return report


def capstone_report(params: Testbed, design: CapstoneDesign) -> CapstoneReport:
    """Judge one design on the thesis testbed (cached per law: the report of
    ``design.canonical()``, :meth:`CapstoneDesign.canonical`; a report is read-only).

    Parameters
    ----------
    params : Testbed
        The thesis testbed.
    design : CapstoneDesign
        The choices.

    Returns
    -------
    CapstoneReport

    Raises
    ------
    ValueError
        As :func:`capstone_law`.
    """
    if not isinstance(design, CapstoneDesign):
        raise ValueError(f"design = {type(design).__name__}: pass a CapstoneDesign(...)")
    return _cached_report(params, design.canonical())


# --- the linear preview ------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class CapstonePreview:
    """What a design does in the sampled loop *without* the hardware effects
    (:func:`capstone_preview`): fast enough for every move of a slider.

    ``response`` is the 45° step of the loop the report's ``linear_response`` runs (the
    compensator in Tustin form at 500 Hz, the beam by zero-order hold, five true flexible
    modes) with ideal converters and no friction, from the loop's matrices
    (:func:`beamlab.linsys.discrete_step_response`): the same numbers to rounding. From it
    ``rise_90_s``, ``settling_2pct_s``, ``final_hub_deg`` [s, s, deg] and
    ``peak_command_ad`` [AD] the largest |command| the law *asks* for (``saturated``: more
    than :data:`COMMAND_LIMIT_AD`, so the D/A would clip it). The modes and the stability of
    the continuous and the sampled loop are those of :class:`CapstoneReport` (the same
    matrices): ``mode_freq_hz``, ``mode_damping``, ``mode_tau_s``, ``pd_mode_damping``,
    ``pd_mode_tau_s``, ``mode2_factor``, ``residual_tau_s``, ``continuous_max_real`` [1/s],
    ``sampled_radius`` [1]. What only the hardware run can say — quantisation, friction,
    the D/A's clipping, whether the 12-bit run settles — and the margins are in
    :func:`capstone_report`.
    """

    design: CapstoneDesign
    kp: float
    kd: float
    response: TimeResponse
    rise_90_s: float
    settling_2pct_s: float
    final_hub_deg: float
    peak_command_ad: float
    saturated: bool
    mode_freq_hz: dict
    mode_damping: dict
    mode_tau_s: dict
    pd_mode_damping: dict
    pd_mode_tau_s: dict
    mode2_factor: float
    residual_tau_s: float
    continuous_max_real: float
    sampled_radius: float

    @property
    def stable_continuous(self) -> bool:
        """Every pole of the continuous loop in the open left half plane."""
        return bool(self.continuous_max_real < 0)

    @property
    def stable_sampled(self) -> bool:
        """Every pole of the sampled loop (500 Hz, Tustin) inside the unit circle."""
        return bool(self.sampled_radius < 1)

    @property
    def stable(self) -> bool:
        """Stable continuous and sampled (the hardware run is not part of a preview)."""
        return self.stable_continuous and self.stable_sampled


@lru_cache(maxsize=8)
def _true_loop_parts(params: Testbed, n_true: int, fs: float) -> tuple:
    """The true plant (outputs hub angle, hub rate, gauge #0, tip) and its ZOH at ``fs``."""
    sys = plant(params, int(n_true), units="ad", normalisation="hub_angle",
                outputs=["hub_angle", "hub_rate", "gauge0", "tip"])
    A, B, C = (_read_only(m) for m in (sys.A, sys.B, sys.C))
    Phi, Gam = (_read_only(m) for m in zoh(A, B, 1.0 / fs))
    return sys, A, B, C, Phi, Gam


@lru_cache(maxsize=512)
def _pd_modes(params: Testbed, kp: float, kd: float, n_true: int) -> tuple:
    """The modes of the PD law alone (ideal observer), as the report's."""
    sys, A, B, *_ = _true_loop_parts(params, n_true, 500.0)
    Kx = feedback_gains(sys, kp, kd)
    return _mode_numbers(A - B @ Kx[None, :], n_true)


def _linear_preview(params: Testbed, law: CapstoneLaw, n_true: int,
                    duration_s: float, fs: float = 500.0) -> CapstonePreview:
    sys, A, B, C, Phi, Gam = _true_loop_parts(params, n_true, fs)
    n = A.shape[0]
    chain = gain_chain(params)
    step_ad = math.radians(STEP_DEG) * chain.angle_to_ad
    Kx = feedback_gains(sys, law.kp, law.kd)
    if law.C_spr is not None:
        Kx = Kx + np.r_[law.C_spr, np.zeros(n - law.C_spr.size)]
    r = float(Kx[0] * step_ad / C[0, 0])           # the "modal" reference of simulate_steps
    gam = Gam[:, 0]
    if law.observer is None:
        A_cl = A - B @ Kx[None, :]
        M = Phi - np.outer(gam, Kx)
        g = gam * r
        u_row, u_r = -Kx, r
    else:
        Ac, Bc, Cc, Dc, sensors = controller_matrices(law.observer, law.K, law.C_spr)
        Cs = C[[SENSORS.index(x) * 2 for x in sensors]]     # rows 0 and 2: hub, gauge #0
        A_cl = np.block([[A + B @ Dc[:, 1:] @ Cs, B @ Cc], [Bc[:, 1:] @ Cs, Ac]])
        Ad, Bd, Cd, Dd = tustin(Ac, Bc, Cc, Dc, 1.0 / fs)
        Dy, By = Dd[:, 1:], Bd[:, 1:]
        M = np.block([[Phi + np.outer(gam, Dy @ Cs), np.outer(gam, Cd)], [By @ Cs, Ad]])
        g = np.r_[gam * Dd[0, 0], Bd[:, 0]] * r
        u_row, u_r = np.r_[(Dy @ Cs)[0], Cd[0]], float(Dd[0, 0]) * r
    m = M.shape[0]
    H = np.zeros((4, m))
    H[:3, :n] = C[[0, 2, 3]]
    H[3] = u_row
    n_steps = int(round(duration_s * fs)) + 1
    t = np.arange(n_steps) / fs
    to_deg = 180.0 / math.pi / chain.angle_to_ad
    with np.errstate(over="ignore", invalid="ignore"):     # an unstable loop overflows
        y = discrete_step_response(M, g, H, n_steps)
        y[:, 3] += u_r
        resp = TimeResponse(t, {"hub_angle_deg": y[:, 0] * to_deg, "gauge0_ad": y[:, 1],
                                "tip_mm": y[:, 2] * 1e3, "command_ad": y[:, 3]},
                            info={"step_deg": float(STEP_DEG), "n_true": int(n_true),
                                  "sample_rate_hz": float(fs)})
    u = y[:, 3]
    peak = float(np.max(np.abs(u))) if np.all(np.isfinite(u)) else math.inf
    freq, zeta, tau = _mode_numbers(A_cl, n_true)
    _, pd_zeta, pd_tau = _pd_modes(params, law.kp, law.kd, n_true)
    factor = zeta[2] / pd_zeta[2] if math.isfinite(zeta[2]) and pd_zeta[2] > 0 else math.nan
    finite_tau = [x for x in tau.values() if not math.isnan(x)]
    hub = resp.hub_angle_deg
    return CapstonePreview(
        design=law.design, kp=law.kp, kd=law.kd, response=resp,
        rise_90_s=_metric(rise_time_s, resp, target=STEP_DEG, level=0.9),
        settling_2pct_s=_metric(settling_time_s, resp, target=STEP_DEG, threshold=0.02),
        final_hub_deg=(steady_state(resp, "hub_angle_deg") if np.all(np.isfinite(hub))
                       else math.nan),
        peak_command_ad=peak, saturated=bool(peak > COMMAND_LIMIT_AD), mode_freq_hz=freq,
        mode_damping=zeta, mode_tau_s=tau, pd_mode_damping=pd_zeta, pd_mode_tau_s=pd_tau,
        mode2_factor=factor, residual_tau_s=max(finite_tau) if finite_tau else math.nan,
        continuous_max_real=float(np.max(np.linalg.eigvals(A_cl).real)),
        sampled_radius=float(np.max(np.abs(np.linalg.eigvals(M)))))


@lru_cache(maxsize=256)
def _cached_preview(params: Testbed, design: CapstoneDesign) -> CapstonePreview:
    return _linear_preview(params, capstone_law(params, design), N_TRUE, DURATION_S)


def capstone_preview(params: Testbed, design: CapstoneDesign) -> CapstonePreview:
    """The linear preview of a design: the report's sampled loop without converters and
    friction, its modes and its stability, in a few milliseconds (cached per law, as
    :func:`capstone_report`; the parts of the law are cached by their own arguments, so a
    move of one choice recomputes only what that choice changes).

    The loop's state matrix (:func:`sampled_loop_matrix`'s, with the input column of the
    reference and the output rows of hub angle, gauge #0, tip and command) gives the whole
    6 s step by matrix powers (:func:`beamlab.linsys.discrete_step_response`) instead of a
    loop over 3001 samples; the compensator is put in Tustin form by one linear solve
    (:func:`beamlab.linsys.tustin`). The rise, the command the law asks for, the modes'
    damping and the stability of the continuous and the sampled loop are therefore known at
    once; the 12-bit converters, the friction, whether that run settles, and the margins
    need :func:`capstone_report`.

    Parameters
    ----------
    params : Testbed
        The thesis testbed.
    design : CapstoneDesign
        The choices.

    Returns
    -------
    CapstonePreview

    Raises
    ------
    ValueError
        As :func:`capstone_law`.
    """
    if not isinstance(design, CapstoneDesign):
        raise ValueError(f"design = {type(design).__name__}: pass a CapstoneDesign(...)")
    return _cached_preview(params, design.canonical())


def cached_report(params: Testbed, design: CapstoneDesign) -> CapstoneReport | None:
    """The report of ``design`` if :func:`capstone_report` has already judged it (the same
    law), else None — without running anything.

    Parameters
    ----------
    params : Testbed
    design : CapstoneDesign

    Returns
    -------
    CapstoneReport or None
    """
    return _known_reports.get((params, design.canonical()))


# --- against the specification -----------------------------------------------------------------

@dataclass(frozen=True)
class SpecItem:
    """One item of a :class:`Specification` judged: ``name``, ``ok``, ``text`` (the numbers
    with their units)."""

    name: str
    ok: bool
    text: str


def assess(report: CapstoneReport, spec: Specification = SPEC) -> tuple[SpecItem, ...]:
    """Each item of ``spec`` judged on ``report``, with the numbers and their units.

    Parameters
    ----------
    report : CapstoneReport
    spec : Specification
        Default :data:`SPEC`.

    Returns
    -------
    tuple of SpecItem
        rise, command, mode 2 and (if asked) stability, in that order.

    Raises
    ------
    ValueError
        If ``report`` or ``spec`` is of the wrong type.
    """
    if not isinstance(report, CapstoneReport):
        raise ValueError(f"report = {type(report).__name__}: pass a CapstoneReport")
    if not isinstance(spec, Specification):
        raise ValueError(f"spec = {type(spec).__name__}: pass a Specification")
    r = report
    rise_ok = math.isfinite(r.rise_90_s) and r.rise_90_s < spec.rise_90_max_s
    rise = (f"0-90 % rise {r.rise_90_s:.3f} s (limit {spec.rise_90_max_s:g} s)"
            if math.isfinite(r.rise_90_s) else
            f"the hub never reaches 90 % of 45 deg within the run (limit {spec.rise_90_max_s:g} s)")
    cmd_ok = r.peak_command_ad <= spec.command_limit_ad and not r.saturated
    cmd = (f"peak |D/A command| {_ad(r.peak_command_ad)} (limit {spec.command_limit_ad:g} AD"
           + (f"; at the D/A's limit for {r.saturated_s:.3f} s" if r.saturated_s > 0 else "")
           + ")")
    z2, z2pd = r.mode_damping[2], r.pd_mode_damping[2]
    m2_ok = math.isfinite(r.mode2_factor) and r.mode2_factor >= spec.mode2_factor_min
    m2 = (f"mode 2 damping {z2:.4f} = {r.mode2_factor:.2f} x PD alone's {z2pd:.4f} "
          f"(need {spec.mode2_factor_min:g} x)" if math.isfinite(r.mode2_factor) else
          "mode 2's pole cannot be told apart (merged with observer poles or overdamped)")
    items = [SpecItem("rise", bool(rise_ok), rise), SpecItem("command", bool(cmd_ok), cmd),
             SpecItem("mode 2", bool(m2_ok), m2)]
    if spec.stable:
        why = []
        if not r.stable_continuous:
            why.append(f"continuous loop unstable (pole at Re {r.continuous_max_real:.3g} 1/s)")
        if not r.stable_sampled:
            why.append(f"sampled loop at 500 Hz unstable (spectral radius {r.sampled_radius:.4f})")
        if not r.settles_with_hardware:
            why.append("the run with the 12-bit converters and friction does not settle")
        text = ("stable: continuous, sampled at 500 Hz and with the hardware effects"
                if not why else "; ".join(why))
        items.append(SpecItem("stability", not why, text))
    return tuple(items)


def assess_preview(preview: CapstonePreview, spec: Specification = SPEC) -> tuple[SpecItem, ...]:
    """The items of ``spec`` a linear preview can judge, with its numbers: the rise and the
    command of the run without the converters and the friction (the hardware run's differ:
    friction slows the hub, the D/A clips), mode 2 (the same as the report's) and the
    stability of the continuous and the sampled loop. Whether the 12-bit run settles, and
    so the verdict, needs :func:`capstone_report`.

    Parameters
    ----------
    preview : CapstonePreview
    spec : Specification
        Default :data:`SPEC`.

    Returns
    -------
    tuple of SpecItem
        rise, command, mode 2 and (if asked) stability, in that order; each text says
        "without the hardware" where the hardware run may differ.

    Raises
    ------
    ValueError
        If ``preview`` or ``spec`` is of the wrong type.
    """
    if not isinstance(preview, CapstonePreview):
        raise ValueError(f"preview = {type(preview).__name__}: pass a CapstonePreview")
    if not isinstance(spec, Specification):
        raise ValueError(f"spec = {type(spec).__name__}: pass a Specification")
    r = preview
    rise_ok = math.isfinite(r.rise_90_s) and r.rise_90_s < spec.rise_90_max_s
    rise = (f"0-90 % rise {r.rise_90_s:.3f} s without the hardware (limit "
            f"{spec.rise_90_max_s:g} s)" if math.isfinite(r.rise_90_s) else
            f"the hub never reaches 90 % of 45 deg within the run (limit {spec.rise_90_max_s:g} s)")
    cmd_ok = r.peak_command_ad <= spec.command_limit_ad
    cmd = (f"the law asks for a peak |D/A command| of {_ad(r.peak_command_ad)} (limit "
           f"{spec.command_limit_ad:g} AD)")
    z2, z2pd = r.mode_damping[2], r.pd_mode_damping[2]
    m2_ok = math.isfinite(r.mode2_factor) and r.mode2_factor >= spec.mode2_factor_min
    m2 = (f"mode 2 damping {z2:.4f} = {r.mode2_factor:.2f} x PD alone's {z2pd:.4f} "
          f"(need {spec.mode2_factor_min:g} x)" if math.isfinite(r.mode2_factor) else
          "mode 2's pole cannot be told apart (merged with observer poles or overdamped)")
    items = [SpecItem("rise", bool(rise_ok), rise), SpecItem("command", bool(cmd_ok), cmd),
             SpecItem("mode 2", bool(m2_ok), m2)]
    if spec.stable:
        why = []
        if not r.stable_continuous:
            why.append(f"continuous loop unstable (pole at Re {r.continuous_max_real:.3g} 1/s)")
        if not r.stable_sampled:
            why.append(f"sampled loop at 500 Hz unstable (spectral radius {r.sampled_radius:.4f})")
        text = ("continuous and sampled loop stable (the 12-bit run with friction not yet run)"
                if not why else "; ".join(why))
        items.append(SpecItem("stability", not why, text))
    return tuple(items)


def meets(report: CapstoneReport, spec: Specification = SPEC) -> bool:
    """Whether ``report`` meets every item of ``spec`` (:func:`assess`).

    Parameters
    ----------
    report : CapstoneReport
    spec : Specification

    Returns
    -------
    bool
    """
    return all(i.ok for i in assess(report, spec))


def verdict_text(report: CapstoneReport, spec: Specification = SPEC) -> str:
    """"meets the specification: yes" or "…: no (the items that fail)".

    Parameters
    ----------
    report : CapstoneReport
    spec : Specification

    Returns
    -------
    str
    """
    failed = [i.name for i in assess(report, spec) if not i.ok]
    return ("meets the specification: yes" if not failed else
            f"meets the specification: no ({', '.join(failed)} fail"
            + ("s" if len(failed) == 1 else "") + ")")
