r"""Chapter 3's exploration: where along the beam a strain gauge's rate stays positive real.

For a gauge at :math:`x` and :math:`n` modelled flexible modes the D/A command → gauge-rate
transfer function of the thesis's plant (eq. 3.67, AD units) is

.. math:: T(s) = \sum_{i=1}^{n} c_i b_i\,\frac{s}{s^2 + 2\zeta_i\omega_i s + \omega_i^2},
          \qquad c_i = k_s k_{ssc} k_{ad}\,\phi_i''(x),

so everything but the products :math:`c_ib_i` can be computed once per :math:`n`: the modal
band-pass responses on a fixed frequency grid (:func:`gauge_model`, cached). Moving the
gauge then costs one curvature evaluation and one matrix–vector product
(:func:`gauge_view_data`), well under a millisecond.

Modes 1–6 use the measured frequencies and damping ratios of Table 3.1; modes 7–9 (not
measured) use the calculated frequencies of eq. 3.8 and the smallest measured damping ratio
(0.0016, mode 5): an assumption, stated in the explorer.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .. import figures, live
from ..beam import Modes, modes
from ..params import Testbed
from ..passivity import frequency_grid
from ..plant import gain_chain, plant
from ..sensors import GaugeLimit, GaugeSignPattern, gauge_sign_pattern, positive_real_limit

__all__ = ["MAX_MODES", "FREQ_AXIS_HZ", "explorer_damping", "GaugeModel", "gauge_model",
           "GaugeView", "gauge_view_data", "GaugeExplorer"]

#: The explorer's largest number of flexible modes (Table 3.1 computes nine).
MAX_MODES = 9
#: The (fixed, log) frequency axis of the explorer [Hz]: mode 9 (calculated) is at 217 Hz.
FREQ_AXIS_HZ = (0.1, 300.0)
#: Re T ≥ −this × max |T| counts as ≥ 0 (rounding), as in beamlab.passivity.
_RTOL = 1e-9


def explorer_damping(params: Testbed, n_flex: int) -> np.ndarray:
    """Damping ratios for ``n_flex`` modes: the measured ones (Table 3.1), and beyond them the
    smallest measured ratio (the least damping the testbed showed, a cautious assumption).

    Parameters
    ----------
    params : Testbed
        The testbed (its measured damping ratios, Table 3.1).
    n_flex : int
        Flexible modes modelled.

    Returns
    -------
    numpy.ndarray, shape (n_flex,)
        ζ_1 … ζ_n [1].
    """
    measured = np.asarray(params.measured_damping_ratio, dtype=float)
    if n_flex <= measured.size:
        return measured[:n_flex].copy()
    return np.concatenate([measured, np.full(n_flex - measured.size, measured.min())])


@dataclass(frozen=True, eq=False)
class GaugeModel:
    """What the explorer precomputes for one number of modes (see :func:`gauge_model`).

    ``modal[i − 1]`` is s/(s² + 2ζ_iω_i s + ω_i²) at s = jω on the fine grid
    ``omega_rad_s`` (for the verdict), ``display_modal`` the same on the lighter
    ``display_omega_rad_s`` (for drawing); ``b`` the plant's input gains [per AD unit of
    command, per s²]; ``hub_response`` the command → hub-rate response on the display grid,
    the PR reference; ``curvature_rel[i − 1]`` φ_i''(x)/φ_i''(0) on ``x_m`` (the bars' value
    at each position).
    """

    params: Testbed
    n_flex: int
    modes: Modes
    omega_rad_s: np.ndarray
    modal: np.ndarray
    display_omega_rad_s: np.ndarray
    display_modal: np.ndarray
    b: np.ndarray
    mode_freq_hz: np.ndarray
    damping: np.ndarray
    n_measured: int
    gain: float                  # curvature → AD units (k_s k_ssc k_ad), negative
    hub_response: np.ndarray
    limit: GaugeLimit
    x_m: np.ndarray
    curvature_rel: np.ndarray

    @property
    def display_freq_hz(self) -> np.ndarray:
        return self.display_omega_rad_s / (2 * np.pi)


@lru_cache(maxsize=2 * MAX_MODES)
def gauge_model(params: Testbed, n_flex: int) -> GaugeModel:
    """Precompute the explorer's per-``n_flex`` data (cached: a change of n costs it once)."""
    if isinstance(n_flex, bool) or not isinstance(n_flex, (int, np.integer)) \
            or not 1 <= n_flex <= MAX_MODES:
        raise ValueError(f"n_flex = {n_flex!r}: choose 1 to {MAX_MODES} flexible modes")
    n_flex = int(n_flex)
    m = modes(params, MAX_MODES)
    zeta = explorer_damping(params, n_flex)
    sys = plant(params, n_flex, units="ad", damping=zeta, outputs=["hub_rate"], mode_set=m)
    A, B = sys.A, sys.B[:, 0]
    omega_i = np.sqrt(-np.diag(A, -1)[2::2])           # A[2i+1, 2i] = −ω_i²
    two_zeta_w = -np.diag(A)[3::2]                      # A[2i+1, 2i+1] = −2ζ_iω_i
    # Two grids: a fine one for the positive-realness verdict and a lighter one to draw (a
    # point per pixel along the axis, and enough within each resonance to show its phase
    # swing), so that a gauge move sends the browser a few hundred points per line.
    w = frequency_grid(sys, f_min_hz=FREQ_AXIS_HZ[0], f_max_hz=FREQ_AXIS_HZ[1],
                       n_per_decade=150, n_per_mode=60)
    w_show = frequency_grid(sys, f_min_hz=FREQ_AXIS_HZ[0], f_max_hz=FREQ_AXIS_HZ[1],
                            n_per_decade=90, n_per_mode=24)

    def band_pass(omega):
        s = 1j * omega
        return s[None, :] / (s[None, :] ** 2 + two_zeta_w[:, None] * s[None, :]
                             + omega_i[:, None] ** 2)

    modal, modal_show = band_pass(w), band_pass(w_show)
    b = B[1::2]
    hub_row = sys.C[0, 1::2]
    # q̇_0 = b_0 u/(s + 1/τ_0): the rigid body's term in the hub rate.
    hub = b[0] * hub_row[0] / (1j * w_show - A[1, 1]) + (hub_row[1:] * b[1:]) @ modal_show
    x = np.linspace(0.0, params.length, 221)        # 5 mm steps: ≥ 40 per wavelength of mode 9
    curv = m.shape(x, derivative=2)[1:n_flex + 1]
    n_measured = min(n_flex, len(params.measured_freq_hz or ()))
    for arr in (w, modal, w_show, modal_show, b, hub, x, curv):
        arr.setflags(write=False)
    return GaugeModel(params=params, n_flex=n_flex, modes=m, omega_rad_s=w, modal=modal,
                      display_omega_rad_s=w_show, display_modal=modal_show, b=b,
                      mode_freq_hz=omega_i / (2 * np.pi), damping=zeta, n_measured=n_measured,
                      gain=gain_chain(params).curvature_to_ad, hub_response=hub,
                      limit=positive_real_limit(m, n_flex), x_m=x,
                      curvature_rel=curv / curv[:, :1])


@dataclass(frozen=True, eq=False)
class GaugeView:
    """What the explorer shows for one gauge position and number of modes.

    ``response`` is T(jω) on ``model.omega_rad_s`` (AD units of gauge rate per AD unit of
    command) and ``display_response``, ``display_phase_deg`` on the display grid; ``ok`` the
    frequency test (Re T ≥ 0 on the grid, eq. 4.11); ``pattern`` the
    signs of c_i·b_i (eq. 4.13); ``breaking_mode`` the mode that breaks positive realness
    (0 if none) and ``reason`` a sentence saying why; ``silent`` is True at the free tip,
    where every curvature vanishes and the gauge reads nothing.
    """

    x_m: float
    model: GaugeModel
    response: np.ndarray
    phase_deg: np.ndarray
    display_response: np.ndarray
    display_phase_deg: np.ndarray
    pattern: GaugeSignPattern
    min_real: float
    omega_at_min_rad_s: float
    ok: bool
    breaking_mode: int
    reason: str
    silent: bool = False


def gauge_view_data(params: Testbed, x_m: float, n_flex: int) -> GaugeView:
    """The D/A command → gauge-rate response and sign pattern for a gauge at ``x_m`` [m].

    T(jω) = Σ c_ib_i jω/(ω_i² − ω² + 2jζ_iω_iω) (§3.7), its frequency test (eq. 4.11) and
    the signs of c_i·b_i (eq. 4.13), with the mode that breaks positive realness.

    Parameters
    ----------
    params : Testbed
        The thesis testbed.
    x_m : float
        Gauge position from the hub [m], on the beam.
    n_flex : int
        Flexible modes modelled (1 … :data:`MAX_MODES`).

    Returns
    -------
    GaugeView
        The response [AD units of gauge rate per AD unit of command], its phase [deg], the
        verdict and the reason in words.

    Raises
    ------
    ValueError
        If ``x_m`` is not on the beam (or ``n_flex`` out of range).
    """
    model = gauge_model(params, int(n_flex))
    L = params.length
    if not (isinstance(x_m, (int, float, np.floating)) and np.isfinite(x_m) and 0 <= x_m <= L):
        raise ValueError(f"x_m = {x_m!r} m: the gauge must lie on the beam, 0 to {L} m")
    pattern = gauge_sign_pattern(model.modes, float(x_m), model.n_flex, gain=model.gain)
    c = model.gain * model.modes.shape([float(x_m)], derivative=2)[1:model.n_flex + 1, 0]
    weights = c * model.b[1:]
    # einsum rather than @: a 9 × 1000 product is microseconds either way, but BLAS may wake
    # its thread pool for it, which on a busy two-core machine costs milliseconds.
    response = np.einsum("i,ij->j", weights, model.modal)
    phase = np.degrees(np.unwrap(np.angle(response)))
    shown = np.einsum("i,ij->j", weights, model.display_modal)
    shown_phase = np.degrees(np.unwrap(np.angle(shown)))
    k = int(np.argmin(response.real))
    tol = _RTOL * float(np.abs(response).max(initial=0.0))
    ok = bool(response.real[k] >= -tol)
    w_min = float(model.omega_rad_s[k])
    negative = pattern.negative_modes
    limit = model.limit
    f_i = model.mode_freq_hz
    silent = bool(np.abs(pattern.relative).max() < 1e-9)
    if silent:
        # At the free tip φ_i''(L) = 0 for every mode (a boundary condition): T ≡ 0, and the
        # signs left are rounding noise.
        return GaugeView(x_m=float(x_m), model=model, response=np.zeros_like(response),
                         phase_deg=np.zeros(response.size),
                         display_response=np.zeros_like(shown),
                         display_phase_deg=np.zeros(shown.size), pattern=pattern, min_real=0.0,
                         omega_at_min_rad_s=w_min, ok=True, breaking_mode=0,
                         reason="at the free tip every curvature vanishes (φ<sub>i</sub>''(L) "
                                "= 0, a boundary condition): a gauge there reads nothing",
                         silent=True)
    if not negative and ok:
        breaking = 0
        reason = (f"every c<sub>i</sub>b<sub>i</sub> &gt; 0 for the {model.n_flex} "
                  f"mode{'s' if model.n_flex > 1 else ''}: a "
                  "positive combination of band-pass filters (eq. 4.13), positive real for "
                  "any damping")
    elif negative:
        # The mode that breaks it: the negative one whose resonance is nearest the minimum
        # of Re T (where it is most negative), else the first negative one.
        breaking = min(negative, key=lambda i: abs(np.log(f_i[i - 1] / (w_min / 2 / np.pi))))
        zero_mm = limit.first_zero_m[breaking - 1] * 1e3
        why = (f"mode {breaking}: its curvature at {x_m * 1e3:.1f} mm has the opposite sign to "
               f"its curvature at the hub (it changes sign at about {_mm(zero_mm)}), so "
               f"c<sub>{breaking}</sub>b<sub>{breaking}</sub> &lt; 0")
        if len(negative) > 1:
            why = (f"modes {', '.join(map(str, negative))} all have c<sub>i</sub>b<sub>i</sub> "
                   f"&lt; 0; the worst is {why}")
        if ok:
            reason = (f"{why}, yet the other modes' damping still covers it on this grid: "
                      "positive real only thanks to damping (with less, it would not be)")
        else:
            reason = (f"{why}: near {f_i[breaking - 1]:.1f} Hz its band-pass term drives "
                      f"Re T below 0 (min {response.real[k]:.3g} at {w_min / 2 / np.pi:.1f} "
                      f"Hz) and the phase leaves ±90° (to {phase.min():.0f}°/"
                      f"{phase.max():.0f}°)")
    else:
        breaking = 0
        reason = (f"the sign pattern is positive but Re T = {response.real[k]:.3g} &lt; 0 at "
                  f"{w_min / 2 / np.pi:.2f} Hz on the grid (rounding?)")
    return GaugeView(x_m=float(x_m), model=model, response=response, phase_deg=phase,
                     display_response=shown, display_phase_deg=shown_phase, pattern=pattern,
                     min_real=float(response.real[k]),
                     omega_at_min_rad_s=w_min, ok=ok, breaking_mode=breaking, reason=reason)


_GOOD, _BAD = "#2e8b57", "#b3261e"
#: The curvature panel's colour key: where its mode numbers sit [mm, 1].
_KEY_X0_MM, _KEY_STEP_MM, _KEY_Y = 690.0, 45.0, 0.93


def _mm(x_mm: float) -> str:
    """A position along the beam to 3 significant figures (the explorer shows x* to 3; the
    chapter's Exercise 3.2 asks for 4)."""
    return f"{x_mm:.0f} mm" if x_mm >= 100 else f"{x_mm:#.3g} mm"


class GaugeExplorer:
    """Chapter 3: a gauge's position along the beam and the number of modelled modes.

    Left: the Bode magnitude and phase of D/A command → gauge rate, with the hub rate
    (always PR) in grey and the ±90° band shaded. Right, top: the sign pattern, c_i·b_i per
    mode relative to its value at the hub (green ≥ 0, red < 0). Right, bottom: the modal
    curvatures φ_i''(x)/φ_i''(0) along the beam — the bars are their values at the gauge — with
    x* (the first sign change) dashed and each curve's mode number, in its colour, above the
    curves. The line under the controls says whether the gauge's
    rate is positive real and, when not, which mode breaks it and why.
    """

    def __init__(self, params: Testbed, *, x_mm: float | None = None, n_flex: int = 5):
        self.params = params
        L_mm = params.length * 1e3
        if x_mm is None:
            x_mm = params.gauge_positions[0] * 1e3 if params.gauge_positions else 6.5
        base = {
            "band": live.hspan(-90.0, 90.0, panel=1, color="#2e8b57", alpha=0.12,
                               label="±90°: positive real"),
            "key_label": live.text(_KEY_X0_MM - 0.6 * _KEY_STEP_MM, _KEY_Y, "mode", panel=3,
                                   color="#555555", size=11, align="right"),
            "zero_bars": live.hline(0.0, panel=2, color="#777777", width=0.8),
            "zero_curv": live.hline(0.0, panel=3, color="#777777", width=0.8),
        }
        phase_ticks = [(v, f"{v:d}") for v in range(-720, 271, 90)]
        panels = [
            live.panel((0.0, 0.0, 0.59, 0.5), xscale="log", yscale="log", xlim=FREQ_AXIS_HZ,
                       ylabel="|T(jω)| (1/s)", legend="upper left",
                       margin={"bottom": 22}),
            live.panel((0.0, 0.5, 0.59, 1.0), xscale="log", xlim=FREQ_AXIS_HZ,
                       xlabel="frequency (Hz)", ylabel="phase (deg)", yticks=phase_ticks,
                       legend="lower left", margin={"top": 12}),
            live.panel((0.59, 0.0, 1.0, 0.5), xlim=(0.4, MAX_MODES + 0.6), ylim=(-1.05, 1.1),
                       xticks=[(i, str(i)) for i in range(1, MAX_MODES + 1)],
                       xlabel="mode i", ylabel="cᵢbᵢ / |cᵢbᵢ at the hub|", legend="none",
                       margin={"left": 58}),
            live.panel((0.59, 0.5, 1.0, 1.0), xlim=(0.0, L_mm), ylim=(-0.85, 1.05),
                       xlabel="gauge position x (mm from the hub)",
                       ylabel="φᵢ''(x) / φᵢ''(0)", legend="none",
                       margin={"left": 58, "top": 24}),
        ]
        controls = [
            live.slider("x_mm", "gauge position", 0.0, L_mm, float(x_mm), step=0.5, unit="mm",
                        digits=4),
            live.slider("n_flex", "modelled modes", 1, MAX_MODES, n_flex, step=1, digits=1),
        ]
        # Everything that depends only on the number of modes, for every number of modes, now
        # (about 0.1 s): moving the mode slider then only swaps cached series, and a gauge
        # move leaves them out of its message (LiveFigure sends only the series that changed).
        self._per_n = {n: self._mode_series(gauge_model(params, n))
                       for n in range(1, MAX_MODES + 1)}
        self.widget = live.LiveFigure(panels, controls, self._on_change, base_series=base,
                                      width=840, height=540)

    def _on_change(self, values: dict) -> dict:
        return self.update(values["x_mm"], int(round(values["n_flex"])))

    def _mode_series(self, model: GaugeModel) -> dict:
        """The series that change only with the number of modes (cheap: cached model)."""
        out = {}
        x_mm = model.x_m * 1e3
        for i in range(1, MAX_MODES + 1):
            if i <= model.n_flex:
                out[f"curv{i}"] = live.line(x_mm, model.curvature_rel[i - 1], panel=3,
                                            color=figures.MODE_COLOURS[i], width=1.3,
                                            label=f"mode {i}")
            else:
                out[f"curv{i}"] = live.line([], [], panel=3)
            # The curvature panel's key: each modelled mode's number in its colour, in the
            # strip above the curves (|φᵢ''(x)/φᵢ''(0)| < 0.76 beyond 600 mm for every mode).
            shown = i <= model.n_flex
            out[f"key{i}"] = live.text(_KEY_X0_MM + _KEY_STEP_MM * (i - 1) if shown else [],
                                       _KEY_Y if shown else [], str(i) if shown else [],
                                       panel=3, color=figures.MODE_COLOURS[i], size=12,
                                       align="center")
        freq = model.display_freq_hz
        out["hub"] = live.line(freq, np.abs(model.hub_response), panel=0, color="#9a9a9a",
                               width=1.2, label="hub rate (PR)")
        out["hub_phase"] = live.line(freq, np.degrees(np.unwrap(np.angle(model.hub_response))),
                                     panel=1, color="#9a9a9a", width=1.2)
        out["modes_f"] = live.vline(model.mode_freq_hz, panel=0, color="#cccccc", width=0.8,
                                    dash=live.DOTTED)
        limit = model.limit
        if limit.mode:
            out["xstar"] = live.vline(limit.x_m * 1e3, panel=3, color="#b3261e", width=1.2,
                                      dash=live.DASHED)
            out["xstar_text"] = live.text(limit.x_m * 1e3, -0.72,
                                          f" x* ≈ {_mm(limit.x_m * 1e3)}", panel=3,
                                          color="#b3261e", size=11)
        else:
            out["xstar"] = live.vline([], panel=3)
            out["xstar_text"] = live.text([], [], [], panel=3)
        return out

    def update(self, x_mm: float, n_flex: int) -> dict:
        """Show a gauge at ``x_mm`` [mm from the hub] with ``n_flex`` modes; the changes.

        The series that depend only on ``n_flex`` come from a cache, so the widget sends
        them only when ``n_flex`` changes; the view is kept in :attr:`view`.

        Parameters
        ----------
        x_mm : float
            Gauge position from the hub [mm].
        n_flex : int
            Flexible modes modelled.

        Returns
        -------
        dict
            The :class:`beamlab.live.LiveFigure` update (``series``, ``titles``, ``text``,
            ``status``: set at the free tip, where there is no signal to draw).
        """
        view = gauge_view_data(self.params, float(x_mm) * 1e-3, int(n_flex))
        self.view = view
        model = view.model
        series = dict(self._per_n[model.n_flex])   # hub rate, curvatures, x*: per n only
        colour = "#7f7f7f" if view.silent else _GOOD if view.ok else _BAD
        freq = model.display_freq_hz
        series["gauge"] = live.line(freq, np.abs(view.display_response), panel=0,
                                    color=colour, width=1.8, label="gauge rate")
        series["gauge_phase"] = live.line(freq, view.display_phase_deg, panel=1, color=colour,
                                          width=1.8)
        rel = view.pattern.relative
        n = model.n_flex
        idx = np.arange(1, n + 1)
        series["bars"] = live.rect(idx - 0.32, idx + 0.32, np.zeros(n), rel, panel=2,
                                   colors=[_GOOD if v >= 0 else _BAD for v in rel], alpha=0.85)
        series["gauge_x"] = live.vline(float(x_mm), panel=3, color="#222222", width=1.6)
        extra = ""
        if n > model.n_measured:
            extra = (f" Modes {model.n_measured + 1}–{n}: calculated frequencies (eq. 3.8) and "
                     f"ζ = {model.damping[-1]:.4f}, the smallest measured damping (an assumption)."
                     if n > model.n_measured + 1 else
                     f" Mode {n}: calculated frequency (eq. 3.8) and ζ = {model.damping[-1]:.4f},"
                     " the smallest measured damping (an assumption).")
        verdict = ("no signal" if view.silent else
                   "positive real" if view.ok and not view.pattern.negative_modes else
                   "positive real (only thanks to damping)" if view.ok else "not positive real")
        limit = model.limit
        where = (f"x* ≈ {_mm(limit.x_m * 1e3)} (mode {limit.mode})" if limit.mode else
                 "no sign change before the tip")
        text = (f'<b style="color:{colour}">{verdict}</b> — gauge at {x_mm:.1f} mm, {n} '
                f"mode{'s' if n > 1 else ''}, {where}: {view.reason}.{extra}")
        title = (f"D/A command → gauge rate at {x_mm:.1f} mm: "
                 + ("no curvature at the tip" if view.silent else
                    "phase within ±90°" if view.ok else
                    f"mode {view.breaking_mode} breaks positive realness"))
        status = ("at the free tip every curvature vanishes: the gauge reads nothing, so there "
                  "is no gauge-rate curve to draw" if view.silent else "")
        return {"series": series, "titles": {0: title, 2: "sign pattern of the C row"},
                "text": text, "status": status}
