r"""Chapter 8's exploration: the 45° hub step, PD vs PD + SPR (thesis §§5.1, 5.3, Figs 5.2,
5.3, 5.9–5.10).

:func:`steps_view_data` simulates the sampled loop of :func:`beamlab.simulate.simulate_step`
(500 Hz, true plant of ``n_true`` flexible modes, the 3-mode design model of Table 4.1's PD
law and Table 4.3's coupled SPR row) for both controllers, with one of the observers of
chapter 7 (:data:`OBSERVERS`: the ideal observer of §5.1, or the stated designs
:data:`beamlab.thesis.STATED_DESIGNS`), and optionally the 12-bit A/D–D/A
rounding and hub Coulomb friction of :class:`beamlab.simulate.SimulationOptions`.
:class:`StepExplorer` shows it in a :class:`beamlab.live.LiveFigure`, with the step metrics
(:func:`beamlab.responses.step_metrics`), the envelope time constant of each flexible mode in
gauge #0 (:func:`beamlab.simulate.damped_components`, window-independent) and the time after
which gauge #0 stays within half an A/D count of its final value (what a 12-bit reading still
shows).

Cost: one 6 s simulation is a Python loop of 3001 samples, 20–180 ms (more with an observer,
quantisation or friction). So the explorer's constructor runs all 64 settings × 2 controllers
at once with :func:`beamlab.simulate.simulate_steps` (≈ 1 s: one pass over the samples for
all 128 runs, :func:`precompute_runs`) and prepares every figure update; a move then costs
only the drawing. The explorer reads its steps from that table, explicitly;
:func:`beamlab.thesis.step_run` (shared with the checks of ``beamlab.exercises.ch08``)
never does, so its result does not depend on whether the explorer ran.

The friction torque is a workbook **choice** (:data:`beamlab.thesis.FRICTION_NM`): the thesis
prints none.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from .. import live
from ..figures import CONTROLLER_COLOURS
from ..params import Testbed, testbed
from ..responses import TimeResponse, step_metrics, steady_state
from ..simulate import (AD_FULL_SCALE, component_near, damped_components, half_count_time_s,
                        settles)
from ..thesis import (CONTROLLERS, DEFAULT_N_TRUE, DURATION_S, FRICTION_NM, N_TRUE_RANGE,
                      STATED_OBSERVERS, STEP_DEG, precompute_runs, step_run, step_settings)

__all__ = ["OBSERVERS", "StepView", "is_settling", "CLOSEUP_FROM_S", "steps_view_data",
           "StepExplorer", "DA_LIMITS_AD", "DRAW_LIMIT_AD", "converter_flags"]

def _observer_label(name: str) -> str:
    """The explorer's label of a step observer, read from the published-design module."""
    if name == "ideal":
        return "ideal observer (§5.1)"
    d = STATED_OBSERVERS[name]
    if d.kind == "lqe":
        return f"LQE, noise ratio {d.noise_ratio:.0e}".replace("e-0", "e-")
    what = {"reduced": "reduced order", "place": "pole placement"}[d.kind]
    return f"{what}, poles {d.speed:g}×"


#: The explorer's observer choices: value → label (:data:`beamlab.thesis.STEP_OBSERVERS`).
#: "ideal" is §5.1's (the law reads the true design-mode states); the others are the stated
#: designs of :data:`beamlab.thesis.STATED_OBSERVERS` (the thesis prints none), their speeds
#: and noise ratio read from there.
OBSERVERS = {name: _observer_label(name) for name in ("ideal", "reduced", "place", "lqe")}
#: The 12-bit D/A's range [AD units]: −2048 … 2047 (eqs 3.63–3.66).
DA_LIMITS_AD = (-AD_FULL_SCALE, AD_FULL_SCALE - 1)
#: Where a drawn converter signal (the D/A command, gauge #0) is clipped [AD units]: a
#: quarter beyond the converter's range, so a diverging loop stays readable and the range
#: visible; the status line says when a signal was clipped.
DRAW_LIMIT_AD = 1.25 * AD_FULL_SCALE
#: The close-up starts where Fig. 5.3's does (its time axis begins at 3.8 s).
CLOSEUP_FROM_S = 3.8

_COLOURS = CONTROLLER_COLOURS
_LABELS = {"pd": "PD", "pd+spr": "PD + SPR"}
# What is sent to the browser: the smooth hub angle and tip every 10th sample (50 Hz), gauge #0
# every 6th (83 Hz: modes 2-3, 7 and 18 Hz, keep 5+ points a cycle), the close-up every 2nd
# (250 Hz: mode 4, 35 Hz, gets 7). A move then sends ~3500 points (~55 kB) instead of 18000.
_EVERY_GAUGE, _EVERY_SMOOTH, _EVERY_CLOSE = 6, 10, 2

#: Whether a sampled step run settles (:func:`beamlab.simulate.settles`, chapter 8's rule).
is_settling = settles


@dataclass(frozen=True, eq=False)
class StepView:
    """What the chapter-8 explorer shows for one setting: both controllers' steps and numbers.

    Dicts are keyed by controller (``"pd"``, ``"pd+spr"``); NaN (or empty) where the loop does
    not settle. ``metrics``: the hub's :class:`beamlab.responses.StepMetrics`
    (``control.step_info``, against the commanded step); ``rise_time_s``: its 0–90 % rise
    time (:func:`beamlab.responses.rise_time_s`); ``decay_tau_s``:
    ``{mode: envelope time constant [s]}`` of flexible modes 2…n_true in gauge #0, by
    :func:`beamlab.simulate.damped_components` — the same whichever window it is read from,
    and only for a linear setting (no 12-bit rounding, no friction: otherwise the record is
    not a sum of damped sinusoids and the dict is empty); ``half_count_s``:
    :func:`beamlab.simulate.half_count_time_s`; ``final_hub_deg``: the mean hub angle over
    the last 0.5 s (:func:`beamlab.responses.steady_state`).
    """

    observer: str
    quantise: bool
    friction: bool
    n_true: int
    responses: dict
    settling: dict
    metrics: dict
    rise_time_s: dict
    decay_tau_s: dict
    half_count_s: dict
    final_hub_deg: dict

    @property
    def stable(self) -> bool:
        return all(self.settling.values())

    @property
    def linear(self) -> bool:
        """No 12-bit rounding and no friction: the decay rates are meaningful."""
        return not (self.quantise or self.friction)


def _decay_taus(params: Testbed, response: TimeResponse) -> dict:
    comps = damped_components(response, "gauge0_ad")
    out = {}
    for m in range(2, response.n_true + 1):
        c = component_near(comps, float(params.measured_freq_hz[m - 1]))
        out[m] = c.time_constant_s if c is not None else math.nan
    return out


def steps_view_data(params: Testbed, observer: str = "ideal", *, quantise: bool = False,
                    friction: bool = False, n_true: int = DEFAULT_N_TRUE,
                    runs: Mapping | None = None) -> StepView:
    """Both controllers' 45° steps for one setting, with their step metrics, the envelope
    time constants of the flexible modes, the half-count time and the final hub angles.

    Parameters
    ----------
    params : Testbed
    observer : str
        One of :data:`OBSERVERS`.
    quantise, friction : bool, keyword-only
        12-bit converters; hub friction :data:`beamlab.thesis.FRICTION_NM`.
    n_true : int, keyword-only
        Flexible modes of the true plant (:data:`beamlab.thesis.N_TRUE_RANGE`).
    runs : Mapping, optional, keyword-only
        A table of :func:`beamlab.thesis.precompute_runs` to read the steps from (the
        explorer's); by default they are simulated by :func:`beamlab.thesis.step_run`
        (cached).

    Returns
    -------
    StepView
    """
    n_true = int(round(float(n_true)))
    table = runs
    runs, ok, met, rise, taus, half, final = {}, {}, {}, {}, {}, {}, {}
    for c in CONTROLLERS:
        key = (observer, bool(quantise), bool(friction), n_true, c)
        if table is not None and key in table:
            r = table[key]
        else:
            r = step_run(params, observer, quantise=bool(quantise), friction=bool(friction),
                         n_true=n_true, controller=c)
        runs[c], ok[c] = r, is_settling(r)
        met[c] = step_metrics(r, "hub_angle_deg", target=r.step_deg) if ok[c] else None
        rise[c] = met[c].rise_0_90_s if ok[c] else math.nan
        taus[c] = _decay_taus(params, r) if ok[c] and not (quantise or friction) else {}
        half[c] = half_count_time_s(r) if ok[c] else math.nan
        final[c] = steady_state(r, "hub_angle_deg") if ok[c] else math.nan
    return StepView(observer, bool(quantise), bool(friction), n_true, runs, ok, met, rise, taus,
                    half, final)


def _clipped(y, bound):
    """``y`` clipped to ±``bound`` for drawing (non-finite values at the bound of their sign),
    and whether anything was clipped."""
    y = np.asarray(y, float)
    bad = ~np.isfinite(y) | (np.abs(y) > bound)
    if not bad.any():
        return y, False
    out = np.where(np.isnan(y), bound, y)
    return np.clip(out, -bound, bound), True


def converter_flags(view: "StepView") -> list[str]:
    """What the D/A command and gauge #0 of a setting do against the 12-bit converters' range,
    one sentence per controller that leaves it (empty when both stay inside).

    Parameters
    ----------
    view : StepView
        One setting (:func:`steps_view_data`).

    Returns
    -------
    list of str
        E.g. "PD + SPR: D/A command reaches 3.1e+05 AD, beyond the D/A's −2048…2047 (drawn
        clipped)"; with the 12-bit converters on, how long the D/A sits at its limit.
    """
    lo, hi = DA_LIMITS_AD
    flags = []
    for c in CONTROLLERS:
        r = view.responses[c]
        u = np.asarray(r.command_ad, float)
        g = np.asarray(r.gauge0_ad, float)
        peak_u = float(np.nanmax(np.abs(np.where(np.isfinite(u), u, np.inf))))
        peak_g = float(np.nanmax(np.abs(np.where(np.isfinite(g), g, np.inf))))
        parts = []
        if view.quantise:
            at_limit = (u <= lo) | (u >= hi)
            if at_limit.any():
                parts.append(f"D/A saturated at its limit for {1e3 * at_limit.sum() * r.dt_s:.0f}"
                             " ms")
        elif peak_u > hi:
            parts.append(f"D/A command reaches {_magnitude(peak_u)} AD, beyond the D/A's "
                         f"{lo}…{hi} AD (a real converter would saturate)")
        if not view.quantise and peak_g > hi:
            parts.append(f"gauge #0 reaches {_magnitude(peak_g)} AD, beyond the A/D's range")
        if parts:
            flags.append(f"{_LABELS[c]}: " + "; ".join(parts))
    return flags


def _magnitude(x: float) -> str:
    return "∞" if not math.isfinite(x) else (f"{x:.0f}" if x < 1e5 else f"{x:.1e}")


def _time_ticks(lo: float, hi: float, step: float) -> list:
    return [(t, f"{t:g}") for t in np.arange(lo, hi + 1e-9, step)]


class StepExplorer:
    """Chapter 8: the 45° step, PD vs PD + SPR, with an observer, 12-bit converters, hub
    friction and the number of true modes; a close-up of the residual from t = 3.8 s (as
    Fig. 5.3).

    Panels: hub angle [deg] with the 90 % line, strain gauge #0 [AD], the tip's arc position
    w(L, t) [mm] (the lateral displacement of eq. 3.13, L·θ plus the deflection from the hub's
    line), the D/A command u(t) [AD] with the converter's range ±2047 AD, over 0–6 s, and the
    close-up (gauge #0 or the tip's deviation from the rigid arc L·45°, in µm). A converter
    signal beyond the range is drawn clipped (:data:`DRAW_LIMIT_AD`) and said in the status
    line (:func:`converter_flags`), as is a loop that does not settle. The line under the
    controls gives the hub's 0–90 % rise and 2 % settling times, the envelope time constants
    of the flexible modes in gauge #0 (linear settings only), the time after which gauge #0
    stays within half an A/D count, the peak D/A command and the final hub angles.
    ``display(explorer.widget)``.
    """

    def __init__(self, params: Testbed | None = None):
        self.params = testbed("hughes1992") if params is None else params
        self._arc_mm = 1e3 * self.params.length * math.radians(STEP_DEG)
        self.view = None
        self._runs = None          # precompute_runs(params), made by _warm
        # setting -> (figure changes, StepView): a setting seen once redraws from here.
        self._outputs: dict = {}
        self._warm()
        lo, hi = DA_LIMITS_AD
        base = {"ref": live.hline(STEP_DEG, panel=0, color="#888888", dash=live.DOTTED,
                                  label=f"reference {STEP_DEG:g}°"),
                "ninety": live.hline(0.9 * STEP_DEG, panel=0, color="#aaaaaa", dash=live.DASHED,
                                     width=0.8, label="90 % of the step"),
                "da_range": live.hspan(lo, hi, panel=3, color="#2e8b57", alpha=0.08,
                                       label=f"D/A range {lo}…{hi} AD"),
                "da_hi": live.hline(hi, panel=3, color="#2e8b57", dash=live.DASHED, width=0.8),
                "da_lo": live.hline(lo, panel=3, color="#2e8b57", dash=live.DASHED, width=0.8),
                "from4": live.vline(CLOSEUP_FROM_S, panel=1, color="#bbbbbb",
                                    dash=live.DOTTED)}
        gap, row = 0.07, 1 / 3
        ticks = _time_ticks(0.0, DURATION_S, 0.5)
        hub_ticks = [(v, f"{v:g}") for v in (0, 10, 20, 30, 40, 45, 50)]
        da_ticks = [(v, f"{v:g}") for v in (-2048, -1024, 0, 1024, 2047)]
        panels = [
            live.panel((0.0, 0.0, 0.5 - gap / 2, row - 0.02), title="hub angle",
                       ylabel="angle (deg)", xlim=(0, DURATION_S), xticks=ticks,
                       yticks=hub_ticks, legend="lower right"),
            live.panel((0.5 + gap / 2, 0.0, 1.0, row - 0.02), title="strain gauge #0",
                       ylabel="gauge #0 (AD units)", xlim=(0, DURATION_S), xticks=ticks,
                       legend="none"),
            live.panel((0.0, row, 0.5 - gap / 2, 2 * row - 0.02),
                       title="tip arc position w(L, t) = L·θ + deflection",
                       ylabel="w(L) (mm)", xlim=(0, DURATION_S), xticks=ticks, legend="none"),
            live.panel((0.5 + gap / 2, row, 1.0, 2 * row - 0.02),
                       title="D/A command u(t), the 12-bit range shaded",
                       ylabel="u (AD units)", xlim=(0, DURATION_S), xticks=ticks,
                       ylim=(-DRAW_LIMIT_AD, DRAW_LIMIT_AD), yticks=da_ticks,
                       legend="lower right"),
            live.panel((0.0, 2 * row, 1.0, 1.0), title=f"close-up from t = {CLOSEUP_FROM_S:g} s",
                       xlabel="time (s)", ylabel="", xlim=(CLOSEUP_FROM_S, DURATION_S),
                       xticks=_time_ticks(4.0, DURATION_S, 0.25), legend="none"),
        ]
        controls = [
            live.dropdown("observer", "observer", [(v, k) for k, v in OBSERVERS.items()],
                          "ideal"),
            live.checkbox("quantise", "12-bit A/D and D/A", value=False),
            live.checkbox("friction", f"hub friction {FRICTION_NM:g} N·m", value=False),
            live.slider("n_true", "true flexible modes", N_TRUE_RANGE[0], N_TRUE_RANGE[1],
                        DEFAULT_N_TRUE, step=1, digits=1),
            live.toggle("closeup", "close-up", [("gauge #0", "gauge0"), ("tip", "tip")],
                        "gauge0"),
        ]
        self.widget = live.LiveFigure(panels, controls, self._on_change, base_series=base,
                                      width=840, height=820)

    def _warm(self) -> None:
        """Simulate every setting at once (:func:`precompute_runs`, ≈ 1 s) and prepare its
        figure update (≈ 0.3 s for all 64), so that every move costs only the drawing."""
        self._runs = precompute_runs(self.params)
        for s in step_settings():
            self._outputs[s] = (self._update_setting(s), self.view)
        default = ("ideal", False, False, DEFAULT_N_TRUE)
        self.view = self._outputs[default][1]

    def _update_setting(self, setting: tuple) -> dict:
        observer, quantise, friction, n_true = setting
        return self.update(observer, quantise=quantise, friction=friction, n_true=n_true)

    def _on_change(self, values: dict) -> dict:
        n_true = int(round(float(values["n_true"])))
        key = (values["observer"], bool(values["quantise"]), bool(values["friction"]), n_true)
        if key not in self._outputs:
            self._outputs[key] = (self._update_setting(key), self.view)
        base, self.view = self._outputs[key]
        out = dict(base)
        out["series"] = dict(base["series"], **self._closeup(values["closeup"]))
        out["titles"] = {**base["titles"], 4: self._closeup_title(values["closeup"])}
        return out

    def _closeup_title(self, which: str) -> str:
        start = f"close-up from {CLOSEUP_FROM_S:g} s"
        return (f"{start}: gauge #0 (AD units)" if which == "gauge0" else
                f"{start}: tip − L·45° (µm; L·45° = {self._arc_mm:.1f} mm)")

    def _closeup(self, which: str) -> dict:
        v = self.view
        out = {}
        if v is None:
            return out
        for c in CONTROLLERS:
            r = v.responses[c]
            sel = r.t_s >= CLOSEUP_FROM_S
            t = r.t_s[sel][::_EVERY_CLOSE]
            if which == "gauge0":
                y, _ = _clipped(r.gauge0_ad[sel][::_EVERY_CLOSE], DRAW_LIMIT_AD)
            else:
                y, _ = _clipped(1e3 * (r.tip_mm[sel][::_EVERY_CLOSE] - self._arc_mm), 1e7)
            out[f"close_{c}"] = live.line(t, y, panel=4, color=_COLOURS[c],
                                          width=1.6 if c == "pd+spr" else 1.2,
                                          dash=None if c == "pd+spr" else live.DASHED,
                                          label=_LABELS[c])
        return out

    def update(self, observer: str, *, quantise: bool, friction: bool, n_true) -> dict:
        """Show one setting (the close-up is added by the callback).

        Parameters
        ----------
        observer : str
            One of :data:`OBSERVERS`.
        quantise, friction : bool, keyword-only
            12-bit converters; hub friction.
        n_true : int, keyword-only
            Flexible modes of the true plant.

        Returns
        -------
        dict
            The figure's changes (``series``, ``status``, ``text``, ``titles``).
        """
        try:
            v = steps_view_data(self.params, observer, quantise=quantise, friction=friction,
                                n_true=n_true, runs=self._runs)
        except ValueError as err:
            self.view = None
            return {"series": {}, "titles": {}, "status": f"cannot simulate: {err}", "text": ""}
        self.view = v
        series = {}
        clipped = []
        hub_bound = 4 * STEP_DEG
        tip_bound = 1e3 * self.params.length * math.radians(hub_bound)
        for c in CONTROLLERS:
            r = v.responses[c]
            t, tg = r.t_s[::_EVERY_SMOOTH], r.t_s[::_EVERY_GAUGE]
            kw = dict(color=_COLOURS[c], width=1.6 if c == "pd+spr" else 1.2, label=_LABELS[c],
                      dash=None if c == "pd+spr" else live.DASHED)
            drawn = {}
            for key, y, tt, bound, panel in (
                    ("hub", r.hub_angle_deg[::_EVERY_SMOOTH], t, hub_bound, 0),
                    ("gauge", r.gauge0_ad[::_EVERY_GAUGE], tg, DRAW_LIMIT_AD, 1),
                    ("tip", r.tip_mm[::_EVERY_SMOOTH], t, tip_bound, 2),
                    ("command", r.command_ad[::_EVERY_GAUGE], tg, DRAW_LIMIT_AD, 3)):
                drawn[key], cut = _clipped(y, bound)
                if cut:
                    clipped.append(f"{_LABELS[c]} {key}")
                series[f"{key}_{c}"] = live.line(tt, drawn[key], panel=panel, **kw)
        bad = [_LABELS[c] for c in CONTROLLERS if not v.settling[c]]
        notes = ([f"{' and '.join(bad)}: the sampled loop does NOT settle (it diverges or "
                  "rings on in a limit cycle)"] if bad else []) + converter_flags(v)
        if clipped:
            notes.append("drawn clipped at the panels' edges: " + ", ".join(clipped))
        status = " · ".join(notes)

        def num(x, fmt):
            return "—" if not math.isfinite(x) else format(x, fmt)

        def settle(c):
            m = v.metrics[c]
            return num(m.settling_2pct_s if m is not None else math.nan, '.2f')

        def taus(c):
            if not v.decay_tau_s[c]:
                return "—"
            return "/".join(num(x, '.2f') for x in v.decay_tau_s[c].values())

        def peak_u(c):
            u = np.asarray(v.responses[c].command_ad, float)
            return _magnitude(float(np.max(np.abs(np.where(np.isfinite(u), u, np.inf)))))

        modes = f"modes 2–{n_true}" if n_true > 2 else "mode 2"
        setting = (f"{OBSERVERS[observer]}, {n_true} true modes"
                   + (", 12-bit converters" if quantise else "")
                   + (f", friction {FRICTION_NM:g} N·m" if friction else ""))
        decay = (f"envelope τ of {modes} in gauge #0 PD {taus('pd')} s, PD+SPR "
                 f"{taus('pd+spr')} s" if v.linear else
                 "envelope τ: — (12-bit rounding or friction: not a sum of damped sinusoids)")
        text = (f"{setting} · 0–90 % rise PD {num(v.rise_time_s['pd'], '.2f')} s, PD+SPR "
                f"{num(v.rise_time_s['pd+spr'], '.2f')} s · 2 % settling PD {settle('pd')} s, "
                f"PD+SPR {settle('pd+spr')} s · {decay} · gauge #0 within ½ count from PD "
                f"{num(v.half_count_s['pd'], '.2f')} s, PD+SPR "
                f"{num(v.half_count_s['pd+spr'], '.2f')} s · "
                f"peak D/A command PD {peak_u('pd')}, PD+SPR {peak_u('pd+spr')} AD (range "
                f"±{AD_FULL_SCALE - 1}) · "
                f"final hub PD {num(v.final_hub_deg['pd'], '.2f')}°, PD+SPR "
                f"{num(v.final_hub_deg['pd+spr'], '.2f')}°")
        return {"series": series, "status": status, "text": text,
                "titles": {0: f"hub angle — {OBSERVERS[observer]}"}}
