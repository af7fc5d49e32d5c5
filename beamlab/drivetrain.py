r"""Drive-train non-linearities on the RPI test bed: stiction, backlash, compliance (drive-train paper).

The experiments of the drive-train paper (seed ``002_eccb25d21cd0a600.txt``, sec.
"Experimental results", Figs 11–18) slew the beam through 90° with a PD hub loop, with and
without the PZT pairs damping the beam, while the test bed adds friction, backlash or
compliance to the drive train. This module simulates such a slew, fixed-step and
deterministic, for any controller, case and gear ratio given in :class:`DriveTrainOptions`;
the paper's (its gains, its three non-linearities and their sizes, the LQR of the PZT loop,
the direct drive and the gear-ratio scan) are :mod:`beamlab.pzt_paper`'s.

Model (the model values are stated once; see ``data/rpi_pzt1994.toml`` [other]):

* The hub–beam part is the coupled model of eqs 21–26 (:func:`beamlab.pzt.pzt_model`) with
  ``n_modes`` modes; the PZT gain may be designed on fewer (spill-over is then present).
* The motor is driven by a current amplifier (Tables E–F): its torque is k_motor k_amp V,
  saturated at 10 V (2.049 N m), with no back-EMF damping (the amplifier's current loop
  cancels it; see :func:`beamlab.pzt.pzt_model`).
* Gear ratio: none is printed (the chapter's drive is direct, ``gear_ratio = 1``). A ratio
  N multiplies the torque at the spindle by N and refers the rotor inertia to the spindle as
  N² I_motor; backlash and compliance are taken at the spindle side.
* Rigid drive: the motor rotor is part of the hub. With backlash or compliance the rotor
  (Table A I_motor, referred to the spindle) is a separate inertia joined to the spindle–clamp
  hub by a torsional spring :math:`k = 1/c` (compliance :math:`c`) acting only outside a dead
  zone of width :math:`b` (backlash): :math:`\tau_s = k\,(\Delta - \mathrm{sat}(\Delta, b/2))`,
  :math:`\Delta = \theta_m - \theta_h`. Backlash without compliance uses a stiff contact
  (``backlash_contact_stiffness``); with backlash, the engaged contact is damped
  (``backlash_contact_damping_ratio``) so that impacts are partly plastic. Viscous friction
  acts on the hub.
* Friction (Karnopp type) acts on the hub: inside a small velocity band the hub sticks as
  long as the torque needed to hold it is below the static level; sliding, it feels the
  dynamic level times :math:`\mathrm{sign}(\dot\theta_h)`. The levels are Table A's
  μ_static, μ_dynamic (``stiction``) plus an added friction torque (``added_friction_nm``,
  a Coulomb brake adding the same torque to both levels; Figs 13–14 add 2.271 N m, more
  than a direct drive's 2.049 N m at 10 V: :func:`friction_breakaway_gear_ratio`). The torque needed to hold the hub is taken from
  the discrete step itself, so sticking is exact at any step size and the friction never
  reverses the motion.
* The linear part is discretised exactly (zero-order hold). Backlash impacts are *located*,
  not left to the step: a contact change inside a step (seen at the step's end, or in a
  cubic Hermite interpolation of the twist Δ between its ends) makes the step be re-done in
  sub-steps of a sixteenth of the contact's period :math:`2\pi/\omega_c`,
  :math:`\omega_c = \sqrt{k/I_{motor}}` (13 µs for the default contact; a 2 ms step holds 10
  contact periods, and an impact lasts about 121 µs, so the step alone cannot resolve it);
  inside a sub-step each opening or closing is found by bisection to 10 ns, and the sub-steps
  continue until three whole steps pass without a contact change. The times are kept in
  the response's ``info["contact_times_s"]``. A free flight shorter than one sub-step between two
  contacts is not resolved.
* Controller (sampled every step): :math:`V_m = \mathrm{sat}_{10\,V}(k_p(\theta_r - \theta_h)
  - k_d\dot\theta_h)` with the angle measured at the spindle (or the rotor, ``sensor``),
  and with PZTs :math:`V_{pzt} = \mathrm{sat}(-K_{pzt}[q;\dot q])`, the given gain on the
  modal states of its design model (full modal state, as the paper's full-state feedback).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .linsys import zoh
from .params import Testbed, check_count
from .pzt import other_value, pzt_model
from .responses import TimeResponse

__all__ = ["DriveTrainOptions", "DriveTrainMatrices", "simulate", "energy", "deadzone",
           "linear_matrices", "first_frequency_hz", "friction_breakaway_gear_ratio",
           "inertia_matched_gear_ratio", "rotor_spring_frequency_hz", "contact_substep_s",
           "gear_ratio_scan", "slew_completed_fraction", "residual_strain_rms",
           "EVENT_TOLERANCE_S", "SUBSTEPS_PER_CONTACT_PERIOD", "BACKLASH_MAX_RAD"]

#: Sub-steps per contact period 2π/ω_c when a backlash contact changes inside a step.
SUBSTEPS_PER_CONTACT_PERIOD = 16
#: Bisection tolerance on the time of a backlash contact change [s].
EVENT_TOLERANCE_S = 1e-8
_FINE_WINDOW_STEPS = 3            # whole steps without a contact change before coarse again
_MAX_EVENTS_PER_SUBSTEP = 32      # a grazing contact may chatter: then finish the sub-step
_HERMITE_S = tuple(np.linspace(0.0, 1.0, 9)[1:-1])
#: The widest dead zone the test bed can set (sec. "Experimental results": 4.0 mrad) [rad].
BACKLASH_MAX_RAD = 4.0e-3


def deadzone(delta, width: float):
    """Spring twist outside the backlash gap: Δ − sat(Δ, b/2) (zero inside |Δ| ≤ b/2).

    Parameters
    ----------
    delta : array_like
        The twist θ_m − θ_h [rad].
    width : float
        The gap b [rad].

    Returns
    -------
    numpy.ndarray
        The twist the spring feels [rad].
    """
    delta = np.asarray(delta, dtype=float)
    half = 0.5 * width
    return delta - np.clip(delta, -half, half)


@dataclass(frozen=True, kw_only=True)
class DriveTrainOptions:
    """Options of one slew simulation (SI; keyword-only). The defaults are neutral (no
    non-linearity, direct drive, no controller gains); the paper's are
    :func:`beamlab.pzt_paper.case_options`.

    Attributes
    ----------
    n_modes : int
        Beam modes simulated (required).
    stiction : bool
        Coulomb friction on the hub (Table A μ_static, μ_dynamic), Karnopp type.
    added_friction_nm : float
        Friction torque added on the hub, to both the static and the dynamic level [N m].
    backlash_rad : float
        Width of the drive-train dead zone, 0 to :data:`BACKLASH_MAX_RAD`.
    compliance_rad_per_nm : float
        Drive-train compliance, 0 (rigid) or e.g. 1.4e-4 rad/(N m).
    gear_ratio : float
        Motor turns per spindle turn, ≥ 1 (1 = direct drive). The spindle torque is N times
        the motor's; the rotor inertia is referred to the spindle as N² I_motor.
    rotor_damping_nm_s : float
        Viscous damping on the motor shaft [N m s], referred to the spindle as N² times it.
    pd_gains : tuple of float
        (k_p [V/rad], k_d [V s/rad]) of the PD hub loop.
    slew_rad : float
        Reference step of the hub [rad].
    pzt_positions_m : tuple of float
        Centres of the PZT patch pairs [m] (:func:`beamlab.pzt.pzt_model`); none by default.
    pzt_gain : tuple of tuple of float
        The PZT loop's state feedback, one row per pair over its design model's state
        [θ, q_1..q_d, θ̇, q̇_1..q̇_d] (e.g. rows 1.. of an :class:`beamlab.pzt.LqrDesign`'s
        ``K``); only the modal entries are used. Empty: no PZT loop.
    pzt_v_max : float
        Saturation of the PZT commands [V].
    static_friction_nm, dynamic_friction_nm : float, optional
        Override Table A's friction levels.
    duration_s, dt_s : float
        Length and fixed step of the simulation.
    open_loop_torque_nm : float, optional
        Replace the controllers by this constant motor torque (tests of physical sense).
    motor_locked : bool
        Hold the motor rotor still (a very large rotor inertia): the hub then sits on the
        drive-train spring.
    initial_tip_m : float
        Initial tip deflection in mode 1 (a free-vibration start).
    initial_rotor_rate_rad_s : float
        Initial rotor speed (referred to the spindle) with the hub at rest, from the middle of
        the backlash gap (tests of the impacts).
    stick_band_rad_s : float
        Karnopp velocity band.
    sensor : {"hub", "motor"}
        The angle the PD loop reads: the spindle ("hub") or the motor rotor. With a compliant
        drive and the rotor read, the sampled rate loop on the light rotor limit-cycles.

    Raises
    ------
    ValueError
        Naming the option, its value and unit, for a value outside its range.
    """

    n_modes: int
    stiction: bool = False
    added_friction_nm: float = 0.0
    backlash_rad: float = 0.0
    compliance_rad_per_nm: float = 0.0
    gear_ratio: float = 1.0
    rotor_damping_nm_s: float = 0.0
    pd_gains: tuple[float, float] = (0.0, 0.0)
    slew_rad: float = 0.0
    pzt_positions_m: tuple[float, ...] = ()
    pzt_gain: tuple[tuple[float, ...], ...] = ()
    pzt_v_max: float = math.inf
    static_friction_nm: float | None = None
    dynamic_friction_nm: float | None = None
    duration_s: float = 10.0
    dt_s: float = 2e-3
    open_loop_torque_nm: float | None = None
    motor_locked: bool = False
    initial_tip_m: float = 0.0
    initial_rotor_rate_rad_s: float = 0.0
    stick_band_rad_s: float = 1e-4
    sensor: str = "hub"

    def __post_init__(self):
        check_count("n_modes", self.n_modes, minimum=1, unit="modes")
        if self.sensor not in ("motor", "hub"):
            raise ValueError(f"sensor = {self.sensor!r}: the PD loop measures the 'motor' "
                             "(rotor) angle or the 'hub' (spindle) angle")
        if not 0.0 <= self.backlash_rad <= BACKLASH_MAX_RAD * (1 + 1e-12):
            raise ValueError(f"backlash_rad = {self.backlash_rad!r} rad: must lie in "
                             "[0, 4.0e-3] rad (the test bed's maximum, 4.0 mrad)")
        if not np.isfinite(self.compliance_rad_per_nm) or self.compliance_rad_per_nm < 0:
            raise ValueError(f"compliance_rad_per_nm = {self.compliance_rad_per_nm!r} rad/(N m): "
                             "must be ≥ 0 (0 is a rigid drive)")
        if not np.isfinite(self.gear_ratio) or self.gear_ratio < 1:
            raise ValueError(f"gear_ratio = {self.gear_ratio!r} (motor turns per spindle turn): "
                             "must be ≥ 1 (1 is a direct drive)")
        if not np.isfinite(self.rotor_damping_nm_s) or self.rotor_damping_nm_s < 0:
            raise ValueError(f"rotor_damping_nm_s = {self.rotor_damping_nm_s!r} N m s: must "
                             "be ≥ 0")
        if not np.isfinite(self.added_friction_nm) or self.added_friction_nm < 0:
            raise ValueError(f"added_friction_nm = {self.added_friction_nm!r} N m: must be ≥ 0")
        if not np.isfinite(self.initial_rotor_rate_rad_s):
            raise ValueError(f"initial_rotor_rate_rad_s = {self.initial_rotor_rate_rad_s!r} "
                             "rad/s: must be finite")
        if len(self.pd_gains) != 2 or not all(np.isfinite(g) for g in self.pd_gains):
            raise ValueError(f"pd_gains = {self.pd_gains!r}: need (k_p in V/rad, k_d in "
                             "V s/rad), both finite")
        if not np.isfinite(self.slew_rad):
            raise ValueError(f"slew_rad = {self.slew_rad!r} rad: must be finite")
        for name in ("duration_s", "dt_s", "stick_band_rad_s"):
            v = getattr(self, name)
            if not np.isfinite(v) or v <= 0:
                raise ValueError(f"{name} = {v!r} s: must be positive" if name != "stick_band_rad_s"
                                 else f"{name} = {v!r} rad/s: must be positive")
        if self.dt_s > 5e-3:
            raise ValueError(f"dt_s = {self.dt_s!r} s: at most 5e-3 s (the controller samples "
                             "every step)")
        for name in ("static_friction_nm", "dynamic_friction_nm"):
            v = getattr(self, name)
            if v is not None and (not np.isfinite(v) or v < 0):
                raise ValueError(f"{name} = {v!r} N m: must be ≥ 0")
        if self.pzt_gain:
            rows = {len(r) for r in self.pzt_gain}
            d = next(iter(rows)) // 2 - 1
            if (len(self.pzt_gain) != len(self.pzt_positions_m) or len(rows) != 1
                    or next(iter(rows)) % 2 or not 1 <= d <= self.n_modes):
                raise ValueError(f"pzt_gain: {len(self.pzt_gain)} rows of lengths "
                                 f"{sorted(rows)}: need one row per PZT pair "
                                 f"({len(self.pzt_positions_m)}), each over [theta, q_1..q_d, "
                                 f"rates] with 1 <= d <= n_modes ({self.n_modes})")
        if not self.pzt_v_max > 0:
            raise ValueError(f"pzt_v_max = {self.pzt_v_max!r} V: must be positive")

    @property
    def two_inertia(self) -> bool:
        """True when the rotor is separate from the hub (backlash or compliance)."""
        return self.backlash_rad > 0 or self.compliance_rad_per_nm > 0

    @property
    def use_pzt(self) -> bool:
        """True when the PZT loop is closed (a ``pzt_gain`` is given)."""
        return bool(self.pzt_gain)


def friction_breakaway_gear_ratio(params: Testbed, *, added_friction_nm: float) -> float:
    """The smallest gear ratio at which the saturated motor (k_motor k_amp × Table F's 10 V =
    2.049 N m) can break the hub free of Table A's static friction plus an added friction:
    (μ_static + added) / (k_motor k_amp V_max).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    added_friction_nm : float, keyword-only
        The friction added on the hub [N m] (Figs 13–14: 2.271).

    Returns
    -------
    float
        The ratio; above 1, a direct drive cannot move the hub.
    """
    torque_max = params.amp_motor_gain_nm_per_v * other_value(params, "command_voltage_max")
    return (other_value(params, "static_friction") + added_friction_nm) / torque_max


def inertia_matched_gear_ratio(params: Testbed) -> float:
    """The gear ratio that gives the spindle the largest acceleration per motor torque,
    √(I_tot / I_motor) (I_tot: hub and beam about the spindle): a natural upper end of the
    ratios a designer would choose.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.

    Returns
    -------
    float
        The ratio (dimensionless).
    """
    i_tot = pzt_model(params, 1, include_motor_inertia=False).J[0, 0]
    return float(np.sqrt(i_tot / other_value(params, "motor_inertia")))


def rotor_spring_frequency_hz(params: Testbed, *, compliance_rad_per_nm: float,
                              gear_ratio: float = 1.0) -> float:
    """The rotor-against-hub mode of the compliant drive, rigid hub and beam:
    √(k (1/(N² I_motor) + 1/I_tot)) / 2π, k = 1/compliance. About 480 Hz for a direct drive
    with the paper's 0.14 mrad/(N m); a gear ratio brings it down among the beam modes.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    compliance_rad_per_nm : float, keyword-only
        The drive-train compliance [rad/(N m)], > 0.
    gear_ratio : float, keyword-only
        N, ≥ 1.

    Returns
    -------
    float
        The frequency [Hz].

    Raises
    ------
    ValueError
        For a compliance that is not positive or a ratio below 1.
    """
    c = compliance_rad_per_nm
    if not np.isfinite(c) or c <= 0:
        raise ValueError(f"compliance_rad_per_nm = {c!r} rad/(N m): must be positive")
    if not np.isfinite(gear_ratio) or gear_ratio < 1:
        raise ValueError(f"gear_ratio = {gear_ratio!r}: must be ≥ 1")
    i_tot = pzt_model(params, 1, include_motor_inertia=False).J[0, 0]
    i_rotor = gear_ratio**2 * other_value(params, "motor_inertia")
    return float(np.sqrt((1.0 / c) * (1.0 / i_rotor + 1.0 / i_tot)) / (2 * np.pi))


def gear_ratio_scan(params: Testbed, n: int) -> np.ndarray:
    """Gear ratios to scan where a verdict depends on an unknown ratio: ``n`` ratios spaced
    geometrically from 1 (direct drive) to :func:`inertia_matched_gear_ratio` (rounded to 3
    significant figures).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    n : int
        Number of ratios, ≥ 2.

    Returns
    -------
    numpy.ndarray, shape (n,)
        The ratios, ascending from 1.

    Raises
    ------
    ValueError
        If ``n`` is not a whole number ≥ 2.
    """
    check_count("n", n, minimum=2, unit="gear ratios")
    top = inertia_matched_gear_ratio(params)
    return np.array([float(f"{v:.3g}") for v in np.geomspace(1.0, top, int(n))])


def slew_completed_fraction(result: TimeResponse, *, tail_s: float = 1.0) -> float:
    """The fraction of the reference slew the end tip has completed: the mean end-tip angle
    over the last ``tail_s`` seconds over the reference (1 = at the set point).

    Parameters
    ----------
    result : beamlab.responses.TimeResponse
        A slew of :func:`simulate` (signal ``tip_angle_rad``, info ``reference_rad``).
    tail_s : float, keyword-only
        The averaging window at the end [s].

    Returns
    -------
    float
        The fraction (dimensionless).
    """
    tail = result.t_s >= result.t_s[-1] - tail_s
    return float(np.mean(result.tip_angle_rad[tail]) / result.reference_rad)


@dataclass(frozen=True, eq=False)
class DriveTrainMatrices:
    """M ÿ + C ẏ + (K0 + k Ks) y = B u of the simulation (:func:`linear_matrices`).

    ``M``, ``Cd``, ``K0`` (the beam's stiffness without the drive-train spring), ``Ks`` (the
    spring's pattern, times ``k`` [N m/rad]), ``c`` (contact damping while engaged, backlash
    only) [N m s], ``B`` (columns: motor torque, hub torque, PZT volts…, spring offset),
    ``hub`` (index of the hub angle in y), ``n_modes``, ``rotor_inertia`` (referred to the
    spindle, N² I_motor) [kg m²]."""

    M: np.ndarray
    Cd: np.ndarray
    K0: np.ndarray        # beam stiffness without the drive-train spring
    Ks: np.ndarray        # the spring's stiffness pattern (times k)
    k: float
    c: float              # contact damping while engaged (backlash only) [N m s]
    B: np.ndarray         # columns: motor torque, hub torque, PZTs..., spring offset
    hub: int              # index of the hub angle in y
    n_modes: int
    rotor_inertia: float  # referred to the spindle (N² I_motor) [kg m²]


def linear_matrices(params: Testbed, options: DriveTrainOptions) -> DriveTrainMatrices:
    """M ÿ + C ẏ + (K0 + k Ks) y = B u of the simulation (engaged drive train).

    y = [θ_h, q] (rigid) or [θ_m, θ_h, q] (two inertias; θ_m the rotor angle referred to the
    spindle, θ_motor / N); u = [motor torque, hub torque, PZT volts…, spring offset k·s·b/2].
    The motor-torque column carries the gear ratio N; the rotor inertia is N² I_motor.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    options : DriveTrainOptions
        The case (modes, gear ratio, backlash, compliance, PZT sites).

    Returns
    -------
    DriveTrainMatrices
    """
    two = options.two_inertia
    model = pzt_model(params, options.n_modes, include_motor_inertia=False,
                      pzt_positions_m=options.pzt_positions_m)
    n = options.n_modes
    N = float(options.gear_ratio)
    J, C, K, F = (np.array(a) for a in (model.J, model.C, model.K, model.F))
    n_pzt = len(model.pzt_ends)
    i_motor = N**2 * other_value(params, "motor_inertia")
    if options.motor_locked:
        i_motor = 1e9 * J[0, 0]
    if not two:
        nz = n + 1
        J[0, 0] += i_motor
        C[0, 0] += N**2 * options.rotor_damping_nm_s
        M, Cd, K0, Ks = J, C, K, np.zeros_like(K)
        B = np.zeros((nz, 3 + n_pzt))
        B[0, 0] = N                                   # motor torque, geared, on the hub
        B[0, 1] = 1.0                                 # friction on the hub
        B[1:, 2:2 + n_pzt] = F[1:, 1:1 + n_pzt]
        return DriveTrainMatrices(M, Cd, K0, Ks, 0.0, 0.0, B, 0, n, i_motor)
    nz = n + 2
    M = np.zeros((nz, nz))
    M[0, 0] = i_motor
    M[1:, 1:] = J
    Cd = np.zeros((nz, nz))
    Cd[1:, 1:] = C                                    # viscous friction on the hub
    Cd[0, 0] = N**2 * options.rotor_damping_nm_s      # on the rotor (0 by default)
    K0 = np.zeros((nz, nz))
    K0[1:, 1:] = K
    Ks = np.zeros((nz, nz))
    Ks[:2, :2] = [[1.0, -1.0], [-1.0, 1.0]]
    k = (1.0 / options.compliance_rad_per_nm if options.compliance_rad_per_nm > 0
         else other_value(params, "backlash_contact_stiffness"))
    c = 0.0
    if options.backlash_rad > 0:
        c = 2 * other_value(params, "backlash_contact_damping_ratio") * np.sqrt(k * i_motor)
    B = np.zeros((nz, 4 + n_pzt))
    B[0, 0] = N                                       # motor torque on the rotor (geared)
    B[1, 1] = 1.0                                     # friction on the hub
    B[2:, 2:2 + n_pzt] = F[1:, 1:1 + n_pzt]
    B[0, -1], B[1, -1] = 1.0, -1.0                    # + s k b/2 on the rotor, − on the hub
    return DriveTrainMatrices(M, Cd, K0, Ks, k, c, B, 1, n, i_motor)


def contact_substep_s(params: Testbed, options: DriveTrainOptions) -> float:
    """The sub-step [s] that resolves a backlash contact: the contact period
    2π/ω_c, ω_c = √(k (1/I_rotor + 1/I_hub)), over :data:`SUBSTEPS_PER_CONTACT_PERIOD`, and
    at most ``options.dt_s`` (for the default contact about 13 µs).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    options : DriveTrainOptions
        The case.

    Returns
    -------
    float
        The sub-step [s].
    """
    lin = linear_matrices(params, options)
    if lin.k == 0.0:
        return options.dt_s
    w = math.sqrt(lin.k * (1.0 / lin.rotor_inertia + 1.0 / lin.M[1, 1]))
    return min(options.dt_s, 2 * math.pi / w / SUBSTEPS_PER_CONTACT_PERIOD)


def _discrete(lin: DriveTrainMatrices, engaged: bool, dt: float):
    nz = lin.M.shape[0]
    Kt = lin.K0 + (lin.k * lin.Ks if engaged else 0.0)
    Ct = lin.Cd + (lin.c * lin.Ks if engaged else 0.0)
    Minv = np.linalg.inv(lin.M)
    A = np.block([[np.zeros((nz, nz)), np.eye(nz)], [-Minv @ Kt, -Minv @ Ct]])
    B = np.vstack([np.zeros_like(lin.B), Minv @ lin.B])
    return zoh(A, B, dt)


def first_frequency_hz(params: Testbed, options: DriveTrainOptions) -> float:
    """Lowest non-zero undamped frequency of the engaged linear model of :func:`simulate`
    (no friction, no controller): the prediction the simulation is tested against.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    options : DriveTrainOptions
        The case.

    Returns
    -------
    float
        The frequency [Hz].
    """
    lin = linear_matrices(params, options)
    Kt = lin.K0 + lin.k * lin.Ks
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(lin.M, Kt)).real)
    w2 = w2[w2 > 1e-6 * max(w2.max(), 1.0)]
    return float(np.sqrt(w2[0]) / (2 * np.pi))


def energy(params: Testbed, response: TimeResponse) -> np.ndarray:
    """Kinetic + strain + drive-train spring energy of a slew at every sample.

    Parameters
    ----------
    params : Testbed
        The parameter set the slew was simulated with.
    response : beamlab.responses.TimeResponse
        From :func:`simulate` (its ``states`` and ``info["options"]``).

    Returns
    -------
    numpy.ndarray
        The energy [J] at each of ``response.t_s``.
    """
    o = response.info["options"]
    lin = linear_matrices(params, o)
    nz = lin.M.shape[0]
    x = response.states
    y, v = x[:, :nz], x[:, nz:]
    e = 0.5 * np.einsum("ti,ij,tj->t", v, lin.M, v)
    e += 0.5 * np.einsum("ti,ij,tj->t", y, lin.K0, y)
    if o.two_inertia:
        e += 0.5 * lin.k * deadzone(y[:, 0] - y[:, 1], o.backlash_rad) ** 2
    return e


@lru_cache(maxsize=64)
def simulate(params: Testbed, options: DriveTrainOptions) -> TimeResponse:
    """Simulate a slew (or a test manoeuvre) with the drive-train non-linearities of
    ``options`` (drive-train paper, sec. "Experimental results", Figs 11–18).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    options : DriveTrainOptions
        The case, the controllers and the step.

    Returns
    -------
    beamlab.responses.TimeResponse
        Sampled every ``options.dt_s``. Signals: ``hub_rad`` and ``motor_rad`` (the rotor,
        referred to the spindle), ``tip_angle_rad`` θ_h + w(l)/(R+l), ``tip_m`` w(l),
        ``strain1`` at the first gauge (Table 2), ``motor_v`` and, with PZT sites, ``pzt_v``
        (shape (n_pairs, n)) [V]; ``states`` the full state (y then ẏ, for :func:`energy`);
        ``info``: ``options``, ``contact_times_s`` (the located times at which a backlash
        contact closed or opened, module docstring) and ``reference_rad``.

    Notes
    -----
    Deterministic and fixed-step; about 0.1–0.3 s for 20 s. Cached: the arguments are frozen
    dataclasses.
    """
    o = options
    lin = linear_matrices(params, o)
    two = o.two_inertia
    nz = lin.M.shape[0]
    ns = 2 * nz
    hub, hv = lin.hub, lin.hub + nz
    sens = 0 if o.sensor == "motor" else hub
    q0 = nz - o.n_modes                                # index of q1 in y
    b_half = 0.5 * o.backlash_rad
    located = two and b_half > 0.0
    h_fine = contact_substep_s(params, o) if located else o.dt_s
    n_fine = max(1, int(math.ceil(o.dt_s / h_fine - 1e-9)))
    h_fine = o.dt_s / n_fine
    mats = {}

    def matrices(engaged: bool, h: float, keep: bool = True):
        key = (engaged, h)
        if key in mats:
            return mats[key]
        m = _discrete(lin, engaged, h)
        if keep:
            mats[key] = m
        return m

    friction = o.stiction or o.added_friction_nm > 0.0
    if o.stiction:
        base_s = (o.static_friction_nm if o.static_friction_nm is not None
                  else other_value(params, "static_friction"))
        base_d = (o.dynamic_friction_nm if o.dynamic_friction_nm is not None
                  else other_value(params, "dynamic_friction"))
    else:
        base_s = base_d = 0.0
    mu_s = base_s + o.added_friction_nm if friction else 0.0
    mu_d = base_d + o.added_friction_nm if friction else 0.0
    gain = params.amp_motor_gain_nm_per_v
    v_max = other_value(params, "command_voltage_max")
    kp, kd = (float(g) for g in o.pd_gains)                  # V/rad, V s/rad
    ref = float(o.slew_rad)
    n_pzt = lin.B.shape[1] - (4 if two else 3)
    if o.use_pzt and o.open_loop_torque_nm is None:
        Kfull = np.array(o.pzt_gain, dtype=float)           # PZT rows over the design state
        nd = Kfull.shape[1] // 2 - 1
        Kq = np.zeros((Kfull.shape[0], ns))          # PZT gains on the modal states only
        Kq[:, q0:q0 + nd] = Kfull[:, 1:1 + nd]
        Kq[:, nz + q0:nz + q0 + nd] = Kfull[:, nd + 2:nd + 2 + nd]
        vp_max = o.pzt_v_max
    else:
        Kq = None
    n_steps = int(round(o.duration_s / o.dt_s)) + 1
    x = np.zeros(ns)
    x[q0] = o.initial_tip_m
    if two:
        x[nz] = o.initial_rotor_rate_rad_s
    X = np.empty((n_steps, ns))
    motor_v = np.zeros(n_steps)
    pzt_v = np.zeros((n_steps, n_pzt))
    u = np.zeros(lin.B.shape[1])
    band = o.stick_band_rad_s
    events: list[float] = []

    def side_of(state) -> int:
        """+1 / −1: the rotor presses the hub's flank; 0: inside the gap (never without it)."""
        d = state[0] - state[1]
        if d > b_half:
            return 1
        if d < -b_half:
            return -1
        return 0

    def step(state, uu, phi, gam, side):
        if two:
            uu[-1] = side * lin.k * b_half
        free = phi @ state + gam @ uu
        if mu_s > 0.0 or mu_d > 0.0:
            gf = gam[:, 1]
            g = gf[hv]
            w_free = free[hv]
            if abs(state[hv]) <= band:
                need = -w_free / g
                tau = need if abs(need) <= mu_s else -mu_d * np.sign(w_free)
            else:
                tau = -mu_d * np.sign(state[hv])
                if (w_free + g * tau) * state[hv] < 0.0:    # would reverse: stop instead
                    tau = -w_free / g
            free = free + gf * tau
        return free

    def engaged(side: int) -> bool:
        return side != 0 or b_half == 0.0

    def hermite_leaves(a, b, h: float, side: int) -> bool:
        """Whether the cubic through the twist and its rate at both ends leaves ``side``."""
        d0, d1 = a[0] - a[1], b[0] - b[1]
        v0, v1 = (a[nz] - a[nz + 1]) * h, (b[nz] - b[nz + 1]) * h
        for s in _HERMITE_S:
            s2, s3 = s * s, s * s * s
            d = ((2 * s3 - 3 * s2 + 1) * d0 + (s3 - 2 * s2 + s) * v0
                 + (3 * s2 - 2 * s3) * d1 + (s3 - s2) * v1)
            if (1 if d > b_half else (-1 if d < -b_half else 0)) != side:
                return True
        return False

    def fine_substep(state, t_start: float):
        """Advance one sub-step, locating every contact change in it by bisection."""
        remaining, t_at = h_fine, t_start
        for _ in range(_MAX_EVENTS_PER_SUBSTEP):
            side = side_of(state)
            phi, gam = matrices(engaged(side), remaining, keep=remaining == h_fine)
            new = step(state, u, phi, gam, side)
            if side_of(new) == side:
                return new
            lo, hi = 0.0, remaining
            while hi - lo > EVENT_TOLERANCE_S:
                mid = 0.5 * (lo + hi)
                if side_of(step(state, u, *matrices(engaged(side), mid, keep=False),
                                side)) == side:
                    lo = mid
                else:
                    hi = mid
            state = step(state, u, *matrices(engaged(side), hi, keep=False), side)
            t_at += hi
            remaining -= hi
            events.append(t_at)
            if remaining <= 0.0:
                return state
        side = side_of(state)                  # chattering: finish the sub-step as it is
        return step(state, u, *matrices(engaged(side), remaining, keep=False), side)

    fine_left = 0
    for k in range(n_steps):
        X[k] = x
        if o.open_loop_torque_nm is not None:
            u[0] = o.open_loop_torque_nm
            vm = o.open_loop_torque_nm / gain
        else:
            vm = kp * (ref - x[sens]) - kd * x[sens + nz]
            vm = min(max(vm, -v_max), v_max)
            u[0] = gain * vm
            if Kq is not None:
                vp = np.minimum(np.maximum(-(Kq @ x), -vp_max), vp_max)
                u[2:2 + n_pzt] = vp
                pzt_v[k] = vp
        motor_v[k] = vm
        if k == n_steps - 1:
            break
        side = side_of(x) if two else 1
        phi, gam = matrices(engaged(side), o.dt_s)
        new = step(x, u, phi, gam, side)
        if not located:
            x = new
            continue
        if (fine_left == 0 and side_of(new) == side
                and not hermite_leaves(x, new, o.dt_s, side)):
            x = new
            continue
        n_before = len(events)
        t0 = k * o.dt_s
        for j in range(n_fine):
            x = fine_substep(x, t0 + j * h_fine)
        fine_left = _FINE_WINDOW_STEPS if len(events) > n_before else fine_left - 1
        fine_left = max(fine_left, 0)
    nmod = o.n_modes
    q = X[:, q0:q0 + nmod]
    model = pzt_model(params, nmod, include_motor_inertia=not two)
    tip = q.sum(axis=1)
    times = np.array(events)
    times.setflags(write=False)
    signals = {"hub_rad": X[:, hub], "motor_rad": X[:, 0],
               "tip_angle_rad": X[:, hub] + tip / model.tip_arm_m, "tip_m": tip,
               "strain1": q @ model.strain_rows[0], "motor_v": motor_v}
    if n_pzt:
        signals["pzt_v"] = pzt_v.T
    return TimeResponse(np.arange(n_steps) * o.dt_s, signals, states=X,
                        info={"options": o, "contact_times_s": times, "reference_rad": ref})


def residual_strain_rms(result: TimeResponse) -> float:
    """The residual vibration of a slew: rms strain at gauge x_1 over its second half.

    Parameters
    ----------
    result : beamlab.responses.TimeResponse
        A slew of :func:`simulate` (signal ``strain1``).

    Returns
    -------
    float
        The rms strain (dimensionless).
    """
    tail = result.t_s >= result.t_s[-1] / 2
    return float(np.sqrt(np.mean(result.strain1[tail] ** 2)))
