r"""Drive-train non-linearities on the RPI test bed: stiction, backlash, compliance (drive-train paper).

The experiments of the drive-train paper (seed ``002_eccb25d21cd0a600.txt``, sec.
"Experimental results", Figs 11–18) slew the beam through 90° with a PD hub loop
(:math:`k_p = 0.145` V, :math:`k_d = 0.570` V s), with and without the PZT pairs damping the
beam, while the test bed adds friction, backlash (up to 4.0 mrad) or compliance
(0.14 mrad/N m) to the drive train. This module simulates that, fixed-step and deterministic.

Model (the choices are stated once; see ``data/rpi_pzt1994.toml`` [other]):

* The hub–beam part is the coupled model of eqs 21–26 (:func:`beamlab.pzt.pzt_model`), with
  more modes simulated (4) than the PZT design uses (3), so spill-over is present.
* Rigid drive: the motor rotor is part of the hub. With backlash or compliance the rotor
  (Table A I_motor) is a separate inertia joined to the spindle–clamp hub by a torsional spring
  :math:`k = 1/c` (compliance :math:`c`) acting only outside a dead zone of width :math:`b`
  (backlash): :math:`\tau_s = k\,(\Delta - \mathrm{sat}(\Delta, b/2))`,
  :math:`\Delta = \theta_m - \theta_h`. Backlash without compliance uses a stiff contact
  (``backlash_contact_stiffness``); with backlash, the engaged contact is damped
  (``backlash_contact_damping_ratio``) so that impacts are partly plastic and a light rotor
  does not chatter in the gap for ever. Back-EMF damping acts on the rotor, viscous friction on the hub.
* Stiction (Karnopp type) acts on the hub: inside a small velocity band the hub sticks as long
  as the torque needed to hold it is below :math:`\mu_{static}`; sliding, it feels
  :math:`\mu_{dynamic}\,\mathrm{sign}(\dot\theta_h)`; viscous friction is in the linear part
  (eq. 24). The torque needed to hold the hub is taken from the discrete step itself, so sticking
  is exact at any step size and the friction never reverses the motion.
* The linear part is discretised exactly (zero-order hold); switches of the backlash contact
  inside a step are resolved by re-doing that step in 16 sub-steps.
* Controller (sampled every step): :math:`V_m = \mathrm{sat}_{10\,V}(k_p(\theta_r - \theta_h)
  - k_d\dot\theta_h)` with the hub angle in degrees (assumed unit) measured at the spindle, and
  with PZTs :math:`V_{pzt} = \mathrm{sat}(-K_{pzt}[q;\dot q])` from the LQR of eq. 28 on the
  3-mode design model (full modal state, as the paper's full-state feedback).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from scipy.linalg import expm

from .params import Testbed
from .pzt import lqr_design, pzt_model, _other

__all__ = ["DriveTrainOptions", "SlewResult", "simulate", "deadzone", "linear_matrices",
           "first_frequency_hz", "CASES", "case_options"]

_SUBSTEPS = 16


def deadzone(delta, width: float):
    """Spring twist outside the backlash gap: Δ − sat(Δ, b/2) (zero inside |Δ| ≤ b/2)."""
    delta = np.asarray(delta, dtype=float)
    half = 0.5 * width
    return delta - np.clip(delta, -half, half)


@dataclass(frozen=True)
class DriveTrainOptions:
    """Options of one slew simulation (SI; ``None`` = the paper's or data file's value).

    Attributes
    ----------
    stiction : bool
        Coulomb friction on the hub (Table A μ_static, μ_dynamic), Karnopp type.
    backlash_rad : float
        Width of the drive-train dead zone, 0 to 4.0e-3 rad (the test bed's maximum).
    compliance_rad_per_nm : float
        Drive-train compliance, 0 (rigid) or e.g. 1.4e-4 rad/(N m).
    use_pzt : bool
        Close the PZT loop (LQR, eq. 28) besides the PD hub loop.
    static_friction_nm, dynamic_friction_nm : float, optional
        Override Table A's friction levels.
    slew_rad : float, optional
        Reference step of the hub (default the paper's 90°).
    duration_s, dt_s : float
        Length and fixed step of the simulation.
    n_modes, design_modes : int
        Beam modes simulated, and in the PZT design model (≤ n_modes).
    modal_weight, pzt_weight : float
        LQR weight multipliers (see :func:`beamlab.pzt.lqr_weights`).
    open_loop_torque_nm : float, optional
        Replace the controllers by this constant motor torque (tests of physical sense).
    motor_locked : bool
        Hold the motor rotor still (a very large rotor inertia): the hub then sits on the
        drive-train spring.
    initial_tip_m : float
        Initial tip deflection in mode 1 (a free-vibration start).
    stick_band_rad_s : float
        Karnopp velocity band.
    sensor : {"hub", "motor"}
        The angle the PD loop reads: the spindle ("hub", the chapter's choice; the paper does
        not say) or the motor rotor. With a compliant drive and the rotor read, the sampled
        rate loop on the light rotor limit-cycles.
    """

    stiction: bool = False
    backlash_rad: float = 0.0
    compliance_rad_per_nm: float = 0.0
    use_pzt: bool = False
    static_friction_nm: float | None = None
    dynamic_friction_nm: float | None = None
    slew_rad: float | None = None
    duration_s: float = 10.0
    dt_s: float = 2e-3
    n_modes: int = 4
    design_modes: int = 3
    modal_weight: float = 1.0
    pzt_weight: float = 1.0
    open_loop_torque_nm: float | None = None
    motor_locked: bool = False
    initial_tip_m: float = 0.0
    stick_band_rad_s: float = 1e-4
    sensor: str = "hub"

    def __post_init__(self):
        if self.sensor not in ("motor", "hub"):
            raise ValueError(f"sensor = {self.sensor!r}: the PD loop measures the 'motor' "
                             "(rotor) angle or the 'hub' (spindle) angle")
        if not 0.0 <= self.backlash_rad <= 4.0e-3 * (1 + 1e-12):
            raise ValueError(f"backlash_rad = {self.backlash_rad!r} rad: must lie in "
                             "[0, 4.0e-3] rad (the test bed's maximum, 4.0 mrad)")
        if not np.isfinite(self.compliance_rad_per_nm) or self.compliance_rad_per_nm < 0:
            raise ValueError(f"compliance_rad_per_nm = {self.compliance_rad_per_nm!r} rad/(N m): "
                             "must be ≥ 0 (0 is a rigid drive)")
        for name in ("duration_s", "dt_s", "stick_band_rad_s"):
            v = getattr(self, name)
            if not np.isfinite(v) or v <= 0:
                raise ValueError(f"{name} = {v!r}: must be positive")
        if self.dt_s > 5e-3:
            raise ValueError(f"dt_s = {self.dt_s!r} s: at most 5e-3 s (the controller samples "
                             "every step)")
        for name in ("static_friction_nm", "dynamic_friction_nm"):
            v = getattr(self, name)
            if v is not None and (not np.isfinite(v) or v < 0):
                raise ValueError(f"{name} = {v!r} N m: must be ≥ 0")
        if not 1 <= self.design_modes <= self.n_modes:
            raise ValueError(f"design_modes = {self.design_modes!r}: must lie in 1..n_modes "
                             f"({self.n_modes})")

    @property
    def two_inertia(self) -> bool:
        """True when the rotor is separate from the hub (backlash or compliance)."""
        return self.backlash_rad > 0 or self.compliance_rad_per_nm > 0


#: The four drive-train cases of Figs 11–18 of the drive-train paper.
CASES = ("none", "stiction", "backlash", "compliance")


def case_options(params: Testbed, case: str, use_pzt: bool, **kw) -> DriveTrainOptions:
    """Options of one of :data:`CASES` with the paper's values (Table A friction, 4.0 mrad
    backlash, 0.14 mrad/(N m) compliance)."""
    if case not in CASES:
        raise ValueError(f"case = {case!r}: choose one of {CASES}")
    extra = {"none": {}, "stiction": {"stiction": True},
             "backlash": {"backlash_rad": _other(params, "backlash")},
             "compliance": {"compliance_rad_per_nm": _other(params, "compliance")}}[case]
    return DriveTrainOptions(use_pzt=use_pzt, **extra, **kw)


@dataclass(frozen=True, eq=False)
class _Linear:
    M: np.ndarray
    Cd: np.ndarray
    K0: np.ndarray        # beam stiffness without the drive-train spring
    Ks: np.ndarray        # the spring's stiffness pattern (times k)
    k: float
    c: float              # contact damping while engaged (backlash only) [N m s]
    B: np.ndarray         # columns: motor torque, hub torque, PZTs..., spring offset
    hub: int              # index of the hub angle in y
    n_modes: int


def linear_matrices(params: Testbed, options: DriveTrainOptions) -> _Linear:
    """M ÿ + C ẏ + (K0 + k Ks) y = B u of the simulation (engaged drive train).

    y = [θ_h, q] (rigid) or [θ_m, θ_h, q] (two inertias); u = [motor torque, hub torque,
    PZT volts…, spring offset k·s·b/2]."""
    two = options.two_inertia
    model = pzt_model(params, options.n_modes, include_motor_inertia=not two)
    n = options.n_modes
    J, C, K, F = (np.array(a) for a in (model.J, model.C, model.K, model.F))
    motor_c = _other(params, "motor_torque_constant") * _other(params, "back_emf_constant")
    n_pzt = len(model.pzt_ends)
    i_motor = _other(params, "motor_inertia")
    if options.motor_locked:
        i_motor = 1e9 * J[0, 0]
        if not two:
            J[0, 0] = i_motor
    if not two:
        nz = n + 1
        M, Cd, K0, Ks = J, C, K, np.zeros_like(K)
        B = np.zeros((nz, 3 + n_pzt))
        B[0, 0] = B[0, 1] = 1.0
        B[1:, 2:2 + n_pzt] = F[1:, 1:1 + n_pzt]
        return _Linear(M, Cd, K0, Ks, 0.0, 0.0, B, 0, n)
    nz = n + 2
    M = np.zeros((nz, nz))
    M[0, 0] = i_motor
    M[1:, 1:] = J
    Cd = np.zeros((nz, nz))
    Cd[1:, 1:] = C
    Cd[1, 1] = _other(params, "viscous_friction")
    Cd[0, 0] = motor_c
    K0 = np.zeros((nz, nz))
    K0[1:, 1:] = K
    Ks = np.zeros((nz, nz))
    Ks[:2, :2] = [[1.0, -1.0], [-1.0, 1.0]]
    k = (1.0 / options.compliance_rad_per_nm if options.compliance_rad_per_nm > 0
         else _other(params, "backlash_contact_stiffness"))
    c = 0.0
    if options.backlash_rad > 0:
        c = 2 * _other(params, "backlash_contact_damping_ratio") * np.sqrt(k * i_motor)
    B = np.zeros((nz, 4 + n_pzt))
    B[0, 0] = 1.0                                     # motor torque on the rotor
    B[1, 1] = 1.0                                     # friction on the hub
    B[2:, 2:2 + n_pzt] = F[1:, 1:1 + n_pzt]
    B[0, -1], B[1, -1] = 1.0, -1.0                    # + s k b/2 on the rotor, − on the hub
    return _Linear(M, Cd, K0, Ks, k, c, B, 1, n)


def _discrete(lin: _Linear, engaged: bool, dt: float):
    nz = lin.M.shape[0]
    Kt = lin.K0 + (lin.k * lin.Ks if engaged else 0.0)
    Ct = lin.Cd + (lin.c * lin.Ks if engaged else 0.0)
    Minv = np.linalg.inv(lin.M)
    A = np.block([[np.zeros((nz, nz)), np.eye(nz)], [-Minv @ Kt, -Minv @ Ct]])
    B = np.vstack([np.zeros_like(lin.B), Minv @ lin.B])
    aug = np.zeros((A.shape[0] + B.shape[1],) * 2)
    aug[:A.shape[0], :A.shape[0]] = A * dt
    aug[:A.shape[0], A.shape[0]:] = B * dt
    E = expm(aug)
    return E[:A.shape[0], :A.shape[0]], E[:A.shape[0], A.shape[0]:]


def first_frequency_hz(params: Testbed, options: DriveTrainOptions) -> float:
    """Lowest non-zero undamped frequency of the engaged linear model of :func:`simulate`
    (no friction, no controller) [Hz]: the prediction the simulation is tested against."""
    lin = linear_matrices(params, options)
    Kt = lin.K0 + lin.k * lin.Ks
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(lin.M, Kt)).real)
    w2 = w2[w2 > 1e-6 * max(w2.max(), 1.0)]
    return float(np.sqrt(w2[0]) / (2 * np.pi))


@dataclass(frozen=True, eq=False)
class SlewResult:
    """One simulation: time [s]; hub and rotor angles [rad]; end-tip angle θ_h + w(l)/(R+l)
    [rad]; tip deflection w(l) [m]; strain at gauge x_1 (Table 2) [1]; motor and PZT
    commands [V]; the full state ``x`` (y then ẏ) for :meth:`energy`."""

    options: DriveTrainOptions
    t: np.ndarray
    hub_rad: np.ndarray
    motor_rad: np.ndarray
    tip_angle_rad: np.ndarray
    tip_m: np.ndarray
    strain1: np.ndarray
    motor_v: np.ndarray
    pzt_v: np.ndarray
    x: np.ndarray = field(repr=False)
    lin: _Linear = field(repr=False)

    def energy(self) -> np.ndarray:
        """Kinetic + strain + drive-train spring energy [J] at every sample."""
        nz = self.lin.M.shape[0]
        y, v = self.x[:, :nz], self.x[:, nz:]
        e = 0.5 * np.einsum("ti,ij,tj->t", v, self.lin.M, v)
        e += 0.5 * np.einsum("ti,ij,tj->t", y, self.lin.K0, y)
        if self.options.two_inertia:
            e += 0.5 * self.lin.k * deadzone(y[:, 0] - y[:, 1], self.options.backlash_rad) ** 2
        return e


@lru_cache(maxsize=32)
def simulate(params: Testbed, options: DriveTrainOptions = DriveTrainOptions()) -> SlewResult:
    """Simulate a slew (or a test manoeuvre) with the drive-train non-linearities of
    ``options`` (drive-train paper, sec. "Experimental results", Figs 11–18).

    Deterministic and fixed-step (``options.dt_s``); about 0.1–0.3 s for 10 s. Cached: the
    arguments are frozen dataclasses.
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
    disc = {}
    for engaged in ((True, False) if two else (True,)):
        disc[engaged] = (_discrete(lin, engaged, o.dt_s), _discrete(lin, engaged,
                                                                     o.dt_s / _SUBSTEPS))
    mu_s = (o.static_friction_nm if o.static_friction_nm is not None
            else _other(params, "static_friction")) if o.stiction else 0.0
    mu_d = (o.dynamic_friction_nm if o.dynamic_friction_nm is not None
            else _other(params, "dynamic_friction")) if o.stiction else 0.0
    gain = params.amp_motor_gain_nm_per_v
    v_max = _other(params, "command_voltage_max")
    deg = _other(params, "pd_gain_angle_unit")
    kp = _other(params, "pd_proportional_gain") / deg
    kd = _other(params, "pd_derivative_gain") / deg
    ref = o.slew_rad if o.slew_rad is not None else _other(params, "slew_angle")
    n_pzt = lin.B.shape[1] - (4 if two else 3)
    if o.use_pzt and o.open_loop_torque_nm is None:
        design = lqr_design(pzt_model(params, o.design_modes), o.modal_weight, o.pzt_weight,
                            True)
        nd = o.design_modes
        Kfull = design.K[1:]                           # PZT rows
        Kq = np.zeros((Kfull.shape[0], ns))          # PZT gains on the modal states only
        Kq[:, q0:q0 + nd] = Kfull[:, 1:1 + nd]
        Kq[:, nz + q0:nz + q0 + nd] = Kfull[:, nd + 2:nd + 2 + nd]
        vp_max = _other(params, "pzt_voltage_limit")
    else:
        Kq = None
    n_steps = int(round(o.duration_s / o.dt_s)) + 1
    x = np.zeros(ns)
    x[q0] = o.initial_tip_m
    X = np.empty((n_steps, ns))
    motor_v = np.zeros(n_steps)
    pzt_v = np.zeros((n_steps, n_pzt))
    u = np.zeros(lin.B.shape[1])
    band = o.stick_band_rad_s

    def engaged_of(state):
        d = state[0] - state[1]
        if d > b_half:
            return True, 1.0
        if d < -b_half:
            return True, -1.0
        return (b_half == 0.0), 0.0

    def step(state, uu, phi, gam, eng_sign):
        eng, s = eng_sign
        if two:
            uu[-1] = s * lin.k * b_half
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
        if not two:
            (phi, gam), _ = disc[True]
            x = step(x, u, phi, gam, (True, 0.0))
            continue
        es = engaged_of(x)
        (phi, gam), _ = disc[es[0]]
        new = step(x, u, phi, gam, es)
        if b_half > 0.0 and engaged_of(new) != es:
            # The contact opened or closed inside the step: redo it in sub-steps.
            for _ in range(_SUBSTEPS):
                es = engaged_of(x)
                _, (phi, gam) = disc[es[0]]
                x = step(x, u, phi, gam, es)
        else:
            x = new
    nmod = o.n_modes
    q = X[:, q0:q0 + nmod]
    model = pzt_model(params, nmod, include_motor_inertia=not two)
    tip = q.sum(axis=1)
    return SlewResult(options=o, t=np.arange(n_steps) * o.dt_s, hub_rad=X[:, hub],
                      motor_rad=X[:, 0], tip_angle_rad=X[:, hub] + tip / model.tip_arm_m,
                      tip_m=tip, strain1=q @ model.strain_rows[0], motor_v=motor_v,
                      pzt_v=pzt_v, x=X, lin=lin)
