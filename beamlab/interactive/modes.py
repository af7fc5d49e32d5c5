"""Chapter 2's exploration: the hub inertia from pinned-free to clamped-free."""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .. import figures, live
from ..beam import hub_inertia_sweep, modes
from ..params import Testbed

__all__ = ["HUB_INERTIA_RANGE", "HUB_INERTIA_STEP_DECADES", "hub_inertia_slider_range",
           "HubInertiaView", "hub_inertia_view_data", "HubInertiaExplorer"]


#: The hub-inertia slider's nominal range [kg·m²]: 1e-6 behaves as pinned-free (I_h = 0) and
#: 1e3 as clamped-free (I_h → ∞) for the thesis beam to better than 0.1 % in the first four
#: modes (the slider's ends are snapped to its grid, :func:`hub_inertia_slider_range`).
HUB_INERTIA_RANGE = (1e-6, 1e3)
#: The slider's step [decades]: a fifteenth of a doubling, so that the testbed's hub, twice
#: and half of it (Exercise 2.2) lie exactly on the slider's grid.
HUB_INERTIA_STEP_DECADES = math.log10(2.0) / 15


def hub_inertia_slider_range(hub_inertia: float) -> tuple[float, float]:
    """The slider's ends [kg·m²]: :data:`HUB_INERTIA_RANGE` snapped to a whole number of steps
    from ``hub_inertia``, so that it, 2× and ½× it are positions of the slider.

    Parameters
    ----------
    hub_inertia : float
        The testbed's hub inertia [kg·m²], inside :data:`HUB_INERTIA_RANGE`.

    Returns
    -------
    (float, float)
        The slider's minimum and maximum [kg·m²].

    Raises
    ------
    ValueError
        If ``hub_inertia`` is not a number inside :data:`HUB_INERTIA_RANGE`.
    """
    lo, hi = HUB_INERTIA_RANGE
    if not (isinstance(hub_inertia, (int, float, np.floating)) and lo < hub_inertia < hi):
        raise ValueError(f"hub_inertia = {hub_inertia!r} kg m²: must lie between {lo:g} and "
                         f"{hi:g} kg m²")
    s = HUB_INERTIA_STEP_DECADES
    down = round(math.log10(hub_inertia / lo) / s)
    up = round(math.log10(hi / hub_inertia) / s)
    return hub_inertia * 10 ** (-down * s), hub_inertia * 10 ** (up * s)


@dataclass(frozen=True)
class HubInertiaView:
    """What the chapter-2 explorer shows for one hub inertia and one mode (tip-normalised)."""

    x: np.ndarray
    shape: np.ndarray            # φ_mode(x) at this hub inertia, φ(L) = 1
    pinned_shape: np.ndarray     # the I_h = 0 limit
    clamped_shape: np.ndarray    # the I_h → ∞ limit
    freq_hz: float
    pinned_hz: float
    clamped_hz: float
    hub_inertia: float
    mode: int


@lru_cache(maxsize=16)
def _limit_shapes(params: Testbed, n: int, n_points: int):
    x = np.linspace(0.0, params.length, n_points)
    pinned = modes(params.replace(hub_inertia=0.0), n, "unit_tip")
    # Clamped-free: a hub inertia so large that I_h k³/μ ≫ 1 for every mode shown.
    clamped = modes(params.replace(hub_inertia=1e12 * params.beam_inertia), n, "unit_tip")
    return x, pinned.shape(x), clamped.shape(x), pinned.freq_hz, clamped.freq_hz


def hub_inertia_view_data(params: Testbed, hub_inertia: float, mode: int, *, n_modes: int = 4,
                          n_points: int = 201) -> HubInertiaView:
    """Compute the chapter-2 view: mode ``mode``'s shape and frequency at ``hub_inertia``.

    The modes of eqs 3.3–3.8 (:func:`beamlab.modes`, tip-normalised) at this hub inertia,
    beside the pinned-free (I_h = 0) and clamped-free (I_h → ∞) limits.

    Parameters
    ----------
    params : Testbed
        The beam; its own hub inertia is replaced.
    hub_inertia : float
        I_h [kg·m²].
    mode : int
        The flexible mode shown, 1 … ``n_modes``.
    n_modes : int
        Flexible modes computed.
    n_points : int
        Points along the beam.

    Returns
    -------
    HubInertiaView
        The shapes along x [m] (φ(L) = 1) and the frequencies [Hz] at this hub and its
        limits.

    Raises
    ------
    ValueError
        If ``mode`` is not between 1 and ``n_modes``.
    """
    if not 1 <= mode <= n_modes:
        raise ValueError(f"mode = {mode!r}: choose a flexible mode from 1 to {n_modes}")
    x, pinned, clamped, pinned_hz, clamped_hz = _limit_shapes(params, n_modes, n_points)
    m = modes(params.replace(hub_inertia=float(hub_inertia)), n_modes, "unit_tip")
    return HubInertiaView(x=x, shape=m.shape(x)[mode], pinned_shape=pinned[mode],
                          clamped_shape=clamped[mode], freq_hz=float(m.freq_hz[mode]),
                          pinned_hz=float(pinned_hz[mode]), clamped_hz=float(clamped_hz[mode]),
                          hub_inertia=float(hub_inertia), mode=mode)


class HubInertiaExplorer:
    """Chapter 2: a log-scale hub-inertia slider and a mode selector.

    Left: the selected mode's shape (tip-normalised) with the pinned-free (dotted) and
    clamped-free (dashed) shapes. Right: the first four frequencies against hub inertia, each
    labelled with its mode at the left end, between its pinned-free (dotted) and clamped-free
    (dashed) limits, the current value marked. The hub-inertia slider's grid holds the
    testbed's value, twice and half of it (:func:`hub_inertia_slider_range`). Use ``display(explorer.widget)``; :meth:`update` is what the controls call.
    """

    def __init__(self, params: Testbed, *, n_modes: int = 4):
        self.params, self.n_modes = params, n_modes
        lo, hi = self.slider_range = hub_inertia_slider_range(params.hub_inertia)
        self.sweep = hub_inertia_sweep(params, np.logspace(np.log10(lo), np.log10(hi), 181),
                                       n=n_modes)
        base = {"zero": live.hline(0.0, panel=0, color="#999999", width=0.8)}
        for i in range(1, n_modes + 1):
            colour = figures.MODE_COLOURS[i]
            base[f"f{i}"] = live.line(self.sweep.hub_inertia, self.sweep.freq_hz[:, i - 1],
                                      panel=1, color=colour, label=f"mode {i}")
            base[f"pinned{i}"] = live.hline(self.sweep.pinned_hz[i - 1], panel=1, color=colour,
                                            dash=live.DOTTED, nolimits=False)
            base[f"clamped{i}"] = live.hline(self.sweep.clamped_hz[i - 1], panel=1,
                                             color=colour, dash=live.DASHED, nolimits=False)
            # A direct label above each curve's left (pinned-free) end.
            base[f"label{i}"] = live.text(lo, self.sweep.freq_hz[0, i - 1], f"mode {i}",
                                          panel=1, color=colour, size=11, dx=6, dy=-9)
        panels = [
            live.panel((0.0, 0.0, 0.5, 1.0), xlabel="distance from the hub x (m)",
                       ylabel="φᵢ(x) / φᵢ(L)", xlim=(0.0, params.length), ylim=(-1.6, 1.6),
                       legend="lower left"),
            live.panel((0.5, 0.0, 1.0, 1.0),
                       title="modes 1–4 (dotted: pinned-free, dashed: clamped-free)",
                       xlabel="hub inertia Iₕ (kg m²)", ylabel="natural frequency (Hz)",
                       xscale="log", yscale="log", xlim=(lo, hi), legend="none"),
        ]
        controls = [
            live.logslider("hub_inertia", "hub inertia", lo, hi, params.hub_inertia,
                           step_decades=HUB_INERTIA_STEP_DECADES, unit="kg m²"),
            live.toggle("mode", "mode", [(str(i), i) for i in range(1, n_modes + 1)], 1),
        ]
        self.widget = live.LiveFigure(panels, controls, self._on_change, base_series=base,
                                      width=840, height=340)

    def _on_change(self, values: dict) -> dict:
        return self.update(values["hub_inertia"], values["mode"])

    def update(self, hub_inertia: float, mode: int) -> dict:
        """Show ``mode`` at ``hub_inertia`` [kg·m²]; returns the figure's changes.

        Parameters
        ----------
        hub_inertia : float
            I_h [kg·m²].
        mode : int
            The flexible mode shown, 1 … ``n_modes``.

        Returns
        -------
        dict
            The :class:`beamlab.live.LiveFigure` update: ``series``, ``titles``, ``text``.
        """
        view = hub_inertia_view_data(self.params, hub_inertia, mode, n_modes=self.n_modes)
        self.view = view
        colour = figures.MODE_COLOURS[mode]
        # As I_h grows the frequency falls from its pinned-free to its clamped-free value.
        where = (view.pinned_hz - view.freq_hz) / (view.pinned_hz - view.clamped_hz)
        return {
            "series": {
                "pinned": live.line(view.x, view.pinned_shape, color="#595959",
                                    dash=live.DOTTED, label="pinned-free limit"),
                "clamped": live.line(view.x, view.clamped_shape, color="#595959",
                                     dash=live.DASHED, label="clamped-free limit"),
                "shape": live.line(view.x, view.shape, color=colour, width=2.4,
                                   label="this hub inertia"),
                "marker": live.vline(hub_inertia, panel=1, color="#333333"),
                "point": live.scatter([hub_inertia], [view.freq_hz], panel=1, color="#1a1a1a",
                                      size=5, z=5),
            },
            "titles": {0: f"mode {mode}: {_hz(view.freq_hz)} (pinned-free "
                          f"{_hz(view.pinned_hz)}, clamped-free {_hz(view.clamped_hz)})"},
            "text": (f"I<sub>h</sub> = {hub_inertia:#.3g} kg m², I<sub>h</sub>/(μL³/3) = "
                     f"{hub_inertia / self.params.beam_inertia:#.3g}: mode {mode} at "
                     f"{_hz(view.freq_hz)}, {where:.0%} of the way from its pinned-free "
                     "frequency (I<sub>h</sub> = 0) down to its clamped-free one "
                     "(I<sub>h</sub> → ∞)"),
        }


def _hz(f: float) -> str:
    """A frequency to 3 significant figures, in a steady format ("2.83 Hz", "61.0 Hz")."""
    return f"{f:#.3g} Hz" if f < 100 else f"{f:.0f} Hz"
