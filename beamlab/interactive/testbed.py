"""Chapter 1's exploration: the beam's material, thickness and length (thesis §1.2, Table 1.1).

:func:`material_view_data` computes, for one material of Table 1.1 and one beam geometry, the
eq. 1.1 frequency bands of modes 1–4 (pinned-free to clamped-free), the frequencies with the
thesis's hub, the beam's mass and a gravity-sag proxy; :class:`MaterialExplorer` shows them
with a material dropdown, thickness/length sliders and a reset button, in a
:class:`beamlab.live.LiveFigure` drawn in the browser.

(The chapter's static block diagram of the testbed is
:func:`beamlab.plotting.testbed.testbed_diagram_plot`.)
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import figures, live
from .. import materials as mat
from ..params import Testbed

__all__ = ["TARGET_FREQ_HZ", "THICKNESS_RANGE_M", "LENGTH_RANGE_M", "FREQ_AXIS_HZ",
           "MaterialView", "material_view_data", "MaterialExplorer"]

#: The thesis's target for the fourth frequency, "close to 50 Hz" (§1.2) [Hz].
TARGET_FREQ_HZ = 50.0
#: Thickness slider range [m]: 0.4–10 mm, log scale (the thesis's 1/16 in on the grid).
THICKNESS_RANGE_M = (0.4e-3, 10.0e-3)
#: Length slider range [m].
LENGTH_RANGE_M = (0.5, 2.0)
#: The explorer's (fixed, log) frequency axis [Hz]: the whole slider range fits.
FREQ_AXIS_HZ = (0.02, 3000.0)

_THICKNESS_STEP = 0.01      # log10 step of the thickness slider
_LENGTH_STEP = 0.002        # m; 1.098 m lies on this grid


@dataclass(frozen=True)
class MaterialView:
    """What the chapter-1 explorer shows for one material and beam geometry (SI units)."""

    material: mat.Material
    thickness_m: float
    length_m: float
    depth_m: float
    hub_inertia: float          # kg m², kept from the thesis testbed
    pinned_hz: np.ndarray       # eq. 1.1, I_h = 0, modes 1..n
    clamped_hz: np.ndarray      # eq. 1.1, I_h → ∞
    hub_hz: np.ndarray          # eqs 3.7–3.8 with the hub inertia
    mass_kg: float
    beam_inertia: float         # μL³/3 about the hub axis, μ = ρA [kg m²]
    sag_m: float                # self-weight tip sag proxy (materials.self_weight_sag_m)

    @property
    def n_modes(self) -> int:
        return len(self.hub_hz)


def material_view_data(params: Testbed, material_key, thickness_m: float, length_m: float, *,
                       n_modes: int = 4) -> MaterialView:
    """Compute the chapter-1 view; ``ValueError`` (naming the parameter) for bad input.

    Parameters
    ----------
    params : Testbed
        The testbed whose depth and hub inertia are kept (the thesis's).
    material_key : str or Material
        A row of Table 1.1.
    thickness_m, length_m : float
        The beam's thickness in the bending direction and its length [m].
    n_modes : int
        Flexible modes shown.

    Returns
    -------
    MaterialView
        The eq. 1.1 bands and the hub frequencies [Hz], the mass [kg], the beam's inertia
        about the hub [kg·m²] and the sag proxy [m].
    """
    band = mat.frequency_band_hz(material_key, thickness_m, length_m, n_modes=n_modes)
    beam = mat.beam_testbed(material_key, thickness_m, length_m, params)
    hub_hz = mat.hub_frequencies_hz(material_key, thickness_m, length_m, base=params,
                                    n_modes=n_modes)
    return MaterialView(
        material=mat.material(material_key), thickness_m=float(thickness_m),
        length_m=float(length_m), depth_m=beam.depth, hub_inertia=beam.hub_inertia,
        pinned_hz=band.pinned_hz, clamped_hz=band.clamped_hz, hub_hz=hub_hz,
        mass_kg=mat.beam_mass_kg(material_key, thickness_m, length_m, beam.depth),
        beam_inertia=beam.beam_inertia,
        sag_m=mat.self_weight_sag_m(material_key, length_m, beam.depth))


#: The thesis beam's material (Table 1.1's first row).
THESIS_MATERIAL = "aluminium_6061"

_HALF = 0.26                # half-width of a band on the mode axis
_OUTLINE = 0.045            # the thesis beam's outline stands this much proud of a band
_RATIO_AXIS = (0.01, 300.0)  # the side panel's (log) axis: every slider position fits
_GRID = "#0000001f"         # live.js's grid colour, rgba(0,0,0,0.12) (drawn here as lines)
_INK = "#222222"
_THESIS_EDGE = "#404040"
_THESIS_DASH = [3, 2]
_TARGET_COLOUR = "#b3261e"
_NYQUIST_COLOUR = "#666666"
_BAR_COLOURS = ("#1f5fa8", "#d68910")        # mass, sag
_LABEL_PX = 10.5            # the size of the value labels [CSS px]
_CHAR_PX = 0.6 * _LABEL_PX  # a generous average width of one of their characters
_FREQ_TICKS = [(v, f"{v:g}") for v in (0.1, 1.0, 10.0, 100.0, 1000.0)]
#: A diamond's label closer than this to a horizontal line (the 50 Hz target, the Nyquist
#: frequency, a grid line) is moved off it, above or below [decades of the frequency axis;
#: about 8 px at the figure's 70 px per decade].
_LABEL_CLEARANCE_DEC = 0.11
_LABEL_SHIFT_PX = 9.0


class MaterialExplorer:
    """Chapter 1: a material dropdown, log-thickness / length sliders and a reset button.

    Left: for modes 1–4 the band between the clamped-free (bottom) and pinned-free (top)
    frequencies of eq. 1.1, with a diamond at the frequency the thesis hub gives, the thesis
    beam's bands outlined for comparison, the 50 Hz target of §1.2 and the Nyquist frequency
    of the 500 Hz loop. Right: the beam's mass and sag proxy relative to the thesis beam.
    Use ``display(explorer.widget)`` (a :class:`beamlab.live.LiveFigure`); :meth:`update` is
    what the controls call.
    """

    def __init__(self, params: Testbed, *, n_modes: int = 4):
        self.params, self.n_modes = params, n_modes
        self.reference = material_view_data(params, THESIS_MATERIAL, params.thickness,
                                            params.length, n_modes=n_modes)
        self.nyquist_hz = (params.sample_rate_hz or 500.0) / 2
        self.view: MaterialView | None = None
        ref, modes_ = self.reference, np.arange(1, n_modes + 1)

        # The mode axis has no grid (a vertical line would run through each band), so the
        # horizontal grid lines are drawn as series; the side panel likewise.
        base = {
            "grid": live.hline([v for v, _ in _FREQ_TICKS], color=_GRID, width=1.0, z=-5),
            "thesis_bands": _outline(live.rect(
                modes_ - _HALF - _OUTLINE, modes_ + _HALF + _OUTLINE, ref.clamped_hz,
                ref.pinned_hz, color="none", edge=_THESIS_EDGE, z=2)),
            "target": live.hline(TARGET_FREQ_HZ, color=_TARGET_COLOUR, width=1.2,
                                 dash=live.DASHED, z=0),
            "nyquist": live.hline(self.nyquist_hz, color=_NYQUIST_COLOUR, width=1.3,
                                  dash=live.DOTTED, z=0),
            "ratio_grid": live.vline([0.01, 0.1, 10.0, 100.0], panel=1, color=_GRID, width=1.0,
                                     z=-5),
            "thesis_ratio": live.vline(1.0, panel=1, color=_THESIS_EDGE, width=1.0,
                                       dash=_THESIS_DASH, z=0),
        }
        # The legend, for both panels, in a panel of its own with no axes (an empty box).
        legend = [
            live.rect([], [], [], [], panel=2, color="#8c8c8c", alpha=0.45,
                      label="eq. 1.1: clamped-free to pinned-free"),
            live.scatter([], [], panel=2, color=_INK, marker="D", size=4.5, markerfill="white",
                         label="with the thesis hub (eqs 3.7–3.8)"),
            live.line([], [], panel=2, color=_THESIS_EDGE, width=1.0, dash=_THESIS_DASH,
                      label=f"thesis beam: Al 6061, {params.thickness * 1e3:.2f} mm, "
                            f"{params.length:.3f} m"),
            live.line([], [], panel=2, color=_TARGET_COLOUR, width=1.2, dash=live.DASHED,
                      label=f"{TARGET_FREQ_HZ:.0f} Hz: §1.2's target for mode 4"),
            live.line([], [], panel=2, color=_NYQUIST_COLOUR, width=1.3, dash=live.DOTTED,
                      label=f"{self.nyquist_hz:.0f} Hz: Nyquist frequency of the "
                            f"{2 * self.nyquist_hz:.0f} Hz loop"),
        ]
        base.update({f"legend{i}": s for i, s in enumerate(legend)})

        width, height = 840, 420
        split = 0.6
        legend_top = 0.6
        ratio_margin = {"left": 82, "right": 16}
        #: pixels per decade on the side panel (to keep the value labels inside it)
        self._decade_px = (((1.0 - split) * width - ratio_margin["left"] - ratio_margin["right"])
                           / math.log10(_RATIO_AXIS[1] / _RATIO_AXIS[0]))
        panels = [
            live.panel((0.0, 0.0, split, 1.0), ylabel="natural frequency (Hz)",
                       yscale="log", ylim=FREQ_AXIS_HZ, yticks=_FREQ_TICKS,
                       xlim=(0.45, n_modes + 0.85),
                       xticks=[(i, f"mode {i}") for i in modes_], legend="none", grid=False,
                       margin={"bottom": 30}),
            live.panel((split, 0.0, 1.0, legend_top), title="mass and gravity sag",
                       xlabel="relative to the thesis beam", xscale="log", xlim=_RATIO_AXIS,
                       xticks=[(v, f"×{v:g}") for v in (0.01, 0.1, 1.0, 10.0, 100.0)],
                       ylim=(-0.6, 1.6), yticks=[(1.0, "beam mass"), (0.0, "sag proxy")],
                       legend="none", grid=False, margin=ratio_margin),
            # No axes: a box of zero size at the top left of its area, holding the legend.
            live.panel((split, legend_top, 1.0, 1.0), xlim=(0.0, 1.0), ylim=(0.0, 1.0),
                       xticks=[], yticks=[], legend="upper left", grid=False,
                       margin={"left": 22, "top": 4, "right": (1.0 - split) * width - 22,
                               "bottom": (1.0 - legend_top) * height - 4}),
        ]

        e0 = math.log10(params.thickness * 1e3)
        lo = e0 - _THICKNESS_STEP * round((e0 - math.log10(THICKNESS_RANGE_M[0] * 1e3))
                                          / _THICKNESS_STEP)
        hi = e0 + _THICKNESS_STEP * round((math.log10(THICKNESS_RANGE_M[1] * 1e3) - e0)
                                          / _THICKNESS_STEP)
        controls = [
            live.dropdown("material", "material",
                          [(mat.material(k).name, k) for k in mat.material_keys()],
                          THESIS_MATERIAL),
            live.logslider("thickness", "thickness", 10 ** lo, 10 ** hi,
                           params.thickness * 1e3, step_decades=_THICKNESS_STEP, unit="mm"),
            live.slider("length", "length", LENGTH_RANGE_M[0], LENGTH_RANGE_M[1],
                        params.length, step=_LENGTH_STEP, unit="m", digits=4),
            live.button("reset", "back to the thesis beam"),
        ]
        self.widget = live.LiveFigure(panels, controls, self._on_change, base_series=base,
                                      width=width, height=height)

    # --- controls ----------------------------------------------------------------------
    def _on_change(self, values: dict) -> dict:
        if values.get("reset"):
            # The reset button counts clicks: any count is a click. Show the thesis beam and
            # move the controls there; the count goes back to 0 so that the next click (the
            # browser counts on, from 1 in a fresh view) is a change again.
            changes = self.update(THESIS_MATERIAL, self.params.thickness, self.params.length)
            changes["values"] = {"material": THESIS_MATERIAL,
                                 "thickness": self.params.thickness * 1e3,
                                 "length": self.params.length, "reset": 0}
            return changes
        return self.update(values["material"], values["thickness"] * 1e-3, values["length"])

    def update(self, material_key, thickness_m: float, length_m: float) -> dict:
        """Show ``material_key`` at ``thickness_m`` and ``length_m`` [m]; returns the changes.

        The data shown is kept in :attr:`view`. An invalid position does not raise: the
        changes hide the bands and bars and carry a ``status`` message saying what is wrong
        (and :attr:`view` is ``None``).

        Parameters
        ----------
        material_key : str or Material
            A row of Table 1.1.
        thickness_m : float
            Thickness in the bending direction [m].
        length_m : float
            Length [m].

        Returns
        -------
        dict
            The :class:`beamlab.live.LiveFigure` update (``series``, ``titles``, ``text``,
            ``status``).
        """
        try:
            view = material_view_data(self.params, material_key, thickness_m, length_m,
                                      n_modes=self.n_modes)
        except ValueError as exc:
            self.view = None
            return {
                "series": _hidden(),
                "titles": {0: "no beam to show"},
                "status": f"cannot show this beam: {exc}",
                "text": f'<span style="color:#b3261e">cannot show this beam: {exc}</span>',
            }
        self.view = view
        n, ref = view.n_modes, self.reference
        x = np.arange(1, n + 1, dtype=float)
        gap = np.full(n, np.nan)
        # The limits as short bars across each band, one polyline broken by NaN.
        limit_x = np.column_stack([x - _HALF, x + _HALF, gap]).ravel()
        limit_x = np.concatenate([limit_x, limit_x])
        limit_y = np.concatenate([np.column_stack([f, f, gap]).ravel()
                                  for f in (view.clamped_hz, view.pinned_hz)])
        ratios = np.array([view.mass_kg / ref.mass_kg, view.sag_m / ref.sag_m])
        rows = np.array([1.0, 0.0])
        ratio_texts = [f"{_num(view.mass_kg)} kg (×{_ratio(ratios[0])})",
                       f"{_length_text(view.sag_m)} (×{_ratio(ratios[1])})"]
        series = {
            "bands": live.rect(x - _HALF, x + _HALF, view.clamped_hz, view.pinned_hz,
                               colors=[figures.MODE_COLOURS[i % len(figures.MODE_COLOURS)]
                                       for i in range(1, n + 1)], alpha=0.3, z=1),
            "limits": live.line(limit_x, limit_y, color=_INK, width=1.6, z=3),
            "hub": live.scatter(x, view.hub_hz, color=_INK, marker="D", size=4.5,
                                markerfill="white", z=4),
            **self._hub_labels(x + _HALF + _OUTLINE + 0.04, view.hub_hz),
            "ratios": live.rect(np.minimum(ratios, 1.0), np.maximum(ratios, 1.0), rows - 0.17,
                                rows + 0.17, panel=1, colors=_BAR_COLOURS, alpha=0.8, z=1),
            "ratio_ends": live.scatter(ratios, rows, panel=1, color=_INK, size=3, z=3),
            **self._bar_labels(ratios, rows, ratio_texts),
        }
        f4 = view.hub_hz[min(3, n - 1)]
        n4 = min(4, n)
        return {
            "series": series,
            "titles": {0: f"{view.material.name}: w = {view.thickness_m * 1e3:.3g} mm, "
                          f"L = {view.length_m:.3f} m"},
            "status": "",
            "text": (
                f"with the thesis hub: mode {n4} at <b>{_hz(f4)}</b> (its band "
                f"{_num(view.clamped_hz[n4 - 1])}–{_hz(view.pinned_hz[n4 - 1])}), mode 1 at "
                f"{_hz(view.hub_hz[0])} · hub/beam inertia I<sub>h</sub>/(μL³/3) = "
                f"{view.hub_inertia / view.beam_inertia:.3g}"),
        }

    def _hub_labels(self, x, freq_hz) -> dict:
        """The diamonds' frequency labels, beside each diamond; one that would sit on a
        horizontal line (the 50 Hz target, the Nyquist frequency, a grid line) is moved just
        above it (diamond above the line) or below it (diamond below)."""
        lines = np.array([TARGET_FREQ_HZ, self.nyquist_hz] + [v for v, _ in _FREQ_TICKS])
        dy = np.zeros(len(freq_hz))
        for k, f in enumerate(freq_hz):
            gap = np.log10(f / lines)
            near = np.abs(gap) < _LABEL_CLEARANCE_DEC
            if near.any():
                nearest = gap[near][np.argmin(np.abs(gap[near]))]
                dy[k] = -_LABEL_SHIFT_PX if nearest >= 0 else _LABEL_SHIFT_PX
        out = {}
        for key, shift in (("hub_labels", 0.0), ("hub_labels_up", -_LABEL_SHIFT_PX),
                           ("hub_labels_down", _LABEL_SHIFT_PX)):
            keep = dy == shift
            out[key] = live.text(np.asarray(x)[keep], np.asarray(freq_hz)[keep],
                                 [_hz(f) for f in np.asarray(freq_hz)[keep]], size=10.5,
                                 dy=shift, z=5)
        return out

    def _bar_labels(self, ratios, rows, texts) -> dict:
        """The side panel's value labels, beside each bar (after its end if there is room on
        the axis, else before its start, else centred above it): never over a bar."""
        lo, hi = np.log10(np.minimum(ratios, 1.0)), np.log10(np.maximum(ratios, 1.0))
        gap = 7                                               # px between bar and label
        span = np.array([(len(t) * _CHAR_PX + gap) / self._decade_px for t in texts])
        after = hi + span <= math.log10(_RATIO_AXIS[1])
        before = ~after & (lo - span >= math.log10(_RATIO_AXIS[0]))
        above = ~after & ~before
        out = {}
        for key, which, x, y, align, dx in (
                ("after", after, 10 ** hi, rows, "left", gap),
                ("before", before, 10 ** lo, rows, "right", -gap),
                ("above", above, 10 ** ((lo + hi) / 2), rows + 0.36, "center", 0)):
            out[f"ratio_labels_{key}"] = live.text(
                x[which], y[which], [t for t, keep in zip(texts, which) if keep], panel=1,
                size=_LABEL_PX, align=align, dx=dx)
        return out


def _outline(series: dict) -> dict:
    """A rect series drawn as dashed outlines (live.rect has no dash or width parameter;
    live.js strokes a rect's edge with the series' dash and width)."""
    return {**series, "dash": _THESIS_DASH, "width": 1.0}


def _hidden() -> dict:
    """The explorer's dynamic series, empty: nothing drawn."""
    return {
        "bands": live.rect([], [], [], []),
        "limits": live.line([], []),
        "hub": live.scatter([], []),
        "hub_labels": live.text([], [], []),
        "hub_labels_up": live.text([], [], []),
        "hub_labels_down": live.text([], [], []),
        "ratios": live.rect([], [], [], [], panel=1),
        "ratio_ends": live.scatter([], [], panel=1),
        **{f"ratio_labels_{key}": live.text([], [], [], panel=1)
           for key in ("after", "before", "above")},
    }


def _num(f: float) -> str:
    """Three significant digits, or the whole number from 100 up."""
    return f"{f:#.3g}" if f < 100 else f"{f:.0f}"


def _hz(f: float) -> str:
    return f"{_num(f)} Hz"


def _ratio(r: float) -> str:
    return f"{r:.0f}" if r >= 10 else f"{r:.2g}"


def _length_text(x_m: float) -> str:
    return f"{_num(x_m * 1e6)} µm" if x_m < 1e-3 else f"{_num(x_m * 1e3)} mm"
