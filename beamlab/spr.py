r"""The synthesized strictly-positive-real second loop with Lyapunov weights (thesis §4.5).

After the hub PD loop (§4.4) the PD-compensated plant :math:`\Sigma_{pd}`,
:math:`\dot x = A_{pd}x + Br` (eqs 4.28–4.29), is exponentially stable. Theorem 1a (eqs
4.3–4.7) then gives, for any weight :math:`L = L^T > 0`, an output row that makes
:math:`\Sigma_{pd}` strictly positive real:

.. math:: A_{pd}^TP + PA_{pd} = -L, \qquad C_{spr} = B^TP \qquad (4.30,\ 4.41),

and by the passivity theorem a second loop :math:`u = r - (p\,B_{shift}^T + d\,B^T +
C_{spr})x` (4.40) closed through this output is stable with an infinite gain margin. The
weight is block diagonal per mode, :math:`L = \mathrm{diag}(\alpha_0 l_0, \alpha_1 l_1,
\dots)` with :math:`l_i = I_2` (4.35), and Table 4.3 prints the relative weights
:math:`\alpha_i/\alpha_0`.

Because the PD loop couples the modes, the thesis also designs in a real modal basis of
:math:`A_{pd}` (the *decoupled* design, eqs 4.31–4.39, 4.43): :math:`\hat A = M^{-1}A_{pd}M`
block diagonal, :math:`\hat B = M^{-1}B`, one Lyapunov equation per block, and
:math:`C_{sprd} = B^T(M^{-T}\hat PM^{-1})`.

Choices this module makes where the thesis is silent (each documented where it is made):

* the absolute scale :math:`\alpha_0` is not printed; it is inferred once from Table 4.2
  (:func:`beamlab.thesis.infer_alpha0`, recorded in ``data/hughes1992.toml`` ``[other] spr_alpha0``);
* the design model is the thesis's "four mode plant model (eight states)" (§4.1): modes 0–3,
  the four weights of Table 4.3; the synthesized row is zero on the states of the modes left
  out (:data:`EXTRA_MODE_RULE` gives the weight used when a design model includes more modes);
* the decoupled design depends on how the columns of :math:`M` are scaled, which the thesis
  does not say (:func:`modal_form`).

All gains are in the thesis's controller units: the plant of ``beamlab.plant(params, n_flex,
units="ad", normalisation="hub_angle")`` (command in A/D units, states scaled so that the
hub-angle row is :math:`B` shifted, eq. 3.23).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import control as ct
import numpy as np
import scipy.linalg as sla

from . import passivity, published
from .linsys import pole_tolerance
from .params import Testbed, check_count, testbed
from .pd import pd_closed_loop, pole_table

__all__ = ["DESIGNS", "SCALINGS", "EXTRA_MODE_RULE", "SPRWeights", "ModalForm", "SPRDesign",
           "table4_3_weights", "alpha0_inferred", "overdamping_factor", "modal_form",
           "coupled_spr", "decoupled_spr", "spr_design", "spr_output", "spr_closed_loop",
           "feedback_gains", "pd_spr_gains", "spr_pr_test", "spr_output_zeros", "ModeSummary",
           "mode_summary"]

#: The two designs of §4.5: on Σ_pd itself (4.30, 4.41) or in its real modal basis (4.31–4.43).
DESIGNS = ("coupled", "decoupled")

#: Column scalings of the real modal matrix M (see :func:`modal_form`).
SCALINGS = ("eig", "own_mode")

#: The rule for a mode beyond the four of Table 4.3 when a design model includes it: L must
#: be positive definite, so it needs a weight; it gets the smallest relative weight printed
#: in either row of Table 4.3, which is 1 (= α_0, the rigid-body mode's weight).
EXTRA_MODE_RULE = "smallest printed relative weight (1, i.e. alpha_0)"


# --- weights (eq. 4.35, Table 4.3) -----------------------------------------------------------

@dataclass(frozen=True)
class SPRWeights:
    r"""The Lyapunov weight :math:`L = \mathrm{diag}(\alpha_0 l_0, \dots, \alpha_k l_k)` (eq. 4.35).

    Parameters
    ----------
    alpha : sequence of float
        α_i > 0 for the modes 0..k of the design model, absolute (controller units).
    l : sequence of 2×2 arrays, optional
        The per-mode weights l_i = l_iᵀ > 0 (how the two states of one mode are weighted);
        default I₂ for every mode, as in the thesis (§4.5.1).
    """

    alpha: tuple[float, ...]
    l: tuple[tuple[tuple[float, float], tuple[float, float]], ...] | None = None

    def __post_init__(self) -> None:
        try:
            alpha = tuple(float(a) for a in np.atleast_1d(np.asarray(self.alpha, dtype=float)))
        except (TypeError, ValueError):
            raise ValueError(f"alpha = {self.alpha!r}: must be a sequence of numbers, one "
                             "Lyapunov weight per mode (eq. 4.35)") from None
        if not alpha:
            raise ValueError("alpha = (): at least the rigid-body mode's weight is needed")
        for i, a in enumerate(alpha):
            if not np.isfinite(a) or a <= 0:
                raise ValueError(f"alpha[{i}] = {a!r} (controller units): every Lyapunov "
                                 "weight must be positive and finite, since L must be "
                                 "positive definite (eqs 4.9, 4.30)")
        object.__setattr__(self, "alpha", alpha)
        if self.l is not None:
            blocks = []
            if len(self.l) != len(alpha):
                raise ValueError(f"l has {len(self.l)} blocks for {len(alpha)} weights alpha: "
                                 "give one 2x2 block per mode")
            for i, block in enumerate(self.l):
                b = np.asarray(block, dtype=float)
                if b.shape != (2, 2) or not np.all(np.isfinite(b)):
                    raise ValueError(f"l[{i}] = {block!r}: must be a finite 2x2 matrix")
                if not np.allclose(b, b.T, rtol=1e-12, atol=0):
                    raise ValueError(f"l[{i}] = {b.tolist()}: must be symmetric (eq. 4.36)")
                if np.linalg.eigvalsh(b).min() <= 0:
                    raise ValueError(f"l[{i}] = {b.tolist()}: must be positive definite "
                                     f"(eigenvalues {np.linalg.eigvalsh(b).tolist()})")
                blocks.append(tuple(tuple(float(v) for v in row) for row in b))
            object.__setattr__(self, "l", tuple(blocks))

    @property
    def n_modes(self) -> int:
        """Modes 0..k covered: k + 1."""
        return len(self.alpha)

    @property
    def relative(self) -> np.ndarray:
        """α_i/α_0, as Table 4.3 prints them."""
        a = np.asarray(self.alpha)
        return a / a[0]

    def block(self, i: int) -> np.ndarray:
        """α_i l_i, the weight of mode i (2×2)."""
        li = np.eye(2) if self.l is None else np.asarray(self.l[i])
        return self.alpha[i] * li

    @property
    def L(self) -> np.ndarray:
        """The block-diagonal weight L of eq. 4.35 (2(k+1) square)."""
        return sla.block_diag(*[self.block(i) for i in range(self.n_modes)])

    def scaled(self, factor: float) -> "SPRWeights":
        """Every α_i times ``factor`` (> 0)."""
        return SPRWeights(tuple(factor * a for a in self.alpha), self.l)

    @classmethod
    def from_relative(cls, relative, alpha0: float | None = None) -> "SPRWeights":
        """Weights α_i = α_0·relative[i] (relative[0] is normally 1); α_0 default inferred."""
        a0 = alpha0_inferred() if alpha0 is None else float(alpha0)
        if not np.isfinite(a0) or a0 <= 0:
            raise ValueError(f"alpha0 = {alpha0!r} (controller units): must be positive")
        return cls(tuple(a0 * float(r) for r in np.atleast_1d(relative)))


def _table4_3_relative(design: str) -> np.ndarray:
    if design not in DESIGNS:
        raise ValueError(f"design = {design!r}: choose 'coupled' or 'decoupled' (Table 4.3)")
    t = published.load("hughes1992_table4_3")
    cols = [c for c in t.columns if c.startswith("alpha")]
    return np.array([t.value("design", design, c) for c in cols])


def table4_3_weights(design: str = "coupled", n_flex: int | None = None,
                     alpha0: float | None = None) -> SPRWeights:
    """The Lyapunov weights of Table 4.3 for modes 0..``n_flex``, absolute.

    Parameters
    ----------
    design : {"coupled", "decoupled"}
        The row of Table 4.3.
    n_flex : int, optional
        Flexible modes of the design model; default the modes the table prints (0–3, the
        thesis's four-mode design model). Modes beyond get the weight of :data:`EXTRA_MODE_RULE`
        (α_0 times the smallest printed relative weight, 1); fewer modes take the first ones.
    alpha0 : float, optional
        The absolute scale α_0 (controller units); default the inferred
        :func:`alpha0_inferred`.
    """
    rel = _table4_3_relative(design)
    if n_flex is None:
        n_flex = rel.size - 1
    check_count("n_flex", n_flex, minimum=1, unit="flexible modes")
    extra = np.full(max(0, n_flex + 1 - rel.size), rel.min())
    return SPRWeights.from_relative(np.concatenate([rel, extra])[:n_flex + 1], alpha0)


def alpha0_inferred(params: Testbed | None = None) -> float:
    """α_0 of the SPR weights, inferred once (``data/hughes1992.toml`` [other] spr_alpha0)."""
    p = testbed("hughes1992") if params is None else params
    if "spr_alpha0" not in p.other:
        raise ValueError(f"testbed {p.name!r} has no [other] spr_alpha0: the SPR weight "
                         "scale is inferred for the thesis testbed only")
    return float(p.other["spr_alpha0"].value)


# --- the real modal form of A_pd (eqs 4.31, 4.35) -------------------------------------------

@dataclass(frozen=True, eq=False)
class ModalForm:
    r"""A real modal similarity of :math:`A_{pd}`: :math:`\hat A = M^{-1}A_{pd}M` (eq. 4.31).

    ``M``'s columns come in pairs, one pair per mode (block 0 the rigid-body mode, then the
    flexible modes by increasing natural frequency); ``A_hat`` is block diagonal with those
    2×2 blocks (the off-block round-off, ``residual`` relative to ‖A‖, is set to zero);
    ``eigenvalues`` the two eigenvalues of each block.
    """

    M: np.ndarray
    M_inv: np.ndarray
    A_hat: np.ndarray
    eigenvalues: tuple[tuple[complex, complex], ...]
    scaling: str
    residual: float

    @property
    def n_modes(self) -> int:
        return self.A_hat.shape[0] // 2

    def block(self, i: int) -> np.ndarray:
        """The 2×2 block a_i of mode i (eq. 4.35)."""
        s = slice(2 * i, 2 * i + 2)
        return self.A_hat[s, s]


def _require_hurwitz(A: np.ndarray, what: str = "A_pd") -> np.ndarray:
    ev = np.linalg.eigvals(A)
    worst = ev[int(np.argmax(ev.real))]
    if not worst.real < 0:
        raise ValueError(
            f"{what} has the eigenvalue {worst.real:.4g}{worst.imag:+.4g}j rad/s with a real "
            "part ≥ 0: the PD-compensated plant is not exponentially stable, so no SPR output "
            "exists (Theorem 1a, eq. 4.30); choose PD gains p > 0, d > 0 that stabilise it "
            "(Table 4.1: p = 2.472, d = 1.287)")
    return ev


def modal_form(A, scaling: str = "eig") -> ModalForm:
    """The real block-diagonal modal form of A_pd, grouped and ordered by mode (eq. 4.31).

    Parameters
    ----------
    A : (2n, 2n) array
        A Hurwitz A_pd of modes 0..n−1 (states q0, q0_dot, q1, …).
    scaling : {"eig", "own_mode"}
        How each pair of columns of M is scaled; the decoupled design's weights mean
        something only together with it, and the thesis does not say. ``"eig"``: the
        eigenvectors as ``numpy.linalg.eig`` returns them (LAPACK: unit 2-norm, as MATLAB's
        ``eig``), a complex pair v, v̄ giving the columns [Re v, Im v] (MATLAB's ``cdf2rdf``)
        and the two real poles of the rigid-body mode their two real eigenvectors.
        ``"own_mode"``: each pair right-multiplied so that its mode's own 2×2 part of M is
        I₂; then x̂_i ≈ (q_i, q̇_i) wherever the PD coupling is weak, and α_i weighs
        nearly the same states as in the coupled design.

    Raises
    ------
    ValueError
        If A is not Hurwitz, or its real eigenvalues are not exactly the two of the rigid
        mode (nor none, when the rigid mode is an underdamped pair).
    """
    A = np.asarray(A, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] % 2:
        raise ValueError(f"A has shape {A.shape}: expected a square matrix with two states "
                         "per mode")
    if scaling not in SCALINGS:
        raise ValueError(f"scaling = {scaling!r}: choose 'eig' or 'own_mode'")
    n = A.shape[0]
    _require_hurwitz(A)
    ev, V = np.linalg.eig(A)
    tol = pole_tolerance(ev)
    pairs = sorted((i for i in range(n) if ev[i].imag > tol), key=lambda i: abs(ev[i]))
    reals = sorted((i for i in range(n) if abs(ev[i].imag) <= tol), key=lambda i: abs(ev[i]))
    blocks, eigs = [], []
    if len(reals) == 2:
        blocks.append(V[:, reals].real)
        eigs.append((complex(ev[reals[0]].real), complex(ev[reals[1]].real)))
    elif reals:
        raise ValueError(
            f"A_pd has {len(reals)} real eigenvalues "
            f"({', '.join(f'{ev[i].real:.4g}' for i in reals)} 1/s): the modal form groups the "
            "two real poles of the rigid-body mode into its block and one complex pair into "
            "each flexible mode's; here some flexible mode is overdamped, so its modes cannot "
            "be grouped")
    for i in pairs:
        blocks.append(np.column_stack([V[:, i].real, V[:, i].imag]))
        eigs.append((complex(ev[i]), complex(np.conj(ev[i]))))
    if scaling == "own_mode":
        scaled = []
        for k, W in enumerate(blocks):
            own = W[2 * k:2 * k + 2]
            if abs(np.linalg.det(own)) < 1e-12 * np.linalg.norm(W) ** 2:
                raise ValueError(f"mode {k}'s eigenvectors have no part in its own states: "
                                 "the 'own_mode' scaling is undefined; use scaling='eig'")
            scaled.append(W @ np.linalg.inv(own))
        blocks = scaled
    M = np.column_stack(blocks)
    M_inv = np.linalg.inv(M)
    A_hat = M_inv @ A @ M
    mask = sla.block_diag(*[np.ones((2, 2))] * (n // 2)).astype(bool)
    residual = float(np.abs(A_hat[~mask]).max() / np.abs(A).max()) if n > 2 else 0.0
    return ModalForm(M=M, M_inv=M_inv, A_hat=np.where(mask, A_hat, 0.0),
                     eigenvalues=tuple(eigs), scaling=scaling, residual=residual)


# --- the designs ----------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class SPRDesign:
    """A synthesized SPR output for Σ_pd (eqs 4.30–4.43).

    ``C`` is the output row on all of Σ_pd's states (zero on the modes left out of the design
    model); ``P`` and ``L`` are in the original coordinates of the design model, with
    A_dᵀP + PA_d = −L and C[:n] = B_dᵀP (for the decoupled design P = M⁻ᵀP̂M⁻¹ and
    L = M⁻ᵀL̂M⁻¹); ``modal`` and ``P_hat`` are the decoupled design's M and P̂ (None when
    coupled).
    """

    design: str
    weights: SPRWeights
    sys_pd: ct.StateSpace
    C: np.ndarray
    P: np.ndarray
    L: np.ndarray
    modal: ModalForm | None = None
    P_hat: np.ndarray | None = None
    scaling: str | None = None

    @property
    def n_design_states(self) -> int:
        """States of the design model (the leading ones of Σ_pd)."""
        return self.P.shape[0]

    @property
    def n_design_flex(self) -> int:
        """Flexible modes of the design model."""
        return self.n_design_states // 2 - 1

    @property
    def n_flex(self) -> int:
        """Flexible modes of Σ_pd."""
        return self.sys_pd.nstates // 2 - 1


def _design_model(sys_pd: ct.StateSpace, weights: SPRWeights):
    if not isinstance(weights, SPRWeights):
        raise ValueError(f"weights = {weights!r}: pass an SPRWeights (e.g. "
                         "table4_3_weights('coupled'))")
    n = 2 * weights.n_modes
    if sys_pd.ninputs != 1:
        raise ValueError(f"Σ_pd has {sys_pd.ninputs} inputs: the SPR synthesis is SISO (one "
                         "torque reference)")
    if n > sys_pd.nstates:
        raise ValueError(f"weights for {weights.n_modes} modes (0..{weights.n_modes - 1}) but "
                         f"Σ_pd has only {sys_pd.nstates // 2} modes")
    return np.asarray(sys_pd.A)[:n, :n], np.asarray(sys_pd.B)[:n], n


def _full_row(sys_pd: ct.StateSpace, row: np.ndarray) -> np.ndarray:
    C = np.zeros(sys_pd.nstates)
    C[:row.size] = np.ravel(row)
    return C


def coupled_spr(sys_pd: ct.StateSpace, weights: SPRWeights) -> SPRDesign:
    r"""The coupled SPR output: :math:`A_{pd}^TP + PA_{pd} = -L`, :math:`C_{spr} = B^TP`
    (eqs 4.30, 4.41, with :math:`L` of eq. 4.35).

    Parameters
    ----------
    sys_pd : control.StateSpace
        Σ_pd (from :func:`beamlab.pd.pd_closed_loop` or :func:`thesis_pd_system`), states
        q0, q0_dot, q1, …
    weights : SPRWeights
        One α_i per mode of the design model; the design model is Σ_pd's leading
        2·``weights.n_modes`` states (the thesis: modes 0–3). The row is zero beyond it.
    """
    A, B, n = _design_model(sys_pd, weights)
    _require_hurwitz(A)
    L = weights.L
    syn = passivity.synthesize_pr_output(A, B, L)
    return SPRDesign("coupled", weights, sys_pd, _full_row(sys_pd, syn.C), np.asarray(syn.P),
                     L)


def decoupled_spr(sys_pd: ct.StateSpace, weights: SPRWeights,
                  scaling: str = "eig") -> SPRDesign:
    r"""The decoupled SPR output (eqs 4.31–4.39, 4.43).

    In the real modal basis of :func:`modal_form`, :math:`\hat A = M^{-1}A_{pd}M` is block
    diagonal, :math:`\hat B = M^{-1}B = [b_0; b_1; …]`; each block gets its own Lyapunov
    equation :math:`a_i^Tp_i + p_ia_i = -\alpha_il_i` (4.38), so the weight of mode i acts on
    that mode alone (4.39), and :math:`C_{sprd} = B^T(M^{-T}\hat PM^{-1})` (4.43).

    Parameters
    ----------
    sys_pd, weights
        As for :func:`coupled_spr`.
    scaling : {"eig", "own_mode"}
        The column scaling of M (see :func:`modal_form`).
    """
    A, B, n = _design_model(sys_pd, weights)
    mf = _modal_form_cached(A.tobytes(), A.shape[0], scaling)
    B_hat = mf.M_inv @ B
    P_hat = np.zeros((n, n))
    for i in range(weights.n_modes):
        s = slice(2 * i, 2 * i + 2)
        P_hat[s, s] = passivity.synthesize_pr_output(mf.block(i), B_hat[s], weights.block(i)).P
    L_hat = weights.L
    P = mf.M_inv.T @ P_hat @ mf.M_inv
    C = (B_hat.T @ P_hat @ mf.M_inv).ravel()      # = Bᵀ M⁻ᵀ P̂ M⁻¹ (4.43)
    return SPRDesign("decoupled", weights, sys_pd, _full_row(sys_pd, C), (P + P.T) / 2,
                     mf.M_inv.T @ L_hat @ mf.M_inv, modal=mf, P_hat=P_hat, scaling=scaling)


@lru_cache(maxsize=16)
def _modal_form_cached(a_bytes: bytes, n: int, scaling: str) -> ModalForm:
    # A_pd is fixed while the weights move (the explorer): decompose it once.
    return modal_form(np.frombuffer(a_bytes, dtype=float).reshape(n, n), scaling)


def spr_design(sys_pd: ct.StateSpace, weights: SPRWeights, design: str = "coupled",
               scaling: str = "eig") -> SPRDesign:
    """:func:`coupled_spr` or :func:`decoupled_spr` by name (``scaling``: decoupled only)."""
    if design == "coupled":
        return coupled_spr(sys_pd, weights)
    if design == "decoupled":
        return decoupled_spr(sys_pd, weights, scaling)
    raise ValueError(f"design = {design!r}: choose 'coupled' or 'decoupled'")


# --- what the design gives ------------------------------------------------------------------

def spr_output(design: SPRDesign, model: str = "full") -> ct.StateSpace:
    """The synthesized output r → y_spr = C_spr x of Σ_pd (the SISO P_spr of eq. 4.30).

    ``model="full"``: on all of Σ_pd (the modes outside the design model included, whose
    states the row does not weigh); ``"design"``: on the design model alone, where Theorem 1a
    guarantees strict positive realness.
    """
    if model not in ("full", "design"):
        raise ValueError(f"model = {model!r}: choose 'full' or 'design'")
    sys_pd = design.sys_pd
    n = sys_pd.nstates if model == "full" else design.n_design_states
    return ct.ss(np.asarray(sys_pd.A)[:n, :n], np.asarray(sys_pd.B)[:n], design.C[None, :n],
                 np.zeros((1, 1)), states=sys_pd.state_labels[:n], inputs=["reference"],
                 outputs=["spr_output"], name=f"{sys_pd.name}_{design.design}_spr_output")


def spr_closed_loop(design: SPRDesign) -> ct.StateSpace:
    """The PD + SPR closed loop, u = r − (p·B_shiftᵀ + d·Bᵀ + C_spr)x (eqs 4.40, 4.42).

    Σ_pd already holds the PD part, so A_cl = A_pd − B·C_spr. Input ``reference``; outputs
    Σ_pd's and ``spr_output``.
    """
    sys_pd = design.sys_pd
    A = np.asarray(sys_pd.A) - np.asarray(sys_pd.B) @ design.C[None, :]
    C = np.vstack([np.asarray(sys_pd.C), design.C[None, :]])
    D = np.vstack([np.asarray(sys_pd.D), np.zeros((1, 1))])
    return ct.ss(A, sys_pd.B, C, D, states=sys_pd.state_labels, inputs=["reference"],
                 outputs=list(sys_pd.output_labels) + ["spr_output"],
                 name=f"{sys_pd.name}_{design.design}_spr")


def feedback_gains(sys: ct.StateSpace, p: float, d: float,
                   design: SPRDesign | None = None) -> np.ndarray:
    """The whole state-feedback row p·B_shiftᵀ + d·Bᵀ (+ C_spr) of eqs 4.25, 4.40, 4.42.

    ``sys`` is the open-loop plant (with ``hub_angle`` and ``hub_rate`` outputs, hub-angle
    normalisation, where those rows are B_shiftᵀ and Bᵀ).
    """
    labels = list(sys.output_labels)
    for name in ("hub_angle", "hub_rate"):
        if name not in labels:
            raise ValueError(f"the plant has no {name!r} output, which the PD law needs")
    C = np.asarray(sys.C)
    K = p * C[labels.index("hub_angle")] + d * C[labels.index("hub_rate")]
    if design is not None:
        if design.C.size != K.size:
            raise ValueError(f"the design has {design.C.size} states, the plant {K.size}")
        K = K + design.C
    return K


def pd_spr_gains(model: ct.StateSpace, p: float, d: float, weights: SPRWeights | None = None,
                 design: str = "coupled") -> tuple[np.ndarray, np.ndarray | None]:
    r"""The PD row and the SPR row of the two-loop law on a design model (eqs 4.25, 4.40–4.43).

    :math:`K_{pd} = p\,B_{shift}^T + d\,B^T` (:func:`feedback_gains`) and, with ``weights``,
    the synthesized row :math:`C_{spr}` of ``design`` (:func:`spr_design`) around
    :math:`\Sigma_{pd}` = ``model`` closed by that PD law (:func:`beamlab.pd.pd_closed_loop`).

    Parameters
    ----------
    model : control.StateSpace
        The design model (hub-angle normalisation, with ``hub_angle`` and ``hub_rate`` outputs).
    p, d : float
        The PD gains (controller units).
    weights : SPRWeights, optional
        The Lyapunov weights; None: the PD law alone.
    design : {"coupled", "decoupled"}

    Returns
    -------
    tuple
        ``(K, C_spr)`` on the model's states; ``C_spr`` is None without weights.

    Raises
    ------
    ValueError
        For a model without the hub outputs, a PD loop that is not stable or an unknown design.
    """
    K = feedback_gains(model, p, d)
    if weights is None:
        return K, None
    return K, np.asarray(spr_design(pd_closed_loop(model, p, d), weights, design).C, float)


def spr_pr_test(design: SPRDesign, model: str = "design", omega_rad_s=None):
    """The frequency-domain positive-realness test (eqs 4.11–4.12) of the synthesized output.

    Returns :class:`beamlab.passivity.PRFrequencyResult`; ``model`` as for :func:`spr_output`
    (``"design"``: PR by construction; ``"full"``: with the modes the design left out).
    """
    return passivity.pr_frequency_test(spr_output(design, model), omega_rad_s)


def spr_output_zeros(design: SPRDesign, model: str = "full") -> np.ndarray:
    """The transmission zeros of r → C_spr·x [rad/s], the rightmost first.

    A strictly positive real output is minimum phase, so on the design model every zero lies
    in the open left half plane; a zero with a positive real part (non-minimum phase) appears
    only when the output is formed from something other than the ideal design-model states
    (the unmodelled modes and observers of §4.6, Fig. 5.8).
    """
    z = np.asarray(spr_output(design, model).zeros(), dtype=complex)
    return z[np.lexsort((np.abs(z), -z.real))]


@dataclass(frozen=True)
class ModeSummary:
    """Per-mode closed-loop numbers, keyed by mode number (Table 4.2's columns).

    ``freq_hz`` and ``damping_ratio`` for each flexible mode whose poles are a complex pair;
    ``time_constant_s`` for those and for mode 0 (its slowest real pole, as Table 4.2 gives
    it); ``poles`` is the full :func:`beamlab.pd.pole_table`; ``stable`` whether every pole
    is in the open left half plane; ``missing`` the flexible modes whose pair has become two
    real poles (an overdamped mode).
    """

    freq_hz: dict
    damping_ratio: dict
    time_constant_s: dict
    poles: tuple
    stable: bool
    missing: tuple


def mode_summary(sys_or_A, n_flex: int | None = None) -> ModeSummary:
    """Per-mode frequency [Hz], damping ratio and time constant [s] of a closed loop.

    Mode 0 (the rigid body, whose PD loop leaves two real poles) is described by its slowest
    time constant, as Table 4.2 does; each flexible mode by its pole pair
    (:func:`beamlab.pd.pole_table` labels them).
    """
    A = np.asarray(sys_or_A.A if isinstance(sys_or_A, ct.StateSpace) else sys_or_A)
    n = A.shape[0] // 2 - 1 if n_flex is None else n_flex
    rows = pole_table(A, n)
    f, z, tau = {}, {}, {}
    for r in rows:
        if not r.mode.isdigit():          # "0b", "0c": the other real poles
            continue
        m = int(r.mode)
        tau[m] = float(r.time_constant_s)
        if m > 0:
            f[m], z[m] = float(r.freq_hz), float(r.damping_ratio)
    return ModeSummary(f, z, tau, tuple(rows), bool(all(r.stable for r in rows)),
                       tuple(m for m in range(1, n + 1) if m not in f))


def overdamping_factor(sys_pd: ct.StateSpace, weights: SPRWeights, index: int,
                       design: str = "coupled", *, scaling: str = "eig",
                       factor_max: float = 100.0, rtol: float = 1e-4) -> float | None:
    """The smallest factor on the weight α_index at which a flexible mode becomes overdamped.

    Scales ``weights.alpha[index]`` alone (the others fixed) and bisects, on a log scale,
    between 1 and ``factor_max`` for the first factor at which the closed loop of
    :func:`spr_design` has a mode whose pole pair has turned into two real poles
    (:attr:`ModeSummary.missing`).

    Parameters
    ----------
    sys_pd : control.StateSpace
        Σ_pd (eqs 4.28–4.29).
    weights : SPRWeights
        The weights at factor 1 (e.g. :func:`table4_3_weights`).
    index : int
        The mode whose weight is scaled.
    design : {"coupled", "decoupled"}
    scaling : str, keyword-only
        The decoupled design's column scaling (:func:`modal_form`).
    factor_max : float, keyword-only
        The largest factor tried.
    rtol : float, keyword-only
        Relative accuracy of the factor.

    Returns
    -------
    float or None
        The factor, or None if no mode is overdamped up to ``factor_max``.

    Raises
    ------
    ValueError
        If a mode is already overdamped at factor 1, or for a bad index or factor_max.
    """
    alpha = np.asarray(weights.alpha, dtype=float)
    if not (isinstance(index, (int, np.integer)) and 0 <= index < alpha.size):
        raise ValueError(f"index = {index!r}: a mode of the weights, 0 to {alpha.size - 1}")
    if not factor_max > 1:
        raise ValueError(f"factor_max = {factor_max!r}: must be larger than 1")

    def overdamped(factor: float) -> bool:
        a = alpha.copy()
        a[index] *= factor
        d = spr_design(sys_pd, SPRWeights(a), design, scaling=scaling)
        return bool(mode_summary(spr_closed_loop(d)).missing)

    if overdamped(1.0):
        raise ValueError("a mode is already overdamped with the weights as given (factor 1)")
    if not overdamped(factor_max):
        return None
    lo, hi = 0.0, float(np.log(factor_max))
    while hi - lo > rtol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if overdamped(float(np.exp(mid))) else (mid, hi)
    return float(np.exp(hi))
