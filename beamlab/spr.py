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

* the design model is the leading modes of :math:`\Sigma_{pd}`, one weight per mode; the
  synthesized row is zero on the states of the modes left out;
* the decoupled design depends on how the columns of :math:`M` are scaled, which the thesis
  does not say (:func:`modal_form`).

The thesis's own weights (Table 4.3, with the inferred scale :math:`\alpha_0` and the rule for
modes beyond the four it prints) and its PD gains (Table 4.1) are its published design, in
:mod:`beamlab.thesis` (:func:`beamlab.thesis.spr_weights`, :func:`beamlab.thesis.table4_1_gains`);
this module synthesizes the output for any weights.

All gains are in the thesis's controller units: the plant of ``beamlab.plant(params, n_flex,
units="ad", normalisation="hub_angle")`` (command in A/D units, states scaled so that the
hub-angle row is :math:`B` shifted, eq. 3.23).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import control as ct
import numpy as np
import scipy.linalg as sla

from . import passivity
from .linsys import pole_tolerance
from .pd import pd_row, pole_table

__all__ = ["DESIGNS", "SCALINGS", "SPRWeights", "ModalForm", "SPRDesign", "overdamping_factor",
           "modal_form", "coupled_spr", "decoupled_spr", "spr_design", "spr_output",
           "spr_closed_loop", "feedback_gains", "spr_pr_test", "spr_output_zeros",
           "ModeSummary", "mode_summary"]

#: The two designs of §4.5: on Σ_pd itself (4.30, 4.41) or in its real modal basis (4.31–4.43).
DESIGNS = ("coupled", "decoupled")

#: Column scalings of the real modal matrix M (see :func:`modal_form`).
SCALINGS = ("eig", "own_mode")


# --- weights (eq. 4.35) ----------------------------------------------------------------------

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
    alpha0 : float, optional, keyword-only
        The absolute scale α_0 these weights already contain, when they were built from
        relative weights (:meth:`from_relative`, ``beamlab.thesis.spr_weights``); None for
        weights given absolutely. It guards :meth:`scaled` against applying α_0 twice and is
        not part of the comparison of two weights (only ``alpha`` and ``l`` are).

    Raises
    ------
    ValueError
        If a weight is not positive and finite, an ``l_i`` is not a symmetric positive
        definite 2×2 matrix, or ``alpha0`` is not positive and finite.
    """

    alpha: tuple[float, ...]
    l: tuple[tuple[tuple[float, float], tuple[float, float]], ...] | None = None
    alpha0: float | None = field(default=None, compare=False, kw_only=True)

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
        if self.alpha0 is not None:
            a0 = float(self.alpha0)
            if not np.isfinite(a0) or a0 <= 0:
                raise ValueError(f"alpha0 = {self.alpha0!r} (controller units): must be "
                                 "positive and finite")
            object.__setattr__(self, "alpha0", a0)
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
        """α_i l_i, the weight of mode i (2×2).

        Parameters
        ----------
        i : int
            The mode, 0 to ``n_modes`` − 1.

        Returns
        -------
        numpy.ndarray, shape (2, 2)
        """
        li = np.eye(2) if self.l is None else np.asarray(self.l[i])
        return self.alpha[i] * li

    @property
    def L(self) -> np.ndarray:
        """The block-diagonal weight L of eq. 4.35 (2(k+1) square)."""
        return sla.block_diag(*[self.block(i) for i in range(self.n_modes)])

    def scaled(self, factor: float) -> "SPRWeights":
        """Every α_i times ``factor``: the scale α_0 of unit-scale relative weights.

        Weights built from relative ones carry the α_0 they contain. Scaling unit-scale
        weights (``alpha0 = 1``, e.g. ``thesis.spr_weights("coupled", alpha0=1.0)``) sets
        α_0 = ``factor``; scaling weights that already contain another α_0 is refused, since
        ``from_relative(rel, alpha0=a).scaled(a)`` would apply α_0 twice. Set the scale of
        such weights with :meth:`with_alpha0`.

        Parameters
        ----------
        factor : float
            The common factor, positive and finite.

        Returns
        -------
        SPRWeights
            The same per-mode blocks l_i; ``alpha0`` is ``factor`` for unit-scale weights
            and None for weights given absolutely.

        Raises
        ------
        ValueError
            If ``factor`` is not positive and finite, or the weights already contain an
            α_0 other than 1.
        """
        f = float(factor)
        if not np.isfinite(f) or f <= 0:
            raise ValueError(f"factor = {factor!r}: the common factor of the weights must be "
                             "positive and finite")
        if self.alpha0 is not None and self.alpha0 != 1.0:
            raise ValueError(f"scaled({factor!r}): these weights already contain alpha0 = "
                             f"{self.alpha0:.6g} (controller units, applied by from_relative "
                             "or thesis.spr_weights), so the factor would apply on top of it "
                             "(alpha0 twice if factor is alpha0). Use .with_alpha0(a) to set "
                             "the scale alpha_0 = a, or start from unit weights "
                             "(alpha0=1.0) and scale those.")
        alpha0 = None if self.alpha0 is None else f
        return SPRWeights(tuple(f * a for a in self.alpha), self.l, alpha0=alpha0)

    def with_alpha0(self, alpha0: float) -> "SPRWeights":
        """The same relative weights at the absolute scale ``alpha0``: α_i = α_0·relative[i].

        Idempotent (``w.with_alpha0(a).with_alpha0(a)`` is ``w.with_alpha0(a)``), so α_0 can
        never be applied twice.

        Parameters
        ----------
        alpha0 : float
            The absolute scale α_0 (controller units), positive and finite.

        Returns
        -------
        SPRWeights
            The same per-mode blocks l_i, with ``alpha[0] == alpha0``.

        Raises
        ------
        ValueError
            If ``alpha0`` is not positive and finite.
        """
        a0 = float(alpha0)
        if not np.isfinite(a0) or a0 <= 0:
            raise ValueError(f"alpha0 = {alpha0!r} (controller units): must be positive and "
                             "finite")
        return SPRWeights(tuple(a0 * r for r in self.relative), self.l, alpha0=a0)

    @classmethod
    def from_relative(cls, relative, *, alpha0: float) -> "SPRWeights":
        """Weights α_i = α_0·relative[i], from relative weights as Table 4.3 prints them.

        Parameters
        ----------
        relative : sequence of float
            α_i/α_0 for modes 0..k (relative[0] is normally 1).
        alpha0 : float, keyword-only
            The absolute scale α_0 (controller units), positive.

        Returns
        -------
        SPRWeights
            Carrying ``alpha0``, so that :meth:`scaled` cannot apply it a second time.

        Raises
        ------
        ValueError
            If ``alpha0`` is not positive and finite (or a weight is not positive).
        """
        a0 = float(alpha0)
        if not np.isfinite(a0) or a0 <= 0:
            raise ValueError(f"alpha0 = {alpha0!r} (controller units): must be positive")
        return cls(tuple(a0 * float(r) for r in np.atleast_1d(relative)), alpha0=a0)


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
        """The 2×2 block a_i of mode i (eq. 4.35).

        Parameters
        ----------
        i : int
            The mode, 0 to ``n_modes`` − 1.

        Returns
        -------
        numpy.ndarray, shape (2, 2)
        """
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
            "(e.g. Table 4.1's, beamlab.thesis.table4_1_gains())")
    return ev


def modal_form(A, *, scaling: str = "eig") -> ModalForm:
    """The real block-diagonal modal form of A_pd, grouped and ordered by mode (eq. 4.31).

    Parameters
    ----------
    A : (2n, 2n) array
        A Hurwitz A_pd of modes 0..n−1 (states q0, q0_dot, q1, …).
    scaling : {"eig", "own_mode"}, keyword-only
        How each pair of columns of M is scaled; the decoupled design's weights mean
        something only together with it, and the thesis does not say. ``"eig"``: the
        eigenvectors as ``numpy.linalg.eig`` returns them (LAPACK: unit 2-norm, as MATLAB's
        ``eig``), a complex pair v, v̄ giving the columns [Re v, Im v] (MATLAB's ``cdf2rdf``)
        and the two real poles of the rigid-body mode their two real eigenvectors.
        ``"own_mode"``: each pair right-multiplied so that its mode's own 2×2 part of M is
        I₂; then x̂_i ≈ (q_i, q̇_i) wherever the PD coupling is weak, and α_i weighs
        nearly the same states as in the coupled design.

    Returns
    -------
    ModalForm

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
                         "beamlab.thesis.spr_weights('coupled'))")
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
        Σ_pd (from :func:`beamlab.pd.pd_closed_loop` or
        :func:`beamlab.thesis.thesis_pd_system`), states q0, q0_dot, q1, …
    weights : SPRWeights
        One α_i per mode of the design model; the design model is Σ_pd's leading
        2·``weights.n_modes`` states (the thesis: modes 0–3). The row is zero beyond it.

    Returns
    -------
    SPRDesign

    Raises
    ------
    ValueError
        If ``weights`` is not an SPRWeights, covers more modes than Σ_pd has, Σ_pd is not
        SISO, or the design model is not exponentially stable.
    """
    A, B, n = _design_model(sys_pd, weights)
    _require_hurwitz(A)
    L = weights.L
    syn = passivity.synthesize_pr_output(A, B, L)
    return SPRDesign("coupled", weights, sys_pd, _full_row(sys_pd, syn.C), np.asarray(syn.P),
                     L)


def decoupled_spr(sys_pd: ct.StateSpace, weights: SPRWeights, *,
                  scaling: str = "eig") -> SPRDesign:
    r"""The decoupled SPR output (eqs 4.31–4.39, 4.43).

    In the real modal basis of :func:`modal_form`, :math:`\hat A = M^{-1}A_{pd}M` is block
    diagonal, :math:`\hat B = M^{-1}B = [b_0; b_1; …]`; each block gets its own Lyapunov
    equation :math:`a_i^Tp_i + p_ia_i = -\alpha_il_i` (4.38), so the weight of mode i acts on
    that mode alone (4.39), and :math:`C_{sprd} = B^T(M^{-T}\hat PM^{-1})` (4.43).

    Parameters
    ----------
    sys_pd : control.StateSpace
        Σ_pd, as for :func:`coupled_spr`.
    weights : SPRWeights
        As for :func:`coupled_spr`.
    scaling : {"eig", "own_mode"}, keyword-only
        The column scaling of M (see :func:`modal_form`).

    Returns
    -------
    SPRDesign

    Raises
    ------
    ValueError
        As :func:`coupled_spr`, or if the modal form does not exist (:func:`modal_form`).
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
    return modal_form(np.frombuffer(a_bytes, dtype=float).reshape(n, n), scaling=scaling)


def spr_design(sys_pd: ct.StateSpace, weights: SPRWeights, design: str = "coupled", *,
               scaling: str = "eig") -> SPRDesign:
    """:func:`coupled_spr` (eqs 4.30, 4.41) or :func:`decoupled_spr` (eqs 4.31–4.43) by name.

    Parameters
    ----------
    sys_pd : control.StateSpace
        Σ_pd (eqs 4.28–4.29).
    weights : SPRWeights
        One Lyapunov weight per mode of the design model (eq. 4.35).
    design : {"coupled", "decoupled"}
        Which synthesis.
    scaling : {"eig", "own_mode"}, keyword-only
        The decoupled design's column scaling (:func:`modal_form`); unused when coupled.

    Returns
    -------
    SPRDesign

    Raises
    ------
    ValueError
        For an unknown design, or as the design itself raises.
    """
    if design == "coupled":
        return coupled_spr(sys_pd, weights)
    if design == "decoupled":
        return decoupled_spr(sys_pd, weights, scaling=scaling)
    raise ValueError(f"design = {design!r}: choose 'coupled' or 'decoupled'")


# --- what the design gives ------------------------------------------------------------------

def spr_output(design: SPRDesign, model: str = "full") -> ct.StateSpace:
    """The synthesized output r → y_spr = C_spr x of Σ_pd (the SISO P_spr of eq. 4.30).

    Parameters
    ----------
    design : SPRDesign
        From :func:`spr_design`.
    model : {"full", "design"}
        ``"full"``: on all of Σ_pd (the modes outside the design model included, whose
        states the row does not weigh); ``"design"``: on the design model alone, where
        Theorem 1a guarantees strict positive realness.

    Returns
    -------
    control.StateSpace
        Input ``reference``, output ``spr_output``.

    Raises
    ------
    ValueError
        For an unknown ``model``.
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

    Σ_pd already holds the PD part, so A_cl = A_pd − B·C_spr.

    Parameters
    ----------
    design : SPRDesign
        From :func:`spr_design`.

    Returns
    -------
    control.StateSpace
        Input ``reference``; outputs Σ_pd's and ``spr_output``.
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

    Parameters
    ----------
    sys : control.StateSpace
        The open-loop plant (with ``hub_angle`` and ``hub_rate`` outputs, hub-angle
        normalisation, where those rows are B_shiftᵀ and Bᵀ).
    p, d : float
        The PD gains (controller units).
    design : SPRDesign, optional
        The SPR output whose row is added (on the same states); None: the PD row alone
        (:func:`beamlab.pd.pd_row`).

    Returns
    -------
    numpy.ndarray, shape (n,)

    Raises
    ------
    ValueError
        If the plant lacks the hub outputs or the design has another number of states.
    """
    K = pd_row(sys, p, d)
    if design is not None:
        if design.C.size != K.size:
            raise ValueError(f"the design has {design.C.size} states, the plant {K.size}")
        K = K + design.C
    return K


def spr_pr_test(design: SPRDesign, model: str = "design", *, omega_rad_s=None):
    """The frequency-domain positive-realness test (eqs 4.11–4.12) of the synthesized output.

    Parameters
    ----------
    design : SPRDesign
        From :func:`spr_design`.
    model : {"design", "full"}
        As for :func:`spr_output` (``"design"``: PR by construction; ``"full"``: with the
        modes the design left out).
    omega_rad_s : array_like, optional, keyword-only
        The frequency grid [rad/s]; default :func:`beamlab.passivity.pr_frequency_test`'s.

    Returns
    -------
    beamlab.passivity.PRFrequencyResult
    """
    return passivity.pr_frequency_test(spr_output(design, model), omega_rad_s)


def spr_output_zeros(design: SPRDesign, model: str = "full") -> np.ndarray:
    """The transmission zeros of r → C_spr·x [rad/s], the rightmost first.

    A strictly positive real output is minimum phase, so on the design model every zero lies
    in the open left half plane; a zero with a positive real part (non-minimum phase) appears
    only when the output is formed from something other than the ideal design-model states
    (the unmodelled modes and observers of §4.6, Fig. 5.8).

    Parameters
    ----------
    design : SPRDesign
        From :func:`spr_design`.
    model : {"full", "design"}
        As for :func:`spr_output`.

    Returns
    -------
    numpy.ndarray of complex
        The zeros [rad/s], by decreasing real part, then increasing modulus.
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


def mode_summary(sys_or_A, *, n_flex: int | None = None) -> ModeSummary:
    """Per-mode frequency [Hz], damping ratio and time constant [s] of a closed loop.

    Mode 0 (the rigid body, whose PD loop leaves two real poles) is described by its slowest
    time constant, as Table 4.2 does; each flexible mode by its pole pair
    (:func:`beamlab.pd.pole_table` labels them).

    Parameters
    ----------
    sys_or_A : control.StateSpace or array_like
        The closed loop or its state matrix (states q0, q0_dot, q1, …).
    n_flex : int, optional, keyword-only
        Its flexible modes; default half the states less the rigid mode.

    Returns
    -------
    ModeSummary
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
        The weights at factor 1 (e.g. :func:`beamlab.thesis.spr_weights`).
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
