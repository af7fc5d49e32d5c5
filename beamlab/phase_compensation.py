r"""Phase compensation by departure angles (fibre report, Appendix A and sec. 4.1).

For a negative-feedback loop :math:`L(s) = k\,C(s)P(s)` the root locus leaves a pole
:math:`p_i` at the **departure angle**

.. math:: \phi_i = 180° + \sum_j \angle(p_i - z_j) - \sum_{j \ne i} \angle(p_i - p_j)

(App. A eq. 2 solved for the angle at the pole; :math:`0°` instead of :math:`180°` for
:math:`k < 0`). Damping is added fastest when a lightly damped pole leaves at 180°, straight
into the left half plane. A compensator :math:`C(s)` changes :math:`\phi_i` by the angles its
zeros and poles make at :math:`p_i` (eq. 3), approximately its phase :math:`\arg C(j\omega_i)`
at the pole's frequency (eq. 4). The procedure (App. A, steps 1–5): departure angles
(:func:`departure_angles`); desired ones, usually 180°; the phase the compensator must add,
:math:`\phi_{di} - \phi_i` (:func:`required_phase`); a compensator with about that phase
(:func:`compensator_phase`); a gain from the root locus (:func:`root_locus`).

Every angle here is computed directly from the poles and zeros (numpy/python-control), never
read off a plot. :func:`report_tf` builds the report's printed transfer functions (eqs 5, 7,
8, 9, 10, 50) factor by factor from ``data/published/vt_fiber1989_transfer_functions.csv``,
or a re-reading of one (:data:`READINGS`: eq. 9 with 33 rad/s for the printed 3.3).

Readings of Appendix A tried by the ledger (issue 10): eq. 9's second pair at 33 rad/s
(:data:`READINGS`), and eq. 5 with a proof-mass actuator's pole pair in the denominator
(:class:`ActuatorPair`, :func:`fit_cofs_actuator`, :func:`cofs_actuator_scan`): the pair is
fitted to the two printed angles, so what it reproduces is plausibility, not proof. Where a
printed number depends on a gain the report does not print, :func:`damping_scan` and
:func:`velocity_gain_scan` give its range over the gains.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import control as ct
import numpy as np

from . import published
from .linsys import RootLocus, is_complex, track_branches
from .params import Testbed, check_count, check_value

__all__ = ["report_factors", "report_tf", "report_compensator", "wrap_deg", "READINGS",
           "DepartureAngles", "departure_angles", "required_phase", "compensator_phase",
           "ActuatorPair", "cofs_factors", "actuator_angle_deg", "cofs_departures",
           "fit_cofs_actuator", "CofsActuatorScan", "cofs_actuator_scan",
           "root_locus", "damping_ratio", "loop_system", "report_gains",
           "infer_report_gains", "VELOCITY_GAINS_V_S_RAD", "VelocityGainScan",
           "velocity_gain_scan", "stability_limit", "DAMPING_READINGS", "DampingScan",
           "damping_scan", "report_damping_scan", "slewing_beam_damping_scan",
           "ReportDesign", "report_design", "fibre_compensated_poles", "DAMPED_LIMIT"]

#: Poles with damping ratio below this are "lightly damped" (App. A: "poles close to the jω
#: axis"); the departure-angle argument (eq. 4) is made for them.
DAMPED_LIMIT = 0.3


def wrap_deg(angle_deg) -> np.ndarray:
    """An angle in degrees wrapped to (−180°, 180°]."""
    a = np.asarray(angle_deg, dtype=float)
    return 180.0 - np.mod(180.0 - a, 360.0)


# --- the printed transfer functions -----------------------------------------------------------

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
    """The printed transfer function of ``equation`` (or its ``reading``, see
    :func:`report_factors`) as a ``control.TransferFunction``."""
    k, z, p = report_factors(equation, reading=reading)
    num = k * np.real_if_close(np.poly(z)) if z.size else np.array([k])
    den = np.real_if_close(np.poly(p)) if p.size else np.array([1.0])
    names = {5: "P_cofs", 7: "C_lag", 8: "C_lead", 9: "P_slew", 10: "C_slew", 50: "G"}
    return ct.tf(np.real(num), np.real(den), name=names.get(equation, f"eq{equation}"))


def report_compensator() -> ct.TransferFunction:
    """G(s) = (s + 2)/((s + 7)(s + 30)), eq. 50 of the fibre report."""
    return report_tf(50)


# --- departure angles -------------------------------------------------------------------------

def _poles_zeros(loop):
    """(zeros, poles, sign of the high-frequency gain) of a SISO loop.

    The sign matters: L(s) = K Π(s − z)/Π(s − p), and a negative K turns every departure
    angle by 180°. For a state space K is the first non-zero Markov parameter
    (D, CB, CAB, …); a (zeros, poles) tuple is taken with K > 0.
    """
    if isinstance(loop, tuple):
        z, p = (np.atleast_1d(np.asarray(v, dtype=complex)) for v in loop)
        return z, p, 1.0
    if isinstance(loop, ct.TransferFunction):
        num = np.atleast_1d(np.asarray(loop.num[0][0], float))
        den = np.atleast_1d(np.asarray(loop.den[0][0], float))
        if num.size > den.size or loop.ninputs != 1 or loop.noutputs != 1:
            nz = np.trim_zeros(num, "f")
            return (np.roots(nz).astype(complex), np.roots(den).astype(complex),
                    float(np.sign(nz[0] / den[0])))
        loop = ct.ss(loop)
    if isinstance(loop, ct.StateSpace):
        if loop.ninputs != 1 or loop.noutputs != 1:
            raise ValueError(f"loop has {loop.ninputs} inputs and {loop.noutputs} outputs: "
                             "a departure angle needs a SISO loop")
        A, B, C, D = (np.asarray(m, float) for m in (loop.A, loop.B, loop.C, loop.D))
        z = np.asarray(ct.zeros(loop), dtype=complex)
        p = np.linalg.eigvals(A)
        r = len(p) - len(z)                     # relative degree
        K = float(D[0, 0]) if r == 0 else float((C @ np.linalg.matrix_power(A, r - 1) @ B)[0, 0])
        if K == 0.0:
            raise ValueError("the loop's high-frequency gain is zero: cannot fix its sign")
        return z, p, float(np.sign(K))
    raise ValueError(f"loop = {type(loop).__name__}: pass a SISO control system or a "
                     "(zeros, poles) tuple")


@dataclass(frozen=True, eq=False)
class DepartureAngles:
    """Departure angles of the lightly damped poles (upper half plane), by frequency.

    ``poles`` the poles p_i (Im > 0), ``angle_deg`` φ_i in (−180°, 180°], ``gain_sign`` the
    sign of k they are for; ``freq_rad_s`` Im p_i and ``damping`` −Re p_i/|p_i|.
    """

    poles: np.ndarray
    angle_deg: np.ndarray
    gain_sign: int

    @property
    def freq_rad_s(self) -> np.ndarray:
        return self.poles.imag

    @property
    def damping(self) -> np.ndarray:
        return damping_ratio(self.poles)


def departure_angles(loop, gain_sign: int = 1, max_damping: float = DAMPED_LIMIT
                     ) -> DepartureAngles:
    r"""φ_i of every complex pole of ``loop`` with damping below ``max_damping`` (App. A,
    eq. 2 of the fibre report; step 1 of its procedure).

    :math:`\phi_i = 180° + \sum_j\angle(p_i - z_j) - \sum_{j\ne i}\angle(p_i - p_j)` for
    ``gain_sign = +1`` (negative feedback, k > 0) and a loop whose high-frequency gain is
    positive, :math:`0° + …` if one of the two is negative. A zero cancelling
    the pole exactly is skipped (no locus leaves it). Angles wrapped to (−180°, 180°].

    Parameters
    ----------
    loop : control.StateSpace, control.TransferFunction or (zeros, poles)
        The SISO open loop C(s)P(s) (any gain; only the sign of k matters).
    gain_sign : {1, -1}
    max_damping : float
        Keep poles with ζ below this (default :data:`DAMPED_LIMIT`).
    """
    if gain_sign not in (1, -1):
        raise ValueError(f"gain_sign = {gain_sign!r}: must be +1 or -1")
    z, p, k_sign = _poles_zeros(loop)
    upper = np.nonzero(is_complex(p) & (p.imag > 0)
                       & (damping_ratio(p) < max_damping))[0]
    upper = upper[np.argsort(p[upper].imag)]
    angles = []
    for i in upper:
        pi = p[i]
        others = np.delete(p, i)
        scale = max(1.0, abs(pi))
        zs = z[np.abs(z - pi) > 1e-9 * scale]
        others = others[np.abs(others - pi) > 1e-9 * scale]
        a = (180.0 if gain_sign * k_sign > 0 else 0.0) + np.degrees(
            np.sum(np.angle(pi - zs)) - np.sum(np.angle(pi - others)))
        angles.append(float(wrap_deg(a)))
    return DepartureAngles(poles=p[upper].copy(), angle_deg=np.array(angles),
                           gain_sign=int(gain_sign))


def required_phase(departure_deg, desired_deg=180.0) -> np.ndarray:
    """φ_di − φ_i wrapped to (−180°, 180°] (App. A eq. 6, step 3): the phase a compensator
    must add at each pole; negative = lag. Eq. 6: 180 − (−14) = 194 ≡ −166°."""
    return wrap_deg(np.asarray(desired_deg, float) - np.asarray(departure_deg, float))


def compensator_phase(C, omega_rad_s) -> np.ndarray:
    """arg C(jω) [deg] at the given frequencies [rad/s] (App. A eq. 4), wrapped to
    (−180°, 180°]; evaluated directly, ``C(1j ω)``."""
    w = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    if np.any(~np.isfinite(w)):
        raise ValueError("omega_rad_s must be finite (rad/s)")
    if isinstance(C, tuple):
        k, z, p = C
        s = 1j * w[:, None]
        h = k * np.prod(s - np.asarray(z)[None, :], axis=1) / np.prod(
            s - np.asarray(p)[None, :], axis=1)
    else:
        h = np.asarray(C(1j * w)).reshape(-1)
    return wrap_deg(np.degrees(np.angle(h)))


def damping_ratio(poles) -> np.ndarray:
    """ζ = −Re s/|s| of each pole (1 for a stable real pole, NaN at s = 0)."""
    s = np.asarray(poles, dtype=complex)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.abs(s) > 0, -s.real / np.abs(s), np.nan)


# --- App. A Example 1 read with a proof-mass actuator's pole pair ------------------------------

@dataclass(frozen=True)
class ActuatorPair:
    """A proof-mass actuator's pole pair, s² + 2ζ_a ω_a s + ω_a² (ω_a [rad/s], ζ_a).

    A proof mass m driven by a force relative to the structure puts F = m s²/(s² + 2ζ_a ω_a s +
    ω_a²) times the command on the structure; with a rate output this is the s³ of App. A
    eq. 5, and the denominator the printed eq. 5 lacks (which is why, printed, it is improper).
    """

    omega_rad_s: float
    damping: float

    def __post_init__(self) -> None:
        check_value("omega_rad_s", self.omega_rad_s, "positive", "rad/s")
        check_value("damping", self.damping, "fraction", "1")
        if not 0.0 < self.damping < 1.0:
            raise ValueError(f"damping = {self.damping!r}: an actuator pair needs 0 < zeta < 1")

    @property
    def poles(self) -> np.ndarray:
        """The pair −ζω ± jω√(1 − ζ²) [1/s]."""
        w, z = self.omega_rad_s, self.damping
        p = complex(-z * w, w * np.sqrt(1.0 - z * z))
        return np.array([p, p.conjugate()])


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


def actuator_angle_deg(poles, omega_rad_s, damping) -> np.ndarray:
    r"""∠(p_i − p_a) + ∠(p_i − p̄_a) [deg] of an actuator pair (ω_a, ζ_a) at each pole p_i.

    The pair takes this angle from each departure angle (App. A eq. 2).

    Parameters
    ----------
    poles : array of complex
        The poles p_i [1/s].
    omega_rad_s, damping : float or array
        The pair's natural frequency [rad/s] and damping ratio, broadcast together.

    Returns
    -------
    numpy.ndarray
        Shape ``broadcast(omega_rad_s, damping).shape + (len(poles),)``, in degrees.

    Raises
    ------
    ValueError
        For a non-positive frequency or a damping ratio outside (0, 1).
    """
    w = np.asarray(omega_rad_s, float)[..., None]
    z = np.asarray(damping, float)[..., None]
    if np.any(~(w > 0)) or np.any(~((z > 0) & (z < 1))):
        raise ValueError("omega_rad_s must be positive (rad/s) and 0 < damping < 1")
    pa = -z * w + 1j * w * np.sqrt(1.0 - z * z)
    pi = np.atleast_1d(np.asarray(poles, complex))
    return np.degrees(np.angle(pi - pa) + np.angle(pi - np.conj(pa)))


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
        For another compensator, or an actuator pair out of range.
    """
    k, z, p = report_factors(5)
    if compensator is not None:
        if compensator not in (7, 8):
            raise ValueError(f"compensator = {compensator!r}: 7 (C_lag), 8 (C_lead) or None")
        kc, zc, pc_ = report_factors(compensator)
        z, p, k = np.r_[z, zc], np.r_[p, pc_], k * kc
    d = departure_angles((z, p), 1 if k > 0 else -1)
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
    if phi_deg is None:
        rows = published.load("vt_fiber1989_appA_departure_angles").rows
        phi_deg = [float(r["phi_deg"]) for r in rows if r["example"] == "cofs1_mast"][:2]
    target = np.asarray(phi_deg, float)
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
        ``near_deg`` (so that a range across ±180° stays one interval)."""
        a = {"departure": self.departure_deg, "lag": self.lag_deg, "lead": self.lead_deg}[which]
        v = near_deg + wrap_deg(a[:, mode - 1] - near_deg)
        return float(v.min()), float(v.max())


@lru_cache(maxsize=8)
def cofs_actuator_scan(tolerance_deg: float = 5.0, *, n_omega: int = 400, n_damping: int = 197
                       ) -> CofsActuatorScan:
    """Every actuator pair on a grid (ω_a 0.2–30 rad/s geometric, ζ_a 0.01–0.99) whose φ_1, φ_2
    lie within ``tolerance_deg`` of the printed −14°, −145° (App. A Example 1).

    Parameters
    ----------
    tolerance_deg : float
        Largest |φ − printed| [deg] accepted for modes 1 and 2 (the ledger's 5°).
    n_omega, n_damping : int, keyword-only
        Grid points in ω_a and ζ_a.

    Returns
    -------
    CofsActuatorScan

    Raises
    ------
    ValueError
        For a non-positive tolerance.
    """
    check_value("tolerance_deg", tolerance_deg, "positive", "deg")
    rows = published.load("vt_fiber1989_appA_departure_angles").rows
    target = np.array([float(r["phi_deg"]) for r in rows if r["example"] == "cofs1_mast"][:2])
    w, z = np.meshgrid(np.geomspace(0.2, 30.0, n_omega), np.linspace(0.01, 0.99, n_damping))
    w, z = w.ravel(), z.ravel()
    dep = cofs_departures(w, z)
    ok = np.all(np.abs(wrap_deg(dep[:, :2] - target)) <= tolerance_deg, axis=1)
    w, z = w[ok], z[ok]
    return CofsActuatorScan(float(tolerance_deg), w, z, dep[ok], cofs_departures(w, z, compensator=7),
                            cofs_departures(w, z, compensator=8))


# --- root locus -------------------------------------------------------------------------------

def root_locus(loop, gains) -> RootLocus:
    r"""The negative-feedback root locus 1 + k L(s) = 0 for each gain k, branches tracked by
    nearest-neighbour assignment (:func:`beamlab.linsys.track_branches`, as
    :func:`beamlab.pd.pd_root_locus`).

    A state space (or a proper transfer function) gives eig(A − k B (1 + kD)^{-1} C), one
    batched ``numpy.linalg.eigvals``. An improper transfer function (App. A eq. 5 as printed
    has a numerator of degree 9 over a denominator of degree 8) has no state space; then the
    roots of den(s) + k num(s) are taken, and every gain must be non-zero (at k = 0 a branch
    comes in from infinity).

    Parameters
    ----------
    loop : control.StateSpace or control.TransferFunction
        The SISO loop L(s).
    gains : array_like, shape (k,)
        The loop gains k, finite; negative for positive feedback.

    Returns
    -------
    beamlab.linsys.RootLocus
        Along ``k`` (also read as ``.gains``); ``poles[i, j]`` is branch j at gain i, tracked
        so each column is continuous; ``open_loop_poles[j]`` the open-loop pole branch j
        leaves from (the poles of L; ``inf`` for a branch of an improper loop, which comes in
        from infinity).

    Raises
    ------
    ValueError
        If ``gains`` is not a 1-D array of finite numbers, the loop is not SISO, an improper
        loop's gains include 0, or 1 + kD = 0 for some gain.
    """
    k = np.atleast_1d(np.asarray(gains, dtype=float))
    if k.ndim != 1 or np.any(~np.isfinite(k)):
        raise ValueError("gains must be a 1-D array of finite numbers")
    if isinstance(loop, ct.TransferFunction):
        if loop.ninputs != 1 or loop.noutputs != 1:
            raise ValueError(f"loop has {loop.ninputs} inputs and {loop.noutputs} outputs: "
                             "the root locus needs a SISO loop")
        num = np.atleast_1d(np.asarray(loop.num[0][0], float))
        den = np.atleast_1d(np.asarray(loop.den[0][0], float))
        if num.size > den.size:
            if np.any(k == 0):
                raise ValueError("gains include 0, where an improper loop's locus has fewer "
                                 "branches: start at a small non-zero gain")
            width = num.size
            num_p, den_p = num, np.concatenate([np.zeros(width - den.size), den])
            ev = np.array([np.roots(den_p + kk * num_p) for kk in k])
            tracked = track_branches(ev, ev[0])
            # the poles of L go to the branches nearest them at the smallest gain; the others
            # come in from infinity
            from scipy.optimize import linear_sum_assignment
            near = tracked[int(np.argmin(np.abs(k)))]
            ol = np.roots(den).astype(complex)
            start = np.full(tracked.shape[1], complex(np.inf, 0.0))
            _, cols = linear_sum_assignment(np.abs(ol[:, None] - near[None, :]))
            start[cols] = ol
            return RootLocus(parameter=k, poles=tracked, open_loop_poles=start)
        loop = ct.ss(loop)
    if not isinstance(loop, ct.StateSpace):
        raise ValueError(f"loop = {type(loop).__name__}: pass a SISO control system")
    if loop.ninputs != 1 or loop.noutputs != 1:
        raise ValueError(f"loop has {loop.ninputs} inputs and {loop.noutputs} outputs: "
                         "the root locus needs a SISO loop")
    A, B, C, D = (np.asarray(m, float) for m in (loop.A, loop.B, loop.C, loop.D))
    d = float(D[0, 0])
    if np.any(np.isclose(1 + k * d, 0.0)):
        raise ValueError(f"gain {float(-1 / d)!r}: 1 + k D = 0, the loop is not well posed")
    kk = (k / (1 + k * d))[:, None, None]
    mats = A[None] - kk * (B @ C)[None]
    ev = np.linalg.eigvals(mats)
    open_loop = np.linalg.eigvals(A)
    start = open_loop if k[0] == 0 else ev[0]
    tracked = track_branches(ev, start)
    if k[0] != 0:          # the open-loop poles in the order of the branches they start
        open_loop = track_branches(open_loop[None, :], tracked[0])[0]
    return RootLocus(parameter=k, poles=tracked, open_loop_poles=open_loop)


# --- the fibre testbed's design (sec. 4.1) ----------------------------------------------------

def report_gains(params: Testbed) -> tuple[float, float, float]:
    """(k_p [V/rad], k_v [V s/rad], k [V s/rad]) as inferred once and recorded in
    ``data/vt_fiber1989.toml`` [other] (see :func:`infer_report_gains`).

    The fibre-loop gain k multiplies eq. 50's G(s) = (s + 2)/((s + 7)(s + 30)) as printed,
    which has the dimension 1/s (it falls as 1/s at high frequency), so k carries a second:
    v [V] = −k [V s/rad] · G(s) [1/s] · y′(l) [rad].
    """
    o = params.other
    keys = ("position_gain", "velocity_gain", "fibre_loop_gain")
    missing = [k for k in keys if k not in o]
    if missing:
        raise ValueError(f"testbed {params.name!r} has no {', '.join(missing)} in [other]")
    return tuple(float(o[k].value) for k in keys)


def loop_system(params: Testbed, n_modes: int, kp_v_rad: float, kv_v_s_rad: float,
                compensator=None) -> ct.StateSpace:
    """The SISO loop from the compensator's voltage v to the (compensated) fibre signal, with
    the position and velocity loops closed: P_v→fibre(s), times G(s) if given (sec. 4.1)."""
    from .fibre import fibre_plant, pd_loop
    cl = pd_loop(fibre_plant(params, n_modes), kp_v_rad, kv_v_s_rad)
    sys = ct.ss(cl.A, cl.B[:, 1:2], cl.C[list(cl.output_labels).index("fibre"):][:1],
                0, states=list(cl.state_labels), inputs=["v"], outputs=["fibre"],
                name="P_fibre")
    if compensator is None:
        return sys
    return ct.series(ct.ss(compensator), sys)


def fibre_compensated_poles(params: Testbed, n_modes: int, kp_v_rad: float, kv_v_s_rad: float,
                            loop_gain: float, compensator=None) -> np.ndarray:
    """Closed-loop poles with the fibre loop v = −k G(s) fibre closed (sorted by |Im|)."""
    G = report_compensator() if compensator is None else compensator
    loop = loop_system(params, n_modes, kp_v_rad, kv_v_s_rad, G)
    A, B, C = (np.asarray(m, float) for m in (loop.A, loop.B, loop.C))
    ev = np.linalg.eigvals(A - loop_gain * B @ C)
    return ev[np.argsort(np.abs(ev.imag) + 1e-12 * np.abs(ev))]


def _mode_poles(ev: np.ndarray, n: int) -> np.ndarray:
    """The n lowest-frequency lightly damped upper-half-plane poles, by frequency."""
    up = ev[is_complex(ev) & (ev.imag > 0) & (damping_ratio(ev) < DAMPED_LIMIT)]
    up = up[np.argsort(up.imag)]
    if up.size < n:
        raise ValueError(f"only {up.size} lightly damped pole pairs, {n} wanted")
    return up[:n]


def _uncompensated_poles(params, n_modes, kp, kv):
    """The two lowest lightly damped poles with the position and velocity loops closed."""
    return _mode_poles(np.linalg.eigvals(np.asarray(loop_system(params, n_modes, kp, kv).A)), 2)


def _fibre_sign(params, n_modes, kp, kv):
    """The fibre-loop sign for which mode 1 needs added phase (lead), as the report's does."""
    d = departure_angles(loop_system(params, n_modes, kp, kv), +1)
    return 1 if required_phase(d.angle_deg[0]) > 0 else -1


def _required_deg(params, n_modes, kp, kv):
    """Phase to add at each lightly damped pole for 180°, for the sign of :func:`_fibre_sign`."""
    d = departure_angles(loop_system(params, n_modes, kp, kv), _fibre_sign(params, n_modes, kp, kv))
    return required_phase(d.angle_deg)


def _kp_for_first_pole(params, n_modes, kv, first_pole_rad_s):
    """k_p [V/rad] that puts the first lightly damped pair at Im s = first_pole_rad_s."""
    from scipy.optimize import brentq
    return brentq(lambda kp: _uncompensated_poles(params, n_modes, kp, kv)[0].imag
                  - first_pole_rad_s, 30.0, 1000.0, xtol=1e-10)


#: Velocity gains [V s/rad] scanned by :func:`velocity_gain_scan` (the bracket the inference
#: of k_v searches, 0.05–8 V s/rad, and the recorded value).
VELOCITY_GAINS_V_S_RAD = tuple(float(v) for v in np.geomspace(0.05, 8.0, 15))


@dataclass(frozen=True, eq=False)
class VelocityGainScan:
    """The uncompensated design over velocity gains, each with the k_p that keeps the first
    pole at ``first_pole_rad_s``: ``kv`` [V s/rad], ``kp`` [V/rad], ``second_pole_rad_s``
    (Im s of the second lightly damped pair) and ``required_deg`` (n, 2), the phase to add at
    the first two pairs for 180° departures."""

    first_pole_rad_s: float
    kv: np.ndarray
    kp: np.ndarray
    second_pole_rad_s: np.ndarray
    required_deg: np.ndarray


@lru_cache(maxsize=8)
def velocity_gain_scan(params: Testbed, n_modes: int = 3, first_pole_rad_s: float = 5.0,
                       kv_v_s_rad: tuple[float, ...] = VELOCITY_GAINS_V_S_RAD
                       ) -> VelocityGainScan:
    """The second pole's frequency and the phases to add, over the velocity gains (sec. 4.1).

    The report prints neither k_p nor k_v; the workbook fixes k_p by the first pole's 5 rad/s
    and k_v by the −45° (:func:`infer_report_gains`). Scanning k_v (with k_p re-solved for
    5 rad/s) gives the range of what the other two printed numbers (31 rad/s, 60°) could be.

    Parameters
    ----------
    params : Testbed
    n_modes : int
    first_pole_rad_s : float
        Im s of the first lightly damped pair [rad/s] that fixes k_p.
    kv_v_s_rad : tuple of float
        The velocity gains [V s/rad]; the recorded one is added.

    Returns
    -------
    VelocityGainScan

    Raises
    ------
    ValueError
        For a non-positive velocity gain.
    """
    kv_rec = report_gains(params)[1]
    kvs = np.unique(np.r_[[check_value("kv_v_s_rad", float(v), "positive", "V s/rad")
                           for v in kv_v_s_rad], kv_rec])
    kps, w2, req = [], [], []
    for kv in kvs:
        kp = _kp_for_first_pole(params, n_modes, kv, first_pole_rad_s)
        kps.append(kp)
        w2.append(_uncompensated_poles(params, n_modes, kp, kv)[1].imag)
        req.append(_required_deg(params, n_modes, kp, kv)[:2])
    return VelocityGainScan(float(first_pole_rad_s), kvs, np.array(kps), np.array(w2),
                            np.array(req))


def infer_report_gains(params: Testbed, n_modes: int = 3,
                       first_pole_rad_s: float = 5.0, second_phase_deg: float = -45.0,
                       k_max: float = 3000.0,
                       ) -> tuple[float, float, float]:
    r"""The three gains the report does not print, each from one statement it does (sec. 4.1).

    1. k_p and k_v: the uncompensated system's dominant poles are those of the phase targets,
       "add about 60° of phase at 5 rad/s and about −45° at 31 rad/s". k_p puts the first
       lightly damped pair at Im s = ``first_pole_rad_s`` (5 rad/s), k_v makes the phase
       required at the second pair equal ``second_phase_deg`` (−45°); both solved together
       (for k_v > 0; the fibre-loop sign is the one for which the first pole needs lead, as the
       report's does). The other two printed numbers (60°, 31 rad/s) depend on k_v, which is
       not printed: :func:`velocity_gain_scan` gives their range.
    2. k: the fibre-loop gain (eq. 50's G(s)) at which mode 1's damping ratio is largest on
       the design model: a rule, using no published number; the damping changes the
       report states (16 %, 28 %, the six-mode remarks) depend on k, which is not printed, so
       :func:`report_damping_scan` gives their range over every stable gain. (Read as
       16 % of itself, mode 1's increase would fix k ≈ 120 V s/rad, at which the fibre loop
       barely changes the slews of Figs 11–12 that the report says "settle out much faster";
       read as 16 percentage points, no stable gain reaches it.)

    Returns (k_p [V/rad], k_v [V s/rad], k [V s/rad]).
    """
    from scipy.optimize import brentq, minimize_scalar

    def poles(kp, kv):
        return _uncompensated_poles(params, n_modes, kp, kv)

    def sign_for(kp, kv):
        return _fibre_sign(params, n_modes, kp, kv)

    def required_second(kp, kv):
        return float(_required_deg(params, n_modes, kp, kv)[1])

    def kp_for(kv):
        return _kp_for_first_pole(params, n_modes, kv, first_pole_rad_s)

    kv = brentq(lambda kv: required_second(kp_for(kv), kv) - second_phase_deg, 0.05, 8.0,
                xtol=1e-10)
    kp = kp_for(kv)
    s = sign_for(kp, kv)

    def zeta1(k):
        return damping_ratio(_mode_poles(
            fibre_compensated_poles(params, n_modes, kp, kv, s * k), 1))[0]

    # k: the gain at which mode 1's branch is most damped. Along the locus its damping ratio
    # rises, peaks, then falls to zero where the branch crosses into the right half plane;
    # the branch is followed on a grid (tracked), and the peak polished.
    G = report_compensator()
    loop = loop_system(params, n_modes, kp, kv, G)
    gains = np.linspace(0.0, k_max, 1501) * s
    rl = root_locus(loop, gains)
    start = rl.poles[0]
    j = int(np.argmin(np.where(start.imag > 0, np.abs(start - poles(kp, kv)[0]), np.inf)))
    z = damping_ratio(rl.poles[:, j])
    i = int(np.argmax(np.where(np.max(rl.poles.real, axis=1) < 0, z, -np.inf)))
    if i in (0, gains.size - 1):
        raise ValueError(f"mode 1's damping has no interior maximum for |k| up to {k_max} "
                         "V s/rad")
    res = minimize_scalar(lambda k: -zeta1(k), bounds=(abs(gains[i - 1]), abs(gains[i + 1])),
                          method="bounded", options={"xatol": 1e-9})
    return float(kp), float(kv), float(s * res.x)


# --- damping along the locus, over the stable gains --------------------------------------------

def _as_state_space(loop) -> ct.StateSpace:
    if isinstance(loop, ct.TransferFunction):
        loop = ct.ss(loop)
    if not isinstance(loop, ct.StateSpace) or loop.ninputs != 1 or loop.noutputs != 1:
        raise ValueError(f"loop = {type(loop).__name__}: pass a proper SISO control system")
    return loop


def stability_limit(loop, *, gain_sign: int = 1, k_max: float = 1e6) -> float:
    """The smallest gain |k| at which 1 + k L(s) = 0 (k of sign ``gain_sign``) has a root with
    Re s ≥ 0: a log scan over (k_max·1e-9, k_max], then bisection to 1e-9 relative.

    Parameters
    ----------
    loop : control.StateSpace or control.TransferFunction
        The proper SISO open loop.
    gain_sign : {1, -1}, keyword-only
    k_max : float, keyword-only
        Largest |k| searched (in the loop gain's unit).

    Returns
    -------
    float
        The limit, or ``inf`` if the loop is stable for every gain up to ``k_max``.

    Raises
    ------
    ValueError
        If the open loop (k = 0) is not stable, or for a bad ``gain_sign`` or ``k_max``.
    """
    if gain_sign not in (1, -1):
        raise ValueError(f"gain_sign = {gain_sign!r}: must be +1 or -1")
    check_value("k_max", k_max, "positive", "")
    ss = _as_state_space(loop)
    A, B, C, D = (np.asarray(m, float) for m in (ss.A, ss.B, ss.C, ss.D))
    if np.max(np.linalg.eigvals(A).real) >= 0:
        raise ValueError("the open loop is not stable: no stable gain range from k = 0")

    def unstable(k):
        kk = gain_sign * k / (1 + gain_sign * k * D[0, 0])
        return np.max(np.linalg.eigvals(A - kk * B @ C).real) >= 0

    grid = np.geomspace(k_max * 1e-9, k_max, 361)
    bad = np.nonzero([unstable(k) for k in grid])[0]
    if bad.size == 0:
        return math.inf
    j = int(bad[0])
    lo, hi = (0.0 if j == 0 else grid[j - 1]), grid[j]
    while hi - lo > 1e-9 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if unstable(mid) else (mid, hi)
    return float(lo)


#: The two readings of a printed "increase of 16 % in damping".
DAMPING_READINGS = ("points", "relative")


@dataclass(frozen=True, eq=False)
class DampingScan:
    """Damping ratios of tracked lightly damped modes along the locus 1 + k L(s) = 0 for
    every stable gain: ``gains`` from 0 to just below ``stability_limit`` (|k|, of sign
    ``gain_sign``), ``zeta[i, m]`` mode m+1's damping ratio at gains[i] (branch tracked from
    the uncompensated pole)."""

    gains: np.ndarray
    zeta: np.ndarray
    stability_limit: float
    gain_sign: int

    @property
    def zeta_uncompensated(self) -> np.ndarray:
        return self.zeta[0]

    def change(self, reading: str) -> np.ndarray:
        """Each mode's damping change [%] at each gain: ``"points"`` 100 (ζ − ζ_u) or
        ``"relative"`` 100 (ζ/ζ_u − 1), the two readings of "an increase of 16 % in damping"."""
        if reading == "points":
            return 100.0 * (self.zeta - self.zeta[0])
        if reading == "relative":
            return 100.0 * (self.zeta / self.zeta[0] - 1.0)
        raise ValueError(f"reading = {reading!r}: one of {DAMPING_READINGS}")

    def change_range(self, mode: int, reading: str) -> tuple[float, float]:
        """(lo, hi) of one mode's change [%] over the stable gains (k = 0 included)."""
        c = self.change(reading)[:, mode - 1]
        return float(c.min()), float(c.max())

    def ratio(self, reading: str, modes: tuple[int, int] = (1, 2)) -> np.ndarray:
        """change(mode b)/change(mode a) at each gain where both modes gain damping (NaN
        elsewhere): independent of the gain's scale, the test of "16 % and 28 %"."""
        c = self.change(reading)
        a, b = c[:, modes[0] - 1], c[:, modes[1] - 1]
        both = (a > 0) & (b > 0)
        return np.where(both, b / np.where(both, a, 1.0), np.nan)

    def ratio_range(self, reading: str, modes: tuple[int, int] = (1, 2)) -> tuple[float, float]:
        r = self.ratio(reading, modes)
        if np.all(np.isnan(r)):
            raise ValueError(f"modes {modes} never both gain damping under {reading!r}")
        return float(np.nanmin(r)), float(np.nanmax(r))

    def gain_for_change(self, mode: int, value: float, reading: str) -> float:
        """The smallest stable gain |k| at which ``mode``'s change reaches ``value`` [%]
        (linear interpolation on the grid); NaN if no stable gain does."""
        c = self.change(reading)[:, mode - 1]
        hit = np.nonzero((c[:-1] - value) * (c[1:] - value) <= 0)[0]
        if hit.size == 0:
            return math.nan
        i = int(hit[0])
        if c[i + 1] == c[i]:
            return float(self.gains[i])
        t = (value - c[i]) / (c[i + 1] - c[i])
        return float(self.gains[i] + t * (self.gains[i + 1] - self.gains[i]))

    def change_at_gain(self, gain: float, mode: int, reading: str) -> float:
        """One mode's change [%] at |k| = ``gain`` (interpolated on the grid)."""
        return float(np.interp(gain, self.gains, self.change(reading)[:, mode - 1]))


def damping_scan(loop, mode_poles, *, gain_sign: int = 1, n_gains: int = 1201,
                 k_max: float = 1e6) -> DampingScan:
    """:class:`DampingScan` of ``loop`` for the modes leaving ``mode_poles`` (upper half plane),
    over a uniform grid of ``n_gains`` gains from 0 to just below :func:`stability_limit`.

    Parameters
    ----------
    loop : control.StateSpace or control.TransferFunction
        The proper SISO open loop C(s)P(s).
    mode_poles : array of complex
        The uncompensated poles to follow.
    gain_sign : {1, -1}, keyword-only
    n_gains : int, keyword-only
    k_max : float, keyword-only
        Largest |k| searched for the stability limit (used as the grid's end if the loop
        stays stable).

    Returns
    -------
    DampingScan

    Raises
    ------
    ValueError
        If a mode pole is not a pole of the loop, or the open loop is unstable.
    """
    check_count("n_gains", n_gains, minimum=3, rule="a whole number ≥ 3")
    ss = _as_state_space(loop)
    limit = stability_limit(ss, gain_sign=gain_sign, k_max=k_max)
    end = k_max if math.isinf(limit) else limit * (1 - 1e-7)
    gains = np.linspace(0.0, end, n_gains)
    rl = root_locus(ss, gain_sign * gains)
    start = rl.poles[0]
    cols = []
    for p in np.atleast_1d(np.asarray(mode_poles, complex)):
        j = int(np.argmin(np.abs(start - p)))
        if abs(start[j] - p) > 1e-6 * max(1.0, abs(p)):
            raise ValueError(f"mode pole {p!r} is not a pole of the loop")
        cols.append(j)
    zeta = damping_ratio(rl.poles[:, cols])
    zeta.setflags(write=False)
    gains.setflags(write=False)
    return DampingScan(gains, zeta, float(limit), int(gain_sign))


@lru_cache(maxsize=8)
def report_damping_scan(params: Testbed, n_modes: int = 3, n_gains: int = 1201) -> DampingScan:
    """:func:`damping_scan` of the fibre testbed's loop with eq. 50's G(s) (the recorded k_p,
    k_v; the sign of the recorded fibre-loop gain), its ``n_modes`` lowest modes (sec. 4.1).

    Parameters
    ----------
    params : Testbed
    n_modes : int
        Modes of the model (3: design model, 6: the report's check).
    n_gains : int
        Grid points from k = 0 to the stability limit [V s/rad].

    Returns
    -------
    DampingScan
    """
    kp, kv, k = report_gains(params)
    loop = loop_system(params, n_modes, kp, kv, report_compensator())
    unc = _mode_poles(np.linalg.eigvals(np.asarray(loop_system(params, n_modes, kp, kv).A)),
                      n_modes)
    return damping_scan(loop, unc, gain_sign=1 if k >= 0 else -1, n_gains=n_gains,
                        k_max=1e3 * max(1.0, abs(k)))


@lru_cache(maxsize=8)
def slewing_beam_damping_scan(*, reading: str = "33", compensator: int = 50,
                              n_gains: int = 1201) -> DampingScan:
    """:func:`damping_scan` of App. A eq. 9 (the report's own transfer function of the fibre
    testbed; by default read with 33 rad/s) with eq. 50's G(s) or eq. 10's C(s), positive
    gain on the negative gain −2.3 of eq. 9, as App. A's Figs 8 and 10; both modes.

    Parameters
    ----------
    reading : str, keyword-only
        ``"33"`` (default) or ``"printed"`` (see :func:`report_factors`).
    compensator : {50, 10}, keyword-only
    n_gains : int, keyword-only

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
        return damping_ratio(self.uncompensated)

    @property
    def zeta_compensated(self) -> np.ndarray:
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
def report_design(params: Testbed, n_modes: int = 3, loop_gain: float | None = None
                  ) -> ReportDesign:
    """:class:`ReportDesign` with the recorded gains (or another fibre-loop ``loop_gain``)."""
    kp, kv, k = report_gains(params)
    if loop_gain is not None:
        k = check_value("loop_gain", loop_gain, "real", "V s/rad")
    loop = loop_system(params, n_modes, kp, kv)
    ev = np.linalg.eigvals(np.asarray(loop.A))
    unc = _mode_poles(ev, n_modes)
    sign = 1 if k >= 0 else -1
    dep = departure_angles(loop, sign)
    dep = DepartureAngles(dep.poles[:n_modes], dep.angle_deg[:n_modes], sign)
    comp = _mode_poles(fibre_compensated_poles(params, n_modes, kp, kv, k), n_modes)
    G = report_compensator()
    return ReportDesign(n_modes, kp, kv, k, unc, comp, dep, required_phase(dep.angle_deg),
                        compensator_phase(G, unc.imag))
