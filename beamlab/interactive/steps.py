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
from ..simulate import component_near, damped_components, half_count_time_s
from ..thesis import (CONTROLLERS, DEFAULT_N_TRUE, DURATION_S, FRICTION_NM, N_TRUE_RANGE,
                      STEP_DEG, precompute_runs, step_run, step_settings)

__all__ = ["OBSERVERS", "StepView", "is_settling", "CLOSEUP_FROM_S", "steps_view_data",
           "StepExplorer"]

#: The explorer's observer choices: value → label (:data:`beamlab.thesis.STEP_OBSERVERS`).
#: "ideal" is §5.1's (the law reads the true design-mode states); the others are the stated
#: designs of :data:`beamlab.thesis.STATED_DESIGNS` (the thesis prints none).
OBSERVERS = {"ideal": "ideal observer (§5.1)",
             "reduced": "reduced order, poles 0.5×",
             "place": "pole placement, poles 1.5×",
             "lqe": "LQE, noise ratio 1e-4"}
#: The close-up starts where Fig. 5.3's does (its time axis begins at 3.8 s).
CLOSEUP_FROM_S = 3.8

_COLOURS = CONTROLLER_COLOURS
_LABELS = {"pd": "PD", "pd+spr": "PD + SPR"}
# What is sent to the browser: the smooth hub angle and tip every 10th sample (50 Hz), gauge #0
# every 6th (83 Hz: modes 2-3, 7 and 18 Hz, keep 5+ points a cycle), the close-up every 2nd
# (250 Hz: mode 4, 35 Hz, gets 7). A move then sends ~3500 points (~55 kB) instead of 18000.
_EVERY_GAUGE, _EVERY_SMOOTH, _EVERY_CLOSE = 6, 10, 2

def is_settling(response: TimeResponse) -> bool:
    """False if the sampled loop diverges or sustains a limit cycle: gauge #0 over the last
    second swings more than half its peak during the manoeuvre (first 2 s). A stable loop's
    residual is a few AD units against a peak of about 1000.

    Parameters
    ----------
    response : TimeResponse
        A simulated step (signals ``gauge0_ad``, ``hub_angle_deg``).

    Returns
    -------
    bool
    """
    g = response.gauge0_ad
    if not np.all(np.isfinite(g)) or not np.all(np.isfinite(response.hub_angle_deg)):
        return False
    t = response.t_s
    early = np.max(np.abs(g[t <= 2.0]))
    late = np.max(np.abs(g[t >= t[-1] - 1.0]))
    return bool(late <= 0.5 * early)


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


def _finite(y, bound):
    """NaN where the data are not finite or beyond ``bound`` (a diverging run stays drawable)."""
    y = np.asarray(y, float).copy()
    y[~np.isfinite(y) | (np.abs(y) > bound)] = np.nan
    return y


class StepExplorer:
    """Chapter 8: the 45° step, PD vs PD + SPR, with an observer, 12-bit converters, hub
    friction and the number of true modes; a close-up of the residual from t = 3.8 s (as
    Fig. 5.3).

    Panels: hub angle [deg], strain gauge #0 [AD], tip [mm] over 0–6 s, and the close-up
    (gauge #0 or the tip's deviation from the rigid arc L·45°, in µm). The line under the
    controls gives the hub's 0–90 % rise and 2 % settling times, the envelope time constants
    of the flexible modes in gauge #0 (linear settings only), the time after which gauge #0
    stays within half an A/D count, and the final hub angles; a loop that does not settle is
    announced in the status banner.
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
        base = {"ref": live.hline(STEP_DEG, panel=0, color="#888888", dash=live.DOTTED,
                                  label="reference 45°"),
                "from4": live.vline(CLOSEUP_FROM_S, panel=1, color="#bbbbbb",
                                    dash=live.DOTTED)}
        gap = 0.06
        panels = [
            live.panel((0.0, 0.0, 0.5 - gap / 2, 0.5), title="hub angle", ylabel="angle (deg)",
                       xlim=(0, DURATION_S), legend="lower right"),
            live.panel((0.5 + gap / 2, 0.0, 1.0, 0.5), title="strain gauge #0",
                       ylabel="gauge #0 (AD units)", xlim=(0, DURATION_S), legend="none"),
            live.panel((0.0, 0.5, 0.5 - gap / 2, 1.0), title="tip displacement",
                       xlabel="time (s)", ylabel="tip (mm)", xlim=(0, DURATION_S),
                       legend="none"),
            live.panel((0.5 + gap / 2, 0.5, 1.0, 1.0), title=f"close-up from t = {CLOSEUP_FROM_S:g} s",
                       xlabel="time (s)", ylabel="", xlim=(CLOSEUP_FROM_S, DURATION_S),
                       legend="none"),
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
                                      width=840, height=640)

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
        out["titles"] = {**base["titles"], 3: self._closeup_title(values["closeup"])}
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
                y = _finite(r.gauge0_ad[sel][::_EVERY_CLOSE], 1e5)
            else:
                y = _finite(1e3 * (r.tip_mm[sel][::_EVERY_CLOSE] - self._arc_mm), 1e7)
            out[f"close_{c}"] = live.line(t, y, panel=3, color=_COLOURS[c],
                                          width=1.6 if c == "pd+spr" else 1.2,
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
        for c in CONTROLLERS:
            r = v.responses[c]
            t, tg = r.t_s[::_EVERY_SMOOTH], r.t_s[::_EVERY_GAUGE]
            kw = dict(color=_COLOURS[c], width=1.6 if c == "pd+spr" else 1.2, label=_LABELS[c])
            series[f"hub_{c}"] = live.line(t, _finite(r.hub_angle_deg[::_EVERY_SMOOTH], 1e3),
                                           panel=0, **kw)
            series[f"gauge_{c}"] = live.line(tg, _finite(r.gauge0_ad[::_EVERY_GAUGE], 1e5),
                                             panel=1, **kw)
            series[f"tip_{c}"] = live.line(t, _finite(r.tip_mm[::_EVERY_SMOOTH], 1e4),
                                           panel=2, **kw)
        bad = [_LABELS[c] for c in CONTROLLERS if not v.settling[c]]
        status = ("" if not bad else
                  f"{' and '.join(bad)}: the sampled loop does NOT settle (it diverges or "
                  "rings on in a limit cycle)")

        def num(x, fmt):
            return "—" if not math.isfinite(x) else format(x, fmt)

        def settle(c):
            m = v.metrics[c]
            return num(m.settling_2pct_s if m is not None else math.nan, '.2f')

        def taus(c):
            if not v.decay_tau_s[c]:
                return "—"
            return "/".join(num(x, '.2f') for x in v.decay_tau_s[c].values())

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
                f"final hub PD {num(v.final_hub_deg['pd'], '.2f')}°, PD+SPR "
                f"{num(v.final_hub_deg['pd+spr'], '.2f')}°")
        return {"series": series, "status": status, "text": text,
                "titles": {0: f"hub angle — {OBSERVERS[observer]}"}}
