"""The capstone's exploration (notebook ``08b_capstone_design``): design the whole controller —
hub PD, SPR loop, observer — and see it judged on the thesis testbed with its hardware.

Every move of a control shows the **linear preview** of the design
(:func:`beamlab.capstone.capstone_preview`): the 45° step of the sampled loop (five true
flexible modes, the compensator in Tustin form at 500 Hz) with ideal converters and no
friction — the run the report makes beside the hardware run — from the loop's matrices by
matrix powers, with the modes' damping and the stability of the continuous and the sampled
loop, which are exactly the report's. The button *run with the hardware effects* judges the
design as the check does (:func:`beamlab.capstone.capstone_report`: 12-bit A/D and D/A, hub
friction, the margins) and shows that run with the verdict against
:data:`beamlab.capstone.SPEC`; a setting already judged shows its hardware run at once.
:class:`CapstoneExplorer` shows either in a :class:`beamlab.live.LiveFigure`: hub angle,
gauge #0, the D/A command with the converter's ±2047 AD band, and the closed-loop damping
ratio of modes 1–5 beside the PD law alone and the thesis's design; the titles and the text
line say which run is drawn.

Cost: a preview takes a few milliseconds (each part of the law — the PD gains, the SPR
row's Lyapunov solve, the observer — is cached by its own arguments, so a move recomputes
only what it changes; a new pole-placement speed is one YT placement, 5–30 ms). The
hardware run is two 3001-sample loops in Python (simulate_steps' fused loop) and the
report's margins and modes, 20–40 ms on a two-core machine; it runs only on the button, so
that a move always shows the preview at once.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import live
from ..capstone import (COMMAND_LIMIT_AD, OBSERVER_CHOICES, SPEC, CapstoneDesign,
                        CapstonePreview, CapstoneReport, assess, assess_preview, cached_report,
                        capstone_preview, capstone_report, thesis_design, verdict_text)
from ..params import Testbed, testbed
from ..plotting.capstone import COMMAND_RANGE_AD, HUB_RANGE_DEG
from ..thesis import DURATION_S, NOISE_RANGE, SPEED_RANGE, STEP_DEG

__all__ = ["OBSERVER_LABELS", "SPR_LABELS", "OMEGA_R_RANGE_HZ", "ZETA_R_RANGE",
           "ALPHA0_RANGE", "RELATIVE_RANGE", "DEMAND_SPAN_AD", "RUNNING_STATUS", "CapstoneView",
           "design_from_values", "unused_controls", "capstone_view_data", "CapstoneExplorer"]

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
#: The drawn command the law asks for without the converters is clipped to ± this [AD].
DEMAND_SPAN_AD = 1.5 * (COMMAND_LIMIT_AD + 1)

_STEP_DECADES = 0.005
_EVERY_HUB, _EVERY_FAST = 5, 3
_YOURS, _THESIS, _PD, _DEMAND, _BAND = "#1f5fa8", "#9a9a9a", "#d98c1f", "#c0392b", "#2e8b57"
#: The status banner while the hardware run is computed (replaced by its result).
RUNNING_STATUS = ("running the hardware loop (12-bit converters, friction, 500 Hz, 3001 samples)"
                  "…")
#: What each kind of view is, said in the titles and the text line.
_PREVIEW_NAME = "linear preview (Tustin 500 Hz, ideal converters, no friction)"
_HARDWARE_NAME = "run with the hardware effects (12-bit converters, friction, 500 Hz Tustin)"
_CONTROL_LABELS = {"speed": "observer speed", "noise_ratio": "LQE noise ratio",
                   "alpha0": "α₀", "rel1": "α₁/α₀", "rel2": "α₂/α₀", "rel3": "α₃/α₀"}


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


def unused_controls(values: dict) -> dict:
    """Which controls do nothing in the current setting: the observer speed except for pole
    placement and reduced order, the LQE noise ratio except for the LQE, the SPR weights
    with no SPR loop.

    Parameters
    ----------
    values : dict
        The control values (``spr``, ``observer``).

    Returns
    -------
    dict
        Control name → True if it does nothing now (for the figure's ``disabled``).
    """
    no_spr = values.get("spr") == "none"
    return {"speed": values.get("observer") not in ("place", "reduced"),
            "noise_ratio": values.get("observer") != "lqe",
            "alpha0": no_spr, "rel1": no_spr, "rel2": no_spr, "rel3": no_spr}


@dataclass(frozen=True, eq=False)
class CapstoneView:
    """One setting of the explorer: the design, its hardware ``report`` (None if not run
    yet), its linear ``preview`` (None when the report is shown or the design cannot be
    built), the reason if it cannot (``error``), and the items of the specification judged
    (:func:`beamlab.capstone.assess` on the report, :func:`beamlab.capstone.assess_preview`
    on a preview)."""

    design: CapstoneDesign | None
    report: CapstoneReport | None
    preview: CapstonePreview | None
    error: str
    items: tuple

    @property
    def hardware(self) -> bool:
        """Whether this view shows the run with the hardware effects."""
        return self.report is not None


def capstone_view_data(params: Testbed, values: dict, *, hardware: bool = False) -> CapstoneView:
    """The view of one setting of the explorer: the hardware run if asked for or already
    known, else the linear preview.

    Parameters
    ----------
    params : Testbed
        The thesis testbed.
    values : dict
        The control values (:func:`design_from_values`).
    hardware : bool, keyword-only
        Run the design with the hardware effects (:func:`beamlab.capstone.capstone_report`,
        20–40 ms) if it has not been run yet.

    Returns
    -------
    CapstoneView
        With ``report`` and ``preview`` None and ``error`` set when the law cannot be built.
    """
    try:
        design = design_from_values(values)
        report = (capstone_report(params, design) if hardware
                  else cached_report(params, design))
        if report is not None:
            return CapstoneView(design, report, None, "", assess(report, SPEC))
        preview = capstone_preview(params, design)
    except ValueError as err:
        return CapstoneView(None, None, None, str(err), ())
    return CapstoneView(design, None, preview, "", assess_preview(preview, SPEC))


def _clip(y, lo, hi):
    y = np.asarray(y, float)
    beyond = bool(np.any(~np.isfinite(y) | (y < lo) | (y > hi)))
    return np.clip(np.where(np.isfinite(y), y, np.nan), lo, hi), beyond


def _num(x: float, fmt: str, unit: str = "") -> str:
    if isinstance(x, float) and math.isinf(x):
        return "∞"
    return "—" if not math.isfinite(x) else format(x, fmt) + unit


class CapstoneExplorer:
    """The capstone: the whole controller from its choices, previewed at every move and
    judged with the hardware on request.

    Controls: ω_r (Hz) and ζ_r of the hub PD law (chapter 5's rule), the SPR synthesis,
    α_0 and the relative weights of modes 1–3 (chapter 6), the observer and its speed or LQE
    noise ratio (chapter 7; a control the current choice does not use is disabled), a button
    *run with the hardware effects* and one back to the thesis's design. Panels: hub angle
    [deg], gauge #0 [AD], the D/A command [AD] with the ±2047 AD band, and the closed-loop
    damping of modes 1–5 against the PD law alone and the thesis's design. A move shows the
    linear preview (:func:`beamlab.capstone.capstone_preview`: the command drawn is what the
    law asks for); the button shows the run with the 12-bit converters and friction (the
    command the D/A writes; dashed, what the law asks for where it leaves the range;
    clipped at ±:data:`DEMAND_SPAN_AD`) and the verdict against
    :data:`beamlab.capstone.SPEC`. The titles and the text line say which run is drawn; the
    status banner says when the loop is unstable, the D/A saturates or a curve is clipped in
    the drawing. ``display(explorer.widget)``.
    """

    def __init__(self, params: Testbed | None = None):
        self.params = testbed("hughes1992") if params is None else params
        self.thesis = thesis_design(self.params)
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
        self._clicks = {"reset": 0, "hardware": 0}
        self._axes: dict = {}                  # a time axis's bytes → its formatted x list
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
            live.button("hardware", "run with the hardware effects"),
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
        # the thesis's design as the controls hold it (6 significant digits: the same law to
        # rounding), judged once: the grey reference and the first view
        self.reference = capstone_report(self.params, design_from_values(self.thesis_values))
        ref = self.reference
        modes = np.arange(1, 6, dtype=float)
        # the thesis's hub angle, as the run drawn: hardware or linear
        self._thesis_hub = {
            run: live.line(r.t_s[::_EVERY_HUB],
                           _clip(r.hub_angle_deg[::_EVERY_HUB], *HUB_RANGE_DEG)[0],
                           panel=0, color=_THESIS, width=1.0, z=-1,
                           label="thesis design" + ("" if run == "hardware" else " (linear)"))
            for run, r in (("hardware", ref.response), ("preview", ref.linear_response))}
        base = {
            "ref": live.hline(STEP_DEG, panel=0, color="#888888", dash=live.DOTTED,
                              label="reference 45°"),
            "ninety": live.hline(0.9 * STEP_DEG, panel=0, color="#bbbbbb", dash=live.DASHED,
                                 label="90 %"),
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

    def _line(self, t_s, y, **style) -> dict:
        """``live.line(t_s, y, **style)`` with the time axis formatted once per distinct axis
        (the runs share a few): the curves of one axis hold one list, which
        :func:`beamlab.live.packed_series` sends once a message."""
        t = np.ascontiguousarray(t_s, dtype=float)
        key = (t.size, t.tobytes())
        x = self._axes.get(key)
        if x is None:
            if len(self._axes) >= 8:
                self._axes.clear()
            x = self._axes[key] = live.line(t, t)["x"]
        return live.with_y({**live.line([], [], **style), "x": x}, y)

    def _clicked(self, values: dict, name: str) -> bool:
        count = values.get(name, 0)
        if count == self._clicks[name]:
            return False
        self._clicks[name] = count
        return True

    def _on_change(self, values: dict) -> dict:
        if self._clicked(values, "reset"):                 # back to the thesis's design
            out = self.update(dict(self.thesis_values))
            out["values"] = dict(self.thesis_values)
            return out
        hardware = self._clicked(values, "hardware")
        if hardware:
            self._announce_run(values)
        return self.update(values, hardware=hardware)

    def _announce_run(self, values: dict) -> None:
        """Say in the figure at once that the hardware run has started (it takes tens of
        milliseconds; a design already judged is shown at once and needs no word)."""
        widget = getattr(self, "widget", None)
        if widget is None:
            return
        try:
            design = design_from_values(values)
        except ValueError:
            return                          # update() says why it cannot be built
        if cached_report(self.params, design) is None:
            widget.show_status(RUNNING_STATUS)

    def update(self, values: dict, *, hardware: bool = False) -> dict:
        """Show one setting: its hardware run if asked for (or already run), else its
        linear preview.

        Parameters
        ----------
        values : dict
            The control values (:func:`design_from_values`).
        hardware : bool, keyword-only
            Run the design with the hardware effects if it has not been run.

        Returns
        -------
        dict
            The figure's changes (``series``, ``status``, ``text``, ``titles``,
            ``disabled``).
        """
        v = capstone_view_data(self.params, values, hardware=hardware)
        self.view = v
        unused = unused_controls(values)
        disabled = {**unused, "hardware": v.report is not None or v.design is None}
        idle = [_CONTROL_LABELS[k] for k, off in unused.items() if off]
        idle_text = (f" · not used by this choice (disabled): {', '.join(idle)}"
                     if idle else "")
        if v.design is None:
            empty = {k: live.line([], [], panel=p) for k, p in
                     (("hub", 0), ("gauge", 1), ("cmd", 2), ("demand", 2))}
            empty.update(pd_zeta=live.scatter([], [], panel=3),
                         zeta=live.scatter([], [], panel=3),
                         thesis_hub=self._thesis_hub["preview"])
            return {"series": empty, "titles": {}, "disabled": disabled,
                    "status": f"cannot build this design: {v.error}", "text": idle_text[3:]}
        rep = v.report if v.report is not None else v.preview
        hw = v.report is not None
        r = rep.response
        hub, hub_cut = _clip(r.hub_angle_deg[::_EVERY_HUB], *HUB_RANGE_DEG)
        gauge, gauge_cut = _clip(r.gauge0_ad[::_EVERY_FAST], *COMMAND_RANGE_AD)
        cmd, cmd_cut = _clip(r.command_ad[::_EVERY_FAST], -DEMAND_SPAN_AD, DEMAND_SPAN_AD)
        tf = r.t_s[::_EVERY_FAST]
        demand_cut = False
        if hw:
            u = np.asarray(rep.linear_response.command_ad, float)
            demand_out = bool(np.any(~np.isfinite(u) | (np.abs(u) > COMMAND_LIMIT_AD)))
            demand, demand_cut = _clip(u[::_EVERY_FAST], -DEMAND_SPAN_AD, DEMAND_SPAN_AD)
            demand_series = (self._line(tf, demand, panel=2, color=_DEMAND, width=1.0,
                                        dash=live.DASHED, label="asked for (no converters)")
                             if demand_out else live.line([], [], panel=2))
        else:
            demand_cut, demand_series = cmd_cut, live.line([], [], panel=2)
        modes = np.arange(1, 6, dtype=float)
        series = {
            "thesis_hub": self._thesis_hub["hardware" if hw else "preview"],
            "hub": self._line(r.t_s[::_EVERY_HUB], hub, panel=0, color=_YOURS, width=1.7,
                              label="your design" + ("" if hw else " (linear preview)")),
            "gauge": self._line(tf, gauge, panel=1, color=_YOURS, width=1.2),
            "cmd": self._line(tf, cmd, panel=2, color=_YOURS, width=1.2,
                              label=("D/A command (12-bit)" if hw
                                     else "asked for (linear preview)")),
            "demand": demand_series,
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
                          f"AD, the converter gives at most ±{COMMAND_LIMIT_AD} AD"
                          + ("" if hw else " (linear preview)"))
        cut = [name for name, c in (("hub angle", hub_cut), ("gauge #0", gauge_cut),
                                    ("asked-for command", demand_cut)) if c]
        if cut:
            status.append(f"clipped in the drawing: {', '.join(cut)} beyond the axis")
        merged = [str(m) for m in range(1, 6) if not math.isfinite(rep.mode_damping[m])]
        if len(merged) == 5:
            status.append("no flexible mode can be told apart from the observer poles: the "
                          "damping panel shows only the PD law alone's")
        taus = "/".join(_num(rep.mode_tau_s[m], ".2f") for m in range(1, 6))
        metrics = (f"p = {rep.kp:.4g}, d = {rep.kd:.4g} s · 0–90 % rise "
                   f"{_num(rep.rise_90_s, '.3f', ' s')} · 2 % settling "
                   f"{_num(rep.settling_2pct_s, '.2f', ' s')} · peak |u| "
                   f"{_num(rep.peak_command_ad, '.0f', ' AD')} of {COMMAND_LIMIT_AD}"
                   + ("" if hw else " asked for") + " · "
                   f"ζ₂ {_num(rep.mode_damping[2], '.4f')} = {_num(rep.mode2_factor, '.2f')}× PD "
                   f"alone · envelope τ of modes 1–5 {taus} s"
                   + (f" (mode {', '.join(merged)} merged with observer poles)" if merged else ""))
        if hw:
            text = (f"<b>{_HARDWARE_NAME[0].upper() + _HARDWARE_NAME[1:]}: "
                    f"{verdict_text(rep, SPEC)}</b> · {metrics} · margins: gain "
                    f"{_num(rep.gain_margin, '.3g')}, phase {_num(rep.phase_margin_deg, '.1f', '°')}, "
                    f"stability {_num(rep.stability_margin, '.3f')}")
        else:
            failed = [i.name for i in v.items if not i.ok]
            so_far = ("the preview passes every item it can judge" if not failed else
                      f"the preview already fails: {', '.join(failed)}")
            text = (f"<b>{_PREVIEW_NAME[0].upper() + _PREVIEW_NAME[1:]}: not yet judged with "
                    f"the hardware — press “run with the hardware effects” for the verdict</b> "
                    f"({so_far}) · {metrics} · sampled loop's spectral radius "
                    f"{_num(rep.sampled_radius, '.6f')}")
        run = "run with the hardware effects" if hw else "linear preview, no converters or friction"
        return {"series": series, "status": " · ".join(status), "text": text + idle_text,
                "disabled": disabled,
                "titles": {0: f"hub angle — {run}",
                           2: "D/A command" + (" (12-bit)" if hw else " asked for (linear preview)"),
                           3: f"closed-loop damping — {OBSERVER_LABELS[rep.design.observer]}"}}
