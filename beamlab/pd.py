r"""Hub PD control designed on the rigid-body mode (thesis §4.4).

The rigid-body plant in controller units (D/A command in AD units to hub angle in AD units)
is :math:`a/(s(s+b))` with :math:`b = 1/\tau_0` (the measured hub friction pole) and
:math:`a` the product of the gain chain and the rigid mode's input and output gains. The PD
law :math:`u = r - (p\,y_h + d\,\dot y_h)` gives the closed loop
:math:`a(p+ds)/(s^2 + s(b + ad) + ap)` (eq. 4.14); choosing a pole pair of frequency
:math:`\omega_r` and damping ratio :math:`\zeta_r` (4.16–4.17) gives the design family

.. math:: p = \omega_r^2/a, \qquad d = (2\zeta_r\omega_r - b)/a \qquad (4.19\text{–}4.20),

with the smallest useful :math:`\omega_r = b/(2\zeta_r)` (4.23), where :math:`d` reaches 0.
On the full plant the same law is :math:`u = r - (p\,B_{shift}^T + d\,B^T)x` (4.25–4.27) in
the hub-angle normalisation, and :math:`A_{pd} = A - B(p\,B_{shift}^T + d\,B^T)` (4.29).

The root locus of §4.4.3 (Fig. 4.4) follows the closed-loop poles as :math:`\omega_r` sweeps
the family (:func:`pd_root_locus`, a :class:`beamlab.linsys.RootLocus` along ω_r);
:func:`pole_table` labels a closed loop's poles the way Table 4.2 does, and
:func:`pd_step_response` gives the hub angle's step response.

Everything here is generic in the gains: Table 4.1's published pair and the comparison with
Table 4.2 are the thesis's design (:mod:`beamlab.thesis`).
"""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
from scipy.optimize import linear_sum_assignment

from .linsys import RootLocus, is_complex, modal_step_response, track_branches
from .params import check_count
from .responses import TimeResponse

__all__ = ["RigidBodyPlant", "PDFamily", "rigid_body_plant", "pd_family", "minimum_omega_r",
           "pd_gains", "pd_row", "pd_closed_loop", "RigidBodyDesign", "rigid_body_design",
           "pd_root_locus", "ModePole", "pole_table", "pd_step_response", "pd_matrices"]


@dataclass(frozen=True)
class RigidBodyPlant:
    """The rigid-body plant a/(s(s+b)) in controller units (eq. 4.14)."""

    a: float   # [AD units of hub angle per AD unit of command, per s²]
    b: float   # [1/s], 1/τ_0


@dataclass(frozen=True)
class PDFamily:
    """PD gains p_i, d_i for a vector of rigid-body pole frequencies ω_r (eqs 4.19–4.20)."""

    omega_r_rad_s: np.ndarray
    zeta_r: float
    p: np.ndarray
    d: np.ndarray


def rigid_body_plant(sys: ct.StateSpace) -> RigidBodyPlant:
    """a and b of the rigid-body mode of a :func:`beamlab.plant` model (eq. 4.14).

    a = C_hub[0]·B[1], b = −A[1, 1].

    Parameters
    ----------
    sys : control.StateSpace
        The plant, with a ``hub_angle`` output; its units are those of the plant
        (``units="ad"`` for the thesis's controller units).

    Returns
    -------
    RigidBodyPlant

    Raises
    ------
    ValueError
        If the plant has no ``hub_angle`` output.
    """
    if "hub_angle" not in sys.output_labels:
        raise ValueError("the plant has no 'hub_angle' output: build it with outputs "
                         "including 'hub_angle'")
    i = sys.output_labels.index("hub_angle")
    return RigidBodyPlant(a=float(sys.C[i, 0] * sys.B[1, 0]), b=float(-sys.A[1, 1]))


def minimum_omega_r(rigid: RigidBodyPlant, *, zeta_r: float = 1.0) -> float:
    """ω_r1 = b/(2ζ_r) [rad/s], below which d < 0 (eq. 4.23).

    Parameters
    ----------
    rigid : RigidBodyPlant
        From :func:`rigid_body_plant`.
    zeta_r : float, keyword-only
        The rigid-body damping ratio (default 1, critical).

    Returns
    -------
    float
        ω_r1 [rad/s].
    """
    return rigid.b / (2.0 * zeta_r)


def pd_gains(rigid: RigidBodyPlant, omega_r_rad_s, *, zeta_r: float = 1.0
             ) -> tuple[np.ndarray, np.ndarray]:
    """The PD gains that place the rigid-body poles at ω_r, ζ_r: eqs 4.19–4.20, unchecked.

    p = ω_r²/a and d = (2ζ_rω_r − b)/a, also below the family's start (d < 0), which an
    explorer shows; :func:`pd_family` is the checked design family.

    Parameters
    ----------
    rigid : RigidBodyPlant
        From :func:`rigid_body_plant`.
    omega_r_rad_s : array_like
        The rigid-body pole frequencies ω_r [rad/s].
    zeta_r : float, keyword-only
        The rigid-body damping ratio (default 1).

    Returns
    -------
    p, d : numpy.ndarray
        The gains (controller units), the shape of ``omega_r_rad_s``.
    """
    w = np.asarray(omega_r_rad_s, dtype=float)
    return w**2 / rigid.a, (2 * zeta_r * w - rigid.b) / rigid.a


def pd_family(rigid: RigidBodyPlant, omega_r_rad_s, *, zeta_r: float = 1.0) -> PDFamily:
    """The design family of eqs 4.19–4.20 for the given rigid-body pole frequencies.

    p = ω_r²/a and d = (2ζ_rω_r − b)/a.

    Parameters
    ----------
    rigid : RigidBodyPlant
        From :func:`rigid_body_plant`.
    omega_r_rad_s : array_like
        The rigid-body pole frequencies ω_r [rad/s], positive, not below :func:`minimum_omega_r`.
    zeta_r : float, keyword-only
        The rigid-body damping ratio (default 1).

    Returns
    -------
    PDFamily

    Raises
    ------
    ValueError
        If ``zeta_r`` is not positive, or an ω_r is not positive and finite or lies below
        b/(2ζ_r) (eq. 4.23), where d would be negative.
    """
    w = np.atleast_1d(np.asarray(omega_r_rad_s, dtype=float))
    if not 0 < zeta_r:
        raise ValueError(f"zeta_r = {zeta_r!r}: the rigid-body damping ratio must be positive")
    if np.any(~np.isfinite(w)) or np.any(w <= 0):
        raise ValueError("omega_r_rad_s must be positive and finite (rad/s)")
    lowest = minimum_omega_r(rigid, zeta_r=zeta_r)
    if np.any(w < lowest * (1 - 1e-12)):
        raise ValueError(f"omega_r = {w.min()!r} rad/s is below the smallest useful "
                         f"{lowest:.4g} rad/s = b/(2 zeta_r) (eq. 4.23): d would be negative")
    p, d = pd_gains(rigid, w, zeta_r=zeta_r)
    return PDFamily(omega_r_rad_s=w, zeta_r=float(zeta_r), p=p, d=d)


def pd_row(sys: ct.StateSpace, p: float, d: float) -> np.ndarray:
    """The PD law's state-feedback row p·C_hub + d·C_rate (eq. 4.25).

    With ``normalisation="hub_angle"`` the hub-angle and hub-rate rows of C are B_shiftᵀ and
    Bᵀ, so this is p·B_shiftᵀ + d·Bᵀ.

    Parameters
    ----------
    sys : control.StateSpace
        The open-loop plant, with ``hub_angle`` and ``hub_rate`` outputs and one input.
    p, d : float
        The proportional and derivative gains (in the plant's units), finite.

    Returns
    -------
    numpy.ndarray, shape (n,)

    Raises
    ------
    ValueError
        If the plant lacks the hub outputs or has more than one input, or a gain is not finite.
    """
    c_hub, c_rate = _pd_rows(sys)
    if not (np.isfinite(p) and np.isfinite(d)):
        raise ValueError(f"p = {p!r}, d = {d!r}: the PD gains must be finite")
    return p * c_hub + d * c_rate


def pd_closed_loop(sys: ct.StateSpace, p: float, d: float) -> ct.StateSpace:
    """The PD-compensated plant Σ_pd (eqs 4.28–4.29): reference r in, the same outputs.

    u = r − (p·hub_angle + d·hub_rate) (:func:`pd_row`); with ``normalisation="hub_angle"``
    this is u = r − (p·B_shiftᵀ + d·Bᵀ)x of eq. 4.25, and A_pd = A − B(p·B_shiftᵀ + d·Bᵀ).

    Parameters
    ----------
    sys : control.StateSpace
        The open-loop plant, with ``hub_angle`` and ``hub_rate`` outputs.
    p, d : float
        The PD gains (in the plant's units).

    Returns
    -------
    control.StateSpace
        Σ_pd, input ``reference``, the plant's outputs.
    """
    K = pd_row(sys, p, d)
    A_pd = sys.A - sys.B @ K[None, :]
    return ct.ss(A_pd, sys.B, sys.C, sys.D, states=sys.state_labels, inputs=["reference"],
                 outputs=sys.output_labels, name=f"{sys.name}_pd")


# --- the design read back from published gains (eqs 4.16–4.17) -------------------------------

@dataclass(frozen=True)
class RigidBodyDesign:
    """The rigid-body pole pair a pair of PD gains places (eqs 4.16–4.17)."""

    omega_r_rad_s: float
    zeta_r: float

    @property
    def omega_r_hz(self) -> float:
        return self.omega_r_rad_s / (2 * np.pi)


def rigid_body_design(rigid: RigidBodyPlant, p: float, d: float) -> RigidBodyDesign:
    r"""ω_r and ζ_r of the rigid-body poles that gains p, d place: eqs 4.16–4.17 inverted.

    :math:`\omega_r = \sqrt{a p}` (4.16) and :math:`\zeta_r = (b + a d)/(2\omega_r)` (4.17).
    For Table 4.1's gains and the testbed's amplifier–motor gain (which was inferred from the
    same gains at ζ_r = 1, ``data/hughes1992.toml``) this gives ζ_r = 1 up to the rounding of
    the stored gain, and ω_r = 3.19 rad/s (0.507 Hz).

    Parameters
    ----------
    rigid : RigidBodyPlant
        From :func:`rigid_body_plant`.
    p, d : float
        The PD gains (controller units).

    Returns
    -------
    RigidBodyDesign

    Raises
    ------
    ValueError
        If ``p`` is not positive and finite or ``d`` is not finite.
    """
    if not (np.isfinite(p) and p > 0):
        raise ValueError(f"p = {p!r} (AD units per AD unit): the proportional gain must be "
                         "positive and finite")
    if not np.isfinite(d):
        raise ValueError(f"d = {d!r} (AD units per AD unit/s): the rate gain must be finite")
    w = float(np.sqrt(rigid.a * p))
    return RigidBodyDesign(omega_r_rad_s=w, zeta_r=float((rigid.b + rigid.a * d) / (2 * w)))


# --- the root locus of §4.4.3 (Fig. 4.4) -------------------------------------------------------

def _pd_rows(sys: ct.StateSpace) -> tuple[np.ndarray, np.ndarray]:
    """The hub-angle and hub-rate rows of C, which the PD law feeds back (eq. 4.25)."""
    if not isinstance(sys, ct.StateSpace):
        raise ValueError(f"sys = {type(sys).__name__}: a control.StateSpace from "
                         "beamlab.plant(...) is needed")
    for name in ("hub_angle", "hub_rate"):
        if name not in sys.output_labels:
            raise ValueError(f"the plant has no {name!r} output, which the PD law needs")
    if sys.ninputs != 1:
        raise ValueError(f"the plant has {sys.ninputs} inputs; the PD law drives one "
                         "(the motor command)")
    C = sys.C
    return (C[sys.output_labels.index("hub_angle")], C[sys.output_labels.index("hub_rate")])


def pd_matrices(sys: ct.StateSpace, p, d) -> np.ndarray:
    """The PD loop's state matrices A − B(p·C_hub + d·C_rate), one per gain pair (eq. 4.29).

    Parameters
    ----------
    sys : control.StateSpace
        A :func:`beamlab.plant` with ``hub_angle`` and ``hub_rate`` outputs.
    p, d : array_like, shape (k,)
        The proportional and derivative gains (in the plant's units).

    Returns
    -------
    numpy.ndarray, shape (k, n, n)

    Raises
    ------
    ValueError
        If the plant lacks the ``hub_angle`` or ``hub_rate`` output.
    """
    c_hub, c_rate = _pd_rows(sys)
    gains = np.asarray(p, dtype=float)[:, None] * c_hub + np.asarray(d, dtype=float)[:, None] * c_rate
    return sys.A[None, :, :] - sys.B[None, :, :] @ gains[:, None, :]


def _open_loop_order(ev: np.ndarray) -> tuple[np.ndarray, list[int]]:
    """Open-loop poles ordered [real poles slowest first, pair 1 (+, −), pair 2, …] and the
    mode each belongs to (0 for the real poles, i for the i-th pair in frequency order)."""
    cplx = is_complex(ev)
    real = np.sort_complex(ev[~cplx].real.astype(complex))[::-1]      # 0, −b: slowest first
    upper = ev[cplx & (ev.imag > 0)]
    upper = upper[np.argsort(np.abs(upper))]
    ordered = [*real] + [z for u in upper for z in (u, np.conj(u))]
    modes = [0] * len(real) + [i for i in range(1, len(upper) + 1) for _ in (0, 1)]
    return np.array(ordered, dtype=complex), modes


def _row_modes(poles: np.ndarray, branch_mode, n_flex: int) -> np.ndarray:
    """Table 4.2's label of every pole (vectorised over rows): complex pairs by frequency
    order, taking the highest mode numbers if some pair has reached the real axis; real poles
    by their branch."""
    cplx = is_complex(poles.ravel()).reshape(poles.shape)
    key = np.where(cplx, np.abs(poles), np.inf)
    order = np.argsort(key, axis=1, kind="stable")
    rank = np.empty_like(order)
    np.put_along_axis(rank, order, np.arange(poles.shape[1])[None, :].repeat(len(poles), 0),
                      axis=1)
    n_pairs = cplx.sum(axis=1, keepdims=True) // 2
    labels = n_flex - n_pairs + 1 + rank // 2
    return np.where(cplx, labels, np.asarray(branch_mode)[None, :]).astype(int)


def _jump(a: np.ndarray, b: np.ndarray) -> float:
    """The largest move of a pole between two pole sets, each matched to its nearest
    neighbour, relative to max(|s|, 1 s⁻¹)."""
    _, cols = linear_sum_assignment(np.abs(a[:, None] - b[None, :]))
    return float(np.max(np.abs(a - b[cols]) / np.maximum(np.abs(a), 1.0)))


def _refine(sys, rigid, zeta_r, w, p, d, ev, tracked, max_step):
    """Insert family members by halving the intervals where a pole jumps too far."""
    jumps = np.max(np.abs(np.diff(tracked, axis=0)) / np.maximum(np.abs(tracked[:-1]), 1.0),
                   axis=1)
    intervals = [(w[k], ev[k], w[k + 1], ev[k + 1]) for k in np.nonzero(jumps > max_step)[0]]
    new_w, new_p, new_d, new_ev = [w], [p], [d], [ev]
    for _ in range(12):                      # each pass halves; a break point needs ~log2
        if not intervals:
            break
        mids = np.array([0.5 * (wl + wr) for wl, _, wr, _ in intervals])
        extra = pd_family(rigid, mids, zeta_r=zeta_r)
        ev_mid = np.linalg.eigvals(pd_matrices(sys, extra.p, extra.d))
        new_w.append(mids), new_p.append(extra.p), new_d.append(extra.d), new_ev.append(ev_mid)
        following = []
        for (wl, el, wr, er), wm, em in zip(intervals, mids, ev_mid):
            if _jump(el, em) > max_step:
                following.append((wl, el, wm, em))
            if _jump(em, er) > max_step:
                following.append((wm, em, wr, er))
        intervals = following
    w, p, d, ev = (np.concatenate(x) for x in (new_w, new_p, new_d, new_ev))
    order = np.argsort(w, kind="stable")
    return w[order], p[order], d[order], ev[order]


def pd_root_locus(sys: ct.StateSpace, family: PDFamily, *, max_step: float | None = None
                  ) -> RootLocus:
    """The root locus of §4.4.3: eig(A − B(p_i·C_hub + d_i·C_rate)) for each member of a family.

    The thesis varies p and d in tandem along the design family of eqs 4.19–4.20, so the
    parameter of the locus is the rigid-body pole frequency ω_r (Fig. 4.4), not one loop gain.
    The eigenvalues of the stacked closed-loop matrices (eq. 4.29) are computed in one
    vectorised call (about 10 ms for 500 gains on the 5-mode plant), then the branches are
    tracked by nearest-neighbour matching (an optimal assignment of each gain's poles to the
    previous gain's) so that every column is one continuous branch.

    ``control.root_locus_map`` is deliberately not used: it works through the loop's transfer
    function, whose polynomial coefficients lose accuracy as the model grows (about 1e-11
    relative pole error at 20 modes) and overflow float64 from about 42 flexible modes
    (``benchmarks/README.md``), and it sweeps one scalar gain, whereas here p and d move
    together. The eigenvalues of the state matrix, the locus's own linear algebra, stay exact.

    Parameters
    ----------
    sys : control.StateSpace
        A :func:`beamlab.plant` with ``hub_angle`` and ``hub_rate`` outputs (units "ad" and
        normalisation "hub_angle" for the thesis's gains).
    family : PDFamily
        From :func:`pd_family` on this plant's :func:`rigid_body_plant`; its ω_r must
        increase strictly (consecutive members are matched).
    max_step : float, optional, keyword-only
        If given, members are inserted (halving intervals, up to 12 times) wherever a pole
        moves by more than ``max_step`` × max(|s|, 1 s⁻¹) between consecutive members, so that
        the branches are smooth where the poles move fast (where two meet on the real axis).
        The family's own members are all kept. None (default): exactly the family.

    Returns
    -------
    RootLocus
        Along ``omega_r_rad_s`` [rad/s] (read as ``.omega_r_rad_s``), with the family's gains
        ``.p``, ``.d`` and frequency ``.omega_r_hz`` at each row (``along``) and its damping
        ratio ``.zeta_r`` (``info``). ``poles[k, j]`` is branch ``j`` at ``omega_r_rad_s[k]``;
        branch ``j`` leaves from ``open_loop_poles[j]``, which belongs to mode
        ``branch_mode[j]`` (0 for the rigid body's real poles 0 and −b, i for the i-th
        flexible pair in frequency order); ``modes[k, j]`` labels each pole as Table 4.2
        does: a complex pole by its pair's place in frequency order (see
        :func:`pole_table`), a real pole by the branch it is on.

    Raises
    ------
    ValueError
        If ``family`` is not a :class:`PDFamily` with strictly increasing ω_r, ``max_step``
        is not positive, the plant lacks the hub outputs, or (when refining) the family was
        not made from this plant's rigid body.
    """
    if not isinstance(family, PDFamily):
        raise ValueError(f"family = {type(family).__name__}: pass a PDFamily from pd_family(...)")
    w = np.asarray(family.omega_r_rad_s, dtype=float)
    if w.size == 0:
        raise ValueError("family has no omega_r values (rad/s)")
    if w.size > 1 and np.any(np.diff(w) <= 0):
        k = int(np.argmax(np.diff(w) <= 0))
        raise ValueError(f"omega_r_rad_s must increase strictly: {w[k]!r} rad/s is followed "
                         f"by {w[k + 1]!r} rad/s")
    if max_step is not None and not (np.isfinite(max_step) and max_step > 0):
        raise ValueError(f"max_step = {max_step!r}: a relative pole step must be positive")
    p, d = np.asarray(family.p, float), np.asarray(family.d, float)
    ev = np.linalg.eigvals(pd_matrices(sys, p, d))
    open_loop, branch_mode = _open_loop_order(np.linalg.eigvals(sys.A))
    tracked = track_branches(ev, open_loop)
    if max_step is not None and w.size > 1:
        rigid = rigid_body_plant(sys)
        if not np.allclose(p, w**2 / rigid.a, rtol=1e-9):
            raise ValueError("family was not made from this plant's rigid body "
                             "(p ≠ omega_r²/a); refining needs pd_family(rigid_body_plant(sys), …)")
        w, p, d, ev = _refine(sys, rigid, family.zeta_r, w, p, d, ev, tracked, max_step)
        tracked = track_branches(ev, open_loop)
    modes = _row_modes(tracked, branch_mode, max(branch_mode))
    return RootLocus(parameter=w, poles=tracked, open_loop_poles=open_loop,
                     parameter_name="omega_r_rad_s", parameter_unit="rad/s",
                     along={"omega_r_hz": w / (2 * np.pi), "p": p, "d": d},
                     branch_mode=tuple(branch_mode), modes=modes,
                     info={"zeta_r": float(family.zeta_r)})


# --- the pole table of Table 4.2 --------------------------------------------------------------

@dataclass(frozen=True)
class ModePole:
    """One closed-loop pole labelled as in thesis Table 4.2.

    ``mode`` is ``"0"`` for the slowest real pole (the rigid-body mode; a complex pair when
    the rigid-body design has ζ_r < 1), ``"1"``…``"n"`` for
    the complex pairs in frequency order (the pole with positive imaginary part is kept), and
    ``"0b"``, ``"0c"``, … for the other real poles. ``freq_hz`` = |s|/2π, ``damping_ratio`` =
    −Re s/|s| (1 for a stable real pole), ``time_constant_s`` = −1/Re s (negative for an
    unstable pole, inf on the imaginary axis).
    """

    mode: str
    freq_hz: float
    damping_ratio: float
    time_constant_s: float
    pole: complex

    @property
    def is_real(self) -> bool:
        return self.pole.imag == 0.0

    @property
    def stable(self) -> bool:
        return self.pole.real < 0.0


def _mode_pole(mode: str, s: complex) -> ModePole:
    mag = abs(s)
    with np.errstate(divide="ignore", invalid="ignore"):
        zeta = -s.real / mag if mag > 0 else np.nan
        tau = -1.0 / s.real if s.real != 0 else np.inf
    return ModePole(mode=mode, freq_hz=mag / (2 * np.pi), damping_ratio=float(zeta),
                    time_constant_s=float(tau), pole=complex(s))


def _label_poles(ev: np.ndarray, n_flex: int) -> list[ModePole]:
    cplx = is_complex(ev)
    upper = ev[cplx & (ev.imag > 0)]
    upper = upper[np.argsort(np.abs(upper))]
    if len(upper) > n_flex + 1:
        raise ValueError(f"the system has {len(upper)} complex pole pairs but n_flex = "
                         f"{n_flex} flexible modes (and one rigid-body pair at most): pass the "
                         "number of flexible modes it has")
    real = ev[~cplx].real
    real = real[np.argsort(np.abs(real))]                     # slowest first
    rigid = [complex(s) for s in upper[:max(len(upper) - n_flex, 0)]]  # ζ_r < 1
    upper = upper[len(rigid):]
    zeros = rigid + [complex(s) for s in real]
    out = []
    if zeros:
        out.append(_mode_pole("0", zeros[0]))
    # Pairs take the highest mode numbers: a low mode whose poles have reached the real axis
    # (mode 1 on part of the locus) is the one missing.
    first = n_flex - len(upper) + 1
    out += [_mode_pole(str(first + i), complex(s)) for i, s in enumerate(upper)]
    out += [_mode_pole(f"0{chr(ord('b') + i)}", s) for i, s in enumerate(zeros[1:])]
    return out


def pole_table(sys_or_A, n_flex: int) -> list[ModePole]:
    """The poles of a closed (or open) loop labelled by mode, as thesis Table 4.2 does.

    The complex pairs are matched to the flexible modes 1…n in frequency order, the slowest
    real pole to mode 0 (the rigid body); the other real poles follow as ``"0b"``, ``"0c"``, …
    (with Table 4.1's gains on the 5-mode plant there is one, at about −28.6 1/s). If fewer
    than ``n_flex`` pairs remain (a mode's poles on the real axis), the pairs take the highest
    mode numbers and the lowest mode is absent from the list; its real poles are among the
    extra ones. If there are ``n_flex + 1`` pairs (a rigid-body design with ζ_r < 1), the
    slowest pair is mode 0 and the real poles are extra.

    Parameters
    ----------
    sys_or_A : control.StateSpace or array_like
        The closed loop (e.g. :func:`pd_closed_loop`) or its square state matrix.
    n_flex : int
        The number of flexible modes in the model.

    Returns
    -------
    list of ModePole
        Mode 0, then the flexible modes in order, then the extra real poles.

    Raises
    ------
    ValueError
        If the state matrix is not square, real and finite, ``n_flex`` is not a whole
        number ≥ 0, or there are more complex pairs than ``n_flex`` + 1.
    """
    A = sys_or_A.A if isinstance(sys_or_A, ct.StateSpace) else sys_or_A
    try:
        A = np.asarray(A, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"sys_or_A = {type(sys_or_A).__name__}: pass a control.StateSpace "
                         "or a real square matrix") from None
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] == 0:
        raise ValueError(f"sys_or_A has shape {A.shape}: the state matrix must be square")
    if not np.all(np.isfinite(A)):
        raise ValueError("sys_or_A has non-finite entries (NaN or inf)")
    n_flex = check_count("n_flex", n_flex, minimum=0, unit="flexible modes")
    return _label_poles(np.linalg.eigvals(A), n_flex)


# --- the step response -------------------------------------------------------------------------

def pd_step_response(sys: ct.StateSpace, p: float, d: float, t_s, *, reference: float,
                     output: str = "hub_angle") -> TimeResponse:
    r"""One output's response to a step of the hub-angle reference, under the PD law.

    The law is :math:`u = p\,(\psi_{ref} - y_h) - d\,\dot y_h`, i.e. eq. 4.25 with
    :math:`r = p\,\psi_{ref}`, so that the hub settles at ``reference`` (in the plant's units
    of the hub angle: AD units for ``units="ad"``). The response is evaluated from the
    eigenvalues of :math:`A_{pd}` (exact for the step), or, if the eigenvectors are nearly
    dependent (two poles about to meet), by exact zero-order-hold stepping on the uniform
    grid (:func:`beamlab.linsys.modal_step_response`).

    Parameters
    ----------
    sys : control.StateSpace
        A :func:`beamlab.plant` with ``hub_angle`` and ``hub_rate`` outputs (input
        ``command``, AD units, or ``torque``, SI units).
    p, d : float
        The PD gains (finite).
    t_s : array_like
        Uniformly spaced times from 0 [s].
    reference : float, keyword-only
        The step of the hub-angle reference, in the hub angle's units.
    output : str, keyword-only
        Which output to return (default the hub angle).

    Returns
    -------
    beamlab.responses.TimeResponse
        One signal, the output named with its unit: ``hub_angle_ad`` (``hub_angle_rad`` for
        an SI plant), ``tip_m``, ``gauge0_ad`` (``gauge0`` strain), a rate with ``_s``
        appended (``hub_rate_ad_s``); info ``reference``, ``p``, ``d``. It grows without
        bound for an unstable design.

    Raises
    ------
    ValueError
        For an output the plant does not have, a plant input other than ``command`` or
        ``torque``, gains or a reference that are not finite.
    """
    c_hub, c_rate = _pd_rows(sys)
    if output not in sys.output_labels:
        raise ValueError(f"output = {output!r}: the plant's outputs are "
                         + ", ".join(sys.output_labels))
    if not (np.isfinite(p) and np.isfinite(d)):
        raise ValueError(f"p = {p!r}, d = {d!r}: the PD gains must be finite")
    if not np.isfinite(reference):
        raise ValueError(f"reference = {reference!r}: the step must be finite")
    units = {"command": {"hub": "ad", "gauge": "ad", "m": "m"},
             "torque": {"hub": "rad", "gauge": "", "m": "m"}}.get(sys.input_labels[0])
    if units is None:
        raise ValueError(f"the plant's input is {sys.input_labels[0]!r}: need a beamlab.plant "
                         "(input 'command' or 'torque'), whose outputs' units are known")
    base = output[:-len("_rate")] if output.endswith("_rate") else output
    unit = units["hub" if base in ("hub", "hub_angle") else "gauge" if base.startswith("gauge")
                 else "m"]
    if output.endswith("_rate"):
        unit = f"{unit}_s" if unit else "1_s"
    name = f"{output}_{unit}" if unit else output
    A = sys.A - sys.B @ (p * c_hub + d * c_rate)[None, :]
    b = sys.B[:, 0] * (p * reference)
    c = sys.C[sys.output_labels.index(output)]
    t = np.asarray(t_s, dtype=float)
    return TimeResponse(t, {name: modal_step_response(A, b, c, t)},
                        info={"reference": float(reference), "p": float(p), "d": float(d)})
