"""Chapter 5's exploration: the hub PD design moved along its root locus (thesis §4.4, Fig. 4.4).

:func:`pd_view_data` computes, for one rigid-body pole frequency ω_r and damping ratio ζ_r,
the PD gains of eqs 4.19–4.20, the closed-loop poles of the full plant labelled as in
Table 4.2, the hub angle's response to a 45° step and the D/A command u(t) that step asks for;
:class:`HubPDExplorer` shows them on the precomputed root locus with an ω_r slider, a ζ_r
slider and a button back to the Table 4.1 design, in a :class:`beamlab.live.LiveFigure`. The
command is drawn against the converter's ±2047 AD: a design that asks for more is drawn clipped
and named in the status line (the linear loop is simulated; the real one would saturate). The chapter's static figures are drawn by
:mod:`beamlab.plotting.hub_pd`; the plant size, the Table 4.1 design and the 45° step are the
thesis's (:mod:`beamlab.thesis`).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .. import figures, live
from ..linsys import RootLocus
from ..params import Testbed
from ..pd import (ModePole, minimum_omega_r, pd_family, pd_gains, pd_matrices, pd_root_locus,
                  pd_step_response, pole_table, rigid_body_design, rigid_body_plant)
from ..plant import gain_chain, plant
from ..simulate import DA_LIMIT_AD
from ..responses import TimeResponse, rise_time_s, settling_time_s
from ..plotting.hub_pd import mode_polyline
from ..thesis import DURATION_S, PLANT_FLEX, STEP_DEG, table4_1_gains

__all__ = ["DESIGN_BAND_HZ", "OMEGA_R_MAX_HZ", "MARKER_STEP_HZ", "CLOSE_UP", "WIDE_VIEW",
           "DA_LIMIT_AD", "COMMAND_SHOWN_AD", "PDView", "pd_view_data", "design_locus",
           "largest_unsaturated_omega_r", "HubPDExplorer"]

#: The thesis's range of interest for ω_r, "0.5 → 4 Hz" (§4.4.2) [Hz].
DESIGN_BAND_HZ = (0.5, 4.0)
#: The explorer's and the figures' largest ω_r [Hz].
OMEGA_R_MAX_HZ = 4.0
#: The locus's dots: one per this step of ω_r [Hz] (their spacing shows the sensitivity).
MARKER_STEP_HZ = 0.02
#: Axis limits (real, imaginary) [1/s] of Fig. 4.4's close-up and wider view.
CLOSE_UP = ((-10.0, 0.5), (-10.0, 10.0))
WIDE_VIEW = ((-40.0, 1.0), (-50.0, 50.0))
#: The step response's time grid [s]: 0–6 s (:data:`beamlab.thesis.DURATION_S`) as Fig. 5.2,
#: 601 points.
T_S = np.linspace(0.0, DURATION_S, 601)
#: The locus's smoothness: largest relative pole move between drawn points.
LOCUS_MAX_STEP = 0.05
#: The command panel's half range [AD units]: a command beyond it is drawn clipped there.
COMMAND_SHOWN_AD = 3000.0

_ZETA_RANGE = (0.1, 2.0, 0.1)       # min, max, step of the ζ_r slider
_OMEGA_STEP_DECADES = 0.004          # log10 step of the ω_r slider


@lru_cache(maxsize=8)
def _plant(params: Testbed, n_flex: int):
    return plant(params, n_flex, units="ad", normalisation="hub_angle")


def design_locus(params: Testbed, *, n_flex: int = PLANT_FLEX, zeta_r: float = 1.0,
                 omega_max_hz: float = OMEGA_R_MAX_HZ, marker_step_hz: float = MARKER_STEP_HZ,
                 max_step: float | None = LOCUS_MAX_STEP) -> tuple[RootLocus, np.ndarray]:
    """The root locus of the design family (Fig. 4.4) and the ω_r of its dots [rad/s].

    The family runs from the smallest useful ω_r = b/(2ζ_r) (eq. 4.23) to ``omega_max_hz``
    in equal steps of ``marker_step_hz`` (the dots), refined between them where the poles
    move fast (``max_step``, see :func:`beamlab.pd.pd_root_locus`) for smooth lines.

    Parameters
    ----------
    params : Testbed
        The thesis testbed.
    n_flex : int, keyword-only
        Flexible modes of the plant (default :data:`beamlab.thesis.PLANT_FLEX`).
    zeta_r : float, keyword-only
        The family's rigid-body damping ratio.
    omega_max_hz : float, keyword-only
        The largest ω_r [Hz].
    marker_step_hz : float, keyword-only
        The step of ω_r between dots [Hz].
    max_step : float or None, keyword-only
        The refinement of :func:`beamlab.pd.pd_root_locus`.

    Returns
    -------
    locus : beamlab.linsys.RootLocus
        Along ω_r (cached: read-only).
    dots : numpy.ndarray
        The dots' ω_r [rad/s], rows of the locus.
    """
    return _design_locus(params, int(n_flex), float(zeta_r), float(omega_max_hz),
                         float(marker_step_hz), max_step)


@lru_cache(maxsize=32)
def _design_locus(params, n_flex, zeta_r, omega_max_hz, marker_step_hz, max_step):
    sys = _plant(params, n_flex)
    rigid = rigid_body_plant(sys)
    w0 = minimum_omega_r(rigid, zeta_r=zeta_r)
    dots = w0 + 2 * np.pi * marker_step_hz * np.arange(
        int(np.floor((2 * np.pi * omega_max_hz - w0) / (2 * np.pi * marker_step_hz))) + 1)
    locus = pd_root_locus(sys, pd_family(rigid, dots, zeta_r=zeta_r), max_step=max_step)
    dots.setflags(write=False)
    return locus, dots


@dataclass(frozen=True)
class PDView:
    """What the chapter-5 explorer shows for one ω_r and ζ_r.

    ``valid`` is False when d < 0 (ω_r below b/(2ζ_r), eq. 4.23); ``stable`` says whether
    every closed-loop pole is in the open left half-plane. ``hub_deg`` is the hub angle's
    response to a :data:`STEP_DEG` step of the reference [deg] at ``t_s`` [s], and
    ``command_ad`` the D/A command u = p(ψ_ref − y_hub) − d ẏ_hub it takes [AD units], from
    the linear loop (no saturation); ``saturated`` says whether its peak exceeds the
    converter's ±:data:`DA_LIMIT_AD`.
    """

    omega_r_rad_s: float
    zeta_r: float
    p: float
    d: float
    poles: tuple[ModePole, ...]
    eigenvalues: np.ndarray
    valid: bool
    stable: bool
    t_s: np.ndarray
    hub_deg: np.ndarray
    command_ad: np.ndarray
    message: str

    @property
    def peak_command_ad(self) -> float:
        """The largest |u(t)| of the step [AD units] (inf if the response overflowed)."""
        u = np.abs(self.command_ad)
        return float(np.max(u)) if np.all(np.isfinite(u)) else math.inf

    @property
    def saturated(self) -> bool:
        """Whether the step asks the D/A for more than ±:data:`DA_LIMIT_AD`."""
        return self.peak_command_ad > DA_LIMIT_AD

    @property
    def omega_r_hz(self) -> float:
        return self.omega_r_rad_s / (2 * np.pi)

    def mode(self, label: str) -> ModePole | None:
        """The labelled pole of one mode.

        Parameters
        ----------
        label : str
            Table 4.2's label: "0", "1", …, or "0b" for an extra real pole.

        Returns
        -------
        ModePole or None
            None if the mode is absent (a pair on the real axis).
        """
        return next((mp for mp in self.poles if mp.mode == label), None)


def pd_view_data(params: Testbed, omega_r_hz: float, *, zeta_r: float = 1.0,
                 n_flex: int = PLANT_FLEX, t_s=T_S) -> PDView:
    """Compute the chapter-5 view: gains (eqs 4.19–4.20), poles (4.29) and the 45° step.

    Gains below the family's start (d < 0) are computed and shown, not refused: the view says
    so in ``message`` and ``valid``; an unstable loop is reported in ``stable``.

    Parameters
    ----------
    params : Testbed
        The thesis testbed.
    omega_r_hz : float
        The rigid-body pole frequency ω_r [Hz].
    zeta_r : float, keyword-only
        The rigid-body damping ratio.
    n_flex : int, keyword-only
        Flexible modes of the plant (default :data:`beamlab.thesis.PLANT_FLEX`).
    t_s : array_like, keyword-only
        Uniform times from 0 [s] of the step response.

    Returns
    -------
    PDView

    Raises
    ------
    ValueError
        If ``omega_r_hz`` or ``zeta_r`` is not positive and finite.
    """
    if not (math.isfinite(omega_r_hz) and omega_r_hz > 0):
        raise ValueError(f"omega_r_hz = {omega_r_hz!r} Hz: the rigid-body pole frequency must "
                         "be positive and finite")
    if not (math.isfinite(zeta_r) and zeta_r > 0):
        raise ValueError(f"zeta_r = {zeta_r!r}: the rigid-body damping ratio must be positive")
    sys = _plant(params, n_flex)
    rigid = rigid_body_plant(sys)
    w = 2 * np.pi * omega_r_hz
    p, d = (float(g) for g in pd_gains(rigid, w, zeta_r=zeta_r))   # eqs 4.19–4.20, even d < 0
    A = pd_matrices(sys, [p], [d])[0]             # the same A_pd as the locus (4.29)
    ev = np.linalg.eigvals(A)
    poles = tuple(pole_table(A, n_flex))
    stable = bool(np.all(ev.real < 0))
    valid = d >= 0
    t = np.asarray(t_s, dtype=float)
    deg_to_ad = gain_chain(params).angle_to_ad * np.pi / 180.0
    ref_ad = STEP_DEG * deg_to_ad
    hub_ad = pd_step_response(sys, p, d, t, reference=ref_ad).hub_angle_ad
    rate = pd_step_response(sys, p, d, t, reference=ref_ad, output="hub_rate").hub_rate_ad_s
    with np.errstate(over="ignore", invalid="ignore"):
        command = p * (ref_ad - hub_ad) - d * rate        # the law of the step (eq. 4.25)
    hub = hub_ad / deg_to_ad
    notes = []
    if not stable:
        worst = max(poles, key=lambda mp: mp.pole.real)
        notes.append(f"UNSTABLE: mode {worst.mode} has a pole at Re s = "
                     f"{worst.pole.real:+.3g} 1/s")
    if not valid:
        lowest_hz = minimum_omega_r(rigid, zeta_r=zeta_r) / (2 * np.pi)
        notes.append(f"d = {d:.3g} < 0: ω_r is below b/(2ζ_r) = {lowest_hz:.3g} Hz (eq. 4.23)"
                     if stable else f"d = {d:.3g} < 0, below the family (eq. 4.23)")
    view = PDView(omega_r_rad_s=float(w), zeta_r=float(zeta_r), p=float(p), d=float(d),
                  poles=poles, eigenvalues=ev, valid=bool(valid), stable=stable, t_s=t,
                  hub_deg=hub, command_ad=command, message="")
    if view.saturated:
        peak = view.peak_command_ad
        asked = (f"{peak:,.0f}".replace(",", " ") + " AD" if math.isfinite(peak)
                 else "an unbounded command")
        notes.append(f"D/A SATURATED: the step asks for {asked}, beyond the converter's "
                     f"±{DA_LIMIT_AD} AD (drawn clipped; a real loop would saturate)")
    return dataclasses.replace(view, message="; ".join(notes))


def largest_unsaturated_omega_r(params: Testbed, *, zeta_r: float = 1.0,
                                n_flex: int = PLANT_FLEX) -> float:
    """The largest ω_r [rad/s] of the family whose 45° step keeps the D/A command within
    ±:data:`DA_LIMIT_AD`.

    At the step's first instant the hub has not moved, so u(0⁺) = p ψ_ref = ω_r² ψ_ref / a
    (eq. 4.19); for the family's well-damped designs this is the command's peak, and the
    limit is ω_r = √(a · 2047 / ψ_ref).

    Parameters
    ----------
    params : Testbed
        The thesis testbed.
    zeta_r : float, keyword-only
        The family's rigid-body damping ratio (p does not depend on it).
    n_flex : int, keyword-only
        Flexible modes of the plant.

    Returns
    -------
    float
        ω_r [rad/s].

    Raises
    ------
    ValueError
        If ``zeta_r`` is not positive and finite.
    """
    if not (math.isfinite(zeta_r) and zeta_r > 0):
        raise ValueError(f"zeta_r = {zeta_r!r}: the rigid-body damping ratio must be positive")
    rigid = rigid_body_plant(_plant(params, int(n_flex)))
    ref_ad = STEP_DEG * gain_chain(params).angle_to_ad * np.pi / 180.0
    return float(np.sqrt(rigid.a * DA_LIMIT_AD / ref_ad))


_INK = "#222222"
_DESIGN = "#595959"
_GRID = "#00000030"


class HubPDExplorer:
    """Chapter 5: move the rigid-body design ω_r (and ζ_r) along the PD root locus.

    Top: the root locus of the design family (the close-up and the wider view of Fig. 4.4),
    one colour per mode, dots at equal steps of ω_r, × at the open-loop poles, hollow
    diamonds at the Table 4.1 design and filled ones at the slider's design; the s-plane's axes
    are in 1/s and rad/s (the pole table gives f = |s|/2π in Hz, as Table 4.2). Below: the hub
    angle's response to a 45° step with its 90 % line, and the D/A command u(t) against the
    converter's ±2047 AD (clipped in the drawing beyond ±:data:`COMMAND_SHOWN_AD`, and named in
    the status line when it exceeds the converter's range). The text line is the live pole
    table. Use
    ``display(explorer.widget)``; :meth:`update` is what the controls call.
    """

    def __init__(self, params: Testbed, *, n_flex: int = PLANT_FLEX):
        self.params, self.n_flex = params, int(n_flex)
        sys = _plant(params, self.n_flex)
        self.rigid = rigid_body_plant(sys)
        p, d = table4_1_gains()
        self.design = rigid_body_design(self.rigid, p, d)
        self.design_view = pd_view_data(params, self.design.omega_r_hz, n_flex=self.n_flex)
        self._zeta_shown: float | None = None
        self.view: PDView | None = None
        # Every ζ_r position's locus, computed now (about 15 ms each, 0.3 s in all), so that
        # moving the ζ_r slider costs only the view.
        zmin, zmax, zstep = _ZETA_RANGE
        self.zeta_grid = tuple(round(zmin + i * zstep, 9)
                               for i in range(int(round((zmax - zmin) / zstep)) + 1))
        for z in self.zeta_grid:
            _locus_series(params, self.n_flex, z)

        # The ω_r slider: log scale with the Table 4.1 design on its grid, from the family's
        # start at ζ_r = 1 (d = 0) to 4 Hz.
        e0 = math.log10(self.design.omega_r_hz)
        step = _OMEGA_STEP_DECADES
        lo_hz = minimum_omega_r(self.rigid) / (2 * np.pi)
        lo = e0 - step * math.floor((e0 - math.log10(lo_hz)) / step)
        hi = e0 + step * math.floor((math.log10(OMEGA_R_MAX_HZ) - e0) / step)
        self.omega_range_hz = (10 ** lo, 10 ** hi)

        dv = self.design_view
        design_poles = dv.eigenvalues
        base = {}
        for k in (0, 1):
            base[f"axes{k}"] = live.hline(0.0, panel=k, color="#999999", width=0.8, z=-3)
            base[f"imag{k}"] = live.vline(0.0, panel=k, color="#999999", width=0.8, z=-3)
            base[f"open_loop{k}"] = live.scatter(
                self._ol.real, self._ol.imag, panel=k, color=_INK, marker="x", size=4.5,
                z=4, label="open-loop poles" if k == 1 else None)
            base[f"design{k}"] = live.scatter(
                design_poles.real, design_poles.imag, panel=k, color=_DESIGN, marker="D",
                size=5.5, markerfill="white", edge=_DESIGN, z=5,
                label="Table 4.1 design" if k == 1 else None)
        base["target"] = live.hline(STEP_DEG, panel=2, color="#999999", width=0.9,
                                    dash=live.DASHED, nolimits=False)
        base["rise90"] = live.hline(0.9 * STEP_DEG, panel=2, color="#c0392b", width=0.9,
                                    dash=live.DOTTED,
                                    label=f"90 % of the step ({0.9 * STEP_DEG:g}°)")
        base["da_range"] = live.hspan(-DA_LIMIT_AD, DA_LIMIT_AD, panel=3, color="#2e8b57",
                                      alpha=0.12, label=f"D/A range ±{DA_LIMIT_AD} AD")
        base["da_zero"] = live.hline(0.0, panel=3, color="#999999", width=0.8, z=-3)
        base["design_command"] = live.line(T_S, np.clip(dv.command_ad, -COMMAND_SHOWN_AD,
                                                        COMMAND_SHOWN_AD),
                                           panel=3, color=_DESIGN, width=1.2,
                                           dash=live.DOTTED, label="Table 4.1 design")
        base["design_step"] = live.line(T_S, dv.hub_deg, panel=2, color=_DESIGN, width=1.2,
                                        dash=live.DOTTED, label="Table 4.1 design")
        # The locus (thousands of points) is sent when ζ_r changes only: LiveFigure sends just
        # the series that changed, so the per-move messages carry the markers and the step.
        self._static = dict(base)
        (cx, cy), (wx, wy) = CLOSE_UP, WIDE_VIEW
        t_ticks = [(v, f"{v:g}") for v in np.arange(0.0, float(T_S[-1]) + 1e-9, 0.5)]
        panels = [
            live.panel((0.0, 0.0, 0.44, 0.5), title="close-up near the origin (s-plane, rad/s)",
                       xlabel="real part (1/s)", ylabel="imaginary part (rad/s)", xlim=cx,
                       ylim=cy, legend="none"),
            live.panel((0.44, 0.0, 1.0, 0.5), title="wider view (f = |s|/2π Hz in the table)",
                       xlabel="real part (1/s)", xlim=wx, ylim=wy, legend="lower left",
                       margin={"left": 44}),
            live.panel((0.0, 0.5, 1.0, 0.76), xlabel="time (s)",
                       ylabel="hub angle (deg)", xlim=(0.0, float(T_S[-1])),
                       ylim=(-5.0, 60.0), xticks=t_ticks,
                       yticks=[(v, f"{v:g}") for v in (0, 10, 20, 30, 40, 50, 60)],
                       legend="lower right", margin={"top": 26}),
            live.panel((0.0, 0.76, 1.0, 1.0), xlabel="time (s)",
                       ylabel="D/A command u (AD)", xlim=(0.0, float(T_S[-1])),
                       ylim=(-COMMAND_SHOWN_AD, COMMAND_SHOWN_AD), xticks=t_ticks,
                       yticks=[(v, f"{v:g}") for v in (-DA_LIMIT_AD, -1000, 0, 1000,
                                                       DA_LIMIT_AD)],
                       legend="lower right", margin={"top": 26}),
        ]
        controls = [
            live.logslider("omega_r", "ω_r", self.omega_range_hz[0], self.omega_range_hz[1],
                           self.design.omega_r_hz, step_decades=step, unit="Hz"),
            live.slider("zeta_r", "ζ_r", zmin, zmax, 1.0, step=zstep, digits=3),
            live.button("reset", "back to Table 4.1"),
        ]
        # The ζ_r slider has a few fixed positions, and a new ζ_r needs a new locus (500
        # eigenvalue problems): compute them all once here, so that a move costs a lookup.
        for z in np.arange(zmin, zmax + zstep / 2, zstep):
            _locus_series(params, self.n_flex, round(float(z), 9))
        self.widget = live.LiveFigure(panels, controls, self._on_change, base_series=base,
                                      width=840, height=780)

    @property
    def _ol(self) -> np.ndarray:
        return design_locus(self.params, n_flex=self.n_flex)[0].open_loop_poles

    # --- controls ------------------------------------------------------------------------
    def _on_change(self, values: dict) -> dict:
        if values.get("reset"):
            changes = self.update(self.design.omega_r_hz, 1.0)
            changes["values"] = {"omega_r": self.design.omega_r_hz, "zeta_r": 1.0, "reset": 0}
            return changes
        return self.update(values["omega_r"], values["zeta_r"])

    def update(self, omega_r_hz: float, zeta_r: float = 1.0) -> dict:
        """Show one design; what the controls call.

        The locus depends on ζ_r only (cached per value), so a move of ω_r leaves it alone;
        the view is kept in :attr:`view`. An invalid or unstable design is drawn and named in
        ``status``.

        Parameters
        ----------
        omega_r_hz : float
            The rigid-body pole frequency ω_r [Hz].
        zeta_r : float
            The rigid-body damping ratio.

        Returns
        -------
        dict
            The changes for :class:`beamlab.live.LiveFigure`: ``series``, ``titles``,
            ``status``, ``text``.
        """
        view = pd_view_data(self.params, omega_r_hz, zeta_r=zeta_r, n_flex=self.n_flex)
        self.view = view
        # The family's locus: unchanged series are not resent (LiveFigure compares them).
        series = dict(_locus_series(self.params, self.n_flex, round(float(zeta_r), 9)))
        for k in (0, 1):
            for m in range(self.n_flex + 1):
                mine = [mp for mp in view.poles if _colour_mode(mp) == m]
                z = np.array([mp.pole for mp in mine], dtype=complex)
                z = np.concatenate([z, np.conj(z[z.imag != 0])])
                series[f"now{k}_{m}"] = live.scatter(
                    z.real, z.imag, panel=k, color=figures.MODE_COLOURS[m], marker="D",
                    size=5.5, edge=_INK, z=6)
        series["step"] = live.line(view.t_s, np.nan_to_num(np.clip(view.hub_deg, -1e4, 1e4)), panel=2,
                                   color=figures.MODE_COLOURS[1], width=2.0,
                                   label="this design")
        shown = np.clip(view.command_ad, -COMMAND_SHOWN_AD, COMMAND_SHOWN_AD)
        series["command"] = live.line(view.t_s, np.nan_to_num(shown, nan=0.0), panel=3,
                                      color=figures.MODE_COLOURS[1], width=2.0,
                                      label="this design")
        peak = view.peak_command_ad
        k = int(np.nanargmax(np.abs(np.nan_to_num(view.command_ad, nan=0.0))))
        series["command_peak"] = live.scatter(
            [view.t_s[k]], [float(np.nan_to_num(shown[k], nan=0.0))], panel=3,
            color="#c0392b" if view.saturated else figures.MODE_COLOURS[1], marker="o",
            size=5.0, label="peak |u|" + (" (beyond the range)" if view.saturated else ""), z=7)
        peak_txt = (f"{peak:.0f} AD" if math.isfinite(peak) else "unbounded")
        command_title = (f"D/A command of the step: peak {peak_txt}" + (
            f" — beyond ±{DA_LIMIT_AD} AD, drawn clipped" if view.saturated else
            f", within ±{DA_LIMIT_AD} AD"))
        rise = _rise_time(view)
        over = (np.max(view.hub_deg) / STEP_DEG - 1) * 100 if view.stable else np.nan
        settle = _settling_time(view) if view.stable else np.nan
        settled = f"2 % settling {settle:.2f} s" if np.isfinite(settle) else "not settled in 6 s"
        title = (f"hub angle, {STEP_DEG:.0f}° step: " + (
            f"0–90 % rise {rise:.2f} s, {settled}, overshoot {max(over, 0):.1f} %"
            if view.stable and np.isfinite(rise) else
            ("no 90 % rise within 6 s" if view.stable else "unstable")))
        return {
            "series": series,
            "titles": {2: title, 3: command_title},
            "status": view.message,
            "text": _pole_html(view),
        }

@lru_cache(maxsize=64)
def _locus_series(params: Testbed, n_flex: int, zeta_r: float) -> dict:
    """The locus's lines and dots for both panels, clipped to each panel's view (what lies
    far outside is not sent)."""
    locus, dots = design_locus(params, n_flex=n_flex, zeta_r=zeta_r)
    rows = np.isin(locus.omega_r_rad_s, dots)
    out = {}
    for k, (xlim, ylim) in enumerate((CLOSE_UP, WIDE_VIEW)):
        for m in range(n_flex + 1):
            colour = figures.MODE_COLOURS[m]
            x, y = _clip_polyline(*mode_polyline(locus, m), xlim, ylim)
            # Label in the wider view only, and only the modes that show there.
            shown = k == 1 and bool(np.isfinite(x).any())
            label = None if not shown else ("rigid body (0)" if m == 0 else f"mode {m}")
            out[f"locus{k}_{m}"] = live.line(x, y, panel=k, color=colour, width=1.2,
                                             label=label, nolimits=True)
            sel = (locus.modes == m) & rows[:, None]
            z = locus.poles[sel]
            z = z[_inside(z.real, z.imag, xlim, ylim)]
            qx, qy = _quantum(xlim), _quantum(ylim)
            z = np.round(z.real / qx) * qx + 1j * (np.round(z.imag / qy) * qy)
            out[f"dots{k}_{m}"] = live.scatter(z.real, z.imag, panel=k, color=colour,
                                               size=1.1, z=1)
    return out


def _inside(x, y, xlim, ylim, pad: float = 0.0) -> np.ndarray:
    wx, wy = pad * (xlim[1] - xlim[0]), pad * (ylim[1] - ylim[0])
    return ((x >= xlim[0] - wx) & (x <= xlim[1] + wx) & (y >= ylim[0] - wy)
            & (y <= ylim[1] + wy))


def _clip_polyline(x, y, xlim, ylim):
    """Make a NaN-broken polyline small to send: drop the points far outside the axes (a
    point is kept if it or a neighbour is inside, so lines still leave at the edge), keep
    only the ends of straight runs along the real axis, and round to a decimal step below a
    fifth of a pixel (:func:`_quantum`), which shortens the numbers sent."""
    if x.size == 0:
        return x, y
    inside = _inside(x, y, xlim, ylim, pad=0.02)
    keep = inside.copy()
    keep[1:] |= inside[:-1]
    keep[:-1] |= inside[1:]
    # Interior points of a run on the real axis (imag exactly 0 between two such points).
    on_axis = y == 0.0
    interior = on_axis.copy()
    interior[0] = interior[-1] = False
    interior[1:-1] &= on_axis[:-2] & on_axis[2:]
    keep &= ~interior
    x, y = np.where(keep, x, np.nan), np.where(keep, y, np.nan)
    gap = np.isnan(x)
    first = ~gap | np.concatenate([[True], ~gap[:-1]])        # one NaN per gap
    x, y = x[first], y[first]
    qx, qy = _quantum(xlim), _quantum(ylim)
    return np.round(x / qx) * qx, np.round(y / qy) * qy


def _quantum(lim) -> float:
    """A power of ten at most 1/2000 of the axis span (under 0.2 px on a 400 px axis)."""
    return 10.0 ** math.floor(math.log10((lim[1] - lim[0]) / 2000))


def _colour_mode(mp: ModePole) -> int:
    """The colour a labelled pole takes: its mode number; extra real poles are the rigid
    body's colour."""
    return 0 if mp.mode.startswith("0") else int(mp.mode)


def _rise_time(view: PDView) -> float:
    """The 0–90 % rise time of the hub [s], by the workbook's one convention
    (:func:`beamlab.responses.rise_time_s`: the first sample at or above 90 % of the step);
    NaN if it does not get there or the response overflowed."""
    if not np.all(np.isfinite(view.hub_deg)):
        return math.nan
    return rise_time_s(TimeResponse(view.t_s, {"hub_angle_deg": view.hub_deg}),
                       "hub_angle_deg", target=STEP_DEG)


def _settling_time(view: PDView) -> float:
    """The 2 % settling time [s] of the hub (:func:`beamlab.responses.settling_time_s`: the
    first sample after the last one outside 45° ± 2 %); NaN if it is still outside at the
    end or the response overflowed."""
    if not np.all(np.isfinite(view.hub_deg)):
        return math.nan
    return settling_time_s(TimeResponse(view.t_s, {"hub_angle_deg": view.hub_deg}),
                           "hub_angle_deg", target=STEP_DEG)


def _pole_html(view: PDView) -> str:
    """The live pole table: one column per mode, rows f, ζ, τ (as Table 4.2)."""
    cell = 'style="padding:0 7px;text-align:right"'
    head = "".join(f"<th {cell}>{mp.mode}</th>" for mp in view.poles)

    def row(name, fmt):
        return (f"<tr><th {cell}>{name}</th>"
                + "".join(f"<td {cell}>{fmt(mp)}</td>" for mp in view.poles) + "</tr>")

    f = row("f (Hz)", lambda mp: "—" if mp.is_real else f"{mp.freq_hz:#.3g}")
    z = row("ζ", lambda mp: "—" if mp.is_real else f"{mp.damping_ratio:#.3g}")
    t = row("τ (s)", lambda mp: f"{mp.time_constant_s:#.3g}")
    gains = (f"ω<sub>r</sub> = {view.omega_r_hz:.3f} Hz, "
             f"ζ<sub>r</sub> = {view.zeta_r:.2f}: p = {view.p:.4g}, d = {view.d:.4g}")
    return (f"{gains}<table style=\"border-collapse:collapse;font-size:12px;margin-top:2px\">"
            f"<tr><th {cell}>mode</th>{head}</tr>{f}{z}{t}</table>")
