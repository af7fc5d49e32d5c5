r"""The fibre-optic report's testbed: a modal-domain sensor on a steel beam slewed by a DC motor
(seed ``001_be06fe2759450d1f.txt``, "the fibre report", secs 2–4).

Three parts, each citing the report's equations:

* **The modal-domain (MD) sensor** (sec. 2, eqs 5–12). Two optical modes interfere; the peak
  of one far-field lobe has the intensity :math:`I = (I_p/2)[1 + \cos\Gamma]` (eq. 6) with the
  phase :math:`\Gamma = \Gamma_0 + \alpha\int_0^{z_0}\varepsilon\,dz` (eq. 11). Prestrained
  to the quadrature point :math:`\Gamma_0 = 270°` and with the DC removed, the output is
  :math:`I_f = (I_p/2)\sin(\alpha\int\varepsilon\,dz) \approx K\int\varepsilon\,dz`
  (eq. 12): linear for small strain, a sine for large. :func:`intensity`,
  :func:`fibre_output`, :func:`linear_range`.
* **The beam + motor model** (sec. 3, eqs 13–47): clamped-free mode shapes
  :math:`\psi_n` (eqs 23–25; :func:`clamped_modes`) in the constrained-mode expansion of
  eq. 35, the DC motor with back-EMF substituted (eqs 36–38), the fibre row
  :math:`C_1^n = K_o\psi_n'(l)` (eqs 39–42) and the state-space form (eqs 43–47),
  :func:`fibre_plant`. Position and velocity loops on the pot and tach (sec. 4.1):
  :func:`pd_loop`.
* **Slews with the actuator's and the sensor's nonlinearities** (secs 3.5, 4.2; Figs 11–16):
  :func:`simulate_slews`, batched over slew sizes and deadbands, exact zero-order hold
  (:func:`beamlab.linsys.zoh`), returning a :class:`beamlab.responses.TimeResponse`.

Numbers the report does not print and this module therefore does not claim: the sensor's
:math:`\alpha`, :math:`K_o` and :math:`I_p`, the viscous friction :math:`D_v` (0 by default),
the amplifier's saturation level (off by default) and the sample rate. This module takes every
choice as an argument — the gains, the compensator, the fringe elongation, the number of
modes, the slews; the report's (and the workbook's) are in :mod:`beamlab.fibre_report`.

Units: SI. The fibre signal of the *linear* model is measured by the tip slope relative to the
hub, :math:`\int_0^l y''\,dz = y'(l)` [rad] (eq. 39 with :math:`K_o = 1`): a scale, since
:math:`K_o` is not printed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import control as ct
import numpy as np

from .beam import modes as _beam_modes
from .params import Testbed, check_count, check_value
from .linsys import zoh
from .responses import TimeResponse

__all__ = ["QUADRATURE_PHASE_RAD", "intensity", "fibre_output", "linear_range",
           "ClampedModes", "clamped_modes", "sensor_row", "MotorConstants", "motor_constants",
           "fibre_plant", "pd_loop", "deadband", "saturate", "simulate_slews"]

#: Γ_0 = 270° (eq. 12): the quadrature point, where the intensity is steepest in Γ.
QUADRATURE_PHASE_RAD = 3 * math.pi / 2


# --- the MD sensor (sec. 2) -------------------------------------------------------------------

def intensity(gamma_rad, *, peak_intensity: float = 1.0) -> np.ndarray:
    """I = (I_p/2)[1 + cos Γ] at the peak of one lobe (eq. 6 of the fibre report).

    Eq. 5 at r = r_0, φ = 0 with the LP01 mode carrying twice the LP11 mode's power (the
    report's assumption before eq. 6). Bounded by 0 ≤ I ≤ I_p, periodic in Γ with period 2π.

    Parameters
    ----------
    gamma_rad : float or array_like
        The optical phase Γ [rad].
    peak_intensity : float, keyword-only
        I_p (not printed; 1 by default, so the result is I/I_p).

    Returns
    -------
    numpy.ndarray
        I, in the unit of ``peak_intensity``.
    """
    check_value("peak_intensity", peak_intensity, "positive", "(intensity units)")
    return 0.5 * peak_intensity * (1.0 + np.cos(np.asarray(gamma_rad, dtype=float)))


def fibre_output(delta_gamma_rad, *, peak_intensity: float = 1.0,
                 operating_phase_rad: float = QUADRATURE_PHASE_RAD) -> np.ndarray:
    r"""I_f = I − I_p/2 = (I_p/2) cos(Γ_0 + ΔΓ): the detected signal with the DC removed.

    At the quadrature point Γ_0 = 270° this is (I_p/2) sin ΔΓ, eq. 12 of the fibre report, with
    ΔΓ = α∫ε dz (eq. 10). Bounded by ±I_p/2 and periodic in ΔΓ (period 2π): a large strain
    folds back ("the fiber signal oscillates", sec. 4.2, Fig. 13). Any other Γ_0 gives a
    smaller slope dI_f/dΔΓ = −(I_p/2) sin Γ_0 at ΔΓ = 0 (zero at Γ_0 = 0° or 180°).

    Parameters
    ----------
    delta_gamma_rad : float or array_like
        The strain-induced phase ΔΓ = α∫ε dz [rad].
    peak_intensity : float, keyword-only
        I_p (1 by default: the result is I_f/I_p).
    operating_phase_rad : float, keyword-only
        Γ_0 [rad]; the quadrature point :data:`QUADRATURE_PHASE_RAD` by default.

    Returns
    -------
    numpy.ndarray
        I_f, in the unit of ``peak_intensity``.
    """
    check_value("peak_intensity", peak_intensity, "positive", "(intensity units)")
    check_value("operating_phase_rad", operating_phase_rad, "real", "rad")
    return 0.5 * peak_intensity * np.cos(operating_phase_rad
                                         + np.asarray(delta_gamma_rad, dtype=float))


def linear_range(relative_error: float) -> float:
    r"""The largest |ΔΓ| [rad] for which eq. 12's linear approximation errs by at most
    ``relative_error``: the root of :math:`1 - \sin x / x = e` on (0, π).

    Examples: 5 % → 0.5519 rad (31.6°), 1 % → 0.2453 rad, 10 % → 0.7867 rad. Multiply by
    1/α for the elongation ∫ε dz (eq. 10).

    Parameters
    ----------
    relative_error : float
        The error e allowed, in (0, 1) (the workbook's: 5 %,
        :data:`beamlab.fibre_report.LINEAR_RANGE_ERROR`).

    Returns
    -------
    float
        The half-width of the linear range [rad].

    Raises
    ------
    ValueError
        If ``relative_error`` is not in (0, 1).
    """
    e = check_value("relative_error", relative_error, "positive", "1")
    if not e < 1:
        raise ValueError(f"relative_error = {relative_error!r}: must lie in (0, 1)")
    from scipy.optimize import brentq
    return float(brentq(lambda x: 1.0 - np.sinc(x / np.pi) - e, 1e-9, math.pi, xtol=1e-15))


# --- clamped-free modes (eqs 17–25) -----------------------------------------------------------

@dataclass(frozen=True, eq=False)
class ClampedModes:
    r"""Clamped-free shapes ψ_n of eq. 23 with C_n = 1 (so ∫_0^l ψ_n² dz = l, eq. 29).

    ``wavenumber[n-1]`` is κ_n of eq. 25 divided by l [rad/m] (κ_n l = 1.8751, 4.6941, …),
    ``omega_rad_s`` the clamped-free frequencies κ_n²√(EI/ρ) (eq. 48 read with ρ per length),
    ``coupling`` the M_rθ^n = ρ∫ z ψ_n dz of eq. 30 [kg], ``tip_slope`` ψ_n'(l) [1/m] (eq. 42),
    ``tip`` ψ_n(l) [1] (= 2(−1)^{n+1}). Sign: ψ_n''(0) = 2κ_n² > 0, as eq. 23 with C_n = 1.
    """

    params: Testbed
    n: int
    wavenumber: np.ndarray
    omega_rad_s: np.ndarray
    coupling: np.ndarray
    tip_slope: np.ndarray
    tip: np.ndarray
    _modes: object
    _sign: np.ndarray

    def shape(self, z, *, derivative: int = 0) -> np.ndarray:
        """ψ_n^{(m)}(z) for n = 1…N (eq. 23).

        Parameters
        ----------
        z : array_like
            Positions along the beam [m].
        derivative : int
            The order m of the derivative in z (0: the shape itself).

        Returns
        -------
        numpy.ndarray
            Shape (N, len(z)), in 1/m^m.
        """
        raw = self._modes.shape(z, derivative=derivative)[1:]
        return raw * (self._sign * math.sqrt(self.params.length))[:, None]


def _clamped(params: Testbed) -> Testbed:
    # A hub 1e12 times the beam's inertia: eq. 3.7 of beam.py becomes 1 + cos kl cosh kl = 0
    # (eq. 25 here) to machine precision, and beam.py's shapes stay accurate for any mode.
    return params.replace(hub_inertia=1e12 * params.beam_inertia)


@lru_cache(maxsize=32)
def clamped_modes(params: Testbed, n: int) -> ClampedModes:
    """The first ``n`` clamped-free modes of the beam (eqs 17–25, 29–32 of the fibre report).

    Built on :func:`beamlab.modes` with a clamping hub (its numerically stable shapes), scaled
    to C_n = 1 of eq. 23. M_rθ^n (eq. 30) by Gauss–Legendre quadrature.

    Parameters
    ----------
    params : Testbed
        The beam (``beamlab.testbed("vt_fiber1989")``).
    n : int
        How many modes.

    Returns
    -------
    ClampedModes
    """
    check_count("n", n, minimum=1, unit="modes")
    m = _beam_modes(_clamped(params), int(n))
    L = params.length
    sign = np.sign(m.shape([0.0], derivative=2)[1:, 0])
    nodes, weights = np.polynomial.legendre.leggauss(int(2 * m.kl[-1]) + 64)
    z = 0.5 * L * (nodes + 1.0)
    psi = m.shape(z)[1:] * (sign * math.sqrt(L))[:, None]
    coupling = params.mass_per_length * (psi * z) @ (0.5 * L * weights)
    tip_slope = m.shape([L], derivative=1)[1:, 0] * sign * math.sqrt(L)
    tip = m.shape([L], derivative=0)[1:, 0] * sign * math.sqrt(L)
    k = m.wavenumber[1:]
    omega = k**2 * math.sqrt(params.flexural_rigidity / params.mass_per_length)
    arrays = [np.array(a) for a in (k, omega, coupling, tip_slope, tip)]
    for a in arrays:
        a.setflags(write=False)
    return ClampedModes(params, int(n), *arrays, _modes=m, _sign=sign)


def sensor_row(cm: ClampedModes, *, fibre_gain: float = 1.0) -> np.ndarray:
    r"""C_1 = [0, C_1^1, …, C_1^N] with C_1^n = K_o ψ_n'(l) (eqs 39–42 of the fibre report).

    Eq. 39: I_f = K_o∫_0^l ∂²y/∂z² dz = K_o[y'(l) − y'(0)] and y'(0) = 0 (clamped, eq. 15), so
    only the tip slope of each shape enters. The rigid angle θ has no strain (first entry 0).

    Parameters
    ----------
    cm : ClampedModes
        The modes.
    fibre_gain : float, keyword-only
        K_o (not printed; 1 by default).

    Returns
    -------
    numpy.ndarray
        The row, on the coordinates [θ, r_1, …, r_N].
    """
    check_value("fibre_gain", fibre_gain, "real", "(signal)/rad")
    return np.concatenate([[0.0], fibre_gain * np.asarray(cm.tip_slope)])


# --- the DC motor (eqs 36, 49; Table 2) -------------------------------------------------------

@dataclass(frozen=True)
class MotorConstants:
    """Table 2 of the fibre report (SI): R_a [Ω], K_b [V s/rad], K_t [N m/A], J_m [kg m²]."""

    resistance_ohm: float
    back_emf_v_s: float
    torque_constant_nm_a: float
    rotor_inertia: float

    @property
    def torque_per_volt(self) -> float:
        """K_t/R_a [N m/V] (eq. 36)."""
        return self.torque_constant_nm_a / self.resistance_ohm

    @property
    def back_emf_damping(self) -> float:
        """K_t K_b / R_a [N m s] (eq. 36): the damping the back-EMF adds (with D_v = 0)."""
        return self.torque_constant_nm_a * self.back_emf_v_s / self.resistance_ohm


def motor_constants(params: Testbed) -> MotorConstants:
    """Table 2's constants from ``params.other``.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("vt_fiber1989")``.

    Returns
    -------
    MotorConstants

    Raises
    ------
    ValueError
        If the testbed lacks one of them.
    """
    keys = ("armature_resistance", "back_emf_constant", "torque_constant", "rotor_inertia")
    missing = [k for k in keys if k not in params.other]
    if missing:
        raise ValueError(f"testbed {params.name!r} has no {', '.join(missing)} in [other]: "
                         "use beamlab.testbed('vt_fiber1989')")
    return MotorConstants(*(float(params.other[k].value) for k in keys))


def _state_names(n: int) -> list[str]:
    return (["theta"] + [f"r{i}" for i in range(1, n + 1)] + ["theta_dot"]
            + [f"r{i}_dot" for i in range(1, n + 1)])


def fibre_plant(params: Testbed, n_modes: int, *, viscous_friction_nms: float = 0.0,
                fibre_gain: float = 1.0, back_emf: bool = True) -> ct.StateSpace:
    r"""The beam + motor + fibre model of eqs 35–47 of the fibre report, armature voltage in.

    :math:`M\ddot q + D\dot q + Kq = Qe_a` (eq. 38) with :math:`q = [\theta, r_1, …, r_N]`,
    :math:`M = [[M_{\theta\theta}, M_{r\theta}^T], [M_{r\theta}, \rho l I]]` (eqs 29, 30, 37),
    :math:`M_{\theta\theta} = J_b + J_h + J_m` (Table 1's 0.0706 plus Table 2's J_m),
    :math:`K = \mathrm{diag}(0, EI\,l\,\kappa_n^4)` (eq. 31),
    :math:`D_{\theta\theta} = D_v + K_iK_b/R_a` (eq. 37) and :math:`Q = [K_i/R_a, 0, …]`.
    State :math:`x = [\theta, r, \dot\theta, \dot r]` (eq. 43), A and B of eqs 45–46.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("vt_fiber1989")``.
    n_modes : int
        Clamped-free modes N (the report designs on 3 and checks on 6).
    viscous_friction_nms : float
        D_v of eq. 36 [N m s]; not printed, 0 by default.
    fibre_gain : float
        K_o of eq. 39; not printed, 1: the fibre output is then y'(l) [rad].
    back_emf : bool
        False drops K_iK_b/R_a (to see what the back-EMF does).

    Returns
    -------
    control.StateSpace
        Input ``e_a`` [V]; outputs ``pot`` θ [rad], ``tach`` θ̇ [rad/s] (eq. 47's first two
        rows), ``fibre`` (eq. 40), ``tip`` lθ + y(l) [m] and ``tip_slope`` y'(l) [rad].
    """
    check_value("viscous_friction_nms", viscous_friction_nms, "nonnegative", "N m s")
    cm = clamped_modes(params, n_modes)
    mc = motor_constants(params)
    n = cm.n
    rho, L = params.mass_per_length, params.length
    beam_hub = (float(params.other["beam_plus_hub_inertia"].value)
                if "beam_plus_hub_inertia" in params.other else params.total_inertia)
    M = np.zeros((n + 1, n + 1))
    M[0, 0] = beam_hub + mc.rotor_inertia
    M[0, 1:] = M[1:, 0] = cm.coupling
    M[1:, 1:] = rho * L * np.eye(n)
    K = np.zeros_like(M)
    K[1:, 1:] = np.diag(params.flexural_rigidity * L * cm.wavenumber**4)
    D = np.zeros_like(M)
    D[0, 0] = viscous_friction_nms + (mc.back_emf_damping if back_emf else 0.0)
    Q = np.zeros((n + 1, 1))
    Q[0, 0] = mc.torque_per_volt
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros_like(M), np.eye(n + 1)], [-Minv @ K, -Minv @ D]])
    B = np.vstack([np.zeros((n + 1, 1)), Minv @ Q])
    C = np.zeros((5, 2 * (n + 1)))
    C[0, 0] = 1.0                                    # pot
    C[1, n + 1] = 1.0                                # tach
    C[2, :n + 1] = sensor_row(cm, fibre_gain=fibre_gain)   # fibre, eqs 40-42
    C[3, 0], C[3, 1:n + 1] = L, cm.tip               # tip displacement
    C[4, 1:n + 1] = cm.tip_slope                     # y'(l)
    return ct.ss(A, B, C, np.zeros((5, 1)), states=_state_names(n), inputs=["e_a"],
                 outputs=["pot", "tach", "fibre", "tip", "tip_slope"],
                 name=f"{params.name}_plant_{n}")


def pd_loop(sys: ct.StateSpace, *, kp_v_rad: float, kv_v_s_rad: float) -> ct.StateSpace:
    r"""The position and velocity loops closed (sec. 4.1, the "uncompensated system").

    :math:`e_a = k_p(\theta_{ref} - \theta) - k_v\dot\theta + v`; inputs ``theta_ref`` [rad]
    and ``v`` [V] (where the vibration compensator adds its voltage), the plant's outputs.

    Parameters
    ----------
    sys : control.StateSpace
        The plant of :func:`fibre_plant` (outputs ``pot`` and ``tach`` among them).
    kp_v_rad : float, keyword-only
        k_p [V/rad].
    kv_v_s_rad : float, keyword-only
        k_v [V s/rad].

    Returns
    -------
    control.StateSpace
        Inputs ``theta_ref``, ``v``; the plant's outputs and states.
    """
    kp = check_value("kp_v_rad", kp_v_rad, "real", "V/rad")
    kv = check_value("kv_v_s_rad", kv_v_s_rad, "real", "V s/rad")
    names = list(sys.output_labels)
    C = np.asarray(sys.C)
    Kx = kp * C[names.index("pot")] + kv * C[names.index("tach")]
    A = np.asarray(sys.A) - np.asarray(sys.B) @ Kx[None, :]
    B = np.hstack([kp * np.asarray(sys.B), np.asarray(sys.B)])
    return ct.ss(A, B, C, np.zeros((C.shape[0], 2)), states=list(sys.state_labels),
                 inputs=["theta_ref", "v"], outputs=names, name=f"{sys.name}_pd")


# --- the nonlinear slews (sec. 4.2) -----------------------------------------------------------

def _dead_zone(e: np.ndarray, width_v) -> np.ndarray:
    # 0 for |e| <= width, e - width sign(e) beyond; width may be one per batch element
    return np.sign(e) * np.maximum(np.abs(e) - width_v, 0.0)


def deadband(voltage_v, *, width_v: float) -> np.ndarray:
    """The motor's deadband (sec. 3.5: 2.0 V, "no significant motion … below this level"):
    0 for |e| ≤ width, e − width·sign(e) beyond (a continuous dead zone).

    Parameters
    ----------
    voltage_v : float or array_like
        The command e [V].
    width_v : float, keyword-only
        The deadband's half-width [V].

    Returns
    -------
    numpy.ndarray
        The voltage reaching the motor [V].
    """
    check_value("width_v", width_v, "nonnegative", "V")
    return _dead_zone(np.asarray(voltage_v, dtype=float), width_v)


def saturate(voltage_v, *, limit_v: float | None) -> np.ndarray:
    """The amplifier's abrupt cutoff (sec. 3.5) at ±``limit_v``.

    Parameters
    ----------
    voltage_v : float or array_like
        The command [V].
    limit_v : float or None, keyword-only
        The limit [V]; None for no saturation (its level is not printed, Fig. 7 only).

    Returns
    -------
    numpy.ndarray
        The clipped command [V].
    """
    e = np.asarray(voltage_v, dtype=float)
    if limit_v is None:
        return e
    check_value("limit_v", limit_v, "positive", "V")
    return np.clip(e, -limit_v, limit_v)


def simulate_slews(params: Testbed, slew_rad, *, kp_v_rad: float, kv_v_s_rad: float,
                   loop_gain: float, compensator: ct.TransferFunction,
                   fringe_elongation_m: float, n_modes: int, duration_s: float, dt_s: float,
                   closed=True, deadband_v=0.0, saturation_v=None, sine_sensor: bool = True,
                   record_every: int = 1) -> TimeResponse:
    r"""Step slews of the hub, open and closed loop, with the sensor's sine and the deadband
    (sec. 4.2 and Figs 11–16 of the fibre report), many at once.

    The loop: :math:`e = k_p(\theta_{ref} - \theta) - k_v\dot\theta - k\,G(s)\,s_f` where
    :math:`s_f` is the fibre reading in tip-slope units, :math:`s_f = \sin(\Delta\Gamma)/\gamma`
    with :math:`\Delta\Gamma = \gamma\,y'(l)` (eq. 12; :math:`\gamma = \alpha W/2`, since
    ∫ε dz = (W/2) y'(l) for the surface strain, eqs 10 and 39) or :math:`s_f = y'(l)`
    (``sine_sensor=False``). "Open loop" (the report's word) keeps the position and velocity
    loops and drops the fibre loop. Then the amplifier saturation and the motor deadband act
    on :math:`e`. Plant and compensator are advanced together, exactly for an input held over
    each step (the compensator in continuous time, as the report designs it; its input, the
    fibre reading, is held over the step like the motor voltage), ``dt_s`` apart.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("vt_fiber1989")``.
    slew_rad, deadband_v, closed, saturation_v : array_like, broadcast together
        The batch: slew angles [rad], deadband widths [V] (the report: 2.0 V), whether
        the fibre loop is closed, and amplifier limits [V] (``None`` or ``inf``: none; the
        report does not print its level).
    kp_v_rad, kv_v_s_rad, loop_gain : float
        The position [V/rad], velocity [V s/rad] and fibre-loop [V s/rad; eq. 50's G(s)
        is in 1/s] gains (negative feedback of k G(s) s_f).
    compensator : control.TransferFunction
        G(s); the report's is eq. 50, (s + 2)/((s + 7)(s + 30)),
        :func:`beamlab.fibre_report.compensator` (a design: passed in, so that this model
        module does not import the design module that imports it).
    fringe_elongation_m : float
        Elongation per 2π of fibre phase [m]; α = 2π/this. Not printed (the workbook's
        illustrative value: :data:`beamlab.fibre_report.FRINGE_ELONGATION_M`).
    n_modes : int
        Clamped-free modes of the simulated beam.
    duration_s : float
        Simulated time [s].
    dt_s : float
        The step [s]. The report's sample rate is not printed; the tach loop alone has a pole
        near −k_v(K_t/R_a)/(J_h + J_m) ≈ −940 s⁻¹ with the recorded k_v, so a sampled loop
        needs dt well under 2 ms (4 ms diverges).
    sine_sensor : bool
        True: the sensor's sine (eq. 12); False: its linear approximation.
    record_every : int
        Keep every this many samples in the returned arrays (the simulation still steps at
        ``dt_s``), to keep large batches small.

    Returns
    -------
    beamlab.responses.TimeResponse
        Time ``t_s`` [s]; signals, each (batch, time) with the batch flattened in the order
        given (C order of the broadcast shape): ``fibre`` I_f/(I_p/2) (between −1 and 1;
        eq. 12 with the sine, or ΔΓ with ``sine_sensor=False``), ``fibre_linear`` ΔΓ itself
        [rad] (the linear approximation, which may exceed 1), ``tip_m`` the tip position
        lθ + y(l) [m], ``hub_rad`` θ [rad], ``voltage_v`` the command before saturation and
        deadband and ``motor_v`` after both [V]. ``info``: the batch, ``slew_rad``,
        ``deadband_v``, ``closed``, ``saturation_v`` (inf: none), each of shape (batch,);
        ``shape`` the broadcast shape of the batch; and the run's ``n_modes``, ``dt_s``,
        ``loop_gain``, ``fringe_elongation_m``, ``sine_sensor``.

    Raises
    ------
    ValueError
        For a non-positive saturation, a non-finite slew, a negative deadband, a bad gain,
        step or duration, or a compensator that is not a control system.
    """
    sat_in = math.inf if saturation_v is None else saturation_v
    slew, dead, closed, sat = np.broadcast_arrays(np.asarray(slew_rad, float),
                                                  np.asarray(deadband_v, float),
                                                  np.asarray(closed, bool),
                                                  np.asarray(sat_in, float))
    shape = slew.shape
    slew, dead, closed, sat = (a.ravel().copy() for a in (slew, dead, closed, sat))
    if np.any(np.isnan(sat)) or np.any(sat <= 0):
        raise ValueError(f"saturation_v = {saturation_v!r} V: must be positive (None or inf "
                         "for no saturation)")
    if np.any(~np.isfinite(slew)):
        raise ValueError("slew_rad must be finite (rad)")
    if np.any(dead < 0) or np.any(~np.isfinite(dead)):
        raise ValueError(f"deadband_v = {dead.min()!r} V: must be ≥ 0 and finite")
    check_value("fringe_elongation_m", fringe_elongation_m, "positive", "m")
    check_value("duration_s", duration_s, "positive", "s")
    check_count("n_modes", n_modes, minimum=1, unit="modes")
    check_value("dt_s", dt_s, "positive", "s")
    for name, v, unit in (("kp_v_rad", kp_v_rad, "V/rad"), ("kv_v_s_rad", kv_v_s_rad, "V s/rad"),
                          ("loop_gain", loop_gain, "V s/rad")):
        check_value(name, v, "real", unit)
    if not isinstance(compensator, (ct.TransferFunction, ct.StateSpace)):
        raise ValueError(f"compensator = {compensator!r}: pass G(s) as a control system (the "
                         "report's eq. 50: beamlab.fibre_report.compensator())")
    gss = ct.ss(compensator)
    plant = fibre_plant(params, n_modes)
    A, B = np.asarray(plant.A), np.asarray(plant.B)
    C = np.asarray(plant.C)
    names = list(plant.output_labels)
    c_pot, c_tach = C[names.index("pot")], C[names.index("tach")]
    c_slope, c_tip = C[names.index("tip_slope")], C[names.index("tip")]
    n, nc = A.shape[0], gss.nstates
    # Plant and compensator as one system with two held inputs: motor voltage and fibre
    # reading. The compensator output k(C_g w + D_g s_f) is formed from the held reading.
    Ag, Bg, Cg, Dg = (np.asarray(m, float) for m in (gss.A, gss.B, gss.C, gss.D))
    A_all = np.zeros((n + nc, n + nc))
    A_all[:n, :n], A_all[n:, n:] = A, Ag
    B_all = np.zeros((n + nc, 2))
    B_all[:n, 0], B_all[n:, 1] = B[:, 0], Bg[:, 0]
    Phi, Gam = zoh(A_all, B_all, dt_s)
    gamma = 2 * math.pi / fringe_elongation_m * params.thickness / 2   # ΔΓ per rad of y'(l)
    n_steps = int(round(duration_s / dt_s)) + 1
    check_count("record_every", record_every, minimum=1)
    kept = np.arange(0, n_steps, record_every)
    nb = slew.size
    X = np.zeros((nb, n + nc))
    k_on = np.where(closed, float(loop_gain), 0.0)
    out = {key: np.empty((nb, kept.size)) for key in ("fibre", "lin", "tip", "hub", "v", "m")}
    PhiT, GamT = Phi.T, Gam.T
    for k in range(n_steps):
        xp = X[:, :n]
        slope = xp @ c_slope
        dgam = gamma * slope
        reading = np.sin(dgam) / gamma if sine_sensor else slope
        comp = (X[:, n:] @ Cg[0] + Dg[0, 0] * reading) * k_on
        e = kp_v_rad * (slew - xp @ c_pot) - kv_v_s_rad * (xp @ c_tach) - comp
        em = _dead_zone(np.clip(e, -sat, sat), dead)
        if k % record_every == 0:
            j = k // record_every
            out["fibre"][:, j] = np.sin(dgam) if sine_sensor else dgam
            out["lin"][:, j] = dgam
            out["tip"][:, j] = xp @ c_tip
            out["hub"][:, j] = xp @ c_pot
            out["v"][:, j] = e
            out["m"][:, j] = em
        X = X @ PhiT + np.column_stack([em, reading]) @ GamT
    info = {"slew_rad": slew, "deadband_v": dead, "closed": closed, "saturation_v": sat}
    for a in info.values():
        a.setflags(write=False)
    info.update(shape=tuple(shape), n_modes=int(n_modes), dt_s=float(dt_s),
                loop_gain=float(loop_gain), fringe_elongation_m=float(fringe_elongation_m),
                sine_sensor=bool(sine_sensor))
    return TimeResponse(kept * dt_s, {"fibre": out["fibre"], "fibre_linear": out["lin"],
                                      "tip_m": out["tip"], "hub_rad": out["hub"],
                                      "voltage_v": out["v"], "motor_v": out["m"]}, info=info)
