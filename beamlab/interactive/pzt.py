"""Chapter 10's explorations: the LQR with and without PZTs (Figs 4–7 of the drive-train
paper), and the 90° slew under drive-train non-linearities (Figs 11–18). Every choice (the
weights' range, the disturbance, the cases, the slew) is :mod:`beamlab.pzt_paper`'s."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import live
from ..drivetrain import residual_strain_rms
from ..params import Testbed
from ..pzt import DISTURBANCES
from ..pzt_paper import (CASE_FIGURES, CASES, DISTURBANCE_FREQ_RANGE_HZ, DISTURBANCE_N,
                         LINEAR_DT_S, LINEAR_DURATION_S, SLEW_DURATION_S, WEIGHT_RANGE,
                         case_values, disturbance_freq_hz,
                         disturbance_response, lqr_design, pzt_sites_m, pzt_voltage_limit_v,
                         slew)
from ..responses import TimeResponse

__all__ = ["LqrView", "lqr_view_data", "LqrExplorer", "SlewView", "slew_view_data",
           "SlewExplorer"]

_SHOW = slice(None, None, 2)     # plot every 10 ms: fine for ≤ 12 Hz, half the message
_WITH, _WITHOUT = "#1f5fa8", "#b3261e"


@dataclass(frozen=True)
class LqrView:
    """Responses with and without the PZTs for one Q/R choice and one disturbance
    (:func:`beamlab.pzt_paper.disturbance_response`)."""

    with_pzt: TimeResponse | None
    without_pzt: TimeResponse
    zeta_with: np.ndarray | None
    zeta_without: np.ndarray
    freq_with_hz: np.ndarray | None
    message: str


def lqr_view_data(params: Testbed, *, modal_weight: float, pzt_weight: float,
                  disturbance: str, freq_hz: float) -> LqrView:
    """The chapter-10 LQR view (eq. 28 of the drive-train paper): the tip deflection under a
    tip-force disturbance with the LQR on the motor alone and on motor + PZTs.

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    modal_weight, pzt_weight : float, keyword-only
        The LQR's multipliers, inside :data:`beamlab.pzt_paper.WEIGHT_RANGE`.
    disturbance : {"step", "sine", "square", "step+sine"}, keyword-only
        The tip force's shape.
    freq_hz : float, keyword-only
        Its frequency [Hz].

    Returns
    -------
    LqrView
        A design without a solution comes back as ``message``, not as an exception.

    Raises
    ------
    ValueError
        If a weight lies outside the range.
    """
    lo, hi = WEIGHT_RANGE
    for name, v in (("modal_weight", modal_weight), ("pzt_weight", pzt_weight)):
        if not (np.isfinite(v) and lo <= v <= hi):
            raise ValueError(f"{name} = {v!r}: choose a value in [{lo}, {hi}]")
    common = {"modal_weight": modal_weight, "disturbance": disturbance, "freq_hz": freq_hz}
    without = disturbance_response(params, use_pzt=False, **common)
    d0 = lqr_design(params, modal_weight=modal_weight, use_pzt=False)
    try:
        with_ = disturbance_response(params, pzt_weight=pzt_weight, use_pzt=True, **common)
        d1 = lqr_design(params, modal_weight=modal_weight, pzt_weight=pzt_weight,
                        use_pzt=True)
        return LqrView(with_, without, d1.damping_ratio[:3], d0.damping_ratio[:3],
                       d1.freq_hz[:3], "")
    except (ValueError, np.linalg.LinAlgError) as exc:    # a Riccati failure, said plainly
        return LqrView(None, without, None, d0.damping_ratio[:3], None,
                       f"the LQR with PZTs has no solution here: {exc}")


class LqrExplorer:
    """Chapter 10: Q and R sliders for the LQR of eq. 28, a disturbance chooser.

    Left: the tip deflection (mm) under the tip-force disturbance, LQR with PZTs (blue, solid)
    and without (red, dashed). Right: the PZT commands with the assumed ±150 V limit shaded and
    in the legend. The frequency slider is disabled under a step disturbance, which has no
    frequency; the status line says when the linear design asks the PZTs for more than the
    limit."""

    def __init__(self, params: Testbed):
        self.params = params
        v_lim = pzt_voltage_limit_v(params)
        self.v_lim = v_lim
        t_end = LINEAR_DURATION_S
        base = {"zero": live.hline(0.0, panel=0, color="#999999", width=0.8),
                "limit": live.hspan([-v_lim], [v_lim], panel=1, color="#7f7f7f", alpha=0.12,
                                    label=f"assumed ±{v_lim:.0f} V limit")}
        panels = [
            live.panel((0.0, 0.0, 0.56, 1.0), xlabel="time t (s)", ylabel="tip deflection (mm)",
                       xlim=(0.0, t_end), legend="upper right"),
            live.panel((0.60, 0.0, 1.0, 1.0), title="PZT commands", xlabel="time t (s)",
                       ylabel="voltage (V)", xlim=(0.0, t_end), legend="upper right"),
        ]
        lo, hi = WEIGHT_RANGE
        controls = [
            live.logslider("modal_weight", "Q: modal weight", lo, hi, 1.0, step_decades=0.1),
            live.logslider("pzt_weight", "R: PZT weight", lo, hi, 1.0, step_decades=0.1),
            live.dropdown("disturbance", "disturbance", [(d, d) for d in DISTURBANCES], "step"),
            live.slider("freq_hz", "disturbance frequency", *DISTURBANCE_FREQ_RANGE_HZ,
                        disturbance_freq_hz(params), step=0.5, unit="Hz", digits=3),
        ]
        # The time axis never changes: format it once (the y data is all an update sends anew).
        t = np.arange(0.0, t_end + LINEAR_DT_S / 2, LINEAR_DT_S)[_SHOW]
        zero = np.zeros_like(t)
        x1, x2 = (100 * x for x in pzt_sites_m(params))
        self._templates = {
            "without": live.line(t, zero, color=_WITHOUT, dash=live.DASHED, z=3,
                                 label="motor only"),
            "with": live.line(t, zero, color=_WITH, width=2.0, label="motor + PZTs"),
            "v1": live.line(t, zero, panel=1, color="#2a9d8f", label=f"pair 1 (x = {x1:.3g} cm)"),
            "v2": live.line(t, zero, panel=1, color="#e9a23b", label=f"pair 2 (x = {x2:.3g} cm)"),
        }
        self.widget = live.LiveFigure(panels, controls, self._on_change, base_series=base,
                                      width=860, height=330)

    def _on_change(self, values: dict) -> dict:
        return self.update(values["modal_weight"], values["pzt_weight"], values["disturbance"],
                           values["freq_hz"])

    def update(self, modal_weight: float, pzt_weight: float, disturbance: str,
               freq_hz: float) -> dict:
        """Redesign and re-simulate (:func:`lqr_view_data`).

        Parameters
        ----------
        modal_weight, pzt_weight : float
            The LQR's multipliers.
        disturbance : str
            The tip force's shape.
        freq_hz : float
            Its frequency [Hz].

        Returns
        -------
        dict
            The figure's changes: series, text, status, titles, and ``disabled``
            (``freq_hz`` under a step disturbance, which has no frequency).
        """
        view = lqr_view_data(self.params, modal_weight=float(modal_weight),
                             pzt_weight=float(pzt_weight), disturbance=disturbance,
                             freq_hz=float(freq_hz))
        self.view = view
        w0 = view.without_pzt
        k = _SHOW
        tpl = self._templates
        series = {"without": live.with_y(tpl["without"], 1e3 * w0.tip_m[k])}
        if view.with_pzt is not None:
            w1 = view.with_pzt
            series["with"] = live.with_y(tpl["with"], 1e3 * w1.tip_m[k])
            series["v1"] = live.with_y(tpl["v1"], w1.pzt_v[0, k])
            series["v2"] = live.with_y(tpl["v2"], w1.pzt_v[1, k])
            peak = float(np.abs(w1.pzt_v).max())
            z = ", ".join(f"{a:.3f}→{b:.3f}" for a, b in zip(view.zeta_without, view.zeta_with))
            text = (f"closed-loop damping ratios of the three lowest oscillatory poles, motor "
                    f"only → with PZTs: {z}; peak PZT command {peak:.0f} V"
                    + (f" (beyond the assumed {self.v_lim:.0f} V limit)"
                       if peak > self.v_lim else ""))
            status = (f"PZTs saturated: the linear design asks for {peak:.0f} V, beyond the "
                      f"assumed ±{self.v_lim:.0f} V limit (drawn unclipped; the slews of §10.5 "
                      "clip it)" if peak > self.v_lim else "")
        else:
            series["with"] = live.line([], [], color=_WITH)
            series["v1"] = live.line([], [], panel=1)
            series["v2"] = live.line([], [], panel=1)
            text = ""
            status = view.message
        step = disturbance == "step"
        if step:
            text += ("; " if text else "") + "frequency slider off: a step has no frequency"
        return {"series": series, "text": text, "status": status,
                "disabled": {"freq_hz": step},
                "titles": {0: f"{disturbance} tip force of {DISTURBANCE_N:g} N"
                              + ("" if step else f" at {freq_hz:g} Hz")}}


# --- the slew under drive-train non-linearities -----------------------------------------------

def _case_labels(params: Testbed) -> dict:
    v = {c: case_values(params, c) for c in CASES}
    return {"none": "no added non-linearity",
            "stiction": f"added friction {v['stiction']['added_friction_nm']:.3f} N m "
                        f"({CASE_FIGURES['stiction'].replace('-', '–')})",
            "backlash": f"backlash {1e3 * v['backlash']['backlash_rad']:.1f} mrad",
            "compliance": f"compliance {1e3 * v['compliance']['compliance_rad_per_nm']:.2f} "
                          "mrad/(N m)"}


_STRIDE = 20     # plotting stride of the slews (every 40 ms)


@dataclass(frozen=True)
class SlewView:
    """The two slews (with and without PZTs) of one drive-train case, thinned for display:
    time [s], end-tip angle [deg], strain at x_1 [microstrain]; ``summary`` numbers."""

    case: str
    t: np.ndarray
    tip_deg: dict
    strain_ue: dict
    summary: dict
    hub_moved: bool
    #: How long [s] the motor command sits at its ±10 V limit (the longer of the two runs).
    motor_limit_s: float = 0.0


def slew_view_data(params: Testbed, case: str) -> SlewView:
    """The 90° slews of one of :data:`beamlab.pzt_paper.CASES`, with and without PZTs
    (:func:`beamlab.pzt_paper.slew`).

    Parameters
    ----------
    params : Testbed
        ``beamlab.testbed("rpi_pzt1994")``.
    case : str
        One of :data:`beamlab.pzt_paper.CASES`.

    Returns
    -------
    SlewView

    Raises
    ------
    ValueError
        For an unknown ``case`` (from :func:`beamlab.pzt_paper.case_values`).
    """
    tip, strain, summary = {}, {}, {}
    moved = False
    v_max = params.other["command_voltage_max"].value
    at_limit = 0.0
    for use in (False, True):
        r = slew(params, case, use_pzt=use)
        moved = moved or bool(np.max(np.abs(r.hub_rad)) > 1e-9)
        step_s = float(r.t_s[1] - r.t_s[0])
        at_limit = max(at_limit, step_s * np.count_nonzero(np.abs(r.motor_v)
                                                           >= v_max * (1 - 1e-9)))
        tip[use] = np.degrees(r.tip_angle_rad[::_STRIDE])
        strain[use] = 1e6 * r.strain1[::_STRIDE]
        summary[use] = {"final_tip_deg": float(np.degrees(r.tip_angle_rad[-1])),
                        "residual_rms_ue": 1e6 * residual_strain_rms(r)}
    return SlewView(case=case, t=r.t_s[::_STRIDE], tip_deg=tip, strain_ue=strain,
                    summary=summary, hub_moved=moved, motor_limit_s=float(at_limit))


class SlewExplorer:
    """Chapter 10: choose the drive-train non-linearity; see the 90° slew's end-tip angle and
    the strain at x_1, with PZTs (blue) and without (red); the end-tip panel shows the error
    from 90°, clipped at 6° to make the last degrees visible. All four cases are simulated once,
    when the explorer is built (about 2 s); the control only switches between them. The drive
    is direct (no gear ratio is printed): under the added friction the hub never moves, which
    the panel says."""

    def __init__(self, params: Testbed):
        self.params = params
        self.labels = _case_labels(params)
        o = params.other
        v_max = o["command_voltage_max"].value
        torque_max = params.amp_motor_gain_nm_per_v * v_max
        friction = (o["static_friction"].value
                    + case_values(params, "stiction")["added_friction_nm"])
        self._stuck_text = (f"the hub never moves: {torque_max:.2f} N m at {v_max:.0f} V "
                            f"< {friction:.2f} N m of friction")
        self.views = {c: slew_view_data(params, c) for c in CASES}
        self.slew_deg = float(np.degrees(params.other["slew_angle"].value))
        x1_cm = 100 * params.gauge_positions[0]
        # The figure's data per case, built once: switching cases only sends it.
        self._changes = {c: self._build(c) for c in CASES}
        base = {"ref": live.hline(0.0, panel=0, color="#999999", width=0.8, dash=live.DASHED),
                "zero": live.hline(0.0, panel=1, color="#999999", width=0.8)}
        panels = [
            live.panel((0.0, 0.0, 0.48, 1.0), title="end-tip error (from 6°)",
                       xlabel="time t (s)", ylabel="90° − end-tip angle (deg)",
                       xlim=(0.0, SLEW_DURATION_S), ylim=(-0.5, 6.0), legend="upper right"),
            live.panel((0.54, 0.0, 1.0, 1.0), title=f"strain at x₁ = {x1_cm:.3g} cm",
                       xlabel="time t (s)", ylabel="strain (µε)", xlim=(0.0, SLEW_DURATION_S),
                       legend="upper right"),
        ]
        controls = [live.dropdown("case", "drive train", [(self.labels[c], c) for c in CASES],
                                  "none")]
        self.widget = live.LiveFigure(panels, controls, self._on_change, base_series=base,
                                      width=860, height=330)

    def _on_change(self, values: dict) -> dict:
        return self.update(values["case"])

    def update(self, case: str) -> dict:
        """Show one drive-train case.

        Parameters
        ----------
        case : str
            One of :data:`beamlab.pzt_paper.CASES`.

        Returns
        -------
        dict
            The figure's changes (an unknown case: only a status message).
        """
        if case not in self._changes:
            return {"status": f"unknown drive-train case {case!r}; choose one of {CASES}"}
        return self._changes[case]

    def _build(self, case: str) -> dict:
        v = self.views[case]
        s = v.summary
        return {
            "series": {
                "tip_without": live.line(v.t, self.slew_deg - v.tip_deg[False],
                                         color=_WITHOUT, dash=live.DASHED, z=3,
                                         label="without PZTs"),
                "tip_with": live.line(v.t, self.slew_deg - v.tip_deg[True], color=_WITH,
                                      width=2.0, label="with PZTs"),
                "strain_without": live.line(v.t, v.strain_ue[False], panel=1, color=_WITHOUT,
                                            dash=live.DASHED, z=3, label="without PZTs"),
                "strain_with": live.line(v.t, v.strain_ue[True], panel=1, color=_WITH,
                                         width=2.0, label="with PZTs"),
                "note": (live.text([0.5], [3.0], [self._stuck_text], size=10)
                         if not v.hub_moved else live.text([], [], [])),
            },
            "text": (f"{self.labels[case]}: end-tip angle at {SLEW_DURATION_S:g} s "
                     f"{s[False]['final_tip_deg']:.2f}° without, {s[True]['final_tip_deg']:.2f}° "
                     f"with PZTs; residual strain (rms, second half) "
                     f"{s[False]['residual_rms_ue']:.2f} µε without, "
                     f"{s[True]['residual_rms_ue']:.2f} µε with PZTs"),
            "status": self._saturation_text(v),
        }

    def _saturation_text(self, v: "SlewView") -> str:
        v_max = self.params.other["command_voltage_max"].value
        t = v.motor_limit_s
        if not v.hub_moved:
            return (f"motor saturated: at its ±{v_max:.0f} V limit for the whole "
                    f"{SLEW_DURATION_S:g} s, and {self._stuck_text}")
        if t > 0:
            return (f"motor saturated: the PD command exceeds ±{v_max:.0f} V for the first "
                    f"{t:.2f} s of the slew (clipped, as on the test bed)")
        return ""
