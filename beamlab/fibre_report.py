r"""The fibre report's published design in one place (Virginia Tech, NASA grant NAG-1-895,
1988–89; seed ``001_be06fe2759450d1f.txt``, "the fibre report").

Chapter 9, its exercise checks (``beamlab.exercises.ch09``), its ledger rows
(``beamlab.ledger.fibre``) and its explorer (``beamlab.interactive.fibre``) read their
configuration from here, never from a constant of their own:

* the sizes: :data:`DESIGN_MODES` clamped-free modes in the design model and
  :data:`CHECK_MODES` in the report's robustness check (sec. 4.1: "a three mode model", then
  six), and the 5 % linear range of the sensor the chapter uses (:data:`LINEAR_RANGE_ERROR`);
* the printed transfer functions of App. A (eqs 5, 7–10) and sec. 4.1 (eq. 50), factor by
  factor from ``data/published/vt_fiber1989_transfer_functions.csv``
  (:func:`report_factors`, :func:`report_tf`), the readings of them tried (:data:`READINGS`:
  eq. 9 with 33 rad/s for the printed 3.3, :data:`SLEWING_BEAM_READING`), and the compensator
  G(s) of eq. 50 (:data:`COMPENSATOR_EQUATION`, :func:`compensator`);
* App. A's Example 1 read with a proof-mass actuator's pole pair (:func:`cofs_factors`,
  :func:`cofs_departures`, :func:`fit_cofs_actuator`, :func:`cofs_actuator_scan`) and
  Example 2's damping along the locus (:func:`slewing_beam_damping_scan`);
* the three gains the report does not print, as recorded (:func:`report_gains`) and as
  inferred from sec. 4.1's phase targets (:func:`phase_targets`,
  :func:`infer_report_gains`); the design they give (:func:`report_design`), its range over
  the velocity gains (:data:`VELOCITY_GAINS_V_S_RAD`, :func:`velocity_gain_scan`) and over
  every stable fibre-loop gain (:func:`report_damping_scan`);
* the gains along which the chapter draws its root loci (:data:`LOCI`, :func:`locus_gains`);
* the slews of sec. 4.2 (Figs 11–16): the report's 2.0 V deadband (:func:`deadband_v`), the
  workbook's illustrative fringe elongation (:data:`FRINGE_ELONGATION_M`; α is not printed),
  the step and length of the runs, the explorer's grid of slews, deadbands and amplifier
  limits (:data:`SLEW_DEG`, :data:`DEADBAND_V`, :data:`SATURATION_V`), the chapter's cases
  (:data:`FIGURE_SLEWS`, :data:`TABLE_SLEWS`), the runs themselves (:func:`report_slews`,
  :func:`slew_grid`) and one slider position's view of them (:func:`slew_view_data`).

This is the *published-design* layer: built on the core modules (``beamlab.fibre``, the
sensor, beam + motor model and slews; ``beamlab.phase_compensation``, departure angles, root
loci and damping scans), whose functions take every one of these choices as an argument; read
by the three consumers, which never import each other (``tests/test_layers.py``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import control as ct
import numpy as np

from .cache import persistent
from . import phase_compensation, published
from .fibre import linear_range, simulate_slews
from .params import Testbed, check_value
from .phase_compensation import (ActuatorPair, DampingScan, DepartureAngles,
                                 VelocityGainScan, actuator_angle_deg, compensator_phase,
                                 damping_ratio, damping_scan, departure_angles,
                                 fibre_compensated_poles, fibre_loop_sign, loop_system,
                                 mode_poles, most_damping_gain, position_gain_for_pole,
                                 required_phase, required_phases, wrap_deg)
from .responses import TimeResponse

__all__ = ["DESIGN_MODES", "CHECK_MODES", "LINEAR_RANGE_ERROR", "READINGS",
           "SLEWING_BEAM_READING", "COMPENSATOR_EQUATION", "report_factors", "report_tf",
           "compensator", "COFS_TOLERANCE_DEG", "cofs_factors", "cofs_departures",
           "fit_cofs_actuator", "CofsActuatorScan", "cofs_actuator_scan",
           "DAMPING_SCAN_GAINS", "slewing_beam_damping_scan", "phase_targets", "report_gains",
           "VELOCITY_GAIN_RANGE_V_S_RAD", "GAIN_SEARCH_MAX_V_S_RAD", "infer_report_gains",
           "ReportDesign", "report_design", "VELOCITY_GAINS_V_S_RAD", "velocity_gain_scan",
           "report_damping_scan", "LOCI", "locus_gains", "FRINGE_ELONGATION_M", "SLEW_DT_S", "DURATION_S",
           "RECORD_EVERY", "SLEW_DEG", "DEADBAND_V", "SATURATION_V", "RINGING_FROM_S",
           "FIGURE_SLEWS", "TABLE_SLEWS", "deadband_v", "report_slews", "slew_grid",
           "SlewView", "slew_view_data"]

# --- sizes ---------------------------------------------------------------------------------------

#: Clamped-free modes of the design model (sec. 4.1: G(s) is designed on three modes).
DESIGN_MODES = 3
#: Modes of the report's robustness check (sec. 4.1: "the three mode compensator ... on a six
#: mode model").
CHECK_MODES = 6
#: The relative error of eq. 12's linear approximation that bounds the sensor's linear range
#: in the chapter, its figures and Exercise 9.1 (the workbook's choice; the report gives none).
LINEAR_RANGE_ERROR = 0.05

# --- the printed transfer functions ---------------------------------------------------------------

#: Re-readings of the printed transfer functions (issue 10): ``(equation, reading)`` → the
#: factor replaced, as ``(part, kind, printed (a, b), read (a, b))``. ``"33"``: App. A eq. 9's
#: second denominator factor read (s + 1.3)² + 33² instead of the printed 3.3² (a decimal point
#: too many). The printed 3.3 rad/s pair has ζ = 0.37, which Remark 2 excludes from the
#: departure-angle argument; read as 33 rad/s the two modes lie at 4.8 and 33 rad/s, where the
#: workbook's own fibre model puts them (5.0 and 33.8 rad/s), and eq. 9 gives the printed
#: departure angles 85° and −92°.
READINGS: dict[tuple[int, str], tuple[str, str, tuple[float, float], tuple[float, float]]] = {
    (9, "33"): ("den", "complex", (1.3, 3.3), (1.3, 33.0)),
}
#: The reading of eq. 9 the chapter and the ledger follow.
SLEWING_BEAM_READING = "33"
#: The equation of the fibre testbed's compensator G(s) = (s + 2)/((s + 7)(s + 30)) (sec. 4.1).
COMPENSATOR_EQUATION = 50


@lru_cache(maxsize=None)
def report_factors(equation: int, *, reading: str = "printed"
                   ) -> tuple[float, np.ndarray, np.ndarray]:
    """(gain, zeros, poles) of one printed transfer function (eq. 5, 7, 9, 10 or 50 of the
    fibre report; eq. 8 is 1/eq. 7), from the factor-by-factor csv, roots exact per factor.

    A ``lead`` factor (a s + 1) contributes the root −1/a and the gain a, so that the
    product of gain and monic factors equals the printed expression.

    Parameters
    ----------
    equation : int
        The report's equation number.
    reading : str, keyword-only
        ``"printed"`` (default): as the csv has it; or a re-reading of :data:`READINGS`
        (``reading="33"`` for eq. 9).

    Returns
    -------
    (float, numpy.ndarray, numpy.ndarray)
        The constant gain, the zeros and the poles (complex arrays).

    Raises
    ------
    ValueError
        For an equation the csv does not have, or a reading not defined for it.
    """
    if reading != "printed" and (equation, reading) not in READINGS:
        known = sorted(r for e, r in READINGS if e == equation)
        raise ValueError(f"reading = {reading!r} for eq. {equation}: the readings defined are "
                         f"{['printed'] + known}")
    if equation == 8:
        k, z, p = report_factors(7)
        return 1.0 / k, p, z
    table = published.load("vt_fiber1989_transfer_functions", ("part", "kind")).rows
    rows = [r for r in table if r["equation"] == str(equation)]
    if not rows:
        eqs = sorted({int(r["equation"]) for r in table})
        raise ValueError(f"equation = {equation!r}: the csv has eqs {eqs} (and 8 = 1/eq. 7)")
    swap = READINGS.get((equation, reading))
    gain, zeros, poles = 1.0, [], []
    replaced = False
    for r in rows:
        kind, power = r["kind"], int(float(r["power"]))
        a = float(r["a"]) if r["a"] else None
        b = float(r["b"]) if r["b"] else None
        if swap and (r["part"], kind, (a, b)) == swap[:3]:
            a, b = swap[3]
            replaced = True
        if kind == "gain":
            gain *= a ** power
            continue
        if kind == "s":
            roots = [0.0]
        elif kind == "real":
            roots = [-a]
        elif kind == "complex":
            roots = [complex(-a, b), complex(-a, -b)]
        elif kind == "quadratic":
            roots = list(np.roots([1.0, a, b]))
        elif kind == "lead":
            roots = [-1.0 / a]
            gain *= a ** (power if r["part"] == "num" else -power)
        else:
            raise ValueError(f"unknown factor kind {kind!r} in eq. {equation}")
        (zeros if r["part"] == "num" else poles).extend(roots * power)
    if swap and not replaced:
        raise ValueError(f"reading {reading!r}: eq. {equation} has no factor {swap[:3]!r}")
    return gain, np.array(zeros, dtype=complex), np.array(poles, dtype=complex)


def report_tf(equation: int, *, reading: str = "printed") -> ct.TransferFunction:
    """The printed transfer function of ``equation`` (or its ``reading``) as a
    ``control.TransferFunction``.

    Parameters
    ----------
    equation : int
        The report's equation number (see :func:`report_factors`).
    reading : str, keyword-only
        ``"printed"`` or a re-reading of :data:`READINGS`.

    Returns
    -------
    control.TransferFunction
        Named ``P_cofs`` (eq. 5), ``C_lag`` (7), ``C_lead`` (8), ``P_slew`` (9), ``C_slew``
        (10) or ``G`` (50).
    """
    k, z, p = report_factors(equation, reading=reading)
    num = k * np.real_if_close(np.poly(z)) if z.size else np.array([k])
    den = np.real_if_close(np.poly(p)) if p.size else np.array([1.0])
    names = {5: "P_cofs", 7: "C_lag", 8: "C_lead", 9: "P_slew", 10: "C_slew", 50: "G"}
    return ct.tf(np.real(num), np.real(den), name=names.get(equation, f"eq{equation}"))


def compensator() -> ct.TransferFunction:
    """G(s) = (s + 2)/((s + 7)(s + 30)), eq. 50 of the fibre report (in 1/s).

    Returns
    -------
    control.TransferFunction
    """
    return report_tf(COMPENSATOR_EQUATION)


# --- App. A Example 1 read with a proof-mass actuator's pole pair ---------------------------------

#: Largest |φ − printed| [deg] of modes 1 and 2 for an actuator pair to count as fitting (the
#: ledger's 5°: whole degrees probably read off a plot).
COFS_TOLERANCE_DEG = 5.0
#: The grid of actuator pairs scanned: ω_a [rad/s] geometric from, to, points; ζ_a linear.
ACTUATOR_OMEGA_GRID = (0.2, 30.0, 400)
ACTUATOR_DAMPING_GRID = (0.01, 0.99, 197)


def _printed_cofs_angles() -> np.ndarray:
    rows = published.load("vt_fiber1989_appA_departure_angles").rows
    return np.array([float(r["phi_deg"]) for r in rows if r["example"] == "cofs1_mast"][:2])


def cofs_factors(actuator: ActuatorPair | None = None) -> tuple[float, np.ndarray, np.ndarray]:
    """(gain, zeros, poles) of App. A eq. 5 (COFS-I mast), as printed or with ``actuator``'s
    pole pair added to the denominator (then proper: degree 9 over degree 10).

    Parameters
    ----------
    actuator : ActuatorPair, optional
        The proof-mass actuator's pair; ``None`` for eq. 5 as printed (improper, 9 over 8).

    Returns
    -------
    (float, numpy.ndarray, numpy.ndarray)
        The gain 3.4, the zeros and the poles.
    """
    k, z, p = report_factors(5)
    if actuator is None:
        return k, z, p
    return k, z, np.r_[p, actuator.poles]


def cofs_departures(omega_rad_s=None, damping=None, *, compensator: int | None = None
                    ) -> np.ndarray:
    """Departure angles [deg] of eq. 5's four modes (positive gain), with an actuator pair.

    Parameters
    ----------
    omega_rad_s, damping : float or array, optional
        The actuator pair (broadcast together); ``None`` for eq. 5 as printed.
    compensator : {None, 7, 8}, keyword-only
        Multiply by C_lag (eq. 7) or C_lead (eq. 8) first.

    Returns
    -------
    numpy.ndarray
        φ_1…φ_4 in (−180°, 180°], last axis the mode.

    Raises
    ------
    ValueError
        For another compensator, or only one of the pair's two numbers.
    """
    k, z, p = report_factors(5)
    if compensator is not None:
        if compensator not in (7, 8):
            raise ValueError(f"compensator = {compensator!r}: 7 (C_lag), 8 (C_lead) or None")
        kc, zc, pc_ = report_factors(compensator)
        z, p, k = np.r_[z, zc], np.r_[p, pc_], k * kc
    d = departure_angles((z, p), gain_sign=1 if k > 0 else -1)
    structural = np.array([np.min(np.abs(q - report_factors(5)[2])) < 1e-9 for q in d.poles])
    base, modes = d.angle_deg[structural], d.poles[structural]
    if omega_rad_s is None and damping is None:
        return base
    if omega_rad_s is None or damping is None:
        raise ValueError("give both omega_rad_s and damping of the actuator pair, or neither")
    return wrap_deg(base - actuator_angle_deg(modes, omega_rad_s, damping))


def fit_cofs_actuator(phi_deg=None) -> ActuatorPair:
    """The actuator pair that gives eq. 5 the printed departure angles of modes 1 and 2.

    Two parameters for two angles (−14°, −145° by default, from
    ``vt_fiber1989_appA_departure_angles.csv``): a fitted choice, so the angles it reproduces
    are plausibility for the reading, not proof of it.

    Parameters
    ----------
    phi_deg : (float, float), optional
        Target φ_1, φ_2 [deg]; the printed ones by default.

    Returns
    -------
    ActuatorPair

    Raises
    ------
    ValueError
        If no pair in 0.1–100 rad/s, 0 < ζ < 1 reproduces the targets to 0.01°.
    """
    from scipy.optimize import least_squares
    target = _printed_cofs_angles() if phi_deg is None else np.asarray(phi_deg, float)
    if target.shape != (2,) or np.any(~np.isfinite(target)):
        raise ValueError(f"phi_deg = {phi_deg!r} deg: two finite angles (modes 1 and 2)")
    scan = cofs_actuator_scan(tolerance_deg=180.0)
    err = np.max(np.abs(wrap_deg(scan.departure_deg[:, :2] - target)), axis=1)
    i = int(np.argmin(err))

    def resid(x):
        return wrap_deg(cofs_departures(x[0], x[1])[:2] - target)

    res = least_squares(resid, [scan.omega_rad_s[i], scan.damping[i]],
                        bounds=([0.1, 1e-3], [100.0, 0.999]), xtol=1e-12, ftol=1e-12)
    if np.max(np.abs(resid(res.x))) > 0.01:
        raise ValueError(f"no actuator pair gives phi_1, phi_2 = {tuple(target)} deg "
                         f"(closest {tuple(resid(res.x) + target)})")
    return ActuatorPair(float(res.x[0]), float(res.x[1]))


@dataclass(frozen=True, eq=False)
class CofsActuatorScan:
    """Actuator pairs (ω_a, ζ_a) on a grid for which eq. 5 gives the printed φ_1, φ_2 within
    ``tolerance_deg``, and what each then gives: ``departure_deg`` (n, 4) without a
    compensator, ``lag_deg`` and ``lead_deg`` with C_lag (eq. 7) and C_lead (eq. 8)."""

    tolerance_deg: float
    omega_rad_s: np.ndarray
    damping: np.ndarray
    departure_deg: np.ndarray
    lag_deg: np.ndarray
    lead_deg: np.ndarray

    def span(self, which: str, mode: int, *, near_deg: float = 0.0) -> tuple[float, float]:
        """(lo, hi) of one mode's angle [deg] over the pairs, unwrapped to lie within 180° of
        ``near_deg`` (so that a range across ±180° stays one interval).

        Parameters
        ----------
        which : {"departure", "lag", "lead"}
            Without a compensator, with C_lag or with C_lead.
        mode : int
            The mode, from 1.
        near_deg : float, keyword-only
            The angle [deg] the range is unwrapped around.

        Returns
        -------
        (float, float)
        """
        a = {"departure": self.departure_deg, "lag": self.lag_deg, "lead": self.lead_deg}[which]
        v = near_deg + wrap_deg(a[:, mode - 1] - near_deg)
        return float(v.min()), float(v.max())


@lru_cache(maxsize=8)
def cofs_actuator_scan(*, tolerance_deg: float = COFS_TOLERANCE_DEG,
                       n_omega: int = ACTUATOR_OMEGA_GRID[2],
                       n_damping: int = ACTUATOR_DAMPING_GRID[2]) -> CofsActuatorScan:
    """Every actuator pair on a grid (:data:`ACTUATOR_OMEGA_GRID`, geometric in ω_a;
    :data:`ACTUATOR_DAMPING_GRID`, linear in ζ_a) whose φ_1, φ_2 lie within ``tolerance_deg``
    of the printed −14°, −145° (App. A Example 1).

    Parameters
    ----------
    tolerance_deg : float, keyword-only
        Largest |φ − printed| [deg] accepted for modes 1 and 2 (:data:`COFS_TOLERANCE_DEG`).
    n_omega, n_damping : int, keyword-only
        Grid points in ω_a and ζ_a.

    Returns
    -------
    CofsActuatorScan
    """
    check_value("tolerance_deg", tolerance_deg, "positive", "deg")
    target = _printed_cofs_angles()
    w, z = np.meshgrid(np.geomspace(*ACTUATOR_OMEGA_GRID[:2], n_omega),
                       np.linspace(*ACTUATOR_DAMPING_GRID[:2], n_damping))
    w, z = w.ravel(), z.ravel()
    dep = cofs_departures(w, z)
    ok = np.all(np.abs(wrap_deg(dep[:, :2] - target)) <= tolerance_deg, axis=1)
    w, z = w[ok], z[ok]
    return CofsActuatorScan(float(tolerance_deg), w, z, dep[ok],
                            cofs_departures(w, z, compensator=7),
                            cofs_departures(w, z, compensator=8))


# --- App. A Example 2 --------------------------------------------------------------------------

#: Gains of each damping scan, from k = 0 to just below the stability limit.
DAMPING_SCAN_GAINS = 1201


@lru_cache(maxsize=8)
def slewing_beam_damping_scan(*, reading: str = SLEWING_BEAM_READING,
                              compensator: int = COMPENSATOR_EQUATION,
                              n_gains: int = DAMPING_SCAN_GAINS) -> DampingScan:
    """:func:`beamlab.phase_compensation.damping_scan` of App. A eq. 9 (the report's own
    transfer function of the fibre testbed; by default read with 33 rad/s) with eq. 50's G(s)
    or eq. 10's C(s), positive gain on the negative gain −2.3 of eq. 9, as App. A's Figs 8 and
    10; both modes.

    Parameters
    ----------
    reading : str, keyword-only
        ``"33"`` (default) or ``"printed"`` (see :func:`report_factors`).
    compensator : {50, 10}, keyword-only
        G of sec. 4.1 or C of App. A.
    n_gains : int, keyword-only
        Grid points from k = 0 to the stability limit.

    Returns
    -------
    DampingScan

    Raises
    ------
    ValueError
        For another compensator or an unknown reading.
    """
    if compensator not in (10, 50):
        raise ValueError(f"compensator = {compensator!r}: 50 (G of sec. 4.1) or 10 (App. A)")
    k9, z9, p9 = report_factors(9, reading=reading)
    plant = report_tf(9, reading=reading)
    loop = ct.series(ct.ss(report_tf(compensator)), ct.ss(plant))
    upper = p9[p9.imag > 0]
    return damping_scan(loop, upper[np.argsort(upper.imag)], gain_sign=1, n_gains=n_gains)


# --- the fibre testbed's gains (sec. 4.1) --------------------------------------------------------

def phase_targets() -> tuple[tuple[float, float], ...]:
    """Sec. 4.1's phase targets, ((ω [rad/s], phase to add [deg]), ...), as printed: "add
    about 60 degrees of phase at 5 radians per second and about −45 at 31".

    Returns
    -------
    tuple of (float, float)
        From ``data/published/vt_fiber1989_phase_targets.csv``.
    """
    rows = published.load("vt_fiber1989_phase_targets").rows
    return tuple((float(r["omega_rad_s"]), float(r["phase_deg"])) for r in rows)


def report_gains(params: Testbed) -> tuple[float, float, float]:
    """(k_p [V/rad], k_v [V s/rad], k [V s/rad]) as inferred once and recorded in
    ``data/vt_fiber1989.toml`` [other] (see :func:`infer_report_gains`).

    The fibre-loop gain k multiplies eq. 50's G(s) = (s + 2)/((s + 7)(s + 30)) as printed,
    which has the dimension 1/s (it falls as 1/s at high frequency), so k carries a second:
    v [V] = −k [V s/rad] · G(s) [1/s] · y′(l) [rad].

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("vt_fiber1989")``.

    Returns
    -------
    (float, float, float)

    Raises
    ------
    ValueError
        If the testbed does not record the three gains.
    """
    o = params.other
    keys = ("position_gain", "velocity_gain", "fibre_loop_gain")
    missing = [k for k in keys if k not in o]
    if missing:
        raise ValueError(f"testbed {params.name!r} has no {', '.join(missing)} in [other]")
    return tuple(float(o[k].value) for k in keys)


#: The velocity gains [V s/rad] the inference of k_v searches and :func:`velocity_gain_scan`
#: spans.
VELOCITY_GAIN_RANGE_V_S_RAD = (0.05, 8.0)
#: The largest fibre-loop gain |k| [V s/rad] on the grid on which mode 1's most damped gain
#: is sought (the branch goes unstable near 2564 V s/rad).
GAIN_SEARCH_MAX_V_S_RAD = 3000.0


def infer_report_gains(params: Testbed, *, n_modes: int = DESIGN_MODES
                       ) -> tuple[float, float, float]:
    r"""The three gains the report does not print, each from one statement it does (sec. 4.1).

    1. k_p and k_v: the uncompensated system's dominant poles are those of the phase targets
       (:func:`phase_targets`), "add about 60° of phase at 5 rad/s and about −45° at
       31 rad/s". k_p puts the first lightly damped pair at Im s = 5 rad/s, k_v makes the phase
       required at the second pair equal −45°; both solved together (for k_v in
       :data:`VELOCITY_GAIN_RANGE_V_S_RAD`; the fibre-loop sign is the one for which the first
       pole needs lead, as the report's does). The other two printed numbers (60°, 31 rad/s)
       depend on k_v, which is not printed: :func:`velocity_gain_scan` gives their range.
    2. k: the fibre-loop gain (eq. 50's G(s)) at which mode 1's damping ratio is largest on
       the design model (:func:`beamlab.phase_compensation.most_damping_gain`): a rule, using
       no published number; the damping changes the report states (16 %, 28 %, the six-mode
       remarks) depend on k, which is not printed, so :func:`report_damping_scan` gives their
       range over every stable gain. (Read as 16 % of itself, mode 1's increase would fix
       k ≈ 120 V s/rad, at which the fibre loop barely changes the slews of Figs 11–12 that
       the report says "settle out much faster"; read as 16 percentage points, no stable gain
       reaches it.)

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("vt_fiber1989")``.
    n_modes : int, keyword-only
        Modes of the design model (:data:`DESIGN_MODES`).

    Returns
    -------
    (float, float, float)
        (k_p [V/rad], k_v [V s/rad], k [V s/rad]).
    """
    from scipy.optimize import brentq
    (first_pole_rad_s, _), (_, second_phase_deg) = phase_targets()

    def kp_for(kv):
        return position_gain_for_pole(params, n_modes, kv_v_s_rad=kv,
                                      first_pole_rad_s=first_pole_rad_s)

    def required_second(kv):
        return float(required_phases(params, n_modes, kp_v_rad=kp_for(kv), kv_v_s_rad=kv)[1])

    kv = brentq(lambda kv: required_second(kv) - second_phase_deg,
                *VELOCITY_GAIN_RANGE_V_S_RAD, xtol=1e-10)
    kp = kp_for(kv)
    sign = fibre_loop_sign(params, n_modes, kp_v_rad=kp, kv_v_s_rad=kv)
    k = most_damping_gain(params, n_modes, kp_v_rad=kp, kv_v_s_rad=kv,
                          compensator=compensator(), gain_sign=sign,
                          k_max=GAIN_SEARCH_MAX_V_S_RAD)
    return float(kp), float(kv), k


# --- the design with the recorded gains -----------------------------------------------------------

@dataclass(frozen=True, eq=False)
class ReportDesign:
    """The fibre testbed's design with the recorded gains, on an ``n_modes`` model.

    ``uncompensated`` and ``compensated`` are the lowest ``n_modes`` lightly damped poles
    (Im > 0) without and with the fibre loop k G(s) (eq. 50); ``departure`` the departure
    angles of the uncompensated loop for the design's gain sign, ``required_deg`` the phase
    to add for 180°, ``g_phase_deg`` arg G at each pole's frequency.
    """

    n_modes: int
    kp: float
    kv: float
    loop_gain: float
    uncompensated: np.ndarray
    compensated: np.ndarray
    departure: DepartureAngles
    required_deg: np.ndarray
    g_phase_deg: np.ndarray

    @property
    def zeta_uncompensated(self) -> np.ndarray:
        """The damping ratios of ``uncompensated``."""
        return damping_ratio(self.uncompensated)

    @property
    def zeta_compensated(self) -> np.ndarray:
        """The damping ratios of ``compensated``."""
        return damping_ratio(self.compensated)

    @property
    def relative_change_percent(self) -> np.ndarray:
        """100 (ζ_c/ζ_u − 1): the damping's change as a percentage of itself."""
        return 100 * (self.zeta_compensated / self.zeta_uncompensated - 1)

    @property
    def point_change_percent(self) -> np.ndarray:
        """100 (ζ_c − ζ_u): the change in percentage points of the damping ratio."""
        return 100 * (self.zeta_compensated - self.zeta_uncompensated)


@lru_cache(maxsize=16)
def report_design(params: Testbed, *, n_modes: int = DESIGN_MODES,
                  loop_gain: float | None = None) -> ReportDesign:
    """:class:`ReportDesign` with the recorded gains (or another fibre-loop ``loop_gain``).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("vt_fiber1989")``.
    n_modes : int, keyword-only
        Modes of the model (:data:`DESIGN_MODES`, or :data:`CHECK_MODES` for the check).
    loop_gain : float, optional, keyword-only
        k [V s/rad]; the recorded one by default.

    Returns
    -------
    ReportDesign
    """
    kp, kv, k = report_gains(params)
    if loop_gain is not None:
        k = check_value("loop_gain", loop_gain, "real", "V s/rad")
    loop = loop_system(params, n_modes, kp_v_rad=kp, kv_v_s_rad=kv)
    unc = mode_poles(np.linalg.eigvals(np.asarray(loop.A)), n_modes)
    sign = 1 if k >= 0 else -1
    dep = departure_angles(loop, gain_sign=sign).first(n_modes)
    G = compensator()
    comp = mode_poles(fibre_compensated_poles(params, n_modes, kp_v_rad=kp, kv_v_s_rad=kv,
                                              loop_gain=k, compensator=G), n_modes)
    return ReportDesign(n_modes, kp, kv, k, unc, comp, dep, required_phase(dep.angle_deg),
                        compensator_phase(G, unc.imag))


#: Velocity gains [V s/rad] scanned by :func:`velocity_gain_scan` (the bracket the inference
#: of k_v searches, geometric; the recorded value is added).
VELOCITY_GAINS_V_S_RAD = tuple(float(v) for v in np.geomspace(*VELOCITY_GAIN_RANGE_V_S_RAD, 15))


@lru_cache(maxsize=8)
def velocity_gain_scan(params: Testbed, *, n_modes: int = DESIGN_MODES) -> VelocityGainScan:
    """The second pole's frequency and the phases to add, over the velocity gains (sec. 4.1).

    The report prints neither k_p nor k_v; the workbook fixes k_p by the first pole's 5 rad/s
    and k_v by the −45° (:func:`infer_report_gains`). Scanning k_v over
    :data:`VELOCITY_GAINS_V_S_RAD` and the recorded one (with k_p re-solved for the first
    phase target's frequency) gives the range of what the other two printed numbers
    (31 rad/s, 60°) could be.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("vt_fiber1989")``.
    n_modes : int, keyword-only
        Modes of the model.

    Returns
    -------
    VelocityGainScan
    """
    (first_pole_rad_s, _), _ = phase_targets()
    return phase_compensation.velocity_gain_scan(params, n_modes, first_pole_rad_s=first_pole_rad_s,
                                kv_v_s_rad=VELOCITY_GAINS_V_S_RAD + (report_gains(params)[1],))


@lru_cache(maxsize=8)
def report_damping_scan(params: Testbed, *, n_modes: int = DESIGN_MODES,
                        n_gains: int = DAMPING_SCAN_GAINS) -> DampingScan:
    """:func:`beamlab.phase_compensation.damping_scan` of the fibre testbed's loop with
    eq. 50's G(s) (the recorded k_p, k_v; the sign of the recorded fibre-loop gain), its
    ``n_modes`` lowest modes (sec. 4.1).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("vt_fiber1989")``.
    n_modes : int, keyword-only
        Modes of the model (:data:`DESIGN_MODES`; :data:`CHECK_MODES`: the report's check).
    n_gains : int, keyword-only
        Grid points from k = 0 to the stability limit [V s/rad].

    Returns
    -------
    DampingScan
    """
    kp, kv, k = report_gains(params)
    loop = loop_system(params, n_modes, kp_v_rad=kp, kv_v_s_rad=kv, compensator=compensator())
    unc = mode_poles(np.linalg.eigvals(np.asarray(
        loop_system(params, n_modes, kp_v_rad=kp, kv_v_s_rad=kv).A)), n_modes)
    return damping_scan(loop, unc, gain_sign=1 if k >= 0 else -1, n_gains=n_gains,
                        k_max=1e3 * max(1.0, abs(k)))


# --- the chapter's root loci (App. A Figs 3, 6, 8, 10) -------------------------------------------

#: The root loci chapter 9 draws, each with its gains: ``(start, stop, points, k = 0 first)``
#: of a geometric grid (an improper loop, eq. 5 as printed, cannot start at k = 0).
#: ``slewing_beam_c10`` ends at a multiple of its stability limit instead (see
#: :func:`locus_gains`).
LOCI = {
    "cofs": (1e-4, 10 ** 0.5, 400, False),              # eq. 5 (and with the actuator, C_lag)
    "slewing_beam": (1e-4, 0.4, 400, True),             # eq. 9 read with 33 rad/s, k > 0
    "slewing_beam_negative": (1e-4, 3.0, 400, True),    # ... k < 0 (the grid is negated)
    "slewing_beam_c10": (1e-7, 3.0, 500, True),         # ... with C of eq. 10, to 3 x the limit
    "model": (1.0, 10 ** 3.6, 500, True),               # the fibre loop, constant gain, k <> 0
    "model_compensated": (1.0, 10 ** 3.5, 500, True),   # ... with G of eq. 50
}


def locus_gains(locus: str) -> np.ndarray:
    """The gains along which chapter 9 draws one of its root loci (:data:`LOCI`).

    Parameters
    ----------
    locus : str
        A key of :data:`LOCI`.

    Returns
    -------
    numpy.ndarray
        The gains, k = 0 first where the grid starts there; negative for
        ``"slewing_beam_negative"``; for ``"slewing_beam_c10"`` up to 3 times the stability
        limit of eq. 9 (read with 33 rad/s) with eq. 10's C(s).

    Raises
    ------
    ValueError
        For an unknown locus.
    """
    if locus not in LOCI:
        raise ValueError(f"locus = {locus!r}: one of {', '.join(LOCI)}")
    start, stop, n, from_zero = LOCI[locus]
    if locus == "slewing_beam_c10":
        stop *= slewing_beam_damping_scan(compensator=10).stability_limit
    gains = np.geomspace(start, stop, n)
    if from_zero:
        gains = np.r_[0.0, gains]
    return -gains if locus.endswith("_negative") else gains


# --- the slews (sec. 4.2, Figs 11-16) -------------------------------------------------------------

#: NOT from the report (α is not printed): the fibre elongation ∫ε dz that turns the phase Γ
#: through one full fringe (2π), an illustrative value for the simulations of Figs 11–14,
#: chosen so that a 1° slew stays in the linear range and a 15° slew leaves it (as the report
#: describes its small and large slews). α = 2π / this [rad/m].
FRINGE_ELONGATION_M = 200e-6
#: The simulation step [s] (the report's sample rate is not printed; see
#: :func:`beamlab.fibre.simulate_slews` for why it must be well under 2 ms).
SLEW_DT_S = 1e-3
#: Simulated time of every slew [s], kept every :data:`RECORD_EVERY` steps (20 ms).
DURATION_S = 8.0
RECORD_EVERY = 20
#: The explorer's slew positions [deg] and deadbands [V] (the report's 2.0 V among them).
SLEW_DEG = np.round(np.arange(1.0, 15.0 + 1e-9, 1.0), 6)
DEADBAND_V = np.round(np.arange(0.0, 4.0 + 1e-9, 0.5), 6)
SLEW_DEG.setflags(write=False)
DEADBAND_V.setflags(write=False)
#: Amplifier limits [V] offered (the report does not print its level: illustrative choices;
#: inf = no saturation).
SATURATION_V = (math.inf, 5.0, 3.0)
#: The ringing is measured from this time on [s], when the slew itself is over.
RINGING_FROM_S = 4.0
#: The chapter's figure of slews: (slew [deg], deadband [V], title), after Figs 11–15.
FIGURE_SLEWS = ((1.0, 0.0, "1° slew (Figs 11–12)"), (15.0, 0.0, "15° slew (Figs 13–14)"),
                (5.0, 2.0, "5° slew, 2 V deadband (Fig. 15)"))
#: The chapter's table of slews: (slew [deg], deadband [V]).
TABLE_SLEWS = ((1.0, 0.0), (5.0, 0.0), (10.0, 0.0), (15.0, 0.0), (1.0, 2.0), (5.0, 2.0))


def deadband_v(params: Testbed) -> float:
    """The motor's deadband [V] (sec. 3.5: 2.0 V), from ``params.other``.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("vt_fiber1989")``.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If the testbed has no deadband.
    """
    if "deadband" not in params.other:
        raise ValueError(f"testbed {params.name!r} has no deadband in [other]")
    return float(params.other["deadband"].value)


def report_slews(params: Testbed, slew_rad, *, closed=True, deadband_v=0.0, saturation_v=None,
                 duration_s: float = DURATION_S, record_every: int = 1,
                 sine_sensor: bool = True) -> TimeResponse:
    """Slews of the fibre testbed with the report's loop: the recorded gains, eq. 50's G(s),
    the :data:`DESIGN_MODES`-mode beam, :data:`FRINGE_ELONGATION_M`, :data:`SLEW_DT_S`
    (:func:`beamlab.fibre.simulate_slews`).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("vt_fiber1989")``.
    slew_rad : array_like
        Slew angles [rad], broadcast with the batch options below.
    closed : array_like of bool, keyword-only
        Whether the fibre loop is closed ("open loop": position and velocity loops only).
    deadband_v : array_like, keyword-only
        Deadband widths [V] (the report's: :func:`deadband_v`).
    saturation_v : array_like, optional, keyword-only
        Amplifier limits [V]; None or inf for none.
    duration_s : float, keyword-only
        Simulated time [s].
    record_every : int, keyword-only
        Keep every this many steps.
    sine_sensor : bool, keyword-only
        The sensor's sine (True) or its linear approximation.

    Returns
    -------
    beamlab.responses.TimeResponse
        As :func:`beamlab.fibre.simulate_slews`.
    """
    kp, kv, k = report_gains(params)
    return simulate_slews(params, slew_rad, kp_v_rad=kp, kv_v_s_rad=kv, loop_gain=k,
                          compensator=compensator(), fringe_elongation_m=FRINGE_ELONGATION_M,
                          n_modes=DESIGN_MODES, duration_s=duration_s, dt_s=SLEW_DT_S,
                          closed=closed, deadband_v=deadband_v, saturation_v=saturation_v,
                          sine_sensor=sine_sensor, record_every=record_every)


@lru_cache(maxsize=4)
@persistent
def slew_grid(params: Testbed) -> TimeResponse:
    """Every slider position of chapter 9's explorer simulated at once (about 1 s): axes
    slew (:data:`SLEW_DEG`) × open/closed × deadband (:data:`DEADBAND_V`) × saturation
    (:data:`SATURATION_V`), flattened in that order (``info["shape"]``).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("vt_fiber1989")``.

    Returns
    -------
    beamlab.responses.TimeResponse
        :data:`DURATION_S` long, kept every :data:`RECORD_EVERY` steps.
    """
    return report_slews(params, np.radians(SLEW_DEG)[:, None, None, None],
                        closed=np.array([False, True])[None, :, None, None],
                        deadband_v=DEADBAND_V[None, None, :, None],
                        saturation_v=np.array(SATURATION_V)[None, None, None, :],
                        duration_s=DURATION_S, record_every=RECORD_EVERY)


@dataclass(frozen=True, eq=False)
class SlewView:
    """Open and closed loop for one slew and one deadband: fibre signal I_f/(I_p/2), the
    fibre phase ΔΓ [rad], the tip position [m]."""

    slew_deg: float
    deadband_v: float
    saturation_v: float
    t_s: np.ndarray
    fibre_open: np.ndarray
    fibre_closed: np.ndarray
    phase_open: np.ndarray
    phase_closed: np.ndarray
    tip_open_m: np.ndarray
    tip_closed_m: np.ndarray
    tip_target_m: float
    #: The loop's command before the amplifier limit and the deadband, and the motor voltage
    #: after both [V], open and closed loop (None if not recorded).
    command_open_v: np.ndarray | None = None
    command_closed_v: np.ndarray | None = None
    motor_open_v: np.ndarray | None = None
    motor_closed_v: np.ndarray | None = None

    @property
    def peak_command_v(self) -> tuple[float, float]:
        """The largest |command| [V] before the amplifier limit, open and closed loop."""
        if self.command_open_v is None or self.command_closed_v is None:
            raise ValueError("this SlewView was made without its commands")
        return (float(np.abs(self.command_open_v).max()),
                float(np.abs(self.command_closed_v).max()))

    @property
    def clipped_s(self) -> tuple[float, float]:
        """How long [s] the amplifier limit clips the command, open and closed loop (0 without
        a limit), counted on the recorded samples."""
        if self.command_open_v is None or self.command_closed_v is None:
            raise ValueError("this SlewView was made without its commands")
        dt = float(self.t_s[1] - self.t_s[0]) if self.t_s.size > 1 else 0.0
        return tuple(float(np.count_nonzero(np.abs(c) > self.saturation_v) * dt)
                     for c in (self.command_open_v, self.command_closed_v))

    @property
    def peak_phase_rad(self) -> float:
        """The largest |ΔΓ| [rad] of the two runs."""
        return float(max(np.abs(self.phase_open).max(), np.abs(self.phase_closed).max()))

    @property
    def linear(self) -> bool:
        """Whether both runs stay in the sensor's linear range (:data:`LINEAR_RANGE_ERROR`)."""
        return self.peak_phase_rad <= linear_range(LINEAR_RANGE_ERROR)

    def ringing_m(self, *, t_from_s: float = RINGING_FROM_S) -> tuple[float, float]:
        """Half the peak-to-peak tip motion from ``t_from_s`` on, open and closed [m].

        Parameters
        ----------
        t_from_s : float, keyword-only
            Start of the window [s] (:data:`RINGING_FROM_S`).

        Returns
        -------
        (float, float)
            Open loop, closed loop [m].
        """
        late = self.t_s >= t_from_s
        return (float(np.ptp(self.tip_open_m[late]) / 2),
                float(np.ptp(self.tip_closed_m[late]) / 2))


def _grid_index(grid, value: float, name: str, unit: str) -> int:
    grid = np.asarray(grid, dtype=float)
    i = int(np.argmin(np.abs(grid - value))) if math.isfinite(value) else \
        int(np.nonzero(~np.isfinite(grid))[0][0]) if np.any(~np.isfinite(grid)) else -1
    if i < 0 or not (grid[i] == value or abs(grid[i] - value) <= 1e-6):
        raise ValueError(f"{name} = {value!r} {unit}: not on the explorer's grid "
                         f"{', '.join(f'{g:g}' for g in grid[:4])}, …")
    return i


def slew_view_data(params: Testbed, slew_deg: float, deadband_v: float,
                   saturation_v: float = math.inf) -> SlewView:
    """The open- and closed-loop slews of one slider position (looked up in :func:`slew_grid`).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("vt_fiber1989")``.
    slew_deg : float
        A slew of :data:`SLEW_DEG` [deg].
    deadband_v : float
        A deadband of :data:`DEADBAND_V` [V].
    saturation_v : float
        An amplifier limit of :data:`SATURATION_V` [V] (inf: none).

    Returns
    -------
    SlewView

    Raises
    ------
    ValueError
        If a value is not on the grid.
    """
    r = slew_grid(params)
    i = _grid_index(SLEW_DEG, slew_deg, "slew_deg", "deg")
    j = _grid_index(DEADBAND_V, deadband_v, "deadband_v", "V")
    m = _grid_index(SATURATION_V, saturation_v, "saturation_v", "V")
    o, c = (np.ravel_multi_index((i, loop, j, m), r.info["shape"]) for loop in (0, 1))
    return SlewView(float(SLEW_DEG[i]), float(DEADBAND_V[j]), float(SATURATION_V[m]), r.t_s,
                    r.fibre[o], r.fibre[c], r.fibre_linear[o], r.fibre_linear[c], r.tip_m[o],
                    r.tip_m[c], float(params.length * np.radians(SLEW_DEG[i])),
                    command_open_v=r.voltage_v[o], command_closed_v=r.voltage_v[c],
                    motor_open_v=r.motor_v[o], motor_closed_v=r.motor_v[c])
