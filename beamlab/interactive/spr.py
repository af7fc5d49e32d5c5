"""Chapter 6's exploration: the Lyapunov weights of the synthesized SPR loop (thesis §4.5).

:func:`spr_view_data` computes, for one set of weights α_0…α_3 (Table 4.3's modes), one
design (coupled, eq. 4.30, or decoupled, eqs 4.31–4.43) and one design model (the thesis's
modes 0–3, or all six modes with :data:`beamlab.thesis.EXTRA_MODE_RULE` for modes 4–5), the
closed-loop damping ratio of every mode beside the PD-only loop, the Bode phase of the
synthesized output r → C_spr x and the gain row C_spr. :class:`SPRExplorer` shows them in a
:class:`beamlab.live.LiveFigure` with a preset dropdown, the design and model toggles and four
log-scale weight sliders.

Everything that does not depend on the weights is computed once (Σ_pd, its PD-only poles,
the frequency grid and the state responses (jωI − A_pd)⁻¹B on it, the modal form of the
decoupled design), so a slider move costs two small Lyapunov solves, one 12×12 eigenvalue
problem and a matrix–vector product.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import control as ct
import numpy as np

from .. import figures, live, passivity, published, spr
from ..linsys import is_complex, modal_step_response, track_branches
from ..params import Testbed, testbed
from ..plant import gain_chain, plant
from ..simulate import DA_LIMIT_AD
from ..thesis import (DESIGN_FLEX, PLANT_FLEX, STEP_DEG, alpha0_inferred, spr_weights,
                      table4_1_gains, thesis_pd_system, weights_from_relative)

__all__ = ["ALPHA0_RANGE", "RELATIVE_RANGE", "PRESETS", "SPRView", "SPRContext",
           "spr_context", "spr_view_data", "SPRExplorer", "log_grid_through",
           "tracked_modes", "step_command", "DA_LIMIT_AD", "STEP_TIME_S", "TRACK_STEPS"]

#: Nominal range of the absolute scale α_0 [controller units] (the inferred 0.3349 in the
#: middle); the slider's ends are moved slightly so that 0.3349 lies on its grid.
ALPHA0_RANGE = (1e-3, 1e2)
#: Nominal range of the relative weights α_i/α_0 of modes 1–3 (the ends are moved slightly
#: so that Table 4.3's values lie on each slider's grid).
RELATIVE_RANGE = (1e-2, 1e4)
#: The weight sliders' nominal step [decades].
WEIGHT_STEP_DECADES = 0.05
#: The 45° step's time axis of the command panel [s] (uniform, from 0).
STEP_TIME_S = np.linspace(0.0, 3.0, 751)
#: Points of the path (straight in log α) along which the closed-loop poles are followed from
#: Table 4.3's design to the current weights (:func:`tracked_modes`).
TRACK_STEPS = 24


def log_grid_through(values, lo: float, hi: float, step_decades: float
                     ) -> tuple[float, float, float]:
    """A log slider's (min, max, step) whose grid passes through ``values`` exactly.

    A browser range input reaches ``log10(min) + k·step`` only. With one value the grid is
    anchored on it; with two the step is adjusted (to the nearest divisor of the decades
    between them) so that both are grid points. The ends are the grid points nearest outside
    ``lo`` and ``hi``.

    Parameters
    ----------
    values : sequence of float
        One or two positive values the grid must contain (e.g. the published weights).
    lo, hi : float
        The nominal range, positive, ``lo < hi``.
    step_decades : float
        The nominal step [decades], positive.

    Returns
    -------
    (float, float, float)
        ``min``, ``max`` and ``step`` [decades] for :func:`beamlab.live.logslider`.

    Raises
    ------
    ValueError
        For no value or more than two, a value that is not positive, or a bad range or step.
    """
    v = np.log10(np.asarray(values, dtype=float))
    if not 1 <= v.size <= 2 or not np.all(np.isfinite(v)):
        raise ValueError(f"values = {values!r}: give one or two positive values")
    if not (0 < lo < hi and step_decades > 0):
        raise ValueError(f"lo = {lo!r}, hi = {hi!r}, step_decades = {step_decades!r}: need "
                         "0 < lo < hi and a positive step")
    step = float(step_decades)
    if v.size == 2 and v[0] != v[1]:
        span = abs(v[1] - v[0])
        step = span / max(1, round(span / step))
    anchor = float(v.min())
    k_lo = np.ceil((anchor - np.log10(lo)) / step - 1e-9)
    k_hi = np.ceil((np.log10(hi) - anchor) / step - 1e-9)
    return 10.0 ** (anchor - k_lo * step), 10.0 ** (anchor + k_hi * step), step
#: The presets of the dropdown: value → label.
PRESETS = {"coupled": "Table 4.3 coupled", "decoupled": "Table 4.3 decoupled",
           "pd": "PD only", "custom": "custom"}
#: The Bode panel's frequency range [Hz] (Fig. 5.4's 0.1–1000 Hz).
BODE_RANGE_HZ = (0.1, 1000.0)
#: The damping panel's (log) axis.
ZETA_AXIS = (1e-3, 1.6)
#: The gain panel's (log) axis, |C_spr| entries; smaller ones are drawn at its floor.
GAIN_AXIS = (1e-3, 1e3)

_INK = "#222222"
#: Settings whose figure update the explorer keeps (a toggle pressed back costs nothing).
_SHOWN_MAX = 64
_PD_COLOUR = "#7f7f7f"
_NEG_COLOUR = "#c0392b"
_POS_COLOUR = "#1f5fa8"
_BAND_COLOUR = "#2e8b57"
_THESIS_COLOUR = "#000000"


@dataclass(frozen=True, eq=False)
class SPRContext:
    """What the explorer computes once: Σ_pd, its PD-only modes, the grid and responses."""

    sys_pd: ct.StateSpace
    n_flex: int
    pd_modes: spr.ModeSummary
    omega_rad_s: np.ndarray
    states_full: np.ndarray                 # (n, N): (jωI − A_pd)⁻¹B on the grid
    states_design: np.ndarray               # (8, N): the same on the four-mode design model
    thesis_zeta: dict
    thesis_tau0_s: float
    k_pd: np.ndarray                        # (n,): the PD law's row on the plant states
    x_ref: np.ndarray                       # (n,): the modal state of the hub at rest at 45°
    start_poles: np.ndarray                 # (n,): Σ_pd's poles
    start_modes: np.ndarray                 # (n,): each pole's mode (0 the rigid body)
    alpha0: float                           # the inferred α_0 (Table 4.3's designs)
    cache: dict = field(default_factory=dict)   # (design, model) → unit rows, reference


def spr_context(params: Testbed | None = None, *, n_flex: int = PLANT_FLEX
                ) -> SPRContext:
    """Precompute the weight-independent parts of the chapter-6 view (about 0.1 s).

    Parameters
    ----------
    params : Testbed, optional
        The thesis testbed (default ``hughes1992``).
    n_flex : int, keyword-only
        Flexible modes of Σ_pd (default :data:`beamlab.thesis.PLANT_FLEX`).

    Returns
    -------
    SPRContext
    """
    p = testbed("hughes1992") if params is None else params
    sys_pd = thesis_pd_system(p, n_flex=n_flex)
    n_d = 2 * (DESIGN_FLEX + 1)
    A, B = np.asarray(sys_pd.A), np.asarray(sys_pd.B)
    design_model = ct.ss(A[:n_d, :n_d], B[:n_d], np.eye(n_d), np.zeros((n_d, 1)))
    full = ct.ss(A, B, np.eye(A.shape[0]), np.zeros((A.shape[0], 1)))
    # One grid for both models, dense around the resonances of each (passivity's grid).
    grid = np.unique(np.concatenate([
        passivity.frequency_grid(m, *BODE_RANGE_HZ, n_per_decade=120, n_per_mode=40)
        for m in (full, design_model)]))
    # Own, contiguous copies: a product with the (n, 1, N) response's view takes 1–8 ms,
    # with a copy 10 µs.
    states_full = np.array(ct.frequency_response(full, grid).complex[:, 0, :], dtype=complex)
    states_design = np.array(ct.frequency_response(design_model, grid).complex[:, 0, :],
                             dtype=complex)
    t = published.load("hughes1992_table4_2")
    open_loop = plant(p, n_flex, units="ad", normalisation="hub_angle")
    k_pd = np.asarray(spr.feedback_gains(open_loop, *table4_1_gains()), dtype=float).ravel()
    # The thesis's "modal" reference (beamlab.simulate): the rigid-body amplitude that makes
    # the hub read the 45° step, every rate and flexible amplitude zero.
    c_hub = np.asarray(open_loop.C)[list(open_loop.output_labels).index("hub_angle")]
    step_ad = np.radians(STEP_DEG) * gain_chain(p).angle_to_ad
    x_ref = np.zeros(A.shape[0])
    x_ref[0] = step_ad / c_hub[0]
    start, modes = _labelled_poles(A, n_flex)
    return SPRContext(
        sys_pd=sys_pd, n_flex=n_flex, pd_modes=spr.mode_summary(sys_pd, n_flex=n_flex),
        omega_rad_s=grid, states_full=states_full, states_design=states_design,
        thesis_zeta={i: t.value("mode", i, "zeta_spr") for i in range(1, 6)},
        thesis_tau0_s=t.value("mode", 0, "tau_spr_s"), k_pd=k_pd, x_ref=x_ref,
        start_poles=start, start_modes=modes, alpha0=alpha0_inferred(p))


def _labelled_poles(A, n_flex: int) -> tuple[np.ndarray, np.ndarray]:
    """A's poles and each one's mode as :func:`beamlab.pd.pole_table` numbers them (0 for
    the rigid body's real poles)."""
    ev = np.linalg.eigvals(A)
    rows = spr.mode_summary(A, n_flex=n_flex).poles
    modes = np.zeros(ev.size, dtype=int)
    for j, s_ in enumerate(ev):
        near = min(rows, key=lambda r: min(abs(r.pole - s_), abs(np.conj(r.pole) - s_)))
        modes[j] = int(near.mode) if near.mode.isdigit() else 0
    return ev, modes


def _path_data(ctx: SPRContext, design: str, model: str) -> dict:
    """The rows C_i of unit weight on each mode (C_spr is linear in the α_i: C = Σ α_i C_i)
    and Table 4.3's design of ``design`` with its labelled poles, computed once."""
    key = (design, model)
    if key not in ctx.cache:
        ref = _weights(model, ctx.alpha0, spr_weights(design).relative[1:])
        n_modes = ref.n_modes
        ones = np.ones(n_modes)
        base = spr.spr_design(ctx.sys_pd, spr.SPRWeights(tuple(ones)), design).C
        rows = np.array([spr.spr_design(ctx.sys_pd, spr.SPRWeights(tuple(ones + np.eye(n_modes)[i])),
                                        design).C - base for i in range(n_modes)])
        A, b = np.asarray(ctx.sys_pd.A), np.asarray(ctx.sys_pd.B)[:, 0]
        poles, modes = _labelled_poles(A - np.outer(b, np.asarray(ref.alpha) @ rows),
                                       ctx.n_flex)
        ctx.cache[key] = {"rows": rows, "ref_log_alpha": np.log(np.asarray(ref.alpha)),
                          "poles": poles, "modes": modes}
    return ctx.cache[key]


def tracked_modes(ctx: SPRContext, design: str, model: str, alpha) -> spr.ModeSummary:
    """The closed loop's modes, each followed along its branch from Table 4.3's design.

    :func:`beamlab.spr.mode_summary` numbers the pole pairs by frequency; at large weights a
    heavily damped mode falls below the next one's frequency and the numbers swap (at
    α₃/α₀ ≈ 6000 "mode 2" becomes mode 3's branch). Here the poles are followed from
    Table 4.3's design of ``design`` (where the modes are well apart) to ``alpha`` along the
    straight line in log α, on :data:`TRACK_STEPS` points
    (:func:`beamlab.linsys.track_branches`), so a mode keeps its number across a sweep of
    any one slider. ``C_spr`` is linear in the weights, so each point costs one 12 × 12
    eigenvalue problem.

    Parameters
    ----------
    ctx : SPRContext
        From :func:`spr_context`.
    design : {"coupled", "decoupled"}
        The synthesis.
    model : {"thesis", "full"}
        The design model.
    alpha : sequence of float
        The absolute weights α_0, α_1, … (one per mode of the design model).

    Returns
    -------
    ModeSummary
        As :func:`beamlab.spr.mode_summary`'s, the modes numbered by branch: a mode whose two
        poles are real is in ``missing``; mode 0's time constant is the slowest of the rigid
        body's real poles; ``poles`` (frequency-ordered labels) and ``stable`` are the closed
        loop's.

    Raises
    ------
    ValueError
        If ``alpha`` has not one weight per mode of the design model.
    """
    data = _path_data(ctx, design, model)
    log_alpha = np.log(np.asarray(alpha, dtype=float).ravel())
    if log_alpha.size != data["ref_log_alpha"].size:
        raise ValueError(f"alpha has {log_alpha.size} weights; the {model!r} design model "
                         f"has {data['ref_log_alpha'].size} modes")
    A, b = np.asarray(ctx.sys_pd.A), np.asarray(ctx.sys_pd.B)[:, 0]
    C = np.exp(log_alpha) @ data["rows"]
    A_cl = A - np.outer(b, C)
    if np.allclose(log_alpha, data["ref_log_alpha"], rtol=0, atol=1e-12):
        final, labels = data["poles"], data["modes"]
    else:
        path = np.array([np.exp((1 - t) * data["ref_log_alpha"] + t * log_alpha) @ data["rows"]
                         for t in np.linspace(0.0, 1.0, TRACK_STEPS + 1)[1:]])
        # One stacked eigvals call for the whole path (the same LAPACK call per matrix, so
        # the same numbers as one call each; 0.7 ms against 1.3 ms).
        ev = np.linalg.eigvals(A[None, :, :] - b[None, :, None] * path[:, None, :])
        final, labels = track_branches(ev, data["poles"])[-1], data["modes"]
    f, z, tau = {}, {}, {}
    cplx = is_complex(final)
    for m in range(ctx.n_flex + 1):
        own, pair = final[labels == m], cplx[labels == m]
        if own.size == 0:
            continue
        if m == 0:
            slowest = own[np.argmin(np.abs(own.real))]
            tau[0] = float(-1.0 / slowest.real) if slowest.real != 0 else np.inf
        elif pair.all():
            s_ = own[np.argmax(own.imag)]
            f[m] = float(abs(s_) / (2 * np.pi))
            z[m] = float(-s_.real / abs(s_))
            tau[m] = float(-1.0 / s_.real) if s_.real != 0 else np.inf
    rows = tuple(spr.mode_summary(A_cl, n_flex=ctx.n_flex).poles)
    return spr.ModeSummary(f, z, tau, rows, bool(np.all(final.real < 0)),
                           tuple(m for m in range(1, ctx.n_flex + 1) if m not in f))


def step_command(ctx: SPRContext, c_spr, t_s=STEP_TIME_S) -> np.ndarray:
    """The D/A command u(t) [AD units] of the 45° step under PD + SPR with ideal states.

    The law u = K(x_ref − x), K = K_pd + C_spr, with the thesis's modal reference x_ref
    (the rigid body displaced to the step, as :mod:`beamlab.simulate` does), from rest; the
    linear loop, without the converter's limit (the caller clips and says so).

    Parameters
    ----------
    ctx : SPRContext
        From :func:`spr_context`.
    c_spr : array_like, shape (n,)
        The synthesized row on Σ_pd's states (zeros for PD alone).
    t_s : array_like, optional
        Uniform times from 0 [s] (default :data:`STEP_TIME_S`).

    Returns
    -------
    numpy.ndarray
        u at ``t_s`` [AD units].

    Raises
    ------
    ValueError
        If ``c_spr`` does not have one entry per state of Σ_pd, or ``t_s`` is not a uniform
        grid from 0.
    """
    C = np.asarray(c_spr, dtype=float).ravel()
    A, b = np.asarray(ctx.sys_pd.A), np.asarray(ctx.sys_pd.B)[:, 0]
    if C.size != A.shape[0]:
        raise ValueError(f"c_spr has {C.size} entries for {A.shape[0]} states of Σ_pd")
    K = ctx.k_pd + C
    r = float(K @ ctx.x_ref)
    A_cl = A - np.outer(b, C)
    t = np.asarray(t_s, dtype=float)
    lam, V = np.linalg.eig(A_cl)
    if np.all(np.abs(lam) > 1e-12) and np.linalg.cond(V) < 1e8 and t.size > 1 and t[0] == 0 \
            and np.allclose(np.diff(t), t[1] - t[0]):
        # modal_step_response's sum, as a broadcast (not ``@``: on a busy two-core machine
        # OpenBLAS's second thread costs 5–20 ms for this size, the broadcast 0.3 ms)
        weights = (-K @ V) * np.linalg.solve(V, (b * r).astype(complex))
        phi = _expm1_complex(t[:, None] * lam.real[None, :], t[:, None] * lam.imag[None, :]
                             ) / lam[None, :]
        return r + (phi * weights[None, :]).sum(axis=1).real
    return r + modal_step_response(A_cl, b * r, -K, t)


def _expm1_complex(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """exp(a + jb) − 1, accurate near 0, from real functions: numpy's own formula for the
    complex ``expm1`` (expm1(a)·cos b − 2 sin²(b/2) + j·e^a·sin b), whose complex loop costs
    four times as much as these real ones (0.9 ms against 0.2 ms for the 751 × 12 of
    :func:`step_command`)."""
    half = np.sin(0.5 * b)
    out = np.empty(a.shape, dtype=complex)
    out.real = np.expm1(a) * np.cos(b) - 2.0 * half * half
    out.imag = np.exp(a) * np.sin(b)
    return out


@dataclass(frozen=True, eq=False)
class SPRView:
    """One position of the chapter-6 explorer.

    ``design`` is None for the PD-only loop. ``phase_full_deg`` is the unwrapped phase of
    r → C_spr x on all of Σ_pd, ``phase_design_deg`` on the design model alone (the same when
    the design model is the whole plant); ``pr_design`` and ``pr_full`` whether Re ≥ 0 on the
    grid; ``worst_phase_deg``/``worst_freq_hz`` where the full-plant phase is farthest from 0.
    """

    design: spr.SPRDesign | None
    weights: spr.SPRWeights | None
    modes: spr.ModeSummary
    freq_hz: np.ndarray
    phase_full_deg: np.ndarray
    phase_design_deg: np.ndarray
    pr_design: bool
    pr_full: bool
    worst_phase_deg: float
    worst_freq_hz: float
    gains: np.ndarray

    @property
    def stable(self) -> bool:
        return self.modes.stable


def _weights(model: str, alpha0: float, relative) -> spr.SPRWeights:
    if model not in ("thesis", "full"):
        raise ValueError(f"model = {model!r}: choose 'thesis' (modes 0–3) or 'full' (0–5)")
    # Modes 4-5 are not in Table 4.3: EXTRA_MODE_RULE gives them their weight.
    return weights_from_relative([1.0, *(float(r) for r in relative)],
                                 n_flex=DESIGN_FLEX if model == "thesis" else PLANT_FLEX,
                                 alpha0=alpha0)


def _row_times(row: np.ndarray, states: np.ndarray) -> np.ndarray:
    """row · states, (n,) by (n, N): C_spr (jωI − A)⁻¹B on the grid.

    Written as a broadcast sum, not ``@``: OpenBLAS runs a product of this size on two
    threads, and on a busy two-core machine waiting for the second costs 5–10 ms, against
    20 µs here.
    """
    return (row[:, None] * states).sum(axis=0)


def _phase(h: np.ndarray) -> np.ndarray:
    return np.degrees(np.unwrap(np.angle(h)))


def spr_view_data(ctx: SPRContext, design: str, model: str, alpha0: float, relative, *,
                  loop: bool = True) -> SPRView:
    """Compute the chapter-6 view for one setting.

    Parameters
    ----------
    ctx : SPRContext
        From :func:`spr_context`.
    design : {"coupled", "decoupled"}
        The synthesis (eq. 4.30 or eqs 4.31–4.43).
    model : {"thesis", "full"}
        Design model: modes 0–3 (the thesis's, §4.1) or all modes of Σ_pd.
    alpha0 : float
        The absolute weight α_0 (controller units).
    relative : sequence of three floats
        α_1/α_0, α_2/α_0, α_3/α_0.
    loop : bool, keyword-only
        False for the PD-only loop (no second loop).

    Returns
    -------
    SPRView

    Raises
    ------
    ValueError
        For a weight that is not positive, an unknown design or model.
    """
    f_hz = ctx.omega_rad_s / (2 * np.pi)
    if not loop:
        n = ctx.sys_pd.nstates
        nan = np.full(f_hz.size, np.nan)
        return SPRView(None, None, ctx.pd_modes, f_hz, nan, nan, True, True, 0.0, np.nan,
                       np.zeros(n))
    weights = _weights(model, alpha0, relative)
    d = spr.spr_design(ctx.sys_pd, weights, design)
    modes = tracked_modes(ctx, design, model, weights.alpha)
    h_full = _row_times(d.C, ctx.states_full)
    h_design = (_row_times(d.C[:ctx.states_design.shape[0]], ctx.states_design)
                if model == "thesis" else h_full)
    tol = 1e-9 * np.abs(h_full).max()
    phase_full = _phase(h_full)
    k = int(np.argmax(np.abs(phase_full)))
    return SPRView(d, weights, modes, f_hz, phase_full, _phase(h_design),
                   bool(h_design.real.min() >= -tol), bool(h_full.real.min() >= -tol),
                   float(phase_full[k]), float(f_hz[k]), d.C)


def _state_ticks(n_states: int):
    sub = "₀₁₂₃₄₅₆₇₈₉"
    return [(j, f"q{sub[j // 2]}" if j % 2 == 0 else f"q̇{sub[j // 2]}") for j in range(n_states)]


class SPRExplorer:
    """Chapter 6: the Lyapunov weights of the SPR second loop, live.

    Controls: a preset (Table 4.3 coupled / decoupled / PD only / custom), the design
    (coupled or decoupled), the design model (the thesis's modes 0–3, or 0–5), the absolute
    weight α_0 and the relative weights α_1/α_0…α_3/α_0 (log sliders). Panels: (a) each
    flexible mode's closed-loop damping ratio against the PD-only loop and the thesis's
    Table 4.2; (b) the Bode phase of the synthesized output r → C_spr x with the ±90° band
    of positive realness; (c) the gain row C_spr per state (log |entry|, coloured by sign)
    beside the PD law's row. Use ``display(explorer.widget)``; :meth:`update` is what the
    controls call.
    """

    def __init__(self, params: Testbed | None = None):
        self.params = testbed("hughes1992") if params is None else params
        self.ctx = spr_context(self.params)
        self.view: SPRView | None = None
        self.alpha0 = alpha0_inferred(self.params)
        self.table = {k: spr_weights(k).relative[1:] for k in spr.DESIGNS}
        ctx, n = self.ctx, self.ctx.n_flex
        x = np.arange(1, n + 1, dtype=float)
        pd_row = spr.feedback_gains(self._open_loop_plant(), *table4_1_gains())
        n_states = ctx.sys_pd.nstates
        base = {
            "zeta_pd": live.scatter(x, [ctx.pd_modes.damping_ratio.get(i, np.nan)
                                        for i in range(1, n + 1)],
                                    color=_PD_COLOUR, marker="o", size=5, markerfill="white",
                                    label="PD only (Table 4.1)", z=2),
            "zeta_thesis": live.scatter(x, [ctx.thesis_zeta[i] for i in range(1, n + 1)],
                                        color=_THESIS_COLOUR, marker="x", size=4,
                                        label="thesis Table 4.2, PD + SPR", z=4),
            "band": live.hspan(-90.0, 90.0, panel=1, color=_BAND_COLOUR, alpha=0.12,
                               label="±90°: positive real"),
            "pd_gains": live.scatter(np.arange(n_states), np.maximum(np.abs(pd_row),
                                                                     GAIN_AXIS[0]),
                                     panel=2, color=_PD_COLOUR, marker="o", size=3.5,
                                     markerfill="white", label="PD law (eq. 4.25)",
                                     z=3),
        }
        base["da_band"] = live.hspan(-DA_LIMIT_AD, DA_LIMIT_AD, panel=3, color=_BAND_COLOUR,
                                     alpha=0.10, label=f"D/A range ±{DA_LIMIT_AD} AD")
        base["da_hi"] = live.hline(DA_LIMIT_AD, panel=3, color=_NEG_COLOUR, dash=live.DASHED,
                                   width=1.0)
        base["da_lo"] = live.hline(-DA_LIMIT_AD, panel=3, color=_NEG_COLOUR, dash=live.DASHED,
                                   width=1.0)
        W, H = 860, 600
        top = 0.52
        panels = [
            live.panel((0.0, 0.0, 0.46, top), title="damping ratio per mode",
                       ylabel="damping ratio ζ", yscale="log", ylim=ZETA_AXIS,
                       xlim=(0.5, n + 0.5), xticks=[(i, f"mode {i}") for i in range(1, n + 1)],
                       yticks=[(v, f"{v:g}") for v in (0.001, 0.01, 0.1, 1.0)],
                       legend="lower left"),
            live.panel((0.46, 0.0, 1.0, top), title="phase of r → C_spr x",
                       xlabel="frequency (Hz)", ylabel="phase (deg)", xscale="log",
                       xlim=BODE_RANGE_HZ, ylim=(-200.0, 200.0),
                       yticks=[(v, f"{v:g}") for v in (-180, -90, 0, 90, 180)],
                       xticks=[(v, f"{v:g}") for v in (0.1, 1, 10, 100, 1000)],
                       legend="lower left"),
            live.panel((0.0, top, 0.56, 1.0), title="gain row C_spr per state",
                       ylabel="|gain|", yscale="log", ylim=GAIN_AXIS,
                       xlim=(-0.6, n_states - 0.4), xticks=_state_ticks(n_states),
                       yticks=[(v, f"{v:g}") for v in (0.001, 0.01, 0.1, 1, 10, 100, 1000)],
                       legend="upper right", margin={"top": 34, "bottom": 28}),
            live.panel((0.56, top, 1.0, 1.0), title="D/A command of the 45° step",
                       xlabel="time (s)", ylabel="u (AD units)",
                       xlim=(float(STEP_TIME_S[0]), float(STEP_TIME_S[-1])),
                       ylim=(-1.25 * DA_LIMIT_AD, 1.25 * DA_LIMIT_AD),
                       xticks=[(v, f"{v:g}") for v in (0, 0.5, 1, 1.5, 2, 2.5, 3)],
                       yticks=[(v, f"{v:g}") for v in (-2047, -1000, 0, 1000, 2047)],
                       legend="lower right", margin={"top": 34, "bottom": 40}),
        ]
        a0_min, a0_max, a0_step = log_grid_through([self.alpha0], *ALPHA0_RANGE,
                                                   WEIGHT_STEP_DECADES)
        self.slider_grids = {"alpha0": (a0_min, a0_max, a0_step)}
        for i in (1, 2, 3):
            published_values = [float(self.table[k][i - 1]) for k in spr.DESIGNS]
            self.slider_grids[f"r{i}"] = log_grid_through(published_values, *RELATIVE_RANGE,
                                                          WEIGHT_STEP_DECADES)
        controls = [
            live.dropdown("preset", "preset", [(lbl, key) for key, lbl in PRESETS.items()],
                          "coupled"),
            live.toggle("design", "design", [("coupled (4.30)", "coupled"),
                                             ("decoupled (4.31–4.39)", "decoupled")],
                        "coupled"),
            live.toggle("model", "design model", [("modes 0–3 (thesis)", "thesis"),
                                                  ("modes 0–5", "full")], "thesis"),
            live.logslider("alpha0", "α₀", a0_min, a0_max, self.alpha0, step_decades=a0_step),
            *[live.logslider(f"r{i}", f"α{'₁₂₃'[i - 1]}/α₀", *self.slider_grids[f"r{i}"][:2],
                             float(self.table["coupled"][i - 1]),
                             step_decades=self.slider_grids[f"r{i}"][2])
              for i in (1, 2, 3)],
        ]
        self._previous: dict | None = None
        # Setting → (figure update, view, command): a setting shown before (a toggle pressed
        # back, a slider returned to) is shown again without computing (the same numbers).
        self._shown = live.RecentSettings(max_size=_SHOWN_MAX)
        # The series whose x never changes, their x formatted once (live.with_y).
        f_hz = ctx.omega_rad_s / (2 * np.pi)
        # The two phase curves hold one x list (beamlab.live.packed_series sends it once).
        phase_full = live.line(f_hz, f_hz, panel=1, color=_INK, width=1.6,
                               label=f"on the {n}-mode Σ_pd")
        self._templates = {
            "phase_full": phase_full,
            "phase_design": {**live.line([], [], panel=1, color="#1f5fa8", width=1.3,
                                         dash=live.DASHED,
                                         label="on the design model (modes 0–3)"),
                             "x": phase_full["x"]},
            "command": live.line(STEP_TIME_S, STEP_TIME_S, panel=3, color=_INK, width=1.4),
        }
        for design in spr.DESIGNS:          # decompose A_pd for the decoupled design now, once
            for model in ("thesis", "full"):
                spr_view_data(self.ctx, design, model, self.alpha0, self.table[design])
        self.widget = live.LiveFigure(panels, controls, self._on_change, base_series=base,
                                      width=W, height=H)

    def _open_loop_plant(self) -> ct.StateSpace:
        return plant(self.params, self.ctx.n_flex, units="ad", normalisation="hub_angle")

    # --- controls ------------------------------------------------------------------------
    def _on_change(self, values: dict) -> dict:
        prev, self._previous = self._previous, dict(values)
        moved = set() if prev is None else {k for k in values if values[k] != prev.get(k)}
        preset = values["preset"]
        changes: dict = {}
        if "preset" in moved and preset in self.table:
            # A Table 4.3 row: move the design toggle and the weight sliders there.
            changes = {"design": preset, "alpha0": self.alpha0,
                       **{f"r{i}": float(self.table[preset][i - 1]) for i in (1, 2, 3)}}
        elif moved & {"design", "alpha0", "r1", "r2", "r3"} and preset != "custom":
            # The weights no longer are a preset's (PD only: moving a weight closes the loop).
            changes = {"preset": "custom"}
            preset = "custom"
        merged = {**values, **changes}
        self._previous = merged
        result = self.update(merged["design"], merged["model"], merged["alpha0"],
                             (merged["r1"], merged["r2"], merged["r3"]), loop=preset != "pd")
        if changes:
            result["values"] = changes
        return result

    def update(self, design: str, model: str, alpha0: float, relative, *, loop: bool = True
               ) -> dict:
        """Show one setting; what the controls call.

        An invalid or unstable setting does not raise: the figure shows what it can and a
        ``status`` line says what is wrong (:attr:`view` is None when nothing could be
        computed).

        Parameters
        ----------
        design : {"coupled", "decoupled"}
            The synthesis.
        model : {"thesis", "full"}
            The design model.
        alpha0 : float
            The absolute weight α_0 (controller units).
        relative : sequence of three floats
            α_1/α_0, α_2/α_0, α_3/α_0.
        loop : bool, keyword-only
            False for the PD-only loop.

        Returns
        -------
        dict
            The changes for :class:`beamlab.live.LiveFigure` (see :func:`spr_view_data`).
        """
        try:
            key = (design, model, float(alpha0), tuple(float(r) for r in relative), bool(loop))
        except (TypeError, ValueError):
            key = None                              # not a setting: _update says why
        known = None if key is None else self._shown.get(key)
        if known is not None:
            out, self.view, self.command_ad = known
            return dict(out)
        out = self._update(design, model, alpha0, relative, loop=loop)
        if self.view is not None and key is not None:
            self._shown.put(key, (dict(out), self.view, self.command_ad))
        return out

    def _update(self, design: str, model: str, alpha0: float, relative, *, loop: bool) -> dict:
        try:
            view = spr_view_data(self.ctx, design, model, alpha0, relative, loop=loop)
        except (ValueError, np.linalg.LinAlgError) as exc:
            self.view = None
            return {"series": self._hidden(), "status": f"cannot synthesize this design: {exc}",
                    "titles": {0: "damping ratio per mode", 1: "phase of r → C_spr x",
                               2: "gain row C_spr per state",
                               3: "D/A command of the 45° step"},
                    "text": f'<span style="color:#b3261e">cannot synthesize this design: '
                            f"{exc}</span>"}
        self.view = view
        n, ctx = self.ctx.n_flex, self.ctx
        x = np.arange(1, n + 1, dtype=float)
        m = view.modes
        # An overdamped mode (its pair split into two real poles) is drawn at ζ = 1.
        zeta = np.array([m.damping_ratio.get(i, 1.0) for i in range(1, n + 1)])
        colours = [figures.MODE_COLOURS[i] for i in range(1, n + 1)]
        outside = (np.array([DESIGN_FLEX + 0.5]) if view.design is not None
                   and view.design.n_design_flex < n else np.array([]))
        series = {
            "outside": live.rect(outside, outside * 0 + n + 0.5, outside * 0 + ZETA_AXIS[0],
                                 outside * 0 + ZETA_AXIS[1], color="#bdbdbd", alpha=0.25,
                                 label="not in the design model" if outside.size else None,
                                 z=-3),
            "zeta": live.scatter(x, zeta, color=_INK, marker="D", size=5.5,
                                 label="PD + SPR, this design", z=5),
            "zeta_bars": live.rect(x - 0.18, x + 0.18, np.array([ctx.pd_modes.damping_ratio
                                                                 .get(i, 1.0)
                                                                 for i in range(1, n + 1)]),
                                   zeta, colors=colours, alpha=0.55, z=1),
        }
        if view.design is None:
            series["zeta"] = live.scatter([], [])
            series["zeta_bars"] = live.rect([], [], [], [])
        series.update(self._phase_series(view))
        series.update(self._gain_series(view))
        command, saturation = self._command_series(view)
        series.update(command)
        titles, text, status = self._captions(view)
        if saturation:
            status = f"{status}; {saturation}" if status else saturation
            text = f"{text} · {saturation}"
        return {"series": series, "titles": titles, "text": text, "status": status}

    def _command_series(self, view: SPRView) -> tuple[dict, str]:
        """u(t) of the 45° step with these weights (PD alone without a design), clipped to
        the D/A range, and what the status line says if it saturates."""
        c = np.zeros(self.ctx.sys_pd.nstates) if view.design is None else view.design.C
        u = step_command(self.ctx, c)
        self.command_ad = u
        peak = float(np.max(np.abs(u)))
        note = ""
        if not np.isfinite(peak):
            note = "the D/A command is not finite (unstable loop): not drawn"
            u = np.full(u.shape, np.nan)
        elif peak > DA_LIMIT_AD:
            note = (f"D/A SATURATED: the 45° step asks for |u| up to {peak:,.0f} AD, beyond "
                    f"±{DA_LIMIT_AD} AD (drawn clipped at the limit)")
        shown = np.clip(u, -DA_LIMIT_AD, DA_LIMIT_AD)
        label = ("u(t), PD only" if view.design is None else
                 f"u(t), peak {min(peak, 99999):,.0f} AD" if np.isfinite(peak) else "u(t)")
        colour = _NEG_COLOUR if note else _INK
        return {"command": {**live.with_y(self._templates["command"], shown), "color": colour,
                            "label": label}}, note

    def _phase_series(self, view: SPRView) -> dict:
        if view.design is None:
            return {"phase_full": live.line([], [], panel=1),
                    "phase_design": live.line([], [], panel=1)}
        thesis_model = view.design.n_design_flex < self.ctx.n_flex
        return {
            "phase_full": live.with_y(self._templates["phase_full"], view.phase_full_deg),
            "phase_design": (live.with_y(self._templates["phase_design"], view.phase_design_deg)
                             if thesis_model else
                             live.line([], [], panel=1, color="#1f5fa8", width=1.3,
                                       dash=live.DASHED)),
        }

    def _gain_series(self, view: SPRView) -> dict:
        g = view.gains
        j = np.arange(g.size, dtype=float)
        mag = np.abs(g)
        shown = mag > 0
        top = np.maximum(mag, GAIN_AXIS[0])
        pos, neg = shown & (g > 0), shown & (g < 0)
        zero = ~shown if view.design is not None else np.zeros(g.size, dtype=bool)
        return {
            "gains_pos": live.rect(j[pos] - 0.3, j[pos] + 0.3, np.full(pos.sum(), GAIN_AXIS[0]),
                                   top[pos], panel=2, color=_POS_COLOUR, alpha=0.8,
                                   label="C_spr entry > 0", z=1),
            "gains_neg": live.rect(j[neg] - 0.3, j[neg] + 0.3, np.full(neg.sum(), GAIN_AXIS[0]),
                                   top[neg], panel=2, color=_NEG_COLOUR, alpha=0.8,
                                   label="C_spr entry < 0", z=1),
            "gains_zero": live.text(j[zero], np.full(zero.sum(), 2 * GAIN_AXIS[0]),
                                    ["0"] * int(zero.sum()), panel=2, size=10, align="center",
                                    color="#555555"),
        }

    def _captions(self, view: SPRView):
        m, pdm = view.modes, self.ctx.pd_modes
        tau0 = m.time_constant_s.get(0, np.nan)
        status = ""
        if not m.stable:
            worst = max(m.poles, key=lambda r: r.pole.real)
            status = (f"unstable: the closed loop has a pole at {worst.pole.real:+.3g}"
                      f"{worst.pole.imag:+.3g}j rad/s (mode {worst.mode}), spillover into modes "
                      "the design model leaves out")
        parts = [f"mode 0: τ = {tau0:.3f} s (PD {pdm.time_constant_s[0]:.3f} s, thesis "
                 f"{self.ctx.thesis_tau0_s:.2f} s)"]
        for i in range(1, self.ctx.n_flex + 1):
            if i in m.damping_ratio:
                ratio = m.damping_ratio[i] / pdm.damping_ratio[i]
                parts.append(f"ζ<sub>{i}</sub> = {m.damping_ratio[i]:.3g} (×{ratio:.2f})")
            else:
                parts.append(f"mode {i} overdamped")
        text = " · ".join(parts)
        if view.design is None:
            titles = {0: "damping ratio per mode: PD only", 1: "phase of r → C_spr x: no "
                      "second loop", 2: "gain row: PD law only"}
            return titles, "PD only: " + text, status
        if view.pr_design and view.pr_full:
            phase_title = "phase of r → C_spr x: within ±90°, positive real"
        elif view.pr_design:
            phase_title = (f"PR on the design model; on Σ_pd {view.worst_phase_deg:.0f}° at "
                           f"{view.worst_freq_hz:.1f} Hz").replace("-", "−")
        else:
            phase_title = "phase of r → C_spr x: NOT positive real"
        titles = {0: f"damping ratio per mode: {view.design.design} design",
                  1: phase_title,
                  2: "gain row C_spr per state (|entry|; PD law for comparison)"}
        return titles, text, status

    @staticmethod
    def _hidden() -> dict:
        return {
            "outside": live.rect([], [], [], []), "zeta": live.scatter([], []),
            "zeta_bars": live.rect([], [], [], []),
            "phase_full": live.line([], [], panel=1), "phase_design": live.line([], [], panel=1),
            "gains_pos": live.rect([], [], [], [], panel=2),
            "gains_neg": live.rect([], [], [], [], panel=2),
            "gains_zero": live.text([], [], [], panel=2),
            "command": live.line([], [], panel=3),
        }
