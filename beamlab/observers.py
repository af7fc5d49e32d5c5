r"""State observers for the synthesized SPR loop, and what unmodelled modes do to it (thesis §4.6).

The SPR output :math:`\hat y_{spr} = C_{spr}\hat x_1` (eq. 4.48) needs the whole state of the
design model, but the testbed measures only the hub angle and strain gauge #0 (AD units). The
thesis designs three observers on a design model of the rigid body and :math:`k_1` flexible
modes, :math:`[A_1, B_1, C_1]` of the partition (eq. 4.44, :func:`beamlab.split_modes`), and
tests them on a plant with :math:`k_2` further modes :math:`[A_2, B_2, C_2]`:

1. full-state pole placement, 2. full-state LQE (Kalman), eqs 4.49–4.50, written here in the
   usual sign convention :math:`\dot{\hat x}_1 = A_1\hat x_1 + B_1u + L(y - C_1\hat x_1)`, so
   the error :math:`e = \hat x_1 - x_1` obeys :math:`\dot e = (A_1 - LC_1)e + LC_2x_2`. The
   thesis writes :math:`+L(\hat y - y)` and :math:`A_o = A_1 + LC_1` (4.57): its L is minus
   this module's;
3. the reduced-order Luenberger observer (eqs 4.67–4.70): :math:`\dot z = A_{ro}z + Eu + Gy`,
   :math:`TA_1 - A_{ro}T = GC_1`, :math:`E = TB_1`, and
   :math:`\hat x_1 = [C_1; T]^{-1}[y; z]` (4.68).

With the PD law :math:`u = r - K_{pd}\hat x_1` (4.46–4.47) the ideal transfer function from
the torque reference to the synthesized output is :math:`C_{spr}(sI - A_{1pd})^{-1}B_1`
(4.53, :math:`A_{1pd} = A_1 - B_1K_{pd}`, 4.55); with the unmodelled modes present the
observer error is driven by :math:`x_2` (4.58–4.61, 4.71–4.76) and the actual response
(4.62) differs. :func:`synthesized_output_tf` computes both from one explicit closed-loop
state space (plant with all modes + observer + PD law) rather than from the nested transfer
functions of eq. 4.62, which it equals.

The thesis does not print its observer poles or noise intensities ("each observer was
designed through trial and error", §5.2); every choice here is the caller's.

The thesis's observer problem (k_1 = 3 design modes, the hub angle and gauge #0 as sensors,
Table 4.1's PD law, Table 4.3's SPR rows) and the scan over its unprinted choices are the
published design's, in :mod:`beamlab.thesis` (``design_setup``, ``thesis_observer``,
``observer_scan``); this module is generic: every design model, pole and gain is an argument.
"""
from __future__ import annotations

import warnings
from collections import Counter
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg as sla
from scipy.signal import place_poles

from .cache import persistent
from .linsys import modal_frequency_response, pole_tolerance
from .params import check_count

__all__ = ["FullStateObserver", "ReducedOrderObserver", "SynthesizedResponse", "pole_pairs",
           "place_observer", "lqe_observer", "reduced_order_observer", "observer_closed_loop",
           "synthesized_output_tf", "ideal_output_system", "max_relative_distortion",
           "rhp_zero_count", "modal_response", "unmodelled_mode_poles", "OBSERVER_KINDS",
           "PLACE_MAXITER"]

#: The three observers of §4.6: full-state pole placement, full-state LQE, reduced order.
OBSERVER_KINDS = ("place", "lqe", "reduced")
#: Sweeps of scipy's YT pole placement by default (``scipy.signal.place_poles``'s own default,
#: as ``control.place`` uses it).
PLACE_MAXITER = 30


def pole_pairs(omega_rad_s, zeta: float) -> list[complex]:
    """Complex-conjugate pole pairs −ζω ± jω√(1−ζ²) of given natural frequencies and damping.

    Parameters
    ----------
    omega_rad_s : float or array_like
        Natural frequencies ω [rad/s], one pair each.
    zeta : float
        Damping ratio of every pair, 0 < ζ < 1.

    Returns
    -------
    list of complex
        The poles [rad/s], pair by pair (upper half-plane first).

    Raises
    ------
    ValueError
        If ``zeta`` is not strictly between 0 and 1.
    """
    if not 0 < zeta < 1:
        raise ValueError(f"zeta = {zeta!r}: a complex pole pair needs 0 < zeta < 1")
    out: list[complex] = []
    for w in np.atleast_1d(np.asarray(omega_rad_s, dtype=float)):
        s = complex(-zeta * w, w * np.sqrt(1 - zeta**2))
        out += [s, s.conjugate()]
    return out


# --- validation -------------------------------------------------------------------------------

def _design_matrices(design: ct.StateSpace):
    if not isinstance(design, ct.StateSpace):
        raise ValueError(f"design = {type(design).__name__}: a control.StateSpace design model "
                         "(split_modes(plant(...), k1).modelled with the sensor outputs) is "
                         "needed")
    if design.ninputs != 1:
        raise ValueError(f"design has {design.ninputs} inputs: the observers here take one "
                         "(the motor command u)")
    if np.any(np.asarray(design.D) != 0):
        raise ValueError("design has a nonzero D: the observers assume strictly proper "
                         "sensors (D = 0)")
    return (np.asarray(design.A, float), np.asarray(design.B, float),
            np.asarray(design.C, float))


def _fmt(s: complex) -> str:
    s = complex(s)
    return f"{s.real:.6g}" if s.imag == 0 else f"{s.real:.6g}{s.imag:+.6g}j"


def _check_poles(poles, count: int, rank: int, what: str, why: str) -> np.ndarray:
    """Poles as a complex array, or a ValueError saying what is wrong with them (rad/s)."""
    ev = np.atleast_1d(np.asarray(poles, dtype=complex)).ravel()
    if ev.size != count:
        raise ValueError(f"poles: {ev.size} given, but the {what} needs exactly {count} "
                         "(rad/s)")
    for s in ev:
        if not np.isfinite(s):
            raise ValueError(f"poles contains {_fmt(s)} rad/s: poles must be finite")
        if not s.real < 0:
            raise ValueError(f"pole {_fmt(s)} rad/s is not in the open left half-plane: the "
                             "observer error would not decay")
    tol = pole_tolerance(ev)
    for s in ev[np.abs(ev.imag) > tol]:
        n_s = np.sum(np.abs(ev - s) <= tol)
        n_c = np.sum(np.abs(ev - np.conj(s)) <= tol)
        if n_s != n_c:
            raise ValueError(f"pole {_fmt(s)} rad/s has no matching conjugate "
                             f"{_fmt(np.conj(s))} rad/s: a real observer needs conjugate pairs")
    # Snap near-conjugates onto exact pairs and near-real poles onto the real axis.
    ev = np.where(np.abs(ev.imag) <= tol, ev.real + 0j, ev)
    counts = Counter(np.round(ev, 9).tolist())
    worst, m = max(counts.items(), key=lambda kv: kv[1])
    if m > rank:
        raise ValueError(f"pole {_fmt(worst)} rad/s is repeated {m} times, more than the "
                         f"{rank} independent sensor outputs (rank of C_1): {why}")
    return ev


def _real_block_diag(ev: np.ndarray) -> np.ndarray:
    """A real matrix with eigenvalues ``ev`` (conjugate pairs as [[a, b], [−b, a]] blocks)."""
    blocks, used = [], np.zeros(ev.size, bool)
    for i, s in enumerate(ev):
        if used[i]:
            continue
        used[i] = True
        if s.imag == 0:
            blocks.append(np.array([[s.real]]))
            continue
        j = next(k for k in range(ev.size) if not used[k]
                 and abs(ev[k] - np.conj(s)) <= 1e-9 * max(1.0, abs(s)))
        used[j] = True
        a, b = s.real, abs(s.imag)
        blocks.append(np.array([[a, b], [-b, a]]))
    return sla.block_diag(*blocks)


def _observer_state_space(A, B, C, D, design: ct.StateSpace, states, name: str
                          ) -> ct.StateSpace:
    """The observer as a state space: inputs ``[u, *sensors]``, outputs ``<state>_hat``."""
    u_name = design.input_labels[0]
    return ct.ss(A, B, C, D, states=states, inputs=[u_name] + list(design.output_labels),
                 outputs=[f"{s}_hat" for s in design.state_labels], name=name)


# --- the observers ----------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class FullStateObserver:
    """A full-state observer (eqs 4.49–4.50): x̂' = A_1x̂ + B_1u + L(y − C_1x̂).

    ``sys`` has inputs ``[u, *sensors]`` and outputs ``x̂`` (one per design state, named
    ``<state>_hat``); ``poles`` are the eigenvalues of A_1 − LC_1 [rad/s]; ``kind`` is
    ``"place"`` or ``"lqe"``; ``P`` is the LQE error covariance (None for placement).
    """

    kind: str
    design: ct.StateSpace
    L: np.ndarray
    sys: ct.StateSpace
    poles: np.ndarray
    P: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class ReducedOrderObserver:
    """The reduced-order Luenberger observer (eqs 4.67–4.70).

    ż = A_ro z + E u + G y, T A_1 − A_ro T = G C_1, E = T B_1, x̂ = [C_1; T]⁻¹[y; z] (4.68).
    ``sys`` has inputs ``[u, *sensors]``, states ``z*`` and outputs x̂; ``poles`` are the
    eigenvalues of A_ro [rad/s]; ``M`` = [C_1; T]⁻¹.
    """

    design: ct.StateSpace
    A_ro: np.ndarray
    G: np.ndarray
    T: np.ndarray
    E: np.ndarray
    M: np.ndarray
    sys: ct.StateSpace
    poles: np.ndarray


@persistent
def _yt_gain(A: np.ndarray, C: np.ndarray, poles: np.ndarray, maxiter: int) -> np.ndarray:
    """L of the dual placement, ``place_poles(Aᵀ, Cᵀ, poles, method="YT").gain_matrix.T``:
    stored on disk (:func:`beamlab.cache.persistent`), the YT sweeps being the slow part of
    chapter 7's scans (some 30–90 ms a design)."""
    return place_poles(A.T, C.T, poles, method="YT", maxiter=maxiter).gain_matrix.T


def place_observer(design: ct.StateSpace, poles, *,
                   maxiter: int = PLACE_MAXITER) -> FullStateObserver:
    """Full-state observer by pole placement (eqs 4.49–4.50): L from the dual problem,
    ``scipy.signal.place_poles(A_1ᵀ, C_1ᵀ, poles, method="YT")`` (as ``control.place``).

    Parameters
    ----------
    design : control.StateSpace
        The design model [A_1, B_1, C_1] (eq. 4.44) with the sensor outputs only (the thesis:
        ``hub_angle`` and ``gauge0``, AD units).
    poles : sequence of complex
        The 2(k_1 + 1) eigenvalues of A_1 − LC_1 [rad/s]: stable, complex ones in conjugate
        pairs, none repeated more than rank(C_1) times.
    maxiter : int, keyword-only
        Sweeps of the YT iteration (default :data:`PLACE_MAXITER`, scipy's). With two
        sensors the poles leave L free and YT spends the freedom on robustness: fewer sweeps
        (faster) give another L for the same poles.

    Returns
    -------
    FullStateObserver
        ``kind="place"``, with the gain L and the observer's state space.

    Raises
    ------
    ValueError
        For a wrong number of poles, an unstable or unpaired pole, a multiplicity above
        rank(C_1), a ``maxiter`` that is not a whole number ≥ 1, or poles the placement
        misses (an unobservable design model, or gains too large to place them accurately).
    """
    A, B, C = _design_matrices(design)
    check_count("maxiter", maxiter, minimum=1, unit="sweeps", rule="a whole number ≥ 1")
    ev = _check_poles(poles, A.shape[0], np.linalg.matrix_rank(C), "full-state observer",
                      "the YT placement cannot give a pole a multiplicity above rank(C_1)")
    with warnings.catch_warnings():
        # place's YT iteration may warn that its *robustness* objective did not converge;
        # the poles themselves are checked below.
        warnings.filterwarnings("ignore", message="Convergence was not reached")
        L = _yt_gain(A, C, np.asarray(ev), int(maxiter))
    A_o = A - L @ C
    got = np.linalg.eigvals(A_o)
    far = max(np.min(np.abs(got - s)) / max(1.0, abs(s)) for s in ev)
    if far > 1e-6:
        raise ValueError(f"pole placement missed the requested poles by {far:.2g} (relative): "
                         "the design model may not be observable from these sensors, or the "
                         "gains are too large to place them accurately")
    sys = _observer_state_space(A_o, np.hstack([B, L]), np.eye(A.shape[0]),
                       np.zeros((A.shape[0], 1 + C.shape[0])), design,
                       [f"{s}_hat" for s in design.state_labels], "place_observer")
    return FullStateObserver("place", design, L, sys, got)


def lqe_observer(design: ct.StateSpace, process_noise, sensor_noise) -> FullStateObserver:
    """Full-state Kalman observer (LQE, eqs 4.49–4.50) from ``control.lqe``.

    Parameters
    ----------
    design : control.StateSpace
        As for :func:`place_observer`.
    process_noise : float
        Intensity of white noise added to the command u [(AD units)²·s]; it enters through
        B_1 (the noise input matrix of ``lqe`` is B_1), i.e. an unknown torque disturbance.
    sensor_noise : float or sequence
        Intensity of each sensor's white noise [(AD units)²·s], one value for all or one per
        sensor output; the sensor noise covariance is diagonal.

    Raises
    ------
    ValueError
        If an intensity is not positive and finite, or the count does not match the sensors.

    Returns
    -------
    FullStateObserver
        ``kind="lqe"``, with the Kalman gain L and the error covariance ``P``.
    """
    A, B, C = _design_matrices(design)
    q = np.asarray(process_noise, dtype=float)
    if q.ndim != 0 or not (np.isfinite(q) and q > 0):
        raise ValueError(f"process_noise = {process_noise!r} (AD units)²·s: must be one "
                         "positive, finite intensity")
    r = np.asarray(sensor_noise, dtype=float)
    r = np.full(C.shape[0], float(r)) if r.ndim == 0 else r.ravel()
    if r.size != C.shape[0]:
        raise ValueError(f"sensor_noise has {r.size} values for {C.shape[0]} sensor outputs "
                         f"({', '.join(design.output_labels)})")
    bad = ~np.isfinite(r) | (r <= 0)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"sensor_noise[{i}] = {r[i]!r} (AD units)²·s for "
                         f"{design.output_labels[i]!r}: intensities must be positive")
    # Noise input matrix B_1·√q with unit intensity: the same model as (B_1, q), and
    # G·Gᵀ is exactly symmetric (B_1·q·B_1ᵀ need not be, in floating point).
    L, P, _ = ct.lqe(A, B * np.sqrt(float(q)), C, np.eye(1), np.diag(r))
    L = np.asarray(L)
    A_o = A - L @ C
    sys = _observer_state_space(A_o, np.hstack([B, L]), np.eye(A.shape[0]),
                       np.zeros((A.shape[0], 1 + C.shape[0])), design,
                       [f"{s}_hat" for s in design.state_labels], "lqe_observer")
    return FullStateObserver("lqe", design, L, sys, np.linalg.eigvals(A_o), np.asarray(P))


def reduced_order_observer(design: ct.StateSpace, poles, G=None) -> ReducedOrderObserver:
    """The reduced-order Luenberger observer of eqs 4.67–4.70.

    A_ro is the real block-diagonal matrix with eigenvalues ``poles``; T solves the Sylvester
    equation T A_1 − A_ro T = G C_1 (4.69, ``scipy.linalg.solve_sylvester``), E = T B_1 (4.70)
    and x̂ = [C_1; T]⁻¹[y; z] (4.68).

    Parameters
    ----------
    design : control.StateSpace
        As for :func:`place_observer` (p sensor outputs, n = 2(k_1 + 1) states).
    poles : sequence of complex
        The n − p eigenvalues of A_ro [rad/s] (stable, conjugate pairs, none repeated more
        than p times, none equal to an eigenvalue of A_1, or T would not be unique).
    G : array (n − p, p), optional
        The output injection. Default: a row of ones for each real pole (its first
        occurrence; the j-th repeat gets the j-th unit row, so (A_ro, G) stays
        controllable) and for each complex block [1, …, 1] over [0, …, 0].

    Returns
    -------
    ReducedOrderObserver

    Raises
    ------
    ValueError
        For bad poles (as :func:`place_observer`), a pole shared with A_1, a G of the wrong
        shape, or a singular [C_1; T].
    """
    A, B, C = _design_matrices(design)
    n, p = A.shape[0], C.shape[0]
    if np.linalg.matrix_rank(C) != p:
        raise ValueError(f"the {p} sensor rows of C_1 are not independent: the reduced-order "
                         "observer needs rank(C_1) = number of sensors")
    ev = _check_poles(poles, n - p, p, "reduced-order observer (states minus sensors)",
                      "with more repeats (A_ro, G) cannot be controllable and [C_1; T] "
                      "would be singular")
    plant_ev = np.linalg.eigvals(A)
    for s in ev:
        if np.min(np.abs(plant_ev - s)) <= 1e-9 * max(1.0, abs(s)):
            raise ValueError(f"pole {_fmt(s)} rad/s is an eigenvalue of A_1: the Sylvester "
                             "equation T A_1 − A_ro T = G C_1 (4.69) has no unique solution")
    # Canonical order: each real pole, then each pair as (a + jb, a − jb); A_ro and the
    # default G are built from the same order so that G's rows meet their blocks.
    ev = np.concatenate([ev[ev.imag == 0],
                         np.ravel([[s, np.conj(s)] for s in ev[ev.imag > 0]])]).astype(complex)
    A_ro = _real_block_diag(ev)
    if G is None:
        G = np.zeros((n - p, p))
        seen: Counter = Counter()
        i = 0
        while i < ev.size:
            key = complex(np.round(ev[i], 9))
            j = seen[key]
            seen[key] += 1
            G[i] = 1.0 if j == 0 else np.eye(p)[j % p]
            i += 1 if ev[i].imag == 0 else 2     # a complex block: one nonzero row suffices
    G = np.asarray(G, dtype=float)
    if G.shape != (n - p, p):
        raise ValueError(f"G has shape {G.shape}; it must be ({n - p}, {p})")
    # T A_1 − A_ro T = G C_1  ⇔  (−A_ro) T + T A_1 = G C_1 (scipy's AX + XB = Q).
    T = sla.solve_sylvester(-A_ro, A, G @ C)
    CT = np.vstack([C, T])
    cond = np.linalg.cond(CT)
    if not np.isfinite(cond) or cond > 1e12:
        raise ValueError(f"[C_1; T] is singular (condition number {cond:.3g}): choose other "
                         "poles or another G (eq. 4.68 needs it invertible)")
    M = np.linalg.inv(CT)
    E = T @ B
    M_y, M_z = M[:, :p], M[:, p:]
    sys = _observer_state_space(A_ro, np.hstack([E, G]), M_z, np.hstack([np.zeros((n, 1)), M_y]),
                       design, [f"z{i}" for i in range(n - p)], "reduced_order_observer")
    return ReducedOrderObserver(design, A_ro, G, T, E, M, sys, np.linalg.eigvals(A_ro))


# --- the synthesized output with unmodelled modes (eqs 4.51–4.66, 4.71–4.76) -------------------

@dataclass(frozen=True, eq=False)
class SynthesizedResponse:
    r"""Torque reference → synthesized SPR output, actual and ideal (eqs 4.53, 4.62, 4.66).

    ``actual`` and ``ideal`` are complex responses at ``omega_rad_s`` [rad/s] in controller
    units (C_spr AD units per AD unit of reference); ``closed_loop`` is the interconnection
    (plant with all modes + observer + PD law) with input ``reference`` and output
    ``spr_output``; ``ideal_sys`` is :math:`C_{spr}(sI - A_{1pd})^{-1}B_1`.

    ``figure_of_merit`` is eq. 4.66, :math:`\inf_\omega \mathrm{Re}\,T(j\omega)` over the
    given grid, unnormalised (controller units); ``figure_of_merit_normalised`` divides it by
    :math:`\max_\omega |T_{ideal}(j\omega)|` on the same grid, so that −1 means a response
    as far into the left half-plane as the ideal one is large, and values ≥ 0 mean the actual
    response stays positive real on the grid.
    """

    omega_rad_s: np.ndarray
    actual: np.ndarray
    ideal: np.ndarray
    closed_loop: ct.StateSpace
    ideal_sys: ct.StateSpace
    figure_of_merit: float
    figure_of_merit_normalised: float
    closed_loop_poles: np.ndarray

    @property
    def stable(self) -> bool:
        """Whether the closed loop (plant with all modes, observer, PD law) is stable.

        When it is not (observer spillover into the unmodelled modes), ``actual`` is still
        the transfer function of eq. 4.62 on s = jω, but no longer a measurable steady-state
        response.
        """
        return bool(np.all(self.closed_loop_poles.real < 0))


def _check_loop_inputs(plant_true: ct.StateSpace, k1, observer, K_pd, C_spr):
    if not isinstance(observer, (FullStateObserver, ReducedOrderObserver)):
        raise ValueError(f"observer = {type(observer).__name__}: pass the result of "
                         "place_observer, lqe_observer or reduced_order_observer")
    n1 = observer.design.nstates
    check_count("k1", k1, minimum=n1 / 2 - 1, maximum=n1 / 2 - 1,        # 2 (k1 + 1) = n1
                rule=f"the observer's design model has {n1} states, i.e. k1 = {n1 // 2 - 1}")
    if plant_true.nstates < n1:
        raise ValueError(f"plant_true has {plant_true.nstates} states, fewer than the design "
                         f"model's {n1}")
    sensors = list(observer.design.output_labels)
    missing = [s for s in sensors if s not in plant_true.output_labels]
    if missing:
        raise ValueError(f"plant_true lacks the observer's sensor outputs {missing}")
    K = np.ravel(np.asarray(K_pd, dtype=float))
    c = np.ravel(np.asarray(C_spr, dtype=float))
    for name, v in (("K_pd", K), ("C_spr", c)):
        if v.size != n1:
            raise ValueError(f"{name} has {v.size} entries; the design model has {n1} states")
    return sensors, K, c


def observer_closed_loop(plant_true: ct.StateSpace, k1: int, observer, K, C_out
                         ) -> ct.StateSpace:
    r"""The loop plant + observer + state feedback on the estimate, u = r − K x̂, as one
    state space with input ``reference`` and output ``spr_output`` = C_out·x̂.

    States [x (all modes of ``plant_true``); observer states]. With ``K`` the PD row
    (eq. 4.46) this is the loop of eq. 4.62 whose r → ŷ_spr response
    :func:`synthesized_output_tf` evaluates; with ``K`` = PD row + C_spr it is the PD + SPR
    loop of eq. 4.42 closed on the estimate instead of the true state.

    Parameters
    ----------
    plant_true : control.StateSpace
        As for :func:`synthesized_output_tf`.
    k1 : int
        Flexible modes in the design model.
    observer : FullStateObserver or ReducedOrderObserver
    K : array (2(k_1 + 1),)
        The feedback row on the design states (controller units).
    C_out : array (2(k_1 + 1),)
        The output row on the design states (the synthesized output, eq. 4.48).

    Returns
    -------
    control.StateSpace
        Input ``reference``, output ``spr_output``, states the plant's then the observer's.

    Raises
    ------
    ValueError
        As :func:`synthesized_output_tf`.
    """
    sensors, K, c = _check_loop_inputs(plant_true, k1, observer, K, C_out)
    A, B = np.asarray(plant_true.A), np.asarray(plant_true.B)
    Cs = np.asarray(plant_true.C)[[list(plant_true.output_labels).index(s) for s in sensors]]
    o = observer.sys
    Ao, Bo, Co, Do = (np.asarray(m) for m in (o.A, o.B, o.C, o.D))
    Bu, By, Dy = Bo[:, :1], Bo[:, 1:], Do[:, 1:]
    # x̂ = Co w + Dy Cs x, u = r − K x̂: substitute into ẋ and ẇ (explicit block matrices).
    Kx, Kw = K[None, :] @ Dy @ Cs, K[None, :] @ Co
    A_cl = np.block([[A - B @ Kx, -B @ Kw],
                     [By @ Cs - Bu @ Kx, Ao - Bu @ Kw]])
    B_cl = np.vstack([B, Bu])
    C_cl = np.hstack([c[None, :] @ Dy @ Cs, c[None, :] @ Co])
    return ct.ss(A_cl, B_cl, C_cl, np.zeros((1, 1)),
                 states=list(plant_true.state_labels) + list(o.state_labels),
                 inputs=["reference"], outputs=["spr_output"], name="observer_spr_loop")


def ideal_output_system(A1, B1, K_pd, C_spr, *, states=None) -> ct.StateSpace:
    r"""The ideal r → y_spr of eq. 4.53, :math:`C_{spr}(sI - A_{1pd})^{-1}B_1` with
    :math:`A_{1pd} = A_1 - B_1K_{pd}` (4.55): the PD law on the true design-model state.

    Parameters
    ----------
    A1 : array_like, (n, n)
        The design model's dynamics matrix (eq. 4.44).
    B1 : array_like, (n, 1)
        Its input matrix.
    K_pd : array_like, (n,)
        The PD row on the design states (eq. 4.47).
    C_spr : array_like, (n,)
        The synthesized output row (eq. 4.48).
    states : list of str, keyword-only, optional
        The state names (default python-control's).

    Returns
    -------
    control.StateSpace
        Input ``reference``, output ``spr_output``, named ``ideal_spr_output``.

    Raises
    ------
    ValueError
        If the rows do not have one entry per state.
    """
    A1, B1 = np.asarray(A1, dtype=float), np.asarray(B1, dtype=float).reshape(-1, 1)
    K = np.ravel(np.asarray(K_pd, dtype=float))
    c = np.ravel(np.asarray(C_spr, dtype=float))
    for name, v in (("K_pd", K), ("C_spr", c)):
        if v.size != A1.shape[0]:
            raise ValueError(f"{name} has {v.size} entries; the design model has "
                             f"{A1.shape[0]} states")
    kw = {} if states is None else {"states": list(states)}
    return ct.ss(A1 - B1 @ K[None, :], B1, c[None, :], np.zeros((1, 1)), inputs=["reference"],
                 outputs=["spr_output"], name="ideal_spr_output", **kw)


def synthesized_output_tf(plant_true: ct.StateSpace, k1: int, observer, K_pd, C_spr,
                          omega_rad_s) -> SynthesizedResponse:
    """The r → C_spr·x̂ response with the unmodelled modes present (eqs 4.51–4.66, 4.71–4.76).

    Builds the closed loop as one state space (:func:`observer_closed_loop`), states [x (all
    modes of ``plant_true``); observer states]: the plant ẋ = Ax + Bu, y = C_s x (the
    observer's sensors), the observer (inputs u and y, output x̂ = C_o w + D_y y) and the PD
    law u = r − K_pd x̂ (4.46), and evaluates it with ``control.frequency_response``. The
    ideal response is eq. 4.53.

    Parameters
    ----------
    plant_true : control.StateSpace
        The plant with k_1 + k_2 flexible modes, its leading 2(k_1 + 1) states the design
        model's; it must have the observer's sensor outputs (by name). k_2 = 0 is allowed.
    k1 : int
        Flexible modes in the design model.
    observer : FullStateObserver or ReducedOrderObserver
    K_pd : array (2(k_1 + 1),)
        The PD row p·B_shiftᵀ + d·Bᵀ on the design states (4.47;
        ``beamlab.spr.feedback_gains(design_with_hub_outputs, p, d)``).
    C_spr : array (2(k_1 + 1),)
        The synthesized output row on the design states (4.48; e.g. the leading entries of
        ``beamlab.spr.coupled_spr(...).C``).
    omega_rad_s : array
        Frequencies [rad/s].

    Returns
    -------
    SynthesizedResponse

    Raises
    ------
    ValueError
        For an observer of another type, a k1 that does not fit it, a plant without its
        sensors, rows of the wrong length or non-positive frequencies.
    """
    _sensors, K, c = _check_loop_inputs(plant_true, k1, observer, K_pd, C_spr)
    n1 = observer.design.nstates
    w = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    if w.size == 0 or np.any(~np.isfinite(w)) or np.any(w <= 0):
        raise ValueError("omega_rad_s must be positive, finite frequencies (rad/s)")
    closed = observer_closed_loop(plant_true, k1, observer, K, c)
    A, B = np.asarray(plant_true.A), np.asarray(plant_true.B)
    A1, B1 = A[:n1, :n1], B[:n1]
    ideal_sys = ideal_output_system(A1, B1, K, c, states=list(plant_true.state_labels[:n1]))
    actual = np.asarray(ct.frequency_response(closed, w).complex).ravel()
    ideal = np.asarray(ct.frequency_response(ideal_sys, w).complex).ravel()
    fom = float(np.min(actual.real))
    return SynthesizedResponse(w, actual, ideal, closed, ideal_sys, fom,
                               fom / float(np.max(np.abs(ideal))),
                               np.linalg.eigvals(np.asarray(closed.A)))


def max_relative_distortion(response: SynthesizedResponse, f_min_hz: float,
                            f_max_hz: float) -> float:
    """The largest relative error max |T/T_ideal − 1| of the actual response (eq. 4.62) against
    the ideal one (eq. 4.53) over a band.

    Parameters
    ----------
    response : SynthesizedResponse
        From :func:`synthesized_output_tf`.
    f_min_hz, f_max_hz : float
        The band [Hz], ends included; the grid points with f_min_hz ≤ ω/2π ≤ f_max_hz count.

    Returns
    -------
    float
        A fraction (1 = 100 %).

    Raises
    ------
    ValueError
        If no grid frequency lies in the band.
    """
    f = response.omega_rad_s / (2 * np.pi)
    sel = (f >= f_min_hz) & (f <= f_max_hz)
    if not sel.any():
        raise ValueError(f"no grid frequency lies in [{f_min_hz!r}, {f_max_hz!r}] Hz")
    return float(np.max(np.abs(response.actual[sel] / response.ideal[sel] - 1)))


def rhp_zero_count(sys: ct.StateSpace) -> int:
    """Number of transmission zeros of a SISO system in the open right half-plane.

    A zero counts when Re z > 10⁻⁶·max(1, |z|), so round-off on the imaginary axis does not.

    Parameters
    ----------
    sys : control.StateSpace
        A SISO system, e.g. the loop of :func:`observer_closed_loop` (r → ŷ_spr).

    Returns
    -------
    int
    """
    z = np.asarray(sys.zeros(), dtype=complex)
    return int(np.sum(z.real > 1e-6 * np.maximum(1.0, np.abs(z))))


def modal_response(sys: ct.StateSpace, omega_rad_s) -> np.ndarray:
    """C(jωI − A)⁻¹B of a SISO system from one eigendecomposition of A.

    H(jω) = Σᵢ (C vᵢ)(wᵢ B)/(jω − λᵢ) with A = V Λ V⁻¹, about 20× faster than
    ``control.frequency_response`` (one linear solve per frequency); falls back to it when V
    is ill-conditioned (a nearly defective A): :func:`beamlab.linsys.modal_frequency_response`.

    Parameters
    ----------
    sys : control.StateSpace
        A SISO system; its D is ignored (the loops it is used on are strictly proper).
    omega_rad_s : array_like
        Frequencies [rad/s].

    Returns
    -------
    numpy.ndarray of complex
        H(jω), one value per frequency.
    """
    return modal_frequency_response(sys.A, sys.B, sys.C, omega_rad_s)


def unmodelled_mode_poles(A_cl, modes, *, min_participation: float = 0.5) -> dict:
    """The closed-loop pole of each plant mode in ``modes``, by participation factor.

    For mode m the pole (Im s > 0) with the largest participation |w_k v_k| summed over the
    states q_m, q̇_m is taken (left and right eigenvectors with w·v = 1; the measure does not
    depend on how the states are scaled).

    Parameters
    ----------
    A_cl : array_like, square
        A loop's dynamics matrix whose leading states are the plant's (q_0, q̇_0, q_1, q̇_1,
        …), as :func:`observer_closed_loop` builds it.
    modes : iterable of int
        Mode numbers m (mode m's states are 2m and 2m + 1).
    min_participation : float, keyword-only
        The smallest participation accepted as "this mode's pole".

    Returns
    -------
    dict
        ``{m: s}`` (rad/s); ``s`` is NaN when no pole has a participation of at least
        ``min_participation`` in mode m (the mode has merged with another, e.g. an observer
        pole at the same frequency).
    """
    lam, V = np.linalg.eig(np.asarray(A_cl, float))
    W = np.linalg.inv(V)                           # rows: left eigenvectors, W V = I
    part = np.abs(W.T * V)                         # [state, eigenvalue]
    out = {}
    for m in modes:
        score = part[[2 * m, 2 * m + 1]].sum(axis=0)
        score[lam.imag <= 0] = -1.0
        i = int(np.argmax(score))
        out[m] = complex(lam[i]) if score[i] >= min_participation else complex(np.nan, np.nan)
    return out

