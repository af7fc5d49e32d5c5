r"""The thesis's published design in one place (Hughes 1992, seed ``000_53b84f25f8cb6385.txt``).

Every chapter, exercise check and ledger row about the slewing beam reads its configuration
from here, never from a constant of its own:

* the sizes: :data:`PLANT_FLEX` flexible modes in the plant the loops are closed around
  (Table 4.2 lists modes 0–5) and :data:`DESIGN_FLEX` in the design model (§4.1: "a four mode
  plant model (eight states)");
* the gains: Table 4.1's PD gains (:func:`table4_1_gains`) and Table 4.3's SPR weights
  (:func:`spr_weights`, with the one inferred scale α_0, :func:`alpha0_inferred`, and the
  workbook's rule for modes beyond the four printed, :data:`EXTRA_MODE_RULE`), of which the
  workbook's SPR controller uses the :data:`SPR_DESIGN` row; Table 4.2's columns beside a
  computed pole table (:func:`pole_table_view`);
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

The core defines none of these: its functions take the sizes, gains and weights as arguments.
Σ_pd is :func:`thesis_pd_system`; Table 4.3's weights become an SPR design in one place
(a private helper), which both :func:`thesis_spr_design` (chapter 6) and
:func:`controller_gains` (the thesis's controller: Table 4.1's PD row and Table 4.3's SPR row
on the design states, for the observers and the step runs) call; the one inferred value,
α_0, is :func:`infer_alpha0`'s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType
from typing import Mapping

import control as ct
import numpy as np

import warnings

from scipy.optimize import brentq
from scipy.signal import place_poles

from . import published
from .observers import (OBSERVER_KINDS, FullStateObserver, SynthesizedResponse, lqe_observer,
                        max_relative_distortion, modal_response, observer_closed_loop,
                        observer_state_space, pole_pairs, reduced_order_observer,
                        rhp_zero_count, synthesized_output_tf, unmodelled_mode_poles)
from .params import Testbed, check_count, testbed
from .pd import ModePole, pd_closed_loop
from .plant import gain_chain, plant, split_modes
from .simulate import (SimulationOptions, StepCase, StepResponse, controller_state_space,
                       simulate_step, simulate_steps)
from .spr import (DESIGNS, SPRDesign, SPRWeights, coupled_spr, feedback_gains, mode_summary,
                  spr_closed_loop, spr_design)
from .tables import Table

__all__ = ["PLANT_FLEX", "DESIGN_FLEX", "SENSORS", "SPR_DESIGN", "EXTRA_MODE_RULE",
           "table4_1_gains", "weights_from_relative", "spr_weights", "alpha0_inferred", "controller_gains",
           "thesis_pd_system", "thesis_spr_design", "pole_table_view", "ALPHA0_QUANTITIES",
           "infer_alpha0", "alpha0_rounding_range", "STATED_DESIGNS", "StatedObserver",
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


#: The rule for a mode beyond the four of Table 4.3 when a design model includes it: L must
#: be positive definite, so it needs a weight; it gets the smallest relative weight printed
#: in either row of Table 4.3, which is 1 (= α_0, the rigid-body mode's weight)
#: (:func:`weights_from_relative`).
EXTRA_MODE_RULE = "smallest printed relative weight (1, i.e. alpha_0)"


def table4_1_gains() -> tuple[float, float]:
    """(p, d) of thesis Table 4.1, read from ``data/published/hughes1992_table4_1.csv``.

    In the thesis's controller units: AD units of command per AD unit of hub angle, and per
    AD unit per second of hub rate (eqs 4.19–4.20 at the thesis's design point).

    Returns
    -------
    tuple of float
        ``(p, d)``.
    """
    row = published.load("hughes1992_table4_1").rows[0]
    return float(row["p"]), float(row["d"])


def _table4_3_relative(design: str) -> np.ndarray:
    if design not in DESIGNS:
        raise ValueError(f"design = {design!r}: choose 'coupled' or 'decoupled' (Table 4.3)")
    t = published.load("hughes1992_table4_3")
    cols = [c for c in t.columns if c.startswith("alpha")]
    return np.array([t.value("design", design, c) for c in cols])


def alpha0_inferred(params: Testbed | None = None) -> float:
    """α_0 of Table 4.3's weights, inferred once (``data/hughes1992.toml`` [other] spr_alpha0).

    Table 4.3 prints only the relative weights α_i/α_0; the absolute scale was inferred from
    Table 4.2 by :func:`infer_alpha0` and recorded.

    Parameters
    ----------
    params : Testbed, optional
        The thesis testbed (default ``hughes1992``).

    Returns
    -------
    float
        α_0 (controller units).

    Raises
    ------
    ValueError
        If the testbed has no recorded ``spr_alpha0``.
    """
    p = testbed("hughes1992") if params is None else params
    if "spr_alpha0" not in p.other:
        raise ValueError(f"testbed {p.name!r} has no [other] spr_alpha0: the SPR weight "
                         "scale is inferred for the thesis testbed only")
    return float(p.other["spr_alpha0"].value)


def weights_from_relative(relative, *, n_flex: int = DESIGN_FLEX,
                          alpha0: float | None = None) -> SPRWeights:
    """Lyapunov weights for modes 0..``n_flex`` from relative weights of the first modes.

    The modes beyond those given get the weight of :data:`EXTRA_MODE_RULE` (α_0 times the
    smallest relative weight printed in Table 4.3, 1); fewer modes take the first ones.

    Parameters
    ----------
    relative : sequence of float
        α_i/α_0 for modes 0, 1, … (as Table 4.3 prints them; relative[0] is normally 1).
    n_flex : int, keyword-only
        Flexible modes of the design model (default :data:`DESIGN_FLEX`).
    alpha0 : float, optional, keyword-only
        The rigid-body weight α_0 (controller units); default :func:`alpha0_inferred`.

    Returns
    -------
    SPRWeights

    Raises
    ------
    ValueError
        If ``n_flex`` is not a whole number ≥ 1, or a weight or ``alpha0`` is not positive.
    """
    check_count("n_flex", n_flex, minimum=1, unit="flexible modes")
    rel = np.atleast_1d(np.asarray(relative, dtype=float))
    smallest = min(float(_table4_3_relative(d).min()) for d in DESIGNS)
    extra = np.full(max(0, n_flex + 1 - rel.size), smallest)
    return SPRWeights.from_relative(np.concatenate([rel, extra])[:n_flex + 1],
                                    alpha0=alpha0_inferred() if alpha0 is None else alpha0)


def spr_weights(design: str = SPR_DESIGN, *, n_flex: int = DESIGN_FLEX,
                alpha0: float | None = None) -> SPRWeights:
    """Table 4.3's Lyapunov weights of ``design`` for modes 0..``n_flex``, absolute (eq. 4.35).

    Parameters
    ----------
    design : {"coupled", "decoupled"}
        Table 4.3's row (eq. 4.41 or 4.43); default :data:`SPR_DESIGN`.
    n_flex : int, keyword-only
        Flexible modes of the design model; default :data:`DESIGN_FLEX`, the modes the table
        prints (0–3, the thesis's four-mode design model). Modes beyond get the weight of
        :data:`EXTRA_MODE_RULE` (α_0 times the smallest printed relative weight, 1); fewer
        modes take the first ones.
    alpha0 : float, optional, keyword-only
        The rigid-body weight α_0 (controller units); default the inferred
        :func:`alpha0_inferred`.

    Returns
    -------
    SPRWeights

    Raises
    ------
    ValueError
        For an unknown design, an ``n_flex`` that is not a whole number ≥ 1, or an ``alpha0``
        that is not positive.
    """
    return weights_from_relative(_table4_3_relative(design), n_flex=n_flex, alpha0=alpha0)


def _spr_design_of(sys_pd: ct.StateSpace, design: str, *, n_design_flex: int = DESIGN_FLEX,
                   alpha0: float | None = None, scaling: str = "eig") -> SPRDesign:
    # The one construction of the thesis's SPR loop: Table 4.3's row on Σ_pd's leading modes.
    weights = spr_weights(design, n_flex=n_design_flex, alpha0=alpha0)
    return spr_design(sys_pd, weights, design, scaling=scaling)


def controller_gains(params: Testbed, controller: str = "pd", *, spr: str = SPR_DESIGN,
                     model=None) -> tuple[np.ndarray, np.ndarray | None]:
    """(K_pd, C_spr) of the thesis's controller: Table 4.1's PD row (eq. 4.25) and, for
    ``"pd+spr"``, Table 4.3's ``spr`` row (eqs 4.38–4.43) on the design states.

    The PD row is :func:`beamlab.spr.feedback_gains`; the SPR row comes from the same
    construction as :func:`thesis_spr_design`'s, around the design model closed by Table
    4.1's gains. The observers' set-up (:func:`design_setup`), the step runs
    (:func:`step_run`, :func:`precompute_runs`) and the stick band
    (:func:`friction_dead_band_deg`) read it.

    Parameters
    ----------
    params : Testbed
        The thesis testbed.
    controller : {"pd", "pd+spr"}
        The PD loop alone, or with the SPR loop.
    spr : {"coupled", "decoupled"}, keyword-only
        Table 4.3's row (default :data:`SPR_DESIGN`).
    model : control.StateSpace, optional, keyword-only
        The design model (default: the :data:`DESIGN_FLEX`-mode plant, AD units, hub-angle
        normalisation).

    Returns
    -------
    tuple
        ``(K, C_spr)``; ``C_spr`` is None for ``"pd"``.

    Raises
    ------
    ValueError
        For an unknown controller or SPR row.
    """
    if controller not in CONTROLLERS:
        raise ValueError(f"controller = {controller!r}: choose one of {', '.join(CONTROLLERS)}")
    if spr not in DESIGNS:
        raise ValueError(f"spr = {spr!r}: choose 'coupled' or 'decoupled' (Table 4.3)")
    kp, kd = table4_1_gains()
    if model is None:
        model = plant(params, DESIGN_FLEX, units="ad", normalisation="hub_angle")
        sys_pd = thesis_pd_system(params, n_flex=DESIGN_FLEX)
    else:
        sys_pd = pd_closed_loop(model, kp, kd)
    K = feedback_gains(model, kp, kd)
    if controller == "pd":
        return K, None
    return K, np.asarray(_spr_design_of(sys_pd, spr).C, float)


# --- the PD-compensated plant Σ_pd of the thesis (eqs 4.28–4.29, Table 4.1) -------------

def thesis_pd_system(params: Testbed | None = None, *,
                     n_flex: int = PLANT_FLEX) -> ct.StateSpace:
    """Σ_pd of eqs 4.28–4.29: the thesis plant in controller units with Table 4.1's PD gains.

    The plant is ``beamlab.plant(params, n_flex, units="ad", normalisation="hub_angle")`` (the
    form of eqs 3.23, 4.25–4.27), the PD gains those of Table 4.1 (cached per testbed and size).

    Parameters
    ----------
    params : Testbed, optional
        The thesis testbed (default ``hughes1992``).
    n_flex : int, keyword-only
        Flexible modes of the plant (default :data:`PLANT_FLEX`, as Table 4.2).

    Returns
    -------
    control.StateSpace
        Input ``reference``, the plant's outputs.
    """
    p = testbed("hughes1992") if params is None else params
    return _thesis_pd_system(p, n_flex)


@lru_cache(maxsize=8)
def _thesis_pd_system(params: Testbed, n_flex: int) -> ct.StateSpace:
    kp, kd = table4_1_gains()
    return pd_closed_loop(plant(params, n_flex, units="ad", normalisation="hub_angle"), kp, kd)


def thesis_spr_design(design: str = SPR_DESIGN, params: Testbed | None = None, *,
                      n_flex: int = PLANT_FLEX, n_design_flex: int = DESIGN_FLEX,
                      alpha0: float | None = None, scaling: str = "eig") -> SPRDesign:
    """The thesis's SPR design: Table 4.3's weights on the four-mode design model (§4.1),
    around Σ_pd of Table 4.1 (:func:`thesis_pd_system`).

    Parameters
    ----------
    design : {"coupled", "decoupled"}
        Table 4.3's row, the synthesis of eq. 4.41 or 4.43 (default :data:`SPR_DESIGN`).
    params : Testbed, optional
        The thesis testbed (default ``hughes1992``).
    n_flex : int, keyword-only
        Flexible modes of Σ_pd (default :data:`PLANT_FLEX`, as Table 4.2).
    n_design_flex : int, keyword-only
        Flexible modes of the design model (default :data:`DESIGN_FLEX`).
    alpha0 : float, optional, keyword-only
        The weights' scale (default :func:`alpha0_inferred`).
    scaling : {"eig", "own_mode"}, keyword-only
        The decoupled design's column scaling (:func:`beamlab.spr.modal_form`).

    Returns
    -------
    SPRDesign

    Raises
    ------
    ValueError
        For an unknown design or scaling, or a design model larger than Σ_pd.
    """
    return _spr_design_of(thesis_pd_system(params, n_flex=n_flex), design,
                          n_design_flex=n_design_flex, alpha0=alpha0, scaling=scaling)


_TABLE4_2_COLUMNS = {"ol": ("f_ol_hz", "zeta_ol", "tau_ol_s"),
                     "pd": ("f_pd_hz", "zeta_pd", "tau_pd_s"),
                     "spr": ("f_spr_hz", "zeta_spr", "tau_spr_s")}


def pole_table_view(poles: list[ModePole], *, compare: str | None = "pd",
                    caption: str = "") -> Table:
    """A :class:`beamlab.tables.Table` of labelled poles, beside a column of thesis Table 4.2.

    Real poles show a time constant only, as Table 4.2 does.

    Parameters
    ----------
    poles : list of ModePole
        From :func:`beamlab.pd.pole_table`.
    compare : {"pd", "ol", "spr"} or None, keyword-only
        Which of Table 4.2's columns (open loop, PD, PD + SPR) to set beside the computed
        values, read from ``data/published/hughes1992_table4_2.csv``; None for none.
    caption : str, keyword-only
        The table's caption (default: one naming the comparison).

    Returns
    -------
    beamlab.tables.Table

    Raises
    ------
    ValueError
        For an unknown ``compare``.
    """
    if compare is not None and compare not in _TABLE4_2_COLUMNS:
        raise ValueError(f"compare = {compare!r}: choose 'pd', 'ol', 'spr' or None")
    t = published.load("hughes1992_table4_2") if compare else None
    keys = {r["mode"] for r in t.rows} if t else set()
    rows = []
    for mp in poles:
        row = [mp.mode, None if mp.is_real else mp.freq_hz,
               None if mp.is_real else mp.damping_ratio, mp.time_constant_s]
        if t is not None:
            row += [t.text("mode", mp.mode, c) or None if mp.mode in keys else None
                    for c in _TABLE4_2_COLUMNS[compare]]
        rows.append(row)
    columns = ["mode", "f (Hz)", "ζ", "τ (s)"]
    formats = ["s", "#.4g", "#.3g", "#.3g"]
    if t is not None:
        columns += ["thesis f", "thesis ζ", "thesis τ"]
        formats += ["s", "s", "s"]
    return Table(columns, rows, formats, caption=caption or (
        "Closed-loop poles by mode" + (f" beside thesis Table 4.2 ({compare} column)"
                                       if t is not None else "")))


# --- the one inference (α_0 of Table 4.3, from Table 4.2) --------------------------------------------------------------------

#: What :func:`infer_alpha0` can match: Table 4.2's PD + SPR damping ratio of a flexible mode
#: (column ``zeta_spr``) or time constant of any mode (``tau_spr_s``; mode 0's slowest pole).
ALPHA0_QUANTITIES = {"damping_ratio": "zeta_spr", "time_constant_s": "tau_spr_s"}


def infer_alpha0(params: Testbed | None = None, *, mode: int = 2, target: float | None = None,
                 quantity: str = "damping_ratio") -> float:
    r"""α_0 from one published number: Table 4.2's PD + SPR damping ratio of ``mode`` (2).

    With the coupled design of Table 4.3's relative weights on the four-mode design model
    around Σ_pd (Table 4.1, five flexible modes), the damping ratio of mode 2 rises with α_0
    from its PD value 0.066 (α_0 → 0); the α_0 giving the printed 0.133 is found by root
    finding. Mode 2's damping is the most informative of Table 4.2's SPR column: the SPR loop
    moves it most (×2) and it is printed to three digits, so its rounding fixes α_0 most
    tightly (:func:`alpha0_rounding_range` gives the band for any candidate number). This is
    the one value recorded in ``data/hughes1992.toml``; everything else is a prediction.

    Parameters
    ----------
    params : Testbed, optional
        The thesis testbed (default ``hughes1992``).
    mode : int, keyword-only
        Table 4.2's mode whose PD + SPR number is matched (default 2).
    target : float, optional, keyword-only
        The value to match (damping ratio, or time constant in s); default Table 4.2's
        printed one.
    quantity : {"damping_ratio", "time_constant_s"}, keyword-only
        Which of Table 4.2's columns (:data:`ALPHA0_QUANTITIES`); mode 0 has only a time
        constant.

    Returns
    -------
    float
        α_0 in controller units.

    Raises
    ------
    ValueError
        For an unknown quantity, a mode the quantity does not exist for, or a target that no
        α_0 in 10⁻³ … 10 reaches.
    """
    if quantity not in ALPHA0_QUANTITIES:
        raise ValueError(f"quantity = {quantity!r}: choose one of {tuple(ALPHA0_QUANTITIES)}")
    if quantity == "damping_ratio" and mode == 0:
        raise ValueError("mode = 0 has no damping ratio in Table 4.2 (two real poles): use "
                         "quantity='time_constant_s'")
    p = testbed("hughes1992") if params is None else params
    if target is None:
        target = published.load("hughes1992_table4_2").value("mode", mode,
                                                            ALPHA0_QUANTITIES[quantity])
    sys_pd = thesis_pd_system(p)
    rel = spr_weights("coupled", alpha0=1.0)

    def excess(log_a0: float) -> float:
        s = mode_summary(spr_closed_loop(coupled_spr(sys_pd, rel.scaled(10.0 ** log_a0))).A,
                         n_flex=sys_pd.nstates // 2 - 1)
        return getattr(s, quantity)[mode] - target

    lo, hi = -3.0, 1.0
    if quantity == "damping_ratio":
        hi = 0.0                     # as recorded; ζ_3 peaks and falls again at large α_0
    if excess(lo) * excess(hi) > 0:
        unit = " s" if quantity == "time_constant_s" else ""
        raise ValueError(f"target = {target:g}{unit} ({quantity} of mode {mode}): no alpha_0 "
                         f"from {10 ** lo:g} to {10 ** hi:g} gives it")
    return float(10.0 ** brentq(excess, lo, hi, xtol=1e-10))


def alpha0_rounding_range(params: Testbed | None = None, *, mode: int = 2,
                          quantity: str = "damping_ratio") -> tuple[float, float]:
    """The α_0 allowed by the printed rounding of one Table 4.2 PD + SPR number.

    The printed value ± half a unit of its last digit (:func:`beamlab.published.half_unit`)
    is matched as in :func:`infer_alpha0`; the more digits a number has and the more the SPR
    loop moves it, the tighter the band.

    Parameters
    ----------
    params : Testbed, optional
        The thesis testbed (default ``hughes1992``).
    mode : int, keyword-only
        Table 4.2's mode (default 2).
    quantity : {"damping_ratio", "time_constant_s"}, keyword-only
        Which of Table 4.2's columns (:data:`ALPHA0_QUANTITIES`).

    Returns
    -------
    (float, float)
        The smallest and largest α_0 (controller units).

    Raises
    ------
    ValueError
        As :func:`infer_alpha0`.
    """
    if quantity not in ALPHA0_QUANTITIES:
        raise ValueError(f"quantity = {quantity!r}: choose one of {tuple(ALPHA0_QUANTITIES)}")
    printed = published.load("hughes1992_table4_2").text("mode", mode,
                                                         ALPHA0_QUANTITIES[quantity])
    h = published.half_unit(printed)
    ends = [infer_alpha0(params, mode=mode, target=float(printed) + s * h, quantity=quantity)
            for s in (-1, 1)]
    return min(ends), max(ends)




# --- the stated observers (§§4.6, 5.2; the thesis prints none) -------------------------------

#: The stated observer choices of chapters 7–8 and of the ledger rows: label, kind, speed
#: (× the design modes' frequencies), LQE sensor-to-process noise ratio.
STATED_DESIGNS = (("pole placement, poles 1.5x", "place", 1.5, 1e-4),
                  ("LQE, noise ratio 1e-4", "lqe", 1.0, 1e-4),
                  ("reduced order, poles 0.5x", "reduced", 0.5, 1e-4))

# --- the observer problem (§§4.6, 5.2) and the scan over its unprinted choices ---------------

#: The testbed's sensors (AD units), what every observer reads.
SENSORS = ("hub_angle", "gauge0")
#: Damping ratio of every observer pole pair (a choice: the thesis prints none).
OBSERVER_ZETA = 0.7
#: Reference frequency [Hz] of the full-order observer's rigid-body pair (the rigid mode has
#: no natural frequency of its own; a choice).
RIGID_REFERENCE_HZ = 2.0
#: The band where the distortion is judged [Hz] (the thesis's bandwidth of interest).
DISTORTION_BAND_HZ = (0.5, 20.0)
#: The frequency grid of the responses [Hz], 0.1–1000 Hz as Figs 5.4–5.6.
FREQ_HZ = np.logspace(-1, 3, 401)
#: Sweeps of scipy's YT pole placement (its default, as ``control.place``): with two sensors
#: the poles leave L free, and YT spends the freedom on robustness; fewer sweeps (the
#: explorer's 3) give a slightly different L for the same poles.
PLACE_MAXITER = 30
#: Unmodelled modes in the scans (modes 4–5 of Table 3.1, the ones Table 4.2 lists).
SCAN_K2 = 2
#: The ledger's scan grid: speeds 0.3–9.5 × the design modes' frequencies in steps of 0.1
#: decade (every fifth position of chapter 7's slider) ...
SCAN_SPEEDS = 10 ** (np.log10(0.3) + 0.1 * np.arange(16))
#: ... and LQE sensor-to-process noise ratios 1e-8–1e2 in steps of 0.5 decade.
SCAN_NOISE_RATIOS = np.logspace(-8, 2, 21)


def _sensor_model(sys: ct.StateSpace) -> ct.StateSpace:
    idx = [list(sys.output_labels).index(s) for s in SENSORS]
    return ct.ss(sys.A, sys.B, np.asarray(sys.C)[idx], np.zeros((len(idx), 1)),
                 states=sys.state_labels, inputs=sys.input_labels, outputs=list(SENSORS))


@lru_cache(maxsize=16)
def design_setup(params: Testbed, k2: int, spr: str = SPR_DESIGN) -> Mapping:
    """The pieces of the thesis's observer problem that depend on k_2 only (cached, read-only).

    ``full``: the plant with :data:`DESIGN_FLEX` + k_2 flexible modes (AD units, hub-angle
    normalisation; a mode beyond Table 3.1's measured damping gets the smallest measured
    ratio); ``design``: its design model with the two sensors; ``K``: Table 4.1's PD row
    (eq. 4.47) and ``C_spr``: Table 4.3's ``spr`` row (coupled, eq. 4.41, or decoupled, eq.
    4.43) on the design states, both from :func:`controller_gains` on that design model;
    ``flex_rad_s``: the design modes' measured frequencies [rad/s]. A mapping proxy whose
    arrays are read-only.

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
        If k2 is not a whole number from 0 to 4, or for an unknown SPR row.
    """
    check_count("k2", k2, minimum=0, maximum=4, unit="unmodelled modes",
                rule="choose a whole number from 0 to 4")
    n = DESIGN_FLEX + int(k2)
    measured = list(params.measured_damping_ratio)
    damping = None if n <= len(measured) else measured + [min(measured)] * (n - len(measured))
    full = plant(params, n, units="ad", normalisation="hub_angle", damping=damping)
    modelled = split_modes(full, DESIGN_FLEX).modelled if k2 else full
    K, c_spr = controller_gains(params, "pd+spr", spr=spr, model=modelled)
    out = dict(full=full, design=_sensor_model(modelled), K=K, C_spr=c_spr,
               flex_rad_s=2 * np.pi * np.asarray(params.measured_freq_hz[:DESIGN_FLEX]))
    for value in out.values():
        if isinstance(value, np.ndarray):
            value.setflags(write=False)
    return MappingProxyType(out)


def _check_speed(speed) -> float:
    try:
        x = float(speed)
    except (TypeError, ValueError):
        x = float("nan")
    if not np.isfinite(x) or x <= 0:
        raise ValueError(f"speed = {speed!r} × the design modes' frequencies: must be "
                         "positive and finite")
    return x


@lru_cache(maxsize=1024)
def _placed(params: Testbed, speed: float, maxiter: int) -> FullStateObserver:
    d = design_setup(params, 0)["design"]
    A, B, C = (np.asarray(m, float) for m in (d.A, d.B, d.C))
    poles = np.asarray(pole_pairs(np.r_[speed * 2 * np.pi * RIGID_REFERENCE_HZ,
                                        speed * design_setup(params, 0)["flex_rad_s"]],
                                  OBSERVER_ZETA))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")         # YT's robustness objective, not the poles
        L = place_poles(A.T, C.T, poles, method="YT", maxiter=maxiter).gain_matrix.T
    A_o = A - L @ C
    got = np.linalg.eigvals(A_o)
    far = max(np.min(np.abs(got - p)) / abs(p) for p in poles)
    if far > 1e-6:
        raise ValueError(f"pole placement at speed = {speed:g} × the mode frequencies missed "
                         f"the poles by {far:.2g} (relative): the gains are too large")
    n = A.shape[0]
    sys = observer_state_space(A_o, np.hstack([B, L]), np.eye(n), np.zeros((n, 1 + C.shape[0])), d,
                       [f"{x}_hat" for x in d.state_labels], "place_observer")
    return FullStateObserver("place", d, L, sys, got)


def thesis_observer(params: Testbed, kind: str, speed: float = 1.5, noise_ratio: float = 1e-4,
                    *, place_maxiter: int = PLACE_MAXITER):
    """An observer of ``kind`` for the thesis's k_1 = 3 design model (hub angle, gauge #0).

    Pole placement and reduced order put pole pairs of damping ratio :data:`OBSERVER_ZETA` at
    ``speed`` × the design modes' measured frequencies (the full-order observer's extra
    rigid-body pair at ``speed`` × :data:`RIGID_REFERENCE_HZ`); the LQE takes unit process
    noise on the command and ``noise_ratio`` on each sensor. The thesis prints none of this.

    Parameters
    ----------
    params : Testbed
    kind : {"place", "lqe", "reduced"}
    speed : float
        Multiple of the design modes' frequencies (place, reduced; ignored by the LQE).
    noise_ratio : float
        Sensor-to-process noise intensity ratio (LQE only).
    place_maxiter : int, keyword-only
        Sweeps of the YT placement (cached per speed); the default is the accurate setting.

    Returns
    -------
    FullStateObserver or ReducedOrderObserver

    Raises
    ------
    ValueError
        For an unknown kind, a speed or noise ratio that is not positive, a placement that
        misses its poles or a singular reduced-order [C_1; T].
    """
    if kind not in OBSERVER_KINDS:
        raise ValueError(f"kind = {kind!r}: choose one of {OBSERVER_KINDS}")
    s = design_setup(params, 0)
    if kind == "lqe":
        return lqe_observer(s["design"], 1.0, float(noise_ratio))
    x = _check_speed(speed)
    if kind == "place":
        check_count("place_maxiter", place_maxiter, minimum=1, rule="a whole number ≥ 1")
        return _placed(params, float(f"{x:.6g}"), int(place_maxiter))
    return reduced_order_observer(s["design"], pole_pairs(x * s["flex_rad_s"], OBSERVER_ZETA))


@dataclass(frozen=True)
class ObserverDesign:
    """One observer design of the scan, with k_2 unmodelled modes in the true plant.

    ``setting`` is the speed (× the design modes' frequencies; place, reduced) or the LQE
    noise ratio. ``stable``: the loop of eq. 4.62 (plant + observer + PD on the estimate),
    in which T(s) = r → ŷ_spr is measured, is stable; ``distortion`` is max |T/T_ideal − 1|
    in :data:`DISTORTION_BAND_HZ` and ``figure_of_merit`` eq. 4.66 normalised by
    max |T_ideal| (both for the coupled row, on :data:`FREQ_HZ`); ``rhp_zeros_coupled`` and
    ``rhp_zeros_decoupled`` count the right-half-plane zeros of T for each of Table 4.3's
    rows. ``spr_loop_stable``: the PD + SPR loop closed on the estimate (coupled row, eq.
    4.42) is stable; ``spr_freq_hz`` and ``spr_damping`` are its modes 4 and 5 (the
    unmodelled ones), keyed by mode number (NaN where a mode could not be told apart).
    """

    kind: str
    setting: float
    stable: bool
    distortion: float
    figure_of_merit: float
    rhp_zeros_coupled: int
    rhp_zeros_decoupled: int
    spr_loop_stable: bool
    spr_freq_hz: tuple[tuple[int, float], ...]
    spr_damping: tuple[tuple[int, float], ...]

    def rhp_zeros(self, spr: str) -> int:
        """Right-half-plane zeros of T for the ``spr`` row ("coupled" or "decoupled")."""
        if spr not in ("coupled", "decoupled"):
            raise ValueError(f"spr = {spr!r}: choose 'coupled' or 'decoupled'")
        return self.rhp_zeros_coupled if spr == "coupled" else self.rhp_zeros_decoupled

    def spr_mode(self, quantity: str, mode: int) -> float:
        """``"freq_hz"``, ``"damping"`` or ``"tau_s"`` (1/(ζω)) of unmodelled mode 4 or 5
        under PD + SPR on the estimate."""
        f, z = dict(self.spr_freq_hz)[mode], dict(self.spr_damping)[mode]
        if quantity == "freq_hz":
            return f
        if quantity == "damping":
            return z
        if quantity == "tau_s":
            return 1.0 / (z * 2 * np.pi * f)
        raise ValueError(f"quantity = {quantity!r}: choose 'freq_hz', 'damping' or 'tau_s'")


def evaluate_design(params: Testbed, kind: str, setting: float, *, k2: int = SCAN_K2,
                    place_maxiter: int = PLACE_MAXITER) -> ObserverDesign:
    """The numbers of :class:`ObserverDesign` for one observer (``setting``: speed or, for
    the LQE, noise ratio), on the plant with ``k2`` unmodelled modes.

    Raises
    ------
    ValueError
        Where :func:`thesis_observer` cannot build the observer.
    """
    o = (thesis_observer(params, "lqe", noise_ratio=setting) if kind == "lqe"
         else thesis_observer(params, kind, setting, place_maxiter=place_maxiter))
    sc, sd = design_setup(params, int(k2), "coupled"), design_setup(params, int(k2), "decoupled")
    loop_c = observer_closed_loop(sc["full"], DESIGN_FLEX, o, sc["K"], sc["C_spr"])
    loop_d = observer_closed_loop(sd["full"], DESIGN_FLEX, o, sd["K"], sd["C_spr"])
    w = 2 * np.pi * FREQ_HZ
    actual = modal_response(loop_c, w)
    A1, B1 = np.asarray(sc["design"].A), np.asarray(sc["design"].B)
    ideal = modal_response(ct.ss(A1 - B1 @ sc["K"][None, :], B1, sc["C_spr"][None, :], 0), w)
    lo, hi = DISTORTION_BAND_HZ
    band = (FREQ_HZ >= lo) & (FREQ_HZ <= hi)
    spr_loop = observer_closed_loop(sc["full"], DESIGN_FLEX, o, sc["K"] + sc["C_spr"],
                                    sc["C_spr"])
    A_spr = np.asarray(spr_loop.A)
    modes = [DESIGN_FLEX + 1 + j for j in range(int(k2))]
    poles = unmodelled_mode_poles(A_spr, modes)
    return ObserverDesign(
        kind, float(setting),
        bool(np.all(np.linalg.eigvals(np.asarray(loop_c.A)).real < 0)),
        float(np.max(np.abs(actual[band] / ideal[band] - 1))),
        float(np.min(actual.real) / np.max(np.abs(ideal))),
        rhp_zero_count(loop_c), rhp_zero_count(loop_d),
        bool(np.all(np.linalg.eigvals(A_spr).real < 0)),
        tuple((m, abs(s) / (2 * np.pi)) for m, s in poles.items()),
        tuple((m, -s.real / abs(s)) for m, s in poles.items()))


def _rank_range(values: dict, kind: str, larger_is_better: bool) -> tuple[int, int]:
    sign = -1.0 if larger_is_better else 1.0
    own = sign * np.asarray(values[kind])
    lo = hi = 1
    for other, v in values.items():
        if other == kind:
            continue
        v = sign * np.asarray(v)
        lo += int(v.max() < own.min())         # even its worst beats our best
        hi += int(v.min() < own.max())         # its best beats our worst
    return lo, hi


@dataclass(frozen=True)
class ObserverScan:
    """Every observer design scanned (:func:`observer_scan`): ``designs`` in scan order,
    ``failed`` the (kind, setting) pairs no observer could be built for, ``k2`` the
    unmodelled modes, ``speeds`` and ``noise_ratios`` the grids."""

    designs: tuple[ObserverDesign, ...]
    failed: tuple[tuple[str, float], ...]
    k2: int
    speeds: tuple[float, ...]
    noise_ratios: tuple[float, ...]

    def of_kind(self, kind: str, *, stable: bool = True, loop: str = "pd") -> list:
        """The designs of ``kind`` (``stable=True``: only those whose ``loop`` is stable:
        ``"pd"``, the loop of eq. 4.62, or ``"spr"``, PD + SPR on the estimate)."""
        if kind not in OBSERVER_KINDS:
            raise ValueError(f"kind = {kind!r}: choose one of {OBSERVER_KINDS}")
        if loop not in ("pd", "spr"):
            raise ValueError(f"loop = {loop!r}: choose 'pd' or 'spr'")
        ok = (lambda d: d.stable) if loop == "pd" else (lambda d: d.spr_loop_stable)
        return [d for d in self.designs if d.kind == kind and (ok(d) or not stable)]

    def best(self, kind: str, by: str = "distortion") -> ObserverDesign:
        """The stable design of ``kind`` that distorts least (``by="distortion"``) or has
        the largest figure of merit (``by="figure_of_merit"``, eq. 4.66)."""
        d = self.of_kind(kind)
        if by == "distortion":
            return min(d, key=lambda x: x.distortion)
        if by == "figure_of_merit":
            return max(d, key=lambda x: x.figure_of_merit)
        raise ValueError(f"by = {by!r}: choose 'distortion' or 'figure_of_merit'")

    def rank_range(self, kind: str, by: str = "distortion") -> tuple[int, int]:
        """The best and worst rank (1 = least distortion, or largest figure of merit) that
        ``kind`` can take when each kind takes any of its stable designs."""
        if by not in ("distortion", "figure_of_merit"):
            raise ValueError(f"by = {by!r}: choose 'distortion' or 'figure_of_merit'")
        values = {k: [getattr(d, by) for d in self.of_kind(k)] for k in OBSERVER_KINDS}
        return _rank_range(values, kind, by == "figure_of_merit")

    def order_fraction(self, order=("reduced", "place", "lqe"), by: str = "distortion") -> float:
        """The share of the triples (one stable design of each kind) ranked in ``order``
        (best first): the thesis's order is reduced order, pole placement, LQE (§5.2)."""
        sign = -1.0 if by == "figure_of_merit" else 1.0
        a, b, c = (np.sort(sign * np.array([getattr(d, by) for d in self.of_kind(k)]))
                   for k in order)
        # for each middle value m: (#a < m) × (#c > m)
        n = np.sum(np.searchsorted(a, b, side="left") * (c.size - np.searchsorted(c, b, "right")))
        return float(n) / (a.size * b.size * c.size)

    def settings_text(self, kind: str, designs) -> str:
        """The settings of ``designs`` (of ``kind``) as runs of neighbouring grid points,
        e.g. ``"0.3-0.754x, 4.75x"`` (speeds) or ``"noise ratio 1e-08-0.1"`` (LQE); ``"none"``
        when there are none."""
        grid = self.noise_ratios if kind == "lqe" else self.speeds
        chosen = [d.setting for d in designs if d.kind == kind]
        idx = [i for i, x in enumerate(grid) if any(abs(x - c) <= 1e-9 * x for c in chosen)]
        unit = "" if kind == "lqe" else "x"
        runs, start = [], None
        for j, i in enumerate(idx):
            if start is None:
                start = i
            if j + 1 == len(idx) or idx[j + 1] != i + 1:
                runs.append(f"{grid[start]:.3g}{unit}" if start == i
                            else f"{grid[start]:.3g}-{grid[i]:.3g}{unit}")
                start = None
        if not runs:
            return "none"
        return ("noise ratio " if kind == "lqe" else "") + ", ".join(runs)

    def rhp_zero_range(self, spr: str, kinds=OBSERVER_KINDS) -> tuple[int, int]:
        """(min, max) right-half-plane zeros of T for the ``spr`` row over the stable designs
        of ``kinds``."""
        n = [d.rhp_zeros(spr) for k in kinds for d in self.of_kind(k)]
        return min(n), max(n)

    def spr_mode_range(self, quantity: str, mode: int, kinds=OBSERVER_KINDS
                       ) -> tuple[float, float]:
        """(min, max) of an unmodelled mode's ``quantity`` (see
        :meth:`ObserverDesign.spr_mode`) under PD + SPR on the estimate, over the designs of
        ``kinds`` whose PD + SPR loop is stable (NaNs skipped)."""
        v = np.array([d.spr_mode(quantity, mode) for k in kinds
                      for d in self.of_kind(k, loop="spr")])
        v = v[np.isfinite(v)]
        return float(v.min()), float(v.max())


def observer_scan(params: Testbed, *, speeds=None, noise_ratios=None, k2: int = SCAN_K2,
                  place_maxiter: int = PLACE_MAXITER, progress=None) -> ObserverScan:
    """Every observer on a grid of its unprinted choices (:func:`evaluate_design`).

    Pole placement and reduced order over ``speeds`` (default :data:`SCAN_SPEEDS`), the LQE
    over ``noise_ratios`` (default :data:`SCAN_NOISE_RATIOS`); ζ_o, the rigid-body reference,
    the reduced-order G and the LQE's process noise stay as :func:`thesis_observer` sets them.

    Parameters
    ----------
    params : Testbed
    speeds, noise_ratios : sequence of float, optional, keyword-only
    k2 : int
        Unmodelled modes in the true plant (default 2, modes 4–5).
    place_maxiter : int
        As for :func:`thesis_observer`.
    progress : None, True or callable
        ``True`` shows a progress bar (:func:`beamlab.progress.progress_bar`); a callable
        is called as ``progress(done)`` after each design.

    Returns
    -------
    ObserverScan

    Raises
    ------
    ValueError
        For an empty or non-positive grid.
    """
    from .progress import progress_bar
    grids = {}
    for name, g, default in (("speeds", speeds, SCAN_SPEEDS),
                             ("noise_ratios", noise_ratios, SCAN_NOISE_RATIOS)):
        v = np.atleast_1d(np.asarray(default if g is None else g, dtype=float))
        if v.size == 0 or not np.all(np.isfinite(v)) or np.any(v <= 0):
            raise ValueError(f"{name} = {g!r}: a non-empty grid of positive numbers is needed")
        grids[name] = tuple(float(x) for x in v)
    plan = ([("place", x) for x in grids["speeds"]]
            + [("lqe", x) for x in grids["noise_ratios"]]
            + [("reduced", x) for x in grids["speeds"]])
    report = progress_bar(len(plan), "observer designs") if progress is True else progress
    designs, failed = [], []
    for i, (kind, x) in enumerate(plan):
        try:
            designs.append(evaluate_design(params, kind, x, k2=k2, place_maxiter=place_maxiter))
        except ValueError:          # an unreachable placement or a singular [C_1; T]
            failed.append((kind, x))
        if report is not None:
            report(i + 1)
    return ObserverScan(tuple(designs), tuple(failed), int(k2), grids["speeds"],
                        grids["noise_ratios"])


@lru_cache(maxsize=4)
def ledger_scan(params: Testbed) -> ObserverScan:
    """:func:`observer_scan` on the ledger's grid (:data:`SCAN_SPEEDS`,
    :data:`SCAN_NOISE_RATIOS`, k_2 = 2, accurate placement), cached."""
    return observer_scan(params)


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
    K, C_spr = controller_gains(params, controller, model=plant(
        params, design_modes, units="ad", normalisation="hub_angle"))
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
