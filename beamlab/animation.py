r"""The beam's deflected shape during a slew, as an HTML5/JavaScript animation.

:func:`slew_animation_html` draws two views of one or more simulated steps
(:class:`beamlab.responses.TimeResponse`): the beam seen from above, turning through the step
with its bending magnified, and the bending itself, :math:`w(x,t) - x\,\theta(t)` [mm]
(:func:`beamlab.simulate.deflected_shape`), to scale. The output is a self-contained HTML
block: the sampled shapes as numbers (≈ 100 kB, not images) and a few lines of JavaScript that
draw them on a canvas, with play/pause and a time scrubber. It needs no kernel, so it plays in
JupyterLab and in a static export of the notebook (``jupyter nbconvert --to html``) alike.

Why not a widget: a widget's moving parts live in the kernel, and a saved or exported notebook
keeps only its first state; the frames here are in the output itself. Why not matplotlib's
``to_jshtml``: it embeds every frame as an image (1.7 MB and 6 s for this animation).
"""
from __future__ import annotations

import hashlib
import json
import math
from importlib import resources

import numpy as np

from .figures import MODE_COLOURS
from .params import Testbed, check_value
from .responses import TimeResponse
from .simulate import deflected_shape

__all__ = ["slew_frames", "SlewFrames", "slew_animation_data", "slew_animation_html"]

N_STATIONS = 41


class SlewFrames:
    """The sampled picture of a slew: times [s], stations x [m], hub angle [deg] and bending
    [mm] at each frame time (rows)."""

    def __init__(self, t_s, x_m, hub_angle_deg, bending_mm):
        self.t_s, self.x_m = np.asarray(t_s), np.asarray(x_m)
        self.hub_angle_deg, self.bending_mm = np.asarray(hub_angle_deg), np.asarray(bending_mm)

    def plan_view(self, magnify: float) -> tuple[np.ndarray, np.ndarray]:
        """The beam from above [m]: x and y of each station at each frame, the bending
        multiplied by ``magnify`` and drawn perpendicular to the rotated beam.

        Parameters
        ----------
        magnify : float
            Factor on the bending (the rigid rotation is drawn true to scale).

        Returns
        -------
        X, Y : numpy.ndarray, shape (n_frames, n_stations)
            Plan-view coordinates of each station at each frame [m], the hub at the origin.
        """
        th = np.radians(self.hub_angle_deg)[:, None]
        along, across = self.x_m[None, :], magnify * self.bending_mm * 1e-3
        return (along * np.cos(th) - across * np.sin(th),
                along * np.sin(th) + across * np.cos(th))


def slew_frames(params: Testbed, response: TimeResponse, *, frame_interval_s: float = 0.05,
                duration_s: float | None = None) -> SlewFrames:
    """Resample a step response to animation frames every ``frame_interval_s`` [s].

    The bending at :data:`N_STATIONS` stations along the beam comes from
    :func:`beamlab.simulate.deflected_shape` (w(x, t) = Σ q_i φ_i(x) less the rigid
    rotation, eq. 3.13).

    Parameters
    ----------
    params : Testbed
        The testbed simulated (its length sets the stations).
    response : beamlab.responses.TimeResponse
        A simulated step with its states.
    frame_interval_s : float
        Time between frames [s], rounded to a whole number of samples.
    duration_s : float, optional
        Frames up to this time [s]; default the whole response.

    Returns
    -------
    SlewFrames
        Frame times [s], stations [m], hub angle [deg] and bending [mm].
    """
    check_value("frame_interval_s", frame_interval_s, "positive", "s")
    dt = float(response.t_s[1] - response.t_s[0])
    end = response.t_s[-1] if duration_s is None else min(duration_s, response.t_s[-1])
    every = max(1, int(round(frame_interval_s / dt)))
    idx = np.arange(0, int(round(end / dt)) + 1, every)
    x = np.linspace(0.0, params.length, N_STATIONS)
    bend = deflected_shape(params, response, x)[idx]
    return SlewFrames(response.t_s[idx], x, response.hub_angle_deg[idx], bend)


def _nice(x: float) -> float:
    """The 1-2-5 number nearest to x (for a magnification people can read)."""
    e = 10 ** math.floor(math.log10(x))
    return float(e * min((1, 2, 5, 10), key=lambda m: abs(x / e - m)))


def slew_animation_data(params: Testbed, responses: dict, *, frame_interval_s: float = 0.05,
                        duration_s: float | None = 3.0, magnify: float | None = None,
                        colours=None) -> dict:
    """The numbers the animation draws (JSON-ready, rounded to 0.01 mm / 0.1 mm).

    Parameters
    ----------
    params : Testbed
        The testbed simulated.
    responses : dict
        ``{label: TimeResponse}`` with states (from :func:`beamlab.simulate.simulate_step` or
        :func:`~beamlab.simulate.simulate_continuous_step`), e.g. ``{"PD": r1, "PD + SPR": r2}``.
    frame_interval_s : float
        Time between frames [s] (0.05 s: 61 frames for 3 s).
    duration_s : float or None
        How much of the responses to animate [s]; ``None`` for all.
    magnify : float or None
        Factor on the bending in the plan view; default: the largest bending drawn as 12 % of
        the beam length, rounded to 1-2-5 (the factor is shown in the figure).
    colours : sequence of str, optional
        One colour per response, in order (default: the mode colours 1, 2, …); e.g.
        ``[CONTROLLER_COLOURS["pd"], CONTROLLER_COLOURS["pd+spr"]]`` to match chapter 8.

    Returns
    -------
    dict
        ``t`` [s], ``x_mm``, ``length_mm``, ``step_deg``, ``magnify``, ``peak_mm`` (largest
        bending drawn [mm]), ``interval_ms`` and one entry of ``series`` per response (plan
        view ``X``, ``Y`` [mm], bending ``B`` [mm], ``hub_deg``), all JSON-ready.

    Raises
    ------
    ValueError
        If ``responses`` is not a non-empty dict or fewer ``colours`` than responses are given.
    """
    if not isinstance(responses, dict) or not responses:
        raise ValueError("responses: give a dict {label: TimeResponse}, at least one")
    frames = {k: slew_frames(params, r, frame_interval_s=frame_interval_s,
                             duration_s=duration_s) for k, r in responses.items()}
    n = min(len(f.t_s) for f in frames.values())
    peak_mm = max(float(np.max(np.abs(f.bending_mm[:n]))) for f in frames.values())
    if magnify is None:
        magnify = _nice(0.12 * params.length / max(peak_mm * 1e-3, 1e-9))
    check_value("magnify", magnify, "positive", "1")
    palette = list(colours) if colours is not None else list(MODE_COLOURS[1:])
    if len(palette) < len(frames):
        raise ValueError(f"colours: {len(palette)} given for {len(frames)} responses")
    series = []
    for (label, f), c in zip(frames.items(), palette):
        X, Y = f.plan_view(magnify)
        series.append({"label": str(label), "colour": c,
                       "X": np.round(X[:n] * 1e3, 1).tolist(),      # plan view, mm
                       "Y": np.round(Y[:n] * 1e3, 1).tolist(),
                       "B": np.round(f.bending_mm[:n], 2).tolist(),
                       "hub_deg": np.round(f.hub_angle_deg[:n], 3).tolist()})
    first = next(iter(frames.values()))
    return {"t": np.round(first.t_s[:n], 4).tolist(), "x_mm": np.round(first.x_m * 1e3, 2).tolist(),
            "length_mm": round(params.length * 1e3, 2),
            "step_deg": float(next(iter(responses.values())).step_deg),
            "magnify": magnify, "peak_mm": round(peak_mm, 2),
            "interval_ms": round(1000 * frame_interval_s), "series": series}


def slew_animation_html(params: Testbed, responses: dict, *, frame_interval_s: float = 0.05,
                        duration_s: float | None = 3.0, magnify: float | None = None,
                        colours=None):
    """The animation of :func:`slew_animation_data` as an ``IPython.display.HTML`` block
    (canvas + JavaScript, no kernel needed; see the module notes).

    Parameters
    ----------
    params : Testbed
        The testbed simulated.
    responses : dict
        ``{label: beamlab.responses.TimeResponse}`` with states.
    frame_interval_s : float
        Time between frames [s].
    duration_s : float or None
        How much of the responses to animate [s]; ``None`` for all.
    magnify : float or None
        Factor on the bending in the plan view; default as :func:`slew_animation_data`.
    colours : sequence of str, optional
        One colour per response.

    Returns
    -------
    IPython.display.HTML
        The block; its element id is a hash of the data, so re-running gives the same output.
    """
    from IPython.display import HTML
    data = slew_animation_data(params, responses, frame_interval_s=frame_interval_s,
                               duration_s=duration_s, magnify=magnify, colours=colours)
    payload = json.dumps(data, separators=(",", ":"))
    # The id is a hash of the data, so re-running the cell gives the same output (nbval).
    uid = "beamlab-anim-" + hashlib.sha1(payload.encode()).hexdigest()[:12]
    js = resources.files("beamlab").joinpath("animation.js").read_text(encoding="utf-8")
    html = (f'<div id="{uid}" class="beamlab-animation" style="font-family:serif">'
            '<p><em>The animation needs JavaScript: run this cell (a saved notebook that '
            'has not been re-run is not trusted to run scripts).</em></p></div>'
            f'<script>(function(){{{js}\nbeamlabSlew("{uid}", {payload});}})();</script>')
    return HTML(html)
