r"""The beam's deflected shape during a slew, as an HTML5/JavaScript animation.

:func:`slew_animation_html` draws two views of one or more simulated steps
(:class:`beamlab.responses.TimeResponse`): the beam seen from above, turning through the step
with its bending magnified by a stated factor (×1 is said to be to scale), and the deflection
from the hub's line, :math:`w(x,t) - x\,\theta(t)` [mm] (:func:`beamlab.simulate.deflected_shape`),
whose vertical axis is stretched against the horizontal by a factor the figure states. The
series differ in colour and dash and have a legend. The whole record is drawn (6 s for
chapter 8) at frames 4 ms apart, with a playback speed down to 1/50 of real time and a scale
that can follow the bending as it decays, so the residual ringing of modes 4–5 is visible.

The output is a self-contained HTML block: the shapes as base64 float32 (each series'
bending is stored as its few modal coefficients per frame times the mode shapes at the
stations, ≈ 60 kB in all, not images) and a few lines of JavaScript that draw them on a
canvas. It needs no kernel, so it plays in JupyterLab and in a static export of the notebook
(``jupyter nbconvert --to html``) alike.

Why not a widget: a widget's moving parts live in the kernel, and a saved or exported notebook
keeps only its first state; the frames here are in the output itself. Why not matplotlib's
``to_jshtml``: it embeds every frame as an image (1.7 MB and 6 s for a 3 s animation).
"""
from __future__ import annotations

import base64
import hashlib
import json
import math
from importlib import resources

import numpy as np

from .figures import MODE_COLOURS
from .params import Testbed, check_value
from .responses import TimeResponse
from .simulate import deflected_shape

__all__ = ["slew_frames", "SlewFrames", "slew_animation_data", "slew_animation_html",
           "decode", "DASHES", "N_STATIONS"]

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


def _b64(a) -> str:
    """A float array as base64 of its little-endian float32 bytes (what the script decodes)."""
    return base64.b64encode(np.ascontiguousarray(a, dtype="<f4").tobytes()).decode("ascii")


def _factorised(bending_mm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """bending (frames × stations) = coef (frames × r) @ shape (r × stations), exactly to float
    precision: the bending is a sum of the true plant's modes, so its rank is at most their
    number (a truncated SVD finds them without the caller naming them)."""
    u, s, vt = np.linalg.svd(bending_mm, full_matrices=False)
    r = max(1, int(np.sum(s > 1e-9 * max(s[0], 1e-300))))
    return u[:, :r] * s[:r], vt[:r]


#: Line dashes of the series, in order ([] solid): the second series (PD + SPR in chapter 8)
#: solid, the first dashed, so they stay apart where they overlap.
DASHES = ([7, 4], [], [2, 3], [9, 3, 2, 3])


def slew_animation_data(params: Testbed, responses: dict, *, frame_interval_s: float = 0.004,
                        duration_s: float | None = None, magnify: float | None = None,
                        colours=None, dashes=None) -> dict:
    """The numbers the animation draws (JSON-ready; the arrays as base64 float32).

    Parameters
    ----------
    params : Testbed
        The testbed simulated.
    responses : dict
        ``{label: TimeResponse}`` with states (from :func:`beamlab.simulate.simulate_step` or
        :func:`~beamlab.simulate.simulate_continuous_step`), e.g. ``{"PD": r1, "PD + SPR": r2}``.
    frame_interval_s : float
        Time between frames [s] (0.004 s: 7 frames a cycle of mode 4 at 35 Hz, so the residual
        ringing is drawn, not aliased; the player shows it in slow motion).
    duration_s : float or None
        How much of the responses to animate [s]; ``None`` for all (the residual ringing of
        chapter 8 lasts to the end of its 6 s).
    magnify : float or None
        Factor on the bending in the plan view for the "whole step" scale; default: the largest
        bending drawn as 12 % of the beam length, rounded to 1-2-5 (1 means to scale; the
        figure says which). The "follow the bending" scale magnifies further as it decays.
    colours : sequence of str, optional
        One colour per response, in order (default: the mode colours 1, 2, …); e.g.
        ``[CONTROLLER_COLOURS["pd"], CONTROLLER_COLOURS["pd+spr"]]`` to match chapter 8.
    dashes : sequence of list of float, optional
        One canvas dash pattern per response ([] solid); default :data:`DASHES`.

    Returns
    -------
    dict
        ``dt_s`` (frame interval [s]), ``n_frames``, ``length_mm``, ``n_stations``,
        ``step_deg``, ``magnify``, ``peak_mm`` (largest bending [mm]) and one entry of
        ``series`` per response: ``label``, ``colour``, ``dash``, ``rank``, base64 float32
        arrays ``hub_deg`` (frames), ``coef`` (frames × rank) and ``shape`` (rank × stations)
        with bending [mm] = coef @ shape.

    Raises
    ------
    ValueError
        If ``responses`` is not a non-empty dict, or fewer ``colours`` or ``dashes`` than
        responses are given.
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
    pattern = list(dashes) if dashes is not None else list(DASHES)
    if len(pattern) < len(frames):
        raise ValueError(f"dashes: {len(pattern)} given for {len(frames)} responses")
    series = []
    for (label, f), c, d in zip(frames.items(), palette, pattern):
        coef, shape = _factorised(f.bending_mm[:n])
        series.append({"label": str(label), "colour": c, "dash": [float(v) for v in d],
                       "rank": int(shape.shape[0]), "hub_deg": _b64(f.hub_angle_deg[:n]),
                       "coef": _b64(coef), "shape": _b64(shape)})
    first = next(iter(frames.values()))
    return {"dt_s": float(first.t_s[1] - first.t_s[0]) if n > 1 else float(frame_interval_s),
            "n_frames": int(n), "length_mm": round(params.length * 1e3, 2),
            "n_stations": int(first.x_m.size),
            "step_deg": float(next(iter(responses.values())).step_deg),
            "magnify": magnify, "peak_mm": round(peak_mm, 2), "series": series}


def decode(data: dict, label: str) -> dict:
    """A series of :func:`slew_animation_data` decoded as the script decodes it (for tests and
    for reading the numbers back).

    Parameters
    ----------
    data : dict
        :func:`slew_animation_data`'s result.
    label : str
        The series' label.

    Returns
    -------
    dict
        ``t_s`` [s], ``x_mm`` [mm], ``hub_deg`` [deg] and ``bending_mm`` (frames × stations).

    Raises
    ------
    ValueError
        For a label that is not one of the series.
    """
    labels = [s["label"] for s in data["series"]]
    if label not in labels:
        raise ValueError(f"label = {label!r}: the series are {labels}")
    s = data["series"][labels.index(label)]
    n, r = data["n_frames"], s["rank"]

    def arr(key):
        return np.frombuffer(base64.b64decode(s[key]), dtype="<f4").astype(float)
    coef = arr("coef").reshape(n, r)
    shape = arr("shape").reshape(r, data["n_stations"])
    return {"t_s": data["dt_s"] * np.arange(n),
            "x_mm": np.linspace(0.0, data["length_mm"], data["n_stations"]),
            "hub_deg": arr("hub_deg"), "bending_mm": coef @ shape}


def slew_animation_html(params: Testbed, responses: dict, *, frame_interval_s: float = 0.004,
                        duration_s: float | None = None, magnify: float | None = None,
                        colours=None, dashes=None):
    """The animation of :func:`slew_animation_data` as an ``IPython.display.HTML`` block
    (canvas + JavaScript, no kernel needed; see the module notes): play/pause, a time scrubber,
    a playback speed (real time down to 1/50, for the residual ringing of tens of Hz) and the
    scale (the whole step, or following the bending as it decays).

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
    dashes : sequence of list of float, optional
        One dash pattern per response.

    Returns
    -------
    IPython.display.HTML
        The block; its element id is a hash of the data, so re-running gives the same output.
    """
    from IPython.display import HTML
    data = slew_animation_data(params, responses, frame_interval_s=frame_interval_s,
                               duration_s=duration_s, magnify=magnify, colours=colours,
                               dashes=dashes)
    payload = json.dumps(data, separators=(",", ":"))
    # The id is a hash of the data, so re-running the cell gives the same output (nbval).
    uid = "beamlab-anim-" + hashlib.sha1(payload.encode()).hexdigest()[:12]
    js = resources.files("beamlab").joinpath("animation.js").read_text(encoding="utf-8")
    html = (f'<div id="{uid}" class="beamlab-animation" style="font-family:serif">'
            '<p><em>The animation needs JavaScript: run this cell (a saved notebook that '
            'has not been re-run is not trusted to run scripts).</em></p></div>'
            f'<script>(function(){{{js}\nbeamlabSlew("{uid}", {payload});}})();</script>')
    return HTML(html)
