r"""The modal state-space plant of the testbed (thesis §§3.1.3, 3.3–3.6).

States are :math:`x = [q_0, \dot q_0, q_1, \dot q_1, \dots]` (eq. 3.15); each flexible mode
obeys :math:`\ddot q_i + 2\zeta_i\omega_i\dot q_i + \omega_i^2 q_i = b_i\tau` (eq. 3.12) and the
rigid-body mode has the measured stable real pole :math:`-1/\tau_0` (Table 3.1, hub friction).
Sensors are rows of :math:`C` (eqs 3.20–3.28): the hub angle :math:`\psi = \sum_i q_i\phi_i'(0)`,
the surface strain at a gauge :math:`\varepsilon = (d/2)\sum_{i\ge1} q_i\phi_i''(x)`, the tip
displacement :math:`v(L) = \sum_i q_i\phi_i(L)`, and their rates (the same rows shifted one
place right). With ``units="ad"`` the input is the D/A command in AD units and the hub angle
and gauges are read in AD units through the thesis's gain chain (eqs 3.19, 3.24, 3.59–3.74).
"""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from .beam import Modes, modes as _modes
from .params import Testbed, check_count

__all__ = ["GainChain", "ModalSplit", "gain_chain", "plant", "split_modes",
           "infer_amp_motor_gain", "state_names"]


@dataclass(frozen=True)
class GainChain:
    """The testbed's conversion gains (thesis §§3.2–3.5), SI.

    ``command_to_torque`` = k_da·k_a·k_m [N·m per AD unit] (eqs 3.19, 3.64);
    ``angle_to_ad`` = k_p·k_ad [AD units per rad] (eqs 3.24, 3.63);
    ``curvature_to_ad`` = k_s·k_ssc·k_ad [AD units per 1/m] (eqs 3.59–3.62, 3.63).
    """

    da_gain_v: float
    amp_motor_gain_nm_per_v: float
    pot_gain_v_per_rad: float
    ad_gain_per_v: float
    strain_gauge_gain_v_m: float
    conditioner_gain: float

    @property
    def command_to_torque(self) -> float:
        return self.da_gain_v * self.amp_motor_gain_nm_per_v

    @property
    def angle_to_ad(self) -> float:
        return self.pot_gain_v_per_rad * self.ad_gain_per_v

    @property
    def curvature_to_ad(self) -> float:
        return self.strain_gauge_gain_v_m * self.conditioner_gain * self.ad_gain_per_v


def gain_chain(params: Testbed) -> GainChain:
    """The gain chain of a testbed: D/A command to torque, hub angle and strain to A/D units.

    Thesis §§3.2–3.5 (eqs 3.19, 3.24, 3.59–3.64).

    Parameters
    ----------
    params : Testbed
        A testbed whose data file gives the thesis's gain chain (``hughes1992``).

    Returns
    -------
    GainChain
        The six gains [SI] and the three products (N·m per AD unit, AD units per rad, AD
        units per 1/m).

    Raises
    ------
    ValueError
        Naming what the data file lacks (the other testbeds' documents give no such chain).
    """
    names = ("da_gain_v", "amp_motor_gain_nm_per_v", "pot_gain_v_per_rad", "ad_gain_per_v",
             "strain_gauge_gain_v_m", "conditioner_gain")
    missing = [n for n in names if getattr(params, n) is None]
    if missing:
        raise ValueError(f"testbed {params.name!r} has no {', '.join(missing)}: its document "
                         "does not give the thesis's gain chain; use units='si'")
    return GainChain(**{n: getattr(params, n) for n in names})


def infer_amp_motor_gain(params: Testbed, p: float, d: float, *, zeta_r: float = 1.0,
                         band_hz: tuple[float, float] = (0.5, 4.0)) -> float:
    r"""k_a·k_m [N·m/V] implied by published PD gains through the rigid-body design (4.14–4.20).

    In controller units the rigid-body plant is :math:`a/(s(s+b))` with :math:`b = 1/\tau_0`
    and :math:`a = k_{da}k_ak_m\,k_pk_{ad}/J` (:math:`J = I_h + \rho L^3/3`, the a_i = 1
    rigid mode). The design sets :math:`\omega_r^2 = ap` and :math:`2\zeta_r\omega_r = b + ad`
    (4.16–4.17), so :math:`(d/p)\omega_r^2 - 2\zeta_r\omega_r + b = 0`; of its two roots the one
    inside the thesis's design band (0.5–4 Hz, §4.4.2) is taken. This is the one inference the
    workbook makes for the unreadable Table A.3 (recorded in ``data/hughes1992.toml``).

    Parameters
    ----------
    params : Testbed
        The thesis testbed (τ_0, the gain chain, the inertias).
    p : float
        The proportional gain [AD units per AD unit] (Table 4.1).
    d : float
        The derivative gain [AD units per AD unit/s, i.e. s] (Table 4.1).
    zeta_r : float
        The rigid-body design's damping ratio ζ_r.
    band_hz : (float, float)
        The design band [Hz] in which ω_r/2π must lie.

    Returns
    -------
    float
        k_a·k_m [N·m/V].

    Raises
    ------
    ValueError
        If the gains admit no design with ``zeta_r`` or not exactly one ω_r in the band.
    """
    b = 1.0 / params.rigid_time_constant_s
    disc = zeta_r**2 - (d / p) * b
    if disc < 0:
        raise ValueError(f"p = {p!r}, d = {d!r} admit no rigid-body design with zeta_r = {zeta_r}")
    roots = [(zeta_r + sgn * np.sqrt(disc)) / (d / p) for sgn in (1.0, -1.0)]
    inside = [w for w in roots if band_hz[0] <= w / (2 * np.pi) <= band_hz[1]]
    if len(inside) != 1:
        raise ValueError(f"rigid-body design frequencies {roots} rad/s: not exactly one in "
                         f"{band_hz} Hz")
    a = inside[0] ** 2 / p
    return a * params.total_inertia / (params.da_gain_v * params.pot_gain_v_per_rad
                                       * params.ad_gain_per_v)


def state_names(n_flex: int) -> list[str]:
    """['q0', 'q0_dot', 'q1', 'q1_dot', …] (eq. 3.15).

    Parameters
    ----------
    n_flex : int
        Flexible modes (the rigid-body mode q0 comes first).

    Returns
    -------
    list of str
        The 2 (n_flex + 1) state names.
    """
    return [f"q{i}{suffix}" for i in range(n_flex + 1) for suffix in ("", "_dot")]


def _damping(params: Testbed, n_flex: int, damping) -> np.ndarray:
    if damping is None:
        measured = params.measured_damping_ratio or ()
        if n_flex > len(measured):
            raise ValueError(
                f"testbed {params.name!r} has measured damping ratios for {len(measured)} "
                f"flexible modes, but n_flex = {n_flex}: pass damping= (a ratio, or one per mode)")
        return np.array(measured[:n_flex])
    zeta = np.broadcast_to(np.asarray(damping, dtype=float), (n_flex,)) if np.ndim(damping) == 0 \
        else np.asarray(damping, dtype=float)
    if zeta.shape != (n_flex,):
        raise ValueError(f"damping has {zeta.size} values for n_flex = {n_flex} modes")
    bad = ~np.isfinite(zeta) | (zeta < 0) | (zeta >= 1)
    if bad.any():
        raise ValueError(f"damping[{int(np.argmax(bad))}] = {zeta[bad][0]!r}: a damping ratio "
                         "must lie in [0, 1)")
    return zeta


def plant(params: Testbed, n_flex: int, *, frequencies: str = "measured", damping=None,
          rigid_time_constant_s: float | None = None, units: str = "si",
          gauge_positions=None, outputs=None, normalisation: str = "modal",
          mode_set: Modes | None = None, stations_m=None) -> ct.StateSpace:
    """The modal state-space model of eqs 3.13–3.15 and 3.67–3.74.

    Parameters
    ----------
    params : Testbed
        The testbed (``beamlab.testbed("hughes1992")``).
    n_flex : int
        Number of flexible modes (≥ 1).
    frequencies : {"measured", "calculated"}
        ``"measured"`` uses the measured frequencies of Table 3.1 where there are some, and the
        calculated ones (eq. 3.8) beyond them; ``"calculated"`` uses eq. 3.8 throughout. The
        input gains b_i always come from the calculated shapes, as in the thesis.
    damping : None, float or sequence
        Damping ratios of the flexible modes: ``None`` takes the measured ones (Table 3.1; an
        error if ``n_flex`` exceeds them), a float applies to every mode.
    rigid_time_constant_s : float, optional
        τ_0 of the rigid-body pole −1/τ_0 [s]; default the testbed's measured 0.92 s;
        ``math.inf`` for a frictionless double integrator.
    units : {"si", "ad"}
        ``"si"``: input ``torque`` [N·m]; outputs hub angle [rad], strain [1], tip [m] and rates.
        ``"ad"``: input ``command`` [AD units] through D/A, amplifier and motor (3.19, 3.64);
        hub angle and gauges in AD units through the pot, bridge, conditioner and A/D (3.70–3.74);
        tip still in metres.
    gauge_positions : sequence of float, optional
        Gauge positions from the hub [m]; default the testbed's (gauge #0 at 6.5 mm).
    outputs : sequence of str, optional
        Which outputs, in order; default all: ``hub_angle, hub_rate, gauge0, gauge0_rate, …,
        tip, tip_rate``.
    normalisation : {"modal", "hub_angle"}
        ``"modal"``: states are the modal amplitudes with a_i = 1 (Fig. 3.3). ``"hub_angle"``:
        all states scaled by one factor so that the hub-angle row equals B shifted one place
        (eq. 3.23), the form the PD law (4.25–4.27) uses.
    mode_set : Modes, optional
        Precomputed :func:`beamlab.modes` (≥ ``n_flex`` modes, unit modal mass) to reuse.
    stations_m : sequence of float, optional
        Extra positions x [m] along the beam at which outputs ``disp0, disp0_rate, …`` give the
        lateral displacement :math:`w(x,t) = \\sum_i q_i\\phi_i(x)` [m] (rigid rotation
        included, as the ``tip`` output; eq. 3.13) — for drawing the deflected shape.

    Returns
    -------
    control.StateSpace
        With named states ``q0, q0_dot, …``, input ``torque`` or ``command`` and named outputs.

    Raises
    ------
    ValueError
        For an unknown ``frequencies``, ``units`` or ``normalisation`` (and, from the checks,
        an ``n_flex`` that is not a whole number ≥ 1).
    """
    check_count("n_flex", n_flex, minimum=1, unit="flexible modes")
    if frequencies not in ("measured", "calculated"):
        raise ValueError(f"frequencies = {frequencies!r}: choose 'measured' or 'calculated'")
    if units not in ("si", "ad"):
        raise ValueError(f"units = {units!r}: choose 'si' or 'ad'")
    if normalisation not in ("modal", "hub_angle"):
        raise ValueError(f"normalisation = {normalisation!r}: choose 'modal' or 'hub_angle'")
    n_flex = int(n_flex)
    m = mode_set if mode_set is not None and mode_set.n_flex >= n_flex \
        and mode_set.normalisation == "unit_modal_mass" and mode_set.params == params \
        else _modes(params, n_flex)

    omega = np.array(m.omega_rad_s[1:n_flex + 1])
    if frequencies == "measured" and params.measured_freq_hz:
        k = min(n_flex, len(params.measured_freq_hz))
        omega[:k] = 2 * np.pi * np.asarray(params.measured_freq_hz[:k])
    zeta = _damping(params, n_flex, damping)
    tau0 = params.rigid_time_constant_s if rigid_time_constant_s is None else rigid_time_constant_s
    if tau0 is not None and not tau0 > 0:
        raise ValueError(f"rigid_time_constant_s = {tau0!r} s: must be positive (inf for none)")

    nx = 2 * (n_flex + 1)
    A = np.zeros((nx, nx))
    A[0, 1] = 1.0
    A[1, 1] = 0.0 if tau0 is None else -1.0 / tau0
    for i in range(1, n_flex + 1):
        r = 2 * i
        A[r, r + 1] = 1.0
        A[r + 1, r] = -omega[i - 1] ** 2
        A[r + 1, r + 1] = -2 * zeta[i - 1] * omega[i - 1]
    B = np.zeros((nx, 1))
    B[1::2, 0] = m.input_gain[:n_flex + 1]

    gauges = params.gauge_positions if gauge_positions is None else tuple(gauge_positions)
    gauges = tuple(float(x) for x in (gauges or ()))
    for i, x in enumerate(gauges):
        if not 0 <= x <= params.length:
            raise ValueError(f"gauge_positions[{i}] = {x!r} m lies outside the beam "
                             f"[0, {params.length!r}] m")
    stations = tuple(float(x) for x in (() if stations_m is None else np.ravel(stations_m)))
    for i, x in enumerate(stations):
        if not 0 <= x <= params.length:
            raise ValueError(f"stations_m[{i}] = {x!r} m lies outside the beam "
                             f"[0, {params.length!r}] m")
    half_depth = params.gauge_half_depth if params.gauge_half_depth else params.thickness / 2

    if units == "ad":
        chain = gain_chain(params)
        B = B * chain.command_to_torque
        angle_gain, gauge_gain, in_name = chain.angle_to_ad, chain.curvature_to_ad, "command"
    else:
        angle_gain, gauge_gain, in_name = 1.0, half_depth, "torque"

    n = n_flex + 1
    rows: dict[str, np.ndarray] = {}

    def add(name: str, rate_name: str, amplitude_row: np.ndarray) -> None:
        row = np.zeros(nx)
        row[0::2] = amplitude_row
        rows[name] = row
        rate = np.zeros(nx)            # velocity sensor: the row shifted one place (3.74)
        rate[1::2] = amplitude_row
        rows[rate_name] = rate

    add("hub_angle", "hub_rate", angle_gain * m.slope_at_hub()[:n])
    if gauges:
        curv = m.shape(np.array(gauges), derivative=2)[:n]
        for j in range(len(gauges)):
            add(f"gauge{j}", f"gauge{j}_rate", gauge_gain * curv[:, j])
    add("tip", "tip_rate", m.shape([params.length], derivative=0)[:n, 0])
    if stations:
        disp = m.shape(np.array(stations), derivative=0)[:n]
        for j in range(len(stations)):
            add(f"disp{j}", f"disp{j}_rate", disp[:, j])

    names = list(rows) if outputs is None else list(outputs)
    unknown = [o for o in names if o not in rows]
    if unknown:
        raise ValueError(f"unknown outputs {unknown}; available: {', '.join(rows)}")
    C = np.array([rows[o] for o in names])

    if normalisation == "hub_angle":
        # One factor c for every state: B/c and C·c; chosen so that C_hub = B shifted (3.23).
        c = np.sqrt(B[1, 0] / rows["hub_angle"][0])
        B, C = B / c, C * c
    return ct.ss(A, B, C, np.zeros((len(names), 1)), states=state_names(n_flex),
                 inputs=[in_name], outputs=names, name=f"{params.name}_plant")


@dataclass(frozen=True)
class ModalSplit:
    """A plant split into the modelled and the unmodelled modes (eq. 4.44).

    The full plant is ``modelled`` and ``unmodelled`` in parallel (same input, outputs
    added), since the modal A is block diagonal: A = diag(A_1, A_2), B = [B_1; B_2],
    C = [C_1 C_2].
    """

    modelled: ct.StateSpace
    unmodelled: ct.StateSpace


def split_modes(sys: ct.StateSpace, n_modelled: int) -> ModalSplit:
    """Split a :func:`plant` into the rigid body + ``n_modelled`` flexible modes and the rest.

    Parameters
    ----------
    sys : control.StateSpace
        A modal plant from :func:`plant`.
    n_modelled : int
        k_1 of eq. 4.44, flexible modes kept in the design model (≥ 1, < the plant's modes).

    Returns
    -------
    ModalSplit
        ``modelled`` (rigid body + modes 1…k_1) and ``unmodelled`` (the rest, D = 0).
    """
    n_flex = sys.nstates // 2 - 1
    check_count("n_modelled", n_modelled, minimum=1, maximum=n_flex - 1,
                rule=f"must be a whole number from 1 to {n_flex - 1} (the plant has {n_flex} "
                     "flexible modes)")
    k = 2 * (n_modelled + 1)
    A, B, C, D = sys.A, sys.B, sys.C, sys.D
    names = sys.state_labels
    modelled = ct.ss(A[:k, :k], B[:k], C[:, :k], D, states=names[:k], inputs=sys.input_labels,
                     outputs=sys.output_labels, name=f"{sys.name}_modelled")
    unmodelled = ct.ss(A[k:, k:], B[k:], C[:, k:], np.zeros_like(D), states=names[k:],
                       inputs=sys.input_labels, outputs=sys.output_labels,
                       name=f"{sys.name}_unmodelled")
    return ModalSplit(modelled, unmodelled)
