"""Chapter 9's exploration: small and large slews with the fibre's sine, the motor's
deadband and an amplifier limit (fibre report sec. 4.2, Figs 11–16).

Every slider position is simulated once, in the constructor, as one batch
(:func:`beamlab.fibre_report.slew_grid`: 15 slew sizes × 9 deadbands × 3 amplifier limits ×
open/closed loop, about 1 s); a slider move only looks the result up
(:func:`beamlab.fibre_report.slew_view_data`), so it costs the kernel well under a
millisecond. The grids, the gains and the sensor's constants are the design module's.
"""
from __future__ import annotations

import math

import numpy as np

from .. import live
from ..fibre import linear_range
from ..fibre_report import (DEADBAND_V, DURATION_S, FRINGE_ELONGATION_M, LINEAR_RANGE_ERROR,
                            RINGING_FROM_S, SATURATION_V, SLEW_DEG, slew_grid, slew_view_data)
from ..params import Testbed, testbed

__all__ = ["SlewExplorer", "DEFAULT_SLEW_DEG", "DEFAULT_SATURATION"]

#: The slew the explorer opens on [deg]: large enough that the illustrative amplifier limit
#: clips the command (k_p × 10° ≈ 20 V against ±3 V), small enough that the fibre loop still
#: helps.
DEFAULT_SLEW_DEG = 10.0
#: The amplifier limit the explorer opens with (the toggle's value; the report prints none).
DEFAULT_SATURATION = "3"

_GREY, _BLUE, _LIMIT = "#7f7f7f", "#1f5fa8", "#b3261e"
#: Settings whose figure update the explorer keeps (of the 405 on the grid).
_SHOWN_MAX = 64


class SlewExplorer:
    """Chapter 9: slew size, deadband and amplifier limit; fibre signal, tip position and the
    closed loop's motor voltage.

    "Open loop" is the report's word for the position and velocity loops alone; "closed loop"
    adds the fibre loop k G(s) with the recorded gains. The explorer opens on
    :data:`DEFAULT_SLEW_DEG` with the :data:`DEFAULT_SATURATION` amplifier limit, where the
    limit clips the command (the third panel shows it); the status line says whenever it does.
    ``display(explorer.widget)``.

    Parameters
    ----------
    params : Testbed, optional
        The testbed; ``beamlab.testbed("vt_fiber1989")`` by default.
    """

    def __init__(self, params: Testbed | None = None):
        self.params = testbed("vt_fiber1989") if params is None else params
        grid = slew_grid(self.params)
        x5 = linear_range(LINEAR_RANGE_ERROR)
        self._x5 = x5
        # The time axis every curve shares, formatted once and sent once a message (the
        # curves hold the same list: beamlab.live.packed_series packs it once).
        self._t_s = grid.t_s
        self._t = live.line(grid.t_s, grid.t_s)["x"]
        # Setting → (figure update, view): a setting shown before costs nothing again.
        self._shown = live.RecentSettings(max_size=_SHOWN_MAX)
        base = {
            "bounds": live.hline([-1.0, 1.0], panel=0, color="#999999", dash=live.DOTTED),
            "zero": live.hline(0.0, panel=0, color="#cccccc", width=0.8),
            "linear": live.hspan(-np.sin(x5), np.sin(x5), panel=0, color="#2e8b57",
                                 alpha=0.10, label=f"{100 * LINEAR_RANGE_ERROR:g} % linear range"),
            "v_zero": live.hline(0.0, panel=2, color="#cccccc", width=0.8),
        }
        panels = [
            live.panel((0.0, 0.0, 0.32, 1.0), title="fibre signal (eq. 12)", xlabel="time (s)",
                       ylabel="I_f / (I_p/2)", xlim=(0, DURATION_S), ylim=(-1.15, 1.15),
                       legend="lower right"),
            live.panel((0.36, 0.0, 0.66, 1.0), title="tip position", xlabel="time (s)",
                       ylabel="tip (mm)", xlim=(0, DURATION_S), legend="lower right"),
            live.panel((0.71, 0.0, 1.0, 1.0), title="motor voltage, closed loop",
                       xlabel="time (s)", ylabel="voltage (V)", xlim=(0, DURATION_S),
                       legend="upper right"),
        ]
        controls = [
            live.slider("slew", "slew", float(SLEW_DEG[0]), float(SLEW_DEG[-1]),
                        DEFAULT_SLEW_DEG, step=float(SLEW_DEG[1] - SLEW_DEG[0]), unit="deg",
                        digits=3),
            live.slider("deadband", "deadband", float(DEADBAND_V[0]), float(DEADBAND_V[-1]),
                        float(DEADBAND_V[0]), step=float(DEADBAND_V[1] - DEADBAND_V[0]),
                        unit="V", digits=2),
            live.toggle("saturation", "amplifier limit (illustrative)",
                        [("none" if math.isinf(v) else f"±{v:g} V",
                          "none" if math.isinf(v) else f"{v:g}") for v in SATURATION_V],
                        DEFAULT_SATURATION),
        ]
        self.widget = live.LiveFigure(panels, controls, self._on_change, base_series=base,
                                      width=980, height=340)

    def _on_change(self, values: dict) -> dict:
        sat = math.inf if values["saturation"] == "none" else float(values["saturation"])
        return self.update(values["slew"], values["deadband"], sat)

    def update(self, slew_deg: float, deadband_v: float, saturation_v: float = math.inf) -> dict:
        """Show the slew of ``slew_deg`` [deg] with a deadband of ``deadband_v`` [V] and an
        amplifier limit ``saturation_v`` [V] (inf: none).

        Parameters
        ----------
        slew_deg : float
            The slew [deg], snapped to the grid.
        deadband_v : float
            The deadband [V], snapped to the grid.
        saturation_v : float
            An amplifier limit of the grid [V] (inf: none).

        Returns
        -------
        dict
            The figure's update (series, titles, text, status) for
            ``beamlab.live.LiveFigure``; the status says when the amplifier limit clips the
            command.
        """
        s = float(SLEW_DEG[int(np.argmin(np.abs(SLEW_DEG - slew_deg)))])
        d = float(DEADBAND_V[int(np.argmin(np.abs(DEADBAND_V - deadband_v)))])
        key = (s, d, float(saturation_v))
        known = self._shown.get(key)
        if known is not None:
            out, self.view = known
            return dict(out)
        v = slew_view_data(self.params, s, d, saturation_v)
        out = self._update(v, s, d, saturation_v)
        self.view = v
        self._shown.put(key, (dict(out), v))
        return out

    def _line(self, t_s, y, **style) -> dict:
        """``live.line(t_s, y, **style)``, with the shared time axis when it is the grid's."""
        if t_s is not self._t_s:
            return live.line(t_s, y, **style)
        return live.with_y({**live.line([], [], **style), "x": self._t}, y)

    def _update(self, v, s: float, d: float, saturation_v: float) -> dict:
        ring_o, ring_c = v.ringing_m()
        peak = v.peak_phase_rad
        x5 = self._x5
        where = (f"inside the {100 * LINEAR_RANGE_ERROR:g} % linear range" if peak <= x5 else
                 "beyond the linear range" if peak <= np.pi / 2 else
                 "past the fringe's turning point: the signal folds back")
        first_v = float(abs(v.command_closed_v[0]))       # k_p × slew, the first command
        peak_o, peak_c = v.peak_command_v
        clip_o, clip_c = v.clipped_s
        limited = math.isfinite(saturation_v)
        if not limited:
            amp = (f"no amplifier limit: the command peaks at {peak_c:.2f} V (the report "
                   "prints no amplifier range; choose a limit to see it clip)")
            status = ""
        elif clip_c > 0 or clip_o > 0:
            amp = f"amplifier limit ±{saturation_v:g} V"
            status = (f"amplifier saturated: the ±{saturation_v:g} V limit clips the command "
                      f"(up to {peak_c:.2f} V) for {clip_c:.2f} s closed loop, "
                      f"{clip_o:.2f} s open loop")
        else:
            amp = (f"amplifier limit ±{saturation_v:g} V, not reached: the command peaks at "
                   f"{peak_c:.2f} V, so the limit does nothing at this slew")
            status = ""
        stuck = first_v <= d
        lim_y = [-saturation_v, saturation_v] if limited else []
        return {
            "series": {
                "fib_open": self._line(v.t_s, v.fibre_open, color=_GREY, width=1.4,
                                       dash=live.DASHED, label="open loop (pot + tach)"),
                "fib_closed": self._line(v.t_s, v.fibre_closed, color=_BLUE, width=1.8,
                                         label="closed loop (+ fibre)"),
                "tip_open": self._line(v.t_s, 1e3 * v.tip_open_m, panel=1, color=_GREY,
                                       width=1.4, dash=live.DASHED, label="open loop"),
                "tip_closed": self._line(v.t_s, 1e3 * v.tip_closed_m, panel=1,
                                         color=_BLUE, width=1.8, label="closed loop"),
                "target": live.hline(1e3 * v.tip_target_m, panel=1, color="#222222",
                                     dash=live.DOTTED, nolimits=False, label="rigid target"),
                "command": self._line(v.t_s, v.command_closed_v, panel=2, color=_GREY,
                                      width=1.2, dash=live.DASHED,
                                      label="command (before limit)"),
                "motor": self._line(v.t_s, v.motor_closed_v, panel=2, color=_BLUE, width=1.8,
                                    label="motor voltage"),
                "limit": live.hline(lim_y, panel=2, color=_LIMIT, width=1.2, dash=live.DOTTED,
                                    label=f"limit ±{saturation_v:g} V" if limited else None),
            },
            "titles": {0: f"fibre signal, {s:g}° slew (peak ΔΓ = {peak:.2f} rad)",
                       2: "motor voltage, closed loop" + (f" (limit ±{saturation_v:g} V)"
                                                          if limited else "")},
            "status": status,
            "text": (f"{s:g}° slew, deadband {d:g} V, {amp}"
                     + (f"; the first command k_p × {s:g}° = {first_v:.2f} V is inside the "
                        f"{d:g} V deadband: the motor never moves" if stuck else "")
                     + f". Peak fibre phase {peak:.2f} rad, {where}; "
                     f"tip ringing after {RINGING_FROM_S:g} s ±{1e3 * ring_o:.2f} mm open, "
                     f"±{1e3 * ring_c:.2f} mm closed. Fibre constant α = "
                     f"2π/{1e6 * FRINGE_ELONGATION_M:.0f} µm (illustrative, not printed)."),
        }
