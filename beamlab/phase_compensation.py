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
8, 9, 10, 50) factor by factor from ``data/published/vt_fiber1989_transfer_functions.csv``.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import control as ct
import numpy as np

from . import published
from .params import Testbed, check_value

__all__ = ["report_factors", "report_tf", "report_compensator", "wrap_deg",
           "DepartureAngles", "departure_angles", "required_phase", "compensator_phase",
           "RootLocus", "root_locus", "damping_ratio", "loop_system", "report_gains",
           "infer_report_gains", "ReportDesign", "report_design", "fibre_compensated_poles",
           "DAMPED_LIMIT"]

#: Poles with damping ratio below this are "lightly damped" (App. A: "poles close to the jω
#: axis"); the departure-angle argument (eq. 4) is made for them.
DAMPED_LIMIT = 0.3


def wrap_deg(angle_deg) -> np.ndarray:
    """An angle in degrees wrapped to (−180°, 180°]."""
    a = np.asarray(angle_deg, dtype=float)
    return 180.0 - np.mod(180.0 - a, 360.0)


# --- the printed transfer functions -----------------------------------------------------------

@lru_cache(maxsize=None)
@lru_cache(maxsize=None)
def report_factors(equation: int) -> tuple[float, np.ndarray, np.ndarray]:
    """(gain, zeros, poles) of one printed transfer function (eq. 5, 7, 9, 10 or 50 of the
    fibre report; eq. 8 is 1/eq. 7), from the factor-by-factor csv, roots exact per factor.

    A ``lead`` factor (a s + 1) contributes the root −1/a and the gain a, so that the
    product of gain and monic factors equals the printed expression.
    """
    if equation == 8:
        k, z, p = report_factors(7)
        return 1.0 / k, p, z
    table = published.load("vt_fiber1989_transfer_functions", ("part", "kind")).rows
    rows = [r for r in table if r["equation"] == str(equation)]
    if not rows:
        eqs = sorted({int(r["equation"]) for r in table})
        raise ValueError(f"equation = {equation!r}: the csv has eqs {eqs} (and 8 = 1/eq. 7)")
    gain, zeros, poles = 1.0, [], []
    for r in rows:
        kind, power = r["kind"], int(float(r["power"]))
        a = float(r["a"]) if r["a"] else None
        b = float(r["b"]) if r["b"] else None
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
    return gain, np.array(zeros, dtype=complex), np.array(poles, dtype=complex)


def report_tf(equation: int) -> ct.TransferFunction:
    """The printed transfer function of ``equation`` as a ``control.TransferFunction``."""
    k, z, p = report_factors(equation)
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
    upper = np.nonzero((p.imag > 1e-9 * np.maximum(1.0, np.abs(p)))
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


# --- root locus -------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class RootLocus:
    """Closed-loop poles of 1 + k L(s) = 0 along ``gains``; ``poles[i, j]`` branch j at gain
    i, tracked so each column is continuous (branch j leaves ``poles[0, j]`` if gains[0] = 0)."""

    gains: np.ndarray
    poles: np.ndarray


def root_locus(loop, gains) -> RootLocus:
    r"""The negative-feedback root locus 1 + k L(s) = 0 for each gain k, branches tracked by
    nearest-neighbour assignment (as :func:`beamlab.pd.pd_root_locus`).

    A state space (or a proper transfer function) gives eig(A − k B (1 + kD)^{-1} C), one
    batched ``numpy.linalg.eigvals``. An improper transfer function (App. A eq. 5 as printed
    has a numerator of degree 9 over a denominator of degree 8) has no state space; then the
    roots of den(s) + k num(s) are taken, and every gain must be non-zero (at k = 0 a branch
    comes in from infinity).
    """
    from .pd import _track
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
            tracked = _track(ev, ev[0])
            tracked.setflags(write=False)
            return RootLocus(gains=k.copy(), poles=tracked)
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
    start = np.linalg.eigvals(A) if k[0] == 0 else ev[0]
    tracked = _track(ev, start)
    tracked.setflags(write=False)
    return RootLocus(gains=k.copy(), poles=tracked)


# --- the fibre testbed's design (sec. 4.1) ----------------------------------------------------

def report_gains(params: Testbed) -> tuple[float, float, float]:
    """(k_p [V/rad], k_v [V s/rad], k [V/rad]) as inferred once and recorded in
    ``data/vt_fiber1989.toml`` [other] (see :func:`infer_report_gains`)."""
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
    up = ev[(ev.imag > 1e-6) & (damping_ratio(ev) < DAMPED_LIMIT)]
    up = up[np.argsort(up.imag)]
    if up.size < n:
        raise ValueError(f"only {up.size} lightly damped pole pairs, {n} wanted")
    return up[:n]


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
       report's does). The other two printed numbers (60°, 31 rad/s) are then predictions.
    2. k: the fibre-loop gain (eq. 50's G(s)) at which mode 1's damping ratio is largest on
       the design model: a rule, using no published number, so the damping changes the
       report states (16 %, 28 %, the six-mode remarks) are all predictions. (Read as
       16 % of itself, mode 1's increase would fix k ≈ 120 V/rad, at which the fibre loop
       barely changes the slews of Figs 11–12 that the report says "settle out much faster";
       read as 16 percentage points, no stable gain reaches it.)

    Returns (k_p [V/rad], k_v [V s/rad], k [V/rad]).
    """
    from scipy.optimize import brentq, minimize_scalar

    def poles(kp, kv):
        return _mode_poles(np.linalg.eigvals(
            np.asarray(loop_system(params, n_modes, kp, kv).A)), 2)

    def sign_for(kp, kv):
        d = departure_angles(loop_system(params, n_modes, kp, kv), +1)
        # the sign for which mode 1 needs added phase (lead)
        return 1 if required_phase(d.angle_deg[0]) > 0 else -1

    def required_second(kp, kv):
        s = sign_for(kp, kv)
        d = departure_angles(loop_system(params, n_modes, kp, kv), s)
        return float(required_phase(d.angle_deg[1]))

    def kp_for(kv):
        return brentq(lambda kp: poles(kp, kv)[0].imag - first_pole_rad_s, 30.0, 1000.0,
                      xtol=1e-10)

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
        raise ValueError(f"mode 1's damping has no interior maximum for |k| up to {k_max} V/rad")
    res = minimize_scalar(lambda k: -zeta1(k), bounds=(abs(gains[i - 1]), abs(gains[i + 1])),
                          method="bounded", options={"xatol": 1e-9})
    return float(kp), float(kv), float(s * res.x)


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
        k = check_value("loop_gain", loop_gain, "real", "V/rad")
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
