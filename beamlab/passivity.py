r"""Positive realness and the passivity theorem (thesis §§4.2–4.3, §3.7).

A stable SISO transfer function :math:`T(s) = C(sI - A)^{-1}B` (here :math:`D = 0`, as for
the beam model 3.67) is **positive real** (PR) when :math:`\operatorname{Re} T(j\omega) \ge 0`
for every :math:`\omega` (eq. 4.11): its Nyquist plot stays in the closed right half plane and
its Bode phase within ±90°. The thesis uses two equivalent tests:

* the **frequency test** (Theorem 2b, eqs 4.11–4.12): :func:`pr_frequency_test` evaluates
  :math:`T(j\omega)` on a grid from :func:`frequency_grid`, which is dense around every lightly
  damped pole so that a resonance's phase swing (a fraction of a hertz wide for the beam's
  modes) cannot fall between two points;
* the **time-domain test** (Theorem 1a, the Lur'e equations 4.3–4.5, with :math:`D = 0`:
  4.6–4.7): is there a :math:`P = P^T > 0` with :math:`PB = C^T` and
  :math:`A^TP + PA \le 0`? :func:`lure_test` answers it.

Read backwards, eqs 4.6–4.7 *make* a PR output: for any :math:`L = L^T > 0` the Lyapunov
equation :math:`A^TP + PA = -L` has one solution :math:`P > 0` (eqs 4.8–4.9) and
:math:`C = B^TP` is a PR output (:func:`synthesize_pr_output`, used again by the SPR design
of eq. 4.30).

The modal plant of :func:`beamlab.plant` has a constructive certificate: a velocity output
:math:`y = \sum_i c_i \dot q_i` of modes :math:`\ddot q_i + 2\zeta_i\omega_i\dot q_i +
\omega_i^2 q_i = b_i\tau` gives :math:`T(s) = \sum_i c_ib_i\,s/(s^2 + 2\zeta_i\omega_i s +
\omega_i^2)`, a combination of PR band-pass filters, PR whenever every :math:`c_ib_i \ge 0`
(eq. 4.13), with :math:`P_i = (c_i/b_i)\,\mathrm{diag}(\omega_i^2, 1)` per mode. That sign
pattern of the C row is what decides whether a strain gauge's rate is PR (thesis §3.7, item 5);
see :mod:`beamlab.sensors`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg as sla

from .cache import persistent
from .params import check_count

__all__ = ["PRFrequencyResult", "PRSynthesis", "LureResult", "frequency_grid",
           "pr_frequency_test", "synthesize_pr_output", "lure_test", "drop_hub_angle_state",
           "feedback_abscissa"]

#: Poles with |Re λ| ≤ this × |Im λ| (damping ratio below about 0.45) count as lightly
#: damped and get dense grid points around them.
LIGHT_DAMPING = 0.5
#: The dense points around a lightly damped pole span ± this many half-power bandwidths
#: (one bandwidth 2|Re λ|), clustered towards the peak.
DENSE_SPAN_BANDWIDTHS = 4.0


# --- frequency-domain test --------------------------------------------------------------------

def _as_lti(sys, what: str = "sys"):
    if not isinstance(sys, ct.LTI):
        raise TypeError(f"{what} must be a python-control StateSpace or TransferFunction, "
                        f"not {type(sys).__name__}")
    if sys.isdtime(strict=True):
        raise ValueError(f"{what} is a discrete-time system (dt = {sys.dt!r} s): the tests "
                         "here are for continuous time (s-plane)")
    return sys


def frequency_grid(sys, f_min_hz: float = 0.01, f_max_hz: float | None = None,
                   n_per_decade: int = 200, n_per_mode: int = 60) -> np.ndarray:
    """A frequency grid [rad/s] that resolves every lightly damped resonance of ``sys``.

    Log-spaced points from ``f_min_hz`` to ``f_max_hz`` plus, around each lightly damped pole
    λ = −σ ± jω_d (σ ≤ 0.5 ω_d), ``n_per_mode`` points within ±4 half-power bandwidths
    (±8σ) of the natural frequency |λ|, clustered towards it, and the points |λ| and ω_d
    themselves. The beam's fifth mode (58 Hz, ζ = 0.0016) has σ = 0.58 rad/s: its phase turns
    through 90° between the half-power points |λ| ± σ (and nearly all of its 180° within
    ±8σ ≈ ±5 rad/s), while 200 log points per decade are 4.2 rad/s apart
    there, so without the dense points the test of eq. 4.11 could miss it.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        Continuous-time; only its poles are used.
    f_min_hz, f_max_hz : float
        Frequency range [Hz]; ``f_max_hz`` defaults to ten times the largest pole magnitude
        (and at least 100 × ``f_min_hz``).
    n_per_decade : int
        Log-spaced points per decade (≥ 1).
    n_per_mode : int
        Extra points per lightly damped pole pair (≥ 0).

    Returns
    -------
    ndarray
        Sorted, unique angular frequencies ω [rad/s], all > 0.

    Raises
    ------
    ValueError
        If ``f_min_hz`` is not a positive number or ``f_max_hz`` not a number above it (and
        for point counts that are not whole numbers in range).
    """
    sys = _as_lti(sys)
    if not (isinstance(f_min_hz, (int, float)) and math.isfinite(f_min_hz) and f_min_hz > 0):
        raise ValueError(f"f_min_hz = {f_min_hz!r} Hz: must be a positive number")
    for name, value, low in (("n_per_decade", n_per_decade, 1), ("n_per_mode", n_per_mode, 0)):
        check_count(name, value, minimum=low)
    poles = np.asarray(sys.poles(), dtype=complex)
    w_min = 2 * np.pi * f_min_hz
    if f_max_hz is None:
        biggest = float(np.abs(poles).max()) if poles.size else 0.0
        w_max = max(10.0 * biggest, 100.0 * w_min)
    else:
        if not (isinstance(f_max_hz, (int, float)) and math.isfinite(f_max_hz)
                and f_max_hz > f_min_hz):
            raise ValueError(f"f_max_hz = {f_max_hz!r} Hz: must be a number above "
                             f"f_min_hz = {f_min_hz!r} Hz")
        w_max = 2 * np.pi * f_max_hz
    decades = math.log10(w_max / w_min)
    log_part = np.logspace(math.log10(w_min), math.log10(w_max),
                           max(2, int(math.ceil(decades * n_per_decade)) + 1))
    log_part[0], log_part[-1] = w_min, w_max      # exactly, not 10**log10 of them
    parts = [log_part]
    t_max = math.asinh(2.0 * DENSE_SPAN_BANDWIDTHS)       # ±4 bandwidths = ±8σ
    for lam in poles[poles.imag > 0]:
        sigma, w_n, w_d = abs(lam.real), abs(lam), lam.imag
        if sigma > LIGHT_DAMPING * w_d:
            continue
        if sigma == 0.0:
            # A pole on the axis: T is infinite at ω_n itself; sample close around it.
            sigma = 1e-4 * w_n
        else:
            parts.append(np.array([w_n, w_d]))
        if n_per_mode:
            # An even count never lands exactly on the centre; sinh clusters the points where
            # the phase turns fastest (within ±σ of ω_n).
            t = np.linspace(-t_max, t_max, 2 * ((n_per_mode + 1) // 2))
            parts.append(w_n + sigma * np.sinh(t))
    w = np.unique(np.concatenate(parts))
    return w[(w >= w_min) & (w <= w_max) & (w > 0)]


@dataclass(frozen=True, eq=False)
class PRFrequencyResult:
    """The frequency test of positive realness (eq. 4.11) on a grid.

    Attributes
    ----------
    ok : bool
        ``min_real ≥ −tolerance`` and no pole in the open right half plane.
    min_real : float
        min Re T(jω) over the grid (in the units of the transfer function).
    omega_at_min_rad_s : float
        Where it occurs [rad/s].
    phase_min_deg, phase_max_deg : float
        Extremes of the unwrapped phase [deg] (a PR T keeps them within ±90°).
    omega_rad_s : ndarray
        The grid [rad/s].
    response : ndarray
        T(jω) on the grid (complex).
    tolerance : float
        The allowed negative real part: ``rtol`` × max |T(jω)| (rounding, not physics).
    reason : str
        One sentence saying why it is or is not PR.
    """

    ok: bool
    min_real: float
    omega_at_min_rad_s: float
    phase_min_deg: float
    phase_max_deg: float
    omega_rad_s: np.ndarray
    response: np.ndarray
    tolerance: float = 0.0
    reason: str = ""


def _signal_index(names, key, kind: str, count: int) -> int:
    if key is None:
        if count != 1:
            raise ValueError(f"the system has {count} {kind}s ({', '.join(names)}): choose one "
                             f"with {kind}=")
        return 0
    if isinstance(key, (int, np.integer)) and not isinstance(key, bool):
        if not 0 <= key < count:
            raise ValueError(f"{kind} = {key!r}: the system has {count} {kind}s "
                             f"({', '.join(names)})")
        return int(key)
    if key not in names:
        raise ValueError(f"{kind} = {key!r}: no such {kind}; available: {', '.join(names)}")
    return list(names).index(key)


def _siso(sys, input=None, output=None):
    i = _signal_index(sys.input_labels, input, "input", sys.ninputs)
    o = _signal_index(sys.output_labels, output, "output", sys.noutputs)
    return sys if (sys.ninputs, sys.noutputs) == (1, 1) else sys[o, i]


@persistent
def pr_frequency_test(sys, omega_rad_s=None, input=None, output=None, *,
                      rtol: float = 1e-9) -> PRFrequencyResult:
    """Is T(s) positive real? Re T(jω) ≥ 0 on a frequency grid (Theorem 2b, eq. 4.11).

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        Continuous-time; SISO, or choose the pair with ``input``/``output`` (names such as
        ``"torque"`` and ``"gauge0_rate"``, or indices).
    omega_rad_s : array_like, optional
        The grid [rad/s]; default :func:`frequency_grid` of the chosen transfer function.
    input : str or int, optional
        The input of a MIMO ``sys`` (name or index).
    output : str or int, optional
        The output of a MIMO ``sys`` (name or index).
    rtol : float
        Re T ≥ −rtol · max|T| counts as ≥ 0 (rounding in the evaluation, nothing more).

    Returns
    -------
    PRFrequencyResult
        The verdict, the grid [rad/s], T(jω), its phase [deg], where Re T is least, and the
        reason in words (a right-half-plane pole also fails the test).

    Raises
    ------
    ValueError
        If ``omega_rad_s`` is not a non-empty 1-D array of finite frequencies ≥ 0, or T is
        infinite at one of them (a pole on the imaginary axis).

    Notes
    -----
    A grid can only refute positive realness, never prove it between its points; with
    :func:`frequency_grid` every resonance is sampled well within its half-power band, which
    is where a lightly damped mode's real part changes sign. :func:`lure_test` is the exact
    (time-domain) counterpart.
    """
    sub = _siso(_as_lti(sys), input, output)
    if omega_rad_s is None:
        omega = frequency_grid(sub)
    else:
        omega = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
        if omega.ndim != 1 or omega.size == 0 or np.any(~np.isfinite(omega)) \
                or np.any(omega < 0):
            raise ValueError("omega_rad_s must be a non-empty 1-D array of finite "
                             "frequencies ≥ 0 rad/s")
    resp = np.asarray(ct.frequency_response(sub, omega, squeeze=True).complex,
                      dtype=complex).ravel()
    if np.any(~np.isfinite(resp)):
        bad = omega[~np.isfinite(resp)][0]
        raise ValueError(f"T(jω) is infinite at ω = {bad:.6g} rad/s (a pole on the "
                         "imaginary axis): leave that frequency out of omega_rad_s")
    scale = float(np.abs(resp).max()) if resp.size else 0.0
    tol = rtol * scale
    k = int(np.argmin(resp.real))
    phase = np.degrees(np.unwrap(np.angle(resp)))
    poles = np.asarray(sub.poles(), dtype=complex)
    unstable = poles[poles.real > 1e-12 * max(1.0, float(np.abs(poles).max(initial=0.0)))]
    ok_real = bool(resp.real[k] >= -tol)
    if unstable.size:
        reason = (f"not positive real: pole {unstable[0]:.6g} is in the right half plane")
    elif ok_real:
        reason = (f"positive real on the grid: min Re T = {resp.real[k]:.4g} at "
                  f"{omega[k] / (2 * np.pi):.4g} Hz, phase within "
                  f"[{phase.min():.1f}°, {phase.max():.1f}°]")
    else:
        reason = (f"not positive real: Re T = {resp.real[k]:.4g} < 0 at "
                  f"{omega[k] / (2 * np.pi):.4g} Hz (phase leaves ±90°)")
    return PRFrequencyResult(
        ok=ok_real and not unstable.size, min_real=float(resp.real[k]),
        omega_at_min_rad_s=float(omega[k]), phase_min_deg=float(phase.min()),
        phase_max_deg=float(phase.max()), omega_rad_s=omega, response=resp, tolerance=tol,
        reason=reason)


# --- synthesis of a PR output (eqs 4.6–4.9) --------------------------------------------------

def _matrix(value, name: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real matrix, not {type(value).__name__}") from None
    if arr.ndim == 1:
        arr = arr[:, None] if name == "B" else arr[None, :]
    if arr.ndim != 2:
        raise ValueError(f"{name} has shape {arr.shape}: must be a matrix")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} has entries that are not finite")
    return arr


def _check_shapes(A, B, C=None, L=None) -> None:
    n = A.shape[0]
    if A.shape != (n, n):
        raise ValueError(f"A has shape {A.shape}: must be square (n × n)")
    if B.shape != (n, 1):
        raise ValueError(f"B has shape {B.shape}, A has shape {A.shape}: B must be "
                         f"{n} × 1 (one input)")
    if C is not None and C.shape != (1, n):
        raise ValueError(f"C has shape {C.shape}, A has shape {A.shape}: C must be "
                         f"1 × {n} (one output)")
    if L is not None and L.shape != (n, n):
        raise ValueError(f"L has shape {L.shape}, A has shape {A.shape}: L must be "
                         f"{n} × {n}")


def _fmt_eig(lam) -> str:
    lam = complex(lam)
    return f"{lam.real:.6g}" if lam.imag == 0 else f"{lam.real:.6g}{lam.imag:+.6g}j"


def _require_hurwitz(A: np.ndarray, what: str) -> np.ndarray:
    eig = np.linalg.eigvals(A)
    bad = eig[eig.real >= 0]
    if bad.size:
        lam = bad[np.argmax(bad.real)]
        raise ValueError(f"A is not Hurwitz: eigenvalue {_fmt_eig(lam)} (rad/s) has real part "
                         f"{lam.real:.6g} ≥ 0; {what}")
    return eig


def _pbh_controllable(A: np.ndarray, B: np.ndarray) -> tuple[bool, int, complex]:
    """The PBH eigenvector test: (A, B) is controllable iff no left eigenvector w of A has
    wᴴB = 0. Each |wᴴB| is measured relative to ‖w‖‖B‖, which stays well scaled where the
    Kalman matrix [B, AB, …] is hopeless (the beam's ω_i up to 10³ rad/s make its columns
    differ by 10⁵ per step). Repeated eigenvalues, where any combination of the returned
    eigenvectors is one too, get the rank test rank [A − λI, B] = n instead.
    Returns (controllable, rank, the eigenvalue where it fails)."""
    n = A.shape[0]
    if not np.any(B):
        value = complex(np.linalg.eigvals(A)[0])
        return False, int(np.linalg.matrix_rank(A - value * np.eye(n))), value
    lam, W = sla.eig(A, left=True, right=False)
    proj = np.abs(W.conj().T @ B[:, 0]) / (np.linalg.norm(W, axis=0) * np.linalg.norm(B))
    weak = proj < 1e-10
    if weak.any():
        k = int(np.argmin(proj))
        return False, n - int(weak.sum()), complex(lam[k])
    scale = max(float(np.abs(lam).max()), 1e-300)
    for k, value in enumerate(lam):
        twins = np.abs(lam - value) <= 1e-8 * scale
        if twins.sum() > 1:
            s = np.linalg.svd(np.hstack([(A - value * np.eye(n)) / scale,
                                         B / np.linalg.norm(B)]), compute_uv=False)
            rank = int(np.sum(s > 1e-10))
            if rank < n:
                return False, rank, complex(value)
    return True, n, 0j


@dataclass(frozen=True, eq=False)
class PRSynthesis:
    """A synthesized positive real output C = BᵀP with AᵀP + PA = −L (eqs 4.6–4.7)."""

    C: np.ndarray     # 1 × n
    P: np.ndarray     # n × n, symmetric positive definite
    L: np.ndarray     # n × n, the chosen convergence-rate matrix (eq. 4.10)


def synthesize_pr_output(A, B, L) -> PRSynthesis:
    """The positive real output C = BᵀP with AᵀP + PA = −L (eqs 4.6–4.7, 4.30).

    For a Hurwitz A and L = Lᵀ > 0 the Lyapunov equation has one solution P = Pᵀ > 0
    (eqs 4.8–4.9; solved by ``scipy.linalg.solve_continuous_lyapunov``), and then
    (A, B, BᵀP, 0) satisfies the Lur'e equations 4.3–4.5 with Q = W = 0: the output is PR, and
    dV/dt = −xᵀLx for V = xᵀPx along free motions (eq. 4.10).

    Parameters
    ----------
    A : (n, n) array_like
        Hurwitz (every eigenvalue with real part < 0), e.g. the PD-compensated A_pd (4.29).
    B : (n, 1) array_like
        The input column; (A, B) must be controllable (the thesis's minimality, §4.2).
    L : (n, n) array_like
        Symmetric positive definite.

    Raises
    ------
    ValueError
        Wrong shapes (naming them); A not Hurwitz (naming the eigenvalue and its real part);
        L not symmetric or not positive definite (naming its smallest eigenvalue); (A, B) not
        controllable (naming the rank and the eigenvalue where it drops).

    Returns
    -------
    PRSynthesis
        The output row C = BᵀP (1, n), the Lyapunov solution P (n, n) and the symmetrised L.
    """
    A, B, L = _matrix(A, "A"), _matrix(B, "B"), _matrix(L, "L")
    _check_shapes(A, B, L=L)
    _require_hurwitz(A, "eq. 4.8 needs an exponentially stable A (a PD loop first, eq. 4.29)")
    scale_l = max(float(np.abs(L).max()), 1e-300)
    if np.abs(L - L.T).max() > 1e-12 * scale_l:
        raise ValueError(f"L is not symmetric: max |L − Lᵀ| = {np.abs(L - L.T).max():.3g} "
                         "(eq. 4.9 needs L* = L)")
    l_min = float(np.linalg.eigvalsh(0.5 * (L + L.T)).min())
    if l_min <= 0:
        raise ValueError(f"L is not positive definite: its smallest eigenvalue is "
                         f"{l_min:.6g} (eq. 4.9 needs L > 0)")
    controllable, rank, lam = _pbh_controllable(A, B)
    if not controllable:
        raise ValueError(f"(A, B) is not controllable (not minimal): rank [A − λI, B] = "
                         f"{rank} < n = {A.shape[0]} at eigenvalue λ = {_fmt_eig(lam)} rad/s; that "
                         "mode cannot be moved by the input and P would not make it PR")
    # AᵀP + PA = −L: scipy solves a X + X aᴴ = q, so a = Aᵀ, q = −L.
    P = sla.solve_continuous_lyapunov(A.T, -0.5 * (L + L.T))
    P = 0.5 * (P + P.T)
    return PRSynthesis(C=B.T @ P, P=P, L=0.5 * (L + L.T))


# --- the time-domain test (Lur'e equations 4.3–4.9) ------------------------------------------

@dataclass(frozen=True, eq=False)
class LureResult:
    """Answer of :func:`lure_test`: does P > 0 exist with PB = Cᵀ, AᵀP + PA ≤ 0?

    Attributes
    ----------
    ok : bool
        True when a certificate P was found (the system is positive real).
    P : ndarray or None
        The certificate (n × n), or None. Rows and columns of states left out (see
        ``states``) are zero.
    reason : str
        What was found, in one or two sentences (which mode breaks it, and why).
    method : str
        ``"modal certificate"`` (the block form of :func:`beamlab.plant`), ``"riccati"``
        (the positive-real lemma through an algebraic Riccati equation), or ``"none"``.
    states : tuple of int
        The states on which P is positive definite. States that do not enter T(s) at all —
        the hub angle q_0 in a velocity output (its pole at s = 0 is unobservable, as the
        thesis notes in §3.3), or a mode with c_i = 0 or b_i = 0 — are left out: the
        realization is then not minimal, and the thesis's Theorem 1a assumes a minimal one.
    epsilon : float
        The regularisation D + Dᵀ = 2ε of the Riccati route (0 for the modal certificate).
    residual : float
        ‖PB − Cᵀ‖/‖C‖ of the certificate (of order √ε for the Riccati route, 0 up to
        rounding for the modal certificate).
    """

    ok: bool
    P: np.ndarray | None
    reason: str
    method: str = "none"
    states: tuple[int, ...] = ()
    epsilon: float = 0.0
    residual: float = 0.0


@dataclass(frozen=True)
class _Block:
    states: tuple[int, ...]   # (position, velocity) indices
    omega2: float             # ω_i² (0 for the rigid-body mode)
    damping: float            # −A[vel, vel] = 2ζω (1/τ_0 for the rigid mode)
    b: float
    c: float                  # the velocity entry of C


def _modal_blocks(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> list[_Block] | None:
    """The 2 × 2 modal blocks of a :func:`beamlab.plant` model with a velocity output, or
    None if (A, B, C) is not in that form (then the general route is taken)."""
    n = A.shape[0]
    if n % 2:
        return None
    scale = max(float(np.abs(A).max()), 1e-300)
    tiny = 1e-14 * scale
    mask = np.zeros_like(A, dtype=bool)
    blocks = []
    for k in range(0, n, 2):
        mask[k:k + 2, k:k + 2] = True
        a = A[k:k + 2, k:k + 2]
        if abs(a[0, 0]) > tiny or abs(a[0, 1] - 1.0) > 1e-12 or a[1, 0] > tiny \
                or a[1, 1] > tiny:
            return None
        if abs(B[k, 0]) > 0 or abs(C[0, k]) > 0:       # position input/output: not this form
            return None
        blocks.append(_Block((k, k + 1), float(-a[1, 0]), float(-a[1, 1]), float(B[k + 1, 0]),
                             float(C[0, k + 1])))
    if np.abs(A[~mask]).max(initial=0.0) > tiny:
        return None
    return blocks


def _riccati_test(A: np.ndarray, B: np.ndarray, C: np.ndarray, epsilon_rel: float):
    """The positive-real lemma through a Riccati equation, for a Hurwitz A and D = 0.

    With the small regularisation D + Dᵀ = 2ε (ε = ``epsilon_rel`` × the peak gain) the
    Lur'e equations 4.3–4.5 with L = 0 become the Riccati equation

        AᵀP + PA + (PB − Cᵀ)(2ε)⁻¹(BᵀP − C) = 0,

    which ``scipy.linalg.solve_continuous_are`` solves for X = −P (its form
    AᵀX + XA − (XB + S)R⁻¹(BᵀX + Sᵀ) + Q = 0 with Q = 0, R = 2ε, S = Cᵀ). It has a solution
    exactly when Re T(jω) > −ε at every ω: otherwise its Hamiltonian (the zeros of
    T(s) + T(−s) + 2ε) has eigenvalues jω on the imaginary axis, at the frequencies where
    Re T(jω) = −ε. Then AᵀP + PA = −QᵀQ ≤ 0 holds exactly, and PB − Cᵀ = √(2ε)·Qᵀ is of
    order √ε: as ε → 0 the certificate tends to one of eqs 4.6–4.7.
    Returns (ok, P, reason, epsilon, residual).
    """
    n = A.shape[0]
    sys = ct.ss(A, B, C, 0.0)
    w = frequency_grid(sys, f_min_hz=1e-4, n_per_decade=20, n_per_mode=8)
    peak = float(np.abs(np.asarray(ct.frequency_response(sys, w, squeeze=True).complex)).max())
    if peak == 0.0:
        return True, np.zeros((n, n)), "T(s) = 0: trivially positive real", 0.0, 0.0
    eps = epsilon_rel * peak
    r = 2.0 * eps
    # The Hamiltonian: zeros of Φ(s) = T(s) + T(−s) + 2ε, i.e. eig(A_Φ − B_Φ C_Φ / 2ε) with
    # Φ = ss(diag(A, −Aᵀ), [B; Cᵀ], [C, −Bᵀ], 2ε).
    A_phi = sla.block_diag(A, -A.T)
    B_phi = np.vstack([B, C.T])
    C_phi = np.hstack([C, -B.T])
    ham = np.linalg.eigvals(A_phi - B_phi @ C_phi / r)
    size = max(float(np.abs(ham).max()), 1e-300)
    on_axis = ham[(np.abs(ham.real) < 1e-7 * size) & (ham.imag >= 0)]
    if on_axis.size:
        freqs = ", ".join(f"{f:.4g}" for f in np.sort(on_axis.imag)[:4] / (2 * np.pi))
        return (False, None, f"no P exists: Re T(jω) reaches −ε and below (the Riccati "
                f"equation's Hamiltonian has imaginary eigenvalues at {freqs} Hz)", eps, 0.0)
    try:
        X = sla.solve_continuous_are(A, B, np.zeros((n, n)), np.array([[r]]), s=C.T)
    except (np.linalg.LinAlgError, ValueError) as exc:
        return False, None, f"the Riccati equation has no solution ({exc})", eps, 0.0
    P = -0.5 * (X + X.T)
    lam = np.linalg.eigvalsh(P)
    residual = float(np.linalg.norm(P @ B - C.T) / max(np.linalg.norm(C), 1e-300))
    if lam.min() <= 1e-12 * max(abs(lam).max(), 1e-300):
        return (False, None, f"the Riccati solution is not positive definite (smallest "
                f"eigenvalue {lam.min():.3g}): the realization is not minimal", eps, residual)
    return True, P, "positive real (the positive-real lemma, Riccati route)", eps, residual


def lure_test(A, B, C, *, epsilon_rel: float = 1e-9) -> LureResult:
    """The time-domain test of positive realness: the Lur'e equations 4.3–4.9 for D = 0.

    Does a P = Pᵀ > 0 exist with PB = Cᵀ and AᵀP + PA ≤ 0? Two routes:

    1. **Modal certificate** — for the block-diagonal modal form of :func:`beamlab.plant`
       with a velocity output (each 2 × 2 block [[0, 1], [−ω_i², −2ζ_iω_i]], B = [0, b_i],
       C = [0, c_i]): P_i = (c_i/b_i)·diag(ω_i², 1) gives P_iB_i = C_iᵀ and
       A_iᵀP_i + P_iA_i = diag(0, −4ζ_iω_i c_i/b_i) ≤ 0, so every c_i/b_i > 0 proves PR
       for any damping (eq. 4.13; the sign pattern of thesis §3.7). The rigid mode's q̇_0
       block is first order (−1/τ_0, P = c_0/b_0); its angle q_0 is left out (unobservable).
    2. **Riccati** — otherwise (and for a modal plant whose sign pattern fails, where the
       modes' damping may still leave it PR), the positive-real lemma with a small
       regularisation D + Dᵀ = 2ε, ε = ``epsilon_rel`` × the peak of |T(jω)|: see
       :func:`_riccati_test`. It proves Re T(jω) > −ε at every ω, or finds where not.
       It needs a Hurwitz A (for the modal plant, the flexible part is).

    Parameters
    ----------
    A : (n, n) array_like
    B : (n, 1) array_like
    C : (1, n) array_like
    epsilon_rel : float
        Relative size of the Riccati route's regularisation.

    Returns
    -------
    LureResult

    Raises
    ------
    ValueError
        Wrong shapes; or a general (non-modal) A that is not Hurwitz, which the Riccati route
        cannot handle (the message names the eigenvalue).
    """
    A, B, C = _matrix(A, "A"), _matrix(B, "B"), _matrix(C, "C")
    _check_shapes(A, B, C)
    n = A.shape[0]
    if not (0 < epsilon_rel < 1e-2):
        raise ValueError(f"epsilon_rel = {epsilon_rel!r}: must be small and positive")
    blocks = _modal_blocks(A, B, C)
    if blocks is None:
        _require_hurwitz(A, "the Riccati route of the positive-real lemma needs an "
                            "exponentially stable A (thesis §4.2 assumes one)")
        ok, P, reason, eps, residual = _riccati_test(A, B, C, epsilon_rel)
        return LureResult(ok, P, reason, "riccati", tuple(range(n)) if ok else (), eps,
                          residual)

    # Blocks are numbered as the plant's modes: 0 is the rigid body when the first block has
    # ω = 0 (beamlab.plant), else the first block is mode 1.
    first_mode = 0 if blocks[0].omega2 == 0.0 else 1
    c_scale = max(max(abs(bl.c) for bl in blocks), 1e-300)
    P = np.zeros((n, n))
    kept: list[int] = []
    absent: list[int] = []
    negative: list[int] = []
    notes: list[str] = []
    for i, bl in enumerate(blocks):
        pos, vel = bl.states
        rigid = bl.omega2 == 0.0
        if rigid:
            notes.append(f"the rigid-body angle (state {pos}, pole at s = 0) is unobservable "
                         "in a velocity output and is left out")
        if abs(bl.c) <= 1e-12 * c_scale or bl.b == 0.0:
            absent.append(i)     # the mode does not enter T(s): the realization is not minimal
            continue
        ratio = bl.c / bl.b
        if rigid:                # q̇_0 is first order: P = c_0/b_0, AᵀP + PA = −2c_0/(b_0τ_0)
            P[vel, vel] = ratio
            kept.append(vel)
        else:                    # P_i = (c_i/b_i) diag(ω_i², 1)
            P[pos, pos], P[vel, vel] = ratio * bl.omega2, ratio
            kept.extend((pos, vel))
        if ratio < 0:
            negative.append(i)
    flexible_absent = [i + first_mode for i in absent if blocks[i].omega2 != 0.0]
    if flexible_absent:
        notes.append("mode(s) " + ", ".join(map(str, flexible_absent))
                     + " do not enter T(s) (c_i = 0 or b_i = 0) and are left out")
    suffix = ("; " + "; ".join(notes)) if notes else ""
    if not kept:
        return LureResult(True, P, "T(s) = 0: trivially positive real" + suffix,
                          "modal certificate", (), 0.0, 0.0)
    if not negative:
        residual = float(np.linalg.norm(P @ B - C.T) / max(np.linalg.norm(C), 1e-300))
        return LureResult(True, P, "positive real: every c_i/b_i > 0, so the certificate "
                          "P_i = (c_i/b_i) diag(ω_i², 1) exists (eq. 4.13)" + suffix,
                          "modal certificate", tuple(sorted(kept)), 0.0, residual)

    # The sign pattern fails. Undamped, such a mode makes Re T(jω_i) → −∞; with the damping
    # it has, the other modes' positive real parts may still cover it: the Riccati route
    # decides, on the damped modes (lossless ones with c_i/b_i > 0 are PR on their own).
    i0 = negative[0]
    m0 = i0 + first_mode
    why = (f"mode {m0} has c_{m0}/b_{m0} = {blocks[i0].c / blocks[i0].b:.4g} < 0 (its term "
           "in T(s) is a negative band-pass filter)")
    if len(negative) > 1:
        why += (", and so do modes " + ", ".join(str(i + first_mode) for i in negative[1:]))
    for i in negative:
        if blocks[i].omega2 == 0.0:
            return LureResult(False, None, f"not positive real: the rigid-body term "
                              f"c_{i + first_mode} b_{i + first_mode}/(s + 1/τ_0) is negative, "
                              "and nothing else contributes at low frequency" + suffix)
        if blocks[i].damping == 0.0:
            return LureResult(False, None, f"not positive real: {why}, and it is undamped "
                              "(Re T(jω) → −∞ at its resonance)" + suffix)
    present = [i for i in range(len(blocks)) if i not in absent]
    lossless = [i for i in present if blocks[i].damping == 0.0]
    damped = [i for i in present if i not in lossless]
    idx = np.array(sorted(k for i in damped for k in blocks[i].states if k in kept))
    ok, P_d, reason, eps, residual = _riccati_test(A[np.ix_(idx, idx)], B[idx], C[:, idx],
                                                   epsilon_rel)
    if not ok:
        return LureResult(False, None, f"not positive real: {why}; {reason}" + suffix,
                          "riccati", (), eps, residual)
    P_all = np.zeros((n, n))
    for i in lossless:
        for k in blocks[i].states:
            P_all[k, k] = P[k, k]
    P_all[np.ix_(idx, idx)] = P_d
    states = sorted(set(idx.tolist()) | {k for i in lossless for k in blocks[i].states
                                        if k in kept})
    return LureResult(True, P_all, f"positive real although {why}: the damping of the modes "
                      "covers it (a P that is not block diagonal exists; Riccati route)" + suffix,
                      "riccati", tuple(states), eps, residual)


# --- helpers for the passivity theorem (eq. 4.13, Theorem 3) ---------------------------------

def drop_hub_angle_state(sys: ct.StateSpace) -> ct.StateSpace:
    """The plant without its hub-angle state q_0, for velocity outputs only.

    No row of A depends on q_0 (its column is zero) and no velocity or strain output reads it,
    so q_0 is unobservable there and its pole at s = 0 stays put under any output feedback:
    leaving it out keeps every transfer function and makes the realization minimal (thesis
    §3.3).

    Parameters
    ----------
    sys : control.StateSpace
        A :func:`beamlab.plant.plant` model (first state ``q0``) with rate or strain outputs.

    Returns
    -------
    control.StateSpace
        The same inputs and outputs on the states q̇_0, q_1, q̇_1, … (named ``<name>_rate``).

    Raises
    ------
    ValueError
        If ``sys`` is not a plant model starting with ``q0``, A depends on q_0, or an output
        reads q_0 (the hub angle or the tip).
    """
    if not isinstance(sys, ct.StateSpace) or not sys.state_labels or sys.state_labels[0] != "q0":
        raise ValueError("sys must be a beamlab.plant model (first state q0)")
    A, B, C, D = sys.A, sys.B, sys.C, sys.D
    if np.abs(A[:, 0]).max() > 0:
        raise ValueError("A depends on q0 (its first column is not zero): q0 cannot be left out")
    reads = [name for name, row in zip(sys.output_labels, C) if row[0] != 0]
    if reads:
        raise ValueError(f"outputs {reads} read the hub angle q0; keep only rate or strain "
                         "outputs (e.g. outputs=['hub_rate', 'gauge0_rate'])")
    return ct.ss(A[1:, 1:], B[1:], C[:, 1:], D, states=sys.state_labels[1:],
                 inputs=sys.input_labels, outputs=sys.output_labels, name=f"{sys.name}_rate")


def feedback_abscissa(sys: ct.StateSpace, gains, output=None) -> np.ndarray:
    """max Re λ of the closed loop u = −k·y for each gain k (static output feedback).

    The spectral abscissa of A − k·B·C_y [1/s]: negative means asymptotically stable. For a
    PR plant and k > 0 (a constant is SPR) the passivity theorem (Theorem 3) keeps it ≤ 0
    for every k: an infinite gain margin.

    Parameters
    ----------
    sys : control.StateSpace
        The plant, single input.
    gains : float or array_like
        The feedback gains k (output units⁻¹ × input units).
    output : str or int, optional
        The output fed back, for a plant with several.

    Returns
    -------
    numpy.ndarray
        max Re λ(A − k B C_y) [1/s] for each gain.

    Raises
    ------
    ValueError
        If ``gains`` is not a 1-D array of finite numbers or the output has a direct
        feedthrough.
    """
    sub = _siso(_as_lti(sys, "sys"), None, output)
    if not isinstance(sub, ct.StateSpace):
        sub = ct.ss(sub)
    k = np.atleast_1d(np.asarray(gains, dtype=float))
    if k.ndim != 1 or np.any(~np.isfinite(k)):
        raise ValueError("gains must be a 1-D array of finite numbers")
    if np.abs(sub.D).max(initial=0.0) > 0:
        raise ValueError("the output has a direct feedthrough D ≠ 0: not supported here")
    BC = sub.B @ sub.C
    return np.array([np.linalg.eigvals(sub.A - g * BC).real.max() for g in k])
