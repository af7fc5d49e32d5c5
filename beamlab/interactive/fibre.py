"""Chapter 9's exploration: small and large slews with the fibre's sine and the motor's
deadband (fibre report sec. 4.2, Figs 11–16).

Every slider position is simulated once, in the constructor, as one batch
(:func:`beamlab.fibre.simulate_slews`: 15 slew sizes × 9 deadbands × 3 amplifier limits ×
open/closed loop, about 1 s); a slider move only looks the result up, so it costs the kernel well under a millisecond.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import live
from ..fibre import ILLUSTRATIVE_FRINGE_ELONGATION_M, linear_range, simulate_slews
from ..params import Testbed, testbed
from ..phase_compensation import report_compensator, report_gains

__all__ = ["SLEW_DEG", "DEADBAND_V", "SATURATION_V", "DURATION_S", "SlewView", "slew_grid", "slew_view_data",
           "SlewExplorer"]

#: The slew slider's positions [deg] and the deadband slider's [V] (the report's 2.0 V among them).
SLEW_DEG = np.round(np.arange(1.0, 15.0 + 1e-9, 1.0), 6)
DEADBAND_V = np.round(np.arange(0.0, 4.0 + 1e-9, 0.5), 6)
#: Amplifier limits [V] offered (the report does not print its level: illustrative choices;
#: inf = no saturation).
SATURATION_V = (math.inf, 5.0, 3.0)
#: Simulated time [s], kept every 20 ms (stepped at 1 ms).
DURATION_S = 8.0


@dataclass(frozen=True, eq=False)
class SlewView:
    """Open and closed loop for one slew and one deadband: fibre signal I_f/(I_p/2), the
    fibre phase ΔΓ [rad], the tip position [m]."""

    slew_deg: float
    deadband_v: float
    saturation_v: float
    t_s: np.ndarray
    fibre_open: np.ndarray
    fibre_closed: np.ndarray
    phase_open: np.ndarray
    phase_closed: np.ndarray
    tip_open_m: np.ndarray
    tip_closed_m: np.ndarray
    tip_target_m: float

    @property
    def peak_phase_rad(self) -> float:
        return float(max(np.abs(self.phase_open).max(), np.abs(self.phase_closed).max()))

    def ringing_m(self, t_from_s: float = 4.0) -> tuple[float, float]:
        """Half the peak-to-peak tip motion from ``t_from_s`` on, open and closed [m]."""
        late = self.t_s >= t_from_s
        return (float(np.ptp(self.tip_open_m[late]) / 2),
                float(np.ptp(self.tip_closed_m[late]) / 2))


_GRIDS: dict = {}


def slew_grid(params: Testbed):
    """Every slider position simulated at once (cached per testbed): axes slew × open/closed ×
    deadband × saturation, flattened in that order."""
    if params not in _GRIDS:
        kp, kv, k = report_gains(params)
        _GRIDS[params] = simulate_slews(
            params, np.radians(SLEW_DEG)[:, None, None, None], kp_v_rad=kp, kv_v_s_rad=kv,
            loop_gain=k, compensator=report_compensator(), closed=np.array([False, True])[None, :, None, None],
            deadband_v=DEADBAND_V[None, None, :, None],
            saturation_v=np.array(SATURATION_V)[None, None, None, :],
            duration_s=DURATION_S, dt_s=1e-3, record_every=20)
    return _GRIDS[params]


def _index(grid, value: float, name: str, unit: str) -> int:
    grid = np.asarray(grid, dtype=float)
    i = int(np.argmin(np.abs(grid - value))) if math.isfinite(value) else \
        int(np.nonzero(~np.isfinite(grid))[0][0]) if np.any(~np.isfinite(grid)) else -1
    if i < 0 or not (grid[i] == value or abs(grid[i] - value) <= 1e-6):
        raise ValueError(f"{name} = {value!r} {unit}: not on the explorer's grid "
                         f"{', '.join(f'{g:g}' for g in grid[:4])}, …")
    return i


def slew_view_data(params: Testbed, slew_deg: float, deadband_v: float,
                   saturation_v: float = math.inf) -> SlewView:
    """The open- and closed-loop slews of one slider position (looked up in the batch)."""
    r = slew_grid(params)
    i = _index(SLEW_DEG, slew_deg, "slew_deg", "deg")
    j = _index(DEADBAND_V, deadband_v, "deadband_v", "V")
    m = _index(SATURATION_V, saturation_v, "saturation_v", "V")
    n_db, n_sat = DEADBAND_V.size, len(SATURATION_V)
    o = ((i * 2 + 0) * n_db + j) * n_sat + m
    c = ((i * 2 + 1) * n_db + j) * n_sat + m
    return SlewView(float(SLEW_DEG[i]), float(DEADBAND_V[j]), float(SATURATION_V[m]), r.t_s,
                    r.fibre[o], r.fibre[c], r.fibre_linear[o], r.fibre_linear[c], r.tip_m[o],
                    r.tip_m[c], float(params.length * np.radians(SLEW_DEG[i])))


class SlewExplorer:
    """Chapter 9: slew size and deadband; fibre signal and tip position, open and closed loop.

    "Open loop" is the report's word for the position and velocity loops alone; "closed loop"
    adds the fibre loop k G(s) with the recorded gains. ``display(explorer.widget)``.
    """

    def __init__(self, params: Testbed | None = None):
        self.params = testbed("vt_fiber1989") if params is None else params
        slew_grid(self.params)
        x5 = linear_range(0.05)
        base = {
            "bounds": live.hline([-1.0, 1.0], panel=0, color="#999999", dash=live.DOTTED),
            "zero": live.hline(0.0, panel=0, color="#cccccc", width=0.8),
            "linear": live.hspan(-np.sin(x5), np.sin(x5), panel=0, color="#2e8b57",
                                 alpha=0.10, label="5 % linear range"),
        }
        panels = [
            live.panel((0.0, 0.0, 0.5, 1.0), title="fibre signal (eq. 12)", xlabel="time (s)",
                       ylabel="I_f / (I_p/2)", xlim=(0, DURATION_S), ylim=(-1.15, 1.15),
                       legend="lower right"),
            live.panel((0.5, 0.0, 1.0, 1.0), title="tip position", xlabel="time (s)",
                       ylabel="tip (mm)", xlim=(0, DURATION_S), legend="lower right"),
        ]
        controls = [
            live.slider("slew", "slew", float(SLEW_DEG[0]), float(SLEW_DEG[-1]), 1.0,
                        step=1.0, unit="deg", digits=3),
            live.slider("deadband", "deadband", 0.0, float(DEADBAND_V[-1]), 0.0,
                        step=0.5, unit="V", digits=2),
            live.toggle("saturation", "amplifier limit (illustrative)",
                        [("none", "none"), ("5 V", "5"), ("3 V", "3")], "none"),
        ]
        self.widget = live.LiveFigure(panels, controls, self._on_change, base_series=base,
                                      width=860, height=340)

    def _on_change(self, values: dict) -> dict:
        sat = math.inf if values["saturation"] == "none" else float(values["saturation"])
        return self.update(values["slew"], values["deadband"], sat)

    def update(self, slew_deg: float, deadband_v: float, saturation_v: float = math.inf) -> dict:
        """Show the slew of ``slew_deg`` [deg] with a deadband of ``deadband_v`` [V] and an
        amplifier limit ``saturation_v`` [V] (inf: none)."""
        s = float(SLEW_DEG[int(np.argmin(np.abs(SLEW_DEG - slew_deg)))])
        d = float(DEADBAND_V[int(np.argmin(np.abs(DEADBAND_V - deadband_v)))])
        v = slew_view_data(self.params, s, d, saturation_v)
        self.view = v
        ring_o, ring_c = v.ringing_m()
        peak = v.peak_phase_rad
        x5 = linear_range(0.05)
        where = ("inside the 5 % linear range" if peak <= x5 else
                 "beyond the linear range" if peak <= np.pi / 2 else
                 "past the fringe's turning point: the signal folds back")
        return {
            "series": {
                "fib_open": live.line(v.t_s, v.fibre_open, color="#7f7f7f", width=1.4,
                                      label="open loop (pot + tach)"),
                "fib_closed": live.line(v.t_s, v.fibre_closed, color="#1f5fa8", width=1.8,
                                        label="closed loop (+ fibre)"),
                "tip_open": live.line(v.t_s, 1e3 * v.tip_open_m, panel=1, color="#7f7f7f",
                                      width=1.4, label="open loop"),
                "tip_closed": live.line(v.t_s, 1e3 * v.tip_closed_m, panel=1,
                                        color="#1f5fa8", width=1.8, label="closed loop"),
                "target": live.hline(1e3 * v.tip_target_m, panel=1, color="#222222",
                                     dash=live.DASHED, nolimits=False),
            },
            "titles": {0: f"fibre signal, {s:g}° slew (peak ΔΓ = {peak:.2f} rad)"},
            "text": (f"{s:g}° slew, deadband {d:g} V, "
                     + ("no amplifier limit" if not math.isfinite(saturation_v)
                        else f"amplifier limit ±{saturation_v:g} V") + f": peak fibre phase {peak:.2f} rad, {where}; "
                     f"tip ringing after 4 s ±{1e3 * ring_o:.2f} mm open, ±{1e3 * ring_c:.2f} mm "
                     f"closed. Fibre constant α = 2π/{1e6 * ILLUSTRATIVE_FRINGE_ELONGATION_M:.0f} µm "
                     "(illustrative, not printed)."),
        }
