"""Chapter 7's exploration: how each observer distorts the synthesized SPR output (§4.6).

The design model holds the rigid body and k_1 = 3 flexible modes (the thesis's four-mode
model); the "true" plant adds k_2 = 0–4 unmodelled modes. Each observer rebuilds the state of
the design model from the hub angle and strain gauge #0, the PD law of Table 4.1 runs on the
estimate, and the coupled SPR row of Table 4.3 forms the synthesized output (eq. 4.48).

The thesis prints neither its observer poles nor its noise intensities (§5.2: "designed
through trial and error"), so both are the student's here (the computations, shared with the
checks of ``beamlab.exercises.ch07``, are in :mod:`beamlab.thesis`):

* pole placement and reduced order: observer poles in pairs of damping ratio
  :data:`beamlab.thesis.OBSERVER_ZETA` at ``speed`` × the design modes' natural frequencies
  (measured, Table 4.2); the full-order observer's extra rigid-body pair sits at ``speed`` ×
  :data:`beamlab.thesis.RIGID_REFERENCE_HZ`, since the rigid mode has no natural frequency of
  its own;
* LQE: process noise of unit intensity on the command and ``noise_ratio`` on each sensor.

The slider asks for the fast pole placement by name (:data:`beamlab.thesis.FAST_PLACE_MAXITER`,
≈ 8 ms a design against ≈ 130 ms for the accurate one that the exercise checks and the ledger
use): the same poles with a slightly different gain L (``tests/test_observers.py`` checks that
the verdicts agree).
"""
from __future__ import annotations

import numpy as np

from .. import live
from ..observers import OBSERVER_KINDS
from ..params import Testbed, testbed
from ..thesis import (DESIGN_FLEX, DISTORTION_BAND_HZ, FAST_PLACE_MAXITER, FREQ_HZ, NOISE_RANGE,
                      OBSERVER_ZETA, SPEED_RANGE, SPEED_STEP_DECADES, design_setup,
                      observer_view_data, thesis_observer)

__all__ = ["ObserverExplorer", "SPEED_MARKS", "speed_slider_grid", "NOISE_STEP_DECADES"]

#: The noise slider's step [decades].
NOISE_STEP_DECADES = 0.05
#: Speeds the speed slider must reach exactly [× the design modes' frequencies]: the stated
#: pole placement (1.5×) and Exercise 7.2's 2×.
SPEED_MARKS = (1.5, 2.0)


def speed_slider_grid(marks=SPEED_MARKS) -> tuple[float, float, float]:
    """The speed slider's (min, max, step): a log grid through both ``marks``, with a step
    near :data:`beamlab.thesis.SPEED_STEP_DECADES` and ends just outside
    :data:`beamlab.thesis.SPEED_RANGE`.

    A browser range input reaches ``log10(min) + k·step`` only; the step is the divisor of
    the decades between the marks nearest the thesis grid's, so both are grid points.

    Parameters
    ----------
    marks : (float, float)
        Two speeds the grid must contain, positive and different.

    Returns
    -------
    (float, float, float)
        ``min``, ``max`` and ``step`` [decades].

    Raises
    ------
    ValueError
        If the marks are not two different positive numbers.
    """
    lo_m, hi_m = sorted(float(m) for m in marks)
    if not 0 < lo_m < hi_m:
        raise ValueError(f"marks = {marks!r}: give two different positive speeds")
    span = np.log10(hi_m / lo_m)
    step = span / max(1, round(span / SPEED_STEP_DECADES))
    anchor = np.log10(lo_m)
    k_lo = np.ceil((anchor - np.log10(SPEED_RANGE[0])) / step - 1e-9)
    k_hi = np.ceil((np.log10(SPEED_RANGE[1]) - anchor) / step - 1e-9)
    return 10.0 ** (anchor - k_lo * step), 10.0 ** (anchor + k_hi * step), float(step)

_NAMES = {"place": "pole placement", "lqe": "LQE (Kalman)", "reduced": "reduced order"}


def _applies(kind: str) -> str:
    return ("the poles × slider does not apply to the LQE" if kind == "lqe" else
            "the noise-ratio slider applies to the LQE only")


#: Settings whose figure update the explorer keeps (a toggle pressed back costs nothing).
_SHOWN_MAX = 64


class ObserverExplorer:
    """Chapter 7: observer type, speed (or LQE noise ratio) and k_2; ideal vs actual Bode.

    Top: magnitude of r → ŷ_spr, ideal (eq. 4.53, dashed) and actual (eq. 4.62); bottom: the
    phase with the ±90° positive-real band shaded. The status line gives the closed-loop
    stability and the distortion in 0.5–20 Hz. ``display(explorer.widget)``.
    """

    def __init__(self, params: Testbed | None = None):
        self.params = testbed("hughes1992") if params is None else params
        lo, hi, step = speed_slider_grid()
        grid = 10 ** (np.log10(lo) + step * np.arange(round(np.log10(hi / lo) / step) + 1))
        for speed in grid:                # ≈ 0.6 s once, so that no slider move pays for place
            try:
                thesis_observer(self.params, "place", speed=float(speed),
                                place_maxiter=FAST_PLACE_MAXITER)
            except ValueError:
                pass
        for k2 in range(5):
            design_setup(self.params, k2)
        f = FREQ_HZ
        lo, hi = DISTORTION_BAND_HZ
        base = {"pr_band": live.hspan(-90.0, 90.0, panel=1, color="#2e8b57", alpha=0.10,
                                      label="±90° (positive real)"),
                "band_lo0": live.vline(lo, panel=0, color="#bbbbbb", dash=live.DOTTED),
                "band_hi0": live.vline(hi, panel=0, color="#bbbbbb", dash=live.DOTTED),
                "band_lo1": live.vline(lo, panel=1, color="#bbbbbb", dash=live.DOTTED),
                "band_hi1": live.vline(hi, panel=1, color="#bbbbbb", dash=live.DOTTED)}
        panels = [
            live.panel((0.0, 0.0, 1.0, 0.5), title="r → synthesized output: magnitude",
                       ylabel="|T(jω)| (dB)", xscale="log", xlim=(f[0], f[-1]),
                       legend="lower left"),
            live.panel((0.0, 0.5, 1.0, 1.0), xlabel="frequency (Hz)", ylabel="phase (deg)",
                       xscale="log", xlim=(f[0], f[-1]), ylim=(-360, 180),
                       yticks=[(v, str(v)) for v in (-360, -270, -180, -90, 0, 90, 180)],
                       legend="lower left"),
        ]
        controls = [
            live.toggle("kind", "observer", [(_NAMES[k], k) for k in OBSERVER_KINDS], "place"),
            live.logslider("speed", "poles ×", *speed_slider_grid()[:2], 1.5,
                           step_decades=speed_slider_grid()[2], unit="× mode freq."),
            live.logslider("noise", "LQE noise ratio", NOISE_RANGE[0], NOISE_RANGE[1], 1e-4,
                           step_decades=NOISE_STEP_DECADES),
            live.slider("k2", "unmodelled modes k₂", 0, 4, 2, step=1, digits=1),
        ]
        self._last_key, self._last_out = None, None
        self._shown = live.RecentSettings(max_size=_SHOWN_MAX)   # setting -> (update, view)
        self.widget = live.LiveFigure(panels, controls, self._on_change, base_series=base,
                                      width=840, height=460)

    def _on_change(self, values: dict) -> dict:
        kind, k2 = values["kind"], int(round(float(values["k2"])))
        # The LQE ignores the speed slider and the others the noise slider: the one that does
        # not apply is disabled, and moving it redraws nothing (and costs no kernel time).
        disabled = {"noise": kind != "lqe", "speed": kind == "lqe"}
        key = (kind, k2, values["noise"] if kind == "lqe" else values["speed"])
        if key == getattr(self, "_last_key", None) and self._last_out is not None:
            return {"text": self._last_out["text"], "status": self._last_out["status"],
                    "disabled": disabled}
        self._last_key = key
        known = self._shown.get(key)
        if known is None:              # a setting seen before is redrawn from memory
            out = self.update(kind, speed=values["speed"], noise_ratio=values["noise"], k2=k2)
            known = (out, self.view)
            self._shown.put(key, known)
        self._last_out, self.view = known
        return {**self._last_out, "disabled": disabled}

    def update(self, kind: str, *, speed: float, noise_ratio: float, k2) -> dict:
        """The figure's data for one observer (fast placement), as ``LiveFigure`` draws it.

        Parameters
        ----------
        kind : {"place", "lqe", "reduced"}
        speed : float, keyword-only
            Observer speed [× the design modes' frequencies] (place, reduced).
        noise_ratio : float, keyword-only
            LQE sensor-to-process noise ratio [1].
        k2 : int or float, keyword-only
            Unmodelled modes (the slider's value, rounded).

        Returns
        -------
        dict
            ``{"series", "titles", "text", "status"}``; a design that cannot be built gives
            empty series and the reason in ``status``.
        """
        k2 = int(round(float(k2)))
        try:
            v = observer_view_data(self.params, kind, speed=speed, noise_ratio=noise_ratio,
                                   k2=k2, place_maxiter=FAST_PLACE_MAXITER)
        except ValueError as err:          # e.g. a pole placement the design cannot reach
            self.view = None
            return {"series": {}, "status": f"no observer for this choice: {err}",
                    "text": _applies(kind)}
        self.view = v
        colour = "#1f5fa8" if v.stable else "#c0392b"
        setting = (f"sensor/process noise ratio {noise_ratio:.3g}" if kind == "lqe"
                   else f"poles at {speed:.3g} × the design modes' frequencies, ζ = "
                        f"{OBSERVER_ZETA}")
        if v.stable:
            status = ""         # the red banner is for trouble only; stability goes in the text
            note = ""
        else:
            status = (f"UNSTABLE closed loop: pole at Re s = {v.max_closed_loop_real:+.3g} "
                      "rad/s (spillover)")
            note = ("; unstable, so the red curve is eq. 4.62 on s = jω, not a measurable "
                    "response")
        return {
            "series": {
                "ideal_mag": live.line(v.freq_hz, v.ideal_mag_db, color="#222222",
                                       dash=live.DASHED, label="ideal (eq. 4.53)"),
                "actual_mag": live.line(v.freq_hz, v.actual_mag_db, color=colour, width=2.0,
                                        label=f"actual, k₂ = {k2} (eq. 4.62)"),
                "ideal_phase": live.line(v.freq_hz, v.ideal_phase_deg, panel=1,
                                         color="#222222", dash=live.DASHED, label="ideal"),
                "actual_phase": live.line(v.freq_hz, v.actual_phase_deg, panel=1,
                                          color=colour, width=2.0, label="actual"),
            },
            "titles": {0: f"{_NAMES[kind]}: r → synthesized output, k₁ = {DESIGN_FLEX}, k₂ = {k2}"},
            "text": (f"closed loop {'stable' if v.stable else 'UNSTABLE'} · max distortion "
                     f"0.5–20 Hz = {100 * v.distortion:.1f} % · {_NAMES[kind]}, {setting}; "
                     f"dotted: the 0.5–20 Hz band{note} · {_applies(kind)}"),
            "status": status,
        }
