r"""The drive-train paper's published design in one place (de Marchi, Ma, Craig, seed
``002_eccb25d21cd0a600.txt``; parameters in ``data/rpi_pzt1994.toml``).

Chapter 10, its exercise checks, its explorers and its ledger rows read their configuration
from here, never from a constant of their own:

* the sizes: :data:`N_MODES` modes in the design model ("N_modes = 3"), :data:`SIM_MODES` in
  the simulated plant ("mode 4 for spill-over"), :data:`PLACEMENT_MODES` for Table 1's
  superpositions; the PZT sites the beam was built with (Table 2, :func:`pzt_sites_m`);
* Table B: :data:`TABLE_B_READING`, the one reading of eq. 13 and Table C that reproduces it
  (:func:`beamlab.pzt.table_b_readings` lists every reading tried);
* the LQR of eq. 28, whose Q and R the paper calls "pure diagonal" without printing them:
  Bryson scales from the data file (:func:`lqr_weights`), the weight multipliers
  :data:`MODAL_WEIGHT`, :data:`PZT_WEIGHT` and the explorer's :data:`WEIGHT_RANGE`; the
  designs (:func:`lqr_design`) and the responses to the tip-force disturbances of Figs 4–7
  (:func:`disturbance_response`, :data:`DISTURBANCE_N`, :func:`disturbance_freq_hz`);
* the experiments of Figs 11–18: the PD gains read per degree (:func:`pd_gains`), the 90°
  slew, the four drive-train :data:`CASES` with the paper's friction, backlash and compliance
  (:func:`case_options`, :func:`slew`), the direct drive the chapter assumes
  (:data:`GEAR_RATIO`: none is printed), and the scan over that unprinted ratio
  (:data:`GEAR_SCAN_N`, :func:`gear_ratios`, :func:`gear_scan`) with the quantities the
  verdicts turn on (:func:`breakaway_gear_ratio`, :func:`rotor_spring_hz`).

This is the *published-design* layer: built on the core models (:mod:`beamlab.pzt`,
:mod:`beamlab.drivetrain`), which take every one of these choices as an argument, and read by
the three consumers (``beamlab.interactive``, ``beamlab.exercises``, ``beamlab.ledger``),
which never import each other (``tests/test_layers.py``).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType

import numpy as np

from .cache import persistent
from .drivetrain import (DriveTrainOptions, friction_breakaway_gear_ratio, gear_ratio_scan,
                         residual_strain_rms, rotor_spring_frequency_hz, simulate,
                         slew_completed_fraction)
from .params import Testbed
from .pzt import (DISTURBANCES, LqrDesign, PztModel, disturbance_signal, linear_response,
                  other_value, other_values, pzt_model)
from .pzt import lqr_design as _core_lqr_design
from .pzt import lqr_weights as _core_lqr_weights
from .responses import TimeResponse

__all__ = ["N_MODES", "SIM_MODES", "PLACEMENT_MODES", "TABLE_B_READING", "MODAL_WEIGHT",
           "PZT_WEIGHT", "WEIGHT_RANGE", "DISTURBANCE_N", "DISTURBANCE_FREQ_RANGE_HZ",
           "DISTURBANCE_FIGURES", "LINEAR_DT_S", "LINEAR_DURATION_S", "CASES", "CASE_FIGURES",
           "GEAR_RATIO", "GEAR_SCAN_N", "SLEW_DURATION_S", "SAMPLE_S", "PD_SENSOR",
           "pzt_sites_m", "pzt_voltage_limit_v", "disturbance_freq_hz", "pd_gains", "model",
           "lqr_weights", "lqr_design", "disturbance_response", "case_values",
           "case_options", "slew", "breakaway_gear_ratio", "rotor_spring_hz", "gear_ratios",
           "GearScan", "gear_scan"]

# --- sizes, sites, Table B ---------------------------------------------------------------------

#: Modes of the design model (sec. Optimal transducer placement: "N_modes = 3").
N_MODES = 3
#: Modes of the simulated plant: one more than the design, "mode 4 for spill-over".
SIM_MODES = 4
#: The superpositions of Table 1 (modes 1–3 and 1–4).
PLACEMENT_MODES = (3, 4)
#: The key of the reading of eq. 13 and Table C that reproduces Table B: eq. 13's last form
#: evaluated literally with Table C's printed "~32 mm" (:func:`beamlab.pzt.table_b_readings`).
TABLE_B_READING = "eq13_literal_t32mm"


def pzt_sites_m(params: Testbed) -> tuple[float, ...]:
    """The centres of the two PZT pairs the beam was built with (Table 2, x_1 and x_2).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.

    Returns
    -------
    tuple of float
        From the clamped end [m].

    Raises
    ------
    ValueError
        If the parameter set has no [other] ``pzt_positions`` (from
        :func:`beamlab.pzt.other_values`).
    """
    return other_values(params, "pzt_positions")


def pzt_voltage_limit_v(params: Testbed) -> float:
    """The PZT command limit (assumed: the paper names a break-down voltage but prints none).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.

    Returns
    -------
    float
        [V], the data file's ``pzt_voltage_limit``.
    """
    return other_value(params, "pzt_voltage_limit")


def model(params: Testbed, n_modes: int = N_MODES, *,
          include_motor_inertia: bool = True) -> PztModel:
    """The coupled model of eqs 21–27 with the paper's PZT pairs (Table 2's sites).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    n_modes : int
        Clamped-free modes (default :data:`N_MODES`, the design model).
    include_motor_inertia : bool, keyword-only
        Add the motor rotor to the hub (a rigid direct drive).

    Returns
    -------
    beamlab.pzt.PztModel
    """
    return pzt_model(params, n_modes, pzt_positions_m=pzt_sites_m(params),
                     include_motor_inertia=include_motor_inertia)


# --- the LQR of eq. 28 and the disturbances of Figs 4-7 ----------------------------------------

#: Multiplier of the modal entries of Q (1: Bryson's rule as stated in the data file).
MODAL_WEIGHT = 1.0
#: Multiplier of the PZT entries of R.
PZT_WEIGHT = 1.0
#: The range the chapter's explorer lets both multipliers take.
WEIGHT_RANGE = (1e-2, 1e2)
#: Tip-force disturbance amplitude [N] (assumed: the paper prints none; a 3 mm static tip
#: deflection of the open cantilever).
DISTURBANCE_N = 0.1
#: The disturbance frequencies the chapter's explorer offers [Hz].
DISTURBANCE_FREQ_RANGE_HZ = (0.5, 12.0)
#: The figure of the paper each disturbance shape stands for.
DISTURBANCE_FIGURES = MappingProxyType(dict(zip(DISTURBANCES, (4, 5, 6, 7))))
#: Sample interval and length of the linear disturbance responses [s].
LINEAR_DT_S, LINEAR_DURATION_S = 5e-3, 4.0


def disturbance_freq_hz(params: Testbed) -> float:
    """The frequency of the periodic disturbances (sec. Experimental results: "10-Hz
    square-wave disturbance").

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.

    Returns
    -------
    float
        [Hz].
    """
    return other_value(params, "disturbance_frequency")


def lqr_weights(design_model: PztModel, *, modal_weight: float = MODAL_WEIGHT,
                pzt_weight: float = PZT_WEIGHT, use_pzt: bool = True):
    """Q and R of eq. 28 by Bryson's rule with the data file's assumed scales: 1° of hub
    angle, 1 mm per modal tip deflection, Table F's 10 V on the motor and the assumed PZT
    limit (:func:`pzt_voltage_limit_v`).

    Parameters
    ----------
    design_model : beamlab.pzt.PztModel
        The model designed on (e.g. :func:`model`).
    modal_weight, pzt_weight : float, keyword-only
        The multipliers of :func:`beamlab.pzt.lqr_weights`.
    use_pzt : bool, keyword-only
        With the PZT pairs, or the motor alone.

    Returns
    -------
    tuple of numpy.ndarray
        ``(Q, R)``.

    Raises
    ------
    ValueError
        If a weight is not a positive number (from :func:`beamlab.pzt.lqr_weights`).
    """
    p = design_model.params
    return _core_lqr_weights(design_model,
                             hub_angle_scale_rad=other_value(p, "lqr_hub_angle_scale"),
                             modal_scale_m=other_value(p, "lqr_modal_scale"),
                             motor_v_max=other_value(p, "command_voltage_max"),
                             pzt_v_max=pzt_voltage_limit_v(p), modal_weight=modal_weight,
                             pzt_weight=pzt_weight, use_pzt=use_pzt)


@lru_cache(maxsize=256)
def lqr_design(params: Testbed, *, modal_weight: float = MODAL_WEIGHT,
               pzt_weight: float = PZT_WEIGHT, use_pzt: bool = True) -> LqrDesign:
    """The LQR of eq. 28 on the :data:`N_MODES`-mode model, with or without the PZTs.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    modal_weight, pzt_weight : float, keyword-only
        Multipliers of Q's modal and R's PZT entries (:func:`lqr_weights`).
    use_pzt : bool, keyword-only
        Design on the motor and both PZT pairs, or on the motor alone.

    Returns
    -------
    beamlab.pzt.LqrDesign
        Cached: the same arguments return the same design.
    """
    m = model(params)
    Q, R = lqr_weights(m, modal_weight=modal_weight, pzt_weight=pzt_weight, use_pzt=use_pzt)
    return _core_lqr_design(m, Q, R)


@lru_cache(maxsize=512)
def disturbance_response(params: Testbed, *, modal_weight: float = MODAL_WEIGHT,
                         pzt_weight: float = PZT_WEIGHT, use_pzt: bool = True,
                         disturbance: str = "step",
                         freq_hz: float | None = None) -> TimeResponse:
    """The LQR loop's response from rest to a tip force of :data:`DISTURBANCE_N` (Figs 4–7),
    :data:`LINEAR_DURATION_S` long, sampled every :data:`LINEAR_DT_S`.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    modal_weight, pzt_weight : float, keyword-only
        The LQR's multipliers (:func:`lqr_design`).
    use_pzt : bool, keyword-only
        With the PZT pairs, or the motor alone.
    disturbance : {"step", "sine", "square", "step+sine"}, keyword-only
        The force's shape (:func:`beamlab.pzt.disturbance_signal`).
    freq_hz : float, optional, keyword-only
        Its frequency (default :func:`disturbance_freq_hz`) [Hz].

    Returns
    -------
    beamlab.responses.TimeResponse
        From :func:`beamlab.pzt.linear_response`.

    Raises
    ------
    ValueError
        For an unknown disturbance or a frequency that is not positive (from
        :func:`beamlab.pzt.disturbance_signal`), or an LQR without a solution.
    """
    f = disturbance_freq_hz(params) if freq_hz is None else freq_hz
    t = np.arange(0.0, LINEAR_DURATION_S + LINEAR_DT_S / 2, LINEAR_DT_S)
    d = disturbance_signal(disturbance, t, amplitude_n=DISTURBANCE_N, freq_hz=f)
    design = lqr_design(params, modal_weight=modal_weight, pzt_weight=pzt_weight,
                        use_pzt=use_pzt)
    return linear_response(design, d, dt_s=LINEAR_DT_S)


# --- the experiments of Figs 11-18 -------------------------------------------------------------

#: The four drive-train cases of Figs 11–18.
CASES = ("none", "stiction", "backlash", "compliance")
#: The figures of the paper each case stands for.
CASE_FIGURES = MappingProxyType({"none": "Figs 11-12", "stiction": "Figs 13-14",
                                 "backlash": "Figs 15-16", "compliance": "Figs 17-18"})
#: The gear ratio the chapter assumes: a direct drive (the paper prints none).
GEAR_RATIO = 1.0
#: Gear ratios scanned where a verdict depends on the unprinted ratio.
GEAR_SCAN_N = 9
#: Length of each slew [s] (the figures show about 20 s).
SLEW_DURATION_S = 20.0
#: The controller's sample interval [s] (the simulation's fixed step).
SAMPLE_S = 2e-3
#: The angle the PD loop reads: the spindle's (the paper does not say).
PD_SENSOR = "hub"


def pd_gains(params: Testbed) -> tuple[float, float]:
    """The PD hub loop of the experiments, k_p = 0.145 and k_d = 0.570 read per degree
    (the angle unit is not printed; data file ``pd_gain_angle_unit``), in SI.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.

    Returns
    -------
    tuple of float
        ``(k_p [V/rad], k_d [V s/rad])``.
    """
    deg = other_value(params, "pd_gain_angle_unit")
    return (other_value(params, "pd_proportional_gain") / deg,       # V/deg → V/rad
            other_value(params, "pd_derivative_gain") / deg)         # V s/deg → V s/rad


def case_values(params: Testbed, case: str) -> dict:
    """The drive-train options that make one of :data:`CASES` (sec. Experimental results).

    ``"stiction"`` is Table A's friction plus the added 2.271 N m of Figs 13–14,
    ``"backlash"`` 4.0 mrad, ``"compliance"`` 0.14 mrad/(N m).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    case : str
        One of :data:`CASES`.

    Returns
    -------
    dict
        Keyword arguments of :class:`beamlab.drivetrain.DriveTrainOptions`.

    Raises
    ------
    ValueError
        For an unknown ``case``.
    """
    if case not in CASES:
        raise ValueError(f"case = {case!r}: choose one of {CASES}")
    return {"none": {},
            "stiction": {"stiction": True,
                         "added_friction_nm": other_value(params, "added_friction")},
            "backlash": {"backlash_rad": other_value(params, "backlash")},
            "compliance": {"compliance_rad_per_nm": other_value(params, "compliance")}}[case]


def case_options(params: Testbed, case: str, *, use_pzt: bool, **kw) -> DriveTrainOptions:
    """The options of one of the paper's slews: :data:`SIM_MODES` modes, the PD loop of
    :func:`pd_gains` on the spindle angle, the 90° slew, Table 2's PZT pairs and, with
    ``use_pzt``, the LQR of eq. 28 (:func:`lqr_design`) on them, clipped at the assumed limit;
    :data:`GEAR_RATIO`, :data:`SLEW_DURATION_S`, :data:`SAMPLE_S`; and the case's
    non-linearity (:func:`case_values`).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    case : str
        One of :data:`CASES`.
    use_pzt : bool, keyword-only
        Close the PZT loop besides the PD hub loop.
    **kw
        Further options that replace the paper's (e.g. ``gear_ratio``, ``duration_s``,
        ``rotor_damping_nm_s``, ``sensor``, ``stiction``).

    Returns
    -------
    beamlab.drivetrain.DriveTrainOptions

    Raises
    ------
    ValueError
        For an unknown ``case`` or an option outside its range.
    """
    options = {"n_modes": SIM_MODES, "pd_gains": pd_gains(params),
               "slew_rad": other_value(params, "slew_angle"),
               "pzt_positions_m": pzt_sites_m(params), "pzt_v_max": pzt_voltage_limit_v(params),
               "gear_ratio": GEAR_RATIO, "duration_s": SLEW_DURATION_S, "dt_s": SAMPLE_S,
               "sensor": PD_SENSOR}
    if use_pzt:
        k = lqr_design(params, use_pzt=True).K[1:]           # the PZT rows
        options["pzt_gain"] = tuple(tuple(float(v) for v in row) for row in k)
    options.update(case_values(params, case))
    options.update(kw)
    return DriveTrainOptions(**options)


@persistent
def slew(params: Testbed, case: str, *, use_pzt: bool, **kw) -> TimeResponse:
    """One of the paper's slews, simulated (:func:`case_options`,
    :func:`beamlab.drivetrain.simulate`).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    case : str
        One of :data:`CASES`.
    use_pzt : bool, keyword-only
        Close the PZT loop besides the PD hub loop.
    **kw
        Options that replace the paper's (:func:`case_options`).

    Returns
    -------
    beamlab.responses.TimeResponse

    Raises
    ------
    ValueError
        For an unknown ``case`` or an option outside its range.
    """
    return simulate(params, case_options(params, case, use_pzt=use_pzt, **kw))


def breakaway_gear_ratio(params: Testbed) -> float:
    """The smallest gear ratio at which the saturated motor breaks the hub free of Table A's
    static friction plus the added friction of Figs 13–14
    (:func:`beamlab.drivetrain.friction_breakaway_gear_ratio`).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.

    Returns
    -------
    float
        The ratio (above 1: the direct drive cannot).
    """
    return friction_breakaway_gear_ratio(params,
                                         added_friction_nm=other_value(params, "added_friction"))


def rotor_spring_hz(params: Testbed, *, gear_ratio: float = GEAR_RATIO) -> float:
    """The rotor-on-compliance mode with the paper's 0.14 mrad/(N m)
    (:func:`beamlab.drivetrain.rotor_spring_frequency_hz`).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    gear_ratio : float, keyword-only
        N (default :data:`GEAR_RATIO`).

    Returns
    -------
    float
        [Hz].

    Raises
    ------
    ValueError
        For a ratio below 1 (from :func:`beamlab.drivetrain.rotor_spring_frequency_hz`).
    """
    return rotor_spring_frequency_hz(params, compliance_rad_per_nm=other_value(params,
                                                                               "compliance"),
                                     gear_ratio=gear_ratio)


def gear_ratios(params: Testbed, n: int = GEAR_SCAN_N) -> np.ndarray:
    """The gear ratios the chapter scans: ``n`` from direct drive to the inertia-matched ratio
    (:func:`beamlab.drivetrain.gear_ratio_scan`).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    n : int
        Number of ratios (default :data:`GEAR_SCAN_N`).

    Returns
    -------
    numpy.ndarray

    Raises
    ------
    ValueError
        For ``n`` < 2 (from :func:`beamlab.drivetrain.gear_ratio_scan`).
    """
    return gear_ratio_scan(params, n)


@dataclass(frozen=True)
class GearScan:
    """The drive-train cases over the unprinted gear ratio (:func:`gear_scan`).

    ``gear_ratio`` (:func:`gear_ratios`); for each: ``friction_fraction``, the fraction
    of the 90° slew the end tip completes under the added friction of Figs 13–14 (no PZTs);
    the residual strain (:func:`beamlab.drivetrain.residual_strain_rms`) without added
    non-linearity (``residual_none``), with the compliance of Figs 17–18 without and with the
    PZT loop (``residual_compliance``, ``residual_compliance_pzt``) [1]; ``duration_s`` of
    each slew."""

    gear_ratio: np.ndarray
    friction_fraction: np.ndarray
    residual_none: np.ndarray
    residual_compliance: np.ndarray
    residual_compliance_pzt: np.ndarray
    duration_s: float


@lru_cache(maxsize=4)
@persistent
def gear_scan(params: Testbed, *, n: int = GEAR_SCAN_N,
              duration_s: float = SLEW_DURATION_S) -> GearScan:
    """Simulate the friction and compliance cases of Figs 13–14 and 17–18 over ``n`` gear
    ratios from direct drive to the inertia-matched ratio (:func:`gear_ratios`), every other
    choice the paper's (:func:`case_options`).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    n : int, keyword-only
        Number of gear ratios (default :data:`GEAR_SCAN_N`).
    duration_s : float, keyword-only
        Length of each slew [s].

    Returns
    -------
    GearScan
        ``4 n`` slews summarised (about 0.15 s each); cached, so a process computes the
        chapter's scan once.

    Raises
    ------
    ValueError
        For ``n`` < 2 or a bad ``duration_s``.
    """
    ratios = gear_ratios(params, n)
    out = {k: [] for k in ("friction", "none", "comp", "comp_pzt")}
    for N in ratios:
        kw = {"duration_s": duration_s, "gear_ratio": float(N)}
        out["friction"].append(slew_completed_fraction(
            slew.uncached(params, "stiction", use_pzt=False, **kw)))
        out["none"].append(residual_strain_rms(slew.uncached(params, "none", use_pzt=False, **kw)))
        out["comp"].append(residual_strain_rms(slew.uncached(params, "compliance", use_pzt=False, **kw)))
        out["comp_pzt"].append(residual_strain_rms(
            slew.uncached(params, "compliance", use_pzt=True, **kw)))
    arrays = {k: np.array(v) for k, v in out.items()}
    for a in (ratios, *arrays.values()):
        a.setflags(write=False)
    return GearScan(gear_ratio=ratios, friction_fraction=arrays["friction"],
                    residual_none=arrays["none"], residual_compliance=arrays["comp"],
                    residual_compliance_pzt=arrays["comp_pzt"], duration_s=float(duration_s))
