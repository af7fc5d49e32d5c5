r"""The thesis's published design in one place (Hughes 1992, seed ``000_53b84f25f8cb6385.txt``).

Every chapter, exercise check and ledger row about the slewing beam reads its configuration
from here, never from a constant of its own:

* the sizes: :data:`PLANT_FLEX` flexible modes in the plant the loops are closed around
  (Table 4.2 lists modes 0–5) and :data:`DESIGN_FLEX` in the design model (§4.1: "a four mode
  plant model (eight states)");
* the gains: Table 4.1's PD gains (:func:`table4_1_gains`) and Table 4.3's SPR weights, of
  which the workbook's SPR controller uses the :data:`SPR_DESIGN` row (:func:`spr_weights`);
* the observers, which the thesis never prints (§5.2: "designed through trial and error"): the
  stated choices :data:`STATED_DESIGNS` and the chapter-7 problem they solve
  (:func:`design_setup`), with the observer speed grid of chapter 7 (:func:`speed_grid`) and
  the ideal-vs-actual responses it shows (:func:`observer_view_data`);
* the 45° step of §§5.1, 5.3 (:data:`STEP_DEG`, :data:`DURATION_S`), the hub friction the
  workbook chooses for it (:data:`FRICTION_NM`; the thesis prints none), the runs chapter 8
  and its checks share (:func:`precompute_runs`, :func:`step_run`) and the stick band that
  friction leaves (:func:`friction_dead_band_deg`).

This is the *published-design* layer: built on the core modules (``beam``, ``plant``, ``pd``,
``spr``, ``observers``, ``simulate``, ...), read by the three consumers
(``beamlab.interactive``, ``beamlab.exercises``, ``beamlab.ledger``), which never import
each other (``tests/test_layers.py``).

Several of these values are still also defined in the core (``spr.THESIS_DESIGN_FLEX``,
``spr.THESIS_PLANT_FLEX``, ``observers.DESIGN_FLEX``, ``observers.STATED_DESIGNS``,
``simulate.DESIGN_MODES``); ``tests/test_layers.py`` checks that they agree with this module
until the core's copies are removed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType
from typing import Mapping

import control as ct
import numpy as np

from . import observers as core_observers
from .observers import (DISTORTION_BAND_HZ, FREQ_HZ, OBSERVER_KINDS, PLACE_MAXITER, SENSORS,
                        SynthesizedResponse, max_relative_distortion, modal_response,
                        synthesized_output_tf, thesis_observer)
from .params import Testbed
from .pd import table4_1_gains
from .plant import gain_chain, plant
from .simulate import (SimulationOptions, StepCase, StepResponse, controller_state_space,
                       design_gains, simulate_step, simulate_steps)
from .spr import SPRWeights, table4_3_weights

__all__ = ["PLANT_FLEX", "DESIGN_FLEX", "SENSORS", "SPR_DESIGN", "table4_1_gains",
           "spr_weights", "controller_gains", "STATED_DESIGNS", "StatedObserver",
           "STATED_OBSERVERS", "FAST_PLACE_MAXITER", "PLACE_MAXITER", "design_setup",
           "SPEED_RANGE", "SPEED_STEP_DECADES", "speed_grid", "ObserverView",
           "ideal_response", "observer_view_data", "STEP_OBSERVERS", "CONTROLLERS", "FRICTION_NM",
           "N_TRUE_RANGE", "DEFAULT_N_TRUE", "STEP_DEG", "DURATION_S", "step_observer",
           "step_options", "step_settings", "precompute_runs", "step_run",
           "friction_dead_band_deg"]

# --- sizes and gains ---------------------------------------------------------------------------

#: Flexible modes of the plant the workbook closes the thesis's loops around (Table 4.2 lists
#: modes 0–5; chapter 5's root locus and the ledger's Table 4.2 rows).
PLANT_FLEX = 5
#: Flexible modes of the design model (§4.1: "a four mode plant model (eight states)"): the
#: SPR weights of Table 4.3, the observers of §4.6 and the sampled law of §5.1.
DESIGN_FLEX = 3
#: Table 4.3's row the workbook's PD + SPR controller uses (§5: the coupled design, eq. 4.41).
SPR_DESIGN = "coupled"


def spr_weights(design: str = SPR_DESIGN, *, alpha0: float | None = None) -> SPRWeights:
    """Table 4.3's weights of ``design`` on the :data:`DESIGN_FLEX`-mode design model.

    Parameters
    ----------
    design : {"coupled", "decoupled"}
        Table 4.3's row (eq. 4.41 or 4.43).
    alpha0 : float, optional, keyword-only
        The rigid-body weight α_0 (default: the inferred one, ``data/README.md``).

    Returns
    -------
    SPRWeights

    Raises
    ------
    ValueError
        For an unknown design (from :func:`beamlab.spr.table4_3_weights`).
    """
    return table4_3_weights(design, DESIGN_FLEX, alpha0)


def controller_gains(params: Testbed, controller: str = "pd") -> tuple[np.ndarray, np.ndarray | None]:
    """(K_pd, C_spr) of the thesis's controller on the :data:`DESIGN_FLEX`-mode design model
    (Table 4.1, eq. 4.25; Table 4.3's :data:`SPR_DESIGN` row, eqs 4.38–4.41), as
    :func:`beamlab.simulate.design_gains`.

    Parameters
    ----------
    params : Testbed
    controller : {"pd", "pd+spr"}

    Returns
    -------
    tuple
        ``(K, C_spr)``; ``C_spr`` is None for ``"pd"``.

    Raises
    ------
    ValueError
        For an unknown controller.
    """
    return design_gains(params, DESIGN_FLEX, controller)


# --- the stated observers (§§4.6, 5.2; the thesis prints none) -------------------------------

#: The stated observer choices of chapters 7–8 and of the ledger rows: label, kind, speed
#: (× the design modes' frequencies), LQE sensor-to-process noise ratio.
STATED_DESIGNS = (("pole placement, poles 1.5x", "place", 1.5, 1e-4),
                  ("LQE, noise ratio 1e-4", "lqe", 1.0, 1e-4),
                  ("reduced order, poles 0.5x", "reduced", 0.5, 1e-4))


@dataclass(frozen=True)
class StatedObserver:
    """One stated observer choice: ``kind`` (one of ``OBSERVER_KINDS``), ``speed`` [× the
    design modes' frequencies] and LQE ``noise_ratio`` [1]."""

    label: str
    kind: str
    speed: float
    noise_ratio: float


#: :data:`STATED_DESIGNS` by kind.
STATED_OBSERVERS: Mapping[str, StatedObserver] = MappingProxyType(
    {kind: StatedObserver(label, kind, speed, noise) for label, kind, speed, noise in STATED_DESIGNS})

#: Sweeps of the YT pole placement behind chapter 7's explorer and figures and chapter 8's
#: step runs (≈ 8 ms against ≈ 130 ms for the accurate :data:`PLACE_MAXITER`, which the
#: ledger and chapter 7's scan use). They place the same poles with a slightly different L;
#: ``tests/test_observers.py`` checks on the ledger's grid that stability and zeros agree.
FAST_PLACE_MAXITER = 3


@lru_cache(maxsize=16)
def design_setup(params: Testbed, k2: int, spr: str = SPR_DESIGN) -> Mapping:
    """The pieces of the thesis's observer problem that depend on k_2 only (cached, read-only).

    As :func:`beamlab.observers.design_setup`, but immutable: a mapping proxy whose arrays
    are read-only copies. ``full``: the plant with :data:`DESIGN_FLEX` + k_2 flexible modes
    (AD units, hub-angle normalisation); ``design``: its design model with the two sensors;
    ``K``: Table 4.1's PD row (eq. 4.47); ``C_spr``: Table 4.3's ``spr`` row on the design
    states; ``flex_rad_s``: the design modes' measured frequencies [rad/s].

    Parameters
    ----------
    params : Testbed
    k2 : int
        Unmodelled modes in the true plant, 0–4.
    spr : {"coupled", "decoupled"}

    Returns
    -------
    Mapping
        Read-only ``{"full", "design", "K", "C_spr", "flex_rad_s"}``.

    Raises
    ------
    ValueError
        If k2 is not a whole number from 0 to 4.
    """
    s = core_observers.design_setup(params, k2, spr)
    out = {}
    for key, value in s.items():
        if isinstance(value, np.ndarray):
            value = value.copy()
            value.setflags(write=False)
        out[key] = value
    return MappingProxyType(out)


#: Chapter 7's observer speed range [× the design modes' frequencies] (its log slider) ...
SPEED_RANGE = (0.3, 10.0)
#: ... and its step [decades]: the grid of :func:`speed_grid`.
SPEED_STEP_DECADES = 0.02


def speed_grid() -> np.ndarray:
    """Chapter 7's observer speeds, :data:`SPEED_RANGE` in steps of :data:`SPEED_STEP_DECADES`
    (the explorer's slider positions) [× the design modes' frequencies].

    Returns
    -------
    numpy.ndarray
    """
    lo, hi = np.log10(SPEED_RANGE)
    k = np.arange(int(np.floor((hi - lo) / SPEED_STEP_DECADES + 1e-9)) + 1)
    return 10 ** (lo + SPEED_STEP_DECADES * k)


@dataclass(frozen=True)
class ObserverView:
    """One observer design on one plant: ideal vs actual r → ŷ_spr (eqs 4.53, 4.62)."""

    kind: str
    k2: int
    speed: float
    noise_ratio: float
    freq_hz: np.ndarray
    ideal_mag_db: np.ndarray
    ideal_phase_deg: np.ndarray
    actual_mag_db: np.ndarray
    actual_phase_deg: np.ndarray
    stable: bool
    max_closed_loop_real: float      # rightmost closed-loop pole's real part [rad/s]
    distortion: float                # max |actual/ideal − 1| in DISTORTION_BAND_HZ
    figure_of_merit_normalised: float


@lru_cache(maxsize=16)
def ideal_response(params: Testbed, k2: int, spr: str, f_bytes: bytes) -> np.ndarray:
    """Eq. 4.53 on the grid ``np.frombuffer(f_bytes)`` [Hz] (it does not depend on the
    observer: cached per k₂). Read-only."""
    s = design_setup(params, k2, spr)
    A = np.asarray(s["design"].A) - np.asarray(s["design"].B) @ s["K"][None, :]
    sys = ct.ss(A, s["design"].B, s["C_spr"][None, :], 0)
    out = modal_response(sys, 2 * np.pi * np.frombuffer(f_bytes))
    out.setflags(write=False)
    return out


def observer_view_data(params: Testbed, kind: str, speed: float = 1.5, noise_ratio: float = 1e-4,
                       k2: int = 2, spr: str = SPR_DESIGN, freq_hz=None, *,
                       place_maxiter: int = FAST_PLACE_MAXITER) -> ObserverView:
    """Ideal vs actual r → ŷ_spr for one observer on the plant with ``k2`` unmodelled modes
    (eqs 4.53, 4.62), as chapter 7 shows it.

    Parameters
    ----------
    params : Testbed
    kind : {"place", "lqe", "reduced"}
    speed : float
        Observer speed [× the design modes' frequencies] (place, reduced).
    noise_ratio : float
        LQE sensor-to-process noise ratio [1].
    k2 : int
        Unmodelled modes, 0–4.
    spr : {"coupled", "decoupled"}
    freq_hz : array_like, optional
        Frequency grid [Hz]; default ``FREQ_HZ``.
    place_maxiter : int, keyword-only
        YT sweeps of the pole placement (default :data:`FAST_PLACE_MAXITER`).

    Returns
    -------
    ObserverView

    Raises
    ------
    ValueError
        For an unknown kind or SPR row, a bad speed, noise ratio or k2, or a placement that
        misses its poles.
    """
    if spr not in ("coupled", "decoupled"):
        raise ValueError(f"spr = {spr!r}: choose 'coupled' or 'decoupled'")
    s = design_setup(params, int(k2), spr)
    f = FREQ_HZ if freq_hz is None else np.asarray(freq_hz, float)
    obs = thesis_observer(params, kind, speed, noise_ratio, place_maxiter=place_maxiter)
    # synthesized_output_tf builds the loop (evaluated here at one frequency only); the grid
    # is then evaluated by modal_response, ~20× faster than control.frequency_response's
    # one linear solve per frequency, so that a slider move stays within the kernel budget.
    r1 = synthesized_output_tf(s["full"], DESIGN_FLEX, obs, s["K"], s["C_spr"], [1.0])
    w = 2 * np.pi * f
    actual = modal_response(r1.closed_loop, w)
    ideal = ideal_response(params, int(k2), spr, f.tobytes()) if freq_hz is None \
        else modal_response(r1.ideal_sys, w)
    fom = float(np.min(actual.real))
    r = SynthesizedResponse(w, actual, ideal, r1.closed_loop, r1.ideal_sys, fom,
                            fom / float(np.max(np.abs(ideal))), r1.closed_loop_poles)
    lo, hi = DISTORTION_BAND_HZ

    def db(h):
        return 20 * np.log10(np.abs(h))

    def deg(h):
        return np.degrees(np.unwrap(np.angle(h)))

    return ObserverView(kind, int(k2), float(speed), float(noise_ratio), f, db(r.ideal),
                        deg(r.ideal), db(r.actual), deg(r.actual), r.stable,
                        float(np.max(r.closed_loop_poles.real)),
                        max_relative_distortion(r, lo, hi), r.figure_of_merit_normalised)


# --- the 45° step of §§5.1, 5.3 -----------------------------------------------------------------

#: The step runs' observers: "ideal" is §5.1's (the law reads the true design-mode states);
#: the others are :data:`STATED_OBSERVERS`.
STEP_OBSERVERS = ("ideal", "reduced", "place", "lqe")
CONTROLLERS = ("pd", "pd+spr")
#: Hub Coulomb friction τ_c [N·m] of chapter 8's friction runs — a workbook CHOICE (the
#: thesis prints no friction torque): a round value with which the reduced-order loop of
#: §5.3 stops short of 45° by about the error of Fig. 5.10 (43.1–43.45°).
FRICTION_NM = 0.005
#: Flexible modes of the true plant in the step runs (Table 3.1 measures the damping of six).
N_TRUE_RANGE = (3, 6)
#: Table 3.1's five modes, as the ledger rows of §5.1.
DEFAULT_N_TRUE = PLANT_FLEX
#: The hub step [deg] and its record [s] (Figs 5.2, 5.9: 45°, 6 s at 500 Hz).
STEP_DEG = 45.0
DURATION_S = 6.0


def step_observer(params: Testbed, name: str):
    """The step runs' observer ``name`` (:data:`STEP_OBSERVERS`): ``None`` for ``"ideal"``,
    else the stated design of that kind with :data:`FAST_PLACE_MAXITER` sweeps.

    Raises
    ------
    ValueError
        For a name not in :data:`STEP_OBSERVERS`.
    """
    if name not in STEP_OBSERVERS:
        raise ValueError(f"observer = {name!r}: choose one of {', '.join(STEP_OBSERVERS)}")
    if name == "ideal":
        return None
    d = STATED_OBSERVERS[name]
    return thesis_observer(params, d.kind, d.speed, d.noise_ratio,
                           place_maxiter=FAST_PLACE_MAXITER)


def step_options(*, quantise: bool, friction: bool) -> SimulationOptions:
    """The hardware effects of a step run: 12-bit converters, hub friction :data:`FRICTION_NM`."""
    return SimulationOptions(quantise=bool(quantise),
                             coulomb_friction_nm=FRICTION_NM if friction else 0.0)


def step_settings() -> list[tuple]:
    """Every step setting: (observer, quantise, friction, n_true)."""
    return [(o, q, f, n) for o in STEP_OBSERVERS for q in (False, True) for f in (False, True)
            for n in range(N_TRUE_RANGE[0], N_TRUE_RANGE[1] + 1)]


@lru_cache(maxsize=4)
def precompute_runs(params: Testbed) -> Mapping:
    """Every step setting × controller, read-only ``{(observer, quantise, friction, n_true,
    controller): StepResponse}``, from one :func:`beamlab.simulate.simulate_steps` call (≈ 1 s:
    one pass over the 3001 samples for all 128 runs)."""
    observers = {name: step_observer(params, name) for name in STEP_OBSERVERS}
    keys = [(*s, c) for s in step_settings() for c in CONTROLLERS]
    cases = [StepCase(n_true=n, design_modes=DESIGN_FLEX, observer=observers[o],
                      options=step_options(quantise=q, friction=f), controller=c)
             for o, q, f, n, c in keys]
    with np.errstate(over="ignore", invalid="ignore"):     # an unstable loop may overflow
        runs = simulate_steps(params, cases, step_deg=STEP_DEG, duration_s=DURATION_S)
    return MappingProxyType(dict(zip(keys, runs)))


@lru_cache(maxsize=256)
def step_run(params: Testbed, observer: str = "ideal", *, quantise: bool = False,
             friction: bool = False, n_true: int = DEFAULT_N_TRUE,
             controller: str = "pd") -> StepResponse:
    """One 45° step, 6 s at 500 Hz, by :func:`beamlab.simulate.simulate_step` (cached; with
    the modal states, which :func:`beamlab.animation.slew_animation_html` draws). It never
    reads :func:`precompute_runs`, so a result does not depend on what ran before; a caller
    that wants the table (the chapter-8 explorer) asks for it explicitly.

    Parameters
    ----------
    params : Testbed
    observer : str
        One of :data:`STEP_OBSERVERS`.
    quantise, friction : bool, keyword-only
        12-bit converters; hub friction :data:`FRICTION_NM`.
    n_true : int, keyword-only
        Flexible modes of the true plant, :data:`N_TRUE_RANGE`.
    controller : {"pd", "pd+spr"}, keyword-only

    Returns
    -------
    StepResponse

    Raises
    ------
    ValueError
        For an unknown observer or controller, or n_true outside :data:`N_TRUE_RANGE`.
    """
    if isinstance(n_true, bool) or not isinstance(n_true, (int, np.integer)) \
            or not N_TRUE_RANGE[0] <= n_true <= N_TRUE_RANGE[1]:
        raise ValueError(f"n_true = {n_true!r} flexible modes: choose a whole number from "
                         f"{N_TRUE_RANGE[0]} to {N_TRUE_RANGE[1]}")
    if controller not in CONTROLLERS:
        raise ValueError(f"controller = {controller!r}: choose one of {', '.join(CONTROLLERS)}")
    with np.errstate(over="ignore", invalid="ignore"):     # an unstable loop may overflow
        return simulate_step(params, n_true=int(n_true), design_modes=DESIGN_FLEX,
                             observer=step_observer(params, observer),
                             options=step_options(quantise=quantise, friction=friction),
                             step_deg=STEP_DEG, duration_s=DURATION_S, controller=controller)


def friction_dead_band_deg(params: Testbed, coulomb_friction_nm: float, observer=None,
                           controller: str = "pd", *, design_modes: int = DESIGN_FLEX) -> float:
    r"""Half-width [deg] of the band of hub angles around the reference in which a hub at
    rest stays stuck under Coulomb friction τ_c (the stick rule of
    :func:`beamlab.simulate.simulate_step`: stuck while the motor command is within
    :math:`u_c = \tau_c / (k_{da}k_ak_m)`).

    At rest (hub still, flexible modes decayed) the compensator's command is its DC gain from
    the hub-angle reading times the hub's error, :math:`u = G_\psi(0)\,\Delta\psi` — for the
    ideal observer :math:`K_0/c_{\psi,0}` (the law's rigid-mode gain over the hub angle's
    rigid-mode row); with an observer, ``control.dcgain`` of
    :func:`beamlab.simulate.controller_state_space`, which includes what the observer makes of
    a hub that does not move although a torque is commanded. So
    :math:`|\Delta\psi| \le u_c/|G_\psi(0)|`.

    Parameters
    ----------
    params : Testbed
    coulomb_friction_nm : float
        τ_c [N·m], nonnegative.
    observer : optional
        An observer (e.g. :func:`step_observer`), or None for the ideal one.
    controller : {"pd", "pd+spr"}
    design_modes : int, keyword-only
        Flexible modes of the design model (default :data:`DESIGN_FLEX`).

    Returns
    -------
    float

    Raises
    ------
    ValueError
        For a negative or non-finite friction, or a compensator with a pole at s = 0.
    """
    if not (isinstance(coulomb_friction_nm, (int, float)) and math.isfinite(coulomb_friction_nm)
            and coulomb_friction_nm >= 0):
        raise ValueError(f"coulomb_friction_nm = {coulomb_friction_nm!r} N·m: must be a "
                         "nonnegative number")
    chain = gain_chain(params)
    K, C_spr = design_gains(params, design_modes, controller)
    if observer is None:
        n1 = 2 * (design_modes + 1)
        k = np.ravel(K) + (0 if C_spr is None else np.ravel(C_spr)[:n1])
        c_hub = float(np.asarray(plant(params, design_modes, units="ad",
                                       normalisation="hub_angle",
                                       outputs=["hub_angle"]).C)[0, 0])
        g_hub = k[0] / c_hub
    else:
        ctrl = controller_state_space(observer, K, C_spr)
        A = np.asarray(ctrl.A, float)
        if np.min(np.abs(np.linalg.eigvals(A))) < 1e-9:
            raise ValueError("the compensator has a pole at s = 0: no finite DC gain")
        g = np.asarray(ctrl.dcgain(), float).ravel()
        g_hub = g[list(ctrl.input_labels).index("hub_angle")]
    u_c = coulomb_friction_nm / chain.command_to_torque           # AD units of command
    return math.degrees(u_c / abs(g_hub) / chain.angle_to_ad)
