"""The capstone's exploration (notebook ``08b_capstone_design``): design the whole controller —
hub PD, SPR loop, observer — and see it judged on the thesis testbed with its hardware.

:func:`capstone_view_data` builds the design from the control values and judges it by
:func:`beamlab.capstone.capstone_report` (the 45° step on five true flexible modes with the
12-bit converters, hub friction and the compensator in Tustin form at 500 Hz, beside the
same sampled loop without converters and friction; the modes' damping, the margins, the
stability); :class:`CapstoneExplorer` shows it in a :class:`beamlab.live.LiveFigure`: hub
angle, gauge #0, the D/A command with the converter's ±2047 AD band, and the closed-loop
damping ratio of modes 1–5 beside the PD law alone and the thesis's design, with a line of
metrics and the verdict against :data:`beamlab.capstone.SPEC`.

Cost: every new setting is one 6 s simulation of two cases at 500 Hz (a Python loop over
3001 samples, :func:`beamlab.simulate.simulate_steps`) plus the margins and the closed-loop
poles, 0.2–0.5 s on a 2-core machine; the six sliders span too many settings to precompute,
so a setting seen once is kept (the last :data:`CACHE_SIZE`) and redraws at once.
"""
from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from .. import live
from ..capstone import (COMMAND_LIMIT_AD, OBSERVER_CHOICES, SPEC, SPR_CHOICES, CapstoneDesign,
                        CapstoneReport, assess, capstone_report, thesis_design, verdict_text)
from ..params import Testbed, testbed
from ..plotting.capstone import COMMAND_RANGE_AD, HUB_RANGE_DEG
from ..thesis import DURATION_S, NOISE_RANGE, SPEED_RANGE, STEP_DEG

__all__ = ["OBSERVER_LABELS", "SPR_LABELS", "OMEGA_R_RANGE_HZ", "ZETA_R_RANGE",
           "ALPHA0_RANGE", "RELATIVE_RANGE", "CACHE_SIZE", "DEMAND_SPAN_AD", "CapstoneView",
           "design_from_values", "capstone_view_data", "CapstoneExplorer"]

#: The observer dropdown: value → label.
OBSERVER_LABELS = {"ideal": "ideal (true design-mode states, §5.1)",
                   "reduced": "reduced order (speed)", "place": "pole placement (speed)",
                   "lqe": "LQE (noise ratio)"}
#: The SPR dropdown: value → label.
SPR_LABELS = {"coupled": "coupled (eq. 4.41)", "decoupled": "decoupled (eq. 4.43)",
              "none": "none: PD alone"}
#: The ω_r slider's range [Hz] (log): from slower than the thesis's 0.507 Hz to well past the
#: D/A's limit.
OMEGA_R_RANGE_HZ = (0.2, 2.0)
#: The ζ_r slider's range [1] (eq. 4.23's d ≥ 0 holds over all of it with the ω_r range).
ZETA_R_RANGE = (0.5, 2.0)
#: The α_0 slider's range [controller units] (log; the inferred 0.3349 on its grid).
ALPHA0_RANGE = (1e-2, 1e1)
#: The relative-weight sliders' range [1] (log; Table 4.3's 20, 60, 80 on their grids).
RELATIVE_RANGE = (0.1, 1e3)
#: Settings kept for an instant redraw.
CACHE_SIZE = 128
#: The drawn command the law asks for without the converters is clipped to ± this [AD].
DEMAND_SPAN_AD = 1.5 * (COMMAND_LIMIT_AD + 1)

_STEP_DECADES = 0.005
_EVERY_HUB, _EVERY_FAST = 5, 3
_YOURS, _THESIS, _PD, _DEMAND, _BAND = "#1f5fa8", "#9a9a9a", "#d98c1f", "#c0392b", "#2e8b57"


def _grid_range(lo: float, hi: float, on: float, step: float) -> tuple[float, float]:
    """(min, max) of a log slider of ``step`` decades whose grid holds ``on`` exactly."""
    k = math.floor((math.log10(on) - math.log10(lo)) / step + 1e-9)
    j = math.floor((math.log10(hi) - math.log10(on)) / step + 1e-9)
    return on * 10 ** (-k * step), on * 10 ** (j * step)


def design_from_values(values: dict) -> CapstoneDesign:
    """The :class:`beamlab.capstone.CapstoneDesign` of the explorer's control values.

    Parameters
    ----------
    values : dict
        ``omega_r`` [Hz], ``zeta_r``, ``spr``, ``alpha0``, ``rel1``, ``rel2``, ``rel3``,
        ``observer``, ``speed``, ``noise_ratio`` (numbers rounded to 6 significant digits, so
        that a setting reached twice is the same design).

    Returns
    -------
    CapstoneDesign

    Raises
    ------
    ValueError
        As :class:`beamlab.capstone.CapstoneDesign`.
    """
    def r6(x):
        return float(f"{float(x):.6g}")

    return CapstoneDesign(omega_r_hz=r6(values["omega_r"]), zeta_r=r6(values["zeta_r"]),
                          spr=values["spr"], alpha0=r6(values["alpha0"]),
                          relative=(r6(values["rel1"]), r6(values["rel2"]), r6(values["rel3"])),
                          observer=values["observer"], speed=r6(values["speed"]),
                          noise_ratio=r6(values["noise_ratio"]))


@dataclass(frozen=True, eq=False)
class CapstoneView:
    """One setting of the explorer: the design, its report (None if it cannot be built),
    the reason if not (``error``), and the verdict's items (:func:`beamlab.capstone.assess`)."""

    design: CapstoneDesign | None
    report: CapstoneReport | None
    error: str
    items: tuple


def capstone_view_data(params: Testbed, values: dict) -> CapstoneView:
    """Judge the design of one setting of the explorer.

    Parameters
    ----------
    params : Testbed
        The thesis testbed.
    values : dict
        The control values (:func:`design_from_values`).

    Returns
    -------
    CapstoneView
        With ``report`` None and ``error`` set when the law cannot be built.
    """
    try:
        design = design_from_values(values)
        report = capstone_report(params, design)
    except ValueError as err:
        return CapstoneView(None, None, str(err), ())
    return CapstoneView(design, report, "", assess(report, SPEC))


def _clip(y, lo, hi):
    y = np.asarray(y, float)
    beyond = bool(np.any(~np.isfinite(y) | (y < lo) | (y > hi)))
    return np.clip(np.where(np.isfinite(y), y, np.nan), lo, hi), beyond


def _num(x: float, fmt: str, unit: str = "") -> str:
    if isinstance(x, float) and math.isinf(x):
        return "∞"
    return "—" if not math.isfinite(x) else format(x, fmt) + unit


class CapstoneExplorer:
    """The capstone: the whole controller from its choices, judged with the hardware.

    Controls: ω_r (Hz) and ζ_r of the hub PD law (chapter 5's rule), the SPR synthesis,
    α_0 and the relative weights of modes 1–3 (chapter 6), the observer and its speed or LQE
    noise ratio (chapter 7), a button back to the thesis's design. Panels: hub angle [deg],
    gauge #0 [AD], the D/A command [AD] with the ±2047 AD band (dashed: what the law asks for
    without the converters, where it leaves the range; clipped at ±:data:`DEMAND_SPAN_AD`),
    and the closed-loop damping of modes 1–5 against the PD law alone and the thesis's
    design. The text line gives the metrics and the verdict against
    :data:`beamlab.capstone.SPEC`; the status banner says when the loop is unstable, the D/A
    saturates or a curve is clipped in the drawing. ``display(explorer.widget)``.
    """

    def __init__(self, params: Testbed | None = None):
        self.params = testbed("hughes1992") if params is None else params
        self.thesis = thesis_design(self.params)
        self._cache: OrderedDict = OrderedDict()
        self.view: CapstoneView | None = None
        t = self.thesis
        w_lo, w_hi = _grid_range(*OMEGA_R_RANGE_HZ, t.omega_r_hz, _STEP_DECADES)
        a_lo, a_hi = _grid_range(*ALPHA0_RANGE, t.alpha0, _STEP_DECADES)
        s_lo, s_hi = _grid_range(*SPEED_RANGE, t.speed, _STEP_DECADES)
        n_lo, n_hi = _grid_range(*NOISE_RANGE, t.noise_ratio, 0.05)
        rel = [_grid_range(*RELATIVE_RANGE, r, _STEP_DECADES) for r in t.relative]
        self.thesis_values = {"omega_r": t.omega_r_hz, "zeta_r": t.zeta_r,
                              "spr": t.spr, "alpha0": t.alpha0, "rel1": t.relative[0],
                              "rel2": t.relative[1], "rel3": t.relative[2],
                              "observer": t.observer, "speed": t.speed,
                              "noise_ratio": t.noise_ratio}
        self._clicks = 0
        controls = [
            live.logslider("omega_r", "ω_r", w_lo, w_hi, t.omega_r_hz,
                           step_decades=_STEP_DECADES, unit="Hz"),
            live.slider("zeta_r", "ζ_r", *ZETA_R_RANGE, t.zeta_r, step=0.01,
                        digits=3),
            live.dropdown("spr", "SPR loop", [(v, k) for k, v in SPR_LABELS.items()], t.spr),
            live.logslider("alpha0", "α₀", a_lo, a_hi, t.alpha0, step_decades=_STEP_DECADES),
            *[live.logslider(f"rel{i + 1}", f"α{'₁₂₃'[i]}/α₀", lo, hi, t.relative[i],
                             step_decades=_STEP_DECADES) for i, (lo, hi) in enumerate(rel)],
            live.dropdown("observer", "observer",
                          [(OBSERVER_LABELS[k], k) for k in OBSERVER_CHOICES], t.observer),
            live.logslider("speed", "observer speed", s_lo, s_hi, t.speed,
                           step_decades=_STEP_DECADES, unit="×"),
            live.logslider("noise_ratio", "LQE noise ratio", n_lo, n_hi, t.noise_ratio,
                           step_decades=0.05),
            live.button("reset", "thesis design"),
        ]
        gap = 0.07
        panels = [
            live.panel((0.0, 0.0, 0.5 - gap / 2, 0.5), title="hub angle", ylabel="angle (deg)",
                       xlim=(0, DURATION_S), ylim=(-5.0, 60.0), legend="lower right"),
            live.panel((0.5 + gap / 2, 0.0, 1.0, 0.5), title="strain gauge #0",
                       ylabel="gauge #0 (AD units)", xlim=(0, DURATION_S), legend="none"),
            live.panel((0.0, 0.5, 0.5 - gap / 2, 1.0), title="D/A command",
                       xlabel="time (s)", ylabel="command (AD units)", xlim=(0, DURATION_S),
                       ylim=(-DEMAND_SPAN_AD, DEMAND_SPAN_AD), legend="upper right"),
            live.panel((0.5 + gap / 2, 0.5, 1.0, 1.0), title="closed-loop damping by mode",
                       xlabel="flexible mode", ylabel="damping ratio ζ", yscale="log",
                       xlim=(0.5, 5.5), ylim=(5e-4, 1.5),
                       xticks=[(k, str(k)) for k in range(1, 6)], legend="upper right"),
        ]
        ref = capstone_report(self.params, self.thesis)
        r = ref.response
        modes = np.arange(1, 6, dtype=float)
        base = {
            "ref": live.hline(STEP_DEG, panel=0, color="#888888", dash=live.DOTTED,
                              label="reference 45°"),
            "ninety": live.hline(0.9 * STEP_DEG, panel=0, color="#bbbbbb", dash=live.DASHED,
                                 label="90 %"),
            "thesis_hub": live.line(r.t_s[::_EVERY_HUB],
                                    _clip(r.hub_angle_deg[::_EVERY_HUB], *HUB_RANGE_DEG)[0],
                                    panel=0, color=_THESIS, width=1.0, label="thesis design",
                                    z=-1),
            "band": live.hspan(-COMMAND_LIMIT_AD, COMMAND_LIMIT_AD, panel=2, color=_BAND,
                               alpha=0.10, label="D/A range ±2047 AD"),
            "limits": live.hline([COMMAND_RANGE_AD[0], COMMAND_RANGE_AD[1]], panel=2,
                                 color=_BAND, dash=live.DOTTED),
            "thesis_zeta": live.scatter(modes + 0.15, [ref.mode_damping[m] for m in range(1, 6)],
                                        panel=3, color=_THESIS, marker="o", size=5,
                                        markerfill="#ffffff", label="thesis design"),
        }
        self.widget = live.LiveFigure(panels, controls, self._on_change, base_series=base,
                                      width=860, height=640)

    def _on_change(self, values: dict) -> dict:
        if values.get("reset", 0) != self._clicks:        # the button: back to the thesis
            self._clicks = values["reset"]
            out = self.update(dict(self.thesis_values))
            out["values"] = dict(self.thesis_values)
            return out
        return self.update(values)

    def _view(self, values: dict) -> CapstoneView:
        try:
            key = design_from_values(values).canonical()
        except ValueError:
            key = tuple(sorted((k, str(v)) for k, v in values.items() if k != "reset"))
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        view = capstone_view_data(self.params, values)
        self._cache[key] = view
        if len(self._cache) > CACHE_SIZE:
            self._cache.popitem(last=False)
        return view

    def update(self, values: dict) -> dict:
        """Show one setting.

        Parameters
        ----------
        values : dict
            The control values (:func:`design_from_values`).

        Returns
        -------
        dict
            The figure's changes (``series``, ``status``, ``text``, ``titles``).
        """
        v = self._view(values)
        self.view = v
        empty = {k: live.line([], [], panel=p) for k, p in
                 (("hub", 0), ("gauge", 1), ("cmd", 2), ("demand", 2))}
        if v.report is None:
            empty.update(pd_zeta=live.scatter([], [], panel=3), zeta=live.scatter([], [], panel=3))
            return {"series": empty, "titles": {},
                    "status": f"cannot build this design: {v.error}", "text": ""}
        rep = v.report
        r, lin = rep.response, rep.linear_response
        hub, hub_cut = _clip(r.hub_angle_deg[::_EVERY_HUB], *HUB_RANGE_DEG)
        gauge, gauge_cut = _clip(r.gauge0_ad[::_EVERY_FAST], *COMMAND_RANGE_AD)
        cmd, _ = _clip(r.command_ad[::_EVERY_FAST], -DEMAND_SPAN_AD, DEMAND_SPAN_AD)
        u = np.asarray(lin.command_ad, float)
        demand_out = bool(np.any(~np.isfinite(u) | (np.abs(u) > COMMAND_LIMIT_AD)))
        demand, demand_cut = _clip(u[::_EVERY_FAST], -DEMAND_SPAN_AD, DEMAND_SPAN_AD)
        tf = r.t_s[::_EVERY_FAST]
        modes = np.arange(1, 6, dtype=float)
        series = {
            "hub": live.line(r.t_s[::_EVERY_HUB], hub, panel=0, color=_YOURS, width=1.7,
                             label="your design"),
            "gauge": live.line(tf, gauge, panel=1, color=_YOURS, width=1.2),
            "cmd": live.line(tf, cmd, panel=2, color=_YOURS, width=1.2,
                             label="D/A command (12-bit)"),
            "demand": (live.line(tf, demand, panel=2, color=_DEMAND, width=1.0,
                                 dash=live.DASHED, label="asked for (no converters)")
                       if demand_out else live.line([], [], panel=2)),
            "pd_zeta": live.scatter(modes - 0.15, [rep.pd_mode_damping[m] for m in range(1, 6)],
                                    panel=3, color=_PD, marker="s", size=5,
                                    label="its PD law alone"),
            "zeta": live.scatter(modes, [rep.mode_damping[m] for m in range(1, 6)], panel=3,
                                 color=_YOURS, marker="D", size=6, label="your design"),
        }
        status = []
        if not rep.stable:
            bad = [i.text for i in v.items if i.name == "stability"]
            status.append("UNSTABLE: " + (bad[0] if bad else "the loop does not settle"))
        if rep.saturated:
            status.append(f"D/A SATURATED: the law asks for {_num(rep.peak_command_ad, '.0f')} "
                          f"AD, the converter gives at most ±{COMMAND_LIMIT_AD} AD")
        cut = [name for name, c in (("hub angle", hub_cut), ("gauge #0", gauge_cut),
                                    ("asked-for command", demand_cut)) if c]
        if cut:
            status.append(f"clipped in the drawing: {', '.join(cut)} beyond the axis")
        merged = [str(m) for m in range(1, 6) if not math.isfinite(rep.mode_damping[m])]
        taus = "/".join(_num(rep.mode_tau_s[m], ".2f") for m in range(1, 6))
        text = (f"p = {rep.kp:.4g}, d = {rep.kd:.4g} s · 0–90 % rise "
                f"{_num(rep.rise_90_s, '.3f', ' s')} · 2 % settling "
                f"{_num(rep.settling_2pct_s, '.2f', ' s')} · peak |u| "
                f"{_num(rep.peak_command_ad, '.0f', ' AD')} of {COMMAND_LIMIT_AD} · "
                f"ζ₂ {_num(rep.mode_damping[2], '.4f')} = {_num(rep.mode2_factor, '.2f')}× PD "
                f"alone · envelope τ of modes 1–5 {taus} s"
                + (f" (mode {', '.join(merged)} merged with observer poles)" if merged else "")
                + f" · margins: gain {_num(rep.gain_margin, '.3g')}, phase "
                f"{_num(rep.phase_margin_deg, '.1f', '°')}, stability "
                f"{_num(rep.stability_margin, '.3f')} · <b>{verdict_text(rep, SPEC)}</b>")
        return {"series": series, "status": " · ".join(status), "text": text,
                "titles": {0: f"hub angle — {OBSERVER_LABELS[rep.design.observer]}"}}
