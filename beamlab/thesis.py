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
from dataclasses import dataclass, replace
from functools import lru_cache
from types import MappingProxyType
from typing import Mapping

import control as ct
import numpy as np
from scipy.optimize import brentq

from .cache import persistent
from . import published
from .observers import (OBSERVER_KINDS, PLACE_MAXITER, FullStateObserver, SynthesizedResponse,
                        ideal_output_system, lqe_observer, max_relative_distortion,
                        modal_response, observer_closed_loop, place_observer, pole_pairs,
                        reduced_order_observer, rhp_zero_count, synthesized_output_tf,
                        unmodelled_mode_poles)
from .params import Testbed, check_count, testbed
from .pd import ModePole, pd_closed_loop
from .plant import gain_chain, plant, split_modes
from .responses import TimeResponse
from .simulate import (LoopGains, SimulationOptions, StepCase, controller_state_space,
                       simulate_step, simulate_steps)
from .spr import (DESIGNS, SPRDesign, SPRWeights, coupled_spr, feedback_gains, mode_summary,
                  spr_closed_loop, spr_design)
from .tables import Table

__all__ = ["PLANT_FLEX", "DESIGN_FLEX", "SPR_DESIGN", "EXTRA_MODE_RULE", "table4_1_gains",
           "weights_from_relative", "spr_weights", "alpha0_inferred", "controller_gains",
           "thesis_pd_system", "thesis_spr_design", "pole_table_view", "ALPHA0_QUANTITIES",
           "infer_alpha0", "alpha0_rounding_range",
           # the observers (§§4.6, 5.2)
           "STATED_DESIGNS", "StatedObserver", "STATED_OBSERVERS", "SENSORS", "OBSERVER_ZETA",
           "RIGID_REFERENCE_HZ", "DISTORTION_BAND_HZ", "FREQ_HZ", "FAST_PLACE_MAXITER",
           "SCAN_K2", "SCAN_SPEEDS", "SCAN_NOISE_RATIOS", "SPEED_RANGE", "SPEED_STEP_DECADES",
           "NOISE_RANGE", "design_setup", "thesis_observer", "ObserverDesign", "evaluate_design",
           "ScanSeries", "ObserverScan", "observer_scan", "ledger_scan", "stated_designs",
           "speed_grid", "ObserverView", "observer_view_data",
           # the step runs
           "STEP_OBSERVERS", "CONTROLLERS", "FRICTION_NM",
           "N_TRUE_RANGE", "DEFAULT_N_TRUE", "STEP_DEG", "DURATION_S", "step_observer",
           "step_gains", "step_options", "step_settings", "precompute_runs", "step_run",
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

# --- the observer problem (§§4.6, 5.2) and the scan over its unprinted choices ---------------


def _read_only(a) -> np.ndarray:
    a = np.asarray(a)
    a.setflags(write=False)
    return a


#: The testbed's sensors (AD units), what every observer reads.
SENSORS = ("hub_angle", "gauge0")
#: Damping ratio of every observer pole pair (a choice: the thesis prints none).
OBSERVER_ZETA = 0.7
#: Reference frequency [Hz] of the full-order observer's rigid-body pair (the rigid mode has
#: no natural frequency of its own; a choice).
RIGID_REFERENCE_HZ = 2.0
#: The band where the distortion is judged [Hz] (the thesis's bandwidth of interest).
DISTORTION_BAND_HZ = (0.5, 20.0)
#: The frequency grid of the responses [Hz], 0.1–1000 Hz as Figs 5.4–5.6 (read-only).
FREQ_HZ = _read_only(np.logspace(-1, 3, 401))
#: Sweeps of the YT pole placement that chapter 7's explorer asks for by name, and chapter 8's
#: step runs: ≈ 8 ms against ≈ 130 ms for the accurate
#: :data:`beamlab.observers.PLACE_MAXITER`, the default everywhere else (the exercise checks,
#: the ledger, chapter 7's figures and scan). With two sensors the poles leave L free and YT
#: spends the freedom on robustness, so fewer sweeps give a slightly different L for the same
#: poles; ``tests/test_observers.py`` checks on the ledger's grid that the verdicts agree.
FAST_PLACE_MAXITER = 3
#: Unmodelled modes in the scans (modes 4–5 of Table 3.1, the ones Table 4.2 lists).
SCAN_K2 = 2
#: The ledger's scan grid: speeds 0.3–9.5 × the design modes' frequencies in steps of 0.1
#: decade (every fifth position of chapter 7's slider) ...
SCAN_SPEEDS = _read_only(10 ** (np.log10(0.3) + 0.1 * np.arange(16)))
#: ... and LQE sensor-to-process noise ratios 1e-8–1e2 in steps of 0.5 decade.
SCAN_NOISE_RATIOS = _read_only(np.logspace(-8, 2, 21))
#: Chapter 7's observer speed range [× the design modes' frequencies] (its log slider) ...
SPEED_RANGE = (0.3, 10.0)
#: ... and its step [decades]: the grid of :func:`speed_grid`.
SPEED_STEP_DECADES = 0.02
#: Chapter 7's range of LQE sensor-to-process noise ratios [1] (its log slider and its scan).
NOISE_RANGE = (1e-8, 1e2)


def _check_spr(spr) -> str:
    if spr not in ("coupled", "decoupled"):
        raise ValueError(f"spr = {spr!r}: choose 'coupled' or 'decoupled' (Table 4.3)")
    return spr


def _positive(name: str, value, unit: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        x = float("nan")
    if not np.isfinite(x) or x <= 0:
        raise ValueError(f"{name} = {value!r} {unit}: must be positive and finite")
    return x


def _sensor_model(sys: ct.StateSpace) -> ct.StateSpace:
    idx = [list(sys.output_labels).index(s) for s in SENSORS]
    return ct.ss(sys.A, sys.B, np.asarray(sys.C)[idx], np.zeros((len(idx), 1)),
                 states=sys.state_labels, inputs=sys.input_labels, outputs=list(SENSORS))


@lru_cache(maxsize=16)
def _observer_problem(params: Testbed, k2: int, spr: str) -> tuple:
    """(full plant, design model, K, C_spr, flex_rad_s) of :func:`design_setup`; the arrays
    read-only, the two systems only ever handed out as copies."""
    n = DESIGN_FLEX + k2
    measured = list(params.measured_damping_ratio)
    damping = None if n <= len(measured) else measured + [min(measured)] * (n - len(measured))
    full = plant(params, n, units="ad", normalisation="hub_angle", damping=damping)
    modelled = split_modes(full, DESIGN_FLEX).modelled if k2 else full
    K, c_spr = controller_gains(params, "pd+spr", spr=spr, model=modelled)
    flex = 2 * np.pi * np.asarray(params.measured_freq_hz[:DESIGN_FLEX], dtype=float)
    return (full, _sensor_model(modelled), _read_only(np.array(K, dtype=float)),
            _read_only(np.array(c_spr, dtype=float)), _read_only(flex))


def design_setup(params: Testbed, k2: int, *, spr: str = SPR_DESIGN) -> Mapping:
    """The pieces of the thesis's observer problem that depend on k_2 only (§4.6).

    ``full``: the plant with :data:`DESIGN_FLEX` + k_2 flexible modes (AD units, hub-angle
    normalisation; a mode beyond Table 3.1's measured damping gets the smallest measured
    ratio); ``design``: its design model [A_1, B_1, C_1] (eq. 4.44) with the two sensors
    :data:`SENSORS`; ``K``: Table 4.1's PD row (eq. 4.47) and ``C_spr``: Table 4.3's ``spr``
    row (coupled, eq. 4.41, or decoupled, eq. 4.43) on the design states, both from
    :func:`controller_gains` on that design model; ``flex_rad_s``: the design modes'
    measured frequencies [rad/s].

    The construction is cached per (params, k2, spr), but nothing cached is handed out
    mutable: the mapping is read-only, its arrays are read-only and the two systems are
    fresh copies on every call.

    Parameters
    ----------
    params : Testbed
    k2 : int
        Unmodelled modes in the true plant, 0–4.
    spr : {"coupled", "decoupled"}, keyword-only
        Table 4.3's row (default :data:`SPR_DESIGN`).

    Returns
    -------
    Mapping
        Read-only ``{"full", "design", "K", "C_spr", "flex_rad_s"}``.

    Raises
    ------
    ValueError
        If k2 is not a whole number from 0 to 4, or for an unknown SPR row.
    """
    k2 = check_count("k2", k2, minimum=0, maximum=4, unit="unmodelled modes",
                     rule="choose a whole number from 0 to 4")
    full, design, K, c_spr, flex = _observer_problem(params, k2, _check_spr(spr))
    return MappingProxyType(dict(full=ct.StateSpace(full), design=ct.StateSpace(design), K=K,
                                 C_spr=c_spr, flex_rad_s=flex))


@lru_cache(maxsize=1024)
def _placed(params: Testbed, speed: float, maxiter: int) -> FullStateObserver:
    """The pole-placement observer of :func:`thesis_observer`, cached (arrays read-only; the
    caller hands out copies of its systems)."""
    s = design_setup(params, 0)
    poles = pole_pairs(np.r_[speed * 2 * np.pi * RIGID_REFERENCE_HZ, speed * s["flex_rad_s"]],
                       OBSERVER_ZETA)
    try:
        o = place_observer(s["design"], poles, maxiter=maxiter)
    except ValueError as err:
        raise ValueError(f"speed = {speed:g} × the design modes' frequencies: {err}") from err
    for a in (o.L, o.poles):
        a.setflags(write=False)
    return o


def thesis_observer(params: Testbed, kind: str, *, speed: float = 1.5,
                    noise_ratio: float = 1e-4, place_maxiter: int = PLACE_MAXITER):
    """An observer of ``kind`` for the thesis's k_1 = 3 design model (hub angle, gauge #0).

    Pole placement (eqs 4.49–4.50) and reduced order (eqs 4.67–4.70) put pole pairs of damping
    ratio :data:`OBSERVER_ZETA` at ``speed`` × the design modes' measured frequencies (the
    full-order observer's extra rigid-body pair at ``speed`` × :data:`RIGID_REFERENCE_HZ`); the
    LQE takes unit process noise on the command and ``noise_ratio`` on each sensor. The thesis
    prints none of this.

    Parameters
    ----------
    params : Testbed
    kind : {"place", "lqe", "reduced"}
    speed : float, keyword-only
        Multiple of the design modes' frequencies (place, reduced; ignored by the LQE).
    noise_ratio : float, keyword-only
        Sensor-to-process noise intensity ratio [1] (LQE only).
    place_maxiter : int, keyword-only
        Sweeps of the YT placement (cached per speed); the default is the accurate
        :data:`beamlab.observers.PLACE_MAXITER`, :data:`FAST_PLACE_MAXITER` the explorer's.

    Returns
    -------
    FullStateObserver or ReducedOrderObserver
        A new object on every call (a cached placement's systems are copied).

    Raises
    ------
    ValueError
        For an unknown kind, a speed or noise ratio that is not positive, a ``place_maxiter``
        that is not a whole number ≥ 1, a placement that misses its poles or a singular
        reduced-order [C_1; T].
    """
    if kind not in OBSERVER_KINDS:
        raise ValueError(f"kind = {kind!r}: choose one of {OBSERVER_KINDS}")
    if kind == "lqe":
        rho = _positive("noise_ratio", noise_ratio, "(sensor-to-process noise intensity)")
        return lqe_observer(design_setup(params, 0)["design"], 1.0, rho)
    x = _positive("speed", speed, "× the design modes' frequencies")
    if kind == "place":
        maxiter = check_count("place_maxiter", place_maxiter, minimum=1, unit="sweeps",
                              rule="a whole number ≥ 1")
        o = _placed(params, float(f"{x:.6g}"), maxiter)
        return replace(o, design=ct.StateSpace(o.design), sys=ct.StateSpace(o.sys))
    s = design_setup(params, 0)
    return reduced_order_observer(s["design"], pole_pairs(x * s["flex_rad_s"], OBSERVER_ZETA))


@lru_cache(maxsize=16)
def _ideal_on_grid(params: Testbed, k2: int, spr: str) -> np.ndarray:
    """Eq. 4.53 on :data:`FREQ_HZ` (it does not depend on the observer: cached). Read-only."""
    s = design_setup(params, k2, spr=spr)
    d = s["design"]
    return _read_only(modal_response(ideal_output_system(d.A, d.B, s["K"], s["C_spr"]),
                                     2 * np.pi * FREQ_HZ))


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
        """Right-half-plane zeros of T = r → ŷ_spr for one of Table 4.3's rows.

        Parameters
        ----------
        spr : {"coupled", "decoupled"}

        Returns
        -------
        int

        Raises
        ------
        ValueError
            For an unknown row.
        """
        return self.rhp_zeros_coupled if _check_spr(spr) == "coupled" \
            else self.rhp_zeros_decoupled

    def spr_mode(self, quantity: str, mode: int) -> float:
        """Frequency, damping ratio or time constant of an unmodelled mode under PD + SPR on
        the estimate.

        Parameters
        ----------
        quantity : {"freq_hz", "damping", "tau_s"}
            Frequency [Hz], damping ratio [1] or time constant 1/(ζω) [s].
        mode : int
            Mode 4 or 5 (those of :data:`SCAN_K2`).

        Returns
        -------
        float
            NaN where the mode could not be told apart.

        Raises
        ------
        ValueError
            For an unknown quantity or a mode the design does not have.
        """
        if mode not in dict(self.spr_freq_hz):
            raise ValueError(f"mode = {mode!r}: this design has unmodelled modes "
                             f"{sorted(dict(self.spr_freq_hz))}")
        f, z = dict(self.spr_freq_hz)[mode], dict(self.spr_damping)[mode]
        if quantity == "freq_hz":
            return f
        if quantity == "damping":
            return z
        if quantity == "tau_s":
            return 1.0 / (z * 2 * np.pi * f)
        raise ValueError(f"quantity = {quantity!r}: choose 'freq_hz', 'damping' or 'tau_s'")


def _evaluate_design_uncached(params: Testbed, kind: str, setting: float, *, k2: int,
                              place_maxiter: int) -> ObserverDesign:
    # What :func:`evaluate_design` computes (its docstring says what), without its cache:
    # eqs 4.53, 4.62, 4.66; the PD + SPR loop of eq. 4.42 on the estimate.
    o = (thesis_observer(params, "lqe", noise_ratio=setting) if kind == "lqe"
         else thesis_observer(params, kind, speed=setting, place_maxiter=place_maxiter))
    sc = design_setup(params, k2, spr="coupled")
    sd = design_setup(params, k2, spr="decoupled")
    loop_c = observer_closed_loop(sc["full"], DESIGN_FLEX, o, sc["K"], sc["C_spr"])
    loop_d = observer_closed_loop(sd["full"], DESIGN_FLEX, o, sd["K"], sd["C_spr"])
    actual = modal_response(loop_c, 2 * np.pi * FREQ_HZ)
    ideal = _ideal_on_grid(params, int(k2), "coupled")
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


def _check_by(by: str) -> str:
    if by not in ("distortion", "figure_of_merit"):
        raise ValueError(f"by = {by!r}: choose 'distortion' or 'figure_of_merit'")
    return by


@dataclass(frozen=True, eq=False)
class ScanSeries:
    """One kind's designs of an :class:`ObserverScan` as arrays over its grid (for figures).

    ``setting``: the grid (speeds × the design modes' frequencies, or LQE noise ratios);
    ``built``: an observer could be built there; ``stable`` and ``spr_loop_stable`` as
    :class:`ObserverDesign` (False where none was built); ``distortion`` [1] and the
    right-half-plane zero counts ``rhp_zeros_coupled``, ``rhp_zeros_decoupled`` (floats) are
    NaN where none was built; ``spr_damping`` maps each unmodelled mode to its damping ratio
    under PD + SPR on the estimate, NaN where none was built or that loop is unstable. All
    arrays are read-only.
    """

    kind: str
    setting: np.ndarray
    built: np.ndarray
    stable: np.ndarray
    spr_loop_stable: np.ndarray
    distortion: np.ndarray
    rhp_zeros_coupled: np.ndarray
    rhp_zeros_decoupled: np.ndarray
    spr_damping: Mapping[int, np.ndarray]

    @property
    def fig5_8_pattern(self) -> np.ndarray:
        """Where Fig. 5.8's pattern holds: the decoupled row non-minimum phase, the coupled
        row not (bool per setting)."""
        return (self.rhp_zeros_decoupled > 0) & (self.rhp_zeros_coupled == 0)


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
        """The designs of one kind, in scan order.

        Parameters
        ----------
        kind : {"place", "lqe", "reduced"}
        stable : bool, keyword-only
            Only those whose ``loop`` is stable (default); all of them when False.
        loop : {"pd", "spr"}, keyword-only
            ``"pd"``: the loop of eq. 4.62; ``"spr"``: PD + SPR on the estimate (eq. 4.42).

        Returns
        -------
        list of ObserverDesign

        Raises
        ------
        ValueError
            For an unknown kind or loop.
        """
        if kind not in OBSERVER_KINDS:
            raise ValueError(f"kind = {kind!r}: choose one of {OBSERVER_KINDS}")
        if loop not in ("pd", "spr"):
            raise ValueError(f"loop = {loop!r}: choose 'pd' or 'spr'")
        ok = (lambda d: d.stable) if loop == "pd" else (lambda d: d.spr_loop_stable)
        return [d for d in self.designs if d.kind == kind and (ok(d) or not stable)]

    def best(self, kind: str, by: str = "distortion") -> ObserverDesign:
        """The stable design of one kind that distorts least or has the largest figure of
        merit (eq. 4.66).

        Parameters
        ----------
        kind : {"place", "lqe", "reduced"}
        by : {"distortion", "figure_of_merit"}

        Returns
        -------
        ObserverDesign

        Raises
        ------
        ValueError
            For an unknown kind or yardstick.
        """
        d = self.of_kind(kind)
        if _check_by(by) == "distortion":
            return min(d, key=lambda x: x.distortion)
        return max(d, key=lambda x: x.figure_of_merit)

    def rank_range(self, kind: str, by: str = "distortion") -> tuple[int, int]:
        """The best and worst rank that ``kind`` can take when each kind takes any of its
        stable designs.

        Parameters
        ----------
        kind : {"place", "lqe", "reduced"}
        by : {"distortion", "figure_of_merit"}
            Rank 1 is the least distortion, or the largest figure of merit.

        Returns
        -------
        (int, int)

        Raises
        ------
        ValueError
            For an unknown kind or yardstick.
        """
        values = {k: [getattr(d, _check_by(by)) for d in self.of_kind(k)]
                  for k in OBSERVER_KINDS}
        return _rank_range(values, kind, by == "figure_of_merit")

    def order_fraction(self, order=("reduced", "place", "lqe"), by: str = "distortion") -> float:
        """The share of the triples (one stable design of each kind) ranked in ``order``.

        Parameters
        ----------
        order : sequence of three kinds
            Best first; the default is the thesis's order (§5.2): reduced order, pole
            placement, LQE.
        by : {"distortion", "figure_of_merit"}

        Returns
        -------
        float
            A fraction of the triples, 0–1.

        Raises
        ------
        ValueError
            For an unknown yardstick.
        """
        sign = -1.0 if _check_by(by) == "figure_of_merit" else 1.0
        a, b, c = (np.sort(sign * np.array([getattr(d, by) for d in self.of_kind(k)]))
                   for k in order)
        # for each middle value m: (#a < m) × (#c > m)
        n = np.sum(np.searchsorted(a, b, side="left") * (c.size - np.searchsorted(c, b, "right")))
        return float(n) / (a.size * b.size * c.size)

    def settings_text(self, kind: str, designs) -> str:
        """The settings of ``designs`` (of ``kind``) as runs of neighbouring grid points.

        Parameters
        ----------
        kind : {"place", "lqe", "reduced"}
        designs : iterable of ObserverDesign
            Designs of other kinds are ignored.

        Returns
        -------
        str
            E.g. ``"0.3-0.754x, 4.75x"`` (speeds) or ``"noise ratio 1e-08-0.1"`` (LQE);
            ``"none"`` when there are none.
        """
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
        """(min, max) right-half-plane zeros of T for one SPR row over the stable designs.

        Parameters
        ----------
        spr : {"coupled", "decoupled"}
        kinds : sequence of str
            The observer kinds counted (default all).

        Returns
        -------
        (int, int)
        """
        n = [d.rhp_zeros(spr) for k in kinds for d in self.of_kind(k)]
        return min(n), max(n)

    def spr_mode_range(self, quantity: str, mode: int, kinds=OBSERVER_KINDS
                       ) -> tuple[float, float]:
        """(min, max) of an unmodelled mode's quantity under PD + SPR on the estimate, over
        the designs whose PD + SPR loop is stable (NaNs skipped).

        Parameters
        ----------
        quantity : {"freq_hz", "damping", "tau_s"}
            As :meth:`ObserverDesign.spr_mode`.
        mode : int
            Mode 4 or 5.
        kinds : sequence of str
            The observer kinds counted (default all).

        Returns
        -------
        (float, float)
        """
        v = np.array([d.spr_mode(quantity, mode) for k in kinds
                      for d in self.of_kind(k, loop="spr")])
        v = v[np.isfinite(v)]
        return float(v.min()), float(v.max())

    def _at(self, kind: str) -> list:
        """The design at each grid point of ``kind`` (None where none was built)."""
        found = {d.setting: d for d in self.designs if d.kind == kind}
        grid = self.noise_ratios if kind == "lqe" else self.speeds
        return [found.get(x) for x in grid]

    def series(self, kind: str) -> ScanSeries:
        """One kind's designs as arrays over its grid (NaN or False where none was built).

        Parameters
        ----------
        kind : {"place", "lqe", "reduced"}

        Returns
        -------
        ScanSeries

        Raises
        ------
        ValueError
            For an unknown kind.
        """
        if kind not in OBSERVER_KINDS:
            raise ValueError(f"kind = {kind!r}: choose one of {OBSERVER_KINDS}")
        ds = self._at(kind)
        grid = self.noise_ratios if kind == "lqe" else self.speeds
        nan = float("nan")

        def arr(f, dtype=float):
            return _read_only(np.array([f(d) for d in ds], dtype=dtype))

        modes = [DESIGN_FLEX + 1 + j for j in range(self.k2)]
        damping = {m: arr(lambda d, m=m: d.spr_mode("damping", m)
                          if d is not None and d.spr_loop_stable else nan) for m in modes}
        return ScanSeries(kind, _read_only(np.array(grid, dtype=float)),
                          arr(lambda d: d is not None, bool),
                          arr(lambda d: d is not None and d.stable, bool),
                          arr(lambda d: d is not None and d.spr_loop_stable, bool),
                          arr(lambda d: nan if d is None else d.distortion),
                          arr(lambda d: nan if d is None else d.rhp_zeros_coupled),
                          arr(lambda d: nan if d is None else d.rhp_zeros_decoupled),
                          MappingProxyType(damping))

    def order_holds(self, kind: str, stated: Mapping[str, ObserverDesign]) -> np.ndarray:
        """Where the thesis's order of distortion (§5.2: reduced order least, pole placement,
        then the LQE) holds, at each grid point of ``kind``.

        Pole placement and reduced order share the speed grid: there, both loops are stable
        and the reduced-order observer distorts less. The LQE shares no setting with them:
        there, its loop is stable and it distorts more than both the stated pole placement
        and the stated reduced order.

        Parameters
        ----------
        kind : {"place", "lqe", "reduced"}
        stated : mapping of str to ObserverDesign
            The stated designs by kind (:func:`stated_designs`); only the LQE's test reads it.

        Returns
        -------
        numpy.ndarray of bool
            One per grid point of ``kind``.

        Raises
        ------
        ValueError
            For an unknown kind.
        """
        if kind not in OBSERVER_KINDS:
            raise ValueError(f"kind = {kind!r}: choose one of {OBSERVER_KINDS}")
        if kind == "lqe":
            worst = max(stated["place"].distortion, stated["reduced"].distortion)
            return np.array([d is not None and d.stable and d.distortion > worst
                             for d in self._at("lqe")])
        return np.array([a is not None and b is not None and a.stable and b.stable
                         and b.distortion < a.distortion
                         for a, b in zip(self._at("place"), self._at("reduced"))])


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
        The grids [× the design modes' frequencies; 1].
    k2 : int, keyword-only
        Unmodelled modes in the true plant (default 2, modes 4–5).
    place_maxiter : int, keyword-only
        As for :func:`thesis_observer`.
    progress : None, True or callable, keyword-only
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
    """:func:`observer_scan` on the ledger's grid, cached.

    Parameters
    ----------
    params : Testbed

    Returns
    -------
    ObserverScan
        Over :data:`SCAN_SPEEDS` and :data:`SCAN_NOISE_RATIOS`, k_2 = :data:`SCAN_K2`,
        accurate placement (frozen: safe to share).
    """
    return observer_scan(params)


@lru_cache(maxsize=4)
def stated_designs(params: Testbed) -> Mapping[str, ObserverDesign]:
    """:func:`evaluate_design` of each stated design (:data:`STATED_DESIGNS`), cached.

    Parameters
    ----------
    params : Testbed

    Returns
    -------
    Mapping of str to ObserverDesign
        Read-only, by kind; k_2 = :data:`SCAN_K2`, accurate placement.
    """
    return MappingProxyType({d.kind: evaluate_design(params, d.kind, d.noise_ratio
                                                     if d.kind == "lqe" else d.speed)
                             for d in STATED_OBSERVERS.values()})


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


@dataclass(frozen=True, eq=False)
class ObserverView:
    """One observer design on one plant: ideal vs actual r → ŷ_spr (eqs 4.53, 4.62).

    ``kind``, ``k2``, ``speed`` and ``noise_ratio`` are the design's; ``freq_hz`` [Hz] the
    grid of the magnitudes [dB] and unwrapped phases [deg] of the ideal and the actual
    response; ``stable`` whether the closed loop (plant with all modes + observer + PD law)
    is, ``max_closed_loop_real`` [rad/s] its rightmost pole's real part; ``distortion`` [1]
    max |T/T_ideal − 1| in :data:`DISTORTION_BAND_HZ`; ``figure_of_merit_normalised`` eq.
    4.66 over max |T_ideal|.
    """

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
    max_closed_loop_real: float
    distortion: float
    figure_of_merit_normalised: float


def observer_view_data(params: Testbed, kind: str, *, speed: float = 1.5,
                       noise_ratio: float = 1e-4, k2: int = SCAN_K2, spr: str = SPR_DESIGN,
                       freq_hz=None, place_maxiter: int = PLACE_MAXITER) -> ObserverView:
    """Ideal vs actual r → ŷ_spr for one observer on the plant with ``k2`` unmodelled modes
    (eqs 4.53, 4.62), as chapter 7 shows it.

    Parameters
    ----------
    params : Testbed
    kind : {"place", "lqe", "reduced"}
    speed : float, keyword-only
        Observer speed [× the design modes' frequencies] (place, reduced).
    noise_ratio : float, keyword-only
        LQE sensor-to-process noise ratio [1].
    k2 : int, keyword-only
        Unmodelled modes, 0–4 (default :data:`SCAN_K2`).
    spr : {"coupled", "decoupled"}, keyword-only
        Table 4.3's row (default :data:`SPR_DESIGN`).
    freq_hz : array_like, optional, keyword-only
        Frequency grid [Hz]; default :data:`FREQ_HZ`.
    place_maxiter : int, keyword-only
        YT sweeps of the pole placement: the accurate
        :data:`beamlab.observers.PLACE_MAXITER` by default; the explorer asks for
        :data:`FAST_PLACE_MAXITER`.

    Returns
    -------
    ObserverView

    Raises
    ------
    ValueError
        For an unknown kind or SPR row, a bad speed, noise ratio or k2, or a placement that
        misses its poles.
    """
    s = design_setup(params, k2, spr=_check_spr(spr))
    f = FREQ_HZ if freq_hz is None else np.asarray(freq_hz, float)
    obs = thesis_observer(params, kind, speed=speed, noise_ratio=noise_ratio,
                          place_maxiter=place_maxiter)
    # synthesized_output_tf builds the loop (evaluated here at one frequency only); the grid
    # is then evaluated by modal_response, ~20× faster than control.frequency_response's
    # one linear solve per frequency, so that a slider move stays within the kernel budget.
    r1 = synthesized_output_tf(s["full"], DESIGN_FLEX, obs, s["K"], s["C_spr"], [1.0])
    w = 2 * np.pi * f
    actual = modal_response(r1.closed_loop, w)
    ideal = _ideal_on_grid(params, int(k2), spr) if freq_hz is None \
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

    Parameters
    ----------
    params : Testbed
    name : str
        One of :data:`STEP_OBSERVERS`.

    Returns
    -------
    FullStateObserver, ReducedOrderObserver or None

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
    return thesis_observer(params, d.kind, speed=d.speed, noise_ratio=d.noise_ratio,
                           place_maxiter=FAST_PLACE_MAXITER)


@lru_cache(maxsize=8)
def step_gains(params: Testbed, controller: str) -> LoopGains:
    """The law of the step runs (:class:`beamlab.simulate.LoopGains`): Table 4.1's PD gains
    (:func:`table4_1_gains`) and, for ``"pd+spr"``, the SPR row of :func:`controller_gains`
    (Table 4.3's :data:`SPR_DESIGN` row on the :data:`DESIGN_FLEX`-mode design model).

    Parameters
    ----------
    params : Testbed
    controller : {"pd", "pd+spr"}

    Returns
    -------
    LoopGains
        Cached; its SPR row is read-only.

    Raises
    ------
    ValueError
        For an unknown controller.
    """
    if controller not in CONTROLLERS:
        raise ValueError(f"controller = {controller!r}: choose one of {', '.join(CONTROLLERS)}")
    kp, kd = table4_1_gains()
    _, C_spr = controller_gains(params, controller)
    return LoopGains(kp=kp, kd=kd, C_spr=C_spr)


def step_options(*, quantise: bool, friction: bool) -> SimulationOptions:
    """The hardware effects of a step run: 12-bit converters, hub friction :data:`FRICTION_NM`.

    Parameters
    ----------
    quantise : bool, keyword-only
        12-bit A/D and D/A.
    friction : bool, keyword-only
        Hub Coulomb friction :data:`FRICTION_NM`.

    Returns
    -------
    SimulationOptions
    """
    return SimulationOptions(quantise=bool(quantise),
                             coulomb_friction_nm=FRICTION_NM if friction else 0.0)


def step_settings() -> list[tuple]:
    """Every step setting: (observer, quantise, friction, n_true).

    Returns
    -------
    list of tuple
        :data:`STEP_OBSERVERS` × converters off/on × friction off/on × :data:`N_TRUE_RANGE`.
    """
    return [(o, q, f, n) for o in STEP_OBSERVERS for q in (False, True) for f in (False, True)
            for n in range(N_TRUE_RANGE[0], N_TRUE_RANGE[1] + 1)]


@lru_cache(maxsize=4)
@persistent
def precompute_runs(params: Testbed) -> Mapping:
    """Every step setting × controller, read-only ``{(observer, quantise, friction, n_true,
    controller): TimeResponse}``, from one :func:`beamlab.simulate.simulate_steps` call (≈ 1 s:
    one pass over the 3001 samples for all 128 runs; no modal states).

    Parameters
    ----------
    params : Testbed

    Returns
    -------
    Mapping
        Keyed by :func:`step_settings`'s tuples with the controller appended.
    """
    observers = {name: step_observer(params, name) for name in STEP_OBSERVERS}
    gains = {c: step_gains(params, c) for c in CONTROLLERS}
    keys = [(*s, c) for s in step_settings() for c in CONTROLLERS]
    cases = [StepCase(n_true=n, design_modes=DESIGN_FLEX, gains=gains[c],
                      observer=observers[o], options=step_options(quantise=q, friction=f))
             for o, q, f, n, c in keys]
    with np.errstate(over="ignore", invalid="ignore"):     # an unstable loop may overflow
        runs = simulate_steps(params, cases, step_deg=STEP_DEG, duration_s=DURATION_S)
    return MappingProxyType(dict(zip(keys, runs)))


@lru_cache(maxsize=256)
@persistent
def step_run(params: Testbed, observer: str = "ideal", *, quantise: bool = False,
             friction: bool = False, n_true: int = DEFAULT_N_TRUE,
             controller: str = "pd") -> TimeResponse:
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
    TimeResponse
        :func:`beamlab.simulate.simulate_step`'s, with the modal states.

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
                             gains=step_gains(params, controller),
                             observer=step_observer(params, observer),
                             options=step_options(quantise=quantise, friction=friction),
                             step_deg=STEP_DEG, duration_s=DURATION_S)


def friction_dead_band_deg(params: Testbed, coulomb_friction_nm: float, *, observer=None,
                           controller: str = "pd", design_modes: int = DESIGN_FLEX) -> float:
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
    observer : optional, keyword-only
        An observer (e.g. :func:`step_observer`), or None for the ideal one.
    controller : {"pd", "pd+spr"}, keyword-only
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


# --- chapter 7's repeated designs, computed once per process ----------------------------------
# The chapter's scan, the ledger's scan (ledger_scan), the stated designs, the exercise checks
# and the figures evaluate many of the same observers; each design is the same every time, so
# it is computed once per process (keyed by the exact setting: the ledger's speeds and the
# chapter's differ in the last bit and are kept apart, so no value changes).


@lru_cache(maxsize=2048)
@persistent
def _evaluate_design_cached(params: Testbed, kind: str, setting: float, k2: int,
                            place_maxiter: int) -> ObserverDesign:
    return _evaluate_design_uncached(params, kind, setting, k2=k2, place_maxiter=place_maxiter)


def evaluate_design(params: Testbed, kind: str, setting: float, *, k2: int = SCAN_K2,
                    place_maxiter: int = PLACE_MAXITER) -> ObserverDesign:
    """The numbers of :class:`ObserverDesign` for one observer, on the plant with ``k2``
    unmodelled modes (eqs 4.53, 4.62, 4.66; the PD + SPR loop of eq. 4.42 on the estimate);
    cached: a design is computed once per process.

    Parameters
    ----------
    params : Testbed
    kind : {"place", "lqe", "reduced"}
    setting : float
        The observer's speed [× the design modes' frequencies] or, for the LQE, its
        sensor-to-process noise ratio [1].
    k2 : int, keyword-only
        Unmodelled modes in the true plant (default :data:`SCAN_K2`).
    place_maxiter : int, keyword-only
        As for :func:`thesis_observer`.

    Returns
    -------
    ObserverDesign
        Frozen, shared between callers.

    Raises
    ------
    ValueError
        Where :func:`thesis_observer` cannot build the observer, or for a bad ``k2``.
    """
    try:
        return _evaluate_design_cached(params, kind, setting, k2, place_maxiter)
    except TypeError:                 # an unhashable argument: the original says what is wrong
        return _evaluate_design_uncached(params, kind, setting, k2=k2,
                                         place_maxiter=place_maxiter)
