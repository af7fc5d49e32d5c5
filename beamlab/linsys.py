r"""Shared linear-systems numerics of the core models: zero-order hold, modal responses, pole
classification and root-locus branch tracking.

Every model of the workbook is a linear state space :math:`\dot x = Ax + Bu`, :math:`y = Cx`
at heart; the pieces of numerics that several modules need are written once here:

* :func:`zoh` — the exact zero-order-hold discretisation :math:`\Phi = e^{AT}`,
  :math:`\Gamma = \int_0^T e^{As}\,ds\,B` (``control.c2d(..., method="zoh")``, which takes one
  matrix exponential of :math:`\begin{bmatrix}A & B\\0 & 0\end{bmatrix}T`);
* :func:`modal_frequency_response`, :func:`modal_step_response` and
  :func:`discrete_forced_response` — responses from one eigendecomposition
  :math:`A = V\Lambda V^{-1}`, with a plain fallback when :math:`V` is ill-conditioned
  (:data:`COND_MAX`: a nearly defective matrix, two poles about to meet);
* :func:`tustin` — the bilinear (Tustin) discretisation by one linear solve (the
  ``control.c2d(..., method="tustin")`` formulas, without building state-space objects), and
  :func:`discrete_step_response` — a sampled loop's step response by matrix powers in blocks
  (no time-step loop, no eigendecomposition: exact to rounding for any matrix);
* :func:`pole_tolerance` and :func:`is_complex` — when an eigenvalue counts as complex (its
  imaginary part beyond the rounding of the largest eigenvalue);
* :func:`track_branches` — the root-locus branches continued from gain to gain by an optimal
  nearest-neighbour assignment, and :class:`RootLocus`, the one root-locus type of the
  workbook (the hub PD family of thesis Fig. 4.4, :func:`beamlab.pd.pd_root_locus`, and the
  loop-gain loci of the fibre report's App. A, :func:`beamlab.phase_compensation.root_locus`).

Only numpy, scipy and python-control are imported: every model module may use this one.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping

import control as ct
import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.signal import fftconvolve

__all__ = ["COND_MAX", "COMPLEX_RTOL", "zoh", "tustin", "modal_frequency_response",
           "modal_step_response", "discrete_forced_response", "discrete_step_response",
           "pole_tolerance", "is_complex", "track_branches",
           "RootLocus"]

#: Condition number of the eigenvector matrix V above which a modal (eigen-decomposition)
#: response is not trusted and the plain computation is used instead.
COND_MAX = 1e8
#: Relative tolerance of :func:`is_complex`: an imaginary part within this fraction of
#: max(1, max |λ|) is rounding, the eigenvalue is real.
COMPLEX_RTOL = 1e-9


def _state_matrix(A, what: str = "A") -> np.ndarray:
    A = np.atleast_2d(np.asarray(A, dtype=float))
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"{what} has shape {A.shape}: must be a square matrix")
    return A


def zoh(A, B, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    r"""Exact zero-order-hold discretisation of :math:`\dot x = Ax + Bu`.

    :math:`x_{k+1} = \Phi x_k + \Gamma u_k` with :math:`\Phi = e^{AT}` and
    :math:`\Gamma = \int_0^T e^{As}\,ds\,B`, exact for an input held constant over each step
    (``control.c2d(sys, T, method="zoh")``: one ``expm`` of the augmented matrix
    :math:`\begin{bmatrix}A & B\\ 0 & 0\end{bmatrix}T`).

    Parameters
    ----------
    A : array_like, shape (n, n)
        The state matrix [1/s].
    B : array_like, shape (n,) or (n, m)
        The input matrix; a 1-D ``B`` is one input.
    dt_s : float
        The step T [s], positive.

    Returns
    -------
    Phi : numpy.ndarray, shape (n, n)
    Gamma : numpy.ndarray, shape (n, m)
        (shape (n, 1) for a 1-D ``B``).

    Raises
    ------
    ValueError
        If ``A`` is not square, ``B`` has not n rows, or ``dt_s`` is not a positive number.
    """
    A = _state_matrix(A)
    n = A.shape[0]
    B = np.asarray(B, dtype=float)
    if B.ndim == 0 or B.ndim > 2 or B.shape[0] != n:
        raise ValueError(f"B has shape {B.shape}: must have n = {n} rows (one per state)")
    B = B.reshape(n, -1)
    if not (isinstance(dt_s, (int, float, np.floating)) and not isinstance(dt_s, bool)
            and np.isfinite(dt_s) and dt_s > 0):
        raise ValueError(f"dt_s = {dt_s!r} s: must be positive")
    m = B.shape[1]
    sysd = ct.c2d(ct.ss(A, B, np.zeros((1, n)), np.zeros((1, m))), float(dt_s), method="zoh")
    return np.asarray(sysd.A, dtype=float), np.asarray(sysd.B, dtype=float)


def modal_frequency_response(A, B, C, omega_rad_s) -> np.ndarray:
    r"""The SISO frequency response :math:`C(j\omega I - A)^{-1}B` from one eigendecomposition.

    :math:`H(j\omega) = \sum_i (Cv_i)(w_iB)/(j\omega - \lambda_i)` with
    :math:`A = V\Lambda V^{-1}` (rows :math:`w_i` of :math:`V^{-1}`): one ``eig`` instead of
    one linear solve per frequency. When :math:`\mathrm{cond}(V) >` :data:`COND_MAX` (a
    nearly defective A) the response is solved frequency by frequency.

    Parameters
    ----------
    A : array_like, shape (n, n)
        The state matrix [1/s].
    B : array_like, shape (n,) or (n, 1)
        The input column.
    C : array_like, shape (n,) or (1, n)
        The output row.
    omega_rad_s : array_like
        The frequencies [rad/s].

    Returns
    -------
    numpy.ndarray
        The complex response at each frequency (1-D, the size of ``omega_rad_s``).

    Raises
    ------
    ValueError
        If the shapes do not make a SISO system.
    """
    A = _state_matrix(A)
    n = A.shape[0]
    b = np.asarray(B, dtype=float).reshape(-1)
    c = np.asarray(C, dtype=float).reshape(-1)
    if b.size != n or c.size != n:
        raise ValueError(f"B has {b.size} and C {c.size} entries: a SISO system of n = {n} "
                         "states needs n each")
    w = np.atleast_1d(np.asarray(omega_rad_s, dtype=float)).ravel()
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) > COND_MAX:
        eye = np.eye(n)
        return np.array([c @ np.linalg.solve(1j * wk * eye - A, b.astype(complex)) for wk in w])
    left = c @ V
    right = np.linalg.solve(V, b)
    return (1.0 / (1j * w[:, None] - lam[None, :])) @ (left * right)


def _uniform_grid(t_s) -> tuple[np.ndarray, float]:
    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or t.size < 2 or t[0] != 0.0:
        raise ValueError("t_s must be a 1-D grid of at least two times starting at 0 s")
    dt = t[1] - t[0]
    if not dt > 0 or not np.allclose(np.diff(t), dt, rtol=1e-9, atol=0):
        raise ValueError(f"t_s must be uniformly spaced and increasing (first step {dt!r} s)")
    return t, float(dt)


def modal_step_response(A, b, c, t_s) -> np.ndarray:
    r"""The output :math:`y = c\,x` of :math:`\dot x = Ax + b` from rest (a unit step applied at
    0 through the column ``b``), at the uniform times ``t_s``.

    From :math:`A = V\Lambda V^{-1}`:
    :math:`y(t) = \sum_i (cv_i)(w_ib)\,(e^{\lambda_i t} - 1)/\lambda_i` (:math:`t` for
    :math:`\lambda_i = 0`), exact for the step. When :math:`\mathrm{cond}(V) >`
    :data:`COND_MAX` the state is stepped exactly by :func:`zoh` on the grid instead (the
    input is constant, so the hold is exact too).

    Parameters
    ----------
    A : array_like, shape (n, n)
        The state matrix [1/s].
    b : array_like, shape (n,)
        The input column times the step's size.
    c : array_like, shape (n,)
        The output row.
    t_s : array_like
        Uniformly spaced times starting at 0 [s].

    Returns
    -------
    numpy.ndarray
        y at ``t_s`` (real).

    Raises
    ------
    ValueError
        If the shapes do not agree or ``t_s`` is not a uniform grid from 0 s.
    """
    A = _state_matrix(A)
    n = A.shape[0]
    b = np.asarray(b, dtype=float).reshape(-1)
    c = np.asarray(c, dtype=float).reshape(-1)
    if b.size != n or c.size != n:
        raise ValueError(f"b has {b.size} and c {c.size} entries: need n = {n} each")
    t, dt = _uniform_grid(t_s)
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) < COND_MAX:
        w = np.linalg.solve(V, b.astype(complex))
        weights = (c @ V) * w
        lt = t[:, None] * lam[None, :]
        small = np.abs(lam) < 1e-12
        with np.errstate(divide="ignore", invalid="ignore"):
            phi = np.where(small[None, :], t[:, None], np.expm1(lt) / np.where(small, 1, lam))
        return (phi @ weights).real
    # Nearly defective: x_{k+1} = Φ x_k + Γ for the constant input, exactly (ZOH).
    Phi, gamma = zoh(A, b, dt)
    gamma = gamma[:, 0]
    x, y = np.zeros(n), np.empty(t.size)
    for k in range(t.size):
        y[k] = c @ x
        x = Phi @ x + gamma
    return y


def discrete_forced_response(Phi, Gamma, C, u) -> np.ndarray:
    r"""The outputs of :math:`x_{k+1} = \Phi x_k + \Gamma u_k`, :math:`y_k = Cx_k` from rest
    under one input sequence :math:`u_0, u_1, \ldots`.

    :math:`y_0 = 0` and :math:`y_{k+1} = \sum_{j \le k} H_{k-j} u_j` with the pulse response
    :math:`H_i = C\Phi^i\Gamma = (CV)\Lambda^i(V^{-1}\Gamma)` from one eigendecomposition
    of :math:`\Phi`, convolved by FFT: a few matrix products instead of a time-step loop.
    When :math:`\mathrm{cond}(V) >` :data:`COND_MAX` the state is stepped plainly.

    Parameters
    ----------
    Phi : array_like, shape (n, n)
        The discrete state matrix (e.g. from :func:`zoh`).
    Gamma : array_like, shape (n,) or (n, 1)
        The input column (one input).
    C : array_like, shape (p, n)
        The output rows.
    u : array_like, shape (N,)
        The input samples, N ≥ 2.

    Returns
    -------
    numpy.ndarray, shape (N, p)
        The outputs at the N sample times.

    Raises
    ------
    ValueError
        If the shapes do not agree or ``u`` has fewer than two samples.
    """
    Phi = _state_matrix(Phi, "Phi")
    n = Phi.shape[0]
    gam = np.asarray(Gamma, dtype=float).reshape(-1)
    C = np.atleast_2d(np.asarray(C, dtype=float))
    d = np.asarray(u, dtype=float)
    if gam.size != n or C.shape[1] != n:
        raise ValueError(f"Gamma has {gam.size} entries and C {C.shape[1]} columns: need "
                         f"n = {n} each (one input)")
    if d.ndim != 1 or d.size < 2:
        raise ValueError(f"u: need a 1-D array of ≥ 2 samples, got shape {d.shape}")
    N = d.size
    y = np.zeros((N, C.shape[0]))
    lam, V = np.linalg.eig(Phi)
    if np.linalg.cond(V) < COND_MAX:
        w = np.linalg.solve(V, gam.astype(complex))
        powers = lam[None, :] ** np.arange(N - 1)[:, None]            # (N−1, n)
        H = ((powers * w[None, :]) @ (C @ V).T).real                  # pulse response
        y[1:] = fftconvolve(H, d[:, None], axes=0)[:N - 1]
        return y
    x = np.zeros(n)                                        # nearly defective: step it plainly
    for k in range(N - 1):
        x = Phi @ x + gam * d[k]
        y[k + 1] = C @ x
    return y


def tustin(A, B, C, D, dt_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    r"""The bilinear (Tustin) discretisation of :math:`\dot x = Ax + Bu`, :math:`y = Cx + Du`.

    With :math:`E = I - AT/2`: :math:`A_d = E^{-1}(I + AT/2)`, :math:`B_d = E^{-1}BT`,
    :math:`C_d = CE^{-1}`, :math:`D_d = D + CB_d/2` — the formulas of
    ``scipy.signal.cont2discrete(..., method="bilinear")``, which ``control.c2d(...,
    method="tustin")`` calls, by ``numpy.linalg.solve`` on plain arrays (a fraction of a
    millisecond; the same matrices to rounding).

    Parameters
    ----------
    A : array_like, shape (n, n)
    B : array_like, shape (n, m)
    C : array_like, shape (p, n)
    D : array_like, shape (p, m)
    dt_s : float
        The sample period T [s], positive.

    Returns
    -------
    Ad, Bd, Cd, Dd : numpy.ndarray
        The discrete matrices, shapes as the continuous ones.

    Raises
    ------
    ValueError
        If the shapes do not agree, ``dt_s`` is not positive, or I − AT/2 is singular (a pole
        at s = 2/T).
    """
    A = _state_matrix(A)
    n = A.shape[0]
    B, C, D = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (B, C, D))
    if B.shape[0] != n or C.shape[1] != n or D.shape != (C.shape[0], B.shape[1]):
        raise ValueError(f"B {B.shape}, C {C.shape}, D {D.shape}: need n = {n} rows of B, "
                         "n columns of C and D of shape (rows of C, columns of B)")
    if not (isinstance(dt_s, (int, float, np.floating)) and not isinstance(dt_s, bool)
            and np.isfinite(dt_s) and dt_s > 0):
        raise ValueError(f"dt_s = {dt_s!r} s: must be positive")
    half = 0.5 * float(dt_s) * A
    E = np.eye(n) - half
    try:
        sol = np.linalg.solve(E, np.hstack([np.eye(n) + half, float(dt_s) * B]))
        Cd = np.linalg.solve(E.T, C.T).T
    except np.linalg.LinAlgError:
        raise ValueError(f"I - A T/2 is singular for T = {dt_s!r} s: a pole at s = 2/T, "
                         "where the Tustin map is not defined") from None
    Ad, Bd = sol[:, :n], sol[:, n:]
    return Ad, Bd, Cd, D + 0.5 * (C @ Bd)


def discrete_step_response(Phi, Gamma, C, n_steps: int) -> np.ndarray:
    r"""The outputs :math:`y_k = Cx_k` of :math:`x_{k+1} = \Phi x_k + \Gamma` from rest (a
    unit step on the input column), :math:`k = 0 \dots N-1`, by matrix powers in blocks.

    With the input as a constant state, :math:`z = [x; 1]`, :math:`z_{k+1} = Tz_k`,
    :math:`T = \begin{bmatrix}\Phi & \Gamma\\ 0 & 1\end{bmatrix}`, so with a block of
    :math:`b \approx \sqrt N` samples :math:`y_{mb+j} = ([C\ 0]\,T^j)(T^{mb}e)`: the rows for
    :math:`j < b` and the block starts for :math:`m < N/b` by repeated doubling (a dozen
    batched products), the N outputs by one product — no loop over the samples and no
    eigendecomposition, so it is exact to rounding for a defective or unstable
    :math:`\Phi` as well (an unstable one overflows to inf and NaN).

    Parameters
    ----------
    Phi : array_like, shape (n, n)
        The discrete state matrix.
    Gamma : array_like, shape (n,) or (n, 1)
        The input column times the step's size.
    C : array_like, shape (p, n)
        The output rows.
    n_steps : int
        N ≥ 1 samples.

    Returns
    -------
    numpy.ndarray, shape (N, p)
        The outputs at the N sample times (y_0 = 0).

    Raises
    ------
    ValueError
        If the shapes do not agree or ``n_steps`` is not a whole number ≥ 1.
    """
    Phi = _state_matrix(Phi, "Phi")
    n = Phi.shape[0]
    gam = np.asarray(Gamma, dtype=float).reshape(-1)
    C = np.atleast_2d(np.asarray(C, dtype=float))
    if gam.size != n or C.shape[1] != n:
        raise ValueError(f"Gamma has {gam.size} entries and C {C.shape[1]} columns: need "
                         f"n = {n} each (one input)")
    if isinstance(n_steps, bool) or int(n_steps) != n_steps or n_steps < 1:
        raise ValueError(f"n_steps = {n_steps!r}: need a whole number ≥ 1")
    N = int(n_steps)
    b = max(1, int(math.ceil(math.sqrt(N))))
    nb = -(-N // b)
    T = np.zeros((n + 1, n + 1))
    T[:n, :n], T[:n, n], T[n, n] = Phi, gam, 1.0
    with np.errstate(over="ignore", invalid="ignore"):
        rows = np.hstack([C, np.zeros((C.shape[0], 1))])[None]     # [C 0] T^j, j < b
        power = T
        while rows.shape[0] < b:
            rows = np.concatenate([rows, rows @ power])
            power = power @ power
        starts = np.zeros((1, n + 1))                              # T^(mb) e, m < N/b
        starts[0, n] = 1.0
        power = np.linalg.matrix_power(T, b)
        while starts.shape[0] < nb:
            starts = np.concatenate([starts, starts @ power.T])
            power = power @ power
        p = C.shape[0]
        y = (rows[:b].reshape(b * p, n + 1) @ starts[:nb].T).reshape(b, p, nb)
    return y.transpose(2, 0, 1).reshape(nb * b, p)[:N]


def pole_tolerance(ev, *, rtol: float = COMPLEX_RTOL) -> float:
    """The absolute tolerance below which two eigenvalues (or an imaginary part) are rounding:
    ``rtol * max(1, max |λ|)`` [the eigenvalues' unit, usually rad/s].

    Parameters
    ----------
    ev : array_like
        The eigenvalues (complex); may be empty.
    rtol : float
        The relative tolerance (default :data:`COMPLEX_RTOL`), positive.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If ``rtol`` is not positive.
    """
    if not rtol > 0:
        raise ValueError(f"rtol = {rtol!r}: must be positive")
    ev = np.asarray(ev, dtype=complex)
    return rtol * (max(1.0, float(np.max(np.abs(ev)))) if ev.size else 1.0)


def is_complex(ev, *, rtol: float = COMPLEX_RTOL) -> np.ndarray:
    """Which eigenvalues count as complex: |Im λ| above :func:`pole_tolerance`, i.e. beyond
    the rounding of the largest eigenvalue.

    Parameters
    ----------
    ev : array_like
        The eigenvalues (complex), any shape; the tolerance is set by all of them together.
    rtol : float
        The relative tolerance (default :data:`COMPLEX_RTOL`).

    Returns
    -------
    numpy.ndarray of bool
        The shape of ``ev``.

    Raises
    ------
    ValueError
        If ``rtol`` is not positive.
    """
    ev = np.asarray(ev, dtype=complex)
    return np.abs(ev.imag) > pole_tolerance(ev, rtol=rtol)


def track_branches(ev, start) -> np.ndarray:
    """Reorder each row of ``ev`` to continue the previous row's branches (the first row
    continues ``start``): an optimal assignment of nearest neighbours
    (``scipy.optimize.linear_sum_assignment`` on the distances |s_prev − s|).

    Parameters
    ----------
    ev : array_like, shape (k, n)
        The poles at k successive gains (any order within a row).
    start : array_like, shape (n,)
        The poles the first row continues (e.g. the open-loop poles).

    Returns
    -------
    numpy.ndarray, shape (k, n)
        ``ev`` with each row permuted so that column j is one branch.

    Raises
    ------
    ValueError
        If ``ev`` is not 2-D or ``start`` has not one pole per column.
    """
    ev = np.asarray(ev)
    start = np.asarray(start)
    if ev.ndim != 2 or start.shape != (ev.shape[1],):
        raise ValueError(f"ev has shape {ev.shape} and start {start.shape}: need (k, n) "
                         "and (n,)")
    tracked = np.empty_like(ev)
    previous = start
    for k in range(ev.shape[0]):
        _, cols = linear_sum_assignment(np.abs(previous[:, None] - ev[k][None, :]))
        tracked[k] = ev[k][cols]
        previous = tracked[k]
    return tracked


def _read_only(a, dtype) -> np.ndarray:
    out = np.array(a, dtype=dtype)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class RootLocus:
    """The closed-loop poles of a feedback loop as one parameter moves (a root locus).

    Row ``i`` is the loop at ``parameter[i]``; column ``j`` of ``poles`` is one branch, tracked
    from row to row (:func:`track_branches`) so that it can be drawn as one line. Branch ``j``
    leaves from ``open_loop_poles[j]``. The parameter is a loop gain ``k`` (1 + k L(s) = 0,
    App. A of the fibre report) or, for the hub PD family of the thesis (Fig. 4.4), the
    rigid-body pole frequency ω_r [rad/s], along which the two gains p and d move together.

    Parameters
    ----------
    parameter : array_like, shape (k,)
        The locus parameter at each row, finite.
    poles : array_like, shape (k, n)
        The closed-loop poles [1/s], branch by branch.
    open_loop_poles : array_like, shape (n,)
        Where each branch starts [1/s] (the loop at zero gain); ``inf`` for a branch that
        comes in from infinity (an improper loop).
    parameter_name : str
        The parameter's name, an identifier carrying its unit (``"k"`` for a loop gain,
        ``"omega_r_rad_s"``); the parameter is also read as this attribute.
    parameter_unit : str
        Its unit as text (``""`` for a loop gain, ``"rad/s"``).
    along : mapping of str to array_like, optional
        Other quantities at each row, shape (k,), read as attributes too (the PD family's
        gains ``p`` and ``d``).
    branch_mode : tuple of int, optional
        The mode each branch leaves from (0 for the rigid body's real poles, i for the i-th
        flexible pair in frequency order).
    modes : array_like of int, shape (k, n), optional
        A mode label for every pole (Table 4.2's labelling, :func:`beamlab.pd.pole_table`).
    info : mapping of str to object, optional
        Scalars describing the locus (the PD family's damping ratio ``zeta_r``), read as
        attributes too.

    Raises
    ------
    ValueError
        If the shapes do not agree, the parameter is not finite, or a name is not an
        identifier or is used twice.
    """

    parameter: np.ndarray
    poles: np.ndarray
    open_loop_poles: np.ndarray
    parameter_name: str = "k"
    parameter_unit: str = ""
    along: Mapping[str, np.ndarray] = field(default_factory=dict)
    branch_mode: tuple[int, ...] | None = None
    modes: np.ndarray | None = None
    info: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        par = _read_only(self.parameter, float)
        if par.ndim != 1 or par.size == 0 or not np.all(np.isfinite(par)):
            raise ValueError(f"parameter has shape {par.shape}: need a 1-D array of finite "
                             f"values of {self.parameter_name!r}")
        poles = _read_only(self.poles, complex)
        if poles.ndim != 2 or poles.shape[0] != par.size:
            raise ValueError(f"poles has shape {poles.shape}: need ({par.size}, n), one row "
                             "per parameter value")
        ol = _read_only(self.open_loop_poles, complex)
        if ol.shape != (poles.shape[1],):
            raise ValueError(f"open_loop_poles has shape {ol.shape}: need one pole per branch "
                             f"({poles.shape[1]},)")
        names = [self.parameter_name, *self.along, *self.info]
        for name in names:
            if not str(name).isidentifier() or hasattr(type(self), name) \
                    or name in self.__dataclass_fields__:
                raise ValueError(f"name {name!r}: must be an identifier other than the "
                                 "RootLocus fields and properties")
        if len(set(names)) != len(names):
            raise ValueError(f"names {names}: each may be used once")
        along = {}
        for name, values in self.along.items():
            a = _read_only(values, float)
            if a.shape != par.shape:
                raise ValueError(f"along[{name!r}] has shape {a.shape}: need {par.shape}")
            along[name] = a
        if self.branch_mode is not None:
            bm = tuple(int(m) for m in self.branch_mode)
            if len(bm) != poles.shape[1]:
                raise ValueError(f"branch_mode has {len(bm)} entries for {poles.shape[1]} "
                                 "branches")
            object.__setattr__(self, "branch_mode", bm)
        if self.modes is not None:
            modes = _read_only(self.modes, int)
            if modes.shape != poles.shape:
                raise ValueError(f"modes has shape {modes.shape}: need that of poles, "
                                 f"{poles.shape}")
            object.__setattr__(self, "modes", modes)
        object.__setattr__(self, "parameter", par)
        object.__setattr__(self, "poles", poles)
        object.__setattr__(self, "open_loop_poles", ol)
        object.__setattr__(self, "along", MappingProxyType(along))
        object.__setattr__(self, "info", MappingProxyType(dict(self.info)))

    def __getattr__(self, name: str):
        # Only called when normal lookup fails: the parameter, then `along`, then `info`.
        if name.startswith("_"):
            raise AttributeError(name)
        d = self.__dict__
        if name == d.get("parameter_name"):
            return d["parameter"]
        if name in d.get("along", {}):
            return d["along"][name]
        if name in d.get("info", {}):
            return d["info"][name]
        if name == "gains":          # the property refused: say why
            raise AttributeError(f"this locus runs along {d.get('parameter_name')!r}, not one "
                                 f"loop gain k; its parameter is .{d.get('parameter_name')}")
        if name == "n_flex":
            raise AttributeError("this locus has no branch_mode labels, so no n_flex")
        raise AttributeError(f"{type(self).__name__} along {d.get('parameter_name')!r} has "
                             f"no {name!r}; along: {', '.join(d.get('along', {})) or 'none'}; "
                             f"info: {', '.join(d.get('info', {})) or 'none'}")

    def __reduce__(self):
        return (type(self), (self.parameter, self.poles, self.open_loop_poles,
                             self.parameter_name, self.parameter_unit, dict(self.along),
                             self.branch_mode, self.modes, dict(self.info)))

    def __dir__(self):
        return sorted(set(super().__dir__()) | {self.parameter_name} | set(self.along)
                      | set(self.info))

    @property
    def gains(self) -> np.ndarray:
        """The loop gain k at each row, for a locus along a loop gain (``parameter_name`` "k")."""
        if self.parameter_name != "k":
            raise AttributeError(f"this locus runs along {self.parameter_name!r}, not one loop "
                                 f"gain k; its parameter is .{self.parameter_name}")
        return self.parameter

    @property
    def n_flex(self) -> int:
        """The highest mode a branch leaves from (the flexible modes, mode 0 the rigid body)."""
        if self.branch_mode is None:
            raise AttributeError("this locus has no branch_mode labels")
        return max(self.branch_mode)

    def branches(self, mode: int) -> np.ndarray:
        """The columns of the branches that leave from one mode's open-loop poles.

        Parameters
        ----------
        mode : int
            The mode (0 the rigid body, i the i-th flexible pair in frequency order).

        Returns
        -------
        numpy.ndarray of int

        Raises
        ------
        ValueError
            If the locus has no branch_mode labels.
        """
        if self.branch_mode is None:
            raise ValueError("this locus has no branch_mode labels: pass branch_mode to "
                             "RootLocus")
        return np.array([j for j, m in enumerate(self.branch_mode) if m == mode], dtype=int)
