r"""Phase compensation by departure angles (fibre report, Appendix A and sec. 4.1): the
algorithms.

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
read off a plot. Also here, as algorithms taking every choice as an argument: a proof-mass
actuator's pole pair and the angle it takes from a departure (:class:`ActuatorPair`,
:func:`actuator_angle_deg`); the fibre testbed's loop with the position and velocity loops
closed (:func:`loop_system`, :func:`fibre_compensated_poles`, :func:`mode_poles`), the gains
that put its poles where a phase target says (:func:`position_gain_for_pole`,
:func:`required_phases`, :func:`fibre_loop_sign`, :func:`most_damping_gain`,
:func:`velocity_gain_scan`); and the damping along the locus over every stable gain
(:func:`stability_limit`, :func:`damping_scan`).

The report's own choices — its printed transfer functions and their readings, eq. 50's
compensator, the gains, the mode counts, the grids — are in :mod:`beamlab.fibre_report`,
which builds on this module.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np

from .linsys import RootLocus, is_complex, track_branches
from .params import Testbed, check_count, check_value

__all__ = ["wrap_deg", "DAMPED_LIMIT", "DepartureAngles", "departure_angles", "required_phase",
           "compensator_phase", "damping_ratio", "ActuatorPair", "actuator_angle_deg",
           "root_locus", "loop_system", "fibre_compensated_poles", "mode_poles",
           "uncompensated_poles", "fibre_loop_sign", "required_phases",
           "position_gain_for_pole", "most_damping_gain", "VelocityGainScan",
           "velocity_gain_scan", "stability_limit", "DAMPING_READINGS", "DampingScan",
           "damping_scan"]

#: Poles with damping ratio below this are "lightly damped" (App. A: "poles close to the jω
#: axis"); the departure-angle argument (eq. 4) is made for them.
DAMPED_LIMIT = 0.3


def wrap_deg(angle_deg) -> np.ndarray:
    """An angle in degrees wrapped to (−180°, 180°].

    Parameters
    ----------
    angle_deg : float or array_like
        Angles [deg].

    Returns
    -------
    numpy.ndarray
        The same angles in (−180°, 180°].
    """
    a = np.asarray(angle_deg, dtype=float)
    return 180.0 - np.mod(180.0 - a, 360.0)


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
        """Im p_i [rad/s]."""
        return self.poles.imag

    @property
    def damping(self) -> np.ndarray:
        """−Re p_i/|p_i| of each pole."""
        return damping_ratio(self.poles)

    def first(self, n: int) -> "DepartureAngles":
        """The ``n`` lowest-frequency poles and their angles.

        Parameters
        ----------
        n : int
            How many to keep (all if there are fewer).

        Returns
        -------
        DepartureAngles
        """
        return DepartureAngles(self.poles[:n], self.angle_deg[:n], self.gain_sign)


def departure_angles(loop, *, gain_sign: int = 1, max_damping: float = DAMPED_LIMIT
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
    gain_sign : {1, -1}, keyword-only
        The sign of the loop gain k.
    max_damping : float, keyword-only
        Keep poles with ζ below this (default :data:`DAMPED_LIMIT`).

    Returns
    -------
    DepartureAngles
        The kept poles in the upper half plane, by frequency, with their angles.

    Raises
    ------
    ValueError
        For a ``gain_sign`` other than ±1, or a loop that is not SISO.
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


def required_phase(departure_deg, *, desired_deg=180.0) -> np.ndarray:
    """φ_di − φ_i wrapped to (−180°, 180°] (App. A eq. 6, step 3): the phase a compensator
    must add at each pole; negative = lag. Eq. 6: 180 − (−14) = 194 ≡ −166°.

    Parameters
    ----------
    departure_deg : float or array_like
        The departure angles φ_i [deg].
    desired_deg : float or array_like, keyword-only
        The desired angles φ_di [deg] (180°: straight into the left half plane).

    Returns
    -------
    numpy.ndarray
        The phase to add [deg].
    """
    return wrap_deg(np.asarray(desired_deg, float) - np.asarray(departure_deg, float))


def compensator_phase(C, omega_rad_s) -> np.ndarray:
    """arg C(jω) [deg] at the given frequencies [rad/s] (App. A eq. 4), wrapped to
    (−180°, 180°]; evaluated directly, ``C(1j ω)``.

    Parameters
    ----------
    C : control system or (gain, zeros, poles)
        The compensator.
    omega_rad_s : float or array_like
        Frequencies [rad/s].

    Returns
    -------
    numpy.ndarray
        The phases [deg], one per frequency.

    Raises
    ------
    ValueError
        If a frequency is not finite.
    """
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
    """ζ = −Re s/|s| of each pole (1 for a stable real pole, NaN at s = 0).

    Parameters
    ----------
    poles : complex or array_like of complex
        Poles s [1/s].

    Returns
    -------
    numpy.ndarray
        The damping ratios.
    """
    s = np.asarray(poles, dtype=complex)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.abs(s) > 0, -s.real / np.abs(s), np.nan)


# --- a proof-mass actuator's pole pair --------------------------------------------------------

@dataclass(frozen=True)
class ActuatorPair:
    """A proof-mass actuator's pole pair, s² + 2ζ_a ω_a s + ω_a² (ω_a [rad/s], ζ_a).

    A proof mass m driven by a force relative to the structure puts F = m s²/(s² + 2ζ_a ω_a s +
    ω_a²) times the command on the structure; with a rate output this is the s³ of App. A
    eq. 5, and the denominator the printed eq. 5 lacks (which is why, printed, it is improper).

    Raises
    ------
    ValueError
        For a non-positive frequency or a damping ratio outside (0, 1).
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


# --- the fibre testbed's loop (sec. 4.1) ------------------------------------------------------

def loop_system(params: Testbed, n_modes: int, *, kp_v_rad: float, kv_v_s_rad: float,
                compensator=None) -> ct.StateSpace:
    """The SISO loop from the compensator's voltage v to the (compensated) fibre signal, with
    the position and velocity loops closed: P_v→fibre(s), times C(s) if given (sec. 4.1).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("vt_fiber1989")``.
    n_modes : int
        Clamped-free modes of the model (:func:`beamlab.fibre.fibre_plant`).
    kp_v_rad, kv_v_s_rad : float, keyword-only
        Position [V/rad] and velocity [V s/rad] gains (:func:`beamlab.fibre.pd_loop`).
    compensator : control system, optional, keyword-only
        C(s) in series before the plant; None for the uncompensated loop.

    Returns
    -------
    control.StateSpace
        Input ``v`` [V], output ``fibre`` (the tip slope, rad, with K_o = 1).
    """
    from .fibre import fibre_plant, pd_loop
    cl = pd_loop(fibre_plant(params, n_modes), kp_v_rad=kp_v_rad, kv_v_s_rad=kv_v_s_rad)
    sys = ct.ss(cl.A, cl.B[:, 1:2], cl.C[list(cl.output_labels).index("fibre"):][:1],
                0, states=list(cl.state_labels), inputs=["v"], outputs=["fibre"],
                name="P_fibre")
    if compensator is None:
        return sys
    return ct.series(ct.ss(compensator), sys)


def fibre_compensated_poles(params: Testbed, n_modes: int, *, kp_v_rad: float,
                            kv_v_s_rad: float, loop_gain: float, compensator) -> np.ndarray:
    """Closed-loop poles with the fibre loop v = −k C(s) fibre closed (sorted by |Im|).

    Parameters
    ----------
    params : Testbed
    n_modes : int
        Clamped-free modes of the model.
    kp_v_rad, kv_v_s_rad : float, keyword-only
        Position [V/rad] and velocity [V s/rad] gains.
    loop_gain : float, keyword-only
        k of the fibre loop [V s/rad for eq. 50's G, which is in 1/s].
    compensator : control system, keyword-only
        C(s) (the report's: :func:`beamlab.fibre_report.compensator`).

    Returns
    -------
    numpy.ndarray
        Every closed-loop pole [1/s], by |Im s|.
    """
    loop = loop_system(params, n_modes, kp_v_rad=kp_v_rad, kv_v_s_rad=kv_v_s_rad,
                       compensator=compensator)
    A, B, C = (np.asarray(m, float) for m in (loop.A, loop.B, loop.C))
    ev = np.linalg.eigvals(A - loop_gain * B @ C)
    return ev[np.argsort(np.abs(ev.imag) + 1e-12 * np.abs(ev))]


def mode_poles(ev, n: int) -> np.ndarray:
    """The ``n`` lowest-frequency lightly damped upper-half-plane poles, by frequency.

    Parameters
    ----------
    ev : array_like of complex
        Poles (eigenvalues) [1/s].
    n : int
        How many to return.

    Returns
    -------
    numpy.ndarray
        The poles with Im s > 0 and ζ < :data:`DAMPED_LIMIT`, lowest Im s first.

    Raises
    ------
    ValueError
        If there are fewer than ``n`` of them.
    """
    ev = np.asarray(ev, dtype=complex)
    up = ev[is_complex(ev) & (ev.imag > 0) & (damping_ratio(ev) < DAMPED_LIMIT)]
    up = up[np.argsort(up.imag)]
    if up.size < n:
        raise ValueError(f"only {up.size} lightly damped pole pairs, {n} wanted")
    return up[:n]


def uncompensated_poles(params: Testbed, n_modes: int, *, kp_v_rad: float, kv_v_s_rad: float,
                        count: int = 2) -> np.ndarray:
    """The ``count`` lowest lightly damped poles with the position and velocity loops closed.

    Parameters
    ----------
    params : Testbed
    n_modes : int
        Clamped-free modes of the model.
    kp_v_rad, kv_v_s_rad : float, keyword-only
        Position [V/rad] and velocity [V s/rad] gains.
    count : int, keyword-only
        How many poles (the phase targets of sec. 4.1 name two).

    Returns
    -------
    numpy.ndarray
        The poles [1/s], lowest frequency first (:func:`mode_poles`).
    """
    loop = loop_system(params, n_modes, kp_v_rad=kp_v_rad, kv_v_s_rad=kv_v_s_rad)
    return mode_poles(np.linalg.eigvals(np.asarray(loop.A)), count)


def fibre_loop_sign(params: Testbed, n_modes: int, *, kp_v_rad: float,
                    kv_v_s_rad: float) -> int:
    """The fibre-loop sign for which mode 1 needs added phase (lead), as the report's does.

    Parameters
    ----------
    params : Testbed
    n_modes : int
    kp_v_rad, kv_v_s_rad : float, keyword-only
        Position [V/rad] and velocity [V s/rad] gains.

    Returns
    -------
    int
        +1 or −1.
    """
    loop = loop_system(params, n_modes, kp_v_rad=kp_v_rad, kv_v_s_rad=kv_v_s_rad)
    d = departure_angles(loop, gain_sign=1)
    return 1 if required_phase(d.angle_deg[0]) > 0 else -1


def required_phases(params: Testbed, n_modes: int, *, kp_v_rad: float,
                    kv_v_s_rad: float) -> np.ndarray:
    """Phase to add at each lightly damped pole for a 180° departure (App. A eq. 6), for the
    sign of :func:`fibre_loop_sign`.

    Parameters
    ----------
    params : Testbed
    n_modes : int
    kp_v_rad, kv_v_s_rad : float, keyword-only
        Position [V/rad] and velocity [V s/rad] gains.

    Returns
    -------
    numpy.ndarray
        The phases [deg], lowest-frequency pole first.
    """
    loop = loop_system(params, n_modes, kp_v_rad=kp_v_rad, kv_v_s_rad=kv_v_s_rad)
    sign = fibre_loop_sign(params, n_modes, kp_v_rad=kp_v_rad, kv_v_s_rad=kv_v_s_rad)
    return required_phase(departure_angles(loop, gain_sign=sign).angle_deg)


def position_gain_for_pole(params: Testbed, n_modes: int, *, kv_v_s_rad: float,
                           first_pole_rad_s: float,
                           bracket_v_rad: tuple[float, float] = (30.0, 1000.0)) -> float:
    """k_p [V/rad] that puts the first lightly damped pair at Im s = ``first_pole_rad_s``.

    Parameters
    ----------
    params : Testbed
    n_modes : int
    kv_v_s_rad : float, keyword-only
        The velocity gain [V s/rad].
    first_pole_rad_s : float, keyword-only
        The target Im s [rad/s].
    bracket_v_rad : (float, float), keyword-only
        The k_p interval searched [V/rad] (Brent's method, to 1e-10).

    Returns
    -------
    float
        k_p [V/rad].
    """
    from scipy.optimize import brentq
    return brentq(lambda kp: uncompensated_poles(params, n_modes, kp_v_rad=kp,
                                                 kv_v_s_rad=kv_v_s_rad)[0].imag
                  - first_pole_rad_s, *bracket_v_rad, xtol=1e-10)


def most_damping_gain(params: Testbed, n_modes: int, *, kp_v_rad: float, kv_v_s_rad: float,
                      compensator, gain_sign: int, k_max: float, n_gains: int = 1501
                      ) -> float:
    """The fibre-loop gain k at which mode 1's damping ratio is largest (a rule, no published
    number; see :func:`beamlab.fibre_report.infer_report_gains`).

    Along the locus mode 1's damping ratio rises, peaks, then falls to zero where the branch
    crosses into the right half plane; the branch is followed on a grid of ``n_gains`` gains
    up to ``k_max`` (tracked, :func:`root_locus`), and the peak polished (bounded Brent).

    Parameters
    ----------
    params : Testbed
    n_modes : int
    kp_v_rad, kv_v_s_rad : float, keyword-only
        Position [V/rad] and velocity [V s/rad] gains.
    compensator : control system, keyword-only
        C(s) of the fibre loop.
    gain_sign : {1, -1}, keyword-only
        The sign of k (:func:`fibre_loop_sign`).
    k_max : float, keyword-only
        The largest |k| of the grid [V s/rad].
    n_gains : int, keyword-only
        Grid points from 0 to ``k_max``.

    Returns
    -------
    float
        k [V s/rad], of sign ``gain_sign``.

    Raises
    ------
    ValueError
        If mode 1's damping has no maximum inside the grid's stable gains.
    """
    from scipy.optimize import minimize_scalar
    first = uncompensated_poles(params, n_modes, kp_v_rad=kp_v_rad, kv_v_s_rad=kv_v_s_rad)[0]

    def zeta1(k):
        return damping_ratio(mode_poles(fibre_compensated_poles(
            params, n_modes, kp_v_rad=kp_v_rad, kv_v_s_rad=kv_v_s_rad,
            loop_gain=gain_sign * k, compensator=compensator), 1))[0]

    loop = loop_system(params, n_modes, kp_v_rad=kp_v_rad, kv_v_s_rad=kv_v_s_rad,
                       compensator=compensator)
    gains = np.linspace(0.0, k_max, n_gains) * gain_sign
    rl = root_locus(loop, gains)
    start = rl.poles[0]
    j = int(np.argmin(np.where(start.imag > 0, np.abs(start - first), np.inf)))
    z = damping_ratio(rl.poles[:, j])
    i = int(np.argmax(np.where(np.max(rl.poles.real, axis=1) < 0, z, -np.inf)))
    if i in (0, gains.size - 1):
        raise ValueError(f"mode 1's damping has no interior maximum for |k| up to {k_max} "
                         "V s/rad")
    res = minimize_scalar(lambda k: -zeta1(k), bounds=(abs(gains[i - 1]), abs(gains[i + 1])),
                          method="bounded", options={"xatol": 1e-9})
    return float(gain_sign * res.x)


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


def velocity_gain_scan(params: Testbed, n_modes: int, *, first_pole_rad_s: float,
                       kv_v_s_rad) -> VelocityGainScan:
    """The second pole's frequency and the phases to add, over velocity gains (sec. 4.1),
    k_p re-solved at each for the first pole's frequency (:func:`position_gain_for_pole`).

    Parameters
    ----------
    params : Testbed
    n_modes : int
    first_pole_rad_s : float, keyword-only
        Im s of the first lightly damped pair [rad/s] that fixes k_p.
    kv_v_s_rad : sequence of float, keyword-only
        The velocity gains [V s/rad] (sorted, duplicates dropped).

    Returns
    -------
    VelocityGainScan

    Raises
    ------
    ValueError
        For a non-positive velocity gain.
    """
    kvs = np.unique([check_value("kv_v_s_rad", float(v), "positive", "V s/rad")
                     for v in kv_v_s_rad])
    kps, w2, req = [], [], []
    for kv in kvs:
        kp = position_gain_for_pole(params, n_modes, kv_v_s_rad=kv,
                                    first_pole_rad_s=first_pole_rad_s)
        kps.append(kp)
        w2.append(uncompensated_poles(params, n_modes, kp_v_rad=kp, kv_v_s_rad=kv)[1].imag)
        req.append(required_phases(params, n_modes, kp_v_rad=kp, kv_v_s_rad=kv)[:2])
    return VelocityGainScan(float(first_pole_rad_s), kvs, np.array(kps), np.array(w2),
                            np.array(req))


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
        The sign of k.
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
        """Each mode's damping ratio at k = 0."""
        return self.zeta[0]

    def change(self, reading: str) -> np.ndarray:
        """Each mode's damping change [%] at each gain: ``"points"`` 100 (ζ − ζ_u) or
        ``"relative"`` 100 (ζ/ζ_u − 1), the two readings of "an increase of 16 % in damping".

        Parameters
        ----------
        reading : {"points", "relative"}
            One of :data:`DAMPING_READINGS`.

        Returns
        -------
        numpy.ndarray
            Shape (gains, modes).

        Raises
        ------
        ValueError
            For an unknown reading.
        """
        if reading == "points":
            return 100.0 * (self.zeta - self.zeta[0])
        if reading == "relative":
            return 100.0 * (self.zeta / self.zeta[0] - 1.0)
        raise ValueError(f"reading = {reading!r}: one of {DAMPING_READINGS}")

    def change_range(self, mode: int, reading: str) -> tuple[float, float]:
        """(lo, hi) of one mode's change [%] over the stable gains (k = 0 included).

        Parameters
        ----------
        mode : int
            The mode, from 1.
        reading : {"points", "relative"}

        Returns
        -------
        (float, float)
        """
        c = self.change(reading)[:, mode - 1]
        return float(c.min()), float(c.max())

    def ratio(self, reading: str, modes: tuple[int, int] = (1, 2)) -> np.ndarray:
        """change(mode b)/change(mode a) at each gain where both modes gain damping (NaN
        elsewhere): independent of the gain's scale, the test of "16 % and 28 %".

        Parameters
        ----------
        reading : {"points", "relative"}
        modes : (int, int)
            Modes a and b, from 1.

        Returns
        -------
        numpy.ndarray
            One ratio per gain.
        """
        c = self.change(reading)
        a, b = c[:, modes[0] - 1], c[:, modes[1] - 1]
        both = (a > 0) & (b > 0)
        return np.where(both, b / np.where(both, a, 1.0), np.nan)

    def ratio_range(self, reading: str, modes: tuple[int, int] = (1, 2)) -> tuple[float, float]:
        """(lo, hi) of :meth:`ratio` over the gains at which both modes gain damping.

        Parameters
        ----------
        reading : {"points", "relative"}
        modes : (int, int)
            Modes a and b, from 1.

        Returns
        -------
        (float, float)

        Raises
        ------
        ValueError
            If the two modes never both gain damping.
        """
        r = self.ratio(reading, modes)
        if np.all(np.isnan(r)):
            raise ValueError(f"modes {modes} never both gain damping under {reading!r}")
        return float(np.nanmin(r)), float(np.nanmax(r))

    def gain_for_change(self, mode: int, value: float, reading: str) -> float:
        """The smallest stable gain |k| at which ``mode``'s change reaches ``value`` [%]
        (linear interpolation on the grid); NaN if no stable gain does.

        Parameters
        ----------
        mode : int
            The mode, from 1.
        value : float
            The change [%, or points].
        reading : {"points", "relative"}

        Returns
        -------
        float
        """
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
        """One mode's change [%] at |k| = ``gain`` (interpolated on the grid).

        Parameters
        ----------
        gain : float
            |k|, in the loop gain's unit.
        mode : int
            The mode, from 1.
        reading : {"points", "relative"}

        Returns
        -------
        float
        """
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
        The sign of k.
    n_gains : int, keyword-only
        Grid points from 0 to the stability limit.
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

