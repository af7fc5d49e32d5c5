r"""The PZT-actuated clamped beam on the RPI positioning test bed (drive-train paper, eqs 9–28).

Source: J. A. de Marchi, J. Ma, K. C. Craig, *Experimental Degradation of Flexible Beam
Control in the Presence of Drive-Train Non-Linearities* (seed ``002_eccb25d21cd0a600.txt``,
"the drive-train paper"); parameters in ``data/rpi_pzt1994.toml``.

The beam deflection is expanded in **clamped-free** shapes (eq. 9, eq. 12 of the drive-train
paper), :math:`w(x,t) = \sum_i q_i(t)\psi_i(x)`, with roots of
:math:`1 + \cos\alpha l\cosh\alpha l = 0`. The hub angle :math:`\theta` and the modal
amplitudes form :math:`y = [\theta, q_1, \dots, q_N]` (eq. 22) and obey
:math:`J\ddot y + C\dot y + Ky = Fu` (eq. 21) with the mass matrix of eq. 23 (the hub row couples
through :math:`\int\rho(R+x)\psi_i\,dx`), the damping of eq. 24, the stiffness of eq. 25 and the
forcing matrix of eq. 26, whose PZT columns are the slope differences
:math:`\psi_i'(x_-) - \psi_i'(x_+)` at the ends of each patch pair. The first-order form is
eq. 27 and the LQR index eq. 28.

Normalisation. Every shape here has :math:`\psi_i(l) = 1` ("unit tip"), so :math:`q_i` is the
tip deflection of mode :math:`i` in metres and :math:`w(l) = \sum_i q_i`. Eq. 12 as printed is
the same function times a constant per mode (:func:`eq12_shape`); for clamped-free shapes the
unit-tip and unit-modal-mass scalings differ by the same factor for every mode
(:math:`\int_0^l\psi^2 = l\,\psi(l)^2/4`), so the superposition of Table 1 gives the same sites
and strain ratios in either.

Model values the paper does not print (``data/rpi_pzt1994.toml`` [other], each made once) are
read from the parameter set: the modal damping ratio, the PZT patch length and the reading of
:math:`k_{PZT}` as a moment per volt. The paper's *design* — the number of modes, the PZT sites
used, the LQR weights and their Bryson scales, the disturbances — is not chosen here: every
function takes it as an argument, and :mod:`beamlab.pzt_paper` holds the paper's.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import control as ct
import numpy as np
from scipy.optimize import minimize_scalar

from .beam import (Modes, boundary_matrix, characteristic_roots, gauss_legendre, mode_basis,
                   modes)
from .linsys import discrete_forced_response, is_complex, zoh
from .params import Testbed, check_count
from .responses import TimeResponse

__all__ = ["other_value", "other_values", "clamped_free_roots", "clamped_free_modes",
           "eq12_shape", "superposed_strain", "PlacementResult", "placement", "PztModel",
           "pzt_model", "LqrDesign", "lqr_design", "lqr_weights", "table_b_implied",
           "TableBImplied", "table_b_readings", "TableBReading", "disturbance_signal",
           "DISTURBANCES", "linear_response"]


def other_value(params: Testbed, key: str) -> float:
    """One ``[other]`` value of the drive-train paper's testbed, as a float.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")`` (or a modified copy).
    key : str
        The name in ``data/rpi_pzt1994.toml`` ``[other]`` (e.g. ``"motor_inertia"``).

    Returns
    -------
    float
        The value, in the unit the data file states for it.

    Raises
    ------
    ValueError
        If the testbed has no such ``[other]`` value (another testbed's parameters).
    """
    try:
        return float(params.other[key].value)
    except KeyError:
        raise ValueError(f"testbed {params.name!r} has no [other] {key}: the PZT model needs "
                         "the drive-train paper's parameters (beamlab.testbed('rpi_pzt1994'))"
                         ) from None


def other_values(params: Testbed, key: str) -> tuple[float, ...]:
    """One list-valued ``[other]`` value of the drive-train paper's testbed, as floats.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")`` (or a modified copy).
    key : str
        The name in ``data/rpi_pzt1994.toml`` ``[other]`` (e.g. ``"pzt_positions"``).

    Returns
    -------
    tuple of float
        The values, in the unit the data file states.

    Raises
    ------
    ValueError
        If the testbed has no such ``[other]`` value.
    """
    try:
        return tuple(float(v) for v in params.other[key].value)
    except KeyError:
        raise ValueError(f"testbed {params.name!r} has no [other] {key}") from None


def clamped_free_roots(n: int) -> np.ndarray:
    r"""The first ``n`` roots :math:`\alpha_i l` of :math:`1 + \cos\alpha l\cosh\alpha l = 0`
    (eq. 12 of the drive-train paper; the hub-inertia → ∞ limit of thesis eq. 3.7).

    Parameters
    ----------
    n : int
        Number of roots, ≥ 1.

    Returns
    -------
    numpy.ndarray, shape (n,)
        The dimensionless roots :math:`\alpha_i l`, ascending.

    Raises
    ------
    ValueError
        If ``n`` is not a whole number ≥ 1.
    """
    check_count("n", n, minimum=1, unit="modes")
    return np.array(characteristic_roots(float("inf"), int(n)))


@lru_cache(maxsize=32)
def clamped_free_modes(params: Testbed, n: int) -> Modes:
    r"""Clamped-free shapes :math:`\psi_1..\psi_n` with :math:`\psi_i(l) = 1` as a
    :class:`beamlab.Modes` (index 0 is unused here; ``shape(x, m)`` gives the m-th derivative).

    Built on the numerically stable basis of :mod:`beamlab.beam` with the clamped boundary
    conditions (eq. 10 of the drive-train paper); :func:`eq12_shape` is the printed form.
    ``freq_hz`` are the clamped-free frequencies :math:`\alpha_i^2\sqrt{EI/\rho A}` (eq. 13).

    Parameters
    ----------
    params : Testbed
        The beam's parameter set (length, section, material).
    n : int
        Number of clamped-free modes, ≥ 1.

    Returns
    -------
    beamlab.Modes
        Unit-tip shapes, index 0 unused.

    Raises
    ------
    ValueError
        If ``n`` is not a whole number ≥ 1.
    """
    kl = clamped_free_roots(n)
    coeffs = np.array([np.linalg.svd(boundary_matrix(lam, float("inf")))[2][-1] for lam in kl])
    tip = np.einsum("nj,jn->n", coeffs, mode_basis(kl, np.ones(1), 0)[:, :, 0])
    coeffs = coeffs / tip[:, None]
    L = params.length
    slope0 = np.zeros(n + 1)
    mass = np.concatenate([[1.0], np.full(n, L / 4.0)])   # ∫ψ² = l/4 for unit-tip shapes
    allkl = np.concatenate([[0.0], kl])
    for arr in (allkl, coeffs, mass, slope0):
        arr.setflags(write=False)
    return Modes(params=params, kl=allkl, coefficients=coeffs, rigid_scale=1.0 / L,
                 modal_mass=mass, normalisation="unit_tip", hub_slope=slope0)


def eq12_shape(alpha_l: float, x, length: float, *, derivative: int = 0) -> np.ndarray:
    r"""Eq. 12 (``derivative=0``) or eq. 16 (``derivative=2``) of the drive-train paper as
    printed, un-normalised: :math:`\sin\alpha x - \sinh\alpha x + r(\cosh\alpha x - \cos\alpha x)`,
    :math:`r = (\sin\alpha l + \sinh\alpha l)/(\cos\alpha l + \cosh\alpha l)`.

    Direct hyperbolic form: fine for the first few modes (cancellation grows as
    :math:`e^{\alpha l}`); :func:`clamped_free_modes` is the stable equivalent.

    Parameters
    ----------
    alpha_l : float
        The dimensionless root :math:`\alpha l`.
    x : array_like
        Positions from the clamped end [m].
    length : float
        The beam length l [m].
    derivative : {0, 2}, keyword-only
        The shape (eq. 12) or its second derivative (eq. 16) [1/m²].

    Returns
    -------
    numpy.ndarray
        The un-normalised shape (or curvature) at ``x``.

    Raises
    ------
    ValueError
        For a ``derivative`` other than 0 or 2.
    """
    if derivative not in (0, 2):
        raise ValueError(f"derivative = {derivative!r}: eq. 12 (0) or eq. 16 (2)")
    a = alpha_l / length
    x = np.asarray(x, dtype=float)
    r = (np.sin(alpha_l) + np.sinh(alpha_l)) / (np.cos(alpha_l) + np.cosh(alpha_l))
    if derivative == 0:
        return np.sin(a * x) - np.sinh(a * x) + r * (np.cosh(a * x) - np.cos(a * x))
    return a**2 * (-(np.sin(a * x) + np.sinh(a * x)) + r * (np.cos(a * x) + np.cosh(a * x)))


def superposed_strain(params: Testbed, n_modes: int, x) -> np.ndarray:
    r"""Surface strain :math:`\varepsilon(x) = \tfrac{t}{2}\sum_{i\le N}\psi_i''(x)` of the
    superposed modes 1..N (eqs 14–17, 29 of the drive-train paper), each mode with unit tip
    deflection (assumption (ii) of the placement section: equal shape maxima stand for equal
    participation) [strain per metre of modal tip deflection].

    Parameters
    ----------
    params : Testbed
        The beam's parameter set.
    n_modes : int
        Modes superposed, 1..N.
    x : array_like
        Positions from the clamped end [m].

    Returns
    -------
    numpy.ndarray
        The superposed surface strain at ``x``.
    """
    m = clamped_free_modes(params, n_modes)
    return 0.5 * params.thickness * m.shape(x, derivative=2)[1:].sum(axis=0)


@dataclass(frozen=True)
class PlacementResult:
    """Sites of the strain maxima of a superposition (Table 1 of the drive-train paper).

    ``x_m`` from the clamped end [m]; ``strain`` the superposed strain there [per metre of
    modal tip deflection]; ``ratio`` = |strain| / |strain at x_1| (comparable with the printed
    "absolute strain maxima", which are of an un-normalised superposition)."""

    n_modes: int
    x_m: np.ndarray
    strain: np.ndarray

    @property
    def ratio(self) -> np.ndarray:
        return np.abs(self.strain) / abs(self.strain[0])


def placement(params: Testbed, n_modes: int, *, n_grid: int = 4001) -> PlacementResult:
    """The clamp (x = 0) and every interior local maximum of |ε(x)| of :func:`superposed_strain`
    (Table 1 of the drive-train paper: modes 1–3 and 1–4), refined with a bounded search.

    Parameters
    ----------
    params : Testbed
        The beam's parameter set.
    n_modes : int
        Modes superposed, 1..N.
    n_grid : int, keyword-only
        Points of the grid on which the maxima are first found.

    Returns
    -------
    PlacementResult
        The sites from the clamped end and the superposed strain there.
    """
    L = params.length
    x = np.linspace(0.0, L, n_grid)
    e = np.abs(superposed_strain(params, n_modes, x))
    inner = np.nonzero((e[1:-1] > e[:-2]) & (e[1:-1] >= e[2:]))[0] + 1
    sites = [0.0]
    dx = x[1] - x[0]
    for i in inner:
        res = minimize_scalar(lambda s: -abs(superposed_strain(params, n_modes, [s])[0]),
                              bounds=(x[i] - dx, x[i] + dx), method="bounded",
                              options={"xatol": 1e-9})
        sites.append(float(res.x))
    sites = np.array(sites)
    return PlacementResult(n_modes=n_modes, x_m=sites,
                           strain=superposed_strain(params, n_modes, sites))


# --- Table B vs Table C -------------------------------------------------------------------

@dataclass(frozen=True)
class TableBImplied:
    """What Table C implies for Table B, and what Table B would need (drive-train paper).

    ``freq_hz``: clamped-free frequencies from Table C, bending across t (eq. 13 with
    I = w t³/12); ``strong_axis_hz``: bending about the strong axis (I = t w³/12);
    ``eq13_printed_hz``: eq. 13's last form α² t √(E/ρ) with α = (αl)/l (the 1/√12 dropped);
    ``factor``: Table B's fundamental over the computed one; ``thickness_needed_m``,
    ``modulus_needed_pa``, ``length_needed_m``: each alone that would give Table B's
    fundamental (f ∝ t√E / l²)."""

    freq_hz: np.ndarray
    strong_axis_hz: np.ndarray
    eq13_printed_hz: np.ndarray
    factor: float
    thickness_needed_m: float
    modulus_needed_pa: float
    length_needed_m: float


def table_b_implied(params: Testbed, table_b_f1_hz: float) -> TableBImplied:
    """Frequencies Table C implies (eq. 13 of the drive-train paper) and the thickness,
    modulus or length that would reproduce Table B's printed fundamental ``table_b_f1_hz``.

    Parameters
    ----------
    params : Testbed
        Table C's beam.
    table_b_f1_hz : float
        Table B's printed fundamental [Hz].

    Returns
    -------
    TableBImplied
        The frequencies and what each of t, E, l would need to be.
    """
    kl = clamped_free_roots(4)
    L, t, w = params.length, params.thickness, params.depth
    E, rho = params.youngs_modulus, params.density
    weak = kl**2 / L**2 * np.sqrt(E * w * t**3 / 12 / (rho * w * t)) / (2 * np.pi)
    strong = kl**2 / L**2 * np.sqrt(E * t * w**3 / 12 / (rho * w * t)) / (2 * np.pi)
    printed = kl**2 / L**2 * t * np.sqrt(E / rho) / (2 * np.pi)
    factor = float(table_b_f1_hz / weak[0])
    return TableBImplied(freq_hz=weak, strong_axis_hz=strong, eq13_printed_hz=printed,
                         factor=factor, thickness_needed_m=t * factor,
                         modulus_needed_pa=E * factor**2, length_needed_m=L / np.sqrt(factor))


@dataclass(frozen=True)
class TableBReading:
    """One reading of eq. 13 and Table C tried against Table B: a stable ``key``, what was
    read (``description``) and the first four frequencies it gives [Hz]."""

    key: str
    description: str
    freq_hz: np.ndarray


def table_b_readings(params: Testbed) -> tuple[TableBReading, ...]:
    r"""Every reading of eq. 13 and Table C the garbled source allows, tried against Table B
    (drive-train paper, Appendix), each with the four frequencies it gives.

    Eq. 13 prints :math:`\omega_i = \alpha_i^2\sqrt{E I_c/\rho A_c} = \alpha_i^2 t\sqrt{E/\rho}`,
    with the roots listed after eq. 12 as "dimensionless" (they are :math:`\alpha_i l`), and
    Table C prints t = 1/8 in "~ 32 mm". The readings, in order:

    ``clamped_free``
        the physics: :math:`(\alpha_i l)^2/l^2 \cdot t/\sqrt{12}\cdot\sqrt{E/\rho}`, t = 1/8 in;
    ``with_hub``
        the same beam on the hub of the data file (thesis eq. 3.7, :func:`beamlab.modes`);
    ``clamp_only_hub``
        on the clamp alone (Table A's I_hub = 1.329e-3 kg m², without the spindle);
    ``strong_axis``
        bending about the strong axis (I = t w³/12, Table C's printed I_c);
    ``eq13_no_sqrt12``
        eq. 13's last form with α = (αl)/l, t = 1/8 in (the 1/√12 dropped);
    ``eq13_literal``
        eq. 13's last form with the printed dimensionless roots as α (no 1/l², no 1/√12),
        t = 1/8 in;
    ``t32mm_clamped_free``
        the physics with Table C's "~ 32 mm";
    ``t32mm_no_sqrt12``
        eq. 13's last form with α = (αl)/l and t = 32 mm;
    ``eq13_literal_t32mm`` (the one that reproduces Table B, :data:`beamlab.pzt_paper.TABLE_B_READING`)
        eq. 13's last form literally, dimensionless roots, t = 32 mm:
        :math:`(\alpha_i l)^2\,t_{printed}\sqrt{E/\rho}` taken as rad/s;
    ``eq13_literal_t10x``
        the same with t = 10 × 1/8 in = 31.75 mm, the value "~ 32 mm" rounds.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")`` (needs [other] ``thickness_printed_si`` and
        ``clamp_inertia``).

    Returns
    -------
    tuple of TableBReading
        In the order above.

    Raises
    ------
    ValueError
        If ``params`` lacks the drive-train paper's [other] values.
    """
    kl = clamped_free_roots(4)
    L, t, w = params.length, params.thickness, params.depth
    c = np.sqrt(params.youngs_modulus / params.density)       # √(E/ρ) [m/s]
    t32 = other_value(params, "thickness_printed_si")
    to_hz = 1.0 / (2 * np.pi)
    with_hub = modes(params, 4).freq_hz[1:]
    clamp = modes(params.replace(hub_inertia=other_value(params, "clamp_inertia")), 4).freq_hz[1:]
    table = (
        ("clamped_free", "clamped-free, bending across t = 1/8 in (eq. 13 with I = w t^3/12)",
         kl**2 / L**2 * t / np.sqrt(12) * c * to_hz),
        ("with_hub", "the beam on the data file's hub (clamp + spindle), thesis eq. 3.7",
         with_hub),
        ("clamp_only_hub", "the beam on the clamp alone (Table A I_hub, no spindle)", clamp),
        ("strong_axis", "bending about the strong axis (I = t w^3/12, Table C's I_c)",
         kl**2 / L**2 * w / np.sqrt(12) * c * to_hz),
        ("eq13_no_sqrt12", "eq. 13's last form, alpha = (alpha l)/l, t = 1/8 in (no 1/sqrt 12)",
         kl**2 / L**2 * t * c * to_hz),
        ("eq13_literal", "eq. 13's last form literally: dimensionless roots, no 1/l^2, "
         "no 1/sqrt 12, t = 1/8 in", kl**2 * t * c * to_hz),
        ("t32mm_clamped_free", "clamped-free with Table C's '~32 mm'",
         kl**2 / L**2 * t32 / np.sqrt(12) * c * to_hz),
        ("t32mm_no_sqrt12", "eq. 13's last form, alpha = (alpha l)/l, t = 32 mm",
         kl**2 / L**2 * t32 * c * to_hz),
        ("eq13_literal_t32mm", "eq. 13's last form literally with Table C's '~32 mm': dimensionless "
         "roots, no 1/l^2, no 1/sqrt 12", kl**2 * t32 * c * to_hz),
        ("eq13_literal_t10x", "eq. 13's last form literally with t = 10 x 1/8 in = 31.75 mm "
         "(which '~32 mm' rounds)", kl**2 * 10 * t * c * to_hz),
    )
    out = []
    for key, text, f in table:
        f = np.array(f, dtype=float)
        f.setflags(write=False)
        out.append(TableBReading(key, text, f))
    return tuple(out)


# --- the coupled model, eqs 21-27 -----------------------------------------------------------

@dataclass(frozen=True, eq=False)
class PztModel:
    r"""The coupled hub–beam model :math:`J\ddot y + C\dot y + Ky = Fu` (eqs 21–26 of the
    drive-train paper) and its state space (eq. 27) as a named :class:`control.StateSpace`.

    States ``theta, q1..qN, theta_dot, q1_dot..`` (rad, m, rad/s, m/s; q_i = modal tip
    deflection); inputs ``motor`` [V], ``pzt1``, ``pzt2``, ... [V] (one per patch pair) and
    ``tip_force`` [N] (a disturbance at the tip, for Figs 4–7); outputs ``hub_angle`` [rad],
    ``hub_rate``, ``tip_deflection`` w(l) [m], ``tip_angle`` θ + w(l)/(R+l) [rad] and
    ``strain1..3`` at the gauge sites (eqs 14–17, dimensionless).
    """

    params: Testbed
    n_modes: int
    J: np.ndarray
    C: np.ndarray
    K: np.ndarray
    F: np.ndarray
    pzt_ends: tuple[tuple[float, float], ...]
    gauge_positions: tuple[float, ...]
    strain_rows: np.ndarray          # (n_gauges, n_modes): ε = strain_rows @ q
    tip_arm_m: float                 # R_hub + l
    sys: ct.StateSpace = field(repr=False)

    @property
    def n_states(self) -> int:
        """Number of states, 2 (N + 1)."""
        return 2 * (self.n_modes + 1)

    @property
    def pzt_force_n_per_v(self) -> np.ndarray:
        """The PZT columns of F (eq. 26): generalised force on each unit-tip mode q_i per volt
        on each pair, shape (n_modes, n_pairs) [N/V]."""
        return self.F[1:, 1:1 + len(self.pzt_ends)]

    def frequencies_hz(self) -> np.ndarray:
        """Undamped natural frequencies of J ÿ + K y = 0 (eq. 21 without damping and input).

        Returns
        -------
        numpy.ndarray, shape (N + 1,)
            Ascending [Hz]; 0 first (the rigid mode).
        """
        w2 = np.sort(np.linalg.eigvals(np.linalg.solve(self.J, self.K)).real)
        return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)


def _patch_ends(centres, length_m: float, beam_length: float):
    ends = []
    for i, c in enumerate(centres):
        a, b = c - length_m / 2, c + length_m / 2
        if a < -1e-12 or b > beam_length + 1e-12:
            raise ValueError(f"pzt_positions[{i}] = {c!r} m: a {length_m!r} m patch centred "
                             f"there does not fit on the beam [0, {beam_length!r}] m")
        ends.append((max(a, 0.0), min(b, beam_length)))
    return tuple(ends)


@lru_cache(maxsize=16)
def pzt_model(params: Testbed, n_modes: int, *, pzt_positions_m: tuple[float, ...] = (),
              include_motor_inertia: bool = True,
              damping_ratio: float | None = None) -> PztModel:
    """Build the coupled model of eqs 21–27 of the drive-train paper.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")`` (needs its [other] values).
    n_modes : int
        Clamped-free modes N (the paper controls 3 and checks 4 for spill-over:
        :data:`beamlab.pzt_paper.N_MODES`, :data:`beamlab.pzt_paper.SIM_MODES`).
    pzt_positions_m : tuple of float, keyword-only
        Centres of the PZT patch pairs from the clamped end [m], one input each (default
        none; the paper's are Table 2's, :func:`beamlab.pzt_paper.pzt_sites_m`). Each patch
        has the data file's ``pzt_patch_length``.
    include_motor_inertia : bool, keyword-only
        Add the motor rotor to I_tot (a rigid direct drive; the rotor is 3e-4 of the hub).
    damping_ratio : float, optional, keyword-only
        Modal damping of the beam modes (default: the assumed [other] modal_damping_ratio).

    Returns
    -------
    PztModel
        J, C, K, F of eqs 23–26 and the state space of eq. 27.

    Raises
    ------
    ValueError
        For ``n_modes`` not a whole number ≥ 1, a damping ratio outside [0, 1), a PZT patch
        that does not fit on the beam, or a parameter set without the paper's [other] values.

    Notes
    -----
    Hub damping: only Table A's viscous friction v_viscous. Eq. 24 also prints
    k_motor k_EMF, but that product is no damping (N m/A × V s = N m s·Ω: a voltage drive's
    back-EMF damping would be k_motor k_EMF / R_motor = 0.026 N m s), and Tables E–F drive
    the motor through a *current* amplifier (k_amp in A/V), whose current loop cancels the
    back-EMF (0.21 V per rad/s, far inside its supply): the torque is k_motor k_amp V_motor
    whatever the speed. Eq. 24's printed sum would add 9.6 % to the hub damping.
    I_tot = I_hub + ρA[(R+l)³ − R³]/3 (Table C's beam moment about the spindle).
    """
    n = check_count("n_modes", n_modes, minimum=1)
    zeta = other_value(params, "modal_damping_ratio") if damping_ratio is None else damping_ratio
    if not 0 <= zeta < 1:
        raise ValueError(f"damping_ratio = {zeta!r}: must lie in [0, 1)")
    L, rhoA, EI = params.length, params.mass_per_length, params.flexural_rigidity
    R = other_value(params, "hub_radius")
    m = clamped_free_modes(params, n)
    nodes, weights = gauss_legendre(96)
    x = 0.5 * L * (nodes + 1.0)
    wq = 0.5 * L * weights
    psi = m.shape(x)[1:]
    psi2 = m.shape(x, derivative=2)[1:]
    beam_inertia = rhoA * ((R + L) ** 3 - R**3) / 3.0
    hub = params.hub_inertia + (other_value(params, "motor_inertia") if include_motor_inertia
                                else 0)
    J = np.zeros((n + 1, n + 1))
    J[0, 0] = hub + beam_inertia                                      # I_tot, eq. 23
    J[0, 1:] = J[1:, 0] = rhoA * (psi * (R + x)) @ wq                 # flexible momentum
    # Orthogonality (eq. 19) makes the modal blocks diagonal; quadrature leaves ~1e-15 off it.
    J[1:, 1:] = np.diag(rhoA * (psi**2) @ wq)
    K = np.zeros_like(J)
    K[1:, 1:] = np.diag(EI * (psi2**2) @ wq)                          # eq. 25
    C = np.zeros_like(J)
    C[0, 0] = other_value(params, "viscous_friction")                 # eq. 24, see Notes
    omega = np.sqrt(np.diag(K)[1:] / np.diag(J)[1:])                  # eq. 20
    C[1:, 1:] = np.diag(2 * zeta * omega * np.diag(J)[1:])
    ends = (_patch_ends(tuple(float(c) for c in pzt_positions_m),
                        other_value(params, "pzt_patch_length"), L) if len(pzt_positions_m)
            else ())
    F = np.zeros((n + 1, 2 + len(ends)))
    F[0, 0] = params.amp_motor_gain_nm_per_v                           # k_motor k_amp
    if ends:
        k_pzt = other_value(params, "pzt_moment_per_volt")
        for j, (a, b) in enumerate(ends):
            F[1:, 1 + j] = k_pzt * (m.shape([a], derivative=1)[1:, 0] - m.shape([b], derivative=1)[1:, 0])  # eq. 26
    F[0, -1] = R + L                                                  # tip force: its moment
    F[1:, -1] = 1.0                                                   # ψ_i(l) = 1
    gauges = tuple(params.gauge_positions)
    strain_rows = 0.5 * params.thickness * m.shape(np.array(gauges), derivative=2)[1:].T
    Jinv = np.linalg.inv(J)
    nz = n + 1
    A = np.block([[np.zeros((nz, nz)), np.eye(nz)], [-Jinv @ K, -Jinv @ C]])   # eq. 27
    B = np.vstack([np.zeros((nz, F.shape[1])), Jinv @ F])
    Cout = np.zeros((4 + len(gauges), 2 * nz))
    Cout[0, 0] = 1.0
    Cout[1, nz] = 1.0
    Cout[2, 1:nz] = 1.0
    Cout[3, 0] = 1.0
    Cout[3, 1:nz] = 1.0 / (R + L)
    Cout[4:, 1:nz] = strain_rows
    states = (["theta"] + [f"q{i}" for i in range(1, n + 1)] + ["theta_dot"]
              + [f"q{i}_dot" for i in range(1, n + 1)])
    inputs = ["motor"] + [f"pzt{j + 1}" for j in range(len(ends))] + ["tip_force"]
    outputs = (["hub_angle", "hub_rate", "tip_deflection", "tip_angle"]
               + [f"strain{g + 1}" for g in range(len(gauges))])
    sys = ct.ss(A, B, Cout, np.zeros((Cout.shape[0], B.shape[1])), states=states,
                inputs=inputs, outputs=outputs, name=f"rpi_pzt_{n}modes")
    for arr in (J, C, K, F, strain_rows):
        arr.setflags(write=False)
    return PztModel(params=params, n_modes=n, J=J, C=C, K=K, F=F, pzt_ends=ends,
                    gauge_positions=gauges, strain_rows=strain_rows, tip_arm_m=R + L, sys=sys)


# --- LQR (eq. 28) -----------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class LqrDesign:
    """An LQR design on a :class:`PztModel` (eq. 28 of the drive-train paper).

    ``K`` maps the state to the used inputs (``inputs``: motor, or motor and the PZT pairs);
    ``closed_loop`` is A − B K with the tip-force disturbance input kept; ``poles`` its
    eigenvalues; ``freq_hz`` and ``damping_ratio`` of its oscillatory poles (ascending)."""

    model: PztModel
    use_pzt: bool
    Q: np.ndarray
    R: np.ndarray
    K: np.ndarray
    poles: np.ndarray
    closed_loop: ct.StateSpace = field(repr=False)

    @property
    def inputs(self) -> list[str]:
        """The inputs ``K`` drives: ``motor`` and, with the PZTs, ``pzt1``, ``pzt2``, ..."""
        return ["motor"] + ([f"pzt{j + 1}" for j in range(len(self.model.pzt_ends))]
                            if self.use_pzt else [])

    @property
    def freq_hz(self) -> np.ndarray:
        """Natural frequencies of the oscillatory closed-loop poles, ascending [Hz]."""
        p = self.poles[is_complex(self.poles) & (self.poles.imag > 0)]
        return np.sort(np.abs(p)) / (2 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        """Damping ratios of the oscillatory closed-loop poles, in the order of ``freq_hz``."""
        p = self.poles[is_complex(self.poles) & (self.poles.imag > 0)]
        p = p[np.argsort(np.abs(p))]
        return -p.real / np.abs(p)


def lqr_weights(model: PztModel, *, hub_angle_scale_rad: float, modal_scale_m: float,
                motor_v_max: float, pzt_v_max: float, modal_weight: float = 1.0,
                pzt_weight: float = 1.0, use_pzt: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Diagonal Q and R of eq. 28 by Bryson's rule (the paper prints them "pure diagonal").

    Q = diag(1/θ_s², modal_weight/q_s² per mode, 0 per rate); R = diag(1/V_m², and
    pzt_weight/V_p² per PZT pair if ``use_pzt``).

    Parameters
    ----------
    model : PztModel
        The design model.
    hub_angle_scale_rad : float, keyword-only
        θ_s, the acceptable hub angle [rad].
    modal_scale_m : float, keyword-only
        q_s, the acceptable modal tip deflection [m].
    motor_v_max, pzt_v_max : float, keyword-only
        V_m, V_p: the acceptable motor and PZT commands [V].
    modal_weight : float, keyword-only
        Multiplier of the modal entries of Q: > 1 asks for less vibration.
    pzt_weight : float, keyword-only
        Multiplier of the PZT entries of R: > 1 makes PZT volts dearer.
    use_pzt : bool, keyword-only
        Whether R has the PZT inputs (else the motor alone).

    Returns
    -------
    tuple of numpy.ndarray
        ``(Q, R)``, square diagonal.

    Raises
    ------
    ValueError
        If a scale or weight is not a positive number.
    """
    for name, v, unit in (("modal_weight", modal_weight, ""), ("pzt_weight", pzt_weight, ""),
                          ("hub_angle_scale_rad", hub_angle_scale_rad, " rad"),
                          ("modal_scale_m", modal_scale_m, " m"),
                          ("motor_v_max", motor_v_max, " V"), ("pzt_v_max", pzt_v_max, " V")):
        if not np.isfinite(v) or v <= 0:
            raise ValueError(f"{name} = {v!r}{unit}: must be a positive number")
    n = model.n_modes
    q = np.concatenate([[1.0 / hub_angle_scale_rad ** 2],
                        np.full(n, modal_weight / modal_scale_m ** 2), np.zeros(n + 1)])
    r = [1.0 / motor_v_max ** 2]
    if use_pzt:
        r += [pzt_weight / pzt_v_max ** 2] * len(model.pzt_ends)
    return np.diag(q), np.diag(r)


def lqr_design(model: PztModel, Q, R) -> LqrDesign:
    """LQR of eq. 28 by :func:`control.lqr` on the coupled model, with or without the PZTs.

    Parameters
    ----------
    model : PztModel
        The design model.
    Q : array_like, shape (n_states, n_states)
        State weight (e.g. :func:`lqr_weights`).
    R : array_like, shape (m, m)
        Input weight: m = 1 designs on the motor alone, m = 1 + the PZT pairs on all of them.

    Returns
    -------
    LqrDesign
        The gains, the closed loop (tip-force input kept) and its poles.

    Raises
    ------
    ValueError
        If ``R`` is neither 1 × 1 nor square over the motor and every PZT pair.
    """
    Q, R = np.atleast_2d(np.asarray(Q, dtype=float)), np.atleast_2d(np.asarray(R, dtype=float))
    n_in = R.shape[0]
    if R.shape != (n_in, n_in) or n_in not in (1, 1 + len(model.pzt_ends)):
        raise ValueError(f"R has shape {R.shape}: need (1, 1) (motor alone) or "
                         f"({1 + len(model.pzt_ends)}, {1 + len(model.pzt_ends)}) (motor and "
                         "every PZT pair)")
    use_pzt = n_in > 1
    A = model.sys.A
    B = model.sys.B[:, :n_in]
    K, _, poles = ct.lqr(A, B, Q, R)
    K = np.asarray(K)
    Acl = A - B @ K
    cl = ct.ss(Acl, model.sys.B[:, -1:], model.sys.C, np.zeros((model.sys.C.shape[0], 1)),
               states=model.sys.state_labels, inputs=["tip_force"],
               outputs=model.sys.output_labels, name="lqr_closed_loop")
    return LqrDesign(model=model, use_pzt=use_pzt, Q=Q, R=R, K=K, poles=np.asarray(poles),
                     closed_loop=cl)


# --- disturbance responses (Figs 4-7) ---------------------------------------------------------

#: Disturbance shapes :func:`disturbance_signal` makes (those of Figs 4–7 of the paper).
DISTURBANCES = ("step", "sine", "square", "step+sine")


def disturbance_signal(kind: str, t, *, amplitude_n: float, freq_hz: float) -> np.ndarray:
    """A tip-force disturbance [N] like those of Figs 4–7 of the drive-train paper.

    Parameters
    ----------
    kind : {"step", "sine", "square", "step+sine"}
        The shape; ``step+sine`` is Fig. 7's steady load plus a periodic one, each of
        ``amplitude_n``.
    t : array_like
        Sample times [s].
    amplitude_n : float, keyword-only
        Amplitude [N].
    freq_hz : float, keyword-only
        Frequency of the periodic shapes [Hz].

    Returns
    -------
    numpy.ndarray
        The force at ``t`` [N].

    Raises
    ------
    ValueError
        For an unknown ``kind`` or a frequency that is not positive.
    """
    t = np.asarray(t, dtype=float)
    if kind not in DISTURBANCES:
        raise ValueError(f"disturbance = {kind!r}: choose one of {DISTURBANCES}")
    if not np.isfinite(freq_hz) or freq_hz <= 0:
        raise ValueError(f"freq_hz = {freq_hz!r} Hz: must be positive")
    sine = np.sin(2 * np.pi * freq_hz * t)
    return amplitude_n * {"step": np.ones_like(t), "sine": sine,
                          "square": np.where(sine >= 0, 1.0, -1.0),
                          "step+sine": 1.0 + sine}[kind]


def linear_response(design: LqrDesign, disturbance, *, dt_s: float) -> TimeResponse:
    """Simulate the LQR loop from rest under a tip-force ``disturbance`` sampled every ``dt_s``
    (zero-order hold, exact discretisation of eq. 27 closed by ``design``).

    The response is the discrete convolution of the disturbance with the loop's pulse
    response C Φᵏ Γ, formed from the eigen-decomposition of Φ
    (:func:`beamlab.linsys.discrete_forced_response`): a few matrix products instead of a
    time-step loop, so a slider can redesign and re-simulate within its budget.

    Parameters
    ----------
    design : LqrDesign
        The closed loop.
    disturbance : array_like, shape (n,)
        The tip force at the sample times [N] (e.g. :func:`disturbance_signal`).
    dt_s : float, keyword-only
        The sample interval [s].

    Returns
    -------
    beamlab.responses.TimeResponse
        Signals ``tip_m`` (w(l) = Σ q_i), ``strain1`` (at the first gauge), ``motor_v`` and,
        with the PZTs, ``pzt_v`` (shape (n_pairs, n)) = −K x; ``states`` the closed-loop
        state; ``info`` ``use_pzt``.

    Raises
    ------
    ValueError
        If ``disturbance`` is not a 1-D array of at least two samples or ``dt_s`` is not
        positive.
    """
    d = np.asarray(disturbance, dtype=float)
    if d.ndim != 1 or d.size < 2:
        raise ValueError(f"disturbance: need a 1-D array of ≥ 2 samples, got shape {d.shape}")
    if not np.isfinite(dt_s) or dt_s <= 0:
        raise ValueError(f"dt_s = {dt_s!r} s: must be positive")
    A = np.asarray(design.closed_loop.A)
    b = np.asarray(design.closed_loop.B)[:, 0]
    n = A.shape[0]
    Phi, Gam = zoh(A, b, dt_s)
    nm = design.model.n_modes
    n_out = 2 + design.K.shape[0]
    C = np.zeros((n_out + n, n))
    C[0, 1:nm + 1] = 1.0                                   # tip deflection w(l) = Σ q_i
    C[1, 1:nm + 1] = design.model.strain_rows[0]           # strain at x_1
    C[2:n_out] = -design.K                                 # the commands u = −K x
    C[n_out:] = np.eye(n)                                  # the state
    y = discrete_forced_response(Phi, Gam, C, d)
    signals = {"tip_m": y[:, 0], "strain1": y[:, 1], "motor_v": y[:, 2]}
    if design.use_pzt:
        signals["pzt_v"] = y[:, 3:n_out].T
    return TimeResponse(np.arange(d.size) * dt_s, signals, states=y[:, n_out:],
                        info={"use_pzt": design.use_pzt})
